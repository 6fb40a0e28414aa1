#!/usr/bin/env bash
# srex-model vs Pinocchio C++ on the same URDFs and the same seeded states, same run.
#   PYTHON=path/to/venv/bin/python benches/pinocchio/run.sh
#   ROUNDS=3 (default): interleaved rounds, ~2 min each.
# Needs: pip install pin example-robot-data cmeel-eigen cmeel-urdfdom-headers, g++.
# Compiling timings.cpp takes ~5 min and ~6 GB (cached in $CARGO_TARGET_DIR/pinocchio-bench).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
cd "$ROOT"
PYTHON=${PYTHON:-python3}
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
OUT=$TARGET/pinocchio-bench
mkdir -p "$OUT"
PREFIX=$("$PYTHON" -c 'import sysconfig, pathlib; print(pathlib.Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix")')
PANDA=$PREFIX/share/example-robot-data/robots/panda_description/urdf/panda.urdf
[ -f "$PANDA" ] || { echo "panda.urdf not found under $PREFIX (pip install example-robot-data)"; exit 1; }

if [ ! -x "$OUT/timings" ] || [ "$ROOT/benches/pinocchio/timings.cpp" -nt "$OUT/timings" ]; then
  echo "compiling timings.cpp against $PREFIX (minutes) ..."
  # Definitions from the wheel's lib/cmake/pinocchio (INTERFACE_COMPILE_DEFINITIONS).
  g++ -std=gnu++17 -O3 -DNDEBUG -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 -DPINOCCHIO_WITH_URDFDOM \
    -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3 -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0 \
    -I"$PREFIX/include" -I"$PREFIX/include/eigen3" -I"$PREFIX/include/urdfdom_headers" -I"$PREFIX/include/urdfdom" \
    "$ROOT/benches/pinocchio/timings.cpp" -o "$OUT/timings" -L"$PREFIX/lib" \
    -lpinocchio_default -lpinocchio_parsers -lboost_filesystem -lboost_serialization -lurdfdom_model \
    -Wl,-rpath,"$PREFIX/lib"
fi

cargo build --release -q -p srex-model --example dynamics_dump
"$TARGET/release/examples/dynamics_dump" export-srex "$OUT/srex_a.urdf" > "$OUT/srex_meta.json"
UR5=$PREFIX/share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
# A seeded random 12-joint chain (prismatic joints, fixed joints, locked branches) from the
# Pinocchio comparison's generator; prints the branch joints to lock.
CHAIN12_LOCK=$("$PYTHON" - "$OUT/chain12.urdf" <<'PY'
import sys, pathlib
sys.path.insert(0, "tests/pinocchio")
from test_vs_pinocchio import random_chain_urdf
import xml.etree.ElementTree as ET
text, chain = random_chain_urdf(12, 12000)
pathlib.Path(sys.argv[1]).write_text(text)
print(" ".join(j.get("name") for j in ET.fromstring(text).findall("joint") if j.get("type") != "fixed" and j.get("name") not in chain))
PY
)
# SREx armature: the model's (joints 1-4 0.12, 5-7 0.03); Pinocchio's armature here is one
# constant per robot, so the C++ side uses 0.12 (armature does not change the cost).
#
# Interleaved: ROUNDS rounds (default 3), and in each round every robot is timed on both sides
# back to back (Pinocchio, then criterion on that robot alone), so that the two numbers of a
# ratio are taken within seconds of each other; on a shared machine whose speed drifts over
# minutes the per-round ratio is what is comparable. The table gives the median over the rounds
# of each side and of the per-round ratio, with the ratio's range.
ROUNDS=${ROUNDS:-3}
cargo bench --bench model --no-run -q
pin_args() {
  case $1 in
    srex) echo "srex $OUT/srex_a.urdf tool 0.12" ;;
    panda) echo "panda $PANDA panda_hand 0.1 panda_finger_joint1 panda_finger_joint2" ;;
    ur5) echo "ur5 $UR5 tool0 0.1" ;;
    chain12) echo "chain12 $OUT/chain12.urdf tool 0.1 $CHAIN12_LOCK" ;;
  esac
}
rm -rf "$OUT/rounds"
for round in $(seq 1 "$ROUNDS"); do
  for robot in srex panda ur5 chain12; do
    mkdir -p "$OUT/rounds/$round/$robot"
    # shellcheck disable=SC2046
    "$OUT/timings" $(pin_args $robot) > "$OUT/rounds/$round/$robot/pinocchio.jsonl"
    MSTFL_PANDA_URDF=$PANDA MSTFL_UR5_URDF=$UR5 MSTFL_CHAIN12_URDF=$OUT/chain12.urdf \
      cargo bench -q --bench model -- --warm-up-time 1 --measurement-time 3 "^$robot/" >> "$OUT/criterion.log" 2>&1
    for algo in fk fk_jacobian rnea crba aba; do
      cp "$TARGET/criterion/$robot/$algo/new/estimates.json" "$OUT/rounds/$round/$robot/$algo.json"
    done
  done
done

"$PYTHON" - "$OUT/rounds" <<'PY'
import json, pathlib, platform, statistics, sys
rounds = sorted(p for p in pathlib.Path(sys.argv[1]).iterdir() if p.is_dir())
goal = {"fk": None, "fk_jacobian": 0.7, "rnea": 0.5, "crba": 0.7, "aba": 0.5}
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.processor())
print(f"machine: {cpu}, {platform.system()} {platform.machine()}; {len(rounds)} interleaved rounds")
print("| robot | algorithm | srex-model (ns, median of rounds) | Pinocchio C++ (ns, median of rounds) | ratio (median of per-round ratios) | ratio range | target |")
print("|---|---|---|---|---|---|---|")
for robot in ("srex", "panda", "ur5", "chain12"):
    for algo, g in goal.items():
        ours, theirs = [], []
        for r in rounds:
            pin = {x["algo"]: x["median_ns"] for x in map(json.loads, open(r / robot / "pinocchio.jsonl"))}
            ours.append(json.load(open(r / robot / f"{algo}.json"))["median"]["point_estimate"])
            theirs.append(pin[algo])
        ratios = [a / b for a, b in zip(ours, theirs)]
        m = statistics.median(ratios)
        t = "—" if g is None else (f"≤ {g} {'✓' if m <= g else '✗'} ({sum(x <= g for x in ratios)} of {len(ratios)} rounds)")
        print(f"| {robot} | {algo} | {statistics.median(ours):.0f} | {statistics.median(theirs):.0f} | {m:.2f} | {min(ratios):.2f}–{max(ratios):.2f} | {t} |")
PY
