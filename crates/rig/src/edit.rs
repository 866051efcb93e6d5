//! Reading and changing `[plant]` values by key, and writing a rig back out (fresh, or over
//! the file it came from with its comments kept).

use crate::error::RigError;
use crate::schema::{PlantKind, TrasPlant, TrmsPlant};
use crate::{Plant, Rig};

const TRMS_KEYS: [&str; 11] = [
    "j_p", "j_y", "b_p", "b_y", "k_pp", "k_py", "k_yy", "k_yp", "l_cm", "m", "g",
];
const TRAS_KEYS: [&str; 20] = [
    "l_t",
    "l_m",
    "k_h",
    "k_v",
    "j_h",
    "j_v",
    "i_h",
    "i_v",
    "a1",
    "a2",
    "g_cos",
    "g_sin",
    "j_h_fixed",
    "k_vh",
    "k_hv",
    "c_g",
    "f_h",
    "h_h",
    "f_v",
    "h_v",
];

pub(crate) fn plant_keys(kind: PlantKind) -> &'static [&'static str] {
    match kind {
        PlantKind::Trms => &TRMS_KEYS,
        PlantKind::Tras => &TRAS_KEYS,
    }
}

/// A change of one `[plant]` value.
pub(crate) enum Change {
    /// Set a scalar.
    Set(f64),
    /// Multiply a scalar or every coefficient of a curve.
    Scale(f64),
}

fn plant_table(plant: &Plant) -> Result<toml::Table, RigError> {
    let value = match plant {
        Plant::Trms(p) => toml::Value::try_from(p),
        Plant::Tras(p) => toml::Value::try_from(p),
    };
    match value {
        Ok(toml::Value::Table(t)) => Ok(t),
        _ => Err(RigError::new("[plant]: cannot be represented as a table")),
    }
}

fn unknown_key(rig: &Rig, key: &str) -> RigError {
    RigError::new(format!(
        "[plant] has no numeric key `{key}` for a {} (keys: {})",
        rig.kind().name(),
        plant_keys(rig.kind()).join(", ")
    ))
}

pub(crate) fn plant_get(rig: &Rig, key: &str) -> Result<f64, RigError> {
    let table = plant_table(&rig.plant)?;
    match table.get(key) {
        Some(toml::Value::Float(v)) if plant_keys(rig.kind()).contains(&key) => Ok(*v),
        Some(toml::Value::Array(_)) if plant_keys(rig.kind()).contains(&key) => {
            Err(RigError::new(format!(
                "[plant] {key} is a curve (6 coefficients), not a scalar: read it from the rig's `plant`"
            )))
        }
        _ => Err(unknown_key(rig, key)),
    }
}

pub(crate) fn plant_set(rig: &Rig, key: &str, change: Change) -> Result<Rig, RigError> {
    if !plant_keys(rig.kind()).contains(&key) {
        return Err(unknown_key(rig, key));
    }
    let mut table = plant_table(&rig.plant)?;
    let scale = |v: f64, k: f64| toml::Value::Float(v * k);
    let new = match (table.get(key), change) {
        (Some(toml::Value::Float(_)), Change::Set(v)) => toml::Value::Float(v),
        (Some(toml::Value::Float(old)), Change::Scale(k)) => scale(*old, k),
        (Some(toml::Value::Array(items)), Change::Scale(k)) => toml::Value::Array(
            items
                .iter()
                .map(|c| scale(c.as_float().unwrap_or(f64::NAN), k))
                .collect(),
        ),
        (Some(toml::Value::Array(_)), Change::Set(_)) => {
            return Err(RigError::new(format!(
                "[plant] {key} is a curve (6 coefficients): scale it, it cannot be set to one number"
            )));
        }
        _ => return Err(unknown_key(rig, key)),
    };
    if let toml::Value::Float(v) = new
        && !v.is_finite()
    {
        return Err(RigError::new(format!(
            "[plant] {key} = {v}: must be a finite number"
        )));
    }
    if let toml::Value::Array(items) = &new
        && items
            .iter()
            .any(|c| !c.as_float().is_some_and(f64::is_finite))
    {
        return Err(RigError::new(format!(
            "[plant] {key}: every coefficient must be finite"
        )));
    }
    table.insert(key.to_string(), new);
    let value = toml::Value::Table(table);
    let plant = match rig.kind() {
        PlantKind::Trms => value.try_into::<TrmsPlant>().map(Plant::Trms),
        PlantKind::Tras => value.try_into::<TrasPlant>().map(Plant::Tras),
    }
    .map_err(|e| RigError::new(format!("[plant] {key}: {}", e.message())))?;
    let changed = Rig {
        plant,
        ..rig.clone()
    };
    crate::validate::check(&changed)?;
    Ok(changed)
}

