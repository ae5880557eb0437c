"""Exact frequency of the conservative single-mode lag oscillator, by quadrature.

The oscillator of ``groundres.derive.multiple_scales`` with ``eps = 1`` (nondimensional
time ``tau = Omega t``, frequencies per rev):

    z'' + f(z) = 0,   f(z) = w^2 z - a3 z^3 + a5 z^5 - a7 z^7,
    V(z) = w^2 z^2/2 - a3 z^4/4 + a5 z^6/6 - a7 z^8/8.

Released at rest from the peak ``Zmax``, the energy integral gives the period

    T = 4 int_0^Zmax dz / sqrt(2 (V(Zmax) - V(z))).

With ``z = Zmax sin(theta)``, ``V(Zmax) - V(z) = cos^2(theta) G(theta)`` where
``G = sum_k c_k Zmax^(2k) / (2k) sum_{j<k} sin^(2j)(theta)`` (``c_k = w^2, -a3, a5, -a7``),
so ``T = 4 int_0^{pi/2} g dtheta`` with the smooth integrand ``g = Zmax / sqrt(2 G)``, and
Gauss-Legendre converges geometrically. Writing ``G = w^2 Zmax^2 (1 + delta) / 2``,

    omega - w = -w m / (1 + m),   m = (2/pi) int_0^{pi/2} ((1 + delta)^(-1/2) - 1) dtheta,

which keeps the full relative precision of the (small) frequency shift.

The first harmonic ``A1 = (2/T) int_0^T z cos(omega t) dt`` follows from the same map: by
quarter-wave symmetry and integration by parts, with ``tau(theta) = int_0^theta g`` (so that
``omega t = (pi/2)(1 - tau/tau(pi/2))`` is the phase after the peak),

    A1 = (4 Zmax / pi) int_0^{pi/2} cos(pi tau(theta) / (2 tau(pi/2))) cos(theta) dtheta.

The orbit is confined, and all of this holds, while ``V'(z) = f(z) > 0`` on ``(0, Zmax]``;
bad amplitudes raise ``ValidationError`` (a ``ValueError``) naming the parameter.
"""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .errors import ValidationError

# Gauss-Legendre nodes on [0, pi/2]; the integrands are analytic there, and 64 nodes reach
# machine precision well inside the confining well.
_X, _W = np.polynomial.legendre.leggauss(64)
_THETA = np.pi / 4 * (1 + _X)
_WEIGHT = np.pi / 4 * _W
# Bracket margin below the edge of the well, where the period becomes infinite.
_EDGE_MARGIN = 1e-6


