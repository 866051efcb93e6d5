//! Board memory layout and linker scripts. `-Tlink.x` is passed here, not from a
//! `.cargo/config.toml`, so that a build started from any directory links a vector table.

use std::path::PathBuf;

fn main() {
    let qemu = std::env::var_os("CARGO_FEATURE_QEMU").is_some();
    let stm32f4 = std::env::var_os("CARGO_FEATURE_STM32F4").is_some();
    let memory = match (qemu, stm32f4) {
        (true, false) => "memory/qemu-mps2-an386.x",
        (false, true) => "memory/nucleo-f401re.x",
        // lib.rs reports the feature error; link nothing board-specific.
        _ => return,
    };
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    std::fs::copy(memory, out.join("memory.x")).expect("copy memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed={memory}");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
    if stm32f4 {
        println!("cargo:rustc-link-arg-bins=-Tdefmt.x");
    }
}
