//! Cost of the fuzzy controller on the host: one `FuzzyController::step` (both axes) and one
//! evaluation of Taskin's fuzzy system. `cargo bench -p twinrotor-sim --bench fuzzy` (here, not in
//! `twinrotor-core`, because it takes Taskin's scalings from the rig file through `twinrotor-rig`).

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use twinrotor_core::fuzzy::{FuzzyController, TASKIN_FIS};
use twinrotor_core::{Controller, Measurement, Reference};

/// A fixed spread of operating points, cycled so the branch predictor sees varied inputs
/// (the cost is meant to be input-independent).
fn points() -> Vec<[f32; 3]> {
    let mut state = 0x1234_5678_u32;
    (0..256)
        .map(|_| {
            [0; 3].map(|_| {
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                (state as f32 / u32::MAX as f32) * 2.0 - 1.0
            })
        })
        .collect()
}

fn fis_evaluate(c: &mut Criterion) {
    let points = points();
    let mut i = 0;
    // Tables as constants (what `FuzzyController::taskin` runs).
    c.bench_function("fuzzy/fis_evaluate", |b| {
        b.iter(|| {
            i = (i + 1) % points.len();
            black_box(TASKIN_FIS.evaluate(black_box(points[i])))
        })
    });
    // Tables behind an opaque reference (a system built at run time).
    let fis = TASKIN_FIS;
    c.bench_function("fuzzy/fis_evaluate_by_ref", |b| {
        b.iter(|| {
            i = (i + 1) % points.len();
            black_box(black_box(&fis).evaluate(black_box(points[i])))
        })
    });
}

fn controller_step(c: &mut Criterion) {
    let points = points();
    let mut controller = FuzzyController::new(
        1e-3,
        twinrotor_core::fuzzy::Taskin,
        twinrotor_rig::papers::taskin_fuzzy(),
    );
    let mut i = 0;
    c.bench_function("fuzzy/controller_step", |b| {
        b.iter(|| {
            i = (i + 1) % points.len();
            let [a, b, d] = points[i];
            let reference = Reference {
                angle: [1.0, 1.0],
                rate: [0.0, 0.0],
            };
            let measurement = Measurement {
                angle: [1.0 + 0.02 * a, 1.0 - 0.02 * b],
                rate: [0.5 * b, 0.5 * d],
            };
            black_box(controller.step(black_box(&reference), black_box(&measurement)))
        })
    });
}

criterion_group!(benches, fis_evaluate, controller_step);
criterion_main!(benches);
