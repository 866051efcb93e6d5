//! The firmware's constants are generated from the rig file, and the host's prediction of the
//! firmware (`twinrotor_sim::pil::runtime_rig`) reads the same file: both hold exactly its
//! values. The PIL tests (`tests/tests/pil.rs`) then run the built firmware against the host
//! bit for bit.

use twinrotor_rig::{Rig, codegen};
use twinrotor_sim::pil::runtime_rig;
use twinrotor_sim::scenario::PlantKind;

#[test]
fn generated_rig_constants_hold_the_rig_files_values() {
    // A rig unlike the papers': every constant changed, so a value taken from anywhere but the
    // file would show.
    let text = twinrotor_rig::paper_text(PlantKind::Trms)
        .replace("period_s = 0.001", "period_s = 0.002")
        .replace(
            "counts_per_rev = [4096, 8192]",
            "counts_per_rev = [2000, 1024]",
        )
        .replace(
            "rate_time_constant_s = 0.02",
            "rate_time_constant_s = 0.015",
        )
        .replace("max_angle_step = [0.1, 0.1]", "max_angle_step = [0.2, 0.3]")
        .replace("hold_s = 0.1 ", "hold_s = 0.25 ")
        .replace("limits = [24.0, 15.0]", "limits = [12.0, 10.0]")
        // `[actuator]` comes before `[encoder]` in the file: the first `reversed` is the motors'.
        .replacen("reversed = [false, false]", "reversed = [true, false]", 1)
        .replacen("reversed = [false, false]", "reversed = [false, true]", 1)
        .replace("rest_angle = [0.0, 0.0]", "rest_angle = [-0.5, 0.25]")
        .replace("pwm_frequency_hz = 20000", "pwm_frequency_hz = 25000")
        .replace("command = [18.0, 6.0]", "command = [10.0, 5.0]")
        .replace("pulse_s = 0.8 ", "pulse_s = 0.5 ")
        .replace("\nrate = [50.0, 50.0]", "\nrate = [40.0, 30.0]");
    let rig = Rig::from_toml(&text).unwrap();
    let source = codegen::firmware_rig(&rig.firmware_constants());
    for expected in [
        "period_s: 0.002,",
        "NonZeroU32::new(2000)",
        "NonZeroU32::new(1024)",
        "rate_time_constant_s: 0.015,",
        "angle: [[-2.0707965, 2.0707965], [-25.132742, 25.132742]], rate: [40.0, 30.0],",
        "reference_rate: [50.0, 50.0], hold_s: 0.25 },",
        "max_angle_step: [0.2, 0.3],",
        "limits: [12.0, 10.0],",
        "encoder_reversed: [false, true],",
        "rest_angle: [-0.5, 0.25],",
        "motor_reversed: [true, false],",
        "pwm_hz: 25000,",
        "command: [10.0, 5.0],",
        "periods: 250,",
    ] {
        assert!(source.contains(expected), "`{expected}` not in\n{source}");
    }
    // The host's prediction of that firmware uses the same constants.
    let host = runtime_rig(&rig);
    assert_eq!((host.period_s, host.period_us()), (0.002, 2000));
    assert_eq!(host.counts_per_rev.map(|n| n.get()), [2000, 1024]);
    assert_eq!(host.rate_time_constant_s, 0.015);
    assert_eq!(host.plausibility.rate, [40.0, 30.0]);
    assert_eq!(host.plausibility.hold_s, 0.25);
    assert_eq!(
        (host.max_angle_step, host.limits),
        ([0.2, 0.3], [12.0, 10.0])
    );
    assert_eq!(
        (host.encoder_reversed, host.rest_angle, host.motor_reversed),
        ([false, true], [-0.5, 0.25], [true, false])
    );
    assert_eq!(
        (host.pwm_hz, host.check.command, host.check.periods),
        (25_000, [10.0, 5.0], 250)
    );
}
