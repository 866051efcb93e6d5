//! Built-in scenarios: the papers' reference trajectories and disturbances.

pub mod excitation;

use crate::signal::Signal;

pub use twinrotor_rig::PlantKind;

/// What the simulator chooses per plant kind when the user does not: the control period, its
/// upper bound and the scenario.
pub trait PlantDefaults {
    /// Default control period: the paper's rig's `[control] period_s` (1 ms for the TRMS,
    /// Taskin; 10 ms for the TRAS, the paper's fixed step).
    fn default_dt(self) -> f64;

    /// Longest meaningful control period, s: half the plant's fastest open-loop time
    /// constant, beyond which its dynamics change more within one period than a sampled
    /// controller can act on (and one RK4 step per period stops resolving them). TRMS: pitch
    /// `(J_p + m l²)/B_p ≈ 0.108 s` → 0.05 s. TRAS: the tail rotor, `1/5.68 ≈ 0.176 s`
    /// (Eq. 11's `A33`) → 0.08 s.
    fn max_dt(self) -> f64;

    /// The scenario run when none is named.
    fn default_scenario(self) -> &'static str;
}

impl PlantDefaults for PlantKind {
    fn default_dt(self) -> f64 {
        crate::rig::paper(self).control.period_s
    }

    fn max_dt(self) -> f64 {
        match self {
            Self::Trms => 0.05,
            Self::Tras => 0.08,
        }
    }

    fn default_scenario(self) -> &'static str {
        match self {
            Self::Trms => "taskin-case1",
            Self::Tras => "tras-step",
        }
    }
}

/// The part of a run over which an axis' metrics are computed (start = the step instant;
/// `scale` = the nominal amplitude of the steady-state error of an axis held without a step).
pub type MetricWindow = crate::metrics::Window;

/// Where the plant starts a run.
///
/// ```
/// use twinrotor_plant::Plant;
/// use twinrotor_sim::scenario::Start;
///
/// // A TRMS powered up with its beam on the lower stop, 0.7 rad below horizontal.
/// let mut trms = twinrotor_rig::papers::taskin_trms();
/// trms.params.encoders.rest_angle = [-0.7, 0.0];
/// assert_eq!(Start::Rest.state(&trms), [-0.7, 0.0, 0.0, 0.0]);
/// assert_eq!(Start::Zero.state(&trms), [0.0; 4]);
/// assert_eq!(Start::default(), Start::Zero);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Start {
    /// At rest at angle 0 on both axes (the papers' runs; TRMS: beam horizontal).
    #[default]
    Zero,
    /// At rest at the rig's rest angles (`[encoder] rest_angle`), where it lies at power-up
    /// (on its lower stop, say): the run predicts the take-off.
    Rest,
}

impl Start {
    /// The name in a scenario file and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Zero => "zero",
            Self::Rest => "rest",
        }
    }

    /// The initial state of `plant`: at rest (every rate 0, the TRAS's rotors stopped) at
    /// angle 0, or at its rest angles.
    pub fn state<const N: usize, P: twinrotor_plant::Plant<N>>(self, plant: &P) -> [f64; N] {
        match self {
            Self::Zero => plant.at_rest([0.0; 2]),
            Self::Rest => plant.rest_state(),
        }
    }
}

/// A named closed-loop experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Name used on the command line.
    pub name: &'static str,
    /// One line on what it is and where it comes from.
    pub description: &'static str,
    /// The plant it is defined for.
    pub plant: PlantKind,
    /// Run length, s.
    pub duration: f64,
    /// Reference angle per axis, rad (with its rate).
    pub reference: [Signal; 2],
    /// Additive input disturbance per axis, in the plant's input units, entering ahead of the
    /// actuator saturation.
    pub input_disturbance: [Signal; 2],
    /// Additive output disturbance per axis, rad: added to the plant's angle, so the sensors
    /// see it and the metrics count it (the controlled variable is the disturbed output).
    pub output_disturbance: [Signal; 2],
    /// Metric window per axis.
    pub windows: [MetricWindow; 2],
    /// Open loop: the motor command per axis (plant input units), given directly instead of
    /// through a controller (the reference is then only what the metrics compare against).
    /// `None`: closed loop.
    pub command: Option<[Signal; 2]>,
    /// Where the plant starts ([`Start::Zero`] in every built-in scenario).
    pub start: Start,
}

