"""Exact frequency by quadrature against direct time integration of the oscillator."""

import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from groundres.runtime.errors import ValidationError
from groundres.runtime.oscillator import OddPolynomialOscillator

W, A3 = 0.7, 0.049
# Spring in the proportions of the elastomer fit (K1 K5/K3^2 = 0.544, K1^2 K7/K3^3 = 0.0998)
# with the elastomer giving half the modal stiffness.
A5, A7 = 0.544 * A3**2 / (0.5 * W**2), 0.0998 * A3**3 / (0.5**2 * W**4)

OSCILLATORS = {
    "softening cubic": OddPolynomialOscillator(W, A3),
    "hardening cubic": OddPolynomialOscillator(W, -A3),
    "7th order": OddPolynomialOscillator(W, A3, A5, A7),
}


def _peak(osc, fraction):
    """A peak at ``fraction`` of the well edge (or of 5 when the well is unbounded)."""
    edge = osc.well_edge()
    return fraction * (edge if np.isfinite(edge) else 5.0)


def _integrate(osc, peak, periods):
    """Orbit from rest at ``peak`` (DOP853, rtol 1e-11) with its downward zero crossings.

    The span is sized from the quadrature period, with 10 % to spare.
    """
    def crossing(t, y):
        return y[0]
    crossing.direction = -1
    span = 1.1 * periods * 2 * np.pi / float(osc.frequency(peak))
    return solve_ivp(lambda t, y: [y[1], -osc.restoring_force(y[0])], (0, span), [peak, 0.0],
                     method="DOP853", rtol=1e-11, atol=1e-14 * peak, events=crossing,
                     dense_output=True)


@pytest.mark.parametrize("name", OSCILLATORS)
@pytest.mark.parametrize("fraction", [0.1, 0.5, 0.9])
def test_quadrature_frequency_matches_time_integration(name, fraction):
    osc = OSCILLATORS[name]
    peak = _peak(osc, fraction)
    crossings = _integrate(osc, peak, periods=4).t_events[0]
    omega_ivp = 2 * np.pi * (len(crossings) - 1) / (crossings[-1] - crossings[0])
    assert len(crossings) == 5  # at (k + 1/4) T, k = 0..4
    assert osc.frequency(peak) == pytest.approx(omega_ivp, rel=1e-8)


@pytest.mark.parametrize("name", OSCILLATORS)
@pytest.mark.parametrize("fraction", [0.1, 0.9])
def test_first_harmonic_matches_fourier_coefficient_of_integrated_orbit(name, fraction):
    osc = OSCILLATORS[name]
    peak = _peak(osc, fraction)
    period = 2 * np.pi / float(osc.frequency(peak))
    n = 512  # uniform samples over one period: the rectangle rule is spectral here
    phase = 2 * np.pi * np.arange(n) / n
    z = _integrate(osc, peak, periods=1).sol(phase / (2 * np.pi) * period)[0]
    a1_ivp = 2 / n * np.sum(z * np.cos(phase))
    assert osc.first_harmonic_amplitude(peak) == pytest.approx(a1_ivp, rel=1e-8)


def test_softening_first_harmonic_exceeds_peak_and_hardening_falls_short():
    peak = np.array([0.5, 1.0, 2.0])
    assert np.all(OSCILLATORS["softening cubic"].first_harmonic_amplitude(peak) > peak)
    assert np.all(OSCILLATORS["hardening cubic"].first_harmonic_amplitude(peak) < peak)


@pytest.mark.parametrize("name", OSCILLATORS)
def test_peak_for_first_harmonic_inverts_first_harmonic_amplitude(name):
    osc = OSCILLATORS[name]
    amplitude = np.array([[0.05, 0.5], [1.0, 2.0]])
    peak = osc.peak_for_first_harmonic(amplitude)
    assert peak.shape == amplitude.shape
    np.testing.assert_allclose(osc.first_harmonic_amplitude(peak), amplitude, rtol=1e-14)
    np.testing.assert_allclose(osc.frequency_at_first_harmonic(amplitude), osc.frequency(peak),
                               rtol=1e-15)


def test_linear_oscillator_is_isochronous_and_harmonic():
    osc = OddPolynomialOscillator(W)
    peak = np.array([0.1, 10.0])
    np.testing.assert_array_equal(osc.frequency_shift(peak), 0.0)
    np.testing.assert_allclose(osc.first_harmonic_amplitude(peak), peak, rtol=1e-14)
    assert osc.well_edge() == np.inf


def test_well_edge_is_where_the_restoring_force_vanishes():
    osc = OSCILLATORS["7th order"]
    edge = osc.well_edge()
    assert osc.restoring_force(edge) == pytest.approx(0.0, abs=1e-12)
    assert np.all(osc.restoring_force(np.linspace(1e-3, edge, 200)[:-1]) > 0)


@pytest.mark.parametrize("value", [0.0, -1.0, np.nan])
def test_non_positive_amplitudes_are_rejected(value):
    osc = OSCILLATORS["7th order"]
    with pytest.raises(ValidationError, match="peak must be positive"):
        osc.frequency([1.0, value])
    with pytest.raises(ValidationError, match="amplitude must be positive"):
        osc.peak_for_first_harmonic([1.0, value])
    with pytest.raises(ValidationError, match="w must be positive"):
        OddPolynomialOscillator(value)


