//! Output saturation and integrator anti-windup shared by the LQR-family and PID controllers.
//!
//! Every integrator in [`crate::lqr`], [`crate::dilqr`] and [`crate::pid`] is advanced the same
//! way: the controller computes its unsaturated output `u` from the current integrator state,
//! saturates it to `ū = sat(u)` (TRAS Eq. 34–35), and then integrates
//!
//! ```text
//! z[k+1] = z[k] + dt · rate(integrand[k], u[k] − ū[k])
//! ```
//!
//! where [`AntiWindup::rate`] is the integrand itself (no anti-windup), the back-calculation
//! rate `integrand + gain·(ū − u)` (TRAS Eq. 30–31, Åström & Rundqwist 1989), or zero while the
//! output is saturated and the integrand would push it further (clamping / conditional
//! integration). All inputs are held over the period (the command is a zero-order hold), so
//! this forward sum is the exact integral of the held rate, not an Euler approximation.

use crate::math::saturate;
use crate::scalar::Scalar;

/// Closed output interval `[lo, hi]`, in the controller's output units (V or normalised).
///
/// Always valid: `lo <= hi`, neither is NaN (either may be infinite).
///
/// ```
/// use twinrotor_core::antiwindup::Limits;
///
/// let volts = Limits::symmetric(-12.0); // the sign of `max` does not matter
/// assert_eq!((volts.lo(), volts.hi()), (-12.0, 12.0));
/// assert_eq!(volts.apply(30.0), 12.0);
/// assert_eq!(volts.apply(f32::NAN), 0.0); // a NaN never reaches a motor
/// assert!(volts.confine(f32::NAN).is_nan()); // ... but an integrator's NaN stays visible
/// assert_eq!(Limits::new(1.0, -1.0), None);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Limits {
    lo: f32,
    hi: f32,
}

impl Limits {
    /// No saturation at all.
    pub const NONE: Self = Self {
        lo: f32::NEG_INFINITY,
        hi: f32::INFINITY,
    };

    /// The TRAS's normalised input range `[-1, 1]` (= ±24 V on the rig).
    pub const UNIT: Self = Self::symmetric(1.0);

    /// `[-|max|, |max|]`. A NaN `max` gives `[0, 0]` (the output is forced to 0).
    pub const fn symmetric(max: f32) -> Self {
        let m = if max.is_nan() { 0.0 } else { max.abs() };
        Self { lo: -m, hi: m }
    }

    /// `[lo, hi]`, or `None` if `lo > hi` or either is NaN.
    pub const fn new(lo: f32, hi: f32) -> Option<Self> {
        // A NaN fails the comparison.
        if lo <= hi {
            Some(Self { lo, hi })
        } else {
            None
        }
    }

    /// Lower limit.
    pub const fn lo(&self) -> f32 {
        self.lo
    }

    /// Upper limit.
    pub const fn hi(&self) -> f32 {
        self.hi
    }

    /// `x` saturated into the limits, but a NaN stays NaN: for an integrator whose NaN must
    /// reach the finiteness check of its commit rather than be read as a valid `0`.
    #[inline]
    pub fn confine(&self, x: f32) -> f32 {
        // A comparison with NaN is false: NaN passes through both.
        let x = if x < self.lo { self.lo } else { x };
        if x > self.hi { self.hi } else { x }
    }

    /// `sat(u)`, Eq. 35 of the TRAS paper. A NaN gives `0` saturated into the limits, so a bad
    /// value never reaches a motor.
    #[inline]
    pub fn apply(&self, u: f32) -> f32 {
        saturate(u, self.lo, self.hi)
    }
}

/// [`Limits`] in a controller's number type `S`, converted once at construction: the lower
/// limit rounded up, the upper rounded down (for `f32`: the same values), so a value saturated
/// into them is within the `f32` limits too. Only an interval that holds no value of `S` at
/// all (e.g. `[0.1, 0.1]` in fixed point) is left, to its rounded-up lower end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Bounds<S> {
    lo: S,
    hi: S,
}

