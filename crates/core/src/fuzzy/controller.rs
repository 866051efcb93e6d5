//! The fuzzy controller of Taskin 2014 (Section 3, Fig. 2–3): one independent fuzzy system per
//! axis, fed `λ = ė + α e`, `ė` and `e`.

use super::axis::AxisConfig;
use super::axis::{normalised_f32, saturated_f32};
use super::fis::Fis;
use super::format::{FixedAxis, Float, Format};
use super::taskin::TASKIN_FIS;
use crate::controller::{Controller, InputGuard};
use crate::plausibility::{Inputs, Plausibility, Rejection};
use crate::signals::{Command, Measurement, Reference};

/// Per-axis configuration, axis order `[pitch, yaw]`.
///
/// ```
/// use twinrotor_core::fuzzy::{FuzzyController, Taskin};
/// use twinrotor_core::{Controller, Measurement, Quantity, Reference};
///
/// // The fuzzy law uses all four inputs, so it checks the reference rate too (the LQR does not).
/// let dt = twinrotor_rig::papers::taskin().control.period_s as f32;
/// let mut fuzzy = FuzzyController::new(dt, Taskin, twinrotor_rig::papers::taskin_fuzzy());
/// let r = Reference { angle: [0.0; 2], rate: [0.0, f32::NAN] };
/// fuzzy.step(&r, &Measurement::default());
/// assert_eq!(fuzzy.rejection().map(|r| (r.quantity, r.axis)), Some((Quantity::ReferenceRate, 1)));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FuzzyConfig {
    /// `[pitch, yaw]`.
    pub axes: [AxisConfig; 2],
    /// The inputs the rig can produce; others are rejected. All four inputs are used and
    /// checked.
    pub plausibility: Plausibility,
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

/// Both axes' scaling in fixed point.
const fn fixed_axes(axes: &[AxisConfig; 2]) -> [FixedAxis; 2] {
    let [first, second] = axes;
    [FixedAxis::new(first), FixedAxis::new(second)]
}

/// The normalised fuzzy system a [`FuzzyController`] runs: `u_N = evaluate([λ_N, ė_N, e_N])`.
///
/// ```
/// use twinrotor_core::fuzzy::{Float, FuzzyController, FuzzySystem};
/// use twinrotor_core::{Controller, Measurement, Reference};
///
/// /// Not fuzzy at all: u_N = −e_N.
/// struct Proportional;
/// impl FuzzySystem for Proportional {
///     type Format = Float;
///     fn evaluate(&self, [_, _, e_n]: [f32; 3]) -> f32 {
///         (-e_n).clamp(-1.0, 1.0)
///     }
/// }
/// let config = twinrotor_rig::papers::taskin_fuzzy();
/// let dt = twinrotor_rig::papers::taskin().control.period_s as f32;
/// let mut c = FuzzyController::new(dt, Proportional, config);
/// // 1 mrad below the pitch target: u = SF₄ · SF₃ · 1e-3 (Eq. 6–7), V.
/// let u = c.step(&Reference { angle: [1e-3, 0.0], rate: [0.0; 2] }, &Measurement::default()).u;
/// let [pitch, _] = config.axes;
/// assert!((u[0] - pitch.sf_output * pitch.sf_error * 1e-3).abs() < 1e-3);
/// ```
pub trait FuzzySystem {
    /// The number format the controller scales in and the system takes its inputs in
    /// ([`Float`](super::Float) or [`Fixed`](super::Fixed)).
    type Format: Format;

    /// `u_N` for the normalised inputs `[λ_N, ė_N, e_N]`; finite and never NaN.
    fn evaluate(&self, inputs: [f32; 3]) -> f32;

    /// `u_N` of two input vectors in the system's [`Format`] (the two axes of a step). The
    /// default converts each to `f32` and [`evaluate`](Self::evaluate)s one after the other (for
    /// [`Float`](super::Float), the conversions are the identity).
    #[inline]
    fn evaluate_pair(
        &self,
        inputs: [[<Self::Format as Format>::Input; 3]; 2],
    ) -> [<Self::Format as Format>::Output; 2] {
        inputs.map(|x| {
            <Self::Format as Format>::output_from_f32(
                self.evaluate(x.map(<Self::Format as Format>::input_to_f32)),
            )
        })
    }
}

