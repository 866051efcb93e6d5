//! Cross-coupled PID controller: the CCPIDC baseline of the TRAS comparison, **our own**
//! (INTECO's structure and gains are not published; `docs/tras.md §CCPIDC`). Per output `i`,
//! with `j` the other axis (angles in rad, output in the rig's command units):
//!
//! ```text
//! u_i = PID_own_i(e_i, y_i) + PID_cross_i(e_j, y_j),      e = r − y
//! PID(e, y) = kp·e + ki ∫ e dt − kd · s/(1 + s T_f) · y
//! ```
//!
//! Derivative on the measured angles (never [`Measurement::rate`]) through a backward-difference
//! filter; one integrator per output for the own and cross integral terms, with
//! [`AntiWindup`] and clamped to [`CrossCoupledPidConfig::integral_limits`]; inputs checked
//! against [`CrossCoupledPidConfig::plausibility`] (see [`Controller::rejection`]). Why each
//! choice: `docs/tras.md §CCPIDC`. Generic over its number type ([`Scalar`]): `f32`, or fixed
//! point ([`CrossCoupledPidFixed`], [`Q8_24`]) for cores without an FPU
//! (`docs/fixed-point.md §State-space and PID controllers`).

use crate::antiwindup::{
    AntiWindup, Bounds, ConfigError, Limits, Windup, check_finite, check_period, zero_within,
};
use crate::controller::{Controller, InputGuard};
use crate::plausibility::{Inputs, Plausibility, Rejection};
use crate::scalar::{Q8_24, Scalar};
use crate::signals::{Command, Measurement, Reference};

/// Gains of one PID path.
///
/// ```
/// use twinrotor_core::antiwindup::ConfigError;
/// use twinrotor_core::pid::{CrossCoupledPid, CrossCoupledPidConfig, PidGains};
/// use twinrotor_core::{Controller, Measurement, Reference};
///
/// let dt = twinrotor_rig::papers::inteco().control.period_s as f32;
/// let p_only = PidGains { kp: 0.5, ..PidGains::ZERO };
/// let config = CrossCoupledPidConfig {
///     own: [p_only; 2],
///     cross: [PidGains::ZERO; 2],
///     ..twinrotor_rig::papers::inteco_ccpid()
/// };
/// let mut pid = CrossCoupledPid::new(dt, config)?;
/// let target = Reference { angle: [0.2, -0.1], rate: [0.0; 2] };
/// let u = pid.step(&target, &Measurement::default()).u;
/// assert!((u[0] - 0.1).abs() < 1e-7 && (u[1] + 0.05).abs() < 1e-7); // kp·e per axis
/// // A negative derivative filter time constant is rejected.
/// let bad = CrossCoupledPidConfig { own: [PidGains { tf: -0.01, ..p_only }, p_only], ..config };
/// assert_eq!(CrossCoupledPid::new(dt, bad).unwrap_err(), ConfigError::NonFinite);
/// # Ok::<(), ConfigError>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PidGains {
    /// Proportional gain (output units per rad).
    pub kp: f32,
    /// Integral gain (output units per rad·s).
    pub ki: f32,
    /// Derivative gain (output units per rad/s).
    pub kd: f32,
    /// Derivative filter time constant `T_f`, s (≥ 0).
    pub tf: f32,
}

impl PidGains {
    /// A path that does nothing.
    pub const ZERO: Self = Self {
        kp: 0.0,
        ki: 0.0,
        kd: 0.0,
        tf: 0.0,
    };
}

/// Configuration of [`CrossCoupledPid`].
///
/// ```
/// use twinrotor_core::antiwindup::Limits;
/// use twinrotor_core::pid::{CrossCoupledPid, CrossCoupledPidConfig, PidGains};
/// use twinrotor_core::{Controller, Measurement, Reference};
///
/// let dt = twinrotor_rig::papers::inteco().control.period_s as f32;
/// let config = CrossCoupledPidConfig {
///     own: [PidGains { ki: 10.0, ..PidGains::ZERO }; 2],
///     cross: [PidGains::ZERO; 2],
///     integral_limits: [Limits::symmetric(0.05); 2],
///     ..twinrotor_rig::papers::inteco_ccpid()
/// };
/// let mut pid = CrossCoupledPid::new(dt, config)?;
/// let target = Reference { angle: [0.2, 0.0], rate: [0.0; 2] };
/// // ki·e = 2 per second would reach 2 in 1 s; the integral term stops at its bound.
/// for _ in 0..(1.0 / dt) as usize {
///     pid.step(&target, &Measurement::default());
/// }
/// assert!((pid.step(&target, &Measurement::default()).u[0] - 0.05).abs() < 1e-7);
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrossCoupledPidConfig {
    /// `own[i]`: from the error and angle of axis `i` to output `i`.
    pub own: [PidGains; 2],
    /// `cross[i]`: from the error and angle of the other axis to output `i`.
    pub cross: [PidGains; 2],
    /// Output limits per motor (TRAS: [`Limits::UNIT`]).
    pub limits: [Limits; 2],
    /// Anti-windup of the two integrators (kept in output units, effect 1).
    pub anti_windup: AntiWindup,
    /// Bound of each integral term, output units (applied after every update).
    pub integral_limits: [Limits; 2],
    /// The inputs the rig can produce; others are rejected. Only angles are used and checked.
    pub plausibility: Plausibility,
}

