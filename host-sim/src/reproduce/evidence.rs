//! The facts the reasons in [`super::reasons`] quote, computed by the reproduction itself: the
//! alternative designs and runs a reason compares with (Taskin's unrounded (a.13) gain, the
//! DILQRC's linear closed loop, a longer square-wave run) and the quantities read off our own
//! runs (steady inputs, where the TV accumulates, time at the input limits). Nothing here is
//! typed in; a reason renders its numbers from these values.

use twinrotor_core::lqr::{LqrPid, LqrPidConfig};
use twinrotor_design::{
    DilqrPlaneDesign, augment_output_integral, dilqr_printed, eigenvalues, matrix, taskin_lqr,
};
use twinrotor_plant::{TrasPlane, linearise};

use super::error::ReproduceError;
use super::paper::{self, Case, Paper, Quantity, Table};
use super::runs::Runs;
use crate::controllers::ControllerKind;
use crate::metrics::{AxisSeries, Window, axis_metrics};
use crate::report::axis_metrics_of;
use crate::run::{RunOptions, run};
use crate::scenario;
use crate::scenario::PlantDefaults as _;
use crate::sim::simulate;
use crate::tick::{SimConfig, Trajectory};

/// Everything the reasons quote.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Evidence {
    /// Taskin facts (when Taskin is reproduced).
    pub taskin: Option<TaskinEvidence>,
    /// TRAS facts (when the TRAS is reproduced).
    pub tras: Option<TrasEvidence>,
}

/// Taskin facts: the FF+LQR+PID with the unrounded (a.13) gain instead of (a.14)'s 3 digits.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskinEvidence {
    /// Table 4's steady-state error (%) with the unrounded gain, `[case 1, 2, 3][pitch, yaw]`.
    pub unrounded_sse: [[Option<f64>; 2]; 3],
    /// Real part of the slowest closed-loop pole of the linearised TRMS with the unrounded
    /// gain, 1/s.
    pub slowest_pole_unrounded: f64,
    /// The same with (a.14)'s printed gain, 1/s.
    pub slowest_pole_printed: f64,
    /// The fuzzy controller's command in case 1 around [`CHATTER_AT`], per axis.
    pub chatter: [Chatter; 2],
}

/// How the fuzzy controller's command chatters on a held reference (the paper's design: the
/// rule table switches between neighbouring output sets every control period).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chatter {
    /// Smallest command within [`CHATTER_WINDOW`] s around [`CHATTER_AT`], V.
    pub min: f64,
    /// Largest command there, V.
    pub max: f64,
    /// Share of consecutive periods there whose change reverses the previous one's sign, %.
    pub reversals_pct: f64,
    /// Table 4's window (first 20 s): `Σ|Δu|`, V.
    pub tv_first_20s: f64,
    /// Peak-to-peak of the angle within the window, rad (the plant filters the chatter).
    pub angle_ripple: f64,
}

/// Where the chatter is measured: on the +1 rad step of case 1, long settled, s.
pub const CHATTER_AT: f64 = 15.0;

/// The width of the window around [`CHATTER_AT`], s.
pub const CHATTER_WINDOW: f64 = 0.1;

/// The linear closed loop of one DILQRC plane (design model, state feedback, no observer, no
/// saturation) after a unit step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearStep {
    /// 10–90 % rise time, s.
    pub rise_time: f64,
    /// 5 % settling time, s.
    pub settling_time: f64,
    /// Overshoot, % of the step.
    pub overshoot_pct: f64,
    /// Real part of the slowest closed-loop pole, 1/s.
    pub slowest_pole: f64,
}

/// TRAS facts.
#[derive(Clone, Debug, PartialEq)]
pub struct TrasEvidence {
    /// The DILQRC's linear design per plane, `[horizontal, vertical]`.
    pub linear: [LinearStep; 2],
    /// Our plant's vertical-plane linearisation at rest: `(A21, A33)` (Eq. 12 prints them too).
    pub plant_vertical: (f64, f64),
    /// The printed Eq. 12's `(A21, A33)`.
    pub printed_vertical: (f64, f64),
    /// DILQRC step run: the input at the end of the run per plane (normalised).
    pub hold: [f64; 2],
    /// DILQRC disturbance run: the vertical input just before 25 s and at the end.
    pub hold_vertical_disturbed: (f64, f64),
    /// Share of the DILQRC's TV within [`TV_WINDOW`] s after a reference jump of either plane,
    /// `[step, square][plane]`, as a fraction.
    pub tv_near_jumps: [[f64; 2]; 2],
    /// DILQRC disturbance run: time with the input at a limit after the disturbance, s, per plane.
    pub time_at_limits: [f64; 2],
    /// DILQRC square waves run for [`LONG_SQUARE`] s: the times at which our IAE and IAC reach
    /// 95 % and 105 % of the paper's Table 5 values, `[plane][iae, iac]` (`None`: not within
    /// the run).
    pub square_reach: [[Band; 2]; 2],
}

