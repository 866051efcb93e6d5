//! Identification: fit chosen physical parameters of a plant model to a logged experiment, or
//! say why not (docs/identification.md).
//!
//! The method, in two stages, both Levenberg–Marquardt ([`lm`]) over the log factors of the
//! fitted parameters, `p = p_start · e^z` (every unknown on the same scale whatever its
//! magnitude, and of fixed sign; a rotor curve is one factor on the whole curve):
//!
//! 1. **Multiple shooting** (prediction error on short segments): the log is cut into
//!    [`SEGMENT_S`]-long segments; each is replayed through the model from its own initial
//!    angles and rates, which are unknowns of the fit too (started from a local quadratic fit
//!    of the readings). A model far from the rig cannot drift away from the data over a
//!    segment, so this stage converges from far off (the whole-log replay of a model 8 % off
//!    may fly over the top of the TRMS and never recover).
//! 2. **Output error** (simulation error) over the whole log from rest, the initial angles
//!    fitted, started from stage 1's result: the unbiased, efficient fit whose standard errors
//!    are reported.
//!
//! Each axis' residuals are divided by the standard deviation of its readings (the residual
//! RMS per axis is then the NRMSE). The readings are compared through the sensor model
//! ([`sensor`]: a truncating counter's readings are half a count low on average). Standard
//! errors: [`uncertainty`]. The result is accepted only if it passes the checks of
//! [`checks`]: converged, no factor at its bound, every parameter told apart and determined,
//! the NRMSE of each axis below its limit. Otherwise [`Fit::verdict`] names the cause.

mod checks;
mod lm;
mod log;
mod replay;
pub mod sensor;
mod uncertainty;

pub use checks::{Failure, Thresholds};
pub use log::{ExperimentLog, LogError, MAX_ROWS, MIN_ROWS};
pub use sensor::{AxisSensor, Readings};

use nalgebra::DVector;

use crate::run::PlantModel;
use replay::{SegmentStart, Start, local_state, replay};

/// Most Levenberg–Marquardt iterations per stage (each is one Jacobian: one model replay per
/// unknown). The work of a fit is also bounded by [`crate::sim::MAX_RK4_STEPS`] RK4 steps.
pub const MAX_ITERATIONS: usize = 1000;
/// A factor may move at most this far from its start, ×/÷ 20 (`ln 20`): a fit that wants more
/// is not a refinement of the start rig; one that ends there fails ([`Failure::AtBound`]).
pub const MAX_LOG_FACTOR: f64 = 2.995_732_273_553_991;
/// Length of a multiple-shooting segment, s: several of the TRMS's time constants (≈ 0.1 s
/// pitch, 0.25 s yaw), short enough that a model 25 % off stays near the data over it.
pub const SEGMENT_S: f64 = 1.0;
/// Half-width of the local fit that starts a segment's angles and rates, s.
const LOCAL_FIT_S: f64 = 0.05;
/// Finite-difference steps: log factor; rad; rad/s.
const STEP_FACTOR: f64 = 1e-7;
const STEP_ANGLE: f64 = 1e-7;
const STEP_RATE: f64 = 1e-6;

/// What to fit and how.
#[derive(Clone, Debug, PartialEq)]
pub struct FitOptions {
    /// Keys of the fitted parameters (the plant's physical parameter names).
    pub keys: Vec<String>,
    /// Most Levenberg–Marquardt iterations per stage.
    pub max_iterations: usize,
    /// RK4 steps per logged period.
    pub substeps: u32,
    /// What the logged angles are.
    pub readings: Readings,
    /// When a fit counts as failed.
    pub thresholds: Thresholds,
}

impl FitOptions {
    /// `keys` with the defaults: 100 iterations per stage, one RK4 step per period, the sensor
    /// model found from the log, the documented thresholds.
    pub fn new(keys: Vec<String>) -> Self {
        Self {
            keys,
            max_iterations: 100,
            substeps: 1,
            readings: Readings::Auto,
            thresholds: Thresholds::default(),
        }
    }
}

/// One fitted parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct FittedParameter {
    /// Its key.
    pub key: String,
    /// Fitted value ÷ start value.
    pub factor: f64,
    /// Standard error of `factor` (so `std_error / factor` is the relative standard error).
    pub std_error: f64,
}

