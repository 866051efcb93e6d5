//! Processor in the loop (the firmware in QEMU) and hardware in the loop (a board on a serial
//! port), against the host plant, in lockstep:
//!
//! ```text
//! host plant ── Measurement{seq, counts, reference} ──► firmware (twinrotor-link frames)
//!            ◄── Command{seq, u, faults, angle} ────── counts → angles → controller → u
//! plant step (ZOH over one period), next seq
//! ```
//!
//! - [`lockstep`]: the plant side, generic over a [`Target`].
//! - [`runtime`]: the firmware runtime itself on the host ([`HostRuntime`]), the bit-exact
//!   prediction of PIL and HIL.
//! - [`qemu`]: QEMU as a child process ([`QemuTarget`]), [`target`]: a link session with any
//!   firmware ([`LinkTarget`]), [`link`]: frames with a deadline on every read.
//! - [`firmware`]: building the `qemu` board ELF.
//!
//! Every wait has a bound; every failure is a [`PilError`] that says what happened, and QEMU is
//! killed on every path out.

pub mod console;
pub mod error;
pub mod exchange;
pub mod firmware;
pub mod link;
pub mod lockstep;
pub mod params;
pub mod pin;
pub mod pipes;
pub mod pulses;
pub mod qemu;
pub mod runtime;
pub mod sim_board;
pub mod stream;
pub mod target;

use std::path::PathBuf;
use std::time::Duration;

use crate::controllers::ArithmeticLabel as _;
use crate::controllers::ControllerPlant as _;
use crate::scenario::PlantDefaults as _;
use twinrotor_link::Faults;
use twinrotor_rig::Rig;

pub use error::PilError;
pub use lockstep::{
    Answer, FaultCounts, Hello, LockstepConfig, LockstepRun, LockstepSummary, Status, Target,
    Timing,
};
pub use qemu::{QemuConfig, QemuPty, QemuTarget, QemuTransport};
pub use runtime::{HostRuntime, config_checksum, firmware_rig, handshake, runtime_rig};
pub use target::{LinkTarget, Timeouts};

use crate::controllers::{self, Arithmetic, ControllerId};
use crate::report::{RunReport, RunSettings, ScenarioMetrics, missing_step_metrics};
use crate::scenario::{self, PlantKind, Scenario};
use crate::tick::{SinkError, Tick, TickSink, Trajectory};
use console::{Console, Silent};

/// A scenario resolved for a controller: the scenario and the lockstep timing.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The controller.
    pub controller: ControllerId,
    /// The scenario.
    pub scenario: Scenario,
    /// Period (the firmware's), run length, substeps.
    pub config: LockstepConfig,
    /// The rig the firmware was built from and the host plant simulates.
    pub rig: Rig,
    /// The controller's number format (the firmware's `fixed` feature for fixed point).
    pub arith: Arithmetic,
    /// Parameter changes at given periods (`--set`), sent just before their period's
    /// measurement.
    pub changes: Vec<params::NamedChange>,
}

impl Plan {
    /// `controller` on scenario `name` (default: the plant's), `duration` s (default: the
    /// scenario's), at the firmware's control period.
    pub fn new(
        controller: ControllerId,
        name: Option<&str>,
        duration: Option<f64>,
    ) -> Result<Self, PilError> {
        Self::on_rig(
            controller,
            name,
            duration,
            crate::rig::paper(controller.plant()),
        )
    }

