//! Nonlinear plant models of twin-rotor laboratory rigs, a fixed-step RK4 integrator and
//! numeric linearisation.
//!
//! `no_std` and `f64`, so the same model runs in the host simulator, in tests and, if wanted,
//! on a target. The readings of the papers' equations are documented next to each model
//! ([`trms`]: Taskin 2014, Eq. 1–2 and (a.5); [`tras`]: Al-Haddad & Wahid, Eq. 1–12). A rig's
//! mechanical stops ([`stops`]) end an axis' travel and its motors lag their commands
//! ([`motors`]); the papers' models have neither.
#![no_std]

pub mod encoders;
pub mod linearise;
pub mod model;
pub mod motors;
pub mod near;
pub mod rk4;
pub mod stops;
pub mod tras;
pub mod trms;

#[cfg(test)]
mod test_papers;

pub use encoders::Encoders;
pub use linearise::{Linearisation, linearise};
pub use model::Plant;
pub use model::{rk4_step, step_zoh};
pub use motors::Motors;
pub use stops::{StopRange, Stops};
pub use tras::{Tras, TrasCoupling, TrasParams, TrasPlane};
pub use trms::{Trms, TrmsParams};
