//! The whole firmware session as one event-driven state machine: bytes in, timer periods in,
//! bytes out, and the motor command out through the session's actuators.
//!
//! ```text
//!            bytes ──► Driver::bytes ─► FrameDecoder ─► Session::receive ─┐
//!   lost bytes ──► Driver::lost (a truncated frame)                       │
//!   timer period ──► Driver::period: Hello repeats, link watchdog,        ├─► Sink (frames)
//!                    (rig) the control tick on the board's own sensor    │    motors (Gate)
//!   quiet interval ──► Driver::quiet (blocking transports)               ─┘
//! ```
//!
//! A board layer only moves bytes (its UART, semihosting, a host pipe) and runs a timer; the
//! [`Driver`] keeps everything else: the decoder, the `Hello` repeats until the host answers,
//! the count of periods without a measurement, when the loop ticks and which frame answers
//! which, and how a run ends ([`Driver::finish`]: motors off, `Stop` where due). The host's
//! prediction of a board (`twinrotor-sim`'s `HostRuntime`) drives the same machine.
//!
//! Two modes ([`Mode`]):
//! - **lockstep** (PIL, HIL): the counts of each measurement are the reading; each measurement
//!   runs one tick as soon as it is decoded and is answered with its `Command`. The timer is
//!   the link watchdog while armed.
//! - **rig**: the board's own sensor (encoders) is the reading; each timer period runs one tick
//!   on the latest measurement's reference, and the first tick after a measurement answers it.
//!
//! Nothing here allocates or panics; the board calls it from one context (one task).

use twinrotor_core::hw::{Actuators, AngleSensor};
use twinrotor_core::{Controller, Reference};
use twinrotor_link::{FrameDecoder, LinkError, MAX_FRAME_LEN, Message, encode};

use crate::sensor::LatchCounts;
use crate::session::{Exit, Received, Session};

/// Where the driver's frames go: the board's transmit path.
///
/// Any `FnMut(&[u8])` is a sink:
///
/// ```
/// use twinrotor_link::{FrameDecoder, Message};
/// use twinrotor_runtime::driver::{Sink, send};
///
/// let mut out = Vec::new();
/// send(&mut |bytes: &[u8]| out.extend_from_slice(bytes), &Message::Disarm);
/// assert_eq!(FrameDecoder::new().push_slice(&out).next(), Some(Ok(Message::Disarm)));
/// ```
pub trait Sink {
    /// Queue or send all of `bytes`, one whole frame (a board that cannot take it all drops
    /// it whole: the host then times out on it rather than receiving half of it).
    fn write_all(&mut self, bytes: &[u8]);
}

impl<F: FnMut(&[u8])> Sink for F {
    fn write_all(&mut self, bytes: &[u8]) {
        self(bytes)
    }
}

/// Encode `msg` and hand the frame to `out` (example: [`Sink`]).
pub fn send(out: &mut dyn Sink, msg: &Message) {
    let mut buf = [0u8; MAX_FRAME_LEN];
    // `MAX_FRAME_LEN` fits every message: encoding cannot fail.
    if let Ok(frame) = encode(msg, &mut buf) {
        out.write_all(frame);
    }
}

/// When the loop ticks and where its reading comes from.
///
/// ```
/// use twinrotor_runtime::driver::Mode;
///
/// assert_ne!(Mode::Lockstep, Mode::Rig);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Mode {
    /// Each measurement's counts are latched into the sensor and tick the loop at once (PIL,
    /// HIL).
    Lockstep,
    /// Each timer period ticks the loop on the board's own sensor with the latest reference.
    Rig,
}

