#!/usr/bin/env bash
# Build the firmware for both boards and every controller (release, LTO, thumbv7em-none-eabihf),
# the NUCLEO's hil build for QEMU's netduinoplus2 (`emulated`) with every controller (what the
# netduinoplus2 tests load),
# the QEMU board's firmware from the PIL tests' rig files (tests/rigs/), the QEMU board's
# firmware for the FPU-less Cortex-M3 (thumbv7m-none-eabi) with every controller in fixed point
# (what the fixed-point PIL tests load) and the fuzzy one in soft-float `f32`, and the fuzzy
# firmware for the Cortex-M0/M0+ (thumbv6m-none-eabi) in both; check formatting
# and lints, and print flash/RAM use per build.
#
#   flash = .text + .rodata + .vector_table + .data (initial values)   RAM = .data + .bss
#   (the stack is the rest of RAM and is not counted; `arm-none-eabi-size` Berkeley format)
#
# Needs `arm-none-eabi-size` (Debian: binutils-arm-none-eabi) or `llvm-size`.
#
# Cargo's target directory is its own: CARGO_TARGET_DIR (or CARGO_BUILD_TARGET_DIR) when set,
# else firmware-example/target. The simulator's firmware builds (`pil`, the PIL tests) ask cargo
# for the same directory, so they find these builds fresh; a relative CARGO_TARGET_DIR is made
# absolute here first, from the directory this script was started in.
set -euo pipefail
for var in CARGO_TARGET_DIR CARGO_BUILD_TARGET_DIR; do
    if [ -n "${!var:-}" ] && [[ "${!var}" != /* ]]; then export "$var=$PWD/${!var}"; fi
done
cd "$(dirname "$0")"

m4f=thumbv7em-none-eabihf
cargo_fw() { cargo "$1" --manifest-path Cargo.toml --target "$target" "${@:2}"; }

if command -v arm-none-eabi-size >/dev/null; then size_tool=arm-none-eabi-size
elif command -v llvm-size >/dev/null; then size_tool=llvm-size
else echo "need arm-none-eabi-size (apt-get install binutils-arm-none-eabi) or llvm-size" >&2; exit 1
fi

# This package only (`--all` would also check the path dependencies, which the workspace
# step does).
cargo fmt --manifest-path Cargo.toml -- --check

builds=(
    "$m4f qemu fuzzy" "$m4f qemu lqr" "$m4f qemu dilqr" "$m4f qemu ccpid"
    "$m4f stm32f4 fuzzy" "$m4f stm32f4 lqr" "$m4f stm32f4 dilqr" "$m4f stm32f4 ccpid"
    "$m4f stm32f4,hil fuzzy" "$m4f stm32f4,hil dilqr"
    "$m4f stm32f4,standalone fuzzy" "$m4f stm32f4,standalone dilqr"
    "$m4f stm32f4,hil,emulated fuzzy" "$m4f stm32f4,hil,emulated lqr"
    "$m4f stm32f4,hil,emulated dilqr" "$m4f stm32f4,hil,emulated ccpid"
    "thumbv7m-none-eabi qemu fuzzy,fixed" "thumbv7m-none-eabi qemu fuzzy"
    "thumbv7m-none-eabi qemu lqr,fixed" "thumbv7m-none-eabi qemu dilqr,fixed"
    "thumbv7m-none-eabi qemu ccpid,fixed"
    "thumbv6m-none-eabi qemu fuzzy,fixed" "thumbv6m-none-eabi qemu fuzzy"
)
report=()
for build in "${builds[@]}"; do
    read -r target board controller <<<"$build"
    features="$board,$controller"
    cargo_fw clippy --release --features "$features" --bin twinrotor-firmware -- -D warnings
    # The ELF cargo names (in its target directory).
    elf="$(cargo_fw build --release --features "$features" --bin twinrotor-firmware \
        --message-format=json-render-diagnostics |
        sed -n 's/.*"executable":"\([^"]*\)".*/\1/p' | tail -n 1)"
    read -r text data bss _ < <("$size_tool" "$elf" | tail -n 1)
    report+=("$(printf '%-20s %-12s %-12s %8d %8d' "$target" "$board" "$controller" \
        $((text + data)) $((data + bss)))")
done
# The test suite's rig files (tests/rigs/), built as the PIL tests and `pil --rig FILE` build
# them (`twinrotor_sim::pil::firmware::FirmwareWorkspace::build_qemu_from`: the file's real path
# in TWINROTOR_RIG and the `rig-file` feature), so that the tests find them built; and the
# NUCLEO's emulated hil build from one of them (the test that it arms with the QEMU build's
# configuration checksum).
target=$m4f
for build in "qemu lqr heavier-trms" "qemu dilqr exported-tras" "qemu fuzzy lighter-trms" \
    "stm32f4,hil,emulated fuzzy lighter-trms"; do
    read -r board controller rig <<<"$build"
    TWINROTOR_RIG="$(realpath "../tests/rigs/$rig.toml")" \
        cargo_fw build --release --features "$board,$controller,rig-file" --bin twinrotor-firmware
done
cargo_fw clippy --release --features qemu --bin bench -- -D warnings
cargo_fw build --release --features qemu --bin bench
target=thumbv6m-none-eabi
cargo_fw clippy --release --features qemu --bin bench_m0 -- -D warnings
cargo_fw build --release --features qemu --bin bench_m0

printf '\n%-20s %-12s %-12s %8s %8s   (bytes)\n' target board controller flash RAM
printf '%s\n' "${report[@]}"
