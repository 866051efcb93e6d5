//! The fixed-point engine against the `f32` engine: the 21³ grid and 10,000 random points
//! (every error within the derived bound; max and RMS), and fuzz (no panic, outputs in range).

extern crate std;

use super::reference::Rng;
use crate::fuzzy::*;
use crate::{Command, Controller, Quantity};

/// `(max error, RMS error, largest informative bound)` of the fixed-point system over `points`,
/// asserting that every error is within the bound the system derives for that evaluation. A
/// bound equal to the universe width (the computed area too small to say more) is left out of
/// the largest bound.
fn errors(points: impl Iterator<Item = [f32; 3]>) -> (f64, f64, f64) {
    let (mut max_error, mut sum_sq, mut max_bound, mut n) = (0.0f64, 0.0f64, 0.0f64, 0usize);
    for x in points {
        let exact = f64::from(TASKIN_FIS.evaluate(x));
        let (fixed, bound) = TASKIN_FIS_FIXED.evaluate_with_bound(x);
        let error = (f64::from(fixed) - exact).abs();
        assert!(
            error <= f64::from(bound),
            "{x:?}: fixed {fixed}, f32 {exact}, error {error:e} > bound {bound:e}"
        );
        max_error = max_error.max(error);
        if bound < 2.0 {
            max_bound = max_bound.max(f64::from(bound));
        }
        sum_sq += error * error;
        n += 1;
    }
    (max_error, (sum_sq / n as f64).sqrt(), max_bound)
}

fn grid() -> impl Iterator<Item = [f32; 3]> {
    let level = |i: usize| (i as f64 / 10.0 - 1.0) as f32;
    (0..21 * 21 * 21).map(move |n| [level(n / 441), level(n / 21 % 21), level(n % 21)])
}

/// The 21³ grid of normalised inputs: every point within its bound (each fired clip level is a
/// multiple of 0.1, so no aggregated set is tiny and the bound stays informative).
#[test]
fn grid_within_the_derived_bound() {
    let (max, rms, bound) = errors(grid());
    std::println!("grid 21³: max {max:e}, RMS {rms:e}, largest bound {bound:e}");
    // The derived (worst-case) bound where anything fires on this grid is 2.8e-2, at the
    // points with the smallest fired level (0.1); the errors are far below it.
    assert!(bound < 3e-2, "bound {bound:e}");
    assert!(max < 2e-4 && rms < 5e-5, "max {max:e}, RMS {rms:e}");
}

/// 10,000 uniform random points of `[−1, 1]³` (fixed seed): every error within its bound.
#[test]
fn random_points_within_the_derived_bound() {
    let mut rng = Rng(0x5eed_f1ed);
    let (max, rms, bound) = errors((0..10_000).map(|_| rng.point()));
    std::println!("random 10,000: max {max:e}, RMS {rms:e}, largest bound {bound:e}");
    // Larger than on the grid: a few points lie where every fired level is small and the
    // exact centroid is steep (each is within its own, larger, bound).
    assert!(max < 2e-3 && rms < 5e-5, "max {max:e}, RMS {rms:e}");
}

/// The corners of Table 2 are the exact analytic centroids (−5/6 for "P, P, P → NB").
#[test]
fn corners_are_the_analytic_centroids() {
    let (u, bound) = TASKIN_FIS_FIXED.evaluate_with_bound([1.0, 1.0, 1.0]);
    assert!(
        (f64::from(u) + 5.0 / 6.0).abs() <= f64::from(bound),
        "{u} ± {bound}"
    );
    assert!((f64::from(u) + 5.0 / 6.0).abs() < 1e-4, "{u}");
    let (u, _) = TASKIN_FIS_FIXED.evaluate_with_bound([-1.0, -1.0, -1.0]);
    assert!((f64::from(u) - 5.0 / 6.0).abs() < 1e-4, "{u}");
    // Nothing fires: the midpoint, exactly.
    assert_eq!(TASKIN_FIS_FIXED.evaluate([0.0, 0.0, 1.0]), 0.0);
}

/// Taskin's rule base is odd-symmetric and the rounding is symmetric: so is the fixed output.
#[test]
fn odd_symmetric() {
    for x in grid() {
        let minus = x.map(|v| -v);
        assert_eq!(
            TASKIN_FIS_FIXED.evaluate(x),
            -TASKIN_FIS_FIXED.evaluate(minus),
            "{x:?}"
        );
    }
}