/// One stage of a fit, as it ended.
#[derive(Clone, Debug, PartialEq)]
pub struct StageReport {
    /// What it was.
    pub name: String,
    /// Levenberg–Marquardt iterations (accepted steps, each followed by a Jacobian).
    pub iterations: usize,
    /// Model replays of the log.
    pub replays: usize,
    /// Whether it stopped on its convergence criterion (else at the iteration limit).
    pub converged: bool,
    /// The residual RMS per axis at its end (the NRMSE of its residuals).
    pub nrmse: [f64; 2],
    /// The fitted factors at its end, in the order of the keys.
    pub factors: Vec<f64>,
    /// Their standard errors (infinite where the Jacobian is singular).
    pub std_errors: Vec<f64>,
}

/// The result of a fit: the values, and whether they pass ([`Fit::verdict`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// The fitted parameters, in the order asked for.
    pub parameters: Vec<FittedParameter>,
    /// The fitted initial angles, rad.
    pub initial_angles: [f64; 2],
    /// Normalised RMS error per axis of the start model replayed over the whole log (infinite
    /// if it diverges).
    pub nrmse_start: [f64; 2],
    /// Normalised RMS error per axis of the fitted model over the whole log.
    pub nrmse: [f64; 2],
    /// The stages, in order.
    pub stages: Vec<StageReport>,
    /// Model replays of the log in all.
    pub simulations: usize,
    /// The sensor model of each axis.
    pub sensors: [AxisSensor; 2],
    /// The start model with the fitted factors applied.
    pub model: PlantModel,
    /// `Ok` if the fit passes every check, else the first that fails.
    pub verdict: Result<(), Failure>,
}

impl Fit {
    /// Whether the fit passes every check.
    pub fn succeeded(&self) -> bool {
        self.verdict.is_ok()
    }
}

/// Why a fit could not start: the one-line reason, naming the parameter or the log's fault.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    /// The options, the rig or the log was rejected before fitting.
    #[error("{0}")]
    Invalid(String),
}

/// The log as the fit sees it: readings moved by the sensor's mean offset, axis weights.
struct Prepared<'a> {
    log: &'a ExperimentLog,
    /// Per axis: readings − the sensor's mean offset.
    measured: [Vec<f64>; 2],
    /// Per axis: 1 / std of the readings.
    weights: [f64; 2],
}

impl<'a> Prepared<'a> {
    fn new(log: &'a ExperimentLog, sensors: &[AxisSensor; 2]) -> Self {
        let measured = [0, 1].map(|a| {
            log.measured[a]
                .iter()
                .map(|y| y - sensors[a].offset)
                .collect::<Vec<_>>()
        });
        let weights = [0, 1].map(|a| 1.0 / checks::std_dev(&measured[a]).max(1e-3));
        Self {
            log,
            measured,
            weights,
        }
    }

    /// Weighted residuals of model angles `y`, interleaved: `[row 0 axis 0, row 0 axis 1, …]`.
    fn residuals(&self, y: &[Vec<f64>; 2]) -> DVector<f64> {
        let rows = self.log.len();
        DVector::from_fn(2 * rows, |i, _| {
            let (k, a) = (i / 2, i % 2);
            (y[a][k] - self.measured[a][k]) * self.weights[a]
        })
    }
}

/// The residual RMS per axis of interleaved residuals.
fn rms(r: &DVector<f64>) -> [f64; 2] {
    let rows = (r.len() / 2).max(1) as f64;
    [0, 1].map(|a| (r.iter().skip(a).step_by(2).map(|v| v * v).sum::<f64>() / rows).sqrt())
}

/// The model for log factors `z` of `keys`.
fn model_at(start: &PlantModel, keys: &[String], z: &[f64]) -> PlantModel {
    let mut model = *start;
    model.scale_physical(|name| {
        keys.iter()
            .position(|k| k == name)
            .and_then(|j| z.get(j))
            .map_or(1.0, |z| z.exp())
    });
    model
}

/// Stage 1: `x = [z…, then per segment: angle 0, angle 1, rate 0, rate 1]`.
struct Shooting<'a> {
    start: PlantModel,
    keys: &'a [String],
    data: &'a Prepared<'a>,
    rows: Vec<usize>,
    substeps: u32,
}

