"""mstfl — the MSTFLTDC controller of Brahmi et al. (2021) for the SREx exoskeleton, from Python.

B. Brahmi et al., "A Novel Modified Super-Twisting Control Augmented Feedback Linearization
for Wearable Robotic Systems Using Time Delay Estimation", *Micromachines* 2021, 12, 597.

The compiled extension (:mod:`mstfl._mstfl`, Rust: mstfl-core, srex-model, srex-sim) does
the work; this package re-exports it with the exception hierarchy (:mod:`mstfl._errors`)
and the matplotlib figures (:mod:`mstfl.plot`, imported on demand). Joint count: models,
gains and controllers work for 1 to :data:`MAX_N` (16) joints, read from the data (the
gains' length, the URDF chain); numbers without ``n=`` mean 7 (SREx). The simulation is 7-DOF.

>>> import numpy as np, mstfl
>>> ctl = mstfl.Mstfltdc(mstfl.MstflGains.paper(), mstfl.ConstantInertia(mstfl.model_free_m_bar(mstfl.srex(), q=mstfl.srex_home())))
>>> q = mstfl.srex_home()
>>> tau = ctl.step(q, np.zeros(7), q + 0.01, np.zeros(7), np.zeros(7), dt=mstfl.PAPER_SAMPLE_PERIOD_S)
>>> tau.shape, ctl.last_output.s.shape
((7,), (7,))
>>> out = np.empty(7)
>>> ctl.step(q, np.zeros(7), q + 0.01, np.zeros(7), np.zeros(7), out=out) is out
True
>>> arm = mstfl.Mstfltdc(mstfl.MstflGains.paper(n=4), mstfl.ConstantInertia(0.5, n=4))
>>> arm.step(np.zeros(4), np.zeros(4), np.full(4, 0.01), np.zeros(4), np.zeros(4)).shape
(4,)
"""

from __future__ import annotations

from ._errors import ArrayError, ConcurrentUseError, ConfigError, ControllerFault, GainError, LogError, ModelError, MstflError, SweepDirError, SweepSpecError, UrdfError
from ._mstfl import (
    JOINT_SIGNALS,
    ARM_SIGNALS,
    ARM_TOPIC,
    N,
    PAPER_SAMPLE_PERIOD_S,
    PAPER_TABLE_2,
    PROFILES,
    RUN_FIGURES,
    STSMC_SWEEP_LAMBDA1,
    STSMC_SWEEP_LAMBDA2,
    TERM_NAMES,
    TOPICS,
    SCENE_TOPICS,
    TUNED_FAMILIES,
    Condition,
    Config,
    ConstantInertia,
    ControllerSpec,
    Ctc,
    DisturbanceConfig,
    DriveConfig,
    Fault,
    Friction,
    GainCheckInput,
    GainReport,
    HumanConfig,
    JointSineTask,
    Limits,
    LyapunovAnalysis,
    MAX_N,
    Metrics,
    Model,
    MstflGains,
    Mstfltdc,
    NominalSpec,
    Output,
    ParameterError,
    PdGains,
    PerturbationBound,
    Pid,
    PidGains,
    PlantKind,
    Poses,
    Reproduction,
    RneaNominal,
    Row,
    RunConfig,
    RunResult,
    SafeTorque,
    SensorConfig,
    Spasticity,
    Stiffness,
    StribeckFriction,
    Stsmc,
    StsmcGains,
    Subject,
    Supervision,
    Tdc,
    TdeCondition,
    Timing,
    Tremor,
    TriangleTask,
    TruthConfig,
    aba,
    check_gains,
    crba,
    forward_dynamics_crba,
    forward_kinematics,
    gravity,
    model_free_m_bar,
    recommended_m_bar,
    nonlinear_effects,
    reproduce,
    rnea,
    simulate,
    simulate_many,
    srex,
    srex_home,
    tool_jacobian,
    tool_jacobian_dot_qd,
    SweepDir,
    SweepPlan,
    SweepProgress,
    SweepSpec,
)

# `mstfl.sweep` is the module mstfl/sweep.py, callable as `mstfl.sweep(spec, out, ...)`.
from . import sweep
from .sweep import RayExecutor, read_sweep, read_sweep_table

# The workspace version from Cargo.toml (one place for the crates and the wheel).
from ._mstfl import __version__

__all__ = [
    # errors
    "MstflError",
    "ArrayError",
    "GainError",
    "ControllerFault",
    "ConfigError",
    "ModelError",
    "UrdfError",
    "LogError",
    "ConcurrentUseError",
    "SweepSpecError",
    "SweepDirError",
    # constants
    "N",
    "PAPER_SAMPLE_PERIOD_S",
    "MAX_N",
    "PAPER_TABLE_2",
    "PROFILES",
    "TUNED_FAMILIES",
    "STSMC_SWEEP_LAMBDA1",
    "STSMC_SWEEP_LAMBDA2",
    "TERM_NAMES",
    "TOPICS",
    "SCENE_TOPICS",
    "JOINT_SIGNALS",
    "ARM_SIGNALS",
    "ARM_TOPIC",
    "RUN_FIGURES",
    # gains and controllers
    "MstflGains",
    "StsmcGains",
    "PdGains",
    "PidGains",
    "Limits",
    "Config",
    "Supervision",
    "SafeTorque",
    "ConstantInertia",
    "RneaNominal",
    "Mstfltdc",
    "Stsmc",
    "Tdc",
    "Ctc",
    "Pid",
    "Output",
    "Fault",
    # checker
    "GainCheckInput",
    "PerturbationBound",
    "GainReport",
    "LyapunovAnalysis",
    "Condition",
    "TdeCondition",
    "check_gains",
    # model
    "Model",
    "Subject",
    "Poses",
    "srex",
    "srex_home",
    "forward_kinematics",
    "tool_jacobian",
    "tool_jacobian_dot_qd",
    "rnea",
    "gravity",
    "nonlinear_effects",
    "crba",
    "aba",
    "forward_dynamics_crba",
    "model_free_m_bar",
    "recommended_m_bar",
    # simulation
    "ControllerSpec",
    "NominalSpec",
    "PlantKind",
    "RunConfig",
    "TruthConfig",
    "ParameterError",
    "Friction",
    "DisturbanceConfig",
    "SensorConfig",
    "DriveConfig",
    "Stiffness",
    "StribeckFriction",
    "HumanConfig",
    "Tremor",
    "Spasticity",
    "Timing",
    "TriangleTask",
    "JointSineTask",
    "RunResult",
    "Metrics",
    "Row",
    "Reproduction",
    "simulate",
    "simulate_many",
    "reproduce",
    # population sweeps
    "sweep",
    "read_sweep",
    "read_sweep_table",
    "RayExecutor",
    "SweepSpec",
    "SweepPlan",
    "SweepProgress",
    "SweepDir",
]