impl Scenario {
    /// The same scenario with its moving signals sampled once on the tick grid `t = k·dt`,
    /// `k < ticks` ([`Signal::sampled`]: bit for bit the same values), for running it on many
    /// plants (sweeps, tuning). A signal both axes share is sampled once.
    pub fn sampled(&self, dt: f64, ticks: usize) -> Self {
        let sample = |[first, second]: &[Signal; 2]| {
            let sampled = first.sampled(dt, ticks);
            let other = if second == first {
                sampled.clone()
            } else {
                second.sampled(dt, ticks)
            };
            [sampled, other]
        };
        Self {
            reference: sample(&self.reference),
            input_disturbance: sample(&self.input_disturbance),
            output_disturbance: sample(&self.output_disturbance),
            command: self.command.as_ref().map(sample),
            ..self.clone()
        }
    }

    /// Reference angle and rate of both axes at time `t`.
    pub fn reference_at(&self, t: f64) -> [(f64, f64); 2] {
        [self.reference[0].eval(t), self.reference[1].eval(t)]
    }

    /// Input disturbance of both axes at time `t` (plant input units).
    pub fn input_disturbance_at(&self, t: f64) -> [f64; 2] {
        [
            self.input_disturbance[0].value(t),
            self.input_disturbance[1].value(t),
        ]
    }

    /// Output disturbance of both axes at time `t`, rad.
    pub fn output_disturbance_at(&self, t: f64) -> [f64; 2] {
        [
            self.output_disturbance[0].value(t),
            self.output_disturbance[1].value(t),
        ]
    }
}

