"""Simulation bindings: result arrays, metrics, determinism, batch runs, MCAP read back with
the `mcap` package (NaN and infinities, and the log a killed `mstfl simulate` leaves), pandas,
and a short reproduction."""

import json
import os
import pathlib
import shutil
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import mstfl

SHORT = 0.25  # s


def cfg(controller=None, **kw):
    c = mstfl.RunConfig(mstfl.Subject.A, controller or mstfl.ControllerSpec.mstfltdc(), seed=2)
    kw.setdefault("duration_s", SHORT)
    return c.replace(**kw)


@pytest.fixture(scope="module")
def result():
    return mstfl.simulate(cfg())


def test_result_arrays_and_metrics(result):
    T = round(SHORT / mstfl.PAPER_SAMPLE_PERIOD_S)
    assert len(result) == T
    assert result.t.shape == (T,)
    for name in ("q", "qd", "q_meas", "qd_meas", "q_d", "qd_d", "qdd_d", "tau", "tau_ex", "error"):
        a = getattr(result, name)
        assert a.shape == (T, 7) and a.dtype == np.float64, name
    for name in ("x_d", "x", "cartesian_error"):
        assert getattr(result, name).shape == (T, 3)
    np.testing.assert_allclose(result.error, result.q - result.q_d)
    assert result.term_names == list(mstfl.TERM_NAMES)
    assert set(result.terms) == set(mstfl.TERM_NAMES)
    np.testing.assert_array_equal(result.term("tau_unsat"), result.terms["tau_unsat"])
    with pytest.raises(KeyError):
        result.term("nope")
    m = result.metrics
    # Metrics recomputed from the arrays (srex-sim metrics.rs definitions).
    e = result.error
    assert m.rms_error_rad == pytest.approx(np.sqrt(np.mean(np.sum(e**2, axis=1))), rel=1e-12)
    assert m.max_error_rad == pytest.approx(np.max(np.abs(e)), rel=1e-12)
    assert m.rms_torque_nm == pytest.approx(np.sqrt(np.mean(np.sum(result.tau**2, axis=1))), rel=1e-12)
    # as_dict holds every metric of srex-sim's Metrics (regression: the per-joint, steady-state
    # and oscillation metrics were added to Metrics without this list), each equal to its attribute.
    assert set(m.as_dict()) == {
        "rms_error_rad", "rms_error_cartesian_m", "max_error_rad", "rms_torque_nm", "chattering", "torque_tv_per_s",
        "chattering_max_nm", "chattering_max_rel", "chattering_per_joint_nm", "chattering_per_joint_rel", "torque_tv_per_joint_per_s",
        "saturation_fraction", "saturation_fraction_per_joint", "saturation_fraction_steady", "reaching_active_fraction",
        "settling_time_s", "rms_error_steady_rad", "max_error_steady_rad",
        "oscillation_amplitude_rad", "oscillation_period_s", "oscillation_periodicity",
    }  # fmt: skip
    # as_dict writes a NaN (no sample after the transient, no oscillation) as None.
    same = lambda a, b: a == b or (a is None and b != b)  # noqa: E731
    for k, v in m.as_dict().items():
        want = getattr(m, k)
        assert same(v, want) if not isinstance(want, list) else len(v) == len(want) and all(map(same, v, want)), k
    # SHORT ends inside the 1 s transient: not judged, hence not called stable.
    assert not result.stable and result.fault is None and any("not judged" in s for s in result.unstable_reasons)
    md = result.metadata
    assert md["controller"] == "MSTFLTDC" and md["subject"] == "A" and md["seed"] == 2


def test_deterministic_and_batch_matches_single(result):
    again = mstfl.simulate(cfg())
    np.testing.assert_array_equal(again.tau, result.tau)
    configs = [cfg(), cfg(mstfl.ControllerSpec.stsmc()), cfg(mstfl.ControllerSpec.pid(), plant=mstfl.PlantKind.Analytic)]
    batch = mstfl.simulate_many(configs, threads=2)
    assert [r.metadata["controller"] for r in batch] == ["MSTFLTDC", "STSMC", "PID"]
    np.testing.assert_array_equal(batch[0].tau, result.tau)
    np.testing.assert_array_equal(batch[1].tau, mstfl.simulate(configs[1]).tau)
    assert batch[2].metadata["plant"] == "analytic"
    assert mstfl.simulate_many([]) == []


