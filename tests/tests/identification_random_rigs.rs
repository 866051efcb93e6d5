//! The documented identification on rigs the project has never seen.
//!
//! Per plant kind, 50 seeded random "true" rigs: every parameter the default `--fit` set
//! identifies drawn independently and uniformly within ±25 % of the paper rig's. Each records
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
//! - none succeeds with a parameter more than 5 % off;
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

/// The documented excitation of `plant` on the paper rig with `truth`'s factors, noisy, with
/// counter readings, as the CSV `run --csv` writes.
fn record(plant: PlantKind, truth: &[(String, f64)], seed: u64) -> String {
    let (controller, scenario) = match plant {
        PlantKind::Trms => (ControllerId::Lqr, "trms-prbs"),
        PlantKind::Tras => (ControllerId::Dilqr, "tras-prbs"),
    };
    let mut options = RunOptions::new(plant).with(controller, scenario);
    options.rig = Some(Rig::read(&paper_rig_path(plant)).unwrap());
    options.noise_std = 1e-3;
    options.quantise = true;
    options.seed = seed;
    let setup = Setup::new(&options).unwrap();
    let mut true_plant = setup.plant;
    true_plant.scale_physical(|name| {
        truth
            .iter()
            .find(|(k, _)| k == name)
            .map_or(1.0, |&(_, f)| f)
    });
    let mut csv = CsvWriter::new(Vec::new(), plant).unwrap();
    setup.metrics(&true_plant, &mut csv).unwrap();
    String::from_utf8(csv.into_inner()).unwrap()
}

/// One rig's outcome.
struct Case {
    /// `Some`: the fit succeeded; per key (true factor, fitted factor, standard error of it).
    fitted: Option<Vec<(String, f64, f64, f64)>>,
    /// A failed fit's reason.
    failure: Option<String>,
    /// `--out` exists after the command.
    wrote: bool,
}

fn identify_case(plant: PlantKind, case: u64) -> Case {
    let keys: Vec<String> = identify::default_keys(plant)
        .split(',')
        .map(String::from)
        .collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(0x1d_2025 + case);
    let truth: Vec<(String, f64)> = keys
        .iter()
        .map(|k| (k.clone(), 1.0 + SPREAD * rng.random_range(-1.0..=1.0)))
        .collect();
    let log = temp(&format!("{}-{case}.csv", plant.name()));
    let out = temp(&format!("{}-{case}.toml", plant.name()));
    std::fs::write(&log, record(plant, &truth, case)).unwrap();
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
            .map(|((key, f), p)| {
                assert_eq!(p["key"], key.as_str());
                let factor = p["factor"].as_f64().unwrap();
                let se = p["relative_std_error"].as_f64().unwrap() * factor;
                (key.clone(), *f, factor, se)
            })
            .collect()
    });
    Case {
        fitted,
        failure: outcome.failure,
        wrote,
    }
}

fn check_plant(plant: PlantKind) {
    let cases: Vec<Case> = (0..RIGS)
        .into_par_iter()
        .map(|case| identify_case(plant, case))
        .collect();
    let mut good = 0;
    let mut worst: (f64, String) = (0.0, String::new());
    let (mut within, mut counted) = (0, 0);
    for (i, case) in cases.iter().enumerate() {
        match &case.fitted {
            None => {
                println!(
                    "{} rig {i}: failed: {}",
                    plant.name(),
                    case.failure.as_ref().unwrap()
                );
                assert!(!case.wrote, "rig {i}: a failed fit wrote --out");
            }
            Some(parameters) => {
                assert!(case.wrote, "rig {i}: a successful fit wrote no --out");
                let mut accurate = true;
                for (key, truth, factor, se) in parameters {
                    let error = (factor - truth).abs();
                    let relative = error / truth;
                    assert!(
                        relative <= 0.05,
                        "{} rig {i}: {key} succeeded {:.2} % off the truth",
                        plant.name(),
                        100.0 * relative
                    );
                    if error > (0.02 * truth).max(3.0 * se) {
                        accurate = false;
                        println!(
                            "{} rig {i}: {key} {:.2} % off, {:.1} standard errors",
                            plant.name(),
                            100.0 * relative,
                            error / se
                        );
                    }
                    within += usize::from(error <= 3.0 * se);
                    counted += 1;
                    if relative > worst.0 {
                        worst = (relative, format!("rig {i} {key}"));
                    }
                }
                good += usize::from(accurate);
            }
        }
    }
    let coverage = within as f64 / counted.max(1) as f64;
    println!(
        "| {} | {good} of {RIGS} | {:.2} % ({}) | {:.1} % within 3 s.e. |",
        plant.name(),
        100.0 * worst.0,
        worst.1,
        100.0 * coverage
    );
    assert!(good >= 49, "{}: {good} of {RIGS} identified", plant.name());
    assert!(
        coverage >= 0.9,
        "{}: the truth within 3 standard errors for {:.1} % of the parameters",
        plant.name(),
        100.0 * coverage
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
