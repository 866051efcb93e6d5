//! Step-response, error and effort metrics of one axis over one time window.
//!
//! The conventions are the project's; they are those of Taskin 2014 (Table 4) and of
//! Al-Haddad & Wahid (TRAS, Eq. 36–38):
//!
//! - **Window**: the samples with `start <= t < end` (half-open, like the reference signals, so
//!   that consecutive step windows `[0, 20)`, `[20, 40)` share no sample: the sample at 20 s
//!   already carries the next reference).
//! - **Step**: applied at `t0`, the first sample of the window (where a sampled controller first
//!   sees the new reference), from `y0` = the output at `t0` to `r_f` = the reference at the last
//!   sample. `Δ = r_f − y0`; `|Δ| < 1e-9` means "no step" and the step metrics are `None`.
//! - **Crossings** (rise, settling) are interpolated linearly between samples; the peak is the
//!   largest sample (error O(dt²)).
//! - **Integrals** run from the first to the last sample of the window: IAE (Eq. 36) by the
//!   trapezoid rule (the output is continuous), IAC (Eq. 37) by the rectangle rule `Σ|u_k|Δt_k`,
//!   exact for the zero-order-hold command. TV (Eq. 38) sums `|u_{k+1} − u_k|` over consecutive
//!   samples of the window. MSE is the mean of `(r_k − y_k)²` over the window's samples.
//! - **Degenerate input** never panics: slices of unequal length are cut to the shortest; an
//!   empty window gives `None` and zero sums. A non-finite output sample makes every step metric
//!   `None`, while the sums propagate the NaN/∞ (serialised as JSON `null`), so a diverged run
//!   never looks good. Times must increase (not checked).

use serde::Serialize;

/// A step smaller than this (in the output's unit) is "no step".
const MIN_STEP: f64 = 1e-9;

/// One axis of a run, sampled at the control instants.
#[derive(Clone, Copy, Debug)]
pub struct AxisSeries<'a> {
    /// Sample times, s, increasing.
    pub t: &'a [f64],
    /// Reference `r_k`.
    pub reference: &'a [f64],
    /// Output `y_k`.
    pub output: &'a [f64],
    /// Command `u_k`, held until the next sample.
    pub command: &'a [f64],
}

/// The part of a run to evaluate: the samples with `start <= t < end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// First time included, s (`f64::NEG_INFINITY` for the start of the run).
    pub start: f64,
    /// First time excluded, s (`f64::INFINITY` for the end of the run).
    pub end: f64,
    /// Nominal amplitude the steady-state error is relative to, instead of `|Δ|` (Taskin reports
    /// it relative to 1 rad); it also defines that error for an axis without a step. Positive.
    pub scale: Option<f64>,
}

impl Window {
    /// The samples with `start <= t < end`, steady-state error relative to the step size.
    pub fn new(start: f64, end: f64) -> Self {
        Self {
            start,
            end,
            scale: None,
        }
    }

    /// The same window with the steady-state error relative to `scale`.
    pub fn with_scale(self, scale: f64) -> Self {
        Self {
            scale: Some(scale),
            ..self
        }
    }
}

/// The metrics of one axis over one window; `None` where a metric does not apply.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct AxisMetrics {
    /// Time from 10 % to 90 % of the step (first crossings), s.
    pub rise_time: Option<f64>,
    /// Time from the step to 90 % of it, s (Taskin's "rise time").
    pub time_to_90: Option<f64>,
    /// Largest excursion beyond the target in the step direction, % of `|Δ|`; 0 if none.
    pub overshoot_pct: Option<f64>,
    /// Time from the step to the largest sample beyond the target, s; `None` without overshoot.
    pub peak_time: Option<f64>,
    /// Time from the step until the output stays within 2 % of `|Δ|` of the target, s.
    pub settling_time_2: Option<f64>,
    /// Time from the step until the output stays within 5 % of `|Δ|` of the target, s.
    pub settling_time_5: Option<f64>,
    /// `|r − y|` at the last sample, % of `|Δ|` (or of [`Window::scale`]).
    pub steady_state_error_pct: Option<f64>,
    /// Mean of `(r − y)²` over the window's samples (0 for an empty window).
    pub mse: f64,
    /// `∫|r − y| dt`, Eq. (36), trapezoid rule.
    pub iae: f64,
    /// `∫|u| dt`, Eq. (37), rectangle rule (exact for a zero-order-hold command).
    pub iac: f64,
    /// `Σ|u_{k+1} − u_k|`, Eq. (38).
    pub tv: f64,
}