proptest::proptest! {
    #![proptest_config(crate::test_support::fuzz_config())]
    /// Fuzz: any inputs (NaN, ±∞, huge, subnormal, arbitrary bits): no panic, the output inside
    /// the universe, and the same as for the inputs clamped into it.
    #[test]
    fn fuzz_evaluate(x in proptest::array::uniform3(crate::test_support::any_input())) {
        let u = TASKIN_FIS_FIXED.evaluate(x);
        proptest::prop_assert!((-1.0..=1.0).contains(&u), "{x:?} -> {u}");
        let clamped = x.map(|v| if v.is_nan() { 0.0 } else { v.clamp(-1.0, 1.0) });
        proptest::prop_assert_eq!(u, TASKIN_FIS_FIXED.evaluate(clamped));
    }

    /// Fuzz the controller on the fixed-point system: any inputs, never a panic, the command
    /// finite and within the limits, the same rejections as the `f32` controller (one input
    /// check), and a rejected measurement holds the command of the last accepted step.
    #[test]
    fn fuzz_fixed_controller(
        inputs in proptest::collection::vec(crate::test_support::any_inputs(), 1..12),
    ) {
        let mut c = FuzzyController::new(1e-3, crate::fuzzy::TaskinFixed, crate::test_papers::TASKIN_FUZZY);
        let mut float = FuzzyController::new(1e-3, crate::fuzzy::Taskin, crate::test_papers::TASKIN_FUZZY);
        let limits = c.config().axes.map(|a| a.limits);
        let mut last = Command { u: [0.0; 2] };
        for (r, m) in &inputs {
            let u = c.step(r, m);
            float.step(r, m);
            for (v, [lo, hi]) in u.u.iter().zip(limits) {
                proptest::prop_assert!(v.is_finite() && lo <= *v && *v <= hi, "{:?}", u);
            }
            proptest::prop_assert!(crate::test_support::same_rejection(
                c.rejection(),
                float.rejection()
            ));
            if c
                .rejection()
                .is_some_and(|r| matches!(r.quantity, Quantity::Angle | Quantity::Rate))
            {
                proptest::prop_assert_eq!(u, last);
            }
            last = u;
        }
    }
}

/// Fixed and `f32` controllers agree on the same inputs to the command resolution the fixed
/// centroid allows (SF₄ = 4000 V per unit of u_N; the grid bound above).
#[test]
fn fixed_controller_follows_the_f32_one() {
    let mut rng = Rng(7);
    let mut fixed = FuzzyController::new(
        1e-3,
        crate::fuzzy::TaskinFixed,
        crate::test_papers::TASKIN_FUZZY,
    );
    let mut float =
        FuzzyController::new(1e-3, crate::fuzzy::Taskin, crate::test_papers::TASKIN_FUZZY);
    for _ in 0..2000 {
        let r = crate::Reference {
            angle: [rng.uniform(-0.5, 0.5) as f32, rng.uniform(-1.0, 1.0) as f32],
            rate: [0.0; 2],
        };
        let m = crate::Measurement {
            angle: [rng.uniform(-0.5, 0.5) as f32, rng.uniform(-1.0, 1.0) as f32],
            rate: [rng.uniform(-5.0, 5.0) as f32, rng.uniform(-5.0, 5.0) as f32],
        };
        fixed.reset();
        float.reset();
        let (a, b) = (fixed.step(&r, &m), float.step(&r, &m));
        for (x, y) in a.u.iter().zip(b.u) {
            assert!(
                (x - y).abs() <= 4000.0 * 1.5e-3,
                "{r:?} {m:?}: {a:?} vs {b:?}"
            );
        }
    }
}

/// Taskin case 1 (both references step to 1 rad, nonlinear TRMS model, 1 ms, 20 s): time to
/// 90 %, 5 % settling time, peak and final error, of `c`.
fn case_1(mut c: impl Controller) -> [[f64; 4]; 2] {
    use twinrotor_plant::{Plant, Trms, step_zoh};
    let plant = Trms::new(crate::test_papers::taskin_plant());
    let dt = 1e-3;
    let mut x = [0.0f64; 4];
    let (mut rise, mut settle, mut peak) = ([f64::NAN; 2], [0.0f64; 2], [0.0f64; 2]);
    for n in 0..20_000 {
        let t = n as f64 * dt;
        let y = plant.angles(&x);
        let rate = plant.rates(&x);
        for axis in 0..2 {
            if rise[axis].is_nan() && y[axis] >= 0.9 {
                rise[axis] = t;
            }
            if (y[axis] - 1.0).abs() > 0.05 {
                settle[axis] = t + dt;
            }
            peak[axis] = peak[axis].max(y[axis]);
        }
        let u = c.step(
            &crate::Reference {
                angle: [1.0; 2],
                rate: [0.0; 2],
            },
            &crate::Measurement {
                angle: y.map(|v| v as f32),
                rate: rate.map(|v| v as f32),
            },
        );
        x = step_zoh(&plant, &x, &u.u.map(f64::from), &[0.0; 2], dt, 1);
    }
    let error = plant.angles(&x).map(|y| (1.0 - y).abs());
    [0, 1].map(|a| [rise[a], settle[a], peak[a], error[a]])
}

