//! The experiment log `identify` reads: a CSV with a header row naming its columns.
//!
//! Needed columns (any others, such as the rest of `run --csv`'s, are ignored; order free):
//! `t_s` (time, s, uniformly spaced: the control period), `u_<axis>_<unit>` (the motor command
//! applied from that row's time to the next, in the plant's command units: `u_pitch_V`,
//! `u_yaw_V` on the TRMS, `u_horizontal_normalised`, `u_vertical_normalised` on the TRAS) and
//! `meas_<axis>_rad` (the measured angle at that time, rad: `meas_pitch_rad`, `meas_yaw_rad`;
//! `meas_horizontal_rad`, `meas_vertical_rad`). The experiment must start at rest.

use std::io::Read;
use std::path::Path;

use twinrotor_rig::bounded::{Lines, ReadError};

use crate::scenario::PlantDefaults as _;
use crate::scenario::PlantKind;

/// Why a log was rejected: one line naming the source.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The log could not be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The log's content does not make an experiment (the source in front).
    #[error("{shown}: {why}")]
    Rejected {
        /// The source as named.
        shown: String,
        /// What is wrong.
        why: String,
    },
}

/// Most rows of a log (500 s at the TRMS's 1 kHz): the fit keeps a Jacobian of 2 × rows ×
/// parameters numbers (≈ 100 MB at this bound with 12 parameters).
pub const MAX_ROWS: usize = 500_000;
/// Fewest rows that make an experiment.
pub const MIN_ROWS: usize = 20;
/// Largest log file, bytes (checked while reading: the rows are parsed as they are read, and
/// reading stops at the first bound reached).
pub const MAX_BYTES: u64 = 256 << 20;

/// The five columns a log of `plant` needs: time, the two commands, the two angles.
fn columns_of(plant: PlantKind) -> [String; 5] {
    let [a, b] = plant.axes();
    let unit = plant.input_unit();
    [
        "t_s".to_string(),
        format!("u_{a}_{unit}"),
        format!("u_{b}_{unit}"),
        format!("meas_{a}_rad"),
        format!("meas_{b}_rad"),
    ]
}

/// A recorded experiment, sampled at a fixed period.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentLog {
    /// The plant it was recorded on.
    pub plant: PlantKind,
    /// Time of the first row, s.
    pub t0: f64,
    /// Sampling (= control) period, s.
    pub dt: f64,
    /// Motor command per axis and row, plant input units.
    pub command: [Vec<f64>; 2],
    /// Measured angle per axis and row, rad.
    pub measured: [Vec<f64>; 2],
}

impl ExperimentLog {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.measured[0].len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Read a log of a `plant` experiment from `path`, row by row: at most [`MAX_BYTES`]
    /// bytes and [`MAX_ROWS`] rows (reading stops at either).
    pub fn read(path: &Path, plant: PlantKind) -> Result<Self, LogError> {
        let mut lines = Lines::open(path, MAX_BYTES, "log")?;
        Self::from_lines(&mut lines, plant)
    }

    /// Parse log text (see the module docs for the columns).
    pub fn parse(text: &str, plant: PlantKind) -> Result<Self, LogError> {
        Self::from_lines(
            &mut Lines::new(text.as_bytes(), "log", u64::MAX, "log"),
            plant,
        )
    }

