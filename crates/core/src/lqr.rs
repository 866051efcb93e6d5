//! FF+LQR+PID position controller of the TRMS / 2-DOF helicopter (Taskin 2014, appendix,
//! Eq. (a.7)–(a.14); Quanser 2-DOF Helicopter laboratory manual).
//!
//! Augmented state `x_i = [θ, ψ, θ̇, ψ̇, ∫θ, ∫ψ]` (a.7), LQR gain `K` 2×6 (a.10), control law
//! (a.11)–(a.12), in V:
//!
//! ```text
//! u   = K_PD (x_d − x) + V_i + [u_ff, 0]ᵀ,      K_PD = K[:, 0..4],  x_d = [θ_d, ψ_d, 0, 0]
//! V_i = K_I ∫ (x_d − x)[0..2] dt,               K_I  = K[:, 4..6]
//! u_ff = ff_gain · cos θ_d,                      ff_gain = K_ff m g l_cm / K_pp  (K_ff = 1)
//! ```
//!
//! then saturated to the amplifier limits ([`LqrPidConfig::limits`]). [`Reference::rate`] is
//! ignored (the desired rates are 0, (a.6)); the integrator state is `V_i` itself (V), clamped to
//! [`LqrPidConfig::integral_limits`]; the paper has no anti-windup ([`AntiWindup::None`]
//! reproduces Table 4); inputs are checked against [`LqrPidConfig::plausibility`] (see
//! [`Controller::rejection`]). Why each reading: `docs/taskin-trms.md §FF+LQR+PID`. Generic over
//! its number type ([`Scalar`]): `f32`, or fixed point ([`LqrPidFixed`], [`Q12_20`]) for cores
//! without an FPU (`docs/fixed-point.md §State-space and PID controllers`).

use crate::antiwindup::{
    AntiWindup, Bounds, ConfigError, Limits, Windup, check_finite, check_period, zero_within,
};
use crate::controller::{Controller, InputGuard};
use crate::plausibility::{Inputs, Plausibility, Rejection};
use crate::scalar::{Q12_20, Scalar};
use crate::signals::{Command, Measurement, Reference};

/// Configuration of [`LqrPid`].
///
/// ```
/// use twinrotor_core::lqr::LqrPid;
/// use twinrotor_core::{Controller, Measurement, Reference};
///
/// let config = twinrotor_rig::papers::taskin_lqr();
/// let mut lqr = LqrPid::new(twinrotor_rig::papers::taskin().control.period_s as f32, config)?;
/// // A yaw target 0.1 rad ahead: the ψ column of K (a.10) on both motors, plus the feed-forward
/// // u_ff = ff_gain·cos θ_d (a.12) with θ_d = 0 on the pitch motor (V).
/// let u = lqr.step(&Reference { angle: [0.0, 0.1], rate: [0.0; 2] }, &Measurement::default()).u;
/// assert!((u[0] - (config.ff_gain + config.k[0][1] * 0.1)).abs() < 1e-4);
/// assert!((u[1] - config.k[1][1] * 0.1).abs() < 1e-5);
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqrPidConfig {
    /// LQR gain `K` (a.10): columns `[θ, ψ, θ̇, ψ̇, ∫θ, ∫ψ]`, rows `[u_p, u_y]`.
    pub k: [[f32; 6]; 2],
    /// Feed-forward gain, V: `u_ff = ff_gain·cos θ_d` on the pitch motor (a.12).
    pub ff_gain: f32,
    /// Output limits per motor, V.
    pub limits: [Limits; 2],
    /// Anti-windup of the two integrators (kept in volts, effect 1 on their own output).
    pub anti_windup: AntiWindup,
    /// Bound of each integrator `V_i`, V (applied after every update).
    pub integral_limits: [Limits; 2],
    /// The inputs the rig can produce; others are rejected. The reference rate is not used and
    /// not checked.
    pub plausibility: Plausibility,
}

