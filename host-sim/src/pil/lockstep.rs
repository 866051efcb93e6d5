//! The plant side of the loop, one measurement/command exchange per control period:
//!
//! ```text
//! tick k: plant state ─► angles (+ output disturbance) ─► encoder counts ─► Measurement{k}
//!         ◄── Command{k} from the target (firmware in QEMU, a board, or the runtime on the host)
//!         plant integrates over [t_k, t_k + dt) with u_k held (ZOH, as in `sim::simulate`)
//! ```
//!
//! The target only ever sees integer counts, so it must turn them into angles and rates itself,
//! exactly as firmware reading timers in encoder mode does.
//!
//! Before tick 0 the target is armed: the host sends the measurement of tick 0 (the plant at
//! rest, not stepped) and an `Arm` after each, until the firmware has seen enough valid
//! readings and arms; those answers (zero, flagged `DISARMED`) are not part of the run. Arming
//! resets the controller, so the run's first command is its first step, as in `run`.

use std::time::{Duration, Instant};

use twinrotor_link::{ArmState, ControllerId, Faults, Message, PROTOCOL_VERSION, StatusReason};
use twinrotor_plant::{Motors, Plant};
use twinrotor_runtime::Handshake;

use super::console::{Console, Notice, Request, Schedule};
use super::error::PilError;
use super::exchange::Telemetry;
pub use super::exchange::{Answer, Hello, Status, Target};
use super::params::{self, NamedChange};
use crate::scenario::Scenario;
use crate::tick::{SinkError, Tick, Trajectory};

/// Measurements offered before giving up on arming (the firmware needs far fewer).
pub const MAX_ARMING_READINGS: u32 = 1_000;

/// Arm `target` with `handshake`: send `measurement` (with sequence numbers from 0) and an
/// `Arm` after each until the firmware arms; the sequence number of the first tick after.
pub fn arm(
    target: &mut dyn Target,
    handshake: &Handshake,
    measurement: impl Fn(u32) -> Message,
) -> Result<u32, PilError> {
    for seq in 0..MAX_ARMING_READINGS {
        target.exchange(&measurement(seq))?;
        let status = target.request(&handshake.arm_request())?;
        match (status.state, status.reason) {
            (ArmState::Armed, _) => return Ok(seq + 1),
            (ArmState::Disarmed, StatusReason::NOT_ENOUGH_READINGS) => {}
            (state, StatusReason::CHECKSUM_MISMATCH) => {
                return Err(PilError::Protocol(format!(
                    "the firmware refused to arm: {} (state {state:?}): it was built from another \
                     rig file, other gains or another number format (f32 or fixed point, \
                     `--arith`) than the host predicts; rebuild or reflash it for this \
                     controller, rig and number format",
                    StatusReason::CHECKSUM_MISMATCH.as_str()
                )));
            }
            (state, reason) => {
                return Err(PilError::Protocol(format!(
                    "the firmware refused to arm: {} (state {state:?}); rebuild or reflash it for \
                     this controller and rig",
                    reason.as_str()
                )));
            }
        }
    }
    Err(PilError::Protocol(format!(
        "the firmware did not arm after {MAX_ARMING_READINGS} valid readings"
    )))
}

/// The timing of the exchanges of one run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timing {
    /// Number of exchanges.
    pub exchanges: usize,
    /// Wall time of the whole lockstep loop (plant steps included), s.
    pub wall_s: f64,
    /// Mean round trip (send measurement → command decoded), s.
    pub mean_round_trip_s: f64,
    /// 99th percentile round trip, s.
    pub p99_round_trip_s: f64,
    /// Longest round trip, s.
    pub max_round_trip_s: f64,
}

/// The round trips of a run of a known number of exchanges, in memory for the slowest 1 %
/// only (the 99th percentile is the fastest of them): 8 bytes per 100 periods.
#[derive(Clone, Debug)]
struct RoundTrips {
    n: usize,
    sum_ns: u128,
    max_ns: u64,
    /// The slowest `keep` round trips seen, ns, fastest on top.
    slowest: std::collections::BinaryHeap<std::cmp::Reverse<u64>>,
    keep: usize,
}

