"""The elastomer alone: describing functions, loss factor, hysteresis loops (spec section 1).

Constitutive law (generated ``elastomer_force``), force ``f`` in N for deformation ``x`` in m
and rate ``xdot`` in m/s::

    f = K1 x - K3 x^3 + K5 x^5 - K7 x^7 + F sgn(xdot) + (h1/omega) xdot

Describing functions for ``x = X cos(theta)``, ``theta = omega t`` (generated
``elastomer_describing_exact`` / ``_published``), in N/m::

    K'(X)  =  1/(pi X) int_0^{2 pi} f cos(theta) dtheta = K1 - 3/4 K3 X^2 + 5/8 K5 X^4 - c7 K7 X^6
    K''(X) = -1/(pi X) int_0^{2 pi} f sin(theta) dtheta = 4 F/(pi X) + h1

with ``c7 = 35/64`` (harmonic balance, ``"exact"``) or the source's ``1/2`` (``"published"``);
the loss factor is ``eta = K''/K'``. The hysteretic element ``(h1/omega) xdot`` gives
``-h1 X sin(theta)`` whatever ``omega`` is, so a loop in the ``(x, f)`` plane and both
describing functions are independent of the frequency; ``omega`` only sets the time axis.

Hysteresis loops (:func:`hysteresis_loop`) drive the law in time: the generated force is
evaluated along ``x = X cos(omega t)``, ``xdot = -X omega sin(omega t)`` at ``N`` instants
``t_k = (k + 1/2) T/N`` of one period, and ``K'``, ``K''`` are recovered from the samples
by the discrete Fourier sums of the two integrals above (:func:`fourier_stiffness`). The
instants avoid ``xdot = 0``, where ``sgn`` jumps, and are symmetric about it, so the
Coulomb element adds nothing to the in-phase sum; its quadrature sum is the midpoint rule
of ``|sin|`` on each half cycle, with relative error ``(2 pi/N)^2/24``.
"""

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from . import contract
from .blade_modes import evaluate_mapped, rotating_modes
from .errors import ValidationError
from .operating_point import blade_alpha, rpm_to_rad_s, stiffness_ratio
from .parameters import ELASTOMER_VARIANTS

#: Elastomer amplitude (m) up to which the polynomial was fitted to bench data.
CALIBRATED_AMPLITUDE_M = 2e-3

def describing_functions(model, amplitude_m, variant=None):
    """``(K', K'')`` in N/m at the amplitudes ``amplitude_m`` (m, array), generated functions.

    ``variant`` is ``"exact"`` or ``"published"`` (default: ``model.describing``).
    """
    variant = variant or model.describing
    if variant not in ELASTOMER_VARIANTS:
        raise ValidationError(f"elastomer variant must be one of {', '.join(ELASTOMER_VARIANTS)}, got {variant!r}")
    amplitude_m = np.asarray(amplitude_m, dtype=float)
    if np.any(amplitude_m <= 0):
        raise ValidationError(f"amplitude must be > 0 m, got {amplitude_m.min():g}")
    k_in, k_quad = evaluate_mapped(contract.describing_function(variant), amplitude_m, model.elastomer_params)
    return k_in[..., 0], k_quad[..., 0]


def equivalent_elastomer(model, amplitude=None):
    """``(K_eq, K'')`` in N/m of the linear elastomer at the nondimensional amplitude ``X = D/L``.

    ``K_eq = K'(X L)``; raises ``ValidationError`` where ``K' <= 0`` (no positive
    equivalent stiffness: the polynomial's negative-stiffness region).
    """
    amplitude = np.asarray(model.amplitude if amplitude is None else amplitude, dtype=float)
    k_eq, k_quad = describing_functions(model, amplitude * model.length)
    if np.any(k_eq <= 0):
        worst = np.min(amplitude[k_eq <= 0]) if amplitude.ndim else float(amplitude)
        raise ValidationError(
            f"amplitude X = {worst:g} (D = {worst * model.length * 1e3:.3g} mm) gives K'(X) <= 0: the elastomer "
            "polynomial has no positive equivalent stiffness there; use a smaller amplitude"
        )
    return k_eq, k_quad


def force(model, x, xdot, omega_rad_s):
    """The law ``f(x, xdot)`` in N (generated ``elastomer_force``, exact ``sgn``); arrays broadcast."""
    (f,) = evaluate_mapped(contract.ELASTOMER_FORCE, x, xdot, omega_rad_s, model.elastomer_params)
    return f[..., 0]


