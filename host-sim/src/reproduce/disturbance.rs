//! Taskin Fig. 9/10: does the fuzzy controller keep tracking under a disturbance while the
//! FF+LQR+PID degrades, as the paper claims? The paper gives no formula for its disturbance, so
//! the claim is checked under two independent readings ([`Reading`]): our documented voltage
//! pulses ([`crate::scenario::taskin_disturbance`], ahead of the amplifiers, the Fig. 9/10
//! runs) and a step load torque on the beam after the amplifiers ([`load_torque`]). Case 1
//! with and without each, compared per axis and controller; the verdict reports both.

use std::fmt::Write as _;

use twinrotor_plant::model::HeldInput;
use twinrotor_plant::rk4::rk4;
use twinrotor_plant::{Plant, Stops, Trms};

use super::error::ReproduceError;
use super::paper::{Case, controller_label};
use super::runs::Runs;
use super::tables::significant4;
use crate::controllers::{self, ControllerId};
use crate::metrics::{Window, axis_metrics};
use crate::scenario::{self, PlantKind};
use crate::signal::Signal;
use crate::sim::simulate;
use crate::tick::{SimConfig, Trajectory};

/// A reading of the paper's unspecified disturbance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reading {
    /// ±3 V pulses added to both motor voltages ahead of the amplifier limits (scenario
    /// `taskin-case1-disturbance`, Fig. 9/10).
    InputPulses,
    /// A constant load torque ([`load_torque`]) on both axes from [`LOAD_FROM`] s on, after the amplifiers (it
    /// cannot be clipped by the saturation): a weight hung on the beam.
    LoadTorque,
}

impl Reading {
    /// Both, in report order.
    pub const ALL: [Self; 2] = [Self::InputPulses, Self::LoadTorque];

    /// Machine-readable name.
    pub fn id(self) -> &'static str {
        match self {
            Self::InputPulses => "input_pulses",
            Self::LoadTorque => "load_torque",
        }
    }

    /// What a reader sees.
    pub fn label(self) -> String {
        match self {
            Self::InputPulses => format!(
                "±{} V input pulses (ahead of the amplifiers)",
                scenario::TASKIN_PULSE_VOLTS
            ),
            Self::LoadTorque => format!(
                "step load torque from {LOAD_FROM} s ({:.3} / {:.3} N·m on pitch / yaw, after \
                 the amplifiers)",
                load_torque()[0],
                load_torque()[1]
            ),
        }
    }
}

/// The load torque of [`Reading::LoadTorque`], N·m on `[pitch, yaw]`: what the pulses' voltage
/// gives on each motor (`K_pp·3 V` = 0.612, `K_yy·3 V` = 0.216 N·m with Table 1), so that the two
/// readings are of the same size; negative on pitch (the weight pulls the beam down).
pub fn load_torque() -> [f64; 2] {
    let p = twinrotor_rig::papers::taskin_trms().params;
    let v = scenario::TASKIN_PULSE_VOLTS;
    [-p.k_pp * v, p.k_yy * v]
}

/// When the load of [`Reading::LoadTorque`] is applied, s: both controllers have settled on
/// the −1 rad step by then (the FF+LQR+PID settles 8.4 s after the jump at 20 s).
pub const LOAD_FROM: f64 = 30.0;

/// The TRMS with the disturbance input read as a load torque on each axis (N·m), added after
/// the amplifiers: `θ̈ += τ_p / J_pitch(θ)`, `ψ̈ += τ_y / J_yaw(θ)`.
struct LoadedTrms(Trms);

