//! What the logged angles are: the sensor model of the fit (docs/identification.md §Sensor
//! model).
//!
//! A quadrature counter reports the count's edge below the true angle ([`crate::counter`]):
//! on average half a count low (high, reversed), with an error spread evenly over one count
//! (variance `q²/12`). The fit compares the model with the readings moved by that mean, so the
//! half count does not bias the parameters; the spread is part of the residuals the standard
//! errors come from.

use twinrotor_plant::Plant as _;

use crate::counter::{Counter, Rounding};
use crate::run::PlantModel;

use super::{ExperimentLog, IdentifyError};

/// How the logged angles were measured (`identify --readings`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Readings {
    /// `counter` for an axis whose every reading is a count of the rig's encoder
    /// (`[encoder] rest_angle + n · 2π / counts_per_rev`), else `continuous`.
    #[default]
    Auto,
    /// A quadrature counter (truncating), as a real rig's and `run --quantise`.
    Counter,
    /// Counts rounded to the nearest (the plant crate's encoders: `run --sensor encoder`,
    /// `sim-board`).
    Rounded,
    /// Not quantised (`run` without `--quantise`, an analogue sensor).
    Continuous,
}

/// The sensor model of one axis, as the fit uses it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisSensor {
    /// What the readings were taken to be (never `Auto`).
    pub readings: Readings,
    /// One count, rad (0 continuous).
    pub step: f64,
    /// Mean of `reading − true angle`, rad: subtracted from the readings before the fit.
    pub offset: f64,
}

/// A reading counts as a count within this many counts (the `f32` angles a board writes are
/// exact to 1e-3 count even at 25 rad on 8192 counts per revolution).
const GRID_TOLERANCE: f64 = 0.01;

/// The sensor model of each axis of `log` for `readings`, checked against the log.
pub(crate) fn resolve(
    readings: Readings,
    model: &PlantModel,
    log: &ExperimentLog,
) -> Result<[AxisSensor; 2], IdentifyError> {
    let encoders = match model {
        PlantModel::Trms(p) => p.encoders(),
        PlantModel::Tras(p) => p.encoders(),
    };
    let mut out = [AxisSensor {
        readings: Readings::Continuous,
        step: 0.0,
        offset: 0.0,
    }; 2];
    for (axis, sensor) in out.iter_mut().enumerate() {
        let counter = Counter::of(&encoders, axis);
        let off_grid = log.measured[axis]
            .iter()
            .position(|&y| !counter.on_grid(y, GRID_TOLERANCE));
        let chosen = match (readings, off_grid) {
            (Readings::Auto, None) => Readings::Counter,
            (Readings::Auto, Some(_)) => Readings::Continuous,
            (Readings::Counter | Readings::Rounded, Some(row)) => {
                return Err(IdentifyError::Invalid(format!(
                    "{} row {}: {} rad is not a count of the rig's {} encoder ({} counts/rev \
                     from rest_angle {} rad): check [encoder] counts_per_rev and rest_angle, or \
                     use --readings continuous",
                    log.plant.axes()[axis],
                    row + 1,
                    log.measured[axis][row],
                    log.plant.axes()[axis],
                    encoders.counts_per_rev[axis],
                    encoders.rest_angle[axis]
                )));
            }
            (other, _) => other,
        };
        *sensor = match chosen {
            Readings::Counter => AxisSensor {
                readings: chosen,
                step: counter.step,
                offset: counter.mean_offset(Rounding::Truncate),
            },
            Readings::Rounded => AxisSensor {
                readings: chosen,
                step: counter.step,
                offset: counter.mean_offset(Rounding::Nearest),
            },
            _ => AxisSensor {
                readings: Readings::Continuous,
                step: 0.0,
                offset: 0.0,
            },
        };
    }
    Ok(out)
}

impl AxisSensor {
    /// How the readings are described in the output.
    pub fn describe(&self) -> String {
        match self.readings {
            Readings::Counter => format!(
                "quadrature counter, {:.4} mrad per count: compared as reading {} {:.4} mrad \
                 (half a count)",
                self.step * 1e3,
                if self.offset <= 0.0 { "+" } else { "-" },
                self.offset.abs() * 1e3
            ),
            Readings::Rounded => format!(
                "counts of {:.4} mrad rounded to the nearest",
                self.step * 1e3
            ),
            _ => "continuous".into(),
        }
    }
}
