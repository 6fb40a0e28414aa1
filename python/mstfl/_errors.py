"""The exception hierarchy of :mod:`mstfl`.

Every exception the package raises on purpose derives from :class:`MstflError`; the ones
about a bad value are also :class:`ValueError` (and the log writer's an :class:`OSError`),
so ``except ValueError`` keeps working::

    MstflError(Exception)
    ├── ArrayError(MstflError, ValueError)       wrong shape, non-numeric or non-finite array
    ├── GainError(MstflError, ValueError)        .parameter, .joint
    ├── ControllerFault(MstflError, ValueError)  .signal, .argument, .joint, .kind, .tau
    ├── ConfigError(MstflError, ValueError)      .field (path in RunConfig, e.g. "sensor.velocity_noise_std")
    │   └── SweepSpecError(ConfigError)          .field (key path in a sweep specification)
    ├── ModelError(MstflError, ValueError)
    │   └── UrdfError(ModelError)
    ├── LogError(MstflError, OSError)            .filename
    ├── SweepDirError(MstflError, OSError)       .filename (a sweep's results directory or file)
    └── ConcurrentUseError(MstflError, RuntimeError)  .type_name, .method
"""

from __future__ import annotations

from typing import Any, Optional

__all__ = ["MstflError", "ArrayError", "GainError", "ControllerFault", "ConfigError", "ModelError", "UrdfError", "LogError", "ConcurrentUseError", "SweepSpecError", "SweepDirError"]


class MstflError(Exception):
    """Base class of every exception raised by mstfl."""


class ArrayError(MstflError, ValueError):
    """An array argument has the wrong shape, is not numeric, or holds a non-finite value.

    The message names the argument and the expected shape, e.g.
    ``q: expected shape (7,), got shape (6,)``.
    """


class GainError(MstflError, ValueError):
    """A gain, limit or nominal parameter was rejected at construction.

    Attributes:
        parameter: the parameter's name as spelled in the gains class (e.g. ``"lambda1"``).
        joint: the joint (0-based) for per-joint parameters, else ``None``.
    """

    def __init__(self, message: str, parameter: str, joint: Optional[int] = None) -> None:
        super().__init__(message)
        self.parameter = parameter
        self.joint = joint


class ControllerFault(MstflError, ValueError):
    """A controller rejected a step input (non-finite or out of its sanity range), the
    tracking error exceeded the following-error limit, or the supervision saw too many events
    in a row (``Supervision.max_consecutive_events``), and latched the fault; every later
    ``step`` raises again (``kind == "latched"``) until ``reset()``.

    Attributes:
        signal: ``"position"``, ``"velocity"``, ``"desired_position"``, ``"desired_velocity"``,
            ``"desired_acceleration"``, ``"dt"``, ``"nominal"`` or ``"tracking_error"``.
        argument: the ``step`` argument the signal came from (``"q"``, ``"qd"``, ``"q_d"``,
            ``"qd_d"``, ``"qdd_d"``, ``"dt"``), or ``None`` for ``"nominal"`` and
            ``"tracking_error"``.
        joint: the joint (0-based), or ``None`` for ``dt``.
        kind: ``"non_finite"``, ``"out_of_range"``, ``"latched"``, or the supervision's event
            that was one too many: ``"jump"``, ``"stale"``, ``"early"``, ``"late"``.
        tau: the controller's safe torque (N·m, shape (7,)), always finite: apply it.
    """

    def __init__(
        self,
        message: str,
        *,
        signal: str,
        argument: Optional[str] = None,
        joint: Optional[int] = None,
        kind: str,
        tau: Any = None,
    ) -> None:
        super().__init__(message)
        self.signal = signal
        self.argument = argument
        self.joint = joint
        self.kind = kind
        self.tau = tau


class ConfigError(MstflError, ValueError):
    """A simulation setting was rejected by the simulator's check (``RunConfig.validate``), or
    an integer argument is out of its type's range (a negative count, index or seed).

    Attributes:
        field: the field's path from ``RunConfig``, e.g. ``"sensor.velocity_noise_std"``,
            ``"truth.error.mass_rel"``, ``"friction.coulomb[3]"``, ``"drive.stiffness.k1[3]"``,
            ``"human.spasticity.delay_s"``, ``"timing.jitter_s"``, ``"configs[2].duration_s"``;
            ``"profile"`` for an unknown profile name, ``"speed"`` for a task speed out of range;
            for an integer argument out of range (e.g. ``substeps=-1``, ``seed=-1``,
            ``threads=-1``, ``laps=-1``, ``counts_per_rev=-5``, ``decimate=-1``), the
            argument's name. A joint count ``n`` out of range is an :class:`ArrayError`, and
            an integer argument of a controller setting a :class:`GainError`.
    """

    def __init__(self, message: str, field: str) -> None:
        super().__init__(message)
        self.field = field


class ModelError(MstflError, ValueError):
    """A kinematic/dynamic model or subject is invalid."""


class UrdfError(ModelError):
    """A URDF could not be loaded as a 7-joint chain (the message names the element)."""


class ConcurrentUseError(MstflError, RuntimeError):
    """A stateful object (a controller, a ``TdeCondition``) was called while another thread's
    call on it had not returned. The call did nothing: the object's state is as the other
    call leaves it. A controller's state is a time series (TDE history, integrals, rate limit,
    fault latch), so interleaving two threads' steps on one controller is a bug in the caller:
    use one controller per thread, or serialise the calls with a ``threading.Lock``. The
    check never waits (so it cannot deadlock) and detects only calls that overlap in time.

    Attributes:
        type_name: the class, e.g. ``"Mstfltdc"``.
        method: the method or attribute called, e.g. ``"step"``.
    """

    def __init__(self, message: str, type_name: str, method: str) -> None:
        super().__init__(message)
        self.type_name = type_name
        self.method = method


class LogError(MstflError, OSError):
    """An MCAP or CSV log could not be written; ``filename`` is the file."""

    def __init__(self, message: str, filename: Optional[str] = None) -> None:
        super().__init__(message)
        self.filename = filename

    def __str__(self) -> str:
        # OSError's own str() would be "[Errno None] None: '<filename>'" once filename is set.
        return str(self.args[0]) if self.args else ""


class SweepSpecError(ConfigError):
    """A sweep specification (:func:`mstfl.sweep`) was rejected: TOML/JSON syntax, an unknown
    key (a typo never silently becomes a default), a bad value, or a run that the simulator's
    check refuses (every run is checked before any starts).

    Attributes:
        field: the key's path, e.g. ``"plant_levels.delay_samples"``, ``"controllers[1].law"``,
            ``"controllers[0].gains.rho"``, ``"run 41: truth.params.subject.mass_kg"``; for a
            syntax error or an unknown key the location (``"line 3"``, ``"line 1 column 80"``)
            and the message names the key.
    """


class SweepDirError(MstflError, OSError):
    """A sweep's results directory cannot be used: it holds another specification's sweep, it
    is not empty and holds no sweep, a file operation failed, or a part is unreadable, belongs
    to another specification or repeats a run. An :class:`OSError` (it is about the state of
    the file system, not a value): ``except OSError`` catches it with the other I/O errors.

    Attributes:
        filename: the directory or the file.
    """

    def __init__(self, message: str, filename: Optional[str] = None) -> None:
        super().__init__(message)
        self.filename = filename

    def __str__(self) -> str:
        # OSError's own str() would be "[Errno None] None: '<filename>'" once filename is set.
        return str(self.args[0]) if self.args else ""
