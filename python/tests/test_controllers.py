"""Controllers from Python against a NumPy re-implementation of the documented law
(mstfl-core README, "The law"), input conversion and faults."""

import numpy as np
import pytest

import mstfl

DT = mstfl.PAPER_SAMPLE_PERIOD_S


def reaching(s, delta, alpha, p):
    a = np.abs(s)
    return delta + (1 - delta) * np.where(a == 0, 1.0, np.exp(-alpha * a**p))


class NumpyMstfl:
    """One joint-wise MSTFLTDC step with the model-free nominal tau = m_bar * v (eqs. 11, 15-17)."""

    def __init__(self, m_bar, rho=3.2, l1=10.0, l2=2.0, delta=0.5, alpha=0.5, p=15.0, w_max=100.0):
        self.m_bar, self.rho, self.l1, self.l2 = m_bar, rho, l1, l2
        self.delta, self.alpha, self.p, self.w_max = delta, alpha, p, w_max
        self.w = np.zeros(7)
        self.prev_qd = None
        self.prev_v = np.zeros(7)

    def step(self, q, qd, q_d, qd_d, qdd_d, dt):
        e, ed = q - q_d, qd - qd_d
        h_hat = np.zeros(7) if self.prev_qd is None else (qd - self.prev_qd) / dt - self.prev_v
        s = self.rho * e + ed
        Q = reaching(s, self.delta, self.alpha, self.p)
        self.w = np.clip(self.w - dt * (self.l2 / Q) * np.sign(s), -self.w_max, self.w_max)
        v = qdd_d - self.rho * ed - h_hat - (self.l1 / Q) * np.sqrt(np.abs(s)) * np.sign(s) + self.w
        self.prev_qd, self.prev_v = qd, v
        return self.m_bar * v, dict(s=s, reaching=Q, h_hat=h_hat, integral=self.w, v=v)


@pytest.fixture
def m_bar():
    return mstfl.model_free_m_bar(mstfl.srex(), q=mstfl.srex_home())


def test_mstfltdc_matches_numpy_law_over_steps(m_bar):
    rng = np.random.default_rng(7)
    # The law as published (no torque-rate limit, no supervision over time), as NumpyMstfl.
    ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(m_bar), mstfl.Config.law_only())
    ref = NumpyMstfl(m_bar)
    q0 = mstfl.srex_home()
    for k in range(20):
        q = q0 + 0.05 * rng.standard_normal(7)
        qd = 0.3 * rng.standard_normal(7)
        q_d, qd_d, qdd_d = q0 + 0.01 * k, 0.1 * np.ones(7), 0.2 * rng.standard_normal(7)
        tau = ctl.step(q, qd, q_d, qd_d, qdd_d, DT)
        want, terms = ref.step(q, qd, q_d, qd_d, qdd_d, DT)
        np.testing.assert_allclose(tau, want, rtol=1e-12, atol=1e-12, err_msg=f"step {k}")
        out = ctl.last_output
        for name, value in terms.items():
            np.testing.assert_allclose(getattr(out, name), value, rtol=1e-12, atol=1e-12, err_msg=f"{name} at step {k}")
        np.testing.assert_array_equal(out.tau, tau)


def test_step_terms_and_reset(m_bar):
    ctl = mstfl.Stsmc(mstfl.StsmcGains.paper(), mstfl.ConstantInertia(m_bar))
    q = mstfl.srex_home()
    z = np.zeros(7)
    out = ctl.step_terms(q, z, q + 0.1, z, z)
    assert isinstance(out, mstfl.Output)
    assert set(out.as_dict()) == {"s", "reaching", "h_hat", "equivalent", "switching", "integral", "v", "tau_unsat", "tau"}
    np.testing.assert_array_equal(out.reaching, np.ones(7))  # STSMC: Q = 1
    np.testing.assert_allclose(out.s, 3.2 * -0.1)
    ctl.reset()
    assert ctl.last_output is None and ctl.fault is None
    assert ctl.name == "STSMC"


def test_every_controller_and_both_nominals(m_bar):
    model = mstfl.srex()
    q = mstfl.srex_home()
    z = np.zeros(7)
    nominals = [mstfl.ConstantInertia(m_bar), mstfl.RneaNominal(model)]
    ctls = [
        lambda n: mstfl.Mstfltdc(mstfl.MstflGains.paper(), n),
        lambda n: mstfl.Stsmc(mstfl.StsmcGains.paper(), n),
        lambda n: mstfl.Tdc(mstfl.PdGains(), n),
        lambda n: mstfl.Ctc(mstfl.PdGains.critically_damped(20.0), n),
        lambda n: mstfl.Pid(mstfl.PidGains(200.0, 100.0, 10.0), n),
    ]
    for make in ctls:
        for n in nominals:
            tau = make(n).step(q, z, q, z, z)
            assert tau.shape == (7,) and np.all(np.isfinite(tau))
    # CTC with the RNEA nominal at rest on the reference: exactly gravity (the law alone: the
    # default torque-rate limit would ramp the first torque in from zero).
    ctc = mstfl.Ctc(mstfl.PdGains(), mstfl.RneaNominal(model), mstfl.Config.law_only())
    np.testing.assert_allclose(ctc.step(q, z, q, z, z), mstfl.gravity(model, q), atol=1e-12)


