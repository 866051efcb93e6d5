//! The number format a [`FuzzyController`](super::FuzzyController) scales in: `f32`, or fixed
//! point for cores without an FPU.
//!
//! The controller (input checks, held command, saturation limits, the [`Controller`] interface)
//! is one piece of code; only the arithmetic between the checked `f32` inputs and the `f32`
//! command (Eq. 4–7: `e = y − r`, `λ = ė + α e`, `x_N = SF · x`, `u = sat(SF₄ u_N)`) is written
//! per format, selected by the fuzzy system's [`FuzzySystem::Format`](super::FuzzySystem::Format).
//!
//! - [`Float`]: `f32` throughout (bit-exact with the controller's public `f32` helpers).
//! - [`Fixed`]: the inputs are converted to [`I12F20`] (integer bit manipulation), the scaling
//!   factors are [`Coefficient`]s computed once from the [`AxisConfig`], the normalised inputs
//!   are [`I2F14`] on `[−1, 1]`, the output `u_N` is Q15 ([`I17F15`]) and the command is clamped
//!   in Q15 before its one conversion back to `f32`. No floating-point operation on the way.
//!
//! [`Controller`]: crate::Controller

use fixed::types::{I2F14, I12F20, I17F15};

use super::axis::{AxisConfig, normalised_f32, saturated_f32};
use super::select::clamp;
use crate::scalar::{bits_from_f32, bits_to_f32};

/// How a fuzzy controller computes its normalised inputs and its command: implemented by
/// [`Float`] and [`Fixed`] only (the methods take the controller's precomputed scaling).
///
/// ```
/// use fixed::types::I17F15;
/// use twinrotor_core::fuzzy::{Fixed, FixedAxis, Float, Format};
///
/// // u_N = 1 asks for SF₄ volts, more than the yaw motor takes: both formats saturate (Eq. 7).
/// let axis = twinrotor_rig::papers::taskin_fuzzy().axes[1];
/// let q = FixedAxis::new(&axis);
/// assert!(axis.sf_output > axis.limits[1]);
/// assert_eq!(Float::command(&axis, &q, 1.0), axis.limits[1]);
/// let fixed = Fixed::command(&axis, &q, I17F15::from_num(1));
/// assert!(fixed <= axis.limits[1] && axis.limits[1] - fixed < 1.0 / 32768.0);
/// ```
pub trait Format {
    /// A normalised input `λ_N`, `ė_N` or `e_N` as the fuzzy system takes it.
    type Input: Copy + Default;
    /// The fuzzy system's output `u_N`.
    type Output: Copy + Default;

    /// `[λ_N, ė_N, e_N]` of one axis from its measured angle and rate `y`, `ẏ` and its
    /// reference `r`, `ṙ` (all finite: accepted by the input check).
    fn inputs(
        axis: &AxisConfig,
        fixed: &FixedAxis,
        y: f32,
        r: f32,
        y_dot: f32,
        r_dot: f32,
    ) -> [Self::Input; 3];

    /// The command `sat(SF₄ u_N)` (V) of one axis, finite and within the axis limits.
    fn command(axis: &AxisConfig, fixed: &FixedAxis, u_n: Self::Output) -> f32;

    /// An input as `f32` (for a system that evaluates in `f32`).
    fn input_to_f32(x: Self::Input) -> f32;

    /// An `f32` output in this format.
    fn output_from_f32(u: f32) -> Self::Output;
}

/// `f32` arithmetic (the controller as on a core with an FPU).
///
/// ```
/// use twinrotor_core::fuzzy::{FixedAxis, Float, Format};
///
/// // 0.1 rad above the target, at rest: e_N = SF₃ e, ė_N = 0, λ_N = SF₁ α e (Eq. 4–6).
/// let axis = twinrotor_rig::papers::taskin_fuzzy().axes[0];
/// let [lambda, rate, error] = Float::inputs(&axis, &FixedAxis::new(&axis), 0.6, 0.5, 0.0, 0.0);
/// assert!((error - axis.sf_error * 0.1).abs() < 1e-6);
/// assert!((lambda - axis.sf_lambda * axis.alpha * 0.1).abs() < 1e-6);
/// assert_eq!(rate, 0.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Float {}

impl Format for Float {
    type Input = f32;
    type Output = f32;

