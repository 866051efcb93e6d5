//! Decoupled integral LQR controller with observer and anti-windup (DILQRC) of the TRAS
//! (Al-Haddad & Wahid, Sections 3, 5, 6, Eq. 18–35).
//!
//! One independent sub-controller per plane (horizontal, vertical), each for a 3-state,
//! single-input plant whose output is its first state, the angle (`C = [1 0 0]`, Eq. 11–12;
//! angles in rad, command normalised to `[−1, 1]`):
//!
//! ```text
//! u[k]     = −K x̂[k] + K_e x_a[k]                                (Eq. 26)
//! ū[k]     = sat(u[k], −1, 1)                                    (Eq. 34–35)
//! x̂[k+1]   = A_d x̂[k] + B_d ū[k] + L (y[k] − C x̂[k])              (Eq. 25 in discrete time)
//! x_a[k+1] = x_a[k] + dt·(e[k] + k_t (ū[k] − u[k])),  e = r − y   (Eq. 30–31, k_t = 1)
//! ```
//!
//! `A_d`, `B_d` (the ZOH discretisation at the control period) and the gain `L` of the
//! prediction estimator `x̂[k|k−1]` are computed by `twinrotor-design` and are plain data here;
//! `k_t` is [`AntiWindup::BackCalculation`]'s `gain` ([`Dilqr::new`] rejects
//! `dt·k_t·K_e ≥ 2` as [`ConfigError::TrackingUnstable`]). Only angles are used; inputs are
//! checked against [`DilqrConfig::plausibility`] (see [`Dilqr`]). Why each of these readings:
//! `docs/tras.md §DILQRC`. Generic over its number type ([`Scalar`]): `f32`, or fixed point
//! ([`DilqrFixed`]: [`Q12_20`], the estimates in [`Q6_26`]) for cores without an FPU
//! (`docs/fixed-point.md §State-space and PID controllers`).

use crate::antiwindup::{
    AntiWindup, Bounds, ConfigError, Limits, Windup, check_finite, check_period, zero_within,
};
use crate::controller::{Controller, InputGuard};
use crate::plausibility::{Inputs, Plausibility, Rejection};
use crate::scalar::{Finer, Q6_26, Q12_20, Scalar};
use crate::signals::{Command, Measurement, Reference};

/// The gains of one plane's sub-controller (all produced by `twinrotor-design`).
///
/// ```
/// use twinrotor_core::antiwindup::{AntiWindup, Limits};
/// use twinrotor_core::dilqr::{Dilqr, DilqrConfig, PlaneGains};
/// use twinrotor_core::{Controller, Measurement, Plausibility, Reference};
///
/// // A toy triple integrator at dt = 10 ms (`twinrotor-design` exports the real planes).
/// let plane = PlaneGains {
///     a_d: [[1.0, 0.01, 0.0], [0.0, 1.0, 0.01], [0.0, 0.0, 1.0]],
///     b_d: [0.0, 0.0, 0.01],
///     l: [0.5, 5.0, 10.0],
///     k: [2.0, 1.5, 0.5],
///     k_e: 1.0,
/// };
/// # let config = DilqrConfig {
/// #     planes: [plane; 2],
/// #     limits: [Limits::UNIT; 2],
/// #     anti_windup: AntiWindup::None,
/// #     integral_limits: [Limits::NONE; 2],
/// #     plausibility: Plausibility::FINITE,
/// # };
/// let mut dilqr = Dilqr::new(0.01, config)?;
/// // From x̂ = 0 and ū = 0, a first reading y = 0.1 rad moves the prediction by L·(y − C x̂).
/// let y = Measurement { angle: [0.1, 0.0], rate: [0.0; 2] };
/// dilqr.step(&Reference::default(), &y);
/// assert_eq!(dilqr.estimates()[0], plane.l.map(|l| l * 0.1));
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneGains {
    /// ZOH state matrix `A_d = e^{A dt}` of the plane at the control period.
    pub a_d: [[f32; 3]; 3],
    /// ZOH input vector `B_d = ∫₀^dt e^{A s} ds · B`.
    pub b_d: [f32; 3],
    /// Discrete observer gain `L` of the prediction estimator (`eig(A_d − L C)` = observer poles).
    pub l: [f32; 3],
    /// State-feedback gain `K` (Eq. 26).
    pub k: [f32; 3],
    /// Integral gain `K_e` (Eq. 19, 26).
    pub k_e: f32,
}

impl PlaneGains {
    fn values(&self) -> impl Iterator<Item = &f32> {
        self.a_d
            .iter()
            .flatten()
            .chain(&self.b_d)
            .chain(&self.l)
            .chain(&self.k)
            .chain(core::iter::once(&self.k_e))
    }
}

