//! What a rig becomes: the plant models' parameters (`f64`), the controllers' configurations
//! and the firmware's rig constants (`f32`, as the controllers run).

use std::num::NonZeroU32;

use twinrotor_core::Plausibility;
use twinrotor_core::antiwindup::{AntiWindup, Limits};
use twinrotor_core::dilqr::{DilqrConfig, PlaneGains};
use twinrotor_core::fuzzy::{AxisConfig, FuzzyConfig};
use twinrotor_core::lqr::LqrPidConfig;
use twinrotor_core::pid::{CrossCoupledPidConfig, PidGains};
use twinrotor_plant::{
    Linearisation, StopRange, Stops, Tras, TrasCoupling, TrasParams, TrasPlane, Trms, TrmsParams,
    linearise,
};
use twinrotor_runtime::stability::{CcpidModel, LqrModel};

use crate::error::RigError;
use crate::schema::{AntiWindupKind, DilqrModel, DilqrPlane, PlantKind};
use crate::{Plant, Rig};

fn f32s<const N: usize>(v: &[f64; N]) -> [f32; N] {
    v.map(|x| x as f32)
}

fn range(r: &[[f64; 2]; 2]) -> [[f32; 2]; 2] {
    r.map(|lohi| f32s(&lohi))
}

fn anti_windup(kind: AntiWindupKind, gain: Option<f64>) -> AntiWindup {
    match kind {
        AntiWindupKind::None => AntiWindup::None,
        AntiWindupKind::Clamping => AntiWindup::Clamping,
        // Validation requires the gain with back-calculation.
        AntiWindupKind::BackCalculation => AntiWindup::BackCalculation {
            gain: gain.unwrap_or(1.0) as f32,
        },
    }
}

fn symmetric(v: &[f64; 2]) -> [Limits; 2] {
    v.map(|x| Limits::symmetric(x as f32))
}

/// The TRMS model the FF+LQR+PID is designed on: `plant` linearised at `θ = ψ = 0`, rates 0,
/// with the hover input `[m g l / K_pp, 0]` (the equilibrium; the Jacobians at 0 do not depend
/// on it). The one copy of this model: `twinrotor_design::trms_integral_lqr` and
/// `twinrotor-sim design lqr` design on it, [`Rig::lqr_model`] gives it to the board's
/// stability check.
///
/// ```
/// use twinrotor_plant::Trms;
/// use twinrotor_rig::trms_hover_linearisation;
///
/// let plant = Trms::new(twinrotor_rig::papers::taskin().trms_params().unwrap());
/// let lin = trms_hover_linearisation(&plant);
/// assert_eq!(lin.a[0][2], 1.0); // θ' = θ̇
/// assert!(lin.b[2][0] > 0.0); // the pitch motor lifts
/// ```
pub fn trms_hover_linearisation(plant: &Trms) -> Linearisation<4> {
    let hover = [plant.params.gravity_voltage(0.0), 0.0];
    linearise(plant, &[0.0; 4], &hover)
}

/// The TRAS linearised at rest (`x = 0`, `u = 0`): the DILQRC's `model = "linearised"`
/// (per plane, [`Rig::dilqr_plane_model`]) and the cross-coupled PID's stability model
/// ([`Rig::ccpid_model`]).
pub fn tras_rest_linearisation(plant: &Tras) -> Linearisation<6> {
    linearise(plant, &[0.0; 6], &[0.0; 2])
}

impl Rig {
    /// The cross-coupled PID's stability model of this TRAS rig ([`tras_rest_linearisation`]
    /// of `[plant]`, coupling terms included), with [`CcpidModel::MARGIN`]: what the
    /// firmware's build script generates and the host's guard uses
    /// (`twinrotor_runtime::params::ccpid::guarded_table`). An error for a TRMS rig.
    pub fn ccpid_model(&self) -> Result<CcpidModel, RigError> {
        let params = self.tras_params().ok_or_else(|| {
            RigError::new(format!(
                "rig \"{}\" is not a TRAS: no cross-coupled PID model",
                self.name
            ))
        })?;
        let lin = tras_rest_linearisation(&Tras::new(params));
        Ok(CcpidModel {
            a: lin.a,
            b: lin.b,
            margin: CcpidModel::MARGIN,
        })
    }

