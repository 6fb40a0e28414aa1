"""Models, gains, nominals and the five controllers for joint counts other than 7: dynamics
against Pinocchio (`pin` on PyPI) on generated serial chains of 1 to 16 joints, the laws
against a NumPy re-implementation, shapes and the `out=` argument."""

from pathlib import Path

import numpy as np
import pytest

import mstfl

pin = pytest.importorskip("pinocchio")

COUNTS = [1, 2, 4, 6, 12, 16]


def chain_urdf(n, seed=0):
    """A random serial chain of `n` revolute joints (random axes, offsets, inertials) as URDF text."""
    rng = np.random.default_rng(seed)
    parts = ['<robot name="chain">', '<link name="base_link"/>']
    parent = "base_link"
    for i in range(1, n + 1):
        xyz = rng.uniform(-0.3, 0.3, 3)
        rpy = rng.uniform(-np.pi, np.pi, 3)
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        mass = rng.uniform(0.5, 3.0)
        com = rng.uniform(-0.1, 0.1, 3)
        a, b = rng.uniform(0.01, 0.05, 2)
        ixx, iyy, izz = a + b, a + 0.5 * b, 1.2 * a + b  # principal moments (triangle inequality holds)
        irpy = rng.uniform(-np.pi, np.pi, 3)
        f = lambda v: " ".join(f"{x:.17g}" for x in v)  # noqa: E731
        parts.append(
            f'<link name="l{i}"><inertial><origin xyz="{f(com)}" rpy="{f(irpy)}"/><mass value="{mass:.17g}"/>'
            f'<inertia ixx="{ixx:.17g}" ixy="0" ixz="0" iyy="{iyy:.17g}" iyz="0" izz="{izz:.17g}"/></inertial></link>'
        )
        parts.append(
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>'
            f'<origin xyz="{f(xyz)}" rpy="{f(rpy)}"/><axis xyz="{f(axis)}"/>'
            '<limit lower="-3" upper="3" effort="100" velocity="5"/></joint>'
        )
        parent = f"l{i}"
    parts.append("</robot>")
    return "\n".join(parts), parent


@pytest.fixture(scope="module", params=COUNTS)
def chain(request):
    n = request.param
    xml, tip = chain_urdf(n, seed=n)
    m = mstfl.Model.from_urdf_str(xml, "base_link", tip)
    pm = pin.buildModelFromXML(xml)
    return n, m, pm, pm.createData()