/// The session of one run, driven by events (see the module docs).
///
/// ```
/// use twinrotor_link::{ControllerId, FrameDecoder, MAX_FRAME_LEN, Message, encode};
/// use twinrotor_runtime::driver::Driver;
/// use twinrotor_runtime::{ArmingConfig, LinkSensor, NoMotors, Session};
/// # use twinrotor_core::{Command, Controller, Measurement, Reference};
/// # struct Hold; // commands 0.5 on both motors
/// # impl Controller for Hold {
/// #     fn step(&mut self, _: &Reference, _: &Measurement) -> Command {
/// #         Command { u: [0.5; 2] }
/// #     }
/// #     fn reset(&mut self) {}
/// #     fn period(&self) -> f32 {
/// #         0.01
/// #     }
/// # }
/// let config = ArmingConfig { readings_to_arm: 2, link_loss_periods: 5 };
/// let tras = twinrotor_rig::papers::inteco().firmware_constants();
/// let sensor = LinkSensor::new(&tras).unwrap();
/// let session = Session::new(sensor, Hold, NoMotors, ControllerId::Ccpid, &tras, 42, config);
/// // A Hello at start, then one every 3 timer periods until the host's first frame.
/// let mut driver = Driver::lockstep(session, 3);
/// let mut out = Vec::new();
/// let mut sink = |bytes: &[u8]| out.extend_from_slice(bytes);
/// driver.start(&mut sink);
/// for _ in 0..3 {
///     driver.period(&mut sink)?;
/// }
/// let measurement = Message::Measurement {
///     seq: 0,
///     time_us: 0,
///     counts: [0; 2],
///     reference: [0.0; 2],
///     reference_rate: [0.0; 2],
/// };
/// let mut buf = [0u8; MAX_FRAME_LEN];
/// driver.bytes(encode(&measurement, &mut buf).unwrap(), &mut sink)?;
/// let sent: Vec<_> = FrameDecoder::new().push_slice(&out).map(Result::unwrap).collect();
/// let hello = driver.session().hello();
/// assert_eq!(sent[..2], [hello, hello]);
/// assert!(matches!(sent[2], Message::Command { seq: 0, u: [0.0, 0.0], .. })); // disarmed
/// # Ok::<(), twinrotor_runtime::Exit>(())
/// ```
#[derive(Debug)]
pub struct Driver<S, C, A> {
    session: Session<S, C, A>,
    decoder: FrameDecoder,
    /// Lockstep: how a measurement's counts reach the sensor. `None`: rig mode.
    latch: Option<fn(&mut S, [i32; 2])>,
    /// Timer periods between two `Hello`s until the host's first frame (at least 1).
    hello_every: u32,
    /// The host has sent a valid frame: no more `Hello` repeats.
    answered: bool,
    /// Timer periods since the last valid measurement (since start before the first).
    periods: u32,
    /// Rig mode: the latest measurement's sequence number and reference.
    latest: Option<(u32, Reference)>,
    /// Rig mode: `latest` has not been answered yet (the next tick answers it).
    fresh: bool,
}

impl<S: AngleSensor + LatchCounts, C: Controller, A: Actuators> Driver<S, C, A> {
    /// A driver in [`Mode::Lockstep`]: the sensor is the link's (its counts latched from each
    /// measurement); `hello_every` timer periods between two `Hello`s until the host answers.
    pub fn lockstep(session: Session<S, C, A>, hello_every: u32) -> Self {
        Self::with(
            session,
            hello_every,
            Some(|sensor: &mut S, counts| sensor.latch(counts)),
        )
    }
}

impl<S: AngleSensor, C: Controller, A: Actuators> Driver<S, C, A> {
    /// A driver in [`Mode::Rig`]: the sensor is the board's own; `hello_every` timer periods
    /// between two `Hello`s until the host answers.
    pub fn rig(session: Session<S, C, A>, hello_every: u32) -> Self {
        Self::with(session, hello_every, None)
    }

    fn with(
        session: Session<S, C, A>,
        hello_every: u32,
        latch: Option<fn(&mut S, [i32; 2])>,
    ) -> Self {
        Self {
            session,
            decoder: FrameDecoder::new(),
            latch,
            hello_every: hello_every.max(1),
            answered: false,
            periods: 0,
            latest: None,
            fresh: false,
        }
    }

    /// Switch to [`Mode::Rig`] (the sensor's reading is then the board's: e.g. a simulated
    /// rig that latches its own counts before each [`Self::period`]).
    pub fn set_rig_mode(&mut self) {
        self.latch = None;
    }

    /// The mode.
    pub fn mode(&self) -> Mode {
        match self.latch {
            Some(_) => Mode::Lockstep,
            None => Mode::Rig,
        }
    }

    /// Rig mode: a measurement was accepted that the next [`Self::period`] answers.
    pub fn awaits_tick(&self) -> bool {
        self.fresh
    }

    /// Start of the run: the first `Hello`.
    pub fn start(&mut self, out: &mut dyn Sink) {
        send(out, &self.session.hello());
    }

    /// Bytes received from the host, in order; `Err` ends the run (then call
    /// [`Self::finish`]). Frames are answered through `out` as they complete.
    pub fn bytes(&mut self, bytes: &[u8], out: &mut dyn Sink) -> Result<(), Exit> {
        for &byte in bytes {
            if let Some(frame) = self.decoder.push(byte) {
                self.frame(frame, out)?;
            }
        }
        Ok(())
    }

