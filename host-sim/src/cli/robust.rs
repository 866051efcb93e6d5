//! `twinrotor-sim robust`: a robustness sweep (definitions of settled, unsettled, diverged,
//! worst and the statistics: [`crate::robust`]).
//!
//! Standard output is deterministic for a given seed (the samples run in parallel, each on
//! its own plant); the progress bar and the wall time go to standard error.

use crate::cli::CliError;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use plotters::style::RGBColor;

use crate::controllers::ControllerId;
use crate::reproduce::figures::{BUCKETS, Figure, Panel, Series, write_all};
use crate::rig::RigArg;
use crate::robust::{Envelope, Sweep, SweepConfig, sweep};
use crate::run::{RunOptions, Setup};
use crate::scenario::PlantKind;

/// Arguments of `robust`.
#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Plant model (default: the rig file's, else trms).
    #[arg(long, value_enum)]
    pub plant: Option<PlantKind>,
    /// Controller (default per plant: fuzzy on the trms, dilqr on the tras).
    #[arg(long, value_enum)]
    pub controller: Option<ControllerId>,
    /// The scenario and the run length of each sample (`--scenario`, `--scenario-file`,
    /// `--duration`).
    #[command(flatten)]
    pub scenario: super::shared::ScenarioRunArgs,
    /// Run the controller of a tuned-parameter file (written by `tune --out`).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Number of sampled plants (at most 100000).
    #[arg(long, default_value_t = 100)]
    pub samples: usize,
    /// Every physical parameter uniform in nominal x [1 - spread, 1 + spread], spread in [0, 1).
    #[arg(long, default_value_t = 0.2)]
    pub spread: f64,
    /// Seed of the parameter draws (same seed, same plants).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Draw the envelope (min/max over all samples) of each axis' response as SVG.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// No progress bar or timing on standard error.
    #[arg(long)]
    pub quiet: bool,
    /// The rig (`--rig FILE`).
    #[command(flatten)]
    pub rig: RigArg,
}

/// Run the subcommand.
pub fn execute(args: &Args) -> Result<(), CliError> {
    let plant = match args.plant {
        Some(plant) => plant,
        None => args.rig.kind()?.unwrap_or(PlantKind::Trms),
    };
    let options = RunOptions {
        controller: args.controller,
        scenario: args.scenario.scenario.name.clone(),
        scenario_file: args.scenario.scenario.file.clone(),
        duration: args.scenario.duration,
        start: args.scenario.start,
        params: args.params.clone(),
        rig: Some(args.rig.load(plant)?),
        ..RunOptions::new(plant)
    };
    let setup = Setup::new(&options)?;
    let config = SweepConfig {
        samples: args.samples,
        spread: args.spread,
        seed: args.seed,
    };
    config.validate(setup.config.ticks())?;
    if let Some(path) = &args.plot {
        std::fs::File::create(path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    let bar = if args.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(args.samples as u64)
    };
    if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} plants [{elapsed}]") {
        bar.set_style(style);
    }
    let started = Instant::now();
    let result = sweep(&setup, &config, args.plot.as_ref().map(|_| BUCKETS), || {
        bar.inc(1)
    })?;
    bar.finish_and_clear();
    if !args.quiet {
        eprintln!(
            "robust: {} plants in {:.2} s",
            args.samples,
            started.elapsed().as_secs_f64()
        );
    }
    let axes = plant.axes();
    if args.json {
        let mut v = result.to_json(axes);
        v["plant"] = plant.name().into();
        v["controller"] = setup.controller_name.clone().into();
        v["scenario"] = setup.scenario.name.into();
        crate::outln!("{v}");
    } else {
        crate::outln!(
            "{} on {} with {} ({} s at dt = {} s)",
            setup.scenario.name,
            plant.name(),
            setup.controller_name,
            setup.config.duration,
            setup.config.dt
        );
        crate::out!("{}", result.table(axes));
    }
    if let (Some(path), Some(envelope)) = (&args.plot, &result.envelope) {
        plot(path, &setup, &result, envelope)?;
    }
    Ok(())
}

/// The envelope figure: per axis, the lowest and highest angle of any sample over time, with
/// the reference.
fn plot(path: &Path, setup: &Setup, sweep: &Sweep, envelope: &Envelope) -> Result<(), CliError> {
    let times = envelope.times();
    let finite = |values: &[f64]| -> (Vec<f64>, Vec<f64>) {
        times
            .iter()
            .zip(values)
            .filter(|(_, v)| v.is_finite())
            .map(|(t, v)| (*t, *v))
            .unzip()
    };
    let data: Vec<[(Vec<f64>, Vec<f64>); 3]> = (0..2)
        .map(|i| {
            let r: Vec<f64> = times
                .iter()
                .map(|&t| setup.scenario.reference[i].value(t))
                .collect();
            [
                (times.clone(), r),
                finite(&envelope.low[i]),
                finite(&envelope.high[i]),
            ]
        })
        .collect();
    const BAND: RGBColor = RGBColor(31, 119, 180);
    let axes = setup.plant.kind().axes();
    let panels = data
        .iter()
        .zip(axes)
        .zip(["a", "b"])
        .map(|((d, axis), letter)| {
            let series = |k: usize, label: &str, color, dashed| Series {
                label: label.into(),
                color,
                dashed,
                width: 2,
                t: &d[k].0,
                y: &d[k].1,
            };
            Panel {
                caption: format!("{letter}) {axis}"),
                y_label: "angle (rad)".into(),
                series: vec![
                    series(0, "reference", RGBColor(0, 0, 0), true),
                    series(1, "lowest of all plants", BAND, false),
                    series(2, "highest of all plants", BAND, false),
                ],
                y_range: None,
            }
        })
        .collect();
    let file = path
        .file_name()
        .and_then(|f| f.to_str())
        .ok_or_else(|| format!("{}: not a file name", path.display()))?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let figure = Figure {
        file: file.into(),
        title: format!(
            "{} with {}: envelope of {} plants, parameters ±{} %",
            setup.scenario.name,
            setup.controller_name,
            sweep.results.len(),
            100.0 * sweep.config.spread
        ),
        panels,
    };
    write_all(&[figure], dir)?;
    Ok(())
}
