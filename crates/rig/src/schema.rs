//! The sections of a rig file as serde structs: one struct per TOML table, every key
//! documented with its unit. Unknown keys are errors (`deny_unknown_fields`); every key is
//! required unless its doc says otherwise.
//!
//! Per-axis values are two-element arrays in the controller's axis order: TRMS `[pitch, yaw]`,
//! TRAS `[horizontal, vertical]`.

use serde::{Deserialize, Serialize};

/// The plant model a rig file describes (`kind`).
///
/// ```
/// use twinrotor_rig::PlantKind;
///
/// assert_eq!(PlantKind::ALL.map(PlantKind::name), ["trms", "tras"]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum PlantKind {
    /// TRMS / 2-DOF helicopter (Taskin 2014), commands in volts.
    Trms,
    /// INTECO TRAS (Al-Haddad & Wahid), commands normalised to `[-1, 1]`.
    Tras,
}

impl PlantKind {
    /// Both kinds.
    pub const ALL: [Self; 2] = [Self::Trms, Self::Tras];

    /// The name in a rig file and on the command line: `"trms"` or `"tras"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Trms => "trms",
            Self::Tras => "tras",
        }
    }

    /// Axis names in input order (as in the simulator's JSON output).
    pub fn axes(self) -> [&'static str; 2] {
        match self {
            Self::Trms => ["pitch", "yaw"],
            Self::Tras => ["horizontal", "vertical"],
        }
    }

    /// Unit of the plant's inputs (commands, disturbances, IAC and TV): volts on the TRMS,
    /// normalised `[-1, 1]` on the TRAS (±24 V on the rig).
    pub fn input_unit(self) -> &'static str {
        match self {
            Self::Trms => "V",
            Self::Tras => "normalised",
        }
    }
}

/// A plant name that is neither `trms` nor `tras`.
///
/// ```
/// use twinrotor_rig::PlantKind;
///
/// let err = "heli".parse::<PlantKind>().unwrap_err();
/// assert_eq!(err.to_string(), "unknown plant 'heli' (expected trms or tras)");
/// ```
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown plant '{0}' (expected trms or tras)")]
pub struct UnknownPlant(pub String);

impl std::str::FromStr for PlantKind {
    type Err = UnknownPlant;
    fn from_str(s: &str) -> Result<Self, UnknownPlant> {
        match s {
            "trms" => Ok(Self::Trms),
            "tras" => Ok(Self::Tras),
            _ => Err(UnknownPlant(s.to_string())),
        }
    }
}

/// `[plant]` of a `trms` rig: the fields of `twinrotor_plant::TrmsParams`.
///
/// ```
/// use twinrotor_rig::{Plant, PlantKind, Rig};
///
/// let rig = Rig::paper(PlantKind::Trms);
/// let Plant::Trms(plant) = &rig.plant else { panic!("a TRMS rig") };
/// let params = rig.trms_params().unwrap();
/// assert_eq!((params.j_p, params.point_mass_inertia), (plant.j_p, plant.point_mass_inertia));
/// assert_eq!(params.voltage_limit, rig.actuator.limits); // from [actuator]
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TrmsPlant {
    /// Pitch moment of inertia `J_p`, kg·m² (> 0).
    pub j_p: f64,
    /// Yaw moment of inertia `J_y`, kg·m² (> 0).
    pub j_y: f64,
    /// Pitch viscous damping `B_p`, N·m·s/rad (≥ 0).
    pub b_p: f64,
    /// Yaw viscous damping `B_y`, N·m·s/rad (≥ 0).
    pub b_y: f64,
    /// Pitch-motor torque on pitch `K_pp`, N·m/V (> 0).
    pub k_pp: f64,
    /// Yaw-motor torque on pitch `K_py`, N·m/V (any sign).
    pub k_py: f64,
    /// Yaw-motor torque on yaw `K_yy`, N·m/V (> 0).
    pub k_yy: f64,
    /// Pitch-motor torque on yaw `K_yp`, N·m/V (any sign).
    pub k_yp: f64,
    /// Centre-of-mass distance from the pitch axis `l_cm`, m (≥ 0).
    pub l_cm: f64,
    /// Moving mass `m`, kg (> 0).
    pub m: f64,
    /// Gravitational acceleration, m/s² (> 0).
    pub g: f64,
    /// Add the point-mass inertia `m l²` to the pitch and `m l² cos² θ` to the yaw inertia.
    pub point_mass_inertia: bool,
}

