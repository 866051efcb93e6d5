//! Motor drives: a signed command becomes a PWM duty plus an H-bridge direction level.

use embedded_hal::digital::{self, Error as _, OutputPin, PinState};
use embedded_hal::pwm::{self, Error as _, SetDutyCycle};

use super::Axis;
use crate::Command;
use crate::math::saturate;

/// Both motors of a rig.
///
/// Implemented by [`HBridgePair`] on the firmware, and by the host over the simulated plant or
/// the serial link.
///
/// ```
/// use core::convert::Infallible;
/// use twinrotor_core::Command;
/// use twinrotor_core::antiwindup::Limits;
/// use twinrotor_core::hw::Actuators;
///
/// /// A host's motors: the voltages a simulated plant is driven with, ±12 V.
/// struct Simulated([f32; 2]);
/// impl Actuators for Simulated {
///     type Error = Infallible;
///     fn apply(&mut self, c: &Command) -> Result<(), Infallible> {
///         self.0 = c.u.map(|u| Limits::symmetric(12.0).apply(u));
///         Ok(())
///     }
///     fn stop(&mut self) -> Result<(), Infallible> {
///         self.0 = [0.0; 2];
///         Ok(())
///     }
/// }
/// let mut motors = Simulated([0.0; 2]);
/// motors.apply(&Command { u: [30.0, f32::NAN] })?;
/// assert_eq!(motors.0, [12.0, 0.0]); // clamped to the limits; NaN drives 0
/// # Ok::<(), Infallible>(())
/// ```
pub trait Actuators {
    /// Write error.
    type Error;

    /// Drive both motors with `command` (clamped to the limits; NaN drives 0). Implementations
    /// attempt both motors even if the first fails, and return the first error.
    fn apply(&mut self, command: &Command) -> Result<(), Self::Error>;

    /// Both motors to zero, attempting each even if the other fails; returns the first error.
    /// (Returns a `Result`, rather than nothing, so that a caller can tell that the motors may
    /// not be off and cut their power by other means.)
    fn stop(&mut self) -> Result<(), Self::Error>;
}

/// The command magnitude that maps to full duty, in command units (volts, or 1 for normalised
/// commands): finite and positive by construction.
///
/// ```
/// use twinrotor_core::hw::CommandLimit;
///
/// assert_eq!(CommandLimit::new(12.0).map(CommandLimit::get), Some(12.0)); // a 12 V drive
/// assert_eq!(CommandLimit::NORMALISED.get(), 1.0);
/// for bad in [0.0, -12.0, f32::NAN, f32::INFINITY] {
///     assert_eq!(CommandLimit::new(bad), None);
/// }
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct CommandLimit(f32);

impl CommandLimit {
    /// Normalised commands, `[-1, 1]` (the TRAS).
    pub const NORMALISED: Self = Self(1.0);

    /// `None` unless `limit` is finite and positive. E.g. the real TRMS: 24 V pitch, 15 V yaw.
    pub const fn new(limit: f32) -> Option<Self> {
        if limit.is_finite() && limit > 0.0 {
            Some(Self(limit))
        } else {
            None
        }
    }

    /// The limit, command units.
    pub const fn get(self) -> f32 {
        self.0
    }
}

/// Why a write to one H-bridge failed (the HAL's portable error kinds).
///
/// ```
/// use embedded_hal::digital::PinState;
/// use embedded_hal_mock::eh1::MockError;
/// use embedded_hal_mock::eh1::digital::{Mock as Pin, State, Transaction as PinT};
/// use embedded_hal_mock::eh1::pwm::{Mock as Pwm, Transaction as PwmT};
/// use twinrotor_core::hw::{CommandLimit, HBridge, HBridgeError};
///
/// // The direction pin cannot be written: the duty goes to 0 instead of driving the wrong way.
/// let fail = MockError::Io(std::io::ErrorKind::NotConnected);
/// let pin = Pin::new(&[PinT::set(State::Low).with_error(fail)]);
/// let pwm = Pwm::new(&[PwmT::max_duty_cycle(100), PwmT::set_duty_cycle(0)]);
/// let mut motor = HBridge::new(pwm, pin, CommandLimit::NORMALISED, PinState::High);
/// assert!(matches!(motor.set(-1.0), Err(HBridgeError::Direction(_))));
/// # let (mut pwm, mut pin) = motor.release();
/// # pwm.done();
/// # pin.done();
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum HBridgeError {
    /// Setting the duty cycle failed.
    Pwm(pwm::ErrorKind),
    /// Setting the direction pin failed.
    Direction(digital::ErrorKind),
}

