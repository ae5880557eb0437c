"""The measured values of the time-domain validation table (docs/validation.md), from the runs the tests make.

    python docs/validation_numbers.py              # print the table
    python docs/validation_numbers.py --write      # rewrite it in docs/validation.md
    python docs/validation_numbers.py --check      # exit 1 if the page and this machine disagree

Each row names a test, the bound that test enforces (typed here as the test
states it) and the value the same run gives, rounded to two digits. The runs
are those of the tests, at the tests' settings (the model with the
landing-gear damping of spec section 4 unless a row says otherwise); the tests
assert the bounds, this script reports where inside them the code is. About
10 s with the compiled integrators in the cache; ``tests/test_docs_numbers.py``
runs the check.

The differences of two routes are integration errors, and their last digits
depend on the machine (its CPU and BLAS kernels change the rounding of the
solves): an audit on another machine measured 1.2e-8 where this page has
9.3e-9. So ``--check`` asks every other cell to be the page's, and every
number of a measured cell to be the page's to 1e-4 relative, except error
levels (magnitudes below 0.01, and percentages), which must be within a
factor of 2 of the page's: the order of magnitude is what carries over.
"""

import re
import sys
from pathlib import Path

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from groundres.runtime import generated, timedomain as td
from groundres.runtime.contract import time_function
from groundres.runtime.eigen import eigen_sweep
from groundres.runtime.parameters import Model, time_domain_model

DOCS = Path(__file__).resolve().parent
if str(DOCS) not in sys.path:  # also when a test loads this file by its path
    sys.path.insert(0, str(DOCS))
from page_tables import PageTables, markdown  # noqa: E402

MODEL = time_domain_model()
#: The tolerances of tests/runtime/test_timedomain.py and of the energy test.
TIGHT = {"rtol": 1e-10, "atol": 1e-12}
TIGHTER = {"rtol": 1e-11, "atol": 1e-13}
#: The tolerances of tests/integration/test_nonlinear_vs_linear.py.
RATE = {"rtol": 1e-8, "atol": 1e-13}
#: The reference runs of the regularisation test (rpm, initial roll in degrees), 40 revolutions each.
REFERENCE_RUNS = [(300, 5.0), (450, 2.0), (500, 0.2), (600, 0.3), (650, 3.0), (700, 5.0), (450, 10.0), (550, 1.0), (600, 1.0)]
TIMEDOMAIN = "test_timedomain.py"  # in tests/runtime/
INTEGRATION = "test_nonlinear_vs_linear.py"  # in tests/integration/


def relative(a, b) -> float:
    """Largest difference of two state histories over the largest entry of the second."""
    return float(np.abs(a - b).max() / np.abs(b).max())


def _e(value) -> str:
    return "0" if value == 0 else f"{value:.1e}"


def idas_against_radau() -> str:
    result = td.simulate(MODEL, 450, 2.0, revs=2, **TIGHT)
    reference = solve_ivp(td.explicit_rhs(result.system), (0, result.tau[-1]), result.state[0], method="Radau",
                          t_eval=result.tau, **TIGHT)
    return _e(relative(result.y, reference.y))


def cvodes_against_idas() -> str:
    idas = td.simulate(MODEL, 550, 1.0, revs=5, **TIGHT)
    return _e(relative(td.simulate(MODEL, 550, 1.0, revs=5, solver="cvodes", **TIGHT).state, idas.state))


def _compiled():
    return td.simulate(MODEL, 600, 1.0, revs=5, backend="c", **TIGHT)


def compiled_against_interpreted() -> str:
    return _e(relative(_compiled().state, td.simulate(MODEL, 600, 1.0, revs=5, backend="casadi", **TIGHT).state))


def emitted_c_against_simulate() -> str:
    compiled = _compiled()
    emitted = ca.integrator(
        "emitted", "idas", generated.load(time_function("nonlinear", "nonlinear", "dae"), "c"), 0.0, compiled.tau[1:],
        {"reltol": TIGHT["rtol"], "abstol": TIGHT["atol"], "calc_ic": True, "first_time": compiled.tau[1], "suppress_algebraic": True},
    )
    x0 = compiled.state[0]
    z0 = td.initial_accelerations(compiled.system, x0[:6], x0[6:], backend="c")
    states = np.asarray(emitted(x0=x0, z0=z0, p=compiled.system.p)["xf"]).T
    return _e(relative(states, compiled.state[1:]))


