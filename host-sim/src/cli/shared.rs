//! Options several subcommands share, declared once so that their names, help texts and
//! defaults cannot drift apart.

use crate::cli::CliError;
use std::path::{Path, PathBuf};

use crate::controllers::{Arithmetic, ControllerId, ControllerPlant as _};
use crate::pil::Plan;
use crate::scenario::{PlantKind, Scenario, Start};
use twinrotor_rig::Rig;

/// Which scenario a run follows: a built-in one by name, or a scenario file (not both).
#[derive(clap::Args, Clone, Debug, Default, PartialEq)]
pub struct ScenarioArgs {
    /// Scenario name (see `twinrotor-sim scenarios`; default: taskin-case1 on the trms,
    /// tras-step on the tras).
    #[arg(id = "scenario", long = "scenario", value_name = "NAME")]
    pub name: Option<String>,
    /// A scenario file instead of a named scenario (docs/scenario-files.md).
    #[arg(id = "scenario_file", long = "scenario-file", value_name = "FILE.toml")]
    pub file: Option<PathBuf>,
}

impl ScenarioArgs {
    /// The name given, if any.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The file given, if any.
    pub fn file(&self) -> Option<&Path> {
        self.file.as_deref()
    }

    /// The scenario: the file, the named one, or `plant`'s default; one line if both are
    /// given or either cannot be read.
    pub fn resolve(&self, plant: PlantKind) -> Result<Scenario, CliError> {
        Ok(crate::scenario_file::resolve(
            self.name(),
            self.file(),
            plant,
        )?)
    }
}

/// A board on a serial port (`hil`, `board`).
#[derive(clap::Args, Clone, Debug, PartialEq)]
pub struct SerialArgs {
    /// Serial device of the board (e.g. /dev/ttyACM0, the NUCLEO's ST-LINK virtual COM port).
    // An `Option` that clap requires: so that `board`, whose subcommand `board check` has its
    // own, parses without it (clap's derive rejects a missing `String` even when negated).
    #[arg(long, required = true)]
    pub port: Option<String>,
    /// Baud rate (the firmware's USART2 runs at 921 600).
    #[arg(long, default_value_t = 921_600)]
    pub baud: u32,
    /// Bound on the board's Hello after the port opened, ms (it repeats it until answered).
    #[arg(long, default_value_t = 10_000)]
    pub hello_timeout_ms: u64,
}

impl SerialArgs {
    /// The serial device (clap requires `--port`; empty only where a subcommand negated it).
    pub fn port(&self) -> &str {
        self.port.as_deref().unwrap_or_default()
    }
}

/// The scenario a run follows and how long it runs (`run`, `robust`, `pil`, `hil`, `board`).
#[derive(clap::Args, Clone, Debug, Default, PartialEq)]
pub struct ScenarioRunArgs {
    /// The scenario (`--scenario NAME` or `--scenario-file FILE.toml`).
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Run length, s (default: the scenario's; at most 1e8 control periods).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Where the plant starts: `zero`, at rest at angle 0 (the papers' runs); `rest`, at rest
    /// at the rig's `[encoder] rest_angle` (on its lower stop, say: the run predicts the
    /// take-off; docs/plant-stops.md). Default: the scenario's (`start` in a scenario file,
    /// `zero` for the built-in ones).
    #[arg(long, value_enum)]
    pub start: Option<Start>,
}

impl ScenarioRunArgs {
    /// The scenario name given, if any.
    pub fn name(&self) -> Option<&str> {
        self.scenario.name()
    }

    /// The scenario file given, if any.
    pub fn file(&self) -> Option<&Path> {
        self.scenario.file()
    }

    /// `scenario` with the `--start` given, if any.
    pub fn started(&self, mut scenario: Scenario) -> Scenario {
        scenario.start = self.start.unwrap_or(scenario.start);
        scenario
    }
}

/// The number format of the controller (`run`, `pil`, `hil`, `board`, `sim-board`).
#[derive(clap::Args, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ArithArgs {
    /// Number format of the controller: `f32`, or `fixed` (fixed point, the controller for
    /// cores without an FPU: docs/fixed-point.md; the firmware built with its `fixed`
    /// feature). Part of the arming checksum: a firmware built for the other format refuses
    /// to arm.
    #[arg(long, value_enum, default_value_t)]
    pub arith: Arithmetic,
}

