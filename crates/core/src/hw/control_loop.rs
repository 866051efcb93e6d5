//! One control tick: sensor → checks → controller → actuators, with a latched fault path.
//!
//! # Clearing a fault
//!
//! A fault latches: from the tick it is detected on, every tick stops the motors and the
//! controller is not stepped, whatever the data, until [`ControlLoop::clear_fault`] is called.
//! Clearing is an explicit act of the caller (an operator command, an arming sequence); the
//! loop never clears a fault by itself. `clear_fault` returns the loop to its just-constructed
//! state: no fault, controller reset, jump check re-armed. Nothing is trusted after it: the
//! first tick checks the reading and the reference against the [`Plausibility`] ranges like
//! every other tick (only the jump check has no previous reading to compare with yet), so a
//! cause that persists latches again on that first tick. A caller that arms the rig should
//! therefore clear, tick once with the motors' power still cut (or with a zero reference it can
//! accept), and only enable the power if that tick reported no fault.

use super::{Actuators, AngleSensor, Axis};
use crate::{Command, Controller, Inputs, Measurement, Plausibility, Reference, Rejection};

/// Why the loop stopped driving the motors, with what tripped it. The first fault latches
/// (see [`ControlLoop`]).
///
/// ```
/// use twinrotor_core::hw::{Actuators, AngleSensor, Axis, ControlLoop, Fault};
/// use twinrotor_core::{Command, Measurement, Reference, lqr::LqrPid};
///
/// # struct Fixed(Measurement);
/// # impl AngleSensor for Fixed {
/// #     type Error = ();
/// #     fn read(&mut self) -> Result<Measurement, ()> { Ok(self.0) }
/// # }
/// # struct Off;
/// # impl Actuators for Off {
/// #     type Error = ();
/// #     fn apply(&mut self, _: &Command) -> Result<(), ()> { Ok(()) }
/// #     fn stop(&mut self) -> Result<(), ()> { Ok(()) }
/// # }
/// # let (rig, config) = (twinrotor_rig::papers::taskin(), twinrotor_rig::papers::taskin_lqr());
/// # let lqr = LqrPid::new(rig.control.period_s as f32, config)?;
/// let mut lp = ControlLoop::new(Fixed(Measurement::default()), lqr, Off, rig.plausibility(), [0.1; 2]);
/// lp.tick(&Reference::default());
/// lp.sensor_mut().0.angle[1] = 0.5; // 0.5 rad of yaw in one tick, 0.1 rad allowed
/// let fault = lp.tick(&Reference::default()).fault;
/// assert_eq!(fault, Some(Fault::AngleJump { axis: Axis::Second, from: 0.0, to: 0.5 }));
/// assert_eq!(fault.map(|f| f.as_str()), Some("angle jump"));
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Fault {
    /// The sensor returned an error.
    Sensor,
    /// A measured angle or rate was NaN, infinite, or outside the loop's [`Plausibility`]
    /// (`quantity` is [`Angle`](crate::Quantity::Angle) or [`Rate`](crate::Quantity::Rate)).
    Measurement(Rejection),
    /// An angle changed by more than the configured limit since the previous plausible reading
    /// (encoder glitch, counter reset, lost counts, wrapped angle, a stuck reading).
    AngleJump {
        /// Which axis.
        axis: Axis,
        /// The previous plausible reading, rad.
        from: f32,
        /// This reading, rad.
        to: f32,
    },
    /// A reference angle or rate was NaN, infinite, or outside the loop's [`Plausibility`]
    /// (`quantity` is [`ReferenceAngle`](crate::Quantity::ReferenceAngle) or
    /// [`ReferenceRate`](crate::Quantity::ReferenceRate)).
    Reference(Rejection),
    /// The controller produced a NaN or infinite command.
    NonFiniteCommand {
        /// Which motor.
        axis: Axis,
        /// The command, as computed.
        value: f32,
    },
    /// The actuators returned an error while applying a command.
    Actuator,
}

impl Fault {
    /// A short name for reports: `"sensor"`, `"measurement"`, `"angle jump"`, `"reference"`,
    /// `"non-finite command"`, `"actuator"`.
    pub const fn as_str(&self) -> &'static str {
        match self {
            Self::Sensor => "sensor",
            Self::Measurement(_) => "measurement",
            Self::AngleJump { .. } => "angle jump",
            Self::Reference(_) => "reference",
            Self::NonFiniteCommand { .. } => "non-finite command",
            Self::Actuator => "actuator",
        }
    }
}

const AXES: [Axis; 2] = [Axis::First, Axis::Second];

