//! Exact centroid defuzzification of a max–min aggregated set of clipped triangles.
//!
//! The aggregated set is `F(u) = max_k min(h_k, μ_k(u))` on the output universe `[lo, hi]`
//! (`h_k` = clip level of output term `k`). Its centroid `∫u F / ∫F` is computed in closed
//! form, with no sampled universe and no per-call sorting of breakpoints:
//!
//! 1. **Inclusion–exclusion.** If at most two terms overlap at any point of the universe
//!    (checked when the table is built), then pointwise
//!    `max_k g_k = Σ_k g_k − Σ_{j<k} min(g_j, g_k)` with `g_k = min(h_k, μ_k)`, because every
//!    triple (and higher) minimum is 0. So both moments are sums over single terms and over
//!    pairs of terms.
//! 2. **Layer cake.** Each single or pair `G = min(H, μ_j, μ_k)` (`j = k` for a single term,
//!    `H = min(h_j, h_k)`) is integrated by levels: `∫G = ∫₀^H |S(t)| dt` and
//!    `∫u G = ∫₀^H ∫_{S(t)} u du dt`, with the level set
//!    `S(t) = {u ∈ [lo, hi] : μ_j(u) > t, μ_k(u) > t} = [max(lo, rise_j(t), rise_k(t)),
//!    min(hi, fall_j(t), fall_k(t))]`, whose ends are max/min of lines in `t` that depend only
//!    on the (fixed) terms. So `|S(t)|` and `∫_{S(t)} u du` are piecewise polynomials in `t`
//!    (degree 1 and 2) with breakpoints known when the table is built.
//! 3. **Precomputation.** Each polynomial piece on `[t₀, t₀ + w]` is stored in Horner form in
//!    `s = t − t₀`; at run time a piece costs `s = clamp(H − t₀, 0, w)` and two short Horner
//!    evaluations. Taskin's output set gives 9 pieces (5 terms + 4 neighbour pairs).
//!
//! The construction holds for any finite triangles `a < b < c` (any slopes, peaks or feet
//! outside the universe, gaps between terms) under the single restriction "no three terms
//! overlap inside the universe", which [`CentroidTable::new`] checks.

use super::FisError;
use super::const_slice::{get, get_mut};
use super::membership::{Tri, Universe};
use super::select::{clamp, min};

/// Capacity in pieces per output term. A single term has at most 3 pieces (one breakpoint of
/// each level-set end plus the emptying point), an overlapping pair at most 5, and with no
/// triple overlaps at most `O − 1` pairs overlap, so `3 O + 5 (O − 1) < 8 O` always fits.
const PIECES_PER_TERM: usize = 8;

/// One polynomial piece of a layer's moments, in `s = clamp(H − t0, 0, width)`:
/// `∫G += s (area[0] + s area[1])`, `∫u G += s (moment[0] + s (moment[1] + s moment[2]))`.
/// Pair pieces carry the inclusion–exclusion sign in their coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Piece {
    /// The layer is clipped at `min(h[j], h[k])`.
    pub(super) j: u8,
    pub(super) k: u8,
    pub(super) t0: f32,
    pub(super) width: f32,
    pub(super) area: [f32; 2],
    pub(super) moment: [f32; 3],
}

impl Piece {
    const EMPTY: Self = Self {
        j: 0,
        k: 0,
        t0: 0.0,
        width: 0.0,
        area: [0.0; 2],
        moment: [0.0; 3],
    };
}

/// A line `x(t) = p + q t` in the (level `t`, position `x`) plane: one end of a level set.
#[derive(Clone, Copy)]
struct Line {
    p: f64,
    q: f64,
}

impl Line {
    const fn at(self, t: f64) -> f64 {
        self.p + self.q * t
    }

    /// The left end of the level set `{μ > t}` of `tri`: `a + t (b − a)`.
    const fn rising(tri: &Tri) -> Self {
        Self {
            p: tri.a as f64,
            q: tri.b as f64 - tri.a as f64,
        }
    }

    /// The right end: `c − t (c − b)`.
    const fn falling(tri: &Tri) -> Self {
        Self {
            p: tri.c as f64,
            q: tri.b as f64 - tri.c as f64,
        }
    }

    const fn constant(x: f32) -> Self {
        Self {
            p: x as f64,
            q: 0.0,
        }
    }
}

/// The level set of one layer: `[max of LEFT lines, min of RIGHT lines]`.
#[derive(Clone, Copy)]
struct Layer {
    j: u8,
    k: u8,
    /// +1 for a single term, −1 for a pair (inclusion–exclusion).
    sign: f64,
    left: [Line; 3],
    right: [Line; 3],
}