    /// Parse the lines of a log; every error names the source.
    fn from_lines<R: Read>(lines: &mut Lines<R>, plant: PlantKind) -> Result<Self, LogError> {
        let shown = lines.shown().to_string();
        let at = |why: String| LogError::Rejected {
            shown: shown.clone(),
            why,
        };
        // The next line that is neither blank nor a comment.
        let next = |lines: &mut Lines<R>| -> Result<Option<(usize, String)>, LogError> {
            while let Some((number, line)) = lines.next_line()? {
                if !line.trim().is_empty() && !line.starts_with('#') {
                    return Ok(Some((number, line.to_string())));
                }
            }
            Ok(None)
        };
        let (_, header) = next(lines)?.ok_or_else(|| at("empty log".into()))?;
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let wanted = columns_of(plant);
        let mut columns = [0usize; 5];
        for (slot, name) in columns.iter_mut().zip(&wanted) {
            *slot = names.iter().position(|n| n == name).ok_or_else(|| {
                // A log of the other plant says so rather than listing what is missing.
                let other = PlantKind::ALL.into_iter().find(|&p| {
                    p != plant && columns_of(p).iter().all(|c| names.contains(&c.as_str()))
                });
                match other {
                    Some(other) => at(format!(
                        "this is a log of the {} (it has {}), the rig is a {}: identify it with \
                         a {} rig file",
                        other.name(),
                        columns_of(other)[1..].join(", "),
                        plant.name(),
                        other.name()
                    )),
                    None => at(format!(
                        "no column {name} (a {} log needs {})",
                        plant.name(),
                        wanted.join(", ")
                    )),
                }
            })?;
        }
        let mut t = Vec::new();
        let mut command = [Vec::new(), Vec::new()];
        let mut measured = [Vec::new(), Vec::new()];
        while let Some((number, line)) = next(lines)? {
            if t.len() == MAX_ROWS {
                return Err(at(format!("more than {MAX_ROWS} rows, the limit of a log")));
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let mut row = [0.0; 5];
            for (value, (&column, name)) in row.iter_mut().zip(columns.iter().zip(&wanted)) {
                let field = fields.get(column).ok_or_else(|| {
                    at(format!("line {number}: {} fields, no {name}", fields.len()))
                })?;
                *value = field
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        at(format!(
                            "line {number}: {name} = '{field}' is not a finite number"
                        ))
                    })?;
            }
            t.push(row[0]);
            command[0].push(row[1]);
            command[1].push(row[2]);
            measured[0].push(row[3]);
            measured[1].push(row[4]);
        }
        Self::checked(plant, &t, command, measured, &shown)
    }

    /// The log of these rows, if they make an experiment: enough rows at a uniform period.
    fn checked(
        plant: PlantKind,
        t: &[f64],
        command: [Vec<f64>; 2],
        measured: [Vec<f64>; 2],
        shown: &str,
    ) -> Result<Self, LogError> {
        let at = |why: String| LogError::Rejected {
            shown: shown.to_string(),
            why,
        };
        if t.len() < MIN_ROWS {
            return Err(at(format!(
                "{} rows; an experiment needs at least {MIN_ROWS}",
                t.len()
            )));
        }
        let (t0, last) = (t[0], t[t.len() - 1]);
        let dt = (last - t0) / (t.len() - 1) as f64;
        if !(dt > 0.0 && dt <= plant.max_dt()) {
            return Err(at(format!(
                "sampling period {dt} s: it must be positive and at most {} s for the {}",
                plant.max_dt(),
                plant.name()
            )));
        }
        // The model holds each command for one period: the rows must be evenly spaced.
        if let Some(k) = (0..t.len()).find(|&k| (t[k] - (t0 + k as f64 * dt)).abs() > 0.01 * dt) {
            return Err(at(format!(
                "row {}: t_s = {} s is off the uniform {dt} s grid (the log must be sampled \
                 at a fixed period)",
                k + 1,
                t[k]
            )));
        }
        Ok(Self {
            plant,
            t0,
            dt,
            command,
            measured,
        })
    }

    /// The row times, s.
    pub fn times(&self) -> Vec<f64> {
        (0..self.len())
            .map(|k| self.t0 + k as f64 * self.dt)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log(rows: usize) -> String {
        let mut s = String::from("t_s,u_pitch_V,u_yaw_V,meas_pitch_rad,meas_yaw_rad,extra\n");
        for k in 0..rows {
            s += &format!("{},1,2,0.{k},0,x\n", k as f64 * 0.001);
        }
        s
    }

    #[test]
    fn reads_the_named_columns_and_the_period() {
        let l = ExperimentLog::parse(&log(30), PlantKind::Trms).unwrap();
        assert_eq!(l.len(), 30);
        assert!((l.dt - 0.001).abs() < 1e-15);
        assert_eq!(l.command[1][3], 2.0);
        assert_eq!(l.measured[0][3], 0.3);
    }

    #[test]
    fn rejects_nonsense_with_one_line() {
        let bad = |text: &str, plant| ExperimentLog::parse(text, plant).unwrap_err().to_string();
        // A log of the other plant is named as such.
        assert!(
            bad(&log(30), PlantKind::Tras)
                .contains("this is a log of the trms (it has u_pitch_V, u_yaw_V"),
            "{}",
            bad(&log(30), PlantKind::Tras)
        );
        let partial = log(30).replace("u_yaw_V", "u_other");
        assert!(bad(&partial, PlantKind::Trms).contains("no column u_yaw_V"));
        assert!(bad(&log(5), PlantKind::Trms).contains("at least 20"));
        let nan = log(30).replace("0.7,0", "NaN,0");
        assert!(bad(&nan, PlantKind::Trms).contains("meas_pitch_rad = 'NaN'"));
        let gap = log(30).replace("\n0.01,", "\n0.0107,");
        assert!(bad(&gap, PlantKind::Trms).contains("off the uniform"));
        let mut slow = String::from("t_s,u_pitch_V,u_yaw_V,meas_pitch_rad,meas_yaw_rad\n");
        for k in 0..30 {
            slow += &format!("{},0,0,0,0\n", f64::from(k) * 0.1);
        }
        assert!(bad(&slow, PlantKind::Trms).contains("at most 0.05 s"));
    }
}
