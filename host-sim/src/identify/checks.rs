//! What a log must show before a fit, and what a fit must show to count as an identification.

use nalgebra::DMatrix;

use crate::run::PlantModel;

use super::unknowns::{Estimate, Unknown, at_bound, unknown};
use super::{ExperimentLog, FitOptions, IdentifyError, MAX_ITERATIONS, MIN_ROWS};

/// An axis whose readings span less than this, rad, does not move (≈ 0.3°: a few counts).
pub const NO_MOTION_RAD: f64 = 0.005;
/// An axis whose readings span less than this, rad, is not excited enough to fit (≈ 1.1°).
pub const MIN_MOTION_RAD: f64 = 0.02;
/// Smallest ratio of the least to the largest singular value of the column-normalised
/// Jacobian for which the parameters count as told apart: below it, one combination of them
/// moves the angles a million times less than another, and noise decides its value.
pub const MIN_SINGULAR_RATIO: f64 = 1e-6;

/// When a fit counts as failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    /// Largest NRMSE per axis of an accepted fit (and of a validation).
    pub max_nrmse: f64,
    /// Largest relative standard error of an accepted parameter.
    pub max_relative_std_error: f64,
}

impl Default for Thresholds {
    /// NRMSE 0.05 per axis (the model's error a twentieth of the angle's spread); relative
    /// standard error 5 %.
    fn default() -> Self {
        Self {
            max_nrmse: 0.05,
            max_relative_std_error: 0.05,
        }
    }
}

/// Why a fit does not count as an identification: one line naming the cause and the parameter.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Failure {
    /// A stage's model replay diverged from its start.
    #[error("the model diverges in the {stage} stage: the start rig is too far from this rig")]
    Diverged {
        /// Which stage.
        stage: String,
    },
    /// The last stage stopped before its convergence criterion.
    #[error("the fit did not converge: {why}")]
    NotConverged {
        /// Why it stopped.
        why: String,
    },
    /// A fitted value ended at its bound.
    #[error(
        "{key} ended at its bound, {value} (the fit allows x/÷20, a motor lag up to 2 s): {why}"
    )]
    AtBound {
        /// The parameter.
        key: String,
        /// Where it ended: `x F` of the start value, or a lag in s.
        value: String,
        /// The likely reason: a log that does not determine it (the model follows the log
        /// anyway), or a rig or model too far from the start.
        why: String,
    },
    /// A combination of parameters does not change the angles.
    #[error(
        "not identifiable from this log: {keys} change the angles only together (singular \
         values {min:.1e} vs {max:.1e}); fix one of them at a measured value or excite the rig \
         more"
    )]
    Unidentifiable {
        /// The parameters of that combination.
        keys: String,
        /// The least singular value of the column-normalised Jacobian.
        min: f64,
        /// The largest.
        max: f64,
    },
    /// A parameter's standard error is too large.
    #[error(
        "{key} is not determined by this {seconds:.1} s log: its standard error is {error} (the \
         limit is {allowed}); excite the axis it acts on more, record longer, or fix it at a \
         measured value"
    )]
    Undetermined {
        /// The log's length, s.
        seconds: f64,
        /// The parameter.
        key: String,
        /// Its standard error: `P %` of its value, or a lag's in ms.
        error: String,
        /// The limit, as `error` states it.
        allowed: String,
    },
    /// An axis' NRMSE is above the limit.
    #[error(
        "the fitted model does not follow the log: NRMSE {axis} {nrmse:.3} is above {limit} (a \
         model that cannot describe the rig, or a start rig too far off)"
    )]
    Nrmse {
        /// The axis.
        axis: &'static str,
        /// Its NRMSE.
        nrmse: f64,
        /// The limit.
        limit: f64,
    },
}

/// The plant kinds agree and the log is long enough.
pub(crate) fn plant_and_size(start: &PlantModel, log: &ExperimentLog) -> Result<(), IdentifyError> {
    if start.kind() != log.plant {
        return Err(IdentifyError::Invalid(format!(
            "the log is of the {}, the rig of the {}",
            log.plant.name(),
            start.kind().name()
        )));
    }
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
    Ok(())
}

