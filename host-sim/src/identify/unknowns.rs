//! The fit's unknowns: how each fitted key moves the model.
//!
//! A physical parameter is fitted as a log factor on its start value, `p = p_start · e^z`
//! (every unknown on one scale whatever its magnitude, of fixed sign; ×/÷ 20 at most,
//! [`MAX_LOG_FACTOR`]). A motor lag cannot be: the papers' rigs start it at 0, and a real rig's
//! lag may be 0 too. It is fitted as itself, `τ = τ_start + LAG_UNIT_S · z`, within
//! `0 ≤ τ ≤ MAX_FIT_LAG_S`; `τ = 0` is a physical value, not a bound the fit ran into.

use crate::run::PlantModel;

use super::MAX_LOG_FACTOR;

/// The scale of a lag's unknown, s per unit of `z`: the order of a rotor's lag, so that its
/// unknown moves like the log factors do.
pub const LAG_UNIT_S: f64 = 0.1;
/// The longest lag a fit may reach, s; a fit that ends there fails like one at a factor's bound.
pub const MAX_FIT_LAG_S: f64 = 2.0;
/// A fitted lag is determined when its standard error is at most this, s, or at most the
/// relative limit of [`super::Thresholds`] of its value: 1 ms, a twentieth of the shortest lag
/// that changes a TRMS step response visibly (≈ 20 ms).
pub const MIN_LAG_STD_ERROR_S: f64 = 1e-3;

/// How one key is fitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unknown {
    /// A log factor on a physical parameter's start value.
    Factor,
    /// Motor `motor`'s lag, s, additively.
    Lag {
        /// 0 or 1, in input order.
        motor: usize,
    },
}

/// How `key` is fitted on `start` (a lag key of the plant, else a factor).
pub fn unknown(start: &PlantModel, key: &str) -> Unknown {
    match start.lag_names().iter().position(|n| *n == key) {
        Some(motor) => Unknown::Lag { motor },
        None => Unknown::Factor,
    }
}

/// The model at unknowns `z` of `keys`.
pub(super) fn model_at(start: &PlantModel, keys: &[String], z: &[f64]) -> PlantModel {
    let mut model = *start;
    model.scale_physical(|name| {
        keys.iter()
            .position(|k| k == name)
            .and_then(|j| z.get(j))
            .map_or(1.0, |z| z.exp())
    });
    let mut lag = start.motor_lag();
    for (key, z) in keys.iter().zip(z) {
        if let Unknown::Lag { motor } = unknown(start, key) {
            lag[motor] = (lag[motor] + LAG_UNIT_S * z).max(0.0);
        }
    }
    model.with_motor_lag(lag)
}

/// Bounds of the unknowns of `keys`, then `extra` free unknowns.
pub(super) fn bounds(start: &PlantModel, keys: &[String], extra: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut lower, mut upper): (Vec<f64>, Vec<f64>) = keys
        .iter()
        .map(|key| match unknown(start, key) {
            Unknown::Factor => (-MAX_LOG_FACTOR, MAX_LOG_FACTOR),
            Unknown::Lag { motor } => {
                let tau = start.motor_lag()[motor];
                (-tau / LAG_UNIT_S, (MAX_FIT_LAG_S - tau) / LAG_UNIT_S)
            }
        })
        .unzip();
    lower.extend(vec![f64::NEG_INFINITY; extra]);
    upper.extend(vec![f64::INFINITY; extra]);
    (lower, upper)
}

/// Whether unknown `z` of `key` ends at a bound the fit must not end at: a factor's ×/÷ 20,
/// a lag's [`MAX_FIT_LAG_S`] (a lag of 0 is a value).
pub(super) fn at_bound(start: &PlantModel, key: &str, z: f64) -> bool {
    match unknown(start, key) {
        Unknown::Factor => z.abs() >= MAX_LOG_FACTOR * (1.0 - 1e-9),
        Unknown::Lag { motor } => {
            start.motor_lag()[motor] + LAG_UNIT_S * z >= MAX_FIT_LAG_S * (1.0 - 1e-9)
        }
    }
}

