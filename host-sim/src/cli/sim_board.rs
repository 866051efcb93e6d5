//! `twinrotor-sim sim-board`: a simulated board in rig mode on a pseudo-terminal, to try
//! `twinrotor-sim board` without hardware (and to test it).
//!
//! The firmware runtime (the NUCLEO's session, arming, sensor path and controller, built as
//! the firmware build builds them from the rig file) and the rig file's plant model, stepped
//! one control period per measurement; see `pil::sim_board` for what it shares with the board
//! and what it does not.

use crate::cli::CliError;
use std::io::Write;
use std::time::Duration;

use serialport::{SerialPort, TTYPort};

use crate::controllers::{ControllerId, ControllerPlant as _};
use crate::pil::{HostRuntime, sim_board};
use crate::scenario::PlantKind;
use twinrotor_plant::Plant as _;

/// Arguments of `sim-board`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Controller the simulated board runs.
    #[arg(long, value_enum)]
    pub controller: ControllerId,
    /// The simulated board's number format (`--arith`, as the firmware built with or without
    /// its `fixed` feature).
    #[command(flatten)]
    pub format: super::shared::ArithArgs,
    /// End after this long without a byte from the host, s.
    #[arg(long, default_value_t = 10.0)]
    pub idle_s: f64,
    /// The rig: its firmware constants, its controller settings and its plant model.
    #[command(flatten)]
    pub rig: crate::rig::RigArg,
}

/// Run the subcommand: print the pseudo-terminal's path on its own line on stdout, then serve
/// one session on it.
pub fn execute(args: &Args) -> Result<(), CliError> {
    let kind = args.controller;
    let rig = args.rig.load(kind.plant())?;
    if !(args.idle_s.is_finite() && args.idle_s > 0.0) {
        return Err(CliError::from(format!(
            "--idle-s must be > 0, got {}",
            args.idle_s
        )));
    }
    let mut runtime = HostRuntime::for_rig_arith(kind, args.format.arith, &rig)?;
    let (master, slave) =
        TTYPort::pair().map_err(|e| format!("cannot open a pseudo-terminal: {e}"))?;
    let path = slave
        .name()
        .ok_or("the pseudo-terminal has no device name")?;
    crate::outln!("{path}");
    let _ = std::io::stdout().flush();
    // The board's end is the master; the slave stays open here so that the master does not
    // see a hang-up before the host opens the device.
    let port: Box<dyn SerialPort> = Box::new(master);
    let dt = rig.control.period_s;
    let idle = Duration::from_secs_f64(args.idle_s);
    // The rig powers up where it rests (`[encoder] rest_angle`).
    let served = match kind.plant() {
        PlantKind::Trms => {
            let plant = crate::rig::trms(&rig)?;
            sim_board::serve(port, &mut runtime, &plant, plant.rest_state(), dt, 1, idle)
        }
        PlantKind::Tras => {
            let plant = crate::rig::tras(&rig, false)?;
            sim_board::serve(port, &mut runtime, &plant, plant.rest_state(), dt, 1, idle)
        }
    }?;
    drop(slave);
    eprintln!(
        "sim-board: {} measurements answered; session ended: {:?}",
        served.ticks, served.exit
    );
    Ok(())
}
