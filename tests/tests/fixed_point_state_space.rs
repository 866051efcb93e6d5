//! The fixed-point FF+LQR+PID, DILQRC and CCPIDC against their `f32` form in closed loop:
//! FF+LQR+PID on Taskin's cases 1–3 (nonlinear TRMS), DILQRC and CCPIDC on the TRAS step
//! (nonlinear TRAS), the simulator's step and metrics. Every metric is printed side by side
//! (`--nocapture`) and held to the tolerance of [`allowed`].

use twinrotor_core::Controller;
use twinrotor_core::dilqr::Dilqr;
use twinrotor_core::lqr::{LqrPid, LqrPidConfig};
use twinrotor_core::pid::{CrossCoupledPid, CrossCoupledPidConfig};
use twinrotor_plant::{Tras, Trms};
use twinrotor_sim::controllers::{Arith, dilqr_paper_config};
use twinrotor_sim::metrics::AxisMetrics;
use twinrotor_sim::report::axis_metrics_of;
use twinrotor_sim::run::{RunOptions, run};
use twinrotor_sim::scenario::{PlantKind, find};
use twinrotor_sim::sim::{SimConfig, Trajectory, simulate};

/// The closed loop of `controller` on the built-in scenario `case` (nonlinear plant at rest).
fn trajectory(case: &str, controller: &mut dyn Controller) -> Trajectory {
    let scenario = find(case).unwrap();
    let config = SimConfig::for_scenario(&scenario);
    match scenario.plant {
        PlantKind::Trms => simulate(&Trms::default(), [0.0; 4], controller, &scenario, &config),
        PlantKind::Tras => simulate(&Tras::default(), [0.0; 6], controller, &scenario, &config),
    }
    .unwrap()
}

/// The metrics of both axes of `controller` on the built-in scenario `case`.
fn metrics(case: &str, controller: &mut dyn Controller) -> [AxisMetrics; 2] {
    axis_metrics_of(&trajectory(case, controller), &find(case).unwrap())
}

/// The control period of `case`, s.
fn period(case: &str) -> f32 {
    SimConfig::for_scenario(&find(case).unwrap()).dt as f32
}

/// The allowed difference of one metric of controller `label`: 1 % relative (the goal) for
/// every metric, except (each measured; see
/// `docs/fixed-point.md §State-space and PID controllers`):
///
/// - a percentage (overshoot, steady-state error) also passes within 0.03 percentage points
///   (2.4 × 10⁻⁴ rad of the TRAS's 0.8 rad step, 9 × 10⁻⁵ rad of its 0.3 rad step). The
///   integrators of the fixed-point controllers do not move for an error whose increment
///   `dt·e` rounds to 0 (below half a resolution step): the DILQRC's `x_a` (Q12.20, 10 ms) for
///   `|e| < 4.8 × 10⁻⁵ rad`, so the loop settles anywhere in a band of that width instead of on
///   the reference (measured: 0.012 percentage points, vertical);
/// - the DILQRC's peak time, where the `f32` loop has no overshoot (no peak) and the fixed one
///   peaks 0.0066 % over the reference inside that band: not compared;
/// - TV (total variation of the command): DILQRC 2× (measured +25 % and +51 %), FF+LQR+PID
///   2 % (measured up to 1.4 %, on the held pitch axis of case 3): in that band the fixed-point
///   loop keeps a small limit cycle of the command (a few resolution steps), which adds to its
///   total variation without showing in any other metric.
fn allowed(label: &str, name: &str, a: f64, b: f64) -> bool {
    let relative = |tol: f64| (b - a).abs() <= tol * a.abs();
    match (label, name) {
        (_, n) if n.ends_with("(%)") => relative(0.01) || (b - a).abs() <= 0.03,
        ("dilqr", "TV") => relative(1.0),
        ("lqr", "TV") => relative(0.02),
        _ => relative(0.01),
    }
}

/// Compare `float` and `fixed` on `case`, print every metric, and return the misses.
fn compare(
    label: &str,
    case: &str,
    float: &mut dyn Controller,
    fixed: &mut dyn Controller,
) -> Vec<String> {
    let a = metrics(case, float);
    let b = metrics(case, fixed);
    let mut misses = Vec::new();
    for (axis, (f, q)) in ["axis 0", "axis 1"].iter().zip(a.iter().zip(&b)) {
        for ((name, a), (_, b)) in f.named().into_iter().zip(q.named()) {
            let rel = match (a, b) {
                (Some(a), Some(b)) if a != 0.0 => (b - a) / a.abs(),
                (Some(a), Some(b)) => b - a,
                _ => f64::NAN,
            };
            println!(
                "{label:6} {case:13} {axis} {name:24} f32 {a:>14.6?} fixed {b:>14.6?} Δ {:+.4} %",
                100.0 * rel
            );
            let ok = match (a, b) {
                (None, None) => true,
                (Some(a), Some(b)) => allowed(label, name, a, b),
                // No peak in `f32`, a peak within the settling band in fixed point (see
                // `allowed`).
                (None, Some(_)) => label == "dilqr" && name == "peak time (s)",
                _ => false,
            };
            if !ok {
                misses.push(format!(
                    "{label} {case} {axis} {name}: f32 {a:?}, fixed {b:?}"
                ));
            }
        }
    }
    misses
}

