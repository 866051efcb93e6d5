//! The session's arming state machine driven through every transition of `docs/arming.md`,
//! with the real sensor path, control loop and session code (only the controller and the
//! motors are test doubles that record what they get).

extern crate std;

use std::cell::Cell;
use std::rc::Rc;

use twinrotor_core::hw::Actuators;
use twinrotor_core::{Command, Controller, Measurement, Reference};
use twinrotor_link::{
    ArmState, ControllerId, Faults, Message, PROTOCOL_VERSION, StatusReason, StopReason,
};

use crate::arming::{ArmingConfig, Handshake};
use crate::rig::{Rig, TRAS};
use crate::sensor::LinkSensor;
use crate::session::{Exit, Session};

/// Commands `[reference angle 0, steps since reset]`: shows whether the controller ran and
/// whether arming reset it.
struct Counting {
    steps: u32,
}

impl Controller for Counting {
    fn step(&mut self, reference: &Reference, _: &Measurement) -> Command {
        self.steps += 1;
        Command {
            u: [reference.angle[0], self.steps as f32 * 1e-3],
        }
    }
    fn reset(&mut self) {
        self.steps = 0;
    }
    fn period(&self) -> f32 {
        TRAS.period_s
    }
}

/// What the motors were last told.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Motor {
    Stopped,
    Driven([f32; 2]),
}

#[derive(Clone)]
struct Motors(Rc<Cell<Motor>>);

impl Actuators for Motors {
    type Error = core::convert::Infallible;
    fn apply(&mut self, command: &Command) -> Result<(), Self::Error> {
        self.0.set(Motor::Driven(command.u));
        Ok(())
    }
    fn stop(&mut self) -> Result<(), Self::Error> {
        self.0.set(Motor::Stopped);
        Ok(())
    }
}

const CHECKSUM: u32 = 0xC0FF_EE00;
const CONFIG: ArmingConfig = ArmingConfig {
    readings_to_arm: 3,
    link_loss_periods: 5,
};

struct Rig1 {
    session: Session<LinkSensor, Counting, Motors>,
    motor: Rc<Cell<Motor>>,
    seq: u32,
    counts: [i32; 2],
}

const RIG: Rig = TRAS;

impl Rig1 {
    fn new() -> Self {
        let motor = Rc::new(Cell::new(Motor::Stopped));
        let session = Session::new(
            LinkSensor::new(&RIG).unwrap(),
            Counting { steps: 0 },
            Motors(Rc::clone(&motor)),
            ControllerId::Ccpid,
            &RIG,
            CHECKSUM,
            CONFIG,
        );
        Self {
            session,
            motor,
            seq: 0,
            counts: [0, 0],
        }
    }

    fn handshake() -> Handshake {
        Handshake::new(ControllerId::Ccpid, RIG.period_us(), CHECKSUM)
    }

    fn send(&mut self, msg: Message) -> Option<Message> {
        self.session.on_frame(Ok(msg)).unwrap()
    }

    /// One measurement at the next sequence number; its command's `u` and flags.
    fn measure(&mut self) -> ([f32; 2], Faults) {
        let msg = Message::Measurement {
            seq: self.seq,
            time_us: 0,
            counts: self.counts,
            reference: [0.5, 0.0],
            reference_rate: [0.0; 2],
        };
        self.seq += 1;
        match self.send(msg) {
            Some(Message::Command { u, faults, .. }) => (u, faults),
            other => panic!("{other:?}"),
        }
    }

    fn arm_with(&mut self, handshake: Handshake) -> (ArmState, StatusReason) {
        match self.send(handshake.arm_request()) {
            Some(Message::Status { state, reason, .. }) => (state, reason),
            other => panic!("{other:?}"),
        }
    }

    fn arm(&mut self) -> (ArmState, StatusReason) {
        self.arm_with(Self::handshake())
    }

    fn disarm(&mut self) -> (ArmState, StatusReason, u16) {
        match self.send(Message::Disarm) {
            Some(Message::Status {
                state,
                reason,
                valid_readings,
            }) => (state, reason, valid_readings),
            other => panic!("{other:?}"),
        }
    }

    /// Disarmed, `readings_to_arm` readings, armed.
    fn armed() -> Self {
        let mut rig = Self::new();
        for _ in 0..CONFIG.readings_to_arm {
            rig.measure();
        }
        assert_eq!(rig.arm(), (ArmState::Armed, StatusReason::NONE));
        rig
    }

    fn state(&self) -> (ArmState, StatusReason) {
        let a = self.session.arming();
        (a.state(), a.reason())
    }
}

#[test]
fn starts_disarmed_with_motors_off_and_zero_commands() {
    let mut rig = Rig1::new();
    assert_eq!(rig.state(), (ArmState::Disarmed, StatusReason::NONE));
    for _ in 0..5 {
        let (u, faults) = rig.measure();
        assert_eq!(u, [0.0, 0.0]);
        assert!(faults.contains(Faults::DISARMED), "{faults:?}");
        assert!(!faults.contains(Faults::FAILSAFE));
        assert_eq!(rig.motor.get(), Motor::Stopped);
    }
    assert_eq!(rig.session.arming().valid_readings(), 5);
}

#[test]
fn arming_needs_enough_valid_readings() {
    let mut rig = Rig1::new();
    for n in 0..CONFIG.readings_to_arm {
        assert_eq!(
            rig.arm(),
            (ArmState::Disarmed, StatusReason::NOT_ENOUGH_READINGS),
            "after {n} readings"
        );
        rig.measure();
    }
    assert_eq!(rig.arm(), (ArmState::Armed, StatusReason::NONE));
}

#[test]
fn arming_needs_the_whole_handshake_to_match() {
    let good = Rig1::handshake();
    let cases = [
        (
            Handshake {
                protocol_version: PROTOCOL_VERSION + 1,
                ..good
            },
            StatusReason::VERSION_MISMATCH,
        ),
        (
            Handshake {
                controller: ControllerId::Dilqr,
                ..good
            },
            StatusReason::CONTROLLER_MISMATCH,
        ),
        (
            Handshake {
                period_us: 1_000,
                ..good
            },
            StatusReason::PERIOD_MISMATCH,
        ),
        (
            Handshake {
                config_checksum: CHECKSUM ^ 1,
                ..good
            },
            StatusReason::CHECKSUM_MISMATCH,
        ),
    ];
    for (handshake, reason) in cases {
        let mut rig = Rig1::new();
        for _ in 0..10 {
            rig.measure();
        }
        assert_eq!(rig.arm_with(handshake), (ArmState::Disarmed, reason));
        let (u, faults) = rig.measure();
        assert_eq!((u, faults.contains(Faults::DISARMED)), ([0.0; 2], true));
        assert_eq!(rig.motor.get(), Motor::Stopped);
    }
}

