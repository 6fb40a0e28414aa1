"""One stateful object from several threads (issue 13: "calling one controller from 8 threads
raises RuntimeError: Already borrowed"). The documented behaviour: a call that overlaps
another thread's call on the same controller (or TdeCondition) raises exactly
``mstfl.ConcurrentUseError`` (a RuntimeError naming the class and the method) and leaves the
state alone; no PanicException, no deadlock; separate controllers run in parallel; a
RunConfig may be shared and never raises.

Under the GIL two calls overlap only while the first runs Python code; the tests make that
happen with array-likes whose ``__array__`` is Python (as a pandas Series' is)."""

import sys
import threading

import numpy as np
import pytest

import mstfl

Z = np.zeros(7)
HOME = mstfl.srex_home()
DT = mstfl.PAPER_SAMPLE_PERIOD_S
JOIN_TIMEOUT_S = 60.0  # a deadlock fails the test instead of hanging it


def m_bar():
    return mstfl.model_free_m_bar(mstfl.srex(), q=HOME)


CONTROLLERS = {
    "Mstfltdc": lambda: mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(m_bar())),
    "Stsmc": lambda: mstfl.Stsmc(mstfl.StsmcGains.paper(), mstfl.ConstantInertia(m_bar())),
    "Tdc": lambda: mstfl.Tdc(mstfl.PdGains(), mstfl.ConstantInertia(m_bar())),
    "Ctc": lambda: mstfl.Ctc(mstfl.PdGains(), mstfl.RneaNominal(mstfl.srex())),
    "Pid": lambda: mstfl.Pid(mstfl.PidGains(60.0, 40.0, 6.0), mstfl.RneaNominal(mstfl.srex())),
}


class Blocking:
    """An array-like whose conversion waits until released: while a call converts it, the
    object it was passed to is in use."""

    def __init__(self, values):
        self.values = np.asarray(values, dtype=float)
        self.entered = threading.Event()
        self.release = threading.Event()

    def __array__(self, dtype=None, copy=None):
        self.entered.set()
        assert self.release.wait(JOIN_TIMEOUT_S)
        return self.values.astype(dtype or float)


class PyArray:
    """An array-like converted by Python code (a thread switch can happen inside)."""

    def __init__(self, values):
        self.values = np.asarray(values, dtype=float)

    def __array__(self, dtype=None, copy=None):
        v = self.values
        for _ in range(20):
            v = v + 0.0
        return v.astype(dtype or float)


def assert_concurrent_use_error(excinfo, type_name, method):
    e = excinfo.value
    assert type(e) is mstfl.ConcurrentUseError, repr(e)
    assert isinstance(e, RuntimeError) and isinstance(e, mstfl.MstflError)
    assert (e.type_name, e.method) == (type_name, method)
    assert str(e).startswith(f"{type_name}.{method}: ") and "one " + type_name + " per thread" in str(e) and "lock" in str(e)


def step_args(k=0):
    return (HOME + 1e-4 * k, Z, HOME + 0.01, Z, Z, DT)


@pytest.mark.parametrize("name", list(CONTROLLERS))
def test_a_call_overlapping_another_raises_and_leaves_the_state_alone(name):
    ctl, fresh = CONTROLLERS[name](), CONTROLLERS[name]()
    slow = Blocking(HOME)
    done = {}
    th = threading.Thread(target=lambda: done.setdefault("tau", ctl.step(slow, Z, HOME + 0.01, Z, Z, DT)))
    th.start()
    try:
        assert slow.entered.wait(JOIN_TIMEOUT_S)
        calls = {
            "step": lambda: ctl.step(*step_args()),
            "step_terms": lambda: ctl.step_terms(*step_args()),
            "step_packed": lambda: ctl.step_packed(np.stack(step_args()[:5]), DT, np.zeros(7)),
            "reset": ctl.reset,
            "last_output": lambda: ctl.last_output,
            "fault": lambda: ctl.fault,
        }
        for method, call in calls.items():
            with pytest.raises(mstfl.ConcurrentUseError) as ei:
                call()
            assert_concurrent_use_error(ei, name, method)
        # What does not change is readable meanwhile.
        assert ctl.n == 7 and ctl.name and repr(ctl).startswith(name)
    finally:
        slow.release.set()
        th.join(JOIN_TIMEOUT_S)
    assert not th.is_alive()
    # The first call finished as on a fresh controller: the refused step, step_terms and
    # reset did nothing to the state.
    np.testing.assert_array_equal(done["tau"], fresh.step(HOME, Z, HOME + 0.01, Z, Z, DT))
    for k in range(1, 4):
        np.testing.assert_array_equal(ctl.step(*step_args(k)), fresh.step(*step_args(k)))
    np.testing.assert_array_equal(ctl.last_output.tau, fresh.last_output.tau)


