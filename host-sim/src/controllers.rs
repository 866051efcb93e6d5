//! The controllers by name, built with the settings of a rig (default: the paper's) for a
//! control period.

use twinrotor_core::Controller;
use twinrotor_core::dilqr::{DilqrConfig, PlaneGains};
use twinrotor_design::{DesignError, DilqrPlaneDesign, dilqr_plane};
use twinrotor_plant::TrasPlane;
use twinrotor_rig::{Rig, RigError};
use twinrotor_runtime::build::{self, Build};

use crate::rig;
use crate::scenario::PlantKind;

/// The controllers the simulator knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerKind {
    /// Taskin's 3-input Mamdani fuzzy controller (TRMS).
    Fuzzy,
    /// FF+LQR+PID of the Taskin appendix (TRMS).
    Lqr,
    /// Decoupled integral LQR with observers and anti-windup (TRAS).
    Dilqr,
    /// Cross-coupled PID baseline, our own gains (TRAS).
    Ccpid,
}

impl ControllerKind {
    /// All of them.
    pub const ALL: [Self; 4] = [Self::Fuzzy, Self::Lqr, Self::Dilqr, Self::Ccpid];

    /// Command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Fuzzy => "fuzzy",
            Self::Lqr => "lqr",
            Self::Dilqr => "dilqr",
            Self::Ccpid => "ccpid",
        }
    }

    /// The plant the controller (and its gains) is designed for.
    pub fn plant(self) -> PlantKind {
        match self {
            Self::Fuzzy | Self::Lqr => PlantKind::Trms,
            Self::Dilqr | Self::Ccpid => PlantKind::Tras,
        }
    }

    /// The controller run when none is named.
    pub fn default_for(plant: PlantKind) -> Self {
        match plant {
            PlantKind::Trms => Self::Fuzzy,
            PlantKind::Tras => Self::Dilqr,
        }
    }
}

impl std::str::FromStr for ControllerKind {
    type Err = ControllerError;
    fn from_str(s: &str) -> Result<Self, ControllerError> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| ControllerError::Unknown(s.to_string()))
    }
}

/// Why a controller could not be named or built: one line naming it.
#[derive(Debug, thiserror::Error)]
pub enum ControllerError {
    /// No controller has this name.
    #[error("unknown controller '{0}' (expected fuzzy, lqr, dilqr or ccpid)")]
    Unknown(String),
    /// The controller is designed for another plant than the rig's.
    #[error("controller '{}' is designed for the {}, not the {}", .controller.name(), .controller.plant().name(), .plant.name())]
    WrongPlant {
        /// The controller.
        controller: ControllerKind,
        /// The rig's plant.
        plant: PlantKind,
    },
    /// The rig's controller settings are missing or rejected.
    #[error(transparent)]
    Rig(#[from] RigError),
    /// The controller rejected its configuration.
    #[error("{}: {error:?}", .controller.name())]
    Config {
        /// The controller.
        controller: ControllerKind,
        /// Its reason.
        error: twinrotor_core::antiwindup::ConfigError,
    },
    /// The DILQRC design of a plane failed.
    #[error("DILQRC design failed for the {plane:?} plane: {source}")]
    DilqrDesign {
        /// The plane.
        plane: TrasPlane,
        /// The design's reason.
        source: DesignError,
    },
}

/// The number format a controller computes in (`run --arith`, `pil --arith`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Arith {
    /// IEEE `f32` (the controllers as on a core with an FPU).
    #[default]
    F32,
    /// Fixed point (`docs/fixed-point.md`): the controllers for cores without an FPU, where
    /// `twinrotor-core` has one.
    Fixed,
}

impl Arith {
    /// Command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::F32 => "f32",
            Self::Fixed => "fixed",
        }
    }

    /// The name a report gives `controller` run in this format: the controller's own for
    /// `f32`, with ` (fixed point)` appended for fixed point.
    pub fn label(self, controller: &str) -> String {
        match self {
            Self::F32 => controller.to_string(),
            Self::Fixed => format!("{controller} (fixed point)"),
        }
    }
}

/// Build `kind` for the paper's rig of `plant` at control period `dt` (s).
pub fn build(
    kind: ControllerKind,
    plant: PlantKind,
    dt: f64,
) -> Result<Box<dyn Controller>, ControllerError> {
    build_on(kind, &rig::paper(plant), dt)
}

/// Build `kind` with the settings of `rig` (its controller table, limits and plausibility) at
/// control period `dt` (s).
pub fn build_on(
    kind: ControllerKind,
    rig: &Rig,
    dt: f64,
) -> Result<Box<dyn Controller>, ControllerError> {
    build_arith(kind, Arith::F32, rig, dt)
}