/// What a lockstep run against firmware (`pil`, `hil`) follows and writes: the same options
/// and meaning as the `run --sensor encoder` it equals (and `run` takes them too).
#[derive(clap::Args, Clone, Debug, Default, PartialEq)]
pub struct LockstepArgs {
    /// The scenario and the run length (`--scenario`, `--scenario-file`, `--duration`).
    #[command(flatten)]
    pub scenario: ScenarioRunArgs,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write the trajectory as CSV to this file, one row per control period: t_s (s); per
    /// axis r_ (reference, rad), rdot_ (rad/s), y_ (controlled angle, rad), ydot_ (rad/s),
    /// u_ (command, V on the trms, normalised on the tras), meas_ (measured angle with noise
    /// and quantisation, rad). t_s, u_ and meas_ are the experiment log `identify` reads.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Draw the run as SVG: per axis the angle against its reference (rad) and the motor
    /// command (V on the trms, normalised on the tras).
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// The number format (`--arith`).
    #[command(flatten)]
    pub format: ArithArgs,
    /// Change one of the firmware's parameters during the run (repeatable): `PERIOD:NAME=VALUE`
    /// sends `ParamSet` just before the measurement of period PERIOD (from 0 at t = 0), as the
    /// live view does on a board (docs/live-tuning.md; names: `board params list`). A refused
    /// change ends the run. Needs the firmware runtime (`--sensor encoder`, `pil`, `hil`).
    #[arg(long = "set", value_name = "PERIOD:NAME=VALUE")]
    pub set: Vec<crate::pil::params::NamedChange>,
    /// The live view and the telemetry stream (`--live`, `--udp`, `--udp-every`; with the
    /// firmware runtime: `--sensor encoder`, `pil`, `hil`).
    #[command(flatten)]
    pub view: super::live::LiveArgs,
}

impl LockstepArgs {
    /// The live view and the stream of `plan`'s run, with the parameter table the firmware
    /// built from the plan's rig starts with (the one it arms with).
    pub fn live(&self, plan: &Plan) -> Result<super::live::Live, CliError> {
        let table = if self.view.live {
            let (_, table) = crate::controllers::build_tunable(
                plan.controller,
                plan.arith,
                &plan.rig,
                plan.rig.control.period_s,
                0,
            )?;
            table
                .map(|t| crate::pil::params::from_table(&t))
                .unwrap_or_default()
        } else {
            Vec::new()
        };
        self.view
            .start(plan.controller.plant(), plan.controller, table)
    }
}

impl LockstepArgs {
    /// The plan of the run of `kind` on `rig` in the chosen number format; checks the plot
    /// file can be written before anything runs.
    pub fn plan(&self, kind: ControllerId, rig: Rig) -> Result<Plan, CliError> {
        let plan = plan(
            kind,
            self.scenario.name(),
            self.scenario.file(),
            self.scenario.duration,
            rig,
        )?
        .with_arith(self.format.arith)?;
        super::outputs::create_plot(self.plot.as_deref())?;
        let periods = plan.config.ticks();
        if let Some(late) = self.set.iter().find(|c| c.period >= periods) {
            return Err(CliError::from(format!(
                "--set {}:{}: the run has periods 0 to {}",
                late.period,
                late.name,
                periods.saturating_sub(1)
            )));
        }
        let scenario = self.scenario.started(plan.scenario);
        Ok(Plan {
            scenario,
            changes: self.set.clone(),
            ..plan
        })
    }
}

/// The plan of a `pil` or `hil` run on `rig`: the named scenario, or the scenario file
/// (closed loop, for the controller's plant; run length: `duration`, else the file's).
pub(crate) fn plan(
    kind: ControllerId,
    name: Option<&str>,
    file: Option<&Path>,
    duration: Option<f64>,
    rig: Rig,
) -> Result<Plan, CliError> {
    let Some(path) = file else {
        let plan = Plan::on_rig(kind, name, duration, rig)?;
        plan.scenario
            .check_against(plan.config.dt, &plan.rig.plausibility.reference_angle)?;
        return Ok(plan);
    };
    if name.is_some() {
        return Err("give --scenario or --scenario-file, not both".into());
    }
    let scenario = crate::scenario_file::load(path)?;
    if scenario.plant != kind.plant() {
        return Err(CliError::from(format!(
            "{}: the scenario is for the {}, but controller '{}' for the {}",
            path.display(),
            scenario.plant.name(),
            kind.name(),
            kind.plant().name()
        )));
    }
    if scenario.command.is_some() {
        return Err(CliError::from(format!(
            "{}: an open-loop scenario runs no controller: use `run`",
            path.display()
        )));
    }
    let mut plan = Plan::on_rig(kind, None, duration.or(Some(scenario.duration)), rig)?;
    plan.scenario = scenario;
    plan.scenario
        .check_against(plan.config.dt, &plan.rig.plausibility.reference_angle)?;
    Ok(plan)
}
