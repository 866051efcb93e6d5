//! The papers' simulation tables as printed, and the reason for every known difference.
//!
//! Each value is kept as the paper prints it (a string), so its precision is known and the
//! tables show it unchanged. The [`Reason`] for a cell that our code does not reproduce to 5 %
//! is written here, next to the value, so the two are reviewed together; its text and its check
//! live in [`super::reasons`]. A cell over 5 % without a reason fails the tests
//! (`tests/tests/reproduce_*.rs`), and so does a reason whose claim no longer holds or that sits
//! on a cell within 5 %.

pub use super::reason::Reason;
use crate::controllers::ControllerKind;
use crate::metrics::AxisMetrics;
use crate::scenario::PlantKind;

/// One of the two papers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Paper {
    /// Taskin 2014, fuzzy control of a TRMS (our reading: `docs/taskin-trms.md`).
    Taskin,
    /// Al-Haddad & Wahid, DILQRC for the INTECO TRAS (our reading: `docs/tras.md`).
    Tras,
}

impl Paper {
    /// Both papers.
    pub const ALL: [Self; 2] = [Self::Taskin, Self::Tras];

    /// Short name (command line, JSON, file names).
    pub fn id(self) -> &'static str {
        match self {
            Self::Taskin => "taskin",
            Self::Tras => "tras",
        }
    }

    /// Citation.
    pub fn title(self) -> &'static str {
        match self {
            Self::Taskin => "Taskin 2014, fuzzy control of a twin rotor MIMO system (TRMS)",
            Self::Tras => {
                "Al-Haddad & Wahid, decoupled integral LQR with anti-windup for the INTECO TRAS"
            }
        }
    }

    /// The plant model the paper's runs use.
    pub fn plant(self) -> PlantKind {
        match self {
            Self::Taskin => PlantKind::Trms,
            Self::Tras => PlantKind::Tras,
        }
    }

    /// The paper's simulation tables.
    pub fn tables(self) -> &'static [Table] {
        match self {
            Self::Taskin => &[Table::Taskin4],
            Self::Tras => &[Table::Tras3, Table::Tras4, Table::Tras5, Table::Tras6],
        }
    }

    /// The controllers the paper compares, in the tables' order.
    pub fn controllers(self) -> [ControllerKind; 2] {
        match self {
            Self::Taskin => [ControllerKind::Fuzzy, ControllerKind::Lqr],
            Self::Tras => [ControllerKind::Ccpid, ControllerKind::Dilqr],
        }
    }

    /// The runs (cases) the paper's tables and figures need.
    pub fn cases(self) -> &'static [Case] {
        match self {
            Self::Taskin => &[
                Case::Case1,
                Case::Case2,
                Case::Case3,
                Case::Case1Disturbance,
            ],
            Self::Tras => &[Case::Step, Case::Square, Case::Disturbance],
        }
    }
}

/// A simulation table of one of the papers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Table {
    /// Taskin Table 4: step response characteristics (cases 1–3, first 20 s).
    Taskin4,
    /// TRAS Table 3: RT, ST, OV on the step.
    Tras3,
    /// TRAS Table 4: IAE, IAC, TV on the step.
    Tras4,
    /// TRAS Table 5: IAE, IAC, TV on the square waves.
    Tras5,
    /// TRAS Table 6: IAE, IAC, TV on the step with the 0.2 rad disturbance at 25 s.
    Tras6,
}

impl Table {
    /// The paper it is from.
    pub fn paper(self) -> Paper {
        match self {
            Self::Taskin4 => Paper::Taskin,
            _ => Paper::Tras,
        }
    }

    /// Its number in the paper.
    pub fn number(self) -> u32 {
        match self {
            Self::Taskin4 | Self::Tras4 => 4,
            Self::Tras3 => 3,
            Self::Tras5 => 5,
            Self::Tras6 => 6,
        }
    }

    /// File name without extension, e.g. `taskin-table4`.
    pub fn file_stem(self) -> String {
        format!("{}-table{}", self.paper().id(), self.number())
    }