def test_dynamics_match_pinocchio_for_every_joint_count(chain):
    n, m, pm, pd = chain
    assert m.nq == n == pm.nq
    rng = np.random.default_rng(n)
    for _ in range(10):
        q, qd, qdd = rng.uniform(-2, 2, n), rng.standard_normal(n), rng.standard_normal(n)
        np.testing.assert_allclose(mstfl.rnea(m, q, qd, qdd), pin.rnea(pm, pd, q, qd, qdd), rtol=1e-9, atol=1e-9)
        Mp = pin.crba(pm, pd, q)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        M = mstfl.crba(m, q)
        assert M.shape == (n, n)
        np.testing.assert_allclose(M, Mp, rtol=1e-9, atol=1e-9)
        tau = pin.rnea(pm, pd, q, qd, qdd)
        np.testing.assert_allclose(mstfl.aba(m, q, qd, tau), pin.aba(pm, pd, q, qd, tau), rtol=1e-7, atol=1e-7)
        np.testing.assert_allclose(mstfl.gravity(m, q), pin.computeGeneralizedGravity(pm, pd, q), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(mstfl.nonlinear_effects(m, q, qd), pin.nonLinearEffects(pm, pd, q, qd), rtol=1e-9, atol=1e-9)
        tool = pm.getFrameId(f"l{n}")
        pin.framesForwardKinematics(pm, pd, q)
        poses = mstfl.forward_kinematics(m, q)
        assert poses.links.shape == (n, 4, 4)
        np.testing.assert_allclose(poses.tool, pd.oMf[tool].homogeneous, atol=1e-12)
        J = pin.computeFrameJacobian(pm, pd, q, tool, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(mstfl.tool_jacobian(m, q), np.reshape(J, (6, n)), atol=1e-12)  # eigenpy gives (6,) for n = 1


def test_model_accessors_and_urdf_round_trip(chain):
    n, m, _, _ = chain
    assert m.q_min.shape == m.armature.shape == (n,)
    np.testing.assert_array_equal(m.q_max, np.full(n, 3.0))
    back = mstfl.Model.from_urdf_str(m.to_urdf_string("chain"), "base_link", "tool").with_armature(np.full(n, 0.1))
    q = np.linspace(-1, 1, n)
    np.testing.assert_allclose(mstfl.crba(back, q) - mstfl.crba(m, q), 0.1 * np.eye(n), atol=1e-9)


def test_urdf_with_more_joints_than_compiled_is_a_urdf_error():
    xml, tip = chain_urdf(mstfl.MAX_N + 1)
    with pytest.raises(mstfl.UrdfError, match=rf"has {mstfl.MAX_N + 1} moving joints; the Python bindings are compiled for 1 to {mstfl.MAX_N}"):
        mstfl.Model.from_urdf_str(xml, "base_link", tip)
    assert mstfl.MAX_N == 16


def ur5_urdf_path():
    """The UR5 URDF of the `example-robot-data` wheel (data only, no Python module), or skip."""
    import importlib.metadata as md

    try:
        files = md.files("example-robot-data") or []
    except md.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    paths = [f.locate() for f in files if f.name == "ur5_robot.urdf"]
    if not paths:
        pytest.skip("example-robot-data has no ur5_robot.urdf")
    return paths[0]


def test_ur5_from_example_robot_data_matches_pinocchio():
    path = ur5_urdf_path()
    m = mstfl.Model.from_urdf_file(path, "base_link", "tool0")
    assert m.nq == 6
    pm = pin.buildModelFromXML(Path(path).read_text())
    pd = pm.createData()
    rng = np.random.default_rng(5)
    for _ in range(10):
        q, qd, qdd = rng.uniform(-3, 3, 6), rng.standard_normal(6), rng.standard_normal(6)
        np.testing.assert_allclose(mstfl.rnea(m, q, qd, qdd), pin.rnea(pm, pd, q, qd, qdd), rtol=1e-9, atol=1e-9)
        Mp = pin.crba(pm, pd, q)
        np.testing.assert_allclose(mstfl.crba(m, q), np.triu(Mp) + np.triu(Mp, 1).T, rtol=1e-9, atol=1e-9)
    ctl = mstfl.Ctc(mstfl.PdGains(n=m.nq), mstfl.RneaNominal(m))
    np.testing.assert_allclose(ctl.step(q, np.zeros(6), q, np.zeros(6), np.zeros(6)), pin.computeGeneralizedGravity(pm, pd, q), atol=1e-9)


# ----------------------------------------------------------------- controllers


def reaching(s, delta, alpha, p):
    a = np.abs(s)
    return delta + (1 - delta) * np.where(a == 0, 1.0, np.exp(-alpha * a**p))


class NumpyMstfl:
    """Joint-wise MSTFLTDC (eqs. 11, 15-17) for any joint count, returning v; the nominal maps v to τ."""

    def __init__(self, n, rho=3.2, l1=10.0, l2=2.0, delta=0.5, alpha=0.5, p=15.0, w_max=100.0):
        self.rho, self.l1, self.l2, self.delta, self.alpha, self.p, self.w_max = rho, l1, l2, delta, alpha, p, w_max
        self.w = np.zeros(n)
        self.prev_qd = None
        self.prev_v = np.zeros(n)

    def step(self, q, qd, q_d, qd_d, qdd_d, dt):
        e, ed = q - q_d, qd - qd_d
        h_hat = np.zeros_like(q) if self.prev_qd is None else (qd - self.prev_qd) / dt - self.prev_v
        s = self.rho * e + ed
        Q = reaching(s, self.delta, self.alpha, self.p)
        self.w = np.clip(self.w - dt * (self.l2 / Q) * np.sign(s), -self.w_max, self.w_max)
        v = qdd_d - self.rho * ed - h_hat - (self.l1 / Q) * np.sqrt(np.abs(s)) * np.sign(s) + self.w
        self.prev_qd, self.prev_v = qd, v
        return v


def test_mstfltdc_model_free_matches_numpy_for_every_joint_count():
    for n in COUNTS:
        rng = np.random.default_rng(n)
        m_bar = rng.uniform(0.1, 2.0, n)
        # The law as published (no rate limit, no supervision over time), as NumpyMstfl.
        ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(n=n), mstfl.ConstantInertia(m_bar), mstfl.Config.law_only())
        assert ctl.n == n and ctl.gains.n == n
        ref = NumpyMstfl(n)
        for k in range(15):
            x = [0.3 * rng.standard_normal(n) for _ in range(5)]
            tau = ctl.step(*x, 0.001)
            v = ref.step(*x, 0.001)
            np.testing.assert_allclose(tau, m_bar * v, rtol=1e-12, atol=1e-12, err_msg=f"n={n} step {k}")
            np.testing.assert_allclose(ctl.last_output.v, v, rtol=1e-12, atol=1e-12)


def test_mstfltdc_rnea_nominal_is_pinocchio_rnea_of_v(chain):
    n, m, pm, pd = chain
    ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(n=n), mstfl.RneaNominal(m), mstfl.Config.law_only())
    rng = np.random.default_rng(1)
    for _ in range(5):
        q, qd = rng.uniform(-1, 1, n), rng.standard_normal(n)
        out = ctl.step_terms(q, qd, q + 0.01, np.zeros(n), np.zeros(n))
        np.testing.assert_allclose(out.tau, pin.rnea(pm, pd, q, qd, out.v), rtol=1e-9, atol=1e-9)


