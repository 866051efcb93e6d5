//! Whether a real square matrix is Hurwitz with a margin, on the board: no allocation, no
//! panics, `f64` (it runs between control periods, never in the control step).
//!
//! [`is_hurwitz`]`(a, margin)` decides whether every eigenvalue of `a` has a real part below
//! `−margin`, i.e. whether `a + margin·I` is Hurwitz:
//!
//! 1. shift by `margin·I` and scale by the largest absolute row sum `s` (`M = (A + σI)/s`: the
//!    eigenvalues are divided by a positive number, so the signs of their real parts stay,
//!    and every eigenvalue is at most 1 in modulus, so no coefficient below can overflow);
//! 2. the characteristic polynomial `det(λI − M) = λⁿ + c₁λⁿ⁻¹ + … + cₙ`
//!    ([`characteristic_polynomial`]: reduction to Hessenberg form by stabilised elementary
//!    similarity transforms, then La Budde's recursion; no square roots). Faddeev–LeVerrier
//!    was tried first and refused stable cross-coupled PID loops with a stiff derivative
//!    filter (`T_f` = 1 ms next to 0.25 s⁻¹ modes): its traces of matrix powers lose the small
//!    eigenvalues;
//! 3. the Routh–Hurwitz criterion: every coefficient and every entry of the first column of the
//!    Routh array strictly positive. A zero pivot (an eigenvalue on the shifted axis, or a
//!    pair symmetric about it) counts as not Hurwitz: the check errs towards refusing.
//!
//! Up to [`MAX_ORDER`] states; a larger matrix, or one with a NaN or infinite entry, is not
//! Hurwitz (refused).
//!
//! ```
//! use twinrotor_runtime::stability::is_hurwitz;
//!
//! // The companion matrix of (s + 1)(s + 2)(s + 3) = s³ + 6s² + 11s + 6.
//! let a = [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-6.0, -11.0, -6.0]];
//! assert!(is_hurwitz(&a, 0.0));
//! assert!(is_hurwitz(&a, 0.9)); // every real part below −0.9
//! assert!(!is_hurwitz(&a, 1.1)); // −1 is not below −1.1
//! // A rotation ±2j (undamped): never Hurwitz.
//! assert!(!is_hurwitz(&[[0.0, 2.0], [-2.0, 0.0]], 0.0));
//! ```

/// Most states [`is_hurwitz`] decides on (the FF+LQR+PID's closed loop has 6, the
/// cross-coupled PID's 12).
pub const MAX_ORDER: usize = 12;

/// `m[i][j]`, 0 outside the matrix (no indexing on the board).
fn at<const N: usize>(m: &[[f64; N]; N], i: usize, j: usize) -> f64 {
    m.get(i).and_then(|row| row.get(j)).copied().unwrap_or(0.0)
}

/// `m[i][j] = v` (nothing outside the matrix).
fn set<const N: usize>(m: &mut [[f64; N]; N], i: usize, j: usize, v: f64) {
    if let Some(slot) = m.get_mut(i).and_then(|row| row.get_mut(j)) {
        *slot = v;
    }
}

/// `m` reduced to upper Hessenberg form by stabilised elementary similarity transforms
/// (Gaussian elimination with partial pivoting, column by column; no square roots): the same
/// eigenvalues, zeros below the subdiagonal.
fn hessenberg<const N: usize>(mut m: [[f64; N]; N]) -> [[f64; N]; N] {
    for k in 0..N.saturating_sub(2) {
        // The largest entry of column k below the diagonal moves to row k + 1.
        let pivot_row = (k + 1..N)
            .map(|i| (i, at(&m, i, k).abs()))
            .fold((k + 1, -1.0), |best, x| if x.1 > best.1 { x } else { best })
            .0;
        if pivot_row != k + 1 && pivot_row < N {
            m.swap(pivot_row, k + 1);
            for row in m.iter_mut() {
                row.swap(pivot_row, k + 1);
            }
        }
        let pivot = at(&m, k + 1, k);
        if pivot == 0.0 {
            continue;
        }
        for i in k + 2..N {
            let f = at(&m, i, k) / pivot;
            if f == 0.0 {
                continue;
            }
            // Row i −= f · row k + 1 (zeroes m[i][k]) ...
            for j in 0..N {
                let v = at(&m, i, j) - f * at(&m, k + 1, j);
                set(&mut m, i, j, v);
            }
            set(&mut m, i, k, 0.0);
            // ... and column k + 1 += f · column i (the inverse transform on the right).
            for j in 0..N {
                let v = at(&m, j, k + 1) + f * at(&m, j, i);
                set(&mut m, j, k + 1, v);
            }
        }
    }
    m
}

