//! Build script: the rig constants and controller settings the firmware compiles, generated
//! from rig files, and the board's memory layout and linker scripts.
//!
//! Rig: `TWINROTOR_RIG` names a rig file (TOML, `docs/rig-file.md`; absolute, or relative to
//! `firmware-example/`), read with the `rig-file` feature only: the one without the other is a
//! build error, so that a rig file is never ignored and a build from one never shares the
//! papers' build unit (`Cargo.toml`, feature `rig-file`). It replaces the paper's rig of its
//! kind (`rigs/` at the repository root, embedded in `twinrotor-rig`); the other kind keeps the
//! paper's. The controller feature must run on the rig's kind. The DILQRC is designed here, on
//! the host, at the rig's period with `twinrotor-design` (the same code as the simulator): the
//! firmware applies the gains, it never solves a Riccati equation. Output: `$OUT_DIR/rig.rs`,
//! included by `src/config.rs`.
//!
//! `-Tlink.x` is passed here, not from a `.cargo/config.toml`, so that a build started from
//! any directory links a vector table.

use std::path::PathBuf;

use twinrotor_design::dilqr_plane;
use twinrotor_plant::TrasPlane;
use twinrotor_rig::{PlantKind, Rig, codegen};

/// The environment variable naming the rig file.
const RIG_VARIABLE: &str = "TWINROTOR_RIG";

fn main() {
    if let Err(e) = generate() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
    link();
}

/// The controller feature of this build and the plant it runs on, if one is selected.
fn selected() -> Option<(&'static str, PlantKind)> {
    [
        ("fuzzy", PlantKind::Trms),
        ("lqr", PlantKind::Trms),
        ("dilqr", PlantKind::Tras),
        ("ccpid", PlantKind::Tras),
    ]
    .into_iter()
    .find(|(name, _)| std::env::var_os(format!("CARGO_FEATURE_{}", name.to_uppercase())).is_some())
}

fn out_dir() -> PathBuf {
    PathBuf::from(std::env::var_os("OUT_DIR").unwrap_or_default())
}

