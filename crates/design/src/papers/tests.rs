//! The paper designs against the papers' numbers and against independent computations
//! (symmetric root locus, Kalman's return-difference inequality, Taylor series).

use nalgebra::{Complex, DMatrix};
use twinrotor_plant::{TrasPlane, linearise};

use super::*;
use crate::linalg::pole_set_distance;

/// (a.14) is printed to 3 significant digits; the brief asks for 0.5 % per element.
#[test]
fn taskin_gain_matches_a14() {
    let design = taskin_lqr().unwrap();
    // (a.14) as printed: the Taskin rig's `[lqr] k`.
    let a14 = papers::taskin().lqr.unwrap().k;
    let mut max_relative: f64 = 0.0;
    for (ours, paper) in design.k.iter().flatten().zip(a14.iter().flatten()) {
        let relative = (ours - paper).abs() / paper.abs();
        max_relative = max_relative.max(relative);
        assert!(
            relative < 5e-3,
            "K = {:?}: {ours} vs (a.14) {paper}",
            design.k
        );
    }
    println!("Taskin K = {:.4?}", design.k);
    println!(
        "max relative difference from (a.14): {:.3} %",
        100.0 * max_relative
    );
    println!("closed-loop poles: {:.4?}", design.closed_loop_poles);
    assert!(design.closed_loop_poles.iter().all(|p| p.re < 0.0));
    assert_eq!(design.k_pd()[1][3], design.k[1][3]);
    assert_eq!(design.k_i()[0], [design.k[0][4], design.k[0][5]]);
}

/// The board's stability check closes the design's own model: the closed loop the board
/// builds from `Rig::lqr_model` and the designed `K` (rounded to `f32`, as the firmware runs
/// it) has the design's closed-loop poles, and the check passes; the paper's printed (a.14)
/// gain closes it stably too.
#[test]
fn the_boards_lqr_model_is_the_design_model() {
    let rig = papers::taskin();
    let model = rig.lqr_model().unwrap();
    let design = taskin_lqr().unwrap();
    let k = design.k.map(|row| row.map(|v| v as f32));
    let a = model.closed_loop(&k);
    let poles = eigenvalues(&DMatrix::from_fn(6, 6, |i, j| a[i][j])).unwrap();
    let distance = pole_set_distance(&poles, &design.closed_loop_poles);
    assert!(
        distance < 1e-4,
        "{poles:?} vs {:?}",
        design.closed_loop_poles
    );
    assert!(model.is_stable(&k));
    assert!(model.is_stable(&rig.lqr_config().unwrap().k));
    println!(
        "designed closed-loop poles: {:.4?}",
        design.closed_loop_poles
    );
}

