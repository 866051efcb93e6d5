//! The rotors' lag behind their command: a first-order lag per motor, and the plant step that
//! carries it.
//!
//! A real rotor does not reach its thrust the instant its command changes: the motor and its
//! rotor are a first-order lag of time constant `τ` (INTECO's TRMS model has one; tens of ms to
//! about a second). The papers' models have none (`τ = 0`). The lag's state, the *drive*, is
//! what the motors deliver now, in command units; it follows `sat(u + d)`:
//!
//! ```text
//! τ v̇ = sat(u + d) − v
//! ```
//!
//! and the plant's torques act on `db(v)` (the dead band after the lag: friction acts on the
//! turning rotor). The TRAS's rotor-speed states stay as they are: the lag is in front of them
//! (the drive electronics and the motor's electrical time constant).
//!
//! Over one RK4 step of length `h` the command is held, so the lag has an exact solution; the
//! step holds the drive's *mean* over the step, `v̄ = s + (v₀ − s) φ(h/τ)` with
//! `φ(r) = (1 − e^{−r}) / r` and `s = sat(u + d)`. The mean keeps the impulse the rotor
//! delivers exact whatever `τ/h`, and `v̄` is continuous in `τ` down to `τ = 0` (where it is
//! `s`): a fit can start a lag at 0 and move it (a point value at the step's start would jump
//! between `τ = 0` and `τ = 0⁺`). With no lag on either motor [`Motors::step`] is
//! [`step_zoh`] itself, bit for bit.

use crate::model::{Plant, step_zoh};

/// The drive of each motor: what it delivers now, command units (the state of its lag).
///
/// ```
/// use twinrotor_plant::{Motors, Plant, Trms, TrmsParams};
///
/// // A 50 ms lag on the pitch motor: after one 1 ms period at 10 V the drive is
/// // 10 (1 − e^{−1/50}) V; without a lag (yaw) it is the command at once.
/// let p = TrmsParams { motor_lag: [0.05, 0.0], ..twinrotor_rig::papers::taskin_plant() };
/// let trms = Trms::new(p);
/// let mut motors = Motors::AT_REST;
/// let x = motors.step(&trms, &trms.at_rest([0.0; 2]), &[10.0, 3.0], &[0.0; 2], 1e-3, 1);
/// let expected = 10.0 * (1.0 - (-1e-3f64 / 0.05).exp());
/// assert!((motors.drive()[0] - expected).abs() < 1e-12);
/// assert_eq!(motors.drive()[1], 3.0);
/// assert!(x[2] < 0.0); // 0.2 V of pitch drive does not hold the beam
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motors {
    drive: [f64; 2],
}

impl Motors {
    /// Both motors off: no drive (the papers' runs start here).
    pub const AT_REST: Self = Self { drive: [0.0; 2] };

    /// The drive of each motor, command units.
    pub fn drive(&self) -> [f64; 2] {
        self.drive
    }

    /// Advance `plant` from `x` over one control period `dt` with the command `u` and input
    /// disturbance `d` held, in `substeps` RK4 steps (0 is 1), each followed by the plant's
    /// stops, the motors following the command through the plant's
    /// [`motor_lag`](Plant::motor_lag). Without a lag: [`step_zoh`], and the drive is the
    /// saturated command.
    pub fn step<const N: usize, P: Plant<N>>(
        &mut self,
        plant: &P,
        x: &[f64; N],
        u: &[f64; 2],
        d: &[f64; 2],
        dt: f64,
        substeps: u32,
    ) -> [f64; N] {
        let lag = plant.motor_lag();
        let target = plant.saturated(u, d);
        if lag == [0.0; 2] {
            self.drive = target;
            return step_zoh(plant, x, u, d, dt, substeps);
        }
        let n = substeps.max(1);
        let h = dt / f64::from(n);
        // Every substep has the same length: its exponentials once per period.
        let lags = lag.map(|tau| LagStep::over(tau, h));
        let mut x = *x;
        for _ in 0..n {
            let mean = [0, 1].map(|i| lags[i].mean(self.drive[i], target[i]));
            x = plant.at_stops(plant.rk4_step(&x, &mean, &[0.0; 2], h));
            self.drive = [0, 1].map(|i| lags[i].end(self.drive[i], target[i]));
        }
        x
    }
}

/// One step of `h` s through a lag of time constant `τ`: the weights of the drive's start in
/// its mean over the step and at the step's end (`None`: no lag, the drive is the target).
#[derive(Clone, Copy, Debug)]
struct LagStep(Option<(f64, f64)>);

impl LagStep {
    fn over(tau: f64, h: f64) -> Self {
        Self((tau > 0.0).then(|| {
            let r = h / tau;
            // (1 − e^{−r}) / r, with expm1 for accuracy at small r.
            (-libm::expm1(-r) / r, libm::exp(-h / tau))
        }))
    }

    /// The drive's mean over the step from `drive` towards `target`.
    fn mean(self, drive: f64, target: f64) -> f64 {
        self.0
            .map_or(target, |(phi, _)| target + (drive - target) * phi)
    }

    /// The drive at the step's end from `drive` towards `target`.
    fn end(self, drive: f64, target: f64) -> f64 {
        self.0
            .map_or(target, |(_, decay)| target + (drive - target) * decay)
    }
}