#[test]
fn armed_runs_a_freshly_reset_controller_on_the_motors() {
    let mut rig = Rig1::armed();
    // The controller stepped during the disarmed readings, but arming reset it: the first
    // armed command is its first step.
    let (u, faults) = rig.measure();
    assert_eq!(u, [0.5, 1e-3]);
    assert_eq!(faults, Faults::NONE);
    assert_eq!(rig.motor.get(), Motor::Driven([0.5, 1e-3]));
    // Arm again while armed: nothing changes, no reset.
    assert_eq!(rig.arm(), (ArmState::Armed, StatusReason::NONE));
    assert_eq!(rig.measure().0, [0.5, 2e-3]);
}

#[test]
fn disarm_stops_the_motors_at_once() {
    let mut rig = Rig1::armed();
    rig.measure();
    assert!(matches!(rig.motor.get(), Motor::Driven(_)));
    assert_eq!(rig.disarm(), (ArmState::Disarmed, StatusReason::NONE, 0));
    assert_eq!(rig.motor.get(), Motor::Stopped);
    let (u, faults) = rig.measure();
    assert_eq!(u, [0.0; 2]);
    assert!(faults.contains(Faults::DISARMED));
}

#[test]
fn a_sequence_gap_beyond_the_limit_is_a_link_loss() {
    // A gap of exactly `link_loss_periods` is tolerated (flagged SEQUENCE only).
    let mut rig = Rig1::armed();
    rig.measure();
    rig.seq += CONFIG.link_loss_periods;
    let (u, faults) = rig.measure();
    assert_eq!(faults, Faults::SEQUENCE);
    assert_ne!(u, [0.0; 2]);
    assert_eq!(rig.state(), (ArmState::Armed, StatusReason::NONE));
    // One period more: failsafe, motors off, zero commands flagged FAILSAFE.
    rig.seq += CONFIG.link_loss_periods + 1;
    let (u, faults) = rig.measure();
    assert_eq!(u, [0.0; 2]);
    assert_eq!(faults, Faults::SEQUENCE | Faults::FAILSAFE);
    assert_eq!(rig.state(), (ArmState::Failsafe, StatusReason::LINK_LOST));
    assert_eq!(rig.motor.get(), Motor::Stopped);
}

/// One outage reported by the board's timer and then by the next measurement's sequence gap
/// counts once.
#[test]
fn an_outage_reported_by_the_timer_and_the_sequence_counts_once() {
    let mut rig = Rig1::armed();
    rig.measure();
    // The limit, from the timer, then the measurement after it: its gap is the same periods.
    rig.session.periods_lost(CONFIG.link_loss_periods);
    rig.seq += CONFIG.link_loss_periods;
    let (u, faults) = rig.measure();
    assert_eq!(faults, Faults::SEQUENCE);
    assert_ne!(u, [0.0; 2]);
    assert_eq!(rig.state(), (ArmState::Armed, StatusReason::NONE));
    // Periods beyond the timer's still count: 2 from the timer, a gap of limit + 1.
    rig.session.periods_lost(2);
    rig.seq += CONFIG.link_loss_periods + 1;
    rig.measure();
    assert_eq!(rig.state(), (ArmState::Failsafe, StatusReason::LINK_LOST));
}

/// A measurement at or behind the last one is not processed: no tick, flagged, counted; the
/// next one in order is processed as usual.
#[test]
fn a_measurement_behind_the_last_is_rejected_and_counted() {
    let mut rig = Rig1::armed();
    for _ in 0..20 {
        rig.measure();
    }
    let steps = rig.session.control().controller().steps;
    for back in [1, 10] {
        let msg = Message::Measurement {
            seq: rig.seq - back,
            time_us: 0,
            counts: rig.counts,
            reference: [0.5, 0.0],
            reference_rate: [0.0; 2],
        };
        assert_eq!(rig.session.on_frame(Ok(msg)), Ok(None));
    }
    assert_eq!(rig.session.stale_measurements(), 2);
    assert_eq!(rig.session.control().controller().steps, steps);
    let (_, faults) = rig.measure();
    assert_eq!(faults, Faults::SEQUENCE);
    assert_eq!(rig.session.control().controller().steps, steps + 1);
    let (_, faults) = rig.measure();
    assert_eq!(faults, Faults::NONE);
    assert_eq!(rig.state(), (ArmState::Armed, StatusReason::NONE));
}

#[test]
fn periods_without_measurement_beyond_the_limit_are_a_link_loss() {
    let mut rig = Rig1::armed();
    rig.measure();
    rig.session.periods_lost(CONFIG.link_loss_periods);
    assert_eq!(rig.state(), (ArmState::Armed, StatusReason::NONE));
    // A measurement resets the count.
    rig.measure();
    rig.session.periods_lost(CONFIG.link_loss_periods);
    assert_eq!(rig.state().0, ArmState::Armed);
    rig.session.periods_lost(1);
    assert_eq!(rig.state(), (ArmState::Failsafe, StatusReason::LINK_LOST));
    // The motors stop at once, not at the next tick.
    assert_eq!(rig.motor.get(), Motor::Stopped);
}

#[test]
fn watchdog_expiry_is_a_failsafe() {
    let mut rig = Rig1::armed();
    rig.measure();
    rig.session.watchdog_expired();
    assert_eq!(rig.state(), (ArmState::Failsafe, StatusReason::WATCHDOG));
    assert_eq!(rig.motor.get(), Motor::Stopped);
    let (u, faults) = rig.measure();
    assert_eq!((u, faults), ([0.0; 2], Faults::FAILSAFE));
}

#[test]
fn a_latched_control_loop_fault_is_a_failsafe() {
    let mut rig = Rig1::armed();
    rig.measure();
    // An angle jump far beyond the rig's max step per period (a glitched encoder).
    rig.counts = [1000, 0];
    let (u, faults) = rig.measure();
    assert_eq!(u, [0.0; 2]);
    assert_eq!(faults, Faults::INPUT | Faults::FAILSAFE);
    assert_eq!(rig.state(), (ArmState::Failsafe, StatusReason::LOOP_FAULT));
    assert_eq!(rig.motor.get(), Motor::Stopped);
}

#[test]
fn leaving_failsafe_needs_disarm_then_arm() {
    let mut rig = Rig1::armed();
    rig.measure();
    rig.session.watchdog_expired();
    // Arm is refused in failsafe; the status keeps the cause.
    for _ in 0..5 {
        rig.measure();
    }
    assert_eq!(rig.arm(), (ArmState::Failsafe, StatusReason::WATCHDOG));
    assert_eq!(rig.measure(), ([0.0; 2], Faults::FAILSAFE));
    // Disarm: readings count from 0 again, so an immediate Arm is refused.
    assert_eq!(rig.disarm(), (ArmState::Disarmed, StatusReason::NONE, 0));
    assert_eq!(
        rig.arm(),
        (ArmState::Disarmed, StatusReason::NOT_ENOUGH_READINGS)
    );
    for _ in 0..CONFIG.readings_to_arm {
        rig.measure();
    }
    assert_eq!(rig.arm(), (ArmState::Armed, StatusReason::NONE));
    let (u, faults) = rig.measure();
    assert_eq!((u, faults), ([0.5, 1e-3], Faults::NONE));
}

