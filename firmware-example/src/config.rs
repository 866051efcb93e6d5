//! What the firmware knows about each rig: control period, encoders, actuator limits, and the
//! plausibility limits of the control loop.
//!
//! The struct and the constants live in `twinrotor-runtime` (one copy for the boards and for
//! the host that predicts them); they are re-exported here under the firmware's names.

pub use twinrotor_runtime::rig::{Rig, TRAS, TRMS};
