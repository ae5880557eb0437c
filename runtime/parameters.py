"""The model's parameters: the spec's defaults, the allowed range of every physical input, TOML files.

Dimensional inputs carry their units in the name (``_hz``, ``_rad_s``, ``_m``,
``_mm``); ``amplitude`` is the elastomer's nondimensional deformation
amplitude ``X = D/L`` (the baseline ``X = 0.00015`` is ``D = X L = 0.99 mm``);
``I_x``, ``I_y`` are the fuselage's totals about the c.g. over ``m L^3``.
The per-blade factors (:data:`BLADE_FACTORS`, spec section 5) are sequences
of ``blades`` numbers, blade ``k`` at azimuth ``psi_k = Omega t + 2 pi k/N``,
``k = 0 .. N-1``; they default to 1 for every blade.

Every physical input has an allowed :class:`Range`: the ``Model`` fields in
their metadata, the other inputs of the analysis functions in
:data:`INPUT_RANGES`. The ranges are generous (they hold the spec's values
with orders of magnitude to spare) and keep every computation finite; a value
outside gets a :class:`~groundres.runtime.errors.ValidationError` naming the
parameter and its range. ``--help`` and ``docs/guarantees.md`` print them
from here. This module imports nothing heavy: the command line reads it to
build ``--help``.
"""

import dataclasses
import math
import numbers
import tomllib
import warnings
from dataclasses import dataclass, field, fields
from importlib import resources
from pathlib import Path
from typing import ClassVar

import tomli_w

from .contract import (
    BLADE_BASES,
    DESCRIBING_VARIANTS,
    EXTRAPOLATIONS,
    FE_ELEMENTS_RANGE,
    RITZ_FUNCTIONS_MAX,
    ROTORS,
    SUPPORTS,
    describe_configurations,
)
from .errors import ValidationError


def _number(value):
    """``value`` for a message: integers as integers, floats in ``%g``."""
    value = float(value)
    return str(int(value)) if value.is_integer() and abs(value) < 1e7 else f"{value:g}"


@dataclass(frozen=True)
class Range:
    """Allowed values of a physical input: ``low <= x <= high`` (``<`` at an open end), in ``unit``.

    ``zero`` also allows ``x = 0`` below ``low`` (an amplitude whose linear
    limit is exact while tiny nonzero values are not resolved). ``meaning``
    says what the input is and where it is used (for the documentation).
    """

    low: float
    high: float
    unit: str = "-"
    open_low: bool = False
    open_high: bool = False
    zero: bool = False
    meaning: str = ""

    def condition(self, name: str) -> str:
        """The range as a condition on ``name``, e.g. ``1e-09 <= amplitude_m <= 0.1``."""
        text = (f"{_number(self.low)} {'<' if self.open_low else '<='} {name} "
                f"{'<' if self.open_high else '<='} {_number(self.high)}")
        return f"{name} = 0 or {text}" if self.zero else text

    def describe(self, name: str) -> str:
        """:meth:`condition` with the unit, e.g. ``1e-09 <= amplitude_m <= 0.1 m``."""
        return self.condition(name) + ("" if self.unit == "-" else f" {self.unit}")

    def contains(self, value):
        """Whether ``value`` (a number or a NumPy array) is allowed; ``False`` for NaN."""
        above = value > self.low if self.open_low else value >= self.low
        below = value < self.high if self.open_high else value <= self.high
        inside = above & below
        return inside | (value == 0) if self.zero else inside

    def check(self, name: str, value):
        """``value`` as a float (or float array) if every entry is allowed, else ``ValidationError`` naming ``name``."""
        if isinstance(value, numbers.Real) and not isinstance(value, bool):
            value = float(value)
            if self.contains(value):
                return value
            bad = value
        else:
            import numpy as np  # arrays only reach here from the analysis functions, which import NumPy anyway

            try:
                if isinstance(value, (bool, str, bytes)):
                    raise TypeError
                value = np.asarray(value, dtype=float)
            except (TypeError, ValueError):
                raise ValidationError(f"{name} must be a number or an array of numbers, got {value!r}", name) from None
            inside = self.contains(value)
            if np.all(inside):
                return value
            bad = value[~inside].flat[0]
        raise ValidationError(f"{name} must satisfy {self.describe(name)}, got {_number(bad) if math.isfinite(bad) else bad}", name)


def _field(default, unit, help, allowed=None, choices=None):
    return field(default=default, metadata={"unit": unit, "help": help, "range": allowed, "choices": choices})


#: Per-blade factors of the elastomer (dissimilar blades, spec section 5):
#: ``Model`` fields holding one number per blade, default 1 for each.
BLADE_FACTORS = ("blade_damping_scale", "blade_stiffness_scale")

#: Allowed values of every entry of a per-blade factor: any finite number
#: ``>= 0`` (``0``: the damper, or the elastomer, is gone).
BLADE_FACTOR_RANGE = Range(0.0, math.inf, open_high=True)


