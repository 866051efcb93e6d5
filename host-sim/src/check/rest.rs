//! The gravity axis' rest angle: from the lift-off of a beam on its stop, or from where a free
//! beam hangs in the end (the method is in the docs of [`crate::check`]).

use std::f64::consts::{PI, TAU};

use super::compare::{extent, onset, relative};
use super::data::{Data, Fit, ONSET_COUNTS, Window};
use super::signs::{Solution, Unknown};

/// The gravity axis is settled at the end if it changed by at most this many counts over
/// [`SETTLED_S`].
const SETTLED_COUNTS: f64 = 2.0;
/// The end of the recording over which the gravity axis must be still, s.
const SETTLED_S: f64 = 0.3;

/// The rest angle of the gravity axis, as measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rest {
    /// Not measured, and why.
    NotMeasured(&'static str),
    /// The rig file's rest angle is no rest position of its model (no stop there, not the
    /// gravity equilibrium): the model's beam falls from it with the motors off, while the
    /// rig's stayed at rest. Where the model's beam comes to rest, rad, if it does.
    NoRest {
        /// Where the model's beam comes to rest, rad, if it does within a minute.
        rests_at: Option<f64>,
    },
    /// From the command at which the beam left its stop: observed and predicted lift-off
    /// commands, and the rest angle that explains the difference, rad.
    LiftOff {
        /// The ramp's command when the rig's beam had moved [`ONSET_COUNTS`].
        observed: f64,
        /// The same in the model.
        predicted: f64,
        /// The rest angle.
        angle: f64,
    },
    /// The beam never left its stop, where the model's does: it rests higher than the rig
    /// file says (gravity presses it harder), or its motor is weaker than the model's.
    Stuck,
    /// From the angle where the beam hangs at the end (a gravity equilibrium, the same for
    /// any rest angle), rad.
    Hang {
        /// The rest angle.
        angle: f64,
    },
}

/// The gravity axis' rest angle. A beam on a stop at its rest angle (in the model) lifts off
/// when the ramp's thrust beats gravity there: the rest angle at which the model (with `fit`'s
/// dead bands) lifts off when the rig did. A beam that hangs free ends the check at its
/// gravity equilibrium, whatever its rest angle: the angle the board reads there against the
/// model's. `first` is the rig file's own prediction (for the lift-off it predicts).
pub(super) fn rest_angle(
    data: &Data<'_>,
    first: &[[f64; 2]],
    fit: &Fit,
    signs: &Solution,
    motors: [f64; 2],
    scale: [f64; 2],
) -> Rest {
    let belief = data.belief;
    let g = belief.layout.gravity;
    let step = belief.count(g);
    if let Some(no_rest) = no_rest(data, scale[g]) {
        return no_rest;
    }
    if belief.model.stop_at(g, belief.rest_angle[g]) {
        // The pulse in which the rig's beam left its stop within the ramp.
        let lift = data
            .windows
            .iter()
            .filter(|w| w.motor == g)
            .find_map(|w| Some((w, data.onsets(first, g, w, scale[g])?)));
        let Some((w, (o, p))) = lift else {
            // Pressed harder on a higher stop than the model's, or a weaker motor.
            let threshold = (ONSET_COUNTS - 0.5) * step / scale[g];
            let model_lifts = data.windows.iter().any(|w| {
                w.motor == g
                    && onset(&relative(first, g, w.start, w.end), threshold)
                        .is_some_and(|k| k < w.ramp)
            });
            return if model_lifts {
                Rest::Stuck
            } else {
                Rest::NotMeasured("neither the beam nor the model's left its stop during a ramp")
            };
        };
        let per_period = w.command.abs() / w.ramp as f64;
        return match lift_off(data, fit, motors, w, o, scale[g]) {
            Some(angle) => Rest::LiftOff {
                observed: o as f64 * per_period,
                predicted: p as f64 * per_period,
                angle,
            },
            None => Rest::NotMeasured("no rest angle within 0.8 rad explains the lift-off"),
        };
    }
    // Hanging: the last SETTLED_S of both must be still (up to the last answer).
    let observed = &data.observed;
    let predicted = data.predict(fit, motors);
    let n = observed
        .iter()
        .rposition(|a| a[g].is_finite())
        .map_or(0, |last| last + 1)
        .min(predicted.len());
    let tail = ((SETTLED_S / belief.dt).round() as usize).clamp(1, n.max(1));
    if n < tail + 1 {
        return Rest::NotMeasured("the recording is too short");
    }
    let still = |v: &[[f64; 2]], unit: f64| {
        let end = v[n - 1][g];
        end.is_finite()
            && v[n - tail..n]
                .iter()
                .all(|a| !a[g].is_finite() || (a[g] - end).abs() <= SETTLED_COUNTS * unit)
    };
    if !still(observed, step) || !still(&predicted, step / scale[g]) {
        return Rest::NotMeasured("the beam had not settled at the end of the check");
    }
    // The board reads rest + e·s·(θ − true rest): at the model's θ, the true rest.
    let rest = belief.rest_angle[g];
    let e = signs.sign(Unknown::Encoder(g)) * scale[g];
    let true_end = (observed[n - 1][g] - rest) / e;
    let delta = (predicted[n - 1][g] - true_end - rest + PI).rem_euclid(TAU) - PI;
    Rest::Hang {
        angle: rest + delta,
    }
}