    /// The board lost received bytes (an overrun, framing or noise error, a full queue): the
    /// frame being received is dropped and counts as one bad frame.
    pub fn lost(&mut self, out: &mut dyn Sink) -> Result<(), Exit> {
        self.decoder.reset();
        self.frame(Err(LinkError::Truncated), out)
    }

    /// One frame decoded elsewhere (e.g. by a host's own link reader); `Err` ends the run.
    pub fn frame(
        &mut self,
        frame: Result<Message, LinkError>,
        out: &mut dyn Sink,
    ) -> Result<(), Exit> {
        // A decoded message: the host listens (a bad frame may be line noise).
        self.answered |= frame.is_ok();
        match self.session.receive(frame) {
            Received::Measurement {
                seq,
                counts,
                reference,
            } => {
                self.periods = 0;
                match self.latch {
                    Some(latch) => {
                        latch(self.session.sensor_mut(), counts);
                        let reply = self.session.tick(seq, &reference);
                        send(out, &reply);
                    }
                    None => {
                        self.latest = Some((seq, reference));
                        self.fresh = true;
                    }
                }
                Ok(())
            }
            Received::Reply(reply) => {
                send(out, &reply);
                Ok(())
            }
            Received::Exit(exit) => Err(exit),
            Received::Nothing => Ok(()),
        }
    }

    /// One period of the board's timer: while armed, a whole period without a measurement
    /// counts towards link loss (more than `link_loss_periods`: failsafe), a `Hello` every `hello_every` periods until the host answers,
    /// and in rig mode the control tick (the period's `Command` goes out if it is the first
    /// tick on a measurement: one `Command` per `Measurement`, as in lockstep).
    pub fn period(&mut self, out: &mut dyn Sink) -> Result<(), Exit> {
        self.periods = self.periods.saturating_add(1);
        // The period in which a measurement arrived is not a lost one. While the motors are
        // off a late measurement is harmless: it does not restart the count of valid readings
        // (in lockstep the plant waits for the board; a rig's readings are its encoders), so
        // a host whose round trip is near one period can still arm. Armed, each counts.
        if self.periods > 1 && self.session.arming().motors_enabled() {
            self.session.periods_lost(1);
        }
        if !self.answered && self.periods.is_multiple_of(self.hello_every) {
            send(out, &self.session.hello());
        }
        if self.latch.is_none() {
            let (seq, reference) = self.latest.unwrap_or((0, Reference::default()));
            let reply = self.session.tick(seq, &reference);
            if core::mem::replace(&mut self.fresh, false) {
                send(out, &reply);
            }
        }
        Ok(())
    }

    /// A blocking transport's quiet interval (no byte for that long) of `periods` control
    /// periods: a `Hello` again until the host answers, after that `periods` lost periods
    /// (0 for a transport without a real-time contract, e.g. lockstep in emulation).
    pub fn quiet(&mut self, periods: u32, out: &mut dyn Sink) {
        if self.answered {
            self.session.periods_lost(periods);
        } else {
            send(out, &self.session.hello());
        }
    }

    /// End of the run for `exit`: motors off now, and `Stop` to the host where
    /// [`Exit::stop_reason`] says so; `false` if stopping the motors failed.
    pub fn finish(&mut self, exit: Exit, out: &mut dyn Sink) -> bool {
        let stopped = self.session.stop_motors();
        if let Some(reason) = exit.stop_reason() {
            send(out, &Message::Stop { reason });
        }
        stopped
    }

    /// The session (its arming state, the control loop's latched fault, the `Hello`).
    pub fn session(&self) -> &Session<S, C, A> {
        &self.session
    }

    /// The session, for a board without a host (standalone: its button's requests, its own
    /// reference's ticks).
    pub fn session_mut(&mut self) -> &mut Session<S, C, A> {
        &mut self.session
    }
}

