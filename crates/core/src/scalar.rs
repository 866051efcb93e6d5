//! The number type of the state-space and PID controllers: `f32`, or a saturating 32-bit
//! fixed-point number for cores without a floating-point unit.
//!
//! [`LqrPid`](crate::lqr::LqrPid), [`Dilqr`](crate::dilqr::Dilqr) and
//! [`CrossCoupledPid`](crate::pid::CrossCoupledPid) are generic over a [`Scalar`]: the same
//! code, the same configuration types (`f32`, converted once at construction) and the same
//! [`Controller`](crate::Controller) interface (`f32` in and out, the input check in `f32`
//! before any value reaches the law). `f32` is the default: its implementation is the plain
//! `f32` operators and the crate's `f32` helpers, so the `f32` controllers compute exactly what
//! they did before the abstraction. [`Q32`] is the fixed-point one.
//!
//! [`Q32<Frac>`] is a [`FixedI32<Frac>`] (32 bits, `Frac` fractional bits: range
//! `[−2^(31−Frac), 2^(31−Frac))`, resolution `2^−Frac`) whose every operation **saturates**
//! (never wraps, never panics):
//! - `+`, `−`, unary `−`: saturating (the `fixed` crate's `saturating_*`);
//! - `×`: the exact 64-bit product, rounded to nearest (ties up) and saturated into the range;
//! - conversion from `f32`: rounded to nearest, ±∞ and out-of-range values saturate to the
//!   ends, NaN reads as 0 (the controllers only convert checked, finite inputs; the limits of a
//!   configuration are rounded inwards, see [`Scalar::floor_from_f32`]);
//! - the cosine of the FF+LQR+PID feed-forward: [`cos_q30`] (integer arithmetic).
//!
//! The formats each controller uses are derived from its gains and signal ranges in
//! `docs/fixed-point.md §State-space and PID controllers`.

use core::fmt;
use core::iter::Sum;
use core::ops::{Add, Mul, Neg, Sub};

use fixed::FixedI32;
use fixed::types::extra::{LeEqU32, U20, U22, U24};

/// The arithmetic a controller runs in: implemented for `f32` and for [`Q32`].
///
/// Everything a step needs beyond `+ − ×` and the comparisons: the conversion from and to the
/// `f32` of the [`Controller`](crate::Controller) interface, saturation, the finiteness check
/// of a new state, the feed-forward cosine and `1/n` (the CCPIDC's increment per period).
pub trait Scalar:
    Copy
    + fmt::Debug
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Neg<Output = Self>
    + Sum
    + 'static
{
    /// `0`.
    const ZERO: Self;
    /// `1`.
    const ONE: Self;

    /// `x` in this type: rounded to nearest; beyond the range saturated, NaN read as 0
    /// (fixed point; `f32`: `x` itself).
    fn from_f32(x: f32) -> Self;
    /// The largest value of this type `≤ x` (saturated into the range; `f32`: `x`). For an
    /// upper limit, so that a value saturated to it is within the `f32` limit too.
    fn floor_from_f32(x: f32) -> Self;
    /// The smallest value of this type `≥ x` (saturated into the range; `f32`: `x`). For a
    /// lower limit.
    fn ceil_from_f32(x: f32) -> Self;
    /// The value as `f32` (rounded to nearest: monotonic, so a value within `f32` limits stays
    /// within them).
    fn to_f32(self) -> f32;
    /// `true` for NaN (never for fixed point).
    fn is_nan(self) -> bool;
    /// `true` if every value is finite (always for fixed point).
    fn all_finite<'a>(values: impl IntoIterator<Item = &'a Self>) -> bool;
    /// Saturate to `[lo, hi]` (`lo ≤ hi`), NaN read as 0: [`crate::math::saturate`].
    fn saturate(self, lo: Self, hi: Self) -> Self;
    /// The cosine (rad) of the FF+LQR+PID feed-forward: [`crate::math::cos_fast`] for `f32`,
    /// [`cos_q30`] for fixed point.
    fn cos_fast(self) -> Self;
    /// `1/n` for `n ≥ 1` (the periods since the last accepted step; fixed point reads 0 as 1).
    fn per(n: u32) -> Self;
}

