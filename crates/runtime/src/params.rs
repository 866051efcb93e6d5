//! The controller's parameter table: its tunable settings in RAM, initialised from the build's
//! settings (the rig file's, as the build script generated them), listed and set over the link
//! (`ParamList` / `ParamSet`, protocol version 5) by the session ([`crate::Session::with_params`]).
//!
//! - [`Param`]: one entry: a short ASCII name (≤ [`PARAM_NAME_LEN`] bytes), a unit
//!   (≤ [`PARAM_UNIT_LEN`] bytes), `[min, max]`, the current value (`f32`) and whether it may
//!   change while armed (`live`).
//! - [`ParamTable`]: at most [`MAX_PARAMS`] entries in a plain array (no allocation), the
//!   rules of a change ([`ParamTable::check`], [`ParamTable::set`]) and the configuration
//!   checksum that follows the values ([`ParamTable::checksum`]).
//! - [`ccpid`]: the cross-coupled PID's table and how it is applied to the running controller
//!   (bumplessly, see `twinrotor_core::pid::CrossCoupledPid::retune_gains`).
//! - [`lqr`]: the same for the FF+LQR+PID (`twinrotor_core::lqr::LqrPid::retune`).
//!
//! The rules (`docs/arming.md` §Parameters), checked in this order:
//!
//! | request | refusal |
//! |---|---|
//! | an index at or past the table's length (or a build without a table) | [`Refusal::UnknownIndex`] |
//! | a NaN or infinite value | [`Refusal::NonFinite`] |
//! | a value outside `[min, max]` | [`Refusal::OutOfRange`] |
//! | armed, and the parameter is not live-tunable | [`Refusal::NotLive`] |
//! | the table's [`Guard`] refuses the new values: the designed linearised closed loop is not stable (armed or not) | [`Refusal::Unstable`] |
//! | the controller refuses the new settings (its configuration check) | [`Refusal::Rejected`] |
//!
//! Any other set is applied: while disarmed (or in failsafe, or during a check pulse: the
//! controller's output drives nothing, and arming resets it), and while armed for a live
//! parameter, bumplessly.
//!
//! **Stability guard.** A table built with [`ParamTable::guarded`] (the FF+LQR+PID's:
//! [`lqr::guarded_table`]) evaluates its [`Guard`] on the candidate values, after the range
//! and live checks and before anything is applied: [`Guard::Lqr`] closes the design model the
//! board carries ([`LqrModel`], the TRMS linearised at hover, from the rig file) with the new
//! `K` and refuses with [`Refusal::Unstable`] unless every closed-loop eigenvalue has a real
//! part below `−`[`LqrModel::margin`] ([`crate::stability`]). [`Guard::Ccpid`]
//! ([`ccpid::guarded_table`]) does the same for the cross-coupled PID's four paths on the
//! TRAS linearised at rest ([`CcpidModel`], 12 states with the integrators and the derivative
//! filters). A table without a guard ([`Guard::None`]: the fuzzy controller, the DILQRC, or a
//! table built with plain [`lqr::table`] / [`ccpid::table`]) is guarded only by the ranges.
//!
//! ```
//! use twinrotor_runtime::params::{Refusal, lqr};
//!
//! let rig = twinrotor_rig::papers::taskin();
//! let config = rig.lqr_config()?;
//! let mut table = lqr::guarded_table(&config, rig.lqr_model()?, 7);
//! let before = table;
//! // Within range (0 to 4× the build's value), but no pitch angle feedback: the pitch
//! // integrator alone does not stabilise.
//! assert_eq!(table.set(0, 0.0, true), Err(Refusal::Unstable));
//! assert_eq!(table, before);
//! assert!(table.set(2, 1.5 * config.k[0][2], true).is_ok());
//! # Ok::<(), twinrotor_rig::RigError>(())
//! ```

use twinrotor_core::lqr::{LqrPid, LqrPidConfig};
use twinrotor_core::pid::{CrossCoupledPid, CrossCoupledPidConfig, PidGains};
use twinrotor_core::scalar::Scalar;
use twinrotor_link::{Message, PARAM_NAME_LEN, PARAM_UNIT_LEN, ParamRefusal};

use crate::checksum::Checksum;
use crate::stability::{CcpidModel, LqrModel};

/// Most entries a table holds (the wire's index is a `u8`; 32 covers the controllers' gains).
pub const MAX_PARAMS: usize = 32;

