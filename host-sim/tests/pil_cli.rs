//! `run --sensor encoder`, `pil` and `hil` as a user runs them: the same JSON, byte for byte.
//!
//! The tests that start QEMU are `#[ignore]`d (they need `qemu-system-arm` and build the
//! firmware): `cargo test -p twinrotor-sim --test pil_cli -- --ignored` (CI does).

use std::process::{Command, Output};
use std::time::Duration;

use twinrotor_sim::controllers::ControllerKind;
use twinrotor_sim::pil::firmware::build_qemu_firmware;
use twinrotor_sim::pil::{Plan, QemuConfig, QemuPty};

fn sim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_twinrotor-sim"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Standard output of a run that must succeed.
fn ok(args: &[&str]) -> String {
    let o = sim(args);
    assert!(
        o.status.success(),
        "twinrotor-sim {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn run_sensor_encoder_prints_the_runtime_prediction() {
    let encoder = ok(&[
        "run",
        "--sensor",
        "encoder",
        "--controller",
        "dilqr",
        "--json",
    ]);
    let plan = Plan::new(ControllerKind::Dilqr, None, None).unwrap();
    let (report, _) = plan.run_reference().unwrap();
    assert_eq!(encoder.trim_end(), report.to_json().to_string());
    // The ideal sensor (true angles and rates) is another run: the encoder run's counts are
    // quantised and its rates filtered.
    let ideal = ok(&["run", "--controller", "dilqr", "--json"]);
    assert_ne!(encoder, ideal);
    let settings = |json: &str| -> serde_json::Value {
        serde_json::from_str::<serde_json::Value>(json).unwrap()["settings"]["quantise"].clone()
    };
    assert_eq!(settings(&encoder), true);
    assert_eq!(settings(&ideal), false);
}

#[test]
fn run_sensor_encoder_rejects_options_the_runtime_fixes() {
    for args in [
        ["--noise", "0.01"],
        ["--dt", "0.002"],
        ["--inject", "stuck:1:0"],
    ] {
        let o = sim(&[&["run", "--sensor", "encoder"], &args[..]].concat());
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with(&format!(
                "error: {} cannot be combined with --sensor encoder",
                args[0]
            )),
            "{err}"
        );
    }
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_json_equals_run_sensor_encoder_json_for_every_controller() {
    for kind in ControllerKind::ALL {
        let name = kind.name();
        let pil = ok(&["pil", "--controller", name, "--json"]);
        let encoder = ok(&["run", "--sensor", "encoder", "--controller", name, "--json"]);
        assert_eq!(pil, encoder, "{name}");
    }
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn hil_port_on_qemus_pty_equals_run_sensor_encoder() {
    let elf = build_qemu_firmware(ControllerKind::Dilqr).unwrap_or_else(|e| panic!("{e}"));
    // QEMU is not paused: the firmware repeats its Hello until `hil` opens the port.
    let mut qemu = QemuPty::start(&QemuConfig::default(), &elf).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let hil = ok(&[
        "hil",
        "--port",
        qemu.path(),
        "--controller",
        "dilqr",
        "--json",
    ]);
    let encoder = ok(&[
        "run",
        "--sensor",
        "encoder",
        "--controller",
        "dilqr",
        "--json",
    ]);
    assert_eq!(hil, encoder);
    assert_eq!(qemu.wait_exit(Duration::from_secs(5)), Some(Some(0)));
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_rig_equals_run_sensor_encoder_on_the_same_rig_file() {
    // A lighter TRMS with another yaw encoder, as a user's rig file.
    let rig = twinrotor_rig::Rig::paper(twinrotor_rig::PlantKind::Trms)
        .with_plant("m", 1.2)
        .unwrap();
    let mut rig = rig;
    rig.encoder.counts_per_rev = [4096, 2048];
    let file = std::env::temp_dir().join(format!("twinrotor-pil-cli-{}.toml", std::process::id()));
    std::fs::write(&file, rig.to_toml()).unwrap();
    let path = file.to_str().unwrap();
    let common = ["--controller", "fuzzy", "--duration", "5", "--json"];
    let pil = ok(&[&["pil", "--check", "--rig", path][..], &common].concat());
    let encoder = ok(&[&["run", "--sensor", "encoder", "--rig", path][..], &common].concat());
    assert_eq!(pil, encoder);
    // The file made a difference: the paper's rig gives another run.
    let paper = ok(&[&["run", "--sensor", "encoder"][..], &common].concat());
    assert_ne!(encoder, paper);
    let _ = std::fs::remove_file(file);
}

/// The fixed-point fuzzy controller on the FPU-less board (Cortex-M3, `mps2-an385`, firmware
/// for thumbv7m-none-eabi): `pil --board mps2-an385 --arith fixed --json` equals `run --sensor
/// encoder --arith fixed --json` byte for byte (`--check`: every command bit-identical too),
/// and differs from the `f32` controller's run.
#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_fixed_on_the_cortex_m3_equals_run_sensor_encoder_arith_fixed() {
    let common = ["--controller", "fuzzy", "--arith", "fixed", "--json"];
    let pil = ok(&[&["pil", "--check", "--board", "mps2-an385"][..], &common].concat());
    let encoder = ok(&[&["run", "--sensor", "encoder"][..], &common].concat());
    assert_eq!(pil, encoder);
    let float = ok(&[
        "run",
        "--sensor",
        "encoder",
        "--controller",
        "fuzzy",
        "--json",
    ]);
    assert_ne!(encoder, float);
}
