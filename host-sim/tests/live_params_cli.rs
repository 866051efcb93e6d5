//! Parameters on the running board, end to end against `sim-board` (the firmware runtime and
//! the rig file's plant on a pseudo-terminal): a gain changed mid-run with `board --set` acts
//! exactly as `run --sensor encoder --set` with the same change at the same period predicts,
//! bumplessly; the board's rules (range, live-tunable only while armed); `board params
//! list|get|set|save`; the saved rig file builds the board's last table.
//!
//! The prediction is an independent run of the same firmware code in memory, without the
//! link, the streaming, the board's scheduling of the change or the CSV writer.

use std::collections::HashMap;
use std::path::PathBuf;
use std::process::Output;

mod common;
use common::{SimBoard, rows, sim, stderr, stdout};

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("live-params-{}-{name}", std::process::id()))
}

fn value(row: &HashMap<String, String>, column: &str) -> f64 {
    row[column].parse().unwrap()
}

/// `run --sensor encoder ARGS --csv`: its rows.
fn predicted(name: &str, args: &[&str]) -> Vec<HashMap<String, String>> {
    let csv = temp(name);
    let mut all = vec!["run", "--sensor", "encoder"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--csv", csv.to_str().unwrap()]);
    let out = sim(&all);
    assert!(out.status.success(), "{}", stderr(&out));
    let got = rows(&csv);
    std::fs::remove_file(csv).unwrap();
    got
}

/// `board --unchecked --quiet ARGS --csv` against a fresh `sim-board --controller
/// CONTROLLER`: its output and rows.
fn on_board(controller: &str, name: &str, args: &[&str]) -> (Output, Vec<HashMap<String, String>>) {
    let board = SimBoard::start(controller, &[]);
    let csv = temp(name);
    let mut all = vec!["board", "--unchecked", "--quiet", "--port", &board.port];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--csv", csv.to_str().unwrap()]);
    let out = sim(&all);
    let ended = board.finish();
    assert!(ended.contains("session ended: Done"), "{ended}");
    let got = rows(&csv);
    std::fs::remove_file(csv).unwrap();
    (out, got)
}

/// One plant's case: a controller, a scenario, the change, the axes and command unit, and the
/// gain's error column (the error the proportional gain multiplies: reference − angle).
struct Case {
    controller: &'static str,
    scenario: &'static str,
    duration: &'static str,
    /// `PERIOD:NAME=VALUE`.
    change: &'static str,
    period: usize,
    /// The change of the gain and the axis whose error it multiplies.
    delta_gain: f64,
    axis: &'static str,
    axes: [&'static str; 2],
    unit: &'static str,
}

fn a_live_change_is_predicted_bit_for_bit(case: &Case) {
    let args = [
        "--controller",
        case.controller,
        "--scenario",
        case.scenario,
        "--duration",
        case.duration,
    ];
    let mut changed_args = args.to_vec();
    changed_args.extend_from_slice(&["--set", case.change]);
    let name = |what: &str| format!("{}-{what}.csv", case.controller);
    let (out, got) = on_board(case.controller, &name("board"), &changed_args);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stdout(&out).contains("parameter changes: 1 accepted, 0 refused"),
        "{}",
        stdout(&out)
    );
    let want = predicted(&name("changed"), &changed_args);
    let unchanged = predicted(&name("unchanged"), &args);
    assert_eq!(got.len(), want.len());
    let u = |axis: &str| format!("u_{axis}_{}", case.unit);
    for (k, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(g["state"], "armed", "period {k}");
        for axis in case.axes {
            // Bit for bit: both print the f32 command as the shortest f64 that round-trips.
            assert_eq!(g[&u(axis)], w[&u(axis)], "{} period {k}", case.controller);
        }
    }
    // The change shows in the telemetry from the period it took effect: the board's
    // configuration checksum, one value before it and another from it on.
    let k = case.period;
    let checksum = |row: &HashMap<String, String>| row["config_checksum"].clone();
    assert!(got[..k].iter().all(|r| checksum(r) == checksum(&got[0])));
    assert!(got[k..].iter().all(|r| checksum(r) == checksum(&got[k])));
    assert_ne!(checksum(&got[0]), checksum(&got[k]));
    assert!(
        stdout(&out).contains(&format!("checksum is {}", checksum(&got[k]))),
        "{}",
        stdout(&out)
    );
    // Before the change the run is the unchanged one's; after it, it is not.
    for (w, n) in want.iter().zip(&unchanged).take(k) {
        assert_eq!(w[&u(case.axes[0])], n[&u(case.axes[0])]);
    }
    let differs = want
        .iter()
        .zip(&unchanged)
        .skip(k)
        .any(|(w, n)| w[&u(case.axes[0])] != n[&u(case.axes[0])]);
    assert!(differs, "the change changed nothing");
    // Bumpless: at the change, the command moves by what the error moved in one period
    // times the gain's change, not by the gain's change times the error.
    let index = case.axes.iter().position(|a| *a == case.axis).unwrap();
    let step =
        (value(&want[k], &u(case.axes[index])) - value(&unchanged[k], &u(case.axes[index]))).abs();
    let error = |row: &HashMap<String, String>| {
        value(row, &format!("r_{}_rad", case.axis)) - value(row, &format!("meas_{}_rad", case.axis))
    };
    let without_transfer = (case.delta_gain * error(&want[k - 1])).abs();
    eprintln!(
        "{}: command step at the change {step:.3e}, without the bumpless transfer {without_transfer:.3e}",
        case.controller
    );
    assert!(
        without_transfer > 0.01,
        "{without_transfer}: pick a period with an error"
    );
    assert!(
        step < without_transfer / 100.0,
        "{step} vs {without_transfer}"
    );
}

/// FF+LQR+PID on the TRMS: `k0.th` (pitch error to the main motor, V/rad) from 18.9 to 30 in
/// the middle of Taskin's case 1.
#[test]
fn a_gain_changed_on_the_running_trms_board_is_what_run_sensor_encoder_predicts() {
    a_live_change_is_predicted_bit_for_bit(&Case {
        controller: "lqr",
        scenario: "taskin-case1",
        duration: "3",
        change: "1200:k0.th=30",
        period: 1200,
        delta_gain: 30.0 - 18.9,
        axis: "pitch",
        axes: ["pitch", "yaw"],
        unit: "V",
    });
}

/// The cross-coupled PID on the TRAS: `own0.kp` (horizontal) from 3.4593735 to 5 after 2 s.
#[test]
fn a_gain_changed_on_the_running_tras_board_is_what_run_sensor_encoder_predicts() {
    a_live_change_is_predicted_bit_for_bit(&Case {
        controller: "ccpid",
        scenario: "tras-step",
        duration: "6",
        change: "200:own0.kp=5",
        period: 200,
        delta_gain: 5.0 - 3.459_373_5,
        axis: "horizontal",
        axes: ["horizontal", "vertical"],
        unit: "normalised",
    });
}

/// The rules on the board: while armed only a live-tunable parameter changes (the
/// derivative filter's time constant is not); a refused scheduled change fails the run,
/// which still writes what it recorded and ends disarmed.
#[test]
fn the_board_refuses_a_change_its_rules_forbid_and_the_run_says_so() {
    let (out, got) = on_board(
        "ccpid",
        "refused.csv",
        &[
            "--scenario",
            "tras-step",
            "--duration",
            "1",
            "--set",
            "10:own0.tf=0.02",
        ],
    );
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains("the board refused --set own0.tf: not live-tunable while armed"),
        "{err}"
    );
    assert_eq!(
        err.lines().filter(|l| l.starts_with("error")).count(),
        1,
        "{err}"
    );
    assert_eq!(got.len(), 101, "what was recorded is written");
    assert!(
        stdout(&out).contains("0 accepted, 1 refused"),
        "{}",
        stdout(&out)
    );
}