impl AxisMetrics {
    /// `(name with unit, value)` of every metric, for side-by-side comparisons of two runs.
    pub fn named(&self) -> [(&'static str, Option<f64>); 11] {
        let m = self;
        [
            ("rise time (s)", m.rise_time),
            ("time to 90 % (s)", m.time_to_90),
            ("overshoot (%)", m.overshoot_pct),
            ("peak time (s)", m.peak_time),
            ("2 % settling (s)", m.settling_time_2),
            ("5 % settling (s)", m.settling_time_5),
            ("steady-state error (%)", m.steady_state_error_pct),
            ("MSE", Some(m.mse)),
            ("IAE", Some(m.iae)),
            ("IAC", Some(m.iac)),
            ("TV", Some(m.tv)),
        ]
    }

    /// The same metrics with every step metric (rise, 90 %, overshoot, peak, settling,
    /// steady-state error) set to `None`: for an axis without a step, or a diverged run.
    pub fn without_step_metrics(self) -> Self {
        Self {
            rise_time: None,
            time_to_90: None,
            overshoot_pct: None,
            peak_time: None,
            settling_time_2: None,
            settling_time_5: None,
            steady_state_error_pct: None,
            ..self
        }
    }

    /// The step metrics shown in reports, in table order: rise time, time to 90 %, overshoot,
    /// 2 % and 5 % settling, steady-state error.
    pub fn shown_step_metrics(&self) -> [Option<f64>; 6] {
        [
            self.rise_time,
            self.time_to_90,
            self.overshoot_pct,
            self.settling_time_2,
            self.settling_time_5,
            self.steady_state_error_pct,
        ]
    }
}

/// One sample of one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisSample {
    /// Time, s.
    pub t: f64,
    /// Reference `r_k`.
    pub reference: f64,
    /// Output `y_k`.
    pub output: f64,
    /// Command `u_k`.
    pub command: f64,
}

/// Where the step of a window goes (`r_f`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// A known value: the reference at the window's last sample, as the module docs define it
    /// (what [`axis_metrics`] passes, having the whole series).
    Known(f64),
    /// The reference at the window's first sample, for a streamed run whose end is not known
    /// yet; if the reference later changes inside the window, the step metrics are `None` (the
    /// step convention needs a constant reference).
    FirstReference,
}

/// All metrics of `series` over `window` (the whole series at hand: `r_f` is the reference at
/// the window's last sample).
pub fn axis_metrics(series: &AxisSeries, window: &Window) -> AxisMetrics {
    let samples = windowed(series, window);
    let target = samples.clone().last().map_or(f64::NAN, |s| s.reference);
    let mut acc = AxisAccumulator::new(*window, Target::Known(target));
    samples.for_each(|s| acc.push_inside(&s));
    acc.finish()
}

/// Time from the step until the output enters, and stays until the window's last sample,
/// the band `|y − r_f| <= band_fraction·|Δ|`; the entry is interpolated between samples.
/// `Some(0.0)` if the output is always inside; `None` if it is outside at the last sample, the
/// window holds no step or the band is negative.
pub fn settling_time(series: &AxisSeries, window: &Window, band_fraction: f64) -> Option<f64> {
    let mut band = Band::new(band_fraction);
    let step = replay(series, window, |step, s| band.push(step, s))?;
    band.time(&step)
}

/// Time from the step until the output first reaches `fraction` of it (e.g. 0.9), interpolated
/// between samples; `None` if it never does or the window holds no step.
pub fn time_to_fraction(series: &AxisSeries, window: &Window, fraction: f64) -> Option<f64> {
    let mut crossing = Crossing::new(fraction);
    let step = replay(series, window, |step, s| crossing.push(step, s))?;
    Some(crossing.at? - step.t0)
}

