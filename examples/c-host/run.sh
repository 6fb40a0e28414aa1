#!/usr/bin/env bash
# Builds the mstfl C library (host, release), compiles replay.c against it with
# gcc -std=c11 -Wall -Wextra -Werror, replays the recorded trajectory of the Rust firmware
# (examples/firmware-cortex-m/vectors/vectors.bin) through the C ABI and compares bit for bit:
#   - f32 "mf" and "rnea" against the Rust firmware's host replay (its `compare`, 0 ULP);
#   - f64, all five laws, against crates/mstfl-c/examples/expected_f64.rs (the Rust API), cmp.
# Exits non-zero on any difference. Output goes to $CARGO_TARGET_DIR/c-host (default target/).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
target=${CARGO_TARGET_DIR:-$root/target}
out="$target/c-host"
mkdir -p "$out"
vectors="$root/examples/firmware-cortex-m/vectors/vectors.bin"
CC=${CC:-gcc}

echo "--- building libmstfl_c (host, release)"
cargo build -q --release -p mstfl-c
echo "--- the header on its own: C11 -pedantic and, when g++ is there, C++17 (warnings are errors)"
printf '#include "mstfl.h"\n' | $CC -x c -std=c11 -Wall -Wextra -Werror -pedantic -fsyntax-only -I crates/mstfl-c/include -
if command -v g++ >/dev/null; then
    printf '#include "mstfl.h"\n' | g++ -x c++ -std=c++17 -Wall -Wextra -Werror -pedantic -fsyntax-only -I crates/mstfl-c/include -
fi
echo "--- compiling examples/c-host/replay.c ($CC -std=c11 -Wall -Wextra -Werror, static library)"
$CC -std=c11 -Wall -Wextra -Werror -O2 -I crates/mstfl-c/include -I examples/c-common \
    examples/c-host/replay.c "$target/release/libmstfl_c.a" -lm -lpthread -ldl -o "$out/replay"
"$out/replay" "$vectors" "$out/c-f32.txt" "$out/c-f64.txt"

echo "--- expected: the Rust firmware's host replay (f32) and the Rust API in f64"
(cd examples/firmware-cortex-m/host && CARGO_TARGET_DIR="$target/fw-host" cargo run -q --release --features rnea --bin replay -- "$vectors") > "$out/rust-f32.txt"
cargo run -q --release -p mstfl-c --example expected_f64 -- "$vectors" > "$out/rust-f64.txt"

echo "--- comparing"
(cd examples/firmware-cortex-m/host && CARGO_TARGET_DIR="$target/fw-host" cargo run -q --release --features rnea --bin compare -- "$out/rust-f32.txt" "$out/c-f32.txt" --max-ulp 0)
if cmp -s "$out/rust-f64.txt" "$out/c-f64.txt"; then
    echo "compare f64 (MSTFLTDC, STSMC, TDC, CTC, PID): $(wc -l < "$out/c-f64.txt") steps identical (bit for bit): PASS"
else
    echo "compare f64: C and Rust differ:" >&2
    diff "$out/rust-f64.txt" "$out/c-f64.txt" | head -5 >&2
    exit 1
fi
echo "c-host: PASS"
