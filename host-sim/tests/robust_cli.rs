//! `twinrotor-sim robust` as a user runs it: a small sweep.

mod common;
use common::sim;

use serde_json::Value;

fn json(args: &[&str]) -> Value {
    let o = sim(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

const SWEEP: [&str; 13] = [
    "robust",
    "--plant",
    "trms",
    "--controller",
    "fuzzy",
    "--scenario",
    "taskin-case2",
    "--duration",
    "20",
    "--samples",
    "8",
    "--json",
    "--quiet",
];

const TRMS_PARAMETERS: [&str; 10] = [
    "j_p", "j_y", "b_p", "b_y", "k_pp", "k_py", "k_yy", "k_yp", "l_cm", "m",
];

fn sweep(spread: &str, seed: &str) -> Value {
    let mut args = SWEEP.to_vec();
    args.extend(["--spread", spread, "--seed", seed]);
    json(&args)
}

#[test]
fn a_small_sweep_has_the_documented_keys_and_is_reproducible() {
    let v = sweep("0.2", "3");
    assert_eq!(v["samples"], 8);
    let counts: Vec<u64> = ["settled", "unsettled", "diverged"]
        .iter()
        .map(|k| v[k].as_u64().expect(k))
        .collect();
    assert_eq!(counts.iter().sum::<u64>(), 8);
    for axis in ["pitch", "yaw"] {
        for metric in ["rise_time", "overshoot_pct", "settling_time_5"] {
            let m = &v["axes"][axis][metric];
            if axis == "yaw" {
                // taskin-case2 holds the yaw at 0: no step, no step metric.
                assert!(m.is_null(), "{axis}/{metric}: {m}");
                continue;
            }
            let (lo, mid, hi) = (m["min"].as_f64(), m["median"].as_f64(), m["max"].as_f64());
            let (lo, mid, hi) = (lo.unwrap(), mid.unwrap(), hi.unwrap());
            assert!(lo <= mid && mid <= hi, "{axis}/{metric}: {m}");
            assert!(m["count"].as_u64().unwrap() <= 8);
        }
    }
    // The rise time differs between plants: the parameters did move.
    let rise = &v["axes"]["pitch"]["rise_time"];
    assert!(rise["min"].as_f64() < rise["max"].as_f64(), "{rise}");
    let worst = v["worst"].as_array().unwrap();
    assert_eq!(worst.len(), 5);
    let costs: Vec<f64> = worst
        .iter()
        .map(|w| w["cost"].as_f64().unwrap_or(f64::INFINITY))
        .collect();
    assert!(
        costs.windows(2).all(|c| c[0] >= c[1]),
        "worst first: {costs:?}"
    );
    for w in worst {
        let factors = w["factors"].as_object().unwrap();
        assert_eq!(factors.len(), TRMS_PARAMETERS.len());
        for name in TRMS_PARAMETERS {
            let f = factors[name].as_f64().unwrap();
            assert!((0.8..=1.2).contains(&f), "{name} = {f}");
        }
    }
    assert_eq!(v, sweep("0.2", "3"), "same seed, same sweep");
    assert_ne!(
        v["worst"],
        sweep("0.2", "4")["worst"],
        "another seed, other plants"
    );
}

#[test]
fn spread_zero_gives_the_nominal_run_on_every_sample() {
    let v = sweep("0", "1");
    assert_eq!(v["settled"], 8);
    let nominal = json(&[
        "run",
        "--plant",
        "trms",
        "--controller",
        "fuzzy",
        "--scenario",
        "taskin-case2",
        "--duration",
        "20",
        "--json",
    ]);
    for metric in ["rise_time", "overshoot_pct", "settling_time_5"] {
        let m = &v["axes"]["pitch"][metric];
        let want = nominal["axes"]["pitch"][metric].as_f64().unwrap();
        assert_eq!(m["count"], 8, "{metric}");
        for k in ["min", "median", "max"] {
            assert_eq!(m[k].as_f64(), Some(want), "{metric} {k}");
        }
    }
    for w in v["worst"].as_array().unwrap() {
        assert!(w["factors"].as_object().unwrap().values().all(|f| f == 1.0));
    }
}

#[test]
fn bad_sweeps_are_one_line_errors() {
    for (args, expected) in [
        (&["robust", "--spread", "1"][..], "spread must be in [0, 1)"),
        (
            &["robust", "--spread", "-0.1"][..],
            "spread must be in [0, 1)",
        ),
        (
            &["robust", "--samples", "0"][..],
            "samples must be between 1 and 100000",
        ),
        (
            &["robust", "--plant", "tras", "--scenario", "tras-square"][..],
            "has no step",
        ),
        (
            &["robust", "--plant", "tras", "--controller", "fuzzy"][..],
            "designed for the trms",
        ),
    ] {
        let o = sim(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(expected),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn plot_draws_the_envelope_as_svg() {
    let dir = std::env::temp_dir().join(format!("twinrotor-robust-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("envelope.svg");
    let mut args = SWEEP.to_vec();
    args.extend(["--plot", path.to_str().unwrap()]);
    json(&args);
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(80)]);
    for label in ["lowest of all plants", "highest of all plants", "reference"] {
        assert!(svg.contains(label), "{label}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
