//! Several consoles on one board run: the live view, the UDP stream and a `--set` schedule.
//!
//! Requests come from each console in turn (all of the first's, then the second's, …: the
//! streaming loop asks until `None`); every console sees every telemetry row and every notice,
//! also the answers to another's requests.

use crate::pil::console::{Console, Notice, Request};
use crate::pil::stream::Telemetry;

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
