//! The controller: signs, scaling, saturation, bad input, and the closed loop of Table 4.

extern crate std;

use super::reference::Rng;
use crate::fuzzy::*;
use crate::{Controller, Measurement, Quantity, Reference};

fn measurement(angle: [f32; 2], rate: [f32; 2]) -> Measurement {
    Measurement { angle, rate }
}

fn reference(angle: [f32; 2], rate: [f32; 2]) -> Reference {
    Reference { angle, rate }
}

/// `c` reset, for a step unrelated to the previous one (the jump check forgets its angles).
fn fresh(c: &mut FuzzyController) -> &mut FuzzyController {
    c.reset();
    c
}

#[test]
fn pushes_towards_the_reference() {
    let mut c = FuzzyController::new(1e-3, crate::fuzzy::Taskin, crate::test_papers::TASKIN_FUZZY);
    // Below the reference (e = y − r < 0), at rest: positive voltage on both axes.
    let u = fresh(&mut c).step(
        &reference([0.5, 0.5], [0.0; 2]),
        &measurement([0.0; 2], [0.0; 2]),
    );
    assert!(u.u[0] > 0.0 && u.u[1] > 0.0, "{u:?}");
    // Above it: negative.
    let u = fresh(&mut c).step(
        &reference([-0.2, -0.3], [0.0; 2]),
        &measurement([0.0; 2], [0.0; 2]),
    );
    assert!(u.u[0] < 0.0 && u.u[1] < 0.0, "{u:?}");
    // On the reference, at rest: nothing.
    let u = fresh(&mut c).step(
        &reference([0.3, -0.7], [0.0; 2]),
        &measurement([0.3, -0.7], [0.0; 2]),
    );
    assert_eq!(u.u, [0.0, 0.0]);
}

#[test]
fn saturates_at_the_rig_limits() {
    let mut c = FuzzyController::new(1e-3, crate::fuzzy::Taskin, crate::test_papers::TASKIN_FUZZY);
    let u = fresh(&mut c).step(
        &reference([1.0, 1.0], [0.0; 2]),
        &measurement([0.0; 2], [0.0; 2]),
    );
    assert_eq!(u.u, [24.0, 15.0]);
    let u = fresh(&mut c).step(
        &reference([0.0; 2], [0.0; 2]),
        &measurement([1.0, 1.0], [3.0, 3.0]),
    );
    assert_eq!(u.u, [-24.0, -15.0]);
}

/// Eq. 4–7 with Table 3 typed in again: λ = ė + 2e, λ_N = λ/3, ė_N = ė/40, e_N = 0.9 e,
/// u = 4000 u_N. Small errors keep `u` inside the limits.
#[test]
fn scales_by_eq_4_to_7() {
    let mut c = FuzzyController::new(1e-3, crate::fuzzy::Taskin, crate::test_papers::TASKIN_FUZZY);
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
    let mut c = FuzzyController::new(1e-3, crate::fuzzy::Taskin, crate::test_papers::TASKIN_FUZZY);
    for v in [-2.0, -0.01, 0.003, 0.5, 30.0] {
        let a = fresh(&mut c).step(
            &reference([0.1, -0.1], [v, -v]),
            &measurement([0.1, -0.1], [0.0; 2]),
        );
        let b = fresh(&mut c).step(
            &reference([0.1, -0.1], [0.0; 2]),
            &measurement([0.1, -0.1], [-v, v]),
        );
        assert_eq!(a, b);
    }
    // Moving up faster than the reference, on it: push down.
    let u = fresh(&mut c).step(
        &reference([0.0; 2], [0.0; 2]),
        &measurement([0.0; 2], [0.5, 0.5]),
    );
    assert!(u.u[0] < 0.0 && u.u[1] < 0.0);
}

#[test]
fn axes_are_independent() {
    let mut c = FuzzyController::new(1e-3, crate::fuzzy::Taskin, crate::test_papers::TASKIN_FUZZY);
    let mut rng = Rng(4);
    for _ in 0..200 {
        let mut p = || rng.uniform(-0.3, 0.3) as f32;
        let (y, r, yd) = (p(), p(), p());
        let a = fresh(&mut c).step(
            &reference([r, p()], [0.0, p()]),
            &measurement([y, p()], [yd, p()]),
        );
        let b = fresh(&mut c).step(
            &reference([r, p()], [0.0, p()]),
            &measurement([y, p()], [yd, p()]),
        );
        assert_eq!(a.u[0], b.u[0]);
    }
}

