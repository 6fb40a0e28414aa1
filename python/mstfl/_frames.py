"""pandas conversions (pandas is optional: imported on first use)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Sequence

if TYPE_CHECKING:  # pragma: no cover
    import pandas

    from ._mstfl import Row, RunResult

from ._mstfl import ARM_SIGNALS, JOINT_SIGNALS

_JOINT_SIGNALS = (*JOINT_SIGNALS, "error")
_XYZ_SIGNALS = ("x_d", "x", "cartesian_error")


def _pandas() -> Any:
    try:
        import pandas
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("to_pandas() needs pandas: pip install pandas") from e
    return pandas


def result_to_pandas(result: "RunResult") -> "pandas.DataFrame":
    """A DataFrame indexed by time ``t`` (s): columns ``q_0`` … ``q_6`` for every joint signal,
    ``x_d_x`` … for the tool positions, ``s_0`` … for the controller terms; ``q_h_0`` …,
    ``qd_h_0`` … for the subject's arm on cuffs when the run has one (as the CSV)."""
    pd = _pandas()
    cols: dict[str, Any] = {}
    for name in _JOINT_SIGNALS:
        a = getattr(result, name)
        for j in range(a.shape[1]):
            cols[f"{name}_{j}"] = a[:, j]
    for name in ARM_SIGNALS:
        a = getattr(result, name)
        if a is not None:
            for j in range(a.shape[1]):
                cols[f"{name}_{j}"] = a[:, j]
    for name in _XYZ_SIGNALS:
        a = getattr(result, name)
        for j, axis in enumerate("xyz"):
            cols[f"{name}_{axis}"] = a[:, j]
    for name, a in result.terms.items():
        for j in range(a.shape[1]):
            cols[f"{name}_{j}"] = a[:, j]
    return pd.DataFrame(cols, index=pd.Index(result.t, name="t"))


def rows_to_pandas(rows: Sequence["Row"]) -> "pandas.DataFrame":
    """One line per reproduction row."""
    pd = _pandas()
    return pd.DataFrame([r.as_dict() for r in rows])
