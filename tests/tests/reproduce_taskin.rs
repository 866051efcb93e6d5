//! Taskin 2014 reproduction, pinned to the paper (issue 5):
//!
//! - FF+LQR+PID: every Table 4 rise time (step to 90 %), overshoot and 5 % settling time within
//!   3 % of the paper;
//! - fuzzy: rise and settling times within 5 %, overshoot 0 ± 0.5 % (the paper prints "–": "there
//!   are no overshoots occurred in the proposed controller's results");
//! - every cell off by more than 5 % carries a reason whose claim holds, every figure a reason
//!   quotes is pinned within 1 %, and every excused cell is pinned against regression;
//! - the disturbance claim of Fig. 9/10, with our documented disturbance.
//!
//! The paper's values are written out here a second time, independently of the data table in
//! `host-sim/src/reproduce/paper.rs`, and the two are checked against each other.

mod common;

use std::sync::OnceLock;

use twinrotor_sim::controllers::ControllerKind::{self, Fuzzy, Lqr};
use twinrotor_sim::reproduce::disturbance::{LOAD_FROM, Measure, Reading, load_torque};
use twinrotor_sim::reproduce::paper::{Case, Paper, Printed, Quantity, Reason};
use twinrotor_sim::reproduce::reasons::{Facts, explain};
use twinrotor_sim::reproduce::tables::Row;
use twinrotor_sim::reproduce::{Counts, Reproduction, reproduce};

fn taskin() -> &'static Reproduction {
    static REP: OnceLock<Reproduction> = OnceLock::new();
    REP.get_or_init(|| reproduce(&[Paper::Taskin]).expect("the Taskin reproduction runs"))
}

const PITCH: &str = "pitch";
const YAW: &str = "yaw";

/// Taskin 2014 Table 4, the step characteristics of the axes that have a step:
/// (quantity, case, axis, controller, printed value; overshoot "–" as 0).
const TABLE4_STEPS: [(Quantity, Case, &str, ControllerKind, f64); 24] = {
    use Case::{Case1, Case2, Case3};
    use Quantity::{Overshoot as Ov, SettlingTime5 as St, TimeTo90 as Rt};
    [
        (Rt, Case1, PITCH, Fuzzy, 1.222),
        (Rt, Case1, PITCH, Lqr, 1.282),
        (Rt, Case2, PITCH, Fuzzy, 1.226),
        (Rt, Case2, PITCH, Lqr, 1.289),
        (Rt, Case1, YAW, Fuzzy, 1.188),
        (Rt, Case1, YAW, Lqr, 0.978),
        (Rt, Case3, YAW, Fuzzy, 1.193),
        (Rt, Case3, YAW, Lqr, 0.953),
        (Ov, Case1, PITCH, Fuzzy, 0.0),
        (Ov, Case1, PITCH, Lqr, 28.51),
        (Ov, Case2, PITCH, Fuzzy, 0.0),
        (Ov, Case2, PITCH, Lqr, 28.85),
        (Ov, Case1, YAW, Fuzzy, 0.0),
        (Ov, Case1, YAW, Lqr, 20.20),
        (Ov, Case3, YAW, Fuzzy, 0.0),
        (Ov, Case3, YAW, Lqr, 27.88),
        (St, Case1, PITCH, Fuzzy, 1.596),
        (St, Case1, PITCH, Lqr, 8.410),
        (St, Case2, PITCH, Fuzzy, 1.600),
        (St, Case2, PITCH, Lqr, 8.454),
        (St, Case1, YAW, Fuzzy, 1.529),
        (St, Case1, YAW, Lqr, 7.069),
        (St, Case3, YAW, Fuzzy, 1.531),
        (St, Case3, YAW, Lqr, 6.816),
    ]
};

fn row(q: Quantity, case: Case, axis: &str, c: ControllerKind) -> &'static Row {
    taskin()
        .rows
        .iter()
        .find(|r| r.quantity == q && r.case == case && r.axis == axis && r.controller == c)
        .unwrap_or_else(|| panic!("no row {q:?} {case:?} {axis} {c:?}"))
}

fn ours(r: &Row) -> f64 {
    r.ours
        .unwrap_or_else(|| panic!("no value of ours for {r:?}"))
}