    /// The FF+LQR+PID's design model of this TRMS rig ([`trms_hover_linearisation`] of
    /// `[plant]`), with the board's stability margin [`LqrModel::MARGIN`]: what the firmware's
    /// build script generates and the host's guard of a parameter change uses
    /// (`twinrotor_runtime::params::lqr::guarded_table`). An error for a TRAS rig.
    pub fn lqr_model(&self) -> Result<LqrModel, RigError> {
        let params = self.trms_params().ok_or_else(|| {
            RigError::new(format!(
                "rig \"{}\" is not a TRMS: no FF+LQR+PID model",
                self.name
            ))
        })?;
        let lin = trms_hover_linearisation(&Trms::new(params));
        Ok(LqrModel {
            a: lin.a,
            b: lin.b,
            margin: LqrModel::MARGIN,
        })
    }

    fn missing(&self, table: &str) -> RigError {
        RigError::new(format!("rig \"{}\" has no [{table}] table", self.name))
    }

    /// `[stops]` as the plant models' stops (a validated rig's ranges are all proper).
    pub fn plant_stops(&self) -> Stops {
        Stops {
            range: self
                .stops
                .range
                .map(|r| r.and_then(|[lo, hi]| StopRange::new(lo, hi))),
        }
    }

    /// The TRMS model parameters (`None` for a TRAS rig). Thrust gains are nominal (1).
    pub fn trms_params(&self) -> Option<TrmsParams> {
        let Plant::Trms(p) = &self.plant else {
            return None;
        };
        Some(TrmsParams {
            j_p: p.j_p,
            j_y: p.j_y,
            b_p: p.b_p,
            b_y: p.b_y,
            k_pp: p.k_pp,
            k_py: p.k_py,
            k_yy: p.k_yy,
            k_yp: p.k_yp,
            l_cm: p.l_cm,
            m: p.m,
            g: p.g,
            point_mass_inertia: p.point_mass_inertia,
            voltage_limit: self.actuator.limits,
            encoders: self.encoders(),
            dead_band: self.actuator.dead_band,
            motor_lag: self.actuator.lag_s,
            thrust_gain: [1.0, 1.0],
            stops: self.plant_stops(),
        })
    }

    /// The TRAS model parameters (`None` for a TRMS rig). Thrust gains are nominal (1).
    pub fn tras_params(&self) -> Option<TrasParams> {
        let Plant::Tras(p) = &self.plant else {
            return None;
        };
        Some(TrasParams {
            l_t: p.l_t,
            l_m: p.l_m,
            k_h: p.k_h,
            k_v: p.k_v,
            j_h: p.j_h,
            j_v: p.j_v,
            i_h: p.i_h,
            i_v: p.i_v,
            a1: p.a1,
            a2: p.a2,
            f_h: p.f_h,
            h_h: p.h_h,
            f_v: p.f_v,
            h_v: p.h_v,
            gravity: [p.g_cos, p.g_sin],
            coupling: TrasCoupling {
                geometric: p.geometric,
                j_h_fixed: p.j_h_fixed,
                k_vh: p.k_vh,
                k_hv: p.k_hv,
                c_g: p.c_g,
            },
            encoders: self.encoders(),
            dead_band: self.actuator.dead_band,
            motor_lag: self.actuator.lag_s,
            thrust_gain: [1.0, 1.0],
            stops: self.plant_stops(),
        })
    }

