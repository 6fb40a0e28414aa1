"""Ctrl-C during a long ``simulate`` / ``simulate_many``: ``KeyboardInterrupt`` within 0.1 s
(the issue's bound), for a signal delivered in this process (``_thread.interrupt_main``,
``os.kill``) and for a real SIGINT sent to a child process; any other exception a signal
handler raises propagates the same way, and a handler that returns lets the run finish whole.

Each test prints the measured latency (signal sent → exception caught) as
``[interrupt latency] ...`` in pytest's output.
"""

import _thread
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import mstfl

LATENCY_BOUND_S = 0.1  # issue 13: "Ctrl-C stops simulate/simulate_many within 0.1 s"
SIMULATED_S = 120.0  # a run far longer than the tests wait (tens of seconds of CPU)
FIRE_AFTER_S = 1.5  # the signal comes well into the run (the stop must not grow with its length)

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGINT") or sys.platform == "win32", reason="POSIX signals")


@pytest.fixture(autouse=True)
def python_ctrl_c_handler():
    """Python's own Ctrl-C handler, as in any interactive session. A process started in the
    background by a non-interactive shell (a CI job) inherits SIGINT *ignored*, and Python then
    installs no handler: SIGINT would do nothing at all, with or without this library."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def long_cfg():
    return mstfl.RunConfig().replace(duration_s=SIMULATED_S)


CALLS = {
    "simulate": lambda: mstfl.simulate(long_cfg()),
    "simulate_many": lambda: mstfl.simulate_many([long_cfg(), long_cfg().replace(seed=2), long_cfg().replace(seed=3)], threads=2),
}

SENDERS = {
    "interrupt_main": lambda: _thread.interrupt_main(),
    "os.kill": lambda: os.kill(os.getpid(), signal.SIGINT),
}


@pytest.fixture
def report(capsys):
    def show(message):
        with capsys.disabled():
            print(f"\n[interrupt latency] {message}", flush=True)

    return show


def os_threads():
    """This process's OS threads (Linux), or None."""
    try:
        return len(os.listdir("/proc/self/task"))
    except OSError:
        return None


def interrupted(call, send, exc_type=KeyboardInterrupt):
    """Runs `call` on the main thread while a timer thread calls `send` after FIRE_AFTER_S;
    returns (latency from send to the exception, time the call ran). The call must raise
    `exc_type`; a result is a failure."""
    sent = {}

    def fire():
        sent["t"] = time.perf_counter()
        send()

    timer = threading.Timer(FIRE_AFTER_S, fire)
    t0 = time.perf_counter()
    timer.start()
    try:
        call()
    except exc_type:
        caught = time.perf_counter()
    else:
        pytest.fail(f"{call} returned a result although interrupted")
    finally:
        timer.cancel()
        timer.join()
    assert "t" in sent, "the call raised before the signal was sent"
    return caught - sent["t"], caught - t0


@pytest.mark.parametrize("how", list(SENDERS))
@pytest.mark.parametrize("which", list(CALLS))
def test_keyboard_interrupt_stops_the_run_within_the_bound(which, how, report):
    threads_before = os_threads()
    latency, ran = interrupted(CALLS[which], SENDERS[how])
    report(f"{which} ({how}): {latency * 1e3:.2f} ms (bound {LATENCY_BOUND_S * 1e3:.0f} ms), call ran {ran:.2f} s")
    assert latency < LATENCY_BOUND_S
    # The workers were joined before the exception was raised: no thread keeps simulating.
    # A joined thread can stay listed in /proc/self/task for a moment after pthread_join
    # returns (the kernel wakes the joiner before it removes the task), so the count is
    # polled for up to 0.5 s; a worker still simulating would run seconds longer.
    if threads_before is not None:
        deadline = time.perf_counter() + 0.5
        while os_threads() > threads_before and time.perf_counter() < deadline:
            time.sleep(0.01)
        assert os_threads() <= threads_before
    # Nothing is left half-done: the next call runs normally and gives the uninterrupted result.
    short = mstfl.RunConfig().replace(duration_s=0.05)
    np.testing.assert_array_equal(mstfl.simulate(short).tau, mstfl.simulate_many([short])[0].tau)


class Stop(Exception):
    """What the test's signal handler raises."""


@pytest.mark.parametrize("which", list(CALLS))
def test_any_exception_of_a_signal_handler_propagates(which, report):
    def handler(signum, frame):
        raise Stop(signum)

    old = signal.signal(signal.SIGUSR1, handler)
    try:
        latency, _ = interrupted(CALLS[which], lambda: os.kill(os.getpid(), signal.SIGUSR1), exc_type=Stop)
    finally:
        signal.signal(signal.SIGUSR1, old)
    report(f"{which} (SIGUSR1 handler raising): {latency * 1e3:.2f} ms")
    assert latency < LATENCY_BOUND_S


def test_a_handler_that_returns_lets_the_run_finish_whole():
    handled = []
    old = signal.signal(signal.SIGUSR1, lambda signum, frame: handled.append(time.perf_counter()))
    cfg = mstfl.RunConfig().replace(duration_s=10.0)
    timer = threading.Timer(0.05, lambda: os.kill(os.getpid(), signal.SIGUSR1))
    try:
        t0 = time.perf_counter()
        timer.start()
        r = mstfl.simulate(cfg)
        t1 = time.perf_counter()
    finally:
        timer.join()
        signal.signal(signal.SIGUSR1, old)
    # The handler ran while the simulation was running (the calling thread checks signals).
    assert len(handled) == 1 and t0 < handled[0] < t1
    assert len(r) == round(10.0 / mstfl.PAPER_SAMPLE_PERIOD_S)
    np.testing.assert_array_equal(r.tau, mstfl.simulate(cfg).tau)


CHILD = r"""
import signal, sys, time
import mstfl
signal.signal(signal.SIGINT, signal.default_int_handler)  # see python_ctrl_c_handler
cfg = mstfl.RunConfig().replace(duration_s=float(sys.argv[2]))
print("ready", flush=True)
try:
    if sys.argv[1] == "simulate":
        mstfl.simulate(cfg)
    else:
        mstfl.simulate_many([cfg, cfg.replace(seed=2), cfg.replace(seed=3)], threads=2)
except KeyboardInterrupt:
    print("interrupted", time.monotonic(), flush=True)
    raise
print("finished", flush=True)
"""


@pytest.mark.parametrize("which", list(CALLS))
def test_sigint_to_a_python_process_running_a_simulation(which, tmp_path, report):
    # From a neutral directory, so the child imports the installed package.
    p = subprocess.Popen([sys.executable, "-c", CHILD, which, str(SIMULATED_S)], cwd=str(tmp_path), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "ready"
        time.sleep(FIRE_AFTER_S)
        sent = time.monotonic()  # CLOCK_MONOTONIC: the same clock in both processes
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    lines = out.split()
    assert "finished" not in lines, out
    assert lines[:1] == ["interrupted"], (out, err)
    latency = float(lines[1]) - sent
    report(f"{which} (SIGINT to a child process): {latency * 1e3:.2f} ms")
    assert 0.0 < latency < LATENCY_BOUND_S
    # The uncaught KeyboardInterrupt ends the process as SIGINT does (CPython >= 3.8).
    assert p.returncode == -signal.SIGINT, (p.returncode, err)
    assert "KeyboardInterrupt" in err
