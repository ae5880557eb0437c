"""The model at many points: scalar fields given as arrays, and which points are valid.

A study over parameters (a plane of ``zeta_roll x K1``, an optimization over
``xi1, xi2``, or over the articulated rotor's ``lag_damper_n_m_s_per_rad x
hub_damping_x_n_s_per_m``) evaluates one model with some of its scalar fields
replaced by arrays, one entry per point. ``ModelPoints`` is that model. It
reads like the model (a ``Model`` or an ``ArticulatedModel``), so the
functions of ``operating_point``, ``elastomer``, ``eigen`` and
``articulated`` take it where they take a model: the given fields are arrays
that broadcast against each other and against the rotor speeds, every other
field is the model's. The entries may also be CasADi expressions; the same
functions then build the symbolic chain that ``sensitivity`` differentiates.

The fields a study may vary are the model's configuration's
(``variable_fields``): a field of another configuration is refused naming the
configuration it belongs to.

Which points are valid is decided by the model's class itself:
``point_validity`` builds the model of every distinct point (so every check
applies: ``0 < xi1 < xi2 < 1``, damping ratios in ``[0, 1)``, positive
stiffnesses, the articulated blade's ``S_b^2 <= m_b I_b``, ...) and then, for
the bearingless rotor, checks the elastomer's equivalent stiffness
``K'(X L) > 0``. A point that breaks a constraint is reported with the
reason, not raised, so that a plane can mark it and go on.
"""

from __future__ import annotations

from dataclasses import fields as dataclass_fields

import casadi as ca
import numpy as np

from .contract import ELASTOMER_PARAMETERS
from .elastomer import equivalent_elastomer, range_warnings
from .errors import ValidationError
from .parameters import BLADE_FACTORS, Model, field_owner

#: Scalar (float) fields of ``Model``: the ones a study may give as arrays.
SCALAR_FIELDS = tuple(f.name for f in dataclass_fields(Model) if f.type in (float, "float"))

#: Per-blade factors of ``Model`` (lists of length ``blades``) that a study varies as one
#: number applied to every blade. A point holds such a factor as an array of shape
#: ``P + (blades,)``, constant along its last axis, as a ``Model`` holds a list.
#: Adding a factor once ``Model`` has it is adding its name here.
UNIFORM_BLADE_FACTORS = BLADE_FACTORS

#: Every name a study of the seed's configuration (``Model``) may vary.
VARIABLE_FIELDS = SCALAR_FIELDS + UNIFORM_BLADE_FACTORS


def variable_fields(model=None) -> tuple:
    """The names a study of ``model``'s configuration may vary: its scalar fields and the uniform per-blade factors.

    Parameters
    ----------
    model : Model, ArticulatedModel or BearinglessHubModel, optional
        Default the seed's configuration (``VARIABLE_FIELDS``). An
        ``ArticulatedModel`` has its rotor's and its support's SI fields
        (``blade_mass_kg`` ... ``lag_damper_n_m_s_per_rad``, then
        ``hub_mass_x_kg`` ... on ``hub_xy`` or ``hub_height_m`` ... on
        ``pitch_roll``), not the other support's.

    Returns
    -------
    tuple of str
    """
    if model is None or type(model) is Model:
        return VARIABLE_FIELDS
    scalars = tuple(f.name for f in dataclass_fields(model) if f.type in (float, "float") and getattr(model, f.name) is not None)
    return scalars + UNIFORM_BLADE_FACTORS


def check_field_name(name: str, parameter: str | None = None, model=None) -> None:
    """Raise ``ValidationError`` unless ``name`` is in ``variable_fields(model)``.

    A field of another configuration (``xi1`` for the articulated rotor,
    ``lag_damper_n_m_s_per_rad`` for the seed) is named with the
    configuration it belongs to.
    """
    allowed = variable_fields(model)
    if name in allowed:
        return
    owner = field_owner(name)
    configuration = Model if model is None else model
    own = name in {f.name for f in dataclass_fields(configuration)} and getattr(configuration, name, None) is not None
    if owner and not own:
        raise ValidationError(
            f"{name!r} is a field of {' and of '.join(owner)}, not of this model's rotor = {configuration.rotor} with "
            f"support = {configuration.support}; allowed: {', '.join(allowed)}", parameter or name
        )
    raise ValidationError(f"{name!r} is not a scalar model field; allowed: {', '.join(allowed)}", parameter or name)


