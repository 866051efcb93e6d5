//! `twinrotor-sim board check` end to end against `sim-board` on a pseudo-terminal, without
//! hardware: the firmware is built from one rig file (`--rig`), the simulated rig is another
//! (`--true-rig`), which differs from it by one fault. The check must fail and name the key of
//! the rig file it was given that puts it right, with the value the fault implies (a reversed
//! flag, the true counts per revolution, the true rest angle): the expectations follow from the
//! faults put in, never from the check's own model.
//!
//! The rigs, each as a real one lies at power-up: the Quanser TRMS on its lower pitch stop
//! (`tests/rigs/resting-trms.toml`: gravity and the stop make every sign measurable), the
//! INTECO TRAS hanging free at its gravity equilibrium (`tests/rigs/hanging-tras.toml`: its
//! signs are known only up to one common sign) and the TRAS on a lower vertical stop
//! (`tests/rigs/resting-tras.toml`).

mod common;
use common::{SimBoard, rig_file, temp_dir};

use std::path::Path;
use std::process::Command;
use std::time::Instant;

const BIN: &str = env!("CARGO_BIN_EXE_twinrotor-sim");
const TRMS: &str = "tests/rigs/resting-trms.toml";
const TRAS: &str = "tests/rigs/hanging-tras.toml";
const RESTING_TRAS: &str = "tests/rigs/resting-tras.toml";
const ENCODERS: &str = "reversed = [false, false]       #";
const MOTORS: &str = "reversed = [false, false]   #";

/// What a check ended with.
struct Outcome {
    passed: bool,
    stdout: String,
    stderr: String,
    wall_s: f64,
}

/// `board check` of a board built from `belief` on the simulated rig `truth`.
fn check(controller: &str, belief: &Path, truth: &Path) -> Outcome {
    let (belief, truth) = (belief.to_str().unwrap(), truth.to_str().unwrap());
    let sim = SimBoard::start(controller, &["--rig", belief, "--true-rig", truth]);
    let started = Instant::now();
    let out = Command::new(BIN)
        .args([
            "board", "check", "--port", &sim.port, "--rig", belief, "--quiet",
        ])
        .output()
        .unwrap();
    let wall_s = started.elapsed().as_secs_f64();
    let ended = sim.finish();
    assert!(ended.contains("session ended: Done"), "{ended}");
    Outcome {
        passed: out.status.success(),
        stdout: String::from_utf8(out.stdout).unwrap(),
        stderr: String::from_utf8(out.stderr).unwrap(),
        wall_s,
    }
}

/// One row of the table: a fault of one axis, put into the simulated rig (or, for a rest
/// angle the rig cannot rest at, into the rig file), and the fix the check must name (`None`:
/// nothing to find, the check passes).
struct Case {
    plant: &'static str,
    /// A TRAS on its stop (`resting-tras.toml`), not hanging free.
    resting: bool,
    axis: &'static str,
    fault: &'static str,
    truth: Vec<(&'static str, &'static str)>,
    belief: Vec<(&'static str, &'static str)>,
    fix: Option<&'static str>,
}

fn case(
    plant: &'static str,
    axis: &'static str,
    fault: &'static str,
    truth: &[(&'static str, &'static str)],
    fix: Option<&'static str>,
) -> Case {
    Case {
        plant,
        resting: false,
        axis,
        fault,
        truth: truth.to_vec(),
        belief: Vec::new(),
        fix,
    }
}

/// The faults every rig gets: each encoder and motor reversed, each encoder with ×4 and ÷4
/// the counts (`counts` is the rig file's line, `cpr` its values).
fn common_faults(plant: &'static str, counts: &'static str, cpr: [u32; 2]) -> Vec<Case> {
    let axes: [&'static str; 2] = match plant {
        "trms" => ["pitch", "yaw"],
        _ => ["horizontal", "vertical"],
    };
    let leak = |s: String| -> &'static str { Box::leak(s.into_boxed_str()) };
    let mut all = Vec::new();
    for (i, axis) in axes.into_iter().enumerate() {
        let flags = |n| {
            if n == 0 {
                "[true, false]"
            } else {
                "[false, true]"
            }
        };
        let encoder = leak(format!("reversed = {}       #", flags(i)));
        let motor = leak(format!("reversed = {}   #", flags(i)));
        all.push(case(
            plant,
            axis,
            "encoder reversed",
            &[(ENCODERS, encoder)],
            Some(leak(format!("set [encoder] reversed[{i}] = true"))),
        ));
        all.push(case(
            plant,
            axis,
            "motor reversed",
            &[(MOTORS, motor)],
            Some(leak(format!("set [actuator] reversed[{i}] = true"))),
        ));
        for (name, factor) in [("counts ×4", 4.0), ("counts ÷4", 0.25)] {
            let mut c = cpr;
            c[i] = (f64::from(c[i]) * factor) as u32;
            let line = leak(format!("counts_per_rev = [{}, {}]", c[0], c[1]));
            all.push(case(
                plant,
                axis,
                name,
                &[(counts, line)],
                Some(leak(format!(
                    "set [encoder] counts_per_rev[{i}] = {}",
                    c[i]
                ))),
            ));
        }
    }
    all
}

