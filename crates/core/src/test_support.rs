//! Helpers shared by the host tests of several controllers.

extern crate std;

use nalgebra::Complex;
use std::vec;

/// Each eigenvalue of `a` has a distinct partner in `b` within `tol`.
pub fn same_spectrum(a: &[Complex<f64>], b: &[Complex<f64>], tol: f64) -> bool {
    let mut used = vec![false; b.len()];
    a.len() == b.len()
        && a.iter().all(|x| {
            let best = b
                .iter()
                .enumerate()
                .filter(|(i, _)| !used[*i])
                .min_by(|(_, p), (_, q)| (*p - x).norm().total_cmp(&(*q - x).norm()));
            match best {
                Some((i, p)) if (p - x).norm() < tol => {
                    used[i] = true;
                    true
                }
                _ => false,
            }
        })
}