    /// `[plausibility]` as the controllers and the control loop check it.
    pub fn plausibility(&self) -> Plausibility {
        let p = &self.plausibility;
        Plausibility {
            angle: range(&p.angle),
            rate: f32s(&p.rate),
            reference_angle: range(&p.reference_angle),
            reference_rate: f32s(&p.reference_rate),
            hold_s: p.hold_s as f32,
        }
    }

    /// `[encoder]` as the plant's encoders (the counts a rig's counters hold).
    pub fn encoders(&self) -> twinrotor_plant::Encoders {
        twinrotor_plant::Encoders {
            counts_per_rev: self.encoder.counts_per_rev,
            reversed: self.encoder.reversed,
            rest_angle: self.encoder.rest_angle,
        }
    }

    /// `[actuator] limits` as symmetric output limits.
    pub fn limits(&self) -> [Limits; 2] {
        symmetric(&self.actuator.limits)
    }

    /// The firmware's rig constants (what its build script generates, and the host's replay of
    /// the firmware data path uses).
    ///
    /// ```
    /// use twinrotor_rig::{PlantKind, Rig};
    ///
    /// let constants = Rig::paper(PlantKind::Trms).firmware_constants();
    /// assert_eq!((constants.period_us(), constants.period_s), (1_000, 0.001));
    /// assert_eq!(constants.counts_per_rev.map(|n| n.get()), [4096, 8192]);
    /// ```
    pub fn firmware_constants(&self) -> twinrotor_runtime::Rig {
        // A valid rig file has no zero counts; `MIN` only keeps the type honest.
        let counts = self
            .encoder
            .counts_per_rev
            .map(|n| NonZeroU32::new(n).unwrap_or(NonZeroU32::MIN));
        twinrotor_runtime::Rig {
            period_s: self.control.period_s as f32,
            counts_per_rev: counts,
            rate_time_constant_s: self.encoder.rate_time_constant_s as f32,
            plausibility: self.plausibility(),
            max_angle_step: f32s(&self.plausibility.max_angle_step),
            limits: f32s(&self.actuator.limits),
            encoder_reversed: self.encoder.reversed,
            rest_angle: f32s(&self.encoder.rest_angle),
            motor_reversed: self.actuator.reversed,
            pwm_hz: self.actuator.pwm_frequency_hz,
            check: self.check_pulses(),
        }
    }

    /// `[check]` as the firmware's pulse bounds ([`CheckPulses::NONE`] without the table).
    ///
    /// [`CheckPulses::NONE`]: twinrotor_runtime::rig::CheckPulses::NONE
    fn check_pulses(&self) -> twinrotor_runtime::rig::CheckPulses {
        match &self.check {
            Some(c) => twinrotor_runtime::rig::CheckPulses {
                command: f32s(&c.command),
                // A valid pulse is 2 periods to 2 s: well within u32.
                periods: (c.pulse_s / self.control.period_s).round() as u32,
            },
            None => twinrotor_runtime::rig::CheckPulses::NONE,
        }
    }

    /// `[fuzzy]` as the fuzzy controller's configuration (limits: `[actuator]`).
    pub fn fuzzy_config(&self) -> Result<FuzzyConfig, RigError> {
        let f = self.fuzzy.as_ref().ok_or_else(|| self.missing("fuzzy"))?;
        let axis = |i: usize| {
            let limit = self.actuator.limits[i] as f32;
            AxisConfig {
                sf_lambda: f.sf_lambda[i] as f32,
                sf_rate: f.sf_rate[i] as f32,
                sf_error: f.sf_error[i] as f32,
                sf_output: f.sf_output[i] as f32,
                alpha: f.alpha[i] as f32,
                limits: [-limit, limit],
            }
        };
        Ok(FuzzyConfig {
            axes: [axis(0), axis(1)],
            plausibility: self.plausibility(),
        })
    }

