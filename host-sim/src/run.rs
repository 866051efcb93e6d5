//! One closed-loop run from names and options: what the `run` command and the tests call.

use std::path::PathBuf;

use twinrotor_core::Controller;
use twinrotor_rig::Rig;

use crate::controllers::{
    self, Arithmetic, ArithmeticLabel as _, ControllerError, ControllerId, ControllerPlant,
};
use crate::faults::{Fault, FaultError, FaultOutcome, Injector, Recovery, TwinSender};
use crate::metrics::AxisMetrics;
pub use crate::plant::PlantModel;
use crate::plant::PlantModelError;
use crate::report::{RunReport, RunSettings, ScenarioMetrics, missing_step_metrics};
use crate::rig::RigChoiceError;
use crate::scenario::excitation::OpenLoop;
use crate::scenario::{PlantKind, Scenario, ScenarioError, Start};
use crate::scenario_file::ScenarioFileError;
use crate::sim::SimError;
use crate::tick::{ConfigError, SimConfig, TickSink, Trajectory};
use crate::tuning::{TunedParams, TuningError, controller_from_params_on};

/// Why a run could not start or stopped: one line naming the option, with the cause where there
/// is one.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The options do not fit together: the one-line reason naming them.
    #[error("{0}")]
    Invalid(String),
    /// The scenario could not be chosen or read.
    #[error(transparent)]
    Scenario(#[from] ScenarioFileError),
    /// The scenario cannot run at this period on this rig.
    #[error(transparent)]
    ScenarioCheck(#[from] ScenarioError),
    /// The rig is of another plant.
    #[error(transparent)]
    Rig(#[from] RigChoiceError),
    /// The plant model could not be built.
    #[error(transparent)]
    Plant(#[from] PlantModelError),
    /// The controller could not be named or built.
    #[error(transparent)]
    Controller(#[from] ControllerError),
    /// The tuned-parameter file was rejected.
    #[error(transparent)]
    Tuned(#[from] TuningError),
    /// The run's settings are unusable.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// An injected fault was rejected.
    #[error(transparent)]
    Fault(#[from] FaultError),
    /// The closed loop stopped early.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The fault-free twin of a faulted run panicked.
    #[error("the fault-free twin run panicked")]
    TwinPanicked,
}

/// What to run. `None` fields take the plant's / scenario's defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// Plant model.
    pub plant: PlantKind,
    /// Controller; default per plant ([`ControllerPlant::default_for`]).
    pub controller: Option<ControllerId>,
    /// Scenario name; default per plant.
    pub scenario: Option<String>,
    /// A scenario file ([`crate::scenario_file`]), instead of a named scenario.
    pub scenario_file: Option<PathBuf>,
    /// Control period override, s.
    pub dt: Option<f64>,
    /// Run length override, s.
    pub duration: Option<f64>,
    /// RK4 steps per control period.
    pub substeps: u32,
    /// Angle measurement noise, rad (standard deviation).
    pub noise_std: f64,
    /// Noise seed.
    pub seed: u64,
    /// Report the measured angles as the rig's quadrature counters do ([`crate::counter`]).
    pub quantise: bool,
    /// TRAS: decoupled model (coupling terms off).
    pub decoupled: bool,
    /// A tuned-parameter file (`twinrotor-sim tune --out`) whose controller replaces the named one.
    pub params: Option<PathBuf>,
    /// Injected faults ([`crate::faults`]).
    pub faults: Vec<Fault>,
    /// The rig (`--rig`; its kind must be `plant`); `None`: the paper's rig of `plant`.
    pub rig: Option<Rig>,
    /// The number format of the built-in controller (`--arith`).
    pub arith: Arithmetic,
    /// Where the plant starts (`--start`); `None`: the scenario's.
    pub start: Option<Start>,
}

impl RunOptions {
    /// The defaults for a plant.
    pub fn new(plant: PlantKind) -> Self {
        Self {
            plant,
            controller: None,
            scenario: None,
            scenario_file: None,
            dt: None,
            duration: None,
            substeps: 1,
            noise_std: 0.0,
            seed: 0,
            quantise: false,
            decoupled: false,
            params: None,
            faults: Vec::new(),
            rig: None,
            arith: Arithmetic::F32,
            start: None,
        }
    }

    /// The same options with a controller and scenario named.
    pub fn with(mut self, controller: ControllerId, scenario: &str) -> Self {
        self.controller = Some(controller);
        self.scenario = Some(scenario.into());
        self
    }
}

/// Run a scenario, compute its metrics and record its trajectory (what figures need).
pub fn run(options: &RunOptions) -> Result<(RunReport, Trajectory), RunError> {
    let mut trajectory = Trajectory::default();
    let report = run_into(options, &mut trajectory)?;
    Ok((report, trajectory))
}

/// Run a scenario and compute its metrics while it runs, handing every tick to `sink` too (a
/// [`crate::sim::CsvWriter`], a [`Trajectory`], or `None::<Trajectory>` for nothing): memory
/// stays constant unless the sink keeps the ticks.
pub fn run_into(options: &RunOptions, sink: &mut impl TickSink) -> Result<RunReport, RunError> {
    Ok(run_with_faults(options, sink)?.0)
}

/// [`run_into`], with what the injected faults did (`None` when nothing was injected).
pub fn run_with_faults(
    options: &RunOptions,
    sink: &mut impl TickSink,
) -> Result<(RunReport, Option<FaultOutcome>), RunError> {
    let setup = Setup::new(options)?;
    if options.faults.is_empty() {
        let axes = setup.metrics(&setup.plant, sink)?;
        return Ok((setup.report(axes), None));
    }
    let mut injector = Injector::new(&options.faults, &setup.config)?;
    let (to_recovery, twin) = crate::batch::channel();
    let setup = &setup;
    std::thread::scope(|scope| {
        // The same run without faults, which the recovery band is around (module docs of
        // `faults`): same plant, seed and noise, so it matches tick for tick until a fault.
        let twin_run = scope.spawn(move || -> Result<(), RunError> {
            let mut sender = TwinSender::new(to_recovery);
            let mut controller = setup.controller()?;
            setup.plant.simulate_into(
                controller.as_mut(),
                &setup.scenario,
                &setup.config,
                &mut sender,
            )?;
            Ok(sender.finish().map_err(SimError::from)?)
        });
        // `recovery` (the twin's receiver) is dropped when this returns, so a stopped faulted
        // run never leaves the twin blocked.
        let faulted = || -> Result<_, RunError> {
            let mut recovery =
                Recovery::new(injector.last_end(), &setup.scenario, &setup.config, twin);
            let mut controller = setup.controller()?;
            let mut sinks = (ScenarioMetrics::new(&setup.scenario), (&mut recovery, sink));
            setup.plant.simulate_with_faults(
                controller.as_mut(),
                &setup.scenario,
                &setup.config,
                &mut injector,
                &mut sinks,
            )?;
            Ok((sinks.0.finish(), recovery.times()))
        };
        let faulted = faulted();
        let twin_result = twin_run.join().map_err(|_| RunError::TwinPanicked)?;
        let (axes, recovery_time) = faulted?;
        twin_result?;
        let outcome = FaultOutcome {
            injector,
            recovery_time,
        };
        Ok((setup.report(axes), Some(outcome)))
    })
}

/// Everything a run needs, checked: scenario, settings, the plant and how to build the
/// controller (fresh for each run, so that one setup serves many plants).
#[derive(Clone, Debug)]
pub struct Setup {
    /// The scenario.
    pub scenario: Scenario,
    /// The simulation settings.
    pub config: SimConfig,
    /// The nominal plant.
    pub plant: PlantModel,
    /// The controller's name as reported (with the tuned-parameter file, if any).
    pub controller_name: String,
    /// TRAS: the decoupled model was asked for (reported with the settings).
    pub decoupled: bool,
    /// The rig whose plant and controller settings run.
    pub rig: Rig,
    controller: ControllerSource,
}

/// Where the controller comes from.
#[derive(Clone, Debug)]
enum ControllerSource {
    /// Built in, with its default gains, in a number format.
    Builtin(ControllerId, Arithmetic),
    /// A tuned-parameter file's text.
    Tuned(String),
    /// None: the scenario's open-loop commands.
    OpenLoop,
}

impl Setup {
    /// Check `options` and resolve every default.
    pub fn new(options: &RunOptions) -> Result<Self, RunError> {
        let plant = options.plant;
        let mut scenario = crate::scenario_file::resolve(
            options.scenario.as_deref(),
            options.scenario_file.as_deref(),
            plant,
        )?;
        scenario.start = options.start.unwrap_or(scenario.start);
        if scenario.plant != plant {
            return Err(RunError::Invalid(format!(
                "scenario '{}' is for the {}, not the {}",
                scenario.name,
                scenario.plant.name(),
                plant.name()
            )));
        }
        let kind = options
            .controller
            .unwrap_or_else(|| ControllerId::default_for(plant));
        if options.decoupled && plant != PlantKind::Tras {
            return Err(PlantModelError::DecoupledTrms.into());
        }
        let rig = match &options.rig {
            Some(rig) => {
                crate::rig::check_kind(rig, plant, &format!("rig \"{}\"", rig.name))?;
                rig.clone()
            }
            None => crate::rig::paper(plant),
        };
        let mut config = SimConfig::for_scenario(&scenario);
        config.dt = options.dt.unwrap_or(rig.control.period_s);
        config.duration = options.duration.unwrap_or(config.duration);
        config.substeps = options.substeps;
        config.noise_std = options.noise_std;
        config.seed = options.seed;
        config.quantise = options.quantise;
        config.validate()?;
        scenario.check_against(config.dt, &rig.plausibility.reference_angle)?;
        let open_loop = scenario.command.is_some();
        if open_loop && (options.controller.is_some() || options.params.is_some()) {
            return Err(RunError::Invalid(format!(
                "scenario '{}' is open loop (it gives the motor commands): no controller or \
                 tuned parameters apply",
                scenario.name
            )));
        }
        if options.arith != Arithmetic::F32 && (open_loop || options.params.is_some()) {
            return Err(RunError::Invalid(format!(
                "--arith {} applies to the built-in controllers, not to {}",
                options.arith.name(),
                if open_loop {
                    "an open-loop scenario"
                } else {
                    "a tuned-parameter file"
                }
            )));
        }
        let (controller_name, controller) = match &options.params {
            None if open_loop => ("open loop".to_string(), ControllerSource::OpenLoop),
            None => (
                options.arith.label(kind.name()),
                ControllerSource::Builtin(kind, options.arith),
            ),
            Some(path) => {
                let text = TunedParams::read_text(path)?;
                let tuned = TunedParams::from_json(&text)?.controller;
                if options.controller.is_some_and(|c| c != tuned) {
                    return Err(RunError::Invalid(format!(
                        "{} holds {} parameters, not {}",
                        path.display(),
                        tuned.name(),
                        kind.name()
                    )));
                }
                (
                    format!("{} (tuned: {})", tuned.name(), path.display()),
                    ControllerSource::Tuned(text),
                )
            }
        };
        let setup = Self {
            scenario,
            config,
            plant: PlantModel::of_rig(&rig, options.decoupled)?,
            decoupled: options.decoupled,
            rig,
            controller_name,
            controller,
        };
        setup.controller()?;
        Ok(setup)
    }

    /// A fresh controller.
    pub fn controller(&self) -> Result<Box<dyn Controller>, RunError> {
        match &self.controller {
            ControllerSource::Builtin(kind, arith) => Ok(controllers::build_arith(
                *kind,
                *arith,
                &self.rig,
                self.config.dt,
            )?),
            ControllerSource::Tuned(text) => Ok(controller_from_params_on(
                text,
                &self.rig,
                Some(self.config.dt),
            )?),
            ControllerSource::OpenLoop => match &self.scenario.command {
                Some(command) => Ok(Box::new(OpenLoop::new(command.clone(), self.config.dt))),
                None => Err(RunError::Invalid(format!(
                    "scenario '{}' has no commands",
                    self.scenario.name
                ))),
            },
        }
    }

    /// Run a fresh controller on `plant`, ticks to `sink`; the metrics, computed while it runs.
    pub fn metrics(
        &self,
        plant: &PlantModel,
        sink: &mut impl TickSink,
    ) -> Result<[AxisMetrics; 2], RunError> {
        let mut controller = self.controller()?;
        let mut sinks = (ScenarioMetrics::new(&self.scenario), sink);
        plant.simulate_into(
            controller.as_mut(),
            &self.scenario,
            &self.config,
            &mut sinks,
        )?;
        Ok(sinks.0.finish())
    }

    /// The report of a run with these settings and metrics.
    pub fn report(&self, axes: [AxisMetrics; 2]) -> RunReport {
        RunReport {
            plant: self.plant.kind(),
            controller: self.controller_name.clone(),
            scenario: self.scenario.name.into(),
            dt: self.config.dt,
            duration: self.config.duration,
            axes,
            settings: RunSettings::of(&self.config, self.decoupled, self.scenario.start),
            missing_step_metrics: missing_step_metrics(&self.scenario, &axes),
        }
    }
}