/// Both axes' evaluations of `fis`: phase by phase ([`Fis::evaluate_two`]) on out-of-order
/// cores with many registers (x86-64, AArch64), one after the other elsewhere (on the in-order
/// Cortex-M4F the interleaving buys nothing and keeps both axes' levels live). The same results
/// either way.
#[inline(always)]
fn pair<const N_TERMS: usize, const N_OUT: usize, const N_RULES: usize>(
    fis: &Fis<3, N_TERMS, N_OUT, N_RULES>,
    inputs: [[f32; 3]; 2],
) -> [f32; 2] {
    if cfg!(any(target_arch = "x86_64", target_arch = "aarch64")) {
        fis.evaluate_two(inputs)
    } else {
        inputs.map(|x| fis.evaluate(x))
    }
}

/// Taskin's system [`TASKIN_FIS`] as a zero-sized type. Reaching the tables through a type
/// rather than a pointer lets the compiler treat them as constants and fold them into the code
/// (the instruction counts of both forms: `docs/toolchain.md` §Instruction counts).
///
/// ```
/// use twinrotor_core::fuzzy::{FuzzySystem, TASKIN_FIS, Taskin};
///
/// // The rule base as a type: no bytes to store, the same numbers as the table.
/// assert_eq!(size_of::<Taskin>(), 0);
/// assert_eq!(Taskin.evaluate([0.3, -0.2, 0.5]), TASKIN_FIS.evaluate([0.3, -0.2, 0.5]));
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Taskin;

impl FuzzySystem for Taskin {
    type Format = Float;

    #[inline]
    fn evaluate(&self, inputs: [f32; 3]) -> f32 {
        // Through the `const` (promoted to a `'static` borrow, no copy): each crate that calls
        // this sees the tables, so they fold even without LTO.
        TASKIN_FIS.evaluate(inputs)
    }

    #[inline]
    fn evaluate_pair(&self, inputs: [[f32; 3]; 2]) -> [f32; 2] {
        pair(&TASKIN_FIS, inputs)
    }
}

impl<const N_TERMS: usize, const N_OUT: usize, const N_RULES: usize> FuzzySystem
    for Fis<3, N_TERMS, N_OUT, N_RULES>
{
    type Format = Float;

    #[inline]
    fn evaluate(&self, inputs: [f32; 3]) -> f32 {
        Fis::evaluate(self, inputs)
    }

    #[inline]
    fn evaluate_pair(&self, inputs: [[f32; 3]; 2]) -> [f32; 2] {
        pair(self, inputs)
    }
}

impl<S: FuzzySystem + ?Sized> FuzzySystem for &S {
    type Format = S::Format;

    #[inline]
    fn evaluate(&self, inputs: [f32; 3]) -> f32 {
        (**self).evaluate(inputs)
    }

