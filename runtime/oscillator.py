"""Exact frequency of the conservative single-mode lag oscillator, by quadrature.

The oscillator of ``groundres.derive.multiple_scales`` with ``eps = 1`` (nondimensional
time ``tau = Omega t``, frequencies per rev):

    z'' + f(z) = 0,   f(z) = p(z) = w^2 z - a3 z^3 + a5 z^5 - a7 z^7,
    V(z) = w^2 z^2/2 - a3 z^4/4 + a5 z^6/6 - a7 z^8/8,

or, with the elastomer's tangent law (spec section 5) beyond ``|z| > z_c``
(``tangent_from``, the modal amplitude at which the elastomer reaches its calibrated
deflection), ``f(z) = sgn(z) [p(z_c) + p'(z_c) (|z| - z_c)]`` and
``V(z) = V_p(z_c) + p(z_c) (|z| - z_c) + p'(z_c) (|z| - z_c)^2 / 2`` there: the blade's own
linear stiffness is its own tangent, so the modal force continues on the tangent of ``p``.

Released at rest from the peak ``Zmax``, the energy integral gives the period

    T = 4 int_0^Zmax dz / sqrt(2 (V(Zmax) - V(z))).

With ``z = Zmax sin(theta)``, ``V(Zmax) - V(z) = cos^2(theta) G(theta)`` with a ``G`` that is
smooth on each piece of ``[0, pi/2]`` on which the law has one branch; ``T = 4 int_0^{pi/2} g``,
``g = Zmax / sqrt(2 G)``, by Gauss-Legendre on each piece, which converges geometrically:

- an orbit inside ``z_c``: ``G = sum_k c_k Zmax^(2k) / (2k) sum_{j<k} sin^(2j)(theta)``
  (``c_k = w^2, -a3, a5, -a7``) on all of ``[0, pi/2]``;
- an orbit beyond it, where ``z <= z_c`` (``theta <= theta* = arcsin(z_c/Zmax)``):
  ``G = [V(Zmax) - V(z_c) + V_p(z_c) - V_p(z)] / cos^2(theta)`` (see ``_integrand``);
- and where ``z > z_c`` (``theta > theta*``), ``f`` is linear, so
  ``V(Zmax) - V(z) = (Zmax - z)(f(Zmax) + f(z))/2`` and ``G = Zmax (f(Zmax) + f(z)) / (2 (1 + sin theta))``.

Writing ``G = w^2 Zmax^2 (1 + delta) / 2``,

    omega - w = -w m / (1 + m),   m = (2/pi) int_0^{pi/2} ((1 + delta)^(-1/2) - 1) dtheta,

which keeps the full relative precision of the (small) frequency shift.

The first harmonic ``A1 = (2/T) int_0^T z cos(omega t) dt`` follows from the same map: by
quarter-wave symmetry and integration by parts, with ``tau(theta) = int_0^theta g`` (so that
``omega t = (pi/2)(1 - tau/tau(pi/2))`` is the phase after the peak),

    A1 = (4 Zmax / pi) int_0^{pi/2} cos(pi tau(theta) / (2 tau(pi/2))) cos(theta) dtheta,

on the same pieces (``tau`` of a node beyond ``theta*`` is ``tau(theta*)`` plus the integral
from ``theta*``).

The orbit is confined, and all of this holds, while ``V'(z) = f(z) > 0`` on ``(0, Zmax]``;
bad amplitudes raise ``ValidationError`` (a ``ValueError``) naming the parameter.
"""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .errors import ValidationError

# Gauss-Legendre nodes on [-1, 1], mapped onto each smooth piece of [0, pi/2]; the integrands
# are analytic there, and 64 nodes reach machine precision well inside the confining well.
_X, _W = np.polynomial.legendre.leggauss(64)
# Bracket margin below the edge of the well, where the period becomes infinite.
_EDGE_MARGIN = 1e-6


