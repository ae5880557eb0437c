"""The elastomer alone: describing functions, loss factor, hysteresis loops (spec sections 1 and 5).

Constitutive law (generated ``elastomer_force``, ``elastomer_force_tangent``), force ``f``
in N for deformation ``x`` in m and rate ``xdot`` in m/s::

    f = f_s(x) + F sgn(xdot) + (h1/omega) xdot,
    f_s(x) = K1 x - K3 x^3 + K5 x^5 - K7 x^7                        (|x| <= x_c, or model.extrapolation = "polynomial")
    f_s(x) = sgn(x) [f_s(x_c) + f_s'(x_c) (|x| - x_c)]               (|x| > x_c, model.extrapolation = "tangent")

with ``x_c = model.calibrated_deflection_m`` (2 mm), the deflection up to which the polynomial
was fitted. The tangent law is continuous in force and slope; ``f_s'(x_c)`` must be positive
(0.818 MN/m for the spec's parameters), so that it has no negative stiffness beyond ``x_c``.

Describing functions for ``x = X cos(theta)``, ``theta = omega t`` (generated
``elastomer_describing_<variant>[_tangent]``), in N/m::

    K'(X)  =  1/(pi X) int_0^{2 pi} f cos(theta) dtheta = K1 - 3/4 K3 X^2 + 5/8 K5 X^4 - c7 K7 X^6   (X <= x_c)
    K''(X) = -1/(pi X) int_0^{2 pi} f sin(theta) dtheta = 4 F/(pi X) + h1

with ``c7 = 35/64`` (harmonic balance, ``"exact"``) or the source's ``1/2`` (``"published"``);
beyond ``x_c`` the tangent law's ``K'`` is the closed form of the integral split at
``theta_c = arccos(x_c/X)`` (``derive/elastomer.py``, where the published variant of it is
defined); the loss factor is ``eta = K''/K'``. The hysteretic element ``(h1/omega) xdot`` gives
``-h1 X sin(theta)`` whatever ``omega`` is, so a loop in the ``(x, f)`` plane and both
describing functions are independent of the frequency; ``omega`` only sets the time axis.

Hysteresis loops (:func:`hysteresis_loop`) drive the law in time: the generated force is
evaluated along ``x = X cos(omega t)``, ``xdot = -X omega sin(omega t)`` at ``N`` instants
``t_k = (k + 1/2) T/N`` of one period, and ``K'``, ``K''`` are recovered from the samples
by the discrete Fourier sums of the two integrals above (:func:`fourier_stiffness`). The
instants avoid ``xdot = 0``, where ``sgn`` jumps, and are symmetric about it, so the
Coulomb element adds nothing to the in-phase sum; its quadrature sum is the midpoint rule
of ``|sin|`` on each half cycle, with relative error ``(2 pi/N)^2/24``.

Every function here follows ``model.extrapolation`` and ``model.calibrated_deflection_m``.

Units: the functions' dimensional parameters carry the unit in their names
(``amplitude_m``, ``amplitude_mm``, ``frequency_rad_s``); allowed ranges are
``parameters.INPUT_RANGES``. Amplitudes beyond the calibrated ``x_c`` give a
``GroundresWarning`` (``warnings.warn``; the tables also list them in
``attrs["warnings"]``).
"""

from __future__ import annotations

from dataclasses import dataclass
from numbers import Integral
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from . import contract
from .blade_modes import model_modes
from .evaluate import evaluate_mapped
from .errors import ValidationError, warn
from .operating_point import blade_alpha, check_rpm, rpm_to_rad_s, stiffness_ratio
from .parameters import INPUT_RANGES, Model

if TYPE_CHECKING:  # pandas is imported where a table is built: a run's workers do not need it at start
    import pandas as pd

#: Elastomer amplitude (m) up to which the polynomial was fitted to bench data: the default
#: of ``Model.calibrated_deflection_m`` (a model's own value is the one its analyses use).
CALIBRATED_AMPLITUDE_M = Model.__dataclass_fields__["calibrated_deflection_m"].default


