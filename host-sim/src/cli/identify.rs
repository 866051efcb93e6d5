//! `twinrotor-sim identify`: fit a rig file's `[plant]` parameters to a logged experiment and
//! write the rig with the fitted values (method: [`crate::identify`]; workflow:
//! `docs/identification.md`).

use crate::cli::CliError;
use std::path::{Path, PathBuf};
use std::time::Instant;

use plotters::style::RGBColor;
use serde_json::json;
use twinrotor_rig::Rig;

use crate::identify::{self, ExperimentLog, Fit, FitOptions, MAX_ITERATIONS};
use crate::reproduce::figures::{Figure, Panel, Series, write_figure};
use crate::run::PlantModel;
use crate::scenario::PlantKind;

/// Fitted by default: what the angles can tell apart with the mass, arms and rotor curves
/// known (see the module docs of the identification).
const DEFAULT_TRMS: &str = "j_p,j_y,b_p,b_y,k_pp,k_py,k_yy,k_yp";
const DEFAULT_TRAS: &str = "j_h,j_v,k_h,k_v,i_h,i_v,g_cos,g_sin";
/// A fitted NRMSE above this (the model's error a fifth of the signal's spread) is warned about.
const POOR_NRMSE: f64 = 0.2;

/// Options of `identify`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The rig file to start from (its [plant] values are the first guess; every other
    /// table is copied to --out unchanged).
    #[arg(long, value_name = "START.toml")]
    pub rig: PathBuf,
    /// The experiment log: CSV with a header naming t_s (s, fixed period), the commands
    /// u_<axis>_<V|normalised> and the measured angles meas_<axis>_rad, as `run --csv` writes.
    /// The experiment must start at rest. At most 500000 rows.
    #[arg(long, value_name = "LOG.csv")]
    pub log: PathBuf,
    /// The [plant] keys to fit, comma-separated (default trms: j_p,j_y,b_p,b_y,k_pp,k_py,
    /// k_yy,k_yp; tras: j_h,j_v,k_h,k_v,i_h,i_v,g_cos,g_sin). A rotor curve (f_h, h_h, f_v,
    /// h_v) is fitted as one factor on the whole curve. Angles alone cannot tell apart
    /// parameters that only enter together: on the trms keep one of m, l_cm or the inertias
    /// known, on the tras an arm (l_t, l_m) or its thrust curve.
    #[arg(long, value_name = "KEY,KEY,...", value_delimiter = ',')]
    pub fit: Option<Vec<String>>,
    /// Write the start rig with the fitted values here (comments and layout kept).
    #[arg(long, value_name = "FITTED.toml")]
    pub out: PathBuf,
    /// Draw the log against the start and the fitted model, per axis, as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Most Levenberg–Marquardt iterations (at most 1000).
    #[arg(long, default_value_t = 100)]
    pub iterations: usize,
    /// RK4 steps of the model per logged period (at most 1000).
    #[arg(long, default_value_t = 1)]
    pub substeps: u32,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Run the subcommand.
pub fn execute(args: &Args) -> Result<(), CliError> {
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
        None => match plant {
            PlantKind::Trms => DEFAULT_TRMS,
            PlantKind::Tras => DEFAULT_TRAS,
        }
        .split(',')
        .map(String::from)
        .collect(),
    };
    // Fail on an output in a missing directory before the fit, not after it (the files are
    // written only once the fit succeeded, so a failed fit leaves no empty rig file).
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
    let options = FitOptions {
        keys,
        max_iterations: args.iterations,
        substeps: args.substeps,
    };
    let started = Instant::now();
    let fit = identify::identify(&start, &log, &options)?;
    let seconds = started.elapsed().as_secs_f64();
    let mut fitted = rig.clone();
    for p in &fit.parameters {
        fitted = fitted
            .with_plant_scaled(&p.key, p.factor)
            .map_err(|e| format!("the fitted {} is not a valid rig value: {e}", p.key))?;
    }
    let text = fitted.update_toml(&rig_text)?;
    std::fs::write(&args.out, text)
        .map_err(|e| format!("cannot write {}: {e}", args.out.display()))?;
    if let Some(path) = &args.plot {
        plot(path, &log, &start, &fit, args.substeps)?;
    }
    if args.json {
        crate::outln!("{}", to_json(&rig, &log, &fit, seconds));
    } else {
        crate::out!("{}", table(args, &rig, &log, &fit, seconds));
    }
    if !fit.converged {
        eprintln!(
            "warning: the fit did not converge ({}); {} holds its best point",
            fit.termination,
            args.out.display()
        );
    }
    if let Some(axis) = (0..2).find(|&i| fit.nrmse[i] > POOR_NRMSE) {
        eprintln!(
            "warning: the fitted model does not follow the log (NRMSE {:.3} on {}): a local \
             minimum or a model that cannot describe the rig; start from a closer rig, fit \
             fewer parameters or keep the experiment where the model stays near the rig \
             (docs/identification.md)",
            fit.nrmse[axis],
            log.plant.axes()[axis]
        );
    }
    Ok(())
}

