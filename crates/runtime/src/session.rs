//! The firmware's side of the link protocol, independent of the board.
//!
//! ```text
//! firmware ── Hello (repeated until the host's first byte) ──► host
//!          ◄─ Measurement{seq, counts, reference} ────────────     once per control period
//!             counts → LinkSensor → ControlLoop::tick → controller.step
//!          ── Command{seq, u, faults} ────────────────────────►
//!          ◄─ Stop ────────────────────────────────────────────     end of run: exit
//! ```
//!
//! The tick goes through `twinrotor_core::hw::ControlLoop` (plausibility checks, latched fault,
//! safe command). The host runs this same code to predict a PIL or HIL run bit for bit.

use core::convert::Infallible;

use twinrotor_core::hw::{Actuators, AngleSensor, ControlLoop};
use twinrotor_core::{Controller, Reference};
use twinrotor_link::{
    ControllerId, Faults, FrameDecoder, LinkError, MAX_FRAME_LEN, Message, PROTOCOL_VERSION,
    SequenceCheck, StopReason, encode,
};

use crate::rig::Rig;
use crate::sensor::LatchCounts;

/// Why the firmware ends a run; on QEMU it becomes the process exit code (semihosting).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Exit {
    /// The host sent `Stop{DONE}`: exit code 0.
    Done,
    /// The host sent `Stop` with another reason: exit code 2.
    StoppedByHost,
    /// The host sent a message the firmware never expects (`Hello`, `Command`): exit code 3.
    Protocol,
    /// Too many bad frames in a row: exit code 4.
    Link,
    /// No byte from the host for too long (or the host closed the link): exit code 5.
    Idle,
    /// The controller's configuration was rejected at start-up: exit code 6.
    Config,
    /// A panic: exit code 101.
    Panic,
}

impl Exit {
    /// The process exit code of this reason.
    pub const fn code(self) -> u32 {
        match self {
            Self::Done => 0,
            Self::StoppedByHost => 2,
            Self::Protocol => 3,
            Self::Link => 4,
            Self::Idle => 5,
            Self::Config => 6,
            Self::Panic => 101,
        }
    }

    /// The `Stop` reason the firmware sends before it exits, if it sends one.
    pub const fn stop_reason(self) -> Option<StopReason> {
        match self {
            Self::Done | Self::StoppedByHost => None,
            Self::Protocol | Self::Link => Some(StopReason::PROTOCOL),
            Self::Idle => Some(StopReason::TIMEOUT),
            Self::Config | Self::Panic => Some(StopReason::FAULT),
        }
    }
}

/// Bad frames in a row after which the firmware gives up ([`Exit::Link`]).
pub const MAX_CONSECUTIVE_BAD_FRAMES: u8 = 8;

/// A byte stream to the host.
pub trait Serial {
    /// The next byte from the host; `Ok(None)` if none came within the board's quiet interval
    /// (a fraction of a second: the session repeats its `Hello` meanwhile), or the [`Exit`]
    /// that ends the wait (e.g. [`Exit::Idle`] from the board's watchdog, or the host closed
    /// the link).
    fn read_byte(&mut self) -> Result<Option<u8>, Exit>;
    /// Send all of `bytes` (blocks until they are queued).
    fn write_all(&mut self, bytes: &[u8]);
}

/// Encode `msg` and send it.
pub fn send(serial: &mut impl Serial, msg: &Message) {
    let mut buf = [0u8; MAX_FRAME_LEN];
    // `MAX_FRAME_LEN` fits every message: encoding cannot fail.
    if let Ok(frame) = encode(msg, &mut buf) {
        serial.write_all(frame);
    }
}

/// Motors that are not there (QEMU, the host's prediction): every write succeeds.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoMotors;

impl Actuators for NoMotors {
    type Error = Infallible;

    fn apply(&mut self, _: &twinrotor_core::Command) -> Result<(), Infallible> {
        Ok(())
    }

    fn stop(&mut self) -> Result<(), Infallible> {
        Ok(())
    }
}

/// What a received frame asks the firmware to do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Received {
    /// Run one tick: latch `counts`, then call [`Session::tick`] with `seq` and `reference`.
    Measurement {
        /// Sequence number to answer with.
        seq: u32,
        /// Encoder counts.
        counts: [i32; 2],
        /// Reference of this tick.
        reference: Reference,
    },
    /// End the run.
    Exit(Exit),
    /// Nothing to do (a bad frame that is not yet fatal).
    Nothing,
}

/// The protocol state and the control loop of one run.
#[derive(Debug)]
pub struct Session<S, C, A> {
    control: ControlLoop<S, C, A>,
    hello: Message,
    limits: [f32; 2],
    sequence: SequenceCheck,
    /// Flags for the next command: link or sequence trouble since the previous one.
    pending: Faults,
    bad_frames: u8,
}

