//! TRMS / 2-DOF helicopter (Taskin 2014, Eq. 1–2, Table 1 = Quanser 2-DOF Helicopter).
//!
//! State `[θ, ψ, θ̇, ψ̇]` (pitch, yaw in rad; rates in rad/s), inputs `[u_p, u_y]` in volts:
//!
//! ```text
//! (J_p + m l²)          θ̈ = K_pp u_p + K_py u_y − B_p θ̇ − m g l cos θ − m l² sin θ cos θ ψ̇²
//! (J_y + m l² cos² θ)   ψ̈ = K_yp u_p + K_yy u_y − B_y ψ̇ + 2 m l² sin θ cos θ θ̇ ψ̇
//! ```
//!
//! Readings (see `docs/taskin-trms.md` §Deviations):
//! - The inertias are `J + m l²` (pitch) and `J + m l² cos² θ` (yaw), as the appendix's (a.5)
//!   divides by `J + m l²`; Eq. 1–2 print the bare `J`. [`TrmsParams::point_mass_inertia`]
//!   switches to the literal reading for comparison.
//! - Eq. 2's `sin ψ` is a typo for `sin θ` (the Coriolis term of a pitching arm).

use crate::encoders::Encoders;
use crate::model::Plant;
use crate::near::SinCosNear;
use crate::rk4::{Stages, rk4};
use crate::stops::Stops;

/// Physical parameters (Taskin Table 1) and rig limits.
///
/// ```
/// use twinrotor_plant::TrmsParams;
///
/// let p = twinrotor_rig::papers::taskin_plant();
/// // J_p + m l² at any pitch; the yaw inertia shrinks with cos² θ, kg·m².
/// let [j_pitch, j_yaw] = p.inertias(0.5);
/// assert_eq!(j_pitch, p.inertias(0.0)[0]);
/// assert!(j_yaw < p.inertias(0.0)[1]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrmsParams {
    /// Pitch moment of inertia `J_p`, kg·m².
    pub j_p: f64,
    /// Yaw moment of inertia `J_y`, kg·m².
    pub j_y: f64,
    /// Pitch viscous damping `B_p`, N·m·s/rad.
    pub b_p: f64,
    /// Yaw viscous damping `B_y`, N·m·s/rad.
    pub b_y: f64,
    /// Pitch-motor torque on pitch `K_pp`, N·m/V.
    pub k_pp: f64,
    /// Yaw-motor torque on pitch `K_py`, N·m/V.
    pub k_py: f64,
    /// Yaw-motor torque on yaw `K_yy`, N·m/V.
    pub k_yy: f64,
    /// Pitch-motor torque on yaw `K_yp`, N·m/V.
    pub k_yp: f64,
    /// Centre-of-mass distance from the pitch axis `l_cm`, m.
    pub l_cm: f64,
    /// Moving mass `m`, kg.
    pub m: f64,
    /// Gravitational acceleration, m/s² (9.81 as in the papers).
    pub g: f64,
    /// Add the point-mass inertia `m l²` to `J_p` and `m l² cos² θ` to `J_y` (the reading that
    /// matches (a.5) and Table 4). `false` is the literal Eq. 1–2.
    pub point_mass_inertia: bool,
    /// Amplifier limits, V: pitch ±24, yaw ±15 (Quanser).
    pub voltage_limit: [f64; 2],
    /// The encoders: resolution, direction, power-up angle.
    pub encoders: Encoders,
    /// Per motor: command magnitude below which the rotor does not turn, rig units (the
    /// papers' models: 0).
    pub dead_band: [f64; 2],
    /// Per motor: the time constant of its first-order lag behind the command, s
    /// ([`Motors`](crate::Motors); the papers' models: 0).
    pub motor_lag: [f64; 2],
    /// Thrust of each rotor relative to the model's, `[pitch motor, yaw motor]` (1 = nominal;
    /// fault studies: a damaged propeller). Scales that motor's torques `K_·p u_p` / `K_·y u_y`.
    pub thrust_gain: [f64; 2],
    /// Mechanical stops `[pitch, yaw]` ([`Stops`]; [`Stops::NONE`] in the papers' model):
    /// applied after each RK4 step. A beam resting on its lower pitch stop `θ_s` lifts off
    /// above [`Self::gravity_voltage`]`(θ_s)` on the pitch motor.
    pub stops: Stops,
}

impl TrmsParams {
    /// The inertias `[J_pitch, J_yaw]` at pitch `theta`, kg·m²: `J_p + m l²`, `J_y + m l² cos² θ`
    /// with [`Self::point_mass_inertia`], else the bare `J_p`, `J_y`.
    pub fn inertias(&self, theta: f64) -> [f64; 2] {
        self.inertias_at_cos(libm::cos(theta))
    }