def energy_drift() -> str:
    undamped = Model(F=0.0, h1=0.0, zeta_roll=0.0, zeta_pitch=0.0)
    drifts = []
    for kinematics in ("nonlinear", "linear"):
        result = td.simulate(undamped, 450, 0.0, revs=5, kinematics=kinematics, fuselage="locked",
                             lag0=[0.012, -0.006, 0.003, 0.0], lag_rate0=[0.0, 0.004, 0.0, -0.01], **TIGHTER)
        energy = td.jacobi_integral(result)
        drifts.append(f"{_e(np.abs(energy - energy[0]).max() / energy[0])} ({kinematics} kinematics)")
    return ", ".join(drifts)


def _peaks(result):
    late = result.tau > 2 * np.pi
    return np.array([result.verdict.max_elastomer_deflection_mm, np.abs(result.roll_deg[late]).max()])


def coulomb_width_halved() -> str:
    changed, largest = 0, 0.0
    for rpm, roll0 in REFERENCE_RUNS:
        a = td.simulate(MODEL, rpm, roll0, revs=40)
        b = td.simulate(MODEL, rpm, roll0, revs=40, eps_m_s=td.constants.DEFAULT_EPS_M_S / 2)
        changed += a.verdict.verdict != b.verdict.verdict
        largest = max(largest, float(np.max(np.abs(_peaks(b) / _peaks(a) - 1))))
    return f"{changed} verdicts changed; peaks within {100 * largest:.2f} %"


def _dominant_sigma(model, rpm):
    return float(eigen_sweep(model, [float(rpm)])["sigma_per_s"].max())


def linear_law_rates() -> str:
    cells = []
    for rpm in (450.0, 525.0, 600.0):
        fitted = td.simulate(MODEL, rpm, 1e-3, revs=100, elastomer="linear", kinematics="linear", **RATE).verdict.growth_rate_per_s
        sigma = _dominant_sigma(MODEL, rpm)
        cells.append(f"{rpm:g} rpm: {fitted:.5f} vs {sigma:.5f} 1/s ({fitted / sigma - 1:+.1e})")
    return "; ".join(cells)


def frictionless_law_rates() -> str:
    no_friction = MODEL.replace(F=0.0)
    cells = []
    for rpm in (450.0, 600.0):
        sigma = _dominant_sigma(no_friction.replace(amplitude=1e-9), rpm)
        errors = [td.simulate(no_friction, rpm, 1e-4, revs=100, kinematics=k, **RATE).verdict.growth_rate_per_s / sigma - 1
                  for k in ("linear", "nonlinear")]
        cells.append(f"{rpm:g} rpm: {errors[0]:+.1e}, {errors[1]:+.1e}")
    return "; ".join(cells)


