//! The fuzzy controller of Taskin 2014 (Section 3, Fig. 2–3): one independent fuzzy system per
//! axis, fed `λ = ė + α e`, `ė` and `e`.

use super::fis::Fis;
use super::select::clamp;
use super::taskin::TASKIN_FIS;
use crate::controller::{Command, Controller, InputGuard, Measurement, Reference};
use crate::lqr::TRMS_LIMITS;
use crate::plausibility::{Inputs, Plausibility, Rejection};

/// Scaling of one axis (Taskin 2014, Eq. 4–7, Table 3) and its actuator limits.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct AxisConfig {
    /// `SF₁`: `λ_N = SF₁ λ` (Eq. 4), per (rad/s).
    pub sf_lambda: f32,
    /// `SF₂`: `ė_N = SF₂ ė` (Eq. 5), per (rad/s).
    pub sf_rate: f32,
    /// `SF₃`: `e_N = SF₃ e` (Eq. 6), per rad.
    pub sf_error: f32,
    /// `SF₄`: `u = SF₄ u_N` (Eq. 7), V.
    pub sf_output: f32,
    /// `α` in `λ = ė + α e`, 1/s.
    pub alpha: f32,
    /// Command limits `[min, max]`, V.
    pub limits: [f32; 2],
}

impl AxisConfig {
    /// Table 3 (the same for pitch and yaw) with symmetric limits `±limit` V.
    pub const fn taskin(limit: f32) -> Self {
        Self {
            sf_lambda: 1.0 / 3.0,
            sf_rate: 1.0 / 40.0,
            sf_error: 9.0 / 10.0,
            sf_output: 4000.0,
            alpha: 2.0,
            limits: [-limit, limit],
        }
    }
}

/// Per-axis configuration, axis order `[pitch, yaw]`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FuzzyConfig {
    /// `[pitch, yaw]`.
    pub axes: [AxisConfig; 2],
    /// The inputs the rig can produce; others are rejected. All four inputs are used and
    /// checked.
    pub plausibility: Plausibility,
}

impl FuzzyConfig {
    /// Table 3 on the Quanser rig's amplifier limits ([`TRMS_LIMITS`]: pitch ±24 V, yaw ±15 V,
    /// the one copy in this crate of the TRMS rig file's `[actuator] limits`); inputs checked
    /// against [`Plausibility::TRMS`].
    pub const TASKIN: Self = Self {
        axes: [
            AxisConfig::taskin(TRMS_LIMITS[0].hi()),
            AxisConfig::taskin(TRMS_LIMITS[1].hi()),
        ],
        plausibility: Plausibility::TRMS,
    };
}

/// 0 saturated into one axis' limits (`const`: [`FuzzyController::new`] is).
const fn zero_of(axis: &AxisConfig) -> f32 {
    let [lo, hi] = axis.limits;
    if 0.0 < lo {
        lo
    } else if 0.0 > hi {
        hi
    } else {
        0.0
    }
}

/// 0 saturated into each axis' limits.
const fn zero_within(axes: &[AxisConfig; 2]) -> Command {
    let [first, second] = axes;
    Command {
        u: [zero_of(first), zero_of(second)],
    }
}

/// The normalised fuzzy system a [`FuzzyController`] runs: `u_N = evaluate([λ_N, ė_N, e_N])`.
pub trait FuzzySystem {
    /// `u_N` for the normalised inputs `[λ_N, ė_N, e_N]`; finite and never NaN.
    fn evaluate(&self, inputs: [f32; 3]) -> f32;
}

/// Taskin's system [`TASKIN_FIS`] as a zero-sized type. Reaching the tables through a type
/// rather than a pointer lets the compiler treat them as constants and fold them into the code:
/// one [`FuzzyController::taskin`] step (both axes) was ≈ 1,020 instructions on the emulated
/// Cortex-M4F before the input checks (≈ 1,120 with them), against ≈ 2,460 for the same system
/// behind a `&'static Fis`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Taskin;

