//! The physical checks of a parsed rig: each names the key and says what it must be.
//! (Finiteness and the `f32` range are checked on the TOML values, in [`crate::load`].)

use crate::error::RigError;
use crate::schema::{AntiWindupKind, PlantKind, PlausibilitySection, Profile};
use crate::{Plant, Rig};

fn positive(key: &str, v: f64) -> Result<(), RigError> {
    if v > 0.0 {
        Ok(())
    } else {
        Err(RigError::new(format!("{key} = {v}: must be > 0")))
    }
}

fn non_negative(key: &str, v: f64) -> Result<(), RigError> {
    if v >= 0.0 {
        Ok(())
    } else {
        Err(RigError::new(format!("{key} = {v}: must be >= 0")))
    }
}

fn each(
    key: &str,
    values: &[f64],
    check: fn(&str, f64) -> Result<(), RigError>,
) -> Result<(), RigError> {
    values
        .iter()
        .enumerate()
        .try_for_each(|(i, v)| check(&format!("{key}[{i}]"), *v))
}

fn ranges(key: &str, r: &[[f64; 2]; 2]) -> Result<(), RigError> {
    for (i, [lo, hi]) in r.iter().enumerate() {
        if lo >= hi {
            return Err(RigError::new(format!(
                "{key}[{i}] = [{lo}, {hi}]: must be [lo, hi] with lo < hi"
            )));
        }
    }
    Ok(())
}

/// `tracking_gain` present exactly with back-calculation, and then positive.
fn anti_windup(table: &str, kind: AntiWindupKind, gain: Option<f64>) -> Result<(), RigError> {
    match (kind, gain) {
        (AntiWindupKind::BackCalculation, Some(g)) => {
            positive(&format!("{table} tracking_gain"), g)
        }
        (AntiWindupKind::BackCalculation, None) => Err(RigError::new(format!(
            "{table}: missing key `tracking_gain` (required with anti_windup = \"back_calculation\")"
        ))),
        (_, Some(_)) => Err(RigError::new(format!(
            "{table} tracking_gain: only allowed with anti_windup = \"back_calculation\""
        ))),
        (_, None) => Ok(()),
    }
}

/// The rule of a control period (`[control] period_s`, and every other period the tools take
/// from a file): > 0, a whole number of microseconds (the firmware's timer and the link count
/// µs), at most 1 s. `key` names it in the error.
///
/// ```
/// use twinrotor_rig::period_rule;
///
/// assert!(period_rule("--dt", 0.004).is_ok());
/// assert_eq!(period_rule("--dt", -0.001).unwrap_err().message(), "--dt = -0.001: must be > 0");
/// assert_eq!(
///     period_rule("--dt", 2.0).unwrap_err().message(),
///     "--dt = 2: must be a whole number of microseconds, at most 1 s"
/// );
/// ```
pub fn period_rule(key: &str, period: f64) -> Result<(), RigError> {
    positive(key, period)?;
    let micros = period * 1e6;
    if period > 1.0 || (micros - micros.round()).abs() > 1e-6 * micros {
        return Err(RigError::new(format!(
            "{key} = {}: must be a whole number of microseconds, at most 1 s",
            crate::readable(period)
        )));
    }
    Ok(())
}

