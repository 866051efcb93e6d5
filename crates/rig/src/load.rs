//! Parsing a rig file: TOML syntax, the table layout of its kind, then [`crate::validate`].

use serde::Deserialize;

use crate::error::RigError;
use crate::schema::{
    Actuator, Ccpid, Check, Control, Dilqr, Encoder, Fuzzy, Lqr, PlantKind, PlausibilitySection,
    Profile, Stops, TrasPlant, TrasStops, TrmsPlant, TrmsStops,
};
use crate::{Plant, Rig};

/// The top-level keys of every rig file.
const COMMON_KEYS: [&str; 10] = [
    "name",
    "kind",
    "plant",
    "actuator",
    "encoder",
    "control",
    "plausibility",
    "stops",
    "profile",
    "check",
];

/// The controller tables of each kind.
pub(crate) fn controller_tables(kind: PlantKind) -> [&'static str; 2] {
    match kind {
        PlantKind::Trms => ["fuzzy", "lqr"],
        PlantKind::Tras => ["dilqr", "ccpid"],
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TrmsFile {
    name: String,
    #[allow(dead_code)] // checked before, from the table
    kind: PlantKind,
    plant: TrmsPlant,
    actuator: Actuator,
    encoder: Encoder,
    control: Control,
    plausibility: PlausibilitySection,
    #[serde(default)]
    stops: TrmsStops,
    fuzzy: Option<Fuzzy>,
    lqr: Option<Lqr>,
    profile: Option<Profile>,
    check: Option<Check>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TrasFile {
    name: String,
    #[allow(dead_code)] // checked before, from the table
    kind: PlantKind,
    plant: TrasPlant,
    actuator: Actuator,
    encoder: Encoder,
    control: Control,
    plausibility: PlausibilitySection,
    #[serde(default)]
    stops: TrasStops,
    dilqr: Option<Dilqr>,
    ccpid: Option<Ccpid>,
    profile: Option<Profile>,
    check: Option<Check>,
}

/// Parse and validate `text`; errors start with `origin` if given.
pub(crate) fn parse(text: &str, origin: Option<&str>) -> Result<Rig, RigError> {
    parse_unnamed(text).map_err(|e| e.at(origin))
}

fn parse_unnamed(text: &str) -> Result<Rig, RigError> {
    let table: toml::Table = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
    let kind = kind_of(&table)?;
    check_layout(&table, kind)?;
    check_numbers("", "", &toml::Value::Table(table))?;
    let rig = match kind {
        PlantKind::Trms => {
            let f: TrmsFile = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
            Rig {
                name: f.name,
                plant: Plant::Trms(f.plant),
                actuator: f.actuator,
                encoder: f.encoder,
                control: f.control,
                plausibility: f.plausibility,
                stops: Stops {
                    range: [f.stops.pitch, f.stops.yaw],
                },
                fuzzy: f.fuzzy,
                lqr: f.lqr,
                dilqr: None,
                ccpid: None,
                profile: f.profile,
                check: f.check,
            }
        }
        PlantKind::Tras => {
            let f: TrasFile = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
            Rig {
                name: f.name,
                plant: Plant::Tras(f.plant),
                actuator: f.actuator,
                encoder: f.encoder,
                control: f.control,
                plausibility: f.plausibility,
                stops: Stops {
                    range: [f.stops.horizontal, f.stops.vertical],
                },
                fuzzy: None,
                lqr: None,
                dilqr: f.dilqr,
                ccpid: f.ccpid,
                profile: f.profile,
                check: f.check,
            }
        }
    };
    crate::validate::check(&rig)?;
    Ok(rig)
}

fn kind_of(table: &toml::Table) -> Result<PlantKind, RigError> {
    let value = table
        .get("kind")
        .ok_or_else(|| RigError::new("missing key `kind` (\"trms\" or \"tras\")"))?;
    PlantKind::ALL
        .into_iter()
        .find(|k| value.as_str() == Some(k.name()))
        .ok_or_else(|| RigError::new(format!("kind = {value}: expected \"trms\" or \"tras\"")))
}

/// Unknown top-level keys, controller tables and `[stops]` axes of the other kind.
fn check_layout(table: &toml::Table, kind: PlantKind) -> Result<(), RigError> {
    if let Some(stops) = table.get("stops").and_then(toml::Value::as_table) {
        let own = kind.axes();
        for key in stops.keys() {
            if let Some(other) = PlantKind::ALL
                .into_iter()
                .find(|k| *k != kind && k.axes().contains(&key.as_str()))
            {
                return Err(RigError::new(format!(
                    "[stops] {key}: an axis of a {}, but this rig's kind is \"{}\" (its axes: {}, {})",
                    other.name(),
                    kind.name(),
                    own[0],
                    own[1]
                )));
            }
        }
    }
    let own = controller_tables(kind);
    for key in table.keys() {
        if COMMON_KEYS.contains(&key.as_str()) || own.contains(&key.as_str()) {
            continue;
        }
        if let Some(other) = PlantKind::ALL
            .into_iter()
            .find(|k| controller_tables(*k).contains(&key.as_str()))
        {
            return Err(RigError::new(format!(
                "[{key}] configures a {} controller, but this rig's kind is \"{}\" (its controllers: [{}], [{}])",
                other.name(),
                kind.name(),
                own[0],
                own[1]
            )));
        }
        return Err(RigError::new(format!(
            "unknown key `{key}` (expected {}, or the controller tables [{}], [{}])",
            COMMON_KEYS.join(", "),
            own[0],
            own[1]
        )));
    }
    Ok(())
}

/// Every number finite and, outside `[plant]` (which stays `f64`), within `f32` range: the
/// controllers and the firmware run in `f32`. `table` is `[name]` (or empty at the top),
/// `key` the key within it.
fn check_numbers(table: &str, key: &str, value: &toml::Value) -> Result<(), RigError> {
    let name = || match (table.is_empty(), key.is_empty()) {
        (true, _) => key.to_string(),
        (false, true) => table.to_string(),
        (false, false) => format!("{table} {key}"),
    };
    match value {
        toml::Value::Float(v) => {
            if !v.is_finite() {
                return Err(RigError::new(format!(
                    "{} = {v}: must be a finite number",
                    name()
                )));
            }
            if table != "[plant]" && v.abs() > f64::from(f32::MAX) {
                return Err(RigError::new(format!(
                    "{} = {v}: beyond the f32 range the controllers run in",
                    name()
                )));
            }
            Ok(())
        }
        toml::Value::Array(items) => items
            .iter()
            .enumerate()
            .try_for_each(|(i, item)| check_numbers(table, &format!("{key}[{i}]"), item)),
        toml::Value::Table(t) => t.iter().try_for_each(|(k, v)| {
            if v.is_table() && key.is_empty() {
                let sub = if table.is_empty() {
                    format!("[{k}]")
                } else {
                    format!("{}.{k}]", table.trim_end_matches(']'))
                };
                check_numbers(&sub, "", v)
            } else if key.is_empty() {
                check_numbers(table, k, v)
            } else {
                check_numbers(table, &format!("{key}.{k}"), v)
            }
        }),
        _ => Ok(()),
    }
}

/// One line: the table the error is in (the last header before it), its line, the message.
fn toml_error(text: &str, e: &toml::de::Error) -> RigError {
    let message = e
        .message()
        .replace("unknown field", "unknown key")
        .replace("missing field", "missing key");
    let Some(span) = e.span() else {
        return RigError::new(message);
    };
    let before = text.get(..span.start).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    // The header search includes the error's own line (a missing key points at its table).
    let line_end = text
        .get(span.start..)
        .and_then(|rest| rest.find('\n'))
        .map_or(text.len(), |n| span.start + n);
    let table = text
        .get(..line_end)
        .unwrap_or(text)
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .and_then(|l| l.split('#').next())
        .map(|l| format!("{} ", l.trim()))
        .unwrap_or_default();
    RigError::new(format!("{table}(line {line}): {message}"))
}
