//! `twinrotor-sim export`: write tuned parameters into a rig file, the one file the firmware's
//! build script reads (`TWINROTOR_RIG=FILE`, see `docs/rig-file.md`).
//!
//! The output is the start rig (`--rig FILE`, default the paper's rig of the controller's
//! plant) with the tuned values written into its controller table; every other line, comments
//! included, stays as it was. A header comment records the command and the tuning's
//! provenance.

use crate::cli::CliError;
use std::path::PathBuf;

use crate::rig::{RigArg, original_text};
use crate::tuning::TunedParams;
use crate::tuning::with_tuned;

/// Arguments of `export`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Tuned-parameter JSON file written by `tune --out` (format in the `tuning` module docs).
    #[arg(long)]
    pub from: PathBuf,
    /// The start rig (`--rig FILE`) whose controller table receives the tuned values.
    #[command(flatten)]
    pub rig: RigArg,
    /// Write the rig file here instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Run the subcommand.
pub fn execute(args: &Args) -> Result<(), CliError> {
    let params = TunedParams::read(&args.from)?;
    let plant = params.controller.plant();
    let rig = args.rig.load(plant)?;
    let original = original_text(plant, args.rig.rig.as_deref())?;
    let tuned = with_tuned(&rig, &params)?;
    let mut header = format!(
        "# Exported by `{}`: {} settings from {}.\n",
        invocation(),
        params.controller.name(),
        args.from.display()
    );
    if let Some(t) = &params.tuning {
        header += &format!(
            "# Tuned by PSO: cost {} = {} on {} ({} s), {} particles x {} iterations, seed {}, at dt = {} s.\n",
            t.cost,
            t.best_cost,
            t.scenario,
            t.duration,
            t.particles,
            t.iterations,
            t.seed,
            params.dt
        );
    }
    if params.dt != rig.control.period_s {
        eprintln!(
            "note: the parameters were tuned at dt = {} s; the rig's control period is {} s",
            params.dt, rig.control.period_s
        );
    }
    let text = header + &tuned.update_toml(&original)?;
    write_output(&text, args.out.as_ref())
}

/// Print to stdout or write to `out`.
pub fn write_output(text: &str, out: Option<&PathBuf>) -> Result<(), CliError> {
    match out {
        Some(path) => std::fs::write(path, text)
            .map_err(|e| CliError::from(format!("cannot write {}: {e}", path.display()))),
        None => {
            crate::out!("{text}");
            Ok(())
        }
    }
}

/// This process's command line, program name without its directory, arguments quoted where
/// they need it.
pub fn invocation() -> String {
    let mut args = std::env::args();
    let program = args
        .next()
        .map(PathBuf::from)
        .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| "twinrotor-sim".into());
    let quote = |a: String| {
        if a.is_empty() || a.contains(|c: char| c.is_whitespace() || c == '\'' || c == '"') {
            format!("'{}'", a.replace('\'', r"'\''"))
        } else {
            a
        }
    };
    std::iter::once(program)
        .chain(args.map(quote))
        .collect::<Vec<_>>()
        .join(" ")
}