/// All checks of a rig whose TOML parsed.
pub(crate) fn check(rig: &Rig) -> Result<(), RigError> {
    if rig.name.trim().is_empty() {
        return Err(RigError::new("name: must not be empty"));
    }
    match &rig.plant {
        Plant::Trms(p) => {
            for (key, v) in [
                ("j_p", p.j_p),
                ("j_y", p.j_y),
                ("k_pp", p.k_pp),
                ("k_yy", p.k_yy),
                ("m", p.m),
                ("g", p.g),
            ] {
                positive(&format!("[plant] {key}"), v)?;
            }
            for (key, v) in [("b_p", p.b_p), ("b_y", p.b_y), ("l_cm", p.l_cm)] {
                non_negative(&format!("[plant] {key}"), v)?;
            }
        }
        Plant::Tras(p) => {
            for (key, v) in [
                ("l_t", p.l_t),
                ("l_m", p.l_m),
                ("j_h", p.j_h),
                ("j_v", p.j_v),
                ("i_h", p.i_h),
                ("i_v", p.i_v),
            ] {
                positive(&format!("[plant] {key}"), v)?;
            }
            for (key, v) in [
                ("k_h", p.k_h),
                ("k_v", p.k_v),
                ("a1", p.a1),
                ("a2", p.a2),
                ("j_h_fixed", p.j_h_fixed),
            ] {
                non_negative(&format!("[plant] {key}"), v)?;
            }
            if p.j_h_fixed >= p.j_h {
                return Err(RigError::new(format!(
                    "[plant] j_h_fixed = {}: must be < j_h = {} (the part of J_h that does not turn with the beam)",
                    p.j_h_fixed, p.j_h
                )));
            }
        }
    }
    each("[actuator] limits", &rig.actuator.limits, positive)?;
    if rig.kind() == PlantKind::Tras
        && let Some(l) = rig.actuator.limits.iter().find(|l| **l > 1.0)
    {
        return Err(RigError::new(format!(
            "[actuator] limits: {l} is beyond the TRAS model's normalised input range [-1, 1]"
        )));
    }
    for (i, c) in rig.encoder.counts_per_rev.iter().enumerate() {
        if *c == 0 {
            return Err(RigError::new(format!(
                "[encoder] counts_per_rev[{i}] = 0: must be > 0"
            )));
        }
    }
    non_negative(
        "[encoder] rate_time_constant_s",
        rig.encoder.rate_time_constant_s,
    )?;
    period_rule("[control] period_s", rig.control.period_s)?;
    let p = &rig.plausibility;
    ranges("[plausibility] angle", &p.angle)?;
    ranges("[plausibility] reference_angle", &p.reference_angle)?;
    each("[plausibility] rate", &p.rate, positive)?;
    each("[plausibility] reference_rate", &p.reference_rate, positive)?;
    each("[plausibility] max_angle_step", &p.max_angle_step, positive)?;
    if !(0.0..=PlausibilitySection::MAX_HOLD_S).contains(&p.hold_s) {
        return Err(RigError::new(format!(
            "[plausibility] hold_s = {}: must be between 0 and {} s",
            p.hold_s,
            PlausibilitySection::MAX_HOLD_S
        )));
    }
    stops(rig)?;
    if let Some(f) = &rig.fuzzy {
        for (key, v) in [
            ("sf_lambda", &f.sf_lambda),
            ("sf_rate", &f.sf_rate),
            ("sf_error", &f.sf_error),
            ("sf_output", &f.sf_output),
        ] {
            each(&format!("[fuzzy] {key}"), v, positive)?;
        }
        each("[fuzzy] alpha", &f.alpha, non_negative)?;
    }
    if let Some(l) = &rig.lqr {
        anti_windup("[lqr]", l.anti_windup, l.tracking_gain)?;
        each("[lqr] integral_limits", &l.integral_limits, positive)?;
        if let Some(q) = &l.q_diag {
            each("[lqr] q_diag", q, non_negative)?;
        }
        if let Some(r) = &l.r_diag {
            each("[lqr] r_diag", r, positive)?;
        }
    }
    if let Some(d) = &rig.dilqr {
        anti_windup("[dilqr]", d.anti_windup, d.tracking_gain)?;
        each("[dilqr] integral_limits", &d.integral_limits, positive)?;
        for (name, plane) in [("horizontal", &d.horizontal), ("vertical", &d.vertical)] {
            each(
                &format!("[dilqr.{name}] q_diag"),
                &plane.q_diag,
                non_negative,
            )?;
            positive(&format!("[dilqr.{name}] r"), plane.r)?;
            positive(
                &format!("[dilqr.{name}] observer_scale"),
                plane.observer_scale,
            )?;
        }
    }
    if let Some(c) = &rig.ccpid {
        anti_windup("[ccpid]", c.anti_windup, c.tracking_gain)?;
        each("[ccpid] own_tf", &c.own_tf, non_negative)?;
        each("[ccpid] cross_tf", &c.cross_tf, non_negative)?;
        each("[ccpid] integral_limits", &c.integral_limits, positive)?;
    }
    if let Some(p) = &rig.profile {
        profile(p, &rig.plausibility.reference_angle)?;
    }
    bring_up(rig)?;
    sanity(rig)
}

/// `[stops]`: proper ranges, and the rig rests within them (`[encoder] rest_angle`).
fn stops(rig: &Rig) -> Result<(), RigError> {
    let axes = rig.kind().axes();
    let rest = &rig.encoder.rest_angle;
    for (i, ((axis, range), rest)) in axes.iter().zip(&rig.stops.range).zip(rest).enumerate() {
        let Some([lo, hi]) = range else { continue };
        if lo >= hi {
            return Err(RigError::new(format!(
                "[stops] {axis} = [{lo}, {hi}]: must be [lo, hi] with lo < hi"
            )));
        }
        if !(lo..=hi).contains(&rest) {
            return Err(RigError::new(format!(
                "[encoder] rest_angle[{i}] = {rest}: outside [stops] {axis} = [{lo}, {hi}]"
            )));
        }
    }
    Ok(())
}