/// Why a parameter request is refused; nothing changed (wire: [`ParamRefusal`]).
///
/// ```
/// use twinrotor_link::ParamRefusal;
/// use twinrotor_runtime::params::Refusal;
///
/// assert_eq!(Refusal::NotLive.code(), ParamRefusal::NOT_LIVE);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Refusal {
    /// No parameter at this index.
    UnknownIndex,
    /// Outside the parameter's `[min, max]`.
    OutOfRange,
    /// NaN or infinite.
    NonFinite,
    /// Armed, and the parameter is not live-tunable.
    NotLive,
    /// The controller's configuration check refused the new settings.
    Rejected,
    /// The build's stability check refused the new settings.
    Unstable,
}

impl Refusal {
    /// The reason code on the wire.
    pub const fn code(self) -> ParamRefusal {
        match self {
            Self::UnknownIndex => ParamRefusal::UNKNOWN_INDEX,
            Self::OutOfRange => ParamRefusal::OUT_OF_RANGE,
            Self::NonFinite => ParamRefusal::NON_FINITE,
            Self::NotLive => ParamRefusal::NOT_LIVE,
            Self::Rejected => ParamRefusal::REJECTED,
            Self::Unstable => ParamRefusal::UNSTABLE,
        }
    }
}

/// `text`'s bytes, zero-padded to `N` (cut at `N` bytes).
fn padded<const N: usize>(text: &str) -> [u8; N] {
    let mut out = [0u8; N];
    for (slot, byte) in out.iter_mut().zip(text.bytes()) {
        *slot = byte;
    }
    out
}

/// The text of a zero-padded ASCII field (up to its first zero; `""` if not UTF-8).
fn unpadded(field: &[u8]) -> &str {
    let end = field.iter().position(|&b| b == 0).unwrap_or(field.len());
    field
        .get(..end)
        .and_then(|text| core::str::from_utf8(text).ok())
        .unwrap_or("")
}

/// One tunable setting.
///
/// ```
/// use twinrotor_runtime::params::Param;
///
/// let kp = Param::new("own0.kp", "u/rad", 0.0, 4.0, 1.0, true);
/// assert_eq!((kp.name(), kp.unit()), ("own0.kp", "u/rad"));
/// assert!(kp.admits(4.0) && !kp.admits(4.01) && !kp.admits(f32::NAN));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Param {
    /// Name, ASCII, zero-padded.
    pub name: [u8; PARAM_NAME_LEN],
    /// Unit, ASCII, zero-padded.
    pub unit: [u8; PARAM_UNIT_LEN],
    /// Smallest value a set may give it.
    pub min: f32,
    /// Largest value a set may give it.
    pub max: f32,
    /// The value the controller runs.
    pub value: f32,
    /// May change while armed (bumplessly).
    pub live: bool,
}

impl Param {
    /// An entry `name` (cut at [`PARAM_NAME_LEN`] bytes) in `unit` (cut at
    /// [`PARAM_UNIT_LEN`]) with range `[min, max]` and value `value`.
    pub fn new(name: &str, unit: &str, min: f32, max: f32, value: f32, live: bool) -> Self {
        Self {
            name: padded(name),
            unit: padded(unit),
            min,
            max,
            value,
            live,
        }
    }

    /// An empty entry (the unused slots of a table).
    pub const EMPTY: Self = Self {
        name: [0; PARAM_NAME_LEN],
        unit: [0; PARAM_UNIT_LEN],
        min: 0.0,
        max: 0.0,
        value: 0.0,
        live: false,
    };

    /// The name as text.
    pub fn name(&self) -> &str {
        unpadded(&self.name)
    }

    /// The unit as text.
    pub fn unit(&self) -> &str {
        unpadded(&self.unit)
    }

    /// `value` is finite and within `[min, max]`.
    pub fn admits(&self, value: f32) -> bool {
        value.is_finite() && self.min <= value && value <= self.max
    }

    /// The `ParamInfo` message of this entry at `index`.
    pub const fn info(&self, index: u8) -> Message {
        Message::ParamInfo {
            index,
            name: self.name,
            unit: self.unit,
            min: self.min,
            max: self.max,
            value: self.value,
            live: self.live,
        }
    }
}