/// Closed loop, fixed vs `f32`: time to 90 %, settling time and peak each within 1 % of the
/// `f32` controller's (measured: the times equal to the millisecond, the peaks within 0.003 %).
/// The final error (≈ 0.1–0.4 % of the step) is set by where the fuzzy output balances the
/// plant, so it moves with the input resolution: it must agree to one step of `e_N` (2⁻¹⁴ in
/// I2F14, `2⁻¹⁴ / SF₃` rad), about 2 % of it here.
#[test]
fn closed_loop_case_1_fixed_matches_f32() {
    let float = case_1(FuzzyController::new(
        1e-3,
        crate::fuzzy::Taskin,
        crate::test_papers::TASKIN_FUZZY,
    ));
    let fixed = case_1(FuzzyController::new(
        1e-3,
        crate::fuzzy::TaskinFixed,
        crate::test_papers::TASKIN_FUZZY,
    ));
    std::println!("f32   [rise, settle, peak, final error] {float:?}");
    std::println!("fixed [rise, settle, peak, final error] {fixed:?}");
    for (f, q) in float.iter().zip(&fixed) {
        for (metric, (a, b)) in f.iter().zip(q).take(3).enumerate() {
            assert!(
                (a - b).abs() <= 0.01 * a.abs(),
                "metric {metric}: f32 {a}, fixed {b}"
            );
        }
        let input_step =
            1.0 / 16384.0 / f64::from(crate::test_papers::TASKIN_FUZZY.axes[0].sf_error);
        assert!(
            (f[3] - q[3]).abs() <= input_step,
            "final error: f32 {}, fixed {}",
            f[3],
            q[3]
        );
    }
}

/// A system of one's own on universes that are not `[−1, 1]` (input `[0, 10]`, output
/// `[−5, 15]`, uneven terms, a peak beyond the universe): random points within the bound of
/// the `f32` engine's output.
#[test]
fn other_universes_within_the_derived_bound() {
    let input = InputVar {
        universe: Universe::new(0.0, 10.0),
        terms: [
            Tri::new(-4.0, 0.0, 6.0),
            Tri::new(1.0, 5.0, 8.0),
            Tri::new(4.0, 11.0, 12.0),
        ],
    };
    let output = OutputVar {
        universe: Universe::new(-5.0, 15.0),
        terms: [
            Tri::new(-9.0, -5.0, 3.0),
            Tri::new(0.0, 5.0, 9.0),
            Tri::new(6.0, 12.0, 18.0),
        ],
    };
    let rules = [
        Rule::new([0, 0], 0),
        Rule::new([1, 1], 1),
        Rule::new([2, 2], 2),
        Rule::new([0, 2], 1),
        Rule::new([2, 0], 1),
        Rule::new([1, 2], 2),
    ];
    let fis = Fis::new([input; 2], output, rules).unwrap();
    let fixed = FixedFis::new(&fis).unwrap();
    let mut rng = Rng(11);
    let mut max = 0.0f64;
    for _ in 0..10_000 {
        let x = [
            rng.uniform(-1.0, 11.0) as f32,
            rng.uniform(-1.0, 11.0) as f32,
        ];
        let (u, bound) = fixed.evaluate_with_bound(x);
        let exact = fis.evaluate(x);
        let error = f64::from((u - exact).abs());
        assert!(
            error <= f64::from(bound),
            "{x:?}: {u} vs {exact}, bound {bound}"
        );
        assert!((-5.0..=15.0).contains(&u));
        max = max.max(error);
    }
    std::println!("other universes: max error {max:e}");
    // Output units (the universe is 20 wide): measured 1.7e-3, i.e. 8.5e-5 of the width, as
    // for Taskin's system on the grid.
    assert!(max < 4e-3, "max {max}");
}

/// A term too steep for the I4F12 slope (narrower than a sixteenth of its universe) has no
/// fixed-point form: an error, not a wrapped table.
#[test]
fn too_steep_a_term_is_rejected() {
    let input = InputVar {
        universe: Universe::NORMALISED,
        terms: [Tri::new(-1.0, 0.0, 0.1), Tri::new(0.0, 0.5, 1.0)],
    };
    let output = OutputVar {
        universe: Universe::NORMALISED,
        terms: [Tri::new(-2.0, -1.0, 0.0), Tri::new(0.0, 1.0, 2.0)],
    };
    let fis = Fis::new([input], output, [Rule::new([0], 0), Rule::new([1], 1)]).unwrap();
    assert_eq!(FixedFis::new(&fis), Err(FixedRangeError::SlopeOutOfRange));
}
