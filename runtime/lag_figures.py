"""Figures of the isolated lag dynamics and of the elastomer alone.

As in ``figures``: each function takes an optional ``path`` (the suffix picks
the format) and optional axes (``ax=``, or ``axes=`` for several panels),
and returns the figure.
"""

import os
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .elastomer import CALIBRATED_AMPLITUDE_M
from .figures import axes_or_new, finish_figure

ORDER_STYLE = {3: ":", 5: "--", 7: "-"}


def _calibrated_tip(ax, tip_at_2mm, label=True):
    """Vertical line where the elastomer's first-harmonic deflection reaches its calibrated limit (the model's ``calibrated_deflection_m``)."""
    if tip_at_2mm is not None and np.isfinite(tip_at_2mm):
        ax.axvline(tip_at_2mm, color="0.4", lw=0.8, ls="-.", label="elastomer at its calibrated limit" if label else None)


def frequency_amplitude(frame: pd.DataFrame, path: str | os.PathLike | None = None, tip_at_2mm: float | None = None, title: str = "",
                        integrated: Mapping | None = None, ax: Axes | None = None) -> Figure:
    """Frequency (per rev) against tip amplitude: linear, multiple scales, exact, time integration.

    Parameters
    ----------
    frame : pandas.DataFrame
        An ``isolated_lag.frequency_amplitude`` frame.
    path : str or os.PathLike, optional
        File to write.
    tip_at_2mm : float, optional
        Tip amplitude at which the elastomer reaches its 2 mm calibrated limit (a vertical line).
    title : str
        Title.
    integrated : mapping, optional
        ``label -> (tip_amplitude, omega[, matplotlib format])`` of further curves.
    ax : matplotlib Axes, optional
        Axes to draw into.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax,), made = axes_or_new(ax, figsize=(7, 4.5))
    v = frame["tip_amplitude"]
    ax.plot(v, frame["omega_linear_per_rev"], color="0.6", lw=0.8, label="linear")
    ax.plot(v, frame["omega_perturbation_per_rev"], color="tab:blue", label="multiple scales (single mode)")
    ax.plot(v, frame["omega_exact_per_rev"], "o", ms=3.5, mfc="none", color="tab:red", label="exact, energy integral (single mode)")
    if "omega_time_integration_per_rev" in frame:
        tip = frame["modal_amplitude_time_integration"] * frame.attrs["tip_per_modal_amplitude"]
        n = frame.attrs.get("integrated_modes", "n")
        ax.plot(tip, frame["omega_time_integration_per_rev"], "x", ms=4, color="k", label=f"time integration ({n} modes, at its measured A)")
    for (label, curve), marker in zip((integrated or {}).items(), ("^", "s", "v", "D", "*")):
        tip, omega, fmt = curve if len(curve) == 3 else (*curve, marker)
        ax.plot(tip, omega, fmt, ms=4, mfc="none", label=label)
    _calibrated_tip(ax, tip_at_2mm)
    ax.set_xlabel(r"tip amplitude $v_{tip}$ = tip deflection / L (first harmonic)")
    ax.set_ylabel(r"lag frequency $\omega$ (per rev, rotating frame)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return finish_figure(fig, path, made, title, ax)


def two_modes(frames: Mapping[int, pd.DataFrame], path: str | os.PathLike | None = None, tips_at_2mm: Mapping[int, float] | None = None,
              title: str = "", axes: Sequence[Axes] | None = None) -> Figure:
    """``omega/omega_linear`` of modes 1 and 2 against tip amplitude, one panel each.

    Parameters
    ----------
    frames : mapping
        ``{mode: isolated_lag.frequency_amplitude frame}``.
    path : str or os.PathLike, optional
        File to write.
    tips_at_2mm : mapping, optional
        ``{mode: tip amplitude at the 2 mm calibrated limit}``.
    title : str
        Title above the panels.
    axes : sequence of matplotlib Axes, optional
        One per mode, to draw into.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, panels, made = axes_or_new(axes, 1, len(frames), figsize=(5 * len(frames), 4.2))
    for ax, (mode, frame) in zip(panels, frames.items()):
        v, w = frame["tip_amplitude"], frame["omega_linear_per_rev"]
        ax.plot(v, frame["omega_perturbation_per_rev"] / w, color="tab:blue", label="multiple scales")
        ax.plot(v, frame["omega_exact_per_rev"] / w, "o", ms=3, mfc="none", color="tab:red", label="exact")
        confined = frame["omega_exact_per_rev"].notna().to_numpy()
        shown = np.concatenate([(frame["omega_exact_per_rev"] / w)[confined], (frame["omega_perturbation_per_rev"] / w)[confined]])
        shown = shown[np.isfinite(shown)]  # the series is empty where it is not asymptotic
        pad = 0.08 * (shown.max() - shown.min()) + 1e-6
        ax.set_ylim(shown.min() - pad, shown.max() + pad)  # the series is not shown far beyond the well
        _calibrated_tip(ax, (tips_at_2mm or {}).get(mode))
        ax.set_title(rf"lag mode {mode}, $\omega_{mode}$ = {w.iloc[0]:.4f}/rev", fontsize=9)
        ax.set_xlabel(r"tip amplitude $v_{tip}$")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    panels[0].set_ylabel(r"$\omega / \omega_{linear}$")
    return finish_figure(fig, path, made, title)


