//! Reference and disturbance signals: functions of time with their time derivative.

use std::f64::consts::TAU;
use std::sync::Arc;
use twinrotor_rig::readable;

/// A scalar signal of time.
#[derive(Clone, Debug, PartialEq)]
pub enum Signal {
    /// A constant value.
    Constant(f64),
    /// `amplitude` for the first half of each period, `−amplitude` for the second (starting
    /// at t = 0 with `+amplitude`).
    Square {
        /// Peak value.
        amplitude: f64,
        /// Frequency, Hz.
        frequency: f64,
    },
    /// `amplitude · sin(2π f t)`.
    Sine {
        /// Peak value.
        amplitude: f64,
        /// Frequency, Hz.
        frequency: f64,
    },
    /// `value` on `[start, end)`, 0 elsewhere (a rectangular pulse; `end = ∞` is a step).
    Pulse {
        /// Switch-on time, s.
        start: f64,
        /// Switch-off time, s.
        end: f64,
        /// Height.
        value: f64,
    },
    /// Piecewise in time: segment `i` applies on `[start_i, start_{i+1})` (the last to the end);
    /// before the first start the signal is 0. Starts must increase.
    Piecewise(Vec<(f64, Signal)>),
    /// The sum of several signals (e.g. a train of pulses).
    Sum(Vec<Signal>),
    /// `from + slope · (t − start)`: a ramp through `from` at `start` (also before it; use it
    /// as a [`Signal::Piecewise`] segment to start it there).
    Ramp {
        /// Time at which the ramp passes through `from`, s.
        start: f64,
        /// Value at `start`.
        from: f64,
        /// Rate, units per s.
        slope: f64,
    },
    /// A pseudo-random binary sequence: `±amplitude`, switching sign at random at the end of
    /// each `bit_time` (bit `k` covers `[k·bit_time, (k+1)·bit_time)`; its sign is a hash of
    /// `seed` and `k`, so any bit is computed directly and the same seed gives the same sequence).
    /// The standard excitation for identification: flat spectrum up to about `1/(2·bit_time)` Hz.
    Prbs {
        /// Level, ±.
        amplitude: f64,
        /// Length of one bit, s.
        bit_time: f64,
        /// Selects the sequence.
        seed: u64,
    },
    /// A linear chirp `amplitude · sin(2π (f0 t + (f1 − f0) t² / (2 T)))`: the instantaneous
    /// frequency sweeps from `f0` at t = 0 to `f1` at t = `sweep` and stays at `f1` after.
    Chirp {
        /// Peak value.
        amplitude: f64,
        /// Start frequency, Hz.
        f0: f64,
        /// End frequency, Hz.
        f1: f64,
        /// Sweep time `T`, s.
        sweep: f64,
    },
    /// A profile: linear interpolation between `(time, value)` points of increasing time,
    /// held at the first value before the first point and at the last after the last.
    Table(Vec<(f64, f64)>),
    /// Another signal, with its values on a run's tick grid computed once ([`Signal::sampled`]):
    /// for sweeps and tuning, which run the same scenario on many plants.
    Sampled(Sampled),
}

/// A signal's value and rate at the ticks `t = k·dt`, `k = 0, 1, …`, stored once and shared
/// (an [`Arc`]) by every run that clones the scenario. At a grid time the stored pair is the
/// signal's own, bit for bit; anywhere else the signal itself is evaluated.
#[derive(Clone, Debug)]
pub struct Sampled {
    dt: f64,
    values: Arc<[(f64, f64)]>,
    signal: Box<Signal>,
}

impl Sampled {
    /// The signal this samples.
    pub fn signal(&self) -> &Signal {
        &self.signal
    }

    /// Value and rate at `t`: stored when `t` is a grid time `k·dt` (computed the way the
    /// simulator computes tick times), else evaluated.
    #[inline]
    fn eval(&self, t: f64) -> (f64, f64) {
        // The nearest grid index (saturating: negative and NaN times give 0, and fail the check
        // below unless `t` is 0); `+ 0.5` and truncation rather than `round`, a library call.
        let k = (t / self.dt + 0.5) as usize;
        match self.values.get(k) {
            Some(&stored) if (k as f64 * self.dt).to_bits() == t.to_bits() => stored,
            _ => self.signal.eval(t),
        }
    }
}

/// Equal when the signals and grids are: the stored values follow from them.
impl PartialEq for Sampled {
    fn eq(&self, other: &Self) -> bool {
        self.dt == other.dt
            && self.values.len() == other.values.len()
            && self.signal == other.signal
    }
}

