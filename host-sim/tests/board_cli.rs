//! `twinrotor-sim board` end to end against a simulated board on a pseudo-terminal
//! (`twinrotor-sim sim-board`: the firmware runtime and the rig file's plant model): what was
//! recorded is checked against `run --sensor encoder` of the same scenario, an independent run
//! of the same firmware code in memory, without the link, the streaming or the CSV writer.
//! `board` arms only a rig file that passed `board check` (or with `--unchecked`).
//!
//! No hardware here: these tests say nothing about a NUCLEO's timing or its USB serial link.

use std::collections::HashMap;
use std::io::{BufRead, BufReader};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

mod common;
use common::{SimBoard, rows};

const BIN: &str = env!("CARGO_BIN_EXE_twinrotor-sim");

fn temp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("board-cli-{}-{name}", std::process::id()))
}

/// The CSV rows of `run --sensor encoder ARGS` (the host's prediction of a board), through a
/// temporary file named after `name`.
fn encoder_run_rows(name: &str, args: &[&str]) -> Vec<HashMap<String, String>> {
    let csv = temp(&format!("{name}.csv"));
    let run = Command::new(BIN)
        .args(["run", "--sensor", "encoder"])
        .args(args)
        .arg("--csv")
        .arg(&csv)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let rows = rows(&csv);
    std::fs::remove_file(csv).unwrap();
    rows
}

fn board(args: &[&str]) -> Output {
    Command::new(BIN).arg("board").args(args).output().unwrap()
}

