//! Input checks shared by the Riccati solvers.

use nalgebra::{Cholesky, Complex, DMatrix};

use crate::DesignError;
use crate::linalg::{Domain, Mat, check_finite, check_shape, check_square, eigenvalues};

/// Relative tolerance on the symmetry of `Q` and `R`.
const SYMMETRY_TOL: f64 = 1e-10;
/// `Q ≥ 0` allows eigenvalues down to `−tol · max(1, ‖Q‖)`.
const PSD_TOL: f64 = 1e-10;
/// A mode within `tol · max(1, ‖A‖)` of the stability boundary counts as marginal. Generous on
/// purpose: PBH-testing a stable controllable mode as well costs nothing, but missing a
/// marginal uncontrollable one (computed slightly inside, e.g. a defective double eigenvalue
/// at 0 is only accurate to about √ε) would let it through.
const MARGINAL_TOL: f64 = 1e-6;
/// `rank [A − λI, B] < n` when its smallest singular value is below
/// `tol · max(1, ‖[A, B]‖)`.
const RANK_TOL: f64 = 1e-8;

/// Check `(A, B, Q, R)` for an LQR / Riccati problem and return `G = B R⁻¹ Bᵀ`.
pub(crate) fn check_lqr(
    a: &Mat,
    b: &Mat,
    q: &Mat,
    r: &Mat,
    domain: Domain,
) -> Result<Mat, DesignError> {
    check_square(a, "A")?;
    let (n, m) = (a.nrows(), b.ncols());
    if n == 0 || m == 0 {
        return Err(DesignError::InvalidArgument {
            what: "A and B must have at least one state and one input",
        });
    }
    check_shape(b, "B", (n, m))?;
    check_shape(q, "Q", (n, n))?;
    check_shape(r, "R", (m, m))?;
    for (mat, what) in [(a, "A"), (b, "B"), (q, "Q"), (r, "R")] {
        check_finite(mat, what)?;
    }
    check_symmetric(q, "Q")?;
    check_symmetric(r, "R")?;
    let r_chol = Cholesky::new(r.clone()).ok_or(DesignError::NotPositiveDefinite { what: "R" })?;
    check_psd(q, "Q")?;
    check_stabilisable(a, b, domain)?;
    let g = b * r_chol.solve(&b.transpose());
    Ok(crate::linalg::symmetrise(&g))
}

/// Error unless `m` is symmetric to a relative tolerance.
pub(crate) fn check_symmetric(m: &Mat, what: &'static str) -> Result<(), DesignError> {
    let asym = (m - m.transpose()).norm();
    if asym <= SYMMETRY_TOL * m.norm().max(f64::MIN_POSITIVE) {
        Ok(())
    } else {
        Err(DesignError::NotSymmetric { what })
    }
}

/// Error unless the symmetric matrix `m` is positive semidefinite to a relative tolerance.
pub(crate) fn check_psd(m: &Mat, what: &'static str) -> Result<(), DesignError> {
    let min_eigenvalue = crate::linalg::symmetrise(m).symmetric_eigenvalues().min();
    if min_eigenvalue >= -PSD_TOL * m.norm().max(1.0) {
        Ok(())
    } else {
        Err(DesignError::NotPositiveSemidefinite {
            what,
            min_eigenvalue,
        })
    }
}

/// PBH test on every unstable or marginal eigenvalue `λ` of `A`: `rank [A − λI, B] = n`.
pub(crate) fn check_stabilisable(a: &Mat, b: &Mat, domain: Domain) -> Result<(), DesignError> {
    let n = a.nrows();
    let scale_a = a.norm().max(1.0);
    let scale_ab = (a.norm_squared() + b.norm_squared()).sqrt().max(1.0);
    for eigenvalue in eigenvalues(a)? {
        if domain.stability_margin(eigenvalue) > MARGINAL_TOL * scale_a {
            continue;
        }
        let pbh = DMatrix::<Complex<f64>>::from_fn(n, n + b.ncols(), |i, j| {
            if j < n {
                let diag = if i == j {
                    eigenvalue
                } else {
                    Complex::new(0.0, 0.0)
                };
                Complex::new(a[(i, j)], 0.0) - diag
            } else {
                Complex::new(b[(i, j - n)], 0.0)
            }
        });
        let sigma_min = pbh.singular_values().min();
        if sigma_min < RANK_TOL * scale_ab {
            return Err(DesignError::NotStabilisable { eigenvalue });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::{column, matrix};

    #[test]
    fn pbh_accepts_controllable_and_rejects_uncontrollable_unstable_modes() {
        let b = column(&[0.0, 1.0]);
        // Unstable x1 driven through x2: controllable.
        assert!(
            check_stabilisable(&matrix(&[[1.0, 1.0], [0.0, -1.0]]), &b, Domain::Continuous).is_ok()
        );
        // Unstable x1 on its own: not stabilisable.
        let err = check_stabilisable(&matrix(&[[1.0, 0.0], [0.0, -1.0]]), &b, Domain::Continuous);
        assert!(
            matches!(err, Err(DesignError::NotStabilisable { eigenvalue }) if (eigenvalue.re - 1.0).abs() < 1e-12)
        );
        // Uncontrollable but stable: fine.
        assert!(
            check_stabilisable(&matrix(&[[-1.0, 0.0], [0.0, 1.0]]), &b, Domain::Continuous).is_ok()
        );
        // Discrete: |λ| = 1.5 uncontrollable.
        let err = check_stabilisable(&matrix(&[[1.5, 0.0], [0.0, 0.5]]), &b, Domain::Discrete);
        assert!(matches!(err, Err(DesignError::NotStabilisable { .. })));
        // Marginal uncontrollable double integrator block (defective eigenvalue 0).
        let a = matrix(&[[0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, -1.0]]);
        let err = check_stabilisable(&a, &column(&[0.0, 0.0, 1.0]), Domain::Continuous);
        assert!(matches!(err, Err(DesignError::NotStabilisable { .. })));
    }

    #[test]
    fn weight_checks() {
        assert!(check_psd(&matrix(&[[1.0, 0.0], [0.0, 0.0]]), "Q").is_ok());
        assert!(matches!(
            check_psd(&matrix(&[[1.0, 2.0], [2.0, 1.0]]), "Q"),
            Err(DesignError::NotPositiveSemidefinite { min_eigenvalue, .. }) if (min_eigenvalue + 1.0).abs() < 1e-12
        ));
        assert!(matches!(
            check_symmetric(&matrix(&[[1.0, 2.0], [0.0, 1.0]]), "Q"),
            Err(DesignError::NotSymmetric { what: "Q" })
        ));
    }
}
