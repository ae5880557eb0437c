"""``groundres report``: every study of the default rotor, as one HTML page.

Each study is a function ``study(model, grids, folder) -> Section`` that
computes its tables, writes its CSVs and figure into ``folder`` and returns
what the page shows: a title, the figure, a caption naming every parameter
that made it, a small table of key numbers, the CSV files behind it, and the
stability of each configuration it studied for the summary at the top of the
page. Wherever a study quotes a stability result it names the least stable
mode whatever its label, and the speed ranges where any mode has
``sigma > 0``.

``run_report`` runs them in order with a progress line per study and writes
``index.html`` (figures embedded, so the page is self-contained; PNG and CSV
files sit beside it). Without a model the linear studies use ``Model()`` (the
spec's baseline) and the time-domain studies ``time_domain_model()`` (with
the landing-gear damping of spec section 4); a model that is passed is used
as given by every study.
"""

import base64
import html
import os
import re
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

import numpy as np
import pandas as pd

from . import articulated, design_report, elastomer, figures, floquet_figures, generated, isolated_lag, lag_figures, timedomain_figures
from .describing_stability import describing_stability, threshold_initial_disturbance
from .eigen import FRACTIONS, eigen_sweep
from .errors import GroundresWarning
from .floquet import floquet_sweep, unstable_speeds
from .output import atomic_path, write_csv
from .parameters import BLADE_FACTORS, Model, load_model, time_domain_model
from .studies import (basis_convergence, configuration_sweeps, convergence_in_modes, least_stable, location_study,
                      speed_ranges, unstable_ranges)
from .timedomain import simulate, stability_map
from .timedomain.constants import DEFAULT_COARSE

#: Agreement of the adaptive with the full stability map on the report's default map and model, as
#: measured by benchmarks/bench_maps.py (docs/timedomain.md, Benchmarks); quoted in the caption.
ADAPTIVE_AGREEMENT = "99.83 % (4592 of 4600)"
ELASTOMER_LAW = ("K1", "K3", "K5", "K7", "F", "h1")
#: Parameters of the fuselage and the linear elastomer's amplitude: not used by the isolated blade.
NOT_ISOLATED_BLADE = ("blades", "amplitude", "describing", "I_x", "I_y", "xi_h", "roll_frequency_hz",
                      "pitch_frequency_hz", "zeta_roll", "zeta_pitch")


def location_stations(quick: bool) -> tuple[np.ndarray, np.ndarray]:
    """The location study's stations ``(xi1, xi2)``: 0.01-0.1 and 0.15-0.35, every 0.01 (quick: 0.02)."""
    step = 0.02 if quick else 0.01
    return np.round(np.arange(0.01, 0.1 + 1e-9, step), 10), np.round(np.arange(0.15, 0.35 + 1e-9, step), 10)


@dataclass(frozen=True)
class Grids:
    """Resolution of the studies: ``full`` or ``quick`` (coarser grids, same studies)."""

    rpm: np.ndarray
    location_xi1: np.ndarray
    location_xi2: np.ndarray
    location_rpm: np.ndarray
    peak_rpm: np.ndarray
    amplitude_mm: np.ndarray
    tip_amplitude: np.ndarray
    map_rpm: np.ndarray
    map_roll0_deg: np.ndarray
    quick: bool = False
    #: First spacing of the adaptive stability map, in cells; ``None``: every cell run.
    map_coarse: int | None = None

    @classmethod
    def make(cls, quick, full_map=False):
        """The grids; the full report's stability map adaptive (``DEFAULT_COARSE``) unless ``full_map``.

        The quick map (19 x 20 cells, 25 rpm x 0.5 deg) runs every cell: its
        coarse spacing would be wider than the one the adaptive map's
        agreement was measured at, and it is cheap.
        """
        step = 10.0 if quick else 2.0
        location_xi1, location_xi2 = location_stations(quick)
        return cls(
            quick=quick,
            map_coarse=None if quick or full_map else DEFAULT_COARSE,
            rpm=np.arange(50.0, 700.0 + step / 2, step),
            location_xi1=location_xi1,
            location_xi2=location_xi2,
            location_rpm=np.arange(250.0, 700.0 + 2.5, 10.0 if quick else 5.0),
            peak_rpm=np.arange(440.0, 620.0 + 0.25, 2.0 if quick else 0.5),
            amplitude_mm=np.round(np.arange(0.05, 3.0 + 1e-9, 0.1 if quick else 0.05), 10),
            tip_amplitude=np.round(np.arange(0.0, 0.04 + 1e-9, 0.004 if quick else 0.001), 10),
            map_rpm=np.arange(250.0, 700.0 + 1e-9, 25.0 if quick else 10.0),
            map_roll0_deg=np.round(np.arange(0.5, 10.0 + 1e-9, 0.5), 10) if quick else np.round(np.arange(0.1, 10.0 + 1e-9, 0.1), 10),
        )


@dataclass(frozen=True)
class Stability:
    """One configuration's line in the summary: is it stable, where not, and how bad it gets."""

    configuration: str
    verdict: str  # "stable", "unstable", or a time-domain verdict
    unstable: str  # speed ranges, or "none"
    worst: str  # the least stable mode (or run) and its sigma


@dataclass
class Section:
    """What the page shows of one study."""

    title: str
    figure: str
    caption: str
    numbers: list = field(default_factory=list)  # rows of (quantity, value), or of ``columns``
    csv: list = field(default_factory=list)
    stability: list = field(default_factory=list)  # Stability of each configuration studied
    columns: tuple = ()  # header of ``numbers`` when its rows are not (quantity, value)
    anchor: str = ""  # set by run_report


def _number(value, spec):
    """``value`` formatted, or why it has none (the page shows no NaN)."""
    return f"{value:{spec}}" if np.isfinite(value) else "none: the orbit is not confined by the potential well"


def caption(model, what, skip=()):
    """A section's caption: ``what`` it shows, then every field of the model that made it (but ``skip``)."""
    return f"{what} Model: {model.describe(skip=skip)}."