/// Backward-difference filtered derivative `−kd·s/(1 + s T_f)` of a measured angle.
#[derive(Clone, Copy, Debug, PartialEq)]
struct FilteredDerivative<S> {
    /// `T_f/(T_f + dt)`.
    pole: S,
    /// `kd/(T_f + dt)`.
    gain: S,
}

impl<S: Scalar> FilteredDerivative<S> {
    fn new(g: &PidGains, dt: f32) -> Self {
        let denominator = g.tf + dt;
        Self {
            pole: S::from_f32(g.tf / denominator),
            gain: S::from_f32(g.kd / denominator),
        }
    }

    /// `D[k]` from `D[k−1]` and the measurement increment `y[k] − y[k−1]`.
    #[inline]
    fn next(&self, previous: S, increment: S) -> S {
        self.pole * previous - self.gain * increment
    }
}

/// Internal state, all reset to zero / unknown.
#[derive(Clone, Copy, Debug, PartialEq)]
struct PidState<S: Scalar> {
    /// Integral term per output (output units; fixed point: with the fraction below the
    /// resolution).
    integral: [S::Integral; 2],
    /// Derivative terms per output: `[own, cross]` (output units).
    derivative: [[S; 2]; 2],
    /// Angles of the previous sample, `None` before the first one.
    previous_angle: Option<[S; 2]>,
    /// Errors `r − y` of the previous accepted sample, `None` before the first one (the
    /// bumpless transfer of [`CrossCoupledPid::retune_gains`]).
    previous_error: Option<[S; 2]>,
}

impl<S: Scalar> PidState<S> {
    const ZERO: Self = Self {
        integral: [S::ZERO_INTEGRAL; 2],
        derivative: [[S::ZERO; 2]; 2],
        previous_angle: None,
        previous_error: None,
    };
}

/// One PID path's proportional and integral gains in the controller's number type (the
/// derivative is in [`FilteredDerivative`]).
#[derive(Clone, Copy, Debug, PartialEq)]
struct PathGains<S> {
    kp: S,
    ki: S,
}

impl<S: Scalar> PathGains<S> {
    fn of(g: &PidGains) -> Self {
        Self {
            kp: S::from_f32(g.kp),
            ki: S::from_f32(g.ki),
        }
    }
}

/// The cross-coupled PID controller.
///
/// Implausible input (a reference or measured angle outside
/// [`CrossCoupledPidConfig::plausibility`], or NaN/infinite; or a measured angle that jumped,
/// see [`AngleSlew`](crate::AngleSlew)), reported in [`Controller::rejection`]: a rejected
/// measurement holds the last command and leaves the integrators, derivative filters and the
/// stored previous angles untouched; a rejected reference angle (with a good measurement) is
/// replaced by its last plausible value. A new state is committed only if it is finite.
///
/// ```
/// use twinrotor_core::pid::{CrossCoupledPid, CrossCoupledPidConfig};
/// use twinrotor_core::{Controller, Measurement, Reference};
///
/// let mut pid = CrossCoupledPid::new(0.01, twinrotor_rig::papers::inteco_ccpid())?;
/// let target = Reference { angle: [0.05, 0.0], rate: [0.0; 2] };
/// // First sample: P only (kp·e, no derivative kick, integral still 0).
/// let u = pid.step(&target, &Measurement::default()).u;
/// let c = twinrotor_rig::papers::inteco_ccpid();
/// assert!((u[0] - c.own[0].kp * 0.05).abs() < 1e-6);
/// assert!((u[1] - c.cross[1].kp * 0.05).abs() < 1e-6); // horizontal error → main rotor
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
#[derive(Clone, Debug)]
pub struct CrossCoupledPid<S: Scalar = f32> {
    config: CrossCoupledPidConfig,
    dt: f32,
    /// The configuration's law in `S`: `own`, `cross`, output and integral limits,
    /// anti-windup, period.
    own: [PathGains<S>; 2],
    cross: [PathGains<S>; 2],
    limits: [Bounds<S>; 2],
    integral_limits: [Bounds<S>; 2],
    anti_windup: Windup<S>,
    period: S,
    /// `[output i][own, cross]`.
    derivative_filters: [[FilteredDerivative<S>; 2]; 2],
    state: PidState<S>,
    /// The input check (angles only; it also counts the periods since the last accepted
    /// step) and the command of a rejected step.
    guard: InputGuard,
}

