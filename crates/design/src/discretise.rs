//! Zero-order-hold discretisation.

use crate::DesignError;
use crate::linalg::{Mat, check_finite, check_shape, check_square};

/// ZOH discretisation of `ẋ = A x + B u` at period `dt`: `(A_d, B_d)` with
/// `x[k+1] = A_d x[k] + B_d u[k]` for `u` held constant over each period.
///
/// `exp([[A, B], [0, 0]] · dt) = [[A_d, B_d], [0, I]]` (Van Loan), so `A_d = e^{A dt}` and
/// `B_d = ∫₀^dt e^{A s} ds B` come from one matrix exponential (nalgebra's scaling-and-squaring
/// Padé `exp`), with no inverse of `A` needed (it may be singular, as for integrators).
pub fn zoh(a: &Mat, b: &Mat, dt: f64) -> Result<(Mat, Mat), DesignError> {
    check_square(a, "A")?;
    let (n, m) = (a.nrows(), b.ncols());
    check_shape(b, "B", (n, m))?;
    check_finite(a, "A")?;
    check_finite(b, "B")?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(DesignError::InvalidArgument {
            what: "dt must be finite and > 0",
        });
    }
    let mut augmented = Mat::zeros(n + m, n + m);
    augmented.view_mut((0, 0), (n, n)).copy_from(&(a * dt));
    augmented.view_mut((0, n), (n, m)).copy_from(&(b * dt));
    let e = augmented.exp();
    check_finite(&e, "exp([[A, B], [0, 0]] dt)")?;
    Ok((
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::{column, matrix};

    #[test]
    fn scalar_zoh_is_analytic() {
        let (a, b, dt): (f64, f64, f64) = (-3.0, 2.0, 0.1);
        let (ad, bd) = zoh(&matrix(&[[a]]), &matrix(&[[b]]), dt).unwrap();
        assert!((ad[(0, 0)] - (a * dt).exp()).abs() < 1e-15);
        assert!((bd[(0, 0)] - ((a * dt).exp() - 1.0) / a * b).abs() < 1e-15);
    }

    #[test]
    fn double_integrator_zoh_is_analytic() {
        let dt = 0.01;
        let (ad, bd) = zoh(&matrix(&[[0.0, 1.0], [0.0, 0.0]]), &column(&[0.0, 1.0]), dt).unwrap();
        assert!((ad - matrix(&[[1.0, dt], [0.0, 1.0]])).norm() < 1e-15);
        assert!((bd - column(&[dt * dt / 2.0, dt])).norm() < 1e-16);
    }

    /// A lightly damped oscillator: `A_d` is a rotation-with-decay whose entries are known.
    #[test]
    fn oscillator_zoh_matches_closed_form() {
        let (sigma, omega, dt): (f64, f64, f64) = (-0.5, 4.0, 0.2);
        let a = matrix(&[[sigma, omega], [-omega, sigma]]);
        let (ad, _) = zoh(&a, &column(&[0.0, 1.0]), dt).unwrap();
        let (decay, (s, c)) = ((sigma * dt).exp(), (omega * dt).sin_cos());
        let expected = matrix(&[[decay * c, decay * s], [-decay * s, decay * c]]);
        assert!((ad - expected).norm() < 1e-14);
    }

    #[test]
    fn bad_period_is_an_error() {
        let a = matrix(&[[0.0]]);
        for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                zoh(&a, &a, dt),
                Err(DesignError::InvalidArgument { .. })
            ));
        }
    }
}