/// A copy of the Taskin rig file that passed `board check` against a simulated board (once
/// per test binary; its record `…/taskin.toml.check` next to it).
fn checked_trms() -> &'static str {
    static CHECKED: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    CHECKED.get_or_init(|| {
        let dir = common::temp_dir("board-cli-checked");
        let rig = common::rig_file(&dir, "taskin.toml", "rigs/taskin-quanser-2dof.toml", &[]);
        let rig = rig.to_str().unwrap().to_string();
        let sim = SimBoard::start("fuzzy", &["--rig", &rig]);
        let out = board(&["check", "--port", &sim.port, "--rig", &rig, "--quiet"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        sim.finish();
        assert!(std::path::Path::new(&format!("{rig}.check")).exists());
        rig
    })
}

/// The board's telemetry of a 2 s Taskin case 1 run with the fuzzy controller, period by
/// period: commands bit for bit those of `run --sensor encoder` (same firmware code in memory),
/// measured angles those of the controlled angle rounded to the encoder's counts, every period
/// answered and armed, fault flags as the commands say, and the session ended by Disarm and
/// Stop.
#[test]
fn board_records_the_telemetry_that_run_sensor_encoder_predicts() {
    let rig = checked_trms();
    let sim = SimBoard::start("fuzzy", &[]);
    let (csv, svg) = (temp("fuzzy.csv"), temp("fuzzy.svg"));
    let out = board(&[
        "--port",
        &sim.port,
        "--rig",
        rig,
        "--scenario",
        "taskin-case1",
        "--duration",
        "2",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--quiet",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "--quiet: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ended = sim.finish();
    assert!(ended.contains("session ended: Done"), "{ended}");

    let got = rows(&csv);
    let want = encoder_run_rows(
        "fuzzy-run",
        &[
            "--controller",
            "fuzzy",
            "--scenario",
            "taskin-case1",
            "--duration",
            "2",
        ],
    );
    assert_eq!(got.len(), 2001);
    assert_eq!(got.len(), want.len());
    let cpr = [4096.0, 8192.0]; // rigs/taskin-quanser-2dof.toml: pitch, yaw counts per revolution
    let mut saturated = 0;
    for (k, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(g["period"], k.to_string());
        assert_eq!(g["t_s"], w["t_s"], "period {k}");
        assert_eq!(g["state"], "armed", "period {k}");
        for axis in ["pitch", "yaw"] {
            assert_eq!(
                g[&format!("r_{axis}_rad")],
                w[&format!("r_{axis}_rad")],
                "period {k}"
            );
            // Bit for bit: both print the f32 command as the shortest f64 that round-trips.
            assert_eq!(
                g[&format!("u_{axis}_V")],
                w[&format!("u_{axis}_V")],
                "period {k}"
            );
        }
        for (i, axis) in ["pitch", "yaw"].into_iter().enumerate() {
            let y: f64 = w[&format!("y_{axis}_rad")].parse().unwrap();
            let meas: f64 = g[&format!("meas_{axis}_rad")].parse().unwrap();
            let step = std::f64::consts::TAU / cpr[i];
            let quantised = (y / step).floor() * step;
            // The board's f32 angle of the count a quadrature counter holds at the plant's
            // angle, the last line crossed (f32 rounding only: 1e-6 rad is a thousandth of a
            // count).
            assert!(
                (meas - quantised).abs() < 1e-6,
                "period {k} {axis}: board {meas}, count of the run's angle {quantised}"
            );
        }
        let u: [f64; 2] = ["pitch", "yaw"].map(|a| g[&format!("u_{a}_V")].parse().unwrap());
        let at_limit = u[0].abs() >= 24.0 || u[1].abs() >= 15.0;
        assert_eq!(
            g["faults"],
            if at_limit { "SATURATED" } else { "" },
            "period {k}"
        );
        saturated += usize::from(at_limit);
    }
    assert!(saturated > 0 && saturated < got.len());
    assert!(stdout.contains("2,001 periods sent"), "{stdout}");
    assert!(stdout.contains("2,001 answered"), "{stdout}");
    assert!(
        stdout.contains(&format!("SATURATED on {saturated} periods"))
            || stdout.contains(&format!(
                "SATURATED on {},{:03} periods",
                saturated / 1000,
                saturated % 1000
            )),
        "{stdout}"
    );
    assert!(stdout.contains("the board is disarmed"), "{stdout}");
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(plot.contains("taskin-case1 on the trms with fuzzy (board telemetry)"));
    for f in [csv, svg] {
        std::fs::remove_file(f).unwrap();
    }
}

/// Ctrl-C in the middle of a run: the board is disarmed and stopped, what was recorded is
/// kept, and the summary says so. (TRAS, DILQRC: the other plant and its 10 ms period.)
#[test]
fn ctrl_c_disarms_and_stops_the_board() {
    let sim = SimBoard::start("dilqr", &[]);
    let csv = temp("dilqr.csv");
    let mut child = Command::new(BIN)
        .args(["board", "--unchecked", "--port", &sim.port, "--csv"])
        .arg(&csv)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Ctrl-C once the board is armed (the default TRAS scenario runs far longer than this).
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    while !line.starts_with("board: armed") {
        line.clear();
        assert!(stderr.read_line(&mut line).unwrap() > 0, "no 'armed' line");
    }
    std::thread::sleep(Duration::from_millis(500));
    nix::sys::signal::kill(
        nix::unistd::Pid::from_raw(child.id() as i32),
        nix::sys::signal::Signal::SIGINT,
    )
    .unwrap();
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{:?}: {stdout}", out.status);
    assert!(stdout.contains("stopped by Ctrl-C after"), "{stdout}");
    assert!(stdout.contains("the board is disarmed"), "{stdout}");
    let ended = sim.finish();
    assert!(ended.contains("session ended: Done"), "{ended}");
    let got = rows(&csv);
    assert!(got.len() > 10, "{} rows", got.len());
    assert!(got.iter().all(|r| r["state"] == "armed"));
    std::fs::remove_file(csv).unwrap();
}

/// A board on a rig that lies on its pitch stop at power-up (`[stops]`, `rest_angle`): the
/// rig file passes `board check` (which leaves the beam on its stop), the simulated rig rests
/// there by itself until armed, and the take-off the board records is the one `run --sensor
/// encoder` predicts from rest, command for command.
#[test]
fn a_board_on_a_resting_rig_records_the_predicted_take_off() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests");
    let dir = common::temp_dir("board-cli-resting");
    let rig = common::rig_file(
        &dir,
        "resting-trms.toml",
        "tests/rigs/resting-trms.toml",
        &[],
    );
    let rig = rig.to_str().unwrap();
    let scenario = format!("{root}/scenarios/take-off-trms.toml");
    let sim = SimBoard::start("lqr", &["--rig", rig]);
    let out = board(&["check", "--port", &sim.port, "--rig", rig, "--quiet"]);
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}{report}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        report.contains("pitch rest angle: ok: leaves its stop at"),
        "{report}"
    );
    sim.finish();
    let sim = SimBoard::start("lqr", &["--rig", rig]);
    let csv = temp("resting.csv");
    let common = [
        "--rig",
        rig,
        "--scenario-file",
        &scenario,
        "--duration",
        "1",
    ];
    let out = board(
        &[
            &[
                "--port",
                &sim.port,
                "--quiet",
                "--csv",
                csv.to_str().unwrap(),
            ][..],
            &common,
        ]
        .concat(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(sim.finish().contains("session ended: Done"));
    let got = rows(&csv);
    std::fs::remove_file(&csv).unwrap();
    let want = encoder_run_rows(
        "resting-run",
        &[&["--controller", "lqr"][..], &common].concat(),
    );
    assert_eq!(got.len(), 1001);
    assert_eq!(got.len(), want.len());
    // Armed on the stop: the first reading is the rest angle (the counters' zero).
    let first: f64 = got[0]["meas_pitch_rad"].parse().unwrap();
    assert_eq!(first as f32, -0.7_f32);
    for (k, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(g["u_pitch_V"], w["u_pitch_V"], "period {k}");
        assert_eq!(g["u_yaw_V"], w["u_yaw_V"], "period {k}");
    }
    let last: f64 = got[1000]["meas_pitch_rad"].parse().unwrap();
    assert!(last > -0.1, "off the stop and near level after 1 s: {last}");
}

/// Errors are one line: a port that does not exist, a board with another controller, a rig
/// file without a passed check (refused before the port is opened).
#[test]
fn board_errors_are_one_line() {
    let one_line = |out: Output| {
        assert!(!out.status.success());
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{err}");
        err
    };
    let err = one_line(board(&[
        "--port",
        "/dev/no-such-port",
        "--quiet",
        "--unchecked",
    ]));
    assert!(
        err.starts_with("error: opening serial port /dev/no-such-port"),
        "{err}"
    );

    // Without a rig file, or with one that has no record: refused, naming `board check`.
    let err = one_line(board(&["--port", "/dev/no-such-port", "--quiet"]));
    assert!(
        err.contains("no rig file") && err.contains("board check"),
        "{err}"
    );
    let dir = common::temp_dir("board-cli-unchecked");
    let rig = common::rig_file(&dir, "mine.toml", "rigs/taskin-quanser-2dof.toml", &[]);
    let rig = rig.to_str().unwrap();
    let err = one_line(board(&[
        "--port",
        "/dev/no-such-port",
        "--rig",
        rig,
        "--quiet",
    ]));
    assert!(
        err.contains("has no passed bring-up check")
            && err.contains(&format!("board check --port PORT --rig {rig}")),
        "{err}"
    );
    // A record of other constants (the yaw encoder rewired since): refused.
    let checked = std::fs::read_to_string(format!("{}.check", checked_trms())).unwrap();
    std::fs::write(format!("{rig}.check"), checked).unwrap();
    let text = std::fs::read_to_string(rig).unwrap();
    std::fs::write(
        rig,
        text.replacen(
            "reversed = [false, false]       #",
            "reversed = [false, true]       #",
            1,
        ),
    )
    .unwrap();
    let err = one_line(board(&[
        "--port",
        "/dev/no-such-port",
        "--rig",
        rig,
        "--quiet",
    ]));
    assert!(err.contains("changed since its bring-up check"), "{err}");

    let sim = SimBoard::start("fuzzy", &[]);
    let out = board(&[
        "--port",
        &sim.port,
        "--controller",
        "lqr",
        "--quiet",
        "--unchecked",
    ]);
    let err = one_line(out);
    assert!(err.contains("runs the Fuzzy controller, not Lqr"), "{err}");
    // Nothing was armed, so nothing stopped the simulated board: end it here.
    sim.kill();
}

/// A board built in fixed point: `board --arith fixed` arms it and records the commands that
/// `run --sensor encoder --arith fixed` predicts (bit for bit, as printed); a host that expects
/// `f32` is refused at arming with one line naming the number format, and nothing runs.
#[test]
fn board_arith_fixed_arms_a_fixed_point_board_and_only_that() {
    let sim = SimBoard::start("lqr", &["--arith", "fixed"]);
    let csv = temp("lqr-fixed.csv");
    let out = board(&[
        "--port",
        &sim.port,
        "--unchecked",
        "--arith",
        "fixed",
        "--duration",
        "1",
        "--csv",
        csv.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ended = sim.finish();
    assert!(ended.contains("session ended: Done"), "{ended}");
    let got = rows(&csv);
    let want = encoder_run_rows(
        "lqr-fixed-run",
        &["--controller", "lqr", "--arith", "fixed", "--duration", "1"],
    );
    assert_eq!(got.len(), 1001);
    assert_eq!(got.len(), want.len());
    for (k, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(g["state"], "armed", "period {k}");
        for axis in ["pitch", "yaw"] {
            let u = format!("u_{axis}_V");
            assert_eq!(g[&u], w[&u], "period {k}");
        }
    }
    std::fs::remove_file(csv).unwrap();

    // The check's record is of the rig's constants, not of the number format: the checked rig
    // file is admitted, and the board's arming refuses the f32 host.
    let sim = SimBoard::start("lqr", &["--arith", "fixed"]);
    let out = board(&[
        "--port",
        &sim.port,
        "--rig",
        checked_trms(),
        "--duration",
        "1",
        "--quiet",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("number format"), "{err}");
    sim.kill();
}