@dataclass(frozen=True)
class OddPolynomialOscillator:
    """``z'' + w^2 z - a3 z^3 + a5 z^5 - a7 z^7 = 0`` (nondimensional, per rev), optionally with a tangent tail.

    Amplitudes (``peak``, ``amplitude``) are values of ``z``, nondimensional; the
    methods take a number or an array of any shape and return that shape.

    Parameters
    ----------
    w : float
        Linear frequency per rev (``omega_1``), > 0.
    a3, a5, a7 : float, optional
        Projected spring coefficients (``alpha_n Psi1^(n+1)``), default 0.
    tangent_from : float, optional
        ``z_c > 0``: beyond ``|z| > z_c`` the restoring force continues along the tangent of
        the polynomial at ``z_c`` (the elastomer's tangent law); default ``inf``, the
        polynomial everywhere.
    """

    w: float
    a3: float = 0.0
    a5: float = 0.0
    a7: float = 0.0
    tangent_from: float = np.inf

    def __post_init__(self):
        if not self.w > 0:
            raise ValidationError(f"w must be positive, got {self.w!r}", "w")
        if not self.tangent_from > 0:
            raise ValidationError(f"tangent_from must be positive (inf: the polynomial everywhere), got {self.tangent_from!r}",
                                  "tangent_from")

    @property
    def _coefficients(self):
        """``c_k`` of ``p(z) = sum_k c_k z^(2k-1)``, k = 1..4."""
        return np.array([self.w**2, -self.a3, self.a5, -self.a7])

    def _polynomial(self, z):
        """``p(z) = sum_k c_k z^(2k-1)``."""
        z = np.asarray(z, dtype=float)
        return sum(c * z ** (2 * k - 1) for k, c in enumerate(self._coefficients, start=1))

    def _polynomial_slope(self, z):
        """``p'(z) = sum_k (2k-1) c_k z^(2k-2)``."""
        return sum((2 * k - 1) * c * z ** (2 * k - 2) for k, c in enumerate(self._coefficients, start=1))

    def _polynomial_potential(self, z):
        """``V_p(z) = sum_k c_k z^(2k) / (2k)``."""
        z = np.asarray(z, dtype=float)
        return sum(c * z ** (2 * k) / (2 * k) for k, c in enumerate(self._coefficients, start=1))

    def restoring_force(self, z) -> np.ndarray:
        """``f(z)``: ``p(z) = w^2 z - a3 z^3 + a5 z^5 - a7 z^7``, on the tangent beyond ``tangent_from``."""
        z = np.asarray(z, dtype=float)
        zc = self.tangent_from
        if not np.isfinite(zc):
            return self._polynomial(z)
        tangent = np.sign(z) * (self._polynomial(zc) + self._polynomial_slope(zc) * (np.abs(z) - zc))
        return np.where(np.abs(z) <= zc, self._polynomial(z), tangent)

    def potential(self, z) -> np.ndarray:
        """``V(z) = int_0^z f``: ``V_p(z)``, beyond ``tangent_from`` ``V_p(z_c) + p(z_c) d + p'(z_c) d^2/2``, ``d = |z| - z_c``."""
        z = np.asarray(z, dtype=float)
        zc = self.tangent_from
        if not np.isfinite(zc):
            return self._polynomial_potential(z)
        d = np.abs(z) - zc
        tangent = self._polynomial_potential(zc) + self._polynomial(zc) * d + self._polynomial_slope(zc) * d**2 / 2
        return np.where(d <= 0, self._polynomial_potential(z), tangent)

    def well_edge(self) -> float:
        """Smallest ``z > 0`` with ``f(z) = 0`` (``inf`` if none); ``Zmax`` must stay below it."""
        roots = np.roots(self._coefficients[::-1])  # p(z)/z as a polynomial in u = z^2
        real = roots.real[(np.abs(roots.imag) <= 1e-12 * np.abs(roots)) & (roots.real > 0)]
        edge = float(np.sqrt(real.min())) if real.size else np.inf
        zc = self.tangent_from
        if edge <= zc:
            return edge
        # p > 0 on (0, z_c]: the tangent vanishes beyond z_c only if it slopes down
        slope = float(self._polynomial_slope(zc))
        return zc - float(self._polynomial(zc)) / slope if slope < 0 else np.inf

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

    def _split(self, peak):
        """``theta* = arcsin(z_c/Zmax)`` where the orbit reaches ``tangent_from`` (``pi/2`` if it does not)."""
        return np.arcsin(np.minimum(self.tangent_from / peak, 1.0))

    def _nodes(self, peak):
        """Gauss-Legendre nodes and weights on ``[0, theta*]`` then ``[theta*, pi/2]``, ``(P, 128)`` each, and ``theta*``."""
        split = self._split(peak)[:, None]
        theta = np.concatenate([split / 2 * (1 + _X), split + (np.pi / 2 - split) / 2 * (1 + _X)], axis=-1)
        weight = np.concatenate([split / 2 * _W, (np.pi / 2 - split) / 2 * _W], axis=-1)
        return theta, weight, split[:, 0]

    def _integrand(self, peak, theta, split):
        """``delta(theta)`` and ``g(theta) = Zmax / sqrt(2 G)`` at peaks ``peak`` (``(P,)``) and ``theta`` (``(P, ...)``).

        ``split`` (``(P,)``) is ``theta*``: nodes at or below it are on the polynomial. For an
        orbit beyond ``z_c`` the polynomial piece is written
        ``G = [V(Zmax) - V(z_c) + (z_c^2 - z^2) S] / cos^2(theta)`` with
        ``S = (V_p(z_c) - V_p(z)) / (z_c^2 - z^2) = sum_k c_k/(2k) sum_{j<k} z_c^(2j) z^(2(k-1-j))``
        and ``z_c^2 - z^2 = Zmax^2 sin(theta* - theta) sin(theta* + theta)``: positive terms, no
        cancellation, however far beyond ``z_c`` the peak is.
        """
        Z = peak.reshape(peak.shape + (1,) * (theta.ndim - 1))
        s = np.sin(theta)
        s2 = s**2
        delta, partial = 0.0, np.ones_like(s2)  # partial = sum_{j<k} sin^(2j)
        for k, c in enumerate(self._coefficients[1:], start=2):
            partial = partial + s2 ** (k - 1)
            delta = delta + c * Z ** (2 * k - 2) / k * partial / self.w**2
        zc = self.tangent_from
        if np.any(peak > zc):
            top = split.reshape(Z.shape)
            with np.errstate(divide="ignore", invalid="ignore"):  # used only where Zmax > z_c
                z2, zc2 = (Z * s) ** 2, zc**2
                S, partial = 0.0, 0.0  # partial = sum_{j<k} z_c^(2j) z^(2(k-1-j))
                for k, c in enumerate(self._coefficients, start=1):
                    partial = partial * z2 + zc2 ** (k - 1)
                    S = S + c / (2 * k) * partial
                d = np.maximum(Z - zc, 0.0)
                outer_energy = self._polynomial(zc) * d + self._polynomial_slope(zc) * d**2 / 2  # V(Zmax) - V(z_c)
                G = (outer_energy + Z**2 * np.sin(top - theta) * np.sin(top + theta) * S) / (1 - s2)
                inner = 2 * G / (self.w**2 * Z**2) - 1
                linear = (self.restoring_force(Z) + self.restoring_force(Z * s)) / (self.w**2 * Z * (1 + s)) - 1
            delta = np.where(Z > zc, np.where(theta > top, linear, inner), delta)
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
        flat = peak.ravel()
        theta, weight, split = self._nodes(flat)
        delta, _ = self._integrand(flat, theta, split)
        m = 2 / np.pi * np.sum(np.expm1(-0.5 * np.log1p(delta)) * weight, axis=-1)
        return (-self.w * m / (1 + m)).reshape(peak.shape)

    def frequency(self, peak) -> np.ndarray:
        """Exact frequency ``omega = 2 pi / T`` (per rev) of the orbit with peak ``peak`` (as :meth:`frequency_shift`)."""
        return self.w + self.frequency_shift(peak)

    def first_harmonic_amplitude(self, peak) -> np.ndarray:
        """First Fourier cosine coefficient ``A1`` of the orbit with peak ``peak`` (as :meth:`frequency_shift`)."""
        peak = self._peaks(peak)
        flat = peak.ravel()
        theta, weight, split = self._nodes(flat)
        _, g = self._integrand(flat, theta, split)
        n = _X.size
        start_at_split = g[:, :n] @ _W * split / 2  # tau(theta*)
        quarter = np.sum(g * weight, axis=-1)  # tau(pi/2) = T/4
        # tau(theta_i) = tau(a_i) + int_{a_i}^{theta_i} g by Gauss-Legendre, a_i = 0 (inner nodes) or theta* (outer)
        origin = np.concatenate([np.zeros((flat.size, n)), np.repeat(split[:, None], n, axis=1)], axis=-1)
        inner = origin[..., None] + (theta - origin)[..., None] * (1 + _X) / 2
        _, g_inner = self._integrand(flat, inner, split)
        tau = g_inner @ _W * (theta - origin) / 2
        tau[:, n:] += start_at_split[:, None]
        phase = np.cos(np.pi * tau / (2 * quarter[:, None]))
        return (4 * flat / np.pi * np.sum(phase * np.cos(theta) * weight, axis=-1)).reshape(peak.shape)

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
