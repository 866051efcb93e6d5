//! The number type of the state-space and PID controllers: `f32`, or a saturating 32-bit
//! fixed-point number for cores without a floating-point unit.
//!
//! [`LqrPid`](crate::lqr::LqrPid), [`Dilqr`](crate::dilqr::Dilqr) and
//! [`CrossCoupledPid`](crate::pid::CrossCoupledPid) are generic over a [`Scalar`]: the same
//! code, the same `f32` configuration types (converted once at construction) and the same
//! `f32` [`Controller`](crate::Controller) interface. `f32`, the default, is the plain `f32`
//! operators, so the `f32` controllers compute exactly what they did before the abstraction.
//! [`Q32<Frac>`] (32 bits, `Frac` fractional bits: range `[−2^(31−Frac), 2^(31−Frac))`,
//! resolution `2^−Frac`) saturates on every operation, never wraps, never panics; a product and
//! a [`Scalar::dot`] sum are exact and rounded once (to nearest, ties up), an integrator keeps
//! the exact sum of its increments ([`Wide`]), and [`Finer`] multiplies gains with signals in a
//! finer format. Each rule of rounding and saturation, and the formats each controller uses:
//! `docs/fixed-point.md §State-space and PID controllers`.

use core::fmt;
use core::iter::Sum;
use core::ops::{Add, Mul, Neg, Sub};

use fixed::FixedI32;
use fixed::types::extra::{LeEqU32, U20, U24, U26};

/// The arithmetic a controller runs in: implemented for `f32` and for [`Q32`].
///
/// Everything a step needs beyond `+ − ×` and the comparisons: the conversion from and to the
/// `f32` of the [`Controller`](crate::Controller) interface, saturation, the finiteness check
/// of a new state, the feed-forward cosine and `1/n` (the CCPIDC's increment per period).
///
/// ```
/// use twinrotor_core::scalar::{Q12_20, Scalar};
///
/// // One expression, two number types.
/// fn gain_times<S: Scalar>(k: f32, x: f32) -> f32 {
///     (S::from_f32(k) * S::from_f32(x)).to_f32()
/// }
/// assert_eq!(gain_times::<f32>(1.5, 0.25), 0.375);
/// assert_eq!(gain_times::<Q12_20>(1.5, 0.25), 0.375); // exact: multiples of 2⁻²⁰
/// // Fixed point saturates where f32 would grow: 5000 is beyond Q12.20's ±2048.
/// assert_eq!(Q12_20::from_f32(5000.0).to_bits(), i32::MAX);
/// ```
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
    /// An integrator's state: `Self` for `f32`; for fixed point the exact sum of the increments
    /// with twice the fraction bits ([`Wide`]), so that increments below one resolution step
    /// (`dt · e` of a small error) add up instead of rounding to 0.
    type Integral: Copy + fmt::Debug + PartialEq + PartialOrd;
    /// The integrator state `0`.
    const ZERO_INTEGRAL: Self::Integral;
    /// `x` as an integrator state (exact).
    fn integral_of(x: Self) -> Self::Integral;
    /// The value of an integrator state (`f32`: itself; fixed point: rounded to nearest, ties
    /// up, saturated).
    fn integral_value(acc: Self::Integral) -> Self;
    /// `acc + a · b` (`f32`: that expression, one rounding per operation; fixed point: exact,
    /// wrapping: the callers confine `acc` to the range of `Self` after every increment, so
    /// `|acc| ≤ 2^(31 + Frac)`, and with a product (`≤ 2^62`) it never wraps for `Frac ≤ 30`).
    fn integrate(acc: Self::Integral, a: Self, b: Self) -> Self::Integral;
    /// `Σ a[i] · b[i]` (at most 7 terms; `a` the gains, `b` the signals). `f32`: the products
    /// summed in order by [`Iterator::sum`] (from −0.0, which changes no sum), so
    /// `dot(&[a, b], &[c, d])` is `a * c + b * d` bit for bit, operation for operation. Fixed
    /// point: the exact sum of the exact products, rounded once (to nearest, ties up) and
    /// saturated (one rounding instead of one per product and one saturation per partial sum).
    fn dot<const N: usize>(a: &[Self; N], b: &[Self; N]) -> Self;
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

    type Integral = f32;
    const ZERO_INTEGRAL: Self = 0.0;

    #[inline(always)]
    fn integral_of(x: Self) -> Self {
        x
    }

    #[inline(always)]
    fn integral_value(acc: Self) -> Self {
        acc
    }

    #[inline(always)]
    fn integrate(acc: Self, a: Self, b: Self) -> Self {
        acc + a * b
    }

    #[inline(always)]
    fn dot<const N: usize>(a: &[Self; N], b: &[Self; N]) -> Self {
        a.iter().zip(b).map(|(p, q)| *p * *q).sum()
    }
}

/// A saturating 32-bit fixed-point number with `Frac` fractional bits (see the module docs).
///
/// ```
/// use twinrotor_core::scalar::{Q8_24, Scalar};
///
/// let half = Q8_24::from_f32(0.5);
/// assert_eq!((Q8_24::FRAC_BITS, half.to_bits()), (24, 1 << 23)); // value = bits · 2⁻²⁴
/// // Saturating, never wrapping: 100 + 100 is beyond ±128 and stays at the top of the range.
/// let big = Q8_24::from_f32(100.0);
/// assert_eq!((big + big).to_bits(), i32::MAX);
/// assert_eq!(Q8_24::from_f32(f32::NAN), Q8_24::ZERO); // NaN reads as 0
/// ```
pub struct Q32<Frac>(FixedI32<Frac>);

