//! `twinrotor-sim tune`: PSO tuning of a controller's parameters on the nonlinear closed loop
//! (parameter sets, bounds and costs: [`crate::tuning`]).
//!
//! Standard output is deterministic for a given seed (the swarm is evaluated in parallel but
//! updated in a fixed order); the progress bar and the wall time go to standard error.

use crate::cli::CliError;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use twinrotor_design::PsoConfig;

use crate::controllers::ControllerId;
use crate::controllers::ControllerPlant as _;
use crate::metrics::Window;
use crate::report::axis_metrics_of;
use crate::rig::RigArg;
use crate::robust::{SweepConfig, sample_plants};
use crate::run::PlantModel;
use crate::scenario::PlantKind;
use crate::tuning::{
    self, Aggregate, BoundOverride, Cost, DEFAULT_DURATION, Problem, Provenance, Scale,
    TunedParams, at_bounds,
};

/// Arguments of `tune`.
#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Controller (the plant it is designed for in parentheses).
    #[arg(long, value_enum)]
    pub controller: ControllerId,
    /// Plant (default: the controller's).
    #[arg(long, value_enum)]
    pub plant: Option<PlantKind>,
    /// Cost: st+ov (Eq. 24: 5 % settling time s + overshoot %, an unsettled axis costs the
    /// window length + 100 + its final error in % of the step), iae, itae, the effort terms
    /// iac (integral of |command|, V s on the trms) and tv (total variation of the command, V
    /// on the trms), or a weighted sum such as iae:1,st+ov:0.1 or iae,tv:0.01; summed over
    /// both axes (docs/tuning.md).
    #[arg(long, default_value = "st+ov")]
    pub cost: Cost,
    /// Swarm size (at most 1000).
    #[arg(long, default_value_t = 30)]
    pub particles: usize,
    /// PSO iterations (the paper: 100; at most 10000).
    #[arg(long, default_value_t = 100)]
    pub iterations: usize,
    /// Seed of the PSO (same seed, same result).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The scenario (`--scenario NAME` or `--scenario-file FILE.toml`).
    #[command(flatten)]
    pub scenario: super::shared::ScenarioArgs,
    /// Run length of each evaluation, s.
    #[arg(long, default_value_t = DEFAULT_DURATION)]
    pub duration: f64,
    /// Control period, s (default: the rig's `[control] period_s`).
    #[arg(long)]
    pub dt: Option<f64>,
    /// Write the best parameters as a tuned-parameter JSON file (read by `export --from`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Robust tuning: take the cost over this many plants, every physical parameter uniform in
    /// nominal x [1 - spread, 1 + spread] (drawn once from --seed, the same plants for every
    /// particle; see `robust`).
    #[arg(long)]
    pub robust: Option<usize>,
    /// Parameter spread of the robust tuning's plants, in [0, 1) (default 0.2).
    #[arg(long)]
    pub spread: Option<f64>,
    /// Robust tuning: minimise the worst plant's cost instead of the mean.
    #[arg(long)]
    pub worst_case: bool,
    /// What the controller measures in every run: `ideal`, the true angles and rates;
    /// `encoder`, encoder counts through the firmware runtime as `run --sensor encoder` (at
    /// the rig's period; with --robust on every plant), so that the cost sees the chatter of a
    /// high gain.
    #[arg(long, value_enum, default_value_t)]
    pub sensor: super::encoder::SensorModel,
    /// Search range of one parameter instead of its default, NAME=LOW:HIGH, e.g. q1=1:1e5
    /// (repeatable; within the values a tuned-parameter file may give).
    #[arg(long = "bound", value_name = "NAME=LOW:HIGH")]
    pub bounds: Vec<BoundOverride>,
    /// No progress bar or timing on standard error (warnings are still printed).
    #[arg(long)]
    pub quiet: bool,
    /// The rig (`--rig FILE`).
    #[command(flatten)]
    pub rig: RigArg,
}

/// The robust part of a tuning: how many plants, their spread, how costs combine.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Robustness {
    plants: usize,
    spread: f64,
    aggregate: Aggregate,
}

