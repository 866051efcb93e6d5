//! Fault injection for `run --inject SPEC`: sensor glitches, a stuck encoder, dropouts, a
//! biased sensor and a weakened rotor, with the controller's reaction and the recovery time.
//!
//! # Specs (`T` in s from the start of the run, `AXIS` 0 or 1 in the plant's axis order)
//!
//! - `glitch:T:AXIS:VALUE[:N]`: the measured angle is `VALUE` (any number, `nan`, `inf`,
//!   `-inf`) for the one control period at `T`, or for a burst of `N` periods (1 to 10⁷).
//! - `stuck:T:AXIS[:D]`: the measured angle stays at its value of the period at `T`, from then
//!   on or for `D` s.
//! - `dropout:T:D`: no valid measurement for `D` s: both angles and rates read NaN.
//! - `bias:T:AXIS:VALUE`: `VALUE` rad (finite) is added to the measured angle from `T` on.
//! - `thrust:T:AXIS:GAIN`: that rotor's thrust is scaled by `GAIN` in `[0, 2]` from `T` on (the
//!   plant's `thrust_gain`; the measurement stays true).
//!
//! A fault starts at the first control period at or after `T` (the measurement is `f32`, as
//! on target, so a finite `VALUE` beyond `f32` reads `±inf`). Faults combine: several on one
//! axis apply in the order given, a later one overriding an earlier one's reading in the same
//! period. So a sequence is one command; e.g. 25 NaN readings followed by one plausible wrong
//! value (0 rad) on the pitch at 1 kHz:
//! `--inject glitch:15:0:nan:25 --inject glitch:15.025:0:0`.
//!
//! # Latch
//!
//! A controller holds its last command over rejected measurements for at most its hold
//! (`[plausibility] hold_s`), then commands zero, latched for the rest of the run: the report
//! gives the time it latched (`latched`, `null` if it did not) and the rejection that expired
//! the hold.
//!
//! # Reaction and recovery
//!
//! - **Reaction**: what the controller reported (`Controller::rejection`) at the fault's first
//!   period: `rejected: <quantity> axis <i> <kind>` or `accepted`, and how many of the
//!   periods the fault was active in it rejected.
//! - **Recovery time** per axis: from the end of the last fault (a glitch ends one period
//!   after it, a dropout after `D`; stuck, bias and thrust faults never end, so their onset
//!   counts) until the controlled angle re-enters, for good, the 5 % band around the same run
//!   without faults: `|y − y_0| <= 0.05 s`, where `y_0` is the angle of a fault-free twin run
//!   (same plant, controller, scenario and noise, run alongside in a second thread) and `s` the
//!   axis' nominal scale if the scenario's window has one, else the largest `|r|` of the run.
//!   Against the twin rather than the reference, so that a scenario's own transients (the
//!   next step of a square wave, the lag of a sine) are not taken for the fault's effect.
//!   On control-period samples; `None` if it is outside at the end of the run, if the last
//!   fault lasts beyond the run (a long dropout) or if `s = 0`; 0 if it never leaves the band
//!   after the fault.

use std::str::FromStr;

use serde_json::{Value, json};
use twinrotor_core::{Measurement, Rejection};

use crate::batch::{BatchReceiver, BatchSender, Closed};
use crate::scenario::Scenario;
use crate::tick::{MAX_TICKS, SimConfig, SinkError, Tick, TickSink};
use twinrotor_rig::readable;

/// What goes wrong.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FaultKind {
    /// The measured angle of `axis` is `value` for `periods` periods.
    Glitch {
        /// Axis 0 or 1.
        axis: usize,
        /// The value read.
        value: f64,
        /// Length of the burst, periods (1 to [`MAX_BURST_PERIODS`]).
        periods: usize,
    },
    /// The measured angle of `axis` freezes, for `duration` s (`None`: to the end).
    Stuck {
        /// Axis 0 or 1.
        axis: usize,
        /// Length, s.
        duration: Option<f64>,
    },
    /// Angles and rates read NaN for `duration` s.
    Dropout {
        /// Length, s.
        duration: f64,
    },
    /// `value` rad is added to the measured angle of `axis`.
    Bias {
        /// Axis 0 or 1.
        axis: usize,
        /// Offset, rad.
        value: f64,
    },
    /// The thrust of rotor `axis` is scaled by `gain`.
    Thrust {
        /// Rotor (axis) 0 or 1.
        axis: usize,
        /// Thrust factor, >= 0.
        gain: f64,
    },
}