/// What one [`ControlLoop::tick`] did.
///
/// ```
/// use twinrotor_core::hw::{Actuators, AngleSensor, ControlLoop, Fault};
/// use twinrotor_core::{Command, Measurement, Reference, lqr::LqrPid};
///
/// # struct Fixed(Measurement);
/// # impl AngleSensor for Fixed {
/// #     type Error = ();
/// #     fn read(&mut self) -> Result<Measurement, ()> { Ok(self.0) }
/// # }
/// /// A drive that refuses every command but can still be stopped.
/// struct Refusing;
/// impl Actuators for Refusing {
///     type Error = ();
///     fn apply(&mut self, _: &Command) -> Result<(), ()> { Err(()) }
///     fn stop(&mut self) -> Result<(), ()> { Ok(()) }
/// }
/// # let (rig, config) = (twinrotor_rig::papers::taskin(), twinrotor_rig::papers::taskin_lqr());
/// # let lqr = LqrPid::new(rig.control.period_s as f32, config)?;
/// let mut lp = ControlLoop::new(Fixed(Measurement::default()), lqr, Refusing, rig.plausibility(), [0.1; 2]);
/// let report = lp.tick(&Reference::default());
/// // Stopped in the same tick, and the stop was confirmed.
/// assert_eq!((report.fault, report.command, report.actuated), (Some(Fault::Actuator), Command::ZERO, true));
/// assert_eq!(report.measurement, Some(Measurement::default()));
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct TickReport {
    /// The sensor reading of this tick, as read (also if it was rejected); `None` if the read
    /// failed.
    pub measurement: Option<Measurement>,
    /// The command sent to the actuators: the controller's output, or [`Command::ZERO`] (sent as
    /// [`Actuators::stop`]) while a fault is latched.
    pub command: Command,
    /// The latched fault, if any: the first one since construction or the last
    /// [`ControlLoop::clear_fault`].
    pub fault: Option<Fault>,
    /// The actuators accepted `command`. `false` while faulted means the motors could not be
    /// confirmed off: cut their power by other means (enable pin, relay).
    pub actuated: bool,
}

/// Sensor, controller and actuators run for one tick at a time.
///
/// Each [`tick`](Self::tick) (call it once per controller period), the first one after
/// construction or [`clear_fault`](Self::clear_fault) included:
/// 1. reads the sensor — always, also while faulted, so that wrapping encoder counters stay
///    tracked;
/// 2. rejects the reading on a sensor error, an angle or rate outside the [`Plausibility`]
///    (NaN and ±∞ included), or an angle jump: the change of any angle since the previous
///    plausible reading larger than its `max_angle_step` (rad per tick; the previous reading
///    counts even if ticks in between failed);
/// 3. rejects a reference outside the [`Plausibility`], steps the controller, and rejects a
///    non-finite command;
/// 4. applies the command.
///
/// On any rejection or actuator error the fault latches. Bad sensor data and bad references are
/// caught before the controller is stepped, so its state stays exactly as before them (a
/// non-finite command or an actuator error is by nature detected after the step). While
/// latched, the controller is not stepped and every tick calls [`Actuators::stop`]: both motors
/// to zero, the one command that is safe without a trusted measurement, re-sent each tick in
/// case an earlier write was lost. Without power both rigs come to rest by gravity and
/// friction (the TRMS beam falls to its rest angle: that is the accepted cost). An actuator
/// error while applying a command is a fault like the others (stop is called in the same tick);
/// if `stop` itself fails, the report says so (`actuated == false`).
///
/// [`clear_fault`](Self::clear_fault) returns the loop to its just-constructed state: fault
/// cleared, controller reset, the jump check re-armed (see the module docs, "Clearing a
/// fault"). It does not re-zero encoders: if a jump came from a glitched counter, re-zero
/// the sensor first via [`sensor_mut`](Self::sensor_mut).
///
/// ```
/// use twinrotor_core::hw::{Actuators, AngleSensor, ControlLoop, Fault};
/// use twinrotor_core::lqr::{LqrPid, LqrPidConfig};
/// use twinrotor_core::{Command, Implausible, Measurement, Plausibility, Quantity, Reference};
///
/// /// A sensor that reads whatever the test puts in it.
/// struct Fixed(Measurement);
/// impl AngleSensor for Fixed {
///     type Error = ();
///     fn read(&mut self) -> Result<Measurement, ()> { Ok(self.0) }
/// }
/// /// Motors that remember the last command (`None` = stopped).
/// struct Motors(Option<Command>);
/// impl Actuators for Motors {
///     type Error = ();
///     fn apply(&mut self, c: &Command) -> Result<(), ()> { self.0 = Some(*c); Ok(()) }
///     fn stop(&mut self) -> Result<(), ()> { self.0 = None; Ok(()) }
/// }
///
/// let dt = twinrotor_rig::papers::taskin().control.period_s as f32;
/// let controller = LqrPid::new(dt, twinrotor_rig::papers::taskin_lqr())?;
/// let mut lp = ControlLoop::new(
///     Fixed(Measurement::default()),
///     controller,
///     Motors(None),
///     twinrotor_rig::papers::taskin().plausibility(),
///     [0.1, 0.1], // rad per 1 ms tick: 100 rad/s
/// );
/// let hold = Reference::default();
/// assert_eq!(lp.tick(&hold).fault, None);
///
/// // A yaw encoder reading 1e30 rad: the fault latches and the motors stop.
/// lp.sensor_mut().0.angle[1] = 1e30;
/// let report = lp.tick(&hold);
/// let Some(Fault::Measurement(r)) = report.fault else { panic!("{report:?}") };
/// assert_eq!((r.quantity, r.axis, r.kind), (Quantity::Angle, 1, Implausible::OutOfRange));
/// assert_eq!(report.command, Command::ZERO);
///
/// // Good data again: still latched until cleared.
/// lp.sensor_mut().0.angle[1] = 0.0;
/// assert!(lp.tick(&hold).fault.is_some());
/// lp.clear_fault();
/// assert_eq!(lp.tick(&hold).fault, None);
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
///
/// Cost per tick is bounded and data-independent: one read, a fixed number of checks, at most
/// one controller step and one apply or stop (plus a stop in the tick an actuator fails).
#[derive(Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ControlLoop<S, C, A> {
    sensor: S,
    controller: C,
    actuators: A,
    plausibility: Plausibility,
    max_angle_step: [f32; 2],
    last_angle: Option<[f32; 2]>,
    fault: Option<Fault>,
}

