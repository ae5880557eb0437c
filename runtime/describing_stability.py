"""Describing-function stability: where the rotor/fuselage becomes unstable, by elastomer amplitude.

The nonlinear elastomer works, over a cycle of first-harmonic amplitude ``D`` (m), as the
equivalent linear elements ``K_eq = K'(D)``, ``C_eq = K''(D)/omega_e`` (spec section 1,
``elastomer.equivalent_elastomer``). The eigenanalysis with them (``eigen``, spec section 3)
gives at each rotor speed the decay rate of the least stable mode as a function of the
amplitude, ``sigma(D) = max_modes Re(s) Omega`` (1/s). A cycle of amplitude ``D`` is neutral
where ``sigma(D) = 0``; around it a larger amplitude grows where ``sigma > 0`` and decays where
``sigma < 0``. So, along ``D`` (:func:`crossing_kinds`):

- ``sigma`` rising through zero (``d sigma/dD > 0``) is an **unstable cycle**: smaller
  oscillations decay, larger ones grow. The lowest such crossing when ``sigma < 0`` at the
  smallest amplitude is the ``threshold``: the edge of the basin of the stable rest state
  (disturbances that take the elastomer beyond it diverge, up to the next stable cycle);
  later rising crossings are ``unstable_cycle``.
- ``sigma`` falling through zero is a stable **limit cycle** (``limit_cycle``): oscillations
  on either side are drawn to it.
- ``sigma > 0`` already at the smallest amplitude: ``unstable_at_rest`` (the rest state is
  linearly unstable; reported at the smallest amplitude of the grid).

With the polynomial law the curves end where ``K'(D) <= 0`` (2.821 mm, exact variant:
there is no positive equivalent stiffness beyond); the tangent law's go on.

**Roll amplitude.** At a crossing the critical mode is neutral,
``x(tau) = Re(x_hat e^{i omega tau})`` with ``x_hat = (z_c, z_s, theta_y, theta_x)`` its
eigenvector (``eigen.mode_shapes``, per rev). Blade ``k`` at ``psi_k = tau + 2 pi k/N`` lags by
``z_k = z_c cos psi_k + z_s sin psi_k``, which in its rotating frame is two harmonics::

    z_k(tau) = Re[a_+ e^{i((omega + 1) tau + psi_k0)}] + Re[a_- e^{i((omega - 1) tau - psi_k0)}],
    a_+ = (z_c - i z_s)/2,   a_- = (z_c + i z_s)/2.

The larger of ``|a_+|``, ``|a_-|`` (``|a_-|``, at ``|omega - 1|``, for the regressive lag mode, where
``|a_+|/|a_-|`` is about 1 %) is the blade's lag amplitude ``|z_k|``, the single harmonic that
the describing function assumes, so ``D = L |Psi_1| max(|a_+|, |a_-|)`` (``Psi_1`` the
elastomer deformation of the blade mode computed with ``K_eq(D)``), and the fuselage roll
amplitude that goes with ``D`` is::

    roll = |theta_x| D / (L |Psi_1| max(|a_+|, |a_-|))        (rad; reported in degrees)

The largest deflection over the cycle is ``D (1 + min/max)`` (the two harmonics in phase),
``peak_deflection_mm``.

One vectorized eigenanalysis covers the grid (rpm x amplitude, ``eigen.mode_shapes`` with
the amplitude given at points); each crossing between two grid amplitudes is then refined
by a bracketing root finder (``scipy.optimize.elementwise.find_root``, all crossings
together) on the least stable ``sigma`` of the untracked eigenanalysis at the point
(``eigen.linear_system``, ``state_matrix``, ``oscillatory_modes``).

**Initial roll.** A time-domain run starts from a fuselage roll ``theta_0`` with the blades
at rest; only the part of that state that lies along the critical mode grows or decays with
``sigma(D)``. :func:`deflection_per_initial_roll` writes the initial state ``x_0 = (0, 0, 0,
theta_0, 0, 0, 0, 0)`` (``X, X'``) in the eigenvectors of the state matrix at ``K_eq(D)``,
``x_0 = sum_j c_j v_j``; the critical pair contributes ``2 Re(c_j v_j e^{lambda_j tau})``,
whose blade lag amplitude (as above) is an elastomer amplitude
``D_0 = 2 |c_j| L |Psi_1| max(|a_+|, |a_-|)``, proportional to ``theta_0``. The threshold
``D_t`` as an initial roll is then ``theta_t = D_t / (D_0/theta_0)`` at ``K_eq(D_t)``
(:func:`threshold_initial_roll_deg`): the initial roll whose critical-mode content starts
at the threshold amplitude.

**The translating hub.** The bearingless rotor on the translating hub
(``BearinglessHubModel``) has its hub's ``x/L``, ``y/L`` in the places of ``theta_y``,
``theta_x`` of every vector (``eigen.linear_system``): its crossings give the hub's amplitude
in ``y`` (``hub_y_mm``, ``|y| L`` in mm, in place of ``roll_deg``), and its initial
disturbance is the map's, the hub displaced in ``x`` at rest (:func:`threshold_initial_disturbance`
in ``hub_x0_mm``); ``SUPPORT_AMPLITUDE`` and ``DISTURBANCE`` name them per support.

What this cannot capture: the describing function keeps the first harmonic of one
elastomer's deflection, all blades at the same amplitude. The Coulomb element's amplitude
dependence is in ``K''(D)``; the roll/pitch coupling of the critical mode is in its
eigenvector, but the mapping from an initial fuselage roll (blades at rest) to an elastomer
amplitude is only the linear projection above (the other modes' transient, which passes
through the elastomer too, and the friction's work during it are not in it).
"""

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import elementwise

