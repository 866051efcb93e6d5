//! The firmware's side of the link protocol, independent of the board.
//!
//! ```text
//! firmware ── Hello (repeated until the host's first byte) ──► host
//!          ◄─ Measurement{seq, counts, reference} ────────────     once per control period
//!             counts → LinkSensor → ControlLoop::tick → controller.step
//!          ── Command{seq, u, faults, angle} ─────────────────►    u = 0 unless armed
//!          ◄─ Arm{version, controller, period, checksum} ─────     after N valid readings
//!          ── Status{state, reason, valid_readings} ──────────►
//!          ◄─ Disarm ──────────────────────────────────────────    (the way out of failsafe)
//!          ── Status ─────────────────────────────────────────►
//!          ◄─ ParamList{index} / ParamSet{index, value} ───────     between periods (v5)
//!          ── ParamInfo / ParamAck{.., checksum} / ParamRefused ►  (crate::params)
//!          ◄─ Stop ────────────────────────────────────────────     end of run: exit
//! ```
//!
//! The tick goes through `twinrotor_core::hw::ControlLoop` (plausibility checks, latched fault,
//! safe command) and the arming state machine ([`crate::arming`]): the actuators sit behind a
//! [`Gate`] that is open only while armed. The host runs this same code to predict a PIL or
//! HIL run bit for bit.

use core::convert::Infallible;

use twinrotor_core::hw::{Actuators, AngleSensor, ControlLoop};
use twinrotor_core::{Controller, Reference};
use twinrotor_link::{
    ArmState, ControllerId, Faults, LinkError, Message, PROTOCOL_VERSION, SequenceCheck, StopReason,
};

use crate::arming::{Arming, ArmingConfig, Handshake};
use crate::params::{Apply, ParamTable, Refusal};
use crate::rig::Rig;
use crate::sensor::LatchCounts;

/// Why the firmware ends a run; on QEMU it becomes the process exit code (semihosting).
///
/// ```
/// use twinrotor_link::StopReason;
/// use twinrotor_runtime::Exit;
///
/// assert_eq!(Exit::Link.code(), 4);
/// assert_eq!(Exit::Link.stop_reason(), Some(StopReason::PROTOCOL));
/// assert_eq!(Exit::Done.stop_reason(), None); // the host said Stop: no Stop back
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Exit {
    /// The host sent `Stop{DONE}`: exit code 0.
    Done,
    /// The host sent `Stop` with another reason: exit code 2.
    StoppedByHost,
    /// The host sent a message the firmware never expects (`Hello`, `Command`, `Status`):
    /// exit code 3.
    Protocol,
    /// Too many bad frames in a row: exit code 4.
    Link,
    /// No byte from the host for too long (or the host closed the link): exit code 5.
    Idle,
    /// The controller's configuration was rejected at start-up: exit code 6.
    Config,
    /// A bench or self-check build measured a figure outside its bound: exit code 7.
    Check,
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
            Self::Check => 7,
            Self::Panic => 101,
        }
    }

    /// The `Stop` reason the firmware sends before it exits, if it sends one.
    pub const fn stop_reason(self) -> Option<StopReason> {
        match self {
            Self::Done | Self::StoppedByHost => None,
            Self::Protocol | Self::Link => Some(StopReason::PROTOCOL),
            Self::Idle => Some(StopReason::TIMEOUT),
            Self::Config | Self::Check | Self::Panic => Some(StopReason::FAULT),
        }
    }
}

/// Bad frames in a row after which the firmware gives up ([`Exit::Link`]).
///
/// ```
/// use twinrotor_link::LinkError;
/// use twinrotor_runtime::Exit;
/// use twinrotor_runtime::session::MAX_CONSECUTIVE_BAD_FRAMES;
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
/// # let sensor = twinrotor_runtime::LinkSensor::new(&twinrotor_rig::papers::inteco().firmware_constants()).unwrap();
/// # let mut session = twinrotor_runtime::Session::new(
/// #     sensor, Hold, twinrotor_runtime::NoMotors, twinrotor_link::ControllerId::Ccpid,
/// #     &twinrotor_rig::papers::inteco().firmware_constants(), 42, config,
/// # );
/// for _ in 1..MAX_CONSECUTIVE_BAD_FRAMES {
///     assert_eq!(session.on_frame(Err(LinkError::BadCrc)), Ok(None));
/// }
/// assert_eq!(session.on_frame(Err(LinkError::BadCrc)), Err(Exit::Link));
/// ```
pub const MAX_CONSECUTIVE_BAD_FRAMES: u8 = 8;

