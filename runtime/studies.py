"""Parameter studies built on the linear eigenanalysis.

- ``location_study``: for a grid of elastomer stations ``xi1 x xi2``, the
  largest decay rate ``sigma`` (1/s) over a speed range of the roll mode, of
  the pitch mode and of any mode, and where each occurs; one vectorized
  eigenanalysis of all ``n_xi1 n_xi2 n_rpm`` points, reduced block by block.
- ``configuration_sweeps``: the same speed sweep for several variants of the
  model (amplitudes, stations, support damping), for one comparison plot.
- ``unstable_ranges``: the speed ranges where a mode (or any mode) has
  ``sigma`` above a threshold (0: unstable).
- ``convergence_in_modes``: the peak ``sigma`` against the number of
  Rayleigh-Ritz functions.
"""

import operator
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from .eigen import MODE_LABELS, eigen_sweep
from .plane import location_plane
from .errors import ValidationError
from .parameters import Model


def location_study(model: Model, xi1, xi2, rpm) -> pd.DataFrame:
    """Worst ``sigma`` over ``rpm`` at every ``(xi1, xi2)`` pair: roll, pitch and any mode.

    Parameters
    ----------
    model : Model
        The rotor and fuselage (its ``xi1``, ``xi2`` are replaced by the grid).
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
        the location is unstable somewhere in the speed range.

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
        The rotor and fuselage (its ``modes`` is replaced).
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
        sweep = eigen_sweep(model.replace(modes=n), rpm)
        worst = least_stable(sweep if mode is None else sweep[sweep["mode"] == mode])
        rows.append({"modes": n, "max_sigma_per_s": worst["sigma_per_s"], "rpm_at_max": worst["rpm"], "mode_at_max": worst["mode"]})
    frame = pd.DataFrame(rows)
    frame.insert(3, "change_from_previous", frame["max_sigma_per_s"].pct_change())
    return frame