def truncations(frames: Mapping[int, pd.DataFrame], path: str | os.PathLike | None = None, tip_at_2mm: float | None = None,
                title: str = "", ax: Axes | None = None) -> Figure:
    """Frequency against tip amplitude for the spring truncated at 3rd, 5th and 7th order.

    Parameters
    ----------
    frames : mapping
        ``{order: isolated_lag.frequency_amplitude frame}``.
    path : str or os.PathLike, optional
        File to write.
    tip_at_2mm : float, optional
        Tip amplitude at the 2 mm calibrated limit.
    title : str
        Title.
    ax : matplotlib Axes, optional
        Axes to draw into.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax,), made = axes_or_new(ax, figsize=(7, 4.5))
    for order, frame in frames.items():
        v = frame["tip_amplitude"]
        color = {3: "tab:green", 5: "tab:orange", 7: "tab:red"}.get(order, "k")
        ax.plot(v, frame["omega_perturbation_per_rev"], ORDER_STYLE.get(order, "-"), color=color,
                label=f"multiple scales, spring to $x^{order}$")
        ax.plot(v, frame["omega_exact_per_rev"], "o", ms=3, mfc="none", color=color, label=f"exact, spring to $x^{order}$")
    _calibrated_tip(ax, tip_at_2mm)
    ax.set_xlabel(r"tip amplitude $v_{tip}$")
    ax.set_ylabel(r"lag frequency $\omega_1$ (per rev)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return finish_figure(fig, path, made, title, ax)


def describing_functions(frames: Mapping[str, pd.DataFrame], path: str | os.PathLike | None = None, onset_mm: float | None = None,
                         title: str = "", axes: Sequence[Axes] | None = None,
                         calibrated_mm: float = CALIBRATED_AMPLITUDE_M * 1e3) -> Figure:
    """``K'``, ``K''`` and the loss factor against amplitude (mm), one line per variant.

    Parameters
    ----------
    frames : mapping
        ``{variant: elastomer.describing_table frame}``.
    path : str or os.PathLike, optional
        File to write.
    onset_mm : float, optional
        Amplitude (mm) where the static stiffness f(x)/x turns negative (a dotted line).
    title : str
        Title.
    axes : three matplotlib Axes, optional
        ``K'``, ``K''`` and loss-factor axes to draw into.
    calibrated_mm : float
        The law's calibrated deflection (mm; the model's
        ``calibrated_deflection_m``): amplitudes beyond it are shaded.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes, made = axes_or_new(axes, 3, 1, figsize=(7, 9), sharex=True)
    styles = {"exact": ("tab:blue", "-", "exact (c7 = 35/64)"), "published": ("tab:orange", "--", "published (c7 = 1/2)")}
    for variant, frame in frames.items():
        color, ls, label = styles.get(variant, ("k", "-", variant))
        x = frame["amplitude_mm"]
        axes[0].plot(x, frame["k_in_phase_n_per_m"] / 1e6, ls, color=color, label=label)
        axes[1].plot(x, frame["k_quadrature_n_per_m"] / 1e6, ls, color=color, label=label)
        axes[2].plot(x, frame["loss_factor"], ls, color=color, label=label)
    axes[0].set_ylabel(r"in-phase $K'$ (MN/m)")
    axes[1].set_ylabel(r"quadrature $K''$ (MN/m)")
    axes[2].set_ylabel(r"loss factor $K''/K'$")
    axes[2].set_ylim(-2, 4)
    top = max(frame["amplitude_mm"].max() for frame in frames.values())
    for ax in axes:
        if top > calibrated_mm:
            ax.axvspan(calibrated_mm, top, color="0.85", alpha=0.6, lw=0)
        if onset_mm is not None:
            ax.axvline(onset_mm, color="tab:red", lw=0.8, ls=":")
        ax.axhline(0, color="k", lw=0.6)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, title=f"shaded: beyond the {calibrated_mm:g} mm fit; dotted: f(x)/x < 0", title_fontsize=7)
    axes[2].set_xlabel("amplitude X (mm)")
    return finish_figure(fig, path, made, title, axes[0])


def hysteresis(loops: Sequence, path: str | os.PathLike | None = None, title: str = "", ax: Axes | None = None) -> Figure:
    """Force against deflection over one cycle for each ``HysteresisLoop``, with the equivalent ellipse.

    Parameters
    ----------
    loops : sequence of elastomer.HysteresisLoop
        The loops.
    path : str or os.PathLike, optional
        File to write.
    title : str
        Title.
    ax : matplotlib Axes, optional
        Axes to draw into.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax,), made = axes_or_new(ax, figsize=(6.5, 5))
    for loop, color in zip(loops, ("tab:blue", "tab:red", "tab:green", "tab:purple")):
        closed = np.r_[np.arange(loop.force_n.size), 0]  # back to the first sample: the Coulomb jump at x = X
        ax.plot(loop.deflection_m[closed] * 1e3, loop.force_n[closed] / 1e3, color=color,
                label=f"X = {loop.amplitude_m * 1e3:g} mm: K' = {loop.k_in_phase / 1e6:.4g} MN/m, K'' = {loop.k_quadrature / 1e6:.4g} MN/m")
        theta = np.linspace(0, 2 * np.pi, 400)
        x = loop.amplitude_m * np.cos(theta)
        ellipse = loop.k_in_phase * x - loop.k_quadrature * loop.amplitude_m * np.sin(theta)
        ax.plot(x * 1e3, ellipse / 1e3, ":", color=color, lw=0.9)
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("deflection x (mm)")
    ax.set_ylabel("force f (kN)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, title="solid: law driven in time; dotted: first harmonic", title_fontsize=7)
    return finish_figure(fig, path, made, title, ax)
