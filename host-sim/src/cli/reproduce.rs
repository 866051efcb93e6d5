//! `twinrotor-sim reproduce [taskin|tras|all] [--out DIR] [--json]`: regenerate both papers'
//! simulation tables and figures from our code, next to the papers' values (see
//! [`crate::reproduce`]). Writes into DIR (default `reproduction/`) the tables as Markdown and
//! CSV, the figures as SVG and a README with the readings used and the reason for every cell
//! off by more than 5 %; prints a summary, or with `--json` all table rows as one JSON array.

use crate::cli::CliError;
use std::path::PathBuf;

use crate::reproduce::{self, paper::Paper};

/// Which paper to reproduce.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Which {
    /// Taskin 2014 (TRMS): Table 4, Fig. 6-10.
    Taskin,
    /// Al-Haddad & Wahid (TRAS): Tables 3-6, Fig. 6-11.
    Tras,
    /// Both.
    #[default]
    All,
}

impl Which {
    /// The papers selected.
    pub fn papers(self) -> &'static [Paper] {
        match self {
            Self::Taskin => &[Paper::Taskin],
            Self::Tras => &[Paper::Tras],
            Self::All => &Paper::ALL,
        }
    }
}

/// Arguments of `reproduce`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Which paper: taskin, tras or all.
    #[arg(value_enum, default_value_t = Which::All)]
    pub which: Which,
    /// Output directory (created if needed).
    #[arg(long, default_value = "reproduction")]
    pub out: PathBuf,
    /// Print all table rows as one JSON array of {"paper", "table", "quantity", "case",
    /// "axis", "controller", "paper_value", "ours", "difference", "difference_unit", "off",
    /// "reason_kind", "reason"} instead of the summary (quantity names as in `run --json`).
    #[arg(long)]
    pub json: bool,
}

/// Run the subcommand.
pub fn execute(args: &Args) -> Result<(), CliError> {
    let rep = reproduce::reproduce(args.which.papers())?;
    let written = rep.write(&args.out)?;
    if args.json {
        crate::outln!("{}", rep.json());
        return Ok(());
    }
    let counts = rep.counts();
    crate::outln!(
        "wrote {} files to {}: {} cells compared, {} within {} %, {} explained, {} unexplained \
         (reasons in {})",
        written.len(),
        args.out.display(),
        counts.compared,
        counts.within,
        reproduce::tables::OFF_PCT,
        counts.explained,
        counts.unexplained,
        args.out.join("README.md").display()
    );
    for path in &written {
        crate::outln!("  {}", path.display());
    }
    if counts.unexplained > 0 {
        eprintln!(
            "warning: {} cells off by more than {} % have no reason that holds",
            counts.unexplained,
            reproduce::tables::OFF_PCT
        );
    }
    Ok(())
}
