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


# --------------------------------------------------------------------------- the tangent law beyond x_c

NUMBERS = {**PARAMS, e.x_c: 2e-3}


def test_tangent_law_is_the_polynomial_within_x_c_and_its_energy_and_describing_functions_too():
    above, below, inner = (branch for branch, _ in e.spring_force(e.x, "tangent").args)
    assert inner == e.spring_force(e.x, "polynomial")
    D = sp.Symbol("D")
    assert e.spring_energy(D, "tangent").args[-1][0] == e.spring_energy(D, "polynomial")
    for variant in e.VARIANTS:
        k_in, k_quad = e.describing_functions(variant, "tangent")
        assert k_in.args[0] == (e.describing_functions(variant)[0], e.X <= e.x_c)
        assert k_quad == e.describing_functions(variant)[1]


def test_tangent_law_is_odd_and_continuous_in_force_and_slope_at_x_c():
    """C1 at +-x_c (symbolic), with the slope the polynomial's there; odd in x."""
    above, below, inner = (branch for branch, _ in e.spring_force(e.x, "tangent").args)
    for outer, edge in ((above, e.x_c), (below, -e.x_c)):
        assert sp.expand(outer.subs(e.x, edge) - inner.subs(e.x, edge)) == 0
        assert sp.expand(outer.diff(e.x).subs(e.x, edge) - inner.diff(e.x).subs(e.x, edge)) == 0
    assert sp.expand(above.diff(e.x, 2)) == 0 and sp.expand(below.diff(e.x, 2)) == 0  # straight lines
    assert sp.expand(above.subs(e.x, -e.x) + below) == 0
    # f_s'(x_c) of the spec's parameters, about 0.82e6 N/m (spec section 5)
    assert float(above.diff(e.x).subs(NUMBERS)) == pytest.approx(8.179e5, rel=1e-4)


def test_tangent_energy_integrates_to_the_force_and_is_even():
    D = sp.Symbol("D", real=True)
    energy = e.spring_energy(D, "tangent")
    force = e.spring_force(D, "tangent")
    for (u, _), (f, _) in zip(energy.args, force.args):
        assert sp.expand(u.diff(D) - f) == 0
    (up, _), (down, _), (inner, _) = energy.args
    assert sp.expand(up.subs(D, e.x_c) - inner.subs(D, e.x_c)) == 0
    assert sp.expand(up.subs(D, -D) - down) == 0


def _quadrature_of_the_law(X, omega=17.3, K7_scale=1.0):
    """``K'``, ``K''`` of the tangent law by adaptive quadrature (SciPy ``quad``), split where the law's branch or sgn changes."""
    from scipy.integrate import quad

    values = {**NUMBERS, e.K7: NUMBERS[e.K7] * K7_scale, e.omega: omega}
    law = sp.lambdify([e.x, e.xdot], e.force(e.x, e.xdot, sgn=sp.sign, extrapolation="tangent").subs(values), "numpy")
    tc = np.arccos(min(2e-3 / X, 1.0))
    breaks = sorted({0.0, tc, np.pi - tc, np.pi, np.pi + tc, 2 * np.pi - tc, 2 * np.pi})

    def component(weight):
        total = 0.0
        for lo, hi in zip(breaks[:-1], breaks[1:]):
            if hi > lo:
                total += quad(lambda t: float(law(X * np.cos(t), -X * omega * np.sin(t))) * weight(t), lo, hi,
                              epsabs=0, epsrel=1e-13, limit=200)[0]
        return total / (np.pi * X)

    return component(np.cos), -component(np.sin)


@pytest.mark.parametrize("X", [1.5e-3, 2e-3, 2.0001e-3, 2.5e-3, 4e-3, 1e-2])
def test_tangent_describing_functions_match_quadrature_of_the_law(X):
    k_in, k_quad = e.describing_functions("exact", "tangent")
    numeric_in, numeric_quad = _quadrature_of_the_law(X)
    values = {**NUMBERS, e.X: X}
    assert float(k_in.subs(values)) == pytest.approx(numeric_in, rel=1e-11)
    assert float(k_quad.subs(values)) == pytest.approx(numeric_quad, rel=1e-11)