/// A controller's parameter table and the configuration checksum it flies with.
///
/// **Checksum rule.** [`ParamTable::checksum`] continues the build's configuration checksum
/// (FNV-1a, [`crate::checksum`]) over the number of entries and then, in index order, the bit
/// pattern of every value: `FNV-1a(base; len, bits(v_0), …, bits(v_{n−1}))`. It depends only on
/// the values (not on names, units or ranges, which are the build's), so the host computes it
/// from the values it set. Each FNV-1a byte step is a bijection of the state, so two tables
/// that differ in one value always have different checksums (a value of `-0.0` differs from
/// `0.0`).
///
/// ```
/// use twinrotor_runtime::params::{Param, ParamTable, Refusal};
///
/// let mut table = ParamTable::new(0xC0FF_EE00);
/// assert!(table.push(Param::new("kp", "u/rad", 0.0, 2.0, 1.0, true)));
/// assert!(table.push(Param::new("tf", "s", 0.0, 0.1, 0.05, false)));
/// let before = table.checksum();
/// assert_eq!(table.set(1, 0.02, true), Err(Refusal::NotLive));
/// assert_eq!(table.set(0, 2.5, false), Err(Refusal::OutOfRange));
/// let after = table.set(0, 1.5, true)?;
/// assert_ne!(after, before);
/// assert_eq!((after, table.value(0)), (table.checksum(), Some(1.5)));
/// assert_eq!(table.set(0, 1.0, false)?, before); // back to the build's values
/// # Ok::<(), Refusal>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ParamTable {
    entries: [Param; MAX_PARAMS],
    len: usize,
    base: u32,
    guard: Guard,
}

/// What a table's values must keep besides their ranges: the stability of the designed
/// linearised closed loop (the module's §Stability guard). Stored with the table
/// ([`ParamTable::guarded`]), evaluated on every set's candidate values.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Guard {
    /// No model: only the ranges (the fuzzy controller, the DILQRC, a table built without one).
    None,
    /// The FF+LQR+PID's design model: the table's `K` ([`lqr::gains`]) must close it stably
    /// ([`LqrModel::is_stable`]).
    Lqr(LqrModel),
    /// The TRAS linearised at rest: the table's four PID paths ([`ccpid::gains`]) must close
    /// it stably ([`CcpidModel::is_stable`]).
    Ccpid(CcpidModel),
}

impl Guard {
    /// `Ok` if `table`'s values keep the guard; [`Refusal::Unstable`] if they make the
    /// model's closed loop unstable, [`Refusal::Rejected`] if the guard cannot read the table
    /// (another controller's layout).
    pub fn admits(&self, table: &ParamTable) -> Result<(), Refusal> {
        match self {
            Self::None => Ok(()),
            Self::Lqr(model) => {
                let (k, _) = lqr::gains(table).ok_or(Refusal::Rejected)?;
                if model.is_stable(&k) {
                    Ok(())
                } else {
                    Err(Refusal::Unstable)
                }
            }
            Self::Ccpid(model) => {
                let (own, cross) = ccpid::gains(table).ok_or(Refusal::Rejected)?;
                if model.is_stable(&own, &cross) {
                    Ok(())
                } else {
                    Err(Refusal::Unstable)
                }
            }
        }
    }
}

impl ParamTable {
    /// An empty table on top of the build's configuration checksum `base` (e.g.
    /// [`crate::config_checksum`] of the rig and number format).
    pub const fn new(base: u32) -> Self {
        Self {
            entries: [Param::EMPTY; MAX_PARAMS],
            len: 0,
            base,
            guard: Guard::None,
        }
    }

    /// The same table with its sets guarded by `guard` (evaluated by [`Self::check`] on the
    /// candidate values). The guard is the build's: it is not in the checksum.
    pub const fn guarded(mut self, guard: Guard) -> Self {
        self.guard = guard;
        self
    }

    /// The table's guard ([`Guard::None`] unless built with [`Self::guarded`]).
    pub const fn guard(&self) -> &Guard {
        &self.guard
    }

    /// Append `param`; `false` (and nothing added) if the table is full.
    pub fn push(&mut self, param: Param) -> bool {
        match self.entries.get_mut(self.len) {
            Some(slot) => {
                *slot = param;
                self.len += 1;
                true
            }
            None => false,
        }
    }

    /// Number of entries.
    pub const fn len(&self) -> usize {
        self.len
    }

    /// No entries.
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The entries, in index order.
    pub fn entries(&self) -> &[Param] {
        self.entries.get(..self.len).unwrap_or(&[])
    }

    /// The entry at `index`.
    pub fn get(&self, index: u8) -> Option<&Param> {
        self.entries().get(usize::from(index))
    }

    /// The value at `index`.
    pub fn value(&self, index: u8) -> Option<f32> {
        self.get(index).map(|p| p.value)
    }

    /// The build's configuration checksum this table continues.
    pub const fn base(&self) -> u32 {
        self.base
    }

    /// The configuration checksum of the table (the rule: [`ParamTable`]).
    pub fn checksum(&self) -> u32 {
        // `len` ≤ MAX_PARAMS: the cast is exact.
        self.entries()
            .iter()
            .fold(Checksum::resume(self.base).word(self.len as u32), |c, p| {
                c.word(p.value.to_bits())
            })
            .finish()
    }

