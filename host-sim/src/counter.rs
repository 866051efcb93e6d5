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
//! This is one counter model for every path: the count is the plant crate's
//! `twinrotor_plant::encoders::count_at`, which the firmware path (`run --sensor encoder`, PIL,
//! HIL, `sim-board`) counts with too, and the reading is the count's angle as the firmware
//! reads it back (`Encoders::angle_at`).

use core::f64::consts::TAU;

use twinrotor_plant::Encoders;
use twinrotor_plant::encoders::count_at;

/// One axis' counter: resolution, direction, zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Counter {
    /// Its axis' encoders (the rig's).
    encoders: Encoders,
    /// 0 or 1.
    axis: usize,
}

impl Counter {
    /// The counter of `axis` (0 or 1) of `encoders`.
    pub fn of(encoders: &Encoders, axis: usize) -> Self {
        Self {
            encoders: *encoders,
            axis: axis.min(1),
        }
    }

    /// One count, rad.
    pub fn step(&self) -> f64 {
        TAU / f64::from(self.encoders.counts_per_rev[self.axis].max(1))
    }

    /// Whether it counts down for a positive angle.
    pub fn reversed(&self) -> bool {
        self.encoders.reversed[self.axis]
    }

    /// The angle where the count is 0, rad.
    pub fn rest_angle(&self) -> f64 {
        self.encoders.rest_angle[self.axis]
    }

    /// `+1` counting up with the angle, `−1` reversed.
    fn sign(&self) -> f64 {
        if self.reversed() { -1.0 } else { 1.0 }
    }

    /// The angle reported at the true angle `angle`, rad.
    ///
    /// ```
    /// use twinrotor_plant::Encoders;
    /// use twinrotor_sim::counter::Counter;
    ///
    /// let q = core::f64::consts::TAU / 4096.0;
    /// let mut encoders = Encoders::new([4096, 4096]);
    /// encoders.rest_angle = [0.005, 0.0];
    /// let c = Counter::of(&encoders, 0);
    /// // Just below the line at 0.005 + 3 q the counter still holds the line at 0.005 + 2 q.
    /// assert!((c.read(0.005 + 2.99 * q) - (0.005 + 2.0 * q)).abs() < 1e-12);
    /// // Below the zero it counts −1, −2, …: still the edge below.
    /// assert!((c.read(0.005 - 0.5 * q) - (0.005 - q)).abs() < 1e-12);
    /// // Reversed, the edge below in its counting direction is above the angle.
    /// encoders.reversed = [true, false];
    /// let r = Counter::of(&encoders, 0);
    /// assert!((r.read(0.005 + 2.99 * q) - (0.005 + 3.0 * q)).abs() < 1e-12);
    /// ```
    pub fn read(&self, angle: f64) -> f64 {
        let i = self.axis;
        let count = count_at(
            angle - self.rest_angle(),
            self.encoders.counts_per_rev[i],
            self.reversed(),
        );
        self.encoders.angle_at(i, count)
    }

    /// The mean of `reported − true` over angles spread across a count: `−q/2` for a counter
    /// counting up, `+q/2` reversed.
    pub fn mean_offset(&self) -> f64 {
        -0.5 * self.sign() * self.step()
    }

    /// Whether `reading` is (within `tolerance` counts) an angle this counter can report.
    pub fn on_grid(&self, reading: f64, tolerance: f64) -> bool {
        let counts = (reading - self.rest_angle()) / self.step();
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
            assert!((c.step() - TAU / f64::from(encoders.counts_per_rev[axis])).abs() < 1e-18);
            // At the power-up position the count is 0: the reading is the rest angle.
            assert_eq!(c.read(c.rest_angle()), c.rest_angle());
            let mut sum = 0.0;
            let n = 10_000;
            for k in 0..n {
                let angle = -2.0 + 4.0 * f64::from(k) / f64::from(n);
                let reading = c.read(angle);
                let error = reading - angle;
                // Up-counting: below the angle by at most a count; reversed: above (an angle
                // a rounding below an edge reads the count below it).
                let (lo, hi) = if c.reversed() {
                    (0.0, c.step())
                } else {
                    (-c.step(), 0.0)
                };
                assert!(
                    (lo - 1e-12..=hi + 1e-12).contains(&error),
                    "{angle}: {error}"
                );
                assert!(c.on_grid(reading, 1e-6));
                sum += error;
            }
            let mean = sum / f64::from(n);
            assert!((mean - c.mean_offset()).abs() < 0.01 * c.step());
        }
    }

    /// The reading is the angle the firmware takes the plant's counts for, bit for bit.
    #[test]
    fn readings_are_the_plant_encoders_counts_read_back() {
        let mut encoders = Encoders::new([4096, 8192]);
        encoders.rest_angle = [-0.6, 0.2];
        encoders.reversed = [true, false];
        for k in 0..1000 {
            let angle = [-1.0 + 0.00213 * f64::from(k), 3.0 - 0.0071 * f64::from(k)];
            let counts = encoders.counts(angle);
            for axis in 0..2 {
                let c = Counter::of(&encoders, axis);
                assert_eq!(
                    c.read(angle[axis]).to_bits(),
                    encoders.angle_at(axis, counts[axis]).to_bits()
                );
            }
        }
    }
}
