//! TRAS reproduction (Al-Haddad & Wahid, Tables 3–6). Only partly reproducible
//! (docs/tras.md §Deviations),
//! so it is not pinned to the paper; instead:
//!
//! - **snapshot**: every cell of ours is compared with the snapshot below, within
//!   [`SNAPSHOT_REL`] relative or [`SNAPSHOT_ABS`] absolute (whichever is larger), so that a
//!   change of the model or the controllers that moves a number shows up here. This is a
//!   regression guard, not a correctness check: after a deliberate change, regenerate it with
//!   `cargo test -p twinrotor-tests --test reproduce_tras -- --ignored --nocapture print_snapshot`
//!   and paste the output over the table(s);
//! - every cell off by more than 5 % from the paper has a reason whose claim holds, and every
//!   figure a reason quotes is pinned within 1 % ([`QUOTED`]);
//! - independent checks of the steady inputs quoted in those reasons, from the plant equations
//!   of docs/tras.md §Model solved here by bisection.

mod common;

use std::sync::OnceLock;

use twinrotor_sim::controllers::ControllerKind;
use twinrotor_sim::reproduce::paper::{Case, Paper, Quantity, Reason};
use twinrotor_sim::reproduce::reasons::{Facts, explain};
use twinrotor_sim::reproduce::tables::Row;
use twinrotor_sim::reproduce::{Counts, Reproduction, reproduce};

fn tras() -> &'static Reproduction {
    static REP: OnceLock<Reproduction> = OnceLock::new();
    REP.get_or_init(|| reproduce(&[Paper::Tras]).expect("the TRAS reproduction runs"))
}

/// Relative tolerance of the snapshot.
const SNAPSHOT_REL: f64 = 0.005;
/// Absolute tolerance of the snapshot (for values near 0, e.g. an overshoot of 0 %).
const SNAPSHOT_ABS: f64 = 1e-3;

/// One snapshot cell: (table, quantity id, axis, ours).
type Snap = (u32, &'static str, &'static str, f64);

// ---------------------------------------------------------------------------------------------
// CCPIDC SNAPSHOT: our own cross-coupled PID with its default gains
// (`twinrotor_core::pid::twinrotor_rig::papers::inteco_ccpid()`, PSO-tuned). Whenever those gains change,
// regenerate this table with the `print_snapshot` test (see the module docs).
// ---------------------------------------------------------------------------------------------
const CCPIDC_SNAPSHOT: &[Snap] = &[
    (3, "rise_time", "horizontal", 0.44525478722413037),
    (3, "settling_time_5", "horizontal", 5.415353251353184),
    (3, "overshoot_pct", "horizontal", 23.302313293360456),
    (3, "rise_time", "vertical", 1.8304978422140137),
    (3, "settling_time_5", "vertical", 7.337961013070812),
    (3, "overshoot_pct", "vertical", 22.02270083218916),
    (4, "iae", "horizontal", 0.8522676843839568),
    (4, "iac", "horizontal", 8.955935985632252),
    (4, "tv", "horizontal", 5.605801925063133),
    (4, "iae", "vertical", 0.8492207849305666),
    (4, "iac", "vertical", 15.730721637606635),
    (4, "tv", "vertical", 2.4196352660655975),
    (5, "iae", "horizontal", 6.049343936901521),
    (5, "iac", "horizontal", 14.684411560269096),
    (5, "tv", "horizontal", 30.207569770514965),
    (5, "iae", "vertical", 4.8881485421472854),
    (5, "iac", "vertical", 18.888964056251588),
    (5, "tv", "vertical", 15.451583556830883),
    (6, "iae", "horizontal", 1.0416950008797081),
    (6, "iac", "horizontal", 8.438454573862256),
    (6, "tv", "horizontal", 9.288692712783813),
    (6, "iae", "vertical", 1.1875609377211378),
    (6, "iac", "vertical", 14.644803597107545),
    (6, "tv", "vertical", 7.569496154785156),
];