    /// [`Self::new`] for firmware built from rig file `rig` (`TWINROTOR_RIG`), against the
    /// plant of the same rig.
    pub fn on_rig(
        controller: ControllerId,
        name: Option<&str>,
        duration: Option<f64>,
        rig: Rig,
    ) -> Result<Self, PilError> {
        let plant = controller.plant();
        crate::rig::check_kind(&rig, plant, &format!("rig \"{}\"", rig.name))?;
        let scenario = scenario::find(name.unwrap_or(plant.default_scenario()))?;
        if scenario.command.is_some() {
            return Err(PilError::Config(format!(
                "scenario '{}' is open loop (it gives the motor commands): use `run`",
                scenario.name
            )));
        }
        if scenario.plant != plant {
            return Err(PilError::Config(format!(
                "scenario '{}' is for the {}, but controller '{}' for the {}",
                scenario.name,
                scenario.plant.name(),
                controller.name(),
                plant.name()
            )));
        }
        let dt = rig.control.period_s;
        let duration = duration.unwrap_or(scenario.duration);
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(PilError::Config(format!(
                "duration must be finite and >= 0, got {duration}"
            )));
        }
        let periods = duration / dt;
        if periods > crate::sim::MAX_TICKS {
            return Err(PilError::Config(format!(
                "{periods:.3e} control periods (duration / dt) exceed the maximum {:e}: \
                 use a shorter run",
                crate::sim::MAX_TICKS
            )));
        }
        Ok(Self {
            controller,
            scenario,
            config: LockstepConfig {
                dt,
                duration,
                substeps: 1,
            },
            rig,
            arith: Arithmetic::F32,
            changes: Vec::new(),
        })
    }

    /// The same plan with the controller in number format `arith`; an error if the controller
    /// cannot be built from the plan's rig in that format.
    pub fn with_arith(mut self, arith: Arithmetic) -> Result<Self, PilError> {
        controllers::build_arith(self.controller, arith, &self.rig, self.rig.control.period_s)?;
        self.arith = arith;
        Ok(self)
    }

    /// Run the plan against `target`, recording every period; the report has the same
    /// metrics as `run`.
    pub fn run(&self, target: &mut dyn Target) -> Result<(RunReport, LockstepRun), PilError> {
        self.run_observed(target, &mut |_| {})
    }

    /// [`Plan::run`], telling `progress` how many periods are done as it goes (for a progress
    /// bar; see [`lockstep::run_lockstep_into`]).
    pub fn run_observed(
        &self,
        target: &mut dyn Target,
        progress: &mut dyn FnMut(usize),
    ) -> Result<(RunReport, LockstepRun), PilError> {
        let n = self.config.ticks();
        let mut trajectory = Trajectory::with_capacity(n);
        let mut answers = Vec::with_capacity(n);
        let (report, summary) =
            self.run_into(target, &mut Silent, progress, &mut |tick, answer| {
                trajectory.record(tick)?;
                answers.push(*answer);
                Ok(())
            })?;
        let run = LockstepRun {
            hello: summary.hello,
            trajectory,
            answers,
            timing: summary.timing,
        };
        Ok((report, run))
    }

    /// [`Plan::run_observed`] without the recording: each period goes to `sink` as it happens
    /// (the tick as `run` records it and the target's answer; a CSV writer, a plot recorder)
    /// and the metrics are computed while it runs, so memory stays constant for any run
    /// length. An error of `sink` ends the run.
    pub fn run_into(
        &self,
        target: &mut dyn Target,
        console: &mut dyn Console,
        progress: &mut dyn FnMut(usize),
        sink: &mut dyn FnMut(&Tick, &Answer) -> Result<(), SinkError>,
    ) -> Result<(RunReport, LockstepSummary), PilError> {
        let handshake = handshake(self.controller, self.arith, &self.rig)?;
        let plant = self.controller.plant();
        let mut metrics = ScenarioMetrics::new(&self.scenario);
        let mut both = |tick: &Tick, answer: &Answer| {
            metrics.record(tick)?;
            sink(tick, answer)
        };
        let start = self.scenario.start;
        let summary = match plant {
            PlantKind::Trms => {
                let trms = crate::rig::trms(&self.rig)?;
                lockstep::run_lockstep_into(
                    &trms,
                    start.state(&trms),
                    &self.scenario,
                    &self.config,
                    &handshake,
                    &self.changes,
                    console,
                    target,
                    progress,
                    &mut both,
                )?
            }
            PlantKind::Tras => {
                let tras = crate::rig::tras(&self.rig, false)?;
                lockstep::run_lockstep_into(
                    &tras,
                    start.state(&tras),
                    &self.scenario,
                    &self.config,
                    &handshake,
                    &self.changes,
                    console,
                    target,
                    progress,
                    &mut both,
                )?
            }
        };
        let axes = metrics.finish();
        let report = RunReport {
            plant,
            controller: self.arith.label(self.controller.name()),
            scenario: self.scenario.name.into(),
            dt: self.config.dt,
            // A run the console stopped early reports the time it ran.
            duration: if summary.periods < self.config.ticks() {
                summary.periods.saturating_sub(1) as f64 * self.config.dt
            } else {
                self.config.duration
            },
            axes,
            // The firmware reads encoder counts: its angles are always quantised.
            settings: RunSettings {
                substeps: self.config.substeps,
                noise_std: 0.0,
                seed: 0,
                quantise: true,
                decoupled: false,
                start,
            },
            missing_step_metrics: missing_step_metrics(&self.scenario, &axes),
        };
        Ok((report, summary))
    }

    /// The same run with the firmware runtime on the host (the prediction of PIL and HIL).
    pub fn run_reference(&self) -> Result<(RunReport, LockstepRun), PilError> {
        self.run(&mut HostRuntime::for_rig_arith(
            self.controller,
            self.arith,
            &self.rig,
        )?)
    }

    /// The same run with the firmware in QEMU: `firmware` is the ELF (built for the `qemu`
    /// board, `qemu.board`'s target, this controller and number format if `None`).
    pub fn run_qemu(
        &self,
        firmware: Option<PathBuf>,
        qemu: &QemuConfig,
    ) -> Result<(RunReport, LockstepRun), PilError> {
        let mut target = self.start_qemu(firmware, qemu)?;
        self.run(&mut target)
    }

    /// [`Plan::run_qemu`] with a progress observer and each period to `sink` instead of
    /// recorded (see [`Plan::run_into`]).
    pub fn run_qemu_into(
        &self,
        firmware: Option<PathBuf>,
        qemu: &QemuConfig,
        console: &mut dyn Console,
        progress: &mut dyn FnMut(usize),
        sink: &mut dyn FnMut(&Tick, &Answer) -> Result<(), SinkError>,
    ) -> Result<(RunReport, LockstepSummary), PilError> {
        let mut target = self.start_qemu(firmware, qemu)?;
        self.run_into(&mut target, console, progress, sink)
    }

    /// QEMU started with `firmware` (built first if `None`).
    fn start_qemu(
        &self,
        firmware: Option<PathBuf>,
        qemu: &QemuConfig,
    ) -> Result<QemuTarget, PilError> {
        let elf = match firmware {
            Some(elf) => elf,
            None => {
                // Fail on a missing QEMU before a minute of firmware build.
                qemu::probe(&qemu.program)?;
                firmware::build_qemu_firmware_for(
                    self.controller,
                    self.arith,
                    qemu.board,
                    &self.rig,
                )?
            }
        };
        QemuTarget::start(qemu, &elf)
    }

    /// The same run with a board on serial port `port` at `baud`.
    pub fn run_serial(
        &self,
        port: &str,
        baud: u32,
        timeouts: Timeouts,
    ) -> Result<(RunReport, LockstepRun), PilError> {
        let mut target = open_serial(port, baud, timeouts)?;
        self.run(&mut target).map_err(|e| no_hello(e, port))
    }

    /// The run with the board behind `target` (from [`open_serial`] on `port`), with a
    /// progress observer and each period to `sink` instead of recorded (see
    /// [`Plan::run_into`]).
    pub fn run_serial_into(
        &self,
        target: &mut LinkTarget<Box<dyn serialport::SerialPort>>,
        port: &str,
        console: &mut dyn Console,
        progress: &mut dyn FnMut(usize),
        sink: &mut dyn FnMut(&Tick, &Answer) -> Result<(), SinkError>,
    ) -> Result<(RunReport, LockstepSummary), PilError> {
        self.run_into(target, console, progress, sink)
            .map_err(|e| no_hello(e, port))
    }
}