    /// The paper's caption.
    pub fn caption(self) -> &'static str {
        match self {
            Self::Taskin4 => "Comparison of the step response characteristics",
            Self::Tras3 => "Step reference performance characteristics",
            Self::Tras4 => {
                "Error, control and total variation indices of DILQRC and CCPIDC due to step input"
            }
            Self::Tras5 => {
                "Error, control and total variation indices of DILQR and CCPIDC due to square wave input"
            }
            Self::Tras6 => {
                "Error, control and total variation indices of DILQRC and CCPIDC due to step input subjected to external disturbance"
            }
        }
    }
}

/// A run of the reproduction: one of the papers' reference/disturbance cases.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Case {
    /// Taskin case 1: square then sine on pitch and yaw (Fig. 6).
    Case1,
    /// Taskin case 2: pitch only, yaw held at 0 (Fig. 7).
    Case2,
    /// Taskin case 3: yaw only, pitch held at 0 (Fig. 8).
    Case3,
    /// Taskin case 1 under the input disturbance (Fig. 9/10; ours, see
    /// [`crate::scenario::taskin_disturbance`]).
    Case1Disturbance,
    /// TRAS step, 0.8 rad horizontal / 0.3 rad vertical (Fig. 6/7, Tables 3/4).
    Step,
    /// TRAS square waves (Fig. 8/9, Table 5).
    Square,
    /// TRAS step with the 0.2 rad step disturbance at 25 s (Fig. 10/11, Table 6).
    Disturbance,
}

impl Case {
    /// Short name (JSON, CSV).
    pub fn id(self) -> &'static str {
        match self {
            Self::Case1 => "case1",
            Self::Case2 => "case2",
            Self::Case3 => "case3",
            Self::Case1Disturbance => "case1-disturbance",
            Self::Step => "step",
            Self::Square => "square",
            Self::Disturbance => "disturbance",
        }
    }

    /// What a reader sees in a table.
    pub fn label(self) -> &'static str {
        match self {
            Self::Case1 => "Case 1",
            Self::Case2 => "Case 2",
            Self::Case3 => "Case 3",
            Self::Case1Disturbance => "Case 1 + disturbance",
            Self::Step => "step",
            Self::Square => "square wave",
            Self::Disturbance => "step + disturbance",
        }
    }

    /// The built-in scenario it runs (`twinrotor-sim scenarios`).
    pub fn scenario(self) -> &'static str {
        match self {
            Self::Case1 => "taskin-case1",
            Self::Case2 => "taskin-case2",
            Self::Case3 => "taskin-case3",
            Self::Case1Disturbance => "taskin-case1-disturbance",
            Self::Step => "tras-step",
            Self::Square => "tras-square",
            Self::Disturbance => "tras-disturbance",
        }
    }

    /// The paper it belongs to.
    pub fn paper(self) -> Paper {
        match self {
            Self::Case1 | Self::Case2 | Self::Case3 | Self::Case1Disturbance => Paper::Taskin,
            Self::Step | Self::Square | Self::Disturbance => Paper::Tras,
        }
    }
}

/// A quantity reported in the papers' tables, with the paper's definition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Taskin's "rise time": from the step to 90 % of it, s (`docs/taskin-trms.md`, Metrics).
    TimeTo90,
    /// TRAS "RT": from 10 % to 90 % of the step, s.
    RiseTime,
    /// Overshoot, % of the step.
    Overshoot,
    /// Settling time into the 5 % band, s (both papers).
    SettlingTime5,
    /// Taskin: `|r − y|` just before 20 s, % of 1 rad.
    SteadyStateError,
    /// Taskin: mean squared error over the first 20 s, rad².
    Mse,
    /// TRAS Eq. 36: `∫|e| dt` over the run, rad·s.
    Iae,
    /// TRAS Eq. 37: `∫|u| dt` over the run (u normalised), s.
    Iac,
    /// TRAS Eq. 38: `Σ|Δu|` over the run (u normalised).
    Tv,
}