/// Motors that are not there (QEMU, the host's prediction): every write succeeds.
///
/// ```
/// use twinrotor_core::{Command, hw::Actuators};
/// use twinrotor_runtime::NoMotors;
///
/// assert_eq!(NoMotors.apply(&Command { u: [24.0, -15.0] }), Ok(()));
/// assert_eq!(NoMotors.stop(), Ok(()));
/// ```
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

/// The actuators behind the arming state: commands pass only while open; closed, every write
/// is a stop.
///
/// ```
/// use core::convert::Infallible;
/// use twinrotor_core::{Command, hw::Actuators};
/// use twinrotor_runtime::Gate;
///
/// struct Last(Option<[f32; 2]>); // the last command, `None` after a stop
/// impl Actuators for Last {
///     type Error = Infallible;
///     fn apply(&mut self, command: &Command) -> Result<(), Infallible> {
///         Ok(self.0 = Some(command.u))
///     }
///     fn stop(&mut self) -> Result<(), Infallible> {
///         Ok(self.0 = None)
///     }
/// }
/// let mut gate = Gate::new(Last(Some([1.0; 2])));
/// assert!(!gate.is_open()); // a session opens it only while armed
/// gate.apply(&Command { u: [12.0, 3.0] })?;
/// assert_eq!(gate.inner_mut().0, None);
/// # Ok::<(), Infallible>(())
/// ```
#[derive(Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Gate<A> {
    inner: A,
    open: bool,
    /// A check pulse drove `inner` since its last stop.
    pulsed: bool,
}

impl<A: Actuators> Gate<A> {
    /// Closed.
    pub const fn new(inner: A) -> Self {
        Self {
            inner,
            open: false,
            pulsed: false,
        }
    }

    /// Commands pass.
    pub const fn is_open(&self) -> bool {
        self.open
    }

    /// The actuators (e.g. for a board's own use of the pins).
    pub fn inner_mut(&mut self) -> &mut A {
        &mut self.inner
    }
}

impl<A: Actuators> Actuators for Gate<A> {
    type Error = A::Error;

    fn apply(&mut self, command: &twinrotor_core::Command) -> Result<(), A::Error> {
        if self.open {
            self.inner.apply(command)
        } else {
            self.stop()
        }
    }

    fn stop(&mut self) -> Result<(), A::Error> {
        self.pulsed = false;
        self.inner.stop()
    }
}

impl<A: Actuators> Gate<A> {
    /// A bring-up check pulse: `command` to the motors past the closed gate (the session
    /// does this only while [`ArmState::Checking`]); the next stop ends it.
    fn pulse(&mut self, command: &twinrotor_core::Command) -> Result<(), A::Error> {
        self.pulsed = true;
        self.inner.apply(command)
    }
}

/// What a received frame asks the firmware to do.
///
/// ```
/// use twinrotor_link::{LinkError, Message, StopReason};
/// use twinrotor_runtime::{Exit, Received};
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
/// # let sensor = twinrotor_runtime::LinkSensor::new(&twinrotor_rig::papers::inteco().firmware_constants()).unwrap();
/// # let mut session = twinrotor_runtime::Session::new(
/// #     sensor, Hold, twinrotor_runtime::NoMotors, twinrotor_link::ControllerId::Ccpid,
/// #     &twinrotor_rig::papers::inteco().firmware_constants(), 42, config,
/// # );
/// let measurement = Message::Measurement {
///     seq: 9,
///     time_us: 90_000,
///     counts: [12, -3],
///     reference: [0.5, 0.0],
///     reference_rate: [0.0; 2],
/// };
/// let Received::Measurement { seq, counts, reference } = session.receive(Ok(measurement)) else {
///     panic!("not a measurement")
/// };
/// assert_eq!((seq, counts, reference.angle), (9, [12, -3], [0.5, 0.0]));
/// assert_eq!(session.receive(Err(LinkError::BadCrc)), Received::Nothing);
/// let stop = Message::Stop { reason: StopReason::DONE };
/// assert_eq!(session.receive(Ok(stop)), Received::Exit(Exit::Done));
/// ```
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
    /// Send this answer (the `Status` after an `Arm` or a `Disarm`).
    Reply(Message),
    /// End the run.
    Exit(Exit),
    /// Nothing to do (a bad frame that is not yet fatal).
    Nothing,
}

