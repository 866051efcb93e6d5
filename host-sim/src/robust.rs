//! Robustness sweeps: one controller on many plants whose physical parameters are each drawn
//! independently and uniformly from `[1 − spread, 1 + spread]` × nominal.
//!
//! # Definitions
//!
//! - **Sample**: one perturbed plant ([`sample_plants`]: every parameter its plant's
//!   `scale_uncertain` lists (the physical ones and the motor lags that are not 0), one factor
//!   each, drawn in that order from a generator seeded with
//!   the sweep's seed, so a sweep is reproducible and sample `i` is the same plant whatever the
//!   number of threads), run from rest through the scenario with a fresh controller.
//! - **Diverged**: an angle became non-finite or left the rig's plausible range (the
//!   controllers' own input check, the rig file's `[plausibility]` (default `twinrotor_rig::papers::taskin().plausibility()` / `TRAS`): e.g. the TRMS pitch beyond
//!   ±(π/2 + 0.5) rad, the TRAS azimuth beyond ±2π): the loop has lost the axis. The run stops
//!   there.
//! - **Settled**: not diverged, and every axis that takes a step over its metric window is
//!   inside the 5 % band at the window's end and stays there from its 5 % settling time on
//!   (the step metrics of [`crate::metrics`]). **Unsettled**: neither.
//! - **Cost** of a sample: the tuning cost Eq. 24 ([`crate::tuning::st_plus_ov`]: 5 % settling
//!   time + overshoot, an unsettled axis costing its window + 100 + its final error), summed
//!   over the step axes; `+∞` if diverged. The **worst** plants are those of the highest cost
//!   (ties: lowest sample number first).
//! - **Statistics**: min / median / max of rise time, overshoot and 5 % settling time per axis
//!   over the samples where the metric is defined (diverged samples excluded), with their count.

use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Uniform};
use rayon::prelude::*;
use serde_json::{Map, Value, json};

use crate::metrics::AxisMetrics;
use twinrotor_core::Plausibility;

use crate::plant::PlantModel;
use crate::run::{RunError, Setup};
use crate::tick::{SinkError, Tick, TickSink};
use crate::tuning::st_plus_ov;

/// Most samples of one sweep.
pub const MAX_SAMPLES: usize = 100_000;
/// Most control ticks one sweep may simulate (samples × ticks per run): at 0.2–0.45 µs of CPU
/// per tick (TRMS, fuzzy; measured on the same machine on different days,
/// `docs/architecture.md §Simulation speed`) 15–40 minutes on two cores.
pub const MAX_SWEEP_TICKS: f64 = 1e10;
/// How many of the worst plants a sweep reports.
pub const WORST_REPORTED: usize = 5;

/// Why a robustness sweep could not run: one line naming the setting, or the run's error.
#[derive(Debug, thiserror::Error)]
pub enum RobustError {
    /// A setting was rejected: the one-line reason naming it.
    #[error("{0}")]
    Invalid(String),
    /// A sample's run failed.
    #[error(transparent)]
    Run(#[from] RunError),
}

/// The settings of a sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepConfig {
    /// Number of sampled plants.
    pub samples: usize,
    /// Relative half-width of each parameter's interval, in `[0, 1)`.
    pub spread: f64,
    /// Seed of the parameter draws.
    pub seed: u64,
}

impl SweepConfig {
    /// Check the settings against a run of `ticks` control ticks per sample.
    pub fn validate(&self, ticks: usize) -> Result<(), RobustError> {
        if !(1..=MAX_SAMPLES).contains(&self.samples) {
            return Err(RobustError::Invalid(format!(
                "samples must be between 1 and {MAX_SAMPLES}, got {}",
                self.samples
            )));
        }
        if !(self.spread.is_finite() && (0.0..1.0).contains(&self.spread)) {
            return Err(RobustError::Invalid(format!(
                "spread must be in [0, 1) (a parameter may not reach 0 or change sign), got {}",
                twinrotor_rig::readable(self.spread)
            )));
        }
        let total = self.samples as f64 * ticks as f64;
        if total > MAX_SWEEP_TICKS {
            return Err(RobustError::Invalid(format!(
                "{total:.3e} simulated control periods (samples x duration/dt) exceed the \
                 maximum {MAX_SWEEP_TICKS:e}: fewer samples or a shorter run"
            )));
        }
        Ok(())
    }
}

/// A sampled plant: its parameter factors (in `scale_uncertain` order) and the model.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledPlant {
    /// Factor applied to each physical parameter.
    pub factors: Vec<f64>,
    /// The perturbed model.
    pub plant: PlantModel,
}

