//! The rig a command runs on: `--rig FILE`, or the paper's rig of the plant (the embedded
//! `rigs/` files of `twinrotor-rig`). Everything the simulator knows about a rig (plant
//! parameters, control period, limits, plausibility, controller settings) comes from here.

use std::path::{Path, PathBuf};

use twinrotor_plant::{Tras, TrasCoupling, Trms};
use twinrotor_rig::Rig;

use twinrotor_rig::PlantKind;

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
    pub fn kind(&self) -> Result<Option<PlantKind>, String> {
        self.rig
            .as_deref()
            .map(|path| Ok(read(path)?.kind()))
            .transpose()
    }

    /// The rig for `plant`: the file if given (which must describe that plant), else the
    /// paper's.
    pub fn load(&self, plant: PlantKind) -> Result<Rig, String> {
        load(plant, self.rig.as_deref())
    }
}

/// Read and validate a rig file; the error is one line naming the file and key.
pub fn read(path: &Path) -> Result<Rig, String> {
    Rig::read(path).map_err(String::from)
}

/// The rig at `path` (checked to be a `plant`), or the paper's rig of `plant`.
pub fn load(plant: PlantKind, path: Option<&Path>) -> Result<Rig, String> {
    let Some(path) = path else {
        return Ok(paper(plant));
    };
    let rig = read(path)?;
    check_kind(&rig, plant, &path.display().to_string())?;
    Ok(rig)
}

/// An error unless `rig` describes `plant` (`what` names the rig in the message).
pub fn check_kind(rig: &Rig, plant: PlantKind, what: &str) -> Result<(), String> {
    let kind: PlantKind = rig.kind();
    if kind == plant {
        Ok(())
    } else {
        Err(format!(
            "{what} describes a {} (kind = \"{}\"), but this run is on the {}",
            kind.name(),
            kind.name(),
            plant.name()
        ))
    }
}

/// The paper's rig of `plant`.
pub fn paper(plant: PlantKind) -> Rig {
    Rig::paper(plant)
}

/// The TRMS model of a TRMS rig.
pub fn trms(rig: &Rig) -> Result<Trms, String> {
    rig.trms_params()
        .map(Trms::new)
        .ok_or_else(|| format!("rig \"{}\" is not a trms", rig.name))
}

/// The TRAS model of a TRAS rig (`decoupled`: its coupling terms off, the paper's Eq. 1–10).
pub fn tras(rig: &Rig, decoupled: bool) -> Result<Tras, String> {
    let mut params = rig
        .tras_params()
        .ok_or_else(|| format!("rig \"{}\" is not a tras", rig.name))?;
    if decoupled {
        params.coupling = TrasCoupling::NONE;
    }
    Ok(Tras::new(params))
}

/// The text of the rig file `path` (or of the paper's rig of `plant`), for writing a changed
/// rig over it with its comments kept ([`Rig::update_toml`]).
pub fn original_text(plant: PlantKind, path: Option<&Path>) -> Result<String, String> {
    match path {
        Some(path) => Rig::read_text(path).map_err(String::from),
        None => Ok(twinrotor_rig::paper_text(plant).to_string()),
    }
}
