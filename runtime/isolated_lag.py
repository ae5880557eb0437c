"""Isolated lag dynamics of the rotating blade: frequency against amplitude (spec section 2).

Nondimensional as in the spec: ``tau = Omega t``, frequencies per rev, ``v = vbar/L``. At a
rotor speed ``Omega`` (rad/s):

    alpha  = alpha_nominal (Omega_nominal/Omega)^2,   khat   = K1/(m Omega^2 L),
    alpha3 = K3 L/(m Omega^2),  alpha5 = K5 L^3/(m Omega^2),  alpha7 = K7 L^5/(m Omega^2).

The linear modes are the Rayleigh-Ritz modes with the elastomer's small-amplitude stiffness
``K1`` (``blade_modes.rotating_modes``), mass-normalised; ``omega_i`` per rev, ``Psi_i`` the
elastomer deformation and ``phi_i(1)`` the tip deflection of mode ``i`` (cantilever
functions at ``xi = 1`` times the Ritz vector).

Amplitudes. ``A`` is the *first-harmonic amplitude of the modal coordinate*:
``z_i(tau) = A cos(omega tau) + (harmonics 3, 5, 7)``. The tip amplitude used by the CLI is
the nondimensional ``v_tip = |phi_i(1)| A`` (the tip deflection's first harmonic is
``L |phi_i(1)| A`` in m), and the elastomer's first-harmonic deflection is ``L |Psi_i| A``.

Three frequencies of the single-mode oscillator
``z'' + w^2 z - a3 z^3 + a5 z^5 - a7 z^7 = 0`` (``w = omega_i``, ``a3 = alpha3 Psi_i^4``,
``a5 = alpha5 Psi_i^6``, ``a7 = alpha7 Psi_i^8``, generated ``isolated_lag_single_mode``):

- perturbation: multiple scales, generated ``isolated_lag_frequency_amplitude_<order>``;
- exact: the energy integral (``oscillator.OddPolynomialOscillator``), defined while the
  potential well confines the orbit (``f(z) > 0`` on ``(0, Zmax]``);
- time integration (:func:`free_vibration`) of the ``n``-mode equations
  ``isolated_lag_modal_<n>`` (all modes coupled through ``Delta = sum Psi_j z_j``), released
  from rest with mode ``i`` at the peak whose single-mode orbit has first harmonic ``A``;
  the frequency comes from the downward zero crossings of ``z_i`` and the measured first
  harmonic from its Fourier coefficient over the whole periods between them.
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np
import pandas as pd

from . import contract, generated
from .blade_modes import evaluate_mapped, rotating_modes
from .elastomer import CALIBRATED_AMPLITUDE_M, negative_stiffness_onset
from .errors import ValidationError
from .operating_point import blade_alpha, check_rpm, rpm_to_rad_s, spring_coefficients, stiffness_ratio
from .oscillator import OddPolynomialOscillator
from .timedomain.forms import casadi_ode, integrator

#: Spring truncations (highest power of the force).
ORDERS = contract.SPRING_ORDERS

#: Default number of modes of the time integration (at most :func:`max_modes`).
N_MODES_MAX = contract.ISOLATED_LAG_MODES_MAX


def max_modes():
    """Most modes ``n`` with emitted nonlinear modal equations ``isolated_lag_modal_<n>``."""
    names = generated.manifest()["functions"]
    n = 0
    while contract.isolated_lag_modal(n + 1) in names:
        n += 1
    return n


def nominal_rpm(model):
    """The nominal rotor speed ``omega_nominal_rad_s`` in rpm (32.8 rad/s = 313.2 rpm)."""
    return model.omega_nominal_rad_s * 60 / (2 * np.pi)


@dataclass(frozen=True)
class IsolatedBlade:
    """The nondimensional isolated blade at one rotor speed.

    ``omega``, ``Psi``, ``tip``: frequency (per rev), elastomer deformation and tip
    deflection ``phi_i(1)`` of each of the ``model.modes`` Ritz modes, ascending.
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

    def spring(self, order=7):
        """``(alpha3, alpha5, alpha7)`` with the terms above ``order`` set to zero."""
        _check_order(order)
        return (self.alpha3, self.alpha5 if order >= 5 else 0.0, self.alpha7 if order >= 7 else 0.0)