/// The board on serial port `port` at `baud` as a lockstep target; the error says why the port
/// did not open.
pub fn open_serial(
    port: &str,
    baud: u32,
    timeouts: Timeouts,
) -> Result<LinkTarget<Box<dyn serialport::SerialPort>>, PilError> {
    let serial = serialport::new(port, baud)
        .timeout(Duration::from_millis(100))
        .open()
        .map_err(|e| {
            PilError::io(
                format!("opening serial port {port} at {baud} Bd"),
                std::io::Error::from(e),
            )
        })?;
    Ok(LinkTarget::new(serial, timeouts, false))
}

/// A missing `Hello` on a serial port, with what to check.
fn no_hello(e: PilError, port: &str) -> PilError {
    match e {
        PilError::Timeout { what, after } if what.contains("Hello") => PilError::Timeout {
            what: format!(
                "{what} on {port}: the board did not answer (check the port, the baud rate \
                 and that the firmware was built with --features stm32f4,hil)"
            ),
            after,
        },
        other => other,
    }
}

/// One line on the timing and the faults of a lockstep run, for stderr.
pub fn summary(run: &LockstepRun) -> String {
    summary_of(&run.timing, &FaultCounts::of(&run.answers))
}

/// [`summary`] from a run's timing and fault counts (a [`LockstepSummary`]'s).
pub fn summary_of(t: &Timing, faults: &FaultCounts) -> String {
    let mut s = format!(
        "{} periods in {:.2} s wall; round trip mean {:.3} ms, p99 {:.3} ms, max {:.3} ms",
        thousands(t.exchanges),
        t.wall_s,
        t.mean_round_trip_s * 1e3,
        t.p99_round_trip_s * 1e3,
        t.max_round_trip_s * 1e3
    );
    if let Some(flags) = flags_text(faults) {
        s += "; firmware flags: ";
        s += &flags;
    }
    s
}

