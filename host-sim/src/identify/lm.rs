//! Levenberg–Marquardt for the identification's least-squares problems: global unknowns (the
//! parameters, bounded) and, for multiple shooting, local unknowns per block of residual rows
//! (a segment's initial state), each seen only by its own block.
//!
//! Marquardt's diagonal scaling; forward-difference Jacobians, one model replay per global
//! unknown (in parallel) and one per local unknown *index* for all blocks at once (a local
//! unknown moves only its block's rows, so one replay perturbing it in every block gives every
//! block's column); the normal equations are solved through the Schur complement of the
//! block-diagonal local part. Global unknowns on a bound that the descent direction pushes
//! outward are held there for the step (a projected step).

use std::ops::Range;

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

/// A least-squares problem: residuals at a point, `None` where the model diverges.
pub(crate) trait Residuals: Sync {
    /// The residual vector at `x` (globals first, then each block's locals in turn).
    fn at(&self, x: &[f64]) -> Option<DVector<f64>>;
}

/// The unknowns of a problem and the residual rows each block of local unknowns moves.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Layout {
    /// Global unknowns (first in `x`).
    pub global: usize,
    /// Local unknowns per block.
    pub local: usize,
    /// Per block, the residual rows its local unknowns move (disjoint).
    pub blocks: Vec<Range<usize>>,
}

impl Layout {
    /// Global unknowns only.
    pub fn global(n: usize) -> Self {
        Self {
            global: n,
            local: 0,
            blocks: Vec::new(),
        }
    }

    fn len(&self) -> usize {
        self.global + self.local * self.blocks.len()
    }
}

/// How a minimisation runs.
#[derive(Clone, Debug)]
pub(crate) struct Settings {
    /// Most iterations (accepted steps, each followed by a Jacobian).
    pub max_iterations: usize,
    /// Most residual evaluations (model replays), Jacobians included.
    pub max_evaluations: usize,
    /// Stop once an accepted step lowers the cost by less than this, relative.
    pub ftol: f64,
    /// Finite-difference step per global unknown, then per local unknown index.
    pub steps: Vec<f64>,
    /// Lower bound per global unknown (locals are free).
    pub lower: Vec<f64>,
    /// Upper bound per global unknown.
    pub upper: Vec<f64>,
}

/// Why a minimisation stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Stop {
    /// The cost stopped falling (relative change below `ftol`, or no step lowers it).
    Converged,
    /// `max_iterations` steps were taken.
    IterationLimit,
    /// `max_evaluations` replays were used.
    Budget,
    /// The Jacobian at an accepted point is not finite.
    NoJacobian,
}

/// The end of a minimisation.
#[derive(Clone, Debug)]
pub(crate) struct Outcome {
    /// The best point.
    pub x: Vec<f64>,
    /// Its residuals.
    pub residuals: DVector<f64>,
    /// The Jacobian of the residuals in the global unknowns there, the locals profiled out
    /// (see [`profiled`]).
    pub jacobian: DMatrix<f64>,
    /// Iterations (accepted steps).
    pub iterations: usize,
    /// Residual evaluations (model replays), Jacobians included.
    pub evaluations: usize,
    /// Why it stopped.
    pub stop: Stop,
}

/// Why a minimisation could not run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Failed {
    /// The model diverges at the start point.
    StartDiverges,
    /// The Jacobian at the start point is not finite.
    NoJacobian,
}

/// The Jacobian: dense in the globals, per block in the locals.
struct Jacobian {
    global: DMatrix<f64>,
    /// Per block: its rows × `local` columns.
    local: Vec<DMatrix<f64>>,
}

