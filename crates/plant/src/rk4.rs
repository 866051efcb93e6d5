//! Fixed-step classical Runge–Kutta integration.

use crate::model::Plant;

/// One classical RK4 step of length `h` with the input held constant over the step.
pub fn rk4_step<const N: usize, P: Plant<N>>(
    plant: &P,
    x: &[f64; N],
    u: &[f64; 2],
    d: &[f64; 2],
    h: f64,
) -> [f64; N] {
    let shifted = |k: &[f64; N], s: f64| -> [f64; N] { core::array::from_fn(|i| x[i] + s * k[i]) };
    let k1 = plant.derivative(x, u, d);
    let k2 = plant.derivative(&shifted(&k1, h / 2.0), u, d);
    let k3 = plant.derivative(&shifted(&k2, h / 2.0), u, d);
    let k4 = plant.derivative(&shifted(&k3, h), u, d);
    core::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// Advance the plant over one control period `dt` with the input held (zero-order hold),
/// in `substeps` equal RK4 steps (`substeps = 0` is treated as 1).
pub fn step_zoh<const N: usize, P: Plant<N>>(
    plant: &P,
    x: &[f64; N],
    u: &[f64; 2],
    d: &[f64; 2],
    dt: f64,
    substeps: u32,
) -> [f64; N] {
    let n = substeps.max(1);
    let h = dt / f64::from(n);
    let mut x = *x;
    for _ in 0..n {
        x = rk4_step(plant, &x, u, d, h);
    }
    x
}
