#!/usr/bin/env bash
# The crates as a registry serves them: `cargo package` with verification for every crate
# meant to be published (mstfl-core, srex-model, srex-sim, srex-report, srex-sweep,
# mstfl-cli, mstfl-c), in dependency order. Cargo builds each packaged crate alone from its
# .crate file, resolving its siblings from a temporary local registry of the ones packaged
# before it, so a file left out of a package, a path dependency without a version, or a
# sibling version that does not match the workspace version fails here. Not published: the
# umbrella `mstfl` (integration tests, benches) and `mstfl-py` (it ships as the Python wheel).
# Then checks that each package carries its README and mstfl-c its header and CMake files.
#
# Cost on 2 cores: ~8 min (every crate is verified in the dev profile without the workspace's
# opt-level overrides; debug info off to save link time).
set -euo pipefail
cd "$(dirname "$0")/.."
published=(mstfl-core srex-model srex-sim srex-report srex-sweep mstfl-cli mstfl-c)

version=$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json,sys; print(next(p["version"] for p in json.load(sys.stdin)["packages"] if p["name"]=="mstfl-core"))')

# Cargo verifies a crate against its siblings through a temporary local registry and unpacks
# each sibling into $CARGO_HOME/registry/src/-<hash of the registry's path>/<crate>-<version>;
# it never unpacks again over an existing directory. A second packaging run from the same
# checkout path with the same version but changed code (every CI run of this repository)
# would verify against the first run's sources: seen here as srex-report failing to build
# against a week-old srex-model. Remove our crates' unpacked copies from those path-hashed
# registries (their directory names start with "-"; crates.io's do not) first.
cargo_home=${CARGO_HOME:-$HOME/.cargo}
for c in "${published[@]}"; do
    rm -rf "$cargo_home"/registry/src/-*/"$c-$version"
done

CARGO_PROFILE_DEV_DEBUG=0 cargo package --locked --workspace --exclude mstfl --exclude mstfl-py
for c in "${published[@]}"; do
    crate="target/package/$c-$version.crate"
    [ -f "$crate" ] || { echo "missing package $crate" >&2; exit 1; }
    list=$(tar tzf "$crate")
    for f in Cargo.toml README.md src/; do
        grep -qx "$c-$version/$f.*" <<<"$list" || { echo "$crate lacks $f" >&2; exit 1; }
    done
done
list=$(tar tzf "target/package/mstfl-c-$version.crate")
for f in include/mstfl.h cmake/mstflConfig.cmake.in cmake/mstflConfigVersion.cmake.in install.sh; do
    grep -qx "mstfl-c-$version/$f" <<<"$list" || { echo "mstfl-c package lacks $f" >&2; exit 1; }
done
echo "packaged and verified: ${published[*]} ($version)"