impl Quantity {
    /// Machine-readable name (JSON, CSV): the key `twinrotor-sim run --json` uses for it.
    pub fn id(self) -> &'static str {
        match self {
            Self::TimeTo90 => "time_to_90",
            Self::RiseTime => "rise_time",
            Self::Overshoot => "overshoot_pct",
            Self::SettlingTime5 => "settling_time_5",
            Self::SteadyStateError => "steady_state_error_pct",
            Self::Mse => "mse",
            Self::Iae => "iae",
            Self::Iac => "iac",
            Self::Tv => "tv",
        }
    }

    /// The paper's row name with unit.
    pub fn label(self) -> &'static str {
        match self {
            Self::TimeTo90 => "Rise time, step to 90 % (s)",
            Self::RiseTime => "RT, 10-90 % (s)",
            Self::Overshoot => "Overshoot (%)",
            Self::SettlingTime5 => "Settling time, 5 % (s)",
            Self::SteadyStateError => "Steady-state error (%)",
            Self::Mse => "Mean-squared error (rad²)",
            Self::Iae => "IAE (rad s)",
            Self::Iac => "IAC (s)",
            Self::Tv => "TV (-)",
        }
    }

    /// Our value of the quantity in one axis' metrics (`None` where it does not apply).
    pub fn of(self, m: &AxisMetrics) -> Option<f64> {
        let finite = |v: f64| v.is_finite().then_some(v);
        match self {
            Self::TimeTo90 => m.time_to_90,
            Self::RiseTime => m.rise_time,
            Self::Overshoot => m.overshoot_pct,
            Self::SettlingTime5 => m.settling_time_5,
            Self::SteadyStateError => m.steady_state_error_pct,
            Self::Mse => finite(m.mse),
            Self::Iae => finite(m.iae),
            Self::Iac => finite(m.iac),
            Self::Tv => finite(m.tv),
        }
    }
}

/// A value as the paper prints it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Printed {
    /// A number, exactly as printed (its digits give its precision).
    Number(&'static str),
    /// "–": the quantity does not apply (no step on this axis in this case).
    Dash,
    /// "–" where the text says the value is zero (Taskin: "there are no overshoots occurred in
    /// the proposed controller's results").
    DashMeaningZero,
}

impl Printed {
    /// The value as a number (`None` for "not applicable").
    pub fn value(self) -> Option<f64> {
        match self {
            Self::Number(s) => s.parse().ok(),
            Self::Dash => None,
            Self::DashMeaningZero => Some(0.0),
        }
    }

    /// How it is shown in our tables.
    pub fn shown(self) -> &'static str {
        match self {
            Self::Number(s) => s,
            Self::Dash => "–",
            Self::DashMeaningZero => "– (0)",
        }
    }

    /// Half a unit in the last printed digit: the rounding of the printed value.
    pub fn half_unit(self) -> Option<f64> {
        let Self::Number(s) = self else { return None };
        let decimals = s.split_once('.').map_or(0, |(_, d)| d.len());
        Some(0.5 * 10f64.powi(-i32::try_from(decimals).ok()?))
    }
}

/// One printed cell and, where it is not reproduced to 5 %, why.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cell {
    /// The printed value.
    pub printed: Printed,
    /// The reason for a difference over 5 % (`None`: we reproduce it).
    pub reason: Option<Reason>,
}

impl Cell {
    /// The same cell with a reason for its difference.
    pub const fn because(self, reason: Reason) -> Self {
        Self {
            reason: Some(reason),
            ..self
        }
    }

    /// The same cell, marked as off only by the paper's rounding (checked by the tests).
    pub const fn rounded(self) -> Self {
        Self {
            reason: Some(Reason::Rounding),
            ..self
        }
    }
}

/// A printed number.
const fn n(printed: &'static str) -> Cell {
    Cell {
        printed: Printed::Number(printed),
        reason: None,
    }
}

/// "–": not applicable.
const NA: Cell = Cell {
    printed: Printed::Dash,
    reason: None,
};

/// "–" meaning no overshoot.
const ZERO: Cell = Cell {
    printed: Printed::DashMeaningZero,
    reason: None,
};