/// [`build_on`] in number format `arith` (every controller has a fixed-point form:
/// `docs/fixed-point.md`).
pub fn build_arith(
    kind: ControllerKind,
    arith: Arith,
    rig: &Rig,
    dt: f64,
) -> Result<Box<dyn Controller>, ControllerError> {
    let plant: PlantKind = rig.kind();
    if kind.plant() != plant {
        return Err(ControllerError::WrongPlant {
            controller: kind,
            plant,
        });
    }
    let dt32 = dt as f32;
    let bad = |error| ControllerError::Config {
        controller: kind,
        error,
    };
    // One arm per controller and format: a new fixed-point controller is one arm here. The
    // constructors are the firmware's (`twinrotor_runtime::build`).
    Ok(match (kind, arith) {
        (ControllerKind::Fuzzy, Arith::F32) => {
            Box::new(build::Fuzzy::build(dt32, rig.fuzzy_config()?).map_err(bad)?)
        }
        (ControllerKind::Fuzzy, Arith::Fixed) => {
            Box::new(build::FuzzyFixed::build(dt32, rig.fuzzy_config()?).map_err(bad)?)
        }
        (ControllerKind::Lqr, Arith::F32) => {
            Box::new(build::Lqr::build(dt32, rig.lqr_config()?).map_err(bad)?)
        }
        (ControllerKind::Dilqr, Arith::F32) => {
            Box::new(build::Dilqr::build(dt32, dilqr_config(rig, dt)?).map_err(bad)?)
        }
        (ControllerKind::Ccpid, Arith::F32) => {
            Box::new(build::Ccpid::build(dt32, rig.ccpid_config()?).map_err(bad)?)
        }
        (ControllerKind::Lqr, Arith::Fixed) => {
            Box::new(build::LqrFixed::build(dt32, rig.lqr_config()?).map_err(bad)?)
        }
        (ControllerKind::Dilqr, Arith::Fixed) => {
            Box::new(build::DilqrFixed::build(dt32, dilqr_config(rig, dt)?).map_err(bad)?)
        }
        (ControllerKind::Ccpid, Arith::Fixed) => {
            Box::new(build::CcpidFixed::build(dt32, rig.ccpid_config()?).map_err(bad)?)
        }
    })
}

/// The DILQRC as the paper designs it: LQR on the printed Eq. 11/12 with Table 2's weights
/// (read as `diag(q, 0, 0, q)`), observers at 5× / 0.25× the controller poles, discretised
/// (ZOH) at the control period `dt` (all from the paper's rig file).
pub fn dilqr_paper_config(dt: f64) -> Result<DilqrConfig, ControllerError> {
    dilqr_config(&rig::paper(PlantKind::Tras), dt)
}

/// The DILQRC of `rig`: per plane, LQR with the `[dilqr.horizontal]` / `[dilqr.vertical]`
/// weights on the `[dilqr] model` matrices, observers at `observer_scale` × the controller
/// poles, discretised (ZOH) at `dt`.
pub fn dilqr_config(rig: &Rig, dt: f64) -> Result<DilqrConfig, ControllerError> {
    dilqr_config_with(rig, dt, |plane| {
        let w = rig.dilqr_weights(plane)?;
        Ok((w.q_diag, w.r))
    })
}

/// [`dilqr_config`] with each plane's `(Q diagonal, R)` from `weights` instead of the rig's.
pub fn dilqr_config_with(
    rig: &Rig,
    dt: f64,
    weights: impl Fn(TrasPlane) -> Result<([f64; 4], f64), ControllerError>,
) -> Result<DilqrConfig, ControllerError> {
    let plane = |p: TrasPlane| -> Result<PlaneGains, ControllerError> {
        let (a, b) = rig.dilqr_plane_model(p)?;
        let scale = rig.dilqr_weights(p)?.observer_scale;
        let (q, r) = weights(p)?;
        dilqr_plane(&a, &b, q, r, scale, dt)
            .map(|d| d.plane_gains())
            .map_err(|source| ControllerError::DilqrDesign { plane: p, source })
    };
    Ok(rig.dilqr_config([plane(TrasPlane::Horizontal)?, plane(TrasPlane::Vertical)?])?)
}

/// The `f32` gain data the controller runs from a host design.
pub fn plane_gains(d: &DilqrPlaneDesign) -> PlaneGains {
    d.plane_gains()
}
