//! Helpers shared by the host tests of several controllers.

extern crate std;

use nalgebra::Complex;
use std::vec;

/// Each eigenvalue of `a` has a distinct partner in `b` within `tol`.
pub fn same_spectrum(a: &[Complex<f64>], b: &[Complex<f64>], tol: f64) -> bool {
    let mut used = vec![false; b.len()];
    a.len() == b.len()
        && a.iter().all(|x| {
            let best = b
                .iter()
                .enumerate()
                .filter(|(i, _)| !used[*i])
                .min_by(|(_, p), (_, q)| (*p - x).norm().total_cmp(&(*q - x).norm()));
            match best {
                Some((i, p)) if (p - x).norm() < tol => {
                    used[i] = true;
                    true
                }
                _ => false,
            }
        })
}

/// Cases per fuzz property: `TWINROTOR_FUZZ_CASES` if set (e.g. `1000000` for a long run),
/// else 10 000 (the default `cargo test` run, and CI). The one knob for every fuzz property of
/// this crate; see `docs/testing.md`.
pub fn fuzz_cases() -> u32 {
    std::env::var("TWINROTOR_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000)
}

/// The proptest configuration of a fuzz property: [`fuzz_cases`] cases, no failure
/// persistence files (a failing case prints its input).
pub fn fuzz_config() -> proptest::test_runner::Config {
    proptest::test_runner::Config {
        cases: fuzz_cases(),
        failure_persistence: None,
        ..proptest::test_runner::Config::default()
    }
}

/// Any `f32` a broken sensor, link or caller could deliver: ordinary values, values at and
/// beyond the rigs' ranges, huge, subnormal, ±0, ±∞, NaN, and arbitrary bit patterns.
pub fn any_input() -> impl proptest::strategy::Strategy<Value = f32> {
    use proptest::prelude::*;
    prop_oneof![
        4 => -2.0f32..2.0,
        1 => -100.0f32..100.0,
        1 => prop::sample::select(&[
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            1e30,
            -1e30,
            1e3,
            -1e3,
            1e-40,
            -1e-40,
            0.0,
            -0.0,
            f32::MAX,
            f32::MIN,
        ][..]),
        1 => any::<u32>().prop_map(f32::from_bits),
    ]
}

/// A reference and a measurement made of [`any_input`] values.
pub fn any_inputs()
-> impl proptest::strategy::Strategy<Value = (crate::Reference, crate::Measurement)> {
    use proptest::prelude::*;
    let pair = || prop::array::uniform2(any_input());
    (pair(), pair(), pair(), pair()).prop_map(|(r, r_dot, y, y_dot)| {
        (
            crate::Reference {
                angle: r,
                rate: r_dot,
            },
            crate::Measurement {
                angle: y,
                rate: y_dot,
            },
        )
    })
}

/// One of the two rigs' plausibility ranges, or an arbitrary valid symmetric one.
pub fn any_plausibility() -> impl proptest::strategy::Strategy<Value = crate::Plausibility> {
    use proptest::prelude::*;
    prop_oneof![
        Just(crate::test_papers::TRMS_PLAUSIBILITY),
        Just(crate::test_papers::TRAS_PLAUSIBILITY),
        Just(crate::Plausibility::FINITE),
        (
            prop::array::uniform2(0.0f32..100.0),
            prop::array::uniform2(0.0f32..1000.0)
        )
            .prop_map(|(a, r)| crate::Plausibility::symmetric(a, r)),
    ]
}

/// One of the anti-windup variants, with a tracking time that is stable at period `dt` for an
/// integrator of effect ≤ `effect`.
pub fn any_anti_windup(
    dt: f32,
    effect: f32,
) -> impl proptest::strategy::Strategy<Value = crate::antiwindup::AntiWindup> {
    use crate::antiwindup::AntiWindup;
    use proptest::prelude::*;
    // dt·gain·effect < 2 ⇔ t_t > dt·effect/2.
    let shortest = dt * effect / 2.0 * 1.01;
    prop_oneof![
        Just(AntiWindup::None),
        Just(AntiWindup::Clamping),
        (shortest..10.0f32).prop_map(AntiWindup::tracking_time),
    ]
}

/// Symmetric limits `±max`, `max` in `[0, hi)`, or none.
pub fn any_limits(hi: f32) -> impl proptest::strategy::Strategy<Value = crate::antiwindup::Limits> {
    use crate::antiwindup::Limits;
    use proptest::prelude::*;
    prop_oneof![
        4 => (0.0f32..hi).prop_map(Limits::symmetric),
        1 => Just(Limits::NONE),
    ]
}

/// Whether `u` is finite and within `limits` on both axes.
pub fn within(u: &crate::Command, limits: &[crate::antiwindup::Limits; 2]) -> bool {
    in_limits(&u.u, limits)
}

/// Whether both `values` (a command, an integrator pair) are finite and within their `limits`.
pub fn in_limits(values: &[f32; 2], limits: &[crate::antiwindup::Limits; 2]) -> bool {
    values
        .iter()
        .zip(limits)
        .all(|(v, l)| v.is_finite() && l.lo() <= *v && *v <= l.hi())
}

/// Equal rejections, NaN values compared by their bits.
pub fn same_rejection(a: Option<crate::Rejection>, b: Option<crate::Rejection>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => {
            (a.quantity, a.axis, a.kind, a.value.to_bits())
                == (b.quantity, b.axis, b.kind, b.value.to_bits())
        }
        _ => false,
    }
}

