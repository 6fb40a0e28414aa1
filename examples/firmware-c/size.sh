#!/usr/bin/env bash
# Flash/RAM of the C firmware and the library's share, as examples/firmware-cortex-m/size.sh
# does for the Rust firmware: builds the C firmware without the controller, with the
# model-free controller only (library features f32,panic-handler,joints-7) and with the RNEA
# nominal as well (f32,rnea,panic-handler,joints-7), at opt-level 3 and "s", and prints the
# section sizes. Needs llvm-size or arm-none-eabi-size. Not part of CI (four library builds);
# run by hand.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
target=${CARGO_TARGET_DIR:-$root/target}
SIZE=${SIZE:-$(command -v llvm-size || command -v arm-none-eabi-size)}
vectors=$(stat -c %s examples/firmware-cortex-m/vectors/vectors.bin)
printf '%-6s %-16s %8s %8s %8s %6s %6s\n' opt variant .text .rodata flash .data .bss
for opt in 3 s; do
    for variant in no-controller model-free full; do
        elf="$target/firmware-c-size/o$opt-$variant.elf"
        OPT=$opt examples/firmware-c/build.sh "$elf" "$variant"
        examples/firmware-c/sections.sh "$elf" "$opt" "$variant" "$vectors"
    done
done
echo "(.text includes the 64-byte vector table; .rodata excludes the $vectors-byte test vectors; flash = .text + .rodata + .data)"