class _Fields:
    """What the models of every configuration share: their ranges, their fields as a ``dict``, captions, TOML files."""

    @classmethod
    def ranges(cls) -> dict:
        """``{field: Range}`` of every numeric field."""
        return {f.name: f.metadata["range"] for f in fields(cls) if f.metadata["range"] is not None}

    def to_dict(self) -> dict:
        """``{field: value}`` of every field given (a per-blade factor as a list; not the other support's), ready for TOML and JSON."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(self).items() if v is not None}

    def describe(self, skip=(), only=None) -> str:
        """``name=value`` of every parameter (or of ``only``) but those in ``skip``, for captions (a factor as ``0,1,1,1``)."""
        def text(v):
            return f"{v:g}" if isinstance(v, float) else ",".join(f"{x:g}" for x in v) if isinstance(v, list) else f"{v}"

        items = [(k, v) for k, v in self.to_dict().items() if k not in skip and (only is None or k in only)]
        return ", ".join(f"{k}={text(v)}" for k, v in items)

    def save(self, path) -> None:
        """Write the parameters to the TOML file ``path`` (with ``rotor`` and ``support`` unless the seed's, the default)."""
        data = self.to_dict()
        if (self.rotor, self.support) != (Model.rotor, Model.support):
            data = {"rotor": self.rotor, "support": self.support, **data}
        with open(path, "wb") as fh:
            tomli_w.dump(data, fh)

    @property
    def uniform_blades(self) -> bool:
        """Whether every blade has the same factors (``BLADE_FACTORS``): the multiblade eigenanalysis applies."""
        return all(len(set(getattr(self, name))) == 1 for name in BLADE_FACTORS)

    def __getattr__(self, name):
        """A field of another configuration (``xi1``, ``I_x``, ...), asked for by an analysis of another configuration: ``ValidationError``."""
        owner = field_owner(name)
        if not owner:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        raise ValidationError(
            f"this analysis asks for {name}, a field of {owner[0]}; the model is rotor = {self.rotor} with support = "
            f"{self.support}, which has no such field: the analysis is not one of this configuration's (docs/articulated.md "
            f"lists what each configuration has; eigen_sweep takes every one: {describe_configurations()})", ("rotor", "support"),
        )

    def _with_blades(self, changes) -> dict:
        """``changes`` where a change of ``blades`` resets a per-blade factor that is 1 on every blade (the default) to 1 on every blade of the new count."""
        if "blades" in changes:
            for name in BLADE_FACTORS:
                if name not in changes and all(v == 1.0 for v in getattr(self, name)):
                    changes = {**changes, name: None}
        return changes


@dataclass(frozen=True)
class Model(_Fields):
    """A bearingless rotor on a fuselage. Defaults: spec sections 1-3, baseline.

    Frozen and validated on construction: every field is checked against its
    range (``Model.ranges()``), and the joint conditions ``xi1 < xi2`` and
    ``I > N xi_h^2`` are checked too. Fields take Python or NumPy scalars
    (``numpy.int64(6)``, ``numpy.float32(0.1)``), stored as ``int``/``float``;
    an integer is accepted for a float field, not the other way round.
    Its configuration is ``rotor = "bearingless"``, ``support = "pitch_roll"``
    (class attributes, not fields); :class:`ArticulatedModel` is the other.
    """

    rotor: ClassVar[str] = "bearingless"
    support: ClassVar[str] = "pitch_roll"

    # Blade (spec section 2)
    mass_per_length: float = _field(9.7, "kg/m", "blade mass per length m", Range(0.1, 1000.0, "kg/m"))
    length: float = _field(6.6, "m", "blade length L", Range(0.1, 200.0, "m"))
    alpha_nominal: float = _field(0.0301, "-", "blade stiffness EI/(m Omega^2 L^4) at omega_nominal_rad_s", Range(1e-5, 100.0))
    omega_nominal_rad_s: float = _field(32.8, "rad/s", "nominal rotor speed Omega0", Range(0.1, 1000.0, "rad/s"))
    blades: int = _field(4, "-", "number of blades N (must match generated/)", Range(3, 100))
    modes: int = _field(8, "-", "comparison functions in Rayleigh-Ritz", Range(1, RITZ_FUNCTIONS_MAX))
    blade_basis: str = _field("cantilever", "-", "basis of the blade's lag modes: cantilever (Rayleigh-Ritz on modes "
                              "cantilever functions, the published method) or fe (finite elements)", choices=BLADE_BASES)
    elements: int = _field(20, "-", "Hermite cubic elements of the blade, nodes at xi1 and xi2 (blade_basis fe)",
                           Range(*FE_ELEMENTS_RANGE))
    # Torque tube and elastomer (spec sections 1-2)
    xi1: float = _field(0.1, "-", "elastomer station x/L", Range(0.0, 1.0, open_low=True, open_high=True))
    xi2: float = _field(0.25, "-", "torque-tube attachment x/L", Range(0.0, 1.0, open_low=True, open_high=True))
    amplitude: float = _field(0.00015, "-", "elastomer amplitude X = D/L, nondimensional (D in m is X times length)", Range(1e-10, 0.01))
    describing: str = _field("exact", "-", "describing-function variant of K': exact (harmonic balance) or published",
                             choices=DESCRIBING_VARIANTS)
    extrapolation: str = _field("polynomial", "-", "elastomer spring beyond calibrated_deflection_m: polynomial (the fit "
                                "everywhere, published) or tangent (the fit's tangent there)", choices=EXTRAPOLATIONS)
    calibrated_deflection_m: float = _field(
        0.002, "m", "elastomer deflection x_c up to which its polynomial was fitted (warnings beyond; where the tangent "
        "law leaves the polynomial)", Range(1e-4, 0.01, "m"))
    K1: float = _field(2.6739e6, "N/m", "elastomer linear stiffness", Range(100.0, 1e10, "N/m"))
    K3: float = _field(1.3152e12, "N/m^3", "elastomer cubic softening", Range(0.0, 1e16, "N/m^3"))
    K5: float = _field(3.5195e17, "N/m^5", "elastomer 5th-order hardening", Range(0.0, 1e22, "N/m^5"))
    K7: float = _field(3.17625e22, "N/m^7", "elastomer 7th-order softening", Range(0.0, 1e28, "N/m^7"))
    F: float = _field(4.7973e2, "N", "elastomer Coulomb force", Range(0.0, 1e5, "N"))
    h1: float = _field(4.5691e5, "N/m", "elastomer hysteretic stiffness", Range(0.0, 1e9, "N/m"))
    # Fuselage and landing gear (spec section 3)
    I_x: float = _field(1.0511, "-", "roll inertia about c.g. / (m L^3), blades included", Range(1e-3, 1000.0))
    I_y: float = _field(3.1023, "-", "pitch inertia about c.g. / (m L^3), blades included", Range(1e-3, 1000.0))
    xi_h: float = _field(0.2, "-", "hub height above c.g. / L", Range(0.0, 5.0))
    roll_frequency_hz: float = _field(4.0, "Hz", "landing-gear roll frequency", Range(0.01, 100.0, "Hz"))
    pitch_frequency_hz: float = _field(2.0, "Hz", "landing-gear pitch frequency", Range(0.01, 100.0, "Hz"))
    zeta_roll: float = _field(0.0, "-", "landing-gear damping ratio in roll", Range(0.0, 1.0, open_high=True))
    zeta_pitch: float = _field(0.0, "-", "landing-gear damping ratio in pitch", Range(0.0, 1.0, open_high=True))
    # Dissimilar blades (spec section 5): one factor per blade, blade k at psi_k = Omega t + 2 pi k/N
    blade_damping_scale: tuple = _field(
        None, "-", "factor on each blade's elastomer damping (linear law C_eq = K''/omega_e; nonlinear law F and h1), "
        "one per blade (0: damper inoperative)", BLADE_FACTOR_RANGE)
    blade_stiffness_scale: tuple = _field(
        None, "-", "factor on each blade's elastomer in-phase stiffness (linear law K'; nonlinear law K1..K7; the "
        "blade's mode follows), one per blade (0: no elastomer)", BLADE_FACTOR_RANGE)

    def __post_init__(self):
        _check_bearingless(self)
        for name, inertia in (("I_x", self.I_x), ("I_y", self.I_y)):
            own = inertia - self.blades * self.xi_h**2
            if own <= 0:
                raise ValidationError(
                    f"{name} must exceed the blades' share N xi_h^2 = {self.blades * self.xi_h**2:g} "
                    f"(it is the total about the c.g.), got {inertia}", name
                )

    def replace(self, **changes) -> "Model":
        """A copy with ``changes`` (field names and values), validated.

        A change of ``blades`` resets a per-blade factor that is 1 on every
        blade (the default) to 1 on every blade of the new count.
        """
        return dataclasses.replace(self, **self._with_blades(changes))

    @property
    def elastomer_params(self) -> tuple:
        """``(K1, K3, K5, K7, F, h1)``, the order of the generated elastomer functions."""
        return (self.K1, self.K3, self.K5, self.K7, self.F, self.h1)

    @classmethod
    def load(cls, path, **overrides) -> "Model":
        """Read a TOML file of parameters of this configuration (bearingless rotor, pitch/roll support).

        Parameters
        ----------
        path : str or os.PathLike
            UTF-8 TOML file with any subset of the fields, or the name of a
            shipped model (``SHIPPED_MODELS``); unknown keys are errors. The
            key ``elastomer`` is the deprecated name of ``describing``; ``rotor``
            and ``support``, if given, must be this configuration's.
        **overrides
            Field values that replace the file's.

        Returns
        -------
        Model
            Validated; a file that cannot be read, is not UTF-8 TOML, holds bad
            values or is of another configuration (:func:`load_model` reads
            every configuration) raises ``ValidationError`` naming the file or
            the field.
        """
        path, data = read_config(path)
        if configuration_of(data) != (cls.rotor, cls.support):
            rotor, support = configuration_of(data)
            raise ValidationError(
                f"config file {path} is a model of rotor = {rotor} with support = {support}: this analysis supports "
                f"rotor = {cls.rotor} with support = {cls.support} only (groundres eigen supports "
                f"{describe_configurations()})", ("rotor", "support"),
            )
        data.pop("rotor", None)
        data.pop("support", None)
        if "elastomer" in data:  # the describing-function variant's name before it was "describing"
            if "describing" in data:
                raise ValidationError(f"config file {path}: give the describing-function variant once, as describing (elastomer is its old name)")
            warnings.warn(f"config file {path}: the key elastomer is deprecated, write describing = {data['elastomer']!r}", DeprecationWarning, stacklevel=2)
            data["describing"] = data.pop("elastomer")
        _check_keys(path, data, cls)
        return cls(**{**data, **overrides})


#: Fields that belong to one rotor or one support (the others, ``blades``, to every configuration).
ROTOR_FIELDS = {
    "bearingless": ("mass_per_length", "length", "alpha_nominal", "omega_nominal_rad_s", "modes", "xi1", "xi2", "amplitude",
                    "describing", "extrapolation", "calibrated_deflection_m", "K1", "K3", "K5", "K7", "F", "h1"),
    "articulated": ("blade_mass_kg", "blade_first_moment_kg_m", "blade_inertia_kg_m2", "hinge_offset_m",
                    "lag_spring_n_m_per_rad", "lag_damper_n_m_s_per_rad"),
}
#: The support's fields of each configuration ``(rotor, support)``: the bearingless rotor's pitch/roll
#: support is nondimensional (spec section 3), the articulated rotor's supports are in SI.
SUPPORT_FIELDS = {
    ("bearingless", "pitch_roll"): ("I_x", "I_y", "xi_h", "roll_frequency_hz", "pitch_frequency_hz", "zeta_roll", "zeta_pitch"),
    ("articulated", "hub_xy"): ("hub_mass_x_kg", "hub_mass_y_kg", "hub_stiffness_x_n_per_m", "hub_stiffness_y_n_per_m",
                                "hub_damping_x_n_s_per_m", "hub_damping_y_n_s_per_m"),
    ("articulated", "pitch_roll"): ("hub_height_m", "fuselage_pitch_inertia_kg_m2", "fuselage_roll_inertia_kg_m2",
                                    "pitch_stiffness_n_m_per_rad", "roll_stiffness_n_m_per_rad", "pitch_damping_n_m_s_per_rad",
                                    "roll_damping_n_m_s_per_rad"),
}
SUPPORT_FIELDS[("bearingless", "hub_xy")] = SUPPORT_FIELDS[("articulated", "hub_xy")]

#: The supports of the articulated rotor and their fields.
ARTICULATED_SUPPORT_FIELDS = {support: names for (rotor, support), names in SUPPORT_FIELDS.items() if rotor == "articulated"}

def field_owner(name):
    """``["rotor = <rotor>"]`` or ``["support = <support> of rotor = <rotor>"]`` of a field that belongs to one configuration's part; ``[]`` otherwise."""
    owner = [f"rotor = {rotor}" for rotor, names in ROTOR_FIELDS.items() if name in names]
    return owner + [f"support = {support} of rotor = {rotor}" for (rotor, support), names in SUPPORT_FIELDS.items() if name in names]


#: The shipped models, addressed by name (``--config hammond1974``): files ``runtime/models/<name>.toml``.
#: ``seed`` is today's defaults (``Model()``); ``hammond1974`` Hammond's articulated rotor on its
#: translating hub (J. American Helicopter Society 19(4), 1974), in SI.
SHIPPED_MODELS = ("seed", "hammond1974")


def model_path(config):
    """The file of ``config``: a path to a file, or the name of a shipped model (``SHIPPED_MODELS``).

    A file of that name in the working folder comes first; a name that is
    neither gives the path itself (its reader then says it cannot be read).
    """
    path = Path(config)
    if not path.exists() and str(config) in SHIPPED_MODELS:
        return Path(str(resources.files("groundres.runtime") / "models" / f"{config}.toml"))
    return path


def read_config(config):
    """``(path, data)`` of a model file (or shipped model name): the TOML as a ``dict``; ``ValidationError`` naming the file otherwise."""
    path = model_path(config)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as err:
        shipped = f" (the shipped models are {', '.join(SHIPPED_MODELS)})" if isinstance(err, FileNotFoundError) else ""
        raise ValidationError(f"cannot read config file {config}: {err.strerror}{shipped}") from err
    except UnicodeDecodeError as err:
        raise ValidationError(f"config file {path} is not UTF-8 text (TOML files are UTF-8): byte {err.start} is {err.object[err.start:err.start + 1]!r}") from err
    except tomllib.TOMLDecodeError as err:
        raise ValidationError(f"config file {path} is not valid TOML: {err}") from err
    return path, data


def configuration_of(data):
    """``(rotor, support)`` of a model file's data: its keys ``rotor``, ``support``, default the bearingless rotor on the pitch/roll support.

    Raises ``ValidationError`` naming the key for a value that is no rotor (``contract.ROTORS``) or no support (``contract.SUPPORTS``).
    """
    out = data.get("rotor", Model.rotor), data.get("support", Model.support)
    for name, value, allowed in (("rotor", out[0], ROTORS), ("support", out[1], SUPPORTS)):
        if not isinstance(value, str) or value not in allowed:
            raise ValidationError(f"{name} must be one of {', '.join(allowed)}, got {value!r}", name)
    return out


def _check_keys(path, data, cls, known=None):
    """``ValidationError`` for keys of ``data`` that are fields of another configuration (naming them), or no field at all.

    ``known``: the fields of the file's configuration (default every field of ``cls``).
    """
    known = set(known or {f.name for f in fields(cls)}) | {"rotor", "support"}
    rotor, support = configuration_of(data)
    misplaced = sorted(k for k in set(data) - known if field_owner(k))
    if misplaced:
        which = ", ".join(f"{k} ({field_owner(k)[0]})" for k in misplaced)
        raise ValidationError(
            f"config file {path}: {which} belong{'s' if len(misplaced) == 1 else ''} to another configuration than this "
            f"file's rotor = {rotor} with support = {support}", tuple(misplaced),
        )
    unknown = sorted(set(data) - known)
    if unknown:
        raise ValidationError(f"config file {path}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(known - {'rotor', 'support'}))}")


@dataclass(frozen=True)
class ArticulatedModel(_Fields):
    """An articulated rotor on a hub translating in x and y, or on a fuselage pitching and rolling (spec: articulated rotor), SI.

    Rigid blades on lag hinges at radius ``hinge_offset_m``. On ``support =
    "hub_xy"`` the hub moves in the rotor plane on springs and dampers, with
    the fuselage's own masses; on ``support = "pitch_roll"`` the fuselage
    pitches and rolls about its c.g. on the landing gear, with its own
    inertias, and moves the hub, ``hub_height_m`` above the c.g., by the
    angles times that height (the blades' masses enter through their kinetic
    energy on either). No aerodynamics, no gravity. Every physical field of
    the rotor and of its support (``ARTICULATED_SUPPORT_FIELDS``) must be
    given (a missing one is an error naming it and its range), a field of the
    other support is an error naming it; the blade's moments must satisfy
    ``S_b^2 <= m_b I_b`` (Cauchy-Schwarz: ``(int rho dm)^2 <= int dm int rho^2 dm``).
    The shipped ``hammond1974`` (``load_model("hammond1974")``) is Hammond's rotor.
    """

    rotor: str = _field("articulated", "-", "rotor: articulated (rigid blades on lag hinges)", choices=("articulated",))
    support: str = _field("hub_xy", "-", "support: hub_xy (hub translating in x and y) or pitch_roll (fuselage pitching and "
                          "rolling about its c.g.)", choices=tuple(ARTICULATED_SUPPORT_FIELDS))
    blades: int = _field(4, "-", "number of blades N (must match the generated code)", Range(3, 100))
    blade_mass_kg: float = _field(None, "kg", "blade mass m_b", Range(0.0, 1e5, "kg", open_low=True))
    blade_first_moment_kg_m: float = _field(None, "kg m", "blade first moment S_b about the lag hinge",
                                               Range(0.0, 1e6, "kg m", open_low=True))
    blade_inertia_kg_m2: float = _field(None, "kg m^2", "blade inertia I_b about the lag hinge",
                                           Range(0.0, 1e8, "kg m^2", open_low=True))
    hinge_offset_m: float = _field(None, "m", "lag hinge offset e from the shaft", Range(0.0, 100.0, "m"))
    lag_spring_n_m_per_rad: float = _field(None, "N m/rad", "lag spring k_lag (0: none)", Range(0.0, 1e10, "N m/rad"))
    lag_damper_n_m_s_per_rad: float = _field(None, "N m s/rad", "lag damper c_lag (0: none)", Range(0.0, 1e9, "N m s/rad"))
    hub_mass_x_kg: float = _field(None, "kg", "fuselage's own mass moving the hub in x (blades excluded)",
                                     Range(0.0, 1e8, "kg", open_low=True))
    hub_mass_y_kg: float = _field(None, "kg", "fuselage's own mass moving the hub in y (blades excluded)",
                                     Range(0.0, 1e8, "kg", open_low=True))
    hub_stiffness_x_n_per_m: float = _field(None, "N/m", "hub spring K_x", Range(0.0, 1e12, "N/m", open_low=True))
    hub_stiffness_y_n_per_m: float = _field(None, "N/m", "hub spring K_y", Range(0.0, 1e12, "N/m", open_low=True))
    hub_damping_x_n_s_per_m: float = _field(None, "N s/m", "hub damper C_x (0: none)", Range(0.0, 1e10, "N s/m"))
    hub_damping_y_n_s_per_m: float = _field(None, "N s/m", "hub damper C_y (0: none)", Range(0.0, 1e10, "N s/m"))
    hub_height_m: float = _field(None, "m", "hub height h above the fuselage's c.g.", Range(0.0, 100.0, "m", open_low=True))
    fuselage_pitch_inertia_kg_m2: float = _field(None, "kg m^2", "fuselage's own pitch inertia about its c.g. (blades excluded)",
                                                 Range(0.0, 1e9, "kg m^2", open_low=True))
    fuselage_roll_inertia_kg_m2: float = _field(None, "kg m^2", "fuselage's own roll inertia about its c.g. (blades excluded)",
                                                Range(0.0, 1e9, "kg m^2", open_low=True))
    pitch_stiffness_n_m_per_rad: float = _field(None, "N m/rad", "landing-gear pitch spring", Range(0.0, 1e12, "N m/rad", open_low=True))
    roll_stiffness_n_m_per_rad: float = _field(None, "N m/rad", "landing-gear roll spring", Range(0.0, 1e12, "N m/rad", open_low=True))
    pitch_damping_n_m_s_per_rad: float = _field(None, "N m s/rad", "landing-gear pitch damper (0: none)", Range(0.0, 1e11, "N m s/rad"))
    roll_damping_n_m_s_per_rad: float = _field(None, "N m s/rad", "landing-gear roll damper (0: none)", Range(0.0, 1e11, "N m s/rad"))
    # Dissimilar blades: one factor per blade, blade k at psi_k = Omega t + 2 pi k/N
    blade_damping_scale: tuple = _field(
        None, "-", "factor on each blade's lag damper c_lag, one per blade (0: damper inoperative)", BLADE_FACTOR_RANGE)
    blade_stiffness_scale: tuple = _field(
        None, "-", "factor on each blade's lag spring k_lag, one per blade", BLADE_FACTOR_RANGE)

    def __post_init__(self):
        if self.support not in ARTICULATED_SUPPORT_FIELDS:
            raise ValidationError(f"support must be one of {', '.join(ARTICULATED_SUPPORT_FIELDS)}, got {self.support!r}", "support")
        others = [name for support, names in ARTICULATED_SUPPORT_FIELDS.items() if support != self.support for name in names]
        given = [name for name in others if getattr(self, name) is not None]
        if given:
            raise ValidationError(
                f"{', '.join(given)} belong{'s' if len(given) == 1 else ''} to another support than this model's: rotor = "
                f"articulated with support = {self.support} has {', '.join(ARTICULATED_SUPPORT_FIELDS[self.support])}", tuple(given),
            )
        for f in fields(self):
            if f.name in BLADE_FACTORS:
                object.__setattr__(self, f.name, _blade_factor(f.name, getattr(self, f.name), self.blades))
                continue
            if f.name in others:
                continue
            value = getattr(self, f.name)
            if value is None:
                raise _missing(self, f.name)
            value = _coerce(f, value)
            object.__setattr__(self, f.name, value)
            if f.metadata["range"] is not None:
                f.metadata["range"].check(f.name, value)
            if f.metadata["choices"] is not None and value not in f.metadata["choices"]:
                raise ValidationError(f"{f.name} must be one of {', '.join(f.metadata['choices'])}, got {value!r}", f.name)
        m_b, S_b, I_b = self.blade_mass_kg, self.blade_first_moment_kg_m, self.blade_inertia_kg_m2
        if S_b**2 > m_b * I_b * (1 + 1e-12):
            raise ValidationError(
                f"blade_first_moment_kg_m, blade_mass_kg and blade_inertia_kg_m2 must satisfy S_b^2 <= m_b I_b (no mass "
                f"distribution has more), got S_b^2 = {S_b**2:g} > m_b I_b = {m_b * I_b:g}",
                ("blade_first_moment_kg_m", "blade_mass_kg", "blade_inertia_kg_m2"),
            )

    def replace(self, **changes) -> "ArticulatedModel":
        """A copy with ``changes`` (field names and values), validated; a field of another configuration is a ``ValidationError``."""
        own = {f.name for f in fields(self)}
        for name in changes:
            if name not in own and field_owner(name):
                getattr(self, name)  # the ValidationError of a field of another configuration
        return dataclasses.replace(self, **self._with_blades(changes))

    @classmethod
    def load(cls, path, **overrides) -> "ArticulatedModel":
        """Read a TOML model file of this rotor (keys ``rotor = "articulated"``, ``support``, the fields of both).

        Parameters
        ----------
        path : str or os.PathLike
            File or shipped model name (``SHIPPED_MODELS``).
        **overrides
            Field values that replace the file's.

        Returns
        -------
        ArticulatedModel
        """
        path, data = read_config(path)
        _, support = configuration_of(data)
        others = {name for s, names in ARTICULATED_SUPPORT_FIELDS.items() if s != support for name in names}
        _check_keys(path, data, cls, known={f.name for f in fields(cls)} - others)
        return cls(**{**data, **overrides})


def _bearingless_hub_fields():
    """``make_dataclass`` fields of ``BearinglessHubModel``: ``Model``'s but its support's, then the translating hub's."""
    pitch_roll = SUPPORT_FIELDS[("bearingless", "pitch_roll")]
    hub = {f.name: f for f in fields(ArticulatedModel)}
    chosen = [f for f in fields(Model) if f.name not in pitch_roll] + [hub[name] for name in SUPPORT_FIELDS[("bearingless", "hub_xy")]]
    return [(f.name, f.type, field(default=f.default, metadata=f.metadata)) for f in chosen]


def _bearingless_hub_post_init(self):
    _check_bearingless(self)


#: The bearingless rotor (``Model``'s blade, torque tube and elastomer fields, defaults and
#: checks) on the hub translating in x and y (``ArticulatedModel``'s hub fields, SI, required).
BearinglessHubModel = dataclasses.make_dataclass(
    "BearinglessHubModel", _bearingless_hub_fields(), bases=(_Fields,), frozen=True,
    namespace={
        "__doc__": """The bearingless rotor on a hub translating in x and y (``rotor = "bearingless"``, ``support = "hub_xy"``).

    The rotor's fields are ``Model``'s (nondimensional where ``Model``'s are), the hub's are in SI and
    have no defaults, as ``ArticulatedModel``'s: the fuselage's own masses, springs and dampers of the
    hub in x and y (the blades' masses enter through their kinetic energy). Build it from a model
    file (``load_model``) or from a ``Model``'s rotor and the hub's fields.
    """,
        "__post_init__": _bearingless_hub_post_init,
        "rotor": "bearingless", "support": "hub_xy",
        "replace": Model.replace, "elastomer_params": Model.elastomer_params, "load": Model.__dict__["load"],
        "__module__": __name__,
    },
)

#: The model class of each configuration ``(rotor, support)`` (``contract.CONFIGURATIONS``).
MODEL_CLASSES = {("bearingless", "pitch_roll"): Model, ("bearingless", "hub_xy"): BearinglessHubModel,
                 **{("articulated", s): ArticulatedModel for s in ARTICULATED_SUPPORT_FIELDS}}



def load_model(config, **overrides):
    """The model of a TOML file (or shipped model name, ``SHIPPED_MODELS``), of whatever configuration it gives.

    Parameters
    ----------
    config : str or os.PathLike
        A model file; its keys ``rotor``, ``support`` (default ``"bearingless"``,
        ``"pitch_roll"``) choose the class (``MODEL_CLASSES``).
    **overrides
        Field values that replace the file's.

    Returns
    -------
    Model or ArticulatedModel

    Raises
    ------
    ValidationError
        For a file that cannot be read, a ``rotor`` or ``support`` that is
        none (naming the key and the allowed ones), fields of another
        configuration (naming them), missing or bad values (naming the field
        and its range).
    """
    _, data = read_config(config)
    return MODEL_CLASSES[configuration_of(data)].load(config, **overrides)


def _coerce(f, value):
    """``value`` of field ``f`` as its type: NumPy scalars become ``int``/``float``; wrong types raise."""
    kind = {"int": int, "float": float, "str": str}.get(f.type, f.type)
    if kind is int and isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return int(value)
    if kind is float and isinstance(value, numbers.Real) and not isinstance(value, bool):
        value = float(value)
        if not math.isfinite(value):
            raise ValidationError(f"{f.name} must be a finite number, got {value}", f.name)
        return value
    if kind is str and isinstance(value, str):
        return value
    raise ValidationError(f"{f.name} must be of type {kind.__name__}, got {value!r}", f.name)


def _missing(model, name):
    """The ``ValidationError`` of a field without a default that was not given."""
    return ValidationError(f"{name} is missing: rotor = {model.rotor} with support = {model.support} needs it "
                           f"({allowed_values(name, type(model))})", name)


def _check_bearingless(model):
    """Coerce and check the fields of a bearingless rotor's model (``Model``, ``BearinglessHubModel``), in place.

    Every field in its range and of its choices (a field ``None`` is missing:
    its support's fields have no defaults), the per-blade factors one per
    blade, and ``0 < xi1 < xi2 < 1``.
    """
    for f in fields(model):
        if f.name in BLADE_FACTORS:
            continue  # their length is the number of blades, checked first
        if getattr(model, f.name) is None and f.default is None:  # a field without a default (the hub's)
            raise _missing(model, f.name)
        value = _coerce(f, getattr(model, f.name))
        object.__setattr__(model, f.name, value)
        allowed = f.metadata["range"]
        if allowed is not None:
            allowed.check(f.name, value)
    for name in BLADE_FACTORS:
        object.__setattr__(model, name, _blade_factor(name, getattr(model, name), model.blades))
    if not model.xi1 < model.xi2:
        raise ValidationError(f"xi1 and xi2 must satisfy 0 < xi1 < xi2 < 1, got xi1={model.xi1}, xi2={model.xi2}", ("xi1", "xi2"))
    for f in fields(model):
        choices = f.metadata["choices"]
        if choices is not None and getattr(model, f.name) not in choices:
            raise ValidationError(f"{f.name} must be one of {', '.join(choices)}, got {getattr(model, f.name)!r}", f.name)


def _blade_factor(name, value, blades):
    """A per-blade factor as a tuple of ``blades`` floats, each in ``BLADE_FACTOR_RANGE``; ``None`` is 1 for every blade."""
    if value is None:
        return (1.0,) * blades
    wanted = f"{name} must be {blades} numbers >= 0, one per blade (blade k at psi_k = Omega t + 2 pi k/{blades})"
    try:
        import numpy as np  # accepts NumPy arrays and sequences alike; ``Model`` is built after NumPy is loaded anyway

        if isinstance(value, (str, bytes, dict)) or np.ndim(value) != 1:
            raise TypeError
        entries = list(value)
        if any(isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real) for v in entries):
            raise TypeError
    except (TypeError, ValueError):
        raise ValidationError(f"{wanted}, got {value!r}", name) from None
    entries = [float(v) for v in entries]
    if len(entries) != blades:
        raise ValidationError(f"{wanted}, got {len(entries)} number{'s' if len(entries) != 1 else ''}", name)
    bad = [k for k, v in enumerate(entries) if not (math.isfinite(v) and BLADE_FACTOR_RANGE.contains(v))]
    if bad:
        raise ValidationError(f"{wanted}, got {entries[bad[0]]:g} for blade {bad[0]}", name)
    return tuple(entries)