/// When a cumulative quantity enters and leaves the ±5 % band around a target, s (`None`: not
/// within the run).
pub type Band = (Option<f64>, Option<f64>);

/// The window after a reference jump over which [`TrasEvidence::tv_near_jumps`] counts, s.
pub const TV_WINDOW: f64 = 2.0;

/// Length of the long square-wave run behind [`TrasEvidence::square_reach`], s.
pub const LONG_SQUARE: f64 = 240.0;

/// When the TRAS output disturbance starts, s (scenario `tras-disturbance`).
pub const TRAS_DISTURBANCE_AT: f64 = 25.0;

impl Evidence {
    /// Compute what `papers` need from the finished `runs`.
    pub fn compute(papers: &[Paper], runs: &Runs) -> Result<Self, ReproduceError> {
        Ok(Self {
            taskin: if papers.contains(&Paper::Taskin) {
                Some(taskin(runs)?)
            } else {
                None
            },
            tras: if papers.contains(&Paper::Tras) {
                Some(tras(runs)?)
            } else {
                None
            },
        })
    }
}

fn taskin(runs: &Runs) -> Result<TaskinEvidence, ReproduceError> {
    let design = taskin_lqr().map_err(ReproduceError::Design)?;
    let k32 = design.k.map(|row| row.map(|v| v as f32));
    let config = LqrPidConfig {
        k: k32,
        ..twinrotor_rig::papers::taskin_lqr()
    };
    let mut unrounded_sse = [[None; 2]; 3];
    for (slot, case) in unrounded_sse
        .iter_mut()
        .zip([Case::Case1, Case::Case2, Case::Case3])
    {
        let scenario = scenario::find(case.scenario())?;
        let mut sim = SimConfig::for_scenario(&scenario);
        // Table 4's window is the first 20 s.
        sim.duration = 20.0;
        let mut controller =
            LqrPid::new(sim.dt as f32, config).map_err(ReproduceError::LqrConfig)?;
        let traj = simulate(
            &twinrotor_rig::papers::taskin_trms(),
            [0.0; 4],
            &mut controller,
            &scenario,
            &sim,
        )?;
        let m = axis_metrics_of(&traj, &scenario);
        *slot = [m[0].steady_state_error_pct, m[1].steady_state_error_pct];
    }
    Ok(TaskinEvidence {
        unrounded_sse,
        slowest_pole_unrounded: slowest(design.closed_loop_poles.iter().map(|p| p.re)),
        slowest_pole_printed: printed_gain_slowest_pole()?,
        chatter: {
            let run = runs
                .get(ControllerKind::Fuzzy, Case::Case1)
                .ok_or_else(|| ReproduceError::Missing("the fuzzy case 1 run is missing".into()))?;
            [0, 1].map(|axis| chatter(run, axis))
        },
    })
}

fn chatter(run: &super::runs::RunResult, axis: usize) -> Chatter {
    let traj = &run.trajectory;
    let (lo, hi) = (
        CHATTER_AT - CHATTER_WINDOW / 2.0,
        CHATTER_AT + CHATTER_WINDOW / 2.0,
    );
    let inside = |series: &[f64]| -> Vec<f64> {
        traj.t
            .iter()
            .zip(series)
            .filter(|(t, _)| (lo..=hi).contains(*t))
            .map(|(_, &v)| v)
            .collect()
    };
    let u = inside(&traj.command[axis]);
    let y = inside(&traj.angle[axis]);
    let range = |v: &[f64]| {
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            })
    };
    let du: Vec<f64> = u.windows(2).map(|w| w[1] - w[0]).collect();
    let reversals = du.windows(2).filter(|w| w[0] * w[1] < 0.0).count();
    let (min, max) = range(&u);
    let (y_min, y_max) = range(&y);
    Chatter {
        min,
        max,
        angle_ripple: y_max - y_min,
        reversals_pct: 100.0 * reversals as f64 / du.len().saturating_sub(1).max(1) as f64,
        tv_first_20s: run.report.axes.get(axis).map_or(f64::NAN, |m| m.tv),
    }
}

/// The slowest (largest real part) of some pole real parts.
fn slowest(re: impl Iterator<Item = f64>) -> f64 {
    re.fold(f64::NEG_INFINITY, f64::max)
}