/// The CCPIDC in fixed point ([`Q8_24`], `docs/fixed-point.md`), for cores without an FPU.
///
/// ```
/// use twinrotor_core::pid::CrossCoupledPid;
/// use twinrotor_core::{Controller, Measurement, Reference};
///
/// let (rig, config) = (twinrotor_rig::papers::inteco(), twinrotor_rig::papers::inteco_ccpid());
/// let dt = rig.control.period_s as f32;
/// let (mut float, mut fixed) = (CrossCoupledPid::new(dt, config)?, CrossCoupledPid::new_fixed(dt, config)?);
/// let target = Reference { angle: [0.05, -0.05], rate: [0.0; 2] };
/// let y = Measurement { angle: [0.01, 0.02], rate: [0.0; 2] };
/// // Q8.24 (resolution 6e-8) against f32, over a second of steps.
/// for _ in 0..(1.0 / dt) as usize {
///     let (a, b) = (float.step(&target, &y).u, fixed.step(&target, &y).u);
///     assert!((a[0] - b[0]).abs() < 1e-5 && (a[1] - b[1]).abs() < 1e-5, "{a:?} {b:?}");
/// }
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
pub type CrossCoupledPidFixed = CrossCoupledPid<Q8_24>;

impl CrossCoupledPid {
    /// A controller with control period `dt` (s).
    pub fn new(dt: f32, config: CrossCoupledPidConfig) -> Result<Self, ConfigError> {
        CrossCoupledPid::<f32>::with_arithmetic(dt, config)
    }

    /// [`new`](CrossCoupledPid::new) in fixed point: [`CrossCoupledPidFixed`].
    pub fn new_fixed(
        dt: f32,
        config: CrossCoupledPidConfig,
    ) -> Result<CrossCoupledPidFixed, ConfigError> {
        CrossCoupledPidFixed::with_arithmetic(dt, config)
    }
}

