//! `twinrotor-sim design lqr`: offline LQR / integral LQR / observer design for both rigs.
//!
//! - **TRMS** (Taskin appendix): the rig's model linearised at `θ = ψ = 0` (the
//!   hover input `m g l / K_pp` on the pitch motor), which is (a.5). Plain 4-state LQR on
//!   `[θ, ψ, θ̇, ψ̇]`, or with `--integral` the 6-state design on `[θ, ψ, θ̇, ψ̇, ∫θ, ∫ψ]`
//!   ((a.7)–(a.10)); `--q`, `--r` are the diagonals of `Q`, `R` in that state order (default
//!   (a.13)).
//! - **TRAS** (Al-Haddad & Wahid): per plane, the 4-state integral design on `[x; x_a]`,
//!   `x_a' = r − y` (Eq. 18–20), `u = −K x + K_e x_a`, on the printed Eq. 11/12 (default) or on
//!   the plant crate's linearisation of the rig's model at 0 (`--model linearised`). Default
//!   weights: Table 2 read as `Q = diag(q, 0, 0, q)` (docs/tras.md §Deviations, 5).
//!   `--observer-scale S` adds
//!   the Luenberger gain `L` with `eig(A − L C) = S · eig(A − B K)` (Section 5); `--dt` adds
//!   the ZOH data `a_d`, `b_d` and (with an observer) the discrete prediction-observer gain
//!   `l_d` with poles `exp(sᵢ dt)`.
//!
//! The model and the default weights are the rig's (`--rig FILE`, default the paper's rig):
//! the TRMS model of its `[plant]`, the TRAS weights, observer speeds, model choice and period
//! of its `[dilqr]` table.
//!
//! Output: a readable text, `--json` (documented on [`LqrArgs::json`]), and with `--out-rig
//! FILE` the rig with the design written into its controller table (TRMS `--integral`: `[lqr]
//! k`; TRAS: the `[dilqr]` weights and model, from which the firmware's build script designs
//! the gains at the rig's period), the file the firmware build reads.

use crate::cli::CliError;
use std::path::PathBuf;

use clap::ValueEnum;
use serde_json::{Value, json};
use twinrotor_design::motor_lag::closed_loop_with_lag;
use twinrotor_design::observer::sampled_poles;
use twinrotor_design::{
    Complex, IntegralGains, Mat, augment_error_integral, augment_output_integral, column,
    discrete_observer_gain, eigenvalues, lqr, matrix, observer_gain, trms_integral_lqr, zoh,
};
use twinrotor_plant::TrasPlane;
use twinrotor_rig::Rig;
use twinrotor_rig::codegen::f32_in_file;
use twinrotor_rig::schema::DilqrModel;

use super::export::write_output;
use crate::rig::{RigArg, original_text};
use crate::scenario::PlantKind;

/// Arguments of `design`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// What to design.
    #[command(subcommand)]
    pub command: DesignCommand,
}

/// The design subcommands.
#[derive(clap::Subcommand, Debug)]
pub enum DesignCommand {
    /// LQR / integral LQR gains, closed-loop poles, and (TRAS) observer and discrete data.
    Lqr(LqrArgs),
}

/// A TRAS plane on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PlaneArg {
    /// Azimuth (Eq. 11).
    Horizontal,
    /// Pitch (Eq. 12).
    Vertical,
    /// Both planes with the rig's settings: the full DILQRC.
    Both,
}

