//! The closed loop: plant + controller + scenario, at a fixed control period.
//!
//! Timing: at tick `k` (time `t_k = k·dt`) the sensors sample the plant, the controller
//! computes `u_k`, and the plant integrates over `[t_k, t_k + dt)` with `u_k` held (zero-order
//! hold) in `substeps` RK4 steps. Each tick is handed to a [`TickSink`] as it happens: the
//! streaming metrics ([`crate::report::ScenarioMetrics`]), a [`Trajectory`] recorder, a
//! [`CsvWriter`], or several of them at once (a tuple), so a run needs memory for the whole
//! trajectory only when something asks for it.

use std::io::Write;

use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};
use twinrotor_core::{Controller, Measurement, Reference};
use twinrotor_plant::{Plant, step_zoh};

use crate::faults::Injector;
use crate::metrics::AxisSeries;
use crate::scenario::PlantDefaults as _;
use crate::scenario::{PlantKind, Scenario, TickSignals};

/// Most control ticks of one run (10⁸: about a day of the TRMS at 1 kHz; at ≈ 0.3 µs per tick
/// half a minute of CPU, and 8.8 GB if it were recorded).
pub const MAX_TICKS: f64 = 1e8;
/// Most RK4 steps per control period (1000 steps of 1 µs at the TRMS's 1 ms: far below any
/// time constant of either rig, more only burns time).
pub const MAX_SUBSTEPS: u32 = 1000;
/// Most RK4 steps of one run (ticks × substeps), so that no setting runs for hours.
pub const MAX_RK4_STEPS: f64 = 1e9;
/// Largest standard deviation of the angle measurement noise, rad. Every measured axis of both
/// rigs moves within a few rad (the pitch beams within about ±1 rad), so noise beyond 1 rad
/// drowns the whole range and no longer describes a sensor.
pub const MAX_NOISE_STD: f64 = 1.0;

/// How to run a scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    /// Control period, s.
    pub dt: f64,
    /// RK4 steps per control period (the plant may integrate finer than it is controlled).
    pub substeps: u32,
    /// Run length, s.
    pub duration: f64,
    /// Standard deviation of the white Gaussian noise added to each measured angle, rad.
    pub noise_std: f64,
    /// Seed of the noise generator (runs are reproducible).
    pub seed: u64,
    /// Quantise the measured angles to the rig's encoder resolution.
    pub quantise: bool,
    /// Longest meaningful control period for the plant, s ([`crate::scenario::PlantKind::max_dt`]).
    pub max_dt: f64,
}

impl SimConfig {
    /// The defaults for a scenario: its plant's control period, one RK4 step per period, the
    /// scenario's length, no noise, no quantisation.
    pub fn for_scenario(scenario: &Scenario) -> Self {
        Self {
            dt: scenario.plant.default_dt(),
            substeps: 1,
            duration: scenario.duration,
            noise_std: 0.0,
            seed: 0,
            quantise: false,
            max_dt: scenario.plant.max_dt(),
        }
    }

    /// Check the configuration, with a one-line reason when it is unusable.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |v: f64, what: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!(
                    "{what} must be a positive finite number, got {}",
                    readable(v)
                ))
            }
        };
        positive(self.dt, "control period (dt)")?;
        positive(self.duration, "duration")?;
        if self.dt > self.max_dt {
            return Err(format!(
                "control period {} s is beyond the plant's dynamics (at most {} s)",
                readable(self.dt),
                self.max_dt
            ));
        }
        if self.dt > self.duration {
            return Err(format!(
                "control period {} s is longer than the run ({} s)",
                readable(self.dt),
                readable(self.duration)
            ));
        }
        let ticks = self.duration / self.dt;
        if ticks > MAX_TICKS {
            return Err(format!(
                "{ticks:.3e} control periods (duration / dt) exceed the maximum {MAX_TICKS:e}: \
                 use a longer period or a shorter run"
            ));
        }
        if !(1..=MAX_SUBSTEPS).contains(&self.substeps) {
            return Err(format!(
                "substeps must be between 1 and {MAX_SUBSTEPS}, got {}",
                self.substeps
            ));
        }
        let steps = ticks * f64::from(self.substeps);
        if steps > MAX_RK4_STEPS {
            return Err(format!(
                "{steps:.3e} RK4 steps (duration / dt x substeps) exceed the maximum \
                 {MAX_RK4_STEPS:e}: use fewer substeps or a shorter run"
            ));
        }
        if !(self.noise_std.is_finite() && (0.0..=MAX_NOISE_STD).contains(&self.noise_std)) {
            return Err(format!(
                "noise must be between 0 and {MAX_NOISE_STD} rad, got {}",
                readable(self.noise_std)
            ));
        }
        Ok(())
    }

    /// Number of recorded ticks (`t = 0, dt, …, duration`).
    pub fn ticks(&self) -> usize {
        (self.duration / self.dt).round() as usize + 1
    }
}

