//! The input check shared by every controller and by [`ControlLoop`](crate::hw::ControlLoop):
//! which values a rig can physically produce, and what was rejected when one is not.
//!
//! A controller that steps on a value a rig cannot produce (a NaN from a broken sensor, a
//! 1e30 rad angle from a corrupted frame) would carry it in its integrators and observers long
//! after the glitch has passed. [`Plausibility`] holds, per axis, the range of angles and the
//! largest angular rate the rig can produce (and the same for the reference), and
//! [`Plausibility::check`] names the first value outside them as a [`Rejection`].
//!
//! A value inside its range can still be wrong: a burst of 0 rad readings while the beam is at
//! 1 rad. Every controller also runs its measured angles through an [`AngleSlew`], which
//! rejects an angle that moved further since the last accepted one than the rate bound allows.
//!
//! What a controller does with a rejected value is the same for all of them (see
//! [`Controller::rejection`](crate::Controller::rejection)): on a rejected measurement its state
//! is left exactly as it was, and the step returns the last command it computed from accepted
//! inputs (zero before the first one) for at most [`Plausibility::hold_s`], then zero, latched
//! until a reset; on a rejected reference with a good measurement the step runs on the last
//! plausible reference value instead.
//!
//! ```
//! use twinrotor_core::{Implausible, Measurement, Plausibility, Quantity, Reference};
//!
//! let rig = twinrotor_rig::papers::taskin().plausibility();
//! let reference = Reference { angle: [1.0, 1.0], rate: [0.0; 2] };
//! let mut m = Measurement { angle: [0.9, 1.1], rate: [0.5, -0.2] };
//! assert_eq!(rig.check(&reference, &m), Ok(()));
//!
//! m.angle[1] = 1e30; // no yaw encoder reads 1e30 rad
//! let rejection = rig.check(&reference, &m).unwrap_err();
//! assert_eq!(rejection.quantity, Quantity::Angle);
//! assert_eq!((rejection.axis, rejection.value), (1, 1e30));
//! assert_eq!(rejection.kind, Implausible::OutOfRange);
//! assert_eq!(rejection.kind.as_str(), "out of range");
//! ```

use crate::signals::{Measurement, Reference};

/// Which input of a control step a value belongs to.
///
/// ```
/// use twinrotor_core::{Measurement, Quantity, Reference};
///
/// // Both the measured yaw and the reference pitch are bad: the measurement is named, because
/// // it is checked first (the order of `Quantity::ALL`).
/// let rig = twinrotor_rig::papers::taskin().plausibility();
/// let r = Reference { angle: [f32::NAN, 0.0], rate: [0.0; 2] };
/// let m = Measurement { angle: [0.0, f32::INFINITY], rate: [0.0; 2] };
/// assert_eq!(rig.check(&r, &m).unwrap_err().quantity, Quantity::Angle);
/// assert_eq!(Quantity::ALL[2].as_str(), "reference angle");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Quantity {
    /// [`Measurement::angle`], rad.
    Angle,
    /// [`Measurement::rate`], rad/s.
    Rate,
    /// [`Reference::angle`], rad.
    ReferenceAngle,
    /// [`Reference::rate`], rad/s.
    ReferenceRate,
}

impl Quantity {
    /// All four, in the order [`Plausibility::check`] checks them.
    pub const ALL: [Self; 4] = [
        Self::Angle,
        Self::Rate,
        Self::ReferenceAngle,
        Self::ReferenceRate,
    ];

    /// A short name for reports: `"angle"`, `"rate"`, `"reference angle"`, `"reference rate"`.
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Angle => "angle",
            Self::Rate => "rate",
            Self::ReferenceAngle => "reference angle",
            Self::ReferenceRate => "reference rate",
        }
    }
}

/// Why a value was rejected.
///
/// ```
/// use twinrotor_core::{Implausible, Measurement, Reference};
///
/// let rig = twinrotor_rig::papers::inteco().plausibility();
/// let kind = |horizontal| {
///     let m = Measurement { angle: [horizontal, 0.0], rate: [0.0; 2] };
///     rig.check(&Reference::default(), &m).unwrap_err().kind
/// };
/// assert_eq!(kind(f32::NAN), Implausible::NonFinite);
/// assert_eq!(kind(f32::NEG_INFINITY), Implausible::NonFinite);
/// assert_eq!(kind(1e30), Implausible::OutOfRange);
/// assert_eq!(Implausible::Unconfirmed.as_str(), "unconfirmed");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Implausible {
    /// NaN or infinite.
    NonFinite,
    /// Finite, but outside the range the rig can produce.
    OutOfRange,
    /// A measured angle inside its range, but further from the last accepted one than the
    /// rig can move in the time since ([`AngleSlew`]).
    Jump,
    /// A measured angle in reach of the last accepted one only because readings were missing,
    /// and not confirmed by the reading before it ([`AngleSlew`]).
    Unconfirmed,
}

impl Implausible {
    /// A short name for reports: `"non-finite"`, `"out of range"`, `"jump"` or
    /// `"unconfirmed"`.
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::NonFinite => "non-finite",
            Self::OutOfRange => "out of range",
            Self::Jump => "jump",
            Self::Unconfirmed => "unconfirmed",
        }
    }
}

/// The first implausible input of a step: which one, on which axis, its value and why.
///
/// ```
/// use twinrotor_core::{Implausible, Measurement, Quantity, Reference, Rejection};
///
/// let rig = twinrotor_rig::papers::taskin().plausibility();
/// let m = Measurement { angle: [0.0; 2], rate: [0.0, -1e6] }; // no yaw turns at 1e6 rad/s
/// let rejection = rig.check(&Reference::default(), &m).unwrap_err();
/// let kind = Implausible::OutOfRange;
/// assert_eq!(rejection, Rejection { quantity: Quantity::Rate, axis: 1, value: -1e6, kind });
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Rejection {
    /// Which input.
    pub quantity: Quantity,
    /// Axis index, 0 or 1 (TRMS `[pitch, yaw]`, TRAS `[horizontal, vertical]`).
    pub axis: u8,
    /// The rejected value, as read.
    pub value: f32,
    /// Why it was rejected.
    pub kind: Implausible,
}