#[test]
fn a_loop_fault_while_disarmed_blocks_arming_until_disarm() {
    let mut rig = Rig1::new();
    for _ in 0..CONFIG.readings_to_arm {
        rig.measure();
    }
    rig.counts = [1000, 0]; // jump: the loop latches
    let (_, faults) = rig.measure();
    assert_eq!(faults, Faults::INPUT | Faults::DISARMED);
    assert_eq!(rig.session.arming().valid_readings(), 0);
    // Readings stay invalid while the fault is latched; Arm names the fault.
    for _ in 0..CONFIG.readings_to_arm {
        rig.measure();
    }
    assert_eq!(rig.arm(), (ArmState::Disarmed, StatusReason::LOOP_FAULT));
    // Disarm clears the loop; fresh valid readings then arm.
    rig.disarm();
    for _ in 0..CONFIG.readings_to_arm {
        assert_eq!(rig.measure().1, Faults::DISARMED);
    }
    assert_eq!(rig.arm(), (ArmState::Armed, StatusReason::NONE));
}

#[test]
fn link_loss_and_watchdog_while_disarmed_only_reset_the_readings() {
    let mut rig = Rig1::new();
    for _ in 0..CONFIG.readings_to_arm {
        rig.measure();
    }
    rig.session.periods_lost(CONFIG.link_loss_periods + 1);
    assert_eq!(rig.state(), (ArmState::Disarmed, StatusReason::NONE));
    assert_eq!(
        rig.arm(),
        (ArmState::Disarmed, StatusReason::NOT_ENOUGH_READINGS)
    );
    for _ in 0..CONFIG.readings_to_arm {
        rig.measure();
    }
    rig.session.watchdog_expired();
    assert_eq!(rig.state().0, ArmState::Disarmed);
    assert_eq!(rig.session.arming().valid_readings(), 0);
}

#[test]
fn unexpected_messages_and_stop_end_the_session() {
    let mut rig = Rig1::armed();
    let status = rig.session.arming().status();
    assert_eq!(rig.session.on_frame(Ok(status)), Err(Exit::Protocol));
    assert_eq!(
        rig.session.on_frame(Ok(Message::Stop {
            reason: StopReason::DONE
        })),
        Err(Exit::Done)
    );
}

/// A serial line scripted from the host side: `input` bytes, then quiet intervals of
/// `quiet_us` each, then `Exit::Idle`.
struct ScriptedSerial {
    input: std::collections::VecDeque<Option<u8>>,
    output: std::vec::Vec<u8>,
    quiet_us: u32,
}

impl crate::driver::Serial for ScriptedSerial {
    fn read_byte(&mut self) -> Result<Option<u8>, Exit> {
        self.input.pop_front().ok_or(Exit::Idle)
    }
    fn write_all(&mut self, bytes: &[u8]) {
        self.output.extend_from_slice(bytes);
    }
    fn quiet_interval_us(&self) -> u32 {
        self.quiet_us
    }
}

// ---------------------------------------------------------------------------------------------
// The bring-up check (`Checking`)

impl Rig1 {
    fn pulse(&mut self, motor: u8, command: f32) -> (ArmState, StatusReason) {
        match self.send(Message::CheckPulse { motor, command }) {
            Some(Message::Status { state, reason, .. }) => (state, reason),
            other => panic!("{other:?}"),
        }
    }

    /// Disarmed with enough readings to start a check.
    fn ready() -> Self {
        let mut rig = Self::new();
        for _ in 0..CONFIG.readings_to_arm {
            rig.measure();
        }
        rig
    }
}

#[test]
fn a_check_pulse_ramps_one_motor_then_turns_it_off() {
    let mut rig = Rig1::ready();
    let [tail, main] = RIG.check.command;
    assert_eq!(
        rig.pulse(1, -main),
        (ArmState::Checking, StatusReason::NONE)
    );
    let periods = RIG.check.periods;
    let mut last = 0.0;
    for k in 1..=periods {
        let (u, faults) = rig.measure();
        assert_eq!(faults, Faults::CHECK, "tick {k}");
        assert_eq!(u[0], 0.0, "the other motor stays off");
        // A ramp: falling by command/periods each tick, at −main on the last.
        assert!(u[1] < last && u[1] >= -main, "tick {k}: {u:?}");
        assert_eq!(rig.motor.get(), Motor::Driven(u));
        last = u[1];
    }
    assert_eq!(last, -main);
    // The tick after the ramp: disarmed, motors off, no controller on the motors.
    let (u, faults) = rig.measure();
    assert_eq!((u, faults), ([0.0; 2], Faults::DISARMED));
    assert_eq!(rig.motor.get(), Motor::Stopped);
    assert_eq!(rig.state(), (ArmState::Disarmed, StatusReason::NONE));
    // The next pulse may follow at once, on the other motor.
    assert_eq!(rig.pulse(0, tail), (ArmState::Checking, StatusReason::NONE));
}

#[test]
fn a_check_pulse_is_refused_unless_disarmed_ready_and_within_the_builds_bounds() {
    let [tail, main] = RIG.check.command;
    let mut rig = Rig1::new();
    assert_eq!(
        rig.pulse(0, tail),
        (ArmState::Disarmed, StatusReason::NOT_ENOUGH_READINGS)
    );
    let mut rig = Rig1::ready();
    for (motor, command) in [
        (0, tail * 1.01),
        (1, -main * 1.01),
        (2, 0.1),
        (0, 0.0),
        (0, f32::NAN),
        (1, f32::INFINITY),
    ] {
        assert_eq!(
            rig.pulse(motor, command),
            (ArmState::Disarmed, StatusReason::CHECK_BOUNDS),
            "motor {motor}, {command}"
        );
        let (u, faults) = rig.measure();
        assert_eq!((u, faults), ([0.0; 2], Faults::DISARMED));
    }
    // Armed: refused, and the board stays armed with its controller on the motors.
    let mut rig = Rig1::armed();
    assert_eq!(
        rig.pulse(0, tail),
        (ArmState::Armed, StatusReason::NOT_DISARMED)
    );
    let (u, _) = rig.measure();
    assert_eq!(rig.motor.get(), Motor::Driven(u));
    // In failsafe: refused, and the failsafe keeps its cause.
    rig.session.watchdog_expired();
    assert_eq!(
        rig.pulse(0, tail),
        (ArmState::Failsafe, StatusReason::WATCHDOG)
    );
    // A build without `[check]` refuses every pulse.
    let motor = Rc::new(Cell::new(Motor::Stopped));
    let no_check = Rig {
        check: crate::rig::CheckPulses::NONE,
        ..RIG
    };
    let mut session = Session::new(
        LinkSensor::new(&no_check).unwrap(),
        Counting { steps: 0 },
        Motors(Rc::clone(&motor)),
        ControllerId::Ccpid,
        &no_check,
        CHECKSUM,
        CONFIG,
    );
    let reply = session.on_frame(Ok(Message::CheckPulse {
        motor: 0,
        command: 0.1,
    }));
    assert_eq!(
        reply,
        Ok(Some(Message::Status {
            state: ArmState::Disarmed,
            reason: StatusReason::NO_CHECK,
            valid_readings: 0
        }))
    );
}

