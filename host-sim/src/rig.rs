//! The rig a command runs on: `--rig FILE`, or the paper's rig of the plant (the embedded
//! `rigs/` files of `twinrotor-rig`). Everything the simulator knows about a rig (plant
//! parameters, control period, limits, plausibility, controller settings) comes from here.

use std::path::{Path, PathBuf};

use twinrotor_plant::{Tras, Trms};
use twinrotor_rig::{Rig, RigError};

use twinrotor_rig::PlantKind;

/// Why the rig of a command is not usable: the file was rejected, or it describes another
/// plant than the command runs on.
#[derive(Debug, thiserror::Error)]
pub enum RigChoiceError {
    /// The rig file could not be read or was rejected.
    #[error(transparent)]
    File(#[from] RigError),
    /// The rig describes another plant than the run's.
    #[error("{what} describes a {} (kind = \"{}\"), but this run is on the {}", .kind.name(), .kind.name(), .plant.name())]
    WrongKind {
        /// How the rig is named (its path, or `rig "NAME"`).
        what: String,
        /// The rig's plant.
        kind: PlantKind,
        /// The run's plant.
        plant: PlantKind,
    },
    /// The rig is not of the plant whose model was asked for.
    #[error("rig \"{name}\" is not a {}", .plant.name())]
    NotA {
        /// The rig's name.
        name: String,
        /// The plant asked for.
        plant: PlantKind,
    },
}

/// `--rig FILE`, shared by every command that runs or designs for a rig.
#[derive(clap::Args, Clone, Debug, Default, PartialEq)]
pub struct RigArg {
    /// Rig file (TOML, see docs/rig-file.md; template: rigs/template.toml). Default: the
    /// paper's rig of the plant (rigs/taskin-quanser-2dof.toml, rigs/inteco-tras.toml).
    #[arg(long, value_name = "FILE")]
    pub rig: Option<PathBuf>,
}

impl RigArg {
    /// The plant kind of the given rig file, if one was given (to resolve a command's plant).
    pub fn kind(&self) -> Result<Option<PlantKind>, RigError> {
        self.rig
            .as_deref()
            .map(|path| Ok(read(path)?.kind()))
            .transpose()
    }

    /// The rig for `plant`: the file if given (which must describe that plant), else the
    /// paper's.
    pub fn load(&self, plant: PlantKind) -> Result<Rig, RigChoiceError> {
        load(plant, self.rig.as_deref())
    }
}

/// Read and validate a rig file; the error is one line naming the file and key.
pub fn read(path: &Path) -> Result<Rig, RigError> {
    Rig::read(path)
}

/// The rig at `path` (checked to be a `plant`), or the paper's rig of `plant`.
pub fn load(plant: PlantKind, path: Option<&Path>) -> Result<Rig, RigChoiceError> {
    let Some(path) = path else {
        return Ok(paper(plant));
    };
    let rig = read(path)?;
    check_kind(&rig, plant, &path.display().to_string())?;
    Ok(rig)
}

/// An error unless `rig` describes `plant` (`what` names the rig in the message).
pub fn check_kind(rig: &Rig, plant: PlantKind, what: &str) -> Result<(), RigChoiceError> {
    let kind: PlantKind = rig.kind();
    if kind == plant {
        Ok(())
    } else {
        Err(RigChoiceError::WrongKind {
            what: what.to_string(),
            kind,
            plant,
        })
    }
}

/// The paper's rig of `plant`.
pub fn paper(plant: PlantKind) -> Rig {
    Rig::paper(plant)
}

/// The TRMS model of a TRMS rig.
pub fn trms(rig: &Rig) -> Result<Trms, RigChoiceError> {
    rig.trms_params()
        .map(Trms::new)
        .ok_or_else(|| RigChoiceError::NotA {
            name: rig.name.clone(),
            plant: PlantKind::Trms,
        })
}

/// The TRAS model of a TRAS rig (`decoupled`: its coupling terms off, the paper's Eq. 1–10).
pub fn tras(rig: &Rig, decoupled: bool) -> Result<Tras, RigChoiceError> {
    let params = rig.tras_params().ok_or_else(|| RigChoiceError::NotA {
        name: rig.name.clone(),
        plant: PlantKind::Tras,
    })?;
    let tras = Tras::new(params);
    Ok(if decoupled { tras.decoupled() } else { tras })
}

/// The text of the rig file `path` (or of the paper's rig of `plant`), for writing a changed
/// rig over it with its comments kept ([`Rig::update_toml`]).
pub fn original_text(plant: PlantKind, path: Option<&Path>) -> Result<String, RigError> {
    match path {
        Some(path) => Rig::read_text(path),
        None => Ok(twinrotor_rig::paper_text(plant).to_string()),
    }
}
