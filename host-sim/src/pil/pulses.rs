//! The link side of the bring-up check (`twinrotor-sim board check`): measurements on the
//! host's clock, check pulses in between, every answer recorded.
//!
//! ```text
//! host: Disarm; every period on the host's clock: Measurement{seq, reference 0} (counts 0)
//!       CheckPulse{motor, command}, repeated each period until the board has enough readings
//! board: Status{Checking}; ticks k = 1 … P: Command{u = command·k/P, CHECK}, then DISARMED
//! host: settle periods with the motors off, Disarm; the next pulse; at the end Disarm, Stop
//! ```
//!
//! The measurements only keep the board's link alive and, on a board that ticks per
//! measurement (`sim-board`), its clock; a rig-mode board reads its own encoders. Every answer
//! goes into a [`Recording`], one slot per period sent (`None`: not answered), for the
//! analysis of `crate::check`.

use std::time::{Duration, Instant};

use twinrotor_link::{ArmState, Faults, Message, StatusReason, StopReason};

use super::error::PilError;
use super::link::Port;
use super::lockstep::{Answer, Status};
use super::target::LinkTarget;

/// One check pulse as the host asked for it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PulseRequest {
    /// The motor, 0 or 1.
    pub motor: u8,
    /// The ramp's final command, command units.
    pub command: f32,
}

/// Every period of a check session, as answered.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recording {
    /// Per period sent, the board's answer (`None`: not answered).
    pub periods: Vec<Option<Answer>>,
    /// The pulses the board accepted, in order, with the period of the request.
    pub pulses: Vec<(PulseRequest, usize)>,
    /// Frames from the board that were rejected (bad CRC, truncated, ...).
    pub bad_frames: usize,
}

/// Why a check session stopped short: the board refused a pulse or a request failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// The board refused the pulse for this reason.
    Refused(StatusReason),
    /// The board did not collect enough valid readings within the wait.
    NoReadings,
}

/// When the next measurement goes out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pacing {
    /// One per period on the host's clock, answers collected as they come (a board that ticks
    /// on its own timer needs its references in real time).
    Clock,
    /// Each after the answer to the one before (a simulated board that ticks per measurement:
    /// as fast as it answers).
    Lockstep,
}

/// A check session with the board behind `target`: the clock, the sequence and the recording.
pub struct CheckSession<'t, P> {
    target: &'t mut LinkTarget<P>,
    pacing: Pacing,
    dt: f64,
    started: Instant,
    frame_timeout: Duration,
    /// The answer to the last request, once it came.
    status: Option<Status>,
    /// What was recorded.
    pub recording: Recording,
    /// The board answered something other than its Hello.
    answered: bool,
    interrupted: &'t mut dyn FnMut() -> bool,
}

/// The measurement of period `seq`: zero reference, counts 0 (a rig-mode board ignores them).
fn measurement(seq: u32, dt: f64) -> Message {
    Message::Measurement {
        seq,
        time_us: (f64::from(seq) * dt * 1e6).round() as u64,
        counts: [0; 2],
        reference: [0.0; 2],
        reference_rate: [0.0; 2],
    }
}

impl<'t, P: Port> CheckSession<'t, P> {
    /// A session over `target` (its `Hello` already checked) at period `dt`; `interrupted` is
    /// asked once per period (Ctrl-C).
    pub fn new(
        target: &'t mut LinkTarget<P>,
        pacing: Pacing,
        dt: f64,
        frame_timeout: Duration,
        interrupted: &'t mut dyn FnMut() -> bool,
    ) -> Self {
        Self {
            target,
            pacing,
            dt,
            started: Instant::now(),
            frame_timeout,
            status: None,
            recording: Recording::default(),
            answered: false,
            interrupted,
        }
    }

    /// Periods sent so far.
    pub fn sent(&self) -> usize {
        self.recording.periods.len()
    }