def _check_order(order):
    if order not in ORDERS:
        raise ValidationError(f"--order must be one of {', '.join(map(str, ORDERS))}, got {order}")


def isolated_blade(model, rpm=None):
    """:class:`IsolatedBlade` of ``model`` at ``rpm`` (default: the nominal speed)."""
    rpm = nominal_rpm(model) if rpm is None else float(check_rpm(rpm, "--rpm"))
    Omega = float(rpm_to_rad_s(rpm))
    alpha, khat = float(blade_alpha(model, Omega)), float(stiffness_ratio(model, model.K1, Omega))
    alpha3, alpha5, alpha7 = (float(a) for a in spring_coefficients(model, Omega))
    modes = rotating_modes(alpha, khat, model.xi1, model.xi2, model.modes)
    (phi_at_tip,) = evaluate_mapped(contract.CANTILEVER_BASIS, 1.0)[:1]
    tip = phi_at_tip[: model.modes] @ modes.vectors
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
    )


def _check_mode(blade, mode):
    if not 1 <= mode <= len(blade.omega):
        raise ValidationError(f"--mode must satisfy 1 <= mode <= {len(blade.omega)} (the Ritz modes, --modes), got {mode}")


def single_mode(blade, mode=1, order=7):
    """The conservative single-mode oscillator of mode ``mode`` (1-based), spring to ``order``."""
    _check_mode(blade, mode)
    a3, a5, a7 = (float(c) for c in generated.load(contract.ISOLATED_LAG_SINGLE_MODE)(blade.Psi[mode - 1], *blade.spring(order)))
    return OddPolynomialOscillator(float(blade.omega[mode - 1]), a3, a5, a7)


def perturbation_frequency(oscillator, amplitude, order=7):
    """Multiple-scales ``omega_N(A)`` per rev (generated) at first-harmonic amplitudes ``amplitude``."""
    _check_order(order)
    o = oscillator
    (omega,) = evaluate_mapped(contract.frequency_amplitude(order), o.w, o.a3, o.a5, o.a7, amplitude)
    return omega[..., 0]