from . import eigen
from .elastomer import describing_functions, in_phase_zero, range_warnings
from .errors import ValidationError, warn
from .parameters import INPUT_RANGES, BearinglessHubModel, Model, time_domain_model

#: Default speeds (rpm) and elastomer amplitudes (mm) of the study.
DEFAULT_RPM = np.arange(400.0, 700.0 + 1e-9, 5.0)
DEFAULT_AMPLITUDES_MM = 0.05 * np.arange(1, 101)

#: Kinds of the crossings of ``sigma(D)`` through zero (module docstring).
KINDS = ("threshold", "unstable_cycle", "limit_cycle", "unstable_at_rest")

#: Columns of the crossings table (the CSV of ``groundres describing-stability``); on the translating hub
#: ``hub_y_mm`` in place of ``roll_deg`` (``SUPPORT_AMPLITUDE``).
COLUMNS = ("rpm", "deflection_mm", "roll_deg", "kind", "mode", "sigma_slope_per_s_per_mm", "peak_deflection_mm", "note")

#: Per support: the crossings' column of the support's amplitude, read from ``theta_x``'s place (the hub's ``y/L``
#: sits there).
SUPPORT_AMPLITUDE = {"pitch_roll": "roll_deg", "hub_xy": "hub_y_mm"}
#: Per support: the time domain's initial disturbance (``timedomain.hub.disturbance_of``) and the coordinate it sets
#: (the hub's ``x/L`` sits in ``theta_y``'s place).
DISTURBANCE = {"pitch_roll": ("roll0_deg", "theta_x"), "hub_xy": ("hub_x0_mm", "theta_y")}


def _unit(model, name) -> float:
    """A unit coordinate of ``SUPPORT_AMPLITUDE`` or ``DISTURBANCE`` ``name`` in its unit: 1 rad in degrees, ``x/L = 1`` in mm."""
    return float(np.degrees(1.0)) if name.endswith("_deg") else model.length * 1e3


def columns(model) -> tuple:
    """The crossings' columns of ``model``'s support: ``COLUMNS``, ``roll_deg`` replaced on the translating hub."""
    name = SUPPORT_AMPLITUDE[model.support]
    return tuple(name if column == "roll_deg" else column for column in COLUMNS)

#: Tolerances of the refinement of a crossing (m): absolute and relative in ``D``.
DEFLECTION_ATOL_M = 1e-16
DEFLECTION_RTOL = 1e-12


