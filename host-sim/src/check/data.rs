//! The recording and the rig file as the analysis reads them: what the rig file says
//! ([`Belief`]), each pulse's stretch of the recording ([`Window`]), and the model's
//! predictions of it ([`Data`]).

use std::f64::consts::TAU;

use twinrotor_link::Faults;

use super::Layout;
use super::compare::{onset, relative};
use super::predict::Model;
use crate::pil::pulses::Recording;

/// An axis moved if it changed by this many counts of the rig file's encoder.
pub const MOVED_COUNTS: f64 = 3.0;
/// The onset of a motion (dead band, lift-off) is the first period with this many counts.
pub const ONSET_COUNTS: f64 = 8.0;

/// What the analysis takes from the rig file.
#[derive(Clone, Copy, Debug)]
pub struct Belief {
    /// Which axis carries gravity.
    pub layout: Layout,
    /// The plant model.
    pub model: Model,
    /// Control period, s.
    pub dt: f64,
    /// `[encoder] counts_per_rev`.
    pub counts_per_rev: [u32; 2],
    /// `[encoder] rest_angle`, rad.
    pub rest_angle: [f64; 2],
    /// `[actuator] dead_band`, command units.
    pub dead_band: [f64; 2],
}

impl Belief {
    /// The rig file's beliefs.
    pub fn of(rig: &twinrotor_rig::Rig) -> Result<Self, crate::rig::RigChoiceError> {
        Ok(Self {
            layout: Layout::of(rig.kind()),
            model: Model::of(rig)?,
            dt: rig.control.period_s,
            counts_per_rev: rig.encoder.counts_per_rev,
            rest_angle: rig.encoder.rest_angle,
            dead_band: rig.actuator.dead_band,
        })
    }

    /// One count of axis `j`'s encoder as the rig file has it, rad.
    pub fn count(&self, j: usize) -> f64 {
        TAU / f64::from(self.counts_per_rev[j])
    }
}

/// One pulse's stretch of the recording: from its first tick to the next pulse's request.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// The motor.
    pub motor: usize,
    /// The ramp's final command, command units.
    pub command: f64,
    /// The period of the pulse's first tick (its angle: the rig before the pulse).
    pub start: usize,
    /// One past the window's last period.
    pub end: usize,
    /// Periods the board flagged `CHECK` (the ramp's length).
    pub ramp: usize,
    /// The board went to failsafe during the window (the pulse was cut short).
    pub failsafe: bool,
}

/// The windows of the recorded pulses (a pulse the board never ran has none).
pub fn windows(rec: &Recording) -> Vec<Window> {
    let n = rec.periods.len();
    let flagged = |k: usize, flag: Faults| rec.periods[k].is_some_and(|a| a.faults.contains(flag));
    rec.pulses
        .iter()
        .enumerate()
        .filter_map(|(p, (pulse, asked))| {
            let end = rec.pulses.get(p + 1).map_or(n, |next| next.1).min(n);
            let start = (*asked..end).find(|k| flagged(*k, Faults::CHECK))?;
            Some(Window {
                motor: usize::from(pulse.motor.min(1)),
                command: f64::from(pulse.command),
                start,
                end,
                ramp: (start..end).filter(|k| flagged(*k, Faults::CHECK)).count(),
                failsafe: (start..end).any(|k| flagged(k, Faults::FAILSAFE)),
            })
        })
        .collect()
}
/// The recording as the analysis reads it.
pub(super) struct Data<'a> {
    pub(super) belief: &'a Belief,
    /// The board's angles per period (NaN: not answered).
    pub(super) observed: Vec<[f64; 2]>,
    /// The board's commands per period (a period not answered keeps the one before: the
    /// board's ramp moves on meanwhile, a small error, and only if answers were lost).
    pub(super) commands: Vec<[f64; 2]>,
    pub(super) windows: Vec<Window>,
}

/// The model's continuous unknowns as measured: where the rig rests (the stop it rests on
/// moves with it) and the motors' dead bands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Fit {
    pub(super) rest: [f64; 2],
    pub(super) dead_band: [f64; 2],
}

impl Data<'_> {
    /// The windows of `motor`'s pulses.
    pub(super) fn of(&self, motor: usize) -> Vec<Window> {
        self.windows
            .iter()
            .filter(|w| w.motor == motor)
            .copied()
            .collect()
    }

    /// The model's angles with `fit` and the motor wiring `motors`, for the first `n` periods.
    pub(super) fn predict_to(&self, fit: &Fit, motors: [f64; 2], n: usize) -> Vec<[f64; 2]> {
        let b = self.belief;
        let model = b.model.fitted(b.rest_angle, fit.rest, fit.dead_band);
        let n = n.min(self.commands.len());
        model.angles(fit.rest, &self.commands[..n], motors, b.dt)
    }

    pub(super) fn predict(&self, fit: &Fit, motors: [f64; 2]) -> Vec<[f64; 2]> {
        self.predict_to(fit, motors, self.commands.len())
    }

    /// The observed and predicted onsets of `axis` in `w`: the first period after its start
    /// with [`ONSET_COUNTS`] of the board's counts, and the model's at the same true angle (the
    /// rig's counts are `scale` times the rig file's), both within the ramp.
    pub(super) fn onsets(
        &self,
        predicted: &[[f64; 2]],
        axis: usize,
        w: &Window,
        scale: f64,
    ) -> Option<(usize, usize)> {
        let step = self.belief.count(axis);
        let threshold = (ONSET_COUNTS - 0.5) * step;
        let o = onset(&relative(&self.observed, axis, w.start, w.end), threshold)?;
        let p = onset(
            &relative(predicted, axis, w.start, w.end),
            threshold / scale,
        )?;
        (o < w.ramp && p < w.ramp).then_some((o, p))
    }
}
