//! A simulated board in rig mode: the firmware runtime and a simulated rig behind a serial
//! port, the stand-in for a NUCLEO driving a real rig (`twinrotor-sim sim-board`, the tests of
//! `twinrotor-sim board` and `board check`).
//!
//! ```text
//! host (`board`) ── Measurement{seq, reference} ──► runtime session (counts ignored)
//!                                                   rig encoders → LinkSensor → ControlLoop
//!                ◄── Command{seq, u, faults, angle} ─ plant steps one period with u
//! ```
//!
//! What it shares with the NUCLEO's rig build: the runtime session (handshake, arming,
//! failsafe, check pulses, sensor path, controller), the protocol, and that the counts of the
//! measurements are ignored in favour of the rig's own encoders. What differs: it ticks once
//! per measurement it receives (the NUCLEO ticks on TIM5 and uses the latest reference), so
//! its answers do not depend on the host's timing; its rig is a plant model ([`SimRig`]),
//! stepped one period per tick with the tick's command (zero when the motors are off). A rig
//! with `[stops]` rests on them by itself; one without is held at rest until the board first
//! drives a motor (armed, or a check pulse: standing in for the stop that the model lacks, its
//! beam would fall before the host arms).
//!
//! The rig need not be the one the firmware was built for: [`SimRig::wired`] is a rig whose
//! motors and encoders differ from the firmware's rig file (the bring-up check's faults).

use std::time::{Duration, Instant};

use twinrotor_link::{Faults, Message};
use twinrotor_plant::{Encoders, Motors, Plant};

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

/// The simulated rig: a plant model, its encoders and how its motors are wired relative to
/// what the firmware believes.
#[derive(Clone, Copy, Debug)]
pub struct SimRig<const N: usize, P> {
    /// The rig's physics (its dead band and stops included).
    pub plant: P,
    /// Its state at power-up, at rest.
    pub x0: [f64; N],
    /// Its encoders: the counts its counters hold ([`Encoders::counts`]).
    pub encoders: Encoders,
    /// Per motor: wired the other way round than the firmware's rig file says, so the motor
    /// turns the other way for the firmware's command.
    pub motor_flipped: [bool; 2],
}

impl<const N: usize, P: Plant<N>> SimRig<N, P> {
    /// The rig the firmware was built for: `plant` from `x0`, its own encoders, its motors as
    /// the firmware drives them.
    pub fn new(plant: P, x0: [f64; N]) -> Self {
        Self {
            encoders: plant.encoders(),
            plant,
            x0,
            motor_flipped: [false; 2],
        }
    }

    /// `plant` (the true rig, from `x0`) behind a firmware that believes the motor wiring
    /// `believed_reversed` while the rig's is `true_reversed` (`[actuator] reversed` of the two
    /// rig files): a motor whose two differ turns the other way.
    pub fn wired(
        plant: P,
        x0: [f64; N],
        believed_reversed: [bool; 2],
        true_reversed: [bool; 2],
    ) -> Self {
        Self {
            motor_flipped: [0, 1].map(|i| believed_reversed[i] != true_reversed[i]),
            ..Self::new(plant, x0)
        }
    }

    /// The plant input of the firmware's command `u`: the flipped motors' negated.
    fn input(&self, u: [f32; 2]) -> [f64; 2] {
        [0, 1].map(|i| {
            let u = f64::from(u[i]);
            if self.motor_flipped[i] { -u } else { u }
        })
    }
}

/// Whether the board drives a motor with the command of this answer: armed, or in a check
/// pulse (flagged `CHECK`, or any non-zero command).
fn drives(u: [f32; 2], faults: Faults) -> bool {
    let off = faults.contains(Faults::DISARMED) || faults.contains(Faults::FAILSAFE);
    !off || faults.contains(Faults::CHECK) || u.iter().any(|v| *v != 0.0)
}

/// The firmware runtime and the simulated rig it drives, one control period per measurement.
pub struct SimBoard<const N: usize, P> {
    runtime: HostRuntime,
    rig: SimRig<N, P>,
    dt: f64,
    substeps: u32,
    x: [f64; N],
    /// The rig's motors (their lag behind the command).
    motors: Motors,
    /// Stepped: from the start on a rig with stops (it rests on them by itself), else once a
    /// motor first runs (held where it powered up until then).
    live: bool,
    ticks: usize,
}

