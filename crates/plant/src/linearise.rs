//! Numeric linearisation `ẋ ≈ A (x − x0) + B (u − u0)` by central differences.

use crate::model::Plant;

/// Jacobians of a plant at an operating point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linearisation<const N: usize> {
    /// `A[i][j] = ∂f_i/∂x_j`.
    pub a: [[f64; N]; N],
    /// `B[i][k] = ∂f_i/∂u_k`.
    pub b: [[f64; 2]; N],
}

/// Jacobians of `plant` at `(x0, u0)` (zero disturbance) by central differences.
///
/// The step for each variable is `1e-6 · max(1, |v|)`: the truncation error of a central
/// difference is `O(h²)` (≈1e-12 relative here) and the rounding error `O(ε/h)` (≈1e-10).
/// Central differences need the derivative to be smooth at the point; the `|ω|` friction terms
/// of the TRAS are not differentiable at `ω = 0` but are multiplied by `Ω = 0` there, so the
/// symmetric quotient is exact.
pub fn linearise<const N: usize, P: Plant<N>>(
    plant: &P,
    x0: &[f64; N],
    u0: &[f64; 2],
) -> Linearisation<N> {
    let zero = [0.0; 2];
    let step = |v: f64| 1e-6 * v.abs().max(1.0);
    let mut a = [[0.0; N]; N];
    for j in 0..N {
        let h = step(x0[j]);
        let (mut xp, mut xm) = (*x0, *x0);
        xp[j] += h;
        xm[j] -= h;
        let (fp, fm) = (
            plant.derivative(&xp, u0, &zero),
            plant.derivative(&xm, u0, &zero),
        );
        for i in 0..N {
            a[i][j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let mut b = [[0.0; 2]; N];
    for k in 0..2 {
        let h = step(u0[k]);
        let (mut up, mut um) = (*u0, *u0);
        up[k] += h;
        um[k] -= h;
        let (fp, fm) = (
            plant.derivative(x0, &up, &zero),
            plant.derivative(x0, &um, &zero),
        );
        for i in 0..N {
            b[i][k] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    Linearisation { a, b }
}
