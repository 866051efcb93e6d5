//! `run --sensor encoder`, `pil` and `hil` as a user runs them: the same JSON, byte for byte.
//!
//! The tests that start QEMU are `#[ignore]`d (they need `qemu-system-arm` and build the
//! firmware): `cargo test -p twinrotor-sim --test pil_cli -- --ignored` (CI does).
//!
//! The runs of one test that do not depend on each other run in parallel, one per CPU
//! ([`in_parallel`]): each run's QEMU and host process wait for each other in lockstep, so two
//! runs on two cores take the time of one.

mod common;
use common::{ok, sim};

use std::time::Duration;

use twinrotor_sim::controllers::ControllerPlant as _;
use twinrotor_sim::controllers::{Arithmetic, ControllerId};
use twinrotor_sim::pil::firmware::{Board, build_qemu_firmware, build_qemu_firmware_on};
use twinrotor_sim::pil::pin::in_parallel;
use twinrotor_sim::pil::{Plan, QemuConfig, QemuPty};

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
    let plan = Plan::new(ControllerId::Dilqr, None, None).unwrap();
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

/// Every controller on its plant's default scenario, whole (`taskin-case1`: 80,001 periods;
/// `tras-step`: 5,001): one of the TRMS scenarios the PIL tests choose
/// (`tests/tests/pil.rs`, `TRMS_PIL_SCENARIOS`).
#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_json_equals_run_sensor_encoder_json_for_every_controller() {
    // Build first, one at a time (the builds share the firmware's target directory).
    for kind in ControllerId::ALL {
        build_qemu_firmware(kind).unwrap_or_else(|e| panic!("{e}"));
    }
    let jobs = ControllerId::ALL
        .into_iter()
        .map(|kind| {
            Box::new(move || {
                let name = kind.name();
                let pil = ok(&["pil", "--controller", name, "--json"]);
                let encoder = ok(&["run", "--sensor", "encoder", "--controller", name, "--json"]);
                (name, pil, encoder)
            }) as Box<dyn FnOnce() -> _ + Send>
        })
        .collect();
    for (name, pil, encoder) in in_parallel(jobs) {
        assert_eq!(pil, encoder, "{name}");
    }
}

/// `hil --port` against the firmware's UART on QEMU's pseudo-terminal, the byte stream a board
/// gives, for every controller (and `hil --arith fixed` for the fixed-point fuzzy controller on
/// the Cortex-M3): the JSON of `run --sensor encoder`, byte for byte. QEMU is not
/// paused: the firmware repeats its Hello until `hil` opens the port. The pty moves about one
/// byte per QEMU main-loop pass (3–4 ms per period measured, against 0.02–0.07 ms on the
/// semihosting pipes), so each run is 301 periods: the `Hello` repeats, the arming, about 290
/// armed exchanges and `Stop` on the UART path, whose bytes the same session code decodes as
/// the pipes' frames; the whole scenarios run on the pipes (`pil`).
#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn hil_port_on_qemus_pty_equals_run_sensor_encoder_for_every_controller() {
    // The four `f32` builds on the Cortex-M4F, and the fixed-point fuzzy controller on the
    // Cortex-M3 (`hil --arith fixed`).
    let builds: Vec<_> = ControllerId::ALL
        .into_iter()
        .map(|kind| (kind, Arithmetic::F32, Board::Mps2An386))
        .chain([(ControllerId::Fuzzy, Arithmetic::Fixed, Board::Mps2An385)])
        .map(|(kind, arith, board)| {
            let elf = build_qemu_firmware_on(kind, arith, board).unwrap_or_else(|e| panic!("{e}"));
            (kind, arith, board, elf)
        })
        .collect();
    let jobs = builds
        .into_iter()
        .map(|(kind, arith, board, elf)| {
            Box::new(move || {
                let name = kind.name();
                // 301 periods: 0.3 s at 1 ms (TRMS), 3 s at 10 ms (TRAS).
                let duration = match kind.plant() {
                    twinrotor_sim::scenario::PlantKind::Trms => "0.3",
                    twinrotor_sim::scenario::PlantKind::Tras => "3",
                };
                let qemu = QemuConfig {
                    board,
                    ..QemuConfig::default()
                };
                let mut qemu = QemuPty::start(&qemu, &elf).unwrap();
                std::thread::sleep(Duration::from_millis(300));
                let common = [
                    "--controller",
                    name,
                    "--arith",
                    arith.name(),
                    "--duration",
                    duration,
                    "--json",
                ];
                // 5 s per frame: a shared machine can stall a run for longer than the default.
                let port = ["hil", "--port", qemu.path(), "--timeout-ms", "5000"];
                let hil = ok(&[&port[..], &common].concat());
                let exit = qemu.wait_exit(Duration::from_secs(5));
                let encoder = ok(&[&["run", "--sensor", "encoder"][..], &common].concat());
                (format!("{name} ({})", arith.name()), hil, encoder, exit)
            }) as Box<dyn FnOnce() -> _ + Send>
        })
        .collect();
    for (name, hil, encoder, exit) in in_parallel(jobs) {
        assert_eq!(hil, encoder, "{name}");
        // `Stop{DONE}` ended the firmware normally.
        assert_eq!(exit, Some(Some(0)), "{name}");
    }
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_rig_equals_run_sensor_encoder_on_the_same_rig_file() {
    // A lighter TRMS with another yaw encoder, as a user's rig file: the test suite's file
    // (`firmware-example/build-all.sh` builds the firmware from it, as `pil --rig` does).
    let rig = twinrotor_rig::Rig::paper(twinrotor_rig::PlantKind::Trms)
        .with_plant("m", 1.2)
        .unwrap();
    let mut rig = rig;
    rig.encoder.counts_per_rev = [4096, 2048];
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/rigs/lighter-trms.toml"
    );
    assert_eq!(twinrotor_rig::Rig::read(path.as_ref()), Ok(rig), "{path}");
    let common = ["--controller", "fuzzy", "--duration", "5", "--json"];
    let pil = ok(&[&["pil", "--check", "--rig", path][..], &common].concat());
    let encoder = ok(&[&["run", "--sensor", "encoder", "--rig", path][..], &common].concat());
    assert_eq!(pil, encoder);
    // The file made a difference: the paper's rig gives another run.
    let paper = ok(&[&["run", "--sensor", "encoder"][..], &common].concat());
    assert_ne!(encoder, paper);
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

