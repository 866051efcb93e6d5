//! Controllers and the hardware-facing control loop of twinrotor.
//!
//! `no_std`, no allocation, `f32` arithmetic (Cortex-M4F hardware float). Every controller is a
//! plain struct implementing [`Controller`]; its `step()` never allocates, never panics and costs
//! the same on every call. Gains are data produced offline by `twinrotor-design`. For cores
//! without an FPU every controller also runs in fixed point
//! ([`FuzzyController::taskin_fixed`](fuzzy::FuzzyController::taskin_fixed),
//! [`LqrPid::taskin_fixed`](lqr::LqrPid::taskin_fixed),
//! [`Dilqr::tras_fixed`](dilqr::Dilqr::tras_fixed),
//! [`CrossCoupledPid::tras_fixed`](pid::CrossCoupledPid::tras_fixed): the same controllers over
//! another [`scalar::Scalar`], `docs/fixed-point.md`).
//!
//! Axis order everywhere is `[first, second]` = the axis driven by the first motor input:
//! TRMS `[pitch, yaw]`, TRAS `[horizontal, vertical]`.
#![no_std]
// Nothing on a path reachable from the control loop may panic.
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing
    )
)]

pub mod antiwindup;
pub mod controller;
pub mod dilqr;
pub mod fuzzy;
pub mod hw;
pub mod lqr;
pub mod math;
pub mod pid;
pub mod plausibility;
pub mod scalar;
pub mod signals;

#[cfg(test)]
mod test_support;

pub use controller::Controller;
pub use plausibility::{
    AngleSlew, DEFAULT_HOLD_S, Implausible, Inputs, Plausibility, Quantity, Rejection,
};
pub use signals::{Command, Measurement, Reference};
