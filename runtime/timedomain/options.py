"""The options of a time-domain run and its initial condition: frozen, validated once, at construction.

:class:`RunOptions` says how to run (law, kinematics, solver, tolerances,
sampling, chunking, step budget, ...); :class:`InitialCondition` where to start
(fuselage angles in degrees, blade lag coordinates). ``simulate``, the
stability map and the command line build one of each; results record them
(``SimulationResult.options``, ``summary()``, the map's settings file).

Every field is checked when the object is made: a wrong value raises
``ValidationError`` whose message names the field and its allowed range, and
whose ``parameter`` is the field's name. NumPy scalars are accepted and stored
as Python numbers. The ranges are those of :mod:`.constants`.
"""

import dataclasses
import math
import numbers
from dataclasses import dataclass, field, fields

import numpy as np

from ..errors import ValidationError
from ..parameters import Range
from .constants import (
    ANGLE_RANGE_DEG,
    ATOL_RANGE,
    CHUNK_REVS_RANGE,
    DEFAULT_ATOL,
    DEFAULT_CHUNK_REVS,
    DEFAULT_EPS_M_S,
    DEFAULT_MAX_STEPS_PER_REV,
    DEFAULT_POINTS_PER_REV,
    DEFAULT_REVS,
    DEFAULT_RTOL,
    ELASTOMERS,
    EPS_RANGE_M_S,
    FIT_REVS_RANGE,
    FUSELAGE,
    KINEMATICS,
    MAX_NUM_STEPS_RANGE,
    MAX_SAMPLES,
    MAX_STEPS_PER_REV_RANGE,
    MAX_STEPS_PER_SAMPLE,
    POINTS_PER_REV_RANGE,
    RPM_RANGE,
    RTOL_RANGE,
    SOLVERS,
    SPRING_ORDERS,
)


def scalar(name: str, value, kind: type = float, hint: str = "") -> float | int:
    """``value`` as one Python ``float`` (or ``int``): NumPy scalars and 0-d arrays accepted, anything else refused.

    Raises ``ValidationError`` (``parameter=name``) for sequences, arrays,
    booleans, strings and, for floats, NaN or infinity.
    """
    if type(value) is kind and (kind is int or math.isfinite(value)):  # the usual case, at once
        return value
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    wanted = numbers.Integral if kind is int else numbers.Real
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, wanted):
        what = "an integer" if kind is int else "a number"
        raise ValidationError(f"{name} must be {what} (one value), got {value!r}{hint}", parameter=name)
    value = kind(value)
    if kind is float and not math.isfinite(value):
        raise ValidationError(f"{name} must be a finite number, got {value}", parameter=name)
    return value


def check_rpm(rpm, name: str = "rpm") -> np.ndarray:
    """``rpm`` as a float array, or ``ValidationError`` unless every speed is in ``RPM_RANGE`` (the time domain's)."""
    return np.asarray(RPM_RANGE.check(name, rpm), dtype=float)


def check_angles(name: str, degrees) -> np.ndarray:
    """``degrees`` as a float array, or ``ValidationError`` unless every angle is within ``ANGLE_RANGE_DEG``."""
    return np.asarray(ANGLE_RANGE_DEG.check(name, degrees), dtype=float)


def _choice(name, value, choices):
    if value not in choices or isinstance(value, bool):
        raise ValidationError(f"{name} must be one of {', '.join(map(str, choices))}, got {value!r}", parameter=name)
    return value


def _option(default, kind=None, allowed=None, choices=None):
    return field(default=default, metadata={"kind": kind, "range": allowed, "choices": choices})


