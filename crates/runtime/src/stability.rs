//! Whether a real square matrix is Hurwitz with a margin, on the board: no allocation, no
//! panics, `f64` (it runs between control periods, never in the control step).
//!
//! [`is_hurwitz`]`(a, margin)` decides whether every eigenvalue of `a` has a real part below
//! `−margin`, i.e. whether `a + margin·I` is Hurwitz:
//!
//! 1. shift by `margin·I` and scale by the largest absolute row sum `s` (`M = (A + σI)/s`: the
//!    eigenvalues are divided by a positive number, so the signs of their real parts stay,
//!    and the coefficients below stay of order one);
//! 2. the characteristic polynomial `det(λI − M) = λⁿ + c₁λⁿ⁻¹ + … + cₙ` by Faddeev–LeVerrier
//!    (`M₁ = I`, `c_k = −tr(M M_k)/k`, `M_{k+1} = M M_k + c_k I`);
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

/// Most states [`is_hurwitz`] decides on (the FF+LQR+PID's closed loop has 6).
pub const MAX_ORDER: usize = 8;

/// `m[i][j]`, 0 outside the matrix (no indexing on the board).
fn at<const N: usize>(m: &[[f64; N]; N], i: usize, j: usize) -> f64 {
    m.get(i).and_then(|row| row.get(j)).copied().unwrap_or(0.0)
}

/// `a · b`.
fn product<const N: usize>(a: &[[f64; N]; N], b: &[[f64; N]; N]) -> [[f64; N]; N] {
    let mut out = [[0.0; N]; N];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, slot) in row.iter_mut().enumerate() {
            *slot = (0..N).map(|k| at(a, i, k) * at(b, k, j)).sum();
        }
    }
    out
}

/// The coefficients `[1, c₁, …, cₙ]` (zero-padded to [`MAX_ORDER`] + 1) of
/// `det(λI − m) = λⁿ + c₁λⁿ⁻¹ + … + cₙ`, by Faddeev–LeVerrier; `None` if `N > MAX_ORDER`.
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
    let mut coefficients = [0.0; MAX_ORDER + 1];
    let identity: [[f64; N]; N] =
        core::array::from_fn(|i| core::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }));
    // M_k, starting at M_1 = I.
    let mut m_k = identity;
    // The divisor k of c_k as f64, counted up (N ≤ MAX_ORDER: exact).
    let mut k = 0.0;
    for (step, coefficient) in coefficients.iter_mut().enumerate() {
        if step == 0 {
            *coefficient = 1.0;
            continue;
        }
        if step > N {
            break;
        }
        k += 1.0;
        let am = product(m, &m_k);
        let trace: f64 = (0..N).map(|i| at(&am, i, i)).sum();
        let c = -trace / k;
        *coefficient = c;
        // M_{k+1} = A M_k + c_k I.
        m_k = am;
        for (i, row) in m_k.iter_mut().enumerate() {
            if let Some(diagonal) = row.get_mut(i) {
                *diagonal += c;
            }
        }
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
        // The zero matrix (all eigenvalues at −margin… shifted to 0): not below the margin.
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

#[cfg(test)]
pub(crate) mod tests {
    extern crate std;

    use super::*;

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
        let mut p = [0.0; 9];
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
        // Eight states (the largest decided).
        let eight = companion([1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5]);
        assert!(is_hurwitz(&eight, 0.5) && !is_hurwitz(&eight, 1.5));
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
            !is_hurwitz(&[[-1.0; 9]; 9], 0.0),
            "more than MAX_ORDER states"
        );
        assert!(characteristic_polynomial(&[[0.0; 9]; 9]).is_none());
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
        }
    }
}