/// Configuration of [`Dilqr`].
///
/// ```
/// use twinrotor_core::antiwindup::{AntiWindup, ConfigError, Limits};
/// use twinrotor_core::dilqr::{Dilqr, DilqrConfig, PlaneGains};
/// use twinrotor_core::Plausibility;
///
/// # let plane = PlaneGains {
/// #     a_d: [[1.0, 0.01, 0.0], [0.0, 1.0, 0.01], [0.0, 0.0, 1.0]],
/// #     b_d: [0.0, 0.0, 0.01],
/// #     l: [0.5, 5.0, 10.0],
/// #     k: [2.0, 1.5, 0.5],
/// #     k_e: 1.0,
/// # };
/// let config = DilqrConfig {
///     planes: [plane; 2],
///     limits: [Limits::UNIT; 2],
///     anti_windup: AntiWindup::BackCalculation { gain: 1.0 }, // k_t = 1 (Eq. 30–31)
///     integral_limits: [Limits::symmetric(10.0); 2],
///     plausibility: Plausibility::FINITE,
/// };
/// assert!(Dilqr::new(0.01, config).is_ok());
/// // Saturated, x_a contracts by 1 − dt·k_t·K_e per period: K_e = 250 at 10 ms makes it −1.5.
/// let stiff = DilqrConfig { planes: [plane, PlaneGains { k_e: 250.0, ..plane }], ..config };
/// assert_eq!(Dilqr::new(0.01, stiff).unwrap_err(), ConfigError::TrackingUnstable);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DilqrConfig {
    /// Sub-controller gains: `[horizontal, vertical]`.
    pub planes: [PlaneGains; 2],
    /// Output limits per plane (normalised; the TRAS: [`Limits::UNIT`]).
    pub limits: [Limits; 2],
    /// Anti-windup of the integrators (the paper: back-calculation with gain 1).
    pub anti_windup: AntiWindup,
    /// Bound of each plane's integral action `K_e x_a`, output units.
    pub integral_limits: [Limits; 2],
    /// The inputs the rig can produce; others are rejected. Only angles are used and checked.
    pub plausibility: Plausibility,
}

/// [`PlaneGains`] in the controller's number type.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Plane<S> {
    /// The observer's rows `[A_d row i, B_d i, L i]`, the gains of [`predict`]'s dot products.
    observer: [[S; 5]; 3],
    k: [S; 3],
    k_e: S,
}

impl<S: Scalar> Plane<S> {
    fn of(g: &PlaneGains) -> Self {
        let row = |[a0, a1, a2]: [f32; 3], b: f32, l: f32| [a0, a1, a2, b, l].map(S::from_f32);
        let [a_0, a_1, a_2] = g.a_d;
        let [b_0, b_1, b_2] = g.b_d;
        let [l_0, l_1, l_2] = g.l;
        Self {
            observer: [row(a_0, b_0, l_0), row(a_1, b_1, l_1), row(a_2, b_2, l_2)],
            k: g.k.map(S::from_f32),
            k_e: S::from_f32(g.k_e),
        }
    }
}

/// State of one plane's sub-controller: the estimate in `X`, the integrator in `S`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct PlaneState<S: Scalar, X> {
    /// `x̂[k|k−1]`.
    x_hat: [X; 3],
    /// `x_a[k]` (fixed point: with the fraction below the resolution, [`Scalar::Integral`]).
    x_a: S::Integral,
}

impl<S: Scalar, X: Scalar> PlaneState<S, X> {
    const ZERO: Self = Self {
        x_hat: [X::ZERO; 3],
        x_a: S::ZERO_INTEGRAL,
    };
}

/// `A_d x̂ + B_d ū + L·innovation`: each row one [`Finer::dot_finer`] of five products (`f32`:
/// the row's three products, then `b ū`, then `l·innovation`, added in that order; fixed
/// point: rounded once per row into the format of the estimate).
fn predict<S: Finer<X>, X: Scalar>(
    g: &Plane<S>,
    x_hat: &[X; 3],
    u_sat: X,
    innovation: X,
) -> [X; 3] {
    let [x0, x1, x2] = *x_hat;
    let signals = [x0, x1, x2, u_sat, innovation];
    g.observer.map(|row| S::dot_finer(&row, &signals))
}

/// The DILQRC (two decoupled integral LQR sub-controllers with observers and anti-windup).
///
/// Implausible input (a reference or measured angle outside [`DilqrConfig::plausibility`], or
/// NaN/infinite; or a measured angle that jumped, see [`AngleSlew`](crate::AngleSlew)), reported
/// in [`Controller::rejection`]. A rejected reference angle (with a good measurement) is
/// replaced by its last plausible value and the step runs as usual. A rejected measurement
/// holds the last command: the integrators are held, and the observers *predict* without
/// correction with the input the plant now gets, the held `ū`: `x̂[k+1] = A_d x̂[k] + B_d ū`, so that they still follow
/// the plant when good samples return (the one state change on a rejected step: the
/// observers track time, they do not store the bad value). A new state is committed only if
/// it is finite.
///
/// ```
/// use twinrotor_core::antiwindup::{AntiWindup, Limits};
/// use twinrotor_core::dilqr::{Dilqr, DilqrConfig, PlaneGains};
/// use twinrotor_core::{Controller, Measurement, Plausibility, Reference};
///
/// // One plane's gains as `twinrotor-design` exports them (here a toy double integrator).
/// let plane = PlaneGains {
///     a_d: [[1.0, 0.01, 0.0], [0.0, 1.0, 0.01], [0.0, 0.0, 1.0]],
///     b_d: [0.0, 0.0, 0.01],
///     l: [0.5, 5.0, 10.0],
///     k: [2.0, 1.5, 0.5],
///     k_e: 1.0,
/// };
/// let config = DilqrConfig {
///     planes: [plane; 2],
///     limits: [Limits::UNIT; 2],
///     anti_windup: AntiWindup::BackCalculation { gain: 1.0 },
///     integral_limits: [Limits::symmetric(10.0); 2],
///     plausibility: Plausibility::FINITE,
/// };
/// let mut dilqr = Dilqr::new(0.01, config)?;
/// let target = Reference { angle: [0.3, 0.0], rate: [0.0; 2] };
/// // Zero estimate and integral at the first tick: u = −K x̂ + K_e x_a = 0 ...
/// assert_eq!(dilqr.step(&target, &Measurement::default()).u, [0.0; 2]);
/// // ... then x_a = dt·e = 0.003 drives plane 0.
/// let u = dilqr.step(&target, &Measurement::default()).u;
/// assert!((u[0] - 0.003).abs() < 1e-6 && u[1] == 0.0);
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
///
/// Generic over the number type `S` of the gains, the command and the integrators, and `X` of
/// the observers' estimates (`f32` and `f32`, or [`DilqrFixed`]'s `Q12_20` and [`Q6_26`]).
#[derive(Clone, Debug)]
pub struct Dilqr<S = f32, X = S>
where
    S: Finer<X>,
    X: Scalar,
{
    config: DilqrConfig,
    dt: f32,
    /// The configuration's law in `S`: gains per plane, output limits, anti-windup, period.
    gains: [Plane<S>; 2],
    limits: [Bounds<S>; 2],
    anti_windup: Windup<S>,
    period: S,
    planes: [PlaneState<S, X>; 2],
    /// Bounds of `x_a` per plane (from [`DilqrConfig::integral_limits`] and `K_e`).
    x_a_limits: [Bounds<S>; 2],
    /// The input check (angles only) and the command of a rejected step.
    guard: InputGuard,
}

