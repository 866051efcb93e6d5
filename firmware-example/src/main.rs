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

use cortex_m_rt::entry;

#[entry]
fn main() -> ! {
    #[cfg(feature = "qemu")]
    {
        use twinrotor_firmware::controllers::{
            SELECTED_ID, SELECTED_RIG, selected, selected_checksum,
        };
        twinrotor_firmware::qemu::run(selected(), SELECTED_ID, &SELECTED_RIG, selected_checksum())
    }
    #[cfg(feature = "stm32f4")]
    twinrotor_firmware::stm32f4::run()
}