/// The fault flags of a run by name with their counts ("SATURATED on 10,883 periods, LINK on
/// 1 periods"); `None` if no answer carried a flag.
pub fn flag_summary(answers: &[Answer]) -> Option<String> {
    flags_text(&FaultCounts::of(answers))
}

/// [`flag_summary`] from counted flags.
pub fn flags_text(counts: &FaultCounts) -> Option<String> {
    let flags = named_counts(counts);
    (!flags.is_empty()).then(|| {
        flags
            .iter()
            .map(|(name, n)| format!("{name} on {} periods", thousands(*n)))
            .collect::<Vec<_>>()
            .join(", ")
    })
}

/// How many answers carry each fault flag, by name, in bit order (flags that never occur left
/// out; bits the host does not know are named by their value, e.g. `0x80`).
pub fn fault_counts(answers: &[Answer]) -> Vec<(String, usize)> {
    named_counts(&FaultCounts::of(answers))
}

/// [`fault_counts`] from counted flags.
pub fn named_counts(counts: &FaultCounts) -> Vec<(String, usize)> {
    (0..8)
        .filter_map(|bit| {
            let flag = Faults::from_bits(1 << bit);
            let n = counts.per_bit[bit];
            let name = Faults::NAMED.iter().find(|(f, _)| *f == flag).map_or_else(
                || format!("{:#04x}", flag.bits()),
                |(_, name)| (*name).into(),
            );
            (n > 0).then_some((name, n))
        })
        .collect()
}

/// `n` with a comma between groups of three digits (10,883).
pub fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests;
