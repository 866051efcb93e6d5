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

/// Standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