/// Arguments of `design lqr`.
#[derive(clap::Args, Debug)]
pub struct LqrArgs {
    /// Plant (default: tras when a TRAS-only option such as --plane is given, else trms).
    #[arg(long, value_enum)]
    pub plant: Option<PlantKind>,
    /// TRMS: add the integral states ∫θ, ∫ψ (6-state design, Taskin (a.7)). The TRAS design
    /// always has its integral state.
    #[arg(long)]
    pub integral: bool,
    /// Diagonal of Q, comma-separated, in state order with the integral states last.
    /// TRMS: 4 entries [θ, ψ, θ̇, ψ̇] (+2 [∫θ, ∫ψ] with --integral), default Taskin (a.13)
    /// 200,150,100,200(,50,50). TRAS: 4 entries [angle, momentum, rotor, integral], default
    /// the rig's [dilqr.horizontal] / [dilqr.vertical] q_diag (the paper's rig: Table 2 read as
    /// diag(q, 0, 0, q)).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub q: Option<Vec<f64>>,
    /// Diagonal of R, comma-separated (each > 0). TRMS: 2 entries [u_p, u_y], default 1,1.
    /// TRAS: 1 entry, default the rig's r (the paper's rig: Table 2, 0.94 and 0.16).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub r: Option<Vec<f64>>,
    /// TRAS plane. `both` designs the full DILQRC with the rig's [dilqr] settings (weights,
    /// observer scales; --dt default the rig's period) and takes no --q, --r, --observer-scale.
    #[arg(long, value_enum)]
    pub plane: Option<PlaneArg>,
    /// TRAS: the linear model designed on (default: the rig's [dilqr] model; the paper's rig:
    /// printed).
    #[arg(long, value_enum)]
    pub model: Option<DilqrModel>,
    /// TRAS: observer poles at this multiple of eig(A − B K) (the paper: 5 horizontal, 0.25
    /// vertical). Adds "L" and "observer_poles" to the output.
    #[arg(long, allow_negative_numbers = true)]
    pub observer_scale: Option<f64>,
    /// TRAS: control period, s, for the ZOH data (a_d, b_d) and, with an observer, the
    /// discrete observer gain l_d.
    #[arg(long, allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Print one JSON object. TRMS: {"plant", "integral", "q", "r", "K": [[…], […]],
    /// "poles": [[re, im], …]} (poles of the closed loop, augmented with --integral). TRAS,
    /// one plane: {"plant", "plane", "model", "A", "B", "q", "r", "K" (3), "Ke",
    /// "poles" (4, augmented closed loop), "controller_poles" (eig(A − B K))} plus
    /// "observer_scale", "L", "observer_poles" with --observer-scale and "dt", "a_d", "b_d"
    /// (+ "l_d", "observer_poles_discrete" with an observer) with --dt. --plane both:
    /// {"plant", "plane": "both", "horizontal": {…}, "vertical": {…}}.
    #[arg(long)]
    pub json: bool,
    /// Also write the rig (--rig, default the paper's) with this design in its controller
    /// table to FILE, comments kept: TRMS (needs --integral) `[lqr] k`; TRAS the weights
    /// (q_diag, r), observer scale and model of the designed planes in `[dilqr]`. The firmware
    /// build reads it (TWINROTOR_RIG=FILE) and designs the DILQRC gains at the rig's period.
    #[arg(long, value_name = "FILE")]
    pub out_rig: Option<PathBuf>,
    /// The rig (`--rig FILE`): its model, default weights and period.
    #[command(flatten)]
    pub rig: RigArg,
}

impl LqrArgs {
    /// `--plant`, or the TRAS when an option only the TRAS design takes is given, else the
    /// TRMS. An explicit `--plant trms` with such an option stays an error.
    pub fn plant(&self) -> PlantKind {
        let tras_only = self.plane.is_some()
            || self.model.is_some()
            || self.observer_scale.is_some()
            || self.dt.is_some();
        self.plant.unwrap_or(if tras_only {
            PlantKind::Tras
        } else {
            PlantKind::Trms
        })
    }
}

/// The plant of a design: `--plant`, else the rig file's, else [`LqrArgs::plant`]'s guess.
fn resolve_plant(a: &LqrArgs) -> Result<PlantKind, CliError> {
    match (a.plant, a.rig.kind()?) {
        (Some(p), _) | (None, Some(p)) => Ok(p),
        (None, None) => Ok(a.plant()),
    }
}

/// Write `rig` over the start rig's text to `--out-rig`.
fn write_rig(args: &LqrArgs, plant: PlantKind, rig: &Rig, out: &PathBuf) -> Result<(), CliError> {
    let original = original_text(plant, args.rig.rig.as_deref())?;
    let text = format!(
        "# Designed by `{}`.\n{}",
        super::export::invocation(),
        rig.update_toml(&original)?
    );
    write_output(&text, Some(out))
}