/// `n` plants around `nominal`, each parameter an independent uniform factor in
/// `[1 − spread, 1 + spread]` (exactly 1 for `spread = 0`), reproducible from `seed`.
pub fn sample_plants(nominal: &PlantModel, spread: f64, seed: u64, n: usize) -> Vec<SampledPlant> {
    let mut rng = StdRng::seed_from_u64(seed);
    let uniform = Uniform::new_inclusive(1.0 - spread, 1.0 + spread).ok();
    (0..n)
        .map(|_| {
            let mut plant = *nominal;
            let mut factors = Vec::new();
            plant.scale_uncertain(|_| {
                let f = uniform.as_ref().map_or(1.0, |u| u.sample(&mut rng));
                factors.push(f);
                f
            });
            SampledPlant { factors, plant }
        })
        .collect()
}

/// How a sample ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Every step axis settled in its 5 % band.
    Settled,
    /// Bounded, but some step axis did not settle.
    Unsettled,
    /// An angle became non-finite or left the rig's plausible range.
    Diverged,
}

impl Outcome {
    /// The JSON / table name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Settled => "settled",
            Self::Unsettled => "unsettled",
            Self::Diverged => "diverged",
        }
    }
}

/// The result of one sample.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleResult {
    /// Its number in the sweep (0-based).
    pub index: usize,
    /// Its parameter factors.
    pub factors: Vec<f64>,
    /// How it ended.
    pub outcome: Outcome,
    /// Per-axis metrics (of the part run, for a diverged sample).
    pub metrics: [AxisMetrics; 2],
    /// Its cost (module docs); `+∞` if diverged.
    pub cost: f64,
}

/// Stops a run once an angle is non-finite or outside the rig's plausible range.
#[derive(Clone, Copy, Debug)]
struct DivergenceWatch {
    /// `[lo, hi]` per axis, rad.
    range: [[f64; 2]; 2],
    diverged: bool,
}

impl DivergenceWatch {
    fn new(plausible: Plausibility) -> Self {
        Self {
            range: plausible.angle.map(|r| r.map(f64::from)),
            diverged: false,
        }
    }
}

/// The reason [`DivergenceWatch`] stops a run with.
const DIVERGED: &str = "diverged";

impl TickSink for DivergenceWatch {
    fn record(&mut self, tick: &Tick) -> Result<(), SinkError> {
        let inside = |a: f64, [lo, hi]: [f64; 2]| a.is_finite() && lo <= a && a <= hi;
        if !(inside(tick.angle[0], self.range[0]) && inside(tick.angle[1], self.range[1])) {
            self.diverged = true;
            return Err(SinkError::Stopped(DIVERGED));
        }
        Ok(())
    }
}

/// The min / max envelope of many runs' angles over time buckets, for a figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Envelope {
    /// Bucket width, s.
    pub width: f64,
    /// Per axis and bucket: the lowest angle of any run, rad (`+∞` where nothing was seen).
    pub low: [Vec<f64>; 2],
    /// Per axis and bucket: the highest angle of any run, rad.
    pub high: [Vec<f64>; 2],
}

impl Envelope {
    /// Empty, `buckets` buckets over `[0, duration]`.
    pub fn new(duration: f64, buckets: usize) -> Self {
        let n = buckets.max(1);
        Self {
            width: duration / n as f64,
            low: [vec![f64::INFINITY; n], vec![f64::INFINITY; n]],
            high: [vec![f64::NEG_INFINITY; n], vec![f64::NEG_INFINITY; n]],
        }
    }

    /// Both envelopes together.
    pub fn merge(mut self, other: &Self) -> Self {
        for i in 0..2 {
            for (a, b) in self.low[i].iter_mut().zip(&other.low[i]) {
                *a = a.min(*b);
            }
            for (a, b) in self.high[i].iter_mut().zip(&other.high[i]) {
                *a = a.max(*b);
            }
        }
        self
    }

    /// The centre time of each bucket, s.
    pub fn times(&self) -> Vec<f64> {
        (0..self.low[0].len())
            .map(|k| (k as f64 + 0.5) * self.width)
            .collect()
    }
}

impl TickSink for Envelope {
    fn record(&mut self, tick: &Tick) -> Result<(), SinkError> {
        let n = self.low[0].len();
        let k = ((tick.t / self.width) as usize).min(n - 1);
        for i in 0..2 {
            if let (Some(lo), Some(hi)) = (self.low[i].get_mut(k), self.high[i].get_mut(k)) {
                *lo = lo.min(tick.angle[i]);
                *hi = hi.max(tick.angle[i]);
            }
        }
        Ok(())
    }
}

/// Whether axis `i` of the setup's scenario takes a step over its metric window.
fn step_axes(setup: &Setup) -> [bool; 2] {
    core::array::from_fn(|i| crate::tuning::has_step(&setup.scenario, i))
}