    #[inline(always)]
    fn inputs(
        axis: &AxisConfig,
        _: &FixedAxis,
        y: f32,
        r: f32,
        y_dot: f32,
        r_dot: f32,
    ) -> [f32; 3] {
        // Accepted inputs are finite, so neither difference is NaN.
        normalised_f32(axis, y - r, y_dot - r_dot)
    }

    #[inline(always)]
    fn command(axis: &AxisConfig, _: &FixedAxis, u_n: f32) -> f32 {
        saturated_f32(axis, u_n)
    }

    #[inline(always)]
    fn input_to_f32(x: f32) -> f32 {
        x
    }

    #[inline(always)]
    fn output_from_f32(u: f32) -> f32 {
        u
    }
}

/// Fixed-point arithmetic: no `f32` operation between the checked inputs and the command.
///
/// Formats and where they saturate (`docs/fixed-point.md` §Scaling in fixed point):
/// - `y`, `r`, `ẏ`, `ṙ`, `e`, `ė`, `λ`: [`I12F20`] (`|·| < 2048` rad or rad/s, resolution
///   2⁻²⁰); larger values saturate (the rigs' plausibility bounds are at most 8π rad and
///   50 rad/s, so an accepted input never does; a configuration that accepts values of
///   1024 or more may see `e = y − r` of two saturated values);
/// - the normalised inputs: [`I2F14`], clamped to `[−1, 1]` (the universe clamp of Taskin's
///   system, whose universes are `[−1, 1]`);
/// - `u_N`: [`I17F15`] (Q15, `[−1, 1]`); `u = SF₄ u_N` in Q15 saturates at `±65536` V and is
///   clamped to the axis limits rounded inwards to Q15.
///
/// ```
/// use twinrotor_core::fuzzy::{Fixed, FixedAxis, Float, Format};
///
/// // The inputs of `Float`'s example in fixed point: I2F14 on [−1, 1] (resolution 2⁻¹⁴).
/// let axis = twinrotor_rig::papers::taskin_fuzzy().axes[0];
/// let q = FixedAxis::new(&axis);
/// let float = Float::inputs(&axis, &q, 0.6, 0.5, 0.0, 0.0);
/// let fixed = Fixed::inputs(&axis, &q, 0.6, 0.5, 0.0, 0.0);
/// for (f, x) in float.iter().zip(fixed) {
///     assert!((f - x.to_num::<f32>()).abs() < 1e-4, "{f} {x}");
/// }
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fixed {}

impl Format for Fixed {
    type Input = I2F14;
    type Output = I17F15;

    #[inline(always)]
    fn inputs(
        _: &AxisConfig,
        fixed: &FixedAxis,
        y: f32,
        r: f32,
        y_dot: f32,
        r_dot: f32,
    ) -> [I2F14; 3] {
        let e = physical(y).saturating_sub(physical(r));
        let e_dot = physical(y_dot).saturating_sub(physical(r_dot));
        let lambda = e_dot.saturating_add(fixed.alpha.times(e));
        [
            unit(fixed.sf_lambda.times(lambda)),
            unit(fixed.sf_rate.times(e_dot)),
            unit(fixed.sf_error.times(e)),
        ]
    }

    #[inline(always)]
    fn command(_: &AxisConfig, fixed: &FixedAxis, u_n: I17F15) -> f32 {
        let [lo, hi] = fixed.limits;
        q15_to_f32(clamp(fixed.sf_output.times(u_n.to_bits()), lo, hi))
    }

    #[inline(always)]
    fn input_to_f32(x: I2F14) -> f32 {
        x.to_num()
    }

    #[inline(always)]
    fn output_from_f32(u: f32) -> I17F15 {
        I17F15::checked_from_num(u).unwrap_or(I17F15::ZERO)
    }
}

/// An `f32` input as [`I12F20`], rounded to nearest (ties to even) and saturated; NaN (never an
/// accepted input) reads as 0: [`bits_from_f32`] (integer operations on the IEEE bits, the same
/// value as the `fixed` crate's conversion).
#[inline(always)]
fn physical(x: f32) -> I12F20 {
    I12F20::from_bits(bits_from_f32(x, I12F20::FRAC_NBITS))
}

/// A Q15 command as `f32`, rounded to nearest (ties to even): [`bits_to_f32`] (the same value
/// as `I17F15::to_num::<f32>`).
#[inline(always)]
fn q15_to_f32(u: i32) -> f32 {
    bits_to_f32(u, I17F15::FRAC_NBITS)
}

