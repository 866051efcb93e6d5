//! The configuration checksum of the arming handshake: FNV-1a (32 bit) over the rig constants,
//! the controller's exported gains and its number format, so that a host armed for another rig
//! file, another gain set or another arithmetic (`f32` against fixed point) is refused.

use twinrotor_core::Plausibility;
use twinrotor_core::dilqr::PlaneGains;

use crate::rig::Rig;

/// The number format the controller computes in. Both formats run the same rig and gains but
/// command differently (`docs/fixed-point.md`), so a host predicting one must not arm a
/// firmware built for the other: the format is part of the checksum.
///
/// ```
/// use twinrotor_runtime::{Arithmetic, config_checksum};
///
/// let trms = twinrotor_rig::papers::taskin().firmware_constants();
///
/// assert_eq!(Arithmetic::Fixed.word().to_le_bytes(), *b"fixd");
/// assert_eq!(Arithmetic::default().name(), "f32");
/// assert_ne!(config_checksum(&trms, Arithmetic::F32), config_checksum(&trms, Arithmetic::Fixed));
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Arithmetic {
    /// IEEE `f32` (the controllers as on a core with an FPU).
    #[default]
    F32,
    /// Fixed point (`docs/fixed-point.md`, the firmware's `fixed` feature): the controllers
    /// for cores without an FPU.
    Fixed,
}

impl Arithmetic {
    /// The name on the command line (`--arith`): `"f32"` or `"fixed"`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::F32 => "f32",
            Self::Fixed => "fixed",
        }
    }

    /// The word the checksum adds for this format (ASCII "f32 " and "fixd").
    pub const fn word(self) -> u32 {
        match self {
            Self::F32 => u32::from_le_bytes(*b"f32 "),
            Self::Fixed => u32::from_le_bytes(*b"fixd"),
        }
    }
}

/// FNV-1a over 32-bit words, little-endian bytes.
///
/// ```
/// use twinrotor_runtime::checksum::Checksum;
///
/// // FNV-1a 32 of the bytes "a\0\0\0".
/// assert_eq!(Checksum::new().word(0x61).finish(), 0xF5E1_D3E4);
/// assert_eq!(Checksum::new().floats(&[1.0]), Checksum::new().word(1.0f32.to_bits()));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Checksum(u32);

impl Default for Checksum {
    fn default() -> Self {
        Self::new()
    }
}

impl Checksum {
    /// The FNV-1a offset basis.
    pub const fn new() -> Self {
        Self(0x811C_9DC5)
    }

    /// Continue from a finished checksum `state` (as if the words behind it came first).
    pub const fn resume(state: u32) -> Self {
        Self(state)
    }

    /// Add one word.
    pub fn word(mut self, word: u32) -> Self {
        for byte in word.to_le_bytes() {
            self.0 = (self.0 ^ u32::from(byte)).wrapping_mul(0x0100_0193);
        }
        self
    }

    /// Add the bit patterns of `values`.
    pub fn floats(self, values: &[f32]) -> Self {
        values.iter().fold(self, |c, v| c.word(v.to_bits()))
    }

    /// Add every constant of `rig`.
    pub fn rig(self, rig: &Rig) -> Self {
        let [c0, c1] = rig.counts_per_rev;
        self.floats(&[rig.period_s])
            .word(rig.period_us())
            .word(c0.get())
            .word(c1.get())
            .floats(&[rig.rate_time_constant_s])
            .plausibility(&rig.plausibility)
            .floats(&rig.max_angle_step)
            .floats(&rig.limits)
            .flags(&rig.encoder_reversed)
            .floats(&rig.rest_angle)
            .flags(&rig.motor_reversed)
            .word(rig.pwm_hz)
            .floats(&rig.check.command)
            .word(rig.check.periods)
    }

    fn flags(self, flags: &[bool]) -> Self {
        flags.iter().fold(self, |c, f| c.word(u32::from(*f)))
    }

    fn plausibility(self, p: &Plausibility) -> Self {
        p.angle
            .iter()
            .chain(&p.reference_angle)
            .fold(self, |c, range| c.floats(range))
            .floats(&p.rate)
            .floats(&p.reference_rate)
            .floats(&[p.hold_s])
    }

    /// Add the controller's number format.
    pub fn arithmetic(self, arithmetic: Arithmetic) -> Self {
        self.word(arithmetic.word())
    }

    /// Add exported DILQRC gains (both planes).
    pub fn plane_gains(self, planes: &[PlaneGains; 2]) -> Self {
        planes.iter().fold(self, |c, g| {
            g.a_d
                .iter()
                .fold(c, |c, row| c.floats(row))
                .floats(&g.b_d)
                .floats(&g.l)
                .floats(&g.k)
                .floats(&[g.k_e])
        })
    }

