//! A small Mamdani fuzzy inference system: triangular terms, min/max inference, exact centroid.

use core::fmt;

use super::centroid::CentroidTable;
use super::const_slice::{get, get_mut};
use super::membership::{FastTri, Tri, Universe};
use super::select::{max, min};

/// An input variable: its universe (inputs are clamped to it) and its `T` terms.
///
/// ```
/// use twinrotor_core::fuzzy::{TASKIN_FIS, TASKIN_INPUT, input_term};
///
/// // Inputs beyond the universe are clamped into it: λ_N = 5 reads as 1, fully "positive".
/// assert_eq!(TASKIN_INPUT.universe.clamp(5.0), 1.0);
/// assert_eq!(TASKIN_INPUT.terms[usize::from(input_term::P)].membership(1.0), 1.0);
/// assert_eq!(TASKIN_FIS.evaluate([5.0, 5.0, 5.0]), TASKIN_FIS.evaluate([1.0; 3]));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputVar<const T: usize> {
    /// Inputs outside it are clamped into it; NaN is read as 0.
    pub universe: Universe,
    /// Linguistic terms; a [`Rule`] names them by index.
    pub terms: [Tri; T],
}

/// The output variable: the universe the centroid is taken over and its `O` terms.
///
/// ```
/// use twinrotor_core::fuzzy::{TASKIN_FIS, TASKIN_OUTPUT, output_term};
///
/// // All inputs "positive" fire only "→ NB", fully. NB peaks at the universe's lower end, which
/// // cuts it: the centroid of what is left, a right triangle on [−1, −0.5], is −1 + 0.5/3 = −5/6.
/// let nb = TASKIN_OUTPUT.terms[usize::from(output_term::NB)];
/// assert_eq!((nb.b, nb.c, TASKIN_OUTPUT.universe.lo), (-1.0, -0.5, -1.0));
/// assert!((TASKIN_FIS.evaluate([1.0; 3]) + 5.0 / 6.0).abs() < 1e-6);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputVar<const O: usize> {
    /// Defuzzification range; parts of terms outside it are ignored.
    pub universe: Universe,
    /// Linguistic terms. No three may overlap inside the universe (see [`FisError::TripleOverlap`]).
    pub terms: [Tri; O],
}

/// `IF x₁ is X₁ and … and x_n is X_n THEN u is U` (Taskin 2014, Eq. 3), by term indices.
///
/// ```
/// use twinrotor_core::fuzzy::{Rule, TASKIN_FIS, TASKIN_RULES, input_term as x, output_term as u};
///
/// // Table 2's first row, and the table's symmetry: negated inputs give the negated output.
/// assert_eq!(TASKIN_RULES[0], Rule::new([x::P, x::P, x::P], u::NB));
/// let (a, b) = (TASKIN_FIS.evaluate([0.3, -0.2, 0.5]), TASKIN_FIS.evaluate([-0.3, 0.2, -0.5]));
/// assert!(a != 0.0 && (a + b).abs() < 1e-6);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rule<const N: usize> {
    /// Index of the input term per input (into [`InputVar::terms`]).
    pub antecedent: [u8; N],
    /// Index of the output term (into [`OutputVar::terms`]).
    pub consequent: u8,
}

impl<const N: usize> Rule<N> {
    /// A rule from term indices.
    pub const fn new(antecedent: [u8; N], consequent: u8) -> Self {
        Self {
            antecedent,
            consequent,
        }
    }
}

