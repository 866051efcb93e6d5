//! What the rig file's model predicts for a recorded check: the plant from rest at the rig
//! file's rest angle, driven period by period by the commands the board reported.
//!
//! [`Model::fitted`] is the model with the rest angle and dead bands the check measured, against
//! which the encoders' scale is judged.
//!
//! The commands are taken from the board's own answers (not from the ramp the host asked for),
//! so a pulse the board cut short (a failsafe) is predicted as it happened. Like the rig, the
//! model stays where it is until the first non-zero command: a rig is at rest when it powers
//! up, and a model without stops need not be at an equilibrium at its rest angle.

use twinrotor_plant::{Motors, Plant, StopRange, Stops, Tras, Trms};

/// The rig file's plant model.
// One per check, never in a collection: boxing the larger variant would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug)]
pub enum Model {
    /// A TRMS.
    Trms(Trms),
    /// A TRAS (with its coupling terms).
    Tras(Tras),
}

impl Model {
    /// The model of `rig`.
    pub fn of(rig: &twinrotor_rig::Rig) -> Result<Self, crate::rig::RigChoiceError> {
        Ok(match rig.kind() {
            twinrotor_rig::PlantKind::Trms => Self::Trms(crate::rig::trms(rig)?),
            twinrotor_rig::PlantKind::Tras => Self::Tras(crate::rig::tras(rig, false)?),
        })
    }

    /// The angles (rad, model frame, not quantised) at the start of every period of
    /// `commands` (the command of each period, as the board reported it), from rest at `rest`,
    /// with each motor's command multiplied by `signs` (−1: that motor wired the other way).
    pub fn angles(
        &self,
        rest: [f64; 2],
        commands: &[[f64; 2]],
        signs: [f64; 2],
        dt: f64,
    ) -> Vec<[f64; 2]> {
        match self {
            Self::Trms(p) => step_all(p, p.at_rest(rest), commands, signs, dt, false),
            Self::Tras(p) => step_all(p, p.at_rest(rest), commands, signs, dt, false),
        }
    }

    /// The angles of `periods` periods with the motors off from rest at `rest`, not held: where
    /// the model's beam goes by itself (nowhere if `rest` is on a stop or at an equilibrium).
    pub fn drift(&self, rest: [f64; 2], periods: usize, dt: f64) -> Vec<[f64; 2]> {
        let off = vec![[0.0; 2]; periods];
        match self {
            Self::Trms(p) => step_all(p, p.at_rest(rest), &off, [1.0; 2], dt, true),
            Self::Tras(p) => step_all(p, p.at_rest(rest), &off, [1.0; 2], dt, true),
        }
    }

    /// Whether axis `axis` rests on one of its stops at `angle` (a bound within 1 µrad).
    pub fn stop_at(&self, axis: usize, angle: f64) -> bool {
        let stops = match self {
            Self::Trms(p) => p.stops(),
            Self::Tras(p) => p.stops(),
        };
        stops.range[axis.min(1)]
            .is_some_and(|r| (r.lo() - angle).abs() < 1e-6 || (r.hi() - angle).abs() < 1e-6)
    }

    /// The same model with its rest angles moved from `from` to `rest` (each stop bound the
    /// beam rested on moves with it: the rig rests on its stop, wherever that is) and with the
    /// dead bands `dead_band` (each at least 0).
    pub fn fitted(&self, from: [f64; 2], rest: [f64; 2], dead_band: [f64; 2]) -> Self {
        let moved = |mut stops: Stops| {
            for axis in 0..2 {
                let (a, b) = (from[axis], rest[axis]);
                if let Some(r) = stops.range[axis] {
                    let near = |x: f64| (x - a).abs() < 1e-6;
                    let (lo, hi) = match (near(r.lo()), near(r.hi())) {
                        (true, _) => (b, r.hi()),
                        (_, true) => (r.lo(), b),
                        _ => (r.lo(), r.hi()),
                    };
                    // A rest beyond the other stop keeps the rig file's range.
                    stops.range[axis] = StopRange::new(lo, hi).or(Some(r));
                }
            }
            stops
        };
        let band = dead_band.map(|d| d.max(0.0));
        match *self {
            Self::Trms(mut p) => {
                p.params.stops = moved(p.params.stops);
                p.params.dead_band = band;
                p.params.encoders.rest_angle = rest;
                Self::Trms(p)
            }
            Self::Tras(mut p) => {
                p.params.stops = moved(p.params.stops);
                p.params.dead_band = band;
                p.params.encoders.rest_angle = rest;
                Self::Tras(p)
            }
        }
    }
}

/// The angles at the start of each period of `commands` (times `signs`) from `x0`; `live`:
/// stepped from the start, else held until the first non-zero command.
fn step_all<const N: usize, P: Plant<N>>(
    plant: &P,
    x0: [f64; N],
    commands: &[[f64; 2]],
    signs: [f64; 2],
    dt: f64,
    mut live: bool,
) -> Vec<[f64; 2]> {
    let mut x = x0;
    let mut motors = Motors::AT_REST;
    commands
        .iter()
        .map(|u| {
            let angles = plant.angles(&x);
            live |= u.iter().any(|v| *v != 0.0);
            if live {
                let u = [u[0] * signs[0], u[1] * signs[1]];
                x = motors.step(plant, &x, &u, &[0.0; 2], dt, 1);
            }
            angles
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_model_rests_until_the_first_command_and_a_reversed_motor_pushes_the_other_way() {
        let model = Model::Trms(twinrotor_rig::papers::taskin_trms());
        let mut commands = vec![[0.0; 2]; 50];
        commands.extend((1..=100).map(|k| [0.0, 6.0 * f64::from(k) / 100.0]));
        let ahead = model.angles([0.0; 2], &commands, [1.0; 2], 1e-3);
        let back = model.angles([0.0; 2], &commands, [1.0, -1.0], 1e-3);
        assert_eq!(ahead.len(), 150);
        // Not stepped before the first command (the beam at 0 would fall).
        assert!(ahead[..=50].iter().all(|a| *a == [0.0; 2]));
        // The yaw motor turns the yaw (K_yy > 0); reversed, the other way.
        assert!(ahead[149][1] > 1e-3 && back[149][1] < -1e-3);
    }
}