    #[inline]
    fn evaluate_pair(
        &self,
        inputs: [[<Self::Format as Format>::Input; 3]; 2],
    ) -> [<Self::Format as Format>::Output; 2] {
        (**self).evaluate_pair(inputs)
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
/// [`FuzzyConfig::plausibility`], or NaN/infinite) is reported in [`Controller::rejection`], like
/// every controller of the crate: a rejected measurement (also a measured angle that jumped out
/// of reach of the last accepted one, [`AngleSlew`](crate::AngleSlew)) holds the last command; a
/// rejected reference value (with a good measurement) is replaced by its last plausible value.
/// The law itself is static; the held command, the last plausible reference and the last
/// accepted angles are its only memory. Below the check, [`axis_command`]
/// (`FuzzyController::axis_command`) still reads a NaN error or rate as 0 and saturates ±∞, so
/// it is total on its own. The command is always finite and within the limits, and every step
/// costs the same.
///
/// [`axis_command`]: FuzzyController::axis_command
///
/// ```
/// use twinrotor_core::fuzzy::{FuzzyController, Taskin};
/// use twinrotor_core::{Controller, Measurement, Reference};
///
/// // Taskin's rule base with the Taskin rig's scalings (Table 3) and amplifier limits (V).
/// let (rig, config) = (twinrotor_rig::papers::taskin(), twinrotor_rig::papers::taskin_fuzzy());
/// let mut fuzzy = FuzzyController::new(rig.control.period_s as f32, Taskin, config);
/// let target = Reference { angle: [1.0, 0.0], rate: [0.0; 2] };
/// // Pitch 1 rad below its target, at rest: the rule base pushes up hard, to the pitch limit.
/// let u = fuzzy.step(&target, &Measurement::default()).u;
/// assert_eq!(u, [config.axes[0].limits[1], 0.0]);
/// // On target and at rest: no action (after a reset: 1 rad in 1 ms would be a jump).
/// let on_target = Measurement { angle: [1.0, 0.0], rate: [0.0; 2] };
/// fuzzy.reset();
/// assert_eq!(fuzzy.step(&target, &on_target).u, [0.0, 0.0]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzyController<S = Taskin> {
    system: S,
    config: FuzzyConfig,
    /// The scaling of [`config`](Self::config) in fixed point (read by a system of the
    /// [`Fixed`](super::Fixed) format).
    fixed: [FixedAxis; 2],
    period: f32,
    /// The input check (all four inputs) and the command of a rejected step.
    guard: InputGuard,
}

impl<S: FuzzySystem> FuzzyController<S> {
    /// A controller with period `dt` s running `system` (e.g. a `&'static Fis<3, …>`, or a
    /// [`Fis`] by value) on both axes with `config`.
    pub const fn new(dt: f32, system: S, config: FuzzyConfig) -> Self {
        Self {
            system,
            config,
            fixed: fixed_axes(&config.axes),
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
        normalised_f32(axis, e, e_dot)
    }

    /// The saturated command (V) of one axis for error `e = y − r` and rate `ė = ẏ − ṙ`.
    #[inline]
    pub fn axis_command(&self, axis: &AxisConfig, error: f32, error_rate: f32) -> f32 {
        self.command_of(axis, Self::normalised_inputs(axis, error, error_rate))
    }

    /// The saturated command (V) for the normalised inputs `[λ_N, ė_N, e_N]`.
    #[inline(always)]
    fn command_of(&self, axis: &AxisConfig, normalised: [f32; 3]) -> f32 {
        Self::saturated(axis, self.system.evaluate(normalised))
    }

    /// `u = SF₄ u_N`, saturated to the axis limits (V).
    #[inline(always)]
    fn saturated(axis: &AxisConfig, u_n: f32) -> f32 {
        saturated_f32(axis, u_n)
    }
}

impl<S: FuzzySystem> Controller for FuzzyController<S> {
    fn step(&mut self, reference: &Reference, measurement: &Measurement) -> Command {
        let reference = match self.guard.admit(
            &self.config.plausibility,
            Inputs::ALL,
            reference,
            measurement,
        ) {
            Ok(admitted) => admitted.reference,
            Err(held) => return held,
        };
        let mut normalised = [[Default::default(); 3]; 2];
        for ((((n, (axis, fixed)), y), y_dot), (r, r_dot)) in normalised
            .iter_mut()
            .zip(self.config.axes.iter().zip(&self.fixed))
            .zip(measurement.angle)
            .zip(measurement.rate)
            .zip(reference.angle.into_iter().zip(reference.rate))
        {
            // Accepted inputs are finite: in `f32`, `normalised_inputs` without its NaN reads
            // (the same result, fewer instructions).
            *n = S::Format::inputs(axis, fixed, y, r, y_dot, r_dot);
        }
        let u_n = self.system.evaluate_pair(normalised);
        let mut u = [0.0; 2];
        for ((u, u_n), (axis, fixed)) in u
            .iter_mut()
            .zip(u_n)
            .zip(self.config.axes.iter().zip(&self.fixed))
        {
            *u = S::Format::command(axis, fixed, u_n);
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

    fn latched(&self) -> Option<Rejection> {
        self.guard.latched()
    }
}
