"""``groundres report --config FILE`` of a configuration other than the seed's: the studies that apply to any rotor and support.

The seed's report (:mod:`.report`) studies the bearingless rotor on the
pitch/roll support in depth. A model of another configuration
(``contract.CONFIGURATIONS``: the articulated rotor on either support,
Hammond's shipped as ``hammond1974``; the bearingless rotor on the translating
hub) gets, from the same analysis functions and on the same page layout:

1. the linear eigenanalysis over the speed range, the blades identical
   (:func:`eigen_study`);
2. one damper inoperative: the Floquet exponents with blade 0's lag damper at
   zero against the eigenanalysis with every damper, the edges of the unstable
   ranges located by Brent's method (:func:`damper_inoperative_study`);
3. the nonlinear time response of the model as given (its per-blade factors
   too) at the least stable speed of its linear analysis (:func:`linear_sweep`),
   from the hub displaced in x, its fitted growth rate beside the linear
   analysis's largest ``sigma`` there (:func:`time_response_study`);
4. the stability map of the model as given over rotor speed x initial hub
   displacement, with its linear analysis's unstable speeds and, for the
   bearingless rotor, the describing function's threshold as an initial hub
   displacement (:func:`stability_map_study`);
5. the stability plane of the rotor's lag damper (the bearingless rotor: its
   elastomer station ``xi1``) and the support's damping (the other axis's tied
   in the model's ratio), and the least damper that keeps every mode damped
   (:func:`design_plane_study`);
6. the bearingless rotor's: the elastomer location study over ``xi1 x xi2``
   (:func:`location_study`: the seed report's, with the support's modes).

The speeds and disturbances are :class:`ConfigurationGrids`: by rotor
(``DEFAULT_SPEEDS``, ``DEFAULT_HUB_X0_MM``), or given (``--rpm``,
``--hub-x0-mm``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import pandas as pd

from . import design_figures, figures, floquet_figures, timedomain_figures
from .eigen import eigen_sweep
from .floquet import floquet_sweep, unstable_speeds
from .optimize import optimize_design
from .output import write_csv
from .plane import best_point, stability_plane
from .report import (Section, Stability, caption, describing_thresholds, least_stable_text, location_stations, location_surface_study,
                     ranges_text, sweep_stability, threshold_over_boundary)
from .studies import least_stable, speed_ranges, unstable_ranges
from .timedomain import simulate, stability_map
from .timedomain.constants import DEFAULT_COARSE

#: Speed range (rpm) of each rotor's report: the seed's time-domain range for the bearingless rotor, Hammond's for the articulated.
DEFAULT_SPEEDS = {"bearingless": (250.0, 700.0), "articulated": (100.0, 400.0)}
#: Initial hub displacements (mm) of each rotor's map: about 0.4 to 9 deg of the seed's roll for the bearingless
#: rotor on the hub equivalent to its fuselage; up to a tenth of a metre for Hammond's.
DEFAULT_HUB_X0_MM = {"bearingless": (10.0, 200.0), "articulated": (5.0, 100.0)}
#: Points of each grid, (quick, full): the eigen and Floquet speeds, the map's speeds, its disturbances; the plane's side.
POINTS = {"rpm": (31, 121), "map_rpm": (16, 46), "map_hub_x0_mm": (10, 40), "plane": (11, 31)}


@dataclass(frozen=True)
class ConfigurationGrids:
    """The grids of a configuration's report.

    Attributes
    ----------
    rpm : numpy.ndarray
        Speeds of the eigenanalysis, the Floquet analysis and the plane (rpm).
    map_rpm, map_hub_x0_mm : numpy.ndarray
        The stability map's speeds (rpm) and initial hub displacements in x (mm).
    location_xi1, location_xi2 : numpy.ndarray
        The bearingless rotor's location study's stations (``report.location_stations``),
        over the speeds ``rpm``.
    quick : bool
        Coarser grids.
    map_coarse : int or None
        First spacing of the adaptive map (``None``: every cell run).
    """

    rpm: np.ndarray
    map_rpm: np.ndarray
    map_hub_x0_mm: np.ndarray
    location_xi1: np.ndarray
    location_xi2: np.ndarray
    quick: bool = False
    map_coarse: int | None = None

    @property
    def location_rpm(self) -> np.ndarray:
        """The location study's speeds: the eigenanalysis's."""
        return self.rpm

    @classmethod
    def make(cls, model, quick: bool = False, full_map: bool = False, rpm=None, hub_x0_mm=None) -> ConfigurationGrids:
        """The default grids of ``model``'s rotor (``DEFAULT_SPEEDS``, ``DEFAULT_HUB_X0_MM``, ``POINTS``), or those given.

        ``rpm`` (given) is every speed grid; ``hub_x0_mm`` the map's
        disturbances. The full report's map is adaptive (``DEFAULT_COARSE``)
        unless ``full_map``; the quick report's runs every cell.
        """
        which = int(not quick)
        if rpm is None:
            start, stop = DEFAULT_SPEEDS[model.rotor]
            speeds, map_speeds = (np.linspace(start, stop, POINTS[k][which]) for k in ("rpm", "map_rpm"))
        else:
            speeds = map_speeds = np.unique(np.asarray(rpm, dtype=float))
        if hub_x0_mm is None:
            hub_x0_mm = np.linspace(*DEFAULT_HUB_X0_MM[model.rotor], POINTS["map_hub_x0_mm"][which])
        return cls(np.round(speeds, 10), np.round(map_speeds, 10), np.round(np.unique(np.asarray(hub_x0_mm, dtype=float)), 10),
                   *location_stations(quick), quick, None if quick or full_map else DEFAULT_COARSE)


def _configuration(model):
    return f"rotor = {model.rotor}, support = {model.support}"


def _has_identical_blades(model):
    return len(set(model.blade_damping_scale)) == len(set(model.blade_stiffness_scale)) == 1


def _identical(model):
    """``model`` if its blades are identical, else with every blade's factors 1 (``blade_damping_scale``, ``blade_stiffness_scale``)."""
    return model if _has_identical_blades(model) else model.replace(blade_damping_scale=None, blade_stiffness_scale=None)


