//! From a run to the numbers users read: per-axis metrics, a text table, JSON.

use serde_json::{Value, json};

use crate::metrics::{AxisAccumulator, AxisMetrics, AxisSample, Target};
use crate::scenario::{PlantKind, Scenario, Start};
use crate::tick::{SimConfig, SinkError, Tick, TickSink, Trajectory};

/// The metrics of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReport {
    /// Plant name (`trms` / `tras`).
    pub plant: PlantKind,
    /// Controller name.
    pub controller: String,
    /// Scenario name.
    pub scenario: String,
    /// Control period, s.
    pub dt: f64,
    /// Run length, s.
    pub duration: f64,
    /// Metrics per axis, in the plant's axis order.
    pub axes: [AxisMetrics; 2],
    /// How the run was made (substeps, noise, sensor, model).
    pub settings: RunSettings,
    /// Per axis, why its step metrics are missing, if they are.
    pub missing_step_metrics: [Option<MissingStepMetrics>; 2],
}

/// The settings of a run beyond plant, controller, scenario, period and length, printed in the
/// table header and the JSON so a result says what produced it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSettings {
    /// RK4 steps per control period.
    pub substeps: u32,
    /// Standard deviation of the white noise on each measured angle, rad (0: none).
    pub noise_std: f64,
    /// Seed of that noise.
    pub seed: u64,
    /// Measured angles quantised to the rig's encoder resolution (always so when firmware
    /// reads encoder counts, as in PIL and HIL).
    pub quantise: bool,
    /// TRAS: the paper's decoupled model (cross-coupling terms off).
    pub decoupled: bool,
    /// Where the plant started (shown only when not at 0, so that the papers' outputs stay).
    pub start: Start,
}

impl RunSettings {
    /// The settings of a simulation with `config`, on the decoupled model if `decoupled`,
    /// from `start`.
    pub fn of(config: &SimConfig, decoupled: bool, start: Start) -> Self {
        Self {
            substeps: config.substeps,
            noise_std: config.noise_std,
            seed: config.seed,
            quantise: config.quantise,
            decoupled,
            start,
        }
    }

    /// One line for the table header.
    fn line(&self, plant: PlantKind) -> String {
        let noise = if self.noise_std > 0.0 {
            format!("noise {} rad (seed {})", self.noise_std, self.seed)
        } else {
            "no noise".into()
        };
        let sensor = if self.quantise {
            "angles quantised to encoder counts"
        } else {
            "exact angles"
        };
        let model = match (plant, self.decoupled) {
            (PlantKind::Tras, true) => "decoupled model, inputs normalised to [-1, 1]",
            (PlantKind::Tras, false) => "coupled model, inputs normalised to [-1, 1]",
            (PlantKind::Trms, _) => "inputs in V",
        };
        let start = match self.start {
            Start::Zero => "",
            Start::Rest => "; from rest at the rig's rest angles",
        };
        format!(
            "settings: {} RK4 step(s) per period, {noise}, {sensor}; {model}{start}\n",
            self.substeps
        )
    }

    fn to_json(self) -> Value {
        let mut json = json!({
            "substeps": self.substeps,
            "noise_std": self.noise_std,
            "seed": self.seed,
            "quantise": self.quantise,
            "decoupled": self.decoupled,
        });
        if self.start != Start::Zero {
            json["start"] = self.start.name().into();
        }
        json
    }
}

/// Why an axis has no step metrics (rise, overshoot, settling, steady-state error): `-` in the
/// table, `null` in the JSON, explained by a footnote or a `missing_step_metrics` entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MissingStepMetrics {
    /// The reference changes inside the metric window (a square wave): step metrics need a
    /// single step.
    ReferenceVaries,
    /// The reference never leaves the initial output: there is no step to measure.
    NoStep,
    /// The output did not reach 90 % of the step or did not stay in a settling band by the end
    /// of the window.
    NotReached,
    /// The output or the command is not finite: the run diverged.
    Diverged,
}