/// A number for an error message: scientific notation when plain decimals would be long.
pub fn readable(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// One control tick as the simulator sees it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tick {
    /// Time, s.
    pub t: f64,
    /// Reference (angle, rate) per axis, rad and rad/s.
    pub reference: [(f64, f64); 2],
    /// Controlled angle per axis (plant angle plus output disturbance, without sensor noise), rad.
    pub angle: [f64; 2],
    /// Angular rate per axis, rad/s.
    pub rate: [f64; 2],
    /// Command the controller issued per axis (plant input units).
    pub command: [f64; 2],
    /// Angle per axis as the sensors reported it (with the configured noise and encoder
    /// quantisation, before any injected fault), rad.
    pub measured: [f64; 2],
}

/// Whatever consumes a run tick by tick.
pub trait TickSink {
    /// Take the next tick; an error stops the run.
    fn record(&mut self, tick: &Tick) -> Result<(), String>;
}

impl<S: TickSink + ?Sized> TickSink for &mut S {
    fn record(&mut self, tick: &Tick) -> Result<(), String> {
        (**self).record(tick)
    }
}

impl<A: TickSink, B: TickSink> TickSink for (A, B) {
    fn record(&mut self, tick: &Tick) -> Result<(), String> {
        self.0.record(tick)?;
        self.1.record(tick)
    }
}

impl<S: TickSink> TickSink for Option<S> {
    fn record(&mut self, tick: &Tick) -> Result<(), String> {
        self.as_mut().map_or(Ok(()), |s| s.record(tick))
    }
}

/// A recorded run, one entry per control tick (struct of arrays, per axis).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// Tick times, s.
    pub t: Vec<f64>,
    /// Reference angle per axis, rad.
    pub reference: [Vec<f64>; 2],
    /// Reference rate per axis, rad/s.
    pub reference_rate: [Vec<f64>; 2],
    /// Controlled angle per axis (plant angle plus output disturbance, without sensor noise), rad.
    pub angle: [Vec<f64>; 2],
    /// Angular rate per axis, rad/s.
    pub rate: [Vec<f64>; 2],
    /// Command the controller issued per axis (plant input units).
    pub command: [Vec<f64>; 2],
    /// Angle per axis as the sensors reported it, rad ([`Tick::measured`]).
    pub measured: [Vec<f64>; 2],
}

impl Trajectory {
    /// An empty trajectory with room for `n` ticks.
    pub fn with_capacity(n: usize) -> Self {
        let v = || [Vec::with_capacity(n), Vec::with_capacity(n)];
        Self {
            t: Vec::with_capacity(n),
            reference: v(),
            reference_rate: v(),
            angle: v(),
            rate: v(),
            command: v(),
            measured: v(),
        }
    }

    /// Record one tick: time, reference (angle, rate), controlled angle, rate and command per
    /// axis; the measured angle is the controlled one (no sensor model).
    pub fn push(
        &mut self,
        t: f64,
        reference: [(f64, f64); 2],
        angle: [f64; 2],
        rate: [f64; 2],
        command: [f64; 2],
    ) {
        self.t.push(t);
        for i in 0..2 {
            self.reference[i].push(reference[i].0);
            self.reference_rate[i].push(reference[i].1);
            self.angle[i].push(angle[i]);
            self.rate[i].push(rate[i]);
            self.command[i].push(command[i]);
            self.measured[i].push(angle[i]);
        }
    }