/// The keys a board needs on a rig it has never seen: dead bands below the limits, a PWM
/// frequency an H-bridge can switch, rest angles the rig can measure, check pulses within the
/// limits.
fn bring_up(rig: &Rig) -> Result<(), RigError> {
    let a = &rig.actuator;
    for (i, (db, limit)) in a.dead_band.iter().zip(&a.limits).enumerate() {
        if !(0.0..*limit).contains(db) {
            return Err(RigError::new(format!(
                "[actuator] dead_band[{i}] = {db}: must be >= 0 and below the limit {limit}"
            )));
        }
    }
    for (i, lag) in a.lag_s.iter().enumerate() {
        if !(0.0..=crate::schema::Actuator::MAX_LAG_S).contains(lag) {
            return Err(RigError::new(format!(
                "[actuator] lag_s[{i}] = {lag}: must be 0 to {} s",
                crate::schema::Actuator::MAX_LAG_S
            )));
        }
    }
    if !(1_000..=100_000).contains(&a.pwm_frequency_hz) {
        return Err(RigError::new(format!(
            "[actuator] pwm_frequency_hz = {}: must be 1000 to 100000 Hz",
            a.pwm_frequency_hz
        )));
    }
    let angle = &rig.plausibility.angle;
    for (i, (rest, [lo, hi])) in rig.encoder.rest_angle.iter().zip(angle).enumerate() {
        if !(lo..=hi).contains(&rest) {
            return Err(RigError::new(format!(
                "[encoder] rest_angle[{i}] = {rest}: outside [plausibility] angle[{i}] = [{lo}, {hi}]"
            )));
        }
    }
    if let Some(c) = &rig.check {
        for (i, (command, limit)) in c.command.iter().zip(&a.limits).enumerate() {
            if !(*command > 0.0 && command <= limit) {
                return Err(RigError::new(format!(
                    "[check] command[{i}] = {command}: must be > 0 and at most [actuator] limits[{i}] = {limit}"
                )));
            }
        }
        let shortest = 2.0 * rig.control.period_s;
        if !(shortest..=crate::schema::Check::MAX_PULSE_S).contains(&c.pulse_s) {
            return Err(RigError::new(format!(
                "[check] pulse_s = {}: must be {} to {} s (two control periods to the longest check pulse)",
                c.pulse_s,
                crate::readable(shortest),
                crate::schema::Check::MAX_PULSE_S
            )));
        }
    }
    Ok(())
}

/// `key = v` within `[lo, hi]` (in `unit`), the sanity range of a lab twin-rotor.
fn within(key: &str, v: f64, (lo, hi, unit): Range) -> Result<(), RigError> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(RigError::new(format!(
            "{key} = {}: outside the range of a lab twin-rotor, [{}, {}]{unit}",
            crate::readable(v),
            crate::readable(lo),
            crate::readable(hi)
        )))
    }
}

/// Each of `values` within the range.
fn each_within(key: &str, values: &[f64], range: Range) -> Result<(), RigError> {
    values
        .iter()
        .enumerate()
        .try_for_each(|(i, v)| within(&format!("{key}[{i}]"), *v, range))
}

