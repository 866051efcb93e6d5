//! A small Mamdani fuzzy inference system: triangular terms, min/max inference, exact centroid.

use core::fmt;

use super::centroid::CentroidTable;
use super::const_slice::{get, get_mut};
use super::membership::{FastTri, Tri, Universe};

/// An input variable: its universe (inputs are clamped to it) and its `T` terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputVar<const T: usize> {
    /// Inputs outside it are clamped into it; NaN is read as 0.
    pub universe: Universe,
    /// Linguistic terms; a [`Rule`] names them by index.
    pub terms: [Tri; T],
}

/// The output variable: the universe the centroid is taken over and its `O` terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputVar<const O: usize> {
    /// Defuzzification range; parts of terms outside it are ignored.
    pub universe: Universe,
    /// Linguistic terms. No three may overlap inside the universe (see [`FisError::TripleOverlap`]).
    pub terms: [Tri; O],
}

/// `IF x₁ is X₁ and … and x_n is X_n THEN u is U` (Taskin 2014, Eq. 3), by term indices.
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
    /// More than 255 output terms or input terms in total (indices are stored as `u8`).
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
            Self::TooLarge => write!(f, "more than 255 terms"),
        }
    }
}

impl core::error::Error for FisError {}

/// A rule with its antecedent as indices into the flattened membership array.
#[derive(Clone, Copy, Debug, PartialEq)]
struct CompiledRule<const N: usize> {
    memberships: [u8; N],
    consequent: u8,
}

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
/// independent of the input values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fis<const N_IN: usize, const N_TERMS: usize, const N_OUT: usize, const N_RULES: usize> {
    universes: [Universe; N_IN],
    terms: [[FastTri; N_TERMS]; N_IN],
    rules: [CompiledRule<N_IN>; N_RULES],
    output: CentroidTable<N_OUT>,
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
        if N_IN * N_TERMS > u8::MAX as usize + 1 {
            return Err(FisError::TooLarge);
        }
        let output = match CentroidTable::new(output.universe, &output.terms) {
            Ok(table) => table,
            Err(e) => return Err(e),
        };
        let mut fis = Self {
            universes: [Universe::NORMALISED; N_IN],
            terms: [[FastTri::ZERO; N_TERMS]; N_IN],
            rules: [CompiledRule {
                memberships: [0; N_IN],
                consequent: 0,
            }; N_RULES],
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
                    Some(tri) => FastTri::new(tri),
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

        let mut r = 0;
        while r < N_RULES {
            let (Some(rule), Some(compiled)) = (get(&rules, r), get_mut(&mut fis.rules, r)) else {
                return Err(FisError::TooLarge);
            };
            if rule.consequent as usize >= N_OUT {
                return Err(FisError::RuleOutOfRange { rule: r });
            }
            compiled.consequent = rule.consequent;
            let mut i = 0;
            while i < N_IN {
                match (
                    get(&rule.antecedent, i),
                    get_mut(&mut compiled.memberships, i),
                ) {
                    (Some(&term), Some(slot)) if (term as usize) < N_TERMS => {
                        // < N_IN · N_TERMS ≤ 256, checked above.
                        *slot = (i * N_TERMS + term as usize) as u8;
                    }
                    _ => return Err(FisError::RuleOutOfRange { rule: r }),
                }
                i += 1;
            }
            r += 1;
        }
        Ok(fis)
    }

    /// The crisp output for crisp `inputs` (each clamped into its universe, NaN read as 0):
    /// [`Fis::defuzzify`] of [`Fis::clip_levels`].
    pub fn evaluate(&self, inputs: [f32; N_IN]) -> f32 {
        self.defuzzify(&self.clip_levels(inputs))
    }

    /// Fuzzification and inference: the clip level of each output term, i.e. the largest firing
    /// strength (min over the antecedent memberships) of the rules that conclude it. Combining
    /// same-consequent rules by max before clipping is exact for min implication and max
    /// aggregation: `max(min(w₁, μ), min(w₂, μ)) = min(max(w₁, w₂), μ)`.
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
                *membership = tri.membership(x);
            }
        }
        let memberships = memberships.as_flattened();

        let mut levels = [0.0f32; N_OUT];
        for rule in &self.rules {
            let strength = rule.memberships.iter().fold(1.0f32, |strength, &index| {
                let membership = memberships.get(usize::from(index)).copied();
                strength.min(membership.unwrap_or(0.0))
            });
            if let Some(level) = levels.get_mut(usize::from(rule.consequent)) {
                *level = level.max(strength);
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
        self.output.centroid(levels)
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