def elastomer_study(model, grids, folder):
    frames = {variant: elastomer.describing_table(model, grids.amplitude_mm, variant) for variant in ("exact", "published")}
    for variant, frame in frames.items():
        write_csv(frame, folder / f"elastomer_{variant}.csv")
    onset = elastomer.negative_stiffness_onset(model)
    lag_figures.describing_functions(frames, folder / "elastomer.png", onset_mm=onset * 1e3,
                                     calibrated_mm=model.calibrated_deflection_m * 1e3)
    exact = frames["exact"].set_index("amplitude_mm")
    numbers = [("static stiffness f(x)/x turns negative at", f"{onset * 1e3:.3f} mm")]
    for mm in (1.0, 2.0):
        row = exact.loc[exact.index[np.argmin(np.abs(exact.index - mm))]]
        numbers.append((f"K', K'', loss factor at {row.name:g} mm (exact)",
                        f"{row['k_in_phase_n_per_m']:.4g} N/m, {row['k_quadrature_n_per_m']:.4g} N/m, {row['loss_factor']:.3f}"))
    return Section(
        "The elastomer: describing functions and loss factor",
        "elastomer.png",
        f"K'(X), K''(X) and K''/K' of the law of spec section 1 for x = X cos(omega t), both K7 coefficients "
        f"(exact 35/64, published 1/2). Elastomer: {model.describe(only=ELASTOMER_LAW)}.",
        numbers,
        ["elastomer_exact.csv", "elastomer_published.csv"],
    )


def hysteresis_study(model, grids, folder):
    omega = elastomer.working_frequency(model)
    loops = [elastomer.hysteresis_loop(model, X, omega) for X in (1.5e-3, 2e-3)]
    write_csv(elastomer.loops_frame(loops), folder / "hysteresis.csv")
    lag_figures.hysteresis(loops, folder / "hysteresis.png")
    numbers = [
        (f"{loop.amplitude_m * 1e3:g} mm: K' loop / closed form - 1, K'' loop / closed form - 1",
         f"{loop.in_phase_error:.1e}, {loop.quadrature_error:.1e}")
        for loop in loops
    ]
    return Section(
        "Hysteresis loops at 1.5 and 2 mm",
        "hysteresis.png",
        caption(model, f"Force against deflection over one cycle, the law driven in time at omega = {omega:.4g} rad/s "
                 "(first rotating lag frequency at the nominal speed, elastomer stiffness K1); K', K'' recovered by Fourier analysis.",
                 NOT_ISOLATED_BLADE),
        numbers,
        ["hysteresis.csv"],
    )


def frequency_amplitude_study(model, grids, folder):
    frames, limits = {}, {}
    for mode in (1, 2):
        frames[mode] = isolated_lag.frequency_amplitude(model, grids.tip_amplitude, mode=mode, order=7)
        limits[mode] = frames[mode].attrs["tip_at_calibrated_limit"]
        write_csv(frames[mode], folder / f"frequency_amplitude_mode{mode}.csv")
    lag_figures.two_modes(frames, folder / "frequency_amplitude.png", tips_at_2mm=limits)
    numbers = []
    for mode, frame in frames.items():
        at = frame.iloc[np.argmin(np.abs(frame["tip_amplitude"] - limits[mode]))]
        numbers.append((f"mode {mode}: linear, and exact at tip amplitude {at['tip_amplitude']:g} (per rev)",
                        f"{frame['omega_linear_per_rev'].iloc[0]:.5f}, {_number(at['omega_exact_per_rev'], '.5f')}"))
        numbers.append((f"mode {mode}: tip amplitude at 2 mm elastomer deflection", f"{limits[mode]:.4f}"))
    return Section(
        "Lag frequency versus amplitude: modes 1 and 2",
        "frequency_amplitude.png",
        caption(model, f"Isolated blade at {isolated_lag.nominal_rpm(model):.1f} rpm, elastomer spring to 7th order "
                 "projected on each mode; multiple scales against the exact frequency (energy integral). "
                 "Beyond the marked tip amplitude the elastomer leaves its 2 mm calibrated range.", NOT_ISOLATED_BLADE),
        numbers,
        [f"frequency_amplitude_mode{m}.csv" for m in frames],
    )


def spring_order_study(model, grids, folder):
    by_order = {order: isolated_lag.frequency_amplitude(model, grids.tip_amplitude, mode=1, order=order) for order in (3, 5, 7)}
    for order, frame in by_order.items():
        write_csv(frame, folder / f"frequency_amplitude_order{order}.csv")
    limit = by_order[7].attrs["tip_at_calibrated_limit"]
    lag_figures.truncations(by_order, folder / "spring_order.png", tip_at_2mm=limit)
    numbers = []
    for order, frame in by_order.items():
        at = frame.iloc[np.argmin(np.abs(frame["tip_amplitude"] - limit))]
        numbers.append((f"spring to x^{order}: exact frequency at tip amplitude {at['tip_amplitude']:g} (2 mm), per rev",
                        _number(at["omega_exact_per_rev"], ".5f")))
    return Section(
        "Effect of the spring order on the lag frequency",
        "spring_order.png",
        caption(model, "Lag mode 1 with the elastomer spring truncated at 3rd, 5th and 7th order.", NOT_ISOLATED_BLADE),
        numbers,
        [f"frequency_amplitude_order{o}.csv" for o in by_order],
    )


def ranges_text(ranges):
    """``250-300 rpm, 520-700 rpm`` of ``(start, end)`` speed ranges; ``none`` if there are none."""
    return ", ".join(f"{a:g}-{b:g} rpm" for a, b in ranges) or "none"


def least_stable_text(row):
    """``lag_regressive +0.882 1/s at 526 rpm (energy: lag 0.67, roll 0.32, pitch 0.01)`` of a sweep's row (the articulated rotor's: hub_x, hub_y)."""
    names = articulated.SUPPORT_FRACTIONS["hub_xy"] if "hub_x_fraction" in row.index else FRACTIONS
    energy = ", ".join(f"{name} {row[f'{name}_fraction']:.2f}" for name in names)
    return f"{row['mode']} {row['sigma_per_s']:+.3f} 1/s at {row['rpm']:g} rpm (energy: {energy})"