/// The samples of `series` inside `window`, all slices cut to the shortest.
fn windowed<'a>(
    s: &AxisSeries<'a>,
    window: &Window,
) -> impl Iterator<Item = AxisSample> + Clone + 'a {
    let n = [s.reference.len(), s.output.len(), s.command.len()]
        .into_iter()
        .fold(s.t.len(), usize::min);
    let t = &s.t[..n];
    let first = t.partition_point(|&x| x < window.start);
    let last = t.partition_point(|&x| x < window.end).max(first);
    let (t, r, y, u) = (s.t, s.reference, s.output, s.command);
    (first..last).filter_map(move |k| {
        Some(AxisSample {
            t: *t.get(k)?,
            reference: *r.get(k)?,
            output: *y.get(k)?,
            command: *u.get(k)?,
        })
    })
}

/// Feed the window's samples with their step to `f`; the step if the window holds one.
fn replay(
    series: &AxisSeries,
    window: &Window,
    mut f: impl FnMut(&Step, &AxisSample),
) -> Option<Step> {
    let samples = windowed(series, window);
    let target = samples.clone().last()?.reference;
    let mut step: Option<Step> = None;
    let mut finite = true;
    for s in samples {
        let step = step.get_or_insert_with(|| Step::new(&s, target));
        finite &= s.output.is_finite();
        f(step, &s);
    }
    step.filter(|s| finite && s.is_step())
}

/// Every metric of one axis over one window, computed sample by sample in one pass and
/// constant memory: the simulator feeds it while it runs, [`axis_metrics`] from a stored
/// series. The numbers are those of the module docs.
#[derive(Clone, Debug)]
pub struct AxisAccumulator {
    window: Window,
    target: Target,
    /// Set at the window's first sample.
    step: Option<Step>,
    /// Whether every output and the target so far are finite.
    finite: bool,
    /// Whether the reference stayed at the first sample's value ([`Target::FirstReference`]).
    reference_constant: bool,
    rise: [Crossing; 2],
    peak: Option<(f64, f64)>,
    settling: [Band; 2],
    /// (t, e = r − y, u) of the previous sample.
    previous: Option<(f64, f64, f64)>,
    /// (r, y) of the last sample.
    last: Option<(f64, f64)>,
    samples: usize,
    squares: f64,
    iae: f64,
    iac: f64,
    tv: f64,
}

impl AxisAccumulator {
    /// Nothing seen yet.
    pub fn new(window: Window, target: Target) -> Self {
        Self {
            window,
            target,
            step: None,
            finite: true,
            reference_constant: true,
            rise: [Crossing::new(0.1), Crossing::new(0.9)],
            peak: None,
            settling: [Band::new(0.02), Band::new(0.05)],
            previous: None,
            last: None,
            samples: 0,
            squares: 0.0,
            iae: 0.0,
            iac: 0.0,
            tv: 0.0,
        }
    }

    /// The next sample (times increasing); samples outside the window are ignored.
    pub fn push(&mut self, s: &AxisSample) {
        if self.window.start <= s.t && s.t < self.window.end {
            self.push_inside(s);
        }
    }

    fn push_inside(&mut self, s: &AxisSample) {
        let target = match self.target {
            Target::Known(v) => v,
            Target::FirstReference => self.step.map_or(s.reference, |st| st.target),
        };
        let step = *self.step.get_or_insert_with(|| Step::new(s, target));
        self.reference_constant &= s.reference == step.target;
        self.finite &= s.output.is_finite();
        for c in &mut self.rise {
            c.push(&step, s);
        }
        for b in &mut self.settling {
            b.push(&step, s);
        }
        let p = step.progress(s.output);
        if self.peak.is_none_or(|(_, highest)| p > highest) {
            self.peak = Some((s.t, p));
        }
        let e = s.reference - s.output;
        if let Some((t0, e0, u0)) = self.previous {
            self.iae += 0.5 * (e0.abs() + e.abs()) * (s.t - t0);
            self.iac += u0.abs() * (s.t - t0);
            self.tv += (s.command - u0).abs();
        }
        self.previous = Some((s.t, e, s.command));
        self.last = Some((s.reference, s.output));
        self.squares += e * e;
        self.samples += 1;
    }

    /// The step of the window, if it holds one whose metrics are defined.
    fn valid_step(&self) -> Option<Step> {
        let reference_ok = matches!(self.target, Target::Known(_)) || self.reference_constant;
        self.step
            .filter(|s| self.finite && reference_ok && s.is_step())
    }

