"""Matplotlib figure of a Floquet sweep (``floquet.floquet_sweep``), with the identical-blade eigenanalysis beside it.

As every figure function of the package (``figures`` module docstring): data,
an optional ``path``, optional axes to draw into; returns the figure.
"""

import textwrap
from collections.abc import Sequence

import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from . import articulated, eigen
from .figures import MODE_STYLE, _shade_unstable, axes_or_new, finish_figure

#: Colours and names of the labels that ``eigen`` does not have.
LAG_STYLE = {
    "lag_collective": ("tab:purple", r"collective lag $Z_0$"),
    "lag_differential": ("tab:olive", r"differential lag $Z_d$"),
}
OTHER_STYLE = ("tab:gray", "other")


def _style(mode):
    return MODE_STYLE.get(mode) or LAG_STYLE.get(mode) or (OTHER_STYLE[0], mode.replace("_", " "))


def exponents(frame: pd.DataFrame, path=None, comparison: pd.DataFrame | None = None, title: str = "",
              axes: Sequence[Axes] | None = None) -> Figure:
    """Two panels versus rpm: frequency (Hz) and ``sigma`` (1/s) of every Floquet exponent pair, by label.

    Parameters
    ----------
    frame : pandas.DataFrame
        A ``floquet_sweep``: points, one colour per label.
    path : str or os.PathLike, optional
        File to write.
    comparison : pandas.DataFrame, optional
        An ``eigen_sweep`` (the same rotor with identical blades), drawn as
        dashed lines in the same colours.
    title : str
        Title above the panels.
    axes : pair of matplotlib Axes, optional
        Frequency and decay-rate axes to draw into.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax_f, ax_s), made = axes_or_new(axes, 2, 1, figsize=(7, 7), sharex=True)
    for mode, rows in frame.groupby("mode", sort=False):
        color, name = _style(mode)
        for ax, column in ((ax_f, "freq_hz"), (ax_s, "sigma_per_s")):
            ax.plot(rows["rpm"], rows[column], ".", ms=3, color=color, label=f"{name}, Floquet")
    if comparison is not None:
        for mode in (m for m in eigen.MODE_LABELS + articulated.MODE_LABELS if (comparison["mode"] == m).any()):
            rows = comparison[comparison["mode"] == mode]
            color, name = _style(mode)
            for ax, column in ((ax_f, "freq_hz"), (ax_s, "sigma_per_s")):
                ax.plot(rows["rpm"], rows[column], "--", lw=1, color=color, label=f"{name}, identical blades (eigen)")
    for ax in (ax_f, ax_s):
        _shade_unstable(ax, frame, "Floquet")
        ax.grid(alpha=0.3)
    ax_s.axhline(0, color="k", lw=0.8)
    ax_f.set_ylabel("frequency (Hz), fixed frame")
    ax_s.set_ylabel(r"$\sigma = \ln|\mu|/T$ (1/s), > 0 unstable")
    ax_s.set_xlabel("rotor speed (rpm)")
    handles, names = ax_s.get_legend_handles_labels()
    unique = dict(zip(names, handles))
    ax_f.legend(unique.values(), unique.keys(), loc="upper left", fontsize=6, ncol=2)
    return finish_figure(fig, path, made, textwrap.fill(title, 120), ax_f)
