"""The elastomeric lag damper: constitutive law, spring energy, describing functions.

Constitutive law (spec section 1), force ``f`` in N for deformation ``x`` in m
and rate ``xdot`` in m/s::

    f = f_s(x) + F sgn(xdot) + (h1/omega) xdot,   f_s(x) = K1 x - K3 x^3 + K5 x^5 - K7 x^7

**Beyond the calibrated deflection** (spec section 5). The polynomial is a fit
to bench data up to ``x_c = calibrated_deflection_m`` (2 mm). Two
extrapolations of the spring part ``f_s`` beyond ``|x| > x_c``
(``EXTRAPOLATIONS``): ``"polynomial"``, the same polynomial everywhere (the
published law), and ``"tangent"``, the tangent of the polynomial at ``x_c``::

    f_s(x) = sgn(x) [f_p(x_c) + f_p'(x_c) (|x| - x_c)]     for |x| > x_c,

with ``f_p`` the polynomial: continuous in force and slope at ``+-x_c``, odd
in ``x``. The Coulomb and hysteretic parts do not change.

**Describing functions.** For harmonic motion ``x = X cos(theta)``,
``theta = omega t``, harmonic balance keeps the first Fourier components of ``f``::

    f ~ K'(X) x + (K''(X)/omega) xdot
    K'(X)  = 1/(pi X) int_0^{2 pi} f cos(theta) dtheta
    K''(X) = -1/(pi X) int_0^{2 pi} f sin(theta) dtheta

Both integrals are done here by SymPy, piece by piece of the cycle (the rate's
sign; with the tangent law also the law's branch, which changes at
``theta_c = arccos(x_c/X)``). The polynomial law gives
``K' = K1 - 3/4 K3 X^2 + 5/8 K5 X^4 - 35/64 K7 X^6`` and
``K'' = 4 F/(pi X) + h1``. The tangent law has the same ``K'`` for
``X <= x_c`` and beyond it a closed form in ``arccos(x_c/X)`` and
``sqrt(X^2 - x_c^2)``; its ``K''`` is the same as the polynomial's (a spring
that is a single-valued function of ``x`` does no work over a cycle).

**Variants.** The published source prints ``1/2`` for the ``K7`` coefficient
(and identified the parameters with that form); the variant ``"published"``
reproduces it, the default ``"exact"`` is harmonic balance. The published
``K'`` is the exact one of the polynomial with ``K7`` scaled by
``(1/2)/(35/64) = 32/35`` (:func:`published_k7_scale`): the law whose exact
describing function is the curve the source fitted. The published variant of
the tangent law is therefore the exact describing function of the tangent
extension of that scaled polynomial: the published ``K'`` below ``x_c``,
continuous at ``x_c``. Its tangent is not the one of the law with the given
``K7`` (at 2 mm the slopes are 2.04 and 0.82 MN/m: the slope is a near
cancellation of the four terms), which is the law a time-domain run simulates.
"""

from functools import lru_cache

import sympy as sp

from ..runtime.contract import DESCRIBING_VARIANTS as VARIANTS
from ..runtime.contract import ELASTOMER_PARAMETERS as PARAMETERS
from ..runtime.contract import EXTRAPOLATIONS

K1, K3, K5, K7, F, h1 = sp.symbols(PARAMETERS, positive=True)
x, xdot = sp.symbols("x xdot", real=True)
X, omega, theta = sp.symbols("X omega theta", positive=True)
#: The calibrated deflection ``x_c`` (m), where the tangent law leaves the polynomial.
x_c = sp.Symbol("x_c", positive=True)
#: The phase ``theta_c = arccos(x_c/X)`` where ``x = X cos(theta)`` crosses ``x_c``.
theta_c = sp.Symbol("theta_c", positive=True)


def symbols_in_order():
    """The parameter symbols in the order of ``PARAMETERS``."""
    return (K1, K3, K5, K7, F, h1)


def _check_extrapolation(extrapolation):
    if extrapolation not in EXTRAPOLATIONS:
        raise ValueError(f"extrapolation must be one of {EXTRAPOLATIONS}, got {extrapolation!r}")


