//! The motors' lag in a linear design: a state-feedback loop closed through a first-order lag
//! per motor (`τ v̇ = u − v`, the plant driven by `v`).
//!
//! A gain designed on the lag-free model (the state is what the controller measures; the
//! drive is not) can lose its margin on a rig whose rotors lag. [`closed_loop_with_lag`] gives
//! the closed loop's poles with the lag included, so that a design can be checked against it.

use nalgebra::Complex;

use crate::{DesignError, Mat, eigenvalues};

/// Eigenvalues of `ẋ = A x + B v`, `τ_i v̇_i = −(K x)_i − v_i` for each motor with `τ_i > 0`;
/// a motor with `τ_i = 0` drives `v_i = −(K x)_i` at once. With no lag: the eigenvalues of
/// `A − B K`.
///
/// ```
/// use twinrotor_design::motor_lag::closed_loop_with_lag;
/// use twinrotor_design::{Mat, matrix};
///
/// // A double integrator with u = −(k1 x + k2 ẋ), k1 = 1, k2 = 2 (a double pole at −1), behind
/// // one lag τ: s²(τ s + 1) + k2 s + k1. τ = 1: s³ + s² + 2 s + 1, stable (Routh: 1·2 > 1).
/// let a = matrix(&[[0.0, 1.0], [0.0, 0.0]]);
/// let b = matrix(&[[0.0, 0.0], [1.0, 0.0]]); // the second motor drives nothing
/// let k = matrix(&[[1.0, 2.0], [0.0, 0.0]]);
/// let poles = closed_loop_with_lag(&a, &b, &k, [1.0, 0.0])?;
/// assert_eq!(poles.len(), 3);
/// assert!(poles.iter().all(|p| p.re < 0.0));
/// // k1 = 3: s³ + s² + 2 s + 3 is unstable (1·2 < 3).
/// let k = matrix(&[[3.0, 2.0], [0.0, 0.0]]);
/// assert!(closed_loop_with_lag(&a, &b, &k, [1.0, 0.0])?.iter().any(|p| p.re > 0.0));
/// # Ok::<(), twinrotor_design::DesignError>(())
/// ```
pub fn closed_loop_with_lag(
    a: &Mat,
    b: &Mat,
    k: &Mat,
    lag: [f64; 2],
) -> Result<Vec<Complex<f64>>, DesignError> {
    let n = a.nrows();
    if a.ncols() != n || b.shape() != (n, 2) || k.shape() != (2, n) {
        return Err(DesignError::Dimension {
            what: "closed loop with motor lag (A n×n, B n×2, K 2×n)",
            expected: (n, n),
            found: a.shape(),
        });
    }
    let lagged: Vec<usize> = (0..2).filter(|&i| lag[i] > 0.0).collect();
    let m = n + lagged.len();
    let mut closed = Mat::zeros(m, m);
    closed.view_mut((0, 0), (n, n)).copy_from(a);
    for i in 0..2 {
        match lagged.iter().position(|&l| l == i) {
            // The plant is driven by the lag's state.
            Some(j) => {
                for r in 0..n {
                    closed[(r, n + j)] = b[(r, i)];
                }
                for c in 0..n {
                    closed[(n + j, c)] = -k[(i, c)] / lag[i];
                }
                closed[(n + j, n + j)] = -1.0 / lag[i];
            }
            // The plant is driven by −K x at once.
            None => {
                for r in 0..n {
                    for c in 0..n {
                        closed[(r, c)] -= b[(r, i)] * k[(i, c)];
                    }
                }
            }
        }
    }
    eigenvalues(&closed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{lqr, matrix};

    #[test]
    fn without_a_lag_the_poles_are_those_of_a_minus_bk() {
        let a = matrix(&[[0.0, 1.0], [-2.0, -0.5]]);
        let b = matrix(&[[0.0, 0.0], [1.0, 0.3]]);
        let design = lqr(&a, &b, &Mat::identity(2, 2), &Mat::identity(2, 2)).unwrap();
        let mut with = closed_loop_with_lag(&a, &b, &design.k, [0.0; 2]).unwrap();
        let mut plain = design.closed_loop_poles.clone();
        let key = |p: &Complex<f64>| (p.re, p.im);
        with.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
        plain.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
        for (x, y) in with.iter().zip(&plain) {
            assert!((x - y).norm() < 1e-9, "{x} vs {y}");
        }
    }

    #[test]
    fn a_short_lag_adds_a_fast_pole_near_minus_one_over_tau() {
        let a = matrix(&[[0.0, 1.0], [0.0, 0.0]]);
        let b = matrix(&[[0.0, 0.0], [1.0, 0.0]]);
        let k = matrix(&[[1.0, 2.0], [0.0, 0.0]]);
        let poles = closed_loop_with_lag(&a, &b, &k, [1e-3, 0.0]).unwrap();
        let fastest = poles.iter().map(|p| p.re).fold(0.0, f64::min);
        assert!((fastest + 1e3).abs() < 5.0, "{fastest}");
        // The slow pair stays near the lag-free double pole at −1.
        assert!(poles.iter().filter(|p| (p.re + 1.0).abs() < 0.1).count() == 2);
    }
}