/// Run the subcommand.
pub fn execute(args: &Args) -> Result<(), CliError> {
    match &args.command {
        DesignCommand::Lqr(a) => {
            let plant = resolve_plant(a)?;
            let rig = a.rig.load(plant)?;
            match plant {
                PlantKind::Trms => trms(a, &rig),
                PlantKind::Tras => tras(a, &rig),
            }
        }
    }
}

/// Check a weight vector against its expected length and sign; `default` if not given.
fn weights(
    given: Option<&Vec<f64>>,
    default: &[f64],
    flag: &str,
    states: &str,
    strictly_positive: bool,
) -> Result<Vec<f64>, CliError> {
    let Some(v) = given else {
        return Ok(default.to_vec());
    };
    if v.len() != default.len() {
        return Err(CliError::from(format!(
            "{flag} needs {} entries ({states}), got {}",
            default.len(),
            v.len()
        )));
    }
    let ok = |x: &f64| x.is_finite() && (*x > 0.0 || (!strictly_positive && *x == 0.0));
    if let Some(bad) = v.iter().find(|x| !ok(x)) {
        let rule = if strictly_positive { "> 0" } else { ">= 0" };
        return Err(CliError::from(format!(
            "{flag} entries must be finite and {rule}, got {bad}"
        )));
    }
    Ok(v.clone())
}

fn positive(v: f64, flag: &str) -> Result<f64, CliError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(CliError::from(format!(
            "{flag} must be a positive number, got {v}"
        )))
    }
}

fn diagonal(d: &[f64]) -> Mat {
    Mat::from_fn(d.len(), d.len(), |i, j| if i == j { d[i] } else { 0.0 })
}

fn pole_json(poles: &[Complex<f64>]) -> Value {
    json!(poles.iter().map(|p| [p.re, p.im]).collect::<Vec<_>>())
}

fn rows_json(m: &Mat) -> Value {
    json!(
        m.row_iter()
            .map(|r| r.iter().copied().collect::<Vec<_>>())
            .collect::<Vec<_>>()
    )
}

fn poles_text(poles: &[Complex<f64>]) -> String {
    poles
        .iter()
        .filter(|p| p.im <= 0.0)
        .map(|p| {
            if p.im == 0.0 {
                format!("  {}\n", num(p.re))
            } else {
                format!("  {} ± {}i\n", num(p.re), num(-p.im))
            }
        })
        .collect()
}

/// A number for the text output: 6 decimals, or scientific where that would hide digits.
fn num(x: f64) -> String {
    if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e6) {
        format!("{x:.6e}")
    } else {
        format!("{x:.6}")
    }
}

fn row_text(v: &[f64]) -> String {
    v.iter().map(|x| format!("{:>15}", num(*x))).collect()
}

fn list(v: &[f64]) -> String {
    v.iter().map(f64::to_string).collect::<Vec<_>>().join(", ")
}

/// The default LQR weights on `rig`: its `[lqr] q_diag`, `r_diag`, else the Taskin rig's ((a.13)).
fn lqr_weights(rig: &Rig) -> Result<([f64; 6], [f64; 2]), CliError> {
    let of = |rig: &Rig| rig.lqr.as_ref().and_then(|l| l.q_diag.zip(l.r_diag));
    Ok(of(rig)
        .or_else(|| of(&twinrotor_rig::papers::taskin()))
        .ok_or("no [lqr] q_diag and r_diag in the rig or the Taskin rig: give --q and --r")?)
}

