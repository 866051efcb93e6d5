//! The messages on the wire: [`Message`] is the single definition of the protocol.
//!
//! postcard encodes the enum as its variant index (varint) followed by the fields in declaration
//! order, so **variant order and field order are part of the wire format**: append new variants
//! at the end and bump [`PROTOCOL_VERSION`] on any change.

use serde::{Deserialize, Serialize};

/// Version of this protocol, sent in [`Message::Hello`]. Bump it on any change of [`Message`].
///
/// ```
/// use twinrotor_link::PROTOCOL_VERSION;
/// // Version 3 added the measured angles to `Command`; version 4 the bring-up check
/// // (`CheckPulse`, `ArmState::Checking`, `Faults::CHECK`); version 5 the parameter table
/// // (`ParamList`, `ParamInfo`, `ParamSet`, `ParamAck`, `ParamRefused`).
/// assert_eq!(PROTOCOL_VERSION, 5);
/// ```
pub const PROTOCOL_VERSION: u16 = 5;

/// Bytes of a parameter's name in [`Message::ParamInfo`]: ASCII, zero-padded.
pub const PARAM_NAME_LEN: usize = 16;
/// Bytes of a parameter's unit in [`Message::ParamInfo`]: ASCII, zero-padded.
pub const PARAM_UNIT_LEN: usize = 8;