/// An [`I12F20`] value clamped to `[−1, 1]` and rounded to [`I2F14`].
#[inline(always)]
fn unit(x: I12F20) -> I2F14 {
    let bits = clamp(x.to_bits(), -(1 << 20), 1 << 20);
    I2F14::from_bits(((bits + (1 << 5)) >> 6) as i16)
}

/// A scaling factor `c = mantissa · 2⁻ˢʰⁱᶠᵗ` with a 16-bit mantissa (`|mantissa| ≥ 2¹⁴` unless
/// `c` is tiny or huge: relative rounding error at most 2⁻¹⁵), applied to 32-bit fixed-point
/// values as an exact 48-bit product (two 16 × 16-bit multiplications) shifted back and
/// saturated to 32 bits.
///
/// ```
/// use twinrotor_core::fuzzy::Coefficient;
///
/// // A 16-bit mantissa: relative rounding error at most 2⁻¹⁵.
/// let c = f64::from(0.1f32);
/// assert!((Coefficient::new(0.1).value() - c).abs() <= c * 2f64.powi(-15));
/// assert_eq!(Coefficient::new(f32::NAN).value(), 0.0);
/// assert_eq!(Coefficient::new(1e6).value(), 32767.0); // saturated
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Coefficient {
    mantissa: i16,
    shift: u8,
}

/// The largest shift: factors below 2⁻⁴⁷ round to 0.
const MAX_SHIFT: u8 = 47;

impl Coefficient {
    /// `c` rounded to a coefficient: NaN reads as 0 (as the `f32` controller reads a NaN
    /// product); `|c| ≥ 32767.5` saturates to ±32767.
    pub const fn new(c: f32) -> Self {
        let c = c as f64;
        if c.is_nan() {
            return Self {
                mantissa: 0,
                shift: 0,
            };
        }
        let magnitude = if c < 0.0 { -c } else { c };
        let mut shift = 0;
        let mut scaled = magnitude;
        while scaled < 16384.0 && shift < MAX_SHIFT {
            scaled *= 2.0;
            shift += 1;
        }
        let mut rounded = (scaled + 0.5) as i64;
        if rounded > i16::MAX as i64 {
            if shift > 0 {
                shift -= 1;
                rounded = (scaled * 0.5 + 0.5) as i64;
            }
            if rounded > i16::MAX as i64 {
                rounded = i16::MAX as i64;
            }
        }
        let mantissa = if c < 0.0 { -rounded } else { rounded } as i16;
        Self { mantissa, shift }
    }

    /// The coefficient's value.
    pub const fn value(self) -> f64 {
        self.mantissa as f64 / (1u64 << self.shift) as f64
    }

    /// `x · c` in `x`'s format, rounded towards −∞ and saturated.
    ///
    /// `x = hi · 2¹⁶ + lo` with `lo` in `[0, 2¹⁶)`: both partial products fit 32 bits, and
    /// `⌊(hi·m·2¹⁶ + lo·m) / 2ˢ⌋` is computed in 32 bits (nested floors are exact); only a
    /// result that may leave the 32-bit range takes the 64-bit path
    /// ([`times_bits_wide`](Self::times_bits_wide), the same value).
    #[inline(always)]
    fn times_bits(self, x: i32) -> i32 {
        let m = i32::from(self.mantissa);
        let hi = (x >> 16) * m;
        let lo = (x & 0xFFFF) * m;
        if self.shift >= 16 {
            // |hi| ≤ 2³⁰, |lo >> 16| ≤ 2¹⁵: no overflow.
            (hi + (lo >> 16)) >> (self.shift - 16)
        } else {
            let up = 16 - u32::from(self.shift);
            hi.checked_mul(1 << up)
                .and_then(|h| h.checked_add(lo >> self.shift))
                .unwrap_or_else(|| self.times_bits_wide(x))
        }
    }

    /// [`times_bits`](Self::times_bits) with the exact 48-bit product in 64 bits, saturated.
    #[inline(never)]
    fn times_bits_wide(self, x: i32) -> i32 {
        let m = i32::from(self.mantissa);
        let hi = (x >> 16) * m;
        let lo = (x & 0xFFFF) * m;
        let product = (i64::from(hi) << 16) + i64::from(lo);
        let shifted = product >> self.shift;
        shifted.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32
    }