/// A scenario's signals set up for evaluation at every tick: a signal that holds still (a
/// constant, a segment of steps, no disturbance) is evaluated once per segment
/// ([`Signal::held_from`]), one that moves through its active part only
/// ([`Signal::part_from`]: the sine of Taskin's reference, without looking for its segment at
/// every tick), and a reference both axes share once per tick. The values are
/// those of [`Scenario::reference_at`] and the disturbance methods, bit for bit; the times
/// asked for must not decrease.
#[derive(Clone, Debug)]
pub struct TickSignals<'a> {
    shared_reference: bool,
    reference: [Held<'a>; 2],
    input: [Held<'a>; 2],
    output: [Held<'a>; 2],
}

/// One signal, its part that is active now and, while it holds still, its value.
#[derive(Clone, Copy, Debug)]
struct Held<'a> {
    signal: &'a Signal,
    /// The part of `signal` evaluated on `[.., until)` ([`Signal::part_from`]).
    part: &'a Signal,
    /// Its value (and rate) on `[.., until)`, if it holds still.
    value: Option<(f64, f64)>,
    until: f64,
}

impl<'a> Held<'a> {
    fn new(signal: &'a Signal) -> Self {
        Self {
            signal,
            part: signal,
            value: None,
            // Nothing looked at yet.
            until: f64::NEG_INFINITY,
        }
    }

    #[inline]
    fn eval(&mut self, t: f64) -> (f64, f64) {
        if t >= self.until {
            let (part, until) = self.signal.part_from(t);
            self.part = part;
            (self.value, self.until) = match part.held_from(t) {
                Some((value, held_until)) => (Some(value), until.min(held_until)),
                None => (None, until),
            };
        }
        self.value.unwrap_or_else(|| self.part.eval(t))
    }
}

impl<'a> TickSignals<'a> {
    /// Look at `scenario`'s signals once.
    pub fn new(scenario: &'a Scenario) -> Self {
        let [r0, r1] = &scenario.reference;
        let held = |signals: &'a [Signal; 2]| signals.each_ref().map(Held::new);
        Self {
            shared_reference: r0 == r1,
            reference: held(&scenario.reference),
            input: held(&scenario.input_disturbance),
            output: held(&scenario.output_disturbance),
        }
    }

    /// [`Scenario::reference_at`].
    #[inline]
    pub fn reference_at(&mut self, t: f64) -> [(f64, f64); 2] {
        let [r0, r1] = &mut self.reference;
        let first = r0.eval(t);
        if self.shared_reference {
            [first, first]
        } else {
            [first, r1.eval(t)]
        }
    }

    /// [`Scenario::input_disturbance_at`].
    #[inline]
    pub fn input_disturbance_at(&mut self, t: f64) -> [f64; 2] {
        let [d0, d1] = &mut self.input;
        [d0.eval(t).0, d1.eval(t).0]
    }

    /// [`Scenario::output_disturbance_at`].
    #[inline]
    pub fn output_disturbance_at(&mut self, t: f64) -> [f64; 2] {
        let [d0, d1] = &mut self.output;
        [d0.eval(t).0, d1.eval(t).0]
    }
}

const NONE: Signal = Signal::Constant(0.0);

/// Taskin Section 4: step metrics and MSE over the first 20 s, steady-state error relative to
/// 1 rad (docs/taskin-trms.md §Metrics).
const TASKIN_WINDOW: MetricWindow = MetricWindow {
    start: 0.0,
    end: 20.0,
    scale: Some(1.0),
};

fn taskin(name: &'static str, description: &'static str, pitch: bool, yaw: bool) -> Scenario {
    let r = |on: bool| if on { Signal::taskin() } else { NONE };
    Scenario {
        name,
        description,
        plant: PlantKind::Trms,
        duration: 80.0,
        reference: [r(pitch), r(yaw)],
        input_disturbance: [NONE, NONE],
        output_disturbance: [NONE, NONE],
        windows: [TASKIN_WINDOW; 2],
        command: None,
        start: Start::Zero,
    }
}

/// The Taskin Fig. 9 disturbance, our reading: Taskin applies "a disturbance input as shown in
/// Fig. 9" to the forward path of both control loops but gives no formula (the figure is not in
/// the text). We use a documented stand-in: rectangular voltage pulses of
/// [`TASKIN_PULSE_VOLTS`] V lasting [`TASKIN_PULSE_WIDTH`] s every [`TASKIN_PULSE_PERIOD`] s from
/// [`TASKIN_PULSE_FIRST`] s on, alternating in sign (+, −, +, …; 8 pulses over the 80 s run, on
/// the steps and on the sine), added to both motor voltages ahead of the amplifier saturation.
pub fn taskin_disturbance() -> Signal {
    let pulses = (0..TASKIN_PULSE_COUNT)
        .map(|k| {
            let start = TASKIN_PULSE_FIRST + TASKIN_PULSE_PERIOD * f64::from(k);
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            Signal::Pulse {
                start,
                end: start + TASKIN_PULSE_WIDTH,
                value: sign * TASKIN_PULSE_VOLTS,
            }
        })
        .collect();
    Signal::Sum(pulses)
}

/// Height of the Taskin disturbance pulses, V (1/8 of the pitch and 1/5 of the yaw amplifier
/// range).
pub const TASKIN_PULSE_VOLTS: f64 = 3.0;
/// Width of each Taskin disturbance pulse, s.
pub const TASKIN_PULSE_WIDTH: f64 = 2.0;
/// Time between the starts of consecutive Taskin disturbance pulses, s.
pub const TASKIN_PULSE_PERIOD: f64 = 10.0;
/// Start of the first Taskin disturbance pulse, s (the fuzzy step has settled by then).
pub const TASKIN_PULSE_FIRST: f64 = 5.0;
/// Number of Taskin disturbance pulses.
pub const TASKIN_PULSE_COUNT: u32 = 8;

/// The TRAS paper gives no run length; 50 s for step runs (docs/tras.md §Scenarios).
const TRAS_STEP_LENGTH: f64 = 50.0;

fn tras_step(name: &'static str, description: &'static str, disturbance: bool) -> Scenario {
    let window = MetricWindow {
        start: 0.0,
        end: TRAS_STEP_LENGTH,
        scale: None,
    };
    // Section 8.2: a 0.2 rad step at 25 s in both planes, at the plant output.
    let d = |on: bool| {
        if on {
            Signal::Pulse {
                start: 25.0,
                end: f64::INFINITY,
                value: 0.2,
            }
        } else {
            NONE
        }
    };
    Scenario {
        name,
        description,
        plant: PlantKind::Tras,
        duration: TRAS_STEP_LENGTH,
        reference: [Signal::Constant(0.8), Signal::Constant(0.3)],
        input_disturbance: [NONE, NONE],
        output_disturbance: [d(disturbance), d(disturbance)],
        windows: [window; 2],
        command: None,
        start: Start::Zero,
    }
}

/// The papers' scenarios (what the reproduction and the papers' tests run).
pub fn builtin() -> Vec<Scenario> {
    // Square-wave run: two periods of the horizontal wave (the paper gives no length).
    let square_length = 80.0;
    let square_window = MetricWindow {
        start: 0.0,
        end: square_length,
        scale: None,
    };
    vec![
        taskin(
            "taskin-case1",
            "Taskin case 1: square then sine reference on pitch and yaw",
            true,
            true,
        ),
        taskin(
            "taskin-case2",
            "Taskin case 2: square then sine on pitch, yaw held at 0",
            true,
            false,
        ),
        taskin(
            "taskin-case3",
            "Taskin case 3: pitch held at 0, square then sine on yaw",
            false,
            true,
        ),
        Scenario {
            input_disturbance: [taskin_disturbance(), taskin_disturbance()],
            ..taskin(
                "taskin-case1-disturbance",
                "Taskin case 1 with +/-3 V, 2 s voltage pulses every 10 s on both motors (Fig. 9/10)",
                true,
                true,
            )
        },
        tras_step(
            "tras-step",
            "TRAS step: 0.8 rad horizontal, 0.3 rad vertical, 50 s",
            false,
        ),
        Scenario {
            name: "tras-square",
            description: "TRAS square waves: 0.8 rad 0.025 Hz horizontal, 0.3 rad 0.03 Hz vertical, 80 s",
            plant: PlantKind::Tras,
            duration: square_length,
            reference: [
                Signal::Square {
                    amplitude: 0.8,
                    frequency: 0.025,
                },
                Signal::Square {
                    amplitude: 0.3,
                    frequency: 0.03,
                },
            ],
            input_disturbance: [NONE, NONE],
            output_disturbance: [NONE, NONE],
            windows: [square_window; 2],
            command: None,
            start: Start::Zero,
        },
        tras_step(
            "tras-disturbance",
            "TRAS step with a 0.2 rad output step disturbance at 25 s in both planes",
            true,
        ),
    ]
}

/// Every built-in scenario: the papers' ([`builtin`]) and the identification experiments
/// ([`excitation::scenarios`]); what `--scenario` names and `scenarios` lists.
pub fn all() -> Vec<Scenario> {
    let mut all = builtin();
    all.extend(excitation::scenarios());
    all
}

/// Look a built-in scenario ([`all`]) up by name.
pub fn find(name: &str) -> Result<Scenario, ScenarioError> {
    all()
        .into_iter()
        .find(|s| s.name == name)
        .ok_or_else(|| ScenarioError::Unknown {
            name: name.to_string(),
            names: all().iter().map(|s| s.name).collect::<Vec<_>>().join(", "),
        })
}

/// Why a scenario was not found or cannot run: one line naming it and the signal.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// No built-in scenario has this name.
    #[error("unknown scenario '{name}' (expected one of {names})")]
    Unknown {
        /// The name asked for.
        name: String,
        /// The built-in names, comma-separated.
        names: String,
    },
    /// A signal the run cannot sample ([`Signal::check_sampling`]).
    #[error("scenario '{scenario}': {section}.{axis}{source}")]
    Sampling {
        /// The scenario's name.
        scenario: String,
        /// `reference`, `input_disturbance`, `output_disturbance` or `command`.
        section: &'static str,
        /// The axis name.
        axis: &'static str,
        /// What the signal asks for.
        source: crate::signal::SamplingError,
    },
    /// A reference beyond the rig's plausible reference range.
    #[error(
        "scenario '{scenario}': reference.{axis} reaches {} rad, outside the rig's \
         [plausibility] reference_angle[{index}] = [{lo}, {hi}] rad",
        twinrotor_rig::readable(*value)
    )]
    ReferenceOutside {
        /// The scenario's name.
        scenario: String,
        /// The axis name.
        axis: &'static str,
        /// The axis index.
        index: usize,
        /// The value reached, rad.
        value: f64,
        /// The lower end of the range, rad.
        lo: f64,
        /// The upper end of the range, rad.
        hi: f64,
    },
}