/// `[plant]` of a `tras` rig: the fields of `twinrotor_plant::TrasParams`, with the gravity
/// and coupling terms flattened.
///
/// ```
/// use twinrotor_rig::{PlantKind, Rig};
///
/// // The part of J_h that does not turn with the beam must be less than J_h.
/// let rig = Rig::paper(PlantKind::Tras);
/// let j_h = rig.plant_get("j_h")?;
/// let err = rig.with_plant("j_h_fixed", j_h).unwrap_err();
/// assert!(err.message().starts_with("[plant] j_h_fixed = "), "{err}");
/// assert_eq!(rig.tras_params().unwrap().gravity[0], rig.plant_get("g_cos")?);
/// # Ok::<(), twinrotor_rig::RigError>(())
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TrasPlant {
    /// Tail-rotor arm `l_t`, m (> 0).
    pub l_t: f64,
    /// Main-rotor arm `l_m`, m (> 0).
    pub l_m: f64,
    /// Horizontal friction `k_h`, N·m·s/rad (≥ 0).
    pub k_h: f64,
    /// Vertical friction `k_v`, N·m·s/rad (≥ 0).
    pub k_v: f64,
    /// Moment of inertia about the vertical axis `J_h`, kg·m² (> 0).
    pub j_h: f64,
    /// Moment of inertia about the horizontal axis `J_v`, kg·m² (> 0).
    pub j_v: f64,
    /// Tail-rotor inertia `I_h`, kg·m² (> 0).
    pub i_h: f64,
    /// Main-rotor inertia `I_v`, kg·m² (> 0).
    pub i_v: f64,
    /// Tail-rotor friction constant `a1`, N·m·s²/rad² (≥ 0).
    pub a1: f64,
    /// Main-rotor friction constant `a2`, N·m·s²/rad² (≥ 0).
    pub a2: f64,
    /// Tail thrust `F_h(ω)`, N: coefficients of `ω⁵ … ω⁰` (ω in rad/s).
    pub f_h: [f64; 6],
    /// Tail-rotor drive curve `H_h(ω)`, normalised command: coefficients of `ω⁵ … ω⁰`.
    pub h_h: [f64; 6],
    /// Main thrust `F_v(ω)`, N: coefficients of `ω⁵ … ω⁰`.
    pub f_v: [f64; 6],
    /// Main-rotor drive curve `H_v(ω)`, normalised command: coefficients of `ω⁵ … ω⁰`.
    pub h_v: [f64; 6],
    /// Gravity torque `G(α) = g_cos cos α + g_sin sin α`: `g_cos`, N·m.
    pub g_cos: f64,
    /// Gravity torque: `g_sin`, N·m.
    pub g_sin: f64,
    /// `J_h` varies with the pitch angle and the horizontal forces carry `cos α_v`.
    pub geometric: bool,
    /// Part of `J_h` that does not scale with `cos² α_v`, kg·m² (0 ≤ it < `j_h`).
    pub j_h_fixed: f64,
    /// Main-rotor input reaction on the azimuth `k_vh`, N·m per unit command.
    pub k_vh: f64,
    /// Tail-rotor input reaction on the pitch `k_hv`, N·m per unit command.
    pub k_hv: f64,
    /// Centrifugal (gyroscopic) coefficient `c_g`, kg·m².
    pub c_g: f64,
}