/// The FF+LQR+PID controller (Taskin appendix).
///
/// Implausible input (a reference angle, measured angle or rate outside
/// [`LqrPidConfig::plausibility`], or NaN/infinite; or a measured angle that jumped out of reach
/// of the last accepted one, see [`AngleSlew`](crate::AngleSlew)): a rejected measurement holds
/// the last command and leaves the integrators untouched; a rejected reference angle (with a
/// good measurement) is replaced by its last plausible value. Either is reported in
/// [`Controller::rejection`]. [`Reference::rate`] is not used and so never rejected.
///
/// ```
/// use twinrotor_core::lqr::LqrPid;
/// use twinrotor_core::{Controller, Measurement, Reference};
///
/// // Taskin's rig: K of (a.14), u_ff = m g l_cm / K_pp (V).
/// let config = twinrotor_rig::papers::taskin_lqr();
/// let mut lqr = LqrPid::new(twinrotor_rig::papers::taskin().control.period_s as f32, config)?;
/// // On target at θ = ψ = 0: only the gravity feed-forward of (a.12) on the pitch motor.
/// let at_rest = Measurement::default();
/// let u = lqr.step(&Reference::default(), &at_rest).u;
/// assert!((u[0] - config.ff_gain).abs() < 1e-5 && u[1] == 0.0);
/// // 0.1 rad below a 0.1 rad pitch target: K[0][0]·0.1 V more, on u_ff·cos 0.1.
/// let target = Reference { angle: [0.1, 0.0], rate: [0.0; 2] };
/// let u = lqr.step(&target, &at_rest).u;
/// assert!((u[0] - (config.ff_gain * 0.1f32.cos() + config.k[0][0] * 0.1)).abs() < 1e-4);
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
#[derive(Clone, Debug)]
pub struct LqrPid<S: Scalar = f32> {
    config: LqrPidConfig,
    dt: f32,
    /// The configuration's law in `S`.
    law: Law<S>,
    /// `V_i` of (a.12), V (fixed point: with the fraction below the resolution).
    integral: [S::Integral; 2],
    /// The last accepted step's `x_d − x` (`[θ, ψ, θ̇, ψ̇]`) and `cos θ_d`, `None` before the
    /// first one (the bumpless transfer of [`LqrPid::retune`]).
    previous: Option<([S; 4], S)>,
    /// The input check (all but the reference rate) and the command of a rejected step.
    guard: InputGuard,
}

/// The FF+LQR+PID in fixed point ([`Q12_20`], `docs/fixed-point.md`), for cores without an FPU.
///
/// ```
/// use twinrotor_core::lqr::LqrPid;
/// use twinrotor_core::{Controller, Measurement, Reference};
///
/// let (rig, config) = (twinrotor_rig::papers::taskin(), twinrotor_rig::papers::taskin_lqr());
/// let dt = rig.control.period_s as f32;
/// let (mut float, mut fixed) = (LqrPid::new(dt, config)?, LqrPid::new_fixed(dt, config)?);
/// let target = Reference { angle: [0.2, -0.3], rate: [0.0; 2] };
/// let y = Measurement { angle: [0.1, -0.25], rate: [0.5, -0.2] };
/// // Q12.20 (resolution 9.5e-7 V) against f32, over a second of steps.
/// for _ in 0..(1.0 / dt) as usize {
///     let (a, b) = (float.step(&target, &y).u, fixed.step(&target, &y).u);
///     assert!((a[0] - b[0]).abs() < 1e-3 && (a[1] - b[1]).abs() < 1e-3, "{a:?} {b:?}");
/// }
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
pub type LqrPidFixed = LqrPid<Q12_20>;

/// [`LqrPidConfig`] without the input check, in the controller's number type.
#[derive(Clone, Copy, Debug)]
struct Law<S> {
    k: [[S; 6]; 2],
    ff_gain: S,
    limits: [Bounds<S>; 2],
    anti_windup: Windup<S>,
    integral_limits: [Bounds<S>; 2],
    dt: S,
}

impl LqrPid {
    /// A controller with control period `dt` (s).
    pub fn new(dt: f32, config: LqrPidConfig) -> Result<Self, ConfigError> {
        LqrPid::<f32>::with_arithmetic(dt, config)
    }

    /// [`new`](LqrPid::new) in fixed point: [`LqrPidFixed`].
    pub fn new_fixed(dt: f32, config: LqrPidConfig) -> Result<LqrPidFixed, ConfigError> {
        LqrPidFixed::with_arithmetic(dt, config)
    }
}