    /// `[lqr]` as the FF+LQR+PID configuration. The feed-forward gain is `k_ff m g l_cm / K_pp`
    /// from `[plant]`, computed in `f64` (as `TrmsParams::gravity_voltage(0)`).
    pub fn lqr_config(&self) -> Result<LqrPidConfig, RigError> {
        let l = self.lqr.as_ref().ok_or_else(|| self.missing("lqr"))?;
        let plant = self.trms_params().ok_or_else(|| self.missing("lqr"))?;
        Ok(LqrPidConfig {
            k: l.k.map(|row| f32s(&row)),
            ff_gain: (l.k_ff * plant.gravity_voltage(0.0)) as f32,
            limits: self.limits(),
            anti_windup: anti_windup(l.anti_windup, l.tracking_gain),
            integral_limits: symmetric(&l.integral_limits),
            plausibility: self.plausibility(),
        })
    }

    /// `[ccpid]` as the cross-coupled PID configuration.
    pub fn ccpid_config(&self) -> Result<CrossCoupledPidConfig, RigError> {
        let c = self.ccpid.as_ref().ok_or_else(|| self.missing("ccpid"))?;
        let gains =
            |kp: &[f64; 2], ki: &[f64; 2], kd: &[f64; 2], tf: &[f64; 2], i: usize| PidGains {
                kp: kp[i] as f32,
                ki: ki[i] as f32,
                kd: kd[i] as f32,
                tf: tf[i] as f32,
            };
        let own = |i| gains(&c.own_kp, &c.own_ki, &c.own_kd, &c.own_tf, i);
        let cross = |i| gains(&c.cross_kp, &c.cross_ki, &c.cross_kd, &c.cross_tf, i);
        Ok(CrossCoupledPidConfig {
            own: [own(0), own(1)],
            cross: [cross(0), cross(1)],
            limits: self.limits(),
            anti_windup: anti_windup(c.anti_windup, c.tracking_gain),
            integral_limits: symmetric(&c.integral_limits),
            plausibility: self.plausibility(),
        })
    }

    /// `[dilqr]` around designed plane gains `[horizontal, vertical]` (the design runs on the
    /// host: `twinrotor-design`, from [`Self::dilqr_plane_model`] and [`Self::dilqr_weights`]).
    pub fn dilqr_config(&self, planes: [PlaneGains; 2]) -> Result<DilqrConfig, RigError> {
        let d = self.dilqr.as_ref().ok_or_else(|| self.missing("dilqr"))?;
        Ok(DilqrConfig {
            planes,
            limits: self.limits(),
            anti_windup: anti_windup(d.anti_windup, d.tracking_gain),
            integral_limits: symmetric(&d.integral_limits),
            plausibility: self.plausibility(),
        })
    }

    /// The LQR weights of `plane` from `[dilqr.horizontal]` / `[dilqr.vertical]`.
    pub fn dilqr_weights(&self, plane: TrasPlane) -> Result<&DilqrPlane, RigError> {
        let d = self.dilqr.as_ref().ok_or_else(|| self.missing("dilqr"))?;
        Ok(match plane {
            TrasPlane::Horizontal => &d.horizontal,
            TrasPlane::Vertical => &d.vertical,
        })
    }

    /// The `(A, B)` a DILQRC plane is designed on (`[dilqr] model`): the printed Eq. 11/12,
    /// or the plane's block of `[plant]` linearised at rest.
    pub fn dilqr_plane_model(
        &self,
        plane: TrasPlane,
    ) -> Result<([[f64; 3]; 3], [f64; 3]), RigError> {
        let d = self.dilqr.as_ref().ok_or_else(|| self.missing("dilqr"))?;
        let params = self.tras_params().ok_or_else(|| self.missing("dilqr"))?;
        Ok(match d.model {
            DilqrModel::Printed => plane.printed(),
            DilqrModel::Linearised => plane.block(&tras_rest_linearisation(&Tras::new(params))),
        })
    }

    /// The controllers a rig of `kind` configures, as their table names.
    pub fn controller_tables(kind: PlantKind) -> [&'static str; 2] {
        crate::load::controller_tables(kind)
    }
}
