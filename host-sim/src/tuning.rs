//! Controller tuning by particle swarm optimisation: parameter sets with bounds, closed-loop
//! costs, and the tuned-parameter file.
//!
//! The optimiser is `twinrotor_design::pso_minimise` (TRAS paper Section 4, Eq. 22–23); this
//! module supplies what it minimises: a parameter vector → a controller → a run of the
//! *nonlinear* plant ([`crate::sim::simulate`]) → the metrics ([`crate::metrics`]) → one number.
//!
//! # Parameter sets
//!
//! [`parameters`] lists, per controller, what is tuned and within which bounds. Weights and
//! scale factors that span decades are searched on a log₁₀ scale ([`Scale::Log`]), so the
//! swarm spends as much effort on `[1, 10]` as on `[1000, 10000]`; PID gains, which may be 0 or
//! negative, on a linear scale. Everything not listed is fixed at the controller's defaults.
//!
//! - `dilqr` (TRAS): `q_h, r_h, q_v, r_v`, per plane `Q = diag(q, 0, 0, q)`, `R = r` on the
//!   printed Eq. 11/12 — the paper's PSO over Table 2's entries, read as docs/tras.md
//!   §Deviations (5) says.
//!   The observers stay at 5× / 0.25× the controller poles, back-calculation `k_t = 1`.
//!   `q ∈ [1, 10⁵]`, `r ∈ [10⁻², 10]` (log): Table 2 (the INTECO rig's `[dilqr.*]`) lies well
//!   inside. Note that an LQR gain depends on `Q/R` only, so each plane has one effective degree
//!   of freedom (`q/r`); the PSO's cost is flat along `q/r = const`, which costs it nothing but
//!   search effort. A failed design (or a tracking-unstable anti-windup) costs `+∞`.
//! - `fuzzy` (TRMS): `sf1, sf2, sf3, sf4, alpha`, shared by both axes as in Table 3 (limits
//!   ±24 / ±15 V kept). Log bounds around Table 3 (1/3, 1/40, 9/10, 4000, 2), about two decades
//!   each way: `sf1 ∈ [0.01, 10]`, `sf2 ∈ [10⁻³, 1]`, `sf3 ∈ [0.05, 10]`, `alpha ∈ [0.1, 20]`;
//!   `sf4 ∈ [20, 10⁴]` V (below ~12.4 V the pitch motor could not even hold the beam, which this
//!   controller must do without feed-forward).
//! - `ccpid` (TRAS): own `kp, ki, kd` per plane (`_h`, `_v`) and the two cross proportional
//!   paths `kp_vh` (vertical error → tail rotor, `cross[0]`) and `kp_hv` (horizontal error →
//!   main rotor, `cross[1]`); `T_f = 50 ms`, `T_t = 1 s` and the cross `ki`, `kd` fixed (0):
//!   the own integrators already remove the steady-state error, a cross integral would only
//!   move it between motors. Linear bounds: `kp ∈ [0, 10]`, `ki ∈ [0, 5]`, `kd ∈ [0, 5]` per own
//!   path (normalised output per rad; `twinrotor_rig::papers::inteco_ccpid()` lies inside), cross
//!   `kp ∈ [−2, 2]` (either sign can help). Observed: a cost on the plain step (`tras-step`)
//!   drives the horizontal `ki` to 0 (the azimuth is already type 1, and integral action only
//!   adds overshoot there), which leaves a steady offset from the main rotor's reaction torque
//!   and rejects the 25 s output disturbance poorly; tune on `tras-disturbance` (50 s) or
//!   `tras-square` (80 s) to keep integral action. The square waves also move one axis while the
//!   other holds still, which the step runs never do: the default gains were tuned there, so
//!   that a move of one reference does not throw the other axis out of its band.
//! - `lqr` (TRMS FF+LQR+PID): the diagonal `q1 … q6` of `Q` on `[θ, ψ, θ̇, ψ̇, ∫θ, ∫ψ]` with
//!   `R = I₂` ((a.13)'s structure), `q ∈ [1, 10⁴]` (log; (a.13) has 50 … 200).
//!
//! # Costs
//!
//! [`Cost`] is a weighted sum of [`CostTerm`]s, each summed over the two axes, computed on the
//! scenario's metric windows cut to the run length: `st+ov` (Eq. 24: 5 % settling time in s
//! plus overshoot in %, on the axes that take a step), `iae` (Eq. 36), `itae` (`∫ t |e| dt`,
//! `t` from the window's first sample), and the effort terms `iac` (`∫|u| dt`, Eq. 37) and `tv`
//! (`Σ|u_k − u_{k−1}|`, Eq. 38) in the rig's command unit (V on the TRMS, normalised on the
//! TRAS). A run with a non-finite output costs `+∞`. An effort term only holds a gain back if
//! the runs show what the gain costs: with ideal sensors a high gain hardly chatters, through
//! the encoders ([`Problem::through_encoders`], `tune --sensor encoder`) it does
//! (docs/tuning.md).
//!
//! # Bounds
//!
//! [`at_bounds`] lists the tuned values that ended within [`AT_BOUND_FRACTION`] of a search
//! bound (`tune` warns of each on standard error); [`parameters_with`] replaces search ranges
//! (`tune --bound NAME=LOW:HIGH`).
//!
//! # Tuned-parameter file (`tune --out`, read by `export --from`)
//!
//! One JSON object ([`TunedParams::to_json`], [`TunedParams::from_json`]):
//!
//! ```json
//! {
//!   "format": "twinrotor-tuned/1",
//!   "controller": "dilqr",
//!   "plant": "tras",
//!   "dt": 0.01,
//!   "parameters": { "q_h": 500.0, "r_h": 1.0, "q_v": 6000.0, "r_v": 0.2 },
//!   "tuning": { "cost": "st+ov", "best_cost": 12.3, "scenario": "tras-step",
//!               "duration": 20.0, "particles": 30, "iterations": 100, "seed": 1,
//!               "history": [20.1, 15.0, 12.3] }
//! }
//! ```
//!
//! `parameters` must name exactly the controller's [`parameters`] (values finite; they need not
//! lie inside the search bounds, but within [`Parameter::allowed`]: 100 × the bounds on a linear
//! scale, a factor 100 beyond them on a log scale, e.g. a CCPIDC `kp_h` within ±1000). `dt` is
//! the control period the parameters were tuned at (the rule of a rig's `[control] period_s`: a
//! whole number of µs, at most 1 s); the file is at most [`TunedParams::MAX_FILE_BYTES`];
//! `tuning` is provenance and optional when reading; `tune` adds to it `"sensor": "encoder"`
//! after a tuning through the encoders, `"bounds": {"q1": [1, 100000]}` for the ranges given by
//! `--bound`, and `"at_bound"` (`[{"parameter", "value", "bound", "side"}]`, side `lower` or
//! `upper`, see [`at_bounds`]) when a parameter ended at a bound; each only then. [`controller_from_params`] turns such a
//! file into a running controller.

use std::fmt;
use std::str::FromStr;

use serde_json::{Map, Value, json};
use twinrotor_core::Controller;
use twinrotor_core::dilqr::{Dilqr, DilqrConfig};
use twinrotor_core::fuzzy::{AxisConfig, FuzzyConfig, FuzzyController, Taskin};
use twinrotor_core::lqr::{LqrPid, LqrPidConfig};
use twinrotor_core::pid::{CrossCoupledPid, CrossCoupledPidConfig, PidGains};
use twinrotor_design::{DesignError, PsoConfig, pso_minimise, trms_integral_lqr};
use twinrotor_plant::TrasPlane;
use twinrotor_rig::bounded::ReadError;
use twinrotor_rig::{Rig, RigError};

use crate::controllers::ControllerPlant as _;
use crate::controllers::{Arithmetic, ControllerError, ControllerId, dilqr_config_with};
use crate::metrics::{AxisSeries, Window};
use crate::plant::{PlantModel, PlantModelError};
use crate::report::axis_metrics_of;
use crate::rig::RigChoiceError;
use crate::scenario::{MetricWindow, PlantKind, Scenario};
use crate::sim::SimError;
use crate::tick::{ConfigError, SimConfig, TickSink as _, Trajectory};

/// The `format` tag of a tuned-parameter file.
pub const FORMAT: &str = "twinrotor-tuned/1";

/// Default run length of a tuning run, s: the TRMS's first Taskin step (the case-1 metric
/// window is `[0, 20)`), and 20 s of the TRAS step.
pub const DEFAULT_DURATION: f64 = 20.0;

/// How the swarm moves along a parameter's axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// The position is the value.
    Linear,
    /// The position is `log₁₀` of the value (bounds must be positive).
    Log,
}

/// One tuned parameter and its search interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameter {
    /// Name (the key in the tuned-parameter file).
    pub name: &'static str,
    /// What it is, with its unit.
    pub description: &'static str,
    /// Lower bound (value, not position).
    pub low: f64,
    /// Upper bound.
    pub high: f64,
    /// Search scale.
    pub scale: Scale,
}

impl Parameter {
    const fn log(name: &'static str, description: &'static str, low: f64, high: f64) -> Self {
        Self {
            name,
            description,
            low,
            high,
            scale: Scale::Log,
        }
    }

    const fn linear(name: &'static str, description: &'static str, low: f64, high: f64) -> Self {
        Self {
            name,
            description,
            low,
            high,
            scale: Scale::Linear,
        }
    }

    /// The PSO bounds (in position space).
    pub fn position_bounds(&self) -> (f64, f64) {
        match self.scale {
            Scale::Linear => (self.low, self.high),
            Scale::Log => (self.low.log10(), self.high.log10()),
        }
    }

    /// The values a tuned-parameter file may give (they need not lie inside the search
    /// bounds, but must be of the same magnitude): on a linear scale `|v| <= 100 ·
    /// max(|low|, |high|)`, on a log scale `[low / 100, high · 100]`. Beyond that a gain or
    /// weight is no longer one of this controller on a lab rig (a CCPIDC gain of 1e30).
    pub fn allowed(&self) -> (f64, f64) {
        match self.scale {
            Scale::Linear => {
                let m = 100.0 * self.low.abs().max(self.high.abs());
                (-m, m)
            }
            Scale::Log => (self.low / 100.0, self.high * 100.0),
        }
    }