@pytest.mark.parametrize("X", [1.5e-3, 2.5e-3, 4e-3])
def test_published_tangent_variant_is_the_exact_one_of_the_law_with_K7_scaled(X):
    """The published K' = exact K' of the polynomial with K7 * 32/35; with the tangent law, of its tangent extension."""
    assert e.published_k7_scale() == sp.Rational(32, 35)
    k_in, _ = e.describing_functions("published", "tangent")
    numeric_in, _ = _quadrature_of_the_law(X, K7_scale=32 / 35)
    assert float(k_in.subs({**NUMBERS, e.X: X})) == pytest.approx(numeric_in, rel=1e-11)


def test_describing_functions_of_both_laws_are_continuous_at_x_c():
    for variant in e.VARIANTS:
        k_in, _ = e.describing_functions(variant, "tangent")
        (inside, _), (beyond, _) = k_in.args
        assert sp.simplify((beyond - inside).subs(e.X, e.x_c)) == 0


def test_unknown_extrapolation_is_rejected():
    with pytest.raises(ValueError, match="extrapolation"):
        e.spring_force(e.x, "quadratic")


# --------------------------------------------------------------------------- generated against SymPy, both pieces

def _both_pieces(rng, n=12):
    """Random deflections, half within x_c and half beyond, on both sides; random parameters and x_c."""
    x_c = rng.uniform(1.5e-3, 2.1e-3, n)
    inside = x_c * rng.uniform(0.05, 0.999, n)
    beyond = x_c * rng.uniform(1.001, 4, n)
    sign = rng.choice([-1.0, 1.0], 2 * n)
    return np.tile(x_c, 2), sign * np.concatenate([inside, beyond])


@pytest.mark.parametrize("backend", ["casadi", "c"])
def test_generated_tangent_law_and_spring_equal_sympy_on_both_pieces(backend):
    from groundres.runtime import contract, generated

    rng = np.random.default_rng(13)
    x_c, x = _both_pieces(rng)
    xdot = rng.uniform(-0.2, 0.2, x.size)
    params = np.array([PARAMS[s] for s in e.symbols_in_order()])
    symbols = [e.x, e.xdot, e.omega, *e.symbols_in_order(), e.x_c]
    force = sp.lambdify(symbols, e.force(extrapolation="tangent"), "mpmath")
    spring = e.spring_force(e.x, "tangent")
    stiffness = sp.lambdify([e.x, *e.symbols_in_order(), e.x_c], spring.diff(e.x), "mpmath")
    law = generated.load(contract.elastomer_force("tangent"), backend)
    jacobian = generated.load(contract.elastomer_spring("tangent"), backend)
    for xi, xdi, xci in zip(x, xdot, x_c):
        assert float(law(xi, xdi, 20.0, params, xci)) == pytest.approx(float(force(xi, xdi, 20.0, *params, xci)), rel=1e-12)
        _, k = jacobian(xi, params, xci)
        assert float(k) == pytest.approx(float(stiffness(xi, *params, xci)), rel=1e-12)


@pytest.mark.parametrize("variant", e.VARIANTS)
def test_generated_tangent_describing_functions_equal_sympy_on_both_pieces(variant):
    import mpmath
    from groundres.runtime import contract, generated

    mpmath.mp.dps = 40
    rng = np.random.default_rng(7)
    x_c, X = _both_pieces(rng)
    X = np.abs(X)
    params = np.array([PARAMS[s] for s in e.symbols_in_order()])
    k_in, k_quad = e.describing_functions(variant, "tangent")
    reference = sp.lambdify([e.X, *e.symbols_in_order(), e.x_c], [k_in, k_quad], "mpmath")
    f = generated.load(contract.describing_function(variant, "tangent"))
    for Xi, xci in zip(X, x_c):
        got = [float(v) for v in f(Xi, params, xci)]
        want = [float(v) for v in reference(mpmath.mpf(Xi), *(mpmath.mpf(p) for p in params), mpmath.mpf(xci))]
        assert got == pytest.approx(want, rel=1e-12)