// DILQRC snapshot: the paper's design (printed Eq. 11/12, Table 2 read as diag(q, 0, 0, q)).
const DILQRC_SNAPSHOT: &[Snap] = &[
    (3, "rise_time", "horizontal", 2.2448220677509494),
    (3, "settling_time_5", "horizontal", 3.330741721883172),
    (3, "overshoot_pct", "horizontal", 0.0),
    (3, "rise_time", "vertical", 1.1635882198639056),
    (3, "settling_time_5", "vertical", 2.2364772101509467),
    (3, "overshoot_pct", "vertical", 0.4715352478953605),
    (4, "iae", "horizontal", 1.0916433862333366),
    (4, "iac", "horizontal", 8.217664570212353),
    (4, "tv", "horizontal", 4.600722789764404),
    (4, "iae", "vertical", 0.45087931605234216),
    (4, "iac", "vertical", 15.791093116403236),
    (4, "tv", "vertical", 2.5902833938598633),
    (5, "iae", "horizontal", 8.323252018845928),
    (5, "iac", "horizontal", 13.824485931098558),
    (5, "tv", "horizontal", 71.82931447029114),
    (5, "iae", "vertical", 3.1188681964700065),
    (5, "iac", "vertical", 21.296282659172782),
    (5, "tv", "vertical", 33.68770503997803),
    (6, "iae", "horizontal", 1.3221283504127945),
    (6, "iac", "horizontal", 8.960624470114668),
    (6, "tv", "horizontal", 29.88049840927124),
    (6, "iae", "vertical", 0.7615530045020561),
    (6, "iac", "vertical", 16.340006957650505),
    (6, "tv", "vertical", 16.376492500305176),
];

fn snapshot_of(controller: ControllerKind) -> &'static [Snap] {
    match controller {
        ControllerKind::Ccpid => CCPIDC_SNAPSHOT,
        _ => DILQRC_SNAPSHOT,
    }
}

fn rows_of(controller: ControllerKind) -> impl Iterator<Item = &'static Row> {
    tras()
        .rows
        .iter()
        .filter(move |r| r.controller == controller)
}

