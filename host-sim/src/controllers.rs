//! The controllers by name, built with the settings of a rig (default: the paper's) for a
//! control period.

use twinrotor_core::dilqr::{DilqrConfig, PlaneGains};
use twinrotor_core::{Command, Controller, Measurement, Reference};
use twinrotor_design::{DesignError, DilqrPlaneDesign, dilqr_plane};
use twinrotor_plant::TrasPlane;
use twinrotor_rig::{Rig, RigError};
use twinrotor_runtime::build::{self, Build};
use twinrotor_runtime::params::{Apply, Guard, ParamTable, Refusal};

use crate::rig;
use crate::scenario::PlantKind;

pub use twinrotor_link::ControllerId;
pub use twinrotor_runtime::Arithmetic;

/// What the simulator knows of a controller beyond its name on the link: the plant it is
/// designed for and the one run when none is named.
pub trait ControllerPlant: Sized {
    /// The plant the controller (and its gains) is designed for.
    fn plant(self) -> PlantKind;

    /// The controller run when none is named.
    fn default_for(plant: PlantKind) -> Self;
}

impl ControllerPlant for ControllerId {
    fn plant(self) -> PlantKind {
        match self {
            Self::Fuzzy | Self::Lqr => PlantKind::Trms,
            Self::Dilqr | Self::Ccpid => PlantKind::Tras,
        }
    }

    fn default_for(plant: PlantKind) -> Self {
        match plant {
            PlantKind::Trms => Self::Fuzzy,
            PlantKind::Tras => Self::Dilqr,
        }
    }
}

