//! The `twinrotor-sim` command as a user runs it.

mod common;
use common::{sim, stderr, stdout};

#[test]
fn no_arguments_runs_taskin_case1_and_prints_a_table() {
    let o = sim(&[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("taskin-case1 on trms with fuzzy"), "{out}");
    for row in [
        "rise time 10-90 %",
        "overshoot (%)",
        "settling time 5 %",
        "MSE",
    ] {
        assert!(out.contains(row), "missing {row}: {out}");
    }
    assert!(out.contains("pitch") && out.contains("yaw"));
}

#[test]
fn json_has_the_documented_shape() {
    for (plant, axes) in [
        ("trms", ["pitch", "yaw"]),
        ("tras", ["horizontal", "vertical"]),
    ] {
        let o = sim(&["run", "--plant", plant, "--json", "--duration", "5"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("one JSON object");
        assert_eq!(v["plant"], plant);
        for key in ["controller", "scenario", "dt"] {
            assert!(!v[key].is_null(), "{key}");
        }
        let obj = v["axes"].as_object().expect("axes object");
        assert_eq!(obj.len(), 2);
        for axis in axes {
            let m = v["axes"][axis].as_object().expect(axis);
            let keys = [
                "rise_time",
                "time_to_90",
                "overshoot_pct",
                "settling_time_2",
                "settling_time_5",
                "steady_state_error_pct",
                "mse",
                "iae",
                "iac",
                "tv",
            ];
            for k in keys {
                assert!(m.contains_key(k), "{plant}/{axis}: {k}");
            }
            assert_eq!(
                m.len(),
                keys.len(),
                "{plant}/{axis}: exactly the documented keys"
            );
        }
    }
}

#[test]
fn held_axis_has_null_step_metrics() {
    let o = sim(&[
        "run",
        "--plant",
        "trms",
        "--scenario",
        "taskin-case2",
        "--json",
        "--duration",
        "20",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(v["axes"]["yaw"]["rise_time"].is_null());
    assert!(v["axes"]["yaw"]["overshoot_pct"].is_null());
    assert!(v["axes"]["yaw"]["mse"].is_number());
    assert!(v["axes"]["pitch"]["rise_time"].is_number());
}

#[test]
fn csv_is_written() {
    let dir = std::env::temp_dir().join(format!("twinrotor-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.csv");
    let o = sim(&[
        "run",
        "--plant",
        "tras",
        "--duration",
        "1",
        "--csv",
        path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "t_s,r_horizontal_rad,r_vertical_rad,rdot_horizontal_rad_s,rdot_vertical_rad_s,y_horizontal_rad,y_vertical_rad,ydot_horizontal_rad_s,ydot_vertical_rad_s,u_horizontal_normalised,u_vertical_normalised,meas_horizontal_rad,meas_vertical_rad"
        )
    );
    assert_eq!(lines.count(), 101, "1 s at 10 ms, both ends included");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_is_one_line_and_a_non_zero_exit() {
    let cases: &[&[&str]] = &[
        &["run", "--scenario", "nope"],
        &["run", "--plant", "trms", "--scenario", "tras-step"],
        &["run", "--plant", "trms", "--controller", "dilqr"],
        &["run", "--dt", "nan"],
        &["run", "--dt", "-1"],
        &["run", "--dt", "0"],
        &["run", "--duration", "0"],
        &["run", "--duration", "inf"],
        &["run", "--substeps", "0"],
        &["run", "--csv", "/nonexistent-dir/x.csv"],
    ];
    for args in cases {
        let o = sim(args);
        let err = stderr(&o);
        assert!(!o.status.success(), "{args:?} should fail");
        assert_eq!(err.lines().count(), 1, "{args:?}: one line, got {err:?}");
        assert!(err.starts_with("error: "), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

/// A failing command: one `error: ` line on stderr, a non-zero exit, no panic.
fn one_line_error(args: &[&str]) -> String {
    let o = sim(args);
    let err = stderr(&o);
    assert!(!o.status.success(), "{args:?} should fail");
    assert_eq!(err.lines().count(), 1, "{args:?}: one line, got {err:?}");
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    err
}

#[test]
fn resources_are_bounded_with_the_maximum_stated() {
    let cases: &[(&[&str], &str)] = &[
        // Used to hang: 4e9 RK4 steps per period.
        (
            &["run", "--substeps", "4294967295"],
            "substeps must be between 1 and 1000",
        ),
        (&["run", "--duration", "1e300"], "exceed the maximum 1e8"),
        (
            &["run", "--duration", "1e5", "--substeps", "100"],
            "RK4 steps",
        ),
        (
            &["tune", "--controller", "dilqr", "--particles", "100000"],
            "particles must be between 1 and 1000",
        ),
        (
            &["tune", "--controller", "dilqr", "--iterations", "0"],
            "iterations must be between 1 and 10000",
        ),
        (
            &[
                "tune",
                "--controller",
                "fuzzy",
                "--particles",
                "1000",
                "--iterations",
                "10000",
            ],
            "exceed the maximum 1e10",
        ),
    ];
    for (args, expected) in cases {
        let err = one_line_error(args);
        assert!(err.contains(expected), "{args:?}: {err}");
    }
}

#[test]
fn physically_meaningless_settings_are_rejected() {
    let cases: &[(&[&str], &str)] = &[
        (&["run", "--dt", "10"], "at most 0.05 s"),
        (&["run", "--plant", "tras", "--dt", "0.5"], "at most 0.08 s"),
        (
            &["run", "--noise", "1e308"],
            "noise must be between 0 and 1 rad, got 1e308",
        ),
        (
            &["run", "--noise", "-0.1"],
            "noise must be between 0 and 1 rad",
        ),
        // Negative numbers reach the validation instead of the argument parser.
        (
            &["run", "--dt", "-0.001"],
            "must be a positive finite number, got -0.001",
        ),
        (
            &["run", "--duration", "-5"],
            "must be a positive finite number, got -5",
        ),
        (
            &["tune", "--controller", "dilqr", "--dt", "-0.01"],
            "must be a positive finite number",
        ),
    ];
    for (args, expected) in cases {
        let err = one_line_error(args);
        assert!(err.contains(expected), "{args:?}: {err}");
    }
}

#[test]
fn tuned_parameters_beyond_f32_are_rejected() {
    let dir = std::env::temp_dir().join(format!("twinrotor-cli-f32-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, sf4: &str| {
        let path = dir.join(name);
        let text = format!(
            r#"{{"format": "twinrotor-tuned/1", "controller": "fuzzy", "plant": "trms", "dt": 0.001,
               "parameters": {{"sf1": 0.333, "sf2": 0.025, "sf3": 0.9, "sf4": {sf4}, "alpha": 2}}}}"#
        );
        std::fs::write(&path, text).unwrap();
        path
    };
    let good = write("good.json", "4000");
    let o = sim(&["run", "--params", good.to_str().unwrap(), "--duration", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let huge = write("huge.json", "1e308");
    let err = one_line_error(&["run", "--params", huge.to_str().unwrap()]);
    assert!(err.contains("'sf4' = 1e308 is not a finite f32"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn fis_eval_rejects_non_finite_inputs_with_the_line_number() {
    let dir = std::env::temp_dir().join(format!("twinrotor-cli-fis-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (row, shown) in [
        ("nan,0,0", "NaN"),
        ("0.1,inf,0", "inf"),
        ("0,0,-inf", "-inf"),
    ] {
        let path = dir.join("in.csv");
        std::fs::write(&path, format!("lambda,edot,e\n0.1,0.2,0.3\n{row}\n")).unwrap();
        let err = one_line_error(&["fis-eval", "--input", path.to_str().unwrap()]);
        assert!(
            err.contains(&format!("line 3: {shown} is not a finite number")),
            "{row}: {err}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_tiny_robust_tune_completes_and_records_its_plants() {
    let dir = std::env::temp_dir().join(format!("twinrotor-cli-robust-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("tuned.json");
    let o = sim(&[
        "tune",
        "--controller",
        "dilqr",
        "--particles",
        "3",
        "--iterations",
        "2",
        "--duration",
        "5",
        "--robust",
        "3",
        "--spread",
        "0.1",
        "--worst-case",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("robust: cost = worst-case over 3 sampled plants"),
        "{}",
        stdout(&o)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["tuning"]["robust"]["plants"], 3);
    assert_eq!(v["tuning"]["robust"]["aggregate"], "worst-case");
    assert!(v["tuning"]["best_cost"].as_f64().unwrap().is_finite());
    for (args, expected) in [
        (
            &["tune", "--controller", "dilqr", "--spread", "0.2"][..],
            "add --robust N",
        ),
        (
            &["tune", "--controller", "dilqr", "--robust", "0"][..],
            "number of plants",
        ),
        (
            &[
                "tune",
                "--controller",
                "dilqr",
                "--robust",
                "3",
                "--spread",
                "1.5",
            ][..],
            "spread must be in [0, 1)",
        ),
    ] {
        let err = one_line_error(args);
        assert!(err.contains(expected), "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `tune --bound` squeezing a parameter: a warning line on stderr naming it, its value and the
/// bound, and `tuning.at_bound` in the file; the same search without it warns of nothing. An
/// effort term adds the TV to the best run's lines; `--sensor encoder` says so in the header.
#[test]
fn tune_warns_of_a_parameter_at_its_bound() {
    let dir = std::env::temp_dir().join(format!("twinrotor-cli-bound-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("tuned.json");
    let base = [
        "tune",
        "--controller",
        "dilqr",
        "--particles",
        "4",
        "--iterations",
        "3",
        "--seed",
        "3",
        "--duration",
        "3",
        "--cost",
        "iae",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    let free = sim(&base);
    assert!(free.status.success(), "{}", stderr(&free));
    assert_eq!(stderr(&free), "");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert!(v["tuning"].get("at_bound").is_none(), "{v}");
    let squeezed = sim(&[&base[..], &["--bound", "q_h=500:500.5"]].concat());
    assert!(squeezed.status.success(), "{}", stderr(&squeezed));
    let err = stderr(&squeezed);
    let first = err.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("warning: tuned q_h = ")
            && first
                .contains(" ended at its lower search bound 500 (within 1 % of the search range)")
            && first.contains("--bound q_h=LOW:HIGH"),
        "{err}"
    );
    assert!(
        stdout(&squeezed).contains("(search [500, 500.5], log)"),
        "{}",
        stdout(&squeezed)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["tuning"]["at_bound"][0]["parameter"], "q_h");
    assert_eq!(v["tuning"]["at_bound"][0]["bound"], 500.0);
    assert_eq!(v["tuning"]["at_bound"][0]["side"], "lower");
    assert_eq!(
        v["tuning"]["bounds"]["q_h"],
        serde_json::json!([500.0, 500.5])
    );
    // An effort term, through the encoders.
    let effort = sim(&[
        "tune",
        "--controller",
        "dilqr",
        "--particles",
        "2",
        "--iterations",
        "1",
        "--duration",
        "2",
        "--cost",
        "iae,tv:0.01",
        "--sensor",
        "encoder",
        "--quiet",
    ]);
    assert!(effort.status.success(), "{}", stderr(&effort));
    let text = stdout(&effort);
    assert!(
        text.contains("cost iae,tv:0.01\nsensor: encoder counts through the firmware runtime")
            && text.contains(", TV "),
        "{text}"
    );
    for (args, expected) in [
        (
            &["tune", "--controller", "dilqr", "--bound", "q9=1:2"][..],
            "its parameters: q_h, r_h, q_v, r_v",
        ),
        (
            &[
                "tune",
                "--controller",
                "dilqr",
                "--sensor",
                "encoder",
                "--dt",
                "0.005",
            ],
            "--dt cannot be combined",
        ),
    ] {
        let err = one_line_error(args);
        assert!(err.contains(expected), "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

// ---------------------------------------------------------------------------------------------
// A newcomer's path: clap's usage errors in full, the plant inferred, the settings and units
// reported, the missing step metrics explained.
// ---------------------------------------------------------------------------------------------

/// A usage error: clap's message in full (`error: ...` and the lines that help: the usage,
/// the valid values, where to get help), exit status 2, nothing on stdout.
fn assert_usage_error(args: &[&str], must_name: &[&str]) -> String {
    let o = sim(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    assert!(err.lines().count() > 1, "{args:?}: in full, got {err:?}");
    for name in must_name {
        assert!(err.contains(name), "{args:?} should name {name}: {err}");
    }
    assert!(stdout(&o).is_empty(), "{args:?}");
    err
}

#[test]
fn missing_required_options_are_named_with_the_usage() {
    for (args, names) in [
        (&["pil"][..], &["--controller <CONTROLLER>"][..]),
        (&["hil"], &["--port <PORT>", "--controller <CONTROLLER>"]),
        (&["tune"], &["--controller <CONTROLLER>"]),
        (&["export"], &["--from <FROM>"]),
        (&["fis-eval"], &["--input <INPUT>"]),
    ] {
        let err = assert_usage_error(args, names);
        assert!(err.contains("Usage: twinrotor-sim"), "{args:?}: {err}");
    }
}

#[test]
fn a_command_without_its_subcommand_prints_the_subcommands() {
    let o = sim(&["design"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("Usage: twinrotor-sim design <COMMAND>"),
        "{err}"
    );
    assert!(err.contains("lqr"), "{err}");
}

#[test]
fn invalid_values_list_the_valid_ones() {
    assert_usage_error(&["reproduce", "foo"], &["'foo'", "taskin", "tras", "all"]);
    assert_usage_error(
        &["design", "lqr", "--plane", "diagonal"],
        &["horizontal", "vertical", "both"],
    );
    assert_usage_error(
        &["design", "lqr", "--plant", "ufo"],
        &["'ufo'", "[possible values: trms, tras]"],
    );
    for command in ["run", "robust", "tune"] {
        assert_usage_error(
            &[command, "--plant", "helicopter"],
            &["'helicopter'", "[possible values: trms, tras]"],
        );
    }
    for args in [
        &["run", "--controller", "magic"][..],
        &["robust", "--controller", "magic"],
        &["tune", "--controller", "magic"],
        &["pil", "--controller", "magic"],
        &["hil", "--port", "/dev/null", "--controller", "magic"],
        &["board", "--port", "/dev/null", "--controller", "magic"],
        &["sim-board", "--controller", "magic"],
    ] {
        assert_usage_error(
            args,
            &[
                "invalid value 'magic' for '--controller <CONTROLLER>'",
                "[possible values: fuzzy, lqr, dilqr, ccpid]",
            ],
        );
    }
    for args in [
        &["run", "--arith", "double"][..],
        &["pil", "--controller", "lqr", "--arith", "double"],
        &["sim-board", "--controller", "lqr", "--arith", "double"],
    ] {
        assert_usage_error(args, &["'double'", "[possible values: f32, fixed]"]);
    }
    assert_usage_error(
        &["tune", "--controller", "dilqr", "--cost", "ise"],
        &["'ise'"],
    );
    assert_usage_error(&["run", "--no-such-flag"], &["--no-such-flag"]);
    assert_usage_error(&["frobnicate"], &["'frobnicate'"]);
}

/// The first line of the table: `SCENARIO on PLANT with CONTROLLER (...)`.
fn table_title(args: &[&str]) -> String {
    let o = sim(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    stdout(&o).lines().next().unwrap_or_default().to_string()
}

#[test]
fn run_infers_the_plant_from_the_scenario_or_the_controller() {
    let title = table_title(&["run", "--scenario", "tras-step", "--duration", "1"]);
    assert!(title.starts_with("tras-step on tras with dilqr"), "{title}");
    let title = table_title(&["run", "--controller", "ccpid", "--duration", "1"]);
    assert!(title.starts_with("tras-step on tras with ccpid"), "{title}");
    let title = table_title(&["run", "--controller", "lqr", "--duration", "1"]);
    assert!(
        title.starts_with("taskin-case1 on trms with lqr"),
        "{title}"
    );
}

#[test]
fn run_rejects_a_plant_that_contradicts_the_scenario_or_controller() {
    for args in [
        &["run", "--plant", "trms", "--scenario", "tras-step"][..],
        &["run", "--plant", "tras", "--scenario", "taskin-case1"],
        &["run", "--plant", "trms", "--controller", "dilqr"],
        &["run", "--scenario", "tras-step", "--controller", "fuzzy"],
    ] {
        let o = sim(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error: "), "{args:?}: {err}");
    }
}

#[test]
fn design_infers_the_tras_from_a_tras_only_option() {
    let o = sim(&["design", "lqr", "--plane", "both", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert_eq!(v["plant"], "tras");
    assert_eq!(v["plane"], "both");
    let explicit = sim(&[
        "design", "lqr", "--plant", "tras", "--plane", "both", "--json",
    ]);
    assert_eq!(
        stdout(&o),
        stdout(&explicit),
        "inferred = explicit --plant tras"
    );
    // Without a TRAS-only option the design stays the TRMS one; a contradiction is an error.
    let v: serde_json::Value =
        serde_json::from_str(&stdout(&sim(&["design", "lqr", "--json"]))).expect("JSON");
    assert_eq!(v["plant"], "trms");
    let o = sim(&["design", "lqr", "--plant", "trms", "--plane", "both"]);
    assert!(!o.status.success());
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
}

#[test]
fn run_settings_are_in_the_table_and_the_json() {
    let args = [
        "run",
        "--scenario",
        "tras-step",
        "--duration",
        "2",
        "--noise",
        "0.001",
        "--seed",
        "7",
        "--quantise",
        "--substeps",
        "3",
        "--decoupled",
    ];
    let o = sim(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let settings = out.lines().nth(1).unwrap_or_default();
    for part in [
        "3 RK4 step(s) per period",
        "noise 0.001 rad (seed 7)",
        "quantised to encoder counts",
        "decoupled model",
        "normalised",
    ] {
        assert!(settings.contains(part), "{part}: {settings}");
    }
    let mut json_args = args.to_vec();
    json_args.push("--json");
    let o = sim(&json_args);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert_eq!(v["duration"], 2.0);
    assert_eq!(v["input_unit"], "normalised");
    let s = &v["settings"];
    assert_eq!(s["substeps"], 3);
    assert_eq!(s["noise_std"], 0.001);
    assert_eq!(s["seed"], 7);
    assert_eq!(s["quantise"], true);
    assert_eq!(s["decoupled"], true);
    // The defaults are reported too.
    let o = sim(&["run", "--duration", "1", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert_eq!(v["input_unit"], "V");
    let s = &v["settings"];
    assert_eq!(
        (
            &s["substeps"],
            &s["noise_std"],
            &s["quantise"],
            &s["decoupled"]
        ),
        (&1.into(), &0.0.into(), &false.into(), &false.into())
    );
}

#[test]
fn effort_is_in_volts_on_the_trms_and_normalised_on_the_tras() {
    let trms = stdout(&sim(&["run", "--duration", "1"]));
    assert!(
        trms.contains("IAC (V s)") && trms.contains("TV (V)"),
        "{trms}"
    );
    let tras = stdout(&sim(&["run", "--plant", "tras", "--duration", "1"]));
    assert!(tras.contains("IAC (normalised s)"), "{tras}");
    assert!(!trms.contains("input units") && !tras.contains("input units"));
}

#[test]
fn trms_csv_header_carries_volts() {
    let dir = std::env::temp_dir().join(format!("twinrotor-cli-units-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("trms.csv");
    let o = sim(&["run", "--duration", "0.01", "--csv", path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&path).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap_or_default().split(',').collect();
    assert_eq!(header[0], "t_s");
    assert_eq!(
        &header[9..],
        ["u_pitch_V", "u_yaw_V", "meas_pitch_rad", "meas_yaw_rad"]
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn missing_step_metrics_are_explained() {
    // Square wave: every step metric is "-", and a footnote says why for both planes.
    let out = stdout(&sim(&[
        "run",
        "--scenario",
        "tras-square",
        "--duration",
        "5",
    ]));
    let footnote = out.lines().last().unwrap_or_default();
    assert!(
        footnote.starts_with("- on horizontal and vertical: the reference changes"),
        "{out}"
    );
    let v: serde_json::Value = serde_json::from_str(&stdout(&sim(&[
        "run",
        "--scenario",
        "tras-square",
        "--duration",
        "5",
        "--json",
    ])))
    .expect("JSON");
    let why = v["missing_step_metrics"]["vertical"]
        .as_str()
        .unwrap_or_default();
    assert!(why.contains("square wave"), "{why}");
    // A held axis: no step; a full step response: no footnote.
    let out = stdout(&sim(&[
        "run",
        "--scenario",
        "taskin-case2",
        "--duration",
        "20",
    ]));
    assert!(out.contains("- on yaw: no step on this axis"), "{out}");
    assert!(!out.contains("- on pitch"), "{out}");
    let out = stdout(&sim(&["run", "--duration", "20"]));
    assert!(!out.lines().any(|l| l.starts_with("- on")), "{out}");
}

#[test]
fn run_infers_the_plant_from_a_tuned_parameter_file() {
    let dir = std::env::temp_dir().join(format!("twinrotor-cli-params-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("tuned.json");
    let path = path.to_str().unwrap();
    let o = sim(&[
        "tune",
        "--controller",
        "ccpid",
        "--particles",
        "2",
        "--iterations",
        "1",
        "--duration",
        "1",
        "--quiet",
        "--out",
        path,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let title = table_title(&["run", "--params", path, "--duration", "1"]);
    assert!(
        title.starts_with("tras-step on tras with ccpid (tuned:"),
        "{title}"
    );
    let o = sim(&[
        "run",
        "--plant",
        "trms",
        "--params",
        path,
        "--duration",
        "1",
    ]);
    assert!(!o.status.success());
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}

/// A reader that closes the pipe early (`twinrotor-sim … | head`): the program ends quietly with
/// status 0 instead of panicking on the failed write. The pipe is closed before the reproduction
/// (≈ 0.5 s of work) prints anything, so the write always meets a closed pipe.
#[test]
fn a_closed_stdout_pipe_ends_the_program_quietly() {
    use std::process::{Command, Stdio};
    // Its own output directory: the default (`reproduction/` under the working directory) would
    // write into the source tree.
    let dir = std::env::temp_dir().join(format!("twinrotor-closed-pipe-{}", std::process::id()));
    let mut child = Command::new(env!("CARGO_BIN_EXE_twinrotor-sim"))
        .args(["reproduce", "taskin", "--json", "--out"])
        .arg(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start twinrotor-sim");
    drop(child.stdout.take());
    let o = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(o.status.success(), "status {:?}: {err}", o.status);
    std::fs::remove_dir_all(&dir).ok();
}

/// `run --arith fixed` runs the fixed-point fuzzy controller (another report than `f32`,
/// labelled so); a controller without a fixed-point form is one error line.
#[test]
fn arith_selects_the_number_format() {
    let json = |args: &[&str]| -> serde_json::Value {
        let o = sim(args);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_str(&stdout(&o)).unwrap()
    };
    let default = json(&["run", "--json"]);
    let float = json(&["run", "--arith", "f32", "--json"]);
    let fixed = json(&["run", "--arith", "fixed", "--json"]);
    assert_eq!(default, float);
    assert_eq!(fixed["controller"], "fuzzy (fixed point)");
    assert_ne!(fixed["axes"], float["axes"]);
    for (controller, sensor) in [("lqr", "ideal"), ("dilqr", "ideal"), ("ccpid", "encoder")] {
        let run = |arith| {
            json(&[
                "run",
                "--controller",
                controller,
                "--sensor",
                sensor,
                "--duration",
                "2",
                "--arith",
                arith,
                "--json",
            ])
        };
        let (fixed, float) = (run("fixed"), run("f32"));
        assert_eq!(
            fixed["controller"],
            format!("{controller} (fixed point)"),
            "{controller}"
        );
        assert_eq!(float["controller"], controller);
        assert_ne!(fixed["axes"], float["axes"], "{controller}");
    }
}

/// `--start rest`: the run starts at the rig's rest angles and says so; `board` refuses it.
#[test]
fn start_rest_runs_from_the_rest_angles_and_says_so() {
    let rig = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/rigs/resting-trms.toml"
    );
    let csv = std::env::temp_dir().join(format!("start-rest-{}.csv", std::process::id()));
    let csv_arg = csv.to_str().unwrap();
    let args = [
        "run",
        "--rig",
        rig,
        "--scenario",
        "taskin-case3",
        "--duration",
        "0.01",
    ];
    let out = common::ok(&[&args[..], &["--start", "rest", "--csv", csv_arg]].concat());
    assert!(out.contains("from rest at the rig's rest angles"), "{out}");
    // The first row: on the lower stop, at rest (t_s, 4 reference columns, then y_pitch_rad).
    let text = std::fs::read_to_string(&csv).unwrap();
    std::fs::remove_file(&csv).unwrap();
    let first: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    assert_eq!((first[5], first[7]), ("-0.7", "0"), "{text}");
    let json = common::ok(&[&args[..], &["--start", "rest", "--json"]].concat());
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["settings"]["start"], "rest");
    // From zero the settings carry no start (the papers' outputs are unchanged).
    let zero: serde_json::Value =
        serde_json::from_str(&common::ok(&[&args[..], &["--json"]].concat())).unwrap();
    assert!(zero["settings"].get("start").is_none());
    let o = sim(&["board", "--port", "/dev/no-such-port", "--start", "rest"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--start sets where a simulated plant starts"));
}

/// A rig whose motors lag: `design lqr` still designs on the lag-free linearisation (the same
/// gain) and adds the closed loop's poles with one state per lagged motor; a lag-free rig's
/// output has no such field (compare-outputs guards its bytes).
#[test]
fn design_reports_the_closed_loop_with_the_rigs_motor_lags() {
    let dir = std::env::temp_dir().join(format!("twinrotor-cli-lag-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let lagged = |file: &str, lag: &str| {
        let text = std::fs::read_to_string(root.join("rigs").join(file)).unwrap();
        let text = text.replace("lag_s = [0.0, 0.0]", &format!("lag_s = {lag}"));
        let path = dir.join(file);
        std::fs::write(&path, text).unwrap();
        path.to_string_lossy().into_owned()
    };
    let json = |args: &[&str]| -> serde_json::Value {
        let o = sim(args);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_str(&stdout(&o)).expect("JSON")
    };
    let trms = lagged("taskin-quanser-2dof.toml", "[0.05, 0.03]");
    let plain = json(&["design", "lqr", "--integral", "--json"]);
    let with = json(&["design", "lqr", "--integral", "--json", "--rig", &trms]);
    assert_eq!(plain["K"], with["K"]);
    assert!(plain.get("poles_with_motor_lag").is_none());
    let poles = with["poles_with_motor_lag"].as_array().unwrap();
    // 6 states of the integral design + 2 lagged motors, all stable for 50/30 ms.
    assert_eq!(poles.len(), 8);
    assert!(
        poles.iter().all(|p| p[0].as_f64().unwrap() < 0.0),
        "{poles:?}"
    );
    // Only the yaw motor lagged: 7 poles.
    let yaw_only = lagged("taskin-quanser-2dof.toml", "[0.0, 0.03]");
    let v = json(&["design", "lqr", "--integral", "--json", "--rig", &yaw_only]);
    assert_eq!(v["poles_with_motor_lag"].as_array().unwrap().len(), 7);
    // A TRAS plane: its 4 augmented states and its own motor's lag.
    let tras = lagged("inteco-tras.toml", "[0.08, 0.04]");
    let v = json(&[
        "design", "lqr", "--rig", &tras, "--plane", "vertical", "--json",
    ]);
    assert_eq!(v["motor_lag_s"], 0.04);
    assert_eq!(v["poles_with_motor_lag"].as_array().unwrap().len(), 5);
}
