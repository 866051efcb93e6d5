//! The closed-loop runs behind the tables and figures: every (controller, case) pair of the
//! selected papers, run once each, in parallel, with the scenario's defaults (the same runs as
//! `twinrotor-sim run --controller C --scenario S`).

use rayon::prelude::*;

use super::error::ReproduceError;
use super::paper::{Case, Paper};
use crate::controllers::ControllerKind;
use crate::report::RunReport;
use crate::run::{RunOptions, run};
use crate::tick::Trajectory;

/// Which run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunKey {
    /// The controller.
    pub controller: ControllerKind,
    /// The case (scenario).
    pub case: Case,
}

/// A finished run: its metrics and its recording.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// Per-axis metrics over the scenario's windows.
    pub report: RunReport,
    /// The recorded trajectory.
    pub trajectory: Trajectory,
}

/// All runs of a reproduction.
#[derive(Clone, Debug, Default)]
pub struct Runs {
    results: Vec<(RunKey, RunResult)>,
}

impl Runs {
    /// Every (controller, case) pair of `papers`.
    pub fn keys(papers: &[Paper]) -> Vec<RunKey> {
        papers
            .iter()
            .flat_map(|p| {
                p.cases().iter().flat_map(move |&case| {
                    p.controllers()
                        .into_iter()
                        .map(move |controller| RunKey { controller, case })
                })
            })
            .collect()
    }

    /// Run every key (in parallel; each run is deterministic).
    pub fn execute(keys: &[RunKey]) -> Result<Self, ReproduceError> {
        let results = keys
            .par_iter()
            .map(|&key| {
                let options = RunOptions::new(key.case.paper().plant())
                    .with(key.controller.name(), key.case.scenario());
                let (report, trajectory) =
                    run(&options).map_err(|source| ReproduceError::RunOf {
                        controller: key.controller,
                        case: key.case.id(),
                        source: Box::new(source),
                    })?;
                Ok((key, RunResult { report, trajectory }))
            })
            .collect::<Result<Vec<_>, ReproduceError>>()?;
        Ok(Self { results })
    }

    /// The result of one run, if it was part of the reproduction.
    pub fn get(&self, controller: ControllerKind, case: Case) -> Option<&RunResult> {
        self.results
            .iter()
            .find(|(k, _)| k.controller == controller && k.case == case)
            .map(|(_, r)| r)
    }

    /// All results.
    pub fn iter(&self) -> impl Iterator<Item = &(RunKey, RunResult)> {
        self.results.iter()
    }
}
