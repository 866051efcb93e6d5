//! Rust source for the firmware: `f32` literals that parse back to the same bits, and
//! expressions for the core configurations and the firmware's rig constants. The firmware's
//! build script writes its constants with these (`firmware-example/build.rs`).
//!
//! Every type is named by its full path (`twinrotor_core::dilqr::DilqrConfig`, ...), so the
//! text compiles wherever `twinrotor-core` is a dependency; the rig constants name the
//! firmware's `Rig` struct as `Rig` (in scope where they are included).

use twinrotor_core::Plausibility;
use twinrotor_core::antiwindup::{AntiWindup, Limits};
use twinrotor_core::dilqr::{DilqrConfig, PlaneGains};
use twinrotor_core::fuzzy::{AxisConfig, FuzzyConfig};
use twinrotor_core::lqr::LqrPidConfig;
use twinrotor_core::pid::{CrossCoupledPidConfig, PidGains};

use twinrotor_runtime::Rig;
use twinrotor_runtime::stability::{CcpidModel, LqrModel};

/// An `f32` literal that parses back to exactly `v` (non-finite values as `f32::` consts).
///
/// ```
/// use twinrotor_rig::codegen::f32_literal;
///
/// assert_eq!(f32_literal(1.0), "1.0");
/// assert_eq!(f32_literal(f32::NEG_INFINITY), "f32::NEG_INFINITY");
/// let third = 1.0f32 / 3.0;
/// assert_eq!(f32_literal(third).parse::<f32>().map(f32::to_bits), Ok(third.to_bits()));
/// ```
pub fn f32_literal(v: f32) -> String {
    if v.is_nan() {
        "f32::NAN".into()
    } else if v == f32::INFINITY {
        "f32::INFINITY".into()
    } else if v == f32::NEG_INFINITY {
        "f32::NEG_INFINITY".into()
    } else {
        // `{:?}` is the shortest round-trip decimal and always has a `.` or an exponent.
        format!("{v:?}")
    }
}

/// An `f64` literal that parses back to exactly `v` (non-finite values as `f64::` consts).
///
/// ```
/// use twinrotor_rig::codegen::f64_literal;
///
/// assert_eq!(f64_literal(-2.0), "-2.0");
/// let third = 1.0f64 / 3.0;
/// assert_eq!(f64_literal(third).parse::<f64>().map(f64::to_bits), Ok(third.to_bits()));
/// ```
pub fn f64_literal(v: f64) -> String {
    if v.is_nan() {
        "f64::NAN".into()
    } else if v == f64::INFINITY {
        "f64::INFINITY".into()
    } else if v == f64::NEG_INFINITY {
        "f64::NEG_INFINITY".into()
    } else {
        format!("{v:?}")
    }
}

/// `[a, b, c]` of `f64` literals.
fn vector_f64(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| f64_literal(*x)).collect();
    format!("[{}]", items.join(", "))
}

/// `twinrotor_runtime::stability::LqrModel` literal (the FF+LQR+PID's design model, every
/// `f64` exact).
///
/// ```
/// use twinrotor_rig::{PlantKind, Rig, codegen::lqr_model};
///
/// let model = Rig::paper(PlantKind::Trms).lqr_model()?;
/// let text = lqr_model(&model);
/// assert!(text.starts_with("twinrotor_runtime::stability::LqrModel {\n    a: ["), "{text}");
/// // Every entry, exactly (the firmware's constant is the host's model, bit for bit).
/// let numbers: Vec<f64> = text
///     .split(|c: char| !(c.is_ascii_digit() || ".-e".contains(c)))
///     .filter_map(|t| t.parse().ok())
///     .collect();
/// let entries = model.a.iter().flatten().chain(model.b.iter().flatten());
/// let expected: Vec<f64> = entries.copied().chain([model.margin]).collect();
/// assert_eq!(numbers, expected);
/// # Ok::<(), twinrotor_rig::RigError>(())
/// ```
pub fn lqr_model(m: &LqrModel) -> String {
    let rows = rows_f64;
    format!(
        "twinrotor_runtime::stability::LqrModel {{\n    a: {},\n    b: {},\n    margin: {},\n}}",
        rows(m.a.iter().map(|r| vector_f64(r)).collect()),
        rows(m.b.iter().map(|r| vector_f64(r)).collect()),
        f64_literal(m.margin)
    )
}

