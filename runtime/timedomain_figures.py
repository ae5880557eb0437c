"""Figures of the time-domain studies: time histories, the stability map, linear vs nonlinear elastomer.

Every figure makes the elastomer's range visible: the calibrated 2 mm and the
onset of negative stiffness of the polynomial as dashed lines on deflection
axes, and, on the map, the cells whose runs went past them.

Each function draws into the axes it is given (``ax=`` or ``axes=``; new ones
otherwise, ``figures.axes_or_new``), returns the figure, and writes it only
when given a ``path`` (``figures.finish_figure``: the suffix picks the format,
the file is written atomically). Importing this module leaves Matplotlib's
backend alone, so the figures show in a notebook. Two runs on one figure::

    fig = time_histories(run_a)
    time_histories(run_b, axes=fig.axes)
"""

import textwrap

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from .figures import axes_or_new, finish_figure


def _onset_mm(result, onset_mm):
    return result.negative_stiffness_onset_m * 1e3 if onset_mm is None else onset_mm

VERDICT_STYLE = {
    "stable": ("tab:green", "o", "stable"),
    "limit_cycle": ("tab:orange", "s", "limit cycle"),
    "neutral": ("tab:olive", "D", "neutral (holds, not settled)"),
    "unstable": ("tab:red", "^", "unstable"),
    "solver_failed": ("tab:gray", "X", "solver failed"),
}
BLADE_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")


def _range_lines(ax, onset_mm, calibrated_mm):
    """Dashed lines at +-x_c (the calibrated range, the run's model's) and +-onset of negative stiffness."""
    for sign in (1, -1):
        ax.axhline(sign * calibrated_mm, color="0.4", ls="--", lw=0.8, label=f"calibrated range ({calibrated_mm:.3g} mm)" if sign > 0 else None)
        if np.isfinite(onset_mm):
            ax.axhline(sign * onset_mm, color="tab:red", ls="--", lw=0.8,
                       label=f"negative stiffness from {onset_mm:.3g} mm" if sign > 0 else None)


def _law(system):
    """``nonlinear elastomer (tangent beyond 2 mm)``: the law of a run's equations."""
    beyond = "" if system.elastomer == "linear" else f" ({system.extrapolation} beyond {system.calibrated_deflection_m * 1e3:.3g} mm)"
    return f"{system.elastomer} elastomer{beyond}"


def _verdict_line(result):
    v = result.verdict
    flags = []
    if v.left_calibrated_range:
        flags.append("LEFT the calibrated range")
    if v.negative_stiffness_reached:
        flags.append("REACHED negative stiffness")
    rate = "n/a" if not np.isfinite(v.growth_rate_per_s) else f"{v.growth_rate_per_s:+.3g} 1/s"
    return (f"{v.verdict}, growth rate {rate}, max deflection {v.max_elastomer_deflection_mm:.3g} mm"
            + (" - " + ", ".join(flags) if flags else ""))


def _support_histories(result):
    """``(((label, values), (label, values)), axis label)`` of the support's motion: roll and pitch (deg), or the hub's x and y (mm)."""
    if result.system.support == "hub_xy":
        return (("hub x", result.hub_mm[:, 0]), ("hub y", result.hub_mm[:, 1])), "hub displacement (mm)"
    return ((r"roll $\theta_x$", result.roll_deg), (r"pitch $\theta_y$", result.pitch_deg)), "fuselage angle (deg)"


def _response(result):
    """``(values, axis label)`` of the response the verdict judges: the roll (deg), or the hub's ``h = max(|x|, |y|)`` (mm)."""
    if result.system.support == "hub_xy":
        return np.max(np.abs(result.hub_mm), axis=1), r"hub $h = \max(|x|, |y|)$ (mm)"
    return result.roll_deg, r"roll $\theta_x$ (deg)"


def _disturbance(initial):
    """The initial disturbance of a run, for titles: ``roll0 .. deg`` or ``hub x0 .. mm``."""
    if hasattr(initial, "hub_x0_mm"):
        return f"hub x0 {initial.hub_x0_mm:g} mm" + (f", y0 {initial.hub_y0_mm:g} mm" if initial.hub_y0_mm else "")
    return f"roll0 {initial.roll0_deg:g} deg"


