//! Streaming a scenario's references to a board that drives a real rig (`twinrotor-sim board`):
//!
//! ```text
//! host: Hello check, arming (as `hil`: pil::lockstep::arm over the same LinkTarget)
//!       every period k, on the host's clock: Measurement{seq, reference(t_k)}  (counts 0)
//! board (rig mode): its loop reads its encoders, follows the latest reference and answers
//!       Command{seq, u, faults, angle}: the telemetry of that period
//! host: end of scenario, Ctrl-C or an error: Disarm (motors off), then Stop
//! ```
//!
//! The host does not wait for each answer before the next measurement (a USB serial link's
//! round trip is about the length of a 1 ms period): measurements go out on the host's clock and
//! answers are collected as they come; a period the board did not answer is missing from the
//! telemetry and counted.
//!
//! Memory is constant for any run length: each answer goes to the caller's sink as it arrives
//! (the CSV, the plot recorder), with its reference computed again from the scenario; the run
//! keeps counts only.

use std::time::{Duration, Instant};

use twinrotor_link::{ArmState, Message, StopReason};
use twinrotor_runtime::Handshake;

use super::console::{Console, Notice, Request};
use super::error::PilError;
pub use super::exchange::Telemetry;
use super::link::Port;
use super::lockstep::{self, Answer, FaultCounts, Hello, LockstepConfig, PROGRESS_EVERY, Status};
use super::params::{self, BoardParam};
use super::target::LinkTarget;
use crate::scenario::Scenario;

/// How a board run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ending {
    /// Every period of the scenario was sent.
    Done,
    /// Stopped by Ctrl-C (or SIGTERM).
    Interrupted,
    /// Stopped by the console (the live view's stop key).
    Stopped,
}

/// A finished board run.
#[derive(Clone, Debug, PartialEq)]
pub struct BoardRun {
    /// The board's `Hello`.
    pub hello: Hello,
    /// Periods answered.
    pub answered: usize,
    /// The fault flags of the answers.
    pub faults: FaultCounts,
    /// Measurements sent.
    pub sent: usize,
    /// Frames from the board that were rejected (bad CRC, truncated, ...).
    pub bad_frames: usize,
    /// Latest a measurement went out after its due time, s.
    pub max_late_s: f64,
    /// Wall time of the streaming, s.
    pub wall_s: f64,
    /// The board's `Status` after `Disarm`.
    pub disarmed: Status,
    /// Why the run ended.
    pub ending: Ending,
    /// The configuration checksum the board arms with at the end (its table's, after the
    /// accepted changes).
    pub checksum: u32,
    /// Parameter changes the board accepted and refused.
    pub changes: (usize, usize),
    /// The board's parameter table after `Disarm`, before `Stop` (if asked for: what the
    /// board flew at the end, for `board --save-params`).
    pub table: Option<Vec<BoardParam>>,
}

impl BoardRun {
    /// Periods sent but not answered.
    pub fn missing(&self) -> usize {
        self.sent.saturating_sub(self.answered)
    }
}

/// The measurement of period `k` at `t`: the reference; counts 0 (a rig-mode board ignores
/// them).
fn measurement(seq: u32, t: f64, scenario: &Scenario) -> Message {
    let reference = reference(t, scenario);
    Message::Measurement {
        seq,
        time_us: (t * 1e6).round() as u64,
        counts: [0; 2],
        reference: reference.map(|(angle, _)| angle),
        reference_rate: reference.map(|(_, rate)| rate),
    }
}

/// The reference angle and rate of `scenario` at `t`, as sent (`f32`).
fn reference(t: f64, scenario: &Scenario) -> [(f32, f32); 2] {
    scenario
        .reference_at(t)
        .map(|(angle, rate)| (angle as f32, rate as f32))
}

/// Where each answered period goes, as it arrives.
pub type TelemetrySink<'a> = dyn FnMut(&Telemetry) -> Result<(), PilError> + 'a;

/// What the streaming loop keeps: counts, not periods.
struct Stream<'a, 's, 'c> {
    console: &'c mut dyn Console,
    /// `Status` answers due to console requests (`Arm`, `Disarm`) not yet received.
    statuses_due: usize,
    /// The board's configuration checksum (updated by each `ParamAck`).
    checksum: u32,
    accepted: usize,
    refused: usize,
    first_seq: u32,
    dt: f64,
    scenario: &'s Scenario,
    /// Measurements sent.
    sent: usize,
    /// Answers taken, and the period of the last one.
    answered: usize,
    last_answered: Option<usize>,
    faults: FaultCounts,
    bad_frames: usize,
    frame_timeout: Duration,
    sink: &'a mut TelemetrySink<'a>,
}