/// One cell of a paper table, located.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperCell {
    /// The table.
    pub table: Table,
    /// The row's quantity.
    pub quantity: Quantity,
    /// The run it comes from.
    pub case: Case,
    /// Axis index in the plant's order ([pitch, yaw] / [horizontal, vertical]).
    pub axis: usize,
    /// The controller.
    pub controller: ControllerKind,
    /// Printed value and reason.
    pub cell: Cell,
}

const PITCH: usize = 0;
const YAW: usize = 1;
const HORIZONTAL: usize = 0;
const VERTICAL: usize = 1;

/// Taskin Table 4's columns, left to right.
const TASKIN_COLUMNS: [(Case, ControllerKind); 6] = [
    (Case::Case1, ControllerKind::Fuzzy),
    (Case::Case1, ControllerKind::Lqr),
    (Case::Case2, ControllerKind::Fuzzy),
    (Case::Case2, ControllerKind::Lqr),
    (Case::Case3, ControllerKind::Fuzzy),
    (Case::Case3, ControllerKind::Lqr),
];

/// One row of Taskin Table 4: a quantity on one axis, the cells in [`TASKIN_COLUMNS`] order.
struct TaskinRow {
    quantity: Quantity,
    axis: usize,
    cells: [Cell; 6],
}

/// Taskin 2014, Table 4, as printed. Columns: case 1 fuzzy, case 1 FF+LQR+PID, case 2 fuzzy,
/// case 2 FF+LQR+PID, case 3 fuzzy, case 3 FF+LQR+PID.
const TASKIN_TABLE4: [TaskinRow; 10] = [
    TaskinRow {
        quantity: Quantity::TimeTo90,
        axis: PITCH,
        cells: [n("1.222"), n("1.282"), n("1.226"), n("1.289"), NA, NA],
    },
    TaskinRow {
        quantity: Quantity::TimeTo90,
        axis: YAW,
        cells: [n("1.188"), n("0.978"), NA, NA, n("1.193"), n("0.953")],
    },
    TaskinRow {
        quantity: Quantity::Overshoot,
        axis: PITCH,
        cells: [ZERO, n("28.51"), ZERO, n("28.85"), NA, NA],
    },
    TaskinRow {
        quantity: Quantity::Overshoot,
        axis: YAW,
        cells: [ZERO, n("20.20"), NA, NA, ZERO, n("27.88")],
    },
    TaskinRow {
        quantity: Quantity::SettlingTime5,
        axis: PITCH,
        cells: [n("1.596"), n("8.410"), n("1.600"), n("8.454"), NA, NA],
    },
    TaskinRow {
        quantity: Quantity::SettlingTime5,
        axis: YAW,
        cells: [n("1.529"), n("7.069"), NA, NA, n("1.531"), n("6.816")],
    },
    TaskinRow {
        quantity: Quantity::SteadyStateError,
        axis: PITCH,
        cells: [
            n("0.3730"),
            n("0.0456").because(Reason::UnroundedGain),
            n("0.3728"),
            n("0.0448").because(Reason::UnroundedGain),
            n("0.6840"),
            n("0.0001").rounded(),
        ],
    },
    TaskinRow {
        quantity: Quantity::SteadyStateError,
        axis: YAW,
        cells: [
            n("0.1151"),
            n("0.0035").because(Reason::UnroundedGain),
            n("0.1151"),
            n("0.0022").because(Reason::UnroundedGain),
            n("0.1932"),
            n("0.0011").because(Reason::SlowModeResidue),
        ],
    },
    TaskinRow {
        quantity: Quantity::Mse,
        axis: PITCH,
        cells: [
            n("0.0149"),
            n("0.0287"),
            n("0.0152"),
            n("0.0295"),
            n("0.00005").rounded(),
            n("0.00006"),
        ],
    },
    TaskinRow {
        quantity: Quantity::Mse,
        axis: YAW,
        cells: [
            n("0.0148"),
            n("0.0225"),
            n("0.000002"),
            n("0.0009"),
            n("0.0151").because(Reason::FuzzyYawLag),
            n("0.0272"),
        ],
    },
];

