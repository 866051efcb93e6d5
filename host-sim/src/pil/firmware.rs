//! Building the firmware ELF that a PIL run loads into QEMU.

use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use super::error::PilError;
use twinrotor_rig::Rig;

use crate::controllers::ControllerKind;

/// The firmware's target triple.
pub const TARGET: &str = "thumbv7em-none-eabihf";

/// The environment variable that names the rig file the firmware's build script reads.
pub const RIG_VARIABLE: &str = "TWINROTOR_RIG";

/// `firmware-example/` of this checkout (found from this crate's source location).
pub fn firmware_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("firmware-example")
}

/// Where [`build_qemu_firmware`] leaves the ELF for `kind`.
pub fn qemu_elf_path(kind: ControllerKind) -> PathBuf {
    firmware_dir()
        .join("target")
        .join("pil")
        .join(format!("qemu-{}.elf", kind.name()))
}

/// One build at a time: the controllers share the firmware's target directory, and each build
/// overwrites its output ELF until it is copied away.
static BUILD_LOCK: Mutex<()> = Mutex::new(());

/// Build the `qemu` board firmware with controller `kind` (release, LTO) and return the path of
/// a copy of its ELF that later builds do not overwrite.
///
/// Runs `cargo build --release --manifest-path firmware-example/Cargo.toml --target
/// thumbv7em-none-eabihf --features qemu,<controller>` with the firmware's own target
/// directory; a fresh build is a no-op of ~0.3 s.
pub fn build_qemu_firmware(kind: ControllerKind) -> Result<PathBuf, PilError> {
    build(
        "twinrotor-firmware",
        &format!("qemu,{}", kind.name()),
        &qemu_elf_path(kind),
        None,
    )
}

/// [`build_qemu_firmware`] from rig `rig`: the paper's rig builds as there; any other is
/// written to `firmware-example/target/pil/rig-<hash>.toml` and handed to the build script in
/// `TWINROTOR_RIG`, and the ELF is `qemu-<controller>-<hash>.elf`.
pub fn build_qemu_firmware_for(kind: ControllerKind, rig: &Rig) -> Result<PathBuf, PilError> {
    if *rig == crate::rig::paper(kind.plant()) {
        return build_qemu_firmware(kind);
    }
    let text = rig.to_toml();
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    text.hash(&mut hasher);
    let tag = format!("{:016x}", hasher.finish());
    let pil = firmware_dir().join("target").join("pil");
    std::fs::create_dir_all(&pil)
        .map_err(|e| PilError::Build(format!("cannot create {}: {e}", pil.display())))?;
    let file = pil.join(format!("rig-{tag}.toml"));
    std::fs::write(&file, text)
        .map_err(|e| PilError::Build(format!("cannot write {}: {e}", file.display())))?;
    build(
        "twinrotor-firmware",
        &format!("qemu,{}", kind.name()),
        &pil.join(format!("qemu-{}-{tag}.elf", kind.name())),
        Some(&file),
    )
}

/// Build the `bench` binary (instructions per controller step, run it with `-icount shift=0`)
/// and return the path of a copy of its ELF.
pub fn build_qemu_bench() -> Result<PathBuf, PilError> {
    let copy = firmware_dir()
        .join("target")
        .join("pil")
        .join("qemu-bench.elf");
    build("bench", "qemu", &copy, None)
}

/// `cargo build` one firmware binary; `rig_file` is its `TWINROTOR_RIG` (none: the papers').
fn build(
    bin: &str,
    features: &str,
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
        .args(["--target", TARGET])
        .arg("--target-dir")
        .arg(&target_dir)
        .args(["--no-default-features", "--features"])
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
    let built = target_dir.join(TARGET).join("release").join(bin);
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
