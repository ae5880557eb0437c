"""The tables of docs/articulated.md, generated from the runtime.

    python docs/articulated_tables.py            # print the tables
    python docs/articulated_tables.py --write    # rewrite them in the page
    python docs/articulated_tables.py --check    # exit 1 if the page differs from what the code gives

``tests/runtime/test_articulated.py`` regenerates them and compares them with
the page. Coleman's closed form (the zeros of the discriminant of his
frequency equation) is the test's, ``coleman_discriminant``, loaded from it;
the Floquet exponent of one damper inoperative is that of the SciPy monodromy
matrix of ``tests/runtime/test_articulated_timedomain.py`` (``_floquet_sigma``),
loaded likewise.
"""

import importlib.util
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from groundres.runtime import articulated, floquet
from groundres.runtime import timedomain as td
from groundres.runtime.eigen import eigen_sweep
from groundres.runtime.parameters import load_model
from groundres.runtime.studies import unstable_ranges

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
if str(DOCS) not in sys.path:  # also when a test loads this file by its path
    sys.path.insert(0, str(DOCS))
from linear_tables import _ranges, stability_rows  # noqa: E402
from page_tables import PageTables, markdown  # noqa: E402

#: Hammond's speeds (rpm) on a 1-rpm grid.
SWEEP_RPM = np.arange(100.0, 400.5, 1.0)
#: The grid of the Coleman check (rpm).
COLEMAN_RPM = np.arange(100.0, 250.0, 0.1)
#: The grid of the Floquet analyses (rpm); the edges of the unstable ranges are located between its speeds.
FLOQUET_RPM = np.arange(100.0, 400.5, 5.0)
#: Blade 0's lag damper inoperative.
FAILED = (0.0, 1.0, 1.0, 1.0)

HAMMOND = load_model("hammond1974")
#: Every mode of the articulated sweep, in its order.
MODES = articulated.MODE_LABELS + ("lag_collective", "lag_differential")
#: Decay rate (1/s) above which a mode of an undamped system counts as unstable (its neutral modes' sigma is rounding, 1e-13).
NEUTRAL = 1e-6
UNDAMPED = {"lag_damper_n_m_s_per_rad": 0.0, "hub_damping_x_n_s_per_m": 0.0, "hub_damping_y_n_s_per_m": 0.0}


#: The time-domain examples: (case, model changes, rpm).
TIME_CASES = (
    ("every damper", {}, 250.0),
    ("blade 0's damper inoperative", {"blade_damping_scale": [0.0, 1.0, 1.0, 1.0]}, 250.0),
    ("no damper", UNDAMPED, 160.0),
)
#: Initial hub displacement (mm) and run of the examples: from 10 mm (10 um without dampers, whose response grows
#: fastest), 60 revolutions (20 without dampers, fitted over the last 8), tolerances of the tests.
TIME_RUNS = {
    "every damper": {"hub_x0_mm": 10.0},
    "blade 0's damper inoperative": {"hub_x0_mm": 10.0, "revs": 60, "rtol": 1e-8, "atol": 1e-12},
    "no damper": {"hub_x0_mm": 0.01, "revs": 20, "rtol": 1e-9, "atol": 1e-14, "options": td.RunOptions(fit_revs=8)},
}
#: The speeds of the one-damper-inoperative sweep (rpm) and its initial hub displacement (mm).
SWEEP_TD_RPM = np.arange(150.0, 351.0, 10.0)
SWEEP_TD_HUB_MM = 10.0


