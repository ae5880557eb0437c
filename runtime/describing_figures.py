"""The figure of the describing-function stability study (``describing_stability``).

As in ``figures``: the function takes an optional ``path`` (the suffix picks the format) and
optional axes (``axes=``, two of them), and returns the figure.
"""

import numpy as np
from matplotlib.colors import TwoSlopeNorm
from matplotlib.figure import Figure

from .figures import axes_or_new, finish_figure

#: Marker and colour of each crossing kind.
KIND_STYLE = {
    "threshold": ("v", "k", "threshold (edge of the rest state's basin)"),
    "unstable_cycle": ("^", "tab:purple", "unstable cycle"),
    "limit_cycle": ("o", "tab:green", "limit cycle (stable)"),
    "unstable_at_rest": ("x", "tab:red", "unstable at rest"),
}


def describing_stability(result, path=None, title: str = "", axes=None, speeds: int = 6) -> Figure:
    """Left: the least stable ``sigma`` over rpm x ``D`` with its zero contour; right: ``sigma(D)`` at a few speeds.

    Parameters
    ----------
    result : describing_stability.DescribingStability
        The study.
    path : str or os.PathLike, optional
        File to write.
    title : str
        Title above the panels.
    axes : pair of matplotlib Axes, optional
        The map's and the curves' axes to draw into.
    speeds : int
        How many speeds (evenly spread over the study's) the right panel shows.

    Returns
    -------
    matplotlib.figure.Figure

    Notes
    -----
    Colours diverge about ``sigma = 0`` (red grows, blue decays); the black line is
    ``sigma = 0``; markers are the crossings by kind; the dashed line is the calibrated
    deflection ``x_c``; the grey band is where the curves have ended (``K'(D) <= 0``,
    polynomial law).
    """
    fig, (ax_map, ax_curves), made = axes_or_new(axes, 1, 2, figsize=(12, 4.8), layout="constrained")
    rpm, D, sigma = result.rpm, result.deflection_mm, result.sigma_per_s
    finite = sigma[np.isfinite(sigma)]
    low, high = min(finite.min(), -1e-6), max(finite.max(), 1e-6)
    mesh = ax_map.pcolormesh(rpm, D, sigma, cmap="RdBu_r", norm=TwoSlopeNorm(0.0, low, high), shading="nearest")
    fig.colorbar(mesh, ax=ax_map, label=r"least stable $\sigma$ (1/s)")
    if rpm.size > 1 and np.nanmax(sigma) > 0 > np.nanmin(sigma):
        ax_map.contour(rpm, D, sigma, levels=[0.0], colors="k", linewidths=1.0)
    x_c = result.model.calibrated_deflection_m * 1e3
    frame = result.crossings
    for kind, (marker, color, label) in KIND_STYLE.items():
        rows = frame[frame["kind"] == kind]
        if len(rows):
            ax_map.plot(rows["rpm"], rows["deflection_mm"], marker, ms=4, color=color, mfc="none", ls="none", label=label)
    for ax in (ax_map, ax_curves):
        line = ax.axhline if ax is ax_map else ax.axvline
        line(x_c, color="0.3", lw=0.8, ls="--", label=f"calibrated {x_c:g} mm ({result.model.extrapolation} beyond)" if ax is ax_map else None)
        if np.isfinite(result.end_mm):
            span = ax.axhspan if ax is ax_map else ax.axvspan
            span(result.end_mm, D[-1], color="0.85", lw=0, label="K'(D) <= 0: no equivalent elastomer" if ax is ax_map else None)
    ax_map.set_xlabel("rotor speed (rpm)")
    ax_map.set_ylabel("elastomer amplitude D (mm)")
    ax_map.legend(fontsize=7, loc="upper right")
    shown = np.unique(np.linspace(0, rpm.size - 1, min(speeds, rpm.size)).round().astype(int))
    colors = [f"C{k}" for k in range(shown.size)]
    for j, color in zip(shown, colors):
        ax_curves.plot(D, sigma[:, j], color=color, label=f"{rpm[j]:g} rpm")
        rows = frame[frame["rpm"] == rpm[j]]
        for kind, (marker, _, _) in KIND_STYLE.items():
            picked = rows[rows["kind"] == kind]
            ax_curves.plot(picked["deflection_mm"], np.zeros(len(picked)), marker, ms=6, color=color, mfc="none", ls="none")
    ax_curves.axhline(0, color="k", lw=0.8)
    ax_curves.set_xlabel("elastomer amplitude D (mm)")
    ax_curves.set_ylabel(r"least stable $\sigma$ (1/s), > 0 grows")
    ax_curves.grid(alpha=0.3)
    ax_curves.legend(fontsize=7)
    return finish_figure(fig, path, made, title)