impl FaultKind {
    /// The spec's first word.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Glitch { .. } => "glitch",
            Self::Stuck { .. } => "stuck",
            Self::Dropout { .. } => "dropout",
            Self::Bias { .. } => "bias",
            Self::Thrust { .. } => "thrust",
        }
    }
}

/// One injected fault: what, and when it starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fault {
    /// Start, s.
    pub time: f64,
    /// What.
    pub kind: FaultKind,
}

/// Most faults of one run (each is checked every period).
pub const MAX_FAULTS: usize = 100;

/// Largest thrust factor: a rotor giving more than twice the model's thrust is another rotor,
/// not a fault of this one.
pub const MAX_THRUST_GAIN: f64 = 2.0;

/// Longest glitch burst, periods (10⁷: 2.8 hours at 1 kHz, beyond any experiment).
pub const MAX_BURST_PERIODS: usize = 10_000_000;

const SPECS: &str = "glitch:T:AXIS:VALUE[:N], stuck:T:AXIS[:D], dropout:T:D, bias:T:AXIS:VALUE \
                     or thrust:T:AXIS:GAIN";

/// Why a fault was rejected: one line naming it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FaultError {
    /// An `--inject` spec that does not parse (the spec and why).
    #[error("--inject '{spec}': {why} (expected {SPECS})")]
    Spec {
        /// The spec as given.
        spec: String,
        /// What is wrong with it.
        why: String,
    },
    /// More than [`MAX_FAULTS`] faults (the number given).
    #[error("{0} faults injected, at most {MAX_FAULTS}")]
    TooMany(usize),
    /// A fault after the end of the run.
    #[error("--inject {kind} at {} s is after the end of the run ({} s)", readable(*time), readable(*duration))]
    AfterEnd {
        /// The fault's kind name.
        kind: &'static str,
        /// Its time, s.
        time: f64,
        /// The run's length, s.
        duration: f64,
    },
}

