//! Processor in the loop: the firmware (`firmware-example`, board `qemu`) on QEMU's emulated
//! Cortex-M4F against the host plant.
//!
//! - Determinism: every controller gives the same commands, trajectory and report, bit for
//!   bit, in QEMU (`pil`, semihosting pipes) and through the firmware runtime on the host
//!   (`run --sensor encoder`): the same `twinrotor-runtime` and `twinrotor-core` code, IEEE
//!   `f32` on both (fixed point on the Cortex-M3). The TRAS controllers run every TRAS
//!   scenario; the TRMS ones the scenarios of [`TRMS_PIL_SCENARIOS`] (why they cover the others:
//!   there). `hil` over QEMU's UART on a pseudo-terminal is compared with `run --sensor
//!   encoder` for all four controllers in `host-sim/tests/pil_cli.rs`.
//! - Rig files: firmware built from a modified rig (`TWINROTOR_RIG`, one of them written by
//!   `export`) equals the firmware runtime on the host with the same rig, and differs from the
//!   paper rig's.
//! - Bad links: missing QEMU, a firmware that exits early, the wrong controller, corrupt frames
//!   sent to the firmware: a clear error, never a hang.
//! - Cost: the `bench` binary's instructions per step against the issue's budgets.
//!
//! The tests that run QEMU need `qemu-system-arm` and build the firmware with cargo (a few
//! minutes), so they are `#[ignore]`d: a plain `cargo test` reports them as ignored, never as
//! passed. Run them with `cargo test -p twinrotor-tests --test pil -- --ignored` (CI does);
//! there, a missing QEMU fails them with the fix.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use twinrotor_link::{ArmState, Faults, MAX_FRAME_LEN, Message, StatusReason, StopReason, encode};
use twinrotor_rig::{PlantKind, Rig, paper_text};
use twinrotor_sim::controllers::ControllerPlant as _;
use twinrotor_sim::controllers::{Arithmetic, ControllerId};
use twinrotor_sim::pil::firmware::{
    Board, build_qemu_bench, build_qemu_firmware, build_qemu_firmware_from, build_qemu_firmware_on,
};
use twinrotor_sim::pil::lockstep::first_difference;
use twinrotor_sim::pil::{
    Answer, HostRuntime, PilError, Plan, QemuConfig, QemuTarget, QemuTransport, Status, Target,
    handshake, summary,
};
use twinrotor_sim::scenario;
use twinrotor_tests::require_qemu;

fn elf(kind: ControllerId) -> PathBuf {
    build_qemu_firmware(kind).unwrap_or_else(|e| panic!("{e}"))
}

/// The closed-loop scenarios of `plant`: the papers' and the closed-loop identification
/// experiments.
fn closed_loop(plant: PlantKind) -> Vec<scenario::Scenario> {
    let scenarios: Vec<_> = scenario::all()
        .into_iter()
        .filter(|s| s.plant == plant && s.command.is_none())
        .collect();
    assert!(
        scenarios.len() >= 3,
        "every plant has at least three scenarios"
    );
    scenarios
}

/// The TRMS scenarios that the TRMS controllers (fuzzy in `f32` and in fixed point, FF+LQR+PID)
/// run in QEMU, bit for bit against the firmware runtime on the host: `taskin-case1`, the
/// default scenario, through the CLI (`pil --json` and `pil --board mps2-an385 --arith fixed`,
/// `host-sim/tests/pil_cli.rs`), `trms-prbs` here.
///
/// Why two of the six cover the others: the firmware runs the same code in every period of
/// every scenario; a scenario only chooses the values that pass through it (references, and
/// the plant's answer as encoder counts). What the values select is which side of a comparison
/// they fall on: the command limit and the controller's saturation (flag `SATURATED`), the
/// plausibility checks and the loop's fault latch (`INPUT`, `FAILSAFE`), the sign of each
/// axis' command (the H-bridge direction, the fuzzy rules of either sign). The test
/// [`trms_pil_scenarios_reach_every_flag_and_command_sign_of_all`] checks on the host that
/// these two reach every flag and both command signs on both axes that any of the six reaches.
/// The other four each take as long again in QEMU (40,001–80,001 periods at 1 kHz) and add no
/// such case; the TRAS scenarios (10 ms, ≤ 10,001 periods) all run.
const TRMS_PIL_SCENARIOS: [&str; 2] = ["taskin-case1", "trms-prbs"];