/// `twinrotor_runtime::stability::CcpidModel` literal (the cross-coupled PID's stability
/// model, every `f64` exact).
///
/// ```
/// use twinrotor_rig::{PlantKind, Rig, codegen::ccpid_model};
///
/// let text = ccpid_model(&Rig::paper(PlantKind::Tras).ccpid_model()?);
/// assert!(text.starts_with("twinrotor_runtime::stability::CcpidModel {\n    a: ["), "{text}");
/// # Ok::<(), twinrotor_rig::RigError>(())
/// ```
pub fn ccpid_model(m: &CcpidModel) -> String {
    format!(
        "twinrotor_runtime::stability::CcpidModel {{\n    a: {},\n    b: {},\n    margin: {},\n}}",
        rows_f64(m.a.iter().map(|r| vector_f64(r)).collect()),
        rows_f64(m.b.iter().map(|r| vector_f64(r)).collect()),
        f64_literal(m.margin)
    )
}

/// A matrix literal of row literals, one per line.
fn rows_f64(rows: Vec<String>) -> String {
    format!("[\n        {},\n    ]", rows.join(",\n        "))
}

/// `[a, b, c]`.
///
/// ```
/// assert_eq!(twinrotor_rig::codegen::vector(&[1.0, -0.5]), "[1.0, -0.5]");
/// ```
pub fn vector(v: &[f32]) -> String {
    let items: Vec<String> = v.iter().map(|x| f32_literal(*x)).collect();
    format!("[{}]", items.join(", "))
}

/// `[[..], [..]]`, one row per line.
pub fn matrix<const C: usize>(rows: &[[f32; C]]) -> String {
    let rows: Vec<String> = rows.iter().map(|r| format!("    {},", vector(r))).collect();
    format!("[\n{}\n]", rows.join("\n"))
}

/// `twinrotor_core::antiwindup::Limits` expression.
///
/// ```
/// use twinrotor_core::antiwindup::Limits;
/// use twinrotor_rig::codegen::limits;
///
/// let expr = limits(&Limits::symmetric(24.0));
/// assert_eq!(expr, "twinrotor_core::antiwindup::Limits::symmetric(24.0)");
/// ```
pub fn limits(l: &Limits) -> String {
    const PATH: &str = "twinrotor_core::antiwindup::Limits";
    if l.lo() == f32::NEG_INFINITY && l.hi() == f32::INFINITY {
        format!("{PATH}::NONE")
    } else if l.lo() == -l.hi() {
        format!("{PATH}::symmetric({})", f32_literal(l.hi()))
    } else {
        // `Limits::new` is a `const fn` returning `Option`; the values are valid by
        // construction, so the `unwrap` is evaluated (and cannot fail) at compile time.
        format!(
            "{PATH}::new({}, {}).unwrap()",
            f32_literal(l.lo()),
            f32_literal(l.hi())
        )
    }
}

/// `twinrotor_core::antiwindup::AntiWindup` expression.
pub fn anti_windup(a: &AntiWindup) -> String {
    const PATH: &str = "twinrotor_core::antiwindup::AntiWindup";
    match a {
        AntiWindup::None => format!("{PATH}::None"),
        AntiWindup::BackCalculation { gain } => {
            format!("{PATH}::BackCalculation {{ gain: {} }}", f32_literal(*gain))
        }
        AntiWindup::Clamping => format!("{PATH}::Clamping"),
    }
}

/// `twinrotor_core::Plausibility` literal.
pub fn plausibility(p: &Plausibility) -> String {
    let range = |r: &[[f32; 2]; 2]| format!("[{}, {}]", vector(&r[0]), vector(&r[1]));
    format!(
        "twinrotor_core::Plausibility {{ angle: {}, rate: {}, reference_angle: {}, reference_rate: {}, hold_s: {} }}",
        range(&p.angle),
        vector(&p.rate),
        range(&p.reference_angle),
        vector(&p.reference_rate),
        f32_literal(p.hold_s)
    )
}

fn limits_pair(l: &[Limits; 2]) -> String {
    format!("[{}, {}]", limits(&l[0]), limits(&l[1]))
}

/// Indent every line after the first by four spaces (for nesting multi-line expressions).
fn indent(s: &str) -> String {
    s.replace('\n', "\n    ")
}

