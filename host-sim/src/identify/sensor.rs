//! What the logged angles are: the sensor model of the fit
//! (docs/identification.md §Sensor model).
//!
//! A quadrature counter reports the count's edge below the true angle ([`crate::counter`]):
//! on average half a count low (high, reversed), with an error spread evenly over one count
//! (variance `q²/12`). The fit compares the model with the readings moved by that mean, so the
//! half count does not bias the parameters; the spread is part of the residuals the standard
//! errors come from.

use twinrotor_plant::Plant as _;

use crate::counter::Counter;
use crate::run::PlantModel;

use super::{ExperimentLog, IdentifyError};

/// How the logged angles were measured (`identify --readings`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Readings {
    /// `counter` for an axis whose every reading is a count of the rig's encoder
    /// (`[encoder] rest_angle + n · 2π / counts_per_rev`), else `continuous`.
    #[default]
    Auto,
    /// A quadrature counter (the last line crossed), as a real rig's, `run --quantise`'s and
    /// the firmware path's (`run --sensor encoder`, PIL, HIL, `sim-board`).
    Counter,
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
            (Readings::Counter, Some(row)) => {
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
                step: counter.step(),
                offset: counter.mean_offset(),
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
            _ => "continuous".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::PlantKind;

    /// A log whose pitch readings are counts of the paper rig's 4096-count encoder (from rest
    /// angle 0) and whose yaw readings are not.
    fn log() -> ExperimentLog {
        let q = core::f64::consts::TAU / 4096.0;
        let rows = 50;
        ExperimentLog {
            plant: PlantKind::Trms,
            t0: 0.0,
            dt: 0.001,
            command: [vec![1.0; rows], vec![0.0; rows]],
            measured: [
                (0..rows).map(|k| (k as f64 - 20.0) * q).collect(),
                (0..rows).map(|k| 1e-4 * k as f64 + 3e-5).collect(),
            ],
        }
    }

    #[test]
    fn counts_are_found_and_their_half_count_taken_off() {
        let trms = PlantModel::nominal(PlantKind::Trms, false);
        let q = core::f64::consts::TAU / 4096.0;
        let [pitch, yaw] = resolve(Readings::Auto, &trms, &log()).unwrap();
        assert_eq!(
            (pitch.readings, yaw.readings),
            (Readings::Counter, Readings::Continuous)
        );
        // A counter counting up reads half a count low on average.
        assert!((pitch.step - q).abs() < 1e-15 && (pitch.offset + q / 2.0).abs() < 1e-15);
        assert_eq!(yaw.offset, 0.0);
        let [pitch, _] = resolve(Readings::Continuous, &trms, &log()).unwrap();
        assert_eq!((pitch.readings, pitch.offset), (Readings::Continuous, 0.0));
        // Counts asked for where there are none: an error naming the axis and the row.
        let e = resolve(Readings::Counter, &trms, &log())
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("yaw row 1:") && e.contains("8192 counts/rev"),
            "{e}"
        );
    }
}