def negative_stiffness_onset(model, search_m=0.02):
    """Smallest deflection ``x > 0`` (m) where the static force ``f(x, 0)`` changes sign.

    Beyond it the secant stiffness ``f(x)/x`` is negative: the polynomial extrapolates into
    negative stiffness. Found by scanning the generated law at ``xdot = 0`` (where ``sgn``
    and the hysteretic term vanish) on 1 um steps up to ``search_m`` and ``brentq``.
    Returns ``inf`` if there is none.
    """
    x = np.arange(1, int(search_m * 1e6) + 1) * 1e-6
    f = force(model, x, 0.0, 1.0)
    change = np.flatnonzero(f <= 0)
    if change.size == 0:
        return np.inf
    k = change[0]
    if k == 0:
        return x[0]
    return brentq(lambda s: float(force(model, s, 0.0, 1.0)), x[k - 1], x[k], xtol=1e-15, rtol=1e-14)


def in_phase_zero(model, variant=None, search_m=0.02):
    """Smallest amplitude ``X`` (m) where ``K'(X)`` changes sign (``inf`` if none below ``search_m``)."""
    X = np.arange(1, int(search_m * 1e6) + 1) * 1e-6
    k_in, _ = describing_functions(model, X, variant)
    change = np.flatnonzero(k_in <= 0)
    if change.size == 0:
        return np.inf
    k = max(change[0], 1)
    return brentq(lambda s: float(describing_functions(model, s, variant)[0]), X[k - 1], X[k], xtol=1e-15, rtol=1e-14)


def working_frequency(model, rpm=None):
    """``omega_e = omega_1 Omega`` (rad/s): first rotating lag frequency of the blade with ``K1``.

    ``rpm`` defaults to the nominal speed ``model.omega_nominal_rad_s``; the blade has the
    elastomer's small-amplitude stiffness ``K1`` (``khat = K1/(m Omega^2 L)``).
    """
    Omega = model.omega_nominal_rad_s if rpm is None else rpm_to_rad_s(rpm)
    modes = rotating_modes(blade_alpha(model, Omega), stiffness_ratio(model, model.K1, Omega), model.xi1, model.xi2, model.modes)
    return float(modes.omega[0] * Omega)


def range_warnings(model, amplitude_m, what="amplitudes"):
    """Warnings for amplitudes beyond the calibrated 2 mm and the negative-stiffness onset."""
    amplitude_m = np.asarray(amplitude_m, dtype=float)
    notes = []
    beyond = amplitude_m > CALIBRATED_AMPLITUDE_M * (1 + 1e-12)
    if np.any(beyond):
        onset = negative_stiffness_onset(model)
        notes.append(
            f"{int(beyond.sum())} {what} exceed {CALIBRATED_AMPLITUDE_M * 1e3:g} mm (largest "
            f"{amplitude_m.max() * 1e3:.3g} mm), the range the elastomer polynomial was fitted to; "
            f"its static stiffness f(x)/x turns negative at {onset * 1e3:.4g} mm"
        )
    return notes


def describing_table(model, amplitude_mm, variant=None):
    """``K'``, ``K''`` and the loss factor ``K''/K'`` at the amplitudes ``amplitude_mm`` (mm).

    Returns a DataFrame with columns ``amplitude_mm, k_in_phase_n_per_m,
    k_quadrature_n_per_m, loss_factor``; ``attrs["warnings"]`` lists amplitudes beyond the
    calibrated range and any where ``K' <= 0`` (the loss factor is then negative or
    unbounded and has no meaning as a damping measure).
    """
    amplitude_mm = np.asarray(amplitude_mm, dtype=float)
    if amplitude_mm.ndim != 1 or amplitude_mm.size == 0 or np.any(amplitude_mm <= 0):
        raise ValidationError("--amplitude-mm must be positive amplitudes in mm, e.g. 0.05:3:0.05")
    k_in, k_quad = describing_functions(model, amplitude_mm * 1e-3, variant)
    with np.errstate(divide="ignore"):
        loss = np.where(k_in != 0, k_quad / np.where(k_in != 0, k_in, 1.0), np.nan)
    frame = pd.DataFrame(
        {"amplitude_mm": amplitude_mm, "k_in_phase_n_per_m": k_in, "k_quadrature_n_per_m": k_quad, "loss_factor": loss}
    )
    notes = range_warnings(model, amplitude_mm * 1e-3)
    if np.any(k_in <= 0):
        first = amplitude_mm[k_in <= 0].min()
        notes.append(
            f"K'(X) <= 0 from {first:g} mm on ({variant or model.describing} variant; it crosses zero at "
            f"{in_phase_zero(model, variant) * 1e3:.4g} mm): the loss factor there is not a damping measure"
            + ("; rows with K' = 0 have an empty loss factor" if np.any(k_in == 0) else "")
        )
    frame.attrs["warnings"] = notes
    return frame


def fourier_stiffness(theta, force_n, amplitude_m):
    """``(K', K'')`` (N/m) from samples of ``f`` at phases ``theta`` uniform over one cycle.

    Discrete forms of ``K' = 1/(pi X) int f cos(theta)`` and
    ``K'' = -1/(pi X) int f sin(theta)``: ``(2/(N X)) sum f_k cos(theta_k)`` and
    ``-(2/(N X)) sum f_k sin(theta_k)``.
    """
    theta = np.asarray(theta, dtype=float)
    force_n = np.asarray(force_n, dtype=float)
    n = theta.shape[-1]
    k_in = 2 / (n * amplitude_m) * np.sum(force_n * np.cos(theta), axis=-1)
    k_quad = -2 / (n * amplitude_m) * np.sum(force_n * np.sin(theta), axis=-1)
    return k_in, k_quad


