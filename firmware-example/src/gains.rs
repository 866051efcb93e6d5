//! DILQRC gains for the TRAS at the firmware's 10 ms control period.
//!
//! Produced on the host from the paper's design, `twinrotor_sim::controllers::dilqr_paper_config(0.01)`
//! (LQR on the printed Eq. 11/12 with Table 2's weights, observers at 5× / 0.25× the controller
//! poles, ZOH at 10 ms), by a throwaway program that printed every `f32` with `{:?}` (the
//! shortest text that parses back to the same bits). Until the `export` command of
//! `twinrotor-sim` exists this file is maintained by hand that way; the test
//! `tests/tests/pil_constants.rs` fails if it drifts from the host design by a single bit.
//!
//! The firmware applies these gains; it never solves a Riccati equation.

use twinrotor_core::dilqr::PlaneGains;

/// Control period the gains were discretised for, s.
pub const PERIOD_S: f32 = 0.01;

/// Horizontal plane (`u[0]`).
pub const HORIZONTAL: PlaneGains = PlaneGains {
    a_d: [
        [1.0, 0.37229034, 0.00035633647],
        [0.0, 0.99780244, 0.0018935504],
        [0.0, 0.0, 0.94478303],
    ],
    b_d: [1.19361e-6, 9.560946e-6, 0.0097213015],
    l: [0.5945977, 0.35721636, 19.765406],
    k: [33.116634, 391.97855, 7.9263964],
    k_e: 23.944305,
};
/// Vertical plane (`u[1]`).
pub const VERTICAL: PlaneGains = PlaneGains {
    a_d: [
        [0.9998339, 0.3319839, 0.00041332247],
        [-0.0009978476, 0.9956429, 0.0024769779],
        [0.0, 0.0, 0.98590034],
    ],
    b_d: [1.3798696e-6, 1.2423278e-5, 0.009929335],
    l: [0.042266026, 0.0020258152, 0.01458924],
    k: [218.7497, 1141.4226, 22.51173],
    k_e: 195.21303,
};

/// Both planes in the controller's axis order `[horizontal, vertical]`.
pub const PLANES: [PlaneGains; 2] = [HORIZONTAL, VERTICAL];
