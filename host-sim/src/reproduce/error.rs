//! Why a reproduction failed: one error type for every step (runs, evidence, figures, files).
//! It imports nothing of `reproduce`, so that every file of it can use it.

use std::path::Path;

use twinrotor_design::DesignError;

use crate::controllers::{ControllerError, ControllerKind};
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
    #[error("{} on {case}: {source}", .controller.name())]
    RunOf {
        /// The controller.
        controller: ControllerKind,
        /// The case's id.
        case: &'static str,
        /// Why.
        source: Box<RunError>,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Draw(#[from] DrawError),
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

/// What drawing on the SVG backend can fail with.
pub type DrawFailure = plotters::drawing::DrawingAreaErrorKind<std::io::Error>;

/// Why a figure could not be drawn: the file and the plotting library's reason.
#[derive(Debug, thiserror::Error)]
#[error("drawing {shown}: {source}")]
pub struct DrawError {
    /// The file being drawn.
    pub shown: String,
    /// The plotting library's reason.
    pub source: DrawFailure,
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
