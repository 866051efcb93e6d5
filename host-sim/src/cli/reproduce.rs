//! `twinrotor-sim reproduce [taskin|tras|all] [--out DIR] [--json]`: regenerate both papers'
//! simulation tables and figures from our code, next to the papers' values (see
//! [`crate::reproduce`]). Writes into DIR (default `reproduction/`) the tables as Markdown and
//! CSV, the figures as SVG and a README with the readings used and the reason for every cell
//! off by more than 5 %; prints a summary, or with `--json` all table rows as one JSON array.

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
    /// "axis", "controller", "paper_value", "ours"} instead of the summary.
    #[arg(long)]
    pub json: bool,
}

/// Run the subcommand.
pub fn execute(args: &Args) -> Result<(), String> {
    let rep = reproduce::reproduce(args.which.papers())?;
    let written = rep.write(&args.out)?;
    if args.json {
        println!("{}", rep.json());
        return Ok(());
    }
    let off = rep.off().count();
    let unexplained = rep.unexplained();
    println!(
        "wrote {} files to {}: {} table cells, {} off by more than {} % (reasons in {})",
        written.len(),
        args.out.display(),
        rep.rows.len(),
        off,
        reproduce::tables::OFF_PCT,
        args.out.join("README.md").display()
    );
    for path in &written {
        println!("  {}", path.display());
    }
    if !unexplained.is_empty() {
        eprintln!(
            "warning: {} cells off by more than 5 % have no recorded reason",
            unexplained.len()
        );
    }
    Ok(())
}
