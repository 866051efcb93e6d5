//! Scenarios from a TOML file (`--scenario-file FILE.toml`): per-axis segments of reference,
//! open-loop command and disturbances. Every built-in scenario is expressible in it: the files
//! in `scenarios/` are them, and a test checks that each gives the built-in's signals at every
//! tick. The format, with units, is in `docs/scenario-files.md`:
//!
//! ```toml
//! plant = "trms"                # or "tras"
//! duration = 80.0               # s
//! description = "..."           # optional
//! start = "rest"                # optional: from the rig's rest angles (default "zero": from 0)
//! [metrics]                     # optional: the window of the metrics, both axes
//! start = 0.0                   # s
//! end = 20.0                    # s (default: the duration)
//! scale = 1.0                   # rad: steady-state error relative to this (default: the step)
//! [reference]                   # rad; one list of segments per axis, by axis name
//! pitch = [{ at = 0.0, step = 1.0 }, { at = 40.0, sine = { amplitude = 1.0, frequency = 0.025 } }]
//! [command]                     # open loop instead: motor commands, plant input units
//! [input_disturbance]           # plant input units, added ahead of the actuator limits
//! [output_disturbance]          # rad, added to the measured angle
//! ```
//!
//! A segment applies from `at` (s) to the next segment's `at`; before the first an axis is 0.
//! Kinds: `step = V`, `square = { amplitude, frequency }`, `sine = { amplitude, frequency }`,
//! `ramp = { from, slope }` (through `from` at `at`), `prbs = { amplitude, bit_time, seed }`,
//! `chirp = { amplitude, f0, f1, sweep }`, `profile = "FILE.csv"` (time s, value; linear
//! between rows; relative to the scenario file), each with an optional `offset` added. Sine,
//! square, PRBS, chirp and profile run on the scenario's clock (t from the start of the run), so
//! a segment starting later continues them rather than restarting them.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use twinrotor_rig::UnknownPlant;
use twinrotor_rig::bounded::ReadError;

use crate::metrics::Window;
use crate::scenario::PlantDefaults as _;
use crate::scenario::{self, PlantKind, Scenario, ScenarioError, Start};
use crate::signal::Signal;

/// Largest scenario file, bytes (checked while reading).
pub const MAX_FILE_BYTES: u64 = 1 << 20;
/// Most segments per axis and signal.
const MAX_SEGMENTS: usize = 10_000;
/// Most rows of a profile CSV (16 MB of points).
pub const MAX_PROFILE_ROWS: usize = 1_000_000;
/// Largest profile CSV, bytes (checked while reading; 67 bytes per row at the row limit).
pub const MAX_PROFILE_BYTES: u64 = 64 << 20;
/// Longest scenario, s (a day: runs are bounded by their number of periods anyway).
const MAX_DURATION: f64 = 86_400.0;

