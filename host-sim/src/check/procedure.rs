//! The check's pulses on the link: which motor, which sign, how long, in which order.

use super::analyse::{Belief, MOVED_COUNTS, windows};
use super::compare::{extent, relative};
use crate::pil::PilError;
use crate::pil::link::Port;
use crate::pil::pulses::{CheckSession, PulseRequest, Refusal};
use twinrotor_link::StatusReason;
use twinrotor_rig::PlantKind;

/// The pulses' lengths, in periods.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Plan {
    /// The ramp (`[check] pulse_s`).
    pub ramp: usize,
    /// The longest wait for enough valid readings before a pulse.
    pub wait: usize,
    /// Motors off after each pulse.
    pub settle: usize,
}

impl Plan {
    /// The plan of a rig with period `dt`, pulses of `pulse_s`, `settle_s` after each, and at
    /// most `wait_s` of waiting for valid readings before one.
    pub fn new(dt: f64, pulse_s: f64, settle_s: f64, wait_s: f64) -> Self {
        let periods = |s: f64| (s / dt).round() as usize;
        Self {
            ramp: periods(pulse_s),
            wait: periods(wait_s).max(50),
            settle: periods(settle_s),
        }
    }
}

/// The command unit as written after a number (` V`, nothing for normalised commands).
pub fn unit(kind: PlantKind) -> &'static str {
    match kind {
        PlantKind::Trms => " V",
        PlantKind::Tras => "",
    }
}

/// Disarm, then pulse each motor to its `command` (the gravity axis' first, again with
/// `−command` if its axis did not move: a reversed motor pushes the beam into its stop); a
/// refused pulse ends the pulses and is returned as a note for the report. `say` hears of each
/// pulse.
pub fn run_pulses<P: Port>(
    session: &mut CheckSession<'_, P>,
    belief: &Belief,
    command: &[f64; 2],
    plan: &Plan,
    say: &dyn Fn(String),
) -> Result<Option<String>, PilError> {
    let layout = belief.layout;
    let unit = unit(layout.kind);
    session.disarm()?;
    let mut pulses: Vec<(usize, f64)> = layout.order().iter().map(|&m| (m, command[m])).collect();
    let mut next = 0;
    while let Some(&(motor, c)) = pulses.get(next) {
        next += 1;
        say(format!("{} pulse to {c:+}{unit}", layout.motors[motor]));
        let request = PulseRequest {
            motor: motor as u8,
            command: c as f32,
        };
        let max = 2 * plan.ramp + plan.settle + plan.wait;
        if let Err(refusal) = session.pulse(request, plan.wait, max, plan.settle)? {
            return Ok(Some(refused(refusal, layout.motors[motor], c, unit)?));
        }
        let g = layout.gravity;
        let moved = windows(&session.recording).last().is_some_and(|w| {
            let change = relative(&observed(session), g, w.start, w.end);
            extent(&change) >= MOVED_COUNTS * belief.count(g)
        });
        if motor == g && c > 0.0 && !moved {
            say(format!(
                "the {} did not move: the {} the other way",
                layout.axes()[g],
                layout.motors[motor]
            ));
            pulses.insert(next, (motor, -c));
        }
    }
    Ok(None)
}

/// The board's angles so far (NaN where not answered).
fn observed<P>(session: &CheckSession<'_, P>) -> Vec<[f64; 2]> {
    session
        .recording
        .periods
        .iter()
        .map(|a| a.map_or([f64::NAN; 2], |a| a.angle.map(f64::from)))
        .collect()
}

/// A refused pulse: an error if the board cannot run the check at all, else the note.
fn refused(refusal: Refusal, motor: &str, command: f64, unit: &str) -> Result<String, PilError> {
    let fatal = |why: String| Err(PilError::Protocol(why));
    match refusal {
        Refusal::Refused(StatusReason::NO_CHECK) => fatal(
            "the board's firmware has no bring-up check: build it from a rig file with a \
             [check] table"
                .into(),
        ),
        Refusal::Refused(StatusReason::CHECK_BOUNDS) => fatal(format!(
            "the board refused the {motor} pulse to {command}{unit} as beyond its [check] \
             command: it was built from another rig file"
        )),
        Refusal::Refused(reason) => Ok(format!(
            "the board refused the {motor} pulse to {command}{unit}: {}; the pulses stopped there",
            reason.as_str()
        )),
        Refusal::NoReadings => Ok(format!(
            "the board did not read enough valid readings in a row for the {motor} pulse (an \
             angle outside [plausibility]?); the pulses stopped there"
        )),
    }
}
