"""Plant profiles from Python (srex-sim `Profile`, `RunConfig::srex`, `DriveConfig`, `HumanConfig`,
`Timing`): the srex profile runs and matches the CLI, every new field's bad value is a
ConfigError naming the Rust path, and the ideal profile is unchanged."""

import json
import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import mstfl

SHORT = 0.5  # s: ends inside the 1 s transient, so the run is "not judged"
JUDGED = 2.5  # s: long enough for the stability verdict
REPO = Path(__file__).resolve().parents[2]


def srex_cfg(seed=1, **kw):
    c = mstfl.RunConfig.srex(mstfl.Subject.A, mstfl.ControllerSpec.mstfltdc(), seed=seed)
    kw.setdefault("duration_s", SHORT)
    kw.setdefault("plant", mstfl.PlantKind.Analytic)
    return c.replace(**kw)


@pytest.fixture(scope="module")
def srex_result():
    return mstfl.simulate(srex_cfg())


def test_profiles_and_constructors():
    assert mstfl.PROFILES == ("ideal", "srex")
    ideal = mstfl.RunConfig()
    assert ideal.profile == "ideal" and ideal.drive is None and ideal.human is None
    assert ideal.timing == mstfl.Timing() == mstfl.Timing.ideal() and ideal.initial_offset_rad == 0.0
    assert mstfl.RunConfig.for_profile("ideal") == ideal == mstfl.RunConfig.paper()
    s = mstfl.RunConfig.srex()
    assert s.profile == "srex" and mstfl.RunConfig.for_profile("SREX") == s
    assert s.drive == mstfl.DriveConfig.srex() == mstfl.DriveConfig() and s.human == mstfl.HumanConfig.srex() == mstfl.HumanConfig()
    assert s.timing == mstfl.Timing.srex() and s.timing.actuation_delay_samples == 1 and s.timing.jitter_s == pytest.approx(10e-6)
    assert s.initial_offset_rad == pytest.approx(np.deg2rad(5.0)) and s.substeps == 25
    assert s.sensor.counts_per_rev == 200_000 and s.friction == mstfl.Friction.none()
    assert s.truth.armature == mstfl.DriveConfig.srex_armature() == [0.26] * 4 + [0.126] * 3
    # The physics engine does not change the profile; any plant-side change makes it custom.
    assert s.replace(plant=mstfl.PlantKind.Analytic).profile == "srex"
    assert s.replace(timing=mstfl.Timing(actuation_delay_samples=0, jitter_s=0.0)).profile == "custom"
    assert s.replace(drive=None).profile == "custom" and s.replace(initial_offset_rad=0.0).profile == "custom"
    assert ideal.replace(human=mstfl.HumanConfig.srex()).profile == "custom"
    # The subject is not plant-side for the profile, and replacing it keeps the sheet's armature.
    b = s.replace(truth=s.truth.replace(subject=mstfl.Subject.B))
    assert b.profile == "srex" and b.truth.armature == s.truth.armature
    with pytest.raises(mstfl.ConfigError) as ei:
        mstfl.RunConfig.for_profile("bogus")
    assert ei.value.field == "profile" and "bogus" in str(ei.value) and isinstance(ei.value, ValueError)
    assert "profile=srex" in repr(s)


