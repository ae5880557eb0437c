"""Matplotlib figures of the linear studies, and ``save_figure`` for every figure module.

Every figure function takes its data, an optional ``path`` and optional axes
to draw into (``ax=``, or ``axes=`` for a figure of several panels), and
returns the figure. Without axes it makes a figure with ``pyplot``; with a
path it writes the figure there (``save_figure``: the suffix ``.png``,
``.svg`` or ``.pdf`` picks the format) and closes a figure it made. Calling
a function twice on the same axes overlays two results (``style``,
``label``).

Importing this module leaves Matplotlib's backend alone: a notebook keeps
its inline figures, and a program that only writes files may choose ``Agg``
(``MPLBACKEND=Agg``).
"""

from collections.abc import Sequence

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .eigen import MODE_LABELS
from .errors import ValidationError
from .output import atomic_path

MODE_STYLE = {
    "lag_regressive": ("tab:blue", r"regressive lag $Z_r$"),
    "lag_progressive": ("tab:green", r"progressive lag $Z_p$"),
    "body_pitch": ("tab:orange", r"body pitch $\theta_y$"),
    "body_roll": ("tab:red", r"body roll $\theta_x$"),
    "hub_x": ("tab:orange", r"hub $x$"),
    "hub_y": ("tab:red", r"hub $y$"),
    "lag_collective": ("tab:gray", r"collective lag $\zeta_0$"),
    "lag_differential": ("tab:purple", r"differential lag $\zeta_d$"),
}

#: What makes a file differ between two writes of the same figure: the date in the
#: metadata and, in SVG, random ids (``svg.hashsalt``). Cleared or fixed on writing.
_UNDATED = {"svg": {"Date": None}, "pdf": {"CreationDate": None}, "png": {}}
_SVG_SALT = "groundres"


def save_figure(fig: Figure, path, close: bool = True) -> None:
    """Write ``fig`` to ``path`` atomically, in the format of its suffix; the same figure gives the same bytes.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or os.PathLike
        File to write; its suffix (``png``, ``svg``, ``pdf``) picks the format.
    close : bool
        Close the figure (``pyplot.close``) once written.
    """
    fmt = str(path).rsplit(".", 1)[-1].lower()
    with atomic_path(path) as tmp, matplotlib.rc_context({"svg.hashsalt": _SVG_SALT}):
        fig.savefig(tmp, dpi=130, bbox_inches="tight", format=fmt, metadata=_UNDATED.get(fmt))
    if close:
        plt.close(fig)


def _root(ax):
    """The figure ``ax`` is drawn in (the top-level one when it sits in a subfigure)."""
    fig = ax.figure
    while not isinstance(fig, Figure):
        fig = fig.figure
    return fig


def axes_or_new(given, nrows=1, ncols=1, **subplots):
    """``(figure, flat array of axes, made here)``: the ``given`` axes, or a new pyplot figure of ``nrows x ncols``.

    ``given``: one ``Axes`` or a sequence of ``nrows * ncols`` of them (any
    shape), or ``None``; ``subplots`` go to ``pyplot.subplots``.
    """
    if given is None:
        fig, axes = plt.subplots(nrows, ncols, squeeze=False, **subplots)
        return fig, axes.ravel(), True
    axes = np.atleast_1d(np.asarray(given, dtype=object)).ravel()
    if axes.size != nrows * ncols or not all(isinstance(a, Axes) for a in axes):
        raise ValidationError(f"axes must be {nrows * ncols} matplotlib Axes, got {given!r}", "axes")
    return _root(axes[0]), axes, False


def finish_figure(fig: Figure, path, made: bool, title: str = "", title_ax=None) -> Figure:
    """Give ``fig`` its title, write it if ``path`` is given (closing it if ``made`` here), return it."""
    if title:
        (title_ax.set_title(title, fontsize=9) if title_ax is not None else fig.suptitle(title, fontsize=9))
    if path is not None:
        save_figure(fig, path, close=made)
    return fig


def _suffix(label):
    return f", {label}" if label else ""


def _shade_unstable(ax, frame, label=""):
    """Shade the speed bands where any mode has ``sigma > 0``."""
    worst = frame.groupby("rpm")["sigma_per_s"].max()
    rpm = worst.index.to_numpy()
    ax.fill_between(rpm, 0, 1, where=worst.to_numpy() > 0, color="tab:red", alpha=0.12,
                    transform=ax.get_xaxis_transform(), step="mid", label="unstable" + _suffix(label))