/// `$OUT_DIR/rig.rs` from the papers' rigs and `TWINROTOR_RIG`.
fn generate() -> Result<(), String> {
    println!("cargo:rerun-if-env-changed={RIG_VARIABLE}");
    println!("cargo:rerun-if-changed=build.rs");
    let rig_file = std::env::var_os("CARGO_FEATURE_RIG_FILE").is_some();
    let custom = match std::env::var_os(RIG_VARIABLE).filter(|v| !v.is_empty()) {
        None => None,
        // Not read without the feature: the build would share the papers' build unit.
        Some(path) if !rig_file => {
            return Err(format!(
                "{RIG_VARIABLE}={} is set but the `rig-file` feature is not: add `rig-file` \
                 to --features to build from it, or unset {RIG_VARIABLE} for the papers' rigs",
                PathBuf::from(path).display()
            ));
        }
        Some(path) => {
            let path = PathBuf::from(path);
            println!("cargo:rerun-if-changed={}", path.display());
            let rig = Rig::read(&path).map_err(|e| format!("{RIG_VARIABLE}: {e}"))?;
            if let Some((feature, kind)) = selected()
                && kind != rig.kind()
            {
                return Err(format!(
                    "{RIG_VARIABLE}={} describes a {}, but the controller feature `{feature}` runs on a {}",
                    path.display(),
                    rig.kind().name(),
                    kind.name()
                ));
            }
            Some((path, rig))
        }
    };
    if custom.is_none() && rig_file {
        return Err(format!(
            "the `rig-file` feature needs {RIG_VARIABLE} (the rig file to build from)"
        ));
    }
    let rig_of = |kind: PlantKind| match &custom {
        Some((path, rig)) if rig.kind() == kind => (rig.clone(), path.display().to_string()),
        _ => (
            Rig::paper(kind),
            twinrotor_rig::paper_path(kind).to_string(),
        ),
    };
    let (trms, trms_origin) = rig_of(PlantKind::Trms);
    let (tras, tras_origin) = rig_of(PlantKind::Tras);
    let selected = selected().map(|(name, _)| name);
    // A controller whose table the rig lacks: an error if it is the one built, else (the
    // `bench` binary builds all four) the paper's.
    let table = |name: &str, rig: &Rig, origin: &str| -> Result<Rig, String> {
        let present = match name {
            "fuzzy" => rig.fuzzy.is_some(),
            "lqr" => rig.lqr.is_some(),
            "dilqr" => rig.dilqr.is_some(),
            _ => rig.ccpid.is_some(),
        };
        if present {
            Ok(rig.clone())
        } else if selected == Some(name) {
            Err(format!(
                "{origin}: rig \"{}\" has no [{name}] table",
                rig.name
            ))
        } else {
            Ok(Rig::paper(rig.kind()))
        }
    };
    let fuzzy = table("fuzzy", &trms, &trms_origin)?
        .fuzzy_config()
        .map_err(String::from)?;
    let lqr_rig = table("lqr", &trms, &trms_origin)?;
    let lqr = lqr_rig.lqr_config().map_err(String::from)?;
    // The FF+LQR+PID's design model, for the stability guard of its parameter table (the
    // host builds the same with `Rig::lqr_model`).
    let lqr_model = lqr_rig.lqr_model().map_err(String::from)?;
    if selected == Some("lqr") && !lqr_model.is_stable(&lqr.k) {
        println!(
            "cargo:warning={trms_origin}: the [lqr] k of rig \"{}\" does not close its design \
             model stably (real parts below -{} 1/s): every gain change will be refused until \
             one does; check it with `twinrotor-sim design lqr`",
            lqr_rig.name, lqr_model.margin
        );
    }
    let ccpid_rig = table("ccpid", &tras, &tras_origin)?;
    let ccpid = ccpid_rig.ccpid_config().map_err(String::from)?;
    // The cross-coupled PID's stability model (the TRAS at rest, `Rig::ccpid_model`).
    let ccpid_model = ccpid_rig.ccpid_model().map_err(String::from)?;
    if selected == Some("ccpid") && !ccpid_model.is_stable(&ccpid.own, &ccpid.cross) {
        println!(
            "cargo:warning={tras_origin}: the [ccpid] gains of rig \"{}\" do not close its \
             model at rest stably (real parts below -{} 1/s): every gain change will be \
             refused until they do",
            ccpid_rig.name, ccpid_model.margin
        );
    }
    let dilqr_rig = table("dilqr", &tras, &tras_origin)?;
    // At the rig's f64 period, as the simulator designs (`twinrotor_sim::controllers`).
    let dt = dilqr_rig.control.period_s;
    let plane = |p: TrasPlane| -> Result<_, String> {
        let (a, b) = dilqr_rig.dilqr_plane_model(p).map_err(String::from)?;
        let w = dilqr_rig.dilqr_weights(p).map_err(String::from)?;
        dilqr_plane(&a, &b, w.q_diag, w.r, w.observer_scale, dt)
            .map(|d| d.plane_gains())
            .map_err(|e| format!("{tras_origin}: DILQRC design failed for the {p:?} plane: {e}"))
    };
    let dilqr = dilqr_rig
        .dilqr_config([plane(TrasPlane::Horizontal)?, plane(TrasPlane::Vertical)?])
        .map_err(String::from)?;

    let mut source = format!(
        "// Generated by firmware-example/build.rs from {trms_origin} (TRMS) and {tras_origin} (TRAS).\n\
         // Do not edit: change the rig file (or set {RIG_VARIABLE}) and rebuild.\n\n"
    );
    let rig_item = |name: &str, rig: &Rig, origin: &str| {
        codegen::item(
            &format!("Rig constants of \"{}\" ({origin}).", rig.name),
            name,
            "Rig",
            &codegen::firmware_rig(&rig.firmware_constants()),
        )
    };
    source += &rig_item("TRMS", &trms, &trms_origin);
    source += &rig_item("TRAS", &tras, &tras_origin);
    source += &codegen::item(
        "Fuzzy controller settings (`[fuzzy]`), `[pitch, yaw]`.",
        "FUZZY",
        "twinrotor_core::fuzzy::FuzzyConfig",
        &codegen::fuzzy_config(&fuzzy),
    );
    source += &codegen::item(
        "FF+LQR+PID settings (`[lqr]`).",
        "LQR",
        "twinrotor_core::lqr::LqrPidConfig",
        &codegen::lqr_config(&lqr),
    );
    source += &codegen::item(
        "The FF+LQR+PID's design model (`[plant]` linearised at hover, `Rig::lqr_model`): the \
         stability guard of its parameter table (`params::lqr::guarded_table`).",
        "LQR_MODEL",
        "twinrotor_runtime::stability::LqrModel",
        &codegen::lqr_model(&lqr_model),
    );
    source += &codegen::item(
        &format!("DILQRC gains (`[dilqr]`, designed at {dt} s), `[horizontal, vertical]`."),
        "DILQR",
        "twinrotor_core::dilqr::DilqrConfig",
        &codegen::dilqr_config(&dilqr),
    );
    source += &codegen::item(
        "Cross-coupled PID settings (`[ccpid]`), `[horizontal, vertical]`.",
        "CCPID",
        "twinrotor_core::pid::CrossCoupledPidConfig",
        &codegen::ccpid_config(&ccpid),
    );
    source += &codegen::item(
        "The cross-coupled PID's stability model (`[plant]` linearised at rest, \
         `Rig::ccpid_model`): the guard of its parameter table (`params::ccpid::guarded_table`).",
        "CCPID_MODEL",
        "twinrotor_runtime::stability::CcpidModel",
        &codegen::ccpid_model(&ccpid_model),
    );
    if std::env::var_os("CARGO_FEATURE_STANDALONE").is_some() {
        source += &profile(crate::selected(), &trms, &trms_origin, &tras, &tras_origin)?;
    }
    std::fs::write(out_dir().join("rig.rs"), source)
        .map_err(|e| format!("cannot write {}/rig.rs: {e}", out_dir().display()))
}

