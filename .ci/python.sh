#!/usr/bin/env bash
# The Python package as a registry serves it: a fresh venv, the sdist, the manylinux2014 wheel
# built from it (auditwheel, twine), installed; pytest, the
# step-vs-pin.rnea benchmark, and every notebook executed. Exits non-zero on any failure.
#
# Environment:
#   MSTFL_PY_VENV        venv path (default target/py-venv); recreated unless MSTFL_PY_REUSE_VENV=1
#   MSTFL_QUICK          1 (default here) = notebooks use shorter runs and coarser grids; 0 = full
#   CARGO_TARGET_DIR     honoured by maturin/cargo as usual
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
stage() { printf '\n=== %s ===\n' "$*"; }
t_start=$(date +%s)

venv="${MSTFL_PY_VENV:-$root/target/py-venv}"
stage "python venv ($venv) with the test requirements from PyPI"
if [ "${MSTFL_PY_REUSE_VENV:-0}" != 1 ]; then rm -rf "$venv"; fi
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
py="$venv/bin/python"
"$py" -m pip install --quiet --disable-pip-version-check --upgrade pip
"$py" -m pip install --quiet --disable-pip-version-check -r python/requirements-ci.txt

stage "sdist (maturin sdist): what a registry serves as the source package"
dist="$root/target/py-dist"
wheels="$root/target/py-wheels"
rm -rf "$dist" "$wheels"
(cd python && "$venv/bin/maturin" sdist --out "$dist")
sdist=$(ls "$dist"/mstfl-*.tar.gz)

stage "the wheel built from the sdist (pip wheel: maturin's PEP 517 backend, release, zig linker, manylinux2014)"
# zig links against glibc 2.17's symbol versions whatever glibc this machine has, so the wheel
# installs on every manylinux2014 system (RHEL/CentOS 7 and later, Debian 8+, Ubuntu 14.04+);
# a native link on Debian 12 would require glibc 2.35. maturin checks the tag's symbol policy
# while it builds; auditwheel checks it again below. --no-build-isolation: the venv's maturin
# and ziglang (from requirements-ci.txt) build it. Its own target directory: the sources must
# come from the sdist (cargo would otherwise take the repository build's artifacts as fresh:
# maturin gives the sdist's files old timestamps), so a file missing from the sdist fails here.
# No debug info (the wheel is stripped anyway): ~6-8 min on 2 cores.
rm -rf "$root/target/sdist-build"
PATH="$venv/bin:$PATH" CARGO_TARGET_DIR="$root/target/sdist-build" CARGO_PROFILE_RELEASE_DEBUG=0 \
    MATURIN_PEP517_ARGS="--zig --compatibility manylinux2014" \
    "$py" -m pip wheel --quiet --disable-pip-version-check --no-deps --no-build-isolation "$sdist" -w "$wheels"
wheel=$(ls "$wheels"/mstfl-*.whl)
case "$(basename "$wheel")" in
    *-cp310-abi3-manylinux2014_x86_64.manylinux_2_17_x86_64.whl) ;;
    *) echo "unexpected wheel tag: $(basename "$wheel")" >&2; exit 1 ;;
esac

stage "auditwheel show (manylinux_2_17) and twine check --strict (sdist and wheel)"
shown=$("$venv/bin/auditwheel" show "$wheel" | tr -s ' \n' ' ')
echo "$shown"
grep -q 'is consistent with the following platform tag: "manylinux_2_17_x86_64"' <<<"$shown" \
    || { echo "auditwheel does not accept the wheel as manylinux_2_17_x86_64" >&2; exit 1; }
"$venv/bin/twine" check --strict "$sdist" "$wheel"

stage "install the wheel built from the sdist (the test suite below runs against it)"
"$py" -m pip install --quiet --disable-pip-version-check --force-reinstall "$wheel"
# Import check from a neutral directory (python/mstfl has no compiled extension).
(cd "$root/target" && "$py" -c "import mstfl, sys; print('mstfl', mstfl.__version__, 'from', mstfl.__file__)")

stage "pytest python/tests (filterwarnings = error; stubtest, doctests, Pinocchio, MCAP)"
"$venv/bin/pytest" python/tests -q

stage "step vs pin.rnea (same run)"
"$py" python/bench_step.py --number 20000 --repeats 9

stage "sweep executors: local 1/2 threads, Dask LocalCluster, Ray (same run, short mode)"
timeout 300 "$py" python/bench_sweep.py --runs 24 --duration 1 --repeats 3

stage "notebooks (nbclient, Agg backend, figures to target/py-notebooks)"
MSTFL_QUICK="${MSTFL_QUICK:-1}" "$py" python/notebooks/run_notebooks.py --out "$root/target/py-notebooks"

echo
echo "python: all stages passed in $(( $(date +%s) - t_start )) s"