fn trms(args: &LqrArgs, rig: &Rig) -> Result<(), CliError> {
    if args.plane.is_some()
        || args.model.is_some()
        || args.observer_scale.is_some()
        || args.dt.is_some()
    {
        return Err("--plane, --model, --observer-scale and --dt apply to the tras only".into());
    }
    let plant = crate::rig::trms(rig)?;
    if args.out_rig.is_some() && !args.integral {
        return Err("--out-rig writes the FF+LQR+PID gain: add --integral".into());
    }
    let (q_rig, r_rig) = lqr_weights(rig)?;
    let (states, q_default): (&str, &[f64]) = if args.integral {
        ("θ, ψ, θ̇, ψ̇, ∫θ, ∫ψ", &q_rig)
    } else {
        ("θ, ψ, θ̇, ψ̇", &q_rig[..4])
    };
    let q = weights(args.q.as_ref(), q_default, "--q", states, false)?;
    let r = weights(args.r.as_ref(), &r_rig, "--r", "u_p, u_y", true)?;
    let failed = |e: twinrotor_design::DesignError| format!("LQR design failed: {e}");
    // The design model (also the board's stability check's, `Rig::lqr_model`).
    let lin = twinrotor_rig::trms_hover_linearisation(&plant);
    let (k, poles): (Mat, Vec<Complex<f64>>) = if args.integral {
        let q6: [f64; 6] = core::array::from_fn(|i| q[i]);
        let d = trms_integral_lqr(&plant, q6, [r[0], r[1]]).map_err(failed)?;
        (matrix(&d.k), d.closed_loop_poles)
    } else {
        let d = lqr(
            &matrix(&lin.a),
            &matrix(&lin.b),
            &diagonal(&q),
            &diagonal(&r),
        )
        .map_err(failed)?;
        (d.k, d.closed_loop_poles)
    };
    let lag = plant.params.motor_lag;
    let lagged = if lag == [0.0; 2] {
        None
    } else {
        // The loop the gain closes (with the integral states, (a.7)), behind the lags.
        let (a_loop, b_loop) = if args.integral {
            let c = matrix(&[[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]);
            augment_output_integral(&matrix(&lin.a), &matrix(&lin.b), &c).map_err(failed)?
        } else {
            (matrix(&lin.a), matrix(&lin.b))
        };
        Some(closed_loop_with_lag(&a_loop, &b_loop, &k, lag).map_err(failed)?)
    };
    if args.json {
        let mut v = json!({
            "plant": "trms",
            "integral": args.integral,
            "q": q,
            "r": r,
            "K": rows_json(&k),
            "poles": pole_json(&poles),
        });
        // Only on a rig with a lag: a lag-free rig's output is what it was.
        if let Some(lagged) = &lagged {
            v["motor_lag_s"] = json!(lag);
            v["poles_with_motor_lag"] = pole_json(lagged);
        }
        crate::outln!("{v}");
    } else {
        let mut s = format!(
            "TRMS {}LQR on rig \"{}\" linearised at 0\nQ = diag({}), R = diag({})\n",
            if args.integral { "integral " } else { "" },
            rig.name,
            list(&q),
            list(&r)
        );
        s += &format!("K (u = −K x; rows u_p, u_y; columns {states}):\n");
        for row in k.row_iter() {
            s += &format!("{}\n", row_text(&row.iter().copied().collect::<Vec<_>>()));
        }
        s += "closed-loop poles:\n";
        s += &poles_text(&poles);
        if let Some(lagged) = &lagged {
            s += &format!(
                "closed-loop poles with the rig's motor lags ([actuator] lag_s = [{}] s; the \
                 design does not see them):\n",
                list(&lag)
            );
            s += &poles_text(lagged);
        }
        crate::out!("{s}");
    }
    if let Some(worst) = lagged
        .iter()
        .flatten()
        .map(|p| p.re)
        .max_by(f64::total_cmp)
        .filter(|re| *re >= 0.0)
    {
        eprintln!(
            "warning: with the rig's motor lags this gain's loop is unstable (a pole at Re {}): \
             lower Q or raise R, and check it with `run --sensor encoder`",
            num(worst)
        );
    }
    if let Some(out) = &args.out_rig {
        let mut designed = rig.clone();
        let lqr = designed
            .lqr
            .as_mut()
            .ok_or_else(|| format!("rig \"{}\" has no [lqr] table", rig.name))?;
        lqr.k = [0, 1].map(|i| core::array::from_fn(|j| f32_in_file(k[(i, j)] as f32)));
        // The weights `k` came from, so that the file never states others.
        lqr.q_diag = Some(core::array::from_fn(|i| q[i]));
        lqr.r_diag = Some([r[0], r[1]]);
        write_rig(args, PlantKind::Trms, &designed, out)?;
    }
    Ok(())
}

/// One TRAS plane's design, as far as the options ask.
#[derive(Clone, Debug)]
struct PlaneDesign {
    plane: TrasPlane,
    model: DilqrModel,
    a: [[f64; 3]; 3],
    b: [f64; 3],
    q: [f64; 4],
    r: f64,
    k: [f64; 3],
    k_e: f64,
    poles: Vec<Complex<f64>>,
    controller_poles: Vec<Complex<f64>>,
    /// The rig's lag of this plane's motor, s, and the augmented closed loop's poles with it
    /// (state feedback; `None` without a lag).
    with_lag: Option<(f64, Vec<Complex<f64>>)>,
    observer: Option<Observer>,
    discrete: Option<Discrete>,
}

#[derive(Clone, Debug)]
struct Observer {
    scale: f64,
    l: [f64; 3],
    poles: Vec<Complex<f64>>,
}

#[derive(Clone, Debug)]
struct Discrete {
    dt: f64,
    a_d: [[f64; 3]; 3],
    b_d: [f64; 3],
    /// With an observer: `l_d` and its poles `exp(sᵢ dt)`.
    observer: Option<([f64; 3], Vec<Complex<f64>>)>,
}

fn plane_name(p: TrasPlane) -> &'static str {
    match p {
        TrasPlane::Horizontal => "horizontal",
        TrasPlane::Vertical => "vertical",
    }
}