fn cases() -> Vec<Case> {
    let mut all = common_faults("trms", "counts_per_rev = [4096, 8192]", [4096, 8192]);
    // The beam rests on its lower stop, 0.3 rad lower than the rig file says.
    all.push(case(
        "trms",
        "pitch",
        "rest angle −0.3 rad (on its stop)",
        &[
            ("rest_angle = [-0.7, 0.0]", "rest_angle = [-1.0, 0.0]"),
            ("pitch = [-0.7, 0.7]", "pitch = [-1.0, 0.7]"),
        ],
        Some("set [encoder] rest_angle[0] = -1.00"),
    ));
    // No gravity on the yaw: its zero is where the board powered up, whatever the file says.
    all.push(case(
        "trms",
        "yaw",
        "rest angle +0.3 rad",
        &[("rest_angle = [-0.7, 0.0]", "rest_angle = [-0.7, 0.3]")],
        None,
    ));
    all.extend(common_faults(
        "tras",
        "counts_per_rev = [4096, 4096]",
        [4096, 4096],
    ));
    all.push(case(
        "tras",
        "horizontal",
        "rest angle +0.3 rad",
        &[("rest_angle = [0.0, -0.4911]", "rest_angle = [0.3, -0.4911]")],
        None,
    ));
    // A beam that hangs free rests at its gravity equilibrium: a rest angle 0.3 rad off is the
    // rig file's (its model's beam falls from there), and the fix is the equilibrium, within
    // the 0.02 rad the model's slow azimuth spin after the fall moves it.
    all.push(Case {
        belief: vec![("rest_angle = [0.0, -0.4911]", "rest_angle = [0.0, -0.7911]")],
        ..case(
            "tras",
            "vertical",
            "rest angle −0.3 rad (hanging free)",
            &[],
            Some("set [encoder] rest_angle[1] = -0.5"),
        )
    });
    // On its lower stop, 0.3 rad higher than the rig file says: gravity presses it harder than
    // the main rotor's pulse can lift, where the model's beam lifts.
    let mut resting = common_faults("tras", "counts_per_rev = [4096, 4096]", [4096, 4096]);
    resting.push(case(
        "tras",
        "vertical",
        "rest angle +0.3 rad (on its stop)",
        &[
            ("rest_angle = [0.0, -0.3]", "rest_angle = [0.0, 0.0]"),
            ("vertical = [-0.3, 1.0]", "vertical = [0.0, 1.0]"),
        ],
        Some("set [encoder] rest_angle[1]"),
    ));
    for c in &mut resting {
        c.resting = true;
    }
    all.extend(resting);
    all
}