    /// [`Self::inertias`] from `cos θ` (the derivative has it from `sincos` already; `libm`'s
    /// `sincos` and `cos` give the same bits).
    #[inline]
    fn inertias_at_cos(&self, cos_theta: f64) -> [f64; 2] {
        if self.point_mass_inertia {
            let ml2 = self.m * self.l_cm * self.l_cm;
            [self.j_p + ml2, self.j_y + ml2 * cos_theta * cos_theta]
        } else {
            [self.j_p, self.j_y]
        }
    }

    /// Voltage that holds the pitch axis at angle `theta` against gravity with no yaw input:
    /// `m g l cos θ / K_pp`, V (the feed-forward of (a.12)).
    ///
    /// ```
    /// let p = twinrotor_rig::papers::taskin_plant();
    /// let hover = p.gravity_voltage(0.0);
    /// assert!((hover - p.m * p.g * p.l_cm / p.k_pp).abs() < 1e-12);
    /// // cos 60° = ½: half that voltage holds the beam 60° up.
    /// assert!((p.gravity_voltage(core::f64::consts::FRAC_PI_3) - hover / 2.0).abs() < 1e-12);
    /// ```
    pub fn gravity_voltage(&self, theta: f64) -> f64 {
        self.m * self.g * self.l_cm * libm::cos(theta) / self.k_pp
    }

    /// Multiply each physical parameter by `factor(name)`, called once per parameter in a fixed
    /// order with the field's name: `j_p, j_y, b_p, b_y, k_pp, k_py, k_yy, k_yp, l_cm, m` (for
    /// robustness studies). `g`, the amplifier limits and the encoders are not the rig's
    /// uncertain physics and stay.
    ///
    /// ```
    /// use twinrotor_plant::TrmsParams;
    ///
    /// let mut p = twinrotor_rig::papers::taskin_plant();
    /// p.scale_physical(|name| if name == "m" { 1.1 } else { 1.0 });
    /// assert_eq!(p.m, 1.1 * twinrotor_rig::papers::taskin_plant().m);
    /// assert_eq!(p.g, 9.81);
    /// ```
    pub fn scale_physical(&mut self, mut factor: impl FnMut(&'static str) -> f64) {
        for (name, value) in [
            ("j_p", &mut self.j_p),
            ("j_y", &mut self.j_y),
            ("b_p", &mut self.b_p),
            ("b_y", &mut self.b_y),
            ("k_pp", &mut self.k_pp),
            ("k_py", &mut self.k_py),
            ("k_yy", &mut self.k_yy),
            ("k_yp", &mut self.k_yp),
            ("l_cm", &mut self.l_cm),
            ("m", &mut self.m),
        ] {
            *value *= factor(name);
        }
    }
}

/// The TRMS / 2-DOF helicopter model (Taskin Eq. 1–2 with the (a.5) inertias).
///
/// ```
/// use twinrotor_plant::{Plant, Trms};
///
/// // At the gravity voltage the beam hovers at θ = 0: no pitch acceleration (rad/s²).
/// let trms = twinrotor_rig::papers::taskin_trms();
/// let u = [trms.params.gravity_voltage(0.0), 0.0];
/// let [_, _, theta_ddot, _] = trms.derivative(&[0.0; 4], &u, &[0.0; 2]);
/// assert!(theta_ddot.abs() < 1e-12);
/// // Half the pitch rotor's thrust: the beam falls.
/// let weak = trms.with_thrust_gain([0.5, 1.0]);
/// assert!(weak.derivative(&[0.0; 4], &u, &[0.0; 2])[2] < 0.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trms {
    /// Its parameters.
    pub params: TrmsParams,
}

impl Trms {
    /// A model with the given parameters.
    pub fn new(params: TrmsParams) -> Self {
        Self { params }
    }
}

impl Trms {
    /// The motor voltages the model's torques act on: `sat(u + d)` scaled by each rotor's
    /// thrust gain.
    #[inline]
    fn motor_inputs(&self, u: &[f64; 2], d: &[f64; 2]) -> [f64; 2] {
        let p = &self.params;
        let [u_p, u_y] = self.actuator(u, d);
        [p.thrust_gain[0] * u_p, p.thrust_gain[1] * u_y]
    }

