//! `twinrotor-sim identify`: fit a rig file's `[plant]` parameters to a logged experiment and
//! write the rig with the fitted values, or exit non-zero naming why the fit is not an
//! identification (method: [`crate::identify`]; workflow: `docs/identification.md`).

use crate::cli::CliError;
use std::path::{Path, PathBuf};
use std::time::Instant;

use plotters::style::RGBColor;
use serde_json::json;
use twinrotor_rig::Rig;
use twinrotor_rig::schema::DilqrModel;

use crate::identify::unknowns::Unknown;
use crate::identify::{
    self, Estimate, ExperimentLog, Fit, FitOptions, MAX_ITERATIONS, Readings, Thresholds,
    Validation,
};
use crate::reproduce::figures::{Figure, Panel, Series, write_figure};
use crate::run::PlantModel;
use crate::scenario::PlantKind;

/// Fitted by default: what the documented experiment determines, with the mass known (TRMS)
/// and the arms and thrust curves known (TRAS)
/// (docs/identification.md §Identifiability and the default keys).
pub const DEFAULT_TRMS: &str = "j_p,j_y,b_p,b_y,k_pp,k_py,k_yy,k_yp,l_cm,lag_p,lag_y";
/// The TRAS's default keys (see [`DEFAULT_TRMS`]).
pub const DEFAULT_TRAS: &str =
    "j_h,j_v,k_h,k_v,i_h,i_v,g_cos,g_sin,k_vh,k_hv,a1,c_g,h_h,h_v,lag_h,lag_v";

/// Options of `identify`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The rig file to start from (its [plant] values are the first guess; every other
    /// table is copied to --out unchanged).
    #[arg(long, value_name = "START.toml")]
    pub rig: PathBuf,
    /// The experiment log: CSV with a header naming t_s (s, fixed period), the commands
    /// u_<axis>_<V|normalised> and the measured angles meas_<axis>_rad (model frame: pitch 0
    /// = beam horizontal), as `run --csv` writes. The experiment must start at rest. At most
    /// 500000 rows.
    #[arg(long, value_name = "LOG.csv")]
    pub log: PathBuf,
    /// The keys to fit, comma-separated: [plant] parameters and the motor lags ([actuator]
    /// lag_s: lag_p, lag_y on the trms, lag_h, lag_v on the tras). Default trms: j_p,j_y,b_p,
    /// b_y,k_pp,k_py,k_yy,k_yp,l_cm,lag_p,lag_y; tras: j_h,j_v,k_h,k_v,i_h,i_v,g_cos,g_sin,
    /// k_vh,k_hv,a1,c_g,h_h,h_v,lag_h,lag_v: what the documented experiment determines. A
    /// rotor curve (f_h, h_h, f_v, h_v) is fitted as one factor on the whole curve, a lag in s
    /// from its start value (0 allowed). Angles alone cannot tell
    /// apart parameters that only enter together: on the trms keep the mass m known, on the
    /// tras the arms (l_t, l_m) or their thrust curves.
    #[arg(long, value_name = "KEY,KEY,...", value_delimiter = ',')]
    pub fit: Option<Vec<String>>,
    /// Write the start rig with the fitted values here (comments and layout kept); only if
    /// the fit passes every check (see --write-anyway).
    #[arg(long, value_name = "FITTED.toml")]
    pub out: PathBuf,
    /// A second experiment: replay the fitted rig over it (only its initial angles fitted) and
    /// fail if its NRMSE on an axis is above --max-nrmse.
    #[arg(long, value_name = "LOG2.csv")]
    pub validate: Option<PathBuf>,
    /// What the logged angles are: auto (counter if every reading is a count of the rig's
    /// encoder, else continuous), counter (a quadrature counter, the last line crossed, as a
    /// real rig's, `run --quantise`'s and a `board --csv` log against sim-board), continuous.
    #[arg(long, value_enum, default_value_t)]
    pub readings: Readings,
    /// Largest NRMSE per axis of an accepted fit and of --validate.
    #[arg(long, default_value_t = Thresholds::default().max_nrmse)]
    pub max_nrmse: f64,
    /// Largest relative standard error of an accepted parameter, %.
    #[arg(long, default_value_t = 100.0 * Thresholds::default().max_relative_std_error)]
    pub max_std_error: f64,
    /// Write --out even when the fit fails a check, with a comment at its top saying so (the
    /// command still exits non-zero).
    #[arg(long)]
    pub write_anyway: bool,
    /// Draw the log against the start and the fitted model, per axis, as SVG (also when the
    /// fit fails).
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Most Levenberg–Marquardt iterations per stage (at most 1000).
    #[arg(long, default_value_t = 100)]
    pub iterations: usize,
    /// RK4 steps of the model per logged period (at most 1000).
    #[arg(long, default_value_t = 1)]
    pub substeps: u32,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// What one `identify` did: the table (or JSON) it prints and, if the fit is not an
