#!/usr/bin/env python3
"""1 -> 2 core scaling of a local sweep, measured in interleaved pairs (issue "Population
sweeps", item 6: scaling from 1 to 2 cores >= 1.8x for the 20 s triangle).

A sweep of RUNS runs (default 8) of MSTFLTDC in its recommended configuration on the `srex`
profile, analytic plant, the 20 s triangle task (the 15 s lap, then 5 s holding; 16 000
control periods each) is run with `mstfl sweep --threads 1` and `--threads 2`, each into a
fresh directory, PAIRS times (default 5). The two of a pair run back to back, in alternating
order (1, 2 then 2, 1, ...), so a drift of the machine's speed within the measurement
(on a shared VM the same 1-thread sweep was seen to take from 11.5 s to 19.8 s within four
minutes) acts on both members of a pair alike. The speed-up of a pair is wall(1) / wall(2);
the result is the median over the pairs, beside the medians of each thread count and the
CPU time per run (user + sys of the child, from `os.wait4`), which shows whether a run
costs more while the other core is busy.

    python3 benches/sweep_scaling.py                 # 5 pairs of 8 runs (about 3 min)
    python3 benches/sweep_scaling.py --pairs 9 --runs 8
    MSTFL_CLI=path/to/mstfl python3 benches/sweep_scaling.py   # a prebuilt CLI

Without MSTFL_CLI it builds and uses `cargo build --release -p mstfl-cli` (CARGO_TARGET_DIR
honoured). Stop other work on the machine first: this measures the machine as much as the
sweep. Prints a Markdown table (BENCHMARKS.md, "Sweeps").
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

SPEC = """\
seed = 1
sampling = "halton"
samples = {runs}
profile = "srex"
plant = "analytic"
duration_s = 20

[[controllers]]
name = "MSTFLTDC recommended"
preset = "recommended"
"""


def cli() -> Path:
    exe = os.environ.get("MSTFL_CLI")
    if exe:
        return Path(exe)
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "mstfl-cli"], cwd=ROOT, check=True)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    if not target.is_absolute():
        target = ROOT / target
    return target / "release" / "mstfl"


def one(exe: Path, spec: Path, out: Path, threads: int) -> tuple[float, float]:
    """Wall time (s) and child CPU time (s) of one sweep into a fresh `out`."""
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.perf_counter()
    p = subprocess.Popen([str(exe), "sweep", str(spec), "--out", str(out), "--threads", str(threads), "--no-progress"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    err = p.stderr.read().decode() if p.stderr else ""
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"mstfl sweep --threads {threads} failed:\n{err}")
    return wall, usage.ru_utime + usage.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pairs", type=int, default=5, help="interleaved (1 thread, 2 threads) pairs (default 5)")
    ap.add_argument("--runs", type=int, default=8, help="runs per sweep (default 8; even, so 2 threads share them evenly)")
    args = ap.parse_args()
    if args.pairs < 1 or args.runs < 2:
        sys.exit("--pairs must be >= 1 and --runs >= 2")
    exe = cli()
    with tempfile.TemporaryDirectory(prefix="mstfl-sweep-scaling-") as tmp:
        spec = Path(tmp) / "spec.toml"
        spec.write_text(SPEC.format(runs=args.runs))
        out = Path(tmp) / "out"
        load0 = os.getloadavg()
        walls: dict[int, list[float]] = {1: [], 2: []}
        cpus: dict[int, list[float]] = {1: [], 2: []}
        ratios = []
        for i in range(args.pairs):
            order = (1, 2) if i % 2 == 0 else (2, 1)
            pair = {}
            for th in order:
                w, c = one(exe, spec, out, th)
                walls[th].append(w)
                cpus[th].append(c)
                pair[th] = w
            ratios.append(pair[1] / pair[2])
            print(f"pair {i + 1}: 1 thread {pair[1]:.2f} s, 2 threads {pair[2]:.2f} s, speed-up {ratios[-1]:.2f}x", file=sys.stderr)
        load1 = os.getloadavg()
    med = {th: statistics.median(v) for th, v in walls.items()}
    cpu = {th: statistics.median(v) / args.runs for th, v in cpus.items()}
    print(f"machine: {os.cpu_count()} logical CPUs; load average (1, 5, 15 min) before {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, after {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}")
    print(f"sweep: {args.runs} runs of 20 s (srex, analytic, MSTFLTDC recommended), {args.pairs} interleaved pairs\n")
    print("| threads | median wall | CPU per run | runs/s |")
    print("|---|---|---|---|")
    for th in (1, 2):
        print(f"| {th} | {med[th]:.2f} s | {cpu[th]:.2f} s | {args.runs / med[th]:.2f} |")
    print(f"\nspeed-up 1 -> 2 threads: median of the pairs {statistics.median(ratios):.2f}x (pairs: {', '.join(f'{r:.2f}' for r in ratios)}; min {min(ratios):.2f}x)")


if __name__ == "__main__":
    main()