    /// The value at a PSO position.
    pub fn value_at(&self, position: f64) -> f64 {
        match self.scale {
            Scale::Linear => position,
            Scale::Log => 10f64.powf(position),
        }
    }
}

const DILQR_PARAMETERS: [Parameter; 4] = [
    Parameter::log("q_h", "horizontal Q = diag(q, 0, 0, q)", 1.0, 1e5),
    Parameter::log("r_h", "horizontal R", 1e-2, 10.0),
    Parameter::log("q_v", "vertical Q = diag(q, 0, 0, q)", 1.0, 1e5),
    Parameter::log("r_v", "vertical R", 1e-2, 10.0),
];

const FUZZY_PARAMETERS: [Parameter; 5] = [
    Parameter::log("sf1", "SF1, lambda scale, 1/(rad/s)", 0.01, 10.0),
    Parameter::log("sf2", "SF2, error-rate scale, 1/(rad/s)", 1e-3, 1.0),
    Parameter::log("sf3", "SF3, error scale, 1/rad", 0.05, 10.0),
    Parameter::log("sf4", "SF4, output scale, V", 20.0, 1e4),
    Parameter::log("alpha", "alpha in lambda = edot + alpha e, 1/s", 0.1, 20.0),
];

const CCPID_PARAMETERS: [Parameter; 8] = [
    Parameter::linear("kp_h", "horizontal own kp, 1/rad", 0.0, 10.0),
    Parameter::linear("ki_h", "horizontal own ki, 1/(rad s)", 0.0, 5.0),
    Parameter::linear("kd_h", "horizontal own kd, s/rad", 0.0, 5.0),
    Parameter::linear("kp_v", "vertical own kp, 1/rad", 0.0, 10.0),
    Parameter::linear("ki_v", "vertical own ki, 1/(rad s)", 0.0, 5.0),
    Parameter::linear("kd_v", "vertical own kd, s/rad", 0.0, 5.0),
    Parameter::linear("kp_vh", "cross kp, vertical error to u_h", -2.0, 2.0),
    Parameter::linear("kp_hv", "cross kp, horizontal error to u_v", -2.0, 2.0),
];

/// `R` of a tuned FF+LQR+PID: the identity on `[u_p, u_y]` (only `Q` is tuned).
const LQR_TUNED_R: [f64; 2] = [1.0, 1.0];

const LQR_PARAMETERS: [Parameter; 6] = [
    Parameter::log("q1", "Q weight on pitch", 1.0, 1e4),
    Parameter::log("q2", "Q weight on yaw", 1.0, 1e4),
    Parameter::log("q3", "Q weight on pitch rate", 1.0, 1e4),
    Parameter::log("q4", "Q weight on yaw rate", 1.0, 1e4),
    Parameter::log("q5", "Q weight on the pitch integral", 1.0, 1e4),
    Parameter::log("q6", "Q weight on the yaw integral", 1.0, 1e4),
];

/// The tuned parameters of `kind`, in the order of a parameter vector.
pub fn parameters(kind: ControllerId) -> &'static [Parameter] {
    match kind {
        ControllerId::Dilqr => &DILQR_PARAMETERS,
        ControllerId::Fuzzy => &FUZZY_PARAMETERS,
        ControllerId::Ccpid => &CCPID_PARAMETERS,
        ControllerId::Lqr => &LQR_PARAMETERS,
    }
}

/// How close to a search bound a tuned value must end to be reported ([`at_bounds`]): this
/// fraction of the parameter's search range, measured in PSO position (on a log scale a
/// fraction of the decades: 1 % of `[1, 10⁴]` is a factor 10^0.04 ≈ 1.1 from either end).
pub const AT_BOUND_FRACTION: f64 = 0.01;

/// Which end of its search range a parameter reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The lower bound.
    Low,
    /// The upper bound.
    High,
}

impl Side {
    /// `"lower"` or `"upper"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Low => "lower",
            Self::High => "upper",
        }
    }
}

/// A tuned parameter that ended at (within [`AT_BOUND_FRACTION`] of) a search bound: the
/// optimum may lie beyond it, or the cost rewards the parameter without limit (a gain that only
/// an effort term would hold back).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundHit {
    /// The parameter's name.
    pub name: &'static str,
    /// Its tuned value.
    pub value: f64,
    /// The bound it ended at.
    pub bound: f64,
    /// Which bound.
    pub side: Side,
}

impl BoundHit {
    /// The warning line (without `warning: `): the parameter, its value, the bound, and what to
    /// do about it.
    pub fn message(&self) -> String {
        format!(
            "tuned {} = {} ended at its {} search bound {} (within {} % of the search range): \
             widen or fix the bound (--bound {}=LOW:HIGH), or, if only the bound holds a gain \
             back, add an effort term (--cost iae,tv:W with --sensor encoder; docs/tuning.md)",
            self.name,
            twinrotor_rig::readable(self.value),
            self.side.name(),
            twinrotor_rig::readable(self.bound),
            AT_BOUND_FRACTION * 100.0,
            self.name
        )
    }

    /// The JSON object of the tuned-parameter file's `tuning.at_bound` list.
    pub fn to_json(&self) -> Value {
        json!({
            "parameter": self.name,
            "value": self.value,
            "bound": self.bound,
            "side": self.side.name(),
        })
    }
}

/// The `values` (in `params` order) that lie within [`AT_BOUND_FRACTION`] of the search range
/// of a bound of their parameter, in parameter order.
pub fn at_bounds(params: &[Parameter], values: &[f64]) -> Vec<BoundHit> {
    params
        .iter()
        .zip(values)
        .filter_map(|(p, &value)| {
            let (lo, hi) = p.position_bounds();
            let x = match p.scale {
                Scale::Linear => value,
                Scale::Log => value.log10(),
            };
            let margin = AT_BOUND_FRACTION * (hi - lo);
            let side = if x <= lo + margin {
                Side::Low
            } else if x >= hi - margin {
                Side::High
            } else {
                return None;
            };
            let bound = match side {
                Side::Low => p.low,
                Side::High => p.high,
            };
            Some(BoundHit {
                name: p.name,
                value,
                bound,
                side,
            })
        })
        .collect()
}

/// A search range given on the command line, `NAME=LOW:HIGH` (`tune --bound`).
#[derive(Clone, Debug, PartialEq)]
pub struct BoundOverride {
    /// The parameter's name.
    pub name: String,
    /// New lower bound.
    pub low: f64,
    /// New upper bound.
    pub high: f64,
}

impl FromStr for BoundOverride {
    type Err = TuningError;
    fn from_str(s: &str) -> Result<Self, TuningError> {
        let bad =
            || TuningError::Invalid(format!("bound '{s}' is not NAME=LOW:HIGH (e.g. q1=1:1e5)"));
        let (name, range) = s.split_once('=').ok_or_else(bad)?;
        let (low, high) = range.split_once(':').ok_or_else(bad)?;
        let number = |v: &str| v.trim().parse::<f64>().map_err(|_| bad());
        Ok(Self {
            name: name.trim().to_string(),
            low: number(low)?,
            high: number(high)?,
        })
    }
}

/// `kind`'s [`parameters`] with the search ranges of `overrides` (each naming one of them,
/// once; `low < high`, both within [`Parameter::allowed`], positive on a log scale).
pub fn parameters_with(
    kind: ControllerId,
    overrides: &[BoundOverride],
) -> Result<Vec<Parameter>, TuningError> {
    let mut params = parameters(kind).to_vec();
    for (n, o) in overrides.iter().enumerate() {
        let Some(p) = params.iter_mut().find(|p| p.name == o.name) else {
            let names: Vec<&str> = parameters(kind).iter().map(|p| p.name).collect();
            return Err(TuningError::Invalid(format!(
                "--bound: {} has no parameter '{}' (its parameters: {})",
                kind.name(),
                o.name,
                names.join(", ")
            )));
        };
        if overrides[..n].iter().any(|e| e.name == o.name) {
            return Err(TuningError::Invalid(format!(
                "--bound: parameter '{}' given twice",
                o.name
            )));
        }
        let (min, max) = p.allowed();
        if !(o.low < o.high && min <= o.low && o.high <= max) {
            return Err(TuningError::Invalid(format!(
                "--bound {}={}:{}: the bounds must satisfy low < high within [{}, {}] (the \
                 values a tuned-parameter file may give)",
                o.name,
                twinrotor_rig::readable(o.low),
                twinrotor_rig::readable(o.high),
                twinrotor_rig::readable(min),
                twinrotor_rig::readable(max)
            )));
        }
        p.low = o.low;
        p.high = o.high;
    }
    Ok(params)
}

