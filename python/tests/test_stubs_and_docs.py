"""The hand-written stubs against the runtime (mypy.stubtest), the public names, and every
docstring example of the package (doctest)."""

import doctest
import inspect
import os
import subprocess
import sys
from pathlib import Path

import pytest

import mstfl
import mstfl._mstfl as ext


def test_stubtest(tmp_path):
    pytest.importorskip("mypy")
    # Run from a neutral directory so that the installed package (not python/mstfl) is checked.
    env = dict(os.environ, MYPYPATH="")
    proc = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "mstfl._mstfl"],
        capture_output=True,
        text=True,
        cwd=str(tmp_path),
        env=env,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_stubs_type_check_a_user_script(tmp_path):
    pytest.importorskip("mypy")
    script = tmp_path / "user.py"
    script.write_text(
        "import numpy as np\n"
        "import mstfl\n"
        "ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(mstfl.model_free_m_bar(mstfl.srex())))\n"
        "tau: np.ndarray = ctl.step([0.0] * 7, np.zeros(7), np.zeros(7), np.zeros(7), np.zeros(7))\n"
        "r = mstfl.simulate(mstfl.RunConfig().replace(duration_s=0.1))\n"
        "x: float = r.metrics.rms_error_rad\n"
        "t = mstfl.check_gains().near.time_bound\n"
        "y: float = t if t is not None else 0.0\n"
        "bad: str = r.metrics.chattering\n"
    )
    proc = subprocess.run([sys.executable, "-m", "mypy", "--no-incremental", str(script)], capture_output=True, text=True, cwd=str(tmp_path))
    out = proc.stdout
    assert "user.py:9: error: Incompatible types in assignment" in out, out
    assert out.count("error:") == 1, out


def test_all_names_exist_and_are_documented():
    for name in mstfl.__all__:
        obj = getattr(mstfl, name)
        if inspect.isclass(obj) or callable(obj):
            assert (obj.__doc__ or "").strip(), f"{name} has no docstring"


def _doctest_objects():
    yield "mstfl", mstfl
    for name in mstfl.__all__:
        obj = getattr(mstfl, name)
        yield name, obj
        if inspect.isclass(obj):
            for attr, member in vars(obj).items():
                if not attr.startswith("_"):
                    yield f"{name}.{attr}", member


def test_docstring_examples():
    parser = doctest.DocTestParser()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    ran = 0
    for name, obj in _doctest_objects():
        doc = getattr(obj, "__doc__", None)
        if not isinstance(doc, str) or ">>>" not in doc:
            continue
        test = parser.get_doctest(doc, dict(vars(mstfl)), name, None, 0)
        runner.run(test)
        ran += len(test.examples)
    failed, attempted = runner.summarize(verbose=False)
    assert ran >= 10 and attempted == ran
    assert failed == 0


def test_extension_is_abi3():
    assert Path(ext.__file__).name.endswith(".abi3.so") or sys.platform != "linux"


def test_version_has_one_source():
    """The package version is the Cargo workspace version: the extension's, the package's and
    the installed distribution's metadata (maturin, `dynamic = ["version"]`) agree."""
    import importlib.metadata
    import re

    cargo = (Path(__file__).resolve().parents[2] / "Cargo.toml").read_text()
    m = re.search(r'\[workspace\.package\][^\[]*?\nversion = "([^"]+)"', cargo)
    assert m, "no [workspace.package] version in Cargo.toml"
    assert mstfl.__version__ == ext.__version__ == importlib.metadata.version("mstfl") == m.group(1)
