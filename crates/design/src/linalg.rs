//! Small conveniences over nalgebra: building matrices from arrays, eigenvalues, stability.

use nalgebra::{Complex, DMatrix, Schur};

use crate::DesignError;

/// The matrix type of this crate.
pub type Mat = DMatrix<f64>;

/// Whether a system is continuous (`ẋ = A x + B u`) or discrete (`x⁺ = A x + B u`) time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Domain {
    /// Continuous time: stable means `Re λ < 0`.
    Continuous,
    /// Discrete time: stable means `|λ| < 1`.
    Discrete,
}

impl Domain {
    /// Distance of `pole` from the stability boundary, positive inside the stable region:
    /// `−Re λ` (continuous) or `1 − |λ|` (discrete).
    pub fn stability_margin(self, pole: Complex<f64>) -> f64 {
        match self {
            Self::Continuous => -pole.re,
            Self::Discrete => 1.0 - pole.norm(),
        }
    }
}

/// A matrix from rows of a plain array (`rows[i][j]` is entry `(i, j)`).
pub fn matrix<const R: usize, const C: usize>(rows: &[[f64; C]; R]) -> Mat {
    Mat::from_fn(R, C, |i, j| rows[i][j])
}

/// A column vector (`N × 1` matrix) from a plain array.
pub fn column<const N: usize>(v: &[f64; N]) -> Mat {
    Mat::from_column_slice(N, 1, v)
}

/// The entries of an `R × C` matrix as a plain array; `None` if the shape differs.
pub fn to_array<const R: usize, const C: usize>(m: &Mat) -> Option<[[f64; C]; R]> {
    (m.shape() == (R, C)).then(|| core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)])))
}

/// The entries of an `N`-element row or column vector; `None` if the shape differs.
pub fn to_vector<const N: usize>(m: &Mat) -> Option<[f64; N]> {
    let is_vector = m.shape() == (N, 1) || m.shape() == (1, N);
    is_vector.then(|| core::array::from_fn(|i| m[i]))
}

/// Eigenvalues of a square matrix, sorted by real part then imaginary part (so conjugate
/// pairs are adjacent, negative imaginary part first).
///
/// nalgebra's real Schur decomposition with an iteration limit, so that a pathological matrix
/// gives an error instead of looping.
pub fn eigenvalues(m: &Mat) -> Result<Vec<Complex<f64>>, DesignError> {
    check_square(m, "eigenvalue argument")?;
    check_finite(m, "eigenvalue argument")?;
    let max_iterations = 100 * m.nrows().max(1);
    let schur = Schur::try_new(m.clone(), f64::EPSILON, max_iterations).ok_or(
        DesignError::NoConvergence {
            method: "Schur decomposition",
            iterations: max_iterations,
        },
    )?;
    let mut eig: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    eig.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    Ok(eig)
}

/// The least stable of `poles` and its margin (see [`Domain::stability_margin`]).
pub(crate) fn least_stable(poles: &[Complex<f64>], domain: Domain) -> Option<(Complex<f64>, f64)> {
    poles
        .iter()
        .map(|&p| (p, domain.stability_margin(p)))
        .min_by(|x, y| x.1.total_cmp(&y.1))
}

/// Error unless every pole is strictly stable.
pub(crate) fn check_stable(poles: &[Complex<f64>], domain: Domain) -> Result<(), DesignError> {
    match least_stable(poles, domain) {
        Some((pole, margin)) if margin <= 0.0 => Err(DesignError::Unstable { pole }),
        _ => Ok(()),
    }
}

/// Error unless `m` is square.
pub(crate) fn check_square(m: &Mat, what: &'static str) -> Result<(), DesignError> {
    if m.is_square() {
        Ok(())
    } else {
        Err(DesignError::Dimension {
            what,
            expected: (m.nrows(), m.nrows()),
            found: m.shape(),
        })
    }
}

/// Error unless `m` has the given shape.
pub(crate) fn check_shape(
    m: &Mat,
    what: &'static str,
    expected: (usize, usize),
) -> Result<(), DesignError> {
    if m.shape() == expected {
        Ok(())
    } else {
        Err(DesignError::Dimension {
            what,
            expected,
            found: m.shape(),
        })
    }
}

/// Error unless every entry of `m` is finite.
pub(crate) fn check_finite(m: &Mat, what: &'static str) -> Result<(), DesignError> {
    if m.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(DesignError::NonFinite { what })
    }
}

/// `(M + Mᵀ) / 2`.
pub(crate) fn symmetrise(m: &Mat) -> Mat {
    (m + m.transpose()) * 0.5
}

/// Pair each requested pole with the nearest not yet used placed one; the largest distance,
/// relative to `max(1, max |requested|)`.
pub(crate) fn pole_set_distance(requested: &[Complex<f64>], placed: &[Complex<f64>]) -> f64 {
    if requested.len() != placed.len() {
        return f64::INFINITY;
    }
    let scale = requested.iter().map(|p| p.norm()).fold(1.0, f64::max);
    let mut unused: Vec<Complex<f64>> = placed.to_vec();
    let mut worst: f64 = 0.0;
    for want in requested {
        let nearest = unused
            .iter()
            .enumerate()
            .map(|(i, got)| (i, (got - want).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1));
        if let Some((i, d)) = nearest {
            worst = worst.max(d);
            unused.swap_remove(i);
        }
    }
    worst / scale
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_of_a_rotation_generator_are_plus_minus_i() {
        let eig = eigenvalues(&matrix(&[[0.0, -2.0], [2.0, 0.0]])).unwrap();
        assert!((eig[0] - Complex::new(0.0, -2.0)).norm() < 1e-12);
        assert!((eig[1] - Complex::new(0.0, 2.0)).norm() < 1e-12);
    }

    #[test]
    fn array_round_trip_and_shape_checks() {
        let rows = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
        let m = matrix(&rows);
        assert_eq!(m[(1, 0)], 4.0);
        assert_eq!(to_array::<2, 3>(&m), Some(rows));
        assert_eq!(to_array::<3, 2>(&m), None);
        assert_eq!(
            to_vector::<3>(&column(&[7.0, 8.0, 9.0])),
            Some([7.0, 8.0, 9.0])
        );
    }

    #[test]
    fn pole_distance_matches_sets_regardless_of_order() {
        let a = [Complex::new(-1.0, 0.0), Complex::new(-2.0, 1.0)];
        let b = [Complex::new(-2.0, 1.0), Complex::new(-1.0, 1e-3)];
        assert!((pole_set_distance(&a, &b) - 1e-3 / 5f64.sqrt()).abs() < 1e-12);
    }
}