/// The coefficients `[1, c₁, …, cₙ]` (zero-padded to [`MAX_ORDER`] + 1) of
/// `det(λI − m) = λⁿ + c₁λⁿ⁻¹ + … + cₙ`; `None` if `N > MAX_ORDER`. Computed on the upper
/// Hessenberg form `H` of `m` by La Budde's recursion over its leading principal submatrices,
/// `p₀ = 1`, `p_i = (λ − h_ii) p_{i−1} − Σ_{k=1}^{i−1} h_{i−k,i} (Π_{r=i−k+1}^{i} h_{r,r−1}) p_{i−k−1}`
/// (1-based), `det(λI − m) = p_n`: better conditioned than Faddeev–LeVerrier's traces of
/// matrix powers when the eigenvalues spread over decades (a stiff derivative filter).
///
/// ```
/// use twinrotor_runtime::stability::characteristic_polynomial;
///
/// // diag(−1, −2): (λ + 1)(λ + 2) = λ² + 3λ + 2.
/// let c = characteristic_polynomial(&[[-1.0, 0.0], [0.0, -2.0]]).unwrap();
/// assert_eq!(c[..3], [1.0, 3.0, 2.0]);
/// ```
pub fn characteristic_polynomial<const N: usize>(
    m: &[[f64; N]; N],
) -> Option<[f64; MAX_ORDER + 1]> {
    if N > MAX_ORDER {
        return None;
    }
    let h = hessenberg(*m);
    // polys[i]: p_i, ascending powers (p_i is monic of degree i).
    let mut polys = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
    if let Some(p0) = polys.first_mut().and_then(|p| p.first_mut()) {
        *p0 = 1.0;
    }
    for i in 1..=N {
        let d = at(&h, i - 1, i - 1);
        let previous = polys.get(i - 1).copied().unwrap_or_default();
        // (λ − h_ii) p_{i−1}.
        let mut p = [0.0; MAX_ORDER + 1];
        for (power, slot) in p.iter_mut().enumerate() {
            let shifted = power
                .checked_sub(1)
                .and_then(|q| previous.get(q))
                .copied()
                .unwrap_or(0.0);
            *slot = shifted - d * previous.get(power).copied().unwrap_or(0.0);
        }
        // − Σ_k h_{i−k,i} (β_i … β_{i−k+1}) p_{i−k−1}  (0-based rows below).
        let mut beta = 1.0;
        for k in 1..i {
            let r = i - k; // 0-based row of the subdiagonal entry β
            beta *= at(&h, r, r - 1);
            let weight = at(&h, r - 1, i - 1) * beta;
            if weight == 0.0 {
                continue;
            }
            let lower = polys.get(r - 1).copied().unwrap_or_default();
            for (slot, &q) in p.iter_mut().zip(lower.iter()) {
                *slot -= weight * q;
            }
        }
        if let Some(slot) = polys.get_mut(i) {
            *slot = p;
        }
    }
    let p_n = polys.get(N).copied().unwrap_or_default();
    // Descending: [1, c₁, …, cₙ] = p_n's coefficients from λⁿ down.
    let mut coefficients = [0.0; MAX_ORDER + 1];
    for (k, slot) in coefficients.iter_mut().enumerate().take(N + 1) {
        *slot = p_n.get(N - k).copied().unwrap_or(0.0);
    }
    Some(coefficients)
}

/// Routh–Hurwitz on `λⁿ + c₁λⁿ⁻¹ + … + cₙ` given as `[1, c₁, …, cₙ]` (`n` = `degree`): every
/// root has a negative real part. Strict: a zero coefficient or pivot is `false`.
///
/// ```
/// use twinrotor_runtime::stability::routh_hurwitz;
///
/// assert!(routh_hurwitz(&[1.0, 6.0, 11.0, 6.0], 3)); // (s + 1)(s + 2)(s + 3)
/// assert!(!routh_hurwitz(&[1.0, 1.0, 4.0, 30.0], 3)); // (s + 5)(s² − 4s + 6)
/// assert!(!routh_hurwitz(&[1.0, 0.0, 4.0], 2)); // s² + 4: roots ±2j
/// ```
pub fn routh_hurwitz(coefficients: &[f64], degree: usize) -> bool {
    const ROW: usize = MAX_ORDER / 2 + 1;
    let Some(c) = coefficients.get(..=degree) else {
        return false;
    };
    if degree > MAX_ORDER || !c.iter().all(|&x| x.is_finite() && x > 0.0) {
        return false;
    }
    // The first two rows: c₀, c₂, c₄, … and c₁, c₃, c₅, … (zero-padded).
    let mut upper = [0.0; ROW];
    let mut lower = [0.0; ROW];
    for (slot, &x) in upper.iter_mut().zip(c.iter().step_by(2)) {
        *slot = x;
    }
    for (slot, &x) in lower.iter_mut().zip(c.iter().skip(1).step_by(2)) {
        *slot = x;
    }
    // Rows 2 … n: each from the two above; its first entry is the next pivot.
    for _ in 1..degree {
        let (a0, b0) = (upper.first().copied(), lower.first().copied());
        let (Some(a0), Some(b0)) = (a0, b0) else {
            return false;
        };
        if !(b0.is_finite() && b0 > 0.0) {
            return false;
        }
        let mut next = [0.0; ROW];
        for ((slot, &a), &b) in next
            .iter_mut()
            .zip(upper.iter().skip(1))
            .zip(lower.iter().skip(1))
        {
            *slot = a - a0 / b0 * b;
        }
        upper = lower;
        lower = next;
    }
    lower
        .first()
        .is_some_and(|&pivot| pivot.is_finite() && pivot > 0.0)
}