/// One fitted value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Estimate {
    /// A physical parameter: fitted ÷ start value, and the standard error of that factor
    /// (so `std_error / factor` is the relative standard error).
    Factor {
        /// Fitted ÷ start.
        factor: f64,
        /// Its standard error.
        std_error: f64,
    },
    /// A motor lag, s.
    Lag {
        /// The start rig's, s.
        start: f64,
        /// Fitted, s.
        seconds: f64,
        /// Its standard error, s.
        std_error: f64,
    },
}

impl Estimate {
    /// Unknown `z` of `key` with standard error `se` (of `z`).
    pub(super) fn of(start: &PlantModel, key: &str, z: f64, se: f64) -> Self {
        match unknown(start, key) {
            Unknown::Factor => {
                let factor = z.exp();
                Self::Factor {
                    factor,
                    std_error: factor * se,
                }
            }
            Unknown::Lag { motor } => {
                let tau = start.motor_lag()[motor];
                Self::Lag {
                    start: tau,
                    seconds: (tau + LAG_UNIT_S * z).max(0.0),
                    std_error: LAG_UNIT_S * se,
                }
            }
        }
    }

    /// The start value unchanged, its error unknown (a fit that gave no answer).
    pub(super) fn unchanged(start: &PlantModel, key: &str) -> Self {
        Self::of(start, key, 0.0, f64::INFINITY)
    }

    /// The standard error over what the checks allow of it (`> 1`: not determined):
    /// a factor's relative standard error over `relative_limit`; a lag's standard error over
    /// the larger of `relative_limit` of it and [`MIN_LAG_STD_ERROR_S`].
    pub fn excess_std_error(&self, relative_limit: f64) -> f64 {
        match *self {
            Self::Factor { factor, std_error } => std_error / factor / relative_limit,
            Self::Lag {
                seconds, std_error, ..
            } => std_error / (relative_limit * seconds).max(MIN_LAG_STD_ERROR_S),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::PlantKind;

    #[test]
    fn a_lag_is_fitted_as_itself_from_zero_and_a_factor_as_a_log_factor() {
        let start = PlantModel::nominal(PlantKind::Trms, false);
        let keys = vec!["j_p".to_string(), "lag_y".to_string()];
        let model = model_at(&start, &keys, &[2f64.ln(), 0.5]);
        let PlantModel::Trms(m) = model else {
            panic!("a TRMS")
        };
        assert_eq!(
            m.params.j_p,
            2.0 * twinrotor_rig::papers::taskin_plant().j_p
        );
        assert_eq!(m.params.motor_lag, [0.0, 0.5 * LAG_UNIT_S]);
        let (lower, upper) = bounds(&start, &keys, 1);
        assert_eq!(lower, [-MAX_LOG_FACTOR, 0.0, f64::NEG_INFINITY]);
        assert_eq!(upper[1], MAX_FIT_LAG_S / LAG_UNIT_S);
        // A lag of 0 is a value; at its upper bound it is not.
        assert!(!at_bound(&start, "lag_y", 0.0));
        assert!(at_bound(&start, "lag_y", upper[1]));
        assert!(at_bound(&start, "j_p", -MAX_LOG_FACTOR));
    }

    #[test]
    fn a_lag_is_determined_to_a_millisecond_or_to_the_relative_limit() {
        let lag = |seconds, std_error| Estimate::Lag {
            start: 0.0,
            seconds,
            std_error,
        };
        assert_eq!(lag(0.0, 1e-3).excess_std_error(0.05), 1.0);
        assert!((lag(0.1, 2.5e-3).excess_std_error(0.05) - 0.5).abs() < 1e-12);
        let factor = Estimate::Factor {
            factor: 2.0,
            std_error: 0.2,
        };
        assert!((factor.excess_std_error(0.05) - 2.0).abs() < 1e-12);
    }
}
