//! The controllers by name, built with their default gains for a plant and control period.

use twinrotor_core::Controller;
use twinrotor_core::dilqr::{Dilqr, DilqrConfig, PlaneGains};
use twinrotor_core::fuzzy::FuzzyController;
use twinrotor_core::lqr::{LqrPid, LqrPidConfig};
use twinrotor_core::pid::{CrossCoupledPid, CrossCoupledPidConfig};
use twinrotor_design::{DilqrPlaneDesign, dilqr_printed};
use twinrotor_plant::TrasPlane;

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
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                format!("unknown controller '{s}' (expected fuzzy, lqr, dilqr or ccpid)")
            })
    }
}

/// Build `kind` for `plant` at control period `dt` (s), with its default gains.
pub fn build(
    kind: ControllerKind,
    plant: PlantKind,
    dt: f64,
) -> Result<Box<dyn Controller>, String> {
    if kind.plant() != plant {
        return Err(format!(
            "controller '{}' is designed for the {}, not the {}",
            kind.name(),
            kind.plant().name(),
            plant.name()
        ));
    }
    let dt32 = dt as f32;
    let bad = |e: twinrotor_core::antiwindup::ConfigError| format!("{}: {e:?}", kind.name());
    Ok(match kind {
        ControllerKind::Fuzzy => Box::new(FuzzyController::taskin(dt32)),
        ControllerKind::Lqr => Box::new(LqrPid::new(dt32, LqrPidConfig::TASKIN).map_err(bad)?),
        ControllerKind::Dilqr => Box::new(Dilqr::new(dt32, dilqr_paper_config(dt)?).map_err(bad)?),
        ControllerKind::Ccpid => {
            Box::new(CrossCoupledPid::new(dt32, CrossCoupledPidConfig::TRAS).map_err(bad)?)
        }
    })
}

/// The DILQRC as the paper designs it: LQR on the printed Eq. 11/12 with Table 2's weights
/// (read as `diag(q, 0, 0, q)`), observers at 5× / 0.25× the controller poles, discretised
/// (ZOH) at the control period `dt`.
pub fn dilqr_paper_config(dt: f64) -> Result<DilqrConfig, String> {
    let plane = |p: TrasPlane| {
        dilqr_printed(p, dt)
            .map(|d| plane_gains(&d))
            .map_err(|e| format!("DILQRC design failed for the {p:?} plane: {e}"))
    };
    Ok(DilqrConfig::tras([
        plane(TrasPlane::Horizontal)?,
        plane(TrasPlane::Vertical)?,
    ]))
}

/// The `f32` gain data the controller runs from a host design.
pub fn plane_gains(d: &DilqrPlaneDesign) -> PlaneGains {
    let v = |x: &[f64; 3]| x.map(|e| e as f32);
    PlaneGains {
        a_d: d.a_d.map(|row| v(&row)),
        b_d: v(&d.b_d),
        l: v(&d.l_d),
        k: v(&d.k),
        k_e: d.k_e as f32,
    }
}
