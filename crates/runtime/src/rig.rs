//! What the firmware knows about each rig: control period, encoders, actuator limits, and the
//! plausibility limits of the control loop.

use core::num::NonZeroU32;

use twinrotor_core::Plausibility;
use twinrotor_core::hw::{EncoderAngle, EncoderConfig, EncoderPair, QuadratureCounter, RateFilter};

/// The constants of one rig.
///
/// ```
/// use twinrotor_runtime::{Latch, Rig, TRMS};
///
/// assert!(TRMS.rate_filter().is_some());
/// // A negative time constant is no filter, so no encoders either.
/// let broken = Rig { rate_time_constant_s: -0.02, ..TRMS };
/// assert!(broken.rate_filter().is_none());
/// assert!(broken.encoders(Latch::default(), Latch::default()).is_none());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rig {
    /// Control period, s.
    pub period_s: f32,
    /// The same period in µs, as announced in `Hello`.
    pub period_us: u32,
    /// Encoder counts per revolution (after ×4 decoding), axis order of the controller.
    pub counts_per_rev: [NonZeroU32; 2],
    /// Time constant of the encoder rate filter, s (see [`RateFilter`]).
    pub rate_time_constant_s: f32,
    /// The angles, rates and references the rig can produce; others latch a fault.
    pub plausibility: Plausibility,
    /// Largest plausible angle change per period, rad; a larger one latches a fault.
    pub max_angle_step: [f32; 2],
    /// Actuator limits, command units (a command at the limit is reported as saturated).
    pub limits: [f32; 2],
}

// Only called in the constants below: a zero is a compile error, never a run-time panic.
#[expect(clippy::panic, reason = "evaluated at compile time only")]
const fn cpr(n: u32) -> NonZeroU32 {
    match NonZeroU32::new(n) {
        Some(n) => n,
        None => panic!("counts per revolution must be positive"),
    }
}

/// TRMS / Quanser 2-DOF helicopter (Taskin 2014): 1 ms, pitch 4096 and yaw 8192 counts/rev,
/// ±24 V / ±15 V.
///
/// ```
/// use twinrotor_runtime::TRMS;
///
/// assert_eq!((TRMS.period_us, TRMS.limits), (1_000, [24.0, 15.0]));
/// assert_eq!(TRMS.counts_per_rev.map(|c| c.get()), [4096, 8192]);
/// ```
pub const TRMS: Rig = Rig {
    period_s: 0.001,
    period_us: 1_000,
    counts_per_rev: [cpr(4096), cpr(8192)],
    // 20 ms: smooths the one-count steps of the raw difference without lagging the loop
    // (measured: docs/rig-file.md §The other tables).
    rate_time_constant_s: 0.02,
    plausibility: Plausibility::TRMS,
    // 0.1 rad per 1 ms = 100 rad/s, far above any motion of the rig.
    max_angle_step: [0.1, 0.1],
    limits: [24.0, 15.0],
};

/// INTECO TRAS (Al-Haddad & Wahid): 10 ms, 4096 counts/rev on both planes, normalised `[-1, 1]`.
///
/// ```
/// use twinrotor_runtime::TRAS;
///
/// assert_eq!((TRAS.period_us, TRAS.limits), (10_000, [1.0, 1.0]));
/// // 0.5 rad per 10 ms: the largest plausible angle step, 50 rad/s.
/// assert_eq!(TRAS.max_angle_step, [0.5, 0.5]);
/// ```
pub const TRAS: Rig = Rig {
    period_s: 0.01,
    period_us: 10_000,
    counts_per_rev: [cpr(4096), cpr(4096)],
    // The DILQRC ignores measured rates (its observers estimate them); the CCPIDC uses them.
    rate_time_constant_s: 0.02,
    plausibility: Plausibility::TRAS,
    // 0.5 rad per 10 ms = 50 rad/s; the 0.2 rad output-disturbance step still passes.
    max_angle_step: [0.5, 0.5],
    limits: [1.0, 1.0],
};

impl Rig {
    /// The rate filter of this rig, `None` if its period or time constant is invalid (see
    /// [`RateFilter::new`]).
    pub const fn rate_filter(&self) -> Option<RateFilter> {
        RateFilter::new(self.period_s, self.rate_time_constant_s)
    }

    /// Both encoders of this rig over two counters, zeroed at their first read (the rig at rest
    /// at angle 0), with the rig's rate filter; `None` if the rate filter constants are
    /// invalid.
    pub fn encoders<A, B, E>(&self, first: A, second: B) -> Option<EncoderPair<A, B>>
    where
        A: QuadratureCounter<Error = E>,
        B: QuadratureCounter<Error = E>,
    {
        let [c0, c1] = self.counts_per_rev;
        Some(EncoderPair::new(
            EncoderAngle::new(first, EncoderConfig::new(c0)),
            EncoderAngle::new(second, EncoderConfig::new(c1)),
            self.rate_filter()?,
        ))
    }
}

/// Compile-time check of both rigs' rate filter parameters.
const _: () = {
    assert!(TRMS.rate_filter().is_some());
    assert!(TRAS.rate_filter().is_some());
};