/// The protocol state and the control loop of one run.
///
/// ```
/// use twinrotor_link::{ArmState, ControllerId, Message, StatusReason};
/// use twinrotor_runtime::{ArmingConfig, Exit, Handshake, LinkSensor, NoMotors, Session};
/// # use twinrotor_core::{Command, Controller, Measurement, Reference};
///
/// let tras = twinrotor_rig::papers::inteco().firmware_constants();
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
/// let sensor = LinkSensor::new(&tras).unwrap();
/// let mut session = Session::new(sensor, Hold, NoMotors, ControllerId::Ccpid, &tras, 42, config);
/// let arm = Handshake::new(ControllerId::Ccpid, tras.period_us(), 42).arm_request();
/// let measurement = |seq| Message::Measurement {
///     seq,
///     time_us: 0,
///     counts: [0; 2],
///     reference: [0.0; 2],
///     reference_rate: [0.0; 2],
/// };
/// let status = |reply| match reply {
///     Ok(Some(Message::Status { state, reason, .. })) => (state, reason),
///     other => panic!("{other:?}"),
/// };
/// // Too early: the firmware has not seen two valid readings yet.
/// let refused = (ArmState::Disarmed, StatusReason::NOT_ENOUGH_READINGS);
/// assert_eq!(status(session.on_frame(Ok(arm))), refused);
/// for seq in 0..2 {
///     session.on_frame(Ok(measurement(seq)))?;
/// }
/// assert_eq!(status(session.on_frame(Ok(arm))), (ArmState::Armed, StatusReason::NONE));
/// // Armed: the controller's command goes out with the measurement's seq.
/// let reply = session.on_frame(Ok(measurement(2)))?;
/// assert!(matches!(reply, Some(Message::Command { seq: 2, u: [0.5, 0.5], .. })), "{reply:?}");
/// # Ok::<(), Exit>(())
/// ```
#[derive(Debug)]
pub struct Session<S, C, A> {
    control: ControlLoop<S, C, Gate<A>>,
    arming: Arming,
    hello: Message,
    limits: [f32; 2],
    sequence: SequenceCheck,
    /// Flags for the next command: link or sequence trouble since the previous one.
    pending: Faults,
    bad_frames: u8,
    /// Periods the board's timer reported lost since the last measurement: a sequence gap
    /// that covers them counts only the periods beyond them, so that one outage counts once.
    lost_by_timer: u32,
    /// Measurements rejected because their sequence number was not ahead of the last one.
    stale: u32,
    /// The controller's parameter table and how it is applied (`None`: this build has none).
    params: Option<(ParamTable, Apply<C>)>,
}

impl<S: AngleSensor, C: Controller, A: Actuators> Session<S, C, A> {
    /// A session running `controller` (announced as `id`) on `rig`, disarmed; it arms for a
    /// host whose handshake carries `config_checksum` ([`crate::checksum`]).
    pub fn new(
        sensor: S,
        controller: C,
        actuators: A,
        id: ControllerId,
        rig: &Rig,
        config_checksum: u32,
        arming: ArmingConfig,
    ) -> Self {
        Self {
            control: ControlLoop::new(
                sensor,
                controller,
                Gate::new(actuators),
                rig.plausibility,
                rig.max_angle_step,
            ),
            arming: Arming::new(Handshake::new(id, rig.period_us(), config_checksum), arming)
                .with_check(rig.check),
            hello: hello(id, rig),
            limits: rig.limits,
            sequence: SequenceCheck::new(),
            pending: Faults::NONE,
            bad_frames: 0,
            lost_by_timer: 0,
            stale: 0,
            params: None,
        }
    }

    /// The same session with the controller's parameter table `table` (initialised from the
    /// build's settings, [`crate::params`]), applied to the controller by `apply` on every
    /// accepted `ParamSet`. From now on the handshake's configuration checksum is the table's
    /// ([`ParamTable::checksum`]): the host must arm with it.
    pub fn with_params(mut self, table: ParamTable, apply: Apply<C>) -> Self {
        self.arming.set_config_checksum(table.checksum());
        self.params = Some((table, apply));
        self
    }

    /// [`Self::with_params`] if the build's controller has a table
    /// ([`crate::build::Build::params`]), else the same session.
    pub fn with_table(self, params: Option<crate::build::Params<C>>) -> Self {
        match params {
            Some((table, apply)) => self.with_params(table, apply),
            None => self,
        }
    }

    /// The parameter table, if the build has one.
    pub fn params(&self) -> Option<&ParamTable> {
        self.params.as_ref().map(|(table, _)| table)
    }