/// One row of a TRAS table: a controller on one plane, the cells in the table's quantity order.
struct TrasRow {
    controller: ControllerKind,
    axis: usize,
    cells: [Cell; 3],
}

/// One TRAS simulation table.
struct TrasTable {
    table: Table,
    case: Case,
    quantities: [Quantity; 3],
    rows: [TrasRow; 4],
}

/// A CCPIDC cell: the paper's (INTECO's) value, compared with our own CCPIDC.
const fn c(printed: &'static str) -> Cell {
    Cell {
        printed: Printed::Number(printed),
        reason: Some(Reason::NotThePapersCcpidc),
    }
}

/// TRAS Tables 3–6 (simulation), as printed. CCPIDC rows first, as in the paper.
const TRAS_TABLES: [TrasTable; 4] = [
    TrasTable {
        table: Table::Tras3,
        case: Case::Step,
        quantities: [
            Quantity::RiseTime,
            Quantity::SettlingTime5,
            Quantity::Overshoot,
        ],
        rows: [
            TrasRow {
                controller: ControllerKind::Ccpid,
                axis: HORIZONTAL,
                cells: [c("2.07"), c("44.77"), c("9.75")],
            },
            TrasRow {
                controller: ControllerKind::Ccpid,
                axis: VERTICAL,
                cells: [c("0.49"), n("7.02"), c("42.06")],
            },
            TrasRow {
                controller: ControllerKind::Dilqr,
                axis: HORIZONTAL,
                cells: [
                    n("1.39").because(Reason::SlowHorizontalDesign),
                    n("2.02").because(Reason::SlowHorizontalDesign),
                    n("0.70").because(Reason::SlowHorizontalDesign),
                ],
            },
            TrasRow {
                controller: ControllerKind::Dilqr,
                axis: VERTICAL,
                cells: [
                    n("1.37").because(Reason::FastVerticalPlant),
                    n("5.44").because(Reason::NoVerticalOvershoot),
                    n("10.02").because(Reason::NoVerticalOvershoot),
                ],
            },
        ],
    },
    TrasTable {
        table: Table::Tras4,
        case: Case::Step,
        quantities: [Quantity::Iae, Quantity::Iac, Quantity::Tv],
        rows: [
            TrasRow {
                controller: ControllerKind::Ccpid,
                axis: HORIZONTAL,
                // IAC within 5 %: mostly the hold input that any controller needs (DILQRC row).
                cells: [c("3.30"), n("9.00"), c("3.68")],
            },
            TrasRow {
                controller: ControllerKind::Ccpid,
                axis: VERTICAL,
                cells: [c("1.04"), c("20.33"), c("3.00")],
            },
            TrasRow {
                controller: ControllerKind::Dilqr,
                axis: HORIZONTAL,
                cells: [
                    n("0.82").because(Reason::SlowerHorizontalIae),
                    n("8.75").because(Reason::HoldInput),
                    n("2.76").because(Reason::JumpTv),
                ],
            },
            TrasRow {
                controller: ControllerKind::Dilqr,
                axis: VERTICAL,
                cells: [
                    n("1.03").because(Reason::OvershootingVerticalIae),
                    n("20.14").because(Reason::HoldInput),
                    n("2.06").because(Reason::JumpTv),
                ],
            },
        ],
    },
    TrasTable {
        table: Table::Tras5,
        case: Case::Square,
        quantities: [Quantity::Iae, Quantity::Iac, Quantity::Tv],
        rows: [
            TrasRow {
                controller: ControllerKind::Ccpid,
                axis: HORIZONTAL,
                cells: [c("13.98"), c("16.20"), c("27.21")],
            },
            TrasRow {
                controller: ControllerKind::Ccpid,
                axis: VERTICAL,
                cells: [c("7.17"), c("28.05"), c("22.33")],
            },
            TrasRow {
                controller: ControllerKind::Dilqr,
                axis: HORIZONTAL,
                cells: [
                    n("9.50").because(Reason::SquareLength),
                    n("16.54").because(Reason::SquareLength),
                    n("35.76").because(Reason::JumpTv),
                ],
            },
            TrasRow {
                controller: ControllerKind::Dilqr,
                axis: VERTICAL,
                cells: [
                    n("4.90").because(Reason::SquareLength),
                    n("28.88").because(Reason::SquareLength),
                    n("28.70").because(Reason::JumpTv),
                ],
            },
        ],
    },
    TrasTable {
        table: Table::Tras6,
        case: Case::Disturbance,
        quantities: [Quantity::Iae, Quantity::Iac, Quantity::Tv],
        rows: [
            TrasRow {
                controller: ControllerKind::Ccpid,
                axis: HORIZONTAL,
                cells: [c("3.41"), n("8.66"), c("5.15")],
            },
            TrasRow {
                controller: ControllerKind::Ccpid,
                axis: VERTICAL,
                cells: [c("1.40"), c("18.80"), c("4.37")],
            },
            TrasRow {
                controller: ControllerKind::Dilqr,
                axis: HORIZONTAL,
                cells: [
                    n("1.06").because(Reason::DisturbanceShareIae),
                    n("8.74"),
                    n("8.68").because(Reason::DisturbanceTv),
                ],
            },
            TrasRow {
                controller: ControllerKind::Dilqr,
                axis: VERTICAL,
                cells: [
                    n("1.30").because(Reason::DisturbanceShareIae),
                    n("18.85").because(Reason::HoldInputDisturbed),
                    n("7.72").because(Reason::DisturbanceTv),
                ],
            },
        ],
    },
];

