//! The rig file: one TOML description of a twin-rotor rig, from which the simulator, the
//! design tools and the firmware's build script take every number of that rig.
//!
//! A rig file names its plant model (`kind = "trms"` or `"tras"`) and holds, in tables, every
//! physical parameter of that model (`[plant]`), the actuator limits (`[actuator]`), the
//! encoders (`[encoder]`), the control period (`[control]`), what the rig can physically
//! produce (`[plausibility]`), optionally its mechanical stops (`[stops]`) and the settings of
//! the controllers of its kind (`[fuzzy]`, `[lqr]` for the TRMS; `[dilqr]`, `[ccpid]` for the
//! TRAS). The schema with every key and
//! unit is [`schema`]; `docs/rig-file.md` in the repository documents it for users.
//!
//! [`Rig::from_toml`] parses and validates: an unknown or missing key, a value of the wrong
//! type, a non-finite number, a physically impossible value (a negative mass, zero encoder
//! counts, ...) or a controller table of the other plant kind is a [`RigError`] whose one-line
//! message names the key. A [`Rig`] that exists is valid.
//!
//! The papers' rigs are embedded ([`Rig::paper`], texts in [`paper_text`], named presets in
//! [`papers`]): they are the defaults of every tool, and the repository's `rigs/` files are
//! their only copy.
//!
//! ```
//! use twinrotor_rig::{PlantKind, Rig};
//!
//! let rig = Rig::paper(PlantKind::Trms);
//! let m = rig.plant_get("m")?;
//! let heavier = rig.with_plant("m", 1.1 * m)?;
//! assert_eq!(heavier.trms_params().map(|p| p.m), Some(1.1 * m));
//! // A mass cannot be negative: the error names the key.
//! let err = rig.with_plant("m", -1.0).unwrap_err();
//! assert!(err.to_string().contains("[plant] m"), "{err}");
//! # Ok::<(), twinrotor_rig::RigError>(())
//! ```

pub mod bounded;
pub mod codegen;
mod convert;
mod edit;
mod error;
mod load;
pub mod papers;
pub mod schema;
mod text;
mod validate;

pub use convert::{tras_rest_linearisation, trms_hover_linearisation};
pub use error::RigError;
pub use schema::{PlantKind, UnknownPlant};
pub use text::readable;
pub use validate::period_rule;

use schema::{
    Actuator, Ccpid, Check, Control, Dilqr, Encoder, Fuzzy, Lqr, PlausibilitySection, Profile,
    Stops, TrasPlant, TrmsPlant,
};

// One per rig, never in a collection: boxing the larger variant would buy nothing
// (`clippy::large_enum_variant` is allowed below).
/// The `[plant]` table of either kind.
///
/// ```
/// use twinrotor_rig::{Plant, PlantKind, Rig};
///
/// let Plant::Tras(plant) = Rig::paper(PlantKind::Tras).plant else {
///     panic!("the TRAS paper rig has a TRAS plant")
/// };
/// assert!(plant.geometric && plant.j_h_fixed < plant.j_h);
/// ```
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Plant {
    /// A TRMS.
    Trms(TrmsPlant),
    /// A TRAS.
    Tras(TrasPlant),
}

/// A validated rig (see the crate docs). Fields are public for reading; change a rig through
/// [`Rig::with_plant`] or build a new one with [`Rig::from_toml`], which validate.
///
/// ```
/// use twinrotor_rig::{PlantKind, Rig};
///
/// let rig = Rig::paper(PlantKind::Tras);
/// assert!(rig.fuzzy.is_none() && rig.dilqr.is_some()); // the TRAS's controllers
/// assert_eq!(rig.firmware_constants().period_us(), 10_000);
/// assert_eq!(Rig::controller_tables(PlantKind::Tras), ["dilqr", "ccpid"]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Rig {
    /// Free-text name (`name`).
    pub name: String,
    /// `[plant]`, whose variant is `kind`.
    pub plant: Plant,
    /// `[actuator]`.
    pub actuator: Actuator,
    /// `[encoder]`.
    pub encoder: Encoder,
    /// `[control]`.
    pub control: Control,
    /// `[plausibility]`.
    pub plausibility: PlausibilitySection,
    /// `[stops]` (none on an axis it does not name, or without the table).
    pub stops: Stops,
    /// `[fuzzy]` (TRMS only), if present.
    pub fuzzy: Option<Fuzzy>,
    /// `[lqr]` (TRMS only), if present.
    pub lqr: Option<Lqr>,
    /// `[dilqr]` (TRAS only), if present.
    pub dilqr: Option<Dilqr>,
    /// `[ccpid]` (TRAS only), if present.
    pub ccpid: Option<Ccpid>,
    /// `[profile]`, if present: the standalone mode's reference steps.
    pub profile: Option<Profile>,
    /// `[check]`, if present: the bring-up check's pulses.
    pub check: Option<Check>,
}