def law_inputs(model: Model) -> tuple:
    """The inputs that follow ``params`` in the generated functions of ``model.extrapolation``'s law.

    ``()`` for the polynomial law; ``(x_c,)`` for the tangent law, after checking
    that the polynomial's slope ``f_s'(x_c)`` (generated ``elastomer_spring_tangent``)
    is positive, so that the tangent does not turn into negative stiffness.

    Parameters
    ----------
    model : Model or model_points.ModelPoints
        ``calibrated_deflection_m`` and the elastomer parameters may be given at
        points (NumPy arrays); CasADi expressions are passed through unchecked.

    Returns
    -------
    tuple
        The extra inputs, to pass after ``model.elastomer_params``.

    Raises
    ------
    ValidationError
        Naming ``calibrated_deflection_m`` where ``f_s'(x_c) <= 0``.
    """
    if model.extrapolation == "polynomial":
        return ()
    x_c = model.calibrated_deflection_m
    if isinstance(x_c, (ca.MX, ca.SX)) or isinstance(model.elastomer_params, (ca.MX, ca.SX)):
        return (x_c,)
    _, slope = evaluate_mapped(contract.elastomer_spring("tangent"), x_c, model.elastomer_params, x_c)
    slope = slope[..., 0]
    if not np.all(slope > 0):
        bad = ~(slope > 0)
        where = float(np.broadcast_to(x_c, slope.shape)[bad].flat[0]) if slope.ndim else float(x_c)
        raise ValidationError(
            f"calibrated_deflection_m = {where:g} m: with extrapolation = tangent the polynomial's slope f_s'(x_c) "
            f"there must be > 0 (the law continues with it), got {float(slope[bad].flat[0] if slope.ndim else slope):.4g} N/m; "
            "choose a smaller calibrated_deflection_m", "calibrated_deflection_m")
    return (x_c,)


def spring(model: Model, deflection_m) -> tuple[np.ndarray, np.ndarray]:
    """The static spring force ``f_s(x)`` (N) and its slope ``df_s/dx`` (N/m), generated ``elastomer_spring_<extrapolation>``.

    Parameters
    ----------
    model : Model
        The law (``model.extrapolation``, ``model.calibrated_deflection_m``, ``K1 .. K7``).
    deflection_m : float or array_like
        Deflections ``x`` in m, any shape.

    Returns
    -------
    force_n, stiffness_n_per_m : numpy.ndarray
        Of the shape of ``deflection_m``.
    """
    law_inputs(model)  # the check
    f, k = evaluate_mapped(contract.elastomer_spring(model.extrapolation), deflection_m, model.elastomer_params,
                           model.calibrated_deflection_m)
    return f[..., 0], k[..., 0]


def _check_variant(variant):
    if variant not in contract.DESCRIBING_VARIANTS:
        raise ValidationError(f"variant must be one of {', '.join(contract.DESCRIBING_VARIANTS)}, got {variant!r}", "variant")
    return variant


def _describing(model, amplitude_m, variant):
    """:func:`describing_functions` without the checks."""
    k_in, k_quad = evaluate_mapped(contract.describing_function(variant, model.extrapolation), amplitude_m,
                                   model.elastomer_params, *law_inputs(model))
    return k_in[..., 0], k_quad[..., 0]