/// The fault × axis table: every case checked at once (each pair of processes mostly waits for
/// the host's clock), then each outcome held against its case; the table is printed.
#[test]
fn each_fault_is_found_and_the_key_to_fix_is_named() {
    let dir = temp_dir("board-check-table");
    let cases = cases();
    let outcomes: Vec<Outcome> = std::thread::scope(|s| {
        let runs: Vec<_> = cases
            .iter()
            .enumerate()
            .map(|(n, c)| {
                let dir = &dir;
                s.spawn(move || {
                    let (rig, controller) = match (c.plant, c.resting) {
                        ("trms", _) => (TRMS, "lqr"),
                        (_, false) => (TRAS, "ccpid"),
                        (_, true) => (RESTING_TRAS, "ccpid"),
                    };
                    let belief = rig_file(dir, &format!("{n}-belief.toml"), rig, &c.belief);
                    let truth = rig_file(dir, &format!("{n}-truth.toml"), rig, &c.truth);
                    check(controller, &belief, &truth)
                })
            })
            .collect();
        runs.into_iter().map(|r| r.join().unwrap()).collect()
    });
    let mut table = String::from("| rig | axis | fault | result |\n|---|---|---|---|\n");
    let mut wrong = Vec::new();
    for (c, o) in cases.iter().zip(&outcomes) {
        let last = o.stderr.lines().last().unwrap_or_default();
        let result = match (c.fix, o.passed) {
            (None, true) => "passes (nothing to find)".to_string(),
            (Some(fix), false) if o.stderr.lines().count() == 1 && last.contains(fix) => {
                format!("named: `{fix}`")
            }
            _ => {
                wrong.push(format!(
                    "{} {} {}: {}\n{}",
                    c.plant, c.axis, c.fault, o.stderr, o.stdout
                ));
                "MISSED".to_string()
            }
        };
        let rig = match (c.plant, c.resting) {
            ("trms", _) => "resting TRMS",
            (_, false) => "hanging TRAS",
            (_, true) => "resting TRAS",
        };
        table += &format!("| {rig} | {} | {} | {result} |\n", c.axis, c.fault);
    }
    eprintln!("{table}");
    let walls: Vec<f64> = outcomes.iter().map(|o| o.wall_s).collect();
    eprintln!(
        "wall time of one check: {:.1} to {:.1} s",
        walls.iter().copied().fold(f64::INFINITY, f64::min),
        walls.iter().copied().fold(0.0, f64::max)
    );
    assert!(wrong.is_empty(), "{}", wrong.join("\n\n"));
}

/// The right rig passes: one line per axis and item, the verdict, and the record next to the
/// rig file, which `board` then arms (and arms no other copy of the file).
#[test]
fn the_right_rig_passes_and_is_recorded_for_board() {
    let dir = temp_dir("board-check-pass");
    for (rig, controller, axes) in [
        (TRMS, "fuzzy", ["pitch", "yaw"]),
        (TRAS, "ccpid", ["horizontal", "vertical"]),
    ] {
        let file = rig_file(&dir, &format!("{controller}.toml"), rig, &[]);
        let o = check(controller, &file, &file);
        assert!(o.passed && o.stderr.is_empty(), "{}{}", o.stderr, o.stdout);
        let lines: Vec<&str> = o.stdout.lines().collect();
        for axis in axes {
            for item in [
                "encoder direction",
                "motor polarity",
                "counts per revolution",
                "rest angle",
                "dead band",
            ] {
                let prefix = format!("{axis} {item}: ");
                assert_eq!(
                    lines.iter().filter(|l| l.starts_with(&prefix)).count(),
                    1,
                    "{prefix}: {}",
                    o.stdout
                );
            }
        }
        assert!(o.stdout.contains("\nsafe to arm: yes"), "{}", o.stdout);
        let record = std::fs::read_to_string(format!("{}.check", file.display())).unwrap();
        assert!(record.contains("rig_constants_checksum = \"0x"), "{record}");
        eprintln!("{rig}: one board check took {:.1} s", o.wall_s);

        let sim = SimBoard::start(controller, &["--rig", file.to_str().unwrap()]);
        let out = Command::new(BIN)
            .args([
                "board",
                "--port",
                &sim.port,
                "--rig",
                file.to_str().unwrap(),
                "--duration",
                "0.2",
                "--quiet",
            ])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(sim.finish().contains("session ended: Done"));
    }
}

/// A rig file without `[check]` builds a firmware that refuses every pulse: the check says so
/// in one line before touching the board, and a board built without it refuses the pulse.
#[test]
fn a_rig_file_without_check_is_refused_in_one_line() {
    let dir = temp_dir("board-check-nocheck");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../",
        "rigs/taskin-quanser-2dof.toml"
    ))
    .unwrap();
    let start = text.find("\n[check]").unwrap();
    let end = start + 1 + text[start + 1..].find("\n[").unwrap();
    let file = dir.join("nocheck.toml");
    std::fs::write(&file, format!("{}{}", &text[..start], &text[end..])).unwrap();
    let out = Command::new(BIN)
        .args([
            "board",
            "check",
            "--port",
            "/dev/no-such-port",
            "--rig",
            file.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("has no [check] table"), "{err}");

    // The board built from it refuses the pulse: one line, motors off, nothing recorded.
    let with = rig_file(&dir, "with.toml", TRMS, &[]);
    let sim = SimBoard::start("fuzzy", &["--rig", file.to_str().unwrap()]);
    let out = Command::new(BIN)
        .args([
            "board",
            "check",
            "--port",
            &sim.port,
            "--rig",
            with.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("has no bring-up check"), "{err}");
    assert!(!dir.join("with.toml.check").exists());
    sim.finish();
}
