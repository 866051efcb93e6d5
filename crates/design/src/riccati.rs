//! Algebraic Riccati equations: continuous (matrix sign function) and discrete (structure-
//! preserving doubling), each polished by Newton steps and verified.
//!
//! - CARE `Aᵀ P + P A − P B R⁻¹ Bᵀ P + Q = 0` (the TRAS paper's Eq. 17): the stabilising
//!   solution spans the stable invariant subspace `[I; P]` of the Hamiltonian
//!   `H = [[A, −G], [−Q, −Aᵀ]]`, `G = B R⁻¹ Bᵀ`. With `W = sign(H)` that subspace is the kernel
//!   of `W + I`, so `[W₁₂; W₂₂ + I] P = −[W₁₁ + I; W₂₁]` (Roberts 1971; solved in the least-
//!   squares sense). `sign(H)` comes from the Newton iteration `Z ← (Z/c + c Z⁻¹)/2` with
//!   determinant scaling `c = |det Z|^{1/2n}` (Byers 1987). nalgebra's Schur form is not
//!   ordered, which is why the sign function is used instead of an ordered Schur method.
//! - DARE `Aᵀ P A − P − Aᵀ P B (R + Bᵀ P B)⁻¹ Bᵀ P A + Q = 0`: the doubling iteration SDA-1
//!   (Chu, Fan & Lin 2005) `A ← A (I + G H)⁻¹ A`, `G ← G + A (I + G H)⁻¹ G Aᵀ`,
//!   `H ← H + Aᵀ H (I + G H)⁻¹ A`, starting from `(A, G, Q)`; `H → P` quadratically.
//!
//! Both answers are then refined by Newton–Kleinman (CARE) / Hewer (DARE) steps, which start
//! from the stabilising gain of the current `P` and converge quadratically, and checked:
//! relative residual, `P` symmetric positive semidefinite, closed loop stable.

use nalgebra::Cholesky;

use crate::DesignError;
use crate::checks::check_lqr;
use crate::linalg::{Domain, Mat, check_stable, eigenvalues, symmetrise};
use crate::lyapunov::{lyapunov, stein};

/// An accepted answer must have a relative residual (see [`RiccatiSolution`]) below this.
pub const RESIDUAL_LIMIT: f64 = 1e-8;
/// Iteration limit of the sign function and of the doubling algorithm (both converge
/// quadratically, typically in 10–30 iterations).
const MAX_ITERATIONS: usize = 100;
/// Newton refinement steps at most (each squares the error, so 1–2 suffice).
const MAX_REFINEMENTS: usize = 3;
/// Refinement uses an `n² × n²` Kronecker solve: skip it for large `n`.
const MAX_REFINED_STATES: usize = 20;
/// `P ≥ 0` allows eigenvalues down to `−tol · ‖P‖`.
const PSD_TOL: f64 = 1e-8;

/// The stabilising solution of an algebraic Riccati equation.
#[derive(Clone, Debug, PartialEq)]
pub struct RiccatiSolution {
    /// `P`, symmetric positive semidefinite.
    pub p: Mat,
    /// `‖residual‖_F` divided by the size of the equation's terms as products of their
    /// factors' Frobenius norms: CARE `2‖A‖‖P‖ + ‖P‖²‖G‖ + ‖Q‖` (`G = B R⁻¹ Bᵀ`), DARE
    /// `‖A‖²‖P‖ + ‖P‖ + ‖Bᵀ P A‖‖K‖ + ‖Q‖`. Products rather than the norms of the products,
    /// because that is the accuracy floating point can deliver: when `‖P‖` is large (a nearly
    /// uncontrollable unstable mode) the terms cancel and the residual of even the exactly
    /// rounded solution is `O(ε)` only relative to the products.
    pub relative_residual: f64,
    /// Iterations of the sign function / doubling algorithm (before refinement).
    pub iterations: usize,
}