impl RoundTrips {
    /// Room for the statistics of `expected` exchanges.
    fn new(expected: usize) -> Self {
        // Sorted ascending, the 99th percentile is at index p = min(n·99/100, n − 1): the
        // (n − p)-th slowest.
        let keep = expected - (expected * 99 / 100).min(expected.saturating_sub(1));
        Self {
            n: 0,
            sum_ns: 0,
            max_ns: 0,
            slowest: std::collections::BinaryHeap::with_capacity(keep + 1),
            keep,
        }
    }

    fn push(&mut self, d: Duration) {
        let ns = u64::try_from(d.as_nanos()).unwrap_or(u64::MAX);
        self.n += 1;
        self.sum_ns += u128::from(ns);
        self.max_ns = self.max_ns.max(ns);
        self.slowest.push(std::cmp::Reverse(ns));
        if self.slowest.len() > self.keep {
            self.slowest.pop();
        }
    }

    fn timing(&self, wall: Duration) -> Timing {
        let secs = |ns: u64| ns as f64 * 1e-9;
        Timing {
            exchanges: self.n,
            wall_s: wall.as_secs_f64(),
            mean_round_trip_s: if self.n == 0 {
                0.0
            } else {
                self.sum_ns as f64 * 1e-9 / self.n as f64
            },
            p99_round_trip_s: self.slowest.peek().map_or(0.0, |r| secs(r.0)),
            max_round_trip_s: secs(self.max_ns),
        }
    }
}

/// How many answers of a run carried each fault flag (bit 0 to 7), counted as they come.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FaultCounts {
    /// Answers with flag bit `i` set, per bit.
    pub per_bit: [usize; 8],
    /// Answers with any flag set.
    pub flagged: usize,
    /// The union of the flags.
    pub all: Faults,
}

impl FaultCounts {
    /// The counts of `answers`.
    pub fn of(answers: &[Answer]) -> Self {
        let mut counts = Self::default();
        answers.iter().for_each(|a| counts.add(a.faults));
        counts
    }

    /// Count one answer's flags.
    pub fn add(&mut self, faults: Faults) {
        for (bit, n) in self.per_bit.iter_mut().enumerate() {
            if faults.contains(Faults::from_bits(1 << bit)) {
                *n += 1;
            }
        }
        if !faults.is_empty() {
            self.flagged += 1;
            self.all |= faults;
        }
    }
}

/// A lockstep run whose periods went to a sink as they happened: what is kept of it.
#[derive(Clone, Debug, PartialEq)]
pub struct LockstepSummary {
    /// The target's `Hello`.
    pub hello: Hello,
    /// Periods run (one exchange each; fewer than planned if the console stopped the run).
    pub periods: usize,
    /// Fault flags of the answers.
    pub faults: FaultCounts,
    /// Round-trip statistics.
    pub timing: Timing,
}

/// A finished lockstep run.
#[derive(Clone, Debug, PartialEq)]
pub struct LockstepRun {
    /// The target's `Hello`.
    pub hello: Hello,
    /// Recorded run (one row per control period, as `sim::simulate` records it).
    pub trajectory: Trajectory,
    /// The target's answers, one per period, bit for bit.
    pub answers: Vec<Answer>,
    /// Round-trip statistics.
    pub timing: Timing,
}

impl LockstepRun {
    /// Periods on which the target reported any fault flag, and the union of the flags.
    pub fn faults(&self) -> (usize, Faults) {
        self.answers
            .iter()
            .filter(|a| !a.faults.is_empty())
            .fold((0, Faults::NONE), |(n, all), a| (n + 1, all | a.faults))
    }
}

/// Time and control period of one lockstep run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LockstepConfig {
    /// Control period, s (must equal the target's).
    pub dt: f64,
    /// Run length, s.
    pub duration: f64,
    /// RK4 steps per period.
    pub substeps: u32,
}

