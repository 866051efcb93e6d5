//! The bring-up check (`twinrotor-sim board check`, `docs/bring-up-check.md`): open-loop pulses
//! on a disarmed board, compared with what the rig file's model predicts for the same pulses.
//!
//! The board drives one motor at a time with a ramp from 0 to the rig file's `[check]
//! command` (its build refuses more), then the motors are off while the rig settles. The
//! gravity axis' motor goes first (TRMS pitch, TRAS main rotor), with `−command` as well if
//! `+command` moved nothing (a reversed motor pushes the beam into its stop); then the other.
//! The prediction ([`predict`]) is the model from rest at the rig file's rest angle, driven by
//! the commands the board reported; its angles are compared with the board's ([`compare`]):
//!
//! - **directions** ([`signs`]): per pulse and axis, whether the axis moved with the model or
//!   against it. On an axis without gravity that is the product of the motor's and the
//!   encoder's signs; on the gravity axis, the two motor wirings predict different motions (the
//!   beam lifts one way, falls or stays on its stop the other) and each sign is known alone.
//!   The couplings (TRMS `K_yp`, TRAS `k_vh`, `k_hv`) tie the axes together: on a TRMS every
//!   sign is known; on a TRAS whose beam hangs free, all four the other way round cannot be
//!   told from none.
//! - **counts per revolution**: observed over predicted extent in the pulses that move the
//!   axis most; the nearest power of two names a ×2, ×4, ÷2 or ÷4 encoder.
//! - **dead band**: the delay of the first counts of motion on the axis without gravity
//!   against the model's, times the ramp's slope.
//! - **rest angle** (gravity axis): a beam on its stop lifts off when the thrust beats gravity
//!   there (on a TRMS at `m g l cos θ_rest / K_pp` plus the dead band): the rest angle (and the
//!   stop with it) at which the model leaves its stop when the rig did; a beam that hangs free
//!   ends the check at its gravity equilibrium, whatever its rest angle, so the angle the board
//!   reads there gives `θ_rest`. A rest angle where the model's beam cannot rest at all (no
//!   stop there, not the equilibrium) is named as such.
//!
//! The rest angle, the dead bands and the scales are measured against the model with the
//! others as found so far, a few rounds until they settle: a wrong rest angle changes how far
//! the beam moves, which must not read as a wrong encoder.
//!
//! [`analyse`] measures, [`report`] judges and words it, [`record`] keeps a passed check next
//! to the rig file for `board`.

pub mod analyse;
pub mod compare;
pub mod data;
pub mod predict;
pub mod procedure;
pub mod record;
pub mod report;
pub mod rest;
pub mod signs;

#[cfg(test)]
mod tests;

use twinrotor_rig::PlantKind;

/// Which axis of a plant carries gravity, and the names of its axes and motors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// The plant.
    pub kind: PlantKind,
    /// The axis with gravity (and its motor, the same index): TRMS pitch, TRAS vertical.
    pub gravity: usize,
    /// The axis without gravity: TRMS yaw, TRAS horizontal.
    pub free: usize,
    /// The motors' names, in input order.
    pub motors: [&'static str; 2],
}

impl Layout {
    /// The layout of `kind`.
    pub const fn of(kind: PlantKind) -> Self {
        match kind {
            PlantKind::Trms => Self {
                kind,
                gravity: 0,
                free: 1,
                motors: ["pitch motor", "yaw motor"],
            },
            PlantKind::Tras => Self {
                kind,
                gravity: 1,
                free: 0,
                motors: ["tail rotor", "main rotor"],
            },
        }
    }

    /// The axes' names, in input order.
    pub fn axes(&self) -> [&'static str; 2] {
        self.kind.axes()
    }

    /// The motors in the order the check pulses them: the gravity axis' first.
    pub const fn order(&self) -> [usize; 2] {
        [self.gravity, self.free]
    }
}
