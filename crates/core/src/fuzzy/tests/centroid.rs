//! The exact centroid against dense numeric integration.

extern crate std;

use std::vec::Vec;

use super::reference::{DenseGrid, REF_OUTPUT, Rng, ref_levels, test_points, to_f64};
use crate::fuzzy::*;

#[test]
fn taskin_exact_centroid_matches_dense_integration() {
    let points = test_points(2000, 0x5eed_f022);
    let dense = DenseGrid::new(-1.0, 1.0, &REF_OUTPUT);
    let levels: Vec<[f64; 5]> = points.iter().map(|&x| ref_levels(to_f64(x))).collect();
    let expected = dense.centroids(&levels);
    let mut worst = (0.0f64, [0.0f32; 3]);
    for (x, expected) in points.iter().zip(expected) {
        let exact = TASKIN_FIS.evaluate(*x);
        let expected = expected.unwrap_or(0.0); // no rule fired: u_N = 0
        let diff = (f64::from(exact) - expected).abs();
        if diff > worst.0 {
            worst = (diff, *x);
        }
        assert!(diff <= 1e-5, "{x:?}: exact {exact} vs dense {expected}");
    }
    std::println!(
        "Taskin: {} points, max |exact − dense| = {:.3e} at {:?}",
        points.len(),
        worst.0,
        worst.1
    );
}

/// The defuzzifier alone, on arbitrary clip levels (not only those Table 2 can produce), for
/// Taskin's output set and for two irregular sets: unequal slopes, gaps, peaks and feet outside
/// the universe, a narrow term inside a wide one.
#[test]
fn exact_centroid_of_arbitrary_triangles_matches_dense_integration() {
    fn check<const K: usize>(name: &str, universe: (f64, f64), terms: [(f64, f64, f64); K]) {
        let output = OutputVar {
            universe: Universe::new(universe.0 as f32, universe.1 as f32),
            terms: terms.map(|(a, b, c)| Tri::new(a as f32, b as f32, c as f32)),
        };
        let fis = Fis::<1, 1, K, 0>::new(
            [InputVar {
                universe: Universe::NORMALISED,
                terms: [Tri::new(-1.0, 0.0, 1.0)],
            }],
            output,
            [],
        )
        .unwrap();
        let terms64 = output
            .terms
            .map(|t| (f64::from(t.a), f64::from(t.b), f64::from(t.c)));
        let dense = DenseGrid::new(
            f64::from(output.universe.lo),
            f64::from(output.universe.hi),
            &terms64,
        );
        let mut rng = Rng(0xdefu64 + K as u64);
        let levels: Vec<[f32; K]> = (0..400)
            .map(|n| {
                core::array::from_fn(|k| match (n + k) % 4 {
                    0 => 0.0,               // term off
                    1 if n % 7 == 0 => 1.0, // fully on
                    _ => rng.next_f64() as f32,
                })
            })
            .collect();
        let levels64: Vec<[f64; K]> = levels.iter().map(|l| l.map(f64::from)).collect();
        let expected = dense.centroids(&levels64);
        let mut worst = 0.0f64;
        for (l, expected) in levels.iter().zip(expected) {
            let exact = fis.defuzzify(l);
            let expected = expected.unwrap_or(f64::from(output.universe.midpoint()));
            let diff = (f64::from(exact) - expected).abs();
            worst = worst.max(diff);
            assert!(
                diff <= 1e-5,
                "{name} {l:?}: exact {exact} vs dense {expected}"
            );
        }
        std::println!("{name}: max |exact − dense| = {worst:.3e}");
    }
    check("taskin output", (-1.0, 1.0), REF_OUTPUT);
    check(
        "irregular",
        (-1.5, 1.5),
        [
            (-2.0, -1.7, -0.6),
            (-0.9, -0.2, 0.1),
            (0.3, 0.35, 0.9),
            (0.5, 1.45, 1.49),
            (1.46, 1.7, 2.5),
        ],
    );
    check(
        "nested",
        (-0.9, 1.0),
        [(-1.0, 0.0, 1.0), (-0.2, 0.1, 0.3), (0.5, 0.8, 1.2)],
    );
}

#[test]
fn clip_levels_match_reference_inference() {
    for x in test_points(2000, 7) {
        let levels = TASKIN_FIS.clip_levels(x);
        let reference = ref_levels(to_f64(x));
        for (l, r) in levels.iter().zip(reference) {
            assert!(
                (f64::from(*l) - r).abs() <= 1e-6,
                "{x:?}: {levels:?} vs {reference:?}"
            );
        }
    }
}

#[test]
fn taskin_has_nine_centroid_pieces() {
    // 5 single terms and 4 overlapping neighbour pairs, each one polynomial piece: the fixed
    // per-call cost of the defuzzifier.
    assert_eq!(TASKIN_FIS.piece_count(), 9);
}
