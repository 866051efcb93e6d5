//! Tests of the fuzzy engine, Taskin's system and the controller.
//!
//! The reference for the exact centroid is an independent, straightforward f64 implementation
//! (piecewise triangles with divisions, Table 2 typed in again as text, aggregation sampled on a
//! dense midpoint grid).

extern crate std;

use std::vec::Vec;

use super::*;
use crate::{Controller, Measurement, Reference};

// ---------------------------------------------------------------------------------------------
// Independent reference implementation (f64)

/// Small deterministic PRNG (xorshift64*), uniform in `[lo, hi)`.
struct Rng(u64);

impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        bits as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
    fn point(&mut self) -> [f32; 3] {
        core::array::from_fn(|_| self.uniform(-1.0, 1.0) as f32)
    }
}

fn tri(x: f64, (a, b, c): (f64, f64, f64)) -> f64 {
    if x <= a || x >= c {
        0.0
    } else if x <= b {
        (x - a) / (b - a)
    } else {
        (c - x) / (c - b)
    }
}

/// MODELS.md §A: inputs N, Z, P; output NB, N, Z, P, PB.
const REF_INPUT: [(f64, f64, f64); 3] = [(-2.0, -1.0, 0.0), (-1.0, 0.0, 1.0), (0.0, 1.0, 2.0)];
const REF_OUTPUT: [(f64, f64, f64); 5] = [
    (-1.5, -1.0, -0.5),
    (-1.0, -0.5, 0.0),
    (-0.5, 0.0, 0.5),
    (0.0, 0.5, 1.0),
    (0.5, 1.0, 1.5),
];

/// Table 2 of Taskin 2014 as printed: λ_N, ė_N, e_N → u_N.
const REF_TABLE_2: [&str; 13] = [
    "P P P NB", "P P Z N", "P P N Z", "P Z P N", "P N P Z", "Z P N Z", "Z Z Z Z", "Z N P Z",
    "N P N Z", "N Z N P", "N N P Z", "N N Z P", "N N N PB",
];

fn ref_input_index(label: &str) -> usize {
    ["N", "Z", "P"].iter().position(|l| *l == label).unwrap()
}
fn ref_output_index(label: &str) -> usize {
    ["NB", "N", "Z", "P", "PB"]
        .iter()
        .position(|l| *l == label)
        .unwrap()
}

/// Firing strength of each Table 2 rule, then the clip level of each output term.
fn ref_levels(x: [f64; 3]) -> [f64; 5] {
    let mut levels = [0.0f64; 5];
    for row in REF_TABLE_2 {
        let labels: Vec<&str> = row.split(' ').collect();
        let strength = (0..3)
            .map(|i| tri(x[i].clamp(-1.0, 1.0), REF_INPUT[ref_input_index(labels[i])]))
            .fold(1.0, f64::min);
        let k = ref_output_index(labels[3]);
        levels[k] = levels[k].max(strength);
    }
    levels
}

/// The memberships of `K` output terms sampled at the midpoints of a uniform grid.
struct DenseGrid<const K: usize> {
    u: Vec<f64>,
    /// `mu[k][i]` = membership of term `k` at `u[i]`.
    mu: [Vec<f64>; K],
    du: f64,
}

impl<const K: usize> DenseGrid<K> {
    const POINTS: usize = 200_000;

    fn new(lo: f64, hi: f64, terms: &[(f64, f64, f64); K]) -> Self {
        let du = (hi - lo) / Self::POINTS as f64;
        let u: Vec<f64> = (0..Self::POINTS)
            .map(|i| lo + (i as f64 + 0.5) * du)
            .collect();
        let mu = core::array::from_fn(|k| u.iter().map(|&x| tri(x, terms[k])).collect());
        Self { u, mu, du }
    }