#[test]
fn fixed_lqr_matches_f32_on_taskin_cases_1_to_3() {
    let mut misses = Vec::new();
    for case in ["taskin-case1", "taskin-case2", "taskin-case3"] {
        let dt = period(case);
        let mut float = LqrPid::new(dt, LqrPidConfig::TASKIN).unwrap();
        let mut fixed = LqrPid::taskin_fixed(dt).unwrap();
        misses.extend(compare("lqr", case, &mut float, &mut fixed));
    }
    assert!(misses.is_empty(), "{misses:#?}");
}

#[test]
fn fixed_dilqr_matches_f32_on_the_tras_step() {
    let dt = period("tras-step");
    let config = dilqr_paper_config(f64::from(dt)).unwrap();
    let mut float = Dilqr::new(dt, config).unwrap();
    let mut fixed = Dilqr::new_fixed(dt, config).unwrap();
    let misses = compare("dilqr", "tras-step", &mut float, &mut fixed);
    assert!(misses.is_empty(), "{misses:#?}");
}

#[test]
fn fixed_ccpid_matches_f32_on_the_tras_step() {
    let dt = period("tras-step");
    let mut float = CrossCoupledPid::new(dt, CrossCoupledPidConfig::TRAS).unwrap();
    let mut fixed = CrossCoupledPid::tras_fixed(dt).unwrap();
    let misses = compare("ccpid", "tras-step", &mut float, &mut fixed);
    assert!(misses.is_empty(), "{misses:#?}");
}

/// A controller's name, a scenario, and the controller in fixed point and in `f32`.
type Case = (
    &'static str,
    &'static str,
    Box<dyn Controller>,
    Box<dyn Controller>,
);

/// `run --arith fixed --controller lqr|dilqr|ccpid` (the simulator's `run`, the controller built
/// from the paper's rig file) is the closed loop through the fixed-point constructor, tick for
/// tick, and is named `<controller> (fixed point)`; `--arith f32` is the `f32` one, and the two
/// differ.
#[test]
fn run_arith_fixed_is_the_fixed_point_closed_loop() {
    let dt = period("tras-step");
    // Designed at the scenario's period in `f64`, as `run` does (not at the `f32` period).
    let dilqr =
        dilqr_paper_config(SimConfig::for_scenario(&find("tras-step").unwrap()).dt).unwrap();
    let cases: [Case; 3] = [
        (
            "lqr",
            "taskin-case1",
            Box::new(LqrPid::taskin_fixed(period("taskin-case1")).unwrap()),
            Box::new(LqrPid::new(period("taskin-case1"), LqrPidConfig::TASKIN).unwrap()),
        ),
        (
            "dilqr",
            "tras-step",
            Box::new(Dilqr::new_fixed(dt, dilqr).unwrap()),
            Box::new(Dilqr::new(dt, dilqr).unwrap()),
        ),
        (
            "ccpid",
            "tras-step",
            Box::new(CrossCoupledPid::tras_fixed(dt).unwrap()),
            Box::new(CrossCoupledPid::new(dt, CrossCoupledPidConfig::TRAS).unwrap()),
        ),
    ];
    for (controller, case, mut fixed, mut float) in cases {
        let plant = find(case).unwrap().plant;
        let ran = |arith| {
            let options = RunOptions {
                arith,
                ..RunOptions::new(plant).with(controller, case)
            };
            run(&options).unwrap()
        };
        let (fixed_report, fixed_run) = ran(Arith::Fixed);
        let (float_report, float_run) = ran(Arith::F32);
        assert_eq!(fixed_run, trajectory(case, fixed.as_mut()), "{controller}");
        assert_eq!(float_run, trajectory(case, float.as_mut()), "{controller}");
        assert_ne!(fixed_run.command, float_run.command, "{controller}");
        assert_eq!(
            fixed_report.controller,
            format!("{controller} (fixed point)")
        );
        assert_eq!(float_report.controller, controller);
    }
}