def polynomial_spring_force(x=x):
    """The fitted polynomial ``f_p(x) = K1 x - K3 x^3 + K5 x^5 - K7 x^7`` (N)."""
    return K1 * x - K3 * x**3 + K5 * x**5 - K7 * x**7


def _tangent_branches(x=x):
    """The tangent law's branches ``(x > x_c, x < -x_c, |x| <= x_c)`` as expressions in ``x``.

    ``f_p(x_c) + f_p'(x_c) (x - x_c)`` and ``-f_p(x_c) + f_p'(x_c) (x + x_c)``
    (``sgn(x) [f_p(x_c) + f_p'(x_c) (|x| - x_c)]`` on each side), and ``f_p(x)``.
    """
    s = sp.Dummy("s")
    at = polynomial_spring_force(s).subs(s, x_c)
    slope = polynomial_spring_force(s).diff(s).subs(s, x_c)
    return at + slope * (x - x_c), -at + slope * (x + x_c), polynomial_spring_force(x)


def spring_force(x=x, extrapolation="polynomial"):
    """Static part of the law ``f_s(x)`` (N) with the given extrapolation beyond ``x_c``.

    ``"polynomial"``: ``K1 x - K3 x^3 + K5 x^5 - K7 x^7``; ``"tangent"``: a
    ``Piecewise`` of the three branches of :func:`_tangent_branches`.
    The parameters are the module's symbols; a caller working in other units
    (the nondimensional ``khat, alpha3, ...`` of the blade) replaces them with
    ``xreplace``, ``x_c`` included. Setting ``K5`` or ``K7`` to zero there
    truncates the polynomial and takes the tangent of the truncated one.
    """
    _check_extrapolation(extrapolation)
    if extrapolation == "polynomial":
        return polynomial_spring_force(x)
    above, below, inner = _tangent_branches(x)
    return sp.Piecewise((above, x > x_c), (below, x < -x_c), (inner, True))


def force(x=x, xdot=xdot, sgn=sp.sign, extrapolation="polynomial"):
    """The full law ``f(x, xdot)`` (N); ``sgn`` may be replaced by a regularisation.

    With the tangent law a ``Piecewise`` whose branches are the whole law on each
    piece: within ``x_c`` it is the polynomial law's expression itself.
    """
    rest = F * sgn(xdot) + h1 / omega * xdot
    spring = spring_force(x, extrapolation)
    if isinstance(spring, sp.Piecewise):
        return sp.Piecewise(*((branch + rest, condition) for branch, condition in spring.args))
    return spring + rest


def spring_energy(D, extrapolation="polynomial"):
    """Spring energy ``U(D) = int_0^D f_s dx`` (J) of :func:`spring_force`.

    Polynomial: ``1/2 K1 D^2 - 1/4 K3 D^4 + 1/6 K5 D^6 - 1/8 K7 D^8``.
    Tangent: the polynomial's for ``|D| <= x_c``; beyond,
    ``U_p(x_c) + int_{+-x_c}^D`` of the tangent branch (a ``Piecewise``, even
    in ``D``, twice continuously differentiable). This is the function the
    time-domain derivation calls per blade with ``D = L Psi_1 z_k``, in its
    own units by ``xreplace`` as for :func:`spring_force`.
    """
    _check_extrapolation(extrapolation)
    s = sp.Dummy("s")
    polynomial = sp.integrate(polynomial_spring_force(s), (s, 0, D))
    if extrapolation == "polynomial":
        return polynomial
    above, below, _ = _tangent_branches(s)
    at_edge = polynomial.subs(D, x_c)  # U_p is even: also U_p(-x_c)
    return sp.Piecewise(
        (at_edge + sp.integrate(above, (s, x_c, D)), D > x_c),
        (at_edge + sp.integrate(below, (s, -x_c, D)), D < -x_c),
        (polynomial, True),
    )


