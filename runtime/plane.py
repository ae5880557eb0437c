"""Stability planes: the worst decay rate over a speed range at every point of a parameter plane.

At each point ``(x, y)`` of a plane over two variable fields (any scalar
field of the model's configuration, ``model_points.variable_fields``: the
seed's ``Model`` or an ``ArticulatedModel``; a ``Tie`` adds a field that
follows one of them), the linear eigenanalysis at every speed of ``rpm``, and

    max_sigma(x, y) = max over speeds j and modes i of sigma_i(x, y, rpm_j),
    sigma_i = Re(lambda_i) Omega_j   (1/s; > 0 is unstable)

with the speed and the mode label (``mode_labels``, tracked along the
speeds) where it occurs: the worst mode whatever its label. A point that
breaks a constraint of the model (``xi1 < xi2``, a damping ratio of 1 or more,
also through a tie, ``K'(X) <= 0``, ``S_b^2 <= m_b I_b``, ...) is invalid:
NaN, with the reason.

The valid points are evaluated together by the tracked eigenanalysis of the
model's rotor (``eigen.modal_eigenvalues`` for the bearingless rotor,
``articulated.modal_eigenvalues`` for the articulated one, with the fields
given at points): the generated functions mapped over all points x speeds
and the eigenproblems solved as stacked NumPy calls, in chunks of about ``eigen.BLOCK_POINTS`` eigen
evaluations (one eigen evaluation = one state matrix eigen-decomposition at
one parameter point and speed), which bounds the memory. ``locations``
(``studies.location_study``) is the plane ``xi1 x xi2``.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from .design_space import Tie, check_ties, with_ties
from . import articulated, eigen
from .errors import ValidationError
from .model_points import amplitude_warnings, check_field_name, point_validity
from .parameters import Model


def check_speeds(rpm: ArrayLike, name: str = "rpm") -> np.ndarray:
    """``rpm`` as a float array, or ``ValidationError`` unless one-dimensional, non-empty and strictly increasing."""
    rpm = np.asarray(rpm, dtype=float)
    if rpm.ndim != 1 or rpm.size < 1 or np.any(np.diff(rpm) <= 0):
        raise ValidationError(f"{name} must be a one-dimensional, strictly increasing sequence of speeds", name)
    return rpm


@dataclass(frozen=True)
class SpeedSweeps:
    """Tracked decay rates and frequencies at ``n`` parameter points over the speeds ``rpm``.

    ``sigma_per_s``, ``freq_hz``: ``(n, n_speeds, n_modes)``, last axis in
    the order of ``labels`` (``mode_labels`` of the model);
    ``evaluations = n n_speeds`` eigen evaluations.
    """

    rpm: np.ndarray
    sigma_per_s: np.ndarray
    freq_hz: np.ndarray
    labels: tuple = eigen.MODE_LABELS

    @property
    def evaluations(self) -> int:
        return self.sigma_per_s.shape[0] * self.sigma_per_s.shape[1]

    def worst(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(max_sigma_per_s, rpm_at_max, mode_at_max, freq_hz_at_max)`` per point, over every speed and mode."""
        n, speeds, modes = self.sigma_per_s.shape
        flat = np.argmax(self.sigma_per_s.reshape(n, speeds * modes), axis=-1)
        j, i = np.divmod(flat, modes)
        points = np.arange(n)
        return (self.sigma_per_s[points, j, i], self.rpm[j], np.array(self.labels)[i], self.freq_hz[points, j, i])

    def worst_of_mode(self, mode: str) -> tuple[np.ndarray, np.ndarray]:
        """``(max_sigma_per_s, rpm_at_max)`` per point of the mode labelled ``mode``."""
        sigma = self.sigma_per_s[..., self.labels.index(mode)]
        j = np.argmax(sigma, axis=-1)
        return sigma[np.arange(sigma.shape[0]), j], self.rpm[j]

    def worst_per_speed(self) -> np.ndarray:
        """``(n, n_speeds)``: the largest sigma over the modes at each speed."""
        return self.sigma_per_s.max(axis=-1)


def mode_labels(model) -> tuple:
    """The labels of the modes a design study tracks, in the order of its mode axis.

    The bearingless rotor's ``eigen.mode_labels`` (``eigen.MODE_LABELS``,
    ``hub_x``, ``hub_y`` for the body's modes on the translating hub); the articulated rotor's
    ``articulated.mode_labels`` (``lag_regressive``, ``lag_progressive``,
    ``hub_x``, ``hub_y`` on the translating hub or ``body_pitch``,
    ``body_roll`` on the pitch/roll support, then ``lag_collective`` and, for
    an even number of blades, ``lag_differential``): those of ``eigen_sweep``.
    """
    return articulated.mode_labels(model) if model.rotor == "articulated" else eigen.mode_labels(model)