/// `[actuator]`.
///
/// ```
/// use twinrotor_rig::schema::Actuator;
///
/// let actuator: Actuator = toml::from_str("limits = [24.0, 15.0]")?;
/// assert_eq!(actuator.limits, [24.0, 15.0]);
/// assert!(toml::from_str::<Actuator>("limits = [1.0, 1.0]\nlimit = 2.0").is_err()); // unknown key
/// # Ok::<(), toml::de::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Actuator {
    /// Symmetric command limit `±limits[i]` per motor, command units: V (TRMS), normalised
    /// (TRAS, at most 1: the model's input range). > 0.
    pub limits: [f64; 2],
    /// Per motor: wired the other way round, so that the board inverts the command's sign at
    /// the H-bridge (a positive command must push its axis towards positive angles). Optional,
    /// default `[false, false]`.
    #[serde(default)]
    pub reversed: [bool; 2],
    /// Per motor: the amplifier/motor dead band, command units (≥ 0, below the limit): a
    /// command of smaller magnitude does not turn the rotor, a larger one acts as if reduced by
    /// it. The simulator models it; the board does not compensate it. Optional, default 0.
    #[serde(default)]
    pub dead_band: [f64; 2],
    /// Per motor: the time constant of the rotor's first-order lag behind its command, s
    /// (0 to [`Actuator::MAX_LAG_S`]; 0: no lag, as in the papers' models). The simulator
    /// models it; `identify` can fit it. Optional, default 0.
    #[serde(default)]
    pub lag_s: [f64; 2],
    /// PWM frequency of the motor drives, Hz (1 000 to 100 000). Optional, default
    /// [`Actuator::DEFAULT_PWM_FREQUENCY_HZ`].
    #[serde(default = "default_pwm_frequency_hz")]
    pub pwm_frequency_hz: u32,
}

impl Actuator {
    /// The PWM frequency of a rig file that states none, Hz: above hearing, within the
    /// switching limits of common H-bridges.
    pub const DEFAULT_PWM_FREQUENCY_HZ: u32 = 20_000;
    /// The longest motor lag a rig file may state, s: longer than any rotor's (INTECO's are
    /// tens of ms to about a second).
    pub const MAX_LAG_S: f64 = 5.0;
}

fn default_pwm_frequency_hz() -> u32 {
    Actuator::DEFAULT_PWM_FREQUENCY_HZ
}

/// `[encoder]`.
///
/// ```
/// use twinrotor_rig::schema::Encoder;
///
/// let text = "counts_per_rev = [4096, 8192]\nrate_time_constant_s = 0.02";
/// let encoder: Encoder = toml::from_str(text)?;
/// assert_eq!(encoder.counts_per_rev, [4096, 8192]);
/// // Counts are integers in a rig file.
/// assert!(toml::from_str::<Encoder>(&text.replace("4096", "4096.0")).is_err());
/// # Ok::<(), toml::de::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Encoder {
    /// Counts per revolution after ×4 quadrature decoding, per axis (> 0).
    pub counts_per_rev: [u32; 2],
    /// Per axis: the encoder counts down for a positive angle (mounted the other way round).
    /// Optional, default `[false, false]`.
    #[serde(default)]
    pub reversed: [bool; 2],
    /// Per axis: the angle where the rig rests when the board powers up, rad, in the model's
    /// frame (TRMS pitch 0 = beam horizontal; TRAS vertical 0 = beam horizontal). A quadrature
    /// counter reads 0 there, so the board's angle is `rest_angle ± counts · 2π / counts_per_rev`.
    /// Within the plausible angle range (and the `[stops]`, if any). Optional, default
    /// `[0.0, 0.0]`.
    #[serde(default)]
    pub rest_angle: [f64; 2],
    /// Time constant of the firmware's rate filter (first-order low pass of the angle
    /// difference), s (≥ 0; 0 = raw differences).
    pub rate_time_constant_s: f64,
}

/// `[control]`.
///
/// ```
/// use twinrotor_rig::schema::Control;
/// use twinrotor_rig::{PlantKind, Rig, paper_text};
///
/// let control: Control = toml::from_str("period_s = 0.01")?;
/// assert_eq!(control.period_s, 0.01);
/// let text = paper_text(PlantKind::Trms).replace("period_s = 0.001", "period_s = 0.0");
/// let err = Rig::from_toml(&text).unwrap_err();
/// assert_eq!(err.message(), "[control] period_s = 0: must be > 0");
/// # Ok::<(), toml::de::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Control {
    /// Control period, s (> 0, at most 1).
    pub period_s: f64,
}

