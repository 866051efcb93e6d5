//! Comparing one axis' recorded motion with the model's: the measures the analysis uses.
//!
//! Every series is the change of one axis' angle since the start of a pulse's window, one
//! value per period; a period the board did not answer is NaN in the observed series and
//! skipped by every measure.

/// The change of `axis` over `start..end` relative to its value at `start`.
pub fn relative(angles: &[[f64; 2]], axis: usize, start: usize, end: usize) -> Vec<f64> {
    let base = angles.get(start).map_or(f64::NAN, |a| a[axis]);
    angles
        .get(start..end.min(angles.len()))
        .unwrap_or_default()
        .iter()
        .map(|a| a[axis] - base)
        .collect()
}

/// The largest `|v|` (0 for none).
pub fn extent(v: &[f64]) -> f64 {
    v.iter()
        .filter(|x| x.is_finite())
        .fold(0.0, |m, x| m.max(x.abs()))
}

/// `Σ a·b` over the periods where both are known.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| x * y)
        .sum()
}

/// The cosine between two series, in `[-1, 1]` (0 if either is zero): 1 for the same shape,
/// −1 for mirror images, whatever their sizes.
pub fn cosine(a: &[f64], b: &[f64]) -> f64 {
    let norm = (dot(a, a) * dot(b, b)).sqrt();
    if norm > 0.0 { dot(a, b) / norm } else { 0.0 }
}

/// The share of `observed` (by energy) that no multiple of `predicted` explains, in `[0, 1]`:
/// 0 when the axis moved exactly as predicted up to a scale, 1 when not at all alike.
pub fn unexplained(observed: &[f64], predicted: &[f64]) -> f64 {
    1.0 - cosine(observed, predicted).powi(2)
}

/// The first index where `|v| ≥ threshold`.
pub fn onset(v: &[f64], threshold: f64) -> Option<usize> {
    v.iter().position(|x| x.abs() >= threshold)
}

/// The ratio `r` as a power of two: the exponent `n` of the nearest `2ⁿ` (in log scale) and
/// how far `r` is from it, `log2 r − n`.
pub fn power_of_two(r: f64) -> (i32, f64) {
    let l = r.log2();
    let n = l.round();
    (n as i32, l - n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measures_of_known_series() {
        let angles = [[1.0, 0.0], [1.5, 0.0], [0.0, 0.0], [f64::NAN, 0.0]];
        let v = relative(&angles, 0, 1, 4);
        assert_eq!(v[..2], [0.0, -1.5]);
        assert!(v[2].is_nan());
        assert_eq!(extent(&v), 1.5);
        let (p, q) = ([0.0, 1.0, 2.0], [0.0, -2.0, -4.0]);
        assert!((cosine(&p, &q) + 1.0).abs() < 1e-12);
        assert!(unexplained(&p, &q) < 1e-12);
        assert!((unexplained(&[1.0, 0.0], &[0.0, 1.0]) - 1.0).abs() < 1e-12);
        assert_eq!(onset(&q, 3.0), Some(2));
        assert_eq!(power_of_two(4.4).0, 2);
        assert_eq!(power_of_two(0.26).0, -2);
        assert!(power_of_two(1.0).1.abs() < 1e-12);
    }
}
