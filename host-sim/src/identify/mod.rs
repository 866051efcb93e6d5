//! Identification: fit chosen physical parameters of a plant model to a logged experiment.
//!
//! The method is output error: the logged commands are played through the nonlinear plant
//! model (held over each period, RK4, as the simulator does) from rest at the logged initial
//! angles, and Levenberg–Marquardt (the `levenberg-marquardt` crate) minimises the squared
//! difference between the model's and the measured angles. Each axis' residuals are divided by
//! the standard deviation of its measured angle, so both axes count alike whatever their range.
//!
//! Parameters are fitted as log factors of their start values, `p = p_start · exp(z)`: every
//! unknown then has the same scale whatever its magnitude (the TRAS's `a1` is 3·10⁻⁶, its `l_t`
//! 0.2), and a parameter keeps its sign. A rotor curve (`f_h`, …) is fitted as one factor on the
//! whole curve, as `robust` perturbs it. The two initial angles are fitted too (a noisy first
//! sample would otherwise bias the yaw, which integrates). Standard errors come from the
//! Jacobian at the optimum: `cov(z) = σ² (JᵀJ)⁻¹` with `σ² = |r|² / (m − n)`; a factor's standard
//! error is that of `z` times the factor (first order), which is also the relative standard error
//! of the parameter. The fit quality per axis is the normalised RMS error
//! `NRMSE = RMS(model − measured) / std(measured)` (0 = perfect, 1 = no better than the mean).
//!
//! Not every set of parameters is identifiable from angles alone: the TRMS pitch equation is
//! unchanged when `J_p`, every `K`, `B_p` and `m g l` scale together, so at least one of the
//! mass, the arm or an inertia must be known (weighed, measured); likewise the TRAS thrust arm
//! and thrust curve enter only as their product. A fit of such a set stops with the singular
//! `JᵀJ` named.

mod log;

pub use log::{ExperimentLog, LogError, MAX_ROWS, MIN_ROWS};

use std::sync::atomic::{AtomicUsize, Ordering};

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use rayon::prelude::*;
use twinrotor_plant::{Plant, step_zoh};

use crate::run::PlantModel;

/// Most Levenberg–Marquardt iterations (each is one Jacobian: parameters + 2 simulations).
/// The work of a fit is also bounded by [`crate::sim::MAX_RK4_STEPS`] RK4 steps in all.
pub const MAX_ITERATIONS: usize = 1000;
/// A factor may move at most this far from its start (×/÷ 20): a fit that wants more is not
/// a refinement of the start rig and stops there, as does a model that diverges.
const MAX_LOG_FACTOR: f64 = 3.0;
/// Weighted residual that stands for a diverged model or an out-of-range factor.
const PENALTY: f64 = 1e3;
/// Finite-difference step of the Jacobian: log factor, and rad for the initial angles.
const STEP: f64 = 1e-7;

/// What to fit and how long to try.
#[derive(Clone, Debug, PartialEq)]
pub struct FitOptions {
    /// Keys of the fitted parameters (the plant's physical parameter names).
    pub keys: Vec<String>,
    /// Most Levenberg–Marquardt iterations.
    pub max_iterations: usize,
    /// RK4 steps per logged period.
    pub substeps: u32,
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

/// The result of a fit.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// The fitted parameters, in the order asked for.
    pub parameters: Vec<FittedParameter>,
    /// The fitted initial angles, rad.
    pub initial_angles: [f64; 2],
    /// Normalised RMS error per axis with the start model.
    pub nrmse_start: [f64; 2],
    /// Normalised RMS error per axis with the fitted model.
    pub nrmse: [f64; 2],
    /// Model simulations run.
    pub simulations: usize,
    /// Why Levenberg–Marquardt stopped.
    pub termination: String,
    /// Whether it stopped on a convergence criterion.
    pub converged: bool,
    /// The start model with the fitted factors applied.
    pub model: PlantModel,
}

/// Why a fit could not start or gave no answer: the one-line reason, naming the parameters.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    /// The options, the log or the fit's outcome was rejected.
    #[error("{0}")]
    Invalid(String),
}