    /// The rules of a set, without changing anything (the module's table, first refusal
    /// first, the [`Guard`] on the candidate values last); `armed`: the board is armed.
    pub fn check(&self, index: u8, value: f32, armed: bool) -> Result<(), Refusal> {
        let param = self.get(index).ok_or(Refusal::UnknownIndex)?;
        if !value.is_finite() {
            Err(Refusal::NonFinite)
        } else if !param.admits(value) {
            Err(Refusal::OutOfRange)
        } else if armed && !param.live {
            Err(Refusal::NotLive)
        } else if matches!(self.guard, Guard::None) {
            Ok(())
        } else {
            let mut candidate = *self;
            if let Some(slot) = candidate.entries.get_mut(usize::from(index)) {
                slot.value = value;
            }
            self.guard.admits(&candidate)
        }
    }

    /// Set `index` to `value` if [`Self::check`] allows it; returns the new checksum.
    pub fn set(&mut self, index: u8, value: f32, armed: bool) -> Result<u32, Refusal> {
        self.check(index, value, armed)?;
        let param = self
            .entries
            .get_mut(usize::from(index))
            .ok_or(Refusal::UnknownIndex)?;
        param.value = value;
        Ok(self.checksum())
    }
}

/// The range of a gain whose build value is `value`: from 0 to [`SPAN`] times it
/// (`[SPAN·v, 0]` for a negative one; a zero gain stays zero).
fn gain_range(value: f32) -> (f32, f32) {
    let far = SPAN * value;
    (far.min(0.0), far.max(0.0))
}

/// The range of a gain: 0 to this many times the build's value.
pub const SPAN: f32 = 4.0;

/// How a session applies a changed table to its controller: the whole table, every time
/// (the controller takes the values it knows, bumplessly while running); `Err` if refused, and
/// then the controller must be unchanged.
pub type Apply<C> = fn(&mut C, &ParamTable) -> Result<(), Refusal>;

/// The cross-coupled PID's table: the four paths' gains.
///
/// Layout: index `4·path + k`, `path` in `own0, own1, cross0, cross1` (`own[i]`: axis `i` to
/// output `i`; `cross[i]`: the other axis to output `i`), `k` in `kp, ki, kd, tf`; 16 entries,
/// named `"own0.kp"` … `"cross1.tf"`. `kp`, `ki`, `kd` are live-tunable, the derivative
/// filter's `tf` only while disarmed. Range of each: from 0 to [`SPAN`] times the
/// build's value ([`SPAN`]; `[4v, 0]` for a negative one); a path the rig file leaves at 0
/// stays 0.
///
/// ```
/// use twinrotor_core::pid::CrossCoupledPid;
/// use twinrotor_runtime::params::ccpid;
///
/// let config = twinrotor_rig::papers::inteco_ccpid();
/// let mut table = ccpid::table(&config, 7);
/// assert_eq!(table.len(), 16);
/// assert_eq!(table.get(0).map(|p| p.name()), Some("own0.kp"));
/// assert_eq!(table.value(0), Some(config.own[0].kp));
/// let mut pid = CrossCoupledPid::new(0.01, config)?;
/// table.set(1, config.own[0].ki * 2.0, true).unwrap();
/// ccpid::apply(&mut pid, &table).unwrap();
/// assert_eq!(pid.config().own[0].ki, config.own[0].ki * 2.0);
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
pub mod ccpid {
    use super::*;

    const PATHS: [&str; 4] = ["own0", "own1", "cross0", "cross1"];
    /// Per gain: suffix, unit (`u`: the rig's command unit), live-tunable.
    const GAINS: [(&str, &str, bool); 4] = [
        (".kp", "u/rad", true),
        (".ki", "u/rad/s", true),
        (".kd", "u.s/rad", true),
        (".tf", "s", false),
    ];

    /// `path` ++ `suffix`, cut at the name's length.
    fn name(path: &str, suffix: &str) -> [u8; PARAM_NAME_LEN] {
        let mut out = [0u8; PARAM_NAME_LEN];
        for (slot, byte) in out.iter_mut().zip(path.bytes().chain(suffix.bytes())) {
            *slot = byte;
        }
        out
    }

    /// The four paths in table order.
    fn paths(config: &CrossCoupledPidConfig) -> [PidGains; 4] {
        let [own_0, own_1] = config.own;
        let [cross_0, cross_1] = config.cross;
        [own_0, own_1, cross_0, cross_1]
    }

