//! Mamdani fuzzy control (Taskin 2014, Section 3, Tables 2–3, Eq. 3–7).
//!
//! - [`Fis`]: a small, generic Mamdani fuzzy inference system (const-generic sizes, triangular
//!   terms as data, min/min/max inference, exact centroid in closed form, no heap); built by a
//!   `const fn`, so a rule base is a `const` item.
//! - [`TASKIN_FIS`]: Taskin's three-input system (Table 2), `u_N = TASKIN_FIS.evaluate([λ_N,
//!   ė_N, e_N])`.
//! - [`FuzzyController`]: the two independent per-axis controllers with Table 3's scaling,
//!   implementing [`Controller`](crate::Controller).
//! - [`FixedFis`]: the same system in fixed point (`fixed` crate) for cores without an FPU;
//!   `FuzzyController<TaskinFixed>` runs Taskin's controller on it.

mod axis;
mod centroid;
mod const_slice;
mod controller;
mod fis;
mod fixed;
mod format;
mod membership;
mod select;
mod taskin;

#[cfg(test)]
mod tests;

pub use axis::AxisConfig;
pub use controller::{FuzzyConfig, FuzzyController, FuzzySystem, Taskin};
pub use fis::{Fis, FisError, InputVar, OutputVar, Rule};
pub use fixed::{FixedFis, FixedRangeError, TASKIN_FIS_FIXED, TaskinFixed};
pub use format::{Coefficient, Fixed, FixedAxis, Float, Format};
pub use membership::{Tri, Universe};
pub use taskin::{
    TASKIN_FIS, TASKIN_INPUT, TASKIN_OUTPUT, TASKIN_RULES, TaskinFis, input_term, output_term,
};
