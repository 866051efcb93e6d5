//! Every controller on the nonlinear plant it belongs to, through the simulator.
//!
//! The order-of-magnitude checks against Taskin Table 4 live here; the cell-by-cell comparison
//! is the reproduction's (`twinrotor-sim reproduce`).

use twinrotor_sim::run::{RunOptions, run};
use twinrotor_sim::scenario::PlantKind;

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

#[test]
fn fuzzy_settles_faster_than_lqr_as_the_paper_claims() {
    let fuzzy = run(&RunOptions::new(PlantKind::Trms).with("fuzzy", "taskin-case1"))
        .unwrap()
        .0;
    let lqr = run(&RunOptions::new(PlantKind::Trms).with("lqr", "taskin-case1"))
        .unwrap()
        .0;
    for i in 0..2 {
        assert!(fuzzy.axes[i].settling_time_5 < lqr.axes[i].settling_time_5);
        assert!(fuzzy.axes[i].mse < lqr.axes[i].mse);
    }
}

#[test]
fn tras_controllers_reach_the_step_and_respect_the_input_range() {
    for controller in ["dilqr", "ccpid"] {
        let (r, traj) =
            run(&RunOptions::new(PlantKind::Tras).with(controller, "tras-step")).unwrap();
        for (i, m) in r.axes.iter().enumerate() {
            assert!(
                m.settling_time_5.is_some_and(|t| t < 15.0),
                "{controller} axis {i}: {m:?}"
            );
            assert!(
                m.steady_state_error_pct.unwrap() < 1.0,
                "{controller} axis {i}: {m:?}"
            );
            assert!(traj.command[i].iter().all(|u| u.abs() <= 1.0));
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
