//! The documented identification on rigs the project has never seen.
//!
//! Per plant kind, 50 seeded random "true" rigs: every parameter the default `--fit` set
//! identifies drawn independently and uniformly within ±25 % of the paper rig's, and on every
//! second rig each motor lag uniform in 0–100 ms (the paper rig's are 0, as on the others). Each
//! records
//! the documented excitation (`trms-prbs` with `lqr`, `tras-prbs` with `dilqr`, as
//! docs/identification.md) through the `run --csv` writer, with 1 mrad of angle noise and the
//! encoders reporting as quadrature counters (`--quantise`: truncated counts). Then the
//! documented command, `identify --rig <paper rig> --log LOG.csv --out FITTED.toml` (through
//! `twinrotor_sim::cli::identify::run`, the command without its printing), fits it from the
//! paper rig. Required:
//!
//! - at least 49 of 50 succeed with every fitted parameter within 2 % of the truth, or within
//!   3 of its reported standard errors where that is larger;
//! - every other one fails (a non-zero exit) and writes no `--out`;
//! - none succeeds with a parameter more than 5 % off (a lag: 5 % or 1 ms, the fit's floor for
//!   a determined lag, since 5 % of a lag of 0 is nothing);
//! - over all succeeded fits, the truth lies within 3 reported standard errors for at least
//!   90 % of the parameters.
//!
//! `cargo test -p twinrotor-tests --test identification_random_rigs -- --nocapture` prints the
//! table per plant.

use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use twinrotor_rig::Rig;
use twinrotor_sim::cli::identify::{self, Args};
use twinrotor_sim::controllers::ControllerId;
use twinrotor_sim::identify::{Readings, Thresholds};
use twinrotor_sim::run::{RunOptions, Setup};
use twinrotor_sim::scenario::PlantKind;
use twinrotor_sim::sim::CsvWriter;

const RIGS: u64 = 50;
const SPREAD: f64 = 0.25;
/// The longest motor lag drawn, s.
const MAX_LAG_S: f64 = 0.1;
/// A lag's error allowed on top of the relative ones, s: the fit's floor for a determined lag.
const LAG_FLOOR_S: f64 = 1e-3;

/// One drawn parameter: a factor on the paper rig's value, or a motor lag in s.
#[derive(Clone, Copy, Debug)]
enum Truth {
    Factor(f64),
    Lag(f64),
}