/// Which of the four inputs a check looks at: a controller checks only what it uses, so that
/// a NaN in an input it ignores (e.g. the rates, for the DILQRC) does not stop it.
///
/// ```
/// use twinrotor_core::{Inputs, Measurement, Reference};
///
/// // A controller that ignores the rates (the DILQRC) is not stopped by a NaN rate.
/// let rig = twinrotor_rig::papers::inteco().plausibility();
/// let m = Measurement { angle: [0.1, 0.2], rate: [f32::NAN, 0.0] };
/// let r = Reference::default();
/// assert_eq!(rig.check_inputs(&r, &m, Inputs::ANGLES), Ok(()));
/// assert!(rig.check_inputs(&r, &m, Inputs::ALL).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Inputs {
    /// Check [`Measurement::angle`].
    pub angle: bool,
    /// Check [`Measurement::rate`].
    pub rate: bool,
    /// Check [`Reference::angle`].
    pub reference_angle: bool,
    /// Check [`Reference::rate`].
    pub reference_rate: bool,
}

impl Inputs {
    /// All four inputs.
    pub const ALL: Self = Self {
        angle: true,
        rate: true,
        reference_angle: true,
        reference_rate: true,
    };

    /// Measured and reference angles only (controllers that ignore every rate).
    pub const ANGLES: Self = Self {
        angle: true,
        rate: false,
        reference_angle: true,
        reference_rate: false,
    };

    /// Everything but the reference rate (controllers that take the desired rates as 0).
    pub const NO_REFERENCE_RATE: Self = Self {
        reference_rate: false,
        ..Self::ALL
    };

    const fn includes(&self, quantity: Quantity) -> bool {
        match quantity {
            Quantity::Angle => self.angle,
            Quantity::Rate => self.rate,
            Quantity::ReferenceAngle => self.reference_angle,
            Quantity::ReferenceRate => self.reference_rate,
        }
    }
}

/// The values a rig can physically produce, per axis (axis order of [`Measurement`]).
///
/// A value `v` is plausible if it is finite and `lo ≤ v ≤ hi` for its range (angles) or
/// `|v| ≤ max` (rates). A NaN bound makes every value of that input implausible (fail safe); an
/// infinite bound accepts every finite value.
///
/// ```
/// use twinrotor_core::{DEFAULT_HOLD_S, Measurement, Plausibility, Reference};
///
/// let p = Plausibility::symmetric([1.0, 3.0], [10.0, 10.0]);
/// assert_eq!(p.reference_angle, [[-1.0, 1.0], [-3.0, 3.0]]); // the reference's ranges too
/// assert_eq!(p.hold_s, DEFAULT_HOLD_S);
/// let on_bound = Measurement { angle: [1.0, -3.0], rate: [-10.0, 10.0] };
/// assert_eq!(p.check(&Reference::default(), &on_bound), Ok(())); // bounds are inclusive
/// let far = Measurement { angle: [1e30, 0.0], rate: [0.0; 2] };
/// assert!(Plausibility::FINITE.check(&Reference::default(), &far).is_ok());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Plausibility {
    /// Measured angle range `[lo, hi]` per axis, rad.
    pub angle: [[f32; 2]; 2],
    /// Largest measured `|rate|` per axis, rad/s.
    pub rate: [f32; 2],
    /// Reference angle range `[lo, hi]` per axis, rad.
    pub reference_angle: [[f32; 2]; 2],
    /// Largest reference `|rate|` per axis, rad/s.
    pub reference_rate: [f32; 2],
    /// Longest time a controller holds its last command over rejected measurements, s; after
    /// it the command is zero and the fault latches until a reset (see
    /// [`Controller::latched`](crate::Controller::latched)). A NaN or negative hold latches
    /// on the first rejected measurement.
    pub hold_s: f32,
}

/// The default of [`Plausibility::hold_s`], s: short against both papers' rigs, which the worst
/// held command moves little in that time (the figures and the test that checks them:
/// `docs/arming.md §The controllers' hold`). A rig that falls faster needs less.
pub const DEFAULT_HOLD_S: f32 = 0.1;

impl Plausibility {
    /// Accepts every finite value (checks finiteness only).
    pub const FINITE: Self = Self::symmetric([f32::INFINITY; 2], [f32::INFINITY; 2]);

    /// Angles within `±angle[i]` rad and rates within `±rate[i]` rad/s on axis `i`, for the
    /// measurement and the reference alike.
    pub const fn symmetric(angle: [f32; 2], rate: [f32; 2]) -> Self {
        let [a0, a1] = angle;
        let range = [[-a0, a0], [-a1, a1]];
        Self {
            angle: range,
            rate,
            reference_angle: range,
            reference_rate: rate,
            hold_s: DEFAULT_HOLD_S,
        }
    }

    /// Rejected measurements in a row over which a controller at period `dt` (s) holds its
    /// last command: the whole periods in [`hold_s`](Self::hold_s) (0 for a NaN or negative
    /// hold or period; saturates at `u32::MAX`).
    ///
    /// ```
    /// use twinrotor_core::Plausibility;
    ///
    /// assert_eq!(twinrotor_rig::papers::taskin().plausibility().hold_periods(0.001), 100); // 0.1 s at 1 kHz
    /// assert_eq!(twinrotor_rig::papers::inteco().plausibility().hold_periods(0.01), 10); // 0.1 s at 100 Hz
    /// let never = Plausibility { hold_s: f32::NAN, ..twinrotor_rig::papers::taskin().plausibility() };
    /// assert_eq!(never.hold_periods(0.001), 0);
    /// ```
    pub const fn hold_periods(&self, dt: f32) -> u32 {
        // `as` saturates and maps NaN to 0; the small excess absorbs the rounding of a hold
        // that is a whole number of periods (0.1 / 0.001 = 99.99999).
        (self.hold_s / dt * (1.0 + 1e-5)) as u32
    }

    /// Check every input: `Ok` if all eight values are plausible, else the first that is not
    /// (order: [`Quantity::ALL`], axis 0 before axis 1).
    pub fn check(&self, reference: &Reference, measurement: &Measurement) -> Result<(), Rejection> {
        self.check_inputs(reference, measurement, Inputs::ALL)
    }

    /// [`check`](Self::check) restricted to `inputs` (the others are not looked at).
    #[inline]
    pub fn check_inputs(
        &self,
        reference: &Reference,
        measurement: &Measurement,
        inputs: Inputs,
    ) -> Result<(), Rejection> {
        if self.all_plausible(reference, measurement, inputs) {
            Ok(())
        } else {
            self.first_rejection(reference, measurement, inputs)
        }
    }

