//! `twinrotor-sim hil`: hardware in the loop, a board on a serial port against the host plant.

use std::fs::File;
use std::io::BufWriter;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

use crate::controllers::ControllerKind;
use crate::pil::{Plan, Timeouts, open_serial, summary_of};
use crate::plot::PlotRecorder;
use crate::report::RunReport;
use crate::sim::{CsvWriter, Tick, TickSink};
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
    let mut outputs = Outputs::create(&args.run, kind.plant())?;
    // The port first: a port that does not open is the one line printed.
    let mut target =
        open_serial(&args.serial.port, args.serial.baud, timeouts).map_err(|e| e.to_string())?;
    if !args.quiet {
        eprintln!("hil: waiting for the board's Hello on {}", args.serial.port);
    }
    let bar = progress_bar(plan.config.ticks(), args.quiet);
    let result = plan.run_serial_into(
        &mut target,
        &args.serial.port,
        &mut |done| bar.set_position(done as u64),
        &mut |tick, _| outputs.record(tick),
    );
    bar.finish_and_clear();
    let (report, run) = result.map_err(|e| e.to_string())?;
    if !args.quiet {
        eprintln!("hil: {}", summary_of(&run.timing, &run.faults));
    }
    outputs.finish(&report, args.run.json)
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
        let plan = Plan::on_rig(kind, name, duration, rig).map_err(|e| e.to_string())?;
        plan.scenario
            .check_against(plan.config.dt, &plan.rig.plausibility.reference_angle)?;
        return Ok(plan);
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
    plan.scenario
        .check_against(plan.config.dt, &plan.rig.plausibility.reference_angle)?;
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

/// What a lockstep run (`run --sensor encoder`, `pil`, `hil`) writes besides its report: the
/// CSV, whose rows stream to the file as the run goes, and the plot, recorded within
/// [`crate::plot::MAX_PLOTTED_TICKS`] ticks as `run --plot` records it. Memory stays bounded
/// for any run length.
pub(crate) struct Outputs {
    plant: crate::scenario::PlantKind,
    csv: Option<(CsvWriter<BufWriter<File>>, PathBuf)>,
    plot: Option<(PlotRecorder, PathBuf)>,
}

impl Outputs {
    /// Create the CSV file of `run` (before the run, so that a bad path fails fast) and the
    /// plot recorder, for a run of `plant`.
    pub(crate) fn create(
        run: &super::shared::LockstepArgs,
        plant: crate::scenario::PlantKind,
    ) -> Result<Self, String> {
        let csv = match &run.csv {
            None => None,
            Some(path) => {
                let file = File::create(path)
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
                let writer = CsvWriter::new(BufWriter::new(file), plant)
                    .map_err(|e| format!("writing {} failed: {e}", path.display()))?;
                Some((writer, path.clone()))
            }
        };
        let plot = run.plot.clone().map(|path| (PlotRecorder::new(), path));
        Ok(Self { plant, csv, plot })
    }

    /// Take one period of the run.
    pub(crate) fn record(&mut self, tick: &Tick) -> Result<(), String> {
        if let Some((csv, path)) = &mut self.csv {
            csv.write(tick)
                .map_err(|e| format!("writing {} failed: {e}", path.display()))?;
        }
        if let Some((plot, _)) = &mut self.plot {
            plot.record(tick)?;
        }
        Ok(())
    }

    /// After the run: flush the CSV, print the report like `run` does (table or JSON), draw
    /// the plot.
    pub(crate) fn finish(self, report: &RunReport, json: bool) -> Result<(), String> {
        if let Some((csv, path)) = self.csv {
            csv.finish()
                .map_err(|e| format!("writing {} failed: {e}", path.display()))?;
        }
        if json {
            crate::outln!("{}", report.to_json());
        } else {
            crate::out!("{}", report.table());
        }
        let Some((recorder, path)) = self.plot else {
            return Ok(());
        };
        let mut title = format!(
            "{} on the {} with {} (firmware in the loop)",
            report.scenario,
            self.plant.name(),
            report.controller
        );
        if recorder.every() > 1 {
            title += &format!(" (every {}th period drawn)", recorder.every());
        }
        crate::plot::plot_run(&path, self.plant, &recorder.trajectory, &title)
    }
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
        let svg = std::env::temp_dir().join(format!("hil-plot-{}.svg", std::process::id()));
        let args = crate::cli::shared::LockstepArgs {
            scenario: Default::default(),
            duration: None,
            json: true,
            csv: None,
            plot: Some(svg.clone()),
            arith: Default::default(),
        };
        let mut outputs = Outputs::create(&args, crate::scenario::PlantKind::Tras).unwrap();
        let (report, _) = from_file
            .run_into(
                &mut crate::pil::HostRuntime::for_rig_arith(
                    ControllerKind::Ccpid,
                    Default::default(),
                    &from_file.rig,
                )
                .unwrap(),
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
