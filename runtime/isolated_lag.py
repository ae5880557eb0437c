"""Isolated lag dynamics of the rotating blade: frequency against amplitude (spec section 2).

Nondimensional as in the spec: ``tau = Omega t``, frequencies per rev, ``v = vbar/L``. At a
rotor speed ``Omega`` (rad/s):

    alpha  = alpha_nominal (Omega_nominal/Omega)^2,   khat   = K1/(m Omega^2 L),
    alpha3 = K3 L/(m Omega^2),  alpha5 = K5 L^3/(m Omega^2),  alpha7 = K7 L^5/(m Omega^2).

The linear modes are the blade's rotating modes with the elastomer's small-amplitude stiffness
``K1`` in the model's basis (``blade_modes.model_modes``: Rayleigh-Ritz on ``modes``
cantilever functions, or ``elements`` finite elements), mass-normalised; ``omega_i`` per rev,
``Psi_i`` the elastomer deformation and ``phi_i(1)`` the tip deflection of mode ``i``.

Amplitudes. ``A`` is the *first-harmonic amplitude of the modal coordinate*:
``z_i(tau) = A cos(omega tau) + (harmonics 3, 5, 7)``. The tip amplitude used by the CLI is
the nondimensional ``v_tip = |phi_i(1)| A`` (the tip deflection's first harmonic is
``L |phi_i(1)| A`` in m), and the elastomer's first-harmonic deflection is ``L |Psi_i| A``.

Three frequencies of the single-mode oscillator
``z'' + w^2 z - a3 z^3 + a5 z^5 - a7 z^7 = 0`` (``w = omega_i``, ``a3 = alpha3 Psi_i^4``,
``a5 = alpha5 Psi_i^6``, ``a7 = alpha7 Psi_i^8``, generated ``isolated_lag_single_mode``):

- perturbation: multiple scales, generated ``isolated_lag_frequency_amplitude_<order>``;
- exact: the energy integral (``oscillator.OddPolynomialOscillator``), defined while the
  potential well confines the orbit (``f(z) > 0`` on ``(0, Zmax]``); with the elastomer's
  tangent law (``model.extrapolation = "tangent"``) the modal force continues on its tangent
  beyond ``z_c = x_c/(L |Psi_i|)``, the modal amplitude at which the elastomer deflection
  reaches ``x_c = model.calibrated_deflection_m``, and the well never ends;
- time integration (:func:`free_vibration`) of the ``n``-mode equations
  ``isolated_lag_modal_<n>`` (all modes coupled through ``Delta = sum Psi_j z_j``), released
  from rest with mode ``i`` at the peak whose single-mode orbit has first harmonic ``A``;
  the frequency comes from the downward zero crossings of ``z_i`` and the measured first
  harmonic from its Fourier coefficient over the whole periods between them.

The multiple-scales series and the modal equations of the time integration are those of the
polynomial spring. With the tangent law they describe an orbit only while its elastomer
deflection stays within ``x_c``: :func:`frequency_amplitude` leaves them empty (NaN) beyond
(the series where the single-mode peak passes ``z_c``, the time integration where the run's
deflection ``L sum_j Psi_j z_j`` does), and says so. The exact frequency follows the
tangent law everywhere.

Where the perturbation series is used beyond its reach, :func:`frequency_amplitude`
leaves it empty (NaN) and says why: the expansion is
``omega = w + omega_1 + omega_2 + omega_3`` with ``omega_n`` of order ``eps^n``
(:func:`perturbation_terms`), and it is taken as asymptotic only while its last retained
correction is smaller than the one before it, ``|omega_3| <= |omega_2|``, and the
frequency is positive.

Scalars and arrays: ``rpm``, ``mode``, ``order``, ``integrate`` and ``peak`` are scalars;
amplitudes (``tip_amplitude``, ``amplitude``) are 1-D arrays (a scalar is one row).
``tip_amplitude`` is nondimensional (tip deflection over ``L``), ``A`` the nondimensional
modal amplitude; frequencies are per rev. Warnings are ``GroundresWarning``s
(``warnings.warn``), also listed in the result's ``attrs["warnings"]``.
"""

from dataclasses import dataclass
from functools import lru_cache
from numbers import Integral

import casadi as ca
import numpy as np
import pandas as pd

from . import contract, generated
from .blade_modes import model_modes
from .evaluate import evaluate_mapped
from .elastomer import CALIBRATED_AMPLITUDE_M, law_inputs, negative_stiffness_onset
from .errors import ValidationError, warn
from .operating_point import blade_alpha, check_rpm, rpm_to_rad_s, spring_coefficients, stiffness_ratio
from .oscillator import OddPolynomialOscillator
from .parameters import INPUT_RANGES, Model
from .timedomain.forms import casadi_ode, integrator