/// Why a scenario could not be chosen or a scenario file was rejected: one line naming the file
/// and the key.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioFileError {
    /// Both `--scenario` and `--scenario-file` were given.
    #[error("give --scenario or --scenario-file, not both")]
    Both,
    /// The named built-in scenario does not exist.
    #[error(transparent)]
    Builtin(#[from] ScenarioError),
    /// The file could not be read.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// The file's text was rejected (the file name in front).
    #[error("{shown}: {source}")]
    InFile {
        /// The file as given.
        shown: String,
        /// Why.
        source: Box<ScenarioFileError>,
    },
    /// `plant` is not a plant name.
    #[error("plant: {0}")]
    Plant(#[source] UnknownPlant),
    /// A profile CSV could not be read (the key that names it in front).
    #[error("{key}: {source}")]
    Profile {
        /// The key of the profile.
        key: String,
        /// Why.
        source: ReadError,
    },
    /// A key or value was rejected: the one-line reason naming it.
    #[error("{0}")]
    Invalid(String),
}

/// The scenario of a run: the named built-in, the file, or the plant's default; one line
/// when both or neither make sense.
pub fn resolve(
    name: Option<&str>,
    file: Option<&Path>,
    plant: PlantKind,
) -> Result<Scenario, ScenarioFileError> {
    match (name, file) {
        (Some(_), Some(_)) => Err(ScenarioFileError::Both),
        (None, Some(path)) => load(path),
        (name, None) => Ok(scenario::find(name.unwrap_or(plant.default_scenario()))?),
    }
}

/// Read and check a scenario file. Its name is the file's stem; the scenario's name and
/// description live as long as the program (a run loads one file).
pub fn load(path: &Path) -> Result<Scenario, ScenarioFileError> {
    let shown = path.display();
    let text = twinrotor_rig::bounded::read_to_string(path, MAX_FILE_BYTES, "scenario file")?;
    let name = path.file_stem().map_or_else(
        || "scenario-file".into(),
        |s| s.to_string_lossy().into_owned(),
    );
    parse(&text, &name, path.parent().unwrap_or(Path::new("."))).map_err(|e| {
        ScenarioFileError::InFile {
            shown: shown.to_string(),
            source: Box::new(e),
        }
    })
}

/// Parse scenario-file text: `name` is the scenario's name, `dir` where profile CSVs are.
pub fn parse(text: &str, name: &str, dir: &Path) -> Result<Scenario, ScenarioFileError> {
    let file: File = toml::from_str(text).map_err(|e| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].lines().count().max(1));
        let message = e.message().replace('\n', " ");
        ScenarioFileError::Invalid(match line {
            Some(l) => format!("line {l}: {message}"),
            None => message,
        })
    })?;
    file.into_scenario(name, dir)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    plant: String,
    duration: f64,
    description: Option<String>,
    metrics: Option<Metrics>,
    #[serde(default)]
    reference: BTreeMap<String, Vec<Segment>>,
    command: Option<BTreeMap<String, Vec<Segment>>>,
    #[serde(default)]
    input_disturbance: BTreeMap<String, Vec<Segment>>,
    #[serde(default)]
    output_disturbance: BTreeMap<String, Vec<Segment>>,
    #[serde(default)]
    start: Start,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Metrics {
    start: Option<f64>,
    end: Option<f64>,
    scale: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Segment {
    at: f64,
    offset: Option<f64>,
    step: Option<f64>,
    square: Option<Periodic>,
    sine: Option<Periodic>,
    ramp: Option<Ramp>,
    prbs: Option<Prbs>,
    chirp: Option<Chirp>,
    profile: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Periodic {
    amplitude: f64,
    frequency: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Ramp {
    from: f64,
    slope: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Prbs {
    amplitude: f64,
    bit_time: f64,
    seed: u64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Chirp {
    amplitude: f64,
    f0: f64,
    f1: f64,
    sweep: f64,
}

/// `key` must be finite.
fn finite(key: &str, v: f64) -> Result<f64, ScenarioFileError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ScenarioFileError::Invalid(format!(
            "{key} must be a finite number, got {v}"
        )))
    }
}

/// `key` must be finite and positive.
fn positive(key: &str, v: f64) -> Result<f64, ScenarioFileError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(ScenarioFileError::Invalid(format!(
            "{key} must be a positive finite number, got {v}"
        )))
    }
}

impl File {
    fn into_scenario(self, name: &str, dir: &Path) -> Result<Scenario, ScenarioFileError> {
        let plant: PlantKind = self.plant.parse().map_err(ScenarioFileError::Plant)?;
        let duration = positive("duration", self.duration)?;
        if duration > MAX_DURATION {
            return Err(ScenarioFileError::Invalid(format!(
                "duration: {duration} s is longer than the longest scenario ({MAX_DURATION} s)"
            )));
        }
        let window = match &self.metrics {
            None => Window {
                start: 0.0,
                end: duration,
                scale: None,
            },
            Some(m) => {
                let start = finite("metrics.start", m.start.unwrap_or(0.0))?;
                let end = finite("metrics.end", m.end.unwrap_or(duration))?;
                if end <= start {
                    return Err(ScenarioFileError::Invalid(format!(
                        "metrics.end ({end} s) must be after metrics.start ({start} s)"
                    )));
                }
                let scale = m.scale.map(|s| positive("metrics.scale", s)).transpose()?;
                Window { start, end, scale }
            }
        };
        let axes = |section: &str, map: &BTreeMap<String, Vec<Segment>>| {
            axis_signals(section, map, plant, dir)
        };
        let command = self
            .command
            .as_ref()
            .map(|c| axes("command", c))
            .transpose()?;
        if command.is_some() && !self.reference.is_empty() {
            return Err(ScenarioFileError::Invalid(
                "reference: an open-loop scenario ([command]) has no reference; give one of the two"
                    .into(),
            ));
        }
        let description = self
            .description
            .unwrap_or_else(|| format!("scenario file {name}"));
        Ok(Scenario {
            // One scenario file per run: its strings live as long as the program.
            name: Box::leak(name.to_string().into_boxed_str()),
            description: Box::leak(description.into_boxed_str()),
            plant,
            duration,
            reference: axes("reference", &self.reference)?,
            input_disturbance: axes("input_disturbance", &self.input_disturbance)?,
            output_disturbance: axes("output_disturbance", &self.output_disturbance)?,
            windows: [window; 2],
            command,
            start: self.start,
        })
    }
}

