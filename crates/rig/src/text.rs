//! Numbers in messages, the same form in every one-line error of the rig crate and the
//! simulator.

/// A number for an error message: scientific notation when plain decimals would be long.
///
/// ```
/// use twinrotor_rig::readable;
///
/// assert_eq!(readable(0.25), "0.25");
/// assert_eq!(readable(1e-300), "1e-300");
/// assert_eq!(readable(f64::INFINITY), "inf");
/// ```
pub fn readable(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}