def frequency_and_damping(frame: pd.DataFrame, path=None, title: str = "", axes: Sequence[Axes] | None = None,
                          style: str = "-", label: str = "") -> Figure:
    """Two panels versus rpm: frequency (Hz) and decay rate sigma (1/s) of each labelled mode.

    Parameters
    ----------
    frame : pandas.DataFrame
        An ``eigen_sweep``.
    path : str or os.PathLike, optional
        File to write.
    title : str
        Title above the panels.
    axes : pair of matplotlib Axes, optional
        Frequency and decay-rate axes to draw into (e.g. those of a previous
        call, to overlay a second model).
    style : str
        Matplotlib line style of this call's curves.
    label : str
        Appended to the legend entries (names this call's model).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax_f, ax_s), made = axes_or_new(axes, 2, 1, figsize=(7, 7), sharex=True)
    for mode in (mode for mode in MODE_STYLE if (frame["mode"] == mode).any()):
        rows = frame[frame["mode"] == mode]
        color, name = MODE_STYLE[mode]
        ax_f.plot(rows["rpm"], rows["freq_hz"], style, color=color, label=name + _suffix(label))
        ax_s.plot(rows["rpm"], rows["sigma_per_s"], style, color=color, label=name + _suffix(label))
    for ax in (ax_f, ax_s):
        _shade_unstable(ax, frame, label)
        ax.grid(alpha=0.3)
    ax_s.axhline(0, color="k", lw=0.8)
    ax_f.set_ylabel("frequency (Hz), fixed frame")
    ax_s.set_ylabel(r"$\sigma$ (1/s), > 0 unstable")
    ax_s.set_xlabel("rotor speed (rpm)")
    ax_f.legend(loc="upper left", fontsize=8)
    return finish_figure(fig, path, made, title, ax_f)


def unstable_modes(frame: pd.DataFrame) -> list[str]:
    """The labels of the modes with ``sigma > 0`` somewhere in ``frame``, in ``MODE_LABELS`` order."""
    unstable = set(frame.loc[frame["sigma_per_s"] > 0, "mode"])
    return [mode for mode in MODE_LABELS if mode in unstable]


def damping_comparison(frame: pd.DataFrame, path=None, modes: Sequence[str] | None = None, title: str = "",
                       ax: Axes | None = None) -> Figure:
    """Decay rate versus rpm of ``modes`` for each ``configuration`` of ``frame``.

    Parameters
    ----------
    frame : pandas.DataFrame
        A ``configuration_sweeps`` frame.
    path : str or os.PathLike, optional
        File to write.
    modes : sequence of str, optional
        Mode labels to draw. Default: the body modes and every mode that goes
        unstable (``sigma > 0``) in some configuration, so that the branch
        that goes unstable is drawn whatever its label.
    title : str
        Title.
    ax : matplotlib Axes, optional
        Axes to draw into.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if modes is None:
        modes = [mode for mode in MODE_LABELS if mode in ("body_roll", "body_pitch") or mode in unstable_modes(frame)]
    fig, (ax,), made = axes_or_new(ax, figsize=(7, 4.5))
    styles = ["-", "--", ":", "-."]
    for i, (name, group) in enumerate(frame.groupby("configuration", sort=False)):
        for mode in modes:
            rows = group[group["mode"] == mode]
            color, label = MODE_STYLE[mode]
            ax.plot(rows["rpm"], rows["sigma_per_s"], styles[i % len(styles)], color=color, label=f"{label}, {name}")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlabel("rotor speed (rpm)")
    ax.set_ylabel(r"$\sigma$ (1/s), > 0 unstable")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return finish_figure(fig, path, made, title, ax)


#: Panels of ``location_map`` per support: column of the location study, and what it is.
LOCATION_PANELS = {
    "pitch_roll": (("max_sigma_per_s", "least stable mode (any label)"), ("max_sigma_roll_per_s", "body roll"),
                   ("max_sigma_pitch_per_s", "body pitch")),
    "hub_xy": (("max_sigma_per_s", "least stable mode (any label)"), ("max_sigma_hub_y_per_s", "hub y"),
               ("max_sigma_hub_x_per_s", "hub x")),
}


