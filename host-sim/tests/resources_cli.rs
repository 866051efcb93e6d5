//! Bounded resources: every reader of the command stops at its documented limit while
//! reading (`/dev/zero`, a character device of size 0 and no end, gives one line naming the
//! file and the limit), and `run --sensor encoder` runs in constant memory. Peak memory is the
//! largest resident set of the children this test binary waited for (`getrusage`
//! `RUSAGE_CHILDREN`): every child here must stay within it.

mod common;
use common::{sim, stderr};

use std::path::{Path, PathBuf};

use nix::sys::resource::{UsageWho, getrusage};

/// Peak resident memory allowed to any command of these tests, KiB (the 50 MB).
const MAX_RSS_KIB: i64 = 50 * 1000 * 1000 / 1024;

/// The largest peak resident set of the children waited for so far, KiB.
fn children_peak_kib() -> i64 {
    getrusage(UsageWho::RUSAGE_CHILDREN)
        .map(|u| u.max_rss())
        .unwrap_or(0)
}

/// Run `args`, which must fail with one `error:` line containing each of `expected`, within
/// the memory bound.
fn rejected(args: &[&str], expected: &[&str]) {
    let o = sim(args);
    assert!(!o.status.success(), "{args:?} succeeded");
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{args:?}: not one line: {err}");
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    for part in expected {
        assert!(err.contains(part), "{args:?}: no '{part}' in {err}");
    }
    let peak = children_peak_kib();
    assert!(
        peak <= MAX_RSS_KIB,
        "{args:?}: peak RSS {peak} KiB > {MAX_RSS_KIB} KiB"
    );
}

/// `/dev/zero`, which every Linux machine has (a missing one fails the test, not skips it).
fn zero() -> &'static str {
    assert!(
        Path::new("/dev/zero").exists(),
        "no /dev/zero on this machine"
    );
    "/dev/zero"
}

fn temp_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("twinrotor-resources-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn repo(path: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(path)
        .display()
        .to_string()
}

/// The whole-file readers: scenario file, rig file, tuned-parameter file, for each command
/// that reads them.
#[test]
fn dev_zero_as_a_whole_file_is_one_line_naming_the_file_and_limit() {
    let zero = zero();
    let scenario = ["/dev/zero: larger than 1 MiB, the limit of a scenario file"];
    let rig = ["/dev/zero: larger than 1 MiB, the limit of a rig file"];
    let params = ["/dev/zero: larger than 1 MiB, the limit of a tuned-parameter file"];
    let out = temp_dir("whole").join("out.toml");
    let out = out.to_str().unwrap();
    let tras = repo("rigs/inteco-tras.toml");
    let cases: [(&[&str], &[&str]); 10] = [
        (&["run", "--scenario-file", zero], &scenario),
        (
            &["run", "--sensor", "encoder", "--scenario-file", zero],
            &scenario,
        ),
        (
            &["pil", "--controller", "lqr", "--scenario-file", zero],
            &scenario,
        ),
        (&["run", "--rig", zero], &rig),
        (&["design", "lqr", "--rig", zero], &rig),
        (
            &["identify", "--rig", zero, "--log", &tras, "--out", out],
            &rig,
        ),
        (&["run", "--params", zero], &params),
        (&["run", "--controller", "lqr", "--params", zero], &params),
        (&["export", "--from", zero, "--out", out], &params),
        (&["tune", "--rig", zero, "--controller", "lqr"], &rig),
    ];
    for (args, expected) in cases {
        rejected(args, expected);
    }
}

/// The line readers: a profile CSV, the identification log, the fis-eval input.
#[test]
fn dev_zero_as_csv_stops_at_the_line_limit() {
    let zero = zero();
    let dir = temp_dir("lines");
    let scenario = dir.join("zero-profile.toml");
    std::fs::write(
        &scenario,
        "plant = \"trms\"\nduration = 10.0\n[reference]\npitch = [{ at = 0.0, profile = \"/dev/zero\" }]\n",
    )
    .unwrap();
    let scenario = scenario.to_str().unwrap();
    rejected(
        &["run", "--scenario-file", scenario],
        &[
            "reference.pitch[0].profile: /dev/zero line 1: longer than 64 KiB, the limit of a \
             line of a profile CSV",
        ],
    );
    let out = dir.join("fitted.toml");
    rejected(
        &[
            "identify",
            "--rig",
            &repo("rigs/inteco-tras.toml"),
            "--log",
            zero,
            "--out",
            out.to_str().unwrap(),
        ],
        &["/dev/zero line 1: longer than 64 KiB, the limit of a line of a log"],
    );
    rejected(
        &["fis-eval", "--input", zero],
        &["/dev/zero line 1: longer than 64 KiB, the limit of a line of a fis-eval input"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A log of more rows than allowed stops at the row limit, having kept at most that many.
#[test]
fn a_log_beyond_the_row_limit_stops_there() {
    let dir = temp_dir("rows");
    let log = dir.join("long.csv");
    let mut text = String::from("t_s,u_pitch_V,u_yaw_V,meas_pitch_rad,meas_yaw_rad\n");
    for k in 0..600_000 {
        text += &format!("{},0,0,0,0\n", f64::from(k) * 0.001);
    }
    std::fs::write(&log, text).unwrap();
    let out = dir.join("fitted.toml");
    rejected(
        &[
            "identify",
            "--rig",
            &repo("rigs/taskin-quanser-2dof.toml"),
            "--log",
            log.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &["long.csv: more than 500000 rows, the limit of a log"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `run --sensor encoder` keeps nothing per period: 10⁶ periods (before: 143 MB) within the
/// bound, with the same report as the recording path.
#[test]
fn an_encoder_run_of_a_million_periods_stays_within_the_memory_bound() {
    let o = sim(&[
        "run",
        "--sensor",
        "encoder",
        "--controller",
        "lqr",
        "--duration",
        "1000",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert_eq!(v["duration"], 1000.0);
    let peak = children_peak_kib();
    assert!(
        peak <= MAX_RSS_KIB,
        "peak RSS {peak} KiB > {MAX_RSS_KIB} KiB"
    );
}