/// Run one sampled plant; with `envelope`, also widen it by this run.
pub fn run_sample(
    setup: &Setup,
    index: usize,
    sample: &SampledPlant,
    envelope: Option<&mut Envelope>,
) -> Result<SampleResult, RobustError> {
    let mut sinks = (DivergenceWatch::new(setup.rig.plausibility()), envelope);
    let metrics = match setup.metrics(&sample.plant, &mut sinks) {
        Ok(m) => Some(m),
        Err(_) if sinks.0.diverged => None,
        Err(e) => return Err(e.into()),
    };
    let steps = step_axes(setup);
    let (outcome, metrics, cost) = match metrics {
        None => (Outcome::Diverged, partial_metrics(), f64::INFINITY),
        Some(m) => {
            let settled = (0..2).all(|i| !steps[i] || m[i].settling_time_5.is_some());
            let end = setup.config.duration;
            let cost = (0..2)
                .filter(|&i| steps[i])
                .map(|i| {
                    let w = &setup.scenario.windows[i];
                    st_plus_ov(
                        m[i].settling_time_5,
                        m[i].overshoot_pct,
                        m[i].steady_state_error_pct,
                        w.end.min(end) - w.start,
                    )
                })
                .sum();
            let outcome = if settled {
                Outcome::Settled
            } else {
                Outcome::Unsettled
            };
            (outcome, m, cost)
        }
    };
    Ok(SampleResult {
        index,
        factors: sample.factors.clone(),
        outcome,
        metrics,
        cost,
    })
}

/// The metrics reported for a diverged sample: nothing defined, the sums infinite.
fn partial_metrics() -> [AxisMetrics; 2] {
    let m = AxisMetrics {
        rise_time: None,
        time_to_90: None,
        overshoot_pct: None,
        peak_time: None,
        settling_time_2: None,
        settling_time_5: None,
        steady_state_error_pct: None,
        mse: f64::INFINITY,
        iae: f64::INFINITY,
        iac: f64::INFINITY,
        tv: f64::INFINITY,
    };
    [m, m]
}

/// A finished sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// The settings.
    pub config: SweepConfig,
    /// The parameter names, in factor order.
    pub names: Vec<&'static str>,
    /// Every sample, in order.
    pub results: Vec<SampleResult>,
    /// The envelope of the angles, if asked for.
    pub envelope: Option<Envelope>,
}

/// Run the sweep in parallel (rayon); `progress()` after each sample. With `envelope_buckets`,
/// also collect the envelope of the responses.
pub fn sweep(
    setup: &Setup,
    config: &SweepConfig,
    envelope_buckets: Option<usize>,
    progress: impl Fn() + Sync,
) -> Result<Sweep, RobustError> {
    config.validate(setup.config.ticks())?;
    if !step_axes(setup).contains(&true) {
        return Err(RobustError::Invalid(format!(
            "scenario '{}' has no step: settling (and so the sweep's counts) is defined on steps",
            setup.scenario.name
        )));
    }
    let plants = sample_plants(&setup.plant, config.spread, config.seed, config.samples);
    // Every sample runs the same scenario: its moving reference is computed once.
    let mut shared = setup.clone();
    shared.scenario = setup
        .scenario
        .sampled(setup.config.dt, setup.config.ticks());
    let setup = &shared;
    let duration = setup.config.duration;
    let fresh = || envelope_buckets.map(|n| Envelope::new(duration, n));
    let (results, envelope) = plants
        .par_iter()
        .enumerate()
        .try_fold(
            || (Vec::new(), fresh()),
            |(mut results, mut envelope), (index, sample)| {
                let r = run_sample(setup, index, sample, envelope.as_mut())?;
                progress();
                results.push(r);
                Ok::<_, RobustError>((results, envelope))
            },
        )
        .try_reduce(
            || (Vec::new(), fresh()),
            |(mut a, ea), (b, eb)| {
                a.extend(b);
                let e = match (ea, eb) {
                    (Some(x), Some(y)) => Some(x.merge(&y)),
                    (x, y) => x.or(y),
                };
                Ok((a, e))
            },
        )?;
    let mut results = results;
    results.sort_by_key(|r| r.index);
    Ok(Sweep {
        config: *config,
        names: setup.plant.uncertain_names(),
        results,
        envelope,
    })
}

/// Min, median and max of some values, and how many there were.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MinMedianMax {
    /// Number of values.
    pub count: usize,
    /// Smallest.
    pub min: f64,
    /// Median (the mean of the two middle values for an even count).
    pub median: f64,
    /// Largest.
    pub max: f64,
}

impl MinMedianMax {
    /// Of `values` (`None` if empty).
    pub fn of(mut values: Vec<f64>) -> Option<Self> {
        values.sort_by(f64::total_cmp);
        let n = values.len();
        let (&min, &max) = (values.first()?, values.last()?);
        let median = if n % 2 == 1 {
            values[n / 2]
        } else {
            0.5 * (values[n / 2 - 1] + values[n / 2])
        };
        Some(Self {
            count: n,
            min,
            median,
            max,
        })
    }