/// The controller named `name` (as in a tuned-parameter file); [`ControllerError::Unknown`]
/// if none is.
pub fn by_name(name: &str) -> Result<ControllerId, ControllerError> {
    ControllerId::from_name(name).ok_or_else(|| ControllerError::Unknown(name.to_string()))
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
        controller: ControllerId,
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
        controller: ControllerId,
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

/// How a report names a controller run in a number format.
pub trait ArithmeticLabel {
    /// The name a report gives `controller` run in this format: the controller's own for
    /// `f32`, with ` (fixed point)` appended for fixed point.
    fn label(self, controller: &str) -> String;
}

impl ArithmeticLabel for Arithmetic {
    fn label(self, controller: &str) -> String {
        match self {
            Self::F32 => controller.to_string(),
            Self::Fixed => format!("{controller} (fixed point)"),
        }
    }
}

/// Build `kind` for the paper's rig of `plant` at control period `dt` (s).
pub fn build(
    kind: ControllerId,
    plant: PlantKind,
    dt: f64,
) -> Result<Box<dyn Controller>, ControllerError> {
    build_on(kind, &rig::paper(plant), dt)
}

/// Build `kind` with the settings of `rig` (its controller table, limits and plausibility) at
/// control period `dt` (s).
pub fn build_on(
    kind: ControllerId,
    rig: &Rig,
    dt: f64,
) -> Result<Box<dyn Controller>, ControllerError> {
    build_arith(kind, Arithmetic::F32, rig, dt)
}

/// [`build_on`] in number format `arith` (every controller has a fixed-point form:
/// `docs/fixed-point.md`).
pub fn build_arith(
    kind: ControllerId,
    arith: Arithmetic,
    rig: &Rig,
    dt: f64,
) -> Result<Box<dyn Controller>, ControllerError> {
    let (controller, _) = build_parts(kind, arith, rig, dt, None)?;
    Ok(controller)
}

/// A controller with the parameter table it runs on a board ([`build_tunable`]).
pub trait Tunable: Controller {
    /// Apply a changed table (the session's rule: `twinrotor_runtime::params`); refused: the
    /// controller is unchanged.
    fn apply(&mut self, table: &ParamTable) -> Result<(), Refusal>;
}

/// A controller and how a table is applied to it (`None`: it has no table).
struct Tuned<C> {
    controller: C,
    apply: Option<Apply<C>>,
}

impl<C: Controller> Controller for Tuned<C> {
    fn step(&mut self, reference: &Reference, measurement: &Measurement) -> Command {
        self.controller.step(reference, measurement)
    }
    fn reset(&mut self) {
        self.controller.reset();
    }
    fn period(&self) -> f32 {
        self.controller.period()
    }
    fn rejection(&self) -> Option<twinrotor_core::Rejection> {
        self.controller.rejection()
    }
    fn latched(&self) -> Option<twinrotor_core::Rejection> {
        self.controller.latched()
    }
}

impl<C: Controller> Tunable for Tuned<C> {
    fn apply(&mut self, table: &ParamTable) -> Result<(), Refusal> {
        match self.apply {
            Some(apply) => apply(&mut self.controller, table),
            None => Err(Refusal::UnknownIndex),
        }
    }
}

/// `kind` in `arith` with the settings of `rig` at `dt`, as the firmware builds it, and its
/// parameter table on top of the build's configuration checksum `base` (`None`: the
/// controller has none); the one place that maps a controller and format to its factory
/// (`twinrotor_runtime::build`).
pub fn build_tunable(
    kind: ControllerId,
    arith: Arithmetic,
    rig: &Rig,
    dt: f64,
    base: u32,
) -> Result<(Box<dyn Tunable>, Option<ParamTable>), ControllerError> {
    build_parts(kind, arith, rig, dt, Some(base))
}

/// [`build_tunable`]; without a `base` no table is wanted, and the stability model behind
/// its guard is not computed (`build_arith`, which `run`, `robust` and `tune` call per run).
fn build_parts(
    kind: ControllerId,
    arith: Arithmetic,
    rig: &Rig,
    dt: f64,
    base: Option<u32>,
) -> Result<(Box<dyn Tunable>, Option<ParamTable>), ControllerError> {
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
    fn make<B: Build>(
        dt32: f32,
        config: B::Config,
        guard: Guard,
        base: u32,
    ) -> Result<(Box<dyn Tunable>, Option<ParamTable>), twinrotor_core::antiwindup::ConfigError>
    where
        B::Controller: 'static,
    {
        let params = B::params(&config, guard, base);
        let controller = B::build(dt32, config)?;
        let (table, apply) = match params {
            Some((table, apply)) => (Some(table), Some(apply)),
            None => (None, None),
        };
        Ok((Box::new(Tuned { controller, apply }), table))
    }
    // The stability check of a parameter change: the controller's design model, from the
    // rig as the build script generates it.
    let g = match (kind, base) {
        (ControllerId::Lqr, Some(_)) => Guard::Lqr(rig.lqr_model()?),
        (ControllerId::Ccpid, Some(_)) => Guard::Ccpid(rig.ccpid_model()?),
        _ => Guard::None,
    };
    let base = base.unwrap_or_default();
    // One arm per controller and format: a new fixed-point controller is one arm here. The
    // constructors and tables are the firmware's (`twinrotor_runtime::build`).
    match (kind, arith) {
        (ControllerId::Fuzzy, Arithmetic::F32) => {
            make::<build::Fuzzy>(dt32, rig.fuzzy_config()?, g, base)
        }
        (ControllerId::Fuzzy, Arithmetic::Fixed) => {
            make::<build::FuzzyFixed>(dt32, rig.fuzzy_config()?, g, base)
        }
        (ControllerId::Lqr, Arithmetic::F32) => {
            make::<build::Lqr>(dt32, rig.lqr_config()?, g, base)
        }
        (ControllerId::Lqr, Arithmetic::Fixed) => {
            make::<build::LqrFixed>(dt32, rig.lqr_config()?, g, base)
        }
        (ControllerId::Dilqr, Arithmetic::F32) => {
            make::<build::Dilqr>(dt32, dilqr_config(rig, dt)?, g, base)
        }
        (ControllerId::Dilqr, Arithmetic::Fixed) => {
            make::<build::DilqrFixed>(dt32, dilqr_config(rig, dt)?, g, base)
        }
        (ControllerId::Ccpid, Arithmetic::F32) => {
            make::<build::Ccpid>(dt32, rig.ccpid_config()?, g, base)
        }
        (ControllerId::Ccpid, Arithmetic::Fixed) => {
            make::<build::CcpidFixed>(dt32, rig.ccpid_config()?, g, base)
        }
    }
    .map_err(bad)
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
