//! The encoders of a rig as its counters see them: counts from the power-up position, in the
//! direction each encoder is mounted.

use core::f64::consts::TAU;

/// A rig's two quadrature encoders: resolution, mounting direction and the angle where the
/// rig rested at power-up (the counters' zero).
///
/// A quadrature counter changes its count when the shaft crosses a line of the disc, so
/// between two lines it holds the count of the last line crossed. The counts the rig's
/// counters hold at angle `θ` are [`count_at`]: `floor((θ − rest_angle) / q)` with
/// `q = 2π / counts_per_rev`, and `floor((rest_angle − θ) / q)` for a reversed encoder (it
/// counts up as the angle falls). The power-up position lies on a line. The firmware reads the
/// counts back as [`Encoders::angle_at`], `rest_angle ± counts · q` with the rig file's
/// values; if those are the rig's, it reads the edge below the true angle in the counting
/// direction: within one count, on average half a count below it (above it, reversed).
///
/// ```
/// use twinrotor_plant::Encoders;
///
/// let mut encoders = Encoders::new([4096, 8192]);
/// let q = core::f64::consts::TAU / 4096.0;
/// // 2.5 counts up reads 2; on the yaw's 8192 counts, 4.6 counts down reads −5 (the edge
/// // below).
/// assert_eq!(encoders.counts([2.5 * q, -2.3 * q]), [2, -5]);
/// // A beam powered up on its stop at −0.6 rad, its encoder mounted the other way round:
/// // it counts down as the beam rises, and holds −3 from 2 to 3 counts above the stop.
/// encoders.rest_angle = [-0.6, 0.0];
/// encoders.reversed = [true, false];
/// assert_eq!(encoders.counts([-0.6, 0.0]), [0, 0]);
/// assert_eq!(encoders.counts([-0.6 + 2.5 * q, 0.0]), [-3, 0]);
/// assert_eq!(encoders.angle_at(0, -3), -0.6 + 3.0 * q);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encoders {
    /// Counts per revolution after ×4 decoding, per axis.
    pub counts_per_rev: [u32; 2],
    /// Per axis: counts down for a positive angle.
    pub reversed: [bool; 2],
    /// Per axis: the angle at power-up, where the counter reads 0, rad.
    pub rest_angle: [f64; 2],
}

impl Encoders {
    /// Not reversed, powered up at angle 0.
    pub const fn new(counts_per_rev: [u32; 2]) -> Self {
        Self {
            counts_per_rev,
            reversed: [false; 2],
            rest_angle: [0.0; 2],
        }
    }

    /// The counts the counters hold at `angle`, rad ([`count_at`]; saturating at the `i32`
    /// range, far beyond any rig's travel).
    pub fn counts(&self, angle: [f64; 2]) -> [i32; 2] {
        let count = |i: usize| {
            count_at(
                angle[i] - self.rest_angle[i],
                self.counts_per_rev[i],
                self.reversed[i],
            )
        };
        [count(0), count(1)]
    }

    /// The angle a reader of axis `axis` (0 or 1) with these values takes `count` for, rad:
    /// `rest_angle ± count · 2π / counts_per_rev` (minus reversed), the count's edge.
    pub fn angle_at(&self, axis: usize, count: i32) -> f64 {
        let i = axis.min(1);
        let step = TAU / f64::from(self.counts_per_rev[i].max(1));
        let sign = if self.reversed[i] { -1.0 } else { 1.0 };
        self.rest_angle[i] + sign * f64::from(count) * step
    }
}

/// The count a quadrature counter of `counts_per_rev` holds `offset` rad from its zero (counting
/// down for a positive offset if `reversed`): the last line crossed, `floor(±offset / q)`,
/// `q = 2π / counts_per_rev` (saturating at the `i32` range; NaN reads 0).
///
/// ```
/// use twinrotor_plant::encoders::count_at;
///
/// let q = core::f64::consts::TAU / 4096.0;
/// assert_eq!(count_at(0.0, 4096, false), 0);
/// assert_eq!(count_at(0.99 * q, 4096, false), 0);
/// assert_eq!(count_at(-0.01 * q, 4096, false), -1);
/// assert_eq!(count_at(-0.01 * q, 4096, true), 0);
/// ```
pub fn count_at(offset: f64, counts_per_rev: u32, reversed: bool) -> i32 {
    let counted = offset / TAU * f64::from(counts_per_rev);
    libm::floor(if reversed { -counted } else { counted }) as i32
}

/// A dead band of `width` on `command`: zero within `±width`, reduced by `width` beyond (a
/// motor that does not turn below a threshold). A zero width returns `command` unchanged, bit
/// for bit.
///
/// ```
/// use twinrotor_plant::encoders::dead_band;
///
/// assert_eq!(dead_band(0.5, 1.0), 0.0);
/// assert_eq!(dead_band(-3.0, 1.0), -2.0);
/// assert_eq!(dead_band(-3.0, 0.0), -3.0);
/// ```
#[inline]
pub fn dead_band(command: f64, width: f64) -> f64 {
    if width == 0.0 {
        command
    } else if command > width {
        command - width
    } else if command < -width {
        command + width
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_hold_the_last_line_crossed() {
        let encoders = Encoders::new([4096, 8192]);
        let step = TAU / 4096.0;
        let pitch = |angle: f64| encoders.counts([angle, 0.0])[0];
        assert_eq!(pitch(0.0), 0);
        assert_eq!(pitch(0.49 * step), 0);
        assert_eq!(pitch(0.99 * step), 0);
        assert_eq!(pitch(1.01 * step), 1);
        assert_eq!(pitch(-0.5 * step), -1);
        assert_eq!(pitch(-1.5 * step), -2);
        assert_eq!(encoders.counts([0.0, TAU]), [0, 8192]);
        // Read back, the count is the edge below: within one count.
        for k in -2000..2000 {
            let angle = f64::from(k) * 0.37 * step;
            let read = encoders.angle_at(0, pitch(angle));
            assert!(read <= angle && angle - read < step, "{angle}: {read}");
        }
    }
}
