"""The design sections of the report: two stability planes and the optimum found in each.

``design_sections(model, quick, folder)`` computes

1. the plane ``xi1 x xi2`` of the model as given (the report's default is
   ``time_domain_model()``, with the landing-gear damping of spec section 4,
   ``zeta_roll = 0.082``, ``zeta_pitch = 0.0529``), and the optimizer's
   least worst sigma in the same box;
2. the plane ``zeta_roll x blade_damping_scale`` with ``zeta_pitch = 0.645
   zeta_roll`` (the landing-gear damping against the lag dampers' damping,
   the same factor on every blade: ``DAMPING_PLANE_Y``), and the least roll
   damping that keeps every mode damped by ``DAMPING_MARGIN`` at
   ``xi1 = 0.04`` and at the model's ``xi1``,

writes their CSVs, figures and optimizer results (JSON) into ``folder`` and
returns one ``report.Section`` each: title, figure, caption naming every
parameter, key numbers, CSV files.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from . import design_figures
from .optimize import optimize_design
from .output import atomic_path, write_csv
from .model_points import uniform_factor
from .parameters import Model
from .plane import best_point, stability_plane

#: The second plane's y axis: the lag dampers' damping factor, the same on every blade.
DAMPING_PLANE_Y = "blade_damping_scale"
#: Its values (start, stop, step): no lag damping to four times the nominal (where the support-damped rotor turns stable).
DAMPING_PLANE_VALUES = {"quick": (0.0, 4.0, 0.5), "full": (0.0, 4.0, 0.2)}
#: The landing-gear damper design: pitch damping ratio over roll damping ratio.
PITCH_TO_ROLL = 0.645
#: Damping margin (1/s) of the "how much landing-gear damping" answer.
DAMPING_MARGIN = 0.05
#: Roll damping ratios whose worst sigma the second section quotes (the non-monotonic answer).
SCAN_ZETA = (0.2, 0.3, 0.5, 0.8)


def _grid(start, stop, step):
    return np.round(np.arange(start, stop + step / 2, step), 10)


def _write_json(data, path):
    with atomic_path(path) as tmp:
        Path(tmp).write_text(json.dumps(data, indent=2) + "\n")


def _speeds(quick):
    return _grid(250.0, 700.0, 15.0 if quick else 5.0)


def _range(values):
    return f"{values[0]:g} to {values[-1]:g} (step {values[1] - values[0]:g})"


def station_plane_section(model: Model, quick: bool, folder: Path):
    """Plane ``xi1 x xi2`` of ``model`` (the report's default: with the support damping of spec section 4), and the optimum over its box."""
    from .report import Section

    damped = model
    rpm = _speeds(quick)
    xi1, xi2 = _grid(0.01, 0.2, 0.02 if quick else 0.01), _grid(0.1, 0.5, 0.04 if quick else 0.01)
    frame = stability_plane(damped, rpm, "xi1", xi1, "xi2", xi2)
    write_csv(frame, folder / "design_station_plane.csv")
    result = optimize_design(damped, rpm, {"xi1": (xi1[0], xi1[-1]), "xi2": (xi2[0], xi2[-1])})
    _write_json(result.to_dict(), folder / "design_station_optimum.json")
    design_figures.stability_plane(frame, folder / "design_station_plane.png", optimum=(result.optimum["xi1"], result.optimum["xi2"]))
    best = best_point(frame)
    stable = frame[frame["valid"] & (frame["max_sigma_per_s"] < 0)]
    numbers = [
        ("best point of the plane", f"xi1 = {best['xi1']:g}, xi2 = {best['xi2']:g}: {best['max_sigma_per_s']:.4f} 1/s "
                                    f"at {best['rpm_at_max']:g} rpm ({best['mode_at_max']})"),
        ("optimum (IPOPT)", f"xi1 = {result.optimum['xi1']:.4g}, xi2 = {result.optimum['xi2']:.4g}: "
                            f"{result.worst_sigma_per_s:.4f} 1/s at {result.rpm_at_worst:g} rpm ({result.mode_at_worst})"),
        ("eigen evaluations: plane, optimizer", f"{frame.attrs['eigen_evaluations']}, {result.eigen_evaluations} "
                                               f"({result.iterations} IPOPT iterations, best from {result.starts_at_best} "
                                               f"of {len(result.starts)} starts)"),
        ("stable points of the plane", f"{len(stable)} of {int(frame['valid'].sum())}"),
    ]
    return Section(
        "Design: elastomer stations with landing-gear damping",
        "design_station_plane.png",
        f"Worst sigma over {_range(rpm)} rpm and every mode, at each (xi1, xi2) of {_range(xi1)} x {_range(xi2)}; "
        "black line: sigma = 0; hatched: xi2 <= xi1 (invalid); star: best point of the plane; cross: the optimizer's "
        f"least worst sigma in the same box (IPOPT from {len(result.starts)} starts, checked by a full sweep). "
        f"Model: {damped.describe(skip=('xi1', 'xi2'))}.",
        numbers,
        ["design_station_plane.csv", "design_station_optimum.json"],
    )


def damping_plane_section(model: Model, quick: bool, folder: Path):
    """Plane ``zeta_roll x DAMPING_PLANE_Y`` with ``zeta_pitch`` tied, and the least roll damping with a margin."""
    from .report import Section

    rpm = _speeds(quick)
    tie = f"zeta_pitch={PITCH_TO_ROLL:g}*zeta_roll"
    zeta = _grid(0.0, 0.95, 0.1 if quick else 0.05)
    y = _grid(*DAMPING_PLANE_VALUES["quick" if quick else "full"])
    frame = stability_plane(model, rpm, "zeta_roll", zeta, DAMPING_PLANE_Y, y, ties=[tie])
    write_csv(frame, folder / "design_damping_plane.csv")
    answers = {}
    for station in sorted({0.04, model.xi1}):
        answers[station] = optimize_design(model.replace(xi1=station), rpm, {"zeta_roll": (0.0, 0.95)},
                                           minimize="zeta_roll", margin=DAMPING_MARGIN, ties=[tie])
    _write_json({f"xi1={s:g}": r.to_dict() for s, r in answers.items()}, folder / "design_damping_optimum.json")
    at = answers[model.xi1]  # the plane's station, its dampers as the model has them
    design_figures.stability_plane(frame, folder / "design_damping_plane.png", margin=DAMPING_MARGIN,
                                   optimum=(at.optimum["zeta_roll"], uniform_factor(model, DAMPING_PLANE_Y)) if at.feasible else None)
    numbers = []
    for station, result in answers.items():
        if result.feasible:
            value = (f"zeta_roll = {result.optimum['zeta_roll']:.4f} (zeta_pitch {result.tied['zeta_pitch']:.4f}); "
                     f"worst sigma {result.worst_sigma_per_s:.4f} 1/s at {result.rpm_at_worst:g} rpm")
        else:
            value = (f"none up to zeta_roll 0.95: the least worst sigma is {result.worst_sigma_per_s:.4f} 1/s "
                     f"(zeta_roll {result.optimum['zeta_roll']:.3f}, {result.rpm_at_worst:g} rpm)")
        numbers.append((f"least zeta_roll with every sigma <= -{DAMPING_MARGIN:g} 1/s, xi1 = {station:g}", value))
    stations = sorted({0.04, model.xi1})
    scan = stability_plane(model, rpm, "zeta_roll", SCAN_ZETA, "xi1", stations, ties=[tie])
    for r in scan.itertuples():
        numbers.append((f"worst sigma at xi1 = {r.xi1:g}, zeta_roll = {r.zeta_roll:g}",
                        f"{r.max_sigma_per_s:.4f} 1/s at {r.rpm_at_max:g} rpm ({r.mode_at_max})"))
    return Section(
        "Design: how much landing-gear damping?",
        "design_damping_plane.png",
        f"Worst sigma over {_range(rpm)} rpm and every mode, at each zeta_roll of {_range(zeta)} and "
        f"{DAMPING_PLANE_Y} of {_range(y)} (the same on every blade), with zeta_pitch = {PITCH_TO_ROLL:g} zeta_roll; black line: sigma = 0, dashed: "
        f"sigma = -{DAMPING_MARGIN:g} 1/s; cross (where there is one): the least zeta_roll with that margin at the "
        f"model's xi1 = {model.xi1:g} and dampers. "
        f"Key numbers: the least zeta_roll (IPOPT, several starts, checked by a full sweep) that keeps every mode at "
        f"every speed damped by {DAMPING_MARGIN:g} 1/s; the worst sigma is not monotonic in zeta_roll. "
        f"Model: {model.describe(skip=('zeta_roll', 'zeta_pitch', DAMPING_PLANE_Y))}.",
        numbers,
        ["design_damping_plane.csv", "design_damping_optimum.json"],
    )


def design_sections(model: Model, quick: bool, folder: str | Path) -> list:
    """Both design sections (see the module docstring), written into ``folder``.

    Parameters
    ----------
    model : Model
        The rotor; the first plane replaces its landing-gear damping by spec
        section 4's, the second varies it.
    quick : bool
        Coarse grids (the report's ``--quick``).
    folder : str or Path
        Where the CSV, JSON and PNG files go.

    Returns
    -------
    list of report.Section
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    return [station_plane_section(model, quick, folder), damping_plane_section(model, quick, folder)]