#[test]
fn ff_lqr_pid_step_characteristics_within_3_percent() {
    let mut report = Vec::new();
    for (q, case, axis, c, paper) in TABLE4_STEPS.into_iter().filter(|e| e.3 == Lqr) {
        let ours = ours(row(q, case, axis, c));
        let rel = (ours - paper).abs() / paper;
        report.push(format!(
            "{q:?} {case:?} {axis}: paper {paper}, ours {ours:.4}"
        ));
        assert!(
            rel <= 0.03,
            "FF+LQR+PID {q:?} {case:?} {axis}: paper {paper}, ours {ours}"
        );
    }
    println!("{}", report.join("\n"));
}

#[test]
fn fuzzy_step_characteristics_within_5_percent_without_overshoot() {
    for (q, case, axis, c, paper) in TABLE4_STEPS.into_iter().filter(|e| e.3 == Fuzzy) {
        let ours = ours(row(q, case, axis, c));
        if q == Quantity::Overshoot {
            assert!(
                (0.0..=0.5).contains(&ours),
                "fuzzy overshoot {case:?} {axis}: {ours} %"
            );
        } else {
            let rel = (ours - paper).abs() / paper;
            assert!(
                rel <= 0.05,
                "fuzzy {q:?} {case:?} {axis}: paper {paper}, ours {ours}"
            );
        }
    }
}

#[test]
fn the_data_table_holds_the_papers_numbers() {
    for (q, case, axis, c, paper) in TABLE4_STEPS {
        let r = row(q, case, axis, c);
        let printed = r.paper_value().expect("a stepped axis has a printed value");
        assert_eq!(printed, paper, "{q:?} {case:?} {axis} {c:?}");
        if q == Quantity::Overshoot && c == Fuzzy {
            assert_eq!(r.printed, Printed::DashMeaningZero);
        }
    }
    // Axes without a step: the paper prints "–" and we compute no step characteristic.
    for r in taskin().rows.iter().filter(|r| {
        matches!(
            r.quantity,
            Quantity::TimeTo90 | Quantity::Overshoot | Quantity::SettlingTime5
        ) && ((r.case == Case::Case2 && r.axis == YAW)
            || (r.case == Case::Case3 && r.axis == PITCH))
    }) {
        assert_eq!((r.printed, r.ours), (Printed::Dash, None), "{r:?}");
    }
    // A few cells of the other rows, transcribed again from the paper.
    for (q, case, axis, c, paper) in [
        (
            Quantity::SteadyStateError,
            Case::Case1,
            PITCH,
            Fuzzy,
            0.3730,
        ),
        (
            Quantity::SteadyStateError,
            Case::Case3,
            PITCH,
            Fuzzy,
            0.6840,
        ),
        (Quantity::SteadyStateError, Case::Case2, YAW, Lqr, 0.0022),
        (Quantity::Mse, Case::Case1, PITCH, Lqr, 0.0287),
        (Quantity::Mse, Case::Case2, YAW, Fuzzy, 0.000002),
        (Quantity::Mse, Case::Case3, YAW, Lqr, 0.0272),
    ] {
        assert_eq!(row(q, case, axis, c).paper_value(), Some(paper));
    }
    assert_eq!(taskin().rows.len(), 60, "every cell of Table 4");
}

#[test]
fn every_cell_off_by_more_than_5_percent_has_a_reason_that_holds() {
    common::check_reasons(taskin());
    // 60 cells, 12 of them "–" on both sides (axes without a step).
    assert_eq!(
        taskin().counts(),
        Counts {
            compared: 48,
            within: 40,
            explained: 8,
            unexplained: 0
        }
    );
}

/// The figures the Taskin reasons quote, each computed by the reproduction (the unrounded
/// (a.13) design's runs and poles, the fuzzy yaw's lag). Snapshots of our own output except
/// where noted: the unrounded-gain steady-state errors are also the paper's printed values
/// (0.0456, 0.0448, 0.0035, 0.0022) to within 3.2 %, which is the reason's claim.
const QUOTED: &[(&str, f64)] = &[
    ("taskin/unrounded_sse/case1/pitch", 0.0456),
    ("taskin/slowest_pole/unrounded", -0.5514),
    ("taskin/slowest_pole/printed", -0.5545),
    ("taskin/residue_change_pct", -6.014),
    ("taskin/unrounded_sse/case2/pitch", 0.04482),
    ("taskin/unrounded_sse/case1/yaw", 0.003525),
    ("taskin/unrounded_sse/case2/yaw", 0.002129),
    ("taskin/residue_pole_sensitivity_pct", 0.4399),
    ("taskin/unrounded_sse/case3/yaw", 0.0009815),
    ("taskin/fuzzy_yaw_lag_s", 0.02741),
    ("taskin/fuzzy_yaw_lag_mse_pct", 9.076),
];

