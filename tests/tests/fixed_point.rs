//! The fixed-point fuzzy controller against the `f32` one on Taskin's cases 1–3 (nonlinear
//! TRMS, the simulator's step and metrics): every metric side by side (printed with
//! `--nocapture`), within 1 % except where a metric is ill-conditioned (see [`tolerance`]).

use twinrotor_core::fuzzy::FuzzyController;
use twinrotor_plant::Trms;
use twinrotor_sim::controllers::Arith;
use twinrotor_sim::metrics::AxisMetrics;
use twinrotor_sim::report::axis_metrics_of;
use twinrotor_sim::run::{RunOptions, run};
use twinrotor_sim::scenario::{PlantKind, find};
use twinrotor_sim::sim::{SimConfig, Trajectory, simulate};

fn metrics(case: &str, fixed: bool) -> [AxisMetrics; 2] {
    axis_metrics_of(&trajectory(case, fixed), &find(case).unwrap())
}

/// The closed loop of `case` with `FuzzyController::taskin_fixed` (`fixed`) or `taskin`.
fn trajectory(case: &str, fixed: bool) -> Trajectory {
    let scenario = find(case).unwrap();
    let config = SimConfig::for_scenario(&scenario);
    let dt = config.dt as f32;
    if fixed {
        let mut c = FuzzyController::taskin_fixed(dt);
        simulate(&Trms::default(), [0.0; 4], &mut c, &scenario, &config)
    } else {
        let mut c = FuzzyController::taskin(dt);
        simulate(&Trms::default(), [0.0; 4], &mut c, &scenario, &config)
    }
    .unwrap()
}

/// `run --arith fixed` (the simulator's `run`, the controller built from the paper's rig file)
/// is the closed loop through `FuzzyController::taskin_fixed`, tick for tick; `--arith f32`
/// is the one through `taskin`, and the two differ.
#[test]
fn run_arith_fixed_is_the_taskin_fixed_closed_loop() {
    for case in ["taskin-case1", "taskin-case2", "taskin-case3"] {
        let ran = |arith| {
            let options = RunOptions {
                arith,
                ..RunOptions::new(PlantKind::Trms).with("fuzzy", case)
            };
            run(&options).unwrap()
        };
        let (fixed_report, fixed) = ran(Arith::Fixed);
        let (float_report, float) = ran(Arith::F32);
        assert_eq!(fixed, trajectory(case, true), "{case}: --arith fixed");
        assert_eq!(float, trajectory(case, false), "{case}: --arith f32");
        assert_ne!(fixed.command, float.command, "{case}");
        assert_eq!(fixed_report.axes, metrics(case, true), "{case}");
        assert_eq!(fixed_report.controller, "fuzzy (fixed point)");
        assert_eq!(float_report.controller, "fuzzy");
    }
}

/// The allowed relative difference of one metric (`held`: the axis has no step in the case, it
/// is held at 0 against the coupling).
///
/// - 1 % for the times, overshoot, steady-state error, MSE, IAE and IAC of a stepped axis (the
///   issue's goal); percentages also pass within 0.01 percentage points (one input step of
///   `e_N`, 6.8e-5 rad, is 0.007 % of a 1 rad step).
/// - Peak time 2 %: the peak is flat (0.1–0.3 % overshoot), so its time moves by tens of ms for
///   a change of the peak in the sixth digit.
/// - TV (total variation of the command) 6 % (measured up to 5.6 %, case 3 yaw, since the
///   scaling runs in fixed point too): the loop chatters at the command limits, and the
///   chattering pattern follows the rounding of the inputs and the output, not its accuracy.
/// - MSE and IAE of a held axis 3 %: errors of 10⁻³ rad, some tens of input steps.
fn tolerance(name: &str, held: bool) -> f64 {
    match name {
        "peak time (s)" => 0.02,
        "TV" => 0.06,
        "MSE" | "IAE" if held => 0.03,
        _ => 0.01,
    }
}

#[test]
fn fixed_fuzzy_matches_f32_on_taskin_cases_1_to_3() {
    let mut failures = Vec::new();
    for case in ["taskin-case1", "taskin-case2", "taskin-case3"] {
        let float = metrics(case, false);
        let fixed = metrics(case, true);
        for (axis, (f, q)) in ["pitch", "yaw"].iter().zip(float.iter().zip(&fixed)) {
            let held = f.time_to_90.is_none();
            for ((name, a), (_, b)) in f.named().into_iter().zip(q.named()) {
                let rel = match (a, b) {
                    (Some(a), Some(b)) if a != 0.0 => (b - a) / a.abs(),
                    (Some(a), Some(b)) => b - a,
                    _ => f64::NAN,
                };
                println!(
                    "{case} {axis:5} {name:24} f32 {a:>12.6?} fixed {b:>12.6?} Δ {:+.3} %",
                    100.0 * rel
                );
                let ok = match (a, b) {
                    (None, None) => true,
                    (Some(a), Some(b)) if name.ends_with("(%)") => {
                        (b - a).abs() <= (0.01 * a.abs()).max(0.01)
                    }
                    (Some(a), Some(b)) => (b - a).abs() <= tolerance(name, held) * a.abs(),
                    _ => false,
                };
                if !ok {
                    failures.push(format!("{case} {axis} {name}: f32 {a:?}, fixed {b:?}"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