    /// The fast path of [`check_inputs`](Self::check_inputs), run on every step: `true` only
    /// if every value of `inputs` is plausible. It compares strictly (`lo < v < hi`), so a
    /// value strictly inside its range is finite even if a bound is infinite, and a comparison
    /// with NaN is false; a value exactly on a bound (or under an infinite bound, or a ±∞
    /// value) gets `false` here and is decided by [`first_rejection`](Self::first_rejection).
    /// All comparisons are evaluated and combined with `&`, not one branch per value.
    #[inline(always)]
    pub(crate) fn all_plausible(
        &self,
        reference: &Reference,
        measurement: &Measurement,
        inputs: Inputs,
    ) -> bool {
        (!inputs.angle | strictly_within(measurement.angle, self.angle))
            & (!inputs.rate | strictly_below(measurement.rate, self.rate))
            & (!inputs.reference_angle | strictly_within(reference.angle, self.reference_angle))
            & (!inputs.reference_rate | strictly_below(reference.rate, self.reference_rate))
    }

    /// The first implausible value of `inputs` (the detailed, rarely run part of
    /// [`check_inputs`](Self::check_inputs)); `Ok` if there is none.
    #[cold]
    #[inline(never)]
    fn first_rejection(
        &self,
        reference: &Reference,
        measurement: &Measurement,
        inputs: Inputs,
    ) -> Result<(), Rejection> {
        for quantity in Quantity::ALL {
            if !inputs.includes(quantity) {
                continue;
            }
            let (values, ranges) = match quantity {
                Quantity::Angle => (measurement.angle, self.angle),
                Quantity::Rate => (measurement.rate, self.rate.map(|m| [-m, m])),
                Quantity::ReferenceAngle => (reference.angle, self.reference_angle),
                Quantity::ReferenceRate => (reference.rate, self.reference_rate.map(|m| [-m, m])),
            };
            for (axis, (value, [lo, hi])) in (0u8..).zip(values.into_iter().zip(ranges)) {
                let kind = if !value.is_finite() {
                    Implausible::NonFinite
                } else if lo <= value && value <= hi {
                    continue;
                } else {
                    // Also for a NaN bound: the comparison above fails.
                    Implausible::OutOfRange
                };
                return Err(Rejection {
                    quantity,
                    axis,
                    value,
                    kind,
                });
            }
        }
        Ok(())
    }
}

/// [`Plausibility::all_plausible`] on the IEEE bit patterns of the values: the same verdict
/// for every value and every bound (NaN, ±∞, ±0 and subnormals included), with integer
/// comparisons only (one library call less per comparison on a core without an FPU). The
/// bounds are converted once, when a controller is built.
///
/// A float `x` maps to the integer `key(x)` that orders as the floats do (`bits` for `x ≥ +0`,
/// `bits` with the 31 lower bits flipped for a sign bit set: `−0` is −1, below `+0`, a NaN lies
/// beyond ±∞). `lo < v` is `key(v) > key(lo)` for a non-zero `lo` and `key(v) > 0` for `±0`
/// (so `−0` is not above `±0`); `v < hi` likewise with `key(−0)`. A NaN `v` fails one of the
/// two; a NaN bound is a key nothing passes. `|v| < m` compares the magnitude bits (sign
/// cleared) with `bits(m)` for `m > 0`, and with 0 (nothing passes) otherwise.
///
/// A range `key(lo) < k < key(hi)` is kept as its first passing key and the number of passing
/// keys ([`KeyRange`]), so that it is one unsigned comparison of `k − first` with the count
/// (one comparison and branch less per value than two signed ones).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct PlausibleBits {
    angle: [KeyRange; 2],
    rate: [i32; 2],
    reference_angle: [KeyRange; 2],
    reference_rate: [i32; 2],
}

/// The keys `k` with `lower < k < upper`: `k − first` (wrapping) is below `count` exactly for
/// them (`count` 0: none).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct KeyRange {
    first: i32,
    count: u32,
}

impl KeyRange {
    /// The keys strictly between `lower` and `upper`.
    const fn between(lower: i32, upper: i32) -> Self {
        let count = upper as i64 - lower as i64 - 1;
        Self {
            first: lower.wrapping_add(1),
            // At most 2³² − 2 (`lower` = i32::MIN, `upper` = i32::MAX).
            count: if count > 0 { count as u32 } else { 0 },
        }
    }

    /// `lower < k < upper`.
    #[inline(always)]
    const fn holds(self, k: i32) -> bool {
        (k.wrapping_sub(self.first) as u32) < self.count
    }
}

/// The ordering key of a float's bits (see [`PlausibleBits`]).
#[inline(always)]
const fn key(bits: u32) -> i32 {
    let signed = bits as i32;
    signed ^ (((signed >> 31) as u32) >> 1) as i32
}

/// The key `v` must exceed for `lo < v`.
const fn lower_key(lo: f32) -> i32 {
    if lo.is_nan() {
        i32::MAX
    } else if lo == 0.0 {
        0
    } else {
        key(lo.to_bits())
    }
}

/// The key `v` must stay below for `v < hi`.
const fn upper_key(hi: f32) -> i32 {
    if hi.is_nan() {
        i32::MIN
    } else if hi == 0.0 {
        -1
    } else {
        key(hi.to_bits())
    }
}

/// The magnitude bits `|v|` must stay below for `|v| < max`.
const fn magnitude_key(max: f32) -> i32 {
    if max > 0.0 { max.to_bits() as i32 } else { 0 }
}

impl PlausibleBits {
    /// The keys of `plausibility`'s bounds.
    pub(crate) const fn new(plausibility: &Plausibility) -> Self {
        const fn range([lo, hi]: [f32; 2]) -> KeyRange {
            KeyRange::between(lower_key(lo), upper_key(hi))
        }
        let [a0, a1] = plausibility.angle;
        let [r0, r1] = plausibility.rate;
        let [ra0, ra1] = plausibility.reference_angle;
        let [rr0, rr1] = plausibility.reference_rate;
        Self {
            angle: [range(a0), range(a1)],
            rate: [magnitude_key(r0), magnitude_key(r1)],
            reference_angle: [range(ra0), range(ra1)],
            reference_rate: [magnitude_key(rr0), magnitude_key(rr1)],
        }
    }

    /// [`Plausibility::all_plausible`] of the plausibility these keys were built from.
    #[inline(always)]
    pub(crate) fn all_plausible(
        &self,
        reference: &Reference,
        measurement: &Measurement,
        inputs: Inputs,
    ) -> bool {
        (!inputs.angle | keys_within(measurement.angle, self.angle))
            & (!inputs.rate | magnitudes_below(measurement.rate, self.rate))
            & (!inputs.reference_angle | keys_within(reference.angle, self.reference_angle))
            & (!inputs.reference_rate | magnitudes_below(reference.rate, self.reference_rate))
    }
}