def linear_sweep(model, rpm):
    """The linear analysis of ``model`` as given: ``eigen_sweep`` with identical blades, ``floquet_sweep`` with dissimilar ones."""
    return eigen_sweep(model, rpm) if _has_identical_blades(model) else floquet_sweep(model, rpm)


def eigen_study(model, grids, folder):
    model = _identical(model)
    frame = eigen_sweep(model, grids.rpm)
    write_csv(frame, folder / "eigen.csv")
    figures.frequency_and_damping(frame, folder / "eigen.png", title=_configuration(model))
    line = sweep_stability(f"{_configuration(model)}, every damper (eigen)", frame)
    return Section(
        "Frequency and damping versus rotor speed",
        "eigen.png",
        caption(model, f"Linear eigenanalysis of {_configuration(model)}, rpm {grids.rpm[0]:g} to {grids.rpm[-1]:g}; shaded: some "
                 "mode has sigma > 0."),
        [("least stable mode, any label", line.worst), ("unstable speeds (sigma > 0)", line.unstable)],
        ["eigen.csv"],
        [line],
    )


def damper_inoperative_study(model, grids, folder):
    model = _identical(model)
    failed = model.replace(blade_damping_scale=(0.0, *model.blade_damping_scale[1:]))
    every, one_out = eigen_sweep(model, grids.rpm), floquet_sweep(failed, grids.rpm)
    write_csv(one_out, folder / "damper_inoperative_floquet.csv")
    floquet_figures.exponents(one_out, folder / "damper_inoperative.png", comparison=every,
                              title=f"{_configuration(model)}: blade 0's lag damper inoperative")
    lines = [sweep_stability(f"{_configuration(model)}, every damper (eigen)", every),
             sweep_stability(f"{_configuration(model)}, one damper inoperative (Floquet)", one_out)]
    edges = ", ".join(f"{a:.2f}-{b:.2f} rpm" for a, b in unstable_speeds(failed, grids.rpm)) or "none"
    return Section(
        "One damper inoperative",
        "damper_inoperative.png",
        caption(failed, "Floquet analysis of the periodic system with blade 0's lag damper inoperative (points; which blade does "
                 "not matter) against the eigenanalysis with every damper (dashed)."),
        [*((line.configuration, line.unstable, line.worst) for line in lines),
         ("one damper inoperative: edges of the unstable ranges (Brent's method on the largest sigma)", edges, "")],
        ["damper_inoperative_floquet.csv"],
        [lines[1]],
        ("configuration", "unstable speeds (sigma > 0)", "least stable mode, any label"),
    )


