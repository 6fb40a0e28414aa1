#!/usr/bin/env bash
# Benchmarks in CI: compile every bench of the workspace (criterion benches and the latency
# binary) without running them, then run the latency binary in its short mode (10^4 steps
# per variant), which checks that it runs and prints its tables.
#
# In the test profile with the same package selection (`--workspace`) as `cargo test
# --workspace`, so every dependency and workspace crate is the build the tests already made
# and only the five bench binaries compile (~1 min). A separate `cargo bench --no-run` built
# the whole graph again in the bench profile with other unified features (6.4 min). The code
# compiled is the same; CI measures nothing (the machines are shared and noisy): the numbers
# in BENCHMARKS.md come from `cargo bench` as it documents.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
cargo test --workspace --benches --no-run
cargo test --workspace --bench latency -- --quick
echo "bench.sh: $(( $(date +%s) - start )) s"