impl<S: Scalar> Bounds<S> {
    /// `limits` in `S`.
    pub(crate) fn of(limits: &Limits) -> Self {
        let lo = S::ceil_from_f32(limits.lo);
        let hi = S::floor_from_f32(limits.hi);
        Self {
            lo,
            hi: if hi < lo { lo } else { hi },
        }
    }

    /// [`Limits::apply`].
    #[inline(always)]
    pub(crate) fn apply(&self, u: S) -> S {
        u.saturate(self.lo, self.hi)
    }

    /// [`Limits::confine`] for an integrator state ([`Scalar::Integral`]; NaN passes through):
    /// compared exactly, so a state beyond a bound by less than one resolution step of `S` is
    /// set to it too.
    #[inline(always)]
    pub(crate) fn confine(&self, acc: S::Integral) -> S::Integral {
        let (lo, hi) = (S::integral_of(self.lo), S::integral_of(self.hi));
        let acc = if acc < lo { lo } else { acc };
        if acc > hi { hi } else { acc }
    }
}

/// The zero command of a controller with output `limits`: 0 saturated into them per axis.
pub(crate) fn zero_within(limits: &[Limits; 2]) -> crate::Command {
    crate::Command {
        u: limits.map(|l| l.apply(0.0)),
    }
}

/// How an integrator reacts to output saturation.
///
/// ```
/// use twinrotor_core::antiwindup::AntiWindup;
///
/// // Tracking time T_t = 0.1 s: back-calculation gain 1/T_t = 10 per second.
/// let aw = AntiWindup::tracking_time(0.1);
/// assert_eq!(aw, AntiWindup::BackCalculation { gain: 10.0 });
/// // 0.5 output units beyond the limit, no error: the integrator is pulled back at 10 · 0.5 /s.
/// assert_eq!(aw.rate(0.0, 0.5, 1.0), -5.0);
/// // Clamping holds an integrand that would push further into saturation, not one leaving it.
/// assert_eq!(AntiWindup::Clamping.rate(1.0, 0.5, 1.0), 0.0);
/// assert_eq!(AntiWindup::Clamping.rate(-1.0, 0.5, 1.0), -1.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum AntiWindup {
    /// Plain integration: the integrator winds up under saturation.
    None,
    /// Back-calculation: `z' = integrand + gain·(ū − u)` (TRAS Eq. 30–31 with `gain = 1`).
    ///
    /// `gain` is in integrator units per output unit per second. For an integrator kept in
    /// output units it is `1/T_t` with `T_t` the tracking time constant
    /// ([`AntiWindup::tracking_time`]). With the integrator acting on the output through a gain
    /// `g`, the discrete update is stable only for `0 < dt·gain·g < 2`; the controllers check
    /// this at construction ([`ConfigError::TrackingUnstable`]).
    BackCalculation {
        /// Tracking gain (≥ 0; 0 is the same as [`AntiWindup::None`]).
        gain: f32,
    },
    /// Clamping (conditional integration): the integrator stops while the output is saturated
    /// and the integrand would drive it further into saturation; it integrates normally
    /// otherwise.
    Clamping,
}

impl AntiWindup {
    /// Back-calculation with tracking time constant `t_t` (s) for an integrator kept in output
    /// units: `gain = 1/t_t`.
    pub const fn tracking_time(t_t: f32) -> Self {
        Self::BackCalculation { gain: 1.0 / t_t }
    }

    /// Rate of change of the integrator state over the coming period.
    ///
    /// - `integrand`: what the integrator integrates without saturation (e.g. the error `e`);
    /// - `excess`: `u − ū`, the unsaturated minus the saturated output (0 when not saturated);
    /// - `effect`: the gain from the integrator state to `u` (only its sign matters, and only
    ///   for [`AntiWindup::Clamping`]).
    #[inline]
    pub fn rate(self, integrand: f32, excess: f32, effect: f32) -> f32 {
        match self {
            Self::None => integrand,
            Self::BackCalculation { gain } => back_calculation(integrand, excess, gain),
            Self::Clamping => conditional_integration(integrand, excess, effect),
        }
    }

