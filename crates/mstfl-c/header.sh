#!/usr/bin/env bash
# Generates include/mstfl.h from the crate's sources with cbindgen (pinned below; installed
# from crates.io with `cargo install --locked` when missing or of another version).
#
#   ./header.sh           # regenerate include/mstfl.h
#   ./header.sh --check   # regenerate to a temporary file and fail (exit 1) on any drift
#
# The header is committed; nothing runs cbindgen at build time.
set -euo pipefail
cd "$(dirname "$0")"
CBINDGEN_VERSION=0.29.4
if ! command -v cbindgen >/dev/null || [ "$(cbindgen --version)" != "cbindgen $CBINDGEN_VERSION" ]; then
    echo "header.sh: installing cbindgen $CBINDGEN_VERSION"
    cargo install cbindgen --version "$CBINDGEN_VERSION" --locked
fi
gen() { cbindgen --quiet --config cbindgen.toml --crate mstfl-c --output "$1" .; }
if [ "${1:-}" = "--check" ]; then
    tmp=$(mktemp)
    trap 'rm -f "$tmp"' EXIT
    gen "$tmp"
    if ! diff -u include/mstfl.h "$tmp"; then
        echo "header.sh: include/mstfl.h differs from the sources; run crates/mstfl-c/header.sh and commit it" >&2
        exit 1
    fi
    echo "header.sh: include/mstfl.h is up to date ($(wc -l < include/mstfl.h) lines, cbindgen $CBINDGEN_VERSION)"
else
    gen include/mstfl.h
    echo "header.sh: wrote include/mstfl.h ($(wc -l < include/mstfl.h) lines)"
fi