def _cycle(extrapolation):
    """One cycle of ``x = X cos(theta)`` in pieces ``(theta_lo, theta_hi, spring branch in x, sgn(xdot))``.

    ``xdot = -X omega sin(theta)`` is negative on ``(0, pi)`` and positive on
    ``(pi, 2 pi)``. With the tangent law (and ``X > x_c``) the spring's branch
    also changes where ``|x| = x_c``: at ``theta_c``, ``pi - theta_c``,
    ``pi + theta_c`` and ``2 pi - theta_c``.
    """
    if extrapolation == "polynomial":
        f_p = polynomial_spring_force(x)
        return [(0, sp.pi, f_p, -1), (sp.pi, 2 * sp.pi, f_p, 1)]
    above, below, inner = _tangent_branches(x)
    pi, tc = sp.pi, theta_c
    return [
        (0, tc, above, -1), (tc, pi - tc, inner, -1), (pi - tc, pi, below, -1),
        (pi, pi + tc, below, 1), (pi + tc, 2 * pi - tc, inner, 1), (2 * pi - tc, 2 * pi, above, 1),
    ]


def _harmonic_balance(extrapolation):
    """``(K', K'')`` of the exact harmonic balance over :func:`_cycle`, ``theta_c`` left as a symbol."""
    motion = {x: X * sp.cos(theta), xdot: -X * omega * sp.sin(theta)}
    k_in = 0
    k_quad = 0
    for lo, hi, spring, sign_of_rate in _cycle(extrapolation):
        f = (spring + F * sign_of_rate + h1 / omega * xdot).subs(motion)
        k_in += sp.integrate(sp.expand(f * sp.cos(theta)), (theta, lo, hi))
        k_quad -= sp.integrate(sp.expand(f * sp.sin(theta)), (theta, lo, hi))
    return k_in / (sp.pi * X), k_quad / (sp.pi * X)


#: The ``K7`` coefficient of ``K'`` as the published source prints it (data of the source).
PUBLISHED_C7 = sp.Rational(1, 2)


def published_k7_scale():
    """``PUBLISHED_C7 / c7`` with the harmonic-balance ``c7`` of the polynomial (``32/35``).

    The published ``K'`` is the exact ``K'`` with ``K7`` scaled by this.
    """
    k_in, _ = _harmonic_balance("polynomial")
    return PUBLISHED_C7 / -sp.expand(sp.simplify(k_in)).coeff(K7).coeff(X, 6)


@lru_cache(maxsize=None)
def describing_functions(variant="exact", extrapolation="polynomial"):
    """In-phase and quadrature stiffness ``(K'(X), K''(X))`` in N/m.

    Harmonic balance of ``force`` over one cycle of ``x = X cos(theta)``
    (:func:`_cycle`): on each piece ``sgn(xdot)`` is -1 or +1 and the spring
    one branch of its law. With ``extrapolation="tangent"`` the result is a
    ``Piecewise`` in ``X``: the polynomial's for ``X <= x_c`` and, beyond,
    the split integrals with ``theta_c = arccos(x_c/X)``.

    ``variant="published"`` is the exact result with ``K7`` scaled by
    :func:`published_k7_scale` (for the polynomial: the source's ``c7 = 1/2``).
    """
    if variant not in VARIANTS:
        raise ValueError(f"elastomer variant must be one of {VARIANTS}, got {variant!r}")
    _check_extrapolation(extrapolation)
    k_in, k_quad = (sp.expand(sp.simplify(k)) for k in _harmonic_balance("polynomial"))
    if extrapolation == "tangent":
        beyond_in, beyond_quad = (sp.simplify(sp.expand(k.subs(theta_c, sp.acos(x_c / X)))) for k in _harmonic_balance("tangent"))
        if sp.simplify(beyond_quad - k_quad) != 0:
            raise ArithmeticError(f"the tangent law changed K'': {beyond_quad} against {k_quad}")
        k_in = sp.Piecewise((k_in, X <= x_c), (beyond_in, True))
    if variant == "published":
        k_in = sp.expand(k_in.xreplace({K7: published_k7_scale() * K7}))
    return k_in, k_quad


def harmonic_balance_coefficients(variant="exact"):
    """The coefficients ``(c3, c5, c7)`` of ``K' = K1 - c3 K3 X^2 + c5 K5 X^4 - c7 K7 X^6``."""
    k_in, _ = describing_functions(variant)
    return (
        -k_in.coeff(K3).coeff(X, 2),
        k_in.coeff(K5).coeff(X, 4),
        -k_in.coeff(K7).coeff(X, 6),
    )