/// Most grid points [`Signal::sampled`] stores (16 bytes each: 32 MB).
pub const MAX_SAMPLED_TICKS: usize = 2_000_000;

/// The sign of PRBS bit `k` of sequence `seed`: the low bit of a SplitMix64 hash.
fn prbs_bit(seed: u64, k: u64) -> bool {
    let mut z = seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(k)
        .wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)) & 1 == 1
}

/// The index of the PRBS bit that covers `t` (0 before the start).
fn prbs_index(t: f64, bit_time: f64) -> u64 {
    (t / bit_time).floor().max(0.0) as u64
}

/// Value and slope of a [`Signal::Table`] profile at `t`.
fn table_eval(points: &[(f64, f64)], t: f64) -> (f64, f64) {
    let after = points.partition_point(|&(pt, _)| pt <= t);
    match (
        after.checked_sub(1).and_then(|i| points.get(i)),
        points.get(after),
    ) {
        (Some(&(t0, v0)), Some(&(t1, v1))) => {
            let slope = (v1 - v0) / (t1 - t0);
            (v0 + slope * (t - t0), slope)
        }
        (Some(&(_, v)), None) | (None, Some(&(_, v))) => (v, 0.0),
        (None, None) => (0.0, 0.0),
    }
}

impl Signal {
    /// The Taskin 2014 reference (Section 4): `+1` rad on `[0, 20)` s, `−1` on `[20, 40)`,
    /// then `sin(2π·0.025·t)` from 40 s on.
    pub fn taskin() -> Self {
        Self::Piecewise(vec![
            (0.0, Self::Constant(1.0)),
            (20.0, Self::Constant(-1.0)),
            (
                40.0,
                Self::Sine {
                    amplitude: 1.0,
                    frequency: 0.025,
                },
            ),
        ])
    }

    /// This signal with its values at `t = k·dt`, `k < ticks`, computed now (the time `k·dt` as
    /// the simulator computes it), so that runs of the same scenario share them. Signals that
    /// hold still cost nothing to evaluate and are returned as they are, as are grids longer
    /// than [`MAX_SAMPLED_TICKS`] (memory stays bounded).
    pub fn sampled(&self, dt: f64, ticks: usize) -> Self {
        let moves = !self.is_constant_on(0.0, dt * ticks as f64);
        if !moves || ticks > MAX_SAMPLED_TICKS || matches!(self, Self::Sampled(_)) {
            return self.clone();
        }
        let values = (0..ticks).map(|k| self.eval(k as f64 * dt)).collect();
        Self::Sampled(Sampled {
            dt,
            values,
            signal: Box::new(self.clone()),
        })
    }

    /// The value, if the signal is a [`Signal::Constant`] (known without evaluating it).
    pub fn constant(&self) -> Option<f64> {
        match self {
            Self::Constant(v) => Some(*v),
            _ => None,
        }
    }

    /// Value at time `t`.
    pub fn value(&self, t: f64) -> f64 {
        self.eval(t).0
    }

    /// Value and time derivative at `t` (the derivative of the jumps themselves is ignored:
    /// steps have rate 0, as the papers' references do).
    pub fn eval(&self, t: f64) -> (f64, f64) {
        match self {
            Self::Constant(v) => (*v, 0.0),
            Self::Square {
                amplitude,
                frequency,
            } => {
                let phase = (t * frequency).rem_euclid(1.0);
                (if phase < 0.5 { *amplitude } else { -amplitude }, 0.0)
            }
            Self::Sine {
                amplitude,
                frequency,
            } => {
                let w = TAU * frequency;
                (amplitude * (w * t).sin(), amplitude * w * (w * t).cos())
            }
            Self::Pulse { start, end, value } => {
                if (*start..*end).contains(&t) {
                    (*value, 0.0)
                } else {
                    (0.0, 0.0)
                }
            }
            Self::Piecewise(segments) => segments
                .iter()
                .rev()
                .find(|(start, _)| t >= *start)
                .map_or((0.0, 0.0), |(_, s)| s.eval(t)),
            Self::Sum(parts) => parts.iter().fold((0.0, 0.0), |(v, r), s| {
                let (sv, sr) = s.eval(t);
                (v + sv, r + sr)
            }),
            Self::Ramp { start, from, slope } => (from + slope * (t - start), *slope),
            Self::Prbs {
                amplitude,
                bit_time,
                seed,
            } => {
                let high = prbs_bit(*seed, prbs_index(t, *bit_time));
                (if high { *amplitude } else { -amplitude }, 0.0)
            }
            Self::Chirp {
                amplitude,
                f0,
                f1,
                sweep,
            } => {
                // Phase / 2π and instantaneous frequency, continued at f1 after the sweep.
                let (cycles, frequency) = if t <= *sweep {
                    let k = (f1 - f0) / sweep;
                    (f0 * t + 0.5 * k * t * t, f0 + k * t)
                } else {
                    (0.5 * (f0 + f1) * sweep + f1 * (t - sweep), *f1)
                };
                let phase = TAU * cycles;
                (
                    amplitude * phase.sin(),
                    amplitude * TAU * frequency * phase.cos(),
                )
            }
            Self::Table(points) => table_eval(points, t),
            Self::Sampled(sampled) => sampled.eval(t),
        }
    }

