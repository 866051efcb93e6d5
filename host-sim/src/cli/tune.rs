//! `twinrotor-sim tune`: work in progress.

/// Arguments of `tune`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Run the subcommand.
pub fn execute(_args: &Args) -> Result<(), String> {
    Err("tune is not implemented yet".into())
}
