//! Wire protocol between the firmware and the host plant (processor/hardware in the loop).
//!
//! Empty until the firmware/PIL work lands; the crate exists so that the workspace layout and
//! the `no_std` build check are in place from the start.
#![no_std]