impl FuzzySystem for Taskin {
    #[inline]
    fn evaluate(&self, inputs: [f32; 3]) -> f32 {
        // Through the `const` (promoted to a `'static` borrow, no copy): each crate that calls
        // this sees the tables, so they fold even without LTO.
        TASKIN_FIS.evaluate(inputs)
    }
}

impl<const N_TERMS: usize, const N_OUT: usize, const N_RULES: usize> FuzzySystem
    for Fis<3, N_TERMS, N_OUT, N_RULES>
{
    #[inline]
    fn evaluate(&self, inputs: [f32; 3]) -> f32 {
        Fis::evaluate(self, inputs)
    }
}

impl<S: FuzzySystem + ?Sized> FuzzySystem for &S {
    #[inline]
    fn evaluate(&self, inputs: [f32; 3]) -> f32 {
        (**self).evaluate(inputs)
    }
}

/// The fuzzy controller of Taskin 2014: per axis `u = sat(SF₄ · FIS(λ_N, ė_N, e_N))`.
///
/// Per axis (Section 3, Eq. 4–7):
/// - `e = y − r`, `ė = ẏ − ṙ` (measured minus reference, angle and rate),
/// - `λ = ė + α e` in physical units, then `λ_N = SF₁ λ`, `ė_N = SF₂ ė`, `e_N = SF₃ e`, each
///   clamped to `[−1, 1]` (by the fuzzy system's input universes),
/// - `u = SF₄ u_N`, saturated to the axis limits. No gravity feed-forward.
///
/// Both axes run the same fuzzy system `S` (as in the paper), each with its own scaling.
///
/// Readings (`docs/taskin-trms.md` §Deviations), each a choice the paper leaves open:
/// - The error sign is `e = y − r`: the paper does not define it, and with `e = r − y` Table 2
///   drives the plant away from the reference (its "all inputs P → NB" then means "below the
///   reference and falling → push down").
/// - Section 3 prints `λ_N = ė_N + α e_N`; combined with Eq. 4 (`λ_N = SF₁ λ`) this reads as
///   `λ = ė + α e` in physical units. The other reading, `λ_N = SF₁ (ė_N + α e_N)`, is ~3×
///   faster with ~30 % yaw overshoot, which is not Table 4.
///
/// Implausible input (any angle, rate, reference angle or reference rate outside
/// [`FuzzyConfig::plausibility`], or NaN/infinite): the step holds the last command and reports
/// it in [`Controller::rejection`], like every controller of the crate; so does a measured angle
/// that jumped out of reach of the last accepted one ([`AngleSlew`](crate::AngleSlew)). The law itself is
/// static; the held command and the last accepted angles are its only memory. Below the check, [`axis_command`]
/// (`FuzzyController::axis_command`) still reads a NaN error or rate as 0 and saturates ±∞, so
/// it is total on its own. The command is always finite and within the limits, and every step
/// costs the same.
///
/// [`axis_command`]: FuzzyController::axis_command
///
/// ```
/// use twinrotor_core::fuzzy::FuzzyController;
/// use twinrotor_core::{Controller, Measurement, Reference};
///
/// let mut fuzzy = FuzzyController::taskin(0.001);
/// let target = Reference { angle: [1.0, 0.0], rate: [0.0; 2] };
/// // Pitch 1 rad below its target, at rest: the rule base pushes up hard, to the 24 V limit.
/// let u = fuzzy.step(&target, &Measurement::default()).u;
/// assert_eq!(u, [24.0, 0.0]);
/// // On target and at rest: no action (after a reset: 1 rad in 1 ms would be a jump).
/// let on_target = Measurement { angle: [1.0, 0.0], rate: [0.0; 2] };
/// fuzzy.reset();
/// assert_eq!(fuzzy.step(&target, &on_target).u, [0.0, 0.0]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzyController<S = Taskin> {
    system: S,
    config: FuzzyConfig,
    period: f32,
    /// The input check (all four inputs) and the command of a rejected step.
    guard: InputGuard,
}

