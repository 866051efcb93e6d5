//! The arming state machine: the motors run only while the host has armed the firmware, and
//! any failure drops them into a failsafe that only an explicit disarm leaves.
//!
//! ```text
//!            Arm (handshake matches, N valid readings, no latched loop fault)
//! Disarmed ───────────────────────────────────────────────────────────────► Armed
//!    ▲  ▲                                                                     │
//!    │  └──────────────────────── Disarm ─────────────────────────────────────┤
//!    │                                                                        │ link lost > L periods,
//!    └──────── Disarm ──────── Failsafe ◄─────────────────────────────────────┘ watchdog expired,
//!                  (Arm refused: the Status keeps the cause)                   latched loop fault
//!                          ▲
//!                          │ loop fault, link lost, watchdog
//! Disarmed ── CheckPulse ──► Checking ── pulse over, or Disarm ──► Disarmed
//!            (disarmed, N valid readings, within the build's [check])
//! ```
//!
//! `Checking` is the bring-up check: one motor driven open loop with a ramp from 0 to the
//! requested command over the build's pulse length ([`CheckPulses`]), the other off; the
//! controller's gate stays closed. It is entered only from `Disarmed`, refuses `Arm`, and
//! ends in `Disarmed` (motors off) when the pulse is over.
//!
//! The full table, with every refused request, is in `docs/arming.md`. The session
//! (`crate::session::Session`) feeds the events in and gates the actuators on
//! [`Arming::motors_enabled`]; this module has no I/O, so the host tests drive every transition.

use twinrotor_link::{ArmState, ControllerId, Message, PROTOCOL_VERSION, StatusReason};

use crate::rig::CheckPulses;

/// How strict arming and the link watchdog are.
///
/// ```
/// use twinrotor_runtime::ArmingConfig;
///
/// let trms = twinrotor_rig::papers::taskin().firmware_constants();
///
/// let config = ArmingConfig::default();
/// assert_eq!(config, ArmingConfig::DEFAULT);
/// // 50 periods of 1 ms: failsafe after 50 ms without a measurement on the TRMS.
/// assert_eq!(config.link_loss_periods * trms.period_us(), 50_000);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ArmingConfig {
    /// Valid readings in a row (no latched control-loop fault) needed before an `Arm` is
    /// accepted.
    pub readings_to_arm: u16,
    /// Consecutive periods without a valid measurement that an armed firmware tolerates; one
    /// more is a link loss (failsafe).
    pub link_loss_periods: u32,
}

impl ArmingConfig {
    /// 10 readings to arm; failsafe after 50 periods without a measurement (50 ms on the TRMS,
    /// 0.5 s on the TRAS).
    pub const DEFAULT: Self = Self {
        readings_to_arm: 10,
        link_loss_periods: 50,
    };
}

impl Default for ArmingConfig {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// What both ends must agree on before the motors may run: the fields of `Message::Arm`.
///
/// ```
/// use twinrotor_link::{ControllerId, Message, StatusReason};
/// use twinrotor_runtime::Handshake;
///
/// let own = Handshake::new(ControllerId::Dilqr, 10_000, 0xC0FF_EE00);
/// let host = Handshake { config_checksum: 1, ..own }; // other gains
/// assert_eq!(own.mismatch(&host), Some(StatusReason::CHECKSUM_MISMATCH));
/// assert_eq!(own.mismatch(&own), None);
/// assert!(matches!(own.arm_request(), Message::Arm { period_us: 10_000, .. }));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Handshake {
    /// Protocol version.
    pub protocol_version: u16,
    /// Controller.
    pub controller: ControllerId,
    /// Control period, µs.
    pub period_us: u32,
    /// Checksum of the rig constants, gains and number format
    /// ([`crate::checksum::config_checksum`]).
    pub config_checksum: u32,
}

impl Handshake {
    /// This build's handshake (this crate's protocol version).
    pub const fn new(controller: ControllerId, period_us: u32, config_checksum: u32) -> Self {
        Self {
            protocol_version: PROTOCOL_VERSION,
            controller,
            period_us,
            config_checksum,
        }
    }

    /// The `Arm` request for this handshake (what the host sends).
    pub const fn arm_request(&self) -> Message {
        Message::Arm {
            protocol_version: self.protocol_version,
            controller: self.controller,
            period_us: self.period_us,
            config_checksum: self.config_checksum,
        }
    }

    /// The first field of `other` that differs from `self`, as the reason to refuse arming.
    pub fn mismatch(&self, other: &Self) -> Option<StatusReason> {
        if other.protocol_version != self.protocol_version {
            Some(StatusReason::VERSION_MISMATCH)
        } else if other.controller != self.controller {
            Some(StatusReason::CONTROLLER_MISMATCH)
        } else if other.period_us != self.period_us {
            Some(StatusReason::PERIOD_MISMATCH)
        } else if other.config_checksum != self.config_checksum {
            Some(StatusReason::CHECKSUM_MISMATCH)
        } else {
            None
        }
    }
}

