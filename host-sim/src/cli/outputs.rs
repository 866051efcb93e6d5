//! What a lockstep run (`run --sensor encoder`, `pil`, `hil`, `board`) writes besides its
//! report, and its progress bar: files are created before the run so that a bad path fails
//! fast, and rows stream to them as the run goes.

use crate::cli::CliError;
use std::fs::File;
use std::io::BufWriter;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};

use crate::plot::PlotRecorder;
use crate::report::RunReport;
use crate::tick::{CsvWriter, SinkError, Tick, TickSink};

/// Check before a run that the plot file can be written.
pub(crate) fn create_plot(path: Option<&Path>) -> Result<(), CliError> {
    path.map_or(Ok(()), |p| {
        File::create(p)
            .map(|_| ())
            .map_err(|e| format!("cannot write {}: {e}", p.display()).into())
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
pub(crate) fn create_csv(path: Option<&Path>) -> Result<Option<(File, PathBuf)>, CliError> {
    path.map(|p| {
        File::create(p)
            .map(|f| (f, p.to_path_buf()))
            .map_err(|e| CliError::from(format!("cannot write {}: {e}", p.display())))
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
    /// Create the `csv` file (before the run, so that a bad path fails fast) and the plot
    /// recorder for `plot`, for a run of `plant`.
    pub(crate) fn create(
        csv: Option<&Path>,
        plot: Option<&Path>,
        plant: crate::scenario::PlantKind,
    ) -> Result<Self, CliError> {
        let csv = match csv {
            None => None,
            Some(path) => {
                let file = File::create(path)
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
                let writer = CsvWriter::new(BufWriter::new(file), plant)
                    .map_err(|e| format!("writing {} failed: {e}", path.display()))?;
                Some((writer, path.to_path_buf()))
            }
        };
        let plot = plot.map(|path| (PlotRecorder::new(), path.to_path_buf()));
        Ok(Self { plant, csv, plot })
    }

    /// Take one period of the run.
    pub(crate) fn record(&mut self, tick: &Tick) -> Result<(), SinkError> {
        if let Some((csv, path)) = &mut self.csv {
            csv.write(tick).map_err(|source| SinkError::File {
                shown: path.display().to_string(),
                source,
            })?;
        }
        if let Some((plot, _)) = &mut self.plot {
            plot.record(tick)?;
        }
        Ok(())
    }

    /// After the run: flush the CSV, print the report like `run` does (table or JSON), draw
    /// the plot.
    pub(crate) fn finish(mut self, report: &RunReport, json: bool) -> Result<(), CliError> {
        self.flush_csv()?;
        if json {
            crate::outln!("{}", report.to_json());
        } else {
            crate::out!("{}", report.table());
        }
        let title = format!(
            "{} on the {} with {} (firmware in the loop)",
            report.scenario,
            self.plant.name(),
            report.controller
        );
        self.draw(title)
    }

    /// After a run that ended in an error: flush the CSV and draw the plot of the periods
    /// recorded (nothing recorded is lost), then return `error`.
    pub(crate) fn keep(self, scenario: &str, controller: &str, error: CliError) -> CliError {
        let title = format!(
            "{scenario} on the {} with {controller} (firmware in the loop, ended early)",
            self.plant.name()
        );
        let mut outputs = self;
        match outputs.flush_csv().and_then(|()| outputs.draw(title)) {
            Ok(()) => error,
            Err(also) => CliError::from(format!("{error} (and {also})")),
        }
    }

    /// Flush the CSV (once).
    fn flush_csv(&mut self) -> Result<(), CliError> {
        if let Some((csv, path)) = self.csv.take() {
            csv.finish()
                .map_err(|e| format!("writing {} failed: {e}", path.display()))?;
        }
        Ok(())
    }

    /// Draw the plot of what was recorded (nothing if no period was).
    fn draw(self, mut title: String) -> Result<(), CliError> {
        let Some((recorder, path)) = self.plot else {
            return Ok(());
        };
        if recorder.trajectory.is_empty() {
            return Ok(());
        }
        if recorder.every() > 1 {
            title += &format!(" (every {}th period drawn)", recorder.every());
        }
        Ok(crate::plot::plot_run(
            &path,
            self.plant,
            &recorder.trajectory,
            &title,
        )?)
    }
}
