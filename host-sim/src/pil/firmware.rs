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

/// The environment variable that names the firmware's directory (`firmware-example/`) when
/// `--firmware-dir` does not.
pub const FIRMWARE_DIR_VARIABLE: &str = "TWINROTOR_FIRMWARE_DIR";

/// The binary a PIL run loads.
const FIRMWARE_BIN: &str = "twinrotor-firmware";

/// The firmware's cargo workspace (`firmware-example/`, found at run time) and the target
/// directory cargo builds it into.
///
/// The target directory is cargo's own answer (`cargo metadata`) for the firmware's manifest,
/// asked from the current directory with the caller's environment: `CARGO_TARGET_DIR` or
/// `CARGO_BUILD_TARGET_DIR` when set, else `firmware-example/target` (the firmware is a
/// workspace of its own). A build by [`FirmwareWorkspace::build`] is the command a user types
/// in the same shell, so the two find the same ELF.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FirmwareWorkspace {
    /// `firmware-example/`, as found (relative to the current directory when found there).
    dir: PathBuf,
    /// Cargo's target directory for it (absolute).
    target_dir: PathBuf,
}

/// The first `firmware-example/` with a `Cargo.toml` in `start` or a directory above it.
fn search_upward(start: &Path) -> Option<PathBuf> {
    start
        .ancestors()
        .map(|dir| dir.join("firmware-example"))
        .find(|dir| dir.join("Cargo.toml").is_file())
}

/// `path` relative to `base` when it lies below it (as a user would type it), else as it is.
fn shown_from(path: &Path, base: &Path) -> PathBuf {
    match path.strip_prefix(base) {
        Ok(rest) if !rest.as_os_str().is_empty() => rest.to_path_buf(),
        _ => path.to_path_buf(),
    }
}

impl FirmwareWorkspace {
    /// The firmware's workspace: `dir` if given, else `$TWINROTOR_FIRMWARE_DIR` if set, else
    /// the first `firmware-example/` with a `Cargo.toml` from the current directory upward.
    /// An error (one line) if there is none, or if cargo cannot read its manifest.
    pub fn find(dir: Option<&Path>) -> Result<Self, PilError> {
        let hint = "pass --firmware ELF or --firmware-dir DIR";
        let dir = match dir
            .map(Path::to_path_buf)
            .or_else(|| std::env::var_os(FIRMWARE_DIR_VARIABLE).map(PathBuf::from))
            .filter(|d| !d.as_os_str().is_empty())
        {
            Some(dir) => {
                if !dir.join("Cargo.toml").is_file() {
                    return Err(PilError::Config(format!(
                        "{} has no Cargo.toml (not the firmware's directory): {hint}",
                        dir.display()
                    )));
                }
                dir
            }
            None => {
                let cwd = std::env::current_dir().map_err(|e| {
                    PilError::Config(format!("cannot read the current directory: {e}"))
                })?;
                let found = search_upward(&cwd).ok_or_else(|| {
                    PilError::Config(format!(
                        "no firmware-example/Cargo.toml in {} or a directory above it: {hint}",
                        cwd.display()
                    ))
                })?;
                shown_from(&found, &cwd)
            }
        };
        let target_dir = target_dir_of(&dir.join("Cargo.toml"))?;
        Ok(Self { dir, target_dir })
    }

    /// `firmware-example/`.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Cargo's target directory of the firmware builds.
    pub fn target_dir(&self) -> &Path {
        &self.target_dir
    }

    /// `<target directory>/pil/`: the copies of the ELFs PIL runs load, and the rig files
    /// [`Self::build_qemu_for`] writes.
    pub fn pil_dir(&self) -> PathBuf {
        self.target_dir.join("pil")
    }

    /// Where [`Self::build_qemu_on`] leaves the ELF for `kind` in `arith` on `board` (the
    /// default board's `f32` build is `qemu-<controller>.elf`).
    pub fn qemu_elf_path_on(&self, kind: ControllerId, arith: Arithmetic, board: Board) -> PathBuf {
        let name = match (arith, board) {
            (Arithmetic::F32, Board::Mps2An386) => format!("qemu-{}.elf", kind.name()),
            _ => format!(
                "qemu-{}-{}-{}.elf",
                board.machine(),
                kind.name(),
                arith.name()
            ),
        };
        self.pil_dir().join(name)
    }

