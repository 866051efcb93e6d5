//! Offline design of controller gains (std, f64): Riccati equations and LQR, integral
//! augmentation, observer pole placement, ZOH discretisation and a PSO tuner.
