//! `twinrotor-sim hil`: hardware in the loop, a board on a serial port against the host plant.

use crate::cli::CliError;
use std::time::Duration;

use super::outputs::{Outputs, progress_bar};
use crate::controllers::{ControllerId, ControllerPlant as _};
use crate::pil::{Timeouts, open_serial, summary_of};

/// Arguments of `hil`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The board's serial port (`--port`, `--baud`, `--hello-timeout-ms`).
    #[command(flatten)]
    pub serial: super::shared::SerialArgs,
    /// Controller the board was built with.
    #[arg(long, value_enum)]
    pub controller: ControllerId,
    /// The scenario, the run length, the outputs and the number format.
    #[command(flatten)]
    pub run: super::shared::LockstepArgs,
    /// Bound on each command frame, ms.
    #[arg(long, default_value_t = 500)]
    pub timeout_ms: u64,
    /// No progress bar and no summary line on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// The rig the board's firmware was built from (`TWINROTOR_RIG`) and the host plant
    /// simulates (`--rig FILE`).
    #[command(flatten)]
    pub rig: crate::rig::RigArg,
}

/// Run the subcommand.
pub fn execute(args: &Args) -> Result<(), CliError> {
    let kind = args.controller;
    let rig = args.rig.load(kind.plant())?;
    let plan = args.run.plan(kind, rig)?;
    let timeouts = Timeouts {
        hello: Duration::from_millis(args.serial.hello_timeout_ms.max(1)),
        frame: Duration::from_millis(args.timeout_ms.max(1)),
        close: Duration::ZERO,
    };
    let mut outputs = Outputs::create(
        args.run.csv.as_deref(),
        args.run.plot.as_deref(),
        kind.plant(),
    )?;
    // The port first: a port that does not open is the one line printed.
    let mut target = open_serial(args.serial.port(), args.serial.baud, timeouts)?;
    if !args.quiet {
        eprintln!(
            "hil: waiting for the board's Hello on {}",
            args.serial.port()
        );
    }
    let mut live = args.run.live(&plan)?;
    let bar = progress_bar(plan.config.ticks(), args.quiet || live.owns_terminal());
    let mut consoles = crate::pil::console::Consoles::new();
    live.join(&mut consoles);
    let result = plan.run_serial_into(
        &mut target,
        args.serial.port(),
        &mut consoles,
        &mut |done| bar.set_position(done as u64),
        &mut |tick, _| outputs.record(tick),
    );
    bar.finish_and_clear();
    drop(consoles);
    live.finish("hil");
    let (report, run) = match result {
        Ok(done) => done,
        Err(e) => {
            let name =
                crate::controllers::ArithmeticLabel::label(plan.arith, plan.controller.name());
            return Err(outputs.keep(plan.scenario.name, &name, e.into()));
        }
    };
    if !args.quiet && run.periods < plan.config.ticks() {
        eprintln!(
            "hil: stopped from the live view after {} periods",
            crate::pil::thousands(run.periods)
        );
    }
    if !args.quiet {
        // The board armed: its checksum equals the host's of the rig file (as `pil` prints it).
        let checksum = crate::pil::config_checksum(kind, args.run.format.arith, &plan.rig)?;
        eprintln!("hil: armed with configuration checksum {checksum:#010x}");
        eprintln!("hil: {}", summary_of(&run.timing, &run.faults));
    }
    outputs.finish(&report, args.run.json)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::super::outputs::Outputs;
    use super::super::shared::plan;
    use super::*;

    /// A scenario file plans like the built-in it describes, runs through the firmware's data
    /// path on the host, and its lockstep run plots.
    #[test]
    fn a_scenario_file_plan_runs_and_plots() {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/tras-square.toml");
        let rig = || crate::rig::paper(crate::scenario::PlantKind::Tras);
        let from_file = plan(ControllerId::Ccpid, None, Some(&file), Some(2.0), rig()).unwrap();
        let builtin = plan(
            ControllerId::Ccpid,
            Some("tras-square"),
            None,
            Some(2.0),
            rig(),
        )
        .unwrap();
        assert_eq!(from_file.config, builtin.config);
        assert_eq!(
            from_file.scenario.reference, builtin.scenario.reference,
            "the file's signals are the built-in's"
        );
        let whole = plan(ControllerId::Ccpid, None, Some(&file), None, rig()).unwrap();
        assert_eq!(whole.config.duration, 80.0, "the file's run length");
        let svg = std::env::temp_dir().join(format!("hil-plot-{}.svg", std::process::id()));
        let args = crate::cli::shared::LockstepArgs {
            json: true,
            plot: Some(svg.clone()),
            ..Default::default()
        };
        let mut outputs = Outputs::create(
            args.csv.as_deref(),
            args.plot.as_deref(),
            crate::scenario::PlantKind::Tras,
        )
        .unwrap();
        let (report, _) = from_file
            .run_into(
                &mut crate::pil::HostRuntime::for_rig_arith(
                    ControllerId::Ccpid,
                    Default::default(),
                    &from_file.rig,
                )
                .unwrap(),
                &mut crate::pil::console::Silent,
                &mut |_| {},
                &mut |tick, _| outputs.record(tick),
            )
            .unwrap();
        outputs.finish(&report, true).unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        std::fs::remove_file(&svg).unwrap();
        assert!(text.contains("tras-square on the tras with ccpid (firmware in the loop)"));
        assert!(text.contains("d) vertical motor command"));
    }
}
