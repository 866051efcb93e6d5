//! The template rig file (`rigs/template.toml`), which users copy and overwrite.

use twinrotor_rig::{PlantKind, Rig};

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

#[test]
fn each_paper_rig_configures_only_the_controllers_of_its_kind() {
    let trms = Rig::paper(PlantKind::Trms);
    assert!(trms.tras_params().is_none());
    assert!(
        trms.ccpid_config().is_err()
            && trms
                .dilqr_weights(twinrotor_plant::TrasPlane::Vertical)
                .is_err()
    );
    let tras = Rig::paper(PlantKind::Tras);
    assert!(tras.trms_params().is_none());
    assert!(tras.fuzzy_config().is_err() && tras.lqr_config().is_err());
}
