//! A bad rig file is rejected with one line that names the key.

use twinrotor_rig::{PlantKind, Rig, paper_text};

/// The Taskin rig with `from` replaced by `to` (which must occur once).
fn taskin_with(from: &str, to: &str) -> String {
    let text = paper_text(PlantKind::Trms);
    assert_eq!(text.matches(from).count(), 1, "{from}");
    text.replace(from, to)
}

fn tras_with(from: &str, to: &str) -> String {
    let text = paper_text(PlantKind::Tras);
    assert_eq!(text.matches(from).count(), 1, "{from}");
    text.replace(from, to)
}

/// The error of `text`, checked to be one line containing every part of `expected`.
fn rejects(text: &str, expected: &[&str]) {
    let err = Rig::from_toml_named(text, "rig.toml")
        .expect_err("accepted")
        .to_string();
    assert!(!err.contains('\n'), "more than one line: {err}");
    assert!(err.starts_with("rig.toml: "), "{err}");
    for part in expected {
        assert!(err.contains(part), "`{part}` not in: {err}");
    }
}

#[test]
fn unknown_keys() {
    rejects(
        &taskin_with("j_p = 0.0384", "j_q = 0.0384"),
        &["[plant]", "unknown key `j_q`"],
    );
    rejects(
        &taskin_with("[control]", "[controls]"),
        &["unknown key `controls`"],
    );
    rejects(
        &taskin_with("period_s = 0.001", "period_s = 0.001\nperiod_ms = 1.0"),
        &["[control]", "period_ms"],
    );
}

#[test]
fn missing_keys() {
    rejects(
        &taskin_with("m = 1.3872 ", "# m = 1.3872 "),
        &["[plant]", "missing key `m`"],
    );
    rejects(&taskin_with("kind = \"trms\"", ""), &["missing key `kind`"]);
    rejects(
        &taskin_with("kind = \"trms\"", "kind = \"trs\""),
        &["kind", "trs"],
    );
    rejects(
        &tras_with("tracking_gain = 1.0           #", "#"),
        &["[dilqr]", "tracking_gain"],
    );
}

#[test]
fn wrong_types_and_non_finite_values() {
    rejects(
        &taskin_with("m = 1.3872", "m = \"heavy\""),
        &["[plant]", "line 18"],
    );
    rejects(
        &taskin_with("m = 1.3872", "m = nan"),
        &["[plant] m", "finite"],
    );
    rejects(
        &taskin_with("b_p = 0.8", "b_p = inf"),
        &["[plant] b_p", "finite"],
    );
    rejects(
        &taskin_with("\nrate = [50.0, 50.0]", "\nrate = [50.0, -inf]"),
        &["[plausibility] rate[1]", "finite"],
    );
    rejects(
        &taskin_with("k_ff = 1.0", "k_ff = 1e300"),
        &["[lqr] k_ff", "f32"],
    );
}

#[test]
fn physically_impossible_values() {
    rejects(
        &taskin_with("m = 1.3872", "m = -1.3872"),
        &["[plant] m = -1.3872", "> 0"],
    );
    rejects(
        &taskin_with("j_y = 0.0432", "j_y = 0.0"),
        &["[plant] j_y", "> 0"],
    );
    rejects(
        &tras_with("i_v = 1.64e-4", "i_v = -1.64e-4"),
        &["[plant] i_v"],
    );
    rejects(
        &taskin_with(
            "counts_per_rev = [4096, 8192]",
            "counts_per_rev = [4096, 0]",
        ),
        &["[encoder] counts_per_rev[1] = 0"],
    );
    rejects(
        &taskin_with(
            "counts_per_rev = [4096, 8192]",
            "counts_per_rev = [-4096, 8192]",
        ),
        &["[encoder]"],
    );
    rejects(
        &taskin_with("limits = [24.0, 15.0]", "limits = [24.0, -15.0]"),
        &["[actuator] limits[1]"],
    );
    rejects(
        &tras_with("limits = [1.0, 1.0]", "limits = [1.0, 24.0]"),
        &["[actuator] limits", "[-1, 1]"],
    );
    rejects(
        &taskin_with("period_s = 0.001", "period_s = 0.0"),
        &["[control] period_s"],
    );
    rejects(
        &taskin_with("period_s = 0.001", "period_s = 0.0010005"),
        &["[control] period_s", "microseconds"],
    );
    rejects(
        &taskin_with("max_angle_step = [0.1, 0.1]", "max_angle_step = [0.1, 0.0]"),
        &["[plausibility] max_angle_step[1]"],
    );
    rejects(
        &taskin_with(
            "\nangle = [[-2.0707965, 2.0707965], [-25.132742, 25.132742]]",
            "\nangle = [[2.0707965, -2.0707965], [-25.132742, 25.132742]]",
        ),
        &["[plausibility] angle[0]", "lo < hi"],
    );
    rejects(
        &tras_with("j_h_fixed = 0.0030096", "j_h_fixed = 0.03"),
        &["[plant] j_h_fixed", "j_h"],
    );
    rejects(&tras_with("r = 0.94", "r = 0.0"), &["[dilqr.horizontal] r"]);
}

