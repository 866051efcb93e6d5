//! Fixed-point evaluation of a [`Fis`] for cores without a floating-point unit.
//!
//! [`FixedFis::new`] converts the tables of an `f32` [`Fis`] (the same rule base, the same exact
//! centroid pieces, see the `centroid` module) into the `fixed` crate's Q formats; inference and
//! the centroid then run in integer arithmetic: 16 × 16 → 32-bit products only (one `MULS` on a
//! Cortex-M0), exact 32-bit sums and one division. [`FixedFis`] implements
//! [`FuzzySystem`], so [`FuzzyController`](super::FuzzyController) runs it unchanged
//! (`FuzzyController<TaskinFixed>`).
//!
//! Q formats (signal, range, format; `docs/fixed-point.md §Q formats and ranges`):
//! - every variable is first mapped onto `[−1, 1]` (`x' = (x − mid) / half` of its universe);
//! - normalised input, membership, clip level, piece parameter `s`, `s²`, `s³`: `[−1, 1]` in
//!   [`I2F14`] (resolution 2⁻¹⁴);
//! - membership edge slopes: `|slope| < 8` in [`I4F12`]; edge offsets and edge values in
//!   [`I6F26`];
//! - centroid coefficients: scaled by a common power of two `2⁻ᵏ` (it cancels in the ratio
//!   moment / area) to `[−1, 1)` in [`I1F15`];
//! - area and moment sums: [`I3F29`]; the true totals are below 2 in magnitude, so wrapping
//!   sums of the exact products are exact.
//!
//! Where it saturates: an edge value is clamped to `[−1, 1]` before it is rounded to a
//! membership; the normalised input is clamped to `[−1, 1]` (the universe clamp of the `f32`
//! engine); the centroid is clamped into the universe. Tables outside these ranges are
//! rejected by [`FixedFis::new`] ([`FixedRangeError`]), so nothing wraps at run time.
//!
//! Error bound: [`FixedFis::evaluate_with_bound`] returns with each output a bound of its
//! distance to the exact centroid, `half · (E_M + E_A) / Â` (`Â` the computed area, see the
//! method).

use core::fmt;

use fixed::types::{I1F15, I2F14, I3F29, I4F12, I6F26, I17F15};

use super::controller::FuzzySystem;
use super::fis::Fis;
use super::format::{Fixed, Float};
use super::membership::{Edges, Universe};
use super::select::{clamp, max, min};
use super::taskin::TASKIN_FIS;

/// Why a [`Fis`] has no fixed-point form.
///
/// ```
/// use twinrotor_core::fuzzy::{Fis, FixedFis, FixedRangeError, InputVar, OutputVar, Rule, Tri, Universe};
///
/// // A term a tenth of its universe wide: edge slope 10, beyond the I4F12 range (< 8).
/// let input = InputVar { universe: Universe::NORMALISED, terms: [Tri::new(-0.1, 0.0, 0.1)] };
/// let output = OutputVar { universe: Universe::NORMALISED, terms: [Tri::new(-1.0, 0.0, 1.0)] };
/// let fis = Fis::new([input], output, [Rule::new([0], 0)])?;
/// assert_eq!(FixedFis::new(&fis).unwrap_err(), FixedRangeError::SlopeOutOfRange);
/// # Ok::<(), twinrotor_core::fuzzy::FisError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum FixedRangeError {
    /// An input term's edge is steeper than the [`I4F12`] slope range (`|slope| < 8` on the
    /// normalised universe, i.e. a term narrower than a sixteenth of its universe).
    SlopeOutOfRange,
    /// A centroid coefficient is too large to scale into [`I1F15`] with `k ≤ 16`.
    CoefficientOutOfRange,
}

impl fmt::Display for FixedRangeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::SlopeOutOfRange => write!(f, "an input term is too steep for I4F12"),
            Self::CoefficientOutOfRange => write!(f, "a centroid coefficient is out of range"),
        }
    }
}

impl core::error::Error for FixedRangeError {}

