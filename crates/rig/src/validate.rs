//! The physical checks of a parsed rig: each names the key and says what it must be.
//! (Finiteness and the `f32` range are checked on the TOML values, in [`crate::load`].)

use crate::error::RigError;
use crate::schema::{AntiWindupKind, PlantKind, Profile};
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
pub fn period_rule(key: &str, period: f64) -> Result<(), RigError> {
    positive(key, period)?;
    let micros = period * 1e6;
    if period > 1.0 || (micros - micros.round()).abs() > 1e-6 * micros {
        return Err(RigError::new(format!(
            "{key} = {period}: must be a whole number of microseconds, at most 1 s"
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