/// Why a fuzzy system was rejected by [`Fis::new`].
///
/// ```
/// use twinrotor_core::fuzzy::{Fis, FisError, InputVar, OutputVar, Rule, Tri, Universe};
///
/// let input = InputVar {
///     universe: Universe::NORMALISED,
///     terms: [Tri::new(-3.0, -1.0, 1.0), Tri::new(-1.0, 1.0, 3.0)],
/// };
/// let output = OutputVar { universe: Universe::NORMALISED, terms: [Tri::new(-2.0, -1.0, 0.0)] };
/// // Rule 1 concludes output term 1 of a one-term output.
/// let err = Fis::new([input], output, [Rule::new([0], 0), Rule::new([1], 1)]).unwrap_err();
/// assert_eq!(err, FisError::RuleOutOfRange { rule: 1 });
/// assert_eq!(err.to_string(), "rule 1 names a missing term");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum FisError {
    /// A universe is not finite with `lo < hi`.
    InvalidUniverse,
    /// An input term is not a finite triangle with `a < b < c`.
    InvalidInputTerm {
        /// Input index.
        input: usize,
        /// Term index.
        term: usize,
    },
    /// An output term is not a finite triangle with `a < b < c`.
    InvalidOutputTerm {
        /// Term index.
        term: usize,
    },
    /// A rule names a term that does not exist.
    RuleOutOfRange {
        /// Rule index.
        rule: usize,
    },
    /// Three output terms overlap somewhere inside the output universe; the exact centroid
    /// ([`Fis::defuzzify`]) supports at most two overlapping terms at any point.
    TripleOverlap {
        /// The term indices.
        terms: [usize; 3],
    },
    /// More than 255 output terms or rules, or more than 256 input terms in total (indices are
    /// stored as `u8`).
    TooLarge,
}

impl fmt::Display for FisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidUniverse => write!(f, "a universe is not finite with lo < hi"),
            Self::InvalidInputTerm { input, term } => {
                write!(f, "input {input} term {term} is not a triangle a < b < c")
            }
            Self::InvalidOutputTerm { term } => {
                write!(f, "output term {term} is not a triangle a < b < c")
            }
            Self::RuleOutOfRange { rule } => write!(f, "rule {rule} names a missing term"),
            Self::TripleOverlap { terms: [i, j, k] } => write!(
                f,
                "output terms {i}, {j}, {k} overlap (at most two may overlap)"
            ),
            Self::TooLarge => write!(f, "too many terms or rules (indices are u8)"),
        }
    }
}

impl core::error::Error for FisError {}

/// A Mamdani fuzzy inference system with `N_IN` inputs of `N_TERMS` triangular terms each, an
/// output of `N_OUT` triangular terms and `N_RULES` rules.
///
/// Inference: AND = min, implication = min (clip), aggregation = max, centroid
/// defuzzification computed exactly (closed form, see [`Fis::defuzzify`]). All sizes are
/// const generics and the system is plain data: no heap, and [`Fis::new`] is a `const fn`, so
/// a rule base can be a `const` item (e.g. [`TASKIN_FIS`](super::TASKIN_FIS)).
///
/// Cost per [`Fis::evaluate`]: `N_IN · N_TERMS` triangle evaluations, `N_RULES · N_IN` minima,
/// and a fixed number of polynomial pieces ([`Fis::piece_count`]) for the centroid;
/// independent of the input values. The evaluation functions are `#[inline(always)]` so that
/// a system the compiler sees as a constant (a `const`/`static` reached without an opaque
/// pointer, as [`Taskin`](super::Taskin) does) is folded into straight-line code, less than
/// half the instructions of the same system behind a `&Fis` (`docs/toolchain.md`
/// §Instruction counts).
///
/// ```
/// use twinrotor_core::fuzzy::{Fis, FisError, InputVar, OutputVar, Rule, Tri, Universe};
///
/// // A system of one's own (Taskin's is `TASKIN_FIS`, see `Fis::evaluate`): one input with
/// // terms N, P and two rules "N → NEG", "P → POS".
/// let input = InputVar {
///     universe: Universe::NORMALISED,
///     terms: [Tri::new(-3.0, -1.0, 1.0), Tri::new(-1.0, 1.0, 3.0)],
/// };
/// let output = OutputVar {
///     universe: Universe::NORMALISED,
///     terms: [Tri::new(-2.0, -1.0, 0.0), Tri::new(0.0, 1.0, 2.0)],
/// };
/// let fis = Fis::new([input], output, [Rule::new([0], 0), Rule::new([1], 1)])?;
/// // x = 1: only POS fires, fully; inside [−1, 1] it is the ramp u on [0, 1], centroid 2/3.
/// assert!((fis.evaluate([1.0]) - 2.0 / 3.0).abs() < 1e-6);
/// // x = 0: both rules at ½, a symmetric set, centroid 0.
/// assert!(fis.evaluate([0.0]).abs() < 1e-6);
/// # Ok::<(), FisError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fis<const N_IN: usize, const N_TERMS: usize, const N_OUT: usize, const N_RULES: usize> {
    pub(super) universes: [Universe; N_IN],
    pub(super) terms: [[FastTri; N_TERMS]; N_IN],
    /// Rule antecedents as indices into the flattened `[input][term]` memberships, sorted by
    /// consequent: the first `rule_counts[0]` rules conclude output term 0, and so on.
    pub(super) antecedents: [[u8; N_IN]; N_RULES],
    pub(super) rule_counts: [u8; N_OUT],
    pub(super) output: CentroidTable<N_OUT>,
}

