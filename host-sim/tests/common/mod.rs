//! Helpers shared by the command-line tests: run the built `twinrotor-sim` and read what it
//! printed. (Each test file uses some of them.)
#![allow(dead_code)]

use std::process::{Command, Output};

/// `twinrotor-sim ARGS`, its exit status and output.
pub fn sim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_twinrotor-sim"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// `twinrotor-sim ARGS`, which must succeed: its standard output.
pub fn ok(args: &[&str]) -> String {
    let o = sim(args);
    assert!(
        o.status.success(),
        "twinrotor-sim {}: {}",
        args.join(" "),
        stderr(&o)
    );
    stdout(&o)
}

/// The rows of a CSV file as column name → value.
pub fn rows(path: &std::path::Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

/// Standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A running `twinrotor-sim sim-board` and the pseudo-terminal it printed.
pub struct SimBoard {
    /// The process.
    pub child: std::process::Child,
    /// Its device, for `--port`.
    pub port: String,
}

impl SimBoard {
    /// `sim-board --controller CONTROLLER` with `options` (ends after 20 s without a byte).
    pub fn start(controller: &str, options: &[&str]) -> Self {
        use std::io::BufRead as _;
        let mut child = Command::new(env!("CARGO_BIN_EXE_twinrotor-sim"))
            .args(["sim-board", "--controller", controller, "--idle-s", "20"])
            .args(options)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("sim-board starts");
        let mut line = String::new();
        std::io::BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let port = line.trim().to_string();
        assert!(port.starts_with("/dev/"), "sim-board printed {line:?}");
        Self { child, port }
    }

    /// Wait for the simulated board to end; its stderr (the session's end).
    pub fn finish(self) -> String {
        let out = self.child.wait_with_output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stderr).unwrap()
    }

    /// End a simulated board that no host stopped.
    pub fn kill(mut self) {
        self.child.kill().unwrap();
        self.child.wait().unwrap();
    }
}

/// A fresh, empty directory for one test's files.
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("twinrotor-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The repository's rig file `path` (relative to the repository root) with each `(from, to)`
/// replaced once, written to `dir/name`.
pub fn rig_file(
    dir: &std::path::Path,
    name: &str,
    path: &str,
    edits: &[(&str, &str)],
) -> std::path::PathBuf {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let text = std::fs::read_to_string(format!("{root}/{path}")).unwrap();
    let text = edits.iter().fold(text, |t, (from, to)| {
        assert!(t.contains(from), "{from:?} is not in {path}");
        t.replacen(from, to, 1)
    });
    let out = dir.join(name);
    std::fs::write(&out, text).unwrap();
    out
}
