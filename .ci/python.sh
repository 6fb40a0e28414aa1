#!/usr/bin/env bash
# The Python package: a fresh venv, the wheel built by maturin and installed, pytest, the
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

stage "build the wheel (maturin build --release, abi3) and install it"
wheels="$root/target/py-wheels"
rm -rf "$wheels"
(cd python && "$venv/bin/maturin" build --release --out "$wheels")
"$py" -m pip install --quiet --disable-pip-version-check --force-reinstall "$wheels"/mstfl-*.whl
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
