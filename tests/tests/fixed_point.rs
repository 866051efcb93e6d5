//! The fixed-point fuzzy controller against the `f32` one on Taskin's cases 1–3 (nonlinear
//! TRMS, the simulator's step and metrics): every metric side by side (printed with
//! `--nocapture`), within 1 % except where a metric is ill-conditioned (see [`tolerance`]).

use twinrotor_core::fuzzy::FuzzyController;
use twinrotor_sim::controllers::Arith;
use twinrotor_sim::metrics::AxisMetrics;
use twinrotor_sim::report::axis_metrics_of;
use twinrotor_sim::run::{RunOptions, run};
use twinrotor_sim::scenario::{PlantKind, find};
use twinrotor_sim::sim::{SimConfig, Trajectory, simulate};

fn metrics(case: &str, fixed: bool) -> [AxisMetrics; 2] {
    axis_metrics_of(&trajectory(case, fixed), &find(case).unwrap())
}

/// The closed loop of `case` with Taskin's fuzzy controller in fixed point (`fixed`) or `f32`.
fn trajectory(case: &str, fixed: bool) -> Trajectory {
    let scenario = find(case).unwrap();
    let config = SimConfig::for_scenario(&scenario);
    let dt = config.dt as f32;
    if fixed {
        let mut c = FuzzyController::new(
            dt,
            twinrotor_core::fuzzy::TaskinFixed,
            twinrotor_rig::papers::taskin_fuzzy(),
        );
        simulate(
            &twinrotor_rig::papers::taskin_trms(),
            [0.0; 4],
            &mut c,
            &scenario,
            &config,
        )
    } else {
        let mut c = FuzzyController::new(
            dt,
            twinrotor_core::fuzzy::Taskin,
            twinrotor_rig::papers::taskin_fuzzy(),
        );
        simulate(
            &twinrotor_rig::papers::taskin_trms(),
            [0.0; 4],
            &mut c,
            &scenario,
            &config,
        )
    }
    .unwrap()
}

/// `run --arith fixed` (the simulator's `run`, the controller built from the paper's rig file)
/// is the closed loop through `FuzzyController<TaskinFixed>`, tick for tick; `--arith f32`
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
///   scaling runs in fixed point too): the command chatters (about 2.2 V per period on pitch,
///   mostly inside the limits), and the chattering follows the rounding of the inputs and the
///   output: the formats' resolution alone moves the TV by more than 1 %
///   ([`fuzzy_metrics_move_by_more_than_1_percent_at_the_formats_resolution`]).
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

/// Taskin's `f32` system with its inputs rounded to the fixed-point system's `I2F14` and its
/// output to Q15: the resolution of the fixed-point formats, with nothing else of its
/// arithmetic.
#[derive(Clone, Copy)]
struct RoundedTaskin;

impl twinrotor_core::fuzzy::FuzzySystem for RoundedTaskin {
    type Format = twinrotor_core::fuzzy::Float;
    fn evaluate(&self, inputs: [f32; 3]) -> f32 {
        let round = |x: f32, frac: i32| {
            let scale = 2f64.powi(frac);
            ((f64::from(x) * scale).round() / scale) as f32
        };
        let inputs = inputs.map(|x| round(x.clamp(-1.0, 1.0), 14));
        round(twinrotor_core::fuzzy::TASKIN_FIS.evaluate(inputs), 15)
    }
}