    fn to_json(self) -> Value {
        json!({"count": self.count, "min": self.min, "median": self.median, "max": self.max})
    }
}

/// One metric of an axis, if defined.
type Metric = fn(&AxisMetrics) -> Option<f64>;

/// The metrics a sweep summarises, with their JSON names.
const SUMMARISED: [(&str, Metric); 3] = [
    ("rise_time", |m| m.rise_time),
    ("overshoot_pct", |m| m.overshoot_pct),
    ("settling_time_5", |m| m.settling_time_5),
];

impl Sweep {
    /// How many samples ended with `outcome`.
    pub fn count(&self, outcome: Outcome) -> usize {
        self.results.iter().filter(|r| r.outcome == outcome).count()
    }

    /// Min / median / max of a metric of axis `axis` over the samples where it is defined.
    pub fn spread_of(
        &self,
        axis: usize,
        metric: fn(&AxisMetrics) -> Option<f64>,
    ) -> Option<MinMedianMax> {
        MinMedianMax::of(
            self.results
                .iter()
                .filter(|r| r.outcome != Outcome::Diverged)
                .filter_map(|r| metric(&r.metrics[axis]))
                .collect(),
        )
    }

    /// The [`WORST_REPORTED`] samples of the highest cost, worst first.
    pub fn worst(&self) -> Vec<&SampleResult> {
        let mut all: Vec<&SampleResult> = self.results.iter().collect();
        all.sort_by(|a, b| b.cost.total_cmp(&a.cost).then(a.index.cmp(&b.index)));
        all.truncate(WORST_REPORTED);
        all
    }

    /// The sweep as one JSON object (`axes` named after `axis_names`).
    pub fn to_json(&self, axis_names: [&str; 2]) -> Value {
        let mut axes = Map::new();
        for (i, name) in axis_names.iter().enumerate() {
            let mut m = Map::new();
            for (key, metric) in SUMMARISED {
                m.insert(
                    key.into(),
                    self.spread_of(i, metric)
                        .map_or(Value::Null, MinMedianMax::to_json),
                );
            }
            axes.insert((*name).into(), Value::Object(m));
        }
        let worst: Vec<Value> = self
            .worst()
            .into_iter()
            .map(|r| {
                let factors: Map<String, Value> = self
                    .names
                    .iter()
                    .zip(&r.factors)
                    .map(|(n, f)| ((*n).to_string(), json!(f)))
                    .collect();
                json!({
                    "sample": r.index,
                    "outcome": r.outcome.name(),
                    "cost": r.cost.is_finite().then_some(r.cost),
                    "factors": factors,
                })
            })
            .collect();
        json!({
            "samples": self.results.len(),
            "spread": self.config.spread,
            "seed": self.config.seed,
            "settled": self.count(Outcome::Settled),
            "unsettled": self.count(Outcome::Unsettled),
            "diverged": self.count(Outcome::Diverged),
            "axes": axes,
            "worst": worst,
        })
    }

    /// A readable summary.
    pub fn table(&self, axis_names: [&str; 2]) -> String {
        let mut s = format!(
            "{} samples, spread ±{} %, seed {}: settled {}, unsettled {}, diverged {}\n",
            self.results.len(),
            100.0 * self.config.spread,
            self.config.seed,
            self.count(Outcome::Settled),
            self.count(Outcome::Unsettled),
            self.count(Outcome::Diverged)
        );
        s += &format!(
            "{:<12}{:<22}{:>8}{:>12}{:>12}{:>12}\n",
            "axis", "metric", "count", "min", "median", "max"
        );
        for (i, axis) in axis_names.iter().enumerate() {
            for (key, metric) in SUMMARISED {
                match self.spread_of(i, metric) {
                    Some(v) => {
                        s += &format!(
                            "{axis:<12}{key:<22}{:>8}{:>12.4}{:>12.4}{:>12.4}\n",
                            v.count, v.min, v.median, v.max
                        )
                    }
                    None => {
                        s += &format!(
                            "{axis:<12}{key:<22}{:>8}{:>12}{:>12}{:>12}\n",
                            0, "-", "-", "-"
                        )
                    }
                }
            }
        }
        s += "worst plants (highest settling + overshoot cost; factors x nominal):\n";
        for r in self.worst() {
            let cost = if r.cost.is_finite() {
                format!("{:.3}", r.cost)
            } else {
                "inf".into()
            };
            let factors: Vec<String> = self
                .names
                .iter()
                .zip(&r.factors)
                .map(|(n, f)| format!("{n}={f:.3}"))
                .collect();
            s += &format!(
                "  #{:<6} {:<10} cost {:<10} {}\n",
                r.index,
                r.outcome.name(),
                cost,
                factors.join(" ")
            );
        }
        s
    }
}