def _parameters_section(cls):
    """A numpydoc ``Parameters`` section listing every field with its unit, range and default."""
    lines = ["", "    Parameters", "    ----------"]
    for f in fields(cls):
        if f.name in BLADE_FACTORS:
            lines.append(f"    {f.name} : sequence of float, default 1 for every blade")
            lines.append(f"        {f.metadata['help']}; every entry {f.metadata['range'].describe(f.name)}.")
            continue
        kind = f.type.__name__ if isinstance(f.type, type) else f.type
        lines.append(f"    {f.name} : {kind}, default {f.default!r}")
        allowed = allowed_values(f.name, cls)
        lines.append(f"        {f.metadata['help']}; {allowed}.")
    return "\n".join(lines) + "\n"


def allowed_values(name: str, cls=Model) -> str:
    """What a field of ``cls`` (default ``Model``) allows, e.g. ``1e-10 <= amplitude <= 0.01`` or ``one of exact, published``."""
    f = {f.name: f for f in fields(cls)}[name]
    if f.metadata["range"] is not None:
        return f.metadata["range"].describe(f.name)
    return f"one of {', '.join(f.metadata['choices'])}"


# The fields' documentation is their metadata: the docstring's Parameters section is written from it.
Model.__doc__ += _parameters_section(Model)
ArticulatedModel.__doc__ += _parameters_section(ArticulatedModel)
BearinglessHubModel.__doc__ += _parameters_section(BearinglessHubModel)