    /// Check that the discrete integrator update is stable with period `dt` when the integrator
    /// acts on the output through `effect` (see [`AntiWindup::BackCalculation`]).
    pub fn check(self, dt: f32, effect: f32) -> Result<(), ConfigError> {
        match self {
            Self::None | Self::Clamping => Ok(()),
            Self::BackCalculation { gain } => {
                if !gain.is_finite() || gain < 0.0 {
                    Err(ConfigError::NonFinite)
                } else if dt * gain * effect.abs() >= 2.0 {
                    Err(ConfigError::TrackingUnstable)
                } else {
                    Ok(())
                }
            }
        }
    }
}

/// [`AntiWindup`] in a controller's number type `S`, converted once at construction (the
/// same rates: [`back_calculation`], [`conditional_integration`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Windup<S> {
    /// [`AntiWindup::None`].
    None,
    /// [`AntiWindup::BackCalculation`].
    BackCalculation { gain: S },
    /// [`AntiWindup::Clamping`].
    Clamping,
}

impl<S: Scalar> Windup<S> {
    /// `anti_windup` in `S`.
    pub(crate) fn of(anti_windup: AntiWindup) -> Self {
        match anti_windup {
            AntiWindup::None => Self::None,
            AntiWindup::BackCalculation { gain } => Self::BackCalculation {
                gain: S::from_f32(gain),
            },
            AntiWindup::Clamping => Self::Clamping,
        }
    }

    /// [`AntiWindup::rate`].
    #[inline(always)]
    pub(crate) fn rate(self, integrand: S, excess: S, effect: S) -> S {
        match self {
            Self::None => integrand,
            Self::BackCalculation { gain } => back_calculation(integrand, excess, gain),
            Self::Clamping => conditional_integration(integrand, excess, effect),
        }
    }
}

/// Back-calculation rate `integrand + gain·(ū − u)` = `integrand − gain·excess` (TRAS Eq. 31).
#[inline]
pub fn back_calculation<S: Scalar>(integrand: S, excess: S, gain: S) -> S {
    integrand - gain * excess
}

/// Conditional-integration rate: `0` if the output is saturated (`excess ≠ 0`) and integrating
/// `integrand` through `effect` would increase the excess; `integrand` otherwise. (In fixed
/// point a product too small for the format rounds to 0 and reads as "integrate".)
#[inline]
pub fn conditional_integration<S: Scalar>(integrand: S, excess: S, effect: S) -> S {
    if excess * integrand * effect > S::ZERO {
        S::ZERO
    } else {
        integrand
    }
}

/// Why a controller configuration was rejected at construction.
///
/// ```
/// use twinrotor_core::antiwindup::{AntiWindup, ConfigError};
/// use twinrotor_core::lqr::LqrPid;
///
/// // dt·gain·|effect| = 0.01 s · 300 /s · 1 = 3 ≥ 2: the discrete integrator would diverge.
/// let fast = AntiWindup::BackCalculation { gain: 300.0 };
/// assert_eq!(fast.check(0.01, 1.0), Err(ConfigError::TrackingUnstable));
/// assert_eq!(fast.check(0.001, 1.0), Ok(()));
/// // A control period must be finite and positive.
/// let err = LqrPid::new(0.0, twinrotor_rig::papers::taskin_lqr()).unwrap_err();
/// assert_eq!(err, ConfigError::Period);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ConfigError {
    /// The control period is not finite and positive.
    Period,
    /// A gain or time constant is NaN or infinite (or negative where it must not be).
    NonFinite,
    /// The back-calculation tracking gain makes the discrete integrator unstable
    /// (`dt·gain·|effect| ≥ 2`).
    TrackingUnstable,
}