    /// The configuration checksum the next `Arm` must carry (the table's, if any).
    pub fn config_checksum(&self) -> u32 {
        self.arming.own().config_checksum
    }

    /// The answer to `ParamList{index}`: its `ParamInfo`, or `ParamRefused` past the table.
    fn param_info(&self, index: u8) -> Message {
        match self.params().and_then(|table| table.get(index)) {
            Some(param) => param.info(index),
            None => Message::ParamRefused {
                index,
                reason: Refusal::UnknownIndex.code(),
            },
        }
    }

    /// `ParamSet{index, value}` under the rules of [`crate::params`] with the arming state
    /// (only [`ArmState::Armed`] counts as armed: elsewhere the controller drives nothing and
    /// is reset when it arms): the controller takes the new table first (bumplessly), then the
    /// table and the handshake's checksum change; answered with `ParamAck` and the new
    /// checksum, or `ParamRefused` (nothing changed).
    fn param_set(&mut self, index: u8, value: f32) -> Message {
        let armed = self.arming.motors_enabled();
        let result = match &mut self.params {
            None => Err(Refusal::UnknownIndex),
            Some((table, apply)) => {
                let mut next = *table;
                next.set(index, value, armed).and_then(|checksum| {
                    apply(self.control.controller_mut(), &next)?;
                    *table = next;
                    Ok(checksum)
                })
            }
        };
        match result {
            Ok(checksum) => {
                self.arming.set_config_checksum(checksum);
                Message::ParamAck {
                    index,
                    value,
                    checksum,
                }
            }
            Err(refusal) => Message::ParamRefused {
                index,
                reason: refusal.code(),
            },
        }
    }

    /// The first message of a run (repeated until the host answers).
    pub fn hello(&self) -> Message {
        self.hello
    }

