"""The parameters a design study varies: their allowed intervals and the ties between them.

A stability plane or an optimization varies scalar model fields and uniform
per-blade factors (``model_points.variable_fields``: the seed's ``Model``'s,
or an ``ArticulatedModel``'s SI fields of its rotor and support). Two pieces
of bookkeeping are common to both:

- ``field_interval``: the interval a field may take on its own, so that a box
  given by the user can be refused at the door: the ``parameters.Range`` that
  the model's class checks it against. ``test_design_space`` checks every
  interval against ``Model`` and ``ArticulatedModel``.
- ``Tie``: ``target = factor * source``, e.g. ``zeta_pitch = 0.645 zeta_roll``
  (one landing-gear damper design scaled in both axes) or
  ``hub_damping_y_n_s_per_m = 0.5 hub_damping_x_n_s_per_m`` (Hammond's
  ``C_y = C_x/2``). The target then follows its source at every point, and
  its own interval becomes a constraint on the source.

Constraints between fields (``xi1 < xi2``, a tied damping ratio below 1,
``I_x > N xi_h^2``, ``K'(X) > 0``) are not intervals: a plane marks the points
that break them (``model_points.point_validity``) and the optimizer states the
linear ones as constraints (``linear_constraints``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .errors import ValidationError
from .model_points import UNIFORM_BLADE_FACTORS, check_field_name
from .parameters import Model, Range

#: Least gap ``xi2 - xi1`` the optimizer keeps between the stations.
STATION_GAP = 1e-3


def field_interval(name: str, model=None) -> Range:
    """The ``parameters.Range`` a field may take on its own: the one the model's class checks (a uniform per-blade factor: ``>= 0``).

    ``model``: a ``Model`` or ``ArticulatedModel`` (default the seed's
    configuration); a field of another configuration is a ``ValidationError``
    naming it and its configuration.
    """
    check_field_name(name, model=model)
    if name in UNIFORM_BLADE_FACTORS:
        return Range(0.0, math.inf, open_high=True)
    return (Model if model is None else type(model)).ranges()[name]


def check_box(name: str, low: float, high: float, parameter: str | None = None, model=None) -> None:
    """Raise ``ValidationError`` unless ``low < high`` both lie in ``field_interval(name, model)``."""
    interval = field_interval(name, model)
    where = f"{parameter}: " if parameter else ""
    if not (math.isfinite(low) and math.isfinite(high)) or not low < high:
        raise ValidationError(f"{where}{name} must range over low < high, both finite, got {low:g} to {high:g}", name)
    for value in (low, high):
        if not interval.contains(value):
            raise ValidationError(f"{where}{name} = {value:g} is outside the field's range {interval.condition(name)}", name)


@dataclass(frozen=True)
class Tie:
    """``target = factor * source`` at every point of a study."""

    target: str
    factor: float
    source: str

    @classmethod
    def parse(cls, text: str) -> Tie:
        """``"zeta_pitch=0.645*zeta_roll"`` (or ``...=zeta_roll*0.645``, or ``...=zeta_roll``)."""
        number = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
        match = re.fullmatch(rf"\s*(\w+)\s*=\s*(?:({number})\s*\*\s*([A-Za-z_]\w*)|([A-Za-z_]\w*)\s*\*\s*({number})|([A-Za-z_]\w*))\s*", text)
        if not match:
            raise ValidationError(f"tie {text!r} must read TARGET=FACTOR*SOURCE, e.g. zeta_pitch=0.645*zeta_roll", "ties")
        target, factor_a, source_a, source_b, factor_b, source_c = match.groups()
        return cls(target, float(factor_a or factor_b or 1.0), source_a or source_b or source_c)

    def describe(self) -> str:
        """E.g. ``zeta_pitch = 0.645 zeta_roll``."""
        return f"{self.target} = {self.factor:g} {self.source}"


def check_ties(ties: Sequence[Tie], varied: Sequence[str], model=None) -> None:
    """Raise ``ValidationError`` unless ``ties`` are consistent with the ``varied`` field names.

    Each target and source is a variable field of ``model``'s configuration
    (default the seed's), the source is varied, the target is neither varied
    nor tied twice, and the factor is finite.
    """
    targets = [tie.target for tie in ties]
    for tie in ties:
        for name in (tie.target, tie.source):
            check_field_name(name, "ties", model)
        if not math.isfinite(tie.factor):
            raise ValidationError(f"tie {tie.describe()}: the factor must be finite", "ties")
        if tie.target in varied:
            raise ValidationError(f"tie {tie.describe()}: {tie.target} is varied; a tied field follows its source", "ties")
        if targets.count(tie.target) > 1:
            raise ValidationError(f"{tie.target} is tied more than once", "ties")
        if tie.source not in varied:
            raise ValidationError(
                f"tie {tie.describe()}: the source {tie.source} must be one of the varied fields ({', '.join(varied)})", "ties"
            )


def with_ties(values: dict, ties: Sequence[Tie]) -> dict:
    """``values`` (field -> array or expression) with each tie's target added as ``factor * source``."""
    return {**values, **{tie.target: tie.factor * values[tie.source] for tie in ties}}


def linear_constraints(model: Model, names: Sequence[str], ties: Sequence[Tie]) -> tuple[np.ndarray, np.ndarray, list]:
    """Linear constraints ``g(p) = a + B p >= 0`` of the optimizer over the fields ``names``.

    ``xi2 - xi1 >= STATION_GAP`` when a station is varied or tied, and the
    interval of each tied target, ``low <= factor * source <= high`` (an open
    end with a relative margin of 1e-9). Returns ``(a, B, labels)`` with
    ``B`` of shape ``(n_constraints, len(names))``.
    """
    index = {name: i for i, name in enumerate(names)}

    tied = {tie.target: tie for tie in ties}

    def affine(name):
        """``(constant, coefficients)`` of a field's value in ``p``."""
        coefficients = np.zeros(len(names))
        if name in tied:
            coefficients[index[tied[name].source]] = tied[name].factor
        elif name in index:
            coefficients[index[name]] = 1.0
        else:
            return float(getattr(model, name)), coefficients
        return 0.0, coefficients

    rows = []
    moving = set(names) | {tie.target for tie in ties}
    if moving & {"xi1", "xi2"}:
        (c2, b2), (c1, b1) = affine("xi2"), affine("xi1")
        rows.append((c2 - c1 - STATION_GAP, b2 - b1, f"xi2 - xi1 >= {STATION_GAP:g}"))
    for tie in ties:
        interval = field_interval(tie.target, model)
        constant, coefficients = affine(tie.target)
        if interval.low > -math.inf:
            margin = 1e-9 * max(1.0, abs(interval.low)) if interval.open_low else 0.0
            rows.append((constant - interval.low - margin, coefficients, f"{tie.describe()} within {interval.condition(tie.target)}"))
        if interval.high < math.inf:
            margin = 1e-9 * max(1.0, abs(interval.high)) if interval.open_high else 0.0
            rows.append((interval.high - margin - constant, -coefficients, f"{tie.describe()} within {interval.condition(tie.target)}"))
    if not rows:
        return np.zeros(0), np.zeros((0, len(names))), []
    constants, matrix, labels = zip(*rows)
    return np.array(constants), np.array(matrix), list(labels)