impl Plant<4> for LoadedTrms {
    const AXES: [&'static str; 2] = Trms::AXES;

    fn derivative(&self, x: &[f64; 4], u: &[f64; 2], d: &[f64; 2]) -> [f64; 4] {
        let mut dx = self.0.derivative(x, u, &[0.0; 2]);
        let [j_pitch, j_yaw] = self.0.params.inertias(x[0]);
        dx[2] += d[0] / j_pitch;
        dx[3] += d[1] / j_yaw;
        dx
    }

    fn rk4_step(&self, x: &[f64; 4], u: &[f64; 2], d: &[f64; 2], h: f64) -> [f64; 4] {
        // Without a load this is the plain TRMS, stages included (they share one sin/cos),
        // so that the loaded run equals the plain one bit for bit until the load starts.
        if *d == [0.0; 2] {
            self.0.rk4_step(x, u, d, h)
        } else {
            rk4(x, h, &HeldInput { plant: self, u, d })
        }
    }

    fn stops(&self) -> Stops {
        self.0.stops()
    }

    fn at_stops(&self, x: [f64; 4]) -> [f64; 4] {
        self.0.at_stops(x)
    }

    fn at_rest(&self, angles: [f64; 2]) -> [f64; 4] {
        self.0.at_rest(angles)
    }

    fn angles(&self, x: &[f64; 4]) -> [f64; 2] {
        self.0.angles(x)
    }

    fn rates(&self, x: &[f64; 4]) -> [f64; 2] {
        self.0.rates(x)
    }

    fn input_limits(&self) -> [f64; 2] {
        self.0.input_limits()
    }

    fn encoders(&self) -> twinrotor_plant::Encoders {
        self.0.encoders()
    }

    fn dead_band(&self) -> [f64; 2] {
        self.0.dead_band()
    }

    fn motor_lag(&self) -> [f64; 2] {
        self.0.motor_lag()
    }

    fn with_thrust_gain(&self, gain: [f64; 2]) -> Self {
        Self(self.0.with_thrust_gain(gain))
    }
}

/// Case 1 of `controller` under the load torque.
fn load_run(controller: ControllerId) -> Result<Trajectory, ReproduceError> {
    let mut scenario = scenario::find(Case::Case1.scenario())?;
    scenario.input_disturbance = load_torque().map(|value| Signal::Pulse {
        start: LOAD_FROM,
        end: f64::INFINITY,
        value,
    });
    let config = SimConfig::for_scenario(&scenario);
    let mut c = controllers::build(controller, PlantKind::Trms, config.dt)?;
    Ok(simulate(
        &LoadedTrms(twinrotor_rig::papers::taskin_trms()),
        [0.0; 4],
        c.as_mut(),
        &scenario,
        &config,
    )?)
}

/// Largest change of the IAE over the run that still counts as "tracking nearly unchanged", %.
pub const UNCHANGED_PCT: f64 = 5.0;

/// Smallest growth of the IAE over the run that counts as "degrades", %.
pub const DEGRADED_PCT: f64 = 10.0;

/// A compared quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measure {
    /// `∫|r − y| dt` over the whole 80 s run, rad·s.
    Iae,
    /// Mean of `(r − y)²` over the whole run, rad².
    Mse,
    /// Mean of `(r − y)²` over the first 20 s (Table 4's window), rad².
    Mse20,
    /// Largest `|y − y_undisturbed|` over the run, rad (0 without the disturbance).
    Deviation,
}

impl Measure {
    /// All of them, in table order.
    pub const ALL: [Self; 4] = [Self::Iae, Self::Mse, Self::Mse20, Self::Deviation];

    /// Row name with unit.
    pub fn label(self) -> &'static str {
        match self {
            Self::Iae => "IAE, 0-80 s (rad s)",
            Self::Mse => "MSE, 0-80 s (rad²)",
            Self::Mse20 => "MSE, 0-20 s (rad²)",
            Self::Deviation => "largest deviation from the undisturbed run (rad)",
        }
    }

    /// Machine-readable name.
    pub fn id(self) -> &'static str {
        match self {
            Self::Iae => "iae_0_80",
            Self::Mse => "mse_0_80",
            Self::Mse20 => "mse_0_20",
            Self::Deviation => "max_deviation",
        }
    }
}

/// One comparison cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisturbanceRow {
    /// The disturbance.
    pub reading: Reading,
    /// The quantity.
    pub measure: Measure,
    /// Axis index ([pitch, yaw]).
    pub axis: usize,
    /// The controller.
    pub controller: ControllerId,
    /// Case 1 without the disturbance.
    pub without: f64,
    /// Case 1 with it.
    pub with: f64,
}

impl DisturbanceRow {
    /// `(with − without) / without`, % (`None` where `without` is 0).
    pub fn change_pct(&self) -> Option<f64> {
        (self.without != 0.0).then(|| 100.0 * (self.with - self.without) / self.without)
    }
}

