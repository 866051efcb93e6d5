//! Linear-quadratic regulators `u = −K x`, continuous and discrete.

use nalgebra::Complex;

use crate::DesignError;
use crate::linalg::{Mat, eigenvalues};
use crate::riccati::{care, continuous_gain, dare, discrete_gain};

/// An LQR design: gain, Riccati solution and closed-loop poles.
#[derive(Clone, Debug, PartialEq)]
pub struct LqrDesign {
    /// State feedback gain `K` (`m × n`), `u = −K x`.
    pub k: Mat,
    /// Riccati solution `P` (the optimal cost is `x₀ᵀ P x₀`).
    pub p: Mat,
    /// Eigenvalues of `A − B K`, sorted by real part.
    pub closed_loop_poles: Vec<Complex<f64>>,
    /// Relative residual of `P` in its Riccati equation.
    pub relative_residual: f64,
}

/// Continuous LQR: minimise `∫ xᵀ Q x + uᵀ R u dt` for `ẋ = A x + B u` (TRAS Eq. 15–17,
/// Taskin (a.9)). `K = R⁻¹ Bᵀ P` with `P` from [`care`].
pub fn lqr(a: &Mat, b: &Mat, q: &Mat, r: &Mat) -> Result<LqrDesign, DesignError> {
    let solution = care(a, b, q, r)?;
    let k = continuous_gain(b, r, &solution.p)?;
    finish(a, b, k, solution.p, solution.relative_residual)
}

/// Discrete LQR: minimise `Σ xₖᵀ Q xₖ + uₖᵀ R uₖ` for `xₖ₊₁ = A xₖ + B uₖ`.
/// `K = (R + Bᵀ P B)⁻¹ Bᵀ P A` with `P` from [`dare`].
pub fn dlqr(a: &Mat, b: &Mat, q: &Mat, r: &Mat) -> Result<LqrDesign, DesignError> {
    let solution = dare(a, b, q, r)?;
    let k = discrete_gain(a, b, r, &solution.p)?;
    finish(a, b, k, solution.p, solution.relative_residual)
}

