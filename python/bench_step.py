"""Per-call cost of a controller step from Python, against Rust and Pinocchio in the same run.

Prints the median wall time per call, over ``--repeats`` batches of ``--number`` calls, of
``Mstfltdc.step`` (model-free nominal, the paper's case) with ``out=`` (no allocation) and
without (a new result array), with Python lists (the array-like fallback), with the RNEA
nominal, of ``mstfl.rnea`` and ``pin.rnea`` on the SREx model (exported to URDF and loaded
by Pinocchio), of a trivial pyo3 call (``Mstfltdc._noop()``, a method that does nothing)
and of the same step in a Rust loop (``Mstfltdc._bench_step_ns``, no Python in the loop).
Then the target check of the thin step: Python step (``out=``) <= Rust step + 3 x trivial
call, judged on the fastest ``out=`` entry point (``step(..., out=)`` or ``step_packed(x, dt,
out)``, ``x`` the five inputs packed in one (5, 7) array), ``step``'s own overhead printed
beside it. Needs ``pin`` (PyPI) for the Pinocchio comparison.

    python python/bench_step.py [--number 20000] [--repeats 15] [--only CASE]
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import statistics
import sys
import time
from pathlib import Path

# Every timed call is single-threaded: keep OpenBLAS from starting a thread pool whose idle
# threads spin on the other cores (seen in a profile of this script as blas_thread_server).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

# This file sits next to the package source (python/mstfl, without the compiled extension):
# drop its own directory from the path so that the installed wheel is imported.
sys.path = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]

import mstfl  # noqa: E402


def compile_loop(stmt: str, names: list[str]):
    """A loop of ``n`` executions of the statement ``stmt`` as a user's control loop runs it
    (``for _ in it: ctl.step_packed(x, dt, out)``), its names bound as local variables, timed on
    both clocks: ``loop(n, *values) -> (wall s, process CPU s)``. No Python function frame per
    call (a ``lambda: ctl.step(...)`` adds one, a cost of Python's and not of the call)."""
    src = (
        f"def _loop(_n, {', '.join(names)}):\n"
        "    _it = _repeat(None, _n)\n"
        "    _w0, _c0 = _perf(), _cpu()\n"
        "    for _ in _it:\n"
        f"        {stmt}\n"
        "    return _perf() - _w0, _cpu() - _c0\n"
    )
    g = {"_repeat": itertools.repeat, "_perf": time.perf_counter, "_cpu": time.process_time}
    exec(compile(src, f"<loop: {stmt}>", "exec"), g)  # noqa: S102 - our own statement text
    return g["_loop"]


def batch(stmt: str, ns: dict, n: int) -> tuple[float, float]:
    """Wall and process CPU time of `n` executions of `stmt` with the names of `ns` (one batch)."""
    names = sorted(ns)
    return compile_loop(stmt, names)(n, *(ns[k] for k in names))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--number", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument(
        "--only",
        choices=["empty", "noop", "step_packed", "rust"],
        help="run one case's loop --number times, untimed, and exit: for an instruction count "
        "(valgrind --tool=callgrind python python/bench_step.py --only CASE --number N, minus the "
        "same with --number 0, divided by N); empty is the loop without a call",
    )
    args = ap.parse_args()

    model = mstfl.srex()
    rng = np.random.default_rng(0)
    q = mstfl.srex_home() + 0.05 * rng.standard_normal(7)
    qd = 0.1 * rng.standard_normal(7)
    q_d, qd_d, qdd_d = q + 0.01, qd * 0.5, 0.1 * rng.standard_normal(7)
    qdd = 0.1 * rng.standard_normal(7)
    lists = [list(x) for x in (q, qd, q_d, qd_d, qdd_d)]
    packed = np.ascontiguousarray(np.stack((q, qd, q_d, qd_d, qdd_d)))  # (5, 7): step_packed's x
    out = np.empty(7)
    dt = mstfl.PAPER_SAMPLE_PERIOD_S

    m_bar = mstfl.model_free_m_bar(model, q=mstfl.srex_home())
    # The default configuration (torque-rate limit, supervision) except the stale-frame check:
    # the same inputs every call are a stale frame while moving, rejected and, 20 in a row, latched.
    config = mstfl.Config(supervision=mstfl.Supervision(stale_velocity_rad_s=math.inf))
    free = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(m_bar), config)
    in_rust = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(m_bar), config)
    rnea_ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.RneaNominal(model), config)
    # Warm up (and check the calls work and agree).
    np.testing.assert_array_equal(free.step(q, qd, q_d, qd_d, qdd_d, dt), in_rust.step(q, qd, q_d, qd_d, qdd_d, dt))
    np.testing.assert_array_equal(free.step_packed(packed, dt, out), in_rust.step(q, qd, q_d, qd_d, qdd_d, dt))
    rnea_ctl.step(q, qd, q_d, qd_d, qdd_d, dt)

    # Every variant is timed once per round, the rounds interleaved, so that all of them see
    # the same machine load; the result is the median over the rounds.
    n, r = args.number, args.repeats
    # Each case is a statement, run in a compiled loop as a user's loop runs it (see
    # `compile_loop`); the trivial call through a lambda shows what a Python frame per call
    # would add (printed for reference, not used by the target).
    cases = {
        "trivial pyo3 call (Mstfltdc._noop)": "free._noop()",
        "trivial pyo3 call through a lambda": "noop_lambda()",
        "mstfl Mstfltdc.step (model-free, out=)": "free.step(q, qd, q_d, qd_d, qdd_d, dt, out=out)",
        "mstfl Mstfltdc.step_packed (model-free, out)": "free.step_packed(packed, dt, out)",
        "mstfl Mstfltdc.step (model-free)": "free.step(q, qd, q_d, qd_d, qdd_d, dt)",
        "mstfl Mstfltdc.step (model-free, lists)": "free.step(*lists, dt)",
        "mstfl Mstfltdc.step_terms (model-free)": "free.step_terms(q, qd, q_d, qd_d, qdd_d, dt)",
        "mstfl Mstfltdc.step (RNEA nominal)": "rnea_ctl.step(q, qd, q_d, qd_d, qdd_d, dt)",
        "mstfl.rnea": "mstfl.rnea(model, q, qd, qdd)",
    }
    ns = {
        "free": free,
        "noop_lambda": lambda: free._noop(),
        "rnea_ctl": rnea_ctl,
        "mstfl": mstfl,
        "model": model,
        "q": q,
        "qd": qd,
        "q_d": q_d,
        "qd_d": qd_d,
        "qdd_d": qdd_d,
        "qdd": qdd,
        "dt": dt,
        "out": out,
        "packed": packed,
        "lists": lists,
    }
    try:
        import pinocchio as pin
    except ImportError:
        pin = None
    if pin is not None:
        pmodel = pin.buildModelFromXML(model.to_urdf_string("srex"))
        pmodel.armature[:] = model.armature
        pdata = pmodel.createData()
        cases["pin.rnea"] = "pin.rnea(pmodel, pdata, q, qd, qdd)"
        ns.update(pin=pin, pmodel=pmodel, pdata=pdata)
    rust = "Rust Mstfltdc step (model-free, Rust loop)"
    cases[rust] = ""
    if args.only is not None:
        if args.only == "rust":
            in_rust._bench_step_ns(q, qd, q_d, qd_d, qdd_d, dt, n)
        else:
            stmt = {"empty": "pass", "noop": cases["trivial pyo3 call (Mstfltdc._noop)"], "step_packed": cases["mstfl Mstfltdc.step_packed (model-free, out)"]}[args.only]
            batch(stmt, ns, n)
        return
    # Wall time (what a control loop sees) and the process's CPU time (what the calls cost when
    # other processes share the cores: time spent descheduled is not counted).
    samples: dict[str, list[float]] = {k: [] for k in cases}
    cpu: dict[str, list[float]] = {k: [] for k in cases}
    for _ in range(r):
        for k, stmt in cases.items():
            if k == rust:
                w0, c0 = time.perf_counter(), time.process_time()
                in_rust._bench_step_ns(q, qd, q_d, qd_d, qdd_d, dt, n)
                w, c = time.perf_counter() - w0, time.process_time() - c0
            else:
                w, c = batch(stmt, ns, n)
            samples[k].append(w / n * 1e6)
            cpu[k].append(c / n * 1e6)
    results = {k: statistics.median(v) for k, v in samples.items()}
    results_cpu = {k: statistics.median(v) for k, v in cpu.items()}

    width = max(len(k) for k in results)
    print(f"median per call over {r} x {n} calls (wall, process CPU):")
    for k, v in results.items():
        print(f"  {k:<{width}}  {v:7.3f} us  {results_cpu[k]:7.3f} us")

    # The target judges the fastest documented entry point that writes into a caller's array
    # (step with out=, or step_packed); step's own numbers are printed beside it.
    entry_points = {"step (out=)": "mstfl Mstfltdc.step (model-free, out=)", "step_packed": "mstfl Mstfltdc.step_packed (model-free, out)"}
    for clock, res in (("wall", results), ("cpu", results_cpu)):
        rust_step = res[rust]
        trivial = res["trivial pyo3 call (Mstfltdc._noop)"]
        target = rust_step + 3 * trivial
        for label, k in entry_points.items():
            print(f"    python {label} - rust step = {res[k] - rust_step:.3f} us = {(res[k] - rust_step) / trivial:.2f} x trivial call")
        label, k = min(entry_points.items(), key=lambda e: res[e[1]])
        py_step = res[k]
        verdict = "met" if py_step <= target else "NOT met"
        print(f"  target ({clock}): python {label} {py_step:.3f} us <= rust step {rust_step:.3f} + 3 x trivial {trivial:.3f} = {target:.3f} us: {verdict}")
    if "pin.rnea" in results:
        base = results["pin.rnea"]
        for k in ("mstfl Mstfltdc.step (model-free)", "mstfl Mstfltdc.step (RNEA nominal)", "mstfl.rnea"):
            print(f"  ratio {k} / pin.rnea = {results[k] / base:.2f}")
    else:
        print("  (pin not installed: no pin.rnea comparison)")
    if pin is not None:
        dynamics_beside_pin(pin, max(1, n // 4), r)


def chain_urdf(n: int, seed: int) -> str:
    """A seeded serial chain of ``n`` revolute joints (axes alternating z, y, x; links 0.1–0.3 m,
    0.5–3 kg, diagonal inertias) as URDF text, ``base`` to ``tip``."""
    rng = np.random.default_rng(seed)
    links = ['<link name="base"/>']
    joints = []
    axes = ["0 0 1", "0 1 0", "1 0 0"]
    for i in range(n):
        m = rng.uniform(0.5, 3.0)
        ixx, iyy, izz = rng.uniform(0.002, 0.02, 3)
        links.append(
            f'<link name="l{i}"><inertial><origin xyz="0 0 {rng.uniform(0.02, 0.1):.4f}"/><mass value="{m:.4f}"/>'
            f'<inertia ixx="{ixx + iyy:.5f}" iyy="{iyy + izz:.5f}" izz="{izz + ixx:.5f}" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        )
        parent = "base" if i == 0 else f"l{i - 1}"
        joints.append(
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>'
            f'<origin xyz="0 0 {0.0 if i == 0 else rng.uniform(0.1, 0.3):.4f}"/><axis xyz="{axes[i % 3]}"/>'
            f'<limit lower="-3" upper="3" effort="50" velocity="3"/></joint>'
        )
    links.append('<link name="tip"/>')
    joints.append(f'<joint name="jtip" type="fixed"><parent link="l{n - 1}"/><child link="tip"/><origin xyz="0 0 0.1"/></joint>')
    return f'<robot name="chain{n}">' + "".join(links + joints) + "</robot>"


def dynamics_beside_pin(pin, n: int, r: int) -> None:
    """Per-call time from Python of mstfl's dynamics beside Pinocchio's Python bindings, on
    seeded chains of 6, 7 and 12 joints (the same URDF text loaded by both)."""
    print(f"dynamics per call from Python, median over {r} x {n} calls (wall): mstfl / pin")
    for nq in (6, 7, 12):
        xml = chain_urdf(nq, seed=nq)
        m = mstfl.Model.from_urdf_str(xml, "base", "tip")
        pm = pin.buildModelFromXML(xml)
        pdata = pm.createData()
        rng = np.random.default_rng(nq)
        q, qd, qdd = (rng.uniform(-1, 1, nq) for _ in range(3))
        tau = mstfl.rnea(m, q, qd, qdd)
        np.testing.assert_allclose(tau, pin.rnea(pm, pdata, q, qd, qdd), rtol=1e-9, atol=1e-9)
        pairs = {
            "rnea": ("mstfl.rnea(m, q, qd, qdd)", "pin.rnea(pm, pdata, q, qd, qdd)"),
            "crba": ("mstfl.crba(m, q)", "pin.crba(pm, pdata, q)"),
            "aba": ("mstfl.aba(m, q, qd, tau)", "pin.aba(pm, pdata, q, qd, tau)"),
        }
        ns = {"mstfl": mstfl, "pin": pin, "m": m, "pm": pm, "pdata": pdata, "q": q, "qd": qd, "qdd": qdd, "tau": tau}
        row = []
        for name, (fm, fp) in pairs.items():
            tm, tp = [], []
            for _ in range(r):
                tm.append(batch(fm, ns, n)[0] / n * 1e6)
                tp.append(batch(fp, ns, n)[0] / n * 1e6)
            a, b = statistics.median(tm), statistics.median(tp)
            row.append(f"{name} {a:.2f} / {b:.2f} us = {a / b:.2f}")
        print(f"  N = {nq:2}: " + ", ".join(row))


if __name__ == "__main__":
    main()