/// A sanity range: low, high, unit (with its leading space).
type Range = (f64, f64, &'static str);

/// Inertia of a beam about its axis: a palm-sized model to a 20 kg beam 2 m long.
const INERTIA: Range = (1e-5, 100.0, " kg·m²");
/// Viscous friction: 100 N·m·s/rad stops even the heaviest beam within a second.
const DAMPING: Range = (0.0, 100.0, " N·m·s/rad");
/// Torque per command unit (V, or the TRAS's normalised command): 100 N·m per unit is
/// 2,400 N·m at 24 V, beyond any lab rotor.
const TORQUE_GAIN: Range = (-100.0, 100.0, " N·m per command unit");
/// An arm or centre-of-mass distance: no lab rig is 4 m across.
const LENGTH: Range = (0.0, 2.0, " m");
/// A torque (gravity): a 20 kg beam 0.5 m off its axis.
const TORQUE: Range = (-100.0, 100.0, " N·m");
/// Magnitude of a controller setting (gain, weight, scale factor, bound): finite values of
/// these sizes are already far beyond a working design (the tuners search up to 10⁵).
const SETTING: f64 = 1e9;
/// Magnitude of a plausible angle, rad: 159 turns of a yaw slip ring.
const ANGLE: Range = (-1000.0, 1000.0, " rad");
/// A plausible rate, rad/s (about 10,000 rpm of the beam).
const RATE: Range = (0.0, 1000.0, " rad/s");

/// The physical sanity ranges of every number that has one, generous for any real lab
/// twin-rotor but no `j_p = 1e300` or command limit of 1e30 V (the table with units and
/// reasons: docs/rig-file.md §Sanity ranges). The sign rules above come first.
fn sanity(rig: &Rig) -> Result<(), RigError> {
    let plant = |key: &str| format!("[plant] {key}");
    match &rig.plant {
        Plant::Trms(p) => {
            for (key, v, range) in [
                ("j_p", p.j_p, INERTIA),
                ("j_y", p.j_y, INERTIA),
                ("b_p", p.b_p, DAMPING),
                ("b_y", p.b_y, DAMPING),
                ("k_pp", p.k_pp, TORQUE_GAIN),
                ("k_py", p.k_py, TORQUE_GAIN),
                ("k_yy", p.k_yy, TORQUE_GAIN),
                ("k_yp", p.k_yp, TORQUE_GAIN),
                ("l_cm", p.l_cm, LENGTH),
                // A rotor beam of 10 g to 100 kg.
                ("m", p.m, (0.01, 100.0, " kg")),
                // The Earth's 9.78 to 9.83 m/s², with room for studies of other gravity (the
                // Moon's 1.6) and for scaling it as a parameter.
                ("g", p.g, (1.0, 100.0, " m/s²")),
            ] {
                within(&plant(key), v, range)?;
            }
        }
        Plant::Tras(p) => {
            for (key, v, range) in [
                ("l_t", p.l_t, LENGTH),
                ("l_m", p.l_m, LENGTH),
                ("k_h", p.k_h, DAMPING),
                ("k_v", p.k_v, DAMPING),
                ("j_h", p.j_h, INERTIA),
                ("j_v", p.j_v, INERTIA),
                // A rotor and its motor: a gram-sized propeller to a 1 kg disc of 1.4 m.
                ("i_h", p.i_h, (1e-8, 1.0, " kg·m²")),
                ("i_v", p.i_v, (1e-8, 1.0, " kg·m²")),
                // Rotor drag: 1 N·m·s²/rad² is 10⁴ N·m at 100 rad/s.
                ("a1", p.a1, (0.0, 1.0, " N·m·s²/rad²")),
                ("a2", p.a2, (0.0, 1.0, " N·m·s²/rad²")),
                ("g_cos", p.g_cos, TORQUE),
                ("g_sin", p.g_sin, TORQUE),
                ("k_vh", p.k_vh, TORQUE_GAIN),
                ("k_hv", p.k_hv, TORQUE_GAIN),
                ("c_g", p.c_g, (-100.0, 100.0, " kg·m²")),
            ] {
                within(&plant(key), v, range)?;
            }
        }
    }
    // Lab amplifiers of rotor motors give at most 48 V; 100 V leaves room for any.
    each_within(
        "[actuator] limits",
        &rig.actuator.limits,
        (0.0, 100.0, " (V on a trms)"),
    )?;
    within(
        "[encoder] rate_time_constant_s",
        rig.encoder.rate_time_constant_s,
        (0.0, 10.0, " s"),
    )?;
    // An encoder of 4 counts (one quadrature cycle) to 2²⁴ counts per turn: the firmware turns
    // counts into angles in `f32`, whose 24-bit significand holds every count of a turn
    // exactly up to there.
    let counts: Vec<f64> = rig
        .encoder
        .counts_per_rev
        .iter()
        .map(|&c| f64::from(c))
        .collect();
    each_within(
        "[encoder] counts_per_rev",
        &counts,
        (4.0, 16_777_216.0, " counts per revolution"),
    )?;
    let p = &rig.plausibility;
    for (key, ranges) in [
        ("[plausibility] angle", &p.angle),
        ("[plausibility] reference_angle", &p.reference_angle),
    ] {
        for (i, r) in ranges.iter().enumerate() {
            each_within(&format!("{key}[{i}]"), r, ANGLE)?;
        }
    }
    for (axis, range) in rig.kind().axes().iter().zip(&rig.stops.range) {
        if let Some(r) = range {
            each_within(&format!("[stops] {axis}"), r, ANGLE)?;
        }
    }
    each_within("[plausibility] rate", &p.rate, RATE)?;
    each_within("[plausibility] reference_rate", &p.reference_rate, RATE)?;
    each_within(
        "[plausibility] max_angle_step",
        &p.max_angle_step,
        (0.0, 10.0, " rad"),
    )?;
    let setting = |key: &str, values: &[f64]| each_within(key, values, (-SETTING, SETTING, ""));
    let tracking = |table: &str, gain: Option<f64>| {
        gain.map_or(Ok(()), |g| setting(&format!("{table} tracking_gain"), &[g]))
    };
    if let Some(f) = &rig.fuzzy {
        for (key, v) in [
            ("sf_lambda", &f.sf_lambda),
            ("sf_rate", &f.sf_rate),
            ("sf_error", &f.sf_error),
            ("sf_output", &f.sf_output),
            ("alpha", &f.alpha),
        ] {
            setting(&format!("[fuzzy] {key}"), v)?;
        }
    }
    if let Some(l) = &rig.lqr {
        for (i, row) in l.k.iter().enumerate() {
            setting(&format!("[lqr] k[{i}]"), row)?;
        }
        setting("[lqr] k_ff", &[l.k_ff])?;
        tracking("[lqr]", l.tracking_gain)?;
        setting("[lqr] integral_limits", &l.integral_limits)?;
    }
    if let Some(d) = &rig.dilqr {
        tracking("[dilqr]", d.tracking_gain)?;
        setting("[dilqr] integral_limits", &d.integral_limits)?;
        for (name, plane) in [("horizontal", &d.horizontal), ("vertical", &d.vertical)] {
            setting(&format!("[dilqr.{name}] q_diag"), &plane.q_diag)?;
            setting(&format!("[dilqr.{name}] r"), &[plane.r])?;
            setting(
                &format!("[dilqr.{name}] observer_scale"),
                &[plane.observer_scale],
            )?;
        }
    }
    if let Some(c) = &rig.ccpid {
        for (key, v) in [
            ("own_kp", &c.own_kp),
            ("own_ki", &c.own_ki),
            ("own_kd", &c.own_kd),
            ("cross_kp", &c.cross_kp),
            ("cross_ki", &c.cross_ki),
            ("cross_kd", &c.cross_kd),
            ("integral_limits", &c.integral_limits),
        ] {
            setting(&format!("[ccpid] {key}"), v)?;
        }
        // A derivative filter slower than 10 s filters the derivative away.
        each_within("[ccpid] own_tf", &c.own_tf, (0.0, 10.0, " s"))?;
        each_within("[ccpid] cross_tf", &c.cross_tf, (0.0, 10.0, " s"))?;
        tracking("[ccpid]", c.tracking_gain)?;
    }
    Ok(())
}

/// `[profile]`: as many angles as times, 1 to `MAX_STEPS` steps from 0 s on, strictly
/// increasing times, an end after the last step, every angle a plausible reference.
fn profile(p: &Profile, range: &[[f64; 2]; 2]) -> Result<(), RigError> {
    let n = p.step_times_s.len();
    if n == 0 || n > Profile::MAX_STEPS {
        return Err(RigError::new(format!(
            "[profile] step_times_s: {n} steps, must be 1 to {}",
            Profile::MAX_STEPS
        )));
    }
    if p.step_angles.len() != n {
        return Err(RigError::new(format!(
            "[profile] step_angles: {} angles for {n} step times, must be as many",
            p.step_angles.len()
        )));
    }
    if p.step_times_s.first() != Some(&0.0) {
        return Err(RigError::new(format!(
            "[profile] step_times_s[0] = {}: the first step must start at 0",
            p.step_times_s.first().copied().unwrap_or_default()
        )));
    }
    for (i, w) in p.step_times_s.windows(2).enumerate() {
        if let [a, b] = w
            && b <= a
        {
            return Err(RigError::new(format!(
                "[profile] step_times_s[{}] = {b}: must be after step_times_s[{i}] = {a}",
                i + 1
            )));
        }
    }
    let last = p.step_times_s.last().copied().unwrap_or_default();
    if p.end_s <= last {
        return Err(RigError::new(format!(
            "[profile] end_s = {}: must be after the last step's time {last}",
            p.end_s
        )));
    }
    for (i, angles) in p.step_angles.iter().enumerate() {
        for (axis, (&a, [lo, hi])) in angles.iter().zip(range).enumerate() {
            if !(*lo..=*hi).contains(&a) {
                return Err(RigError::new(format!(
                    "[profile] step_angles[{i}][{axis}] = {a}: outside [plausibility] reference_angle[{axis}] = [{lo}, {hi}]"
                )));
            }
        }
    }
    Ok(())
}
