//! Why a reproduction failed: one error type for every step (runs, evidence, figures, files).

use std::path::Path;

use twinrotor_design::DesignError;

use crate::controllers::{ControllerError, ControllerKind};
use crate::reproduce::paper::Case;
use crate::run::RunError;
use crate::scenario::ScenarioError;
use crate::sim::SimError;

/// Why a reproduction failed: one line, with the cause where there is one.
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    /// Something the reproduction needs is missing (a run, a table cell, a settling step).
    #[error("{0}")]
    Missing(String),
    /// A design for the explanations failed.
    #[error("design for the reasons: {0}")]
    Design(#[source] DesignError),
    /// The LQR rejected its configuration.
    #[error("{0:?}")]
    LqrConfig(twinrotor_core::antiwindup::ConfigError),
    /// A built-in scenario is missing.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A controller could not be built.
    #[error(transparent)]
    Controller(#[from] ControllerError),
    /// A closed-loop run stopped early.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A run of the evidence failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// A run of the tables failed (the controller and the case in front).
    #[error("{} on {}: {source}", .controller.name(), .case.id())]
    RunOf {
        /// The controller.
        controller: ControllerKind,
        /// The case.
        case: Case,
        /// Why.
        source: RunError,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Draw(#[from] crate::reproduce::figures::DrawError),
    /// The output directory could not be created.
    #[error("cannot create {shown}: {source}")]
    Create {
        /// The directory as given.
        shown: String,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// A file could not be written.
    #[error("cannot write {shown}: {source}")]
    Write {
        /// The file.
        shown: String,
        /// The operating system's reason.
        source: std::io::Error,
    },
}

impl ReproduceError {
    /// Writing `path` failed with `source`.
    pub fn write(path: &Path, source: std::io::Error) -> Self {
        Self::Write {
            shown: path.display().to_string(),
            source,
        }
    }
}