#[test]
fn arm_is_refused_during_a_check_and_disarm_ends_it_at_once() {
    let mut rig = Rig1::ready();
    assert_eq!(rig.pulse(0, 0.2), (ArmState::Checking, StatusReason::NONE));
    rig.measure();
    assert_eq!(rig.arm(), (ArmState::Checking, StatusReason::CHECKING));
    assert_eq!(
        rig.pulse(1, 0.2),
        (ArmState::Checking, StatusReason::NOT_DISARMED)
    );
    let (u, faults) = rig.measure();
    assert_eq!(faults, Faults::CHECK);
    assert_eq!(rig.motor.get(), Motor::Driven(u));
    assert_eq!(rig.disarm().0, ArmState::Disarmed);
    assert_eq!(rig.motor.get(), Motor::Stopped, "off before the next tick");
    let (u, faults) = rig.measure();
    assert_eq!((u, faults), ([0.0; 2], Faults::DISARMED));
}

#[test]
fn a_failure_during_a_check_is_a_failsafe_with_the_motors_off() {
    // Link loss: off at once, not at the next tick.
    let mut rig = Rig1::ready();
    rig.pulse(1, 0.5);
    rig.measure();
    rig.session.periods_lost(CONFIG.link_loss_periods + 1);
    assert_eq!(rig.state(), (ArmState::Failsafe, StatusReason::LINK_LOST));
    assert_eq!(rig.motor.get(), Motor::Stopped);
    let (u, faults) = rig.measure();
    assert_eq!((u, faults), ([0.0; 2], Faults::FAILSAFE));
    // An implausible reading (an angle jump): the loop latches, the pulse ends.
    let mut rig = Rig1::ready();
    rig.pulse(1, 0.5);
    rig.measure();
    rig.counts = [0, 1000];
    let (u, faults) = rig.measure();
    assert_eq!((u, faults), ([0.0; 2], Faults::INPUT | Faults::FAILSAFE));
    assert_eq!(rig.motor.get(), Motor::Stopped);
    // The watchdog.
    let mut rig = Rig1::ready();
    rig.pulse(0, 0.3);
    rig.measure();
    rig.session.watchdog_expired();
    assert_eq!(rig.state(), (ArmState::Failsafe, StatusReason::WATCHDOG));
    assert_eq!(rig.motor.get(), Motor::Stopped);
}

fn bytes_of(msg: &Message) -> std::vec::Vec<u8> {
    let mut buf = [0u8; twinrotor_link::MAX_FRAME_LEN];
    twinrotor_link::encode(msg, &mut buf).unwrap().to_vec()
}

fn replies(output: &[u8]) -> std::vec::Vec<Message> {
    let mut decoder = twinrotor_link::FrameDecoder::new();
    output
        .iter()
        .filter_map(|&b| decoder.push(b))
        .map(|m| m.unwrap())
        .collect()
}

#[test]
fn run_link_repeats_hello_until_answered_and_counts_quiet_intervals_as_lost_periods() {
    let rig = Rig1::new();
    let mut input = std::collections::VecDeque::new();
    // Two quiet intervals before the host answers: two more Hellos.
    input.push_back(None);
    input.push_back(None);
    let mut script = std::vec::Vec::new();
    for seq in 0..CONFIG.readings_to_arm as u32 {
        script.push(Message::Measurement {
            seq,
            time_us: 0,
            counts: [0, 0],
            reference: [0.5, 0.0],
            reference_rate: [0.0; 2],
        });
    }
    script.push(Rig1::handshake().arm_request());
    for msg in &script {
        input.extend(bytes_of(msg).into_iter().map(Some));
    }
    // Then the host goes quiet: one interval of 6 TRAS periods (60 ms) > the 5 tolerated;
    // then one more measurement, then the link closes.
    input.push_back(None);
    let late = Message::Measurement {
        seq: CONFIG.readings_to_arm as u32,
        time_us: 0,
        counts: [0, 0],
        reference: [0.5, 0.0],
        reference_rate: [0.0; 2],
    };
    input.extend(bytes_of(&late).into_iter().map(Some));
    let mut serial = ScriptedSerial {
        input,
        output: std::vec::Vec::new(),
        quiet_us: 60_000,
    };
    let Rig1 { session, motor, .. } = rig;
    let mut driver = crate::driver::Driver::lockstep(session, 1);
    let exit = crate::driver::run_link(&mut serial, &mut driver);
    assert_eq!(exit, Exit::Idle);
    let out = replies(&serial.output);
    let hello = driver.session().hello();
    assert_eq!(&out[..3], &[hello, hello, hello]);
    assert!(matches!(
        out[3 + CONFIG.readings_to_arm as usize],
        Message::Status {
            state: ArmState::Armed,
            ..
        }
    ));
    // The quiet interval was a link loss: the late measurement's command is a failsafe's.
    let Message::Command { u, faults, .. } = out[out.len() - 2] else {
        panic!("{out:?}")
    };
    assert_eq!(u, [0.0; 2]);
    assert!(faults.contains(Faults::FAILSAFE), "{faults:?}");
    // The idle exit stops the motors and sends Stop{TIMEOUT}.
    assert_eq!(driver.session().arming().state(), ArmState::Disarmed);
    assert_eq!(motor.get(), Motor::Stopped);
    assert_eq!(
        out.last(),
        Some(&Message::Stop {
            reason: StopReason::TIMEOUT
        })
    );
}

/// The driver of `Rig1`'s session in `mode`, `Hello` every 3 periods, and what it sent.
struct Driven {
    driver: crate::driver::Driver<LinkSensor, Counting, Motors>,
    motor: Rc<Cell<Motor>>,
    out: std::vec::Vec<u8>,
}

impl Driven {
    fn new(rig_mode: bool) -> Self {
        let Rig1 { session, motor, .. } = Rig1::new();
        let mut driver = crate::driver::Driver::lockstep(session, 3);
        if rig_mode {
            driver.set_rig_mode();
        }
        Self {
            driver,
            motor,
            out: std::vec::Vec::new(),
        }
    }

