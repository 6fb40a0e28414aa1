#!/usr/bin/env bash
# Fuzzing in CI: builds the cargo-fuzz targets of fuzz/ (nightly toolchain, cargo-fuzz
# installed with `cargo install cargo-fuzz --locked` when missing) and runs each for a
# bounded time from its committed seed corpus (fuzz/corpus/<target>, copied to a scratch
# directory so CI never rewrites the repository). Any crash, hang (-timeout) or allocation
# above -malloc_limit_mb fails the script; libFuzzer writes the input to fuzz/artifacts/.
# A found input becomes a regression test in the crate's own tests/ (see fuzz/README.md).
#
# Cost on 2 cores (measured): cargo-fuzz install ~35 s (once per machine); first build of the
# four targets ~6.5 min (release, coverage instrumentation, no sanitizer: safe Rust; rapier
# dominates), a rebuild after a change in the crates ~1 min; then FUZZ_SECONDS per target
# (default 60 s, 4 targets: 4 min). Total ~11 min from cold, ~5 min warm.
#
# FUZZ_SECONDS=N changes the time per target; FUZZ_TARGETS="a b" runs a subset.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
start=$(date +%s)
seconds=${FUZZ_SECONDS:-60}
targets=${FUZZ_TARGETS:-"controller_step urdf_import urdf_mutate run_config"}

# The nightly toolchain comes with the machine (cargo-fuzz needs it for -Zsanitizer and the
# coverage flags); nothing here downloads a toolchain.
rustup toolchain list | grep -q '^nightly' || { echo "fuzz.sh: no nightly toolchain (rustup toolchain list)"; exit 1; }
command -v cargo-fuzz >/dev/null 2>&1 || cargo install cargo-fuzz --locked
target_dir="${CARGO_TARGET_DIR:-$root/target}/fuzz"

# -s none: no sanitizer (the crates are safe Rust; ASan would halve the executions per second
# and find nothing the panics and libFuzzer's own limits do not). Debug assertions and
# overflow checks stay on (cargo-fuzz's default).
cargo +nightly fuzz build -s none --target-dir "$target_dir"

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
for t in $targets; do
    echo "--- fuzz $t: ${seconds} s"
    mkdir -p "$scratch/$t"
    [ -d "fuzz/corpus/$t" ] && cp -r "fuzz/corpus/$t/." "$scratch/$t/"
    extra=()
    case $t in
        urdf_import) extra=(-dict="$root/fuzz/urdf.dict" -max_len=16384) ;;
        urdf_mutate) extra=(-max_len=512) ;;
        run_config) extra=(-max_len=1024 -len_control=10) ;;
    esac
    log="$scratch/$t.log"
    if ! cargo +nightly fuzz run -s none --target-dir "$target_dir" "$t" "$scratch/$t" -- \
        -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
        -print_final_stats=1 "${extra[@]}" >"$log" 2>&1; then
        tail -n 80 "$log"
        echo "fuzz target $t failed: the input is in fuzz/artifacts/$t/ (cargo +nightly fuzz fmt $t <file> prints it)"
        exit 1
    fi
    grep -E '^#[0-9]+[[:space:]]+DONE|^stat::(number_of_executed_units|average_exec_per_sec)' "$log"
done
echo "fuzz.sh: $(( $(date +%s) - start )) s"