fn vector3(m: &Mat) -> [f64; 3] {
    core::array::from_fn(|i| m[i])
}

fn matrix3(m: &Mat) -> [[f64; 3]; 3] {
    core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
}

/// The DILQRC design of one plane (the same steps as `twinrotor_design::dilqr_plane`, each
/// only when asked for).
fn design_plane(
    rig: &Rig,
    plane: TrasPlane,
    model: DilqrModel,
    q: [f64; 4],
    r: f64,
    observer_scale: Option<f64>,
    dt: Option<f64>,
) -> Result<PlaneDesign, CliError> {
    let (a, b) = match model {
        DilqrModel::Printed => plane.printed(),
        DilqrModel::Linearised => plane.block(&twinrotor_rig::tras_rest_linearisation(
            &crate::rig::tras(rig, false)?,
        )),
    };
    let failed = |e: twinrotor_design::DesignError| {
        format!("design failed for the {} plane: {e}", plane_name(plane))
    };
    let (am, bm) = (matrix(&a), column(&b));
    let c = matrix(&[[1.0, 0.0, 0.0]]);
    let (a_aug, b_aug) = augment_error_integral(&am, &bm, &c).map_err(failed)?;
    let design = lqr(&a_aug, &b_aug, &diagonal(&q), &matrix(&[[r]])).map_err(failed)?;
    let gains = IntegralGains::from_error_integral(&design.k, 3).map_err(failed)?;
    let controller_poles = eigenvalues(&(&am - &bm * &gains.k)).map_err(failed)?;
    // The plane's motor behind its lag: one input, so the second column and row are empty.
    let lag = rig.actuator.lag_s[plane_input(plane)];
    let with_lag = if lag > 0.0 {
        let n = a_aug.nrows();
        let b2 = Mat::from_fn(n, 2, |i, j| if j == 0 { b_aug[(i, 0)] } else { 0.0 });
        let k2 = Mat::from_fn(2, n, |i, j| if i == 0 { design.k[(0, j)] } else { 0.0 });
        let poles = closed_loop_with_lag(&a_aug, &b2, &k2, [lag, 0.0]).map_err(failed)?;
        Some((lag, poles))
    } else {
        None
    };
    let observer = observer_scale
        .map(|scale| -> Result<Observer, CliError> {
            positive(scale, "--observer-scale")?;
            let poles: Vec<Complex<f64>> = controller_poles.iter().map(|p| p * scale).collect();
            let l = observer_gain(&am, &c, &poles).map_err(failed)?;
            Ok(Observer {
                scale,
                l: vector3(&l),
                poles,
            })
        })
        .transpose()?;
    let discrete = dt
        .map(|dt| -> Result<Discrete, CliError> {
            positive(dt, "--dt")?;
            let (a_d, b_d) = zoh(&am, &bm, dt).map_err(failed)?;
            let observer = match &observer {
                Some(o) => Some((
                    vector3(&discrete_observer_gain(&a_d, &c, &o.poles, dt).map_err(failed)?),
                    sampled_poles(&o.poles, dt),
                )),
                None => None,
            };
            Ok(Discrete {
                dt,
                a_d: matrix3(&a_d),
                b_d: vector3(&b_d),
                observer,
            })
        })
        .transpose()?;
    Ok(PlaneDesign {
        plane,
        model,
        a,
        b,
        q,
        r,
        k: vector3(&gains.k),
        k_e: gains.k_e[(0, 0)],
        poles: design.closed_loop_poles,
        controller_poles,
        with_lag,
        observer,
        discrete,
    })
}