/// The options make a fit of `log` that can run.
pub(crate) fn options(
    start: &PlantModel,
    log: &ExperimentLog,
    options: &FitOptions,
) -> Result<(), IdentifyError> {
    plant_and_size(start, log)?;
    keys(start, &options.keys)?;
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
    let t = &options.thresholds;
    let positive = |v: f64| v > 0.0 && v.is_finite();
    if !(positive(t.max_nrmse) && positive(t.max_relative_std_error)) {
        return Err(IdentifyError::Invalid(
            "the NRMSE and standard-error limits must be positive".into(),
        ));
    }
    // A stage at its iteration limit: that many Jacobians of (parameters + 4) replays and
    // about one more replay each. (The fit stops at MAX_RK4_STEPS in all, wherever it is.)
    let steps = log.len() as f64
        * f64::from(options.substeps)
        * options.max_iterations as f64
        * (options.keys.len() + 5) as f64;
    if steps > crate::sim::MAX_RK4_STEPS {
        return Err(IdentifyError::Invalid(format!(
            "{steps:.3e} RK4 steps (rows x substeps x iterations x (parameters + 5)) exceed the \
             maximum {:e}: use fewer iterations, substeps or parameters, or a shorter log",
            crate::sim::MAX_RK4_STEPS
        )));
    }
    Ok(())
}

/// The keys must be physical parameters of the plant or its motor lags, each once, a
/// physical one with a nonzero start.
fn keys(start: &PlantModel, keys: &[String]) -> Result<(), IdentifyError> {
    let names = start.physical_names();
    let lags = start.lag_names();
    if keys.is_empty() {
        return Err(IdentifyError::Invalid("no parameter to fit".into()));
    }
    for (i, key) in keys.iter().enumerate() {
        if !names.contains(&key.as_str()) && !lags.contains(&key.as_str()) {
            return Err(IdentifyError::Invalid(format!(
                "cannot fit '{key}': the {}'s [plant] parameters are {}, its motor lags \
                 ([actuator] lag_s) {}",
                start.kind().name(),
                names.join(", "),
                lags.join(", ")
            )));
        }
        if keys[..i].contains(key) {
            return Err(IdentifyError::Invalid(format!("'{key}' is listed twice")));
        }
    }
    // A log factor cannot move a parameter whose start value is 0.
    for key in keys.iter().filter(|k| unknown(start, k) == Unknown::Factor) {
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

/// The log must show the rig moving on both axes.
pub(crate) fn excitation(start: &PlantModel, log: &ExperimentLog) -> Result<(), IdentifyError> {
    let axes = log.plant.axes();
    let unit = log.plant.input_unit();
    let range = |v: &[f64]| {
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            });
        hi - lo
    };
    let spans = [0, 1].map(|a| range(&log.measured[a]));
    let largest_command =
        [0, 1].map(|a| log.command[a].iter().fold(0.0f64, |m, &u| m.max(u.abs())));
    let limits = match start {
        PlantModel::Trms(p) => twinrotor_plant::Plant::input_limits(p),
        PlantModel::Tras(p) => twinrotor_plant::Plant::input_limits(p),
    };
    if largest_command.iter().all(|&u| u == 0.0) {
        return Err(IdentifyError::Invalid(
            "the commands are zero throughout: the log has no excitation".into(),
        ));
    }
    let still: Vec<usize> = (0..2).filter(|&a| spans[a] < NO_MOTION_RAD).collect();
    if !still.is_empty() {
        let commanded = (0..2)
            .map(|a| format!("{} {:.3} {unit}", axes[a], largest_command[a]))
            .collect::<Vec<_>>()
            .join(", ");
        let which = if still.len() == 2 {
            format!(
                "neither angle moves ({} spans {:.1e} rad, {} {:.1e} rad)",
                axes[0], spans[0], axes[1], spans[1]
            )
        } else {
            let a = still[0];
            format!(
                "the {} angle does not move (it spans {:.1e} rad)",
                axes[a], spans[a]
            )
        };
        // Commands well inside the limits that move nothing: the motors are not driven.
        let strong = (0..2).any(|a| largest_command[a] > 0.1 * limits[a]);
        let why = if strong {
            "are the motors powered and the encoders connected?"
        } else {
            "the commands are too weak to move the rig"
        };
        return Err(IdentifyError::Invalid(format!(
            "{which} although the commands reach {commanded}: {why}"
        )));
    }
    if let Some(a) = (0..2).find(|&a| spans[a] < MIN_MOTION_RAD) {
        return Err(IdentifyError::Invalid(format!(
            "the {} angle spans only {:.4} rad (less than {MIN_MOTION_RAD} rad): the log does not \
             excite it; record longer or with a stronger excitation (docs/identification.md \
             §Experiments)",
            axes[a], spans[a]
        )));
    }
    Ok(())
}

