//! `twinrotor-sim run --inject`: faults, the controller's reaction, recovery times.

mod common;
use common::sim;

use serde_json::Value;

/// `run --plant tras --controller dilqr` (tras-step, 50 s at 10 ms) with `inject` specs.
fn tras(inject: &[&str]) -> Value {
    let mut args = vec!["run", "--plant", "tras", "--controller", "dilqr", "--json"];
    for spec in inject {
        args.extend(["--inject", spec]);
    }
    let o = sim(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

fn recovery(v: &Value, axis: &str) -> Option<f64> {
    let t = &v["axes"][axis]["recovery_time"];
    assert!(t.is_null() || t.is_number(), "{axis}: {t}");
    t.as_f64()
}

#[test]
fn glitches_are_rejected_and_the_loop_recovers() {
    let v = tras(&["glitch:30:0:nan", "glitch:35:1:1e30", "glitch:40:1:-inf"]);
    let faults = v["faults"].as_array().unwrap();
    assert_eq!(faults.len(), 3);
    let reactions: Vec<&str> = faults
        .iter()
        .map(|f| f["reaction"].as_str().unwrap())
        .collect();
    assert_eq!(
        reactions,
        [
            "rejected: angle axis 0 non-finite",
            "rejected: angle axis 1 out of range",
            "rejected: angle axis 1 non-finite"
        ]
    );
    for (f, t) in faults.iter().zip([30.0, 35.0, 40.0]) {
        assert_eq!(f["kind"], "glitch");
        assert_eq!(f["time"], t);
        assert_eq!(f["rejected_periods"], 1, "one period: {f}");
    }
    assert_eq!(faults[0]["value"], "NaN");
    // Settled loops, one rejected sample each: back in the band within 5 s (the controllers'
    // recovery requirement).
    for axis in ["horizontal", "vertical"] {
        let t = recovery(&v, axis).expect(axis);
        assert!((0.0..=5.0).contains(&t), "{axis}: {t}");
    }
}

#[test]
fn a_dropout_is_rejected_for_its_whole_length_and_latches_after_the_hold() {
    let v = tras(&["dropout:30:0.5"]);
    let f = &v["faults"][0];
    assert_eq!(f["kind"], "dropout");
    assert_eq!(f["reaction"], "rejected: angle axis 0 non-finite");
    // 0.5 s at 10 ms: every one of the 50 periods.
    assert_eq!(f["periods"], 50);
    assert_eq!(f["rejected_periods"], 50);
    // The hold (0.1 s: 10 periods, 30.00 .. 30.09 s) expires at the 11th: zero, latched.
    let latched = &v["latched"];
    assert!(
        (latched["time"].as_f64().unwrap() - 30.10).abs() < 1e-9,
        "{latched}"
    );
    assert_eq!(latched["reason"], "rejected: angle axis 0 non-finite");
    assert_eq!(recovery(&v, "vertical"), None);
    // A dropout within the hold recovers, unlatched.
    let v = tras(&["dropout:30:0.1"]);
    assert!(v["latched"].is_null());
    assert!(recovery(&v, "vertical").is_some_and(|t| t <= 5.0));
}

/// A dropout followed by one wrong but plausible reading no longer captures the input check:
/// the wrong reading is rejected as unconfirmed, the true angle after it is accepted, and the
/// loop recovers (before: every true reading after it was rejected, the command held, the
/// pitch driven out of range; `recovery_time` null).
#[test]
fn a_dropout_then_one_wrong_reading_recovers() {
    for (controller, faults, axis) in [
        ("lqr", ["dropout:15:0.025", "glitch:15.025:1:0"], 1),
        ("fuzzy", ["dropout:15:0.025", "glitch:15.025:1:0"], 1),
        ("lqr", ["glitch:15:0:nan:25", "glitch:15.025:0:0"], 0),
    ] {
        let mut args = vec!["run", "--controller", controller, "--json"];
        for f in &faults {
            args.extend(["--inject", f]);
        }
        let o = sim(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(
            v["faults"][1]["reaction"],
            format!("rejected: angle axis {axis} unconfirmed"),
            "{controller} {faults:?}"
        );
        assert!(
            v["latched"].is_null(),
            "{controller} {faults:?}: {}",
            v["latched"]
        );
        for axis in ["pitch", "yaw"] {
            let t = recovery(&v, axis);
            assert!(
                t.is_some_and(|t| t <= 5.0),
                "{controller} {faults:?} {axis}: {t:?}"
            );
        }
    }
}

#[test]
fn a_sensor_bias_moves_the_true_angle_and_never_recovers() {
    // The loop tracks the biased reading, so the true azimuth settles 0.1 rad short of the
    // 0.8 rad reference: a 12.5 % error, outside the 5 % band for good.
    let v = tras(&["bias:30:0:-0.1"]);
    assert_eq!(v["faults"][0]["reaction"], "accepted");
    assert_eq!(recovery(&v, "horizontal"), None);
    let error = v["axes"]["horizontal"]["steady_state_error_pct"]
        .as_f64()
        .unwrap();
    assert!((error - 12.5).abs() < 0.5, "{error}");
    assert_eq!(
        recovery(&v, "vertical"),
        Some(0.0),
        "the other plane stays put"
    );
}

#[test]
fn a_weaker_rotor_costs_tracking_and_integral_action_recovers() {
    let nominal = tras(&[]);
    assert!(
        nominal.get("faults").is_none(),
        "no faults key without --inject"
    );
    assert!(nominal["axes"]["vertical"].get("recovery_time").is_none());
    let v = tras(&["thrust:20:1:0.5"]);
    assert_eq!(v["faults"][0]["reaction"], "accepted");
    // 20.00 .. 50.00 s at 10 ms, none rejected: the measurement stays true.
    assert_eq!(v["faults"][0]["periods"], 3001);
    assert_eq!(v["faults"][0]["rejected_periods"], 0);
    let iae = |v: &Value| v["axes"]["vertical"]["iae"].as_f64().unwrap();
    assert!(
        iae(&v) > iae(&nominal) * 1.05,
        "{} vs {}",
        iae(&v),
        iae(&nominal)
    );
    let t = recovery(&v, "vertical").expect("the integrator makes up for the thrust");
    assert!(t > 0.0 && t < 10.0, "{t}");
}

#[test]
fn bad_specs_are_one_line_errors() {
    for (spec, expected) in [
        ("glitch:1:2:0", "axis '2' must be 0 or 1"),
        ("glitch:1:0", "glitch takes 3 or 4 fields"),
        (
            "glitch:1:0:nan:0",
            "periods '0' must be a whole number from 1",
        ),
        ("melt:1:0", "unknown fault 'melt'"),
        ("stuck:x:0", "time 'x' is not a number"),
        ("dropout:1:-1", "duration must be finite and > 0"),
        ("thrust:1:0:nan", "gain must be between 0 and 2"),
        ("thrust:1:0:1e9", "gain must be between 0 and 2"),
        ("bias:1:0:inf", "bias must be finite"),
        ("glitch:1e300:0:1", "at 1e300 s is after the end of the run"),
        ("stuck:99:0", "after the end of the run"),
        ("bias:-1:0:1", "time must be finite and >= 0"),
    ] {
        let o = sim(&["run", "--plant", "tras", "--inject", spec]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{spec}");
        assert_eq!(err.lines().count(), 1, "{spec}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(expected),
            "{spec}: {err}"
        );
    }
}

/// The recovery time, recomputed here from the CSVs of the faulted run and of the same run
/// without faults: the first period after which the vertical angle stays within 5 % of its
/// 0.3 rad step of the fault-free response, counted from the fault's onset (a thrust fault
/// lasts to the end).
#[test]
fn recovery_time_is_measured_against_the_fault_free_run() {
    let dir = std::env::temp_dir().join(format!("twinrotor-inject-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let vertical = |inject: &[&str], name: &str| -> (Value, Vec<(f64, f64)>) {
        let csv = dir.join(name);
        let mut args = vec!["run", "--plant", "tras", "--controller", "ccpid", "--json"];
        args.extend(["--csv", csv.to_str().unwrap()]);
        for spec in inject {
            args.extend(["--inject", spec]);
        }
        let o = sim(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let y = header.iter().position(|h| *h == "y_vertical_rad").unwrap();
        let rows = lines
            .map(|l| {
                let cells: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
                (cells[0], cells[y])
            })
            .collect();
        (serde_json::from_slice(&o.stdout).unwrap(), rows)
    };
    let (v, faulted) = vertical(&["thrust:20:1:0.5"], "faulted.csv");
    let (_, nominal) = vertical(&[], "nominal.csv");
    assert_eq!(faulted.len(), nominal.len());
    let (from, band) = (20.0, 0.05 * 0.3);
    let last_out = faulted
        .iter()
        .zip(&nominal)
        .rposition(|((t, y), (_, y0))| *t >= from - 1e-9 && (y - y0).abs() > band)
        .expect("the weaker rotor leaves the band");
    let expected = faulted[last_out + 1].0 - from;
    let reported = recovery(&v, "vertical").expect("back in band");
    assert!(expected > 1.0, "a real excursion: {expected}");
    assert!(
        (reported - expected).abs() < 1e-9,
        "{reported} vs {expected}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Taskin case 1's square wave steps at 20 s and 40 s: those transients are the scenario's,
/// not the glitch's, and must not count as its recovery.
#[test]
fn a_scenario_own_steps_are_not_taken_for_recovery() {
    let o = sim(&["run", "--json", "--inject", "glitch:10:0:nan"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        v["faults"][0]["reaction"],
        "rejected: angle axis 0 non-finite"
    );
    for axis in ["pitch", "yaw"] {
        let t = recovery(&v, axis).expect(axis);
        assert!(t < 1.0, "{axis}: {t}");
    }
}

/// A dropout that outlasts the run never ends: no recovery to report, and every period from
/// its onset is rejected.
#[test]
fn a_dropout_beyond_the_run_has_no_recovery() {
    // tras-step is 50 s at 10 ms: the periods at 45.00 .. 50.00 s; a dropout of 1e300 s too
    // (no overflow of the period count).
    for duration in ["100", "1e300"] {
        let v = tras(&[&format!("dropout:45:{duration}")]);
        assert_eq!(v["faults"][0]["periods"], 501, "{duration}");
        assert_eq!(v["faults"][0]["rejected_periods"], 501, "{duration}");
        for axis in ["horizontal", "vertical"] {
            assert_eq!(recovery(&v, axis), None, "{duration} {axis}");
        }
    }
}