    fn bytes(&mut self, msg: &Message) -> Result<(), Exit> {
        let out = &mut self.out;
        self.driver
            .bytes(&bytes_of(msg), &mut |b: &[u8]| out.extend_from_slice(b))
    }

    fn period(&mut self) -> Result<(), Exit> {
        let out = &mut self.out;
        self.driver.period(&mut |b: &[u8]| out.extend_from_slice(b))
    }

    /// The messages sent since the last call.
    fn sent(&mut self) -> std::vec::Vec<Message> {
        let sent = replies(&self.out);
        self.out.clear();
        sent
    }

    fn measurement(seq: u32) -> Message {
        Message::Measurement {
            seq,
            time_us: 0,
            counts: [0, 0],
            reference: [0.5, 0.0],
            reference_rate: [0.0; 2],
        }
    }

    /// Measurements and `Arm` until armed (lockstep: each measurement answered at once).
    fn arm(&mut self) -> u32 {
        for seq in 0..CONFIG.readings_to_arm as u32 {
            self.bytes(&Self::measurement(seq)).unwrap();
            if self.driver.mode() == crate::driver::Mode::Rig {
                self.period().unwrap();
            }
        }
        self.bytes(&Rig1::handshake().arm_request()).unwrap();
        assert_eq!(self.driver.session().arming().state(), ArmState::Armed);
        self.sent();
        CONFIG.readings_to_arm as u32
    }
}

#[test]
fn driver_repeats_hello_every_n_periods_until_the_first_valid_frame() {
    let mut d = Driven::new(false);
    let out = &mut d.out;
    d.driver.start(&mut |b: &[u8]| out.extend_from_slice(b));
    for _ in 0..7 {
        d.period().unwrap();
    }
    let hello = d.driver.session().hello();
    // At start, after periods 3 and 6.
    assert_eq!(d.sent(), [hello; 3]);
    // Line noise (a bad frame) is not the host answering; a valid frame is.
    d.driver
        .bytes(&[1, 2, 0], &mut |_: &[u8]| panic!("no answer to noise"))
        .unwrap();
    for _ in 0..3 {
        d.period().unwrap();
    }
    assert_eq!(d.sent(), [hello]);
    d.bytes(&Message::Disarm).unwrap();
    for _ in 0..9 {
        d.period().unwrap();
    }
    assert!(matches!(d.sent()[..], [Message::Status { .. }]));
}

#[test]
fn driver_in_rig_mode_ticks_every_period_and_answers_each_measurement_once() {
    let mut d = Driven::new(true);
    d.bytes(&Driven::measurement(0)).unwrap();
    assert_eq!(d.sent(), []); // answered by the next period's tick
    d.period().unwrap();
    d.period().unwrap();
    match d.sent()[..] {
        [Message::Command { seq: 0, faults, .. }] => assert!(faults.contains(Faults::DISARMED)),
        ref other => panic!("{other:?}"),
    }
    let steps = |d: &Driven| d.driver.session().control().controller().steps;
    // Two periods, two ticks, one answer.
    assert_eq!(steps(&d), 2);
    let seq = d.arm();
    let armed_at = steps(&d);
    d.bytes(&Driven::measurement(seq)).unwrap();
    d.period().unwrap();
    d.period().unwrap();
    assert_eq!(steps(&d), armed_at + 2);
    assert!(matches!(d.sent()[..], [Message::Command { seq: s, .. }] if s == seq));
}

#[test]
fn driver_counts_timer_periods_as_lost_only_while_armed() {
    let mut d = Driven::new(false);
    // Disarmed: late measurements do not restart the count of valid readings.
    for _ in 0..100 {
        d.period().unwrap();
    }
    let seq = d.arm();
    assert_eq!(d.motor.get(), Motor::Stopped);
    d.bytes(&Driven::measurement(seq)).unwrap();
    assert!(matches!(d.motor.get(), Motor::Driven(_)));
    // The period of the measurement, then `link_loss_periods` lost ones: still armed.
    for _ in 0..=CONFIG.link_loss_periods {
        d.period().unwrap();
    }
    assert_eq!(d.driver.session().arming().state(), ArmState::Armed);
    // One more: failsafe, motors off at once (before the next tick).
    d.period().unwrap();
    let arming = d.driver.session().arming();
    assert_eq!(
        (arming.state(), arming.reason()),
        (ArmState::Failsafe, StatusReason::LINK_LOST)
    );
    assert_eq!(d.motor.get(), Motor::Stopped);
}

#[test]
fn driver_counts_lost_bytes_as_bad_frames_and_finishes_with_stop() {
    let mut d = Driven::new(false);
    let out = &mut d.out;
    let mut sink = |b: &[u8]| out.extend_from_slice(b);
    for _ in 1..crate::session::MAX_CONSECUTIVE_BAD_FRAMES {
        assert_eq!(d.driver.lost(&mut sink), Ok(()));
    }
    assert_eq!(d.driver.lost(&mut sink), Err(Exit::Link));
    assert!(d.driver.finish(Exit::Link, &mut sink));
    assert_eq!(
        d.sent(),
        [Message::Stop {
            reason: StopReason::PROTOCOL
        }]
    );
    assert_eq!(d.motor.get(), Motor::Stopped);
    // The host's Stop{DONE}: no Stop back.
    let out = &mut d.out;
    assert!(
        d.driver
            .finish(Exit::Done, &mut |b: &[u8]| out.extend_from_slice(b))
    );
    assert_eq!(d.sent(), []);
}

/// The parameter table in the session (`docs/arming.md` §Parameters) with the real
/// cross-coupled PID, in both number formats.
mod params {
    use twinrotor_core::antiwindup::{AntiWindup, Limits};
    use twinrotor_core::pid::{CrossCoupledPid, CrossCoupledPidConfig, PidGains};
    use twinrotor_core::scalar::{Q8_24, Scalar};
    use twinrotor_link::{ControllerId, Message, ParamRefusal, StatusReason};

    use super::{CHECKSUM, CONFIG, RIG};
    use crate::NoMotors;
    use crate::arming::Handshake;
    use crate::params::ccpid;
    use crate::sensor::LinkSensor;
    use crate::session::Session;

    /// The INTECO rig file's `[ccpid]`.
    fn config() -> CrossCoupledPidConfig {
        let path = |kp, ki, kd| PidGains {
            kp,
            ki,
            kd,
            tf: 0.05,
        };
        CrossCoupledPidConfig {
            own: [
                path(3.459_373_5, 1.180_412_5, 1.556_149_1),
                path(0.625_988_54, 0.563_280_17, 0.705_934_1),
            ],
            cross: [path(0.015_817_152, 0.0, 0.0), path(0.150_546_98, 0.0, 0.0)],
            limits: [Limits::UNIT; 2],
            anti_windup: AntiWindup::BackCalculation { gain: 1.0 },
            integral_limits: [Limits::symmetric(2.5); 2],
            plausibility: RIG.plausibility,
        }
    }

