//! Numeric linearisation `ẋ ≈ A (x − x0) + B (u − u0)` by central differences.

use crate::model::Plant;

/// Jacobians of a plant at an operating point.
///
/// ```
/// use twinrotor_plant::{Tras, TrasParams, linearise};
///
/// // TRAS at rest: gravity pulls the beam back (`∂ẋ5/∂x4 = g_sin < 0`), a stable pendulum.
/// let lin = linearise(&twinrotor_rig::papers::inteco_tras(), &[0.0; 6], &[0.0; 2]);
/// let g_sin = twinrotor_rig::papers::inteco_plant().gravity[1];
/// assert!(g_sin < 0.0 && (lin.a[4][3] - g_sin).abs() < 1e-9);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linearisation<const N: usize> {
    /// `A[i][j] = ∂f_i/∂x_j`.
    pub a: [[f64; N]; N],
    /// `B[i][k] = ∂f_i/∂u_k`.
    pub b: [[f64; 2]; N],
}

/// Jacobians of `plant` at `(x0, u0)` (zero disturbance) by central differences with step
/// `1e-6 · max(1, |v|)` per variable (the step and its error: `docs/architecture.md`
/// §Numerics).
///
/// ```
/// use twinrotor_plant::{Trms, TrmsParams, linearise};
///
/// // Hover at θ = 0: pitch damping −B_p/(J_p + m l²) (appendix (a.5)), 1/s.
/// let p = twinrotor_rig::papers::taskin_plant();
/// let lin = linearise(&Trms::new(p), &[0.0; 4], &[0.0; 2]);
/// let j_pitch = p.inertias(0.0)[0];
/// assert!((lin.a[2][2] + p.b_p / j_pitch).abs() < 1e-6);
/// assert!((lin.b[2][0] - p.k_pp / j_pitch).abs() < 1e-6);
/// ```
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