impl FromStr for Fault {
    type Err = FaultError;
    fn from_str(spec: &str) -> Result<Self, FaultError> {
        let bad = |why: String| FaultError::Spec {
            spec: spec.to_string(),
            why,
        };
        let parts: Vec<&str> = spec.split(':').map(str::trim).collect();
        let number = |i: usize, what: &str| -> Result<f64, FaultError> {
            let text = parts.get(i).copied().unwrap_or_default();
            text.parse::<f64>()
                .map_err(|_| bad(format!("{what} '{text}' is not a number")))
        };
        let axis = |i: usize| -> Result<usize, FaultError> {
            match parts.get(i).copied() {
                Some("0") => Ok(0),
                Some("1") => Ok(1),
                other => Err(bad(format!(
                    "axis '{}' must be 0 or 1",
                    other.unwrap_or_default()
                ))),
            }
        };
        let (name, fields) = match parts.first() {
            Some(&name) => (name, parts.len() - 1),
            None => return Err(bad("empty".into())),
        };
        let expected = match name {
            "glitch" => 3..=4,
            "bias" | "thrust" => 3..=3,
            "stuck" => 2..=3,
            "dropout" => 2..=2,
            _ => return Err(bad(format!("unknown fault '{name}'"))),
        };
        if !expected.contains(&fields) {
            let (lo, hi) = (expected.start(), expected.end());
            let count = if lo == hi {
                format!("{lo}")
            } else {
                format!("{lo} or {hi}")
            };
            return Err(bad(format!(
                "{name} takes {count} fields after the name, got {fields}"
            )));
        }
        let duration = |i: usize| -> Result<f64, FaultError> {
            let duration = number(i, "duration")?;
            if duration.is_finite() && duration > 0.0 {
                Ok(duration)
            } else {
                Err(bad(format!(
                    "duration must be finite and > 0, got {duration}"
                )))
            }
        };
        let time = number(1, "time")?;
        if !(time.is_finite() && time >= 0.0) {
            return Err(bad(format!("time must be finite and >= 0, got {time}")));
        }
        let kind = match name {
            "glitch" => {
                let periods = match parts.get(4) {
                    None => 1,
                    Some(text) => match text.parse::<usize>() {
                        Ok(n) if (1..=MAX_BURST_PERIODS).contains(&n) => n,
                        _ => {
                            return Err(bad(format!(
                                "periods '{text}' must be a whole number from 1 to \
                                 {MAX_BURST_PERIODS}"
                            )));
                        }
                    },
                };
                FaultKind::Glitch {
                    axis: axis(2)?,
                    value: number(3, "value")?,
                    periods,
                }
            }
            "stuck" => FaultKind::Stuck {
                axis: axis(2)?,
                duration: if fields == 3 {
                    Some(duration(3)?)
                } else {
                    None
                },
            },
            "dropout" => FaultKind::Dropout {
                duration: duration(2)?,
            },
            "bias" => {
                let value = number(3, "value")?;
                if !value.is_finite() {
                    return Err(bad(format!(
                        "bias must be finite, got {value} (a non-finite reading is a glitch or \
                         a dropout)"
                    )));
                }
                FaultKind::Bias {
                    axis: axis(2)?,
                    value,
                }
            }
            _ => {
                let gain = number(3, "gain")?;
                if !(0.0..=MAX_THRUST_GAIN).contains(&gain) {
                    return Err(bad(format!(
                        "gain must be between 0 and {MAX_THRUST_GAIN}, got {gain}"
                    )));
                }
                FaultKind::Thrust {
                    axis: axis(2)?,
                    gain,
                }
            }
        };
        Ok(Self { time, kind })
    }
}

impl Fault {
    /// First period of the fault.
    fn first_tick(&self, dt: f64) -> usize {
        // Tolerate the rounding of `T / dt` for a `T` on the grid.
        (self.time / dt - 1e-6).ceil().max(0.0) as usize
    }

    /// Periods `[first, end)` the fault is active (`usize::MAX`: to the end).
    fn active(&self, dt: f64) -> (usize, usize) {
        let first = self.first_tick(dt);
        // A dropout longer than any run is cut to the longest run (no overflow): it still
        // outlasts the run, so it has no recovery.
        let periods = |duration: f64| ((duration / dt).round().min(MAX_TICKS) as usize).max(1);
        let end = match self.kind {
            FaultKind::Glitch { periods, .. } => first + periods,
            FaultKind::Dropout { duration }
            | FaultKind::Stuck {
                duration: Some(duration),
                ..
            } => first + periods(duration),
            _ => usize::MAX,
        };
        (first, end)
    }

    /// Time the fault ends for the recovery time (its onset for a fault that never ends).
    fn end_time(&self, dt: f64) -> f64 {
        let (first, end) = self.active(dt);
        let k = if end == usize::MAX { first } else { end };
        k as f64 * dt
    }
}

/// The faults of a run, applied tick by tick, and what the controller did about them.
#[derive(Clone, Debug, PartialEq)]
pub struct Injector {
    faults: Vec<Fault>,
    dt: f64,
    /// The frozen reading of each stuck fault (by fault index).
    frozen: Vec<Option<f32>>,
    /// What the controller reported at each fault's first period.
    reactions: Vec<Option<Option<Rejection>>>,
    /// Rejected periods while each fault was active.
    rejected: Vec<usize>,
    /// Periods each fault was active in the run.
    periods: Vec<usize>,
    /// The tick the controller latched its motors off, and the rejection that expired the hold.
    latched: Option<(usize, Rejection)>,
}

