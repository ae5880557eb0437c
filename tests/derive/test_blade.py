"""Rayleigh-Ritz of the rotating blade against exact beam results."""

import numpy as np
import pytest
import sympy as sp
from scipy.linalg import eigh
from scipy.optimize import brentq

from groundres.derive import blade


@pytest.fixture(scope="module")
def ritz():
    return blade.ritz_matrices(blade.N_MAX)


def numeric(matrix, **values):
    subs = {getattr(blade, k): v for k, v in values.items()}
    return np.array(matrix.subs(subs), dtype=float)


def test_energy_expansion_gives_centrifugal_stiffening_and_rotational_softening():
    l2, v = blade.quadratic_lagrangian_density()
    v_xi, v_t = v.diff(blade.xi), v.diff(blade.tau)
    expected = v_t**2 / 2 + v**2 / 2 - (1 - blade.xi**2) / 4 * v_xi**2 - blade.alpha / 2 * v.diff(blade.xi, 2) ** 2
    assert sp.expand(l2 - expected) == 0


def test_cantilever_functions_are_orthonormal(ritz):
    assert np.abs(numeric(ritz["M"]) - np.eye(blade.N_MAX)).max() < 1e-12


def test_non_rotating_frequencies_equal_exact_cantilever_values(ritz):
    """Bending alone (alpha = 1, no rotation terms): omega_j^2 = beta_j^4 with cos(b) cosh(b) = -1."""
    K = numeric(ritz["K"], alpha=1, khat=0, xi1=0.1, xi2=0.25) - numeric(ritz["K"], alpha=0, khat=0, xi1=0.1, xi2=0.25)
    omega_sq = eigh(K, numeric(ritz["M"]), eigvals_only=True)
    exact = [brentq(lambda b: np.cos(b) * np.cosh(b) + 1, (j - 0.5) * np.pi - 1, (j - 0.5) * np.pi + 1) for j in range(1, 9)]
    assert omega_sq[:8] == pytest.approx(np.array(exact) ** 4, rel=1e-10)


def test_rotating_blade_follows_southwell(ritz):
    """omega^2 = omega_0^2 + (K_s - 1) Omega^2 per rev^2: lag = flap Southwell coefficient minus 1.

    For a uniform cantilever the first flap Southwell coefficient is 1.193
    (the Rayleigh quotient of the non-rotating mode, exact as Omega -> 0);
    at finite speed the rotating mode adapts and the coefficient falls
    slightly, while omega^2 stays close to linear in Omega^2.
    """
    M = numeric(ritz["M"])
    rest = numeric(ritz["K"], alpha=0, khat=0, xi1=0.1, xi2=0.25)
    bending = numeric(ritz["K"], alpha=1, khat=0, xi1=0.1, xi2=0.25) - rest
    beta1_4 = bending[0, 0]
    coefficients = []
    for alpha in (1e4, 1e3, 1.0, 0.1, 0.0301):
        w_sq = eigh(alpha * bending + rest, M, eigvals_only=True)[0]
        coefficients.append(w_sq - alpha * beta1_4 + 1)
    assert coefficients[0] == pytest.approx(1.193, abs=1e-3)
    assert np.all(np.diff(coefficients) < 0)
    assert coefficients[-1] == pytest.approx(1.193, rel=0.03)


def test_ritz_frequency_converges_from_above(ritz):
    """Rayleigh-Ritz bounds each frequency from above: adding functions can only lower it."""
    values = dict(alpha=0.0301, khat=38.8, xi1=0.1, xi2=0.25)
    K, M = numeric(ritz["K"], **values), numeric(ritz["M"])
    first = [np.sqrt(eigh(K[:n, :n], M[:n, :n], eigvals_only=True)[0]) for n in range(1, blade.N_MAX + 1)]
    assert np.all(np.diff(first) <= 1e-12)
    assert first[-2] - first[-1] < 1e-3 * first[-1]


def test_elastomer_deformation_of_a_rigid_lag_rotation_vanishes():
    """A rigid rotation v = c xi carries the torque tube with it: no deformation."""
    assert sp.simplify(blade.elastomer_deformation(3 * blade.xi)) == 0
    assert sp.simplify(blade.elastomer_deformation(blade.xi**2) - (blade.xi2 - blade.xi1) ** 2 * -1) == 0


@pytest.mark.parametrize("order", [7, 5])
def test_the_nondimensional_tangent_energy_is_the_dimensional_law_over_m_omega2_l3(order):
    """Two routes: the dimensional ``elastomer.spring_energy(D, "tangent")`` with ``K1 = khat m Omega^2 L``, ...,
    ``x_c = L xhat_c``, ``D = L Delta``, over ``m Omega^2 L^3``, against the blade's nondimensional energy; within
    ``xhat_c`` it is the polynomial's energy exactly."""
    from groundres.derive import elastomer

    delta = sp.Symbol("Delta", real=True)
    tangent = blade.elastomer_spring_energy(delta, order, "tangent")
    m, Omega, L = 9.7, 30.0, 6.6
    numbers = {blade.khat: 0.8, blade.alpha3: 1.1e4, blade.alpha5: 3.0e7, blade.alpha7: 2.0e10 if order == 7 else 0.0, blade.xhat_c: 3e-4}
    dimensional = elastomer.spring_energy(elastomer.x, "tangent").subs({
        elastomer.K1: numbers[blade.khat] * m * Omega**2 * L, elastomer.K3: numbers[blade.alpha3] * m * Omega**2 / L,
        elastomer.K5: numbers[blade.alpha5] * m * Omega**2 / L**3, elastomer.K7: numbers[blade.alpha7] * m * Omega**2 / L**5,
        elastomer.x_c: numbers[blade.xhat_c] * L,
    })
    for value in (-9e-4, -3.5e-4, -1e-4, 2e-4, 3.2e-4, 8e-4):
        expected = float(dimensional.subs(elastomer.x, L * value)) / (m * Omega**2 * L**3)
        assert float(tangent.subs(numbers).subs(delta, value)) == pytest.approx(expected, rel=1e-12)
    (pieces,) = tangent.atoms(sp.Piecewise)
    inner = tangent.xreplace({pieces: pieces.args[-1][0]})  # the |Delta| <= xhat_c piece
    assert sp.expand(inner - blade.elastomer_spring_energy(delta, order)) == 0
