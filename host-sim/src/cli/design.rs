//! `twinrotor-sim design`: work in progress.

/// Arguments of `design`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Run the subcommand.
pub fn execute(_args: &Args) -> Result<(), String> {
    Err("design is not implemented yet".into())
}
