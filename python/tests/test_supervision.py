"""The controller's supervision over time from Python (mstfl-core `Supervision`, issue 13's
safe defaults): settings and their validation, ``Output.event`` for each event against the
documented rule, latching, ``Config.deployment`` / ``Config.law_only``, the default
torque-rate limit and ``RunConfig.deployment``."""

import math

import numpy as np
import pytest

import mstfl

DT = mstfl.PAPER_SAMPLE_PERIOD_S
HOME = mstfl.srex_home()
Z = np.zeros(7)
INF = math.inf


def ctl(config=None):
    return mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(mstfl.model_free_m_bar(mstfl.srex(), q=HOME)), config)


def test_defaults_are_the_documented_ones():
    s = mstfl.Supervision()
    assert s.as_dict() == dict(
        period_s=DT, dt_window=(0.5, 2.0), jump_margin_rad=0.01, stale_velocity_rad_s=1e-3, max_following_error_rad=INF, max_consecutive_events=20
    )
    assert mstfl.Config().supervision == s
    assert mstfl.Config(supervision=s.replace(period_s=1e-3)).supervision.period_s == 1e-3
    assert mstfl.Config.law_only().supervision == mstfl.Supervision(dt_window=(0.0, INF), jump_margin_rad=INF, stale_velocity_rad_s=INF)
    assert repr(s).startswith("Supervision(period_s=0.00125, dt_window=(0.5, 2.0)")
    # The torque-rate limit is on by default (1000 N·m/s, libfranka's) and off for the law alone.
    assert list(mstfl.Limits().tau_rate_max) == [1000.0] * 7


BAD = [
    ("supervision.period_s", dict(period_s=0.0)),
    ("supervision.period_s", dict(period_s=float("nan"))),
    ("supervision.period_s", dict(period_s=INF)),
    ("supervision.dt_window", dict(dt_window=(1.5, 2.0))),
    ("supervision.dt_window", dict(dt_window=(-0.1, 2.0))),
    ("supervision.dt_window", dict(dt_window=(0.5, 0.9))),
    ("supervision.dt_window", dict(dt_window=(0.5, float("nan")))),
    ("supervision.dt_window", dict(dt_window=(0.5, 2.0, 3.0))),
    ("supervision.dt_window", dict(dt_window="ab")),
    ("supervision.jump_margin_rad", dict(jump_margin_rad=-1e-3)),
    ("supervision.stale_velocity_rad_s", dict(stale_velocity_rad_s=float("nan"))),
    ("supervision.max_following_error_rad", dict(max_following_error_rad=0.0)),
    ("supervision.max_consecutive_events", dict(max_consecutive_events=0)),
    ("supervision.max_consecutive_events", dict(max_consecutive_events=-1)),
    ("supervision.max_consecutive_events", dict(max_consecutive_events=2**16)),
]


@pytest.mark.parametrize("field, kw", BAD, ids=[f"{f}-{i}" for i, (f, _) in enumerate(BAD)])
def test_invalid_settings_raise_gain_error_naming_the_field(field, kw):
    with pytest.raises(mstfl.GainError) as ei:
        mstfl.Supervision(**kw)
    assert ei.value.parameter == field and isinstance(ei.value, ValueError) and field in str(ei.value)


def test_disabling_values_are_accepted():
    s = mstfl.Supervision(dt_window=(0.0, INF), jump_margin_rad=INF, stale_velocity_rad_s=INF, max_consecutive_events=2**16 - 1)
    assert s.max_consecutive_events == 65535 and s.dt_window == (0.0, INF)


def step(c, q=HOME, qd=Z, q_d=None, dt=DT):
    out = c.step_terms(q, qd, HOME + 0.01 if q_d is None else q_d, Z, Z, dt)
    return out


def assert_held(out, previous):
    """A rejected sample: the previous torque held, every term zero (reaching one)."""
    np.testing.assert_array_equal(out.tau, previous.tau)
    for name in ("s", "h_hat", "equivalent", "switching", "integral", "v", "tau_unsat"):
        np.testing.assert_array_equal(getattr(out, name), Z, err_msg=name)
    np.testing.assert_array_equal(out.reaching, np.ones(7))


def test_early_sample_is_rejected_and_the_torque_held():
    c = ctl()
    first = step(c)
    assert first.event is None
    out = step(c, dt=0.4 * DT)  # below dt_window[0] = 0.5
    e = out.event
    assert (e.signal, e.argument, e.joint, e.kind) == ("dt", "dt", None, "early") and "supervision window" in e.message
    assert_held(out, first)
    assert c.last_output.event.kind == "early" and c.fault is None
    assert step(c).event is None
    assert "event=Fault(" in repr(out) and "event" not in repr(first)


def test_late_sample_is_used_with_the_elapsed_time_and_reported():
    wide = mstfl.Config(supervision=mstfl.Supervision(dt_window=(0.5, INF)))
    c, ref = ctl(), ctl(wide)
    for k in range(3):
        np.testing.assert_array_equal(step(c, q=HOME + 1e-4 * k).tau, step(ref, q=HOME + 1e-4 * k).tau)
    out, want = step(c, q=HOME + 1e-3, dt=3 * DT), step(ref, q=HOME + 1e-3, dt=3 * DT)
    assert out.event.kind == "late" and out.event.signal == "dt" and want.event is None
    # Computed normally: the same step as a controller whose window admits 3 periods.
    for name in ("s", "h_hat", "v", "tau_unsat", "tau"):
        np.testing.assert_array_equal(getattr(out, name), getattr(want, name), err_msg=name)


