//! `[plant]` values by key, and writing a rig back out.

use twinrotor_rig::{PlantKind, Rig, paper_text};

#[test]
fn every_plant_key_reads_and_writes() {
    for kind in PlantKind::ALL {
        let rig = Rig::paper(kind);
        for key in Rig::plant_keys(kind) {
            let scaled = rig.with_plant_scaled(key, 1.1).unwrap();
            assert_ne!(scaled, rig, "{key}");
            // Scaling back by the inverse is the original (to rounding).
            let back = scaled.with_plant_scaled(key, 1.0 / 1.1).unwrap();
            if let Ok(v) = rig.plant_get(key) {
                let b = back.plant_get(key).unwrap();
                assert!((b - v).abs() <= 1e-15 * v.abs(), "{key}: {b} vs {v}");
                let set = rig.with_plant(key, v * 0.9).unwrap();
                assert_eq!(set.plant_get(key), Ok(v * 0.9), "{key}");
            } else {
                // The rotor curves are scaled as a whole, not set to one number.
                assert!(rig.with_plant(key, 1.0).is_err(), "{key}");
            }
        }
        assert!(
            rig.plant_get("mass")
                .unwrap_err()
                .to_string()
                .contains("`mass`")
        );
        assert!(rig.with_plant("point_mass_inertia", 1.0).is_err());
    }
}

#[test]
fn the_models_follow_a_changed_key() {
    let rig = Rig::paper(PlantKind::Trms).with_plant("m", 1.5).unwrap();
    let p = rig.trms_params().unwrap();
    assert_eq!(p.m, 1.5);
    // The LQR feed-forward follows the mass: m g l / K_pp.
    let ff = rig.lqr_config().unwrap().ff_gain;
    assert_eq!(ff, (1.5 * 9.81 * 0.1857 / 0.2041) as f32);
    let tras = Rig::paper(PlantKind::Tras)
        .with_plant_scaled("f_v", 0.9)
        .unwrap();
    let p = tras.tras_params().unwrap();
    assert_eq!(p.f_v[4], 0.0002012 * 0.9);
    assert_eq!(
        tras.with_plant("k_vh", 0.02)
            .unwrap()
            .tras_params()
            .unwrap()
            .coupling
            .k_vh,
        0.02
    );
}

#[test]
fn a_written_rig_reads_back_equal() {
    for kind in PlantKind::ALL {
        let rig = Rig::paper(kind)
            .with_plant_scaled(Rig::plant_keys(kind)[0], 1.07)
            .unwrap();
        let fresh = rig.to_toml();
        assert_eq!(Rig::from_toml(&fresh), Ok(rig.clone()), "{fresh}");
        let updated = rig.update_toml(paper_text(kind)).unwrap();
        assert_eq!(Rig::from_toml(&updated), Ok(rig));
    }
}

#[test]
fn an_update_keeps_the_comments_and_changes_only_the_changed_line() {
    let original = paper_text(PlantKind::Trms);
    let rig = Rig::paper(PlantKind::Trms).with_plant("m", 1.5).unwrap();
    let updated = rig.update_toml(original).unwrap();
    let changed: Vec<(&str, &str)> = original
        .lines()
        .zip(updated.lines())
        .filter(|(a, b)| a != b)
        .collect();
    assert_eq!(
        changed,
        vec![(
            "m = 1.3872          # moving mass, kg",
            "m = 1.5          # moving mass, kg"
        )]
    );
    assert_eq!(original.lines().count(), updated.lines().count());
    // Unchanged rig: the file comes back byte for byte.
    assert_eq!(
        Rig::paper(PlantKind::Tras)
            .update_toml(paper_text(PlantKind::Tras))
            .unwrap(),
        paper_text(PlantKind::Tras)
    );
}

#[test]
fn stops_are_written_back_by_axis_name() {
    let text = format!(
        "{}\n[stops]\nvertical = [-0.4, 1.0]\n",
        paper_text(PlantKind::Tras)
    );
    let rig = Rig::from_toml(&text).unwrap();
    assert_eq!(rig.stops.range, [None, Some([-0.4, 1.0])]);
    let fresh = rig.to_toml();
    assert!(fresh.contains("[stops]\nvertical = [-0.4, 1.0]"), "{fresh}");
    assert_eq!(Rig::from_toml(&fresh), Ok(rig.clone()));
    // Over the file it came from: unchanged; over the paper's: the table appended.
    assert_eq!(rig.update_toml(&text).unwrap(), text);
    assert_eq!(
        Rig::from_toml(&rig.update_toml(paper_text(PlantKind::Tras)).unwrap()),
        Ok(rig)
    );
    // No stops, no table.
    assert!(!Rig::paper(PlantKind::Trms).to_toml().contains("[stops]"));
}
