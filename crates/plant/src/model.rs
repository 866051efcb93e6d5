//! The plant interface.

use crate::encoders::{Encoders, dead_band};
use crate::rk4::{Stages, rk4};
use crate::stops::Stops;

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
/// assert_eq!(trms.encoders().counts(trms.angles(&x)), [1024, 0]);
/// ```
pub trait Plant<const N: usize> {
    /// Names of the two controlled axes, in input order (TRMS `pitch`, `yaw`).
    const AXES: [&'static str; 2];

    /// State derivative `ẋ = f(x, sat(u + d))`: `u` is the controller's command and `d` an
    /// additive input disturbance (same units). The disturbance enters *before* the actuator
    /// saturation, as a voltage added in the forward path ahead of the amplifier would.
    fn derivative(&self, x: &[f64; N], u: &[f64; 2], d: &[f64; 2]) -> [f64; N];

    /// One classical RK4 step of length `h` from `x` with `u` and `d` held
    /// ([`rk4`] of [`derivative`](Self::derivative)). A plant may override it
    /// to share work between the four stages, within rounding of the default.
    #[inline]
    fn rk4_step(&self, x: &[f64; N], u: &[f64; 2], d: &[f64; 2], h: f64) -> [f64; N]
    where
        Self: Sized,
    {
        rk4(x, h, &HeldInput { plant: self, u, d })
    }

    /// The plant's mechanical stops (default: none).
    fn stops(&self) -> Stops {
        Stops::NONE
    }

    /// State `x` after the [`stops`](Self::stops) ([`Stops::project`] on the angles and the
    /// states that carry their rates): what [`step_zoh`] applies after each RK4 step. Within
    /// the ranges (and without stops) `x` unchanged, bit for bit.
    ///
    /// ```
    /// use twinrotor_plant::{Plant, StopRange, Stops, Trms, TrmsParams, step_zoh};
    ///
    /// let stops = Stops { range: [StopRange::new(-0.7, 0.7), None] };
    /// let trms = Trms::new(TrmsParams { stops, ..twinrotor_rig::papers::taskin_plant() });
    /// // Past the lower pitch stop and falling: on the stop, at rest.
    /// let rest = trms.at_rest([-0.7, 0.0]);
    /// assert_eq!(trms.at_stops([-0.8, 0.0, -1.0, 0.0]), rest);
    /// // Resting there with the motors off, it stays, to the bit (1 ms step).
    /// assert_eq!(step_zoh(&trms, &rest, &[0.0; 2], &[0.0; 2], 1e-3, 1), rest);
    /// ```
    #[inline]
    fn at_stops(&self, x: [f64; N]) -> [f64; N] {
        x
    }

    /// The state at rest with the axes at `angles`, rad: every rate 0 (and the TRAS's rotors
    /// stopped). `[0, 0]` is the all-zero state the papers start from.
    fn at_rest(&self, angles: [f64; 2]) -> [f64; N];

    /// The state where the rig rests at power-up: [`at_rest`](Self::at_rest) at the encoders'
    /// [`rest_angle`](Encoders::rest_angle) (on its lower stop, say).
    fn rest_state(&self) -> [f64; N] {
        self.at_rest(self.encoders().rest_angle)
    }

    /// The two measured angles (rad) of state `x`.
    fn angles(&self, x: &[f64; N]) -> [f64; 2];

    /// The two angular rates (rad/s) of state `x`.
    fn rates(&self, x: &[f64; N]) -> [f64; 2];

    /// Symmetric actuator limits `|u_i| <= limit[i]` (rig units).
    fn input_limits(&self) -> [f64; 2];

    /// Encoder resolution of the rig, counts per revolution, per axis.
    fn counts_per_rev(&self) -> [u32; 2] {
        self.encoders().counts_per_rev
    }

    /// The rig's encoders: resolution, direction and power-up angle ([`Encoders`]).
    fn encoders(&self) -> Encoders;

    /// The same plant with each rotor's thrust scaled by `gain` relative to the model's
    /// (`[1, 1]` = nominal), for fault studies.
    fn with_thrust_gain(&self, gain: [f64; 2]) -> Self
    where
        Self: Sized;

    /// Per motor: the command magnitude below which the rotor does not turn, rig units
    /// (see [`dead_band`]); none by default.
    fn dead_band(&self) -> [f64; 2] {
        [0.0; 2]
    }

    /// Per motor: the time constant of its first-order lag behind the command, s
    /// ([`Motors`](crate::Motors)); none by default (the papers' models).
    fn motor_lag(&self) -> [f64; 2] {
        [0.0; 2]
    }

    /// The input after disturbance and actuator saturation, `sat(u + d)`: what the motors
    /// are driven towards. A NaN input is treated as 0 so that it cannot poison the state.
    #[inline]
    fn saturated(&self, u: &[f64; 2], d: &[f64; 2]) -> [f64; 2] {
        let lim = self.input_limits();
        let sat = |v: f64, l: f64| if v.is_nan() { 0.0 } else { v.max(-l).min(l) };
        [sat(u[0] + d[0], lim[0]), sat(u[1] + d[1], lim[1])]
    }

    /// The input after disturbance, actuator saturation and the motors' dead band,
    /// `db(sat(u + d))` ([`saturated`](Self::saturated), then [`dead_band`]).
    #[inline]
    fn actuator(&self, u: &[f64; 2], d: &[f64; 2]) -> [f64; 2] {
        let band = self.dead_band();
        let [a, b] = self.saturated(u, d);
        [dead_band(a, band[0]), dead_band(b, band[1])]
    }
}

/// One classical RK4 step of length `h` with the input held constant over the step
/// ([`Plant::rk4_step`]: the plant's own, which may share work between the four stages).
///
/// ```
/// use twinrotor_plant::{Plant, Trms, TrmsParams, rk4_step};
///
/// // Held at the gravity voltage, the beam at θ = 0 stays (1 ms step).
/// let trms = twinrotor_rig::papers::taskin_trms();
/// let u = [twinrotor_rig::papers::taskin_plant().gravity_voltage(0.0), 0.0];
/// let x = rk4_step(&trms, &[0.0; 4], &u, &[0.0; 2], 1e-3);
/// assert!(x[0].abs() < 1e-12 && trms.rates(&x)[0].abs() < 1e-9);
/// ```
pub fn rk4_step<const N: usize, P: Plant<N>>(
    plant: &P,
    x: &[f64; N],
    u: &[f64; 2],
    d: &[f64; 2],
    h: f64,
) -> [f64; N] {
    plant.rk4_step(x, u, d, h)
}

/// A [`Plant`]'s [`derivative`](Plant::derivative) with the input `u` and disturbance `d` of
/// one step: the stages of the default [`Plant::rk4_step`].
///
/// ```
/// use twinrotor_plant::model::HeldInput;
/// use twinrotor_plant::rk4::rk4;
/// use twinrotor_plant::{Plant, Tras};
///
/// // The TRAS keeps the default RK4 step: the same bits.
/// let (tras, x, u, d) = (twinrotor_rig::papers::inteco_tras(), [0.1, 0.0, 0.0, -0.2, 0.0, 0.0], [0.3, 0.5], [0.0; 2]);
/// let held = HeldInput { plant: &tras, u: &u, d: &d };
/// assert_eq!(rk4(&x, 0.01, &held), tras.rk4_step(&x, &u, &d, 0.01));
/// ```
pub struct HeldInput<'a, P> {
    /// The plant.
    pub plant: &'a P,
    /// Its input over the step.
    pub u: &'a [f64; 2],
    /// Its input disturbance over the step.
    pub d: &'a [f64; 2],
}

