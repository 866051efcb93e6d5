//! What one control tick of a run is, where it goes, and the run's settings: the types the
//! closed loop ([`crate::sim`]), the fault injection, the metrics and every recorder share.

use std::io::Write;

use crate::metrics::AxisSeries;
use crate::scenario::PlantDefaults as _;
use crate::scenario::{PlantKind, Scenario};
use twinrotor_rig::readable;

/// Most control ticks of one run (10⁸: about a day of the TRMS at 1 kHz; at ≈ 0.3 µs per tick
/// half a minute of CPU, and 8.8 GB if it were recorded).
pub const MAX_TICKS: f64 = 1e8;
/// Most RK4 steps per control period (1000 steps of 1 µs at the TRMS's 1 ms: far below any
/// time constant of either rig, more only burns time).
pub const MAX_SUBSTEPS: u32 = 1000;
/// Most RK4 steps of one run (ticks × substeps), so that no setting runs for hours.
pub const MAX_RK4_STEPS: f64 = 1e9;
/// Largest standard deviation of the angle measurement noise, rad. Every measured axis of both
/// rigs moves within a few rad (the pitch beams within about ±1 rad), so noise beyond 1 rad
/// drowns the whole range and no longer describes a sensor.
pub const MAX_NOISE_STD: f64 = 1.0;

/// Why a [`SimConfig`] cannot run: one line naming the setting and its allowed range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// The control period or the duration is not a positive finite number.
    #[error("{what} must be a positive finite number, got {}", readable(*value))]
    NotPositive {
        /// Which setting.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The control period is longer than the plant's dynamics allow.
    #[error("control period {} s is beyond the plant's dynamics (at most {max_dt} s)", readable(*dt))]
    BeyondDynamics {
        /// The control period, s.
        dt: f64,
        /// The longest the plant allows, s.
        max_dt: f64,
    },
    /// The control period is longer than the run.
    #[error("control period {} s is longer than the run ({} s)", readable(*dt), readable(*duration))]
    LongerThanRun {
        /// The control period, s.
        dt: f64,
        /// The run's length, s.
        duration: f64,
    },
    /// More control periods than [`MAX_TICKS`] (the number of them).
    #[error(
        "{0:.3e} control periods (duration / dt) exceed the maximum {MAX_TICKS:e}: use a \
         longer period or a shorter run"
    )]
    TooManyTicks(f64),
    /// RK4 steps per period outside `1..=MAX_SUBSTEPS` (the number given).
    #[error("substeps must be between 1 and {MAX_SUBSTEPS}, got {0}")]
    Substeps(u32),
    /// More RK4 steps than [`MAX_RK4_STEPS`] (the number of them).
    #[error(
        "{0:.3e} RK4 steps (duration / dt x substeps) exceed the maximum {MAX_RK4_STEPS:e}: \
         use fewer substeps or a shorter run"
    )]
    TooManySteps(f64),
    /// Noise outside `[0, MAX_NOISE_STD]` rad (the value given).
    #[error("noise must be between 0 and {MAX_NOISE_STD} rad, got {}", readable(*.0))]
    Noise(f64),
}

/// Why a [`TickSink`] stopped a run.
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    /// Writing a CSV row failed.
    #[error("writing the CSV failed: {0}")]
    Csv(#[source] std::io::Error),
    /// Writing a named file failed.
    #[error("writing {shown} failed: {source}")]
    File {
        /// The file as given.
        shown: String,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The sink ended the run on purpose (a run left its plausible range, the other end of a
    /// twin run stopped): why.
    #[error("{0}")]
    Stopped(&'static str),
}

/// How to run a scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    /// Control period, s.
    pub dt: f64,
    /// RK4 steps per control period (the plant may integrate finer than it is controlled).
    pub substeps: u32,
    /// Run length, s.
    pub duration: f64,
    /// Standard deviation of the white Gaussian noise added to each measured angle, rad.
    pub noise_std: f64,
    /// Seed of the noise generator (runs are reproducible).
    pub seed: u64,
    /// Report the measured angles as the rig's quadrature counters do: truncated to the count
    /// below in the counting direction, counted from `[encoder] rest_angle` ([`crate::counter`]).
    pub quantise: bool,
    /// Longest meaningful control period for the plant, s ([`crate::scenario::PlantKind::max_dt`]).
    pub max_dt: f64,
}

impl SimConfig {
    /// The defaults for a scenario: its plant's control period, one RK4 step per period, the
    /// scenario's length, no noise, no quantisation.
    pub fn for_scenario(scenario: &Scenario) -> Self {
        Self {
            dt: scenario.plant.default_dt(),
            substeps: 1,
            duration: scenario.duration,
            noise_std: 0.0,
            seed: 0,
            quantise: false,
            max_dt: scenario.plant.max_dt(),
        }
    }

    /// Check the configuration, with a one-line reason when it is unusable.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let positive = |value: f64, what: &'static str| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(ConfigError::NotPositive { what, value })
            }
        };
        positive(self.dt, "control period (dt)")?;
        positive(self.duration, "duration")?;
        if self.dt > self.max_dt {
            return Err(ConfigError::BeyondDynamics {
                dt: self.dt,
                max_dt: self.max_dt,
            });
        }
        if self.dt > self.duration {
            return Err(ConfigError::LongerThanRun {
                dt: self.dt,
                duration: self.duration,
            });
        }
        let ticks = self.duration / self.dt;
        if ticks > MAX_TICKS {
            return Err(ConfigError::TooManyTicks(ticks));
        }
        if !(1..=MAX_SUBSTEPS).contains(&self.substeps) {
            return Err(ConfigError::Substeps(self.substeps));
        }
        let steps = ticks * f64::from(self.substeps);
        if steps > MAX_RK4_STEPS {
            return Err(ConfigError::TooManySteps(steps));
        }
        if !(self.noise_std.is_finite() && (0.0..=MAX_NOISE_STD).contains(&self.noise_std)) {
            return Err(ConfigError::Noise(self.noise_std));
        }
        Ok(())
    }

    /// Number of recorded ticks (`t = 0, dt, …, duration`).
    pub fn ticks(&self) -> usize {
        (self.duration / self.dt).round() as usize + 1
    }
}

