//! The cosines compared by the bench binaries (`docs/fixed-point.md` §Fast math): in `f32`,
//! `micromath`'s, the project's `math::cos_fast` and `libm`'s `cosf` (`math::cos`); in Q12.20,
//! the `cordic` crate's and the project's `Q12_20::cos_fast` (`scalar::cos_q30`). The only
//! trigonometric function a controller step calls is the FF+LQR+PID feed-forward's `cos θ_d`
//! (no step uses a sine, a square root or `atan2`).
//!
//! Included by the bench binaries with `#[path]`; not part of the firmware.

use micromath::F32Ext;
use twinrotor_core::math;
use twinrotor_core::scalar::{Q12_20, Scalar};

/// The error is measured on `[−RANGE, RANGE]` rad: two turns, beyond every rig's plausible
/// pitch (±2.07 rad) and reference.
pub const RANGE: f32 = 2.0 * core::f32::consts::TAU;
/// Points of the error sweep (evenly spaced, both ends included).
pub const POINTS: u32 = 4001;

/// `micromath`'s cosine (`F32Ext::cos`).
#[inline]
pub fn micromath_cos(x: f32) -> f32 {
    F32Ext::cos(x)
}

/// The project's fast cosine.
#[inline]
pub fn cos_fast(x: f32) -> f32 {
    math::cos_fast(x)
}

/// `libm`'s `cosf`.
#[inline]
pub fn libm_cos(x: f32) -> f32 {
    math::cos(x)
}

/// The `cordic` crate's cosine in Q12.20 (the FF+LQR+PID's fixed-point format).
#[inline]
pub fn cordic_cos(x: Q12_20) -> Q12_20 {
    Q12_20::from_bits(cordic::cos(x.to_fixed()).to_bits())
}

/// The project's Q12.20 cosine.
#[inline]
pub fn q12_20_cos(x: Q12_20) -> Q12_20 {
    x.cos_fast()
}

/// The sweep's `i`-th angle.
fn angle(i: u32) -> f32 {
    -RANGE + 2.0 * RANGE * (i as f32 / (POINTS - 1) as f32)
}

/// Largest `|f(x) − cos x|` over the sweep, against the `f64` cosine of the same `f32` input.
pub fn max_error_f32(f: fn(f32) -> f32) -> f64 {
    (0..POINTS)
        .map(|i| {
            let x = angle(i);
            (f64::from(f(x)) - libm::cos(f64::from(x))).abs()
        })
        .fold(0.0, f64::max)
}

/// Largest `|f(x) − cos x|` over the sweep in Q12.20, against the `f64` cosine of the Q12.20
/// input (so the input's rounding is not counted).
pub fn max_error_q12_20(f: fn(Q12_20) -> Q12_20) -> f64 {
    (0..POINTS)
        .map(|i| {
            let x = Q12_20::from_f32(angle(i));
            (f(x).to_f64() - libm::cos(x.to_f64())).abs()
        })
        .fold(0.0, f64::max)
}

/// Nano-units (10⁻⁹) of an error, rounded.
pub fn nano(error: f64) -> u32 {
    (error * 1e9 + 0.5) as u32
}

/// A named `f32` cosine.
pub type F32Cosine = (&'static str, fn(f32) -> f32);
/// A named Q12.20 cosine.
pub type Q12_20Cosine = (&'static str, fn(Q12_20) -> Q12_20);

/// The `f32` cosines compared.
pub const F32_COSINES: [F32Cosine; 3] = [
    ("micromath", micromath_cos),
    ("cos_fast", cos_fast),
    ("libm", libm_cos),
];

/// The Q12.20 cosines compared.
pub const Q12_20_COSINES: [Q12_20Cosine; 2] = [("cordic", cordic_cos), ("cos_q30", q12_20_cos)];