#: Spring truncations (highest power of the force).
ORDERS = contract.SPRING_ORDERS

#: Default number of modes of the time integration (at most :func:`max_modes`).
N_MODES_MAX = contract.ISOLATED_LAG_MODES_MAX

#: Order in ``eps`` of the multiple-scales expansion (``derive/multiple_scales.py``).
PERTURBATION_ORDER = 3


def max_modes() -> int:
    """Most modes ``n`` with emitted nonlinear modal equations ``isolated_lag_modal_<n>``."""
    names = generated.manifest()["functions"]
    n = 0
    while contract.isolated_lag_modal(n + 1) in names:
        n += 1
    return n


def nominal_rpm(model: Model) -> float:
    """The nominal rotor speed ``omega_nominal_rad_s`` in rpm (32.8 rad/s = 313.2 rpm)."""
    return model.omega_nominal_rad_s * 60 / (2 * np.pi)


@dataclass(frozen=True)
class IsolatedBlade:
    """The nondimensional isolated blade at one rotor speed.

    ``omega``, ``Psi``, ``tip``: frequency (per rev), elastomer deformation and tip
    deflection ``phi_i(1)`` of each mode of the model's blade basis, ascending (the
    ``modes`` Ritz modes, or the lowest ``blade_modes.FE_MODES_KEPT`` of the finite elements).
    ``calibrated_deflection_m``: ``x_c`` (m); ``tangent_from_m``: the elastomer deflection
    beyond which its spring continues on its tangent (``x_c`` for the tangent law, ``inf``
    for the polynomial).
    """

    rpm: float
    Omega: float
    length: float
    alpha: float
    khat: float
    alpha3: float
    alpha5: float
    alpha7: float
    omega: np.ndarray
    Psi: np.ndarray
    tip: np.ndarray
    calibrated_deflection_m: float = CALIBRATED_AMPLITUDE_M
    tangent_from_m: float = np.inf

    def spring(self, order=7):
        """``(alpha3, alpha5, alpha7)`` with the terms above ``order`` set to zero."""
        _check_order(order)
        return (self.alpha3, self.alpha5 if order >= 5 else 0.0, self.alpha7 if order >= 7 else 0.0)


def _check_integer(name, value, low, high, note=""):
    """``value`` as an int if it is an integer with ``low <= value <= high``, else ``ValidationError``."""
    if not isinstance(value, Integral) or isinstance(value, bool) or not low <= value <= high:
        raise ValidationError(f"{name} must be an integer with {low} <= {name} <= {high}{note}, got {value!r}", name)
    return int(value)


def _check_order(order):
    if not isinstance(order, Integral) or order not in ORDERS:
        raise ValidationError(f"order must be one of {', '.join(map(str, ORDERS))}, got {order!r}", "order")
    return int(order)


def isolated_blade(model: Model, rpm: float | None = None) -> IsolatedBlade:
    """The nondimensional isolated blade of ``model`` at one rotor speed.

    Parameters
    ----------
    model : Model
    rpm : float, optional
        Rotor speed (rpm), one number within ``operating_point.RPM_RANGE``;
        default the nominal ``model.omega_nominal_rad_s``.

    Returns
    -------
    IsolatedBlade
    """
    if rpm is not None and np.ndim(rpm) != 0:
        raise ValidationError(f"rpm must be one rotor speed, got an array of shape {np.shape(rpm)}", "rpm")
    rpm = nominal_rpm(model) if rpm is None else float(check_rpm(rpm, "rpm"))
    Omega = float(rpm_to_rad_s(rpm))
    alpha, khat = float(blade_alpha(model, Omega)), float(stiffness_ratio(model, model.K1, Omega))
    alpha3, alpha5, alpha7 = (float(a) for a in spring_coefficients(model, Omega))
    law_inputs(model)  # the tangent law's slope at x_c is checked
    modes = model_modes(model, alpha, khat)
    tip, _, _ = modes.values(1.0)
    return IsolatedBlade(
        rpm=rpm,
        Omega=Omega,
        length=model.length,
        alpha=alpha,
        khat=khat,
        alpha3=alpha3,
        alpha5=alpha5,
        alpha7=alpha7,
        omega=modes.omega,
        Psi=modes.Psi,
        tip=tip,
        calibrated_deflection_m=model.calibrated_deflection_m,
        tangent_from_m=model.calibrated_deflection_m if model.extrapolation == "tangent" else np.inf,
    )