    /// The control period announced in the `Hello`, µs.
    pub fn period_us(&self) -> u32 {
        match self.hello {
            Message::Hello { period_us, .. } => period_us,
            _ => 0,
        }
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
                // At or behind the last measurement (repeated, reordered): not this period's
                // reading. Rejected, counted and flagged; the sequence stays where it was.
                if self.sequence.is_behind(seq) {
                    self.pending |= Faults::SEQUENCE;
                    self.stale = self.stale.saturating_add(1);
                    return Received::Nothing;
                }
                if let Err(LinkError::SequenceGap { expected, received }) = self.sequence.check(seq)
                {
                    self.pending |= Faults::SEQUENCE;
                    // A forward jump: that many periods had no measurement, less those the
                    // board's timer already counted.
                    let lost = received.wrapping_sub(expected);
                    self.arming
                        .periods_lost(lost.saturating_sub(self.lost_by_timer));
                    self.sync_gate();
                }
                self.lost_by_timer = 0;
                self.arming.measurement_received();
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
            Ok(Message::Arm {
                protocol_version,
                controller,
                period_us,
                config_checksum,
            }) => {
                self.bad_frames = 0;
                let handshake = Handshake {
                    protocol_version,
                    controller,
                    period_us,
                    config_checksum,
                };
                if self.arming.arm(&handshake, self.control.fault().is_some()) {
                    // Armed: the controller starts from its initial state, the jump check
                    // from no previous reading.
                    self.control.clear_fault();
                }
                self.sync_gate();
                Received::Reply(self.arming.status())
            }
            Ok(Message::Disarm) => {
                self.bad_frames = 0;
                self.arming.disarm();
                self.control.clear_fault();
                self.sync_gate();
                Received::Reply(self.arming.status())
            }
            Ok(Message::CheckPulse { motor, command }) => {
                self.bad_frames = 0;
                self.arming
                    .start_check(motor, command, self.control.fault().is_some());
                self.sync_gate();
                Received::Reply(self.arming.status())
            }
            Ok(Message::ParamList { index }) => {
                self.bad_frames = 0;
                Received::Reply(self.param_info(index))
            }
            Ok(Message::ParamSet { index, value }) => {
                self.bad_frames = 0;
                Received::Reply(self.param_set(index, value))
            }
            Ok(
                Message::Hello { .. }
                | Message::Command { .. }
                | Message::Status { .. }
                | Message::ParamInfo { .. }
                | Message::ParamAck { .. }
                | Message::ParamRefused { .. },
            ) => Received::Exit(Exit::Protocol),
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

    /// One control tick (the sensor must already hold this tick's reading) and its answer:
    /// the controller's command while armed, zero otherwise.
    pub fn tick(&mut self, seq: u32, reference: &Reference) -> Message {
        let report = self.control.tick(reference);
        self.arming.reading(report.fault.is_none());
        self.sync_gate();
        let mut faults = core::mem::replace(&mut self.pending, Faults::NONE);
        if report.fault.is_some() {
            // The loop latched a fault and commands zero (the link has no finer flag).
            faults |= Faults::INPUT;
        }
        // A check pulse drives the motors behind the closed gate, open loop.
        let pulse = self.arming.check_step();
        let u = match (pulse, self.arming.state()) {
            (Some(pulse), _) => {
                faults |= Faults::CHECK;
                let gate = self.control.actuators_mut();
                if gate.pulse(&twinrotor_core::Command { u: pulse }).is_err() {
                    // Motors that cannot be driven end the check, motors off.
                    self.arming.disarm();
                    let _ = gate.stop();
                }
                pulse
            }
            (None, ArmState::Armed) => report.command.u,
            (None, ArmState::Disarmed | ArmState::Checking) => {
                faults |= Faults::DISARMED;
                [0.0; 2]
            }
            (None, ArmState::Failsafe) => {
                faults |= Faults::FAILSAFE;
                [0.0; 2]
            }
        };
        let at_limit = u.iter().zip(self.limits).any(|(u, limit)| u.abs() >= limit);
        if at_limit {
            faults |= Faults::SATURATED;
        }
        // The angles the command was computed from (NaN if the sensor could not be read).
        let angle = report.measurement.map_or([f32::NAN; 2], |m| m.angle);
        Message::Command {
            seq,
            u,
            faults,
            angle,
        }
    }

    /// `periods` control periods passed without a valid measurement (the board's timer): more
    /// than the configured number while armed is a link loss (failsafe, motors off at once).
    /// The next measurement's sequence gap counts only the periods beyond these.
    pub fn periods_lost(&mut self, periods: u32) {
        self.lost_by_timer = self.lost_by_timer.saturating_add(periods);
        self.arming.periods_lost(periods);
        self.sync_gate();
    }

    /// Measurements rejected because their sequence number was at or behind the last one
    /// (saturates).
    pub fn stale_measurements(&self) -> u32 {
        self.stale
    }

    /// The watchdog expired: failsafe if armed, motors off at once.
    pub fn watchdog_expired(&mut self) {
        self.arming.watchdog_expired();
        self.sync_gate();
    }

    /// End of session: disarm and stop the motors now; `false` if the stop failed.
    pub fn stop_motors(&mut self) -> bool {
        self.arming.disarm();
        let gate = self.control.actuators_mut();
        gate.open = false;
        gate.stop().is_ok()
    }

    /// The arming state machine.
    pub fn arming(&self) -> &Arming {
        &self.arming
    }

    /// The control loop (e.g. for its latched fault).
    pub fn control(&self) -> &ControlLoop<S, C, Gate<A>> {
        &self.control
    }

    /// Open the gate while armed; on closing it, stop the motors now rather than at the next
    /// tick.
    fn sync_gate(&mut self) {
        let enabled = self.arming.motors_enabled();
        let checking = self.arming.state() == ArmState::Checking;
        let gate = self.control.actuators_mut();
        // Off on the way out of Armed, and out of Checking (a Disarm or a failure mid-pulse).
        if (gate.open && !enabled) || (gate.pulsed && !checking) {
            // A failed stop is reported by the next tick's `actuated` (it stops again).
            let _ = gate.inner.stop();
        }
        gate.open = enabled;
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
    /// latched and ticked and its `Command` returned as `Ok(Some(_))`, an `Arm` or `Disarm`
    /// answered with its `Status`; `Err` ends the run.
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
            Received::Reply(reply) => Ok(Some(reply)),
            Received::Exit(exit) => Err(exit),
            Received::Nothing => Ok(None),
        }
    }
}

/// The first message of a run of `id` on `rig`.
///
/// ```
/// use twinrotor_link::{ControllerId, Message, PROTOCOL_VERSION};
/// use twinrotor_runtime::{session::hello};
///
/// let trms = twinrotor_rig::papers::taskin().firmware_constants();
///
/// let expected = Message::Hello {
///     protocol_version: PROTOCOL_VERSION,
///     controller: ControllerId::Fuzzy,
///     period_us: 1_000,
/// };
/// assert_eq!(hello(ControllerId::Fuzzy, &trms), expected);
/// ```
pub fn hello(id: ControllerId, rig: &Rig) -> Message {
    Message::Hello {
        protocol_version: PROTOCOL_VERSION,
        controller: id,
        period_us: rig.period_us(),
    }
}