/// One message between firmware and host plant.
///
/// ```
/// use twinrotor_link::{Faults, FrameDecoder, MAX_FRAME_LEN, Message, encode};
///
/// let command = Message::Command {
///     seq: 7,
///     u: [12.4, -0.5],
///     faults: Faults::SATURATED,
///     angle: [0.1, 0.0],
/// };
/// let mut buf = [0u8; MAX_FRAME_LEN];
/// let frame = encode(&command, &mut buf)?;
/// let decoded = FrameDecoder::new().push_slice(frame).next();
/// assert_eq!(decoded, Some(Ok(command)));
/// assert_eq!(command.seq(), Some(7));
/// # Ok::<(), twinrotor_link::LinkError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Message {
    /// Firmware → host, once at start: who is talking and how fast it will run.
    Hello {
        /// The firmware's [`PROTOCOL_VERSION`]; the host stops the run on a mismatch.
        protocol_version: u16,
        /// The controller running on the firmware.
        controller: ControllerId,
        /// Control period in microseconds.
        period_us: u32,
    },
    /// Host → firmware, once per control period: the sensor readings and the reference.
    Measurement {
        /// Sequence number, +1 (wrapping) per measurement; see [`crate::SequenceCheck`].
        seq: u32,
        /// Plant time of the sample, µs since the start of the run.
        time_us: u64,
        /// Encoder counts of both axes at the rig's resolution, axis order
        /// `[TRMS pitch, yaw]` / `[TRAS horizontal, vertical]`.
        counts: [i32; 2],
        /// Reference angles, rad.
        reference: [f32; 2],
        /// Reference rates, rad/s.
        reference_rate: [f32; 2],
    },
    /// Firmware → host, answer to one [`Message::Measurement`].
    Command {
        /// The `seq` of the measurement this command answers.
        seq: u32,
        /// Motor commands, same axis order as the measurement's `counts`.
        u: [f32; 2],
        /// What went wrong while computing this command.
        faults: Faults,
        /// The measured angles the command was computed from, rad, as the firmware read them
        /// (its encoders on a rig, the measurement's counts otherwise; zeroed at the first
        /// reading); NaN if the sensor could not be read. Protocol version 3 added this field:
        /// a rig-mode board's telemetry.
        angle: [f32; 2],
    },
    /// Either way: ends the run.
    Stop {
        /// Why the run ends.
        reason: StopReason,
    },
    /// Host → firmware: drive the motors from now on. The firmware arms only if every field
    /// equals its own and it has seen enough valid readings; it answers with [`Message::Status`].
    Arm {
        /// The host's [`PROTOCOL_VERSION`].
        protocol_version: u16,
        /// The controller the host expects.
        controller: ControllerId,
        /// The control period the host runs, µs.
        period_us: u32,
        /// The checksum of the rig constants and gains the host expects (see the runtime's
        /// `config_checksum`).
        config_checksum: u32,
    },
    /// Host → firmware: motors off, back to [`ArmState::Disarmed`] (also the only way out of
    /// [`ArmState::Failsafe`]); answered with [`Message::Status`].
    Disarm,
    /// Firmware → host: the arming state, the answer to [`Message::Arm`] and
    /// [`Message::Disarm`].
    Status {
        /// The state after the request.
        state: ArmState,
        /// Why the state is what it is (a refused arming, the cause of a failsafe), or
        /// [`StatusReason::NONE`].
        reason: StatusReason,
        /// Valid readings in a row since the firmware last disarmed (saturates).
        valid_readings: u16,
    },
    /// Host → firmware, bring-up check: drive one motor open loop with a ramp from 0 to
    /// `command` over the build's check pulse length, then motors off. Accepted only while
    /// disarmed and within the build's `[check]` bounds; answered with [`Message::Status`]
    /// ([`ArmState::Checking`] if accepted).
    CheckPulse {
        /// The motor, 0 or 1 (axis order of `counts`).
        motor: u8,
        /// The ramp's final command, command units (sign included).
        command: f32,
    },
    /// Host → firmware (version 5): describe parameter `index` of the firmware's table;
    /// answered with [`Message::ParamInfo`], or [`Message::ParamRefused`] with
    /// [`ParamRefusal::UNKNOWN_INDEX`] past its end (how the host finds the table's length).
    /// Frame: 2 bytes of payload, 6 on the wire.
    ParamList {
        /// Index in the table, from 0.
        index: u8,
    },
    /// Firmware → host (version 5): one parameter of the table, the answer to
    /// [`Message::ParamList`] (also the way to get one value). Frame: 39 bytes of payload,
    /// 43 on the wire.
    ParamInfo {
        /// Index in the table.
        index: u8,
        /// Name, ASCII, zero-padded ([`PARAM_NAME_LEN`] bytes, no length on the wire).
        name: [u8; PARAM_NAME_LEN],
        /// Unit, ASCII, zero-padded ([`PARAM_UNIT_LEN`] bytes).
        unit: [u8; PARAM_UNIT_LEN],
        /// Smallest value a [`Message::ParamSet`] may set.
        min: f32,
        /// Largest value a [`Message::ParamSet`] may set.
        max: f32,
        /// The value the controller runs now.
        value: f32,
        /// May be set while armed (bumplessly); otherwise only while disarmed.
        live: bool,
    },
    /// Host → firmware (version 5): set parameter `index` to `value`; answered with
    /// [`Message::ParamAck`] or [`Message::ParamRefused`]. Frame: 6 bytes of payload, 10 on
    /// the wire.
    ParamSet {
        /// Index in the table.
        index: u8,
        /// The new value (in the parameter's unit).
        value: f32,
    },
    /// Firmware → host (version 5): the set was applied; `checksum` is the new configuration
    /// checksum (the one the next `Arm` must carry). Frame: at most 11 bytes of payload,
    /// 15 on the wire.
    ParamAck {
        /// Index in the table.
        index: u8,
        /// The value now in the table and the controller.
        value: f32,
        /// The configuration checksum of the new table.
        checksum: u32,
    },
    /// Firmware → host (version 5): a [`Message::ParamList`] or [`Message::ParamSet`] was
    /// refused; nothing changed. Frame: 3 bytes of payload, 7 on the wire.
    ParamRefused {
        /// The index of the request.
        index: u8,
        /// Why.
        reason: ParamRefusal,
    },
}

