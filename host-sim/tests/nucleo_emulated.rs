//! The NUCLEO-F401RE's firmware (`firmware-example/src/stm32f4.rs`, the RTIC application,
//! `hil` mode) on QEMU's `netduinoplus2` machine, an STM32F405 model whose USART2 and TIM5 sit at
//! the F401's addresses; built with the `emulated` feature, which only leaves the clock tree on
//! the 16 MHz HSI (QEMU has no RCC model, so waiting for the PLL would never end).
//!
//! What these tests prove: the board's start-up minus the PLL (the HAL's GPIO, USART2, TIM2 PWM
//! and TIM5 set-up, the IWDG start, the RTIC `init`), both interrupt paths under real
//! preemption (the USART2 receive task at priority 2 handing bytes to the TIM5 control task at
//! priority 1 through the queues, the control task's transmit queue drained by `usart2`), and
//! the session on that board: `hil` over the emulated USART2 equals `run --sensor encoder` bit
//! for bit for every controller; a link loss longer than 50 emulated periods is a failsafe with
//! the commands at zero and the motors' gate closed; `Arm` with another configuration checksum
//! is refused; `Stop` resets the MCU (with `-no-reboot` QEMU then exits 0).
//!
//! What they cannot prove: the clock rate (QEMU 7.2's STM32 timer stretches a programmed 1 ms
//! to 11–18 ms, so the freeze below is sized from the period measured here), timing jitter, the
//! baud rate, receive overruns (QEMU hands over the next byte only after the data register is
//! read) and framing errors, the IWDG reset (not modelled), the PWM outputs and direction pins
//! (GPIO writes are ignored), the encoders (TIM3/TIM4 have no encoder mode there; `hil` does
//! not use them) and the button (GPIO reads 0: PC13 reads pressed; `standalone` is not run).
//!
//! `#[ignore]`d (they need `qemu-system-arm` and build the firmware):
//! `cargo test -p twinrotor-sim --test nucleo_emulated -- --ignored` (CI does).

mod common;
use common::ok;

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use twinrotor_link::ControllerId;
use twinrotor_link::{ArmState, Faults, Message, StatusReason, StopReason};
use twinrotor_runtime::Arithmetic;
use twinrotor_sim::controllers::ControllerPlant as _;
use twinrotor_sim::pil::firmware::build_nucleo_emulated;
use twinrotor_sim::pil::link::FrameLink;
use twinrotor_sim::pil::pin::in_parallel;
use twinrotor_sim::pil::{PilError, handshake};
use twinrotor_sim::scenario::PlantKind;

/// `ArmingConfig::DEFAULT`: periods without a measurement tolerated while armed.
const LINK_LOSS_PERIODS: u32 = 50;
/// The firmware's `HELLO_REPEAT_TICKS`: periods between two `Hello`s until answered.
const HELLO_REPEAT_TICKS: u32 = 100;

/// QEMU's `netduinoplus2` running `elf`, its USART2 (the machine's second serial port) on a
/// pseudo-terminal; killed when dropped.
struct Netduino {
    child: Child,
    pty: String,
}

