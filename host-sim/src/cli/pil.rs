//! `twinrotor-sim pil`: work in progress.

/// Arguments of `pil`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Run the subcommand.
pub fn execute(_args: &Args) -> Result<(), String> {
    Err("pil is not implemented yet".into())
}
