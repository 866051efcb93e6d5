//! The fixed-point FF+LQR+PID, DILQRC and CCPIDC against their `f32` form in closed loop:
//! FF+LQR+PID on Taskin's cases 1–3 (nonlinear TRMS), DILQRC and CCPIDC on the TRAS step
//! (nonlinear TRAS), the simulator's step and metrics. Every metric is printed side by side
//! (`--nocapture`) and held to the tolerance of [`allowed`].

use twinrotor_core::Controller;
use twinrotor_core::dilqr::{Dilqr, DilqrConfig};
use twinrotor_core::lqr::LqrPid;
use twinrotor_core::pid::CrossCoupledPid;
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
        PlantKind::Trms => simulate(
            &twinrotor_rig::papers::taskin_trms(),
            [0.0; 4],
            controller,
            &scenario,
            &config,
        ),
        PlantKind::Tras => simulate(
            &twinrotor_rig::papers::inteco_tras(),
            [0.0; 6],
            controller,
            &scenario,
            &config,
        ),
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
/// - a percentage (overshoot, steady-state error) also passes within 0.001 percentage points
///   (8 × 10⁻⁶ rad of the TRAS's 0.8 rad step): the `f32` loops settle to a few 10⁻⁶ rad of
///   the reference (steady-state errors of 0.0001–0.004 %), where a relative comparison
///   compares roundings (measured: at most 0.0003 percentage points, the DILQRC's horizontal
///   steady-state error);
/// - the DILQRC's peak time, where the `f32` loop has no overshoot (no peak) and the fixed one
///   peaks 0.0002 % over the reference: not compared;
/// - TV (total variation of the command): DILQRC 3 % (measured +2.6 %, vertical), FF+LQR+PID
///   2 % (measured 1.5 %, on the held pitch axis of case 3). The DILQRC's difference lies in
///   the settled loop, whose two commands stay within 5 × 10⁻⁴ of each other ([`dilqr_tv_difference_is_the_settled_loops`]).
fn allowed(label: &str, name: &str, a: f64, b: f64) -> bool {
    let relative = |tol: f64| (b - a).abs() <= tol * a.abs();
    match (label, name) {
        (_, n) if n.ends_with("(%)") => relative(0.01) || (b - a).abs() <= 0.001,
        ("dilqr", "TV") => relative(0.03),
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

/// The TRAS step's period and the DILQRC's paper design at it.
fn tras_step_dilqr() -> (f32, DilqrConfig) {
    let dt = period("tras-step");
    (dt, dilqr_paper_config(f64::from(dt)).unwrap())
}

#[test]
fn fixed_lqr_matches_f32_on_taskin_cases_1_to_3() {
    let mut misses = Vec::new();
    for case in ["taskin-case1", "taskin-case2", "taskin-case3"] {
        let dt = period(case);
        let mut float = LqrPid::new(dt, twinrotor_rig::papers::taskin_lqr()).unwrap();
        let mut fixed = LqrPid::new_fixed(dt, twinrotor_rig::papers::taskin_lqr()).unwrap();
        misses.extend(compare("lqr", case, &mut float, &mut fixed));
    }
    assert!(misses.is_empty(), "{misses:#?}");
}

#[test]
fn fixed_dilqr_matches_f32_on_the_tras_step() {
    let (dt, config) = tras_step_dilqr();
    let mut float = Dilqr::new(dt, config).unwrap();
    let mut fixed = Dilqr::new_fixed(dt, config).unwrap();
    let misses = compare("dilqr", "tras-step", &mut float, &mut fixed);
    assert!(misses.is_empty(), "{misses:#?}");
}

/// Where the DILQRC's TV differs by more than 1 % (vertical): up to 5 s after the step the TVs
/// of both planes agree within 1 %; the difference is the settled loop's, where the two
/// commands stay within 5 × 10⁻⁴ of each other (measured 2.8 × 10⁻⁴; the `f32` loop keeps a
/// limit cycle of ±2⁻¹⁷, the fixed one moves by a few 2⁻²⁰ per period, printed with
/// `--nocapture`).
#[test]
fn dilqr_tv_difference_is_the_settled_loops() {
    let (dt, config) = tras_step_dilqr();
    let float = trajectory("tras-step", &mut Dilqr::new(dt, config).unwrap());
    let fixed = trajectory("tras-step", &mut Dilqr::new_fixed(dt, config).unwrap());
    let settled = float.t.iter().position(|&t| t >= 5.0).unwrap();
    let tv = |u: &[f64]| u.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>();
    for axis in 0..2 {
        let (a, b) = (&float.command[axis], &fixed.command[axis]);
        let (early_a, early_b) = (tv(&a[..=settled]), tv(&b[..=settled]));
        let apart = a[settled..]
            .iter()
            .zip(&b[settled..])
            .fold(0f64, |m, (a, b)| m.max((a - b).abs()));
        println!(
            "axis {axis}: TV to 5 s f32 {early_a:.6} fixed {early_b:.6}; after 5 s TV f32 \
             {:.6} fixed {:.6}, commands at most {apart:.2e} apart",
            tv(&a[settled..]),
            tv(&b[settled..]),
        );
        assert!((early_b - early_a).abs() <= 0.01 * early_a, "axis {axis}");
        assert!(apart < 5e-4, "axis {axis}: {apart}");
    }
}

#[test]
fn fixed_ccpid_matches_f32_on_the_tras_step() {
    let dt = period("tras-step");
    let mut float = CrossCoupledPid::new(dt, twinrotor_rig::papers::inteco_ccpid()).unwrap();
    let mut fixed = CrossCoupledPid::new_fixed(dt, twinrotor_rig::papers::inteco_ccpid()).unwrap();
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
            Box::new(
                LqrPid::new_fixed(period("taskin-case1"), twinrotor_rig::papers::taskin_lqr())
                    .unwrap(),
            ),
            Box::new(
                LqrPid::new(period("taskin-case1"), twinrotor_rig::papers::taskin_lqr()).unwrap(),
            ),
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
            Box::new(
                CrossCoupledPid::new_fixed(dt, twinrotor_rig::papers::inteco_ccpid()).unwrap(),
            ),
            Box::new(CrossCoupledPid::new(dt, twinrotor_rig::papers::inteco_ccpid()).unwrap()),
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

/// Why the DILQRC's estimates are [`Q6_26`](twinrotor_core::scalar::Q6_26), and why a DILQRC
/// of 16-bit signals (one `MULS` per product, what ≤ 600 instructions per step on a Cortex-M0
/// would take) is not accurate enough: the same controller with its estimates in its
/// command's `Q12_20`, and entirely at 12 fraction bits (the resolution of 16-bit signals
/// below 8), against `f32` on the TRAS step. Printed with `--nocapture`.
#[test]
fn dilqr_needs_estimates_finer_than_its_command() {
    use fixed::types::extra::U12;
    use twinrotor_core::scalar::{Q12_20, Q32};
    let (dt, config) = tras_step_dilqr();
    let float = metrics("tras-step", &mut Dilqr::new(dt, config).unwrap());
    let fine = metrics("tras-step", &mut Dilqr::new_fixed(dt, config).unwrap());
    let coarse = metrics(
        "tras-step",
        &mut Dilqr::<Q12_20, Q12_20>::with_arithmetic(dt, config).unwrap(),
    );
    let q12 = metrics(
        "tras-step",
        &mut Dilqr::<Q32<U12>, Q32<U12>>::with_arithmetic(dt, config).unwrap(),
    );
    let tv = |m: &[AxisMetrics; 2], axis: usize| m[axis].tv;
    for axis in 0..2 {
        println!(
            "axis {axis}: TV f32 {:.4}, estimates Q6_26 {:.4}, Q12_20 {:.4}, all at 12 fraction \
             bits {:.4}; steady-state error (%) {:?} {:?} {:?} {:?}",
            tv(&float, axis),
            tv(&fine, axis),
            tv(&coarse, axis),
            tv(&q12, axis),
            float[axis].steady_state_error_pct,
            fine[axis].steady_state_error_pct,
            coarse[axis].steady_state_error_pct,
            q12[axis].steady_state_error_pct,
        );
        // Measured: Q6_26 −0.5 % / +2.6 %; Q12_20 +25 % / +52 %; 12 bits 84× / 133×.
        assert!(
            (tv(&fine, axis) / tv(&float, axis) - 1.0).abs() < 0.03,
            "axis {axis}"
        );
        assert!(tv(&coarse, axis) > 1.2 * tv(&float, axis), "axis {axis}");
        assert!(tv(&q12, axis) > 50.0 * tv(&float, axis), "axis {axis}");
        // Measured 1.39 % and 6.45 % of the step (f32: 0.0004 % and 0.0002 %).
        let sse = q12[axis].steady_state_error_pct.unwrap();
        assert!(sse > 1.0, "axis {axis}: {sse}");
    }
}