/// The input (motor) of `plane`: the tail rotor drives the horizontal plane, the main rotor the
/// vertical.
fn plane_input(plane: TrasPlane) -> usize {
    match plane {
        TrasPlane::Horizontal => 0,
        TrasPlane::Vertical => 1,
    }
}

impl PlaneDesign {
    fn to_json(&self) -> Value {
        let mut v = json!({
            "plane": plane_name(self.plane),
            "model": self.model.name(),
            "A": self.a,
            "B": self.b,
            "q": self.q,
            "r": self.r,
            "K": self.k,
            "Ke": self.k_e,
            "poles": pole_json(&self.poles),
            "controller_poles": pole_json(&self.controller_poles),
        });
        if let Some((lag, poles)) = &self.with_lag {
            v["motor_lag_s"] = json!(lag);
            v["poles_with_motor_lag"] = pole_json(poles);
        }
        if let Some(o) = &self.observer {
            v["observer_scale"] = json!(o.scale);
            v["L"] = json!(o.l);
            v["observer_poles"] = pole_json(&o.poles);
        }
        if let Some(d) = &self.discrete {
            v["dt"] = json!(d.dt);
            v["a_d"] = json!(d.a_d);
            v["b_d"] = json!(d.b_d);
            if let Some((l_d, poles)) = &d.observer {
                v["l_d"] = json!(l_d);
                v["observer_poles_discrete"] = pole_json(poles);
            }
        }
        v
    }

    fn text(&self) -> String {
        let eq = match self.plane {
            TrasPlane::Horizontal => "Eq. 11",
            TrasPlane::Vertical => "Eq. 12",
        };
        let model = match self.model {
            DilqrModel::Printed => format!("printed {eq}"),
            DilqrModel::Linearised => "Table 1 model linearised at 0".into(),
        };
        let mut s = format!(
            "TRAS {} plane, integral LQR on the {model}\nQ = diag({}), R = {}\n",
            plane_name(self.plane),
            list(&self.q),
            self.r
        );
        s += &format!(
            "A =\n{}\n{}\n{}\n",
            row_text(&self.a[0]),
            row_text(&self.a[1]),
            row_text(&self.a[2])
        );
        s += &format!("B ={}\n", row_text(&self.b));
        s += &format!(
            "K ={}\nKe = {}   (u = −K x + Ke ∫(r − y))\n",
            row_text(&self.k),
            num(self.k_e)
        );
        s += "closed-loop poles (augmented):\n";
        s += &poles_text(&self.poles);
        s += "controller poles eig(A − B K):\n";
        s += &poles_text(&self.controller_poles);
        if let Some((lag, poles)) = &self.with_lag {
            s += &format!(
                "closed-loop poles (augmented, state feedback) with the rig's motor lag of {} s \
                 ([actuator] lag_s; the design does not see it):\n",
                num(*lag)
            );
            s += &poles_text(poles);
        }
        if let Some(o) = &self.observer {
            s += &format!(
                "observer at {} × the controller poles\nL ={}\n",
                o.scale,
                row_text(&o.l)
            );
            s += "observer poles eig(A − L C):\n";
            s += &poles_text(&o.poles);
        }
        if let Some(d) = &self.discrete {
            s += &format!("ZOH at dt = {} s\na_d =\n", d.dt);
            for row in &d.a_d {
                s += &format!("{}\n", row_text(row));
            }
            s += &format!("b_d ={}\n", row_text(&d.b_d));
            if let Some((l_d, poles)) = &d.observer {
                s += &format!("l_d ={}\ndiscrete observer poles:\n", row_text(l_d));
                s += &poles_text(poles);
            }
        }
        s
    }
}

