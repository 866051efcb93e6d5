//! The record of a passed check: `<rig file>.check` next to the rig file, which `board` needs
//! before it arms.
//!
//! It holds the checksum of the rig file's firmware constants
//! ([`twinrotor_runtime::checksum::Checksum::rig`]: the same FNV-1a the board's arming
//! checksum starts from, over every constant the board flies: period, counts per revolution,
//! encoder directions, rest angles, motor wiring, limits, plausibility, PWM and the check
//! pulses) and the check's lines. Any change of those constants (a rebuilt firmware that may
//! turn a motor the other way) needs a new check; a change that cannot turn a motor or an
//! encoder round (new controller gains, another number format, comments, `[plant]` after
//! identification) keeps it valid.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// Why a record could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file system said no.
    #[error("{path}: {source}")]
    Io {
        /// The record's path.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// The file is not a check record.
    #[error("{path}: not a check record ({reason})")]
    Format {
        /// The record's path.
        path: String,
        /// The parser's reason.
        reason: String,
    },
}

/// Why `board` refuses to arm a rig.
#[derive(Debug, thiserror::Error)]
pub enum Unchecked {
    /// `board` was given no rig file.
    #[error(
        "no rig file: `board` arms only a rig file that passed `twinrotor-sim board check --port \
         PORT --rig FILE` (give --rig FILE, or --unchecked at your own risk)"
    )]
    NoRigFile,
    /// No passed check next to the rig file.
    #[error(
        "{rig} has no passed bring-up check ({record} is missing): run `twinrotor-sim board check \
         --port PORT --rig {rig}` first (or --unchecked at your own risk)"
    )]
    Missing {
        /// The rig file.
        rig: String,
        /// The record it needs.
        record: String,
    },
    /// The rig file's constants changed since the check.
    #[error(
        "{rig} changed since its bring-up check (constants checksum {now:#010x}, checked \
         {checked:#010x}): run `twinrotor-sim board check --port PORT --rig {rig}` again (or \
         --unchecked at your own risk)"
    )]
    Changed {
        /// The rig file.
        rig: String,
        /// Its checksum now.
        now: u32,
        /// The checksum the record holds.
        checked: u32,
    },
    /// The record could not be read.
    #[error(transparent)]
    Record(#[from] RecordError),
}

/// The record next to `rig`: the rig file's name with `.check` appended.
pub fn path_for(rig: &Path) -> PathBuf {
    let mut name = rig.as_os_str().to_owned();
    name.push(".check");
    PathBuf::from(name)
}

/// The checksum of the firmware constants of `rig` (see the module docs).
pub fn constants_checksum(rig: &twinrotor_rig::Rig) -> u32 {
    twinrotor_runtime::checksum::Checksum::new()
        .rig(&rig.firmware_constants())
        .finish()
}

/// The file as written.
#[derive(Debug, Deserialize, Serialize)]
struct File {
    rig_constants_checksum: String,
    rig_file: String,
    results: Vec<String>,
}

const HEADER: &str = "# Written by `twinrotor-sim board check`: the bring-up check of the rig \
file named below passed.\n# `twinrotor-sim board` arms this rig only while its constants have \
this checksum (docs/bring-up-check.md).\n";

/// Write the record of a passed check of `rig` (`lines`: the check's report) at
/// [`path_for`]`(rig_path)`.
pub fn write(
    rig_path: &Path,
    rig: &twinrotor_rig::Rig,
    lines: &[String],
) -> Result<PathBuf, RecordError> {
    let path = path_for(rig_path);
    let file = File {
        rig_constants_checksum: format!("{:#010x}", constants_checksum(rig)),
        rig_file: rig_path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        results: lines.to_vec(),
    };
    let text = toml::to_string(&file).map_err(|e| RecordError::Format {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    std::fs::write(&path, format!("{HEADER}{text}")).map_err(|source| RecordError::Io {
        path: path.display().to_string(),
        source,
    })?;
    Ok(path)
}

/// Remove the record of `rig_path`, if any (a failed check voids an earlier pass).
pub fn remove(rig_path: &Path) -> Result<bool, RecordError> {
    let path = path_for(rig_path);
    match std::fs::remove_file(&path) {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(false),
        Err(source) => Err(RecordError::Io {
            path: path.display().to_string(),
            source,
        }),
    }
}

/// The checksum in the record of `rig_path`, `None` if there is none.
pub fn read(rig_path: &Path) -> Result<Option<u32>, RecordError> {
    let path = path_for(rig_path);
    let shown = || path.display().to_string();
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => {
            return Err(RecordError::Io {
                path: shown(),
                source,
            });
        }
    };
    let format = |reason: String| RecordError::Format {
        path: shown(),
        reason,
    };
    let file: File = toml::from_str(&text).map_err(|e| format(e.message().to_string()))?;
    let hex = file.rig_constants_checksum.trim_start_matches("0x");
    u32::from_str_radix(hex, 16)
        .map(Some)
        .map_err(|e| format(format!("rig_constants_checksum: {e}")))
}

/// Whether `board` may arm the rig of rig file `rig` (its path and contents): a passed check
/// of its constants.
pub fn require_passed(rig: Option<(&Path, &twinrotor_rig::Rig)>) -> Result<(), Unchecked> {
    let (rig_path, rig) = rig.ok_or(Unchecked::NoRigFile)?;
    let shown = rig_path.display().to_string();
    let now = constants_checksum(rig);
    match read(rig_path)? {
        None => Err(Unchecked::Missing {
            rig: shown,
            record: path_for(rig_path).display().to_string(),
        }),
        Some(checked) if checked != now => Err(Unchecked::Changed {
            rig: shown,
            now,
            checked,
        }),
        Some(_) => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use twinrotor_rig::{PlantKind, Rig};

    #[test]
    fn a_record_admits_only_the_constants_it_was_written_for() {
        let dir = std::env::temp_dir().join(format!("check-record-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("my-rig.toml");
        let rig = Rig::paper(PlantKind::Trms);
        assert!(matches!(require_passed(None), Err(Unchecked::NoRigFile)));
        assert!(matches!(
            require_passed(Some((&path, &rig))),
            Err(Unchecked::Missing { .. })
        ));
        let written = write(&path, &rig, &["pitch: ok".into()]).unwrap();
        assert_eq!(written, dir.join("my-rig.toml.check"));
        require_passed(Some((&path, &rig))).unwrap();
        // New gains fly the same wiring; a reversed encoder does not.
        let mut tuned = rig.clone();
        if let Some(lqr) = tuned.lqr.as_mut() {
            lqr.k[0][0] *= 1.1;
        }
        require_passed(Some((&path, &tuned))).unwrap();
        let mut rewired = rig.clone();
        rewired.encoder.reversed[1] = true;
        assert!(matches!(
            require_passed(Some((&path, &rewired))),
            Err(Unchecked::Changed { .. })
        ));
        assert!(remove(&path).unwrap() && !remove(&path).unwrap());
        std::fs::write(path_for(&path), "nonsense = 1").unwrap();
        assert!(matches!(
            require_passed(Some((&path, &rig))),
            Err(Unchecked::Record(RecordError::Format { .. }))
        ));
        std::fs::remove_dir_all(dir).unwrap();
    }
}
