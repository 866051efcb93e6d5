//! Luenberger observer gains by pole placement for single-output systems (TRAS Eq. 25–28).

use nalgebra::Complex;

use crate::DesignError;
use crate::linalg::{Mat, check_finite, check_shape, check_square, eigenvalues, pole_set_distance};

/// `(A, C)` counts as unobservable when the observability matrix has
/// `σ_min / σ_max` below this.
const OBSERVABILITY_RCOND: f64 = 1e-12;
/// Placed poles must match the requested ones to this distance relative to
/// `max(1, max |pole|)`. Loose enough for repeated poles (a computed `k`-fold eigenvalue is only
/// accurate to about `ε^{1/k}`), tight enough to catch any wrong gain.
pub const POLE_TOLERANCE: f64 = 1e-4;

/// Observer gain `L` (`n × 1`) placing the eigenvalues of `A − L C` at `poles`, for a single
/// output (`C` is `1 × n`). The same algebra serves continuous and discrete observers: give
/// s-plane poles for `x̂' = A x̂ + B u + L (y − C x̂)` (Eq. 25) and z-plane poles for the
/// prediction observer `x̂⁺ = A_d x̂ + B_d u + L (y − C x̂)`.
///
/// Ackermann's formula for the dual system: `L = φ(A) 𝒪⁻¹ eₙ`, with `𝒪 = [C; C A; …; C Aⁿ⁻¹]`,
/// `φ` the desired characteristic polynomial and `eₙ` the last unit vector. `poles` must have
/// `n` entries, closed under conjugation. The result is verified: the eigenvalues of `A − L C`
/// must be the requested poles (to [`POLE_TOLERANCE`]).
pub fn observer_gain(a: &Mat, c: &Mat, poles: &[Complex<f64>]) -> Result<Mat, DesignError> {
    check_square(a, "A")?;
    let n = a.nrows();
    check_shape(c, "C (single output)", (1, n))?;
    check_finite(a, "A")?;
    check_finite(c, "C")?;
    if n == 0 || poles.len() != n {
        return Err(DesignError::InvalidPoles {
            reason: "need exactly one pole per state",
        });
    }
    if poles
        .iter()
        .any(|p| !(p.re.is_finite() && p.im.is_finite()))
    {
        return Err(DesignError::InvalidPoles {
            reason: "poles must be finite",
        });
    }
    let coefficients = real_characteristic_polynomial(poles)?;

    let mut observability = Mat::zeros(n, n);
    let mut row = c.clone();
    for i in 0..n {
        observability.row_mut(i).copy_from(&row);
        row = &row * a;
    }
    let singular_values = observability.singular_values();
    let rcond = singular_values.min() / singular_values.max();
    if rcond.is_nan() || rcond <= OBSERVABILITY_RCOND {
        return Err(DesignError::Unobservable { rcond });
    }
    let mut e_n = Mat::zeros(n, 1);
    e_n[n - 1] = 1.0;
    let column = observability
        .lu()
        .solve(&e_n)
        .ok_or(DesignError::Unobservable { rcond })?;

    // φ(A) = Aⁿ + c₁ Aⁿ⁻¹ + … + cₙ I by Horner's rule.
    let eye = Mat::identity(n, n);
    let phi = coefficients
        .iter()
        .skip(1)
        .fold(eye.clone(), |acc, &coef| acc * a + &eye * coef);
    let l = phi * column;

    let placed = eigenvalues(&(a - &l * c))?;
    let relative_error = pole_set_distance(poles, &placed);
    if relative_error.is_nan() || relative_error > POLE_TOLERANCE {
        return Err(DesignError::PolesMisplaced { relative_error });
    }
    Ok(l)
}

/// Discrete prediction-observer gain for the ZOH model `(A_d, C)` at period `dt`, placing the
/// eigenvalues of `A_d − L_d C` at `exp(sᵢ dt)` of the continuous poles `sᵢ` (the poles the
/// continuous observer would have, sampled). Errors if a mapped pole is not inside the unit
/// circle (a continuous pole with `Re s ≥ 0`).
pub fn discrete_observer_gain(
    a_d: &Mat,
    c: &Mat,
    continuous_poles: &[Complex<f64>],
    dt: f64,
) -> Result<Mat, DesignError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(DesignError::InvalidArgument {
            what: "dt must be finite and > 0",
        });
    }
    let poles = sampled_poles(continuous_poles, dt);
    if let Some(&pole) = poles.iter().find(|z| z.norm().is_nan() || z.norm() >= 1.0) {
        return Err(DesignError::Unstable { pole });
    }
    observer_gain(a_d, c, &poles)
}

/// `exp(sᵢ dt)`: where sampling at `dt` maps the s-plane poles `sᵢ`.
pub fn sampled_poles(continuous_poles: &[Complex<f64>], dt: f64) -> Vec<Complex<f64>> {
    continuous_poles.iter().map(|s| (s * dt).exp()).collect()
}