/// The DILQRC in fixed point ([`Q12_20`], the estimates in [`Q6_26`], `docs/fixed-point.md`),
/// for cores without an FPU.
///
/// ```
/// use twinrotor_core::antiwindup::{AntiWindup, Limits};
/// use twinrotor_core::dilqr::{Dilqr, DilqrConfig, PlaneGains};
/// use twinrotor_core::{Controller, Measurement, Plausibility, Reference};
///
/// # let plane = PlaneGains {
/// #     a_d: [[1.0, 0.01, 0.0], [0.0, 1.0, 0.01], [0.0, 0.0, 1.0]],
/// #     b_d: [0.0, 0.0, 0.01],
/// #     l: [0.5, 5.0, 10.0],
/// #     k: [2.0, 1.5, 0.5],
/// #     k_e: 1.0,
/// # };
/// # let config = DilqrConfig {
/// #     planes: [plane; 2],
/// #     limits: [Limits::UNIT; 2],
/// #     anti_windup: AntiWindup::BackCalculation { gain: 1.0 },
/// #     integral_limits: [Limits::symmetric(10.0); 2],
/// #     plausibility: Plausibility::FINITE,
/// # };
/// // The toy plane of `PlaneGains` in f32 and in Q12.20 (resolution 2⁻²⁰ ≈ 9.5e-7 per step):
/// // over one second (100 periods) the commands agree to 1e-4.
/// let (mut float, mut fixed) = (Dilqr::new(0.01, config)?, Dilqr::new_fixed(0.01, config)?);
/// let target = Reference { angle: [0.3, -0.2], rate: [0.0; 2] };
/// let y = Measurement { angle: [0.05, 0.1], rate: [0.0; 2] };
/// for _ in 0..100 {
///     let (a, b) = (float.step(&target, &y).u, fixed.step(&target, &y).u);
///     assert!((a[0] - b[0]).abs() < 1e-4 && (a[1] - b[1]).abs() < 1e-4, "{a:?} {b:?}");
/// }
/// # Ok::<(), twinrotor_core::antiwindup::ConfigError>(())
/// ```
pub type DilqrFixed = Dilqr<Q12_20, Q6_26>;

/// The bounds of `x_a` that keep `K_e x_a` within `limits` (none if `K_e = 0`: then `x_a` has no
/// effect on the output).
fn x_a_limits(limits: &Limits, k_e: f32) -> Limits {
    let (a, b) = (limits.lo() / k_e, limits.hi() / k_e);
    let (lo, hi) = if k_e < 0.0 { (b, a) } else { (a, b) };
    Limits::new(lo, hi).unwrap_or(Limits::NONE)
}

impl Dilqr {
    /// A controller with control period `dt` (s); the gains must be for this period.
    pub fn new(dt: f32, config: DilqrConfig) -> Result<Self, ConfigError> {
        Dilqr::<f32>::with_arithmetic(dt, config)
    }

    /// [`new`](Dilqr::new) in fixed point: [`DilqrFixed`].
    pub fn new_fixed(dt: f32, config: DilqrConfig) -> Result<DilqrFixed, ConfigError> {
        DilqrFixed::with_arithmetic(dt, config)
    }
}