    /// Take one message from the board: a `Command` of a period sent, or a `Status`.
    fn take(&mut self, msg: Message) -> Result<(), PilError> {
        let first = !self.answered;
        self.answered |= !matches!(msg, Message::Hello { .. });
        match msg {
            Message::Command {
                seq,
                u,
                faults,
                angle,
            } => {
                let slot = self
                    .recording
                    .periods
                    .get_mut(seq as usize)
                    .ok_or_else(|| {
                        PilError::Protocol(format!(
                            "the board answered period {seq}, which was not sent"
                        ))
                    })?;
                *slot = Some(Answer { u, faults, angle });
                Ok(())
            }
            Message::Status {
                state,
                reason,
                valid_readings,
            } => {
                self.status = Some(Status {
                    state,
                    reason,
                    valid_readings,
                });
                Ok(())
            }
            // Repeats of the Hello sent before the board heard the host may still be queued;
            // one after its first answer is a board that restarted.
            Message::Hello { .. } if first => Ok(()),
            Message::Hello { .. } => Err(PilError::Protocol(
                "the board restarted (a new Hello) during the bring-up check".into(),
            )),
            Message::Stop { reason } => Err(PilError::StoppedByPeer {
                reason,
                during: "during the bring-up check".into(),
            }),
            other => Err(PilError::Protocol(format!(
                "unexpected {other:?} during the bring-up check"
            ))),
        }
    }

    /// Take the board's next message, waiting at most until `deadline` (`false`: none came).
    fn collect_one(&mut self, deadline: Instant) -> Result<bool, PilError> {
        let remaining = deadline.saturating_duration_since(Instant::now());
        match self
            .target
            .link_mut()
            .recv(remaining, "during the bring-up check")
        {
            Ok(msg) => self.take(msg).map(|()| true),
            Err(PilError::Timeout { .. }) => Ok(false),
            Err(PilError::Frame { .. }) => {
                self.recording.bad_frames += 1;
                Ok(true)
            }
            Err(other) => Err(other),
        }
    }

    /// Collect answers until `deadline`.
    fn collect_until(&mut self, deadline: Instant) -> Result<(), PilError> {
        loop {
            let remaining = deadline.saturating_duration_since(Instant::now());
            match self
                .target
                .link_mut()
                .recv(remaining, "during the bring-up check")
            {
                Ok(msg) => self.take(msg)?,
                Err(PilError::Timeout { .. }) => return Ok(()),
                Err(PilError::Frame { .. }) => self.recording.bad_frames += 1,
                Err(other) => return Err(other),
            }
            if remaining.is_zero() {
                return Ok(());
            }
        }
    }

    /// Send the next period's measurement at its due time (collecting answers until then).
    fn tick(&mut self) -> Result<(), PilError> {
        if (self.interrupted)() {
            return Err(PilError::Protocol("interrupted (Ctrl-C)".into()));
        }
        let k = self.sent();
        if self.pacing == Pacing::Clock {
            let due = self.started + Duration::from_secs_f64(k as f64 * self.dt);
            self.collect_until(due)?;
        }
        self.recording.periods.push(None);
        self.target.link_mut().send(
            &measurement(k as u32, self.dt),
            &format!("while sending the measurement of period {k}"),
        )?;
        if self.pacing == Pacing::Lockstep {
            let deadline = Instant::now() + self.frame_timeout;
            while self.recording.periods[k].is_none() {
                if !self.collect_one(deadline)? {
                    return Err(PilError::Timeout {
                        what: format!("the board's answer to period {k}"),
                        after: self.frame_timeout,
                    });
                }
            }
        }
        Ok(())
    }

    /// Stream `n` more periods.
    pub fn run(&mut self, n: usize) -> Result<(), PilError> {
        (0..n).try_for_each(|_| self.tick())
    }

    /// Send `request` and keep streaming until its `Status` arrives (within the frame
    /// timeout).
    pub fn request(&mut self, request: &Message) -> Result<Status, PilError> {
        self.status = None;
        self.target
            .link_mut()
            .send(request, "while sending a request during the check")?;
        let deadline = Instant::now() + self.frame_timeout;
        loop {
            if let Some(status) = self.status.take() {
                return Ok(status);
            }
            if Instant::now() >= deadline {
                return Err(PilError::Timeout {
                    what: format!("the board's Status after {request:?}"),
                    after: self.frame_timeout,
                });
            }
            match self.pacing {
                Pacing::Clock => self.tick()?,
                Pacing::Lockstep => {
                    self.collect_one(deadline)?;
                }
            }
        }
    }