/// The arming state, its reason and the counters behind it (transitions:
/// `docs/arming.md` §Transitions).
///
/// ```
/// use twinrotor_link::{ArmState, ControllerId, StatusReason};
/// use twinrotor_runtime::{Arming, ArmingConfig, Handshake};
///
/// let own = Handshake::new(ControllerId::Lqr, 1_000, 7);
/// let config = ArmingConfig { readings_to_arm: 2, link_loss_periods: 50 };
/// let mut arming = Arming::new(own, config);
/// arming.reading(true);
/// assert!(!arming.arm(&own, false));
/// assert_eq!(arming.reason(), StatusReason::NOT_ENOUGH_READINGS);
/// arming.reading(true);
/// assert!(arming.arm(&own, false) && arming.motors_enabled());
/// arming.periods_lost(51); // one period more than tolerated
/// assert_eq!((arming.state(), arming.reason()), (ArmState::Failsafe, StatusReason::LINK_LOST));
/// assert!(!arming.arm(&own, false)); // only a disarm leaves the failsafe
/// arming.disarm();
/// assert_eq!((arming.state(), arming.valid_readings()), (ArmState::Disarmed, 0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Arming {
    own: Handshake,
    config: ArmingConfig,
    state: ArmState,
    reason: StatusReason,
    valid_readings: u16,
    lost_periods: u32,
    check: CheckPulses,
    pulse: Pulse,
}

/// The running check pulse.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
struct Pulse {
    motor: u8,
    command: f32,
    elapsed: u32,
}

impl Arming {
    /// Disarmed, no readings yet; arms only for a host whose handshake equals `own`.
    pub const fn new(own: Handshake, config: ArmingConfig) -> Self {
        Self {
            own,
            config,
            state: ArmState::Disarmed,
            reason: StatusReason::NONE,
            valid_readings: 0,
            lost_periods: 0,
            check: CheckPulses::NONE,
            pulse: Pulse {
                motor: 0,
                command: 0.0,
                elapsed: 0,
            },
        }
    }

    /// The same, with the build's bring-up check pulses (without: every pulse is refused with
    /// [`StatusReason::NO_CHECK`]).
    pub const fn with_check(mut self, check: CheckPulses) -> Self {
        self.check = check;
        self
    }

    /// The handshake this firmware arms for.
    pub const fn own(&self) -> &Handshake {
        &self.own
    }

    /// A new configuration checksum of this firmware (its parameter table changed,
    /// [`crate::params`]): the next `Arm` must carry it; the current state stays.
    pub fn set_config_checksum(&mut self, checksum: u32) {
        self.own.config_checksum = checksum;
    }

    /// The state.
    pub const fn state(&self) -> ArmState {
        self.state
    }

    /// Why the state is what it is (a refused arming, the cause of a failsafe).
    pub const fn reason(&self) -> StatusReason {
        self.reason
    }

    /// Valid readings in a row since the last disarm, loss or invalid reading (saturates).
    pub const fn valid_readings(&self) -> u16 {
        self.valid_readings
    }

    /// The motors may be driven (only while armed).
    pub fn motors_enabled(&self) -> bool {
        self.state == ArmState::Armed
    }

    /// The `Status` message of the current state.
    pub const fn status(&self) -> Message {
        Message::Status {
            state: self.state,
            reason: self.reason,
            valid_readings: self.valid_readings,
        }
    }

    /// An `Arm` request with the host's `handshake`; `loop_faulted` says whether the control
    /// loop has a latched fault. Returns `true` if this request armed the firmware (the caller
    /// then resets the control loop before the first armed tick).
    pub fn arm(&mut self, handshake: &Handshake, loop_faulted: bool) -> bool {
        match self.state {
            ArmState::Armed => {
                self.reason = StatusReason::NONE;
                false
            }
            ArmState::Failsafe => false,
            ArmState::Checking => {
                self.reason = StatusReason::CHECKING;
                false
            }
            ArmState::Disarmed => {
                let refusal = self.own.mismatch(handshake).or(if loop_faulted {
                    Some(StatusReason::LOOP_FAULT)
                } else if self.valid_readings < self.config.readings_to_arm {
                    Some(StatusReason::NOT_ENOUGH_READINGS)
                } else {
                    None
                });
                match refusal {
                    Some(reason) => {
                        self.reason = reason;
                        false
                    }
                    None => {
                        self.state = ArmState::Armed;
                        self.reason = StatusReason::NONE;
                        self.lost_periods = 0;
                        true
                    }
                }
            }
        }
    }

    /// A `Disarm` request: motors off, from any state; readings count again from 0 (the
    /// caller clears the control loop's latched fault).
    pub fn disarm(&mut self) {
        self.state = ArmState::Disarmed;
        self.reason = StatusReason::NONE;
        self.valid_readings = 0;
        self.lost_periods = 0;
    }

