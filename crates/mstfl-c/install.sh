#!/usr/bin/env bash
# Builds the host libraries (release) and installs the C package under PREFIX:
#
#   crates/mstfl-c/install.sh PREFIX
#
#   PREFIX/include/mstfl.h
#   PREFIX/lib/libmstfl.a, PREFIX/lib/libmstfl.so     (the crate's libmstfl_c.{a,so})
#   PREFIX/lib/pkgconfig/mstfl.pc                     pkg-config --cflags --libs mstfl
#   PREFIX/lib/cmake/mstfl/mstflConfig.cmake          find_package(mstfl) -> mstfl::mstfl (shared),
#   PREFIX/lib/cmake/mstfl/mstflConfigVersion.cmake                          mstfl::static
#
# The CMake package is relocatable (paths relative to the config file); the .pc file names
# PREFIX. Set MSTFL_NO_BUILD=1 to install an already built target/release.
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: $0 PREFIX" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
mkdir -p "$1"
prefix=$(cd "$1" && pwd)
target=${CARGO_TARGET_DIR:-$root/target}
version=$(sed -n 's/^version = "\(.*\)"/\1/p' "$root/Cargo.toml" | head -1)
# What the Rust standard library in the static library needs from the system (the library
# itself links nothing else): asked of this toolchain with an empty std staticlib
# (`rustc --print native-static-libs`, about a second), so the list is right for this host's
# C library (glibc: -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc; musl and others differ).
probe=$(mktemp -d)
trap 'rm -rf "$probe"' EXIT
private_libs=$(${RUSTC:-rustc} --edition 2021 --crate-type staticlib --crate-name mstfl_probe --print native-static-libs --out-dir "$probe" - </dev/null 2>&1 | sed -n 's/.*native-static-libs: //p' | head -1)
[ -n "$private_libs" ] || { echo "install.sh: rustc did not print the native libraries a static library needs" >&2; exit 1; }

if [ -z "${MSTFL_NO_BUILD:-}" ]; then
    (cd "$root" && cargo build -q --release -p mstfl-c)
fi
install -d "$prefix/include" "$prefix/lib/pkgconfig" "$prefix/lib/cmake/mstfl"
install -m 644 "$here/include/mstfl.h" "$prefix/include/mstfl.h"
install -m 644 "$target/release/libmstfl_c.a" "$prefix/lib/libmstfl.a"
install -m 755 "$target/release/libmstfl_c.so" "$prefix/lib/libmstfl.so"

cat > "$prefix/lib/pkgconfig/mstfl.pc" <<PC
prefix=$prefix
libdir=\${prefix}/lib
includedir=\${prefix}/include

Name: mstfl
Description: MSTFLTDC and baseline controllers for the SREx exoskeleton (C ABI over mstfl-core)
Version: $version
Cflags: -I\${includedir}
Libs: -L\${libdir} -lmstfl
Libs.private: $private_libs
PC

sed -e "s/@MSTFL_VERSION@/$version/g" -e "s/@MSTFL_PRIVATE_LIBS@/${private_libs//-l/}/g" \
    "$here/cmake/mstflConfig.cmake.in" > "$prefix/lib/cmake/mstfl/mstflConfig.cmake"
sed -e "s/@MSTFL_VERSION@/$version/g" "$here/cmake/mstflConfigVersion.cmake.in" > "$prefix/lib/cmake/mstfl/mstflConfigVersion.cmake"
echo "install.sh: mstfl $version installed under $prefix"
