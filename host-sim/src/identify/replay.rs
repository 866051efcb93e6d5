//! The model replayed over a log: the logged commands held over each period, RK4 as the
//! simulator integrates, either over the whole log from rest (output error) or over short
//! segments, each started from the state the measurements give at its start (multiple
//! shooting).

use twinrotor_plant::{Motors, Plant, Tras, Trms};

use crate::run::PlantModel;

use super::ExperimentLog;

/// Where a replay starts the model's mechanical state.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Start<'a> {
    /// The whole log from rest at these angles, rad.
    Rest([f64; 2]),
    /// One segment per entry: from its row, at its angles and rates (rad, rad/s), until the
    /// next one's row (the last: to the end of the log).
    Segments(&'a [SegmentStart]),
}

/// The measured state at the start of a segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SegmentStart {
    /// Its first row.
    pub row: usize,
    /// Angles, rad.
    pub angles: [f64; 2],
    /// Rates, rad/s.
    pub rates: [f64; 2],
}

/// Set a plant's mechanical state to given angles and rates, keeping the rest (the TRAS's
/// rotor momenta, which the commands alone drive).
trait Mechanical<const N: usize>: Plant<N> {
    fn set(&self, x: &mut [f64; N], angles: [f64; 2], rates: [f64; 2]);
}

impl Mechanical<4> for Trms {
    fn set(&self, x: &mut [f64; 4], [a, b]: [f64; 2], [ra, rb]: [f64; 2]) {
        *x = [a, b, ra, rb];
    }
}

impl Mechanical<6> for Tras {
    fn set(&self, x: &mut [f64; 6], [h, v]: [f64; 2], [rh, rv]: [f64; 2]) {
        x[0] = h;
        x[1] = self.j_h(v) * rh;
        x[3] = v;
        x[4] = self.params.j_v * rv;
    }
}

/// The model's angles at every row of `log`, or `None` if the model diverges.
pub(crate) fn replay(
    model: &PlantModel,
    log: &ExperimentLog,
    start: &Start<'_>,
    substeps: u32,
) -> Option<[Vec<f64>; 2]> {
    let (y, finite) = replay_partial(model, log, start, substeps);
    finite.then_some(y)
}

/// The model's angles at every row of `log`, NaN from where it diverges, and whether it stayed
/// finite.
pub(crate) fn replay_partial(
    model: &PlantModel,
    log: &ExperimentLog,
    start: &Start<'_>,
    substeps: u32,
) -> ([Vec<f64>; 2], bool) {
    match model {
        PlantModel::Trms(p) => run(p, [0.0; 4], log, start, substeps),
        PlantModel::Tras(p) => run(p, [0.0; 6], log, start, substeps),
    }
}

fn run<const N: usize, P: Mechanical<N>>(
    plant: &P,
    rest: [f64; N],
    log: &ExperimentLog,
    start: &Start<'_>,
    substeps: u32,
) -> ([Vec<f64>; 2], bool) {
    let rows = log.len();
    let mut out = [Vec::with_capacity(rows), Vec::with_capacity(rows)];
    let mut x = rest;
    // The motors' drive follows the commands alone: it runs on across the segments.
    let mut motors = Motors::AT_REST;
    let (segments, from_rest) = match start {
        Start::Rest(angles) => (&[][..], Some(*angles)),
        Start::Segments(s) => (*s, None),
    };
    if let Some(angles) = from_rest {
        plant.set(&mut x, angles, [0.0; 2]);
    }
    let mut next = 0;
    for k in 0..rows {
        if segments.get(next).is_some_and(|s| s.row == k) {
            plant.set(&mut x, segments[next].angles, segments[next].rates);
            next += 1;
        }
        let angles = plant.angles(&x);
        out[0].push(angles[0]);
        out[1].push(angles[1]);
        let u = [log.command[0][k], log.command[1][k]];
        x = motors.step(plant, &x, &u, &[0.0; 2], log.dt, substeps);
        if !x.iter().all(|v| v.is_finite()) {
            for axis in &mut out {
                axis.resize(rows, f64::NAN);
            }
            return (out, false);
        }
    }
    (out, true)
}

/// The angle and rate at row `k` of `y` (sampled every `dt`): a least-squares quadratic over
/// the rows within `half` rows of `k` (fewer at the ends of the log).
pub(crate) fn local_state(y: &[f64], dt: f64, k: usize, half: usize) -> (f64, f64) {
    let lo = k.saturating_sub(half);
    let hi = (k + half).min(y.len() - 1);
    // Normal equations of y ≈ a + b τ + c τ², τ = (j − k)·dt, solved by Cramer's rule on
    // moments of τ scaled to rows (τ in rows keeps them well conditioned).
    let mut s = [0.0f64; 5];
    let mut t = [0.0f64; 3];
    for (j, &v) in y.iter().enumerate().take(hi + 1).skip(lo) {
        let tau = j as f64 - k as f64;
        let mut p = 1.0;
        for (i, si) in s.iter_mut().enumerate() {
            *si += p;
            if i < 3 {
                t[i] += p * v;
            }
            p *= tau;
        }
    }
    let m = nalgebra::Matrix3::new(s[0], s[1], s[2], s[1], s[2], s[3], s[2], s[3], s[4]);
    let rhs = nalgebra::Vector3::new(t[0], t[1], t[2]);
    match m.lu().solve(&rhs) {
        Some(c) => (c[0], c[1] / dt),
        None => (y[k], 0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_local_fit_recovers_a_quadratics_value_and_slope() {
        let dt = 0.01;
        let y: Vec<f64> = (0..100)
            .map(|k| {
                let t = k as f64 * dt;
                0.3 - 1.5 * t + 2.0 * t * t
            })
            .collect();
        for k in [0, 1, 50, 99] {
            let t = k as f64 * dt;
            let (value, rate) = local_state(&y, dt, k, 5);
            assert!((value - y[k]).abs() < 1e-12, "{k}");
            assert!((rate - (-1.5 + 4.0 * t)).abs() < 1e-9, "{k}: {rate}");
        }
    }
}