/// Every eigenvalue of `a` has a real part below `−margin` (see the module docs); `false` for
/// a matrix of more than [`MAX_ORDER`] states, a NaN or infinite entry or margin.
pub fn is_hurwitz<const N: usize>(a: &[[f64; N]; N], margin: f64) -> bool {
    if N == 0 {
        return true;
    }
    if !margin.is_finite() || !a.iter().flatten().all(|x| x.is_finite()) {
        return false;
    }
    let mut shifted = *a;
    for (i, row) in shifted.iter_mut().enumerate() {
        if let Some(diagonal) = row.get_mut(i) {
            *diagonal += margin;
        }
    }
    let scale = shifted
        .iter()
        .map(|row| row.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if !(scale.is_finite() && scale > 0.0) {
        // A + σI = 0: every eigenvalue at exactly −margin, not below it.
        return false;
    }
    for x in shifted.iter_mut().flatten() {
        *x /= scale;
    }
    characteristic_polynomial(&shifted).is_some_and(|c| routh_hurwitz(&c, N))
}

/// The linear model the FF+LQR+PID's gain is designed on, carried by the board to check a new
/// gain: the TRMS linearised at `θ = ψ = 0` with the hover input (`ẋ = A x + B u`, `x = [θ, ψ,
/// θ̇, ψ̇]`, `u = [u_p, u_y]` in V), exactly the model `twinrotor-sim design lqr` designs on
/// (`twinrotor_rig::trms_hover_linearisation`; `twinrotor_rig::Rig::lqr_model` builds this
/// from a rig file, the firmware's build script generates it as a constant).
///
/// The closed loop it checks ([`Self::closed_loop`]) is the design's, with the integral states
/// `w = ∫[θ − θ_d, ψ − ψ_d]` of the controller at a fixed reference (`twinrotor_core::lqr`:
/// `u = K_PD (x_d − x) + K_I ∫(x_d − x) + u_ff`, the feed-forward balancing gravity at the
/// linearisation point):
///
/// ```text
/// ż = [A − B K_PD   −B K_I] z,     z = [x − x_d; w]   (6 × 6, = A_aug − B_aug K of the design)
///     [C            0     ]        C = [I₂ 0]
/// ```
///
/// ```
/// use twinrotor_runtime::stability::LqrModel;
///
/// let rig = twinrotor_rig::papers::taskin();
/// let model = rig.lqr_model()?;
/// let k = rig.lqr_config()?.k;
/// assert!(model.is_stable(&k)); // the paper's gain (a.14)
/// let mut weak = k;
/// weak[0][0] = 0.0; // no pitch angle feedback: the pitch integrator alone
/// assert!(!model.is_stable(&weak));
/// # Ok::<(), twinrotor_rig::RigError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct LqrModel {
    /// `A` (`∂ẋ/∂x` at the hover point), rows and columns `[θ, ψ, θ̇, ψ̇]`.
    pub a: [[f64; 4]; 4],
    /// `B` (`∂ẋ/∂u`), rows `[θ, ψ, θ̇, ψ̇]`, columns `[u_p, u_y]`, per V.
    pub b: [[f64; 2]; 4],
    /// Every closed-loop eigenvalue's real part must be below `−margin`, 1/s
    /// ([`Self::MARGIN`] from a rig).
    pub margin: f64,
}

impl LqrModel {
    /// The stability margin of a model built from a rig, 1/s: every closed-loop eigenvalue's
    /// real part below −0.05 s⁻¹ (no mode slower than a 20 s time constant; the paper rig's
    /// slowest, −0.55 s⁻¹, is eleven times faster). It keeps a gain that leaves a mode on,
    /// or within rounding of, the imaginary axis from being taken for stable.
    pub const MARGIN: f64 = 0.05;

