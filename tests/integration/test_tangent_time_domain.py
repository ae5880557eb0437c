"""The tangent law in the nonlinear time-domain equations (spec section 5): derive -> generate -> run.

- The spring the generated equations carry is the SymPy law: the difference of
  the tangent and the polynomial variants' forcing at states beyond ``x_c``
  is, blade by blade, ``-Psi1_k s_k [f_s^tangent - f_s^polynomial](D_k)/(m Omega^2 L^2)``
  of ``derive.elastomer.spring_force`` (the dimensional law, in SymPy), for
  the serialized CasADi functions and the compiled C.
- Below ``x_c`` the two laws are the same law: their runs agree to the
  integration's rounding.
- Beyond it the tangent law keeps its positive slope: at 450 rpm from 10 deg
  the polynomial law diverges (it passes its negative-stiffness onset, 2.61 mm)
  while the tangent law's run stays bounded and decays.
- The kink (the force is C1 at ``+-x_c``; its second derivative jumps) needs
  no regularisation: runs that cross it many times give the same verdicts at
  tolerances 100 times tighter.
"""

import numpy as np
import pytest
import sympy as sp

from groundres.derive import elastomer
from groundres.runtime import generated, timedomain as td
from groundres.runtime.parameters import time_domain_model

MODEL = time_domain_model()
TANGENT = MODEL.replace(extrapolation="tangent")
TIGHT = {"rtol": 1e-10, "atol": 1e-12}


def _sympy_spring(model, extrapolation):
    """``f_s(x)`` (N) of ``model`` from the SymPy law, as a NumPy function."""
    law = elastomer.spring_force(elastomer.x, extrapolation)
    numbers = dict(zip(elastomer.symbols_in_order(), model.elastomer_params))
    numbers[elastomer.x_c] = model.calibrated_deflection_m
    return sp.lambdify(elastomer.x, law.subs(numbers), "numpy")


@pytest.mark.parametrize("backend", ["casadi", "c"])
@pytest.mark.parametrize("kinematics", ["nonlinear", "linear"])
def test_the_generated_tangent_spring_is_the_sympy_law_on_every_blade(kinematics, backend):
    scales = (1.0, 1.2, 0.9, 1.0)  # dissimilar elastomers: blade k's spring is s_k f_s
    rng = np.random.default_rng(13)
    polynomial = td.time_domain_system(MODEL.replace(blade_stiffness_scale=scales), 500.0, kinematics=kinematics)
    tangent = td.time_domain_system(TANGENT.replace(blade_stiffness_scale=scales), 500.0, kinematics=kinematics)
    assert tangent.function("forcing") != polynomial.function("forcing") and np.array_equal(tangent.p, polynomial.p)
    f_tangent, f_polynomial = _sympy_spring(MODEL, "tangent"), _sympy_spring(MODEL, "polynomial")
    forcing = {s: generated.load(s.function("forcing"), backend) for s in (polynomial, tangent)}
    N, L = tangent.blades, MODEL.length
    scale = MODEL.mass_per_length * tangent.Omega**2 * L**2
    crossed = 0
    for _ in range(20):
        D = rng.uniform(-6e-3, 6e-3, N)  # m: beyond x_c = 2 mm on either side, and within
        crossed += np.sum(np.abs(D) > MODEL.calibrated_deflection_m)
        q = np.r_[D / (L * tangent.Psi1), rng.normal(scale=0.01, size=2)]
        qd = rng.normal(scale=0.01, size=N + 2)
        tau = rng.uniform(0, 2 * np.pi)
        F = np.asarray(forcing[polynomial](tau, q, qd, polynomial.p)).ravel()
        difference = np.asarray(forcing[tangent](tau, q, qd, tangent.p)).ravel() - F
        expected = -tangent.Psi1 * np.asarray(scales) * (f_tangent(D) - f_polynomial(D)) / scale
        rounding = 1e-14 * np.abs(F).max()
        np.testing.assert_allclose(difference[:N], expected, rtol=1e-9, atol=rounding)
        assert np.abs(difference[N:]).max() <= rounding  # the fuselage's equations carry no elastomer
    assert crossed > 20


def test_both_laws_give_the_same_run_while_the_deflection_stays_within_x_c():
    """The same equations within x_c (the tangent variant's sums in another order: rounding), amplified by IDAS's Newton
    iterations to the tolerance as in test_dissimilar_blades."""
    polynomial = td.simulate(MODEL, 450.0, 0.8, revs=5, **TIGHT)
    tangent = td.simulate(TANGENT, 450.0, 0.8, revs=5, **TIGHT)
    assert tangent.verdict.max_elastomer_deflection_mm < 1e3 * MODEL.calibrated_deflection_m
    assert np.abs(tangent.state - polynomial.state).max() <= 1e-8 * np.abs(polynomial.state).max()


def test_beyond_x_c_the_tangent_law_stays_bounded_where_the_polynomial_diverges():
    polynomial = td.simulate(MODEL, 450.0, 10.0, revs=100)
    tangent = td.simulate(TANGENT, 450.0, 10.0, revs=100)
    assert polynomial.status == 1 and polynomial.verdict.verdict == "unstable"
    assert polynomial.verdict.max_elastomer_deflection_mm > 1e3 * polynomial.negative_stiffness_onset_m
    assert tangent.status == 0 and tangent.verdict.verdict == "stable"
    assert tangent.verdict.max_elastomer_deflection_mm > 2 * 1e3 * MODEL.calibrated_deflection_m  # well past x_c, many times
    assert not tangent.verdict.negative_stiffness_reached and np.isinf(tangent.negative_stiffness_onset_m)
    assert np.isinf(tangent.escape_deflection_m)  # the tangent's positive slope: no top of a potential barrier


@pytest.mark.parametrize("rpm, roll", [(450.0, 4.0), (450.0, 10.0), (600.0, 6.0)])
def test_the_kink_at_x_c_needs_no_regularisation(rpm, roll):
    """Verdicts of runs across x_c at the default tolerances and 100 times tighter: the same."""
    default = td.simulate(TANGENT, rpm, roll, revs=60)
    tight = td.simulate(TANGENT, rpm, roll, revs=60, rtol=1e-8, atol=1e-10)
    assert default.verdict.max_elastomer_deflection_mm > 1e3 * MODEL.calibrated_deflection_m
    assert default.verdict.verdict == tight.verdict.verdict
    assert default.verdict.growth_rate_per_s == pytest.approx(tight.verdict.growth_rate_per_s, rel=0.02, abs=0.005)
