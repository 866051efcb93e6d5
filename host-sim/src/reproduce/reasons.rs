//! Why a cell differs from the paper by more than 5 %, as a checked claim.
//!
//! A [`Reason`] is recorded next to the printed value it explains (in [`super::paper`]). When
//! the reproduction has run, each reason is [`explain`]ed for its cell: its text is rendered
//! from numbers the reproduction computed ([`super::evidence`]) or read from the tables, every
//! computed number it quotes is listed as a [`Quoted`] figure (the tests pin each within 1 %),
//! and the claim it makes is tested ([`Explanation::holds`]). A reason whose claim fails, or
//! that sits on a cell within 5 %, is stale and fails the tests.

use super::evidence::{Evidence, LONG_SQUARE, TRAS_DISTURBANCE_AT, TV_WINDOW, TaskinEvidence};
use super::paper::{Case, Quantity, Table};
use super::reason::{Explanation, Quoted, Reason};
use super::runs::Runs;
use super::tables::{OFF_PCT, Row, significant4};
use crate::controllers::ControllerKind;

/// What a reason may consult.
pub struct Facts<'a> {
    /// Every table row of the reproduction.
    pub rows: &'a [Row],
    /// The computed evidence.
    pub evidence: &'a Evidence,
    /// The runs.
    pub runs: &'a Runs,
}

impl Facts<'_> {
    /// The row of `table` with `quantity`, `case`, axis index and controller.
    fn row(
        &self,
        table: Table,
        quantity: Quantity,
        case: Case,
        axis: usize,
        controller: ControllerKind,
    ) -> Option<&Row> {
        let name = table.paper().plant().axes().get(axis).copied()?;
        self.rows.iter().find(|r| {
            r.table == table
                && r.quantity == quantity
                && r.case == case
                && r.axis == name
                && r.controller == controller
        })
    }

    /// `(ours, paper)` of that row, both present.
    fn pair(
        &self,
        table: Table,
        quantity: Quantity,
        case: Case,
        axis: usize,
        controller: ControllerKind,
    ) -> Option<(f64, f64)> {
        let r = self.row(table, quantity, case, axis, controller)?;
        Some((r.ours?, r.paper_value()?))
    }

    fn duration(&self, controller: ControllerKind, case: Case) -> Option<f64> {
        Some(self.runs.get(controller, case)?.report.duration)
    }
}

/// The axis index of a row in its plant's axis order.
fn axis_index(row: &Row) -> Option<usize> {
    row.table
        .paper()
        .plant()
        .axes()
        .iter()
        .position(|a| *a == row.axis)
}

/// Builds an explanation: collects the quoted figures as the text is written.
struct Draft {
    quoted: Vec<Quoted>,
}

impl Draft {
    /// Quote `value` under `key`, rendered with `decimals` decimals.
    fn q(&mut self, key: impl Into<String>, value: f64, decimals: usize) -> String {
        self.quoted.push(Quoted {
            key: key.into(),
            value,
        });
        format!("{value:.decimals$}")
    }

    /// Quote `value` with 4 significant digits.
    fn q4(&mut self, key: impl Into<String>, value: f64) -> String {
        self.quoted.push(Quoted {
            key: key.into(),
            value,
        });
        significant4(value)
    }
}

/// Evaluate `reason` for `row`.
pub fn explain(reason: Reason, row: &Row, facts: &Facts) -> Explanation {
    let mut d = Draft { quoted: Vec::new() };
    let (text, holds, claim) = render(reason, row, facts, &mut d).unwrap_or_else(|| {
        (
            format!("{reason:?}: the facts this reason needs are missing"),
            false,
            "the reason's facts are computed".into(),
        )
    });
    Explanation {
        reason,
        text,
        quoted: d.quoted,
        holds,
        claim,
    }
}

fn pct(a: f64, b: f64) -> f64 {
    100.0 * (a - b) / b.abs()
}

fn within(a: f64, b: f64, pct_limit: f64) -> bool {
    pct(a, b).abs() <= pct_limit
}

const H: usize = 0;
const V: usize = 1;

fn plane(axis: usize) -> &'static str {
    if axis == H { "horizontal" } else { "vertical" }
}