/// identification, why (the one `error:` line; `--out` is then written only with
/// `--write-anyway`).
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// The table, or the JSON object with `--json`.
    pub report: String,
    /// Why the fit failed, if it did.
    pub failure: Option<String>,
}

/// Run the subcommand: print its report, and fail with the reason if the fit failed.
pub fn execute(args: &Args) -> Result<(), CliError> {
    let outcome = run(args)?;
    crate::out!("{}", outcome.report);
    match outcome.failure {
        Some(why) => Err(CliError::from(why)),
        None => Ok(()),
    }
}

/// Fit, validate and write `--out` (and `--plot`) as the subcommand does, without printing.
/// `Err` when nothing could be fitted (unreadable rig or log, bad options, a log that shows
/// no motion); a fit that fails a check is an [`Outcome`] with its `failure`.
pub fn run(args: &Args) -> Result<Outcome, CliError> {
    let rig_text = Rig::read_text(&args.rig)?;
    let rig = Rig::from_toml_named(&rig_text, &args.rig.display().to_string())?;
    let (plant, start) = model_of(&rig)?;
    if args.iterations == 0 || args.iterations > MAX_ITERATIONS {
        return Err(CliError::from(format!(
            "--iterations must be between 1 and {MAX_ITERATIONS}, got {}",
            args.iterations
        )));
    }
    let log = ExperimentLog::read(&args.log, plant)?;
    let keys = match &args.fit {
        Some(keys) => keys.iter().map(|k| k.trim().to_string()).collect(),
        None => default_keys(plant).split(',').map(String::from).collect(),
    };
    // Fail on an output in a missing directory before the fit, not after it.
    for path in [Some(&args.out), args.plot.as_ref()].into_iter().flatten() {
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        if !dir.is_dir() {
            return Err(CliError::from(format!(
                "cannot write {}: {} is not a directory",
                path.display(),
                dir.display()
            )));
        }
    }
    let validation_log = args
        .validate
        .as_ref()
        .map(|path| ExperimentLog::read(path, plant))
        .transpose()?;
    let options = FitOptions {
        keys,
        max_iterations: args.iterations,
        substeps: args.substeps,
        readings: args.readings,
        thresholds: Thresholds {
            max_nrmse: args.max_nrmse,
            max_relative_std_error: args.max_std_error / 100.0,
        },
    };
    let started = Instant::now();
    let fit = identify::identify(&start, &log, &options)?;
    let validation = match (&validation_log, &fit.verdict) {
        (Some(v), Ok(())) => Some(identify::validate(
            &fit.model,
            v,
            args.readings,
            args.substeps,
        )?),
        _ => None,
    };
    let seconds = started.elapsed().as_secs_f64();
    let failure = fit
        .verdict
        .as_ref()
        .err()
        .map(ToString::to_string)
        .or_else(|| {
            let v = validation.as_ref()?;
            let axis = (0..2).find(|&a| v.nrmse[a] > args.max_nrmse || v.nrmse[a].is_nan())?;
            Some(format!(
                "validation on {}: NRMSE {} {:.3} is above {} (the fitted rig does not predict the \
             second experiment)",
                args.validate.as_ref()?.display(),
                log.plant.axes()[axis],
                v.nrmse[axis],
                args.max_nrmse
            ))
        });
    let notes = notes(&rig, &log, &args.out);
    let written = failure.is_none() || args.write_anyway;
    if written {
        let mut fitted = rig.clone();
        for p in &fit.parameters {
            match p.estimate {
                Estimate::Factor { factor, .. } => {
                    fitted = fitted.with_plant_scaled(&p.key, factor).map_err(|e| {
                        format!("the fitted {} is not a valid rig value: {e}", p.key)
                    })?;
                }
                Estimate::Lag { seconds, .. } => {
                    if let Unknown::Lag { motor } = identify::unknowns::unknown(&start, &p.key) {
                        fitted.actuator.lag_s[motor] = seconds;
                    }
                }
            }
        }
        let mut text = fitted.update_toml(&rig_text)?;
        if let Some(why) = &failure {
            text = format!(
                "# NOT AN IDENTIFICATION: written by `identify --write-anyway` although the fit \
                 failed:\n# {why}\n{text}"
            );
        }
        std::fs::write(&args.out, text)
            .map_err(|e| format!("cannot write {}: {e}", args.out.display()))?;
    }
    if let Some(path) = &args.plot {
        plot(path, &log, &start, &fit, args.substeps)?;
    }
    let report = Report {
        args,
        rig: &rig,
        log: &log,
        fit: &fit,
        validation: validation.as_ref(),
        failure: failure.as_deref(),
        written,
        notes: &notes,
        seconds,
    };
    Ok(Outcome {
        report: if args.json {
            format!("{}\n", report.json())
        } else {
            report.table()
        },
        failure,
    })
}