@dataclass(frozen=True)
class DescribingStability:
    """The ``sigma(D)`` curves of the least stable mode and their zero crossings.

    Shapes: ``(n_amplitudes, n_speeds)``; amplitudes where the curve has ended
    (``K'(D) <= 0``, polynomial law) hold NaN (``mode`` ``""``).

    Attributes
    ----------
    model : Model or BearinglessHubModel
        The model analysed (its ``amplitude`` field is replaced by each ``D/L``).
    rpm : numpy.ndarray
        Rotor speeds, rpm, ``(n_speeds,)``.
    deflection_mm : numpy.ndarray
        Elastomer amplitudes ``D`` (first harmonic), mm, ``(n_amplitudes,)``.
    sigma_per_s : numpy.ndarray
        Decay rate ``sigma Omega`` (1/s) of the least stable mode; ``> 0`` grows.
    mode : numpy.ndarray of str
        Its label (``eigen.MODE_LABELS``; ``hub_x``, ``hub_y`` on the translating hub), tracked along rpm.
    support_amplitude : numpy.ndarray
        The support's amplitude of that mode when its elastomer amplitude is ``D``: the
        fuselage roll (degrees), or the hub's in y (mm); ``roll_deg`` and ``hub_y_mm``
        (``SUPPORT_AMPLITUDE``) name it.
    crossings : pandas.DataFrame
        One row per crossing, columns :func:`columns` (see :func:`describing_stability`).
    end_mm : float
        Amplitude from which ``K'(D) <= 0`` (the curves end before it); ``inf`` if never.
    warnings : list of str
        Notes: amplitudes beyond the calibrated deflection, the end of the curves.
    """

    model: Model
    rpm: np.ndarray
    deflection_mm: np.ndarray
    sigma_per_s: np.ndarray
    mode: np.ndarray
    support_amplitude: np.ndarray
    crossings: pd.DataFrame
    end_mm: float
    warnings: list

    def __getattr__(self, name):
        """``roll_deg`` (the seed's fuselage) or ``hub_y_mm`` (the translating hub): ``support_amplitude``."""
        if name in ("roll_deg", "hub_y_mm"):
            own = SUPPORT_AMPLITUDE[self.model.support]
            if name == own:
                return self.support_amplitude
            raise AttributeError(f"{name}: the support's amplitude of this model (support = {self.model.support}) is {own}")
        raise AttributeError(name)


def crossing_kinds(sigma) -> list[tuple[int, str]]:
    """The crossings of one curve ``sigma(D_i)`` through zero and their kinds (module docstring).

    Parameters
    ----------
    sigma : 1-D array_like
        Decay rates at increasing amplitudes (NaN where the curve has ended: only its
        leading finite part is used).

    Returns
    -------
    list of (int, str)
        ``(i, kind)``: a crossing between ``D_i`` and ``D_{i+1}`` (``sigma_i <= 0 < sigma_{i+1}``
        rising, ``sigma_i > 0 >= sigma_{i+1}`` falling), in order; ``(0, "unstable_at_rest")``
        first when ``sigma_0 > 0``.
    """
    sigma = np.asarray(sigma, dtype=float)
    finite = np.isfinite(sigma)
    n = sigma.size if finite.all() else int(np.argmin(finite))
    growing = sigma[:n] > 0
    out = [(0, "unstable_at_rest")] if n and growing[0] else []
    rising_seen = False
    for i in np.flatnonzero(growing[1:] != growing[:-1]):
        if growing[i + 1]:
            out.append((int(i), "unstable_cycle" if rising_seen or growing[0] else "threshold"))
            rising_seen = True
        else:
            out.append((int(i), "limit_cycle"))
    return out


def _check_amplitudes(amplitude_mm):
    amplitude_mm = np.atleast_1d(INPUT_RANGES["amplitude_mm"].check("amplitude_mm", amplitude_mm))
    if amplitude_mm.ndim != 1 or amplitude_mm.size < 2 or not np.all(np.diff(amplitude_mm) > 0):
        raise ValidationError("amplitude_mm must be a one-dimensional, strictly increasing sequence of at least two "
                              "amplitudes (mm)", "amplitude_mm")
    return amplitude_mm


def _critical(model, rpm, deflection_m):
    """Least stable ``sigma`` (1/s) and its displacement eigenvector ``(..., 4)``, untracked, with ``Psi_1``.

    The eigenanalysis at each point ``(rpm, D)`` (arrays that broadcast), the modes unlabelled:
    the least stable of them is the same whatever the labels.
    """
    system = eigen.linear_system(model, rpm, amplitude=np.asarray(deflection_m) / model.length)
    lam, vec = eigen.oscillatory_modes(eigen.state_matrix(system.M, system.C, system.K))
    j = np.argmax(lam.real, axis=-1)
    sigma = np.take_along_axis(lam.real, j[..., None], axis=-1)[..., 0] * system.Omega
    vector = np.take_along_axis(vec, j[..., None, None], axis=-1)[..., 0]
    return sigma, vector, system.Psi1


