//! Properties of Taskin's system: closed-form values, symmetry, monotonicity, no-fire faces,
//! input handling, rejected systems.

extern crate std;

use std::vec::Vec;

use super::reference::{Rng, ref_levels, test_points, to_f64};
use crate::fuzzy::*;

#[test]
fn corner_values_are_closed_form() {
    // All +1: only PPP fires, fully; NB restricted to [−1, 1] is the right triangle from
    // (−1, 1) to (−0.5, 0), centroid −1 + 0.5/3 = −5/6.
    let u = TASKIN_FIS.evaluate([1.0, 1.0, 1.0]);
    assert!((u + 5.0 / 6.0).abs() < 1e-6, "{u}");
    let u = TASKIN_FIS.evaluate([-1.0, -1.0, -1.0]);
    assert!((u - 5.0 / 6.0).abs() < 1e-6, "{u}");
    // Only ZZZ fires: the symmetric Z term.
    assert!(TASKIN_FIS.evaluate([0.0, 0.0, 0.0]).abs() < 1e-7);
    // (0.5, 1, 1): only PPP fires, at 0.5: NB clipped at 0.5 on [−1, −0.5] is a rectangle
    // [−1, −0.75] × 0.5 plus a triangle on [−0.75, −0.5]: area 3/16, moment −29/192,
    // centroid −29/36.
    let u = TASKIN_FIS.evaluate([0.5, 1.0, 1.0]);
    assert!((u + 29.0 / 36.0).abs() < 1e-6, "{u}");
}

#[test]
fn odd_symmetry() {
    for x in test_points(5000, 11) {
        let u = TASKIN_FIS.evaluate(x);
        let v = TASKIN_FIS.evaluate(x.map(|c| -c));
        assert!((u + v).abs() <= 1e-6, "{x:?}: u = {u}, u(−x) = {v}");
    }
}

/// No rule fires exactly on these parts of the faces (Table 2 lacks the combinations); the
/// result is the no-fire value 0. Just inside the cube rules fire again.
#[test]
fn no_fire_faces_give_zero() {
    let mut rng = Rng(3);
    for _ in 0..500 {
        let neg = rng.uniform(-1.0, 0.0) as f32;
        let pos = rng.uniform(0.0, 1.0) as f32;
        let any_le0 = rng.uniform(-1.0, 0.0) as f32;
        let faces = [
            [1.0, neg, any_le0], // λ = 1, ė ≤ 0, e ≤ 0
            [neg, 1.0, pos],     // ė = 1, λ ≤ 0, e ≥ 0
            [neg, pos, 1.0],     // e = 1, λ ≤ 0, ė ≥ 0
        ];
        for face in faces {
            for x in [face, face.map(|c| -c)] {
                assert_eq!(TASKIN_FIS.clip_levels(x), [0.0; 5], "{x:?}");
                assert_eq!(TASKIN_FIS.evaluate(x), 0.0, "{x:?}");
                let inside = x.map(|c| c * 0.999);
                assert!(TASKIN_FIS.clip_levels(inside).iter().any(|&l| l > 0.0));
            }
        }
    }
    // Off those regions every point of the cube fires a rule (the dense reference agrees).
    for x in test_points(2000, 5) {
        let fires = ref_levels(to_f64(x)).iter().any(|&l| l > 0.0);
        assert_eq!(
            fires,
            TASKIN_FIS.clip_levels(x).iter().any(|&l| l > 0.0),
            "{x:?}"
        );
    }
}

#[test]
fn inputs_are_clamped_and_nan_is_zero() {
    let mut rng = Rng(9);
    for _ in 0..200 {
        let [a, b, c] = rng.point();
        let u = TASKIN_FIS.evaluate([a, b, c]);
        assert_eq!(
            TASKIN_FIS.evaluate([f32::NAN, b, c]),
            TASKIN_FIS.evaluate([0.0, b, c])
        );
        assert_eq!(
            TASKIN_FIS.evaluate([a, f32::NAN, c]),
            TASKIN_FIS.evaluate([a, 0.0, c])
        );
        assert_eq!(
            TASKIN_FIS.evaluate([a, b, 7.0]),
            TASKIN_FIS.evaluate([a, b, 1.0])
        );
        assert_eq!(
            TASKIN_FIS.evaluate([f32::NEG_INFINITY, b, c]),
            TASKIN_FIS.evaluate([-1.0, b, c])
        );
        assert!((-1.0..=1.0).contains(&u));
    }
    let levels = [f32::NAN, -3.0, f32::INFINITY, 0.5, 2.0];
    assert!(TASKIN_FIS.defuzzify(&levels).is_finite());
}