impl<S: Finer<X>, X: Scalar> Dilqr<S, X> {
    /// A controller with control period `dt` (s) computing in `S` (the same checks of the
    /// configuration as [`Dilqr::new`]); the gains must be for this period.
    pub fn with_arithmetic(dt: f32, config: DilqrConfig) -> Result<Self, ConfigError> {
        let dt = check_period(dt)?;
        for g in &config.planes {
            check_finite(g.values())?;
            config.anti_windup.check(dt, g.k_e)?;
        }
        let [l0, l1] = &config.integral_limits;
        let [g0, g1] = &config.planes;
        Ok(Self {
            config,
            dt,
            gains: config.planes.each_ref().map(Plane::of),
            limits: config.limits.each_ref().map(Bounds::of),
            anti_windup: Windup::of(config.anti_windup),
            period: S::from_f32(dt),
            planes: [PlaneState::ZERO; 2],
            x_a_limits: [
                Bounds::of(&x_a_limits(l0, g0.k_e)),
                Bounds::of(&x_a_limits(l1, g1.k_e)),
            ],
            guard: InputGuard::new(&config.plausibility, dt, zero_within(&config.limits)),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &DilqrConfig {
        &self.config
    }

    /// The observers' current predictions `x̂[k|k−1]`, `[horizontal, vertical]`.
    pub fn estimates(&self) -> [[f32; 3]; 2] {
        let [h, v] = &self.planes;
        [h.x_hat.map(X::to_f32), v.x_hat.map(X::to_f32)]
    }

    /// The integrator states `x_a`, `[horizontal, vertical]`.
    pub fn integrals(&self) -> [f32; 2] {
        let [h, v] = &self.planes;
        [h.x_a, v.x_a].map(|x_a| S::integral_value(x_a).to_f32())
    }
}

impl<S: Finer<X>, X: Scalar> Controller for Dilqr<S, X> {
    fn step(&mut self, reference: &Reference, measurement: &Measurement) -> Command {
        let admitted = self.guard.admit(
            &self.config.plausibility,
            Inputs::ANGLES,
            reference,
            measurement,
        );
        let rejected = admitted.is_err();
        let mut command = admitted
            .as_ref()
            .map_or_else(|held| held.u, |_| [0.0; 2])
            .map(S::from_f32);
        // On a rejected measurement the reference is not used.
        let reference = admitted.map_or(reference, |admitted| admitted.reference);
        for ((((((state, g), limits), x_a_bound), r), y), u_out) in self
            .planes
            .iter_mut()
            .zip(&self.gains)
            .zip(&self.limits)
            .zip(&self.x_a_limits)
            .zip(reference.angle)
            .zip(measurement.angle)
            .zip(command.iter_mut())
        {
            let (x_hat, x_a) = if rejected {
                // Open-loop prediction with the held command; integrator held.
                (predict(g, &state.x_hat, u_out.finer(), X::ZERO), state.x_a)
            } else {
                // The measurement in the estimate's format (its resolution matters to the
                // observer), and rounded from it into the command's for `e = r − y`.
                let y_fine = X::from_f32(y);
                let (r, y) = (S::from_f32(r), S::coarser(y_fine));
                // Eq. 26 on the prediction x̂[k|k−1].
                let u = -S::dot_coarser(&g.k, &state.x_hat) + g.k_e * S::integral_value(state.x_a);
                let u_sat = limits.apply(u);
                let [y_hat, ..] = state.x_hat;
                let x_hat = predict(g, &state.x_hat, u_sat.finer(), y_fine - y_hat);
                // Eq. 30–31: x_a' = e + (ū − u).
                let rate = self.anti_windup.rate(r - y, u - u_sat, g.k_e);
                *u_out = u_sat;
                let x_a = S::integrate(state.x_a, self.period, rate);
                // A NaN is caught by the finiteness check below (confine keeps it NaN).
                (x_hat, x_a_bound.confine(x_a))
            };
            if X::all_finite(&x_hat) && S::all_finite(&[S::integral_value(x_a)]) {
                *state = PlaneState { x_hat, x_a };
            }
        }
        if rejected {
            // The held command: its round trip through `S` is exact (it is a value of `S`,
            // and `S → f32 → S → f32` returns it).
            Command {
                u: command.map(S::to_f32),
            }
        } else {
            self.guard.accept(Command {
                u: command.map(S::to_f32),
            })
        }
    }

    fn reset(&mut self) {
        self.planes = [PlaneState::ZERO; 2];
        self.guard.reset();
    }

    fn period(&self) -> f32 {
        self.dt
    }

    fn rejection(&self) -> Option<Rejection> {
        self.guard.rejection()
    }

    fn latched(&self) -> Option<Rejection> {
        self.guard.latched()
    }
}

#[cfg(test)]
// Plane-indexed loops mirror the per-plane maths of the tests.
#[allow(clippy::needless_range_loop)]
mod tests {
    extern crate std;
    use super::*;
    use crate::Quantity;
    use crate::test_support::same_spectrum;
    use nalgebra::{Complex, DMatrix, SMatrix, SVector};
    use proptest::prelude::*;
    use std::vec::Vec;

    type M3 = SMatrix<f64, 3, 3>;
    type M4 = SMatrix<f64, 4, 4>;
    type M7 = SMatrix<f64, 7, 7>;
    type V3 = SVector<f64, 3>;

    const DT: f64 = 0.01;

    /// Eq. 11 (horizontal) and Eq. 12 (vertical) as printed; `B = [0 0 1]ᵀ` for both.
    fn printed(plane: usize) -> M3 {
        match plane {
            0 => M3::new(0.0, 37.27, 0.0, 0.0, -0.22, 0.195, 0.0, 0.0, -5.68),
            _ => M3::new(0.0, 33.27, 0.0, -0.10, -0.42, 0.25, 0.0, 0.0, -1.42),
        }
    }

    /// Table 2: `(q, R)` per plane, with `Q = diag(q, 0, 0, q)` (docs/tras.md §Deviations, 5).
    const TABLE_2: [(f64, f64); 2] = [(538.93, 0.94), (6097.30, 0.16)];

    /// ZOH by the series `e^{A dt} = Σ (A dt)ⁿ/n!`, `B_d = Σ Aⁿ dtⁿ⁺¹/(n+1)! B`.
    fn zoh(a: &M3, b: &V3, dt: f64) -> (M3, V3) {
        let (mut ad, mut gamma) = (M3::identity(), M3::identity() * dt);
        let mut term = M3::identity();
        for n in 1..30 {
            term = term * a * dt / f64::from(n);
            ad += term;
            gamma += term * dt / f64::from(n + 1);
        }
        (ad, gamma * b)
    }

    /// Discrete LQR on `[x; x_a]` with `x_a[k+1] = x_a + dt (r − y)` by Riccati iteration:
    /// returns `(K, K_e)` for `u = −K x + K_e x_a`.
    fn dlqr_integral(ad: &M3, bd: &V3, q: f64, r: f64) -> ([f64; 3], f64) {
        let mut a = M4::zeros();
        a.fixed_view_mut::<3, 3>(0, 0).copy_from(ad);
        a[(3, 0)] = -DT;
        a[(3, 3)] = 1.0;
        let b = SVector::<f64, 4>::new(bd[0], bd[1], bd[2], 0.0);
        let qm = M4::from_diagonal(&SVector::<f64, 4>::new(q, 0.0, 0.0, q));
        let mut p = qm;
        for _ in 0..20_000 {
            let s = r + (b.transpose() * p * b)[(0, 0)];
            let pb = a.transpose() * p * b;
            p = qm + a.transpose() * p * a - pb * pb.transpose() / s;
        }
        let s = r + (b.transpose() * p * b)[(0, 0)];
        let k = (b.transpose() * p * a) / s;
        ([k[0], k[1], k[2]], -k[3])
    }

    /// Ackermann: `L` with `eig(A_d − L C) = poles`, `C = [1 0 0]`.
    fn observer_gain(ad: &M3, poles: [f64; 3]) -> V3 {
        let c = SMatrix::<f64, 1, 3>::new(1.0, 0.0, 0.0);
        let obs = SMatrix::<f64, 3, 3>::from_rows(&[c, c * ad, c * ad * ad]);
        let phi = poles
            .iter()
            .fold(M3::identity(), |acc, p| acc * (ad - M3::identity() * *p));
        phi * obs.try_inverse().unwrap() * V3::new(0.0, 0.0, 1.0)
    }

    struct Design {
        ad: M3,
        bd: V3,
        k: [f64; 3],
        k_e: f64,
        l: V3,
    }

    fn design(plane: usize) -> Design {
        let (ad, bd) = zoh(&printed(plane), &V3::new(0.0, 0.0, 1.0), DT);
        let (q, r) = TABLE_2[plane];
        let (k, k_e) = dlqr_integral(&ad, &bd, q, r);
        let l = observer_gain(&ad, [0.80, 0.85, 0.90]);
        Design { ad, bd, k, k_e, l }
    }

    fn gains(d: &Design) -> PlaneGains {
        let f = |v: f64| v as f32;
        PlaneGains {
            a_d: core::array::from_fn(|i| core::array::from_fn(|j| f(d.ad[(i, j)]))),
            b_d: core::array::from_fn(|i| f(d.bd[i])),
            l: core::array::from_fn(|i| f(d.l[i])),
            k: d.k.map(f),
            k_e: f(d.k_e),
        }
    }

    /// The paper's design with `anti_windup` alone (no integral bound: these tests probe the
    /// linear controller and the anti-windup mechanisms).
    fn config(anti_windup: AntiWindup) -> DilqrConfig {
        DilqrConfig {
            anti_windup,
            integral_limits: [Limits::NONE; 2],
            ..crate::test_papers::tras_dilqr([gains(&design(0)), gains(&design(1))])
        }
    }

    fn controller(anti_windup: AntiWindup) -> Dilqr {
        Dilqr::new(DT as f32, config(anti_windup)).unwrap()
    }

    fn eigen<const N: usize>(m: &SMatrix<f64, N, N>) -> Vec<Complex<f64>> {
        DMatrix::from_column_slice(N, N, m.as_slice())
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect()
    }

    /// Probe plane `p` of the controller as a black box linear system (no saturation, r = 0):
    /// controller state `s = [x_a, x̂]`, input `y`; returns `(A_c, B_c, C_c, D_c)` with
    /// `s[k+1] = A_c s + B_c y`, `u = C_c s + D_c y`.
    fn probe(p: usize) -> (M4, SVector<f64, 4>, SMatrix<f64, 1, 4>, f64) {
        let cfg = DilqrConfig {
            limits: [Limits::NONE; 2],
            ..config(AntiWindup::None)
        };
        let run = |s: [f32; 4], y: f32| {
            let mut c = Dilqr::new(DT as f32, cfg).unwrap();
            c.planes[p] = PlaneState {
                x_a: s[0],
                x_hat: [s[1], s[2], s[3]],
            };
            let mut m = Measurement::default();
            m.angle[p] = y;
            let u = c.step(&Reference::default(), &m).u[p];
            let st = c.planes[p];
            let next = [st.x_a, st.x_hat[0], st.x_hat[1], st.x_hat[2]];
            (f64::from(u), next.map(f64::from))
        };
        let (mut ac, mut bc, mut cc) = (
            M4::zeros(),
            SVector::<f64, 4>::zeros(),
            SMatrix::<f64, 1, 4>::zeros(),
        );
        for j in 0..4 {
            let mut s = [0.0; 4];
            s[j] = 1.0;
            let (u, next) = run(s, 0.0);
            cc[j] = u;
            for i in 0..4 {
                ac[(i, j)] = next[i];
            }
        }
        let (dc, next) = run([0.0; 4], 1.0);
        for i in 0..4 {
            bc[i] = next[i];
        }
        (ac, bc, cc, dc)
    }

    #[test]
    fn discrete_closed_loop_eigenvalues() {
        for p in 0..2 {
            let d = design(p);
            let k = SMatrix::<f64, 1, 3>::new(d.k[0], d.k[1], d.k[2]);
            let c = SMatrix::<f64, 1, 3>::new(1.0, 0.0, 0.0);
            // Independently assembled [x; x_a; x̂] loop (discrete Eq. 29).
            let mut direct = M7::zeros();
            direct.fixed_view_mut::<3, 3>(0, 0).copy_from(&d.ad);
            direct
                .fixed_view_mut::<3, 1>(0, 3)
                .copy_from(&(d.bd * d.k_e));
            direct.fixed_view_mut::<3, 3>(0, 4).copy_from(&(-d.bd * k));
            direct.fixed_view_mut::<1, 3>(3, 0).copy_from(&(-c * DT));
            direct[(3, 3)] = 1.0;
            direct.fixed_view_mut::<3, 3>(4, 0).copy_from(&(d.l * c));
            direct
                .fixed_view_mut::<3, 1>(4, 3)
                .copy_from(&(d.bd * d.k_e));
            direct
                .fixed_view_mut::<3, 3>(4, 4)
                .copy_from(&(d.ad - d.bd * k - d.l * c));
            // The same loop with the controller probed as a black box.
            let (ac, bc, cc, dc) = probe(p);
            let mut probed = M7::zeros();
            probed
                .fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(d.ad + d.bd * dc * c));
            probed.fixed_view_mut::<3, 4>(0, 3).copy_from(&(d.bd * cc));
            probed.fixed_view_mut::<4, 3>(3, 0).copy_from(&(bc * c));
            probed.fixed_view_mut::<4, 4>(3, 3).copy_from(&ac);
            // Separation: eig = eig(state feedback on [x; x_a]) ∪ eig(A_d − L C).
            let mut aug = M4::zeros();
            aug.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(d.ad - d.bd * k));
            aug.fixed_view_mut::<3, 1>(0, 3).copy_from(&(d.bd * d.k_e));
            aug.fixed_view_mut::<1, 3>(3, 0).copy_from(&(-c * DT));
            aug[(3, 3)] = 1.0;
            let mut separated = eigen(&aug);
            separated.extend([0.80, 0.85, 0.90].map(|re| Complex::new(re, 0.0)));

            let (e_direct, e_probed) = (eigen(&direct), eigen(&probed));
            assert!(
                same_spectrum(&e_probed, &e_direct, 1e-3),
                "{e_probed:?}\n{e_direct:?}"
            );
            assert!(
                same_spectrum(&separated, &e_direct, 1e-3),
                "{separated:?}\n{e_direct:?}"
            );
            for l in &e_direct {
                assert!(l.norm() < 1.0 - 1e-4, "plane {p}: |{l}| ≥ 1");
            }
        }
    }

    /// Linear discrete plane models `x[k+1] = A_d x + B_d ū` driven by the controller.
    struct LinearPlant {
        x: [V3; 2],
        ad: [M3; 2],
        bd: [V3; 2],
    }

    impl LinearPlant {
        fn new() -> Self {
            let (d0, d1) = (design(0), design(1));
            Self {
                x: [V3::zeros(); 2],
                ad: [d0.ad, d1.ad],
                bd: [d0.bd, d1.bd],
            }
        }
        fn measure(&self) -> Measurement {
            Measurement {
                angle: [self.x[0][0] as f32, self.x[1][0] as f32],
                rate: [f32::NAN; 2], // ignored by the DILQRC
            }
        }
        fn apply(&mut self, u: [f32; 2]) {
            for p in 0..2 {
                self.x[p] = self.ad[p] * self.x[p] + self.bd[p] * f64::from(u[p]);
            }
        }
    }

    #[test]
    fn observer_error_decays_as_a_d_minus_l_c() {
        let mut c = controller(AntiWindup::BackCalculation { gain: 1.0 });
        let mut plant = LinearPlant::new();
        plant.x = [V3::new(0.3, -0.01, 0.05), V3::new(-0.2, 0.01, -0.1)];
        let r = Reference {
            angle: [0.2, -0.1],
            rate: [0.0; 2],
        };
        // x̂ starts at 0, so x̃[0] = x[0]; independently x̃[k] = (A_d − L C)ᵏ x̃[0].
        let c_row = SMatrix::<f64, 1, 3>::new(1.0, 0.0, 0.0);
        let error_map = [0, 1].map(|p| {
            let d = design(p);
            d.ad - d.l * c_row
        });
        let mut expected: [V3; 2] = plant.x;
        for k in 0..=300 {
            let est = c.estimates();
            for p in 0..2 {
                let e = plant.x[p] - V3::from_fn(|i, _| f64::from(est[p][i]));
                assert!(
                    (e - expected[p]).norm() < 1e-4,
                    "plane {p}, k {k}: {e} vs {}",
                    expected[p]
                );
                expected[p] = error_map[p] * expected[p];
            }
            let u = c.step(&r, &plant.measure()).u;
            plant.apply(u);
        }
        // And it really converged (ρ(A_d − L C) = 0.9, 0.9³⁰⁰ ≈ 2e-14).
        let est = c.estimates();
        for p in 0..2 {
            let e = plant.x[p] - V3::from_fn(|i, _| f64::from(est[p][i]));
            assert!(e.norm() < 1e-4, "{e}");
        }
        // ...and the loop tracks the reference (integral action).
        for _ in 0..3000 {
            let u = c.step(&r, &plant.measure()).u;
            plant.apply(u);
        }
        assert!((plant.x[0][0] - 0.2).abs() < 1e-3 && (plant.x[1][0] + 0.1).abs() < 1e-3);
    }

    /// Reference 0.5 rad in both planes, plant input blocked (it stays at 0) for `blocked`
    /// steps, then released for `free` steps. Returns the integrators at the end of the block
    /// and the horizontal angle history after release.
    fn blocked_then_released(aw: AntiWindup, blocked: usize, free: usize) -> ([f32; 2], Vec<f64>) {
        let mut c = controller(aw);
        let mut plant = LinearPlant::new();
        let r = Reference {
            angle: [0.5, 0.5],
            rate: [0.0; 2],
        };
        for _ in 0..blocked {
            let u = c.step(&r, &plant.measure()).u;
            assert!(u.iter().all(|v| v.abs() <= 1.0));
        }
        let wound = c.integrals();
        let mut y = Vec::new();
        for _ in 0..free {
            let u = c.step(&r, &plant.measure()).u;
            assert!(u.iter().all(|v| v.abs() <= 1.0));
            plant.apply(u);
            y.push(plant.x[0][0]);
        }
        (wound, y)
    }

    #[test]
    fn integrator_winds_up_without_anti_windup_only() {
        for steps in [1000, 2000] {
            let (free, _) = blocked_then_released(AntiWindup::None, steps, 0);
            // Plain integration of e = 0.5: x_a = 0.5·t, linear in t.
            let t = steps as f32 * DT as f32;
            for v in free {
                assert!((v - 0.5 * t).abs() < 1e-3 * t, "{v} vs {}", 0.5 * t);
            }
        }
        // Back-calculation (k_t = 1): bounded and settled (same at 10 s and 20 s), at the
        // analytic equilibrium: the observer settles at x̂ = (I − A_d + L C)⁻¹ B_d ū with ū = 1,
        // and x_a' = e + ū − u = 0 gives u = 1.5, so x_a = (1.5 + K x̂)/K_e.
        let bc = AntiWindup::BackCalculation { gain: 1.0 };
        let (a, _) = blocked_then_released(bc, 1000, 0);
        let (b, _) = blocked_then_released(bc, 2000, 0);
        let c_row = SMatrix::<f64, 1, 3>::new(1.0, 0.0, 0.0);
        for p in 0..2 {
            let d = design(p);
            let x_hat = (M3::identity() - d.ad + d.l * c_row).try_inverse().unwrap() * d.bd;
            let k = SMatrix::<f64, 1, 3>::new(d.k[0], d.k[1], d.k[2]);
            let x_a = (1.5 + (k * x_hat)[0]) / d.k_e;
            assert!(
                (f64::from(b[p]) - x_a).abs() < 1e-3,
                "plane {p}: {} vs {x_a}",
                b[p]
            );
            assert!((a[p] - b[p]).abs() < 1e-3, "{a:?} {b:?}");
        }
        // Clamping: bounded too.
        let (c, _) = blocked_then_released(AntiWindup::Clamping, 2000, 0);
        assert!(c.iter().all(|v| v.abs() < 1.0), "{c:?}");
    }

    fn settling_steps(y: &[f64], target: f64) -> usize {
        y.iter()
            .rposition(|v| (v - target).abs() > 0.05 * target.abs())
            .map_or(0, |i| i + 1)
    }

    #[test]
    fn recovery_after_saturation_is_faster_with_anti_windup() {
        let (_, y_none) = blocked_then_released(AntiWindup::None, 500, 3000);
        let (_, y_bc) = blocked_then_released(AntiWindup::BackCalculation { gain: 1.0 }, 500, 3000);
        let (st_none, st_bc) = (settling_steps(&y_none, 0.5), settling_steps(&y_bc, 0.5));
        let peak = |y: &[f64]| y.iter().copied().fold(f64::MIN, f64::max);
        assert!(st_bc < st_none, "settling {st_bc} vs {st_none}");
        assert!(st_bc < 3000, "never settled");
        assert!(
            peak(&y_bc) < peak(&y_none),
            "{} vs {}",
            peak(&y_bc),
            peak(&y_none)
        );
    }

    #[test]
    fn implausible_measurement_predicts_with_the_held_command_and_holds_the_integrator() {
        let mut c = controller(AntiWindup::BackCalculation { gain: 1.0 });
        let mut plant = LinearPlant::new();
        let r = Reference {
            angle: [0.3, 0.1],
            rate: [0.0; 2],
        };
        let mut last = [0.0; 2];
        for _ in 0..50 {
            last = c.step(&r, &plant.measure()).u;
            plant.apply(last);
        }
        for (plane, bad) in [(1, f32::NAN), (0, 1e30), (1, -1e3)] {
            let (est, ints) = (c.estimates(), c.integrals());
            let mut m = plant.measure();
            m.angle[plane] = bad;
            assert_eq!(c.step(&r, &m).u, last);
            let rejection = c.rejection().unwrap();
            assert_eq!(
                (rejection.quantity, rejection.axis),
                (Quantity::Angle, plane as u8)
            );
            assert_eq!(c.integrals(), ints);
            for p in 0..2 {
                let d = design(p);
                let expected =
                    d.ad * V3::from_fn(|i, _| f64::from(est[p][i])) + d.bd * f64::from(last[p]);
                let got = V3::from_fn(|i, _| f64::from(c.estimates()[p][i]));
                assert!((got - expected).norm() < 1e-5);
            }
            // The plant got the held command.
            plant.apply(last);
        }
        // A rejected reference with a good measurement: the loop stays closed on the last
        // plausible reference (the step of a twin given that reference), reported.
        let mut inf_ref = r;
        inf_ref.angle[0] = f32::INFINITY;
        let mut twin = c.clone();
        let m = plant.measure();
        let u = c.step(&inf_ref, &m).u;
        assert_eq!(u, twin.step(&r, &m).u);
        assert_eq!(c.rejection().unwrap().quantity, Quantity::ReferenceAngle);
        assert_eq!(
            (c.estimates(), c.integrals()),
            (twin.estimates(), twin.integrals())
        );
        plant.apply(u);
        // The loop carries on and still converges.
        for _ in 0..1000 {
            let u = c.step(&r, &plant.measure()).u;
            assert!(u.iter().all(|v| v.is_finite()));
            plant.apply(u);
        }
        assert_eq!(c.rejection(), None);
        assert!((plant.x[0][0] - 0.3).abs() < 1e-3 && (plant.x[1][0] - 0.1).abs() < 1e-3);
    }

    #[test]
    fn integral_action_is_clamped_to_its_bound() {
        // Blocked plant, no anti-windup: x_a grows at e = 0.5/s until K_e x_a reaches ±250.
        let cfg = DilqrConfig {
            anti_windup: AntiWindup::None,
            ..crate::test_papers::tras_dilqr([gains(&design(0)), gains(&design(1))])
        };
        let mut c = Dilqr::new(DT as f32, cfg).unwrap();
        let r = Reference {
            angle: [0.5, -0.5],
            rate: [0.0; 2],
        };
        // Vertical K_e ≈ 174: 250 after 2.9 s; horizontal K_e is smaller (slower), give 60 s.
        for _ in 0..6_000 {
            c.step(&r, &Measurement::default());
        }
        let x_a = c.integrals();
        for p in 0..2 {
            let action = x_a[p] * cfg.planes[p].k_e;
            let expected = if p == 0 { 250.0 } else { -250.0 };
            assert!((action - expected).abs() < 1e-2, "plane {p}: {action}");
        }
    }

    #[test]
    fn reset_restores_the_initial_behaviour() {
        let mut fresh = controller(AntiWindup::BackCalculation { gain: 1.0 });
        let mut used = fresh.clone();
        let r = Reference {
            angle: [0.8, 0.3],
            rate: [0.0; 2],
        };
        for _ in 0..300 {
            used.step(&r, &Measurement::default());
        }
        assert_ne!(used.integrals(), [0.0; 2]);
        used.reset();
        let m = Measurement {
            angle: [0.1, -0.05],
            rate: [0.0; 2],
        };
        for _ in 0..50 {
            assert_eq!(used.step(&r, &m), fresh.step(&r, &m));
        }
    }

    #[test]
    fn invalid_configuration_is_rejected() {
        let good = config(AntiWindup::BackCalculation { gain: 1.0 });
        assert_eq!(Dilqr::new(-0.01, good).err(), Some(ConfigError::Period));
        let mut bad = good;
        bad.planes[1].a_d[2][1] = f32::INFINITY;
        assert_eq!(Dilqr::new(0.01, bad).err(), Some(ConfigError::NonFinite));
        // dt·k_t·K_e ≥ 2 would make the back-calculation itself diverge.
        let k_e = good.planes[0].k_e;
        let fast = DilqrConfig {
            anti_windup: AntiWindup::BackCalculation {
                gain: 2.0 / (0.01 * k_e),
            },
            ..good
        };
        assert_eq!(
            Dilqr::new(0.01, fast).err(),
            Some(ConfigError::TrackingUnstable)
        );
    }

    fn any_plane() -> impl Strategy<Value = PlaneGains> {
        let v3 = || prop::array::uniform3(-2.0f32..2.0);
        (
            prop::array::uniform3(v3()),
            v3(),
            v3(),
            prop::array::uniform3(-50.0f32..50.0),
            0.0f32..200.0,
        )
            .prop_map(|(a_d, b_d, l, k, k_e)| PlaneGains {
                a_d,
                b_d,
                l,
                k,
                k_e,
            })
    }

    fn any_config() -> impl Strategy<Value = DilqrConfig> {
        use crate::test_support::{any_anti_windup, any_limits, any_plausibility};
        (
            prop_oneof![
                Just([gains(&design(0)), gains(&design(1))]),
                prop::array::uniform2(any_plane()),
            ],
            prop::array::uniform2(0.0f32..2.0),
            any_anti_windup(DT as f32, 200.0),
            prop::array::uniform2(any_limits(500.0)),
            any_plausibility(),
        )
            .prop_map(
                |(planes, limits, anti_windup, integral_limits, plausibility)| DilqrConfig {
                    planes,
                    limits: limits.map(Limits::symmetric),
                    anti_windup,
                    integral_limits,
                    plausibility,
                },
            )
    }

    /// Fuzz: any valid configuration (the paper's design or arbitrary gains, which may be
    /// unstable), any inputs (non-finite and huge included): never a panic, the command
    /// always finite and within the limits, the observers and integrators always finite,
    /// and a rejected step holds the last command.
    fn fuzz_steps<S: Finer<X>, X: Scalar>(
        config: DilqrConfig,
        inputs: &[(Reference, Measurement)],
    ) -> Result<(), TestCaseError> {
        let mut c = Dilqr::<S, X>::with_arithmetic(DT as f32, config).unwrap();
        crate::test_support::fuzz_controller(
            &mut c,
            &config.limits,
            (&config.plausibility, Inputs::ANGLES),
            inputs,
            |c| {
                c.estimates().iter().flatten().all(|v| v.is_finite())
                    && c.integrals().iter().enumerate().all(|(p, x_a)| {
                        // Within the bound up to the rounding of x_a = bound/K_e.
                        let action = x_a * config.planes[p].k_e;
                        x_a.is_finite()
                            && action.abs() <= config.integral_limits[p].hi() * (1.0 + 1e-5)
                    })
            },
        )
    }

    proptest! {
        #![proptest_config(crate::test_support::fuzz_config())]
        /// [`fuzz_steps`] in `f32`.
        #[test]
        fn fuzz_step(
            config in any_config(),
            inputs in prop::collection::vec(crate::test_support::any_inputs(), 1..12),
        ) {
            fuzz_steps::<f32, f32>(config, &inputs)?;
        }

        /// [`fuzz_steps`] in fixed point.
        #[test]
        fn fuzz_step_fixed(
            config in any_config(),
            inputs in prop::collection::vec(crate::test_support::any_inputs(), 1..12),
        ) {
            fuzz_steps::<Q12_20, Q6_26>(config, &inputs)?;
        }
    }
}