    /// The metrics of the samples seen so far.
    pub fn finish(&self) -> AxisMetrics {
        let step = self.valid_step();
        let crossing = |c: &Crossing| step.and(c.at);
        let (t10, t90) = (crossing(&self.rise[0]), crossing(&self.rise[1]));
        let peak = step.zip(self.peak).map(|(s, (t, p))| (t - s.t0, p - 1.0));
        let settling = |b: &Band| step.and_then(|s| b.time(&s));
        let relative_to = self
            .window
            .scale
            .or(step.map(|s| s.delta.abs()))
            .filter(|&s| s > 0.0);
        let last_error = self.last.map(|(r, y)| (r - y).abs());
        AxisMetrics {
            rise_time: t10.zip(t90).map(|(a, b)| b - a),
            time_to_90: t90.zip(step).map(|(a, s)| a - s.t0),
            overshoot_pct: peak.map(|(_, over)| 100.0 * over.max(0.0)),
            peak_time: peak.filter(|&(_, over)| over > 0.0).map(|(at, _)| at),
            settling_time_2: settling(&self.settling[0]),
            settling_time_5: settling(&self.settling[1]),
            steady_state_error_pct: (last_error.filter(|e| e.is_finite()).zip(relative_to))
                .map(|(e, size)| 100.0 * e / size),
            mse: self.squares / self.samples.max(1) as f64, // 0 for an empty window
            iae: self.iae,
            iac: self.iac,
            tv: self.tv,
        }
    }
}

/// The step of a window, in the output's unit.
#[derive(Clone, Copy, Debug)]
struct Step {
    /// Time of the window's first sample (the step instant).
    t0: f64,
    y0: f64,
    target: f64,
    delta: f64,
}

impl Step {
    fn new(first: &AxisSample, target: f64) -> Self {
        Self {
            t0: first.t,
            y0: first.output,
            target,
            delta: target - first.output,
        }
    }

    /// Whether this is a step at all (finite, not smaller than [`MIN_STEP`]).
    fn is_step(&self) -> bool {
        self.target.is_finite() && self.y0.is_finite() && self.delta.abs() >= MIN_STEP
    }

    /// Progress towards the target: 0 at `y0`, 1 at `r_f`, whatever the sign of the step.
    fn progress(&self, y: f64) -> f64 {
        (y - self.y0) / self.delta
    }
}

/// `a + fraction·(b − a)`: the time `fraction` of the way between two samples.
fn between(a: f64, b: f64, fraction: f64) -> f64 {
    a + fraction * (b - a)
}

/// The first time the progress reaches a fraction of the step.
#[derive(Clone, Copy, Debug)]
struct Crossing {
    fraction: f64,
    /// (t, progress) of the previous sample.
    previous: Option<(f64, f64)>,
    at: Option<f64>,
}

impl Crossing {
    fn new(fraction: f64) -> Self {
        Self {
            fraction,
            previous: None,
            at: None,
        }
    }

    fn push(&mut self, step: &Step, s: &AxisSample) {
        if self.at.is_some() {
            return;
        }
        let p = step.progress(s.output);
        if p >= self.fraction {
            self.at = Some(match self.previous {
                None => s.t,
                Some((t0, p0)) => between(t0, s.t, (self.fraction - p0) / (p - p0)),
            });
        }
        self.previous = Some((s.t, p));
    }
}

/// The last exit from a band around the target, and the sample after it.
#[derive(Clone, Copy, Debug)]
struct Band {
    fraction: f64,
    /// (t, y − r_f) of the last sample outside the band ...
    last_out: Option<(f64, f64)>,
    /// ... and of the sample after it.
    next: Option<(f64, f64)>,
}

impl Band {
    fn new(fraction: f64) -> Self {
        Self {
            fraction,
            last_out: None,
            next: None,
        }
    }

    fn tolerance(&self, step: &Step) -> f64 {
        self.fraction * step.delta.abs()
    }

    fn push(&mut self, step: &Step, s: &AxisSample) {
        let deviation = s.output - step.target;
        if deviation.abs() > self.tolerance(step) {
            self.last_out = Some((s.t, deviation));
            self.next = None;
        } else if self.last_out.is_some() && self.next.is_none() {
            self.next = Some((s.t, deviation));
        }
    }

