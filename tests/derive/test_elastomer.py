"""The describing functions against Fourier components of the force, computed numerically."""

import numpy as np
import pytest
import sympy as sp

from groundres.derive import elastomer as e

PARAMS = {e.K1: 2.6739e6, e.K3: 1.3152e12, e.K5: 3.5195e17, e.K7: 3.17625e22, e.F: 4.7973e2, e.h1: 4.5691e5}


def fourier_stiffnesses(X, omega, points=20000):
    """K' and K'' from the first Fourier components of f over one cycle of x = X cos(theta)."""
    theta = (np.arange(points) + 0.5) * 2 * np.pi / points  # midpoint rule: spectral for periodic f
    x = X * np.cos(theta)
    xdot = -X * omega * np.sin(theta)
    k1, k3, k5, k7, F, h1 = (PARAMS[s] for s in e.symbols_in_order())
    f = k1 * x - k3 * x**3 + k5 * x**5 - k7 * x**7 + F * np.sign(xdot) + h1 / omega * xdot
    k_in = np.mean(f * np.cos(theta)) * 2 / X
    k_quad = -np.mean(f * np.sin(theta)) * 2 / X
    return k_in, k_quad


@pytest.mark.parametrize("X", [2e-4, 1e-3, 1.5e-3, 2.5e-3])
def test_exact_describing_functions_match_numerical_fourier_components(X):
    k_in, k_quad = e.describing_functions("exact")
    omega = 17.3
    numeric_in, numeric_quad = fourier_stiffnesses(X, omega)
    assert float(k_in.subs(PARAMS).subs(e.X, X)) == pytest.approx(numeric_in, rel=1e-9)
    # The Coulomb term's sign jump limits the midpoint rule to O(1/points).
    assert float(k_quad.subs(PARAMS).subs(e.X, X)) == pytest.approx(numeric_quad, rel=1e-6)


def test_harmonic_balance_coefficients_and_published_variant():
    assert e.harmonic_balance_coefficients("exact") == (sp.Rational(3, 4), sp.Rational(5, 8), sp.Rational(35, 64))
    assert e.harmonic_balance_coefficients("published") == (sp.Rational(3, 4), sp.Rational(5, 8), sp.Rational(1, 2))
    exact, _ = e.describing_functions("exact")
    published, _ = e.describing_functions("published")
    assert sp.simplify(published - exact - (sp.Rational(35, 64) - sp.Rational(1, 2)) * e.K7 * e.X**6) == 0


def test_unknown_variant_is_rejected():
    with pytest.raises(ValueError, match="variant"):
        e.describing_functions("nonsense")


def test_spring_energy_is_the_integral_of_the_spring_force():
    D = sp.Symbol("D")
    assert sp.expand(e.spring_energy(D).diff(D) - e.spring_force(D)) == 0