    /// The `qemu` board firmware with controller `kind` in `arith` for `board` (its target
    /// triple; `fixed` adds the firmware's `fixed` feature), from the paper's rig.
    pub fn build_qemu_on(
        &self,
        kind: ControllerId,
        arith: Arithmetic,
        board: Board,
    ) -> Result<Built, PilError> {
        let build = FirmwareBuild::new(FIRMWARE_BIN, features(kind, arith), board.target());
        self.build(&build, &self.qemu_elf_path_on(kind, arith, board))
    }

    /// [`Self::build_qemu_on`] from rig `rig`: the paper's rig builds as there; any other is
    /// written to `<target directory>/pil/rig-<hash>.toml` (left as it is when it already
    /// holds this rig, so that a built firmware stays fresh) and built from that file by
    /// [`Self::build_qemu_from`].
    pub fn build_qemu_for(
        &self,
        kind: ControllerId,
        arith: Arithmetic,
        board: Board,
        rig: &Rig,
    ) -> Result<Built, PilError> {
        if *rig == crate::rig::paper(kind.plant()) {
            return self.build_qemu_on(kind, arith, board);
        }
        let text = rig.to_toml();
        let mut hasher = std::collections::hash_map::DefaultHasher::new();
        text.hash(&mut hasher);
        let tag = format!("{:016x}", hasher.finish());
        let pil = self.pil_dir();
        std::fs::create_dir_all(&pil)
            .map_err(|e| PilError::Build(format!("cannot create {}: {e}", pil.display())))?;
        let file = pil.join(format!("rig-{tag}.toml"));
        if std::fs::read_to_string(&file).ok().as_deref() != Some(text.as_str()) {
            std::fs::write(&file, text)
                .map_err(|e| PilError::Build(format!("cannot write {}: {e}", file.display())))?;
        }
        self.build_qemu_from(kind, arith, board, &file)
    }

    /// [`Self::build_qemu_on`] from the rig file `file`: its real path in `TWINROTOR_RIG`,
    /// with the firmware's `rig-file` feature (which the build script requires with
    /// `TWINROTOR_RIG`: a build unit of its own, so that building it leaves the paper rig's
    /// build of the controller fresh, and the other way round); the copy is
    /// [`Self::qemu_elf_path_on`]'s name ending in `-<file stem>.elf`.
    ///
    /// This is the build `docs/your-own-rig.md` step 6 documents, and
    /// `firmware-example/build-all.sh` builds the test suite's rig files (`tests/rigs/`) by
    /// the same command, so that the PIL tests find them built.
    pub fn build_qemu_from(
        &self,
        kind: ControllerId,
        arith: Arithmetic,
        board: Board,
        file: &Path,
    ) -> Result<Built, PilError> {
        let (file, stem) = rig_file(file)?;
        let copy = self.qemu_elf_path_on(kind, arith, board).with_extension("");
        let copy = PathBuf::from(format!("{}-{stem}.elf", copy.display()));
        let mut build = FirmwareBuild::new(
            FIRMWARE_BIN,
            format!("{},rig-file", features(kind, arith)),
            board.target(),
        );
        build.rig_file = Some(file);
        self.build(&build, &copy)
    }

    /// The NUCLEO-F401RE's `hil` firmware for QEMU's `netduinoplus2` (features
    /// `stm32f4,hil,emulated,<controller>`: the board's RTIC application with the clock tree
    /// left on the HSI, `firmware-example/src/stm32f4.rs`), from the paper's rig, or from rig
    /// file `file` (with `rig-file`, as [`Self::build_qemu_from`]); the copy is
    /// `nucleo-emulated-<controller>[-<file stem>].elf`. `firmware-example/build-all.sh`
    /// builds the ones the tests load.
    pub fn build_nucleo_emulated(
        &self,
        kind: ControllerId,
        file: Option<&Path>,
    ) -> Result<Built, PilError> {
        let features = format!("stm32f4,hil,emulated,{}", kind.name());
        let name = format!("nucleo-emulated-{}", kind.name());
        let Some(file) = file else {
            let build = FirmwareBuild::new(FIRMWARE_BIN, features, TARGET);
            return self.build(&build, &self.pil_dir().join(format!("{name}.elf")));
        };
        let (file, stem) = rig_file(file)?;
        let mut build = FirmwareBuild::new(FIRMWARE_BIN, format!("{features},rig-file"), TARGET);
        build.rig_file = Some(file);
        self.build(&build, &self.pil_dir().join(format!("{name}-{stem}.elf")))
    }