/// The two axes' signals of a section (an axis not named is 0).
fn axis_signals(
    section: &str,
    map: &BTreeMap<String, Vec<Segment>>,
    plant: PlantKind,
    dir: &Path,
) -> Result<[Signal; 2], ScenarioFileError> {
    let axes = plant.axes();
    if let Some(unknown) = map.keys().find(|k| !axes.contains(&k.as_str())) {
        return Err(ScenarioFileError::Invalid(format!(
            "{section}.{unknown}: unknown axis for the {} (expected {} or {})",
            plant.name(),
            axes[0],
            axes[1]
        )));
    }
    let signal = |axis: &str| match map.get(axis) {
        None => Ok(Signal::Constant(0.0)),
        Some(segments) => segments_signal(&format!("{section}.{axis}"), segments, dir),
    };
    Ok([signal(axes[0])?, signal(axes[1])?])
}

/// One axis' segments as a signal: the segment's own signal when it is one from t = 0, else a
/// [`Signal::Piecewise`].
fn segments_signal(
    key: &str,
    segments: &[Segment],
    dir: &Path,
) -> Result<Signal, ScenarioFileError> {
    if segments.is_empty() {
        return Err(ScenarioFileError::Invalid(format!(
            "{key}: no segments (leave the axis out for 0)"
        )));
    }
    if segments.len() > MAX_SEGMENTS {
        return Err(ScenarioFileError::Invalid(format!(
            "{key}: {} segments, at most {MAX_SEGMENTS}",
            segments.len()
        )));
    }
    let mut pieces = Vec::with_capacity(segments.len());
    let mut last_at = f64::NEG_INFINITY;
    for (i, segment) in segments.iter().enumerate() {
        let key = format!("{key}[{i}]");
        let at = finite(&format!("{key}.at"), segment.at)?;
        if at < 0.0 || at <= last_at {
            return Err(ScenarioFileError::Invalid(format!(
                "{key}.at: {at} s must be >= 0 and after the previous segment's"
            )));
        }
        last_at = at;
        pieces.push((at, segment.signal(&key, dir)?));
    }
    match pieces.as_slice() {
        [(at, only)] if *at == 0.0 => Ok(only.clone()),
        _ => Ok(Signal::Piecewise(pieces)),
    }
}

impl Segment {
    fn signal(&self, key: &str, dir: &Path) -> Result<Signal, ScenarioFileError> {
        let kinds = [
            self.step.is_some(),
            self.square.is_some(),
            self.sine.is_some(),
            self.ramp.is_some(),
            self.prbs.is_some(),
            self.chirp.is_some(),
            self.profile.is_some(),
        ];
        if kinds.iter().filter(|&&k| k).count() != 1 {
            return Err(ScenarioFileError::Invalid(format!(
                "{key}: give exactly one of step, square, sine, ramp, prbs, chirp, profile"
            )));
        }
        let k = |field: &str| format!("{key}.{field}");
        let periodic = |kind: &str, p: &Periodic| -> Result<(f64, f64), ScenarioFileError> {
            Ok((
                finite(&k(&format!("{kind}.amplitude")), p.amplitude)?,
                positive(&k(&format!("{kind}.frequency")), p.frequency)?,
            ))
        };
        let signal = if let Some(v) = self.step {
            Signal::Constant(finite(&k("step"), v)?)
        } else if let Some(p) = &self.square {
            let (amplitude, frequency) = periodic("square", p)?;
            Signal::Square {
                amplitude,
                frequency,
            }
        } else if let Some(p) = &self.sine {
            let (amplitude, frequency) = periodic("sine", p)?;
            Signal::Sine {
                amplitude,
                frequency,
            }
        } else if let Some(r) = &self.ramp {
            Signal::Ramp {
                start: self.at,
                from: finite(&k("ramp.from"), r.from)?,
                slope: finite(&k("ramp.slope"), r.slope)?,
            }
        } else if let Some(p) = &self.prbs {
            Signal::Prbs {
                amplitude: finite(&k("prbs.amplitude"), p.amplitude)?,
                bit_time: positive(&k("prbs.bit_time"), p.bit_time)?,
                seed: p.seed,
            }
        } else if let Some(c) = &self.chirp {
            let frequency = |field: &str, v: f64| {
                let v = finite(&k(&format!("chirp.{field}")), v)?;
                if v < 0.0 {
                    return Err(ScenarioFileError::Invalid(format!(
                        "{}: must be >= 0 Hz, got {v}",
                        k(&format!("chirp.{field}"))
                    )));
                }
                Ok(v)
            };
            Signal::Chirp {
                amplitude: finite(&k("chirp.amplitude"), c.amplitude)?,
                f0: frequency("f0", c.f0)?,
                f1: frequency("f1", c.f1)?,
                sweep: positive(&k("chirp.sweep"), c.sweep)?,
            }
        } else {
            let file = self.profile.as_deref().unwrap_or_default();
            Signal::Table(read_profile(&k("profile"), &dir.join(file))?)
        };
        Ok(match self.offset {
            None => signal,
            Some(offset) => Signal::Sum(vec![
                Signal::Constant(finite(&k("offset"), offset)?),
                signal,
            ]),
        })
    }
}