def _is_symbolic(value):
    return isinstance(value, (ca.MX, ca.SX))


class ModelPoints:
    """A ``Model`` with some scalar fields given at many points.

    Every attribute of the model is readable: a given field as its array (a
    uniform per-blade factor as ``P + (blades,)``), any other as the model's.

    Parameters
    ----------
    model : Model or ArticulatedModel
        The fields not given.
    **fields : array_like or casadi.MX
        Values of fields in ``variable_fields(model)``; NumPy arrays broadcast
        together (shape ``P``), CasADi expressions are kept as they are.
    """

    def __init__(self, model: Model, **fields):
        for name in fields:
            if name not in variable_fields(model) and field_owner(name):
                getattr(model, name)  # a field of another configuration: the model's error, naming the analysis' configuration
            check_field_name(name, model=model)
        self.model = model
        self.fields = {}
        for name, value in fields.items():
            value = value if _is_symbolic(value) else np.asarray(value, dtype=float)
            if name in UNIFORM_BLADE_FACTORS and not _is_symbolic(value):
                value = np.repeat(value[..., None], model.blades, axis=-1)
            self.fields[name] = value

    def __getattr__(self, name):
        given = self.__dict__.get("fields", {})
        if name in given:
            return given[name]
        return getattr(self.__dict__["model"], name)

    @property
    def shape(self) -> tuple:
        """Broadcast shape ``P`` of the numeric fields given (``()`` if none)."""
        shapes = [v.shape[:-1] if n in UNIFORM_BLADE_FACTORS else v.shape for n, v in self.fields.items() if not _is_symbolic(v)]
        return np.broadcast_shapes(*shapes) if shapes else ()

    @property
    def elastomer_params(self):
        """``(K1, K3, K5, K7, F, h1)`` per point: ``P + (6,)`` if any is given, else the model's tuple."""
        values = [getattr(self, name) for name in ELASTOMER_PARAMETERS]
        if not any(name in self.fields for name in ELASTOMER_PARAMETERS):
            return self.model.elastomer_params
        if any(_is_symbolic(v) for v in values):
            return ca.vertcat(*values)
        return np.stack(np.broadcast_arrays(*values), axis=-1)


def uniform_factor(model, name: str):
    """The one value every blade has of the per-blade factor ``name``, at each point.

    The multiblade eigenanalysis holds for identical blades: it applies a
    factor that is the same on every blade (``K' -> s K'``,
    ``C_eq -> d C_eq``) and refuses one that is not.

    Parameters
    ----------
    model : Model or ModelPoints
        The factor is the model's tuple, a given array ``P + (blades,)``
        (constant along its last axis) or a CasADi expression.
    name : str
        One of ``UNIFORM_BLADE_FACTORS``.

    Returns
    -------
    float, numpy.ndarray of shape ``P``, or casadi.MX

    Raises
    ------
    ValidationError
        When the blades' values differ: the message points to ``floquet``,
        the analysis of dissimilar blades.
    """
    value = getattr(model, name)
    if _is_symbolic(value):
        return value
    values = np.asarray(value, dtype=float)
    first = values[..., 0]
    if not np.all(values == first[..., None]):
        shown = ",".join(f"{v:g}" for v in values.reshape(-1, values.shape[-1])[np.flatnonzero(np.any(values != first[..., None], axis=-1))[0]])
        raise ValidationError(
            f"{name} = {shown} differs between blades: the multiblade eigenanalysis (eigen, locations, planes, "
            "optimization) holds for identical blades only; analyse dissimilar blades with floquet "
            "(groundres floquet, groundres.runtime.floquet.floquet_sweep)", name
        )
    return float(first) if first.ndim == 0 else first