impl LockstepConfig {
    /// Number of periods (`t = 0, dt, …, duration`).
    pub fn ticks(&self) -> usize {
        (self.duration / self.dt).round() as usize + 1
    }
}

/// Check the target's `Hello` against what this run needs.
pub fn check_hello(hello: &Hello, expected: ControllerId, dt: f64) -> Result<(), PilError> {
    if hello.protocol_version != PROTOCOL_VERSION {
        return Err(PilError::Protocol(format!(
            "the firmware speaks protocol version {}, this host {PROTOCOL_VERSION}: rebuild one of them",
            hello.protocol_version
        )));
    }
    if hello.controller != expected {
        return Err(PilError::Protocol(format!(
            "the firmware runs the {:?} controller, not {expected:?}: flash/build it with that controller",
            hello.controller
        )));
    }
    let period_us = (dt * 1e6).round();
    if f64::from(hello.period_us) != period_us {
        return Err(PilError::Protocol(format!(
            "the firmware's control period is {} µs, the run's {period_us} µs",
            hello.period_us
        )));
    }
    Ok(())
}

/// Periods between two calls of a run's progress observer.
pub const PROGRESS_EVERY: usize = 250;

/// Run `scenario` on `plant` (from `x0`) against `target`, one exchange per period, after
/// arming it with `handshake`; `progress` gets the number of periods done every
/// [`PROGRESS_EVERY`] periods and at the end. Each period goes to `sink` as it happens (the
/// tick as `run` records it, its measured angle the controlled one, and the target's answer):
/// nothing is recorded here, so memory stays constant for any run length (the round-trip
/// percentile keeps the slowest 1 % of the round trips, 8 bytes per 100 periods). An error of
/// `sink` ends the run. Each of `changes` (`--set`) is sent as a `ParamSet` just before the
/// measurement of its period, its name resolved against the target's table first; a refused
/// change ends the run. `console` (the live view, the telemetry stream) is asked for its
/// requests before each period (arm, disarm, parameter changes, whose refusals it is told;
/// stop ends the run early: the summary counts the periods run) and told every period.
#[allow(clippy::too_many_arguments)]
pub fn run_lockstep_into<const N: usize, P: Plant<N>>(
    plant: &P,
    x0: [f64; N],
    scenario: &Scenario,
    config: &LockstepConfig,
    handshake: &Handshake,
    changes: &[NamedChange],
    console: &mut dyn Console,
    target: &mut dyn Target,
    progress: &mut dyn FnMut(usize),
    sink: &mut dyn FnMut(&Tick, &Answer) -> Result<(), SinkError>,
) -> Result<LockstepSummary, PilError> {
    let hello = target.start()?;
    check_hello(&hello, handshake.controller, config.dt)?;
    let table = if changes.is_empty() {
        Vec::new()
    } else {
        params::read_table(target)?
    };
    let mut schedule = Schedule::new(params::resolve(&table, changes)?);
    let n = config.ticks();
    let encoders = plant.encoders();
    let measurement_at = |seq: u32, t: f64, x: &[f64; N]| {
        let true_angle = plant.angles(x);
        let r = scenario.reference_at(t);
        let d_out = scenario.output_disturbance_at(t);
        let angle = [true_angle[0] + d_out[0], true_angle[1] + d_out[1]];
        let message = Message::Measurement {
            seq,
            time_us: (t * 1e6).round() as u64,
            counts: encoders.counts(angle),
            reference: r.map(|(angle, _)| angle as f32),
            reference_rate: r.map(|(_, rate)| rate as f32),
        };
        (message, r, angle)
    };
    let first_seq = arm(target, handshake, |seq| measurement_at(seq, 0.0, &x0).0)?;
    let mut x = x0;
    let mut motors = Motors::AT_REST;
    let mut faults = FaultCounts::default();
    let mut round_trips = RoundTrips::new(n);
    // The checksum the next `Arm` carries: the table's after each accepted change.
    let mut checksum = handshake.config_checksum;
    let mut periods = n;
    let started = Instant::now();
    'run: for k in 0..n {
        let t = k as f64 * config.dt;
        let rate = plant.rates(&x);
        let (measurement, r, angle) = measurement_at(first_seq.wrapping_add(k as u32), t, &x);
        // The `--set` schedule's requests first (a refusal ends the run), then the console's
        // (told of a refusal, like every answer).
        while let Some((request, scheduled)) = schedule
            .next_request(k)
            .map(|r| (r, true))
            .or_else(|| console.next_request(k).map(|r| (r, false)))
        {
            let notice = match request {
                Request::Stop => {
                    periods = k;
                    break 'run;
                }
                Request::Arm => {
                    let arm = Handshake::new(handshake.controller, handshake.period_us, checksum);
                    Notice::Status(target.request(&arm.arm_request())?)
                }
                Request::Disarm => Notice::Status(target.request(&Message::Disarm)?),
                Request::Set { index, value } => params::set(target, index, value)?,
            };
            match (notice, request) {
                (Notice::Refused { reason, .. }, Request::Set { index, value }) if scheduled => {
                    let name = table.iter().find(|p| p.index == index).map(|p| &p.name);
                    return Err(PilError::Config(format!(
                        "the firmware refused --set {k}:{}={value}: {}",
                        name.map_or("?", |n| n.as_str()),
                        reason.as_str()
                    )));
                }
                (Notice::Accepted { checksum: c, .. }, _) => checksum = c,
                _ => {}
            }
            console.notice(&notice);
        }
        let sent = Instant::now();
        let answer = target.exchange(&measurement)?;
        round_trips.push(sent.elapsed());
        let u = answer.u.map(f64::from);
        faults.add(answer.faults);
        let tick = Tick {
            t,
            reference: r,
            angle,
            rate,
            command: u,
            measured: angle,
        };
        sink(&tick, &answer)?;
        console.telemetry(&Telemetry {
            period: k,
            t,
            reference: r.map(|(angle, rate)| (angle as f32, rate as f32)),
            answer,
            checksum,
        });
        let d = scenario.input_disturbance_at(t);
        x = motors.step(plant, &x, &u, &d, config.dt, config.substeps);
        if (k + 1) % PROGRESS_EVERY == 0 {
            progress(k + 1);
        }
    }
    progress(periods);
    let wall = started.elapsed();
    target.finish()?;
    Ok(LockstepSummary {
        hello,
        periods,
        faults,
        timing: round_trips.timing(wall),
    })
}

