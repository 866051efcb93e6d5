//! Runs that start where a rig lies at power-up: on its lower stop (`tests/rigs/resting-*.toml`,
//! `tests/scenarios/take-off-*.toml`, docs/plant-stops.md). The beam leaves the stop only when
//! the thrust beats gravity there, and falls back onto it to rest when the motors are cut.

use std::path::{Path, PathBuf};

use twinrotor_sim::controllers::ControllerId;
use twinrotor_sim::faults::Fault;
use twinrotor_sim::run::{RunOptions, run};
use twinrotor_sim::scenario::{PlantKind, Start};
use twinrotor_sim::tick::Trajectory;

fn here(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The take-off scenario of `plant` on its resting rig, with `controller` and `faults`.
fn take_off(plant: PlantKind, controller: ControllerId, faults: &[&str]) -> Trajectory {
    let name = plant.name();
    let rig = twinrotor_rig::Rig::read(&here(&format!("rigs/resting-{name}.toml"))).unwrap();
    let options = RunOptions {
        controller: Some(controller),
        scenario_file: Some(here(&format!("scenarios/take-off-{name}.toml"))),
        rig: Some(rig),
        faults: faults.iter().map(|f| f.parse::<Fault>().unwrap()).collect(),
        ..RunOptions::new(plant)
    };
    let (report, trajectory) = run(&options).unwrap();
    assert_eq!(report.settings.start, Start::Rest);
    trajectory
}

/// The first tick off the stop `lo` of axis `axis`.
fn leaves(t: &Trajectory, axis: usize, lo: f64) -> usize {
    t.angle[axis].iter().position(|&a| a != lo).unwrap()
}

/// Ticks from `from` on: the axis lands on `lo` and rests there, rate exactly 0, to the end.
fn lands_and_rests(t: &Trajectory, axis: usize, lo: f64, from: usize) -> usize {
    let landed = from + t.angle[axis][from..].iter().position(|&a| a == lo).unwrap();
    for k in landed..t.t.len() {
        assert_eq!(
            (t.angle[axis][k], t.rate[axis][k]),
            (lo, 0.0),
            "off at {}",
            t.t[k]
        );
    }
    landed
}

#[test]
fn the_trms_takes_off_its_stop_as_soon_as_the_command_beats_gravity() {
    let plant = twinrotor_rig::Rig::read(&here("rigs/resting-trms.toml"))
        .unwrap()
        .trms_params()
        .unwrap();
    // K_pp u = m g l cos θ at the stop: 9.47 V lifts the beam off -0.7 rad (no yaw command).
    let lift_off = plant.gravity_voltage(-0.7);
    for controller in [ControllerId::Lqr, ControllerId::Fuzzy] {
        let t = take_off(PlantKind::Trms, controller, &[]);
        assert_eq!((t.angle[0][0], t.rate[0][0]), (-0.7, 0.0), "{controller:?}");
        // Both saturate the pitch motor on the 0.7 rad error: off within the first period.
        assert!(t.command[0][0] > lift_off, "{controller:?}");
        assert_eq!(leaves(&t, 0, -0.7), 1, "{controller:?}");
        // Never below the stop, and never at the upper one; level at the end.
        assert!(t.angle[0].iter().all(|&a| (-0.7..0.7).contains(&a)));
        let end = *t.angle[0].last().unwrap();
        assert!(end.abs() < 0.01, "{controller:?} ends at {end}");
    }
}

#[test]
fn the_tras_takes_off_once_its_main_rotor_has_spun_up() {
    let rig = twinrotor_rig::Rig::read(&here("rigs/resting-tras.toml")).unwrap();
    let p = rig.tras_params().unwrap();
    let tras = twinrotor_plant::Tras::new(p);
    // Off the stop the thrust must beat gravity, less at most the tail rotor's reaction:
    // l_m F_v(ω) ≥ −G(−0.3) − |k_hv|. The rotor's momentum grows at most at 1 + |H_v(0)| per
    // second (full command), so no take-off before I_v ω_lift / (1 + |H_v(0)|).
    let needed = (-tras.gravity(-0.3) - p.coupling.k_hv.abs()) / p.l_m;
    let f_v = |w: f64| p.f_v.iter().fold(0.0, |acc, &c| acc * w + c);
    let w_lift = (0..100_000)
        .map(|k| f64::from(k) * 0.01)
        .find(|&w| f_v(w) >= needed)
        .unwrap();
    let earliest = p.i_v * w_lift / (1.0 + p.h_v[5].abs());
    for controller in [ControllerId::Dilqr, ControllerId::Ccpid] {
        let t = take_off(PlantKind::Tras, controller, &[]);
        assert_eq!((t.angle[1][0], t.rate[1][0]), (-0.3, 0.0));
        let off = t.t[leaves(&t, 1, -0.3)];
        assert!(
            off >= earliest && off < 1.0,
            "{controller:?}: off at {off} s, {earliest}"
        );
        assert!(t.angle[1].iter().all(|&a| (-0.3..1.0).contains(&a)));
        let end = *t.angle[1].last().unwrap();
        assert!(end.abs() < 0.01, "{controller:?} ends at {end}");
    }
}

#[test]
fn cut_in_the_air_the_beam_falls_back_onto_its_stop_and_rests() {
    // A 1 s sensor dropout: the controller holds its command for hold_s (0.1 s), then commands
    // 0, latched (the motors off, as a disarm or the failsafe).
    for (plant, controller, fault, lo, axis) in [
        (
            PlantKind::Trms,
            ControllerId::Lqr,
            "dropout:10:1",
            -0.7_f64,
            0,
        ),
        (
            PlantKind::Trms,
            ControllerId::Fuzzy,
            "dropout:10:1",
            -0.7,
            0,
        ),
        (
            PlantKind::Tras,
            ControllerId::Dilqr,
            "dropout:20:1",
            -0.3,
            1,
        ),
        (
            PlantKind::Tras,
            ControllerId::Ccpid,
            "dropout:20:1",
            -0.3,
            1,
        ),
    ] {
        let t = take_off(plant, controller, &[fault]);
        let cut = t.command[axis].iter().rposition(|&u| u != 0.0).unwrap() + 1;
        let from: f64 = fault.split(':').nth(1).unwrap().parse().unwrap();
        assert!(
            (t.t[cut] - (from + 0.1)).abs() < 1e-9,
            "{controller:?} cut at {}",
            t.t[cut]
        );
        // In the air when cut (the TRAS's spinning-down rotor lifts it a hair more); then onto
        // the stop, no bounce.
        let at_cut = t.angle[axis][cut];
        assert!(at_cut > lo + 0.5 * lo.abs(), "{controller:?}");
        assert!(t.angle[axis][cut..].iter().all(|&a| a < at_cut + 1e-3));
        let landed = lands_and_rests(&t, axis, lo, cut);
        assert!(
            t.t[landed] - t.t[cut] < 2.0,
            "{controller:?} landed at {}",
            t.t[landed]
        );
    }
}

#[test]
fn a_paper_rig_starts_at_rest_where_it_starts_at_zero() {
    // The papers' rigs rest at 0: `--start rest` changes nothing but the reported setting.
    for (plant, controller) in [
        (PlantKind::Trms, ControllerId::Lqr),
        (PlantKind::Tras, ControllerId::Ccpid),
    ] {
        let scenario = twinrotor_sim::scenario::PlantDefaults::default_scenario(plant);
        let zero = RunOptions {
            duration: Some(5.0),
            ..RunOptions::new(plant).with(controller, scenario)
        };
        let rest = RunOptions {
            start: Some(Start::Rest),
            ..zero.clone()
        };
        let (a, ta) = run(&zero).unwrap();
        let (b, tb) = run(&rest).unwrap();
        assert_eq!((a.axes, ta.angle), (b.axes, tb.angle));
        assert_eq!(
            (a.settings.start, b.settings.start),
            (Start::Zero, Start::Rest)
        );
    }
}