/// Why a tuning problem, a tuned configuration or a tuned-parameter file was rejected: one
/// line naming the value, with the cause where there is one.
#[derive(Debug, thiserror::Error)]
pub enum TuningError {
    /// A value was rejected: the one-line reason naming it.
    #[error("{0}")]
    Invalid(String),
    /// The rig's settings are missing or rejected.
    #[error(transparent)]
    Rig(#[from] RigError),
    /// The rig is of another plant.
    #[error(transparent)]
    RigChoice(#[from] RigChoiceError),
    /// The plant model could not be built.
    #[error(transparent)]
    Plant(#[from] PlantModelError),
    /// The controller could not be named or built.
    #[error(transparent)]
    Controller(#[from] ControllerError),
    /// The controller rejected its tuned configuration.
    #[error("{} configuration rejected: {error:?}", .controller.name())]
    Rejected {
        /// The controller.
        controller: ControllerId,
        /// Its reason.
        error: twinrotor_core::antiwindup::ConfigError,
    },
    /// The LQR design of a parameter set failed.
    #[error("LQR design failed: {0}")]
    Lqr(#[source] DesignError),
    /// The particle swarm could not run.
    #[error("PSO: {0}")]
    Pso(#[source] DesignError),
    /// The run's settings are unusable.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A run stopped early.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A tuned-parameter file is not JSON.
    #[error("not a JSON object: {0}")]
    Json(#[source] serde_json::Error),
    /// A tuned-parameter file could not be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// A tuned-parameter file was rejected (its path in front).
    #[error("{shown}: {source}")]
    InFile {
        /// The file as given.
        shown: String,
        /// Why.
        source: Box<TuningError>,
    },
}

/// A controller's complete configuration, built from a parameter vector.
#[derive(Clone, Debug, PartialEq)]
pub enum TunedConfig {
    /// Taskin fuzzy controller.
    Fuzzy(FuzzyConfig),
    /// FF+LQR+PID.
    Lqr(LqrPidConfig),
    /// DILQRC (gains for one control period).
    Dilqr(DilqrConfig),
    /// Cross-coupled PID.
    Ccpid(CrossCoupledPidConfig),
}

impl TunedConfig {
    /// The configuration of `kind` with the parameter `values` (in [`parameters`] order) at
    /// control period `dt` (the DILQRC's discrete gains depend on it), on the paper's rig.
    pub fn new(kind: ControllerId, values: &[f64], dt: f64) -> Result<Self, TuningError> {
        Self::on_rig(kind, values, dt, &crate::rig::paper(kind.plant()))
    }

    /// [`Self::new`] on `rig`: what is not tuned (limits, plausibility, anti-windup, filter
    /// constants, DILQRC model and observer speed) comes from the rig's controller table, and
    /// the LQR is designed on the rig's plant.
    pub fn on_rig(
        kind: ControllerId,
        values: &[f64],
        dt: f64,
        rig: &Rig,
    ) -> Result<Self, TuningError> {
        let expected = parameters(kind).len();
        if values.len() != expected {
            return Err(TuningError::Invalid(format!(
                "{} takes {expected} parameters, got {}",
                kind.name(),
                values.len()
            )));
        }
        crate::rig::check_kind(rig, kind.plant(), &format!("rig \"{}\"", rig.name))?;
        // The controllers run in f32: a value beyond its range would become ±∞ there.
        for (p, v) in parameters(kind).iter().zip(values) {
            if !(v.is_finite() && v.abs() <= f64::from(f32::MAX)) {
                return Err(TuningError::Invalid(format!(
                    "parameter '{}' = {} is not a finite f32 (|value| <= {:e})",
                    p.name,
                    twinrotor_rig::readable(*v),
                    f32::MAX
                )));
            }
            let (low, high) = p.allowed();
            if !(low..=high).contains(v) {
                return Err(TuningError::Invalid(format!(
                    "parameter '{}' = {} is outside its allowed range [{}, {}] ({} the search \
                     bounds [{}, {}])",
                    p.name,
                    twinrotor_rig::readable(*v),
                    twinrotor_rig::readable(low),
                    twinrotor_rig::readable(high),
                    match p.scale {
                        Scale::Linear => "100 x",
                        Scale::Log => "/ and x 100 beyond",
                    },
                    p.low,
                    p.high
                )));
            }
        }
        let f = |v: f64| v as f32;
        let config = match kind {
            ControllerId::Dilqr => Self::Dilqr(dilqr_config_with(rig, dt, |p| {
                let (q, r) = match p {
                    TrasPlane::Horizontal => (values[0], values[1]),
                    TrasPlane::Vertical => (values[2], values[3]),
                };
                Ok(([q, 0.0, 0.0, q], r))
            })?),
            ControllerId::Fuzzy => {
                let base = rig.fuzzy_config()?;
                let axis = |base: &AxisConfig| AxisConfig {
                    sf_lambda: f(values[0]),
                    sf_rate: f(values[1]),
                    sf_error: f(values[2]),
                    sf_output: f(values[3]),
                    alpha: f(values[4]),
                    limits: base.limits,
                };
                let [p, y] = &base.axes;
                Self::Fuzzy(FuzzyConfig {
                    axes: [axis(p), axis(y)],
                    ..base
                })
            }
            ControllerId::Ccpid => {
                let base = rig.ccpid_config()?;
                let own = |i: usize, g: &PidGains| PidGains {
                    kp: f(values[i]),
                    ki: f(values[i + 1]),
                    kd: f(values[i + 2]),
                    tf: g.tf,
                };
                let cross = |v: f64, g: &PidGains| PidGains {
                    kp: f(v),
                    ki: 0.0,
                    kd: 0.0,
                    tf: g.tf,
                };
                Self::Ccpid(CrossCoupledPidConfig {
                    own: [own(0, &base.own[0]), own(3, &base.own[1])],
                    cross: [
                        cross(values[6], &base.cross[0]),
                        cross(values[7], &base.cross[1]),
                    ],
                    ..base
                })
            }
            ControllerId::Lqr => {
                let q: [f64; 6] = core::array::from_fn(|i| values[i]);
                let design = trms_integral_lqr(&crate::rig::trms(rig)?, q, LQR_TUNED_R)
                    .map_err(TuningError::Lqr)?;
                Self::Lqr(LqrPidConfig {
                    k: design.k.map(|row| row.map(f)),
                    ..rig.lqr_config()?
                })
            }
        };
        if !config.gains_finite() {
            return Err(TuningError::Invalid(format!(
                "the {} gains designed from these parameters are not finite in f32",
                kind.name()
            )));
        }
        Ok(config)
    }

    /// Whether every designed gain is finite (the parameters themselves are checked apart).
    fn gains_finite(&self) -> bool {
        let finite = |v: &[f32]| v.iter().all(|x| x.is_finite());
        match self {
            Self::Fuzzy(_) | Self::Ccpid(_) => true,
            Self::Lqr(c) => c.k.iter().all(|row| finite(row)),
            Self::Dilqr(c) => c.planes.iter().all(|g| {
                g.a_d.iter().all(|row| finite(row))
                    && finite(&g.b_d)
                    && finite(&g.l)
                    && finite(&g.k)
                    && g.k_e.is_finite()
            }),
        }
    }

    /// Which controller this configures.
    pub fn kind(&self) -> ControllerId {
        match self {
            Self::Fuzzy(_) => ControllerId::Fuzzy,
            Self::Lqr(_) => ControllerId::Lqr,
            Self::Dilqr(_) => ControllerId::Dilqr,
            Self::Ccpid(_) => ControllerId::Ccpid,
        }
    }

    /// The controller, running at period `dt` (for the DILQRC: the period the configuration
    /// was built for).
    pub fn build(&self, dt: f64) -> Result<Box<dyn Controller>, TuningError> {
        let dt = dt as f32;
        let bad = |error| TuningError::Rejected {
            controller: self.kind(),
            error,
        };
        Ok(match self {
            Self::Fuzzy(c) => Box::new(FuzzyController::new(dt, Taskin, *c)),
            Self::Lqr(c) => Box::new(LqrPid::new(dt, *c).map_err(bad)?),
            Self::Dilqr(c) => Box::new(Dilqr::new(dt, *c).map_err(bad)?),
            Self::Ccpid(c) => Box::new(CrossCoupledPid::new(dt, *c).map_err(bad)?),
        })
    }
}

/// One term of a tuning cost, summed over the axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CostTerm {
    /// Eq. 24: 5 % settling time (s) + overshoot (%), on each axis with a step. An axis that
    /// has not settled by the end of its window costs the window length (s) + 100 + its final
    /// error (% of the step) instead: more than any settled response (settling time ≤ window,
    /// overshoot ≤ 100 % for any sane one), finite, and graded, so that the swarm can still
    /// rank unsettled particles and move towards settling ones (with a flat penalty a swarm
    /// that starts with no settled particle in some axis has nothing to follow).
    SettlingPlusOvershoot,
    /// `∫|r − y| dt` (Eq. 36).
    Iae,
    /// `∫ (t − t₀) |r − y| dt`, `t₀` the window's first sample.
    Itae,
    /// Effort: `∫|u| dt` (Eq. 37, the command held over each period), in rig units × s (V s on
    /// the TRMS, normalised output × s on the TRAS).
    Iac,
    /// Effort: the command's total variation `Σ|u_k − u_{k−1}|` (Eq. 38), in rig units (V on
    /// the TRMS, normalised output on the TRAS): what a high-gain design spends on chatter.
    Tv,
}

impl CostTerm {
    /// Command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::SettlingPlusOvershoot => "st+ov",
            Self::Iae => "iae",
            Self::Itae => "itae",
            Self::Iac => "iac",
            Self::Tv => "tv",
        }
    }

    /// Every term, in the order of the error message.
    pub const ALL: [Self; 5] = [
        Self::SettlingPlusOvershoot,
        Self::Iae,
        Self::Itae,
        Self::Iac,
        Self::Tv,
    ];
}

impl FromStr for CostTerm {
    type Err = TuningError;
    fn from_str(s: &str) -> Result<Self, TuningError> {
        Self::ALL
            .into_iter()
            .find(|t| t.name() == s)
            .ok_or_else(|| {
                TuningError::Invalid(format!(
                    "unknown cost '{s}' (expected st+ov, iae, itae, iac or tv)"
                ))
            })
    }
}

/// A weighted sum of cost terms: `st+ov`, `iae:1,st+ov:0.1`, `iae,tv:0.01` (a missing weight
/// is 1). Every term is summed over the two axes, each on its metric window cut to the run
/// length.
#[derive(Clone, Debug, PartialEq)]
pub struct Cost {
    terms: Vec<(CostTerm, f64)>,
}

impl Cost {
    /// The terms and their weights.
    pub fn terms(&self) -> &[(CostTerm, f64)] {
        &self.terms
    }

    fn uses(&self, term: CostTerm) -> bool {
        self.terms.iter().any(|(t, _)| *t == term)
    }

    /// The cost of a recorded run of `scenario` (`+∞` if an output is not finite).
    pub fn evaluate(&self, trajectory: &Trajectory, scenario: &Scenario) -> f64 {
        if trajectory.angle.iter().flatten().any(|y| !y.is_finite()) {
            return f64::INFINITY;
        }
        let end = trajectory.t.last().copied().unwrap_or(0.0);
        let metrics = axis_metrics_of(trajectory, scenario);
        let mut total = 0.0;
        for (i, (m, w)) in metrics.iter().zip(&scenario.windows).enumerate() {
            let series = trajectory.axis(i);
            let window = *w;
            for &(term, weight) in &self.terms {
                let value = match term {
                    CostTerm::SettlingPlusOvershoot => {
                        if has_step(scenario, i) {
                            let length = w.end.min(end) - w.start;
                            st_plus_ov(
                                m.settling_time_5,
                                m.overshoot_pct,
                                m.steady_state_error_pct,
                                length,
                            )
                        } else {
                            0.0
                        }
                    }
                    CostTerm::Iae => m.iae,
                    CostTerm::Itae => itae(&series, &window),
                    CostTerm::Iac => m.iac,
                    CostTerm::Tv => m.tv,
                };
                total += weight * value;
            }
        }
        if total.is_nan() { f64::INFINITY } else { total }
    }
}

impl FromStr for Cost {
    type Err = TuningError;
    fn from_str(s: &str) -> Result<Self, TuningError> {
        let mut terms = Vec::new();
        for part in s.split(',') {
            let (name, weight) = match part.split_once(':') {
                Some((name, w)) => {
                    let w: f64 = w.trim().parse().map_err(|_| {
                        TuningError::Invalid(format!(
                            "cost weight '{w}' of '{name}' is not a number"
                        ))
                    })?;
                    (name, w)
                }
                None => (part, 1.0),
            };
            if !(weight.is_finite() && weight >= 0.0) {
                return Err(TuningError::Invalid(format!(
                    "cost weights must be finite and >= 0, got {weight}"
                )));
            }
            let term: CostTerm = name.trim().parse()?;
            if terms.iter().any(|(t, _)| *t == term) {
                return Err(TuningError::Invalid(format!(
                    "cost term '{}' given twice",
                    term.name()
                )));
            }
            terms.push((term, weight));
        }
        Ok(Self { terms })
    }
}

impl fmt::Display for Cost {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (n, (term, weight)) in self.terms.iter().enumerate() {
            let sep = if n == 0 { "" } else { "," };
            if *weight == 1.0 {
                write!(f, "{sep}{}", term.name())?;
            } else {
                write!(f, "{sep}{}:{weight}", term.name())?;
            }
        }
        Ok(())
    }
}

/// Eq. 24 for one axis: `ST + OV` (s + %), or, if the output has not settled (or the
/// overshoot is undefined), `window_length + 100 + final_error_pct` (`final_error_pct`: `|r − y|`
/// at the window's last sample in % of the step; 100 if unknown).
pub fn st_plus_ov(
    settling_time_5: Option<f64>,
    overshoot_pct: Option<f64>,
    final_error_pct: Option<f64>,
    window_length: f64,
) -> f64 {
    match (settling_time_5, overshoot_pct) {
        (Some(st), Some(ov)) => st + ov,
        _ => window_length + 100.0 + final_error_pct.unwrap_or(100.0),
    }
}

/// `∫ (t − t₀) |r − y| dt` over the samples with `start <= t < end`, `t₀` the first of them,
/// by the trapezoid rule (as the IAE of [`crate::metrics`]); 0 for fewer than two samples.
pub fn itae(series: &AxisSeries, window: &Window) -> f64 {
    let samples = series
        .t
        .iter()
        .zip(series.reference.iter().zip(series.output))
        .filter(|(t, _)| (window.start..window.end).contains(*t))
        .map(|(&t, (r, y))| (t, (r - y).abs()));
    let mut t0 = None;
    let mut previous: Option<(f64, f64)> = None;
    let mut sum = 0.0;
    for (t, e) in samples {
        let start = *t0.get_or_insert(t);
        let weighted = (t - start) * e;
        if let Some((t_prev, w_prev)) = previous {
            sum += 0.5 * (w_prev + weighted) * (t - t_prev);
        }
        previous = Some((t, weighted));
    }
    sum
}

/// Whether axis `i` of `scenario` takes a step over its metric window: a constant reference
/// there, different from the initial angle 0.
pub fn has_step(scenario: &Scenario, i: usize) -> bool {
    let w = &scenario.windows[i];
    let r = &scenario.reference[i];
    r.is_constant_on(w.start, w.end) && r.value(w.start).abs() >= 1e-9
}

/// How the costs on several plants make one cost.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aggregate {
    /// Their mean.
    Mean,
    /// The largest (the worst case).
    Worst,
}

impl Aggregate {
    /// Name in output and provenance.
    pub fn name(self) -> &'static str {
        match self {
            Self::Mean => "mean",
            Self::Worst => "worst-case",
        }
    }

    /// Combine `costs` (non-empty; `+∞` if any is).
    pub fn of(self, costs: &[f64]) -> f64 {
        match self {
            Self::Mean => costs.iter().sum::<f64>() / costs.len().max(1) as f64,
            Self::Worst => costs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

/// What is tuned: a controller on one or several plants through a scenario, with a cost.
#[derive(Clone, Debug)]
pub struct Problem {
    kind: ControllerId,
    scenario: Scenario,
    sim: SimConfig,
    cost: Cost,
    /// The plants every parameter set runs on (the nominal one unless [`Problem::robust`]).
    plants: Vec<PlantModel>,
    aggregate: Aggregate,
    /// The rig whose untuned settings and nominal plant the problem uses.
    rig: Rig,
    /// What is tuned, within which bounds ([`parameters`] unless [`Problem::with_bounds`]).
    params: Vec<Parameter>,
    /// Whether each run goes through the firmware runtime on encoder counts
    /// ([`Problem::through_encoders`]) instead of feeding the controller the true angles.
    encoders: bool,
}

impl Problem {
    /// `kind` through `scenario` (run for `duration` s at period `dt`, one RK4 step per period,
    /// no noise), scored by `cost`. Checks that everything fits together.
    pub fn new(
        kind: ControllerId,
        scenario: Scenario,
        dt: f64,
        duration: f64,
        cost: Cost,
    ) -> Result<Self, TuningError> {
        if scenario.plant != kind.plant() {
            return Err(TuningError::Invalid(format!(
                "scenario '{}' is for the {}, controller '{}' for the {}",
                scenario.name,
                scenario.plant.name(),
                kind.name(),
                kind.plant().name()
            )));
        }
        let sim = SimConfig {
            dt,
            duration,
            ..SimConfig::for_scenario(&scenario)
        };
        sim.validate()?;
        if cost.uses(CostTerm::SettlingPlusOvershoot) {
            let windows: &[MetricWindow; 2] = &scenario.windows;
            for (i, (r, w)) in scenario.reference.iter().zip(windows).enumerate() {
                if !r.is_constant_on(w.start, w.end.min(duration + dt)) {
                    return Err(TuningError::Invalid(format!(
                        "cost st+ov needs step references, but axis {} of '{}' is not constant \
                         over its metric window",
                        scenario.plant.axes()[i],
                        scenario.name
                    )));
                }
            }
            if !(0..2).any(|i| has_step(&scenario, i)) {
                return Err(TuningError::Invalid(format!(
                    "cost st+ov: '{}' has no step",
                    scenario.name
                )));
            }
        }
        Ok(Self {
            kind,
            // Every particle runs it: its moving reference is computed once.
            scenario: scenario.sampled(sim.dt, sim.ticks()),
            sim,
            cost,
            plants: vec![PlantModel::nominal(kind.plant(), false)],
            aggregate: Aggregate::Mean,
            rig: crate::rig::paper(kind.plant()),
            params: parameters(kind).to_vec(),
            encoders: false,
        })
    }

    /// The same problem with every run through the firmware runtime on the rig's encoder
    /// counts (`run --sensor encoder`: 16-bit counters, the rate filter, the control loop), so
    /// that the cost sees the command chatter that quantised angles and the derived rates cause
    /// through a high gain. Call after [`Self::on_rig`] (the period must be the rig's, the
    /// firmware's); the plants stay those of the problem (nominal or [`Self::robust`]).
    pub fn through_encoders(mut self) -> Result<Self, TuningError> {
        if self.sim.dt != self.rig.control.period_s {
            return Err(TuningError::Invalid(format!(
                "the encoder path runs at the rig's period {} s, not {} s",
                self.rig.control.period_s, self.sim.dt
            )));
        }
        self.encoders = true;
        Ok(self)
    }

    /// Whether the runs go through the firmware runtime on encoder counts.
    pub fn encoders(&self) -> bool {
        self.encoders
    }

    /// The same problem with the search ranges of `overrides` ([`parameters_with`]).
    pub fn with_bounds(mut self, overrides: &[BoundOverride]) -> Result<Self, TuningError> {
        self.params = parameters_with(self.kind, overrides)?;
        Ok(self)
    }

    /// The tuned parameters and their search ranges, in the order of a parameter vector.
    pub fn parameters(&self) -> &[Parameter] {
        &self.params
    }

    /// The same problem on `rig` (its nominal plant and untuned settings); call before
    /// [`Self::robust`].
    pub fn on_rig(mut self, rig: Rig) -> Result<Self, TuningError> {
        crate::rig::check_kind(&rig, self.kind.plant(), &format!("rig \"{}\"", rig.name))?;
        self.plants = vec![PlantModel::of_rig(&rig, false)?];
        self.rig = rig;
        Ok(self)
    }

    /// The rig.
    pub fn rig(&self) -> &Rig {
        &self.rig
    }

    /// The same problem with its cost taken over `plants` (the same set for every parameter
    /// vector), combined by `aggregate`: robust tuning.
    pub fn robust(
        mut self,
        plants: Vec<PlantModel>,
        aggregate: Aggregate,
    ) -> Result<Self, TuningError> {
        if plants.is_empty() {
            return Err(TuningError::Invalid(
                "robust tuning needs at least one plant".into(),
            ));
        }
        if let Some(p) = plants.iter().find(|p| p.kind() != self.kind.plant()) {
            return Err(TuningError::Invalid(format!(
                "a {} plant cannot run the {} controller",
                p.kind().name(),
                self.kind.name()
            )));
        }
        self.plants = plants;
        self.aggregate = aggregate;
        Ok(self)
    }

    /// The plants the cost runs on.
    pub fn plants(&self) -> &[PlantModel] {
        &self.plants
    }

    /// How the costs on the plants are combined.
    pub fn aggregate(&self) -> Aggregate {
        self.aggregate
    }

    /// The controller tuned.
    pub fn kind(&self) -> ControllerId {
        self.kind
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The simulation settings.
    pub fn sim(&self) -> &SimConfig {
        &self.sim
    }

    /// The cost.
    pub fn cost(&self) -> &Cost {
        &self.cost
    }

    /// The closed-loop run with parameter `values` on the nominal plant.
    pub fn simulate(&self, values: &[f64]) -> Result<Trajectory, TuningError> {
        let nominal = PlantModel::of_rig(&self.rig, false)?;
        self.simulate_on(values, &nominal)
    }

    /// The closed-loop run with parameter `values` on `plant`.
    pub fn simulate_on(
        &self,
        values: &[f64],
        plant: &PlantModel,
    ) -> Result<Trajectory, TuningError> {
        if self.encoders {
            return self.simulate_through_encoders(values, plant);
        }
        let mut controller =
            TunedConfig::on_rig(self.kind, values, self.sim.dt, &self.rig)?.build(self.sim.dt)?;
        let mut trajectory = Trajectory::with_capacity(self.sim.ticks());
        plant.simulate_into(
            controller.as_mut(),
            &self.scenario,
            &self.sim,
            &mut trajectory,
        )?;
        Ok(trajectory)
    }

    /// The run of [`Self::through_encoders`]: the rig with `values` written into it (as
    /// `export` does), its firmware runtime in lockstep with `plant` (as `run --sensor
    /// encoder` runs it on the rig's plant).
    fn simulate_through_encoders(
        &self,
        values: &[f64],
        plant: &PlantModel,
    ) -> Result<Trajectory, TuningError> {
        use crate::pil::{HostRuntime, LockstepConfig, handshake, lockstep::run_lockstep_into};
        let params = TunedParams {
            controller: self.kind,
            dt: self.sim.dt,
            values: values.to_vec(),
            tuning: None,
        };
        let rig = with_tuned(&self.rig, &params)?;
        let runtime = |e: crate::pil::PilError| TuningError::Invalid(e.to_string());
        let mut target =
            HostRuntime::for_rig_arith(self.kind, Arithmetic::F32, &rig).map_err(runtime)?;
        let handshake = handshake(self.kind, Arithmetic::F32, &rig).map_err(runtime)?;
        let config = LockstepConfig {
            dt: self.sim.dt,
            duration: self.sim.duration,
            substeps: self.sim.substeps,
        };
        let mut trajectory = Trajectory::with_capacity(self.sim.ticks());
        let start = self.scenario.start;
        let mut sink = |tick: &crate::tick::Tick, _: &_| trajectory.record(tick);
        match plant {
            PlantModel::Trms(p) => run_lockstep_into(
                p,
                start.state(p),
                &self.scenario,
                &config,
                &handshake,
                &[],
                &mut crate::pil::console::Silent,
                &mut target,
                &mut |_| {},
                &mut sink,
            ),
            PlantModel::Tras(p) => run_lockstep_into(
                p,
                start.state(p),
                &self.scenario,
                &config,
                &handshake,
                &[],
                &mut crate::pil::console::Silent,
                &mut target,
                &mut |_| {},
                &mut sink,
            ),
        }
        .map_err(runtime)?;
        Ok(trajectory)
    }

    /// The cost of parameter `values` over the plants (mean or worst case); `+∞` if they give
    /// no controller (failed design).
    pub fn cost_of(&self, values: &[f64]) -> f64 {
        let costs: Vec<f64> = self
            .plants
            .iter()
            .map(|plant| {
                self.simulate_on(values, plant)
                    .map_or(f64::INFINITY, |t| self.cost.evaluate(&t, &self.scenario))
            })
            .collect();
        self.aggregate.of(&costs)
    }
}

/// Largest PSO swarm.
pub const MAX_PARTICLES: usize = 1000;
/// Most PSO iterations.
pub const MAX_ITERATIONS: usize = 10_000;
/// Most control ticks one tuning may simulate (particles × iterations × plants × ticks per run):
/// at ≈ 0.3 µs per tick about an hour of CPU.
pub const MAX_TUNING_TICKS: f64 = 1e10;

/// Check a tuning's size: particles, iterations, sampled plants per cost (1 for a nominal
/// tuning) and control ticks per run, each with its stated maximum.
pub fn check_budget(
    particles: usize,
    iterations: usize,
    plants: usize,
    ticks_per_run: usize,
) -> Result<(), TuningError> {
    if !(1..=MAX_PARTICLES).contains(&particles) {
        return Err(TuningError::Invalid(format!(
            "particles must be between 1 and {MAX_PARTICLES}, got {particles}"
        )));
    }
    if !(1..=MAX_ITERATIONS).contains(&iterations) {
        return Err(TuningError::Invalid(format!(
            "iterations must be between 1 and {MAX_ITERATIONS}, got {iterations}"
        )));
    }
    let ticks = particles as f64 * iterations as f64 * plants as f64 * ticks_per_run as f64;
    if ticks > MAX_TUNING_TICKS {
        return Err(TuningError::Invalid(format!(
            "{ticks:.3e} simulated control periods (particles x iterations x plants x \
             duration/dt) exceed the maximum {MAX_TUNING_TICKS:e}: shrink one of them"
        )));
    }
    Ok(())
}

/// The outcome of [`tune`].
#[derive(Clone, Debug, PartialEq)]
pub struct Tuned {
    /// Best parameter values, in [`parameters`] order.
    pub values: Vec<f64>,
    /// Their cost.
    pub cost: f64,
    /// Best cost after each iteration.
    pub history: Vec<f64>,
}

/// Minimise `problem`'s cost over its controller's [`parameters`] with PSO; the particles of
/// an iteration run in parallel (rayon, inside `pso_minimise`), the result depends only on
/// `pso.seed`. `progress(iteration, best_cost)` after each iteration.
pub fn tune(
    problem: &Problem,
    pso: &PsoConfig,
    progress: impl FnMut(usize, f64),
) -> Result<Tuned, TuningError> {
    let params = problem.parameters();
    let bounds: Vec<(f64, f64)> = params.iter().map(Parameter::position_bounds).collect();
    let values =
        |x: &[f64]| -> Vec<f64> { params.iter().zip(x).map(|(p, &x)| p.value_at(x)).collect() };
    let result = pso_minimise(|x| problem.cost_of(&values(x)), &bounds, pso, progress)
        .map_err(TuningError::Pso)?;
    Ok(Tuned {
        values: values(&result.best_position),
        cost: result.best_cost,
        history: result.history,
    })
}

/// How a tuned-parameter file was produced (its `tuning` object).
#[derive(Clone, Debug, PartialEq)]
pub struct Provenance {
    /// The cost, as given to `--cost`.
    pub cost: String,
    /// Best cost.
    pub best_cost: f64,
    /// Scenario name.
    pub scenario: String,
    /// Run length, s.
    pub duration: f64,
    /// PSO swarm size.
    pub particles: usize,
    /// PSO iterations.
    pub iterations: usize,
    /// PSO seed.
    pub seed: u64,
    /// Best cost after each iteration.
    pub history: Vec<f64>,
}

/// The contents of a tuned-parameter file (format in the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct TunedParams {
    /// The controller.
    pub controller: ControllerId,
    /// Control period the values were tuned at, s.
    pub dt: f64,
    /// Values in [`parameters`] order.
    pub values: Vec<f64>,
    /// How they were found, if known.
    pub tuning: Option<Provenance>,
}

impl TunedParams {
    /// The JSON object of the documented format (non-finite numbers become `null`).
    pub fn to_json(&self) -> Value {
        let params: Map<String, Value> = parameters(self.controller)
            .iter()
            .zip(&self.values)
            .map(|(p, v)| (p.name.to_string(), json!(v)))
            .collect();
        let mut v = json!({
            "format": FORMAT,
            "controller": self.controller.name(),
            "plant": self.controller.plant().name(),
            "dt": self.dt,
            "parameters": params,
        });
        if let Some(t) = &self.tuning {
            v["tuning"] = json!({
                "cost": t.cost,
                "best_cost": t.best_cost.is_finite().then_some(t.best_cost),
                "scenario": t.scenario,
                "duration": t.duration,
                "particles": t.particles,
                "iterations": t.iterations,
                "seed": t.seed,
                "history": t.history.iter().map(|c| c.is_finite().then_some(*c)).collect::<Vec<_>>(),
            });
        }
        v
    }

    /// Parse and check a tuned-parameter file.
    pub fn from_json(text: &str) -> Result<Self, TuningError> {
        let v: Value = serde_json::from_str(text).map_err(TuningError::Json)?;
        let field = |key: &str| {
            v.get(key)
                .ok_or_else(|| TuningError::Invalid(format!("missing field '{key}'")))
        };
        let format = field("format")?.as_str().unwrap_or_default();
        if format != FORMAT {
            return Err(TuningError::Invalid(format!(
                "unknown format '{format}' (expected '{FORMAT}')"
            )));
        }
        let controller = crate::controllers::by_name(
            field("controller")?
                .as_str()
                .ok_or_else(|| TuningError::Invalid("'controller' must be a string".into()))?,
        )?;
        if let Some(plant) = v.get("plant").and_then(Value::as_str)
            && plant != controller.plant().name()
        {
            return Err(TuningError::Invalid(format!(
                "plant '{plant}' does not match controller '{}' (a {} controller)",
                controller.name(),
                controller.plant().name()
            )));
        }
        let dt = field("dt")?
            .as_f64()
            .filter(|dt| dt.is_finite() && *dt > 0.0)
            .ok_or_else(|| TuningError::Invalid("'dt' must be a positive number".into()))?;
        // The period the parameters were tuned at follows the rig file's rule of a period.
        twinrotor_rig::period_rule("'dt'", dt)?;
        let given = field("parameters")?
            .as_object()
            .ok_or_else(|| TuningError::Invalid("'parameters' must be an object".into()))?;
        let expected = parameters(controller);
        if let Some(unknown) = given.keys().find(|k| expected.iter().all(|p| p.name != *k)) {
            let names: Vec<_> = expected.iter().map(|p| p.name).collect();
            return Err(TuningError::Invalid(format!(
                "unknown parameter '{unknown}' for {} (expected {})",
                controller.name(),
                names.join(", ")
            )));
        }
        let values = expected
            .iter()
            .map(|p| {
                given
                    .get(p.name)
                    .and_then(Value::as_f64)
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        TuningError::Invalid(format!(
                            "parameter '{}' missing or not a finite number",
                            p.name
                        ))
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let tuning = v.get("tuning").and_then(|t| {
            let num = |k: &str| t.get(k).and_then(Value::as_f64);
            Some(Provenance {
                cost: t.get("cost")?.as_str()?.to_string(),
                best_cost: num("best_cost").unwrap_or(f64::INFINITY),
                scenario: t.get("scenario")?.as_str()?.to_string(),
                duration: num("duration")?,
                particles: t.get("particles")?.as_u64()? as usize,
                iterations: t.get("iterations")?.as_u64()? as usize,
                seed: t.get("seed")?.as_u64()?,
                history: t
                    .get("history")?
                    .as_array()?
                    .iter()
                    .map(|c| c.as_f64().unwrap_or(f64::INFINITY))
                    .collect(),
            })
        });
        Ok(Self {
            controller,
            dt,
            values,
            tuning,
        })
    }

    /// Largest tuned-parameter file, bytes (one written by `tune` after its 10,000 iterations
    /// at most is about 200 KiB).
    pub const MAX_FILE_BYTES: u64 = 1 << 20;

    /// The text of the tuned-parameter file at `path`, at most [`Self::MAX_FILE_BYTES`]
    /// bytes (checked while reading), not yet parsed.
    pub fn read_text(path: &std::path::Path) -> Result<String, TuningError> {
        Ok(twinrotor_rig::bounded::read_to_string(
            path,
            Self::MAX_FILE_BYTES,
            "tuned-parameter file",
        )?)
    }

    /// Read and check a tuned-parameter file.
    pub fn read(path: &std::path::Path) -> Result<Self, TuningError> {
        let text = Self::read_text(path)?;
        Self::from_json(&text).map_err(|e| TuningError::InFile {
            shown: path.display().to_string(),
            source: Box::new(e),
        })
    }

    /// The configuration at control period `dt`, on the paper's rig.
    pub fn config(&self, dt: f64) -> Result<TunedConfig, TuningError> {
        TunedConfig::new(self.controller, &self.values, dt)
    }

    /// The configuration at control period `dt` on `rig`.
    pub fn config_on(&self, dt: f64, rig: &Rig) -> Result<TunedConfig, TuningError> {
        TunedConfig::on_rig(self.controller, &self.values, dt, rig)
    }
}

/// The controller of a tuned-parameter file (its JSON text), running at period `dt` (`None`:
/// the file's `dt`), for `plant`. This is what `run --params FILE` needs.
pub fn controller_from_params(
    text: &str,
    plant: PlantKind,
    dt: Option<f64>,
) -> Result<Box<dyn Controller>, TuningError> {
    let params = TunedParams::from_json(text)?;
    if params.controller.plant() != plant {
        return Err(TuningError::Invalid(format!(
            "the tuned controller '{}' is for the {}, not the {}",
            params.controller.name(),
            params.controller.plant().name(),
            plant.name()
        )));
    }
    let dt = dt.unwrap_or(params.dt);
    params.config(dt)?.build(dt)
}

/// [`controller_from_params`] on `rig` (whose kind is the plant).
pub fn controller_from_params_on(
    text: &str,
    rig: &Rig,
    dt: Option<f64>,
) -> Result<Box<dyn Controller>, TuningError> {
    let params = TunedParams::from_json(text)?;
    let plant: PlantKind = rig.kind();
    if params.controller.plant() != plant {
        return Err(TuningError::Invalid(format!(
            "the tuned controller '{}' is for the {}, not the {}",
            params.controller.name(),
            params.controller.plant().name(),
            plant.name()
        )));
    }
    let dt = dt.unwrap_or(params.dt);
    params.config_on(dt, rig)?.build(dt)
}

/// `rig` with the tuned values of `params` written into its controller table (`[fuzzy]`,
/// `[lqr]`, `[dilqr]` or `[ccpid]`), as `export` writes it: what is not tuned stays the rig's.
/// `f32` settings are stored as the shortest decimal that reads back to the same `f32`
/// (`twinrotor_rig::codegen::f32_in_file`), so the firmware compiles exactly the tuned values.
pub fn with_tuned(rig: &Rig, params: &TunedParams) -> Result<Rig, TuningError> {
    let plant: PlantKind = rig.kind();
    crate::rig::check_kind(
        rig,
        params.controller.plant(),
        &format!("rig \"{}\"", rig.name),
    )?;
    // The configuration the simulator runs (it checks the values and runs the LQR design).
    let config = params.config_on(rig.control.period_s, rig)?;
    let file = |v: f32| twinrotor_rig::codegen::f32_in_file(v);
    let missing =
        |table: &str| TuningError::Invalid(format!("rig \"{}\" has no [{table}] table", rig.name));
    let mut out = rig.clone();
    match config {
        TunedConfig::Fuzzy(c) => {
            let f = out.fuzzy.as_mut().ok_or_else(|| missing("fuzzy"))?;
            f.sf_lambda = c.axes.map(|a| file(a.sf_lambda));
            f.sf_rate = c.axes.map(|a| file(a.sf_rate));
            f.sf_error = c.axes.map(|a| file(a.sf_error));
            f.sf_output = c.axes.map(|a| file(a.sf_output));
            f.alpha = c.axes.map(|a| file(a.alpha));
        }
        TunedConfig::Lqr(c) => {
            let l = out.lqr.as_mut().ok_or_else(|| missing("lqr"))?;
            l.k = c.k.map(|row| row.map(file));
            // The weights `k` came from, as `design lqr --out-rig` writes them, so that the
            // file never states others.
            l.q_diag = Some(core::array::from_fn(|i| params.values[i]));
            l.r_diag = Some(LQR_TUNED_R);
        }
        TunedConfig::Ccpid(c) => {
            let p = out.ccpid.as_mut().ok_or_else(|| missing("ccpid"))?;
            p.own_kp = c.own.map(|g| file(g.kp));
            p.own_ki = c.own.map(|g| file(g.ki));
            p.own_kd = c.own.map(|g| file(g.kd));
            p.cross_kp = c.cross.map(|g| file(g.kp));
            p.cross_ki = c.cross.map(|g| file(g.ki));
            p.cross_kd = c.cross.map(|g| file(g.kd));
        }
        TunedConfig::Dilqr(_) => {
            // The DILQRC is tuned by its weights (`q_h, r_h, q_v, r_v`, `Q = diag(q, 0, 0, q)`);
            // the firmware's build script designs the gains from them at the rig's period.
            let d = out.dilqr.as_mut().ok_or_else(|| missing("dilqr"))?;
            let v = &params.values;
            d.horizontal.q_diag = [v[0], 0.0, 0.0, v[0]];
            d.horizontal.r = v[1];
            d.vertical.q_diag = [v[2], 0.0, 0.0, v[2]];
            d.vertical.r = v[3];
        }
    }
    // Through the file format once more: the result is validated like any rig file.
    let checked = Rig::from_toml(&out.to_toml())?;
    debug_assert_eq!(checked.kind(), plant);
    Ok(checked)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::{self, dilqr_paper_config};
    use crate::robust::sample_plants;
    use crate::scenario::find;
    use crate::sim::simulate;

    /// A trajectory of `scenario` with the given angle (and reference) per axis at 10 ms.
    fn synthetic(scenario: &Scenario, t_end: f64, y: [&dyn Fn(f64) -> f64; 2]) -> Trajectory {
        let dt = 0.01;
        let t: Vec<f64> = (0..=(t_end / dt).round() as usize)
            .map(|k| k as f64 * dt)
            .collect();
        let per_axis = |f: &dyn Fn(f64) -> f64| t.iter().map(|&t| f(t)).collect::<Vec<_>>();
        let r0 = |t: f64| scenario.reference[0].value(t);
        let r1 = |t: f64| scenario.reference[1].value(t);
        Trajectory {
            reference: [per_axis(&r0), per_axis(&r1)],
            reference_rate: [vec![0.0; t.len()], vec![0.0; t.len()]],
            angle: [per_axis(y[0]), per_axis(y[1])],
            rate: [vec![0.0; t.len()], vec![0.0; t.len()]],
            command: [vec![0.0; t.len()], vec![0.0; t.len()]],
            measured: [per_axis(y[0]), per_axis(y[1])],
            t,
        }
    }

    fn series(traj: &Trajectory, i: usize) -> AxisSeries<'_> {
        AxisSeries {
            t: &traj.t,
            reference: &traj.reference[i],
            output: &traj.angle[i],
            command: &traj.command[i],
        }
    }

    #[test]
    fn itae_of_known_error_signals() {
        let scenario = find("tras-step").unwrap();
        let tau = 0.5;
        // Horizontal: constant error 0.8 (y = 0): ∫ t·0.8 dt over [0, 10] = 40, and the
        // trapezoid rule is exact for a linear integrand.
        // Vertical: e = 0.3 e^{−t/τ}: ∫ t e dt = 0.3 τ² (1 − e^{−T/τ}(1 + T/τ)).
        let traj = synthetic(
            &scenario,
            10.0,
            [&|_| 0.0, &|t| 0.3 * (1.0 - (-t / tau).exp())],
        );
        let whole = Window::new(0.0, f64::INFINITY);
        let h = itae(&series(&traj, 0), &whole);
        assert!((h - 40.0).abs() < 1e-9, "{h}");
        let v = itae(&series(&traj, 1), &whole);
        let t_end: f64 = 10.0;
        let exact = 0.3 * tau * tau * (1.0 - (-t_end / tau).exp() * (1.0 + t_end / tau));
        assert!((v - exact).abs() < 1e-4 * exact, "{v} vs {exact}");
        // t is measured from the window's first sample: [2, 4) with e = 0.8 gives
        // ∫₀^{1.99} 0.8 s ds = 0.4·1.99².
        let late = itae(&series(&traj, 0), &Window::new(2.0, 4.0));
        assert!((late - 0.4 * 1.99 * 1.99).abs() < 1e-9, "{late}");
        assert_eq!(itae(&series(&traj, 0), &Window::new(5.0, 5.005)), 0.0);
    }

    #[test]
    fn st_plus_ov_of_first_order_and_unsettled_responses() {
        let scenario = find("tras-step").unwrap();
        let tau = 0.5;
        // Horizontal: first order, no overshoot, settles (5 %) at τ ln 20. Vertical: creeps to
        // 80 % of its step and never settles: penalty = window length (20 s) + 100 + its final
        // error, 20 % of the step.
        let traj = synthetic(
            &scenario,
            20.0,
            [&|t| 0.8 * (1.0 - (-t / tau).exp()), &|t| {
                0.8 * 0.3 * (1.0 - (-t / tau).exp())
            }],
        );
        let cost: Cost = "st+ov".parse().unwrap();
        let expected = tau * 20f64.ln() + 0.0 + (20.0 + 100.0 + 20.0);
        let got = cost.evaluate(&traj, &scenario);
        assert!((got - expected).abs() < 1e-4, "{got} vs {expected}");
        // A weighted sum adds the IAE: horizontal 0.8 τ (1 − e^{−40}), vertical 0.3·0.2·20 +
        // 0.3·0.8·τ (both to trapezoid accuracy).
        let weighted: Cost = "iae:2,st+ov:0.1".parse().unwrap();
        let iae = 0.8 * tau + 0.3 * 0.2 * 20.0 + 0.3 * 0.8 * tau;
        let got = weighted.evaluate(&traj, &scenario);
        assert!((got - (2.0 * iae + 0.1 * expected)).abs() < 1e-3, "{got}");
        // A diverged run costs +∞.
        let mut nan = traj.clone();
        nan.angle[1][100] = f64::NAN;
        assert_eq!(cost.evaluate(&nan, &scenario), f64::INFINITY);
    }

    #[test]
    fn st_plus_ov_ignores_a_held_axis_and_rejects_a_square_wave() {
        // taskin-case2: yaw held at 0, only the pitch step counts.
        let scenario = find("taskin-case2").unwrap();
        let traj = synthetic(&scenario, 19.99, [&|t| 1.0 - (-t).exp(), &|t| 0.1 * t]);
        let got = "st+ov".parse::<Cost>().unwrap().evaluate(&traj, &scenario);
        assert!((got - 20f64.ln()).abs() < 1e-4, "{got}");
        let square = find("tras-square").unwrap();
        let problem = Problem::new(
            ControllerId::Dilqr,
            square,
            0.01,
            20.0,
            "st+ov".parse().unwrap(),
        );
        assert!(problem.unwrap_err().to_string().contains("step"));
    }

    #[test]
    fn effort_terms_of_a_known_command_sequence() {
        // tras-step, 10 s at 10 ms, the outputs on their references (IAE 0). Horizontal:
        // u = +1, −1, +1, … (1001 samples): TV = 1000 steps of 2; IAC = Σ|u_k| dt over the
        // 1000 periods before the last sample = 10. Vertical: u = 0.5 held: TV 0, IAC 5.
        let scenario = find("tras-step").unwrap();
        let mut traj = synthetic(&scenario, 10.0, [&|_| 0.8, &|_| 0.3]);
        let n = traj.t.len();
        assert_eq!(n, 1001);
        traj.command[0] = (0..n)
            .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        traj.command[1] = vec![0.5; n];
        let of = |c: &str, traj: &Trajectory| c.parse::<Cost>().unwrap().evaluate(traj, &scenario);
        let cost = |c: &str| of(c, &traj);
        assert_eq!(cost("tv"), 2000.0);
        assert!((cost("iac") - 15.0).abs() < 1e-9, "{}", cost("iac"));
        assert_eq!(cost("iae"), 0.0);
        assert_eq!(cost("iae,tv:0.001"), 2.0);
        assert!((cost("tv:0.5,iac:2") - (1000.0 + 30.0)).abs() < 1e-9);
        // A ramp u_k = k/100 (V, say): TV = u_last − u_0 = 10 on either axis.
        let mut ramp = traj.clone();
        ramp.command = [0, 1].map(|_| (0..n).map(|k| k as f64 / 100.0).collect());
        assert!((of("tv", &ramp) - 20.0).abs() < 1e-9, "{}", of("tv", &ramp));
    }

    #[test]
    fn at_bounds_reports_values_within_the_fraction_of_either_bound() {
        // q ∈ [1, 10⁴] on a log scale: 1 % of the 4 decades is 0.04 decade.
        let q = &LQR_PARAMETERS;
        let values = [
            1e4,
            10f64.powf(3.97),
            10f64.powf(3.95),
            1.0,
            10f64.powf(0.05),
            10f64.powf(0.03),
        ];
        let hits = at_bounds(q, &values);
        let got: Vec<(&str, f64, Side)> = hits.iter().map(|h| (h.name, h.bound, h.side)).collect();
        assert_eq!(
            got,
            [
                ("q1", 1e4, Side::High),
                ("q2", 1e4, Side::High),
                ("q4", 1.0, Side::Low),
                ("q6", 1.0, Side::Low)
            ]
        );
        assert_eq!(hits[1].value, values[1]);
        // Linear: kp_h ∈ [0, 10], 1 % = 0.1.
        let c = &CCPID_PARAMETERS[..1];
        assert_eq!(at_bounds(c, &[0.05])[0].side, Side::Low);
        assert_eq!(at_bounds(c, &[9.95])[0].side, Side::High);
        assert!(at_bounds(c, &[0.2]).is_empty() && at_bounds(c, &[5.0]).is_empty());
        let line = hits[0].message();
        assert!(
            line.starts_with("tuned q1 = 10000 ended at its upper search bound 10000")
                && line.contains("--bound q1=LOW:HIGH")
                && line.contains("--cost iae,tv:W with --sensor encoder"),
            "{line}"
        );
        assert_eq!(
            hits[2].to_json(),
            json!({"parameter": "q4", "value": 1.0, "bound": 1.0, "side": "lower"})
        );
    }

    #[test]
    fn bound_overrides_parse_and_are_checked() {
        let o: BoundOverride = "q1=1:1e5".parse().unwrap();
        assert_eq!((o.name.as_str(), o.low, o.high), ("q1", 1.0, 1e5));
        let params = parameters_with(ControllerId::Lqr, &[o]).unwrap();
        assert_eq!((params[0].low, params[0].high), (1.0, 1e5));
        assert_eq!(&params[1..], &LQR_PARAMETERS[1..]);
        for bad in ["q1", "q1=1", "q1=a:2", "=1:2:3"] {
            let e = bad.parse::<BoundOverride>().unwrap_err().to_string();
            assert!(e.contains("is not NAME=LOW:HIGH"), "{bad}: {e}");
        }
        let check = |specs: &[&str]| {
            let o: Vec<BoundOverride> = specs.iter().map(|s| s.parse().unwrap()).collect();
            parameters_with(ControllerId::Lqr, &o)
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            check(&["q7=1:2"]),
            "--bound: lqr has no parameter 'q7' (its parameters: q1, q2, q3, q4, q5, q6)"
        );
        assert!(check(&["q1=1:2", "q1=1:3"]).contains("given twice"));
        for bad in [
            "q1=2:2", "q1=3:2", "q1=0:2", "q1=1:1e7", "q1=1:inf", "q1=nan:2",
        ] {
            assert!(
                check(&[bad]).contains("low < high within [0.01, 1e6]"),
                "{bad}"
            );
        }
        // Linear: kp_vh ∈ [−2, 2] may go to ±200.
        let o: BoundOverride = "kp_vh=-200:0".parse().unwrap();
        assert_eq!(
            parameters_with(ControllerId::Ccpid, &[o]).unwrap()[6].low,
            -200.0
        );
    }

    /// A parameter squeezed into a sliver of its range ends at its bound and is reported; the
    /// same seeded search without the squeeze ends inside every range and reports nothing.
    #[test]
    fn a_tune_forced_to_a_bound_reports_it() {
        let problem = Problem::new(
            ControllerId::Dilqr,
            find("tras-step").unwrap(),
            0.01,
            3.0,
            "iae".parse().unwrap(),
        )
        .unwrap();
        let pso = PsoConfig {
            particles: 4,
            iterations: 3,
            seed: 3,
            ..PsoConfig::default()
        };
        let free = tune(&problem, &pso, |_, _| {}).unwrap();
        assert!(free.cost.is_finite());
        assert_eq!(at_bounds(problem.parameters(), &free.values), []);
        let squeezed = problem
            .with_bounds(&["q_h=500:500.5".parse().unwrap()])
            .unwrap();
        let tuned = tune(&squeezed, &pso, |_, _| {}).unwrap();
        // (10^log₁₀(500) is 500 to the last bit or two.)
        let q_h = tuned.values[0];
        assert!((500.0 - 1e-9..=500.5 + 1e-9).contains(&q_h), "{q_h}");
        let hits = at_bounds(squeezed.parameters(), &tuned.values);
        assert_eq!(
            (hits[0].name, hits[0].bound, hits[0].side),
            ("q_h", 500.0, Side::Low),
            "{hits:?}"
        );
    }

    /// Through the encoders the cost is that of `run --sensor encoder`'s run, whose commands
    /// chatter far more than the ideal run's.
    #[test]
    fn the_encoder_path_costs_the_firmware_runtime_run() {
        use crate::pil::{HostRuntime, Plan};
        let scenario = find("tras-step").unwrap();
        let rig = crate::rig::paper(PlantKind::Tras);
        let ideal = Problem::new(
            ControllerId::Dilqr,
            scenario,
            0.01,
            5.0,
            "tv".parse().unwrap(),
        )
        .unwrap()
        .on_rig(rig.clone())
        .unwrap();
        let encoders = ideal.clone().through_encoders().unwrap();
        let table2 = [538.93, 0.94, 6097.30, 0.16];
        let plan = Plan::on_rig(
            ControllerId::Dilqr,
            Some("tras-step"),
            Some(5.0),
            rig.clone(),
        )
        .unwrap();
        let mut target =
            HostRuntime::for_rig_arith(ControllerId::Dilqr, Arithmetic::F32, &rig).unwrap();
        let (report, _) = plan.run(&mut target).unwrap();
        let tv = report.axes[0].tv + report.axes[1].tv;
        assert_eq!(encoders.cost_of(&table2), tv);
        assert!(tv > 10.0 * ideal.cost_of(&table2), "{tv}");
        // The firmware's period only.
        let at_5ms = Problem::new(
            ControllerId::Dilqr,
            find("tras-step").unwrap(),
            0.005,
            5.0,
            "tv".parse().unwrap(),
        )
        .unwrap()
        .on_rig(rig)
        .unwrap();
        assert!(
            at_5ms
                .through_encoders()
                .unwrap_err()
                .to_string()
                .contains("rig's period")
        );
        // Robust: the same run on each plant (here the nominal one twice).
        let twice = encoders
            .clone()
            .robust(vec![encoders.plants()[0]; 2], Aggregate::Mean)
            .unwrap();
        assert_eq!(twice.cost_of(&table2), tv);
    }

    #[test]
    fn cost_strings_parse_and_print() {
        let c: Cost = "iae:1,st+ov:0.1".parse().unwrap();
        assert_eq!(
            c.terms(),
            &[(CostTerm::Iae, 1.0), (CostTerm::SettlingPlusOvershoot, 0.1)]
        );
        assert_eq!(c.to_string(), "iae,st+ov:0.1");
        for bad in ["", "ise", "iae:x", "iae:-1", "iae,iae", "tv,tv:2"] {
            assert!(bad.parse::<Cost>().is_err(), "{bad}");
        }
        let c: Cost = "iae,tv:0.001,iac:0.5".parse().unwrap();
        assert_eq!(
            c.terms(),
            &[
                (CostTerm::Iae, 1.0),
                (CostTerm::Tv, 0.001),
                (CostTerm::Iac, 0.5)
            ]
        );
        assert_eq!(c.to_string(), "iae,tv:0.001,iac:0.5");
        assert_eq!(
            "ise".parse::<Cost>().unwrap_err().to_string(),
            "unknown cost 'ise' (expected st+ov, iae, itae, iac or tv)"
        );
    }

    #[test]
    fn log_parameters_map_bounds_to_values() {
        for kind in ControllerId::ALL {
            for p in parameters(kind) {
                let (lo, hi) = p.position_bounds();
                assert!(lo < hi, "{}", p.name);
                assert!((p.value_at(lo) - p.low).abs() <= 1e-12 * p.low.abs().max(1.0));
                assert!((p.value_at(hi) - p.high).abs() <= 1e-9 * p.high.abs().max(1.0));
            }
        }
    }

    /// Table 2's weights through the tuning path give exactly the paper's configuration.
    #[test]
    fn table2_values_give_the_paper_dilqrc() {
        let config =
            TunedConfig::new(ControllerId::Dilqr, &[538.93, 0.94, 6097.30, 0.16], 0.01).unwrap();
        assert_eq!(
            config,
            TunedConfig::Dilqr(dilqr_paper_config(0.01).unwrap())
        );
        // The defaults of the other controllers are inside their search boxes.
        let ccpid = twinrotor_rig::papers::inteco_ccpid();
        let defaults = [
            ccpid.own[0].kp,
            ccpid.own[0].ki,
            ccpid.own[0].kd,
            ccpid.own[1].kp,
            ccpid.own[1].ki,
            ccpid.own[1].kd,
            ccpid.cross[0].kp,
            ccpid.cross[1].kp,
        ];
        let from_defaults =
            TunedConfig::new(ControllerId::Ccpid, &defaults.map(f64::from), 0.01).unwrap();
        assert_eq!(from_defaults, TunedConfig::Ccpid(ccpid));
        for (p, v) in CCPID_PARAMETERS.iter().zip(defaults) {
            assert!((p.low..=p.high).contains(&f64::from(v)), "{}", p.name);
        }
    }

    /// The tuning cost of the paper's DILQRC equals the cost of the same run through the
    /// simulator's ordinary path, and a design failure costs +∞.
    #[test]
    fn cost_of_the_paper_dilqrc_matches_the_run_path() {
        let scenario = find("tras-step").unwrap();
        let problem = Problem::new(
            ControllerId::Dilqr,
            scenario.clone(),
            0.01,
            5.0,
            "iae".parse().unwrap(),
        )
        .unwrap();
        let cost = problem.cost_of(&[538.93, 0.94, 6097.30, 0.16]);
        let mut controller =
            controllers::build(ControllerId::Dilqr, PlantKind::Tras, 0.01).unwrap();
        let traj = simulate(
            &twinrotor_rig::papers::inteco_tras(),
            [0.0; 6],
            controller.as_mut(),
            &scenario,
            problem.sim(),
        )
        .unwrap();
        let iae: f64 = axis_metrics_of(&traj, &scenario)
            .iter()
            .map(|m| m.iae)
            .sum();
        assert_eq!(cost, iae);
        assert!(cost.is_finite() && cost > 0.0);
        // R = 0 is not positive definite: no design.
        assert_eq!(
            problem.cost_of(&[538.93, 0.0, 6097.30, 0.16]),
            f64::INFINITY
        );
    }

    #[test]
    fn tuned_params_round_trip_and_bad_files_are_rejected() {
        let params = TunedParams {
            controller: ControllerId::Ccpid,
            dt: 0.01,
            values: vec![3.0, 0.8, 1.5, 0.6, 0.4, 0.6, 0.3, -0.1],
            tuning: Some(Provenance {
                cost: "iae".into(),
                best_cost: 1.5,
                scenario: "tras-step".into(),
                duration: 20.0,
                particles: 4,
                iterations: 2,
                seed: 3,
                history: vec![2.0, 1.5],
            }),
        };
        let text = params.to_json().to_string();
        assert_eq!(TunedParams::from_json(&text).unwrap(), params);
        assert!(controller_from_params(&text, PlantKind::Tras, None).is_ok());
        assert!(controller_from_params(&text, PlantKind::Trms, None).is_err());
        let edit = |f: &dyn Fn(&mut Value)| {
            let mut v = params.to_json();
            f(&mut v);
            TunedParams::from_json(&v.to_string())
        };
        assert!(edit(&|v| v["format"] = json!("other/2")).is_err());
        assert!(edit(&|v| v["controller"] = json!("pd")).is_err());
        assert!(edit(&|v| v["plant"] = json!("trms")).is_err());
        assert!(edit(&|v| v["parameters"]["kp_typo"] = json!(1.0)).is_err());
        assert!(edit(&|v| v["parameters"]["ki_h"] = json!(null)).is_err());
        assert!(edit(&|v| v["dt"] = json!(0.0)).is_err());
        // Provenance is optional.
        let bare = edit(&|v| {
            v.as_object_mut().unwrap().remove("tuning");
        })
        .unwrap();
        assert_eq!(bare.tuning, None);
    }

    /// A tiny robust tuning: the cost it reports for its best parameters is the mean (or the
    /// worst) over the sampled plants of the nominal cost, recomputed here run by run through
    /// the ordinary simulator on each perturbed plant.
    #[test]
    fn robust_cost_is_the_mean_of_the_nominal_costs_over_the_sampled_plants() {
        let scenario = find("tras-step").unwrap();
        let cost: Cost = "iae".parse().unwrap();
        let nominal = Problem::new(
            ControllerId::Dilqr,
            scenario.clone(),
            0.01,
            3.0,
            cost.clone(),
        )
        .unwrap();
        let samples = sample_plants(&nominal.plants()[0], 0.2, 5, 3);
        let plants: Vec<PlantModel> = samples.iter().map(|s| s.plant).collect();
        assert!(plants.windows(2).all(|w| w[0] != w[1]), "distinct plants");
        let robust = nominal
            .clone()
            .robust(plants.clone(), Aggregate::Mean)
            .unwrap();
        let pso = PsoConfig {
            particles: 3,
            iterations: 2,
            seed: 2,
            ..PsoConfig::default()
        };
        let tuned = tune(&robust, &pso, |_, _| {}).unwrap();
        assert!(tuned.cost.is_finite());
        let per_plant: Vec<f64> = plants
            .iter()
            .map(|plant| {
                let PlantModel::Tras(tras) = plant else {
                    panic!("a TRAS plant")
                };
                let mut controller = TunedConfig::new(ControllerId::Dilqr, &tuned.values, 0.01)
                    .unwrap()
                    .build(0.01)
                    .unwrap();
                let traj = simulate(
                    tras,
                    [0.0; 6],
                    controller.as_mut(),
                    &scenario,
                    nominal.sim(),
                )
                .unwrap();
                cost.evaluate(&traj, &scenario)
            })
            .collect();
        let mean = per_plant.iter().sum::<f64>() / 3.0;
        assert!(
            (tuned.cost - mean).abs() <= 1e-12 * mean,
            "{} vs {mean}",
            tuned.cost
        );
        // The plants differ, so the mean is not any single plant's cost.
        assert!(per_plant.iter().all(|c| *c != mean), "{per_plant:?}");
        let worst = nominal.robust(plants, Aggregate::Worst).unwrap();
        let max = per_plant.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(worst.cost_of(&tuned.values), max);
    }
}
