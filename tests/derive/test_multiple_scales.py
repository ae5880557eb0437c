"""Multiple-scales frequency-amplitude relation against textbook values and exact quadrature."""

import numpy as np
import pytest
import sympy as sp

from groundres.derive.multiple_scales import (
    compare_with_published,
    frequency_amplitude,
    frequency_peak_amplitude,
    oscillator_symbols,
    peak_amplitude,
    published_frequency_amplitude,
)
from groundres.runtime.oscillator import OddPolynomialOscillator

S = oscillator_symbols()
W, A3 = 0.7, 0.049  # a3 A^2 / w^2 = 0.1 at A = 1
# Spring in the proportions of the elastomer fit (K1 K5/K3^2 = 0.544, K1^2 K7/K3^3 = 0.0998)
# with the elastomer giving half the modal stiffness. With all of it the A^6 coefficient
# nearly cancels, which would hide the order of the two-term truncation.
A5, A7 = 0.544 * A3**2 / (0.5 * W**2), 0.0998 * A3**3 / (0.5**2 * W**4)
CASES = {3: OddPolynomialOscillator(W, A3), 7: OddPolynomialOscillator(W, A3, A5, A7)}
AMPLITUDES = np.logspace(-1, 0, 6)  # one decade, first-harmonic amplitude


def _numeric(expr):
    """``expr(A)`` as a NumPy function at the test coefficients."""
    values = {S.w: W, S.a3: A3, S.a5: A5, S.a7: A7}
    return sp.lambdify(S.A, sp.expand(expr).subs(values), "numpy")


def _truncated(expr, corrections):
    """``w`` and the first ``corrections`` terms ``A^2 .. A^(2 corrections)`` of ``expr``."""
    terms = sp.Add.make_args(sp.expand(expr))
    return sp.Add(*(t for t in terms if sp.degree(t, S.A) <= 2 * corrections))


def _slope(amplitude, error):
    """Log-log slope of ``|error|`` against amplitude."""
    return np.polyfit(np.log(amplitude), np.log(np.abs(error)), 1)[0]


@pytest.mark.parametrize("order", [3, 5, 7])
def test_first_order_term_is_the_duffing_backbone(order):
    # Classical Duffing result: omega = w + 3 alpha A^2 / (8 w) for z'' + w^2 z + alpha z^3 = 0
    # (Nayfeh, Perturbation Methods, 1973, chs. 3 and 6); here alpha = -a3.
    omega = frequency_amplitude(order)
    assert omega.coeff(S.A, 0) == S.w
    assert omega.coeff(S.A, 2) == -3 * S.a3 / (8 * S.w)


def test_result_is_a_polynomial_in_a_squared_in_the_oscillator_symbols():
    omega = frequency_amplitude()
    assert omega.free_symbols == set(S)
    assert sp.Poly(omega, S.A).monoms() == [(6,), (4,), (2,), (0,)]


def test_spring_truncation_sets_higher_coefficients_to_zero():
    assert frequency_amplitude(5) == frequency_amplitude(7).subs(S.a7, 0)
    assert frequency_amplitude(3) == frequency_amplitude(7).subs({S.a5: 0, S.a7: 0})
    with pytest.raises(ValueError, match="order must be one of"):
        frequency_amplitude(4)


def test_peak_form_of_the_cubic_is_the_lindstedt_duffing_series():
    # Lindstedt-Poincare with the peak a as amplitude, for z'' + z + e z^3 = 0:
    # omega = 1 + 3/8 e a^2 - 21/256 e^2 a^4 + 81/2048 e^3 a^6 (Nayfeh 1973, ch. 3).
    e = sp.Symbol("e")
    lindstedt = 1 + sp.Rational(3, 8) * e * S.A**2 - sp.Rational(21, 256) * e**2 * S.A**4 \
        + sp.Rational(81, 2048) * e**3 * S.A**6
    derived = frequency_peak_amplitude(3).subs({S.w: 1, S.a3: -e})
    assert sp.expand(derived - lindstedt) == 0


@pytest.mark.parametrize("order", CASES)
@pytest.mark.parametrize("corrections, slope", [(1, 4), (2, 6), (3, 8)])
def test_error_against_quadrature_shrinks_like_the_first_neglected_order(order, corrections,
                                                                         slope):
    osc = CASES[order]
    exact_shift = osc.frequency_shift(osc.peak_for_first_harmonic(AMPLITUDES))
    mms_shift = _numeric(_truncated(frequency_amplitude(order), corrections) - S.w)(AMPLITUDES)
    assert _slope(AMPLITUDES, mms_shift - exact_shift) == pytest.approx(slope, abs=0.5)


@pytest.mark.parametrize("order", CASES)
def test_peak_form_against_quadrature_at_the_peak(order):
    osc = CASES[order]
    mms_shift = _numeric(frequency_peak_amplitude(order) - S.w)(AMPLITUDES)
    assert _slope(AMPLITUDES, mms_shift - osc.frequency_shift(AMPLITUDES)) \
        == pytest.approx(8, abs=0.5)


@pytest.mark.parametrize("order", CASES)
def test_peak_of_the_expansion_against_the_exact_orbit(order):
    osc = CASES[order]
    exact = osc.peak_for_first_harmonic(AMPLITUDES)
    relative = _numeric(peak_amplitude(order))(AMPLITUDES) / exact - 1
    assert _slope(AMPLITUDES, relative) == pytest.approx(8, abs=0.5)
    assert np.all(np.abs(relative) < 2e-6)


def test_published_formula_differs_only_in_the_a3_cubed_term():
    w, a3, a5, a7, A = S
    table = compare_with_published()
    assert set(table) == {w, a3 * A**2 / w, a3**2 * A**4 / w**3, a5 * A**4 / w,
                          a3 * a5 * A**6 / w**3, a3**3 * A**6 / w**5, a7 * A**6 / w}
    differ = {m: c for m, c in table.items() if c[0] != c[1]}
    assert differ == {a3**3 * A**6 / w**5: (sp.Rational(-123, 8192), sp.Rational(-111, 8192))}


def test_published_a3_cubed_coefficient_leaves_an_a6_error():
    # With -111/8192 instead of -123/8192 the cubic's error is ~A^6, not ~A^8: the
    # published coefficient is not the first-harmonic one, and not the peak one either.
    osc = CASES[3]
    exact_shift = osc.frequency_shift(osc.peak_for_first_harmonic(AMPLITUDES))
    published = published_frequency_amplitude().subs({S.a5: 0, S.a7: 0}) - S.w
    error = _numeric(published)(AMPLITUDES) - exact_shift
    assert _slope(AMPLITUDES, error) == pytest.approx(6, abs=0.5)
    assert frequency_peak_amplitude(3).coeff(S.A, 6) != published.coeff(S.A, 6)