/// A blocking byte stream to the host, for [`run_link`].
///
/// ```
/// use twinrotor_link::{FrameDecoder, Message};
/// use twinrotor_runtime::{Exit, Serial};
///
/// struct Out(Vec<u8>); // sends into a buffer, never receives
/// impl Serial for Out {
///     fn read_byte(&mut self) -> Result<Option<u8>, Exit> {
///         Err(Exit::Idle)
///     }
///     fn write_all(&mut self, bytes: &[u8]) {
///         self.0.extend_from_slice(bytes)
///     }
/// }
/// let out = Out(Vec::new());
/// assert_eq!(out.quiet_interval_us(), 0);
/// ```
pub trait Serial {
    /// The next byte from the host; `Ok(None)` if none came within the board's quiet interval
    /// (a fraction of a second: the session repeats its `Hello` meanwhile), or the [`Exit`]
    /// that ends the wait (e.g. [`Exit::Idle`] from the board's watchdog, or the host closed
    /// the link).
    fn read_byte(&mut self) -> Result<Option<u8>, Exit>;
    /// Send all of `bytes` (blocks until they are queued).
    fn write_all(&mut self, bytes: &[u8]);
    /// The length of the quiet interval after which [`Serial::read_byte`] returns `Ok(None)`,
    /// µs; 0 if it never does. Once the host has answered, each quiet interval counts as that
    /// many lost control periods (the link watchdog of [`crate::arming`]).
    fn quiet_interval_us(&self) -> u32 {
        0
    }
}

/// Run `driver` on a blocking `serial` to the end of the session: `Hello` (again after every
/// quiet interval until the host answers), every byte into the driver, `Stop` where
/// [`Exit::stop_reason`] says so; returns why the run ended.
///
/// ```
/// use twinrotor_link::{FrameDecoder, MAX_FRAME_LEN, Message, StopReason, encode};
/// use twinrotor_runtime::driver::{Driver, run_link};
/// use twinrotor_runtime::{Exit, Serial};
/// # use twinrotor_core::{Command, Controller, Measurement, Reference};
/// # struct Hold; // commands 0.5 on both motors
/// # impl Controller for Hold {
/// #     fn step(&mut self, _: &Reference, _: &Measurement) -> Command {
/// #         Command { u: [0.5; 2] }
/// #     }
/// #     fn reset(&mut self) {}
/// #     fn period(&self) -> f32 {
/// #         0.01
/// #     }
/// # }
/// # let config = twinrotor_runtime::ArmingConfig { readings_to_arm: 2, link_loss_periods: 5 };
/// # let tras = twinrotor_rig::papers::inteco().firmware_constants();
/// # let sensor = twinrotor_runtime::LinkSensor::new(&tras).unwrap();
/// # let session = twinrotor_runtime::Session::new(
/// #     sensor, Hold, twinrotor_runtime::NoMotors, twinrotor_link::ControllerId::Ccpid,
/// #     &tras, 42, config,
/// # );
/// struct Pipe {
///     from_host: Vec<u8>,
///     to_host: Vec<u8>,
/// }
/// impl Serial for Pipe {
///     fn read_byte(&mut self) -> Result<Option<u8>, Exit> {
///         match self.from_host.is_empty() {
///             true => Err(Exit::Idle), // the host closed the link
///             false => Ok(Some(self.from_host.remove(0))),
///         }
///     }
///     fn write_all(&mut self, bytes: &[u8]) {
///         self.to_host.extend_from_slice(bytes)
///     }
/// }
/// let mut buf = [0u8; MAX_FRAME_LEN];
/// let stop = encode(&Message::Stop { reason: StopReason::DONE }, &mut buf)?;
/// let mut pipe = Pipe { from_host: stop.to_vec(), to_host: Vec::new() };
/// let mut driver = Driver::lockstep(session, 1);
/// assert_eq!(run_link(&mut pipe, &mut driver), Exit::Done);
/// // The firmware said Hello first, and nothing after the host's Stop.
/// let sent: Vec<_> = FrameDecoder::new().push_slice(&pipe.to_host).collect();
/// assert_eq!(sent, [Ok(driver.session().hello())]);
/// # Ok::<(), twinrotor_link::LinkError>(())
/// ```
pub fn run_link<S, C, A>(serial: &mut impl Serial, driver: &mut Driver<S, C, A>) -> Exit
where
    S: AngleSensor,
    C: Controller,
    A: Actuators,
{
    let period_us = driver.session().period_us().max(1);
    let quiet_periods = serial.quiet_interval_us() / period_us;
    driver.start(&mut |bytes: &[u8]| serial.write_all(bytes));
    let exit = loop {
        match serial.read_byte() {
            Ok(Some(byte)) => {
                if let Err(exit) = driver.bytes(&[byte], &mut |b: &[u8]| serial.write_all(b)) {
                    break exit;
                }
            }
            Ok(None) => driver.quiet(quiet_periods, &mut |b: &[u8]| serial.write_all(b)),
            Err(exit) => break exit,
        }
    };
    driver.finish(exit, &mut |bytes: &[u8]| serial.write_all(bytes));
    exit
}
