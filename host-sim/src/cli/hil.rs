//! `twinrotor-sim hil`: hardware in the loop, a board on a serial port against the host plant.

use std::fs::File;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

use crate::controllers::ControllerKind;
use crate::pil::{LockstepRun, Plan, Timeouts, summary};
use crate::report::RunReport;
use twinrotor_rig::Rig;

/// Arguments of `hil`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The board's serial port (`--port`, `--baud`, `--hello-timeout-ms`).
    #[command(flatten)]
    pub serial: super::shared::SerialArgs,
    /// Controller the board was built with: fuzzy, lqr (TRMS); dilqr, ccpid (TRAS).
    #[arg(long)]
    pub controller: String,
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
pub fn execute(args: &Args) -> Result<(), String> {
    let kind: ControllerKind = args.controller.parse()?;
    let rig = args.rig.load(kind.plant())?;
    let plan = args.run.plan(kind, rig)?;
    let timeouts = Timeouts {
        hello: Duration::from_millis(args.serial.hello_timeout_ms.max(1)),
        frame: Duration::from_millis(args.timeout_ms.max(1)),
        close: Duration::ZERO,
    };
    let csv = create_csv(args.run.csv.as_deref())?;
    if !args.quiet {
        eprintln!("hil: waiting for the board's Hello on {}", args.serial.port);
    }
    let bar = progress_bar(plan.config.ticks(), args.quiet);
    let result =
        plan.run_serial_observed(&args.serial.port, args.serial.baud, timeouts, &mut |done| {
            bar.set_position(done as u64)
        });
    bar.finish_and_clear();
    let (report, run) = result.map_err(|e| e.to_string())?;
    if !args.quiet {
        eprintln!("hil: {}", summary(&run));
    }
    print_report(&report, &run, args.run.json, csv)?;
    plot_lockstep(&report, &run, args.run.plot.as_deref())
}

/// The plan of a `pil` or `hil` run on `rig`: the named scenario, or the scenario file
/// (closed loop, for the controller's plant; run length: `duration`, else the file's).
pub(crate) fn plan(
    kind: ControllerKind,
    name: Option<&str>,
    file: Option<&Path>,
    duration: Option<f64>,
    rig: Rig,
) -> Result<Plan, String> {
    let Some(path) = file else {
        return Plan::on_rig(kind, name, duration, rig).map_err(|e| e.to_string());
    };
    if name.is_some() {
        return Err("give --scenario or --scenario-file, not both".into());
    }
    let scenario = crate::scenario_file::load(path)?;
    if scenario.plant != kind.plant() {
        return Err(format!(
            "{}: the scenario is for the {}, but controller '{}' for the {}",
            path.display(),
            scenario.plant.name(),
            kind.name(),
            kind.plant().name()
        ));
    }
    if scenario.command.is_some() {
        return Err(format!(
            "{}: an open-loop scenario runs no controller: use `run`",
            path.display()
        ));
    }
    let mut plan = Plan::on_rig(kind, None, duration.or(Some(scenario.duration)), rig)
        .map_err(|e| e.to_string())?;
    plan.scenario = scenario;
    Ok(plan)
}

/// Check before a run that the plot file can be written.
pub(crate) fn create_plot(path: Option<&Path>) -> Result<(), String> {
    path.map_or(Ok(()), |p| {
        File::create(p)
            .map(|_| ())
            .map_err(|e| format!("cannot write {}: {e}", p.display()))
    })
}

/// Draw a lockstep run to `path` (if given), as `run --plot` does.
pub(crate) fn plot_lockstep(
    report: &RunReport,
    run: &LockstepRun,
    path: Option<&Path>,
) -> Result<(), String> {
    path.map_or(Ok(()), |p| {
        let title = format!(
            "{} on the {} with {} (firmware in the loop)",
            report.scenario,
            report.plant.name(),
            report.controller
        );
        crate::plot::plot_run(p, report.plant, &run.trajectory, &title)
    })
}

/// A progress bar over a run's periods on stderr, hidden when `quiet` or when stderr is not a
/// terminal (a pipe, a log file, CI).
pub(crate) fn progress_bar(periods: usize, quiet: bool) -> ProgressBar {
    let bar = if quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(periods as u64)
    };
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} periods [{elapsed} < {eta}]")
    {
        bar.set_style(style);
    }
    bar
}

/// Open the CSV file before a run, so that a bad path fails fast.
pub(crate) fn create_csv(path: Option<&Path>) -> Result<Option<(File, PathBuf)>, String> {
    path.map(|p| {
        File::create(p)
            .map(|f| (f, p.to_path_buf()))
            .map_err(|e| format!("cannot write {}: {e}", p.display()))
    })
    .transpose()
}

/// Print a run's report like `run` does (table or JSON) and write its CSV.
pub(crate) fn print_report(
    report: &RunReport,
    run: &LockstepRun,
    json: bool,
    csv: Option<(File, PathBuf)>,
) -> Result<(), String> {
    if let Some((file, path)) = csv {
        run.trajectory
            .write_csv(report.plant, std::io::BufWriter::new(file))
            .map_err(|e| format!("writing {} failed: {e}", path.display()))?;
    }
    if json {
        crate::outln!("{}", report.to_json());
    } else {
        crate::out!("{}", report.table());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scenario file plans like the built-in it describes, runs through the firmware's data
    /// path on the host, and its lockstep run plots.
    #[test]
    fn a_scenario_file_plan_runs_and_plots() {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/tras-square.toml");
        let rig = || crate::rig::paper(crate::scenario::PlantKind::Tras);
        let from_file = plan(ControllerKind::Ccpid, None, Some(&file), Some(2.0), rig()).unwrap();
        let builtin = plan(
            ControllerKind::Ccpid,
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
        let whole = plan(ControllerKind::Ccpid, None, Some(&file), None, rig()).unwrap();
        assert_eq!(whole.config.duration, 80.0, "the file's run length");
        let (report, run) = from_file.run_reference().unwrap();
        let svg = std::env::temp_dir().join(format!("hil-plot-{}.svg", std::process::id()));
        plot_lockstep(&report, &run, Some(&svg)).unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        std::fs::remove_file(&svg).unwrap();
        assert!(text.contains("tras-square on the tras with ccpid (firmware in the loop)"));
        assert!(text.contains("d) vertical motor command"));
    }
}