fn paper_rig_path(plant: PlantKind) -> PathBuf {
    let file = match plant {
        PlantKind::Trms => "taskin-quanser-2dof.toml",
        PlantKind::Tras => "inteco-tras.toml",
    };
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../rigs")
        .join(file)
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("twinrotor-random-rigs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// An excitation: its plant, scenario and controller (`None`: open loop).
#[derive(Clone, Copy, Debug)]
struct Excitation {
    plant: PlantKind,
    scenario: &'static str,
    controller: Option<ControllerId>,
}

/// The documented excitation of each plant (docs/identification.md, docs/your-own-rig.md).
const DOCUMENTED: [Excitation; 2] = [
    Excitation {
        plant: PlantKind::Trms,
        scenario: "trms-prbs",
        controller: Some(ControllerId::Lqr),
    },
    Excitation {
        plant: PlantKind::Tras,
        scenario: "tras-prbs",
        controller: Some(ControllerId::Dilqr),
    },
];

/// `excitation` on the paper rig with `truth`'s factors, noisy, with counter readings, as the
/// CSV `run --csv` writes.
fn record(excitation: Excitation, truth: &[(String, Truth)], seed: u64) -> String {
    let plant = excitation.plant;
    let mut options = RunOptions::new(plant);
    options.controller = excitation.controller;
    options.scenario = Some(excitation.scenario.into());
    options.rig = Some(Rig::read(&paper_rig_path(plant)).unwrap());
    options.noise_std = 1e-3;
    options.quantise = true;
    options.seed = seed;
    let setup = Setup::new(&options).unwrap();
    let mut true_plant = setup.plant;
    true_plant.scale_physical(|name| match truth.iter().find(|(k, _)| k == name) {
        Some(&(_, Truth::Factor(f))) => f,
        _ => 1.0,
    });
    let lag = true_plant
        .lag_names()
        .map(|name| match truth.iter().find(|(k, _)| k == name) {
            Some(&(_, Truth::Lag(seconds))) => seconds,
            _ => 0.0,
        });
    let true_plant = true_plant.with_motor_lag(lag);
    let mut csv = CsvWriter::new(Vec::new(), plant).unwrap();
    setup.metrics(&true_plant, &mut csv).unwrap();
    String::from_utf8(csv.into_inner()).unwrap()
}

/// One fitted parameter: key, truth, fitted, standard error, whether a lag.
type Fitted = (String, f64, f64, f64, bool);

/// One rig's outcome.
struct Case {
    /// `Some`: the fit succeeded; per key (truth, fitted, standard error of it, lag or not):
    /// factors on the paper rig's value, lags in s.
    fitted: Option<Vec<Fitted>>,
    /// A failed fit's reason.
    failure: Option<String>,
    /// `--out` exists after the command.
    wrote: bool,
}

fn identify_case(excitation: Excitation, case: u64) -> Case {
    let plant = excitation.plant;
    let keys: Vec<String> = identify::default_keys(plant)
        .split(',')
        .map(String::from)
        .collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(0x1d_2025 + case);
    let lagged = case % 2 == 1;
    let truth: Vec<(String, Truth)> = keys
        .iter()
        .map(|k| {
            let truth = if k.starts_with("lag_") {
                Truth::Lag(if lagged {
                    rng.random_range(0.0..=MAX_LAG_S)
                } else {
                    0.0
                })
            } else {
                Truth::Factor(1.0 + SPREAD * rng.random_range(-1.0..=1.0))
            };
            (k.clone(), truth)
        })
        .collect();
    let log = temp(&format!("{}-{case}.csv", excitation.scenario));
    let out = temp(&format!("{}-{case}.toml", excitation.scenario));
    std::fs::write(&log, record(excitation, &truth, case)).unwrap();
    let defaults = Thresholds::default();
    let args = Args {
        rig: paper_rig_path(plant),
        log: log.clone(),
        fit: None,
        out: out.clone(),
        validate: None,
        readings: Readings::Auto,
        max_nrmse: defaults.max_nrmse,
        max_std_error: 100.0 * defaults.max_relative_std_error,
        write_anyway: false,
        plot: None,
        iterations: 100,
        substeps: 1,
        json: true,
    };
    let outcome = identify::run(&args).unwrap();
    std::fs::remove_file(&log).unwrap();
    let wrote = out.exists();
    if wrote {
        std::fs::remove_file(&out).unwrap();
    }
    let json: serde_json::Value = serde_json::from_str(&outcome.report).unwrap();
    let fitted = outcome.failure.is_none().then(|| {
        truth
            .iter()
            .zip(json["parameters"].as_array().unwrap())
            .map(|((key, truth), p)| {
                assert_eq!(p["key"], key.as_str());
                match *truth {
                    Truth::Factor(f) => {
                        let factor = p["factor"].as_f64().unwrap();
                        let se = p["relative_std_error"].as_f64().unwrap() * factor;
                        (key.clone(), f, factor, se, false)
                    }
                    Truth::Lag(seconds) => {
                        let fitted = p["fitted"].as_f64().unwrap();
                        let se = p["std_error"].as_f64().unwrap();
                        (key.clone(), seconds, fitted, se, true)
                    }
                }
            })
            .collect()
    });
    Case {
        fitted,
        failure: outcome.failure,
        wrote,
    }
}

/// How the rigs of one excitation did.
struct Summary {
    /// Succeeded with every parameter within 2 % or 3 standard errors of the truth.
    good: usize,
    /// Failed (non-zero exit), none of them having written `--out`.
    failed: usize,
    /// The largest relative error of a succeeded fit's factor, and where.
    worst: (f64, String),
    /// The largest error of a succeeded fit's lag, s, and where.
    worst_lag: (f64, String),
    /// Parameters of succeeded fits within 3 standard errors of the truth, of all of them.
    within: (usize, usize),
}

/// Identify `RIGS` random rigs recorded with `excitation`, checking what every fit must do
/// (a failure writes no `--out`; a success is never more than 5 % off), and print the table row.
fn sweep(excitation: Excitation) -> Summary {
    let name = excitation.scenario;
    let cases: Vec<Case> = (0..RIGS)
        .into_par_iter()
        .map(|case| identify_case(excitation, case))
        .collect();
    let mut summary = Summary {
        good: 0,
        failed: 0,
        worst: (0.0, String::new()),
        worst_lag: (0.0, String::new()),
        within: (0, 0),
    };
    for (i, case) in cases.iter().enumerate() {
        let Some(parameters) = &case.fitted else {
            println!("{name} rig {i}: failed: {}", case.failure.as_ref().unwrap());
            assert!(!case.wrote, "{name} rig {i}: a failed fit wrote --out");
            summary.failed += 1;
            continue;
        };
        assert!(
            case.wrote,
            "{name} rig {i}: a successful fit wrote no --out"
        );
        let mut accurate = true;
        for &(ref key, truth, fitted, se, lag) in parameters {
            let error = (fitted - truth).abs();
            let relative = error / truth;
            let floor = if lag { LAG_FLOOR_S } else { 0.0 };
            assert!(
                error <= (0.05 * truth).max(floor),
                "{name} rig {i}: {key} succeeded {error:.3e} off the truth {truth:.3e}",
            );
            if error > (0.02 * truth).max(3.0 * se) {
                accurate = false;
                println!(
                    "{name} rig {i}: {key} {:.2} % off, {:.1} standard errors",
                    100.0 * relative,
                    error / se
                );
            }
            summary.within.0 += usize::from(error <= 3.0 * se);
            summary.within.1 += 1;
            if lag && error > summary.worst_lag.0 {
                summary.worst_lag = (error, format!("rig {i} {key}"));
            } else if !lag && relative > summary.worst.0 {
                summary.worst = (relative, format!("rig {i} {key}"));
            }
        }
        summary.good += usize::from(accurate);
    }
    println!(
        "| `{name}` | {} of {RIGS} | {} | {:.2} % ({}) | {:.2} ms ({}) | {:.1} % |",
        summary.good,
        summary.failed,
        100.0 * summary.worst.0,
        summary.worst.1,
        1e3 * summary.worst_lag.0,
        summary.worst_lag.1,
        100.0 * summary.within.0 as f64 / summary.within.1.max(1) as f64
    );
    summary
}

/// The requirements of the module docs on the documented excitation of `plant`.
fn check_plant(plant: PlantKind) {
    let excitation = DOCUMENTED.into_iter().find(|e| e.plant == plant).unwrap();
    let summary = sweep(excitation);
    assert!(
        summary.good >= 49,
        "{}: {} of {RIGS} identified",
        plant.name(),
        summary.good
    );
    let (within, counted) = summary.within;
    assert!(
        within as f64 >= 0.9 * counted as f64,
        "{}: the truth within 3 standard errors for {within} of {counted} parameters",
        plant.name()
    );
}

#[test]
fn the_trms_is_identified_from_rigs_25_percent_off() {
    check_plant(PlantKind::Trms);
}

#[test]
fn the_tras_is_identified_from_rigs_25_percent_off() {
    check_plant(PlantKind::Tras);
}

/// Every excitation scenario of docs/identification.md, the same 50 rigs per plant (about 6
/// minutes in a release build, hence not in the plain test run): the table of
/// docs/identification.md §Accuracy. Each fit must still fail without writing `--out` or
/// succeed within 5 %.
///
/// `cargo test --release -p twinrotor-tests --test identification_random_rigs -- --ignored
/// --nocapture`
#[test]
#[ignore = "6 minutes in release: the table of docs/identification.md, run on demand"]
fn every_excitation_scenario() {
    println!("| experiment | succeeded | failed | worst error | worst lag error | within 3 s.e. |");
    for (plant, scenario, controller) in [
        (PlantKind::Trms, "trms-prbs", Some(ControllerId::Lqr)),
        (PlantKind::Trms, "trms-prbs-open", None),
        (PlantKind::Trms, "trms-chirp", Some(ControllerId::Lqr)),
        (PlantKind::Tras, "tras-prbs", Some(ControllerId::Dilqr)),
        (PlantKind::Tras, "tras-prbs-open", None),
        (PlantKind::Tras, "tras-chirp", Some(ControllerId::Dilqr)),
    ] {
        sweep(Excitation {
            plant,
            scenario,
            controller,
        });
    }
}