def time_histories(result, path=None, onset_mm: float | None = None, title: str = "", *, axes=None) -> Figure:
    """Two panels over time (s): every blade's elastomer deflection (mm), and fuselage pitch and roll (deg) or the hub's x and y (mm).

    Parameters
    ----------
    result : SimulationResult
    path : path-like, optional
        Where to write the figure (``.png``, ``.svg``, ``.pdf``).
    onset_mm : float, optional
        Onset of negative stiffness drawn on the deflections (default: the run's).
    title : str
        Added below the verdict line.
    axes : pair of Matplotlib axes, optional
        Deflections and angles are drawn there.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax_b, ax_f), made = axes_or_new(axes, 2, 1, figsize=(8, 6.5), sharex=True)
    onset_mm = _onset_mm(result, onset_mm)
    t = result.t
    for k in range(result.system.blades):
        ax_b.plot(t, result.deflection_mm[:, k], lw=0.8, color=BLADE_COLORS[k % len(BLADE_COLORS)], label=f"blade {k + 1}")
    _range_lines(ax_b, onset_mm, result.system.calibrated_deflection_m * 1e3)
    ax_b.set_ylabel("elastomer deflection $D_k$ (mm)")
    ax_b.legend(fontsize=7, ncol=3, loc="upper right")
    (first, second), ylabel = _support_histories(result)
    ax_f.plot(t, first[1], color="tab:red", lw=0.9, label=first[0])
    ax_f.plot(t, second[1], color="tab:orange", lw=0.9, label=second[0])
    ax_f.set_ylabel(ylabel)
    ax_f.set_xlabel("time (s)")
    ax_f.legend(fontsize=8, loc="upper right")
    for ax in (ax_b, ax_f):
        ax.grid(alpha=0.3)
    header = f"{result.system.rpm:g} rpm, {_law(result.system)}, {result.system.kinematics} kinematics: {_verdict_line(result)}"
    ax_b.set_title(textwrap.fill(header, 110) + (f"\n{textwrap.fill(title, 130)}" if title else ""), fontsize=7)
    return finish_figure(fig, path, made)


def hub_histories(result, path=None, title: str = "", *, axes=None) -> Figure:
    """Two panels over time (s) of an articulated run: every blade's lag angle (deg), and the hub's x and y (mm).

    Parameters
    ----------
    result : timedomain.articulated_system.ArticulatedResult
    path : path-like, optional
        Where to write the figure (``.png``, ``.svg``, ``.pdf``).
    title : str
        Added below the verdict line.
    axes : pair of Matplotlib axes, optional
        Lag angles and hub displacement are drawn there.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax_b, ax_h), made = axes_or_new(axes, 2, 1, figsize=(8, 6.5), sharex=True)
    t, v = result.t, result.verdict
    for k in range(result.system.blades):
        ax_b.plot(t, result.lag_deg[:, k], lw=0.8, color=BLADE_COLORS[k % len(BLADE_COLORS)], label=f"blade {k + 1}")
    ax_b.set_ylabel(r"lag angle $\zeta_k$ (deg)")
    ax_b.legend(fontsize=7, ncol=3, loc="upper right")
    ax_h.plot(t, result.hub_mm[:, 0], color="tab:red", lw=0.9, label="hub x")
    ax_h.plot(t, result.hub_mm[:, 1], color="tab:orange", lw=0.9, label="hub y")
    ax_h.set_ylabel("hub displacement (mm)")
    ax_h.set_xlabel("time (s)")
    ax_h.legend(fontsize=8, loc="upper right")
    for ax in (ax_b, ax_h):
        ax.grid(alpha=0.3)
    rate = "n/a" if not np.isfinite(v.growth_rate_per_s) else f"{v.growth_rate_per_s:+.3g} 1/s"
    header = f"{result.system.rpm:g} rpm: {v.verdict}, growth rate {rate}, max lag {v.max_lag_deg:.3g} deg"
    ax_b.set_title(textwrap.fill(header, 110) + (f"\n{textwrap.fill(title, 130)}" if title else ""), fontsize=7)
    return finish_figure(fig, path, made)


def elastomer_comparison(nonlinear, linear, path=None, onset_mm: float | None = None, title: str = "", *, axes=None) -> Figure:
    """The same case with the nonlinear law and the linear equivalent: the response judged (roll, or hub ``h``) and blade 1's deflection (mm).

    ``nonlinear`` and ``linear`` are the two :class:`SimulationResult`; ``path``,
    ``onset_mm`` (default: the nonlinear run's), ``title`` and ``axes`` (response,
    then deflection) as for :func:`time_histories`. Returns the figure.
    """
    return law_comparison({"nonlinear": nonlinear, "linear": linear}, path, onset_mm, title, axes=axes)