/// The whole comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct DisturbanceComparison {
    /// Every (reading, measure, axis, controller).
    pub rows: Vec<DisturbanceRow>,
    /// Case 1 under the load torque, `[fuzzy, FF+LQR+PID]` (the pulse runs are in the
    /// reproduction's runs).
    pub load_runs: [Trajectory; 2],
}

const AXES: [&str; 2] = ["pitch", "yaw"];
const CONTROLLERS: [ControllerId; 2] = [ControllerId::Fuzzy, ControllerId::Lqr];

impl DisturbanceComparison {
    /// Compare case 1 with and without each disturbance: the pulses from `runs`, the load
    /// torque simulated here.
    pub fn from_runs(runs: &Runs) -> Result<Self, ReproduceError> {
        let missing = || ReproduceError::Missing("the Taskin case 1 runs are missing".into());
        let mut rows = Vec::new();
        let mut load_runs = [Trajectory::default(), Trajectory::default()];
        for (controller, load_slot) in CONTROLLERS.into_iter().zip(&mut load_runs) {
            let without = &runs
                .get(controller, Case::Case1)
                .ok_or_else(missing)?
                .trajectory;
            let pulses = &runs
                .get(controller, Case::Case1Disturbance)
                .ok_or_else(missing)?
                .trajectory;
            let load = load_run(controller)?;
            for (reading, with) in [(Reading::InputPulses, pulses), (Reading::LoadTorque, &load)] {
                for axis in 0..2 {
                    for measure in Measure::ALL {
                        rows.push(DisturbanceRow {
                            reading,
                            measure,
                            axis,
                            controller,
                            without: value(measure, without, without, axis).ok_or_else(missing)?,
                            with: value(measure, with, without, axis).ok_or_else(missing)?,
                        });
                    }
                }
            }
            *load_slot = load;
        }
        Ok(Self { rows, load_runs })
    }

    /// One cell.
    pub fn get(
        &self,
        reading: Reading,
        measure: Measure,
        axis: usize,
        controller: ControllerId,
    ) -> Option<&DisturbanceRow> {
        self.rows.iter().find(|r| {
            r.reading == reading
                && r.measure == measure
                && r.axis == axis
                && r.controller == controller
        })
    }

    /// The IAE change of each axis for a controller, %.
    fn iae_changes(&self, reading: Reading, controller: ControllerId) -> Vec<f64> {
        (0..2)
            .filter_map(|axis| {
                self.get(reading, Measure::Iae, axis, controller)?
                    .change_pct()
            })
            .collect()
    }

    /// Whether the fuzzy tracking is nearly unchanged: |IAE change| ≤ [`UNCHANGED_PCT`] on both
    /// axes.
    pub fn fuzzy_nearly_unchanged(&self, reading: Reading) -> bool {
        let c = self.iae_changes(reading, ControllerId::Fuzzy);
        c.len() == 2 && c.iter().all(|d| d.abs() <= UNCHANGED_PCT)
    }

    /// Whether the FF+LQR+PID degrades: IAE up by at least [`DEGRADED_PCT`] on both axes.
    pub fn lqr_degrades(&self, reading: Reading) -> bool {
        let c = self.iae_changes(reading, ControllerId::Lqr);
        c.len() == 2 && c.iter().all(|&d| d >= DEGRADED_PCT)
    }

    /// Whether the paper's claim holds under `reading`: the fuzzy tracking nearly unchanged and
    /// the FF+LQR+PID's degraded.
    pub fn claim_holds(&self, reading: Reading) -> bool {
        self.fuzzy_nearly_unchanged(reading) && self.lqr_degrades(reading)
    }

    /// The weaker, comparative claim: on both axes the fuzzy controller deviates less from its
    /// undisturbed run than the FF+LQR+PID, and its IAE grows less.
    pub fn fuzzy_rejects_better(&self, reading: Reading) -> bool {
        (0..2).all(|axis| {
            let of = |m, c| self.get(reading, m, axis, c);
            let (Some(df), Some(dl), Some(ef), Some(el)) = (
                of(Measure::Deviation, ControllerId::Fuzzy),
                of(Measure::Deviation, ControllerId::Lqr),
                of(Measure::Iae, ControllerId::Fuzzy).and_then(DisturbanceRow::change_pct),
                of(Measure::Iae, ControllerId::Lqr).and_then(DisturbanceRow::change_pct),
            ) else {
                return false;
            };
            df.with < dl.with && ef < el
        })
    }