@dataclass(frozen=True)
class OddPolynomialOscillator:
    """``z'' + w^2 z - a3 z^3 + a5 z^5 - a7 z^7 = 0`` (nondimensional, per rev).

    Amplitudes (``peak``, ``amplitude``) are values of ``z``, nondimensional; the
    methods take a number or an array of any shape and return that shape.

    Parameters
    ----------
    w : float
        Linear frequency per rev (``omega_1``), > 0.
    a3, a5, a7 : float, optional
        Projected spring coefficients (``alpha_n Psi1^(n+1)``), default 0.
    """

    w: float
    a3: float = 0.0
    a5: float = 0.0
    a7: float = 0.0

    def __post_init__(self):
        if not self.w > 0:
            raise ValidationError(f"w must be positive, got {self.w!r}", "w")

    @property
    def _coefficients(self):
        """``c_k`` of ``f(z) = sum_k c_k z^(2k-1)``, k = 1..4."""
        return np.array([self.w**2, -self.a3, self.a5, -self.a7])

    def restoring_force(self, z) -> np.ndarray:
        """``f(z) = w^2 z - a3 z^3 + a5 z^5 - a7 z^7`` at ``z`` (number or array)."""
        z = np.asarray(z, dtype=float)
        return sum(c * z ** (2 * k - 1) for k, c in enumerate(self._coefficients, start=1))

    def well_edge(self) -> float:
        """Smallest ``z > 0`` with ``f(z) = 0`` (``inf`` if none); ``Zmax`` must stay below it."""
        roots = np.roots(self._coefficients[::-1])  # f(z)/z as a polynomial in u = z^2
        real = roots.real[(np.abs(roots.imag) <= 1e-12 * np.abs(roots)) & (roots.real > 0)]
        return float(np.sqrt(real.min())) if real.size else np.inf

    def _peaks(self, peak):
        """Validated peak amplitudes as a float array."""
        peak = np.asarray(peak, dtype=float)
        if not np.all(peak > 0):
            raise ValidationError(f"peak must be positive, got {peak}", "peak")
        edge = self.well_edge()
        if np.any(peak >= edge):
            raise ValidationError(
                f"peak = {peak.max()} is not confined: the energy well ends at "
                f"z = {edge} where V'(z) = f(z) = 0, and V'(z) must stay positive on (0, Zmax]", "peak")
        return peak

    def _integrand(self, peak, theta):
        """``delta(theta)`` and ``g(theta) = Zmax / sqrt(2 G)`` at peaks ``peak[..., None]``."""
        s2 = np.sin(theta) ** 2
        peak = peak[..., None]
        delta, partial = 0.0, np.ones_like(s2)  # partial = sum_{j<k} sin^(2j)
        for k, c in enumerate(self._coefficients[1:], start=2):
            partial = partial + s2 ** (k - 1)
            delta = delta + c * peak ** (2 * k - 2) / k * partial / self.w**2
        return delta, 1 / (self.w * np.sqrt(1 + delta))

    def frequency_shift(self, peak) -> np.ndarray:
        """``omega - w`` (per rev) of the orbit with peak ``Zmax = peak``, to full precision.

        Parameters
        ----------
        peak : float or array_like
            Peaks ``Zmax > 0`` below :meth:`well_edge`.

        Returns
        -------
        numpy.ndarray
            The shift per rev, of the shape of ``peak``.
        """
        peak = self._peaks(peak)
        delta, _ = self._integrand(peak.ravel(), _THETA)
        m = 2 / np.pi * (np.expm1(-0.5 * np.log1p(delta)) @ _WEIGHT)
        return (-self.w * m / (1 + m)).reshape(peak.shape)

    def frequency(self, peak) -> np.ndarray:
        """Exact frequency ``omega = 2 pi / T`` (per rev) of the orbit with peak ``peak`` (as :meth:`frequency_shift`)."""
        return self.w + self.frequency_shift(peak)

    def first_harmonic_amplitude(self, peak) -> np.ndarray:
        """First Fourier cosine coefficient ``A1`` of the orbit with peak ``peak`` (as :meth:`frequency_shift`)."""
        peak = self._peaks(peak)
        flat = peak.ravel()
        _, g = self._integrand(flat, _THETA)
        quarter = g @ _WEIGHT  # tau(pi/2) = T/4
        # tau(theta_i) by Gauss-Legendre on [0, theta_i]
        inner = _THETA[:, None] * (1 + _X[None, :]) / 2
        _, g_inner = self._integrand(flat[:, None], inner)
        tau = g_inner @ _W * _THETA / 2
        phase = np.cos(np.pi * tau / (2 * quarter[:, None]))
        return (4 * flat / np.pi * ((phase * np.cos(_THETA)) @ _WEIGHT)).reshape(peak.shape)

    def peak_for_first_harmonic(self, amplitude) -> np.ndarray:
        """Peak ``Zmax`` whose orbit has first-harmonic amplitude ``amplitude`` (brentq).

        The bracket starts at ``pi A / 4`` (``A1 <= 4 Zmax / pi`` for any orbit bounded by
        ``Zmax``) and ``2 A``, and the upper end is doubled, short of the well edge, until it
        brackets the root.

        Parameters
        ----------
        amplitude : float or array_like
            First-harmonic amplitudes ``A > 0``.

        Returns
        -------
        numpy.ndarray
            The peaks, of the shape of ``amplitude``; ``ValidationError`` where no
            confined orbit has that first harmonic.
        """
        amplitude = np.asarray(amplitude, dtype=float)
        if not np.all(amplitude > 0):
            raise ValidationError(f"amplitude must be positive, got {amplitude}", "amplitude")
        limit = (1 - _EDGE_MARGIN) * self.well_edge()
        peaks = []
        for a in amplitude.ravel():
            def excess(z):
                return float(self.first_harmonic_amplitude(z)) - a
            low, high = np.pi * a / 4, min(2 * a, limit)
            while low < high < limit and excess(high) < 0:
                high = min(2 * high, limit)
            if not (low < high and excess(high) >= 0):
                raise ValidationError(
                    f"amplitude {a} is not the first harmonic of any confined orbit: the "
                    f"energy well ends at z = {self.well_edge()}, where V'(z) = f(z) = 0", "amplitude")
            peaks.append(brentq(excess, low, high, xtol=1e-16 * a, rtol=4 * np.finfo(float).eps))
        return np.array(peaks).reshape(amplitude.shape)

    def frequency_at_first_harmonic(self, amplitude) -> np.ndarray:
        """Exact frequency (per rev) of the orbit whose first harmonic is ``amplitude`` (as :meth:`peak_for_first_harmonic`)."""
        return self.frequency(self.peak_for_first_harmonic(amplitude))