impl Scalar for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;

    #[inline(always)]
    fn from_f32(x: f32) -> Self {
        x
    }

    #[inline(always)]
    fn floor_from_f32(x: f32) -> Self {
        x
    }

    #[inline(always)]
    fn ceil_from_f32(x: f32) -> Self {
        x
    }

    #[inline(always)]
    fn to_f32(self) -> f32 {
        self
    }

    #[inline(always)]
    fn is_nan(self) -> bool {
        f32::is_nan(self)
    }

    #[inline(always)]
    fn all_finite<'a>(values: impl IntoIterator<Item = &'a Self>) -> bool {
        crate::math::all_finite(values)
    }

    #[inline(always)]
    fn saturate(self, lo: Self, hi: Self) -> Self {
        crate::math::saturate(self, lo, hi)
    }

    #[inline(always)]
    fn cos_fast(self) -> Self {
        crate::math::cos_fast(self)
    }

    #[inline(always)]
    fn per(n: u32) -> Self {
        // The CCPIDC's `1.0 / periods as f32` (the guard's periods are at least 1).
        1.0 / n as f32
    }
}

/// A saturating 32-bit fixed-point number with `Frac` fractional bits (see the module docs).
pub struct Q32<Frac>(FixedI32<Frac>);

/// `Q32` with 20 fractional bits: range ±2048, resolution 9.5 × 10⁻⁷ (FF+LQR+PID).
pub type Q12_20 = Q32<U20>;
/// `Q32` with 22 fractional bits: range ±512, resolution 2.4 × 10⁻⁷ (DILQRC).
pub type Q10_22 = Q32<U22>;
/// `Q32` with 24 fractional bits: range ±128, resolution 6.0 × 10⁻⁸ (CCPIDC).
pub type Q8_24 = Q32<U24>;

impl<Frac: LeEqU32> Q32<Frac> {
    /// Fractional bits.
    pub const FRAC_BITS: u32 = FixedI32::<Frac>::FRAC_NBITS;

    /// The number with these bits (value `bits · 2^−Frac`).
    pub const fn from_bits(bits: i32) -> Self {
        Self(FixedI32::from_bits(bits))
    }

    /// The bits (value `bits · 2^−Frac`).
    pub const fn to_bits(self) -> i32 {
        self.0.to_bits()
    }

    /// The `fixed` crate's number.
    pub const fn to_fixed(self) -> FixedI32<Frac> {
        self.0
    }

    /// The value as `f64` (exact).
    pub fn to_f64(self) -> f64 {
        self.0.to_num::<f64>()
    }
}

impl<Frac> Clone for Q32<Frac> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<Frac> Copy for Q32<Frac> {}

impl<Frac> PartialEq for Q32<Frac> {
    fn eq(&self, other: &Self) -> bool {
        self.0.to_bits() == other.0.to_bits()
    }
}

impl<Frac> Eq for Q32<Frac> {}

impl<Frac> PartialOrd for Q32<Frac> {
    fn partial_cmp(&self, other: &Self) -> Option<core::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl<Frac> Ord for Q32<Frac> {
    fn cmp(&self, other: &Self) -> core::cmp::Ordering {
        self.0.to_bits().cmp(&other.0.to_bits())
    }
}

impl<Frac: LeEqU32> fmt::Debug for Q32<Frac> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(&self.0, f)
    }
}

impl<Frac: LeEqU32> Add for Q32<Frac> {
    type Output = Self;
    #[inline(always)]
    fn add(self, rhs: Self) -> Self {
        Self(self.0.saturating_add(rhs.0))
    }
}

impl<Frac: LeEqU32> Sub for Q32<Frac> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, rhs: Self) -> Self {
        Self(self.0.saturating_sub(rhs.0))
    }
}

impl<Frac: LeEqU32> Neg for Q32<Frac> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self(self.0.saturating_neg())
    }
}

/// `a · b`, exact, from four 16 × 16-bit products (each one `MULS` on a Cortex-M0, which has no
/// 32 × 32 → 64-bit multiply: `a as i64 * b as i64` would be a call of the 64 × 64-bit
/// library multiply). The same value as `a as i64 * b as i64` on every target.
#[inline(always)]
const fn wide_mul(a: i32, b: i32) -> i64 {
    let (a_hi, a_lo) = (a >> 16, (a & 0xFFFF) as u32);
    let (b_hi, b_lo) = (b >> 16, (b & 0xFFFF) as u32);
    // |a_hi|, |b_hi| ≤ 2^15 and a_lo, b_lo < 2^16: every partial product fits its type.
    let low = a_lo * b_lo;
    let middle = (a_hi * b_lo as i32) as i64 + (a_lo as i32 * b_hi) as i64;
    let high = a_hi * b_hi;
    ((high as i64) << 32) + (middle << 16) + low as i64
}