impl Layer {
    const fn left_at(&self, t: f64) -> (usize, f64) {
        let [l0, l1, l2] = self.left;
        let (mut index, mut x) = (0, l0.at(t));
        if l1.at(t) > x {
            (index, x) = (1, l1.at(t));
        }
        if l2.at(t) > x {
            (index, x) = (2, l2.at(t));
        }
        (index, x)
    }

    const fn right_at(&self, t: f64) -> (usize, f64) {
        let [r0, r1, r2] = self.right;
        let (mut index, mut x) = (0, r0.at(t));
        if r1.at(t) < x {
            (index, x) = (1, r1.at(t));
        }
        if r2.at(t) < x {
            (index, x) = (2, r2.at(t));
        }
        (index, x)
    }

    /// The smallest crossing of any two of the six lines in `(after, 1)`, else 1. Between two
    /// consecutive such points every level-set end follows one line.
    const fn next_breakpoint(&self, after: f64) -> f64 {
        let [l0, l1, l2] = self.left;
        let [r0, r1, r2] = self.right;
        let lines = [l0, l1, l2, r0, r1, r2];
        let mut next = 1.0;
        let mut i = 0;
        while i < lines.len() {
            let mut j = i + 1;
            while j < lines.len() {
                if let (Some(a), Some(b)) = (get(&lines, i), get(&lines, j))
                    && a.q != b.q
                {
                    let t = (b.p - a.p) / (a.q - b.q);
                    if t > after && t < next {
                        next = t;
                    }
                }
                j += 1;
            }
            i += 1;
        }
        next
    }
}

/// The precomputed exact centroid of an output variable with `O` triangular terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct CentroidTable<const O: usize> {
    pieces: [[Piece; PIECES_PER_TERM]; O],
    len: usize,
    universe: Universe,
}

impl<const O: usize> CentroidTable<O> {
    /// Precompute the pieces for `terms` on `universe`.
    ///
    /// Errors: [`FisError::InvalidUniverse`], [`FisError::InvalidOutputTerm`],
    /// [`FisError::TooLarge`] (more than 255 terms), [`FisError::TripleOverlap`].
    pub(super) const fn new(universe: Universe, terms: &[Tri; O]) -> Result<Self, FisError> {
        if !universe.is_valid() {
            return Err(FisError::InvalidUniverse);
        }
        if O > u8::MAX as usize {
            return Err(FisError::TooLarge);
        }
        let mut j = 0;
        while j < O {
            match get(terms, j) {
                Some(tri) if tri.is_valid() => {}
                _ => return Err(FisError::InvalidOutputTerm { term: j }),
            }
            j += 1;
        }
        if let Some(triple) = first_triple_overlap(universe, terms) {
            return Err(FisError::TripleOverlap { terms: triple });
        }

        let mut table = Self {
            pieces: [[Piece::EMPTY; PIECES_PER_TERM]; O],
            len: 0,
            universe,
        };
        let mut j = 0;
        while j < O {
            let mut k = j;
            while k < O {
                if let (Some(tj), Some(tk)) = (get(terms, j), get(terms, k)) {
                    let layer = Layer {
                        j: j as u8,
                        k: k as u8,
                        sign: if j == k { 1.0 } else { -1.0 },
                        left: [
                            Line::constant(universe.lo),
                            Line::rising(tj),
                            Line::rising(tk),
                        ],
                        right: [
                            Line::constant(universe.hi),
                            Line::falling(tj),
                            Line::falling(tk),
                        ],
                    };
                    if let Err(e) = table.add_layer(&layer) {
                        return Err(e);
                    }
                }
                k += 1;
            }
            j += 1;
        }
        Ok(table)
    }

    /// Split `t ∈ [0, 1]` at the layer's breakpoints and store one piece per maximal interval on
    /// which the level set is non-empty and both of its ends follow the same line.
    const fn add_layer(&mut self, layer: &Layer) -> Result<(), FisError> {
        // The piece being grown: (start, left line, right line).
        let mut open: Option<(f64, usize, usize)> = None;
        let mut t0 = 0.0;
        while t0 < 1.0 {
            let t1 = layer.next_breakpoint(t0);
            // Crossings that coincide up to rounding leave slivers: skip them, do not split.
            if t1 - t0 < 1e-12 {
                t0 = t1;
                continue;
            }
            let mid = 0.5 * (t0 + t1);
            let (li, left) = layer.left_at(mid);
            let (ri, right) = layer.right_at(mid);
            let current = if right > left { Some((li, ri)) } else { None };
            match (open, current) {
                (Some((_, ol, or)), Some((l, r))) if ol == l && or == r => {}
                _ => {
                    if let Some((start, ol, or)) = open
                        && let Err(e) = self.push(layer, start, t0, ol, or)
                    {
                        return Err(e);
                    }
                    open = match current {
                        Some((l, r)) => Some((t0, l, r)),
                        None => None,
                    };
                }
            }
            t0 = t1;
        }
        if let Some((start, ol, or)) = open {
            return self.push(layer, start, 1.0, ol, or);
        }
        Ok(())
    }