#[test]
fn controller_tables_of_the_other_kind() {
    let dilqr =
        &paper_text(PlantKind::Tras)[paper_text(PlantKind::Tras).find("[dilqr]").unwrap()..];
    let text = format!("{}\n{dilqr}", paper_text(PlantKind::Trms));
    rejects(&text, &["[dilqr]", "tras controller", "\"trms\""]);
    rejects(
        &tras_with("[ccpid]", "[fuzzy]"),
        &["[fuzzy]", "trms controller", "\"tras\""],
    );
}

#[test]
fn a_tracking_gain_without_back_calculation() {
    rejects(
        &taskin_with(
            "anti_windup = \"none\"",
            "anti_windup = \"clamping\"\ntracking_gain = 1.0",
        ),
        &["[lqr] tracking_gain", "back_calculation"],
    );
    rejects(
        &taskin_with(
            "anti_windup = \"none\"",
            "anti_windup = \"back_calculation\"",
        ),
        &["[lqr]", "tracking_gain"],
    );
}

#[test]
fn profile_errors_name_the_key() {
    rejects(
        &tras_with("end_s = 50.0", "end_s = 30.0"),
        &["[profile] end_s = 30", "after the last step"],
    );
    rejects(
        &tras_with(
            "step_times_s = [0.0, 5.0, 20.0, 35.0]",
            "step_times_s = [0.0, 5.0, 5.0, 35.0]",
        ),
        &["[profile] step_times_s[2] = 5", "step_times_s[1]"],
    );
    rejects(
        &tras_with(
            "step_times_s = [0.0, 5.0, 20.0, 35.0]",
            "step_times_s = [1.0, 5.0, 20.0, 35.0]",
        ),
        &["[profile] step_times_s[0] = 1", "start at 0"],
    );
    rejects(
        &tras_with("[-0.5, -0.2], [0.0, 0.0]]", "[-0.5, -9.0], [0.0, 0.0]]"),
        &["[profile] step_angles[2][1] = -9", "reference_angle[1]"],
    );
    rejects(
        &tras_with("[-0.5, -0.2], [0.0, 0.0]]", "[-0.5, -0.2]]"),
        &["[profile] step_angles", "3 angles for 4 step times"],
    );
}

/// The paper rig of `kind` with a `[stops]` table of `lines`.
fn with_stops(kind: PlantKind, lines: &str) -> String {
    format!("{}\n[stops]\n{lines}\n", paper_text(kind))
}

#[test]
fn stops_errors_name_the_key() {
    rejects(
        &with_stops(PlantKind::Trms, "pitch = [0.7, -0.7]"),
        &["[stops] pitch = [0.7, -0.7]", "lo < hi"],
    );
    rejects(
        &with_stops(PlantKind::Tras, "vertical = [0.3, 0.3]"),
        &["[stops] vertical = [0.3, 0.3]", "lo < hi"],
    );
    rejects(
        &with_stops(PlantKind::Trms, "pitch = [-inf, 0.7]"),
        &["[stops] pitch[0]", "finite"],
    );
    rejects(
        &with_stops(PlantKind::Trms, "yaw = [-1e4, 1e4]"),
        &["[stops] yaw[0] = -10000", "outside the range"],
    );
    // The other kind's axis names, and names of no axis.
    rejects(
        &with_stops(PlantKind::Trms, "vertical = [-0.5, 0.5]"),
        &[
            "[stops] vertical",
            "an axis of a tras",
            "\"trms\"",
            "pitch, yaw",
        ],
    );
    rejects(
        &with_stops(PlantKind::Tras, "pitch = [-0.5, 0.5]"),
        &["[stops] pitch", "an axis of a trms", "horizontal, vertical"],
    );
    rejects(
        &with_stops(PlantKind::Trms, "roll = [-0.5, 0.5]"),
        &["[stops]", "unknown key `roll`"],
    );
    rejects(&with_stops(PlantKind::Trms, "pitch = [-0.5]"), &["[stops]"]);
}

#[test]
fn the_rest_angle_lies_within_the_stops() {
    let text = with_stops(PlantKind::Trms, "pitch = [-0.7, 0.7]");
    let resting = text.replace("rest_angle = [0.0, 0.0]", "rest_angle = [-0.7, 0.0]");
    assert!(Rig::from_toml(&resting).is_ok());
    rejects(
        &text.replace("rest_angle = [0.0, 0.0]", "rest_angle = [-0.8, 0.0]"),
        &[
            "[encoder] rest_angle[0] = -0.8",
            "outside [stops] pitch = [-0.7, 0.7]",
        ],
    );
}