    /// Midpoint-rule centroid of `max_k min(levels[k], μ_k)`; `None` for an empty set.
    /// `f` is scratch space for the sampled aggregated set.
    fn centroid(&self, levels: &[f64; K], f: &mut Vec<f64>) -> Option<f64> {
        f.clear();
        f.resize(self.u.len(), 0.0);
        for (mu, &level) in self.mu.iter().zip(levels) {
            if level > 0.0 {
                for (f, &m) in f.iter_mut().zip(mu) {
                    let clipped = if m < level { m } else { level };
                    *f = if clipped > *f { clipped } else { *f };
                }
            }
        }
        // Four partial sums per moment, so the loop is not one long chain of dependent adds.
        let (mut area, mut moment) = ([0.0f64; 4], [0.0f64; 4]);
        for (f, u) in f.chunks_exact(4).zip(self.u.chunks_exact(4)) {
            for lane in 0..4 {
                area[lane] += f[lane];
                moment[lane] += u[lane] * f[lane];
            }
        }
        let (area, moment): (f64, f64) = (area.iter().sum(), moment.iter().sum());
        (area * self.du > 1e-12).then(|| moment / area)
    }

    /// `centroid` for many level vectors, on two threads.
    fn centroids(&self, levels: &[[f64; K]]) -> Vec<Option<f64>> {
        let run = |levels: &[[f64; K]]| {
            let mut f = Vec::new();
            levels
                .iter()
                .map(|l| self.centroid(l, &mut f))
                .collect::<Vec<_>>()
        };
        let (first, second) = levels.split_at(levels.len() / 2);
        std::thread::scope(|scope| {
            let handle = scope.spawn(|| run(first));
            let mut rest = run(second);
            let mut out = handle.join().unwrap();
            out.append(&mut rest);
            out
        })
    }
}

/// Grid `{−1, −0.5, 0, 0.5, 1}³` (corners, edges, faces, centre) plus points just inside the
/// faces, plus `random` uniform points.
fn test_points(random: usize, seed: u64) -> Vec<[f32; 3]> {
    let grid = [-1.0f32, -0.5, 0.0, 0.5, 1.0];
    let mut points = Vec::new();
    for &a in &grid {
        for &b in &grid {
            for &c in &grid {
                points.push([a, b, c]);
            }
        }
    }
    let mut rng = Rng(seed);
    for _ in 0..200 {
        let mut p = rng.point();
        let axis = (rng.next_f64() * 3.0) as usize % 3;
        let side = if rng.next_f64() < 0.5 { -1.0 } else { 1.0 };
        p[axis] = side * (1.0 - 1e-3 * rng.next_f64() as f32);
        points.push(p);
    }
    points.extend((0..random).map(|_| rng.point()));
    points
}

fn to_f64(x: [f32; 3]) -> [f64; 3] {
    x.map(f64::from)
}

// ---------------------------------------------------------------------------------------------
// Exact centroid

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

// ---------------------------------------------------------------------------------------------
// Properties of Taskin's system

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

// ---------------------------------------------------------------------------------------------
// Controller

fn measurement(angle: [f32; 2], rate: [f32; 2]) -> Measurement {
    Measurement { angle, rate }
}

fn reference(angle: [f32; 2], rate: [f32; 2]) -> Reference {
    Reference { angle, rate }
}

#[test]
fn pushes_towards_the_reference() {
    let mut c = FuzzyController::taskin(1e-3);
    // Below the reference (e = y − r < 0), at rest: positive voltage on both axes.
    let u = c.step(
        &reference([0.5, 0.5], [0.0; 2]),
        &measurement([0.0; 2], [0.0; 2]),
    );
    assert!(u.u[0] > 0.0 && u.u[1] > 0.0, "{u:?}");
    // Above it: negative.
    let u = c.step(
        &reference([-0.2, -0.3], [0.0; 2]),
        &measurement([0.0; 2], [0.0; 2]),
    );
    assert!(u.u[0] < 0.0 && u.u[1] < 0.0, "{u:?}");
    // On the reference, at rest: nothing.
    let u = c.step(
        &reference([0.3, -0.7], [0.0; 2]),
        &measurement([0.3, -0.7], [0.0; 2]),
    );
    assert_eq!(u.u, [0.0, 0.0]);
}

