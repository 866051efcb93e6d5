//! The host side of twinrotor: closed-loop simulation of the nonlinear plants with the
//! `twinrotor-core` controllers, scenarios, metrics and reports.

pub mod batch;
pub mod check;
pub mod cli;
pub mod controllers;
pub mod counter;
pub mod faults;
pub mod identify;
pub mod live;
pub mod metrics;
pub mod pil;
pub mod plant;
pub mod plot;
pub mod report;
pub mod reproduce;
pub mod rig;
pub mod robust;
pub mod run;
pub mod scenario;
pub mod scenario_file;
pub mod signal;
pub mod sim;
pub mod tick;
pub mod tuning;
