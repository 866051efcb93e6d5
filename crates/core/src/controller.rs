//! The one controller interface shared by firmware, simulator and link.

/// What the sensors report at one control tick (radians, radians per second).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Measurement {
    /// Measured angles, rad: TRMS `[pitch, yaw]`, TRAS `[horizontal, vertical]`.
    pub angle: [f32; 2],
    /// Angular rates, rad/s (measured, or estimated from the encoder by the sensor layer).
    /// Controllers with an observer (DILQRC) ignore them.
    pub rate: [f32; 2],
}

/// The desired trajectory at one control tick.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Reference {
    /// Desired angles, rad.
    pub angle: [f32; 2],
    /// Time derivative of the desired angles, rad/s (0 for steps).
    pub rate: [f32; 2],
}

/// Motor commands, already saturated to the actuator limits of the rig the controller is for
/// (volts for the TRMS, normalised `[-1, 1]` for the TRAS).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Command {
    /// Command per motor, same axis order as [`Measurement::angle`].
    pub u: [f32; 2],
}

impl Command {
    /// Both motors off.
    pub const ZERO: Self = Self { u: [0.0; 2] };
}

/// Whether the reference and measured angles are all finite: the input check of every
/// controller that steps on angles only (a `false` gives the controller's defined safe output).
pub(crate) fn angles_finite(reference: &Reference, measurement: &Measurement) -> bool {
    reference
        .angle
        .iter()
        .chain(&measurement.angle)
        .all(|v| v.is_finite())
}

/// A fixed-step, two-input two-output controller.
///
/// Implementations are constructed with their control period and must make `step()`
/// allocation-free, panic-free and of constant cost.
pub trait Controller {
    /// One control tick: compute the (saturated) motor command from the reference and the
    /// measurement taken at this tick, and advance the internal state by one period.
    fn step(&mut self, reference: &Reference, measurement: &Measurement) -> Command;

    /// Return the internal state (integrators, observers, filters) to its initial value.
    fn reset(&mut self);

    /// The control period this controller was built for, in seconds.
    fn period(&self) -> f32;
}
