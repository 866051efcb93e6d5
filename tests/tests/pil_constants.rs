//! The firmware's constants equal the host's, bit for bit: the DILQRC gains
//! (`firmware-example/src/gains.rs`) are the host design, and the rig constants (one copy in
//! `twinrotor-runtime`, shared by the firmware and the host) fit the plant models. The firmware
//! must run exactly what the simulator validated; the PIL test alone would miss a constant
//! that a scenario does not exercise.

#[path = "../../firmware-example/src/gains.rs"]
#[allow(dead_code)]
mod gains;

use twinrotor_sim::scenario::PlantKind;

use twinrotor_core::dilqr::PlaneGains;
use twinrotor_sim::controllers::dilqr_paper_config;

fn bits(g: &PlaneGains) -> Vec<u32> {
    g.a_d
        .iter()
        .flatten()
        .chain(&g.b_d)
        .chain(&g.l)
        .chain(&g.k)
        .chain(std::iter::once(&g.k_e))
        .map(|x| x.to_bits())
        .collect()
}

#[test]
fn firmware_dilqr_gains_equal_the_host_design_bit_for_bit() {
    // The host designs at dt = 0.01 (f64); `f64::from(0.01f32)` would be another design.
    let dt = 0.01;
    assert_eq!(gains::PERIOD_S, dt as f32);
    let design = dilqr_paper_config(dt).expect("paper design");
    for (plane, (firmware, host)) in ["horizontal", "vertical"]
        .iter()
        .zip(gains::PLANES.iter().zip(&design.planes))
    {
        assert_eq!(
            bits(firmware),
            bits(host),
            "{plane} plane: firmware {firmware:?}\nhost {host:?}\n(regenerate firmware-example/src/gains.rs)"
        );
    }
}

#[test]
fn firmware_rig_constants_fit_the_host_plants() {
    // The firmware and the host share one `Rig` (twinrotor-runtime); what must still agree is
    // that rig with the plant models the host simulates.
    use twinrotor_plant::Plant;
    for (plant, rig, counts_per_rev) in [
        (
            PlantKind::Trms,
            twinrotor_sim::pil::firmware_rig(PlantKind::Trms),
            twinrotor_plant::Trms::default().counts_per_rev(),
        ),
        (
            PlantKind::Tras,
            twinrotor_sim::pil::firmware_rig(PlantKind::Tras),
            twinrotor_plant::Tras::default().counts_per_rev(),
        ),
    ] {
        let name = plant.name();
        assert_eq!(rig.period_s, plant.default_dt() as f32, "{name}");
        assert_eq!(
            f64::from(rig.period_us),
            (plant.default_dt() * 1e6).round(),
            "{name}"
        );
        assert_eq!(
            rig.counts_per_rev.map(|c| c.get()),
            counts_per_rev,
            "{name}"
        );
    }
}
