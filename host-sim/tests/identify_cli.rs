//! `identify`, `--scenario-file` and `--plot` as a user runs them.

mod common;
use common::{ok, sim};

use std::path::{Path, PathBuf};

/// The one `error:` line of a failing command.
fn error(args: &[&str]) -> String {
    let o = sim(args);
    assert!(!o.status.success(), "{args:?} succeeded");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(err.starts_with("error: "), "{err}");
    err
}

fn repo(path: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(path)
        .to_string_lossy()
        .into_owned()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("twinrotor-identify-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Record a noisy experiment on the paper's TRAS, start from a rig whose `j_v` and `k_v` are
/// 20 % off, and get the paper's values back within 1 %, in a rig file that keeps the start
/// file's comments; the plot is written.
#[test]
fn identify_recovers_a_wrong_start_rig_from_a_recorded_log() {
    let log = temp("tras-log.csv");
    let start = temp("tras-start.toml");
    let fitted = temp("tras-fitted.toml");
    let plot = temp("tras-fit.svg");
    let s = |p: &PathBuf| p.to_string_lossy().into_owned();
    ok(&[
        "run",
        "--scenario",
        "tras-prbs",
        "--controller",
        "dilqr",
        "--noise",
        "0.001",
        "--quantise",
        "--csv",
        &s(&log),
    ]);
    let paper = std::fs::read_to_string(repo("rigs/inteco-tras.toml")).unwrap();
    let wrong = paper
        .replace("j_v = 0.0300571 ", "j_v = 0.036 ")
        .replace("k_v = 0.01271 ", "k_v = 0.0102 ");
    assert_ne!(wrong, paper);
    std::fs::write(&start, &wrong).unwrap();
    let out = ok(&[
        "identify",
        "--rig",
        &s(&start),
        "--log",
        &s(&log),
        "--fit",
        "j_v,k_v",
        "--out",
        &s(&fitted),
        "--plot",
        &s(&plot),
        "--json",
    ]);
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(json["identified"], true, "{json}");
    for (i, key, truth) in [(0, "j_v", 0.0300571), (1, "k_v", 0.01271)] {
        let p = &json["parameters"][i];
        assert_eq!(p["key"], key);
        let value = p["fitted"].as_f64().unwrap();
        assert!((value / truth - 1.0).abs() < 0.01, "{key} = {value}");
        assert!(p["std_error"].as_f64().unwrap() > 0.0);
    }
    assert!(json["nrmse"]["vertical"].as_f64().unwrap() < 0.05, "{json}");
    assert!(
        json["nrmse_start"]["vertical"].as_f64().unwrap() > 0.05,
        "{json}"
    );
    let text = std::fs::read_to_string(&fitted).unwrap();
    assert!(text.contains("# moment of inertia about the horizontal axis"));
    let line = text.lines().find(|l| l.starts_with("j_v =")).unwrap();
    let value: f64 = line[5..].split('#').next().unwrap().trim().parse().unwrap();
    assert!((value / 0.0300571 - 1.0).abs() < 0.01, "{line}");
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.contains("measured (log)") && svg.contains("fitted model"));
    // The table names each key with its start and fitted value.
    let table = ok(&[
        "identify",
        "--rig",
        &s(&start),
        "--log",
        &s(&log),
        "--fit",
        "j_v",
        "--out",
        &s(&fitted),
    ]);
    assert!(
        table.contains("j_v") && table.contains("3.600000e-2"),
        "{table}"
    );
}

/// A rotor curve is fitted as one factor on the whole curve and written back as the curve.
#[test]
fn a_rotor_curve_fits_as_one_factor() {
    let log = temp("tras-curve-log.csv");
    let fitted = temp("tras-curve.toml");
    let s = |p: &PathBuf| p.to_string_lossy().into_owned();
    ok(&[
        "run",
        "--scenario",
        "tras-prbs",
        "--controller",
        "dilqr",
        "--csv",
        &s(&log),
    ]);
    let rig = repo("rigs/inteco-tras.toml");
    let out = ok(&[
        "identify",
        "--rig",
        &rig,
        "--log",
        &s(&log),
        "--fit",
        "f_v,k_v",
        "--out",
        &s(&fitted),
        "--json",
    ]);
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let curve = &json["parameters"][0];
    assert_eq!(
        (curve["key"].as_str(), curve["start"].is_null()),
        (Some("f_v"), true)
    );
    // The log is the start rig's own: the factor stays 1.
    assert!(
        (curve["factor"].as_f64().unwrap() - 1.0).abs() < 1e-9,
        "{json}"
    );
    let curve_line = |path: &str| {
        let text = std::fs::read_to_string(path).unwrap();
        text.lines()
            .find(|l| l.starts_with("f_v ="))
            .unwrap()
            .to_string()
    };
    let (before, after) = (curve_line(&rig), curve_line(&s(&fitted)));
    let numbers = |line: &str| -> Vec<f64> {
        let inside = &line[line.find('[').unwrap() + 1..line.find(']').unwrap()];
        inside
            .split(',')
            .map(|v| v.trim().parse().unwrap())
            .collect()
    };
    let (b, a) = (numbers(&before), numbers(&after));
    assert_eq!(b.len(), 6);
    for (x, y) in b.iter().zip(&a) {
        assert!((x - y).abs() <= 1e-9 * x.abs(), "{before} vs {after}");
    }
    twinrotor_rig::Rig::read(&fitted).unwrap();
}

#[test]
fn identify_rejects_nonsense_with_one_line() {
    let log = temp("trms-log.csv");
    let s = log.to_string_lossy().into_owned();
    ok(&[
        "run",
        "--scenario",
        "trms-prbs-open",
        "--duration",
        "1",
        "--csv",
        &s,
    ]);
    let rig = repo("rigs/taskin-quanser-2dof.toml");
    let tras = repo("rigs/inteco-tras.toml");
    let out = temp("out.toml").to_string_lossy().into_owned();
    let run = |extra: &[&str]| {
        let mut args = vec!["identify", "--rig", &rig, "--log", &s, "--out", &out];
        args.extend_from_slice(extra);
        error(&args)
    };
    assert!(run(&["--fit", "j_p,mass"]).contains("cannot fit 'mass'"));
    assert!(run(&["--fit", "g"]).contains("cannot fit 'g'"));
    assert!(run(&["--fit", "j_p,j_p"]).contains("'j_p' is listed twice"));
    assert!(run(&["--iterations", "0"]).contains("--iterations"));
    assert!(run(&["--iterations", "5000"]).contains("between 1 and 1000"));
    assert!(
        run(&["--iterations", "1000", "--substeps", "1000"]).contains("exceed the maximum 1e9")
    );
    assert!(
        error(&[
            "identify",
            "--rig",
            &rig,
            "--log",
            &s,
            "--out",
            "/nonexistent/fitted.toml"
        ])
        .contains("/nonexistent is not a directory")
    );
    // A failed fit writes nothing.
    let untouched = temp("untouched.toml");
    let u = untouched.to_string_lossy().into_owned();
    error(&[
        "identify", "--rig", &rig, "--log", &s, "--out", &u, "--fit", "mass",
    ]);
    assert!(!untouched.exists());
    assert!(
        error(&["identify", "--rig", &tras, "--log", &s, "--out", &out])
            .contains("this is a log of the trms")
    );
    assert!(
        error(&[
            "identify",
            "--rig",
            &rig,
            "--log",
            "/nonexistent.csv",
            "--out",
            &out
        ])
        .contains("/nonexistent.csv")
    );
    // With the arm fixed, every inertia, damping, torque constant and the mass scaling
    // together leave both equations of motion unchanged: named, not fitted.
    let e = run(&["--fit", "j_p,j_y,b_p,b_y,k_pp,k_py,k_yy,k_yp,m"]);
    assert!(
        e.contains("not identifiable") && e.contains("k_pp") && e.contains(", m "),
        "{e}"
    );
}

/// A scenario file runs exactly as the built-in it describes.
#[test]
fn a_scenario_file_runs_as_its_builtin() {
    for name in [
        "tras-disturbance",
        "taskin-case1-disturbance",
        "trms-prbs-open",
    ] {
        let file = repo(&format!("scenarios/{name}.toml"));
        let builtin = ok(&["run", "--scenario", name, "--duration", "30", "--json"]);
        let from_file = ok(&[
            "run",
            "--scenario-file",
            &file,
            "--duration",
            "30",
            "--json",
        ]);
        assert_eq!(builtin, from_file, "{name}");
    }
    let file = repo("scenarios/trms-prbs-open.toml");
    assert!(
        error(&["run", "--scenario-file", &file, "--scenario", "tras-step"]).contains("not both")
    );
    assert!(error(&["run", "--scenario-file", &file, "--controller", "lqr"]).contains("open loop"));
    assert!(
        error(&["tune", "--controller", "lqr", "--scenario-file", &file]).contains("open loop")
    );
    assert!(error(&["pil", "--controller", "lqr", "--scenario-file", &file]).contains("open-loop"));
    assert!(
        error(&["pil", "--controller", "lqr", "--scenario", "trms-prbs-open"])
            .contains("open loop")
    );
    assert!(
        error(&["run", "--sensor", "encoder", "--scenario", "trms-prbs-open"])
            .contains("open loop")
    );
    let tras = repo("scenarios/tras-step.toml");
    assert!(
        error(&["pil", "--controller", "lqr", "--scenario-file", &tras]).contains("for the tras")
    );
    let bad = temp("bad.toml");
    std::fs::write(&bad, "plant = \"trms\"\nduration = 5.0\n[reference]\nyaw = [{ at = 0.0, sine = { amplitude = 1.0 } }]\n").unwrap();
    let e = error(&["run", "--scenario-file", bad.to_str().unwrap()]);
    assert!(e.contains("bad.toml") && e.contains("frequency"), "{e}");
}

#[test]
fn run_plot_writes_the_figure() {
    let plot = temp("run.svg");
    let s = plot.to_string_lossy().into_owned();
    ok(&[
        "run",
        "--scenario",
        "taskin-case2",
        "--duration",
        "2",
        "--plot",
        &s,
    ]);
    let svg = std::fs::read_to_string(&plot).unwrap();
    for text in [
        "taskin-case2 on the trms with fuzzy",
        "a) pitch angle",
        "u_yaw (V)",
    ] {
        assert!(svg.contains(text), "missing {text}");
    }
    assert!(error(&["run", "--plot", "/nonexistent-dir/x.svg"]).contains("cannot write"));
    // Through the firmware runtime (`--sensor encoder`), from a scenario file.
    let file = repo("scenarios/tras-square.toml");
    ok(&[
        "run",
        "--sensor",
        "encoder",
        "--controller",
        "ccpid",
        "--scenario-file",
        &file,
        "--duration",
        "2",
        "--plot",
        &s,
    ]);
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.contains("tras-square on the tras with ccpid (firmware in the loop)"));
}