#[test]
fn saturates_at_the_rig_limits() {
    let mut c = FuzzyController::taskin(1e-3);
    let u = c.step(
        &reference([1.0, 1.0], [0.0; 2]),
        &measurement([0.0; 2], [0.0; 2]),
    );
    assert_eq!(u.u, [24.0, 15.0]);
    let u = c.step(
        &reference([0.0; 2], [0.0; 2]),
        &measurement([1.0, 1.0], [3.0, 3.0]),
    );
    assert_eq!(u.u, [-24.0, -15.0]);
}

/// Eq. 4–7 with Table 3 typed in again: λ = ė + 2e, λ_N = λ/3, ė_N = ė/40, e_N = 0.9 e,
/// u = 4000 u_N. Small errors keep `u` inside the limits.
#[test]
fn scales_by_eq_4_to_7() {
    let mut c = FuzzyController::taskin(1e-3);
    let mut rng = Rng(21);
    let mut unsaturated = 0;
    for _ in 0..500 {
        let small = |rng: &mut Rng, s: f64| rng.uniform(-s, s) as f32;
        let (y, r) = (
            [small(&mut rng, 1e-3), small(&mut rng, 1e-3)],
            [small(&mut rng, 1e-3), 0.0],
        );
        let (y_dot, r_dot) = (
            [small(&mut rng, 0.01), 0.0],
            [small(&mut rng, 0.01), small(&mut rng, 0.01)],
        );
        let u = c.step(&reference(r, r_dot), &measurement(y, y_dot));
        for axis in 0..2 {
            let e = f64::from(y[axis]) - f64::from(r[axis]);
            let e_dot = f64::from(y_dot[axis]) - f64::from(r_dot[axis]);
            let inputs = [(e_dot + 2.0 * e) / 3.0, e_dot / 40.0, 0.9 * e].map(|x| x as f32);
            let limit = [24.0, 15.0][axis];
            let expected = (4000.0 * TASKIN_FIS.evaluate(inputs)).clamp(-limit, limit);
            assert!(
                (u.u[axis] - expected).abs() < 1e-2,
                "axis {axis}: {} vs {expected}",
                u.u[axis]
            );
            unsaturated += usize::from(expected.abs() < limit);
        }
    }
    assert!(
        unsaturated > 500,
        "the check must cover the unsaturated range"
    );
}

#[test]
fn error_rate_is_measured_minus_reference_rate() {
    let mut c = FuzzyController::taskin(1e-3);
    for v in [-2.0, -0.01, 0.003, 0.5, 30.0] {
        let a = c.step(
            &reference([0.1, -0.1], [v, -v]),
            &measurement([0.1, -0.1], [0.0; 2]),
        );
        let b = c.step(
            &reference([0.1, -0.1], [0.0; 2]),
            &measurement([0.1, -0.1], [-v, v]),
        );
        assert_eq!(a, b);
    }
    // Moving up faster than the reference, on it: push down.
    let u = c.step(
        &reference([0.0; 2], [0.0; 2]),
        &measurement([0.0; 2], [0.5, 0.5]),
    );
    assert!(u.u[0] < 0.0 && u.u[1] < 0.0);
}

#[test]
fn axes_are_independent() {
    let mut c = FuzzyController::taskin(1e-3);
    let mut rng = Rng(4);
    for _ in 0..200 {
        let mut p = || rng.uniform(-0.3, 0.3) as f32;
        let (y, r, yd) = (p(), p(), p());
        let a = c.step(
            &reference([r, p()], [0.0, p()]),
            &measurement([y, p()], [yd, p()]),
        );
        let b = c.step(
            &reference([r, p()], [0.0, p()]),
            &measurement([y, p()], [yd, p()]),
        );
        assert_eq!(a.u[0], b.u[0]);
    }
}

