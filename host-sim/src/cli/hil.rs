//! `twinrotor-sim hil`: hardware in the loop, a board on a serial port against the host plant.

use std::fs::File;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

use crate::controllers::ControllerKind;
use crate::pil::{LockstepRun, Plan, Timeouts, summary};
use crate::report::RunReport;

/// Arguments of `hil`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Serial device of the board (e.g. /dev/ttyACM0, the NUCLEO's ST-LINK virtual COM port).
    #[arg(long)]
    pub port: String,
    /// Baud rate (the firmware's USART2 runs at 921 600).
    #[arg(long, default_value_t = 921_600)]
    pub baud: u32,
    /// Controller the board was built with: fuzzy, lqr (TRMS); dilqr, ccpid (TRAS).
    #[arg(long)]
    pub controller: String,
    /// Scenario name (see `twinrotor-sim scenarios`); default per plant.
    #[arg(long)]
    pub scenario: Option<String>,
    /// Run length, s (default: the scenario's).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Print one JSON object (as `run --json`) instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write the trajectory as CSV to this file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Bound on each command frame, ms.
    #[arg(long, default_value_t = 500)]
    pub timeout_ms: u64,
    /// Bound on the board's Hello after the port opened, ms (it repeats it until answered).
    #[arg(long, default_value_t = 10_000)]
    pub hello_timeout_ms: u64,
    /// No progress bar and no summary line on stderr.
    #[arg(long)]
    pub quiet: bool,
}

/// Run the subcommand.
pub fn execute(args: &Args) -> Result<(), String> {
    let kind: ControllerKind = args.controller.parse()?;
    let plan =
        Plan::new(kind, args.scenario.as_deref(), args.duration).map_err(|e| e.to_string())?;
    let timeouts = Timeouts {
        hello: Duration::from_millis(args.hello_timeout_ms.max(1)),
        frame: Duration::from_millis(args.timeout_ms.max(1)),
        close: Duration::ZERO,
    };
    let csv = create_csv(args.csv.as_deref())?;
    if !args.quiet {
        eprintln!("hil: waiting for the board's Hello on {}", args.port);
    }
    let bar = progress_bar(plan.config.ticks(), args.quiet);
    let result = plan.run_serial_observed(&args.port, args.baud, timeouts, &mut |done| {
        bar.set_position(done as u64)
    });
    bar.finish_and_clear();
    let (report, run) = result.map_err(|e| e.to_string())?;
    if !args.quiet {
        eprintln!("hil: {}", summary(&run));
    }
    print_report(&report, &run, args.json, csv)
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
