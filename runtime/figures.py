"""Matplotlib figures of the linear studies, and ``save_figure`` for every figure module.

The file suffix (``.png``, ``.svg``, ``.pdf``) picks the format; figures are
written atomically. Importing this module selects the non-interactive Agg
backend.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .eigen import MODE_LABELS  # noqa: E402
from .output import atomic_path  # noqa: E402

MODE_STYLE = {
    "lag_regressive": ("tab:blue", r"regressive lag $Z_r$"),
    "lag_progressive": ("tab:green", r"progressive lag $Z_p$"),
    "body_pitch": ("tab:orange", r"body pitch $\theta_y$"),
    "body_roll": ("tab:red", r"body roll $\theta_x$"),
}


def save_figure(fig, path):
    """Write ``fig`` to ``path`` atomically, in the format of its suffix, and close it."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=130, bbox_inches="tight", format=str(path).rsplit(".", 1)[-1])
    plt.close(fig)


def _shade_unstable(ax, frame):
    """Shade the speed bands where any mode has ``sigma > 0``."""
    worst = frame.groupby("rpm")["sigma_per_s"].max()
    rpm = worst.index.to_numpy()
    ax.fill_between(rpm, 0, 1, where=worst.to_numpy() > 0, color="tab:red", alpha=0.12,
                    transform=ax.get_xaxis_transform(), step="mid", label="unstable")


def frequency_and_damping(frame, path, title=""):
    """Two panels versus rpm: frequency (Hz) and decay rate sigma (1/s) of each labelled mode."""
    fig, (ax_f, ax_s) = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
    for mode in MODE_LABELS:
        rows = frame[frame["mode"] == mode]
        color, label = MODE_STYLE[mode]
        ax_f.plot(rows["rpm"], rows["freq_hz"], color=color, label=label)
        ax_s.plot(rows["rpm"], rows["sigma_per_s"], color=color, label=label)
    for ax in (ax_f, ax_s):
        _shade_unstable(ax, frame)
        ax.grid(alpha=0.3)
    ax_s.axhline(0, color="k", lw=0.8)
    ax_f.set_ylabel("frequency (Hz), fixed frame")
    ax_s.set_ylabel(r"$\sigma$ (1/s), > 0 unstable")
    ax_s.set_xlabel("rotor speed (rpm)")
    ax_f.legend(loc="upper left", fontsize=8)
    if title:
        ax_f.set_title(title, fontsize=9)
    save_figure(fig, path)


def damping_comparison(frame, path, modes=("body_roll", "body_pitch"), title=""):
    """Decay rate versus rpm of ``modes`` for each ``configuration`` of ``frame``."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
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
    if title:
        ax.set_title(title, fontsize=9)
    save_figure(fig, path)


def location_map(frame, path, title=""):
    """Filled contours of the worst roll and pitch sigma over the ``xi1 x xi2`` grid."""
    xi1 = np.unique(frame["xi1"])
    xi2 = np.unique(frame["xi2"])
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
    for ax, short, name in zip(axes, ("roll", "pitch"), ("body roll", "body pitch")):
        z = frame.pivot(index="xi2", columns="xi1", values=f"max_sigma_{short}_per_s").loc[xi2, xi1].to_numpy()
        filled = ax.contourf(xi1, xi2, z, levels=20, cmap="RdYlBu_r")
        if z.min() < 0 < z.max():
            ax.contour(xi1, xi2, z, levels=[0], colors="k", linewidths=1.2)
        fig.colorbar(filled, ax=ax, label=rf"max $\sigma$ {name} (1/s)")
        ax.set_xlabel(r"elastomer station $\xi_1$")
        ax.set_title(f"{name}: worst over the speed range", fontsize=9)
    axes[0].set_ylabel(r"torque-tube attachment $\xi_2$")
    if title:
        fig.suptitle(title, fontsize=9)
    save_figure(fig, path)


def convergence(frame, path, title=""):
    """Peak sigma versus the number of Rayleigh-Ritz functions."""
    fig, ax = plt.subplots(figsize=(5.5, 3.5))
    ax.plot(frame["modes"], frame["max_sigma_per_s"], "o-", color="tab:red")
    ax.set_xlabel("comparison functions n")
    ax.set_ylabel(r"peak roll $\sigma$ (1/s)")
    ax.grid(alpha=0.3)
    if title:
        ax.set_title(title, fontsize=9)
    save_figure(fig, path)
