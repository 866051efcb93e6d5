//! The sanity ranges of a rig's numbers (docs/rig-file.md §Sanity ranges): nonsense is one
//! line naming the key and its range; every rig of the repository loads.

use std::path::Path;

use twinrotor_rig::{PlantKind, Rig, paper_text};

/// The paper rig of `kind` with `key = value` replaced in its text.
fn with(kind: PlantKind, key: &str, value: &str) -> Result<Rig, String> {
    let text = paper_text(kind);
    let line = text
        .lines()
        .find(|l| l.starts_with(&format!("{key} =")))
        .unwrap_or_else(|| panic!("no line {key}"));
    Rig::from_toml(&text.replace(line, &format!("{key} = {value}"))).map_err(String::from)
}

#[test]
fn nonsense_is_rejected_naming_the_key_and_range() {
    let cases = [
        (
            PlantKind::Trms,
            "j_p",
            "1e300",
            "[plant] j_p = 1e300: outside the range of a lab twin-rotor, [1e-5, 100] kg·m²",
        ),
        (
            PlantKind::Trms,
            "m",
            "1e6",
            "[plant] m = 1e6: outside the range of a lab twin-rotor, [0.01, 100] kg",
        ),
        (
            PlantKind::Trms,
            "k_py",
            "-1e4",
            "[plant] k_py = -10000: outside the range of a lab twin-rotor, [-100, 100] N·m per command unit",
        ),
        (
            PlantKind::Trms,
            "limits",
            "[1e30, 1e30]",
            "[actuator] limits[0] = 1e30: outside the range of a lab twin-rotor, [0, 100] (V on a trms)",
        ),
        (
            PlantKind::Trms,
            "counts_per_rev",
            "[4096, 4294967295]",
            "[encoder] counts_per_rev[1] = 4.294967295e9: outside the range of a lab twin-rotor, [4, 1.6777216e7] counts per revolution",
        ),
        (
            PlantKind::Trms,
            "rate_time_constant_s",
            "100.0",
            "[encoder] rate_time_constant_s = 100: outside the range of a lab twin-rotor, [0, 10] s",
        ),
        (
            PlantKind::Trms,
            "sf_output",
            "[1e20, 4000.0]",
            "[fuzzy] sf_output[0] = 1e20: outside the range of a lab twin-rotor, [-1e9, 1e9]",
        ),
        (
            PlantKind::Tras,
            "i_v",
            "5.0",
            "[plant] i_v = 5: outside the range of a lab twin-rotor, [1e-8, 1] kg·m²",
        ),
        (
            PlantKind::Tras,
            "l_m",
            "30.0",
            "[plant] l_m = 30: outside the range of a lab twin-rotor, [0, 2] m",
        ),
        (
            PlantKind::Tras,
            "own_kp",
            "[1e30, 0.6]",
            "[ccpid] own_kp[0] = 1e30: outside the range of a lab twin-rotor, [-1e9, 1e9]",
        ),
        (
            PlantKind::Tras,
            "rate",
            "[25.0, 1e5]",
            "[plausibility] rate[1] = 100000: outside the range of a lab twin-rotor, [0, 1000] rad/s",
        ),
    ];
    for (kind, key, value, expected) in cases {
        let err = with(kind, key, value).unwrap_err();
        assert_eq!(err, expected, "{key} = {value}");
    }
    // The TRAS's normalised limit keeps its own rule (checked first).
    let err = with(PlantKind::Tras, "limits", "[1e30, 1.0]").unwrap_err();
    assert!(
        err.contains("beyond the TRAS model's normalised input range"),
        "{err}"
    );
    // At the bounds: accepted.
    with(PlantKind::Trms, "j_p", "100.0").unwrap();
    with(PlantKind::Trms, "limits", "[100.0, 15.0]").unwrap();
}

#[test]
fn every_rig_of_the_repository_loads() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut n = 0;
    for dir in ["rigs", "tests/rigs"] {
        for entry in std::fs::read_dir(root.join(dir)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                Rig::read(&path).unwrap_or_else(|e| panic!("{e}"));
                n += 1;
            }
        }
    }
    assert!(n >= 6, "{n} rigs");
}
