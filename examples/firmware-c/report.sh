#!/usr/bin/env bash
# The C firmware beside the Rust firmware, as CI builds both (opt-level 3, fat LTO; the C
# firmware's library with f32,rnea,panic-handler,joints-7,mstfltdc, the Rust firmware with
# --features rnea): flash and RAM by section (sections.sh), stack per step and guest
# instructions per step from each firmware's QEMU run (-icount shift=7). Reads
#   $CARGO_TARGET_DIR/firmware-c/compare.txt                   (examples/firmware-c/run.sh)
#   examples/firmware-cortex-m/target/run/{expected,firmware}.txt and its ELF (.ci/firmware.sh)
# and runs examples/firmware-cortex-m/run.sh first when the Rust firmware's run is missing.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
target=${CARGO_TARGET_DIR:-$root/target}
vectors=$(stat -c %s examples/firmware-cortex-m/vectors/vectors.bin)
rust_dir=examples/firmware-cortex-m/target
rust_elf=$rust_dir/thumbv7em-none-eabihf/release/mstfl-firmware-cortex-m
if [ ! -f "$rust_dir/run/firmware.txt" ] || [ ! -f "$rust_elf" ]; then
    echo "--- the Rust firmware's run is missing: running examples/firmware-cortex-m/run.sh"
    examples/firmware-cortex-m/run.sh > /dev/null
fi
c_none="$target/firmware-c/no-controller.elf"
examples/firmware-c/build.sh "$c_none" no-controller

echo "--- flash and RAM, bytes (opt-level 3)"
printf '%-6s %-16s %8s %8s %8s %6s %6s\n' opt variant .text .rodata flash .data .bss
examples/firmware-c/sections.sh "$c_none" 3 "C no-controller" "$vectors"
examples/firmware-c/sections.sh "$target/firmware-c/mstfl-firmware-c.elf" 3 "C mf+rnea" "$vectors"
examples/firmware-c/sections.sh "$rust_elf" 3 "Rust mf+rnea" "$vectors"
echo "(C: the library with MSTFLTDC for 7 joints, f32, both nominals, no f64 entry points; Rust: MSTFLTDC, both nominals, plus the SysTick demo; the .bss of C holds the 7 KiB controller storage)"

echo "--- per step (QEMU mps2-an386, -icount shift=7: guest instructions, not cycles)"
rust_cmp=$( (cd examples/firmware-cortex-m/host && CARGO_TARGET_DIR="$target/fw-host" cargo run -q --release --features rnea --bin compare -- \
    "$root/$rust_dir/run/expected.txt" "$root/$rust_dir/run/firmware.txt" --icount-shift 7) )
row() { # firmware variant compare-output
    local stack insn
    stack=$(grep -E "^firmware: $2: steps" <<<"$3" | sed -E 's/.*stack_bytes ([0-9]+).*/\1/')
    insn=$(grep -E "^  -> $2: guest instructions" <<<"$3" | sed -E 's/.*min ([0-9]+) mean ([0-9]+) max ([0-9]+)/\1 \2 \3/')
    printf '%-5s %-5s %12s %24s\n' "$1" "$2" "$stack" "$insn"
}
printf '%-5s %-5s %12s %24s\n' fw var "stack B/step" "insn/step min mean max"
c_cmp=$(cat "$target/firmware-c/compare.txt")
for v in mf rnea; do
    row C "$v" "$c_cmp"
    row Rust "$v" "$rust_cmp"
done
