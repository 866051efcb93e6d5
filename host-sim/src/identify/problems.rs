//! The least-squares problems of a fit: the log as the fit sees it, the multiple-shooting
//! and output-error residuals, and the initial angles alone (validation).

use nalgebra::DVector;

use crate::run::PlantModel;

use super::lm;
use super::replay::{SegmentStart, Start, local_state, replay};
use super::unknowns::model_at;
use super::{AxisSensor, ExperimentLog, LOCAL_FIT_S, MIN_ROWS, SEGMENT_S, checks};

/// The log as the fit sees it: readings moved by the sensor's mean offset, axis weights.
pub(super) struct Prepared<'a> {
    pub log: &'a ExperimentLog,
    /// Per axis: readings − the sensor's mean offset.
    pub measured: [Vec<f64>; 2],
    /// Per axis: 1 / std of the readings.
    weights: [f64; 2],
}

impl<'a> Prepared<'a> {
    pub fn new(log: &'a ExperimentLog, sensors: &[AxisSensor; 2]) -> Self {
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
    pub fn residuals(&self, y: &[Vec<f64>; 2]) -> DVector<f64> {
        let rows = self.log.len();
        DVector::from_fn(2 * rows, |i, _| {
            let (k, a) = (i / 2, i % 2);
            (y[a][k] - self.measured[a][k]) * self.weights[a]
        })
    }
}

/// The residual RMS per axis of interleaved residuals.
pub(super) fn rms(r: &DVector<f64>) -> [f64; 2] {
    let rows = (r.len() / 2).max(1) as f64;
    [0, 1].map(|a| (r.iter().skip(a).step_by(2).map(|v| v * v).sum::<f64>() / rows).sqrt())
}

/// Stage 1: `x = [z…, then per segment: angle 0, angle 1, rate 0, rate 1]`.
pub(super) struct Shooting<'a> {
    start: PlantModel,
    keys: &'a [String],
    data: &'a Prepared<'a>,
    /// The first row of each segment.
    rows: Vec<usize>,
    /// Rows per segment (the last may be longer).
    length: usize,
    substeps: u32,
}

impl<'a> Shooting<'a> {
    /// The problem over [`SEGMENT_S`]-long segments (at least [`MIN_ROWS`] each), its layout
    /// (each segment's initial state moves only its rows) and its start: the factors at 1,
    /// each segment's angles and rates from a local quadratic fit of the readings.
    pub fn new(
        start: &PlantModel,
        keys: &'a [String],
        data: &'a Prepared<'a>,
        substeps: u32,
    ) -> (Self, lm::Layout, Vec<f64>) {
        let log = data.log;
        let rows = log.len();
        let length = ((SEGMENT_S / log.dt).round() as usize).clamp(MIN_ROWS, rows);
        let starts: Vec<usize> = (0..rows)
            .step_by(length)
            .filter(|&r| r == 0 || rows - r >= MIN_ROWS)
            .collect();
        let half = ((LOCAL_FIT_S / log.dt).round() as usize).max(2);
        let mut x0 = vec![0.0; keys.len()];
        for &row in &starts {
            let [(a0, r0), (a1, r1)] =
                [0, 1].map(|a| local_state(&data.measured[a], log.dt, row, half));
            x0.extend([a0, a1, r0, r1]);
        }
        // Residuals are interleaved per row: a segment's rows are 2·first..2·end.
        let blocks = starts
            .iter()
            .enumerate()
            .map(|(s, &row)| 2 * row..2 * starts.get(s + 1).copied().unwrap_or(rows))
            .collect();
        let layout = lm::Layout {
            global: keys.len(),
            local: 4,
            blocks,
        };
        let problem = Self {
            start: *start,
            keys,
            data,
            rows: starts,
            length,
            substeps,
        };
        (problem, layout, x0)
    }

    /// How many segments.
    pub fn segments(&self) -> usize {
        self.rows.len()
    }

    /// Rows per segment.
    pub fn length(&self) -> usize {
        self.length
    }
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
pub(super) struct OutputError<'a> {
    pub start: PlantModel,
    pub keys: &'a [String],
    pub data: &'a Prepared<'a>,
    pub substeps: u32,
}

/// Validation: `x = [initial angle 0, initial angle 1]`, a fixed model over the whole log.
pub(super) struct InitialAngles<'a> {
    pub model: PlantModel,
    pub data: &'a Prepared<'a>,
    pub substeps: u32,
}

impl lm::Residuals for InitialAngles<'_> {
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
