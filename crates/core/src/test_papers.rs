//! The papers' rigs for this crate's unit tests, typed here because the unit tests cannot link
//! the rig crate that reads `rigs/` (it depends on this one). Nothing outside the unit tests
//! sees them; the papers' results are checked from `rigs/` itself (the workspace's `tests/`,
//! doctests through `twinrotor_rig::papers`). A drift from the files changes no unit test's
//! meaning: each tests a law on a plausible rig.

use crate::Plausibility;
use crate::antiwindup::{AntiWindup, Limits};
use crate::dilqr::{DilqrConfig, PlaneGains};
use crate::fuzzy::{AxisConfig, FuzzyConfig};
use crate::lqr::LqrPidConfig;
use crate::pid::{CrossCoupledPidConfig, PidGains};
use twinrotor_plant::{Encoders, Stops, TrasCoupling, TrasParams, TrmsParams};

/// `π/2 + 0.5` rad: the beam's range between hanging down and standing up, with a margin.
const BEAM_HALF_RANGE: f32 = core::f32::consts::FRAC_PI_2 + 0.5;

/// `[plausibility]` of the Taskin rig (angles and rates only; the hold is the default).
pub const TRMS_PLAUSIBILITY: Plausibility =
    Plausibility::symmetric([BEAM_HALF_RANGE, 8.0 * core::f32::consts::PI], [50.0; 2]);

/// `[plausibility]` of the INTECO rig.
pub const TRAS_PLAUSIBILITY: Plausibility =
    Plausibility::symmetric([2.0 * core::f32::consts::PI, BEAM_HALF_RANGE], [25.0; 2]);

/// `[lqr] k` of the Taskin rig ((a.14)).
pub const TASKIN_K: [[f32; 6]; 2] = [
    [18.9, 1.98, 7.49, 1.53, 7.03, 0.77],
    [-2.22, 19.4, -0.45, 11.9, -0.77, 7.03],
];

/// The (a.12) feed-forward gain of the Taskin rig, V (`m g l_cm / K_pp` in `f64`).
pub const TASKIN_FF_GAIN: f32 = (1.3872f64 * 9.81 * 0.1857 / 0.2041) as f32;

/// `[actuator] limits` of the Taskin rig, V.
pub const TRMS_LIMITS: [Limits; 2] = [Limits::symmetric(24.0), Limits::symmetric(15.0)];

/// `[lqr] integral_limits` of the Taskin rig, V.
pub const TASKIN_INTEGRAL_LIMITS: [Limits; 2] = [Limits::symmetric(48.0), Limits::symmetric(30.0)];

/// `[lqr]` of the Taskin rig.
pub const TASKIN_LQR: LqrPidConfig = LqrPidConfig {
    k: TASKIN_K,
    ff_gain: TASKIN_FF_GAIN,
    limits: TRMS_LIMITS,
    anti_windup: AntiWindup::None,
    integral_limits: TASKIN_INTEGRAL_LIMITS,
    plausibility: TRMS_PLAUSIBILITY,
};

/// One axis of `[fuzzy]` (Table 3) within `±limit` V.
const fn taskin_axis(limit: f32) -> AxisConfig {
    AxisConfig {
        sf_lambda: 1.0 / 3.0,
        sf_rate: 1.0 / 40.0,
        sf_error: 9.0 / 10.0,
        sf_output: 4000.0,
        alpha: 2.0,
        limits: [-limit, limit],
    }
}

/// `[fuzzy]` of the Taskin rig.
pub const TASKIN_FUZZY: FuzzyConfig = FuzzyConfig {
    axes: [taskin_axis(24.0), taskin_axis(15.0)],
    plausibility: TRMS_PLAUSIBILITY,
};

/// `[ccpid] integral_limits` of the INTECO rig.
pub const TRAS_PID_INTEGRAL_LIMITS: [Limits; 2] = [Limits::symmetric(2.5); 2];

/// `[ccpid]` of the INTECO rig.
pub const TRAS_CCPID: CrossCoupledPidConfig = CrossCoupledPidConfig {
    own: [
        PidGains {
            kp: 3.4593735,
            ki: 1.1804125,
            kd: 1.5561491,
            tf: 0.05,
        },
        PidGains {
            kp: 0.62598854,
            ki: 0.56328017,
            kd: 0.7059341,
            tf: 0.05,
        },
    ],
    cross: [
        PidGains {
            kp: 0.015817152,
            ki: 0.0,
            kd: 0.0,
            tf: 0.05,
        },
        PidGains {
            kp: 0.15054698,
            ki: 0.0,
            kd: 0.0,
            tf: 0.05,
        },
    ],
    limits: [Limits::UNIT; 2],
    anti_windup: AntiWindup::tracking_time(1.0),
    integral_limits: TRAS_PID_INTEGRAL_LIMITS,
    plausibility: TRAS_PLAUSIBILITY,
};

/// `[dilqr] integral_limits` of the INTECO rig.
pub const TRAS_DILQR_INTEGRAL_LIMITS: [Limits; 2] = [Limits::symmetric(250.0); 2];

/// `[dilqr]` of the INTECO rig around designed `planes`.
pub const fn tras_dilqr(planes: [PlaneGains; 2]) -> DilqrConfig {
    DilqrConfig {
        planes,
        limits: [Limits::UNIT; 2],
        anti_windup: AntiWindup::BackCalculation { gain: 1.0 },
        integral_limits: TRAS_DILQR_INTEGRAL_LIMITS,
        plausibility: TRAS_PLAUSIBILITY,
    }
}

// The plant crate's own fixture, one copy for both crates' unit tests.
#[path = "../../plant/src/test_papers.rs"]
mod plant;
pub use plant::{inteco_plant, taskin_plant};
