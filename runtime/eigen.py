"""Linear ground-resonance eigenanalysis of the rotor/fuselage (spec section 3).

At each operating point (rotor speed ``Omega``, elastomer amplitude ``X``,
stations ``xi1``, ``xi2``):

1. elastomer equivalent elements ``K_eq = s K'(X L)``, ``K'' = d K''(X L)``
   (generated describing functions), with the per-blade factors ``s``
   (``blade_stiffness_scale``) and ``d`` (``blade_damping_scale``), which
   must be the same on every blade (``model_points.uniform_factor``: the
   multiblade transformation gives constant coefficients for identical
   blades only; dissimilar blades are ``floquet``'s);
2. the blade's first rotating lag mode with ``khat = K_eq/(m Omega^2 L)`` and
   ``alpha = alpha_nominal (Omega_nominal/Omega)^2`` (``blade_modes``);
3. ``C_eq = K''/omega_e``, ``omega_e = omega_1 Omega`` and
   ``cstar = C_eq/(m Omega L)``;
4. landing gear ``omega_x = 2 pi f_roll/Omega`` per rev, ``K_x = I_x omega_x^2``,
   ``C_x = 2 zeta_x omega_x I_x`` (and likewise in pitch);
5. the generated multiblade equations ``M X'' + C X' + K X = 0``,
   ``X = (z_c, z_s, theta_y, theta_x)``, and the eigenvalues of the state
   matrix ``[[0, I], [-M^-1 K, -M^-1 C]]``: ``s = sigma +- i omega`` per rev,
   dimensional ``sigma Omega`` (1/s) and ``omega Omega/(2 pi)`` (Hz).

The four modes are labelled ``lag_regressive``, ``lag_progressive``,
``body_pitch``, ``body_roll`` by their kinetic-energy fractions
(``energy_fractions``) and tracked through frequency coalescence
(``track_modes``); ``mode_shapes`` gives their eigenvectors.

Work is done in blocks of at most ``BLOCK_POINTS`` operating points (whole
runs of consecutive speeds, the tracking carried from block to block), so the
memory of a study stays bounded whatever its size; one call computes at most
``MAX_POINTS`` points.
"""

import itertools
from dataclasses import dataclass

import numpy as np
import pandas as pd

from . import contract, generated
from .blade_modes import model_modes
from .elastomer import equivalent_elastomer, range_warnings
from .errors import ValidationError
from .evaluate import evaluate_mapped
from .model_points import ModelPoints, check_points, uniform_factor
from .operating_point import (
    blade_alpha,
    check_rpm,
    damping_ratio_of_viscous,
    rpm_to_rad_s,
    stiffness_ratio,
    support_parameters,
)
from .parameters import Model

#: Labels of the four tracked modes, in the order of every mode axis (columns of ``ModeShapes.vectors``).
MODE_LABELS = ("lag_regressive", "lag_progressive", "body_pitch", "body_roll")

#: Coordinates of the multiblade equations: the rows of ``M``, ``C``, ``K`` and of every mode shape.
COORDINATES = ("z_c", "z_s", "theta_y", "theta_x")

#: The energy fractions of ``eigen_sweep``, in its column order: name -> coordinates summed.
FRACTIONS = {"lag": ("z_c", "z_s"), "roll": ("theta_x",), "pitch": ("theta_y",)}

#: The labels of the support's modes on the translating hub (``support = "hub_xy"``), whose ``x``, ``y``
#: take the places of ``theta_y``, ``theta_x`` in every array: ``eigen_sweep``'s, as the articulated rotor's.
HUB_XY_LABELS = {"body_pitch": "hub_x", "body_roll": "hub_y"}


def mode_labels(model) -> tuple:
    """The labels of the bearingless rotor's four tracked modes on ``model``'s support, in ``MODE_LABELS`` order.

    ``MODE_LABELS`` on the seed's fuselage; on the translating hub the
    support's modes are ``HUB_XY_LABELS``' ``hub_x``, ``hub_y``.
    """
    return tuple(HUB_XY_LABELS.get(m, m) for m in MODE_LABELS) if model.support == "hub_xy" else MODE_LABELS


#: Operating points computed together (a block); bounds a study's working memory.
BLOCK_POINTS = 4096