impl<S: Scalar> LqrPid<S> {
    /// A controller with control period `dt` (s) computing in `S` (the same checks of the
    /// configuration as [`LqrPid::new`]).
    pub fn with_arithmetic(dt: f32, config: LqrPidConfig) -> Result<Self, ConfigError> {
        let dt = check_period(dt)?;
        check_finite(config.k.iter().flatten())?;
        check_finite(&[config.ff_gain])?;
        config.anti_windup.check(dt, 1.0)?;
        Ok(Self {
            config,
            dt,
            law: Law {
                k: config.k.map(|row| row.map(S::from_f32)),
                ff_gain: S::from_f32(config.ff_gain),
                limits: config.limits.each_ref().map(Bounds::of),
                anti_windup: Windup::of(config.anti_windup),
                integral_limits: config.integral_limits.each_ref().map(Bounds::of),
                dt: S::from_f32(dt),
            },
            integral: [S::ZERO_INTEGRAL; 2],
            previous: None,
            guard: InputGuard::new(&config.plausibility, dt, zero_within(&config.limits)),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &LqrPidConfig {
        &self.config
    }

    /// The integral control `V_i` (V) that the next step will use.
    pub fn integral(&self) -> [f32; 2] {
        self.integral.map(|v| S::integral_value(v).to_f32())
    }

    /// A new gain `K` and feed-forward gain on the running controller, bumplessly: the
    /// integrators and the input check carry over, and each integrator absorbs the change of
    /// the proportional-derivative and feed-forward terms at the last accepted step's
    /// `e = x_d − x` (`[θ, ψ, θ̇, ψ̇]`) and `θ_d`:
    ///
    /// ```text
    /// V_i ← confine(V_i − Σ_{c<4} (K'_ic − K_ic)·e_c − [i = 0]·(ff' − ff)·cos θ_d)
    /// ```
    ///
    /// `V_i` is kept in volts (`∫ K_I e dt`), so a new integral gain (`K`'s last two columns)
    /// changes no term at once. The command's step at the next sample against the old gains is
    /// `ΔK_pd·(e[k] − e[k−1]) + Δff·(cos θ_d[k] − cos θ_d[k−1])` plus whatever the integral
    /// bound clipped: zero at a steady state. The gains convert to the number type as at
    /// construction; refused (nothing changes) for the same reasons as there.
    ///
    /// ```
    /// use twinrotor_core::lqr::LqrPid;
    /// use twinrotor_core::{Controller, Measurement, Reference};
    ///
    /// let config = twinrotor_rig::papers::taskin_lqr();
    /// let mut lqr = LqrPid::new(0.001, config)?;
    /// let (r, y) = (Reference { angle: [0.1, -0.05], rate: [0.0; 2] }, Measurement::default());
    /// let before = lqr.step(&r, &y).u;
    /// let mut k = config.k;
    /// k[0][0] *= 1.5;
    /// lqr.retune(k, config.ff_gain * 1.1)?;
    /// let after = lqr.step(&r, &y).u;
    /// assert!((after[0] - before[0]).abs() < 1e-3, "{after:?} {before:?}");
    /// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
    /// ```
    pub fn retune(&mut self, k: [[f32; 6]; 2], ff_gain: f32) -> Result<(), ConfigError> {
        let config = LqrPidConfig {
            k,
            ff_gain,
            ..self.config
        };
        let mut next = Self::with_arithmetic(self.dt, config)?;
        next.integral = self.integral;
        next.previous = self.previous;
        next.guard = self.guard;
        if let Some((error, cos_d)) = self.previous {
            let ff_step = (next.law.ff_gain - self.law.ff_gain) * cos_d;
            let ff = [ff_step, S::ZERO];
            for ((((v, bound), old), new), ff) in next
                .integral
                .iter_mut()
                .zip(&next.law.integral_limits)
                .zip(&self.law.k)
                .zip(&next.law.k)
                .zip(ff)
            {
                let [o0, o1, o2, o3, ..] = *old;
                let [n0, n1, n2, n3, ..] = *new;
                let delta = [n0 - o0, n1 - o1, n2 - o2, n3 - o3];
                let step = S::dot(&delta, &error) + ff;
                *v = bound.confine(S::integrate(*v, step, -S::ONE));
            }
        }
        *self = next;
        Ok(())
    }
}

impl<S: Scalar> Controller for LqrPid<S> {
    fn step(&mut self, reference: &Reference, measurement: &Measurement) -> Command {
        let c = &self.law;
        let reference = match self.guard.admit(
            &self.config.plausibility,
            Inputs::NO_REFERENCE_RATE,
            reference,
            measurement,
        ) {
            Ok(admitted) => admitted.reference,
            Err(held) => return held,
        };
        let [theta_d, psi_d] = reference.angle.map(S::from_f32);
        let [theta, psi] = measurement.angle.map(S::from_f32);
        let [theta_dot, psi_dot] = measurement.rate.map(S::from_f32);
        // x_d − x with the desired rates 0 (a.6).
        let error = [theta_d - theta, psi_d - psi, -theta_dot, -psi_dot];
        // `cos_fast`: libm's `cosf` alone would cost ~1,200 instructions per step on the M4F.
        let cos_d = theta_d.cos_fast();
        let feed_forward = [c.ff_gain * cos_d, S::ZERO];
        let mut command = [S::ZERO; 2];
        let mut next_integral = self.integral;
        for (((((row, limits), bound), v), ff), (u_out, v_next)) in
            c.k.iter()
                .zip(&c.limits)
                .zip(&c.integral_limits)
                .zip(&self.integral)
                .zip(feed_forward)
                .zip(command.iter_mut().zip(next_integral.iter_mut()))
        {
            let [k_pd @ .., k_i0, k_i1] = *row;
            let proportional_derivative = S::dot(&k_pd, &error);
            // (a.11): u = K_PD (x_d − x) + V_i + u_ff.
            let u = proportional_derivative + S::integral_value(*v) + ff;
            let u_sat = limits.apply(u);
            // (a.12): V_i' = K_I (x_d − x)[0..2].
            let [e_theta, e_psi, ..] = error;
            let integrand = S::dot(&[k_i0, k_i1], &[e_theta, e_psi]);
            let raw = S::integrate(*v, c.dt, c.anti_windup.rate(integrand, u - u_sat, S::ONE));
            // A NaN (unreachable from plausible inputs and finite gains) keeps the old value.
            *v_next = if S::integral_value(raw).is_nan() {
                *v
            } else {
                bound.confine(raw)
            };
            *u_out = u_sat;
        }
        self.previous = Some((error, cos_d));
        // Commit only a finite state (overflow with absurd but accepted inputs, e.g. under
        // `Plausibility::FINITE` with an unbounded integrator).
        if S::all_finite(&next_integral.map(S::integral_value)) {
            self.integral = next_integral;
        }
        self.guard.accept(Command {
            u: command.map(S::to_f32),
        })
    }

    fn reset(&mut self) {
        self.integral = [S::ZERO_INTEGRAL; 2];
        self.previous = None;
        self.guard.reset();
    }

    fn period(&self) -> f32 {
        self.dt
    }

    fn rejection(&self) -> Option<Rejection> {
        self.guard.rejection()
    }

    fn latched(&self) -> Option<Rejection> {
        self.guard.latched()
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::test_support::same_spectrum;
    use crate::{Implausible, Quantity};
    use nalgebra::SMatrix;
    use proptest::prelude::*;
    use std::vec::Vec;
    use twinrotor_plant::{Plant, Trms, step_zoh};

    type M6 = SMatrix<f64, 6, 6>;

    /// (a.5) augmented with `∫θ' = θ`, `∫ψ' = ψ` (a.7): `(A_aug, B_aug)`.
    fn augmented_model() -> (M6, SMatrix<f64, 6, 2>) {
        let p = crate::test_papers::taskin_plant();
        let jp = p.j_p + p.m * p.l_cm * p.l_cm;
        let jy = p.j_y + p.m * p.l_cm * p.l_cm;
        let mut a = M6::zeros();
        a[(0, 2)] = 1.0;
        a[(1, 3)] = 1.0;
        a[(2, 2)] = -p.b_p / jp;
        a[(3, 3)] = -p.b_y / jy;
        a[(4, 0)] = 1.0;
        a[(5, 1)] = 1.0;
        let mut b = SMatrix::<f64, 6, 2>::zeros();
        b[(2, 0)] = p.k_pp / jp;
        b[(2, 1)] = p.k_py / jp;
        b[(3, 0)] = p.k_yp / jy;
        b[(3, 1)] = p.k_yy / jy;
        (a, b)
    }

    fn paper_k() -> SMatrix<f64, 2, 6> {
        SMatrix::<f64, 2, 6>::from_fn(|i, j| f64::from(crate::test_papers::TASKIN_K[i][j]))
    }

    fn no_ff() -> LqrPidConfig {
        LqrPidConfig {
            ff_gain: 0.0,
            limits: [Limits::NONE; 2],
            ..crate::test_papers::TASKIN_LQR
        }
    }

    /// Extract the controller's effective gain `K_eff` in `u = −K_eff x_i` by probing it
    /// as a black box (zero reference, no feed-forward, no saturation).
    fn probed_gain(dt: f32) -> SMatrix<f64, 2, 6> {
        let mut k = SMatrix::<f64, 2, 6>::zeros();
        for j in 0..4 {
            let mut c = LqrPid::new(dt, no_ff()).unwrap();
            let mut m = Measurement::default();
            if j < 2 {
                m.angle[j] = 1.0;
            } else {
                m.rate[j - 2] = 1.0;
            }
            let u = c.step(&Reference::default(), &m).u;
            for i in 0..2 {
                k[(i, j)] = -f64::from(u[i]);
            }
        }
        for j in 0..2 {
            // One period at x_j = +1 makes ∫x_j = dt; the next (at x = 0) shows the integral
            // action alone: u = −K_I[:, j]·dt.
            let mut c = LqrPid::new(dt, no_ff()).unwrap();
            let mut m = Measurement::default();
            m.angle[j] = 1.0;
            c.step(&Reference::default(), &m);
            // Back to 0 in one period would be a jump: a fresh jump check, same integral.
            let integral = c.integral;
            c.reset();
            c.integral = integral;
            let u = c.step(&Reference::default(), &Measurement::default()).u;
            for i in 0..2 {
                k[(i, 4 + j)] = -f64::from(u[i]) / f64::from(dt);
            }
        }
        k
    }

    #[test]
    fn closed_loop_eigenvalues_match_the_paper_gain_and_are_stable() {
        let (a, b) = augmented_model();
        let direct: Vec<_> = (a - b * paper_k())
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect();
        let probed: Vec<_> = (a - b * probed_gain(0.001))
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect();
        assert!(
            same_spectrum(&probed, &direct, 1e-3),
            "{probed:?} vs {direct:?}"
        );
        for l in &direct {
            assert!(l.re < -0.1, "paper K not stabilising on (a.5): {l}");
        }
    }

    #[test]
    fn feed_forward_is_the_gravity_voltage_of_table_1() {
        let p = crate::test_papers::taskin_plant();
        let expected = p.m * p.g * p.l_cm / p.k_pp;
        assert!((f64::from(crate::test_papers::TASKIN_FF_GAIN) - expected).abs() < 1e-4);
        assert!((expected - 12.38).abs() < 0.005);
        // At rest on target with θ_d = 0.5: only u_ff = ff_gain·cos(0.5) on pitch.
        let mut c = LqrPid::new(0.001, crate::test_papers::TASKIN_LQR).unwrap();
        let r = Reference {
            angle: [0.5, 0.0],
            rate: [3.0, -2.0], // ignored: desired rates are 0 (a.6)
        };
        let m = Measurement {
            angle: [0.5, 0.0],
            rate: [0.0; 2],
        };
        let u = c.step(&r, &m).u;
        assert!(
            (f64::from(u[0]) - expected * 0.5f64.cos()).abs() < 1e-4,
            "{u:?}"
        );
        assert_eq!(u[1], 0.0);
    }

    /// Overshoot (%), 5 %-settling time (s) of `y` for a unit step at t = 0.
    fn step_metrics(y: &[f64], dt: f64) -> (f64, f64) {
        let peak = y.iter().copied().fold(f64::MIN, f64::max);
        let last_out = y
            .iter()
            .rposition(|v| (v - 1.0).abs() > 0.05)
            .map_or(0, |i| i + 1);
        ((peak - 1.0) * 100.0, last_out as f64 * dt)
    }

    #[test]
    fn nonlinear_trms_step_reproduces_table_4_case_1() {
        // Case 1: both axes step to 1 rad, 20 s, RK4 at 1 ms, controller at 1 ms
        // (docs/taskin-trms.md §Scenarios).
        let trms = Trms::new(crate::test_papers::taskin_plant());
        let mut c = LqrPid::new(0.001, crate::test_papers::TASKIN_LQR).unwrap();
        let r = Reference {
            angle: [1.0; 2],
            rate: [0.0; 2],
        };
        let mut x = [0.0f64; 4];
        let (mut pitch, mut yaw) = (Vec::new(), Vec::new());
        for _ in 0..20_000 {
            let a = trms.angles(&x);
            let w = trms.rates(&x);
            let m = Measurement {
                angle: [a[0] as f32, a[1] as f32],
                rate: [w[0] as f32, w[1] as f32],
            };
            let u = c.step(&r, &m).u;
            assert!(u[0].abs() <= 24.0 && u[1].abs() <= 15.0);
            x = step_zoh(
                &trms,
                &x,
                &[f64::from(u[0]), f64::from(u[1])],
                &[0.0; 2],
                0.001,
                1,
            );
            pitch.push(x[0]);
            yaw.push(x[1]);
        }
        let (ov_p, st_p) = step_metrics(&pitch, 0.001);
        let (ov_y, st_y) = step_metrics(&yaw, 0.001);
        // Table 4, case 1, FF+LQR+PID: pitch 28.51 % / 8.410 s, yaw 20.20 % / 7.069 s
        // (this discrete controller at 1 ms gives 28.60 % / 8.43 s and 20.25 % / 7.08 s).
        assert!((ov_p - 28.51).abs() < 0.3, "pitch overshoot {ov_p}");
        assert!((ov_y - 20.20).abs() < 0.3, "yaw overshoot {ov_y}");
        assert!((st_p - 8.410).abs() < 0.1, "pitch settling {st_p}");
        assert!((st_y - 7.069).abs() < 0.1, "yaw settling {st_y}");
        // The steady-state errors just before 20 s (Table 4: 0.0456 / 0.0035 %) are checked
        // against the unrounded (a.13) design, which the paper simulated, in
        // `tests/tests/closed_loop.rs` (the design crate is not a dependency of core).
    }

    /// Run `steps` periods against a plant whose input is blocked (angles stay 0) with an
    /// unreachable 1 rad pitch reference; return the integrator afterwards.
    fn blocked_integral(anti_windup: AntiWindup, steps: usize) -> [f32; 2] {
        let config = LqrPidConfig {
            anti_windup,
            ..crate::test_papers::TASKIN_LQR
        };
        let mut c = LqrPid::new(0.001, config).unwrap();
        let r = Reference {
            angle: [1.0, 0.0],
            rate: [0.0; 2],
        };
        for _ in 0..steps {
            let u = c.step(&r, &Measurement::default()).u;
            assert!(u[0] <= 24.0 && u[1].abs() <= 15.0);
        }
        c.integral()
    }

    #[test]
    fn optional_anti_windup_bounds_the_integrator() {
        // Without: V_i grows linearly at K_I e (7.03 V/s on pitch), here for 5 s (35 V, inside
        // the 48 V bound).
        let free = blocked_integral(AntiWindup::None, 5_000);
        assert!((free[0] - 35.15).abs() < 0.1, "{free:?}");
        // Back-calculation: the pitch command sits at the limit, V_i → 24 − K_PD e − u_ff + 7.03·T_t
        // with u_ff = ff_gain·cos(1 rad).
        let t_t = 0.1;
        let bc = blocked_integral(AntiWindup::tracking_time(t_t), 10_000);
        let expected = 24.0 - 18.9 - crate::test_papers::TASKIN_FF_GAIN * 1.0f32.cos() + 7.03 * t_t;
        assert!((bc[0] - expected).abs() < 1e-2, "{bc:?} vs {expected}");
        // Clamping: u_p = 18.9 + 12.38·cos 1 = 25.6 > 24 from the first sample, so V_i never moves.
        let cl = blocked_integral(AntiWindup::Clamping, 10_000);
        assert_eq!(cl[0], 0.0);
    }

    #[test]
    fn implausible_input_holds_the_command_and_keeps_state() {
        let mut c = LqrPid::new(0.001, crate::test_papers::TASKIN_LQR).unwrap();
        let mut twin = c.clone();
        let r = Reference {
            angle: [0.3, -0.2],
            rate: [0.0; 2],
        };
        let m = Measurement {
            angle: [0.1, 0.1],
            rate: [0.2, -0.1],
        };
        assert_eq!(c.rejection(), None);
        let mut last = Command::ZERO;
        for _ in 0..10 {
            last = c.step(&r, &m);
            assert_eq!(last, twin.step(&r, &m));
        }
        for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e30, -1e3] {
            let mut bm = m;
            bm.rate[1] = bad;
            assert_eq!(c.step(&r, &bm), last);
            let rejection = c.rejection().unwrap();
            assert_eq!((rejection.quantity, rejection.axis), (Quantity::Rate, 1));
            let mut bm = m;
            bm.angle[0] = bad;
            assert_eq!(c.step(&r, &bm), last);
            assert_eq!(c.rejection().unwrap().quantity, Quantity::Angle);
        }
        // A rejected reference angle with a good measurement: the step runs on the last
        // plausible one (a twin given it agrees), and the rejection is reported.
        for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e30, -1e3] {
            let mut br = r;
            br.angle[1] = bad;
            let mut shadow = c.clone();
            assert_eq!(c.step(&br, &m), shadow.step(&r, &m));
            assert_eq!(c.rejection().unwrap().quantity, Quantity::ReferenceAngle);
            twin.step(&r, &m);
        }
        // Reference.rate is unused, so a NaN there is harmless.
        let nan_rate = Reference {
            rate: [f32::NAN; 2],
            ..r
        };
        assert_eq!(c.step(&nan_rate, &m), twin.step(&r, &m));
        assert_eq!(c.rejection(), None);
        // The rejected steps left no trace.
        for _ in 0..10 {
            assert_eq!(c.step(&r, &m), twin.step(&r, &m));
        }
        // Before any accepted step the held command is zero.
        let mut fresh = LqrPid::new(0.001, crate::test_papers::TASKIN_LQR).unwrap();
        let bad = Measurement {
            angle: [f32::NAN, 0.0],
            ..m
        };
        assert_eq!(fresh.step(&r, &bad), Command::ZERO);
    }

    #[test]
    fn the_command_is_held_for_the_hold_time_then_latched_at_zero() {
        let mut c = LqrPid::new(0.001, crate::test_papers::TASKIN_LQR).unwrap();
        let r = Reference {
            angle: [0.5, 0.2],
            rate: [0.0; 2],
        };
        let good = Measurement::default();
        let held = c.step(&r, &good);
        assert_ne!(held, Command::ZERO);
        let dead = Measurement {
            angle: [f32::NAN; 2],
            ..good
        };
        // 0.1 s at 1 ms: 100 periods held, the 101st latches.
        assert_eq!(crate::test_papers::TASKIN_LQR.plausibility.hold_s, 0.1);
        for _ in 0..100 {
            assert_eq!(c.step(&r, &dead), held);
            assert_eq!(c.latched(), None);
        }
        assert_eq!(c.step(&r, &dead), Command::ZERO);
        let latched = c.latched().unwrap();
        assert_eq!((latched.axis, latched.kind), (0, Implausible::NonFinite));
        // Latched: good inputs do not end it, the state is left alone.
        for _ in 0..10 {
            assert_eq!(c.step(&r, &good), Command::ZERO);
        }
        assert!(crate::test_support::same_rejection(
            c.latched(),
            Some(latched)
        ));
        // A reset does: control starts afresh.
        c.reset();
        assert_eq!(c.latched(), None);
        let mut twin = LqrPid::new(0.001, crate::test_papers::TASKIN_LQR).unwrap();
        assert_eq!(c.step(&r, &good), twin.step(&r, &good));
        // The hold is in seconds: at 10 ms, 0.1 s is 10 periods.
        let mut slow = LqrPid::new(0.01, crate::test_papers::TASKIN_LQR).unwrap();
        let held = slow.step(&r, &good);
        for _ in 0..10 {
            assert_eq!(slow.step(&r, &dead), held);
        }
        assert_eq!(slow.step(&r, &dead), Command::ZERO);
        assert!(slow.latched().is_some());
    }

    #[test]
    fn integral_is_clamped_to_its_bound() {
        // Blocked plant, unreachable reference: without anti-windup V_i grows at 7.03 V/s
        // until the ±48 V bound holds it.
        let v = blocked_integral(AntiWindup::None, 10_000);
        assert!((v[0] - 48.0).abs() < 1e-3, "{v:?}");
        let narrow = LqrPidConfig {
            integral_limits: [Limits::symmetric(2.0), Limits::symmetric(1.0)],
            ..crate::test_papers::TASKIN_LQR
        };
        let mut c = LqrPid::new(0.001, narrow).unwrap();
        let r = Reference {
            angle: [1.0, -1.0],
            rate: [0.0; 2],
        };
        for _ in 0..5_000 {
            c.step(&r, &Measurement::default());
        }
        assert_eq!(c.integral(), [2.0, -1.0]);
    }

    #[test]
    fn reset_restores_the_initial_behaviour() {
        let mut fresh = LqrPid::new(0.001, crate::test_papers::TASKIN_LQR).unwrap();
        let mut used = fresh.clone();
        let r = Reference {
            angle: [1.0, 1.0],
            rate: [0.0; 2],
        };
        for _ in 0..500 {
            used.step(&r, &Measurement::default());
        }
        assert_ne!(used.integral(), [0.0; 2]);
        used.reset();
        let m = Measurement {
            angle: [0.2, 0.1],
            rate: [0.0; 2],
        };
        for _ in 0..50 {
            assert_eq!(used.step(&r, &m), fresh.step(&r, &m));
        }
    }

    #[test]
    fn invalid_configuration_is_rejected() {
        let c = crate::test_papers::TASKIN_LQR;
        assert_eq!(LqrPid::new(0.0, c).err(), Some(ConfigError::Period));
        assert_eq!(LqrPid::new(f32::NAN, c).err(), Some(ConfigError::Period));
        let mut bad = c;
        bad.k[1][3] = f32::NAN;
        assert_eq!(LqrPid::new(0.001, bad).err(), Some(ConfigError::NonFinite));
        let fast = LqrPidConfig {
            anti_windup: AntiWindup::tracking_time(0.0004),
            ..c
        };
        assert_eq!(
            LqrPid::new(0.001, fast).err(),
            Some(ConfigError::TrackingUnstable)
        );
    }

    fn any_config() -> impl Strategy<Value = LqrPidConfig> {
        use crate::test_support::{any_anti_windup, any_limits, any_plausibility};
        (
            prop::array::uniform2(prop::array::uniform6(-100.0f32..100.0)),
            0.0f32..30.0,
            prop::array::uniform2(0.0f32..50.0),
            any_anti_windup(0.001, 1.0),
            prop::array::uniform2(any_limits(100.0)),
            any_plausibility(),
        )
            .prop_map(
                |(k, ff_gain, limits, anti_windup, integral_limits, plausibility)| LqrPidConfig {
                    k,
                    ff_gain,
                    limits: limits.map(Limits::symmetric),
                    anti_windup,
                    integral_limits,
                    plausibility,
                },
            )
    }

    /// Fuzz: any valid configuration, any inputs (non-finite and huge included): never a
    /// panic, the command always finite and within the limits, the state always finite and
    /// inside its bound, and a rejected step holds the last command.
    fn fuzz_steps<S: crate::scalar::Scalar>(
        config: LqrPidConfig,
        inputs: &[(Reference, Measurement)],
    ) -> Result<(), TestCaseError> {
        let mut c = LqrPid::<S>::with_arithmetic(0.001, config).unwrap();
        crate::test_support::fuzz_controller(
            &mut c,
            &config.limits,
            (&config.plausibility, Inputs::NO_REFERENCE_RATE),
            inputs,
            |c| crate::test_support::in_limits(&c.integral(), &config.integral_limits),
        )
    }

    proptest! {
        #![proptest_config(crate::test_support::fuzz_config())]
        /// [`fuzz_steps`] in `f32`.
        #[test]
        fn fuzz_step(
            config in any_config(),
            inputs in prop::collection::vec(crate::test_support::any_inputs(), 1..12),
        ) {
            fuzz_steps::<f32>(config, &inputs)?;
        }

        /// [`fuzz_steps`] in fixed point.
        #[test]
        fn fuzz_step_fixed(
            config in any_config(),
            inputs in prop::collection::vec(crate::test_support::any_inputs(), 1..12),
        ) {
            fuzz_steps::<crate::scalar::Q12_20>(config, &inputs)?;
        }
    }
}