/// Coefficients `[1, c₁, …, cₙ]` of `∏ (x − pᵢ)` (highest power first); an error unless they
/// are real, i.e. the poles are closed under conjugation.
fn real_characteristic_polynomial(poles: &[Complex<f64>]) -> Result<Vec<f64>, DesignError> {
    let mut coefficients = vec![Complex::new(1.0, 0.0)];
    for &pole in poles {
        let mut next = coefficients.clone();
        next.push(Complex::new(0.0, 0.0));
        for (i, &coef) in coefficients.iter().enumerate() {
            next[i + 1] -= coef * pole;
        }
        coefficients = next;
    }
    let scale = coefficients.iter().map(|c| c.norm()).fold(1.0, f64::max);
    if coefficients.iter().any(|c| c.im.abs() > 1e-10 * scale) {
        return Err(DesignError::InvalidPoles {
            reason: "complex poles must come in conjugate pairs",
        });
    }
    Ok(coefficients.iter().map(|c| c.re).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::matrix;

    fn re(x: f64) -> Complex<f64> {
        Complex::new(x, 0.0)
    }

    #[test]
    fn places_real_and_complex_poles() {
        let a = matrix(&[[0.0, 37.27, 0.0], [0.0, -0.22, 0.195], [0.0, 0.0, -5.68]]);
        let c = matrix(&[[1.0, 0.0, 0.0]]);
        for poles in [
            vec![re(-10.0), re(-20.0), re(-30.0)],
            vec![Complex::new(-3.0, 4.0), Complex::new(-3.0, -4.0), re(-8.0)],
        ] {
            let l = observer_gain(&a, &c, &poles).unwrap();
            // Independent check: the characteristic polynomial of A − L C evaluated at each
            // requested pole vanishes, i.e. det(pI − (A − L C)) = 0.
            let closed = &a - &l * &c;
            for p in &poles {
                let m = nalgebra::DMatrix::<Complex<f64>>::from_fn(3, 3, |i, j| {
                    let diag = if i == j { *p } else { re(0.0) };
                    diag - re(closed[(i, j)])
                });
                assert!(m.determinant().norm() < 1e-8 * p.norm().powi(3), "{p}");
            }
        }
    }

    /// For a companion-form (observable canonical) pair the gain is the coefficient difference.
    #[test]
    fn observable_canonical_form_gain_is_coefficient_difference() {
        // A = [[-a1, 1], [-a2, 0]], C = [1, 0]: det(sI − (A − L C)) = s² + (a1 + l1) s + (a2 + l2).
        let (a1, a2) = (3.0, 2.0);
        let a = matrix(&[[-a1, 1.0], [-a2, 0.0]]);
        let c = matrix(&[[1.0, 0.0]]);
        // Poles −4, −5: s² + 9 s + 20.
        let l = observer_gain(&a, &c, &[re(-4.0), re(-5.0)]).unwrap();
        assert!((l[0] - (9.0 - a1)).abs() < 1e-12 && (l[1] - (20.0 - a2)).abs() < 1e-12);
    }

    #[test]
    fn unobservable_and_bad_pole_sets_are_errors() {
        let a = matrix(&[[-1.0, 0.0], [0.0, -2.0]]);
        let c = matrix(&[[1.0, 0.0]]);
        assert!(matches!(
            observer_gain(&a, &c, &[re(-3.0), re(-4.0)]),
            Err(DesignError::Unobservable { .. })
        ));
        let a = matrix(&[[0.0, 1.0], [0.0, 0.0]]);
        assert!(matches!(
            observer_gain(&a, &c, &[re(-3.0)]),
            Err(DesignError::InvalidPoles { .. })
        ));
        assert!(matches!(
            observer_gain(&a, &c, &[Complex::new(-1.0, 1.0), re(-2.0)]),
            Err(DesignError::InvalidPoles { .. })
        ));
        assert!(matches!(
            observer_gain(
                &a,
                &matrix(&[[1.0, 0.0], [0.0, 1.0]]),
                &[re(-1.0), re(-2.0)]
            ),
            Err(DesignError::Dimension { .. })
        ));
    }

    #[test]
    fn discrete_gain_places_sampled_poles() {
        let dt = 0.01;
        let a = matrix(&[[0.0, 1.0], [0.0, 0.0]]);
        let (ad, _) = crate::discretise::zoh(&a, &matrix(&[[0.0], [1.0]]), dt).unwrap();
        let c = matrix(&[[1.0, 0.0]]);
        let s = [Complex::new(-5.0, 2.0), Complex::new(-5.0, -2.0)];
        let l = discrete_observer_gain(&ad, &c, &s, dt).unwrap();
        let placed = eigenvalues(&(&ad - &l * &c)).unwrap();
        for z in &placed {
            assert!(z.norm() < 1.0);
            let expected = (-5.0 * dt).exp();
            assert!((z.norm() - expected).abs() < 1e-10);
            assert!((z.arg().abs() - 2.0 * dt).abs() < 1e-8);
        }
        assert!(matches!(
            discrete_observer_gain(&ad, &c, &[re(1.0), re(-1.0)], dt),
            Err(DesignError::Unstable { .. })
        ));
    }
}