def test_tde_condition_refuses_an_overlapping_call():
    tde, fresh = mstfl.TdeCondition(m_bar()), mstfl.TdeCondition(m_bar())
    mass = mstfl.crba(mstfl.srex(), HOME)
    slow = Blocking(mass)
    th = threading.Thread(target=lambda: tde.observe(slow))
    th.start()
    try:
        assert slow.entered.wait(JOIN_TIMEOUT_S)
        for method, call in {"observe": lambda: tde.observe(mass), "samples": lambda: tde.samples, "radius": lambda: tde.radius(1.0)}.items():
            with pytest.raises(mstfl.ConcurrentUseError) as ei:
                call()
            assert_concurrent_use_error(ei, "TdeCondition", method)
        assert tde.n == 7
    finally:
        slow.release.set()
        th.join(JOIN_TIMEOUT_S)
    assert not th.is_alive()
    assert fresh.observe(mass)
    assert tde.samples == fresh.samples == 1 and tde.radius(1.0) == fresh.radius(1.0)


@pytest.fixture
def fast_switching():
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-5)
    yield
    sys.setswitchinterval(old)


def hammer(n_threads, work):
    """Runs work(i) on n_threads threads started together; returns the exceptions raised,
    per thread. Fails if a thread does not finish (deadlock)."""
    barrier = threading.Barrier(n_threads)
    raised = [[] for _ in range(n_threads)]

    def run(i):
        barrier.wait()
        work(i, raised[i])

    threads = [threading.Thread(target=run, args=(i,)) for i in range(n_threads)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(JOIN_TIMEOUT_S)
    assert not any(t.is_alive() for t in threads), "deadlock"
    return raised


@pytest.mark.parametrize("name", ["Mstfltdc", "Pid"])
def test_eight_threads_hammering_step_get_only_concurrent_use_errors(name, fast_switching):
    ctl = CONTROLLERS[name]()
    steps = 300
    ok = [0] * 8

    def work(i, raised):
        q, z, q_d = PyArray(HOME), PyArray(Z), PyArray(HOME + 0.01)
        for _ in range(steps):
            try:
                ctl.step(q, z, q_d, z, z, DT)
                ok[i] += 1
            except BaseException as e:  # noqa: B902 - every exception is inspected
                raised.append(e)

    raised = [e for per_thread in hammer(8, work) for e in per_thread]
    kinds = {type(e).__name__ for e in raised}
    assert kinds <= {"ConcurrentUseError"}, [repr(e) for e in raised if type(e) is not mstfl.ConcurrentUseError][:3]
    assert all(e.type_name == name and e.method == "step" for e in raised)
    assert sum(ok) + len(raised) == 8 * steps
    # The overlaps did happen (otherwise this test would show nothing).
    assert len(raised) > 0
    assert sum(ok) > 0
    # Still usable, and not latched by the refused calls.
    assert ctl.fault is None and ctl.step(*step_args()).shape == (7,)


def test_one_controller_per_thread_runs_in_parallel_and_matches_one_thread(fast_switching):
    n_threads, steps = 8, 200
    refs = []
    for i in range(n_threads):
        c = CONTROLLERS["Mstfltdc"]()
        refs.append(np.array([c.step(*step_args(k + i)) for k in range(steps)]))
    controllers = [CONTROLLERS["Mstfltdc"]() for _ in range(n_threads)]
    got = [None] * n_threads

    def work(i, raised):
        try:
            got[i] = np.array([controllers[i].step(*step_args(k + i)) for k in range(steps)])
        except BaseException as e:  # noqa: B902
            raised.append(e)

    raised = hammer(n_threads, work)
    assert raised == [[] for _ in range(n_threads)]
    for i in range(n_threads):
        np.testing.assert_array_equal(got[i], refs[i])


def test_a_shared_run_config_never_raises(fast_switching):
    cfg = mstfl.RunConfig()

    def work(i, raised):
        try:
            for k in range(200):
                cfg.seed = i * 1000 + k
                cfg.substeps = 1 + (k % 8)
                cfg.tde_velocity = "sampled" if k % 2 else "position_difference"
                copy = cfg.replace(duration_s=0.5)
                copy.validate()
                assert 1 <= cfg.substeps <= 8 and copy.duration_s == 0.5
        except BaseException as e:  # noqa: B902
            raised.append(e)

    raised = hammer(8, work)
    assert raised == [[] for _ in range(8)]