impl MissingStepMetrics {
    /// Why the step metrics of an axis with metrics `m` are missing, if any shown one is;
    /// `reference_varies` when the reference is not constant over the metric window.
    pub fn of(m: &AxisMetrics, reference_varies: bool) -> Option<Self> {
        let step = m.shown_step_metrics();
        if !step.iter().any(Option::is_none) {
            None
        } else if reference_varies {
            Some(Self::ReferenceVaries)
        } else if ![m.mse, m.iae, m.iac, m.tv].iter().all(|v| v.is_finite()) {
            Some(Self::Diverged)
        } else if m.overshoot_pct.is_none() {
            Some(Self::NoStep)
        } else {
            Some(Self::NotReached)
        }
    }

    /// The explanation printed under the table and in the JSON.
    pub fn explanation(self) -> &'static str {
        match self {
            Self::ReferenceVaries => {
                "the reference changes inside the metric window (a square wave, PRBS, chirp): \
                 step metrics need a single step; MSE, IAE, IAC and TV cover the whole window"
            }
            Self::NoStep => "no step on this axis (its reference stays at the initial output)",
            Self::NotReached => {
                "not reached within the metric window (the output did not get to 90 % of the \
                 step, or did not stay inside the band)"
            }
            Self::Diverged => "the run diverged (non-finite output or command)",
        }
    }
}

/// Metrics of each axis over the scenario's windows, computed while the run streams past
/// ([`TickSink`]): constant memory for any run length.
///
/// Step metrics (rise, settling, overshoot, steady-state error) only apply where the reference
/// is constant over the window (a step from the initial state); over a square wave they are
/// `None` and only the integral indices are reported.
#[derive(Clone, Debug)]
pub struct ScenarioMetrics {
    axes: [AxisAccumulator; 2],
    has_step_metrics: [bool; 2],
}

impl ScenarioMetrics {
    /// Nothing seen yet of a run of `scenario`.
    pub fn new(scenario: &Scenario) -> Self {
        Self {
            axes: scenario
                .windows
                .map(|w| AxisAccumulator::new(w, Target::FirstReference)),
            has_step_metrics: core::array::from_fn(|i| {
                let w = &scenario.windows[i];
                scenario.reference[i].is_constant_on(w.start, w.end)
            }),
        }
    }

    /// The metrics of the ticks seen so far, per axis.
    pub fn finish(&self) -> [AxisMetrics; 2] {
        core::array::from_fn(|i| {
            let m = self.axes[i].finish();
            if self.has_step_metrics[i] {
                return m;
            }
            m.without_step_metrics()
        })
    }
}

impl TickSink for ScenarioMetrics {
    fn record(&mut self, tick: &Tick) -> Result<(), SinkError> {
        for (i, axis) in self.axes.iter_mut().enumerate() {
            axis.push(&AxisSample {
                t: tick.t,
                reference: tick.reference[i].0,
                output: tick.angle[i],
                command: tick.command[i],
            });
        }
        Ok(())
    }
}

/// [`ScenarioMetrics`] of a recorded run.
pub fn axis_metrics_of(traj: &Trajectory, scenario: &Scenario) -> [AxisMetrics; 2] {
    let mut metrics = ScenarioMetrics::new(scenario);
    // Recording into ScenarioMetrics cannot fail.
    let _ = traj.replay(&mut metrics);
    metrics.finish()
}

/// Per axis of `scenario`, why the step metrics in `axes` are missing, if they are.
pub fn missing_step_metrics(
    scenario: &Scenario,
    axes: &[AxisMetrics; 2],
) -> [Option<MissingStepMetrics>; 2] {
    core::array::from_fn(|i| {
        let w = &scenario.windows[i];
        let varies = !scenario.reference[i].is_constant_on(w.start, w.end);
        MissingStepMetrics::of(&axes[i], varies)
    })
}