def test_nested_classes_are_frozen_values():
    d = mstfl.DriveConfig.srex()
    assert d.gear_ratio == [100.0] * 7 and d.torque_constant == [0.0404] * 4 + [0.0516] * 3 and d.encoder_on_motor is True
    assert d.stiffness == mstfl.Stiffness() and d.friction == mstfl.StribeckFriction()
    assert d.stiffness.k1 == [1.0e4] * 4 + [0.47e4] * 3 and d.friction.breakaway == [3.3] * 4 + [1.8] * 3
    d2 = d.replace(stiffness=d.stiffness.replace(k1=np.full(7, 2e4)), voltage_max_v=48.0)
    assert d2.stiffness.k1 == [2e4] * 7 and d2.voltage_max_v == 48.0 and d.voltage_max_v == 23.5 and d2 != d
    assert set(d.as_dict()) == {
        "gear_ratio", "torque_constant", "torque_constant_error", "back_emf_constant", "resistance_ohm", "current_lag_s", "current_peak_a",
        "voltage_max_v", "ripple", "ripple_per_motor_rev", "cogging_motor_nm", "stiffness", "lost_motion_rad", "damping_ratio", "friction",
        "encoder_on_motor",
    }  # fmt: skip
    assert mstfl.DriveConfig(**d.as_dict()) == d
    h = mstfl.HumanConfig.srex()
    assert h.cuff_stiffness == [99.0, 99.0, 2.0, 69.0, 2.0, 28.0, 28.0] and h.tremor is None and h.spasticity is None
    h2 = h.replace(tremor=mstfl.Tremor.pathological(), spasticity=mstfl.Spasticity.elbow())
    assert h2.tremor == mstfl.Tremor() and h2.tremor.amplitude == [0, 0, 0, 0.5, 0.2, 0.3, 0.3] and h2.spasticity == mstfl.Spasticity()
    assert h2.spasticity.joint == 3 and h2.spasticity.stretch_sign == -1.0 and mstfl.Tremor.physiological().freq_hz == 8.0
    assert mstfl.HumanConfig(**h2.as_dict()) == h2 and h2.replace(tremor=None).tremor is None
    t = mstfl.Timing.srex()
    assert t.as_dict() == {"actuation_delay_samples": 1, "jitter_s": 1e-5} and t.replace(jitter_s=0.0).jitter_s == 0.0
    for obj in (d, d.stiffness, d.friction, h2, h2.tremor, h2.spasticity, t):
        name = type(obj).__name__
        assert repr(obj).startswith(name + "(")
        with pytest.raises(TypeError):
            obj.replace(nonsense=1)
        with pytest.raises(AttributeError):
            setattr(obj, next(iter(obj.as_dict())), 1.0)  # frozen: replace and assign back
    c = mstfl.RunConfig()
    c.drive = d2
    c.human = h2
    c.timing = t
    c.initial_offset_rad = 0.01
    assert (c.drive, c.human, c.timing, c.initial_offset_rad) == (d2, h2, t, 0.01)
    c.drive = None
    assert c.drive is None


def test_conversion_errors_name_the_argument():
    with pytest.raises(mstfl.ArrayError, match="k1"):
        mstfl.Stiffness(k1=np.zeros(3))
    with pytest.raises(mstfl.ArrayError, match="cuff_stiffness"):
        mstfl.HumanConfig(cuff_stiffness=[[1.0] * 7])
    with pytest.raises(mstfl.ArrayError, match="gear_ratio"):
        mstfl.DriveConfig(gear_ratio="fast")
    with pytest.raises(ValueError, match="actuation_delay_samples"):
        mstfl.Timing(actuation_delay_samples=-1)
    with pytest.raises(TypeError, match="actuation_delay_samples"):
        mstfl.Timing(actuation_delay_samples=1.5)
    with pytest.raises(ValueError, match="joint"):
        mstfl.Spasticity(joint=-3)
    with pytest.raises(TypeError, match="jitter_s"):
        mstfl.Timing(jitter_s="x")
    with pytest.raises(TypeError):
        mstfl.DriveConfig(stiffness=mstfl.StribeckFriction())
    with pytest.raises(TypeError):
        mstfl.RunConfig().drive = mstfl.HumanConfig()
    with pytest.raises(TypeError, match="unknown attribute"):
        mstfl.RunConfig().replace(profile="srex")  # read-only, not a field
    with pytest.raises(AttributeError):
        mstfl.RunConfig().profile = "srex"


def _drive(**kw):
    return lambda c: c.replace(drive=c.drive.replace(**kw))


def _stiff(**kw):
    return lambda c: c.replace(drive=c.drive.replace(stiffness=c.drive.stiffness.replace(**kw)))


def _fric(**kw):
    return lambda c: c.replace(drive=c.drive.replace(friction=c.drive.friction.replace(**kw)))


def _human(**kw):
    return lambda c: c.replace(human=c.human.replace(**kw))