def _unstable_text(frame):
    """Speed ranges with ``sigma > 0`` of each mode that has them, e.g. ``body_roll 274-700 rpm``."""
    parts = [f"{mode} {ranges_text(r)}" for mode in frame["mode"].unique() if (r := unstable_ranges(frame, mode))]
    return "; ".join(parts) or "none"


def sweep_stability(configuration: str, frame) -> Stability:
    """The summary line of one ``eigen_sweep``: least stable mode whatever its label, unstable ranges of any mode."""
    ranges = unstable_ranges(frame)
    where = f"{ranges_text(ranges)} ({_unstable_text(frame)})" if ranges else "none"
    return Stability(configuration, "unstable" if ranges else "stable", where, least_stable_text(least_stable(frame)))


def baseline_study(model, grids, folder):
    frame = eigen_sweep(model, grids.rpm)
    write_csv(frame, folder / "eigen_baseline.csv")
    figures.frequency_and_damping(frame, folder / "eigen_baseline.png")
    numbers = []
    for mode in ("body_roll", "body_pitch"):
        rows = frame[frame["mode"] == mode]
        worst = rows.loc[rows["sigma_per_s"].idxmax()]
        numbers.append((f"largest sigma of {mode} (1/s)", f"{worst['sigma_per_s']:.3f} at {worst['rpm']:g} rpm"))
        strong = unstable_ranges(frame, mode, threshold=0.1)
        if strong:
            numbers.append((f"{mode} sigma > 0.1 1/s", f"{strong[0][0]:g} to {strong[-1][1]:g} rpm"))
    numbers.append(("least stable mode, any label", least_stable_text(least_stable(frame))))
    numbers.append(("unstable speeds (sigma > 0) by mode", _unstable_text(frame)))
    return Section(
        "Frequency and damping versus rotor speed",
        "eigen_baseline.png",
        caption(model, f"Linear eigenanalysis, rpm {grids.rpm[0]:g} to {grids.rpm[-1]:g}; shaded: some mode has sigma > 0."),
        numbers,
        ["eigen_baseline.csv"],
        [sweep_stability("baseline", frame)],
    )


def _comparison(model, grids, folder, name, title, variants, what):
    frame = configuration_sweeps(model, grids.rpm, variants)
    write_csv(frame, folder / f"{name}.csv")
    figures.damping_comparison(frame, folder / f"{name}.png")
    numbers, stability = [], []
    for label, group in frame.groupby("configuration", sort=False):
        line = sweep_stability(label, group)
        roll = group[group["mode"] == "body_roll"]
        worst = roll.loc[roll["sigma_per_s"].idxmax()]
        numbers.append((label, line.worst, line.unstable, f"{worst['sigma_per_s']:.3f} 1/s at {worst['rpm']:g} rpm"))
        stability.append(line)
    varied = tuple(sorted({key for changes in variants.values() for key in changes}))
    return Section(title, f"{name}.png", caption(model, what + " Drawn: the body modes and every mode that goes unstable.", varied),
                   numbers, [f"{name}.csv"], stability,
                   ("configuration", "least stable mode, any label", "unstable speeds (sigma > 0)", "max roll sigma"))


def amplitude_study(model, grids, folder):
    amplitudes_mm = (0.5, 1.0, 1.5, 2.0)
    variants = {f"D = {d:g} mm": {"amplitude": d * 1e-3 / model.length} for d in amplitudes_mm}
    return _comparison(
        model, grids, folder, "eigen_amplitude", "Effect of the elastomer amplitude", variants,
        "Roll (solid colours) and pitch decay rates for elastomer amplitudes D = X L of "
        f"{', '.join(f'{d:g}' for d in amplitudes_mm)} mm; the amplitude field of the model below is replaced.",
    )


def station_study(model, grids, folder):
    variants = {f"xi1 = {x:g}": {"xi1": x} for x in (0.05, 0.1, 0.15) if x < model.xi2}
    variants.update({f"xi2 = {x:g}": {"xi2": x} for x in (0.2, 0.25, 0.3) if x > model.xi1})
    return _comparison(
        model, grids, folder, "eigen_stations", "Effect of the elastomer stations xi1 and xi2", variants,
        f"xi1 varied at xi2 = {model.xi2:g}, then xi2 varied at xi1 = {model.xi1:g}.",
    )


def support_damping_study(model, grids, folder):
    variants = {}
    for zr, zp in ((0.0, 0.0), (0.082, 0.0529)):
        for xi1, xi2 in ((model.xi1, model.xi2), (0.05, 0.3)):
            variants[f"zeta {zr:g}/{zp:g}, xi {xi1:g}-{xi2:g}"] = {"zeta_roll": zr, "zeta_pitch": zp, "xi1": xi1, "xi2": xi2}
    return _comparison(
        model, grids, folder, "eigen_support_damping", "Support damping and elastomer location", variants,
        "Landing-gear damping ratios roll/pitch 0/0 and 0.082/0.0529, at two elastomer locations.",
    )


#: The location study's support modes, as its caption names them.
SUPPORT_MODES = {"pitch_roll": "body-roll and of the body-pitch", "hub_xy": "hub-y and of the hub-x"}


