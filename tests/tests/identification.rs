//! Identification recovers known parameters from simulated experiments.
//!
//! Each log is recorded as a user would record it: the excitation scenario through the CSV
//! writer of `run --csv` on a plant whose parameters differ from the shipped rig file's
//! (`rigs/`) by up to ±15 %, then read back and fitted starting from that rig file. Noise-free, the fit must
//! recover every factor to 1e-4 relative; with the rig's encoder quantisation and 1 mrad of
//! angle noise, to 2 %. The fitted sets are what the angles can tell apart (module docs of
//! `twinrotor_sim::identify`): on the TRMS the inertias, dampings and the four motor torque
//! constants, with the mass and the arm known; on the TRAS the inertias, frictions, rotor
//! inertias and the gravity terms, with the arms and the rotor curves known.
//!
//! `cargo test -p twinrotor-tests --test identification -- --nocapture` prints the table of
//! recovered factors.

use std::path::Path;

use twinrotor_rig::Rig;
use twinrotor_sim::controllers::ControllerId;
use twinrotor_sim::identify::{Estimate, ExperimentLog, Fit, FitOptions, Readings, identify};
use twinrotor_sim::run::{PlantModel, RunOptions, Setup};
use twinrotor_sim::scenario::PlantKind;
use twinrotor_sim::sim::CsvWriter;

/// The true plant's parameters relative to the paper rig: `(key, factor)`.
const TRMS_TRUTH: [(&str, f64); 8] = [
    ("j_p", 1.12),
    ("j_y", 0.90),
    ("b_p", 1.08),
    ("b_y", 0.87),
    ("k_pp", 0.94),
    ("k_py", 1.15),
    ("k_yy", 1.10),
    ("k_yp", 0.88),
];

const TRAS_TRUTH: [(&str, f64); 8] = [
    ("j_h", 1.10),
    ("j_v", 0.92),
    ("k_h", 1.15),
    ("k_v", 0.87),
    ("i_h", 1.08),
    ("i_v", 0.90),
    ("g_cos", 1.12),
    ("g_sin", 0.89),
];

/// The shipped rig file of `plant`, read from `rigs/`.
fn shipped_rig(plant: PlantKind) -> Rig {
    let file = match plant {
        PlantKind::Trms => "taskin-quanser-2dof.toml",
        PlantKind::Tras => "inteco-tras.toml",
    };
    Rig::read(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../rigs")
            .join(file),
    )
    .unwrap()
}

/// Record `scenario` with `controller` (none: open loop) on the shipped rig changed by
/// `truth`, as CSV text.
fn record(
    plant: PlantKind,
    controller: Option<ControllerId>,
    scenario: &str,
    truth: &[(&str, f64)],
    noisy: bool,
) -> String {
    let mut options = RunOptions::new(plant);
    options.controller = controller;
    options.scenario = Some(scenario.into());
    options.rig = Some(shipped_rig(plant));
    if noisy {
        options.noise_std = 1e-3;
        options.quantise = true;
        options.seed = 11;
    }
    let setup = Setup::new(&options).unwrap();
    let mut true_plant = setup.plant;
    true_plant.scale_physical(|name| {
        truth
            .iter()
            .find(|(k, _)| *k == name)
            .map_or(1.0, |&(_, f)| f)
    });
    let mut csv = CsvWriter::new(Vec::new(), plant).unwrap();
    setup.metrics(&true_plant, &mut csv).unwrap();
    String::from_utf8(csv.into_inner()).unwrap()
}

fn fit(plant: PlantKind, log: &str, truth: &[(&str, f64)]) -> Fit {
    let log = ExperimentLog::parse(log, plant).unwrap();
    let options = FitOptions::new(truth.iter().map(|(k, _)| k.to_string()).collect());
    let started = std::time::Instant::now();
    let start = PlantModel::of_rig(&shipped_rig(plant), false).unwrap();
    let fit = identify(&start, &log, &options).unwrap();
    println!(
        "{} ({} rows): {:.1} s, {} simulations, {:?}; NRMSE {:.2e} / {:.2e} (start {:.3} / {:.3})",
        plant.name(),
        log.len(),
        started.elapsed().as_secs_f64(),
        fit.simulations,
        fit.verdict,
        fit.nrmse[0],
        fit.nrmse[1],
        fit.nrmse_start[0],
        fit.nrmse_start[1],
    );
    fit
}

/// The largest relative error of the fitted factors, after printing them.
fn worst_error(fit: &Fit, truth: &[(&str, f64)]) -> f64 {
    println!("| key | true factor | fitted | rel. error | std. error (rel.) |");
    let mut worst: f64 = 0.0;
    for (p, &(key, factor)) in fit.parameters.iter().zip(truth) {
        assert_eq!(p.key, key);
        let (fitted, std_error) = p.factor().unwrap();
        let error = (fitted / factor - 1.0).abs();
        println!(
            "| {key} | {factor} | {fitted:.7} | {error:.2e} | {:.2e} |",
            std_error / fitted
        );
        worst = worst.max(error);
    }
    worst
}