/// `f64` to the bits of a fixed-point number with `frac` fractional bits, rounded to nearest.
const fn round_bits(v: f64, frac: u32) -> i64 {
    let scaled = v * (1u64 << frac) as f64;
    if scaled >= 0.0 {
        (scaled + 0.5) as i64
    } else {
        (scaled - 0.5) as i64
    }
}

const fn abs(v: f64) -> f64 {
    if v < 0.0 { -v } else { v }
}

const fn fmax(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// One edge of a membership function on the normalised input: `μ = slope · x + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Edge {
    slope: I4F12,
    offset: I6F26,
}

impl Edge {
    const ZERO: Self = Self {
        slope: I4F12::ZERO,
        offset: I6F26::ZERO,
    };

    /// The edge for `μ = slope · x + offset` (normalised units) and its rounding error bound for
    /// `|x| ≤ 1`; `None` if the slope is out of range.
    const fn new(slope: f64, offset: f64) -> Option<(Self, f64)> {
        let slope_bits = round_bits(slope, 12);
        let offset_bits = round_bits(offset, 26);
        if slope_bits < i16::MIN as i64 || slope_bits > i16::MAX as i64 {
            return None;
        }
        if offset_bits < i32::MIN as i64 || offset_bits > i32::MAX as i64 {
            return None;
        }
        let slope_q = slope_bits as f64 / (1u64 << 12) as f64;
        let offset_q = offset_bits as f64 / (1u64 << 26) as f64;
        // Input rounding (2⁻¹⁵ through the slope), slope and offset rounding, the final rounding
        // of the membership to I2F14 (2⁻¹⁵).
        let error = abs(slope_q) * UNIT_HALF_ULP
            + abs(slope - slope_q)
            + abs(offset - offset_q)
            + UNIT_HALF_ULP;
        Some((
            Self {
                slope: I4F12::from_bits(slope_bits as i16),
                offset: I6F26::from_bits(offset_bits as i32),
            },
            error,
        ))
    }

    #[inline(always)]
    fn at(self, x: I2F14) -> I6F26 {
        // |slope · x| < 8 and the offset is in range: the sum fits I6F26 for the terms accepted.
        self.slope.wide_mul(x).wrapping_add(self.offset)
    }
}

/// A membership function on the normalised input: `min(rising, falling)` or one of them.
#[derive(Clone, Copy, Debug, PartialEq)]
struct FixedTri {
    rising: Edge,
    falling: Edge,
    edges: Edges,
}

impl FixedTri {
    const ZERO: Self = Self {
        rising: Edge::ZERO,
        falling: Edge::ZERO,
        edges: Edges::Both,
    };

    /// The membership, rounded to I2F14 after the edge value is saturated to `[−1, 1]`
    /// (negative outside the triangle; the caller's max with 0 clamps that).
    #[inline(always)]
    fn unclamped(&self, x: I2F14) -> I2F14 {
        let edge = match self.edges {
            Edges::Both => min(self.rising.at(x), self.falling.at(x)),
            Edges::Rising => self.rising.at(x),
            Edges::Falling => self.falling.at(x),
        };
        let bits = clamp(edge.to_bits(), -(1 << 26), 1 << 26);
        I2F14::from_bits(((bits + (1 << 11)) >> 12) as i16)
    }
}

/// Half an ulp of [`I2F14`]: the rounding error of a value rounded to it.
const UNIT_HALF_ULP: f64 = 1.0 / (1u64 << 15) as f64;

/// `x ↦ (x − mid) / half`, and back.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Map {
    mid: f32,
    half: f32,
    inv_half: f32,
}

impl Map {
    const fn of(universe: &Universe) -> Self {
        let half = 0.5 * (universe.hi - universe.lo);
        Self {
            mid: universe.midpoint(),
            half,
            inv_half: 1.0 / half,
        }
    }

    /// A crisp input normalised, clamped to `[−1, 1]` (NaN read as the midpoint, as the
    /// `f32` engine reads it as 0 for a universe centred on 0) and rounded to I2F14. The
    /// conversion is integer bit manipulation (no floating-point comparison on the usual path).
    #[inline(always)]
    fn normalise(&self, x: f32) -> I2F14 {
        let x = (x - self.mid) * self.inv_half;
        match I2F14::checked_from_num(x) {
            Some(v) => clamp(v, I2F14::NEG_ONE, I2F14::ONE),
            // Out of the I2F14 range (|x| ≥ 2, ±∞) or NaN.
            None if x.is_nan() => I2F14::ZERO,
            None if x.is_sign_negative() => I2F14::NEG_ONE,
            None => I2F14::ONE,
        }
    }
}

