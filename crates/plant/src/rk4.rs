//! Fixed-step classical Runge–Kutta integration of `ẋ = f(x)` (the plant-facing steps are in
//! [`crate::model`]).

/// The right-hand side `ẋ = f(x)` of one RK4 step, with whatever the step holds fixed (the
/// input, values shared by its stages) inside.
///
/// ```
/// use twinrotor_plant::rk4::{Stages, rk4};
///
/// struct Decay; // ẋ = −x
/// impl Stages<1> for Decay {
///     fn derivative(&self, x: &[f64; 1]) -> [f64; 1] {
///         [-x[0]]
///     }
/// }
/// // One step of 0.1 s: RK4's local error is about h⁵/120.
/// let x = rk4(&[1.0], 0.1, &Decay);
/// assert!((x[0] - (-0.1f64).exp()).abs() < 1e-7);
/// ```
pub trait Stages<const N: usize> {
    /// `f(x)` at one stage.
    fn derivative(&self, x: &[f64; N]) -> [f64; N];

    /// `f(x)` at the first stage, the step's start (where values shared by the stages may be
    /// exact already); [`derivative`](Self::derivative) unless overridden, and equal to it.
    #[inline(always)]
    fn derivative_at_start(&self, x: &[f64; N]) -> [f64; N] {
        self.derivative(x)
    }
}

/// One classical RK4 step of length `h` of `ẋ = f(x)` from `x`: `f` is evaluated at the four
/// stages in order (at `x` itself first). Example: [`Stages`].
#[inline(always)]
pub fn rk4<const N: usize>(x: &[f64; N], h: f64, f: &impl Stages<N>) -> [f64; N] {
    let shifted = |k: &[f64; N], s: f64| -> [f64; N] { core::array::from_fn(|i| x[i] + s * k[i]) };
    let k1 = f.derivative_at_start(x);
    let k2 = f.derivative(&shifted(&k1, h / 2.0));
    let k3 = f.derivative(&shifted(&k2, h / 2.0));
    let k4 = f.derivative(&shifted(&k3, h));
    core::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}