/// Where two answer sequences first differ: the period and both answers (`None` past the end
/// of the shorter one).
pub type Difference = (usize, Option<Answer>, Option<Answer>);

/// Two answers equal in every bit.
fn same(a: &Answer, b: &Answer) -> bool {
    a.u.map(f32::to_bits) == b.u.map(f32::to_bits)
        && a.faults == b.faults
        && a.angle.map(f32::to_bits) == b.angle.map(f32::to_bits)
}

/// The first period where two answer sequences differ in any bit (or in length), with both
/// answers (`None` past the end of the shorter one).
pub fn first_difference(got: &[Answer], want: &[Answer]) -> Option<Difference> {
    let mut comparison = Comparison::default();
    for k in 0..got.len().max(want.len()) {
        comparison.add(got.get(k).copied(), want.get(k).copied());
    }
    comparison.first_difference()
}

/// [`first_difference`] of two sequences that arrive period by period (constant memory).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Comparison {
    compared: usize,
    first: Option<Difference>,
}

impl Comparison {
    /// The answers of the next period (`None`: that sequence has ended).
    pub fn add(&mut self, got: Option<Answer>, want: Option<Answer>) {
        let equal = match (&got, &want) {
            (Some(a), Some(b)) => same(a, b),
            (None, None) => true,
            _ => false,
        };
        if !equal && self.first.is_none() {
            self.first = Some((self.compared, got, want));
        }
        self.compared += 1;
    }

    /// Periods compared.
    pub fn compared(&self) -> usize {
        self.compared
    }

    /// The first difference, if any.
    pub fn first_difference(&self) -> Option<Difference> {
        self.first
    }
}