/// One centroid piece in fixed point (see the `centroid` module: the same pieces, scaled).
#[derive(Clone, Copy, Debug, PartialEq)]
struct FixedPiece {
    j: u8,
    k: u8,
    t0: I2F14,
    width: I2F14,
    area: [I1F15; 2],
    moment: [I1F15; 3],
}

impl FixedPiece {
    const EMPTY: Self = Self {
        j: 0,
        k: 0,
        t0: I2F14::ZERO,
        width: I2F14::ZERO,
        area: [I1F15::ZERO; 2],
        moment: [I1F15::ZERO; 3],
    };
}

/// Capacity in pieces per output term (as the `f32` table's).
const PIECES_PER_TERM: usize = 8;

/// A [`Fis`] in fixed point: the same inputs, rules and exact centroid in the Q formats of the
/// module docs. Built from an `f32` system by the `const fn` [`FixedFis::new`]; evaluated with
/// integer arithmetic only between the normalisation of the inputs and the scaling of the
/// output.
///
/// ```
/// use twinrotor_core::fuzzy::{TASKIN_FIS, TASKIN_FIS_FIXED};
///
/// // Taskin's system at an ordinary point: within 10⁻⁴ of the `f32` engine, and within the
/// // bound the fixed-point system derives for this evaluation.
/// let x = [0.3, -0.2, 0.45];
/// let (u, bound) = TASKIN_FIS_FIXED.evaluate_with_bound(x);
/// assert!((u - TASKIN_FIS.evaluate(x)).abs() <= bound.min(1e-4));
/// // Inputs beyond the universe are clamped, NaN reads as the midpoint (0 here).
/// assert_eq!(TASKIN_FIS_FIXED.evaluate([7.0, f32::NAN, -1e30]), TASKIN_FIS_FIXED.evaluate([1.0, 0.0, -1.0]));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixedFis<
    const N_IN: usize,
    const N_TERMS: usize,
    const N_OUT: usize,
    const N_RULES: usize,
> {
    inputs: [Map; N_IN],
    terms: [[FixedTri; N_TERMS]; N_IN],
    antecedents: [[u8; N_IN]; N_RULES],
    rule_counts: [u8; N_OUT],
    pieces: [[FixedPiece; PIECES_PER_TERM]; N_OUT],
    len: usize,
    output: Map,
    output_universe: Universe,
    /// Bound of each clip level's error (normalised units), from the input terms.
    level_error: f64,
    /// `Σ_p max_s |dA_p/ds|`, `Σ_p max_s |dM_p/ds|` (scaled units).
    area_slope: f64,
    moment_slope: f64,
    /// Coefficient and `s`-power rounding contributions to the area and moment errors, plus
    /// the rounding of `t0` and the width (scaled units).
    area_rounding: f64,
    moment_rounding: f64,
    /// `s` error from rounding `t0` and the width.
    piece_error: f64,
}

