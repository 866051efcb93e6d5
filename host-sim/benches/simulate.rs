//! Wall time of whole closed-loop runs: 80 s of the TRMS at 1 kHz (80 001 control ticks, RK4),
//! the figure the README quotes, and of a robustness sweep of 100 TRMS plants (rayon, all
//! cores), and of the two parts every tick of such a run must compute whatever the loop around
//! them: the fuzzy controller's step and the TRMS plant's RK4 step (docs/architecture.md
//! §Simulation speed).
//! `cargo bench -p twinrotor-sim --bench simulate`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use twinrotor_sim::robust::{SweepConfig, sweep};
use twinrotor_sim::run::{RunOptions, Setup, run};
use twinrotor_sim::scenario::PlantKind;

fn trms_80s(c: &mut Criterion) {
    let mut group = c.benchmark_group("trms-80s-1kHz");
    group.sample_size(20);
    for controller in ["fuzzy", "lqr"] {
        let options = RunOptions::new(PlantKind::Trms).with(controller, "taskin-case1");
        group.bench_function(controller, |b| {
            b.iter(|| black_box(run(black_box(&options)).map(|(r, _)| r.axes[0].iae)))
        });
    }
    group.finish();
}

fn tras_50s(c: &mut Criterion) {
    let mut group = c.benchmark_group("tras-50s-100Hz");
    for controller in ["dilqr", "ccpid"] {
        let options = RunOptions::new(PlantKind::Tras).with(controller, "tras-step");
        group.bench_function(controller, |b| {
            b.iter(|| black_box(run(black_box(&options)).map(|(r, _)| r.axes[0].iae)))
        });
    }
    group.finish();
}

/// 100 TRMS plants ±20 % × 80 s at 1 kHz with the fuzzy controller: a tenth of the sweep
/// `robust --plant trms --controller fuzzy --samples 1000 --spread 0.2 --seed 1`.
fn robust_trms_100(c: &mut Criterion) {
    let mut group = c.benchmark_group("robust-trms-80s-1kHz");
    group.sample_size(10);
    let setup = Setup::new(&RunOptions::new(PlantKind::Trms).with("fuzzy", "taskin-case1"))
        .expect("the default setup");
    let config = SweepConfig {
        samples: 100,
        spread: 0.2,
        seed: 1,
    };
    group.bench_function("fuzzy-100-plants", |b| {
        b.iter(|| black_box(sweep(&setup, &config, None, || {}).map(|s| s.results.len())))
    });
    group.finish();
}

/// One fuzzy controller step (both axes) and one TRMS RK4 step (1 ms), each on 1,000 inputs
/// taken from Taskin case 1's trajectory shape: angles moving through the step from rest to
/// the reference, rates and commands of the same size as the run's.
fn tick_parts(c: &mut Criterion) {
    use twinrotor_core::fuzzy::FuzzyController;
    use twinrotor_core::{Controller, Measurement, Reference};
    use twinrotor_plant::Plant;
    use twinrotor_plant::trms::Trms;

    let mut group = c.benchmark_group("tick-parts");
    let inputs: Vec<[f64; 4]> = (0..1000)
        .map(|i| {
            let s = f64::from(i) / 1000.0;
            let phase = 2.0 * std::f64::consts::PI * s;
            [
                -0.4 + 0.6 * s,
                0.8 * s,
                0.3 * phase.cos(),
                0.5 * phase.sin(),
            ]
        })
        .collect();
    let mut fuzzy = FuzzyController::new(
        1e-3,
        twinrotor_core::fuzzy::Taskin,
        twinrotor_rig::papers::taskin_fuzzy(),
    );
    let reference = Reference {
        angle: [0.2, 0.8],
        rate: [0.0; 2],
    };
    let mut i = 0;
    group.bench_function("fuzzy-controller-step", |b| {
        b.iter(|| {
            i = (i + 1) % inputs.len();
            let [p, y, pd, yd] = inputs[i];
            let measurement = Measurement {
                angle: [p as f32, y as f32],
                rate: [pd as f32, yd as f32],
            };
            black_box(fuzzy.step(black_box(&reference), black_box(&measurement)))
        })
    });
    let plant = Trms::new(twinrotor_rig::papers::taskin_plant());
    group.bench_function("trms-rk4-step", |b| {
        b.iter(|| {
            i = (i + 1) % inputs.len();
            let u = [2.0 + inputs[i][2], -1.0 + inputs[i][3]];
            black_box(plant.rk4_step(black_box(&inputs[i]), &u, &[0.0; 2], 1e-3))
        })
    });
    group.finish();
}

criterion_group!(benches, trms_80s, tras_50s, robust_trms_100, tick_parts);
criterion_main!(benches);