    /// A valid measurement frame arrived: the link is alive again.
    pub fn measurement_received(&mut self) {
        self.lost_periods = 0;
    }

    /// One control tick ran; `valid` is false if the control loop has a latched fault after
    /// it.
    pub fn reading(&mut self, valid: bool) {
        if valid {
            self.valid_readings = self.valid_readings.saturating_add(1);
        } else {
            self.valid_readings = 0;
            self.fail(StatusReason::LOOP_FAULT);
        }
    }

    /// `periods` control periods passed without a valid measurement (counted by the board's
    /// timer, or a gap in the measurements' sequence numbers).
    pub fn periods_lost(&mut self, periods: u32) {
        if periods == 0 {
            return;
        }
        self.valid_readings = 0;
        self.lost_periods = self.lost_periods.saturating_add(periods);
        if self.lost_periods > self.config.link_loss_periods {
            self.fail(StatusReason::LINK_LOST);
        }
    }

    /// The watchdog expired (a control tick came too late).
    pub fn watchdog_expired(&mut self) {
        self.valid_readings = 0;
        self.fail(StatusReason::WATCHDOG);
    }

    /// A `CheckPulse` request: ramp `motor` to `command` over the build's pulse length.
    /// Accepted (→ [`ArmState::Checking`], `true`) only while disarmed, after enough valid
    /// readings, without a latched loop fault, and within the build's [`CheckPulses`];
    /// otherwise the state stays and the reason says why.
    ///
    /// ```
    /// use twinrotor_link::{ArmState, ControllerId, StatusReason};
    /// use twinrotor_runtime::rig::CheckPulses;
    /// use twinrotor_runtime::{Arming, ArmingConfig, Handshake};
    ///
    /// let config = ArmingConfig { readings_to_arm: 1, link_loss_periods: 5 };
    /// let check = CheckPulses { command: [18.0, 6.0], periods: 4 };
    /// let mut arming = Arming::new(Handshake::new(ControllerId::Lqr, 1000, 7), config).with_check(check);
    /// arming.reading(true);
    /// assert!(!arming.start_check(1, 6.5, false)); // beyond the build's bound
    /// assert_eq!(arming.reason(), StatusReason::CHECK_BOUNDS);
    /// assert!(arming.start_check(0, -18.0, false));
    /// let ramp: Vec<_> = core::iter::from_fn(|| arming.check_step()).collect();
    /// assert_eq!(ramp, [[-4.5, 0.0], [-9.0, 0.0], [-13.5, 0.0], [-18.0, 0.0]]);
    /// assert_eq!(arming.state(), ArmState::Disarmed); // the tick after the ramp: motors off
    /// ```
    pub fn start_check(&mut self, motor: u8, command: f32, loop_faulted: bool) -> bool {
        let refusal = if self.state != ArmState::Disarmed {
            Some(StatusReason::NOT_DISARMED)
        } else if self.check.periods == 0 {
            Some(StatusReason::NO_CHECK)
        } else if !self.check.allows(motor, command) {
            Some(StatusReason::CHECK_BOUNDS)
        } else if loop_faulted {
            Some(StatusReason::LOOP_FAULT)
        } else if self.valid_readings < self.config.readings_to_arm {
            Some(StatusReason::NOT_ENOUGH_READINGS)
        } else {
            None
        };
        if let Some(reason) = refusal {
            // A failed board keeps its failsafe's cause.
            if self.state != ArmState::Failsafe {
                self.reason = reason;
            }
            return false;
        }
        self.state = ArmState::Checking;
        self.reason = StatusReason::NONE;
        self.lost_periods = 0;
        self.pulse = Pulse {
            motor,
            command,
            elapsed: 0,
        };
        true
    }

    /// One control tick of a check pulse: the motor commands of this tick while
    /// [`ArmState::Checking`], `None` otherwise. The tick after the ramp's last sample ends
    /// the check (→ [`ArmState::Disarmed`], motors off) and returns `None`.
    pub fn check_step(&mut self) -> Option<[f32; 2]> {
        if self.state != ArmState::Checking {
            return None;
        }
        let periods = self.check.periods;
        let pulse = &mut self.pulse;
        if pulse.elapsed >= periods {
            self.state = ArmState::Disarmed;
            self.reason = StatusReason::NONE;
            return None;
        }
        pulse.elapsed += 1;
        let level = pulse.command * (pulse.elapsed as f32 / periods as f32);
        Some(if pulse.motor == 0 {
            [level, 0.0]
        } else {
            [0.0, level]
        })
    }

    /// Armed or checking → failsafe for `reason`; other states keep theirs.
    fn fail(&mut self, reason: StatusReason) {
        if matches!(self.state, ArmState::Armed | ArmState::Checking) {
            self.state = ArmState::Failsafe;
            self.reason = reason;
        }
    }
}
