#!/usr/bin/env bash
# Builds the C firmware: the thumbv7em-none-eabihf staticlib of crates/mstfl-c (no_std,
# release, fat LTO, one codegen unit, opt-level 3, panic = abort: the profile of the Rust
# firmware) and main.c with arm-none-eabi-gcc -std=c11 -Wall -Wextra -Werror, linked with
# link.ld and newlib-nano (snprintf only; output goes through semihosting, see main.c).
#
#   ./build.sh OUT_ELF [variant]     variant: full (default) | model-free | no-controller
#
#   MSTFL_C_FEATURES  the library's cargo features (default "f32,rnea,panic-handler,joints-7,mstfltdc": MSTFLTDC for 7 joints, as the Rust firmware)
#   OPT               the library's opt-level (default 3) and gcc's -O (3 -> -O2, s -> -Os)
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
elf=$1
variant=${2:-full}
opt=${OPT:-3}
target=${CARGO_TARGET_DIR:-$root/target}
case $variant in
    full) features=${MSTFL_C_FEATURES:-f32,rnea,panic-handler,joints-7,mstfltdc}; defs=() ;;
    model-free) features=${MSTFL_C_FEATURES:-f32,panic-handler,joints-7,mstfltdc}; defs=(-DMSTFL_NO_RNEA) ;;
    no-controller) features=; defs=(-DMSTFL_NO_CONTROLLER) ;;
    *) echo "build.sh: unknown variant $variant" >&2; exit 2 ;;
esac
libs=()
if [ -n "$features" ]; then
    td="$target/thumbv7em-c-o$opt-${features//,/-}"
    CARGO_TARGET_DIR="$td" CARGO_PROFILE_RELEASE_LTO=fat CARGO_PROFILE_RELEASE_CODEGEN_UNITS=1 \
    CARGO_PROFILE_RELEASE_OPT_LEVEL=$opt CARGO_PROFILE_RELEASE_PANIC=abort CARGO_PROFILE_RELEASE_DEBUG=1 \
        cargo rustc -q --release -p mstfl-c --target thumbv7em-none-eabihf --no-default-features \
        --features "$features" --crate-type staticlib
    libs=("$td/thumbv7em-none-eabihf/release/libmstfl_c.a")
fi
case $opt in s) copt=-Os ;; *) copt=-O2 ;; esac
mkdir -p "$(dirname "$elf")"
arm-none-eabi-gcc -std=c11 -Wall -Wextra -Werror $copt -g -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 \
    -ffunction-sections -fdata-sections -I crates/mstfl-c/include -I examples/c-common "${defs[@]}" \
    -DMSTFL_VECTORS="\"$root/examples/firmware-cortex-m/vectors/vectors.bin\"" \
    -nostartfiles -T examples/firmware-c/link.ld -Wl,--gc-sections -Wl,--no-warn-execstack -Wl,-Map="$elf.map" \
    --specs=nano.specs --specs=nosys.specs examples/firmware-c/main.c "${libs[@]}" -lm -o "$elf"
