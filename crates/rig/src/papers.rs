//! The papers' rigs as named presets, read from the repository's `rigs/` files (embedded at
//! compile time, [`paper_text`](crate::paper_text)): the only place a paper's number is written.
//! The control laws and plant models have no `Default` that means a paper's rig; a program
//! that wants Taskin's rig asks for it here by name.
//!
//! ```
//! use twinrotor_core::lqr::LqrPid;
//! use twinrotor_rig::papers;
//!
//! // Taskin's FF+LQR+PID at the Taskin rig's period, on its plant model.
//! let rig = papers::taskin();
//! let lqr = LqrPid::new(rig.control.period_s as f32, papers::taskin_lqr())?;
//! let hover = papers::taskin_plant().gravity_voltage(0.0);
//! assert!((f64::from(papers::taskin_lqr().ff_gain) - hover).abs() < 1e-5);
//! # let _ = lqr;
//! # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
//! ```
//!
//! # Panics
//! Never for the shipped files: this crate's tests load every preset (a shipped file that did
//! not parse, or lacked a table, is a build of this crate that fails its tests).

use twinrotor_core::fuzzy::FuzzyConfig;
use twinrotor_core::lqr::LqrPidConfig;
use twinrotor_core::pid::CrossCoupledPidConfig;
use twinrotor_plant::{Tras, TrasParams, Trms, TrmsParams};

use crate::{PlantKind, Rig, RigError};

/// A preset of a shipped file: its absence is a defect of this crate, found by its tests.
fn shipped<T>(what: &str, value: Result<T, RigError>) -> T {
    value.unwrap_or_else(|e| panic!("the paper rig's {what}: {e}"))
}

/// Taskin's Quanser 2-DOF helicopter (`rigs/taskin-quanser-2dof.toml`).
pub fn taskin() -> Rig {
    Rig::paper(PlantKind::Trms)
}

/// The INTECO TRAS of Al-Haddad & Wahid (`rigs/inteco-tras.toml`).
pub fn inteco() -> Rig {
    Rig::paper(PlantKind::Tras)
}

/// [`taskin`]'s plant parameters (Taskin Table 1).
pub fn taskin_plant() -> TrmsParams {
    shipped(
        "[plant]",
        taskin()
            .trms_params()
            .ok_or_else(|| RigError::new("not a TRMS")),
    )
}

/// [`taskin`]'s plant model.
pub fn taskin_trms() -> Trms {
    Trms::new(taskin_plant())
}

/// [`inteco`]'s plant parameters (Al-Haddad & Wahid Table 1 with the INTECO coupling).
pub fn inteco_plant() -> TrasParams {
    shipped(
        "[plant]",
        inteco()
            .tras_params()
            .ok_or_else(|| RigError::new("not a TRAS")),
    )
}

/// [`inteco`]'s plant model.
pub fn inteco_tras() -> Tras {
    Tras::new(inteco_plant())
}

/// Taskin's fuzzy controller settings (Table 3, `[fuzzy]`).
pub fn taskin_fuzzy() -> FuzzyConfig {
    shipped("[fuzzy]", taskin().fuzzy_config())
}

/// Taskin's FF+LQR+PID (the appendix's (a.14) gain, (a.12) feed-forward; `[lqr]`).
pub fn taskin_lqr() -> LqrPidConfig {
    shipped("[lqr]", taskin().lqr_config())
}

/// The (a.14) gain as the paper prints it, `f64` (the Taskin rig's `[lqr] k`).
pub fn taskin_lqr_gain() -> [[f64; 6]; 2] {
    shipped(
        "[lqr]",
        taskin()
            .lqr
            .map(|l| l.k)
            .ok_or_else(|| RigError::new("no [lqr]")),
    )
}

/// The project's cross-coupled PID of the INTECO TRAS (`[ccpid]`).
pub fn inteco_ccpid() -> CrossCoupledPidConfig {
    shipped("[ccpid]", inteco().ccpid_config())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every preset of the shipped files exists (the `# Panics` promise of the module).
    #[test]
    fn every_preset_of_the_shipped_files_loads() {
        let _ = (
            taskin_trms(),
            inteco_tras(),
            taskin_fuzzy(),
            taskin_lqr(),
            inteco_ccpid(),
        );
        let _ = taskin_lqr_gain();
        for kind in PlantKind::ALL {
            assert_eq!(Rig::paper(kind).kind(), kind);
            assert!(Rig::paper(kind).plausibility().angle[0][1] > 0.0);
        }
        assert!(taskin().lqr.and_then(|l| l.q_diag.zip(l.r_diag)).is_some());
    }
}
