"""The rotating blade in lag by finite elements: Hermite cubic beam elements.

Nondimensional as ``derive/blade.py`` (spec section 2): ``xi = x/L``,
``tau = Omega t``, ``v = vbar/L``, energies over ``m Omega^2 L^3``.

An element spans ``xi_a <= xi <= xi_b`` (length ``h = xi_b - xi_a``). Its
deflection is the cubic that takes the values and slopes of its two nodes,
``v = sum_i q_i N_i(xi)`` on the local degrees of freedom
``q = (v(xi_a), v'(xi_a), v(xi_b), v'(xi_b))`` (``contract.BLADE_FE_NODE_DOFS``
at each node; the slope is ``dv/dxi``, not scaled by ``h``). With
``s = (xi - xi_a)/h``::

    N_1 = 1 - 3 s^2 + 2 s^3,        N_2 = h (s - 2 s^2 + s^3),
    N_3 = 3 s^2 - 2 s^3,            N_4 = h (s^3 - s^2).

Adjacent elements share a node's value and slope, so the assembled
deflection has a continuous slope (``C^1``): the bending energy is finite.

The element matrices are the Rayleigh-Ritz matrices of ``blade.py`` on these
four functions, integrated exactly (polynomials) over the element, from the
same integrands (``blade.bilinear_integrands``, the quadratic Lagrangian with
the foreshortening integrated by parts)::

    M_ij      = int_{xi_a}^{xi_b} N_i N_j dxi                          (kinetic energy)
    Kb_ij     = int_{xi_a}^{xi_b} N_i'' N_j'' dxi                      (bending, times alpha)
    Kc_ij     = int_{xi_a}^{xi_b} 1/2 (1 - xi^2) N_i' N_j' dxi         (centrifugal stiffening)
    Ks_ij     = -int_{xi_a}^{xi_b} N_i N_j dxi                         (rotational softening)
    Phi_i     = int_{xi_a}^{xi_b} N_i dxi

The centrifugal tension ``1/2 (1 - xi^2)`` is that of the whole blade outboard
of ``xi``, so ``Kc`` depends on where the element sits, not only on its length.

The elastomer acts at two points: its deformation
``Delta = v(xi2) - (xi2 - xi1) v'(xi2) - v(xi1)`` (``blade.elastomer_deformation``)
is exact on the nodal degrees of freedom when ``xi1`` and ``xi2`` are nodes:
``Delta = Psi . (v(xi1), v(xi2), v'(xi2))``. Its linear spring energy
``1/2 khat Delta^2`` (``blade.elastomer_spring_energy``) gives the stiffness
``K_e = d^2 U / dq dq`` on those three degrees of freedom.

Everything here is exact rational arithmetic: no quadrature, no floats, so
the emitted code is the same on every machine.
"""

from functools import lru_cache

import sympy as sp

from ..runtime import contract
from . import blade
from .blade import xi
from .to_casadi import function
xi_a, xi_b = sp.symbols("xi_a xi_b", real=True)
#: The element's length and local coordinate, ``h = xi_b - xi_a``, ``s = (xi - xi_a)/h``: the
#: matrices are derived in them and emitted with ``h`` as one subexpression, so that the
#: generated code never subtracts nearly equal numbers (``xi_b^3 - xi_a^3`` of a short element).
h, s = sp.symbols("h s", positive=True)


def hermite_cubics(local=s, length=h):
    """The four Hermite cubics ``N_1 .. N_4`` in the local coordinate ``s = (xi - xi_a)/h``.

    ``N_1``, ``N_3`` take the value 1 at ``xi_a``, ``xi_b`` (slope 0 at both
    ends), ``N_2``, ``N_4`` the slope ``dN/dxi = 1`` at ``xi_a``, ``xi_b``
    (value 0 at both ends); see the module docstring.
    """
    return [1 - 3 * local**2 + 2 * local**3, length * (local - 2 * local**2 + local**3),
            3 * local**2 - 2 * local**3, length * (local**3 - local**2)]