def test_saturation_from_config(m_bar):
    cfg = mstfl.Config(limits=mstfl.Limits(tau_max=0.5))
    ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(m_bar), cfg)
    q = mstfl.srex_home()
    z = np.zeros(7)
    out = ctl.step_terms(q, z, q + 1.0, z, z)
    assert np.all(np.abs(out.tau) <= 0.5)
    assert np.any(np.abs(out.tau_unsat) > 0.5)


# ----------------------------------------------------------------- input conversion


def test_array_likes_are_accepted_and_equal(m_bar):
    q = mstfl.srex_home()
    z = np.zeros(7)
    want = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(m_bar)).step(q, z, q + 0.01, z, z)
    variants = [
        (list(q), [0.0] * 7, list(q + 0.01), (0,) * 7, [0] * 7),  # lists, tuples, ints
        (q, z.astype(np.float32), (q + 0.01), z.astype(np.float32), np.zeros(7, dtype=np.int64)),
        (np.repeat(q, 2)[::2], np.zeros(14)[1::2], np.asfortranarray(q + 0.01), z, z),  # non-contiguous
    ]
    for args in variants:
        ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(m_bar))
        np.testing.assert_allclose(ctl.step(*args), want, rtol=1e-12)
    # float32 input is converted (values rounded to float32 first).
    ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(m_bar))
    tau32 = ctl.step(q.astype(np.float32), z, q + 0.01, z, z)
    assert tau32.dtype == np.float64 and np.allclose(tau32, want, rtol=1e-3)


@pytest.mark.parametrize(
    "bad, shape",
    [(np.zeros(6), "(6,)"), (np.zeros(8), "(8,)"), (np.zeros((7, 1)), "(7, 1)"), (np.zeros((1, 7)), "(1, 7)"), (3.0, "()")],
)
@pytest.mark.parametrize("position", range(5))
def test_wrong_shape_raises_value_error_naming_argument(m_bar, bad, shape, position):
    ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(m_bar))
    args = [np.zeros(7)] * 5
    args[position] = bad
    name = ["q", "qd", "q_d", "qd_d", "qdd_d"][position]
    with pytest.raises(ValueError, match=rf"^{name}: expected shape \(7,\), got shape {re_escape(shape)}") as ei:
        ctl.step(*args)
    assert isinstance(ei.value, mstfl.ArrayError) and isinstance(ei.value, mstfl.MstflError)
    assert ctl.fault is None  # a shape error never reaches the controller


def re_escape(s):
    import re

    return re.escape(s)


def test_non_numeric_raises_value_error(m_bar):
    ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(m_bar))
    with pytest.raises(mstfl.ArrayError, match=r"^qd: expected a float array-like of shape \(7,\)"):
        ctl.step(np.zeros(7), "seven", np.zeros(7), np.zeros(7), np.zeros(7))
    with pytest.raises(mstfl.ArrayError, match=r"^q_d: "):
        ctl.step(np.zeros(7), np.zeros(7), [1, 2, [3]], np.zeros(7), np.zeros(7))


# ----------------------------------------------------------------- faults


@pytest.mark.parametrize(
    "position, signal, name",
    [(0, "position", "q"), (1, "velocity", "qd"), (2, "desired_position", "q_d"), (3, "desired_velocity", "qd_d"), (4, "desired_acceleration", "qdd_d")],
)
@pytest.mark.parametrize("value, kind", [(np.nan, "non_finite"), (np.inf, "non_finite"), (1e6, "out_of_range")])
def test_bad_value_raises_controller_fault(m_bar, position, signal, name, value, kind):
    ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(m_bar))
    args = [mstfl.srex_home(), np.zeros(7), mstfl.srex_home(), np.zeros(7), np.zeros(7)]
    args[position] = args[position].copy()
    args[position][4] = value
    with pytest.raises(mstfl.ControllerFault) as ei:
        ctl.step(*args)
    f = ei.value
    assert (f.signal, f.argument, f.joint, f.kind) == (signal, name, 4, kind)
    assert str(f).startswith(f"{name}: ") and "joint 4" in str(f)
    assert isinstance(f, ValueError)
    np.testing.assert_array_equal(f.tau, np.zeros(7))
    # Latched until reset.
    with pytest.raises(mstfl.ControllerFault) as again:
        ctl.step(mstfl.srex_home(), np.zeros(7), mstfl.srex_home(), np.zeros(7), np.zeros(7))
    assert again.value.kind == "latched" and again.value.signal == signal
    assert ctl.fault is not None and ctl.fault.joint == 4
    ctl.reset()
    ctl.step(mstfl.srex_home(), np.zeros(7), mstfl.srex_home(), np.zeros(7), np.zeros(7))