/// Whether a controller's rejection `got` is what the static check `checked` of the inputs it
/// uses reported, or a [`Jump`](crate::Implausible::Jump) or
/// [`Unconfirmed`](crate::Implausible::Unconfirmed) measured angle whose measurement passed it
/// (the measurement is judged before the reference).
pub fn explains_rejection(
    got: Option<crate::Rejection>,
    checked: Result<(), crate::Rejection>,
) -> bool {
    match got {
        Some(r)
            if matches!(
                r.kind,
                crate::Implausible::Jump | crate::Implausible::Unconfirmed
            ) =>
        {
            r.quantity == crate::Quantity::Angle && checked.is_none_or_reference()
        }
        got => same_rejection(got, checked.err()),
    }
}

/// Whether a check found nothing, or only a reference value.
trait NoneOrReference {
    fn is_none_or_reference(&self) -> bool;
}

impl NoneOrReference for Result<(), crate::Rejection> {
    fn is_none_or_reference(&self) -> bool {
        self.as_ref().err().is_none_or(|r| is_reference(r.quantity))
    }
}

/// Whether `quantity` is one of the reference's.
pub fn is_reference(quantity: crate::Quantity) -> bool {
    matches!(
        quantity,
        crate::Quantity::ReferenceAngle | crate::Quantity::ReferenceRate
    )
}

/// What a step must return by the controllers' shared rule, given a clone `twin` of the
/// controller taken before the step, the step's `command` and its inputs, and `held` (the last
/// plausible value of each checked reference value, NaN before the first; kept here):
///
/// - a rejected measurement: the last command `last`;
/// - otherwise the step of `twin` on the reference with each implausible checked value
///   replaced by its last plausible one (the given reference when all are plausible), or
///   `last` if one of those was never plausible.
pub fn follows_the_rule(
    twin: &mut dyn crate::Controller,
    command: crate::Command,
    last: crate::Command,
    rejection: Option<crate::Rejection>,
    (plausibility, inputs): (&crate::Plausibility, crate::Inputs),
    (r, m): (&crate::Reference, &crate::Measurement),
    held: &mut crate::Reference,
) -> bool {
    if rejection.is_some_and(|r| !is_reference(r.quantity)) {
        return command == last;
    }
    let mut substitute = *r;
    let checked = [
        (
            inputs.reference_angle,
            &mut substitute.angle,
            &mut held.angle,
            plausibility.reference_angle,
        ),
        (
            inputs.reference_rate,
            &mut substitute.rate,
            &mut held.rate,
            plausibility.reference_rate.map(|max| [-max, max]),
        ),
    ];
    let mut known = true;
    for (_, values, last, ranges) in checked.into_iter().filter(|(checked, ..)| *checked) {
        for ((value, last), [lo, hi]) in values.iter_mut().zip(last.iter_mut()).zip(ranges) {
            if value.is_finite() && lo <= *value && *value <= hi {
                *last = *value;
            } else {
                *value = *last;
                known &= !value.is_nan();
            }
        }
    }
    if known {
        command == twin.step(&substitute, m)
    } else {
        command == last
    }
}