    /// Number of ticks.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether no tick is recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Tick `k`, if recorded.
    pub fn tick(&self, k: usize) -> Option<Tick> {
        let at = |v: &[Vec<f64>; 2]| Some([*v[0].get(k)?, *v[1].get(k)?]);
        let (r, rd) = (at(&self.reference)?, at(&self.reference_rate)?);
        Some(Tick {
            t: *self.t.get(k)?,
            reference: [(r[0], rd[0]), (r[1], rd[1])],
            angle: at(&self.angle)?,
            rate: at(&self.rate)?,
            command: at(&self.command)?,
            measured: at(&self.measured)?,
        })
    }

    /// The recorded ticks in order.
    pub fn ticks(&self) -> impl Iterator<Item = Tick> + '_ {
        (0..self.len()).map_while(|k| self.tick(k))
    }

    /// Feed the recorded ticks to `sink`, as if the run happened again.
    pub fn replay(&self, sink: &mut impl TickSink) -> Result<(), String> {
        self.ticks().try_for_each(|tick| sink.record(&tick))
    }

    /// Axis `i` (0 or 1) as the metrics see it: reference, controlled angle, command.
    pub fn axis(&self, i: usize) -> AxisSeries<'_> {
        AxisSeries {
            t: &self.t,
            reference: &self.reference[i],
            output: &self.angle[i],
            command: &self.command[i],
        }
    }

    /// Write the trajectory of a `plant` run as CSV (the format of [`CsvWriter`]).
    pub fn write_csv(&self, plant: PlantKind, out: impl Write) -> std::io::Result<()> {
        let mut csv = CsvWriter::new(out, plant)?;
        for tick in self.ticks() {
            csv.write(&tick)?;
        }
        csv.finish()
    }
}

impl TickSink for Trajectory {
    fn record(&mut self, tick: &Tick) -> Result<(), String> {
        self.push(tick.t, tick.reference, tick.angle, tick.rate, tick.command);
        for (recorded, &m) in self.measured.iter_mut().zip(&tick.measured) {
            if let Some(last) = recorded.last_mut() {
                *last = m;
            }
        }
        Ok(())
    }
}

/// Writes a run as CSV while it runs, one row per tick; each column name ends in its unit:
/// `t_s, r_<axis>_rad…, rdot_<axis>_rad_s…, y_<axis>_rad…, ydot_<axis>_rad_s…,
/// u_<axis>_<V|normalised>…, meas_<axis>_rad…` (shortest round-trip decimal representation of
/// each value): time, reference angle and rate, controlled angle and rate, the command, and the
/// angle as measured (noise, quantisation). `t_s`, `u_…` and `meas_…` are the experiment log
/// that `identify` reads (docs/identification.md).
#[derive(Debug)]
pub struct CsvWriter<W: Write> {
    out: W,
}

impl<W: Write> CsvWriter<W> {
    /// Write the header for a run of `plant` (its axis names and input unit).
    pub fn new(mut out: W, plant: PlantKind) -> std::io::Result<Self> {
        let ([a, b], u) = (plant.axes(), plant.input_unit());
        writeln!(
            out,
            "t_s,r_{a}_rad,r_{b}_rad,rdot_{a}_rad_s,rdot_{b}_rad_s,y_{a}_rad,y_{b}_rad,\
             ydot_{a}_rad_s,ydot_{b}_rad_s,u_{a}_{u},u_{b}_{u},meas_{a}_rad,meas_{b}_rad"
        )?;
        Ok(Self { out })
    }

    /// Write one row.
    pub fn write(&mut self, tick: &Tick) -> std::io::Result<()> {
        let [(r0, rd0), (r1, rd1)] = tick.reference;
        write!(self.out, "{},{r0},{r1},{rd0},{rd1}", tick.t)?;
        for pair in [tick.angle, tick.rate, tick.command, tick.measured] {
            write!(self.out, ",{},{}", pair[0], pair[1])?;
        }
        writeln!(self.out)
    }

    /// Flush what is buffered.
    pub fn finish(mut self) -> std::io::Result<()> {
        self.out.flush()
    }

    /// The writer, with everything written.
    pub fn into_inner(self) -> W {
        self.out
    }
}

impl<W: Write> TickSink for CsvWriter<W> {
    fn record(&mut self, tick: &Tick) -> Result<(), String> {
        self.write(tick)
            .map_err(|e| format!("writing the CSV failed: {e}"))
    }
}

