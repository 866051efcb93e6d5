//! Particle swarm optimisation (TRAS paper Section 4, Eq. 22–23) over a generic cost.
//!
//! ```text
//! vᵢ(t+1) = w vᵢ(t) + c₁ r₁ (x_PB − xᵢ(t)) + c₂ r₂ (x_GB − xᵢ(t))      (22)
//! xᵢ(t+1) = xᵢ(t) + vᵢ(t+1)                                            (23)
//! ```
//! with `r₁, r₂ ~ U(0, 1)` drawn per particle and per dimension. Additions the paper does not
//! state but any bounded search needs: each velocity component is limited to a fraction of its
//! parameter's range, and positions are clamped to the bounds (the clamped velocity component is
//! zeroed so the particle does not stick to the wall with momentum).
//!
//! Reproducible: a seeded generator of our own (xoshiro256++, so results do not change with a
//! dependency's version), all random numbers drawn sequentially; the swarm is *evaluated* in
//! parallel (rayon, results collected in particle order) and *updated* sequentially, so the
//! result does not depend on the number of threads or their scheduling.

use rayon::prelude::*;

use crate::DesignError;

/// PSO settings. `Default` is the constriction-equivalent `w = 0.7298`, `c₁ = c₂ = 1.49618`
/// (Clerc & Kennedy 2002), 30 particles and the paper's 100 iterations.
#[derive(Clone, Debug, PartialEq)]
pub struct PsoConfig {
    /// Swarm size.
    pub particles: usize,
    /// Iterations; iteration 1 evaluates the initial swarm, so the cost is evaluated
    /// `particles × iterations` times.
    pub iterations: usize,
    /// Inertia weight `w` (Eq. 22).
    pub inertia: f64,
    /// Personal acceleration coefficient `c₁`.
    pub cognitive: f64,
    /// Social acceleration coefficient `c₂`.
    pub social: f64,
    /// Velocity limit per dimension as a fraction of that parameter's range.
    pub max_velocity_fraction: f64,
    /// Seed of the random number generator.
    pub seed: u64,
}

impl Default for PsoConfig {
    fn default() -> Self {
        Self {
            particles: 30,
            iterations: 100,
            inertia: 0.7298,
            cognitive: 1.49618,
            social: 1.49618,
            max_velocity_fraction: 0.2,
            seed: 0x5eed,
        }
    }
}

/// The outcome of [`pso_minimise`].
#[derive(Clone, Debug, PartialEq)]
pub struct PsoResult {
    /// Best position found (inside the bounds).
    pub best_position: Vec<f64>,
    /// Its cost (`+∞` if no evaluation was finite).
    pub best_cost: f64,
    /// Best cost after each iteration (non-increasing, `iterations` entries).
    pub history: Vec<f64>,
}

