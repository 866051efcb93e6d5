//! The fuzzy controller of Taskin 2014 (Section 3, Fig. 2–3): one independent fuzzy system per
//! axis, fed `λ = ė + α e`, `ė` and `e`.

use super::fis::Fis;
use super::taskin::TASKIN_FIS;
use crate::controller::{Command, Controller, Measurement, Reference};
use crate::math::saturate;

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
}

impl FuzzyConfig {
    /// Table 3 on the Quanser rig's amplifier limits: pitch ±24 V, yaw ±15 V.
    pub const TASKIN: Self = Self {
        axes: [AxisConfig::taskin(24.0), AxisConfig::taskin(15.0)],
    };
}

/// The fuzzy controller of Taskin 2014: per axis `u = sat(SF₄ · FIS(λ_N, ė_N, e_N))`.
///
/// Per axis (Section 3, Eq. 4–7):
/// - `e = y − r`, `ė = ẏ − ṙ` (measured minus reference, angle and rate),
/// - `λ = ė + α e` in physical units, then `λ_N = SF₁ λ`, `ė_N = SF₂ ė`, `e_N = SF₃ e`, each
///   clamped to `[−1, 1]` (by the fuzzy system's input universes),
/// - `u = SF₄ u_N`, saturated to the axis limits. No gravity feed-forward.
///
/// Readings (`shared/MODELS.md` §A), each a choice the paper leaves open:
/// - The error sign is `e = y − r`: the paper does not define it, and with `e = r − y` Table 2
///   drives the plant away from the reference (e.g. its `λ, ė, e` all P → NB means "too far
///   above and moving up → push down").
/// - Section 3 prints `λ_N = ė_N + α e_N`; combined with Eq. 4 (`λ_N = SF₁ λ`) this reads as
///   `λ = ė + α e` in physical units. The other reading, `λ_N = SF₁ (ė_N + α e_N)`, is ~3×
///   faster with ~30 % yaw overshoot, which is not Table 4.
///
/// Bad input: a NaN error or rate (from a NaN angle, rate or reference) is read as 0, i.e. that
/// signal carries no information and contributes no action; ±∞ saturates; an `∞ − ∞` in `λ`
/// is read as 0 too. The command is therefore always finite and within the limits. The
/// controller has no state (reset does nothing) and costs the same on every call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzyController<
    const N_TERMS: usize = 3,
    const N_OUT: usize = 5,
    const N_RULES: usize = 13,
> {
    fis: &'static Fis<3, N_TERMS, N_OUT, N_RULES>,
    config: FuzzyConfig,
    period: f32,
}

impl FuzzyController {
    /// Taskin's controller: [`TASKIN_FIS`] with [`FuzzyConfig::TASKIN`], control period `dt` s.
    pub const fn taskin(dt: f32) -> Self {
        Self::new(dt, &TASKIN_FIS, FuzzyConfig::TASKIN)
    }
}

impl<const N_TERMS: usize, const N_OUT: usize, const N_RULES: usize>
    FuzzyController<N_TERMS, N_OUT, N_RULES>
{
    /// A controller with period `dt` s running `fis` (inputs `[λ_N, ė_N, e_N]`) on both axes
    /// with `config`. (A system built at run time can be given a `'static` lifetime with
    /// `Box::leak` on a host, or a `static` cell on a target.)
    pub const fn new(
        dt: f32,
        fis: &'static Fis<3, N_TERMS, N_OUT, N_RULES>,
        config: FuzzyConfig,
    ) -> Self {
        Self {
            fis,
            config,
            period: dt,
        }
    }

    /// The configuration.
    pub const fn config(&self) -> &FuzzyConfig {
        &self.config
    }

    /// The fuzzy system.
    pub const fn fis(&self) -> &'static Fis<3, N_TERMS, N_OUT, N_RULES> {
        self.fis
    }

    /// The normalised fuzzy inputs `[λ_N, ė_N, e_N]` (Eq. 4–6, before clamping) of one axis for
    /// the error `e = y − r` (rad) and error rate `ė = ẏ − ṙ` (rad/s); NaN read as 0.
    pub fn normalised_inputs(axis: &AxisConfig, error: f32, error_rate: f32) -> [f32; 3] {
        let e = if error.is_nan() { 0.0 } else { error };
        let e_dot = if error_rate.is_nan() { 0.0 } else { error_rate };
        let lambda = e_dot + axis.alpha * e;
        let lambda = if lambda.is_nan() { 0.0 } else { lambda };
        [
            axis.sf_lambda * lambda,
            axis.sf_rate * e_dot,
            axis.sf_error * e,
        ]
    }

    /// The saturated command (V) of one axis for error `e = y − r` and rate `ė = ẏ − ṙ`.
    pub fn axis_command(&self, axis: &AxisConfig, error: f32, error_rate: f32) -> f32 {
        let u_n = self
            .fis
            .evaluate(Self::normalised_inputs(axis, error, error_rate));
        let [lo, hi] = axis.limits;
        saturate(axis.sf_output * u_n, lo, hi)
    }
}

impl<const N_TERMS: usize, const N_OUT: usize, const N_RULES: usize> Controller
    for FuzzyController<N_TERMS, N_OUT, N_RULES>
{
    fn step(&mut self, reference: &Reference, measurement: &Measurement) -> Command {
        let mut u = [0.0; 2];
        for ((((u, axis), y), y_dot), (r, r_dot)) in u
            .iter_mut()
            .zip(&self.config.axes)
            .zip(measurement.angle)
            .zip(measurement.rate)
            .zip(reference.angle.into_iter().zip(reference.rate))
        {
            *u = self.axis_command(axis, y - r, y_dot - r_dot);
        }
        Command { u }
    }

    /// Nothing to reset: the controller is static.
    fn reset(&mut self) {}

    fn period(&self) -> f32 {
        self.period
    }
}