impl Injector {
    /// The faults of a run with control period `dt`, checked against the run's length.
    pub fn new(faults: &[Fault], config: &SimConfig) -> Result<Self, FaultError> {
        if faults.len() > MAX_FAULTS {
            return Err(FaultError::TooMany(faults.len()));
        }
        if let Some(f) = faults.iter().find(|f| f.time > config.duration) {
            return Err(FaultError::AfterEnd {
                kind: f.kind.name(),
                time: f.time,
                duration: config.duration,
            });
        }
        Ok(Self {
            faults: faults.to_vec(),
            dt: config.dt,
            frozen: vec![None; faults.len()],
            reactions: vec![None; faults.len()],
            rejected: vec![0; faults.len()],
            periods: vec![0; faults.len()],
            latched: None,
        })
    }

    /// No faults.
    pub fn none() -> Self {
        Self {
            faults: Vec::new(),
            dt: 1.0,
            frozen: Vec::new(),
            reactions: Vec::new(),
            rejected: Vec::new(),
            periods: Vec::new(),
            latched: None,
        }
    }

    /// Whether nothing is injected.
    pub fn is_empty(&self) -> bool {
        self.faults.is_empty()
    }

    /// The rotor thrust gains from tick `k` on, if a thrust fault starts at `k`.
    pub fn thrust_change(&self, k: usize) -> Option<[f64; 2]> {
        let starts = self
            .faults
            .iter()
            .any(|f| matches!(f.kind, FaultKind::Thrust { .. }) && f.first_tick(self.dt) == k);
        starts.then(|| {
            let mut gain = [1.0; 2];
            for f in &self.faults {
                if let FaultKind::Thrust { axis, gain: g } = f.kind
                    && f.first_tick(self.dt) <= k
                {
                    gain[axis] *= g;
                }
            }
            gain
        })
    }

    /// Corrupt the measurement of tick `k` as the active sensor faults say.
    pub fn corrupt(&mut self, k: usize, m: &mut Measurement) {
        for (n, f) in self.faults.iter().enumerate() {
            let (first, end) = f.active(self.dt);
            if !(first..end).contains(&k) {
                continue;
            }
            match f.kind {
                FaultKind::Glitch { axis, value, .. } => m.angle[axis] = value as f32,
                FaultKind::Stuck { axis, .. } => {
                    m.angle[axis] = *self.frozen[n].get_or_insert(m.angle[axis]);
                }
                FaultKind::Dropout { .. } => {
                    m.angle = [f32::NAN; 2];
                    m.rate = [f32::NAN; 2];
                }
                FaultKind::Bias { axis, value } => {
                    m.angle[axis] = (f64::from(m.angle[axis]) + value) as f32;
                }
                FaultKind::Thrust { .. } => {}
            }
        }
    }

    /// Note what the controller reported after its step at tick `k`: its rejection, and
    /// whether its hold expired (`latched`).
    pub fn react(&mut self, k: usize, rejection: Option<Rejection>, latched: Option<Rejection>) {
        if let (None, Some(latched)) = (self.latched, latched) {
            self.latched = Some((k, latched));
        }
        for (n, f) in self.faults.iter().enumerate() {
            let (first, end) = f.active(self.dt);
            if k == first {
                self.reactions[n] = Some(rejection);
            }
            if (first..end).contains(&k) {
                self.periods[n] += 1;
                self.rejected[n] += usize::from(rejection.is_some());
            }
        }
    }

    /// When the controller latched its motors off, s, and why (`None`: it did not).
    pub fn latched(&self) -> Option<(f64, Rejection)> {
        self.latched.map(|(k, r)| (k as f64 * self.dt, r))
    }

    /// When the last fault ends, s (see the module docs).
    pub fn last_end(&self) -> f64 {
        self.faults
            .iter()
            .map(|f| f.end_time(self.dt))
            .fold(0.0, f64::max)
    }