NAN = float("nan")
K1_BAD = [1e4, 1e4, 1e4, 0.0, 1e4, 1e4, 1e4]
# (Rust path of the field, how to break it): srex-sim's RunConfig::validate names each.
BAD_FIELDS = [
    ("drive.gear_ratio[0]", _drive(gear_ratio=0.0)),
    ("drive.torque_constant[6]", _drive(torque_constant=[0.04] * 6 + [NAN])),
    ("drive.torque_constant_error", _drive(torque_constant_error=0.9)),
    ("drive.back_emf_constant[0]", _drive(back_emf_constant=-1.0)),
    ("drive.resistance_ohm[0]", _drive(resistance_ohm=0.0)),
    ("drive.current_lag_s", _drive(current_lag_s=NAN)),
    ("drive.current_peak_a[0]", _drive(current_peak_a=-15.0)),
    ("drive.voltage_max_v", _drive(voltage_max_v=NAN)),
    ("drive.ripple", _drive(ripple=2.0)),
    ("drive.ripple_per_motor_rev", _drive(ripple_per_motor_rev=-1.0)),
    ("drive.cogging_motor_nm[0]", _drive(cogging_motor_nm=NAN)),
    ("drive.stiffness.k1[3]", _stiff(k1=K1_BAD)),
    ("drive.stiffness.k2[0]", _stiff(k2=float("inf"))),
    ("drive.stiffness.t1[0]", _stiff(t1=-1.0)),
    ("drive.stiffness.t2[0]", _stiff(t1=5.0, t2=1.0)),
    ("drive.lost_motion_rad", _drive(lost_motion_rad=1.0)),
    ("drive.damping_ratio", _drive(damping_ratio=-0.1)),
    ("drive.friction.coulomb[5]", _fric(coulomb=[2.3] * 4 + [1.26, 5.0, 1.26])),
    ("drive.friction.breakaway[0]", _fric(breakaway=NAN)),
    ("drive.friction.stribeck_velocity", _fric(stribeck_velocity=0.0)),
    ("drive.friction.viscous[0]", _fric(viscous=-1.0)),
    ("substeps", lambda c: c.replace(substeps=4)),  # a compliant drive needs substeps of at most 100 µs
    ("human.cuff_stiffness[2]", _human(cuff_stiffness=[99.0, 99.0, 0.0, 69.0, 2.0, 28.0, 28.0])),
    ("human.cuff_damping_ratio", _human(cuff_damping_ratio=NAN)),
    ("human.passive_stiffness[0]", _human(passive_stiffness=-5.0)),
    ("human.passive_damping[0]", _human(passive_damping=NAN)),
    ("human.tremor.freq_hz", _human(tremor=mstfl.Tremor(freq_hz=-6.0))),
    ("human.tremor.amplitude[3]", _human(tremor=mstfl.Tremor(amplitude=[0, 0, 0, NAN, 0, 0, 0]))),
    ("human.tremor.modulation_depth", _human(tremor=mstfl.Tremor(modulation_depth=1.5))),
    ("human.tremor.modulation_hz", _human(tremor=mstfl.Tremor(modulation_hz=NAN))),
    ("human.spasticity.joint", _human(spasticity=mstfl.Spasticity(joint=7))),
    ("human.spasticity.stretch_sign", _human(spasticity=mstfl.Spasticity(stretch_sign=0.5))),
    ("human.spasticity.delay_s", _human(spasticity=mstfl.Spasticity(delay_s=-0.04))),
    ("human.spasticity.threshold_rad_s", _human(spasticity=mstfl.Spasticity(threshold_rad_s=NAN))),
    ("human.spasticity.gain", _human(spasticity=mstfl.Spasticity(gain=-2.0))),
    ("human.spasticity.activation_s", _human(spasticity=mstfl.Spasticity(activation_s=0.0))),
    ("human.spasticity.torque_max", _human(spasticity=mstfl.Spasticity(torque_max=NAN))),
    ("human", lambda c: c.replace(truth=c.truth.replace(subject=None))),  # the arm needs a subject
    ("timing.actuation_delay_samples", lambda c: c.replace(timing=mstfl.Timing(actuation_delay_samples=99))),
    ("timing.jitter_s", lambda c: c.replace(timing=mstfl.Timing(jitter_s=1.0))),
    ("timing.jitter_s", lambda c: c.replace(timing=mstfl.Timing(jitter_s=-1e-6))),
    ("initial_offset_rad", lambda c: c.replace(initial_offset_rad=np.deg2rad(90.0))),
    ("initial_offset_rad", lambda c: c.replace(initial_offset_rad=NAN)),
]