def test_all_five_controllers_and_both_nominals(chain):
    n, m, pm, pd = chain
    z = np.zeros(n)
    q = np.linspace(-0.5, 0.5, n)
    nominals = [mstfl.ConstantInertia(1.0, n=n), mstfl.RneaNominal(m)]
    makes = [
        lambda nom: mstfl.Mstfltdc(mstfl.MstflGains.uniform(3.2, 10, 2, 0.5, 0.5, 15, n=n), nom),
        lambda nom: mstfl.Stsmc(mstfl.StsmcGains.paper(n=n), nom),
        lambda nom: mstfl.Tdc(mstfl.PdGains(n=n), nom),
        lambda nom: mstfl.Ctc(mstfl.PdGains.critically_damped(20.0, n=n), nom),
        lambda nom: mstfl.Pid(mstfl.PidGains(200.0, np.full(n, 100.0), 10.0), nom),
    ]
    for make in makes:
        for nom in nominals:
            ctl = make(nom)
            tau = ctl.step(q, z, q + 0.05, z, z)
            assert tau.shape == (n,) and np.all(np.isfinite(tau)), ctl.name
            assert ctl.step_terms(q, z, q + 0.05, z, z).n == n
    # CTC with the RNEA nominal at rest on the reference: Pinocchio's gravity torque (the law
    # alone: the default torque-rate limit would ramp the first torque in from zero).
    ctc = mstfl.Ctc(mstfl.PdGains(n=n), mstfl.RneaNominal(m), mstfl.Config.law_only())
    np.testing.assert_allclose(ctc.step(q, z, q, z, z), pin.computeGeneralizedGravity(pm, pd, q), atol=1e-9)
    # PID: τ = −K_p e − K_d ė (+ K_i term) + G₀(q) with the nominal's gravity.
    pid = mstfl.Pid(mstfl.PidGains(200.0, 0.0, 10.0, n=n), mstfl.RneaNominal(m), mstfl.Config.law_only())
    e = np.full(n, 0.01)
    np.testing.assert_allclose(pid.step(q + e, z, q, z, z), -200.0 * e + pin.computeGeneralizedGravity(pm, pd, q + e), atol=1e-9)