    /// If the signal holds still from `t` on: its [`eval`](Self::eval) at `t` and the time until
    /// which every `eval` on `[t, until)` gives those same bits (read off the structure: the
    /// next switching instant of a [`Signal::Piecewise`] or [`Signal::Pulse`]). `None` for a
    /// signal that moves at `t` (a sine) or whose switching instants are computed (a square
    /// wave): those are evaluated at every tick.
    pub fn held_from(&self, t: f64) -> Option<((f64, f64), f64)> {
        match self {
            Self::Constant(v) => Some(((*v, 0.0), f64::INFINITY)),
            Self::Square { .. }
            | Self::Sine { .. }
            | Self::Ramp { .. }
            | Self::Prbs { .. }
            | Self::Chirp { .. }
            | Self::Table(_) => None,
            Self::Sampled(sampled) => sampled.signal.held_from(t),
            Self::Pulse { start, end, value } => Some(if t < *start {
                ((0.0, 0.0), *start)
            } else if t < *end {
                ((*value, 0.0), *end)
            } else {
                ((0.0, 0.0), f64::INFINITY)
            }),
            Self::Piecewise(segments) => {
                // The segment `eval` picks (the last that started), and the next start.
                let next = segments.iter().position(|(start, _)| t < *start);
                let active = match next {
                    Some(0) => None,
                    Some(i) => segments.get(i - 1),
                    None => segments.last(),
                };
                let next_start = next
                    .and_then(|i| segments.get(i))
                    .map_or(f64::INFINITY, |(start, _)| *start);
                match active {
                    None => Some(((0.0, 0.0), next_start)),
                    Some((_, signal)) => signal
                        .held_from(t)
                        .map(|(value, until)| (value, until.min(next_start))),
                }
            }
            Self::Sum(parts) => {
                parts
                    .iter()
                    .try_fold(((0.0, 0.0), f64::INFINITY), |((v, r), until), part| {
                        let ((pv, pr), part_until) = part.held_from(t)?;
                        Some(((v + pv, r + pr), until.min(part_until)))
                    })
            }
        }
    }

    /// The part of the signal that [`eval`](Self::eval) evaluates from `t` on, and until when:
    /// the active segment of a [`Signal::Piecewise`] (recursively) until the next one starts;
    /// the signal itself, for ever, otherwise. On `[t, until)` the part's `eval` is the
    /// signal's, bit for bit (the segment's value, before the first segment 0).
    pub fn part_from(&self, t: f64) -> (&Self, f64) {
        const ZERO: Signal = Signal::Constant(0.0);
        let Self::Piecewise(segments) = self else {
            return (self, f64::INFINITY);
        };
        let next = segments.iter().position(|(start, _)| t < *start);
        let next_start = next
            .and_then(|i| segments.get(i))
            .map_or(f64::INFINITY, |(start, _)| *start);
        let active = match next {
            Some(0) => None,
            Some(i) => segments.get(i - 1),
            None => segments.last(),
        };
        match active {
            None => (&ZERO, next_start),
            Some((_, signal)) => {
                let (part, until) = signal.part_from(t);
                (part, until.min(next_start))
            }
        }
    }