def _check_mode(blade, mode):
    return _check_integer("mode", mode, 1, len(blade.omega), " (the modes of the blade basis)")


def single_mode(blade: IsolatedBlade, mode: int = 1, order: int = 7) -> OddPolynomialOscillator:
    """The conservative single-mode oscillator ``z'' + w^2 z - a3 z^3 + a5 z^5 - a7 z^7 = 0`` of one mode.

    Parameters
    ----------
    blade : IsolatedBlade
    mode : int, optional
        ``1 <= mode <= len(blade.omega)``.
    order : {3, 5, 7}, optional
        Spring truncation.

    Returns
    -------
    OddPolynomialOscillator
        ``w = omega_mode``, ``a_n = alpha_n Psi_mode^(n+1)`` (generated ``isolated_lag_single_mode``);
        with the tangent law ``tangent_from = x_c / (L |Psi_mode|)``.
    """
    mode = _check_mode(blade, mode)
    a3, a5, a7 = (float(c) for c in generated.load(contract.ISOLATED_LAG_SINGLE_MODE)(blade.Psi[mode - 1], *blade.spring(order)))
    tangent_from = blade.tangent_from_m / (blade.length * abs(float(blade.Psi[mode - 1])))
    return OddPolynomialOscillator(float(blade.omega[mode - 1]), a3, a5, a7, tangent_from)


def perturbation_frequency(oscillator: OddPolynomialOscillator, amplitude, order: int = 7) -> np.ndarray:
    """Multiple-scales ``omega_N(A)`` per rev (generated), the whole series wherever it is asymptotic or not.

    Parameters
    ----------
    oscillator : OddPolynomialOscillator
    amplitude : float or array_like
        First-harmonic amplitudes ``A`` of the modal coordinate (nondimensional).
    order : {3, 5, 7}
        Spring truncation.

    Returns
    -------
    numpy.ndarray
        ``w + omega_1 + omega_2 + omega_3`` per rev, of the shape of ``amplitude``.
    """
    o = oscillator
    (omega,) = evaluate_mapped(contract.frequency_amplitude(_check_order(order)), o.w, o.a3, o.a5, o.a7, amplitude)
    return omega[..., 0]


@lru_cache(maxsize=None)
def _perturbation_terms_function(order):
    """``(w, a3, a5, a7, A) -> (omega_1, omega_2, omega_3)`` from the generated ``omega_N(A)``.

    The expansion's bookkeeping is ``a3 ~ eps``, ``a5 ~ eps^2``, ``a7 ~ eps^3``, so
    ``g(eps) = omega_N(w, eps a3, eps^2 a5, eps^3 a7, A)`` is the series with its orders
    separated: a polynomial of degree 3 in ``eps`` whose coefficients are the corrections,
    ``omega_n = g^(n)(0)/n!``. CasADi differentiates the serialized function exactly (no
    differencing), and the degree is checked.
    """
    generated_omega = generated.load(contract.frequency_amplitude(order), "casadi")
    w, a3, a5, a7, A, eps = (ca.SX.sym(name) for name in ("w", "a3", "a5", "a7", "A", "eps"))
    derivative = generated_omega(w, eps * a3, eps**2 * a5, eps**3 * a7, A)
    terms = []
    for n in range(1, PERTURBATION_ORDER + 2):
        derivative = ca.jacobian(derivative, eps) / n
        terms.append(ca.substitute(derivative, eps, 0))
    if not ca.simplify(terms.pop()).is_zero():
        raise ArithmeticError(f"{generated_omega.name()} is not a polynomial of degree {PERTURBATION_ORDER} in eps")
    return ca.Function(f"{generated_omega.name()}_terms", [w, a3, a5, a7, A], [ca.vertcat(*terms)])


def perturbation_terms(oscillator: OddPolynomialOscillator, amplitude, order: int = 7) -> np.ndarray:
    """The corrections ``omega_1, omega_2, omega_3`` (per rev) of the multiple-scales series, by order in ``eps``.

    ``perturbation_frequency = w + omega_1 + omega_2 + omega_3``; ``omega_n`` is the
    ``A^(2n)`` part (``omega_1 = -3 a3 A^2/(8 w)``, see ``docs/theory/multiple_scales.md``).

    Parameters
    ----------
    oscillator : OddPolynomialOscillator
    amplitude : float or array_like
        First-harmonic amplitudes ``A`` (nondimensional).
    order : {3, 5, 7}
        Spring truncation.

    Returns
    -------
    numpy.ndarray
        Shape ``amplitude.shape + (3,)``: ``[..., n - 1]`` is ``omega_n``.
    """
    o = oscillator
    (terms,) = evaluate_mapped(_perturbation_terms_function(_check_order(order)), o.w, o.a3, o.a5, o.a7, amplitude)
    return terms