#[test]
fn every_cell_matches_the_snapshot() {
    let mut failures = Vec::new();
    for controller in [ControllerKind::Ccpid, ControllerKind::Dilqr] {
        let snapshot = snapshot_of(controller);
        assert_eq!(
            snapshot.len(),
            rows_of(controller).count(),
            "{controller:?}"
        );
        for r in rows_of(controller) {
            let ours = r.ours.expect("every TRAS cell has a value of ours");
            let Some(&(_, _, _, want)) = snapshot.iter().find(|(t, q, a, _)| {
                *t == r.table.number() && *q == r.quantity.id() && *a == r.axis
            }) else {
                failures.push(format!("{controller:?} {r:?}: not in the snapshot"));
                continue;
            };
            let tol = (SNAPSHOT_REL * want.abs()).max(SNAPSHOT_ABS);
            if (ours - want).abs() > tol {
                failures.push(format!(
                    "{controller:?} table {} {} {}: snapshot {want}, now {ours}",
                    r.table.number(),
                    r.quantity.id(),
                    r.axis
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Prints the current values in the snapshot's format (run with `--ignored --nocapture`).
#[test]
#[ignore = "prints the snapshot tables for regeneration"]
fn print_snapshot() {
    for (name, controller) in [
        ("CCPIDC_SNAPSHOT", ControllerKind::Ccpid),
        ("DILQRC_SNAPSHOT", ControllerKind::Dilqr),
    ] {
        println!("const {name}: &[Snap] = &[");
        for r in rows_of(controller) {
            println!(
                "    ({}, {:?}, {:?}, {:?}),",
                r.table.number(),
                r.quantity.id(),
                r.axis,
                r.ours.unwrap_or(f64::NAN)
            );
        }
        println!("];");
    }
}

#[test]
fn every_cell_off_by_more_than_5_percent_has_a_reason_that_holds() {
    let rep = tras();
    assert_eq!(rep.rows.len(), 48, "Tables 3-6: 4 × 12 cells");
    common::check_reasons(rep);
    assert_eq!(
        rep.counts(),
        Counts {
            compared: 48,
            within: 4,
            explained: 44,
            unexplained: 0
        }
    );
}

/// The figures the TRAS reasons quote, each computed by the reproduction: the DILQRC's linear
/// design (poles and step of Eq. 11/12 with the design's gains), our plant's linearisation,
/// and quantities read off our runs (hold inputs, where the TV accumulates, time at the input
/// limits, a 240 s square-wave run). Snapshots of our own output, except the plant's
/// linearisation, whose A21 = dG/dα(0) = −0.093601 and A33 = −H_v'(0)/I_v = −1.3210 follow
/// from Table 1 by hand (and are pinned so in `crates/plant`), and the hold inputs, which
/// `steady_inputs_are_the_plants_equilibrium` below solves independently.
const QUOTED: &[(&str, f64)] = &[
    // From Table 1 by hand (pinned so in crates/plant): dG/dα(0), −H_v'(0)/I_v.
    ("tras/plant/vertical/a21", -0.093601),
    ("tras/plant/vertical/a33", -1.320976),
    ("tras/linear/horizontal/slowest_pole", -0.9995),
    ("tras/linear/horizontal/rise_time", 2.202),
    ("tras/linear/horizontal/settling_time", 3.375),
    ("tras/linear/horizontal/overshoot_pct", 0.0),
    ("tras/linear/vertical/rise_time", 2.184),
    ("tras/linear/vertical/overshoot_pct", 0.0),
    ("tras/linear/vertical/settling_time", 3.165),
    ("tras/hold_input/horizontal", 0.1582),
    ("tras/hold_share_pct/horizontal", 96.23),
    ("tras/hold_input/vertical", 0.3130),
    ("tras/hold_share_pct/vertical", 99.10),
    ("tras/hold_input/vertical/before_disturbance", 0.3130),
    ("tras/hold_input/vertical/end_disturbed", 0.2647),
    ("tras/tv_near_jumps_pct/step/horizontal", 97.32),
    ("tras/tv_near_jumps_pct/step/vertical", 97.20),
    ("tras/tv_near_jumps_pct/square/horizontal", 98.01),
    ("tras/tv_near_jumps_pct/square/vertical", 98.23),
    ("tras/square_reach_s/horizontal/iae/enter", 80.45),
    ("tras/square_reach_s/horizontal/iae/leave", 81.30),
    ("tras/square_reach_s/horizontal/iac/enter", 84.27),
    ("tras/square_reach_s/horizontal/iac/leave", 101.0),
    ("tras/square_reach_s/vertical/iae/enter", 117.0),
    ("tras/square_reach_s/vertical/iae/leave", 133.5),
    ("tras/square_reach_s/vertical/iac/enter", 105.8),
    ("tras/square_reach_s/vertical/iac/leave", 115.0),
    ("tras/square_reach_s/earliest_leave", 81.30),
    ("tras/square_reach_s/latest_enter", 117.0),
    ("tras/disturbance_added_iae/horizontal", 0.2305),
    ("tras/disturbance_added_iae/vertical", 0.3107),
    ("tras/disturbance_added_tv/horizontal", 25.28),
    ("tras/disturbance_added_tv/vertical", 13.79),
    ("tras/time_at_limits_s/horizontal", 0.7100),
    ("tras/time_at_limits_s/vertical", 2.030),
];

#[test]
fn every_figure_a_reason_quotes_is_pinned_within_1_percent() {
    common::check_quoted(tras(), QUOTED);
}

/// Prints the quoted figures in [`QUOTED`]'s format (run with `--ignored --nocapture`).
#[test]
#[ignore = "prints the quoted figures for regeneration"]
fn print_quoted() {
    common::print_quoted(tras());
}

#[test]
fn a_reason_whose_claim_turns_false_is_stale() {
    let rep = tras();
    let r = rep
        .rows
        .iter()
        .find(|r| r.reason == Some(Reason::JumpTv) && r.case == Case::Step && r.axis == "vertical")
        .expect("Table 4 vertical TV");
    assert!(r.explanation.as_ref().is_some_and(|e| e.holds));
    // Were the TV spread over the run instead of following the jumps, the claim would fail.
    let mut evidence = rep.evidence.clone();
    evidence.tras.as_mut().expect("TRAS evidence").tv_near_jumps[0][1] = 0.5;
    let facts = Facts {
        rows: &rep.rows,
        evidence: &evidence,
        runs: &rep.runs,
    };
    assert!(!explain(Reason::JumpTv, r, &facts).holds);
    // The CCPIDC reason goes stale on a cell that comes within 5 %.
    let c = rep
        .rows
        .iter()
        .find(|r| r.controller == ControllerKind::Ccpid && r.quantity == Quantity::Iae)
        .expect("a CCPIDC IAE cell");
    assert!(!c.reason_is_stale());
    let mut close = c.clone();
    close.ours = c.paper_value();
    assert!(close.reason_is_stale());
}

#[test]
fn the_output_disturbance_adds_error_in_both_planes() {
    // A 0.2 rad step on the controlled output at 25 s must add integrated error for any
    // controller (at least the area of a decaying step, 0.2 rad × its recovery time > 0.05 s).
    for controller in [ControllerKind::Ccpid, ControllerKind::Dilqr] {
        for axis in 0..2 {
            let iae =
                |case: Case| tras().runs.get(controller, case).expect("run").report.axes[axis].iae;
            let added = iae(Case::Disturbance) - iae(Case::Step);
            assert!(added > 0.2 * 0.05, "{controller:?} axis {axis}: +{added}");
        }
    }
}

/// Root of `f` on `[a, b]` by bisection (`f(a)`, `f(b)` of opposite sign).
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    assert!(f(a) * f(b) < 0.0, "no sign change on [{a}, {b}]");
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (f(m) > 0.0) == (f(a) > 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

fn poly(c: [f64; 6], w: f64) -> f64 {
    c.iter().fold(0.0, |acc, &k| acc * w + k)
}

#[test]
fn steady_inputs_are_the_plants_equilibrium() {
    // docs/tras.md §Model at rest (Ω_h = Ω_v = 0): vertical
    // l_m F_v(ω_v) + G(α_v) + k_hv u_h = 0,
    // then u_v = H_v(ω_v) (Eq. 10's linear part); horizontal l_t F_h(ω_h) + k_vh u_v = 0 (the
    // cos α_v factors cancel), then u_h = H_h(ω_h) (Eq. 5). Polynomials of Eq. 4, 5, 9; the
    // weak mutual coupling is solved by fixed-point iteration.
    const F_H: [f64; 6] = [
        -4.869e-20, -5.035e-17, 4.64e-12, 7.562e-9, 2.435e-5, -0.003716,
    ];
    const H_H: [f64; 6] = [
        -1.08e-20, 5.25e-18, 1.43e-12, -8.13e-10, 0.0001534, 0.002067,
    ];
    const F_V: [f64; 6] = [
        -1.345e-18, -5.221e-16, 3.513e-11, 2.17e-18, 0.0002012, -0.01453,
    ];
    let (l_t, l_m, k_vh, k_hv) = (0.216, 0.202, 0.0178200, 0.0041750);
    let alpha_v: f64 = 0.3;
    let g = -0.050058 * alpha_v.cos() - 0.093601 * alpha_v.sin();
    let (mut u_h, mut u_v) = (0.0, 0.0);
    for _ in 0..50 {
        let w_v = bisect(|w| l_m * poly(F_V, w) + g + k_hv * u_h, 0.0, 3000.0);
        u_v = 0.00021664 * w_v - 0.003139;
        let w_h = bisect(|w| l_t * poly(F_H, w) + k_vh * u_v, -3000.0, 0.0);
        u_h = poly(H_H, w_h);
    }
    for controller in [ControllerKind::Ccpid, ControllerKind::Dilqr] {
        let run = &tras()
            .runs
            .get(controller, Case::Step)
            .expect("run")
            .trajectory;
        let last = |axis: usize| *run.command[axis].last().expect("samples");
        assert!((last(1) - u_v).abs() < 1e-3, "u_v {} vs {u_v}", last(1));
        assert!((last(0) - u_h).abs() < 1e-3, "u_h {} vs {u_h}", last(0));
    }
    // The figures quoted in the hold-input reasons, against this independent solution.
    let quoted = |key: &str| {
        tras()
            .quoted()
            .into_iter()
            .find(|q| q.key == key)
            .map(|q| q.value)
            .unwrap_or_else(|| panic!("{key} not quoted"))
    };
    assert!((quoted("tras/hold_input/vertical") - u_v).abs() < 1e-3);
    assert!((quoted("tras/hold_input/horizontal") - u_h.abs()).abs() < 1e-3);
    assert!((u_v - 0.313).abs() < 5e-4, "{u_v}");
    assert!((u_h + 0.158).abs() < 5e-4, "{u_h}");
}

#[test]
fn json_rows_carry_the_documented_keys() {
    let text = tras().json().to_string();
    let value: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
    let rows = value.as_array().expect("one array");
    assert_eq!(rows.len(), 48);
    let keys = [
        "axis",
        "case",
        "controller",
        "difference",
        "difference_unit",
        "off",
        "ours",
        "paper",
        "paper_value",
        "quantity",
        "reason",
        "reason_kind",
        "table",
    ];
    for row in rows {
        let obj = row.as_object().expect("objects");
        let mut got: Vec<&str> = obj.keys().map(String::as_str).collect();
        got.sort_unstable();
        assert_eq!(got, keys);
        assert_eq!(obj["paper"], "tras");
        assert!(obj["ours"].is_f64() && obj["paper_value"].is_f64(), "{row}");
        // Off cells carry their reason and its kind, the others neither.
        assert_eq!(
            obj["off"].as_bool(),
            Some(obj["reason"].is_string()),
            "{row}"
        );
        assert_eq!(
            obj["reason"].is_string(),
            obj["reason_kind"].is_string(),
            "{row}"
        );
    }
    let rt = rows
        .iter()
        .find(|r| {
            r["table"] == 3
                && r["quantity"] == "rise_time"
                && r["axis"] == "horizontal"
                && r["controller"] == "dilqr"
        })
        .expect("Table 3 DILQRC horizontal RT");
    assert_eq!(rt["paper_value"], 1.39);
    assert_eq!(rt["case"], "step");
}