def exact_frequency(oscillator, amplitude):
    """Exact frequency per rev at first-harmonic amplitudes ``amplitude`` (1-D array).

    ``NaN`` where no confined orbit has that first harmonic (outside the potential well);
    ``w`` at ``A = 0``. Returns ``(omega, confined)`` with the boolean mask ``confined``.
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


def coupling_shift(blade, amplitude, modes, mode=1):
    """Leading frequency shift (per rev) of mode ``mode`` by its coupling to the other ``modes - 1``.

    Generated ``isolated_lag_coupling_<modes>`` (harmonic balance, ``O(alpha3^2 A^4)``, see
    ``derive.isolated_lag.coupling_correction``) with the modes ordered so that ``mode``
    comes first. ``single-mode frequency + coupling_shift`` approximates the ``modes``-mode
    free vibration at small amplitudes. ``amplitude``: first-harmonic ``A`` of ``z_mode``.
    """
    if modes == 1:
        return np.zeros_like(np.asarray(amplitude, dtype=float))
    if not 2 <= modes <= min(max_modes(), len(blade.omega)) or not 1 <= mode <= modes:
        raise ValidationError(f"coupling needs 2 <= modes <= {min(max_modes(), len(blade.omega))} and 1 <= mode <= modes, got {modes}, {mode}")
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


def free_vibration(blade, peak, modes=N_MODES_MAX, mode=1, order=7, periods=20, points_per_period=200, reltol=1e-11, start="condensed"):
    """Integrate the ``modes``-mode equations released from rest with ``z_mode(0) = peak``.

    ``start="condensed"`` (default) puts every other mode at its static equilibrium under
    the nonlinear spring (:func:`_condensed_start`), so that only the slow oscillation of
    mode ``mode`` is started; ``start="mode"`` starts the others at zero, which at large
    amplitudes releases the elastomer's nonlinear force suddenly onto the high modes (large
    ``Psi_j``) and starts a fast transient. CVODES (Adams, ``reltol``,
    ``abstol = 1e-4 reltol``) over ``periods`` periods of the linear mode, output every
    ``1/points_per_period`` of one. See :class:`FreeVibration`.
    """
    available = min(max_modes(), len(blade.omega))
    if not 1 <= modes <= available:
        raise ValidationError(
            f"--integrate must satisfy 1 <= modes <= {available} (emitted modal equations and --modes), got {modes}"
        )
    if not 1 <= mode <= modes:
        raise ValidationError(f"the started mode {mode} must be one of the {modes} integrated modes")
    if not peak > 0:
        raise ValidationError(f"peak must be > 0, got {peak}")
    if start not in ("condensed", "mode"):
        raise ValidationError(f"start must be 'condensed' or 'mode', got {start!r}")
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


def time_integrated_frequency(blade, amplitude, modes=N_MODES_MAX, mode=1, order=7, periods=20):
    """Frequency and measured first harmonic of free vibrations started at ``amplitude`` (1-D array).

    Each run starts at the peak of the single-mode orbit with first harmonic ``A``
    (``OddPolynomialOscillator.peak_for_first_harmonic``), the other modes condensed. Returns
    ``(omega, measured_A, reasons)``: ``NaN`` where there is no confined single-mode orbit or
    the run failed, and the distinct failure messages; ``A = 0`` gives the linear frequency.
    """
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
        run = free_vibration(blade, peak, modes, mode, order, periods)
        if run.success:
            omega[k], measured[k] = run.frequency, run.modal_amplitude
        elif run.message not in notes:
            notes.append(run.message)
    return omega, measured, notes


def frequency_amplitude(model, tip_amplitude, mode=1, order=7, rpm=None, integrate=0):
    """Frequency of lag mode ``mode`` against tip amplitude ``v_tip`` (nondimensional, tip deflection / L).

    Returns a DataFrame with columns ``tip_amplitude, modal_amplitude (A = v_tip/|phi_i(1)|),
    omega_linear_per_rev, omega_perturbation_per_rev, omega_exact_per_rev`` and, with
    ``integrate = n > 0``, ``omega_time_integration_per_rev, modal_amplitude_time_integration``
    (free vibration of the ``n``-mode equations, see :func:`time_integrated_frequency`).
    ``attrs``: ``warnings`` (rows with no exact value because the orbit is not confined by
    the potential well, rows beyond the elastomer's calibrated 2 mm), ``tip_per_modal_amplitude``
    (``|phi_i(1)|``), ``tip_at_calibrated_limit`` (the ``v_tip`` whose first-harmonic elastomer
    deflection ``L |Psi_i| A`` is 2 mm) and, with ``integrate``, ``integrated_modes``.
    """
    tip_amplitude = np.asarray(tip_amplitude, dtype=float)
    if tip_amplitude.ndim != 1 or tip_amplitude.size == 0 or np.any(tip_amplitude < 0):
        raise ValidationError("--tip-amplitude must be amplitudes >= 0 (nondimensional tip deflection / L), e.g. 0:0.06:0.002")
    blade = isolated_blade(model, rpm)
    oscillator = single_mode(blade, mode, order)
    tip = abs(float(blade.tip[mode - 1]))
    A = tip_amplitude / tip
    frame = pd.DataFrame(
        {
            "tip_amplitude": tip_amplitude,
            "modal_amplitude": A,
            "omega_linear_per_rev": np.full(A.shape, oscillator.w),
            "omega_perturbation_per_rev": perturbation_frequency(oscillator, A, order),
        }
    )
    exact, confined = exact_frequency(oscillator, A)
    frame["omega_exact_per_rev"] = exact
    notes = []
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
    beyond = deflection > CALIBRATED_AMPLITUDE_M * (1 + 1e-12)
    if np.any(beyond):
        notes.append(
            f"tip amplitudes >= {tip_amplitude[beyond].min():g} take the elastomer beyond "
            f"{CALIBRATED_AMPLITUDE_M * 1e3:g} mm (first-harmonic deflection L |Psi_{mode}| A, up to "
            f"{deflection.max() * 1e3:.3g} mm), the range its polynomial was fitted to; the static stiffness "
            f"f(x)/x of the law turns negative at {negative_stiffness_onset(model) * 1e3:.4g} mm"
        )
    frame.attrs["warnings"] = notes
    frame.attrs["tip_per_modal_amplitude"] = tip
    frame.attrs["tip_at_calibrated_limit"] = CALIBRATED_AMPLITUDE_M / (blade.length * abs(blade.Psi[mode - 1])) * tip
    return frame
