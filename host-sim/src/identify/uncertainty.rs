//! Standard errors of a least-squares fit whose residuals need not be white.
//!
//! The textbook `σ² (JᵀJ)⁻¹` assumes independent residuals. A counter's error is not: on a
//! slowly moving axis it is a sawtooth over each count, correlated over as many rows as the
//! axis takes to cross one; an unmodelled effect is correlated over its time scale. The
//! covariance here is the sandwich `(JᵀJ)⁻¹ M (JᵀJ)⁻¹` with `M` the batch-means estimate of the
//! scores' covariance: the scores `s_k = Σ_axis J_kᵀ r_k` of each row, summed over consecutive
//! batches as long as the residuals stay correlated, `M = Σ_b S_b S_bᵀ` (`m / (m − p)` for the
//! degrees of freedom). For white residuals it equals the textbook formula in expectation.

use nalgebra::{DMatrix, DVector};

/// Residuals whose autocorrelation has fallen below this count as uncorrelated at that lag.
const UNCORRELATED: f64 = 0.1;

/// The covariance of the unknowns of `jacobian` (rows interleaved per logged row: axis 0, axis
/// 1), or `None` if `JᵀJ` is singular.
pub(crate) fn covariance(
    jacobian: &DMatrix<f64>,
    residuals: &DVector<f64>,
) -> Option<DMatrix<f64>> {
    let (m, p) = jacobian.shape();
    let rows = m / 2;
    let inverse = jacobian.tr_mul(jacobian).cholesky()?.inverse();
    // At least 4 batches per unknown, so that M has full rank and is not mostly noise.
    let most = (rows / (4 * p).max(1)).max(1);
    let batch = (4 * correlation_length(residuals, most)).min(most);
    let mut meat = DMatrix::zeros(p, p);
    let mut sum = DVector::zeros(p);
    for k in 0..rows {
        for a in 0..2 {
            let i = 2 * k + a;
            sum += jacobian.row(i).transpose() * residuals[i];
        }
        if (k + 1) % batch == 0 || k + 1 == rows {
            meat += &sum * sum.transpose();
            sum.fill(0.0);
        }
    }
    let dof = m as f64 / (m.saturating_sub(p).max(1)) as f64;
    Some(&inverse * meat * &inverse * dof)
}

/// The first lag, in rows, at which the residuals' autocorrelation on both axes is below
/// [`UNCORRELATED`] (at most `most`).
fn correlation_length(r: &DVector<f64>, most: usize) -> usize {
    let rows = r.len() / 2;
    let axis = |a: usize| -> Vec<f64> { (0..rows).map(|k| r[2 * k + a]).collect() };
    let series = [axis(0), axis(1)];
    let power = series
        .each_ref()
        .map(|s| s.iter().map(|v| v * v).sum::<f64>());
    let mut lag = 1;
    while lag < most {
        let correlated = (0..2).any(|a| {
            power[a] > 0.0
                && series[a]
                    .iter()
                    .zip(&series[a][lag..])
                    .map(|(x, y)| x * y)
                    .sum::<f64>()
                    / power[a]
                    > UNCORRELATED
        });
        if !correlated {
            return lag;
        }
        // Doubling keeps the search to log(rows) passes.
        lag *= 2;
    }
    most
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::StdRng;
    use rand_distr::{Distribution, Normal};

    /// The mean of `n` samples, fitted as least squares (J = ones): its variance is σ²/n for
    /// white noise and larger for correlated noise, by the analytic factor of an AR(1) series.
    #[test]
    fn the_variance_of_a_mean_matches_white_and_correlated_noise() {
        let n = 20_000;
        let normal = Normal::new(0.0, 1.0).unwrap();
        let mut rng = StdRng::seed_from_u64(3);
        for phi in [0.0, 0.9] {
            // Interleaved rows: axis 0 carries the series, axis 1 nothing.
            let mut e = 0.0;
            let mut r = DVector::zeros(2 * n);
            let mut j = DMatrix::zeros(2 * n, 1);
            for k in 0..n {
                e = phi * e + normal.sample(&mut rng);
                r[2 * k] = e;
                j[(2 * k, 0)] = 1.0;
            }
            let var = covariance(&j, &r).unwrap()[(0, 0)];
            // AR(1) with unit innovations: variance 1/(1 − φ²), long-run variance 1/(1 − φ)².
            let expected = 1.0 / ((1.0 - phi) * (1.0 - phi)) / n as f64;
            let ratio = var / expected;
            assert!(
                (0.75..1.3).contains(&ratio),
                "phi {phi}: {var} vs {expected}"
            );
        }
    }
}