@pytest.mark.parametrize("dt, kind", [(0.0, "out_of_range"), (-1e-3, "out_of_range"), (2.0, "out_of_range"), (float("nan"), "non_finite")])
def test_bad_dt_raises_controller_fault(m_bar, dt, kind):
    ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(m_bar))
    z = np.zeros(7)
    with pytest.raises(mstfl.ControllerFault) as ei:
        ctl.step(z, z, z, z, z, dt)
    assert (ei.value.signal, ei.value.argument, ei.value.joint, ei.value.kind) == ("dt", "dt", None, kind)


def test_hold_gravity_safe_torque():
    model = mstfl.srex()
    cfg = mstfl.Config(safe_torque=mstfl.SafeTorque.HoldGravity)
    ctl = mstfl.Ctc(mstfl.PdGains(), mstfl.RneaNominal(model), cfg)
    q = mstfl.srex_home()
    z = np.zeros(7)
    ctl.step(q, z, q, z, z)
    bad = z.copy()
    bad[0] = np.nan
    with pytest.raises(mstfl.ControllerFault) as ei:
        ctl.step(q, bad, q, z, z)
    np.testing.assert_allclose(ei.value.tau, mstfl.gravity(model, q), atol=1e-12)


@pytest.mark.parametrize(
    "make, parameter, joint",
    [
        (lambda: mstfl.MstflGains(3.2, [10, 10, -1, 10, 10, 10, 10], 2, 0.5, 0.5, 15), "lambda1", 2),
        (lambda: mstfl.MstflGains(3.2, 10, 2, 1.0, 0.5, 15), "delta", 0),
        (lambda: mstfl.MstflGains.uniform(3.2, 10, 2, 0.5, 0.5, float("nan")), "p", 0),
        (lambda: mstfl.StsmcGains(0.0, 1, 1), "rho", 0),
        (lambda: mstfl.PidGains(1, -1, 1), "ki", 0),
        (lambda: mstfl.ConstantInertia([1, 1, 1, 1, 1, 1, 0]), "m_bar", 6),
        (lambda: mstfl.Limits(tau_max=-1), "tau_max", 0),
        (lambda: mstfl.Config(tde_cutoff_hz=-1), "tde_cutoff_hz", None),
    ],
)
def test_invalid_gains_raise_gain_error(make, parameter, joint):
    with pytest.raises(mstfl.GainError) as ei:
        make()
    assert (ei.value.parameter, ei.value.joint) == (parameter, joint)
    assert isinstance(ei.value, ValueError)


def test_gains_accessors():
    g = mstfl.MstflGains(np.arange(1, 8), 10, 2, 0.5, 0.5, 15)
    np.testing.assert_array_equal(g.rho, np.arange(1, 8))
    assert g == mstfl.MstflGains(np.arange(1, 8), 10, 2, 0.5, 0.5, 15)
    assert mstfl.MstflGains.paper() == mstfl.MstflGains.uniform(3.2, 10, 2, 0.5, 0.5, 15)
    np.testing.assert_array_equal(mstfl.PdGains().kp, 100.0)
    with pytest.raises(ValueError, match="rho"):
        mstfl.MstflGains(np.zeros(3), 10, 2, 0.5, 0.5, 15)


@pytest.mark.parametrize("delay", [0, 1, 3])
def test_actuation_delay_pairs_the_delayed_command(m_bar, delay):
    """h_hat_k = (qd_k - qd_{k-1})/dt - v_{k-1-d}: TDE subtracts the command whose torque acted."""
    config = mstfl.Config(actuation_delay_samples=delay)
    assert config.actuation_delay_samples == delay and config.tde_velocity == "sampled"
    ctl = mstfl.Tdc(mstfl.PdGains(), mstfl.ConstantInertia(m_bar), config)
    rng = np.random.default_rng(3)
    q0, z = mstfl.srex_home(), np.zeros(7)
    qds, vs = [], []
    for k in range(12):
        qd = 0.2 * rng.standard_normal(7)
        ctl.step(q0, qd, q0, z, z, DT)
        out = ctl.last_output
        if k > 0:
            acting = vs[k - 1 - delay] if k - 1 - delay >= 0 else z
            np.testing.assert_allclose(out.h_hat, (qd - qds[-1]) / DT - acting, rtol=1e-12, atol=1e-9, err_msg=f"step {k}")
        qds.append(qd)
        vs.append(out.v)


@pytest.mark.parametrize(
    "kwargs, field",
    [({"actuation_delay_samples": 9}, "actuation_delay_samples"), ({"actuation_delay_samples": -1}, "actuation_delay_samples"), ({"tde_velocity": "tacho"}, "tde_velocity")],
)
def test_bad_actuation_delay_raises_gain_error(kwargs, field):
    with pytest.raises(mstfl.GainError) as e:
        mstfl.Config(**kwargs)
    assert isinstance(e.value, ValueError)
    assert e.value.parameter == field