def exact_frequency(oscillator: OddPolynomialOscillator, amplitude) -> tuple[np.ndarray, np.ndarray]:
    """Exact frequency of the single-mode oscillator by the energy integral.

    Parameters
    ----------
    oscillator : OddPolynomialOscillator
    amplitude : 1-D array_like
        First-harmonic amplitudes ``A >= 0`` (nondimensional).

    Returns
    -------
    omega : numpy.ndarray
        Per rev; ``w`` at ``A = 0``, ``NaN`` where no confined orbit has that first
        harmonic (outside the potential well).
    confined : numpy.ndarray of bool
        Where ``omega`` exists.
    """
    amplitude = np.asarray(amplitude, dtype=float)
    omega = np.full(amplitude.shape, np.nan)
    confined = np.zeros(amplitude.shape, dtype=bool)
    for k, a in enumerate(amplitude):
        if a == 0:
            omega[k], confined[k] = oscillator.w, True
            continue
        try:
            omega[k] = float(oscillator.frequency_at_first_harmonic(a))
            confined[k] = True
        except ValidationError:
            pass
    return omega, confined


def coupling_shift(blade: IsolatedBlade, amplitude, modes: int, mode: int = 1) -> np.ndarray:
    """Leading frequency shift (per rev) of mode ``mode`` by its coupling to the other ``modes - 1``.

    Generated ``isolated_lag_coupling_<modes>`` (harmonic balance, ``O(alpha3^2 A^4)``, see
    ``derive.isolated_lag.coupling_correction``) with the modes ordered so that ``mode``
    comes first. ``single-mode frequency + coupling_shift`` approximates the ``modes``-mode
    free vibration at small amplitudes.

    Parameters
    ----------
    blade : IsolatedBlade
    amplitude : float or array_like
        First-harmonic ``A`` of ``z_mode`` (nondimensional).
    modes : int
        Modes coupled, ``1 <= modes <= min(8, len(blade.omega))`` (1: no shift).
    mode : int, optional
        The mode shifted, ``1 <= mode <= modes``.

    Returns
    -------
    numpy.ndarray
        The shift per rev, of the shape of ``amplitude``.
    """
    if modes == 1:
        return np.zeros_like(np.asarray(amplitude, dtype=float))
    if not 2 <= modes <= min(max_modes(), len(blade.omega)) or not 1 <= mode <= modes:
        raise ValidationError(f"coupling needs 2 <= modes <= {min(max_modes(), len(blade.omega))} and 1 <= mode <= modes, "
                              f"got modes={modes}, mode={mode}", ("modes", "mode"))
    order = [mode - 1] + [j for j in range(modes) if j != mode - 1]
    (shift,) = evaluate_mapped(contract.isolated_lag_coupling(modes), blade.omega[order], blade.Psi[order], blade.alpha3, amplitude)
    return shift[..., 0]


@dataclass(frozen=True)
class FreeVibration:
    """Free vibration of the ``n``-mode equations released from rest in one mode.

    ``success``/``message``: whether the integration finished and the started mode
    crossed zero often enough. ``tau``, ``z``, ``zdot``: output grid (nondimensional time)
    and modal coordinates ``(len(tau), n)``. ``frequency``: per rev, from the downward zero
    crossings of the started mode; ``modal_amplitude``: its measured first-harmonic
    amplitude; ``periods``: whole periods between the first and last crossing used.
    """

    success: bool
    message: str
    mode: int
    modes: int
    peak: float
    tau: np.ndarray
    z: np.ndarray
    zdot: np.ndarray
    frequency: float
    modal_amplitude: float
    periods: int


def _integrator(n, grid, reltol):
    """A CVODES integrator of the ``n``-mode equations on ``grid`` (built and cached by ``timedomain.forms.integrator``).

    State ``[z, zdot]``, parameters ``[omega (n), Psi (n), alpha3, alpha5, alpha7]``. The
    right-hand side is the serialized (``casadi`` backend) ``isolated_lag_modal_<n>``,
    called on SX so that CVODES gets its exact Jacobian by automatic differentiation.
    """

    def oracle():
        rhs = generated.load(contract.isolated_lag_modal(n), "casadi")
        x = ca.SX.sym("x", 2 * n)
        p = ca.SX.sym("p", 2 * n + 3)
        zddot = rhs(p[:n], p[n : 2 * n], p[2 * n], p[2 * n + 1], p[2 * n + 2], x[:n], x[n:])
        return casadi_ode(ca.SX.sym("t"), x, p, ca.vertcat(x[n:], zddot))

    # max_num_steps bounds the steps between two output times (about 12 are needed): an orbit
    # that leaves the well blows up in finite time and fails fast instead of grinding on.
    integrator_, _ = integrator(
        f"isolated_lag_{n}", "cvodes", oracle, grid, key=("isolated_lag", n), rtol=reltol, atol=reltol * 1e-4,
        max_num_steps=5000, linear_multistep_method="adams", disable_internal_warnings=True,
    )
    return integrator_


