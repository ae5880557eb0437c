"""Hermite cubic elements of the rotating blade: textbook matrices, exactness on cubics, and the generated functions."""

import numpy as np
import pytest
import sympy as sp

from groundres.derive import blade, blade_fe
from groundres.runtime import contract, generated

xi, xa, xb = blade.xi, blade_fe.xi_a, blade_fe.xi_b
RNG = np.random.default_rng(20261216)


@pytest.fixture(scope="module")
def element():
    return blade_fe.element_matrices()


def test_mass_and_bending_are_the_textbook_hermite_matrices(element):
    """Consistent mass h/420 [...] and bending 1/h^3 [...] of the Euler-Bernoulli element (e.g. Przemieniecki 1968)."""
    h = xb - xa
    mass = h / 420 * sp.Matrix([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h**2, 13 * h, -3 * h**2],
                                [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h**2, -22 * h, 4 * h**2]])
    bending = 1 / h**3 * sp.Matrix([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h**2, -6 * h, 2 * h**2],
                                    [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h**2, -6 * h, 4 * h**2]])
    assert (element["M"] - mass).applyfunc(sp.cancel) == sp.zeros(4, 4)
    assert (element["K_bending"] - bending).applyfunc(sp.cancel) == sp.zeros(4, 4)
    assert (element["K_softening"] + element["M"]).applyfunc(sp.cancel) == sp.zeros(4, 4)  # -1/2 int v^2 of the kinetic energy


def _hermite(x, a, b):
    """N_i and N_i' of [a, b] at x, typed from the definition (values and slopes at the ends)."""
    h = b - a
    s = (x - a) / h
    N = np.array([1 - 3 * s**2 + 2 * s**3, h * (s - 2 * s**2 + s**3), 3 * s**2 - 2 * s**3, h * (s**3 - s**2)])
    dN = np.array([(-6 * s + 6 * s**2) / h, 1 - 4 * s + 3 * s**2, (6 * s - 6 * s**2) / h, 3 * s**2 - 2 * s])
    return N, dN


def test_centrifugal_matrix_equals_gauss_quadrature_of_the_tension(element):
    """Kc_ij = int 1/2 (1 - xi^2) N_i' N_j' by NumPy Gauss-Legendre on the shape functions: it depends on where the element sits."""
    g, w = np.polynomial.legendre.leggauss(6)
    for a, b in ((0.0, 0.1), (0.1, 0.25), (0.8, 1.0)):
        x = a + (b - a) * (g + 1) / 2
        _, dN = _hermite(x, a, b)
        expected = np.einsum("k,ik,jk->ij", (b - a) / 2 * w * (1 - x**2) / 2, dN, dN)
        got = np.array(element["K_centrifugal"].subs({xa: a, xb: b}), dtype=float)
        assert got == pytest.approx(expected, rel=1e-13, abs=1e-15)


@pytest.mark.parametrize("ends", [(sp.Rational(3, 17), sp.Rational(12, 29)), (sp.Rational(9, 10), sp.Integer(1))])
def test_element_reproduces_the_energies_of_any_cubic_exactly(element, ends):
    """For a cubic v, q = (v(a), v'(a), v(b), v'(b)) gives the integrals of the densities themselves (exact rationals)."""
    a, b = ends
    v = 2 - xi + 3 * xi**2 - 5 * xi**3
    q = sp.Matrix([v.subs(xi, a), v.diff(xi).subs(xi, a), v.subs(xi, b), v.diff(xi).subs(xi, b)])
    integrals = {
        "M": v**2,
        "K_bending": v.diff(xi, 2) ** 2,
        "K_centrifugal": (1 - xi**2) / 2 * v.diff(xi) ** 2,
        "K_softening": -(v**2),
    }
    at = {xa: a, xb: b}
    for name, density in integrals.items():
        assert (q.T * element[name].subs(at) * q)[0] == sp.integrate(density, (xi, a, b)), name
    assert (element["Phi"].subs(at).T * q)[0] == sp.integrate(v, (xi, a, b))
    inside = (a + 2 * b) / 3
    G = blade_fe.shape_values()["G"].subs({**at, xi: inside})
    assert (q.T * G * q)[0] == sp.integrate(v.diff(xi) ** 2, (xi, a, inside))


def test_elastomer_row_gives_the_deformation_and_its_spring_the_energy():
    matrices = blade_fe.elastomer_matrices()
    for v in (3 * xi, xi**2 - 4 * xi**3, sp.sin(xi)):
        at = sp.Matrix([v.subs(xi, blade.xi1), v.subs(xi, blade.xi2), v.diff(xi).subs(xi, blade.xi2)])
        delta = blade.elastomer_deformation(v)
        assert sp.cancel((matrices["Psi"].T * at)[0] - delta) == 0
        assert sp.cancel((at.T * matrices["K"] * at)[0] / 2 - blade.khat * delta**2 / 2) == 0
    assert sp.cancel(blade.elastomer_deformation(3 * xi)) == 0  # a rigid lag rotation does not deform it


def _points(inputs, n=6):
    """``n`` random points: an element inside the blade and ``xi`` in it, ``0 < xi1 < xi2 < 1``, ``khat`` up to 80."""
    rows = []
    for _ in range(n):
        a = RNG.uniform(0, 0.9)
        b = a + RNG.uniform(0.01, 0.1)
        xi1 = RNG.uniform(0.01, 0.3)
        values = {"xi_a": a, "xi_b": b, "xi": RNG.uniform(a, b), "khat": RNG.uniform(0, 80), "xi1": xi1,
                  "xi2": RNG.uniform(xi1 + 0.05, 0.95)}
        rows.append([values[name] for name in inputs])
    return rows


@pytest.mark.parametrize("name, inputs, derived", [
    (contract.BLADE_FE_ELEMENT, contract.BLADE_FE_ELEMENT_INPUTS, blade_fe.element_matrices),
    (contract.BLADE_FE_ELASTOMER, contract.BLADE_FE_ELASTOMER_INPUTS, blade_fe.elastomer_matrices),
    (contract.BLADE_FE_SHAPE, contract.BLADE_FE_SHAPE_INPUTS, blade_fe.shape_values),
])
def test_sympy_matrices_equal_the_generated_functions_at_random_points(name, inputs, derived):
    """The SymPy matrices (exact, evaluated in mpmath) against generated/'s serialized CasADi function and compiled C."""
    outputs = derived()
    symbols = [{"xi_a": xa, "xi_b": xb, "xi": xi, "khat": blade.khat, "xi1": blade.xi1, "xi2": blade.xi2}[n] for n in inputs]
    evaluate = sp.lambdify(symbols, [outputs[k] for k in outputs], modules="mpmath")
    for backend in ("casadi", "c"):
        f = generated.load(name, backend)
        assert f.name_in() == list(inputs) and f.name_out() == list(outputs)
        for point in _points(inputs):
            expected = [np.array(sp.Matrix(e).evalf(30), dtype=float) for e in evaluate(*point)]
            for e, got in zip(expected, f.call(point)):
                assert np.abs(got.full() - e.reshape(got.shape)).max() <= 1e-12 * max(np.abs(e).max(), 1.0), (name, backend)