/// `[plausibility]`: what the rig can physically produce; other inputs are rejected by the
/// controllers and latch a fault in the firmware's control loop.
///
/// ```
/// use twinrotor_rig::schema::PlausibilitySection;
///
/// let text = "angle = [[-2.0, 2.0], [-25.0, 25.0]]\nrate = [50.0, 50.0]\n\
///             reference_angle = [[-2.0, 2.0], [-25.0, 25.0]]\nreference_rate = [50.0, 50.0]\n\
///             max_angle_step = [0.1, 0.1]";
/// let section: PlausibilitySection = toml::from_str(text)?;
/// assert_eq!(section.hold_s, 0.1); // optional: the default hold, s
/// assert_eq!(section.hold_s as f32, twinrotor_core::DEFAULT_HOLD_S);
/// # Ok::<(), toml::de::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PlausibilitySection {
    /// Measured angle range `[lo, hi]` per axis, rad (lo < hi).
    pub angle: [[f64; 2]; 2],
    /// Largest measured `|rate|` per axis, rad/s (> 0).
    pub rate: [f64; 2],
    /// Reference angle range `[lo, hi]` per axis, rad (lo < hi).
    pub reference_angle: [[f64; 2]; 2],
    /// Largest reference `|rate|` per axis, rad/s (> 0).
    pub reference_rate: [f64; 2],
    /// Largest plausible angle change per control period, rad (> 0).
    pub max_angle_step: [f64; 2],
    /// Longest time a controller holds its last command over rejected measurements, s
    /// (0 to [`PlausibilitySection::MAX_HOLD_S`]; optional, default
    /// [`twinrotor_core::DEFAULT_HOLD_S`]); then the command is zero and the fault latches.
    #[serde(default = "default_hold_s")]
    pub hold_s: f64,
}

impl PlausibilitySection {
    /// The largest `hold_s` a rig file may state, s: beyond half a second a held command
    /// (possibly saturated) outlasts the time constants of both rigs.
    pub const MAX_HOLD_S: f64 = 0.5;
}

/// [`twinrotor_core::DEFAULT_HOLD_S`] as the rig file writes it (`0.1`, not the `f64` of the
/// `f32`).
fn default_hold_s() -> f64 {
    const HOLD_S: f64 = 0.1;
    const _: () = assert!(HOLD_S as f32 == twinrotor_core::DEFAULT_HOLD_S);
    HOLD_S
}

/// `[stops]` (optional): the mechanical range `[lo, hi]` of each axis that has one, rad
/// (finite, lo < hi), keyed by axis name (TRMS `pitch`, `yaw`; TRAS `horizontal`, `vertical`);
/// an axis not named turns freely. The plant models end the axis' travel there
/// (`twinrotor_plant::stops`: an inelastic stop).
///
/// ```
/// use twinrotor_rig::{PlantKind, Rig, paper_text};
///
/// let text = format!("{}\n[stops]\npitch = [-0.7, 0.7]\n", paper_text(PlantKind::Trms));
/// let rig = Rig::from_toml(&text)?;
/// assert_eq!(rig.stops.range, [Some([-0.7, 0.7]), None]);
/// let stop = rig.trms_params().unwrap().stops.range[0].unwrap();
/// assert_eq!((stop.lo(), stop.hi()), (-0.7, 0.7));
/// // The paper rigs have none (their scenarios go beyond a real rig's stops).
/// assert!(!Rig::paper(PlantKind::Trms).stops.any());
/// # Ok::<(), twinrotor_rig::RigError>(())
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stops {
    /// Per axis in the controller's axis order, `[lo, hi]`, rad; `None`: no stops.
    pub range: [Option<[f64; 2]>; 2],
}

impl Stops {
    /// Whether either axis has stops.
    pub fn any(&self) -> bool {
        self.range.iter().any(Option::is_some)
    }
}

/// `[stops]` of a `trms` rig as written.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TrmsStops {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw: Option<[f64; 2]>,
}

