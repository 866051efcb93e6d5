//! What crosses a controller's boundary each period: the measurement and the reference in, the
//! motor command out. The bottom of the crate: every other module may use these, they use
//! nothing.

/// What the sensors report at one control tick (radians, radians per second).
///
/// ```
/// use twinrotor_core::{Implausible, Measurement, Reference};
///
/// // Angles in radians: a 30° pitch reading is π/6 rad ...
/// let m = Measurement { angle: [30f32.to_radians(), 0.0], rate: [0.0; 2] };
/// assert!((m.angle[0] - core::f32::consts::FRAC_PI_6).abs() < 1e-7);
/// // ... and the same reading left in degrees is outside the pitch range of the Taskin rig.
/// let rig = twinrotor_rig::papers::taskin().plausibility();
/// let in_degrees = Measurement { angle: [30.0, 0.0], rate: [0.0; 2] };
/// let rejected = rig.check(&Reference::default(), &in_degrees).unwrap_err();
/// assert_eq!((rejected.axis, rejected.kind), (0, Implausible::OutOfRange));
/// ```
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
///
/// ```
/// use twinrotor_core::lqr::LqrPid;
/// use twinrotor_core::{Controller, Measurement, Reference};
///
/// // The FF+LQR+PID takes the desired rates as 0 ((a.6)): it neither uses nor checks them.
/// let rig = twinrotor_rig::papers::taskin();
/// let mut lqr = LqrPid::new(rig.control.period_s as f32, twinrotor_rig::papers::taskin_lqr())?;
/// let mut same = lqr.clone();
/// let steady = Reference { angle: [0.2, 0.0], rate: [0.0; 2] };
/// let broken_rate = Reference { rate: [f32::NAN, 0.0], ..steady };
/// let u = lqr.step(&broken_rate, &Measurement::default());
/// assert_eq!((u, lqr.rejection()), (same.step(&steady, &Measurement::default()), None));
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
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
///
/// ```
/// use twinrotor_core::fuzzy::{FuzzyController, Taskin};
/// use twinrotor_core::{Command, Controller, Measurement, Reference};
///
/// // Far below both targets: each motor's command is already at its limit (V on the TRMS).
/// let config = twinrotor_rig::papers::taskin_fuzzy();
/// let dt = twinrotor_rig::papers::taskin().control.period_s as f32;
/// let mut fuzzy = FuzzyController::new(dt, Taskin, config);
/// let target = Reference { angle: [1.0, 1.0], rate: [0.0; 2] };
/// let Command { u } = fuzzy.step(&target, &Measurement::default());
/// assert_eq!(u, config.axes.map(|axis| axis.limits[1]));
/// assert_eq!(Command::ZERO, Command::default());
/// ```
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
