//! Controllers and the hardware-facing control loop of twinrotor.
//!
//! `no_std`, no allocation, `f32` arithmetic (Cortex-M4F hardware float). Every controller is a
//! plain struct implementing [`Controller`]; its `step()` never allocates, never panics and costs
//! the same on every call. Gains are data produced offline by `twinrotor-design`. For cores
//! without an FPU every controller also runs in fixed point
//! ([`TaskinFixed`](fuzzy::TaskinFixed) in a [`FuzzyController`](fuzzy::FuzzyController),
//! [`LqrPid::new_fixed`](lqr::LqrPid::new_fixed),
//! [`Dilqr::new_fixed`](dilqr::Dilqr::new_fixed),
//! [`CrossCoupledPid::new_fixed`](pid::CrossCoupledPid::new_fixed): the same controllers over
//! another [`scalar::Scalar`], `docs/fixed-point.md`).
//!
//! No configuration here has a `Default`: the papers' rigs are presets of the rig crate
//! (`twinrotor_rig::papers`), read from the repository's `rigs/` files.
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
mod test_papers;
#[cfg(test)]
mod test_support;

pub use controller::Controller;
pub use plausibility::{
    AngleSlew, DEFAULT_HOLD_S, Implausible, Inputs, Plausibility, Quantity, Rejection,
};
pub use signals::{Command, Measurement, Reference};