/// `[stops]` of a `tras` rig as written.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TrasStops {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub horizontal: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertical: Option<[f64; 2]>,
}

/// `[check]` (optional): the bring-up check's open-loop pulses (`twinrotor-sim board
/// check`). The board applies them only while disarmed, one motor at a time: a ramp from 0 to
/// at most `command[i]` over `pulse_s`, then the motors off. A rig file without this table has
/// no check: the board refuses check pulses.
///
/// ```
/// use twinrotor_rig::schema::Check;
///
/// let check: Check = toml::from_str("command = [18.0, 6.0]\npulse_s = 0.8")?;
/// assert_eq!(check.command, [18.0, 6.0]);
/// # Ok::<(), toml::de::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Check {
    /// Largest pulse command per motor, command units (> 0, at most `[actuator] limits`).
    pub command: [f64; 2],
    /// Length of one pulse, s (at least two control periods, at most
    /// [`Check::MAX_PULSE_S`]).
    pub pulse_s: f64,
}

impl Check {
    /// The longest pulse a rig file may state, s: a check pulse is short, and an open-loop
    /// command held for longer lets a rig run into its stops hard.
    pub const MAX_PULSE_S: f64 = 2.0;
}

/// `[profile]` (optional): the built-in reference profile of the NUCLEO's standalone mode
/// (button-armed, no host): reference steps, each held until the next; the run ends (the board
/// disarms) at `end_s`.
///
/// ```
/// use twinrotor_rig::{PlantKind, Rig, paper_text};
///
/// let rig = Rig::paper(PlantKind::Trms);
/// let profile = rig.profile.as_ref().unwrap();
/// assert_eq!(profile.step_times_s.len(), profile.step_angles.len());
/// let early = paper_text(PlantKind::Trms).replace("end_s = 35.0", "end_s = 20.0");
/// let err = Rig::from_toml(&early).unwrap_err();
/// assert_eq!(err.message(), "[profile] end_s = 20: must be after the last step's time 25");
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Start time of each step, s from arming: the first 0, strictly increasing, at most
    /// [`Profile::MAX_STEPS`] steps.
    pub step_times_s: Vec<f64>,
    /// Reference angle of each step per axis, rad (within `[plausibility] reference_angle`);
    /// as many as `step_times_s`.
    pub step_angles: Vec<[f64; 2]>,
    /// End of the profile, s from arming (> the last step's time).
    pub end_s: f64,
}

impl Profile {
    /// Most steps a profile may have (the firmware holds them in flash).
    pub const MAX_STEPS: usize = 32;
}

/// Anti-windup of a controller's integrators (`anti_windup` key).
///
/// ```
/// use twinrotor_rig::{PlantKind, Rig, paper_text};
/// use twinrotor_rig::schema::AntiWindupKind;
///
/// assert_eq!(Rig::paper(PlantKind::Trms).lqr.unwrap().anti_windup, AntiWindupKind::None);
/// // Back-calculation needs its gain.
/// let none = "anti_windup = \"none\"";
/// let text = paper_text(PlantKind::Trms).replace(none, "anti_windup = \"back_calculation\"");
/// let err = Rig::from_toml(&text).unwrap_err();
/// assert!(err.message().starts_with("[lqr]: missing key `tracking_gain`"), "{err}");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AntiWindupKind {
    /// None: the integrators run free (within their `integral_limits`).
    None,
    /// Conditional integration: no integration further into saturation.
    Clamping,
    /// Back-calculation with gain `tracking_gain`.
    BackCalculation,
}