    /// The table of `config` (the build's settings) on top of the build's checksum `base`.
    pub fn table(config: &CrossCoupledPidConfig, base: u32) -> ParamTable {
        let mut table = ParamTable::new(base);
        for (path, gains) in PATHS.iter().zip(paths(config)) {
            let values = [gains.kp, gains.ki, gains.kd, gains.tf];
            for (&(suffix, unit, live), value) in GAINS.iter().zip(values) {
                let (min, max) = gain_range(value);
                let param = Param {
                    name: name(path, suffix),
                    ..Param::new("", unit, min, max, value, live)
                };
                // 16 entries in a table of MAX_PARAMS: always room.
                let _ = table.push(param);
            }
        }
        table
    }

    /// [`table`] guarded by the TRAS's model at rest `model` ([`Guard::Ccpid`]): a set whose
    /// gains make the model's closed loop unstable is refused with [`Refusal::Unstable`]. The
    /// host builds `model` with `twinrotor_rig::Rig::ccpid_model`, the firmware's build script
    /// generates it from the same function.
    pub fn guarded_table(
        config: &CrossCoupledPidConfig,
        model: CcpidModel,
        base: u32,
    ) -> ParamTable {
        table(config, base).guarded(Guard::Ccpid(model))
    }

    /// The four paths' gains of `table` (laid out as by [`table`]); `None` for another table.
    pub fn gains(table: &ParamTable) -> Option<([PidGains; 2], [PidGains; 2])> {
        let path = |p: u8| -> Option<PidGains> {
            let at = |k: u8| table.value(p.checked_mul(4)?.checked_add(k)?);
            Some(PidGains {
                kp: at(0)?,
                ki: at(1)?,
                kd: at(2)?,
                tf: at(3)?,
            })
        };
        if table.len() != PATHS.len() * GAINS.len() {
            return None;
        }
        Some(([path(0)?, path(1)?], [path(2)?, path(3)?]))
    }

    /// Apply `table` to the running `pid` (either number format: the gains convert as at
    /// construction), bumplessly (`CrossCoupledPid::retune_gains`).
    pub fn apply<S: Scalar>(
        pid: &mut CrossCoupledPid<S>,
        table: &ParamTable,
    ) -> Result<(), Refusal> {
        let (own, cross) = gains(table).ok_or(Refusal::Rejected)?;
        pid.retune_gains(own, cross).map_err(|_| Refusal::Rejected)
    }
}

/// The FF+LQR+PID's table: its gain `K` and the feed-forward gain.
///
/// Layout: index `6·row + column` for `K` (rows `[u_p, u_y]`, columns
/// `[θ, ψ, θ̇, ψ̇, ∫θ, ∫ψ]`), named `"k0.th"`, `"k0.psi"`, `"k0.dth"`, `"k0.dpsi"`, `"k0.ith"`,
/// `"k0.ipsi"`, `"k1.th"` …, then index 12 `"ff_gain"`; 13 entries, all live-tunable
/// (bumplessly, `LqrPid::retune`), each within 0 to [`SPAN`] times the build's value.
///
/// ```
/// use twinrotor_core::lqr::LqrPid;
/// use twinrotor_runtime::params::lqr;
///
/// let config = twinrotor_rig::papers::taskin_lqr();
/// let mut table = lqr::table(&config, 7);
/// assert_eq!(table.len(), 13);
/// assert_eq!(table.get(12).map(|p| (p.name(), p.unit())), Some(("ff_gain", "V")));
/// let mut controller = LqrPid::new(0.001, config)?;
/// table.set(12, config.ff_gain * 0.5, true).unwrap();
/// lqr::apply(&mut controller, &table).unwrap();
/// assert_eq!(controller.config().ff_gain, config.ff_gain * 0.5);
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
pub mod lqr {
    use super::*;

    const COLUMNS: [(&str, &str); 6] = [
        (".th", "V/rad"),
        (".psi", "V/rad"),
        (".dth", "V.s/rad"),
        (".dpsi", "V.s/rad"),
        (".ith", "V/rad/s"),
        (".ipsi", "V/rad/s"),
    ];
    const ROWS: [&str; 2] = ["k0", "k1"];
    /// Index of the feed-forward gain.
    pub const FF_GAIN: u8 = 12;