def test_orbits_beyond_the_well_are_rejected():
    osc = OSCILLATORS["softening cubic"]
    edge = osc.well_edge()
    for method in (osc.frequency, osc.first_harmonic_amplitude):
        with pytest.raises(ValidationError, match=r"peak = .* is not confined.*V'\(z\) must stay"):
            method([1.0, 1.01 * edge])
    with pytest.raises(ValidationError, match="amplitude 10.0 is not the first harmonic"):
        osc.peak_for_first_harmonic(10.0)


def test_runtime_module_does_not_import_sympy():
    code = ("import sys, groundres.runtime.oscillator; "
            "sys.exit('sympy' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


# --------------------------------------------------------------------------- the tangent law beyond z_c

EDGE = OSCILLATORS["7th order"].well_edge()
TANGENT = OddPolynomialOscillator(W, A3, A5, A7, tangent_from=0.6 * EDGE)


def _energy_integral(osc, peak, digits=30):
    """``omega = (pi/2) / int_0^{pi/2} Zmax cos / sqrt(2 (V(Zmax) - V(Zmax sin)))`` by mpmath tanh-sinh, split at theta*.

    The potential is the piecewise one written out here in mpmath, not the oscillator's.
    """
    import mpmath as mp

    mp.mp.dps = digits
    c = [mp.mpf(W) ** 2, -mp.mpf(A3), mp.mpf(A5), -mp.mpf(A7)]
    zc, Z = mp.mpf(osc.tangent_from), mp.mpf(peak)

    def p(z, d=0):
        return sum(ck * (2 * k - 1 if d else 1) * z ** (2 * k - 1 - d) for k, ck in enumerate(c, 1))

    def V(z):
        V_p = lambda u: sum(ck * u ** (2 * k) / (2 * k) for k, ck in enumerate(c, 1))  # noqa: E731
        return V_p(z) if z <= zc else V_p(zc) + p(zc) * (z - zc) + p(zc, 1) * (z - zc) ** 2 / 2

    def g(theta):
        gap = 2 * (V(Z) - V(Z * mp.sin(theta)))
        return Z * mp.cos(theta) / mp.sqrt(gap) if gap > 0 else mp.mpf(0)

    split = [0, mp.asin(zc / Z), mp.pi / 2] if Z > zc else [0, mp.pi / 2]
    return float(mp.pi / 2 / mp.quad(g, split))


@pytest.mark.parametrize("fraction", [0.3, 0.6 * (1 + 1e-9), 0.61, 0.9, 1.5, 5.0])
def test_tangent_quadrature_frequency_matches_the_energy_integral_in_mpmath(fraction):
    peak = fraction * EDGE
    assert float(TANGENT.frequency(peak)) == pytest.approx(_energy_integral(TANGENT, peak), rel=1e-12)


@pytest.mark.parametrize("fraction", [0.61, 0.9, 5.0])
def test_tangent_frequency_and_first_harmonic_match_time_integration(fraction):
    """DOP853 on the piecewise force (a jump in its second derivative at z_c limits it to about 1e-11)."""
    peak = fraction * EDGE
    crossings = _integrate(TANGENT, peak, periods=4).t_events[0]
    assert float(TANGENT.frequency(peak)) == pytest.approx(2 * np.pi * 4 / (crossings[-1] - crossings[0]), rel=1e-9)
    period = 2 * np.pi / float(TANGENT.frequency(peak))
    n = 4096
    phase = 2 * np.pi * np.arange(n) / n
    z = _integrate(TANGENT, peak, periods=1).sol(phase / (2 * np.pi) * period)[0]
    assert float(TANGENT.first_harmonic_amplitude(peak)) == pytest.approx(2 / n * np.sum(z * np.cos(phase)), rel=1e-9)


def test_tangent_oscillator_is_the_polynomial_inside_z_c_and_has_no_well_edge():
    poly = OSCILLATORS["7th order"]
    inside = np.linspace(0.01, 0.6, 7) * EDGE
    np.testing.assert_array_equal(TANGENT.restoring_force(inside), poly.restoring_force(inside))
    np.testing.assert_array_equal(TANGENT.frequency(inside), poly.frequency(inside))
    np.testing.assert_array_equal(TANGENT.first_harmonic_amplitude(inside), poly.first_harmonic_amplitude(inside))
    assert TANGENT.well_edge() == np.inf
    z = np.linspace(-3, 3, 2001) * EDGE
    np.testing.assert_allclose(np.gradient(TANGENT.potential(z), z, edge_order=2), TANGENT.restoring_force(z), atol=1e-4 * EDGE)
    # a tangent that slopes down ends the well where it reaches zero
    down = OddPolynomialOscillator(W, A3, A5, A7, tangent_from=0.95 * EDGE)
    edge = down.well_edge()
    assert 0.95 * EDGE < edge < np.inf and down.restoring_force(edge) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("value", [0.0, -1.0, np.nan])
def test_non_positive_tangent_point_is_rejected(value):
    with pytest.raises(ValidationError, match="tangent_from must be positive"):
        OddPolynomialOscillator(W, A3, tangent_from=value)