impl RunReport {
    /// One JSON object: `{"plant", "controller", "scenario", "dt", "duration", "input_unit",
    /// "settings": {"substeps", "noise_std", "seed", "quantise", "decoupled"},
    /// "missing_step_metrics": {AXIS: reason or null}, "axes": {AXIS: {...}}}`.
    pub fn to_json(&self) -> Value {
        let axis = |m: &AxisMetrics| {
            json!({
                "rise_time": m.rise_time,
                "time_to_90": m.time_to_90,
                "overshoot_pct": m.overshoot_pct,
                "settling_time_2": m.settling_time_2,
                "settling_time_5": m.settling_time_5,
                "steady_state_error_pct": m.steady_state_error_pct,
                "mse": finite(m.mse),
                "iae": finite(m.iae),
                "iac": finite(m.iac),
                "tv": finite(m.tv),
            })
        };
        let [a, b] = self.plant.axes();
        json!({
            "plant": self.plant.name(),
            "controller": self.controller,
            "scenario": self.scenario,
            "dt": self.dt,
            "duration": self.duration,
            "input_unit": self.plant.input_unit(),
            "settings": self.settings.to_json(),
            "missing_step_metrics": {
                a: self.missing_step_metrics[0].map(MissingStepMetrics::explanation),
                b: self.missing_step_metrics[1].map(MissingStepMetrics::explanation),
            },
            "axes": { a: axis(&self.axes[0]), b: axis(&self.axes[1]) },
        })
    }

    /// A readable table of the metrics, one column per axis.
    pub fn table(&self) -> String {
        let [a, b] = self.plant.axes();
        let mut s = format!(
            "{} on {} with {} (dt = {} s, {} s)\n",
            self.scenario,
            self.plant.name(),
            self.controller,
            self.dt,
            self.duration
        );
        s += &self.settings.line(self.plant);
        s += &format!("{:<30}{:>14}{:>14}\n", "metric", a, b);
        let rows = |m: &AxisMetrics| {
            let [rise, to_90, overshoot, settle_2, settle_5, ss_error] = m.shown_step_metrics();
            [
                rise,
                to_90,
                overshoot,
                settle_2,
                settle_5,
                ss_error,
                finite(m.mse),
                finite(m.iae),
                finite(m.iac),
                finite(m.tv),
            ]
        };
        let unit = self.plant.input_unit();
        let names: [String; 10] = [
            "rise time 10-90 % (s)".into(),
            "time to 90 % (s)".into(),
            "overshoot (%)".into(),
            "settling time 2 % (s)".into(),
            "settling time 5 % (s)".into(),
            "steady-state error (%)".into(),
            "MSE (rad^2)".into(),
            "IAE (rad s)".into(),
            format!("IAC ({unit} s)"),
            format!("TV ({unit})"),
        ];
        for ((name, x), y) in names
            .iter()
            .zip(rows(&self.axes[0]))
            .zip(rows(&self.axes[1]))
        {
            s += &format!("{:<30}{:>14}{:>14}\n", name, cell(x), cell(y));
        }
        s += &self.footnotes();
        s
    }

    /// One line per reason for a `-` in the table, naming the axes it applies to.
    fn footnotes(&self) -> String {
        let mut s = String::new();
        let mut seen = Vec::new();
        for why in self.missing_step_metrics.iter().flatten() {
            if seen.contains(why) {
                continue;
            }
            seen.push(*why);
            let axes: Vec<&str> = self
                .plant
                .axes()
                .into_iter()
                .zip(self.missing_step_metrics)
                .filter(|(_, w)| w == &Some(*why))
                .map(|(axis, _)| axis)
                .collect();
            s += &format!("- on {}: {}\n", axes.join(" and "), why.explanation());
        }
        s
    }
}

/// A table cell: `-` where a metric does not apply, 4 decimals or scientific for small values.
fn cell(v: Option<f64>) -> String {
    match v {
        None => "-".into(),
        Some(v) if v != 0.0 && v.abs() < 0.01 => format!("{v:.3e}"),
        Some(v) => format!("{v:.4}"),
    }
}

/// Non-finite sums (a diverged run) become JSON `null`, never a misleading number.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}