def test_tde_condition_for_four_joints():
    xml, tip = chain_urdf(4, seed=4)
    m = mstfl.Model.from_urdf_str(xml, "base_link", tip)
    tde = mstfl.TdeCondition(mstfl.model_free_m_bar(m, q=np.zeros(4)))
    assert tde.n == 4
    for q in np.random.default_rng(0).uniform(-1, 1, (10, 4)):
        assert tde.observe(mstfl.crba(m, q))
    lo, hi = tde.mu_range()
    assert tde.radius(1.0) == pytest.approx(max(abs(1 - lo), abs(1 - hi)))
    with pytest.raises(mstfl.ArrayError, match=r"^mass: expected shape \(4, 4\)"):
        tde.observe(np.eye(7))
    # Without q: the robot's own configuration (the middle of its limits), for any joint count.
    np.testing.assert_allclose(mstfl.model_free_m_bar(m), np.diag(mstfl.crba(m, m.default_configuration)), rtol=1e-14)
    with pytest.raises(mstfl.ArrayError, match=r"^q: "):
        mstfl.model_free_m_bar(m, q=np.zeros(3))


# ----------------------------------------------------------------- shapes and counts


def test_joint_count_comes_from_the_arrays_or_n():
    assert mstfl.MstflGains(3.2, np.full(4, 10.0), 2, 0.5, 0.5, 15).n == 4
    assert mstfl.MstflGains(3.2, 10, 2, 0.5, 0.5, 15).n == 7  # numbers only: SREx's 7
    assert mstfl.MstflGains(3.2, 10, 2, 0.5, 0.5, 15, n=12).lambda1.shape == (12,)
    assert mstfl.Limits(tau_max=[1.0, 2.0]).n == 2
    assert mstfl.Limits(n=3).q_max.shape == (3,)
    assert mstfl.PdGains(kp=np.ones(5)).kd.shape == (5,)
    with pytest.raises(mstfl.ArrayError, match=r"^lambda2: expected a number or shape \(4,\) \(the joint count of lambda1\), got shape \(3,\)"):
        mstfl.MstflGains(3.2, np.ones(4), np.ones(3), 0.5, 0.5, 15)
    with pytest.raises(mstfl.ArrayError, match=r"^rho: expected a number or shape \(5,\) \(the joint count of n\)"):
        mstfl.StsmcGains(np.ones(4), 1, 1, n=5)
    for bad in (0, 17):
        with pytest.raises(mstfl.ArrayError, match=r"compiled for 1 to 16 joints"):
            mstfl.MstflGains.paper(n=bad)
    with pytest.raises(mstfl.ArrayError, match=r"^p: expected a number or a float array-like of shape \(N,\), got shape \(2, 2\)"):
        mstfl.MstflGains(1, 1, 1, 0.5, 0.5, np.ones((2, 2)))


def test_mismatched_parts_name_the_argument():
    g4 = mstfl.MstflGains.paper(n=4)
    with pytest.raises(mstfl.ArrayError, match=r"^nominal: has 7 joints, expected 4"):
        mstfl.Mstfltdc(g4, mstfl.RneaNominal(mstfl.srex()))
    with pytest.raises(mstfl.ArrayError, match=r"^config.limits: has 7 joints, expected 4"):
        mstfl.Mstfltdc(g4, mstfl.ConstantInertia(1.0, n=4), mstfl.Config(limits=mstfl.Limits(tau_max=1.0)))
    ctl = mstfl.Mstfltdc(g4, mstfl.ConstantInertia(1.0, n=4), mstfl.Config(limits=mstfl.Limits(tau_max=0.5, n=4)))
    assert np.all(np.abs(ctl.step(np.zeros(4), np.zeros(4), np.ones(4), np.zeros(4), np.zeros(4))) <= 0.5)
    with pytest.raises(mstfl.ArrayError, match=r"^qd_d: expected shape \(4,\), got shape \(7,\)"):
        ctl.step(np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(7), np.zeros(4))
    with pytest.raises(mstfl.ArrayError, match=r"^gains: has 4 joints, expected 7"):
        mstfl.ControllerSpec.mstfltdc(g4)


