//! One axis' scaling (Taskin 2014, Eq. 4–7) and limits, shared by both number formats.

use super::select::clamp;

/// Scaling of one axis (Taskin 2014, Eq. 4–7, Table 3) and its actuator limits.
///
/// ```
/// use twinrotor_core::fuzzy::{FixedAxis, Float, Format};
///
/// // λ = ė + α e (1/s): moving back towards the target at α·e rad/s makes λ vanish.
/// let axis = twinrotor_rig::papers::taskin_fuzzy().axes[0];
/// let e = 0.1;
/// let [lambda, ..] = Float::inputs(&axis, &FixedAxis::new(&axis), e, 0.0, -axis.alpha * e, 0.0);
/// assert!(lambda.abs() < 1e-6);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct AxisConfig {
    /// `SF₁`: `λ_N = SF₁ λ` (Eq. 4), per (rad/s).
    pub sf_lambda: f32,
    /// `SF₂`: `ė_N = SF₂ ė` (Eq. 5), per (rad/s).
    pub sf_rate: f32,
    /// `SF₃`: `e_N = SF₃ e` (Eq. 6), per rad.
    pub sf_error: f32,
    /// `SF₄`: `u = SF₄ u_N` (Eq. 7), V.
    pub sf_output: f32,
    /// `α` in `λ = ė + α e`, 1/s.
    pub alpha: f32,
    /// Command limits `[min, max]`, V.
    pub limits: [f32; 2],
}

/// `[λ_N, ė_N, e_N]` (Eq. 4–6) in `f32` for an error and error rate that are not NaN.
#[inline(always)]
pub(super) fn normalised_f32(axis: &AxisConfig, e: f32, e_dot: f32) -> [f32; 3] {
    let lambda = e_dot + axis.alpha * e;
    let lambda = if lambda.is_nan() { 0.0 } else { lambda };
    [
        axis.sf_lambda * lambda,
        axis.sf_rate * e_dot,
        axis.sf_error * e,
    ]
}

/// `u = SF₄ u_N` in `f32`, saturated to the axis limits (V).
#[inline(always)]
pub(super) fn saturated_f32(axis: &AxisConfig, u_n: f32) -> f32 {
    let [lo, hi] = axis.limits;
    let u = axis.sf_output * u_n;
    // NaN only from a NaN scaling factor; read as 0 like every other NaN.
    clamp(if u.is_nan() { 0.0 } else { u }, lo, hi)
}