/// [`strictly_within`] on keys.
#[inline(always)]
fn keys_within(values: [f32; 2], ranges: [KeyRange; 2]) -> bool {
    let [v0, v1] = values.map(|v| key(v.to_bits()));
    let [r0, r1] = ranges;
    r0.holds(v0) & r1.holds(v1)
}

/// [`strictly_below`] on magnitude bits.
#[inline(always)]
fn magnitudes_below(values: [f32; 2], max: [i32; 2]) -> bool {
    let [v0, v1] = values.map(|v| (v.to_bits() & 0x7FFF_FFFF) as i32);
    let [m0, m1] = max;
    (v0 < m0) & (v1 < m1)
}

/// Both values strictly inside their `(lo, hi)`.
#[inline(always)]
fn strictly_within(values: [f32; 2], ranges: [[f32; 2]; 2]) -> bool {
    let [v0, v1] = values;
    let [[lo0, hi0], [lo1, hi1]] = ranges;
    (lo0 < v0) & (v0 < hi0) & (lo1 < v1) & (v1 < hi1)
}

/// Both `|value| < max`.
#[inline(always)]
fn strictly_below(values: [f32; 2], max: [f32; 2]) -> bool {
    let [v0, v1] = values;
    let [m0, m1] = max;
    (v0.abs() < m0) & (v1.abs() < m1)
}

/// Whether a core has no FPU (ARM without the hard-float ABI: every `f32` operation is a library
/// call): [`in_reach`] then tries its integer test first.
const SOFT_FLOAT: bool = cfg!(all(target_arch = "arm", not(target_abi = "eabihf")));

/// `|y − last| ≤ reach`, the jump check of an accepted step (a NaN is out of reach: the
/// comparison is false). On a core without an FPU, [`surely_in_reach`] first (integers only,
/// the same verdict where it answers); the `f32` subtraction and comparison only where it
/// cannot tell.
#[inline(always)]
fn in_reach(y: f32, last: f32, reach: f32) -> bool {
    if SOFT_FLOAT {
        surely_in_reach(y, last, reach) || float_in_reach(y, last, reach)
    } else {
        (y - last).abs() <= reach
    }
}

/// The `f32` jump test behind a call: inlined, the compiler computes the (cheap-looking)
/// float operations before the integer test decides, i.e. always, as library calls.
#[inline(never)]
fn float_in_reach(y: f32, last: f32, reach: f32) -> bool {
    (y - last).abs() <= reach
}

/// `true` only if `|y − last| ≤ reach` holds exactly, decided on the IEEE bits (no float
/// operation); `false` where it cannot tell cheaply (a NaN or ±∞, a `reach` that is not a
/// positive normal number, angles smaller in magnitude than `reach`, or a distance close to
/// `reach`).
///
/// Every float between `last` and `y` has a magnitude of at most `m = max(|y|, |last|)`, so
/// each of the `d = |key(y) − key(last)|` steps between neighbouring floats from one to the
/// other (the ordering key of [`PlausibleBits`]) is at most one unit in the last place of `m`,
/// `2^(e − 150)` with `e = max(exponent field of m, 1)` (the `−0`/`+0` step is 0). So
/// `|y − last| ≤ d · 2^(e − 150)`, and `d ≤ n = ⌊reach / 2^(e − 150)⌋` (the significand of
/// `reach` shifted right by `e` minus its exponent field) gives `|y − last| ≤ reach`. The
/// rounded `f32` difference is then within `reach` too (rounding is monotonic and `reach` is
/// a float), so the `f32` test accepts as well: the two never disagree on an accepted value.
#[inline(always)]
fn surely_in_reach(y: f32, last: f32, reach: f32) -> bool {
    let (y, last, reach) = (y.to_bits(), last.to_bits(), reach.to_bits());
    let m = (y & 0x7FFF_FFFF).max(last & 0x7FFF_FFFF);
    let reach_exponent = reach >> 23;
    let e = (m >> 23).max(1);
    // `m` finite; `reach` a positive normal float (sign clear, exponent field 1..=254);
    // `reach`'s significand keeps at least one bit after the shift.
    if m >= 0x7F80_0000
        || reach_exponent.wrapping_sub(1) >= 254
        || e < reach_exponent
        || e - reach_exponent > 23
    {
        return false;
    }
    let n = ((reach & 0x007F_FFFF) | 0x0080_0000) >> (e - reach_exponent);
    let (a, b) = (key(y), key(last));
    // The exact distance of the keys (at most 2³² − 1).
    let d = if a >= b {
        (a as u32).wrapping_sub(b as u32)
    } else {
        (b as u32).wrapping_sub(a as u32)
    };
    d <= n
}

/// Noise and quantisation allowance of [`AngleSlew`], rad, added once to the reach: wide enough
/// for the built-in scenarios' fastest motion and white angle noise up to σ = 0.01 rad, narrow
/// enough that the TRAS vertical step stays out of one period's reach (the measurements behind
/// it: `docs/testing.md §Recovery from bad samples`).
pub const SLEW_MARGIN: f32 = 0.02;