/// `[fuzzy]` (TRMS): Taskin's fuzzy controller, per axis `[pitch, yaw]`; its command limits
/// are `[actuator] limits`.
///
/// ```
/// use twinrotor_rig::{PlantKind, Rig};
///
/// let config = Rig::paper(PlantKind::Trms).fuzzy_config()?;
/// assert_eq!(config.axes.map(|a| a.limits), [[-24.0, 24.0], [-15.0, 15.0]]);
/// assert!(Rig::paper(PlantKind::Tras).fuzzy_config().is_err()); // no [fuzzy] on a TRAS
/// # Ok::<(), twinrotor_rig::RigError>(())
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fuzzy {
    /// `SF₁`: `λ_N = SF₁ λ`, s/rad (> 0).
    pub sf_lambda: [f64; 2],
    /// `SF₂`: `ė_N = SF₂ ė`, s/rad (> 0).
    pub sf_rate: [f64; 2],
    /// `SF₃`: `e_N = SF₃ e`, 1/rad (> 0).
    pub sf_error: [f64; 2],
    /// `SF₄`: `u = SF₄ u_N`, V (> 0).
    pub sf_output: [f64; 2],
    /// `α` in `λ = ė + α e`, 1/s (≥ 0).
    pub alpha: [f64; 2],
}

/// `[lqr]` (TRMS): FF+LQR+PID; command limits are `[actuator] limits`.
///
/// ```
/// use twinrotor_rig::{PlantKind, Rig};
///
/// // The feed-forward, V: K_ff m g l_cm / K_pp from [plant] ((a.12)).
/// let rig = Rig::paper(PlantKind::Trms);
/// let config = rig.lqr_config()?;
/// let k_ff = rig.lqr.as_ref().unwrap().k_ff;
/// let u_ff = k_ff * rig.trms_params().unwrap().gravity_voltage(0.0);
/// assert_eq!(config.ff_gain, u_ff as f32);
/// # Ok::<(), twinrotor_rig::RigError>(())
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Lqr {
    /// LQR gain `K`: columns `[θ, ψ, θ̇, ψ̇, ∫θ, ∫ψ]`, rows `[u_p, u_y]`; V/rad, V/(rad/s),
    /// V/(rad·s).
    pub k: [[f64; 6]; 2],
    /// Gravity feed-forward factor `K_ff` (dimensionless): `u_ff = K_ff m g l_cm / K_pp ·
    /// cos θ_d` V, from `[plant]`.
    pub k_ff: f64,
    /// Anti-windup: `"none"`, `"clamping"` or `"back_calculation"`.
    pub anti_windup: AntiWindupKind,
    /// Back-calculation gain, 1/s (> 0); only (and then required) with `"back_calculation"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking_gain: Option<f64>,
    /// Symmetric bound of each integral action `V_i`, V (> 0).
    pub integral_limits: [f64; 2],
    /// Diagonal of the design weight `Q` on `[θ, ψ, θ̇, ψ̇, ∫θ, ∫ψ]` (≥ 0) that `k` was designed
    /// with, if stated: the default of `design lqr` on this rig.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q_diag: Option<[f64; 6]>,
    /// Diagonal of the design weight `R` on `[u_p, u_y]` (> 0), if stated, as `q_diag`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r_diag: Option<[f64; 2]>,
}

/// The LQR weights of one DILQRC plane (`[dilqr.horizontal]`, `[dilqr.vertical]`).
///
/// ```
/// use twinrotor_plant::TrasPlane;
/// use twinrotor_rig::{PlantKind, Rig};
///
/// let weights = Rig::paper(PlantKind::Tras).dilqr_weights(TrasPlane::Vertical)?.clone();
/// // Q weighs the angle and the integral state alike (docs/tras.md §Deviations, item 5).
/// assert_eq!(weights.q_diag[0], weights.q_diag[3]);
/// assert!(weights.r > 0.0);
/// # Ok::<(), twinrotor_rig::RigError>(())
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DilqrPlane {
    /// Diagonal of `Q` on `[x1, x2, x3, x_a]` (angle, momentum, rotor, integral) (each ≥ 0).
    pub q_diag: [f64; 4],
    /// Input weight `R` (> 0).
    pub r: f64,
    /// Observer poles = this × the controller poles (> 0).
    pub observer_scale: f64,
}

