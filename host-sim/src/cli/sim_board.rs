//! `twinrotor-sim sim-board`: a simulated board in rig mode on a pseudo-terminal, to try
//! `twinrotor-sim board` without hardware (and to test it).
//!
//! The firmware runtime (the NUCLEO's session, arming, sensor path and controller, built as
//! the firmware build builds them from `--rig`) and a plant model, stepped one control period
//! per measurement; see `pil::sim_board` for what it shares with the board and what it does
//! not. The plant is the rig as it is ("the truth"): `--true-rig` if given (its physics, dead
//! band, encoders and motor wiring may differ from what the firmware was built for: the
//! faults `board check` finds), else `--rig`.

use crate::cli::CliError;
use std::io::Write;
use std::path::PathBuf;
use std::time::Duration;

use serialport::{SerialPort, TTYPort};

use crate::controllers::{ControllerId, ControllerPlant as _};
use crate::pil::HostRuntime;
use crate::pil::sim_board::{self, SimBoard, SimRig};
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
    /// The rig the firmware was built for: its constants and controller settings (and the
    /// simulated rig, without `--true-rig`).
    #[command(flatten)]
    pub rig: crate::rig::RigArg,
    /// The rig as it really is, if not `--rig`: the plant model, dead band, stops, encoders
    /// (counts per revolution, direction, rest angle) and motor wiring of this rig file are
    /// simulated, behind a firmware built from `--rig`.
    #[arg(long, value_name = "FILE")]
    pub true_rig: Option<PathBuf>,
}

/// Run the subcommand: print the pseudo-terminal's path on its own line on stdout, then serve
/// one session on it.
pub fn execute(args: &Args) -> Result<(), CliError> {
    let kind = args.controller;
    let rig = args.rig.load(kind.plant())?;
    let truth = match &args.true_rig {
        Some(path) => crate::rig::load(kind.plant(), Some(path))?,
        None => rig.clone(),
    };
    if !(args.idle_s.is_finite() && args.idle_s > 0.0) {
        return Err(CliError::from(format!(
            "--idle-s must be > 0, got {}",
            args.idle_s
        )));
    }
    let runtime = HostRuntime::for_rig_arith(kind, args.format.arith, &rig)?;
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
    // The rig powers up where it rests (the true `[encoder] rest_angle`).
    let wiring = (rig.actuator.reversed, truth.actuator.reversed);
    let served = match kind.plant() {
        PlantKind::Trms => {
            let plant = crate::rig::trms(&truth)?;
            let sim = SimRig::wired(plant, plant.rest_state(), wiring.0, wiring.1);
            sim_board::serve(port, &mut SimBoard::new(runtime, sim, dt, 1), idle)
        }
        PlantKind::Tras => {
            let plant = crate::rig::tras(&truth, false)?;
            let sim = SimRig::wired(plant, plant.rest_state(), wiring.0, wiring.1);
            sim_board::serve(port, &mut SimBoard::new(runtime, sim, dt, 1), idle)
        }
    }?;
    drop(slave);
    eprintln!(
        "sim-board: {} measurements answered; session ended: {:?}",
        served.ticks, served.exit
    );
    Ok(())
}
