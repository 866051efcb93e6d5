//! Paper vs ours, cell by cell: the rows `quantity | case | axis | controller | paper | ours |
//! difference`, as Markdown, CSV and JSON.
//!
//! A cell is **off** when ours differs from the paper by more than [`OFF_PCT`] % of the paper's
//! value; where the paper's value is 0 (Taskin's fuzzy overshoot, printed "–"), when ours is
//! beyond [`ZERO_TOLERANCE`] in the quantity's unit (the "overshoot 0 ± 0.5 %"). A
//! number where the paper prints "–" (or the reverse) is off too.

use std::fmt::Write as _;

use serde_json::{Value, json};

use super::paper::{self, Case, Paper, PaperCell, Printed, Quantity, Reason, Table};
use super::reason::Explanation;
use super::runs::Runs;
use crate::controllers::ControllerKind;

/// The relative difference beyond which a cell needs a reason, %.
pub const OFF_PCT: f64 = 5.0;

/// The absolute difference beyond which a cell whose paper value is 0 needs a reason, in the
/// quantity's unit (only overshoots, in %, are printed as 0).
pub const ZERO_TOLERANCE: f64 = 0.5;

/// One cell, paper and ours.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The table.
    pub table: Table,
    /// The quantity.
    pub quantity: Quantity,
    /// The run.
    pub case: Case,
    /// Axis name (`pitch`, `yaw`, `horizontal`, `vertical`).
    pub axis: &'static str,
    /// The controller.
    pub controller: ControllerKind,
    /// The paper's value as printed.
    pub printed: Printed,
    /// Ours (`None` where the quantity does not apply, or the run has no such value).
    pub ours: Option<f64>,
    /// The recorded reason for a difference over 5 %.
    pub reason: Option<Reason>,
    /// That reason evaluated on this reproduction (set by [`super::reproduce`]).
    pub explanation: Option<Explanation>,
}

/// How ours compares with the paper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Difference {
    /// Neither has a value ("–" in the paper, none of ours).
    NotApplicable,
    /// `(ours − paper) / |paper|`, %.
    Relative(f64),
    /// `ours − paper` where the paper's value is 0, in the quantity's unit.
    Absolute(f64),
    /// Only one side has a value.
    Missing,
}

impl Row {
    /// The paper's value as a number.
    pub fn paper_value(&self) -> Option<f64> {
        self.printed.value()
    }

    /// Ours against the paper's.
    pub fn difference(&self) -> Difference {
        match (self.paper_value(), self.ours) {
            (None, None) => Difference::NotApplicable,
            (Some(p), Some(o)) if p == 0.0 => Difference::Absolute(o - p),
            (Some(p), Some(o)) => Difference::Relative(100.0 * (o - p) / p.abs()),
            _ => Difference::Missing,
        }
    }

    /// Whether the cell is off by more than 5 % (see the module docs).
    pub fn is_off(&self) -> bool {
        match self.difference() {
            Difference::NotApplicable => false,
            Difference::Relative(d) => d.abs() > OFF_PCT,
            Difference::Absolute(d) => d.abs() > ZERO_TOLERANCE,
            Difference::Missing => true,
        }
    }

    /// Whether ours rounds to the printed value (the [`Reason::Rounding`] claim).
    pub fn rounds_to_printed(&self) -> bool {
        match (self.paper_value(), self.ours, self.printed.half_unit()) {
            // A hair of slack for the decimal parse of the printed value.
            (Some(p), Some(o), Some(h)) => (o - p).abs() <= h * (1.0 + 1e-9),
            _ => false,
        }
    }

    /// The reason text, if a reason is recorded and evaluated.
    pub fn reason_text(&self) -> Option<String> {
        self.explanation.as_ref().map(|e| e.text.clone())
    }

    /// Whether a recorded reason is stale: it sits on a cell within 5 %, or its claim fails (or
    /// it was never evaluated).
    pub fn reason_is_stale(&self) -> bool {
        self.reason.is_some()
            && (!self.is_off() || !self.explanation.as_ref().is_some_and(|e| e.holds))
    }

