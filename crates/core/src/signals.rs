//! What crosses a controller's boundary each period: the measurement and the reference in, the
//! motor command out. The bottom of the crate: every other module may use these, they use
//! nothing.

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
