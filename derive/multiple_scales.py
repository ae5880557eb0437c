"""Frequency-amplitude relation of the single-mode lag oscillator by multiple scales.

The first rotating lag mode with the elastomer spring projected on it (spec section 2),
nondimensional time ``tau = Omega t`` (written ``t`` below, primes are ``d/dt``):

    z'' + w^2 z - eps a3 z^3 + eps^2 a5 z^5 - eps^3 a7 z^7 = 0,

    w = omega_1,  a3 = alpha3 Psi1^4,  a5 = alpha5 Psi1^6,  a7 = alpha7 Psi1^8.

Method of multiple scales to third order in ``eps`` (Nayfeh, *Perturbation Methods*, 1973,
ch. 6), done by SymPy:

1. time scales ``T_k = eps^k t`` (k = 0..3), ``d/dt = D0 + eps D1 + eps^2 D2 + eps^3 D3``;
2. ``z = z0 + eps z1 + eps^2 z2 + eps^3 z3``, ``z0 = B E + Bbar/E`` with
   ``E = exp(i w T0)`` and the complex amplitude ``B(T1, T2, T3)``;
3. at order ``eps^n``: ``D0^2 z_n + w^2 z_n = -R_n``; the coefficient of ``E`` in ``R_n`` is
   secular and its vanishing gives ``D_n B``; the rest of ``R_n`` gives the particular
   solution ``z_n`` (no homogeneous part, so ``z_n`` has no ``E^{+-1}`` harmonic);
4. reconstitution ``dB/dt = sum_k eps^k D_k B`` with ``B = (A/2) exp(i beta)`` and
   ``eps = 1``: ``A' = 0`` and ``omega = w + beta'``.

``A`` is therefore the amplitude of the first harmonic of ``z``:

    z = A cos(omega t + beta0) + (harmonics 3, 5, 7 of omega t),

not the peak value of ``z`` (see :func:`peak_amplitude`). Every coefficient of the result
comes out of the SymPy expansion; only :func:`published_frequency_amplitude` is typed in.
"""

from collections import namedtuple
from functools import lru_cache

import sympy as sp

from ..runtime.contract import SPRING_ORDERS

OscillatorSymbols = namedtuple("OscillatorSymbols", "w a3 a5 a7 A")

_SYMBOLS = OscillatorSymbols(*sp.symbols("w a3 a5 a7 A", positive=True))
_EPS_ORDER = 3
_SPRING_ORDERS = SPRING_ORDERS

# Complex amplitude, its conjugate, E = exp(i w T0), the unknown rate D_n B and its conjugate.
_B, _BBAR, _E, _RATE, _RATE_BAR = sp.symbols("B Bbar E F Fbar")


def oscillator_symbols():
    """Return the positive symbols ``(w, a3, a5, a7, A)`` of the results, as a namedtuple."""
    return _SYMBOLS


def _truncation(order):
    """Substitution that truncates the spring at ``z^order`` (3, 5 or 7)."""
    if order not in _SPRING_ORDERS:
        raise ValueError(f"order must be one of {_SPRING_ORDERS}, got {order!r}")
    s = _SYMBOLS
    return {a: 0 for n, a in ((5, s.a5), (7, s.a7)) if n > order}


def _conjugate(expr):
    """Complex conjugate of a polynomial in ``B, Bbar, E`` with real symbols otherwise."""
    return expr.xreplace({_B: _BBAR, _BBAR: _B, _E: 1 / _E, sp.I: -sp.I})


def _harmonics(expr):
    """Split a Laurent polynomial in ``E`` into ``{m: coefficient of E^m}``."""
    out = {}
    for term in sp.Add.make_args(sp.expand(expr)):
        coeff, m = term.as_coeff_exponent(_E)
        out[m] = out.get(m, 0) + coeff
    return out