impl lm::Residuals for Shooting<'_> {
    fn at(&self, x: &[f64]) -> Option<DVector<f64>> {
        let n = self.keys.len();
        let segments: Vec<SegmentStart> = self
            .rows
            .iter()
            .enumerate()
            .map(|(s, &row)| {
                let l = &x[n + 4 * s..n + 4 * s + 4];
                SegmentStart {
                    row,
                    angles: [l[0], l[1]],
                    rates: [l[2], l[3]],
                }
            })
            .collect();
        let model = model_at(&self.start, self.keys, &x[..n]);
        let y = replay(
            &model,
            self.data.log,
            &Start::Segments(&segments),
            self.substeps,
        )?;
        Some(self.data.residuals(&y))
    }
}

/// Stage 2: `x = [z…, initial angle 0, initial angle 1]`, the whole log from rest.
struct OutputError<'a> {
    start: PlantModel,
    keys: &'a [String],
    data: &'a Prepared<'a>,
    substeps: u32,
}

impl lm::Residuals for OutputError<'_> {
    fn at(&self, x: &[f64]) -> Option<DVector<f64>> {
        let n = self.keys.len();
        let model = model_at(&self.start, self.keys, &x[..n]);
        let y = replay(
            &model,
            self.data.log,
            &Start::Rest([x[n], x[n + 1]]),
            self.substeps,
        )?;
        Some(self.data.residuals(&y))
    }
}