/// The one of [`TRMS_PIL_SCENARIOS`] that runs in this file (the other in the CLI tests).
const TRMS_PIL_SCENARIO_HERE: &str = "trms-prbs";

/// What a run's commands reach: the fault flags raised, and per axis whether a command was
/// below and above zero.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Reach {
    flags: u8,
    negative: [bool; 2],
    positive: [bool; 2],
}

impl Reach {
    fn of(answers: &[Answer]) -> Self {
        answers.iter().fold(Self::default(), |mut r, a| {
            r.flags |= a.faults.bits();
            for (axis, u) in a.u.iter().enumerate() {
                if let (Some(n), Some(p)) = (r.negative.get_mut(axis), r.positive.get_mut(axis)) {
                    *n |= *u < 0.0;
                    *p |= *u > 0.0;
                }
            }
            r
        })
    }

    fn union(self, other: Self) -> Self {
        Self {
            flags: self.flags | other.flags,
            negative: [0, 1].map(|i| self.negative[i] || other.negative[i]),
            positive: [0, 1].map(|i| self.positive[i] || other.positive[i]),
        }
    }
}

/// The premise of [`TRMS_PIL_SCENARIOS`], on the firmware runtime on the host (no QEMU): for
/// each TRMS controller and number format, the two scenarios together reach every fault flag
/// and both command signs per axis that all closed-loop TRMS scenarios reach together.
#[test]
fn trms_pil_scenarios_reach_every_flag_and_command_sign_of_all() {
    for (kind, arith) in [
        (ControllerId::Fuzzy, Arithmetic::F32),
        (ControllerId::Fuzzy, Arithmetic::Fixed),
        (ControllerId::Lqr, Arithmetic::F32),
    ] {
        let mut all = Reach::default();
        let mut chosen = Reach::default();
        for scenario in closed_loop(kind.plant()) {
            let (_, run) = Plan::new(kind, Some(scenario.name), None)
                .and_then(|p| p.with_arith(arith))
                .and_then(|p| p.run_reference())
                .unwrap_or_else(|e| panic!("{} on {}: {e}", kind.name(), scenario.name));
            let reach = Reach::of(&run.answers);
            eprintln!(
                "{} ({}) on {}: {reach:?}",
                kind.name(),
                arith.name(),
                scenario.name
            );
            all = all.union(reach);
            if TRMS_PIL_SCENARIOS.contains(&scenario.name) {
                chosen = chosen.union(reach);
            }
        }
        assert_eq!(chosen, all, "{} ({})", kind.name(), arith.name());
        assert_ne!(all.flags, 0, "the scenarios raise flags (SATURATED)");
    }
}