/// A profile CSV: rows `time, value` (s and the signal's unit) of increasing time; a first
/// row that does not parse as numbers is a header. Read row by row within
/// [`MAX_PROFILE_BYTES`] and [`MAX_PROFILE_ROWS`].
fn read_profile(key: &str, path: &Path) -> Result<Vec<(f64, f64)>, ScenarioFileError> {
    let shown = path.display();
    let mut lines = twinrotor_rig::bounded::Lines::open(path, MAX_PROFILE_BYTES, "profile CSV")
        .map_err(|source| ScenarioFileError::Profile {
            key: key.to_string(),
            source,
        })?;
    let mut points: Vec<(f64, f64)> = Vec::new();
    while let Some((number, line)) =
        lines
            .next_line()
            .map_err(|source| ScenarioFileError::Profile {
                key: key.to_string(),
                source,
            })?
    {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let numbers: Option<Vec<f64>> = fields.iter().map(|f| f.parse().ok()).collect();
        let (t, v) = match (numbers.as_deref(), points.is_empty() && number == 1) {
            (Some(&[t, v]), _) => (t, v),
            (None, true) => continue,
            _ => {
                return Err(ScenarioFileError::Invalid(format!(
                    "{key}: {shown} line {number}: expected two numbers `time, value`"
                )));
            }
        };
        if !(t.is_finite() && v.is_finite()) {
            return Err(ScenarioFileError::Invalid(format!(
                "{key}: {shown} line {number}: non-finite value"
            )));
        }
        if points.last().is_some_and(|&(last, _)| t <= last) {
            return Err(ScenarioFileError::Invalid(format!(
                "{key}: {shown} line {number}: time {t} s does not increase"
            )));
        }
        if points.len() == MAX_PROFILE_ROWS {
            return Err(ScenarioFileError::Invalid(format!(
                "{key}: {shown} has more than {MAX_PROFILE_ROWS} rows, the limit of a profile CSV"
            )));
        }
        points.push((t, v));
    }
    if points.is_empty() {
        return Err(ScenarioFileError::Invalid(format!(
            "{key}: {shown} has no rows"
        )));
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped_dir() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios")
    }

    /// Every built-in scenario has its file in `scenarios/`, and the file gives the same
    /// scenario: plant, length, metric windows, and at every control tick the same reference
    /// (angle and rate), disturbances and open-loop commands, bit for bit. No other file is there.
    #[test]
    fn each_builtin_scenario_equals_its_file_at_every_tick() {
        let bits = |pairs: [(f64, f64); 2]| pairs.map(|(v, r)| [v.to_bits(), r.to_bits()]);
        let values = |signals: &[Signal; 2], t: f64| signals.each_ref().map(|s| s.eval(t));
        let builtin = scenario::all();
        for s in &builtin {
            let file = load(&shipped_dir().join(format!("{}.toml", s.name))).unwrap();
            assert_eq!(file.name, s.name);
            assert_eq!(file.description, s.description, "{}", s.name);
            assert_eq!(
                (file.plant, file.duration, file.windows),
                (s.plant, s.duration, s.windows),
                "{}",
                s.name
            );
            assert_eq!(file.command.is_some(), s.command.is_some(), "{}", s.name);
            assert_eq!(
                (file.start, s.start),
                (Start::Zero, Start::Zero),
                "{}",
                s.name
            );
            let dt = s.plant.default_dt();
            let ticks = (s.duration / dt).round() as u32;
            for k in 0..=ticks {
                let t = f64::from(k) * dt;
                let at = |x: &Scenario| {
                    [
                        bits(values(&x.reference, t)),
                        bits(values(&x.input_disturbance, t)),
                        bits(values(&x.output_disturbance, t)),
                        x.command
                            .as_ref()
                            .map_or([[0; 2]; 2], |c| bits(values(c, t))),
                    ]
                };
                assert_eq!(at(&file), at(s), "{} at t = {t}", s.name);
            }
        }
        let mut files: Vec<String> = std::fs::read_dir(shipped_dir())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        files.sort();
        let mut expected: Vec<String> =
            builtin.iter().map(|s| format!("{}.toml", s.name)).collect();
        expected.sort();
        assert_eq!(files, expected);
    }

    #[test]
    fn segments_profiles_and_offsets_build_the_signal() {
        let dir = std::env::temp_dir().join(format!("scenario-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("p.csv"), "t_s,value\n0,0\n10,1\n").unwrap();
        let s = parse(
            r#"
            plant = "tras"
            duration = 30.0
            [reference]
            horizontal = [
                { at = 0.0, ramp = { from = 0.0, slope = 0.1 } },
                { at = 5.0, profile = "p.csv", offset = 1.0 },
                { at = 20.0, step = -0.5 },
            ]
            [input_disturbance]
            vertical = [{ at = 2.0, sine = { amplitude = 0.1, frequency = 1.0 } }]
            "#,
            "mine",
            &dir,
        )
        .unwrap();
        let r = &s.reference[0];
        assert_eq!(r.eval(2.0), (0.2, 0.1));
        assert_eq!(r.eval(7.5), (1.75, 0.1));
        assert_eq!(r.eval(25.0), (-0.5, 0.0));
        assert_eq!(s.reference[1], Signal::Constant(0.0));
        assert_eq!(s.input_disturbance[1].value(1.0), 0.0);
        assert!((s.input_disturbance[1].value(2.25) - 0.1).abs() < 1e-12);
        assert_eq!(
            (s.name, s.plant, s.command.is_none()),
            ("mine", PlantKind::Tras, true)
        );
        assert_eq!(s.windows[0].end, 30.0);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Each mistake is one line that names the key.
    #[test]
    fn mistakes_are_one_line_naming_the_key() {
        let base = "plant = \"trms\"\nduration = 10.0\n";
        let err = |extra: &str| {
            let e = parse(&format!("{base}{extra}"), "x", Path::new("."))
                .unwrap_err()
                .to_string();
            assert!(!e.contains('\n'), "{e}");
            e
        };
        assert!(err("speed = 3\n").contains("unknown field `speed`"));
        assert!(err("[reference]\nroll = [{ at = 0.0, step = 1.0 }]\n").contains("reference.roll"));
        assert!(
            err("[reference]\npitch = [{ at = 1.0, step = 1.0 }, { at = 1.0, step = 0.0 }]\n")
                .contains("reference.pitch[1].at")
        );
        assert!(
            err("[reference]\npitch = [{ at = 0.0, step = 1.0, sine = { amplitude = 1.0, frequency = 1.0 } }]\n")
                .contains("reference.pitch[0]: give exactly one")
        );
        assert!(
            err("[reference]\npitch = [{ at = 0.0, sine = { amplitude = 1.0, frequency = -1.0 } }]\n")
                .contains("reference.pitch[0].sine.frequency")
        );
        assert!(
            err("[command]\npitch = [{ at = 0.0, step = 1.0 }]\n[reference]\npitch = [{ at = 0.0, step = 1.0 }]\n")
                .contains("open-loop")
        );
        assert!(err("[metrics]\nstart = 5.0\nend = 1.0\n").contains("metrics.end"));
        assert!(
            err("[reference]\npitch = [{ at = 0.0, profile = \"missing.csv\" }]\n")
                .contains("reference.pitch[0].profile")
        );
        assert!(err("start = \"up\"\n").contains("expected `zero` or `rest`"));
        let rest = parse(&format!("{base}start = \"rest\"\n"), "x", Path::new("."));
        assert_eq!(rest.unwrap().start, Start::Rest);
        let e = parse("plant = \"trms\"\n", "x", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("duration"), "{e}");
        let e = parse("plant = \"heli\"\nduration = 1.0\n", "x", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("plant: unknown plant 'heli'"), "{e}");
        let e = parse(&base.replace("10.0", "nan"), "x", Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("duration"), "{e}");
    }
}
