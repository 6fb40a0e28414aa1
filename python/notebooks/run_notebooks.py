"""Executes every notebook of this directory with nbclient (non-interactive matplotlib,
figures written to files) and prints the run time of each. Exit status 1 if any fails.

    python python/notebooks/run_notebooks.py [--out DIR] [--timeout S] [NOTEBOOK ...]

Environment passed to the notebooks: ``MPLBACKEND=Agg``; ``MSTFL_FIGURES`` = ``DIR`` (where
each notebook saves its figures; default ``target/py-notebooks``); ``MSTFL_REPO`` (the
repository root, for files such as ``examples/sweeps/*.toml``); ``MSTFL_QUICK`` (kept as
given: ``1`` makes the notebooks use shorter runs and coarser grids, as CI does). The
executed copies (with outputs) are written to ``DIR`` too; the committed notebooks stay
without outputs.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path


def main() -> int:
    here = Path(__file__).resolve().parent
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(here.parent.parent / "target" / "py-notebooks"))
    ap.add_argument("--timeout", type=int, default=1800, help="per cell, s")
    ap.add_argument("notebooks", nargs="*")
    args = ap.parse_args()

    import nbformat
    from nbclient import NotebookClient

    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    os.environ["MPLBACKEND"] = "Agg"
    os.environ["MSTFL_FIGURES"] = str(out)
    # Notebooks that read repository files (the sweep specifications) find them here.
    os.environ.setdefault("MSTFL_REPO", str(here.parent.parent))
    # The kernel must import the installed wheel, not python/mstfl (no compiled extension).
    os.environ.pop("PYTHONPATH", None)
    paths = [Path(p) for p in args.notebooks] or sorted(here.glob("*.ipynb"))
    failed = []
    for path in paths:
        nb = nbformat.read(path, as_version=4)
        t0 = time.perf_counter()
        try:
            NotebookClient(nb, timeout=args.timeout, kernel_name="python3", resources={"metadata": {"path": str(out)}}).execute()
            status = "ok"
        except Exception as e:  # noqa: BLE001 - report and continue with the next notebook
            status = f"FAILED: {type(e).__name__}: {str(e).splitlines()[-1] if str(e) else ''}"
            failed.append(path.name)
        dt = time.perf_counter() - t0
        nbformat.write(nb, out / path.name)
        print(f"notebook {path.name}: {dt:.1f} s {status}", flush=True)
    if failed:
        print(f"failed notebooks: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