    /// The closed loop `A_aug − B_aug K` of the gain `k` (`twinrotor_core::lqr::LqrPidConfig::k`,
    /// columns `[θ, ψ, θ̇, ψ̇, ∫θ, ∫ψ]`), state `[θ, ψ, θ̇, ψ̇, ∫θ, ∫ψ]` (deviations from the
    /// reference).
    pub fn closed_loop(&self, k: &[[f32; 6]; 2]) -> [[f64; 6]; 6] {
        let b = |i: usize, r: usize| self.b.get(i).and_then(|row| row.get(r)).copied();
        let k = |r: usize, j: usize| k.get(r).and_then(|row| row.get(j)).copied();
        core::array::from_fn(|i| {
            core::array::from_fn(|j| {
                if i < 4 {
                    let plant = if j < 4 { at(&self.a, i, j) } else { 0.0 };
                    // (B K)_ij = Σ_r B_ir K_rj.
                    let feedback: f64 = (0..2)
                        .map(|r| b(i, r).unwrap_or(0.0) * f64::from(k(r, j).unwrap_or(0.0)))
                        .sum();
                    plant - feedback
                } else if j + 4 == i {
                    // ∫θ' = θ, ∫ψ' = ψ.
                    1.0
                } else {
                    0.0
                }
            })
        })
    }

    /// The closed loop of `k` is Hurwitz with [`Self::margin`] ([`is_hurwitz`]).
    pub fn is_stable(&self, k: &[[f32; 6]; 2]) -> bool {
        is_hurwitz(&self.closed_loop(k), self.margin)
    }
}

/// `m[i][j] += v` (nothing outside the matrix).
fn add<const N: usize>(m: &mut [[f64; N]; N], i: usize, j: usize, v: f64) {
    if let Some(slot) = m.get_mut(i).and_then(|row| row.get_mut(j)) {
        *slot += v;
    }
}

/// The linear model the cross-coupled PID's gains are checked on: the TRAS linearised at rest
/// (`ẋ = A x + B u` at `x = 0`, `u = 0`; states `[α_h, S_h, I_h ω_h, α_v, S_v, I_v ω_v]`,
/// inputs `[u_h, u_v]` in command units; `twinrotor_rig::tras_rest_linearisation`, the model
/// of the DILQRC's `model = "linearised"`). `twinrotor_rig::Rig::ccpid_model` builds it from a
/// rig file; the firmware's build script generates it as a constant.
///
/// The closed loop ([`Self::closed_loop`]) is the controller's law
/// (`twinrotor_core::pid`) in continuous time at a fixed reference, per output `i` (axis order
/// `[horizontal, vertical]`, `y = [α_h, α_v]`, `j` the other axis):
///
/// ```text
/// u_i  = −kp_own_i y_i − kp_cross_i y_j + I_i − D_own_i − D_cross_i
/// I_i' = −ki_own_i y_i − ki_cross_i y_j                                (one integrator per output)
/// D    = kd (y − q)/T_f,  q' = (y − q)/T_f                              (D = kd·s/(1 + s T_f)·y)
/// ```
///
/// 12 states: `[x (6), I_h, I_v, q_own_h, q_cross_h, q_own_v, q_cross_v]`. A path with
/// `T_f = 0` has the unfiltered derivative `D = kd ẏ = kd (A x)_y` (the angles' rows of `B`
/// are zero), and its `q` is left decoupled, `q' = −(1 + margin) q`, so that it neither adds
/// nor hides an unstable mode. Anti-windup and the output limits act only off the linear
/// regime: not in this model.
///
/// ```
/// let rig = twinrotor_rig::papers::inteco();
/// let model = rig.ccpid_model()?;
/// let c = rig.ccpid_config()?;
/// assert!(model.is_stable(&c.own, &c.cross)); // the rig file's gains
/// let mut own = c.own;
/// own[0].kd = 0.0; // no azimuth damping
/// assert!(!model.is_stable(&own, &c.cross));
/// # Ok::<(), twinrotor_rig::RigError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct CcpidModel {
    /// `A` (`∂ẋ/∂x` at rest), rows and columns `[α_h, S_h, I_h ω_h, α_v, S_v, I_v ω_v]`.
    pub a: [[f64; 6]; 6],
    /// `B` (`∂ẋ/∂u`), columns `[u_h, u_v]`.
    pub b: [[f64; 2]; 6],
    /// Every closed-loop eigenvalue's real part must be below `−margin`, 1/s
    /// ([`Self::MARGIN`] from a rig).
    pub margin: f64,
}

impl CcpidModel {
    /// The stability margin of a model built from a rig, 1/s (as [`LqrModel::MARGIN`]: no
    /// mode slower than a 20 s time constant; the paper rig's gains have −0.25 s⁻¹ at the
    /// slowest).
    pub const MARGIN: f64 = 0.05;