#[test]
fn every_figure_a_reason_quotes_is_pinned_within_1_percent() {
    common::check_quoted(taskin(), QUOTED);
}

/// Prints the quoted figures in [`QUOTED`]'s format (run with `--ignored --nocapture`).
#[test]
#[ignore = "prints the quoted figures for regeneration"]
fn print_quoted() {
    common::print_quoted(taskin());
}

/// The excused cells (off by more than 5 %), ours: a snapshot of our own output, the only
/// regression guard for these values (the paper's differ, for the reason recorded). Within
/// [`EXCUSED_REL`].
const EXCUSED: &[(Quantity, Case, &str, ControllerKind, f64)] = &[
    (Quantity::SteadyStateError, Case::Case1, PITCH, Lqr, 0.04816),
    (Quantity::SteadyStateError, Case::Case2, PITCH, Lqr, 0.04742),
    (
        Quantity::SteadyStateError,
        Case::Case3,
        PITCH,
        Lqr,
        0.0001065,
    ),
    (Quantity::SteadyStateError, Case::Case1, YAW, Lqr, 0.003881),
    (Quantity::SteadyStateError, Case::Case2, YAW, Lqr, 0.002531),
    (Quantity::SteadyStateError, Case::Case3, YAW, Lqr, 0.001021),
    (Quantity::Mse, Case::Case3, PITCH, Fuzzy, 0.00004577),
    (Quantity::Mse, Case::Case3, YAW, Fuzzy, 0.01608),
];

/// Relative tolerance of [`EXCUSED`] (the values are printed with 4 significant digits).
const EXCUSED_REL: f64 = 0.002;

#[test]
fn every_excused_cell_is_pinned() {
    let off: Vec<&Row> = taskin().off().collect();
    assert_eq!(off.len(), EXCUSED.len(), "{off:#?}");
    for r in off {
        let &(.., want) = EXCUSED
            .iter()
            .find(|e| (e.0, e.1, e.2, e.3) == (r.quantity, r.case, r.axis, r.controller))
            .unwrap_or_else(|| panic!("excused cell not pinned: {r:?}"));
        let got = ours(r);
        assert!(
            (got - want).abs() <= EXCUSED_REL * want.abs(),
            "{:?} {:?} {}: pinned {want}, now {got}",
            r.quantity,
            r.case,
            r.axis
        );
    }
}

#[test]
fn a_reason_whose_claim_turns_false_is_stale() {
    let rep = taskin();
    let r = row(Quantity::SteadyStateError, Case::Case1, PITCH, Lqr);
    assert_eq!(r.reason, Some(Reason::UnroundedGain));
    assert!(r.explanation.as_ref().is_some_and(|e| e.holds));
    // If the unrounded gain gave what the printed one gives, the reason would not hold.
    let mut evidence = rep.evidence.clone();
    let t = evidence.taskin.as_mut().expect("Taskin evidence");
    t.unrounded_sse[0][0] = r.ours;
    let facts = Facts {
        rows: &rep.rows,
        evidence: &evidence,
        runs: &rep.runs,
    };
    let e = explain(Reason::UnroundedGain, r, &facts);
    assert!(!e.holds, "{}", e.text);
    // A reason on a cell that comes within 5 % is stale too.
    let mut close = r.clone();
    close.ours = r.paper_value();
    assert!(!close.is_off() && close.reason_is_stale());
    // And a cell off with no reason is unexplained.
    let mut bare = r.clone();
    bare.reason = None;
    bare.explanation = None;
    assert!(bare.is_off() && bare.explanation.is_none());
}