#: Most operating points (rpm x stations x amplitudes) of one call, about a minute of work.
MAX_POINTS = 1_000_000


@dataclass(frozen=True)
class LinearSystem:
    """``M, C, K`` of shape ``(..., 4, 4)`` per operating point, with what made them.

    ``Omega`` rotor speed (rad/s); ``omega1`` the blade's first rotating lag
    frequency (per rev), ``Psi1`` its elastomer deformation and ``Phi1`` its
    integral ``int phi_1``; ``cstar = C_eq/(m Omega L)``; ``k_eq = s K'(X L)``
    (N/m), the blades' stiffness factor ``s`` applied.
    """

    Omega: np.ndarray
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    omega1: np.ndarray
    Psi1: np.ndarray
    Phi1: np.ndarray
    cstar: np.ndarray
    k_eq: np.ndarray


def _require_finite(points, shape, quantities):
    """``ValidationError`` naming the first quantity that is not finite and the point where.

    ``points``: ``{name: array}`` of the operating points' inputs (broadcast to
    ``shape``); ``quantities``: ``(description, components, made_by)`` with
    ``components`` a sequence of arrays that broadcast to ``shape`` (each may
    carry trailing axes of its own, e.g. the ``(4, 4)`` of a matrix).
    """
    for description, components, made_by in quantities:
        finite = np.ones(shape, dtype=bool)
        for values in components:
            values = np.isfinite(np.asarray(values))
            trailing = tuple(range(len(shape), values.ndim)) if values.ndim > len(shape) else ()
            finite &= np.broadcast_to(values.all(axis=trailing) if trailing else values, shape)
        if not finite.all():
            where = ", ".join(f"{name} = {np.broadcast_to(v, shape)[~finite].ravel()[0]:g}" for name, v in points.items())
            raise ValidationError(f"{description}: not finite at {where}; it comes from {made_by}: bring them into their ranges")


def support_inputs(point, Omega):
    """The generated linear function of the model's support and its support inputs (``operating_point.support_parameters``).

    Returns ``(function name, inputs, (what they are, what they come from))``,
    the last two for messages.
    """
    values = tuple(support_parameters(point, Omega, point.model.support).values())
    if point.model.support == "hub_xy":
        return contract.BEARINGLESS_HUB_XY_LINEAR, values, (
            "the hub's mu, kappa, gamma", "the hub's masses, springs and dampers, mass_per_length and length")
    return contract.LINEAR_MULTIBLADE, values, (
        "the landing gear's K_x, K_y, C_x, C_y", "I_x, I_y, roll_frequency_hz, pitch_frequency_hz, zeta_roll and zeta_pitch")


