//! The plant interface.

use core::f64::consts::TAU;

/// A continuous-time nonlinear plant with `N` states and two inputs.
///
/// Inputs are in the rig's units (TRMS: volts, TRAS: normalised `[-1, 1]`); the plant applies its
/// own actuator limits, so `derivative` is defined for any finite input.
///
/// ```
/// use twinrotor_plant::{Plant, Trms};
///
/// let trms = twinrotor_rig::papers::taskin_trms();
/// // Beyond the pitch amplifier's limit (V): saturated; a NaN command drives 0 V.
/// let [pitch_limit, _] = twinrotor_rig::papers::taskin().actuator.limits;
/// assert_eq!(trms.actuator(&[2.0 * pitch_limit, f64::NAN], &[0.0; 2]), [pitch_limit, 0.0]);
/// // A quarter turn of pitch on the 4096-count encoder.
/// let x = [core::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0];
/// assert_eq!(trms.encoder_counts(&x), [1024, 0]);
/// ```
pub trait Plant<const N: usize> {
    /// Names of the two controlled axes, in input order (TRMS `pitch`, `yaw`).
    const AXES: [&'static str; 2];

    /// State derivative `ẋ = f(x, sat(u + d))`: `u` is the controller's command and `d` an
    /// additive input disturbance (same units). The disturbance enters *before* the actuator
    /// saturation, as a voltage added in the forward path ahead of the amplifier would.
    fn derivative(&self, x: &[f64; N], u: &[f64; 2], d: &[f64; 2]) -> [f64; N];

    /// One classical RK4 step of length `h` from `x` with `u` and `d` held
    /// ([`rk4`](crate::rk4::rk4) of [`derivative`](Self::derivative)). A plant may override it
    /// to share work between the four stages, within rounding of the default.
    #[inline]
    fn rk4_step(&self, x: &[f64; N], u: &[f64; 2], d: &[f64; 2], h: f64) -> [f64; N]
    where
        Self: Sized,
    {
        crate::rk4::rk4(x, h, &crate::rk4::HeldInput { plant: self, u, d })
    }

    /// The two measured angles (rad) of state `x`.
    fn angles(&self, x: &[f64; N]) -> [f64; 2];

    /// The two angular rates (rad/s) of state `x`.
    fn rates(&self, x: &[f64; N]) -> [f64; 2];

    /// Symmetric actuator limits `|u_i| <= limit[i]` (rig units).
    fn input_limits(&self) -> [f64; 2];

    /// Encoder resolution of the rig, counts per revolution, per axis.
    fn counts_per_rev(&self) -> [u32; 2];

    /// The same plant with each rotor's thrust scaled by `gain` relative to the model's
    /// (`[1, 1]` = nominal), for fault studies.
    fn with_thrust_gain(&self, gain: [f64; 2]) -> Self
    where
        Self: Sized;

    /// The angles as the rig's encoders would report them: counts, rounded to the nearest count
    /// (no wrap-around here: the counter width is the firmware's concern).
    fn encoder_counts(&self, x: &[f64; N]) -> [i64; 2] {
        let a = self.angles(x);
        let c = self.counts_per_rev();
        [
            libm::round(a[0] / TAU * f64::from(c[0])) as i64,
            libm::round(a[1] / TAU * f64::from(c[1])) as i64,
        ]
    }

    /// The input after disturbance and actuator saturation, `sat(u + d)`. A NaN input is
    /// treated as 0 so that it cannot poison the state.
    #[inline]
    fn actuator(&self, u: &[f64; 2], d: &[f64; 2]) -> [f64; 2] {
        let lim = self.input_limits();
        let sat = |v: f64, l: f64| if v.is_nan() { 0.0 } else { v.max(-l).min(l) };
        [sat(u[0] + d[0], lim[0]), sat(u[1] + d[1], lim[1])]
    }
}