/// Solve the continuous algebraic Riccati equation `Aᵀ P + P A − P B R⁻¹ Bᵀ P + Q = 0`.
///
/// Requires `R > 0`, `Q = Qᵀ ≥ 0` and `(A, B)` stabilisable (checked, with a PBH test), and
/// no uncontrollable/undetectable mode on the imaginary axis (the sign iteration then fails to
/// converge: [`DesignError::NoConvergence`]).
pub fn care(a: &Mat, b: &Mat, q: &Mat, r: &Mat) -> Result<RiccatiSolution, DesignError> {
    let g = check_lqr(a, b, q, r, Domain::Continuous)?;
    let n = a.nrows();
    let mut h = Mat::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&-&g);
    h.view_mut((n, 0), (n, n)).copy_from(&-q);
    h.view_mut((n, n), (n, n)).copy_from(&-a.transpose());
    let (w, iterations) = matrix_sign(h)?;

    let eye = Mat::identity(n, n);
    let mut lhs = Mat::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&w.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(w.view((n, n), (n, n)) + &eye));
    let mut rhs = Mat::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&-(w.view((0, 0), (n, n)) + &eye));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&-w.view((n, 0), (n, n)));
    let svd = lhs.svd(true, true);
    let sigma_max = svd.singular_values.max();
    if svd.singular_values.min() <= 1e-12 * sigma_max {
        // The stable subspace is not a graph [I; P]: no stabilising solution.
        return Err(DesignError::Singular {
            what: "[W12; W22 + I] of the Hamiltonian's sign",
        });
    }
    let p = svd.solve(&rhs, 0.0).map_err(|_| DesignError::Singular {
        what: "sign-function least-squares system",
    })?;

    let equation = Continuous { a, b, q, r, g };
    finish(&equation, symmetrise(&p), iterations)
}

/// Solve the discrete algebraic Riccati equation
/// `Aᵀ P A − P − Aᵀ P B (R + Bᵀ P B)⁻¹ Bᵀ P A + Q = 0`.
///
/// Requires `R > 0`, `Q = Qᵀ ≥ 0` and `(A, B)` stabilisable in the discrete sense (checked),
/// and no uncontrollable/undetectable mode on the unit circle.
///
/// Doubling converges to the stabilising solution when `(Q, A)` is also detectable; with an
/// unweighted unstable mode (e.g. `Q = 0`, `A` unstable) it converges to a non-stabilising
/// solution, which the closed-loop check rejects ([`DesignError::Unstable`]).
pub fn dare(a: &Mat, b: &Mat, q: &Mat, r: &Mat) -> Result<RiccatiSolution, DesignError> {
    let g = check_lqr(a, b, q, r, Domain::Discrete)?;
    let n = a.nrows();
    let eye = Mat::identity(n, n);
    let (mut ak, mut gk, mut hk) = (a.clone(), g, q.clone());
    let mut previous_change = f64::INFINITY;
    let mut iterations = 0;
    loop {
        iterations += 1;
        let lu = (&eye + &gk * &hk).lu();
        let singular = || DesignError::Singular {
            what: "I + G H in the doubling iteration",
        };
        let w_a = lu.solve(&ak).ok_or_else(singular)?;
        let w_g = lu.solve(&gk).ok_or_else(singular)?;
        let h_next = symmetrise(&(&hk + ak.transpose() * &hk * &w_a));
        let g_next = symmetrise(&(&gk + &ak * w_g * ak.transpose()));
        let a_next = &ak * w_a;
        let change = (&h_next - &hk).norm() / h_next.norm().max(f64::MIN_POSITIVE);
        (ak, gk, hk) = (a_next, g_next, h_next);
        if !change.is_finite() || iterations >= MAX_ITERATIONS {
            return Err(DesignError::NoConvergence {
                method: "structure-preserving doubling (DARE)",
                iterations,
            });
        }
        if converged(change, previous_change) {
            break;
        }
        previous_change = change;
    }
    let equation = Discrete { a, b, q, r };
    finish(&equation, hk, iterations)
}

/// Quadratically convergent iterations stop at a tiny relative change, or once the change
/// stops shrinking near the rounding floor.
fn converged(change: f64, previous_change: f64) -> bool {
    change <= 1e-14 || (change <= 1e-9 && change >= previous_change)
}

