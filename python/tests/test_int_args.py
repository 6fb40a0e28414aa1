"""Integer arguments out of range (issue 13's pre-existing defect: ``substeps=-1`` raised
pyo3's ``OverflowError``, naming nothing). Every count, index and seed is converted in one
place (the extension's ``ints.rs``): a negative or too large int raises a ``ValueError``
subclass naming the argument — ``ConfigError`` (``.field``), ``ArrayError`` for a joint count
``n``, ``GainError`` (``.parameter``) for a controller setting — never ``OverflowError``; a
non-int raises ``TypeError`` naming it; numpy integers are ints."""

import numpy as np
import pytest

import mstfl

BIG = 2**70  # beyond every Rust integer type the bindings use


@pytest.fixture(scope="module")
def result():
    return mstfl.simulate(mstfl.RunConfig().replace(duration_s=0.02))


def tri():
    return mstfl.TriangleTask(lap_s=2.0)


CONFIG_ERRORS = [
    ("substeps", lambda v: mstfl.RunConfig().replace(substeps=v)),
    ("substeps", lambda v: setattr(mstfl.RunConfig(), "substeps", v)),
    ("seed", lambda v: mstfl.RunConfig(seed=v)),
    ("seed", lambda v: mstfl.RunConfig.srex(seed=v)),
    ("seed", lambda v: mstfl.RunConfig.for_profile("ideal", seed=v)),
    ("seed", lambda v: mstfl.RunConfig().replace(seed=v)),
    ("tde_delay_samples", lambda v: mstfl.RunConfig().replace(tde_delay_samples=v)),
    ("counts_per_rev", lambda v: mstfl.SensorConfig(counts_per_rev=v)),
    ("actuation_delay_samples", lambda v: mstfl.Timing(actuation_delay_samples=v)),
    ("joint", lambda v: mstfl.Spasticity(joint=v)),
    ("laps", lambda v: mstfl.TriangleTask(laps=v)),
    ("speed", lambda v: mstfl.TriangleTask(speed=v)),
    ("threads", lambda v: mstfl.simulate_many([], threads=v)),
    ("seed", lambda v: mstfl.reproduce(seed=v, sweep=[])),
    ("threads", lambda v: mstfl.reproduce(threads=v, sweep=[])),
    ("samples", lambda v: mstfl.recommended_m_bar(mstfl.srex(), samples=v)),
    ("seed", lambda v: mstfl.recommended_m_bar(mstfl.srex(), seed=v)),
    ("iterations", lambda v: mstfl.Pid(mstfl.PidGains(60.0, 40.0, 6.0), mstfl.RneaNominal(mstfl.srex()))._bench_step_ns(*([np.zeros(7)] * 5), 1e-3, v)),
]


@pytest.mark.parametrize("value", [-1, -5, BIG])
@pytest.mark.parametrize("field, call", CONFIG_ERRORS, ids=[f"{f}-{i}" for i, (f, _) in enumerate(CONFIG_ERRORS)])
def test_out_of_range_int_is_a_config_error_naming_the_argument(field, call, value):
    with pytest.raises(mstfl.ConfigError) as ei:
        call(value)
    e = ei.value
    assert type(e) is mstfl.ConfigError and isinstance(e, ValueError) and not isinstance(e, OverflowError)
    assert e.field == field and str(e).startswith(f"{field}: ") and f"got {value}" in str(e)


@pytest.mark.parametrize("value", [-1, -5, BIG])
def test_decimate_out_of_range_names_it(result, tmp_path, value):
    with pytest.raises(mstfl.ConfigError) as ei:
        result.save_mcap(tmp_path / "x.mcap", decimate=value)
    assert ei.value.field == "decimate" and str(value) in str(ei.value)


JOINT_COUNTS = [
    lambda n: mstfl.MstflGains.paper(n=n),
    lambda n: mstfl.MstflGains.uniform(3.2, 10.0, 2.0, 0.5, 0.5, 15.0, n=n),
    lambda n: mstfl.MstflGains(3.2, 10.0, 2.0, 0.5, 0.5, 15.0, n=n),
    lambda n: mstfl.StsmcGains.paper(n=n),
    lambda n: mstfl.StsmcGains(3.2, 10.0, 2.0, n=n),
    lambda n: mstfl.PdGains(n=n),
    lambda n: mstfl.PdGains.critically_damped(10.0, n=n),
    lambda n: mstfl.PidGains(60.0, 40.0, 6.0, n=n),
    lambda n: mstfl.Limits(n=n),
    lambda n: mstfl.Limits.with_tau_max(10.0, n=n),
    lambda n: mstfl.ConstantInertia(0.5, n=n),
    lambda n: mstfl.TdeCondition(0.5, n=n),
]


@pytest.mark.parametrize("n", [-1, 0, mstfl.MAX_N + 1, BIG])
@pytest.mark.parametrize("call", JOINT_COUNTS)
def test_joint_count_out_of_range_is_an_array_error(call, n):
    with pytest.raises(mstfl.ArrayError, match=rf"^n: {n} joints; the Python bindings are compiled for 1 to {mstfl.MAX_N} joints"):
        call(n)


@pytest.mark.parametrize("value", [-1, BIG])
def test_controller_setting_out_of_range_is_a_gain_error(value):
    with pytest.raises(mstfl.GainError) as ei:
        mstfl.Config(actuation_delay_samples=value)
    assert ei.value.parameter == "actuation_delay_samples"


def test_non_int_is_a_type_error_naming_the_argument():
    with pytest.raises(TypeError, match="^substeps: expected an int, got float"):
        mstfl.RunConfig().replace(substeps=1.5)
    with pytest.raises(TypeError, match="^seed: expected an int, got str"):
        mstfl.RunConfig(seed="1")
    with pytest.raises(TypeError, match="^n: expected an int, got float"):
        mstfl.MstflGains.paper(n=7.0)
    with pytest.raises(TypeError, match="^laps: expected an int"):
        mstfl.TriangleTask(laps=np.float64(2.0))


def test_in_range_ints_including_numpy_and_the_type_limits_are_accepted():
    c = mstfl.RunConfig(seed=np.uint64(2**64 - 1)).replace(substeps=np.int64(8), tde_delay_samples=np.int32(1))
    assert (c.seed, c.substeps, c.tde_delay_samples) == (2**64 - 1, 8, 1)
    assert mstfl.SensorConfig(counts_per_rev=np.int16(4096)).counts_per_rev == 4096
    assert mstfl.MstflGains.paper(n=np.int8(4)).n == 4 and mstfl.Limits(n=mstfl.MAX_N).n == mstfl.MAX_N
    assert mstfl.TriangleTask(lap_s=2.0, laps=np.int64(2)).duration == 4.0
    assert mstfl.Config(actuation_delay_samples=np.int64(2)).actuation_delay_samples == 2
    # The range beyond the type is checked by the simulator with its own message.
    with pytest.raises(mstfl.ConfigError) as ei:
        mstfl.RunConfig().replace(substeps=0).validate()
    assert ei.value.field == "substeps"