def test_position_jump_is_rejected_naming_the_joint():
    c = ctl()
    first = step(c)
    qd_max = mstfl.Limits().qd_max[2]
    reach = qd_max * DT + 0.01  # the documented bound qd_max·Δt + jump_margin_rad
    q = HOME.copy()
    q[2] += 1.01 * reach
    out = step(c, q=q)
    assert (out.event.kind, out.event.joint, out.event.signal, out.event.argument) == ("jump", 2, "position", "q")
    assert_held(out, first)
    # Just inside the bound (Δt is now two periods: the rejected sample's time counts) is accepted.
    q[2] = HOME[2] + 0.99 * (qd_max * 2 * DT + 0.01)
    assert step(c, q=q).event is None


def test_stale_frame_is_rejected_only_while_moving():
    c = ctl()
    qd = np.full(7, 0.1)
    first = step(c, qd=qd)
    out = step(c, qd=qd)  # bit-identical frame while it reported 0.1 rad/s > 1e-3
    assert (out.event.kind, out.event.signal, out.event.joint) == ("stale", "position", None)
    assert_held(out, first)
    # At rest a repeated frame is legitimate.
    r = ctl()
    step(r)
    assert step(r).event is None


def test_too_many_events_in_a_row_latch():
    c = ctl(mstfl.Config(supervision=mstfl.Supervision(max_consecutive_events=3)))
    step(c)
    assert step(c, dt=0.1 * DT).event.kind == "early"
    assert step(c, dt=0.1 * DT).event.kind == "early"
    with pytest.raises(mstfl.ControllerFault) as ei:
        step(c, dt=0.1 * DT)
    assert ei.value.kind == "early" and c.fault.kind == "early"
    with pytest.raises(mstfl.ControllerFault) as ei:
        step(c)
    assert ei.value.kind == "latched"
    c.reset()
    assert step(c).event is None
    # A normal sample in between resets the count.
    c = ctl(mstfl.Config(supervision=mstfl.Supervision(max_consecutive_events=2)))
    step(c)
    for _ in range(5):
        assert step(c, dt=0.1 * DT).event.kind == "early"
        assert step(c).event is None
    assert c.fault is None


def test_deployment_config():
    c = mstfl.Config.deployment(1e-3, 80.0)
    assert c.supervision == mstfl.Supervision(period_s=1e-3, max_following_error_rad=0.35)
    assert c.safe_torque == mstfl.SafeTorque.HoldGravity
    np.testing.assert_array_equal(c.limits.tau_max, np.full(7, 80.0))
    np.testing.assert_array_equal(c.limits.tau_rate_max, np.full(7, 1000.0))
    four = mstfl.Config.deployment(1e-3, [10.0, 20.0, 30.0, 40.0])
    assert four.limits.n == 4 and list(four.limits.tau_max) == [10.0, 20.0, 30.0, 40.0]
    # Finite torque limits are required: the error names tau_max and the joint.
    tau = np.full(7, 80.0)
    tau[3] = INF
    with pytest.raises(mstfl.GainError) as ei:
        mstfl.Config.deployment(1e-3, tau)
    assert (ei.value.parameter, ei.value.joint) == ("tau_max", 3)
    with pytest.raises(mstfl.GainError) as ei:
        mstfl.Config.deployment(0.0, 80.0)
    assert ei.value.parameter == "supervision.period_s"
    # Its following-error limit latches a controller far from the reference.
    d = ctl(mstfl.Config.deployment(DT, 80.0))
    q_d = HOME.copy()
    q_d[5] += 0.4
    with pytest.raises(mstfl.ControllerFault) as ei:
        step(d, q_d=q_d)
    assert (ei.value.signal, ei.value.joint, ei.value.kind, ei.value.argument) == ("tracking_error", 5, "out_of_range", None)


def test_rate_limit_by_default_and_not_for_the_law_only():
    q_d = HOME + 0.3
    limited, law = ctl(), ctl(mstfl.Config.law_only())
    a, b = step(limited, q_d=q_d), step(law, q_d=q_d)
    # The first torque starts from zero: |τ| <= 1000 N·m/s · dt.
    assert np.max(np.abs(a.tau)) <= 1000.0 * DT * (1 + 1e-12)
    assert np.max(np.abs(b.tau)) > 1000.0 * DT
    np.testing.assert_array_equal(a.tau_unsat, b.tau_unsat)


def test_run_config_deployment():
    c = mstfl.RunConfig()
    assert c.deployment is False and mstfl.RunConfig.srex().deployment is False
    d = c.replace(deployment=True, duration_s=0.2)
    assert d.deployment and d != c.replace(duration_s=0.2)
    r = mstfl.simulate(d)
    assert r.fault is None and len(r) == 160
    # The deployment controller ramps the torque in at <= 1000 N·m/s from zero.
    rate = np.abs(np.diff(np.vstack([np.zeros(7), r.tau]), axis=0)) / DT
    assert rate.max() <= 1000.0 * (1 + 1e-9)
    plain = mstfl.simulate(c.replace(duration_s=0.2))
    assert not np.array_equal(plain.tau, r.tau)