/// `round(a · b · 2^−frac)` saturated to `i32` (`a · b` is exact in 64 bits).
#[inline(always)]
const fn mul_round(a: i32, b: i32, frac: u32) -> i32 {
    let product = wide_mul(a, b);
    let rounded = if frac == 0 {
        product
    } else {
        (product + (1i64 << (frac - 1))) >> frac
    };
    saturate_i64(rounded)
}

#[inline(always)]
const fn saturate_i64(v: i64) -> i32 {
    if v > i32::MAX as i64 {
        i32::MAX
    } else if v < i32::MIN as i64 {
        i32::MIN
    } else {
        v as i32
    }
}

impl<Frac: LeEqU32> Mul for Q32<Frac> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, rhs: Self) -> Self {
        Self::from_bits(mul_round(self.to_bits(), rhs.to_bits(), Self::FRAC_BITS))
    }
}

impl<Frac: LeEqU32> Sum for Q32<Frac> {
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::from_bits(0), |a, b| a + b)
    }
}

/// `v` shifted left by `by` (right for a negative `by`, rounded to nearest), saturated.
#[inline(always)]
const fn shift_round(v: i64, by: i32) -> i32 {
    if by >= 0 {
        let by = by as u32;
        if by >= 32 {
            saturate_i64(if v > 0 {
                i64::MAX
            } else if v < 0 {
                i64::MIN
            } else {
                0
            })
        } else {
            saturate_i64(v.saturating_mul(1i64 << by))
        }
    } else {
        let by = (-by) as u32;
        if by >= 63 {
            0
        } else {
            saturate_i64((v + (1i64 << (by - 1))) >> by)
        }
    }
}

impl<Frac: LeEqU32> Scalar for Q32<Frac> {
    const ZERO: Self = Self::from_bits(0);
    const ONE: Self = Self::from_bits(if Self::FRAC_BITS >= 31 {
        i32::MAX
    } else {
        1 << Self::FRAC_BITS
    });

    #[inline]
    fn from_f32(x: f32) -> Self {
        if x.is_nan() {
            Self::ZERO
        } else {
            Self(FixedI32::saturating_from_num(x))
        }
    }

    fn floor_from_f32(x: f32) -> Self {
        let q = Self::from_f32(x);
        // Exact in f64 (32-bit values); a rounded-up `q` is one ulp above the floor.
        if q.to_f64() > f64::from(x) {
            Self::from_bits(q.to_bits().saturating_sub(1))
        } else {
            q
        }
    }

    fn ceil_from_f32(x: f32) -> Self {
        let q = Self::from_f32(x);
        if q.to_f64() < f64::from(x) {
            Self::from_bits(q.to_bits().saturating_add(1))
        } else {
            q
        }
    }

    #[inline]
    fn to_f32(self) -> f32 {
        self.0.to_num::<f32>()
    }

    #[inline(always)]
    fn is_nan(self) -> bool {
        false
    }

    #[inline(always)]
    fn all_finite<'a>(_: impl IntoIterator<Item = &'a Self>) -> bool {
        true
    }

    #[inline(always)]
    fn saturate(self, lo: Self, hi: Self) -> Self {
        let x = if self < lo { lo } else { self };
        if x > hi { hi } else { x }
    }

    #[inline]
    fn cos_fast(self) -> Self {
        let cos = cos_q30(self.to_bits(), Self::FRAC_BITS);
        Self::from_bits(shift_round(i64::from(cos), Self::FRAC_BITS as i32 - 30))
    }

    #[inline]
    fn per(n: u32) -> Self {
        if n <= 1 {
            Self::ONE
        } else {
            // round(2^Frac / n); `n ≥ 2` so the quotient fits.
            let one = i64::from(Self::ONE.to_bits());
            Self::from_bits(((one + i64::from(n / 2)) / i64::from(n)) as i32)
        }
    }
}

/// `round(v · 2^30)` as an `i64` constant.
const fn q30(v: f64) -> i64 {
    (v * (1u64 << 30) as f64 + 0.5) as i64
}