/// One motor behind an H-bridge driven sign-magnitude: a PWM channel sets the magnitude, a
/// direction pin the sign.
///
/// Mapping of a command `u` with limit `L` and maximum duty `M`:
/// - `u` is clamped to `[-L, L]`; NaN becomes 0 (via [`saturate`]).
/// - direction: `forward` level for `u ≥ 0` (including `-0.0` and NaN), the other level for
///   `u < 0`;
/// - duty `= round(|u| · M / L)`, rounded to the nearest step, ties away from zero, so `±L`
///   gives exactly `M` and a command under half a step (`L / 2M`) gives duty 0.
///
/// `M` is read from the PWM once, in [`new`](Self::new): build a new `HBridge` if the timer's
/// period changes. Every [`set`](Self::set) writes the direction pin and then the duty; if the
/// pin write fails the duty is set to 0 instead, so a new duty never drives the wrong way.
///
/// ```
/// use embedded_hal::digital::PinState;
/// use embedded_hal_mock::eh1::digital::Mock as Pin;
/// use embedded_hal_mock::eh1::pwm::{Mock as Pwm, Transaction as PwmT};
/// use twinrotor_core::hw::{CommandLimit, HBridge};
///
/// // A 12 V drive on a timer with 1000 duty steps: 12 mV per step.
/// let pwm = Pwm::new(&[PwmT::max_duty_cycle(1000)]);
/// let motor = HBridge::new(pwm, Pin::new(&[]), CommandLimit::new(12.0).unwrap(), PinState::High);
/// assert_eq!(motor.output_for(-3.0), (PinState::Low, 250)); // a quarter of full duty, reversed
/// assert_eq!(motor.output_for(40.0), (PinState::High, 1000)); // clamped to the limit
/// assert_eq!(motor.output_for(0.005), (PinState::High, 0)); // under half a step
/// # let (mut pwm, mut pin) = motor.release();
/// # pwm.done();
/// # pin.done();
/// ```
#[derive(Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct HBridge<P, D> {
    pwm: P,
    direction: D,
    forward: PinState,
    max_duty: u16,
    limit: f32,
    duty_per_unit: f32,
}

impl<P: SetDutyCycle, D: OutputPin> HBridge<P, D> {
    /// A motor whose positive commands drive the direction pin to `forward`.
    pub fn new(pwm: P, direction: D, limit: CommandLimit, forward: PinState) -> Self {
        let max_duty = pwm.max_duty_cycle();
        Self {
            pwm,
            direction,
            forward,
            max_duty,
            limit: limit.get(),
            duty_per_unit: f32::from(max_duty) / limit.get(),
        }
    }

    /// The direction level and duty that [`set`](Self::set) writes for `command`.
    pub fn output_for(&self, command: f32) -> (PinState, u16) {
        let u = saturate(command, -self.limit, self.limit);
        let (level, magnitude) = if u < 0.0 {
            (!self.forward, -u)
        } else {
            (self.forward, u)
        };
        // `as` saturates; `min` guards against the last rounding step of `L · (M / L)`.
        let duty = ((magnitude * self.duty_per_unit + 0.5) as u16).min(self.max_duty);
        (level, duty)
    }

    /// Drive the motor with `command` (command units, see the type's docs for the mapping).
    pub fn set(&mut self, command: f32) -> Result<(), HBridgeError> {
        let (level, duty) = self.output_for(command);
        if let Err(e) = self.direction.set_state(level) {
            // Best effort: the direction is unknown now, so do not drive.
            let _ = self.pwm.set_duty_cycle(0);
            return Err(HBridgeError::Direction(e.kind()));
        }
        self.pwm
            .set_duty_cycle(duty)
            .map_err(|e| HBridgeError::Pwm(e.kind()))
    }

    /// Duty to 0 (the direction pin is left as it is).
    pub fn stop(&mut self) -> Result<(), HBridgeError> {
        self.pwm
            .set_duty_cycle(0)
            .map_err(|e| HBridgeError::Pwm(e.kind()))
    }

    /// Give the PWM channel and the direction pin back.
    pub fn release(self) -> (P, D) {
        (self.pwm, self.direction)
    }
}