#: Allowed ranges of the physical inputs of the analysis functions that are
#: not ``Model`` fields, by Python parameter name (the command line's flags
#: carry the same names).
INPUT_RANGES = {
    "rpm": Range(1.0, 10000.0, "rpm", meaning="rotor speed of every analysis (operating_point.check_rpm): eigen_sweep, "
                 "the isolated blade; --rpm of every command; simulate and the maps from 10 rpm "
                 "(timedomain.constants.RPM_RANGE)"),
    "amplitude_m": Range(1e-9, 0.1, "m", meaning="elastomer amplitude X (first harmonic of its deflection); "
                         "elastomer.describing_functions, hysteresis_loop; also D = X L of Model.amplitude "
                         "(the polynomial is fitted to 2 mm: beyond, a warning)"),
    "amplitude_mm": Range(1e-6, 100.0, "mm", meaning="the same in mm; elastomer.describing_table, hysteresis_loops, "
                          "groundres elastomer/hysteresis --amplitude-mm"),
    "frequency_rad_s": Range(1e-3, 1e6, "rad/s", meaning="drive frequency of a hysteresis loop, also the hysteretic "
                             "element's omega; hysteresis_loop(s), groundres hysteresis --frequency-rad-s"),
    "samples": Range(16, 1 << 20, meaning="samples per cycle of a hysteresis loop, even; groundres hysteresis --samples"),
    "tip_amplitude": Range(1e-8, 1.0, zero=True, meaning="isolated blade's tip amplitude v_tip (first harmonic of the "
                           "tip deflection over L, nondimensional); isolated_lag.frequency_amplitude, "
                           "groundres frequency-amplitude --tip-amplitude"),
}