    /// The `faults` JSON array: time, kind, spec fields, reaction, active and rejected periods.
    pub fn to_json(&self) -> Value {
        let items: Vec<Value> = self
            .faults
            .iter()
            .zip(&self.reactions)
            .zip(self.rejected.iter().zip(&self.periods))
            .map(|((f, reaction), (rejected, periods))| {
                let mut v = json!({
                    "time": f.time,
                    "kind": f.kind.name(),
                    "reaction": match reaction {
                        None => "not reached".to_string(),
                        Some(r) => reaction_text(*r),
                    },
                    "periods": periods,
                    "rejected_periods": rejected,
                });
                let number = |x: f64| {
                    if x.is_finite() {
                        json!(x)
                    } else {
                        json!(x.to_string())
                    }
                };
                match f.kind {
                    FaultKind::Glitch {
                        axis,
                        value,
                        periods,
                    } => {
                        v["axis"] = json!(axis);
                        v["value"] = number(value);
                        if periods > 1 {
                            v["burst_periods"] = json!(periods);
                        }
                    }
                    FaultKind::Bias { axis, value } => {
                        v["axis"] = json!(axis);
                        v["value"] = number(value);
                    }
                    FaultKind::Stuck { axis, duration } => {
                        v["axis"] = json!(axis);
                        if let Some(d) = duration {
                            v["duration"] = json!(d);
                        }
                    }
                    FaultKind::Dropout { duration } => v["duration"] = json!(duration),
                    FaultKind::Thrust { axis, gain } => {
                        v["axis"] = json!(axis);
                        v["gain"] = json!(gain);
                    }
                }
                v
            })
            .collect();
        Value::Array(items)
    }
}

/// `rejected: <quantity> axis <i> <kind>` or `accepted`.
pub fn reaction_text(rejection: Option<Rejection>) -> String {
    match rejection {
        None => "accepted".into(),
        Some(r) => format!(
            "rejected: {} axis {} {}",
            r.quantity.as_str(),
            r.axis,
            r.kind.as_str()
        ),
    }
}

/// Sends the controlled angles of the fault-free twin run to [`Recovery`] (in batches,
/// [`crate::batch`]).
#[derive(Debug)]
pub struct TwinSender(BatchSender<[f64; 2]>);

impl TwinSender {
    /// Angles go to `to` (the other end is [`Recovery::new`]'s).
    pub fn new(to: BatchSender<[f64; 2]>) -> Self {
        Self(to)
    }

    /// Send what is left.
    pub fn finish(self) -> Result<(), SinkError> {
        self.0.finish().map_err(stopped)
    }
}

/// The receiver is gone only when the faulted run stopped (its error is the one reported).
fn stopped(_: Closed) -> SinkError {
    SinkError::Stopped("the faulted run stopped")
}

impl TickSink for TwinSender {
    fn record(&mut self, tick: &Tick) -> Result<(), SinkError> {
        self.0.push(tick.angle).map_err(stopped)
    }
}

/// The recovery time of each axis after the last fault (module docs), while the run streams:
/// the faulted run's ticks are recorded here, the twin's arrive from a [`TwinSender`].
#[derive(Debug)]
pub struct Recovery {
    from: f64,
    tolerance: [f64; 2],
    /// Per axis: the first sample back in the band after the last one outside, if any.
    back: [Option<f64>; 2],
    /// Per axis: whether a sample after `from` was outside the band.
    left: [bool; 2],
    /// Whether any sample at or after `from` was seen (not if the last fault outlasts the run).
    seen: bool,
    twin: BatchReceiver<[f64; 2]>,
}

impl Recovery {
    /// Recovery after `from` s in a run of `scenario` with `config` (the band: module docs),
    /// against the twin run's angles arriving on `twin`.
    pub fn new(
        from: f64,
        scenario: &Scenario,
        config: &SimConfig,
        twin: BatchReceiver<[f64; 2]>,
    ) -> Self {
        let tolerance = core::array::from_fn(|i| {
            let scale = scenario.windows[i].scale.unwrap_or_else(|| {
                (0..config.ticks())
                    .map(|k| scenario.reference[i].value(k as f64 * config.dt).abs())
                    .fold(0.0, f64::max)
            });
            0.05 * scale
        });
        Self {
            from,
            tolerance,
            back: [None; 2],
            left: [false; 2],
            seen: false,
            twin,
        }
    }