/// Why some fuzzy metrics cannot agree within 1 %: the `f32` controller whose fuzzy system only
/// rounds its inputs and output to the fixed-point formats (16-bit values, what the
/// fixed-point system's 16 × 16-bit products take) already moves Taskin case 1's yaw TV and
/// steady-state error by more than 1 % (measured −2.4 % and +1.9 %). Printed with
/// `--nocapture`.
#[test]
fn fuzzy_metrics_move_by_more_than_1_percent_at_the_formats_resolution() {
    let case = "taskin-case1";
    let scenario = find(case).unwrap();
    let config = SimConfig::for_scenario(&scenario);
    let mut rounded = FuzzyController::new(
        config.dt as f32,
        RoundedTaskin,
        twinrotor_rig::papers::taskin_fuzzy(),
    );
    let rounded = axis_metrics_of(
        &simulate(
            &twinrotor_rig::papers::taskin_trms(),
            [0.0; 4],
            &mut rounded,
            &scenario,
            &config,
        )
        .unwrap(),
        &scenario,
    );
    let float = metrics(case, false);
    let change = |a: f64, b: f64| (b - a) / a;
    for (axis, (f, r)) in ["pitch", "yaw"].iter().zip(float.iter().zip(&rounded)) {
        println!(
            "{axis}: TV {:+.2} %, steady-state error {:+.2} %",
            100.0 * change(f.tv, r.tv),
            100.0
                * change(
                    f.steady_state_error_pct.unwrap(),
                    r.steady_state_error_pct.unwrap()
                )
        );
    }
    let sse = |m: &AxisMetrics| m.steady_state_error_pct.unwrap();
    let (f, r) = (&float[1], &rounded[1]);
    assert!(change(f.tv, r.tv).abs() > 0.01, "yaw TV");
    assert!(
        change(sse(f), sse(r)).abs() > 0.01,
        "yaw steady-state error"
    );
}

/// The inputs a [`LoggedTaskin`] was evaluated at.
static LOGGED: std::sync::Mutex<Vec<[f32; 3]>> = std::sync::Mutex::new(Vec::new());

/// Taskin's `f32` system, recording its inputs in [`LOGGED`].
#[derive(Clone, Copy)]
struct LoggedTaskin;

impl twinrotor_core::fuzzy::FuzzySystem for LoggedTaskin {
    type Format = twinrotor_core::fuzzy::Float;
    fn evaluate(&self, inputs: [f32; 3]) -> f32 {
        LOGGED.lock().unwrap().push(inputs);
        twinrotor_core::fuzzy::TASKIN_FIS.evaluate(inputs)
    }
}

/// The fixed-point system against the `f32` one at every input of the `f32` closed loop of
/// Taskin case 1: each difference within [`FixedFis::evaluate_with_bound`]'s bound, and their
/// RMS (measured 2.1 × 10⁻⁵, units of `u_N`) and largest value (2.4 × 10⁻⁴), with the share of
/// evaluations inside the command limits (97.8 %), printed with `--nocapture`.
///
/// [`FixedFis::evaluate_with_bound`]: twinrotor_core::fuzzy::FixedFis::evaluate_with_bound
#[test]
fn fixed_system_is_within_its_bound_along_the_closed_loop() {
    use twinrotor_core::fuzzy::{TASKIN_FIS, TASKIN_FIS_FIXED};
    let scenario = find("taskin-case1").unwrap();
    let config = SimConfig::for_scenario(&scenario);
    LOGGED.lock().unwrap().clear();
    let mut c = FuzzyController::new(
        config.dt as f32,
        LoggedTaskin,
        twinrotor_rig::papers::taskin_fuzzy(),
    );
    simulate(
        &twinrotor_rig::papers::taskin_trms(),
        [0.0; 4],
        &mut c,
        &scenario,
        &config,
    )
    .unwrap();
    let inputs = LOGGED.lock().unwrap().clone();
    let (mut squares, mut largest, mut inside) = (0f64, 0f64, 0usize);
    for (i, x) in inputs.iter().enumerate() {
        let float = TASKIN_FIS.evaluate(*x);
        let (fixed, bound) = TASKIN_FIS_FIXED.evaluate_with_bound(*x);
        let error = f64::from(fixed) - f64::from(float);
        assert!(error.abs() <= f64::from(bound), "{x:?}: {error} > {bound}");
        squares += error * error;
        largest = largest.max(error.abs());
        // Calls alternate pitch, yaw; the limits are SF₄ u_N = ±24 V and ±15 V.
        let limit = if i % 2 == 0 { 24.0 } else { 15.0 };
        inside += usize::from(4000.0 * float.abs() < limit);
    }
    let rms = (squares / inputs.len() as f64).sqrt();
    println!(
        "{} evaluations: RMS {rms:.2e}, largest {largest:.2e}, {:.1} % inside the limits",
        inputs.len(),
        100.0 * inside as f64 / inputs.len() as f64
    );
    assert!(rms < 3e-5, "{rms}");
}