/// The drive after `h` s from `drive` towards `target` with time constant `tau` (0: `target`).
///
/// ```
/// use twinrotor_plant::motors::drive_after;
///
/// assert_eq!(drive_after(0.0, 1.0, 0.0, 0.01), 1.0);
/// // One time constant: 1 − 1/e of the way.
/// assert!((drive_after(0.0, 1.0, 0.1, 0.1) - (1.0 - (-1.0f64).exp())).abs() < 1e-15);
/// ```
pub fn drive_after(drive: f64, target: f64, tau: f64, h: f64) -> f64 {
    LagStep::over(tau, h).end(drive, target)
}

/// The drive's mean over `h` s from `drive` towards `target` with time constant `tau`:
/// `target + (drive − target) (1 − e^{−h/τ}) τ/h` (0: `target`).
///
/// ```
/// use twinrotor_plant::motors::mean_drive;
///
/// assert_eq!(mean_drive(0.0, 1.0, 0.0, 0.01), 1.0);
/// // A lag much longer than the step: the drive barely moves, its mean is half its move.
/// let m = mean_drive(0.0, 1.0, 1e3, 1e-3);
/// assert!((m - 0.5e-6).abs() < 1e-12);
/// // Continuous at τ → 0.
/// assert!((mean_drive(0.0, 1.0, 1e-9, 1e-3) - 1.0).abs() < 1e-5);
/// ```
pub fn mean_drive(drive: f64, target: f64, tau: f64, h: f64) -> f64 {
    LagStep::over(tau, h).mean(drive, target)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Trms, TrmsParams};

    fn lagged(tau: [f64; 2]) -> Trms {
        Trms::new(TrmsParams {
            motor_lag: tau,
            ..crate::test_papers::taskin_plant()
        })
    }

    #[test]
    fn without_a_lag_the_step_is_step_zoh_bit_for_bit() {
        let trms = lagged([0.0; 2]);
        let mut motors = Motors::AT_REST;
        let mut x = [0.1, -0.2, 0.3, 0.4];
        let mut y = x;
        for k in 0..500 {
            let u = [f64::from(k % 7) * 3.0 - 9.0, 40.0 * f64::from(k % 2) - 20.0];
            let d = [0.5, -0.25];
            x = motors.step(&trms, &x, &u, &d, 1e-3, 2);
            y = step_zoh(&trms, &y, &u, &d, 1e-3, 2);
            assert_eq!(x, y);
            assert_eq!(motors.drive(), trms.saturated(&u, &d));
        }
    }

    #[test]
    fn the_drive_is_the_exact_first_order_response_whatever_the_substeps() {
        // A step of 10 V into a 40 ms lag, sampled every 10 ms, in 1 and in 7 substeps.
        let trms = lagged([0.04, 0.0]);
        for substeps in [1, 7] {
            let mut motors = Motors::AT_REST;
            let mut x = trms.at_rest([0.0; 2]);
            for k in 1..=20 {
                x = motors.step(&trms, &x, &[10.0, 0.0], &[0.0; 2], 0.01, substeps);
                let t = f64::from(k) * 0.01;
                let exact = 10.0 * (1.0 - libm::exp(-t / 0.04));
                assert!((motors.drive()[0] - exact).abs() < 1e-12, "{substeps} {t}");
            }
        }
    }

    /// The lag delays the response: the pitch rate after 20 ms at the hover voltage + 5 V is
    /// `K_pp ∫ v dt / J` (no damping, no yaw; gravity balanced at θ = 0), and `∫ v dt` over `T`
    /// of a step of `s` through the lag is `s (T − τ (1 − e^{−T/τ}))`.
    #[test]
    fn the_lag_removes_the_impulse_a_first_order_lag_removes() {
        let p = TrmsParams {
            b_p: 0.0,
            k_yp: 0.0,
            ..crate::test_papers::taskin_plant()
        };
        let (tau, t_end, extra) = (0.01, 0.02, 5.0);
        let hover = p.gravity_voltage(0.0);
        let run = |lag: f64| {
            let trms = Trms::new(TrmsParams {
                motor_lag: [lag, 0.0],
                ..p
            });
            // Start with the drive at hover, so only the extra 5 V is lagged.
            let mut motors = Motors {
                drive: [hover, 0.0],
            };
            let mut x = trms.at_rest([0.0; 2]);
            for _ in 0..20 {
                x = motors.step(&trms, &x, &[hover + extra, 0.0], &[0.0; 2], 1e-3, 1);
            }
            x[2]
        };
        let j = p.inertias(0.0)[0];
        let impulse =
            |lag: f64| extra * (t_end - lag * (1.0 - libm::exp(-t_end / lag))) * p.k_pp / j;
        // The beam rises 2.4 mrad in 20 ms: gravity's cos θ changes by 3e-6 of itself.
        let (fast, slow) = (run(0.0), run(tau));
        assert!((fast - extra * t_end * p.k_pp / j).abs() < 1e-4 * fast);
        assert!(
            (slow - impulse(tau)).abs() < 1e-4 * slow,
            "{slow} {}",
            impulse(tau)
        );
        assert!(slow < 0.6 * fast);
    }

    #[test]
    fn the_mean_drive_is_continuous_and_monotone_in_the_time_constant() {
        let mut last = mean_drive(0.0, 1.0, 0.0, 1e-3);
        for k in 1..=1000 {
            let tau = f64::from(k) * 1e-6;
            let m = mean_drive(0.0, 1.0, tau, 1e-3);
            // At most δτ/h from one τ to the next (|dv̄/dτ| ≤ 1/h).
            assert!(
                m <= last && last - m <= 1.0001e-3,
                "{tau}: {m} after {last}"
            );
            last = m;
        }
    }
}