def linear_system(model: Model, rpm, xi1=None, xi2=None, amplitude=None, **fields) -> LinearSystem:
    """The linear multiblade system ``M X'' + C X' + K X = 0`` at each operating point.

    Parameters
    ----------
    model : Model
        The rotor and fuselage.
    rpm : float or array_like
        Rotor speed(s), rpm, within ``operating_point.RPM_RANGE``.
    xi1, xi2, amplitude : float or array_like, optional
        Elastomer station and torque-tube attachment over ``L``, and the
        elastomer amplitude ``X = D/L`` (nondimensional); default the model's.
    **fields : float or array_like, optional
        Any other scalar field of the model (``model_points.VARIABLE_FIELDS``:
        ``zeta_roll``, ``K1``, ..., or a per-blade factor applied to every
        blade, ``blade_damping_scale``) at each point. All the arguments
        broadcast together to the points' shape ``P``.

    Returns
    -------
    LinearSystem
        ``M``, ``C``, ``K`` of shape ``P + (4, 4)`` (rows and columns in
        ``COORDINATES`` order, nondimensional, time over ``1/Omega``) and the
        blade mode and elastomer elements behind them, of shape ``P``.

    Raises
    ------
    ValidationError
        For a speed or a point that ``Model`` refuses (``0 < xi1 < xi2 < 1``,
        the fields' ranges: find the valid points with
        ``model_points.point_validity``), for per-blade factors that differ
        between blades (the message points to ``floquet``), and where a
        quantity of the chain is not finite (naming it, where, and the
        parameters it comes from).
    """
    code = generated.for_model(model)
    code.check_blades(model)
    given = {name: value for name, value in dict(xi1=xi1, xi2=xi2, amplitude=amplitude, **fields).items() if value is not None}
    check_points(model, **given)
    point = ModelPoints(model, **given)
    stiffness, damping = (uniform_factor(point, name) for name in ("blade_stiffness_scale", "blade_damping_scale"))
    rpm = check_rpm(rpm)
    shape = np.broadcast_shapes(rpm.shape, point.shape)
    points = {"rpm": rpm, **{name: np.asarray(value, dtype=float) for name, value in given.items()}}
    Omega = rpm_to_rad_s(rpm)
    with np.errstate(all="ignore"):  # what overflows is reported by name below
        k_in, k_quad = equivalent_elastomer(point)
        _require_finite(points, shape, [("the elastomer's K'(X L), K''(X L)", (k_in, k_quad),
                                         "K1, K3, K5, K7, F, h1, amplitude and length")])
        k_eq, k_quad = stiffness * k_in, damping * k_quad
        alpha, khat = blade_alpha(point, Omega), stiffness_ratio(point, k_eq, Omega)
        _require_finite(points, shape, [("the blade stiffness alpha = EI/(m Omega^2 L^4)", (alpha,), "alpha_nominal and omega_nominal_rad_s"),
                                        ("the elastomer stiffness khat = K'/(m Omega^2 L)", (khat,), "K1 ... K7, mass_per_length and length")])
        modes = model_modes(model, alpha, khat, point.xi1, point.xi2, code)
        omega1, Psi1, Phi1 = modes.omega[..., 0], modes.Psi[..., 0], modes.Phi[..., 0]
        cstar = damping_ratio_of_viscous(point, k_quad / (omega1 * Omega), Omega)
        function, support, (what, made_by) = support_inputs(point, Omega)
        _require_finite(points, shape, [
            ("the blade's first lag mode (omega_1, Psi_1, int phi_1)", (omega1, Psi1, Phi1),
             "alpha_nominal, omega_nominal_rad_s, K1 ... K7, mass_per_length, length and modes"),
            ("the elastomer damping cstar = K''/(omega_1 Omega m Omega L)", (cstar,), "F, h1, mass_per_length and length"),
            (what, support, made_by),
        ])
        M, C, K = evaluate_mapped(code.load(function), omega1, Psi1, Phi1, cstar, *support)
        _require_finite(points, shape, [("the multiblade matrices M, C, K", (M, C, K), "every parameter of the model")])
    full = (np.broadcast_to(a, shape) for a in (Omega, omega1, Psi1, Phi1, cstar, k_eq))
    Omega, omega1, Psi1, Phi1, cstar, k_eq = full
    return LinearSystem(Omega, M, C, K, omega1, Psi1, Phi1, cstar, k_eq)


def kinetic_energy_weights(model: Model, M: np.ndarray) -> np.ndarray:
    """Weights ``w_i`` of the kinetic energy ``T = 1/2 sum_i w_i |x_i'|^2 + cross terms``.

    Each blade's equation is written per blade (one blade's mass-normalised
    lag mode, ``M_zz = 1``); the ``N`` blades carry ``N/2`` of it in each of
    ``z_c``, ``z_s`` (``sum_k cos^2 psi_k = N/2``). The fuselage rows hold
    the totals ``I_y``, ``I_x``. So ``w = (N/2, N/2, 1, 1) * diag(M)``, the
    diagonal of ``diag(N/2, N/2, 1, 1) M``, the symmetric kinetic-energy matrix.

    Parameters
    ----------
    model : Model
        For the number of blades ``N``.
    M : numpy.ndarray
        Mass matrices of ``linear_system``, ``(..., 4, 4)``.

    Returns
    -------
    numpy.ndarray
        ``w``, ``(..., 4)``, in ``COORDINATES`` order (nondimensional, over ``m L^3``).
    """
    scale = np.array([model.blades / 2, model.blades / 2, 1.0, 1.0])
    return scale * np.diagonal(M, axis1=-2, axis2=-1)