def _time_derivative(series, rates):
    """``d/dt`` of ``sum eps^n series[n]``, truncated at ``eps^3``.

    ``D0 E^m = i m w E^m``; ``D_k`` (k >= 1) acts through the chain rule with
    ``D_k B = rates[k]`` and ``D_k Bbar`` its conjugate.
    """
    w = _SYMBOLS.w

    def d(k, expr):
        if k == 0:
            return sp.I * w * _E * sp.diff(expr, _E)
        rate, rate_bar = rates[k]
        return sp.diff(expr, _B) * rate + sp.diff(expr, _BBAR) * rate_bar

    return [sp.expand(sum(d(k, series[m - k]) for k in range(m + 1)))
            for m in range(_EPS_ORDER + 1)]


def _multiply(a, b, top):
    """Cauchy product of two ``eps`` series, truncated at ``eps^top``."""
    return [sp.expand(sum(a[k] * b[m - k] for k in range(m + 1))) for m in range(top + 1)]


def _residual(z, rates):
    """``z'' + w^2 z - eps a3 z^3 + eps^2 a5 z^5 - eps^3 a7 z^7`` as an ``eps`` series."""
    w, a3, a5, a7, _ = _SYMBOLS
    spring = {1: (0, w**2), 3: (1, -a3), 5: (2, a5), 7: (3, -a7)}  # z^p: (eps power, coefficient)
    out = _time_derivative(_time_derivative(z, rates), rates)
    z_power = [1] + [0] * _EPS_ORDER
    for power in range(1, max(spring) + 1):
        # z^power is only needed to the eps order left by the spring terms still to come
        top = _EPS_ORDER - min(k for p, (k, _) in spring.items() if p >= power)
        z_power = _multiply(z_power, z, top)
        if power in spring:
            k, coeff = spring[power]
            for m in range(k, _EPS_ORDER + 1):
                out[m] += coeff * z_power[m - k]
    return out


@lru_cache(maxsize=None)
def _expansion():
    """Solve the hierarchy; return ``(z series, {k: (D_k B, D_k Bbar)})`` in ``B, Bbar, E``."""
    w = _SYMBOLS.w
    z = [_B * _E + _BBAR / _E] + [0] * _EPS_ORDER
    rates = {k: (0, 0) for k in range(1, _EPS_ORDER + 1)}
    for n in range(1, _EPS_ORDER + 1):
        rates[n] = (_RATE, _RATE_BAR)
        # D0^2 z_n + w^2 z_n + R_n = 0 with R_n the eps^n residual of the known z0..z_{n-1}
        harmonics = _harmonics(_residual(z, rates)[n])
        secular = harmonics.pop(1)  # coefficient of E: must vanish
        rate = sp.expand(sp.solve(secular, _RATE, simplify=False)[0])
        rates[n] = (rate, _conjugate(rate))
        known = {_RATE: rates[n][0], _RATE_BAR: rates[n][1]}
        z[n] = sp.expand(sum(-c.xreplace(known) / (w**2 * (1 - m**2)) * _E**m
                             for m, c in harmonics.items() if m != -1))
    return z, rates


@lru_cache(maxsize=None)
def frequency_amplitude(order=7):
    """Lag frequency ``omega(A)`` (per rev) of the oscillator in the module docstring.

    ``A`` is the first-harmonic amplitude of ``z``; ``eps`` is set to 1 after the
    expansion. ``order`` (3, 5 or 7) is the spring truncation: ``a7 = 0`` for 5,
    ``a5 = a7 = 0`` for 3. The result is a polynomial in ``A^2`` up to ``A^6``.
    """
    s = _SYMBOLS
    truncation = _truncation(order)
    _, rates = _expansion()
    phase = sp.Symbol("P")  # exp(i beta)
    polar = {_B: s.A / 2 * phase, _BBAR: s.A / 2 / phase}
    # dB/dt = (A'/2 + i A beta'/2) exp(i beta) = sum_k D_k B
    rhs = sp.expand(sum(rate.xreplace(polar) for rate, _ in rates.values()) / phase)
    amplitude_rate, phase_rate = 2 * sp.re(rhs), 2 * sp.im(rhs) / s.A
    if amplitude_rate != 0:
        raise ArithmeticError(f"conservative oscillator gave A' = {amplitude_rate}")
    return sp.expand(s.w + phase_rate).subs(truncation)