def location_surface_study(model, grids, folder):
    frame = location_study(model, grids.location_xi1, grids.location_xi2, grids.location_rpm)
    write_csv(frame, folder / "locations.csv")
    figures.location_map(frame, folder / "locations.png")

    def where(row):
        return (f"xi1 = {row['xi1']:g}, xi2 = {row['xi2']:g}: {row['max_sigma_per_s']:.3f} 1/s "
                f"({row['mode_at_max']} at {row['rpm_at_max']:g} rpm)")

    best = frame.loc[frame["max_sigma_per_s"].idxmin()]
    worst = frame.loc[frame["max_sigma_per_s"].idxmax()]
    stable = int((frame["max_sigma_per_s"] <= 0).sum())
    speeds = f"{grids.location_rpm[0]:g} to {grids.location_rpm[-1]:g} rpm"
    grid = (f"{len(grids.location_xi1)} x {len(grids.location_xi2)} locations, xi1 {grids.location_xi1[0]:g}-{grids.location_xi1[-1]:g}, "
            f"xi2 {grids.location_xi2[0]:g}-{grids.location_xi2[-1]:g}")
    return Section(
        "Elastomer location: worst sigma over the speed range",
        "locations.png",
        caption(
            model,
            f"For each (xi1, xi2), the largest sigma over {speeds}: of the least stable mode whatever its label, "
            f"of the {SUPPORT_MODES[model.support]} mode; black line: sigma = 0.",
            ("xi1", "xi2"),
        ),
        [
            ("least unstable location", where(best)),
            ("most unstable location", where(worst)),
            (f"locations stable over {speeds}", f"{stable} of {len(frame)}"),
        ],
        ["locations.csv"],
        [Stability(grid, "stable" if stable == len(frame) else "unstable", f"somewhere in {speeds} at {len(frame) - stable} of {len(frame)} locations"
                   if stable < len(frame) else "none", "most unstable " + where(worst))],
    )


def convergence_study(model, grids, folder):
    rpm = grids.peak_rpm
    frame = convergence_in_modes(model, rpm, mode=None)
    write_csv(frame, folder / "convergence_modes.csv")
    figures.convergence(frame, folder / "convergence_modes.png")
    numbers = [(f"n = {int(r.modes)}", f"{r.max_sigma_per_s:.4f} 1/s at {r.rpm_at_max:g} rpm ({r.mode_at_max})") for r in frame.itertuples()]
    worst = frame.loc[frame["max_sigma_per_s"].idxmax()]
    n_range = f"n = {', '.join(str(n) for n in frame['modes'])}"
    return Section(
        "Convergence in the number of comparison functions",
        "convergence_modes.png",
        caption(model, f"Peak sigma of the least stable mode (any label) over {rpm[0]:g} to {rpm[-1]:g} rpm "
                 f"(step {rpm[1] - rpm[0]:g}) for n Rayleigh-Ritz functions (the cantilever basis, whatever "
                 "blade_basis).", ("modes", "blade_basis", "elements")),
        numbers,
        ["convergence_modes.csv"],
        [Stability(f"{n_range} Ritz functions, {rpm[0]:g}-{rpm[-1]:g} rpm",
                   "stable" if (frame["max_sigma_per_s"] <= 0).all() else "unstable",
                   "at every n" if (frame["max_sigma_per_s"] > 0).all() else f"at n = {', '.join(str(n) for n in frame.loc[frame['max_sigma_per_s'] > 0, 'modes'])}",
                   f"{worst['mode_at_max']} {worst['max_sigma_per_s']:+.4f} 1/s at {worst['rpm_at_max']:g} rpm (n = {int(worst['modes'])})")],
    )


def blade_bases_study(model, grids, folder):
    rpm = grids.peak_rpm
    frame = basis_convergence(model, rpm)
    write_csv(frame, folder / "blade_bases.csv")
    figures.basis_convergence(frame, folder / "blade_bases.png")
    names = {"cantilever": "cantilever functions", "fe": "finite elements"}
    numbers = [(f"{names[r.blade_basis]}, n = {r.size}", f"{r.omega1_per_rev:.7f}", f"{r.Psi1:.7f}",
                "reference" if r.reference else f"{r.Psi1_relative_error:+.1e}",
                f"{r.max_roll_sigma_per_s:.4f} 1/s at {r.rpm_at_max:g} rpm") for r in frame.itertuples()]
    return Section(
        "First lag mode of the blade in both bases: cantilever functions and finite elements",
        "blade_bases.png",
        caption(model, f"omega_1 and the elastomer deformation Psi_1 of the first rotating lag mode at the nominal "
                 f"{model.omega_nominal_rad_s:g} rad/s, elastomer at K'(X) of the amplitude below (the eigenanalysis' mode), "
                 f"and the peak body-roll sigma over {rpm[0]:g} to {rpm[-1]:g} rpm (step {rpm[1] - rpm[0]:g}), for n "
                 "cantilever functions (Rayleigh-Ritz, the published method) and n Hermite cubic finite elements with "
                 "nodes at xi1 and xi2; the reference is the most elements. The lag damping scales with Psi_1^2.",
                 ("modes", "blade_basis", "elements")),
        numbers,
        ["blade_bases.csv"],
        columns=("basis", "omega_1 (per rev)", "Psi_1", "Psi_1 / reference - 1", "peak roll sigma"),
    )


def _uses_time_domain_model(study):
    """Mark ``study`` as one whose default model is ``time_domain_model()`` (spec section 4's support damping)."""
    study.default_model = time_domain_model
    return study


#: The second rotor of the damper-failure section: published as stable, weakly unstable with four dampers here.
SECOND_ROTOR = {"xi1": 0.04, "zeta_roll": 0.20, "zeta_pitch": 0.0529}
#: Roll damping ratios at which that section quotes the worst sigma with one damper inoperative.
FAILED_DAMPER_ZETA = (0.3, 0.5, 0.9)
#: The articulated rotor of that section (a shipped model) and its speeds (rpm): start, stop, step of the full and the quick report.
HAMMOND = "hammond1974"
HAMMOND_RPM = (100.0, 400.0, 5.0, 10.0)