/// Forward differences at `x` (backward where the forward point diverges or leaves a bound).
fn jacobian(
    problem: &impl Residuals,
    layout: &Layout,
    x: &[f64],
    r: &DVector<f64>,
    settings: &Settings,
) -> Option<Jacobian> {
    let columns: Vec<Option<DVector<f64>>> = (0..layout.global + layout.local)
        .into_par_iter()
        .map(|c| {
            let h = settings.steps[c];
            let try_step = |h: f64| {
                let mut p = x.to_vec();
                if c < layout.global {
                    p[c] += h;
                } else {
                    // The same local unknown of every block at once.
                    for b in 0..layout.blocks.len() {
                        p[layout.global + b * layout.local + (c - layout.global)] += h;
                    }
                }
                problem.at(&p).map(|rp| (rp - r) / h)
            };
            let forward = c >= layout.global || x[c] + h <= settings.upper[c];
            let first = if forward { h } else { -h };
            try_step(first).or_else(|| try_step(-first))
        })
        .collect();
    let columns: Vec<DVector<f64>> = columns.into_iter().collect::<Option<_>>()?;
    if !columns.iter().all(|c| c.iter().all(|v| v.is_finite())) {
        return None;
    }
    let global = DMatrix::from_columns(&columns[..layout.global]);
    let local = layout
        .blocks
        .iter()
        .map(|rows| {
            DMatrix::from_fn(rows.len(), layout.local, |i, c| {
                columns[layout.global + c][rows.start + i]
            })
        })
        .collect();
    Some(Jacobian { global, local })
}

/// The Jacobian in the globals with the locals profiled out: each block's rows of `J_g` minus
/// their projection on the block's local columns, `J_g − J_b (J_bᵀ J_b)⁻¹ J_bᵀ J_g` (the
/// sensitivity of the residuals to the globals when every block's locals follow them to
/// their optimum). Without locals, `J_g`.
fn profiled(layout: &Layout, j: Jacobian) -> DMatrix<f64> {
    let mut g = j.global;
    for (rows, jb) in layout.blocks.iter().zip(&j.local) {
        let Some(c) = jb.tr_mul(jb).cholesky() else {
            continue;
        };
        let mut block = g.rows_mut(rows.start, rows.len());
        let coefficients = c.solve(&jb.tr_mul(&block));
        block -= jb * coefficients;
    }
    g
}

/// The normal equations `Jᵀ J`, `Jᵀ r` in block form.
struct Normal {
    gg: DMatrix<f64>,
    g: DVector<f64>,
    /// Per block: `J_gᵀ J_b`, `J_bᵀ J_b`, `J_bᵀ r_b`.
    blocks: Vec<(DMatrix<f64>, DMatrix<f64>, DVector<f64>)>,
}

fn normal(layout: &Layout, j: &Jacobian, r: &DVector<f64>) -> Normal {
    let gg = j.global.tr_mul(&j.global);
    let g = j.global.tr_mul(r);
    let blocks = layout
        .blocks
        .iter()
        .zip(&j.local)
        .map(|(rows, jb)| {
            let jg = j.global.rows(rows.start, rows.len());
            let rb = r.rows(rows.start, rows.len());
            (jg.tr_mul(jb), jb.tr_mul(jb), jb.tr_mul(&rb))
        })
        .collect();
    Normal { gg, g, blocks }
}

/// The damped step `(A + λ diag A) δ = −Jᵀ r` over the free globals and every local, or `None`
/// if the system is singular.
fn step(
    layout: &Layout,
    n: &Normal,
    free: &[usize],
    lambda: f64,
    floor: f64,
) -> Option<(DVector<f64>, Vec<DVector<f64>>)> {
    let f = free.len();
    let damp = |m: &mut DMatrix<f64>| {
        for i in 0..m.nrows() {
            m[(i, i)] += lambda * m[(i, i)].max(floor);
        }
    };
    let mut schur = DMatrix::from_fn(f, f, |u, v| n.gg[(free[u], free[v])]);
    damp(&mut schur);
    let mut rhs = DVector::from_fn(f, |u, _| -n.g[free[u]]);
    let mut inverses = Vec::with_capacity(n.blocks.len());
    for (gb, bb, rb) in &n.blocks {
        let mut bb = bb.clone();
        damp(&mut bb);
        let inv = bb.cholesky()?.inverse();
        let gbf = DMatrix::from_fn(f, layout.local, |u, c| gb[(free[u], c)]);
        let w = &gbf * &inv;
        schur -= &w * gbf.transpose();
        rhs += &w * rb;
        inverses.push((inv, gbf));
    }
    let dg = schur.cholesky()?.solve(&rhs);
    let dl = n
        .blocks
        .iter()
        .zip(&inverses)
        .map(|((_, _, rb), (inv, gbf))| inv * (-rb - gbf.tr_mul(&dg)))
        .collect();
    Some((dg, dl))
}

