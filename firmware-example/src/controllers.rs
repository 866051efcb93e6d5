//! The four controllers with the rig file's settings, and the one chosen at build time by a
//! cargo feature (`fuzzy`, `lqr`, `dilqr` or `ccpid`), in `f32` or, with the `fixed` feature,
//! in fixed point (`docs/fixed-point.md`; every controller has a fixed-point form).
//!
//! The constructors are the runtime's controller factory (`twinrotor_runtime::build`), the
//! one the host simulator builds through too (`twinrotor_sim::controllers::build_arith`), at
//! the rig's period, with the settings `build.rs` generated from the same rig file
//! ([`crate::config`]): PIL compares the two bit for bit.

use crate::config::{CCPID, DILQR, FUZZY, LQR, TRAS, TRMS};
use twinrotor_core::antiwindup::ConfigError;
use twinrotor_core::dilqr::{Dilqr, DilqrFixed};
use twinrotor_core::fuzzy::{FuzzyController, TaskinFixed};
use twinrotor_core::lqr::{LqrPid, LqrPidFixed};
use twinrotor_core::pid::{CrossCoupledPid, CrossCoupledPidFixed};
use twinrotor_runtime::build::{self, Build};

/// Taskin's fuzzy controller at the TRMS period.
pub fn fuzzy() -> Result<FuzzyController, ConfigError> {
    build::Fuzzy::build(TRMS.period_s, FUZZY)
}

/// Taskin's fuzzy controller in fixed point at the TRMS period (the same configuration).
pub fn fuzzy_fixed() -> Result<FuzzyController<TaskinFixed>, ConfigError> {
    build::FuzzyFixed::build(TRMS.period_s, FUZZY)
}

/// FF+LQR+PID at the TRMS period.
pub fn lqr() -> Result<LqrPid, ConfigError> {
    build::Lqr::build(TRMS.period_s, LQR)
}

/// DILQRC with the gains designed at the TRAS period.
pub fn dilqr() -> Result<Dilqr, ConfigError> {
    build::Dilqr::build(TRAS.period_s, DILQR)
}

/// Cross-coupled PID at the TRAS period.
pub fn ccpid() -> Result<CrossCoupledPid, ConfigError> {
    build::Ccpid::build(TRAS.period_s, CCPID)
}

/// FF+LQR+PID in fixed point at the TRMS period (the same configuration).
pub fn lqr_fixed() -> Result<LqrPidFixed, ConfigError> {
    build::LqrFixed::build(TRMS.period_s, LQR)
}

/// DILQRC in fixed point with the gains designed at the TRAS period.
pub fn dilqr_fixed() -> Result<DilqrFixed, ConfigError> {
    build::DilqrFixed::build(TRAS.period_s, DILQR)
}

/// Cross-coupled PID in fixed point at the TRAS period.
pub fn ccpid_fixed() -> Result<CrossCoupledPidFixed, ConfigError> {
    build::CcpidFixed::build(TRAS.period_s, CCPID)
}

/// The number format of this build's controller (the `fixed` feature), part of the arming
/// checksum: a host predicting `f32` cannot arm a fixed-point build, nor the other way round.
pub const ARITHMETIC: twinrotor_runtime::Arithmetic = if cfg!(feature = "fixed") {
    twinrotor_runtime::Arithmetic::Fixed
} else {
    twinrotor_runtime::Arithmetic::F32
};

/// The arming checksum of the rig constants and [`ARITHMETIC`] (for the fuzzy, FF+LQR+PID and
/// CCPIDC builds).
pub fn rig_checksum(rig: &crate::config::Rig) -> u32 {
    twinrotor_runtime::config_checksum(rig, ARITHMETIC)
}

/// The arming checksum of the TRAS constants, the DILQRC gains designed from the rig file and
/// [`ARITHMETIC`].
pub fn dilqr_checksum() -> u32 {
    twinrotor_runtime::dilqr_config_checksum(&TRAS, &DILQR.planes, ARITHMETIC)
}