/// Run `controller` on `plant` from state `x0` through `scenario`, recording every tick.
///
/// The controller works in `f32` (as on target); the plant in `f64`. Returns the recorded
/// trajectory, or the configuration error.
pub fn simulate<const N: usize, P: Plant<N>>(
    plant: &P,
    x0: [f64; N],
    controller: &mut dyn Controller,
    scenario: &Scenario,
    config: &SimConfig,
) -> Result<Trajectory, String> {
    config.validate()?;
    let mut trajectory = Trajectory::with_capacity(config.ticks());
    simulate_into(plant, x0, controller, scenario, config, &mut trajectory)?;
    Ok(trajectory)
}

/// Run `controller` on `plant` from state `x0` through `scenario`, handing each tick to `sink`
/// as it happens (nothing is stored here).
pub fn simulate_into<const N: usize, P: Plant<N>, S: TickSink + ?Sized>(
    plant: &P,
    x0: [f64; N],
    controller: &mut dyn Controller,
    scenario: &Scenario,
    config: &SimConfig,
    sink: &mut S,
) -> Result<(), String> {
    let mut none = Injector::none();
    simulate_with_faults(plant, x0, controller, scenario, config, &mut none, sink)
}

/// [`simulate_into`] with the faults of `faults` injected (sensor faults corrupt the
/// measurement the controller sees, thrust faults change the plant; the ticks carry the true
/// angles), noting the controller's reaction in `faults`.
pub fn simulate_with_faults<const N: usize, P: Plant<N>, S: TickSink + ?Sized>(
    plant: &P,
    x0: [f64; N],
    controller: &mut dyn Controller,
    scenario: &Scenario,
    config: &SimConfig,
    faults: &mut Injector,
    sink: &mut S,
) -> Result<(), String> {
    config.validate()?;
    let n = config.ticks();
    let mut rng = StdRng::seed_from_u64(config.seed);
    let noise = Normal::new(0.0, config.noise_std).map_err(|e| e.to_string())?;
    let counts = plant.counts_per_rev();
    let quantise = |angle: f64, cpr: u32| {
        let step = std::f64::consts::TAU / f64::from(cpr);
        (angle / step).round() * step
    };
    let mut signals = TickSignals::new(scenario);
    let mut x = x0;
    // The plant once a thrust fault has changed it.
    let mut changed: Option<P> = None;
    for k in 0..n {
        if let Some(gain) = faults.thrust_change(k) {
            changed = Some(plant.with_thrust_gain(gain));
        }
        let plant = changed.as_ref().unwrap_or(plant);
        let t = k as f64 * config.dt;
        let true_angle = plant.angles(&x);
        let rate = plant.rates(&x);
        let r = signals.reference_at(t);
        let d_out = signals.output_disturbance_at(t);
        let angle = [true_angle[0] + d_out[0], true_angle[1] + d_out[1]];
        let mut reference = Reference::default();
        let mut measurement = Measurement::default();
        let mut measured = angle;
        for i in 0..2 {
            let mut seen = angle[i];
            if config.noise_std > 0.0 {
                seen += noise.sample(&mut rng);
            }
            if config.quantise {
                seen = quantise(seen, counts[i]);
            }
            reference.angle[i] = r[i].0 as f32;
            reference.rate[i] = r[i].1 as f32;
            measured[i] = seen;
            measurement.angle[i] = seen as f32;
            measurement.rate[i] = rate[i] as f32;
        }
        let u = if faults.is_empty() {
            controller.step(&reference, &measurement)
        } else {
            faults.corrupt(k, &mut measurement);
            let command = controller.step(&reference, &measurement);
            faults.react(k, controller.rejection(), controller.latched());
            command
        };
        let u = u.u.map(f64::from);
        sink.record(&Tick {
            t,
            reference: r,
            angle,
            rate,
            command: u,
            measured,
        })?;
        let d = signals.input_disturbance_at(t);
        x = step_zoh(plant, &x, &u, &d, config.dt, config.substeps);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::find;
    use twinrotor_core::Command;
    use twinrotor_plant::{Trms, TrmsParams};

    /// A plain PD with gravity feed-forward, standing in for the real controllers.
    struct Pd {
        kp: f32,
        kd: f32,
        ff: f32,
        calls: usize,
    }

    impl Controller for Pd {
        fn step(&mut self, r: &Reference, m: &Measurement) -> Command {
            self.calls += 1;
            let u = |i: usize| self.kp * (r.angle[i] - m.angle[i]) - self.kd * m.rate[i];
            Command {
                u: [
                    (self.ff * r.angle[0].cos() + u(0)).clamp(-24.0, 24.0),
                    u(1).clamp(-15.0, 15.0),
                ],
            }
        }
        fn reset(&mut self) {}
        fn period(&self) -> f32 {
            1e-3
        }
    }

    fn pd() -> Pd {
        Pd {
            kp: 40.0,
            kd: 10.0,
            ff: TrmsParams::default().gravity_voltage(0.0) as f32,
            calls: 0,
        }
    }

    #[test]
    fn pd_tracks_taskin_case1_steps() {
        let scenario = find("taskin-case1").unwrap();
        let cfg = SimConfig::for_scenario(&scenario);
        let mut c = pd();
        let traj = simulate(&Trms::default(), [0.0; 4], &mut c, &scenario, &cfg).unwrap();
        assert_eq!(traj.t.len(), 80_001);
        assert_eq!(c.calls, 80_001);
        assert!((traj.t[80_000] - 80.0).abs() < 1e-9);
        // Steady state of the first step (θ, ψ → 1 rad), solved from Eq. 1–2 with the PD law:
        // K_pp u_p + K_py u_y = m g l cos θ and K_yp u_p + K_yy u_y = 0, u_y = kp·e_y,
        // u_p = ff cos 1 + kp·e_p (e = r − y), θ = 1 − e_p. The pitch motor's torque on yaw
        // leaves a yaw offset; gravity is taken at the settled θ, not at the reference (a
        // fixed point of e_p, converged in a few iterations).
        let p = TrmsParams::default();
        let mut e_p = 0.0f64;
        for _ in 0..20 {
            let u_p = p.m * p.g * p.l_cm * (1.0 - e_p).cos() / (p.k_pp - p.k_py * p.k_yp / p.k_yy);
            e_p = (u_p - p.gravity_voltage(0.0) * 1f64.cos()) / 40.0;
        }
        let u_p = p.gravity_voltage(0.0) * 1f64.cos() + 40.0 * e_p;
        let e_y = -p.k_yp * u_p / p.k_yy / 40.0;
        // Offsets of 2.3 mrad and 52 mrad; the loop settles on them to within 1e-6 rad (f32
        // commands and readings).
        assert!(e_p > 2e-3 && e_y < -0.05, "{e_p} {e_y}");
        let [pitch, yaw] = [0, 1].map(|i| 1.0 - traj.angle[i][19_999]);
        assert!(
            (pitch - e_p).abs() < 1e-6,
            "pitch offset {pitch}, solved {e_p}"
        );
        assert!((yaw - e_y).abs() < 1e-6, "yaw offset {yaw}, solved {e_y}");
        assert_eq!(traj.reference[0][20_000], -1.0);
        // The sine part's rate is the analytic derivative.
        let w = std::f64::consts::TAU * 0.025;
        assert!((traj.reference_rate[0][50_000] - w * (w * 50.0).cos()).abs() < 1e-12);
    }

    #[test]
    fn substeps_do_not_change_a_smooth_run() {
        let scenario = find("taskin-case2").unwrap();
        let mut cfg = SimConfig::for_scenario(&scenario);
        cfg.duration = 5.0;
        let one = simulate(&Trms::default(), [0.0; 4], &mut pd(), &scenario, &cfg).unwrap();
        cfg.substeps = 4;
        let four = simulate(&Trms::default(), [0.0; 4], &mut pd(), &scenario, &cfg).unwrap();
        let worst = one.angle[0]
            .iter()
            .zip(&four.angle[0])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "RK4 at 1 ms vs 0.25 ms: {worst}");
    }

    #[test]
    fn noise_is_seeded_and_output_disturbance_is_seen() {
        let scenario = find("tras-disturbance").unwrap();
        let mut cfg = SimConfig::for_scenario(&scenario);
        cfg.noise_std = 0.01;
        cfg.seed = 7;
        struct Echo(Vec<f32>);
        impl Controller for Echo {
            fn step(&mut self, _: &Reference, m: &Measurement) -> Command {
                self.0.push(m.angle[0]);
                Command::ZERO
            }
            fn reset(&mut self) {}
            fn period(&self) -> f32 {
                0.01
            }
        }
        let plant = twinrotor_plant::Tras::default();
        let run = |cfg: &SimConfig| {
            let mut e = Echo(Vec::new());
            let traj = simulate(&plant, [0.0; 6], &mut e, &scenario, cfg).unwrap();
            (e.0, traj)
        };
        let (a, traj) = run(&cfg);
        let (b, _) = run(&cfg);
        assert_eq!(a, b, "same seed, same noise");
        cfg.seed = 8;
        assert_ne!(a, run(&cfg).0);
        // The recorded angle jumps by the 0.2 rad disturbance at 25 s (the plant itself is smooth).
        let k = 2500;
        assert!((traj.angle[0][k] - traj.angle[0][k - 1] - 0.2).abs() < 0.01);
    }

    #[test]
    fn bad_configurations_are_rejected() {
        let scenario = find("tras-step").unwrap();
        let base = SimConfig::for_scenario(&scenario);
        for bad in [
            SimConfig { dt: 0.0, ..base },
            SimConfig {
                dt: f64::NAN,
                ..base
            },
            SimConfig {
                duration: -1.0,
                ..base
            },
            SimConfig {
                substeps: 0,
                ..base
            },
            SimConfig { dt: 100.0, ..base },
            SimConfig {
                noise_std: f64::INFINITY,
                ..base
            },
            SimConfig {
                noise_std: 1.5,
                ..base
            },
            SimConfig {
                substeps: MAX_SUBSTEPS + 1,
                ..base
            },
            // The TRAS's bound is 0.08 s.
            SimConfig { dt: 0.09, ..base },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
        assert!(base.validate().is_ok());
        assert!(SimConfig { dt: 0.08, ..base }.validate().is_ok());
    }

    /// The metrics streamed during a run equal those of the whole recorded series, and the
    /// streamed CSV equals the one written from the recording.
    #[test]
    fn streaming_sinks_match_the_recorded_run() {
        use crate::metrics::axis_metrics;
        use crate::report::ScenarioMetrics;
        let scenario = find("taskin-case2").unwrap();
        let mut cfg = SimConfig::for_scenario(&scenario);
        cfg.duration = 25.0;
        let traj = simulate(&Trms::default(), [0.0; 4], &mut pd(), &scenario, &cfg).unwrap();
        let mut sinks = (
            ScenarioMetrics::new(&scenario),
            CsvWriter::new(Vec::new(), PlantKind::Trms).unwrap(),
        );
        simulate_into(
            &Trms::default(),
            [0.0; 4],
            &mut pd(),
            &scenario,
            &cfg,
            &mut sinks,
        )
        .unwrap();
        let streamed = sinks.0.finish();
        // Pitch steps to 1 rad over [0, 20): every metric defined, equal to the batch ones.
        let batch = axis_metrics(&traj.axis(0), &scenario.windows[0]);
        assert!(batch.settling_time_5.is_some() && batch.rise_time.is_some());
        assert_eq!(streamed[0], batch);
        let mut recorded = Vec::new();
        traj.write_csv(PlantKind::Trms, &mut recorded).unwrap();
        assert_eq!(sinks.1.out, recorded);
    }

    #[test]
    fn csv_has_a_header_and_one_row_per_tick() {
        let scenario = find("taskin-case3").unwrap();
        let mut cfg = SimConfig::for_scenario(&scenario);
        cfg.duration = 0.01;
        let traj = simulate(&Trms::default(), [0.0; 4], &mut pd(), &scenario, &cfg).unwrap();
        let mut buf = Vec::new();
        traj.write_csv(PlantKind::Trms, &mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let lines: Vec<_> = text.lines().collect();
        assert_eq!(lines.len(), 1 + 11);
        assert!(lines[0].starts_with("t_s,r_pitch_rad,r_yaw_rad,"));
        assert!(lines[0].ends_with(",u_pitch_V,u_yaw_V,meas_pitch_rad,meas_yaw_rad"));
        assert_eq!(lines[1].split(',').count(), 13);
    }
}