impl FuzzyController {
    /// Taskin's controller: [`TASKIN_FIS`] with [`FuzzyConfig::TASKIN`], control period `dt` s.
    pub const fn taskin(dt: f32) -> Self {
        Self::new(dt, Taskin, FuzzyConfig::TASKIN)
    }
}

impl<S: FuzzySystem> FuzzyController<S> {
    /// A controller with period `dt` s running `system` (e.g. a `&'static Fis<3, …>`, or a
    /// [`Fis`] by value) on both axes with `config`.
    pub const fn new(dt: f32, system: S, config: FuzzyConfig) -> Self {
        Self {
            system,
            config,
            period: dt,
            guard: InputGuard::new(&config.plausibility, dt, zero_within(&config.axes)),
        }
    }

    /// The configuration.
    pub const fn config(&self) -> &FuzzyConfig {
        &self.config
    }

    /// The fuzzy system.
    pub const fn system(&self) -> &S {
        &self.system
    }

    /// The normalised fuzzy inputs `[λ_N, ė_N, e_N]` (Eq. 4–6, before clamping) of one axis for
    /// the error `e = y − r` (rad) and error rate `ė = ẏ − ṙ` (rad/s); NaN read as 0.
    pub fn normalised_inputs(axis: &AxisConfig, error: f32, error_rate: f32) -> [f32; 3] {
        let e = if error.is_nan() { 0.0 } else { error };
        let e_dot = if error_rate.is_nan() { 0.0 } else { error_rate };
        Self::normalised_non_nan(axis, e, e_dot)
    }

    /// [`normalised_inputs`](Self::normalised_inputs) for an error and error rate that are not
    /// NaN (differences of accepted, hence finite, inputs).
    #[inline(always)]
    fn normalised_non_nan(axis: &AxisConfig, e: f32, e_dot: f32) -> [f32; 3] {
        let lambda = e_dot + axis.alpha * e;
        let lambda = if lambda.is_nan() { 0.0 } else { lambda };
        [
            axis.sf_lambda * lambda,
            axis.sf_rate * e_dot,
            axis.sf_error * e,
        ]
    }

    /// The saturated command (V) of one axis for error `e = y − r` and rate `ė = ẏ − ṙ`.
    #[inline]
    pub fn axis_command(&self, axis: &AxisConfig, error: f32, error_rate: f32) -> f32 {
        self.command_of(axis, Self::normalised_inputs(axis, error, error_rate))
    }

    /// The saturated command (V) for the normalised inputs `[λ_N, ė_N, e_N]`.
    #[inline(always)]
    fn command_of(&self, axis: &AxisConfig, normalised: [f32; 3]) -> f32 {
        let u_n = self.system.evaluate(normalised);
        let [lo, hi] = axis.limits;
        let u = axis.sf_output * u_n;
        // NaN only from a NaN scaling factor; read as 0 like every other NaN.
        clamp(if u.is_nan() { 0.0 } else { u }, lo, hi)
    }
}

impl<S: FuzzySystem> Controller for FuzzyController<S> {
    fn step(&mut self, reference: &Reference, measurement: &Measurement) -> Command {
        if let Err(held) = self.guard.admit(
            &self.config.plausibility,
            Inputs::ALL,
            reference,
            measurement,
        ) {
            return held;
        }
        let mut u = [0.0; 2];
        for ((((u, axis), y), y_dot), (r, r_dot)) in u
            .iter_mut()
            .zip(&self.config.axes)
            .zip(measurement.angle)
            .zip(measurement.rate)
            .zip(reference.angle.into_iter().zip(reference.rate))
        {
            // Accepted inputs are finite, so neither difference is NaN: `axis_command` without
            // its NaN reads (the same result, fewer instructions).
            *u = self.command_of(axis, Self::normalised_non_nan(axis, y - r, y_dot - r_dot));
        }
        self.guard.accept(Command { u })
    }

    /// Forget the held command (the law itself is static).
    fn reset(&mut self) {
        self.guard.reset();
    }

    fn period(&self) -> f32 {
        self.period
    }

    fn rejection(&self) -> Option<Rejection> {
        self.guard.rejection()
    }
}