    /// The difference as a number (relative % or absolute), `None` where not applicable.
    pub fn difference_value(&self) -> Option<f64> {
        match self.difference() {
            Difference::Relative(d) | Difference::Absolute(d) => Some(d),
            Difference::NotApplicable | Difference::Missing => None,
        }
    }

    /// The difference as shown in the tables.
    pub fn difference_shown(&self) -> String {
        match self.difference() {
            Difference::NotApplicable => "–".into(),
            Difference::Relative(d) => format!("{d:+.1} %"),
            Difference::Absolute(d) => format!("{d:+.2} (abs.)"),
            Difference::Missing => "missing".into(),
        }
    }

    /// Ours as shown in the tables: 4 significant digits, fixed notation.
    pub fn ours_shown(&self) -> String {
        self.ours.map_or_else(|| "–".into(), significant4)
    }

    /// One JSON object: `{"paper", "table", "quantity", "case", "axis", "controller",
    /// "paper_value", "ours", "difference", "difference_unit", "off", "reason_kind",
    /// "reason"}` (`null` where there is no value). `quantity` uses the metric names of
    /// `twinrotor-sim run --json`; `difference` is in % of the paper's value
    /// (`difference_unit` `"pct"`) or, where the paper's value is 0, in the quantity's unit
    /// (`"absolute"`).
    pub fn to_json(&self) -> Value {
        let unit = match self.difference() {
            Difference::Relative(_) => Some("pct"),
            Difference::Absolute(_) => Some("absolute"),
            Difference::NotApplicable | Difference::Missing => None,
        };
        json!({
            "paper": self.table.paper().id(),
            "table": self.table.number(),
            "quantity": self.quantity.id(),
            "case": self.case.id(),
            "axis": self.axis,
            "controller": self.controller.name(),
            "paper_value": self.paper_value(),
            "ours": self.ours,
            "difference": self.difference_value(),
            "difference_unit": unit,
            "off": self.is_off(),
            "reason_kind": self.reason.map(|r| r.kind().id()),
            "reason": self.reason_text(),
        })
    }
}

/// `v` with 4 significant digits in fixed notation (`0.00004577`, `1.222`, `28.60`).
pub fn significant4(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let magnitude = v.abs().log10().floor() as i32;
    let decimals = usize::try_from((3 - magnitude).max(0)).unwrap_or(0);
    format!("{v:.decimals$}")
}

/// The rows of `table` from the finished `runs` (a cell whose run is missing has no value).
pub fn rows(table: Table, runs: &Runs) -> Vec<Row> {
    let axes = table.paper().plant().axes();
    paper::cells(table)
        .into_iter()
        .map(
            |PaperCell {
                 table,
                 quantity,
                 case,
                 axis,
                 controller,
                 cell,
             }| {
                let ours = runs
                    .get(controller, case)
                    .and_then(|r| r.report.axes.get(axis))
                    .and_then(|m| quantity.of(m));
                Row {
                    table,
                    quantity,
                    case,
                    axis: axes.get(axis).copied().unwrap_or("?"),
                    controller,
                    printed: cell.printed,
                    ours,
                    reason: cell.reason,
                    explanation: None,
                }
            },
        )
        .collect()
}

/// The rows of every table of `papers`.
pub fn all_rows(papers: &[Paper], runs: &Runs) -> Vec<Row> {
    papers
        .iter()
        .flat_map(|p| p.tables())
        .flat_map(|&t| rows(t, runs))
        .collect()
}

const HEADER: [&str; 7] = [
    "quantity",
    "case",
    "axis",
    "controller",
    "paper",
    "ours",
    "difference",
];

