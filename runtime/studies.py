"""Parameter studies built on the linear eigenanalysis.

- ``location_study``: for a grid of elastomer stations ``xi1 x xi2``, the
  largest decay rate ``sigma`` (1/s) over a speed range of the roll mode, of
  the pitch mode (on the translating hub: the ``hub_y`` and ``hub_x`` modes)
  and of any mode, and where each occurs; one vectorized eigenanalysis of all
  ``n_xi1 n_xi2 n_rpm`` points, reduced block by block.
- ``configuration_sweeps``: the same speed sweep for several variants of the
  model (amplitudes, stations, support damping), for one comparison plot.
- ``unstable_ranges``: the speed ranges where a mode (or any mode) has
  ``sigma`` above a threshold (0: unstable).
- ``convergence_in_modes``: the peak ``sigma`` against the number of
  Rayleigh-Ritz functions.
- ``basis_convergence``: the blade's first mode (``omega_1``, ``Psi_1``) and
  the peak roll ``sigma`` in both blade bases, cantilever functions and
  finite elements, against the size of each.
"""

import operator
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from .contract import BLADE_BASES
from .eigen import MODE_LABELS, eigen_sweep, linear_system
from .plane import location_plane
from .errors import ValidationError
from .parameters import BearinglessHubModel, Model


def location_study(model: Model | BearinglessHubModel, xi1, xi2, rpm) -> pd.DataFrame:
    """Worst ``sigma`` over ``rpm`` at every ``(xi1, xi2)`` pair: roll, pitch and any mode.

    Parameters
    ----------
    model : Model or BearinglessHubModel
        The bearingless rotor on the seed's fuselage or on the translating
        hub (its ``xi1``, ``xi2`` are replaced by the grid).
    xi1, xi2 : float or array_like
        Elastomer stations and torque-tube attachments over ``L`` (one value
        or a 1-D sequence each); every pair must satisfy ``0 < xi1 < xi2 < 1``.
    rpm : float or array_like
        Rotor speeds (rpm), one or a strictly increasing 1-D sequence.

    Returns
    -------
    pandas.DataFrame
        One row per pair, ``xi1`` varying slowest: ``xi1, xi2,
        max_sigma_roll_per_s, rpm_at_max_roll, max_sigma_pitch_per_s,
        rpm_at_max_pitch`` (the modes labelled ``body_roll``, ``body_pitch``),
        then ``max_sigma_per_s, rpm_at_max, mode_at_max``: the least stable
        mode whatever its label (1/s, rpm, label). ``max_sigma_per_s > 0``:
        the location is unstable somewhere in the speed range. On the
        translating hub the support's columns are ``max_sigma_hub_y_per_s,
        rpm_at_max_hub_y, max_sigma_hub_x_per_s, rpm_at_max_hub_x``
        (``plane.LOCATION_COLUMNS``).

    Raises
    ------
    ValidationError
        For stations out of range or more than ``eigen.MAX_POINTS`` points.
    """
    xi1 = np.atleast_1d(np.asarray(xi1, dtype=float))
    xi2 = np.atleast_1d(np.asarray(xi2, dtype=float))
    for name, values in (("xi1", xi1), ("xi2", xi2)):
        if values.ndim != 1:
            raise ValidationError(f"{name} must be one value or a one-dimensional sequence", name)
    grid1, grid2 = np.meshgrid(xi1, xi2, indexing="ij")
    if not np.all((0 < grid1) & (grid1 < grid2) & (grid2 < 1)):
        raise ValidationError(
            f"every location must satisfy 0 < xi1 < xi2 < 1; got xi1 in [{xi1.min():g}, {xi1.max():g}] "
            f"and xi2 in [{xi2.min():g}, {xi2.max():g}]"
        )
    return location_plane(model, xi1, xi2, rpm)


def configuration_sweeps(model: Model, rpm, variants: Mapping[str, Mapping | Model]) -> pd.DataFrame:
    """``eigen_sweep`` of each variant of ``model``, in one DataFrame.

    Parameters
    ----------
    model : Model
        The model the variants change.
    rpm : float or array_like
        Rotor speeds (rpm), as for ``eigen_sweep``.
    variants : mapping
        ``label -> changes``: a mapping of ``Model`` fields to values
        (``model.replace(**changes)``), or a ``Model`` used as it is (to
        compare models that are not variants of one).

    Returns
    -------
    pandas.DataFrame
        The ``eigen_sweep`` columns after a first column ``configuration``
        (the label), the variants in the order given.
    """
    frames = []
    for label, changes in variants.items():
        frame = eigen_sweep(changes if isinstance(changes, Model) else model.replace(**changes), rpm)
        frame.insert(0, "configuration", label)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


