//! The closed loop: plant + controller + scenario, at a fixed control period.
//!
//! Timing: at tick `k` (time `t_k = k·dt`) the sensors sample the plant, the controller
//! computes `u_k`, and the plant integrates over `[t_k, t_k + dt)` with `u_k` held (zero-order
//! hold) in `substeps` RK4 steps. Each tick is handed to a [`TickSink`] as it happens: the
//! streaming metrics ([`crate::report::ScenarioMetrics`]), a [`Trajectory`] recorder, a
//! [`CsvWriter`], or several of them at once (a tuple), so a run needs memory for the whole
//! trajectory only when something asks for it.

use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};
use twinrotor_core::{Controller, Measurement, Reference};
use twinrotor_plant::{Motors, Plant};

use crate::counter::Counter;
use crate::faults::Injector;
use crate::scenario::{Scenario, TickSignals};
pub use crate::tick::{
    ConfigError, CsvWriter, MAX_NOISE_STD, MAX_RK4_STEPS, MAX_SUBSTEPS, MAX_TICKS, SimConfig,
    SinkError, Tick, TickSink, Trajectory,
};

/// Why a closed-loop run could not start or stopped early.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The run's settings are unusable.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A recorder stopped the run.
    #[error(transparent)]
    Sink(#[from] SinkError),
    /// The measurement noise could not be set up.
    #[error("{0}")]
    Noise(#[from] rand_distr::NormalError),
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
) -> Result<Trajectory, SimError> {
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
) -> Result<(), SimError> {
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
) -> Result<(), SimError> {
    config.validate()?;
    let n = config.ticks();
    let mut rng = StdRng::seed_from_u64(config.seed);
    let noise = Normal::new(0.0, config.noise_std)?;
    // `--quantise`: each angle as the rig's quadrature counter reports it (crate::counter).
    let encoders = plant.encoders();
    let counters = [0, 1].map(|i| Counter::of(&encoders, i));
    let mut signals = TickSignals::new(scenario);
    let mut x = x0;
    let mut motors = Motors::AT_REST;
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
                seen = counters[i].read(seen);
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
        x = motors.step(plant, &x, &u, &d, config.dt, config.substeps);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::PlantKind;
    use crate::scenario::find;
    use twinrotor_core::Command;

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
            ff: twinrotor_rig::papers::taskin_plant().gravity_voltage(0.0) as f32,
            calls: 0,
        }
    }

    #[test]
    fn pd_tracks_taskin_case1_steps() {
        let scenario = find("taskin-case1").unwrap();
        let cfg = SimConfig::for_scenario(&scenario);
        let mut c = pd();
        let traj = simulate(
            &twinrotor_rig::papers::taskin_trms(),
            [0.0; 4],
            &mut c,
            &scenario,
            &cfg,
        )
        .unwrap();
        assert_eq!(traj.t.len(), 80_001);
        assert_eq!(c.calls, 80_001);
        assert!((traj.t[80_000] - 80.0).abs() < 1e-9);
        // Steady state of the first step (θ, ψ → 1 rad), solved from Eq. 1–2 with the PD law:
        // K_pp u_p + K_py u_y = m g l cos θ and K_yp u_p + K_yy u_y = 0, u_y = kp·e_y,
        // u_p = ff cos 1 + kp·e_p (e = r − y), θ = 1 − e_p. The pitch motor's torque on yaw
        // leaves a yaw offset; gravity is taken at the settled θ, not at the reference (a
        // fixed point of e_p, converged in a few iterations).
        let p = twinrotor_rig::papers::taskin_plant();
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
        let one = simulate(
            &twinrotor_rig::papers::taskin_trms(),
            [0.0; 4],
            &mut pd(),
            &scenario,
            &cfg,
        )
        .unwrap();
        cfg.substeps = 4;
        let four = simulate(
            &twinrotor_rig::papers::taskin_trms(),
            [0.0; 4],
            &mut pd(),
            &scenario,
            &cfg,
        )
        .unwrap();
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
        let plant = twinrotor_rig::papers::inteco_tras();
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

    /// `quantise` reports what a quadrature counter holds: the count's edge below the true
    /// angle (above it for a reversed encoder), on the grid of counts from the rest angle.
    #[test]
    fn quantised_angles_are_the_counts_edge_below_from_the_rest_angle() {
        let scenario = find("taskin-case1").unwrap();
        let mut cfg = SimConfig::for_scenario(&scenario);
        cfg.duration = 2.0;
        cfg.quantise = true;
        let mut trms = twinrotor_rig::papers::taskin_trms();
        trms.params.encoders.rest_angle = [-0.3, 0.1];
        trms.params.encoders.reversed = [false, true];
        let traj = simulate(&trms, [0.0; 4], &mut pd(), &scenario, &cfg).unwrap();
        let step = [4096.0, 8192.0].map(|c: f64| std::f64::consts::TAU / c);
        for k in 0..traj.t.len() {
            for (axis, step) in step.iter().enumerate() {
                let (angle, seen) = (traj.angle[axis][k], traj.measured[axis][k]);
                let counts = (seen - trms.params.encoders.rest_angle[axis]) / step;
                assert!(
                    (counts - counts.round()).abs() < 1e-6,
                    "off the grid: {counts}"
                );
                // Up-counting pitch: at or below, within a count; reversed yaw: at or above.
                let below = if axis == 0 {
                    angle - seen
                } else {
                    seen - angle
                };
                assert!(
                    (-1e-12..step + 1e-12).contains(&below),
                    "tick {k} axis {axis}: {seen} for {angle}"
                );
            }
        }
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
        let traj = simulate(
            &twinrotor_rig::papers::taskin_trms(),
            [0.0; 4],
            &mut pd(),
            &scenario,
            &cfg,
        )
        .unwrap();
        let mut sinks = (
            ScenarioMetrics::new(&scenario),
            CsvWriter::new(Vec::new(), PlantKind::Trms).unwrap(),
        );
        simulate_into(
            &twinrotor_rig::papers::taskin_trms(),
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
        assert_eq!(sinks.1.written(), &recorded);
    }

    #[test]
    fn csv_has_a_header_and_one_row_per_tick() {
        let scenario = find("taskin-case3").unwrap();
        let mut cfg = SimConfig::for_scenario(&scenario);
        cfg.duration = 0.01;
        let traj = simulate(
            &twinrotor_rig::papers::taskin_trms(),
            [0.0; 4],
            &mut pd(),
            &scenario,
            &cfg,
        )
        .unwrap();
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
