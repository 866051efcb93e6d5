//! Identification experiments: excitation scenarios (PRBS and chirp; closed loop, a reference
//! through a controller, or open loop, the motor commands given directly) and the open-loop
//! "controller" that plays the commands.
//!
//! `run --scenario NAME --csv LOG.csv` records such an experiment in the format `identify`
//! reads (docs/identification.md).
//!
//! The TRMS experiments keep the pitch below the horizontal. There gravity pulls the beam back
//! (a stable pendulum), while at the horizontal its restoring torque `m g l sin θ` vanishes and
//! above it turns over: the identification replays the logged commands open loop through the
//! model, and a model a few per cent off would drift away from a log recorded at the horizontal,
//! whereas below it the model's error stays bounded. So the closed-loop references move around
//! −0.5 rad (the chirp, which dwells at its extremes, around −0.6 rad), and open loop the pitch motor runs below its hover voltage (≈ 12.4 V) while the
//! yaw motor cancels the pitch motor's mean reaction torque on yaw (`K_yp / K_yy ≈ 0.30`) so
//! that yaw wanders instead of spinning.
//!
//! Open loop on the TRAS the main rotor stays below what lifts the beam over the top (the
//! beam swings between about −0.7 and 0.3 rad), and the tail rotor's mean cancels the main
//! rotor's reaction on the azimuth (`k_vh`), so that the azimuth wanders within about ±2 rad.

use twinrotor_core::{Command, Controller, Measurement, Reference};

use crate::metrics::Window;
use crate::scenario::{PlantKind, Scenario, Start};
use crate::signal::Signal;

/// The excitation scenarios (listed by `twinrotor-sim scenarios` after the papers' ones).
pub fn scenarios() -> Vec<Scenario> {
    let prbs = |amplitude: f64, bit_time: f64, seed: u64| Signal::Prbs {
        amplitude,
        bit_time,
        seed,
    };
    let chirp = |amplitude: f64, f1: f64, sweep: f64| Signal::Chirp {
        amplitude,
        f0: 0.02,
        f1,
        sweep,
    };
    let around = |offset: f64, signal: Signal| Signal::Sum(vec![Signal::Constant(offset), signal]);
    let zero = || [Signal::Constant(0.0), Signal::Constant(0.0)];
    let scenario = |name, description, plant, duration, reference, command| Scenario {
        name,
        description,
        plant,
        duration,
        reference,
        input_disturbance: zero(),
        output_disturbance: zero(),
        windows: [Window {
            start: 0.0,
            end: duration,
            scale: None,
        }; 2],
        command,
        start: Start::Zero,
    };
    vec![
        scenario(
            "trms-prbs",
            "Identification: PRBS references, pitch -0.5 +/- 0.3 rad (1 s bits), yaw +/-0.8 rad (1.5 s bits), 40 s",
            PlantKind::Trms,
            40.0,
            [around(-0.5, prbs(0.3, 1.0, 1)), prbs(0.8, 1.5, 2)],
            None,
        ),
        scenario(
            "trms-chirp",
            "Identification: chirp references 0.02 Hz to 0.5 Hz (pitch -0.6 +/- 0.25 rad) and 0.3 Hz (yaw 0.8 rad), 60 s",
            PlantKind::Trms,
            60.0,
            [around(-0.6, chirp(0.25, 0.5, 60.0)), chirp(0.8, 0.3, 60.0)],
            None,
        ),
        scenario(
            "trms-prbs-open",
            "Identification, open loop: pitch motor 9 +/- 2 V (0.5 s bits), yaw motor -2.7 +/- 3 V (1 s bits), 30 s",
            PlantKind::Trms,
            30.0,
            zero(),
            Some([
                around(9.0, prbs(2.0, 0.5, 3)),
                around(-2.7, prbs(3.0, 1.0, 4)),
            ]),
        ),
        scenario(
            "tras-prbs",
            "Identification: PRBS references, horizontal +/-0.6 rad (4 s bits), vertical +/-0.25 rad (3 s bits), 80 s",
            PlantKind::Tras,
            80.0,
            [prbs(0.6, 4.0, 5), prbs(0.25, 3.0, 6)],
            None,
        ),
        scenario(
            "tras-chirp",
            "Identification: chirp references 0.02 Hz to 0.2 Hz (horizontal 0.6 rad) and 0.3 Hz (vertical 0.25 rad), 100 s",
            PlantKind::Tras,
            100.0,
            [chirp(0.6, 0.2, 100.0), chirp(0.25, 0.3, 100.0)],
            None,
        ),
        scenario(
            "tras-prbs-open",
            "Identification, open loop: tail rotor -0.075 +/- 0.15 (2 s bits), main rotor 0.15 +/- 0.1 (2 s bits), normalised, 60 s",
            PlantKind::Tras,
            60.0,
            zero(),
            Some([
                around(-0.075, prbs(0.15, 2.0, 7)),
                around(0.15, prbs(0.1, 2.0, 8)),
            ]),
        ),
    ]
}

/// Plays a scenario's open-loop commands: at its `k`-th step (time `k·period`) it returns the
/// commands at that time, whatever the measurement. Commands are `f32`, as every controller's.
#[derive(Clone, Debug)]
pub struct OpenLoop {
    command: [Signal; 2],
    period: f64,
    step: u64,
}

impl OpenLoop {
    /// Play `command` at control period `period` s.
    pub fn new(command: [Signal; 2], period: f64) -> Self {
        Self {
            command,
            period,
            step: 0,
        }
    }
}

impl Controller for OpenLoop {
    fn step(&mut self, _: &Reference, _: &Measurement) -> Command {
        // The same time as the simulator's tick (k as f64 · dt), so the commands are the signal's.
        let t = self.step as f64 * self.period;
        self.step += 1;
        Command {
            u: self.command.each_ref().map(|s| s.value(t) as f32),
        }
    }

    fn reset(&mut self) {
        self.step = 0;
    }

    fn period(&self) -> f32 {
        self.period as f32
    }
}