/// `sign(H)` by the scaled Newton iteration; returns it and the iteration count.
fn matrix_sign(h: Mat) -> Result<(Mat, usize), DesignError> {
    let dim = h.nrows() as f64;
    let mut z = h;
    let mut scale = true;
    let mut previous_change = f64::INFINITY;
    for iteration in 1..=MAX_ITERATIONS {
        let lu = z.clone().lu();
        // log |det Z| from the LU diagonal: det itself over- or underflows easily.
        let log_abs_det: f64 = lu.u().diagonal().iter().map(|d| d.abs().ln()).sum();
        let z_inv = lu
            .try_inverse()
            .filter(|_| log_abs_det.is_finite())
            .ok_or(DesignError::NoConvergence {
                method: "matrix sign function (Hamiltonian singular: eigenvalue on the imaginary axis)",
                iterations: iteration,
            })?;
        // Scaling speeds up the first iterations; near convergence c → 1 and it is switched
        // off so as not to disturb the quadratic phase.
        let c = if scale {
            (log_abs_det / dim).exp()
        } else {
            1.0
        };
        let next = (&z / c + z_inv * c) * 0.5;
        let change = (&next - &z).norm() / next.norm();
        z = next;
        if !change.is_finite() {
            break;
        }
        if change < 1e-2 {
            scale = false;
        }
        if converged(change, previous_change) {
            return Ok((z, iteration));
        }
        previous_change = change;
    }
    Err(DesignError::NoConvergence {
        method: "matrix sign function (eigenvalues of the Hamiltonian on or near the imaginary axis)",
        iterations: MAX_ITERATIONS,
    })
}

/// One Riccati equation: its gain, residual and Newton step.
trait Equation {
    fn domain(&self) -> Domain;
    fn a(&self) -> &Mat;
    fn b(&self) -> &Mat;
    /// The optimal gain `K` for a given `P`.
    fn gain(&self, p: &Mat) -> Result<Mat, DesignError>;
    /// Relative residual of `P`.
    fn relative_residual(&self, p: &Mat) -> f64;
    /// The Newton step: `P` of the closed loop under gain `K` (a Lyapunov / Stein solve).
    fn newton_step(&self, k: &Mat) -> Result<Mat, DesignError>;
}

/// Refine `p` by Newton steps while that helps, then check it.
fn finish(
    equation: &impl Equation,
    mut p: Mat,
    iterations: usize,
) -> Result<RiccatiSolution, DesignError> {
    let mut residual = equation.relative_residual(&p);
    if p.nrows() <= MAX_REFINED_STATES {
        for _ in 0..MAX_REFINEMENTS {
            if residual <= 1e-14 {
                break;
            }
            let Ok(k) = equation.gain(&p) else { break };
            let Ok(candidate) = equation.newton_step(&k) else {
                break;
            };
            let candidate_residual = equation.relative_residual(&candidate);
            if candidate_residual.is_nan() || candidate_residual >= residual {
                break;
            }
            (p, residual) = (candidate, candidate_residual);
        }
    }
    if residual.is_nan() || residual > RESIDUAL_LIMIT {
        return Err(DesignError::Residual {
            relative: residual,
            limit: RESIDUAL_LIMIT,
        });
    }
    let min_eigenvalue = p.symmetric_eigenvalues().min();
    if min_eigenvalue < -PSD_TOL * p.norm() {
        return Err(DesignError::NotPositiveSemidefinite {
            what: "P",
            min_eigenvalue,
        });
    }
    let k = equation.gain(&p)?;
    let closed_loop = equation.a() - equation.b() * k;
    check_stable(&eigenvalues(&closed_loop)?, equation.domain())?;
    Ok(RiccatiSolution {
        p,
        relative_residual: residual,
        iterations,
    })
}

/// The continuous equation, checked, with `G = B R⁻¹ Bᵀ`.
struct Continuous<'m> {
    a: &'m Mat,
    b: &'m Mat,
    q: &'m Mat,
    r: &'m Mat,
    g: Mat,
}