def _hermite(t, y, dy, query):
    """Cubic Hermite interpolant of samples ``y`` with slopes ``dy`` on the uniform ``t``: value and slope at ``query``."""
    h = t[1] - t[0]
    k = np.clip(((query - t[0]) // h).astype(int), 0, t.size - 2)
    s = (query - t[k]) / h
    value = ((2 * s**3 - 3 * s**2 + 1) * y[k] + (s**3 - 2 * s**2 + s) * h * dy[k]
             + (3 * s**2 - 2 * s**3) * y[k + 1] + (s**3 - s**2) * h * dy[k + 1])
    slope = ((6 * s**2 - 6 * s) * (y[k] - y[k + 1]) / h + (3 * s**2 - 4 * s + 1) * dy[k]
             + (3 * s**2 - 2 * s) * dy[k + 1])
    return value, slope


def _downward_crossings(t, y, dy):
    """Times where ``y`` crosses zero downwards, refined by Newton on the Hermite cubic of each step."""
    k = np.flatnonzero((y[:-1] > 0) & (y[1:] <= 0))
    root = t[k] - y[k] / np.where(dy[k] < 0, dy[k], -1.0)
    for _ in range(6):
        root = np.clip(root, t[k], t[k + 1])
        value, slope = _hermite(t, y, dy, root)
        root = root - value / np.where(slope < 0, slope, -1.0)
    return np.clip(root, t[k], t[k + 1])


def _condensed_start(blade, peak, modes, mode, order):
    """Modal coordinates at rest with ``z_mode = peak`` and every other mode in static equilibrium.

    Solves ``z_j'' = 0`` (generated accelerations) for ``j != mode`` at fixed ``z_mode`` by
    Newton (CasADi ``rootfinder``, exact Jacobian), starting from zero. Returns ``None``
    when Newton fails (no static equilibrium of the other modes at that amplitude).
    """
    x0 = np.zeros(modes)
    x0[mode - 1] = peak
    if modes == 1:
        return x0
    rhs = generated.load(contract.isolated_lag_modal(modes), "casadi")
    others = [j for j in range(modes) if j != mode - 1]
    free = ca.SX.sym("free", modes - 1)
    fixed = ca.SX.sym("fixed")
    z = ca.SX.zeros(modes)
    z[mode - 1] = fixed
    for k, j in enumerate(others):
        z[j] = free[k]
    zddot = rhs(blade.omega[:modes], blade.Psi[:modes], *blade.spring(order), z, ca.SX.zeros(modes))
    residual = ca.Function("residual", [free, fixed], [zddot[others]])
    solver = ca.rootfinder("condense", "newton", residual, {"abstol": 1e-15, "max_iter": 100, "error_on_fail": True})
    try:
        x0[others] = np.asarray(solver(np.zeros(modes - 1), peak)).ravel()
    except RuntimeError:
        return None
    return x0


def free_vibration(blade: IsolatedBlade, peak: float, modes: int = N_MODES_MAX, mode: int = 1, order: int = 7, periods: int = 20,
                   points_per_period: int = 200, reltol: float = 1e-11, start: str = "condensed") -> FreeVibration:
    """Integrate the ``modes``-mode equations released from rest with ``z_mode(0) = peak``.

    ``start="condensed"`` (default) puts every other mode at its static equilibrium under
    the nonlinear spring (:func:`_condensed_start`), so that only the slow oscillation of
    mode ``mode`` is started; ``start="mode"`` starts the others at zero, which at large
    amplitudes releases the elastomer's nonlinear force suddenly onto the high modes (large
    ``Psi_j``) and starts a fast transient. CVODES (Adams, ``reltol``,
    ``abstol = 1e-4 reltol``) over ``periods`` periods of the linear mode, output every
    ``1/points_per_period`` of one.

    Parameters
    ----------
    blade : IsolatedBlade
    peak : float
        ``z_mode(0) > 0``, nondimensional.
    modes : int, optional
        Modes integrated, ``1 <= modes <= min(8, len(blade.omega))``.
    mode : int, optional
        The mode started, ``1 <= mode <= modes``.
    order : {3, 5, 7}, optional
        Spring truncation.
    periods, points_per_period : int, optional
        Length of the run and output density, in periods of the linear mode.
    reltol : float, optional
        CVODES relative tolerance.
    start : {"condensed", "mode"}, optional

    Returns
    -------
    FreeVibration
        A failed run (no equilibrium to start from, CVODES failure, an orbit that leaves
        the well) comes back with ``success = False`` and its ``message``.
    """
    modes = _check_integer("modes", modes, 1, min(max_modes(), len(blade.omega)), " (emitted modal equations and the modes of the blade basis)")
    mode = _check_integer("mode", mode, 1, modes, " (the integrated modes)")
    order = _check_order(order)
    if np.ndim(peak) != 0 or not peak > 0:
        raise ValidationError(f"peak must be one number > 0, got {peak!r}", "peak")
    if start not in ("condensed", "mode"):
        raise ValidationError(f"start must be 'condensed' or 'mode', got {start!r}", "start")
    period = 2 * np.pi / blade.omega[mode - 1]
    grid = np.linspace(0.0, periods * period * 1.05, int(periods * 1.05 * points_per_period) + 1)
    empty = dict(frequency=np.nan, modal_amplitude=np.nan, periods=0)
    z0 = _condensed_start(blade, peak, modes, mode, order) if start == "condensed" else np.eye(modes)[mode - 1] * peak
    if z0 is None:
        return FreeVibration(False, "no static equilibrium of the other modes at this amplitude (condensed start)",
                             mode, modes, peak, grid, np.empty((0, modes)), np.empty((0, modes)), **empty)
    p = np.concatenate([blade.omega[:modes], blade.Psi[:modes], blade.spring(order)])
    try:
        xf = np.asarray(_integrator(modes, grid, reltol)(x0=np.concatenate([z0, np.zeros(modes)]), p=p)["xf"])
    except RuntimeError as err:
        return FreeVibration(False, f"CVODES failed ({str(err).splitlines()[-1][:200]}): the orbit probably left the potential well",
                             mode, modes, peak, grid, np.empty((0, modes)), np.empty((0, modes)), **empty)
    z, zdot = xf[:modes].T, xf[modes:].T
    y, dy = z[:, mode - 1], zdot[:, mode - 1]
    crossings = _downward_crossings(grid, y, dy)
    if crossings.size < 3 or not np.all(np.isfinite(xf)):
        return FreeVibration(False, f"mode {mode} crossed zero {crossings.size} times: the orbit is not an oscillation about 0",
                             mode, modes, peak, grid, z, zdot, **empty)
    whole = crossings.size - 1
    span = crossings[-1] - crossings[0]
    frequency = 2 * np.pi * whole / span
    # first harmonic over the whole periods between the first and last crossing (trapezoid
    # on a uniform grid of Hermite-interpolated values: spectrally accurate for periodic data)
    samples = whole * 256
    s = crossings[0] + span * np.arange(samples) / samples
    values, _ = _hermite(grid, y, dy, s)
    coefficient = 2 / samples * np.sum(values * np.exp(-1j * frequency * (s - crossings[0])))
    return FreeVibration(True, "ok", mode, modes, peak, grid, z, zdot, float(frequency), float(abs(coefficient)), whole)


def time_integrated_frequency(blade: IsolatedBlade, amplitude, modes: int = N_MODES_MAX, mode: int = 1, order: int = 7,
                              periods: int = 20) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Frequency and measured first harmonic of free vibrations started at ``amplitude`` (1-D array).

    Each run starts at the peak of the single-mode orbit with first harmonic ``A``
    (``OddPolynomialOscillator.peak_for_first_harmonic``), the other modes condensed.
    The modal equations are the polynomial law's: with the tangent law a run counts only
    while its elastomer deflection ``L sum_j Psi_j z_j`` stays within ``x_c`` (a start
    beyond it is not run).

    Parameters
    ----------
    blade : IsolatedBlade
    amplitude : 1-D array_like
        First-harmonic amplitudes ``A >= 0`` of the started mode.
    modes, mode, order, periods
        As for :func:`free_vibration`.

    Returns
    -------
    omega, measured_A : numpy.ndarray
        Frequency per rev and measured first harmonic of each run; ``NaN`` where there is
        no confined single-mode orbit, the run failed or (tangent law) left ``x_c``;
        ``A = 0`` gives the linear frequency.
    reasons : list of str
        The distinct failure messages.
    """
    beyond_law = (f"the elastomer deflection passes x_c = {blade.tangent_from_m * 1e3:g} mm, beyond which the "
                  "tangent law is not the polynomial of the emitted modal equations")
    oscillator = single_mode(blade, mode, order)
    amplitude = np.asarray(amplitude, dtype=float)
    omega = np.full(amplitude.shape, np.nan)
    measured = np.full(amplitude.shape, np.nan)
    notes = []
    for k, a in enumerate(amplitude):
        if a == 0:
            omega[k], measured[k] = oscillator.w, 0.0
            continue
        try:
            peak = float(oscillator.peak_for_first_harmonic(a))
        except ValidationError:
            continue
        message = beyond_law
        if peak <= oscillator.tangent_from:
            run = free_vibration(blade, peak, modes, mode, order, periods)
            reach = np.max(np.abs(blade.length * run.z @ blade.Psi[:modes]), initial=0.0)
            message = run.message if not run.success else beyond_law
            if run.success and reach <= blade.tangent_from_m:
                omega[k], measured[k] = run.frequency, run.modal_amplitude
                continue
        if message not in notes:
            notes.append(message)
    return omega, measured, notes


def _screen_perturbation(tip_amplitude, omega, terms):
    """Where the perturbation value is not to be used: ``(empty mask, notes)``.

    Empty where the series is not asymptotic (its last retained correction larger than
    the one before it, ``|omega_3| > |omega_2|``) or its frequency is not positive.
    """
    notes = []
    diverging = np.abs(terms[:, -1]) > np.abs(terms[:, -2])
    if np.any(diverging):
        k = np.flatnonzero(diverging)[0]
        notes.append(
            f"omega_perturbation_per_rev is empty for {int(diverging.sum())} rows (tip amplitude >= "
            f"{tip_amplitude[diverging].min():g}): the multiple-scales series is not asymptotic there, its last "
            f"retained correction (order eps^{PERTURBATION_ORDER}, {terms[k, -1]:.3g}/rev at tip amplitude "
            f"{tip_amplitude[k]:g}) exceeds the one before it ({terms[k, -2]:.3g}/rev)"
        )
    negative = ~(omega > 0)
    if np.any(negative):
        notes.append(
            f"omega_perturbation_per_rev is empty for {int(negative.sum())} rows (tip amplitude >= "
            f"{tip_amplitude[negative].min():g}): the multiple-scales series gives a frequency <= 0 there"
        )
    return diverging | negative, notes


def frequency_amplitude(model: Model, tip_amplitude, mode: int = 1, order: int = 7, rpm: float | None = None,
                        integrate: int = 0) -> pd.DataFrame:
    """Frequency of one lag mode of the isolated blade against its tip amplitude, three ways.

    Parameters
    ----------
    model : Model
    tip_amplitude : float or 1-D array_like
        Nondimensional tip amplitudes ``v_tip`` (first harmonic of the tip deflection
        over ``L``): 0 (the linear frequency) or ``1e-8 <= v_tip <= 1``
        (``INPUT_RANGES["tip_amplitude"]``).
    mode : int, optional
        Lag mode, ``1 <= mode <=`` the modes of the blade basis (``model.modes``, or 8 of the finite elements).
    order : {3, 5, 7}, optional
        Spring truncation: the highest power of the elastomer force.
    rpm : float, optional
        Rotor speed (rpm), default the nominal speed.
    integrate : int, optional
        ``n > 0`` also integrates the ``n``-mode equations in time
        (:func:`time_integrated_frequency`), ``mode <= n <= 8`` and at most the modes of the basis; 0 = off.

    Returns
    -------
    pandas.DataFrame
        Columns ``tip_amplitude, modal_amplitude (A = v_tip/|phi_i(1)|),
        omega_linear_per_rev, omega_perturbation_per_rev, omega_exact_per_rev`` and,
        with ``integrate``, ``omega_time_integration_per_rev,
        modal_amplitude_time_integration``. Frequencies are per rev in the rotating
        frame. Empty (NaN) values: the perturbation where its series is not asymptotic
        or not positive (:func:`_screen_perturbation`) or, with the tangent law, where
        the orbit passes ``x_c``; the exact value where no confined orbit has that
        first harmonic; the time integration where the orbit escapes or (tangent law)
        passes ``x_c``. ``attrs``: ``warnings`` (why rows are empty, amplitudes beyond
        the elastomer's calibrated ``x_c``; each also issued as a ``GroundresWarning``),
        ``tip_per_modal_amplitude`` (``|phi_i(1)|``), ``tip_at_calibrated_limit`` (the
        ``v_tip`` whose first-harmonic elastomer deflection ``L |Psi_i| A`` is ``x_c``)
        and, with ``integrate``, ``integrated_modes``.
    """
    tip_amplitude = np.atleast_1d(INPUT_RANGES["tip_amplitude"].check("tip_amplitude", tip_amplitude))
    if tip_amplitude.ndim != 1:
        raise ValidationError(f"tip_amplitude must be a number or a 1-D array of them, got shape {tip_amplitude.shape}", "tip_amplitude")
    order = _check_order(order)
    blade = isolated_blade(model, rpm)
    mode = _check_mode(blade, mode)
    integrate = _check_integer("integrate", integrate, 0, min(max_modes(), len(blade.omega)), " (0 = off; the modes integrated)")
    if integrate and mode > integrate:
        raise ValidationError(f"integrate must include mode: integrate = {integrate} < mode = {mode}", ("integrate", "mode"))
    oscillator = single_mode(blade, mode, order)
    tip = abs(float(blade.tip[mode - 1]))
    A = tip_amplitude / tip
    perturbation = perturbation_frequency(oscillator, A, order)
    empty, notes = _screen_perturbation(tip_amplitude, perturbation, perturbation_terms(oscillator, A, order))
    if np.isfinite(oscillator.tangent_from):
        # A1 grows with the peak: the orbits past z_c are those whose first harmonic exceeds that of the orbit reaching it
        past = A > float(oscillator.first_harmonic_amplitude(oscillator.tangent_from))
        if np.any(past):
            notes.append(
                f"omega_perturbation_per_rev is empty for {int(past.sum())} rows (tip amplitude >= {tip_amplitude[past].min():g}): "
                f"their orbits take the elastomer past x_c = {blade.tangent_from_m * 1e3:g} mm, where the tangent law leaves "
                "the polynomial that the multiple-scales series expands"
            )
            empty = empty | past
    frame = pd.DataFrame(
        {
            "tip_amplitude": tip_amplitude,
            "modal_amplitude": A,
            "omega_linear_per_rev": np.full(A.shape, oscillator.w),
            "omega_perturbation_per_rev": np.where(empty, np.nan, perturbation),
        }
    )
    exact, confined = exact_frequency(oscillator, A)
    frame["omega_exact_per_rev"] = exact
    if not np.all(confined):
        edge = oscillator.well_edge()
        notes.append(
            f"omega_exact_per_rev is empty for {int((~confined).sum())} rows (tip amplitude >= "
            f"{tip_amplitude[~confined].min():g}): no orbit of the single-mode oscillator with that first harmonic "
            f"is confined; its potential well ends at z = {edge:.4g} (elastomer deflection {edge * abs(blade.Psi[mode - 1]) * blade.length * 1e3:.3g} mm), "
            "where the restoring force w^2 z - a3 z^3 + a5 z^5 - a7 z^7 vanishes (negative stiffness of the polynomial beyond)"
        )
    if integrate:
        omega_t, measured, reasons = time_integrated_frequency(blade, A, integrate, mode, order)
        frame["omega_time_integration_per_rev"] = omega_t
        frame["modal_amplitude_time_integration"] = measured
        frame.attrs["integrated_modes"] = integrate
        missing = ~np.isfinite(omega_t)
        if np.any(missing):
            why = ["no confined single-mode orbit to start from"] if np.any(missing & ~confined) else []
            notes.append(
                f"omega_time_integration_per_rev is empty for {int(missing.sum())} rows (tip amplitude >= "
                f"{tip_amplitude[missing].min():g}) of the {integrate}-mode free vibration: " + "; ".join(why + reasons)
            )
    deflection = A * abs(blade.Psi[mode - 1]) * blade.length
    x_c = blade.calibrated_deflection_m
    beyond = deflection > x_c * (1 + 1e-12)
    if np.any(beyond):
        law = ("beyond it the law continues along its tangent (extrapolation = tangent)" if np.isfinite(blade.tangent_from_m)
               else f"the static stiffness f(x)/x of the law turns negative at {negative_stiffness_onset(model) * 1e3:.4g} mm")
        notes.append(
            f"tip amplitudes >= {tip_amplitude[beyond].min():g} take the elastomer beyond "
            f"{x_c * 1e3:g} mm (first-harmonic deflection L |Psi_{mode}| A, up to "
            f"{deflection.max() * 1e3:.3g} mm), the range its polynomial was fitted to; {law}"
        )
    frame.attrs["warnings"] = notes
    frame.attrs["tip_per_modal_amplitude"] = tip
    frame.attrs["tip_at_calibrated_limit"] = x_c / (blade.length * abs(blade.Psi[mode - 1])) * tip
    warn(notes)
    return frame