@pytest.mark.parametrize("n", [1, 7, 16])
def test_out_writes_in_place_and_equals_the_returned_torque(n):
    make = lambda: mstfl.Tdc(mstfl.PdGains(n=n), mstfl.ConstantInertia(np.linspace(0.5, 1.5, n)))  # noqa: E731
    a, b = make(), make()
    out = np.full(n, np.nan)
    rng = np.random.default_rng(n)
    for _ in range(5):
        x = [rng.standard_normal(n) for _ in range(5)]
        r = a.step(*x, out=out)
        assert r is out
        np.testing.assert_array_equal(out, b.step(*x))


@pytest.mark.parametrize(
    "bad",
    [np.zeros(7, dtype=np.float32), np.zeros(6), np.zeros(14)[::2], np.zeros((7, 1)), [0.0] * 7, "read-only"],
)
def test_bad_out_is_an_array_error_before_the_step(bad):
    ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(1.0))
    if isinstance(bad, str):
        bad = np.zeros(7)
        bad.flags.writeable = False
    z = np.zeros(7)
    with pytest.raises(mstfl.ArrayError, match=r"^out: expected a writeable C-contiguous float64 ndarray of shape \(7,\)"):
        ctl.step(z, z, z, z, z, out=bad)
    assert ctl.last_output is None  # the controller did not step


def test_fast_path_reads_strided_and_big_endian_arrays_correctly():
    # The law alone: with the default rate limit every step would ramp further from zero.
    ctl_a = mstfl.Ctc(mstfl.PdGains(), mstfl.ConstantInertia(1.0), mstfl.Config.law_only())
    ctl_b = mstfl.Ctc(mstfl.PdGains(), mstfl.ConstantInertia(1.0), mstfl.Config.law_only())
    q = np.linspace(-1, 1, 7)
    strided = np.repeat(q, 3)[::3]
    reversed_ = q[::-1].copy()[::-1]
    big = q.astype(">f8")
    z = np.zeros(7)
    want = ctl_a.step(q, z, z, z, z)
    for x in (strided, reversed_, big):
        np.testing.assert_array_equal(ctl_b.step(x, z, z, z, z), want)


def test_names_default_configuration_and_recommended_m_bar():
    """Names come from the URDF; the M̄ helpers evaluate at the robot's own configuration (the
    middle of its limits) and the recommended scale minimises the TDE spectral radius."""
    srex = mstfl.srex()
    assert srex.joint_names == [f"joint{i}" for i in range(1, 8)] and srex.link_names == [f"link{i}" for i in range(1, 8)]
    back = mstfl.Model.from_urdf_str(srex.to_urdf_string(), "base_link", "tool")
    assert back.joint_names == srex.joint_names
    q0 = 0.5 * (srex.q_min + srex.q_max)
    np.testing.assert_array_equal(srex.default_configuration, q0)
    np.testing.assert_allclose(mstfl.model_free_m_bar(srex), np.diag(mstfl.crba(srex, q0)), rtol=1e-14)
    np.testing.assert_allclose(mstfl.model_free_m_bar(srex, 2.0, q=mstfl.srex_home()), 2.0 * np.diag(mstfl.crba(srex, mstfl.srex_home())), rtol=1e-14)
    rec = mstfl.recommended_m_bar(srex, samples=32, seed=3)
    np.testing.assert_array_equal(rec["m_bar"], mstfl.recommended_m_bar(srex, samples=32, seed=3)["m_bar"])  # seeded
    np.testing.assert_allclose(rec["m_bar"], rec["scale"] * rec["diagonal"], rtol=1e-14)
    np.testing.assert_allclose(rec["diagonal"], np.diag(mstfl.crba(srex, q0)), rtol=1e-14)
    # Independent check at the evaluation configuration: rho(I - M^-1 M_bar) by numpy.
    M = mstfl.crba(srex, q0)
    rho = lambda k: max(abs(np.linalg.eigvals(np.eye(7) - np.linalg.solve(M, k * np.diag(rec["diagonal"])))))
    assert rho(rec["scale"]) <= rec["radius"] + 1e-12 < 1.0
    assert rho(rec["scale"]) <= rho(1.0) + 1e-12 and rec["radius"] <= rec["radius_at_unit_scale"] + 1e-12
    with pytest.raises(mstfl.ModelError, match="samples"):
        mstfl.recommended_m_bar(srex, samples=0)
    with pytest.raises(mstfl.ModelError, match="scale"):
        mstfl.model_free_m_bar(srex, float("nan"))