@lru_cache(maxsize=None)
def peak_amplitude(order=7):
    """Peak ``Zmax(A) = z(t = 0)`` of ``z0 + z1 + z2 + z3`` (eps = 1) with phase zero.

    With ``beta0 = 0`` every harmonic is a cosine of ``omega t``, so the peak is at
    ``t = 0``, where ``B = Bbar = A/2`` and ``E = 1``. Polynomial in ``A`` up to ``A^7``.
    """
    z, _ = _expansion()
    half = _SYMBOLS.A / 2
    return sp.expand(sum(z).xreplace({_B: half, _BBAR: half, _E: 1})).subs(_truncation(order))


def frequency_peak_amplitude(order=7):
    """Lag frequency ``omega(Zmax)`` in terms of the peak ``Zmax``, returned in the symbol ``A``.

    :func:`peak_amplitude` is reverted to ``A(Zmax) = Zmax + ...`` to ``Zmax^7`` by
    fixed-point iteration and substituted into :func:`frequency_amplitude`; this is the
    form that Lindstedt-Poincare with the peak as amplitude gives.
    """
    return _frequency_peak_amplitude().subs(_truncation(order))


@lru_cache(maxsize=None)
def _frequency_peak_amplitude():
    """:func:`frequency_peak_amplitude` for the full 7th-order spring."""
    A = _SYMBOLS.A
    peak = sp.Symbol("Zmax", positive=True)
    degree = 2 * _EPS_ORDER + 1
    excess = peak_amplitude() - A  # Zmax = A + excess(A)
    inverse = peak
    for _ in range(_EPS_ORDER):
        inverse = peak - _compose(excess, inverse, peak, degree)
    omega = _compose(frequency_amplitude(), inverse, peak, degree)
    return omega.xreplace({peak: A})


def _compose(outer, inner, x, degree):
    """``outer(A = inner(x))`` by Horner's rule, modulo ``x^(degree + 1)``."""
    domain = sp.QQ.frac_field(*_SYMBOLS[:4])
    inner, modulus = sp.Poly(inner, x, domain=domain), sp.Poly(x ** (degree + 1), x, domain=domain)
    result = sp.Poly(0, x, domain=domain)
    for coeff in sp.Poly(outer, _SYMBOLS.A).all_coeffs():
        result = (result * inner + sp.Poly(coeff, x, domain=domain)).rem(modulus)
    return sp.expand(result.as_expr())


def published_frequency_amplitude():
    """The source's printed ``omega_N(A)`` (typed in: it is the comparison target)."""
    w, a3, a5, a7, A = _SYMBOLS
    return (w - sp.Rational(3, 8) * a3 * A**2 / w
            - sp.Rational(15, 256) * a3**2 * A**4 / w**3
            + sp.Rational(5, 16) * a5 * A**4 / w
            + sp.Rational(5, 64) * a3 * a5 * A**6 / w**3
            - sp.Rational(111, 8192) * a3**3 * A**6 / w**5
            - sp.Rational(35, 128) * a7 * A**6 / w)


def compare_with_published(order=7):
    """Term-by-term comparison ``{monomial: (derived coefficient, published coefficient)}``.

    Monomials are products of powers of ``w, a3, a5, a7, A``; the published formula is
    truncated at the same spring ``order``; a term absent from one side has coefficient 0.
    """
    derived = frequency_amplitude(order).as_coefficients_dict()
    published = sp.expand(published_frequency_amplitude().subs(_truncation(order)))
    published = published.as_coefficients_dict()
    return {m: (derived.get(m, sp.S.Zero), published.get(m, sp.S.Zero))
            for m in set(derived) | set(published)}