impl Message {
    /// The sequence number of a [`Message::Measurement`] or [`Message::Command`].
    ///
    /// ```
    /// use twinrotor_link::Message;
    /// assert_eq!(Message::Disarm.seq(), None);
    /// ```
    pub const fn seq(&self) -> Option<u32> {
        match self {
            Self::Measurement { seq, .. } | Self::Command { seq, .. } => Some(*seq),
            Self::Hello { .. }
            | Self::Stop { .. }
            | Self::Arm { .. }
            | Self::Disarm
            | Self::Status { .. }
            | Self::CheckPulse { .. }
            | Self::ParamList { .. }
            | Self::ParamInfo { .. }
            | Self::ParamSet { .. }
            | Self::ParamAck { .. }
            | Self::ParamRefused { .. } => None,
        }
    }
}

/// Number of [`Message`] variants: variant indices `0..MESSAGE_KINDS` are known, any other
/// index is [`crate::LinkError::UnknownMessage`]. Checked against the enum by the tests.
pub(crate) const MESSAGE_KINDS: u32 = 13;

/// The controller running on the firmware. Wire: varint variant index in declaration order.
///
/// ```
/// use twinrotor_link::{ControllerId, FrameDecoder, MAX_FRAME_LEN, Message, encode};
///
/// let hello = Message::Hello {
///     protocol_version: 3,
///     controller: ControllerId::Dilqr,
///     period_us: 10_000,
/// };
/// let mut buf = [0u8; MAX_FRAME_LEN];
/// let frame = encode(&hello, &mut buf)?;
/// let Some(Ok(Message::Hello { controller, .. })) = FrameDecoder::new().push_slice(frame).next()
/// else { panic!("not a Hello") };
/// assert_eq!(controller, ControllerId::Dilqr);
/// assert_eq!(ControllerId::from_name(controller.name()), Some(ControllerId::Dilqr));
/// # Ok::<(), twinrotor_link::LinkError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ControllerId {
    /// Taskin's 3-input Mamdani fuzzy controller (TRMS).
    Fuzzy,
    /// FF+LQR+PID of the Taskin appendix (TRMS).
    Lqr,
    /// Decoupled integral LQR with observers and anti-windup, Al-Haddad & Wahid (TRAS).
    Dilqr,
    /// Cross-coupled PID baseline, our own gains (TRAS).
    Ccpid,
}

impl ControllerId {
    /// Every controller, in wire order.
    pub const ALL: [Self; 4] = [Self::Fuzzy, Self::Lqr, Self::Dilqr, Self::Ccpid];

    /// The name on the command line, in reports and in the firmware's cargo features:
    /// `"fuzzy"`, `"lqr"`, `"dilqr"` or `"ccpid"`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Fuzzy => "fuzzy",
            Self::Lqr => "lqr",
            Self::Dilqr => "dilqr",
            Self::Ccpid => "ccpid",
        }
    }

    /// The controller of [`name`](Self::name) `name`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|id| id.name() == name)
    }
}

/// Fault flags of a [`Message::Command`] (one byte on the wire).
///
/// Unknown bits are kept as received, so a host can report flags from a newer firmware.
///
/// ```
/// use twinrotor_link::Faults;
///
/// let mut faults = Faults::SATURATED | Faults::SEQUENCE;
/// assert_eq!(faults.bits(), 0b1010);
/// assert!(faults.contains(Faults::SEQUENCE) && !faults.contains(Faults::LINK));
/// faults |= Faults::CHECK;
/// assert_eq!(faults.bits(), 0x8A);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[serde(transparent)]
pub struct Faults(u8);