    /// One paragraph per reading: our numbers and the verdict.
    pub fn verdict(&self) -> String {
        Reading::ALL
            .iter()
            .map(|&r| self.reading_verdict(r))
            .collect::<Vec<_>>()
            .join("\n\n")
    }

    fn reading_verdict(&self, reading: Reading) -> String {
        let mut s = format!("**Under the {}.** ", reading.label());
        for controller in CONTROLLERS {
            let parts: Vec<String> = (0..2)
                .filter_map(|axis| {
                    let r = self.get(reading, Measure::Iae, axis, controller)?;
                    let d = self.get(reading, Measure::Deviation, axis, controller)?;
                    Some(format!(
                        "{} IAE {} -> {} rad s ({:+.1} %), largest deviation from the undisturbed \
                         run {} rad",
                        AXES.get(axis).copied().unwrap_or("?"),
                        significant4(r.without),
                        significant4(r.with),
                        r.change_pct().unwrap_or(f64::NAN),
                        significant4(d.with)
                    ))
                })
                .collect();
            let _ = write!(
                s,
                "{}: {}. ",
                controller_label(controller),
                parts.join("; ")
            );
        }
        let yes_no = |b: bool| if b { "yes" } else { "no" };
        let _ = write!(
            s,
            "Does the fuzzy controller reject it better (smaller deviation and smaller IAE growth \
             on both axes)? {}. Does the paper's claim hold as stated (fuzzy IAE within \
             {UNCHANGED_PCT} % on both axes and FF+LQR+PID IAE up by {DEGRADED_PCT} % or more on \
             both)? {} (fuzzy nearly unchanged: {}; FF+LQR+PID degrades: {}).",
            yes_no(self.fuzzy_rejects_better(reading)),
            yes_no(self.claim_holds(reading)),
            yes_no(self.fuzzy_nearly_unchanged(reading)),
            yes_no(self.lqr_degrades(reading)),
        );
        s
    }

    /// As Markdown: `disturbance | quantity | axis | controller | without | with | change`.
    pub fn markdown(&self, notes: &str) -> String {
        let mut s = format!(
            "# Taskin 2014, Fig. 9/10: case 1 with and without a disturbance\n\n\
             {notes}\n\n| disturbance | quantity | axis | controller | without | with | change |\n\
             |---|---|---|---|---|---|---|\n"
        );
        for r in &self.rows {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} |",
                r.reading.id(),
                r.measure.label(),
                AXES.get(r.axis).copied().unwrap_or("?"),
                controller_label(r.controller),
                significant4(r.without),
                significant4(r.with),
                r.change_pct()
                    .map_or_else(|| "–".into(), |d| format!("{d:+.1} %"))
            );
        }
        s += "\n";
        s += &self.verdict();
        s += "\n";
        s
    }

    /// As CSV: `disturbance,quantity,axis,controller,without,with,change_pct`.
    pub fn csv(&self) -> String {
        let mut s = String::from("disturbance,quantity,axis,controller,without,with,change_pct\n");
        for r in &self.rows {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{}",
                r.reading.id(),
                r.measure.id(),
                AXES.get(r.axis).copied().unwrap_or("?"),
                r.controller.name(),
                r.without,
                r.with,
                r.change_pct()
                    .map_or_else(|| "-".into(), |d| format!("{d}"))
            );
        }
        s
    }
}

/// `measure` of one axis of `run`, `reference_run` being the undisturbed one.
fn value(
    measure: Measure,
    run: &Trajectory,
    reference_run: &Trajectory,
    axis: usize,
) -> Option<f64> {
    if axis > 1 {
        return None;
    }
    let series = run.axis(axis);
    let whole = Window::new(0.0, f64::INFINITY);
    Some(match measure {
        Measure::Iae => axis_metrics(&series, &whole).iae,
        Measure::Mse => axis_metrics(&series, &whole).mse,
        Measure::Mse20 => axis_metrics(&series, &Window::new(0.0, 20.0)).mse,
        Measure::Deviation => run
            .angle
            .get(axis)?
            .iter()
            .zip(reference_run.angle.get(axis)?)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max),
    })
}