@pytest.mark.parametrize("field, make", BAD_FIELDS, ids=[f"{f}-{i}" for i, (f, _) in enumerate(BAD_FIELDS)])
def test_every_bad_profile_field_is_a_config_error_naming_it(field, make):
    good = srex_cfg()
    good.validate()
    bad = make(good)
    with pytest.raises(mstfl.ConfigError) as ei:
        bad.validate()
    assert ei.value.field == field and str(ei.value).startswith(field), str(ei.value)
    with pytest.raises(mstfl.ConfigError) as ei:
        mstfl.simulate(bad)
    assert ei.value.field == field
    with pytest.raises(mstfl.ConfigError) as ei:
        mstfl.simulate_many([good, bad])
    assert ei.value.field == f"configs[1].{field}"


def test_srex_runs_deterministically_and_reports_its_profile(srex_result):
    r = srex_result
    # SHORT ends inside the 1 s transient: the run is not judged, hence not called stable.
    assert len(r) == round(SHORT / mstfl.PAPER_SAMPLE_PERIOD_S) and not r.stable and r.fault is None
    assert any("not judged" in s for s in r.unstable_reasons), r.unstable_reasons
    md = r.metadata
    extra = md["extra"]
    assert md["plant"] == "analytic" and md["seed"] == 1
    assert extra["profile"] == "srex" and extra["drive"] is True and extra["arm_on_cuffs"] is True
    assert extra["actuation_delay_samples"] == 1 and extra["jitter_s"] == pytest.approx(1e-5) and extra["substeps"] == 25
    assert extra["initial_offset_rad"] == pytest.approx(np.deg2rad(5.0))
    # The 5° start offset is in the recording: the plant starts off the reference.
    np.testing.assert_allclose(r.error[0], np.deg2rad(5.0), atol=1e-9)
    again = mstfl.simulate(srex_cfg())
    np.testing.assert_array_equal(again.tau, r.tau)
    assert again.metrics.as_dict() == r.metrics.as_dict()
    other = mstfl.simulate(srex_cfg(seed=2))
    assert not np.array_equal(other.tau, r.tau), "the seed must reach the drive, arm and jitter draws"
    # The profile differs from the ideal plant on the same run.
    ideal = mstfl.simulate(mstfl.RunConfig(seed=1).replace(duration_s=SHORT, plant=mstfl.PlantKind.Analytic))
    assert ideal.metadata["extra"]["profile"] == "ideal" and ideal.metadata["extra"]["drive"] is False
    assert ideal.metrics.rms_error_rad != r.metrics.rms_error_rad


def _cli():
    """The `mstfl` binary: $MSTFL_CLI, else on PATH, else the newest cargo build (release or
    debug) in the target directory (an older release build left behind must not win)."""
    if os.environ.get("MSTFL_CLI"):
        return os.environ["MSTFL_CLI"]
    if shutil.which("mstfl"):
        return shutil.which("mstfl")
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    found = [target / p / "mstfl" for p in ("release", "debug") if (target / p / "mstfl").is_file() and os.access(target / p / "mstfl", os.X_OK)]
    newest = max(found, key=lambda p: p.stat().st_mtime, default=None)
    return None if newest is None else str(newest)


def _cli_json(text):
    """The CLI's --json, with its NaN, +inf and -inf (the strings "NaN", "Infinity", "-Infinity")
    as floats."""
    special = {"NaN": math.nan, "Infinity": math.inf, "-Infinity": -math.inf}

    def dec(v):
        if isinstance(v, str):
            return special.get(v, v)
        if isinstance(v, list):
            return [dec(x) for x in v]
        if isinstance(v, dict):
            return {k: dec(x) for k, x in v.items()}
        return v

    return dec(json.loads(text))


def _same_metrics(cli, as_dict):
    """Equal bit for bit, NaN equal to NaN (as_dict writes a NaN as None)."""

    def same(a, b):
        if isinstance(b, list):
            return isinstance(a, list) and len(a) == len(b) and all(map(same, a, b))
        if b is None:
            return isinstance(a, float) and math.isnan(a)
        return a == b

    return all(same(cli[k], v) for k, v in as_dict.items())