impl Faults {
    /// No fault.
    pub const NONE: Self = Self(0);
    /// A controller input (measurement or reference) was not finite; the command is a safe
    /// fallback and the controller state was held.
    pub const INPUT: Self = Self(1 << 0);
    /// At least one motor command was clipped to the actuator limit.
    pub const SATURATED: Self = Self(1 << 1);
    /// The previous control step did not finish within its period.
    pub const OVERRUN: Self = Self(1 << 2);
    /// The measurement's `seq` did not follow the previous one (frames were lost).
    pub const SEQUENCE: Self = Self(1 << 3);
    /// The firmware rejected at least one frame since its previous command.
    pub const LINK: Self = Self(1 << 4);
    /// The firmware is not armed: the motors are off and the command is zero.
    pub const DISARMED: Self = Self(1 << 5);
    /// The firmware is in failsafe (link loss, watchdog, a latched control-loop fault): the
    /// motors are off until the host disarms and arms again.
    pub const FAILSAFE: Self = Self(1 << 6);
    /// A bring-up check pulse drives the motors (open loop, `u` is the pulse's command).
    pub const CHECK: Self = Self(1 << 7);

    /// Every defined flag with its name, in bit order (for reports: "SATURATED on 10 periods").
    pub const NAMED: [(Self, &'static str); 8] = [
        (Self::INPUT, "INPUT"),
        (Self::SATURATED, "SATURATED"),
        (Self::OVERRUN, "OVERRUN"),
        (Self::SEQUENCE, "SEQUENCE"),
        (Self::LINK, "LINK"),
        (Self::DISARMED, "DISARMED"),
        (Self::FAILSAFE, "FAILSAFE"),
        (Self::CHECK, "CHECK"),
    ];

    /// Flags from their wire byte (unknown bits kept).
    pub const fn from_bits(bits: u8) -> Self {
        Self(bits)
    }

    /// The wire byte.
    pub const fn bits(self) -> u8 {
        self.0
    }

    /// No flag set.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Every flag of `other` is set in `self`.
    pub const fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }

    /// Both sets of flags.
    pub const fn union(self, other: Self) -> Self {
        Self(self.0 | other.0)
    }

    /// Set the flags of `other`.
    pub fn insert(&mut self, other: Self) {
        self.0 |= other.0;
    }
}

impl core::ops::BitOr for Faults {
    type Output = Self;
    fn bitor(self, other: Self) -> Self {
        self.union(other)
    }
}

impl core::ops::BitOrAssign for Faults {
    fn bitor_assign(&mut self, other: Self) {
        self.insert(other);
    }
}

/// Why a run ended, carried by [`Message::Stop`] (one byte on the wire; unknown codes kept).
///
/// ```
/// use twinrotor_link::StopReason;
///
/// assert_eq!(StopReason::from_code(2), StopReason::TIMEOUT);
/// assert_eq!(StopReason::from_code(200).code(), 200);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[serde(transparent)]
pub struct StopReason(u8);

impl StopReason {
    /// The scenario finished normally.
    pub const DONE: Self = Self(0);
    /// The sender hit a fault it cannot recover from.
    pub const FAULT: Self = Self(1);
    /// The peer did not answer in time.
    pub const TIMEOUT: Self = Self(2);
    /// The peer broke the protocol (wrong version, unexpected message, too many bad frames).
    pub const PROTOCOL: Self = Self(3);
    /// Stopped on request (user, test harness).
    pub const REQUESTED: Self = Self(4);

    /// A reason from its wire byte.
    pub const fn from_code(code: u8) -> Self {
        Self(code)
    }

    /// The wire byte.
    pub const fn code(self) -> u8 {
        self.0
    }
}

/// The firmware's arming state (see the runtime's arming state machine).
///
/// ```
/// use twinrotor_link::{ArmState, FrameDecoder, MAX_FRAME_LEN, Message, StatusReason, encode};
///
/// let status = Message::Status {
///     state: ArmState::Failsafe,
///     reason: StatusReason::LINK_LOST,
///     valid_readings: 0,
/// };
/// let mut buf = [0u8; MAX_FRAME_LEN];
/// let frame = encode(&status, &mut buf)?;
/// assert_eq!(frame.len(), 8);
/// assert_eq!(FrameDecoder::new().push_slice(frame).next(), Some(Ok(status)));
/// # Ok::<(), twinrotor_link::LinkError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ArmState {
    /// Motors off; waiting for a valid `Arm`.
    Disarmed,
    /// Motors driven by the controller.
    Armed,
    /// Motors off after a failure; only `Disarm` leaves it.
    Failsafe,
    /// A bring-up check pulse drives one motor open loop; back to `Disarmed` at its end.
    Checking,
}