/// `pil` outside a checkout (no `firmware-example/` in the current directory or above, no
/// `--firmware-dir`) and with a `--firmware-dir` that is not the firmware's: one line naming the
/// way out, non-zero exit, before QEMU or cargo is needed.
#[test]
fn pil_without_the_firmware_directory_is_one_line_error() {
    let outside = std::env::temp_dir().join(format!("twinrotor-no-fw-{}", std::process::id()));
    std::fs::create_dir_all(&outside).unwrap();
    let run = |extra: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_twinrotor-sim"))
            .args(["pil", "--controller", "lqr", "--duration", "0.01"])
            .args(extra)
            .current_dir(&outside)
            .env_remove("TWINROTOR_FIRMWARE_DIR")
            .output()
            .unwrap();
        assert!(!o.status.success());
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let err = run(&[]);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: no firmware-example/Cargo.toml in ")
            && err
                .trim_end()
                .ends_with("or a directory above it: pass --firmware ELF or --firmware-dir DIR"),
        "{err}"
    );
    let err = run(&["--firmware-dir", "."]);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.trim_end()
            .ends_with("has no Cargo.toml (not the firmware's directory): pass --firmware ELF or --firmware-dir DIR"),
        "{err}"
    );
    std::fs::remove_dir_all(&outside).unwrap();
}