/// The two motors of a rig, in the axis order of [`Command::u`].
///
/// ```
/// use embedded_hal::digital::PinState;
/// use embedded_hal_mock::eh1::digital::{Mock as Pin, State, Transaction as PinT};
/// use embedded_hal_mock::eh1::pwm::{Mock as Pwm, Transaction as PwmT};
/// use twinrotor_core::Command;
/// use twinrotor_core::hw::{Actuators, CommandLimit, HBridge, HBridgePair};
///
/// // The second motor is wired the other way round: its positive commands drive the pin low.
/// let first = HBridge::new(
///     Pwm::new(&[PwmT::max_duty_cycle(100), PwmT::set_duty_cycle(50)]),
///     Pin::new(&[PinT::set(State::High)]), CommandLimit::NORMALISED, PinState::High);
/// let second = HBridge::new(
///     Pwm::new(&[PwmT::max_duty_cycle(100), PwmT::set_duty_cycle(100)]),
///     Pin::new(&[PinT::set(State::Low)]), CommandLimit::NORMALISED, PinState::Low);
/// let mut pair = HBridgePair { first, second };
/// assert_eq!(pair.apply(&Command { u: [0.5, 2.0] }), Ok(())); // half duty; full duty, clamped
/// # for (mut pwm, mut pin) in [pair.first.release()] { pwm.done(); pin.done(); }
/// # for (mut pwm, mut pin) in [pair.second.release()] { pwm.done(); pin.done(); }
/// ```
#[derive(Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct HBridgePair<P0, D0, P1, D1> {
    /// Motor driven by `Command::u[0]`.
    pub first: HBridge<P0, D0>,
    /// Motor driven by `Command::u[1]`.
    pub second: HBridge<P1, D1>,
}

impl<P0, D0, P1, D1> Actuators for HBridgePair<P0, D0, P1, D1>
where
    P0: SetDutyCycle,
    D0: OutputPin,
    P1: SetDutyCycle,
    D1: OutputPin,
{
    /// Which motor failed first, and how.
    type Error = (Axis, HBridgeError);

    fn apply(&mut self, command: &Command) -> Result<(), Self::Error> {
        let [u0, u1] = command.u;
        let first = self.first.set(u0).map_err(|e| (Axis::First, e));
        let second = self.second.set(u1).map_err(|e| (Axis::Second, e));
        first.and(second)
    }

    fn stop(&mut self) -> Result<(), Self::Error> {
        let first = self.first.stop().map_err(|e| (Axis::First, e));
        let second = self.second.stop().map_err(|e| (Axis::Second, e));
        first.and(second)
    }
}

#[cfg(test)]
mod tests {
    use std::io::ErrorKind::NotConnected;

    use embedded_hal_mock::eh1::MockError;
    use embedded_hal_mock::eh1::digital::{
        Mock as PinMock, State as Level, Transaction as PinTransaction,
    };
    use embedded_hal_mock::eh1::pwm::{Mock as PwmMock, Transaction as PwmTransaction};

    use super::*;

    extern crate std;

    const MAX: u16 = 1000;

    fn bridge(limit: f32) -> HBridge<PwmMock, PinMock> {
        let pwm = PwmMock::new(&[PwmTransaction::max_duty_cycle(MAX)]);
        let pin = PinMock::new(&[]);
        HBridge::new(pwm, pin, CommandLimit::new(limit).unwrap(), PinState::High)
    }

    fn done(bridge: HBridge<PwmMock, PinMock>) {
        let (mut pwm, mut pin) = bridge.release();
        pwm.done();
        pin.done();
    }