impl<const N_IN: usize, const N_TERMS: usize, const N_OUT: usize, const N_RULES: usize>
    Fis<N_IN, N_TERMS, N_OUT, N_RULES>
{
    /// Validate and precompute a fuzzy system. See [`FisError`] for what is rejected.
    pub const fn new(
        inputs: [InputVar<N_TERMS>; N_IN],
        output: OutputVar<N_OUT>,
        rules: [Rule<N_IN>; N_RULES],
    ) -> Result<Self, FisError> {
        if N_IN * N_TERMS > u8::MAX as usize + 1 || N_RULES > u8::MAX as usize {
            return Err(FisError::TooLarge);
        }
        let output = match CentroidTable::new(output.universe, &output.terms) {
            Ok(table) => table,
            Err(e) => return Err(e),
        };
        let mut fis = Self {
            universes: [Universe::NORMALISED; N_IN],
            terms: [[FastTri::ZERO; N_TERMS]; N_IN],
            antecedents: [[0; N_IN]; N_RULES],
            rule_counts: [0; N_OUT],
            output,
        };

        let mut i = 0;
        while i < N_IN {
            let (Some(input), Some(universe), Some(fast_terms)) = (
                get(&inputs, i),
                get_mut(&mut fis.universes, i),
                get_mut(&mut fis.terms, i),
            ) else {
                return Err(FisError::TooLarge);
            };
            if !input.universe.is_valid() {
                return Err(FisError::InvalidUniverse);
            }
            *universe = input.universe;
            let mut t = 0;
            while t < N_TERMS {
                let fast = match get(&input.terms, t) {
                    Some(tri) => FastTri::new(tri, &input.universe),
                    None => None,
                };
                match (fast, get_mut(fast_terms, t)) {
                    (Some(fast), Some(slot)) => *slot = fast,
                    _ => return Err(FisError::InvalidInputTerm { input: i, term: t }),
                }
                t += 1;
            }
            i += 1;
        }

        // Validate every rule, then store them grouped by consequent (a counting sort).
        let mut r = 0;
        while r < N_RULES {
            let Some(rule) = get(&rules, r) else {
                return Err(FisError::TooLarge);
            };
            let mut valid = (rule.consequent as usize) < N_OUT;
            let mut i = 0;
            while i < N_IN {
                if let Some(&term) = get(&rule.antecedent, i) {
                    valid &= (term as usize) < N_TERMS;
                }
                i += 1;
            }
            if !valid {
                return Err(FisError::RuleOutOfRange { rule: r });
            }
            r += 1;
        }
        let mut stored = 0;
        let mut k = 0;
        while k < N_OUT {
            let mut r = 0;
            while r < N_RULES {
                if let Some(rule) = get(&rules, r)
                    && rule.consequent as usize == k
                {
                    let Some(slot) = get_mut(&mut fis.antecedents, stored) else {
                        return Err(FisError::TooLarge);
                    };
                    let mut i = 0;
                    while i < N_IN {
                        if let (Some(&term), Some(index)) =
                            (get(&rule.antecedent, i), get_mut(slot, i))
                        {
                            // < N_IN · N_TERMS ≤ 256, checked above.
                            *index = (i * N_TERMS + term as usize) as u8;
                        }
                        i += 1;
                    }
                    if let Some(count) = get_mut(&mut fis.rule_counts, k) {
                        *count += 1;
                    }
                    stored += 1;
                }
                r += 1;
            }
            k += 1;
        }
        Ok(fis)
    }

    /// The crisp output for crisp `inputs` (each clamped into its universe, NaN read as 0):
    /// [`Fis::defuzzify`] of [`Fis::clip_levels`].
    ///
    /// ```
    /// use twinrotor_core::fuzzy::TASKIN_FIS;
    ///
    /// // Taskin's rule base, inputs [λ_N, ė_N, e_N]. All three at +1: only "P, P, P → NB"
    /// // fires, fully; NB cut to the universe [−1, 1] is the right triangle from −1 to −0.5,
    /// // whose centroid is −1 + 0.5/3 = −5/6.
    /// let u = TASKIN_FIS.evaluate([1.0, 1.0, 1.0]);
    /// assert!((u + 5.0 / 6.0).abs() < 1e-6);
    /// // Inputs beyond the universe are clamped into it, NaN reads as 0.
    /// assert_eq!(TASKIN_FIS.evaluate([7.0, 1.0, 1e30]), u);
    /// assert!(TASKIN_FIS.evaluate([f32::NAN, 0.0, 0.0]).abs() < 1e-7);
    /// ```
    #[inline(always)]
    pub fn evaluate(&self, inputs: [f32; N_IN]) -> f32 {
        // Clip levels from `clip_levels` are never NaN.
        self.output.centroid(&self.clip_levels(inputs))
    }

    /// [`Fis::evaluate`] of two input vectors, phase by phase: both inferences, then both
    /// centroids. The same operations as two `evaluate`s (the same results, bit for bit), in
    /// an order that lets an out-of-order core work on the second while the first one's long
    /// chain (the centroid's sums and division) completes.
    #[inline(always)]
    pub fn evaluate_two(&self, inputs: [[f32; N_IN]; 2]) -> [f32; 2] {
        let [a, b] = inputs;
        let (a, b) = (self.clip_levels(a), self.clip_levels(b));
        [self.output.centroid(&a), self.output.centroid(&b)]
    }

    /// Fuzzification and inference: the clip level of each output term, i.e. the largest firing
    /// strength (min over the antecedent memberships) of the rules that conclude it. Combining
    /// same-consequent rules by max before clipping is exact for min implication and max
    /// aggregation: `max(min(w₁, μ), min(w₂, μ)) = min(max(w₁, w₂), μ)`.
    #[inline(always)]
    pub fn clip_levels(&self, inputs: [f32; N_IN]) -> [f32; N_OUT] {
        let mut memberships = [[0.0f32; N_TERMS]; N_IN];
        for (((row, terms), universe), x) in memberships
            .iter_mut()
            .zip(&self.terms)
            .zip(&self.universes)
            .zip(inputs)
        {
            let x = universe.clamp(x);
            for (membership, tri) in row.iter_mut().zip(terms) {
                *membership = tri.unclamped(x);
            }
        }
        let memberships = memberships.as_flattened();

        // Memberships are finite, so no NaN reaches the selects. They are negative outside their
        // triangles; starting each level at 0 clamps that away.
        let mut levels = [0.0f32; N_OUT];
        let mut antecedents = self.antecedents.iter();
        for (level, &count) in levels.iter_mut().zip(&self.rule_counts) {
            for antecedent in antecedents.by_ref().take(usize::from(count)) {
                let mut terms = antecedent
                    .iter()
                    .map(|&index| memberships.get(usize::from(index)).copied().unwrap_or(0.0));
                let strength = terms.next().map_or(1.0, |first| terms.fold(first, min));
                *level = max(*level, strength);
            }
        }
        levels
    }

    /// Exact centroid of the aggregated output set `max_k min(levels[k], μ_k)` over the output
    /// universe (closed form, see the `centroid` module docs). Levels outside `[0, 1]` act as
    /// clamped to it, NaN as 0. When the set is empty (no rule fired, or only terms outside
    /// the universe), the result is the midpoint of the output universe, as in MATLAB's
    /// `evalfis`; for Taskin's `[−1, 1]` that is `u_N = 0`.
    pub fn defuzzify(&self, levels: &[f32; N_OUT]) -> f32 {
        // `l > 0` is false for NaN.
        self.output
            .centroid(&levels.map(|l| if l > 0.0 { l } else { 0.0 }))
    }

    /// The output universe (the range of [`Fis::evaluate`]).
    pub const fn output_universe(&self) -> Universe {
        self.output.universe()
    }

    /// How many polynomial pieces [`Fis::defuzzify`] sums per call (fixed for the system; 9
    /// for Taskin's).
    pub const fn piece_count(&self) -> usize {
        self.output.piece_count()
    }
}