    /// The checksum.
    pub const fn finish(self) -> u32 {
        self.0
    }
}

/// The checksum of `rig` and the number format (controllers whose gains are `twinrotor-core`
/// constants, the same code on both ends).
///
/// ```
/// use twinrotor_runtime::{Arithmetic, config_checksum};
///
/// let trms = twinrotor_rig::papers::taskin().firmware_constants();
/// let tras = twinrotor_rig::papers::inteco().firmware_constants();
///
/// let base = config_checksum(&trms, Arithmetic::F32);
/// assert_ne!(base, config_checksum(&tras, Arithmetic::F32));
/// let wider = twinrotor_runtime::Rig { limits: [24.0, 15.000_001], ..trms };
/// assert_ne!(base, config_checksum(&wider, Arithmetic::F32));
/// // The controllers' hold is part of what the board flies.
/// let plausibility = twinrotor_core::Plausibility { hold_s: 0.2, ..trms.plausibility };
/// let longer = twinrotor_runtime::Rig { plausibility, ..trms };
/// assert_ne!(base, config_checksum(&longer, Arithmetic::F32));
/// ```
pub fn config_checksum(rig: &Rig, arithmetic: Arithmetic) -> u32 {
    Checksum::new().rig(rig).arithmetic(arithmetic).finish()
}

/// The checksum of `rig`, exported DILQRC gains and the number format.
///
/// ```
/// use twinrotor_core::dilqr::PlaneGains;
/// use twinrotor_runtime::{Arithmetic, config_checksum, dilqr_config_checksum};
///
/// let tras = twinrotor_rig::papers::inteco().firmware_constants();
///
/// let zero = [0.0; 3];
/// let gains = PlaneGains { a_d: [zero; 3], b_d: zero, l: zero, k: zero, k_e: 0.0 };
/// let mut other = gains;
/// other.k_e = -0.1;
/// let base = dilqr_config_checksum(&tras, &[gains; 2], Arithmetic::F32);
/// assert_ne!(base, dilqr_config_checksum(&tras, &[gains, other], Arithmetic::F32));
/// assert_ne!(base, config_checksum(&tras, Arithmetic::F32));
/// ```
pub fn dilqr_config_checksum(rig: &Rig, planes: &[PlaneGains; 2], arithmetic: Arithmetic) -> u32 {
    Checksum::new()
        .rig(rig)
        .plane_gains(planes)
        .arithmetic(arithmetic)
        .finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::{TRAS, TRMS};

    #[test]
    fn fnv1a_matches_the_reference_vector() {
        // FNV-1a 32 of the bytes "a\0\0\0" (the word 0x61, little-endian): computed by the
        // published algorithm, byte by byte.
        let mut h: u32 = 0x811C_9DC5;
        for b in [0x61u8, 0, 0, 0] {
            h = (h ^ u32::from(b)).wrapping_mul(0x0100_0193);
        }
        assert_eq!(Checksum::new().word(0x61).finish(), h);
        // And the catalogue value of FNV-1a 32 for the single byte "a".
        let one = (0x811C_9DC5u32 ^ 0x61).wrapping_mul(0x0100_0193);
        assert_eq!(one, 0xE40C_292C);
    }

    #[test]
    fn every_rig_constant_changes_the_checksum() {
        let base = config_checksum(&TRMS, Arithmetic::F32);
        assert_ne!(base, config_checksum(&TRAS, Arithmetic::F32));
        let mut rig = TRMS;
        rig.limits[1] = 15.000_001;
        assert_ne!(config_checksum(&rig, Arithmetic::F32), base);
        let mut rig = TRMS;
        rig.rate_time_constant_s = 0.021;
        assert_ne!(config_checksum(&rig, Arithmetic::F32), base);
        let mut rig = TRMS;
        rig.plausibility.rate[0] *= 2.0;
        assert_ne!(config_checksum(&rig, Arithmetic::F32), base);
        let mut rig = TRMS;
        rig.max_angle_step[0] = 0.2;
        assert_ne!(config_checksum(&rig, Arithmetic::F32), base);
    }

    #[test]
    fn the_number_format_changes_the_checksum() {
        for rig in [TRMS, TRAS] {
            assert_ne!(
                config_checksum(&rig, Arithmetic::F32),
                config_checksum(&rig, Arithmetic::Fixed)
            );
        }
        assert_ne!(Arithmetic::F32.word(), Arithmetic::Fixed.word());
    }
}
