//! Every controller on the nonlinear plant it belongs to, through the simulator.
//!
//! The order-of-magnitude checks against Taskin Table 4 live here; the cell-by-cell comparison
//! is the reproduction's (`twinrotor-sim reproduce`).

use twinrotor_core::lqr::{LqrPid, LqrPidConfig};
use twinrotor_design::taskin_lqr;
use twinrotor_plant::{TrasPlane, linearise};
use twinrotor_sim::report::axis_metrics_of;
use twinrotor_sim::reproduce::evidence::linear_step_on;
use twinrotor_sim::run::{RunOptions, run};
use twinrotor_sim::scenario::PlantKind;
use twinrotor_sim::scenario::find;
use twinrotor_sim::sim::{SimConfig, simulate};

fn within(ours: Option<f64>, paper: f64, rel: f64) -> bool {
    ours.is_some_and(|v| (v - paper).abs() <= rel * paper.abs())
}

#[test]
fn fuzzy_tracks_taskin_case1_without_overshoot_and_settles_fast() {
    let (r, _) = run(&RunOptions::new(PlantKind::Trms).with("fuzzy", "taskin-case1")).unwrap();
    let [pitch, yaw] = r.axes;
    // Table 4, fuzzy case 1: time to 90 % 1.222 / 1.188 s, 5 % settling 1.596 / 1.529 s,
    // no overshoot, steady-state error 0.373 / 0.115 %.
    assert!(within(pitch.time_to_90, 1.222, 0.1), "{pitch:?}");
    assert!(within(yaw.time_to_90, 1.188, 0.1), "{yaw:?}");
    assert!(within(pitch.settling_time_5, 1.596, 0.1), "{pitch:?}");
    assert!(within(yaw.settling_time_5, 1.529, 0.1), "{yaw:?}");
    for m in [pitch, yaw] {
        assert!(m.overshoot_pct.unwrap() < 1.0, "{m:?}");
        assert!(m.steady_state_error_pct.unwrap() < 0.7, "{m:?}");
    }
}

#[test]
fn lqr_tracks_taskin_case1_with_the_papers_overshoot() {
    let (r, _) = run(&RunOptions::new(PlantKind::Trms).with("lqr", "taskin-case1")).unwrap();
    let [pitch, yaw] = r.axes;
    // Table 4, FF+LQR+PID case 1: overshoot 28.51 / 20.20 %, 5 % settling 8.410 / 7.069 s.
    assert!(within(pitch.overshoot_pct, 28.51, 0.1), "{pitch:?}");
    assert!(within(yaw.overshoot_pct, 20.20, 0.1), "{yaw:?}");
    assert!(within(pitch.settling_time_5, 8.410, 0.1), "{pitch:?}");
    assert!(within(yaw.settling_time_5, 7.069, 0.1), "{yaw:?}");
    // The gravity feed-forward plus integral action leave almost no steady-state error.
    assert!(pitch.steady_state_error_pct.unwrap() < 0.1);
}

/// Table 4's steady-state errors just before 20 s (case 1, FF+LQR+PID) with the gain of the
/// (a.13) design at full precision and with (a.14)'s 3-digit print of it.
fn lqr_steady_state_errors(k: [[f64; 6]; 2]) -> [f64; 2] {
    let scenario = find("taskin-case1").unwrap();
    let mut config = SimConfig::for_scenario(&scenario);
    config.duration = 20.0;
    let lqr = LqrPidConfig {
        k: k.map(|row| row.map(|v| v as f32)),
        ..twinrotor_rig::papers::taskin_lqr()
    };
    let mut c = LqrPid::new(config.dt as f32, lqr).unwrap();
    let traj = simulate(
        &twinrotor_rig::papers::taskin_trms(),
        [0.0; 4],
        &mut c,
        &scenario,
        &config,
    )
    .unwrap();
    axis_metrics_of(&traj, &scenario).map(|m| m.steady_state_error_pct.unwrap())
}

#[test]
fn lqr_steady_state_error_is_the_unrounded_designs() {
    // The paper prints 0.0456 / 0.0035 %. With the unrounded design the run gives them to
    // 0.01 % / 0.7 % (the yaw value is printed to 2 digits, ±1.4 %), so 1 % pins them.
    let design = taskin_lqr().unwrap();
    let [p, y] = lqr_steady_state_errors(design.k);
    assert!((p - 0.0456).abs() <= 0.01 * 0.0456, "pitch {p} %");
    assert!((y - 0.0035).abs() <= 0.01 * 0.0035, "yaw {y} %");
    // (a.14)'s rounded gain is what the controller ships with (the paper's printed numbers):
    // it moves the slowest pole by 0.6 % and these errors by 6-11 %. Snapshot of our own
    // output, within 1 %.
    assert_eq!(
        twinrotor_rig::papers::taskin_lqr()
            .k
            .map(|r| r.map(f64::from)),
        twinrotor_rig::papers::taskin_lqr_gain().map(|r| r.map(|v| v as f32 as f64))
    );
    let [p, y] = lqr_steady_state_errors(twinrotor_rig::papers::taskin_lqr_gain());
    assert!((p - 0.04816).abs() <= 0.01 * 0.04816, "pitch {p} %");
    assert!((y - 0.003881).abs() <= 0.01 * 0.003881, "yaw {y} %");
}