impl<const N: usize, P: Plant<N>> SimBoard<N, P> {
    /// `runtime` as the firmware, `rig` as the rig (period `dt`, `substeps` RK4 steps per
    /// period), the rig at rest.
    pub fn new(runtime: HostRuntime, rig: SimRig<N, P>, dt: f64, substeps: u32) -> Self {
        Self {
            runtime,
            x: rig.x0,
            motors: Motors::AT_REST,
            live: rig.plant.stops().any(),
            rig,
            dt,
            substeps,
            ticks: 0,
        }
    }

    /// The firmware's `Hello`.
    pub fn hello(&self) -> Message {
        self.runtime.hello()
    }

    /// Measurements answered so far.
    pub fn ticks(&self) -> usize {
        self.ticks
    }

    /// The board's answer to one frame from the host (`Ok(None)`: none; `Err`: the session
    /// ends): the rig's encoders are read, and after a measurement's answer the rig moves one
    /// period with its command.
    pub fn answer(
        &mut self,
        frame: Result<Message, twinrotor_link::LinkError>,
    ) -> Result<Option<Message>, twinrotor_runtime::Exit> {
        let rig = &self.rig;
        let counts = rig.encoders.counts(rig.plant.angles(&self.x));
        let reply = self.runtime.respond_rig(frame, counts)?;
        if let Some(Message::Command { u, faults, .. }) = reply {
            self.ticks += 1;
            self.live |= drives(u, faults);
            if self.live {
                let u = rig.input(u);
                self.x =
                    self.motors
                        .step(&rig.plant, &self.x, &u, &[0.0; 2], self.dt, self.substeps);
            }
        }
        Ok(reply)
    }
}

/// Serve one session of `board` on `port`. Ends on the host's `Stop`, on a fatal protocol
/// error, when the link closes, or after `idle` without a byte.
pub fn serve<const N: usize, P: Plant<N>, T: Port>(
    port: T,
    board: &mut SimBoard<N, P>,
    idle: Duration,
) -> Result<Served, PilError> {
    let mut link = FrameLink::new(port);
    let mut answered = false;
    let mut last_byte = Instant::now();
    link.send(&board.hello(), "while sending Hello")?;
    loop {
        let frame = match link.recv(HELLO_REPEAT, "while waiting for the host") {
            Ok(msg) => Ok(msg),
            Err(PilError::Frame { error, .. }) => Err(error),
            Err(PilError::Timeout { .. }) => {
                if last_byte.elapsed() >= idle {
                    return Ok(Served {
                        ticks: board.ticks(),
                        exit: twinrotor_runtime::Exit::Idle,
                    });
                }
                if !answered {
                    link.send(&board.hello(), "while repeating Hello")?;
                }
                continue;
            }
            Err(PilError::Closed { .. }) => {
                return Ok(Served {
                    ticks: board.ticks(),
                    exit: twinrotor_runtime::Exit::Idle,
                });
            }
            Err(other) => return Err(other),
        };
        answered = true;
        last_byte = Instant::now();
        match board.answer(frame) {
            Ok(Some(reply)) => link.send(&reply, "while answering the host")?,
            Ok(None) => {}
            Err(exit) => {
                if let Some(reason) = exit.stop_reason() {
                    let _ = link.send(&Message::Stop { reason }, "while sending Stop");
                }
                return Ok(Served {
                    ticks: board.ticks(),
                    exit,
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_motor_wired_the_other_way_turns_the_other_way() {
        let trms = twinrotor_rig::papers::taskin_trms();
        let rig = SimRig::wired(trms, [0.0; 4], [false, true], [true, true]);
        assert_eq!(rig.motor_flipped, [true, false]);
        assert_eq!(rig.input([2.0, -3.0]), [-2.0, -3.0]);
        assert_eq!(SimRig::new(trms, [0.0; 4]).input([2.0, -3.0]), [2.0, -3.0]);
    }

    #[test]
    fn the_rig_moves_once_a_motor_runs() {
        let off = Faults::DISARMED;
        assert!(!drives([0.0; 2], off));
        assert!(!drives([0.0; 2], Faults::FAILSAFE | Faults::DISARMED));
        assert!(drives([0.0; 2], Faults::NONE)); // armed, commanding zero
        assert!(drives([0.1, 0.0], off));
        assert!(drives([0.0; 2], off | Faults::CHECK));
    }
}