/// `Q32` with 20 fractional bits: range ±2048, resolution 9.5 × 10⁻⁷ (FF+LQR+PID).
///
/// ```
/// use twinrotor_core::scalar::{Q12_20, Scalar};
///
/// assert_eq!(Q12_20::from_bits(1).to_f64(), 2f64.powi(-20)); // ≈ 9.5e-7
/// assert_eq!(Q12_20::from_f32(-3000.0).to_f64(), -2048.0); // saturated at the range's end
/// ```
pub type Q12_20 = Q32<U20>;
/// `Q32` with 24 fractional bits: range ±128, resolution 6.0 × 10⁻⁸ (CCPIDC).
///
/// ```
/// use twinrotor_core::scalar::{Q8_24, Scalar};
///
/// // An upper limit is rounded down (0.1 is no multiple of 2⁻²⁴), so a value saturated to it
/// // stays within the f32 limit.
/// let limit = Q8_24::floor_from_f32(0.1).to_f64();
/// assert!(limit <= f64::from(0.1f32) && f64::from(0.1f32) - limit < 2f64.powi(-24));
/// assert_eq!(Q8_24::from_f32(200.0).to_bits(), i32::MAX); // beyond ±128
/// ```
pub type Q8_24 = Q32<U24>;
/// `Q32` with 26 fractional bits: range ±32, resolution 1.5 × 10⁻⁸ (the DILQRC's observer
/// states, [`Finer`]).
///
/// ```
/// use twinrotor_core::scalar::{Q6_26, Q12_20, Scalar};
///
/// // 64 times finer than Q12.20, over ±32.
/// assert_eq!(Q6_26::from_bits(64).to_f64(), Q12_20::from_bits(1).to_f64());
/// assert_eq!(Q6_26::from_f32(31.5).to_f64(), 31.5);
/// assert!(Q6_26::from_f32(40.0).to_f64() < 32.0);
/// ```
pub type Q6_26 = Q32<U26>;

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

/// The four 16 × 16-bit products of `a · b` (each one `MULS` on a Cortex-M0, which has no
/// 32 × 32 → 64-bit multiply): `a · b = high · 2³² + (middle[0] + middle[1]) · 2¹⁶ + low`, with
/// `a = a_hi · 2¹⁶ + a_lo`, `a_lo` in `[0, 2¹⁶)` (the same for `b`).
#[derive(Clone, Copy)]
struct Partials {
    low: u32,
    middle: [i32; 2],
    high: i32,
}

#[inline(always)]
const fn partials(a: i32, b: i32) -> Partials {
    let (a_hi, a_lo) = (a >> 16, a & 0xFFFF);
    let (b_hi, b_lo) = (b >> 16, b & 0xFFFF);
    // |a_hi|, |b_hi| ≤ 2^15 and a_lo, b_lo < 2^16: every partial product fits its type
    // (|high| ≤ 2^30).
    Partials {
        low: (a_lo as u32) * (b_lo as u32),
        middle: [a_hi * b_lo, a_lo * b_hi],
        high: a_hi * b_hi,
    }
}

/// `a · b`, exact, from its [`partials`] (`a as i64 * b as i64` would be a call of the 64 × 64-bit
/// library multiply on a Cortex-M0). The same value as `a as i64 * b as i64` on every target.
#[inline(always)]
const fn wide_mul(a: i32, b: i32) -> i64 {
    let Partials { low, middle, high } = partials(a, b);
    ((high as i64) << 32) + ((middle[0] as i64 + middle[1] as i64) << 16) + low as i64
}

/// A 64-bit sum of exact products in two 32-bit words, `hi · 2³² + lo` (two's complement).
///
/// Also the integrator state of [`Q32`] ([`Scalar::Integral`]): the exact sum of the increments
/// `dt · rate` with twice the fraction bits of the `Q32`. The field order (`hi` first, `lo`
/// unsigned) makes the derived ordering the ordering of the 64-bit values.
///
/// ```
/// use twinrotor_core::scalar::{Q12_20, Scalar, Wide};
///
/// // dt·e = 1 ms · 1e-4 rad = 1e-7 rad·s, a tenth of one Q12.20 step: a Q12.20 product is 0 ...
/// let (dt, e) = (Q12_20::from_f32(0.001), Q12_20::from_f32(1e-4));
/// assert_eq!((dt * e).to_bits(), 0);
/// // ... but the exact sum of a thousand of them is 1e-4 (to the rounding of dt and e).
/// let mut acc: Wide = Q12_20::ZERO_INTEGRAL;
/// for _ in 0..1000 {
///     acc = Q12_20::integrate(acc, dt, e);
/// }
/// assert!((Q12_20::integral_value(acc).to_f64() - 1e-4).abs() < 2e-6);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Wide {
    hi: i32,
    lo: u32,
}

impl Wide {
    const ZERO: Self = Self { lo: 0, hi: 0 };

    /// `x · 2^frac` (`frac` at most 32): a value with `frac` fraction bits as a sum of
    /// products of two such values.
    #[inline(always)]
    const fn of(x: i32, frac: u32) -> Self {
        if frac == 0 {
            Self {
                hi: x >> 31,
                lo: x as u32,
            }
        } else if frac == 32 {
            Self { hi: x, lo: 0 }
        } else {
            Self {
                hi: x >> (32 - frac),
                lo: (x as u32) << frac,
            }
        }
    }

    /// `self + a · b` (wrapping).
    ///
    /// The exact product's [`partials`] are added word by word: each middle product split at
    /// bit 16 and added with a carry (their sum may not fit 32 bits, each alone does), 32-bit
    /// operations only.
    #[inline(always)]
    const fn add_product(self, a: i32, b: i32) -> Self {
        let Partials {
            low,
            middle: [middle_1, middle_2],
            high,
        } = partials(a, b);
        let (lo, carry_0) = self.lo.overflowing_add(low);
        let (lo, carry_1) = lo.overflowing_add((middle_1 << 16) as u32);
        let (lo, carry_2) = lo.overflowing_add((middle_2 << 16) as u32);
        let hi = high
            + (middle_1 >> 16)
            + (middle_2 >> 16)
            + carry_0 as i32
            + carry_1 as i32
            + carry_2 as i32;
        Self {
            lo,
            hi: self.hi.wrapping_add(hi),
        }
    }

