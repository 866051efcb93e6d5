//! `twinrotor-sim reproduce`: work in progress.

/// Arguments of `reproduce`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Run the subcommand.
pub fn execute(_args: &Args) -> Result<(), String> {
    Err("reproduce is not implemented yet".into())
}