/// No reference value seen yet, for [`follows_the_rule`].
pub const NO_REFERENCE: crate::Reference = crate::Reference {
    angle: [f32::NAN; 2],
    rate: [f32::NAN; 2],
};

/// The checks every controller's fuzz test makes at each step of `inputs`: no panic; the
/// command finite and within `limits`; the controller's own state check `state_ok` (its
/// integrators bounded, its observers finite, …) after the step; its rejection the one the
/// static check of the inputs it `uses` explains ([`explains_rejection`]); the shared rule
/// of a rejected step ([`follows_the_rule`]); and once the hold has expired
/// ([`Controller::latched`](crate::Controller::latched)), zero (within `limits`) on every step
/// after, whatever the inputs, latched by a measurement rejection.
pub fn fuzz_controller<C: crate::Controller + Clone>(
    c: &mut C,
    limits: &[crate::antiwindup::Limits; 2],
    (plausibility, uses): (&crate::Plausibility, crate::Inputs),
    inputs: &[(crate::Reference, crate::Measurement)],
    mut state_ok: impl FnMut(&C) -> bool,
) -> Result<(), proptest::test_runner::TestCaseError> {
    use proptest::prop_assert;
    let mut last = crate::Command::ZERO;
    let mut held = NO_REFERENCE;
    let zero = limits.map(|l| 0.0f32.clamp(l.lo(), l.hi()));
    for (r, m) in inputs {
        let mut twin = c.clone();
        let was_latched = c.latched().is_some();
        let u = c.step(r, m);
        prop_assert!(within(&u, limits), "{:?}", u);
        prop_assert!(state_ok(c), "state after {:?}, {:?}", r, m);
        if let Some(latched) = c.latched() {
            prop_assert!(u.u == zero, "latched: {:?}", u);
            prop_assert!(!is_reference(latched.quantity));
            if !was_latched {
                let checked = plausibility.check_inputs(r, m, uses);
                prop_assert!(explains_rejection(Some(latched), checked));
            }
            last = u;
            continue;
        }
        let checked = plausibility.check_inputs(r, m, uses);
        prop_assert!(explains_rejection(c.rejection(), checked));
        prop_assert!(follows_the_rule(
            &mut twin,
            u,
            last,
            c.rejection(),
            (plausibility, uses),
            (r, m),
            &mut held,
        ));
        last = u;
    }
    Ok(())
}

/// `f32` bit patterns of every class, both signs: zeros, subnormals, and for every exponent
/// (±∞ and NaNs included) fractions at, just below and just above each rounding tie of a right
/// shift by 1 to 24 bits (with the quotient's lowest bit clear and set), the smallest and
/// largest fraction; then 200 000 pseudo-random patterns.
pub fn f32_bit_patterns() -> impl Iterator<Item = u32> {
    use std::vec::Vec;
    let mut fractions: Vec<u32> = std::vec![0, 1, 2, 3, 0x7F_FFFF, 0x7F_FFFE, 0x12_3457];
    for s in 1..=24u32 {
        let half = 1u32 << (s - 1);
        for tie in [half, half | (1u32 << s)] {
            fractions.extend([tie - 1, tie, tie + 1]);
        }
    }
    let mut v: Vec<u32> = Vec::new();
    for exponent in 0..=255u32 {
        for fraction in &fractions {
            v.push((exponent << 23) | (fraction & 0x7F_FFFF));
        }
    }
    let mut state = 0x1234_5678u32;
    for _ in 0..200_000 {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        v.push(state);
    }
    v.clone()
        .into_iter()
        .chain(v.into_iter().map(|b| b | 0x8000_0000))
}