/// Every combination of NaN, ±∞ and ordinary values in every field: the command is finite and
/// inside the limits; a NaN angle acts as a zero error (documented reading).
#[test]
fn bad_measurements_give_bounded_commands() {
    let mut c = FuzzyController::taskin(1e-3);
    let values = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 0.25];
    for code in 0..values.len().pow(8) {
        let field = |i: u32| values[code / values.len().pow(i) % values.len()];
        let r = reference([field(0), field(1)], [field(2), field(3)]);
        let m = measurement([field(4), field(5)], [field(6), field(7)]);
        let u = c.step(&r, &m);
        assert!(
            u.u[0].abs() <= 24.0 && u.u[1].abs() <= 15.0,
            "{r:?} {m:?} → {u:?}"
        );
    }
    let with_nan = c.step(
        &reference([0.2; 2], [0.0; 2]),
        &measurement([f32::NAN; 2], [0.1; 2]),
    );
    let zero_error = c.step(
        &reference([0.2; 2], [0.0; 2]),
        &measurement([0.2; 2], [0.1; 2]),
    );
    assert_eq!(with_nan, zero_error);
}

#[test]
fn is_stateless() {
    let mut c = FuzzyController::taskin(2e-3);
    assert_eq!(c.period(), 2e-3);
    let (r, m) = (
        reference([0.1, 0.2], [0.0; 2]),
        measurement([0.0; 2], [0.05, 0.0]),
    );
    let first = c.step(&r, &m);
    for _ in 0..10 {
        c.step(
            &reference([1.0; 2], [0.0; 2]),
            &measurement([-1.0; 2], [2.0; 2]),
        );
    }
    assert_eq!(c.step(&r, &m), first);
    c.reset();
    assert_eq!(c.step(&r, &m), first);
}

/// Case 1 of Taskin 2014 (both references step to 1 rad) on the nonlinear TRMS model, 1 ms,
/// against Table 4's fuzzy column: time to 90 % 1.222 s (pitch) / 1.188 s (yaw), 5 % settling
/// 1.596 / 1.529 s (both within 3 %), no overshoot, steady-state error 0.373 % / 0.115 %
/// (within 20 %).
#[test]
fn closed_loop_reproduces_table_4_case_1() {
    use twinrotor_plant::{Plant, Trms, TrmsParams, step_zoh};
    let plant = Trms::new(TrmsParams::default());
    let dt = 1e-3;
    let mut c = FuzzyController::taskin(dt as f32);
    let mut x = [0.0f64; 4];
    let (mut rise, mut settle, mut peak) = ([None::<f64>; 2], [0.0f64; 2], [0.0f64; 2]);
    let steps = 20_000;
    for n in 0..steps {
        let t = n as f64 * dt;
        let y = plant.angles(&x);
        let rate = plant.rates(&x);
        for axis in 0..2 {
            if rise[axis].is_none() && y[axis] >= 0.9 {
                rise[axis] = Some(t);
            }
            if (y[axis] - 1.0).abs() > 0.05 {
                settle[axis] = t + dt;
            }
            peak[axis] = peak[axis].max(y[axis]);
        }
        let u = c.step(
            &reference([1.0; 2], [0.0; 2]),
            &measurement(y.map(|v| v as f32), rate.map(|v| v as f32)),
        );
        x = step_zoh(&plant, &x, &u.u.map(f64::from), &[0.0; 2], dt, 1);
    }
    let ss_error = plant.angles(&x).map(|y| 100.0 * (1.0 - y).abs());
    std::println!("rise {rise:?} settle {settle:?} peak {peak:?} ss error % {ss_error:?}");
    let near = |got: f64, paper: f64, rel: f64| (got - paper).abs() <= rel * paper;
    for (axis, (paper_rise, paper_settle)) in
        [(1.222, 1.596), (1.188, 1.529)].into_iter().enumerate()
    {
        assert!(
            near(rise[axis].unwrap(), paper_rise, 0.03),
            "axis {axis} rise {rise:?}"
        );
        assert!(
            near(settle[axis], paper_settle, 0.03),
            "axis {axis} settling {settle:?}"
        );
        // Table 4 prints no overshoot; this model gives ≈ 0.14 % on yaw (MODELS.md: Table 4 is
        // reproduced to about 1–2 %).
        assert!(peak[axis] <= 1.005, "axis {axis} overshoot {peak:?}");
    }
    assert!(
        near(ss_error[0], 0.373, 0.2) && near(ss_error[1], 0.115, 0.2),
        "{ss_error:?}"
    );
}