    /// The twin's angles at the tick being recorded.
    fn twin_angle(&mut self) -> Result<[f64; 2], SinkError> {
        self.twin
            .next()
            .ok_or(SinkError::Stopped("the fault-free twin run stopped early"))
    }

    /// Seconds from the end of the last fault until each axis is back in its band for good.
    pub fn times(&self) -> [Option<f64>; 2] {
        core::array::from_fn(|i| {
            if !self.seen || self.tolerance[i].is_nan() || self.tolerance[i] <= 0.0 {
                None
            } else if !self.left[i] {
                Some(0.0)
            } else {
                self.back[i].map(|t| t - self.from)
            }
        })
    }
}

impl TickSink for Recovery {
    fn record(&mut self, tick: &Tick) -> Result<(), SinkError> {
        // Every tick, to stay in step with the twin.
        let twin = self.twin_angle()?;
        // A tick "at" the end (within rounding) belongs after it.
        if tick.t < self.from - 1e-9 {
            return Ok(());
        }
        self.seen = true;
        for (i, twin) in twin.into_iter().enumerate() {
            let error = (tick.angle[i] - twin).abs();
            // A NaN error is outside.
            let inside = error <= self.tolerance[i];
            if !inside {
                self.left[i] = true;
                self.back[i] = None;
            } else if self.left[i] && self.back[i].is_none() {
                self.back[i] = Some(tick.t);
            }
        }
        Ok(())
    }
}

/// What the faults of a run did: the injector's record and the recovery times.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultOutcome {
    /// The faults and the controller's reactions.
    pub injector: Injector,
    /// Per axis, s after the last fault (module docs).
    pub recovery_time: [Option<f64>; 2],
}

impl FaultOutcome {
    /// Add `faults` and each axis' `recovery_time` to a run's JSON (axes named `axes`).
    pub fn add_to_json(&self, run: &mut Value, axes: [&str; 2]) {
        run["faults"] = self.injector.to_json();
        for (name, t) in axes.iter().zip(self.recovery_time) {
            run["axes"][*name]["recovery_time"] = json!(t);
        }
        run["latched"] = match self.injector.latched() {
            None => Value::Null,
            Some((t, r)) => json!({ "time": t, "reason": reaction_text(Some(r)) }),
        };
    }