/// Which `(A, B)` the DILQRC is designed on (`[dilqr] model`).
///
/// ```
/// use twinrotor_plant::TrasPlane;
/// use twinrotor_rig::{PlantKind, Rig};
/// use twinrotor_rig::schema::DilqrModel;
///
/// let rig = Rig::paper(PlantKind::Tras);
/// assert_eq!(rig.dilqr.as_ref().unwrap().model, DilqrModel::Printed);
/// assert_eq!(rig.dilqr_plane_model(TrasPlane::Vertical)?, TrasPlane::Vertical.printed());
/// # Ok::<(), twinrotor_rig::RigError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "snake_case")]
pub enum DilqrModel {
    /// The matrices printed in the paper (Eq. 11/12), whatever `[plant]` says.
    Printed,
    /// `[plant]` linearised at rest (each plane's own block).
    #[cfg_attr(feature = "clap", value(alias = "linearized"))]
    Linearised,
}

impl DilqrModel {
    /// The name in a rig file and on the command line: `"printed"` or `"linearised"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Printed => "printed",
            Self::Linearised => "linearised",
        }
    }
}

/// `[dilqr]` (TRAS): decoupled integral LQR with observers, designed on the host at the
/// control period; command limits are `[actuator] limits`.
///
/// ```
/// use twinrotor_core::dilqr::PlaneGains;
/// use twinrotor_rig::{PlantKind, Rig};
///
/// // The plane gains come from the design on the host; the rest from the rig.
/// let rig = Rig::paper(PlantKind::Tras);
/// let zero = [0.0; 3];
/// let gains = PlaneGains { a_d: [zero; 3], b_d: zero, l: zero, k: zero, k_e: 0.0 };
/// let config = rig.dilqr_config([gains; 2])?;
/// assert_eq!(config.limits, rig.limits());
/// # Ok::<(), twinrotor_rig::RigError>(())
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Dilqr {
    /// Design model: `"printed"` or `"linearised"`.
    pub model: DilqrModel,
    /// Anti-windup: `"none"`, `"clamping"` or `"back_calculation"`.
    pub anti_windup: AntiWindupKind,
    /// Back-calculation gain `k_t` (Eq. 30–31), 1/s (> 0); only with `"back_calculation"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking_gain: Option<f64>,
    /// Symmetric bound of each plane's integral action `K_e x_a`, normalised command (> 0).
    pub integral_limits: [f64; 2],
    /// Horizontal plane weights.
    pub horizontal: DilqrPlane,
    /// Vertical plane weights.
    pub vertical: DilqrPlane,
}

/// `[ccpid]` (TRAS): cross-coupled PID, per output `[horizontal, vertical]`; command limits
/// are `[actuator] limits`.
///
/// ```
/// use twinrotor_rig::{PlantKind, Rig};
///
/// let rig = Rig::paper(PlantKind::Tras);
/// let config = rig.ccpid_config()?;
/// let file = rig.ccpid.unwrap();
/// assert_eq!(config.own[1].kp, file.own_kp[1] as f32);
/// assert_eq!(config.cross[0].tf, file.cross_tf[0] as f32);
/// # Ok::<(), twinrotor_rig::RigError>(())
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Ccpid {
    /// Own path proportional gain, per rad.
    pub own_kp: [f64; 2],
    /// Own path integral gain, per rad·s.
    pub own_ki: [f64; 2],
    /// Own path derivative gain (on the measurement), per rad/s.
    pub own_kd: [f64; 2],
    /// Own path derivative filter time constant, s (≥ 0).
    pub own_tf: [f64; 2],
    /// Cross path (the other axis to this output) proportional gain, per rad.
    pub cross_kp: [f64; 2],
    /// Cross path integral gain, per rad·s.
    pub cross_ki: [f64; 2],
    /// Cross path derivative gain, per rad/s.
    pub cross_kd: [f64; 2],
    /// Cross path derivative filter time constant, s (≥ 0).
    pub cross_tf: [f64; 2],
    /// Anti-windup: `"none"`, `"clamping"` or `"back_calculation"`.
    pub anti_windup: AntiWindupKind,
    /// Back-calculation gain `1/T_t`, 1/s (> 0); only with `"back_calculation"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking_gain: Option<f64>,
    /// Symmetric bound of each integral term, normalised command (> 0).
    pub integral_limits: [f64; 2],
}