#[test]
fn fuzzy_holds_its_tracking_under_the_input_pulses_while_the_lqr_degrades() {
    let d = taskin().disturbance.as_ref().expect("the disturbance runs");
    let r = Reading::InputPulses;
    for axis in 0..2 {
        let change = |c| {
            d.get(r, Measure::Iae, axis, c)
                .and_then(|r| r.change_pct())
                .expect("IAE of both runs")
        };
        let deviation = |c| {
            d.get(r, Measure::Deviation, axis, c)
                .expect("deviation")
                .with
        };
        // The disturbance is not negligible: it moves the FF+LQR+PID by more than 0.05 rad...
        assert!(deviation(Lqr) > 0.05, "axis {axis}: {}", deviation(Lqr));
        assert!(change(Lqr) >= 10.0, "LQR IAE change {}", change(Lqr));
        // ...while the fuzzy controller's response moves by a few mrad at most.
        assert!(deviation(Fuzzy) < 0.01, "axis {axis}: {}", deviation(Fuzzy));
        assert!(
            change(Fuzzy).abs() <= 5.0,
            "fuzzy IAE change {}",
            change(Fuzzy)
        );
    }
    assert!(d.claim_holds(r) && d.fuzzy_rejects_better(r));
}

/// The second, independent reading of the paper's disturbance: a load torque on the beam after
/// the amplifiers. The fuzzy controller still rejects it better (a sixth of the deviation), but
/// the FF+LQR+PID's IAE grows by under 10 %, so the paper's claim as stated holds only under
/// the first reading; the verdict reports both.
#[test]
fn under_a_load_torque_the_fuzzy_rejects_better_but_the_lqr_barely_degrades() {
    let d = taskin().disturbance.as_ref().expect("the disturbance runs");
    let r = Reading::LoadTorque;
    for axis in 0..2 {
        let change = |c| {
            d.get(r, Measure::Iae, axis, c)
                .and_then(|r| r.change_pct())
                .expect("IAE of both runs")
        };
        let deviation = |c| {
            d.get(r, Measure::Deviation, axis, c)
                .expect("deviation")
                .with
        };
        assert!(
            deviation(Fuzzy) < 0.25 * deviation(Lqr),
            "axis {axis}: {} vs {}",
            deviation(Fuzzy),
            deviation(Lqr)
        );
        assert!(deviation(Lqr) > 0.05, "axis {axis}: {}", deviation(Lqr));
        assert!((0.0..5.0).contains(&change(Fuzzy)), "{}", change(Fuzzy));
        assert!((5.0..10.0).contains(&change(Lqr)), "{}", change(Lqr));
    }
    assert!(d.fuzzy_rejects_better(r) && !d.claim_holds(r));
    // The load enters where it should. Before it, the loaded run is the plain one; 10 s after
    // it starts, on the constant -1 rad reference, the FF+LQR+PID's integrators have nearly
    // taken it over and the beam is almost at rest, so Eq. 1-2's torques balance with the load
    // in: K_pp u_p + K_py u_y - m g l cos θ + τ_p - B_p θ̇ = J θ̈ ≈ 0, and likewise on yaw.
    let p = twinrotor_rig::papers::taskin_plant();
    let tau = load_torque();
    let loaded = &d.load_runs[1];
    let plain = &taskin()
        .runs
        .get(Lqr, Case::Case1)
        .expect("case 1")
        .trajectory;
    let start = loaded
        .t
        .iter()
        .position(|&t| t >= LOAD_FROM)
        .expect("the load starts");
    assert_eq!(loaded.angle[0][..=start], plain.angle[0][..=start]);
    let k = start + 9_999; // t = 39.999 s
    let (u, theta, rate) = (
        [loaded.command[0][k], loaded.command[1][k]],
        loaded.angle[0][k],
        [loaded.rate[0][k], loaded.rate[1][k]],
    );
    let pitch =
        p.k_pp * u[0] + p.k_py * u[1] - p.m * p.g * p.l_cm * theta.cos() + tau[0] - p.b_p * rate[0];
    let yaw = p.k_yp * u[0] + p.k_yy * u[1] + tau[1] - p.b_y * rate[1];
    assert!(
        pitch.abs() < 0.01 * tau[0].abs(),
        "pitch torque left {pitch} N·m"
    );
    assert!(yaw.abs() < 0.01 * tau[1].abs(), "yaw torque left {yaw} N·m");
    // Without the load term the balance would be off by the whole load.
    assert!((pitch - tau[0]).abs() > 0.99 * tau[0].abs());
}