def _in_xi(expr):
    """An expression of ``s``, ``h`` (and ``xi_a``) in terms of the element's ends and ``xi``."""
    return expr.subs(s, (xi - xi_a) / h).subs(h, xi_b - xi_a)


def _split_stiffness(k_ab, phi_a, phi_b):
    """``k_ab`` of ``blade.bilinear_integrands`` as its bending, centrifugal and softening integrands.

    Bending: the coefficient of ``alpha``; centrifugal: the terms in the
    slopes ``phi_a' phi_b'``; softening: the rest, which must hold no
    derivative.
    """
    bending = k_ab.coeff(blade.alpha)
    rest = sp.expand(k_ab - blade.alpha * bending)
    slopes = phi_a.diff(xi) * phi_b.diff(xi)
    centrifugal = sp.expand(rest.coeff(slopes) * slopes)
    softening = sp.expand(rest - centrifugal)
    if bending.has(blade.alpha) or softening.has(sp.Derivative) or centrifugal.has(blade.alpha):
        raise ArithmeticError(f"the blade's stiffness integrand does not split into bending, centrifugal and softening: {k_ab}")
    return bending, centrifugal, softening


def _over_element(density):
    """``int_{xi_a}^{xi_b} density dxi`` for a density in ``xi``: ``h int_0^1 density(xi_a + h s) ds``, in ``xi_a``, ``h``."""
    return sp.expand(sp.integrate(sp.expand(density.subs(xi, xi_a + h * s) * h), (s, 0, 1)))


def _integrate_pair(integrand, phi_a, phi_b, shapes):
    """``int_{xi_a}^{xi_b} integrand(N_i, N_j) dxi`` for every pair of ``shapes`` (functions of ``xi``), exactly."""
    return sp.Matrix([[_over_element(integrand.subs({phi_a: f, phi_b: g}).doit()) for g in shapes] for f in shapes])


@lru_cache(maxsize=None)
def element_matrices():
    """Mass, bending, centrifugal and softening matrices and ``int N_i`` of the element ``[xi_a, xi_b]``.

    Returns
    -------
    dict
        SymPy matrices in ``xi_a``, ``xi_b`` keyed by
        ``contract.BLADE_FE_ELEMENT_OUTPUTS``: ``M``, ``K_bending`` (the
        coefficient of ``alpha``), ``K_centrifugal``, ``K_softening`` (4 x 4)
        and ``Phi`` (4 x 1), on ``q = (v(xi_a), v'(xi_a), v(xi_b), v'(xi_b))``.
    """
    m_ab, k_ab, phi_a, phi_b = blade.bilinear_integrands()
    bending, centrifugal, softening = _split_stiffness(k_ab, phi_a, phi_b)
    shapes = [f.subs(s, (xi - xi_a) / h) for f in hermite_cubics()]
    integrals = {
        "M": _integrate_pair(m_ab, phi_a, phi_b, shapes),
        "K_bending": _integrate_pair(bending, phi_a, phi_b, shapes),
        "K_centrifugal": _integrate_pair(centrifugal, phi_a, phi_b, shapes),
        "K_softening": _integrate_pair(softening, phi_a, phi_b, shapes),
        "Phi": sp.Matrix([_over_element(f) for f in shapes]),
    }
    return {name: integrals[name].subs(h, xi_b - xi_a) for name in contract.BLADE_FE_ELEMENT_OUTPUTS}