@dataclass(frozen=True)
class HysteresisLoop:
    """One cycle of ``x = X cos(omega t)`` through the elastomer law.

    ``time_s``, ``deflection_m``, ``rate_m_s``, ``force_n``: the ``N`` samples
    (``t_k = (k + 1/2) T/N``). ``k_in_phase``, ``k_quadrature``: ``K'``, ``K''`` (N/m)
    recovered by :func:`fourier_stiffness`; ``k_in_phase_closed``, ``k_quadrature_closed``:
    the generated describing functions of the same variant. ``dissipated_j``: loop area
    ``oint f dx`` (J per cycle) by the same samples; it equals ``pi X^2 K''``.
    """

    amplitude_m: float
    omega_rad_s: float
    variant: str
    time_s: np.ndarray
    deflection_m: np.ndarray
    rate_m_s: np.ndarray
    force_n: np.ndarray
    k_in_phase: float
    k_quadrature: float
    k_in_phase_closed: float
    k_quadrature_closed: float
    dissipated_j: float


def hysteresis_loop(model, amplitude_m, omega_rad_s, samples=4096, variant=None):
    """Drive the generated ``elastomer_force`` through one cycle; see the module docstring.

    ``amplitude_m`` X (m), ``omega_rad_s`` drive frequency (rad/s, also the hysteretic
    element's ``omega``), ``samples`` N per cycle (even, >= 16). ``variant`` only picks the
    closed-form ``K'`` compared with (the law itself has no variant).
    """
    if not amplitude_m > 0:
        raise ValidationError(f"amplitude must be > 0 m, got {amplitude_m}")
    if not omega_rad_s > 0:
        raise ValidationError(f"frequency must be > 0 rad/s, got {omega_rad_s}")
    if samples < 16 or samples % 2:
        raise ValidationError(f"samples must be an even integer >= 16, got {samples}")
    period = 2 * np.pi / omega_rad_s
    t = (np.arange(samples) + 0.5) * period / samples
    theta = omega_rad_s * t
    x = amplitude_m * np.cos(theta)
    xdot = -amplitude_m * omega_rad_s * np.sin(theta)
    f = force(model, x, xdot, omega_rad_s)
    k_in, k_quad = fourier_stiffness(theta, f, amplitude_m)
    closed_in, closed_quad = describing_functions(model, amplitude_m, variant)
    dissipated = np.sum(f * xdot) * period / samples  # oint f dx = int f xdot dt
    return HysteresisLoop(
        amplitude_m=float(amplitude_m),
        omega_rad_s=float(omega_rad_s),
        variant=variant or model.describing,
        time_s=t,
        deflection_m=x,
        rate_m_s=xdot,
        force_n=f,
        k_in_phase=float(k_in),
        k_quadrature=float(k_quad),
        k_in_phase_closed=float(closed_in),
        k_quadrature_closed=float(closed_quad),
        dissipated_j=float(dissipated),
    )


def loops_frame(loops):
    """The samples of several loops as one DataFrame (the ``hysteresis --out`` CSV).

    Columns ``amplitude_mm, time_s, phase_rad, deflection_mm, rate_mm_s, force_n``.
    """
    frames = [
        pd.DataFrame(
            {
                "amplitude_mm": loop.amplitude_m * 1e3,
                "time_s": loop.time_s,
                "phase_rad": loop.omega_rad_s * loop.time_s,
                "deflection_mm": loop.deflection_m * 1e3,
                "rate_mm_s": loop.rate_m_s * 1e3,
                "force_n": loop.force_n,
            }
        )
        for loop in loops
    ]
    return pd.concat(frames, ignore_index=True)


def c7_difference_table(model, amplitude_mm=(0.5, 1.0, 1.5, 2.0, 2.5)):
    """``K'`` of both variants and their difference ``(35/64 - 1/2) K7 X^6`` at ``amplitude_mm``.

    Columns ``amplitude_mm, k_exact_n_per_m, k_published_n_per_m, difference_n_per_m,
    relative_difference`` (difference over the exact ``K'``).
    """
    X = np.asarray(amplitude_mm, dtype=float) * 1e-3
    exact, _ = describing_functions(model, X, "exact")
    published, _ = describing_functions(model, X, "published")
    return pd.DataFrame(
        {
            "amplitude_mm": X * 1e3,
            "k_exact_n_per_m": exact,
            "k_published_n_per_m": published,
            "difference_n_per_m": published - exact,
            "relative_difference": (published - exact) / exact,
        }
    )