    /// [`Plant::derivative`] for the [`motor_inputs`](Self::motor_inputs) `[u_p, u_y]`, with
    /// `(sin θ, cos θ)` of the state's pitch given.
    #[inline(always)]
    fn derivative_at(&self, x: &[f64; 4], [u_p, u_y]: [f64; 2], (s, c): (f64, f64)) -> [f64; 4] {
        let p = &self.params;
        let [_theta, _psi, theta_dot, psi_dot] = *x;
        let ml2 = p.m * p.l_cm * p.l_cm;
        let [j_pitch, j_yaw] = p.inertias_at_cos(c);
        let theta_ddot = (p.k_pp * u_p + p.k_py * u_y
            - p.b_p * theta_dot
            - p.m * p.g * p.l_cm * c
            - ml2 * s * c * psi_dot * psi_dot)
            / j_pitch;
        let psi_ddot = (p.k_yp * u_p + p.k_yy * u_y - p.b_y * psi_dot
            + 2.0 * ml2 * s * c * theta_dot * psi_dot)
            / j_yaw;
        [theta_dot, psi_dot, theta_ddot, psi_ddot]
    }
}

/// The stages of one TRMS RK4 step: the motor inputs and the pitch's sine and cosine near the
/// step's start.
struct TrmsStages<'a> {
    plant: &'a Trms,
    inputs: [f64; 2],
    near: SinCosNear,
}

impl Stages<4> for TrmsStages<'_> {
    #[inline(always)]
    fn derivative(&self, x: &[f64; 4]) -> [f64; 4] {
        self.plant.derivative_at(x, self.inputs, self.near.at(x[0]))
    }

    #[inline(always)]
    fn derivative_at_start(&self, x: &[f64; 4]) -> [f64; 4] {
        self.plant.derivative_at(x, self.inputs, self.near.anchor())
    }
}