impl<S: AngleSensor, C: Controller, A: Actuators> ControlLoop<S, C, A> {
    /// A loop that accepts readings and references within `plausibility` (the rig's ranges,
    /// a rig file's `[plausibility]`) and angle changes up to `max_angle_step` (rad per tick, per
    /// axis): choose it above the fastest physical motion per period (e.g. 2 × max rate ×
    /// period) and below an encoder glitch. An infinite limit disables the jump check for that
    /// axis; a NaN or negative one trips it on every tick after the first.
    pub fn new(
        sensor: S,
        controller: C,
        actuators: A,
        plausibility: Plausibility,
        max_angle_step: [f32; 2],
    ) -> Self {
        Self {
            sensor,
            controller,
            actuators,
            plausibility,
            max_angle_step,
            last_angle: None,
            fault: None,
        }
    }

    /// One control tick; see the type's documentation.
    pub fn tick(&mut self, reference: &Reference) -> TickReport {
        let reading = self.sensor.read();
        let measurement = reading.as_ref().ok().copied();
        let checked = match reading {
            Ok(m) => self.check(m),
            Err(_) => Err(Fault::Sensor),
        };
        if self.fault.is_none() {
            match checked.and_then(|m| self.control(reference, &m)) {
                Ok(command) => match self.actuators.apply(&command) {
                    Ok(()) => {
                        return TickReport {
                            measurement,
                            command,
                            fault: None,
                            actuated: true,
                        };
                    }
                    Err(_) => self.fault = Some(Fault::Actuator),
                },
                Err(fault) => self.fault = Some(fault),
            }
        }
        let actuated = self.actuators.stop().is_ok();
        TickReport {
            measurement,
            command: Command::ZERO,
            fault: self.fault,
            actuated,
        }
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<Fault> {
        self.fault
    }

    /// Clear the fault, reset the controller and re-arm the jump check (also when no fault is
    /// latched). If the cause persists, the next tick latches it again.
    pub fn clear_fault(&mut self) {
        self.fault = None;
        self.last_angle = None;
        self.controller.reset();
    }

    /// The controller (read-only: its state belongs to the loop).
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// The controller, to change its settings between ticks (e.g. the runtime's parameter
    /// table); a change must keep its state consistent (bumpless), the loop does not check.
    pub fn controller_mut(&mut self) -> &mut C {
        &mut self.controller
    }

    /// The sensor, e.g. to re-zero encoders while faulted. Reading it outside
    /// [`tick`](Self::tick) disturbs the once-per-period cadence rate estimates rely on.
    pub fn sensor_mut(&mut self) -> &mut S {
        &mut self.sensor
    }

    /// The actuators, e.g. to cut them at once from outside a tick (a failsafe); the next tick
    /// applies or stops as usual.
    pub fn actuators_mut(&mut self) -> &mut A {
        &mut self.actuators
    }

    /// Take the loop apart.
    pub fn into_parts(self) -> (S, C, A) {
        (self.sensor, self.controller, self.actuators)
    }

    /// Plausibility checks on a reading; remembers a plausible angle for the next jump check.
    fn check(&mut self, m: Measurement) -> Result<Measurement, Fault> {
        // The measurement only: the reference is checked after it, in `control`.
        let measured = Inputs {
            reference_angle: false,
            reference_rate: false,
            ..Inputs::ALL
        };
        self.plausibility
            .check_inputs(&Reference::default(), &m, measured)
            .map_err(Fault::Measurement)?;
        if let Some(previous) = self.last_angle.replace(m.angle) {
            for ((axis, (to, from)), limit) in AXES
                .into_iter()
                .zip(m.angle.into_iter().zip(previous))
                .zip(self.max_angle_step)
            {
                // `false` for a NaN limit, so NaN trips the check.
                let plausible = (to - from).abs() <= limit;
                if !plausible {
                    return Err(Fault::AngleJump { axis, from, to });
                }
            }
        }
        Ok(m)
    }

    /// Step the controller on a checked measurement; the step is skipped for a bad reference.
    fn control(&mut self, reference: &Reference, m: &Measurement) -> Result<Command, Fault> {
        let reference_only = Inputs {
            angle: false,
            rate: false,
            ..Inputs::ALL
        };
        self.plausibility
            .check_inputs(reference, m, reference_only)
            .map_err(Fault::Reference)?;
        let command = self.controller.step(reference, m);
        for (axis, value) in AXES.into_iter().zip(command.u) {
            if !value.is_finite() {
                return Err(Fault::NonFiniteCommand { axis, value });
            }
        }
        Ok(command)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;

    use core::cell::{Cell, RefCell};
    use std::vec::Vec;

    use super::*;
    use crate::{Implausible, Quantity};

    /// Integrates the tracking error and counts its steps, so a step with bad data or a missed
    /// reset shows in its state. Emits NaN on demand.
    #[derive(Clone, Debug, Default, PartialEq)]
    struct Integrator {
        steps: u32,
        resets: u32,
        integral: [f32; 2],
        emit_nan: bool,
    }

    impl Controller for Integrator {
        fn step(&mut self, reference: &Reference, m: &Measurement) -> Command {
            self.steps += 1;
            for ((i, r), y) in self.integral.iter_mut().zip(reference.angle).zip(m.angle) {
                *i += r - y;
            }
            let u = if self.emit_nan {
                [f32::NAN, 0.0]
            } else {
                self.integral
            };
            Command { u }
        }
        fn reset(&mut self) {
            self.resets += 1;
            self.steps = 0;
            self.integral = [0.0; 2];
        }
        fn period(&self) -> f32 {
            0.001
        }
    }

    /// Returns `next` on every read and counts the reads.
    struct ScriptedSensor {
        next: Result<Measurement, ()>,
        reads: u32,
    }

    impl AngleSensor for ScriptedSensor {
        type Error = ();
        fn read(&mut self) -> Result<Measurement, ()> {
            self.reads += 1;
            self.next
        }
    }

    /// Records what reached the motors.
    #[derive(Default)]
    struct Motors {
        log: RefCell<Vec<Option<Command>>>, // Some(applied) or None (stop)
        fail_apply: Cell<bool>,
        fail_stop: Cell<bool>,
    }

    impl Actuators for &Motors {
        type Error = ();
        fn apply(&mut self, command: &Command) -> Result<(), ()> {
            self.log.borrow_mut().push(Some(*command));
            if self.fail_apply.get() {
                Err(())
            } else {
                Ok(())
            }
        }
        fn stop(&mut self) -> Result<(), ()> {
            self.log.borrow_mut().push(None);
            if self.fail_stop.get() {
                Err(())
            } else {
                Ok(())
            }
        }
    }

    impl Motors {
        fn take(&self) -> Vec<Option<Command>> {
            self.log.take()
        }
    }

    const STEP_LIMIT: [f32; 2] = [0.1, 0.2];
    /// Angles within ±2 rad, rates within ±10 rad/s.
    const RANGES: Plausibility = Plausibility::symmetric([2.0; 2], [10.0; 2]);

    /// Equal, NaN values included (a fault may carry the NaN that tripped it).
    fn same(a: Option<Fault>, b: Option<Fault>) -> bool {
        // The text only when `==` fails (a NaN inside), to keep the fuzz property cheap.
        a == b || std::format!("{a:?}") == std::format!("{b:?}")
    }

    fn rejected(quantity: Quantity, axis: u8, value: f32, kind: Implausible) -> Rejection {
        Rejection {
            quantity,
            axis,
            value,
            kind,
        }
    }

    fn at(angle: [f32; 2]) -> Measurement {
        Measurement {
            angle,
            rate: [0.0; 2],
        }
    }

    fn reference(angle: [f32; 2]) -> Reference {
        Reference {
            angle,
            rate: [0.0; 2],
        }
    }

    fn new_loop(motors: &Motors) -> ControlLoop<ScriptedSensor, Integrator, &Motors> {
        let sensor = ScriptedSensor {
            next: Ok(at([0.0; 2])),
            reads: 0,
        };
        ControlLoop::new(sensor, Integrator::default(), motors, RANGES, STEP_LIMIT)
    }

    /// Two good ticks, so the controller has non-trivial state.
    fn run_two_good_ticks(lp: &mut ControlLoop<ScriptedSensor, Integrator, &Motors>) {
        let r = reference([1.0, -1.0]);
        lp.sensor_mut().next = Ok(at([0.25, 0.5]));
        let first = lp.tick(&r);
        assert_eq!(first.fault, None);
        assert!(first.actuated);
        assert_eq!(first.command.u, [0.75, -1.5]);
        assert_eq!(first.measurement, Some(at([0.25, 0.5])));
        lp.sensor_mut().next = Ok(at([0.3, 0.6]));
        assert_eq!(lp.tick(&r).command.u, [0.75 + 0.7, -1.5 - 1.6]);
    }

    /// The fault latches with motors stopped, the controller is not touched, and the sensor is
    /// still read, until `clear_fault`; then control resumes from a reset controller.
    fn assert_latched_then_recovers(
        lp: &mut ControlLoop<ScriptedSensor, Integrator, &Motors>,
        motors: &Motors,
        expected: Fault,
        before: &Integrator,
    ) {
        let r = reference([1.0, -1.0]);
        lp.sensor_mut().next = Ok(at([0.3, 0.6])); // good data again: still latched
        let reads = lp.sensor_mut().reads;
        for _ in 0..3 {
            let report = lp.tick(&r);
            assert!(same(report.fault, Some(expected)), "{report:?}");
            assert_eq!(report.command, Command::ZERO);
            assert!(report.actuated);
        }
        assert_eq!(
            lp.sensor_mut().reads,
            reads + 3,
            "sensor read while faulted"
        );
        assert_eq!(
            lp.controller(),
            before,
            "controller untouched while faulted"
        );
        assert_eq!(motors.take(), [None, None, None]);

        lp.clear_fault();
        assert_eq!(lp.fault(), None);
        assert_eq!(lp.controller().resets, before.resets + 1);
        let report = lp.tick(&r);
        assert_eq!(report.fault, None);
        assert_eq!(
            report.command.u,
            [0.7, -1.6],
            "integrator restarted from zero"
        );
        assert_eq!(motors.take(), [Some(report.command)]);
    }

    /// Runs good ticks, injects `bad` sensor data, checks the fault path and the recovery.
    fn check_bad_reading(bad: Result<Measurement, ()>, expected: Fault) {
        let motors = Motors::default();
        let mut lp = new_loop(&motors);
        run_two_good_ticks(&mut lp);
        motors.take();
        let before = lp.controller().clone();

        lp.sensor_mut().next = bad;
        let report = lp.tick(&reference([1.0, -1.0]));
        assert!(same(report.fault, Some(expected)), "{report:?}");
        assert_eq!(report.command, Command::ZERO);
        assert_eq!(report.measurement.is_some(), bad.is_ok());
        assert_eq!(
            lp.controller(),
            &before,
            "controller not stepped with bad data"
        );
        assert_eq!(motors.take(), [None], "motors stopped, nothing applied");

        assert_latched_then_recovers(&mut lp, &motors, expected, &before);
    }

    #[test]
    fn sensor_error_faults() {
        check_bad_reading(Err(()), Fault::Sensor);
    }

    #[test]
    fn non_finite_measurement_faults() {
        use Implausible::NonFinite;
        check_bad_reading(
            Ok(at([f32::NAN, 0.6])),
            Fault::Measurement(rejected(Quantity::Angle, 0, f32::NAN, NonFinite)),
        );
        check_bad_reading(
            Ok(at([0.3, f32::INFINITY])),
            Fault::Measurement(rejected(Quantity::Angle, 1, f32::INFINITY, NonFinite)),
        );
        let bad_rate = Measurement {
            angle: [0.3, 0.6],
            rate: [0.0, f32::NEG_INFINITY],
        };
        check_bad_reading(
            Ok(bad_rate),
            Fault::Measurement(rejected(Quantity::Rate, 1, f32::NEG_INFINITY, NonFinite)),
        );
    }

    #[test]
    fn implausible_measurement_faults() {
        use Implausible::OutOfRange;
        check_bad_reading(
            Ok(at([0.3, 1e30])),
            Fault::Measurement(rejected(Quantity::Angle, 1, 1e30, OutOfRange)),
        );
        let fast = Measurement {
            angle: [0.3, 0.6],
            rate: [-10.5, 0.0],
        };
        check_bad_reading(
            Ok(fast),
            Fault::Measurement(rejected(Quantity::Rate, 0, -10.5, OutOfRange)),
        );
    }

    #[test]
    fn the_first_tick_is_checked_too() {
        // A sensor stuck at 1e30 from the start: the very first tick faults, and so does the
        // first tick after every clear.
        let motors = Motors::default();
        let mut lp = new_loop(&motors);
        lp.sensor_mut().next = Ok(at([1e30, 0.0]));
        let expected =
            Fault::Measurement(rejected(Quantity::Angle, 0, 1e30, Implausible::OutOfRange));
        for _ in 0..3 {
            let report = lp.tick(&reference([0.0; 2]));
            assert_eq!(report.fault, Some(expected));
            assert_eq!(report.command, Command::ZERO);
            assert_eq!(lp.controller().steps, 0, "never stepped");
            lp.clear_fault();
        }
        assert_eq!(motors.take(), [None, None, None]);
    }

    #[test]
    fn angle_jump_faults() {
        // Previous reading [0.3, 0.6]; limits [0.1, 0.2] rad per tick.
        check_bad_reading(
            Ok(at([0.41, 0.6])),
            Fault::AngleJump {
                axis: Axis::First,
                from: 0.3,
                to: 0.41,
            },
        );
        check_bad_reading(
            Ok(at([0.3, 0.35])),
            Fault::AngleJump {
                axis: Axis::Second,
                from: 0.6,
                to: 0.35,
            },
        );
        // A reading stuck at (almost) 0 while the beam is at 0.3 rad: plausible on its own,
        // caught as a jump.
        check_bad_reading(
            Ok(at([1e-40, 0.6])),
            Fault::AngleJump {
                axis: Axis::First,
                from: 0.3,
                to: 1e-40,
            },
        );
    }

    #[test]
    fn steps_within_the_limit_pass() {
        let motors = Motors::default();
        let mut lp = new_loop(&motors);
        run_two_good_ticks(&mut lp);
        // 0.09 and −0.19 rad from [0.3, 0.6]: inside [0.1, 0.2].
        lp.sensor_mut().next = Ok(at([0.39, 0.41]));
        assert_eq!(lp.tick(&reference([0.0; 2])).fault, None);
    }

    #[test]
    fn nan_jump_limit_fails_safe() {
        let motors = Motors::default();
        let sensor = ScriptedSensor {
            next: Ok(at([0.0; 2])),
            reads: 0,
        };
        let mut lp = ControlLoop::new(
            sensor,
            Integrator::default(),
            &motors,
            RANGES,
            [0.1, f32::NAN],
        );
        assert_eq!(
            lp.tick(&reference([0.0; 2])).fault,
            None,
            "nothing to compare yet"
        );
        let second = lp.tick(&reference([0.0; 2]));
        assert_eq!(
            second.fault,
            Some(Fault::AngleJump {
                axis: Axis::Second,
                from: 0.0,
                to: 0.0
            })
        );
    }

    #[test]
    fn non_finite_reference_faults_without_stepping() {
        let motors = Motors::default();
        let mut lp = new_loop(&motors);
        run_two_good_ticks(&mut lp);
        motors.take();
        let before = lp.controller().clone();
        let bad = Reference {
            angle: [1.0, -1.0],
            rate: [f32::NAN, 0.0],
        };
        let report = lp.tick(&bad);
        let expected = Fault::Reference(rejected(
            Quantity::ReferenceRate,
            0,
            f32::NAN,
            Implausible::NonFinite,
        ));
        assert!(same(report.fault, Some(expected)), "{report:?}");
        assert_eq!(lp.controller(), &before);
        assert_eq!(motors.take(), [None]);
        assert_latched_then_recovers(&mut lp, &motors, expected, &before);
    }

    #[test]
    fn implausible_reference_faults_without_stepping() {
        let motors = Motors::default();
        let mut lp = new_loop(&motors);
        run_two_good_ticks(&mut lp);
        motors.take();
        let before = lp.controller().clone();
        let report = lp.tick(&reference([1.0, -3.0]));
        let expected = Fault::Reference(rejected(
            Quantity::ReferenceAngle,
            1,
            -3.0,
            Implausible::OutOfRange,
        ));
        assert_eq!(report.fault, Some(expected));
        assert_eq!(lp.controller(), &before);
        assert_eq!(motors.take(), [None]);
        assert_latched_then_recovers(&mut lp, &motors, expected, &before);
    }

    #[test]
    fn non_finite_command_faults_and_never_reaches_the_motors() {
        let motors = Motors::default();
        let mut lp = ControlLoop::new(
            ScriptedSensor {
                next: Ok(at([0.0; 2])),
                reads: 0,
            },
            Integrator {
                emit_nan: true,
                ..Integrator::default()
            },
            &motors,
            RANGES,
            STEP_LIMIT,
        );
        let report = lp.tick(&reference([1.0, 1.0]));
        assert!(
            matches!(
                report.fault,
                Some(Fault::NonFiniteCommand {
                    axis: Axis::First,
                    value
                }) if value.is_nan()
            ),
            "{report:?}"
        );
        assert_eq!(report.command, Command::ZERO);
        assert_eq!(motors.take(), [None]);
        assert_eq!(lp.controller().steps, 1);
        lp.tick(&reference([1.0, 1.0]));
        assert_eq!(lp.controller().steps, 1, "not stepped while latched");
        lp.clear_fault();
        assert_eq!(lp.controller().steps, 0, "clear_fault reset the controller");
    }

    #[test]
    fn actuator_error_faults_and_stops() {
        let motors = Motors::default();
        let mut lp = new_loop(&motors);
        run_two_good_ticks(&mut lp);
        motors.take();
        motors.fail_apply.set(true);
        lp.sensor_mut().next = Ok(at([0.3, 0.6]));
        let report = lp.tick(&reference([1.0, -1.0]));
        assert_eq!(report.fault, Some(Fault::Actuator));
        assert_eq!(report.command, Command::ZERO);
        assert!(report.actuated, "stop succeeded");
        let log = motors.take();
        assert!(
            matches!(log.as_slice(), [Some(_), None]),
            "{log:?}: stop right after"
        );
        // The controller did step on this (good) tick: the actuator failed afterwards.
        let before = lp.controller().clone();
        assert_eq!(before.steps, 3);

        motors.fail_stop.set(true);
        let report = lp.tick(&reference([1.0, -1.0]));
        assert!(!report.actuated, "motors could not be confirmed off");
        assert_eq!(motors.take(), [None]);

        motors.fail_apply.set(false);
        motors.fail_stop.set(false);
        assert_latched_then_recovers(&mut lp, &motors, Fault::Actuator, &before);
    }

    #[test]
    fn first_fault_is_kept() {
        let motors = Motors::default();
        let mut lp = new_loop(&motors);
        lp.sensor_mut().next = Err(());
        lp.tick(&reference([0.0; 2]));
        lp.sensor_mut().next = Ok(at([f32::NAN; 2]));
        assert_eq!(lp.tick(&reference([0.0; 2])).fault, Some(Fault::Sensor));
    }

    #[test]
    fn clear_fault_rearms_the_jump_check() {
        let motors = Motors::default();
        let mut lp = new_loop(&motors);
        run_two_good_ticks(&mut lp);
        lp.sensor_mut().next = Ok(at([1.5, 0.6])); // e.g. an encoder that was re-zeroed
        assert_eq!(
            lp.tick(&reference([0.0; 2])).fault,
            Some(Fault::AngleJump {
                axis: Axis::First,
                from: 0.3,
                to: 1.5
            })
        );
        lp.clear_fault();
        assert_eq!(lp.tick(&reference([0.0; 2])).fault, None);
    }

    /// End to end with the real encoder and H-bridge types: a counter glitch (the timer
    /// reset to 0 by a brown-out) trips the checks, and the motors go to zero duty.
    #[test]
    fn encoder_glitch_stops_the_h_bridges() {
        use core::num::NonZeroU32;
        use embedded_hal::digital::PinState;
        use embedded_hal_mock::eh1::digital::{
            Mock as PinMock, State as Level, Transaction as PinTransaction,
        };
        use embedded_hal_mock::eh1::pwm::{Mock as PwmMock, Transaction as PwmTransaction};

        use crate::hw::{
            CommandLimit, EncoderAngle, EncoderConfig, EncoderPair, HBridge, HBridgePair,
            QuadratureCounter, RateFilter,
        };

        struct Register<'a>(&'a Cell<u16>);
        impl QuadratureCounter for Register<'_> {
            type Error = core::convert::Infallible;
            fn count(&mut self) -> Result<u16, Self::Error> {
                Ok(self.0.get())
            }
        }

        let (pitch, yaw) = (Cell::new(30_000), Cell::new(0xFFFF));
        let cpr = NonZeroU32::new(4096).unwrap();
        let sensor = EncoderPair::new(
            EncoderAngle::new(Register(&pitch), EncoderConfig::new(cpr)),
            EncoderAngle::new(Register(&yaw), EncoderConfig::new(cpr)),
            RateFilter::new(0.001, 0.02).unwrap(),
        );
        // Integrator output [1 − 0, 1 − 0] = 1 V on a 24 V / 2400-step drive: duty 100.
        let pwm = [
            PwmTransaction::max_duty_cycle(2400),
            PwmTransaction::set_duty_cycle(100),
            PwmTransaction::set_duty_cycle(0),
        ];
        let pin = [PinTransaction::set(Level::High)];
        let (pwm0, pwm1) = (PwmMock::new(&pwm), PwmMock::new(&pwm));
        let (pin0, pin1) = (PinMock::new(&pin), PinMock::new(&pin));
        let limit = CommandLimit::new(24.0).unwrap();
        let motors = HBridgePair {
            first: HBridge::new(pwm0.clone(), pin0.clone(), limit, PinState::High),
            second: HBridge::new(pwm1.clone(), pin1.clone(), limit, PinState::High),
        };
        // 0.05 rad per tick = 50 rad/s at 1 ms.
        let mut lp = ControlLoop::new(
            sensor,
            Integrator::default(),
            motors,
            crate::test_papers::TRMS_PLAUSIBILITY,
            [0.05; 2],
        );

        assert_eq!(lp.tick(&reference([1.0, 1.0])).fault, None);
        pitch.set(0); // 30 000 counts = 46 rad in one tick
        yaw.set(0); // one count forward across the wrap: plausible
        let report = lp.tick(&reference([1.0, 1.0]));
        // −46 rad is outside the TRMS pitch range: caught before the jump check would be.
        assert!(
            matches!(
                report.fault,
                Some(Fault::Measurement(Rejection {
                    quantity: Quantity::Angle,
                    axis: 0,
                    kind: Implausible::OutOfRange,
                    ..
                }))
            ),
            "{report:?}"
        );
        assert!(report.actuated);
        for mut mock in [pwm0, pwm1] {
            mock.done();
        }
        for mut mock in [pin0, pin1] {
            mock.done();
        }
    }

