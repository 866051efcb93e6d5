//! What passes between the host and a firmware in one run, whatever carries it (the
//! runtime in memory, QEMU, a board): its `Hello`, its answers, its arming state, one
//! answered period of telemetry, and the [`Target`] that answers.

use twinrotor_link::{ArmState, ControllerId, Faults, Message, StatusReason};

use super::error::PilError;

/// What the firmware announces in `Hello`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Hello {
    /// Its protocol version.
    pub protocol_version: u16,
    /// The controller it runs.
    pub controller: ControllerId,
    /// Its control period, µs.
    pub period_us: u32,
}

/// The firmware's answer to one measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Answer {
    /// Motor commands, plant input units.
    pub u: [f32; 2],
    /// Fault flags it reported.
    pub faults: Faults,
    /// The angles it measured (from the counts, or a rig's encoders), rad; NaN if unread.
    pub angle: [f32; 2],
}

/// Whatever computes commands from measurement frames.
pub trait Target {
    /// Wait for the target's `Hello`.
    fn start(&mut self) -> Result<Hello, PilError>;
    /// Send one `Measurement` and return the `Command` that answers it (same `seq`).
    fn exchange(&mut self, measurement: &Message) -> Result<Answer, PilError>;
    /// Send an `Arm` or `Disarm` and return the `Status` that answers it.
    fn request(&mut self, request: &Message) -> Result<Status, PilError>;
    /// End the run (send `Stop`, wait for the target to finish).
    fn finish(&mut self) -> Result<(), PilError>;
    /// Send a parameter request (`ParamList` or `ParamSet`) and return its answer
    /// (`ParamInfo`, `ParamAck` or `ParamRefused`; `crate::pil::params`).
    fn param(&mut self, request: &Message) -> Result<Message, PilError>;
}

/// The firmware's arming state, as its `Status` reports it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Status {
    /// The state.
    pub state: ArmState,
    /// Why.
    pub reason: StatusReason,
    /// Valid readings in a row.
    pub valid_readings: u16,
}

/// One answered period of a board run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Telemetry {
    /// Period index from the start of the scenario (0 = t 0).
    pub period: usize,
    /// Scenario time of the reference the board answered, s.
    pub t: f64,
    /// Reference angle and rate sent for this period, rad and rad/s (as sent, f32).
    pub reference: [(f32, f32); 2],
    /// The board's answer: command, fault flags, measured angles.
    pub answer: Answer,
    /// The board's configuration checksum when it answered: its parameter table's after
    /// every change it acknowledged before this period (the board answers in order), so each
    /// change shows in the telemetry from the period it took effect.
    pub checksum: u32,
}

impl Telemetry {
    /// The arming state the answer's flags report.
    pub fn state(&self) -> ArmState {
        if self.answer.faults.contains(Faults::FAILSAFE) {
            ArmState::Failsafe
        } else if self.answer.faults.contains(Faults::CHECK) {
            ArmState::Checking
        } else if self.answer.faults.contains(Faults::DISARMED) {
            ArmState::Disarmed
        } else {
            ArmState::Armed
        }
    }
}

/// The lower-case name of an arming state (CSV, summary).
pub fn state_name(state: ArmState) -> &'static str {
    match state {
        ArmState::Disarmed => "disarmed",
        ArmState::Armed => "armed",
        ArmState::Failsafe => "failsafe",
        ArmState::Checking => "checking",
    }
}

/// The fault flags of `faults` by name, `|`-separated (unknown bits by value).
pub fn flag_names(faults: Faults) -> String {
    (0..8)
        .map(|bit| Faults::from_bits(1 << bit))
        .filter(|flag| faults.contains(*flag))
        .map(|flag| {
            Faults::NAMED
                .iter()
                .find(|(f, _)| *f == flag)
                .map_or_else(|| format!("{:#04x}", flag.bits()), |(_, n)| (*n).into())
        })
        .collect::<Vec<_>>()
        .join("|")
}