/// Minimise `cost` over the box `bounds` (`(low, high)` per parameter, `low < high`).
///
/// `cost` is evaluated for all particles of an iteration in parallel; a non-finite cost counts
/// as `+∞`. `progress(iteration, best_cost)` is called after each iteration, `iteration` running
/// from 1 to `config.iterations` (e.g. to drive a progress bar).
pub fn pso_minimise<F, P>(
    cost: F,
    bounds: &[(f64, f64)],
    config: &PsoConfig,
    mut progress: P,
) -> Result<PsoResult, DesignError>
where
    F: Fn(&[f64]) -> f64 + Sync,
    P: FnMut(usize, f64),
{
    validate(bounds, config)?;
    let mut rng = Xoshiro256pp::seed_from(config.seed);
    let v_max: Vec<f64> = bounds
        .iter()
        .map(|(lo, hi)| config.max_velocity_fraction * (hi - lo))
        .collect();

    let mut positions: Vec<Vec<f64>> = (0..config.particles)
        .map(|_| {
            bounds
                .iter()
                .map(|&(lo, hi)| lo + (hi - lo) * rng.unit())
                .collect()
        })
        .collect();
    let mut velocities: Vec<Vec<f64>> = (0..config.particles)
        .map(|_| {
            v_max
                .iter()
                .map(|&v| v * (2.0 * rng.unit() - 1.0))
                .collect()
        })
        .collect();

    let evaluate = |positions: &[Vec<f64>]| -> Vec<f64> {
        positions
            .par_iter()
            .map(|x| {
                let c = cost(x);
                if c.is_finite() { c } else { f64::INFINITY }
            })
            .collect()
    };

    let mut personal_best = positions.clone();
    let mut personal_cost = evaluate(&positions);
    let mut global = 0;
    for (i, &c) in personal_cost.iter().enumerate() {
        if c < personal_cost[global] {
            global = i;
        }
    }
    let mut global_best = personal_best[global].clone();
    let mut global_cost = personal_cost[global];
    let mut history = Vec::with_capacity(config.iterations);
    history.push(global_cost);
    progress(1, global_cost);

    for iteration in 2..=config.iterations {
        for ((x, v), pb) in positions
            .iter_mut()
            .zip(&mut velocities)
            .zip(&personal_best)
        {
            for d in 0..bounds.len() {
                let (r1, r2) = (rng.unit(), rng.unit());
                let vd = config.inertia * v[d]
                    + config.cognitive * r1 * (pb[d] - x[d])
                    + config.social * r2 * (global_best[d] - x[d]);
                v[d] = vd.clamp(-v_max[d], v_max[d]);
                let (lo, hi) = bounds[d];
                let moved = x[d] + v[d];
                x[d] = moved.clamp(lo, hi);
                if x[d] != moved {
                    v[d] = 0.0;
                }
            }
        }
        let costs = evaluate(&positions);
        for (i, &c) in costs.iter().enumerate() {
            if c < personal_cost[i] {
                personal_cost[i] = c;
                personal_best[i].clone_from(&positions[i]);
                if c < global_cost {
                    global_cost = c;
                    global_best.clone_from(&positions[i]);
                }
            }
        }
        history.push(global_cost);
        progress(iteration, global_cost);
    }
    Ok(PsoResult {
        best_position: global_best,
        best_cost: global_cost,
        history,
    })
}

fn validate(bounds: &[(f64, f64)], config: &PsoConfig) -> Result<(), DesignError> {
    let invalid = |what| Err(DesignError::InvalidArgument { what });
    if bounds.is_empty() {
        return invalid("PSO needs at least one parameter");
    }
    if bounds
        .iter()
        .any(|&(lo, hi)| !(lo.is_finite() && hi.is_finite() && lo < hi))
    {
        return invalid("PSO bounds must be finite with low < high");
    }
    if config.particles == 0 || config.iterations == 0 {
        return invalid("PSO needs at least one particle and one iteration");
    }
    let coefficients = [config.inertia, config.cognitive, config.social];
    if coefficients.iter().any(|c| !c.is_finite() || *c < 0.0) {
        return invalid("PSO w, c1, c2 must be finite and ≥ 0");
    }
    if !(config.max_velocity_fraction.is_finite() && config.max_velocity_fraction > 0.0) {
        return invalid("PSO velocity limit must be finite and > 0");
    }
    Ok(())
}

/// xoshiro256++ (Blackman & Vigna), seeded through SplitMix64.
struct Xoshiro256pp([u64; 4]);

impl Xoshiro256pp {
    fn seed_from(seed: u64) -> Self {
        let mut z = seed;
        let mut next = || {
            z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut x = z;
            x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            x ^ (x >> 31)
        };
        Self([next(), next(), next(), next()])
    }

