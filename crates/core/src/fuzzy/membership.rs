//! Triangular membership functions and universes of discourse (data, no behaviour beyond
//! evaluation).

use super::select::{clamp, min};

/// A triangular membership function `tri(a, b, c)`: 0 at and outside `a` and `c`, rising
/// linearly to 1 at the peak `b`, falling linearly back to 0.
///
/// A [`Fis`](super::Fis) only accepts finite points with `a < b < c` (checked when it is
/// built); [`Tri::new`] itself does not check, so that tables can be written as `const` data.
///
/// ```
/// use twinrotor_core::fuzzy::Tri;
///
/// let z = Tri::new(-1.0, 0.0, 1.0);
/// assert_eq!(z.membership(0.0), 1.0); // the peak
/// assert_eq!(z.membership(0.25), 0.75); // on the falling edge
/// assert_eq!(z.membership(-2.0), 0.0); // outside the feet
/// assert!(!Tri::new(0.0, 0.0, 1.0).is_valid()); // a Fis wants a < b < c
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Tri {
    /// Left foot.
    pub a: f32,
    /// Peak (membership 1).
    pub b: f32,
    /// Right foot.
    pub c: f32,
}

impl Tri {
    /// `tri(a, b, c)`.
    pub const fn new(a: f32, b: f32, c: f32) -> Self {
        Self { a, b, c }
    }

    /// Finite and strictly ordered, `a < b < c`.
    pub const fn is_valid(&self) -> bool {
        self.a.is_finite()
            && self.b.is_finite()
            && self.c.is_finite()
            && self.a < self.b
            && self.b < self.c
    }

    /// Membership of `x`, in `[0, 1]` (straightforward form; the engine uses a precomputed one).
    pub fn membership(&self, x: f32) -> f32 {
        let rising = (x - self.a) / (self.b - self.a);
        let falling = (self.c - x) / (self.c - self.b);
        rising.min(falling).max(0.0)
    }
}

/// A closed interval `[lo, hi]` of a variable (its universe of discourse).
///
/// ```
/// use twinrotor_core::fuzzy::Universe;
///
/// let u = Universe::new(-2.0, 6.0);
/// assert_eq!((u.midpoint(), u.clamp(10.0), u.clamp(f32::NAN)), (2.0, 6.0, 0.0));
/// assert!(Universe::NORMALISED.is_valid() && !Universe::new(1.0, 1.0).is_valid());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Universe {
    /// Lower end.
    pub lo: f32,
    /// Upper end.
    pub hi: f32,
}

impl Universe {
    /// The normalised universe `[-1, 1]` of Taskin 2014 (Section 3: "Input and output membership
    /// functions are set on the [−1, 1] closed interval").
    pub const NORMALISED: Self = Self::new(-1.0, 1.0);

    /// `[lo, hi]`.
    pub const fn new(lo: f32, hi: f32) -> Self {
        Self { lo, hi }
    }

    /// Finite with `lo < hi`.
    pub const fn is_valid(&self) -> bool {
        self.lo.is_finite() && self.hi.is_finite() && self.lo < self.hi
    }

    /// The midpoint `(lo + hi) / 2`.
    pub const fn midpoint(&self) -> f32 {
        0.5 * (self.lo + self.hi)
    }

    /// `x` clamped into the universe; NaN is read as 0 (then clamped).
    #[inline]
    pub fn clamp(&self, x: f32) -> f32 {
        let x = if x.is_nan() { 0.0 } else { x };
        clamp(x, self.lo, self.hi)
    }
}

/// [`Tri`] prepared for cheap evaluation on its input's universe: `min((x − a)/(b − a),
/// (c − x)/(c − b))` with the divisions replaced by precomputed reciprocals (4 flops and one
/// select per term), or only the edge that can bind when the peak lies at or beyond an end of
/// the universe (every input is clamped into it first): 2 flops, no select.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct FastTri {
    pub(super) a: f32,
    pub(super) c: f32,
    pub(super) rise: f32,
    pub(super) fall: f32,
    pub(super) edges: Edges,
}

/// Which edges of a [`FastTri`] can be the smaller one inside the universe.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Edges {
    Both,
    /// The peak is at or beyond the upper end: every `x` of the universe is on the rising edge.
    Rising,
    /// The peak is at or below the lower end: every `x` is on the falling edge.
    Falling,
}

impl FastTri {
    /// A zero-width placeholder for array initialisation (membership 0 everywhere).
    pub(super) const ZERO: Self = Self {
        a: 0.0,
        c: 0.0,
        rise: 0.0,
        fall: 0.0,
        edges: Edges::Both,
    };

    /// Precompute `tri` for inputs clamped into `universe`; `None` unless [`Tri::is_valid`].
    pub(super) const fn new(tri: &Tri, universe: &Universe) -> Option<Self> {
        if !tri.is_valid() {
            return None;
        }
        let edges = if tri.b >= universe.hi {
            Edges::Rising
        } else if tri.b <= universe.lo {
            Edges::Falling
        } else {
            Edges::Both
        };
        Some(Self {
            a: tri.a,
            c: tri.c,
            rise: 1.0 / (tri.b - tri.a),
            fall: 1.0 / (tri.c - tri.b),
            edges,
        })
    }

    /// `min(rising edge, falling edge)` at a finite `x` inside the universe: the membership
    /// where it is positive, negative outside `(a, c)`. The caller clamps at 0 (inference does
    /// so for free: clip levels start at 0 and only rise). At the peak the value may differ
    /// from 1 by an ulp: harmless, clip levels above 1 act as 1 in the defuzzifier.
    #[inline(always)]
    pub(super) fn unclamped(&self, x: f32) -> f32 {
        let rising = || (x - self.a) * self.rise;
        let falling = || (self.c - x) * self.fall;
        // Finite `x` and finite parameters: no NaN reaches the select.
        match self.edges {
            Edges::Both => min(rising(), falling()),
            Edges::Rising => rising(),
            Edges::Falling => falling(),
        }
    }
}