/// The shared jump check of the measured angles: an angle is accepted only if it lies within
/// reach of the last accepted one, where the reach is the rig's rate bound
/// ([`Plausibility::rate`]) times the time the plant had to get there, plus [`SLEW_MARGIN`].
///
/// A real angle moves continuously, so a reading that jumped out of reach is a glitch however
/// long it persists: the periods in which an axis' own reading jumped do **not** widen that
/// axis' reach (otherwise a burst of 0 rad readings would be in reach after a few periods and
/// then steer the loop). Every other rejected period (no usable reading: non-finite or out of
/// range; or a step rejected for another input) widens it by one period, since the plant may
/// have moved unseen. The first angle after construction or [`reset`](Self::reset) is
/// accepted if it passes the static check alone.
///
/// **Confirmation across a gap.** A widened reach would also let one wrong reading through
/// (after 25 ms without a reading a 1 rad move is in reach of the TRMS); accepted, it would
/// become the reference every true reading is then a jump from. So an angle that is further
/// from the last accepted one than one period's reach (possible only after rejected periods)
/// is accepted only if it also lies within one period's reach of the previous reading of its
/// axis, which must have been usable (finite, in range): two consecutive readings that agree.
/// Otherwise it is rejected as [`Implausible::Unconfirmed`], and becomes the reading the next
/// one is compared with.
///
/// **Bound.** Let the true angle move by at most the rate bound per period and a good reading
/// differ from it by less than half the margin, so that consecutive good readings agree. After
/// any sequence of bad readings that left a true angle as the last accepted one, the good
/// readings are accepted from the second one on (the first too, if it is within one period's
/// reach), as long as the plant did not move further than the reach while an axis read a jump
/// (jumped periods do not widen the reach). A true angle is replaced by a wrong one only by a
/// wrong reading within one period's reach of it (close to it), or by two consecutive wrong
/// readings that agree with each other within the widened reach: a wrong signal the rig could
/// have produced. In those two cases the good readings may be rejected until the controller's
/// hold expires ([`Plausibility::hold_s`]), when it latches zero
/// (see [`Controller::latched`](crate::Controller::latched)). The workspace tests check the
/// bound on random sequences and every burst of the recovery table.
///
/// ```
/// use twinrotor_core::{AngleSlew, Implausible, Inputs, Measurement, Plausibility, Reference};
///
/// let rig = twinrotor_rig::papers::taskin().plausibility(); // 50 rad/s: 0.05 rad per 1 ms period
/// let mut slew = AngleSlew::new(rig.rate, 0.001);
/// let r = Reference::default();
/// let at = |pitch| Measurement { angle: [pitch, 0.0], rate: [0.0; 2] };
/// assert_eq!(slew.admit(&rig, Inputs::ALL, &r, &at(1.0)), Ok(1)); // first sample
/// assert_eq!(slew.admit(&rig, Inputs::ALL, &r, &at(1.06)), Ok(1)); // 60 mrad ≤ 50 + 20
/// // A burst of 0 rad readings stays rejected, however long it lasts.
/// for _ in 0..500 {
///     let rejected = slew.admit(&rig, Inputs::ALL, &r, &at(1e-40)).unwrap_err();
///     assert_eq!(rejected.kind, Implausible::Jump);
/// }
/// // The real angle again: accepted, 501 periods after the last accepted one.
/// assert_eq!(slew.admit(&rig, Inputs::ALL, &r, &at(1.05)), Ok(501));
///
/// // 25 periods without a reading, then one wrong but reachable value (0.3 rad), then the
/// // true angle: the wrong value is not confirmed by the reading before it, the true angle
/// // is confirmed by the one after it.
/// for _ in 0..25 {
///     let nan = slew.admit(&rig, Inputs::ALL, &r, &at(f32::NAN)).unwrap_err();
///     assert_eq!(nan.kind, Implausible::NonFinite);
/// }
/// let wrong = slew.admit(&rig, Inputs::ALL, &r, &at(0.3)).unwrap_err();
/// assert_eq!(wrong.kind, Implausible::Unconfirmed);
/// let first = slew.admit(&rig, Inputs::ALL, &r, &at(1.2)).unwrap_err();
/// assert_eq!(first.kind, Implausible::Unconfirmed);
/// assert_eq!(slew.admit(&rig, Inputs::ALL, &r, &at(1.21)), Ok(28));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngleSlew {
    /// `max_rate · dt` per axis, rad.
    max_step: [f32; 2],
    /// `max_step + SLEW_MARGIN`: the reach after an accepted step, per axis, rad.
    reach_one: [f32; 2],
    /// The last accepted angles, `None` before the first one.
    last: Option<[f32; 2]>,
    /// Periods of reach per axis (1 right after an accepted step).
    reach_periods: [u32; 2],
    /// Rejected steps since the last accepted one.
    rejected_in_a_row: u32,
    /// The reading of each axis in the last rejected step, if it was usable (finite, in
    /// range): what an angle in the widened reach must agree with.
    previous: [Option<f32>; 2],
}

/// What the jump check says of one axis' angle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Reach {
    /// In reach, or not looked at (no angle accepted yet, or the static check rejects it).
    In,
    /// In the widened reach only, and the reading before it does not agree.
    Unconfirmed,
    /// Out of reach.
    Jumped,
}

impl AngleSlew {
    /// A check for rate bounds `max_rate` (rad/s per axis, e.g. [`Plausibility::rate`]) at
    /// control period `dt` (s). A NaN bound rejects every angle after the first.
    pub const fn new(max_rate: [f32; 2], dt: f32) -> Self {
        let [r0, r1] = max_rate;
        Self {
            max_step: [r0 * dt, r1 * dt],
            reach_one: [r0 * dt + SLEW_MARGIN, r1 * dt + SLEW_MARGIN],
            last: None,
            reach_periods: [1; 2],
            rejected_in_a_row: 0,
            previous: [None; 2],
        }
    }

    /// Rejected steps since the last accepted one (the last [`admit`](Self::admit) included).
    pub fn rejected_in_a_row(&self) -> u32 {
        self.rejected_in_a_row
    }

    /// Forget the last accepted angles (the next one is accepted like the first).
    pub fn reset(&mut self) {
        self.last = None;
        self.reach_periods = [1; 2];
        self.rejected_in_a_row = 0;
        self.previous = [None; 2];
    }

    /// Check one step's inputs: first `plausibility` on `inputs`, then (if `inputs.angle`) the
    /// jump check of the measured angles. `Ok(n)`: accepted, `n` periods after the previously
    /// accepted step (1 without a gap; also for the first). `Err`: the first rejected value.
    #[inline]
    pub fn admit(
        &mut self,
        plausibility: &Plausibility,
        inputs: Inputs,
        reference: &Reference,
        measurement: &Measurement,
    ) -> Result<u32, Rejection> {
        let plausible = plausibility.all_plausible(reference, measurement, inputs);
        if self.admit_fast(inputs, measurement, plausible) {
            return Ok(1);
        }
        self.admit_detailed(plausibility, inputs, reference, measurement)
    }

    /// The fast path of [`admit`](Self::admit): `true` (and the angles accepted, one period
    /// after the last) if the previous step was accepted, so the reach is one period on both
    /// axes, every value passes ([`Plausibility::all_plausible`] of the step is `plausible`)
    /// and the angles are in reach; otherwise `false` with nothing changed, and the detailed
    /// path decides.
    #[inline(always)]
    pub(crate) fn admit_fast(
        &mut self,
        inputs: Inputs,
        measurement: &Measurement,
        plausible: bool,
    ) -> bool {
        if let (Some(last), 0) = (&mut self.last, self.rejected_in_a_row) {
            let [y0, y1] = measurement.angle;
            let [last0, last1] = *last;
            let [reach0, reach1] = self.reach_one;
            let in_reach =
                !inputs.angle | (in_reach(y0, last0, reach0) & in_reach(y1, last1, reach1));
            if in_reach & plausible {
                // Already `Some`: only the angles change.
                *last = measurement.angle;
                return true;
            }
        }
        false
    }