def time_response_study(model, grids, folder):
    sweep = linear_sweep(model, grids.rpm)
    worst = least_stable(sweep)
    rpm, hub_x0 = float(worst["rpm"]), float(np.median(grids.map_hub_x0_mm))
    if model.rotor == "articulated":
        runs = {"linear lag dampers": simulate(model, rpm, hub_x0_mm=hub_x0)}
        timedomain_figures.hub_histories(runs["linear lag dampers"], folder / "time_response.png", title=_configuration(model))
    else:
        runs = {law: simulate(model, rpm, hub_x0_mm=hub_x0, elastomer=law) for law in ("nonlinear", "linear")}
        timedomain_figures.elastomer_comparison(runs["nonlinear"], runs["linear"], folder / "time_response.png",
                                                title=_configuration(model))
    files, numbers, lines = [], [], []
    for law, run in runs.items():
        file = f"time_response_{law.split()[0]}.csv"
        write_csv(run.to_frame().reset_index(), folder / file)
        files.append(file)
        v = run.verdict
        growth = f"growth rate {v.growth_rate_per_s:+.4g} 1/s" if np.isfinite(v.growth_rate_per_s) else v.reason
        numbers.append((law, f"{v.verdict}, {growth}"))
        lines.append(Stability(f"{_configuration(model)}, time response at {rpm:g} rpm from the hub displaced {hub_x0:g} mm, {law}",
                               v.verdict, f"{rpm:g} rpm" if v.verdict == "unstable" else "none", f"{v.verdict}, {growth}"))
    numbers.append(("linear analysis at that speed, least stable mode", least_stable_text(worst)))
    return Section(
        f"Time response at {rpm:g} rpm after a {hub_x0:g} mm hub displacement",
        "time_response.png",
        caption(model, f"Nonlinear rotating-frame equations (IDAS), 100 revolutions from the hub displaced {hub_x0:g} mm in x "
                 f"(everything else at rest), at the least stable speed of the linear analysis on its grid ({rpm:g} rpm; "
                 "Floquet with dissimilar blades); "
                 "judged on the hub's h = max(|x|, |y|)"
                 + ("; the nonlinear elastomer law against its linear equivalent." if model.rotor == "bearingless" else ".")),
        numbers,
        files,
        lines,
    )


def stability_map_study(model, grids, folder):
    frame = stability_map(model, grids.map_rpm, hub_x0_mm=grids.map_hub_x0_mm, jobs=os.cpu_count() or 1, progress=False,
                          adaptive=grids.map_coarse is not None, coarse=grids.map_coarse)
    write_csv(frame, folder / "stability_map.csv")
    sweep = linear_sweep(model, grids.map_rpm)
    ranges = {mode: r for mode in sweep["mode"].unique() if (r := unstable_ranges(sweep, mode))}
    predicted, compared = None, []
    if model.rotor == "bearingless":  # the elastomer's describing function predicts a threshold in amplitude
        thresholds = describing_thresholds(_identical(model), grids.map_rpm)
        predicted = pd.DataFrame({"rpm": list(thresholds), "hub_x0_mm": [x for _, x in thresholds.values()]})
        compared = [("describing-function threshold as initial hub displacement over the map's lowest not-stable one",
                     threshold_over_boundary(thresholds, frame))]
    timedomain_figures.stability_map(frame, folder / "stability_map.png", unstable_ranges=ranges, predicted=predicted,
                                     title=f"{_configuration(model)}: {len(grids.map_rpm)} speeds x {len(grids.map_hub_x0_mm)} "
                                     "initial hub displacements")
    counts = frame["verdict"].value_counts()
    run = int(frame["computed"].sum())
    unstable = frame[frame["verdict"] == "unstable"]
    diverging = frame.groupby("rpm")["verdict"].apply(lambda v: bool((v == "unstable").any()))
    numbers = [("runs stable / neutral / limit_cycle / unstable / solver_failed",
                " / ".join(str(counts.get(v, 0)) for v in ("stable", "neutral", "limit_cycle", "unstable", "solver_failed"))
                + f" of {len(frame)} ({run} run, {len(frame) - run} inferred)"),
               ("speeds where some run is unstable", ranges_text(speed_ranges(diverging.index.to_numpy(), diverging.to_numpy()))),
               ("linear analysis unstable speeds", ranges_text(unstable_ranges(sweep))), *compared]
    return Section(
        "Stability map over rotor speed and initial hub displacement",
        "stability_map.png",
        caption(model, "Verdict of the nonlinear time response from the hub displaced in x (100 revolutions, stopped when decayed"
                 + ("; adaptive: the cells whose neighbours agree are inferred, dotted the ones run" if grids.map_coarse else "")
                 + "). Dashed vertical lines: the speed ranges where the linear analysis (eigen, or Floquet with dissimilar blades) "
                 "is unstable." + (" Dashed purple: the describing function's threshold as an initial hub displacement "
                                   "(docs/nonlinear_stability.md)." if predicted is not None else "")),
        numbers,
        ["stability_map.csv"],
        [Stability(f"{_configuration(model)}, time domain, {len(grids.map_rpm)} speeds x {len(grids.map_hub_x0_mm)} hub "
                   "displacements", "unstable" if len(unstable) else "stable", numbers[1][1]
                   + f" ({len(unstable)} of {len(frame)} runs unstable)", numbers[0][1])],
    )


#: The support's dampers of :func:`design_plane_study`: the plane's second axis, then the one tied to it in the model's ratio.
SUPPORT_DAMPERS = {"hub_xy": ("hub_damping_y_n_s_per_m", "hub_damping_x_n_s_per_m"),
                   "pitch_roll": ("roll_damping_n_m_s_per_rad", "pitch_damping_n_m_s_per_rad")}