#[test]
fn json_marks_cells_without_a_value_as_null() {
    let value: serde_json::Value =
        serde_json::from_str(&taskin().json().to_string()).expect("valid JSON");
    let rows = value.as_array().expect("one array");
    assert_eq!(rows.len(), 60);
    let find = |q: &str, case: &str, axis: &str, c: &str| {
        rows.iter()
            .find(|r| {
                r["quantity"] == q && r["case"] == case && r["axis"] == axis && r["controller"] == c
            })
            .unwrap_or_else(|| panic!("{q} {case} {axis} {c}"))
    };
    // The metric names of `twinrotor-sim run --json`.
    let dash = find("time_to_90", "case2", "yaw", "lqr");
    assert!(dash["paper_value"].is_null() && dash["ours"].is_null());
    assert!(dash["difference"].is_null() && dash["off"] == false && dash["reason"].is_null());
    let excused = find("steady_state_error_pct", "case1", "pitch", "lqr");
    assert_eq!(excused["off"], true);
    assert_eq!(excused["difference_unit"], "pct");
    assert_eq!(excused["reason_kind"], "printed_precision");
    let d = excused["difference"].as_f64().expect("a difference");
    let (ours, paper) = (excused["ours"].as_f64().unwrap(), 0.0456);
    assert!((d - 100.0 * (ours - paper) / paper).abs() < 1e-9, "{d}");
    assert!(
        excused["reason"]
            .as_str()
            .is_some_and(|t| t.contains("unrounded"))
    );
    let fuzzy_ov = find("overshoot_pct", "case1", "pitch", "fuzzy");
    assert_eq!(fuzzy_ov["paper_value"], 0.0);
    assert_eq!(fuzzy_ov["difference_unit"], "absolute");
    assert_eq!(
        find("settling_time_5", "case1", "pitch", "lqr")["paper_value"],
        8.41
    );
    assert!(
        rows.iter()
            .all(|r| r["paper"] == "taskin" && r["table"] == 4)
    );
}

#[test]
fn the_disturbance_scenario_is_case_1_plus_the_documented_pulses() {
    use twinrotor_sim::scenario::{find, taskin_disturbance};
    let d = taskin_disturbance();
    // ±3 V, 2 s wide, every 10 s from 5 s, alternating in sign, 8 pulses.
    for (t, volts) in [
        (4.99, 0.0),
        (5.0, 3.0),
        (6.99, 3.0),
        (7.0, 0.0),
        (16.0, -3.0),
        (26.0, 3.0),
        (46.0, 3.0),
        (76.5, -3.0),
        (77.5, 0.0),
        (80.0, 0.0),
    ] {
        assert_eq!(d.value(t), volts, "t = {t}");
    }
    let plain = find("taskin-case1").expect("case 1");
    let disturbed = find("taskin-case1-disturbance").expect("case 1 + disturbance");
    assert_eq!(disturbed.input_disturbance, [d.clone(), d]);
    assert_eq!(
        (disturbed.reference, disturbed.windows, disturbed.duration),
        (plain.reference, plain.windows, plain.duration)
    );
}

/// The chatter the reproduction's README documents (the paper's fuzzy design, kept as the
/// default): a snapshot of our own output, within 1 %.
#[test]
fn the_fuzzy_command_chatters_as_the_readme_says() {
    let t = taskin().evidence.taskin.as_ref().expect("Taskin evidence");
    let [p, y] = t.chatter;
    let close = |got: f64, want: f64| (got - want).abs() <= 0.01 * want.abs();
    assert!(close(p.min, 2.539) && close(p.max, 9.957), "pitch {p:?}");
    assert!(close(y.min, -3.076) && close(y.max, -0.5222), "yaw {y:?}");
    assert!(close(p.tv_first_20s, 176_640.0) && close(y.tv_first_20s, 55_240.0));
    // Every period reverses the previous change: a 2-period oscillation, i.e. every 1 ms.
    assert!(p.reversals_pct > 99.0 && y.reversals_pct > 99.0);
    // It is the number `run --json` reports, and a thousand times the FF+LQR+PID's.
    let run = |c| &taskin().runs.get(c, Case::Case1).expect("case 1").report;
    assert_eq!(p.tv_first_20s, run(Fuzzy).axes[0].tv);
    assert!(p.tv_first_20s > 1000.0 * run(Lqr).axes[0].tv);
    // The plant filters it to micro-radians.
    assert!(p.angle_ripple < 1e-5 && y.angle_ripple < 1e-5);
}