/// Why the firmware is in its [`ArmState`] (one byte on the wire; unknown codes kept).
///
/// ```
/// use twinrotor_link::StatusReason;
///
/// assert_eq!(StatusReason::from_code(4), StatusReason::CHECKSUM_MISMATCH);
/// assert_eq!(StatusReason::CHECKSUM_MISMATCH.as_str(), "rig/gains checksum mismatch");
/// assert_eq!(StatusReason::from_code(99).as_str(), "unknown");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[serde(transparent)]
pub struct StatusReason(u8);

impl StatusReason {
    /// Nothing to report.
    pub const NONE: Self = Self(0);
    /// Arming refused: the host's protocol version differs.
    pub const VERSION_MISMATCH: Self = Self(1);
    /// Arming refused: the host expects another controller.
    pub const CONTROLLER_MISMATCH: Self = Self(2);
    /// Arming refused: the host runs another control period.
    pub const PERIOD_MISMATCH: Self = Self(3);
    /// Arming refused: the host expects other rig constants or gains.
    pub const CHECKSUM_MISMATCH: Self = Self(4);
    /// Arming refused: not enough valid readings in a row yet.
    pub const NOT_ENOUGH_READINGS: Self = Self(5);
    /// Failsafe: no valid measurement for more than the configured number of periods.
    pub const LINK_LOST: Self = Self(6);
    /// Failsafe: the watchdog expired (a control tick came too late).
    pub const WATCHDOG: Self = Self(7);
    /// Failsafe (or arming refused): the control loop latched a fault.
    pub const LOOP_FAULT: Self = Self(8);
    /// A check pulse was refused: this build has no `[check]`.
    pub const NO_CHECK: Self = Self(9);
    /// A check pulse was refused: no such motor, a zero or non-finite command, or one beyond
    /// the build's `[check] command`.
    pub const CHECK_BOUNDS: Self = Self(10);
    /// A check pulse was refused: only a disarmed board runs one.
    pub const NOT_DISARMED: Self = Self(11);
    /// Arming was refused: a check pulse is running.
    pub const CHECKING: Self = Self(12);

    /// A reason from its wire byte.
    pub const fn from_code(code: u8) -> Self {
        Self(code)
    }

    /// The wire byte.
    pub const fn code(self) -> u8 {
        self.0
    }

    /// A short name for reports (`"unknown"` for a code this version does not define).
    pub const fn as_str(self) -> &'static str {
        match self.0 {
            0 => "none",
            1 => "protocol version mismatch",
            2 => "controller mismatch",
            3 => "control period mismatch",
            4 => "rig/gains checksum mismatch",
            5 => "not enough valid readings",
            6 => "link lost",
            7 => "watchdog expired",
            8 => "control-loop fault",
            9 => "this build has no bring-up check ([check])",
            10 => "check pulse beyond the build's [check] bounds",
            11 => "check pulses only while disarmed",
            12 => "a check pulse is running",
            _ => "unknown",
        }
    }
}

/// Why a parameter request was refused, carried by [`Message::ParamRefused`] (one byte on the
/// wire; unknown codes kept).
///
/// ```
/// use twinrotor_link::ParamRefusal;
///
/// assert_eq!(ParamRefusal::from_code(2), ParamRefusal::OUT_OF_RANGE);
/// assert_eq!(ParamRefusal::NOT_LIVE.as_str(), "not live-tunable while armed");
/// assert_eq!(ParamRefusal::from_code(99).as_str(), "unknown");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[serde(transparent)]
pub struct ParamRefusal(u8);

