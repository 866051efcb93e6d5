//! The fuzzy system of Taskin 2014, Section 3: inputs `(λ_N, ė_N, e_N)`, output `u_N`.
//!
//! Reading (`docs/taskin-trms.md` §Fuzzy controller): Fig. 5 (the membership functions) is
//! not in the text; the
//! terms below are the checked reading, on the normalised universe `[−1, 1]` that Section 3
//! states. With them and Table 2 the closed loop reproduces Table 4 to about 1–2 %.

use super::fis::{Fis, InputVar, OutputVar, Rule};
use super::membership::{Tri, Universe};

/// Input term indices (every input): negative, zero, positive.
pub mod input_term {
    /// Negative, `tri(−2, −1, 0)`.
    pub const N: u8 = 0;
    /// Zero, `tri(−1, 0, 1)`.
    pub const Z: u8 = 1;
    /// Positive, `tri(0, 1, 2)`.
    pub const P: u8 = 2;
}

/// Output term indices: negative big … positive big.
pub mod output_term {
    /// Negative big, `tri(−1.5, −1, −0.5)`.
    pub const NB: u8 = 0;
    /// Negative, `tri(−1, −0.5, 0)`.
    pub const N: u8 = 1;
    /// Zero, `tri(−0.5, 0, 0.5)`.
    pub const Z: u8 = 2;
    /// Positive, `tri(0, 0.5, 1)`.
    pub const P: u8 = 3;
    /// Positive big, `tri(0.5, 1, 1.5)`.
    pub const PB: u8 = 4;
}

/// The type of Taskin's system: 3 inputs × 3 terms, 5 output terms, 13 rules.
///
/// ```
/// use twinrotor_core::fuzzy::{Fis, TASKIN_FIS, TASKIN_INPUT, TASKIN_OUTPUT, TASKIN_RULES, TaskinFis};
///
/// // Table 2 over the N, Z, P input and NB … PB output terms is the crate's `TASKIN_FIS`.
/// let fis: TaskinFis = Fis::new([TASKIN_INPUT; 3], TASKIN_OUTPUT, TASKIN_RULES)?;
/// assert_eq!(fis, TASKIN_FIS);
/// // On target and at rest only "Z Z Z → Z" fires: no action.
/// assert!(fis.evaluate([0.0; 3]).abs() < 1e-6);
/// # Ok::<(), twinrotor_core::fuzzy::FisError>(())
/// ```
pub type TaskinFis = Fis<3, 3, 5, 13>;

/// The input terms N, Z, P (shared by `λ_N`, `ė_N`, `e_N`).
pub const TASKIN_INPUT: InputVar<3> = InputVar {
    universe: Universe::NORMALISED,
    terms: [
        Tri::new(-2.0, -1.0, 0.0),
        Tri::new(-1.0, 0.0, 1.0),
        Tri::new(0.0, 1.0, 2.0),
    ],
};

/// The output terms NB, N, Z, P, PB; the centroid is taken over `[−1, 1]`, so the outer halves
/// of NB and PB never count.
pub const TASKIN_OUTPUT: OutputVar<5> = OutputVar {
    universe: Universe::NORMALISED,
    terms: [
        Tri::new(-1.5, -1.0, -0.5),
        Tri::new(-1.0, -0.5, 0.0),
        Tri::new(-0.5, 0.0, 0.5),
        Tri::new(0.0, 0.5, 1.0),
        Tri::new(0.5, 1.0, 1.5),
    ],
};

/// Table 2, row by row: antecedent `[λ_N, ė_N, e_N]`, consequent `u_N`. The table is odd:
/// negating all inputs swaps P ↔ N and NB ↔ PB, N ↔ P.
pub const TASKIN_RULES: [Rule<3>; 13] = {
    use input_term::{N, P, Z};
    use output_term as u;
    [
        Rule::new([P, P, P], u::NB),
        Rule::new([P, P, Z], u::N),
        Rule::new([P, P, N], u::Z),
        Rule::new([P, Z, P], u::N),
        Rule::new([P, N, P], u::Z),
        Rule::new([Z, P, N], u::Z),
        Rule::new([Z, Z, Z], u::Z),
        Rule::new([Z, N, P], u::Z),
        Rule::new([N, P, N], u::Z),
        Rule::new([N, Z, N], u::P),
        Rule::new([N, N, P], u::Z),
        Rule::new([N, N, Z], u::P),
        Rule::new([N, N, N], u::PB),
    ]
};

/// Taskin's fuzzy system (Section 3, Table 2), built at compile time.
///
/// When no rule fires, `u_N = 0`. That happens only on parts of the cube's faces, where an
/// input is exactly ±1 in a combination Table 2 leaves out: `λ_N = 1` with `ė_N ≤ 0, e_N ≤ 0`,
/// `ė_N = 1` with `λ_N ≤ 0, e_N ≥ 0`, `e_N = 1` with `λ_N ≤ 0, ė_N ≥ 0`, and their mirror
/// images. None of them is reachable from the controller's inputs (`λ = ė + α e`), e.g.
/// `λ_N = 1` needs `ė + α e > 0`.
#[allow(
    clippy::panic,
    reason = "evaluated at compile time: an invalid table is a build error, never a run-time panic"
)]
pub const TASKIN_FIS: TaskinFis = match Fis::new([TASKIN_INPUT; 3], TASKIN_OUTPUT, TASKIN_RULES) {
    Ok(fis) => fis,
    Err(_) => panic!("Taskin's fuzzy system is invalid"),
};