def roll_per_deflection(vectors, Psi1, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Roll amplitude per elastomer amplitude of mode shapes, and the blade's harmonic ratio.

    Parameters
    ----------
    vectors : numpy.ndarray
        Displacement eigenvectors ``(..., 4)`` in ``eigen.COORDINATES`` order (any scaling).
    Psi1 : numpy.ndarray
        Elastomer deformation of the blade's first mode at each point.
    length : float
        Blade length ``L`` (m).

    Returns
    -------
    roll_deg_per_m : numpy.ndarray
        ``degrees(|theta_x|) / (L |Psi_1| max(|a_+|, |a_-|))``, deg per m of ``D``.
    ratio : numpy.ndarray
        ``min(|a_+|, |a_-|) / max(|a_+|, |a_-|)``, ``a_+- = (z_c -+ i z_s)/2`` (module docstring).
    """
    return _per_deflection(vectors, Psi1, length, np.degrees(1.0))


def _per_deflection(vectors, Psi1, length, unit):
    """``unit |theta_x| / (L |Psi_1| max(|a_+|, |a_-|))`` and the harmonic ratio (:func:`roll_per_deflection`).

    ``unit``: the support's amplitude per unit of the coordinate in ``theta_x``'s place (``_unit``).
    """
    z_c, z_s, _, theta_x = np.moveaxis(np.asarray(vectors), -1, 0)
    harmonics = np.abs(np.stack([z_c - 1j * z_s, z_c + 1j * z_s])) / 2
    major, minor = harmonics.max(axis=0), harmonics.min(axis=0)
    return unit * np.abs(theta_x) / (length * np.abs(Psi1) * major), minor / major


def deflection_per_initial_roll(model: Model | BearinglessHubModel, rpm, deflection_m) -> np.ndarray:
    """Elastomer amplitude of the critical mode (m) per rad of initial roll, blades at rest (module docstring).

    Of a ``BearinglessHubModel``: per unit initial ``x/L`` of the hub (``DISTURBANCE``).

    Parameters
    ----------
    model : Model or BearinglessHubModel
    rpm, deflection_m : array_like
        Speeds (rpm) and elastomer amplitudes ``D`` (m) at which ``K_eq(D)``,
        ``C_eq(D)`` are taken; they broadcast.

    Returns
    -------
    numpy.ndarray
        ``D_0/theta_0`` (m/rad) of the least stable mode at each point.
    """
    system = eigen.linear_system(model, rpm, amplitude=np.asarray(deflection_m) / model.length)
    A = eigen.state_matrix(system.M, system.C, system.K)
    lam, vec = np.linalg.eig(A)
    x0 = np.zeros(A.shape[-1])
    x0[eigen.COORDINATES.index(DISTURBANCE[model.support][1])] = 1.0
    c = np.linalg.solve(vec, np.broadcast_to(x0, A.shape[:-1]).astype(complex)[..., None])[..., 0]
    j = np.argmax(np.where(lam.imag >= 0, lam.real, -np.inf), axis=-1)  # the critical pair, its member with Im >= 0
    shape = np.take_along_axis(vec[..., : A.shape[-1] // 2, :], j[..., None, None], axis=-1)[..., 0]
    weight = np.abs(np.take_along_axis(c, j[..., None], axis=-1)[..., 0])
    z_c, z_s = shape[..., 0], shape[..., 1]
    major = np.abs(np.stack([z_c - 1j * z_s, z_c + 1j * z_s])).max(axis=0) / 2
    return 2 * weight * model.length * np.abs(system.Psi1) * major


def threshold_initial_roll_deg(model: Model, rpm, deflection_m) -> np.ndarray:
    """The initial roll (deg) whose critical-mode content starts at the elastomer amplitude ``deflection_m`` (m)."""
    if model.support != "pitch_roll":
        raise ValidationError(f"the model's initial disturbance is {DISTURBANCE[model.support][0]} (support = {model.support}): "
                              "use threshold_initial_disturbance", "model")
    return threshold_initial_disturbance(model, rpm, deflection_m)


def threshold_initial_disturbance(model: Model | BearinglessHubModel, rpm, deflection_m) -> np.ndarray:
    """The time domain's initial disturbance whose critical-mode content starts at the elastomer amplitude ``deflection_m`` (m).

    In the unit of ``DISTURBANCE[model.support]``: the initial roll in degrees
    (:func:`threshold_initial_roll_deg`), the initial hub displacement in x in mm.
    """
    name = DISTURBANCE[model.support][0]
    return _unit(model, name) * np.asarray(deflection_m) / deflection_per_initial_roll(model, rpm, deflection_m)


def _refine(model, rpm, low_m, high_m):
    """Roots of the least stable ``sigma`` between ``low_m`` and ``high_m`` (m) at ``rpm``, all at once."""
    def sigma(deflection, speed):
        return _critical(model, speed, deflection)[0]

    result = elementwise.find_root(sigma, (low_m, high_m), args=(rpm,),
                                   tolerances={"xatol": DEFLECTION_ATOL_M, "xrtol": DEFLECTION_RTOL})
    if not np.all(result.success):
        raise ArithmeticError(f"refining {int((~result.success).sum())} crossings failed (status {set(result.status.tolist())})")
    return result.x


def describing_stability(model: Model | None = None, rpm=DEFAULT_RPM, amplitude_mm=DEFAULT_AMPLITUDES_MM) -> DescribingStability:
    """The least stable mode's ``sigma(D)`` at each speed, its crossings of zero and their kinds.

    Parameters
    ----------
    model : Model or BearinglessHubModel, optional
        Default ``parameters.time_domain_model()``: the baseline with the support damping
        of the time-domain studies (``zeta_roll = 0.082``, ``zeta_pitch = 0.0529``), which
        this study is compared with. A model given is used as it is: the bearingless
        rotor on either support (module docstring). Its
        ``extrapolation`` and ``describing`` pick the law and its ``K'``.
    rpm : float or array_like
        Rotor speeds (rpm), one or a strictly increasing 1-D sequence (default 400 to 700
        by 5).
    amplitude_mm : array_like
        Elastomer amplitudes ``D`` (first harmonic of its deflection, mm), a strictly
        increasing 1-D sequence of at least two, each in ``INPUT_RANGES["amplitude_mm"]``
        (default 0.05 to 5 by 0.05); the eigenanalysis runs at ``X = D/L``.

    Returns
    -------
    DescribingStability
        The curves and ``crossings``, one row per crossing (a speed without one has no
        row; ``unstable_at_rest`` is one row at the smallest amplitude), ordered by speed
        and amplitude, with columns ``rpm``, ``deflection_mm`` (``D`` where
        ``sigma = 0``, refined to about 1e-12 of itself), ``roll_deg`` (the roll amplitude
        that goes with it, module docstring; on the translating hub ``hub_y_mm``), ``kind`` (``KINDS``), ``mode`` (label of
        the least stable mode at the grid amplitude on the growing side),
        ``sigma_slope_per_s_per_mm`` (``d sigma/dD`` between the two grid amplitudes
        around it), ``peak_deflection_mm`` (largest deflection over the cycle) and
        ``note`` (``unstable_at_rest``; beyond the calibrated deflection).
        ``crossings.attrs["warnings"]`` holds the notes, also issued as
        ``GroundresWarning``.

    Raises
    ------
    ValidationError
        For bad speeds or amplitudes, or a model whose ``K'(D) <= 0`` at every amplitude.
    """
    model = time_domain_model() if model is None else model
    if not isinstance(model, (Model, BearinglessHubModel)):
        raise ValidationError(f"describing_stability analyses the bearingless rotor's elastomer; the model is rotor = "
                              f"{getattr(model, 'rotor', type(model).__name__)} with support = {getattr(model, 'support', '?')}",
                              ("rotor", "support"))
    amplitude_mm = _check_amplitudes(amplitude_mm)
    rpm = np.atleast_1d(np.asarray(rpm, dtype=float))
    deflection = amplitude_mm * 1e-3
    k_in, _ = describing_functions(model, deflection)
    usable = int(np.argmin(k_in > 0)) if not np.all(k_in > 0) else deflection.size
    end_mm = float(in_phase_zero(model) * 1e3) if usable < deflection.size else np.inf
    if usable == 0:
        raise ValidationError(f"amplitude_mm: K'(D) <= 0 at every amplitude (from {end_mm:.4g} mm on, {model.extrapolation} "
                              "law): no equivalent elastomer to analyse", "amplitude_mm")
    shapes = eigen.mode_shapes(model, rpm, amplitude=(deflection[:usable] / model.length)[:, None])
    system = eigen.linear_system(model, shapes.rpm, amplitude=(deflection[:usable] / model.length)[:, None])
    critical = np.argmax(shapes.sigma_per_s, axis=-1)
    sigma = np.full((deflection.size, rpm.size), np.nan)
    sigma[:usable] = np.take_along_axis(shapes.sigma_per_s, critical[..., None], axis=-1)[..., 0]
    labels = np.full(sigma.shape, "", dtype=object)
    labels[:usable] = np.asarray(eigen.mode_labels(model), dtype=object)[critical]
    vectors = np.take_along_axis(shapes.vectors, critical[..., None, None], axis=-1)[..., 0]
    per_m, _ = _support_per_deflection(model, vectors, system.Psi1)
    support = np.full(sigma.shape, np.nan)
    support[:usable] = per_m * deflection[:usable, None]
    crossings = _crossings(model, shapes.rpm, deflection, sigma, labels)
    notes = range_warnings(model, deflection[:usable], what="elastomer amplitudes D")
    if usable < deflection.size:
        notes.append(f"K'(D) <= 0 from {end_mm:.4g} mm on ({model.extrapolation} law, {model.describing} variant): the curves "
                     f"end at D = {amplitude_mm[usable - 1]:g} mm, the last amplitude below; extrapolation = tangent "
                     "continues them")
    crossings.attrs["warnings"] = notes
    warn(notes)
    return DescribingStability(model, shapes.rpm, amplitude_mm, sigma, labels, support, crossings, end_mm, notes)


def _support_per_deflection(model, vectors, Psi1):
    """The support's amplitude (``SUPPORT_AMPLITUDE``) per m of ``D``, and the blade's harmonic ratio."""
    return _per_deflection(vectors, Psi1, model.length, _unit(model, SUPPORT_AMPLITUDE[model.support]))


def _crossings(model, rpm, deflection, sigma, labels):
    """The crossings table of :func:`describing_stability` from the grid's curves."""
    rows = [(j, i, kind) for j in range(rpm.size) for i, kind in crossing_kinds(sigma[:, j])]
    if not rows:
        return pd.DataFrame({name: pd.Series(dtype=object if name in ("kind", "mode", "note") else float) for name in columns(model)})
    j, i, kind = (np.array(v) for v in zip(*rows))
    at_rest = kind == "unstable_at_rest"
    low, high = deflection[i], deflection[np.minimum(i + 1, deflection.size - 1)]
    root = low.copy()
    bracketed = ~at_rest
    if np.any(bracketed):
        root[bracketed] = _refine(model, rpm[j[bracketed]], low[bracketed], high[bracketed])
    _, vector, Psi1 = _critical(model, rpm[j], root)
    per_m, ratio = _support_per_deflection(model, vector, Psi1)
    growing_side = np.where(kind == "limit_cycle", i, np.minimum(i + 1, deflection.size - 1))
    slope = (sigma[np.minimum(i + 1, deflection.size - 1), j] - sigma[i, j]) / ((high - low) * 1e3)
    x_c = model.calibrated_deflection_m
    note = np.where(root > x_c * (1 + 1e-12),
                    f"beyond the calibrated {x_c * 1e3:g} mm ({model.extrapolation} extrapolation)", "")
    note = np.where(at_rest, "sigma > 0 from the smallest amplitude on: the rest state is unstable", note)
    return pd.DataFrame({
        "rpm": rpm[j],
        "deflection_mm": root * 1e3,
        SUPPORT_AMPLITUDE[model.support]: per_m * root,
        "kind": kind,
        "mode": labels[np.where(at_rest, 0, growing_side), j],
        "sigma_slope_per_s_per_mm": np.where(at_rest, np.nan, slope),
        "peak_deflection_mm": root * 1e3 * (1 + ratio),
        "note": note,
    })