def _packed_pair_makers(n):
    nom = lambda: mstfl.ConstantInertia(np.linspace(0.5, 1.5, n))  # noqa: E731
    return [
        lambda: mstfl.Mstfltdc(mstfl.MstflGains.uniform(3.2, 10, 2, 0.5, 0.5, 15, n=n), nom()),
        lambda: mstfl.Stsmc(mstfl.StsmcGains.paper(n=n), nom()),
        lambda: mstfl.Tdc(mstfl.PdGains(n=n), nom()),
        lambda: mstfl.Ctc(mstfl.PdGains.critically_damped(20.0, n=n), mstfl.RneaNominal(mstfl.Model.from_urdf_str(_chain(n), "base", "tip"))),
        lambda: mstfl.Pid(mstfl.PidGains(200.0, np.full(n, 100.0), 10.0), nom()),
    ]


def _chain(n):
    links = ['<link name="base"/>']
    joints = []
    for i in range(n):
        links.append(f'<link name="l{i}"><inertial><origin xyz="0 0 0.05"/><mass value="1.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>')
        parent = "base" if i == 0 else f"l{i - 1}"
        joints.append(f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/><origin xyz="0 0 0.1"/><axis xyz="0 {i % 2} {1 - i % 2}"/><limit lower="-3" upper="3" effort="50" velocity="3"/></joint>')
    links.append('<link name="tip"/>')
    joints.append(f'<joint name="jtip" type="fixed"><parent link="l{n - 1}"/><child link="tip"/></joint>')
    return '<robot name="c">' + "".join(links + joints) + "</robot>"


def _same_fault(a, b):
    assert (a.signal, a.argument, a.joint, a.kind, str(a)) == (b.signal, b.argument, b.joint, b.kind, str(b))
    np.testing.assert_array_equal(a.tau, b.tau)


@pytest.mark.parametrize("n", [1, 7, 16])
@pytest.mark.parametrize("which", range(5))
def test_step_packed_is_bit_identical_to_step_with_the_same_faults(n, which):
    make = _packed_pair_makers(n)[which]
    a, b = make(), make()
    rng = np.random.default_rng(100 * n + which)
    out_a, out_b = np.full(n, np.nan), np.full(n, np.nan)
    dt = mstfl.PAPER_SAMPLE_PERIOD_S
    q = 0.1 * rng.standard_normal(n)
    fault_at, row = 25, int(rng.integers(5))
    for k in range(60):
        q = q + dt * rng.standard_normal(n)
        x = np.stack([q, rng.standard_normal(n), q + 0.01 * rng.standard_normal(n), rng.standard_normal(n), rng.standard_normal(n)])
        if k == fault_at:
            x[row, int(rng.integers(n))] = np.nan
        step_dt = dt * (1.0 + 0.1 * rng.uniform(-1, 1))
        ra = rb = None
        try:
            ra = a.step(*x, step_dt, out=out_a)
        except mstfl.ControllerFault as e:
            ra = e
        try:
            rb = b.step_packed(x, step_dt, out_b)
        except mstfl.ControllerFault as e:
            rb = e
        if isinstance(ra, mstfl.ControllerFault):
            assert isinstance(rb, mstfl.ControllerFault), k
            _same_fault(ra, rb)
            assert k >= fault_at
            assert b.last_output is None
        else:
            assert rb is out_b and ra is out_a
            assert out_a.tobytes() == out_b.tobytes(), k
            assert a.last_output.as_dict().keys() == b.last_output.as_dict().keys()
            for key, v in a.last_output.as_dict().items():
                assert v.tobytes() == b.last_output.as_dict()[key].tobytes(), (k, key)
        if k == fault_at:
            assert isinstance(rb, mstfl.ControllerFault) and rb.argument == ["q", "qd", "q_d", "qd_d", "qdd_d"][row]
        if k == fault_at + 5:
            assert b.fault is not None and a.fault.kind == b.fault.kind and a.fault.joint == b.fault.joint
            a.reset()
            b.reset()
    assert a.fault is None and b.fault is None


def test_step_packed_latches_like_step():
    ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(1.0))
    out = np.zeros(7)
    x = np.zeros((5, 7))
    x[1, 4] = np.inf
    with pytest.raises(mstfl.ControllerFault) as ei:
        ctl.step_packed(x, 1e-3, out)
    assert (ei.value.signal, ei.value.argument, ei.value.joint, ei.value.kind) == ("velocity", "qd", 4, "non_finite")
    with pytest.raises(mstfl.ControllerFault) as again:
        ctl.step_packed(np.zeros((5, 7)), 1e-3, out)
    assert again.value.kind == "latched"
    with pytest.raises(mstfl.ControllerFault, match="latched|latch"):
        ctl.step(*np.zeros((5, 7)))
    ctl.reset()
    assert ctl.step_packed(np.zeros((5, 7)), 1e-3, out) is out