fn finish(
    a: &Mat,
    b: &Mat,
    k: Mat,
    p: Mat,
    relative_residual: f64,
) -> Result<LqrDesign, DesignError> {
    // The Riccati solvers have already checked that this closed loop is stable.
    let closed_loop_poles = eigenvalues(&(a - b * &k))?;
    Ok(LqrDesign {
        k,
        p,
        closed_loop_poles,
        relative_residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::discretise::zoh;
    use crate::linalg::{column, matrix};

    /// Scalar CARE `2 a p − b² p² / r + q = 0`: `p = r (a + √(a² + b² q / r)) / b²`.
    #[test]
    fn scalar_lqr_is_analytic() {
        for (a, b, q, r) in [
            (1.0, 2.0, 3.0, 0.5),
            (-2.0, 0.5, 1.0, 4.0),
            (0.0, 1.0, 0.0, 1.0),
        ] {
            let design = lqr(
                &matrix(&[[a]]),
                &matrix(&[[b]]),
                &matrix(&[[q]]),
                &matrix(&[[r]]),
            );
            if q == 0.0 && a == 0.0 {
                // Marginal and unweighted: no stabilising solution.
                assert!(design.is_err(), "{design:?}");
                continue;
            }
            let design = design.unwrap();
            let p = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
            assert!((design.p[(0, 0)] - p).abs() < 1e-12 * p.abs().max(1.0));
            assert!((design.k[(0, 0)] - b * p / r).abs() < 1e-12 * p.abs().max(1.0));
        }
    }

    /// Double integrator, `Q = diag(q1, q2)`, `R = 1`: `K = [√q1, √(q2 + 2√q1)]`.
    #[test]
    fn double_integrator_lqr_is_analytic() {
        let (q1, q2) = (4.0, 3.0);
        let design = lqr(
            &matrix(&[[0.0, 1.0], [0.0, 0.0]]),
            &column(&[0.0, 1.0]),
            &matrix(&[[q1, 0.0], [0.0, q2]]),
            &matrix(&[[1.0]]),
        )
        .unwrap();
        let expected = [q1.sqrt(), (q2 + 2.0 * q1.sqrt()).sqrt()];
        for (j, want) in expected.iter().enumerate() {
            assert!((design.k[(0, j)] - want).abs() < 1e-10, "{}", design.k);
        }
    }

    /// Scalar DARE `p = a² p − a² b² p² / (r + b² p) + q` solved in closed form:
    /// `b² p² + (r (1 − a²) − q b²) p − q r = 0`.
    #[test]
    fn scalar_dlqr_is_analytic() {
        let (a, b, q, r): (f64, f64, f64, f64) = (1.2, 0.5, 2.0, 0.3);
        let design = dlqr(
            &matrix(&[[a]]),
            &matrix(&[[b]]),
            &matrix(&[[q]]),
            &matrix(&[[r]]),
        )
        .unwrap();
        let (qa, qb, qc) = (b * b, r * (1.0 - a * a) - q * b * b, -q * r);
        let p = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        assert!((design.p[(0, 0)] - p).abs() < 1e-12 * p);
        assert!((design.k[(0, 0)] - a * b * p / (r + b * b * p)).abs() < 1e-12);
        assert!(design.closed_loop_poles[0].norm() < 1.0);
    }

    #[test]
    fn non_stabilisable_pair_is_an_error() {
        let a = matrix(&[[1.0, 0.0], [0.0, -1.0]]);
        let b = column(&[0.0, 1.0]);
        let eye = Mat::identity(2, 2);
        let r = matrix(&[[1.0]]);
        assert!(matches!(
            lqr(&a, &b, &eye, &r),
            Err(DesignError::NotStabilisable { .. })
        ));
        let a = matrix(&[[1.5, 0.0], [0.0, 0.5]]);
        assert!(matches!(
            dlqr(&a, &b, &eye, &r),
            Err(DesignError::NotStabilisable { .. })
        ));
    }

    #[test]
    fn r_not_positive_definite_is_an_error() {
        let a = matrix(&[[0.0, 1.0], [0.0, 0.0]]);
        let b = matrix(&[[0.0, 0.0], [1.0, 1.0]]);
        let q = Mat::identity(2, 2);
        for r in [
            matrix(&[[1.0, 0.0], [0.0, 0.0]]),
            matrix(&[[1.0, 2.0], [2.0, 1.0]]),
            matrix(&[[-1.0, 0.0], [0.0, 1.0]]),
        ] {
            assert!(matches!(
                lqr(&a, &b, &q, &r),
                Err(DesignError::NotPositiveDefinite { what: "R" })
            ));
            assert!(matches!(
                dlqr(&a, &b, &q, &r),
                Err(DesignError::NotPositiveDefinite { what: "R" })
            ));
        }
    }

    #[test]
    fn bad_shapes_and_weights_are_errors() {
        let a = matrix(&[[0.0, 1.0], [0.0, 0.0]]);
        let b = column(&[0.0, 1.0]);
        let r = matrix(&[[1.0]]);
        assert!(matches!(
            lqr(&a, &b, &Mat::identity(3, 3), &r),
            Err(DesignError::Dimension { what: "Q", .. })
        ));
        assert!(matches!(
            lqr(&a, &column(&[1.0, 0.0, 0.0]), &Mat::identity(2, 2), &r),
            Err(DesignError::Dimension { what: "B", .. })
        ));
        let q_indefinite = matrix(&[[1.0, 0.0], [0.0, -1.0]]);
        assert!(matches!(
            lqr(&a, &b, &q_indefinite, &r),
            Err(DesignError::NotPositiveSemidefinite { what: "Q", .. })
        ));
        let q_nan = matrix(&[[f64::NAN, 0.0], [0.0, 1.0]]);
        assert!(matches!(
            lqr(&a, &b, &q_nan, &r),
            Err(DesignError::NonFinite { what: "Q" })
        ));
    }

    /// An undetectable mode on the imaginary axis (x1 unweighted, marginal): the stabilising
    /// solution does not exist and the sign iteration must not pretend otherwise.
    #[test]
    fn undetectable_marginal_mode_is_an_error() {
        let a = matrix(&[[0.0, 0.0], [0.0, -1.0]]);
        let b = matrix(&[[1.0], [1.0]]);
        let q = matrix(&[[0.0, 0.0], [0.0, 1.0]]);
        assert!(lqr(&a, &b, &q, &matrix(&[[1.0]])).is_err());
    }

    /// dlqr of ZOH(A, B, T) with weights Q·T, R·T approaches the continuous design as T → 0,
    /// with an error roughly proportional to T.
    #[test]
    fn dlqr_approaches_lqr_as_the_period_shrinks() {
        let a = matrix(&[[0.0, 1.0, 0.0], [-2.0, -0.5, 1.0], [0.0, 0.0, -3.0]]);
        let b = matrix(&[[0.0, 0.0], [0.0, 1.0], [1.0, 0.5]]);
        let q = matrix(&[[10.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]);
        let r = matrix(&[[1.0, 0.1], [0.1, 2.0]]);
        let k = lqr(&a, &b, &q, &r).unwrap().k;
        let mut previous: Option<(f64, f64)> = None;
        for t in [0.1, 0.01, 0.001, 0.0001] {
            let (ad, bd) = zoh(&a, &b, t).unwrap();
            let kd = dlqr(&ad, &bd, &(&q * t), &(&r * t)).unwrap().k;
            let difference = (&kd - &k).norm() / k.norm();
            if let Some((t_prev, d_prev)) = previous {
                let ratio = d_prev / difference;
                let expected = t_prev / t;
                assert!(
                    ratio > 0.5 * expected && ratio < 2.0 * expected,
                    "T = {t}: difference {difference:e}, ratio {ratio} (expected ≈ {expected})"
                );
            }
            previous = Some((t, difference));
        }
        assert!(previous.unwrap().1 < 1e-3);
    }
}
