//! The papers' rig files (`rigs/`) are the one source of the papers' rig numbers. What still
//! has a copy in code, because a no_std crate cannot read a file, is proven equal to the file
//! here and in `crates/rig/tests/papers.rs` (plant models, controller configurations,
//! plausibility): a change to either side fails these tests.

use twinrotor_design::DilqrTuning;
use twinrotor_plant::TrasPlane;
use twinrotor_rig::{PlantKind, Rig};
use twinrotor_sim::pil::firmware_rig;
use twinrotor_sim::scenario::PlantDefaults as _;

#[test]
fn the_runtime_constants_equal_the_paper_rig_files() {
    // `twinrotor_runtime::{TRMS, TRAS}` serve the runtime's own unit tests; the firmware
    // compiles the constants its build script generates from the rig files.
    assert_eq!(firmware_rig(PlantKind::Trms), twinrotor_runtime::TRMS);
    assert_eq!(firmware_rig(PlantKind::Tras), twinrotor_runtime::TRAS);
}

#[test]
fn the_design_crates_table2_equals_the_tras_rig_file() {
    let rig = Rig::paper(PlantKind::Tras);
    for plane in [TrasPlane::Horizontal, TrasPlane::Vertical] {
        let file = rig.dilqr_weights(plane).unwrap();
        let code = DilqrTuning::table2(plane);
        assert_eq!(
            (file.q_diag, file.r, file.observer_scale),
            (code.q_diag, code.r, code.observer_scale),
            "{plane:?}"
        );
    }
}

#[test]
fn the_host_default_periods_are_the_rig_files() {
    assert_eq!(PlantKind::Trms.default_dt(), 0.001);
    assert_eq!(PlantKind::Tras.default_dt(), 0.01);
    for kind in PlantKind::ALL {
        assert_eq!(kind.default_dt(), Rig::paper(kind).control.period_s);
    }
}