impl Stream<'_, '_, '_> {
    /// Take one message from the board during the stream: a `Command` of a period sent is
    /// telemetry, a `Status`, `ParamAck` or `ParamRefused` answers a console request;
    /// anything else ends the run.
    fn take(&mut self, msg: Message) -> Result<(), PilError> {
        match msg {
            Message::Command {
                seq,
                u,
                faults,
                angle,
            } => {
                let period = seq.wrapping_sub(self.first_seq) as usize;
                if period >= self.sent {
                    return Err(PilError::Protocol(format!(
                        "the board answered period {seq}, which was not sent"
                    )));
                }
                let t = period as f64 * self.dt;
                // The reference sent for that period, computed again (the same f32 values).
                let reference = reference(t, self.scenario);
                self.answered += 1;
                self.last_answered = Some(period);
                self.faults.add(faults);
                let row = Telemetry {
                    period,
                    t,
                    reference,
                    answer: Answer { u, faults, angle },
                    checksum: self.checksum,
                };
                self.console.telemetry(&row);
                (self.sink)(&row)
            }
            Message::Status {
                state,
                reason,
                valid_readings,
            } if self.statuses_due > 0 => {
                self.statuses_due -= 1;
                self.console.notice(&Notice::Status(Status {
                    state,
                    reason,
                    valid_readings,
                }));
                Ok(())
            }
            answer @ (Message::ParamAck { .. } | Message::ParamRefused { .. }) => {
                let notice = params::notice(&answer);
                match notice {
                    Some(Notice::Accepted { checksum, .. }) => {
                        self.checksum = checksum;
                        self.accepted += 1;
                    }
                    _ => self.refused += 1,
                }
                if let Some(notice) = notice {
                    self.console.notice(&notice);
                }
                Ok(())
            }
            Message::Stop { reason } => Err(PilError::StoppedByPeer {
                reason,
                during: "while streaming references".into(),
            }),
            other => Err(PilError::Protocol(format!(
                "unexpected {other:?} while streaming references"
            ))),
        }
    }

    /// Collect answers until `deadline` (none may come).
    fn collect_until<P: Port>(
        &mut self,
        target: &mut LinkTarget<P>,
        deadline: Instant,
    ) -> Result<(), PilError> {
        loop {
            let remaining = deadline.saturating_duration_since(Instant::now());
            match target
                .link_mut()
                .recv(remaining, "while streaming references")
            {
                Ok(msg) => self.take(msg)?,
                Err(PilError::Timeout { .. }) => return Ok(()),
                Err(PilError::Frame { .. }) => self.bad_frames += 1,
                Err(other) => return Err(other),
            }
            if remaining.is_zero() {
                return Ok(());
            }
        }
    }

    /// After the last measurement: collect until the last period sent is answered, or one
    /// frame timeout.
    fn collect_last<P: Port>(&mut self, target: &mut LinkTarget<P>) -> Result<(), PilError> {
        let last = self.sent.saturating_sub(1);
        let deadline = Instant::now() + self.frame_timeout;
        while self.last_answered.is_none_or(|period| period < last) {
            let remaining = deadline.saturating_duration_since(Instant::now());
            match target
                .link_mut()
                .recv(remaining, "while waiting for the last answers")
            {
                Ok(msg) => self.take(msg)?,
                Err(PilError::Timeout { .. }) => return Ok(()),
                Err(PilError::Frame { .. }) => self.bad_frames += 1,
                Err(other) => return Err(other),
            }
        }
        Ok(())
    }
}

/// Send `Disarm` and wait for its `Status` (answers still in flight are kept as telemetry,
/// and the `Status`es of earlier console requests go to the console: the board answers in
/// order).
fn disarm<P: Port>(
    target: &mut LinkTarget<P>,
    stream: &mut Stream<'_, '_, '_>,
) -> Result<Status, PilError> {
    target
        .link_mut()
        .send(&Message::Disarm, "while sending Disarm")?;
    let deadline = Instant::now() + stream.frame_timeout;
    loop {
        let remaining = deadline.saturating_duration_since(Instant::now());
        match target.link_mut().recv(
            remaining,
            "while waiting for the board's Status after Disarm",
        )? {
            Message::Status {
                state,
                reason,
                valid_readings,
            } if stream.statuses_due == 0 => {
                return Ok(Status {
                    state,
                    reason,
                    valid_readings,
                });
            }
            other => stream.take(other)?,
        }
    }
}

/// Motors off on every way out: `Disarm`, then `Stop` (also if `Disarm` failed). Once the
/// board has answered `Disarm` its motors are off; a failed `Stop` after that is not an
/// error (a simulated board or QEMU may close the link as soon as it reads it). With
/// `table`, the board's parameter table is read between the two (a board's table lives until
/// `Stop`).
fn shut_down<P: Port>(
    target: &mut LinkTarget<P>,
    stream: &mut Stream<'_, '_, '_>,
    table: Option<&mut Option<Result<Vec<BoardParam>, PilError>>>,
) -> Result<Status, PilError> {
    let status = disarm(target, stream);
    if let (Ok(_), Some(table)) = (&status, table) {
        *table = Some(params::read_table(target));
    }
    let _ = target.link_mut().send(
        &Message::Stop {
            reason: StopReason::DONE,
        },
        "while sending Stop",
    );
    status
}