    /// One tick of a fuzz script: what the sensor returns, the reference, whether the motors
    /// fail to apply or to stop, and whether the caller clears the fault before the tick.
    type Event = (Result<Measurement, ()>, Reference, bool, bool, bool);

    fn any_event() -> impl proptest::strategy::Strategy<Value = Event> {
        use proptest::prelude::*;
        let reading = prop_oneof![
            4 => crate::test_support::any_inputs().prop_map(|(_, m)| Ok(m)),
            // Mostly plausible readings, so that the loop also runs unfaulted.
            4 => (prop::array::uniform2(-0.5f32..0.5), prop::array::uniform2(-1.0f32..1.0))
                .prop_map(|(angle, rate)| Ok(Measurement { angle, rate })),
            1 => Just(Err(())),
        ];
        let reference = prop_oneof![
            3 => Just(reference([0.1, -0.1])),
            1 => crate::test_support::any_inputs().prop_map(|(r, _)| r),
        ];
        (
            reading,
            reference,
            prop::bool::weighted(0.05),
            prop::bool::weighted(0.05),
            prop::bool::weighted(0.1),
        )
    }

    proptest::proptest! {
        #![proptest_config(crate::test_support::fuzz_config())]
        /// Fuzz: any sequence of sensor readings (errors, NaN, huge), references, actuator
        /// failures and clears: never a panic; nothing non-finite ever reaches the motors; a
        /// tick without a fault had a plausible reading and reference, stepped the controller
        /// once and applied its command; a fault stops the motors in the same tick and stays
        /// latched, unchanged, until cleared.
        #[test]
        fn fuzz_tick(events in proptest::collection::vec(any_event(), 1..24)) {
            use proptest::{prop_assert, prop_assert_eq};
            let motors = Motors::default();
            let sensor = ScriptedSensor { next: Err(()), reads: 0 };
            let mut lp = ControlLoop::new(sensor, Integrator::default(), &motors, RANGES, STEP_LIMIT);
            let mut latched: Option<Fault> = None;
            for (reading, r, fail_apply, fail_stop, clear) in events {
                if clear {
                    lp.clear_fault();
                    latched = None;
                }
                motors.fail_apply.set(fail_apply);
                motors.fail_stop.set(fail_stop);
                lp.sensor_mut().next = reading;
                let steps = lp.controller().steps;
                let report = lp.tick(&r);
                let log = motors.take();
                prop_assert!(report.command.u.iter().all(|v| v.is_finite()));
                for applied in log.iter().flatten() {
                    prop_assert!(applied.u.iter().all(|v| v.is_finite()));
                }
                match report.fault {
                    None => {
                        prop_assert!(latched.is_none());
                        let m = reading.unwrap();
                        prop_assert!(RANGES.check(&r, &m).is_ok());
                        prop_assert_eq!(lp.controller().steps, steps + 1);
                        prop_assert_eq!(log, std::vec![Some(report.command)]);
                        prop_assert!(report.actuated);
                    }
                    Some(fault) => {
                        if let Some(before) = latched {
                            prop_assert!(same(Some(fault), Some(before)), "{:?} → {:?}", before, fault);
                            prop_assert_eq!(lp.controller().steps, steps, "stepped while latched");
                        }
                        latched = Some(fault);
                        prop_assert_eq!(report.command, Command::ZERO);
                        prop_assert_eq!(log.last(), Some(&None), "stopped in the same tick");
                        prop_assert_eq!(report.actuated, !fail_stop);
                    }
                }
            }
        }
    }
}