def test_batch_releases_the_gil():
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.005)

    th = threading.Thread(target=ticker)
    th.start()
    t0 = time.perf_counter()
    mstfl.simulate_many([cfg().replace(duration_s=1.0)] * 2, threads=2)
    dt = time.perf_counter() - t0
    stop.set()
    th.join()
    # With the GIL held the ticker would be frozen for the whole batch.
    during = [t for t in ticks if t0 < t < t0 + dt]
    assert len(during) >= max(2, int(0.3 * dt / 0.005)), (len(during), dt)


def test_config_attributes_and_replace():
    c = mstfl.RunConfig()
    assert c.controller.name == "MSTFLTDC" and c.nominal.kind == "model_free" and c.plant == mstfl.PlantKind.Rapier
    assert c.sample_period_s == mstfl.PAPER_SAMPLE_PERIOD_S == 0.00125
    assert mstfl.RunConfig(controller=mstfl.ControllerSpec.ctc()).nominal.kind == "rnea"
    # Nested values, defaults from the Rust constructors.
    assert c.sensor == mstfl.SensorConfig() and c.sensor.counts_per_rev == 2**17 * 100 and c.sensor.velocity == "backward_difference"
    assert c.friction == mstfl.Friction() and c.disturbance == mstfl.DisturbanceConfig()
    assert c.truth.subject == mstfl.Subject.A and c.truth.error == mstfl.ParameterError() and c.truth.error.mass_rel == 0.2
    d = c.replace(
        sensor=c.sensor.replace(velocity_noise_std=0.01),
        disturbance=c.disturbance.replace(sine_amplitude=3.0),
        truth=c.truth.replace(subject=mstfl.Subject(1.9, 100.0)),
        seed=9,
    )
    assert d.sensor.velocity_noise_std == 0.01 and c.sensor.velocity_noise_std == 0.0
    assert d.disturbance.sine_amplitude == [3.0] * 7
    assert d.truth.subject.height_m == 1.9 and d.seed == 9 and d != c
    with pytest.raises(TypeError, match="unknown attribute"):
        c.replace(nonsense=1)
    with pytest.raises(TypeError):
        c.sensor.replace(nonsense=1)
    with pytest.raises(AttributeError):
        c.sensor.velocity_noise_std = 1.0  # frozen: replace and assign back
    with pytest.raises(mstfl.ArrayError, match="viscous"):
        mstfl.Friction(viscous=np.zeros(3))