impl<const N: usize, P: Plant<N>> Stages<N> for HeldInput<'_, P> {
    #[inline(always)]
    fn derivative(&self, x: &[f64; N]) -> [f64; N] {
        self.plant.derivative(x, self.u, self.d)
    }
}

/// Advance the plant over one control period `dt` with the input held (zero-order hold),
/// in `substeps` equal RK4 steps (`substeps = 0` is treated as 1), each followed by the
/// plant's stops ([`Plant::at_stops`]; a plant without stops integrates plain RK4).
///
/// ```
/// use twinrotor_plant::{Plant, Trms, step_zoh};
///
/// // 10 ms at +5 V on the pitch motor, in 10 steps of 1 ms: the beam starts to fall
/// // (5 V is less than the gravity voltage) and the motor's torque on yaw (K_yp) turns it.
/// let (trms, u, d) = (twinrotor_rig::papers::taskin_trms(), [5.0, 0.0], [0.0; 2]);
/// let x = step_zoh(&trms, &[0.0; 4], &u, &d, 0.01, 10);
/// let [pitch_rate, yaw_rate] = trms.rates(&x);
/// assert!(pitch_rate < 0.0 && yaw_rate > 0.0);
/// // No substeps is one step.
/// assert_eq!(step_zoh(&trms, &x, &u, &d, 0.01, 0), step_zoh(&trms, &x, &u, &d, 0.01, 1));
/// ```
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
        x = plant.at_stops(plant.rk4_step(&x, u, d, h));
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Undamped oscillator `ẍ = −ω² x + u` with known solution, as a [`Plant`].
    struct Oscillator {
        omega: f64,
    }

    impl Plant<2> for Oscillator {
        const AXES: [&'static str; 2] = ["x", "unused"];
        fn derivative(&self, x: &[f64; 2], u: &[f64; 2], d: &[f64; 2]) -> [f64; 2] {
            [x[1], -self.omega * self.omega * x[0] + u[0] + d[0]]
        }
        fn at_rest(&self, [x, _]: [f64; 2]) -> [f64; 2] {
            [x, 0.0]
        }
        fn angles(&self, x: &[f64; 2]) -> [f64; 2] {
            [x[0], 0.0]
        }
        fn rates(&self, x: &[f64; 2]) -> [f64; 2] {
            [x[1], 0.0]
        }
        fn input_limits(&self) -> [f64; 2] {
            [f64::INFINITY; 2]
        }
        fn encoders(&self) -> Encoders {
            Encoders::new([1; 2])
        }
        fn with_thrust_gain(&self, _: [f64; 2]) -> Self {
            Self { omega: self.omega }
        }
    }

    fn error_after(t_end: f64, dt: f64, substeps: u32) -> f64 {
        let osc = Oscillator { omega: 2.0 };
        // Constant input u = 4: x(t) = 1 + (x0 − 1) cos 2t with x0 = 0 → x = 1 − cos 2t.
        let mut x = [0.0, 0.0];
        let n = (t_end / dt).round() as usize;
        for _ in 0..n {
            x = step_zoh(&osc, &x, &[4.0, 0.0], &[0.0; 2], dt, substeps);
        }
        let exact = 1.0 - libm::cos(2.0 * t_end);
        (x[0] - exact).abs()
    }

    #[test]
    fn rk4_matches_the_analytic_solution_with_fourth_order_convergence() {
        let coarse = error_after(10.0, 0.02, 1);
        let fine = error_after(10.0, 0.01, 1);
        assert!(coarse < 1e-6, "coarse error {coarse}");
        let order = libm::log2(coarse / fine);
        assert!((order - 4.0).abs() < 0.2, "observed order {order}");
    }

    #[test]
    fn substeps_refine_within_a_held_period() {
        // 10 substeps of 2 ms must equal 1 step of 2 ms repeated 10 times at a 20 ms period.
        let fine = error_after(10.0, 0.02, 10);
        let direct = error_after(10.0, 0.002, 1);
        assert!((fine - direct).abs() < 1e-12);
        assert!(fine < error_after(10.0, 0.02, 1) / 1000.0);
    }
}