/// Run `kind` on `scenarios` in QEMU (`pil`) and through the firmware runtime on the host
/// (what `run --sensor encoder` runs); assert the same commands bit for bit, the same
/// trajectory and the same report (the JSON both commands print).
fn assert_pil_equals_encoder_run(kind: ControllerId, scenarios: &[scenario::Scenario]) {
    require_qemu();
    let firmware = elf(kind);
    assert!(!scenarios.is_empty());
    for scenario in scenarios {
        let name = scenario.name;
        let plan = Plan::new(kind, Some(name), None).unwrap();
        let started = Instant::now();
        let (pil_report, pil) = plan
            .run_qemu(Some(firmware.clone()), &QemuConfig::default())
            .unwrap_or_else(|e| panic!("PIL run of {} on {name}: {e}", kind.name()));
        eprintln!(
            "{} on {name}: PIL {} ({:.1} s including QEMU start)",
            kind.name(),
            summary(&pil),
            started.elapsed().as_secs_f64()
        );
        let (encoder_report, encoder) = plan.run_reference().unwrap();
        assert_eq!(pil.answers.len(), plan.config.ticks());
        if let Some((k, firmware, host)) = first_difference(&pil.answers, &encoder.answers) {
            panic!(
                "{} on {name}: the firmware's command differs from the runtime on the host at \
                 period {k}: firmware {firmware:?}, host {host:?}",
                kind.name()
            );
        }
        assert_eq!(pil.trajectory, encoder.trajectory, "{name}");
        assert_eq!(
            pil_report.to_json().to_string(),
            encoder_report.to_json().to_string(),
            "{name}"
        );
        // The run really controlled the plant: commands vary, and on the papers' scenarios the
        // loop never latched a fault. (The identification scenarios may drive a controller out
        // of the rig's range, where the loop rightly goes to failsafe, in QEMU exactly as on the
        // host: a CCPIDC tuned on the step from rest went unstable on `tras-chirp`'s fast end
        // and lifted the vertical beam past its plausible 2.07 rad at 91.3 s.)
        let first = pil.answers[0].u;
        assert!(
            pil.answers.iter().any(|a| a.u != first),
            "{name}: constant commands"
        );
        if !scenario.description.starts_with("Identification") {
            assert!(
                pil.answers
                    .iter()
                    .all(|a| !a.faults.contains(Faults::INPUT)
                        && !a.faults.contains(Faults::FAILSAFE)),
                "{name}: the firmware's control loop latched a fault"
            );
        }
    }
}

/// The fixed-point fuzzy controller on QEMU's Cortex-M3 (`mps2-an385`, no FPU; firmware for
/// thumbv7m-none-eabi with the `fixed` feature) against the firmware runtime on the host with
/// the same controller (`run --sensor encoder --arith fixed`): the same commands, trajectory and
/// report, bit for bit, on [`TRMS_PIL_SCENARIO_HERE`] (the other of [`TRMS_PIL_SCENARIOS`] runs
/// through the CLI); and not the `f32` controller's commands.
#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_fixed_fuzzy_on_the_cortex_m3_equals_run_encoder_arith_fixed() {
    require_qemu();
    let kind = ControllerId::Fuzzy;
    let board = Board::Mps2An385;
    let firmware =
        build_qemu_firmware_on(kind, Arithmetic::Fixed, board).unwrap_or_else(|e| panic!("{e}"));
    let qemu = QemuConfig {
        board,
        ..QemuConfig::default()
    };
    {
        let name = TRMS_PIL_SCENARIO_HERE;
        let plan = Plan::new(kind, Some(name), None)
            .unwrap()
            .with_arith(Arithmetic::Fixed)
            .unwrap();
        let (pil_report, pil) = plan
            .run_qemu(Some(firmware.clone()), &qemu)
            .unwrap_or_else(|e| panic!("fixed-point PIL run on {name}: {e}"));
        eprintln!(
            "fixed-point fuzzy on the Cortex-M3, {name}: PIL {}",
            summary(&pil)
        );
        let (encoder_report, encoder) = plan.run_reference().unwrap();
        assert_eq!(pil.answers.len(), plan.config.ticks());
        if let Some((k, firmware, host)) = first_difference(&pil.answers, &encoder.answers) {
            panic!(
                "{name}: the fixed-point firmware's command differs from the runtime on the host \
                 at period {k}: firmware {firmware:?}, host {host:?}"
            );
        }
        assert_eq!(pil.trajectory, encoder.trajectory, "{name}");
        assert_eq!(
            pil_report.to_json().to_string(),
            encoder_report.to_json().to_string(),
            "{name}"
        );
        assert_eq!(pil_report.controller, "fuzzy (fixed point)");
        // The firmware really ran the fixed-point controller: the `f32` one commands otherwise.
        let (_, float) = Plan::new(kind, Some(name), None)
            .unwrap()
            .run_reference()
            .unwrap();
        assert!(
            first_difference(&pil.answers, &float.answers).is_some(),
            "{name}: the same commands as the f32 controller"
        );
    }
}

