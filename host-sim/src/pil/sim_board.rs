//! A simulated board in rig mode: the firmware runtime and a simulated rig behind a serial
//! port, the stand-in for a NUCLEO driving a real rig (`twinrotor-sim sim-board`, the tests of
//! `twinrotor-sim board`).
//!
//! ```text
//! host (`board`) ── Measurement{seq, reference} ──► runtime session (counts ignored)
//!                                                   rig encoders → LinkSensor → ControlLoop
//!                ◄── Command{seq, u, faults, angle} ─ plant steps one period with u
//! ```
//!
//! What it shares with the NUCLEO's rig build: the runtime session (handshake, arming,
//! failsafe, sensor path, controller), the protocol, and that the counts of the measurements
//! are ignored in favour of the rig's own encoders. What differs: it ticks once per
//! measurement it receives (the NUCLEO ticks on TIM5 and uses the latest reference), so its
//! answers do not depend on the host's timing; its rig is the plant model of the rig file,
//! stepped one period per tick with the tick's command (zero when disarmed). A rig with
//! `[stops]` rests on them by itself; one without is held at rest until the board is first
//! armed (standing in for the stop that the model lacks: its beam would fall before the host
//! arms).

use std::time::{Duration, Instant};

use twinrotor_link::{Faults, Message};
use twinrotor_plant::{Plant, step_zoh};

use super::error::PilError;
use super::link::{FrameLink, Port};
use super::runtime::HostRuntime;

/// Between two `Hello`s until the host's first frame (as the firmware repeats it).
pub const HELLO_REPEAT: Duration = Duration::from_millis(100);

/// How the simulated board ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Served {
    /// Measurements answered.
    pub ticks: usize,
    /// Why the session ended.
    pub exit: twinrotor_runtime::Exit,
}

/// Serve one session on `port`: `runtime` as the firmware, `plant` from `x0` as the rig
/// (period `dt`, `substeps` RK4 steps per period). Ends on the host's `Stop`, on a fatal
/// protocol error, when the link closes, or after `idle` without a byte.
pub fn serve<const N: usize, P: Plant<N>, T: Port>(
    port: T,
    runtime: &mut HostRuntime,
    plant: &P,
    x0: [f64; N],
    dt: f64,
    substeps: u32,
    idle: Duration,
) -> Result<Served, PilError> {
    let mut link = FrameLink::new(port);
    let encoders = plant.encoders();
    let mut x = x0;
    // Without stops the model cannot rest where the rig does: held until first armed.
    let mut free = plant.stops().any();
    let mut answered = false;
    let mut ticks = 0;
    let mut last_byte = Instant::now();
    link.send(&runtime.hello(), "while sending Hello")?;
    loop {
        let frame = match link.recv(HELLO_REPEAT, "while waiting for the host") {
            Ok(msg) => Ok(msg),
            Err(PilError::Frame { error, .. }) => Err(error),
            Err(PilError::Timeout { .. }) => {
                if last_byte.elapsed() >= idle {
                    return Ok(Served {
                        ticks,
                        exit: twinrotor_runtime::Exit::Idle,
                    });
                }
                if !answered {
                    link.send(&runtime.hello(), "while repeating Hello")?;
                }
                continue;
            }
            Err(PilError::Closed { .. }) => {
                return Ok(Served {
                    ticks,
                    exit: twinrotor_runtime::Exit::Idle,
                });
            }
            Err(other) => return Err(other),
        };
        answered = true;
        last_byte = Instant::now();
        let counts = encoders.counts(plant.angles(&x));
        match runtime.respond_rig(frame, counts) {
            Ok(Some(reply)) => {
                link.send(&reply, "while answering the host")?;
                if let Message::Command { u, faults, .. } = reply {
                    ticks += 1;
                    free |=
                        !faults.contains(Faults::DISARMED) && !faults.contains(Faults::FAILSAFE);
                    if free {
                        let u = u.map(f64::from);
                        x = step_zoh(plant, &x, &u, &[0.0; 2], dt, substeps);
                    }
                }
            }
            Ok(None) => {}
            Err(exit) => {
                if let Some(reason) = exit.stop_reason() {
                    let _ = link.send(&Message::Stop { reason }, "while sending Stop");
                }
                return Ok(Served { ticks, exit });
            }
        }
    }
}