impl<const N_IN: usize, const N_TERMS: usize, const N_OUT: usize, const N_RULES: usize>
    FixedFis<N_IN, N_TERMS, N_OUT, N_RULES>
{
    /// The fixed-point form of `fis`; [`FixedRangeError`] if a table does not fit its format.
    #[allow(
        clippy::indexing_slicing,
        reason = "table construction (a `const` item): every index is bounded by the loop over \
                  the array it indexes, or by the piece count of a table of that capacity"
    )]
    pub const fn new(fis: &Fis<N_IN, N_TERMS, N_OUT, N_RULES>) -> Result<Self, FixedRangeError> {
        let output_universe = fis.output.universe();
        let output = Map::of(&output_universe);
        let mut this = Self {
            inputs: [Map {
                mid: 0.0,
                half: 1.0,
                inv_half: 1.0,
            }; N_IN],
            terms: [[FixedTri::ZERO; N_TERMS]; N_IN],
            antecedents: fis.antecedents,
            rule_counts: fis.rule_counts,
            pieces: [[FixedPiece::EMPTY; PIECES_PER_TERM]; N_OUT],
            len: 0,
            output,
            output_universe,
            level_error: 0.0,
            area_slope: 0.0,
            moment_slope: 0.0,
            area_rounding: 0.0,
            moment_rounding: 0.0,
            piece_error: 0.0,
        };

        // Inputs: μ = rise (x − a) = rise·half·x' + rise (mid − a); μ = fall (c − x).
        let mut i = 0;
        while i < N_IN {
            let map = Map::of(&fis.universes[i]);
            this.inputs[i] = map;
            let (mid, half) = (map.mid as f64, map.half as f64);
            let mut t = 0;
            while t < N_TERMS {
                let tri = &fis.terms[i][t];
                let (rise, fall) = (tri.rise as f64, tri.fall as f64);
                let (Some((rising, e_rise)), Some((falling, e_fall))) = (
                    Edge::new(rise * half, rise * (mid - tri.a as f64)),
                    Edge::new(-fall * half, fall * (tri.c as f64 - mid)),
                ) else {
                    return Err(FixedRangeError::SlopeOutOfRange);
                };
                this.terms[i][t] = FixedTri {
                    rising,
                    falling,
                    edges: tri.edges,
                };
                this.level_error = fmax(this.level_error, fmax(e_rise, e_fall));
                t += 1;
            }
            i += 1;
        }

        // Output: A' = A / half, M' = (M − mid A) / half² in normalised units; one scale 2⁻ᵏ
        // for all coefficients brings them below 1.
        let pieces = fis.output.pieces();
        let len = fis.output.piece_count();
        let (mid, half) = (output.mid as f64, output.half as f64);
        let mut largest: f64 = 0.0;
        let mut p = 0;
        while p < len {
            let (area, moment) = normalised(&pieces[p], mid, half);
            largest = fmax(largest, fmax(abs(area[0]), abs(area[1])));
            largest = fmax(
                largest,
                fmax(abs(moment[0]), fmax(abs(moment[1]), abs(moment[2]))),
            );
            p += 1;
        }
        let mut scale = 1.0;
        let mut k = 0;
        while largest * scale >= 1.0 - UNIT_HALF_ULP {
            scale *= 0.5;
            k += 1;
            if k > 16 {
                return Err(FixedRangeError::CoefficientOutOfRange);
            }
        }
        let flat = this.pieces.as_flattened_mut();
        let mut p = 0;
        while p < len {
            let piece = &pieces[p];
            let (area, moment) = normalised(piece, mid, half);
            let t0 = round_bits(piece.t0 as f64, 14);
            let width = round_bits(piece.width as f64, 14);
            let w = piece.width as f64;
            let mut coef = [0i16; 5];
            let mut exact = [0.0; 5];
            let all = [area[0], area[1], moment[0], moment[1], moment[2]];
            let mut c = 0;
            while c < 5 {
                exact[c] = all[c] * scale;
                coef[c] = round_bits(exact[c], 15) as i16;
                c += 1;
            }
            let mut qv = [0.0; 5];
            let mut c = 0;
            while c < 5 {
                qv[c] = coef[c] as f64 / (1u64 << 15) as f64;
                c += 1;
            }
            this.area_slope += abs(qv[0]) + 2.0 * abs(qv[1]) * w;
            this.moment_slope += abs(qv[2]) + 2.0 * abs(qv[3]) * w + 3.0 * abs(qv[4]) * w * w;
            // Coefficient rounding over s ≤ w; s² rounded (2⁻¹⁵), s³ from it (2⁻¹⁴).
            this.area_rounding += abs(exact[0] - qv[0]) * w
                + abs(exact[1] - qv[1]) * w * w
                + abs(qv[1]) * UNIT_HALF_ULP;
            this.moment_rounding += abs(exact[2] - qv[2]) * w
                + abs(exact[3] - qv[3]) * w * w
                + abs(exact[4] - qv[4]) * w * w * w
                + abs(qv[3]) * UNIT_HALF_ULP
                + abs(qv[4]) * 2.0 * UNIT_HALF_ULP;
            let e_piece =
                abs(piece.t0 as f64 - t0 as f64 / 16384.0) + abs(w - width as f64 / 16384.0);
            this.piece_error = fmax(this.piece_error, e_piece);
            flat[p] = FixedPiece {
                j: piece.j,
                k: piece.k,
                t0: I2F14::from_bits(t0 as i16),
                width: I2F14::from_bits(width as i16),
                area: [I1F15::from_bits(coef[0]), I1F15::from_bits(coef[1])],
                moment: [
                    I1F15::from_bits(coef[2]),
                    I1F15::from_bits(coef[3]),
                    I1F15::from_bits(coef[4]),
                ],
            };
            p += 1;
        }
        this.len = len;
        Ok(this)
    }

    /// The crisp output for crisp `inputs` (each clamped into its universe, NaN read as its
    /// midpoint): fixed-point [`Fis::evaluate`].
    #[inline(always)]
    pub fn evaluate(&self, inputs: [f32; N_IN]) -> f32 {
        let (area, moment) = self.moments(inputs);
        self.centroid(area, moment)
    }

    /// [`evaluate`](Self::evaluate) and a bound of the output's distance to the exact centroid
    /// of the same system (and to the `f32` engine, whose own rounding is included as a level
    /// error of 2⁻²¹). For tests and analysis: the bound is computed in `f64`, which a core
    /// without an FPU does in software; the control path is [`evaluate`](Self::evaluate).
    ///
    /// The computed moments are `Â = A + δA`, `M̂ = M + δM` (normalised output units, scaled),
    /// so `q̂ − q = (δM − q δA) / Â` with `|q| ≤ 1`. `|δA| ≤ E_A = D_A δs + R_A` with `δs` the
    /// error of a piece parameter `s = clamp(h − t₀, 0, w)` (clip level error, which `min`/`max`
    /// do not grow, plus the rounding of `t₀` and `w`), `D_A = Σ_p max |dA_p/ds|` and `R_A` the
    /// coefficient and `s²` rounding; the same for the moment. The bound is `half · ((E_M +
    /// E_A) / (Â − E_A) + 3 · 2⁻¹⁶)` (the last term the division's, 3 · 2⁻¹⁶), or the universe width when
    /// `Â ≤ E_A`. It grows as the aggregated set
    /// shrinks: near the edge of the region where any rule fires, the exact centroid itself
    /// jumps (it is the midpoint when nothing fires).
    pub fn evaluate_with_bound(&self, inputs: [f32; N_IN]) -> (f32, f32) {
        let (area, moment) = self.moments(inputs);
        let u = self.centroid(area, moment);
        let ds = self.level_error + 1.0 / (1u64 << 21) as f64 + self.piece_error;
        let e_area = self.area_slope * ds + self.area_rounding;
        let e_moment = self.moment_slope * ds + self.moment_rounding;
        let area = area.to_num::<f64>();
        let width = (self.output_universe.hi - self.output_universe.lo) as f64;
        let bound = if area > e_area {
            self.output.half as f64 * ((e_moment + e_area) / (area - e_area) + DIVISION_ERROR)
        } else {
            width
        };
        (u, fmax(0.0, bound.min(width)) as f32)
    }

    /// The output universe.
    pub const fn output_universe(&self) -> Universe {
        self.output_universe
    }

    /// Inference (min/max as the `f32` engine) and the two moment sums.
    #[inline(always)]
    fn moments(&self, inputs: [f32; N_IN]) -> (I3F29, I3F29) {
        let mut normalised = [I2F14::ZERO; N_IN];
        for ((x, map), input) in normalised.iter_mut().zip(&self.inputs).zip(inputs) {
            *x = map.normalise(input);
        }
        self.moments_normalised(normalised)
    }

    /// [`moments`](Self::moments) of inputs already mapped onto `[−1, 1]`.
    #[inline(always)]
    fn moments_normalised(&self, inputs: [I2F14; N_IN]) -> (I3F29, I3F29) {
        let mut memberships = [[I2F14::ZERO; N_TERMS]; N_IN];
        for ((row, terms), x) in memberships.iter_mut().zip(&self.terms).zip(inputs) {
            for (membership, tri) in row.iter_mut().zip(terms) {
                *membership = tri.unclamped(x);
            }
        }
        let memberships = memberships.as_flattened();
        let mut levels = [I2F14::ZERO; N_OUT];
        let mut antecedents = self.antecedents.iter();
        for (level, &count) in levels.iter_mut().zip(&self.rule_counts) {
            for antecedent in antecedents.by_ref().take(usize::from(count)) {
                let mut terms = antecedent.iter().map(|&index| {
                    memberships
                        .get(usize::from(index))
                        .copied()
                        .unwrap_or(I2F14::ZERO)
                });
                let strength = terms
                    .next()
                    .map_or(I2F14::ONE, |first| terms.fold(first, min::<I2F14>));
                *level = max(*level, strength);
            }
        }

        let pieces = self.pieces.as_flattened().get(..self.len).unwrap_or(&[]);
        let (mut area, mut moment) = (I3F29::ZERO, I3F29::ZERO);
        for piece in pieces {
            let level = |i: u8| levels.get(usize::from(i)).copied().unwrap_or(I2F14::ZERO);
            let height = min(level(piece.j), level(piece.k));
            let s = if piece.t0 == I2F14::ZERO {
                min(height, piece.width)
            } else {
                clamp(height.wrapping_sub(piece.t0), I2F14::ZERO, piece.width)
            };
            let s2 = round_unit(s.wide_mul(s));
            let s3 = round_unit(s2.wide_mul(s));
            let [a0, a1] = piece.area;
            let [m0, m1, m2] = piece.moment;
            // Exact products; the totals are below 2 in magnitude, so wrapping sums are exact.
            area = area
                .wrapping_add(a0.wide_mul(s))
                .wrapping_add(a1.wide_mul(s2));
            moment = moment
                .wrapping_add(m0.wide_mul(s))
                .wrapping_add(m1.wide_mul(s2))
                .wrapping_add(m2.wide_mul(s3));
        }
        (area, moment)
    }

    /// `moment / area` clamped to `[−1, 1]`, mapped back to the output universe; its midpoint
    /// when the area is not positive (nothing fired).
    ///
    /// One 32-bit unsigned division (no 64-bit one, which costs hundreds of instructions on a
    /// Cortex-M0): the area and the moment's magnitude are shifted right, rounded, until the
    /// area has at most 16 bits (at least 15 when shifted), and `|moment| · 2¹⁵ / area`, rounded,
    /// gives the centroid's magnitude in Q15. The shifts cost at most 2⁻¹⁵ and the rounding
    /// 2⁻¹⁶: [`DIVISION_ERROR`]. Magnitudes keep the result odd-symmetric.
    #[inline(always)]
    fn centroid(&self, area: I3F29, moment: I3F29) -> f32 {
        if area.to_bits() <= 0 {
            return self.output.mid;
        }
        let q = self.centroid_normalised(area, moment);
        let u = self.output.half * q.to_num::<f32>();
        // `0 + u` is not folded away (it would turn −0 into +0): skip it for a universe centred
        // on 0, one soft-float addition less on a core without an FPU.
        if self.output.mid == 0.0 {
            u
        } else {
            self.output.mid + u
        }
    }

    /// The centroid on the normalised output universe `[−1, 1]` in Q15 (0, the midpoint, when
    /// nothing fired); see [`centroid`](Self::centroid).
    #[inline(always)]
    fn centroid_normalised(&self, area: I3F29, moment: I3F29) -> I1F15Wide {
        let area = area.to_bits();
        if area <= 0 {
            return I1F15Wide::ZERO;
        }
        let area = area.unsigned_abs();
        let shift = (u32::BITS - area.leading_zeros()).saturating_sub(16);
        let round = (1u32 << shift) >> 1;
        // Both below 2³¹, so adding `round` does not overflow; the divisor is at most 2¹⁶.
        let divisor = (area + round) >> shift;
        let negative = moment.is_negative();
        // The clamp into the universe before the division, `|q| ≤ 1`: the dividend stays
        // below 2³¹ + 2¹⁵.
        let magnitude = min((moment.to_bits().unsigned_abs() + round) >> shift, divisor);
        let q = ((magnitude << 15) + (divisor >> 1)) / divisor;
        let q = I1F15Wide::from_bits(q as i32);
        if negative { -q } else { q }
    }
}

