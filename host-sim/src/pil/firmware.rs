//! Building the firmware ELF that a PIL run loads into QEMU.

use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use super::error::PilError;
use twinrotor_rig::Rig;

use crate::controllers::ControllerPlant as _;
use crate::controllers::{Arithmetic, ControllerId};

/// The firmware's target triple on the default board ([`Board::Mps2An386`]).
pub const TARGET: &str = "thumbv7em-none-eabihf";

/// The QEMU boards a PIL run can use: the same CMSDK UART0 and memory map, so the same
/// firmware (`--features qemu`), built for the board's core.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Board {
    /// `mps2-an386`: Cortex-M4F (FPU), firmware for `thumbv7em-none-eabihf`.
    #[default]
    #[value(name = "mps2-an386")]
    Mps2An386,
    /// `mps2-an385`: Cortex-M3 (no FPU), firmware for `thumbv7m-none-eabi`: `f32` in software,
    /// the board for the fixed-point controllers
    /// (`docs/fixed-point.md` §In the simulator and in the loop).
    #[value(name = "mps2-an385")]
    Mps2An385,
}

impl Board {
    /// QEMU's machine name.
    pub fn machine(self) -> &'static str {
        match self {
            Self::Mps2An386 => "mps2-an386",
            Self::Mps2An385 => "mps2-an385",
        }
    }

    /// QEMU's `-cpu`.
    pub fn cpu(self) -> &'static str {
        match self {
            Self::Mps2An386 => "cortex-m4",
            Self::Mps2An385 => "cortex-m3",
        }
    }

    /// The firmware's target triple.
    pub fn target(self) -> &'static str {
        match self {
            Self::Mps2An386 => TARGET,
            Self::Mps2An385 => "thumbv7m-none-eabi",
        }
    }
}

/// The environment variable that names the rig file the firmware's build script reads.
pub const RIG_VARIABLE: &str = "TWINROTOR_RIG";

/// `firmware-example/` of this checkout (found from this crate's source location).
pub fn firmware_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("firmware-example")
}

/// Where [`build_qemu_firmware`] leaves the ELF for `kind`.
pub fn qemu_elf_path(kind: ControllerId) -> PathBuf {
    qemu_elf_path_on(kind, Arithmetic::F32, Board::default())
}

/// Where [`build_qemu_firmware_on`] leaves the ELF for `kind` in `arith` on `board` (the
/// default board's `f32` build keeps its name, `qemu-<controller>.elf`).
pub fn qemu_elf_path_on(kind: ControllerId, arith: Arithmetic, board: Board) -> PathBuf {
    let name = match (arith, board) {
        (Arithmetic::F32, Board::Mps2An386) => format!("qemu-{}.elf", kind.name()),
        _ => format!(
            "qemu-{}-{}-{}.elf",
            board.machine(),
            kind.name(),
            arith.name()
        ),
    };
    firmware_dir().join("target").join("pil").join(name)
}

/// One build at a time: the controllers share the firmware's target directory, and each build
/// overwrites its output ELF until it is copied away.
static BUILD_LOCK: Mutex<()> = Mutex::new(());

/// The firmware's cargo features for `kind` in `arith` (`fixed` selects the fixed-point
/// controller).
fn features(kind: ControllerId, arith: Arithmetic) -> String {
    match arith {
        Arithmetic::F32 => format!("qemu,{}", kind.name()),
        Arithmetic::Fixed => format!("qemu,{},fixed", kind.name()),
    }
}

/// Build the `qemu` board firmware with controller `kind` (release, LTO) and return the path of
/// a copy of its ELF that later builds do not overwrite.
///
/// Runs `cargo build --release --manifest-path firmware-example/Cargo.toml --target
/// thumbv7em-none-eabihf --features qemu,<controller>` with the firmware's own target
/// directory; a fresh build is a no-op of ~0.3 s.
pub fn build_qemu_firmware(kind: ControllerId) -> Result<PathBuf, PilError> {
    build_qemu_firmware_on(kind, Arithmetic::F32, Board::default())
}

/// [`build_qemu_firmware`] in number format `arith` for `board` (its target triple; `fixed`
/// adds the firmware's `fixed` feature), from the paper's rig.
pub fn build_qemu_firmware_on(
    kind: ControllerId,
    arith: Arithmetic,
    board: Board,
) -> Result<PathBuf, PilError> {
    build(
        "twinrotor-firmware",
        &features(kind, arith),
        board.target(),
        &qemu_elf_path_on(kind, arith, board),
        None,
    )
}

/// [`build_qemu_firmware_on`] from rig `rig`: the paper's rig builds as there; any other is
/// written to `firmware-example/target/pil/rig-<hash>.toml` (left as it is when it already
/// holds this rig, so that a built firmware stays fresh) and built from that file by
/// [`build_qemu_firmware_from`].
pub fn build_qemu_firmware_for(
    kind: ControllerId,
    arith: Arithmetic,
    board: Board,
    rig: &Rig,
) -> Result<PathBuf, PilError> {
    if *rig == crate::rig::paper(kind.plant()) {
        return build_qemu_firmware_on(kind, arith, board);
    }
    let text = rig.to_toml();
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    text.hash(&mut hasher);
    let tag = format!("{:016x}", hasher.finish());
    let pil = firmware_dir().join("target").join("pil");
    std::fs::create_dir_all(&pil)
        .map_err(|e| PilError::Build(format!("cannot create {}: {e}", pil.display())))?;
    let file = pil.join(format!("rig-{tag}.toml"));
    if std::fs::read_to_string(&file).ok().as_deref() != Some(text.as_str()) {
        std::fs::write(&file, text)
            .map_err(|e| PilError::Build(format!("cannot write {}: {e}", file.display())))?;
    }
    build_qemu_firmware_from(kind, arith, board, &file)
}