/// Fit `options.keys` of `start` to `log`. `Err` when the fit cannot start (the options, the
/// rig or the log are unusable); otherwise the fit, whose [`Fit::verdict`] says whether it
/// passed.
pub fn identify(
    start: &PlantModel,
    log: &ExperimentLog,
    options: &FitOptions,
) -> Result<Fit, IdentifyError> {
    checks::options(start, log, options)?;
    let sensors = sensor::resolve(options.readings, start, log)?;
    checks::excitation(start, log)?;
    let data = Prepared::new(log, &sensors);
    let keys = &options.keys;
    let n = keys.len();
    let rows = log.len();
    let first = [data.measured[0][0], data.measured[1][0]];
    let nrmse_start = replay(start, log, &Start::Rest(first), options.substeps)
        .map_or([f64::INFINITY; 2], |y| rms(&data.residuals(&y)));

    // Stage 1: multiple shooting.
    let length = ((SEGMENT_S / log.dt).round() as usize).clamp(MIN_ROWS, rows);
    let seg_rows: Vec<usize> = (0..rows)
        .step_by(length)
        .filter(|&r| r == 0 || rows - r >= MIN_ROWS)
        .collect();
    let half = ((LOCAL_FIT_S / log.dt).round() as usize).max(2);
    let mut x0 = vec![0.0; n];
    for &row in &seg_rows {
        let [(a0, r0), (a1, r1)] =
            [0, 1].map(|a| local_state(&data.measured[a], log.dt, row, half));
        x0.extend([a0, a1, r0, r1]);
    }
    let blocks = seg_rows
        .iter()
        .enumerate()
        .map(|(s, &row)| {
            let end = seg_rows.get(s + 1).copied().unwrap_or(rows);
            2 * row..2 * end
        })
        .collect();
    let layout = lm::Layout {
        global: n,
        local: 4,
        blocks,
    };
    let bounds = |extra: usize| {
        let mut lower = vec![-MAX_LOG_FACTOR; n];
        let mut upper = vec![MAX_LOG_FACTOR; n];
        lower.extend(vec![f64::NEG_INFINITY; extra]);
        upper.extend(vec![f64::INFINITY; extra]);
        (lower, upper)
    };
    let (lower, upper) = bounds(0);
    let mut steps = vec![STEP_FACTOR; n];
    steps.extend([STEP_ANGLE, STEP_ANGLE, STEP_RATE, STEP_RATE]);
    let shooting = Shooting {
        start: *start,
        keys,
        data: &data,
        rows: seg_rows.clone(),
        substeps: options.substeps,
    };
    // The RK4 steps of the whole fit are bounded as a run's are: this many replays.
    let budget = (crate::sim::MAX_RK4_STEPS / (rows as f64 * f64::from(options.substeps))) as usize;
    let settings = lm::Settings {
        max_iterations: options.max_iterations,
        max_evaluations: budget,
        ftol: 1e-8,
        steps,
        lower,
        upper,
    };
    let mut stages = Vec::new();
    let mut simulations = 0;
    let (z1, angles1) = match lm::minimise(&shooting, &layout, &x0, &settings) {
        Ok(out) => {
            simulations += out.evaluations;
            let (factors, std_errors) = factors_of(&out.x[..n], &out.jacobian, &out.residuals);
            stages.push(StageReport {
                factors,
                std_errors,
                name: format!(
                    "multiple shooting, {} segments of {} s",
                    seg_rows.len(),
                    length as f64 * log.dt
                ),
                iterations: out.iterations,
                replays: out.evaluations,
                converged: out.stop == lm::Stop::Converged,
                nrmse: rms(&out.residuals),
            });
            (out.x[..n].to_vec(), [out.x[n], out.x[n + 1]])
        }
        Err(_) => {
            return Ok(failed(
                start,
                keys,
                sensors,
                nrmse_start,
                stages,
                simulations,
                Failure::Diverged {
                    stage: "multiple shooting".into(),
                },
            ));
        }
    };

    // Stage 2: output error over the whole log.
    let whole = OutputError {
        start: *start,
        keys,
        data: &data,
        substeps: options.substeps,
    };
    let (lower, upper) = bounds(2);
    let mut steps = vec![STEP_FACTOR; n];
    steps.extend([STEP_ANGLE, STEP_ANGLE]);
    let settings = lm::Settings {
        max_iterations: options.max_iterations,
        max_evaluations: budget.saturating_sub(simulations),
        ftol: 1e-10,
        steps,
        lower,
        upper,
    };
    let mut x0 = z1.clone();
    x0.extend(angles1);
    let out = match lm::minimise(&whole, &lm::Layout::global(n + 2), &x0, &settings) {
        Ok(out) => out,
        Err(_) => {
            return Ok(failed(
                start,
                keys,
                sensors,
                nrmse_start,
                stages,
                simulations,
                Failure::Diverged {
                    stage: "output error from the multiple-shooting result".into(),
                },
            ));
        }
    };
    simulations += out.evaluations;
    let nrmse = rms(&out.residuals);
    let converged = out.stop == lm::Stop::Converged;
    let not_converged = match out.stop {
        lm::Stop::Converged => None,
        lm::Stop::IterationLimit => Some(format!(
            "{} iterations (--iterations) ended it before a minimum",
            out.iterations
        )),
        lm::Stop::Budget => Some(format!(
            "it used the {:e} RK4 steps a fit may take before a minimum: use a shorter log or \
             fewer substeps",
            crate::sim::MAX_RK4_STEPS
        )),
        lm::Stop::NoJacobian => {
            Some("the model diverges next to its point (the Jacobian there is not finite)".into())
        }
    };
    let (factors, std_errors) = factors_of(&out.x[..n], &out.jacobian, &out.residuals);
    stages.push(StageReport {
        factors,
        std_errors,
        name: "output error, whole log from rest".into(),
        iterations: out.iterations,
        replays: out.evaluations,
        converged,
        nrmse,
    });
    let covariance = uncertainty::covariance(&out.jacobian, &out.residuals);
    let parameters: Vec<FittedParameter> = keys
        .iter()
        .enumerate()
        .map(|(j, key)| {
            let factor = out.x[j].exp();
            FittedParameter {
                key: key.clone(),
                factor,
                std_error: covariance
                    .as_ref()
                    .map_or(f64::INFINITY, |c| factor * c[(j, j)].max(0.0).sqrt()),
            }
        })
        .collect();
    let verdict = checks::verdict(&checks::Outcome {
        keys,
        z: &out.x[..n],
        jacobian: &out.jacobian,
        covariance: covariance.as_ref(),
        nrmse,
        not_converged: &not_converged,
        axes: log.plant.axes(),
        thresholds: &options.thresholds,
        seconds: rows as f64 * log.dt,
    });
    Ok(Fit {
        parameters,
        initial_angles: [out.x[n], out.x[n + 1]],
        nrmse_start,
        nrmse,
        stages,
        simulations,
        sensors,
        model: model_at(start, keys, &out.x[..n]),
        verdict,
    })
}

