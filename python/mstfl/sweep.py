"""Population sweeps: many seeded simulation runs from one specification, results as Parquet.

``mstfl.sweep`` is this module and is callable: ``mstfl.sweep(spec, out, ...)`` is
:func:`sweep` (type checkers: ``from mstfl.sweep import sweep``). The rest of the module:
:func:`read_sweep` / :func:`read_sweep_table` (the results), :func:`load_spec`,
:class:`RayExecutor` (a ``concurrent.futures.Executor`` over Ray tasks),
:func:`default_batch_size` and :func:`_run_batch` (what a worker runs).

The specification (srex-sweep; every key with its default in ``crates/srex-sweep/src/spec.rs``)
is a ``dict``, TOML text, or a path to a ``.toml`` file::

    spec = {
        "name": "delays", "seed": 1, "sampling": "halton", "samples": 100,
        "profile": "ideal", "plant": "analytic", "duration_s": 2.0,
        "plant_levels": {"delay_samples": {"values": [0, 1, 2]}},
        "controllers": [{"name": "MSTFLTDC", "preset": "paper", "law": "MSTFLTDC"},
                        {"name": "TDC", "preset": "paper", "law": "TDC"}],
    }
    mstfl.sweep(spec, "out/delays")                 # local cores (rayon), GIL released
    df = mstfl.read_sweep("out/delays")             # pandas, one row per run, sorted by run

Results directory ``out``: ``sweep.json`` (the specification with every default and its
fingerprint), ``status.json`` (running / complete / interrupted / failed, counts, times),
``parts/part-NNNNNN.parquet`` (rows, written atomically as batches finish). Running the same
specification into the same ``out`` again resumes: runs already in a part are never computed
again; another specification is refused (:class:`mstfl.SweepDirError`). Rows depend only on
the specification and the run number, so the local sweep, a process pool, Dask and Ray give
identical rows (bit for bit).

On a cluster
------------
Any ``concurrent.futures.Executor`` runs the sweep: the driver (this process) opens ``out``,
sends **batches** of pending runs as ``executor.submit(mstfl.sweep._run_batch, spec_json,
runs)``, and writes each returned part (bytes) itself, so only the driver needs ``out``
(workers need no shared file system). Each worker needs the same ``mstfl`` wheel installed
(the one the driver uses: the rows are computed there) and nothing else; pyarrow (and pandas
or polars) only on the driver, for :func:`read_sweep`.

- Dask::

      from distributed import Client
      client = Client("tcp://SCHEDULER:8786")          # or Client(LocalCluster(...))
      mstfl.sweep(spec, "out", executor=client.get_executor())

- Ray::

      import ray
      ray.init(address="ray://HEAD:10001")             # or ray.init(num_cpus=2) locally
      mstfl.sweep(spec, "out", executor=mstfl.sweep.RayExecutor())

- one machine, processes: ``concurrent.futures.ProcessPoolExecutor(4)``.

Ctrl-C (``KeyboardInterrupt``) during a sweep: the local sweep stops its runs, writes the
rows finished so far and ``status.json`` "interrupted", and re-raises; with an executor the
driver cancels the batches not yet started, writes the parts already returned and status
"interrupted", and re-raises (batches already running on workers finish there and are
dropped). Run the same call again to resume.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import math
import os
import sys
import time
import types
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Union

from . import _mstfl
from ._errors import ConfigError, SweepDirError, SweepSpecError
from ._mstfl import SweepDir, SweepPlan, SweepProgress, SweepSpec

__all__ = [
    "sweep",
    "read_sweep",
    "read_sweep_table",
    "load_spec",
    "default_batch_size",
    "executor_workers",
    "RayExecutor",
    "SweepSpec",
    "SweepPlan",
    "SweepProgress",
    "SweepDir",
]

SpecLike = Union[SweepSpec, Mapping, str, "os.PathLike[str]"]
ProgressCallback = Callable[[SweepProgress], Any]

#: Batches per worker the default batch size aims at (:func:`default_batch_size`).
BATCHES_PER_WORKER = 4


def load_spec(spec: SpecLike) -> SweepSpec:
    """The :class:`SweepSpec` of ``spec``: a ``SweepSpec`` (returned as is), a ``dict`` (the
    TOML's structure, as JSON), a :class:`pathlib.Path` or a one-line ``str`` ending in
    ``.toml`` (the file is read), or any other ``str`` (TOML text). Raises
    :class:`mstfl.SweepSpecError` naming the key; :class:`OSError` for a file that cannot be
    read; :class:`TypeError` for anything else."""
    if isinstance(spec, SweepSpec):
        return spec
    if isinstance(spec, Mapping):
        try:
            text = json.dumps(spec, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise SweepSpecError(f"sweep specification: not representable as JSON: {e}", "") from None
        return SweepSpec.from_json(text)
    if isinstance(spec, os.PathLike) or (isinstance(spec, str) and "\n" not in spec and spec.strip().endswith(".toml")):
        path = Path(os.fspath(spec))
        return SweepSpec.from_toml(path.read_text(encoding="utf-8"))
    if isinstance(spec, str):
        return SweepSpec.from_toml(spec)
    raise TypeError(f"spec: expected a dict, TOML text, a path to a .toml file or a SweepSpec, got {type(spec).__name__}")


def _run_batch(spec_json: str, runs: Sequence[int]) -> bytes:
    """What a worker runs: ``runs`` of the specification ``spec_json`` (its
    ``canonical_json()``) as one Parquet part (bytes), GIL released. Module-level, so that
    executors pickle it by reference (``mstfl.sweep._run_batch``): a worker needs only the
    ``mstfl`` wheel."""
    return _mstfl.sweep_batch(spec_json, runs)


def executor_workers(executor: cf.Executor) -> int:
    """How many tasks ``executor`` runs at once, as well as it can be told: a
    :class:`RayExecutor`'s CPUs, a Dask ``client.get_executor()``'s worker threads, a thread
    or process pool's ``max_workers``; otherwise ``os.cpu_count()``."""
    n = getattr(executor, "workers", None)
    if isinstance(n, int) and n > 0:
        return n
    client = getattr(executor, "_client", None)
    if client is not None and hasattr(client, "nthreads"):
        try:
            total = sum(client.nthreads().values())
            if total > 0:
                return int(total)
        except Exception:  # a client that cannot answer: fall through
            pass
    n = getattr(executor, "_max_workers", None)
    if isinstance(n, int) and n > 0:
        return n
    return os.cpu_count() or 1


def default_batch_size(pending: int, workers: int, rows_per_part: int = 64) -> int:
    """The default number of runs per task: about :data:`BATCHES_PER_WORKER` (4) batches per
    worker, so that every worker gets several and a slow batch at the end leaves the others
    little idle time, and at most ``rows_per_part`` (``output.rows_per_part``, 64 by default)
    runs, so that a part holds no more rows than a local sweep's and an interrupt loses little:
    ``max(1, min(rows_per_part, ceil(pending / (4 * workers))))``."""
    return max(1, min(max(1, rows_per_part), math.ceil(pending / (BATCHES_PER_WORKER * max(1, workers)))))


def _check_interval(name: str, v: float) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
        raise ConfigError(f"{name}: must be a finite number >= 0 (got {v!r})", name)
    return float(v)


def sweep(
    spec: SpecLike,
    out: Union[str, "os.PathLike[str]"],
    *,
    executor: Optional[cf.Executor] = None,
    batch_size: Optional[int] = None,
    threads: int = 0,
    progress: Optional[ProgressCallback] = None,
    progress_interval_s: float = 1.0,
) -> SweepProgress:
    """Runs every pending run of ``spec`` into the results directory ``out`` (created, or
    resumed when it holds this specification's sweep) and returns the final
    :class:`SweepProgress` (``done == total``). See the module docs for the layout and for
    clusters.

    Args:
        spec: a ``dict`` (the TOML's structure), TOML text, a path to a ``.toml`` file, or a
            :class:`SweepSpec`. Every run is validated before any starts.
        out: the results directory.
        executor: ``None`` runs on the local cores (srex-sweep's rayon pool, GIL released);
            any ``concurrent.futures.Executor`` (``ProcessPoolExecutor``, Dask's
            ``client.get_executor()``, :class:`RayExecutor`) runs batches of runs as tasks.
        batch_size: runs per task (executor only); default :func:`default_batch_size` of the
            pending runs and :func:`executor_workers`.
        threads: worker threads of the local sweep; 0 = every core (local only).
        progress: called on this thread with a :class:`SweepProgress` (``done``, ``total``,
            ``resumed``, ``unstable``, ``errors``, ``elapsed_s``, ``runs_per_s``, ``eta_s``) at
            most every ``progress_interval_s`` while runs finish, and once at the end. If it
            raises, the sweep stops as on Ctrl-C and the exception propagates.
        progress_interval_s: least time between two ``progress`` calls, s.

    Raises:
        SweepSpecError: the specification (naming the key); ConfigError: a bad argument;
        SweepDirError: ``out`` holds another sweep or cannot be written (an ``OSError``);
        KeyboardInterrupt: after writing what finished and status "interrupted"; whatever a
        worker raised (status "failed").
    """
    s = load_spec(spec)
    interval = _check_interval("progress_interval_s", progress_interval_s)
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 0:
        raise ConfigError(f"threads: expected an int >= 0, got {threads!r}", "threads")
    if batch_size is not None and (isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1):
        raise ConfigError(f"batch_size: expected an int >= 1 or None, got {batch_size!r}", "batch_size")
    if executor is None:
        if batch_size is not None:
            raise ConfigError("batch_size: only with an executor (the local sweep takes runs one at a time)", "batch_size")
        return _mstfl.sweep_local(s, out, threads=threads, progress=progress, progress_interval_s=interval)
    if threads != 0:
        raise ConfigError("threads: only for the local sweep (executor=None); an executor has its own workers", "threads")
    plan = s.plan()
    d = SweepDir.open(out, s, plan.runs)
    return _drive(executor, s, d, batch_size, progress, interval)


class _WorkerFailed(Exception):
    """Wraps an error of a batch or of writing its part (status "failed", not "interrupted")."""


def _drive(executor: cf.Executor, spec: SweepSpec, d: SweepDir, batch_size: Optional[int], progress: Optional[ProgressCallback], interval: float) -> SweepProgress:
    t0 = time.monotonic()
    resumed = d.resumed()
    total = d.total()

    def snapshot() -> SweepProgress:
        unstable, errors = d.failures()
        return SweepProgress(d.done(), total, resumed, unstable, errors, time.monotonic() - t0)

    pending = d.pending()
    d.write_status("running")
    workers = executor_workers(executor)
    size = batch_size or default_batch_size(len(pending), workers, spec.rows_per_part)
    batches = [pending[i : i + size] for i in range(0, len(pending), size)]
    spec_json = spec.canonical_json()
    window = max(2, 2 * workers)  # batches in flight: every worker busy, one queued behind it
    queue = iter(batches)
    inflight: Dict[cf.Future, List[int]] = {}
    last_report = -math.inf
    reported_done = -1

    def submit_more() -> None:
        while len(inflight) < window:
            b = next(queue, None)
            if b is None:
                return
            inflight[executor.submit(_run_batch, spec_json, b)] = b

    def collect(fut: cf.Future) -> None:
        try:
            part = fut.result()
            d.write_part(part)
        except BaseException as e:
            if isinstance(e, (KeyboardInterrupt, SystemExit)):
                raise
            raise _WorkerFailed(e) from e

    try:
        submit_more()
        while inflight:
            finished, _ = cf.wait(list(inflight), timeout=0.1, return_when=cf.FIRST_COMPLETED)
            for f in finished:
                inflight.pop(f)
                collect(f)
            if finished:
                d.write_status("running")
                submit_more()
            now = time.monotonic()
            if progress is not None and now - last_report >= interval and d.done() != reported_done:
                p = snapshot()
                last_report, reported_done = now, p.done
                progress(p)
    except _WorkerFailed as wf:
        _abandon(inflight)
        cause = wf.__cause__ if wf.__cause__ is not None else wf
        d.write_status("failed", f"{type(cause).__name__}: {cause}")
        raise cause from None
    except BaseException as e:
        _abandon(inflight)
        # Parts that came back before the interrupt are kept.
        for f in list(inflight):
            if f.done() and not f.cancelled() and f.exception() is None:
                try:
                    d.write_part(f.result())
                except Exception:  # the interrupt is what the caller gets
                    pass
        d.write_status("interrupted", f"{type(e).__name__}: stopped before every run was done; run the same sweep again to resume")
        raise
    d.write_status("complete")
    final = snapshot()
    if progress is not None:
        progress(final)
    return final


def _abandon(inflight: Dict[cf.Future, List[int]]) -> None:
    for f in inflight:
        f.cancel()


def read_sweep_table(out: Union[str, "os.PathLike[str]"]) -> Any:
    """The rows of the results directory ``out`` as a ``pyarrow.Table`` sorted by ``run``
    (every part; a sweep still running or interrupted gives the rows done so far). Needs
    pyarrow. Raises :class:`mstfl.SweepDirError` when ``out`` holds no sweep."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    root = Path(os.fspath(out))
    if not (root / "sweep.json").is_file():
        raise SweepDirError(f"{root}: holds no sweep (no sweep.json)", str(root))
    files = sorted((root / "parts").glob("part-*.parquet"))
    if not files:
        return pa.table({})
    table = pa.concat_tables([pq.read_table(f) for f in files])
    return table.sort_by("run")


def read_sweep(out: Union[str, "os.PathLike[str]"]) -> Any:
    """The rows of the results directory ``out`` as a ``pandas.DataFrame``, one row per run,
    sorted by ``run`` (index 0..n-1); needs pyarrow and pandas. The columns: identity (``run``,
    ``sample``, ``controller``, ``seed``), every sampled input, the verdicts (``stable``,
    ``within_3deg``, ``error``, ...) and the metrics (srex-sweep ``row`` module docs).

    Polars instead: ``polars.read_parquet(f"{out}/parts/*.parquet").sort("run")``; pyarrow:
    :func:`read_sweep_table`."""
    return read_sweep_table(out).to_pandas()


# --- Ray -------------------------------------------------------------------------------


def _ray_call(fn: Callable[..., Any], args: tuple, kwargs: dict) -> Any:
    return fn(*args, **kwargs)


class _RayFuture(cf.Future):
    """A ``concurrent.futures.Future`` of a Ray task; ``cancel()`` also cancels the task."""

    def __init__(self, ref: Any, ray: Any) -> None:
        super().__init__()
        self._ref = ref
        self._ray = ray

    def cancel(self) -> bool:
        if not super().cancel():
            return False
        try:
            self._ray.cancel(self._ref)
        except Exception:  # already finished, or the cluster is gone: nothing to stop
            pass
        return True


class RayExecutor(cf.Executor):
    """A ``concurrent.futures.Executor`` whose tasks are Ray tasks (``ray.remote``, one CPU
    each by default; the results come back through ``ObjectRef.future()``). Connect first
    (``ray.init(address="ray://HEAD:10001")`` for a cluster, ``ray.init(num_cpus=2)`` locally);
    without a connection, Ray starts a local instance on first use.

    Args:
        num_cpus: CPUs each task reserves (1).
        workers: how many tasks run at once, for the default batch size; default the
            cluster's CPUs / ``num_cpus`` (``ray.cluster_resources()``).
    """

    def __init__(self, *, num_cpus: float = 1, workers: Optional[int] = None) -> None:
        import ray

        self._ray = ray
        if not ray.is_initialized():
            ray.init()
        self._remote = ray.remote(num_cpus=num_cpus)(_ray_call)
        if workers is None:
            cpus = ray.cluster_resources().get("CPU", 1)
            workers = max(1, int(cpus // num_cpus))
        self.workers = int(workers)
        self._futures: "set[_RayFuture]" = set()
        self._shutdown = False

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future:
        if self._shutdown:
            raise RuntimeError("cannot submit after shutdown")
        ref = self._remote.remote(fn, args, kwargs)
        fut = _RayFuture(ref, self._ray)
        self._futures.add(fut)

        def settle(src: cf.Future) -> None:
            self._futures.discard(fut)
            if not fut.set_running_or_notify_cancel():
                return
            exc = src.exception()
            if exc is not None:
                fut.set_exception(exc)
            else:
                fut.set_result(src.result())

        ref.future().add_done_callback(settle)
        return fut

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self._shutdown = True
        if cancel_futures:
            for f in list(self._futures):
                f.cancel()
        if wait:
            cf.wait(list(self._futures))


class _SweepModule(types.ModuleType):
    """``mstfl.sweep`` is this module and calls :func:`sweep`."""

    def __call__(self, *args: Any, **kwargs: Any) -> SweepProgress:
        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _SweepModule