    /// [`admit`](Self::admit) in full: finds the first rejected value and updates the reach.
    #[cold]
    #[inline(never)]
    fn admit_detailed(
        &mut self,
        plausibility: &Plausibility,
        inputs: Inputs,
        reference: &Reference,
        measurement: &Measurement,
    ) -> Result<u32, Rejection> {
        let reach = if inputs.angle {
            self.reach(plausibility, &measurement.angle)
        } else {
            [Reach::In; 2]
        };
        let jump =
            (0u8..)
                .zip(reach.iter().zip(measurement.angle))
                .find_map(|(axis, (reach, value))| {
                    let kind = match reach {
                        Reach::In => return None,
                        Reach::Unconfirmed => Implausible::Unconfirmed,
                        Reach::Jumped => Implausible::Jump,
                    };
                    Some(Rejection {
                        quantity: Quantity::Angle,
                        axis,
                        value,
                        kind,
                    })
                });
        let verdict = plausibility
            .check_inputs(reference, measurement, inputs)
            .and_then(|()| jump.map_or(Ok(()), Err));
        let periods = self.rejected_in_a_row.saturating_add(1);
        match verdict {
            Ok(()) => {
                self.last = Some(measurement.angle);
                self.reach_periods = [1; 2];
                self.rejected_in_a_row = 0;
                Ok(periods)
            }
            Err(rejection) => {
                for (reach, axis) in self.reach_periods.iter_mut().zip(reach) {
                    if axis != Reach::Jumped {
                        *reach = reach.saturating_add(1);
                    }
                }
                for ((previous, now), [lo, hi]) in self
                    .previous
                    .iter_mut()
                    .zip(measurement.angle)
                    .zip(plausibility.angle)
                {
                    // Usable: finite and in range (false for NaN and under a NaN bound).
                    *previous = (lo <= now && now <= hi).then_some(now);
                }
                self.rejected_in_a_row = periods;
                Err(rejection)
            }
        }
    }