/// The centroid in Q15 with headroom for ±1 (I17F15).
type I1F15Wide = I17F15;

/// Bound of the error of the division in [`FixedFis::centroid`] (normalised output units).
const DIVISION_ERROR: f64 = 3.0 / (1u64 << 16) as f64;

/// A product of two I2F14 values (I4F28) rounded to I2F14; both factors in `[0, 1]`.
#[inline(always)]
fn round_unit(product: fixed::types::I4F28) -> I2F14 {
    I2F14::from_bits(((product.to_bits() + (1 << 13)) >> 14) as i16)
}

/// A piece's area and moment coefficients in normalised output units.
const fn normalised(piece: &super::centroid::Piece, mid: f64, half: f64) -> ([f64; 2], [f64; 3]) {
    let a = [piece.area[0] as f64, piece.area[1] as f64];
    let m = [
        piece.moment[0] as f64,
        piece.moment[1] as f64,
        piece.moment[2] as f64,
    ];
    (
        [a[0] / half, a[1] / half],
        [
            (m[0] - mid * a[0]) / (half * half),
            (m[1] - mid * a[1]) / (half * half),
            m[2] / (half * half),
        ],
    )
}

/// Taskin's system [`TASKIN_FIS`] in fixed point.
#[allow(
    clippy::panic,
    reason = "evaluated at compile time: a table out of range is a build error, never a run-time panic"
)]
pub const TASKIN_FIS_FIXED: FixedFis<3, 3, 5, 13> = match FixedFis::new(&TASKIN_FIS) {
    Ok(fis) => fis,
    Err(_) => panic!("Taskin's fuzzy system does not fit the fixed-point formats"),
};