    type Pid<S> = Session<LinkSensor, CrossCoupledPid<S>, NoMotors>;

    fn session<S: Scalar>() -> Pid<S> {
        let pid = CrossCoupledPid::<S>::with_arithmetic(RIG.period_s, config()).unwrap();
        Session::new(
            LinkSensor::new(&RIG).unwrap(),
            pid,
            NoMotors,
            ControllerId::Ccpid,
            &RIG,
            CHECKSUM,
            CONFIG,
        )
        .with_params(ccpid::table(&config(), CHECKSUM), ccpid::apply::<S>)
    }

    fn send<S: Scalar>(s: &mut Pid<S>, msg: Message) -> Message {
        s.on_frame(Ok(msg)).unwrap().unwrap()
    }

    /// One measurement at rest (angles 0) with the reference `[0.05, 0]`: a steady error, so
    /// that the command moves only by the integration of one period each tick.
    fn measure<S: Scalar>(s: &mut Pid<S>, seq: u32) -> [f32; 2] {
        let msg = Message::Measurement {
            seq,
            time_us: 0,
            counts: [0; 2],
            reference: [0.05, 0.0],
            reference_rate: [0.0; 2],
        };
        match send(s, msg) {
            Message::Command { u, .. } => u,
            other => panic!("{other:?}"),
        }
    }

    fn arm<S: Scalar>(s: &mut Pid<S>, checksum: u32) -> (twinrotor_link::ArmState, StatusReason) {
        let arm = Handshake::new(ControllerId::Ccpid, RIG.period_us(), checksum).arm_request();
        match send(s, arm) {
            Message::Status { state, reason, .. } => (state, reason),
            other => panic!("{other:?}"),
        }
    }

    fn refused(index: u8, reason: ParamRefusal) -> Message {
        Message::ParamRefused { index, reason }
    }

    /// The whole rule set on one run; `bound`: the largest step the live change may add to the
    /// command's per-period change.
    fn rules_and_bumpless<S: Scalar>(bound: f32) {
        use twinrotor_link::ArmState::{Armed, Disarmed};
        let mut s = session::<S>();
        let c0 = s.config_checksum();
        assert_eq!(Some(c0), s.params().map(|t| t.checksum()));
        assert_ne!(c0, CHECKSUM, "the table's checksum covers the gains");

        // Listing: every entry, then a refusal past the end.
        let Message::ParamInfo {
            name, live, value, ..
        } = send(&mut s, Message::ParamList { index: 3 })
        else {
            panic!("no ParamInfo")
        };
        assert_eq!(
            (&name[..10], live, value),
            (&b"own0.tf\0\0\0"[..], false, 0.05)
        );
        let past = Message::ParamList { index: 16 };
        assert_eq!(send(&mut s, past), refused(16, ParamRefusal::UNKNOWN_INDEX));

        // Disarmed: a non-live parameter is accepted, the checksum follows.
        let Message::ParamAck {
            checksum: c1,
            value,
            index: 3,
        } = send(
            &mut s,
            Message::ParamSet {
                index: 3,
                value: 0.04,
            },
        )
        else {
            panic!("not acknowledged")
        };
        assert_eq!(value, 0.04);
        assert_ne!(c1, c0);
        assert_eq!(s.config_checksum(), c1);
        assert_eq!(s.control().controller().config().own[0].tf, 0.04);

        // Arming checks the new checksum: the old one is refused.
        for seq in 0..3 {
            measure(&mut s, seq);
        }
        assert_eq!(arm(&mut s, c0), (Disarmed, StatusReason::CHECKSUM_MISMATCH));
        assert_eq!(arm(&mut s, c1), (Armed, StatusReason::NONE));

        // Armed: refusals change nothing.
        let sets = [
            (3, 0.05, ParamRefusal::NOT_LIVE),
            (0, 100.0, ParamRefusal::OUT_OF_RANGE),
            (0, -0.1, ParamRefusal::OUT_OF_RANGE),
            (0, f32::NAN, ParamRefusal::NON_FINITE),
            (0, f32::INFINITY, ParamRefusal::NON_FINITE),
            (200, 1.0, ParamRefusal::UNKNOWN_INDEX),
            (8, 0.1, ParamRefusal::OUT_OF_RANGE), // cross0.kp's range is [0, 4 · 0.0158]
        ];
        for (index, value, reason) in sets {
            let answer = send(&mut s, Message::ParamSet { index, value });
            assert_eq!(answer, refused(index, reason), "{index} {value}");
        }
        assert_eq!(s.config_checksum(), c1);
        assert_eq!(s.control().controller().config().own, {
            let mut own = config().own;
            own[0].tf = 0.04;
            own
        });

        // Armed, live: kp of the horizontal path doubled between two periods.
        let u = [3, 4, 5, 6].map(|seq| measure(&mut s, seq));
        let drift = u[3][0] - u[2][0]; // the integration of one period, ki·e·dt
        assert!(drift > 0.0 && drift < 1e-3, "{u:?}");
        let kp = config().own[0].kp * 2.0;
        let Message::ParamAck { checksum: c2, .. } = send(
            &mut s,
            Message::ParamSet {
                index: 0,
                value: kp,
            },
        ) else {
            panic!("not acknowledged")
        };
        assert_ne!(c2, c1);
        let after = measure(&mut s, 7);
        let step = after[0] - u[3][0];
        // Without the transfer the command would step by Δkp·e = 0.17.
        assert!((step - drift).abs() <= bound, "step {step}, drift {drift}");
        assert!((after[1] - u[3][1]).abs() <= bound, "{after:?} {u:?}");
        // The controller runs the new gain, still armed.
        assert_eq!(s.control().controller().config().own[0].kp, kp);
        assert_eq!(s.arming().state(), Armed);
        assert_eq!(s.config_checksum(), c2);
        // A disarmed board's re-arm needs the newest checksum.
        let _ = send(&mut s, Message::Disarm);
        for seq in 8..11 {
            measure(&mut s, seq);
        }
        assert_eq!(arm(&mut s, c1), (Disarmed, StatusReason::CHECKSUM_MISMATCH));
        assert_eq!(arm(&mut s, c2), (Armed, StatusReason::NONE));
    }