    /// The `bench` binary (instructions per controller step, run it with `-icount shift=0`).
    pub fn build_bench(&self) -> Result<Built, PilError> {
        let build = FirmwareBuild::new("bench", "qemu".into(), TARGET);
        self.build(&build, &self.pil_dir().join("qemu-bench.elf"))
    }

    /// Run `build` (`cargo build`, from the current directory, in the caller's environment
    /// but for `TWINROTOR_RIG`, which is the build's) and copy its ELF to `copy`, which later
    /// builds do not overwrite.
    ///
    /// Beyond [`FirmwareBuild::command_line`] cargo is given only options of its output
    /// (`--quiet`, `--message-format`), which do not enter its fingerprints: after the same
    /// command typed by a user the build is fresh (a no-op of ~0.3 s), and the other way
    /// round.
    pub fn build(&self, build: &FirmwareBuild, copy: &Path) -> Result<Built, PilError> {
        let _guard = BUILD_LOCK
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let mut command = Command::new(cargo);
        match &build.rig_file {
            Some(file) => command.env(RIG_VARIABLE, file),
            // Not a value inherited from the caller's environment: the papers' rigs.
            None => command.env_remove(RIG_VARIABLE),
        };
        let output = command
            .args(build.args(&self.dir))
            .args(["--quiet", "--message-format=json-render-diagnostics"])
            .output()
            .map_err(|e| PilError::Build(format!("cannot run cargo: {e}")))?;
        let shown = build.command_line(&self.dir);
        if !output.status.success() {
            let stderr = String::from_utf8_lossy(&output.stderr);
            let tail: Vec<_> = stderr.lines().rev().take(20).collect();
            let tail: Vec<_> = tail.into_iter().rev().collect();
            return Err(PilError::Build(format!(
                "`{shown}` failed ({}):\n{}",
                output.status,
                tail.join("\n")
            )));
        }
        let (elf, fresh) = artifact(&String::from_utf8_lossy(&output.stdout), build.bin)
            .ok_or_else(|| PilError::Build(format!("`{shown}` named no executable")))?;
        if let Some(parent) = copy.parent() {
            std::fs::create_dir_all(parent)
                .map_err(|e| PilError::Build(format!("cannot create {}: {e}", parent.display())))?;
        }
        std::fs::copy(&elf, copy).map_err(|e| {
            PilError::Build(format!(
                "cannot copy {} to {}: {e}",
                elf.display(),
                copy.display()
            ))
        })?;
        Ok(Built {
            elf: copy.to_path_buf(),
            cargo_elf: elf,
            fresh,
            command: shown,
        })
    }
}

/// The real path of rig file `file` (what `TWINROTOR_RIG` gets) and its stem.
fn rig_file(file: &Path) -> Result<(PathBuf, String), PilError> {
    let real = std::fs::canonicalize(file)
        .map_err(|e| PilError::Build(format!("rig file {}: {e}", file.display())))?;
    let stem = real
        .file_stem()
        .map_or_else(|| "rig".into(), |s| s.to_string_lossy().into_owned());
    Ok((real, stem))
}

/// Cargo's target directory for `manifest` (`cargo metadata`, from the current directory).
fn target_dir_of(manifest: &Path) -> Result<PathBuf, PilError> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let output = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .arg("--manifest-path")
        .arg(manifest)
        .output()
        .map_err(|e| PilError::Build(format!("cannot run cargo: {e}")))?;
    let fail = |why: String| {
        PilError::Build(format!(
            "cargo metadata --manifest-path {}: {why}",
            manifest.display()
        ))
    };
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        return Err(fail(stderr.lines().last().unwrap_or("failed").to_string()));
    }
    let json: serde_json::Value =
        serde_json::from_slice(&output.stdout).map_err(|e| fail(e.to_string()))?;
    json["target_directory"]
        .as_str()
        .map(PathBuf::from)
        .ok_or_else(|| fail("no target_directory".into()))
}

/// The executable cargo reported for binary `bin` in its JSON messages `stdout`, and whether it
/// was fresh (not compiled by this build).
fn artifact(stdout: &str, bin: &str) -> Option<(PathBuf, bool)> {
    stdout
        .lines()
        .filter_map(|line| serde_json::from_str::<serde_json::Value>(line).ok())
        .filter(|m| m["reason"] == "compiler-artifact" && m["target"]["name"] == bin)
        .find_map(|m| {
            let elf = m["executable"].as_str()?;
            Some((PathBuf::from(elf), m["fresh"].as_bool().unwrap_or(false)))
        })
}