def speed_sweeps(model, rpm: ArrayLike, values: dict) -> SpeedSweeps:
    """Tracked eigenanalysis at ``n`` valid parameter points, every speed of ``rpm``.

    Parameters
    ----------
    model : Model or ArticulatedModel
        The fields not in ``values``.
    rpm : array_like
        Rotor speeds (rpm), one-dimensional and increasing.
    values : dict
        Field name -> values at the ``n`` points (one-dimensional arrays of
        one length); every point must be valid (``point_validity``).

    Returns
    -------
    SpeedSweeps
    """
    rpm = check_speeds(rpm)
    modal_eigenvalues = articulated.modal_eigenvalues if model.rotor == "articulated" else eigen.modal_eigenvalues
    lam, Omega = modal_eigenvalues(model, rpm, **{name: np.asarray(v, dtype=float)[:, None] for name, v in values.items()})
    Omega = Omega[..., None]
    return SpeedSweeps(rpm, lam.real * Omega, np.abs(lam.imag) * Omega / (2 * np.pi), mode_labels(model))


def _check_axis(values, name):
    values = np.asarray(values, dtype=float)
    if values.ndim != 1 or values.size < 1 or not np.all(np.isfinite(values)) or np.any(np.diff(values) <= 0):
        raise ValidationError(f"the values of {name} must be a one-dimensional, strictly increasing sequence of numbers", name)
    return values


def _rows(sweeps, values, valid, reason, x_name, y_name, labels):
    """The plane's table for the points of one chunk (``sweeps`` covers the valid ones)."""
    count = valid.size
    nan = np.full(count, np.nan)
    columns = {
        "x": values[x_name],
        "y": values[y_name],
        "max_sigma_per_s": nan.copy(),
        "rpm_at_max": nan.copy(),
        "mode_at_max": np.full(count, "", dtype=object),
        "freq_hz_at_max": nan.copy(),
        "x_name": x_name,
        "y_name": y_name,
        **{name: np.broadcast_to(v, count) for name, v in values.items()},
        "valid": valid,
        "reason": reason,
    }
    if sweeps is not None:
        for key, result in zip(("max_sigma_per_s", "rpm_at_max", "mode_at_max", "freq_hz_at_max"), sweeps.worst()):
            columns[key][valid] = result
    for mode in labels:
        sigma, at = nan.copy(), nan.copy()
        if sweeps is not None:
            sigma[valid], at[valid] = sweeps.worst_of_mode(mode)
        columns[f"max_sigma_{mode}_per_s"] = sigma
        columns[f"rpm_at_max_{mode}"] = at
    return pd.DataFrame(columns)