/// Fit `options.keys` of `start` to `log`.
pub fn identify(
    start: &PlantModel,
    log: &ExperimentLog,
    options: &FitOptions,
) -> Result<Fit, IdentifyError> {
    if start.kind() != log.plant {
        return Err(IdentifyError::Invalid(format!(
            "the log is of the {}, the rig of the {}",
            log.plant.name(),
            start.kind().name()
        )));
    }
    check_keys(start, &options.keys)?;
    let rows = log.len();
    if rows < MIN_ROWS
        || log
            .command
            .iter()
            .chain(&log.measured[1..])
            .any(|v| v.len() != rows)
        || !(log.dt.is_finite() && log.dt > 0.0)
    {
        return Err(IdentifyError::Invalid(format!(
            "the log needs at least {MIN_ROWS} rows, as many commands as angles and a positive \
             period"
        )));
    }
    if !(1..=MAX_ITERATIONS).contains(&options.max_iterations) {
        return Err(IdentifyError::Invalid(format!(
            "iterations must be between 1 and {MAX_ITERATIONS}, got {}",
            options.max_iterations
        )));
    }
    if !(1..=crate::sim::MAX_SUBSTEPS).contains(&options.substeps) {
        return Err(IdentifyError::Invalid(format!(
            "substeps must be between 1 and {}, got {}",
            crate::sim::MAX_SUBSTEPS,
            options.substeps
        )));
    }
    let n = options.keys.len();
    // Each iteration simulates the log once per unknown (the Jacobian) and about once more.
    let steps = log.len() as f64
        * f64::from(options.substeps)
        * options.max_iterations as f64
        * (n + 3) as f64;
    if steps > crate::sim::MAX_RK4_STEPS {
        return Err(IdentifyError::Invalid(format!(
            "{steps:.3e} RK4 steps (rows x substeps x iterations x (parameters + 3)) exceed the \
             maximum {:e}: use fewer iterations, substeps or parameters, or a shorter log",
            crate::sim::MAX_RK4_STEPS
        )));
    }
    let weights = log.measured.each_ref().map(|m| 1.0 / std_dev(m).max(1e-3));
    let mut x0 = vec![0.0; n + 2];
    x0[n] = log.measured[0][0];
    x0[n + 1] = log.measured[1][0];
    let x_start = DVector::from_vec(x0);
    let mut problem = Problem {
        start: *start,
        keys: options.keys.clone(),
        log,
        weights,
        substeps: options.substeps,
        x: x_start.clone(),
        residuals: DVector::zeros(0),
        best: (f64::INFINITY, x_start.clone()),
        simulations: AtomicUsize::new(0),
        jacobians: AtomicUsize::new(0),
        max_jacobians: options.max_iterations,
    };
    problem.set_params(&x_start);
    let nrmse_start = problem.nrmse();
    // Stop when the cost or the step changes by less than 1e-12 relative (noise-free logs fit
    // to rounding), or at the iteration limit (the Jacobian then answers None).
    let (mut problem, report) = LevenbergMarquardt::new()
        .with_ftol(1e-12)
        .with_xtol(1e-12)
        .with_gtol(1e-12)
        // Rejected steps cost a simulation each: at most 10 per iteration on average.
        .with_patience(10 * options.max_iterations)
        .minimize(problem);
    // The problem holds the last evaluated point, which may be a rejected step.
    let best = problem.best.1.clone();
    problem.set_params(&best);
    if problem.residuals.iter().any(|&r| r.abs() >= PENALTY) {
        return Err(IdentifyError::Invalid(
            "the fit left the range of a sensible model (a factor beyond x/÷ 20 of its start or \
             a diverging simulation): start from a closer rig or fit fewer parameters"
                .into(),
        ));
    }
    let jacobian = problem.jacobian_here().ok_or_else(|| {
        IdentifyError::Invalid("the Jacobian at the optimum is not finite".into())
    })?;
    let m = problem.residuals.len();
    let dof = m.saturating_sub(n + 2).max(1) as f64;
    let sigma2 = problem.residuals.norm_squared() / dof;
    check_identifiable(&jacobian, &options.keys)?;
    let jtj = jacobian.transpose() * &jacobian;
    let inverse = jtj.cholesky().map(|c| c.inverse()).ok_or_else(|| {
        IdentifyError::Invalid(format!(
            "JᵀJ is singular: {} cannot all be told apart from this log (see `identify --help`)",
            options.keys.join(", ")
        ))
    })?;
    let parameters = options
        .keys
        .iter()
        .enumerate()
        .map(|(j, key)| {
            let factor = problem.x[j].exp();
            FittedParameter {
                key: key.clone(),
                factor,
                std_error: factor * (sigma2 * inverse[(j, j)]).max(0.0).sqrt(),
            }
        })
        .collect();
    let termination = match &report.termination {
        TerminationReason::User("jacobian") => {
            format!("iteration limit ({}) reached", options.max_iterations)
        }
        TerminationReason::Converged { ftol: true, .. } => {
            "the cost changed by less than 1e-12 relative".into()
        }
        TerminationReason::Converged { .. } => "the step was below 1e-12 relative".into(),
        TerminationReason::ResidualsZero => "the residuals are zero".into(),
        TerminationReason::Orthogonal => "the gradient vanished".into(),
        other => format!("{other:?}"),
    };
    Ok(Fit {
        parameters,
        initial_angles: [problem.x[n], problem.x[n + 1]],
        nrmse_start,
        nrmse: problem.nrmse(),
        simulations: problem.simulations.load(Ordering::Relaxed),
        converged: report.termination.was_successful(),
        termination,
        model: problem.model_at(problem.x.as_slice()),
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
    match model {
        PlantModel::Trms(p) => {
            let [a, b] = initial_angles;
            run_log(p, [a, b, 0.0, 0.0], log, substeps)
        }
        PlantModel::Tras(p) => {
            let [a, b] = initial_angles;
            run_log(p, [a, 0.0, 0.0, b, 0.0, 0.0], log, substeps)
        }
    }
}

fn run_log<const N: usize, P: Plant<N>>(
    plant: &P,
    x0: [f64; N],
    log: &ExperimentLog,
    substeps: u32,
) -> [Vec<f64>; 2] {
    let rows = log.len();
    let mut out = [Vec::with_capacity(rows), Vec::with_capacity(rows)];
    let mut x = x0;
    for k in 0..rows {
        let angles = plant.angles(&x);
        out[0].push(angles[0]);
        out[1].push(angles[1]);
        let u = [log.command[0][k], log.command[1][k]];
        x = step_zoh(plant, &x, &u, &[0.0; 2], log.dt, substeps);
        if !x.iter().all(|v| v.is_finite()) {
            // Diverged: the rest of the run is undefined.
            for axis in &mut out {
                axis.resize(rows, f64::NAN);
            }
            break;
        }
    }
    out
}

/// The keys must be physical parameters of the plant, each once.
fn check_keys(start: &PlantModel, keys: &[String]) -> Result<(), IdentifyError> {
    let names = start.physical_names();
    if keys.is_empty() {
        return Err(IdentifyError::Invalid("no parameter to fit".into()));
    }
    for (i, key) in keys.iter().enumerate() {
        if !names.contains(&key.as_str()) {
            return Err(IdentifyError::Invalid(format!(
                "cannot fit '{key}': the {}'s [plant] parameters are {}",
                start.kind().name(),
                names.join(", ")
            )));
        }
        if keys[..i].contains(key) {
            return Err(IdentifyError::Invalid(format!("'{key}' is listed twice")));
        }
    }
    // A log factor cannot move a parameter whose start value is 0.
    for key in keys {
        let mut doubled = *start;
        doubled.scale_physical(|name| if name == key { 2.0 } else { 1.0 });
        if doubled == *start {
            return Err(IdentifyError::Invalid(format!(
                "cannot fit '{key}': its start value is 0 (the fit scales the start value)"
            )));
        }
    }
    Ok(())
}

/// Smallest ratio of the least to the largest singular value of the column-normalised
/// Jacobian for which the parameters count as told apart: below it, one combination of them
/// moves the angles a million times less than another, and noise decides its value.
const MIN_SINGULAR_RATIO: f64 = 1e-6;

/// One line naming the parameters that only a combination of is seen, if there are such.
fn check_identifiable(jacobian: &DMatrix<f64>, keys: &[String]) -> Result<(), IdentifyError> {
    let mut normalised = jacobian.clone();
    let mut norms = Vec::with_capacity(jacobian.ncols());
    for mut column in normalised.column_iter_mut() {
        let norm = column.norm();
        if norm > 0.0 {
            column /= norm;
        }
        norms.push(if norm > 0.0 { norm } else { 1.0 });
    }
    let svd = normalised.svd(false, true);
    let (Some(v_t), Some(max)) = (
        svd.v_t,
        svd.singular_values.iter().copied().reduce(f64::max),
    ) else {
        return Err(IdentifyError::Invalid(
            "the singular value decomposition of the Jacobian failed".into(),
        ));
    };
    let Some((weakest, &min)) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
    else {
        return Ok(());
    };
    if min > MIN_SINGULAR_RATIO * max {
        return Ok(());
    }
    // The unseen direction in the fitted log factors (undo the column scaling), and the
    // parameters with a visible share in it.
    let direction: Vec<f64> = (0..keys.len())
        .map(|j| v_t[(weakest, j)] / norms[j])
        .collect();
    let largest = direction.iter().fold(0.0, |m: f64, d| m.max(d.abs()));
    let involved: Vec<&str> = keys
        .iter()
        .zip(&direction)
        .filter(|(_, d)| d.abs() > 0.1 * largest)
        .map(|(k, _)| k.as_str())
        .collect();
    let involved = if involved.is_empty() {
        "the initial angles".to_string()
    } else {
        involved.join(", ")
    };
    Err(IdentifyError::Invalid(format!(
        "not identifiable from this log: {involved} change the angles only together (singular \
         values {min:.1e} vs {max:.1e}); fix one of them at a measured value or excite the rig more"
    )))
}

fn std_dev(v: &[f64]) -> f64 {
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<f64>() / n;
    (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n).sqrt()
}

/// The least-squares problem: parameters `[z_1 … z_n, angle_0, angle_1]`.
struct Problem<'a> {
    start: PlantModel,
    keys: Vec<String>,
    log: &'a ExperimentLog,
    weights: [f64; 2],
    substeps: u32,
    x: DVector<f64>,
    residuals: DVector<f64>,
    /// The lowest cost seen and where.
    best: (f64, DVector<f64>),
    simulations: AtomicUsize,
    jacobians: AtomicUsize,
    max_jacobians: usize,
}

impl Problem<'_> {
    fn model_at(&self, x: &[f64]) -> PlantModel {
        let mut model = self.start;
        model.scale_physical(|name| {
            self.keys
                .iter()
                .position(|k| k == name)
                .and_then(|j| x.get(j))
                .map_or(1.0, |z| z.exp())
        });
        model
    }

    /// Weighted residuals `[axis 0 rows…, axis 1 rows…]` at `x`.
    fn residuals_at(&self, x: &[f64]) -> DVector<f64> {
        let rows = self.log.len();
        let n = self.keys.len();
        let penalty = || DVector::from_element(2 * rows, PENALTY);
        if x[..n]
            .iter()
            .any(|z| z.is_nan() || z.abs() > MAX_LOG_FACTOR)
        {
            return penalty();
        }
        self.simulations.fetch_add(1, Ordering::Relaxed);
        let angles = [x[n], x[n + 1]];
        let model = simulate(&self.model_at(x), self.log, angles, self.substeps);
        let mut r = DVector::zeros(2 * rows);
        for axis in 0..2 {
            for k in 0..rows {
                let e = (model[axis][k] - self.log.measured[axis][k]) * self.weights[axis];
                if !e.is_finite() {
                    return penalty();
                }
                r[axis * rows + k] = e;
            }
        }
        r
    }

    /// Residuals are weighted by 1/std(measured) (floored at 1 mrad): their RMS per axis is
    /// the NRMSE.
    fn nrmse(&self) -> [f64; 2] {
        let rows = self.log.len();
        core::array::from_fn(|axis| {
            let e = self.residuals.rows(axis * rows, rows);
            (e.norm_squared() / rows as f64).sqrt()
        })
    }

    /// Forward differences at the current point, one simulation per parameter (in parallel).
    fn jacobian_here(&self) -> Option<DMatrix<f64>> {
        let p = self.x.len();
        let columns: Vec<DVector<f64>> = (0..p)
            .into_par_iter()
            .map(|j| {
                let mut x = self.x.clone();
                x[j] += STEP;
                (self.residuals_at(x.as_slice()) - &self.residuals) / STEP
            })
            .collect();
        let jacobian = DMatrix::from_columns(&columns);
        jacobian.iter().all(|v| v.is_finite()).then_some(jacobian)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x.copy_from(x);
        self.residuals = self.residuals_at(x.as_slice());
        let cost = self.residuals.norm_squared();
        if cost < self.best.0 {
            self.best = (cost, x.clone());
        }
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        Some(self.residuals.clone())
    }

    /// [`Problem::jacobian_here`], `None` (stop) after `max_jacobians` of them.
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        if self.jacobians.fetch_add(1, Ordering::Relaxed) >= self.max_jacobians {
            return None;
        }
        self.jacobian_here()
    }
}
