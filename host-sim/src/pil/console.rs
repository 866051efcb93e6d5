//! What a board run does between periods besides streaming the references: the requests of
//! whoever drives it (a person at the live view, a schedule of `--set` changes) and the
//! board's answers to them.
//!
//! ```text
//! every period k, before Measurement{k}:  console.next_request(k) until None
//!                                          Arm / Disarm / ParamSet{index, value} → board
//!                                          Stop → the run ends early (Disarm, Stop, outputs kept)
//! each answer from the board:              Command → console.telemetry(row)
//!                                          Status / ParamAck / ParamRefused → console.notice(..)
//! ```
//!
//! A `ParamSet` sent before the measurement of period `k` is applied by the board before it
//! computes that period's command (the session answers frames in order, between periods), so
//! a change "at period k" means the same on a board, `sim-board` and `run --sensor encoder`.

use twinrotor_link::ParamRefusal;

use super::exchange::{Status, Telemetry};

/// What the host asks of the board between two periods.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Request {
    /// Arm with the current configuration checksum (after an accepted change, the table's).
    Arm,
    /// Disarm: motors off; the stream goes on (the telemetry says `disarmed`).
    Disarm,
    /// End the run now: disarm, stop, write what was recorded.
    Stop,
    /// Set parameter `index` of the board's table to `value`.
    Set {
        /// Index in the board's table.
        index: u8,
        /// The new value, in the parameter's unit.
        value: f32,
    },
}

/// An answer of the board that is not telemetry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Notice {
    /// The answer to `Arm` or `Disarm`.
    Status(Status),
    /// A `ParamSet` was applied; `checksum` is what the board now arms with.
    Accepted {
        /// Index in the table.
        index: u8,
        /// The value now in the table.
        value: f32,
        /// The board's new configuration checksum.
        checksum: u32,
    },
    /// A `ParamSet` was refused; nothing changed on the board.
    Refused {
        /// Index of the request.
        index: u8,
        /// Why.
        reason: ParamRefusal,
    },
}

/// Whoever drives a board run between periods.
pub trait Console {
    /// The next request to send before the measurement of `period` (asked until `None`).
    fn next_request(&mut self, period: usize) -> Option<Request>;
    /// One answered period, as it arrives.
    fn telemetry(&mut self, row: &Telemetry) {
        let _ = row;
    }
    /// An answer to a request.
    fn notice(&mut self, notice: &Notice) {
        let _ = notice;
    }
}

/// No requests: the run streams its scenario to the end.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Console for Silent {
    fn next_request(&mut self, _period: usize) -> Option<Request> {
        None
    }
}

/// Two consoles as one; nest for more (`Tee(a, Tee(b, c))`), or use [`Consoles`].
#[derive(Clone, Debug, Default)]
pub struct Tee<A, B>(pub A, pub B);

impl<A: Console, B: Console> Console for Tee<A, B> {
    fn next_request(&mut self, period: usize) -> Option<Request> {
        self.0
            .next_request(period)
            .or_else(|| self.1.next_request(period))
    }

    fn telemetry(&mut self, row: &Telemetry) {
        self.0.telemetry(row);
        self.1.telemetry(row);
    }

    fn notice(&mut self, notice: &Notice) {
        self.0.notice(notice);
        self.1.notice(notice);
    }
}

/// Any number of consoles, chosen at run time (`board` with or without `--live`, `--udp`,
/// `--set`).
#[derive(Default)]
pub struct Consoles<'a>(pub Vec<Box<dyn Console + 'a>>);

impl<'a> Consoles<'a> {
    /// No console yet.
    pub fn new() -> Self {
        Self(Vec::new())
    }

    /// Add `console` after the others.
    pub fn push(&mut self, console: impl Console + 'a) {
        self.0.push(Box::new(console));
    }
}

impl Console for Consoles<'_> {
    fn next_request(&mut self, period: usize) -> Option<Request> {
        self.0.iter_mut().find_map(|c| c.next_request(period))
    }

    fn telemetry(&mut self, row: &Telemetry) {
        for c in &mut self.0 {
            c.telemetry(row);
        }
    }

    fn notice(&mut self, notice: &Notice) {
        for c in &mut self.0 {
            c.notice(notice);
        }
    }
}

/// A console borrowed for the run (a `Schedule` whose answers the caller reads after it).
impl<C: Console + ?Sized> Console for &mut C {
    fn next_request(&mut self, period: usize) -> Option<Request> {
        (**self).next_request(period)
    }

    fn telemetry(&mut self, row: &Telemetry) {
        (**self).telemetry(row);
    }

    fn notice(&mut self, notice: &Notice) {
        (**self).notice(notice);
    }
}

/// One scheduled change: parameter `index` to `value` before the measurement of `period`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Change {
    /// Period index from the start of the scenario.
    pub period: usize,
    /// Index in the board's table.
    pub index: u8,
    /// The new value.
    pub value: f32,
}

/// Changes at fixed periods (`board --set`, and `run --sensor encoder --set`, which predicts
/// it), in period order; the board's answers are kept.
#[derive(Clone, Debug, Default)]
pub struct Schedule {
    /// The changes not sent yet, latest first (popped from the end).
    pending: Vec<Change>,
    /// The board's answers, in order.
    pub answers: Vec<Notice>,
}

impl Schedule {
    /// The changes, sent each before the measurement of its period (ties in the given order).
    pub fn new(mut changes: Vec<Change>) -> Self {
        // Stable: changes at one period keep their order.
        changes.sort_by_key(|c| c.period);
        changes.reverse();
        Self {
            pending: changes,
            answers: Vec::new(),
        }
    }
}

impl Console for Schedule {
    fn next_request(&mut self, period: usize) -> Option<Request> {
        let next = self.pending.last().filter(|c| c.period <= period)?;
        let request = Request::Set {
            index: next.index,
            value: next.value,
        };
        self.pending.pop();
        Some(request)
    }

    fn notice(&mut self, notice: &Notice) {
        self.answers.push(*notice);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_schedule_sends_each_change_once_at_its_period_in_order() {
        let change = |period, index| Change {
            period,
            index,
            value: 1.0,
        };
        let mut s = Schedule::new(vec![change(5, 2), change(3, 0), change(5, 1)]);
        let mut sent = Vec::new();
        for period in 0..10 {
            while let Some(Request::Set { index, .. }) = s.next_request(period) {
                sent.push((period, index));
            }
        }
        assert_eq!(sent, [(3, 0), (5, 2), (5, 1)]);
    }
}