    #[test]
    fn command_limit_must_be_finite_and_positive() {
        for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            assert!(CommandLimit::new(bad).is_none(), "{bad}");
        }
        assert_eq!(CommandLimit::new(24.0).map(CommandLimit::get), Some(24.0));
    }

    #[test]
    fn duty_and_direction_mapping() {
        let b = bridge(24.0); // 24 V → 1000 steps: 0.024 V per step
        let forward = PinState::High;
        let reverse = PinState::Low;
        assert_eq!(b.output_for(24.0), (forward, MAX));
        assert_eq!(b.output_for(-24.0), (reverse, MAX));
        assert_eq!(b.output_for(12.0), (forward, 500));
        assert_eq!(b.output_for(-6.0), (reverse, 250));
        // Clamped beyond the limit, both signs.
        assert_eq!(b.output_for(1e9), (forward, MAX));
        assert_eq!(b.output_for(-30.0), (reverse, MAX));
        assert_eq!(b.output_for(f32::INFINITY), (forward, MAX));
        assert_eq!(b.output_for(f32::NEG_INFINITY), (reverse, MAX));
        // NaN and zeros: no drive.
        assert_eq!(b.output_for(f32::NAN), (forward, 0));
        assert_eq!(b.output_for(0.0), (forward, 0));
        assert_eq!(b.output_for(-0.0), (forward, 0));
        // Rounding to the nearest step: 0.3 and 0.7 of a step.
        assert_eq!(b.output_for(0.3 * 0.024), (forward, 0));
        assert_eq!(b.output_for(-0.7 * 0.024), (reverse, 1));
        assert_eq!(b.output_for(10.3 * 0.024), (forward, 10));
        done(b);
    }

    #[test]
    fn full_scale_never_exceeds_max_duty() {
        // Awkward limits and the full 16-bit duty range: ±L must give exactly M.
        for limit in [0.1f32, 1.0, 3.3, 15.0, 24.0, 1e-3, 7.77e5] {
            let pwm = PwmMock::new(&[PwmTransaction::max_duty_cycle(u16::MAX)]);
            let b = HBridge::new(
                pwm,
                PinMock::new(&[]),
                CommandLimit::new(limit).unwrap(),
                PinState::Low,
            );
            assert_eq!(b.output_for(limit).1, u16::MAX, "{limit}");
            assert_eq!(b.output_for(-limit).1, u16::MAX, "{limit}");
            assert_eq!(b.output_for(limit * 0.5).1, 32_768, "{limit}"); // 32767.5 rounds up
            let (mut pwm, mut pin) = b.release();
            pwm.done();
            pin.done();
        }
    }

    #[test]
    fn set_writes_direction_then_duty() {
        let pwm = PwmMock::new(&[
            PwmTransaction::max_duty_cycle(MAX),
            PwmTransaction::set_duty_cycle(500),
            PwmTransaction::set_duty_cycle(250),
            PwmTransaction::set_duty_cycle(0),
            PwmTransaction::set_duty_cycle(0),
        ]);
        let pin = PinMock::new(&[
            PinTransaction::set(Level::High),
            PinTransaction::set(Level::Low),
            PinTransaction::set(Level::High),
        ]);
        let limit = CommandLimit::NORMALISED;
        let mut b = HBridge::new(pwm, pin, limit, PinState::High);
        b.set(0.5).unwrap();
        b.set(-0.25).unwrap();
        b.set(f32::NAN).unwrap();
        b.stop().unwrap();
        done(b);
    }

    #[test]
    fn failed_direction_write_zeroes_the_duty() {
        let err = MockError::Io(NotConnected);
        let pwm = PwmMock::new(&[
            PwmTransaction::max_duty_cycle(MAX),
            PwmTransaction::set_duty_cycle(0),
        ]);
        let pin = PinMock::new(&[PinTransaction::set(Level::Low).with_error(err)]);
        let mut b = HBridge::new(pwm, pin, CommandLimit::NORMALISED, PinState::High);
        assert!(matches!(b.set(-1.0), Err(HBridgeError::Direction(_))));
        done(b);
    }

    #[test]
    fn pair_attempts_both_motors_and_reports_the_first_failure() {
        let err = MockError::Io(NotConnected);
        let pwm0 = PwmMock::new(&[
            PwmTransaction::max_duty_cycle(MAX),
            PwmTransaction::set_duty_cycle(1000).with_error(err.clone()),
            PwmTransaction::set_duty_cycle(0).with_error(err.clone()),
        ]);
        let pwm1 = PwmMock::new(&[
            PwmTransaction::max_duty_cycle(MAX),
            PwmTransaction::set_duty_cycle(100),
            PwmTransaction::set_duty_cycle(0),
        ]);
        let pin0 = PinMock::new(&[PinTransaction::set(Level::High)]);
        let pin1 = PinMock::new(&[PinTransaction::set(Level::Low)]);
        // Second motor wired the other way round: positive commands drive the pin low.
        let mut pair = HBridgePair {
            first: HBridge::new(pwm0, pin0, CommandLimit::new(24.0).unwrap(), PinState::High),
            second: HBridge::new(pwm1, pin1, CommandLimit::new(15.0).unwrap(), PinState::Low),
        };
        let command = Command { u: [30.0, 1.5] };
        let error = (Axis::First, HBridgeError::Pwm(pwm::ErrorKind::Other));
        assert_eq!(pair.apply(&command), Err(error));
        assert_eq!(pair.stop(), Err(error));
        done(pair.first);
        done(pair.second);
    }
}