#[test]
fn trms_parameters_recovered_noise_free_and_noisy() {
    let clean = fit(
        PlantKind::Trms,
        &record(
            PlantKind::Trms,
            Some(ControllerId::Lqr),
            "trms-prbs",
            &TRMS_TRUTH,
            false,
        ),
        &TRMS_TRUTH,
    );
    assert_eq!(clean.verdict, Ok(()));
    let worst = worst_error(&clean, &TRMS_TRUTH);
    assert!(worst < 1e-4, "noise-free: worst relative error {worst:e}");
    assert!(clean.nrmse.iter().all(|&e| e < 1e-4), "{:?}", clean.nrmse);

    let noisy = fit(
        PlantKind::Trms,
        &record(
            PlantKind::Trms,
            Some(ControllerId::Lqr),
            "trms-prbs",
            &TRMS_TRUTH,
            true,
        ),
        &TRMS_TRUTH,
    );
    let worst = worst_error(&noisy, &TRMS_TRUTH);
    assert!(worst < 0.02, "noisy: worst relative error {worst}");
    // The standard errors describe the actual errors: each within 4 sigma.
    for (p, &(_, factor)) in noisy.parameters.iter().zip(&TRMS_TRUTH) {
        let (fitted, std_error) = p.factor().unwrap();
        assert!(
            (fitted - factor).abs() < 4.0 * std_error,
            "{}: {fitted} vs {factor} with std error {std_error}",
            p.key,
        );
    }
}

#[test]
fn tras_parameters_recovered_noise_free_and_noisy() {
    let clean = fit(
        PlantKind::Tras,
        &record(
            PlantKind::Tras,
            Some(ControllerId::Dilqr),
            "tras-prbs",
            &TRAS_TRUTH,
            false,
        ),
        &TRAS_TRUTH,
    );
    assert_eq!(clean.verdict, Ok(()));
    let worst = worst_error(&clean, &TRAS_TRUTH);
    assert!(worst < 1e-4, "noise-free: worst relative error {worst:e}");

    let noisy = fit(
        PlantKind::Tras,
        &record(
            PlantKind::Tras,
            Some(ControllerId::Dilqr),
            "tras-prbs",
            &TRAS_TRUTH,
            true,
        ),
        &TRAS_TRUTH,
    );
    let worst = worst_error(&noisy, &TRAS_TRUTH);
    assert!(worst < 0.02, "noisy: worst relative error {worst}");
}

/// The other excitations identify as well: open loop (the motor commands given directly)
/// and the closed-loop chirps, on both rigs, noise-free to 1e-4 and noisy to 2 %.
#[test]
fn open_loop_and_chirp_experiments_identify_both_rigs() {
    for (plant, controller, scenario, truth) in [
        (PlantKind::Trms, None, "trms-prbs-open", &TRMS_TRUTH),
        (PlantKind::Tras, None, "tras-prbs-open", &TRAS_TRUTH),
        (
            PlantKind::Trms,
            Some(ControllerId::Lqr),
            "trms-chirp",
            &TRMS_TRUTH,
        ),
        (
            PlantKind::Tras,
            Some(ControllerId::Dilqr),
            "tras-chirp",
            &TRAS_TRUTH,
        ),
    ] {
        let clean = fit(
            plant,
            &record(plant, controller, scenario, truth, false),
            truth,
        );
        let worst = worst_error(&clean, truth);
        assert!(
            worst < 1e-4,
            "{scenario} noise-free: worst relative error {worst:e}"
        );
        let noisy = fit(
            plant,
            &record(plant, controller, scenario, truth, true),
            truth,
        );
        let worst = worst_error(&noisy, truth);
        assert!(
            worst < 0.02,
            "{scenario} noisy: worst relative error {worst}"
        );
    }
}

/// The counter's half count is part of the sensor model: a truncating counter reports on
/// average half a count below the angle. Fitted as such (`--readings counter`, what `auto`
/// finds for these logs), the paper rig's own noisy log gives back every default parameter
/// within 3 standard errors of 1; read as continuous angles, the half count biases the pitch
/// parameters by about 1 %, many standard errors.
#[test]
fn the_counters_half_count_is_modelled_not_fitted() {
    let keys: Vec<String> = twinrotor_sim::cli::identify::default_keys(PlantKind::Trms)
        .split(',')
        .map(String::from)
        .collect();
    let text = record(
        PlantKind::Trms,
        Some(ControllerId::Lqr),
        "trms-prbs",
        &[],
        true,
    );
    let log = ExperimentLog::parse(&text, PlantKind::Trms).unwrap();
    let start = PlantModel::of_rig(&shipped_rig(PlantKind::Trms), false).unwrap();
    let fit_as = |readings: Readings| {
        let mut options = FitOptions::new(keys.clone());
        options.readings = readings;
        identify(&start, &log, &options).unwrap()
    };
    let counter = fit_as(Readings::Auto);
    assert_eq!(counter.sensors[0].readings, Readings::Counter);
    assert_eq!(counter.verdict, Ok(()));
    for p in &counter.parameters {
        // A lag's truth is 0 s; a factor's, 1.
        let z = match p.estimate {
            Estimate::Factor { factor, std_error } => (factor - 1.0) / std_error,
            Estimate::Lag {
                seconds, std_error, ..
            } => seconds / std_error,
        };
        println!("counter: {} off by {:.1} standard errors", p.key, z);
        assert!(z.abs() < 3.0, "{}: {z:.1} standard errors", p.key);
    }
    let continuous = fit_as(Readings::Continuous);
    let j_p = &continuous.parameters[0];
    assert_eq!(j_p.key, "j_p");
    let (factor, std_error) = j_p.factor().unwrap();
    let z = (factor - 1.0) / std_error;
    println!(
        "continuous: j_p off by {:.2} %, {z:.1} standard errors",
        100.0 * (factor - 1.0)
    );
    assert!(z > 10.0 && factor > 1.005, "{j_p:?}");
}