    /// A guarded table (the INTECO rig's model at rest): sets within range that make the
    /// linearised closed loop unstable are refused with `UNSTABLE` (a small azimuth `kd`, a
    /// slow vertical derivative filter while disarmed; a high vertical `kp` while armed), the
    /// table, checksum and controller unchanged; a stable change is taken.
    fn unstable_refused<S: Scalar>() {
        use twinrotor_link::ArmState::Armed;
        let pid = CrossCoupledPid::<S>::with_arithmetic(RIG.period_s, config()).unwrap();
        let model = crate::stability::tests::paper_ccpid_model();
        let mut s = Session::new(
            LinkSensor::new(&RIG).unwrap(),
            pid,
            NoMotors,
            ControllerId::Ccpid,
            &RIG,
            CHECKSUM,
            CONFIG,
        )
        .with_params(
            ccpid::guarded_table(&config(), model, CHECKSUM),
            ccpid::apply::<S>,
        );
        let unstable = |s: &mut Pid<S>, index: u8, value: f32| {
            let (table, checksum) = (*s.params().unwrap(), s.config_checksum());
            let gains = (
                s.control().controller().config().own,
                s.control().controller().config().cross,
            );
            assert!(table.get(index).unwrap().admits(value), "{index} {value}");
            assert_eq!(
                send(s, Message::ParamSet { index, value }),
                refused(index, ParamRefusal::UNSTABLE)
            );
            assert_eq!((s.params(), s.config_checksum()), (Some(&table), checksum));
            let now = s.control().controller().config();
            assert_eq!((now.own, now.cross), gains);
        };
        let own = config().own;
        // Boundaries (margin 0, `stability::tests`): own0.kd below 0.486×, own1.tf above
        // 2.894×, own1.kp above 1.916× the rig's value.
        unstable(&mut s, 2, 0.3 * own[0].kd);
        unstable(&mut s, 7, 3.8 * own[1].tf);
        for seq in 0..CONFIG.readings_to_arm as u32 {
            measure(&mut s, seq);
        }
        let checksum = s.config_checksum();
        assert_eq!(arm(&mut s, checksum).0, Armed);
        unstable(&mut s, 4, 2.5 * own[1].kp);
        assert_eq!(s.arming().state(), Armed);
        let kp = 1.5 * own[0].kp;
        assert!(matches!(
            send(
                &mut s,
                Message::ParamSet {
                    index: 0,
                    value: kp
                }
            ),
            Message::ParamAck { index: 0, .. }
        ));
        assert_eq!(s.control().controller().config().own[0].kp, kp);
    }

    #[test]
    fn an_unstable_ccpid_change_is_refused_f32() {
        unstable_refused::<f32>();
    }

    #[test]
    fn an_unstable_ccpid_change_is_refused_fixed_point() {
        unstable_refused::<Q8_24>();
    }

    #[test]
    fn parameter_rules_checksum_and_bumpless_change_f32() {
        rules_and_bumpless::<f32>(1e-6);
    }

    #[test]
    fn parameter_rules_checksum_and_bumpless_change_fixed_point() {
        // Q8.24: a resolution of 6e-8 per operation.
        rules_and_bumpless::<Q8_24>(1e-5);
    }

    #[test]
    fn a_session_without_a_table_refuses_every_index() {
        let mut s = super::Rig1::new();
        for msg in [
            Message::ParamList { index: 0 },
            Message::ParamSet {
                index: 0,
                value: 1.0,
            },
        ] {
            assert_eq!(s.send(msg), Some(refused(0, ParamRefusal::UNKNOWN_INDEX)));
        }
        assert_eq!(s.session.config_checksum(), CHECKSUM);
    }

    #[test]
    fn firmware_side_parameter_messages_from_the_host_are_a_protocol_error() {
        let mut s = session::<f32>();
        let ack = Message::ParamAck {
            index: 0,
            value: 1.0,
            checksum: 0,
        };
        assert_eq!(s.on_frame(Ok(ack)), Err(crate::Exit::Protocol));
    }
}

/// A `ParamSet` arriving as bytes between two timer periods of a rig-mode driver is applied by
/// the session before the next tick, and answered at once.
#[test]
fn a_param_set_between_periods_is_applied_by_the_driver_session() {
    use std::vec::Vec;

    use twinrotor_link::{FrameDecoder, MAX_FRAME_LEN, encode};

    use crate::driver::Driver;
    use crate::params::{Param, ParamTable, Refusal};

    /// Commands its one gain.
    struct Gain(f32);
    impl Controller for Gain {
        fn step(&mut self, _: &Reference, _: &Measurement) -> Command {
            Command { u: [self.0, 0.0] }
        }
        fn reset(&mut self) {}
        fn period(&self) -> f32 {
            TRAS.period_s
        }
    }
    fn apply(c: &mut Gain, table: &ParamTable) -> Result<(), Refusal> {
        c.0 = table.value(0).ok_or(Refusal::Rejected)?;
        Ok(())
    }
    let mut table = ParamTable::new(CHECKSUM);
    assert!(table.push(Param::new("gain", "u", 0.0, 0.5, 0.25, true)));
    let session = Session::new(
        LinkSensor::new(&RIG).unwrap(),
        Gain(0.25),
        crate::NoMotors,
        ControllerId::Ccpid,
        &RIG,
        CHECKSUM,
        CONFIG,
    )
    .with_params(table, apply);
    let mut driver = Driver::rig(session, 1);
    let mut out = Vec::new();
    let mut buf = [0u8; MAX_FRAME_LEN];
    let set = encode(
        &Message::ParamSet {
            index: 0,
            value: 0.5,
        },
        &mut buf,
    )
    .unwrap()
    .to_vec();
    driver
        .period(&mut |b: &[u8]| out.extend_from_slice(b))
        .unwrap();
    driver
        .bytes(&set, &mut |b: &[u8]| out.extend_from_slice(b))
        .unwrap();
    let sent: Vec<_> = FrameDecoder::new()
        .push_slice(&out)
        .map(Result::unwrap)
        .collect();
    let checksum = driver.session().config_checksum();
    assert_eq!(
        sent.last(),
        Some(&Message::ParamAck {
            index: 0,
            value: 0.5,
            checksum
        })
    );
    assert_eq!(
        driver.session().params().map(|t| t.checksum()),
        Some(checksum)
    );
    assert_eq!(driver.session().control().controller().0, 0.5);
}

/// The FF+LQR+PID's table in a session on the TRMS: a live change of `K` and the feed-forward
/// gain is bumpless and moves the checksum.
mod lqr_params {
    use twinrotor_core::antiwindup::{AntiWindup, Limits};
    use twinrotor_core::lqr::{LqrPid, LqrPidConfig};
    use twinrotor_core::scalar::{Q12_20, Scalar};
    use twinrotor_link::{ArmState, ControllerId, Message, ParamRefusal};

    use super::{CHECKSUM, CONFIG};
    use crate::NoMotors;
    use crate::arming::Handshake;
    use crate::params::lqr;
    use crate::rig::TRMS;
    use crate::sensor::LinkSensor;
    use crate::session::Session;