#: (check, bound the test enforces, measurement, test).
ROWS = [
    ("IDAS against SciPy Radau on the same generated $M$, $F$ (450 rpm, 2 deg, 2 revs, rtol 1e-10), "
     "largest difference over the largest state", "< 1e-6", idas_against_radau,
     f"`test_idas_matches_radau_on_the_same_generated_equations` (`{TIMEDOMAIN}`)"),
    ("CVODES (explicit form) against IDAS (550 rpm, 1 deg, 5 revs, rtol 1e-10)", "< 1e-6", cvodes_against_idas,
     f"`test_cvodes_on_the_explicit_form_matches_idas` (`{TIMEDOMAIN}`)"),
    ("compiled against interpreted integrators (600 rpm, 1 deg, 5 revs, rtol 1e-10)", "< 1e-9", compiled_against_interpreted,
     f"`test_compiled_interpreted_and_emitted_c_routes_give_the_same_trajectories` (`{TIMEDOMAIN}`)"),
    ("IDAS on the emitted C library's `dae` and `jac_dae` in one call, against `simulate` (the same run)", "< 1e-7",
     emitted_c_against_simulate, f"`test_compiled_interpreted_and_emitted_c_routes_give_the_same_trajectories` (`{TIMEDOMAIN}`)"),
    ("blade energy (Jacobi integral), fuselage locked, no damping, 5 revs to 3.7 mm, rtol 1e-11: relative drift",
     "< 1e-8", energy_drift, f"`test_blade_energy_is_constant_with_the_fuselage_locked_and_no_damping` (`{TIMEDOMAIN}`)"),
    ("Coulomb width $\\varepsilon$ halved (5e-5 to 2.5e-5 m/s), 9 reference runs of 40 revs (stable, growing, diverged, "
     "limit cycles): peak deflection and peak roll", "no verdict changes; < 1 %", coulomb_width_halved,
     f"`test_halving_the_coulomb_width_changes_no_verdict_and_peaks_by_less_than_one_percent` (`{TIMEDOMAIN}`)"),
    ("linear elastomer and kinematics: rate fitted to the roll peaks against the eigenanalysis $\\sigma$ of the "
     "dominant mode", "2 % relative", linear_law_rates, f"`test_linear_elastomer_growth_rate_equals_the_eigenvalue` (`{INTEGRATION}`)"),
    ("nonlinear law with $F = 0$ at a vanishing disturbance against the eigenanalysis at $X \\to 0$ "
     "(linear, then full kinematics)", "2 % relative", frictionless_law_rates,
     f"`test_nonlinear_law_at_vanishing_amplitude_is_the_eigenanalysis_at_zero_amplitude` (`{INTEGRATION}`)"),
]


def time_domain_table() -> str:
    """Every row of ``ROWS`` with its measured value."""
    return markdown(("check", "test bound", "measured", "test"), [[check, bound, measure(), test] for check, bound, measure, test in ROWS])


TABLES = {"time-domain": ("validation.md", time_domain_table)}
PAGES = PageTables("docs/validation_numbers.py", TABLES)
in_page = PAGES.in_page

NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?( %)?")
#: Error levels agree within this factor; other numbers to ``RELATIVE``.
FACTOR, RELATIVE = 2.0, 1e-4


def _numbers_agree(quoted: str, measured: str) -> bool:
    """The two cells have the same words, and their numbers agree as the module's docstring says."""
    if NUMBER.sub("#", quoted) != NUMBER.sub("#", measured):
        return False
    for a, b in zip(NUMBER.finditer(quoted), NUMBER.finditer(measured)):
        x, y = float(a.group().rstrip(" %")), float(b.group().rstrip(" %"))
        if a.group(1) or max(abs(x), abs(y)) < 0.01:
            if (x == 0) != (y == 0) or (x != 0 and not 1 / FACTOR <= y / x <= FACTOR):
                return False
        elif abs(x - y) > RELATIVE * max(abs(x), abs(y)):
            return False
    return True


def differences(quoted: str, measured: str) -> list[str]:
    """Rows of the page's table (``quoted``) that this machine's (``measured``) does not reproduce."""
    rows = [[line.split(" | ") for line in table.splitlines()] for table in (quoted, measured)]
    if len(rows[0]) != len(rows[1]):
        return [f"the page has {len(rows[0])} lines, the code {len(rows[1])}"]
    out = []
    for page, now in zip(*rows):
        same_words = page[:2] + page[3:] == now[:2] + now[3:] if len(page) == len(now) == 4 else page == now
        if not same_words or (len(page) == 4 and not _numbers_agree(page[2], now[2])):
            out.append(f"{' | '.join(page)}\n  measured now: {' | '.join(now)}")
    return out


def main(argv=None) -> int:
    if argv is None:
        argv = sys.argv[1:]
    if "--check" not in argv:
        return PAGES.main(__doc__.splitlines()[0], argv)
    stale = differences(in_page("time-domain"), time_domain_table())
    for row in stale:
        print(f"docs/validation.md differs: {row}", file=sys.stderr)
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
