//! The NUCLEO's standalone mode (`--features stm32f4,standalone,<controller>`): no host. The
//! user button arms and disarms, the loop follows a reference profile built in from the rig
//! file's `[profile]` (`build.rs` generates [`crate::config::PROFILE`]), and defmt logs what
//! happens.
//!
//! Arming goes through the runtime's arming state machine exactly as from a host: a press
//! while disarmed is an `Arm` with the board's own handshake (so the N valid readings rule
//! holds), a press while armed or in failsafe is a `Disarm`. The profile's clock starts at
//! arming; at its end the board disarms (motors off).

/// One reference step: from `t_s` (s after arming) on, the reference is `angle` (rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// Start, s after arming.
    pub t_s: f32,
    /// Reference angle per axis, rad.
    pub angle: [f32; 2],
}

/// The built-in reference profile: steps in time order, the first at 0 (checked by the rig
/// crate when the rig file is read), and its end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Profile {
    /// The steps, each held until the next.
    pub steps: &'static [Step],
    /// End of the profile, s after arming: the board disarms.
    pub end_s: f32,
}

impl Profile {
    /// The reference angle at `t_s` after arming: the last step that has started (the first
    /// step's before 0).
    pub fn angle_at(&self, t_s: f32) -> [f32; 2] {
        self.steps
            .iter()
            .take_while(|s| s.t_s <= t_s)
            .last()
            .or(self.steps.first())
            .map_or([0.0; 2], |s| s.angle)
    }

    /// The profile is over at `t_s` after arming.
    pub fn is_done(&self, t_s: f32) -> bool {
        t_s >= self.end_s
    }
}

/// A push button sampled once per control period: a press counts once it has been down for
/// `stable` samples in a row, and the next press only after it was released as long.
#[derive(Clone, Copy, Debug)]
pub struct Button {
    stable: u16,
    count: u16,
    down: bool,
}

impl Button {
    /// A button that must hold its level for `stable` samples (at least 1).
    pub const fn new(stable: u16) -> Self {
        Self {
            stable: if stable == 0 { 1 } else { stable },
            count: 0,
            down: false,
        }
    }

    /// Take one sample (`pressed`: the pin reads pressed); `true` once per press.
    pub fn sample(&mut self, pressed: bool) -> bool {
        if pressed == self.down {
            self.count = 0;
            return false;
        }
        self.count = self.count.saturating_add(1);
        if self.count < self.stable {
            return false;
        }
        self.count = 0;
        self.down = pressed;
        pressed
    }
}
