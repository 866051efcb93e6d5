//! The firmware runtime of twinrotor: what runs between the wire and the controller, the same
//! code on every board and on the host.
//!
//! `no_std`, no allocation; uses `twinrotor-core` (controllers, `ControlLoop`, encoders) and
//! `twinrotor-link` (the wire protocol).
//!
//! - [`rig`]: the constants of each rig ([`Rig`]: period, encoders, limits, plausibility).
//! - [`sensor`]: counts from the link read like timer registers ([`LinkSensor`]): 16-bit
//!   wrap, unwrap, scaling, the rate filter.
//! - [`session`]: the link session ([`Session`]): handshake, configuration announcement,
//!   bad-frame and sequence checks, one `ControlLoop` tick per measurement, the command and
//!   its fault flags.
//! - [`driver`]: the session as one event-driven state machine ([`Driver`]: bytes in, timer
//!   periods in, frames out, the command to the motors), the only copy of the decoder, the
//!   `Hello` repeats, the link watchdog and the end of a run; [`run_link`] runs it on a
//!   blocking transport. The boards only move bytes and run timers.
//! - [`pins`]: a board's rig-mode mapping (timer count, motors from the rig's limits, PWM
//!   steps) as plain functions with host tests.
//! - [`build`]: the one controller factory of the boards and the host ([`build::Build`]).
//! - [`params`]: the controller's parameter table ([`params::ParamTable`]): names, units,
//!   ranges, values, live-tunable flags, the rules of a change and the checksum that follows
//!   it; the session lists and sets it over the link.
//! - [`stability`]: whether a matrix is Hurwitz with a margin (characteristic polynomial and
//!   Routh–Hurwitz), and the linear models of the FF+LQR+PID and the cross-coupled PID the
//!   board carries: the check behind [`params::Guard`].
//! - [`arming`]: Disarmed → Armed → Failsafe ([`Arming`]): motors off unless armed, arming
//!   only for a matching handshake ([`checksum`]) after enough valid readings, failsafe on link
//!   loss, watchdog expiry or a latched control-loop fault.
//!
//! The QEMU board and the NUCLEO-F401RE run it; the host simulator runs it too
//! (`twinrotor-sim run --sensor encoder`, and the prediction that PIL and HIL runs must equal
//! bit for bit).
#![no_std]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

// clap's `ValueEnum` derive (the `clap` feature, for the host's command line) names `::std`.
#[cfg(feature = "clap")]
extern crate std;

pub mod arming;
pub mod build;
pub mod checksum;
pub mod driver;
pub mod params;
pub mod pins;
pub mod rig;
pub mod sensor;
pub mod session;
pub mod stability;

#[cfg(test)]
mod tests;

pub use arming::{Arming, ArmingConfig, Handshake};
pub use checksum::{Arithmetic, config_checksum, dilqr_config_checksum};
pub use driver::{Driver, Mode, Serial, Sink, run_link, send};
pub use rig::Rig;
pub use sensor::{Latch, LatchCounts, LinkSensor};
pub use session::{Exit, Gate, NoMotors, Received, Session};