#[test]
fn fuzzy_settles_faster_than_lqr_as_the_paper_claims() {
    let fuzzy = run(&RunOptions::new(PlantKind::Trms).with("fuzzy", "taskin-case1"))
        .unwrap()
        .0;
    let lqr = run(&RunOptions::new(PlantKind::Trms).with("lqr", "taskin-case1"))
        .unwrap()
        .0;
    for i in 0..2 {
        // Both must settle: `None < Some(_)` would let a fuzzy run that never settles pass.
        let settling = |run: &twinrotor_sim::report::RunReport, name: &str| {
            run.axes[i]
                .settling_time_5
                .unwrap_or_else(|| panic!("{name} does not settle on axis {i}"))
        };
        assert!(settling(&fuzzy, "fuzzy") < settling(&lqr, "lqr"));
        assert!(fuzzy.axes[i].mse < lqr.axes[i].mse);
    }
}

/// The DILQRC's step against what its linear design predicts: the paper's Eq. 11/12 design
/// closing the loop around the linear model, with state feedback, no observer and no
/// saturation (`linear_step_on`, RK4 of the continuous loop; a different computation from the
/// sampled, observer-based, nonlinear run checked here).
///
/// - Horizontal: the printed Eq. 11 is our plant's linearisation (the two predictions differ by
///   under 0.1 %), the observer is 5x faster than the loop and the input stays inside ±1, so
///   the run must match the design: RT and ST within 5 %, no overshoot. (The paper's Table 3
///   has 1.39 / 2.02 s: its loop is faster than its own printed weights give; see the
///   reproduction's reasons.)
/// - Vertical: the thrust curve of Eq. 9 is steeper at the hover speed than at rest, where the
///   design model is taken, so the run rises and settles faster than the design (and than the
///   paper's 1.37 / 5.44 s), but not by more than half; the design predicts no overshoot and the
///   run has under 1 % (the paper's 10 % is not reproduced).
#[test]
fn dilqr_step_follows_its_linear_design() {
    let (r, _) = run(&RunOptions::new(PlantKind::Tras).with("dilqr", "tras-step")).unwrap();
    let design = |plane: TrasPlane| linear_step_on(plane, plane.printed()).unwrap();
    let rest = linearise(&twinrotor_rig::papers::inteco_tras(), &[0.0; 6], &[0.0; 2]);
    let [h, v] = r.axes;
    let lin_h = design(TrasPlane::Horizontal);
    let plant_h =
        linear_step_on(TrasPlane::Horizontal, TrasPlane::Horizontal.block(&rest)).unwrap();
    assert!((plant_h.rise_time - lin_h.rise_time).abs() < 1e-3 * lin_h.rise_time);
    assert!(
        within(h.rise_time, lin_h.rise_time, 0.05),
        "{h:?} vs {lin_h:?}"
    );
    assert!(
        within(h.settling_time_5, lin_h.settling_time, 0.05),
        "{h:?} vs {lin_h:?}"
    );
    assert!(
        lin_h.overshoot_pct == 0.0 && h.overshoot_pct.unwrap() < 0.1,
        "{h:?}"
    );

    let lin_v = design(TrasPlane::Vertical);
    for (ours, designed) in [
        (v.rise_time.unwrap(), lin_v.rise_time),
        (v.settling_time_5.unwrap(), lin_v.settling_time),
    ] {
        assert!(
            (0.5 * designed..designed).contains(&ours),
            "vertical {ours} s vs design {designed} s"
        );
    }
    assert!(
        lin_v.overshoot_pct < 0.1 && v.overshoot_pct.unwrap() < 1.0,
        "{v:?}"
    );
}

#[test]
fn tras_controllers_remove_the_steady_state_error() {
    // Both have integral action on each plane's angle: at the end of the 50 s step run the
    // error is under 1 % of the step.
    for controller in ["dilqr", "ccpid"] {
        let (r, _) = run(&RunOptions::new(PlantKind::Tras).with(controller, "tras-step")).unwrap();
        for (i, m) in r.axes.iter().enumerate() {
            assert!(
                m.steady_state_error_pct.unwrap() < 1.0,
                "{controller} axis {i}: {m:?}"
            );
        }
    }
}

#[test]
fn dilqr_rejects_the_output_disturbance() {
    let (_, traj) =
        run(&RunOptions::new(PlantKind::Tras).with("dilqr", "tras-disturbance")).unwrap();
    // 0.2 rad added to both outputs at 25 s: the integral action brings both back to the
    // reference within the run.
    let last = traj.t.len() - 1;
    assert!((traj.angle[0][last] - 0.8).abs() < 0.01);
    assert!((traj.angle[1][last] - 0.3).abs() < 0.01);
    let k = traj.t.iter().position(|&t| t >= 25.0).unwrap();
    assert!(
        traj.angle[0][k] - 0.8 > 0.15,
        "the disturbance is seen at 25 s"
    );
}