@pytest.mark.parametrize(
    "bad",
    [
        [[0.0] * 7] * 5,
        np.zeros((5, 7), dtype=np.float32),
        np.zeros((5, 7), dtype=">f8"),
        np.zeros((7, 5)).T,
        np.zeros((5, 14))[:, ::2],
        np.zeros((5, 6)),
        np.zeros((4, 7)),
        np.zeros(35),
        np.zeros((5, 7, 1)),
    ],
)
def test_bad_packed_x_is_an_array_error_before_the_step(bad):
    ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(1.0))
    with pytest.raises(mstfl.ArrayError, match=r"^x: expected a C-contiguous float64 ndarray of shape \(5, 7\)"):
        ctl.step_packed(bad, 1e-3, np.zeros(7))
    assert ctl.last_output is None


@pytest.mark.parametrize("bad", [np.zeros(7, dtype=np.float32), np.zeros(6), np.zeros(14)[::2], None, "read-only"])
def test_bad_packed_out_is_an_array_error_before_the_step(bad):
    ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(1.0))
    if isinstance(bad, str):
        bad = np.zeros(7)
        bad.flags.writeable = False
    with pytest.raises(mstfl.ArrayError, match=r"^out: expected a writeable C-contiguous float64 ndarray of shape \(7,\)"):
        ctl.step_packed(np.zeros((5, 7)), 1e-3, bad)
    assert ctl.last_output is None


def _unaligned_copy(x):
    """`x` (float64, C order) copied into an array whose data is not 8-byte aligned (numpy
    allows it: `frombuffer` at an odd offset)."""
    buf = bytearray(x.nbytes + 1)
    u = np.frombuffer(buf, dtype=np.float64, offset=1, count=x.size).reshape(x.shape)
    u[...] = x
    assert not u.flags.aligned and u.flags.c_contiguous and u.flags.writeable
    return u