impl Plant<4> for Trms {
    const AXES: [&'static str; 2] = ["pitch", "yaw"];

    #[inline]
    fn derivative(&self, x: &[f64; 4], u: &[f64; 2], d: &[f64; 2]) -> [f64; 4] {
        self.derivative_at(x, self.motor_inputs(u, d), libm::sincos(x[0]))
    }

    /// RK4 with `sin θ`, `cos θ` of the stages from the step's start ([`SinCosNear`]): one
    /// `libm::sincos` per step instead of four; within an ulp or two of the default.
    #[inline]
    fn rk4_step(&self, x: &[f64; 4], u: &[f64; 2], d: &[f64; 2], h: f64) -> [f64; 4] {
        let stages = TrmsStages {
            plant: self,
            inputs: self.motor_inputs(u, d),
            near: SinCosNear::new(x[0]),
        };
        rk4(x, h, &stages)
    }

    fn stops(&self) -> Stops {
        self.params.stops
    }

    #[inline]
    fn at_stops(&self, [theta, psi, theta_dot, psi_dot]: [f64; 4]) -> [f64; 4] {
        let ([theta, psi], [theta_dot, psi_dot]) = self
            .params
            .stops
            .project([theta, psi], [theta_dot, psi_dot]);
        [theta, psi, theta_dot, psi_dot]
    }

    fn at_rest(&self, [theta, psi]: [f64; 2]) -> [f64; 4] {
        [theta, psi, 0.0, 0.0]
    }

    fn angles(&self, x: &[f64; 4]) -> [f64; 2] {
        [x[0], x[1]]
    }

    fn rates(&self, x: &[f64; 4]) -> [f64; 2] {
        [x[2], x[3]]
    }

    fn input_limits(&self) -> [f64; 2] {
        self.params.voltage_limit
    }

    fn encoders(&self) -> Encoders {
        self.params.encoders
    }

    fn dead_band(&self) -> [f64; 2] {
        self.params.dead_band
    }

    fn motor_lag(&self) -> [f64; 2] {
        self.params.motor_lag
    }

    fn with_thrust_gain(&self, gain: [f64; 2]) -> Self {
        let mut plant = *self;
        plant.params.thrust_gain = gain;
        plant
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // matrix entries by (row, column) read clearest
mod tests {
    use super::*;
    use crate::linearise;

    /// (a.5) of the Taskin appendix, computed from Table 1 by hand.
    fn a5() -> ([[f64; 4]; 4], [[f64; 2]; 4]) {
        let p = crate::test_papers::taskin_plant();
        let ml2 = p.m * p.l_cm * p.l_cm;
        let (jp, jy) = (p.j_p + ml2, p.j_y + ml2);
        let a = [
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [0.0, 0.0, -p.b_p / jp, 0.0],
            [0.0, 0.0, 0.0, -p.b_y / jy],
        ];
        let b = [
            [0.0, 0.0],
            [0.0, 0.0],
            [p.k_pp / jp, p.k_py / jp],
            [p.k_yp / jy, p.k_yy / jy],
        ];
        (a, b)
    }

    fn close(x: f64, y: f64, rel: f64) -> bool {
        (x - y).abs() <= rel * y.abs().max(1e-300) || (x == 0.0 && y.abs() < 1e-9)
    }

    #[test]
    fn linearisation_at_zero_reproduces_a5() {
        let lin = linearise(
            &Trms::new(crate::test_papers::taskin_plant()),
            &[0.0; 4],
            &[0.0; 2],
        );
        let (a, b) = a5();
        for i in 0..4 {
            for j in 0..4 {
                let ok = if a[i][j] == 0.0 {
                    lin.a[i][j].abs() < 1e-9
                } else {
                    close(lin.a[i][j], a[i][j], 1e-6)
                };
                assert!(ok, "A[{i}][{j}] = {} vs (a.5) {}", lin.a[i][j], a[i][j]);
            }
            for k in 0..2 {
                let ok = if b[i][k] == 0.0 {
                    lin.b[i][k].abs() < 1e-9
                } else {
                    close(lin.b[i][k], b[i][k], 1e-6)
                };
                assert!(ok, "B[{i}][{k}] = {} vs (a.5) {}", lin.b[i][k], b[i][k]);
            }
        }
        // The gravity term linearises to 0 at θ = 0 (d cos/dθ = 0): (a.5) has no A[2][0].
        assert!(lin.a[2][0].abs() < 1e-9);
    }

    /// The derivative takes the inertia's `cos θ` from `sincos`; that must be the bits of
    /// `cos`, so that [`TrmsParams::inertias`] and the model agree exactly.
    #[test]
    fn sincos_cosine_is_cos_bit_for_bit() {
        for k in -20_000..=20_000 {
            let theta = f64::from(k) * 2.5e-4 + 1.234_567e-9;
            assert_eq!(
                libm::sincos(theta).1.to_bits(),
                libm::cos(theta).to_bits(),
                "{theta}"
            );
        }
    }

    #[test]
    fn gravity_voltage_holds_pitch() {
        let trms = Trms::new(crate::test_papers::taskin_plant());
        let u_ff = trms.params.gravity_voltage(0.0);
        assert!((u_ff - 12.38).abs() < 0.01, "u_ff = {u_ff}");
        let f = trms.derivative(&[0.0; 4], &[u_ff, 0.0], &[0.0; 2]);
        assert!(f[2].abs() < 1e-12, "pitch acceleration at hover {}", f[2]);
    }

    #[test]
    fn saturation_and_disturbance_enter_before_the_plant() {
        let trms = Trms::new(crate::test_papers::taskin_plant());
        let big = trms.derivative(&[0.0; 4], &[1e3, 1e3], &[0.0; 2]);
        let lim = trms.derivative(&[0.0; 4], &[24.0, 15.0], &[0.0; 2]);
        assert_eq!(big, lim);
        let dist = trms.derivative(&[0.0; 4], &[10.0, 0.0], &[2.0, 0.0]);
        let sum = trms.derivative(&[0.0; 4], &[12.0, 0.0], &[0.0; 2]);
        assert_eq!(dist, sum);
        let nan = trms.derivative(&[0.0; 4], &[f64::NAN, 0.0], &[0.0; 2]);
        assert!(nan.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn literal_inertia_reading_is_selectable() {
        let p = TrmsParams {
            point_mass_inertia: false,
            ..crate::test_papers::taskin_plant()
        };
        let lin = linearise(&Trms::new(p), &[0.0; 4], &[0.0; 2]);
        assert!(close(lin.a[2][2], -p.b_p / p.j_p, 1e-6));
        assert!(close(lin.b[3][1], p.k_yy / p.j_y, 1e-6));
    }

    #[test]
    fn scale_physical_scales_each_named_field_once() {
        let mut p = crate::test_papers::taskin_plant();
        let mut names = [""; 10];
        let mut n = 0;
        p.scale_physical(|name| {
            names[n] = name;
            n += 1;
            if name == "m" { 2.0 } else { 1.0 }
        });
        assert_eq!(n, 10);
        assert_eq!(names[0], "j_p");
        assert_eq!(p.m, 2.0 * crate::test_papers::taskin_plant().m);
        assert_eq!(
            TrmsParams {
                m: crate::test_papers::taskin_plant().m,
                ..p
            },
            crate::test_papers::taskin_plant()
        );
    }

    #[test]
    fn thrust_gain_scales_that_motor_after_saturation() {
        let weak = Trms::new(crate::test_papers::taskin_plant()).with_thrust_gain([0.5, 1.0]);
        let x = [0.2, 0.1, 0.3, -0.4];
        // Half the pitch motor's thrust = half its (saturated) voltage.
        assert_eq!(
            weak.derivative(&x, &[10.0, 3.0], &[0.0; 2]),
            Trms::new(crate::test_papers::taskin_plant()).derivative(&x, &[5.0, 3.0], &[0.0; 2])
        );
        assert_eq!(
            weak.derivative(&x, &[100.0, 3.0], &[0.0; 2]),
            Trms::new(crate::test_papers::taskin_plant()).derivative(&x, &[12.0, 3.0], &[0.0; 2])
        );
    }
}