/// Every printed cell of `table`, in the paper's reading order (row by row).
pub fn cells(table: Table) -> Vec<PaperCell> {
    if table == Table::Taskin4 {
        return TASKIN_TABLE4
            .iter()
            .flat_map(|row| {
                row.cells
                    .iter()
                    .zip(TASKIN_COLUMNS)
                    .map(move |(&cell, (case, controller))| PaperCell {
                        table,
                        quantity: row.quantity,
                        case,
                        axis: row.axis,
                        controller,
                        cell,
                    })
            })
            .collect();
    }
    TRAS_TABLES
        .iter()
        .filter(|t| t.table == table)
        .flat_map(|t| {
            t.rows.iter().flat_map(move |row| {
                row.cells
                    .iter()
                    .zip(t.quantities)
                    .map(move |(&cell, quantity)| PaperCell {
                        table,
                        quantity,
                        case: t.case,
                        axis: row.axis,
                        controller: row.controller,
                        cell,
                    })
            })
        })
        .collect()
}

/// How a controller is named in the tables.
pub fn controller_label(kind: ControllerKind) -> &'static str {
    match kind {
        ControllerKind::Fuzzy => "Fuzzy",
        ControllerKind::Lqr => "FF+LQR+PID",
        ControllerKind::Dilqr => "DILQRC",
        ControllerKind::Ccpid => "CCPIDC (ours)",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_printed_number_parses_and_tables_are_complete() {
        let taskin = cells(Table::Taskin4);
        assert_eq!(
            taskin.len(),
            3 * 5 * 2 * 2,
            "3 cases × 5 quantities × 2 axes × 2"
        );
        for table in Paper::Tras.tables() {
            assert_eq!(cells(*table).len(), 12, "{table:?}");
        }
        for table in Paper::ALL.iter().flat_map(|p| p.tables()) {
            for cell in cells(*table) {
                if let Printed::Number(s) = cell.cell.printed {
                    assert!(s.parse::<f64>().is_ok(), "{s}");
                }
            }
        }
    }

    #[test]
    fn half_unit_follows_the_printed_digits() {
        assert_eq!(Printed::Number("0.00005").half_unit(), Some(0.5e-5));
        assert_eq!(Printed::Number("28.51").half_unit(), Some(0.005));
        assert_eq!(Printed::Number("7").half_unit(), Some(0.5));
        assert_eq!(Printed::Dash.half_unit(), None);
    }
}