    /// `Disarm`: the board must answer Disarmed (motors off).
    pub fn disarm(&mut self) -> Result<(), PilError> {
        let status = self.request(&Message::Disarm)?;
        if status.state == ArmState::Disarmed {
            Ok(())
        } else {
            Err(PilError::Protocol(format!(
                "the board answered Disarm with state {:?} ({}): cut the motor power",
                status.state,
                status.reason.as_str()
            )))
        }
    }

    /// Ask for `pulse` once per period until the board accepts it (at most `wait` periods:
    /// it needs enough valid readings after a Disarm), then stream until the pulse is over
    /// (the first answer after it without `CHECK`, at most `max_periods`) and `settle`
    /// periods more with the motors off, then `Disarm`.
    pub fn pulse(
        &mut self,
        pulse: PulseRequest,
        wait: usize,
        max_periods: usize,
        settle: usize,
    ) -> Result<Result<(), Refusal>, PilError> {
        let request = Message::CheckPulse {
            motor: pulse.motor,
            command: pulse.command,
        };
        // Each request streams at least one period: the board counts readings meanwhile.
        let asked_from = self.sent();
        loop {
            let status = self.request(&request)?;
            let waiting = matches!(
                status.reason,
                StatusReason::NOT_ENOUGH_READINGS | StatusReason::LOOP_FAULT
            );
            match status.state {
                ArmState::Checking => break,
                ArmState::Disarmed if waiting && self.sent() - asked_from < wait => {
                    if self.pacing == Pacing::Lockstep {
                        self.tick()?;
                    }
                }
                ArmState::Disarmed if waiting => return Ok(Err(Refusal::NoReadings)),
                _ => return Ok(Err(Refusal::Refused(status.reason))),
            }
        }
        self.recording.pulses.push((pulse, self.sent()));
        let start = self.sent();
        // Until an answer after the pulse's first one has no CHECK flag (the pulse is over).
        let over = |rec: &Recording| {
            let answers = || rec.periods[start..].iter().flatten();
            answers().any(|a| a.faults.contains(Faults::CHECK))
                && answers()
                    .skip_while(|a| !a.faults.contains(Faults::CHECK))
                    .any(|a| !a.faults.contains(Faults::CHECK))
        };
        while !over(&self.recording) && self.sent() - start < max_periods {
            self.tick()?;
        }
        self.run(settle)?;
        self.disarm()?;
        Ok(Ok(()))
    }

    /// The end of the session: collect the last answers, `Disarm`, then `Stop` (a failed
    /// `Stop` after a successful `Disarm` is not an error: the motors are off).
    pub fn finish(&mut self) -> Result<(), PilError> {
        let disarmed = self.disarm().and_then(|()| self.collect_last());
        let _ = self.target.link_mut().send(
            &Message::Stop {
                reason: StopReason::DONE,
            },
            "while sending Stop",
        );
        disarmed
    }

    /// Collect answers until every period sent is answered, at most one frame timeout.
    fn collect_last(&mut self) -> Result<(), PilError> {
        let deadline = Instant::now() + self.frame_timeout;
        while self.recording.periods.iter().any(Option::is_none) && Instant::now() < deadline {
            let remaining = deadline.saturating_duration_since(Instant::now());
            match self
                .target
                .link_mut()
                .recv(remaining, "while waiting for the last answers")
            {
                Ok(msg) => self.take(msg)?,
                Err(PilError::Timeout { .. }) => return Ok(()),
                Err(PilError::Frame { .. }) => self.recording.bad_frames += 1,
                Err(other) => return Err(other),
            }
        }
        Ok(())
    }

    /// On an error: motors off as far as the link still allows (`Disarm` without waiting for
    /// its answer, then `Stop`).
    pub fn abort(&mut self) {
        let link = self.target.link_mut();
        let _ = link.send(&Message::Disarm, "while sending Disarm");
        let _ = link.send(
            &Message::Stop {
                reason: StopReason::DONE,
            },
            "while sending Stop",
        );
    }
}
