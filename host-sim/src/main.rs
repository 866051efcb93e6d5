//! `twinrotor-sim`: the command-line simulator.
fn main() {}