/// `twinrotor_core::dilqr::PlaneGains` literal.
pub fn plane_gains(g: &PlaneGains) -> String {
    format!(
        "twinrotor_core::dilqr::PlaneGains {{\n    a_d: {},\n    b_d: {},\n    l: {},\n    k: {},\n    k_e: {},\n}}",
        indent(&matrix(&g.a_d)),
        vector(&g.b_d),
        vector(&g.l),
        vector(&g.k),
        f32_literal(g.k_e)
    )
}

/// `twinrotor_core::dilqr::DilqrConfig` literal.
pub fn dilqr_config(c: &DilqrConfig) -> String {
    format!(
        "twinrotor_core::dilqr::DilqrConfig {{\n    planes: [\n        {},\n        {},\n    ],\n    limits: {},\n    anti_windup: {},\n    integral_limits: {},\n    plausibility: {},\n}}",
        indent(&indent(&plane_gains(&c.planes[0]))),
        indent(&indent(&plane_gains(&c.planes[1]))),
        limits_pair(&c.limits),
        anti_windup(&c.anti_windup),
        limits_pair(&c.integral_limits),
        plausibility(&c.plausibility)
    )
}

fn pid_gains(g: &PidGains) -> String {
    format!(
        "twinrotor_core::pid::PidGains {{ kp: {}, ki: {}, kd: {}, tf: {} }}",
        f32_literal(g.kp),
        f32_literal(g.ki),
        f32_literal(g.kd),
        f32_literal(g.tf)
    )
}

/// `twinrotor_core::pid::CrossCoupledPidConfig` literal.
pub fn ccpid_config(c: &CrossCoupledPidConfig) -> String {
    format!(
        "twinrotor_core::pid::CrossCoupledPidConfig {{\n    own: [\n        {},\n        {},\n    ],\n    cross: [\n        {},\n        {},\n    ],\n    limits: {},\n    anti_windup: {},\n    integral_limits: {},\n    plausibility: {},\n}}",
        pid_gains(&c.own[0]),
        pid_gains(&c.own[1]),
        pid_gains(&c.cross[0]),
        pid_gains(&c.cross[1]),
        limits_pair(&c.limits),
        anti_windup(&c.anti_windup),
        limits_pair(&c.integral_limits),
        plausibility(&c.plausibility)
    )
}

fn axis_config(a: &AxisConfig) -> String {
    format!(
        "twinrotor_core::fuzzy::AxisConfig {{\n            sf_lambda: {},\n            sf_rate: {},\n            sf_error: {},\n            sf_output: {},\n            alpha: {},\n            limits: {},\n        }}",
        f32_literal(a.sf_lambda),
        f32_literal(a.sf_rate),
        f32_literal(a.sf_error),
        f32_literal(a.sf_output),
        f32_literal(a.alpha),
        vector(&a.limits)
    )
}

/// `twinrotor_core::fuzzy::FuzzyConfig` literal.
pub fn fuzzy_config(c: &FuzzyConfig) -> String {
    format!(
        "twinrotor_core::fuzzy::FuzzyConfig {{\n    axes: [\n        {},\n        {},\n    ],\n    plausibility: {},\n}}",
        axis_config(&c.axes[0]),
        axis_config(&c.axes[1]),
        plausibility(&c.plausibility)
    )
}

/// `twinrotor_core::lqr::LqrPidConfig` literal.
pub fn lqr_config(c: &LqrPidConfig) -> String {
    format!(
        "twinrotor_core::lqr::LqrPidConfig {{\n    k: {},\n    ff_gain: {},\n    limits: {},\n    anti_windup: {},\n    integral_limits: {},\n    plausibility: {},\n}}",
        indent(&matrix(&c.k)),
        f32_literal(c.ff_gain),
        limits_pair(&c.limits),
        anti_windup(&c.anti_windup),
        limits_pair(&c.integral_limits),
        plausibility(&c.plausibility)
    )
}

