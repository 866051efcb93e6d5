//! The papers' rig files are the only copy of the papers' rig numbers: every code default that
//! remains in the no_std crates (the plant models' `Default`s, the controllers' paper
//! configurations, the plausibility ranges) equals what the rig file gives, bit for bit.

use twinrotor_core::Plausibility;
use twinrotor_core::fuzzy::FuzzyConfig;
use twinrotor_core::lqr::LqrPidConfig;
use twinrotor_core::pid::CrossCoupledPidConfig;
use twinrotor_plant::{TrasParams, TrasPlane, TrmsParams};
use twinrotor_rig::{PlantKind, Rig};

#[test]
fn the_taskin_rig_file_equals_the_code_defaults() {
    let rig = Rig::paper(PlantKind::Trms);
    assert_eq!(rig.kind(), PlantKind::Trms);
    assert_eq!(rig.trms_params(), Some(TrmsParams::default()));
    assert_eq!(rig.tras_params(), None);
    assert_eq!(rig.plausibility(), Plausibility::TRMS);
    assert_eq!(rig.fuzzy_config(), Ok(FuzzyConfig::TASKIN));
    // `LqrPidConfig` compares f32 with `==`; the feed-forward bit for bit as well.
    let lqr = rig.lqr_config().unwrap();
    assert_eq!(lqr, LqrPidConfig::TASKIN);
    assert_eq!(
        lqr.ff_gain.to_bits(),
        LqrPidConfig::TASKIN.ff_gain.to_bits()
    );
    let fw = rig.firmware_constants();
    assert_eq!((fw.period_s, fw.period_us), (0.001, 1000));
    assert_eq!(fw.limits, [24.0, 15.0]);
    assert!(rig.ccpid_config().is_err() && rig.dilqr_weights(TrasPlane::Vertical).is_err());
}

#[test]
fn the_tras_rig_file_equals_the_code_defaults() {
    let rig = Rig::paper(PlantKind::Tras);
    assert_eq!(rig.tras_params(), Some(TrasParams::default()));
    assert_eq!(rig.plausibility(), Plausibility::TRAS);
    assert_eq!(rig.ccpid_config(), Ok(CrossCoupledPidConfig::TRAS));
    // The DILQRC structure around any gains is `DilqrConfig::tras`'s.
    let planes = [twinrotor_core::dilqr::PlaneGains {
        a_d: [[1.0, 0.0, 0.0]; 3],
        b_d: [0.0; 3],
        l: [0.0; 3],
        k: [1.0; 3],
        k_e: 1.0,
    }; 2];
    assert_eq!(
        rig.dilqr_config(planes),
        Ok(twinrotor_core::dilqr::DilqrConfig::tras(planes))
    );
    // Table 2 as `twinrotor-design` reads it.
    for plane in [TrasPlane::Horizontal, TrasPlane::Vertical] {
        let w = rig.dilqr_weights(plane).unwrap();
        let (a, b) = rig.dilqr_plane_model(plane).unwrap();
        assert_eq!((a, b), plane.printed());
        let expected = match plane {
            TrasPlane::Horizontal => ([538.93, 0.0, 0.0, 538.93], 0.94, 5.0),
            TrasPlane::Vertical => ([6097.3, 0.0, 0.0, 6097.3], 0.16, 0.25),
        };
        assert_eq!((w.q_diag, w.r, w.observer_scale), expected);
    }
    let fw = rig.firmware_constants();
    assert_eq!((fw.period_s, fw.period_us), (0.01, 10_000));
    assert!(rig.fuzzy_config().is_err() && rig.lqr_config().is_err());
}

#[test]
fn the_template_is_the_taskin_rig_with_another_name() {
    // The template starts from the Taskin rig's values (a copy for users to overwrite): it must
    // stay valid and equal to that file but for its name, so that it cannot drift.
    let text = include_str!("../../../rigs/template.toml");
    let mut rig = Rig::from_toml(text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(rig.name, "My 2-DOF helicopter");
    let paper = Rig::paper(PlantKind::Trms);
    rig.name = paper.name.clone();
    assert_eq!(rig, paper);
}