/// Run the subcommand.
pub fn execute(args: &Args) -> Result<(), CliError> {
    let kind = args.controller;
    let plant = args.plant.unwrap_or(kind.plant());
    if plant != kind.plant() {
        return Err(CliError::from(format!(
            "controller '{}' is for the {}, not the {}",
            kind.name(),
            kind.plant().name(),
            plant.name()
        )));
    }
    let scenario = args.scenario.resolve(plant)?;
    if scenario.command.is_some() {
        return Err(CliError::from(format!(
            "scenario '{}' is open loop: there is no controller to tune",
            scenario.name
        )));
    }
    let rig = args.rig.load(plant)?;
    let dt = args.dt.unwrap_or(rig.control.period_s);
    if dt.is_finite() && dt > 0.0 {
        scenario.check_against(dt, &rig.plausibility.reference_angle)?;
    }
    let mut problem = Problem::new(kind, scenario, dt, args.duration, args.cost.clone())?
        .on_rig(rig)?
        .with_bounds(&args.bounds)?;
    let encoders = args.sensor == super::encoder::SensorModel::Encoder;
    if encoders {
        if args.dt.is_some() {
            return Err("--dt cannot be combined with --sensor encoder (the firmware runtime runs at the rig's period)".into());
        }
        problem = problem.through_encoders()?;
    }
    if args.robust.is_none() && (args.spread.is_some() || args.worst_case) {
        return Err("--spread and --worst-case apply to robust tuning: add --robust N".into());
    }
    if args.robust == Some(0) {
        return Err(CliError::from(format!(
            "--robust takes the number of plants, 1 to {}",
            crate::robust::MAX_SAMPLES
        )));
    }
    let robustness = args.robust.map(|plants| Robustness {
        plants,
        spread: args.spread.unwrap_or(0.2),
        aggregate: if args.worst_case {
            Aggregate::Worst
        } else {
            Aggregate::Mean
        },
    });
    let plants = robustness.map_or(1, |r| r.plants);
    tuning::check_budget(
        args.particles,
        args.iterations,
        plants,
        problem.sim().ticks(),
    )?;
    if let Some(r) = robustness {
        let sweep = SweepConfig {
            samples: r.plants,
            spread: r.spread,
            seed: args.seed,
        };
        sweep.validate(problem.sim().ticks())?;
        let nominal = PlantModel::of_rig(problem.rig(), false)?;
        let sampled = sample_plants(&nominal, r.spread, args.seed, r.plants);
        problem = problem.robust(sampled.into_iter().map(|s| s.plant).collect(), r.aggregate)?;
    }
    let pso = PsoConfig {
        particles: args.particles,
        iterations: args.iterations,
        seed: args.seed,
        ..PsoConfig::default()
    };
    // Fail on an unwritable --out before the search, not after it.
    if let Some(path) = &args.out {
        std::fs::File::create(path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }

    let bar = if args.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(args.iterations as u64)
    };
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} iterations, best cost {msg} [{elapsed}]")
    {
        bar.set_style(style);
    }
    let started = Instant::now();
    let result = tuning::tune(&problem, &pso, |iteration, best| {
        bar.set_position(iteration as u64);
        bar.set_message(format!("{best:.6}"));
    })?;
    bar.finish_and_clear();
    if !args.quiet {
        eprintln!(
            "PSO: {} runs in {:.2} s",
            args.particles * args.iterations * plants,
            started.elapsed().as_secs_f64()
        );
    }

    crate::out!("{}", summary(&problem, &pso, &result)?);
    // At a bound: the optimum may lie beyond it, or only the bound holds a gain back.
    let hits = if result.cost.is_finite() {
        at_bounds(problem.parameters(), &result.values)
    } else {
        Vec::new()
    };
    for hit in &hits {
        eprintln!("warning: {}", hit.message());
    }
    if let Some(path) = &args.out {
        let params = TunedParams {
            controller: kind,
            dt,
            values: result.values.clone(),
            tuning: Some(Provenance {
                cost: args.cost.to_string(),
                best_cost: result.cost,
                scenario: problem.scenario().name.into(),
                duration: args.duration,
                particles: args.particles,
                iterations: args.iterations,
                seed: args.seed,
                history: result.history.clone(),
            }),
        };
        let mut json = params.to_json();
        if let Some(r) = robustness {
            // Provenance only: a reader needs the parameters, not how they were found.
            json["tuning"]["robust"] = serde_json::json!({
                "plants": r.plants,
                "spread": r.spread,
                "aggregate": r.aggregate.name(),
            });
        }
        if encoders {
            json["tuning"]["sensor"] = "encoder".into();
        }
        if !args.bounds.is_empty() {
            json["tuning"]["bounds"] = problem
                .parameters()
                .iter()
                .filter(|p| args.bounds.iter().any(|b| b.name == p.name))
                .map(|p| (p.name.to_string(), serde_json::json!([p.low, p.high])))
                .collect::<serde_json::Map<_, _>>()
                .into();
        }
        if !hits.is_empty() {
            json["tuning"]["at_bound"] = hits.iter().map(|h| h.to_json()).collect();
        }
        let text = serde_json::to_string_pretty(&json)?;
        std::fs::write(path, text + "\n")
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    if !result.cost.is_finite() {
        return Err("no parameter set in the search box gave a finite cost".into());
    }
    Ok(())
}