/// A `Rig { .. }` literal of the firmware's rig constants (`Rig` must be in scope: the
/// firmware's `config::Rig`).
///
/// ```
/// use twinrotor_rig::{PlantKind, Rig, codegen::firmware_rig};
///
/// let text = firmware_rig(&Rig::paper(PlantKind::Tras).firmware_constants());
/// assert!(text.starts_with("Rig {\n    period_s: 0.01,\n    counts_per_rev: ["), "{text}");
/// ```
pub fn firmware_rig(c: &Rig) -> String {
    let count = |n: u32| {
        // A valid rig has no zero counts; the `MIN` arm keeps the expression `const`.
        format!(
            "match core::num::NonZeroU32::new({n}) {{ Some(n) => n, None => core::num::NonZeroU32::MIN }}"
        )
    };
    format!(
        "Rig {{\n    period_s: {},\n    counts_per_rev: [\n        {},\n        {},\n    ],\n    rate_time_constant_s: {},\n    plausibility: {},\n    max_angle_step: {},\n    limits: {},\n    encoder_reversed: {:?},\n    rest_angle: {},\n    motor_reversed: {:?},\n    pwm_hz: {},\n    check: twinrotor_runtime::rig::CheckPulses {{\n        command: {},\n        periods: {},\n    }},\n}}",
        f32_literal(c.period_s),
        count(c.counts_per_rev[0].get()),
        count(c.counts_per_rev[1].get()),
        f32_literal(c.rate_time_constant_s),
        plausibility(&c.plausibility),
        vector(&c.max_angle_step),
        vector(&c.limits),
        c.encoder_reversed,
        vector(&c.rest_angle),
        c.motor_reversed,
        c.pwm_hz,
        vector(&c.check.command),
        c.check.periods
    )
}

/// `/// doc` + `pub const NAME: TYPE = EXPR;` (one item of a generated file).
///
/// ```
/// use twinrotor_rig::codegen::item;
///
/// let text = item("Control period, s.", "PERIOD_S", "f32", "0.001");
/// assert_eq!(text, "/// Control period, s.\npub const PERIOD_S: f32 = 0.001;\n");
/// ```
pub fn item(doc: &str, name: &str, ty: &str, expr: &str) -> String {
    let doc: String = doc.lines().map(|l| format!("/// {l}\n")).collect();
    format!("{doc}pub const {name}: {ty} = {expr};\n")
}

/// The shortest decimal of `v` as the `f64` a rig file stores: read back and rounded to
/// `f32` it is `v` again (`1.1804125` rather than `1.1804125308990479`).
///
/// ```
/// use twinrotor_rig::codegen::f32_in_file;
///
/// assert_eq!(f32_in_file(1.1804125), 1.1804125);
/// assert_ne!(f64::from(1.1804125f32), 1.1804125); // the widened f32 is not
/// ```
pub fn f32_in_file(v: f32) -> f64 {
    let short: f64 = format!("{v:?}").parse().unwrap_or(f64::from(v));
    if short as f32 == v {
        short
    } else {
        f64::from(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use twinrotor_core::antiwindup::{AntiWindup, Limits};

    #[test]
    fn f32_literals_round_trip() {
        for v in [
            0.0f32,
            -0.0,
            1.0,
            -2.22,
            1.0 / 3.0,
            1e-7,
            3.4028235e38,
            f32::MIN_POSITIVE,
            1.0e-45,
            12.381_6,
        ] {
            let text = f32_literal(v);
            assert!(text.contains('.') || text.contains('e'), "{text}");
            let back: f32 = text.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{text}");
        }
        assert_eq!(f32_literal(f32::NEG_INFINITY), "f32::NEG_INFINITY");
    }

    #[test]
    fn f32_settings_are_stored_as_their_shortest_decimal() {
        for v in [
            3.4593735f32,
            1.0 / 3.0,
            -0.015817152,
            1e-7,
            12.381606,
            3.4028235e38,
        ] {
            let stored = f32_in_file(v);
            assert_eq!((stored as f32).to_bits(), v.to_bits(), "{v}");
            assert_eq!(format!("{stored:?}"), format!("{v:?}"), "{v}: {stored}");
        }
        // Not the f64 widening, whose decimal is long.
        assert_eq!(f32_in_file(3.4593735), 3.4593735);
        assert_ne!(f64::from(3.4593735f32), 3.4593735);
    }

    #[test]
    fn limits_and_anti_windup_expressions() {
        assert_eq!(
            limits(&Limits::UNIT),
            "twinrotor_core::antiwindup::Limits::symmetric(1.0)"
        );
        assert_eq!(
            limits(&Limits::NONE),
            "twinrotor_core::antiwindup::Limits::NONE"
        );
        assert_eq!(
            limits(&Limits::new(-0.5, 1.0).unwrap()),
            "twinrotor_core::antiwindup::Limits::new(-0.5, 1.0).unwrap()"
        );
        assert_eq!(
            anti_windup(&AntiWindup::tracking_time(1.0)),
            "twinrotor_core::antiwindup::AntiWindup::BackCalculation { gain: 1.0 }"
        );
    }
}