    #[inline(always)]
    fn times<T: Bits>(self, x: T) -> T {
        T::from_bits(self.times_bits(x.to_bits()))
    }
}

/// A 32-bit fixed-point type a [`Coefficient`] multiplies.
trait Bits {
    fn to_bits(self) -> i32;
    fn from_bits(bits: i32) -> Self;
}

impl Bits for I12F20 {
    #[inline(always)]
    fn to_bits(self) -> i32 {
        I12F20::to_bits(self)
    }
    #[inline(always)]
    fn from_bits(bits: i32) -> Self {
        I12F20::from_bits(bits)
    }
}

impl Bits for i32 {
    #[inline(always)]
    fn to_bits(self) -> i32 {
        self
    }
    #[inline(always)]
    fn from_bits(bits: i32) -> Self {
        bits
    }
}

/// One axis' scaling ([`AxisConfig`]) in fixed point, computed once when the controller is
/// built.
///
/// ```
/// use fixed::types::I17F15;
/// use twinrotor_core::fuzzy::{AxisConfig, Fixed, FixedAxis, Format};
///
/// // A limit that is no Q15 value is rounded inwards: the fixed-point command never exceeds it.
/// let axis = AxisConfig { limits: [-0.1, 0.1], ..twinrotor_rig::papers::taskin_fuzzy().axes[0] };
/// let u = Fixed::command(&axis, &FixedAxis::new(&axis), I17F15::from_num(1));
/// assert!(u <= 0.1 && 0.1 - u < 1.0 / 32768.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FixedAxis {
    sf_lambda: Coefficient,
    sf_rate: Coefficient,
    sf_error: Coefficient,
    sf_output: Coefficient,
    alpha: Coefficient,
    /// The command limits in Q15 bits, rounded inwards (so that the `f32` command, the exact
    /// conversion of a Q15 value rounded to nearest, stays within the `f32` limits).
    limits: [i32; 2],
}

impl FixedAxis {
    /// The fixed-point form of `axis`.
    pub const fn new(axis: &AxisConfig) -> Self {
        let [lo, hi] = axis.limits;
        Self {
            sf_lambda: Coefficient::new(axis.sf_lambda),
            sf_rate: Coefficient::new(axis.sf_rate),
            sf_error: Coefficient::new(axis.sf_error),
            sf_output: Coefficient::new(axis.sf_output),
            alpha: Coefficient::new(axis.alpha),
            limits: [q15_inwards(lo, true), q15_inwards(hi, false)],
        }
    }
}

/// A limit (V) in Q15 bits, rounded up (`lower`) or down, saturated to the Q15 range; a NaN
/// limit reads as 0.
const fn q15_inwards(limit: f32, lower: bool) -> i32 {
    let scaled = limit as f64 * 32768.0;
    if scaled.is_nan() {
        return 0;
    }
    let max = i32::MAX as f64;
    let min = i32::MIN as f64;
    let clamped = if scaled > max {
        max
    } else if scaled < min {
        min
    } else {
        scaled
    };
    let truncated = clamped as i64;
    let bits = if lower && (truncated as f64) < clamped {
        truncated + 1
    } else if !lower && (truncated as f64) > clamped {
        truncated - 1
    } else {
        truncated
    };
    bits as i32
}

#[cfg(test)]
mod tests {
    extern crate std;

    use std::vec::Vec;

    use super::*;
    use crate::test_support::f32_bit_patterns;

    #[test]
    fn times_bits_is_the_exact_wide_product() {
        let mut coefficients = Vec::new();
        for mantissa in [1i16, -1, 16384, -16384, 32767, -32768, 24576, -12345] {
            for shift in 0..=MAX_SHIFT {
                coefficients.push(Coefficient { mantissa, shift });
            }
        }
        for c in coefficients {
            for bits in f32_bit_patterns().step_by(97) {
                let x = bits as i32;
                assert_eq!(c.times_bits(x), c.times_bits_wide(x), "{c:?} × {x}");
            }
            for x in [
                0,
                1,
                -1,
                i32::MAX,
                i32::MIN,
                65535,
                -65536,
                1 << 20,
                -(1 << 20),
            ] {
                assert_eq!(c.times_bits(x), c.times_bits_wide(x), "{c:?} × {x}");
            }
        }
    }
}