    /// Store the piece on `[start, end]` whose ends follow `layer.left[li]`, `layer.right[ri]`.
    const fn push(
        &mut self,
        layer: &Layer,
        start: f64,
        end: f64,
        li: usize,
        ri: usize,
    ) -> Result<(), FisError> {
        let (Some(left), Some(right)) = (get(&layer.left, li), get(&layer.right, ri)) else {
            return Err(FisError::TooLarge);
        };
        let (l0, r0) = (left.at(start), right.at(start));
        let (ql, qr) = (left.q, right.q);
        let sign = layer.sign;
        // |S| = (r0 − l0) + (qr − ql) s;  ∫_S u du = (r0² − l0²)/2 + (r0 qr − l0 ql) s
        // + (qr² − ql²)/2 s²; integrate each from 0 to s.
        let piece = Piece {
            j: layer.j,
            k: layer.k,
            t0: start as f32,
            width: (end - start) as f32,
            area: [(sign * (r0 - l0)) as f32, (sign * (qr - ql) / 2.0) as f32],
            moment: [
                (sign * (r0 * r0 - l0 * l0) / 2.0) as f32,
                (sign * (r0 * qr - l0 * ql) / 2.0) as f32,
                (sign * (qr * qr - ql * ql) / 6.0) as f32,
            ],
        };
        match get_mut(self.pieces.as_flattened_mut(), self.len) {
            Some(slot) => {
                *slot = piece;
                self.len += 1;
                Ok(())
            }
            None => Err(FisError::TooLarge),
        }
    }

    /// The number of stored pieces (the per-call cost is proportional to it).
    pub(super) const fn piece_count(&self) -> usize {
        self.len
    }

    /// The stored pieces (the first [`piece_count`](Self::piece_count) entries are in use).
    pub(super) const fn pieces(&self) -> &[Piece] {
        self.pieces.as_flattened()
    }

    /// The output universe.
    pub(super) const fn universe(&self) -> Universe {
        self.universe
    }

    /// Centroid of `max_k min(levels[k], μ_k)` over the universe, for levels that are not NaN
    /// and not negative (levels above 1 act as 1). If the aggregated set has zero area (no rule
    /// fired), the result is the universe midpoint (as MATLAB's `evalfis` does).
    #[inline(always)]
    pub(super) fn centroid(&self, levels: &[f32; O]) -> f32 {
        let pieces = self.pieces.as_flattened().get(..self.len).unwrap_or(&[]);
        let (mut area, mut moment) = (0.0f32, 0.0f32);
        for piece in pieces {
            let level = |i: u8| levels.get(usize::from(i)).copied().unwrap_or(0.0);
            let height = min(level(piece.j), level(piece.k));
            // Levels are not negative, so a piece that starts at level 0 (every piece of
            // Taskin's output) needs no lower clamp: one select less per piece.
            let s = if piece.t0 == 0.0 {
                min(height, piece.width)
            } else {
                clamp(height - piece.t0, 0.0, piece.width)
            };
            let [a0, a1] = piece.area;
            let [m0, m1, m2] = piece.moment;
            area += s * (a0 + s * a1);
            moment += s * (m0 + s * (m1 + s * m2));
        }
        if area > 0.0 {
            // Inside the universe up to rounding; the clamp also catches an overflow to ±∞.
            clamp(moment / area, self.universe.lo, self.universe.hi)
        } else {
            self.universe.midpoint()
        }
    }
}

/// The first triple of terms whose supports `(a, c)` share an interval inside the universe.
const fn first_triple_overlap<const O: usize>(
    universe: Universe,
    terms: &[Tri; O],
) -> Option<[usize; 3]> {
    let mut i = 0;
    while i < O {
        let mut j = i + 1;
        while j < O {
            let mut k = j + 1;
            while k < O {
                if let (Some(a), Some(b), Some(c)) = (get(terms, i), get(terms, j), get(terms, k)) {
                    let lo = universe.lo.max(a.a).max(b.a).max(c.a);
                    let hi = universe.hi.min(a.c).min(b.c).min(c.c);
                    if lo < hi {
                        return Some([i, j, k]);
                    }
                }
                k += 1;
            }
            j += 1;
        }
        i += 1;
    }
    None
}