    /// The table of `config` (the build's settings) on top of the build's checksum `base`.
    pub fn table(config: &LqrPidConfig, base: u32) -> ParamTable {
        let mut table = ParamTable::new(base);
        for (row, gains) in ROWS.iter().zip(config.k) {
            for (&(column, unit), value) in COLUMNS.iter().zip(gains) {
                let (min, max) = gain_range(value);
                let mut name = [0u8; PARAM_NAME_LEN];
                for (slot, byte) in name.iter_mut().zip(row.bytes().chain(column.bytes())) {
                    *slot = byte;
                }
                // 13 entries in a table of MAX_PARAMS: always room.
                let _ = table.push(Param {
                    name,
                    ..Param::new("", unit, min, max, value, true)
                });
            }
        }
        let (min, max) = gain_range(config.ff_gain);
        let _ = table.push(Param::new("ff_gain", "V", min, max, config.ff_gain, true));
        table
    }

    /// [`table`] guarded by the design model `model` ([`Guard::Lqr`]): a set whose `K` makes
    /// the model's closed loop unstable is refused with [`Refusal::Unstable`]. The host builds
    /// `model` with `twinrotor_rig::Rig::lqr_model`, the firmware's build script generates it
    /// from the same function.
    pub fn guarded_table(config: &LqrPidConfig, model: LqrModel, base: u32) -> ParamTable {
        table(config, base).guarded(Guard::Lqr(model))
    }

    /// `K` and the feed-forward gain of `table` (laid out as by [`table`]); `None` for another
    /// table.
    pub fn gains(table: &ParamTable) -> Option<([[f32; 6]; 2], f32)> {
        if table.len() != 13 {
            return None;
        }
        let mut k = [[0.0; 6]; 2];
        for (index, slot) in (0u8..).zip(k.iter_mut().flatten()) {
            *slot = table.value(index)?;
        }
        Some((k, table.value(FF_GAIN)?))
    }

