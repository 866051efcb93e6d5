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
}