/// The rest angle (rad) at which the model with `fit` leaves its stop in window `w` after
/// `observed` periods, as the rig did: the onset moves steadily with the rest angle (gravity's
/// torque at the stop), so a scan of ±0.8 rad in 0.1 rad steps brackets it and bisection finds
/// it to a thousandth of a radian.
fn lift_off(
    data: &Data<'_>,
    fit: &Fit,
    motors: [f64; 2],
    w: &Window,
    observed: usize,
    scale: f64,
) -> Option<f64> {
    let g = data.belief.layout.gravity;
    let threshold = (ONSET_COUNTS - 0.5) * data.belief.count(g) / scale;
    // The model's onset with the beam resting at `rest` (never: the whole ramp).
    let onset_at = |rest: f64| -> f64 {
        let mut f = *fit;
        f.rest[g] = rest;
        let p = data.predict_to(&f, motors, w.end);
        let k = onset(&relative(&p, g, w.start, w.end), threshold).unwrap_or(w.ramp);
        k.min(w.ramp) as f64 - observed as f64
    };
    let base = data.belief.rest_angle[g];
    let grid: Vec<f64> = (-8..=8).map(|i| base + f64::from(i) * 0.1).collect();
    let values: Vec<f64> = grid.iter().map(|&x| onset_at(x)).collect();
    // Where the model's onset passes the rig's (early on one side, as late or later on the
    // other), nearest the rig file's rest angle.
    let early = |v: f64| v < 0.0;
    let (mut a, mut b) = (0..grid.len() - 1)
        .filter(|&i| early(values[i]) != early(values[i + 1]))
        .min_by(|&i, &j| {
            let d = |k: usize| (grid[k] - base).abs() + (grid[k + 1] - base).abs();
            d(i).total_cmp(&d(j))
        })
        .map(|i| (grid[i], grid[i + 1]))?;
    let a_early = early(onset_at(a));
    for _ in 0..12 {
        let mid = 0.5 * (a + b);
        if early(onset_at(mid)) == a_early {
            a = mid;
        } else {
            b = mid;
        }
    }
    Some(0.5 * (a + b))
}

/// [`Rest::NoRest`] if the model's beam does not rest at the rig file's rest angle and the
/// rig's did: at the start of the first pulse, while the ramp is still small, the model's beam
/// falls by [`ONSET_COUNTS`] and the rig's moves less than half as far (its angles read
/// `scale` times the true change). (A simulated rig held at such a rest angle falls with the
/// model: that is no fault of the rig file's.)
fn no_rest(data: &Data<'_>, scale: f64) -> Option<Rest> {
    let belief = data.belief;
    let g = belief.layout.gravity;
    let rest = belief.rest_angle;
    let first = data.windows.first()?;
    let drift = belief.model.drift(rest, first.ramp, belief.dt);
    let change: Vec<f64> = drift.iter().map(|a| a[g] - rest[g]).collect();
    let k = onset(&change, ONSET_COUNTS * belief.count(g))?;
    let rig = extent(&relative(
        &data.observed,
        g,
        first.start,
        first.start + k + 1,
    )) / scale;
    if rig >= 0.5 * change[k].abs() {
        return None;
    }
    // Where it comes to rest: a minute with the motors off, still over its last second.
    let minute = (60.0 / belief.dt).round() as usize;
    let long = belief.model.drift(rest, minute, belief.dt);
    let last = long.last()?[g];
    let second = (1.0 / belief.dt).round() as usize;
    let still = long[minute.saturating_sub(second)..]
        .iter()
        .all(|a| (a[g] - last).abs() <= belief.count(g));
    Some(Rest::NoRest {
        rests_at: still.then_some(last),
    })
}