    /// Settling time from the step; see [`settling_time`].
    fn time(&self, step: &Step) -> Option<f64> {
        let tol = self.tolerance(step);
        if tol.is_nan() || tol < 0.0 {
            return None;
        }
        let Some((t0, d0)) = self.last_out else {
            return Some(0.0);
        };
        let (t1, d1) = self.next?;
        // |d0| > tol >= |d1|: the segment crosses the band edge on d0's side exactly once.
        let edge = tol.copysign(d0);
        Some(between(t0, t1, (d0 - edge) / (d0 - d1)) - step.t0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const DT: f64 = 1e-3;
    const TAU: f64 = 0.5;
    const T: f64 = 5.0;
    /// `[0, T]`, the sample at `T` included.
    const WHOLE: Window = Window {
        start: 0.0,
        end: T + DT / 2.0,
        scale: None,
    };

    /// Owned samples at `t = k·dt`, `k = 0..=t_end/dt`; zero command unless set.
    struct Run {
        t: Vec<f64>,
        r: Vec<f64>,
        y: Vec<f64>,
        u: Vec<f64>,
    }

    impl Run {
        fn sample(t_end: f64, r: impl Fn(f64) -> f64, y: impl Fn(f64) -> f64) -> Self {
            let t: Vec<f64> = (0..=(t_end / DT).round() as usize)
                .map(|k| k as f64 * DT)
                .collect();
            let (r, y) = (
                t.iter().map(|&t| r(t)).collect(),
                t.iter().map(|&t| y(t)).collect(),
            );
            Self {
                u: vec![0.0; t.len()],
                t,
                r,
                y,
            }
        }

        fn series(&self) -> AxisSeries<'_> {
            AxisSeries {
                t: &self.t,
                reference: &self.r,
                output: &self.y,
                command: &self.u,
            }
        }

        fn metrics(&self, window: Window) -> AxisMetrics {
            axis_metrics(&self.series(), &window)
        }
    }

    fn assert_rel(got: Option<f64>, want: f64, rel: f64) {
        let got = got.expect("metric should be defined");
        assert!(
            (got - want).abs() <= rel * want.abs(),
            "got {got}, want {want} (rel {rel})"
        );
    }

    /// Root of `f` on `[a, b]` (a sign change) by bisection, to machine precision.
    fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
        let positive_at_a = f(a) > 0.0;
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            *(if (f(m) > 0.0) == positive_at_a {
                &mut a
            } else {
                &mut b
            }) = m;
        }
        0.5 * (a + b)
    }

    /// The closed forms of `y = r_f − Δ·e^{−t/τ}` sampled on `[0, T]`, `size = |Δ|`.
    fn check_first_order(m: &AxisMetrics, size: f64) {
        assert_rel(m.rise_time, TAU * 9f64.ln(), 1e-5);
        assert_rel(m.time_to_90, TAU * 10f64.ln(), 1e-5);
        assert_rel(m.settling_time_2, TAU * 50f64.ln(), 1e-5);
        assert_rel(m.settling_time_5, TAU * 20f64.ln(), 1e-5);
        assert_eq!((m.overshoot_pct, m.peak_time), (Some(0.0), None));
        assert_rel(m.steady_state_error_pct, 100.0 * (-T / TAU).exp(), 1e-9);
        assert_rel(Some(m.iae), size * TAU * (1.0 - (-T / TAU).exp()), 1e-6);
        // The sample mean of size²·q^k, q = e^{−2dt/τ}, k = 0..n−1, is a geometric sum ...
        let (q, n) = ((-2.0 * DT / TAU).exp(), (T / DT).round() + 1.0);
        assert_rel(
            Some(m.mse),
            size * size * (1.0 - q.powf(n)) / ((1.0 - q) * n),
            1e-9,
        );
        // ... and close to the continuous mean (1/T)∫e^{−2t/τ}dt, to O(dt/τ).
        let continuous = size * size * TAU / (2.0 * T) * (1.0 - (-2.0 * T / TAU).exp());
        assert_rel(Some(m.mse), continuous, 2.0 * DT / TAU);
    }

    #[test]
    fn first_order_step_matches_closed_form() {
        let run = Run::sample(T, |_| 1.0, |t| 1.0 - (-t / TAU).exp());
        check_first_order(&run.metrics(WHOLE), 1.0);
    }

    #[test]
    fn negative_step_matches_closed_form() {
        let run = Run::sample(T, |_| -1.0, |t| -1.0 + 2.0 * (-t / TAU).exp());
        check_first_order(&run.metrics(WHOLE), 2.0);
    }

    #[test]
    fn underdamped_second_order_matches_analytic_roots() {
        let (zeta, wn, t_end) = (0.3_f64, 2.0_f64, 15.0);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let unit = |t: f64| {
            1.0 - (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin())
        };
        let peak_time = PI / wd;
        let crossing = |level: f64| bisect(|t| unit(t) - level, 0.0, peak_time);
        // Last time |y − 1| = band: the last point of a fine grid outside it, then bisection.
        let settle = |band: f64| {
            let outside = |t: f64| (unit(t) - 1.0).abs() - band;
            let h = 1e-4;
            let k = (0..(t_end / h) as usize)
                .rev()
                .find(|&k| outside(k as f64 * h) > 0.0);
            let k = k.unwrap() as f64;
            bisect(outside, k * h, (k + 1.0) * h)
        };
        let overshoot = 100.0 * (-PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
        // The same response stepping up from 0 to 1 and down from 2 to −1 (|Δ| = 3).
        for (y0, delta) in [(0.0, 1.0), (2.0, -3.0)] {
            let run = Run::sample(t_end, |_| y0 + delta, |t| y0 + delta * unit(t));
            let m = run.metrics(Window::new(0.0, f64::INFINITY));
            assert_rel(m.overshoot_pct, overshoot, 1e-5);
            assert!((m.peak_time.unwrap() - peak_time).abs() <= DT / 2.0);
            assert_rel(m.rise_time, crossing(0.9) - crossing(0.1), 1e-5);
            assert_rel(m.time_to_90, crossing(0.9), 1e-5);
            assert_rel(m.settling_time_2, settle(0.02), 1e-5);
            assert_rel(m.settling_time_5, settle(0.05), 1e-5);
        }
    }

    #[test]
    fn held_axis_has_no_step_metrics_but_errors() {
        // Cross-coupling bump on an axis held at 0: y = a·t·e^{−t/τ}.
        let a = 0.2;
        let run = Run::sample(T, |_| 0.0, |t| a * t * (-t / TAU).exp());
        let m = run.metrics(WHOLE);
        let step_metrics = [m.rise_time, m.time_to_90, m.overshoot_pct, m.peak_time];
        let step_metrics = [
            m.settling_time_2,
            m.settling_time_5,
            m.steady_state_error_pct,
        ]
        .into_iter()
        .chain(step_metrics);
        assert!(step_metrics.into_iter().all(|v| v.is_none()));
        // ∫ a t e^{−t/τ} dt over [0, T] = aτ²(1 − e^{−T/τ}(1 + T/τ)).
        let iae = a * TAU * TAU * (1.0 - (-T / TAU).exp() * (1.0 + T / TAU));
        assert_rel(Some(m.iae), iae, 1e-6);
        assert!(m.mse > 0.0);
        let json = serde_json::to_string(&m).unwrap();
        assert!(json.contains("\"rise_time\":null") && json.contains("\"settling_time_2\":null"));
        // Relative to a nominal 1 rad (Taskin), the steady-state error is defined.
        let m = run.metrics(WHOLE.with_scale(1.0));
        assert_rel(
            m.steady_state_error_pct,
            100.0 * a * T * (-T / TAU).exp(),
            1e-9,
        );
    }

    #[test]
    fn effort_indices_of_known_commands() {
        let (t, zeros) = ([0.0, 0.1, 0.2, 0.3, 0.4], [0.0; 5]);
        let u = [0.0, 1.0, -1.0, 2.0, 2.0];
        let series = AxisSeries {
            t: &t,
            reference: &zeros,
            output: &zeros,
            command: &u,
        };
        let m = axis_metrics(&series, &Window::new(0.0, 1.0));
        assert_eq!(m.tv, 1.0 + 2.0 + 3.0 + 0.0);
        // ZOH: each u_k over [t_k, t_{k+1}), up to the last sample.
        assert!((m.iac - 0.1 * (0.0 + 1.0 + 1.0 + 2.0)).abs() < 1e-12);
        let constant = AxisSeries {
            command: &[-0.7; 5],
            ..series
        };
        let m = axis_metrics(&constant, &Window::new(0.0, 1.0));
        assert!((m.iac - 0.7 * 0.4).abs() < 1e-12 && m.tv == 0.0);
        assert_eq!((m.mse, m.iae), (0.0, 0.0));
    }

    #[test]
    fn window_in_the_middle_ignores_the_rest() {
        // r = 1 on [2, 7), 0 elsewhere; y is a first-order step inside and junk outside.
        let inside = |t: f64| (2.0..7.0).contains(&t);
        let step = |t: f64| {
            if inside(t) {
                1.0 - (-(t - 2.0) / TAU).exp()
            } else {
                3.0
            }
        };
        let mut run = Run::sample(10.0, |t| if inside(t) { 1.0 } else { 0.0 }, step);
        run.u = run
            .t
            .iter()
            .map(|&t| if inside(t) { 0.5 } else { -4.0 })
            .collect();
        // Starting between samples still puts the step on the sample at 2 s.
        let m = run.metrics(Window::new(2.0 - DT / 10.0, 7.0));
        assert_rel(m.rise_time, TAU * 9f64.ln(), 1e-5);
        assert_rel(m.time_to_90, TAU * 10f64.ln(), 1e-5);
        assert_rel(m.settling_time_2, TAU * 50f64.ln(), 1e-5);
        // The last sample is at 7 − dt (the window is half-open).
        let last = 5.0 - DT;
        assert_rel(m.steady_state_error_pct, 100.0 * (-last / TAU).exp(), 1e-9);
        assert_rel(Some(m.iae), TAU * (1.0 - (-last / TAU).exp()), 1e-6);
        assert_rel(Some(m.iac), 0.5 * last, 1e-9);
        assert_eq!(m.tv, 0.0);
    }

    #[test]
    fn never_reaching_the_band_or_90_percent_is_none() {
        // Creeps to 80 % of the step and stays there.
        let run = Run::sample(T, |_| 1.0, |t| 0.8 * (1.0 - (-t / TAU).exp()));
        let m = run.metrics(WHOLE);
        assert_eq!(
            (m.rise_time, m.time_to_90, m.settling_time_5),
            (None, None, None)
        );
        assert_rel(m.steady_state_error_pct, 20.0, 1e-3);
        let half = time_to_fraction(&run.series(), &WHOLE, 0.5);
        assert_rel(half, TAU * (8f64 / 3.0).ln(), 1e-5);
        // A 25 % band is entered for good where 0.8(1 − e^{−t/τ}) = 0.75.
        assert_rel(
            settling_time(&run.series(), &WHOLE, 0.25),
            TAU * 16f64.ln(),
            1e-5,
        );
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let empty = AxisSeries {
            t: &[],
            reference: &[],
            output: &[],
            command: &[],
        };
        let m = axis_metrics(&empty, &Window::new(0.0, 1.0));
        assert_eq!((m.rise_time, m.steady_state_error_pct), (None, None));
        assert_eq!((m.mse, m.iae, m.iac, m.tv), (0.0, 0.0, 0.0, 0.0));
        let run = Run::sample(1.0, |_| 1.0, |t| t);
        let backwards = run.metrics(Window::new(1.0, 0.0));
        assert_eq!((backwards.rise_time, backwards.mse), (None, 0.0));
        let single = run.metrics(Window::new(0.5, 0.5 + DT / 2.0));
        assert_eq!((single.rise_time, single.settling_time_2), (None, None));
        // Cut to the 10 samples of the shortest slice, y never reaches 0.9.
        let short = AxisSeries {
            output: &run.y[..10],
            ..run.series()
        };
        assert_eq!(
            axis_metrics(&short, &Window::new(0.0, 1.0)).time_to_90,
            None
        );
        // A NaN output: no step metric, and the sums show it.
        let mut nan = Run::sample(1.0, |_| 1.0, |t| 1.0 - (-t / 0.1).exp());
        nan.y[300] = f64::NAN;
        let m = nan.metrics(Window::new(0.0, 2.0));
        assert_eq!(
            (m.rise_time, m.overshoot_pct, m.settling_time_5),
            (None, None, None)
        );
        assert!(m.iae.is_nan() && m.mse.is_nan());
    }
}