def location_map(frame: pd.DataFrame, path=None, title: str = "", axes: Sequence[Axes] | None = None) -> Figure:
    """The worst sigma over the speed range on the ``xi1 x xi2`` grid: any mode, roll, pitch (hub y, hub x).

    Filled contours with the ``sigma = 0`` line; a grid with a single value
    of ``xi1`` or ``xi2`` cannot be contoured and is drawn as lines against
    the station that varies (one line per value of the other).

    Parameters
    ----------
    frame : pandas.DataFrame
        A ``location_study`` (of either support).
    path : str or os.PathLike, optional
        File to write.
    title : str
        Title above the panels.
    axes : three matplotlib Axes, optional
        Axes to draw into, in the order of the support's ``LOCATION_PANELS``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    xi1 = np.unique(frame["xi1"])
    xi2 = np.unique(frame["xi2"])
    surface = xi1.size > 1 and xi2.size > 1
    support_panels = LOCATION_PANELS["pitch_roll" if "max_sigma_roll_per_s" in frame else "hub_xy"]
    fig, panels, made = axes_or_new(axes, 1, len(support_panels), figsize=(15, 4.2), sharey=surface)
    for ax, (column, name) in zip(panels, support_panels):
        z = frame.pivot(index="xi2", columns="xi1", values=column).loc[xi2, xi1].to_numpy()
        if surface:
            filled = ax.contourf(xi1, xi2, z, levels=20, cmap="RdYlBu_r")
            if z.min() < 0 < z.max():
                ax.contour(xi1, xi2, z, levels=[0], colors="k", linewidths=1.2)
            fig.colorbar(filled, ax=ax, label=r"max $\sigma$ (1/s)")
            ax.set_xlabel(r"elastomer station $\xi_1$")
        else:
            along_xi1 = xi1.size > 1
            for k, other in enumerate(xi2 if along_xi1 else xi1):
                values = z[k, :] if along_xi1 else z[:, k]
                ax.plot(xi1 if along_xi1 else xi2, values, "o-", ms=3,
                        label=(rf"$\xi_2$ = {other:g}" if along_xi1 else rf"$\xi_1$ = {other:g}"))
            ax.axhline(0, color="k", lw=0.8)
            ax.set_xlabel(r"elastomer station $\xi_1$" if along_xi1 else r"torque-tube attachment $\xi_2$")
            ax.set_ylabel(r"max $\sigma$ (1/s), > 0 unstable")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        ax.set_title(f"{name}: worst over the speed range", fontsize=9)
    if surface:
        panels[0].set_ylabel(r"torque-tube attachment $\xi_2$")
    return finish_figure(fig, path, made, title)


def convergence(frame: pd.DataFrame, path=None, title: str = "", ax: Axes | None = None) -> Figure:
    """Peak sigma versus the number of Rayleigh-Ritz functions (a ``convergence_in_modes`` frame).

    Parameters
    ----------
    frame : pandas.DataFrame
        A ``convergence_in_modes`` frame.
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
    fig, (ax,), made = axes_or_new(ax, figsize=(5.5, 3.5))
    ax.plot(frame["modes"], frame["max_sigma_per_s"], "o-", color="tab:red")
    labels = pd.unique(frame["mode_at_max"]) if "mode_at_max" in frame else []
    which = MODE_STYLE[labels[0]][1] if len(labels) == 1 else "least stable mode"
    ax.set_xlabel("comparison functions n")
    ax.set_ylabel(rf"peak $\sigma$ (1/s), {which}")
    ax.grid(alpha=0.3)
    return finish_figure(fig, path, made, title, ax)


def basis_convergence(frame: pd.DataFrame, path=None, title: str = "") -> Figure:
    """``|Psi_1 / Psi_1(reference) - 1|`` and the peak roll sigma against the basis' size (a ``basis_convergence`` frame).

    Left: the relative error of the elastomer deformation of the first mode,
    log-log, one line per basis (the reference row left out). Right: the peak
    body-roll ``sigma`` (1/s).

    Parameters
    ----------
    frame : pandas.DataFrame
        A ``studies.basis_convergence`` frame.
    path : str or os.PathLike, optional
        File to write.
    title : str
        Title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (error, peak), made = axes_or_new(None, ncols=2, figsize=(9.0, 3.5))
    names = {"cantilever": "cantilever functions", "fe": "finite elements"}
    for (basis, rows), color in zip(frame.groupby("blade_basis", sort=False), ("tab:red", "tab:blue")):
        shown = rows[~rows["reference"]]
        error.loglog(shown["size"], np.abs(shown["Psi1_relative_error"]), "o-", color=color, label=names.get(basis, basis))
        peak.plot(rows["size"], rows["max_roll_sigma_per_s"], "o-", color=color, label=names.get(basis, basis))
    error.set_xlabel("functions or elements n")
    error.set_ylabel(r"$|\Psi_1 / \Psi_1^{ref} - 1|$")
    peak.set_xlabel("functions or elements n")
    peak.set_ylabel(r"peak body-roll $\sigma$ (1/s)")
    for ax in (error, peak):
        ax.grid(alpha=0.3, which="both")
        ax.legend()
    fig.tight_layout()
    return finish_figure(fig, path, made, title)
