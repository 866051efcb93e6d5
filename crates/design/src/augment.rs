//! Integral augmentation of a plant `ẋ = A x + B u`, `y = C x`, for integral LQR.
//!
//! Two sign conventions appear in the papers:
//! - Taskin (a.7): the extra states are `∫ y dt = ∫ C x dt` (`+θ`, `+ψ`), the law is
//!   `u = −K x_i` (a.8), i.e. `u = −K_x x − K_i ∫ C x`;
//! - TRAS Eq. 18–19: `x_a' = r − y`, the law is `u = −K x + K_e x_a`, so the LQR gain on the
//!   augmented state is `[K, −K_e]`.
//!
//! With `x_a = ∫(r − C x)` both give the same control law `u = −K x + K_e x_a`; at `r = 0`
//! the two augmented systems are similar under `diag(I, −I)`, so a diagonal `Q` gives the same
//! `K` and `K_e` (a test checks this). [`IntegralGains`] holds them in that one convention.

use crate::DesignError;
use crate::linalg::{Mat, check_finite, check_shape, check_square};

/// Taskin (a.7): `[ẋ; ẋ_i] = [[A, 0], [C, 0]] [x; x_i] + [[B], [0]] u` with `x_i = ∫ C x dt`.
/// Returns `(A_aug, B_aug)`.
pub fn augment_output_integral(a: &Mat, b: &Mat, c: &Mat) -> Result<(Mat, Mat), DesignError> {
    augment(a, b, c, 1.0)
}

/// TRAS Eq. 18–20: `[ẋ; ẋ_a] = [[A, 0], [−C, 0]] [x; x_a] + [[B], [0]] u (+ [0; I] r)` with
/// `x_a = ∫(r − C x) dt`. Returns `(A_aug, B_aug)`; the LQR gain of this system is
/// `[K, −K_e]` (Eq. 19), see [`IntegralGains::from_error_integral`].
pub fn augment_error_integral(a: &Mat, b: &Mat, c: &Mat) -> Result<(Mat, Mat), DesignError> {
    augment(a, b, c, -1.0)
}

fn augment(a: &Mat, b: &Mat, c: &Mat, sign: f64) -> Result<(Mat, Mat), DesignError> {
    check_square(a, "A")?;
    let (n, m, p) = (a.nrows(), b.ncols(), c.nrows());
    check_shape(b, "B", (n, m))?;
    check_shape(c, "C", (p, n))?;
    for (mat, what) in [(a, "A"), (b, "B"), (c, "C")] {
        check_finite(mat, what)?;
    }
    let mut a_aug = Mat::zeros(n + p, n + p);
    a_aug.view_mut((0, 0), (n, n)).copy_from(a);
    a_aug.view_mut((n, 0), (p, n)).copy_from(&(c * sign));
    let mut b_aug = Mat::zeros(n + p, m);
    b_aug.view_mut((0, 0), (n, m)).copy_from(b);
    Ok((a_aug, b_aug))
}

/// State and integral gains of `u = −K x + K_e x_a`, `x_a = ∫(r − C x) dt` (TRAS Eq. 19, 26;
/// Taskin (a.11)–(a.12) with `K_PD = K`, `[k₁₅ k₁₆; k₂₅ k₂₆] = K_e`).
#[derive(Clone, Debug, PartialEq)]
pub struct IntegralGains {
    /// State gain `K` (`m × n`).
    pub k: Mat,
    /// Integral gain `K_e` (`m × p`).
    pub k_e: Mat,
}

impl IntegralGains {
    /// From the LQR gain `[K_x, K_i]` of [`augment_output_integral`]'s system (`n` plant
    /// states): `u = −K_x x − K_i ∫ C x = −K_x x + K_i x_a`, so `K_e = K_i`.
    pub fn from_output_integral(k_aug: &Mat, n: usize) -> Result<Self, DesignError> {
        let (k, tail) = split(k_aug, n)?;
        Ok(Self { k, k_e: tail })
    }