/// Minimise `|r(x)|²` from `x0`, the globals within their bounds.
pub(crate) fn minimise(
    problem: &impl Residuals,
    layout: &Layout,
    x0: &[f64],
    settings: &Settings,
) -> Result<Outcome, Failed> {
    assert_eq!(x0.len(), layout.len());
    let ng = layout.global;
    let clamp = |x: &mut [f64]| {
        for (i, v) in x.iter_mut().enumerate().take(ng) {
            *v = v.clamp(settings.lower[i], settings.upper[i]);
        }
    };
    let mut x = x0.to_vec();
    clamp(&mut x);
    let mut r = problem.at(&x).ok_or(Failed::StartDiverges)?;
    let mut cost = r.norm_squared();
    let per_jacobian = ng + layout.local;
    let mut j = jacobian(problem, layout, &x, &r, settings).ok_or(Failed::NoJacobian)?;
    let mut evaluations = 1 + per_jacobian;
    let mut iterations = 0;
    let mut lambda = 1e-3;
    let finish = |x, r, j: Jacobian, iterations, evaluations, stop| Outcome {
        x,
        residuals: r,
        jacobian: profiled(layout, j),
        iterations,
        evaluations,
        stop,
    };
    loop {
        let n = normal(layout, &j, &r);
        // Globals on a bound that the descent direction −g pushes outward stay there.
        let free: Vec<usize> = (0..ng)
            .filter(|&i| {
                !((x[i] <= settings.lower[i] && n.g[i] > 0.0)
                    || (x[i] >= settings.upper[i] && n.g[i] < 0.0))
            })
            .collect();
        let floor = (0..ng).map(|i| n.gg[(i, i)]).fold(0.0, f64::max) * 1e-12;
        let mut accepted = false;
        while lambda < 1e16 {
            let Some((dg, dl)) = step(layout, &n, &free, lambda, floor) else {
                lambda *= 4.0;
                continue;
            };
            let mut trial = x.clone();
            for (u, &i) in free.iter().enumerate() {
                trial[i] += dg[u];
            }
            for (b, d) in dl.iter().enumerate() {
                for c in 0..layout.local {
                    trial[ng + b * layout.local + c] += d[c];
                }
            }
            clamp(&mut trial);
            let moved = trial
                .iter()
                .zip(&x)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            if moved < 1e-14 {
                return Ok(finish(x, r, j, iterations, evaluations, Stop::Converged));
            }
            // A trial and, if it is accepted, the Jacobian there.
            if evaluations + 1 + per_jacobian > settings.max_evaluations {
                return Ok(finish(x, r, j, iterations, evaluations, Stop::Budget));
            }
            evaluations += 1;
            match problem.at(&trial) {
                Some(rt) if rt.norm_squared() < cost => {
                    let new_cost = rt.norm_squared();
                    let gain = (cost - new_cost) / cost;
                    x = trial;
                    r = rt;
                    cost = new_cost;
                    lambda = (lambda / 3.0).max(1e-12);
                    accepted = true;
                    // The Jacobian at the point returned (the standard errors use it).
                    let Some(jn) = jacobian(problem, layout, &x, &r, settings) else {
                        return Ok(finish(x, r, j, iterations, evaluations, Stop::NoJacobian));
                    };
                    j = jn;
                    evaluations += per_jacobian;
                    iterations += 1;
                    if gain < settings.ftol {
                        return Ok(finish(x, r, j, iterations, evaluations, Stop::Converged));
                    }
                    if iterations >= settings.max_iterations {
                        return Ok(finish(
                            x,
                            r,
                            j,
                            iterations,
                            evaluations,
                            Stop::IterationLimit,
                        ));
                    }
                    break;
                }
                _ => lambda *= 4.0,
            }
        }
        if !accepted {
            // No step lowers the cost: a minimum (within the bounds).
            return Ok(finish(x, r, j, iterations, evaluations, Stop::Converged));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock as least squares: r = (10 (y − x²), 1 − x); minimum at (1, 1).
    struct Rosenbrock;
    impl Residuals for Rosenbrock {
        fn at(&self, x: &[f64]) -> Option<DVector<f64>> {
            Some(DVector::from_vec(vec![
                10.0 * (x[1] - x[0] * x[0]),
                1.0 - x[0],
            ]))
        }
    }

    fn settings(lower: f64, upper: f64, locals: usize) -> Settings {
        Settings {
            max_iterations: 200,
            max_evaluations: 100_000,
            ftol: 1e-15,
            steps: vec![1e-8; 2 + locals],
            lower: vec![lower; 2],
            upper: vec![upper; 2],
        }
    }

    #[test]
    fn finds_the_rosenbrock_minimum() {
        let out = minimise(
            &Rosenbrock,
            &Layout::global(2),
            &[-1.2, 1.0],
            &settings(-5.0, 5.0, 0),
        )
        .unwrap();
        assert_eq!(out.stop, Stop::Converged);
        assert!(
            (out.x[0] - 1.0).abs() < 1e-6 && (out.x[1] - 1.0).abs() < 1e-6,
            "{:?}",
            out.x
        );
    }

    #[test]
    fn stops_at_a_bound_it_is_pushed_against() {
        // Within x, y ≤ 0.5, (1 − x)² is least at x = 0.5 and the other term vanishes at
        // y = x² = 0.25: x ends on its bound, y inside.
        let out = minimise(
            &Rosenbrock,
            &Layout::global(2),
            &[0.0, 0.0],
            &settings(-0.5, 0.5, 0),
        )
        .unwrap();
        assert!((out.x[0] - 0.5).abs() < 1e-12, "{:?}", out.x);
        assert!((out.x[1] - 0.25).abs() < 1e-6, "{:?}", out.x);
    }

    /// Exponential decays `y_b(t) = c_b e^{−k t}` with a shared rate `k` (global) and an
    /// amplitude per block (local): every unknown recovered exactly from noise-free data.
    struct Decays {
        t: Vec<f64>,
        y: Vec<Vec<f64>>,
    }
    impl Residuals for Decays {
        fn at(&self, x: &[f64]) -> Option<DVector<f64>> {
            let k = x[0];
            let r = self
                .y
                .iter()
                .enumerate()
                .flat_map(|(b, y)| {
                    let c = x[1 + b];
                    self.t
                        .iter()
                        .zip(y)
                        .map(move |(t, y)| c * (-k * t).exp() - y)
                })
                .collect::<Vec<_>>();
            Some(DVector::from_vec(r))
        }
    }

    #[test]
    fn shared_and_per_block_unknowns_are_found_together() {
        let t: Vec<f64> = (0..20).map(|i| f64::from(i) * 0.1).collect();
        let amplitudes = [1.0, -2.0, 0.5];
        let y = amplitudes
            .iter()
            .map(|c| t.iter().map(|t| c * (-1.7 * t).exp()).collect())
            .collect();
        let problem = Decays { t, y };
        let layout = Layout {
            global: 1,
            local: 1,
            blocks: vec![0..20, 20..40, 40..60],
        };
        let s = Settings {
            max_iterations: 100,
            max_evaluations: 100_000,
            ftol: 1e-20,
            steps: vec![1e-8, 1e-8],
            lower: vec![0.0],
            upper: vec![10.0],
        };
        let out = minimise(&problem, &layout, &[1.0, 0.8, -1.5, 0.7], &s).unwrap();
        assert!((out.x[0] - 1.7).abs() < 1e-7, "{:?}", out.x);
        for (b, c) in amplitudes.iter().enumerate() {
            assert!((out.x[1 + b] - c).abs() < 1e-7, "{:?}", out.x);
        }
    }
}