/// The rig as a TOML table, in the file's order.
fn to_table(rig: &Rig) -> toml::Table {
    fn put<T: serde::Serialize>(t: &mut toml::Table, key: &str, value: &T) {
        // Every section is a plain struct of numbers, strings and booleans: always a value.
        if let Ok(v) = toml::Value::try_from(value) {
            t.insert(key.to_string(), v);
        }
    }
    let mut t = toml::Table::new();
    put(&mut t, "name", &rig.name);
    put(&mut t, "kind", &rig.kind());
    match &rig.plant {
        Plant::Trms(p) => put(&mut t, "plant", p),
        Plant::Tras(p) => put(&mut t, "plant", p),
    }
    put(&mut t, "actuator", &rig.actuator);
    put(&mut t, "encoder", &rig.encoder);
    put(&mut t, "control", &rig.control);
    put(&mut t, "plausibility", &rig.plausibility);
    if rig.stops.any() {
        let mut stops = toml::Table::new();
        for (axis, range) in rig.kind().axes().iter().zip(&rig.stops.range) {
            if let Some(r) = range {
                put(&mut stops, axis, r);
            }
        }
        t.insert("stops".to_string(), toml::Value::Table(stops));
    }
    if let Some(s) = &rig.fuzzy {
        put(&mut t, "fuzzy", s);
    }
    if let Some(s) = &rig.lqr {
        put(&mut t, "lqr", s);
    }
    if let Some(s) = &rig.dilqr {
        put(&mut t, "dilqr", s);
    }
    if let Some(s) = &rig.ccpid {
        put(&mut t, "ccpid", s);
    }
    if let Some(s) = &rig.check {
        put(&mut t, "check", s);
    }
    if let Some(s) = &rig.profile {
        put(&mut t, "profile", s);
    }
    t
}

pub(crate) fn to_toml(rig: &Rig) -> String {
    toml::to_string(&to_table(rig)).unwrap_or_default()
}

/// Whether two TOML values are equal as values (not as text: `1.64e-4` = `0.000164`).
fn same_value(a: &toml_edit::Value, b: &toml_edit::Value) -> bool {
    let parse = |v: &toml_edit::Value| {
        let text = format!("v = {}", v.clone().decorated("", ""));
        toml::from_str::<toml::Table>(&text).ok()
    };
    match (parse(a), parse(b)) {
        (Some(x), Some(y)) => x == y,
        _ => false,
    }
}

/// Write the values of `new` into `old`, keeping `old`'s comments and layout where a value is
/// unchanged, and its decoration where one changed.
fn merge(old: &mut toml_edit::Table, new: &toml_edit::Table) {
    let stale: Vec<String> = old
        .iter()
        .filter(|(k, _)| !new.contains_key(k))
        .map(|(k, _)| k.to_string())
        .collect();
    for key in stale {
        old.remove(&key);
    }
    for (key, item) in new.iter() {
        match (old.get_mut(key), item) {
            (Some(toml_edit::Item::Table(o)), toml_edit::Item::Table(n)) => merge(o, n),
            (Some(toml_edit::Item::Value(o)), toml_edit::Item::Value(n)) => {
                if !same_value(o, n) {
                    let decor = o.decor().clone();
                    *o = n.clone();
                    *o.decor_mut() = decor;
                }
            }
            (Some(slot), _) => *slot = item.clone(),
            (None, _) => {
                old.insert(key, item.clone());
            }
        }
    }
}

pub(crate) fn update_toml(rig: &Rig, original: &str) -> Result<String, RigError> {
    let mut doc: toml_edit::DocumentMut = original.parse().map_err(|e: toml_edit::TomlError| {
        RigError::new(format!("the original file: {}", e.message()))
    })?;
    let fresh: toml_edit::DocumentMut = to_toml(rig)
        .parse()
        .map_err(|e: toml_edit::TomlError| RigError::new(format!("internal: {}", e.message())))?;
    merge(doc.as_table_mut(), fresh.as_table());
    Ok(doc.to_string())
}