def plane_chunks(model: Model, rpm: ArrayLike, x_name: str, x_values: ArrayLike, y_name: str, y_values: ArrayLike,
                 ties: Sequence[Tie | str] = ()) -> Iterator[pd.DataFrame]:
    """The rows of ``stability_plane`` in chunks (``x`` varying slowest), each a DataFrame.

    A caller that stops early (Ctrl-C) keeps the chunks it has; the
    arguments are those of ``stability_plane``.
    """
    rpm = check_speeds(rpm)
    for name in (x_name, y_name):
        check_field_name(name, model=model)
    if x_name == y_name:
        raise ValidationError(f"x and y must be different fields, both are {x_name}", "y_name")
    ties = tuple(Tie.parse(t) if isinstance(t, str) else t for t in ties)
    check_ties(ties, (x_name, y_name), model)
    grid_x, grid_y = np.meshgrid(_check_axis(x_values, x_name), _check_axis(y_values, y_name), indexing="ij")
    total = grid_x.size * rpm.size
    if total > eigen.MAX_POINTS:
        raise ValidationError(
            f"{grid_x.shape[0]} x {grid_x.shape[1]} x {rpm.size} = {total:,} operating points ({x_name} x {y_name} x rpm), "
            f"more than the {eigen.MAX_POINTS:,} of one study: use coarser grids (fewer {x_name}, {y_name} or rpm values) "
            "or split the study", x_name)
    per_chunk = max(1, eigen.BLOCK_POINTS // rpm.size)
    flat_x, flat_y = grid_x.ravel(), grid_y.ravel()
    for start in range(0, flat_x.size, per_chunk):
        stop = start + per_chunk
        values = with_ties({x_name: flat_x[start:stop], y_name: flat_y[start:stop]}, ties)
        valid, reason = point_validity(model, **values)
        sweeps = speed_sweeps(model, rpm, {n: v[valid] for n, v in values.items()}) if valid.any() else None
        yield _rows(sweeps, values, valid, reason, x_name, y_name, mode_labels(model))


def stability_plane(model: Model, rpm: ArrayLike, x_name: str, x_values: ArrayLike, y_name: str, y_values: ArrayLike,
                    ties: Sequence[Tie | str] = ()) -> pd.DataFrame:
    """Worst decay rate over ``rpm`` at every point of the ``x_name x y_name`` plane.

    Parameters
    ----------
    model : Model or ArticulatedModel
        Every field that is neither varied nor tied.
    rpm : array_like
        Rotor speeds (rpm), one-dimensional and increasing.
    x_name, y_name : str
        Fields of ``model_points.variable_fields(model)`` (e.g. ``"xi1"``,
        ``"zeta_roll"``, ``"K1"`` of the seed; ``"lag_damper_n_m_s_per_rad"``,
        ``"hub_damping_x_n_s_per_m"`` of the articulated rotor).
    x_values, y_values : array_like
        Increasing values of each (the field's units).
    ties : sequence of Tie or str
        E.g. ``"zeta_pitch=0.645*zeta_roll"`` or
        ``"hub_damping_y_n_s_per_m=0.5*hub_damping_x_n_s_per_m"``: the target
        follows ``x`` or ``y``.

    Returns
    -------
    pandas.DataFrame
        One row per point, ``x`` varying slowest: ``x, y, max_sigma_per_s``
        (1/s, largest ``sigma`` over the speeds and every mode),
        ``rpm_at_max``, ``mode_at_max``, ``freq_hz_at_max``, ``x_name``,
        ``y_name``, a column per field (``x``'s, ``y``'s, each tie's target),
        ``valid``, ``reason`` (why an invalid point is, empty otherwise), then
        per mode (``mode_labels(model)``) ``max_sigma_<mode>_per_s``,
        ``rpm_at_max_<mode>``. Invalid
        points have NaN results. ``attrs["eigen_evaluations"]`` counts the
        eigen evaluations, ``attrs["warnings"]`` lists elastomer-range notes
        (none for the articulated rotor).
    """
    chunks = plane_chunks(model, rpm, x_name, x_values, y_name, y_values, ties)
    return assemble_plane(model, rpm, list(chunks))


def assemble_plane(model: Model, rpm: ArrayLike, chunks: Sequence[pd.DataFrame]) -> pd.DataFrame:
    """One table of the chunks of ``plane_chunks`` with ``attrs["eigen_evaluations"]`` and ``attrs["warnings"]``."""
    frame = pd.concat(chunks, ignore_index=True)
    frame.attrs["eigen_evaluations"] = int(frame["valid"].sum()) * np.atleast_1d(rpm).size
    frame.attrs["warnings"] = amplitude_warnings(model, {name: frame[name].to_numpy() for name in ("amplitude", "length") if name in frame})
    return frame


def best_point(frame: pd.DataFrame) -> pd.Series | None:
    """The row of the valid point with the least ``max_sigma_per_s``: the plane's most stable design.

    Parameters
    ----------
    frame : pandas.DataFrame
        A plane of ``stability_plane`` (or ``location_plane``).

    Returns
    -------
    pandas.Series or None
        That row (``x``, ``y``, ``max_sigma_per_s`` in 1/s, ``rpm_at_max``,
        ``mode_at_max``, the fields' values, ...); ``None`` if no point is valid.
    """
    valid = frame[frame["valid"]]
    return None if valid.empty else valid.loc[valid["max_sigma_per_s"].idxmin()]


#: ``location_study``'s support-mode columns per support, from the plane's per-mode columns: the
#: roll (the translating hub's y) first, then the pitch (x).
LOCATION_COLUMNS = {
    "pitch_roll": {
        "max_sigma_body_roll_per_s": "max_sigma_roll_per_s",
        "rpm_at_max_body_roll": "rpm_at_max_roll",
        "max_sigma_body_pitch_per_s": "max_sigma_pitch_per_s",
        "rpm_at_max_body_pitch": "rpm_at_max_pitch",
    },
    "hub_xy": {name: name for name in ("max_sigma_hub_y_per_s", "rpm_at_max_hub_y", "max_sigma_hub_x_per_s", "rpm_at_max_hub_x")},
}


def location_plane(model: Model, xi1: ArrayLike, xi2: ArrayLike, rpm: ArrayLike) -> pd.DataFrame:
    """``studies.location_study``'s table computed as the plane ``xi1 x xi2``.

    Columns ``xi1, xi2``, the support modes' worst ``sigma`` and its speed
    (``LOCATION_COLUMNS`` of the model's support: ``max_sigma_roll_per_s,
    rpm_at_max_roll, max_sigma_pitch_per_s, rpm_at_max_pitch`` on the seed's
    fuselage, ``max_sigma_hub_y_per_s, rpm_at_max_hub_y, max_sigma_hub_x_per_s,
    rpm_at_max_hub_x`` on the translating hub), then ``max_sigma_per_s,
    rpm_at_max, mode_at_max`` (the worst of every mode). As
    ``location_study``, a location with ``xi1 >= xi2`` (or outside ``(0, 1)``)
    is a ``ValidationError``.
    """
    for name in ("xi1", "xi2"):  # the bearingless rotor's stations: another configuration's model is refused naming rotor and support
        getattr(model, name)
    frame = stability_plane(model, rpm, "xi1", xi1, "xi2", xi2)
    invalid = frame[~frame["valid"]]
    if len(invalid):
        raise ValidationError(f"every location must be valid; {len(invalid)} are not, e.g. {invalid['reason'].iloc[0]}", "xi1")
    columns = LOCATION_COLUMNS[model.support]
    return frame[["xi1", "xi2", *columns, "max_sigma_per_s", "rpm_at_max", "mode_at_max"]].rename(columns=columns)