/// The text of the paper's rig of `kind`: `rigs/taskin-quanser-2dof.toml` (TRMS) or
/// `rigs/inteco-tras.toml` (TRAS), embedded at compile time.
///
/// ```
/// use twinrotor_rig::{PlantKind, paper_path, paper_text};
///
/// assert!(paper_text(PlantKind::Tras).contains("kind = \"tras\""));
/// assert_eq!(paper_path(PlantKind::Trms), "rigs/taskin-quanser-2dof.toml");
/// ```
pub fn paper_text(kind: PlantKind) -> &'static str {
    match kind {
        PlantKind::Trms => include_str!("../../../rigs/taskin-quanser-2dof.toml"),
        PlantKind::Tras => include_str!("../../../rigs/inteco-tras.toml"),
    }
}

/// The repository path of the paper's rig of `kind` (relative to the repository root).
pub fn paper_path(kind: PlantKind) -> &'static str {
    match kind {
        PlantKind::Trms => "rigs/taskin-quanser-2dof.toml",
        PlantKind::Tras => "rigs/inteco-tras.toml",
    }
}

impl Rig {
    /// The paper's rig of `kind` ([`paper_text`]).
    ///
    /// # Panics
    /// Never for the shipped files: the crate's tests load both (an invalid embedded file is a
    /// build of this crate that fails its tests).
    pub fn paper(kind: PlantKind) -> Self {
        // Parsed once per process: the simulator asks for it in every run of a sweep.
        static PAPERS: [std::sync::OnceLock<Rig>; 2] =
            [std::sync::OnceLock::new(), std::sync::OnceLock::new()];
        let slot = match kind {
            PlantKind::Trms => &PAPERS[0],
            PlantKind::Tras => &PAPERS[1],
        };
        slot.get_or_init(|| {
            Self::from_toml_named(paper_text(kind), paper_path(kind))
                .unwrap_or_else(|e| panic!("embedded paper rig: {e}"))
        })
        .clone()
    }

    /// Parse and validate a rig file's text.
    ///
    /// ```
    /// use twinrotor_rig::{PlantKind, Rig, paper_text};
    ///
    /// let text = paper_text(PlantKind::Trms);
    /// let rig = Rig::from_toml(text)?;
    /// assert_eq!((rig.kind(), rig.control.period_s), (PlantKind::Trms, 0.001));
    /// let odd = text.replace("period_s = 0.001", "period_s = 0.0000015");
    /// assert_eq!(
    ///     Rig::from_toml(&odd).unwrap_err().message(),
    ///     "[control] period_s = 1.5e-6: must be a whole number of microseconds, at most 1 s"
    /// );
    /// # Ok::<(), twinrotor_rig::RigError>(())
    /// ```
    pub fn from_toml(text: &str) -> Result<Self, RigError> {
        load::parse(text, None)
    }

    /// [`Self::from_toml`], with `origin` (e.g. the file name) at the start of error messages.
    pub fn from_toml_named(text: &str, origin: &str) -> Result<Self, RigError> {
        load::parse(text, Some(origin))
    }

    /// Largest rig file, bytes (the shipped ones are about 4 KiB; a file with a comment on
    /// every key stays far below).
    pub const MAX_FILE_BYTES: u64 = 1 << 20;

    /// The text of the rig file at `path`, at most [`Self::MAX_FILE_BYTES`] bytes (checked
    /// while reading: [`bounded::read_to_string`]), not yet parsed.
    pub fn read_text(path: &std::path::Path) -> Result<String, RigError> {
        Ok(bounded::read_to_string(
            path,
            Self::MAX_FILE_BYTES,
            "rig file",
        )?)
    }