impl<S: AngleSensor, C: Controller, A: Actuators> Session<S, C, A> {
    /// A session running `controller` (announced as `id`) on `rig`.
    pub fn new(sensor: S, controller: C, actuators: A, id: ControllerId, rig: &Rig) -> Self {
        Self {
            control: ControlLoop::new(
                sensor,
                controller,
                actuators,
                rig.plausibility,
                rig.max_angle_step,
            ),
            hello: hello(id, rig),
            limits: rig.limits,
            sequence: SequenceCheck::new(),
            pending: Faults::NONE,
            bad_frames: 0,
        }
    }

    /// The first message of a run (repeated until the host answers).
    pub fn hello(&self) -> Message {
        self.hello
    }

    /// Classify one decoded frame (or decoding error) from the host.
    pub fn receive(&mut self, frame: Result<Message, LinkError>) -> Received {
        match frame {
            Ok(Message::Measurement {
                seq,
                counts,
                reference,
                reference_rate,
                ..
            }) => {
                self.bad_frames = 0;
                if self.sequence.check(seq).is_err() {
                    self.pending |= Faults::SEQUENCE;
                }
                Received::Measurement {
                    seq,
                    counts,
                    reference: Reference {
                        angle: reference,
                        rate: reference_rate,
                    },
                }
            }
            Ok(Message::Stop { reason }) if reason == StopReason::DONE => {
                Received::Exit(Exit::Done)
            }
            Ok(Message::Stop { .. }) => Received::Exit(Exit::StoppedByHost),
            Ok(Message::Hello { .. } | Message::Command { .. }) => Received::Exit(Exit::Protocol),
            Err(_) => {
                self.pending |= Faults::LINK;
                self.bad_frames = self.bad_frames.saturating_add(1);
                if self.bad_frames >= MAX_CONSECUTIVE_BAD_FRAMES {
                    Received::Exit(Exit::Link)
                } else {
                    Received::Nothing
                }
            }
        }
    }

    /// One control tick (the sensor must already hold this tick's reading) and its answer.
    pub fn tick(&mut self, seq: u32, reference: &Reference) -> Message {
        let report = self.control.tick(reference);
        let mut faults = core::mem::replace(&mut self.pending, Faults::NONE);
        if report.fault.is_some() {
            // The loop latched a fault and commands zero (the link has no finer flag).
            faults |= Faults::INPUT;
        }
        let at_limit = report
            .command
            .u
            .iter()
            .zip(self.limits)
            .any(|(u, limit)| u.abs() >= limit);
        if at_limit {
            faults |= Faults::SATURATED;
        }
        Message::Command {
            seq,
            u: report.command.u,
            faults,
        }
    }

    /// The control loop (e.g. for its latched fault).
    pub fn control(&self) -> &ControlLoop<S, C, A> {
        &self.control
    }

    /// The sensor (e.g. to tell a guard that the link is lost before the next tick).
    pub fn sensor_mut(&mut self) -> &mut S {
        self.control.sensor_mut()
    }

    /// Report `faults` with the next command.
    pub fn flag(&mut self, faults: Faults) {
        self.pending |= faults;
    }
}

impl<S: AngleSensor + LatchCounts, C: Controller, A: Actuators> Session<S, C, A> {
    /// Handle one frame from the host on a board whose sensor is the link: a measurement is
    /// latched and ticked and its `Command` returned as `Ok(Some(_))`; `Err` ends the run.
    pub fn on_frame(&mut self, frame: Result<Message, LinkError>) -> Result<Option<Message>, Exit> {
        match self.receive(frame) {
            Received::Measurement {
                seq,
                counts,
                reference,
            } => {
                self.sensor_mut().latch(counts);
                Ok(Some(self.tick(seq, &reference)))
            }
            Received::Exit(exit) => Err(exit),
            Received::Nothing => Ok(None),
        }
    }
}

/// The first message of a run of `id` on `rig`.
pub fn hello(id: ControllerId, rig: &Rig) -> Message {
    Message::Hello {
        protocol_version: PROTOCOL_VERSION,
        controller: id,
        period_us: rig.period_us,
    }
}

/// Run a link session to its end: send `Hello` until the host's first byte, then answer every
/// measurement; returns why the run ended (after sending `Stop` where [`Exit::stop_reason`] says
/// so).
///
/// The actuators get every command too (the motors of a HIL board; [`NoMotors`] on QEMU).
pub fn run_link<S, C, A>(serial: &mut impl Serial, session: &mut Session<S, C, A>) -> Exit
where
    S: AngleSensor + LatchCounts,
    C: Controller,
    A: Actuators,
{
    let mut decoder = FrameDecoder::new();
    let mut answered = false;
    send(serial, &session.hello());
    let exit = loop {
        let byte = match serial.read_byte() {
            Ok(Some(byte)) => byte,
            // A Hello sent before the host listened is lost: say it again until it answers.
            Ok(None) if !answered => {
                send(serial, &session.hello());
                continue;
            }
            Ok(None) => continue,
            Err(exit) => break exit,
        };
        answered = true;
        let Some(frame) = decoder.push(byte) else {
            continue;
        };
        match session.on_frame(frame) {
            Ok(Some(reply)) => send(serial, &reply),
            Ok(None) => {}
            Err(exit) => break exit,
        }
    };
    if let Some(reason) = exit.stop_reason() {
        send(serial, &Message::Stop { reason });
    }
    exit
}