def _envelope(frame, mode):
    """Largest ``sigma_per_s`` at each speed of ``mode`` (or of any mode), indexed by ascending rpm."""
    rows = frame if mode is None else frame[frame["mode"] == mode]
    if mode is not None and rows.empty:
        raise ValidationError(f"mode must be one of {', '.join(pd.unique(frame['mode']))} or None (any mode), got {mode!r}", "mode")
    if rows.duplicated(["rpm", "mode"]).any():
        raise ValidationError("frame has several rows per speed and mode (several configurations?): pass one configuration's rows", "frame")
    return rows.groupby("rpm")["sigma_per_s"].max()


def unstable_ranges(frame: pd.DataFrame, mode: str | None = None, threshold: float = 0.0) -> list[tuple[float, float]]:
    """Speed intervals where ``mode`` (or any mode) has ``sigma_per_s > threshold``.

    Parameters
    ----------
    frame : pandas.DataFrame
        An ``eigen_sweep`` (one configuration: one row per speed and mode).
    mode : str, optional
        A label of ``MODE_LABELS``; ``None``: any mode (the largest sigma at
        each speed).
    threshold : float
        Decay rate (1/s) above which a speed counts; ``0``: unstable.

    Returns
    -------
    list of (float, float)
        ``(rpm_start, rpm_end)``: the first and last speed of the grid of each
        run of consecutive speeds above the threshold, ascending; empty if none.
    """
    worst = _envelope(frame, mode)
    return speed_ranges(worst.index.to_numpy(), worst.to_numpy() > threshold)


def speed_ranges(rpm, flags) -> list[tuple[float, float]]:
    """``(first, last)`` speed of each run of consecutive flagged speeds.

    Parameters
    ----------
    rpm : array_like
        Speeds, ascending.
    flags : array_like of bool
        One per speed.

    Returns
    -------
    list of (float, float)
    """
    rpm = np.asarray(rpm, dtype=float)
    flagged = np.r_[False, np.asarray(flags, dtype=bool), False]
    starts = np.flatnonzero(~flagged[:-1] & flagged[1:])
    ends = np.flatnonzero(flagged[:-1] & ~flagged[1:]) - 1
    return [(float(rpm[a]), float(rpm[b])) for a, b in zip(starts, ends)]


def least_stable(frame: pd.DataFrame) -> pd.Series:
    """The row of an ``eigen_sweep`` (one configuration) with the largest ``sigma_per_s``, whatever its mode.

    Parameters
    ----------
    frame : pandas.DataFrame
        An ``eigen_sweep``.

    Returns
    -------
    pandas.Series
        That row: ``rpm``, ``mode``, ``sigma_per_s``, the energy fractions...
        (the first such row of the frame if several tie).
    """
    _envelope(frame, None)
    return frame.loc[frame["sigma_per_s"].idxmax()]