impl Equation for Continuous<'_> {
    fn domain(&self) -> Domain {
        Domain::Continuous
    }
    fn a(&self) -> &Mat {
        self.a
    }
    fn b(&self) -> &Mat {
        self.b
    }
    fn gain(&self, p: &Mat) -> Result<Mat, DesignError> {
        continuous_gain(self.b, self.r, p)
    }
    fn relative_residual(&self, p: &Mat) -> f64 {
        let at_p = self.a.transpose() * p;
        let pgp = p * &self.g * p;
        let residual = &at_p + at_p.transpose() - &pgp + self.q;
        let p_norm = p.norm();
        let scale = 2.0 * self.a.norm() * p_norm + p_norm * p_norm * self.g.norm() + self.q.norm();
        residual.norm() / scale.max(f64::MIN_POSITIVE)
    }
    /// Newton–Kleinman: `(A − BK)ᵀ P + P (A − BK) + Q + Kᵀ R K = 0`.
    fn newton_step(&self, k: &Mat) -> Result<Mat, DesignError> {
        let closed_loop = self.a - self.b * k;
        lyapunov(&closed_loop, &(self.q + k.transpose() * self.r * k))
    }
}

/// The discrete equation, checked.
struct Discrete<'m> {
    a: &'m Mat,
    b: &'m Mat,
    q: &'m Mat,
    r: &'m Mat,
}

impl Equation for Discrete<'_> {
    fn domain(&self) -> Domain {
        Domain::Discrete
    }
    fn a(&self) -> &Mat {
        self.a
    }
    fn b(&self) -> &Mat {
        self.b
    }
    fn gain(&self, p: &Mat) -> Result<Mat, DesignError> {
        discrete_gain(self.a, self.b, self.r, p)
    }
    fn relative_residual(&self, p: &Mat) -> f64 {
        let at_p_a = self.a.transpose() * p * self.a;
        let Ok(k) = self.gain(p) else {
            return f64::INFINITY;
        };
        // Aᵀ P B (R + Bᵀ P B)⁻¹ Bᵀ P A = (Bᵀ P A)ᵀ K.
        let bt_p_a = self.b.transpose() * p * self.a;
        let correction = bt_p_a.transpose() * &k;
        let residual = &at_p_a - p - &correction + self.q;
        let p_norm = p.norm();
        let scale =
            self.a.norm_squared() * p_norm + p_norm + bt_p_a.norm() * k.norm() + self.q.norm();
        residual.norm() / scale.max(f64::MIN_POSITIVE)
    }
    /// Hewer: `(A − BK)ᵀ P (A − BK) − P + Q + Kᵀ R K = 0`.
    fn newton_step(&self, k: &Mat) -> Result<Mat, DesignError> {
        let closed_loop = self.a - self.b * k;
        stein(&closed_loop, &(self.q + k.transpose() * self.r * k))
    }
}

/// `K = R⁻¹ Bᵀ P` (the TRAS paper's Eq. 16) for a CARE solution `P`.
pub(crate) fn continuous_gain(b: &Mat, r: &Mat, p: &Mat) -> Result<Mat, DesignError> {
    let chol = Cholesky::new(r.clone()).ok_or(DesignError::NotPositiveDefinite { what: "R" })?;
    Ok(chol.solve(&(b.transpose() * p)))
}

