//! From a recorded check to measurements: the sign of every motor and encoder, each axis'
//! motion against the model's, the dead bands and the gravity axis' rest angle (the method is
//! in the docs of [`crate::check`]).

use super::compare::{dot, extent, onset, power_of_two, relative, unexplained};
pub use super::data::{Belief, MOVED_COUNTS, ONSET_COUNTS, Window, windows};
use super::data::{Data, Fit};
pub use super::rest::Rest;
use super::rest::rest_angle;
use super::signs::{Evidence, Solution, Unknown, solve};
use crate::pil::pulses::Recording;

/// A wiring whose prediction leaves more of a motion unexplained than the best one by this
/// much (of the motion's energy) is ruled out.
const DECISIVE: f64 = 0.1;

/// A motor's dead band as measured, command units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeadBand {
    /// The estimate (negative: the rig moved earlier than the model without one).
    pub estimate: f64,
    /// How far off it may be (the ramp's periods the first counts' timing is uncertain by).
    pub uncertainty: f64,
}

/// How an axis moved during one motor's pulses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// The motor.
    pub motor: usize,
    /// Largest change observed, rad (board's angles).
    pub observed: f64,
    /// Largest change the model predicts (final wiring), rad.
    pub predicted: f64,
}

/// Everything measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Analysis {
    /// The pulses' windows.
    pub windows: Vec<Window>,
    /// Motor wiring and encoder directions.
    pub signs: Solution,
    /// Per axis, its motion in each motor's pulses.
    pub motion: [Vec<Motion>; 2],
    /// Per axis: observed over predicted extent in the pulses that move it most.
    pub ratio: [Option<f64>; 2],
    /// Per motor: the dead band estimate.
    pub dead_band: [Option<DeadBand>; 2],
    /// The gravity axis' rest angle.
    pub rest: Rest,
    /// The model's angles with the wiring found, per period (model frame, not quantised).
    pub predicted: Vec<[f64; 2]>,
}

/// Each window's change of `axis` in `angles`, one after the other.
fn series(angles: &[[f64; 2]], axis: usize, ws: &[Window]) -> Vec<f64> {
    ws.iter()
        .flat_map(|w| relative(angles, axis, w.start, w.end))
        .collect()
}

/// The sign of `x` as ±1.
fn sign(x: f64) -> f64 {
    if x < 0.0 { -1.0 } else { 1.0 }
}

/// The evidence of one motor's pulses on one axis: `observed` against the prediction of each
/// motor wiring in `predicted` (module docs of [`super::signs`]).
fn evidence(axis: usize, observed: &[f64], predicted: &[([f64; 2], Vec<f64>)]) -> Evidence {
    let fits: Vec<(f64, [f64; 2], f64)> = predicted
        .iter()
        .filter(|(_, p)| extent(p) > 0.0)
        .map(|(m, p)| (unexplained(observed, p), *m, sign(dot(observed, p))))
        .collect();
    let best = fits.iter().map(|f| f.0).fold(f64::INFINITY, f64::min);
    let allowed: Vec<([f64; 2], f64)> = fits
        .iter()
        .filter(|f| f.0 <= best + DECISIVE)
        .map(|f| (f.1, f.2))
        .collect();
    Evidence { axis, allowed }
}

/// Analyse `rec` against `belief`: first the signs (with the rig file's model as it is), then
/// the rest angle, the dead bands and the encoders' scales, each measured against the model
/// with the others as found so far, a few rounds until they settle.
pub fn analyse(belief: &Belief, rec: &Recording) -> Analysis {
    let observed: Vec<[f64; 2]> = rec
        .periods
        .iter()
        .map(|a| a.map_or([f64::NAN; 2], |a| a.angle.map(f64::from)))
        .collect();
    let mut last = [0.0; 2];
    let commands: Vec<[f64; 2]> = rec
        .periods
        .iter()
        .map(|a| {
            if let Some(a) = a {
                last = a.u.map(f64::from);
            }
            last
        })
        .collect();
    let data = Data {
        belief,
        observed,
        commands,
        windows: windows(rec),
    };
    let file = Fit {
        rest: belief.rest_angle,
        dead_band: belief.dead_band,
    };
    let signs = signs(&data, &file);
    let motors = [0, 1].map(|i| signs.sign(Unknown::Motor(i)));

    let first = data.predict(&file, motors);
    let mut fit = file;
    let (mut ratio, mut scale, mut dead_band, mut rest);
    let mut round = 0;
    loop {
        let predicted = if round == 0 {
            first.clone()
        } else {
            data.predict(&fit, motors)
        };
        ratio = ratios(&data, &predicted);
        scale = ratio.map(|r| r.map_or(1.0, scale_of));
        dead_band = dead_bands(&data, &predicted, &fit, scale);
        let mut next = fit;
        for (d, band) in next.dead_band.iter_mut().zip(dead_band) {
            if let Some(band) = band {
                *d = band.estimate.max(0.0);
            }
        }
        rest = rest_angle(&data, &first, &next, &signs, motors, scale);
        let g = belief.layout.gravity;
        if let Rest::LiftOff { angle, .. } | Rest::Hang { angle } = rest {
            next.rest[g] = angle;
        }
        round += 1;
        let moved = (next.rest[g] - fit.rest[g]).abs() > 1e-3
            || (0..2).any(|i| (next.dead_band[i] - fit.dead_band[i]).abs() > 1e-3);
        fit = next;
        if !moved || round == FIT_ROUNDS {
            break;
        }
    }
    let predicted = data.predict(&fit, motors);
    let motion = motions(&data, &predicted);
    Analysis {
        windows: data.windows,
        signs,
        motion,
        ratio,
        dead_band,
        rest,
        predicted,
    }
}

