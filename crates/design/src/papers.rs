//! The two papers' designs: Taskin's FF+LQR+PID gain (appendix, (a.7)–(a.14)) and the TRAS
//! per-plane DILQRC (Al-Haddad & Wahid, Eq. 11–12, 18–20, 25–28, Table 2). The papers' weights
//! are the rig files' (`[lqr] q_diag`, `r_diag`; `[dilqr.horizontal]`, `[dilqr.vertical]`),
//! read through `twinrotor_rig::papers`.

use nalgebra::{Complex, DVector};
use twinrotor_plant::{TrasPlane, Trms};
use twinrotor_rig::papers;
use twinrotor_rig::schema::DilqrPlane;

use crate::DesignError;
use crate::augment::{IntegralGains, augment_error_integral, augment_output_integral};
use crate::discretise::zoh;
use crate::linalg::{Domain, Mat, check_stable, column, eigenvalues, matrix, to_array, to_vector};
use crate::lqr::lqr;
use crate::observer::{discrete_observer_gain, observer_gain, sampled_poles};

impl DilqrPlaneDesign {
    /// The `f32` data the controller runs (`twinrotor_core::dilqr::PlaneGains`): `A_d`,
    /// `b_d`, `l_d`, `K`, `K_e`, each rounded once to `f32`.
    pub fn plane_gains(&self) -> twinrotor_core::dilqr::PlaneGains {
        let v = |x: &[f64; 3]| x.map(|e| e as f32);
        twinrotor_core::dilqr::PlaneGains {
            a_d: self.a_d.map(|row| v(&row)),
            b_d: v(&self.b_d),
            l: v(&self.l_d),
            k: v(&self.k),
            k_e: self.k_e as f32,
        }
    }
}

/// The integral LQR of a TRMS: (a.7)–(a.10).
#[derive(Clone, Debug, PartialEq)]
pub struct TaskinDesign {
    /// `K` of `u = −K x_i` (a.8) on `x_i = [θ, ψ, θ̇, ψ̇, ∫θ, ∫ψ]` (a.7), volts per rad (·s).
    pub k: [[f64; 6]; 2],
    /// Eigenvalues of the augmented closed loop `A_aug − B_aug K`.
    pub closed_loop_poles: Vec<Complex<f64>>,
}

impl TaskinDesign {
    /// `K_PD` of (a.11): the first four columns.
    pub fn k_pd(&self) -> [[f64; 4]; 2] {
        self.k.map(|row| core::array::from_fn(|j| row[j]))
    }

    /// The integral gains `[k₁₅ k₁₆; k₂₅ k₂₆]` of (a.12): the last two columns. Applied to
    /// `∫(x_d − x)`, as in (a.12).
    pub fn k_i(&self) -> [[f64; 2]; 2] {
        self.k.map(|row| [row[4], row[5]])
    }
}

/// Taskin's design: the (a.13) weights (the Taskin rig's `[lqr] q_diag`, `r_diag`) on its TRMS
/// model linearised at 0 ((a.5)), integral of `+θ`, `+ψ` as in (a.7).
pub fn taskin_lqr() -> Result<TaskinDesign, DesignError> {
    let weights = papers::taskin().lqr.and_then(|l| l.q_diag.zip(l.r_diag));
    let (q, r) = weights.ok_or(DesignError::InvalidArgument {
        what: "the Taskin rig has no [lqr] q_diag and r_diag",
    })?;
    trms_integral_lqr(&papers::taskin_trms(), q, r)
}