/// [`build_qemu_firmware_on`] from the rig file `file`: its real path in `TWINROTOR_RIG`,
/// with the firmware's `rig-file` feature (a build unit of its own: building it leaves the
/// paper rig's build of the controller fresh, and the other way round); the ELF is
/// [`qemu_elf_path_on`]'s name ending in `-<file stem>.elf`.
///
/// `firmware-example/build-all.sh` builds the test suite's rig files (`tests/rigs/`) by the same
/// command, so that the PIL tests find them built.
pub fn build_qemu_firmware_from(
    kind: ControllerId,
    arith: Arithmetic,
    board: Board,
    file: &Path,
) -> Result<PathBuf, PilError> {
    let file = std::fs::canonicalize(file)
        .map_err(|e| PilError::Build(format!("rig file {}: {e}", file.display())))?;
    let stem = file
        .file_stem()
        .map_or_else(|| "rig".into(), |s| s.to_string_lossy());
    let elf = qemu_elf_path_on(kind, arith, board).with_extension("");
    let elf = PathBuf::from(format!("{}-{stem}.elf", elf.display()));
    build(
        "twinrotor-firmware",
        &format!("{},rig-file", features(kind, arith)),
        board.target(),
        &elf,
        Some(&file),
    )
}

/// Where [`build_nucleo_emulated`] leaves the ELF for `kind`.
pub fn nucleo_emulated_elf_path(kind: ControllerId) -> PathBuf {
    firmware_dir()
        .join("target")
        .join("pil")
        .join(format!("nucleo-emulated-{}.elf", kind.name()))
}

/// Build the NUCLEO-F401RE's `hil` firmware for QEMU's `netduinoplus2` (features
/// `stm32f4,hil,emulated,<controller>`: the board's RTIC application with the clock tree left
/// on the HSI, `firmware-example/src/stm32f4.rs`) and return the path of a copy of its ELF.
/// `firmware-example/build-all.sh` builds the same four.
pub fn build_nucleo_emulated(kind: ControllerId) -> Result<PathBuf, PilError> {
    build(
        "twinrotor-firmware",
        &format!("stm32f4,hil,emulated,{}", kind.name()),
        TARGET,
        &nucleo_emulated_elf_path(kind),
        None,
    )
}

/// Build the `bench` binary (instructions per controller step, run it with `-icount shift=0`)
/// and return the path of a copy of its ELF.
pub fn build_qemu_bench() -> Result<PathBuf, PilError> {
    let copy = firmware_dir()
        .join("target")
        .join("pil")
        .join("qemu-bench.elf");
    build("bench", "qemu", TARGET, &copy, None)
}

/// `cargo build` one firmware binary; `rig_file` is its `TWINROTOR_RIG` (none: the papers').
fn build(
    bin: &str,
    features: &str,
    target: &str,
    copy: &Path,
    rig_file: Option<&Path>,
) -> Result<PathBuf, PilError> {
    let dir = firmware_dir();
    let manifest = dir.join("Cargo.toml");
    if !manifest.is_file() {
        return Err(PilError::Build(format!(
            "{} not found: pass --firmware ELF",
            manifest.display()
        )));
    }
    let target_dir = dir.join("target");
    let _guard = BUILD_LOCK
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut command = Command::new(cargo);
    match rig_file {
        Some(file) => command.env(RIG_VARIABLE, file),
        // Not a value inherited from the caller's environment: the papers' rigs.
        None => command.env_remove(RIG_VARIABLE),
    };
    let output = command
        .current_dir(&dir)
        .args(["build", "--release", "--quiet", "--bin", bin])
        .arg("--manifest-path")
        .arg(&manifest)
        .args(["--target", target])
        .arg("--target-dir")
        .arg(&target_dir)
        // `--features` alone, as build-all.sh and a plain `cargo build --features` give it: with
        // `--no-default-features` the feature set lacks "default" (empty as it is), which makes
        // another build unit, and every firmware build-all.sh made would be built again here.
        .arg("--features")
        .arg(features)
        // The workspace's target directory must not capture the firmware build.
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("CARGO_BUILD_TARGET_DIR")
        .output()
        .map_err(|e| PilError::Build(format!("cannot run cargo: {e}")))?;
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let tail: Vec<_> = stderr.lines().rev().take(20).collect();
        let tail: Vec<_> = tail.into_iter().rev().collect();
        return Err(PilError::Build(format!(
            "cargo build --bin {bin} --features {features} failed ({}):\n{}",
            output.status,
            tail.join("\n")
        )));
    }
    let built = target_dir.join(target).join("release").join(bin);
    if let Some(parent) = copy.parent() {
        std::fs::create_dir_all(parent)
            .map_err(|e| PilError::Build(format!("cannot create {}: {e}", parent.display())))?;
    }
    std::fs::copy(&built, copy).map_err(|e| {
        PilError::Build(format!(
            "cannot copy {} to {}: {e}",
            built.display(),
            copy.display()
        ))
    })?;
    Ok(copy.to_path_buf())
}