/// The default `--fit` keys of a plant.
pub fn default_keys(plant: PlantKind) -> &'static str {
    match plant {
        PlantKind::Trms => DEFAULT_TRMS,
        PlantKind::Tras => DEFAULT_TRAS,
    }
}

/// What the user should know about the result.
fn notes(rig: &Rig, log: &ExperimentLog, out: &Path) -> Vec<String> {
    let mut notes = Vec::new();
    if log.plant == PlantKind::Tras
        && rig
            .dilqr
            .as_ref()
            .is_some_and(|d| d.model == DilqrModel::Printed)
    {
        notes.push(format!(
            "[dilqr] model = \"printed\" designs the DILQRC on the paper's Eq. 11/12, not on the \
             identified [plant]: set model = \"linearised\" in {} to design on it",
            out.display()
        ));
    }
    if log.plant == PlantKind::Trms
        && log.measured[0]
            .iter()
            .any(|p| p.abs() > std::f64::consts::FRAC_PI_2)
    {
        notes.push(
            "the pitch went over the top (beyond ±π/2 rad): a replay of the whole log is then \
             very sensitive to the parameters, and the standard errors may understate their \
             errors; keep the experiment below the horizontal (docs/identification.md \
             §Experiments)"
                .into(),
        );
    }
    notes
}

/// The plant kind and model of a rig.
fn model_of(rig: &Rig) -> Result<(PlantKind, PlantModel), CliError> {
    Ok((rig.kind(), PlantModel::of_rig(rig, false)?))
}

/// The start value of a key as printed: the number of a scalar, `None` for a rotor curve.
fn start_value(rig: &Rig, key: &str) -> Option<f64> {
    rig.plant_get(key).ok()
}

/// Everything the output shows.
struct Report<'a> {
    args: &'a Args,
    rig: &'a Rig,
    log: &'a ExperimentLog,
    fit: &'a Fit,
    validation: Option<&'a Validation>,
    failure: Option<&'a str>,
    written: bool,
    notes: &'a [String],
    seconds: f64,
}