/// `Ok(dt)` if the control period is finite and positive.
pub(crate) fn check_period(dt: f32) -> Result<f32, ConfigError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(dt)
    } else {
        Err(ConfigError::Period)
    }
}

/// `Ok` if every value is finite.
pub(crate) fn check_finite<'a>(
    values: impl IntoIterator<Item = &'a f32>,
) -> Result<(), ConfigError> {
    if values.into_iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ConfigError::NonFinite)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_are_valid_by_construction() {
        assert_eq!(Limits::new(1.0, -1.0), None);
        assert_eq!(Limits::new(f32::NAN, 1.0), None);
        let l = Limits::symmetric(-24.0);
        assert_eq!((l.lo(), l.hi()), (-24.0, 24.0));
        assert_eq!(Limits::symmetric(f32::NAN).apply(5.0), 0.0);
        assert_eq!(Limits::UNIT.apply(3.0), 1.0);
        assert_eq!(Limits::UNIT.apply(-3.0), -1.0);
        assert_eq!(Limits::UNIT.apply(0.25), 0.25);
        assert_eq!(Limits::UNIT.apply(f32::NAN), 0.0);
        assert_eq!(Limits::UNIT.apply(f32::NEG_INFINITY), -1.0);
        // A NaN maps to 0 and then into the interval, even if 0 is outside it.
        let pos = Limits::new(0.5, 2.0).unwrap();
        assert_eq!(pos.apply(f32::NAN), 0.5);
        assert_eq!(Limits::NONE.apply(1e30), 1e30);
    }

    #[test]
    fn back_calculation_drives_the_excess_to_zero() {
        // Integrator z acting on u = z through effect 1, output limited to 1, integrand 0:
        // z' = −gain·(z − 1) → z → 1 = the limit, geometrically with factor (1 − dt·gain).
        let aw = AntiWindup::tracking_time(0.1);
        let (dt, lim) = (0.01, Limits::UNIT);
        let mut z = 5.0f32;
        for k in 1..=100 {
            let excess = z - lim.apply(z);
            z += dt * aw.rate(0.0, excess, 1.0);
            let expected = 1.0 + 4.0 * 0.9f32.powi(k);
            assert!((z - expected).abs() < 1e-4, "k={k}: {z} vs {expected}");
        }
    }

    #[test]
    fn clamping_freezes_only_in_the_saturating_direction() {
        // Saturated high (excess > 0): a positive integrand through a positive effect is held...
        assert_eq!(conditional_integration(1.0, 0.5, 1.0), 0.0);
        // ...but one that would leave saturation is integrated.
        assert_eq!(conditional_integration(-1.0, 0.5, 1.0), -1.0);
        // Negative effect flips the direction.
        assert_eq!(conditional_integration(-1.0, 0.5, -2.0), 0.0);
        // Not saturated: always integrated.
        assert_eq!(conditional_integration(1.0, 0.0, 1.0), 1.0);
        assert_eq!(AntiWindup::None.rate(1.0, 0.5, 1.0), 1.0);
    }

    #[test]
    fn discrete_tracking_stability_is_checked() {
        assert_eq!(AntiWindup::tracking_time(0.01).check(0.01, 1.0), Ok(()));
        assert_eq!(
            AntiWindup::tracking_time(0.005).check(0.01, 1.0),
            Err(ConfigError::TrackingUnstable)
        );
        assert_eq!(
            AntiWindup::BackCalculation { gain: 1.0 }.check(0.01, 250.0),
            Err(ConfigError::TrackingUnstable)
        );
        assert_eq!(
            AntiWindup::BackCalculation { gain: f32::NAN }.check(0.01, 1.0),
            Err(ConfigError::NonFinite)
        );
        assert_eq!(check_period(0.0), Err(ConfigError::Period));
        assert_eq!(check_period(f32::INFINITY), Err(ConfigError::Period));
        assert_eq!(check_period(0.001), Ok(0.001));
    }
}
