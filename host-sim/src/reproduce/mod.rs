//! `twinrotor-sim reproduce`: both papers' simulation tables and figures, regenerated from our
//! code and set next to the papers' printed values.
//!
//! - [`paper`]: the papers' tables as printed (data), with the reason for every known
//!   difference next to the value it explains.
//! - [`runs`]: the closed-loop runs, each (controller, case) once, in parallel.
//! - [`tables`]: paper vs ours rows, Markdown / CSV / JSON.
//! - [`disturbance`]: Taskin Fig. 9/10, case 1 with vs without our input disturbance.
//! - [`figures`]: the SVG figures.
//! - [`readme`]: the output directory's README.
//!
//! [`reproduce`] computes everything, [`Reproduction::write`] writes it.

pub mod disturbance;
pub mod figures;
pub mod paper;
pub mod readme;
pub mod runs;
pub mod tables;

use std::path::{Path, PathBuf};

use serde_json::Value;

use disturbance::DisturbanceComparison;
use paper::{Paper, Reason};
use runs::Runs;
use tables::Row;

/// Everything a reproduction computed.
#[derive(Clone, Debug)]
pub struct Reproduction {
    /// The papers reproduced.
    pub papers: Vec<Paper>,
    /// The runs.
    pub runs: Runs,
    /// Every table cell, paper vs ours, in table order.
    pub rows: Vec<Row>,
    /// Taskin case 1 with vs without the disturbance (when Taskin is reproduced).
    pub disturbance: Option<DisturbanceComparison>,
}

/// Run everything `papers` need and compare with the papers' tables.
pub fn reproduce(papers: &[Paper]) -> Result<Reproduction, String> {
    let runs = Runs::execute(&Runs::keys(papers))?;
    let rows = tables::all_rows(papers, &runs);
    let disturbance = if papers.contains(&Paper::Taskin) {
        Some(
            DisturbanceComparison::from_runs(&runs)
                .ok_or("the Taskin disturbance runs are missing")?,
        )
    } else {
        None
    };
    Ok(Reproduction {
        papers: papers.to_vec(),
        runs,
        rows,
        disturbance,
    })
}

impl Reproduction {
    /// The cells off by more than 5 %.
    pub fn off(&self) -> impl Iterator<Item = &Row> {
        self.rows.iter().filter(|r| r.is_off())
    }

    /// Cells off by more than 5 % with no recorded reason (should be none).
    pub fn unexplained(&self) -> Vec<&Row> {
        self.off().filter(|r| r.reason.is_none()).collect()
    }

    /// Cells whose recorded reason no longer holds (should be none): a rounding claim where
    /// ours does not round to the printed value, or a cell-specific reason on a cell that is
    /// within 5 %.
    pub fn stale_reasons(&self) -> Vec<&Row> {
        self.rows
            .iter()
            .filter(|r| match r.reason {
                Some(Reason::Rounding) => !r.rounds_to_printed(),
                Some(Reason::Cell(_)) => !r.is_off(),
                Some(Reason::Controller(_)) | None => false,
            })
            .collect()
    }

    /// All rows as one JSON array of `{"paper", "table", "quantity", "case", "axis",
    /// "controller", "paper_value", "ours"}`.
    pub fn json(&self) -> Value {
        tables::json(&self.rows)
    }

    /// Write the tables (Markdown + CSV), the figures (SVG) and `README.md` into `dir`
    /// (created if needed); the paths written, README last.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, String> {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        let put = |name: &str, text: &str| -> Result<PathBuf, String> {
            let path = dir.join(name);
            std::fs::write(&path, text)
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            Ok(path)
        };
        let mut written = Vec::new();
        for &table in self.papers.iter().flat_map(|p| p.tables()) {
            let stem = table.file_stem();
            let notes = readme::table_notes(table);
            written.push(put(
                &format!("{stem}.md"),
                &tables::markdown(table, &self.rows, &notes),
            )?);
            written.push(put(
                &format!("{stem}.csv"),
                &tables::csv(table, &self.rows),
            )?);
        }
        if let Some(d) = &self.disturbance {
            let notes = format!(
                "Scenarios `taskin-case1` and `taskin-case1-disturbance` (the disturbance is our \
                 documented choice, see README.md), whole 80 s runs unless stated. \"Nearly \
                 unchanged\": IAE within {} %; \"degrades\": IAE up by {} % or more.",
                disturbance::UNCHANGED_PCT,
                disturbance::DEGRADED_PCT
            );
            written.push(put("taskin-disturbance.md", &d.markdown(&notes))?);
            written.push(put("taskin-disturbance.csv", &d.csv())?);
        }
        let samples = figures::taskin_disturbance_samples(&self.runs);
        let figs = figures::figures(&self.papers, &self.runs, &samples);
        written.extend(figures::write_all(&figs, dir)?);
        let names: Vec<String> = written
            .iter()
            .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .collect();
        written.push(put("README.md", &readme::readme(self, dir, &names))?);
        Ok(written)
    }
}
