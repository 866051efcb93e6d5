//! The angle a quadrature counter reports: the simulator's `--quantise` and the sensor model of
//! `identify` (docs/identification.md §Sensor model).
//!
//! A quadrature counter changes its count when the shaft crosses a line of the disc, so
//! between two lines it holds the count of the last line crossed: the reported angle is the
//! edge *below* the true angle in the counting direction. With the count's zero at the
//! power-up position `θ_rest` (`[encoder] rest_angle`) and `q = 2π / counts_per_rev`, an
//! encoder counting up with the angle reports
//!
//! ```text
//! θ_reported = θ_rest + q · floor((θ − θ_rest) / q)
//! ```
//!
//! and a reversed one (`[encoder] reversed`), which counts up as the angle falls,
//! `θ_rest − q · floor((θ_rest − θ) / q)`. The power-up position is taken to lie on a line
//! (the count's edge), so the reported angle is always within one count of the true one, on
//! the side the counter came from: on average `q/2` below it (above it, reversed).
//!
//! This is the simulator's ideal-sensor quantiser. The firmware path (`run --sensor encoder`,
//! PIL, HIL, `sim-board`) counts through the plant crate's `Encoders::counts`, which rounds to
//! the nearest count; [`Rounding::Nearest`] describes those readings.

use core::f64::consts::TAU;

use twinrotor_plant::Encoders;

/// How a counter turns an angle into a count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rounding {
    /// A quadrature counter: the edge below the angle in the counting direction.
    Truncate,
    /// To the nearest count (the plant crate's `Encoders::counts`).
    Nearest,
}

/// One axis' counter: resolution, direction, zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Counter {
    /// One count, rad.
    pub step: f64,
    /// Counts down for a positive angle.
    pub reversed: bool,
    /// The angle where the count is 0, rad.
    pub rest_angle: f64,
}

impl Counter {
    /// The counter of `axis` (0 or 1) of `encoders`.
    pub fn of(encoders: &Encoders, axis: usize) -> Self {
        Self {
            step: TAU / f64::from(encoders.counts_per_rev[axis]),
            reversed: encoders.reversed[axis],
            rest_angle: encoders.rest_angle[axis],
        }
    }

    /// `+1` counting up with the angle, `−1` reversed.
    fn sign(&self) -> f64 {
        if self.reversed { -1.0 } else { 1.0 }
    }

    /// The angle reported at the true angle `angle`, rad.
    ///
    /// ```
    /// use twinrotor_sim::counter::{Counter, Rounding};
    ///
    /// let c = Counter { step: 0.01, reversed: false, rest_angle: 0.005 };
    /// // Just below the line at 0.025 the counter still holds the line at 0.015.
    /// assert!((c.read(0.0249, Rounding::Truncate) - 0.015).abs() < 1e-12);
    /// assert!((c.read(0.0249, Rounding::Nearest) - 0.025).abs() < 1e-12);
    /// // Below the zero it counts −1, −2, …: still the edge below.
    /// assert!((c.read(0.001, Rounding::Truncate) - -0.005).abs() < 1e-12);
    /// // Reversed, the edge below in its counting direction is above the angle.
    /// let r = Counter { reversed: true, ..c };
    /// assert!((r.read(0.0249, Rounding::Truncate) - 0.025).abs() < 1e-12);
    /// ```
    pub fn read(&self, angle: f64, rounding: Rounding) -> f64 {
        let counted = self.sign() * (angle - self.rest_angle) / self.step;
        let count = match rounding {
            Rounding::Truncate => counted.floor(),
            Rounding::Nearest => counted.round(),
        };
        self.rest_angle + self.sign() * count * self.step
    }

    /// The mean of `reported − true` over angles spread across a count: `−q/2` for a counter
    /// counting up, `+q/2` reversed, 0 rounding.
    pub fn mean_offset(&self, rounding: Rounding) -> f64 {
        match rounding {
            Rounding::Truncate => -0.5 * self.sign() * self.step,
            Rounding::Nearest => 0.0,
        }
    }

    /// Whether `reading` is (within `tolerance` counts) an angle this counter can report.
    pub fn on_grid(&self, reading: f64, tolerance: f64) -> bool {
        let counts = (reading - self.rest_angle) / self.step;
        (counts - counts.round()).abs() <= tolerance
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_counter_reports_the_edge_below_and_stays_within_one_count() {
        let encoders = Encoders {
            counts_per_rev: [4096, 8192],
            reversed: [false, true],
            rest_angle: [-0.6, 0.3],
        };
        for axis in 0..2 {
            let c = Counter::of(&encoders, axis);
            assert!((c.step - TAU / f64::from(encoders.counts_per_rev[axis])).abs() < 1e-18);
            // At the power-up position the count is 0: the reading is the rest angle.
            assert_eq!(c.read(c.rest_angle, Rounding::Truncate), c.rest_angle);
            let mut sum = 0.0;
            let n = 10_000;
            for k in 0..n {
                let angle = -2.0 + 4.0 * f64::from(k) / f64::from(n);
                let reading = c.read(angle, Rounding::Truncate);
                let error = reading - angle;
                // Up-counting: below the angle by at most a count; reversed: above (an angle
                // a rounding below an edge reads the count below it).
                let (lo, hi) = if c.reversed {
                    (0.0, c.step)
                } else {
                    (-c.step, 0.0)
                };
                assert!(
                    (lo - 1e-12..=hi + 1e-12).contains(&error),
                    "{angle}: {error}"
                );
                assert!(c.on_grid(reading, 1e-6));
                sum += error;
            }
            let mean = sum / f64::from(n);
            assert!((mean - c.mean_offset(Rounding::Truncate)).abs() < 0.01 * c.step);
        }
    }

    #[test]
    fn rounding_matches_the_plant_encoders() {
        let mut encoders = Encoders::new([4096, 8192]);
        encoders.rest_angle = [-0.6, 0.2];
        encoders.reversed = [true, false];
        for k in 0..1000 {
            let angle = [-1.0 + 0.00213 * f64::from(k), 3.0 - 0.0071 * f64::from(k)];
            let counts = encoders.counts(angle);
            for axis in 0..2 {
                let c = Counter::of(&encoders, axis);
                let sign = if encoders.reversed[axis] { -1.0 } else { 1.0 };
                let from_counts = c.rest_angle + sign * f64::from(counts[axis]) * c.step;
                assert!((c.read(angle[axis], Rounding::Nearest) - from_counts).abs() < 1e-12);
            }
        }
    }
}