    /// Per axis: where the angle lies relative to the last accepted one (never out of reach
    /// before the first accepted angle; an angle the static check rejects is left to it).
    fn reach(&self, plausibility: &Plausibility, angle: &[f32; 2]) -> [Reach; 2] {
        let Some(last) = self.last else {
            return [Reach::In; 2];
        };
        // `previous` is consulted only in the widened reach, i.e. after a rejected step, when it
        // holds that step's readings (right after an accepted one the reach is one period).
        let mut out = [Reach::In; 2];
        for (((((out, now), before), [lo, hi]), (step, periods)), (one, previous)) in out
            .iter_mut()
            .zip(angle)
            .zip(last)
            .zip(plausibility.angle)
            .zip(self.max_step.iter().zip(self.reach_periods))
            .zip(self.reach_one.iter().zip(self.previous))
        {
            let in_range = lo <= *now && *now <= hi;
            let reach = step * periods as f32 + SLEW_MARGIN;
            let distance = (*now - before).abs();
            // A NaN bound: the comparisons are false, so the angle counts as jumped.
            *out = if !in_range || distance <= *one {
                Reach::In
            } else if distance <= reach {
                match previous {
                    Some(p) if (*now - p).abs() <= *one => Reach::In,
                    _ => Reach::Unconfirmed,
                }
            } else {
                Reach::Jumped
            };
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs(
        angle: [f32; 2],
        rate: [f32; 2],
        r: [f32; 2],
        r_dot: [f32; 2],
    ) -> (Reference, Measurement) {
        (
            Reference {
                angle: r,
                rate: r_dot,
            },
            Measurement { angle, rate },
        )
    }

    #[test]
    fn every_input_and_axis_is_checked_and_named() {
        let p = crate::test_papers::TRAS_PLAUSIBILITY;
        let good = [0.5, -0.3];
        let (r, m) = inputs(good, good, good, good);
        assert_eq!(p.check(&r, &m), Ok(()));
        for quantity in Quantity::ALL {
            for axis in 0..2u8 {
                for (value, kind) in [
                    (f32::NAN, Implausible::NonFinite),
                    (f32::INFINITY, Implausible::NonFinite),
                    (f32::NEG_INFINITY, Implausible::NonFinite),
                    (1e3, Implausible::OutOfRange),
                    (-1e30, Implausible::OutOfRange),
                ] {
                    let (mut r, mut m) = (r, m);
                    let slot = match quantity {
                        Quantity::Angle => &mut m.angle,
                        Quantity::Rate => &mut m.rate,
                        Quantity::ReferenceAngle => &mut r.angle,
                        Quantity::ReferenceRate => &mut r.rate,
                    };
                    slot[usize::from(axis)] = value;
                    let got = p.check(&r, &m).unwrap_err();
                    assert_eq!((got.quantity, got.axis, got.kind), (quantity, axis, kind));
                    assert!(got.value.to_bits() == value.to_bits());
                    // Not looked at when that input is excluded.
                    let only_angles = p.check_inputs(&r, &m, Inputs::ANGLES);
                    let angle = matches!(quantity, Quantity::Angle | Quantity::ReferenceAngle);
                    assert_eq!(only_angles.is_err(), angle);
                }
            }
        }
    }

    #[test]
    fn ranges_are_the_rigs_and_inclusive() {
        let p = crate::test_papers::TRMS_PLAUSIBILITY;
        let at = |pitch: f32, yaw: f32| inputs([pitch, yaw], [0.0; 2], [0.0; 2], [0.0; 2]);
        let half = core::f32::consts::FRAC_PI_2 + 0.5;
        let (r, m) = at(half, 8.0 * core::f32::consts::PI);
        assert_eq!(p.check(&r, &m), Ok(()));
        let (r, m) = at(-half - 1e-3, 0.0);
        assert_eq!(p.check(&r, &m).unwrap_err().kind, Implausible::OutOfRange);
        // Subnormal values are finite and in range: plausible.
        let (r, m) = at(1e-40, -1e-40);
        assert_eq!(p.check(&r, &m), Ok(()));
        let (r, m) = inputs([0.0; 2], [50.0, -50.0], [0.0; 2], [0.0; 2]);
        assert_eq!(p.check(&r, &m), Ok(()));
        let (r, m) = inputs([0.0; 2], [50.5, 0.0], [0.0; 2], [0.0; 2]);
        assert_eq!(p.check(&r, &m).unwrap_err().quantity, Quantity::Rate);
    }

    /// Every special value, as value and as bound: the bit-pattern check gives the float
    /// check's verdict (exhaustive over this set, on every input and axis).
    #[test]
    fn bit_pattern_check_is_the_float_check_on_special_values() {
        let special = [
            0.0,
            -0.0,
            1e-40,
            -1e-40,
            f32::MIN_POSITIVE,
            1.0,
            -1.0,
            2.5,
            -2.5,
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
        ];
        let mut agreed = [0usize; 2];
        for &lo in &special {
            for &hi in &special {
                let p = Plausibility {
                    angle: [[lo, hi]; 2],
                    rate: [hi; 2],
                    reference_angle: [[lo, hi]; 2],
                    reference_rate: [lo; 2],
                    hold_s: DEFAULT_HOLD_S,
                };
                let bits = PlausibleBits::new(&p);
                for &v in &special {
                    for (r, m) in [
                        inputs([v, 0.5], [0.0; 2], [0.5; 2], [0.0; 2]),
                        inputs([0.5; 2], [0.0, v], [0.5; 2], [0.0; 2]),
                        inputs([0.5; 2], [0.0; 2], [v, 0.5], [0.0; 2]),
                        inputs([0.5; 2], [0.0; 2], [0.5; 2], [v, 0.0]),
                    ] {
                        let float = p.all_plausible(&r, &m, Inputs::ALL);
                        assert_eq!(
                            bits.all_plausible(&r, &m, Inputs::ALL),
                            float,
                            "{v} in ({lo}, {hi})"
                        );
                        agreed[usize::from(float)] += 1;
                    }
                }
            }
        }
        // Both verdicts occur (the check is not trivially one of them).
        assert!(agreed[0] > 1000 && agreed[1] > 100, "{agreed:?}");
    }

    proptest::proptest! {
        #![proptest_config(crate::test_support::fuzz_config())]
        /// Any bit patterns as values and bounds: the same verdict as the float check.
        #[test]
        fn bit_pattern_check_is_the_float_check(
            values in proptest::array::uniform8(proptest::num::u32::ANY),
            bounds in proptest::array::uniform12(proptest::num::u32::ANY),
            mixed in proptest::array::uniform8(crate::test_support::any_input()),
        ) {
            let f = f32::from_bits;
            let b = bounds.map(f);
            let p = Plausibility {
                angle: [[b[0], b[1]], [b[2], b[3]]],
                rate: [b[4], b[5]],
                reference_angle: [[b[6], b[7]], [b[8], b[9]]],
                reference_rate: [b[10], b[11]],
                hold_s: DEFAULT_HOLD_S,
            };
            let bits = PlausibleBits::new(&p);
            for v in [values.map(f), mixed] {
                let (r, m) = inputs([v[0], v[1]], [v[2], v[3]], [v[4], v[5]], [v[6], v[7]]);
                for which in [Inputs::ALL, Inputs::ANGLES, Inputs::NO_REFERENCE_RATE] {
                    proptest::prop_assert_eq!(
                        bits.all_plausible(&r, &m, which),
                        p.all_plausible(&r, &m, which)
                    );
                }
                // Realistic bounds too (random bounds mostly reject).
                let rig = crate::test_papers::TRMS_PLAUSIBILITY;
                proptest::prop_assert_eq!(
                    PlausibleBits::new(&rig).all_plausible(&r, &m, Inputs::ALL),
                    rig.all_plausible(&r, &m, Inputs::ALL)
                );
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(crate::test_support::fuzz_config())]
        /// The integer jump test never accepts what the `f32` test rejects: any bit patterns,
        /// and moves of up to twice the reach from any angle of a rig's range.
        #[test]
        fn surely_in_reach_implies_the_float_test(
            bits in proptest::array::uniform3(proptest::num::u32::ANY),
            last in -30.0f32..30.0,
            step in -0.2f32..0.2,
            reach in 1e-3f32..0.1,
        ) {
            let [y, l, r] = bits.map(f32::from_bits);
            for (y, l, r) in [(y, l, r), (last + step, last, reach), (y, l, reach)] {
                if surely_in_reach(y, l, r) {
                    proptest::prop_assert!((y - l).abs() <= r, "{y} {l} {r}");
                }
            }
        }
    }

    /// The integer jump test answers (so the `f32` one is skipped on a core without an FPU)
    /// for the moves of a running rig (the TRMS reach, 0.07 rad), and declines the cases it
    /// cannot tell; where it declines, [`in_reach`] is the `f32` test. (A move into a smaller
    /// binade counts the finer steps below the power of two at the coarser unit of the larger
    /// magnitude, so moves close to the reach across a power of two are declined too: -1 to
    /// -0.931 is.)
    #[test]
    fn surely_in_reach_answers_for_ordinary_moves() {
        let reach = 0.05 + SLEW_MARGIN;
        for last in [-25.0f32, -3.0, -1.0, -0.3, 0.1, 0.9, 1.5, 7.0, 25.0] {
            for step in [0.0, 1e-6, 0.01, -0.03, 0.03] {
                assert!(surely_in_reach(last + step, last, reach), "{last} {step}");
            }
            assert!(!surely_in_reach(last + 0.08, last, reach));
            assert!(!surely_in_reach(last - 0.2, last, reach));
        }
        // Exactly the reach away: the float test accepts; the integer one may decline only.
        let (y, l) = (1.0 + reach, 1.0);
        assert_eq!(in_reach(y, l, reach), (y - l).abs() <= reach);
        // Near zero (magnitudes below the reach), NaN, ±∞, a NaN or zero reach: no answer.
        for (y, l, r) in [
            (0.001, -0.001, reach),
            (f32::NAN, 1.0, reach),
            (1.0, f32::INFINITY, reach),
            (1.0, 1.0, f32::NAN),
            (1.0, 1.0, 0.0),
        ] {
            assert!(!surely_in_reach(y, l, r), "{y} {l} {r}");
            assert_eq!(in_reach(y, l, r), (y - l).abs() <= r);
        }
    }

    #[test]
    fn nan_bound_rejects_and_infinite_bound_accepts() {
        let mut p = Plausibility::FINITE;
        let (r, m) = inputs([1e30, -1e30], [3e38, 0.0], [0.0; 2], [0.0; 2]);
        assert_eq!(p.check(&r, &m), Ok(()));
        p.rate[1] = f32::NAN;
        let got = p.check(&r, &m).unwrap_err();
        assert_eq!(
            (got.quantity, got.axis, got.kind),
            (Quantity::Rate, 1, Implausible::OutOfRange)
        );
    }

    #[test]
    fn slew_reach_grows_only_over_periods_without_a_usable_reading() {
        // TRAS at 100 Hz: 25 rad/s is 0.25 rad per period, plus the 0.02 rad margin.
        let rig = crate::test_papers::TRAS_PLAUSIBILITY;
        let mut slew = AngleSlew::new(rig.rate, 0.01);
        let r = Reference::default();
        let at = |h: f32, v: f32| Measurement {
            angle: [h, v],
            rate: [0.0; 2],
        };
        let mut admit = |m: Measurement| slew.admit(&rig, Inputs::ANGLES, &r, &m);
        assert_eq!(admit(at(0.8, 0.3)), Ok(1));
        assert_eq!(admit(at(1.06, 0.3)), Ok(1)); // 0.26 ≤ 0.27
        let jump = admit(at(1.06, 0.0)).unwrap_err(); // 0.30 > 0.27
        assert_eq!(
            (jump.quantity, jump.axis, jump.kind),
            (Quantity::Angle, 1, Implausible::Jump)
        );
        // Two periods without a reading (NaN): the plant may have moved 3 × 0.25 rad unseen,
        // on both axes; the jumped reading of axis 1 did not widen its reach.
        assert_eq!(
            admit(at(f32::NAN, 0.3)).unwrap_err().kind,
            Implausible::NonFinite
        );
        assert_eq!(
            admit(at(1.06, f32::NAN)).unwrap_err().kind,
            Implausible::NonFinite
        );
        assert_eq!(
            admit(at(1.06, 0.3 - 0.78)).unwrap_err().kind,
            Implausible::Jump
        );
        // In the widened reach, but axis 0 jumped from its previous reading (1.06): not
        // confirmed; axis 1 agrees with its previous reading (-0.48).
        let unconfirmed = admit(at(1.06 + 1.02, 0.3 - 0.76)).unwrap_err();
        assert_eq!(
            (unconfirmed.axis, unconfirmed.kind),
            (0, Implausible::Unconfirmed)
        );
        assert_eq!(admit(at(1.06 + 1.03, 0.3 - 0.75)), Ok(6));
    }

    proptest::proptest! {
        #![proptest_config(crate::test_support::fuzz_config())]
        /// The bound of [`AngleSlew`]: any burst of bad pitch readings (non-finite, out of
        /// range, or wrong in range, no two consecutive wrong ones agreeing) while the beam is
        /// still leaves the true angle as the last accepted one, so that the first good reading
        /// (noise within a quarter of the margin) of a beam then moving at up to 90 % of the
        /// rate bound is accepted. (Before the confirmation across a gap, a wrong reading in
        /// the widened reach was accepted and every true reading after it was a jump.)
        #[test]
        fn good_readings_are_accepted_at_once_after_any_burst(
            truth in -1.5f32..1.5,
            burst in proptest::collection::vec((0u8..4, 0.08f32..1.0), 1..300),
            speed in -0.9f32..0.9,
            noise in proptest::array::uniform2(-0.005f32..0.005),
        ) {
            let rig = crate::test_papers::TRMS_PLAUSIBILITY;
            let dt = 0.001;
            let mut slew = AngleSlew::new(rig.rate, dt);
            let r = Reference::default();
            let at = |pitch: f32| Measurement { angle: [pitch, 0.0], rate: [0.0; 2] };
            proptest::prop_assert_eq!(slew.admit(&rig, Inputs::ANGLES, &r, &at(truth)), Ok(1));
            for (i, (class, offset)) in burst.iter().enumerate() {
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                let value = match class {
                    0 => f32::NAN,
                    1 => f32::INFINITY,
                    2 => 1e3,
                    // Away from the beam by more than a period's reach (0.07 rad), alternating
                    // sides, so no two consecutive wrong readings agree.
                    _ => truth + sign * offset,
                };
                proptest::prop_assert!(slew.admit(&rig, Inputs::ANGLES, &r, &at(value)).is_err());
            }
            let step = speed * rig.rate[0] * dt;
            for (k, noise) in (1..).zip(noise) {
                let good = truth + k as f32 * step + noise;
                let got = slew.admit(&rig, Inputs::ANGLES, &r, &at(good));
                proptest::prop_assert!(got.is_ok(), "reading {}: {:?}", k, got);
            }
        }
    }

    #[test]
    fn slew_starts_afresh_after_a_reset_only() {
        let rig = crate::test_papers::TRMS_PLAUSIBILITY;
        let mut slew = AngleSlew::new(rig.rate, 0.001);
        let r = Reference::default();
        let at = |pitch: f32| Measurement {
            angle: [pitch, 0.0],
            rate: [0.0; 2],
        };
        // Before the first accepted angle: the static check alone.
        let first = slew.admit(&rig, Inputs::ALL, &r, &at(3.0)).unwrap_err();
        assert_eq!(first.kind, Implausible::OutOfRange);
        assert_eq!(slew.admit(&rig, Inputs::ALL, &r, &at(1.0)), Ok(2));
        // A jump that persists stays a jump (the controller's hold latches it, not this).
        for _ in 0..5000 {
            let got = slew.admit(&rig, Inputs::ALL, &r, &at(0.0)).unwrap_err();
            assert_eq!(got.kind, Implausible::Jump);
        }
        slew.reset();
        assert_eq!(slew.admit(&rig, Inputs::ALL, &r, &at(-1.0)), Ok(1));
        // Not looked at when angles are not among the inputs.
        assert_eq!(
            slew.admit(
                &rig,
                Inputs {
                    angle: false,
                    ..Inputs::ALL
                },
                &r,
                &at(1.0)
            ),
            Ok(1)
        );
        // A NaN rate bound rejects every angle after the first.
        let mut nan = AngleSlew::new([f32::NAN; 2], 0.001);
        assert_eq!(nan.admit(&rig, Inputs::ALL, &r, &at(0.5)), Ok(1));
        assert_eq!(
            nan.admit(&rig, Inputs::ALL, &r, &at(0.5)).unwrap_err().kind,
            Implausible::Jump
        );
    }
}