impl Netduino {
    fn start(elf: &std::path::Path) -> Self {
        let mut child = Command::new("qemu-system-arm")
            .args(["-machine", "netduinoplus2", "-no-reboot"])
            .args(["-display", "none", "-monitor", "none"])
            .args(["-serial", "null", "-serial", "pty"])
            .arg("-kernel")
            .arg(elf)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("qemu-system-arm starts (apt-get install qemu-system-arm)");
        // "char device redirected to /dev/pts/N (label serial1)", on stdout.
        let stdout = child.stdout.take().unwrap();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if let Some(rest) = line.split("redirected to ").nth(1) {
                    let _ = tx.send(rest.split_whitespace().next().unwrap_or("").to_string());
                }
            }
        });
        let pty = rx.recv_timeout(Duration::from_secs(10)).ok();
        // Killed on every path out, this one included.
        let qemu = Self {
            child,
            pty: pty.clone().unwrap_or_default(),
        };
        assert!(pty.is_some(), "QEMU named no pseudo-terminal within 10 s");
        qemu
    }

    /// Wait at most `timeout` for QEMU to exit; its exit code.
    fn wait_exit(&mut self, timeout: Duration) -> Option<Option<i32>> {
        let deadline = Instant::now() + timeout;
        loop {
            if let Ok(Some(status)) = self.child.try_wait() {
                return Some(status.code());
            }
            if Instant::now() >= deadline {
                return None;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

impl Drop for Netduino {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn elf(kind: ControllerId) -> std::path::PathBuf {
    build_nucleo_emulated(kind).unwrap_or_else(|e| panic!("{e}"))
}

/// `hil --port` against the emulated NUCLEO, for every controller: the JSON of `run --sensor
/// encoder`, byte for byte; 301 periods each (0.3 s of the TRMS at 1 ms, 3 s of the TRAS at
/// 10 ms: the `Hello` repeats, the arming, about 290 armed exchanges, `Stop`). A run starts
/// with a wait for the board's next `Hello` (sent every 100 emulated periods; the one sent at
/// reset is lost in the unopened pty). `Stop{DONE}` resets the MCU: QEMU exits 0.
#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn hil_on_the_emulated_nucleo_equals_run_sensor_encoder_for_every_controller() {
    let builds: Vec<_> = ControllerId::ALL.map(|kind| (kind, elf(kind))).into();
    let started = Instant::now();
    let jobs = builds
        .into_iter()
        .map(|(kind, elf)| {
            Box::new(move || {
                let name = kind.name();
                let duration = match kind.plant() {
                    PlantKind::Trms => "0.3",
                    PlantKind::Tras => "3",
                };
                let run_started = Instant::now();
                let mut qemu = Netduino::start(&elf);
                let common = ["--controller", name, "--duration", duration, "--json"];
                // 5 s per frame: a shared machine can stall a run for longer.
                let port = ["hil", "--port", &qemu.pty, "--timeout-ms", "5000"];
                let hil = ok(&[&port[..], &common].concat());
                let exit = qemu.wait_exit(Duration::from_secs(5));
                eprintln!(
                    "{name}: hil on the emulated NUCLEO in {:.1} s",
                    run_started.elapsed().as_secs_f64()
                );
                let encoder = ok(&[&["run", "--sensor", "encoder"][..], &common].concat());
                (name, hil, encoder, exit)
            }) as Box<dyn FnOnce() -> _ + Send>
        })
        .collect();
    // One run per CPU at a time, each pinned with its QEMU to its CPU (the lockstep hand-overs
    // are context switches then; four runs at once on two CPUs took 2.5 times as long).
    let results = in_parallel(jobs);
    eprintln!(
        "four controllers on the emulated NUCLEO: {:.1} s wall (builds excluded)",
        started.elapsed().as_secs_f64()
    );
    for (name, hil, encoder, exit) in results {
        assert_eq!(hil, encoder, "{name}");
        assert_eq!(exit, Some(Some(0)), "{name}: Stop{{DONE}} resets the MCU");
    }
}

/// The NUCLEO's build from a rig file (`stm32f4,hil,emulated,fuzzy,rig-file` with
/// `TWINROTOR_RIG`, as `docs/your-own-rig.md` step 7 builds the board's firmware) arms with the
/// configuration checksum the QEMU build of the same rig file arms with in `pil` (both print
/// it): `hil --rig FILE` runs, bit-identical to `run --sensor encoder --rig FILE`, and `hil`
/// from the paper's rig is refused for the checksum.
#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn the_nucleo_build_from_a_rig_file_arms_with_the_pil_builds_checksum() {
    let rig = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/rigs/lighter-trms.toml"
    );
    let elf =
        twinrotor_sim::pil::firmware::build_nucleo_emulated_from(ControllerId::Fuzzy, rig.as_ref())
            .unwrap_or_else(|e| panic!("{e}"));
    let checksum = twinrotor_sim::pil::config_checksum(
        ControllerId::Fuzzy,
        Arithmetic::F32,
        &twinrotor_rig::Rig::read(rig.as_ref()).unwrap(),
    )
    .unwrap();
    let common = ["--controller", "fuzzy", "--duration", "0.3", "--json"];
    let mut qemu = Netduino::start(&elf);
    let port = [
        "hil",
        "--rig",
        rig,
        "--port",
        &qemu.pty,
        "--timeout-ms",
        "5000",
    ];
    let o = common::sim(&[&port[..], &common].concat());
    let err = common::stderr(&o);
    assert!(o.status.success(), "{err}");
    let armed = format!("hil: armed with configuration checksum {checksum:#010x}");
    assert!(err.lines().any(|l| l == armed), "want {armed}\n{err}");
    let encoder = ok(&[&["run", "--sensor", "encoder", "--rig", rig][..], &common].concat());
    assert_eq!(common::stdout(&o), encoder);
    assert_eq!(qemu.wait_exit(Duration::from_secs(5)), Some(Some(0)));
    drop(qemu);
    // The paper's rig: another checksum, refused at the handshake.
    let qemu = Netduino::start(&elf);
    let port = ["hil", "--port", &qemu.pty, "--timeout-ms", "5000"];
    let o = common::sim(&[&port[..], &common].concat());
    assert!(!o.status.success());
    let err = common::stderr(&o);
    assert!(err.contains("checksum mismatch"), "{err}");
}

fn measurement(seq: u32) -> Message {
    Message::Measurement {
        seq,
        time_us: u64::from(seq) * 1_000,
        counts: [0, 0],
        reference: [0.1, 0.0],
        reference_rate: [0.0; 2],
    }
}

/// The next message other than a `Hello` (repeats of it may still be queued in the pty).
fn reply(link: &mut FrameLink<Box<dyn serialport::SerialPort>>) -> Result<Message, PilError> {
    loop {
        match link.recv(Duration::from_secs(5), "while waiting for the board")? {
            Message::Hello { .. } => continue,
            other => return Ok(other),
        }
    }
}

fn command(link: &mut FrameLink<Box<dyn serialport::SerialPort>>, seq: u32) -> ([f32; 2], Faults) {
    link.send(&measurement(seq), "while sending a measurement")
        .unwrap();
    match reply(link).unwrap() {
        Message::Command {
            seq: s, u, faults, ..
        } if s == seq => (u, faults),
        other => panic!("expected the Command of {seq}, got {other:?}"),
    }
}

fn status(
    link: &mut FrameLink<Box<dyn serialport::SerialPort>>,
    msg: &Message,
) -> (ArmState, StatusReason) {
    link.send(msg, "while sending a request").unwrap();
    match reply(link).unwrap() {
        Message::Status { state, reason, .. } => (state, reason),
        other => panic!("expected a Status, got {other:?}"),
    }
}

/// The board's own safety paths on the emulated NUCLEO (fuzzy, 1 ms programmed): the emulated
/// period is measured from two `Hello`s ([`HELLO_REPEAT_TICKS`] periods apart); then `Arm` with
/// a wrong checksum is refused, the right one arms, armed commands drive; the host freezes for
/// three times the measured length of [`LINK_LOSS_PERIODS`] + 1 periods: the next command is
/// zero and flagged FAILSAFE, `Arm` is refused with LINK_LOST; `Stop` resets the MCU and QEMU
/// exits 0.
#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn the_emulated_nucleo_refuses_a_wrong_checksum_fails_safe_on_link_loss_and_resets_on_stop() {
    let kind = ControllerId::Fuzzy;
    let mut qemu = Netduino::start(&elf(kind));
    let port = serialport::new(&qemu.pty, 921_600)
        .timeout(Duration::from_millis(100))
        .open()
        .unwrap();
    let mut link = FrameLink::new(port);

    // The emulated period, from the interval of two Hellos (the first one seen may be cut).
    let mut hellos = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(30);
    while hellos.len() < 3 && Instant::now() < deadline {
        if let Ok(Message::Hello { .. }) = link.recv(Duration::from_secs(10), "Hello") {
            hellos.push(Instant::now());
        }
    }
    assert_eq!(hellos.len(), 3, "the board repeats its Hello");
    let period = (hellos[2] - hellos[1]) / HELLO_REPEAT_TICKS;
    eprintln!(
        "emulated period (1 ms programmed): {:.2} ms",
        period.as_secs_f64() * 1e3
    );

    let good = handshake(
        kind,
        Arithmetic::F32,
        &twinrotor_sim::rig::paper(kind.plant()),
    )
    .unwrap();
    let mut wrong = good;
    wrong.config_checksum ^= 1;
    let mut seq = 0;
    for _ in 0..10 {
        let (u, faults) = command(&mut link, seq);
        seq += 1;
        assert_eq!(u, [0.0; 2]);
        assert!(faults.contains(Faults::DISARMED), "{faults:?}");
    }
    assert_eq!(
        status(&mut link, &wrong.arm_request()),
        (ArmState::Disarmed, StatusReason::CHECKSUM_MISMATCH)
    );
    // A reading, then `Arm`, until armed (a period the board's timer counts without a
    // measurement restarts the count of valid readings).
    let armed = (0..100).any(|_| {
        command(&mut link, seq);
        seq += 1;
        status(&mut link, &good.arm_request()).0 == ArmState::Armed
    });
    assert!(armed, "the right checksum arms");
    let (u, faults) = command(&mut link, seq);
    seq += 1;
    assert!(!faults.contains(Faults::DISARMED) && !faults.contains(Faults::FAILSAFE));
    assert_ne!(u, [0.0; 2], "armed: the controller drives");

    // The host freezes well past the link-loss limit (measured periods, three times over).
    std::thread::sleep(period * (LINK_LOSS_PERIODS + 1) * 3);
    let (u, faults) = command(&mut link, seq);
    assert_eq!(u, [0.0; 2], "failsafe: motors off");
    assert!(faults.contains(Faults::FAILSAFE), "{faults:?}");
    assert_eq!(
        status(&mut link, &good.arm_request()),
        (ArmState::Failsafe, StatusReason::LINK_LOST)
    );

    link.send(
        &Message::Stop {
            reason: StopReason::DONE,
        },
        "while sending Stop",
    )
    .unwrap();
    assert_eq!(
        qemu.wait_exit(Duration::from_secs(5)),
        Some(Some(0)),
        "Stop resets the MCU"
    );
}