impl Report<'_> {
    fn table(&self) -> String {
        let (args, fit, log) = (self.args, self.fit, self.log);
        let axes = log.plant.axes();
        let mut s = format!(
            "identify {} on {} ({} rows at {} s): {} parameters, {} model replays, {:.1} s: {}\n",
            args.rig.display(),
            args.log.display(),
            log.len(),
            log.dt,
            fit.parameters.len(),
            fit.simulations,
            self.seconds,
            if self.failure.is_none() {
                "identified"
            } else {
                "FAILED"
            }
        );
        for (a, sensor) in fit.sensors.iter().enumerate() {
            s += &format!("readings {}: {}\n", axes[a], sensor.describe());
        }
        for stage in &fit.stages {
            s += &format!(
                "stage: {}: {} iterations, {} replays, {}, residual RMS {} {:.3e}, {} {:.3e}\n",
                stage.name,
                stage.iterations,
                stage.replays,
                if stage.converged {
                    "converged"
                } else {
                    "iteration limit"
                },
                axes[0],
                stage.nrmse[0],
                axes[1],
                stage.nrmse[1]
            );
        }
        s += &format!(
            "\n{:<10} {:>14} {:>14} {:>12} {:>10}\n",
            "key", "start", "fitted", "std. error", "rel. s.e."
        );
        for p in &fit.parameters {
            let (factor, std_error) = match p.estimate {
                Estimate::Factor { factor, std_error } => (factor, std_error),
                Estimate::Lag {
                    start,
                    seconds,
                    std_error,
                } => {
                    // A lag of 0 has no relative error.
                    let rel = if seconds > 0.0 {
                        format!("{:>9.3} %", 100.0 * std_error / seconds)
                    } else {
                        format!("{:>11}", "-")
                    };
                    s += &format!(
                        "{:<10} {:>12.4} s {:>12.4} s {:>10.2e} s {rel}\n",
                        p.key, start, seconds, std_error,
                    );
                    continue;
                }
            };
            let rel = 100.0 * std_error / factor;
            match start_value(self.rig, &p.key) {
                Some(v) => {
                    s += &format!(
                        "{:<10} {:>14.6e} {:>14.6e} {:>12.3e} {:>9.3} %\n",
                        p.key,
                        v,
                        v * factor,
                        (v * std_error).abs(),
                        rel
                    );
                }
                None => {
                    s += &format!(
                        "{:<10} {:>14} {:>14} {:>12.3e} {:>9.3} %\n",
                        p.key,
                        "curve x 1",
                        format!("curve x {:.6}", factor),
                        std_error,
                        rel
                    );
                }
            }
        }
        s += &format!(
            "\ninitial angles: {} {:.6} rad, {} {:.6} rad (fitted)\n",
            axes[0], fit.initial_angles[0], axes[1], fit.initial_angles[1]
        );
        s += &format!(
            "NRMSE (RMS error / std of the measured angle), start -> fitted: {} {:.4} -> {:.3e}, \
             {} {:.4} -> {:.3e} (limit {})\n",
            axes[0],
            fit.nrmse_start[0],
            fit.nrmse[0],
            axes[1],
            fit.nrmse_start[1],
            fit.nrmse[1],
            args.max_nrmse
        );
        if let (Some(v), Some(path)) = (self.validation, &args.validate) {
            s += &format!(
                "validation on {}: NRMSE {} {:.3e}, {} {:.3e}\n",
                path.display(),
                axes[0],
                v.nrmse[0],
                axes[1],
                v.nrmse[1]
            );
        }
        if self.written {
            s += &format!(
                "wrote {}{}\n",
                args.out.display(),
                if self.failure.is_some() {
                    " (marked as not an identification)"
                } else {
                    ""
                }
            );
        } else {
            s += &format!("{} not written\n", args.out.display());
        }
        for note in self.notes {
            s += &format!("note: {note}\n");
        }
        s
    }

    fn json(&self) -> serde_json::Value {
        let (fit, log) = (self.fit, self.log);
        let axes = log.plant.axes();
        let parameters: Vec<_> = fit
            .parameters
            .iter()
            .map(|p| match p.estimate {
                Estimate::Factor { factor, std_error } => {
                    let start = start_value(self.rig, &p.key);
                    json!({
                        "key": p.key,
                        "start": start,
                        "fitted": start.map(|v| v * factor),
                        "factor": factor,
                        "std_error": start.map_or(std_error, |v| (v * std_error).abs()),
                        "relative_std_error": std_error / factor,
                    })
                }
                Estimate::Lag {
                    start,
                    seconds,
                    std_error,
                } => json!({
                    "key": p.key,
                    "start": start,
                    "fitted": seconds,
                    "std_error": finite(std_error),
                    "relative_std_error": finite(std_error / seconds),
                }),
            })
            .collect();
        let pair = |v: [f64; 2]| json!({ axes[0]: finite(v[0]), axes[1]: finite(v[1]) });
        json!({
            "plant": log.plant.name(),
            "rows": log.len(),
            "dt": log.dt,
            "identified": self.failure.is_none(),
            "failure": self.failure,
            "written": self.written,
            "parameters": parameters,
            "initial_angles": pair(fit.initial_angles),
            "nrmse_start": pair(fit.nrmse_start),
            "nrmse": pair(fit.nrmse),
            "max_nrmse": self.args.max_nrmse,
            "validation": self.validation.map(|v| json!({ "nrmse": pair(v.nrmse) })),
            "readings": { axes[0]: fit.sensors[0].describe(), axes[1]: fit.sensors[1].describe() },
            "stages": fit.stages.iter().map(|s| json!({
                "name": s.name,
                "iterations": s.iterations,
                "replays": s.replays,
                "converged": s.converged,
                "nrmse": pair(s.nrmse),
            })).collect::<Vec<_>>(),
            "simulations": fit.simulations,
            "notes": self.notes,
            "seconds": self.seconds,
        })
    }
}