def test_srex_matches_the_cli(srex_result):
    cli = _cli()
    if cli is None:
        pytest.skip("no mstfl binary (set MSTFL_CLI, put it on PATH, or cargo build -p mstfl-cli)")
    proc = subprocess.run(
        [cli, "simulate", "--profile", "srex", "--plant", "analytic", "--duration", str(SHORT), "--seed", "1", "--json"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    got = _cli_json(proc.stdout)
    want = srex_result.metrics.as_dict()
    # Both print the shortest round-trip decimal of the same f64: equal bit for bit.
    assert _same_metrics(got, want), (got, want)
    assert got["controller"] == "MSTFLTDC" and got["stable"] is srex_result.stable is False and got["seed"] == 1


def test_speed_task():
    assert mstfl.TriangleTask(speed=1).duration == mstfl.TriangleTask().duration == pytest.approx(15.0)
    fast = mstfl.TriangleTask(speed=3)
    assert fast.duration == pytest.approx(15.0)
    # Three laps of 5 s: the reference is back at its first vertex after each lap.
    np.testing.assert_allclose(fast.cartesian(5.0), fast.cartesian(0.0), atol=1e-9)
    np.testing.assert_allclose(fast.cartesian(5.0 / 3.0), mstfl.TriangleTask().cartesian(5.0), atol=1e-9)
    for bad in (0, 11):
        with pytest.raises(mstfl.ConfigError) as ei:
            mstfl.TriangleTask(speed=bad)
        assert ei.value.field == "speed"
    with pytest.raises(ValueError, match="speed"):
        mstfl.TriangleTask(speed=2, lap_s=3.0)
    with pytest.raises(ValueError, match="speed"):
        mstfl.TriangleTask(speed=-1)
    r = mstfl.simulate(srex_cfg(duration_s=0.1), fast)
    assert r.fault is None and len(r) == 80 and any("not judged" in s for s in r.unstable_reasons)


def test_ideal_profile_default_results_are_unchanged():
    """The ideal profile (RunConfig() = RunConfig::paper) gives the reproduction's pinned 3 s
    numbers (srex-report tests/reproduce-3s-metrics.json, subject A, MSTFLTDC, seed 1, rapier)
    bit for bit: the new fields' defaults change nothing."""
    rows = json.loads((REPO / "crates/srex-report/tests/reproduce-3s-metrics.json").read_text())
    want = next(r for r in rows if r["subject"] == "A" and r["controller"] == "MSTFLTDC" and r["gains"] == "paper")
    r = mstfl.simulate(mstfl.RunConfig(mstfl.Subject.A, mstfl.ControllerSpec.mstfltdc(), seed=1).replace(duration_s=3.0))
    got = r.metrics.as_dict()
    assert {k: want[k] for k in got} == got
    assert r.metadata["extra"]["profile"] == "ideal"


def test_tde_fields_are_attributes_with_checked_values():
    c = mstfl.RunConfig.srex()
    assert (c.tde_delay_samples, c.tde_velocity) == (0, "sampled")  # eq. (17) as printed
    assert {"tde_delay_samples", "tde_velocity"} <= set(mstfl.RunConfig.__dict__)
    d = c.replace(tde_delay_samples=2, tde_velocity="position_difference")
    assert (d.tde_delay_samples, d.tde_velocity) == (2, "position_difference") and (c.tde_delay_samples, c.tde_velocity) == (0, "sampled")
    assert d != c and d.replace(tde_delay_samples=0, tde_velocity="sampled") == c
    d.validate()
    for bad in ("position difference", "Difference", "", 1):
        with pytest.raises(mstfl.ConfigError) as ei:
            c.replace(tde_velocity=bad)
        assert ei.value.field == "tde_velocity" and isinstance(ei.value, ValueError) and "position_difference" in str(ei.value)
    with pytest.raises(ValueError, match="tde_delay_samples"):
        c.replace(tde_delay_samples=-1)
    with pytest.raises(TypeError, match="tde_delay_samples"):
        c.tde_delay_samples = 1.0
    # The range is srex-sim's (mstfl-core's MAX_ACTUATION_DELAY), checked when the run starts.
    with pytest.raises(mstfl.ConfigError) as ei:
        c.replace(tde_delay_samples=1000).validate()
    assert ei.value.field == "tde_delay_samples"


def test_recommended_follows_the_plant():
    s = mstfl.RunConfig.srex(mstfl.Subject.A, mstfl.ControllerSpec.mstfltdc(), seed=1)
    r = s.recommended()
    # The srex plant: one sample of actuation delay and the encoder's backward difference.
    assert r.tde_delay_samples == 1 and r.tde_velocity == "position_difference" and r.tde_cutoff_hz == 0.0
    assert r.nominal.kind == "model_free" and 0.0 < r.nominal.scale < 1.0, r.nominal
    assert r.controller == s.controller and r.profile == "srex" and s.tde_delay_samples == 0  # a copy
    assert r.recommended() == r
    # Two samples of delay: the recommendation compensates them.
    r2 = s.replace(timing=s.timing.replace(actuation_delay_samples=2)).recommended()
    assert r2.tde_delay_samples == 2 and r2.nominal.scale != r.nominal.scale
    # The ideal plant has no delay: TDE stays unshifted, still paired with the encoder difference.
    ri = mstfl.RunConfig().recommended()
    assert ri.tde_delay_samples == 0 and ri.tde_velocity == "position_difference" and ri.nominal.kind == "model_free"
    # Past the simulator's (and mstfl-core's) largest delay, 8 periods, the plant is invalid:
    # the recommendation checks its input first and names the field.
    with pytest.raises(mstfl.ConfigError) as ei:
        s.replace(timing=mstfl.Timing(actuation_delay_samples=9)).recommended()
    assert ei.value.field == "timing.actuation_delay_samples"


def test_with_tuned_applies_the_published_setup():
    assert mstfl.TUNED_FAMILIES == ("MSTFLTDC", "MSTFLTDC tuned gains", "STSMC model-free", "STSMC RNEA", "TDC", "CTC", "PID")
    s = mstfl.RunConfig.srex(seed=3).replace(plant=mstfl.PlantKind.Analytic, duration_s=SHORT)
    t = s.with_tuned("TDC")
    assert t.controller.name == "TDC" and t.nominal == mstfl.NominalSpec.model_free(0.3)
    assert (t.tde_cutoff_hz, t.tde_delay_samples, t.tde_velocity) == (100.0, 1, "position_difference")
    np.testing.assert_allclose(t.controller.gains.kp, 1600.0)  # ω = 40 rad/s, critically damped
    np.testing.assert_allclose(t.controller.gains.kd, 80.0)
    # Only the controller side changes.
    assert t.profile == "srex" and (t.seed, t.plant, t.duration_s, t.timing) == (3, s.plant, SHORT, s.timing)
    st = s.with_tuned("STSMC RNEA")
    assert st.controller.name == "STSMC" and st.nominal == mstfl.NominalSpec.rnea() and st.tde_delay_samples == 0
    np.testing.assert_allclose([st.controller.gains.rho, st.controller.gains.lambda1, st.controller.gains.lambda2], [[20.0] * 7, [10.0] * 7, [100.0] * 7])
    m = s.with_tuned("MSTFLTDC tuned gains")
    assert m.controller.name == "MSTFLTDC" and m.controller.gains.rho[0] == 20.0 and m.controller.gains.p[0] == mstfl.MstflGains.paper().p[0]
    for family in mstfl.TUNED_FAMILIES:
        s.with_tuned(family).validate()
    for bad in ("tdc", "STSMC", "bogus"):
        with pytest.raises(ValueError, match="TDC") as ei:
            s.with_tuned(bad)
        assert repr(bad) in str(ei.value) or f'"{bad}"' in str(ei.value)


@pytest.fixture(scope="module")
def recommended_result():
    # Long enough to be judged (a run needs 1 s after the 1 s transient).
    return mstfl.simulate(srex_cfg(duration_s=JUDGED).recommended())


def test_recommended_srex_run_is_finite_and_matches_the_cli(recommended_result):
    m = recommended_result.metrics
    assert recommended_result.stable, recommended_result.unstable_reasons
    assert all(np.isfinite(v) for v in (m.rms_error_rad, m.rms_torque_nm, m.chattering_max_rel, m.max_error_rad))
    assert recommended_result.metadata["extra"]["tde_delay_samples"] == 1
    cli = _cli()
    if cli is None:
        pytest.skip("no mstfl binary (set MSTFL_CLI, put it on PATH, or cargo build -p mstfl-cli)")
    proc = subprocess.run(
        [cli, "simulate", "--profile", "srex", "--plant", "analytic", "--recommended", "--duration", str(JUDGED), "--seed", "1", "--json"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    got = _cli_json(proc.stdout)
    # The same recommendation and the same run: equal bit for bit.
    assert got["rms_error_rad"] == m.rms_error_rad
    assert _same_metrics(got, m.as_dict())
