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
    // The TRAS rig designs its DILQRC on the printed matrices: the output says which key to
    // change for the identified plant.
    assert!(
        json["notes"][0]
            .as_str()
            .is_some_and(|n| n.contains("model = \"linearised\"")),
        "{json}"
    );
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

/// `path` with the columns named in `columns` replaced by `value` on every row (a log whose
/// sensors read a constant).
fn with_constant_columns(path: &Path, columns: &[&str], value: f64, out: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let names: Vec<&str> = header.split(',').collect();
    let replaced: Vec<usize> = columns
        .iter()
        .map(|c| names.iter().position(|n| n == c).unwrap())
        .collect();
    let mut result = format!("{header}\n");
    for line in lines {
        let mut fields: Vec<String> = line.split(',').map(String::from).collect();
        for &i in &replaced {
            fields[i] = value.to_string();
        }
        result += &fields.join(",");
        result.push('\n');
    }
    std::fs::write(out, result).unwrap();
}

/// A log that cannot be identified is refused with its cause, before any fit: a log of the
/// other plant, the motors unplugged (commands, no motion), a log too short to excite an
/// axis or to determine a parameter. Nothing is written.
#[test]
fn logs_that_cannot_identify_the_rig_name_why() {
    let s = |p: &PathBuf| p.to_string_lossy().into_owned();
    let trms = repo("rigs/taskin-quanser-2dof.toml");
    let tras = repo("rigs/inteco-tras.toml");
    let out = temp("refused.toml");
    let log = temp("refused-trms.csv");
    ok(&[
        "run",
        "--scenario",
        "trms-prbs",
        "--controller",
        "lqr",
        "--duration",
        "5",
        "--noise",
        "0.001",
        "--quantise",
        "--csv",
        &s(&log),
    ]);
    let identify = |rig: &str, log: &PathBuf| {
        let e = error(&[
            "identify",
            "--rig",
            rig,
            "--log",
            &s(log),
            "--out",
            &s(&out),
        ]);
        assert!(!out.exists(), "{e}");
        e
    };
    // The wrong plant kind.
    let e = identify(&tras, &log);
    assert!(
        e.contains("this is a log of the trms") && e.contains("the rig is a tras"),
        "{e}"
    );
    // Motors unplugged: the commands of the experiment, the encoders reading the rest angle.
    let unplugged = temp("unplugged.csv");
    with_constant_columns(&log, &["meas_pitch_rad", "meas_yaw_rad"], 0.0, &unplugged);
    let e = identify(&trms, &unplugged);
    assert!(
        e.contains("neither angle moves") && e.contains("are the motors powered"),
        "{e}"
    );
    // One encoder unplugged.
    with_constant_columns(&log, &["meas_yaw_rad"], 0.0, &unplugged);
    let e = identify(&trms, &unplugged);
    assert!(e.contains("the yaw angle does not move"), "{e}");
    // Too short to excite an axis: 0.2 s of the TRAS experiment barely turns the azimuth.
    let short = temp("short-tras.csv");
    ok(&[
        "run",
        "--scenario",
        "tras-prbs",
        "--controller",
        "dilqr",
        "--duration",
        "0.3",
        "--csv",
        &s(&short),
    ]);
    let e = identify(&tras, &short);
    assert!(
        e.contains("the horizontal angle spans only") && e.contains("does not excite it"),
        "{e}"
    );
    // Both axes move, but 0.3 s of the TRMS experiment does not tell the parameters apart:
    // the combination the log cannot see is named.
    ok(&[
        "run",
        "--scenario",
        "trms-prbs",
        "--controller",
        "lqr",
        "--duration",
        "0.3",
        "--noise",
        "0.001",
        "--quantise",
        "--csv",
        &s(&short),
    ]);
    let e = identify(&trms, &short);
    assert!(
        e.contains("not identifiable from this log") && e.contains("k_py, k_yy"),
        "{e}"
    );
}

