//! `sin` and `cos` of angles close to one whose values are known.
//!
//! The four stages of an RK4 step evaluate the model at angles within `h·|θ̇|` of the step's
//! start (on the TRMS at 1 ms, a few mrad). One `libm::sincos` at the start and the
//! angle-addition formulas with short series for the offset replace the other three calls,
//! each of which costs about as much as the rest of the stage.

/// The largest offset from the anchor served by the series, rad: there the first omitted terms
/// (`δ⁹/9!` of `sin δ`, `δ¹⁰/10!` of `cos δ`) are below `3·10⁻¹⁸` relative to `sin δ` and
/// `10⁻²¹` absolute, far below an `f64` ulp of the result. Further offsets go to `libm`.
///
/// ```
/// use twinrotor_plant::near::{SERIES_REACH, SinCosNear};
///
/// // Beyond the reach, the values are `libm`'s bit for bit.
/// let far = 0.3 + 2.0 * SERIES_REACH;
/// assert_eq!(SinCosNear::new(0.3).at(far), libm::sincos(far));
/// ```
pub const SERIES_REACH: f64 = 1.0 / 32.0;

/// An anchor angle `θ₀` with its sine and cosine.
///
/// ```
/// use twinrotor_plant::near::SinCosNear;
///
/// let near = SinCosNear::new(0.7);
/// let (s, c) = near.at(0.703); // 3 mrad on: the series, not libm
/// let (s_ref, c_ref) = libm::sincos(0.703);
/// assert!((s - s_ref).abs() <= 2.0 * f64::EPSILON && (c - c_ref).abs() <= 2.0 * f64::EPSILON);
/// assert_eq!(near.anchor(), libm::sincos(0.7));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SinCosNear {
    theta: f64,
    sin: f64,
    cos: f64,
}

impl SinCosNear {
    /// Anchor at `theta` (`libm::sincos`).
    #[inline]
    pub fn new(theta: f64) -> Self {
        let (sin, cos) = libm::sincos(theta);
        Self { theta, sin, cos }
    }

    /// `(sin θ₀, cos θ₀)` of the anchor itself (what [`at`](Self::at) gives at `θ₀`, without
    /// the series).
    #[inline(always)]
    pub fn anchor(&self) -> (f64, f64) {
        (self.sin, self.cos)
    }

    /// `(sin θ, cos θ)`: exactly the anchor's values at `θ₀`, within an ulp or two of
    /// `libm::sincos` within [`SERIES_REACH`] of it (`sin(θ₀ + δ) = sin θ₀ + (sin θ₀ (cos δ − 1)
    /// + cos θ₀ sin δ)`, and likewise for the cosine), `libm::sincos` itself further away.
    #[inline(always)]
    pub fn at(&self, theta: f64) -> (f64, f64) {
        let delta = theta - self.theta;
        // A NaN offset fails the comparison, so it goes to `libm` too.
        let within = delta.abs() <= SERIES_REACH;
        if !within {
            return libm::sincos(theta);
        }
        let d2 = delta * delta;
        // sin δ = δ (1 − δ²/6 (1 − δ²/20 (1 − δ²/42))),
        // cos δ − 1 = −δ²/2 (1 − δ²/12 (1 − δ²/30 (1 − δ²/56))).
        let sin_d = delta
            * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0))));
        let cos_d_minus_1 = -d2
            * 0.5
            * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0) * (1.0 - d2 * (1.0 / 56.0))));
        (
            self.sin + (self.sin * cos_d_minus_1 + self.cos * sin_d),
            self.cos + (self.cos * cos_d_minus_1 - self.sin * sin_d),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_libm_within_two_ulps_over_the_reach() {
        let mut worst = 0.0f64;
        // Anchors over the TRMS pitch range and beyond, offsets over the whole reach.
        for i in -300..=300 {
            let anchor = SinCosNear::new(f64::from(i) * 0.01 + 0.003);
            for j in -64..=64 {
                let theta = anchor.theta + f64::from(j) / 64.0 * SERIES_REACH;
                let (s, c) = anchor.at(theta);
                let (s_ref, c_ref) = libm::sincos(theta);
                // In ulps of the larger of the pair (≥ 0.7), the scale of a rotation's error.
                let ulp = s_ref.abs().max(c_ref.abs()) * f64::EPSILON;
                let err = |v: f64, r: f64| (v - r).abs() / ulp;
                worst = err(s, s_ref).max(err(c, c_ref)).max(worst);
            }
        }
        assert!(worst <= 2.0, "worst {worst} ulps");
    }

    #[test]
    fn the_anchor_itself_and_far_angles_are_libms_bit_for_bit() {
        for theta in [-1.3, 0.0, 0.7, 1.0, 2.2] {
            let anchor = SinCosNear::new(theta);
            assert_eq!(anchor.at(theta), libm::sincos(theta));
            assert_eq!(anchor.anchor(), libm::sincos(theta));
            let far = theta + 2.0 * SERIES_REACH;
            assert_eq!(anchor.at(far), libm::sincos(far));
        }
        let anchor = SinCosNear::new(0.5);
        let (s, c) = anchor.at(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }
}