    /// Whether the signal is constant on the half-open window `[t0, t1)` (checked on the
    /// structure, not sampled): no switching instant lies strictly inside it.
    pub fn is_constant_on(&self, t0: f64, t1: f64) -> bool {
        let switches_inside = |s: f64| t0 < s && s < t1;
        match self {
            Self::Constant(_) => true,
            Self::Square { frequency, .. } => {
                let half = 0.5 / frequency;
                (t0 / half).floor() == ((t1 - 1e-12) / half).floor()
            }
            Self::Sine { amplitude, .. } => *amplitude == 0.0,
            Self::Pulse { start, end, .. } => !switches_inside(*start) && !switches_inside(*end),
            Self::Piecewise(segments) => {
                segments.iter().all(|(s, _)| !switches_inside(*s))
                    && segments
                        .iter()
                        .rev()
                        .find(|(s, _)| t0 >= *s)
                        .is_none_or(|(_, sig)| sig.is_constant_on(t0, t1))
            }
            Self::Sum(parts) => parts.iter().all(|s| s.is_constant_on(t0, t1)),
            Self::Ramp { slope, .. } => *slope == 0.0,
            Self::Prbs {
                amplitude,
                bit_time,
                seed,
            } => {
                let (first, last) = (prbs_index(t0, *bit_time), prbs_index(t1 - 1e-12, *bit_time));
                *amplitude == 0.0
                    || (first..=last).all(|k| prbs_bit(*seed, k) == prbs_bit(*seed, first))
            }
            Self::Chirp { amplitude, .. } => *amplitude == 0.0,
            Self::Sampled(sampled) => sampled.signal.is_constant_on(t0, t1),
            Self::Table(points) => {
                // Constant iff the value at t0, at every point inside and at t1 is the same.
                let v0 = table_eval(points, t0).0;
                points
                    .iter()
                    .filter(|(t, _)| t0 < *t && *t < t1)
                    .map(|&(_, v)| v)
                    .chain([table_eval(points, t1).0])
                    .all(|v| v == v0)
            }
        }
    }
}

/// Checks of a signal against a run: its range and its sampling.
impl Signal {
    /// Lowest and highest value on `[t0, t1]` (or bounds of them: a sine, square, PRBS or
    /// chirp by its amplitude, a profile by all its points).
    pub fn bounds(&self, t0: f64, t1: f64) -> (f64, f64) {
        let span = |a: f64| (-a.abs(), a.abs());
        match self {
            Self::Constant(v) => (*v, *v),
            Self::Square { amplitude, .. }
            | Self::Sine { amplitude, .. }
            | Self::Prbs { amplitude, .. }
            | Self::Chirp { amplitude, .. } => span(*amplitude),
            Self::Pulse { start, end, value } => {
                let on = *start <= t1 && *end > t0;
                let off = t0 < *start || t1 >= *end;
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for (seen, v) in [(on, *value), (off, 0.0)] {
                    if seen {
                        lo = lo.min(v);
                        hi = hi.max(v);
                    }
                }
                (lo, hi)
            }
            Self::Ramp { start, from, slope } => {
                let at = |t: f64| from + slope * (t - start);
                (at(t0).min(at(t1)), at(t0).max(at(t1)))
            }
            Self::Table(points) => points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &(_, v)| {
                    (lo.min(v), hi.max(v))
                }),
            Self::Sum(parts) => parts.iter().fold((0.0, 0.0), |(lo, hi), p| {
                let (l, h) = p.bounds(t0, t1);
                (lo + l, hi + h)
            }),
            Self::Piecewise(pieces) => {
                let mut lo = f64::INFINITY;
                let mut hi = f64::NEG_INFINITY;
                if pieces.first().is_none_or(|(start, _)| t0 < *start) {
                    (lo, hi) = (0.0, 0.0);
                }
                for (i, (start, signal)) in pieces.iter().enumerate() {
                    let end = pieces.get(i + 1).map_or(f64::INFINITY, |(next, _)| *next);
                    let (a, b) = (start.max(t0), end.min(t1));
                    if a <= b && a < end {
                        let (l, h) = signal.bounds(a, b);
                        lo = lo.min(l);
                        hi = hi.max(h);
                    }
                }
                (lo, hi)
            }
            Self::Sampled(s) => s.signal().bounds(t0, t1),
        }
    }

    /// An error (starting with the segment and key, e.g. `[2].sine.frequency = ...`) if a
    /// frequency is beyond the Nyquist frequency of period `dt` or a PRBS bit shorter than it.
    pub fn check_sampling(&self, dt: f64) -> Result<(), SamplingError> {
        let nyquist = 0.5 / dt;
        let frequency = |key: &'static str, hz: f64| {
            if hz > nyquist {
                Err(SamplingError::AboveNyquist {
                    at: String::new(),
                    key,
                    hz,
                    nyquist,
                })
            } else {
                Ok(())
            }
        };
        match self {
            Self::Sine { frequency: f, .. } => frequency("sine.frequency", *f),
            Self::Square { frequency: f, .. } => frequency("square.frequency", *f),
            Self::Chirp { f0, f1, .. } => {
                frequency("chirp.f0", *f0)?;
                frequency("chirp.f1", *f1)
            }
            Self::Prbs { bit_time, .. } if *bit_time < dt => Err(SamplingError::ShortBit {
                at: String::new(),
                bit_time: *bit_time,
                dt,
            }),
            Self::Sum(parts) => parts.iter().try_for_each(|p| p.check_sampling(dt)),
            Self::Piecewise(pieces) => pieces
                .iter()
                .enumerate()
                .try_for_each(|(i, (_, s))| s.check_sampling(dt).map_err(|e| e.in_segment(i))),
            Self::Sampled(s) => s.signal().check_sampling(dt),
            _ => Ok(()),
        }
    }
}