impl<S: Scalar> CrossCoupledPid<S> {
    /// A controller with control period `dt` (s) computing in `S` (the same checks of the
    /// configuration as [`CrossCoupledPid::new`]).
    pub fn with_arithmetic(dt: f32, config: CrossCoupledPidConfig) -> Result<Self, ConfigError> {
        let dt = check_period(dt)?;
        let paths = || config.own.iter().chain(&config.cross);
        check_finite(paths().flat_map(|g| [&g.kp, &g.ki, &g.kd, &g.tf]))?;
        if paths().any(|g| g.tf < 0.0) {
            return Err(ConfigError::NonFinite);
        }
        config.anti_windup.check(dt, 1.0)?;
        let filters = |g: &PidGains| FilteredDerivative::new(g, dt);
        let [own_0, own_1] = &config.own;
        let [cross_0, cross_1] = &config.cross;
        Ok(Self {
            config,
            dt,
            own: config.own.each_ref().map(PathGains::of),
            cross: config.cross.each_ref().map(PathGains::of),
            limits: config.limits.each_ref().map(Bounds::of),
            integral_limits: config.integral_limits.each_ref().map(Bounds::of),
            anti_windup: Windup::of(config.anti_windup),
            period: S::from_f32(dt),
            derivative_filters: [
                [filters(own_0), filters(cross_0)],
                [filters(own_1), filters(cross_1)],
            ],
            state: PidState::ZERO,
            guard: InputGuard::new(&config.plausibility, dt, zero_within(&config.limits)),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &CrossCoupledPidConfig {
        &self.config
    }

    /// The integral terms per output (output units) that the next step will use.
    pub fn integral(&self) -> [f32; 2] {
        self.state.integral.map(|i| S::integral_value(i).to_f32())
    }

    /// New gains of the four paths on the running controller, bumplessly: its state (the
    /// integrators, the derivative filters' outputs, the previous angles) and its input check
    /// carry over, and the integral term of each output `i` absorbs the proportional change at
    /// the last accepted sample's errors `e` (`j` the other axis):
    ///
    /// ```text
    /// I_i ← confine(I_i − (kp_own_i' − kp_own_i)·e_i − (kp_cross_i' − kp_cross_i)·e_j)
    /// ```
    ///
    /// The integral is kept in output units (`∫ ki·e dt`), so a new `ki` changes no term;
    /// the derivative filters keep their outputs and use the new `kd`, `T_f` from the next
    /// increment. The command's step at the next sample against the old gains is therefore
    /// `Δkp·(e[k] − e[k−1])` (both paths) `+ Δ(kd/(T_f+dt))·(y[k] − y[k−1]) + Δ(T_f/(T_f+dt))·D`
    /// plus whatever the integral bound clipped: zero at rest, small while the errors move
    /// little in one period. The gains convert to the number type as at construction
    /// ([`with_arithmetic`](Self::with_arithmetic), the same rules as the build); refused
    /// (nothing changes) for the same reasons as there.
    ///
    /// ```
    /// use twinrotor_core::pid::{CrossCoupledPid, PidGains};
    /// use twinrotor_core::{Controller, Measurement, Reference};
    ///
    /// let config = twinrotor_rig::papers::inteco_ccpid();
    /// let mut pid = CrossCoupledPid::new(0.01, config)?;
    /// let (r, y) = (Reference { angle: [0.1, -0.05], rate: [0.0; 2] }, Measurement::default());
    /// let before = pid.step(&r, &y).u;
    /// let mut own = config.own;
    /// own[0].kp *= 1.5;
    /// pid.retune_gains(own, config.cross)?;
    /// let (after, old) = (pid.step(&r, &y).u, before);
    /// // Only the integration of one period separates the two commands.
    /// assert!((after[0] - old[0]).abs() < 0.01, "{after:?} {old:?}");
    /// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
    /// ```
    pub fn retune_gains(
        &mut self,
        own: [PidGains; 2],
        cross: [PidGains; 2],
    ) -> Result<(), ConfigError> {
        let config = CrossCoupledPidConfig {
            own,
            cross,
            ..self.config
        };
        let mut next = Self::with_arithmetic(self.dt, config)?;
        next.state = self.state;
        next.guard = self.guard;
        if let Some([e0, e1]) = self.state.previous_error {
            let errors = [(e0, e1), (e1, e0)];
            for ((((integral, bound), (e_i, e_j)), (old_own, old_cross)), (new_own, new_cross)) in
                next.state
                    .integral
                    .iter_mut()
                    .zip(&next.integral_limits)
                    .zip(errors)
                    .zip(self.own.iter().zip(&self.cross))
                    .zip(next.own.iter().zip(&next.cross))
            {
                let step = (new_own.kp - old_own.kp) * e_i + (new_cross.kp - old_cross.kp) * e_j;
                *integral = bound.confine(S::integrate(*integral, step, -S::ONE));
            }
        }
        *self = next;
        Ok(())
    }
}

impl<S: Scalar> Controller for CrossCoupledPid<S> {
    fn step(&mut self, reference: &Reference, measurement: &Measurement) -> Command {
        let (periods, reference) = match self.guard.admit(
            &self.config.plausibility,
            Inputs::ANGLES,
            reference,
            measurement,
        ) {
            Ok(admitted) => (admitted.periods, admitted.reference),
            Err(held) => return held,
        };
        // The increment per period, also across a gap of rejected samples.
        let per_period = S::per(periods);
        let y = measurement.angle.map(S::from_f32);
        let [r0, r1] = reference.angle.map(S::from_f32);
        let [y0, y1] = y;
        let previous = self.state.previous_angle.unwrap_or(y);
        let [p0, p1] = previous;
        // (own, other) error and measurement increment per output.
        let own = [
            (r0 - y0, (y0 - p0) * per_period),
            (r1 - y1, (y1 - p1) * per_period),
        ];
        let [own_0, own_1] = own;
        let other = [own_1, own_0];

        let mut next = PidState {
            previous_angle: Some(y),
            previous_error: Some([own_0.0, own_1.0]),
            ..self.state
        };
        let mut command = [S::ZERO; 2];
        for (
            (
                ((((((g_own, g_cross), filters), limits), bound), (e_i, dy_i)), (e_j, dy_j)),
                (i_next, d_next),
            ),
            u_out,
        ) in self
            .own
            .iter()
            .zip(&self.cross)
            .zip(&self.derivative_filters)
            .zip(&self.limits)
            .zip(&self.integral_limits)
            .zip(own)
            .zip(other)
            .zip(next.integral.iter_mut().zip(next.derivative.iter_mut()))
            .zip(command.iter_mut())
        {
            let [f_own, f_cross] = filters;
            let [d_own, d_cross] = *d_next;
            *d_next = [f_own.next(d_own, dy_i), f_cross.next(d_cross, dy_j)];
            let [d_own, d_cross] = *d_next;
            let u =
                g_own.kp * e_i + g_cross.kp * e_j + S::integral_value(*i_next) + d_own + d_cross;
            let u_sat = limits.apply(u);
            let integrand = g_own.ki * e_i + g_cross.ki * e_j;
            let rate = self.anti_windup.rate(integrand, u - u_sat, S::ONE);
            let raw = S::integrate(*i_next, self.period, rate);
            // A NaN is caught by the finiteness check below (confine keeps it NaN).
            *i_next = bound.confine(raw);
            *u_out = u_sat;
        }
        let integral = next.integral.map(S::integral_value);
        let finite = S::all_finite(integral.iter().chain(next.derivative.iter().flatten()));
        if finite {
            self.state = next;
        }
        self.guard.accept(Command {
            u: command.map(S::to_f32),
        })
    }

    fn reset(&mut self) {
        self.state = PidState::ZERO;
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
    use crate::Quantity;
    use proptest::prelude::*;
    use std::vec::Vec;
    use twinrotor_plant::{Plant, Tras, step_zoh};

    const DT: f32 = 0.01;

    fn single_axis(g: PidGains, aw: AntiWindup) -> CrossCoupledPid {
        let config = CrossCoupledPidConfig {
            own: [g, PidGains::ZERO],
            cross: [PidGains::ZERO; 2],
            limits: [Limits::UNIT; 2],
            anti_windup: aw,
            // The anti-windup alone, without the bound.
            integral_limits: [Limits::NONE; 2],
            plausibility: crate::test_papers::TRAS_PLAUSIBILITY,
        };
        CrossCoupledPid::new(DT, config).unwrap()
    }

    fn at(angle: [f32; 2]) -> Measurement {
        Measurement {
            angle,
            rate: [f32::NAN; 2], // never used
        }
    }

    fn to(angle: [f32; 2]) -> Reference {
        Reference {
            angle,
            rate: [0.0; 2],
        }
    }

    /// The command after a retune against the same controller without one, at a steady
    /// error: equal up to rounding (the bumpless transfer), for kp, ki and kd changes.
    #[test]
    fn retuning_at_a_steady_error_does_not_step_the_command() {
        let g = PidGains {
            kp: 0.5,
            ki: 1.0,
            kd: 0.2,
            tf: 0.05,
        };
        let (r, y) = (to([0.2, 0.0]), at([0.05, 0.0]));
        for new in [
            PidGains { kp: 1.5, ..g },
            PidGains { ki: 3.0, ..g },
            PidGains { kd: 0.6, ..g },
            PidGains {
                kp: 0.1,
                ki: 0.2,
                kd: 0.0,
                tf: 0.05,
            },
        ] {
            let (mut a, mut b) = (
                single_axis(g, AntiWindup::None),
                single_axis(g, AntiWindup::None),
            );
            for _ in 0..20 {
                a.step(&r, &y);
                b.step(&r, &y);
            }
            a.retune_gains([new, PidGains::ZERO], [PidGains::ZERO; 2])
                .unwrap();
            let (ua, ub) = (a.step(&r, &y).u, b.step(&r, &y).u);
            assert!((ua[0] - ub[0]).abs() < 1e-6, "{new:?}: {ua:?} {ub:?}");
            assert_eq!(a.config().own[0], new);
        }
    }

    #[test]
    fn a_refused_retune_changes_nothing_and_a_fresh_one_needs_no_transfer() {
        let g = PidGains {
            kp: 0.5,
            ki: 1.0,
            kd: 0.0,
            tf: 0.0,
        };
        let mut c = single_axis(g, AntiWindup::None);
        c.step(&to([0.2, 0.0]), &at([0.0; 2]));
        let integral = c.integral();
        let bad = PidGains { tf: -1.0, ..g };
        assert_eq!(
            c.retune_gains([bad, PidGains::ZERO], [PidGains::ZERO; 2]),
            Err(ConfigError::NonFinite)
        );
        assert_eq!((c.config().own[0], c.integral()), (g, integral));
        // After a reset there is no last error: the integral stays 0.
        c.reset();
        let more = PidGains { kp: 2.0, ..g };
        c.retune_gains([more, PidGains::ZERO], [PidGains::ZERO; 2])
            .unwrap();
        assert_eq!(c.integral(), [0.0; 2]);
    }

    #[test]
    fn filtered_derivative_of_a_ramp_matches_the_analytic_response() {
        // y = v·t through −kd s/(1 + s T_f): D(t) = −kd v (1 − e^{−t/T_f}) in continuous time.
        // The backward difference has pole T_f/(T_f + dt): D[k] = −kd v (1 − pole^k) exactly,
        // which approaches the continuous response as dt/T_f → 0.
        let (kd, tf, v) = (2.0f32, 0.1f32, 0.5f32);
        let g = PidGains {
            kp: 0.0,
            ki: 0.0,
            kd,
            tf,
        };
        let config = CrossCoupledPidConfig {
            limits: [Limits::NONE; 2],
            ..single_axis(g, AntiWindup::None).config
        };
        let mut c = CrossCoupledPid::new(DT, config).unwrap();
        let pole = tf / (tf + DT);
        assert_eq!(c.step(&to([0.0; 2]), &at([0.0; 2])).u[0], 0.0); // first sample: no kick
        for k in 1..=100 {
            let t = k as f32 * DT;
            let u = c.step(&to([0.0; 2]), &at([v * t, 0.0])).u[0];
            // Set-point weight 1 on P is 0 here; the output is −D only.
            let discrete = -kd * v * (1.0 - pole.powi(k));
            let continuous = -kd * v * (1.0 - (-t / tf).exp());
            assert!((u - discrete).abs() < 1e-4, "k {k}: {u} vs {discrete}");
            assert!(
                (u - continuous).abs() < 0.05 * kd * v,
                "k {k}: {u} vs {continuous}"
            );
        }
        // A reference step does not kick the derivative (derivative on measurement).
        let mut c = CrossCoupledPid::new(DT, config).unwrap();
        c.step(&to([0.0; 2]), &at([0.0; 2]));
        assert_eq!(c.step(&to([1.0, 0.0]), &at([0.0; 2])).u[0], 0.0);
    }

    #[test]
    fn cross_paths_act_on_the_other_axis() {
        let g = |kp| PidGains {
            kp,
            ki: 0.0,
            kd: 0.0,
            tf: 0.0,
        };
        let config = CrossCoupledPidConfig {
            own: [g(1.0), g(2.0)],
            cross: [g(0.5), g(-0.25)],
            limits: [Limits::NONE; 2],
            ..crate::test_papers::TRAS_CCPID
        };
        let mut c = CrossCoupledPid::new(DT, config).unwrap();
        // e = [0.2, −0.4]: u0 = 1·0.2 + 0.5·(−0.4), u1 = 2·(−0.4) − 0.25·0.2.
        let u = c.step(&to([0.2, -0.4]), &at([0.0; 2])).u;
        assert!(
            (u[0] - 0.0).abs() < 1e-6 && (u[1] + 0.85).abs() < 1e-6,
            "{u:?}"
        );
    }

    /// Plant input blocked (y = 0), reference 0.5 on axis 0 for `steps`.
    fn blocked_integral(aw: AntiWindup, steps: usize) -> f32 {
        let g = PidGains {
            kp: 1.5,
            ki: 0.4,
            kd: 0.5,
            tf: 0.05,
        };
        let mut c = single_axis(g, aw);
        for _ in 0..steps {
            let u = c.step(&to([0.5, 0.0]), &at([0.0; 2])).u;
            assert!(u[0].abs() <= 1.0);
        }
        c.integral()[0]
    }

    #[test]
    fn integrator_winds_up_without_anti_windup_only() {
        // Without: I = ki e t, linear in time.
        for steps in [1000, 2000] {
            let t = steps as f32 * DT;
            let i = blocked_integral(AntiWindup::None, steps);
            assert!((i - 0.4 * 0.5 * t).abs() < 1e-3 * t, "{i}");
        }
        // Back-calculation: I → ū − kp e + ki e T_t = 1 − 0.75 + 0.2·T_t, whatever the duration.
        let t_t = 0.5;
        for steps in [1000, 2000] {
            let i = blocked_integral(AntiWindup::tracking_time(t_t), steps);
            assert!((i - (0.25 + 0.2 * t_t)).abs() < 1e-4, "{i}");
        }
        // Clamping: integrates only until u reaches the limit, I = 1 − kp e = 0.25 (within one
        // step's increment ki e dt = 0.002).
        for steps in [1000, 2000] {
            let i = blocked_integral(AntiWindup::Clamping, steps);
            assert!((0.25 - 1e-6..=0.252 + 1e-6).contains(&i), "{i}");
        }
    }

    /// The printed horizontal TRAS model (Eq. 11), advanced by RK4 with the input held.
    fn linear_horizontal(x: [f64; 3], u: f64, dt: f64) -> [f64; 3] {
        let f = |x: [f64; 3]| [37.27 * x[1], -0.22 * x[1] + 0.195 * x[2], -5.68 * x[2] + u];
        let add =
            |x: [f64; 3], k: [f64; 3], s: f64| [x[0] + s * k[0], x[1] + s * k[1], x[2] + s * k[2]];
        let k1 = f(x);
        let k2 = f(add(x, k1, dt / 2.0));
        let k3 = f(add(x, k2, dt / 2.0));
        let k4 = f(add(x, k3, dt));
        core::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    }

    /// Settling steps (5 % band) after the plant is blocked for `blocked` steps, then released.
    fn recovery(aw: AntiWindup, blocked: usize) -> (usize, f64) {
        let mut c = CrossCoupledPid::new(
            DT,
            CrossCoupledPidConfig {
                anti_windup: aw,
                ..crate::test_papers::TRAS_CCPID
            },
        )
        .unwrap();
        let r = to([0.5, 0.0]);
        for _ in 0..blocked {
            c.step(&r, &at([0.0; 2]));
        }
        let mut x = [0.0; 3];
        let mut y = Vec::new();
        for _ in 0..4000 {
            let u = c.step(&r, &at([x[0] as f32, 0.0])).u;
            x = linear_horizontal(x, f64::from(u[0]), f64::from(DT));
            y.push(x[0]);
        }
        let settle = y
            .iter()
            .rposition(|v| (v - 0.5).abs() > 0.025)
            .map_or(0, |i| i + 1);
        (settle, y.iter().copied().fold(f64::MIN, f64::max))
    }

    #[test]
    fn recovery_after_saturation_is_faster_with_anti_windup() {
        let (st_none, peak_none) = recovery(AntiWindup::None, 1000);
        for aw in [AntiWindup::tracking_time(1.0), AntiWindup::Clamping] {
            let (st, peak) = recovery(aw, 1000);
            assert!(
                st < st_none && st < 4000,
                "{aw:?}: settling {st} vs {st_none}"
            );
            assert!(peak < peak_none, "{aw:?}: peak {peak} vs {peak_none}");
        }
    }

    /// Nonlinear coupled TRAS, 10 ms control period, paper step (0.8 rad h, 0.3 rad v) from
    /// rest at 0; returns the angle histories.
    fn tras_step(config: CrossCoupledPidConfig, seconds: usize) -> (Vec<f64>, Vec<f64>) {
        let tras = Tras::new(crate::test_papers::inteco_plant());
        let mut c = CrossCoupledPid::new(DT, config).unwrap();
        let r = to([0.8, 0.3]);
        let mut x = [0.0f64; 6];
        let (mut h, mut v) = (Vec::new(), Vec::new());
        for _ in 0..seconds * 100 {
            let a = tras.angles(&x);
            let u = c.step(&r, &at([a[0] as f32, a[1] as f32])).u;
            assert!(u.iter().all(|v| v.abs() <= 1.0));
            x = step_zoh(
                &tras,
                &x,
                &[f64::from(u[0]), f64::from(u[1])],
                &[0.0; 2],
                f64::from(DT),
                4,
            );
            let a = tras.angles(&x);
            h.push(a[0]);
            v.push(a[1]);
        }
        (h, v)
    }

    #[test]
    fn default_gains_stabilise_the_nonlinear_tras() {
        let (h, v) = tras_step(crate::test_papers::TRAS_CCPID, 50);
        let tail = |y: &[f64], r: f64| y[4000..].iter().map(|a| (a - r).abs()).fold(0.0, f64::max);
        // Settled to the references in the last 10 s of a 50 s run, with integral action.
        assert!(
            tail(&h, 0.8) < 0.01,
            "horizontal tail error {}",
            tail(&h, 0.8)
        );
        assert!(
            tail(&v, 0.3) < 0.01,
            "vertical tail error {}",
            tail(&v, 0.3)
        );
        let peak = |y: &[f64]| y.iter().copied().fold(f64::MIN, f64::max);
        assert!(
            peak(&h) < 0.8 * 1.3 && peak(&v) < 0.3 * 1.6,
            "{} {}",
            peak(&h),
            peak(&v)
        );
    }

    #[test]
    fn implausible_input_holds_the_command_and_keeps_state() {
        let mut c = CrossCoupledPid::new(DT, crate::test_papers::TRAS_CCPID).unwrap();
        let mut twin = c.clone();
        let r = to([0.5, 0.2]);
        let ms = [[0.1, 0.05], [0.12, 0.06], [0.15, 0.05]];
        let mut last = Command::ZERO;
        for m in ms {
            last = c.step(&r, &at(m));
            assert_eq!(last, twin.step(&r, &at(m)));
        }
        for bad in [f32::NAN, f32::INFINITY, -1e30, 1e3] {
            assert_eq!(c.step(&r, &at([bad, 0.0])), last);
            assert_eq!(c.rejection().unwrap().quantity, Quantity::Angle);
        }
        // The rejected measurements left no trace (the first sample repeats the last accepted
        // angle, so the gap's scaling of the derivative increment does not enter).
        for m in [[0.15, 0.05]].into_iter().chain(ms) {
            assert_eq!(c.step(&r, &at(m)), twin.step(&r, &at(m)));
            assert_eq!(c.rejection(), None);
        }
        // A rejected reference angle with a good measurement: the step runs on the last
        // plausible value of that angle (here 0.2), the other one is taken as given.
        for bad in [f32::NAN, f32::INFINITY, -1e30, 1e3] {
            let m = at([0.15, 0.05]);
            let u = c.step(&to([0.4, bad]), &m);
            assert_eq!(u, twin.step(&to([0.4, 0.2]), &m));
            let rejection = c.rejection().unwrap();
            assert_eq!(
                (rejection.quantity, rejection.axis),
                (Quantity::ReferenceAngle, 1)
            );
        }
    }

    #[test]
    fn derivative_after_a_gap_is_the_increment_per_period() {
        // Pure derivative, T_f = 0: u = −kd·(y[k] − y[k−1])/dt per period.
        let g = PidGains {
            kp: 0.0,
            ki: 0.0,
            kd: 0.5,
            tf: 0.0,
        };
        let config = CrossCoupledPidConfig {
            limits: [Limits::NONE; 2],
            ..single_axis(g, AntiWindup::None).config
        };
        let mut c = CrossCoupledPid::new(DT, config).unwrap();
        c.step(&to([0.0; 2]), &at([0.1, 0.0]));
        for _ in 0..8 {
            c.step(&to([0.0; 2]), &at([f32::NAN, 0.0]));
        }
        // 0.09 rad over the 9 periods since the last accepted sample: 0.01 rad per period.
        let u = c.step(&to([0.0; 2]), &at([0.19, 0.0])).u[0];
        assert!((u - (-0.5 * 0.01 / DT)).abs() < 1e-4, "{u}");
        // Next period without a gap: the plain increment again.
        let u = c.step(&to([0.0; 2]), &at([0.20, 0.0])).u[0];
        assert!((u - (-0.5 * 0.01 / DT)).abs() < 1e-4, "{u}");
    }

    #[test]
    fn integral_is_clamped_to_its_bound() {
        // Blocked plant, no anti-windup: I grows at ki·e = 0.2/s until a bound of 0.3 holds it.
        let g = PidGains {
            kp: 1.5,
            ki: 0.4,
            kd: 0.5,
            tf: 0.05,
        };
        let config = CrossCoupledPidConfig {
            integral_limits: [Limits::symmetric(0.3), Limits::UNIT],
            ..single_axis(g, AntiWindup::None).config
        };
        let mut c = CrossCoupledPid::new(DT, config).unwrap();
        for _ in 0..1000 {
            c.step(&to([0.5, 0.0]), &at([0.0; 2]));
        }
        assert_eq!(c.integral()[0], 0.3);
        // A one-sample jump faster than the rig's rate bound is rejected, not differentiated.
        let mut c = CrossCoupledPid::new(DT, crate::test_papers::TRAS_CCPID).unwrap();
        let last = c.step(&to([0.8, 0.3]), &at([0.8, 0.3]));
        assert_eq!(c.step(&to([0.8, 0.3]), &at([0.8, 0.0])), last);
        let rejection = c.rejection().unwrap();
        assert_eq!(
            (rejection.quantity, rejection.axis, rejection.value),
            (Quantity::Angle, 1, 0.0)
        );
        // Back at the last accepted angle: accepted; then 0.2 rad in one period (20 rad/s, the
        // paper's output disturbance step) is accepted too.
        c.step(&to([0.8, 0.3]), &at([0.8, 0.3]));
        assert_eq!(c.rejection(), None);
        c.step(&to([0.8, 0.3]), &at([0.8, 0.5]));
        assert_eq!(c.rejection(), None);
        // A derivative spike (one sample 0.9 rad off, inside the plausible range) cannot move
        // the default-bounded integrator beyond its bound.
        let mut c = CrossCoupledPid::new(DT, crate::test_papers::TRAS_CCPID).unwrap();
        for k in 0..200 {
            let y = if k == 100 { [-0.1, 0.0] } else { [0.8, 0.3] };
            c.step(&to([0.8, 0.3]), &at(y));
            assert!(c.integral().iter().all(|v| v.abs() <= 2.5));
        }
    }

    #[test]
    fn reset_restores_the_initial_behaviour() {
        let mut fresh = CrossCoupledPid::new(DT, crate::test_papers::TRAS_CCPID).unwrap();
        let mut used = fresh.clone();
        for k in 0..300 {
            used.step(&to([0.8, 0.3]), &at([0.001 * k as f32, -0.1]));
        }
        used.reset();
        for k in 0..50 {
            let m = at([0.3 - 0.002 * k as f32, 0.01 * k as f32]);
            assert_eq!(
                used.step(&to([0.8, 0.3]), &m),
                fresh.step(&to([0.8, 0.3]), &m)
            );
        }
    }

    #[test]
    fn invalid_configuration_is_rejected() {
        let good = crate::test_papers::TRAS_CCPID;
        assert_eq!(
            CrossCoupledPid::new(0.0, good).err(),
            Some(ConfigError::Period)
        );
        let mut bad = good;
        bad.cross[1].tf = -0.1;
        assert_eq!(
            CrossCoupledPid::new(DT, bad).err(),
            Some(ConfigError::NonFinite)
        );
        bad.cross[1].tf = f32::NAN;
        assert_eq!(
            CrossCoupledPid::new(DT, bad).err(),
            Some(ConfigError::NonFinite)
        );
        let fast = CrossCoupledPidConfig {
            anti_windup: AntiWindup::tracking_time(0.004),
            ..good
        };
        assert_eq!(
            CrossCoupledPid::new(DT, fast).err(),
            Some(ConfigError::TrackingUnstable)
        );
    }

    fn any_gains() -> impl Strategy<Value = PidGains> {
        (-10.0f32..10.0, -10.0f32..10.0, -10.0f32..10.0, 0.0f32..1.0)
            .prop_map(|(kp, ki, kd, tf)| PidGains { kp, ki, kd, tf })
    }

    fn any_config() -> impl Strategy<Value = CrossCoupledPidConfig> {
        use crate::test_support::{any_anti_windup, any_limits, any_plausibility};
        (
            prop::array::uniform2(any_gains()),
            prop::array::uniform2(any_gains()),
            prop::array::uniform2(0.0f32..5.0),
            any_anti_windup(DT, 1.0),
            prop::array::uniform2(any_limits(10.0)),
            any_plausibility(),
        )
            .prop_map(
                |(own, cross, limits, anti_windup, integral_limits, plausibility)| {
                    CrossCoupledPidConfig {
                        own,
                        cross,
                        limits: limits.map(Limits::symmetric),
                        anti_windup,
                        integral_limits,
                        plausibility,
                    }
                },
            )
    }

    /// Fuzz: any valid configuration, any inputs (non-finite and huge included): never a
    /// panic, the command always finite and within the limits, the integrators always
    /// finite and inside their bound, and a rejected step holds the last command.
    fn fuzz_steps<S: crate::scalar::Scalar>(
        config: CrossCoupledPidConfig,
        inputs: &[(Reference, Measurement)],
    ) -> Result<(), TestCaseError> {
        let mut c = CrossCoupledPid::<S>::with_arithmetic(DT, config).unwrap();
        crate::test_support::fuzz_controller(
            &mut c,
            &config.limits,
            (&config.plausibility, Inputs::ANGLES),
            inputs,
            |c| {
                crate::test_support::in_limits(&c.integral(), &config.integral_limits)
                    && c.state
                        .derivative
                        .iter()
                        .flatten()
                        .all(|v| v.to_f32().is_finite())
            },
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
            fuzz_steps::<crate::scalar::Q8_24>(config, &inputs)?;
        }
    }
}