def _test_module(name="test_articulated"):
    spec = importlib.util.spec_from_file_location(name, ROOT / "tests" / "runtime" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def hammond_table():
    """Hammond's rotor with every damper, and with none, every mode, 100-400 rpm."""
    rows = stability_rows(eigen_sweep(HAMMOND, SWEEP_RPM), "every damper", MODES)
    rows += stability_rows(eigen_sweep(HAMMOND.replace(**UNDAMPED), SWEEP_RPM), "no damper", MODES, neutral=NEUTRAL)
    return markdown(("dampers", "mode", r"largest $\sigma$ (1/s) at rpm", r"$\sigma > 0$ (rpm; no damper: $> 10^{-6}$)",
                     r"$\sigma > 0.1$ 1/s (rpm)"), rows)


def coleman_edges(test):
    """The isotropic, undamped hub (``test.isotropic_undamped``) and the zeros of the discriminant of Coleman's frequency equation."""
    model = test.isotropic_undamped()
    grid = np.arange(50.0, 400.0, 1.0)
    signs = np.sign([test.coleman_discriminant(model, r) for r in grid])
    low, high = (brentq(lambda r: test.coleman_discriminant(model, r), grid[i], grid[i + 1], xtol=1e-9)
                 for i in np.flatnonzero(np.diff(signs) != 0))
    return model, low, high


def coleman_table():
    """The unstable range of the isotropic, undamped hub: Coleman's closed form and the eigenanalysis on a 0.1-rpm grid."""
    model, low, high = coleman_edges(_test_module())
    frame = eigen_sweep(model, COLEMAN_RPM)
    (start, end), = unstable_ranges(frame, threshold=NEUTRAL)
    peak = frame.loc[frame["sigma_per_s"].idxmax()]
    rows = [
        ["Coleman's frequency equation: zeros of its discriminant", f"{low:.2f}-{high:.2f}", ""],
        ["eigenanalysis of the derived equations, 0.1-rpm grid", _ranges([(round(start, 1), round(end, 1))]),
         f"{peak['sigma_per_s']:.3f} at {peak['rpm']:.1f}"],
    ]
    return markdown(("route", r"$\sigma > 0$ (rpm)", r"largest $\sigma$ (1/s) at rpm"), rows)


def _peak(sweep):
    """``+0.326 at 255`` of the largest sigma of a sweep (any mode)."""
    worst = sweep.loc[sweep["sigma_per_s"].idxmax()]
    return f"{worst['sigma_per_s']:+.3f} at {worst['rpm']:g} ({worst['mode']})"


def floquet_table():
    """Hammond's rotor with every damper, one inoperative, none: where the largest sigma is > 0, edges by Brent's method."""
    isotropic, low, high = coleman_edges(_test_module())
    cases = [
        ("every damper", "eigen (multiblade)", HAMMOND, None),
        ("every damper", "Floquet", HAMMOND, 0.0),
        ("blade 0's inoperative", "Floquet", HAMMOND.replace(blade_damping_scale=FAILED), 0.0),
        ("blade 2's inoperative", "Floquet", HAMMOND.replace(blade_damping_scale=FAILED[2:] + FAILED[:2]), 0.0),
        ("none", "Floquet", HAMMOND.replace(**UNDAMPED), NEUTRAL),
        ("none, isotropic hub ($M_y = M_x$)", "Floquet", isotropic, NEUTRAL),
    ]
    rows = []
    for dampers, analysis, model, threshold in cases:
        if threshold is None:
            sweep = eigen_sweep(model, FLOQUET_RPM)
            unstable = _ranges(unstable_ranges(sweep))
        else:
            sweep = floquet.floquet_sweep(model, FLOQUET_RPM)
            edges = floquet.unstable_speeds(model, FLOQUET_RPM, threshold=threshold, xtol=1e-4)
            unstable = ", ".join(f"{a:.2f}-{b:.2f}" for a, b in edges) or "none"
        rows.append([dampers, analysis, unstable, _peak(sweep)])
    rows.append(["none, isotropic hub ($M_y = M_x$)", "Coleman's frequency equation", f"{low:.2f}-{high:.2f}", ""])
    return markdown(("dampers", "analysis", r"$\sigma > 0$ (rpm)", r"largest $\sigma$ (1/s) at rpm (mode), 5-rpm grid"), rows)


def time_domain_table():
    """Hammond's rotor in the time domain: the hub's growth rate against the eigenanalysis or the Floquet exponent."""
    floquet_sigma = _test_module("test_articulated_timedomain")._floquet_sigma
    rows = []
    for case, changes, rpm in TIME_CASES:
        model = HAMMOND.replace(**changes)
        v = td.simulate(model, rpm, **TIME_RUNS[case]).verdict
        if model.uniform_blades:
            route, sigma = "eigenanalysis, least stable", float(eigen_sweep(model, [rpm])["sigma_per_s"].max())
        else:
            route, sigma = "Floquet, largest (SciPy monodromy)", floquet_sigma(model, rpm)
        rows.append([case, f"{rpm:g}", v.verdict, f"{v.growth_rate_per_s:.4f}", f"{v.max_lag_deg:.3g}", route, f"{sigma:.4f}"])
    return markdown(("dampers", "rpm", "verdict", r"hub's $\sigma$ (1/s)", "largest lag (deg)", "linear route",
                     r"its $\sigma$ (1/s)"), rows)


def one_damper_sweep_table():
    """Blade 0's damper inoperative: the verdict from 10 mm at each speed (one row of ``stability_map``), and the Floquet exponent."""
    floquet_sigma = _test_module("test_articulated_timedomain")._floquet_sigma
    model = HAMMOND.replace(blade_damping_scale=[0.0, 1.0, 1.0, 1.0])
    frame = td.stability_map(model, SWEEP_TD_RPM, hub_x0_mm=[SWEEP_TD_HUB_MM], progress=False)
    rows = []
    for verdict in td.VERDICTS:
        speeds = frame.loc[frame["verdict"] == verdict, "rpm"].to_numpy()
        if speeds.size:
            rows.append([verdict, _speeds(speeds)])
    sigma = np.array([floquet_sigma(model, r) for r in SWEEP_TD_RPM])
    rows.append([r"Floquet $\sigma > 0$", _speeds(SWEEP_TD_RPM[sigma > 0])])
    return markdown(("time domain, 10-rpm grid, from 10 mm", "rpm"), rows)


def _speeds(speeds, step=10.0):
    """The consecutive runs of ``speeds`` (on a grid of ``step``) as ``150-200, 210, 220-300``; ``none`` for none."""
    breaks = np.flatnonzero(np.diff(speeds) > step * 1.5)
    starts, ends = np.r_[0, breaks + 1], np.r_[breaks, speeds.size - 1]
    runs = [(speeds[a], speeds[b]) for a, b in zip(starts, ends)] if speeds.size else []
    return ", ".join(f"{a:g}" if a == b else f"{a:g}-{b:g}" for a, b in runs) or "none"


#: name -> (page under docs/, function giving the table).
TABLES = {
    "hammond-stability": ("articulated.md", hammond_table),
    "coleman": ("articulated.md", coleman_table),
    "hammond-floquet": ("articulated.md", floquet_table),
    "hammond-time-domain": ("articulated.md", time_domain_table),
    "hammond-one-damper-time-domain": ("articulated.md", one_damper_sweep_table),
}

PAGES = PageTables("docs/articulated_tables.py", TABLES)
in_page = PAGES.in_page


if __name__ == "__main__":
    sys.exit(PAGES.main(__doc__.splitlines()[0]))