impl ParamRefusal {
    /// No parameter at this index (also: this build has no parameter table).
    pub const UNKNOWN_INDEX: Self = Self(1);
    /// The value is outside the parameter's `[min, max]`.
    pub const OUT_OF_RANGE: Self = Self(2);
    /// The value is NaN or infinite.
    pub const NON_FINITE: Self = Self(3);
    /// The board is armed and the parameter is not live-tunable.
    pub const NOT_LIVE: Self = Self(4);
    /// The controller refused the new settings (its own configuration check).
    pub const REJECTED: Self = Self(5);
    /// The new settings fail the build's stability check.
    pub const UNSTABLE: Self = Self(6);

    /// A refusal from its wire byte.
    pub const fn from_code(code: u8) -> Self {
        Self(code)
    }

    /// The wire byte.
    pub const fn code(self) -> u8 {
        self.0
    }

    /// A short name for reports (`"unknown"` for a code this version does not define).
    pub const fn as_str(self) -> &'static str {
        match self.0 {
            1 => "no such parameter",
            2 => "outside the parameter's range",
            3 => "not a finite number",
            4 => "not live-tunable while armed",
            5 => "refused by the controller's configuration check",
            6 => "fails the stability check",
            _ => "unknown",
        }
    }
}

/// Longest postcard varint for an unsigned integer of `bits` bits (7 value bits per byte;
/// signed integers are zigzag-mapped to unsigned of the same width first).
const fn varint_max(bits: usize) -> usize {
    bits.div_ceil(7)
}

/// Variant index or `ControllerId`: one varint byte while there are fewer than 128 variants.
const TAG: usize = 1;
const F32: usize = 4;
const U8: usize = 1;

const HELLO_MAX: usize = TAG + varint_max(16) + TAG + varint_max(32);
const MEASUREMENT_MAX: usize = TAG + varint_max(32) + varint_max(64) + 2 * varint_max(32) + 4 * F32;
const COMMAND_MAX: usize = TAG + varint_max(32) + 2 * F32 + U8 + 2 * F32;
const STOP_MAX: usize = TAG + U8;
const ARM_MAX: usize = TAG + varint_max(16) + TAG + 2 * varint_max(32);
const STATUS_MAX: usize = TAG + TAG + U8 + varint_max(16);
const CHECK_PULSE_MAX: usize = TAG + U8 + F32;
const PARAM_LIST_MAX: usize = TAG + U8;
/// `bool` is one byte; the name and unit arrays have no length prefix.
const PARAM_INFO_MAX: usize = TAG + U8 + PARAM_NAME_LEN + PARAM_UNIT_LEN + 3 * F32 + U8;
const PARAM_SET_MAX: usize = TAG + U8 + F32;
const PARAM_ACK_MAX: usize = TAG + U8 + F32 + varint_max(32);
const PARAM_REFUSED_MAX: usize = TAG + U8 + U8;

const fn max(a: usize, b: usize) -> usize {
    if a > b { a } else { b }
}

/// Longest postcard encoding of any [`Message`], bytes (a `Measurement` with maximal
/// varints).
///
/// ```
/// use twinrotor_link::{CRC_LEN, MAX_FRAME_LEN, MAX_PAYLOAD_LEN};
///
/// assert_eq!(MAX_PAYLOAD_LEN, 42);
/// // One COBS code byte and the delimiter on top of payload and CRC.
/// assert_eq!(MAX_FRAME_LEN, MAX_PAYLOAD_LEN + CRC_LEN + 2);
/// ```
pub const MAX_PAYLOAD_LEN: usize = max(
    max(max(HELLO_MAX, MEASUREMENT_MAX), max(COMMAND_MAX, STOP_MAX)),
    max(
        max(max(ARM_MAX, TAG), max(STATUS_MAX, CHECK_PULSE_MAX)),
        max(
            max(PARAM_LIST_MAX, PARAM_INFO_MAX),
            max(PARAM_SET_MAX, max(PARAM_ACK_MAX, PARAM_REFUSED_MAX)),
        ),
    ),
);