/// A table as Markdown: title, how it was computed, the rows, then the reasons of the cells
/// over 5 %.
pub fn markdown(table: Table, rows: &[Row], notes: &str) -> String {
    let mut s = format!(
        "# {}, Table {}: {}\n\n{notes}\n\n",
        table.paper().title(),
        table.number(),
        table.caption()
    );
    let _ = writeln!(s, "| {} |", HEADER.join(" | "));
    let _ = writeln!(s, "|{}", "---|".repeat(HEADER.len()));
    for r in rows.iter().filter(|r| r.table == table) {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {}{} |",
            r.quantity.label(),
            r.case.label(),
            r.axis,
            paper::controller_label(r.controller),
            r.printed.shown(),
            r.ours_shown(),
            r.difference_shown(),
            if r.is_off() { " ¹" } else { "" }
        );
    }
    let off: Vec<_> = rows
        .iter()
        .filter(|r| r.table == table && r.is_off())
        .collect();
    if !off.is_empty() {
        s += "\n¹ Off by more than 5 % of the paper's value (or 0.5 where the paper's is 0):\n\n";
        for r in off {
            let _ = writeln!(
                s,
                "- {} / {} / {} / {}: {}",
                r.quantity.label(),
                r.case.label(),
                r.axis,
                paper::controller_label(r.controller),
                reason_line(r)
            );
        }
    }
    s
}

/// "*kind*: text" of a row's reason, or the marker of a missing one.
pub fn reason_line(r: &Row) -> String {
    match (r.reason, r.reason_text()) {
        (Some(reason), Some(text)) => format!("*{}*: {text}", reason.kind().label()),
        _ => "NO REASON RECORDED".into(),
    }
}

/// A table as CSV with the header `quantity,case,axis,controller,paper,ours,difference` (paper
/// as printed, `-` for "–"; ours in full precision; difference as in the Markdown table).
pub fn csv(table: Table, rows: &[Row]) -> String {
    let mut s = HEADER.join(",") + "\n";
    for r in rows.iter().filter(|r| r.table == table) {
        let paper = match r.printed {
            Printed::Number(v) => v.to_string(),
            Printed::Dash => "-".into(),
            Printed::DashMeaningZero => "0".into(),
        };
        let ours = r.ours.map_or_else(|| "-".into(), |v| format!("{v}"));
        let _ = writeln!(
            s,
            "{},{},{},{},{paper},{ours},{}",
            r.quantity.id(),
            r.case.id(),
            r.axis,
            r.controller.name(),
            r.difference_shown().replace('–', "-")
        );
    }
    s
}

/// All rows as one JSON array.
pub fn json(rows: &[Row]) -> Value {
    Value::Array(rows.iter().map(Row::to_json).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(printed: Printed, ours: Option<f64>) -> Row {
        Row {
            table: Table::Taskin4,
            quantity: Quantity::Overshoot,
            case: Case::Case1,
            axis: "pitch",
            controller: ControllerKind::Fuzzy,
            printed,
            ours,
            reason: None,
            explanation: None,
        }
    }

    #[test]
    fn differences_and_the_five_percent_rule() {
        let r = row(Printed::Number("2.00"), Some(2.09));
        assert!(matches!(r.difference(), Difference::Relative(d) if (d - 4.5).abs() < 1e-9));
        assert!(!r.is_off());
        assert!(row(Printed::Number("2.00"), Some(1.89)).is_off());
        let zero = row(Printed::DashMeaningZero, Some(0.4));
        assert_eq!(zero.difference(), Difference::Absolute(0.4));
        assert!(!zero.is_off());
        assert!(row(Printed::DashMeaningZero, Some(0.6)).is_off());
        assert_eq!(
            row(Printed::Dash, None).difference(),
            Difference::NotApplicable
        );
        assert!(row(Printed::Dash, Some(1.0)).is_off());
        assert!(row(Printed::Number("1.0"), None).is_off());
    }

    #[test]
    fn rounding_claim_uses_the_printed_digits() {
        assert!(row(Printed::Number("0.00005"), Some(4.6e-5)).rounds_to_printed());
        assert!(!row(Printed::Number("0.00005"), Some(4.4e-5)).rounds_to_printed());
        assert!(!row(Printed::Dash, Some(4.6e-5)).rounds_to_printed());
    }

    #[test]
    fn four_significant_digits() {
        assert_eq!(significant4(1.22437), "1.224");
        assert_eq!(significant4(28.6043), "28.60");
        assert_eq!(significant4(4.577e-5), "0.00004577");
        assert_eq!(significant4(1234.4), "1234");
        assert_eq!(significant4(0.0), "0");
    }
}