/// Roots of a real polynomial (coefficients lowest power first) as companion-matrix
/// eigenvalues.
fn roots(ascending: &[f64]) -> Vec<Complex<f64>> {
    let n = ascending.len() - 1;
    let lead = ascending[n];
    let companion = DMatrix::from_fn(n, n, |i, j| {
        if j == n - 1 {
            -ascending[i] / lead
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    eigenvalues(&companion).unwrap()
}

fn poly_mul(p: &[f64], q: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; p.len() + q.len() - 1];
    for (i, a) in p.iter().enumerate() {
        for (j, b) in q.iter().enumerate() {
            out[i + j] += a * b;
        }
    }
    out
}

/// `p(−s)`.
fn mirrored(p: &[f64]) -> Vec<f64> {
    p.iter()
        .enumerate()
        .map(|(i, c)| if i % 2 == 0 { *c } else { -c })
        .collect()
}

/// The LQR closed-loop poles of the plane from the symmetric root locus (Chang–Letov), with
/// no Riccati equation involved: `Δc(s) Δc(−s) = Δ(s) Δ(−s) + (1/r) Σ qᵢ Nᵢ(s) Nᵢ(−s)`.
///
/// For `A = [[0, a12, 0], [a21, a22, a23], [0, 0, a33]]`, `B = e₃`: `x₁ = N/Δ_p u` with
/// `Δ_p = (s² − a22 s − a12 a21)(s − a33)`, `N = a12 a23`. Augmented by `x_a' = −x₁`:
/// `Δ = s Δ_p`, `N₁ = N s`, `N_a = −N`. With `Q = diag(q₁, 0, 0, q_a)` the right side is
/// `Δ(s)Δ(−s) + (N²/r)(q_a − q₁ s²)`, an even polynomial: its roots in `λ = s²` give the
/// poles `s = −√λ`.
fn chang_letov_poles(a: &[[f64; 3]; 3], tuning: &DilqrPlane) -> Vec<Complex<f64>> {
    let [[a11, a12, a13], [a21, a22, a23], [a31, a32, a33]] = *a;
    assert_eq!(
        [a11, a13, a31, a32],
        [0.0; 4],
        "structure assumed by the formula"
    );
    let delta_p = poly_mul(&[-a12 * a21, -a22, 1.0], &[-a33, 1.0]);
    let delta = poly_mul(&[0.0, 1.0], &delta_p);
    let n = a12 * a23;
    let [q1, _, _, qa] = tuning.q_diag;
    let mut even = poly_mul(&delta, &mirrored(&delta));
    even[0] += n * n / tuning.r * qa;
    even[2] -= n * n / tuning.r * q1;
    let in_lambda: Vec<f64> = even.iter().step_by(2).copied().collect();
    roots(&in_lambda).iter().map(|l| -l.sqrt()).collect()
}

/// `|1 + K (jωI − A)⁻¹ B|` for a single-input loop.
fn return_difference(a: &Mat, b: &Mat, k: &Mat, omega: f64) -> f64 {
    let n = a.nrows();
    let m = DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| {
        let diag = if i == j {
            Complex::new(0.0, omega)
        } else {
            Complex::new(0.0, 0.0)
        };
        diag - Complex::new(a[(i, j)], 0.0)
    });
    let rhs = b.map(|v| Complex::new(v, 0.0));
    let x = m.lu().solve(&rhs).unwrap();
    let kx: Complex<f64> = (0..n).map(|i| Complex::new(k[i], 0.0) * x[i]).sum();
    (Complex::new(1.0, 0.0) + kx).norm()
}

/// `e^{A dt}` and `∫₀^dt e^{As} ds B` by their Taylor series (independent of `exp()`).
fn zoh_by_series(a: &Mat, b: &Mat, dt: f64) -> (Mat, Mat) {
    let n = a.nrows();
    let (mut term, mut ad, mut integral) = (
        Mat::identity(n, n),
        Mat::identity(n, n),
        Mat::identity(n, n) * dt,
    );
    for k in 1..30 {
        term = &term * a * (dt / k as f64);
        ad += &term;
        integral += &term * (dt / (k + 1) as f64);
    }
    (ad, integral * b)
}

fn print_design(name: &str, d: &DilqrPlaneDesign) {
    println!("{name}: K = {:.6?}, K_e = {:.6}", d.k, d.k_e);
    println!("{name}: closed-loop poles {:.5?}", d.closed_loop_poles);
    println!(
        "{name}: controller poles eig(A − BK) {:.5?}",
        d.controller_poles
    );
    println!("{name}: L = {:.6?}", d.l);
    println!("{name}: observer poles {:.5?}", d.observer_poles);
    println!(
        "{name}: dt = {}, a_d = {:.8?}, b_d = {:.8?}",
        d.dt, d.a_d, d.b_d
    );
    println!(
        "{name}: l_d = {:.8?}, discrete observer poles {:.6?}",
        d.l_d, d.observer_poles_discrete
    );
}

#[test]
fn tras_dilqr_on_printed_matrices() {
    let dt = 0.01;
    for plane in [TrasPlane::Horizontal, TrasPlane::Vertical] {
        let (a, b) = plane.printed();
        let tuning = table2(plane).unwrap();
        let d = dilqr_printed(plane, dt).unwrap();
        print_design(&format!("{plane:?}"), &d);

        // Stable closed loop, and the poles are the LQR poles of the symmetric root locus.
        assert!(d.closed_loop_poles.iter().all(|p| p.re < 0.0));
        let expected = chang_letov_poles(&a, &tuning);
        let distance = pole_set_distance(&expected, &d.closed_loop_poles);
        assert!(
            distance < 1e-8,
            "{plane:?}: Chang–Letov {expected:?} vs {:?}",
            d.closed_loop_poles
        );

        // Optimality of the gain itself: Kalman's inequality |1 + K(jωI − A)⁻¹B| ≥ 1.
        let (am, bm, c) = (matrix(&a), column(&b), matrix(&[[1.0, 0.0, 0.0]]));
        let (a_aug, b_aug) = augment_error_integral(&am, &bm, &c).unwrap();
        let k_aug = matrix(&[[d.k[0], d.k[1], d.k[2], -d.k_e]]);
        for i in 0..400 {
            let omega = 10f64.powf(-3.0 + 6.0 * i as f64 / 399.0);
            let rd = return_difference(&a_aug, &b_aug, &k_aug, omega);
            assert!(
                rd >= 1.0 - 1e-9,
                "{plane:?}: |1 + L(jω)| = {rd} at ω = {omega}"
            );
        }

        // Constant terms of Chang–Letov: Δc(0)² = q_a N² / r and Δc(0) = N K_e, so
        // K_e = √(q_a / r) exactly.
        let k_e_expected = (tuning.q_diag[3] / tuning.r).sqrt();
        assert!(
            (d.k_e - k_e_expected).abs() < 1e-9 * k_e_expected,
            "{plane:?}: K_e {}",
            d.k_e
        );

        // Integral action: unit DC gain from r to y in Eq. 20.
        let mut a_cl = &a_aug - &b_aug * &k_aug;
        a_cl.view_mut((0, 3), (3, 1)).copy_from(&(&bm * d.k_e));
        let b_r = column(&[0.0, 0.0, 0.0, 1.0]);
        let dc = -(matrix(&[[1.0, 0.0, 0.0, 0.0]]) * a_cl.lu().solve(&b_r).unwrap())[(0, 0)];
        assert!((dc - 1.0).abs() < 1e-9, "{plane:?}: DC gain {dc}");

        // Observer: eig(A − L C) = scale × eig(A − B K), computed here from K and L.
        let k = matrix(&[d.k]);
        let requested: Vec<_> = eigenvalues(&(&am - &bm * &k))
            .unwrap()
            .iter()
            .map(|p| p * tuning.observer_scale)
            .collect();
        let placed = eigenvalues(&(&am - column(&d.l) * &c)).unwrap();
        assert!(
            pole_set_distance(&requested, &placed) < 1e-8,
            "{plane:?}: {requested:?} vs {placed:?}"
        );

        // Discrete data: ZOH against its Taylor series; observer poles at exp(s dt), inside
        // the unit circle.
        let (ad_series, bd_series) = zoh_by_series(&am, &bm, dt);
        assert!((matrix(&d.a_d) - ad_series).norm() < 1e-13);
        assert!((column(&d.b_d) - bd_series).norm() < 1e-15);
        let sampled: Vec<_> = requested.iter().map(|s| (s * dt).exp()).collect();
        let placed_d = eigenvalues(&(matrix(&d.a_d) - column(&d.l_d) * &c)).unwrap();
        assert!(placed_d.iter().all(|z| z.norm() < 1.0));
        assert!(
            pole_set_distance(&sampled, &placed_d) < 1e-8,
            "{plane:?}: {sampled:?} vs {placed_d:?}"
        );
    }
}

/// Why Table 2's Q is read as diag(q, 0, 0, q): with the integral state unweighted its
/// eigenvalue 0 is undetectable and on the imaginary axis, so there is no stabilising LQR
/// (the best "solution" would have K_e = 0 and never track).
#[test]
fn table2_q_read_literally_has_no_stabilising_design() {
    let (a, b) = TrasPlane::Horizontal.printed();
    let literal = [538.93, 0.0, 0.0, 0.0];
    assert!(dilqr_plane(&a, &b, literal, 0.94, 5.0, 0.01).is_err());
}

/// The same design on the plant crate's linearisation of the Table 1 model (decoupled, at 0)
/// instead of the printed Eq. 11/12 (which differ in A33 and A21, see docs/tras.md
/// §Linear models).
#[test]
fn tras_dilqr_on_linearised_model() {
    let lin = linearise(&papers::inteco_tras().decoupled(), &[0.0; 6], &[0.0; 2]);
    for plane in [TrasPlane::Horizontal, TrasPlane::Vertical] {
        let (a, b) = plane.block(&lin);
        let t = table2(plane).unwrap();
        let d = dilqr_plane(&a, &b, t.q_diag, t.r, t.observer_scale, 0.01).unwrap();
        print_design(&format!("{plane:?} (linearised Table 1 model)"), &d);
        assert!(d.closed_loop_poles.iter().all(|p| p.re < 0.0));
        let distance = pole_set_distance(&chang_letov_poles(&a, &t), &d.closed_loop_poles);
        assert!(distance < 1e-8);
    }
}

#[test]
fn invalid_dilqr_arguments_are_errors() {
    let (a, b) = TrasPlane::Vertical.printed();
    let t = table2(TrasPlane::Vertical).unwrap();
    assert!(matches!(
        dilqr_plane(&a, &b, t.q_diag, 0.0, t.observer_scale, 0.01),
        Err(DesignError::NotPositiveDefinite { .. })
    ));
    assert!(dilqr_plane(&a, &b, t.q_diag, t.r, -1.0, 0.01).is_err());
    assert!(dilqr_plane(&a, &b, t.q_diag, t.r, t.observer_scale, 0.0).is_err());
}