@_uses_time_domain_model
def damper_inoperative_study(model, grids, folder):
    rpm = grids.location_rpm
    identical = {name: None for name in BLADE_FACTORS}
    rotors = {"support-damped rotor": model.replace(**identical), "xi1 = 0.04, zeta 0.20/0.0529": model.replace(**SECOND_ROTOR, **identical)}
    failed = tuple(0.0 if k == 0 else 1.0 for k in range(model.blades))
    fig, axes, _ = figures.axes_or_new(None, 2, 3, figsize=(17, 7), sharex="col")
    numbers, stability, files = [], [], []
    for column, (name, rotor) in enumerate(rotors.items()):
        tag = "baseline" if column == 0 else "xi1_0p04"
        four = eigen_sweep(rotor, rpm)
        one_out = floquet_sweep(rotor.replace(blade_damping_scale=failed), rpm)
        for what, frame in (("eigen", four), ("floquet", one_out)):
            write_csv(frame, folder / f"damper_inoperative_{tag}_{what}.csv")
            files.append(f"damper_inoperative_{tag}_{what}.csv")
        floquet_figures.exponents(one_out, comparison=four, title=name, axes=axes[[column, column + 3]])
        for configuration, frame in ((f"{name}, four dampers (eigen)", four), (f"{name}, one damper inoperative (Floquet)", one_out)):
            line = sweep_stability(configuration, frame)
            numbers.append((configuration, line.unstable, line.worst))
            stability.append(line)
    rotor = rotors["xi1 = 0.04, zeta 0.20/0.0529"]
    for zeta in FAILED_DAMPER_ZETA:
        frame = floquet_sweep(rotor.replace(zeta_roll=zeta, blade_damping_scale=failed), rpm)
        line = sweep_stability(f"xi1 = 0.04, zeta_roll = {zeta:g}, one damper inoperative", frame)
        numbers.append((f"xi1 = 0.04, one damper inoperative, zeta_roll = {zeta:g} (zeta_pitch {rotor.zeta_pitch:g})", line.unstable, line.worst))
    hammond = load_model(HAMMOND)
    start, stop, full, quick = HAMMOND_RPM
    hammond_rpm = np.arange(start, stop + 1e-9, quick if grids.quick else full)
    hammond_failed = hammond.replace(blade_damping_scale=tuple(0.0 if k == 0 else 1.0 for k in range(hammond.blades)))
    four, one_out = eigen_sweep(hammond, hammond_rpm), floquet_sweep(hammond_failed, hammond_rpm)
    for what, frame in (("eigen", four), ("floquet", one_out)):
        write_csv(frame, folder / f"damper_inoperative_hammond_{what}.csv")
        files.append(f"damper_inoperative_hammond_{what}.csv")
    floquet_figures.exponents(one_out, comparison=four, title=f"{HAMMOND} (articulated rotor, translating hub)", axes=axes[[2, 5]])
    for configuration, frame in ((f"{HAMMOND}, every damper (eigen)", four), (f"{HAMMOND}, one damper inoperative (Floquet)", one_out)):
        line = sweep_stability(configuration, frame)
        numbers.append((configuration, line.unstable, line.worst))
        stability.append(line)
    edges = ", ".join(f"{a:.2f}-{b:.2f} rpm" for a, b in unstable_speeds(hammond_failed, hammond_rpm)) or "none"
    numbers.append((f"{HAMMOND}, one damper inoperative: edges of the unstable range (Brent's method on the largest sigma)", edges, ""))
    figures.save_figure(fig, folder / "damper_inoperative.png")
    return Section(
        "One damper inoperative",
        "damper_inoperative.png",
        caption(model, f"Blade 0's lag damper inoperative (blade_damping_scale = {','.join(f'{v:g}' for v in failed)}; which blade "
                 "does not matter): Floquet analysis of the linear periodic system (points) against the multiblade "
                 f"eigenanalysis with four dampers (dashed), rpm {rpm[0]:g} to {rpm[-1]:g}; left the rotor below, middle it with "
                 "xi1 = 0.04 and zeta_roll/zeta_pitch = 0.20/0.0529 (published as stable), right Hammond's articulated rotor on "
                 f"the translating hub (the shipped model {HAMMOND}, blade 0's lag damper inoperative, rpm {hammond_rpm[0]:g} to "
                 f"{hammond_rpm[-1]:g} every {hammond_rpm[1] - hammond_rpm[0]:g}; its edges of instability located between "
                 "them). Rows: the two bearingless rotors, the second with one damper inoperative at more roll damping, "
                 f"then {HAMMOND}.", BLADE_FACTORS),
        numbers,
        files,
        stability,
        ("configuration", "unstable speeds (sigma > 0)", "least stable mode, any label"),
    )


def _other_extrapolation(model):
    """The extrapolation of the law beyond ``calibrated_deflection_m`` that ``model`` does not use."""
    return "tangent" if model.extrapolation == "polynomial" else "polynomial"


#: Elastomer amplitudes (mm) of the describing-function thresholds the time-domain sections quote.
DESCRIBING_AMPLITUDES_MM = np.round(np.arange(0.02, 8.0 + 1e-9, 0.02), 10)


def describing_thresholds(model, rpm):
    """``{rpm: (D_t in mm, as the time domain's initial disturbance)}`` of the describing function's thresholds (NaN where none).

    The disturbance is the initial roll in degrees, or on the translating hub
    the initial hub displacement in x in mm (``describing_stability.threshold_initial_disturbance``).
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GroundresWarning)  # the ranges the curves pass are the sections' subject
        crossings = describing_stability(model, rpm, DESCRIBING_AMPLITUDES_MM).crossings
    threshold = crossings[crossings["kind"] == "threshold"]
    out = {float(r): (np.nan, np.nan) for r in np.atleast_1d(rpm)}
    if len(threshold):
        roll0 = threshold_initial_disturbance(model, threshold["rpm"].to_numpy(), threshold["deflection_mm"].to_numpy() * 1e-3)
        out.update({float(r): (float(d), float(a)) for r, d, a in zip(threshold["rpm"], threshold["deflection_mm"], roll0)})
    return out


def _divergence_origin(runs, model):
    """Where a divergence of the nonlinear law comes from: the polynomial's negative stiffness, or not."""
    polynomial, tangent = (runs[f"nonlinear, {e}"] for e in ("polynomial", "tangent"))
    p, t = polynomial.verdict, tangent.verdict
    if p.verdict == "unstable" and p.negative_stiffness_reached and t.verdict != "unstable":
        return (f"the polynomial's negative stiffness beyond {polynomial.negative_stiffness_onset_m * 1e3:.3f} mm: the same run "
                f"with the tangent beyond {model.calibrated_deflection_m * 1e3:g} mm is {t.verdict} (largest deflection "
                f"{t.max_elastomer_deflection_mm:.3g} mm)")
    if p.verdict == "unstable" and t.verdict == "unstable":
        return "ground resonance: the run diverges with either extrapolation"
    if p.verdict != "unstable" and t.verdict != "unstable":
        return "no divergence with either extrapolation"
    return f"the tangent law's growth beyond {model.calibrated_deflection_m * 1e3:g} mm: the polynomial's run is {p.verdict}"


