"""The tables of docs/articulated.md, generated from the runtime.

    python docs/articulated_tables.py            # print the tables
    python docs/articulated_tables.py --write    # rewrite them in the page
    python docs/articulated_tables.py --check    # exit 1 if the page differs from what the code gives

``tests/runtime/test_articulated.py`` regenerates them and compares them with
the page. Coleman's closed form (the zeros of the discriminant of his
frequency equation) is the test's, ``coleman_discriminant``, loaded from it.
"""

import importlib.util
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from groundres.runtime import articulated, floquet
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


def _test_module():
    spec = importlib.util.spec_from_file_location("test_articulated", ROOT / "tests" / "runtime" / "test_articulated.py")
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


#: name -> (page under docs/, function giving the table).
TABLES = {
    "hammond-stability": ("articulated.md", hammond_table),
    "coleman": ("articulated.md", coleman_table),
    "hammond-floquet": ("articulated.md", floquet_table),
}

PAGES = PageTables("docs/articulated_tables.py", TABLES)
in_page = PAGES.in_page


if __name__ == "__main__":
    sys.exit(PAGES.main(__doc__.splitlines()[0]))