#: Legend names of :func:`law_comparison`'s usual runs; any other name is shown as given.
_RUN_NAMES = {"nonlinear": "nonlinear law", "linear": "linear K_eq, C_eq"}


def law_comparison(runs: dict, path=None, onset_mm: float | None = None, title: str = "", *, axes=None) -> Figure:
    """The same case with several laws (``{name: SimulationResult}``): the response judged (roll in deg, or hub ``h`` in mm) and blade 1's deflection (mm).

    The first run is drawn solid, the others dashed and dotted; the deflection
    axis carries the first run's calibrated range and ``onset_mm`` (default:
    the first run's onset of negative stiffness; the lines of a run with
    another extrapolation are in its legend entry). ``path``, ``title`` and
    ``axes`` (response, then deflection) as for :func:`time_histories`. Returns the figure.
    """
    fig, (ax_f, ax_b), made = axes_or_new(axes, 2, 1, figsize=(8, 6.5), sharex=True)
    first = next(iter(runs.values()))
    onset_mm = _onset_mm(first, onset_mm)
    lines = []
    for (name, result), style in zip(runs.items(), ("-", "--", ":", "-.")):
        label = _RUN_NAMES.get(name, name)
        ax_f.plot(result.t, _response(result)[0], style, lw=0.9, label=f"{label}: {result.verdict.verdict}")
        ax_b.plot(result.t, result.deflection_mm[:, 0], style, lw=0.9, label=label)
        lines.append(f"{label}: {_verdict_line(result)}")
    _range_lines(ax_b, onset_mm, first.system.calibrated_deflection_m * 1e3)
    ax_f.set_ylabel(_response(first)[1])
    ax_b.set_ylabel("blade 1 deflection (mm)")
    ax_b.set_xlabel("time (s)")
    for ax in (ax_f, ax_b):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    ax_f.set_title(f"{first.system.rpm:g} rpm, {_disturbance(first.initial)}\n" + "\n".join(lines) + (f"\n{title}" if title else ""),
                   fontsize=7)
    return finish_figure(fig, path, made)


def _regular_grid(frame):
    """``(rpm, roll0, index)`` if the cells fill a rectangular grid, else ``None``."""
    rpm, roll0 = np.unique(frame["rpm"]), np.unique(frame["roll0_deg"])
    if len(frame) != rpm.size * roll0.size or rpm.size < 2 or roll0.size < 2:
        return None
    return rpm, roll0, frame.set_index(["roll0_deg", "rpm"]).sort_index()


def _edges(values):
    mid = (values[1:] + values[:-1]) / 2
    return np.concatenate([[values[0] - (mid[0] - values[0])], mid, [values[-1] + (values[-1] - mid[-1])]])