#: The rotor's field of the plane's first axis: the articulated rotor's lag damper, the bearingless rotor's elastomer station.
ROTOR_FIELD = {"articulated": "lag_damper_n_m_s_per_rad", "bearingless": "xi1"}
#: A damper of the plane spans 0 to this multiple of the model's value (the lag damper twice, the support's ten times,
#: wide enough for the bearingless rotor's ground resonance), or to ``UNDAMPED_SPAN`` if the model has none.
PLANE_SPAN = {"lag_damper_n_m_s_per_rad": 2.0, "hub_damping_y_n_s_per_m": 10.0, "roll_damping_n_m_s_per_rad": 10.0}
UNDAMPED_SPAN = {"lag_damper_n_m_s_per_rad": 8000.0, "hub_damping_y_n_s_per_m": 1e5, "roll_damping_n_m_s_per_rad": 1e6}


def _span(model, name):
    """``(low, high)`` of a plane's axis: the bearingless rotor's station between 0.02 and ``xi2 - 0.02``, a damper from 0 (``PLANE_SPAN``)."""
    if name == "xi1":
        return 0.02, model.xi2 - 0.02
    return 0.0, PLANE_SPAN[name] * getattr(model, name) or UNDAMPED_SPAN[name]


def design_plane_study(model, grids, folder):
    """The plane of the rotor's field (``ROTOR_FIELD``) and the support's damping (``SUPPORT_DAMPERS``), and the least damper.

    The least damper with every mode damped (IPOPT, ``margin = 0``): the
    articulated rotor's lag damper at the model's support damping; for the
    bearingless rotor, the support's damping at the model's station.
    """
    model = _identical(model)
    x_name, (y_name, tied) = ROTOR_FIELD[model.rotor], SUPPORT_DAMPERS[model.support]
    ratio = getattr(model, tied) / getattr(model, y_name) if getattr(model, y_name) else 1.0
    tie = f"{tied}={ratio:.10g}*{y_name}"
    side = POINTS["plane"][int(not grids.quick)]
    x, y = (np.linspace(*_span(model, name), side) for name in (x_name, y_name))
    frame = stability_plane(model, grids.rpm, x_name, x, y_name, y, ties=[tie])
    write_csv(frame, folder / "design_plane.csv")
    least_name = "lag_damper_n_m_s_per_rad" if model.rotor == "articulated" else y_name
    least = optimize_design(model, grids.rpm, {least_name: _span(model, least_name)}, minimize=least_name, margin=0.0,
                            ties=[] if least_name == x_name else [tie])
    value = least.optimum[least_name]
    at = (value, getattr(model, y_name)) if least_name == x_name else (getattr(model, x_name), value)
    design_figures.stability_plane(frame, folder / "design_plane.png", optimum=at if least.feasible else None,
                                   title=f"{_configuration(model)}: worst sigma over {grids.rpm[0]:g}-{grids.rpm[-1]:g} rpm ({tie})")
    best = best_point(frame)
    where = f"at the model's {y_name if least_name == x_name else x_name}"
    numbers = [(f"least {least_name} with every mode damped {where} (IPOPT)",
                f"{value:.4g}, worst {least.mode_at_worst} {least.worst_sigma_per_s:+.3g} 1/s at {least.rpm_at_worst:g} rpm"
                if least.feasible else f"none up to {_span(model, least_name)[1]:g} (least worst sigma {least.worst_sigma_per_s:+.3g} 1/s)"),
               (f"the model's {least_name}", f"{getattr(model, least_name):g}"),
               ("best point of the plane", "none valid" if best is None else
                f"{x_name} {best['x']:g}, {y_name} {best['y']:g}: {best['max_sigma_per_s']:+.3g} 1/s")]
    return Section(
        f"Design plane: {x_name} and {y_name}",
        "design_plane.png",
        caption(model, f"Worst decay rate over {grids.rpm[0]:g}-{grids.rpm[-1]:g} rpm (every mode) on the plane of {x_name} and "
                f"{y_name} ({tie}); black: sigma = 0; marked: the least {least_name} {where} (IPOPT, gradients by automatic "
                "differentiation, docs/design.md)."),
        numbers,
        ["design_plane.csv"],
    )


def location_study(model, grids, folder):
    """The seed report's location study (``report.location_surface_study``) of ``model`` with identical blades."""
    return location_surface_study(_identical(model), grids, folder)


def configuration_studies(model) -> tuple:
    """The studies of ``model``'s report, in page order."""
    studies = (eigen_study, damper_inoperative_study, time_response_study, stability_map_study, design_plane_study)
    return (*studies, location_study) if model.rotor == "bearingless" else studies
