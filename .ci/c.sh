#!/usr/bin/env bash
# CI stage of the C ABI (crates/mstfl-c, issue 15). Cost on 2 cores: ~4 min measured (230 s)
# with the host libraries already built; ~9 min estimated from a cold target directory
# (release build of the host libraries with every joint count ~2.5 min, the no_std check
# build ~1.5 min, the Rust firmware's host twin ~45 s, the firmware staticlib ~1 min, the Rust
# firmware for the side-by-side report ~50 s unless .ci/firmware.sh built it); plus cbindgen
# 0.29.4 (~1.5 min, once) and Debian's gcc, cmake, pkg-config, gcc-arm-none-eabi,
# libnewlib-arm-none-eabi and qemu-system-arm when missing. Each step is
# bounded (QEMU runs under a 120 s timeout). Steps:
#   1. the committed header is what cbindgen generates from the sources (fails on drift);
#   2. examples/c-host: the C host program, bit for bit against the Rust results (f32 and f64);
#   3. the install script, and consumers built through pkg-config and CMake find_package;
#   4. examples/firmware-c: the C firmware on QEMU mps2-an386, bit for bit against the host
#      f32 run, then its flash, stack and instructions per step beside the Rust firmware's.
# Called from .ci/run; can be run on its own. Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
stage() { printf '\n--- c.sh: %s\n' "$*"; }

need=()
command -v gcc >/dev/null || need+=(gcc)
command -v cmake >/dev/null || need+=(cmake)
command -v pkg-config >/dev/null || need+=(pkg-config)
command -v arm-none-eabi-gcc >/dev/null || need+=(gcc-arm-none-eabi)
[ -e /usr/lib/arm-none-eabi/newlib/thumb/v7e-m+fp/hard/libc_nano.a ] || need+=(libnewlib-arm-none-eabi)
command -v qemu-system-arm >/dev/null || need+=(qemu-system-arm)
if [ ${#need[@]} -gt 0 ]; then
    echo "installing ${need[*]}"
    apt-get update
    DEBIAN_FRONTEND=noninteractive apt-get install -y "${need[@]}"
fi
rustup target add thumbv7em-none-eabihf

stage "header drift (cbindgen, pinned in crates/mstfl-c/header.sh)"
crates/mstfl-c/header.sh --check

stage "no_std build of the library for thumbv7em-none-eabihf (warnings denied)"
CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$(pwd)/target}/thumbv7em-check-c" RUSTFLAGS="-D warnings" \
    cargo rustc -q --release -p mstfl-c --target thumbv7em-none-eabihf --no-default-features \
    --features f32,f64,rnea,panic-handler,all-joints,all-laws --crate-type staticlib

stage "C host example (examples/c-host)"
examples/c-host/run.sh

stage "install script, pkg-config and CMake consumers"
examples/c-host/consumer/consumers.sh

stage "C firmware on QEMU (examples/firmware-c)"
examples/firmware-c/run.sh

stage "C firmware beside the Rust firmware"
examples/firmware-c/report.sh
echo
echo "c.sh: all C ABI checks passed"