    /// Read, parse and validate the rig file at `path` (at most [`Self::MAX_FILE_BYTES`]).
    ///
    /// ```
    /// use twinrotor_rig::{PlantKind, Rig, paper_text};
    ///
    /// let path = std::env::temp_dir().join(format!("rig-doc-{}.toml", std::process::id()));
    /// std::fs::write(&path, paper_text(PlantKind::Tras))?;
    /// assert_eq!(Rig::read(&path)?, Rig::paper(PlantKind::Tras));
    /// std::fs::remove_file(&path)?;
    /// assert!(Rig::read(&path).unwrap_err().message().starts_with("cannot read"));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn read(path: &std::path::Path) -> Result<Self, RigError> {
        let text = Self::read_text(path)?;
        Self::from_toml_named(&text, &path.display().to_string())
    }

    /// The plant kind (`kind`).
    pub fn kind(&self) -> PlantKind {
        match self.plant {
            Plant::Trms(_) => PlantKind::Trms,
            Plant::Tras(_) => PlantKind::Tras,
        }
    }

    /// The numeric `[plant]` keys of `kind`, in file order: the scalars first, then (TRAS) the
    /// rotor curves `f_h, h_h, f_v, h_v` (6-element arrays).
    ///
    /// ```
    /// use twinrotor_rig::{PlantKind, Rig};
    ///
    /// assert_eq!(Rig::plant_keys(PlantKind::Trms).len(), 11);
    /// assert_eq!(Rig::plant_keys(PlantKind::Tras).last(), Some(&"h_v"));
    /// ```
    pub fn plant_keys(kind: PlantKind) -> &'static [&'static str] {
        edit::plant_keys(kind)
    }

    /// The value of the scalar `[plant]` key `key` (e.g. `"m"`, `"j_p"`, `"k_vh"`).
    pub fn plant_get(&self, key: &str) -> Result<f64, RigError> {
        edit::plant_get(self, key)
    }

    /// This rig with the scalar `[plant]` key `key` set to `value`, validated.
    pub fn with_plant(&self, key: &str, value: f64) -> Result<Self, RigError> {
        edit::plant_set(self, key, edit::Change::Set(value))
    }

    /// This rig with `[plant]` key `key` (a scalar, or a rotor curve as a whole) multiplied
    /// by `factor`, validated.
    ///
    /// ```
    /// use twinrotor_rig::{PlantKind, Rig};
    ///
    /// let rig = Rig::paper(PlantKind::Tras);
    /// let weaker = rig.with_plant_scaled("f_v", 0.9)?; // the main rotor's whole thrust curve
    /// let (old, new) = (rig.tras_params().unwrap(), weaker.tras_params().unwrap());
    /// assert_eq!(new.f_v[4], 0.9 * old.f_v[4]);
    /// assert!(weaker.plant_get("f_v").unwrap_err().message().contains("is a curve"));
    /// # Ok::<(), twinrotor_rig::RigError>(())
    /// ```
    pub fn with_plant_scaled(&self, key: &str, factor: f64) -> Result<Self, RigError> {
        edit::plant_set(self, key, edit::Change::Scale(factor))
    }

    /// The rig as a complete TOML file (no comments).
    ///
    /// ```
    /// use twinrotor_rig::{PlantKind, Rig};
    ///
    /// let rig = Rig::paper(PlantKind::Trms);
    /// assert_eq!(Rig::from_toml(&rig.to_toml())?, rig);
    /// # Ok::<(), twinrotor_rig::RigError>(())
    /// ```
    pub fn to_toml(&self) -> String {
        edit::to_toml(self)
    }

    /// The rig written over `original` (the text of the file it came from): every value of
    /// `original` that this rig changed is replaced in place, with its comments and layout;
    /// tables and keys this rig lacks are removed and those it adds are appended.
    ///
    /// ```
    /// use twinrotor_rig::{PlantKind, Rig, paper_text};
    ///
    /// let original = paper_text(PlantKind::Trms);
    /// let rig = Rig::paper(PlantKind::Trms).with_plant_scaled("b_p", 2.0)?;
    /// let updated = rig.update_toml(original)?;
    /// assert!(updated.contains("# pitch viscous damping B_p")); // the comment stays
    /// assert_eq!(Rig::from_toml(&updated)?, rig);
    /// # Ok::<(), twinrotor_rig::RigError>(())
    /// ```
    pub fn update_toml(&self, original: &str) -> Result<String, RigError> {
        edit::update_toml(self, original)
    }
}