def stability_map(frame, path=None, unstable_ranges: dict | None = None, boundary=None, title: str = "", *, ax=None,
                  predicted=None) -> Figure:
    """Verdict of each ``(rpm, roll0_deg)`` cell (``(rpm, hub_x0_mm)`` of a map judged on the hub), with the eigenanalysis's unstable speeds as dashed lines.

    ``unstable_ranges``: ``{label: [(rpm_start, rpm_end), ...]}`` (from
    ``studies.unstable_ranges`` of an ``eigen_sweep``); ``boundary``: a
    DataFrame with ``rpm, boundary_roll0_deg`` (``boundary_hub_x0_mm``) drawn as a line; ``predicted``:
    a DataFrame with ``rpm, roll0_deg`` (``hub_x0_mm``: the describing-function threshold
    mapped to an initial disturbance, ``describing_stability.threshold_initial_disturbance``) drawn as a
    dashed line. On a full grid
    the cells are coloured by verdict and the regions whose runs left the
    calibrated deflection (2 mm by default), or reached negative stiffness, are outlined, and the
    cells an adaptive map ran (``computed``) are dotted when some were inferred; otherwise
    (bisection runs) each run is a marker, with a dot or a cross for the flags.
    Drawn into ``ax`` if given; written to ``path`` if given; returns the figure.
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    fig, (ax,), made = axes_or_new(ax, figsize=(8.5, 5.5))
    hub = "hub_x0_mm" in frame  # a map judged on the hub (``table.HUB_COLUMNS``, ``table.ARTICULATED_COLUMNS``)
    if hub:
        frame = frame.rename(columns={"hub_x0_mm": "roll0_deg"})
    order = list(VERDICT_STYLE)
    handles = []
    grid = _regular_grid(frame)
    if grid is not None:
        rpm, roll0, cells = grid
        codes = np.array([order.index(v) for v in cells["verdict"]]).reshape(roll0.size, rpm.size)
        cmap = ListedColormap([VERDICT_STYLE[v][0] for v in order])
        ax.pcolormesh(_edges(rpm), _edges(roll0), codes, cmap=cmap, vmin=-0.5, vmax=len(order) - 0.5, alpha=0.75)
        for v in order:
            count = int((cells["verdict"] == v).sum())
            if count:
                handles.append(Patch(color=VERDICT_STYLE[v][0], alpha=0.75, label=f"{VERDICT_STYLE[v][2]} ({count})"))
        for column, style, label in (("left_calibrated_range", "k:", "runs beyond the calibrated deflection"),
                                     ("negative_stiffness_reached", "k-", "runs into negative stiffness")):
            field = cells[column].astype(float).to_numpy().reshape(roll0.size, rpm.size)
            if 0 < field.sum() < field.size:
                ax.contour(rpm, roll0, field, levels=[0.5], colors="k", linestyles=style[1:], linewidths=1.0)
            if field.sum():
                handles.append(plt.Line2D([], [], color="k", ls=style[1:], label=f"{label} ({int(field.sum())}) beyond this line"))
        run = frame[frame["computed"].astype(bool)] if "computed" in frame else frame
        if len(run) < len(frame):  # an adaptive map: where the runs were
            handles.append(ax.scatter(run["rpm"], run["roll0_deg"], s=3, color="k", marker=".", lw=0,
                                      label=f"cells run ({len(run)} of {len(frame)}; the others inferred from them)"))
    else:
        for verdict, (color, marker, label) in VERDICT_STYLE.items():
            rows = frame[frame["verdict"] == verdict]
            if len(rows):
                handles.append(ax.scatter(rows["rpm"], rows["roll0_deg"], s=16, color=color, marker=marker, label=f"{label} ({len(rows)})", lw=0))
        left = frame[frame["left_calibrated_range"].astype(bool) & ~frame["negative_stiffness_reached"].astype(bool)]
        neg = frame[frame["negative_stiffness_reached"].astype(bool)]
        if len(left):
            handles.append(ax.scatter(left["rpm"], left["roll0_deg"], s=4, color="k", marker=".", label="left the calibrated deflection"))
        if len(neg):
            handles.append(ax.scatter(neg["rpm"], neg["roll0_deg"], s=12, color="k", marker="x", lw=0.6, label="reached negative stiffness"))
    styles = ["--", "-.", ":"]
    for i, (mode, ranges) in enumerate((unstable_ranges or {}).items()):
        for start, end in ranges:
            for edge in (start, end):
                ax.axvline(edge, color="tab:blue", ls=styles[i % len(styles)], lw=1.4)
            handles.append(plt.Line2D([], [], color="tab:blue", ls=styles[i % len(styles)],
                                      label=f"eigenanalysis: {mode} unstable {start:g}-{end:g} rpm"))
    if boundary is not None and len(boundary):
        handles += ax.plot(boundary["rpm"], boundary["boundary_hub_x0_mm" if hub else "boundary_roll0_deg"], "k-o", ms=3, lw=1.2, label="boundary (bisection)")
    if predicted is not None and len(predicted):
        mapped = ax.get_ylim()  # the threshold leaves the figure where it is above the disturbances mapped
        handles += ax.plot(predicted["rpm"], predicted["hub_x0_mm" if hub else "roll0_deg"], "--", color="tab:purple", lw=1.6,
                           label="describing function: threshold as initial " + ("hub displacement" if hub else "roll"))
        ax.set_ylim(*mapped)
    ax.set_xlabel("rotor speed (rpm)")
    ax.set_ylabel("initial hub displacement $x(0)$ (mm)" if hub else r"initial roll $\theta_x(0)$ (deg)")
    ax.grid(alpha=0.3)
    ax.legend(handles=handles, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, framealpha=0.9)
    if title:
        ax.set_title(textwrap.fill(title, 120), fontsize=7)
    return finish_figure(fig, path, made)
