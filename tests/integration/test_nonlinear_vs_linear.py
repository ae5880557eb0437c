"""Derive -> generate -> run: the nonlinear time domain against the linear eigenanalysis.

The eigenanalysis (``runtime.eigen``) computes the blade mode with the
equivalent stiffness ``K_eq(X)`` and the damping ``C_eq = K''(X)/omega_e``;
the time domain's nonlinear law uses the small-amplitude mode (``K1``). For a
like-for-like comparison both must describe the same linear system:

- the *linear* elastomer at the reference amplitude ``X`` computes its mode
  at ``K_eq(X)`` too, so with linear kinematics the run is exactly the
  eigenanalysis's system, and the decay/growth rate fitted to the roll peaks
  must be the ``sigma`` of the dominant (least stable) mode;
- the *nonlinear* law without its Coulomb element (``F = 0``), disturbed by a
  vanishing amplitude, is linear with ``K1`` and ``h1/omega_e``: the
  eigenanalysis at ``X -> 0`` (``K' -> K1``, ``K'' = h1`` when ``F = 0``).
  With the full nonlinear kinematics this also checks their linearisation.

The last test evaluates the generated mass matrix and forcing against the
SymPy expressions they were emitted from.
"""

import numpy as np
import pytest
import sympy as sp

from groundres.runtime import generated, timedomain as td
from groundres.runtime.contract import time_function
from groundres.runtime.eigen import eigen_sweep
from groundres.runtime.parameters import Model

MODEL = Model(zeta_roll=0.082, zeta_pitch=0.0529)
TIGHT = {"rtol": 1e-8, "atol": 1e-13}


def dominant_sigma(model, rpm):
    frame = eigen_sweep(model, [float(rpm)])
    return frame["sigma_per_s"].max()


@pytest.mark.parametrize("rpm", [450.0, 525.0, 600.0])
def test_linear_elastomer_growth_rate_equals_the_eigenvalue(rpm):
    result = td.simulate(MODEL, rpm, 1e-3, revs=100, elastomer="linear", kinematics="linear", **TIGHT)
    assert result.status == 0
    sigma = dominant_sigma(MODEL, rpm)
    assert result.verdict.growth_rate_per_s == pytest.approx(sigma, rel=0.02)
    assert result.verdict.verdict == ("unstable" if sigma > 0 else "stable")


@pytest.mark.parametrize("kinematics", ["linear", "nonlinear"])
@pytest.mark.parametrize("rpm", [450.0, 600.0])
def test_nonlinear_law_at_vanishing_amplitude_is_the_eigenanalysis_at_zero_amplitude(rpm, kinematics):
    no_friction = MODEL.replace(F=0.0)
    result = td.simulate(no_friction, rpm, 1e-4, revs=100, kinematics=kinematics, **TIGHT)
    assert result.status == 0
    sigma = dominant_sigma(no_friction.replace(amplitude=1e-9), rpm)
    assert result.verdict.growth_rate_per_s == pytest.approx(sigma, rel=0.02)


def test_generated_mass_and_forcing_equal_the_sympy_expressions():
    from groundres.derive import nonlinear

    N = generated.settings()["blades"]
    M, F, _ = nonlinear.mass_and_forcing(N, "nonlinear", "nonlinear")
    q, qd, _ = nonlinear.state_symbols(N)
    parameters = nonlinear.parameter_symbols(N)
    tau = sp.Symbol("tau", real=True)
    args = [tau, *q, *qd, *parameters]
    mass_np = sp.lambdify(args, M, "numpy")
    forcing_np = sp.lambdify(args, F, "numpy")
    system = td.time_domain_system(MODEL, 520.0)
    mass = generated.load(time_function("nonlinear", "nonlinear", "mass"))
    forcing = generated.load(time_function("nonlinear", "nonlinear", "forcing"))
    rng = np.random.default_rng(3)
    for _ in range(5):
        t = rng.uniform(0, 2 * np.pi)
        x = rng.normal(scale=0.01, size=2 * (N + 2))
        values = [t, *x, *system.p]
        np.testing.assert_allclose(np.asarray(mass(t, x[: N + 2], system.p)), mass_np(*values), rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(
            np.asarray(forcing(t, x[: N + 2], x[N + 2 :], system.p)).ravel(), np.ravel(forcing_np(*values)), rtol=1e-10, atol=1e-14
        )