    /// The Taskin rig file's `[lqr]`, `ff_gain` = m g l_cm / K_pp.
    fn config() -> LqrPidConfig {
        LqrPidConfig {
            k: [
                [18.9, 1.98, 7.49, 1.53, 7.03, 0.77],
                [-2.22, 19.4, -0.45, 11.9, -0.77, 7.03],
            ],
            ff_gain: 1.3872 * 9.81 * 0.1857 / 0.2041,
            limits: [Limits::symmetric(24.0), Limits::symmetric(15.0)],
            anti_windup: AntiWindup::None,
            integral_limits: [Limits::symmetric(48.0), Limits::symmetric(30.0)],
            plausibility: TRMS.plausibility,
        }
    }

    fn bumpless<S: Scalar>(bound: f32) {
        let controller = LqrPid::<S>::with_arithmetic(TRMS.period_s, config()).unwrap();
        let mut s = Session::new(
            LinkSensor::new(&TRMS).unwrap(),
            controller,
            NoMotors,
            ControllerId::Lqr,
            &TRMS,
            CHECKSUM,
            CONFIG,
        )
        .with_params(lqr::table(&config(), CHECKSUM), lqr::apply::<S>);
        let send = |s: &mut Session<_, _, _>, msg| s.on_frame(Ok(msg)).unwrap().unwrap();
        let measure = |s: &mut Session<_, _, _>, seq| {
            let msg = Message::Measurement {
                seq,
                time_us: 0,
                counts: [0; 2],
                reference: [0.05, -0.02],
                reference_rate: [0.0; 2],
            };
            match s.on_frame(Ok(msg)).unwrap().unwrap() {
                Message::Command { u, .. } => u,
                other => panic!("{other:?}"),
            }
        };
        for seq in 0..3 {
            measure(&mut s, seq);
        }
        let arm = Handshake::new(ControllerId::Lqr, TRMS.period_us(), s.config_checksum());
        send(&mut s, arm.arm_request());
        assert_eq!(s.arming().state(), ArmState::Armed);
        let u = [3, 4, 5].map(|seq| measure(&mut s, seq));
        let drift = [0, 1].map(|i| u[2][i] - u[1][i]);
        let c0 = s.config_checksum();
        let k00 = config().k[0][0] * 2.0;
        let k11 = config().k[1][1] * 0.5;
        let ff = config().ff_gain * 1.1;
        let mut checksums = [0; 3];
        for ((index, value), checksum) in [(0, k00), (7, k11), (lqr::FF_GAIN, ff)]
            .into_iter()
            .zip(&mut checksums)
        {
            match send(&mut s, Message::ParamSet { index, value }) {
                Message::ParamAck { checksum: c, .. } => *checksum = c,
                other => panic!("{other:?}"),
            }
        }
        assert!(checksums.iter().all(|&c| c != c0));
        assert_eq!(s.config_checksum(), checksums[2]);
        let after = measure(&mut s, 6);
        for i in 0..2 {
            let step = after[i] - u[2][i];
            // Without the transfer: ΔK·e + Δff = 0.95 V + 1.24 V on the pitch motor.
            assert!((step - drift[i]).abs() <= bound, "{i}: {step} {}", drift[i]);
        }
        let k = s.control().controller().config().k;
        assert_eq!((k[0][0], k[1][1]), (k00, k11));
    }

    /// A guarded table (the design model of the Taskin rig): a set within range that makes
    /// the linearised closed loop unstable is refused with `UNSTABLE`, armed or not, and the
    /// table, the checksum and the controller are unchanged; a stable one is taken.
    fn unstable_refused<S: Scalar>() {
        let controller = LqrPid::<S>::with_arithmetic(TRMS.period_s, config()).unwrap();
        let model = crate::stability::tests::paper_model();
        let mut s = Session::new(
            LinkSensor::new(&TRMS).unwrap(),
            controller,
            NoMotors,
            ControllerId::Lqr,
            &TRMS,
            CHECKSUM,
            CONFIG,
        )
        .with_params(
            lqr::guarded_table(&config(), model, CHECKSUM),
            lqr::apply::<S>,
        );
        let send = |s: &mut Session<_, _, _>, msg| s.on_frame(Ok(msg)).unwrap().unwrap();
        let measure = |s: &mut Session<_, _, _>, seq| {
            let msg = Message::Measurement {
                seq,
                time_us: 0,
                counts: [0; 2],
                reference: [0.05, -0.02],
                reference_rate: [0.0; 2],
            };
            assert!(matches!(
                s.on_frame(Ok(msg)).unwrap().unwrap(),
                Message::Command { .. }
            ));
        };
        // Disarmed: the pitch integral gain at the top of its range (stable), then the pitch
        // angle gain at 0.5 V/rad (unstable with it: below 0.804, see `params::tests`).
        let ki = 4.0 * config().k[0][4];
        assert!(matches!(
            send(
                &mut s,
                Message::ParamSet {
                    index: 4,
                    value: ki
                }
            ),
            Message::ParamAck { .. }
        ));
        let unstable = |s: &mut Session<LinkSensor, LqrPid<S>, NoMotors>| {
            let (table, checksum) = (*s.params().unwrap(), s.config_checksum());
            let controller = *s.control().controller().config();
            assert_eq!(
                send(
                    s,
                    Message::ParamSet {
                        index: 0,
                        value: 0.5
                    }
                ),
                Message::ParamRefused {
                    index: 0,
                    reason: ParamRefusal::UNSTABLE
                }
            );
            assert_eq!(s.params(), Some(&table));
            assert_eq!(s.config_checksum(), checksum);
            assert_eq!(*s.control().controller().config(), controller);
        };
        unstable(&mut s);
        for seq in 0..3 {
            measure(&mut s, seq);
        }
        let arm = Handshake::new(ControllerId::Lqr, TRMS.period_us(), s.config_checksum());
        send(&mut s, arm.arm_request());
        assert_eq!(s.arming().state(), ArmState::Armed);
        measure(&mut s, 3);
        unstable(&mut s);
        assert_eq!(
            s.arming().state(),
            ArmState::Armed,
            "a refusal does not disarm"
        );
        // A stable change (twice the pitch angle gain) is taken while armed.
        let k00 = 2.0 * config().k[0][0];
        assert!(matches!(
            send(
                &mut s,
                Message::ParamSet {
                    index: 0,
                    value: k00
                }
            ),
            Message::ParamAck { .. }
        ));
        assert_eq!(s.control().controller().config().k[0][0], k00);
        assert_eq!(s.control().controller().config().k[0][4], ki);
        measure(&mut s, 4);
    }

    #[test]
    fn an_unstable_lqr_change_is_refused_f32() {
        unstable_refused::<f32>();
    }

    #[test]
    fn an_unstable_lqr_change_is_refused_fixed_point() {
        unstable_refused::<Q12_20>();
    }

    #[test]
    fn a_live_lqr_change_is_bumpless_f32() {
        bumpless::<f32>(1e-5);
    }

    #[test]
    fn a_live_lqr_change_is_bumpless_fixed_point() {
        bumpless::<Q12_20>(1e-4);
    }
}