/// Stream `scenario`'s references to the board behind `target`, whose `Hello` was `hello`
/// (from [`super::Target::start`]), for `config.ticks()` periods on the host's clock, after
/// the `Hello` check and arming with `handshake` (as `hil`);
/// `interrupted` is asked once per period (Ctrl-C), `console` before each period for its
/// requests (`super::console`: arm, disarm, stop, parameter changes) and told every answer;
/// with `read_table` the board's parameter table is read after the last `Disarm`
/// ([`BoardRun::table`]);
/// `progress` gets 0 once the board is armed,
/// then the periods sent every [`PROGRESS_EVERY`] periods and at the end; `sink` gets each
/// answered period as it arrives, in the order received (an error from it ends the run). The
/// board is disarmed and stopped on every way out once armed.
#[allow(clippy::too_many_arguments)]
pub fn stream_references<'a, P: Port>(
    target: &mut LinkTarget<P>,
    hello: Hello,
    scenario: &Scenario,
    config: &LockstepConfig,
    handshake: &Handshake,
    interrupted: &mut dyn FnMut() -> bool,
    console: &mut dyn Console,
    read_table: bool,
    progress: &mut dyn FnMut(usize),
    frame_timeout: Duration,
    sink: &'a mut TelemetrySink<'a>,
) -> Result<BoardRun, PilError> {
    lockstep::check_hello(&hello, handshake.controller, config.dt)?;
    let armed = lockstep::arm(target, handshake, |seq| measurement(seq, 0.0, scenario));
    let n = config.ticks();
    let mut stream = Stream {
        console,
        statuses_due: 0,
        checksum: handshake.config_checksum,
        accepted: 0,
        refused: 0,
        first_seq: *armed.as_ref().unwrap_or(&0),
        dt: config.dt,
        scenario,
        sent: 0,
        answered: 0,
        last_answered: None,
        faults: FaultCounts::default(),
        bad_frames: 0,
        frame_timeout,
        sink,
    };
    let first_seq = match armed {
        Ok(seq) => seq,
        Err(e) => {
            // An `Arm` may have gone through before the failure: motors off anyway.
            let _ = shut_down(target, &mut stream, None);
            return Err(e);
        }
    };
    // Armed: the caller hears of it (0 periods done) before the first period.
    progress(0);
    let started = Instant::now();
    let mut max_late = Duration::ZERO;
    let mut ending = Ending::Done;
    let streamed = (|| -> Result<(), PilError> {
        for k in 0..n {
            if interrupted() {
                ending = Ending::Interrupted;
                return Ok(());
            }
            while let Some(request) = stream.console.next_request(k) {
                let message = match request {
                    Request::Stop => {
                        ending = Ending::Stopped;
                        return Ok(());
                    }
                    Request::Arm => {
                        stream.statuses_due += 1;
                        Handshake::new(handshake.controller, handshake.period_us, stream.checksum)
                            .arm_request()
                    }
                    Request::Disarm => {
                        stream.statuses_due += 1;
                        Message::Disarm
                    }
                    Request::Set { index, value } => Message::ParamSet { index, value },
                };
                target
                    .link_mut()
                    .send(&message, &format!("while sending {request:?}"))?;
            }
            let due = started + Duration::from_secs_f64(k as f64 * config.dt);
            stream.collect_until(target, due)?;
            max_late = max_late.max(Instant::now().saturating_duration_since(due));
            let t = k as f64 * config.dt;
            let msg = measurement(first_seq.wrapping_add(k as u32), t, scenario);
            stream.sent += 1;
            target.link_mut().send(
                &msg,
                &format!("while sending the measurement of period {k}"),
            )?;
            if (k + 1) % PROGRESS_EVERY == 0 {
                progress(k + 1);
            }
        }
        progress(n);
        stream.collect_last(target)
    })();
    let wall_s = started.elapsed().as_secs_f64();
    let mut table = None;
    let shut = shut_down(target, &mut stream, read_table.then_some(&mut table));
    let disarmed = match (streamed, shut) {
        (Ok(()), Ok(status)) if status.state == ArmState::Disarmed => status,
        (Ok(()), Ok(status)) => {
            return Err(PilError::Protocol(format!(
                "the board answered Disarm with state {:?} ({}): cut the motor power",
                status.state,
                status.reason.as_str()
            )));
        }
        (Ok(()), Err(e)) => {
            return Err(PilError::WhileArmed {
                error: Box::new(PilError::Protocol("disarming at the end of the run".into())),
                shutdown: Some(Box::new(e)),
            });
        }
        (Err(error), shut) => {
            return Err(PilError::WhileArmed {
                error: Box::new(error),
                shutdown: shut.err().map(Box::new),
            });
        }
    };
    Ok(BoardRun {
        hello,
        sent: stream.sent,
        answered: stream.answered,
        faults: stream.faults,
        bad_frames: stream.bad_frames,
        max_late_s: max_late.as_secs_f64(),
        wall_s,
        disarmed,
        ending,
        checksum: stream.checksum,
        changes: (stream.accepted, stream.refused),
        table: table.transpose()?,
    })
}
