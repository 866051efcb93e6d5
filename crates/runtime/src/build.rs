//! The one controller factory of the boards and the host: each controller and number format
//! is a type ([`Fuzzy`], [`FuzzyFixed`], [`Lqr`], ...) whose [`Build::build`] makes the
//! controller from its settings at a control period.
//!
//! The firmware builds its controller through these (`firmware-example/src/controllers.rs`,
//! with the settings its build script generated from the rig file) and so does the host
//! simulator (`twinrotor_sim::controllers::build_arith`, with the settings it reads from the same
//! file): the two cannot construct a controller differently.
//!
//! ```
//! use twinrotor_core::Controller;
//! use twinrotor_link::ControllerId;
//! use twinrotor_runtime::Arithmetic;
//! use twinrotor_runtime::build::{Build, Ccpid};
//!
//! let pid = Ccpid::build(0.01, twinrotor_rig::papers::inteco_ccpid()).unwrap();
//! assert_eq!(pid.period(), 0.01);
//! assert_eq!((Ccpid::ID, Ccpid::ARITHMETIC), (ControllerId::Ccpid, Arithmetic::F32));
//! ```

use twinrotor_core::Controller;
use twinrotor_core::antiwindup::ConfigError;
use twinrotor_core::dilqr::{
    Dilqr as DilqrController, DilqrConfig, DilqrFixed as DilqrFixedController,
};
use twinrotor_core::fuzzy::{FuzzyConfig, FuzzyController, Taskin, TaskinFixed};
use twinrotor_core::lqr::{LqrPid, LqrPidConfig, LqrPidFixed};
use twinrotor_core::pid::{CrossCoupledPid, CrossCoupledPidConfig, CrossCoupledPidFixed};
use twinrotor_link::ControllerId;

use crate::checksum::Arithmetic;
use crate::params::{self, Apply, Guard, ParamTable};

/// A parameter table and how a session applies it to the controller
/// ([`crate::Session::with_params`]).
pub type Params<C> = (ParamTable, Apply<C>);

/// A controller in one number format, built from its settings.
pub trait Build {
    /// Its settings (from the rig file).
    type Config;
    /// The controller.
    type Controller: Controller;
    /// Its name on the link.
    const ID: ControllerId;
    /// Its number format (part of the arming checksum).
    const ARITHMETIC: Arithmetic;
    /// The controller at control period `period_s` (s), or why its settings are refused.
    fn build(period_s: f32, config: Self::Config) -> Result<Self::Controller, ConfigError>;
    /// The controller's parameter table of `config` guarded by `guard` (the stability check
    /// of a change: the controller's design model, [`Guard`]) on top of the build's
    /// configuration checksum `base`, and how a changed table is applied (`None`: nothing to
    /// tune on the board; `docs/arming.md` §Parameters).
    fn params(config: &Self::Config, guard: Guard, base: u32) -> Option<Params<Self::Controller>>;
}

macro_rules! factory {
    ($(#[$doc:meta])* $name:ident, $config:ty, $controller:ty, $id:ident, $arith:ident,
     |$period:ident, $c:ident| $build:expr, |$pc:ident, $guard:ident, $base:ident| $params:expr) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug)]
        pub struct $name;

        impl Build for $name {
            type Config = $config;
            type Controller = $controller;
            const ID: ControllerId = ControllerId::$id;
            const ARITHMETIC: Arithmetic = Arithmetic::$arith;
            fn build($period: f32, $c: $config) -> Result<$controller, ConfigError> {
                $build
            }
            fn params($pc: &$config, $guard: Guard, $base: u32) -> Option<Params<$controller>> {
                $params
            }
        }
    };
}

factory!(
    /// Taskin's fuzzy controller (TRMS), `f32`.
    Fuzzy, FuzzyConfig, FuzzyController, Fuzzy, F32,
    |period_s, config| Ok(FuzzyController::new(period_s, Taskin, config)),
    |_config, _guard, _base| None
);
factory!(
    /// Taskin's fuzzy controller (TRMS), fixed point.
    FuzzyFixed, FuzzyConfig, FuzzyController<TaskinFixed>, Fuzzy, Fixed,
    |period_s, config| Ok(FuzzyController::new(period_s, TaskinFixed, config)),
    |_config, _guard, _base| None
);
factory!(
    /// FF+LQR+PID of the Taskin appendix (TRMS), `f32`.
    Lqr, LqrPidConfig, LqrPid, Lqr, F32,
    |period_s, config| LqrPid::new(period_s, config),
    |config, guard, base| Some((params::lqr::table(config, base).guarded(guard), params::lqr::apply))
);
factory!(
    /// FF+LQR+PID of the Taskin appendix (TRMS), fixed point.
    LqrFixed, LqrPidConfig, LqrPidFixed, Lqr, Fixed,
    |period_s, config| LqrPid::new_fixed(period_s, config),
    |config, guard, base| Some((params::lqr::table(config, base).guarded(guard), params::lqr::apply))
);
factory!(
    /// DILQRC of Al-Haddad & Wahid (TRAS), `f32`, from gains designed at `period_s`.
    Dilqr, DilqrConfig, DilqrController, Dilqr, F32,
    |period_s, config| DilqrController::new(period_s, config),
    |_config, _guard, _base| None
);
factory!(
    /// DILQRC of Al-Haddad & Wahid (TRAS), fixed point, from gains designed at `period_s`.
    DilqrFixed, DilqrConfig, DilqrFixedController, Dilqr, Fixed,
    |period_s, config| DilqrController::new_fixed(period_s, config),
    |_config, _guard, _base| None
);
factory!(
    /// Cross-coupled PID (TRAS), `f32`.
    Ccpid, CrossCoupledPidConfig, CrossCoupledPid, Ccpid, F32,
    |period_s, config| CrossCoupledPid::new(period_s, config),
    |config, guard, base| Some((params::ccpid::table(config, base).guarded(guard), params::ccpid::apply))
);
factory!(
    /// Cross-coupled PID (TRAS), fixed point.
    CcpidFixed, CrossCoupledPidConfig, CrossCoupledPidFixed, Ccpid, Fixed,
    |period_s, config| CrossCoupledPid::new_fixed(period_s, config),
    |config, guard, base| Some((params::ccpid::table(config, base).guarded(guard), params::ccpid::apply))
);