/// The report on standard output: settings, best cost and parameters, the best run's metrics.
fn summary(problem: &Problem, pso: &PsoConfig, result: &tuning::Tuned) -> Result<String, CliError> {
    let kind = problem.kind();
    let scenario = problem.scenario();
    let sim = problem.sim();
    let mut s = format!(
        "tune {} on the {}: scenario {}, {} s at dt = {} s, cost {}\n",
        kind.name(),
        kind.plant().name(),
        scenario.name,
        sim.duration,
        sim.dt,
        problem.cost()
    );
    if problem.encoders() {
        s += "sensor: encoder counts through the firmware runtime (run --sensor encoder)\n";
    }
    if problem.plants().len() > 1 {
        s += &format!(
            "robust: cost = {} over {} sampled plants (drawn with seed {})\n",
            problem.aggregate().name(),
            problem.plants().len(),
            pso.seed
        );
    }
    s += &format!(
        "PSO: {} particles x {} iterations, seed {}\nbest cost: {}\nparameters:\n",
        pso.particles, pso.iterations, pso.seed, result.cost
    );
    for (p, v) in problem.parameters().iter().zip(&result.values) {
        let scale = match p.scale {
            Scale::Linear => "linear",
            Scale::Log => "log",
        };
        s += &format!(
            "  {:<6} = {:<22} {} (search [{}, {}], {scale})\n",
            p.name, v, p.description, p.low, p.high
        );
    }
    if !result.cost.is_finite() {
        return Ok(s);
    }
    let trajectory = problem.simulate(&result.values)?;
    let metrics = axis_metrics_of(&trajectory, scenario);
    let cell = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
    s += "best run (nominal plant):\n";
    // The total variation too once effort matters (the line stays as it was otherwise).
    let effort = problem.encoders()
        || problem
            .cost()
            .terms()
            .iter()
            .any(|(t, _)| matches!(t, tuning::CostTerm::Iac | tuning::CostTerm::Tv));
    for (i, (axis, m)) in kind.plant().axes().iter().zip(&metrics).enumerate() {
        let w = &scenario.windows[i];
        let itae = tuning::itae(&trajectory.axis(i), &Window::new(w.start, w.end));
        s += &format!(
            "  {axis:<10} settling 5 % {} s, overshoot {} %, IAE {:.4}, ITAE {:.4}, IAC {:.4}",
            cell(m.settling_time_5),
            cell(m.overshoot_pct),
            m.iae,
            itae,
            m.iac
        );
        if effort {
            s += &format!(", TV {:.4}", m.tv);
        }
        s += "\n";
    }
    Ok(s)
}
