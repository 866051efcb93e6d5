//! Taskin Fig. 9/10: does the fuzzy controller keep tracking under the input disturbance while
//! the FF+LQR+PID degrades, as the paper claims? Case 1 with and without our documented
//! disturbance ([`crate::scenario::taskin_disturbance`]), compared per axis and controller.

use std::fmt::Write as _;

use super::paper::{Case, controller_label};
use super::runs::Runs;
use super::tables::significant4;
use crate::controllers::ControllerKind;
use crate::metrics::{Window, axis_metrics};
use crate::sim::Trajectory;

/// Largest change of the IAE over the run that still counts as "tracking nearly unchanged", %.
pub const UNCHANGED_PCT: f64 = 5.0;

/// Smallest growth of the IAE over the run that counts as "degrades", %.
pub const DEGRADED_PCT: f64 = 10.0;

/// A compared quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measure {
    /// `∫|r − y| dt` over the whole 80 s run, rad·s.
    Iae,
    /// Mean of `(r − y)²` over the whole run, rad².
    Mse,
    /// Mean of `(r − y)²` over the first 20 s (Table 4's window), rad².
    Mse20,
    /// Largest `|y − y_undisturbed|` over the run, rad (0 without the disturbance).
    Deviation,
}

impl Measure {
    /// All of them, in table order.
    pub const ALL: [Self; 4] = [Self::Iae, Self::Mse, Self::Mse20, Self::Deviation];

    /// Row name with unit.
    pub fn label(self) -> &'static str {
        match self {
            Self::Iae => "IAE, 0-80 s (rad s)",
            Self::Mse => "MSE, 0-80 s (rad²)",
            Self::Mse20 => "MSE, 0-20 s (rad²)",
            Self::Deviation => "largest deviation from the undisturbed run (rad)",
        }
    }

    /// Machine-readable name.
    pub fn id(self) -> &'static str {
        match self {
            Self::Iae => "iae_0_80",
            Self::Mse => "mse_0_80",
            Self::Mse20 => "mse_0_20",
            Self::Deviation => "max_deviation",
        }
    }
}

/// One comparison cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisturbanceRow {
    /// The quantity.
    pub measure: Measure,
    /// Axis index ([pitch, yaw]).
    pub axis: usize,
    /// The controller.
    pub controller: ControllerKind,
    /// Case 1 without the disturbance.
    pub without: f64,
    /// Case 1 with it.
    pub with: f64,
}

impl DisturbanceRow {
    /// `(with − without) / without`, % (`None` where `without` is 0).
    pub fn change_pct(&self) -> Option<f64> {
        (self.without != 0.0).then(|| 100.0 * (self.with - self.without) / self.without)
    }
}

/// The whole comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct DisturbanceComparison {
    /// Every (measure, axis, controller).
    pub rows: Vec<DisturbanceRow>,
}

const AXES: [&str; 2] = ["pitch", "yaw"];
const CONTROLLERS: [ControllerKind; 2] = [ControllerKind::Fuzzy, ControllerKind::Lqr];

impl DisturbanceComparison {
    /// Compare case 1 with and without the disturbance; `None` if a run is missing.
    pub fn from_runs(runs: &Runs) -> Option<Self> {
        let mut rows = Vec::new();
        for controller in CONTROLLERS {
            let without = &runs.get(controller, Case::Case1)?.trajectory;
            let with = &runs.get(controller, Case::Case1Disturbance)?.trajectory;
            for axis in 0..2 {
                for measure in Measure::ALL {
                    rows.push(DisturbanceRow {
                        measure,
                        axis,
                        controller,
                        without: value(measure, without, without, axis)?,
                        with: value(measure, with, without, axis)?,
                    });
                }
            }
        }
        Some(Self { rows })
    }

    /// One cell.
    pub fn get(
        &self,
        measure: Measure,
        axis: usize,
        controller: ControllerKind,
    ) -> Option<&DisturbanceRow> {
        self.rows
            .iter()
            .find(|r| r.measure == measure && r.axis == axis && r.controller == controller)
    }

    /// The IAE change of each axis for a controller, %.
    fn iae_changes(&self, controller: ControllerKind) -> Vec<f64> {
        (0..2)
            .filter_map(|axis| self.get(Measure::Iae, axis, controller)?.change_pct())
            .collect()
    }