fn params(controller: &str, args: &[&str]) -> Output {
    let board = SimBoard::start(controller, &[]);
    let mut all = vec!["board", "params", "--port", &board.port];
    all.extend_from_slice(args);
    let out = sim(&all);
    board.finish();
    out
}

/// `board params list|get|set` on a disarmed board: the table with units, ranges and the
/// live flag; a set by the board's rules (disarmed: a non-live parameter changes too; out of
/// range or unknown: one line, non-zero).
#[test]
fn board_params_lists_gets_and_sets_by_the_boards_rules() {
    let list = params("ccpid", &["list"]);
    assert!(list.status.success(), "{}", stderr(&list));
    let text = stdout(&list);
    assert_eq!(text.lines().count(), 17, "{text}");
    let row = text.lines().find(|l| l.contains("own0.kp")).unwrap();
    let fields: Vec<&str> = row.split_whitespace().collect();
    assert_eq!(
        fields,
        [
            "0",
            "own0.kp",
            "u/rad",
            "0",
            "13.837494",
            "3.4593735",
            "yes"
        ]
    );
    assert!(
        text.lines()
            .any(|l| l.contains("own0.tf") && l.ends_with("no"))
    );

    let get = params("lqr", &["get", "k0.th", "ff_gain"]);
    assert_eq!(stdout(&get), "k0.th = 18.9\nff_gain = 12.381606\n");

    let set = params("ccpid", &["set", "own0.tf=0.02", "own0.kp=4"]);
    assert!(set.status.success(), "{}", stderr(&set));
    assert!(stdout(&set).contains("configuration checksum is now 0x"));

    for (change, why) in [
        (
            "own0.kp=100",
            "the board refused own0.kp = 100: outside the parameter's range",
        ),
        (
            "own9.kp=1",
            "no parameter 'own9.kp' on this board (it has own0.kp, own0.ki",
        ),
        ("own0.kp=inf", "expected NAME=VALUE, got 'own0.kp=inf'"),
    ] {
        let out = params("ccpid", &["set", change]);
        assert!(!out.status.success(), "{change}");
        let err = stderr(&out);
        assert!(err.contains(why), "{change}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    // Within range but unstable on the design model (docs/arming.md §Parameters): with the
    // integral gain at 4× the rig's, a pitch gain of 0.5 V/rad leaves a closed-loop pole
    // right of the margin; the board refuses and nothing changes.
    let unstable = params("lqr", &["set", "k0.ith=28.12", "k0.th=0.5"]);
    assert!(!unstable.status.success());
    assert!(
        stderr(&unstable).contains("the board refused k0.th = 0.5: fails the stability check"),
        "{}",
        stderr(&unstable)
    );
    let none = params("fuzzy", &["list"]);
    assert!(
        stdout(&none).contains("has no parameter table"),
        "{}",
        stdout(&none)
    );
}

/// `board --save-params`: the rig file with the board's table at the end of the run (read
/// after Disarm), comments kept; a board built from it starts with exactly that table, and
/// arms with the checksum the changed board reported.
#[test]
fn the_saved_rig_file_builds_the_boards_last_table() {
    let saved = temp("saved.toml");
    let rig = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../rigs/taskin-quanser-2dof.toml"
    );
    let (out, _) = on_board(
        "lqr",
        "saved.csv",
        &[
            "--rig",
            rig,
            "--scenario",
            "taskin-case1",
            "--duration",
            "2",
            "--set",
            "500:k0.th=30",
            "--set",
            "900:ff_gain=13.5",
            "--save-params",
            saved.to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let summary = stdout(&out);
    let checksum = summary
        .split("configuration checksum is ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .unwrap()
        .to_string();
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(text.contains("# (a.14): columns"), "comments kept");
    assert!(text.contains("k = [[30.0, 1.98, 7.49"), "{text}");

    // A board built from the saved file lists the changed board's last values …
    let board = SimBoard::start("lqr", &["--rig", saved.to_str().unwrap()]);
    let list = sim(&[
        "board",
        "params",
        "--port",
        &board.port,
        "get",
        "k0.th",
        "ff_gain",
    ]);
    board.finish();
    assert_eq!(stdout(&list), "k0.th = 30\nff_gain = 13.5\n");
    // … and arms with the changed board's checksum: a run with a change to the same value
    // (nothing changes) reports it.
    let (again, _) = on_board(
        "lqr",
        "again.csv",
        &["--duration", "0.1", "--set", "0:k0.th=30"],
    );
    assert!(
        !stdout(&again).contains(&checksum),
        "the paper build differs"
    );
    let board = SimBoard::start("lqr", &["--rig", saved.to_str().unwrap()]);
    let csv = temp("again2.csv");
    let rebuilt = sim(&[
        "board",
        "--unchecked",
        "--quiet",
        "--port",
        &board.port,
        "--rig",
        saved.to_str().unwrap(),
        "--duration",
        "0.1",
        "--set",
        "0:k0.th=30",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    board.finish();
    assert!(rebuilt.status.success(), "{}", stderr(&rebuilt));
    assert!(
        stdout(&rebuilt).contains(&checksum),
        "{} vs {checksum}",
        stdout(&rebuilt)
    );
    std::fs::remove_file(saved).unwrap();
    std::fs::remove_file(csv).unwrap();
}

/// docs/live-tuning.md §The link's budget, from the link's own encoder: the worst-case
/// `Command` and `Measurement` frames, the NUCLEO's 921,600 Bd (8N1), and the periods of the
/// two plants' paper rigs.
#[test]
fn the_link_budget_is_the_frames() {
    use twinrotor_link::{Faults, MAX_FRAME_LEN, Message, encode};
    let len = |m: &Message| {
        let mut buf = [0u8; MAX_FRAME_LEN];
        encode(m, &mut buf).unwrap().len()
    };
    // Every varint at its longest; f32 fields are fixed-size.
    let command = len(&Message::Command {
        seq: u32::MAX,
        u: [f32::MAX; 2],
        faults: Faults::from_bits(0xff),
        angle: [f32::MAX; 2],
    });
    let measurement = len(&Message::Measurement {
        seq: u32::MAX,
        time_us: u64::MAX,
        counts: [i32::MIN; 2],
        reference: [f32::MAX; 2],
        reference_rate: [f32::MAX; 2],
    });
    assert_eq!((command, measurement), (27, 46));
    let bytes_per_s = 921_600.0 / 10.0;
    let page = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../docs/live-tuning.md"
    ))
    .unwrap();
    for (what, frame) in [("`Command`", command), ("`Measurement`", measurement)] {
        let frame = frame as f64;
        let most = (bytes_per_s / frame).floor() as u32;
        let row = page
            .lines()
            .find(|l| l.contains(what) && l.starts_with('|'))
            .unwrap_or_else(|| panic!("no row for {what}"));
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        assert_eq!(cells[2], format!("{frame} bytes"), "{row}");
        let thousands = |n: f64| {
            let n = n.round() as u64;
            if n >= 1000 {
                format!("{},{:03}", n / 1000, n % 1000)
            } else {
                n.to_string()
            }
        };
        let pct = |hz: f64| {
            let p = frame * hz / bytes_per_s * 100.0;
            if p >= 10.0 {
                format!("{p:.0} %")
            } else {
                format!("{p:.1} %")
            }
        };
        assert_eq!(
            cells[3],
            format!("{} B/s, {}", thousands(frame * 1000.0), pct(1000.0)),
            "{row}"
        );
        assert_eq!(
            cells[4],
            format!("{} B/s, {}", thousands(frame * 100.0), pct(100.0)),
            "{row}"
        );
        assert_eq!(cells[5], thousands(f64::from(most)), "{row}");
    }
}

/// The telemetry stream of a lockstep run (`run --sensor encoder`, as `pil` and `hil`): one
/// JSON datagram per period to the address given, each with its period and time.
#[test]
fn a_lockstep_run_streams_every_period_over_udp() {
    let socket = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    socket
        .set_read_timeout(Some(std::time::Duration::from_secs(5)))
        .unwrap();
    let addr = socket.local_addr().unwrap().to_string();
    let out = sim(&[
        "run",
        "--sensor",
        "encoder",
        "--controller",
        "ccpid",
        "--scenario",
        "tras-step",
        "--duration",
        "0.5",
        "--udp",
        &addr,
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains(&format!(
            "run: 51 datagrams sent to {addr} over UDP (0 dropped)"
        )),
        "{}",
        stderr(&out)
    );
    let mut buf = [0u8; 2048];
    for period in 0..51u64 {
        let n = socket.recv(&mut buf).unwrap();
        let json: serde_json::Value = serde_json::from_slice(&buf[..n]).unwrap();
        assert_eq!(json["period"], period);
        // t = k·dt as the run computes it, in its shortest text (read as text: serde_json's
        // default float parser may be an ulp off).
        let text = std::str::from_utf8(&buf[..n]).unwrap();
        let t = period as f64 * 0.01;
        assert!(text.starts_with(&format!("{{\"t\":{t},")), "{text}");
        assert!(json["horizontal"]["u"].is_number(), "{json}");
    }
    let ideal = sim(&["run", "--udp", &addr]);
    assert!(!ideal.status.success());
    assert!(
        stderr(&ideal).contains("add --sensor encoder"),
        "{}",
        stderr(&ideal)
    );
}

/// A lockstep run that ends in an error keeps what it recorded: a change the firmware refuses
/// at period 50 ends `run --sensor encoder` (as it would `pil` or `hil`) with one line, and the
/// CSV and the plot hold the 50 periods before it.
#[test]
fn a_lockstep_run_ended_by_an_error_writes_what_it_recorded() {
    let (csv, svg) = (temp("ended.csv"), temp("ended.svg"));
    let out = sim(&[
        "run",
        "--sensor",
        "encoder",
        "--controller",
        "lqr",
        "--duration",
        "1",
        "--set",
        "50:k0.th=-1",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains("the firmware refused --set 50:k0.th=-1: outside the parameter's range"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert_eq!(rows(&csv).len(), 50);
    assert!(
        std::fs::read_to_string(&svg)
            .unwrap()
            .contains("ended early")
    );
    std::fs::remove_file(csv).unwrap();
    std::fs::remove_file(svg).unwrap();
}