/// JSON has no infinity: a non-finite number is `null`.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Per axis: the measured angle, the start model and the fitted model over the log.
fn plot(
    path: &Path,
    log: &ExperimentLog,
    start: &PlantModel,
    fit: &Fit,
    substeps: u32,
) -> Result<(), CliError> {
    let t = log.times();
    // A diverging start model is drawn up to where it stays finite.
    let finite = |y: &[f64]| -> (Vec<f64>, Vec<f64>) {
        t.iter()
            .zip(y)
            .filter(|(_, v)| v.is_finite())
            .map(|(t, v)| (*t, *v))
            .unzip()
    };
    let before = identify::simulate(
        start,
        log,
        [log.measured[0][0], log.measured[1][0]],
        substeps,
    )
    .map(|y| finite(&y));
    let after =
        identify::simulate(&fit.model, log, fit.initial_angles, substeps).map(|y| finite(&y));
    let panels = (0..2)
        .map(|axis| Panel {
            caption: format!(
                "{}) {}: NRMSE {:.3} (start) -> {:.2e} (fitted)",
                ["a", "b"][axis],
                log.plant.axes()[axis],
                fit.nrmse_start[axis],
                fit.nrmse[axis]
            ),
            y_label: format!("{} angle (rad)", log.plant.axes()[axis]),
            series: vec![
                Series {
                    label: "measured (log)".into(),
                    color: RGBColor(0, 0, 0),
                    dashed: false,
                    width: 3,
                    t: &t,
                    y: &log.measured[axis],
                },
                Series {
                    label: "start model".into(),
                    color: RGBColor(214, 39, 40),
                    dashed: true,
                    width: 1,
                    t: &before[axis].0,
                    y: &before[axis].1,
                },
                Series {
                    label: "fitted model".into(),
                    color: RGBColor(31, 119, 180),
                    dashed: false,
                    width: 1,
                    t: &after[axis].0,
                    y: &after[axis].1,
                },
            ],
            y_range: None,
        })
        .collect();
    let figure = Figure {
        file: String::new(),
        title: format!(
            "Identification ({}): log vs model, {} parameters fitted{}",
            log.plant.name(),
            fit.parameters.len(),
            if fit.succeeded() { "" } else { " (FAILED)" }
        ),
        panels,
    };
    Ok(write_figure(&figure, path)?)
}