@lru_cache(maxsize=None)
def elastomer_matrices():
    """The elastomer's deformation row and stiffness on the nodal degrees of freedom ``(v(xi1), v(xi2), v'(xi2))``.

    ``Delta = blade.elastomer_deformation(v)`` for a generic ``v``, its point
    values replaced by the nodal unknowns (exact: ``xi1`` and ``xi2`` are
    nodes); the stiffness is the Hessian of the linear spring energy
    ``blade.elastomer_spring_energy(Delta, order=1)``.

    Returns
    -------
    dict
        ``Psi`` (3 x 1, in ``xi1``, ``xi2``) and ``K`` (3 x 3, in ``khat``,
        ``xi1``, ``xi2``), keyed by ``contract.BLADE_FE_ELASTOMER_OUTPUTS``.
    """
    v = sp.Function("v")(xi)
    dofs = sp.symbols("v1 v2 dv2", real=True)
    at_nodes = {v.diff(xi).subs(xi, blade.xi2): dofs[2], v.subs(xi, blade.xi2): dofs[1], v.subs(xi, blade.xi1): dofs[0]}
    delta = blade.elastomer_deformation(v).xreplace(at_nodes)
    if delta.has(v.func):
        raise ArithmeticError(f"the elastomer deformation is not a function of the nodal values alone: {delta}")
    energy = blade.elastomer_spring_energy(delta, order=1)
    matrices = {"Psi": sp.Matrix([sp.expand(delta.diff(q)) for q in dofs]), "K": sp.hessian(energy, dofs).applyfunc(sp.factor)}
    return {name: matrices[name] for name in contract.BLADE_FE_ELASTOMER_OUTPUTS}


@lru_cache(maxsize=None)
def shape_values():
    """``N_i``, ``N_i'``, ``N_i''`` at ``xi`` in the element ``[xi_a, xi_b]`` and ``G_ij = int_{xi_a}^{xi} N_i' N_j' ds``.

    ``G`` gives the foreshortening integral exactly: for the element's
    degrees of freedom ``q``, ``int_{xi_a}^{xi} v'^2 = q^T G q``.

    Returns
    -------
    dict
        SymPy matrices in ``xi_a``, ``xi_b``, ``xi`` keyed by
        ``contract.BLADE_FE_SHAPE_OUTPUTS``: ``N``, ``dN``, ``ddN`` (4 x 1)
        and ``G`` (4 x 4).
    """
    shapes = hermite_cubics()
    slopes = [f.diff(s) / h for f in shapes]  # d/dxi = (1/h) d/ds
    t = sp.Symbol("t", positive=True)
    # int_{xi_a}^{xi} N_i' N_j' = h int_0^s N_i'(t) N_j'(t) dt
    G = sp.Matrix([[sp.expand(h * sp.integrate((f * g).subs(s, t), (t, 0, s))) for g in slopes] for f in slopes])
    values = {
        "N": sp.Matrix(shapes),
        "dN": sp.Matrix([sp.expand(f) for f in slopes]),
        "ddN": sp.Matrix([sp.expand(f.diff(s) / h) for f in slopes]),
        "G": G,
    }
    return {name: _in_xi(values[name]) for name in contract.BLADE_FE_SHAPE_OUTPUTS}


_INPUTS = {"xi_a": xi_a, "xi_b": xi_b, "xi": xi, "khat": blade.khat, "xi1": blade.xi1, "xi2": blade.xi2}


def functions(settings):
    """The finite-element blade's element, elastomer and shape functions, with a docstring each."""
    del settings  # one element serves every mesh
    made = (
        (contract.BLADE_FE_ELEMENT, contract.BLADE_FE_ELEMENT_INPUTS, element_matrices(),
         "Hermite cubic element [xi_a, xi_b] of the rotating blade on q = (v(xi_a), v'(xi_a), v(xi_b), v'(xi_b)): "
         "mass M, bending K_bending (times alpha), centrifugal stiffening K_centrifugal, rotational softening "
         "K_softening, Phi_i = int N_i."),
        (contract.BLADE_FE_ELASTOMER, contract.BLADE_FE_ELASTOMER_INPUTS, elastomer_matrices(),
         "Elastomer on the nodal unknowns (v(xi1), v(xi2), v'(xi2)): deformation Delta = Psi . q and spring "
         "stiffness K = khat Psi Psi^T."),
        (contract.BLADE_FE_SHAPE, contract.BLADE_FE_SHAPE_INPUTS, shape_values(),
         "Hermite cubics N_i of the element [xi_a, xi_b] and their first two derivatives at xi, and "
         "G_ij = int_{xi_a}^{xi} N_i' N_j' (the foreshortening integral)."),
    )
    return [
        (function(name, [(n, [_INPUTS[n]]) for n in inputs], [(n, outputs[n]) for n in outputs]), doc)
        for name, inputs, outputs, doc in made
    ]