def _time_response_study(roll0_deg):
    @_uses_time_domain_model
    def study(model, grids, folder):
        rpm = 450.0
        other = _other_extrapolation(model)
        runs = {f"nonlinear, {e}": simulate(model.replace(extrapolation=e), rpm, roll0_deg) for e in (model.extrapolation, other)}
        runs["linear"] = simulate(model, rpm, roll0_deg, elastomer="linear")
        name = f"time_450rpm_{roll0_deg:g}deg".replace(".", "p")
        files = {"nonlinear": f"{name}_nonlinear.csv", f"nonlinear_{other}": f"{name}_nonlinear_{other}.csv", "linear": f"{name}_linear.csv"}
        for run, file in zip(runs.values(), files.values()):
            write_csv(run.to_frame().reset_index(), folder / file)
        labels = {law: f"nonlinear law, {law.split(', ')[1]} beyond {model.calibrated_deflection_m * 1e3:g} mm" if ", " in law
                  else "linear K_eq, C_eq" for law in runs}
        timedomain_figures.law_comparison({labels[law]: run for law, run in runs.items()}, folder / f"{name}.png")
        numbers, stability = [], []
        for law, run in runs.items():
            v = run.verdict
            flags = [w for w, on in ((f"left the {model.calibrated_deflection_m * 1e3:g} mm calibrated range", v.left_calibrated_range),
                                     ("reached negative stiffness", v.negative_stiffness_reached)) if on]
            growth = f"growth rate {v.growth_rate_per_s:.3g} 1/s" if np.isfinite(v.growth_rate_per_s) else v.reason
            numbers.append((labels[law], f"{v.verdict}, {growth}, largest deflection "
                            f"{v.max_elastomer_deflection_mm:.3g} mm" + (f" ({', '.join(flags)})" if flags else "")))
            stability.append(Stability(f"time response, {rpm:g} rpm, roll {roll0_deg:g} deg, {labels[law]}", v.verdict,
                                       f"{rpm:g} rpm" if v.verdict == "unstable" else "none", f"{v.verdict}, {growth}"))
        numbers.append(("where a divergence of the nonlinear law comes from", _divergence_origin(runs, model)))
        D_t, roll_t = describing_thresholds(model.replace(extrapolation="tangent"), [rpm])[rpm]
        numbers.append((f"describing function at {rpm:g} rpm (tangent law)",
                        f"threshold {D_t:.3g} mm, as an initial roll {roll_t:.3g} deg" if np.isfinite(D_t) else
                        f"no threshold up to {DESCRIBING_AMPLITUDES_MM[-1]:g} mm: stable at every amplitude"))
        return Section(
            f"Time response at 450 rpm after a {roll0_deg:g} degree roll disturbance",
            f"{name}.png",
            caption(model, f"Nonlinear equations of the {model.blades} blades and the fuselage (IDAS), 100 revolutions, "
                     f"initial roll {roll0_deg:g} deg, everything else at rest; the nonlinear elastomer law with the "
                     f"polynomial fit everywhere (published) and with its tangent beyond the calibrated "
                     f"{model.calibrated_deflection_m * 1e3:g} mm, against the linear equivalent at X = {model.amplitude:g}. "
                     "Dashed: the calibrated range and the onset of negative stiffness of the first law drawn."),
            numbers,
            list(files.values()),
            stability,
        )

    study.__name__ = f"time_response_{roll0_deg:g}deg_study"
    return study


def _map_boundary(frame):
    """``{rpm: lowest initial roll (or hub displacement) whose run is not stable}`` of a map (NaN where every run is stable)."""
    not_stable = frame[frame["verdict"] != "stable"]
    lowest = not_stable.groupby("rpm")["hub_x0_mm" if "hub_x0_mm" in frame else "roll0_deg"].min()
    return {float(r): float(lowest.get(r, np.nan)) for r in np.unique(frame["rpm"])}


def threshold_over_boundary(thresholds, frame) -> str:
    """The describing function's thresholds as initial disturbances (``describing_thresholds``) over a map's lowest
    not-stable disturbance at each speed: their median and range over the speeds that have both."""
    ratio = np.array([thresholds[r][1] / b for r, b in _map_boundary(frame).items() if np.isfinite(b) and np.isfinite(thresholds[r][1])])
    return (f"median {np.median(ratio):.2f}, {ratio.min():.2f} to {ratio.max():.2f} over {ratio.size} speeds"
            if ratio.size else "no speed with both")