/// The plant kind and model of a rig.
fn model_of(rig: &Rig) -> Result<(PlantKind, PlantModel), CliError> {
    Ok((rig.kind(), PlantModel::of_rig(rig, false)?))
}

/// The start value of a key as printed: the number of a scalar, `curve` for a rotor curve.
fn start_value(rig: &Rig, key: &str) -> Option<f64> {
    rig.plant_get(key).ok()
}

fn table(args: &Args, rig: &Rig, log: &ExperimentLog, fit: &Fit, seconds: f64) -> String {
    let axes = log.plant.axes();
    let mut s = format!(
        "identify {} on {} ({} rows at {} s): {} parameters, {} model simulations, {seconds:.1} s: \
         {}\n\n",
        args.rig.display(),
        args.log.display(),
        log.len(),
        log.dt,
        fit.parameters.len(),
        fit.simulations,
        if fit.converged {
            format!("converged ({})", fit.termination)
        } else {
            format!("NOT converged ({})", fit.termination)
        }
    );
    s += &format!(
        "{:<10} {:>14} {:>14} {:>12} {:>10}\n",
        "key", "start", "fitted", "std. error", "rel. s.e."
    );
    for p in &fit.parameters {
        let rel = 100.0 * p.std_error / p.factor;
        match start_value(rig, &p.key) {
            Some(v) => {
                s += &format!(
                    "{:<10} {:>14.6e} {:>14.6e} {:>12.3e} {:>9.3} %\n",
                    p.key,
                    v,
                    v * p.factor,
                    (v * p.std_error).abs(),
                    rel
                );
            }
            None => {
                s += &format!(
                    "{:<10} {:>14} {:>14} {:>12.3e} {:>9.3} %\n",
                    p.key,
                    "curve x 1",
                    format!("curve x {:.6}", p.factor),
                    p.std_error,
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
        "NRMSE (RMS error / std of the measured angle), start -> fitted: {} {:.4} -> {:.3e}, {} \
         {:.4} -> {:.3e}\n",
        axes[0], fit.nrmse_start[0], fit.nrmse[0], axes[1], fit.nrmse_start[1], fit.nrmse[1]
    );
    s += &format!("wrote {}\n", args.out.display());
    s
}

fn to_json(rig: &Rig, log: &ExperimentLog, fit: &Fit, seconds: f64) -> serde_json::Value {
    let axes = log.plant.axes();
    let parameters: Vec<_> = fit
        .parameters
        .iter()
        .map(|p| {
            let start = start_value(rig, &p.key);
            json!({
                "key": p.key,
                "start": start,
                "fitted": start.map(|v| v * p.factor),
                "factor": p.factor,
                "std_error": start.map_or(p.std_error, |v| (v * p.std_error).abs()),
                "relative_std_error": p.std_error / p.factor,
            })
        })
        .collect();
    json!({
        "plant": log.plant.name(),
        "rows": log.len(),
        "dt": log.dt,
        "parameters": parameters,
        "initial_angles": { axes[0]: fit.initial_angles[0], axes[1]: fit.initial_angles[1] },
        "nrmse_start": { axes[0]: fit.nrmse_start[0], axes[1]: fit.nrmse_start[1] },
        "nrmse": { axes[0]: fit.nrmse[0], axes[1]: fit.nrmse[1] },
        "simulations": fit.simulations,
        "converged": fit.converged,
        "termination": fit.termination,
        "seconds": seconds,
    })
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
            "Identification ({}): log vs model, {} parameters fitted",
            log.plant.name(),
            fit.parameters.len()
        ),
        panels,
    };
    Ok(write_figure(&figure, path)?)
}