@dataclass(frozen=True)
class RunOptions:
    """How to run one time-domain simulation; every field validated at construction.

    Attributes
    ----------
    elastomer : {"nonlinear", "linear"}
        Elastomer law: the full law of spec section 1, or the equivalent
        linear elements ``K_eq``, ``C_eq`` at the model's reference amplitude.
    kinematics : {"nonlinear", "linear"}
        The full Lagrange result, or linearised (only the elastomer is nonlinear).
    solver : {"idas", "cvodes"}
        IDAS on the implicit DAE, or CVODES on the explicit ``x' = (Y', M^-1 F)``.
    rtol, atol : float
        Integrator tolerances on the nondimensional states, within
        ``RTOL_RANGE`` and ``ATOL_RANGE`` (see :mod:`.constants` for why).
    eps_m_s : float
        Width (m/s) of the Coulomb regularisation ``sgn(Ddot) ~ tanh(Ddot/eps)``.
    spring_order : {3, 5, 7}
        Highest power of the elastomer's spring force.
    revs : float
        Rotor revolutions to integrate; ``revs x points_per_rev`` samples,
        at least 1 and at most ``MAX_SAMPLES``.
    points_per_rev : int
        Output samples per revolution (uniform in ``tau`` from 0).
    chunk_revs : int
        Longest integrator call and longest window of the decay check (revolutions; the
        largest power of two no larger is used).
    backend : {None, "c", "casadi"}
        Compiled integrators and C library, or interpreted; ``None``:
        ``generated.backend()``. It changes no result beyond the integration error.
    fuselage : {"free", "locked"}
        ``"locked"`` holds ``theta_x = theta_y = 0``.
    max_num_steps : int
        Most solver steps per sample interval (a blow-up fails fast).
    max_steps_per_rev : int
        Step budget: the run stops with status -2 once its solver steps
        (failed attempts included) pass ``max_steps_per_rev x revs``.
    fit_revs : float or None
        Window of the growth-rate fit (revolutions); ``None``: see :func:`.verdict.judge`.
    stop_when_decayed : bool
        Stop once the roll has stayed below the verdict's floor for a whole
        chunk (status 2): such a run is stable whatever follows.
    """

    elastomer: str = _option("nonlinear", choices=ELASTOMERS)
    kinematics: str = _option("nonlinear", choices=KINEMATICS)
    solver: str = _option("idas", choices=SOLVERS)
    rtol: float = _option(DEFAULT_RTOL, float, RTOL_RANGE)
    atol: float = _option(DEFAULT_ATOL, float, ATOL_RANGE)
    eps_m_s: float = _option(DEFAULT_EPS_M_S, float, EPS_RANGE_M_S)
    spring_order: int = _option(7, choices=SPRING_ORDERS)
    revs: float = _option(DEFAULT_REVS, float)
    points_per_rev: int = _option(DEFAULT_POINTS_PER_REV, int, POINTS_PER_REV_RANGE)
    chunk_revs: int = _option(DEFAULT_CHUNK_REVS, int, CHUNK_REVS_RANGE)
    backend: str | None = _option(None)
    fuselage: str = _option("free", choices=FUSELAGE)
    max_num_steps: int = _option(MAX_STEPS_PER_SAMPLE, int, MAX_NUM_STEPS_RANGE)
    max_steps_per_rev: int = _option(DEFAULT_MAX_STEPS_PER_REV, int, MAX_STEPS_PER_REV_RANGE)
    fit_revs: float | None = _option(None, float, FIT_REVS_RANGE)
    stop_when_decayed: bool = _option(False)

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            meta = f.metadata
            if f.name == "backend":
                if value is not None:
                    from .. import generated  # loads CasADi: only when a backend is asked for

                    _choice("backend", value, generated.BACKENDS)
            elif f.name == "stop_when_decayed":
                if not isinstance(value, (bool, np.bool_)):
                    raise ValidationError(f"stop_when_decayed must be True or False, got {value!r}", parameter=f.name)
                value = bool(value)
            elif f.name == "fit_revs" and value is None:
                pass
            elif meta["choices"] is not None:
                if all(isinstance(c, int) for c in meta["choices"]):
                    value = scalar(f.name, value, int)
                _choice(f.name, value, meta["choices"])
            else:
                value = scalar(f.name, value, meta["kind"])
                if meta["range"] is not None:
                    meta["range"].check(f.name, value)
            object.__setattr__(self, f.name, value)
        revs = Range(1 / self.points_per_rev, MAX_SAMPLES / self.points_per_rev)
        if not revs.contains(self.revs):
            raise ValidationError(f"revs must satisfy {revs.condition('revs')} (one to {MAX_SAMPLES} samples at points_per_rev = "
                                  f"{self.points_per_rev}), got {self.revs:g}", parameter="revs")

    def replace(self, **changes):
        """A copy with ``changes``, validated; an unknown name is a ``ValidationError``."""
        unknown = sorted(set(changes) - {f.name for f in fields(self)})
        if unknown:
            raise ValidationError(
                f"unknown run option(s) {', '.join(unknown)}; the options are {', '.join(f.name for f in fields(self))}",
                parameter=unknown[0],
            )
        return dataclasses.replace(self, **changes) if changes else self

    def to_dict(self):
        """The fields as a JSON-ready dict."""
        return dataclasses.asdict(self)

    @property
    def samples(self):
        """Output samples after the initial one: ``round(revs x points_per_rev)``."""
        return int(round(self.revs * self.points_per_rev))

    @property
    def step_budget(self):
        """Most solver steps of the run: ``max_steps_per_rev x revs`` (at least ``max_steps_per_rev``)."""
        return int(math.ceil(self.max_steps_per_rev * max(self.revs, 1.0)))