/// The slowest closed-loop pole of the linearised TRMS with (a.14)'s printed gain.
fn printed_gain_slowest_pole() -> Result<f64, ReproduceError> {
    let trms = twinrotor_rig::papers::taskin_trms();
    let hover = [trms.params.gravity_voltage(0.0), 0.0];
    let lin = linearise(&trms, &[0.0; 4], &hover);
    let c = matrix(&[[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]);
    let (a, b) = augment_output_integral(&matrix(&lin.a), &matrix(&lin.b), &c)
        .map_err(ReproduceError::Design)?;
    let k = matrix(&twinrotor_rig::papers::taskin_lqr_gain());
    let poles = eigenvalues(&(&a - &b * &k)).map_err(ReproduceError::Design)?;
    Ok(slowest(poles.iter().map(|p| p.re)))
}

fn tras(runs: &Runs) -> Result<TrasEvidence, ReproduceError> {
    let linear = [
        linear_step(TrasPlane::Horizontal)?,
        linear_step(TrasPlane::Vertical)?,
    ];
    let lin = linearise(&twinrotor_rig::papers::inteco_tras(), &[0.0; 6], &[0.0; 2]);
    let (a, _) = TrasPlane::Vertical.block(&lin);
    let (pa, _) = TrasPlane::Vertical.printed();
    let dilqr = |case| {
        runs.get(ControllerKind::Dilqr, case)
            .map(|r| &r.trajectory)
            .ok_or_else(|| {
                ReproduceError::Missing(format!("the DILQRC {} run is missing", case.id()))
            })
    };
    let step = dilqr(Case::Step)?;
    let square = dilqr(Case::Square)?;
    let disturbed = dilqr(Case::Disturbance)?;
    let last = |traj: &Trajectory, axis: usize| traj.command[axis].last().copied().unwrap_or(0.0);
    let before = disturbed
        .t
        .iter()
        .rposition(|&t| t < TRAS_DISTURBANCE_AT)
        .and_then(|k| disturbed.command[1].get(k).copied())
        .unwrap_or(f64::NAN);
    Ok(TrasEvidence {
        linear,
        plant_vertical: (a[1][0], a[2][2]),
        printed_vertical: (pa[1][0], pa[2][2]),
        hold: [last(step, 0), last(step, 1)],
        hold_vertical_disturbed: (before, last(disturbed, 1)),
        tv_near_jumps: [
            [tv_near_jumps(step, 0), tv_near_jumps(step, 1)],
            [tv_near_jumps(square, 0), tv_near_jumps(square, 1)],
        ],
        time_at_limits: [
            time_at_limits(disturbed, 0, TRAS_DISTURBANCE_AT),
            time_at_limits(disturbed, 1, TRAS_DISTURBANCE_AT),
        ],
        square_reach: square_reach()?,
    })
}

/// The DILQRC plane's design (as the runs use it) on its own design model: `ẋ = A x + B u`,
/// `u = −K x + K_e x_a`, `ẋ_a = r − x₁`, unit step, RK4 at 1 ms for 50 s.
fn linear_step(plane: TrasPlane) -> Result<LinearStep, ReproduceError> {
    linear_step_on(plane, plane.printed())
}

/// The DILQRC plane's design (on the printed model, as the runs use it) closing the loop around
/// the linear model `(a, b)`: unit step, RK4 at 1 ms for 50 s.
pub fn linear_step_on(
    plane: TrasPlane,
    (a, b): ([[f64; 3]; 3], [f64; 3]),
) -> Result<LinearStep, ReproduceError> {
    let d: DilqrPlaneDesign = dilqr_printed(plane, scenario::PlantKind::Tras.default_dt())
        .map_err(ReproduceError::Design)?;
    let f = |z: &[f64; 4]| -> [f64; 4] {
        let u = -(d.k[0] * z[0] + d.k[1] * z[1] + d.k[2] * z[2]) + d.k_e * z[3];
        let row = |i: usize| a[i][0] * z[0] + a[i][1] * z[1] + a[i][2] * z[2] + b[i] * u;
        [row(0), row(1), row(2), 1.0 - z[0]]
    };
    let (h, n) = (1e-3, 50_000);
    let mut z = [0.0; 4];
    let mut t = Vec::with_capacity(n + 1);
    let mut y = Vec::with_capacity(n + 1);
    for k in 0..=n {
        t.push(k as f64 * h);
        y.push(z[0]);
        let add = |z: &[f64; 4], k: &[f64; 4], s: f64| core::array::from_fn(|i| z[i] + s * k[i]);
        let k1 = f(&z);
        let k2 = f(&add(&z, &k1, h / 2.0));
        let k3 = f(&add(&z, &k2, h / 2.0));
        let k4 = f(&add(&z, &k3, h));
        z = core::array::from_fn(|i| z[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    let r = vec![1.0; y.len()];
    let u = vec![0.0; y.len()];
    let series = AxisSeries {
        t: &t,
        reference: &r,
        output: &y,
        command: &u,
    };
    let m = axis_metrics(&series, &Window::new(0.0, f64::INFINITY));
    let missing = || {
        ReproduceError::Missing(format!(
            "the linear {plane:?} DILQRC step does not settle in 50 s"
        ))
    };
    Ok(LinearStep {
        rise_time: m.rise_time.ok_or_else(missing)?,
        settling_time: m.settling_time_5.ok_or_else(missing)?,
        overshoot_pct: m.overshoot_pct.ok_or_else(missing)?,
        slowest_pole: slowest(d.closed_loop_poles.iter().map(|p| p.re)),
    })
}

/// The share of `Σ|Δu|` of one axis that falls within [`TV_WINDOW`] s after a reference jump
/// of either axis (the planes are coupled; the start of the run counts as a jump: the steps are
/// applied at t = 0).
pub fn tv_near_jumps(traj: &Trajectory, axis: usize) -> f64 {
    let (t, u) = (&traj.t, &traj.command[axis]);
    let [r0, r1] = &traj.reference;
    let n = t.len().min(u.len()).min(r0.len()).min(r1.len());
    let jumped = |k: usize| (r0[k] - r0[k - 1]).abs() > 1e-9 || (r1[k] - r1[k - 1]).abs() > 1e-9;
    let mut last_jump = t.first().copied().unwrap_or(0.0);
    let (mut near, mut total) = (0.0, 0.0);
    for k in 1..n {
        if jumped(k) {
            last_jump = t[k];
        }
        let du = (u[k] - u[k - 1]).abs();
        total += du;
        if t[k] - last_jump < TV_WINDOW {
            near += du;
        }
    }
    if total > 0.0 { near / total } else { 0.0 }
}

/// Time (s) the axis' input spends at a limit (|u| ≥ 0.999 of the normalised ±1) from `from` on.
pub fn time_at_limits(traj: &Trajectory, axis: usize, from: f64) -> f64 {
    traj.t
        .windows(2)
        .zip(&traj.command[axis])
        .filter(|(w, u)| w[0] >= from && u.abs() >= 0.999)
        .map(|(w, _)| w[1] - w[0])
        .sum()
}

/// The DILQRC on the square waves for [`LONG_SQUARE`] s: when do our cumulative IAE and IAC
/// enter and leave the ±5 % band around Table 5's values?
fn square_reach() -> Result<[[Band; 2]; 2], ReproduceError> {
    let table5_dilqrc = |axis: usize| -> Result<[f64; 2], ReproduceError> {
        let value = |q: Quantity| {
            paper::cells(Table::Tras5)
                .into_iter()
                .find(|c| {
                    c.controller == ControllerKind::Dilqr && c.axis == axis && c.quantity == q
                })
                .and_then(|c| c.cell.printed.value())
                .ok_or_else(|| {
                    ReproduceError::Missing(format!("Table 5 has no DILQRC {q:?} for plane {axis}"))
                })
        };
        Ok([value(Quantity::Iae)?, value(Quantity::Iac)?])
    };
    let mut options = RunOptions::new(scenario::PlantKind::Tras)
        .with(ControllerKind::Dilqr.name(), Case::Square.scenario());
    options.duration = Some(LONG_SQUARE);
    let (_, traj) = run(&options)?;
    let mut out = [[(None, None); 2]; 2];
    for (axis, slot) in out.iter_mut().enumerate() {
        let (t, r, y, u) = (
            &traj.t,
            &traj.reference[axis],
            &traj.angle[axis],
            &traj.command[axis],
        );
        // The metrics' rules: IAE by trapezoids, IAC by rectangles (held command).
        let (mut iae, mut iac) = (vec![0.0], vec![0.0]);
        for k in 1..t.len() {
            let dt = t[k] - t[k - 1];
            let e = |i: usize| (r[i] - y[i]).abs();
            iae.push(iae[k - 1] + 0.5 * (e(k - 1) + e(k)) * dt);
            iac.push(iac[k - 1] + u[k - 1].abs() * dt);
        }
        let paper = table5_dilqrc(axis)?;
        let reach = |cum: &[f64], target: f64| {
            cum.iter()
                .position(|&v| v >= target)
                .and_then(|k| t.get(k).copied())
        };
        *slot = [
            (reach(&iae, 0.95 * paper[0]), reach(&iae, 1.05 * paper[0])),
            (reach(&iac, 0.95 * paper[1]), reach(&iac, 1.05 * paper[1])),
        ];
    }
    Ok(out)
}