#: Landing-gear damping ratios of the time-domain studies (spec section 4).
TIME_DOMAIN_DAMPING = {"zeta_roll": 0.082, "zeta_pitch": 0.0529}


def time_domain_model(**changes) -> Model:
    """The default model of the time-domain studies: the spec's baseline with the landing-gear damping of spec section 4.

    The linear studies' default is ``Model()`` (no support damping, the
    published baseline); the time-domain studies (``simulate``, the stability
    map, their commands and report sections) start from this one. A model
    passed by the user is always used as given.

    Parameters
    ----------
    **changes
        ``Model`` fields to set, applied after the damping (so
        ``time_domain_model(zeta_roll=0.0)`` has no roll damping).

    Returns
    -------
    Model
        ``Model(zeta_roll=0.082, zeta_pitch=0.0529, **changes)``.
    """
    return Model(**{**TIME_DOMAIN_DAMPING, **changes})


def help_text(name: str) -> str:
    """``help [unit]; allowed range (default value)`` of a ``Model`` field, for ``--help``."""
    f = {f.name: f for f in fields(Model)}[name]
    unit = "" if f.metadata["unit"] == "-" else f" [{f.metadata['unit']}]"
    if name in BLADE_FACTORS:
        return f"{f.metadata['help']}; every entry {f.metadata['range'].condition(name)} (default 1 on every blade)"
    allowed = f"; {f.metadata['range'].condition(name)}" if f.metadata["range"] else ""
    return f"{f.metadata['help']}{unit}{allowed} (default {f.default})"