macro_rules! select {
    ($cfg:meta, $ty:ty, $id:ident, $rig:ident, $build:expr, $checksum:expr,
     $factory:ty, $config:expr, $guard:expr) => {
        /// The controller this build runs.
        #[cfg($cfg)]
        pub type Selected = $ty;
        /// Its identifier on the link.
        #[cfg($cfg)]
        pub const SELECTED_ID: twinrotor_link::ControllerId = twinrotor_link::ControllerId::$id;
        /// The rig it is for.
        #[cfg($cfg)]
        pub const SELECTED_RIG: crate::config::Rig = $rig;
        /// Build it.
        #[cfg($cfg)]
        pub fn selected() -> Result<Selected, ConfigError> {
            $build
        }
        /// The build's configuration checksum: the rig constants, the number format (and
        /// the DILQRC's designed gains), under the parameter table's.
        #[cfg($cfg)]
        pub fn build_checksum() -> u32 {
            $checksum
        }
        /// The controller's parameter table, initialised from the rig file's settings, and
        /// how the session applies a change (`None`: nothing to tune on this controller).
        #[cfg($cfg)]
        pub fn selected_params() -> Option<twinrotor_runtime::build::Params<Selected>> {
            <$factory as Build>::params(&$config, $guard, build_checksum())
        }
        /// The configuration checksum the host must send in `Arm` before any parameter
        /// change: the table's, or the build's without a table.
        #[cfg($cfg)]
        pub fn selected_checksum() -> u32 {
            selected_params().map_or(build_checksum(), |(table, _)| table.checksum())
        }
    };
}

// One line per controller and number format.
select!(
    all(feature = "fuzzy", not(feature = "fixed")),
    FuzzyController,
    Fuzzy,
    TRMS,
    fuzzy(),
    rig_checksum(&TRMS),
    build::Fuzzy,
    FUZZY,
    twinrotor_runtime::params::Guard::None
);
select!(
    all(feature = "fuzzy", feature = "fixed"),
    FuzzyController<TaskinFixed>,
    Fuzzy,
    TRMS,
    fuzzy_fixed(),
    rig_checksum(&TRMS),
    build::FuzzyFixed,
    FUZZY,
    twinrotor_runtime::params::Guard::None
);
select!(
    all(feature = "lqr", not(feature = "fixed")),
    LqrPid,
    Lqr,
    TRMS,
    lqr(),
    rig_checksum(&TRMS),
    build::Lqr,
    LQR,
    twinrotor_runtime::params::Guard::Lqr(crate::config::LQR_MODEL)
);
select!(
    all(feature = "dilqr", not(feature = "fixed")),
    Dilqr,
    Dilqr,
    TRAS,
    dilqr(),
    dilqr_checksum(),
    build::Dilqr,
    DILQR,
    twinrotor_runtime::params::Guard::None
);
select!(
    all(feature = "ccpid", not(feature = "fixed")),
    CrossCoupledPid,
    Ccpid,
    TRAS,
    ccpid(),
    rig_checksum(&TRAS),
    build::Ccpid,
    CCPID,
    twinrotor_runtime::params::Guard::Ccpid(crate::config::CCPID_MODEL)
);
select!(
    all(feature = "lqr", feature = "fixed"),
    LqrPidFixed,
    Lqr,
    TRMS,
    lqr_fixed(),
    rig_checksum(&TRMS),
    build::LqrFixed,
    LQR,
    twinrotor_runtime::params::Guard::Lqr(crate::config::LQR_MODEL)
);
select!(
    all(feature = "dilqr", feature = "fixed"),
    DilqrFixed,
    Dilqr,
    TRAS,
    dilqr_fixed(),
    dilqr_checksum(),
    build::DilqrFixed,
    DILQR,
    twinrotor_runtime::params::Guard::None
);
select!(
    all(feature = "ccpid", feature = "fixed"),
    CrossCoupledPidFixed,
    Ccpid,
    TRAS,
    ccpid_fixed(),
    rig_checksum(&TRAS),
    build::CcpidFixed,
    CCPID,
    twinrotor_runtime::params::Guard::Ccpid(crate::config::CCPID_MODEL)
);

#[cfg(any(
    all(
        feature = "fuzzy",
        any(feature = "lqr", feature = "dilqr", feature = "ccpid")
    ),
    all(feature = "lqr", any(feature = "dilqr", feature = "ccpid")),
    all(feature = "dilqr", feature = "ccpid"),
))]
compile_error!("select exactly one controller feature: fuzzy, lqr, dilqr or ccpid");