# Every field with bad values: the simulator's validation (srex-sim RunConfig::validate) names
# the field, through Python, as a ConfigError (a ValueError), never a panic.
BAD_FIELDS = [
    ("nominal.scale", lambda c: c.replace(nominal=mstfl.NominalSpec.model_free(float("nan")))),
    ("nominal.scale", lambda c: c.replace(nominal=mstfl.NominalSpec.model_free(0.0))),
    ("nominal.scale", lambda c: c.replace(nominal=mstfl.NominalSpec.model_free(-1.0))),
    ("truth.error.mass_rel", lambda c: c.replace(truth=c.truth.replace(error=mstfl.ParameterError(mass_rel=5.0)))),
    ("truth.error.mass_rel", lambda c: c.replace(truth=c.truth.replace(error=mstfl.ParameterError(mass_rel=-0.1)))),
    ("truth.error.com_abs_m", lambda c: c.replace(truth=c.truth.replace(error=mstfl.ParameterError(com_abs_m=float("inf"))))),
    ("truth.error.inertia_rel", lambda c: c.replace(truth=c.truth.replace(error=mstfl.ParameterError(inertia_rel=1.0)))),
    ("truth.error.armature_rel", lambda c: c.replace(truth=c.truth.replace(error=mstfl.ParameterError(armature_rel=float("nan"))))),
    ("truth.params.subject.height_m", lambda c: c.replace(truth=c.truth.replace(subject=mstfl.Subject(9.0, 70.0)))),
    ("truth.params.subject.mass_kg", lambda c: c.replace(truth=c.truth.replace(subject=mstfl.Subject(1.7, 900.0)))),
    ("substeps", lambda c: c.replace(substeps=0)),
    ("substeps", lambda c: c.replace(substeps=10**6)),
    ("friction.viscous[0]", lambda c: c.replace(friction=mstfl.Friction(viscous=-1.0))),
    ("friction.coulomb[3]", lambda c: c.replace(friction=mstfl.Friction(coulomb=[0, 0, 0, float("nan"), 0, 0, 0]))),
    ("friction.epsilon", lambda c: c.replace(friction=mstfl.Friction(epsilon=0.0))),
    ("disturbance.sine_amplitude[0]", lambda c: c.replace(disturbance=mstfl.DisturbanceConfig(sine_amplitude=float("nan")))),
    ("disturbance.step_amplitude[0]", lambda c: c.replace(disturbance=mstfl.DisturbanceConfig(step_amplitude=-2.0))),
    ("disturbance.freq_hz[1]", lambda c: c.replace(disturbance=mstfl.DisturbanceConfig(freq_hz=(0.8, 0.2)))),
    ("disturbance.step_interval_s", lambda c: c.replace(disturbance=mstfl.DisturbanceConfig(step_interval_s=0.0))),
    ("disturbance.step_rise_s", lambda c: c.replace(disturbance=mstfl.DisturbanceConfig(step_rise_s=10.0))),
    ("disturbance.horizon_s", lambda c: c.replace(disturbance=mstfl.DisturbanceConfig(horizon_s=float("inf")))),
    ("sensor.velocity_noise_std", lambda c: c.replace(sensor=mstfl.SensorConfig(velocity_noise_std=float("nan")))),
    ("sensor.velocity_noise_std", lambda c: c.replace(sensor=mstfl.SensorConfig(velocity_noise_std=-1.0))),
    ("sensor.counts_per_rev", lambda c: c.replace(sensor=mstfl.SensorConfig(counts_per_rev=2**63))),
    ("tde_cutoff_hz", lambda c: c.replace(tde_cutoff_hz=float("nan"))),
    ("tde_cutoff_hz", lambda c: c.replace(tde_cutoff_hz=-1.0)),
    ("tde_cutoff_hz", lambda c: c.replace(tde_cutoff_hz=1e4)),
    ("sample_period_s", lambda c: c.replace(sample_period_s=0.0)),
    ("sample_period_s", lambda c: c.replace(sample_period_s=float("nan"))),
    ("sample_period_s", lambda c: c.replace(sample_period_s=1.0)),
    ("duration_s", lambda c: c.replace(duration_s=float("inf"))),
    ("duration_s", lambda c: c.replace(duration_s=-1.0)),
    ("duration_s", lambda c: c.replace(duration_s=1e7)),
]


@pytest.mark.parametrize("field, make", BAD_FIELDS, ids=[f"{f}-{i}" for i, (f, _) in enumerate(BAD_FIELDS)])
def test_every_bad_field_is_a_config_error_naming_it(field, make):
    bad = make(cfg())
    with pytest.raises(mstfl.ConfigError) as ei:
        bad.validate()
    assert ei.value.field == field and str(ei.value).startswith(field)
    assert isinstance(ei.value, ValueError)
    with pytest.raises(mstfl.ConfigError):
        mstfl.simulate(bad)
    # In a batch, nothing runs and the index is named.
    with pytest.raises(mstfl.ConfigError) as ei:
        mstfl.simulate_many([cfg(), bad])
    assert ei.value.field == f"configs[1].{field}"


def test_tasks():
    tri = mstfl.TriangleTask()
    assert tri.duration == pytest.approx(15.0)
    assert tri.vertices.shape == (3, 3)
    q, qd, qdd = tri.reference(0.0)
    np.testing.assert_allclose(q, mstfl.srex_home(), atol=1e-9)
    sine = mstfl.JointSineTask.elbow_flexion()
    r = mstfl.simulate(cfg(plant=mstfl.PlantKind.Analytic), sine)
    assert r.fault is None and r.metadata["task"].startswith(str(SHORT))
    with pytest.raises(TypeError):
        mstfl.simulate(cfg(), "triangle")


def test_unstable_run_records_fault_instead_of_raising():
    g = mstfl.StsmcGains.uniform(3.2, 1e4, 1e7)
    r = mstfl.simulate(cfg(mstfl.ControllerSpec.stsmc(g), plant=mstfl.PlantKind.Analytic, duration_s=1.0))
    if r.fault is not None:
        t, message = r.fault
        assert 0 <= t <= 1.0 and isinstance(message, str) and not r.stable