def point_model(model: Model, values: dict) -> Model:
    """The validated ``Model`` of one point, ``values`` a mapping field -> number.

    A uniform per-blade factor becomes the list of its value for every blade.
    Raises the ``ValidationError`` of ``Model`` when the point breaks a check.
    """
    changes = {
        name: [float(v)] * model.blades if name in UNIFORM_BLADE_FACTORS else float(v) for name, v in values.items()
    }
    return model.replace(**changes)


def _flat_points(model, fields):
    """The given fields broadcast to ``P`` and flattened: ``(names, values (count, k), P)``."""
    points = ModelPoints(model, **fields)
    shape = points.shape
    names = list(fields)
    values = np.stack([np.broadcast_to(np.asarray(fields[n], dtype=float), shape).ravel() for n in names], axis=-1)
    return names, values.reshape(-1, len(names)), shape


def _model_reasons(model, names, values):
    """Why each row of ``values`` (fields ``names``) breaks ``Model``'s checks, ``""`` if it does not.

    Each distinct row is checked once.
    """
    if values.shape[0] == 0:
        return np.array([], dtype=object)
    unique, inverse = np.unique(values, axis=0, return_inverse=True)
    reasons = []
    for row in unique:
        try:
            point_model(model, dict(zip(names, row)))
            reasons.append("")
        except ValidationError as err:
            reasons.append(str(err))
    return np.array(reasons, dtype=object)[inverse.ravel()]


def check_points(model: Model, **fields) -> None:
    """Raise the ``ValidationError`` of the first point (fields as arrays) that ``Model`` refuses."""
    if not fields:
        return
    names, values, _ = _flat_points(model, fields)
    reasons = _model_reasons(model, names, values)
    bad = np.flatnonzero(reasons != "")
    if bad.size:
        row = values[bad[0]]
        where = ", ".join(f"{n}={v:g}" for n, v in zip(names, row))
        raise ValidationError(f"at the point {where}: {reasons[bad[0]]}", names[0] if len(names) == 1 else None)


def point_validity(model: Model, **fields) -> tuple[np.ndarray, np.ndarray]:
    """Which points are valid, and why the others are not.

    Parameters
    ----------
    model : Model or ArticulatedModel
        The fields not given.
    **fields : array_like
        Field values (``variable_fields(model)``) that broadcast to the points' shape ``P``.

    Returns
    -------
    valid : numpy.ndarray of bool, shape ``P``
        The point passes every check of the model's class and, for the
        bearingless rotor, has ``K'(X L) > 0``.
    reason : numpy.ndarray of str, shape ``P``
        ``""`` at a valid point, else the message of the check it breaks.
    """
    names, values, shape = _flat_points(model, fields)
    reasons = _model_reasons(model, names, values)
    good = np.flatnonzero(reasons == "")
    if good.size and model.rotor == "bearingless":  # the articulated rotor has no elastomer
        try:
            equivalent_elastomer(ModelPoints(model, **{n: values[good, i] for i, n in enumerate(names)}))
        except ValidationError:  # find the points, one at a time
            for i in good:
                try:
                    equivalent_elastomer(point_model(model, dict(zip(names, values[i]))))
                except ValidationError as err:
                    reasons[i] = str(err)
    return (reasons == "").reshape(shape), reasons.reshape(shape)


def amplitude_warnings(model, values: dict) -> list:
    """The elastomer-range notes (``elastomer.range_warnings``) of the points' amplitudes ``D = X L``.

    Parameters
    ----------
    model : Model or ArticulatedModel
        The fields not in ``values``.
    values : dict
        Field -> values at the points (``amplitude`` and ``length`` among
        them or not).

    Returns
    -------
    list of str
        Empty for the articulated rotor, which has no elastomer.
    """
    if model.rotor != "bearingless":
        return []
    amplitude = np.asarray(values.get("amplitude", model.amplitude), dtype=float)
    return range_warnings(model, amplitude * np.asarray(values.get("length", model.length)), what="elastomer amplitudes D = X L")
