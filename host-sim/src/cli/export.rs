//! `twinrotor-sim export`: work in progress.

/// Arguments of `export`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Run the subcommand.
pub fn execute(_args: &Args) -> Result<(), String> {
    Err("export is not implemented yet".into())
}
