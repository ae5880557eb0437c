"""The numbers the documentation quotes are the numbers the code gives, to the digits quoted.

Three kinds (an expected value produced by the code under test is what these
are: they keep the printed digits true, while the tests of each module compare
independent routes):

- the generated tables of ``docs/lag_tables.py`` and ``docs/describing_tables.py``
  (``docs/linear_tables.py``'s are checked in ``tests/runtime/test_eigen.py``);
- the time-domain values of ``docs/validation.md``, written by
  ``docs/validation_numbers.py`` from the tests' own runs (machine-dependent
  error levels within a factor of 2, see that script);
- the headline numbers quoted in the prose of the overview pages, each pinned
  here to its printed digits, computed on the grid the page states.
"""

import importlib.util
import warnings
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from groundres.runtime import elastomer, isolated_lag as il
from groundres.runtime.eigen import eigen_sweep
from groundres.runtime.parameters import Model, time_domain_model
from groundres.runtime.studies import convergence_in_modes, least_stable, unstable_ranges

DOCS = Path(__file__).resolve().parent.parent / "docs"


def _script(name):
    spec = importlib.util.spec_from_file_location(name, DOCS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _text(page):
    return " ".join((DOCS / page).read_text().split())


LAG = _script("lag_tables")


@pytest.mark.parametrize("name", [n for n in LAG.TABLES if n not in LAG.SLOW])
def test_lag_tables_are_what_the_code_gives(name):
    assert LAG.TABLES[name][1]() == LAG.in_page(name), f"run python docs/lag_tables.py --write --slow ({name})"


def test_describing_stability_results_are_what_the_code_gives():
    tables = _script("describing_tables")
    assert tables.results_table() == tables.in_page("describing-results"), "run python docs/describing_tables.py --write"


def test_multiple_scales_slopes_are_what_the_tests_cases_give():
    theory = _script("theory_tables")
    assert theory.slope_table() == theory.in_page("multiple-scales-slopes"), "run python docs/theory_tables.py --write"
    cubic, seventh = (f"{theory.full_result_error(order):.1e}".replace("e-0", "e-") for order in (3, 7))
    quoted = f"the error at $A = 1$ is {cubic} (cubic) and {seventh} (7th order)"
    assert quoted in _text("theory/multiple_scales.md")


def test_validation_time_domain_values_are_what_the_tests_runs_give():
    numbers = _script("validation_numbers")
    stale = numbers.differences(numbers.in_page("time-domain"), numbers.time_domain_table())
    assert not stale, "\n".join(stale) + "\nrun python docs/validation_numbers.py --write"


@lru_cache(maxsize=None)
def _sweep(damped):
    return eigen_sweep(time_domain_model() if damped else Model(), np.arange(50, 700.5, 1.0))


def _linear_phrases():
    baseline, damped = _sweep(False), _sweep(True)
    roll = baseline[baseline["mode"] == "body_roll"].loc[lambda f: f["sigma_per_s"].idxmax()]
    pitch = baseline[baseline["mode"] == "body_pitch"].loc[lambda f: f["sigma_per_s"].idxmax()]
    worst = least_stable(damped)
    (low, high), = unstable_ranges(damped)
    (p_low, p_high), = unstable_ranges(baseline, "body_pitch", threshold=0.1)
    lag, roll_share = worst["lag_fraction"], worst["roll_fraction"]
    return [
        ("index.md", f"$\\sigma = {roll['sigma_per_s']:.3f}$ 1/s at {roll['rpm']:g} rpm"),
        ("index.md", f"up to {pitch['sigma_per_s']:.3f} 1/s at {pitch['rpm']:g} rpm"),
        ("index.md", f"({worst['sigma_per_s']:.3f} 1/s at {worst['rpm']:g} rpm) and moves it to the coupled mode labelled regressive lag "
                     f"(lag {lag:.2f}, roll {roll_share:.2f}"),
        ("index.md", f"the system still has $\\sigma > 0$ from {low:g} to {high:g} rpm"),
        ("eigen.md", f"which has $\\sigma > 0.1$ 1/s from {p_low:g} to {p_high:g} rpm, up to {pitch['sigma_per_s']:.3f} 1/s at {pitch['rpm']:g} rpm"),
        ("eigen.md", f"up to {roll['sigma_per_s']:.3f} 1/s at {roll['rpm']:g} rpm"),
        ("eigen.md", f"the mode that is unstable from {low:g} to {high:g} rpm is labelled `lag_regressive`, with a lag fraction of "
                     f"{lag:.2f} and a roll fraction of {roll_share:.2f} at its peak"),
        ("notebook.md", f"unstable from {low:g} to {high:g} rpm"),
    ]


def _convergence_phrases():
    frame = convergence_in_modes(Model(), np.arange(440, 620.25, 0.5), modes=(8, 16)).set_index("modes")
    at8, at16 = frame.loc[8, "max_sigma_per_s"], frame.loc[16, "max_sigma_per_s"]
    psi = {n: il.isolated_blade(Model(modes=n)).Psi[0] for n in (8, 16)}
    return [
        ("eigen.md", f"the default $n = 8$ gives {at8:.3f} ({100 * (at8 / 1.67 - 1):.1f} % above it) and the series converges to about "
                     f"{at16:.2f} ({100 * (at16 / 1.67 - 1):.1f} % above)"),
        ("eigen.md", f"$\\Psi_1$ is {psi[8]:.4f} at $n = 8$ and {psi[16]:.4f} at $n = 16$"),
        ("eigen.md", f"the peak $\\sigma$ above moves by {100 * (at16 / at8 - 1):.1f} % only"),
    ]


def _elastomer_phrases():
    model = Model()
    omega = elastomer.working_frequency(model)
    w = il.single_mode(il.isolated_blade(model), 1, 7).w
    h = 2 * np.pi / 4096
    shares = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        table = elastomer.describing_table(model, [1.0, 1.5, 2.0])
        published = elastomer.describing_table(model, [2.0], "published")
        c7 = elastomer.c7_difference_table(model, (1.0, 2.0))
    for X in (1.5e-3, 2e-3):
        shares.append(4 * model.F / (np.pi * X) / float(elastomer.describing_functions(model, X)[1]))
    return [
        ("elastomer.md", f"$\\omega_e = \\omega_1 \\Omega = {w:.5f} \\times {model.omega_nominal_rad_s:g} = {omega:.4f}$ rad/s "
                         f"({omega / (2 * np.pi):.2f} Hz, 8 Ritz functions)"),
        ("elastomer.md", f"**$x$ = {elastomer.negative_stiffness_onset(model) * 1e3:.4f} mm**"),
        ("elastomer.md", f"up to {elastomer.in_phase_zero(model, 'exact') * 1e3:.3f} mm (exact) or "
                         f"{elastomer.in_phase_zero(model, 'published') * 1e3:.3f} mm (published)"),
        ("elastomer.md", f"(a jump of $2F = {2 * model.F:.1f}$ N)"),
        ("elastomer.md", f"$(h/2)/\\sin(h/2) = 1 + {((h / 2) / np.sin(h / 2) - 1) / 1e-8:.1f} \\times 10^{{-8}}$"),
        ("elastomer.md", f"the Coulomb share of $K''$ ({shares[0]:.2f} at 1.5 mm, {shares[1]:.2f} at 2 mm)"),
        ("elastomer.md", f"does not matter ({100 * c7['relative_difference'].iloc[0]:.2f} %)"),
        *_tangent_phrases(model),
        ("elastomer.md", f"it changes $K'$ by {100 * c7['relative_difference'].iloc[1]:.0f} % and the loss factor from "
                         f"{table['loss_factor'].iloc[2]:.3f} to {published['loss_factor'].iloc[0]:.3f}"),
    ]


def _tangent_phrases(model):
    """The tangent law's numbers on docs/elastomer.md: its force and slope at x_c, the published variant's slope, its loops."""
    tangent = model.replace(extrapolation="tangent")
    x_c = model.calibrated_deflection_m
    force, slope = (float(v) for v in elastomer.spring(tangent, x_c))
    published_slope = float(elastomer.spring(model.replace(K7=model.K7 * 32 / 35), x_c)[1])
    omega = elastomer.working_frequency(model)
    loops = {mm: elastomer.hysteresis_loop(tangent, mm * 1e-3, omega) for mm in (2.5, 3.0, 5.0, 10.0)}
    in_phase = ", ".join(f"{LAG.sci(abs(loop.in_phase_error), 2)} ({mm:g} mm)" for mm, loop in loops.items())
    quadrature = [LAG.sci(abs(loops[mm].quadrature_error), 2) for mm in (2.5, 10.0)]
    return [
        ("elastomer.md", f"with $f_s(x_c) = {force:.1f}$ N and $f_s'(x_c) = {slope / 1e6:.4f}$ MN/m for the spec's parameters "
                         f"(`elastomer.spring`; {100 * slope / model.K1:.0f} % of $K_1$)"),
        ("elastomer.md", f"(slope {published_slope / 1e6:.2f} MN/m at 2 mm against {slope / 1e6:.2f}"),
        ("elastomer.md", f"$K'$ 1e-8 · measured {in_phase}"),
        ("elastomer.md", f"to 1e-4 of itself · measured {quadrature[0]} to {quadrature[1]}"),
        ("validation.md", f"measured {LAG.sci(abs(loops[2.5].in_phase_error), 2)} (2.5 mm) to "
                          f"{LAG.sci(abs(loops[10.0].in_phase_error), 2)} (10 mm)"),
    ]


def _isolated_lag_phrases():
    blade = il.isolated_blade(Model())
    one, two = il.single_mode(blade, 1, 7), il.single_mode(blade, 2, 7)
    return [
        ("isolated_lag.md", f"mode 1 has $w = {one.w:.6f}$, $\\Psi_1 = {blade.Psi[0]:.6f}$, $a_3 = {one.a3:.2f}$, "
                            f"$a_5 = {one.a5 / 1e7:.4f} \\times 10^7$, $a_7 = {one.a7 / 1e10:.4f} \\times 10^{{10}}$. Mode 2 has "
                            f"$w = {two.w:.6f}$ and $\\Psi_2 = {blade.Psi[1]:.6f}$"),
        ("isolated_lag.md", f"Here $\\phi_1(1) = {blade.tip[0]:.5f}$ and $\\phi_2(1) = {blade.tip[1]:.5f}$"),
        ("isolated_lag.md", f"the restoring force $w^2 z - a_3 z^3 + a_5 z^5 - a_7 z^7$ vanishes at $z = {one.well_edge():.6f}$"),
    ]


def _validation_phrases():
    """The elastomer's and the isolated lag's measured values that docs/validation.md repeats from their pages' tables."""
    model = Model()
    omega = elastomer.working_frequency(model)
    loops = [elastomer.hysteresis_loop(model, X, omega).quadrature_error for X in (1.5e-3, 2e-3)]
    blade = il.isolated_blade(model)
    osc = il.single_mode(blade, 1, 7)
    tips = np.array([0.002, 0.01, 0.02])
    A = tips / abs(blade.tip[0])
    exact, _ = il.exact_frequency(osc, A)
    errors = (il.perturbation_frequency(osc, A) - exact) / exact
    return [
        ("validation.md", f"measured {LAG.sci(loops[0], 2)} (1.5 mm), {LAG.sci(loops[1], 2)} (2 mm)"),
        ("validation.md", f"measured {LAG.sci(errors[0], 2)} ($v_\\text{{tip}} = 0.002$), {LAG.sci(errors[1], 2)} (0.01), "
                          f"{LAG.sci(errors[2], 2)} (0.02)"),
    ]


#: Groups of quoted numbers, each computed when its test runs (not at collection).
PHRASES = {"linear": _linear_phrases, "convergence": _convergence_phrases, "elastomer": _elastomer_phrases,
           "isolated_lag": _isolated_lag_phrases, "validation": _validation_phrases}


@pytest.mark.parametrize("group", PHRASES)
def test_quoted_numbers_are_the_codes_to_their_digits(group):
    missing = [f"{page}: {phrase}" for page, phrase in PHRASES[group]() if phrase not in _text(page)]
    assert not missing, "quoted differently from what the code gives:\n" + "\n".join(missing)