/// Integral LQR of any TRMS model: linearised at `θ = ψ = 0`, rates 0, with the hover input
/// `[m g l / K_pp, 0]` (`twinrotor_rig::trms_hover_linearisation`, the model the board's
/// stability check carries);
/// `C` selects `θ`, `ψ`; state `[x; ∫ C x]` (a.7); diagonal weights.
pub fn trms_integral_lqr(
    plant: &Trms,
    q_diag: [f64; 6],
    r_diag: [f64; 2],
) -> Result<TaskinDesign, DesignError> {
    let lin = twinrotor_rig::trms_hover_linearisation(plant);
    let c = matrix(&[[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]);
    let (a_aug, b_aug) = augment_output_integral(&matrix(&lin.a), &matrix(&lin.b), &c)?;
    let design = lqr(&a_aug, &b_aug, &diagonal(&q_diag), &diagonal(&r_diag))?;
    let k = to_array(&design.k).ok_or(DesignError::Dimension {
        what: "TRMS integral LQR gain",
        expected: (2, 6),
        found: design.k.shape(),
    })?;
    Ok(TaskinDesign {
        k,
        closed_loop_poles: design.closed_loop_poles,
    })
}

/// One TRAS plane's DILQRC data: continuous design and the discrete data the firmware runs.
///
/// Control law (Eq. 26 with Eq. 30–35's back-calculation done in the firmware):
/// `u = −K x̂ + K_e x_a`, `x_a' = r − y`. Observer (Eq. 25, fed the saturated `ū`):
/// continuous `x̂' = A x̂ + B ū + L (y − C x̂)`, discrete (prediction form)
/// `x̂[k+1] = A_d x̂[k] + b_d ū[k] + l_d (y[k] − C x̂[k])`, `C = [1, 0, 0]`.
#[derive(Clone, Debug, PartialEq)]
pub struct DilqrPlaneDesign {
    /// State gain `K`.
    pub k: [f64; 3],
    /// Integral gain `K_e` (on `x_a = ∫(r − y)`).
    pub k_e: f64,
    /// Continuous observer gain `L` (eigenvalues of `A − L C` = [`Self::observer_poles`]).
    pub l: [f64; 3],
    /// Eigenvalues of the augmented closed loop `A_aug − B_aug [K, −K_e]` (Eq. 20).
    pub closed_loop_poles: [Complex<f64>; 4],
    /// Eigenvalues of `A − B K` (the "controller poles" the observer is scaled from).
    pub controller_poles: [Complex<f64>; 3],
    /// Continuous observer poles: `observer_scale ×` [`Self::controller_poles`].
    pub observer_poles: [Complex<f64>; 3],
    /// Sample period of the discrete data, s.
    pub dt: f64,
    /// ZOH `A_d = e^{A dt}`.
    pub a_d: [[f64; 3]; 3],
    /// ZOH `b_d = ∫₀^dt e^{A s} ds B`.
    pub b_d: [f64; 3],
    /// Discrete observer gain: eigenvalues of `A_d − l_d C` at `exp(sᵢ dt)` of the continuous
    /// observer poles `sᵢ`.
    pub l_d: [f64; 3],
    /// Those discrete observer poles, `exp(sᵢ dt)`.
    pub observer_poles_discrete: [Complex<f64>; 3],
}

/// DILQRC design of one TRAS plane (`A` 3×3, `B` 3×1, output `y = x₁`):
/// integral LQR on `[x; x_a]`, `x_a' = r − y` (Eq. 18–20) with `Q = diag(q_diag)`, `R = r`;
/// Luenberger observer with poles at `observer_scale ×` eig(`A − B K`) (Section 5); ZOH data
/// at period `dt`.
pub fn dilqr_plane(
    a: &[[f64; 3]; 3],
    b: &[f64; 3],
    q_diag: [f64; 4],
    r: f64,
    observer_scale: f64,
    dt: f64,
) -> Result<DilqrPlaneDesign, DesignError> {
    if !(observer_scale.is_finite() && observer_scale > 0.0) {
        return Err(DesignError::InvalidArgument {
            what: "observer_scale must be finite and > 0",
        });
    }
    let (a, b) = (matrix(a), column(b));
    let c = matrix(&[[1.0, 0.0, 0.0]]);
    let (a_aug, b_aug) = augment_error_integral(&a, &b, &c)?;
    let design = lqr(&a_aug, &b_aug, &diagonal(&q_diag), &matrix(&[[r]]))?;
    let gains = IntegralGains::from_error_integral(&design.k, 3)?;

    let controller_poles = eigenvalues(&(&a - &b * &gains.k))?;
    let observer_poles: Vec<Complex<f64>> = controller_poles
        .iter()
        .map(|p| p * observer_scale)
        .collect();
    check_stable(&observer_poles, Domain::Continuous)?;
    let l = observer_gain(&a, &c, &observer_poles)?;

    let (a_d, b_d) = zoh(&a, &b, dt)?;
    let l_d = discrete_observer_gain(&a_d, &c, &observer_poles, dt)?;

    let shape = |what| DesignError::InvalidArgument { what };
    Ok(DilqrPlaneDesign {
        k: to_vector(&gains.k).ok_or(shape("K shape"))?,
        k_e: gains.k_e[(0, 0)],
        l: to_vector(&l).ok_or(shape("L shape"))?,
        closed_loop_poles: array(design.closed_loop_poles)?,
        controller_poles: array(controller_poles)?,
        observer_poles_discrete: array(sampled_poles(&observer_poles, dt))?,
        observer_poles: array(observer_poles)?,
        dt,
        a_d: to_array(&a_d).ok_or(shape("A_d shape"))?,
        b_d: to_vector(&b_d).ok_or(shape("B_d shape"))?,
        l_d: to_vector(&l_d).ok_or(shape("L_d shape"))?,
    })
}

/// [`dilqr_plane`] on the paper's printed Eq. 11 / Eq. 12 matrices with Table 2's tuning (the
/// INTECO rig's `[dilqr.horizontal]`, `[dilqr.vertical]`).
pub fn dilqr_printed(plane: TrasPlane, dt: f64) -> Result<DilqrPlaneDesign, DesignError> {
    let (a, b) = plane.printed();
    let t = table2(plane)?;
    dilqr_plane(&a, &b, t.q_diag, t.r, t.observer_scale, dt)
}

/// Table 2's tuning of `plane`: the INTECO rig's `[dilqr.horizontal]` / `[dilqr.vertical]`.
///
/// Reading: Table 2 prints `Q` as 3×3 `diag(q, 0, 0)` for a 4-state design. With
/// `diag(q, 0, 0, 0)` the integral state is unweighted and LQR gives `K_e = 0` (no tracking),
/// so the rig file puts `q` on the angle *and* on the integral state: `diag(q, 0, 0, q)`.
pub fn table2(plane: TrasPlane) -> Result<DilqrPlane, DesignError> {
    let rig = papers::inteco();
    let weights = rig
        .dilqr_weights(plane)
        .map_err(|_| DesignError::InvalidArgument {
            what: "the INTECO rig has no [dilqr] weights",
        })?;
    Ok(weights.clone())
}

fn diagonal(d: &[f64]) -> Mat {
    Mat::from_diagonal(&DVector::from_column_slice(d))
}

fn array<const N: usize>(v: Vec<Complex<f64>>) -> Result<[Complex<f64>; N], DesignError> {
    v.try_into().map_err(|_| DesignError::InvalidArgument {
        what: "unexpected number of poles",
    })
}

#[cfg(test)]
mod tests;
