"""Executor overhead of a population sweep (issue 14, item 6): the same sweep locally with 1
and 2 threads, on a Dask LocalCluster (2 worker processes, 1 thread each) and on a local Ray
(2 CPUs); per-run wall time of each, the 1 -> 2 thread speed-up, and each executor's overhead
per run against the local 2-thread cost, plus the peak RSS of every worker process.

The sweep: ``--runs`` runs of MSTFLTDC (recommended setup) on the ``srex`` profile, analytic
plant, the triangle task, each ``--duration`` s long (the paper's lap is 15 s; CI uses short
runs). Every configuration runs ``--repeats`` times, interleaved (1 thread, 2 threads, Dask,
Ray, then again), into a fresh directory each time; the figures are medians over the repeats.
The clusters start once, before the first repeat (their start-up is reported, not counted).

    python python/bench_sweep.py                              # 64 runs of 15 s, 3 repeats
    python python/bench_sweep.py --runs 24 --duration 1 --repeats 3     # the CI's short mode
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional

# Import the installed wheel, not python/mstfl beside this script (it has no compiled extension).
sys.path = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]


def spec(runs: int, duration_s: float) -> Dict[str, Any]:
    return {
        "name": "bench",
        "seed": 1,
        "sampling": "halton",
        "samples": runs,
        "profile": "srex",
        "plant": "analytic",
        "duration_s": duration_s,
        "controllers": [{"name": "MSTFLTDC recommended", "preset": "recommended"}],
    }


def peak_rss_mib(pid: int) -> Optional[float]:
    """Peak resident set size (VmHWM) of process ``pid``, MiB (Linux /proc; psutil has no
    peak on Linux)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        return None
    return None


def own_peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def worker_pids(ex: Any, n: int) -> List[int]:
    """The pids of the executor's worker processes: Dask's from ``client.run``; otherwise
    tasks returning os.getpid, several per worker, after the sweeps (workers are reused)."""
    client = getattr(ex, "_client", None)
    if client is not None:
        return sorted(client.run(os.getpid).values())
    return sorted(set(f.result() for f in [ex.submit(os.getpid) for _ in range(8 * n)]))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=64, help="runs in the sweep (default 64)")
    ap.add_argument("--duration", type=float, default=15.0, help="run length, s (default 15: one lap of the triangle)")
    ap.add_argument("--repeats", type=int, default=3, help="repeats of every configuration (default 3; medians)")
    ap.add_argument("--batch-size", type=int, default=None, help="runs per task (default mstfl.sweep.default_batch_size)")
    ap.add_argument("--no-dask", action="store_true", help="skip Dask")
    ap.add_argument("--no-ray", action="store_true", help="skip Ray")
    args = ap.parse_args()
    if args.runs < 1 or args.repeats < 1 or not args.duration > 0:
        ap.error("--runs and --repeats must be >= 1 and --duration > 0")

    import mstfl

    s = mstfl.sweep.load_spec(spec(args.runs, args.duration))
    n = s.plan().runs
    workdir = Path(tempfile.mkdtemp(prefix="mstfl-bench-sweep-"))
    counter = [0]

    def fresh() -> Path:
        counter[0] += 1
        return workdir / f"out-{counter[0]:03d}"

    configs: Dict[str, Callable[[], Any]] = {
        "local, 1 thread": lambda: mstfl.sweep(s, fresh(), threads=1),
        "local, 2 threads": lambda: mstfl.sweep(s, fresh(), threads=2),
    }
    rss: Dict[str, List[Optional[float]]] = {}
    startup: Dict[str, float] = {}
    closers: List[Callable[[], None]] = []
    executors: Dict[str, Any] = {}
    try:
        if not args.no_dask:
            import distributed

            t0 = time.perf_counter()
            cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
            client = distributed.Client(cluster)
            closers += [client.close, cluster.close]
            executors["Dask LocalCluster (2 workers)"] = client.get_executor()
            startup["Dask LocalCluster (2 workers)"] = time.perf_counter() - t0
        if not args.no_ray:
            import ray

            t0 = time.perf_counter()
            ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
            closers.append(ray.shutdown)
            executors["Ray (2 CPUs)"] = mstfl.RayExecutor()
            startup["Ray (2 CPUs)"] = time.perf_counter() - t0
        for name, ex in executors.items():
            configs[name] = lambda ex=ex: mstfl.sweep(s, fresh(), executor=ex, batch_size=args.batch_size)
        # One warm-up of each executor (imports on the workers, the first task's start).
        for name, ex in executors.items():
            ex.submit(mstfl.sweep._run_batch, s.canonical_json(), [0]).result()

        times: Dict[str, List[float]] = {k: [] for k in configs}
        for _ in range(args.repeats):
            for name, run in configs.items():
                t0 = time.perf_counter()
                p = run()
                times[name].append(time.perf_counter() - t0)
                assert p.done == p.total == n, p
        rss["local, 1 thread"] = rss["local, 2 threads"] = [own_peak_rss_mib()]
        for name, ex in executors.items():
            rss[name] = [peak_rss_mib(pid) for pid in worker_pids(ex, 2)]
    finally:
        for close in closers:
            try:
                close()
            except Exception as e:  # report, then carry on closing the others
                print(f"closing: {e}", file=sys.stderr)

    med = {k: statistics.median(v) for k, v in times.items()}
    local2 = med["local, 2 threads"] / n
    print(f"sweep: {n} runs of {args.duration:g} s (srex profile, analytic plant, MSTFLTDC recommended), {args.repeats} repeats, medians")
    for name, st in startup.items():
        print(f"  {name}: started in {st:.1f} s (not counted)")
    print(f"{'configuration':<32} {'wall s':>8} {'ms/run':>9} {'runs/s':>8} {'overhead ms/run':>16} {'vs local 2 thr':>15}  peak RSS per process, MiB")
    for name in configs:
        per_run = med[name] / n
        over = "" if name.startswith("local") else f"{(per_run - local2) * 1e3:+.2f}"
        rel = "" if name.startswith("local") else f"{per_run / local2 - 1:+.1%}"
        mem = ", ".join("?" if r is None else f"{r:.0f}" for r in rss.get(name, []))
        who = " (the driver; threads share it)" if name.startswith("local") else f" ({len(rss.get(name, []))} workers)"
        print(f"{name:<32} {med[name]:>8.2f} {per_run * 1e3:>9.2f} {1 / per_run:>8.1f} {over:>16} {rel:>15}  {mem}{who}")
    print(f"speed-up 1 -> 2 threads: {med['local, 1 thread'] / med['local, 2 threads']:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