/// One control tick as the simulator sees it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tick {
    /// Time, s.
    pub t: f64,
    /// Reference (angle, rate) per axis, rad and rad/s.
    pub reference: [(f64, f64); 2],
    /// Controlled angle per axis (plant angle plus output disturbance, without sensor noise), rad.
    pub angle: [f64; 2],
    /// Angular rate per axis, rad/s.
    pub rate: [f64; 2],
    /// Command the controller issued per axis (plant input units).
    pub command: [f64; 2],
    /// Angle per axis as the sensors reported it (with the configured noise and encoder
    /// quantisation, before any injected fault), rad.
    pub measured: [f64; 2],
}

/// Whatever consumes a run tick by tick.
pub trait TickSink {
    /// Take the next tick; an error stops the run.
    fn record(&mut self, tick: &Tick) -> Result<(), SinkError>;
}

impl<S: TickSink + ?Sized> TickSink for &mut S {
    fn record(&mut self, tick: &Tick) -> Result<(), SinkError> {
        (**self).record(tick)
    }
}

impl<A: TickSink, B: TickSink> TickSink for (A, B) {
    fn record(&mut self, tick: &Tick) -> Result<(), SinkError> {
        self.0.record(tick)?;
        self.1.record(tick)
    }
}

impl<S: TickSink> TickSink for Option<S> {
    fn record(&mut self, tick: &Tick) -> Result<(), SinkError> {
        self.as_mut().map_or(Ok(()), |s| s.record(tick))
    }
}

/// A recorded run, one entry per control tick (struct of arrays, per axis).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// Tick times, s.
    pub t: Vec<f64>,
    /// Reference angle per axis, rad.
    pub reference: [Vec<f64>; 2],
    /// Reference rate per axis, rad/s.
    pub reference_rate: [Vec<f64>; 2],
    /// Controlled angle per axis (plant angle plus output disturbance, without sensor noise), rad.
    pub angle: [Vec<f64>; 2],
    /// Angular rate per axis, rad/s.
    pub rate: [Vec<f64>; 2],
    /// Command the controller issued per axis (plant input units).
    pub command: [Vec<f64>; 2],
    /// Angle per axis as the sensors reported it, rad ([`Tick::measured`]).
    pub measured: [Vec<f64>; 2],
}

impl Trajectory {
    /// An empty trajectory with room for `n` ticks.
    pub fn with_capacity(n: usize) -> Self {
        let v = || [Vec::with_capacity(n), Vec::with_capacity(n)];
        Self {
            t: Vec::with_capacity(n),
            reference: v(),
            reference_rate: v(),
            angle: v(),
            rate: v(),
            command: v(),
            measured: v(),
        }
    }

    /// Record one tick: time, reference (angle, rate), controlled angle, rate and command per
    /// axis; the measured angle is the controlled one (no sensor model).
    pub fn push(
        &mut self,
        t: f64,
        reference: [(f64, f64); 2],
        angle: [f64; 2],
        rate: [f64; 2],
        command: [f64; 2],
    ) {
        self.t.push(t);
        for i in 0..2 {
            self.reference[i].push(reference[i].0);
            self.reference_rate[i].push(reference[i].1);
            self.angle[i].push(angle[i]);
            self.rate[i].push(rate[i]);
            self.command[i].push(command[i]);
            self.measured[i].push(angle[i]);
        }
    }

