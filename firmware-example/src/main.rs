//! The firmware: the controller selected by a cargo feature, on the board selected by another.
#![no_std]
#![no_main]

#[cfg(not(any(
    feature = "fuzzy",
    feature = "lqr",
    feature = "dilqr",
    feature = "ccpid"
)))]
compile_error!("select a controller feature: fuzzy, lqr, dilqr or ccpid");

// The NUCLEO board is an RTIC application (`twinrotor_firmware::stm32f4`): RTIC defines the
// entry point there.
#[cfg(feature = "stm32f4")]
use twinrotor_firmware as _;

#[cfg(feature = "qemu")]
#[cortex_m_rt::entry]
fn main() -> ! {
    use twinrotor_firmware::controllers::{
        SELECTED_ID, SELECTED_RIG, build_checksum, selected, selected_params,
    };
    twinrotor_firmware::qemu::run(
        selected(),
        selected_params(),
        SELECTED_ID,
        &SELECTED_RIG,
        build_checksum(),
    )
}
