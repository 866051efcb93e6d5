//! Nonsense input is rejected with exit status 1 and one line that names the key or option
//! and its allowed range.

mod common;
use common::sim;

use std::path::PathBuf;

/// The one `error:` line of a failing command.
fn one_line_error(args: &[&str]) -> String {
    let o = sim(args);
    assert_eq!(o.status.code(), Some(1), "{args:?}");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    err.trim_end()
        .strip_prefix("error: ")
        .unwrap_or(&err)
        .to_string()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("twinrotor-nonsense-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Write `text` to `dir/name` and return the path as a string.
fn file(dir: &std::path::Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

#[test]
fn scenario_signals_a_run_cannot_follow_are_rejected() {
    let dir = temp_dir("scenario");
    let trms = "plant = \"trms\"\nduration = 10.0\n";
    let cases = [
        (
            "step.toml",
            format!("{trms}[reference]\npitch = [{{ at = 0.0, step = 1e30 }}]\n"),
            "scenario 'step': reference.pitch reaches 1e30 rad, outside the rig's \
             [plausibility] reference_angle[0] = [-2.0707965, 2.0707965] rad",
        ),
        (
            "sine.toml",
            format!(
                "{trms}[reference]\npitch = [{{ at = 0.0, step = 0.1 }}, {{ at = 2.0, sine = {{ amplitude = 0.2, frequency = 1e30 }} }}]\n"
            ),
            "scenario 'sine': reference.pitch[1].sine.frequency = 1e30 Hz: beyond the Nyquist \
             frequency of the control period, 1/(2 dt) = 500 Hz",
        ),
        (
            "chirp.toml",
            format!(
                "{trms}[reference]\nyaw = [{{ at = 0.0, chirp = {{ amplitude = 0.2, f0 = 0.1, f1 = 600.0, sweep = 5.0 }} }}]\n"
            ),
            "scenario 'chirp': reference.yaw.chirp.f1 = 600 Hz: beyond the Nyquist frequency \
             of the control period, 1/(2 dt) = 500 Hz",
        ),
        (
            "prbs.toml",
            "plant = \"tras\"\nduration = 10.0\n[input_disturbance]\nvertical = [{ at = 0.0, prbs = { amplitude = 0.1, bit_time = 1e-300, seed = 1 } }]\n".to_string(),
            "scenario 'prbs': input_disturbance.vertical.prbs.bit_time = 1e-300 s: shorter \
             than the control period, dt = 0.01 s",
        ),
    ];
    for (name, text, expected) in cases {
        let path = file(&dir, name, &text);
        assert_eq!(one_line_error(&["run", "--scenario-file", &path]), expected);
        // The firmware's path checks the same.
        assert_eq!(
            one_line_error(&["run", "--sensor", "encoder", "--scenario-file", &path]),
            expected
        );
    }
    // The same sine at 400 Hz is below the TRMS's 500 Hz and runs; at --dt 0.002 it is not.
    let ok = file(
        &dir,
        "fast.toml",
        &format!(
            "{trms}[reference]\npitch = [{{ at = 0.0, sine = {{ amplitude = 0.2, frequency = 400.0 }} }}]\n"
        ),
    );
    let o = sim(&["run", "--scenario-file", &ok, "--duration", "1"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = one_line_error(&["run", "--scenario-file", &ok, "--dt", "0.002"]);
    assert!(err.contains("1/(2 dt) = 250 Hz"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn tuned_parameter_files_with_nonsense_period_or_gains_are_rejected() {
    let dir = temp_dir("params");
    let ccpid = |dt: &str, kp_h: &str| {
        format!(
            r#"{{"format": "twinrotor-tuned/1", "controller": "ccpid", "plant": "tras", "dt": {dt},
               "parameters": {{"kp_h": {kp_h}, "ki_h": 1.1, "kd_h": 1.5, "kp_v": 0.6, "ki_v": 0.5,
                              "kd_v": 0.7, "kp_vh": 0.01, "kp_hv": 0.15}}}}"#
        )
    };
    let tiny = file(&dir, "dt.json", &ccpid("1e-300", "3.4"));
    assert_eq!(
        one_line_error(&["run", "--params", &tiny]),
        "'dt' = 1e-300: must be a whole number of microseconds, at most 1 s"
    );
    let huge = file(&dir, "gains.json", &ccpid("0.01", "1e30"));
    assert_eq!(
        one_line_error(&["run", "--params", &huge]),
        "parameter 'kp_h' = 1e30 is outside its allowed range [-1000, 1000] (100 x the search \
         bounds [0, 10])"
    );
    let good = file(&dir, "good.json", &ccpid("0.01", "3.4"));
    let o = sim(&["run", "--params", &good, "--duration", "1"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn rigs_with_nonsense_physics_are_rejected() {
    let dir = temp_dir("rig");
    let paper = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../rigs/taskin-quanser-2dof.toml"),
    )
    .unwrap();
    let heavy = file(
        &dir,
        "heavy.toml",
        &paper.replace("j_p = 0.0384", "j_p = 1e300"),
    );
    let err = one_line_error(&["run", "--rig", &heavy]);
    assert!(
        err.ends_with(
            "heavy.toml: [plant] j_p = 1e300: outside the range of a lab twin-rotor, [1e-5, 100] kg·m²"
        ),
        "{err}"
    );
    let strong = file(
        &dir,
        "strong.toml",
        &paper.replace("limits = [24.0, 15.0]", "limits = [1e30, 1e30]"),
    );
    let err = one_line_error(&["run", "--rig", &strong, "--controller", "lqr"]);
    assert!(
        err.ends_with(
            "[actuator] limits[0] = 1e30: outside the range of a lab twin-rotor, [0, 100] (V on a trms)"
        ),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The messages the issue named: a TRMS design given a TRAS-only option, and a `hil` on a port
/// that does not open (its error alone, no progress line before it).
#[test]
fn messages_name_the_real_mistake() {
    assert_eq!(
        one_line_error(&["design", "lqr", "--dt", "0.01"]),
        "--dt applies to the tras design only, which needs --plane horizontal, vertical or \
         both; the trms design (the default plant) takes no --dt"
    );
    assert_eq!(
        one_line_error(&["design", "lqr", "--plant", "tras", "--dt", "0.01"]),
        "the tras design needs --plane horizontal, vertical or both"
    );
    let err = one_line_error(&[
        "hil",
        "--controller",
        "lqr",
        "--port",
        "/dev/twinrotor-no-such-port",
    ]);
    assert!(
        err.starts_with("opening serial port /dev/twinrotor-no-such-port"),
        "{err}"
    );
}