#[test]
fn rejects_invalid_systems() {
    let input = [TASKIN_INPUT];
    let rules = [Rule::new([0], 0)];
    let out = |terms: [Tri; 3]| OutputVar {
        universe: Universe::NORMALISED,
        terms,
    };
    let ok = [
        Tri::new(-1.5, -1.0, 0.0),
        Tri::new(-0.5, 0.0, 0.5),
        Tri::new(0.0, 1.0, 1.5),
    ];
    assert!(Fis::new(input, out(ok), rules).is_ok());
    // Three terms overlap on (−0.5, 0) ∩ (0, …): move the third one left.
    let mut triple = ok;
    triple[2] = Tri::new(-0.2, 1.0, 1.5);
    assert_eq!(
        Fis::new(input, out(triple), rules),
        Err(FisError::TripleOverlap { terms: [0, 1, 2] })
    );
    // …but an overlap outside the universe is fine.
    let outside = OutputVar {
        universe: Universe::new(0.1, 1.0),
        terms: triple,
    };
    assert!(Fis::new(input, outside, rules).is_ok());
    let mut flat = ok;
    flat[1] = Tri::new(0.0, 0.0, 0.5);
    assert_eq!(
        Fis::new(input, out(flat), rules),
        Err(FisError::InvalidOutputTerm { term: 1 })
    );
    let mut nan_input = input;
    nan_input[0].terms[2] = Tri::new(0.0, f32::NAN, 2.0);
    assert_eq!(
        Fis::new(nan_input, out(ok), rules),
        Err(FisError::InvalidInputTerm { input: 0, term: 2 })
    );
    assert_eq!(
        Fis::new(input, out(ok), [Rule::new([0], 0), Rule::new([3], 0)]),
        Err(FisError::RuleOutOfRange { rule: 1 })
    );
    assert_eq!(
        Fis::new(input, out(ok), [Rule::new([0], 3)]),
        Err(FisError::RuleOutOfRange { rule: 0 })
    );
    let backwards = OutputVar {
        universe: Universe::new(1.0, -1.0),
        terms: ok,
    };
    assert_eq!(
        Fis::new(input, backwards, rules),
        Err(FisError::InvalidUniverse)
    );
}

/// Along `λ_N` with `ė_N, e_N` fixed, Table 2 pushes from P outputs (λ negative) to N
/// outputs (λ positive), so `u_N` falls. It does so wherever `|ė_N| ≤ ½` or `|e_N| ≤ ½`
/// (checked here up to `|ė_N|, |e_N| ≤ 0.9`).
#[test]
fn non_increasing_in_lambda_on_the_cross() {
    let steps = 1000;
    let grid: Vec<f32> = (0..=36).map(|i| -0.9 + 0.05 * i as f32).collect();
    for &e_dot in &grid {
        for &e in &grid {
            if e_dot.abs() > 0.5 && e.abs() > 0.5 {
                continue;
            }
            let mut previous = TASKIN_FIS.evaluate([-1.0, e_dot, e]);
            for k in 1..=steps {
                let lambda = -1.0 + 2.0 * k as f32 / steps as f32;
                let u = TASKIN_FIS.evaluate([lambda, e_dot, e]);
                assert!(
                    u <= previous + 1e-6,
                    "λ_N = {lambda}, ė_N = {e_dot}, e_N = {e}"
                );
                previous = u;
            }
        }
    }
}

/// …and not where `ė_N`, `e_N` are both large with opposite signs (Fig. 4(a)'s regions where
/// Table 2 asks for Z): at `ė_N = −0.8, e_N = 0.8` the P level stays 0.2 (limited by
/// `μ_Z(e_N)`) while the Z level falls from 0.8 (λ_N = −0.8) to 0.5 (λ_N = −0.5), so the
/// centroid moves towards P. (Thin bands along the faces `|ė_N| = 1`, `|e_N| = 1` behave alike.)
#[test]
fn not_monotone_where_rate_and_error_oppose() {
    let close = |x: [f32; 3], levels: [f32; 5]| {
        let got = TASKIN_FIS.clip_levels(x);
        assert!(
            got.iter().zip(levels).all(|(g, l)| (g - l).abs() < 1e-6),
            "{got:?}"
        );
    };
    close([-0.8, -0.8, 0.8], [0.0, 0.0, 0.8, 0.2, 0.0]);
    close([-0.5, -0.8, 0.8], [0.0, 0.0, 0.5, 0.2, 0.0]);
    let (before, after) = (
        TASKIN_FIS.evaluate([-0.8, -0.8, 0.8]),
        TASKIN_FIS.evaluate([-0.5, -0.8, 0.8]),
    );
    assert!(after > before + 1e-3, "{before} → {after}");
    let mirrored = TASKIN_FIS.evaluate([0.5, 0.8, -0.8]);
    assert!((mirrored + after).abs() < 1e-6);
}

#[test]
fn two_evaluations_side_by_side_equal_two_single_ones_bit_for_bit() {
    let points = test_points(2000, 17);
    for (x, y) in points.iter().zip(points.iter().rev()) {
        let two = TASKIN_FIS.evaluate_two([*x, *y]);
        let single = [TASKIN_FIS.evaluate(*x), TASKIN_FIS.evaluate(*y)];
        assert_eq!(
            two.map(f32::to_bits),
            single.map(f32::to_bits),
            "{x:?} {y:?}"
        );
    }
}