/// A fit that fails a check exits non-zero with one line naming the cause and the parameter,
/// and writes no `--out`; `--write-anyway` writes it marked as not an identification (and
/// still fails). `--validate` replays the fitted rig over a second experiment.
#[test]
fn failed_fits_name_the_cause_and_write_nothing() {
    let s = |p: &PathBuf| p.to_string_lossy().into_owned();
    let log = temp("checks-tras.csv");
    ok(&[
        "run",
        "--scenario",
        "tras-prbs",
        "--controller",
        "dilqr",
        "--duration",
        "40",
        "--noise",
        "0.001",
        "--quantise",
        "--csv",
        &s(&log),
    ]);
    let paper = std::fs::read_to_string(repo("rigs/inteco-tras.toml")).unwrap();
    let start = |name: &str, from: &str, to: &str| {
        let text = paper.replace(from, to);
        assert_ne!(text, paper);
        let path = temp(name);
        std::fs::write(&path, text).unwrap();
        s(&path)
    };
    let out = temp("checks-out.toml");
    let log_path = s(&log);
    let identify = |rig: &str, extra: &[&str]| {
        let mut args = vec!["identify", "--rig", rig, "--log", &log_path];
        args.extend_from_slice(&["--out", out.to_str().unwrap()]);
        args.extend_from_slice(extra);
        let e = error(&args);
        assert!(!out.exists(), "{e}");
        e
    };
    // The rig's horizontal friction is 50 times the start's: the factor stops at x20.
    let far = start("far.toml", "k_h = 0.00589 ", "k_h = 0.0001178 ");
    let e = identify(&far, &["--fit", "k_h"]);
    assert!(
        e.contains("k_h ended at its bound, x20.000") && e.contains("farther"),
        "{e}"
    );
    // A start whose j_v is 30 % off, with only k_h fitted: the vertical plane cannot follow.
    let jv = start("jv.toml", "j_v = 0.0300571 ", "j_v = 0.039 ");
    let e = identify(&jv, &["--fit", "k_h"]);
    assert!(
        e.contains("NRMSE vertical") && e.contains("is above 0.05"),
        "{e}"
    );
    // Stopped at the iteration limit: not a minimum.
    let e = identify(&jv, &["--iterations", "2"]);
    assert!(
        e.contains("the fit did not converge: 2 iterations (--iterations)"),
        "{e}"
    );
    // The standard-error limit: every parameter is known to better than 5 %, none to 0.01 %.
    let paper_rig = repo("rigs/inteco-tras.toml");
    let e = identify(&paper_rig, &["--max-std-error", "0.01"]);
    assert!(
        e.contains("is not determined by this 40.0 s log") && e.contains("the limit is 0.01 %"),
        "{e}"
    );
    // --write-anyway: written, marked, and still a failure.
    let o = sim(&[
        "identify",
        "--rig",
        &jv,
        "--log",
        &s(&log),
        "--fit",
        "k_h",
        "--out",
        out.to_str().unwrap(),
        "--write-anyway",
    ]);
    assert!(!o.status.success());
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.starts_with("# NOT AN IDENTIFICATION") && text.contains("NRMSE vertical"),
        "{text}"
    );
    std::fs::remove_file(&out).unwrap();

    // Validation: a second experiment on the same rig passes and is reported; one on a rig
    // whose azimuth friction is 30 % higher fails, and nothing is written.
    let second = temp("checks-chirp.csv");
    ok(&[
        "run",
        "--scenario",
        "tras-chirp",
        "--controller",
        "dilqr",
        "--duration",
        "40",
        "--noise",
        "0.001",
        "--quantise",
        "--seed",
        "2",
        "--csv",
        &s(&second),
    ]);
    let table = ok(&[
        "identify",
        "--rig",
        &paper_rig,
        "--log",
        &s(&log),
        "--out",
        out.to_str().unwrap(),
        "--validate",
        &s(&second),
    ]);
    assert!(table.contains("validation on") && out.exists(), "{table}");
    std::fs::remove_file(&out).unwrap();
    let other = start("other.toml", "k_h = 0.00589 ", "k_h = 0.00766 ");
    let elsewhere = temp("checks-other.csv");
    ok(&[
        "run",
        "--rig",
        &other,
        "--scenario",
        "tras-chirp",
        "--controller",
        "dilqr",
        "--duration",
        "40",
        "--noise",
        "0.001",
        "--quantise",
        "--csv",
        &s(&elsewhere),
    ]);
    let e = identify(&paper_rig, &["--validate", &s(&elsewhere)]);
    assert!(
        e.contains("validation on") && e.contains("NRMSE horizontal"),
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