/// Checks of a scenario against the control period and the rig it runs on.
impl Scenario {
    /// An error, one line naming the signal and the allowed range, if the scenario asks for
    /// what a run at control period `dt` on a rig whose `[plausibility] reference_angle` is
    /// `reference_angle` cannot do: a reference outside that range (the controllers reject it),
    /// a sine, square or chirp frequency beyond the Nyquist frequency `1/(2·dt)` of the control
    /// period, or a PRBS bit shorter than the period (the run samples every signal once per
    /// period, so neither exists in it).
    pub fn check_against(
        &self,
        dt: f64,
        reference_angle: &[[f64; 2]; 2],
    ) -> Result<(), ScenarioError> {
        let axes = self.plant.axes();
        let sections = [
            ("reference", Some(&self.reference)),
            ("input_disturbance", Some(&self.input_disturbance)),
            ("output_disturbance", Some(&self.output_disturbance)),
            ("command", self.command.as_ref()),
        ];
        for (section, signals) in sections {
            for (signal, axis) in signals.into_iter().flatten().zip(axes) {
                signal
                    .check_sampling(dt)
                    .map_err(|source| ScenarioError::Sampling {
                        scenario: self.name.to_string(),
                        section,
                        axis,
                        source,
                    })?;
            }
        }
        for (index, (signal, &[lo, hi])) in self.reference.iter().zip(reference_angle).enumerate() {
            let (low, high) = signal.bounds(0.0, self.duration);
            if let Some(value) = [low, high].into_iter().find(|v| !(lo..=hi).contains(v)) {
                return Err(ScenarioError::ReferenceOutside {
                    scenario: self.name.to_string(),
                    axis: axes[index],
                    index,
                    value,
                    lo,
                    hi,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sampled scenario (as sweeps and tuning run it) gives every built-in scenario's own
    /// values bit for bit, on its tick grid (stored) and off it (evaluated), through the
    /// per-tick shortcuts too; a shared reference stays shared.
    #[test]
    fn sampled_scenarios_equal_their_signals() {
        let bits = |pairs: [(f64, f64); 2]| pairs.map(|(v, r)| [v.to_bits(), r.to_bits()]);
        for scenario in builtin() {
            let dt = scenario.plant.default_dt();
            let ticks = (scenario.duration / dt).round() as usize + 1;
            let sampled = scenario.sampled(dt, ticks);
            let mut signals = TickSignals::new(&sampled);
            for k in 0..ticks {
                let t = k as f64 * dt;
                let expected = bits(scenario.reference_at(t));
                assert_eq!(
                    bits(signals.reference_at(t)),
                    expected,
                    "{} at {t}",
                    scenario.name
                );
                assert_eq!(
                    bits(sampled.reference_at(t)),
                    expected,
                    "{} at {t}",
                    scenario.name
                );
                assert_eq!(
                    sampled.input_disturbance_at(t).map(f64::to_bits),
                    scenario.input_disturbance_at(t).map(f64::to_bits)
                );
                assert_eq!(
                    sampled.output_disturbance_at(t).map(f64::to_bits),
                    scenario.output_disturbance_at(t).map(f64::to_bits)
                );
                // Off the grid and past its end the signal itself answers.
                let off = t + 0.3 * dt;
                assert_eq!(
                    bits(sampled.reference_at(off)),
                    bits(scenario.reference_at(off))
                );
            }
            let end = ticks as f64 * dt + 1.0;
            assert_eq!(
                bits(sampled.reference_at(end)),
                bits(scenario.reference_at(end))
            );
            assert_eq!(
                TickSignals::new(&sampled).shared_reference,
                TickSignals::new(&scenario).shared_reference
            );
        }
        let case1 = find("taskin-case1").unwrap();
        let sampled = case1.sampled(1e-3, 80_001);
        match &sampled.reference {
            [Signal::Sampled(a), Signal::Sampled(b)] => {
                assert_eq!(a.signal(), &case1.reference[0]);
                assert_eq!(a, b);
            }
            other => panic!("not sampled: {other:?}"),
        }
        // Signals that hold still are not stored; nor is a grid beyond the bound.
        assert_eq!(sampled.input_disturbance, case1.input_disturbance);
        let long = case1.sampled(1e-3, crate::signal::MAX_SAMPLED_TICKS + 1);
        assert_eq!(long.reference, case1.reference);
    }

    /// The per-tick shortcuts give the scenario's own values, bit for bit, for every built-in
    /// scenario (shared and separate references, pulse-train and step disturbances).
    #[test]
    fn tick_signals_equal_the_scenario_signals() {
        let bits = |pairs: [(f64, f64); 2]| pairs.map(|(v, r)| [v.to_bits(), r.to_bits()]);
        for scenario in builtin() {
            let mut signals = TickSignals::new(&scenario);
            for k in 0..=8_000 {
                let t = f64::from(k) * 0.01;
                assert_eq!(
                    bits(signals.reference_at(t)),
                    bits(scenario.reference_at(t)),
                    "{} reference at {t}",
                    scenario.name
                );
                let pairs = |d: [f64; 2]| d.map(|v| (v, 0.0));
                assert_eq!(
                    bits(pairs(signals.input_disturbance_at(t))),
                    bits(pairs(scenario.input_disturbance_at(t))),
                    "{} input disturbance at {t}",
                    scenario.name
                );
                assert_eq!(
                    bits(pairs(signals.output_disturbance_at(t))),
                    bits(pairs(scenario.output_disturbance_at(t))),
                    "{} output disturbance at {t}",
                    scenario.name
                );
            }
        }
        // The shortcuts are taken where they apply.
        let case1 = find("taskin-case1").unwrap();
        let mut signals = TickSignals::new(&case1);
        assert!(signals.shared_reference);
        signals.input_disturbance_at(0.0);
        assert_eq!(signals.input.map(|d| d.until), [f64::INFINITY; 2]);
        signals.reference_at(0.0);
        assert_eq!(signals.reference[0].until, 20.0);
        let disturbed = find("taskin-case1-disturbance").unwrap();
        let mut signals = TickSignals::new(&disturbed);
        signals.input_disturbance_at(0.0);
        assert_eq!(signals.input.map(|d| d.until), [TASKIN_PULSE_FIRST; 2]);
        assert!(!TickSignals::new(&find("taskin-case2").unwrap()).shared_reference);
    }
}