    /// Number of ticks.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether no tick is recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Tick `k`, if recorded.
    pub fn tick(&self, k: usize) -> Option<Tick> {
        let at = |v: &[Vec<f64>; 2]| Some([*v[0].get(k)?, *v[1].get(k)?]);
        let (r, rd) = (at(&self.reference)?, at(&self.reference_rate)?);
        Some(Tick {
            t: *self.t.get(k)?,
            reference: [(r[0], rd[0]), (r[1], rd[1])],
            angle: at(&self.angle)?,
            rate: at(&self.rate)?,
            command: at(&self.command)?,
            measured: at(&self.measured)?,
        })
    }

    /// The recorded ticks in order.
    pub fn ticks(&self) -> impl Iterator<Item = Tick> + '_ {
        (0..self.len()).map_while(|k| self.tick(k))
    }

    /// Feed the recorded ticks to `sink`, as if the run happened again.
    pub fn replay(&self, sink: &mut impl TickSink) -> Result<(), SinkError> {
        self.ticks().try_for_each(|tick| sink.record(&tick))
    }

    /// Axis `i` (0 or 1) as the metrics see it: reference, controlled angle, command.
    pub fn axis(&self, i: usize) -> AxisSeries<'_> {
        AxisSeries {
            t: &self.t,
            reference: &self.reference[i],
            output: &self.angle[i],
            command: &self.command[i],
        }
    }

    /// Write the trajectory of a `plant` run as CSV (the format of [`CsvWriter`]).
    pub fn write_csv(&self, plant: PlantKind, out: impl Write) -> std::io::Result<()> {
        let mut csv = CsvWriter::new(out, plant)?;
        for tick in self.ticks() {
            csv.write(&tick)?;
        }
        csv.finish()
    }
}

impl TickSink for Trajectory {
    fn record(&mut self, tick: &Tick) -> Result<(), SinkError> {
        self.push(tick.t, tick.reference, tick.angle, tick.rate, tick.command);
        for (recorded, &m) in self.measured.iter_mut().zip(&tick.measured) {
            if let Some(last) = recorded.last_mut() {
                *last = m;
            }
        }
        Ok(())
    }
}

/// Writes a run as CSV while it runs, one row per tick; each column name ends in its unit:
/// `t_s, r_<axis>_rad…, rdot_<axis>_rad_s…, y_<axis>_rad…, ydot_<axis>_rad_s…,
/// u_<axis>_<V|normalised>…, meas_<axis>_rad…` (shortest round-trip decimal representation of
/// each value): time, reference angle and rate, controlled angle and rate, the command, and the
/// angle as measured (noise, quantisation). `t_s`, `u_…` and `meas_…` are the experiment log
/// that `identify` reads (docs/identification.md).
#[derive(Debug)]
pub struct CsvWriter<W: Write> {
    out: W,
}

impl<W: Write> CsvWriter<W> {
    /// What was written so far (the closed loop's tests compare it with a recorded run).
    #[cfg(test)]
    pub(crate) fn written(&self) -> &W {
        &self.out
    }

    /// Write the header for a run of `plant` (its axis names and input unit).
    pub fn new(mut out: W, plant: PlantKind) -> std::io::Result<Self> {
        let ([a, b], u) = (plant.axes(), plant.input_unit());
        writeln!(
            out,
            "t_s,r_{a}_rad,r_{b}_rad,rdot_{a}_rad_s,rdot_{b}_rad_s,y_{a}_rad,y_{b}_rad,\
             ydot_{a}_rad_s,ydot_{b}_rad_s,u_{a}_{u},u_{b}_{u},meas_{a}_rad,meas_{b}_rad"
        )?;
        Ok(Self { out })
    }

    /// Write one row.
    pub fn write(&mut self, tick: &Tick) -> std::io::Result<()> {
        let [(r0, rd0), (r1, rd1)] = tick.reference;
        write!(self.out, "{},{r0},{r1},{rd0},{rd1}", tick.t)?;
        for pair in [tick.angle, tick.rate, tick.command, tick.measured] {
            write!(self.out, ",{},{}", pair[0], pair[1])?;
        }
        writeln!(self.out)
    }

    /// Flush what is buffered.
    pub fn finish(mut self) -> std::io::Result<()> {
        self.out.flush()
    }

    /// The writer, with everything written.
    pub fn into_inner(self) -> W {
        self.out
    }
}

impl<W: Write> TickSink for CsvWriter<W> {
    fn record(&mut self, tick: &Tick) -> Result<(), SinkError> {
        self.write(tick).map_err(SinkError::Csv)
    }
}