/// [`TASKIN_FIS_FIXED`] as a zero-sized type (the tables fold into the code, as for
/// [`Taskin`](super::Taskin)).
///
/// ```
/// use twinrotor_core::fuzzy::{FuzzySystem, Taskin, TaskinFixed};
///
/// // Integer tables, Taskin's centroid to within 1e-3 of the f32 system (output universe [−1, 1]).
/// for x in [[0.3, -0.2, 0.5], [1.0; 3], [-0.7, 0.1, 0.0], [0.05, 0.9, -0.4]] {
///     assert!((TaskinFixed.evaluate(x) - Taskin.evaluate(x)).abs() < 1e-3);
/// }
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TaskinFixed;

/// Taskin's universes are `[−1, 1]`, so the controller's normalised inputs and `u_N` are the
/// system's own normalised variables (no mapping in [`TaskinFixed`]'s fixed-point path).
const _: () = {
    const fn unit(u: Universe) -> bool {
        u.lo == -1.0 && u.hi == 1.0
    }
    let [a, b, c] = TASKIN_FIS.universes;
    assert!(unit(a) && unit(b) && unit(c) && unit(TASKIN_FIS.output_universe()));
};

impl FuzzySystem for TaskinFixed {
    type Format = Fixed;

    #[inline]
    fn evaluate(&self, inputs: [f32; 3]) -> f32 {
        TASKIN_FIS_FIXED.evaluate(inputs)
    }

    #[inline]
    fn evaluate_pair(&self, inputs: [[I2F14; 3]; 2]) -> [I17F15; 2] {
        inputs.map(|x| {
            let (area, moment) = TASKIN_FIS_FIXED.moments_normalised(x);
            TASKIN_FIS_FIXED.centroid_normalised(area, moment)
        })
    }
}

impl<const N_TERMS: usize, const N_OUT: usize, const N_RULES: usize> FuzzySystem
    for FixedFis<3, N_TERMS, N_OUT, N_RULES>
{
    type Format = Float;

    #[inline]
    fn evaluate(&self, inputs: [f32; 3]) -> f32 {
        FixedFis::evaluate(self, inputs)
    }
}