/// A signal that a run sampled once per control period cannot follow. `at` is the path of
/// segments down to it (`[2]`, `[0][1]`, or empty), printed before the key.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SamplingError {
    /// A frequency beyond the Nyquist frequency of the control period.
    #[error(
        "{at}.{key} = {} Hz: beyond the Nyquist frequency of the control period, 1/(2 dt) = {} Hz",
        readable(*hz),
        readable(*nyquist)
    )]
    AboveNyquist {
        /// The segments down to the signal.
        at: String,
        /// The key of the frequency (`sine.frequency`, `chirp.f0`, ...).
        key: &'static str,
        /// The frequency, Hz.
        hz: f64,
        /// `1/(2 dt)`, Hz.
        nyquist: f64,
    },
    /// A PRBS bit shorter than the control period.
    #[error(
        "{at}.prbs.bit_time = {} s: shorter than the control period, dt = {} s",
        readable(*bit_time),
        readable(*dt)
    )]
    ShortBit {
        /// The segments down to the signal.
        at: String,
        /// The bit time, s.
        bit_time: f64,
        /// The control period, s.
        dt: f64,
    },
}

impl SamplingError {
    /// The same error, inside segment `i` of a piecewise signal.
    fn in_segment(mut self, i: usize) -> Self {
        let (Self::AboveNyquist { at, .. } | Self::ShortBit { at, .. }) = &mut self;
        *at = format!("[{i}]{at}");
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taskin_reference_segments() {
        let r = Signal::taskin();
        assert_eq!(r.eval(0.0), (1.0, 0.0));
        assert_eq!(r.eval(19.999), (1.0, 0.0));
        assert_eq!(r.eval(20.0), (-1.0, 0.0));
        let (v, rate) = r.eval(50.0);
        assert!((v - (TAU * 0.025 * 50.0).sin()).abs() < 1e-15);
        assert!((rate - TAU * 0.025 * (TAU * 0.025 * 50.0).cos()).abs() < 1e-15);
        assert!(r.is_constant_on(0.0, 20.0));
        assert!(r.is_constant_on(20.0, 40.0));
        assert!(!r.is_constant_on(0.0, 20.5));
        assert!(!r.is_constant_on(41.0, 42.0));
    }

    /// What `held_from` promises, checked against `eval` tick by tick over a whole run.
    #[test]
    fn held_values_are_evals_bit_for_bit_until_the_next_switch() {
        let pulses = Signal::Sum(vec![
            Signal::Pulse {
                start: 1.0,
                end: 2.0,
                value: 3.0,
            },
            Signal::Pulse {
                start: 1.5,
                end: f64::INFINITY,
                value: -1.0,
            },
        ]);
        for signal in [Signal::taskin(), pulses, Signal::Constant(0.8)] {
            let mut held: Option<((f64, f64), f64)> = None;
            let mut evaluated = 0;
            for k in 0..=80_000 {
                let t = f64::from(k) * 1e-3;
                let got = match held {
                    Some((value, until)) if t < until => value,
                    _ => {
                        held = signal.held_from(t);
                        evaluated += 1;
                        signal.eval(t)
                    }
                };
                let want = signal.eval(t);
                assert_eq!(
                    (got.0.to_bits(), got.1.to_bits()),
                    (want.0.to_bits(), want.1.to_bits()),
                    "t = {t}"
                );
            }
            // Evaluated only at switches: Taskin's at 0 and 20 s and at each of the 40,001 ticks
            // of the sine part from 40 s.
            assert!(evaluated <= 40_003, "{evaluated}");
        }
        assert_eq!(Signal::taskin().held_from(39.0), Some(((-1.0, 0.0), 40.0)));
        assert_eq!(Signal::taskin().held_from(40.0), None);
    }

    #[test]
    fn square_wave_halves() {
        let s = Signal::Square {
            amplitude: 0.8,
            frequency: 0.025,
        };
        assert_eq!(s.value(0.0), 0.8);
        assert_eq!(s.value(19.9), 0.8);
        assert_eq!(s.value(20.0), -0.8);
        assert_eq!(s.value(40.0), 0.8);
        assert!(s.is_constant_on(0.0, 19.9));
        assert!(!s.is_constant_on(0.0, 25.0));
    }

    #[test]
    fn prbs_is_binary_reproducible_and_switches_on_bit_boundaries() {
        let s = Signal::Prbs {
            amplitude: 0.5,
            bit_time: 0.2,
            seed: 3,
        };
        let bits: Vec<f64> = (0..1000)
            .map(|k| s.value(0.2 * f64::from(k) + 0.1))
            .collect();
        assert!(bits.iter().all(|&v| v == 0.5 || v == -0.5));
        // Balanced and switching often: a fair coin gives 500 ± 50 highs and ≈ 500 changes.
        let highs = bits.iter().filter(|&&v| v > 0.0).count();
        let changes = bits.windows(2).filter(|w| w[0] != w[1]).count();
        assert!((420..=580).contains(&highs), "{highs}");
        assert!((420..=580).contains(&changes), "{changes}");
        // Constant within a bit (bit 7 covers [1.4, 1.6) s); another seed is another sequence.
        assert_eq!(s.value(1.41), s.value(1.59));
        assert!(s.is_constant_on(1.41, 1.59));
        let other = Signal::Prbs {
            amplitude: 0.5,
            bit_time: 0.2,
            seed: 4,
        };
        assert!((0..1000).any(|k| other.value(0.2 * f64::from(k) + 0.1) != bits[k as usize]));
    }

    #[test]
    fn chirp_rate_is_the_derivative_and_frequency_sweeps() {
        let c = Signal::Chirp {
            amplitude: 0.3,
            f0: 0.05,
            f1: 1.0,
            sweep: 40.0,
        };
        for t in [0.0, 3.3, 20.0, 39.9, 40.0, 41.7, 55.0] {
            let h = 1e-6;
            let numeric = (c.value(t + h) - c.value(t - h)) / (2.0 * h);
            assert!((numeric - c.eval(t).1).abs() < 1e-6, "t = {t}");
        }
        // Zero crossings: about f0 per second at the start, f1 after the sweep.
        let crossings = |a: f64, b: f64| {
            let n = ((b - a) / 1e-3) as usize;
            (0..n)
                .filter(|&k| {
                    let t = a + 1e-3 * k as f64;
                    c.value(t) * c.value(t + 1e-3) < 0.0
                })
                .count()
        };
        // After the sweep the phase is 21 + (t − 40) cycles: zero at whole and half seconds.
        assert_eq!(crossings(45.25, 55.25), 20);
        assert!(crossings(0.5, 10.5) <= 3);
    }

    #[test]
    fn ramp_and_table_interpolate() {
        let r = Signal::Ramp {
            start: 2.0,
            from: 1.0,
            slope: -0.5,
        };
        assert_eq!(r.eval(4.0), (0.0, -0.5));
        let t = Signal::Table(vec![(1.0, 0.0), (2.0, 1.0), (4.0, 1.0)]);
        assert_eq!(t.eval(0.0), (0.0, 0.0));
        assert_eq!(t.eval(1.5), (0.5, 1.0));
        assert_eq!(t.eval(3.0), (1.0, 0.0));
        assert_eq!(t.eval(9.0), (1.0, 0.0));
        assert!(t.is_constant_on(2.0, 4.0));
        assert!(!t.is_constant_on(1.5, 3.0));
    }

    #[test]
    fn pulse_train_sums() {
        let d = Signal::Sum(vec![
            Signal::Pulse {
                start: 1.0,
                end: 2.0,
                value: 3.0,
            },
            Signal::Pulse {
                start: 5.0,
                end: f64::INFINITY,
                value: -1.0,
            },
        ]);
        assert_eq!(d.value(0.5), 0.0);
        assert_eq!(d.value(1.5), 3.0);
        assert_eq!(d.value(2.0), 0.0);
        assert_eq!(d.value(100.0), -1.0);
    }
}
