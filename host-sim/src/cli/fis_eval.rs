//! `twinrotor-sim fis-eval`: evaluate Taskin's fuzzy inference system on a CSV of normalised
//! inputs, for comparison with MATLAB's `evalfis`, fuzzylite or scikit-fuzzy.
//!
//! Input: a CSV with the header `lambda,edot,e` (λ_N, ė_N, e_N; values outside [−1, 1] are
//! clamped, as the controller does; NaN and ±∞ are rejected with their line number). Output on stdout: `lambda,edot,e,u` with the inputs echoed
//! exactly as parsed (shortest round-trip decimal of the `f64` read) and `u` = u_N, the
//! normalised output of the exact-centroid inference (computed in `f32`, printed round-trip).

use crate::cli::CliError;
use std::io::{Read, Write};
use std::path::PathBuf;

use twinrotor_core::fuzzy::TASKIN_FIS;
use twinrotor_rig::bounded::Lines;

/// Largest input, bytes (checked while reading; a row is at most about 75 bytes).
pub const MAX_INPUT_BYTES: u64 = 1 << 30;
/// Most data rows of the input (a 215³ grid; the output streams, so this bounds the time, not
/// the memory).
pub const MAX_ROWS: usize = 10_000_000;

/// Arguments of `fis-eval`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// CSV file with the header `lambda,edot,e` (`-` reads standard input); at most 1 GiB and
    /// 10,000,000 rows.
    #[arg(long)]
    pub input: PathBuf,
}

/// Run the subcommand.
pub fn execute(args: &Args) -> Result<(), CliError> {
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if args.input.as_os_str() == "-" {
        let lines = Lines::new(
            std::io::stdin().lock(),
            "standard input",
            MAX_INPUT_BYTES,
            "fis-eval input",
        );
        evaluate_csv(lines, &mut out)
    } else {
        evaluate_csv(
            Lines::open(&args.input, MAX_INPUT_BYTES, "fis-eval input")?,
            &mut out,
        )
    }
}

/// Evaluate every row of `input` and write the result CSV to `out`; at most [`MAX_ROWS`]
/// data rows.
pub fn evaluate_csv<R: Read>(mut input: Lines<R>, mut out: impl Write) -> Result<(), CliError> {
    let header = match input.next_line()? {
        Some((_, line)) => line.to_string(),
        None => return Err("empty input: expected the header lambda,edot,e".into()),
    };
    let names: Vec<_> = header.split(',').map(str::trim).collect();
    if names != ["lambda", "edot", "e"] {
        return Err(CliError::from(format!(
            "expected the header lambda,edot,e, got '{}'",
            header.trim()
        )));
    }
    let io = |e: std::io::Error| e.to_string();
    writeln!(out, "lambda,edot,e,u").map_err(io)?;
    let mut rows = 0;
    while let Some((n, line)) = input.next_line()? {
        if line.trim().is_empty() {
            continue;
        }
        if rows == MAX_ROWS {
            return Err(CliError::from(format!(
                "{}: more than {MAX_ROWS} rows, the limit of a fis-eval input",
                input.shown()
            )));
        }
        rows += 1;
        let values: Vec<f64> = line
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("line {n}: {e}: '{}'", line.trim()))?;
        if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
            return Err(CliError::from(format!(
                "line {n}: {bad} is not a finite number: '{}'",
                line.trim()
            )));
        }
        let [lambda, edot, e] = values[..] else {
            return Err(CliError::from(format!(
                "line {n}: expected 3 values, got {}",
                values.len()
            )));
        };
        let u = TASKIN_FIS.evaluate([lambda as f32, edot as f32, e as f32]);
        writeln!(out, "{lambda},{edot},{e},{u}").map_err(io)?;
    }
    out.flush().map_err(io)?;
    Ok(())
}
