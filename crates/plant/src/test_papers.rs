//! The papers' plants for the unit tests of this crate and of `twinrotor-core` (which includes
//! this file), typed here because unit tests cannot link the rig crate that reads `rigs/` (it
//! depends on both). Nothing outside the unit tests sees them; the papers' results are checked
//! from `rigs/` itself (the workspace's `tests/`, doctests through `twinrotor_rig::papers`).

use super::{Encoders, Stops, TrasCoupling, TrasParams, TrmsParams};

/// `[plant]` of the Taskin rig.
// Table 1's B_y = 0.318 is a measured damping, not 1/π.
#[allow(clippy::approx_constant)]
pub fn taskin_plant() -> TrmsParams {
    TrmsParams {
        j_p: 0.0384,
        j_y: 0.0432,
        b_p: 0.8,
        b_y: 0.318,
        k_pp: 0.2041,
        k_py: 0.0068,
        k_yy: 0.072,
        k_yp: 0.0219,
        l_cm: 0.1857,
        m: 1.3872,
        g: 9.81,
        point_mass_inertia: true,
        voltage_limit: [24.0, 15.0],
        encoders: Encoders::new([4096, 8192]),
        dead_band: [0.0; 2],
        motor_lag: [0.0; 2],
        thrust_gain: [1.0, 1.0],
        stops: Stops::NONE,
    }
}

/// `[plant]` of the INTECO rig.
pub fn inteco_plant() -> TrasParams {
    TrasParams {
        l_t: 0.216,
        l_m: 0.202,
        k_h: 0.00589,
        k_v: 0.01271,
        j_h: 0.02683,
        j_v: 0.0300571,
        i_h: 2.7027e-5,
        i_v: 1.64e-4,
        a1: 3.3e-6,
        a2: 9.28e-6,
        f_h: [
            -4.869e-20, -5.035e-17, 4.64e-12, 7.562e-9, 2.435e-5, -0.003716,
        ],
        h_h: [
            -1.08e-20, 5.25e-18, 1.43e-12, -8.13e-10, 0.0001534, 0.002067,
        ],
        f_v: [
            -1.345e-18, -5.221e-16, 3.513e-11, 2.17e-18, 0.0002012, -0.01453,
        ],
        h_v: [0.0, 0.0, 0.0, 0.0, 0.00021664, -0.003139],
        gravity: [-0.050058, -0.093601],
        coupling: TrasCoupling {
            geometric: true,
            j_h_fixed: 0.0030096,
            k_vh: 0.0178200,
            k_hv: 0.0041750,
            c_g: 0.0212483,
        },
        encoders: Encoders::new([4096, 4096]),
        dead_band: [0.0; 2],
        motor_lag: [0.0; 2],
        thrust_gain: [1.0, 1.0],
        stops: Stops::NONE,
    }
}
