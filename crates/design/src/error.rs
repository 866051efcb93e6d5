//! The one error type of the design functions.

use core::fmt;

use nalgebra::Complex;

/// Why a design could not be computed (or was computed but failed its own checks).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum DesignError {
    /// A matrix has the wrong shape.
    Dimension {
        /// Which argument.
        what: &'static str,
        /// Expected `(rows, columns)`.
        expected: (usize, usize),
        /// Actual `(rows, columns)`.
        found: (usize, usize),
    },
    /// An argument contains NaN or ±∞.
    NonFinite {
        /// Which argument.
        what: &'static str,
    },
    /// A weighting matrix is not symmetric.
    NotSymmetric {
        /// Which argument.
        what: &'static str,
    },
    /// A matrix that must be positive definite is not (its Cholesky factorisation failed).
    NotPositiveDefinite {
        /// Which argument.
        what: &'static str,
    },
    /// A matrix that must be positive semidefinite has a negative eigenvalue.
    NotPositiveSemidefinite {
        /// Which argument (or `"P"` for a Riccati solution).
        what: &'static str,
        /// Its smallest eigenvalue.
        min_eigenvalue: f64,
    },
    /// `(A, B)` is not stabilisable: the unstable or marginal mode `eigenvalue` of `A` is not
    /// controllable (PBH test: `rank [A − λI, B] < n`).
    NotStabilisable {
        /// The uncontrollable eigenvalue.
        eigenvalue: Complex<f64>,
    },
    /// An iteration did not converge (for the Riccati solvers: the Hamiltonian / symplectic
    /// pencil has eigenvalues on the stability boundary, e.g. an undetectable marginal mode).
    NoConvergence {
        /// Which method.
        method: &'static str,
        /// Iterations performed.
        iterations: usize,
    },
    /// A matrix that had to be inverted was singular.
    Singular {
        /// Which matrix.
        what: &'static str,
    },
    /// The computed Riccati solution does not satisfy the equation to the required accuracy.
    Residual {
        /// Relative residual achieved.
        relative: f64,
        /// Limit it had to meet.
        limit: f64,
    },
    /// The closed loop (or observer error dynamics) is not stable.
    Unstable {
        /// The offending pole.
        pole: Complex<f64>,
    },
    /// `(A, C)` is not observable (observability matrix numerically singular).
    Unobservable {
        /// Reciprocal condition number `σ_min / σ_max` of the observability matrix.
        rcond: f64,
    },
    /// The requested poles are not a valid set (wrong count, or not closed under conjugation).
    InvalidPoles {
        /// What is wrong.
        reason: &'static str,
    },
    /// The placed poles are not where they were asked to be.
    PolesMisplaced {
        /// Largest distance between a requested pole and its placed counterpart, relative to
        /// `max(1, max |pole|)`.
        relative_error: f64,
    },
    /// A scalar argument is out of range.
    InvalidArgument {
        /// Which argument and what it must satisfy.
        what: &'static str,
    },
}

impl fmt::Display for DesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Dimension {
                what,
                expected,
                found,
            } => write!(
                f,
                "{what} must be {}×{}, is {}×{}",
                expected.0, expected.1, found.0, found.1
            ),
            Self::NonFinite { what } => write!(f, "{what} contains NaN or infinity"),
            Self::NotSymmetric { what } => write!(f, "{what} is not symmetric"),
            Self::NotPositiveDefinite { what } => write!(f, "{what} is not positive definite"),
            Self::NotPositiveSemidefinite {
                what,
                min_eigenvalue,
            } => write!(
                f,
                "{what} is not positive semidefinite (smallest eigenvalue {min_eigenvalue:e})"
            ),
            Self::NotStabilisable { eigenvalue } => write!(
                f,
                "(A, B) is not stabilisable: mode {eigenvalue} is unstable or marginal and \
                 uncontrollable"
            ),
            Self::NoConvergence { method, iterations } => {
                write!(f, "{method} did not converge in {iterations} iterations")
            }
            Self::Singular { what } => write!(f, "{what} is singular"),
            Self::Residual { relative, limit } => write!(
                f,
                "Riccati relative residual {relative:e} exceeds the limit {limit:e}"
            ),
            Self::Unstable { pole } => write!(f, "not stable: pole {pole}"),
            Self::Unobservable { rcond } => write!(
                f,
                "(A, C) is not observable (observability matrix rcond {rcond:e})"
            ),
            Self::InvalidPoles { reason } => write!(f, "invalid pole set: {reason}"),
            Self::PolesMisplaced { relative_error } => write!(
                f,
                "placed poles differ from the requested ones by {relative_error:e} (relative)"
            ),
            Self::InvalidArgument { what } => write!(f, "invalid argument: {what}"),
        }
    }
}

impl std::error::Error for DesignError {}
