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
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Axis {
    /// Index 0: TRMS pitch, TRAS horizontal.
    First,
    /// Index 1: TRMS yaw, TRAS vertical.
    Second,
}
