//! The hardware boundary: encoders in, motor drives out, and the loop that ties them to a
//! [`Controller`](crate::Controller).
//!
//! ```text
//!  QuadratureCounter ─► EncoderAngle ─┐
//!  QuadratureCounter ─► EncoderAngle ─┴► EncoderPair: AngleSensor ─► Measurement
//!                                                                        │
//!                       ControlLoop::tick(reference): checks, Controller::step
//!                                                                        ▼
//!  HBridge (SetDutyCycle + OutputPin) ×2 = HBridgePair: Actuators ◄── Command
//! ```
//!
//! The firmware implements [`QuadratureCounter`] for its timers (or [`AngleSensor`] and
//! [`Actuators`] directly); the host implements [`AngleSensor`] and [`Actuators`] over the
//! simulated plant or the serial link. Everything here is `no_std`, allocation-free and never
//! panics.

pub mod actuator;
pub mod control_loop;
pub mod encoder;

pub use actuator::{Actuators, CommandLimit, HBridge, HBridgeError, HBridgePair};
pub use control_loop::{ControlLoop, Fault, TickReport};
pub use encoder::{
    AngleSensor, EncoderAngle, EncoderConfig, EncoderPair, QuadratureCounter, RateFilter,
};

/// One of the two axes, in the crate's axis order (TRMS `[pitch, yaw]`, TRAS
/// `[horizontal, vertical]`); names which half of a pair a fault or error came from.
///
/// ```
/// use embedded_hal::digital::PinState;
/// use embedded_hal::pwm::ErrorKind;
/// use embedded_hal_mock::eh1::MockError;
/// use embedded_hal_mock::eh1::digital::{Mock as Pin, State, Transaction as PinT};
/// use embedded_hal_mock::eh1::pwm::{Mock as Pwm, Transaction as PwmT};
/// use twinrotor_core::Command;
/// use twinrotor_core::hw::{Actuators, Axis, CommandLimit, HBridge, HBridgeError, HBridgePair};
///
/// let fail = MockError::Io(std::io::ErrorKind::NotConnected);
/// let motor = |pwm| HBridge::new(Pwm::new(pwm), Pin::new(&[PinT::set(State::High)]), CommandLimit::NORMALISED, PinState::High);
/// let mut pair = HBridgePair {
///     first: motor(&[PwmT::max_duty_cycle(100), PwmT::set_duty_cycle(50)]),
///     second: motor(&[PwmT::max_duty_cycle(100), PwmT::set_duty_cycle(50).with_error(fail)]),
/// };
/// // The second motor's PWM failed: the error names that half of the pair.
/// let error = (Axis::Second, HBridgeError::Pwm(ErrorKind::Other));
/// assert_eq!(pair.apply(&Command { u: [0.5, 0.5] }), Err(error));
/// # let (HBridgePair { first, second }) = pair;
/// # for bridge in [first, second] { let (mut pwm, mut pin) = bridge.release(); pwm.done(); pin.done(); }
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Axis {
    /// Index 0: TRMS pitch, TRAS horizontal.
    First,
    /// Index 1: TRMS yaw, TRAS vertical.
    Second,
}