@_uses_time_domain_model
def stability_map_study(model, grids, folder):
    other = _other_extrapolation(model)
    laws = {model.extrapolation: model, other: model.replace(extrapolation=other)}
    # the model's own law on the requested grid (adaptive in the full report); the other law on every other
    # speed and roll, every cell run: a second map of the full grid would add minutes to the report
    grid = {model.extrapolation: (grids.map_rpm, grids.map_roll0_deg), other: (grids.map_rpm[::2], grids.map_roll0_deg[1::2])}
    sweep = eigen_sweep(model, grids.map_rpm)
    ranges = {mode: r for mode in sweep["mode"].unique() if (r := unstable_ranges(sweep, mode))}
    fig, axes, _ = figures.axes_or_new(None, 1, 2, figsize=(15, 6.5), sharey=True)
    numbers, lines = [], []
    for (law, law_model), ax in zip(laws.items(), axes):
        rpm, roll0 = grid[law]
        own = law == model.extrapolation
        adaptive = own and grids.map_coarse is not None
        frame = stability_map(law_model, rpm, roll0, jobs=os.cpu_count() or 1, progress=False,
                              adaptive=adaptive, coarse=grids.map_coarse if adaptive else None)
        write_csv(frame, folder / ("stability_map.csv" if own else f"stability_map_{law}.csv"))
        if own:
            run, cells = int(frame["computed"].sum()), len(frame)
            if adaptive:
                numbers.append((f"{law}: cells run (adaptive map)", f"{run} of {cells}, the others inferred"))
        thresholds = describing_thresholds(law_model, rpm)
        predicted = pd.DataFrame({"rpm": list(thresholds), "roll0_deg": [a for _, a in thresholds.values()]})
        timedomain_figures.stability_map(frame, unstable_ranges=ranges, ax=ax, predicted=predicted,
                                         title=f"{law} beyond {model.calibrated_deflection_m * 1e3:g} mm: {len(rpm)} speeds x "
                                         f"{len(roll0)} disturbances")
        counts = frame["verdict"].value_counts()
        numbers.append((f"{law}: runs stable / limit_cycle / neutral / unstable / solver_failed",
                        " / ".join(str(counts.get(v, 0)) for v in ("stable", "limit_cycle", "neutral", "unstable", "solver_failed"))
                        + f" of {len(frame)}"))
        unstable = frame[frame["verdict"] == "unstable"]
        smallest = unstable.loc[unstable["roll0_deg"].idxmin()] if len(unstable) else None
        numbers.append((f"{law}: smallest disturbance that diverges",
                        f"{smallest['roll0_deg']:g} deg at {smallest['rpm']:g} rpm" if smallest is not None else "none"))
        numbers.append((f"{law}: describing-function threshold as initial roll over the map's lowest not-stable roll",
                        threshold_over_boundary(thresholds, frame)))
        diverging = frame.groupby("rpm")["verdict"].apply(lambda v: bool((v == "unstable").any()))
        lines.append(Stability(
            f"time domain, {law} beyond {model.calibrated_deflection_m * 1e3:g} mm, {len(rpm)} speeds x {len(roll0)} roll disturbances",
            "stable" if len(unstable) == 0 else "unstable",
            ranges_text(speed_ranges(diverging.index.to_numpy(), diverging.to_numpy())) + f" ({len(unstable)} of {len(frame)} runs unstable)",
            f"smallest disturbance that diverges: {smallest['roll0_deg']:g} deg at {smallest['rpm']:g} rpm" if smallest is not None else "no run diverges",
        ))
    figures.save_figure(fig, folder / "stability_map.png")
    numbers.append(("eigenanalysis unstable speeds (same damping)",
                    "; ".join(f"{m}: " + ", ".join(f"{a:g}-{b:g} rpm" for a, b in r) for m, r in ranges.items()) or "none"))
    numbers.append(("eigenanalysis, least stable mode", least_stable_text(least_stable(sweep))))
    return Section(
        "Stability map over rotor speed and initial roll disturbance",
        "stability_map.png",
        caption(model, f"Verdict of the nonlinear time response; left the {model.extrapolation} law beyond the calibrated "
                 f"{model.calibrated_deflection_m * 1e3:g} mm, {len(grids.map_rpm)} speeds x {len(grids.map_roll0_deg)} "
                 f"disturbances; right the {other} law on every other speed and disturbance (a coarser grid: a second full "
                 "map would add minutes to the report). Dashed vertical lines: the speed range where the linear eigenanalysis "
                 "(elastomer at the reference amplitude) is unstable; purple dashed: the describing function's threshold as "
                 "an initial roll (the initial roll whose critical-mode content starts at the threshold amplitude, "
                 "docs/nonlinear_stability.md)." + _adaptive_note(grids, run, cells)),
        numbers,
        ["stability_map.csv", f"stability_map_{other}.csv"],
        [*lines, sweep_stability("linear eigenanalysis of the same model", sweep)],
    )


def _adaptive_note(grids, run, cells):
    """The caption's account of an adaptive map: what was run, its measured agreement, how to get the full map."""
    if grids.map_coarse is None:
        return ""
    return (f" Adaptive map (docs/timedomain.md): {run} of {cells} cells run (dotted), from every {grids.map_coarse}th "
            "cell refined where neighbours differ; the others take their agreeing neighbours' verdict. On the default "
            f"model's map its verdicts agree with the full map's in {ADAPTIVE_AGREEMENT} of the cells (measured by "
            "benchmarks/bench_maps.py); an island of one verdict smaller than its first spacing can be missed: "
            "groundres report --full-map runs every cell.")


def station_plane_study(model, grids, folder):
    return design_report.station_plane_section(model, grids.quick, folder)


station_plane_study.default_model = time_domain_model


def damping_plane_study(model, grids, folder):
    return design_report.damping_plane_section(model, grids.quick, folder)


#: The studies of the report, in page order.
STUDIES = (
    elastomer_study,
    hysteresis_study,
    frequency_amplitude_study,
    spring_order_study,
    baseline_study,
    amplitude_study,
    station_study,
    location_surface_study,
    support_damping_study,
    convergence_study,
    blade_bases_study,
    damper_inoperative_study,
    _time_response_study(0.8),
    _time_response_study(4.0),
    _time_response_study(10.0),
    stability_map_study,
    station_plane_study,
    damping_plane_study,
)


def _embedded(path):
    data = base64.b64encode(Path(path).read_bytes()).decode()
    return f'<img src="data:image/png;base64,{data}" alt="{html.escape(Path(path).name)}">'


