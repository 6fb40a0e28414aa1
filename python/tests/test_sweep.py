"""Population sweeps from Python (mstfl.sweep): the local rayon sweep with progress and
resume, bad specifications and directories, and the executor driver (thread and process
pools, a Dask LocalCluster, a local Ray), whose rows must equal the local sweep's bit for bit."""

import concurrent.futures as cf
import json
import math
import multiprocessing
import os
import signal
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import mstfl
from mstfl.sweep import default_batch_size, executor_workers, load_spec

pa = pytest.importorskip("pyarrow")


def spec_dict(samples, duration_s, rows_per_part=8, name="test"):
    """A fast sweep: ideal profile, analytic plant, short runs, two controllers, a varying
    disturbance and plant delay (halton)."""
    return {
        "name": name,
        "seed": 3,
        "sampling": "halton",
        "samples": samples,
        "profile": "ideal",
        "plant": "analytic",
        "duration_s": duration_s,
        "plant_levels": {"disturbance_scale": {"range": [0.0, 2.0]}, "delay_samples": {"values": [0, 1, 2]}},
        "controllers": [
            {"name": "MSTFLTDC paper", "preset": "paper", "law": "MSTFLTDC"},
            {"name": "TDC", "preset": "custom", "law": "TDC", "gains": {"omega": 20.0}, "m_bar_scale": 0.5},
        ],
        "output": {"rows_per_part": rows_per_part},
    }


SMALL = spec_dict(samples=12, duration_s=0.3, rows_per_part=5)  # 24 runs
# The cluster comparison: 200 runs of 0.15 s (see python/README.md, "Population sweeps").
BIG = spec_dict(samples=100, duration_s=0.15, rows_per_part=16, name="cluster")

SMALL_TOML = """
name = "test"
seed = 3
sampling = "halton"
samples = 12
profile = "ideal"
plant = "analytic"
duration_s = 0.3

[plant_levels]
disturbance_scale = { range = [0.0, 2.0] }
delay_samples = { values = [0, 1, 2] }

[[controllers]]
name = "MSTFLTDC paper"
preset = "paper"
law = "MSTFLTDC"

[[controllers]]
name = "TDC"
preset = "custom"
law = "TDC"
gains = { omega = 20.0 }
m_bar_scale = 0.5

[output]
rows_per_part = 5
"""


def assert_identical(a, b):
    """Same schema (names, types, the fingerprint metadata) and the same values bit for bit
    (NaN equals NaN in the same cell; Table.equals would call two NaN cells different)."""
    if not a.schema.equals(b.schema, check_metadata=True):
        diff = [f"{x} != {y}" for x, y in zip(a.schema, b.schema) if not x.equals(y)]
        raise AssertionError(f"schemas differ: {diff or (a.schema.metadata, b.schema.metadata)}")
    assert a.num_rows == b.num_rows
    for name in a.column_names:
        x, y = a.column(name).combine_chunks(), b.column(name).combine_chunks()
        if pa.types.is_floating(x.type):
            assert x.null_count == 0 and y.null_count == 0, name
            xb, yb = x.to_numpy(zero_copy_only=False).view(np.uint64), y.to_numpy(zero_copy_only=False).view(np.uint64)
            assert np.array_equal(xb, yb), f"column {name} differs"
        else:
            assert x.equals(y), f"column {name} differs"


def status(out):
    return json.loads((Path(out) / "status.json").read_text())


@pytest.fixture(scope="module")
def small_reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "reference"
    mstfl.sweep(SMALL, out, threads=2)
    return mstfl.read_sweep_table(out)


@pytest.fixture(scope="module")
def big_reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "big-local"
    t0 = time.perf_counter()
    p = mstfl.sweep(BIG, out, threads=2)
    wall = time.perf_counter() - t0
    print(f"\nlocal 2 threads: {p.total} runs in {wall:.2f} s ({p.total / wall:.1f} runs/s)")
    return mstfl.read_sweep_table(out)


# --- the specification ---------------------------------------------------------------


