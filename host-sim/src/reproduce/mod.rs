//! `twinrotor-sim reproduce`: both papers' simulation tables and figures, regenerated from our
//! code and set next to the papers' printed values.
//!
//! - [`paper`]: the papers' tables as printed (data), with the reason for every known
//!   difference next to the value it explains.
//! - [`reasons`]: each reason's kind, text and check, rendered from computed values.
//! - [`evidence`]: what the reasons quote, computed here (alternative designs and runs).
//! - [`runs`]: the closed-loop runs, each (controller, case) once, in parallel.
//! - [`tables`]: paper vs ours rows, Markdown / CSV / JSON.
//! - [`disturbance`]: Taskin Fig. 9/10, case 1 with vs without our input disturbance.
//! - [`figures`]: the SVG figures.
//! - [`readme`]: the output directory's README.
//!
//! [`reproduce`] computes everything, [`Reproduction::write`] writes it.

pub mod disturbance;
pub mod error;
pub mod evidence;
pub mod figures;
pub mod paper;
pub mod readme;
pub mod reason;
pub mod reasons;
pub mod runs;
pub mod tables;

use std::path::{Path, PathBuf};

use serde_json::Value;

use disturbance::DisturbanceComparison;
pub use error::ReproduceError;
use evidence::Evidence;
use paper::Paper;
use reason::Quoted;
use reasons::{Facts, explain};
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
    /// What the reasons quote.
    pub evidence: Evidence,
}

/// How the compared cells split (cells where neither side has a value are not compared).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Counts {
    /// Cells with a value on at least one side.
    pub compared: usize,
    /// Within 5 % of the paper's value (or 0.5 where it is 0).
    pub within: usize,
    /// Off by more than that, with a reason that holds.
    pub explained: usize,
    /// Off with no reason, or with a reason that does not hold (must be 0).
    pub unexplained: usize,
}

/// Run everything `papers` need and compare with the papers' tables.
pub fn reproduce(papers: &[Paper]) -> Result<Reproduction, ReproduceError> {
    let runs = Runs::execute(&Runs::keys(papers))?;
    let mut rows = tables::all_rows(papers, &runs);
    let evidence = Evidence::compute(papers, &runs)?;
    let explanations: Vec<_> = {
        let facts = Facts {
            rows: &rows,
            evidence: &evidence,
            runs: &runs,
        };
        rows.iter()
            .map(|r| r.reason.map(|reason| explain(reason, r, &facts)))
            .collect()
    };
    for (row, explanation) in rows.iter_mut().zip(explanations) {
        row.explanation = explanation;
    }
    let disturbance = if papers.contains(&Paper::Taskin) {
        Some(DisturbanceComparison::from_runs(&runs)?)
    } else {
        None
    };
    Ok(Reproduction {
        papers: papers.to_vec(),
        runs,
        rows,
        disturbance,
        evidence,
    })
}

impl Reproduction {
    /// The cells off by more than 5 %.
    pub fn off(&self) -> impl Iterator<Item = &Row> {
        self.rows.iter().filter(|r| r.is_off())
    }

    /// Cells off by more than 5 % with no recorded reason, or with one whose claim fails
    /// (should be none).
    pub fn unexplained(&self) -> Vec<&Row> {
        self.off()
            .filter(|r| !r.explanation.as_ref().is_some_and(|e| e.holds))
            .collect()
    }

    /// Cells whose recorded reason no longer holds (should be none): its claim fails on this
    /// reproduction, or the cell is within 5 % and needs no reason.
    pub fn stale_reasons(&self) -> Vec<&Row> {
        self.rows.iter().filter(|r| r.reason_is_stale()).collect()
    }

    /// Compared / within 5 % / explained / unexplained.
    pub fn counts(&self) -> Counts {
        let compared: Vec<_> = self
            .rows
            .iter()
            .filter(|r| r.paper_value().is_some() || r.ours.is_some())
            .collect();
        let off = compared.iter().filter(|r| r.is_off()).count();
        let unexplained = self.unexplained().len();
        Counts {
            compared: compared.len(),
            within: compared.len() - off,
            explained: off - unexplained,
            unexplained,
        }
    }

    /// Every computed figure the reasons quote, once per key (the first occurrence).
    pub fn quoted(&self) -> Vec<&Quoted> {
        let mut out: Vec<&Quoted> = Vec::new();
        for q in self
            .rows
            .iter()
            .filter_map(|r| r.explanation.as_ref())
            .flat_map(|e| &e.quoted)
        {
            if !out.iter().any(|o| o.key == q.key) {
                out.push(q);
            }
        }
        out
    }

    /// All rows as one JSON array (see [`Row::to_json`]).
    pub fn json(&self) -> Value {
        tables::json(&self.rows)
    }

    /// Write the tables (Markdown + CSV), the figures (SVG) and `README.md` into `dir`
    /// (created if needed); the paths written, README last.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, ReproduceError> {
        std::fs::create_dir_all(dir).map_err(|source| ReproduceError::Create {
            shown: dir.display().to_string(),
            source,
        })?;
        let put = |name: &str, text: &str| -> Result<PathBuf, ReproduceError> {
            let path = dir.join(name);
            std::fs::write(&path, text).map_err(|e| ReproduceError::write(&path, e))?;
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
                "Case 1 (`taskin-case1`) without and with a disturbance, whole 80 s runs unless \
                 stated. The paper gives no formula for its disturbance; two readings: \
                 `input_pulses` = scenario `taskin-case1-disturbance` (our documented choice, \
                 see README.md), `load_torque` = a constant load torque on the beam from {} s. \
                 \"Nearly unchanged\": IAE within {} %; \"degrades\": IAE up by {} % or more.",
                disturbance::LOAD_FROM,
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