def convergence_in_modes(model: Model, rpm, modes: Sequence[int] = (4, 6, 8, 10, 12), mode: str | None = "body_roll") -> pd.DataFrame:
    """Peak ``sigma`` of ``mode`` over ``rpm`` for each number of comparison functions.

    Parameters
    ----------
    model : Model
        The rotor and fuselage (its ``modes`` is replaced, and its
        ``blade_basis`` by ``"cantilever"``: the study is of the cantilever
        functions; :func:`basis_convergence` compares them with the finite elements).
    rpm : float or array_like
        Rotor speeds (rpm), as for ``eigen_sweep``.
    modes : sequence of int
        Numbers of Rayleigh-Ritz functions (Python or NumPy integers).
    mode : str or None
        The mode followed (a label of ``MODE_LABELS``), or ``None`` for the
        least stable mode whatever its label.

    Returns
    -------
    pandas.DataFrame
        ``modes, max_sigma_per_s, rpm_at_max, change_from_previous,
        mode_at_max``: the peak (1/s), its speed, its relative change from
        the previous row (empty for the first) and the label at the peak.
    """
    if mode is not None and mode not in MODE_LABELS:
        raise ValidationError(f"mode must be one of {', '.join(MODE_LABELS)} or None (any mode), got {mode!r}", "mode")
    rows = []
    for n in modes:
        try:
            n = operator.index(n)
        except TypeError:
            raise ValidationError(f"modes must be integers, got {n!r}", "modes") from None
        sweep = eigen_sweep(model.replace(blade_basis="cantilever", modes=n), rpm)
        worst = least_stable(sweep if mode is None else sweep[sweep["mode"] == mode])
        rows.append({"modes": n, "max_sigma_per_s": worst["sigma_per_s"], "rpm_at_max": worst["rpm"], "mode_at_max": worst["mode"]})
    frame = pd.DataFrame(rows)
    frame.insert(3, "change_from_previous", frame["max_sigma_per_s"].pct_change())
    return frame


#: The sizes :func:`basis_convergence` compares by default: cantilever functions (``modes``) and finite
#: elements (``elements``); the most elements are the reference.
BASIS_SIZES = {"cantilever": (4, 6, 8, 10, 12, 14, 16), "fe": (3, 5, 10, 20, 40)}


def basis_convergence(model: Model, rpm, sizes: Mapping[str, Sequence[int]] = BASIS_SIZES) -> pd.DataFrame:
    """The blade's first mode and the peak roll ``sigma`` in each blade basis and size.

    For each basis (``Model.blade_basis``) and size (``modes`` of the
    cantilever basis, ``elements`` of the finite elements): ``omega_1`` (per
    rev) and ``Psi_1`` (the elastomer deformation of the mass-normalised mode)
    at the nominal speed ``omega_nominal_rad_s``, with the elastomer at
    ``K'(X)`` of the model's amplitude (the eigenanalysis' mode,
    ``eigen.linear_system``), and the largest body-roll ``sigma`` (1/s) over
    ``rpm``. The reference of the error column is the finite-element row with
    the most elements.

    Parameters
    ----------
    model : Model
        The rotor and fuselage (its ``blade_basis``, ``modes`` and
        ``elements`` are replaced).
    rpm : float or array_like
        Rotor speeds (rpm) of the roll peak, as for ``eigen_sweep``.
    sizes : mapping
        ``{basis: sizes}``, bases of ``contract.BLADE_BASES``, ``"fe"``
        among them; the sizes within the ranges of ``modes`` and ``elements``.

    Returns
    -------
    pandas.DataFrame
        ``blade_basis, size, omega1_per_rev, Psi1, Psi1_relative_error``
        (``Psi_1 / Psi_1(reference) - 1``, 0 for the reference),
        ``max_roll_sigma_per_s, rpm_at_max, reference`` (true for the
        reference row), in the order of ``sizes``.
    """
    unknown = [basis for basis in sizes if basis not in BLADE_BASES]
    if unknown or not sizes.get("fe"):
        raise ValidationError(f"sizes must map blade bases ({', '.join(BLADE_BASES)}) to sizes, with some fe elements "
                              f"as the reference, got {dict(sizes)!r}", "sizes")
    nominal = model.omega_nominal_rad_s * 60 / (2 * np.pi)
    rows = []
    for basis, counts in sizes.items():
        for size in counts:
            variant = model.replace(blade_basis=basis, **{"modes" if basis == "cantilever" else "elements": size})
            system = linear_system(variant, nominal)
            sweep = eigen_sweep(variant, rpm)
            worst = least_stable(sweep[sweep["mode"] == "body_roll"])
            rows.append({"blade_basis": basis, "size": int(size), "omega1_per_rev": float(system.omega1),
                         "Psi1": float(system.Psi1), "max_roll_sigma_per_s": worst["sigma_per_s"], "rpm_at_max": worst["rpm"]})
    frame = pd.DataFrame(rows)
    fe = frame[frame["blade_basis"] == "fe"]
    reference = fe["size"].idxmax()
    frame.insert(4, "Psi1_relative_error", frame["Psi1"] / frame.loc[reference, "Psi1"] - 1)
    frame["reference"] = frame.index == reference
    return frame