/// How far (log2) an observed scale may be from a power of two to be one: ×/÷ 1.23, more than
/// a rig whose model was identified is off by, far less than a factor 2.
pub const SCALE_TOLERANCE: f64 = 0.3;

/// The rig's encoder resolution relative to the rig file's that the scale `r` (observed over
/// predicted motion) says: the nearest of ¼, ½, 1, 2, 4 within [`SCALE_TOLERANCE`], else 1
/// (the model, not the encoder, is off).
pub fn scale_of(r: f64) -> f64 {
    let (n, off) = power_of_two(r);
    if off.abs() <= SCALE_TOLERANCE && n.abs() <= 2 {
        2f64.powi(n)
    } else {
        1.0
    }
}

/// Rounds of the fit at most (it settles in two or three).
const FIT_ROUNDS: usize = 5;

/// The motor wiring and encoder directions: each motor's pulses predicted for every wiring of
/// both motors (the other motor's wiring shapes the state its pulses left).
fn signs(data: &Data<'_>, fit: &Fit) -> Solution {
    let wirings = [[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, -1.0]];
    let predictions: Vec<([f64; 2], Vec<[f64; 2]>)> =
        wirings.iter().map(|&m| (m, data.predict(fit, m))).collect();
    let mut order: Vec<usize> = data.windows.iter().map(|w| w.motor).collect();
    order.dedup();
    let mut all = Vec::new();
    for &motor in &order {
        let mine = data.of(motor);
        for axis in 0..2 {
            let o = series(&data.observed, axis, &mine);
            let p: Vec<([f64; 2], Vec<f64>)> = predictions
                .iter()
                .map(|(m, angles)| (*m, series(angles, axis, &mine)))
                .collect();
            let step = data.belief.count(axis);
            let moved = extent(&o) >= MOVED_COUNTS * step;
            let predicted = p.iter().any(|(_, p)| extent(p) >= MOVED_COUNTS * step);
            if moved && predicted {
                all.push(evidence(axis, &o, &p));
            }
        }
    }
    solve(&all)
}

/// Each axis' largest change in each motor's pulses, observed and predicted.
fn motions(data: &Data<'_>, predicted: &[[f64; 2]]) -> [Vec<Motion>; 2] {
    let mut order: Vec<usize> = data.windows.iter().map(|w| w.motor).collect();
    order.dedup();
    [0, 1].map(|axis| {
        order
            .iter()
            .map(|&motor| {
                let mine = data.of(motor);
                Motion {
                    motor,
                    observed: extent(&series(&data.observed, axis, &mine)),
                    predicted: extent(&series(predicted, axis, &mine)),
                }
            })
            .collect()
    })
}

/// Per axis: observed over predicted extent in the pulses that move it most in the model.
fn ratios(data: &Data<'_>, predicted: &[[f64; 2]]) -> [Option<f64>; 2] {
    let motion = motions(data, predicted);
    [0, 1].map(|axis| {
        let most = motion[axis]
            .iter()
            .max_by(|a, b| a.predicted.total_cmp(&b.predicted))?;
        let step = data.belief.count(axis);
        (most.predicted >= MOVED_COUNTS * step && most.observed >= MOVED_COUNTS * step)
            .then(|| most.observed / most.predicted)
    })
}

/// The dead bands: per motor, the onset on the axis without gravity in its first pulse, later
/// than the model's (with `fit`'s dead band) by so many periods of the ramp. The rig's count at
/// the window's start lies anywhere within ±½ count of its angle, so the onset is uncertain by
/// the model's periods from one count before [`ONSET_COUNTS`] to it, halved, plus one period.
fn dead_bands(
    data: &Data<'_>,
    predicted: &[[f64; 2]],
    fit: &Fit,
    scale: [f64; 2],
) -> [Option<DeadBand>; 2] {
    let free = data.belief.layout.free;
    let count = data.belief.count(free) / scale[free];
    [0, 1].map(|motor| {
        let (w, (o, p)) = data
            .of(motor)
            .into_iter()
            .find_map(|w| Some((w, data.onsets(predicted, free, &w, scale[free])?)))?;
        let per_period = w.command.abs() / w.ramp as f64;
        let model = relative(predicted, free, w.start, w.end);
        let at = |counts: f64| onset(&model, counts * count);
        let spread = match (at(ONSET_COUNTS - 1.5), at(ONSET_COUNTS - 0.5)) {
            (Some(lo), Some(hi)) => (hi - lo) as f64 / 2.0,
            _ => 0.0,
        };
        Some(DeadBand {
            estimate: fit.dead_band[motor] + (o as f64 - p as f64) * per_period,
            uncertainty: (spread + 1.0) * per_period,
        })
    })
}
