//! Processor in the loop of the fixed-point FF+LQR+PID, DILQRC and CCPIDC on QEMU's Cortex-M3
//! (`mps2-an385`, no FPU; firmware for thumbv7m-none-eabi with the `fixed` feature): one short
//! scenario each (a TRMS one for the FF+LQR+PID, the TRAS step for the other two), bit for bit
//! against the firmware runtime on the host with the same controller (`run --sensor encoder
//! --arith fixed`), and not the `f32` controller's commands. The fixed-point fuzzy controller's
//! PIL test is in `pil.rs`.
//!
//! The tests need `qemu-system-arm` and build the firmware with cargo, so they are `#[ignore]`d:
//! a plain `cargo test` reports them as ignored, never as passed. Run them with `cargo test -p
//! twinrotor-tests --test pil_fixed -- --ignored` (CI does); there, a missing QEMU fails them
//! with the fix.

use std::time::Instant;

use twinrotor_link::Faults;
use twinrotor_sim::controllers::{Arithmetic, ControllerId};
use twinrotor_sim::pil::firmware::{Board, build_qemu_firmware_on};
use twinrotor_sim::pil::lockstep::first_difference;
use twinrotor_sim::pil::{Plan, QemuConfig, summary};
use twinrotor_tests::require_qemu;

/// `kind` in fixed point on the Cortex-M3 for the first `duration` s of `scenario` (`pil
/// --board mps2-an385 --arith fixed`) against the firmware runtime on the host (`run --sensor
/// encoder --arith fixed`): the same commands, trajectory and report (the JSON both print), bit
/// for bit; no latched fault; and commands that differ from the `f32` controller's.
fn assert_fixed_pil_equals_encoder_run(kind: ControllerId, scenario: &str, duration: f64) {
    require_qemu();
    let board = Board::Mps2An385;
    let firmware =
        build_qemu_firmware_on(kind, Arithmetic::Fixed, board).unwrap_or_else(|e| panic!("{e}"));
    let qemu = QemuConfig {
        board,
        ..QemuConfig::default()
    };
    let name = kind.name();
    let plan = Plan::new(kind, Some(scenario), Some(duration))
        .unwrap()
        .with_arith(Arithmetic::Fixed)
        .unwrap();
    let started = Instant::now();
    let (pil_report, pil) = plan
        .run_qemu(Some(firmware), &qemu)
        .unwrap_or_else(|e| panic!("fixed-point PIL run of {name} on {scenario}: {e}"));
    eprintln!(
        "fixed-point {name} on the Cortex-M3, {scenario}: PIL {} ({:.1} s including QEMU start)",
        summary(&pil),
        started.elapsed().as_secs_f64()
    );
    let (encoder_report, encoder) = plan.run_reference().unwrap();
    assert_eq!(pil.answers.len(), plan.config.ticks());
    if let Some((k, firmware, host)) = first_difference(&pil.answers, &encoder.answers) {
        panic!(
            "{name} on {scenario}: the fixed-point firmware's command differs from the runtime \
             on the host at period {k}: firmware {firmware:?}, host {host:?}"
        );
    }
    assert_eq!(pil.trajectory, encoder.trajectory, "{name}");
    assert_eq!(
        pil_report.to_json().to_string(),
        encoder_report.to_json().to_string(),
        "{name}"
    );
    assert_eq!(pil_report.controller, format!("{name} (fixed point)"));
    // The run really controlled the plant, without a latched fault.
    let first = pil.answers[0].u;
    assert!(
        pil.answers.iter().any(|a| a.u != first),
        "{name}: constant commands"
    );
    assert!(
        pil.answers
            .iter()
            .all(|a| !a.faults.contains(Faults::INPUT) && !a.faults.contains(Faults::FAILSAFE)),
        "{name}: the firmware's control loop latched a fault"
    );
    // The firmware really ran the fixed-point controller: the `f32` one commands otherwise.
    let (_, float) = Plan::new(kind, Some(scenario), Some(duration))
        .unwrap()
        .run_reference()
        .unwrap();
    assert!(
        first_difference(&pil.answers, &float.answers).is_some(),
        "{name}: the same commands as the f32 controller"
    );
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_fixed_lqr_on_the_cortex_m3_equals_run_encoder_arith_fixed() {
    assert_fixed_pil_equals_encoder_run(ControllerId::Lqr, "taskin-case1", 5.0);
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_fixed_dilqr_on_the_cortex_m3_equals_run_encoder_arith_fixed() {
    assert_fixed_pil_equals_encoder_run(ControllerId::Dilqr, "tras-step", 20.0);
}

#[test]
#[ignore = "needs qemu-system-arm and builds the firmware; run with --ignored"]
fn pil_fixed_ccpid_on_the_cortex_m3_equals_run_encoder_arith_fixed() {
    assert_fixed_pil_equals_encoder_run(ControllerId::Ccpid, "tras-step", 20.0);
}
