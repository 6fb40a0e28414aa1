#!/usr/bin/env bash
# Builds the C firmware (./build.sh), runs it in QEMU (mps2-an386, Cortex-M4F, semihosting,
# -icount shift=7), replays the same vectors on the host in f32 through the Rust firmware's
# host twin, and compares the torques bit for bit with its `compare` (which also turns the
# firmware's virtual step times into instructions per step). Exits non-zero on any mismatch,
# a QEMU failure or a timeout. Output: $CARGO_TARGET_DIR/firmware-c (default target/).
#
# Needs: rustup target thumbv7em-none-eabihf, arm-none-eabi-gcc + newlib, qemu-system-arm
# (../../.ci/c.sh installs them).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
target=${CARGO_TARGET_DIR:-$root/target}
out="$target/firmware-c"
shift_=7
timeout_s=${FIRMWARE_TIMEOUT:-120}
mkdir -p "$out"
elf="$out/mstfl-firmware-c.elf"

echo "--- building the C firmware (staticlib features: ${MSTFL_C_FEATURES:-f32,rnea,panic-handler,joints-7,mstfltdc})"
examples/firmware-c/build.sh "$elf" full
llvm-size "$elf" 2>/dev/null || arm-none-eabi-size "$elf"

echo "--- host replay (f32, the Rust firmware's host twin: mstfl-core through Rust, libm crate)"
host() { (cd examples/firmware-cortex-m/host && CARGO_TARGET_DIR="$target/fw-host" cargo run -q --release --features rnea --bin "$@"); }
host replay > "$out/expected.txt"

echo "--- running in QEMU (mps2-an386, Cortex-M4F, -icount shift=$shift_)"
set +e
timeout "$timeout_s" qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic \
    -semihosting-config enable=on,target=native -icount shift=$shift_,sleep=off \
    -kernel "$elf" > "$out/firmware.txt" 2> "$out/qemu-stderr.txt"
rc=$?
set -e
echo "qemu exit code $rc, $(wc -l < "$out/firmware.txt") lines of output"
if [ "$rc" -ne 0 ]; then
    echo "FAIL: QEMU exited with $rc (124 = timeout after ${timeout_s}s)" >&2
    tail -5 "$out/firmware.txt" "$out/qemu-stderr.txt" >&2
    exit 1
fi

echo "--- comparing (tolerance 0 ULP)"
host compare "$out/expected.txt" "$out/firmware.txt" --max-ulp 0 --icount-shift $shift_ | tee "$out/compare.txt"