/// `K = (R + Bᵀ P B)⁻¹ Bᵀ P A` for a DARE solution `P`.
pub(crate) fn discrete_gain(a: &Mat, b: &Mat, r: &Mat, p: &Mat) -> Result<Mat, DesignError> {
    let bt_p = b.transpose() * p;
    let s = symmetrise(&(r + &bt_p * b));
    let chol = Cholesky::new(s).ok_or(DesignError::NotPositiveDefinite {
        what: "R + Bᵀ P B"
    })?;
    Ok(chol.solve(&(bt_p * a)))
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    /// A random `(A, B, Q, R)` with `Q = MᵀM + εI`, `R = NᵀN + εI`.
    fn system(n: usize, m: usize, a_scale: f64, entries: &[f64]) -> (Mat, Mat, Mat, Mat) {
        let mut it = entries.iter().copied().cycle();
        let mut take = |rows, cols| Mat::from_fn(rows, cols, |_, _| it.next().unwrap_or(0.0));
        let a = take(n, n) * a_scale;
        let b = take(n, m);
        let mq = take(n, n);
        let nr = take(m, m);
        let eps = 1e-2;
        let q = mq.transpose() * &mq + Mat::identity(n, n) * eps;
        let r = nr.transpose() * &nr + Mat::identity(m, m) * eps;
        (a, b, q, r)
    }

    fn assert_symmetric_psd(p: &Mat) {
        assert!((p - p.transpose()).norm() <= 1e-12 * p.norm());
        assert!(p.symmetric_eigenvalues().min() >= -1e-10 * p.norm());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// CARE residual, computed here with an explicit R⁻¹, on random systems.
        #[test]
        fn care_residual_is_small(n in 1usize..=6, m in 1usize..=3, entries in prop::collection::vec(-2.0f64..2.0, 64)) {
            let (a, b, q, r) = system(n, m, 1.0, &entries);
            let solution = care(&a, &b, &q, &r).unwrap();
            let p = &solution.p;
            let r_inv = r.clone().try_inverse().unwrap();
            let pgp = p * &b * &r_inv * b.transpose() * p;
            let residual = a.transpose() * p + p * &a - &pgp + &q;
            let g = &b * &r_inv * b.transpose();
            let scale = 2.0 * a.norm() * p.norm() + p.norm_squared() * g.norm() + q.norm();
            prop_assert!(residual.norm() / scale < 1e-8, "residual {:e}", residual.norm() / scale);
            assert_symmetric_psd(p);
            let k = &r_inv * b.transpose() * p;
            let poles = eigenvalues(&(&a - &b * k)).unwrap();
            prop_assert!(poles.iter().all(|s| s.re < 0.0), "{poles:?}");
        }

        /// DARE residual on random systems (A scaled so that many are open-loop unstable).
        #[test]
        fn dare_residual_is_small(n in 1usize..=6, m in 1usize..=3, entries in prop::collection::vec(-2.0f64..2.0, 64)) {
            let (a, b, q, r) = system(n, m, 1.0 / (n as f64).sqrt(), &entries);
            let solution = dare(&a, &b, &q, &r).unwrap();
            let p = &solution.p;
            let s_inv = (&r + b.transpose() * p * &b).try_inverse().unwrap();
            let at_p_a = a.transpose() * p * &a;
            let bt_p_a = b.transpose() * p * &a;
            let correction = bt_p_a.transpose() * &s_inv * &bt_p_a;
            let residual = &at_p_a - p - &correction + &q;
            let k = &s_inv * &bt_p_a;
            let scale = a.norm_squared() * p.norm() + p.norm() + bt_p_a.norm() * k.norm() + q.norm();
            prop_assert!(residual.norm() / scale < 1e-8, "residual {:e}", residual.norm() / scale);
            assert_symmetric_psd(p);
            let poles = eigenvalues(&(&a - &b * k)).unwrap();
            prop_assert!(poles.iter().all(|z| z.norm() < 1.0), "{poles:?}");
        }
    }

    /// The sign iteration alone (before Newton refinement) already solves a well-conditioned
    /// problem: an unstable third-order plant.
    #[test]
    fn sign_function_solution_before_refinement() {
        let a = crate::linalg::matrix(&[[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [2.0, 1.0, -1.0]]);
        let b = crate::linalg::column(&[0.0, 0.0, 1.0]);
        let (q, r) = (Mat::identity(3, 3), Mat::identity(1, 1));
        let g = check_lqr(&a, &b, &q, &r, Domain::Continuous).unwrap();
        let mut h = Mat::zeros(6, 6);
        h.view_mut((0, 0), (3, 3)).copy_from(&a);
        h.view_mut((0, 3), (3, 3)).copy_from(&-&g);
        h.view_mut((3, 0), (3, 3)).copy_from(&-&q);
        h.view_mut((3, 3), (3, 3)).copy_from(&-a.transpose());
        let (w, iterations) = matrix_sign(h.clone()).unwrap();
        // sign(H)² = I and it commutes with H.
        assert!((&w * &w - Mat::identity(6, 6)).norm() < 1e-10);
        assert!((&w * &h - &h * &w).norm() < 1e-10 * h.norm());
        assert!(iterations < 30);
        let solution = care(&a, &b, &q, &r).unwrap();
        assert!(solution.relative_residual < 1e-14);
    }
}