    /// Lines for the text report.
    pub fn table(&self, axes: [&str; 2]) -> String {
        let mut s = String::from("faults:\n");
        for f in self.injector.to_json().as_array().into_iter().flatten() {
            s += &format!(
                "  {:>8} s  {:<8} {} ({} of {} periods rejected)\n",
                f["time"],
                f["kind"].as_str().unwrap_or_default(),
                f["reaction"].as_str().unwrap_or_default(),
                f["rejected_periods"],
                f["periods"]
            );
        }
        for (name, t) in axes.iter().zip(self.recovery_time) {
            let t = t.map_or("never".to_string(), |t| format!("{t:.4} s"));
            s += &format!("  recovery time {name}: {t}\n");
        }
        if let Some((t, r)) = self.injector.latched() {
            s += &format!(
                "  latched motors off at {t:.4} s: hold expired ({})\n",
                reaction_text(Some(r))
            );
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse_and_bad_ones_say_why() {
        let f: Fault = "glitch:10:1:nan".parse().unwrap();
        assert_eq!(f.time, 10.0);
        assert!(
            matches!(f.kind, FaultKind::Glitch { axis: 1, value, periods: 1 } if value.is_nan())
        );
        let burst: Fault = "glitch:10:0:0.5:25".parse().unwrap();
        assert_eq!(
            burst.kind,
            FaultKind::Glitch {
                axis: 0,
                value: 0.5,
                periods: 25
            }
        );
        assert_eq!(burst.active(0.001), (10_000, 10_025));
        let stuck: Fault = "stuck:1:1:0.5".parse().unwrap();
        assert_eq!(
            stuck.kind,
            FaultKind::Stuck {
                axis: 1,
                duration: Some(0.5)
            }
        );
        assert_eq!(stuck.active(0.01), (100, 150));
        assert_eq!(
            "thrust:5:0:0.5".parse::<Fault>().unwrap().kind,
            FaultKind::Thrust { axis: 0, gain: 0.5 }
        );
        assert_eq!(
            "dropout:2.5:0.1".parse::<Fault>().unwrap(),
            Fault {
                time: 2.5,
                kind: FaultKind::Dropout { duration: 0.1 }
            }
        );
        for (bad, why) in [
            ("glitch:1:2:0", "axis '2' must be 0 or 1"),
            ("glitch:1:0", "takes 3 or 4 fields"),
            (
                "glitch:1:0:0:0",
                "periods '0' must be a whole number from 1",
            ),
            (
                "glitch:1:0:0:2.5",
                "periods '2.5' must be a whole number from 1",
            ),
            ("stuck:1:0:-1", "duration must be finite and > 0"),
            ("bias:1:0:1:2", "bias takes 3 fields"),
            ("melt:1:0", "unknown fault 'melt'"),
            ("stuck:-1:0", "time must be finite and >= 0"),
            ("bias:x:0:1", "time 'x' is not a number"),
            ("dropout:1:0", "duration must be finite and > 0"),
            ("thrust:1:0:-1", "gain must be between 0 and 2"),
            ("thrust:1:0:1e9", "gain must be between 0 and 2"),
            ("bias:1:0:nan", "bias must be finite"),
        ] {
            let err = bad.parse::<Fault>().unwrap_err().to_string();
            assert!(err.contains(why), "{bad}: {err}");
        }
    }

    #[test]
    fn faults_cover_the_documented_periods() {
        let dt = 0.01;
        let glitch: Fault = "glitch:0.5:0:7".parse().unwrap();
        assert_eq!(glitch.active(dt), (50, 51));
        assert!((glitch.end_time(dt) - 0.51).abs() < 1e-12);
        let dropout: Fault = "dropout:1:0.2".parse().unwrap();
        assert_eq!(dropout.active(dt), (100, 120));
        let stuck: Fault = "stuck:0.305:1".parse().unwrap();
        assert_eq!(stuck.active(dt), (31, usize::MAX));
        assert!((stuck.end_time(dt) - 0.31).abs() < 1e-12);
    }

    #[test]
    fn sensor_faults_corrupt_the_measurement() {
        let config = SimConfig {
            dt: 0.01,
            substeps: 1,
            duration: 10.0,
            noise_std: 0.0,
            seed: 0,
            quantise: false,
            max_dt: 0.08,
        };
        let faults: Vec<Fault> = ["stuck:1:0", "bias:2:1:0.5", "glitch:3:1:inf"]
            .iter()
            .map(|s| s.parse().unwrap())
            .collect();
        let mut inj = Injector::new(&faults, &config).unwrap();
        let reading = |inj: &mut Injector, k: usize, angle: [f32; 2]| {
            let mut m = Measurement {
                angle,
                rate: [0.0; 2],
            };
            inj.corrupt(k, &mut m);
            m.angle
        };
        assert_eq!(reading(&mut inj, 99, [0.1, 0.2]), [0.1, 0.2]);
        assert_eq!(reading(&mut inj, 100, [0.3, 0.2]), [0.3, 0.2]);
        assert_eq!(
            reading(&mut inj, 150, [0.9, 0.2]),
            [0.3, 0.2],
            "stuck at 0.3"
        );
        assert_eq!(reading(&mut inj, 200, [0.9, 0.2]), [0.3, 0.7]);
        assert_eq!(reading(&mut inj, 300, [0.9, 0.2]), [0.3, f32::INFINITY]);
        assert_eq!(reading(&mut inj, 301, [0.9, 0.2]), [0.3, 0.7]);
        assert!((inj.last_end() - 3.01).abs() < 1e-12);
        assert!(Injector::new(&["stuck:11:0".parse().unwrap()], &config).is_err());
    }
}
