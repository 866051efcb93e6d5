//! Offline design of controller gains (std, f64): Riccati equations and LQR, integral
//! augmentation, observer pole placement, ZOH discretisation and a PSO tuner.
//!
//! Matrices are `nalgebra::DMatrix<f64>` ([`Mat`]); [`matrix`] and [`column()`] build them from
//! the plain arrays the plant crate uses. The paper designs ([`papers`]) return plain `f64`
//! arrays for the firmware.
//!
//! ```
//! use twinrotor_design::{column, lqr, matrix, Mat};
//! // Double integrator, Q = I, R = 1: K = [1, √3].
//! let a = matrix(&[[0.0, 1.0], [0.0, 0.0]]);
//! let b = column(&[0.0, 1.0]);
//! let design = lqr(&a, &b, &Mat::identity(2, 2), &Mat::identity(1, 1)).unwrap();
//! assert!((design.k[(0, 1)] - 3f64.sqrt()).abs() < 1e-9);
//! ```

pub mod augment;
mod checks;
pub mod discretise;
mod error;
pub mod linalg;
pub mod lqr;
pub mod lyapunov;
pub mod motor_lag;
pub mod observer;
pub mod papers;
pub mod pso;
pub mod riccati;

pub use augment::{IntegralGains, augment_error_integral, augment_output_integral};
pub use discretise::zoh;
pub use error::DesignError;
pub use linalg::{Domain, Mat, column, eigenvalues, matrix};
pub use lqr::{LqrDesign, dlqr, lqr};
pub use nalgebra::Complex;
pub use observer::{discrete_observer_gain, observer_gain};
pub use papers::{
    DilqrPlaneDesign, TaskinDesign, dilqr_plane, dilqr_printed, table2, taskin_lqr,
    trms_integral_lqr,
};
pub use pso::{PsoConfig, PsoResult, pso_minimise};
pub use riccati::{RiccatiSolution, care, dare};