    fn next_u64(&mut self) -> u64 {
        let s = &mut self.0;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in `[0, 1)` with 53 random bits.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Mutex;

    use super::*;

    fn shifted_sphere(x: &[f64]) -> f64 {
        const CENTRE: [f64; 4] = [1.0, -2.0, 0.5, 3.0];
        x.iter().zip(CENTRE).map(|(xi, ci)| (xi - ci).powi(2)).sum()
    }

    fn rosenbrock(x: &[f64]) -> f64 {
        x.windows(2)
            .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
            .sum()
    }

    #[test]
    fn finds_the_shifted_sphere_minimum() {
        let bounds = [(-5.0, 5.0); 4];
        let result =
            pso_minimise(shifted_sphere, &bounds, &PsoConfig::default(), |_, _| {}).unwrap();
        for (x, c) in result.best_position.iter().zip([1.0, -2.0, 0.5, 3.0]) {
            assert!((x - c).abs() < 1e-3, "{:?}", result.best_position);
        }
        assert!(result.best_cost < 1e-6);
    }

    /// Rosenbrock's curved valley is slow for a global-best swarm: more iterations per
    /// dimension (the minimum is at (1, …, 1)).
    #[test]
    fn finds_the_rosenbrock_minimum_in_2_to_4_d() {
        for (dim, iterations) in [(2, 400), (3, 1000), (4, 2000)] {
            let bounds = vec![(-2.0, 2.0); dim];
            let config = PsoConfig {
                particles: 40,
                iterations,
                seed: 7,
                ..PsoConfig::default()
            };
            let result = pso_minimise(rosenbrock, &bounds, &config, |_, _| {}).unwrap();
            for x in &result.best_position {
                assert!(
                    (x - 1.0).abs() < 2e-2,
                    "{dim} D: {:?}",
                    result.best_position
                );
            }
            assert!(result.best_cost < 1e-3);
        }
    }

    #[test]
    fn same_seed_same_result_regardless_of_thread_count() {
        let bounds = [(-2.0, 2.0); 3];
        let config = PsoConfig {
            iterations: 50,
            ..PsoConfig::default()
        };
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| pso_minimise(rosenbrock, &bounds, &config, |_, _| {}).unwrap())
        };
        let one = run(1);
        assert_eq!(one, run(2));
        assert_eq!(one, run(1));
        let other_seed = pso_minimise(
            rosenbrock,
            &bounds,
            &PsoConfig {
                seed: 1,
                ..config.clone()
            },
            |_, _| {},
        )
        .unwrap();
        assert_ne!(one.history, other_seed.history);
    }

    #[test]
    fn bounds_are_respected_even_when_the_optimum_is_outside() {
        let bounds = [(-1.0, 1.0), (0.0, 0.5)];
        let seen = Mutex::new(Vec::new());
        let cost = |x: &[f64]| {
            seen.lock().unwrap().push(x.to_vec());
            (x[0] - 10.0).powi(2) + (x[1] + 3.0).powi(2)
        };
        let config = PsoConfig {
            iterations: 40,
            ..PsoConfig::default()
        };
        let result = pso_minimise(cost, &bounds, &config, |_, _| {}).unwrap();
        let seen = seen.into_inner().unwrap();
        assert_eq!(seen.len(), config.particles * config.iterations);
        for x in &seen {
            assert!(
                (-1.0..=1.0).contains(&x[0]) && (0.0..=0.5).contains(&x[1]),
                "{x:?}"
            );
        }
        assert_eq!(result.best_position, vec![1.0, 0.0]);
    }

    #[test]
    fn non_finite_costs_count_as_infinite_and_progress_is_reported() {
        let bounds = [(-3.0, 3.0); 2];
        // NaN on half the box; the true minimum (1, 1) lies in the finite half.
        let cost = |x: &[f64]| {
            if x[0] < 0.0 {
                f64::NAN
            } else {
                shifted_sphere(&[x[0], x[1] - 1.0])
            }
        };
        let mut calls = Vec::new();
        let config = PsoConfig {
            iterations: 60,
            ..PsoConfig::default()
        };
        let result = pso_minimise(cost, &bounds, &config, |i, c| calls.push((i, c))).unwrap();
        assert!(result.best_cost.is_finite() && result.best_position[0] >= 0.0);
        assert!(
            (result.best_position[0] - 1.0).abs() < 1e-3
                && (result.best_position[1] + 1.0).abs() < 1e-3
        );
        assert_eq!(calls.len(), config.iterations);
        for (n, ((i, c), h)) in calls.iter().zip(&result.history).enumerate() {
            assert_eq!((*i, *c), (n + 1, *h));
        }
        assert!(result.history.windows(2).all(|w| w[1] <= w[0]));
    }

    #[test]
    fn invalid_settings_are_errors() {
        let ok = PsoConfig::default();
        assert!(pso_minimise(shifted_sphere, &[], &ok, |_, _| {}).is_err());
        assert!(pso_minimise(shifted_sphere, &[(1.0, 1.0)], &ok, |_, _| {}).is_err());
        assert!(pso_minimise(shifted_sphere, &[(0.0, f64::NAN)], &ok, |_, _| {}).is_err());
        let bad = PsoConfig { particles: 0, ..ok };
        assert!(pso_minimise(shifted_sphere, &[(0.0, 1.0)], &bad, |_, _| {}).is_err());
    }
}