/// One firmware build: what `cargo build --release` is given.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FirmwareBuild {
    /// The binary (`--bin`).
    pub bin: &'static str,
    /// The cargo features (`--features`, alone: see [`FirmwareBuild::args`]).
    pub features: String,
    /// The target triple.
    pub target: &'static str,
    /// `TWINROTOR_RIG` (a real path), with the `rig-file` feature; `None`: the papers' rigs.
    pub rig_file: Option<PathBuf>,
}

impl FirmwareBuild {
    /// Binary `bin` with `features` for `target`, from the papers' rigs.
    pub fn new(bin: &'static str, features: String, target: &'static str) -> Self {
        Self {
            bin,
            features,
            target,
            rig_file: None,
        }
    }

    /// Cargo's arguments for the firmware in `dir`.
    fn args(&self, dir: &Path) -> Vec<std::ffi::OsString> {
        let mut args: Vec<std::ffi::OsString> = ["build", "--release", "--manifest-path"]
            .map(Into::into)
            .into();
        args.push(dir.join("Cargo.toml").into());
        // `--features` alone, as build-all.sh and a plain `cargo build --features` give it:
        // with `--no-default-features` the feature set lacks "default" (empty as it is), which
        // makes another build unit, and every firmware build-all.sh made would be built again.
        for arg in ["--target", self.target, "--features", &self.features] {
            args.push(arg.into());
        }
        args.extend(["--bin".into(), self.bin.into()]);
        args
    }

    /// The command as a user types it in a POSIX shell (in the directory the build runs
    /// from): the rig file's `TWINROTOR_RIG=…`, then `cargo build …`.
    pub fn command_line(&self, dir: &Path) -> String {
        let mut words = Vec::new();
        if let Some(file) = &self.rig_file {
            words.push(format!(
                "{RIG_VARIABLE}={}",
                quoted(&file.to_string_lossy())
            ));
        }
        words.push("cargo".to_string());
        words.extend(self.args(dir).iter().map(|a| quoted(&a.to_string_lossy())));
        words.join(" ")
    }
}

/// `word` for a POSIX shell: as it is when it holds only characters a shell leaves alone, else
/// in single quotes.
fn quoted(word: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "/._-,=+:@%".contains(c);
    if !word.is_empty() && word.chars().all(plain) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// A built firmware: the copy a PIL run loads and what it is a copy of.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Built {
    /// The copy (`<target directory>/pil/…`), which later builds do not overwrite.
    pub elf: PathBuf,
    /// The ELF cargo built (`<target directory>/<triple>/release/<binary>`), of which
    /// [`Built::elf`] is a copy.
    pub cargo_elf: PathBuf,
    /// Cargo found the build fresh: it compiled nothing.
    pub fresh: bool,
    /// The command that built it ([`FirmwareBuild::command_line`]).
    pub command: String,
}

impl std::fmt::Display for Built {
    /// One line: `<copy> (a copy of <cargo's ELF>, built by `<command>`, fresh|compiled now)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} (a copy of {}, built by `{}`, {})",
            self.elf.display(),
            self.cargo_elf.display(),
            self.command,
            if self.fresh { "fresh" } else { "compiled now" }
        )
    }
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
/// a copy of its ELF that later builds do not overwrite ([`FirmwareWorkspace::build_qemu_on`]
/// in the workspace [`FirmwareWorkspace::find`] finds).
pub fn build_qemu_firmware(kind: ControllerId) -> Result<PathBuf, PilError> {
    build_qemu_firmware_on(kind, Arithmetic::F32, Board::default())
}

/// [`build_qemu_firmware`] in number format `arith` for `board`, from the paper's rig.
pub fn build_qemu_firmware_on(
    kind: ControllerId,
    arith: Arithmetic,
    board: Board,
) -> Result<PathBuf, PilError> {
    Ok(FirmwareWorkspace::find(None)?
        .build_qemu_on(kind, arith, board)?
        .elf)
}

/// [`build_qemu_firmware_on`] from rig `rig` ([`FirmwareWorkspace::build_qemu_for`]).
pub fn build_qemu_firmware_for(
    kind: ControllerId,
    arith: Arithmetic,
    board: Board,
    rig: &Rig,
) -> Result<PathBuf, PilError> {
    Ok(FirmwareWorkspace::find(None)?
        .build_qemu_for(kind, arith, board, rig)?
        .elf)
}