/// Why a TRAS design without `--plane` stops: when the TRAS was only guessed from its options
/// (no `--plant`, no rig file), the options are the mistake, not the missing plane.
fn missing_plane(args: &LqrArgs) -> String {
    let given: Vec<&str> = [
        ("--model", args.model.is_some()),
        ("--observer-scale", args.observer_scale.is_some()),
        ("--dt", args.dt.is_some()),
    ]
    .into_iter()
    .filter_map(|(flag, given)| given.then_some(flag))
    .collect();
    if args.plant.is_some() || args.rig.rig.is_some() || given.is_empty() {
        return "the tras design needs --plane horizontal, vertical or both".into();
    }
    format!(
        "{} {} to the tras design only, which needs --plane horizontal, vertical or both; the \
         trms design (the default plant) takes no {}",
        given.join(", "),
        if given.len() == 1 { "applies" } else { "apply" },
        given.join(", ")
    )
}

fn tras(args: &LqrArgs, rig: &Rig) -> Result<(), CliError> {
    let Some(plane) = args.plane else {
        return Err(missing_plane(args).into());
    };
    let dilqr = rig
        .dilqr
        .as_ref()
        .ok_or_else(|| format!("rig \"{}\" has no [dilqr] table", rig.name))?;
    let model = args.model.unwrap_or(dilqr.model);
    let planes = match plane {
        PlaneArg::Horizontal => vec![TrasPlane::Horizontal],
        PlaneArg::Vertical => vec![TrasPlane::Vertical],
        PlaneArg::Both => {
            if args.q.is_some() || args.r.is_some() || args.observer_scale.is_some() {
                return Err("--plane both uses the rig's weights and observers: give --q, --r, --observer-scale with one plane".into());
            }
            vec![TrasPlane::Horizontal, TrasPlane::Vertical]
        }
    };
    let full = plane == PlaneArg::Both;
    let mut designs = Vec::new();
    for p in planes {
        let t = rig.dilqr_weights(p)?;
        let q = weights(
            args.q.as_ref(),
            &t.q_diag,
            "--q",
            "angle, momentum, rotor, integral",
            false,
        )?;
        let r = weights(args.r.as_ref(), &[t.r], "--r", "u", true)?;
        let observer = args.observer_scale.or(full.then_some(t.observer_scale));
        let dt = args.dt.or(full.then_some(rig.control.period_s));
        let q4 = [q[0], q[1], q[2], q[3]];
        designs.push(design_plane(rig, p, model, q4, r[0], observer, dt)?);
    }
    if args.json {
        let v = match designs.as_slice() {
            [one] => {
                let mut v = one.to_json();
                v["plant"] = json!("tras");
                v
            }
            [h, v] => json!({
                "plant": "tras",
                "plane": "both",
                "horizontal": h.to_json(),
                "vertical": v.to_json(),
            }),
            _ => unreachable!("one or two planes"),
        };
        crate::outln!("{v}");
    } else {
        let texts: Vec<String> = designs.iter().map(PlaneDesign::text).collect();
        crate::out!("{}", texts.join("\n"));
    }
    if let Some(out) = &args.out_rig {
        let mut designed = rig.clone();
        if let Some(d) = designed.dilqr.as_mut() {
            d.model = model;
            for design in &designs {
                let w = match design.plane {
                    TrasPlane::Horizontal => &mut d.horizontal,
                    TrasPlane::Vertical => &mut d.vertical,
                };
                w.q_diag = design.q;
                w.r = design.r;
                if let Some(o) = &design.observer {
                    w.observer_scale = o.scale;
                }
            }
        }
        let checked = Rig::from_toml(&designed.to_toml())?;
        write_rig(args, PlantKind::Tras, &checked, out)?;
    }
    Ok(())
}
