//! Example firmware for twin-rotor rigs on a Cortex-M4F, built on `twinrotor-core` (the
//! controllers and the hardware boundary) and `twinrotor-link` (the wire protocol).
//!
//! Chosen at build time (cargo features): the board, `qemu` (QEMU `mps2-an386`, processor in
//! the loop) or `stm32f4` (NUCLEO-F401RE), and the controller, `fuzzy`, `lqr`, `dilqr` or
//! `ccpid`. Build for `thumbv7em-none-eabihf`; see `README.md` in this folder.
//!
//! The link session, the sensor path and the rig constants are `twinrotor-runtime`'s: the
//! host runs the same code to predict these boards bit for bit.
#![no_std]

pub mod config;
pub mod controllers;

#[cfg(feature = "qemu")]
pub mod qemu;

#[cfg(all(
    feature = "stm32f4",
    any(
        feature = "fuzzy",
        feature = "lqr",
        feature = "dilqr",
        feature = "ccpid"
    )
))]
pub mod stm32f4;

#[cfg(feature = "standalone")]
pub mod standalone;

#[cfg(all(feature = "standalone", not(feature = "stm32f4")))]
compile_error!("the standalone feature is a mode of the stm32f4 board");
#[cfg(all(feature = "standalone", feature = "hil"))]
compile_error!("select one stm32f4 mode: rig (default), hil or standalone");
#[cfg(all(feature = "emulated", not(all(feature = "stm32f4", feature = "hil"))))]
compile_error!("the emulated feature is for the stm32f4 hil build (QEMU netduinoplus2)");
#[cfg(all(feature = "qemu", feature = "stm32f4"))]
compile_error!("select exactly one board feature: qemu or stm32f4");
#[cfg(not(any(feature = "qemu", feature = "stm32f4")))]
compile_error!("select a board feature: qemu or stm32f4");
