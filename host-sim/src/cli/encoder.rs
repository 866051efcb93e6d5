//! `twinrotor-sim run --sensor encoder`: the scenario through the firmware runtime on the host,
//! exactly as `pil` (QEMU) and `hil` (a board) run it, so its output equals theirs bit for bit.
//!
//! `--sensor ideal` (the default) feeds the controller the plant's true angles and rates (the
//! papers' set-up, what `reproduce` uses). `--sensor encoder` sends integer encoder counts at
//! the rig's resolution to `twinrotor-runtime`, which derives angles and rates as the firmware
//! does (16-bit counters, the rate filter) and steps the controller through its `ControlLoop`:
//! the prediction of what the firmware will do on the rig.

use crate::cli::CliError;
use std::path::PathBuf;

use clap::ValueEnum;

use crate::controllers::{ControllerId, ControllerPlant as _};
use crate::pil::{HostRuntime, flags_text, thousands};
use crate::scenario::PlantKind;

/// What the controller of a `run` measures.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum SensorModel {
    /// The plant's true angles and rates (the papers' reproduction).
    #[default]
    Ideal,
    /// Encoder counts through the firmware runtime (equals `pil` and `hil`).
    Encoder,
}

/// What an encoder run takes from the `run` options.
#[derive(Clone, Debug, PartialEq)]
pub struct EncoderRun {
    /// The plant the `run` resolved.
    pub plant: PlantKind,
    /// The controller (default: the plant's).
    pub controller: Option<ControllerId>,
    /// The scenario, the run length, the outputs and the number format: the options of
    /// `pil` and `hil`, which this run equals.
    pub run: super::shared::LockstepArgs,
    /// `run` options the runtime fixes itself, by flag name, that were given anyway.
    pub fixed_by_runtime: Vec<&'static str>,
    /// The rig file (`--rig`; default: the paper's rig of the plant).
    pub rig: Option<PathBuf>,
}

/// Run it and print the report like `pil`.
pub fn execute(run: &EncoderRun) -> Result<(), CliError> {
    if let Some(flag) = run.fixed_by_runtime.first() {
        return Err(CliError::from(format!(
            "--{flag} cannot be combined with --sensor encoder (the firmware runtime fixes the \
             period, the encoder resolution and the controller; noise, faults and model \
             variants are --sensor ideal options)"
        )));
    }
    let kind = run
        .controller
        .unwrap_or_else(|| ControllerId::default_for(run.plant));
    if kind.plant() != run.plant {
        return Err(CliError::from(format!(
            "controller '{}' is for the {}, not the {}",
            kind.name(),
            kind.plant().name(),
            run.plant.name()
        )));
    }
    let rig = crate::rig::load(run.plant, run.rig.as_deref())?;
    let plan = run.run.plan(kind, rig)?;
    let mut outputs = super::outputs::Outputs::create(
        run.run.csv.as_deref(),
        run.run.plot.as_deref(),
        run.plant,
    )?;
    let mut target = HostRuntime::for_rig_arith(plan.controller, plan.arith, &plan.rig)?;
    let mut live = run.run.live(&plan)?;
    let mut consoles = crate::pil::console::Consoles::new();
    live.join(&mut consoles);
    let result = plan.run_into(&mut target, &mut consoles, &mut |_| {}, &mut |tick, _| {
        outputs.record(tick)
    });
    drop(consoles);
    live.finish("run");
    let (report, summary) = match result {
        Ok(done) => done,
        Err(e) => {
            let name =
                crate::controllers::ArithmeticLabel::label(plan.arith, plan.controller.name());
            return Err(outputs.keep(plan.scenario.name, &name, e.into()));
        }
    };
    if !run.run.json {
        eprintln!(
            "run --sensor encoder: {} periods through the firmware runtime; firmware flags: {}",
            thousands(summary.periods),
            flags_text(&summary.faults).unwrap_or_else(|| "none".into())
        );
    }
    outputs.finish(&report, run.run.json)
}
