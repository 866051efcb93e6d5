//! Wall time of whole closed-loop runs: 80 s of the TRMS at 1 kHz (80 001 control ticks, RK4),
//! the figure the README quotes. `cargo bench -p twinrotor-sim --bench simulate`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use twinrotor_sim::run::{RunOptions, run};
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

criterion_group!(benches, trms_80s, tras_50s);
criterion_main!(benches);
