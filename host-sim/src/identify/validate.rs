//! `identify --validate`: how a fitted model does on another experiment.

use crate::run::PlantModel;

use super::lm;
use super::problems::{InitialAngles, Prepared, rms};
use super::{AxisSensor, ExperimentLog, IdentifyError, Readings, STEP_ANGLE, checks, sensor};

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
    let problem = InitialAngles {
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