def state_matrix(M: np.ndarray, C: np.ndarray, K: np.ndarray) -> np.ndarray:
    """The first-order form of ``M X'' + C X' + K X = 0``: ``[[0, I], [-M^-1 K, -M^-1 C]]``.

    Parameters
    ----------
    M, C, K : numpy.ndarray
        Stacks of ``(n, n)`` matrices, ``(..., n, n)``.

    Returns
    -------
    numpy.ndarray
        ``(..., 2n, 2n)``, acting on ``(X, X')``; time over ``1/Omega``.
    """
    n = M.shape[-1]
    top = np.concatenate([np.zeros_like(M), np.broadcast_to(np.eye(n), M.shape)], axis=-1)
    bottom = np.concatenate([-np.linalg.solve(M, K), -np.linalg.solve(M, C)], axis=-1)
    return np.concatenate([top, bottom], axis=-2)


def oscillatory_modes(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The four eigenvalues with the largest imaginary parts and their displacement vectors.

    A real (overdamped) pair contributes its less stable eigenvalue first.

    Parameters
    ----------
    A : numpy.ndarray
        State matrices, ``(..., 8, 8)`` (``state_matrix``).

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        ``lam`` per rev, ``(..., 4)``, and ``vec``, ``(..., 4, 4)``: column
        ``j`` is the displacement part of mode ``j``'s eigenvector (unnormalised).
    """
    lam, vec = np.linalg.eig(A)
    n = A.shape[-1] // 2
    order = np.lexsort((-lam.real, -np.round(lam.imag, 12)), axis=-1)[..., :n]
    lam = np.take_along_axis(lam, order, axis=-1)
    vec = np.take_along_axis(vec[..., :n, :], order[..., None, :], axis=-1)
    return lam, vec


def energy_fractions(vec: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Kinetic-energy fraction of each coordinate in each mode, ``(..., 4 coordinates, 4 modes)``.

    ``e_ij = w_i |x_ij|^2 / sum_k w_k |x_kj|^2`` for mode ``j`` with
    displacement vector ``x_j`` (velocities ``s x_j`` give the same fractions);
    ``w`` from ``kinetic_energy_weights``. The cross terms of the kinetic
    energy (the hub's motion coupling lag and fuselage) belong to no single
    coordinate and are left out. Each column sums to 1.

    Parameters
    ----------
    vec : numpy.ndarray
        Displacement vectors, ``(..., 4, 4)``, column ``j`` mode ``j``.
    weights : numpy.ndarray
        ``(..., 4)``.

    Returns
    -------
    numpy.ndarray
        ``e``, ``(..., 4, 4)``: row ``i`` coordinate ``COORDINATES[i]``, column ``j`` mode ``j``.
    """
    content = weights[..., :, None] * np.abs(vec) ** 2
    return content / content.sum(axis=-2, keepdims=True)


_PERMUTATIONS = np.array(list(itertools.permutations(range(4))))

#: Content scores closer than this to the best are ambiguous (coalescence).
CONTENT_MARGIN = 0.2


def _content_scores(lam, fractions):
    """Score of each assignment of modes to ``MODE_LABELS``, ``(..., 24)``.

    An assignment scores the lag fractions (``z_c`` plus ``z_s``) of the two
    modes it calls lag, the pitch fraction of its pitch mode and the roll
    fraction of its roll mode, plus 0.5 if its progressive lag is the faster
    of its two lag modes.
    """
    lag = fractions[..., 0, :] + fractions[..., 1, :]
    l_r, l_p, b_y, b_x = _PERMUTATIONS.T
    faster = np.abs(lam[..., l_p].imag) > np.abs(lam[..., l_r].imag)
    return lag[..., l_r] + lag[..., l_p] + fractions[..., 2, :][..., b_y] + fractions[..., 3, :][..., b_x] + 0.5 * faster


def _continuity_costs(previous_vec, predicted_lam, lam, vec):
    """``sum (1 - MAC(previous, new)) + |lam_predicted - lam_new|/|lam_predicted|`` per assignment.

    ``MAC(u, v) = |u^H v|^2 / (|u|^2 |v|^2)``; the pairwise costs of old mode
    ``m`` becoming new mode ``k`` are summed along each of the 24 assignments.
    """
    overlap = np.abs(np.einsum("...im,...ik->...mk", np.conj(previous_vec), vec)) ** 2
    norms = np.sum(np.abs(previous_vec) ** 2, axis=-2)[..., :, None] * np.sum(np.abs(vec) ** 2, axis=-2)[..., None, :]
    scale = np.maximum(np.abs(predicted_lam), 1e-6)[..., :, None]
    pair = 1 - overlap / norms + np.abs(predicted_lam[..., :, None] - lam[..., None, :]) / scale
    return pair[..., np.arange(4), _PERMUTATIONS].sum(axis=-1)


def track_modes(lam, vec, weights, history=None):
    """Label the four modes at every speed (``axis=-2`` of ``lam``).

    Parameters
    ----------
    lam : numpy.ndarray
        Eigenvalues per rev, ``(..., n_speeds, 4)`` (``oscillatory_modes``).
    vec : numpy.ndarray
        Their displacement vectors, ``(..., n_speeds, 4, 4)``.
    weights : numpy.ndarray
        Kinetic-energy weights, ``(..., n_speeds, 4)`` (``kinetic_energy_weights``).
    history : tuple, optional
        ``(lam, vec)`` already labelled at the speeds just before these:
        ``lam`` of the last one or two speeds ``(..., k, 4)``, ``vec`` of the
        last speed ``(..., 4, 4)``; tracking continues from them.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        ``lam`` and ``vec`` with their mode axis in ``MODE_LABELS`` order.

    Notes
    -----
    At each speed the label assignment with the most energy content
    (``_content_scores`` of ``energy_fractions``) wins, so labels follow the
    physics through a veering. Where other assignments score within
    ``CONTENT_MARGIN`` of it (two modes sharing their content, as at a
    frequency coalescence), the one among them that best continues the
    previous speed wins: least change of mode shape (MAC) and of eigenvalue,
    the latter extrapolated linearly from the two previous speeds.
    """
    order = tracking_order(lam, vec, weights, history)
    return np.take_along_axis(lam, order, axis=-1), np.take_along_axis(vec, order[..., None, :], axis=-1)


def tracking_order(lam, vec, weights, history=None) -> np.ndarray:
    """The order that ``track_modes`` puts the modes in: ``order[..., i, j]`` is the mode labelled ``MODE_LABELS[j]`` at speed ``i``.

    Parameters are those of ``track_modes``.

    Returns
    -------
    numpy.ndarray
        Integer indices into the mode axis, ``(..., n_speeds, 4)``.
    """
    order = np.empty(lam.shape, dtype=int)
    past_lam = [] if history is None else list(np.moveaxis(history[0], -2, 0))[-2:]
    past_vec = None if history is None else history[1]
    for i in range(lam.shape[-2]):
        new_lam, new_vec = lam[..., i, :], vec[..., i, :, :]
        scores = _content_scores(new_lam, energy_fractions(new_vec, weights[..., i, :]))
        if not past_lam:
            choice = np.argmax(scores, axis=-1)
        else:
            predicted = 2 * past_lam[-1] - past_lam[-2] if len(past_lam) > 1 else past_lam[-1]
            costs = _continuity_costs(past_vec, predicted, new_lam, new_vec)
            near_best = scores >= scores.max(axis=-1, keepdims=True) - CONTENT_MARGIN
            choice = np.argmin(np.where(near_best, costs, np.inf), axis=-1)
        perm = _PERMUTATIONS[choice]
        order[..., i, :] = perm
        past_lam = past_lam[-1:] + [np.take_along_axis(new_lam, perm, axis=-1)]
        past_vec = np.take_along_axis(new_vec, perm[..., None, :], axis=-1)
    return order


def _normalised(vec, weights):
    """Columns scaled to ``sum_i w_i |x_i|^2 = 1``, their largest-energy coordinate real and positive."""
    content = weights[..., :, None] * np.abs(vec) ** 2
    vec = vec / np.sqrt(content.sum(axis=-2, keepdims=True))
    lead = np.take_along_axis(vec, np.argmax(content, axis=-2)[..., None, :], axis=-2)
    return vec * (np.conj(lead) / np.abs(lead))


@dataclass(frozen=True)
class ModeShapes:
    """The four tracked modes at a grid of operating points, in ``MODE_LABELS`` order.

    Shapes: ``P = (..., n_speeds)``, the points (speed on the last axis).

    Attributes
    ----------
    rpm : numpy.ndarray
        Rotor speeds, ``(n_speeds,)``, rpm.
    eigenvalues : numpy.ndarray
        ``s = sigma + i omega`` per rev, ``P + (4,)``, complex; ``omega >= 0``.
    vectors : numpy.ndarray
        Mode shapes, ``P + (4, 4)``, complex: row ``i`` is coordinate
        ``COORDINATES[i]`` (``z_c, z_s`` modal lag amplitudes of the blade's
        first mode, ``theta_y, theta_x`` radians), column ``j`` mode
        ``MODE_LABELS[j]``; the motion is ``Re(x_j e^{s_j tau})``. Each
        column has unit kinetic-energy norm ``sum_i w_i |x_ij|^2 = 1`` and
        its largest-energy coordinate real and positive.
    weights : numpy.ndarray
        Kinetic-energy weights ``w``, ``P + (4,)`` (``kinetic_energy_weights``).
    """

    rpm: np.ndarray
    eigenvalues: np.ndarray
    vectors: np.ndarray
    weights: np.ndarray

    @property
    def Omega(self) -> np.ndarray:
        """Rotor speeds, rad/s, ``(n_speeds,)``."""
        return rpm_to_rad_s(self.rpm)

    @property
    def sigma_per_s(self) -> np.ndarray:
        """Decay rates ``sigma Omega``, 1/s, ``P + (4,)``; ``> 0`` is unstable."""
        return self.eigenvalues.real * self.Omega[:, None]

    @property
    def freq_hz(self) -> np.ndarray:
        """Fixed-frame frequencies ``omega Omega / (2 pi)``, Hz, ``P + (4,)``."""
        return np.abs(self.eigenvalues.imag) * self.Omega[:, None] / (2 * np.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        """``zeta = -sigma/|s|``, ``P + (4,)``; negative is unstable, 1 an overdamped (real) mode; NaN where ``s = 0``."""
        with np.errstate(invalid="ignore"):
            return -self.eigenvalues.real / np.abs(self.eigenvalues)

    @property
    def fractions(self) -> np.ndarray:
        """Kinetic-energy fraction of each coordinate in each mode, ``P + (4, 4)`` (``energy_fractions``)."""
        return energy_fractions(self.vectors, self.weights)

    def fraction(self, name: str) -> np.ndarray:
        """Energy fraction of ``FRACTIONS[name]`` (``"lag"``, ``"roll"``, ``"pitch"``) in each mode, ``P + (4,)``."""
        rows = [COORDINATES.index(c) for c in FRACTIONS[name]]
        return self.fractions[..., rows, :].sum(axis=-2)


def speed_axis(rpm) -> np.ndarray:
    """``rpm`` as the speed axis of a sweep: one speed or a one-dimensional, strictly increasing sequence in range.

    Parameters
    ----------
    rpm : float or array_like

    Returns
    -------
    numpy.ndarray
        ``(n_speeds,)``, rpm.

    Raises
    ------
    ValidationError
        Naming ``rpm`` otherwise.
    """
    rpm = np.atleast_1d(np.asarray(rpm, dtype=float))
    if rpm.ndim != 1 or rpm.size < 1 or (rpm.size > 1 and not np.all(np.diff(rpm) > 0)):
        raise ValidationError("rpm must be one speed or a one-dimensional, strictly increasing sequence of speeds", "rpm")
    return check_rpm(rpm)


class _Grid:
    """Speeds and parameter points of a call, flattened to ``(locations, speeds)``, checked once.

    ``fields``: the model fields given at points (``xi1``, ``xi2``,
    ``amplitude``, or any of ``model_points.VARIABLE_FIELDS``), arrays that
    broadcast against ``rpm`` on the last axis.
    """

    def __init__(self, model, rpm, fields):
        rpm = speed_axis(rpm)
        fields = {name: np.asarray(getattr(model, name) if value is None else value, dtype=float) for name, value in fields.items()}
        names = ", ".join(fields)
        try:
            self.shape = np.broadcast_shapes(*(v.shape for v in fields.values()), rpm.shape)
        except ValueError:
            shapes = ", ".join(str(v.shape) for v in fields.values())
            raise ValidationError(f"{names} (shapes {shapes}) must broadcast against rpm ({rpm.size} speeds, the last axis)") from None
        if self.shape[-1] != rpm.size:
            raise ValidationError(f"the last axis of {names} must be rpm's ({rpm.size} speeds) or 1")
        total = int(np.prod(self.shape))
        if total > MAX_POINTS:
            varying = ", ".join([name for name, v in fields.items() if v.size > 1] + ["rpm"])
            raise ValidationError(
                f"{' x '.join(str(n) for n in self.shape)} = {total:,} operating points ({names} and rpm broadcast "
                f"together), more than the {MAX_POINTS:,} of one call: use coarser grids (fewer {varying.rsplit(', ', 1)[0]}"
                f"{' or ' + varying.rsplit(', ', 1)[1] if ', ' in varying else ''} values) or split the study"
            )
        self.rpm = rpm
        self.locations = total // rpm.size
        self.inputs = {name: np.broadcast_to(v, self.shape).reshape(self.locations, rpm.size) for name, v in fields.items()}


def _block(model, grid, locations, speeds, history):
    """Tracked modes of the points ``[locations, speeds]`` of ``grid``, continuing ``history``."""
    rpm = grid.rpm[speeds]
    inputs = {name: v[locations, speeds] for name, v in grid.inputs.items()}
    system = linear_system(model, rpm, **inputs)
    try:
        lam, vec = oscillatory_modes(state_matrix(system.M, system.C, system.K))
    except np.linalg.LinAlgError as err:
        raise ValidationError(f"the state matrix has no computable eigenvalues between {rpm[0]:g} and {rpm[-1]:g} rpm "
                              f"(entries of M, C, K up to {max(np.abs(a).max() for a in (system.M, system.C, system.K)):g}): "
                              "bring the model's parameters into their ranges") from err
    weights = kinetic_energy_weights(model, system.M)
    lam, vec = track_modes(lam, vec, weights, history)
    shapes = ModeShapes(rpm, lam, _normalised(vec, weights), weights)
    points = dict(zip(("rpm", *inputs), np.broadcast_arrays(rpm, *inputs.values())))
    _require_finite(points, lam.shape[:-1], [
        ("the decay rates and frequencies (sigma_per_s, freq_hz)", (shapes.sigma_per_s, shapes.freq_hz),
         "every parameter of the model"),
        ("the damping ratio -sigma/|s| (a mode with s = 0: no stiffness and no damping)", (shapes.damping_ratio,),
         "roll_frequency_hz, pitch_frequency_hz and the elastomer (K1 ... h1)"),
        ("the energy fractions", (shapes.fractions,), "every parameter of the model"),
    ])
    tracked = lam if history is None else np.concatenate([history[0], lam], axis=-2)
    return shapes, (tracked[..., -2:, :], vec[..., -1, :, :])


def _blocks(model, grid):
    """Blocks of at most ``BLOCK_POINTS`` points: consecutive speeds of consecutive locations.

    As many locations per block as fit, so that the tracking, a loop along
    speed, runs over as few blocks of locations as possible.
    """
    n_locations = min(grid.locations, BLOCK_POINTS)
    n_speeds = max(1, BLOCK_POINTS // n_locations)
    for start in range(0, grid.locations, n_locations):
        locations = slice(start, min(grid.locations, start + n_locations))
        history = None
        for first in range(0, grid.rpm.size, n_speeds):
            speeds = slice(first, min(grid.rpm.size, first + n_speeds))
            shapes, history = _block(model, grid, locations, speeds, history)
            yield locations, speeds, shapes


def mode_shapes(model: Model, rpm, xi1=None, xi2=None, amplitude=None, **fields) -> ModeShapes:
    """Eigenvalues and eigenvectors of the four tracked modes, in ``MODE_LABELS`` order.

    Parameters
    ----------
    model : Model
        The rotor and fuselage.
    rpm : float or array_like
        One speed, or a one-dimensional strictly increasing sequence of
        speeds (rpm): the axis along which modes are tracked.
    xi1, xi2, amplitude : float or array_like, optional
        Stations over ``L`` and elastomer amplitude ``X = D/L``; default the
        model's. Arrays broadcast against rpm on the last axis, e.g. ``xi1``
        of shape ``(n_locations, 1)``.
    **fields : float or array_like, optional
        Any other scalar model field at points (``model_points.VARIABLE_FIELDS``),
        broadcast likewise.

    Returns
    -------
    ModeShapes
        Arrays of shape ``P + ...`` with ``P`` the broadcast shape of the
        arguments (``(n_speeds,)`` for a plain sweep).

    Raises
    ------
    ValidationError
        For inputs out of range, more than ``MAX_POINTS`` points, or a
        non-finite result (naming what made it).
    """
    grid = _Grid(model, rpm, dict(xi1=xi1, xi2=xi2, amplitude=amplitude, **fields))
    n, s = grid.locations, grid.rpm.size
    eigenvalues = np.empty((n, s, 4), complex)
    vectors = np.empty((n, s, 4, 4), complex)
    weights = np.empty((n, s, 4))
    for locations, speeds, block in _blocks(model, grid):
        eigenvalues[locations, speeds] = block.eigenvalues
        vectors[locations, speeds] = block.vectors
        weights[locations, speeds] = block.weights
    shape = grid.shape
    return ModeShapes(grid.rpm, eigenvalues.reshape(shape + (4,)), vectors.reshape(shape + (4, 4)), weights.reshape(shape + (4,)))


def modal_eigenvalues(model: Model, rpm, xi1=None, xi2=None, amplitude=None, **fields) -> tuple[np.ndarray, np.ndarray]:
    """Tracked eigenvalues per rev in ``MODE_LABELS`` order, and ``Omega``.

    Parameters are those of ``mode_shapes``.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Eigenvalues ``s = sigma + i omega`` per rev of shape ``P + (4,)``,
        and the rotor speed ``Omega`` (rad/s) broadcast to ``P``.
    """
    shapes = mode_shapes(model, rpm, xi1, xi2, amplitude, **fields)
    return shapes.eigenvalues, np.broadcast_to(shapes.Omega, shapes.eigenvalues.shape[:-1])


def eigen_sweep(model, rpm) -> pd.DataFrame:
    """Frequencies, decay rates and energy fractions of the four labelled modes versus rotor speed.

    Parameters
    ----------
    model : Model, BearinglessHubModel or ArticulatedModel
        The rotor and its support; an ``ArticulatedModel`` is analysed by
        ``articulated.eigen_sweep``. On the translating hub (a
        ``BearinglessHubModel``, an ``ArticulatedModel`` with ``support =
        "hub_xy"``) the support's modes are ``hub_x``, ``hub_y`` and their
        fractions ``hub_x_fraction``, ``hub_y_fraction`` in place of
        ``roll_fraction``, ``pitch_fraction``.
    rpm : float or array_like
        One speed, or a one-dimensional strictly increasing sequence of
        speeds, rpm.

    Returns
    -------
    pandas.DataFrame
        One row per speed and mode (``MODE_LABELS`` order): ``rpm``, ``mode``,
        ``freq_hz`` (``omega Omega/(2 pi)``), ``sigma_per_s`` (``sigma Omega``;
        ``> 0`` is unstable), ``damping_ratio`` (``-sigma/|s|``),
        ``lag_fraction``, ``roll_fraction``, ``pitch_fraction`` (kinetic-energy
        fractions, ``FRACTIONS``; they sum to 1). ``attrs["warnings"]`` lists
        elastomer-range notes.
    """
    if model.rotor == "articulated":
        from . import articulated  # it builds on this module

        return articulated.eigen_sweep(model, rpm)
    shapes = mode_shapes(model, rpm)
    n = shapes.rpm.size
    columns = {
        "rpm": np.repeat(shapes.rpm, 4),
        "mode": np.tile(mode_labels(model), n),
        "freq_hz": shapes.freq_hz.ravel(),
        "sigma_per_s": shapes.sigma_per_s.ravel(),
        "damping_ratio": shapes.damping_ratio.ravel(),
    }
    columns.update({f"{name}_fraction": shapes.fraction(name).ravel() for name in FRACTIONS})
    frame = pd.DataFrame(columns)
    if model.support == "hub_xy":  # x and y in the places of theta_y and theta_x (linear_system)
        frame = frame.rename(columns={"pitch_fraction": "hub_x_fraction", "roll_fraction": "hub_y_fraction"})
        frame = frame[[*frame.columns[:6], "hub_x_fraction", "hub_y_fraction"]]
    frame.attrs["warnings"] = range_warnings(model, model.amplitude * model.length, what="elastomer amplitudes D = X L")
    return frame
