//! `twinrotor-sim hil`: work in progress.

/// Arguments of `hil`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Run the subcommand.
pub fn execute(_args: &Args) -> Result<(), String> {
    Err("hil is not implemented yet".into())
}