/// The standalone mode's `PROFILE` from the `[profile]` of the selected controller's rig.
fn profile(
    selected: Option<(&str, PlantKind)>,
    trms: &Rig,
    trms_origin: &str,
    tras: &Rig,
    tras_origin: &str,
) -> Result<String, String> {
    // lib.rs reports a missing controller feature.
    let Some((_, kind)) = selected else {
        return Ok(String::new());
    };
    let (rig, origin) = match kind {
        PlantKind::Trms => (trms, trms_origin),
        PlantKind::Tras => (tras, tras_origin),
    };
    let Some(p) = &rig.profile else {
        return Err(format!(
            "{origin}: rig \"{}\" has no [profile] table (the standalone mode's reference steps, docs/rig-file.md)",
            rig.name
        ));
    };
    let f = |v: f64| codegen::f32_literal(v as f32);
    let steps: Vec<String> = p
        .step_times_s
        .iter()
        .zip(&p.step_angles)
        .map(|(t, [a, b])| {
            format!(
                "        crate::standalone::Step {{ t_s: {}, angle: [{}, {}] }},\n",
                f(*t),
                f(*a),
                f(*b)
            )
        })
        .collect();
    let expr = format!(
        "crate::standalone::Profile {{\n    steps: &[\n{}    ],\n    end_s: {},\n}}",
        steps.concat(),
        f(p.end_s)
    );
    Ok(codegen::item(
        &format!("The standalone mode's reference profile (`[profile]` of {origin})."),
        "PROFILE",
        "crate::standalone::Profile",
        &expr,
    ))
}

/// Board memory layout and linker arguments.
fn link() {
    let qemu = std::env::var_os("CARGO_FEATURE_QEMU").is_some();
    let stm32f4 = std::env::var_os("CARGO_FEATURE_STM32F4").is_some();
    let memory = match (qemu, stm32f4) {
        (true, false) => "memory/qemu-mps2-an386.x",
        (false, true) => "memory/nucleo-f401re.x",
        // lib.rs reports the feature error; link nothing board-specific.
        _ => return,
    };
    let out = out_dir();
    if let Err(e) = std::fs::copy(memory, out.join("memory.x")) {
        eprintln!("error: copy {memory}: {e}");
        std::process::exit(1);
    }
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed={memory}");
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
    if stm32f4 {
        println!("cargo:rustc-link-arg-bins=-Tdefmt.x");
    }
}