    /// From the LQR gain `[K, −K_e]` of [`augment_error_integral`]'s system (Eq. 19).
    pub fn from_error_integral(k_aug: &Mat, n: usize) -> Result<Self, DesignError> {
        let (k, tail) = split(k_aug, n)?;
        Ok(Self { k, k_e: -tail })
    }

    /// The LQR gain of the error-integral system, `[K, −K_e]`.
    pub fn error_integral_gain(&self) -> Mat {
        let (m, n, p) = (self.k.nrows(), self.k.ncols(), self.k_e.ncols());
        let mut k_aug = Mat::zeros(m, n + p);
        k_aug.view_mut((0, 0), (m, n)).copy_from(&self.k);
        k_aug.view_mut((0, n), (m, p)).copy_from(&-&self.k_e);
        k_aug
    }
}

fn split(k_aug: &Mat, n: usize) -> Result<(Mat, Mat), DesignError> {
    if n == 0 || n >= k_aug.ncols() {
        return Err(DesignError::InvalidArgument {
            what: "the number of plant states must be between 1 and the augmented gain's columns − 1",
        });
    }
    let (m, p) = (k_aug.nrows(), k_aug.ncols() - n);
    Ok((
        k_aug.view((0, 0), (m, n)).into_owned(),
        k_aug.view((0, n), (m, p)).into_owned(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::{column, matrix};
    use crate::lqr::lqr;

    fn plant() -> (Mat, Mat, Mat) {
        (
            matrix(&[[0.0, 37.27, 0.0], [0.0, -0.22, 0.195], [0.0, 0.0, -5.68]]),
            column(&[0.0, 0.0, 1.0]),
            matrix(&[[1.0, 0.0, 0.0]]),
        )
    }

    #[test]
    fn block_structure() {
        let (a, b, c) = plant();
        let (a_aug, b_aug) = augment_error_integral(&a, &b, &c).unwrap();
        assert_eq!(a_aug.shape(), (4, 4));
        assert_eq!(a_aug.view((0, 0), (3, 3)), a);
        assert_eq!(a_aug.row(3).into_owned(), matrix(&[[-1.0, 0.0, 0.0, 0.0]]));
        assert!(a_aug.column(3).iter().all(|&v| v == 0.0));
        assert_eq!(b_aug, column(&[0.0, 0.0, 1.0, 0.0]));
        let (a_out, _) = augment_output_integral(&a, &b, &c).unwrap();
        assert_eq!(a_out.row(3).into_owned(), matrix(&[[1.0, 0.0, 0.0, 0.0]]));
        assert!(matches!(
            augment_error_integral(&a, &b, &matrix(&[[1.0, 0.0]])),
            Err(DesignError::Dimension { what: "C", .. })
        ));
    }

    /// The two conventions are similar under diag(I, −I): a diagonal Q gives the same K, K_e.
    #[test]
    fn both_conventions_give_the_same_control_law() {
        let (a, b, c) = plant();
        let q = Mat::from_diagonal(&nalgebra::DVector::from_vec(vec![500.0, 0.0, 0.0, 500.0]));
        let r = matrix(&[[0.9]]);
        let (ae, be) = augment_error_integral(&a, &b, &c).unwrap();
        let (ao, bo) = augment_output_integral(&a, &b, &c).unwrap();
        let from_error =
            IntegralGains::from_error_integral(&lqr(&ae, &be, &q, &r).unwrap().k, 3).unwrap();
        let from_output =
            IntegralGains::from_output_integral(&lqr(&ao, &bo, &q, &r).unwrap().k, 3).unwrap();
        assert!((&from_error.k - &from_output.k).norm() < 1e-9 * from_error.k.norm());
        assert!((&from_error.k_e - &from_output.k_e).norm() < 1e-9 * from_error.k_e.norm());
        // Tracking needs a positive integral gain on the error r − y.
        assert!(from_error.k_e[(0, 0)] > 0.0);
        let k_aug = from_error.error_integral_gain();
        assert_eq!(
            IntegralGains::from_error_integral(&k_aug, 3).unwrap(),
            from_error
        );
    }
}
