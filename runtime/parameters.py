"""The model's parameters: the spec's defaults, their ranges, TOML files.

Dimensional inputs carry their units in the name (``_hz``, ``_rad_s``);
``amplitude`` is the elastomer's nondimensional deformation amplitude
``X = D/L`` (the baseline ``X = 0.00015`` is ``D = X L = 0.99 mm``); ``I_x``,
``I_y`` are the fuselage's totals about the c.g. over ``m L^3``.
"""

import dataclasses
import math
import tomllib
import warnings
from dataclasses import dataclass, field, fields

import tomli_w

from .contract import DESCRIBING_VARIANTS as ELASTOMER_VARIANTS
from .errors import ValidationError


def _positive(name, value):
    if not value > 0:
        return f"{name} must be > 0, got {value}"


def _non_negative(name, value):
    if not value >= 0:
        return f"{name} must be >= 0, got {value}"


@dataclass(frozen=True)
class Model:
    """A bearingless rotor on a fuselage. Defaults: spec sections 1-3, baseline."""

    # Blade (spec section 2)
    mass_per_length: float = field(default=9.7, metadata={"unit": "kg/m", "check": _positive})
    length: float = field(default=6.6, metadata={"unit": "m", "check": _positive})
    alpha_nominal: float = field(default=0.0301, metadata={"unit": "-", "help": "EI/(m Omega^2 L^4) at omega_nominal", "check": _positive})
    omega_nominal_rad_s: float = field(default=32.8, metadata={"unit": "rad/s", "check": _positive})
    blades: int = field(default=4, metadata={"unit": "-", "help": "number of blades (must match generated/)"})
    modes: int = field(default=8, metadata={"unit": "-", "help": "comparison functions in Rayleigh-Ritz"})
    # Torque tube and elastomer (spec sections 1-2)
    xi1: float = field(default=0.1, metadata={"unit": "-", "help": "elastomer station x/L"})
    xi2: float = field(default=0.25, metadata={"unit": "-", "help": "torque-tube attachment x/L"})
    amplitude: float = field(default=0.00015, metadata={"unit": "-", "help": "elastomer amplitude X = D/L", "check": _positive})
    describing: str = field(default="exact", metadata={"unit": "-", "help": "describing-function variant of K': exact (harmonic balance) or published"})
    K1: float = field(default=2.6739e6, metadata={"unit": "N/m", "check": _positive})
    K3: float = field(default=1.3152e12, metadata={"unit": "N/m^3", "check": _non_negative})
    K5: float = field(default=3.5195e17, metadata={"unit": "N/m^5", "check": _non_negative})
    K7: float = field(default=3.17625e22, metadata={"unit": "N/m^7", "check": _non_negative})
    F: float = field(default=4.7973e2, metadata={"unit": "N", "check": _non_negative})
    h1: float = field(default=4.5691e5, metadata={"unit": "N/m", "check": _non_negative})
    # Fuselage and landing gear (spec section 3)
    I_x: float = field(default=1.0511, metadata={"unit": "-", "help": "roll inertia about c.g. / (m L^3)", "check": _positive})
    I_y: float = field(default=3.1023, metadata={"unit": "-", "help": "pitch inertia about c.g. / (m L^3)", "check": _positive})
    xi_h: float = field(default=0.2, metadata={"unit": "-", "help": "hub height above c.g. / L", "check": _non_negative})
    roll_frequency_hz: float = field(default=4.0, metadata={"unit": "Hz", "check": _positive})
    pitch_frequency_hz: float = field(default=2.0, metadata={"unit": "Hz", "check": _positive})
    zeta_roll: float = field(default=0.0, metadata={"unit": "-", "help": "landing-gear damping ratio in roll"})
    zeta_pitch: float = field(default=0.0, metadata={"unit": "-", "help": "landing-gear damping ratio in pitch"})

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            expected = int if f.type in (int, "int") else str if f.type in (str, "str") else float
            if expected is float and isinstance(value, int) and not isinstance(value, bool):
                object.__setattr__(self, f.name, float(value))
                value = float(value)
            if not isinstance(value, expected) or isinstance(value, bool):
                raise ValidationError(f"{f.name} must be of type {expected.__name__}, got {value!r}")
            if expected is float and not math.isfinite(value):
                raise ValidationError(f"{f.name} must be a finite number, got {value}")
            check = f.metadata.get("check")
            message = check and check(f.name, value)
            if message:
                raise ValidationError(message)
        if not 0 < self.xi1 < self.xi2 < 1:
            raise ValidationError(f"xi1 and xi2 must satisfy 0 < xi1 < xi2 < 1, got xi1={self.xi1}, xi2={self.xi2}")
        if self.blades < 3:
            raise ValidationError(f"blades must be >= 3, got {self.blades}")
        if self.modes < 1:
            raise ValidationError(f"modes must be >= 1, got {self.modes}")
        if self.describing not in ELASTOMER_VARIANTS:
            raise ValidationError(f"describing must be one of {', '.join(ELASTOMER_VARIANTS)}, got {self.describing!r}", "describing")
        for name in ("zeta_roll", "zeta_pitch"):
            if not 0 <= getattr(self, name) < 1:
                raise ValidationError(f"{name} must satisfy 0 <= {name} < 1, got {getattr(self, name)}")
        for name, inertia in (("I_x", self.I_x), ("I_y", self.I_y)):
            own = inertia - self.blades * self.xi_h**2
            if own <= 0:
                raise ValidationError(
                    f"{name} must exceed the blades' share N xi_h^2 = {self.blades * self.xi_h**2:g} "
                    f"(it is the total about the c.g.), got {inertia}"
                )

    def replace(self, **changes):
        """A copy with ``changes``, validated."""
        return dataclasses.replace(self, **changes)

    @property
    def elastomer_params(self):
        """``(K1, K3, K5, K7, F, h1)``, the order of the generated elastomer functions."""
        return (self.K1, self.K3, self.K5, self.K7, self.F, self.h1)

    def to_dict(self):
        return dataclasses.asdict(self)

    def describe(self, skip=(), only=None):
        """``name=value`` of every parameter (or of ``only``) but those in ``skip``, for captions."""
        items = [(k, v) for k, v in self.to_dict().items() if k not in skip and (only is None or k in only)]
        return ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in items)

    def save(self, path):
        """Write the parameters to a TOML file."""
        with open(path, "wb") as fh:
            tomli_w.dump(self.to_dict(), fh)

    @classmethod
    def load(cls, path, **overrides):
        """Read a TOML file of parameters (any subset of the fields); unknown keys are errors."""
        try:
            with open(path, "rb") as fh:
                data = tomllib.load(fh)
        except OSError as err:
            raise ValidationError(f"cannot read config file {path}: {err.strerror}") from err
        except tomllib.TOMLDecodeError as err:
            raise ValidationError(f"config file {path} is not valid TOML: {err}") from err
        if "elastomer" in data:  # the describing-function variant's name before it was "describing"
            if "describing" in data:
                raise ValidationError(f"config file {path}: give the describing-function variant once, as describing (elastomer is its old name)")
            warnings.warn(f"config file {path}: the key elastomer is deprecated, write describing = {data['elastomer']!r}", DeprecationWarning, stacklevel=2)
            data["describing"] = data.pop("elastomer")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValidationError(f"config file {path}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(known))}")
        return cls(**{**data, **overrides})


#: Landing-gear damping ratios of the time-domain studies (spec section 4).
TIME_DOMAIN_DAMPING = {"zeta_roll": 0.082, "zeta_pitch": 0.0529}


def time_domain_model(**changes):
    """The default model of the time-domain studies: the spec's baseline with the landing-gear damping of spec section 4.

    ``Model(zeta_roll=0.082, zeta_pitch=0.0529)``, then ``changes``. The
    linear studies' default is ``Model()`` (no support damping, the published
    baseline); the time-domain studies (``simulate``, the stability map, their
    commands and report sections) start from this one. A model passed by the
    user is always used as given.
    """
    return Model(**{**TIME_DOMAIN_DAMPING, **changes})


def help_text(name):
    """``help [unit], default value`` of a parameter, for the CLI."""
    f = {f.name: f for f in fields(Model)}[name]
    bits = [f.metadata.get("help", name)]
    if f.metadata.get("unit", "-") != "-":
        bits.append(f"[{f.metadata['unit']}]")
    return " ".join(bits) + f" (default {f.default})"