@pytest.mark.parametrize("which", range(5))
def test_step_packed_on_an_unaligned_x_is_the_aligned_result(which):
    # An aligned x is read in place, an unaligned one copied first: both give the same bits.
    make = _packed_pair_makers(7)[which]
    a, b = make(), make()
    rng = np.random.default_rng(which)
    out_a, out_b = np.empty(7), np.empty(7)
    dt = mstfl.PAPER_SAMPLE_PERIOD_S
    q = 0.1 * rng.standard_normal(7)
    for k in range(20):
        q = q + dt * rng.standard_normal(7)
        x = np.stack([q, rng.standard_normal(7), q + 0.01 * rng.standard_normal(7), rng.standard_normal(7), rng.standard_normal(7)])
        assert a.step_packed(x, dt, out_a) is out_a
        assert b.step_packed(_unaligned_copy(x), dt, out_b) is out_b
        assert out_a.tobytes() == out_b.tobytes(), k


@pytest.mark.parametrize("cls", ["Mstfltdc", "Stsmc", "Tdc", "Ctc", "Pid"])
def test_step_packed_signature_arguments_and_dt(cls):
    import inspect

    ctl = _packed_pair_makers(7)[["Mstfltdc", "Stsmc", "Tdc", "Ctc", "Pid"].index(cls)]()
    assert str(inspect.signature(ctl.step_packed)) == "(x, dt, out, /)"
    assert getattr(mstfl, cls).step_packed.__doc__.startswith("One control step on packed inputs")
    x, out = np.zeros((5, 7)), np.zeros(7)
    for args in [(), (x,), (x, 1e-3), (x, 1e-3, out, None)]:
        with pytest.raises(TypeError, match=rf"^{cls}\.step_packed\(\) takes exactly 3 positional arguments \(x, dt, out\) \({len(args)} given\)$"):
            ctl.step_packed(*args)
    with pytest.raises(TypeError, match="keyword"):
        ctl.step_packed(x, 1e-3, out=out)
    for bad in ["1e-3", None, [1e-3]]:
        with pytest.raises(TypeError, match=r"^argument 'dt': must be real number") as ei:
            ctl.step_packed(x, bad, out)
        assert isinstance(ei.value.__cause__, TypeError)
    assert ctl.last_output is None  # nothing above reached the step
    # dt as a numpy float (float64 or float32: PyFloat_AsDouble through __float__).
    ref = _packed_pair_makers(7)[["Mstfltdc", "Stsmc", "Tdc", "Ctc", "Pid"].index(cls)]()
    for dt in (np.float64(1e-3), np.float32(1e-3)):
        assert ctl.step_packed(x, dt, out) is out
        np.testing.assert_array_equal(out, ref.step(*x, float(dt)))
    # A method of one class does not apply to another's instance (CPython's descriptor check).
    other = mstfl.Tdc if cls != "Tdc" else mstfl.Ctc
    with pytest.raises(TypeError, match="doesn't apply"):
        other.step_packed(ctl, x, 1e-3, out)


def test_step_packed_is_positional_only_and_out_may_alias_x():
    ctl = mstfl.Tdc(mstfl.PdGains(), mstfl.ConstantInertia(1.0), mstfl.Config.law_only())
    ref = mstfl.Tdc(mstfl.PdGains(), mstfl.ConstantInertia(1.0), mstfl.Config.law_only())
    with pytest.raises(TypeError):
        ctl.step_packed(x=np.zeros((5, 7)), dt=1e-3, out=np.zeros(7))
    x = np.zeros((5, 7))
    x[2] = np.linspace(-1, 1, 7)
    want = ref.step(*x.copy(), 1e-3)
    r = ctl.step_packed(x, 1e-3, x[4])  # out is row qdd_d of x: read before written
    assert r.base is x
    np.testing.assert_array_equal(x[4], want)