/// `x · y · 2^−30` rounded (both Q30, `|x|, |y| < 2`).
#[inline(always)]
const fn mul30(x: i32, y: i32) -> i32 {
    ((wide_mul(x, y) + (1 << 29)) >> 30) as i32
}

/// The cosine of `bits · 2^−frac` rad in Q30 (`[−2^30, 2^30]`), integer arithmetic only.
///
/// Method (as [`crate::math::cos_fast`]): `q = round(x · 2/π)`, `r = x − q·π/2` in
/// `[−π/4, π/4]` (Q30; `q·π/2` with `π/2` in Q32, so its rounding is below `|q| · 2⁻³³`), then
/// the Taylor polynomial of `cos r` (to `r⁸`) or of `sin r` (to `r⁹`), whichever the quadrant
/// `q mod 4` needs: truncation errors below 3.2 × 10⁻⁸ and 1.9 × 10⁻⁹ on `[−π/4, π/4]`, plus
/// about 5 roundings of 2⁻³¹ (test `cos_q30_accuracy`: max error 4 × 10⁻⁸ over `|x| ≤ 100`
/// rad, before the rounding of the result to the caller's format).
pub fn cos_q30(bits: i32, frac: u32) -> i32 {
    const TWO_OVER_PI_Q32: i64 = (core::f64::consts::FRAC_2_PI * 4_294_967_296.0 + 0.5) as i64;
    const PIO2_Q32: i64 = (core::f64::consts::FRAC_PI_2 * 4_294_967_296.0 + 0.5) as i64;
    // At most 30 fractional bits (a 31st is dropped), so that the sums below fit an i64.
    let (bits, frac) = if frac > 30 {
        (bits >> (frac.min(62) - 30), 30)
    } else {
        (bits, frac)
    };
    // x in Q32 (|x| ≤ 2^63).
    let x = i64::from(bits) << (32 - frac);
    // q = round(x · 2/π), from the i32 bits: |bits · 2/π·2^32| < 2^62.4.
    let q = (i64::from(bits) * TWO_OVER_PI_Q32 + (1i64 << (31 + frac))) >> (32 + frac);
    // r = x − q·π/2 in Q32, then Q30 (|r| ≤ π/4 + rounding). The true difference is small;
    // wrapping arithmetic gives it exactly even where `q·π/2` alone would not fit.
    let r32 = x.wrapping_sub(q.wrapping_mul(PIO2_Q32));
    let r = ((r32 + 2) >> 2) as i32;
    let r2 = mul30(r, r);
    let poly = |coefficients: &[i64]| {
        coefficients
            .iter()
            .fold(0i32, |acc, c| mul30(acc, r2) + *c as i32)
    };
    let cos_r = || {
        poly(&[
            q30(1.0 / 40_320.0),
            q30(-1.0 / 720.0),
            q30(1.0 / 24.0),
            q30(-0.5),
            q30(1.0),
        ])
    };
    let sin_r = || {
        mul30(
            r,
            poly(&[
                q30(1.0 / 362_880.0),
                q30(-1.0 / 5_040.0),
                q30(1.0 / 120.0),
                q30(-1.0 / 6.0),
                q30(1.0),
            ]),
        )
    };
    match q & 3 {
        0 => cos_r(),
        1 => -sin_r(),
        2 => -cos_r(),
        _ => sin_r(),
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    #[test]
    fn q32_saturates_and_rounds() {
        let big = Q8_24::from_f32(100.0);
        assert_eq!((big + big).to_bits(), i32::MAX);
        assert_eq!((-big - big).to_bits(), i32::MIN);
        assert_eq!((big * big).to_bits(), i32::MAX);
        assert_eq!((big * -big).to_bits(), i32::MIN);
        assert_eq!(Q8_24::from_f32(f32::NAN), Q8_24::ZERO);
        assert_eq!(Q8_24::from_f32(f32::INFINITY).to_bits(), i32::MAX);
        assert_eq!(Q8_24::from_f32(-1e30).to_bits(), i32::MIN);
        assert_eq!(-Q8_24::from_bits(i32::MIN), Q8_24::from_bits(i32::MAX));
        // Products round to nearest: 1.5 ulp · 0.5 = 0.75 ulp → 1 ulp.
        let ulp = Q8_24::from_bits(3);
        assert_eq!((ulp * Q8_24::from_f32(0.5)).to_bits(), 2);
        assert_eq!((Q8_24::from_f32(-0.5) * ulp).to_bits(), -1);
        assert_eq!(Q8_24::from_f32(0.25) * Q8_24::from_f32(-4.0), -Q8_24::ONE);
    }

    #[test]
    fn wide_mul_is_the_exact_product() {
        let special = [
            0,
            1,
            -1,
            0xFFFF,
            -0xFFFF,
            0x1_0000,
            -0x1_0000,
            i32::MAX,
            i32::MIN,
        ];
        for &a in &special {
            for &b in &special {
                assert_eq!(wide_mul(a, b), i64::from(a) * i64::from(b), "{a} {b}");
            }
        }
        let mut x = 0x1234_5678u32;
        for _ in 0..100_000 {
            x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let a = x as i32;
            x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let b = (x as i32) >> (x % 17);
            assert_eq!(wide_mul(a, b), i64::from(a) * i64::from(b), "{a} {b}");
        }
    }

    #[test]
    fn limits_round_inwards() {
        for x in [0.1f32, -0.1, 13.7, -13.7, 1e-9, 1e9, -1e9, 24.0] {
            let lo = Q12_20::ceil_from_f32(x);
            let hi = Q12_20::floor_from_f32(x);
            let max = Q12_20::from_bits(i32::MAX).to_f64();
            let min = Q12_20::from_bits(i32::MIN).to_f64();
            // Within the limit, or the end of the format's range beyond it.
            assert!(lo.to_f64() >= f64::from(x).clamp(min, max), "{x}");
            assert!(hi.to_f64() <= f64::from(x).clamp(min, max), "{x}");
            assert!(lo.to_f32() >= x || x > 2047.0, "{x}");
            assert!(hi.to_f32() <= x || x < -2047.0, "{x}");
            assert!(hi.to_bits() <= lo.to_bits() && lo.to_bits() - hi.to_bits() <= 1);
        }
    }

    #[test]
    fn per_is_the_rounded_reciprocal() {
        assert_eq!(Q8_24::per(0), Q8_24::ONE);
        assert_eq!(Q8_24::per(1), Q8_24::ONE);
        for n in 2..1000u32 {
            let got = Q8_24::per(n).to_f64();
            assert!(
                (got - 1.0 / f64::from(n)).abs() <= 0.5 / f64::from(1u32 << 24),
                "{n}"
            );
        }
    }

    #[test]
    fn cos_q30_accuracy() {
        let mut worst = 0.0f64;
        for i in 0..=400_000 {
            let x = -100.0 + 200.0 * f64::from(i) / 400_000.0;
            let bits = (x * f64::from(1u32 << 20)).round() as i32;
            let exact = (f64::from(bits) / f64::from(1u32 << 20)).cos();
            let got = f64::from(cos_q30(bits, 20)) / f64::from(1u32 << 30);
            worst = worst.max((got - exact).abs());
        }
        assert!(worst < 6e-8, "{worst:e}");
        // At the format's ends: no overflow, still a cosine.
        for bits in [i32::MIN, i32::MIN + 1, i32::MAX, 0] {
            let exact = (f64::from(bits) / f64::from(1u32 << 20)).cos();
            let got = f64::from(cos_q30(bits, 20)) / f64::from(1u32 << 30);
            assert!((got - exact).abs() < 1e-5, "{bits}: {got} vs {exact}");
        }
        // Other formats.
        for frac in [0u32, 8, 16, 24, 30, 31] {
            let x = 0.7f64;
            let bits = (x * (1u64 << frac) as f64).round() as i32;
            let exact = (bits as f64 / (1u64 << frac) as f64).cos();
            let got = f64::from(cos_q30(bits, frac)) / f64::from(1u32 << 30);
            assert!((got - exact).abs() < 1e-7, "frac {frac}");
        }
        std::println!("cos_q30: max abs error {worst:e} on |x| ≤ 100 rad (Q12.20 inputs)");
    }

    #[test]
    fn q32_cos_fast_is_the_q30_cosine_rounded() {
        let x = Q12_20::from_f32(1.0);
        assert!((x.cos_fast().to_f64() - 1.0f64.cos()).abs() < 1e-6);
        assert_eq!(Q12_20::ZERO.cos_fast(), Q12_20::ONE);
    }
}