    /// Apply `table` to the running `controller` (either number format), bumplessly.
    pub fn apply<S: Scalar>(controller: &mut LqrPid<S>, table: &ParamTable) -> Result<(), Refusal> {
        let (k, ff_gain) = gains(table).ok_or(Refusal::Rejected)?;
        controller.retune(k, ff_gain).map_err(|_| Refusal::Rejected)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;

    use super::*;

    impl ParamTable {
        /// This table with `value` at `index`, unchecked.
        fn with(mut self, index: usize, value: f32) -> Self {
            self.entries[index].value = value;
            self
        }
    }

    fn table() -> ParamTable {
        let mut table = ParamTable::new(0x1234_5678);
        for (i, live) in [(0u8, true), (1, false), (2, true)] {
            let value = f32::from(i) + 1.0;
            assert!(table.push(Param::new("p", "u", -10.0, 10.0, value, live)));
        }
        table
    }

    #[test]
    fn the_checksum_follows_every_value_and_only_the_values() {
        let base = table();
        assert_eq!(base.checksum(), table().checksum(), "deterministic");
        // By hand: FNV-1a from the base over the length and the values' bits.
        let by_hand = Checksum::resume(0x1234_5678)
            .word(3)
            .floats(&[1.0, 2.0, 3.0])
            .finish();
        assert_eq!(base.checksum(), by_hand);
        for index in 0..3u8 {
            for value in [0.0, -0.0, 1e-7, -10.0, 10.0] {
                let mut other = base;
                if other.value(index) == Some(value) {
                    continue;
                }
                let checksum = other.set(index, value, false).unwrap();
                assert_ne!(checksum, base.checksum(), "{index} {value}");
                assert_eq!(checksum, other.checksum());
            }
        }
        // Names, units and ranges are the build's: not in the checksum.
        let mut renamed = base;
        renamed.entries[0] = Param {
            min: -1.0,
            ..Param::new("q", "v", -10.0, 10.0, 1.0, false)
        };
        assert_eq!(renamed.checksum(), base.checksum());
        // Another build's checksum underneath: another table checksum.
        let mut moved = ParamTable::new(0x1234_5679);
        for p in base.entries() {
            assert!(moved.push(*p));
        }
        assert_ne!(moved.checksum(), base.checksum());
    }

    #[test]
    fn the_rules_refuse_in_order_and_change_nothing() {
        let mut t = table();
        let before = t;
        assert_eq!(t.set(3, 1.0, false), Err(Refusal::UnknownIndex));
        assert_eq!(t.set(1, f32::NAN, true), Err(Refusal::NonFinite));
        assert_eq!(t.set(1, 11.0, true), Err(Refusal::OutOfRange));
        assert_eq!(t.set(1, 5.0, true), Err(Refusal::NotLive));
        assert_eq!(t, before);
        assert!(t.set(1, 5.0, false).is_ok());
        assert!(t.set(0, -10.0, true).is_ok());
    }

    #[test]
    fn a_full_table_takes_no_more() {
        let mut t = ParamTable::new(0);
        for _ in 0..MAX_PARAMS {
            assert!(t.push(Param::EMPTY));
        }
        assert!(!t.push(Param::EMPTY));
        assert_eq!(t.len(), MAX_PARAMS);
        assert_eq!(t.get(u8::MAX), None);
    }

    #[test]
    fn names_are_cut_at_their_length() {
        let p = Param::new(
            "a-very-long-parameter-name",
            "volts-per-rad",
            0.0,
            1.0,
            0.5,
            true,
        );
        assert_eq!((p.name(), p.unit()), ("a-very-long-para", "volts-pe"));
    }

    #[test]
    fn the_ccpid_table_round_trips_its_gains() {
        let own = [
            PidGains {
                kp: 1.0,
                ki: 2.0,
                kd: 3.0,
                tf: 0.05,
            },
            PidGains {
                kp: -1.0,
                ki: 0.0,
                kd: 0.5,
                tf: 0.0,
            },
        ];
        let cross = [PidGains::ZERO; 2];
        let config = CrossCoupledPidConfig {
            own,
            cross,
            limits: [twinrotor_core::antiwindup::Limits::UNIT; 2],
            anti_windup: twinrotor_core::antiwindup::AntiWindup::None,
            integral_limits: [twinrotor_core::antiwindup::Limits::NONE; 2],
            plausibility: crate::rig::TRAS.plausibility,
        };
        let table = ccpid::table(&config, 0);
        assert_eq!(ccpid::gains(&table), Some((own, cross)));
        let names: [&str; 16] =
            core::array::from_fn(|i| table.get(i as u8).map(Param::name).unwrap_or_default());
        assert_eq!(names[5], "own1.ki");
        assert_eq!(names[15], "cross1.tf");
        // A negative gain's range is [4v, 0]; the filter's time constant is not live.
        let kp1 = table.get(4).unwrap();
        assert_eq!((kp1.min, kp1.max, kp1.live), (-4.0, 0.0, true));
        assert!(!table.get(3).unwrap().live);
        assert_eq!(ccpid::gains(&ParamTable::new(0)), None);
    }

    /// The largest real part of the eigenvalues of `model`'s closed loop with `k` (nalgebra).
    fn abscissa(model: &LqrModel, k: &[[f32; 6]; 2]) -> f64 {
        let a = model.closed_loop(k);
        nalgebra::DMatrix::from_fn(6, 6, |i, j| a[i][j])
            .complex_eigenvalues()
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The value of `K[0][0]` (with the rest of `k`) at which the closed loop's abscissa
    /// crosses `-margin`, by bisection on nalgebra's eigenvalues in `[lo, hi]`
    /// (unstable at `lo`, stable at `hi`).
    fn boundary(model: &LqrModel, k: [[f32; 6]; 2], margin: f64, lo: f32, hi: f32) -> f32 {
        let with = |v: f32| {
            let mut k = k;
            k[0][0] = v;
            abscissa(model, &k)
        };
        let (mut lo, mut hi) = (lo, hi);
        assert!(with(lo) > -margin && with(hi) < -margin);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if with(mid) > -margin {
                lo = mid
            } else {
                hi = mid
            }
        }
        hi
    }

    #[test]
    fn the_lqr_guard_refuses_a_gain_that_destabilises_the_design_model() {
        let config = twinrotor_rig::papers::taskin_lqr();
        let model = crate::stability::tests::paper_model();
        let plain = lqr::table(&config, 7);
        let mut t = lqr::guarded_table(&config, model, 7);
        assert_eq!(
            (plain.guard(), t.guard()),
            (&Guard::None, &Guard::Lqr(model))
        );
        assert_eq!(
            t.checksum(),
            plain.checksum(),
            "the guard is not in the checksum"
        );
        // The pitch integral gain at the top of its range (4 × 7.03): still stable.
        let ki = SPAN * config.k[0][4];
        assert!(abscissa(&model, &lqr::gains(&t.with(4, ki)).unwrap().0) < -0.5);
        t.set(4, ki, true).unwrap();
        // Then the pitch angle gain down to 0.5 V/rad (range 0 … 75.6): with that integral
        // gain the loop is unstable below k_θ ≈ 0.804 V/rad (nalgebra's eigenvalues).
        let k = lqr::gains(&t).unwrap().0;
        let unstable = boundary(&model, k, 0.0, 0.0, config.k[0][0]);
        assert!((unstable - 0.804).abs() < 0.001, "{unstable}");
        let refused = boundary(&model, k, LqrModel::MARGIN, 0.0, config.k[0][0]);
        assert!((refused - 1.9625).abs() < 0.001, "{refused}");
        let before = t;
        let mut k_half = k;
        k_half[0][0] = 0.5;
        assert!(abscissa(&model, &k_half) > 0.0, "really unstable");
        assert!(t.get(0).unwrap().admits(0.5));
        assert_eq!(t.check(0, 0.5, false), Err(Refusal::Unstable));
        assert_eq!(t.set(0, 0.5, true), Err(Refusal::Unstable));
        assert_eq!(t, before, "nothing changed");
        // Just inside the margin's boundary: refused; just outside: accepted.
        assert_eq!(t.set(0, 0.99 * refused, true), Err(Refusal::Unstable));
        assert!(t.set(0, 1.01 * refused, true).is_ok());
        // The unguarded table takes what its ranges allow.
        let mut p = plain;
        p.set(4, ki, true).unwrap();
        assert!(p.set(0, 0.5, true).is_ok());
        // The other rules come first: a refused range is OutOfRange, not Unstable.
        assert_eq!(t.set(0, -1.0, true), Err(Refusal::OutOfRange));
        // A guard that cannot read the table refuses it.
        let other = table().guarded(Guard::Lqr(model));
        assert_eq!(other.check(0, 1.0, false), Err(Refusal::Rejected));
    }

    #[test]
    fn the_ccpid_guard_refuses_gains_that_destabilise_the_model_at_rest() {
        let config = twinrotor_rig::papers::inteco_ccpid();
        let model = crate::stability::tests::paper_ccpid_model();
        let plain = ccpid::table(&config, 7);
        let mut t = ccpid::guarded_table(&config, model, 7);
        assert_eq!(t.guard(), &Guard::Ccpid(model));
        assert_eq!(t.checksum(), plain.checksum());
        let abscissa = |t: &ParamTable| {
            let (own, cross) = ccpid::gains(t).unwrap();
            let a = model.closed_loop(&own, &cross);
            nalgebra::DMatrix::from_fn(12, 12, |i, j| a[i][j])
                .complex_eigenvalues()
                .iter()
                .map(|l| l.re)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        // Bisection on nalgebra's eigenvalues for the boundary of one entry, between a
        // stable value `inside` and an unstable one `outside`.
        let boundary = |index: usize, inside: f32, outside: f32| {
            let (mut good, mut bad) = (inside, outside);
            for _ in 0..40 {
                let mid = 0.5 * (good + bad);
                if abscissa(&t.with(index, mid)) < 0.0 {
                    good = mid
                } else {
                    bad = mid
                }
            }
            good
        };
        let own = config.own;
        // own0.kd (azimuth damping): unstable below 0.756 (0.486× the rig's 1.556).
        let kd = boundary(2, own[0].kd, 0.0);
        assert!((kd - 0.756).abs() < 0.002, "{kd}");
        // own1.kp (vertical): unstable above 1.199 (1.916×); own1.tf: above 0.1447 s (2.894×).
        let kp = boundary(4, own[1].kp, SPAN * own[1].kp);
        assert!((kp - 1.199).abs() < 0.002, "{kp}");
        let tf = boundary(7, own[1].tf, SPAN * own[1].tf);
        assert!((tf - 0.1447).abs() < 0.0005, "{tf}");
        let before = t;
        for (index, value) in [(2u8, 0.9 * kd), (4, 1.1 * kp), (7, 1.1 * tf)] {
            assert!(abscissa(&t.with(usize::from(index), value)) > 0.0);
            assert!(t.get(index).unwrap().admits(value));
            assert_eq!(
                t.set(index, value, false),
                Err(Refusal::Unstable),
                "{index}"
            );
            assert_eq!(t, before);
            assert!(
                plain.check(index, value, false).is_ok(),
                "ranges alone take it"
            );
        }
        // The rig's own gains, and a stable change, are taken.
        assert!(abscissa(&t) < -0.24);
        // Just stable, but slower than the margin (−0.05 s⁻¹): refused too.
        let slow = abscissa(&t.with(2, 1.1 * kd));
        assert!(-LqrModel::MARGIN < slow && slow < 0.0, "{slow}");
        assert_eq!(t.set(2, 1.1 * kd, true), Err(Refusal::Unstable));
        assert!(t.set(2, 1.5 * kd, true).is_ok());
        // The LQR guard cannot read a CCPID table.
        let lqr_model = crate::stability::tests::paper_model();
        assert_eq!(
            plain.guarded(Guard::Lqr(lqr_model)).check(0, 1.0, false),
            Err(Refusal::Rejected)
        );
    }
}