/// One firmware build (`docs/your-own-rig.md` step 6): with `CARGO_TARGET_DIR` set (here a
/// directory of this test's own, so that nothing else builds there), the documented command
/// builds the firmware from a rig file, and `pil --rig FILE` after it runs the same cargo
/// command, which is fresh: it loads a byte-identical copy of that ELF, says so in one line
/// with the command, and no other build of the firmware binary appears in the target directory.
#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn the_documented_build_and_pil_rig_load_one_elf() {
    let root = std::fs::canonicalize(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).unwrap();
    let target_dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("one-firmware-build");
    let rig = "tests/rigs/lighter-trms.toml";
    let real_rig = root.join(rig);
    let args = [
        "build",
        "--release",
        "--manifest-path",
        "firmware-example/Cargo.toml",
        "--target",
        "thumbv7em-none-eabihf",
        "--features",
        "qemu,fuzzy,rig-file",
        "--bin",
        "twinrotor-firmware",
    ];
    let command = format!(
        "TWINROTOR_RIG={} cargo {}",
        real_rig.display(),
        args.join(" ")
    );
    // The documented command, as a user runs it from the repository root.
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = std::process::Command::new(cargo)
        .args(args)
        .env("TWINROTOR_RIG", &real_rig)
        .env("CARGO_TARGET_DIR", &target_dir)
        .env_remove("CARGO_BUILD_TARGET_DIR")
        .current_dir(&root)
        .status()
        .unwrap();
    assert!(status.success());
    let release = target_dir.join("thumbv7em-none-eabihf/release");
    let elf = release.join("twinrotor-firmware");
    // The firmware binary's builds: `deps/twinrotor_firmware-<hash>`, one per build unit.
    let builds = || {
        let mut found: Vec<_> = std::fs::read_dir(release.join("deps"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with("twinrotor_firmware-") && !n.contains('.'))
            .collect();
        found.sort();
        found
    };
    let before = (builds(), std::fs::read(&elf).unwrap());
    assert_eq!(before.0.len(), 1, "{:?}", before.0);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_twinrotor-sim"))
        .args([
            "pil",
            "--rig",
            rig,
            "--controller",
            "fuzzy",
            "--duration",
            "0.1",
        ])
        .env("CARGO_TARGET_DIR", &target_dir)
        .env_remove("CARGO_BUILD_TARGET_DIR")
        .env_remove("TWINROTOR_FIRMWARE_DIR")
        .current_dir(&root)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let copy = target_dir.join("pil/qemu-fuzzy-lighter-trms.elf");
    let line = format!(
        "pil: firmware {} (a copy of {}, built by `{command}`, fresh)",
        copy.display(),
        elf.display()
    );
    assert!(err.lines().any(|l| l == line), "want {line}\n{err}");
    let rig_file = twinrotor_rig::Rig::read(&real_rig).unwrap();
    let checksum =
        twinrotor_sim::pil::config_checksum(ControllerId::Fuzzy, Arithmetic::F32, &rig_file)
            .unwrap();
    let armed = format!("pil: armed with configuration checksum {checksum:#010x}");
    assert!(err.lines().any(|l| l == armed), "want {armed}\n{err}");
    assert_eq!((builds(), std::fs::read(&elf).unwrap()), before);
    assert_eq!(std::fs::read(&copy).unwrap(), before.1);
}

/// Live tuning's last step: gains changed on a running board (`sim-board`) are saved into
/// the rig file (`board --save-params`); the firmware built from it (`pil --rig` runs the
/// documented build) arms with the checksum the changed board reported, that is with the
/// same table, and its run equals `run --sensor encoder` on the saved rig (`--check`).
#[test]
#[ignore = "needs qemu-system-arm and the thumbv7em target"]
fn the_firmware_built_from_saved_parameters_flies_the_boards_last_table() {
    let root = std::fs::canonicalize(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).unwrap();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("saved-params");
    std::fs::create_dir_all(&dir).unwrap();
    let saved = dir.join("tuned-trms.toml");
    let board = common::SimBoard::start("lqr", &[]);
    let rig = root.join("rigs/taskin-quanser-2dof.toml");
    let o = sim(&[
        "board",
        "--unchecked",
        "--quiet",
        "--port",
        &board.port,
        "--rig",
        rig.to_str().unwrap(),
        "--scenario",
        "taskin-case1",
        "--duration",
        "1",
        "--set",
        "300:k0.th=30",
        "--set",
        "600:ff_gain=13.5",
        "--save-params",
        saved.to_str().unwrap(),
    ]);
    board.finish();
    assert!(o.status.success(), "{}", common::stderr(&o));
    let summary = common::stdout(&o);
    let checksum = summary
        .split("configuration checksum is ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .unwrap()
        .to_string();
    let pil = std::process::Command::new(env!("CARGO_BIN_EXE_twinrotor-sim"))
        .args(["pil", "--rig"])
        .arg(&saved)
        .args(["--controller", "lqr", "--duration", "0.5", "--check"])
        .current_dir(&root)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&pil.stderr);
    assert!(pil.status.success(), "{err}");
    let armed = format!("pil: armed with configuration checksum {checksum}");
    assert!(err.lines().any(|l| l == armed), "want {armed}\n{err}");
}
