//! The controllers by name, built with their default gains for a plant and control period.

use twinrotor_core::Controller;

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
    let _ = dt;
    Err(format!("controller '{}' is not available yet", kind.name()))
}
