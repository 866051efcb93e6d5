//! `board --live` in a real terminal: tmux runs it against `sim-board`, the test reads the
//! screen (`tmux capture-pane`) and types keys (`tmux send-keys`). The view shows the run,
//! a parameter changed from the keyboard is acknowledged by the board, `q` stops the run
//! early, and the CSV, the plot and the summary of what was recorded are written.
//!
//! Ignored by the plain `cargo test` (it needs tmux); CI installs tmux and runs it with
//! `-- --ignored`, where a missing tmux fails it.

use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

mod common;
use common::SimBoard;

const BIN: &str = env!("CARGO_BIN_EXE_twinrotor-sim");

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("live-view-{}-{name}", std::process::id()))
}

fn tmux(args: &[&str]) -> String {
    let out = Command::new("tmux")
        .args(args)
        .output()
        .expect("tmux runs (CI installs it)");
    assert!(
        out.status.success(),
        "tmux {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The screen of `session` once it shows `text` (within 20 s).
fn screen_with(session: &str, text: &str) -> String {
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        let screen = tmux(&["capture-pane", "-p", "-t", session]);
        if screen.contains(text) {
            return screen;
        }
        assert!(
            Instant::now() < deadline,
            "no {text:?} on the screen:\n{screen}"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
#[ignore = "needs tmux"]
fn the_live_view_runs_in_a_terminal_changes_a_gain_and_stops_early_without_loss() {
    let board = SimBoard::start("lqr", &[]);
    let session = format!("twinrotor-live-{}", std::process::id());
    let (csv, svg, out, done) = (
        temp("run.csv"),
        temp("run.svg"),
        temp("summary.txt"),
        temp("done"),
    );
    // The view on the pane (stderr), the summary to a file (stdout), then a marker.
    let command = format!(
        "{BIN} board --port {} --unchecked --live --controller lqr --scenario taskin-case1 \
         --duration 60 --csv {} --plot {} > {} ; touch {}; sleep 60",
        board.port,
        csv.display(),
        svg.display(),
        out.display(),
        done.display()
    );
    tmux(&[
        "new-session",
        "-d",
        "-s",
        &session,
        "-x",
        "80",
        "-y",
        "24",
        &command,
    ]);
    let screen = screen_with(&session, "ARMED");
    for text in ["pitch", "yaw", "k0.th", "18.9", "q stop"] {
        assert!(screen.contains(text), "{text}:\n{screen}");
    }
    // Down to k0.psi, one step up (5 %): the board acknowledges it with its new checksum.
    tmux(&["send-keys", "-t", &session, "Down"]);
    tmux(&["send-keys", "-t", &session, "+"]);
    let screen = screen_with(&session, "accepted (checksum 0x");
    assert!(screen.contains("k0.psi = 2.079 accepted"), "{screen}");
    // Watch the changed gain fly a second, then stop early.
    std::thread::sleep(Duration::from_secs(1));
    tmux(&["send-keys", "-t", &session, "q"]);
    let deadline = Instant::now() + Duration::from_secs(20);
    while !done.exists() {
        assert!(Instant::now() < deadline, "board did not end after q");
        std::thread::sleep(Duration::from_millis(100));
    }
    let _ = tmux(&["kill-session", "-t", &session]);
    let ended = board.finish();
    assert!(ended.contains("session ended: Done"), "{ended}");
    let summary = std::fs::read_to_string(&out).unwrap();
    assert!(
        summary.contains("stopped from the live view after"),
        "{summary}"
    );
    assert!(summary.contains("1 accepted, 0 refused"), "{summary}");
    assert!(summary.contains("the board is disarmed"), "{summary}");
    // Nothing recorded is lost: one CSV row per answered period, and the plot.
    let answered: usize = summary
        .split(" answered")
        .next()
        .and_then(|s| s.rsplit(' ').next())
        .map(|n| n.replace(',', "").parse().unwrap())
        .unwrap();
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count() - 1;
    assert_eq!(rows, answered, "{summary}");
    assert!(rows > 1000, "{rows}");
    assert!(
        std::fs::read_to_string(&svg)
            .unwrap()
            .contains("(board telemetry)")
    );
    for f in [csv, svg, out, done] {
        std::fs::remove_file(f).unwrap();
    }
}