/// The end of the last stage, as the checks need it.
pub(crate) struct Outcome<'a> {
    /// The start model.
    pub start: &'a PlantModel,
    pub keys: &'a [String],
    /// The fitted values.
    pub estimates: &'a [Estimate],
    /// The fitted log factors.
    pub z: &'a [f64],
    /// The Jacobian in all the stage's unknowns (factors, then initial angles).
    pub jacobian: &'a DMatrix<f64>,
    /// Their covariance, if the Jacobian has full rank.
    pub covariance: Option<&'a DMatrix<f64>>,
    pub nrmse: [f64; 2],
    /// Why the last stage stopped, if not on its convergence criterion.
    pub not_converged: &'a Option<String>,
    pub axes: [&'static str; 2],
    pub thresholds: &'a Thresholds,
    /// The log's length, s.
    pub seconds: f64,
}

/// The first check the fit fails, in order: parameters told apart, none at its bound, each
/// determined, converged, the NRMSE of each axis. (A parameter the log does not determine
/// drifts, to a bound or until the iteration limit: naming it is the useful answer.)
pub(crate) fn verdict(o: &Outcome<'_>) -> Result<(), Failure> {
    identifiable(o.jacobian, o.keys)?;
    let Some(cov) = o.covariance else {
        return Err(Failure::Unidentifiable {
            keys: o.keys.join(", "),
            min: 0.0,
            max: 1.0,
        });
    };
    let se = |j: usize| cov[(j, j)].max(0.0).sqrt();
    let follows = (0..2).all(|a| o.nrmse[a] <= o.thresholds.max_nrmse);
    if let Some((j, key)) = o
        .keys
        .iter()
        .enumerate()
        .find(|(j, key)| at_bound(o.start, key, o.z[*j]))
    {
        let why = if follows {
            format!(
                "this {:.1} s log does not determine it (its standard error is {:.1} %): excite \
                 the axis it acts on more, record longer, or fix it at a measured value",
                o.seconds,
                100.0 * se(j)
            )
        } else {
            "the rig is farther from the start rig than that, or the model cannot describe it \
             (the fitted model does not follow the log)"
                .into()
        };
        return Err(Failure::AtBound {
            key: key.clone(),
            value: match o.estimates.get(j) {
                Some(Estimate::Lag { seconds, .. }) => format!("{seconds:.3} s"),
                _ => format!("x{:.3} of the start value", o.z[j].exp()),
            },
            why,
        });
    }
    let limit = o.thresholds.max_relative_std_error;
    let excess = |j: usize| {
        o.estimates
            .get(j)
            .map_or(f64::NAN, |e| e.excess_std_error(limit))
    };
    let worst = (0..o.keys.len()).max_by(|&a, &b| excess(a).total_cmp(&excess(b)));
    if let Some(j) = worst.filter(|&j| excess(j) > 1.0 || excess(j).is_nan()) {
        let (error, allowed) = match o.estimates.get(j) {
            Some(Estimate::Lag { std_error, .. }) => (
                format!("{:.1} ms", 1e3 * std_error),
                format!(
                    "{} ms or {} % of it",
                    1e3 * super::unknowns::MIN_LAG_STD_ERROR_S,
                    100.0 * limit
                ),
            ),
            _ => (
                format!("{:.1} % of its value", 100.0 * se(j)),
                format!("{} %", 100.0 * limit),
            ),
        };
        return Err(Failure::Undetermined {
            seconds: o.seconds,
            key: o.keys[j].clone(),
            error,
            allowed,
        });
    }
    if let Some(why) = o.not_converged {
        return Err(Failure::NotConverged { why: why.clone() });
    }
    if let Some(a) = (0..2).find(|&a| o.nrmse[a] > o.thresholds.max_nrmse || o.nrmse[a].is_nan()) {
        return Err(Failure::Nrmse {
            axis: o.axes[a],
            nrmse: o.nrmse[a],
            limit: o.thresholds.max_nrmse,
        });
    }
    Ok(())
}

/// The parameters that only a combination of is seen, if there are such.
fn identifiable(jacobian: &DMatrix<f64>, keys: &[String]) -> Result<(), Failure> {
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
    let max = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let (Some(v_t), Some((weakest, &min))) = (
        svd.v_t,
        svd.singular_values
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1)),
    ) else {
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
    Err(Failure::Unidentifiable {
        keys: if involved.is_empty() {
            "the initial angles".to_string()
        } else {
            involved.join(", ")
        },
        min,
        max,
    })
}

/// Standard deviation (population) of `v`.
pub(crate) fn std_dev(v: &[f64]) -> f64 {
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<f64>() / n;
    (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n).sqrt()
}