    /// The state index of each output's measured angle: `α_h`, `α_v`.
    const ANGLE: [usize; 2] = [0, 3];

    /// The 12-state closed loop of the gains `own`, `cross` (see the type's docs).
    pub fn closed_loop(
        &self,
        own: &[twinrotor_core::pid::PidGains; 2],
        cross: &[twinrotor_core::pid::PidGains; 2],
    ) -> [[f64; 12]; 12] {
        let mut m = [[0.0; 12]; 12];
        for (i, row) in self.a.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                add(&mut m, i, j, v);
            }
        }
        for (i, ((own, cross), &y_i)) in own.iter().zip(cross).zip(&Self::ANGLE).enumerate() {
            let y_j = Self::ANGLE
                .iter()
                .copied()
                .find(|&y| y != y_i)
                .unwrap_or(y_i);
            // u_i as a row over the closed loop's states.
            let mut u = [0.0; 12];
            let mut put = |j: usize, v: f64| {
                if let Some(slot) = u.get_mut(j) {
                    *slot += v;
                }
            };
            put(6 + i, 1.0);
            for (path, (g, y)) in [(own, y_i), (cross, y_j)].into_iter().enumerate() {
                let (kp, ki, kd, tf) = (
                    f64::from(g.kp),
                    f64::from(g.ki),
                    f64::from(g.kd),
                    f64::from(g.tf),
                );
                let q = 8 + 2 * i + path;
                put(y, -kp);
                add(&mut m, 6 + i, y, -ki);
                if tf > 0.0 {
                    add(&mut m, q, y, 1.0 / tf);
                    add(&mut m, q, q, -1.0 / tf);
                    put(y, -kd / tf);
                    put(q, kd / tf);
                } else {
                    // D = kd ẏ = kd Σ_k A_yk x_k.
                    if let Some(row) = self.a.get(y) {
                        for (k, &a) in row.iter().enumerate() {
                            put(k, -kd * a);
                        }
                    }
                    add(&mut m, q, q, -(1.0 + self.margin.abs()));
                }
            }
            // ẋ += B[:, i] u_i.
            for (r, b) in self.b.iter().enumerate() {
                let b_ri = b.get(i).copied().unwrap_or(0.0);
                for (j, &v) in u.iter().enumerate() {
                    add(&mut m, r, j, b_ri * v);
                }
            }
        }
        m
    }

    /// The closed loop of `own`, `cross` is Hurwitz with [`Self::margin`] ([`is_hurwitz`]).
    pub fn is_stable(
        &self,
        own: &[twinrotor_core::pid::PidGains; 2],
        cross: &[twinrotor_core::pid::PidGains; 2],
    ) -> bool {
        is_hurwitz(&self.closed_loop(own, cross), self.margin)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    extern crate std;

    use super::*;
    use twinrotor_core::pid::PidGains;

    #[test]
    fn diagonal_matrices_follow_their_diagonal() {
        assert!(is_hurwitz(&[[-1.0, 0.0], [0.0, -2.0]], 0.0));
        assert!(is_hurwitz(&[[-1.0, 0.0], [0.0, -2.0]], 0.99));
        assert!(!is_hurwitz(&[[-1.0, 0.0], [0.0, -2.0]], 1.01));
        assert!(!is_hurwitz(&[[-1.0, 0.0], [0.0, 0.5]], 0.0));
        assert!(
            !is_hurwitz(&[[-1.0, 0.0], [0.0, 0.0]], 0.0),
            "a zero eigenvalue"
        );
        assert!(!is_hurwitz(&[[0.0; 3]; 3], 0.0));
        let d: [[f64; 6]; 6] = core::array::from_fn(|i| {
            core::array::from_fn(|j| if i == j { -(i as f64) - 0.5 } else { 0.0 })
        });
        assert!(is_hurwitz(&d, 0.4) && !is_hurwitz(&d, 0.6));
    }

    /// The companion matrix of `Π (s + rᵢ)`.
    fn companion<const N: usize>(roots: [f64; N]) -> [[f64; N]; N] {
        // Coefficients of the product, highest power first.
        let mut p = [0.0; 13];
        p[0] = 1.0;
        for (n, r) in roots.iter().enumerate() {
            for k in (1..=n + 1).rev() {
                p[k] += r * p[k - 1];
            }
        }
        core::array::from_fn(|i| {
            core::array::from_fn(|j| {
                if i + 1 < N {
                    if j == i + 1 { 1.0 } else { 0.0 }
                } else {
                    -p[N - j]
                }
            })
        })
    }

    #[test]
    fn companion_matrices_of_known_roots() {
        let a = companion([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let c = characteristic_polynomial(&a).unwrap();
        // (s+1)…(s+6) = s⁶ + 21s⁵ + 175s⁴ + 735s³ + 1624s² + 1764s + 720.
        let expected = [1.0, 21.0, 175.0, 735.0, 1624.0, 1764.0, 720.0];
        for (got, want) in c.iter().zip(expected) {
            assert!((got - want).abs() < 1e-9 * want, "{c:?}");
        }
        assert!(is_hurwitz(&a, 0.0) && is_hurwitz(&a, 0.9) && !is_hurwitz(&a, 1.1));
        // One root in the right half plane: (s − 0.1)(s+2)(s+3)(s+4).
        assert!(!is_hurwitz(&companion([-0.1, 2.0, 3.0, 4.0]), 0.0));
        let eight = companion([1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5]);
        assert!(is_hurwitz(&eight, 0.5) && !is_hurwitz(&eight, 1.5));
        // Twelve states (the largest decided), roots over four decades: 0.25 … 1000.
        let stiff = companion([
            0.25, 0.4, 0.5, 1.0, 2.0, 3.5, 5.0, 20.0, 20.5, 50.0, 200.0, 1000.0,
        ]);
        assert!(is_hurwitz(&stiff, 0.0) && is_hurwitz(&stiff, 0.2) && !is_hurwitz(&stiff, 0.3));
        let mut unstable = stiff;
        unstable[11][0] = -unstable[11][0]; // the constant term's sign: a positive real root
        assert!(!is_hurwitz(&unstable, 0.0));
    }

    #[test]
    fn rotation_blocks() {
        // [σ ω; −ω σ]: eigenvalues σ ± jω.
        let block = |s: f64, w: f64| [[s, w], [-w, s]];
        assert!(is_hurwitz(&block(-0.5, 10.0), 0.0));
        assert!(is_hurwitz(&block(-0.5, 10.0), 0.4));
        assert!(!is_hurwitz(&block(-0.5, 10.0), 0.6));
        assert!(!is_hurwitz(&block(0.0, 3.0), 0.0), "marginal: ±3j");
        assert!(!is_hurwitz(&block(0.01, 3.0), 0.0));
        // Two blocks, one slightly unstable, coupled above the diagonal (block triangular).
        let mut a = [[0.0; 4]; 4];
        for (i, row) in block(-1.0, 2.0).iter().enumerate() {
            a[i][..2].copy_from_slice(row);
        }
        for (i, row) in block(0.05, 7.0).iter().enumerate() {
            a[i + 2][2..].copy_from_slice(row);
        }
        a[0][3] = 5.0;
        assert!(!is_hurwitz(&a, 0.0));
        a[2][2] = -0.05;
        a[3][3] = -0.05;
        assert!(is_hurwitz(&a, 0.0) && !is_hurwitz(&a, 0.06));
    }

    #[test]
    fn what_is_never_decided_is_refused() {
        assert!(!is_hurwitz(&[[f64::NAN]], 0.0));
        assert!(!is_hurwitz(&[[-1.0]], f64::INFINITY));
        assert!(
            !is_hurwitz(&[[-1.0; 13]; 13], 0.0),
            "more than MAX_ORDER states"
        );
        assert!(characteristic_polynomial(&[[0.0; 13]; 13]).is_none());
        assert!(!routh_hurwitz(&[1.0, 2.0], 3), "too few coefficients");
        assert!(is_hurwitz::<0>(&[], 0.0));
        assert!(is_hurwitz(&[[-1e-6]], 0.0) && is_hurwitz(&[[-1e6]], 0.0));
    }

    /// The Taskin rig's design model (`twinrotor_rig::Rig::lqr_model`), as this crate's type
    /// (the rig crate links another build of this crate).
    pub(crate) fn paper_model() -> LqrModel {
        let m = twinrotor_rig::papers::taskin().lqr_model().unwrap();
        LqrModel {
            a: m.a,
            b: m.b,
            margin: m.margin,
        }
    }

    /// The INTECO rig's model at rest (`twinrotor_rig::Rig::ccpid_model`), as this crate's
    /// type.
    pub(crate) fn paper_ccpid_model() -> CcpidModel {
        let m = twinrotor_rig::papers::inteco().ccpid_model().unwrap();
        CcpidModel {
            a: m.a,
            b: m.b,
            margin: m.margin,
        }
    }

    /// The cross-coupled PID's closed loop built independently (nalgebra, by blocks:
    /// `[A + B K_x, B K_I, B K_q; −K_i C, 0, 0; F C, 0, −diag(1/T_f)]`), every `T_f > 0`.
    fn ccpid_loop_by_blocks(
        model: &CcpidModel,
        own: &[PidGains; 2],
        cross: &[PidGains; 2],
    ) -> nalgebra::DMatrix<f64> {
        use nalgebra::DMatrix;
        let a = DMatrix::from_fn(6, 6, |i, j| model.a[i][j]);
        let b = DMatrix::from_fn(6, 2, |i, j| model.b[i][j]);
        // Paths in state order: own_h, cross_h, own_v, cross_v; each reads one angle.
        let paths = [
            (0, own[0], 0),
            (0, cross[0], 3),
            (1, own[1], 3),
            (1, cross[1], 0),
        ];
        let c = DMatrix::from_fn(4, 6, |p, j| if paths[p].2 == j { 1.0 } else { 0.0 });
        let g = |p: usize| paths[p].1;
        let w = |p: usize| f64::from(g(p).kd) / f64::from(g(p).tf);
        // u = K_x x + I + K_q q with K_x = −Σ (kp + kd/T_f) C_p, K_q = kd/T_f.
        let k_x = DMatrix::from_fn(2, 6, |i, j| {
            (0..4)
                .filter(|&p| paths[p].0 == i)
                .map(|p| -(f64::from(g(p).kp) + w(p)) * c[(p, j)])
                .sum()
        });
        let k_q = DMatrix::from_fn(2, 4, |i, p| if paths[p].0 == i { w(p) } else { 0.0 });
        let k_i = DMatrix::from_fn(2, 6, |i, j| {
            (0..4)
                .filter(|&p| paths[p].0 == i)
                .map(|p| f64::from(g(p).ki) * c[(p, j)])
                .sum()
        });
        let f = DMatrix::from_fn(4, 4, |p, q| {
            if p == q {
                1.0 / f64::from(g(p).tf)
            } else {
                0.0
            }
        });
        let mut m = DMatrix::zeros(12, 12);
        m.view_mut((0, 0), (6, 6)).copy_from(&(&a + &b * &k_x));
        m.view_mut((0, 6), (6, 2)).copy_from(&b);
        m.view_mut((0, 8), (6, 4)).copy_from(&(&b * &k_q));
        m.view_mut((6, 0), (2, 6)).copy_from(&(-&k_i));
        m.view_mut((8, 0), (4, 6)).copy_from(&(&f * &c));
        m.view_mut((8, 8), (4, 4)).copy_from(&(-&f));
        m
    }

    fn abscissa_of(m: &nalgebra::DMatrix<f64>) -> f64 {
        m.complex_eigenvalues()
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The rig file's cross-coupled PID gains close the TRAS's model at rest stably; the
    /// board's closed loop is the one built by blocks.
    #[test]
    fn the_paper_rigs_ccpid_gains_are_stable() {
        let model = paper_ccpid_model();
        let c = twinrotor_rig::papers::inteco_ccpid();
        let ours = model.closed_loop(&c.own, &c.cross);
        let blocks = ccpid_loop_by_blocks(&model, &c.own, &c.cross);
        for i in 0..12 {
            for j in 0..12 {
                assert!((ours[i][j] - blocks[(i, j)]).abs() < 1e-9, "({i}, {j})");
            }
        }
        let mut eig: std::vec::Vec<_> = blocks.complex_eigenvalues().iter().copied().collect();
        eig.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
        std::println!("CCPID closed-loop eigenvalues: {eig:.4?}");
        let slowest = abscissa_of(&blocks);
        assert!((slowest + 0.2494).abs() < 1e-3, "{slowest}");
        assert!(model.is_stable(&c.own, &c.cross));
        assert!(is_hurwitz(&ours, 0.24) && !is_hurwitz(&ours, 0.26));
    }

    /// Every one of the 16 gains swept over its range (0 … 4× the rig's value), the others at
    /// the rig's: the 12-state check agrees with nalgebra's eigenvalues away from the
    /// boundary, with and without the margin (the conditioning at 12 states on a stiff loop:
    /// Faddeev–LeVerrier failed this test at `own0.tf` = 1 ms).
    #[test]
    fn the_ccpid_check_agrees_with_nalgebra_over_each_range() {
        let model = paper_ccpid_model();
        let c = twinrotor_rig::papers::inteco_ccpid();
        let mut unstable = 0;
        for gain in 0..16 {
            for n in 0..=200 {
                let (mut own, mut cross) = (c.own, c.cross);
                let path = match gain / 4 {
                    0 => &mut own[0],
                    1 => &mut own[1],
                    2 => &mut cross[0],
                    _ => &mut cross[1],
                };
                let slot = match gain % 4 {
                    0 => &mut path.kp,
                    1 => &mut path.ki,
                    2 => &mut path.kd,
                    _ => &mut path.tf,
                };
                *slot *= 4.0 * n as f32 / 200.0;
                let ours = model.closed_loop(&own, &cross);
                let m = nalgebra::DMatrix::from_fn(12, 12, |i, j| ours[i][j]);
                let x = abscissa_of(&m);
                for margin in [0.0, model.margin] {
                    if (x + margin).abs() < 1e-6 {
                        continue;
                    }
                    assert_eq!(is_hurwitz(&ours, margin), x < -margin, "{gain} {n} {x}");
                }
                unstable += usize::from(x >= 0.0);
            }
        }
        assert!(unstable > 0, "the sweep reaches unstable gains");
    }

    /// The paper rig's own gain (a.14) closes its design model stably: the eigenvalues by
    /// nalgebra, and the check with and without the margin.
    #[test]
    fn the_paper_rigs_gain_is_stable() {
        let model = paper_model();
        let k = twinrotor_rig::papers::taskin_lqr().k;
        let a = model.closed_loop(&k);
        let m = nalgebra::DMatrix::from_fn(6, 6, |i, j| a[i][j]);
        let mut eig: std::vec::Vec<_> = m.complex_eigenvalues().iter().copied().collect();
        eig.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
        // −25.70, −11.53, −1.181, −0.638 ± 0.265j, −0.555 (1/s).
        let expected = [
            (-25.7036, 0.0),
            (-11.5252, 0.0),
            (-1.18145, 0.0),
            (-0.63809, -0.26520),
            (-0.63809, 0.26520),
            (-0.55451, 0.0),
        ];
        for (got, (re, im)) in eig.iter().zip(expected) {
            assert!(
                (got.re - re).abs() < 1e-4 && (got.im - im).abs() < 1e-4,
                "{eig:?}"
            );
        }
        assert!(model.is_stable(&k));
        assert!(is_hurwitz(&a, 0.55) && !is_hurwitz(&a, 0.56));
        // The integral states are the design's: ∫θ' = θ, ∫ψ' = ψ, the plant's rows A − B K.
        assert_eq!((a[4][0], a[5][1], a[4][4]), (1.0, 1.0, 0.0));
        let bk00 = model.b[2][0] * f64::from(k[0][0]) + model.b[2][1] * f64::from(k[1][0]);
        assert!((a[2][0] - (model.a[2][0] - bk00)).abs() < 1e-12);
    }

    mod against_nalgebra {
        use super::super::*;
        use nalgebra::DMatrix;
        use proptest::prelude::*;

        /// The largest real part of `a`'s eigenvalues (nalgebra's Schur decomposition).
        fn abscissa<const N: usize>(a: &[[f64; N]; N]) -> f64 {
            let m = DMatrix::from_fn(N, N, |i, j| a[i][j]);
            m.complex_eigenvalues()
                .iter()
                .map(|l| l.re)
                .fold(f64::NEG_INFINITY, f64::max)
        }

        /// A random matrix `shift·I + G` with entries of `G` in `[−scale, scale]`: about half
        /// stable, half not, over the shifts drawn.
        fn matrix<const N: usize>() -> impl Strategy<Value = [[f64; N]; N]> {
            (
                proptest::array::uniform::<_, N>(proptest::array::uniform::<_, N>(-1.0..1.0f64)),
                -3.0..1.0f64,
                prop_oneof![Just(1.0), Just(30.0), Just(0.05)],
            )
                .prop_map(|(g, shift, scale)| {
                    core::array::from_fn(|i| {
                        core::array::from_fn(|j| {
                            scale * (g[i][j] + if i == j { shift } else { 0.0 })
                        })
                    })
                })
        }

        fn agrees<const N: usize>(a: [[f64; N]; N], margin: f64) -> Result<(), TestCaseError> {
            let x = abscissa(&a);
            // Away from the boundary (relative to the matrix's size), the two must agree.
            let size = a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            prop_assume!((x + margin).abs() > 1e-6 * size.max(margin));
            prop_assert_eq!(is_hurwitz(&a, margin), x < -margin, "abscissa {}", x);
            Ok(())
        }

        proptest! {
            #![proptest_config(ProptestConfig::with_cases(2000))]

            #[test]
            fn four_states(a in matrix::<4>(), margin in prop_oneof![Just(0.0), 0.0..0.5f64]) {
                agrees(a, margin)?;
            }

            #[test]
            fn six_states(a in matrix::<6>(), margin in prop_oneof![Just(0.0), 0.0..0.5f64]) {
                agrees(a, margin)?;
            }

            #[test]
            fn eight_states(a in matrix::<8>(), margin in prop_oneof![Just(0.0), 0.0..0.5f64]) {
                agrees(a, margin)?;
            }

            #[test]
            fn twelve_states(a in matrix::<12>(), margin in prop_oneof![Just(0.0), 0.0..0.5f64]) {
                agrees(a, margin)?;
            }
        }
    }
}