    /// Whether the fuzzy tracking is nearly unchanged: |IAE change| ≤ [`UNCHANGED_PCT`] on both
    /// axes.
    pub fn fuzzy_nearly_unchanged(&self) -> bool {
        let c = self.iae_changes(ControllerKind::Fuzzy);
        c.len() == 2 && c.iter().all(|d| d.abs() <= UNCHANGED_PCT)
    }

    /// Whether the FF+LQR+PID degrades: IAE up by at least [`DEGRADED_PCT`] on both axes.
    pub fn lqr_degrades(&self) -> bool {
        let c = self.iae_changes(ControllerKind::Lqr);
        c.len() == 2 && c.iter().all(|&d| d >= DEGRADED_PCT)
    }

    /// One paragraph: the paper's claim, our numbers, the verdict.
    pub fn verdict(&self) -> String {
        let mut s = String::new();
        for controller in CONTROLLERS {
            let parts: Vec<String> = (0..2)
                .filter_map(|axis| {
                    let r = self.get(Measure::Iae, axis, controller)?;
                    let d = self.get(Measure::Deviation, axis, controller)?;
                    Some(format!(
                        "{} IAE {} -> {} rad s ({:+.1} %), largest deviation from the undisturbed \
                         run {} rad",
                        AXES.get(axis).copied().unwrap_or("?"),
                        significant4(r.without),
                        significant4(r.with),
                        r.change_pct().unwrap_or(f64::NAN),
                        significant4(d.with)
                    ))
                })
                .collect();
            let _ = write!(
                s,
                "{}: {}. ",
                controller_label(controller),
                parts.join("; ")
            );
        }
        let holds = self.fuzzy_nearly_unchanged() && self.lqr_degrades();
        s += if holds {
            "The paper's claim holds in our reproduction: the fuzzy controller's tracking is \
             nearly unchanged (IAE within 5 % on both axes) while the FF+LQR+PID's degrades \
             (IAE up by 10 % or more on both axes)."
        } else {
            "The paper's claim does NOT hold as stated in our reproduction (criteria: fuzzy IAE \
             within 5 % on both axes, FF+LQR+PID IAE up by 10 % or more on both axes)."
        };
        s
    }

    /// As Markdown: `quantity | axis | controller | without | with | change`.
    pub fn markdown(&self, notes: &str) -> String {
        let mut s = format!(
            "# Taskin 2014, Fig. 9/10: case 1 with and without the input disturbance\n\n\
             {notes}\n\n| quantity | axis | controller | without | with | change |\n\
             |---|---|---|---|---|---|\n"
        );
        for r in &self.rows {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} |",
                r.measure.label(),
                AXES.get(r.axis).copied().unwrap_or("?"),
                controller_label(r.controller),
                significant4(r.without),
                significant4(r.with),
                r.change_pct()
                    .map_or_else(|| "–".into(), |d| format!("{d:+.1} %"))
            );
        }
        s += "\n";
        s += &self.verdict();
        s += "\n";
        s
    }

    /// As CSV: `quantity,axis,controller,without,with,change_pct`.
    pub fn csv(&self) -> String {
        let mut s = String::from("quantity,axis,controller,without,with,change_pct\n");
        for r in &self.rows {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{}",
                r.measure.id(),
                AXES.get(r.axis).copied().unwrap_or("?"),
                r.controller.name(),
                r.without,
                r.with,
                r.change_pct()
                    .map_or_else(|| "-".into(), |d| format!("{d}"))
            );
        }
        s
    }
}

/// `measure` of one axis of `run`, `reference_run` being the undisturbed one.
fn value(
    measure: Measure,
    run: &Trajectory,
    reference_run: &Trajectory,
    axis: usize,
) -> Option<f64> {
    if axis > 1 {
        return None;
    }
    let series = run.axis(axis);
    let whole = Window::new(0.0, f64::INFINITY);
    Some(match measure {
        Measure::Iae => axis_metrics(&series, &whole).iae,
        Measure::Mse => axis_metrics(&series, &whole).mse,
        Measure::Mse20 => axis_metrics(&series, &Window::new(0.0, 20.0)).mse,
        Measure::Deviation => run
            .angle
            .get(axis)?
            .iter()
            .zip(reference_run.angle.get(axis)?)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max),
    })
}
