//! Lyapunov and Stein equations by the Kronecker (vectorised) form.
//!
//! `vec(A X B) = (Bᵀ ⊗ A) vec(X)` turns each equation into one `n² × n²` linear system, solved
//! by LU. That is `O(n⁶)`, fine for the plant sizes here (`n ≤ 10` → a 100 × 100 system); the
//! Riccati solvers use these only to refine an already accurate solution (one Newton step).

use crate::DesignError;
use crate::linalg::{Mat, check_finite, check_shape, check_square, symmetrise};

/// Solve the continuous Lyapunov equation `Aᵀ X + X A + Q = 0`.
///
/// Unique when no two eigenvalues of `A` sum to zero (e.g. `A` Hurwitz); errors with
/// [`DesignError::Singular`] otherwise. The result is symmetrised when `Q` is symmetric.
pub fn lyapunov(a: &Mat, q: &Mat) -> Result<Mat, DesignError> {
    let n = check_operands(a, q)?;
    let eye = Mat::identity(n, n);
    let at = a.transpose();
    let op = eye.kronecker(&at) + at.kronecker(&eye);
    solve_vectorised(op, q, n, "I ⊗ Aᵀ + Aᵀ ⊗ I")
}

/// Solve the discrete Lyapunov (Stein) equation `Aᵀ X A − X + Q = 0`.
///
/// Unique when no product of two eigenvalues of `A` equals 1 (e.g. `A` Schur stable).
pub fn stein(a: &Mat, q: &Mat) -> Result<Mat, DesignError> {
    let n = check_operands(a, q)?;
    let at = a.transpose();
    let op = at.kronecker(&at) - Mat::identity(n * n, n * n);
    solve_vectorised(op, q, n, "Aᵀ ⊗ Aᵀ − I")
}

fn check_operands(a: &Mat, q: &Mat) -> Result<usize, DesignError> {
    check_square(a, "A")?;
    let n = a.nrows();
    check_shape(q, "Q", (n, n))?;
    check_finite(a, "A")?;
    check_finite(q, "Q")?;
    Ok(n)
}

/// Solve `op · vec(X) = −vec(Q)` (nalgebra is column-major, so a matrix's slice is its `vec`).
fn solve_vectorised(op: Mat, q: &Mat, n: usize, what: &'static str) -> Result<Mat, DesignError> {
    let rhs = -Mat::from_column_slice(n * n, 1, q.as_slice());
    let x = op.lu().solve(&rhs).ok_or(DesignError::Singular { what })?;
    let x = Mat::from_column_slice(n, n, x.as_slice());
    let symmetric = (q - q.transpose()).norm() <= 1e-12 * q.norm();
    Ok(if symmetric { symmetrise(&x) } else { x })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::matrix;

    #[test]
    fn lyapunov_satisfies_its_equation() {
        let a = matrix(&[[-1.0, 2.0, 0.0], [0.0, -3.0, 1.0], [0.5, 0.0, -2.0]]);
        let q = matrix(&[[2.0, 0.5, 0.0], [0.5, 1.0, 0.1], [0.0, 0.1, 3.0]]);
        let x = lyapunov(&a, &q).unwrap();
        let res = a.transpose() * &x + &x * &a + &q;
        assert!(res.norm() < 1e-12 * q.norm());
    }

    #[test]
    fn scalar_cases_are_analytic() {
        // 2 a x + q = 0 → x = −q / (2a); a² x − x + q = 0 → x = q / (1 − a²).
        let x = lyapunov(&matrix(&[[-2.0]]), &matrix(&[[3.0]])).unwrap();
        assert!((x[(0, 0)] - 0.75).abs() < 1e-15);
        let x = stein(&matrix(&[[0.5]]), &matrix(&[[3.0]])).unwrap();
        assert!((x[(0, 0)] - 4.0).abs() < 1e-14);
    }

    #[test]
    fn stein_satisfies_its_equation() {
        let a = matrix(&[[0.5, 0.3], [-0.2, 0.8]]);
        let q = matrix(&[[1.0, 0.2], [0.2, 2.0]]);
        let x = stein(&a, &q).unwrap();
        let res = a.transpose() * &x * &a - &x + &q;
        assert!(res.norm() < 1e-12 * x.norm());
    }

    #[test]
    fn singular_operator_is_an_error() {
        // Eigenvalues ±1 sum to zero: AᵀX + XA is singular.
        let a = matrix(&[[1.0, 0.0], [0.0, -1.0]]);
        assert!(matches!(
            lyapunov(&a, &Mat::identity(2, 2)),
            Err(DesignError::Singular { .. })
        ));
    }
}