def _blade_values(name, values):
    if values is None:
        return None
    array = np.asarray(values, dtype=float) if not isinstance(values, str) else None
    if array is None or array.ndim != 1 or array.size == 0 or not np.all(np.isfinite(array)):
        raise ValidationError(f"{name} must be finite numbers, one per blade, got {values!r}", parameter=name)
    return tuple(float(v) for v in array)


@dataclass(frozen=True)
class InitialCondition:
    """Where a run starts: fuselage angles (degrees) and the blades' lag coordinates; rates of the angles zero.

    Attributes
    ----------
    roll0_deg, pitch0_deg : float
        Initial fuselage roll ``theta_x`` and pitch ``theta_y`` (degrees),
        ``|angle| < DIVERGENCE_ANGLE_DEG``.
    lag0, lag_rate0 : tuple of float or None
        Initial ``z_k`` and ``dz_k/dtau`` of the ``N`` blades (nondimensional
        modal coordinates); ``None``: zero.
    """

    roll0_deg: float = 0.0
    pitch0_deg: float = 0.0
    lag0: tuple | None = None
    lag_rate0: tuple | None = None

    def __post_init__(self):
        for name in ("roll0_deg", "pitch0_deg"):
            value = scalar(name, getattr(self, name))
            ANGLE_RANGE_DEG.check(name, value)
            object.__setattr__(self, name, value)
        for name in ("lag0", "lag_rate0"):
            object.__setattr__(self, name, _blade_values(name, getattr(self, name)))

    def replace(self, **changes):
        """A copy with ``changes``, validated."""
        return dataclasses.replace(self, **changes) if changes else self

    def to_dict(self):
        """The fields as a JSON-ready dict."""
        return dataclasses.asdict(self)

    def state(self, blades):
        """``(Y, Y')`` at ``tau = 0``: ``Y = (z_0..z_{N-1}, theta_y, theta_x)`` in rad, ``Y' = dY/dtau``."""
        n = blades + 2
        q, qd = np.zeros(n), np.zeros(n)
        for name, values, target in (("lag0", self.lag0, q), ("lag_rate0", self.lag_rate0, qd)):
            if values is not None:
                if len(values) != blades:
                    raise ValidationError(f"{name} must be {blades} numbers (one per blade), got {len(values)}", parameter=name)
                target[:blades] = values
        q[blades], q[blades + 1] = np.radians(self.pitch0_deg), np.radians(self.roll0_deg)
        return q, qd
