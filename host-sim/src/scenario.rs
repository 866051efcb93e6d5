//! Built-in scenarios: the papers' reference trajectories and disturbances.

use crate::signal::Signal;

/// Which plant model a scenario runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlantKind {
    /// TRMS / 2-DOF helicopter (Taskin 2014), inputs in volts, default period 1 ms.
    Trms,
    /// INTECO TRAS (Al-Haddad & Wahid), inputs normalised, default period 10 ms.
    Tras,
}

impl PlantKind {
    /// Command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Trms => "trms",
            Self::Tras => "tras",
        }
    }

    /// Axis names in input order (as in the JSON output).
    pub fn axes(self) -> [&'static str; 2] {
        match self {
            Self::Trms => ["pitch", "yaw"],
            Self::Tras => ["horizontal", "vertical"],
        }
    }

    /// Unit of the plant's inputs (commands, disturbances, IAC and TV): volts on the TRMS,
    /// normalised `[-1, 1]` on the TRAS (±24 V on the rig).
    pub fn input_unit(self) -> &'static str {
        match self {
            Self::Trms => "V",
            Self::Tras => "normalised",
        }
    }

    /// Default control period: the paper's rig's `[control] period_s` (1 ms for the TRMS,
    /// Taskin; 10 ms for the TRAS, the paper's fixed step).
    pub fn default_dt(self) -> f64 {
        crate::rig::paper(self).control.period_s
    }

    /// Longest meaningful control period, s: half the plant's fastest open-loop time
    /// constant, beyond which its dynamics change more within one period than a sampled
    /// controller can act on (and one RK4 step per period stops resolving them). TRMS: pitch
    /// `(J_p + m l²)/B_p ≈ 0.108 s` → 0.05 s. TRAS: the tail rotor, `1/5.68 ≈ 0.176 s`
    /// (Eq. 11's `A33`) → 0.08 s.
    pub fn max_dt(self) -> f64 {
        match self {
            Self::Trms => 0.05,
            Self::Tras => 0.08,
        }
    }

    /// The scenario run when none is named.
    pub fn default_scenario(self) -> &'static str {
        match self {
            Self::Trms => "taskin-case1",
            Self::Tras => "tras-step",
        }
    }
}

impl std::str::FromStr for PlantKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "trms" => Ok(Self::Trms),
            "tras" => Ok(Self::Tras),
            _ => Err(format!("unknown plant '{s}' (expected trms or tras)")),
        }
    }
}

/// The part of a run over which an axis' metrics are computed (start = the step instant;
/// `scale` = the nominal amplitude of the steady-state error of an axis held without a step).
pub type MetricWindow = crate::metrics::Window;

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
}

impl Scenario {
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

/// A scenario's signals set up for evaluation at every tick: a constant disturbance (most
/// scenarios have none) is read once, and a reference both axes share is evaluated once. The
/// values are those of [`Scenario::reference_at`] and the disturbance methods, bit for bit.
#[derive(Clone, Copy, Debug)]
pub struct TickSignals<'a> {
    scenario: &'a Scenario,
    shared_reference: bool,
    input_constant: [Option<f64>; 2],
    output_constant: [Option<f64>; 2],
}

impl<'a> TickSignals<'a> {
    /// Look at `scenario`'s signals once.
    pub fn new(scenario: &'a Scenario) -> Self {
        let [r0, r1] = &scenario.reference;
        Self {
            scenario,
            shared_reference: r0 == r1,
            input_constant: scenario.input_disturbance.each_ref().map(Signal::constant),
            output_constant: scenario.output_disturbance.each_ref().map(Signal::constant),
        }
    }

    /// [`Scenario::reference_at`].
    #[inline]
    pub fn reference_at(&self, t: f64) -> [(f64, f64); 2] {
        if self.shared_reference {
            let r = self.scenario.reference[0].eval(t);
            [r, r]
        } else {
            self.scenario.reference_at(t)
        }
    }

    /// [`Scenario::input_disturbance_at`].
    #[inline]
    pub fn input_disturbance_at(&self, t: f64) -> [f64; 2] {
        let [c0, c1] = self.input_constant;
        let [s0, s1] = &self.scenario.input_disturbance;
        [
            c0.unwrap_or_else(|| s0.value(t)),
            c1.unwrap_or_else(|| s1.value(t)),
        ]
    }

    /// [`Scenario::output_disturbance_at`].
    #[inline]
    pub fn output_disturbance_at(&self, t: f64) -> [f64; 2] {
        let [c0, c1] = self.output_constant;
        let [s0, s1] = &self.scenario.output_disturbance;
        [
            c0.unwrap_or_else(|| s0.value(t)),
            c1.unwrap_or_else(|| s1.value(t)),
        ]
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
        },
        tras_step(
            "tras-disturbance",
            "TRAS step with a 0.2 rad output step disturbance at 25 s in both planes",
            true,
        ),
    ]
}

/// Every built-in scenario: the papers' ([`builtin`]) and the identification experiments
/// ([`crate::excitation::scenarios`]); what `--scenario` names and `scenarios` lists.
pub fn all() -> Vec<Scenario> {
    let mut all = builtin();
    all.extend(crate::excitation::scenarios());
    all
}

/// Look a built-in scenario ([`all`]) up by name.
pub fn find(name: &str) -> Result<Scenario, String> {
    all().into_iter().find(|s| s.name == name).ok_or_else(|| {
        let names: Vec<_> = all().iter().map(|s| s.name).collect();
        format!(
            "unknown scenario '{name}' (expected one of {})",
            names.join(", ")
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The per-tick shortcuts give the scenario's own values, bit for bit, for every built-in
    /// scenario (shared and separate references, pulse-train and step disturbances).
    #[test]
    fn tick_signals_equal_the_scenario_signals() {
        let bits = |pairs: [(f64, f64); 2]| pairs.map(|(v, r)| [v.to_bits(), r.to_bits()]);
        for scenario in builtin() {
            let signals = TickSignals::new(&scenario);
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
        let signals = TickSignals::new(&case1);
        assert!(signals.shared_reference);
        assert_eq!(signals.input_constant, [Some(0.0); 2]);
        let disturbed = find("taskin-case1-disturbance").unwrap();
        assert_eq!(TickSignals::new(&disturbed).input_constant, [None; 2]);
        assert!(!TickSignals::new(&find("taskin-case2").unwrap()).shared_reference);
    }
}
