#!/usr/bin/env bash
# Installs the C package into a temporary prefix (crates/mstfl-c/install.sh) and builds and
# runs consumer.c against it twice: through `pkg-config --cflags --libs mstfl` (shared
# library) and through CMake `find_package(mstfl)` with `mstfl::mstfl` (shared) and
# `mstfl::static`. Needs gcc, pkg-config and cmake. Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")"
here=$(pwd)
root=$(cd ../../.. && pwd)
target=${CARGO_TARGET_DIR:-$root/target}
work="$target/c-consumers"
rm -rf "$work"
mkdir -p "$work"
prefix="$work/prefix"
"$root/crates/mstfl-c/install.sh" "$prefix"

echo "--- pkg-config: $(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs mstfl)"
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
echo "pkg-config --modversion mstfl: $(pkg-config --modversion mstfl)"
# shellcheck disable=SC2046
gcc -std=c11 -Wall -Wextra -Werror consumer.c $(pkg-config --cflags --libs mstfl) -o "$work/app-pkgconfig"
LD_LIBRARY_PATH="$prefix/lib" "$work/app-pkgconfig"

echo "--- CMake find_package(mstfl)"
cmake -S "$here" -B "$work/cmake-build" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release > "$work/cmake-configure.log"
cmake --build "$work/cmake-build" > "$work/cmake-build.log"
LD_LIBRARY_PATH="$prefix/lib" "$work/cmake-build/app"
"$work/cmake-build/app_static"
echo "consumers: pkg-config and CMake (shared and static) PASS"