/// [`build_qemu_firmware_on`] from the rig file `file` ([`FirmwareWorkspace::build_qemu_from`]).
pub fn build_qemu_firmware_from(
    kind: ControllerId,
    arith: Arithmetic,
    board: Board,
    file: &Path,
) -> Result<PathBuf, PilError> {
    Ok(FirmwareWorkspace::find(None)?
        .build_qemu_from(kind, arith, board, file)?
        .elf)
}

/// The NUCLEO's `hil` build for QEMU's `netduinoplus2` from the paper's rig
/// ([`FirmwareWorkspace::build_nucleo_emulated`]).
pub fn build_nucleo_emulated(kind: ControllerId) -> Result<PathBuf, PilError> {
    Ok(FirmwareWorkspace::find(None)?
        .build_nucleo_emulated(kind, None)?
        .elf)
}

/// The NUCLEO's `hil` build for QEMU's `netduinoplus2` from rig file `file`
/// ([`FirmwareWorkspace::build_nucleo_emulated`]).
pub fn build_nucleo_emulated_from(kind: ControllerId, file: &Path) -> Result<PathBuf, PilError> {
    Ok(FirmwareWorkspace::find(None)?
        .build_nucleo_emulated(kind, Some(file))?
        .elf)
}

/// The `bench` binary ([`FirmwareWorkspace::build_bench`]).
pub fn build_qemu_bench() -> Result<PathBuf, PilError> {
    Ok(FirmwareWorkspace::find(None)?.build_bench()?.elf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_firmware_directory_is_searched_upward() {
        let root = std::env::temp_dir().join(format!("twinrotor-fwdir-{}", std::process::id()));
        let deep = root.join("a").join("b");
        std::fs::create_dir_all(&deep).unwrap();
        assert_eq!(search_upward(&deep), None);
        std::fs::create_dir_all(root.join("firmware-example")).unwrap();
        std::fs::write(root.join("firmware-example/Cargo.toml"), "").unwrap();
        assert_eq!(search_upward(&deep), Some(root.join("firmware-example")));
        assert_eq!(
            search_upward(&root.join("firmware-example")),
            Some(root.join("firmware-example"))
        );
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn paths_are_shown_from_the_current_directory() {
        assert_eq!(
            shown_from(Path::new("/r/firmware-example"), Path::new("/r")),
            Path::new("firmware-example")
        );
        assert_eq!(
            shown_from(Path::new("/r/firmware-example"), Path::new("/r/host-sim")),
            Path::new("/r/firmware-example")
        );
    }

    #[test]
    fn the_command_line_is_the_documented_one() {
        let mut build = FirmwareBuild::new(FIRMWARE_BIN, "qemu,lqr,rig-file".into(), TARGET);
        build.rig_file = Some("/r/target/my-rig/final.toml".into());
        assert_eq!(
            build.command_line(Path::new("firmware-example")),
            "TWINROTOR_RIG=/r/target/my-rig/final.toml cargo build --release --manifest-path \
             firmware-example/Cargo.toml --target thumbv7em-none-eabihf --features \
             qemu,lqr,rig-file --bin twinrotor-firmware"
        );
    }

    #[test]
    fn words_a_shell_would_split_are_quoted() {
        assert_eq!(quoted("/r/my rig.toml"), "'/r/my rig.toml'");
        assert_eq!(quoted("it's"), r"'it'\''s'");
        assert_eq!(quoted("qemu,lqr,rig-file"), "qemu,lqr,rig-file");
    }

    #[test]
    fn the_executable_and_its_freshness_come_from_cargos_messages() {
        let stdout = concat!(
            r#"{"reason":"compiler-artifact","target":{"name":"twinrotor_firmware"},"executable":null,"fresh":true}"#,
            "\n",
            r#"{"reason":"compiler-artifact","target":{"name":"twinrotor-firmware"},"executable":"/t/x/release/twinrotor-firmware","fresh":true}"#,
            "\n",
            r#"{"reason":"build-finished","success":true}"#,
        );
        assert_eq!(
            artifact(stdout, "twinrotor-firmware"),
            Some(("/t/x/release/twinrotor-firmware".into(), true))
        );
        assert_eq!(artifact(stdout, "bench"), None);
    }
}
