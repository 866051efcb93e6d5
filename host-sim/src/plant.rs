//! The plant adapter: a TRMS or TRAS model, built from a rig, that runs any controller through
//! a scenario (the closed loop of [`crate::sim`]).

use twinrotor_core::Controller;
use twinrotor_plant::{Tras, Trms};
use twinrotor_rig::Rig;

use crate::faults::Injector;
use crate::rig::RigChoiceError;
use crate::scenario::{PlantKind, Scenario};
use crate::sim::{SimError, simulate_with_faults};
use crate::tick::{SimConfig, TickSink};

/// Why a rig's plant model could not be built.
#[derive(Debug, thiserror::Error)]
pub enum PlantModelError {
    /// `--decoupled` on a TRMS rig.
    #[error("--decoupled applies to the tras only")]
    DecoupledTrms,
    /// The rig is not of the plant asked for.
    #[error(transparent)]
    Rig(#[from] RigChoiceError),
}

/// A plant model with its parameters (held by value: copied once per run, never per tick).
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum PlantModel {
    /// The TRMS.
    Trms(Trms),
    /// The TRAS.
    Tras(Tras),
}

impl PlantModel {
    /// The paper's model of `kind` (`decoupled`: the TRAS without its coupling terms).
    pub fn nominal(kind: PlantKind, decoupled: bool) -> Self {
        match kind {
            PlantKind::Trms => Self::Trms(twinrotor_rig::papers::taskin_trms()),
            PlantKind::Tras => {
                let tras = twinrotor_rig::papers::inteco_tras();
                Self::Tras(if decoupled { tras.decoupled() } else { tras })
            }
        }
    }

    /// The model of `rig` (`decoupled`: a TRAS without its coupling terms).
    pub fn of_rig(rig: &Rig, decoupled: bool) -> Result<Self, PlantModelError> {
        Ok(match rig.kind() {
            PlantKind::Trms if decoupled => {
                return Err(PlantModelError::DecoupledTrms);
            }
            PlantKind::Trms => Self::Trms(crate::rig::trms(rig)?),
            PlantKind::Tras => Self::Tras(crate::rig::tras(rig, decoupled)?),
        })
    }

    /// Which plant.
    pub fn kind(&self) -> PlantKind {
        match self {
            Self::Trms(_) => PlantKind::Trms,
            Self::Tras(_) => PlantKind::Tras,
        }
    }

    /// Multiply each physical parameter by `factor(name)` (the plant's `scale_physical`).
    pub fn scale_physical(&mut self, factor: impl FnMut(&'static str) -> f64) {
        match self {
            Self::Trms(p) => p.params.scale_physical(factor),
            Self::Tras(p) => p.params.scale_physical(factor),
        }
    }

    /// The fit keys of the motors' lags (`[actuator] lag_s`), in motor order: `lag_p, lag_y`
    /// (TRMS: pitch, yaw motor), `lag_h, lag_v` (TRAS: tail, main rotor).
    pub fn lag_names(&self) -> [&'static str; 2] {
        match self {
            Self::Trms(_) => ["lag_p", "lag_y"],
            Self::Tras(_) => ["lag_h", "lag_v"],
        }
    }

    /// Each motor's lag time constant, s (`[actuator] lag_s`).
    pub fn motor_lag(&self) -> [f64; 2] {
        match self {
            Self::Trms(p) => p.params.motor_lag,
            Self::Tras(p) => p.params.motor_lag,
        }
    }

    /// The same model with the motors' lags `lag`, s.
    pub fn with_motor_lag(mut self, lag: [f64; 2]) -> Self {
        match &mut self {
            Self::Trms(p) => p.params.motor_lag = lag,
            Self::Tras(p) => p.params.motor_lag = lag,
        }
        self
    }

    /// Multiply each uncertain parameter by `factor(name)`: the physical ones
    /// ([`Self::scale_physical`]), then each motor lag that is not 0 ([`Self::lag_names`]; a
    /// rig without lags has nothing more to draw, so its robustness samples stay as they were).
    pub fn scale_uncertain(&mut self, mut factor: impl FnMut(&'static str) -> f64) {
        self.scale_physical(&mut factor);
        let names = self.lag_names();
        let mut lag = self.motor_lag();
        for (tau, name) in lag.iter_mut().zip(names) {
            if *tau > 0.0 {
                *tau *= factor(name);
            }
        }
        *self = self.with_motor_lag(lag);
    }

    /// The names [`Self::scale_uncertain`] scales, in its order.
    pub fn uncertain_names(&self) -> Vec<&'static str> {
        let mut names = Vec::new();
        self.clone().scale_uncertain(|name| {
            names.push(name);
            1.0
        });
        names
    }

    /// The names of the physical parameters, in [`Self::scale_physical`] order.
    pub fn physical_names(&self) -> Vec<&'static str> {
        let mut names = Vec::new();
        self.clone().scale_physical(|name| {
            names.push(name);
            1.0
        });
        names
    }

    /// Run `controller` on this plant through `scenario` (from where its
    /// [`start`](Scenario::start) says), ticks to `sink`.
    pub fn simulate_into(
        &self,
        controller: &mut dyn Controller,
        scenario: &Scenario,
        config: &SimConfig,
        sink: &mut impl TickSink,
    ) -> Result<(), SimError> {
        self.simulate_with_faults(controller, scenario, config, &mut Injector::none(), sink)
    }

    /// [`Self::simulate_into`] with `faults` injected.
    pub fn simulate_with_faults(
        &self,
        controller: &mut dyn Controller,
        scenario: &Scenario,
        config: &SimConfig,
        faults: &mut Injector,
        sink: &mut impl TickSink,
    ) -> Result<(), SimError> {
        match self {
            Self::Trms(p) => {
                let x0 = scenario.start.state(p);
                simulate_with_faults(p, x0, controller, scenario, config, faults, sink)
            }
            Self::Tras(p) => {
                let x0 = scenario.start.state(p);
                simulate_with_faults(p, x0, controller, scenario, config, faults, sink)
            }
        }
    }
}
