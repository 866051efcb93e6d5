#!/usr/bin/env bash
# Build the firmware for both boards and every controller (release, LTO, thumbv7em-none-eabihf),
# check its formatting and lints, and print flash/RAM use per build.
#
#   flash = .text + .rodata + .vector_table + .data (initial values)   RAM = .data + .bss
#   (the stack is the rest of RAM and is not counted; `arm-none-eabi-size` Berkeley format)
#
# Needs `arm-none-eabi-size` (Debian: binutils-arm-none-eabi) or `llvm-size`.
set -euo pipefail
cd "$(dirname "$0")"

target=thumbv7em-none-eabihf
cargo_fw() { cargo "$1" --manifest-path Cargo.toml --target "$target" "${@:2}"; }

if command -v arm-none-eabi-size >/dev/null; then size_tool=arm-none-eabi-size
elif command -v llvm-size >/dev/null; then size_tool=llvm-size
else echo "need arm-none-eabi-size (apt-get install binutils-arm-none-eabi) or llvm-size" >&2; exit 1
fi

# This package only (`--all` would also check the path dependencies, which the workspace
# step does).
cargo fmt --manifest-path Cargo.toml -- --check

builds=(
    "qemu fuzzy" "qemu lqr" "qemu dilqr" "qemu ccpid"
    "stm32f4 fuzzy" "stm32f4 lqr" "stm32f4 dilqr" "stm32f4 ccpid"
    "stm32f4,hil fuzzy" "stm32f4,hil dilqr"
    "stm32f4,standalone fuzzy" "stm32f4,standalone dilqr"
)
report=()
for build in "${builds[@]}"; do
    read -r board controller <<<"$build"
    features="$board,$controller"
    cargo_fw clippy --release --features "$features" --bin twinrotor-firmware -- -D warnings
    cargo_fw build --release --features "$features" --bin twinrotor-firmware
    elf="target/$target/release/twinrotor-firmware"
    read -r text data bss _ < <("$size_tool" "$elf" | tail -n 1)
    report+=("$(printf '%-14s %-7s %8d %8d' "$board" "$controller" $((text + data)) $((data + bss)))")
done
cargo_fw clippy --release --features qemu --bin bench -- -D warnings
cargo_fw build --release --features qemu --bin bench

printf '\n%-14s %-7s %8s %8s   (bytes)\n' board controller flash RAM
printf '%s\n' "${report[@]}"