def describing_functions(model: Model, amplitude_m, variant: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """In-phase and quadrature stiffness ``K'(X)``, ``K''(X)`` (generated functions).

    Parameters
    ----------
    model : Model
        Supplies ``K1 .. K7, F, h1``, the law beyond ``calibrated_deflection_m``
        (``extrapolation``) and the default variant ``model.describing``.
    amplitude_m : float or array_like
        Amplitudes ``X`` of ``x = X cos(omega t)`` in m, any shape;
        ``1e-9 <= X <= 0.1`` (``INPUT_RANGES["amplitude_m"]``).
    variant : {"exact", "published"}, optional
        ``c7 = 35/64`` (harmonic balance) or the published ``1/2``.

    Returns
    -------
    k_in_phase, k_quadrature : numpy.ndarray
        ``K'`` and ``K''`` in N/m, of the shape of ``amplitude_m``.
    """
    amplitude_m = INPUT_RANGES["amplitude_m"].check("amplitude_m", amplitude_m)
    return _describing(model, amplitude_m, _check_variant(variant or model.describing))


def equivalent_elastomer(model: Model, amplitude=None) -> tuple[np.ndarray, np.ndarray]:
    """Stiffnesses of the equivalent linear elastomer at the nondimensional amplitude ``X = D/L``.

    Parameters
    ----------
    model : Model
    amplitude : float or array_like, optional
        Nondimensional ``X = D/L`` (default ``model.amplitude``); the dimensional
        ``D = X L`` must lie in ``INPUT_RANGES["amplitude_m"]``.

    Returns
    -------
    k_eq, k_quadrature : numpy.ndarray
        ``K_eq = K'(X L)`` and ``K''(X L)`` in N/m.

    Raises
    ------
    ValidationError
        Where ``K' <= 0`` (no positive equivalent stiffness: the polynomial's
        negative-stiffness region; the tangent law has none) or ``D`` is
        outside its range.
    """
    amplitude = np.asarray(model.amplitude if amplitude is None else amplitude, dtype=float)
    deflection = amplitude * model.length
    if not np.all(INPUT_RANGES["amplitude_m"].contains(deflection)):
        worst = deflection[~INPUT_RANGES["amplitude_m"].contains(deflection)].flat[0] if deflection.ndim else float(deflection)
        raise ValidationError(
            f"amplitude X = {worst / model.length:g} gives the elastomer amplitude D = X L = {worst:g} m "
            f"(length {model.length:g} m), outside {INPUT_RANGES['amplitude_m'].describe('D')}", "amplitude"
        )
    k_eq, k_quad = _describing(model, deflection, _check_variant(model.describing))
    if np.any(k_eq <= 0):
        worst = np.min(amplitude[k_eq <= 0]) if amplitude.ndim else float(amplitude)
        raise ValidationError(
            f"amplitude X = {worst:g} (D = {worst * model.length * 1e3:.3g} mm) gives K'(X) <= 0: the elastomer "
            "polynomial has no positive equivalent stiffness there; use a smaller amplitude or extrapolation = tangent", "amplitude"
        )
    return k_eq, k_quad


def force(model: Model, deflection_m, rate_m_s, frequency_rad_s) -> np.ndarray:
    """The law ``f(x, xdot)`` in N (generated ``elastomer_force[_tangent]`` of ``model.extrapolation``, exact ``sgn``).

    Parameters
    ----------
    model : Model
    deflection_m, rate_m_s : float or array_like
        Deflection ``x`` (m) and rate ``xdot`` (m/s); arrays broadcast.
    frequency_rad_s : float or array_like
        The hysteretic element's ``omega`` (rad/s).

    Returns
    -------
    numpy.ndarray
        ``f`` in N, of the broadcast shape.
    """
    (f,) = evaluate_mapped(contract.elastomer_force(model.extrapolation), deflection_m, rate_m_s, frequency_rad_s,
                           model.elastomer_params, *law_inputs(model))
    return f[..., 0]


#: How far :func:`negative_stiffness_onset` looks for the onset, m.
ONSET_SEARCH_M = 0.02
#: The steps of a zero's scan (m): the whole range on the first, then the step that holds the first change of
#: sign on the next, down to the last, the precision of the zero (:func:`first_zero`).
ZERO_STEPS_M = (1e-6, 1e-9, 1e-12, 1e-15)


def first_zero(function, search_m: float) -> float:
    """Smallest ``x`` in ``(0, search_m]`` where ``function(x) <= 0``, to ``ZERO_STEPS_M[-1]`` (1e-15 m); ``inf`` if none.

    ``function`` maps an array of ``x`` (m) to an array of values (the generated law,
    vectorized). It is evaluated on a grid of ``ZERO_STEPS_M[0]`` steps up to
    ``search_m``; then the step ``(x_{k-1}, x_k]`` that holds the first change of
    sign (``function(x_{k-1}) > 0 >= function(x_k)``) on a grid of the next step,
    and so on: the result is the first point of the finest grid at or past the
    zero (the first point of the first grid if ``function`` is not positive
    there). A scan rather than a bracketing solver: the first change of sign of
    the coarse grid, one vectorized evaluation per level (four in all), and no
    SciPy, whose import each of a map's workers would pay at its start.
    """
    x = np.arange(1, int(round(search_m / ZERO_STEPS_M[0])) + 1) * ZERO_STEPS_M[0]
    refinements = zip(ZERO_STEPS_M, ZERO_STEPS_M[1:])
    while True:
        change = np.flatnonzero(np.asarray(function(x)) <= 0)
        if change.size == 0:
            return np.inf
        k = change[0]  # at least 1 on a finer grid, whose first point is above the zero
        refinement = next(refinements, None)
        if k == 0 or refinement is None:
            return float(x[k])
        coarse, fine = refinement
        x = np.linspace(x[k - 1], x[k], round(coarse / fine) + 1)


def negative_stiffness_onset(model: Model, search_m: float = ONSET_SEARCH_M) -> float:
    """Smallest deflection ``x > 0`` (m) where the static force ``f(x, 0)`` changes sign.

    Beyond it the secant stiffness ``f(x)/x`` is negative: the polynomial extrapolates into
    negative stiffness. Found by :func:`first_zero` on the generated law of
    ``model.extrapolation`` at ``xdot = 0`` (where ``sgn`` and the hysteretic term vanish),
    up to ``search_m``, to 1e-15 m. The tangent law with its positive slope has none (unless
    the polynomial itself turns negative below ``x_c``).

    Returns
    -------
    float
        The onset in m, ``inf`` if there is none below ``search_m``.
    """
    return first_zero(lambda x: force(model, x, 0.0, 1.0), search_m)


def in_phase_zero(model: Model, variant: str | None = None, search_m: float = 0.02) -> float:
    """Smallest amplitude where the in-phase stiffness ``K'(X)`` changes sign.

    Parameters
    ----------
    model : Model
    variant : {"exact", "published"}, optional
        Default ``model.describing``.
    search_m : float, optional
        Largest amplitude searched (m), by :func:`first_zero` (to 1e-15 m).

    Returns
    -------
    float
        ``X`` in m, ``inf`` if ``K' > 0`` up to ``search_m``.
    """
    variant = _check_variant(variant or model.describing)
    return first_zero(lambda X: _describing(model, X, variant)[0], search_m)


def working_frequency(model: Model, rpm: float | None = None) -> float:
    """``omega_e = omega_1 Omega`` (rad/s): first rotating lag frequency of the blade with ``K1``.

    Parameters
    ----------
    model : Model
    rpm : float, optional
        Rotor speed (rpm), default the nominal ``model.omega_nominal_rad_s``. The
        blade has the elastomer's small-amplitude stiffness ``K1``
        (``khat = K1/(m Omega^2 L)``).

    Returns
    -------
    float
        ``omega_e`` in rad/s.
    """
    Omega = model.omega_nominal_rad_s if rpm is None else float(rpm_to_rad_s(check_rpm(rpm)))
    modes = model_modes(model, blade_alpha(model, Omega), stiffness_ratio(model, model.K1, Omega))
    return float(modes.omega[0] * Omega)


def range_warnings(model: Model, amplitude_m, what: str = "amplitudes") -> list[str]:
    """Notes for amplitudes beyond the calibrated ``x_c``, with what the law does there.

    The polynomial law: its negative-stiffness onset (2.611 mm); the tangent law: its
    slope beyond ``x_c``, and that it has no onset and keeps ``K' > 0``.

    Parameters
    ----------
    model : Model
    amplitude_m : array_like
        Elastomer amplitudes in m.
    what : str, optional
        What the amplitudes are, for the note.

    Returns
    -------
    list of str
        One note, or none when every amplitude is within ``x_c``.
    """
    amplitude_m = np.asarray(amplitude_m, dtype=float)
    x_c = model.calibrated_deflection_m
    beyond = amplitude_m > x_c * (1 + 1e-12)
    if not np.any(beyond):
        return []
    onset = negative_stiffness_onset(model)
    head = (f"{int(beyond.sum())} {what} exceed {x_c * 1e3:g} mm (largest {amplitude_m.max() * 1e3:.3g} mm), "
            "the range the elastomer polynomial was fitted to; ")
    if model.extrapolation == "polynomial":
        if not np.isfinite(onset):
            return [head + f"its static stiffness f(x)/x stays positive (no negative-stiffness onset up to {ONSET_SEARCH_M * 1e3:g} mm)"]
        return [head + f"its static stiffness f(x)/x turns negative at {onset * 1e3:.4g} mm"]
    _, slope = spring(model, x_c)
    law = f"beyond it the law continues along its tangent (extrapolation = tangent, slope {slope / 1e6:.4g} MN/m)"
    if np.isfinite(onset):
        return [head + law + f"; the polynomial's own static stiffness f(x)/x turns negative at {onset * 1e3:.4g} mm"]
    return [head + law + ", so it has no negative-stiffness onset and K' stays positive"]


def _amplitudes_mm(amplitude_mm):
    """A 1-D float array of allowed amplitudes in mm (a scalar is one amplitude)."""
    amplitude_mm = np.atleast_1d(INPUT_RANGES["amplitude_mm"].check("amplitude_mm", amplitude_mm))
    if amplitude_mm.ndim != 1 or amplitude_mm.size == 0:
        raise ValidationError(f"amplitude_mm must be a number or a 1-D array of them, got shape {amplitude_mm.shape}", "amplitude_mm")
    return amplitude_mm


def describing_table(model: Model, amplitude_mm, variant: str | None = None) -> pd.DataFrame:
    """``K'``, ``K''`` and the loss factor ``K''/K'`` at a list of amplitudes.

    Parameters
    ----------
    model : Model
    amplitude_mm : float or 1-D array_like
        Amplitudes ``X`` in mm, ``1e-6 <= X <= 100`` (``INPUT_RANGES["amplitude_mm"]``).
    variant : {"exact", "published"}, optional
        Default ``model.describing``.

    Returns
    -------
    pandas.DataFrame
        Columns ``amplitude_mm, k_in_phase_n_per_m, k_quadrature_n_per_m,
        loss_factor``. ``attrs["warnings"]`` lists amplitudes beyond the
        calibrated range and any where ``K' <= 0`` (the loss factor is then
        negative or unbounded and is no damping measure; empty where ``K' = 0``);
        each is also issued as a ``GroundresWarning``.
    """
    amplitude_mm = _amplitudes_mm(amplitude_mm)
    variant = _check_variant(variant or model.describing)
    k_in, k_quad = _describing(model, amplitude_mm * 1e-3, variant)
    with np.errstate(divide="ignore"):
        loss = np.where(k_in != 0, k_quad / np.where(k_in != 0, k_in, 1.0), np.nan)
    import pandas as pd

    frame = pd.DataFrame(
        {"amplitude_mm": amplitude_mm, "k_in_phase_n_per_m": k_in, "k_quadrature_n_per_m": k_quad, "loss_factor": loss}
    )
    notes = range_warnings(model, amplitude_mm * 1e-3)
    if np.any(k_in <= 0):
        first = amplitude_mm[k_in <= 0].min()
        notes.append(
            f"K'(X) <= 0 from {first:g} mm on ({variant} variant; it crosses zero at "
            f"{in_phase_zero(model, variant) * 1e3:.4g} mm): the loss factor there is not a damping measure"
            + ("; rows with K' = 0 have an empty loss factor" if np.any(k_in == 0) else "")
        )
    frame.attrs["warnings"] = notes
    warn(notes)
    return frame


def fourier_stiffness(theta, force_n, amplitude_m) -> tuple[np.ndarray, np.ndarray]:
    """``(K', K'')`` (N/m) from samples of ``f`` at phases ``theta`` uniform over one cycle.

    Discrete forms of ``K' = 1/(pi X) int f cos(theta)`` and
    ``K'' = -1/(pi X) int f sin(theta)``: ``(2/(N X)) sum f_k cos(theta_k)`` and
    ``-(2/(N X)) sum f_k sin(theta_k)``, over the last axis of ``theta`` and
    ``force_n`` (N); ``amplitude_m`` is ``X`` in m.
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
    ``extrapolation``: the law's beyond the calibrated deflection (the model's).
    """

    amplitude_m: float
    frequency_rad_s: float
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
    extrapolation: str = "polynomial"

    def _relative(self, loop, closed):
        # over the closed form itself, or over |K' + i K''| where that is 0 (F = h1 = 0 has K'' = 0)
        scale = abs(closed) or np.hypot(self.k_in_phase_closed, self.k_quadrature_closed)
        return (loop - closed) / scale if scale else loop - closed

    @property
    def in_phase_error(self) -> float:
        """``(K'_loop - K'_closed) / |K'_closed|`` (over ``|K' + i K''|`` where ``K'_closed = 0``)."""
        return self._relative(self.k_in_phase, self.k_in_phase_closed)

    @property
    def quadrature_error(self) -> float:
        """``(K''_loop - K''_closed) / |K''_closed|`` (over ``|K' + i K''|`` where ``K''_closed = 0``)."""
        return self._relative(self.k_quadrature, self.k_quadrature_closed)


def _check_samples(samples):
    if not isinstance(samples, Integral) or isinstance(samples, bool) or samples % 2:
        raise ValidationError(f"samples must be an even integer, got {samples!r}", "samples")
    INPUT_RANGES["samples"].check("samples", samples)
    return int(samples)


def _loop(model, amplitude_m, frequency_rad_s, samples, variant):
    """:func:`hysteresis_loop` without the checks."""
    period = 2 * np.pi / frequency_rad_s
    t = (np.arange(samples) + 0.5) * period / samples
    theta = frequency_rad_s * t
    x = amplitude_m * np.cos(theta)
    xdot = -amplitude_m * frequency_rad_s * np.sin(theta)
    f = force(model, x, xdot, frequency_rad_s)
    k_in, k_quad = fourier_stiffness(theta, f, amplitude_m)
    closed_in, closed_quad = _describing(model, amplitude_m, variant)
    dissipated = np.sum(f * xdot) * period / samples  # oint f dx = int f xdot dt
    return HysteresisLoop(
        amplitude_m=float(amplitude_m),
        frequency_rad_s=float(frequency_rad_s),
        variant=variant,
        time_s=t,
        deflection_m=x,
        rate_m_s=xdot,
        force_n=f,
        k_in_phase=float(k_in),
        k_quadrature=float(k_quad),
        k_in_phase_closed=float(closed_in),
        k_quadrature_closed=float(closed_quad),
        dissipated_j=float(dissipated),
        extrapolation=model.extrapolation,
    )


def _scalar(name, value):
    if np.ndim(value) != 0:
        raise ValidationError(f"{name} must be one number (one loop), got an array of shape {np.shape(value)}; "
                              "hysteresis_loops takes several amplitudes", name)
    return value


def hysteresis_loop(model: Model, amplitude_m: float, frequency_rad_s: float, samples: int = 4096,
                    variant: str | None = None) -> HysteresisLoop:
    """Drive the generated ``elastomer_force`` through one cycle; see the module docstring.

    Parameters
    ----------
    model : Model
    amplitude_m : float
        One amplitude ``X`` in m, ``1e-9 <= X <= 0.1`` (1.5 mm is ``1.5e-3``).
    frequency_rad_s : float
        Drive frequency ``omega`` in rad/s, also the hysteretic element's ``omega``;
        ``1e-3 <= omega <= 1e6``. The loop in the ``(x, f)`` plane does not depend on it.
    samples : int, optional
        ``N`` per cycle, even, ``16 <= N <= 1048576``.
    variant : {"exact", "published"}, optional
        Only picks the closed-form ``K'`` compared with (the law itself has no variant).

    Returns
    -------
    HysteresisLoop
    """
    amplitude_m = INPUT_RANGES["amplitude_m"].check("amplitude_m", _scalar("amplitude_m", amplitude_m))
    frequency_rad_s = INPUT_RANGES["frequency_rad_s"].check("frequency_rad_s", _scalar("frequency_rad_s", frequency_rad_s))
    samples = _check_samples(samples)
    return _loop(model, amplitude_m, frequency_rad_s, samples, _check_variant(variant or model.describing))


def hysteresis_loops(model: Model, amplitude_mm, frequency_rad_s: float | None = None, samples: int = 4096,
                     variant: str | None = None) -> list[HysteresisLoop]:
    """:func:`hysteresis_loop` at several amplitudes given in mm (the ``hysteresis`` command).

    Parameters
    ----------
    model : Model
    amplitude_mm : float or 1-D array_like
        Amplitudes ``X`` in mm, ``1e-6 <= X <= 100``; those beyond the calibrated
        ``x_c`` give a ``GroundresWarning``.
    frequency_rad_s : float, optional
        Drive frequency (rad/s), default :func:`working_frequency` of ``model``.
    samples : int, optional
        Samples per cycle, even, ``16 <= N <= 1048576``.
    variant : {"exact", "published"}, optional

    Returns
    -------
    list of HysteresisLoop
        One per amplitude, in order.
    """
    amplitude_mm = _amplitudes_mm(amplitude_mm)
    if frequency_rad_s is None:
        frequency_rad_s = working_frequency(model)
    frequency_rad_s = INPUT_RANGES["frequency_rad_s"].check("frequency_rad_s", _scalar("frequency_rad_s", frequency_rad_s))
    samples = _check_samples(samples)
    variant = _check_variant(variant or model.describing)
    warn(range_warnings(model, amplitude_mm * 1e-3))
    return [_loop(model, a, frequency_rad_s, samples, variant) for a in amplitude_mm * 1e-3]


def loops_frame(loops) -> pd.DataFrame:
    """The samples of several :class:`HysteresisLoop` as one DataFrame (the ``hysteresis --out`` CSV).

    Columns ``amplitude_mm, time_s, phase_rad, deflection_mm, rate_mm_s, force_n``.
    """
    import pandas as pd

    frames = [
        pd.DataFrame(
            {
                "amplitude_mm": loop.amplitude_m * 1e3,
                "time_s": loop.time_s,
                "phase_rad": loop.frequency_rad_s * loop.time_s,
                "deflection_mm": loop.deflection_m * 1e3,
                "rate_mm_s": loop.rate_m_s * 1e3,
                "force_n": loop.force_n,
            }
        )
        for loop in loops
    ]
    return pd.concat(frames, ignore_index=True)


def c7_difference_table(model: Model, amplitude_mm=(0.5, 1.0, 1.5, 2.0, 2.5)) -> pd.DataFrame:
    """``K'`` of both variants and their difference at ``amplitude_mm``.

    The difference is ``(1/2 - 35/64) K7 X^6`` below ``x_c`` (and everywhere with the
    polynomial law); beyond ``x_c`` the tangent law's variants differ as
    ``derive/elastomer.py`` defines them. Columns ``amplitude_mm, k_exact_n_per_m, k_published_n_per_m, difference_n_per_m,
    relative_difference`` (difference over the exact ``K'``).
    """
    X = _amplitudes_mm(amplitude_mm) * 1e-3
    exact, _ = _describing(model, X, "exact")
    published, _ = _describing(model, X, "published")
    import pandas as pd

    return pd.DataFrame(
        {
            "amplitude_mm": X * 1e3,
            "k_exact_n_per_m": exact,
            "k_published_n_per_m": published,
            "difference_n_per_m": published - exact,
            "relative_difference": (published - exact) / exact,
        }
    )