/// `kind` (a TRMS controller) on [`TRMS_PIL_SCENARIO_HERE`].
fn assert_trms_pil_equals_encoder_run(kind: ControllerId) {
    let scenarios: Vec<_> = closed_loop(kind.plant())
        .into_iter()
        .filter(|s| s.name == TRMS_PIL_SCENARIO_HERE)
        .collect();
    assert_eq!(scenarios.len(), 1);
    assert_pil_equals_encoder_run(kind, &scenarios);
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_fuzzy_equals_run_encoder_on_trms_prbs() {
    assert_trms_pil_equals_encoder_run(ControllerId::Fuzzy);
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_lqr_equals_run_encoder_on_trms_prbs() {
    assert_trms_pil_equals_encoder_run(ControllerId::Lqr);
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_dilqr_equals_run_encoder_on_every_tras_scenario() {
    let kind = ControllerId::Dilqr;
    assert_pil_equals_encoder_run(kind, &closed_loop(kind.plant()));
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_ccpid_equals_run_encoder_on_every_tras_scenario() {
    let kind = ControllerId::Ccpid;
    assert_pil_equals_encoder_run(kind, &closed_loop(kind.plant()));
}

/// A host predicting `f32` is refused by a fixed-point firmware of the same controller and rig
/// (the number format is part of the arming checksum), with the reason; the host predicting
/// fixed point arms it. On the firmware runtime on the host (no QEMU).
#[test]
fn a_fixed_point_runtime_refuses_a_host_predicting_f32() {
    let kind = ControllerId::Fuzzy;
    let rig = twinrotor_sim::rig::paper(kind.plant());
    let fixed = || HostRuntime::for_rig_arith(kind, Arithmetic::Fixed, &rig).unwrap();
    let plan = Plan::new(kind, None, Some(0.1)).unwrap();
    let error = plan.run(&mut fixed()).unwrap_err().to_string();
    assert!(
        error.contains("refused to arm: rig/gains checksum mismatch")
            && error.contains("another number format (f32 or fixed point"),
        "{error}"
    );
    let plan = plan.with_arith(Arithmetic::Fixed).unwrap();
    assert!(plan.run(&mut fixed()).is_ok());
    // And the other way round: an f32 firmware refuses a host predicting fixed point.
    let mut f32_runtime = HostRuntime::for_rig_arith(kind, Arithmetic::F32, &rig).unwrap();
    assert!(plan.run(&mut f32_runtime).is_err());
}

/// The same refusal by the fixed-point firmware itself, on QEMU's Cortex-M3.
#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn a_fixed_point_firmware_refuses_a_host_predicting_f32() {
    require_qemu();
    let kind = ControllerId::Fuzzy;
    let board = Board::Mps2An385;
    let firmware =
        build_qemu_firmware_on(kind, Arithmetic::Fixed, board).unwrap_or_else(|e| panic!("{e}"));
    let qemu = QemuConfig {
        board,
        ..QemuConfig::default()
    };
    let plan = Plan::new(kind, None, Some(0.1)).unwrap();
    let error = plan
        .run_qemu(Some(firmware), &qemu)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("refused to arm: rig/gains checksum mismatch")
            && error.contains("another number format (f32 or fixed point"),
        "{error}"
    );
}

#[test]
fn missing_qemu_is_a_clear_error() {
    let plan = Plan::new(ControllerId::Dilqr, None, Some(0.1)).unwrap();
    let qemu = QemuConfig {
        program: "/nonexistent/qemu-system-arm".into(),
        ..QemuConfig::default()
    };
    // Any existing file stands in for the ELF: QEMU is looked for first.
    let exe = std::env::current_exe().unwrap();
    let error = plan.run_qemu(Some(exe), &qemu).unwrap_err();
    assert!(matches!(error, PilError::QemuMissing { .. }), "{error:?}");
    assert!(
        error
            .to_string()
            .contains("apt-get install qemu-system-arm")
    );
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn firmware_that_exits_early_is_a_clear_error() {
    require_qemu();
    // The bench binary never says Hello: it prints its table and exits with code 0.
    let bench = build_qemu_bench().unwrap_or_else(|e| panic!("{e}"));
    let plan = Plan::new(ControllerId::Dilqr, None, Some(0.1)).unwrap();
    let started = Instant::now();
    let error = plan
        .run_qemu(Some(bench), &QemuConfig::default())
        .unwrap_err();
    assert!(started.elapsed() < Duration::from_secs(30));
    match &error {
        PilError::FirmwareExited { code, output, .. } => {
            assert_eq!(*code, Some(0));
            assert!(output.contains("instructions per step"), "{output}");
        }
        other => panic!("{other:?}"),
    }
    assert!(
        error.to_string().contains("before it opened its pipes"),
        "{error}"
    );
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn wrong_controller_is_a_clear_error() {
    require_qemu();
    let plan = Plan::new(ControllerId::Ccpid, None, Some(0.1)).unwrap();
    let error = plan
        .run_qemu(Some(elf(ControllerId::Dilqr)), &QemuConfig::default())
        .unwrap_err();
    assert!(matches!(error, PilError::Protocol(_)), "{error:?}");
    assert!(error.to_string().contains("Dilqr"), "{error}");
}

fn measurement(seq: u32) -> Message {
    Message::Measurement {
        seq,
        time_us: u64::from(seq) * 10_000,
        counts: [0, 0],
        reference: [0.8, 0.3],
        reference_rate: [0.0; 2],
    }
}

/// A frame of `msg` with one payload bit flipped (COBS structure intact).
fn corrupted(msg: &Message) -> Vec<u8> {
    let mut buf = [0u8; MAX_FRAME_LEN];
    let mut frame = encode(msg, &mut buf).unwrap().to_vec();
    let i = frame.len() / 2;
    frame[i] ^= if frame[i] == 0x01 { 0x02 } else { 0x01 };
    assert_ne!(frame[i], 0, "still no delimiter inside");
    frame
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn firmware_flags_corrupt_frames_then_gives_up() {
    require_qemu();
    // Over the UART (loopback TCP): the byte stream in which frames can be corrupted.
    let uart = QemuConfig {
        transport: QemuTransport::Uart,
        ..QemuConfig::default()
    };
    let mut qemu = QemuTarget::start(&uart, &elf(ControllerId::Dilqr)).unwrap();
    qemu.start().unwrap();
    let timeout = Duration::from_secs(5);
    // One corrupt frame, then a good one: the answer carries the LINK flag, the next not.
    qemu.link_mut()
        .send_raw(&corrupted(&measurement(0)), "in the test")
        .unwrap();
    let answer = qemu.exchange(&measurement(0)).unwrap();
    assert!(answer.faults.contains(Faults::LINK), "{answer:?}");
    let answer = qemu.exchange(&measurement(1)).unwrap();
    assert!(!answer.faults.contains(Faults::LINK), "{answer:?}");
    // A gap in the sequence is flagged too.
    let answer = qemu.exchange(&measurement(5)).unwrap();
    assert!(answer.faults.contains(Faults::SEQUENCE), "{answer:?}");
    // Eight bad frames in a row: the firmware sends Stop{PROTOCOL} and exits with code 4.
    for _ in 0..8 {
        qemu.link_mut()
            .send_raw(&corrupted(&measurement(6)), "in the test")
            .unwrap();
    }
    let reply = qemu
        .link_mut()
        .recv(timeout, "for the firmware's Stop")
        .unwrap();
    assert_eq!(
        reply,
        Message::Stop {
            reason: StopReason::PROTOCOL
        }
    );
    assert_eq!(qemu.wait_exit(timeout), Some(Some(4)));
}

/// What a target answered to one scripted message.
#[derive(Debug, PartialEq)]
enum Reply {
    Command(Answer),
    Status(Status),
}

/// Link loss mid-run and re-arming, scripted: readings and `Arm` until armed, armed periods,
/// a gap of 60 periods (more than the 50 the firmware tolerates), an `Arm` refused in failsafe,
/// `Disarm`, fresh readings and `Arm` again.
fn link_loss_script(target: &mut dyn Target, kind: ControllerId) -> Vec<Reply> {
    let handshake = handshake(
        kind,
        Arithmetic::F32,
        &twinrotor_sim::rig::paper(kind.plant()),
    )
    .unwrap();
    let mut replies = Vec::new();
    let mut seq = 0;
    let send = |target: &mut dyn Target, msg: Message, replies: &mut Vec<Reply>| {
        let reply = match msg {
            Message::Measurement { .. } => Reply::Command(target.exchange(&msg).unwrap()),
            _ => Reply::Status(target.request(&msg).unwrap()),
        };
        replies.push(reply);
    };
    let arm_until_armed = |target: &mut dyn Target, seq: &mut u32, replies: &mut Vec<Reply>| {
        for _ in 0..100 {
            send(target, measurement(*seq), replies);
            *seq += 1;
            send(target, handshake.arm_request(), replies);
            if matches!(replies.last(), Some(Reply::Status(s)) if s.state == ArmState::Armed) {
                return;
            }
        }
        panic!("never armed: {replies:?}");
    };
    target.start().unwrap();
    arm_until_armed(target, &mut seq, &mut replies);
    for _ in 0..20 {
        send(target, measurement(seq), &mut replies);
        seq += 1;
    }
    seq += 60; // the link is lost for 60 periods
    send(target, measurement(seq), &mut replies);
    seq += 1;
    send(target, handshake.arm_request(), &mut replies);
    send(target, Message::Disarm, &mut replies);
    arm_until_armed(target, &mut seq, &mut replies);
    for _ in 0..20 {
        send(target, measurement(seq), &mut replies);
        seq += 1;
    }
    target.finish().unwrap();
    replies
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_link_loss_is_a_failsafe_and_rearming_needs_disarm() {
    require_qemu();
    let kind = ControllerId::Dilqr;
    let mut qemu = QemuTarget::start(&QemuConfig::default(), &elf(kind)).unwrap();
    let firmware = link_loss_script(&mut qemu, kind);
    let host = link_loss_script(&mut HostRuntime::new(kind).unwrap(), kind);
    assert_eq!(
        firmware, host,
        "the firmware's arming path differs from the runtime on the host"
    );

    // What happened, in order: disarmed readings (zero, DISARMED) until Arm succeeded.
    let armed_at = firmware
        .iter()
        .position(|r| matches!(r, Reply::Status(s) if s.state == ArmState::Armed))
        .unwrap();
    // `ArmingConfig::DEFAULT` needs 10 readings: 10 refused-or-accepted Arm requests.
    assert_eq!(armed_at, 2 * 10 - 1, "{firmware:?}");
    for r in &firmware[..armed_at] {
        match r {
            Reply::Command(a) => {
                assert_eq!(a.u, [0.0; 2]);
                assert!(a.faults.contains(Faults::DISARMED));
            }
            Reply::Status(s) => assert_eq!(s.reason, StatusReason::NOT_ENOUGH_READINGS),
        }
    }
    // Armed: real commands, no arming flags.
    let armed = &firmware[armed_at + 1..armed_at + 21];
    assert!(armed.iter().all(|r| matches!(r,
        Reply::Command(a) if !a.faults.contains(Faults::DISARMED) && !a.faults.contains(Faults::FAILSAFE))));
    assert!(
        armed
            .iter()
            .any(|r| matches!(r, Reply::Command(a) if a.u != [0.0; 2]))
    );
    // The gap: failsafe, motors off, reported on the command and by the refused Arm.
    match &firmware[armed_at + 21..armed_at + 24] {
        [
            Reply::Command(lost),
            Reply::Status(refused),
            Reply::Status(disarmed),
        ] => {
            assert_eq!(lost.u, [0.0; 2]);
            assert!(lost.faults.contains(Faults::FAILSAFE | Faults::SEQUENCE));
            assert_eq!(
                (refused.state, refused.reason),
                (ArmState::Failsafe, StatusReason::LINK_LOST)
            );
            assert_eq!(
                (disarmed.state, disarmed.valid_readings),
                (ArmState::Disarmed, 0)
            );
        }
        other => panic!("{other:?}"),
    }
    // Re-armed after 10 fresh readings, and driving again.
    match firmware.last() {
        Some(Reply::Command(a)) => {
            assert!(!a.faults.contains(Faults::DISARMED) && !a.faults.contains(Faults::FAILSAFE));
            assert_ne!(a.u, [0.0; 2], "{a:?}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(qemu.wait_exit(Duration::from_secs(5)), Some(Some(0)));
}

/// Run an ELF under QEMU with `-icount shift=0`; its stdout (bounded wait, killed on timeout).
fn run_icount(elf: &Path) -> String {
    let mut child = Command::new("qemu-system-arm")
        .args(["-cpu", "cortex-m4", "-machine", "mps2-an386", "-nographic"])
        .args(["-icount", "shift=0"])
        .args(["-semihosting-config", "enable=on,target=native", "-kernel"])
        .arg(elf)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("bench did not finish within 60 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut out = String::new();
    std::io::Read::read_to_string(&mut child.stdout.take().unwrap(), &mut out).unwrap();
    assert!(status.success(), "bench failed ({status}): {out}");
    out
}

/// The mean instruction count the bench printed for `name`.
fn instructions(out: &str, name: &str) -> u32 {
    out.lines()
        .find_map(|l| {
            let rest = l.strip_prefix("bench ")?;
            let (label, numbers) = rest.split_at(8.min(rest.len()));
            (label.trim() == name).then(|| numbers.split_whitespace().next()?.parse().ok())?
        })
        .unwrap_or_else(|| panic!("no '{name}' line in:\n{out}"))
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn controller_steps_fit_the_instruction_budgets() {
    require_qemu();
    let out = run_icount(&build_qemu_bench().unwrap_or_else(|e| panic!("{e}")));
    eprintln!("{out}");
    // The budgets, both axes per step: fuzzy 1,500 and DILQRC 400 (the goals the controllers
    // were written to), FF+LQR+PID and CCPIDC 300 (20 % above what they take).
    for (name, budget) in [
        ("fuzzy", 1_500),
        ("lqr", 300),
        ("dilqr", 400),
        ("ccpid", 300),
    ] {
        assert!(
            instructions(&out, name) <= budget,
            "{name} over {budget}: {out}"
        );
    }
    // The figures docs/toolchain.md quotes (§Instruction counts), within 5 %: code placement
    // moves them by a few instructions (253 → 254, 295 → 298), a change of the code by more.
    for (name, documented) in [("fuzzy", 998), ("lqr", 257), ("dilqr", 298), ("ccpid", 239)] {
        let got = instructions(&out, name);
        assert!(
            got.abs_diff(documented) * 20 <= documented,
            "{name}: {got} instructions per step, docs/toolchain.md says {documented}: {out}"
        );
    }
    // Calibration of the method against an independent figure: libm's cosf works in soft
    // f64 and takes ~1,200 instructions on the M4F (docs/toolchain.md §Instruction counts).
    let libm = instructions(&out, "libm cos");
    assert!((900..=1_500).contains(&libm), "{out}");
    // The feed-forward's cosine is at least 10× cheaper than libm's.
    assert!(instructions(&out, "cos_fast") * 10 <= libm, "{out}");
}

/// A directory of its own for this process's files.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("twinrotor-pil-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// The test suite's rig file `name` (`tests/rigs/`; `firmware-example/build-all.sh` builds the
/// firmware from each, so that these tests find it built).
fn test_rig(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("rigs")
        .join(name)
}

/// Build the firmware from rig file `file`, run `kind` on `scenario` in QEMU and on the host
/// replay of the same rig; assert equal command sequences, and that the rig changed them
/// (against the host replay of the paper's rig): the numbers of the file reached the board.
fn assert_rig_reaches_the_firmware(kind: ControllerId, scenario: &str, file: &Path) {
    require_qemu();
    let rig = Rig::read(file).unwrap_or_else(|e| panic!("{e}"));
    let plan = Plan::on_rig(kind, Some(scenario), Some(10.0), rig).unwrap();
    let started = Instant::now();
    let firmware = build_qemu_firmware_from(kind, Arithmetic::F32, Board::default(), file)
        .unwrap_or_else(|e| panic!("{e}"));
    let (pil_report, pil) = plan
        .run_qemu(Some(firmware), &QemuConfig::default())
        .unwrap_or_else(|e| panic!("PIL run of {} on its rig: {e}", kind.name()));
    eprintln!(
        "{} on a modified rig: PIL {} ({:.1} s including the firmware build)",
        kind.name(),
        summary(&pil),
        started.elapsed().as_secs_f64()
    );
    let (host_report, host) = plan.run_reference().unwrap();
    assert_eq!(pil.answers.len(), plan.config.ticks());
    if let Some((k, firmware, host)) = first_difference(&pil.answers, &host.answers) {
        panic!(
            "{} on a modified rig: the firmware's command differs from the host's at period \
             {k}: firmware {firmware:?}, host {host:?}",
            kind.name()
        );
    }
    assert_eq!(pil_report, host_report);
    assert!(
        pil.answers
            .iter()
            .all(|a| !a.faults.contains(Faults::INPUT)),
        "the firmware's control loop latched a fault"
    );
    let paper = Plan::new(kind, Some(scenario), Some(10.0)).unwrap();
    let (_, paper_run) = paper.run_reference().unwrap();
    assert!(
        first_difference(&pil.answers, &paper_run.answers).is_some(),
        "the modified rig gave the paper rig's commands"
    );
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_lqr_on_a_heavier_rig_with_other_encoders_equals_its_host_replay() {
    // A user's TRMS: 8 % heavier, coarser pitch encoder, tighter amplifier limit and a slower
    // rate filter, written over the paper's file as `identify`/`export` write rigs.
    let mut rig = Rig::paper(PlantKind::Trms).with_plant("m", 1.5).unwrap();
    rig.encoder.counts_per_rev = [2048, 4096];
    rig.encoder.rate_time_constant_s = 0.03;
    rig.actuator.limits = [20.0, 15.0];
    let file = scratch("heavier-trms.toml");
    std::fs::write(&file, rig.update_toml(paper_text(PlantKind::Trms)).unwrap()).unwrap();
    let rig = Rig::read(&file).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(rig.plant_get("m"), Ok(1.5));
    // The suite's copy of that file is the one built (by build-all.sh) and run.
    let committed = test_rig("heavier-trms.toml");
    assert_eq!(
        Rig::read(&committed),
        Ok(rig),
        "{} is not this rig",
        committed.display()
    );
    assert_rig_reaches_the_firmware(ControllerId::Lqr, "taskin-case1", &committed);
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_dilqr_exported_for_another_rig_equals_its_host_replay() {
    // A user's TRAS (stronger coupling, heavier beam, DILQRC designed on its linearised model)
    // and tuned weights, through `export` into the rig file the firmware build reads.
    let start = Rig::paper(PlantKind::Tras)
        .with_plant_scaled("k_vh", 1.2)
        .and_then(|r| r.with_plant_scaled("j_v", 1.1))
        .unwrap();
    let mut start = start;
    if let Some(d) = start.dilqr.as_mut() {
        d.model = twinrotor_rig::schema::DilqrModel::Linearised;
    }
    let start_file = scratch("start-tras.toml");
    std::fs::write(
        &start_file,
        start.update_toml(paper_text(PlantKind::Tras)).unwrap(),
    )
    .unwrap();
    let tuned = scratch("tuned-dilqr.json");
    std::fs::write(
        &tuned,
        r#"{"format": "twinrotor-tuned/1", "controller": "dilqr", "plant": "tras", "dt": 0.01,
            "parameters": {"q_h": 300.0, "r_h": 0.5, "q_v": 4000.0, "r_v": 0.2}}"#,
    )
    .unwrap();
    let exported = scratch("exported-tras.toml");
    twinrotor_sim::cli::export::execute(&twinrotor_sim::cli::export::Args {
        from: tuned,
        rig: twinrotor_sim::rig::RigArg {
            rig: Some(start_file),
        },
        out: Some(exported.clone()),
    })
    .unwrap();
    let rig = Rig::read(&exported).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(rig.dilqr.as_ref().map(|d| d.vertical.r), Some(0.2));
    // The suite's copy of the exported file is the one built (by build-all.sh) and run.
    let committed = test_rig("exported-tras.toml");
    assert_eq!(
        Rig::read(&committed),
        Ok(rig),
        "{} is not this rig",
        committed.display()
    );
    assert_rig_reaches_the_firmware(ControllerId::Dilqr, "tras-step", &committed);
}
