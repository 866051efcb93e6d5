//! The default integrator bounds of the controllers never bind in the papers' runs: every
//! built-in scenario, run with each of its plant's controllers at their paper (or default)
//! gains, keeps every integrator strictly inside its default bound, with margin. This is what
//! makes the bounds safe to have on by default: the reproduced tables cannot move because of
//! them (the reproduction tests check the tables themselves).

use twinrotor_core::antiwindup::Limits;
use twinrotor_core::dilqr::Dilqr;
use twinrotor_core::lqr::{LqrPid, LqrPidConfig};
use twinrotor_core::pid::{CrossCoupledPid, CrossCoupledPidConfig};
use twinrotor_core::{Command, Controller, Measurement, Reference};
use twinrotor_sim::controllers::dilqr_paper_config;
use twinrotor_sim::scenario::{PlantKind, Scenario, builtin};
use twinrotor_sim::sim::{SimConfig, simulate};

/// A controller with its integrator bound removed, recording the largest `|integral|` it
/// reaches per axis (in output units).
struct Probe<C> {
    inner: C,
    integral: fn(&C) -> [f32; 2],
    largest: [f32; 2],
}

impl<C: Controller> Controller for Probe<C> {
    fn step(&mut self, r: &Reference, m: &Measurement) -> Command {
        let u = self.inner.step(r, m);
        for (largest, v) in self.largest.iter_mut().zip((self.integral)(&self.inner)) {
            *largest = largest.max(v.abs());
        }
        u
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
    fn period(&self) -> f32 {
        self.inner.period()
    }
}

/// The largest `|integral|` per axis of `probe` over `scenario`.
fn largest<C: Controller>(mut probe: Probe<C>, scenario: &Scenario) -> [f32; 2] {
    let config = SimConfig::for_scenario(scenario);
    match scenario.plant {
        PlantKind::Trms => simulate(
            &twinrotor_rig::papers::taskin_trms(),
            [0.0; 4],
            &mut probe,
            scenario,
            &config,
        ),
        PlantKind::Tras => simulate(
            &twinrotor_rig::papers::inteco_tras(),
            [0.0; 6],
            &mut probe,
            scenario,
            &config,
        ),
    }
    .expect("scenario runs");
    probe.largest
}

/// Each axis' largest integral is below `share` of its default bound.
fn assert_inside(name: &str, scenario: &str, largest: [f32; 2], bounds: [Limits; 2]) {
    const SHARE: f32 = 0.8;
    println!(
        "{name:6} {scenario:26} largest |integral| {largest:?} of bounds ±[{}, {}]",
        bounds[0].hi(),
        bounds[1].hi()
    );
    for (v, b) in largest.iter().zip(bounds) {
        assert!(
            *v < SHARE * b.hi() && -b.lo() == b.hi(),
            "{name} on {scenario}: integral reaches {v}, bound {b:?}"
        );
    }
}

#[test]
fn default_integrator_bounds_never_bind_in_the_papers_runs() {
    let mut runs = 0;
    for scenario in builtin() {
        match scenario.plant {
            PlantKind::Trms => {
                let config = LqrPidConfig {
                    integral_limits: [Limits::NONE; 2],
                    ..twinrotor_rig::papers::taskin_lqr()
                };
                let probe = Probe {
                    inner: LqrPid::new(0.001, config).unwrap(),
                    integral: LqrPid::integral,
                    largest: [0.0; 2],
                };
                let got = largest(probe, &scenario);
                assert_inside(
                    "lqr",
                    scenario.name,
                    got,
                    twinrotor_rig::papers::taskin_lqr().integral_limits,
                );
            }
            PlantKind::Tras => {
                let config = CrossCoupledPidConfig {
                    integral_limits: [Limits::NONE; 2],
                    ..twinrotor_rig::papers::inteco_ccpid()
                };
                let probe = Probe {
                    inner: CrossCoupledPid::new(0.01, config).unwrap(),
                    integral: CrossCoupledPid::integral,
                    largest: [0.0; 2],
                };
                let got = largest(probe, &scenario);
                assert_inside(
                    "ccpid",
                    scenario.name,
                    got,
                    twinrotor_rig::papers::inteco_ccpid().integral_limits,
                );

                let mut config = dilqr_paper_config(0.01).unwrap();
                config.integral_limits = [Limits::NONE; 2];
                let k_e = config.planes.map(|p| p.k_e);
                let probe = Probe {
                    inner: Dilqr::new(0.01, config).unwrap(),
                    integral: dilqr_integral_action,
                    largest: [0.0; 2],
                };
                let got = largest(probe, &scenario);
                assert!(k_e.iter().all(|k| *k > 0.0));
                assert_inside(
                    "dilqr",
                    scenario.name,
                    got,
                    dilqr_paper_config(0.01).unwrap().integral_limits,
                );
            }
        }
        runs += 1;
    }
    assert!(runs >= 7, "only {runs} scenarios");
}

/// `K_e x_a` per plane.
fn dilqr_integral_action(c: &Dilqr) -> [f32; 2] {
    let [h, v] = c.integrals();
    let [gh, gv] = c.config().planes;
    [h * gh.k_e, v * gv.k_e]
}