def test_mcap_read_back(result, tmp_path):
    from mcap.reader import make_reader

    path = tmp_path / "run.mcap"
    n = result.save_mcap(path, decimate=2)
    counts: dict[str, int] = {}
    first = {}
    torque = []
    with open(path, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            first.setdefault(channel.topic, json.loads(message.data))
            assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
            if channel.topic == "/torque":
                torque.append([float(x) for x in json.loads(message.data)["tau"]])
    assert sum(counts.values()) == n
    assert set(counts) == set(mstfl.TOPICS) | set(mstfl.SCENE_TOPICS)
    assert counts["/joint_state"] == len(result) // 2
    assert first["/metadata"]["controller"] == "MSTFLTDC"
    # Every value reads back exactly (shortest round-trip JSON numbers), decimated by 2.
    np.testing.assert_array_equal(np.array(torque), result.tau[::2])
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")], "no temporary is left beside the file"
    uncompressed = tmp_path / "raw.mcap"
    result.save_mcap(uncompressed, compression=None)
    assert uncompressed.stat().st_size > path.stat().st_size
    with pytest.raises(ValueError):
        result.save_mcap(path, compression="brotli")
    with pytest.raises(mstfl.LogError) as ei:
        result.save_mcap(tmp_path / "missing-dir" / "x.mcap")
    assert isinstance(ei.value, OSError) and "x.mcap" in str(ei.value) and ei.value.filename.endswith("x.mcap")
    assert not str(ei.value).startswith("[Errno"), str(ei.value)  # the message, not OSError's errno form


@pytest.mark.parametrize("profile", ["ideal", "srex"])
def test_mcap_scene_is_pinocchio_forward_kinematics_of_its_urdf(tmp_path, profile):
    """The /tf transforms of a run's MCAP, composed from base_link, are Pinocchio's FK of the
    attached URDF at the recorded q (an independent reference), at <= 60 Hz of sim time. The
    subject's segments are not URDF links: each is Pinocchio's FK of its strap frame (a fixed
    URDF frame) at the arm's recorded q_h in the srex profile (the compliant arm on cuffs, which
    deflect), at q in the ideal profile (no arm recorded)."""
    pin = pytest.importorskip("pinocchio")
    from mcap.reader import make_reader

    if profile == "srex":
        c = mstfl.RunConfig.srex(mstfl.Subject.A, mstfl.ControllerSpec.mstfltdc(), seed=2).replace(duration_s=0.5, plant=mstfl.PlantKind.Analytic)
    else:
        c = cfg(duration_s=0.5)
    r = mstfl.simulate(c)
    if profile == "srex":
        assert mstfl.ARM_SIGNALS == ["q_h", "qd_h"]
        assert r.q_h.shape == r.qd_h.shape == r.q.shape and np.isfinite(r.q_h).all()
        assert np.abs(r.q_h - r.q).max() > 1e-3, "the cuffs deflect"
        frame = r.to_pandas()
        assert {f"{g}_{j}" for g in ("q_h", "qd_h") for j in range(7)} <= set(frame.columns)
        np.testing.assert_array_equal(frame["q_h_3"].to_numpy(), r.q_h[:, 3])
    else:
        assert r.q_h is None and r.qd_h is None
        assert not [c for c in r.to_pandas().columns if c.startswith(("q_h_", "qd_h_"))]
    segments = ("upper_arm", "forearm", "hand")
    path = tmp_path / "run.mcap"
    r.save_mcap(path)
    tfs, scenes, arm = [], [], []
    with open(path, "rb") as f:
        reader = make_reader(f)
        attachments = list(reader.iter_attachments())
        for schema, channel, message in reader.iter_messages():
            if channel.topic == "/tf":
                assert schema.name == "foxglove.FrameTransforms" and schema.encoding == "jsonschema"
                tfs.append((message.log_time, json.loads(message.data)))
            elif channel.topic == "/scene":
                scenes.append(json.loads(message.data))
            elif channel.topic == mstfl.ARM_TOPIC:
                assert schema.name == "srex_sim.ArmState"
                arm.append([float(x) for x in json.loads(message.data)["q_h"]])
    if profile == "srex":
        np.testing.assert_array_equal(np.array(arm), r.q_h)
    else:
        assert arm == []
    assert [(a.name, a.media_type) for a in attachments] == [("srex.urdf", "application/xml")]
    model = pin.buildModelFromXML(attachments[0].data.decode())
    data = model.createData()
    assert model.nq == 7
    dt = mstfl.PAPER_SAMPLE_PERIOD_S
    times = [t * 1e-9 for t, _ in tfs]
    assert times[0] == 0.0 and abs(times[-1] - r.t[-1]) < 1e-9, "the first and the last sample"
    bins = [int(np.floor(t * 60.0 + 1e-9)) for t in times[:-1]]
    assert bins == sorted(set(bins)), "at most one /tf per 1/60 s"
    data_h = model.createData()
    worst, moved = 0.0, 0.0
    for log_time, msg in tfs:
        k = round(log_time * 1e-9 / dt)
        pin.framesForwardKinematics(model, data, np.asarray(r.q[k]))
        pin.framesForwardKinematics(model, data_h, np.asarray((r.q_h if profile == "srex" else r.q)[k]))
        rel = {}
        for tf in msg["transforms"]:
            t, q = tf["translation"], tf["rotation"]
            ns = tf["timestamp"]["sec"] * 10**9 + tf["timestamp"]["nsec"]
            assert ns == log_time
            rot = pin.Quaternion(q["w"], q["x"], q["y"], q["z"]).toRotationMatrix()
            rel[tf["child_frame_id"]] = (tf["parent_frame_id"], pin.SE3(rot, np.array([t["x"], t["y"], t["z"]])))
        assert {"link1", "link7", "tool", *segments, *(f"{s}_strap" for s in segments)} <= set(rel)
        for name in rel:
            pose, frame = pin.SE3.Identity(), name
            while frame != "base_link":
                parent, p = rel[frame]
                pose, frame = p * pose, parent
            if name in segments:
                assert not model.existFrame(name) and rel[name][0] == "base_link", name
                ref = data_h.oMf[model.getFrameId(f"{name}_strap")]
                moved = max(moved, np.abs(pose.translation - data.oMf[model.getFrameId(f"{name}_strap")].translation).max())
            else:
                assert model.existFrame(name), name
                ref = data.oMf[model.getFrameId(name)]
            err = max(np.abs(pose.translation - ref.translation).max(), np.abs(pose.rotation - ref.rotation).max())
            worst = max(worst, err)
            assert err < 1e-12, (k, name, err)
    # The srex segments are drawn off their straps (the arm on cuffs), the ideal ones on them.
    assert moved > 1e-4 if profile == "srex" else moved < 1e-12, moved
    # /scene: once, every entity on a frame of /tf or the base (the strap frames are not drawn).
    assert len(scenes) == 1
    frames = (set(rel) - {f"{s}_strap" for s in segments}) | {"base_link"}
    assert {e["frame_id"] for e in scenes[0]["entities"]} == frames
    assert all(e["frame_locked"] for e in scenes[0]["entities"])


DATA = pathlib.Path(__file__).parent / "data"


def test_mcap_keeps_nan_and_infinities():
    """A log of a diverging run (written by srex-report's MCAP writer; the Rust test
    `python_fixture_is_what_the_writer_writes` keeps the file current): NaN, +inf and -inf are
    the strings "NaN", "Infinity", "-Infinity", which float() reads back; the schema says so."""
    from mcap.reader import make_reader

    js, tq, terms, cart = [], [], [], []
    with open(DATA / "nonfinite.mcap", "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            d = json.loads(message.data)
            if channel.topic == "/joint_state":
                js.append([float(x) for x in d["q"]])
                assert '"enum":["NaN","Infinity","-Infinity"]' in schema.data.decode()
            elif channel.topic == "/torque":
                tq.append([float(x) for x in d["tau"]])
            elif channel.topic == "/controller_terms":
                terms.append([float(x) for x in d["terms"]["v"]])
            elif channel.topic == "/cartesian":
                cart.append(float(d["x"]["y"]))
    assert len(js) == 3
    assert not np.isnan(js[0]).any() and np.isnan(js[1][2]) and np.isnan(js[2][2])
    assert js[1][3] == pytest.approx(1.3)
    assert tq[0] == [1.5] * 7
    assert tq[2][0] == np.inf and tq[2][6] == -np.inf and tq[2][1] == 1.5
    assert np.isnan(terms[1][3]) and terms[1][0] == -2.0
    assert cart == [0.2, np.inf, np.inf]


def _mstfl_binary():
    """The `mstfl` binary, found as test_profiles finds it: $MSTFL_CLI, else on PATH, else the
    newest cargo build in the target directory."""
    if os.environ.get("MSTFL_CLI"):
        return pathlib.Path(os.environ["MSTFL_CLI"])
    if shutil.which("mstfl"):
        return pathlib.Path(shutil.which("mstfl"))
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", pathlib.Path(__file__).resolve().parents[2] / "target"))
    found = [target / profile / "mstfl" for profile in ("release", "debug") if (target / profile / "mstfl").is_file()]
    return max(found, key=lambda p: p.stat().st_mtime, default=None)


def test_killed_simulate_leaves_a_log_whose_complete_chunks_read(tmp_path):
    """SIGKILL during `mstfl simulate --out`: the streamed log (a hidden temporary, no
    summary) reads with the streaming reader up to its last complete chunk: the metadata,
    then whole samples from t = 0, at most 0.25 s of simulated time short of where it was."""
    from mcap.reader import NonSeekingReader

    exe = _mstfl_binary()
    if exe is None:
        pytest.skip("no mstfl binary (set MSTFL_CLI, put it on PATH, or cargo build -p mstfl-cli)")
    out = tmp_path / "run"
    p = subprocess.Popen([str(exe), "simulate", "--task", "elbow", "--plant", "analytic", "--duration", "60", "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    partial = out / ".mstfltdc.partial.mcap"
    deadline = time.monotonic() + 120
    while not partial.exists() and p.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)
    time.sleep(0.6)
    assert p.poll() is None, "the run ended before it could be killed"
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=60)
    assert not (out / "manifest.json").exists() and not (out / "mstfltdc.mcap").exists()
    topics, times = [], []
    with open(partial, "rb") as f:
        try:
            # In file order: log_time_order=True would read (and fail on) the whole file first.
            for _, channel, message in NonSeekingReader(f, validate_crcs=True).iter_messages(log_time_order=False):
                topics.append(channel.topic)
                if channel.topic == "/joint_state":
                    times.append(float(json.loads(message.data)["t"]))
        except Exception as e:  # the cut: the first incomplete record ends the read
            print(f"read ended at the cut: {type(e).__name__}: {e}")
    assert topics[0] == "/metadata"
    # The metadata, 5 messages per sample, and the 3-D scene: /robot_description and /scene
    # once, /tf at most SCENE_RATE_HZ (60) per second of simulated time (one per 1/60 s bin).
    scene = [t for t in topics if t in mstfl.SCENE_TOPICS]
    assert len(topics) - len(scene) == 1 + 5 * len(times), "whole samples only"
    assert (scene.count("/robot_description"), scene.count("/scene")) == (1, 1)
    assert 1 <= scene.count("/tf") <= int(times[-1] * 60) + 2, scene.count("/tf")
    assert len(times) >= 200, "the first 0.25 s chunk was flushed"
    np.testing.assert_array_equal(np.array(times), np.arange(len(times)) * mstfl.PAPER_SAMPLE_PERIOD_S)
    print(f"{len(times)} samples ({times[-1]:.4f} s) readable after SIGKILL")


def test_csv_and_pandas(result, tmp_path):
    pd = pytest.importorskip("pandas")
    df = result.to_pandas()
    assert df.shape[0] == len(result) and df.index.name == "t"
    np.testing.assert_array_equal(df["tau_3"].to_numpy(), result.tau[:, 3])
    np.testing.assert_array_equal(df["x_d_z"].to_numpy(), result.x_d[:, 2])
    result.save_csv(tmp_path / "run.csv")
    back = pd.read_csv(tmp_path / "run.csv")
    assert len(back) == len(result)


def test_reproduce_short():
    seen = []
    rep = mstfl.reproduce(duration_s=SHORT, subjects=[("A", mstfl.Subject.A)], sweep=[(10.0, 2.0), (40.0, 100.0)], threads=2, progress=seen.append)
    assert len(seen) == 5 + 2 + len(rep.noise)
    assert rep.noise and {"velocity_noise_std", "tde_cutoff_hz", "rms_error_rad"} <= set(rep.noise[0])
    names = [(r.controller, r.gains) for r in rep.rows]
    assert names[:2] == [("MSTFLTDC", "paper"), ("STSMC", "paper")]
    assert ("STSMC", "sweep") in names and ("PID", "tuned") in names
    row = rep.row("A", "MSTFLTDC")
    assert row is not None and not row.stable and row.lambda1 is None  # SHORT: not judged
    run = rep.run("A", "MSTFLTDC")
    assert run is not None and run.metrics.rms_error_rad == pytest.approx(row.rms_error_rad)
    assert rep.run("A", "STSMC", "sweep") is None
    assert all(isinstance(i, int) for i, _ in rep.runs)
    assert isinstance(rep.dominated_by("A"), list)
    pd = pytest.importorskip("pandas")
    df = rep.to_pandas()
    assert len(df) == len(rep) and "rms_torque_nm" in df.columns
    assert mstfl.PAPER_TABLE_2[0][0] == "A"
