//! The host side of twinrotor: closed-loop simulation of the nonlinear plants with the
//! `twinrotor-core` controllers, scenarios, metrics and reports.
pub mod metrics;
