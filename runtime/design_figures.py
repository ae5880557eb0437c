"""The stability-plane figure: filled contours of the worst decay rate, its zero line, the optimum.

Importing this module selects Matplotlib's non-interactive Agg backend (through
``figures``, whose ``save_figure`` writes every figure atomically).
"""

from __future__ import annotations

import textwrap
from dataclasses import fields
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.colors import TwoSlopeNorm
from matplotlib.patches import Patch

from .figures import save_figure
from .parameters import Model

_UNITS = {f.name: f.metadata.get("unit", "-") for f in fields(Model)}


def axis_label(name: str) -> str:
    """``name`` with its unit, e.g. ``K1 (N/m)`` or ``zeta_roll``."""
    unit = _UNITS.get(name, "-")
    return name if unit == "-" else f"{name} ({unit})"


def stability_plane(frame: pd.DataFrame, path: str | Path, optimum: tuple[float, float] | None = None,
                    margin: float | None = None, title: str = "") -> None:
    """Filled contours of ``max_sigma_per_s`` over the plane of ``plane.stability_plane``.

    Black line: ``sigma = 0`` (stability boundary); colours diverge about 0
    when the plane crosses it (red unstable, blue stable), else one hue;
    hatched grey: the region of points that break a constraint of the model
    (the CSV's ``reason`` says which).

    Parameters
    ----------
    frame : pandas.DataFrame
        The plane's table (columns ``x, y, max_sigma_per_s, valid, x_name, y_name``).
    path : str or Path
        Figure file (``.png``, ``.svg``, ``.pdf``).
    optimum : tuple of float, optional
        ``(x, y)`` of an optimizer's result, marked with a cross; the plane's
        own best point is marked with a star.
    margin : float, optional
        ``M`` (1/s): also draw the dashed line ``sigma = -M``.
    title : str
        Figure title (e.g. the fixed parameters).
    """
    x = np.unique(frame["x"])
    y = np.unique(frame["y"])
    grid = frame.pivot(index="y", columns="x", values="max_sigma_per_s").loc[y, x].to_numpy(dtype=float)
    invalid = ~frame.pivot(index="y", columns="x", values="valid").loc[y, x].to_numpy(dtype=bool)
    fig, ax = plt.subplots(figsize=(6.8, 5.0))
    handles = []
    if invalid.any():  # what the contours leave unfilled is the invalid region
        ax.patch.set_facecolor("0.92")
        ax.patch.set_hatch("///")
        ax.patch.set_edgecolor("0.55")
        handles.append(Patch(facecolor="0.92", edgecolor="0.55", hatch="///", label="invalid (constraint broken)"))
    if np.isfinite(grid).any():
        low, high = np.nanmin(grid), np.nanmax(grid)
        # diverging about sigma = 0 where the plane crosses it; else one hue: red unstable, blue stable
        norm = TwoSlopeNorm(0.0, low, high) if low < 0 < high else None
        cmap = "RdYlBu_r" if norm else ("YlOrRd" if low >= 0 else "Blues_r")
        filled = ax.contourf(x, y, grid, levels=21, cmap=cmap, norm=norm)
        fig.colorbar(filled, ax=ax, label=r"worst $\sigma$ over the speed range (1/s)")
        if low < 0 < high:
            ax.contour(x, y, grid, levels=[0.0], colors="k", linewidths=1.4)
            handles.append(plt.Line2D([], [], color="k", lw=1.4, label=r"$\sigma = 0$"))
        if margin is not None and low < -margin < high:
            ax.contour(x, y, grid, levels=[-margin], colors="k", linewidths=1.0, linestyles="--")
            handles.append(plt.Line2D([], [], color="k", lw=1.0, ls="--", label=rf"$\sigma = -{margin:g}$ 1/s"))
        best = np.unravel_index(np.nanargmin(grid), grid.shape)
        ax.plot(x[best[1]], y[best[0]], "*", color="gold", mec="k", ms=14, clip_on=False, zorder=5, label="best point of the plane")
        handles.append(ax.lines[-1])
    if optimum is not None:
        ax.plot(*optimum, "X", color="magenta", mec="k", ms=11, clip_on=False, zorder=6, label="optimizer's optimum")
        handles.append(ax.lines[-1])
    ax.set_xlabel(axis_label(frame["x_name"].iloc[0]))
    ax.set_ylabel(axis_label(frame["y_name"].iloc[0]))
    if handles:
        ax.legend(handles=handles, fontsize=8, loc="best")
    if title:
        ax.set_title(textwrap.fill(title, 110), fontsize=7)
    save_figure(fig, path)
