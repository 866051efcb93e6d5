//! The fixed-point fuzzy controller against the `f32` one on Taskin's cases 1–3 (nonlinear
//! TRMS, the simulator's step and metrics): every metric side by side (printed with
//! `--nocapture`), within 1 % except where a metric is ill-conditioned (see [`tolerance`]).

use twinrotor_core::fuzzy::FuzzyController;
use twinrotor_plant::Trms;
use twinrotor_sim::metrics::AxisMetrics;
use twinrotor_sim::report::axis_metrics_of;
use twinrotor_sim::scenario::find;
use twinrotor_sim::sim::{SimConfig, simulate};

fn metrics(case: &str, fixed: bool) -> [AxisMetrics; 2] {
    let scenario = find(case).unwrap();
    let config = SimConfig::for_scenario(&scenario);
    let dt = config.dt as f32;
    let traj = if fixed {
        let mut c = FuzzyController::taskin_fixed(dt);
        simulate(&Trms::default(), [0.0; 4], &mut c, &scenario, &config)
    } else {
        let mut c = FuzzyController::taskin(dt);
        simulate(&Trms::default(), [0.0; 4], &mut c, &scenario, &config)
    }
    .unwrap();
    axis_metrics_of(&traj, &scenario)
}

/// `(name, value)` of every metric of one axis.
fn named(m: &AxisMetrics) -> [(&'static str, Option<f64>); 11] {
    [
        ("rise time (s)", m.rise_time),
        ("time to 90 % (s)", m.time_to_90),
        ("overshoot (%)", m.overshoot_pct),
        ("peak time (s)", m.peak_time),
        ("2 % settling (s)", m.settling_time_2),
        ("5 % settling (s)", m.settling_time_5),
        ("steady-state error (%)", m.steady_state_error_pct),
        ("MSE", Some(m.mse)),
        ("IAE", Some(m.iae)),
        ("IAC", Some(m.iac)),
        ("TV", Some(m.tv)),
    ]
}

/// The allowed relative difference of one metric (`held`: the axis has no step in the case, it
/// is held at 0 against the coupling).
///
/// - 1 % for the times, overshoot, steady-state error, MSE, IAE and IAC of a stepped axis (the
///   issue's goal); percentages also pass within 0.01 percentage points (one input step of
///   `e_N`, 6.8e-5 rad, is 0.007 % of a 1 rad step).
/// - Peak time 2 %: the peak is flat (0.1–0.3 % overshoot), so its time moves by tens of ms for
///   a change of the peak in the sixth digit.
/// - TV (total variation of the command) 5 % (measured up to 4.1 %): the loop chatters at the
///   command limits, and the chattering pattern follows the output's rounding, not its
///   accuracy.
/// - MSE and IAE of a held axis 3 %: errors of 10⁻³ rad, some tens of input steps.
fn tolerance(name: &str, held: bool) -> f64 {
    match name {
        "peak time (s)" => 0.02,
        "TV" => 0.05,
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
            for ((name, a), (_, b)) in named(f).into_iter().zip(named(q)) {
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
