//! The one place where the controllers get their math functions.
//!
//! `libm` gives correctly rounded-or-close results on every target, so the host simulation and
//! the firmware compute bit-identical `f32` values. Fast approximations, where a controller needs
//! them on target, are chosen here too.

/// Cosine (rad).
#[inline]
pub fn cos(x: f32) -> f32 {
    libm::cosf(x)
}

/// Sine (rad).
#[inline]
pub fn sin(x: f32) -> f32 {
    libm::sinf(x)
}

/// Square root.
#[inline]
pub fn sqrt(x: f32) -> f32 {
    libm::sqrtf(x)
}

/// Saturate `x` to `[lo, hi]`. A NaN input gives `0` (then saturated), so a bad value never
/// reaches a motor as NaN; unlike `f32::clamp` this never panics (if `lo > hi` it returns `hi`).
#[inline]
pub fn saturate(x: f32, lo: f32, hi: f32) -> f32 {
    let x = if x.is_nan() { 0.0 } else { x };
    x.max(lo).min(hi)
}