/// The factors `e^z` and their standard errors from a stage's Jacobian and residuals.
fn factors_of(
    z: &[f64],
    jacobian: &nalgebra::DMatrix<f64>,
    residuals: &DVector<f64>,
) -> (Vec<f64>, Vec<f64>) {
    let covariance = uncertainty::covariance(jacobian, residuals);
    z.iter()
        .enumerate()
        .map(|(j, z)| {
            let factor = z.exp();
            let se = covariance
                .as_ref()
                .map_or(f64::INFINITY, |c| factor * c[(j, j)].max(0.0).sqrt());
            (factor, se)
        })
        .unzip()
}

/// A fit that gave no answer: the start values, infinite errors, the failure.
fn failed(
    start: &PlantModel,
    keys: &[String],
    sensors: [AxisSensor; 2],
    nrmse_start: [f64; 2],
    stages: Vec<StageReport>,
    simulations: usize,
    failure: Failure,
) -> Fit {
    Fit {
        parameters: keys
            .iter()
            .map(|k| FittedParameter {
                key: k.clone(),
                factor: 1.0,
                std_error: f64::INFINITY,
            })
            .collect(),
        initial_angles: [0.0; 2],
        nrmse_start,
        nrmse: [f64::INFINITY; 2],
        stages,
        simulations,
        sensors,
        model: *start,
        verdict: Err(failure),
    }
}

/// How a fitted model does on another experiment (`identify --validate`).
#[derive(Clone, Debug, PartialEq)]
pub struct Validation {
    /// Normalised RMS error per axis over the whole log from rest.
    pub nrmse: [f64; 2],
    /// The initial angles fitted to it (the only unknowns), rad.
    pub initial_angles: [f64; 2],
    /// The sensor model of each axis.
    pub sensors: [AxisSensor; 2],
}

/// Replay `model` over `log` from rest, only the initial angles fitted: its NRMSE per axis.
pub fn validate(
    model: &PlantModel,
    log: &ExperimentLog,
    readings: Readings,
    substeps: u32,
) -> Result<Validation, IdentifyError> {
    checks::plant_and_size(model, log)?;
    let sensors = sensor::resolve(readings, model, log)?;
    checks::excitation(model, log)?;
    let data = Prepared::new(log, &sensors);
    struct Angles<'a> {
        model: PlantModel,
        data: &'a Prepared<'a>,
        substeps: u32,
    }
    impl lm::Residuals for Angles<'_> {
        fn at(&self, x: &[f64]) -> Option<DVector<f64>> {
            let y = replay(
                &self.model,
                self.data.log,
                &Start::Rest([x[0], x[1]]),
                self.substeps,
            )?;
            Some(self.data.residuals(&y))
        }
    }
    let problem = Angles {
        model: *model,
        data: &data,
        substeps,
    };
    let settings = lm::Settings {
        max_iterations: 50,
        max_evaluations: usize::MAX,
        ftol: 1e-10,
        steps: vec![STEP_ANGLE; 2],
        lower: vec![f64::NEG_INFINITY; 2],
        upper: vec![f64::INFINITY; 2],
    };
    let first = [data.measured[0][0], data.measured[1][0]];
    let (nrmse, initial_angles) =
        match lm::minimise(&problem, &lm::Layout::global(2), &first, &settings) {
            Ok(out) => (rms(&out.residuals), [out.x[0], out.x[1]]),
            Err(_) => ([f64::INFINITY; 2], first),
        };
    Ok(Validation {
        nrmse,
        initial_angles,
        sensors,
    })
}

/// The model's angles over the log: `model` from rest at `initial_angles`, the logged
/// commands held over each period. Non-finite once the model diverges.
pub fn simulate(
    model: &PlantModel,
    log: &ExperimentLog,
    initial_angles: [f64; 2],
    substeps: u32,
) -> [Vec<f64>; 2] {
    replay::replay_partial(model, log, &Start::Rest(initial_angles), substeps).0
}