/// Every combination of NaN, ±∞ and ordinary values in every field: the command is finite and
/// inside the limits; a rejected step holds the last good command; below the check, a NaN
/// error acts as a zero error (documented reading of `axis_command`).
#[test]
fn bad_measurements_give_bounded_commands() {
    let mut c = FuzzyController::new(1e-3, crate::fuzzy::Taskin, crate::test_papers::TASKIN_FUZZY);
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
    let good = fresh(&mut c).step(
        &reference([0.2; 2], [0.0; 2]),
        &measurement([0.1; 2], [0.1; 2]),
    );
    assert_eq!(c.rejection(), None);
    let with_nan = c.step(
        &reference([0.2; 2], [0.0; 2]),
        &measurement([f32::NAN; 2], [0.1; 2]),
    );
    assert_eq!(with_nan, good);
    assert_eq!(c.rejection().map(|r| r.quantity), Some(Quantity::Angle));
    let axis = &c.config().axes[0];
    assert_eq!(
        c.axis_command(axis, f32::NAN, 0.1),
        c.axis_command(axis, 0.0, 0.1)
    );
    assert_ne!(
        c.axis_command(axis, 0.0, 0.1),
        c.axis_command(axis, 0.1, 0.1)
    );
}

#[test]
fn is_stateless() {
    let mut c = FuzzyController::new(2e-3, crate::fuzzy::Taskin, crate::test_papers::TASKIN_FUZZY);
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
    use twinrotor_plant::{Plant, Trms, step_zoh};
    let plant = Trms::new(crate::test_papers::taskin_plant());
    let dt = 1e-3;
    let mut c = FuzzyController::new(
        dt as f32,
        crate::fuzzy::Taskin,
        crate::test_papers::TASKIN_FUZZY,
    );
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
        // Table 4 prints no overshoot; this model gives ≈ 0.14 % on yaw
        // (docs/taskin-trms.md §Deviations: Table 4 is
        // reproduced to about 1–2 %).
        assert!(peak[axis] <= 1.005, "axis {axis} overshoot {peak:?}");
    }
    assert!(
        near(ss_error[0], 0.373, 0.2) && near(ss_error[1], 0.115, 0.2),
        "{ss_error:?}"
    );
}

fn any_axis() -> impl proptest::strategy::Strategy<Value = AxisConfig> {
    use proptest::prelude::*;
    (
        prop::array::uniform4(-100.0f32..100.0),
        -1e4f32..1e4,
        0.0f32..50.0,
        -10.0f32..10.0,
    )
        .prop_map(
            |([sf_lambda, sf_rate, sf_error, alpha], sf_output, limit, offset)| AxisConfig {
                sf_lambda,
                sf_rate,
                sf_error,
                sf_output,
                alpha,
                limits: [offset - limit, offset + limit],
            },
        )
}

proptest::proptest! {
    #![proptest_config(crate::test_support::fuzz_config())]
    /// Fuzz: any finite scaling, any inputs (non-finite and huge included): never a panic, the
    /// command always finite and within the limits, a rejected step holds the last command.
    #[test]
    fn fuzz_step(
        axes in proptest::array::uniform2(any_axis()),
        plausibility in crate::test_support::any_plausibility(),
        inputs in proptest::collection::vec(crate::test_support::any_inputs(), 1..12),
    ) {
        let config = FuzzyConfig { axes, plausibility };
        let mut c = FuzzyController::new(1e-3, Taskin, config);
        // Before any accepted step the held command is 0 saturated into the limits.
        let mut last = crate::Command {
            u: axes.map(|a| 0.0f32.clamp(a.limits[0], a.limits[1])),
        };
        let mut held = crate::test_support::NO_REFERENCE;
        for (r, m) in &inputs {
            let mut twin = c;
            let u = c.step(r, m);
            for (v, axis) in u.u.iter().zip(&axes) {
                let [lo, hi] = axis.limits;
                proptest::prop_assert!(v.is_finite() && lo <= *v && *v <= hi, "{:?}", u);
            }
            let checked = plausibility.check(r, m);
            proptest::prop_assert!(crate::test_support::explains_rejection(c.rejection(), checked));
            proptest::prop_assert!(crate::test_support::follows_the_rule(
                &mut twin,
                u,
                last,
                c.rejection(),
                (&plausibility, crate::Inputs::ALL),
                (r, m),
                &mut held,
            ));
            last = u;
        }
    }
}