    /// `round(self · 2^−frac)` (to nearest, ties up) saturated to `i32`, `frac` at most 32.
    ///
    /// The rounding addend goes into the low word with a carry. The rounded sum fits `i32`
    /// exactly when its high word shifted right by `frac − 1` is 0 or −1 (the bits from
    /// `31 + frac` up are all copies of the sign), a 32-bit test; else the high word's sign
    /// picks the end of the range.
    #[inline(always)]
    const fn round(self, frac: u32) -> i32 {
        let Self { lo, hi } = self;
        if frac == 0 {
            // The sum itself: it fits if the high word is the low word's sign.
            return if hi == (lo as i32) >> 31 {
                lo as i32
            } else {
                i32::MAX ^ (hi >> 31)
            };
        }
        let (lo, carry) = lo.overflowing_add(1 << (frac - 1));
        let hi = hi + carry as i32;
        if ((hi >> (frac - 1)).wrapping_add(1) as u32) < 2 {
            if frac == 32 {
                hi
            } else {
                ((lo >> frac) | ((hi as u32) << (32 - frac))) as i32
            }
        } else {
            i32::MAX ^ (hi >> 31)
        }
    }
}

/// `round(a · b · 2^−frac)` (to nearest, ties up) saturated to `i32`, `frac` at most 32: the
/// same value as `saturate_i64((a as i64 * b as i64 + (1 << (frac − 1))) >> frac)` (test
/// `mul_round_is_the_rounded_exact_product`), in 32-bit operations only ([`Wide`]).
#[inline(always)]
const fn mul_round(a: i32, b: i32, frac: u32) -> i32 {
    Wide::ZERO.add_product(a, b).round(frac)
}

/// `round(Σ a[i] · b[i] · 2^−frac)` (to nearest, ties up) saturated to `i32`, `frac` at most
/// 32: the exact sum of the exact products of the bits, rounded once (test
/// `dot_round_is_the_rounded_exact_sum`). With `frac` the fraction bits of `a`, the result has
/// those of `b`; with those of `b`, those of `a` ([`Finer`]).
///
/// The [`partials`] of each product are summed in a
/// `u64` (wrapping; on the Cortex-M0 an add with carry per part: measured cheaper here than the
/// word-wise carries of [`Wide::add_product`], which are the cheaper form for one product),
/// then rounded by [`Wide::round`]. That sum is exact while every `|b[i]|` is at most 2²⁹ (a
/// quarter of the range: ±512 in Q12.20, ±32 in Q8.24): then each product is at most 2⁶⁰ in
/// magnitude and the sum of at most 7 fits 64 bits. The check is one
/// `OR` per signal, before the products; a sum that fails it (never with the states and signals
/// of the built-in controllers) is recomputed in 128 bits ([`dot_round_wide`]), the same value.
#[inline(always)]
fn dot_round<A: LeEqU32, B: LeEqU32, const N: usize>(
    a: &[Q32<A>; N],
    b: &[Q32<B>; N],
    frac: u32,
) -> i32 {
    const { assert!(N <= 7, "the two-word sum is exact for at most 7 products") };
    if N > 1 {
        // |b[i]| as a bit pattern: `b[i]` for b[i] ≥ 0, `!b[i]` = −b[i] − 1 below.
        let large = b
            .iter()
            .fold(0u32, |m, q| m | (q.to_bits() ^ (q.to_bits() >> 31)) as u32);
        if large >= 1 << 29 {
            return dot_round_wide(a, b, frac);
        }
    }
    let sum = a.iter().zip(b).fold(0u64, |sum, (p, q)| {
        let Partials {
            low,
            middle: [middle_1, middle_2],
            high,
        } = partials(p.to_bits(), q.to_bits());
        sum.wrapping_add(u64::from(low))
            .wrapping_add((i64::from(middle_1) << 16) as u64)
            .wrapping_add((i64::from(middle_2) << 16) as u64)
            .wrapping_add(u64::from(high as u32) << 32)
    });
    Wide {
        lo: sum as u32,
        hi: (sum >> 32) as i32,
    }
    .round(frac)
}