def _table(rows, columns=()):
    head = "<tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in columns) + "</tr>" if columns else ""
    body = "".join("<tr>" + "".join(f"<td>{cell}</td>" for cell in row) + "</tr>" for row in rows)
    return f"<table>{head}{body}</table>"


def _summary(sections):
    """The table at the top of the page: every configuration with a stability result, linked to its section."""
    rows = []
    for section in sections:
        link = f"<a href='#{section.anchor}'>{html.escape(section.title)}</a>"
        for line in section.stability:
            verdict = html.escape(line.verdict)
            rows.append((html.escape(line.configuration), verdict if line.verdict == "stable" else f"<b>{verdict}</b>",
                         html.escape(line.unstable), html.escape(line.worst), link))
    return _table(rows, ("configuration", "verdict", "unstable speeds", "least stable mode or run", "section"))


def _models_text(model):
    if model is not None:
        return f"Model of every section: {html.escape(model.describe())}."
    damping = ", ".join(f"{k}={v:g}" for k, v in time_domain_model().to_dict().items() if v != Model().to_dict()[k])
    return ("Linear studies: the spec's baseline, Model(); time-domain studies: time_domain_model(), the baseline with the "
            f"landing-gear damping of spec section 4 ({html.escape(damping)}). Each caption lists its model.")


def _subject(model):
    """What the page studies: the bearingless rotor (the seed's configuration), or the model's rotor on its support."""
    if model is None or (model.rotor, model.support) == (Model.rotor, Model.support):
        return "the bearingless rotor"
    return f"the {model.rotor} rotor on the {'translating hub' if model.support == 'hub_xy' else 'pitching and rolling fuselage'}"


def render(sections: Sequence[Section], model: Model | None, quick: bool, folder) -> str:
    """The HTML page of ``sections``: the summary of every configuration's stability, then each section."""
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>groundres report</title>",
        "<style>body{font-family:sans-serif;max-width:1000px;margin:auto;padding:1em}img{max-width:100%}"
        "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 8px;text-align:left}.caption{color:#333}</style>",
        f"</head><body><h1>groundres: ground resonance of {html.escape(_subject(model))}</h1>",
        f"<p>{'Quick (coarse grids)' if quick else 'Full'} report. {_models_text(model)}</p>",
        "<h2 id='summary'>Summary: stability of every configuration studied</h2>",
        "<p>Unstable: some mode has sigma > 0 (linear), or the response grows (time domain); "
        "the speed ranges are the first and last grid speed of each unstable run.</p>",
        _summary(sections),
    ]
    for section in sections:
        parts.append(f"<h2 id='{section.anchor}'>{html.escape(section.title)}</h2>")
        parts.append(_embedded(folder / section.figure))
        parts.append(f"<p class='caption'>{html.escape(section.caption)}</p>")
        if section.numbers:
            parts.append(_table([[html.escape(str(cell)) for cell in row] for row in section.numbers], section.columns))
        links = ", ".join(f"<a href='{html.escape(c)}'>{html.escape(c)}</a>" for c in section.csv)
        parts.append(f"<p>Data: {links}</p>")
    parts.append("</body></html>")
    return "\n".join(parts)


def _anchor(name):
    return re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-")


def run_report(model=None, out_dir="report", quick: bool = False, studies: Sequence[Callable] | None = None,
               progress: bool | TextIO = True, full_map: bool = False, grids=None) -> Path:
    """Run ``studies`` into ``out_dir`` and write its ``index.html``.

    Parameters
    ----------
    model : Model, BearinglessHubModel or ArticulatedModel, optional
        The model of every study, used as given. Default: each study's own
        default, ``Model()`` (the spec's baseline, no support damping) for
        the linear studies and ``parameters.time_domain_model()`` (with the
        landing-gear damping of spec section 4) for the time-domain ones. A
        model of another configuration than the seed's gets the studies of
        :mod:`.configuration_report` (``studies`` and ``grids`` default to its).
    out_dir : str or os.PathLike
        Folder to write (created if missing): ``index.html``, figures, CSVs.
    quick : bool
        Coarser grids, same studies (``Grids.make``).
    studies : sequence of callables, optional
        ``study(model, grids, folder) -> Section``, in page order (default
        ``STUDIES``, or ``configuration_report.configuration_studies(model)``).
    progress : bool or text stream
        Where to write a line as each study starts and ends: ``True`` for
        standard error, a stream (``io.StringIO``, a file), or ``False``.
    full_map : bool
        Run every cell of the full report's stability map instead of the
        adaptive map (``Grids.make``); the quick report's map is always full.
    grids : optional
        The grids the studies read (default ``Grids.make(quick, full_map)``,
        or ``configuration_report.ConfigurationGrids.make(model, quick, full_map)``).

    Returns
    -------
    pathlib.Path
        The path of ``index.html``.
    """
    stream = sys.stderr if progress is True else progress or None
    if model is not None and (model.rotor, model.support) != (Model.rotor, Model.support):
        from . import configuration_report  # it builds on this module

        generated.for_model(model).check_blades(model)  # its code derived, before anything is written
        studies = configuration_report.configuration_studies(model) if studies is None else studies
        grids = configuration_report.ConfigurationGrids.make(model, quick, full_map) if grids is None else grids
    folder = Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    studies = STUDIES if studies is None else studies
    grids = Grids.make(quick, full_map) if grids is None else grids
    sections = []
    for i, study in enumerate(studies, 1):
        name = study.__name__.removesuffix("_study").replace("_", " ")
        if stream:
            print(f"[{i}/{len(studies)}] {name} ...", file=stream, flush=True)
        start = time.perf_counter()
        section = study(model if model is not None else getattr(study, "default_model", Model)(), grids, folder)
        section.anchor = _anchor(study.__name__.removesuffix("_study"))
        sections.append(section)
        if stream:
            print(f"[{i}/{len(studies)}] {name} done in {time.perf_counter() - start:.1f} s", file=stream, flush=True)
    index = folder / "index.html"
    with atomic_path(index) as tmp:
        Path(tmp).write_text(render(sections, model, quick, folder))
    return index
