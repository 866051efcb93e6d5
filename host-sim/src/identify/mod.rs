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
//!    fitted, started from stage 1's result: the efficient fit (no nuisance unknowns), whose
//!    values and standard errors are reported.
//!
//! Each axis' residuals are divided by the standard deviation of its readings (the residual
//! RMS per axis is then the NRMSE). The readings are compared through the sensor model
//! ([`sensor`]: a truncating counter's readings are half a count low on average). Standard
//! errors: [`uncertainty`]. The result is accepted only if it passes the checks of
//! [`checks`]: the parameters told apart, none at its bound, each determined, converged, the
//! NRMSE of each axis below its limit. Otherwise [`Fit::verdict`] names the cause.

mod checks;
mod lm;
mod log;
mod problems;
mod replay;
pub mod sensor;
mod uncertainty;
pub mod unknowns;
mod validate;

pub use checks::{Failure, Thresholds};
pub use log::{ExperimentLog, LogError, MAX_ROWS, MIN_ROWS};
pub use sensor::{AxisSensor, Readings};
pub use unknowns::Estimate;
pub use validate::{Validation, validate};

use nalgebra::DVector;

use crate::run::PlantModel;
use problems::{OutputError, Prepared, Shooting, rms};
use replay::{Start, replay};
use unknowns::{bounds, model_at};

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
pub(crate) const LOCAL_FIT_S: f64 = 0.05;
/// Finite-difference steps: log factor; rad; rad/s.
const STEP_FACTOR: f64 = 1e-7;
pub(crate) const STEP_ANGLE: f64 = 1e-7;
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
    /// Its value and standard error.
    pub estimate: Estimate,
}

impl FittedParameter {
    /// `(fitted ÷ start, its standard error)` of a physical parameter; `None` for a motor lag.
    pub fn factor(&self) -> Option<(f64, f64)> {
        match self.estimate {
            Estimate::Factor { factor, std_error } => Some((factor, std_error)),
            Estimate::Lag { .. } => None,
        }
    }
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
    /// The fitted values at its end, in the order of the keys (standard errors infinite where
    /// the Jacobian is singular).
    pub estimates: Vec<Estimate>,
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
    /// The start model with the fitted values applied.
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
    let (shooting, layout, x0) = Shooting::new(start, keys, &data, options.substeps);
    let (lower, upper) = bounds(start, keys, 0);
    let mut steps = vec![STEP_FACTOR; n];
    steps.extend([STEP_ANGLE, STEP_ANGLE, STEP_RATE, STEP_RATE]);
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
    // A stage whose replay diverged from its start: the fit gives no answer.
    let diverged = |stages: Vec<StageReport>, simulations: usize, stage: &str| {
        Ok(failed(
            start,
            keys,
            sensors,
            nrmse_start,
            stages,
            simulations,
            Failure::Diverged {
                stage: stage.into(),
            },
        ))
    };
    let (z1, angles1) = match lm::minimise(&shooting, &layout, &x0, &settings) {
        Ok(out) => {
            simulations += out.evaluations;
            stages.push(StageReport {
                estimates: estimates_of(start, keys, &out.x[..n], &out.jacobian, &out.residuals),
                name: format!(
                    "multiple shooting, {} segments of {} s",
                    shooting.segments(),
                    shooting.length() as f64 * log.dt
                ),
                iterations: out.iterations,
                replays: out.evaluations,
                converged: out.stop == lm::Stop::Converged,
                nrmse: rms(&out.residuals),
            });
            (out.x[..n].to_vec(), [out.x[n], out.x[n + 1]])
        }
        Err(_) => return diverged(stages, simulations, "multiple shooting"),
    };

    // Stage 2: output error over the whole log.
    let whole = OutputError {
        start: *start,
        keys,
        data: &data,
        substeps: options.substeps,
    };
    let (lower, upper) = bounds(start, keys, 2);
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
            return diverged(
                stages,
                simulations,
                "output error from the multiple-shooting result",
            );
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
    let estimates = estimates_of(start, keys, &out.x[..n], &out.jacobian, &out.residuals);
    stages.push(StageReport {
        estimates: estimates.clone(),
        name: "output error, whole log from rest".into(),
        iterations: out.iterations,
        replays: out.evaluations,
        converged,
        nrmse,
    });
    let parameters: Vec<FittedParameter> = keys
        .iter()
        .zip(&estimates)
        .map(|(key, &estimate)| FittedParameter {
            key: key.clone(),
            estimate,
        })
        .collect();
    let covariance = uncertainty::covariance(&out.jacobian, &out.residuals);
    let verdict = checks::verdict(&checks::Outcome {
        start,
        keys,
        estimates: &estimates,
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

/// The values at unknowns `z` of `keys` and their standard errors from a stage's Jacobian
/// and residuals.
fn estimates_of(
    start: &PlantModel,
    keys: &[String],
    z: &[f64],
    jacobian: &nalgebra::DMatrix<f64>,
    residuals: &DVector<f64>,
) -> Vec<Estimate> {
    let covariance = uncertainty::covariance(jacobian, residuals);
    keys.iter()
        .zip(z)
        .enumerate()
        .map(|(j, (key, &z))| {
            let se = covariance
                .as_ref()
                .map_or(f64::INFINITY, |c| c[(j, j)].max(0.0).sqrt());
            Estimate::of(start, key, z, se)
        })
        .collect()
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
                estimate: Estimate::unchanged(start, k),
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