/// [`dot_round`] in 128 bits (any operands).
#[cold]
#[inline(never)]
fn dot_round_wide<A: LeEqU32, B: LeEqU32, const N: usize>(
    a: &[Q32<A>; N],
    b: &[Q32<B>; N],
    frac: u32,
) -> i32 {
    let sum: i128 = a
        .iter()
        .zip(b)
        .map(|(a, b)| i128::from(wide_mul(a.to_bits(), b.to_bits())))
        .sum();
    let rounded = if frac == 0 {
        sum
    } else {
        (sum + (1i128 << (frac - 1))) >> frac
    };
    if rounded > i128::from(i32::MAX) {
        i32::MAX
    } else if rounded < i128::from(i32::MIN) {
        i32::MIN
    } else {
        rounded as i32
    }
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

/// `x · 2^frac` as the bits of a 32-bit fixed-point number with `frac` (at most 32)
/// fractional bits: rounded to nearest, ties to even; beyond the range (±∞ included)
/// saturated to `i32::MIN` or `i32::MAX`; NaN reads as 0.
///
/// The same value as the `fixed` crate's `FixedI32::<Frac>::saturating_from_num(x)` (NaN, which
/// that panics on, read as 0; asserted for every class of bit pattern), in a few integer
/// operations on the IEEE bits (on a core without an FPU the `fixed` crate's conversion is
/// generic code several times longer). [`Q32::from_f32`](Scalar::from_f32) and the fuzzy
/// controller's fixed-point inputs use it.
#[inline(always)]
pub(crate) fn bits_from_f32(x: f32, frac: u32) -> i32 {
    let bits = x.to_bits();
    let exponent = (bits >> 23) & 0xFF;
    // All ones for a negative `x`, else 0.
    let sign = (bits as i32) >> 31;
    // The significand with its implicit bit at bit 30: |x| = m · 2^(exponent − 157) for a
    // normal `x`, so |x| · 2^frac = m · 2^−t with t = 157 − frac − exponent.
    let m = ((bits << 8) | 0x8000_0000) >> 1;
    let t = (157 - frac as i32) - exponent as i32;
    if t as u32 > 31 {
        return if t < 0 {
            // |x · 2^frac| ≥ 2³¹ (−2³¹ itself saturates to `i32::MIN`), ±∞, or NaN (read as 0).
            if bits << 1 > 0xFF00_0000 {
                0
            } else {
                i32::MAX ^ sign
            }
        } else {
            // Below 2^−frac / 2 (zeros and subnormals included): rounds to 0.
            0
        };
    }
    // Round to nearest, ties to even: add just under half (0 for t = 0, where nothing is
    // dropped), plus the quotient's lowest bit. For t ≤ 7 the dropped bits are zeros. No
    // overflow: m < 2³¹ and the addend < 2³¹.
    let t = t as u32;
    let odd = (m >> t) & 1;
    let magnitude = ((m + (((1 << t) - 1) >> 1) + odd) >> t) as i32;
    (magnitude ^ sign) - sign
}

/// The number `bits · 2^−frac` (`frac` at most 32) as `f32`, rounded to nearest, ties to even:
/// the same value as the `fixed` crate's `FixedI32::<Frac>::to_num::<f32>()` (asserted for
/// every class of bit pattern), in integer operations only (no library call on a core without
/// an FPU). [`Q32::to_f32`](Scalar::to_f32) and the fuzzy controller's fixed-point command use
/// it.
///
/// `|bits|` is normalised so that its top bit is bit 31; the 24 bits below and including it are
/// the significand, rounded on the 8 bits below them; the result's exponent is that of `|bits|`
/// minus `frac`. A non-zero `bits` is at least `2^−32` in magnitude, a normal `f32`: the result
/// is exact but for the one rounding of the significand.
#[inline(always)]
pub(crate) fn bits_to_f32(bits: i32, frac: u32) -> f32 {
    if bits == 0 {
        return 0.0;
    }
    let sign = (bits as u32) & 0x8000_0000;
    let magnitude = bits.unsigned_abs();
    let zeros = leading_zeros(magnitude);
    let normalised = magnitude << zeros;
    let significand = normalised >> 8;
    let rest = normalised & 0xFF;
    // Ties to even: just under half, plus the significand's lowest bit.
    let rounded = significand + ((rest + 0x7F + (significand & 1)) >> 8);
    // value = rounded · 2^(31 − zeros − frac − 23), rounded in [2²³, 2²⁴]: biased exponent
    // 127 + 31 − zeros − frac, less one for the implicit bit `rounded` adds (a carry of the
    // rounding to 2²⁴ moves into the exponent, as it should).
    let exponent = 157 - zeros - frac;
    f32::from_bits(sign | ((exponent << 23) + rounded))
}

/// The number of leading zero bits of a non-zero `x` (ARMv6-M has no `CLZ`; the compiler's
/// `leading_zeros` is a library call there): two halvings bring a non-zero byte to the top,
/// whose leading zeros come from [`BYTE_LEADING_ZEROS`].
#[inline(always)]
fn leading_zeros(x: u32) -> u32 {
    let (x, n) = if x >> 16 == 0 { (x << 16, 16) } else { (x, 0) };
    let (x, n) = if x >> 24 == 0 {
        (x << 8, n + 8)
    } else {
        (x, n)
    };
    // `x >> 24` < 256: always within the table.
    n + u32::from(
        BYTE_LEADING_ZEROS
            .get((x >> 24) as usize)
            .copied()
            .unwrap_or(0),
    )
}

/// The leading zero bits of each byte value (8 for 0).
// Built at compile time: `i < 256`, and an index out of range would fail the build.
#[allow(clippy::indexing_slicing)]
static BYTE_LEADING_ZEROS: [u8; 256] = {
    let mut table = [0u8; 256];
    let mut i = 0;
    while i < 256 {
        table[i] = (i as u8).leading_zeros() as u8;
        i += 1;
    }
    table
};

impl<Frac: LeEqU32> Scalar for Q32<Frac> {
    const ZERO: Self = Self::from_bits(0);
    const ONE: Self = Self::from_bits(if Self::FRAC_BITS >= 31 {
        i32::MAX
    } else {
        1 << Self::FRAC_BITS
    });

    #[inline]
    fn from_f32(x: f32) -> Self {
        Self::from_bits(bits_from_f32(x, Self::FRAC_BITS))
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
        bits_to_f32(self.to_bits(), Self::FRAC_BITS)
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

    type Integral = Wide;
    const ZERO_INTEGRAL: Wide = Wide::ZERO;

    #[inline(always)]
    fn integral_of(x: Self) -> Wide {
        Wide::of(x.to_bits(), Self::FRAC_BITS)
    }

    #[inline(always)]
    fn integral_value(acc: Wide) -> Self {
        Self::from_bits(acc.round(Self::FRAC_BITS))
    }

    #[inline(always)]
    fn integrate(acc: Wide, a: Self, b: Self) -> Wide {
        acc.add_product(a.to_bits(), b.to_bits())
    }

    #[inline(always)]
    fn dot<const N: usize>(a: &[Self; N], b: &[Self; N]) -> Self {
        Self::from_bits(dot_round(a, b, Self::FRAC_BITS))
    }
}

/// Gains in `Self` times signals in a finer format `X`: the DILQRC's observer, whose states
/// need more resolution than its gains and its command leave in one format (`Q12_20` for
/// gains up to 1,141; the states in [`Q6_26`], 64 times finer).
///
/// `f32` is its own finer format (every operation is the [`Scalar`] one). For fixed point the
/// dot products are [`Scalar::dot`]'s exact sum of exact products, rounded once into the
/// format asked for.
///
/// ```
/// use twinrotor_core::scalar::{Finer, Q6_26, Q12_20, Scalar};
///
/// let gain = Q12_20::from_f32(3.0);
/// let x = Q6_26::from_f32(1e-6); // 67 steps of Q6.26, about one of Q12.20
/// // The product stays in the finer format, exact: 3 · 67 steps.
/// assert_eq!(Q12_20::dot_finer(&[gain], &[x]).to_bits(), 3 * x.to_bits());
/// assert_eq!(<Q12_20 as Finer<Q6_26>>::finer(gain).to_f64(), 3.0);
/// assert_eq!(<Q12_20 as Finer<Q6_26>>::coarser(x).to_bits(), 1); // rounded to nearest
/// ```
pub trait Finer<X: Scalar>: Scalar {
    /// `self` in `X`: exact, saturated at the ends of `X` if it is beyond them.
    fn finer(self) -> X;
    /// `x` in `Self`: rounded to nearest (ties up).
    fn coarser(x: X) -> Self;
    /// `Σ a[i] · b[i]` in `X` (gains `a`, signals `b`; at most 7 terms).
    fn dot_finer<const N: usize>(a: &[Self; N], b: &[X; N]) -> X;
    /// `Σ a[i] · b[i]` in `Self` (gains `a`, signals `b`; at most 7 terms).
    fn dot_coarser<const N: usize>(a: &[Self; N], b: &[X; N]) -> Self;
}

impl Finer<f32> for f32 {
    #[inline(always)]
    fn finer(self) -> f32 {
        self
    }

    #[inline(always)]
    fn coarser(x: f32) -> f32 {
        x
    }

    #[inline(always)]
    fn dot_finer<const N: usize>(a: &[f32; N], b: &[f32; N]) -> f32 {
        Scalar::dot(a, b)
    }

    #[inline(always)]
    fn dot_coarser<const N: usize>(a: &[f32; N], b: &[f32; N]) -> f32 {
        Scalar::dot(a, b)
    }
}

impl<F: LeEqU32, G: LeEqU32> Finer<Q32<G>> for Q32<F> {
    #[inline(always)]
    fn finer(self) -> Q32<G> {
        let by = const {
            let (f, g) = (FixedI32::<F>::FRAC_NBITS, FixedI32::<G>::FRAC_NBITS);
            assert!(
                g >= f && g - f < 32,
                "the finer format has more fraction bits, < 32 more"
            );
            g - f
        };
        let bits = self.to_bits();
        // Exact when the shifted-out bits are copies of the sign.
        let shifted = bits.wrapping_shl(by);
        Q32::from_bits(if shifted.wrapping_shr(by) == bits {
            shifted
        } else {
            i32::MAX ^ (bits >> 31)
        })
    }

    #[inline(always)]
    fn coarser(x: Q32<G>) -> Self {
        let by = Q32::<G>::FRAC_BITS - Self::FRAC_BITS;
        let bits = x.to_bits();
        Self::from_bits(if by == 0 {
            bits
        } else {
            // (bits + half) >> by without overflow: the rounding bit added after the shift.
            (bits >> by) + ((bits >> (by - 1)) & 1)
        })
    }

    #[inline(always)]
    fn dot_finer<const N: usize>(a: &[Self; N], b: &[Q32<G>; N]) -> Q32<G> {
        Q32::from_bits(dot_round(a, b, Self::FRAC_BITS))
    }

    #[inline(always)]
    fn dot_coarser<const N: usize>(a: &[Self; N], b: &[Q32<G>; N]) -> Self {
        Self::from_bits(dot_round(a, b, Q32::<G>::FRAC_BITS))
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

    use crate::test_support::{f32_bit_patterns, fuzz_config};
    use fixed::types::extra::{U0, U1, U15, U16, U17, U22, U31, U32};
    use proptest::prelude::*;

    /// The `fixed` crate's conversions, the reference of [`bits_from_f32`] and [`bits_to_f32`]
    /// (what `Q32` computed through that crate before): `saturating_from_num` with NaN read as
    /// 0, and `to_num::<f32>`.
    fn reference<Frac: LeEqU32>(x: f32) -> i32 {
        if x.is_nan() {
            0
        } else {
            FixedI32::<Frac>::saturating_from_num(x).to_bits()
        }
    }

    fn reference_f32<Frac: LeEqU32>(bits: i32) -> f32 {
        FixedI32::<Frac>::from_bits(bits).to_num::<f32>()
    }

    /// `i32` patterns of every class: 0, ±1, the ends, and for every position of the leading
    /// bit the values at, just below and just above each rounding tie of the 24-bit
    /// significand (quotient's lowest bit clear and set) and the largest value with that
    /// leading bit; both signs; then the `f32` patterns read as `i32`.
    fn i32_patterns() -> impl Iterator<Item = i32> {
        let mut v = std::vec![0i32, 1, -1, i32::MAX, i32::MIN, i32::MIN + 1];
        for top in 0..31u32 {
            let base = 1u32 << top;
            v.push(base as i32);
            v.push((base | (base - 1)) as i32);
            if top >= 24 {
                let s = top - 23;
                let half = 1u32 << (s - 1);
                for tie in [half, half | (1 << s)] {
                    for low in [tie - 1, tie, tie + 1] {
                        v.push((base | low) as i32);
                    }
                }
            }
        }
        let negated: std::vec::Vec<i32> = v.iter().map(|b| b.wrapping_neg()).collect();
        v.into_iter()
            .chain(negated)
            .chain(f32_bit_patterns().map(|b| b as i32))
    }

    /// Both conversions of `Frac` against the reference, on every pattern.
    fn conversions_are_the_fixed_crates<Frac: LeEqU32>() {
        let frac = FixedI32::<Frac>::FRAC_NBITS;
        for bits in f32_bit_patterns() {
            let x = f32::from_bits(bits);
            assert_eq!(
                bits_from_f32(x, frac),
                reference::<Frac>(x),
                "frac {frac}: {x:e} ({bits:#010x})"
            );
        }
        // The range ends and their neighbours, and the smallest value that rounds away from 0.
        let end = 2f64.powi(31 - frac as i32) as f32;
        let ulp = 2f64.powi(-(frac as i32));
        for x in [
            end,
            -end,
            f32::from_bits(end.to_bits() - 1),
            f32::from_bits((-end).to_bits() - 1),
            f32::from_bits(end.to_bits() + 1),
            f32::from_bits((-end).to_bits() + 1),
            (0.5 * ulp) as f32,
            (-0.5 * ulp) as f32,
            (1.5 * ulp) as f32,
            f32::from_bits(((0.5 * ulp) as f32).to_bits() + 1),
        ] {
            assert_eq!(
                bits_from_f32(x, frac),
                reference::<Frac>(x),
                "frac {frac}: {x:e}"
            );
        }
        for bits in i32_patterns() {
            assert_eq!(
                bits_to_f32(bits, frac).to_bits(),
                reference_f32::<Frac>(bits).to_bits(),
                "frac {frac}: {bits:#010x}"
            );
        }
    }

    #[test]
    fn conversions_are_the_fixed_crates_for_every_format() {
        conversions_are_the_fixed_crates::<U0>();
        conversions_are_the_fixed_crates::<U1>();
        conversions_are_the_fixed_crates::<U15>();
        conversions_are_the_fixed_crates::<U20>();
        conversions_are_the_fixed_crates::<U22>();
        conversions_are_the_fixed_crates::<U24>();
        conversions_are_the_fixed_crates::<U31>();
        conversions_are_the_fixed_crates::<U32>();
    }

    /// `Q32<Frac>`'s ceiling of `x` is the smallest value ≥ `x`, its floor the largest ≤ `x`
    /// (`x` saturated into the range).
    fn limits_contract<Frac: LeEqU32>(x: f32) -> bool {
        let q = |b: i32| Q32::<Frac>::from_bits(b).to_f64();
        let (lo, hi) = (
            Q32::<Frac>::ceil_from_f32(x).to_f64(),
            Q32::<Frac>::floor_from_f32(x).to_f64(),
        );
        let (ulp, clamped) = (q(1), f64::from(x).clamp(q(i32::MIN), q(i32::MAX)));
        lo >= clamped && lo - ulp < clamped && hi <= clamped && hi + ulp > clamped
    }
    proptest! {
        #![proptest_config(fuzz_config())]

        #[test]
        fn conversions_are_the_fixed_crates_on_random_bits(x in any::<u32>(), y in any::<i32>()) {
            let f = f32::from_bits(x);
            prop_assert_eq!(bits_from_f32(f, 20), reference::<U20>(f));
            prop_assert_eq!(bits_from_f32(f, 24), reference::<U24>(f));
            prop_assert_eq!(bits_from_f32(f, 15), reference::<U15>(f));
            prop_assert_eq!(bits_to_f32(y, 20).to_bits(), reference_f32::<U20>(y).to_bits());
            prop_assert_eq!(bits_to_f32(y, 24).to_bits(), reference_f32::<U24>(y).to_bits());
            prop_assert_eq!(bits_to_f32(y, 15).to_bits(), reference_f32::<U15>(y).to_bits());
            prop_assert_eq!(Q12_20::from_f32(f).to_bits(), reference::<U20>(f));
            prop_assert_eq!(Q12_20::from_bits(y).to_f32().to_bits(), reference_f32::<U20>(y).to_bits());
        }

        #[test]
        fn limits_hold_their_contract(x in any::<u32>()) {
            let x = f32::from_bits(x);
            prop_assume!(!x.is_nan());
            prop_assert!(limits_contract::<U20>(x));
            prop_assert!(limits_contract::<U24>(x));
        }
    }

    /// The product as specified: exact in 64 bits, `+ 2^(frac − 1)`, shifted, saturated.
    fn mul_round_reference(a: i32, b: i32, frac: u32) -> i32 {
        let product = i128::from(a) * i128::from(b);
        let rounded = if frac == 0 {
            product
        } else {
            (product + (1i128 << (frac - 1))) >> frac
        };
        rounded.clamp(i128::from(i32::MIN), i128::from(i32::MAX)) as i32
    }

    const FRACS: [u32; 9] = [0, 1, 15, 16, 17, 20, 24, 31, 32];

    #[test]
    fn mul_round_is_the_rounded_exact_product() {
        let mut edges = std::vec![0, 1, -1, 2, -2, 0xFFFF, -0xFFFF, 0x1_0000, -0x1_0000];
        edges.extend([
            0x7FFF,
            0x8000,
            -0x8000,
            0x00FF_FFFF,
            i32::MAX,
            i32::MIN,
            i32::MIN + 1,
        ]);
        for frac in FRACS {
            // Around each rounding tie and each saturation edge of this format.
            let half = 1i64 << frac.saturating_sub(1);
            for v in [half - 1, half, half + 1, 3 * half, (1i64 << 31) - 1] {
                edges.push(v.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32);
                edges.push((-v).clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32);
            }
        }
        for frac in FRACS {
            for &a in &edges {
                for &b in &edges {
                    assert_eq!(
                        mul_round(a, b, frac),
                        mul_round_reference(a, b, frac),
                        "{a} × {b} (frac {frac})"
                    );
                }
            }
        }
        // Products just beside the saturation edges: `b = round(edge / a)` and its neighbours.
        let mut x = 0x2468_ACE0u32;
        for _ in 0..20_000 {
            x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let a = ((x >> (x % 24)) as i32) | 1;
            for frac in FRACS {
                let edge = (1i128 << (31 + frac)) / i128::from(a);
                for d in -2..=2 {
                    let b = (edge + d).clamp(i128::from(i32::MIN), i128::from(i32::MAX)) as i32;
                    assert_eq!(mul_round(a, b, frac), mul_round_reference(a, b, frac));
                    assert_eq!(mul_round(-a, b, frac), mul_round_reference(-a, b, frac));
                }
            }
        }
    }

    /// The sum as specified: the exact products summed exactly, `+ 2^(frac − 1)`, shifted,
    /// saturated.
    fn dot_round_reference(a: &[i32], b: &[i32], frac: u32) -> i32 {
        let sum: i128 = a
            .iter()
            .zip(b)
            .map(|(a, b)| i128::from(*a) * i128::from(*b))
            .sum();
        let rounded = if frac == 0 {
            sum
        } else {
            (sum + (1i128 << (frac - 1))) >> frac
        };
        rounded.clamp(i128::from(i32::MIN), i128::from(i32::MAX)) as i32
    }

    /// `dot_round` of the first `n` pairs (as the const-generic length `n`) in the format with
    /// `frac` fractional bits (one of [`FRACS`]).
    fn dot_round_n(a: &[i32; 7], b: &[i32; 7], n: usize, frac: u32) -> i32 {
        fn first<Frac: LeEqU32, const N: usize>(a: &[i32; 7], b: &[i32; 7]) -> i32 {
            let a: [Q32<Frac>; N] = core::array::from_fn(|i| Q32::from_bits(a[i]));
            let b: [Q32<Frac>; N] = core::array::from_fn(|i| Q32::from_bits(b[i]));
            dot_round(&a, &b, Q32::<Frac>::FRAC_BITS)
        }
        fn of<Frac: LeEqU32>(a: &[i32; 7], b: &[i32; 7], n: usize) -> i32 {
            match n {
                1 => first::<Frac, 1>(a, b),
                2 => first::<Frac, 2>(a, b),
                3 => first::<Frac, 3>(a, b),
                4 => first::<Frac, 4>(a, b),
                5 => first::<Frac, 5>(a, b),
                6 => first::<Frac, 6>(a, b),
                _ => first::<Frac, 7>(a, b),
            }
        }
        match frac {
            0 => of::<U0>(a, b, n),
            1 => of::<U1>(a, b, n),
            15 => of::<U15>(a, b, n),
            16 => of::<U16>(a, b, n),
            17 => of::<U17>(a, b, n),
            20 => of::<U20>(a, b, n),
            24 => of::<U24>(a, b, n),
            31 => of::<U31>(a, b, n),
            _ => of::<U32>(a, b, n),
        }
    }

    #[test]
    fn leading_zeros_is_the_cores() {
        for bits in f32_bit_patterns().chain((0..32).map(|k| 1u32 << k)) {
            for x in [bits, bits >> 7, bits >> 17, bits >> 25] {
                if x != 0 {
                    assert_eq!(leading_zeros(x), x.leading_zeros(), "{x:#x}");
                }
            }
        }
    }

    /// A 64-bit value of a [`Wide`].
    fn wide_value(w: Wide) -> i64 {
        (i64::from(w.hi) << 32) | i64::from(w.lo)
    }

    /// The integrator of `Q12_20` is the exact sum of its increments: increments far below one
    /// resolution step add up (10⁴ of `dt · e` ≈ 0.01 · 10⁻⁶ make ≈ 10⁻⁴, where a `Q12_20` sum
    /// would stay 0), its value is that sum rounded, and its ordering that of the sums.
    #[test]
    fn integral_is_the_exact_sum_of_its_increments() {
        let (dt, e) = (Q12_20::from_f32(0.01), Q12_20::from_f32(1e-6));
        assert_eq!((Q12_20::ZERO + dt * e).to_bits(), 0);
        let mut acc = Q12_20::ZERO_INTEGRAL;
        for _ in 0..10_000 {
            acc = Q12_20::integrate(acc, dt, e);
        }
        let exact = 10_000 * i64::from(dt.to_bits()) * i64::from(e.to_bits());
        assert_eq!(wide_value(acc), exact);
        let rounded = (exact + (1 << 19)) >> 20;
        assert_eq!(i64::from(Q12_20::integral_value(acc).to_bits()), rounded);
        let sum = 10_000.0 * dt.to_f64() * e.to_f64();
        assert!(
            sum > 9e-5 && (Q12_20::integral_value(acc).to_f64() - sum).abs() <= 0.5 / 1048576.0
        );
        // `integral_of` is exact and ordered; negative sums too.
        let mut x = 0x2468_ace0_u32;
        for _ in 0..10_000 {
            x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let (a, b) = (x as i32, x.rotate_left(13) as i32);
            let (wa, wb) = (
                Q12_20::integral_of(Q12_20::from_bits(a)),
                Q12_20::integral_of(Q12_20::from_bits(b)),
            );
            assert_eq!(wide_value(wa), i64::from(a) << 20);
            assert_eq!(Q12_20::integral_value(wa).to_bits(), a);
            assert_eq!(wa.cmp(&wb), a.cmp(&b));
            let sum = Q12_20::integrate(wa, Q12_20::from_bits(b >> 8), Q12_20::from_bits(a >> 9));
            assert_eq!(
                wide_value(sum),
                (i64::from(a) << 20) + i64::from(b >> 8) * i64::from(a >> 9)
            );
        }
    }

    /// [`Finer`] between `Q12_20` and `Q6_26`: `finer` is exact or saturates, `coarser` rounds
    /// to nearest (ties up), and the two dot products are the exact sums rounded once into
    /// the format asked for (the reference in 128 bits).
    #[test]
    fn finer_is_exact_and_rounds_once() {
        let q = Q12_20::from_f32;
        assert_eq!(Finer::<Q6_26>::finer(q(1.5)), Q6_26::from_f32(1.5));
        assert_eq!(Finer::<Q6_26>::finer(q(-31.75)), Q6_26::from_f32(-31.75));
        assert_eq!(Finer::<Q6_26>::finer(q(40.0)).to_bits(), i32::MAX);
        assert_eq!(Finer::<Q6_26>::finer(q(-40.0)).to_bits(), i32::MIN);
        assert_eq!(Finer::<Q6_26>::finer(q(-32.0)).to_bits(), i32::MIN);
        // 2⁻²¹ (half a Q12_20 step) in Q6_26 rounds up, just below it rounds down.
        let half = Q6_26::from_bits(1 << 5);
        assert_eq!(Q12_20::coarser(half).to_bits(), 1);
        assert_eq!(Q12_20::coarser(Q6_26::from_bits((1 << 5) - 1)).to_bits(), 0);
        assert_eq!(Q12_20::coarser(Q6_26::from_bits(-(1 << 5))).to_bits(), 0);
        assert_eq!(
            Q12_20::coarser(Q6_26::from_bits(i32::MAX)).to_bits(),
            1 << 25
        );
        assert_eq!(
            Q12_20::coarser(Q6_26::from_bits(i32::MIN)).to_bits(),
            -(1 << 25)
        );
        let mut x = 0x1234_5678_u32;
        let mut next = || {
            x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            x
        };
        for _ in 0..10_000 {
            let a: [i32; 5] = core::array::from_fn(|_| (next() as i32) >> (next() % 31));
            let b: [i32; 5] = core::array::from_fn(|_| (next() as i32) >> (next() % 31));
            let exact: i128 = a
                .iter()
                .zip(&b)
                .map(|(a, b)| i128::from(*a) * i128::from(*b))
                .sum();
            let round = |by: u32| {
                ((exact + (1i128 << (by - 1))) >> by)
                    .clamp(i128::from(i32::MIN), i128::from(i32::MAX)) as i32
            };
            let (ga, sb) = (a.map(Q12_20::from_bits), b.map(Q6_26::from_bits));
            assert_eq!(Q12_20::dot_finer(&ga, &sb).to_bits(), round(20));
            assert_eq!(Q12_20::dot_coarser(&ga, &sb).to_bits(), round(26));
            let c = next() as i32;
            let expected = (i64::from(c) + (1 << 5)) >> 6;
            assert_eq!(
                i64::from(Q12_20::coarser(Q6_26::from_bits(c)).to_bits()),
                expected
            );
        }
    }

    #[test]
    fn dot_round_is_the_rounded_exact_sum() {
        // The ends of the range (the 128-bit path), sums that cancel exactly, and sums at the
        // rounding ties and saturation edges.
        let ends = [
            i32::MAX,
            i32::MIN,
            i32::MIN + 1,
            -i32::MAX,
            1 << 30,
            -(1 << 30),
        ];
        let mut x = 0x1357_9bdf_u32;
        let mut next = || {
            x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            x
        };
        for _ in 0..20_000 {
            let mut a = [0i32; 7];
            let mut b = [0i32; 7];
            for (a, b) in a.iter_mut().zip(&mut b) {
                let r = next();
                *a = match r % 4 {
                    0 => ends[(r as usize >> 8) % ends.len()],
                    1 => (next() as i32) >> (r % 31),
                    _ => (next() as i32) >> 12,
                };
                *b = if r % 7 == 0 {
                    ends[(r as usize >> 12) % ends.len()]
                } else {
                    (next() as i32) >> (next() % 31)
                };
            }
            let n = 1 + (next() % 7) as usize;
            if next() % 5 == 0 && n >= 2 {
                // An exact cancellation of the first two products.
                a[1] = a[0];
                b[1] = b[0].wrapping_neg();
            }
            for frac in FRACS {
                assert_eq!(
                    dot_round_n(&a, &b, n, frac),
                    dot_round_reference(&a[..n], &b[..n], frac),
                    "{:?} · {:?} (frac {frac})",
                    &a[..n],
                    &b[..n]
                );
            }
        }
        // Sums beyond 64 bits: n × 2⁶² saturates; 2⁶² + 2⁶² − 2⁶² − 2⁶² + small is small.
        let big = [i32::MIN; 7];
        let cancel_a = [i32::MIN, i32::MIN, i32::MIN, i32::MIN, 3 << 20, 5, -7];
        let cancel_b = [i32::MIN, i32::MIN, i32::MAX, i32::MAX, 1 << 19, 1 << 24, 9];
        for n in 1..=7 {
            for frac in FRACS {
                assert_eq!(
                    dot_round_n(&big, &big, n, frac),
                    dot_round_reference(&big[..n], &big[..n], frac)
                );
                assert_eq!(
                    dot_round_n(&cancel_a, &cancel_b, n, frac),
                    dot_round_reference(&cancel_a[..n], &cancel_b[..n], frac),
                    "{n} {frac}"
                );
            }
        }
        // Ties: `Σ = (2k + 1) · 2^(frac − 1)` from two products (the 1 · x terms).
        for frac in [1u32, 15, 20, 24] {
            for k in [-3i32, -2, -1, 0, 1, 2] {
                let half = 1i32 << (frac - 1);
                let a = [1, 1, 0, 0, 0, 0, 0];
                let b = [k * 2 * half, half, 0, 0, 0, 0, 0];
                assert_eq!(
                    dot_round_n(&a, &b, 2, frac),
                    dot_round_reference(&a[..2], &b[..2], frac)
                );
            }
        }
    }

    #[test]
    fn f32_dot_is_the_sum_of_the_products_in_order() {
        let values = [
            0.0f32,
            -0.0,
            1.5,
            -2.25,
            1e-30,
            -3e20,
            7.0,
            f32::MIN_POSITIVE,
        ];
        for &a in &values {
            for &b in &values {
                for &c in &values {
                    for &d in &values {
                        assert_eq!(
                            f32::dot(&[a, b], &[c, d]).to_bits(),
                            (a * c + b * d).to_bits(),
                            "{a} {b} {c} {d}"
                        );
                        let five = f32::dot(&[a, b, c, d, a], &[d, c, b, a, b]);
                        let terms = a * d + b * c + c * b + d * a + a * b;
                        assert_eq!(five.to_bits(), terms.to_bits());
                    }
                }
            }
        }
    }

    proptest! {
        #![proptest_config(fuzz_config())]

        #[test]
        fn dot_is_the_rounded_exact_sum_on_random_bits(
            a in prop::array::uniform5(any::<i32>()),
            b in prop::array::uniform5(any::<i32>()),
            shift in 0u32..32,
        ) {
            let small = a.map(|v| v >> shift);
            let q = |v: [i32; 5]| v.map(Q12_20::from_bits);
            prop_assert_eq!(
                Q12_20::dot(&q(small), &q(b)).to_bits(),
                dot_round_reference(&small, &b, 20)
            );
            prop_assert_eq!(Q12_20::dot(&q(a), &q(b)).to_bits(), dot_round_reference(&a, &b, 20));
            let q8 = |v: [i32; 5]| v.map(Q8_24::from_bits);
            prop_assert_eq!(
                Q8_24::dot(&q8(small), &q8(b)).to_bits(),
                dot_round_reference(&small, &b, 24)
            );
        }

        #[test]
        fn mul_round_is_the_rounded_exact_product_on_random_bits(
            a in any::<i32>(),
            b in any::<i32>(),
            shift in 0u32..32,
        ) {
            // Also small operands (products near the rounding ties and within range).
            let b_small = b >> shift;
            for frac in FRACS {
                prop_assert_eq!(mul_round(a, b, frac), mul_round_reference(a, b, frac));
                prop_assert_eq!(mul_round(a, b_small, frac), mul_round_reference(a, b_small, frac));
                prop_assert_eq!(
                    mul_round(a >> shift, b_small, frac),
                    mul_round_reference(a >> shift, b_small, frac)
                );
            }
            prop_assert_eq!(
                (Q12_20::from_bits(a) * Q12_20::from_bits(b_small)).to_bits(),
                mul_round_reference(a, b_small, 20)
            );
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
