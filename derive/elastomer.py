"""The elastomeric lag damper: constitutive law, spring energy, describing functions.

Constitutive law (spec section 1), force ``f`` in N for deformation ``x`` in m
and rate ``xdot`` in m/s::

    f = K1 x - K3 x^3 + K5 x^5 - K7 x^7 + F sgn(xdot) + (h1/omega) xdot

For harmonic motion ``x = X cos(theta)``, ``theta = omega t``, harmonic balance
keeps the first Fourier components of ``f``::

    f ~ K'(X) x + (K''(X)/omega) xdot
    K'(X)  = 1/(pi X) int_0^{2 pi} f cos(theta) dtheta
    K''(X) = -1/(pi X) int_0^{2 pi} f sin(theta) dtheta

Both integrals are done here by SymPy. The result is
``K' = K1 - 3/4 K3 X^2 + 5/8 K5 X^4 - 35/64 K7 X^6`` and
``K'' = 4 F/(pi X) + h1``. The published source prints ``1/2`` for the ``K7``
coefficient (and identified the parameters with that form); the variant
``"published"`` reproduces it, the default ``"exact"`` is harmonic balance.
"""

from functools import lru_cache

import sympy as sp

from ..runtime.contract import DESCRIBING_VARIANTS as VARIANTS
from ..runtime.contract import ELASTOMER_PARAMETERS as PARAMETERS

K1, K3, K5, K7, F, h1 = sp.symbols(PARAMETERS, positive=True)
x, xdot = sp.symbols("x xdot", real=True)
X, omega, theta = sp.symbols("X omega theta", positive=True)


def symbols_in_order():
    """The parameter symbols in the order of ``PARAMETERS``."""
    return (K1, K3, K5, K7, F, h1)


def spring_force(x=x):
    """Static part of the law, ``K1 x - K3 x^3 + K5 x^5 - K7 x^7`` (N)."""
    return K1 * x - K3 * x**3 + K5 * x**5 - K7 * x**7


def force(x=x, xdot=xdot, sgn=sp.sign):
    """The full law ``f(x, xdot)`` (N); ``sgn`` may be replaced by a regularisation."""
    return spring_force(x) + F * sgn(xdot) + h1 / omega * xdot


def spring_energy(D):
    """Spring energy ``int_0^D f_spring dx``: ``1/2 K1 D^2 - 1/4 K3 D^4 + ...`` (J)."""
    s = sp.Dummy("s")
    return sp.integrate(spring_force(s), (s, 0, D))


@lru_cache(maxsize=None)
def describing_functions(variant="exact"):
    """In-phase and quadrature stiffness ``(K'(X), K''(X))`` in N/m.

    Harmonic balance of ``force`` over one cycle of ``x = X cos(theta)``.
    On ``0 < theta < pi`` the rate ``xdot = -X omega sin(theta)`` is negative,
    on ``pi < theta < 2 pi`` positive, so the Coulomb term is integrated by
    halves with ``sgn(xdot)`` replaced by -1 and +1.

    ``variant="published"`` replaces the ``K7`` coefficient by the source's 1/2.
    """
    if variant not in VARIANTS:
        raise ValueError(f"elastomer variant must be one of {VARIANTS}, got {variant!r}")
    motion = {x: X * sp.cos(theta), xdot: -X * omega * sp.sin(theta)}
    k_in = 0
    k_quad = 0
    for sign_of_rate, (lo, hi) in ((-1, (0, sp.pi)), (1, (sp.pi, 2 * sp.pi))):
        f = force(sgn=lambda _: sign_of_rate).subs(motion)
        k_in += sp.integrate(sp.expand(f * sp.cos(theta)), (theta, lo, hi))
        k_quad -= sp.integrate(sp.expand(f * sp.sin(theta)), (theta, lo, hi))
    k_in = sp.expand(sp.simplify(k_in / (sp.pi * X)))
    k_quad = sp.expand(sp.simplify(k_quad / (sp.pi * X)))
    if variant == "published":
        k_in = k_in.subs(K7, 0) - sp.Rational(1, 2) * K7 * X**6
    return k_in, k_quad


def harmonic_balance_coefficients(variant="exact"):
    """The coefficients ``(c3, c5, c7)`` of ``K' = K1 - c3 K3 X^2 + c5 K5 X^4 - c7 K7 X^6``."""
    k_in, _ = describing_functions(variant)
    return (
        -k_in.coeff(K3).coeff(X, 2),
        k_in.coeff(K5).coeff(X, 4),
        -k_in.coeff(K7).coeff(X, 6),
    )
