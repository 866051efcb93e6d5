//! Taskin 2014 reproduction, pinned to the paper (issue 5):
//!
//! - FF+LQR+PID: every Table 4 rise time (step to 90 %), overshoot and 5 % settling time within
//!   3 % of the paper;
//! - fuzzy: rise and settling times within 5 %, overshoot 0 ± 0.5 % (the paper prints "–": "there
//!   are no overshoots occurred in the proposed controller's results");
//! - every cell off by more than 5 % carries a reason that still holds;
//! - the disturbance claim of Fig. 9/10, with our documented disturbance.
//!
//! The paper's values are written out here a second time, independently of the data table in
//! `host-sim/src/reproduce/paper.rs`, and the two are checked against each other.

use std::sync::OnceLock;

use twinrotor_sim::controllers::ControllerKind::{self, Fuzzy, Lqr};
use twinrotor_sim::reproduce::disturbance::Measure;
use twinrotor_sim::reproduce::paper::{Case, Paper, Printed, Quantity};
use twinrotor_sim::reproduce::tables::Row;
use twinrotor_sim::reproduce::{Reproduction, reproduce};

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
    let rep = taskin();
    let unexplained: Vec<_> = rep.unexplained();
    assert!(unexplained.is_empty(), "no reason: {unexplained:#?}");
    let stale = rep.stale_reasons();
    assert!(stale.is_empty(), "reason no longer holds: {stale:#?}");
}

#[test]
fn fuzzy_holds_its_tracking_under_the_disturbance_while_the_lqr_degrades() {
    let d = taskin().disturbance.as_ref().expect("the disturbance runs");
    for axis in 0..2 {
        let change = |c| {
            d.get(Measure::Iae, axis, c)
                .and_then(|r| r.change_pct())
                .expect("IAE of both runs")
        };
        let deviation = |c| d.get(Measure::Deviation, axis, c).expect("deviation").with;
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
    assert!(d.fuzzy_nearly_unchanged() && d.lqr_degrades());
    assert!(d.verdict().contains("claim holds"));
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
    let dash = find("rise_time_0_90", "case2", "yaw", "lqr");
    assert!(dash["paper_value"].is_null() && dash["ours"].is_null());
    let fuzzy_ov = find("overshoot_pct", "case1", "pitch", "fuzzy");
    assert_eq!(fuzzy_ov["paper_value"], 0.0);
    assert_eq!(
        find("settling_time_5pct", "case1", "pitch", "lqr")["paper_value"],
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