def test_spec_forms_agree_and_plan(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(SMALL_TOML)
    forms = [load_spec(SMALL), load_spec(SMALL_TOML), load_spec(path), load_spec(str(path))]
    assert len({f.fingerprint for f in forms}) == 1
    assert len({f.canonical_json() for f in forms}) == 1
    assert len(forms[0].fingerprint) == 64
    plan = forms[0].plan()
    assert (plan.runs, plan.samples, plan.controllers) == (24, 12, ["MSTFLTDC paper", "TDC"])
    assert plan.fingerprint == forms[0].fingerprint
    canonical = json.loads(plan.canonical_json())
    assert canonical["parameter_error"]["mass_rel"] == 0.2  # a default, filled in
    # The canonical JSON is itself a specification with the same fingerprint.
    assert mstfl.SweepSpec.from_json(plan.canonical_json()).fingerprint == plan.fingerprint
    other = dict(SMALL, seed=4)
    assert load_spec(other).fingerprint != plan.fingerprint
    with pytest.raises(TypeError, match="spec"):
        load_spec(42)


def _with(**changes):
    d = json.loads(json.dumps(SMALL))
    for k, v in changes.items():
        d[k] = v
    return d


BAD_SPECS = {
    "unknown key": (_with(durration=1.0), "durration", None),
    "unknown nested key": (_with(plant_levels={"delay_sample": 1}), "delay_sample", None),
    "bad law": (_with(controllers=[{"name": "x", "preset": "paper", "law": "FOO"}]), "FOO", "controllers[0].law"),
    "bad sampling": (_with(sampling="sobol"), "sobol", None),
    "zero samples": (_with(samples=0), None, "samples"),
    "grid needs points": (_with(sampling="grid"), None, "population.height_percentile"),
    "negative gain": (_with(controllers=[{"name": "x", "preset": "custom", "law": "TDC", "gains": {"omega": -20.0}}]), None, "controllers[0].gains."),
    "mass out of range": (
        _with(population={"bmi_percentile": 99.99999, "male": {"height_mean_m": 1.75, "height_sd_m": 0.07, "bmi_median": 59.0, "bmi_gsd": 3.0}}),
        None,
        "truth.params.subject.mass_kg",
    ),
    "disturbance out of range": (_with(plant_levels={"disturbance_scale": {"range": [0.0, 1e9]}}), None, "plant_levels.disturbance_scale"),
    "negative duration": (_with(duration_s=-1.0), None, "duration_s"),
}


@pytest.mark.parametrize("case", sorted(BAD_SPECS))
def test_bad_spec_raises_sweep_spec_error_naming_the_key(case, tmp_path):
    spec, in_message, in_field = BAD_SPECS[case]
    out = tmp_path / "out"
    with pytest.raises(mstfl.SweepSpecError) as ei:
        mstfl.sweep(spec, out)
    e = ei.value
    assert isinstance(e, mstfl.ConfigError) and isinstance(e, ValueError) and isinstance(e, mstfl.MstflError)
    if in_message is not None:
        assert in_message in str(e), str(e)
    if in_field is not None:
        assert in_field in e.field, (e.field, str(e))
    # Nothing ran, nothing was written: the spec is checked before the directory is opened.
    assert not out.exists()


def test_bad_toml_and_bad_arguments():
    with pytest.raises(mstfl.SweepSpecError) as ei:
        load_spec('seed = 1\nsampling = "halton"\nprofile = \n')
    assert ei.value.field.startswith("line 3"), ei.value.field
    with pytest.raises(mstfl.SweepSpecError):
        load_spec({"seed": float("nan")})
    with pytest.raises(mstfl.ConfigError) as ei:
        mstfl.sweep(SMALL, "unused", threads=-1)
    assert ei.value.field == "threads"
    with pytest.raises(mstfl.ConfigError) as ei:
        mstfl.sweep(SMALL, "unused", batch_size=4)
    assert ei.value.field == "batch_size"
    with pytest.raises(mstfl.ConfigError) as ei:
        mstfl.sweep(SMALL, "unused", progress_interval_s=float("nan"))
    assert ei.value.field == "progress_interval_s"
    spec_json = load_spec(SMALL).canonical_json()
    with pytest.raises(mstfl.SweepSpecError, match="24|range"):
        mstfl.sweep._run_batch(spec_json, [24])
    with pytest.raises(mstfl.ConfigError) as ei:
        mstfl.sweep._run_batch(spec_json, [0, -1])
    assert ei.value.field == "runs[1]"
    with pytest.raises(mstfl.SweepSpecError):
        mstfl.sweep._run_batch("{not json", [0])


# --- the local sweep -----------------------------------------------------------------


def test_local_sweep_progress_and_rows(tmp_path, small_reference):
    out = tmp_path / "out"
    calls = []
    final = mstfl.sweep(SMALL, out, threads=1, progress=lambda p: calls.append((time.monotonic(), p)), progress_interval_s=0.05)
    assert (final.done, final.total, final.resumed) == (24, 24, 0)
    assert final.runs_per_s > 0 and final.eta_s == 0.0 and final.elapsed_s > 0
    assert final.unstable + final.errors <= 24
    assert calls and calls[-1][1] == final
    assert len(calls) >= 2, "one run takes longer than the interval: several reports expected"
    done = [p.done for _, p in calls]
    assert done == sorted(done) and all(p.total == 24 for _, p in calls)
    # At most every progress_interval_s (the final report may come sooner after the last).
    gaps = [b[0] - a[0] for a, b in zip(calls[:-2], calls[1:-1])]
    assert all(g >= 0.05 - 1e-3 for g in gaps), gaps
    st = status(out)
    assert st["status"] == "complete" and st["runs_done"] == 24
    assert json.loads((out / "sweep.json").read_text())["fingerprint"] == load_spec(SMALL).fingerprint
    assert len(list((out / "parts").glob("part-*.parquet"))) >= 24 // 5
    table = mstfl.read_sweep_table(out)
    # One thread or two: the same rows.
    assert_identical(table, small_reference)
    df = mstfl.read_sweep(out)
    assert list(df["run"]) == list(range(24))
    assert set(df["controller"]) == {"MSTFLTDC paper", "TDC"}
    # Running it again finds nothing to do.
    again = mstfl.sweep(SMALL, out)
    assert (again.done, again.resumed) == (24, 24)


def test_local_sweep_interrupted_by_progress_then_resumed(tmp_path, small_reference):
    out = tmp_path / "out"

    def stop(p):
        if p.done >= 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        mstfl.sweep(SMALL, out, threads=2, progress=stop, progress_interval_s=0.0)
    st = status(out)
    assert st["status"] == "interrupted", st
    assert 3 <= st["runs_done"] < 24, st
    partial = mstfl.read_sweep_table(out)
    assert partial.num_rows == st["runs_done"]
    final = mstfl.sweep(SMALL, out, threads=2)
    assert (final.done, final.resumed) == (24, st["runs_done"])
    assert status(out)["status"] == "complete"
    assert_identical(mstfl.read_sweep_table(out), small_reference)


@pytest.fixture
def sigint_raises():
    """Python's own SIGINT handler, whatever the job inherited (see test_interrupt.py)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_local_sweep_interrupted_by_sigint_then_resumed(tmp_path, small_reference, sigint_raises):
    out = tmp_path / "out"
    first = threading.Event()

    def on_progress(p):
        if p.done >= 2 and not first.is_set():
            first.set()
            threading.Timer(0.05, lambda: os.kill(os.getpid(), signal.SIGINT)).start()

    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        mstfl.sweep(SMALL, out, threads=1, progress=on_progress, progress_interval_s=0.0)
    assert time.perf_counter() - t0 < 20
    st = status(out)
    assert st["status"] == "interrupted" and 2 <= st["runs_done"] < 24, st
    mstfl.sweep(SMALL, out, threads=2)
    assert_identical(mstfl.read_sweep_table(out), small_reference)


# --- the results directory -----------------------------------------------------------


def test_directory_of_another_spec_or_not_a_sweep_is_refused(tmp_path):
    out = tmp_path / "out"
    tiny = spec_dict(samples=2, duration_s=0.05)
    mstfl.sweep(tiny, out)
    with pytest.raises(mstfl.SweepDirError) as ei:
        mstfl.sweep(dict(tiny, seed=99), out)
    e = ei.value
    assert isinstance(e, OSError) and isinstance(e, mstfl.MstflError)
    assert e.filename == str(out) and "different sweep" in str(e) and str(out) in str(e)
    with pytest.raises(mstfl.SweepDirError):
        mstfl.sweep(dict(tiny, seed=99), out, executor=cf.ThreadPoolExecutor(1))
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "notes.txt").write_text("mine")
    with pytest.raises(mstfl.SweepDirError, match="not empty"):
        mstfl.sweep(tiny, busy)
    assert (busy / "notes.txt").read_text() == "mine"
    with pytest.raises(mstfl.SweepDirError):
        mstfl.read_sweep(busy)


def test_sweep_dir_checks_parts(tmp_path):
    spec = load_spec(spec_dict(samples=3, duration_s=0.05))
    d = mstfl.SweepDir.open(tmp_path / "out", spec, spec.plan().runs)
    assert (d.total(), d.done(), d.resumed(), d.pending()) == (6, 0, 0, list(range(6)))
    part = mstfl.sweep._run_batch(spec.canonical_json(), [4, 1])
    assert isinstance(part, bytes)
    d.write_part(part)
    assert d.pending() == [0, 2, 3, 5] and d.done() == 2
    with pytest.raises(mstfl.SweepDirError, match="already done"):
        d.write_part(part)
    with pytest.raises(mstfl.SweepDirError) as ei:
        d.write_part(b"not parquet")
    assert ei.value.filename.endswith(".parquet")
    other = load_spec(spec_dict(samples=3, duration_s=0.06))
    with pytest.raises(mstfl.SweepDirError, match="different specification"):
        d.write_part(mstfl.sweep._run_batch(other.canonical_json(), [0]))
    d.write_status("interrupted", "by the test")
    assert status(tmp_path / "out")["message"] == "by the test"
    with pytest.raises(mstfl.ConfigError) as ei:
        d.write_status("paused")
    assert ei.value.field == "status"
    # Reopened, the part written is found again.
    again = mstfl.SweepDir.open(tmp_path / "out", spec, 6)
    assert (again.resumed(), again.pending()) == (2, [0, 2, 3, 5])


def test_batch_size_default():
    assert default_batch_size(200, 2, 64) == 25
    assert default_batch_size(10_000, 2, 64) == 64
    assert default_batch_size(3, 8, 64) == 1
    assert default_batch_size(0, 2, 64) == 1
    assert executor_workers(cf.ThreadPoolExecutor(3)) == 3


# --- executors -----------------------------------------------------------------------


def test_thread_pool_equals_local(tmp_path, small_reference):
    out = tmp_path / "out"
    calls = []
    with cf.ThreadPoolExecutor(2) as ex:
        final = mstfl.sweep(SMALL, out, executor=ex, batch_size=5, progress=calls.append, progress_interval_s=0.0)
    assert (final.done, final.total) == (24, 24)
    assert calls and calls[-1].done == 24
    assert status(out)["status"] == "complete"
    assert len(list((out / "parts").glob("part-*.parquet"))) == 5  # ceil(24 / 5) batches, one part each
    assert_identical(mstfl.read_sweep_table(out), small_reference)


def test_process_pool_interrupted_then_resumed_equals_local(tmp_path, small_reference):
    out = tmp_path / "out"

    def stop(p):
        if p.done >= 1:
            raise KeyboardInterrupt

    # spawn: a fork of this multi-threaded process (rayon, Dask, Ray) is not safe.
    with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as ex:
        with pytest.raises(KeyboardInterrupt):
            mstfl.sweep(SMALL, out, executor=ex, batch_size=2, progress=stop, progress_interval_s=0.0)
        st = status(out)
        assert st["status"] == "interrupted" and 2 <= st["runs_done"] < 24, st
        final = mstfl.sweep(SMALL, out, executor=ex)
    assert final.resumed == st["runs_done"] and final.done == 24
    assert status(out)["status"] == "complete"
    assert_identical(mstfl.read_sweep_table(out), small_reference)


def test_worker_error_marks_the_sweep_failed(tmp_path):
    class Broken(cf.ThreadPoolExecutor):
        def submit(self, fn, /, *args, **kwargs):
            return super().submit(fn, "{not a spec", *args[1:])

    out = tmp_path / "out"
    with Broken(1) as ex, pytest.raises(mstfl.SweepSpecError):
        mstfl.sweep(SMALL, out, executor=ex)
    st = status(out)
    assert st["status"] == "failed" and "SweepSpecError" in st["message"], st


def test_dask_local_cluster_equals_local(tmp_path, big_reference):
    distributed = pytest.importorskip("distributed")
    out = tmp_path / "dask"
    t0 = time.perf_counter()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        t1 = time.perf_counter()
        ex = client.get_executor()
        assert executor_workers(ex) == 2
        final = mstfl.sweep(BIG, out, executor=ex)
        t2 = time.perf_counter()
    print(f"\ndask: cluster up in {t1 - t0:.1f} s, {final.total} runs in {t2 - t1:.2f} s")
    assert (final.done, final.total) == (200, 200)
    assert_identical(mstfl.read_sweep_table(out), big_reference)


def test_ray_local_equals_local(tmp_path, big_reference):
    ray = pytest.importorskip("ray")
    out = tmp_path / "ray"
    t0 = time.perf_counter()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        t1 = time.perf_counter()
        ex = mstfl.RayExecutor()
        assert ex.workers == 2
        final = mstfl.sweep(BIG, out, executor=ex)
        t2 = time.perf_counter()
    finally:
        ray.shutdown()
    print(f"\nray: up in {t1 - t0:.1f} s, {final.total} runs in {t2 - t1:.2f} s")
    assert (final.done, final.total) == (200, 200)
    assert_identical(mstfl.read_sweep_table(out), big_reference)
