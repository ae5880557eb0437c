"""Parameter studies built on the linear eigenanalysis.

- ``location_study``: for a grid of elastomer stations ``xi1 x xi2``, the
  largest roll-mode and pitch-mode decay rate ``sigma`` (1/s) over a speed
  range and the speed where each occurs; one vectorized eigenanalysis of all
  ``n_xi1 n_xi2 n_rpm`` points.
- ``configuration_sweeps``: the same speed sweep for several variants of the
  model (amplitudes, stations, support damping), for one comparison plot.
"""

import numpy as np
import pandas as pd

from .eigen import MODE_LABELS, eigen_sweep, modal_eigenvalues
from .errors import ValidationError


def location_study(model, xi1, xi2, rpm):
    """Worst roll and pitch ``sigma`` over ``rpm`` at every ``(xi1, xi2)`` pair.

    Returns a DataFrame with columns ``xi1, xi2, max_sigma_roll_per_s,
    rpm_at_max_roll, max_sigma_pitch_per_s, rpm_at_max_pitch`` (one row per
    pair, ``xi1`` varying slowest).
    """
    xi1 = np.asarray(xi1, dtype=float)
    xi2 = np.asarray(xi2, dtype=float)
    grid1, grid2 = np.meshgrid(xi1, xi2, indexing="ij")
    if not np.all((0 < grid1) & (grid1 < grid2) & (grid2 < 1)):
        raise ValidationError(
            f"every location must satisfy 0 < xi1 < xi2 < 1; got xi1 in [{xi1.min():g}, {xi1.max():g}] "
            f"and xi2 in [{xi2.min():g}, {xi2.max():g}]"
        )
    rpm = np.asarray(rpm, dtype=float)
    lam, Omega = modal_eigenvalues(model, rpm, grid1.reshape(-1, 1), grid2.reshape(-1, 1))
    sigma = lam.real * Omega[..., None]  # (locations, speeds, modes), 1/s
    columns = {"xi1": grid1.ravel(), "xi2": grid2.ravel()}
    for short, label in (("roll", "body_roll"), ("pitch", "body_pitch")):
        s = sigma[..., MODE_LABELS.index(label)]
        worst = np.argmax(s, axis=-1)
        columns[f"max_sigma_{short}_per_s"] = s[np.arange(s.shape[0]), worst]
        columns[f"rpm_at_max_{short}"] = rpm[worst]
    return pd.DataFrame(columns)


def configuration_sweeps(model, rpm, variants):
    """``eigen_sweep`` for each ``label -> dict of Model changes``; one DataFrame with a ``configuration`` column."""
    frames = []
    for label, changes in variants.items():
        frame = eigen_sweep(model.replace(**changes), rpm)
        frame.insert(0, "configuration", label)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


def unstable_ranges(frame, mode):
    """Speed intervals ``[(rpm_start, rpm_end), ...]`` where ``mode`` has ``sigma > 0``."""
    rows = frame[frame["mode"] == mode].sort_values("rpm")
    rpm = rows["rpm"].to_numpy()
    unstable = rows["sigma_per_s"].to_numpy() > 0
    ranges = []
    start = None
    for r, u in zip(rpm, unstable):
        if u and start is None:
            start = r
        if not u and start is not None:
            ranges.append((start, previous))
            start = None
        previous = r
    if start is not None:
        ranges.append((start, rpm[-1]))
    return ranges


def convergence_in_modes(model, rpm, modes=(4, 6, 8, 10, 12), mode="body_roll"):
    """Peak ``sigma`` of ``mode`` over ``rpm`` for each number of comparison functions.

    Returns a DataFrame ``modes, max_sigma_per_s, rpm_at_max, change_from_previous``
    (the last is relative, empty for the first row).
    """
    rows = []
    for n in modes:
        sweep = eigen_sweep(model.replace(modes=n), rpm)
        rows_n = sweep[sweep["mode"] == mode]
        worst = rows_n.loc[rows_n["sigma_per_s"].idxmax()]
        rows.append({"modes": n, "max_sigma_per_s": worst["sigma_per_s"], "rpm_at_max": worst["rpm"]})
    frame = pd.DataFrame(rows)
    frame["change_from_previous"] = frame["max_sigma_per_s"].pct_change()
    return frame