/// `(text, holds, claim)`, or `None` if a fact is missing.
fn render(reason: Reason, row: &Row, f: &Facts, d: &mut Draft) -> Option<(String, bool, String)> {
    use ControllerKind::{Dilqr, Fuzzy};
    let axis = axis_index(row)?;
    let ours = row.ours;
    let paper = row.paper_value();
    Some(match reason {
        Reason::Rounding => {
            let half = row.printed.half_unit()?;
            (
                format!(
                    "the paper prints too few digits: ours rounds to the printed {} (±{half})",
                    row.printed.shown()
                ),
                row.rounds_to_printed(),
                "ours rounds to the printed value".into(),
            )
        }
        Reason::NotThePapersCcpidc => {
            let ccpid: Vec<&Row> = f
                .rows
                .iter()
                .filter(|r| r.controller == ControllerKind::Ccpid)
                .collect();
            let off = ccpid.iter().filter(|r| r.is_off()).count();
            (
                format!(
                    "the paper's CCPIDC is INTECO's, whose structure and gains are unpublished; \
                     ours is the project's own cross-coupled PID baseline ({off} of its {} \
                     cells differ by more than {OFF_PCT} %)",
                    ccpid.len()
                ),
                row.controller == ControllerKind::Ccpid && 2 * off > ccpid.len(),
                "a CCPIDC cell, and most CCPIDC cells differ (were they mostly within 5 %, \
                 ours would be close to the paper's controller and each cell would need its own \
                 reason)"
                    .into(),
            )
        }
        Reason::UnroundedGain => {
            let t = f.evidence.taskin.as_ref()?;
            let (ours, paper) = (ours?, paper?);
            let case = case_index(row.case)?;
            let unrounded = (*t.unrounded_sse.get(case)?.get(axis)?)?;
            let key = format!("taskin/unrounded_sse/{}/{}", row.case.id(), row.axis);
            let text = format!(
                "(a.14) prints K to 3 digits; the paper evidently simulated the unrounded (a.13) \
                 design: with that K ours is {} ({:+.1} % from the printed {}, against {:+.1} % \
                 with the printed K). {}",
                d.q4(key, unrounded),
                pct(unrounded, paper),
                row.printed.shown(),
                pct(ours, paper),
                pole_shift(t, d)
            );
            (
                text,
                within(unrounded, paper, OFF_PCT),
                format!("the unrounded gain brings the cell within {OFF_PCT} %"),
            )
        }
        Reason::SlowModeResidue => {
            let t = f.evidence.taskin.as_ref()?;
            let (ours, paper) = (ours?, paper?);
            let unrounded = (*t.unrounded_sse.get(case_index(row.case)?)?.get(axis)?)?;
            let pole = t.slowest_pole_printed;
            // A residue ∝ e^{λ·20 s} moves by 5 % when λ moves by ln(1.05)/(20 s·|λ|).
            let sensitivity = 100.0 * 1.05f64.ln() / (20.0 * pole.abs());
            let text = format!(
                "a {:.1e} rad residue of the slowest closed-loop mode ({} /s) at 20 s: moving \
                 that pole by {} % moves the residue by 5 %, finer than Table 1's 3-4 printed \
                 digits pin the model; the unrounded (a.13) K gives {} ({:+.1} %), no closer",
                ours / 100.0,
                d.q("taskin/slowest_pole/printed", pole, 4),
                d.q("taskin/residue_pole_sensitivity_pct", sensitivity, 2),
                d.q4(
                    format!("taskin/unrounded_sse/{}/{}", row.case.id(), row.axis),
                    unrounded
                ),
                pct(unrounded, paper)
            );
            (
                text,
                !within(unrounded, paper, OFF_PCT) && sensitivity < 1.0,
                format!(
                    "the unrounded gain is off by more than {OFF_PCT} % too, and under 1 % on \
                     the pole moves the residue 5 %"
                ),
            )
        }
        Reason::FuzzyYawLag => {
            let (ours, paper) = (ours?, paper?);
            let (t90, t90_paper) =
                f.pair(Table::Taskin4, Quantity::TimeTo90, row.case, axis, Fuzzy)?;
            let lag = t90 - t90_paper;
            // A response shifted by `lag` adds about lag·(1 rad)² to ∫e² over the window.
            let window = 20.0;
            let estimate = 100.0 * lag / (paper * window);
            let text = format!(
                "our fuzzy yaw reaches 90 % {} s after the paper's ({:+.1} %, within {OFF_PCT} %); \
                 a response shifted by that lag adds about lag·(1 rad)² to the paper's {:.3} rad² \
                 s of squared error over 20 s, i.e. {} % of the MSE (ours is {:+.1} %); Fig. 5's \
                 membership functions are not printed, ours are triangles",
                d.q("taskin/fuzzy_yaw_lag_s", lag, 3),
                pct(t90, t90_paper),
                paper * window,
                d.q("taskin/fuzzy_yaw_lag_mse_pct", estimate, 1),
                pct(ours, paper)
            );
            let actual = pct(ours, paper);
            (
                text,
                lag > 0.0 && actual > 0.0 && estimate / actual > 0.5 && estimate / actual < 2.0,
                "our yaw lags, and the lag's estimate is within a factor 2 of the MSE \
                 difference"
                    .into(),
            )
        }
        Reason::SlowHorizontalDesign => {
            let tr = f.evidence.tras.as_ref()?;
            let lin = tr.linear[H];
            let (rt, rt_paper) = f.pair(Table::Tras3, Quantity::RiseTime, Case::Step, H, Dilqr)?;
            let (st, st_paper) =
                f.pair(Table::Tras3, Quantity::SettlingTime5, Case::Step, H, Dilqr)?;
            let (ov, _) = f.pair(Table::Tras3, Quantity::Overshoot, Case::Step, H, Dilqr)?;
            let text = format!(
                "Table 2's Q read as diag(q,0,0,q) (the printed 3x3 leaves the integrator \
                 unweighted) puts the slowest closed-loop pole at {} /s: the linear design alone \
                 rises in {} s and settles in {} s with {} % overshoot, as ours does ({} s, {} \
                 s, {} %), so the paper's faster loop used weights it does not print",
                d.q("tras/linear/horizontal/slowest_pole", lin.slowest_pole, 2),
                d.q("tras/linear/horizontal/rise_time", lin.rise_time, 2),
                d.q("tras/linear/horizontal/settling_time", lin.settling_time, 2),
                d.q("tras/linear/horizontal/overshoot_pct", lin.overshoot_pct, 1),
                significant4(rt),
                significant4(st),
                significant4(ov)
            );
            (
                text,
                within(rt, lin.rise_time, 10.0)
                    && within(st, lin.settling_time, 10.0)
                    && lin.overshoot_pct < 0.5
                    && ov < 0.5
                    && rt_paper < 0.95 * lin.rise_time
                    && st_paper < 0.95 * lin.settling_time,
                "ours is within 10 % of the linear design's RT and ST, neither overshoots, and \
                 the paper's loop is faster than the design"
                    .into(),
            )
        }
        Reason::FastVerticalPlant => {
            let tr = f.evidence.tras.as_ref()?;
            let (ours, paper) = (ours?, paper?);
            let lin = tr.linear[V];
            let text = format!(
                "our nonlinear vertical plane rises faster than both the paper's and its own \
                 linear design ({} s): the design model (printed Eq. 12: A21 {:.2}, A33 {:.2}) differs \
                 from our plant's linearisation from Table 1 (A21 {}, A33 {}), and Eq. 9's \
                 thrust curve steepens away from 0",
                d.q("tras/linear/vertical/rise_time", lin.rise_time, 2),
                tr.printed_vertical.0,
                tr.printed_vertical.1,
                d.q("tras/plant/vertical/a21", tr.plant_vertical.0, 4),
                d.q("tras/plant/vertical/a33", tr.plant_vertical.1, 3),
            );
            (
                text,
                ours < 0.95 * paper && ours < 0.95 * lin.rise_time,
                "ours rises faster than the paper's and than the linear design".into(),
            )
        }
        Reason::NoVerticalOvershoot => {
            let tr = f.evidence.tras.as_ref()?;
            let lin = tr.linear[V];
            let (ov, ov_paper) = f.pair(Table::Tras3, Quantity::Overshoot, Case::Step, V, Dilqr)?;
            let (st, st_paper) =
                f.pair(Table::Tras3, Quantity::SettlingTime5, Case::Step, V, Dilqr)?;
            let text = format!(
                "not reproduced: our vertical step overshoots {} % and settles in {} s, and the \
                 linear design on Eq. 12 overshoots {} % and settles in {} s; the paper's {ov_paper} \
                 % overshoot and {st_paper} s settling come from something it does not describe",
                significant4(ov),
                significant4(st),
                d.q("tras/linear/vertical/overshoot_pct", lin.overshoot_pct, 2),
                d.q("tras/linear/vertical/settling_time", lin.settling_time, 2),
            );
            (
                text,
                ov < 0.25 * ov_paper && lin.overshoot_pct < 0.25 * ov_paper && st < st_paper,
                "ours and the linear design overshoot less than a quarter of the paper's".into(),
            )
        }
        Reason::SlowerHorizontalIae => {
            let (ours, paper) = (ours?, paper?);
            let (rt, rt_paper) = f.pair(Table::Tras3, Quantity::RiseTime, Case::Step, H, Dilqr)?;
            (
                format!(
                    "follows from the slower horizontal loop (Table 3: RT {} s against the \
                     paper's {rt_paper} s)",
                    significant4(rt)
                ),
                rt > 1.05 * rt_paper && ours > paper,
                "our horizontal step is slower and our IAE larger".into(),
            )
        }
        Reason::OvershootingVerticalIae => {
            let (ours, paper) = (ours?, paper?);
            let (ov, ov_paper) = f.pair(Table::Tras3, Quantity::Overshoot, Case::Step, V, Dilqr)?;
            let (st, st_paper) =
                f.pair(Table::Tras3, Quantity::SettlingTime5, Case::Step, V, Dilqr)?;
            (
                format!(
                    "the paper's vertical step overshoots {ov_paper} % and settles in {st_paper} \
                     s, ours overshoots {} % and settles in {} s (Table 3): less error area",
                    significant4(ov),
                    significant4(st)
                ),
                ours < paper && ov < ov_paper && st < st_paper,
                "ours overshoots less, settles sooner and has the smaller IAE".into(),
            )
        }
        Reason::DisturbanceShareIae => {
            let (ours, paper) = (ours?, paper?);
            let (step, step_paper) =
                f.pair(Table::Tras4, Quantity::Iae, Case::Step, axis, Dilqr)?;
            let added = ours - step;
            let added_paper = paper - step_paper;
            let text = format!(
                "the disturbance adds about what it adds in the paper ({} against {:+.2} rad s \
                 over Table 4); the rest is Table 4's difference ({} against {step_paper})",
                d.q(
                    format!("tras/disturbance_added_iae/{}", plane(axis)),
                    added,
                    2
                ),
                added_paper,
                significant4(step)
            );
            (
                text,
                within(added, added_paper, 20.0)
                    && (step - step_paper).signum() == (ours - paper).signum(),
                "the added IAE is within 20 % of the paper's and Table 4's difference has the \
                 same sign"
                    .into(),
            )
        }
        Reason::HoldInput => {
            let tr = f.evidence.tras.as_ref()?;
            let (ours, paper) = (ours?, paper?);
            let length = f.duration(Dilqr, row.case)?;
            let hold = tr.hold.get(axis)?.abs();
            let share = 100.0 * hold * length / ours;
            let (rotor, what, source) = if axis == H {
                (
                    "tail",
                    "the azimuth against the main rotor's reaction torque",
                    "coupling",
                )
            } else {
                ("main", "the beam at 0.3 rad", "gravity G")
            };
            let text = format!(
                "IAC over {length} s is mostly the steady {rotor}-rotor input that holds {what}: \
                 ours {} ({} % of our IAC; the INTECO-family {source}, which the paper does not \
                 print), the paper's about {:.3} ({paper} / {length} s)",
                d.q(format!("tras/hold_input/{}", plane(axis)), hold, 3),
                d.q(format!("tras/hold_share_pct/{}", plane(axis)), share, 0),
                paper / length,
            );
            (
                text,
                share >= 85.0 && (hold * length - paper).signum() == (ours - paper).signum(),
                "the hold input makes at least 85 % of our IAC and explains the sign of the \
                 difference"
                    .into(),
            )
        }
        Reason::HoldInputDisturbed => {
            let tr = f.evidence.tras.as_ref()?;
            let (ours, paper) = (ours?, paper?);
            let (before, after) = tr.hold_vertical_disturbed;
            let (_, step_paper) = f.pair(Table::Tras4, Quantity::Iac, Case::Step, V, Dilqr)?;
            let length = f.duration(Dilqr, Case::Step)?;
            let text = format!(
                "as in Table 4, ours holds the beam with less main-rotor input ({} before \
                 {TRAS_DISTURBANCE_AT} s, {} at the end, at a true angle of 0.1 rad) than the \
                 paper's (about {:.2} in Table 4); our swings between the limits after \
                 {TRAS_DISTURBANCE_AT} s (Fig. 11) add part of it back",
                d.q("tras/hold_input/vertical/before_disturbance", before, 3),
                d.q("tras/hold_input/vertical/end_disturbed", after, 3),
                step_paper / length
            );
            (
                text,
                after < before && before < step_paper / length && ours < paper,
                "the hold input drops after the disturbance and stays below the paper's".into(),
            )
        }
        Reason::JumpTv => {
            let tr = f.evidence.tras.as_ref()?;
            let (ours, paper) = (ours?, paper?);
            let case = match row.case {
                Case::Step => 0,
                Case::Square => 1,
                _ => return None,
            };
            let share = 100.0 * tr.tv_near_jumps.get(case)?.get(axis)?;
            let text = format!(
                "{} % of our TV falls in the {TV_WINDOW} s after a reference jump of either plane \
                 (Fig. 7/9; the planes are coupled), where our DILQRC's input swings harder than \
                 the paper's; cause not isolated (observer transient on a plant unlike its \
                 design model)",
                d.q(
                    format!("tras/tv_near_jumps_pct/{}/{}", row.case.id(), plane(axis)),
                    share,
                    0
                ),
            );
            (
                text,
                share >= 80.0 && ours > paper,
                "at least 80 % of our TV follows the jumps and ours is the larger".into(),
            )
        }
        Reason::DisturbanceTv => {
            let tr = f.evidence.tras.as_ref()?;
            let (ours, paper) = (ours?, paper?);
            let (step, step_paper) = f.pair(Table::Tras4, Quantity::Tv, Case::Step, axis, Dilqr)?;
            let saturated = *tr.time_at_limits.get(axis)?;
            let added = ours - step;
            let text = format!(
                "the 0.2 rad jump of the measured angle drives our DILQRC's {} input to its ±1 \
                 limits for {} s after {TRAS_DISTURBANCE_AT} s (Fig. 11): TV {} over Table 4 \
                 against the paper's {:+.1}; the paper does not say how it injected the \
                 disturbance",
                plane(axis),
                d.q(
                    format!("tras/time_at_limits_s/{}", plane(axis)),
                    saturated,
                    2
                ),
                d.q(
                    format!("tras/disturbance_added_tv/{}", plane(axis)),
                    added,
                    1
                ),
                paper - step_paper
            );
            (
                text,
                saturated > 0.5 && added > 1.5 * (paper - step_paper),
                "our input saturates for over 0.5 s and the added TV is over 1.5x the paper's"
                    .into(),
            )
        }
        Reason::SquareLength => {
            let tr = f.evidence.tras.as_ref()?;
            let length = f.duration(Dilqr, Case::Square)?;
            let which = match row.quantity {
                Quantity::Iae => 0,
                Quantity::Iac => 1,
                _ => return None,
            };
            let band = |(a, b): (Option<f64>, Option<f64>)| {
                (a.unwrap_or(f64::INFINITY), b.unwrap_or(f64::INFINITY))
            };
            let bands: Vec<(f64, f64)> = tr
                .square_reach
                .iter()
                .flatten()
                .copied()
                .map(band)
                .collect();
            let latest_entry = bands.iter().map(|b| b.0).fold(f64::NEG_INFINITY, f64::max);
            let earliest_exit = bands.iter().map(|b| b.1).fold(f64::INFINITY, f64::min);
            let (enter, leave) = band(*tr.square_reach.get(axis)?.get(which)?);
            let key = format!("tras/square_reach_s/{}/{}", plane(axis), row.quantity.id());
            let mut shown = |key: String, v: f64| {
                if v.is_finite() {
                    format!("{} s", d.q(key, v, 0))
                } else {
                    format!("beyond {LONG_SQUARE} s")
                }
            };
            let text = format!(
                "the paper gives no run length for the square waves (ours: {length} s) and no \
                 single length fits: in a longer run of ours, our {} is within {OFF_PCT} % of the \
                 paper's from {} to {}, and of the four DILQRC IAE/IAC cells one leaves its band \
                 at {} while another enters its band only at {}",
                row.quantity.label(),
                shown(format!("{key}/enter"), enter),
                shown(format!("{key}/leave"), leave),
                shown("tras/square_reach_s/earliest_leave".into(), earliest_exit),
                shown("tras/square_reach_s/latest_enter".into(), latest_entry),
            );
            (
                text,
                latest_entry > earliest_exit && enter > length,
                "the ±5 % bands of the four cells share no run length, and this cell is outside \
                 its band at our length"
                    .into(),
            )
        }
    })
}

fn case_index(case: Case) -> Option<usize> {
    match case {
        Case::Case1 => Some(0),
        Case::Case2 => Some(1),
        Case::Case3 => Some(2),
        _ => None,
    }
}

/// "rounding K moves the slowest pole … /s, the 20 s residue by … %".
fn pole_shift(t: &TaskinEvidence, d: &mut Draft) -> String {
    let residue =
        100.0 * (((t.slowest_pole_printed - t.slowest_pole_unrounded) * 20.0).exp() - 1.0);
    format!(
        "Rounding K moves the slowest closed-loop pole from {} to {} /s, and the 20 s residue \
         ∝ e^(λ·20 s) by {} %.",
        d.q("taskin/slowest_pole/unrounded", t.slowest_pole_unrounded, 4),
        d.q("taskin/slowest_pole/printed", t.slowest_pole_printed, 4),
        d.q("taskin/residue_change_pct", residue, 1),
    )
}
