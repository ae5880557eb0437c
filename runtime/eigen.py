"""Linear ground-resonance eigenanalysis of the rotor/fuselage (spec section 3).

At each operating point (rotor speed ``Omega``, elastomer amplitude ``X``,
stations ``xi1``, ``xi2``):

1. elastomer equivalent elements ``K_eq = K'(X L)``, ``K'' = K''(X L)``
   (generated describing functions);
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
``body_pitch``, ``body_roll`` and tracked through frequency coalescence
(``track_modes``).
"""

import itertools
from dataclasses import dataclass

import numpy as np
import pandas as pd

from . import contract, generated
from .blade_modes import evaluate_mapped, rotating_modes
from .elastomer import equivalent_elastomer, range_warnings
from .errors import ValidationError
from .model_points import ModelPoints, check_points
from .operating_point import (
    blade_alpha,
    check_rpm,
    damping_ratio_of_viscous,
    landing_gear,
    rpm_to_rad_s,
    stiffness_ratio,
)

MODE_LABELS = ("lag_regressive", "lag_progressive", "body_pitch", "body_roll")

@dataclass(frozen=True)
class LinearSystem:
    """``M, C, K`` of shape ``(..., 4, 4)`` per operating point, with what made them."""

    Omega: np.ndarray
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    omega1: np.ndarray
    Psi1: np.ndarray
    Phi1: np.ndarray
    cstar: np.ndarray
    k_eq: np.ndarray


def linear_system(model, rpm, xi1=None, xi2=None, amplitude=None, **fields):
    """The linear multiblade system at each point; arrays broadcast together.

    ``rpm`` rotor speed; ``xi1``, ``xi2``, ``amplitude`` (nondimensional
    ``X = D/L``) and any other field of ``model_points.VARIABLE_FIELDS``
    given by keyword (``zeta_roll``, ``K1``, ...) default to the model's and
    may be arrays that broadcast against ``rpm``. Every point must pass the
    checks of ``Model`` (``ValidationError`` otherwise; find the points that
    do with ``model_points.point_validity``).
    """
    generated.check_blades(model)
    given = {name: value for name, value in dict(xi1=xi1, xi2=xi2, amplitude=amplitude, **fields).items() if value is not None}
    check_points(model, **given)
    point = ModelPoints(model, **given)
    rpm = check_rpm(rpm)
    shape = np.broadcast_shapes(rpm.shape, point.shape)
    Omega = rpm_to_rad_s(rpm)
    k_eq, k_quad = equivalent_elastomer(point)
    modes = rotating_modes(blade_alpha(point, Omega), stiffness_ratio(point, k_eq, Omega), point.xi1, point.xi2, model.modes)
    omega1, Psi1, Phi1 = modes.omega[..., 0], modes.Psi[..., 0], modes.Phi[..., 0]
    cstar = damping_ratio_of_viscous(point, k_quad / (omega1 * Omega), Omega)
    M, C, K = evaluate_mapped(
        contract.LINEAR_MULTIBLADE,
        omega1, Psi1, Phi1, cstar, point.xi_h, point.I_x, point.I_y, *landing_gear(point, Omega),
    )
    full = (np.broadcast_to(a, shape) for a in (Omega, omega1, Psi1, Phi1, cstar, k_eq))
    Omega, omega1, Psi1, Phi1, cstar, k_eq = full
    return LinearSystem(Omega, M, C, K, omega1, Psi1, Phi1, cstar, k_eq)


def state_matrix(M, C, K):
    """``[[0, I], [-M^-1 K, -M^-1 C]]`` for stacks of ``(4, 4)`` matrices."""
    n = M.shape[-1]
    top = np.concatenate([np.zeros_like(M), np.broadcast_to(np.eye(n), M.shape)], axis=-1)
    bottom = np.concatenate([-np.linalg.solve(M, K), -np.linalg.solve(M, C)], axis=-1)
    return np.concatenate([top, bottom], axis=-2)


def oscillatory_modes(A):
    """The four eigenvalues with the largest imaginary parts and their displacement vectors.

    A real (overdamped) pair contributes its less stable eigenvalue first.
    Returns ``(lam, vec)`` of shapes ``(..., 4)`` and ``(..., 4, 4)``
    (column ``j`` is the displacement part of mode ``j``).
    """
    lam, vec = np.linalg.eig(A)
    n = A.shape[-1] // 2
    order = np.lexsort((-lam.real, -np.round(lam.imag, 12)), axis=-1)[..., :n]
    lam = np.take_along_axis(lam, order, axis=-1)
    vec = np.take_along_axis(vec[..., :n, :], order[..., None, :], axis=-1)
    return lam, vec


_PERMUTATIONS = np.array(list(itertools.permutations(range(4))))

#: Content scores closer than this to the best are ambiguous (coalescence).
CONTENT_MARGIN = 0.2


def _content_scores(lam, vec, mass_diagonal):
    """Score of each assignment of modes to ``MODE_LABELS``, ``(..., 24)``.

    Content of mode ``j`` in coordinate ``i`` is ``M_ii |x_ij|^2`` normalised
    over ``i`` (kinetic-energy weights). An assignment scores the lag content
    of the two modes it calls lag, the pitch content of its pitch mode and the
    roll content of its roll mode, plus 0.5 if its progressive lag is the
    faster of its two lag modes.
    """
    content = mass_diagonal[..., :, None] * np.abs(vec) ** 2
    content = content / content.sum(axis=-2, keepdims=True)
    lag = content[..., 0, :] + content[..., 1, :]
    l_r, l_p, b_y, b_x = _PERMUTATIONS.T
    faster = np.abs(lam[..., l_p].imag) > np.abs(lam[..., l_r].imag)
    return lag[..., l_r] + lag[..., l_p] + content[..., 2, :][..., b_y] + content[..., 3, :][..., b_x] + 0.5 * faster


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


def track_modes(lam, vec, mass_diagonal):
    """Label the four modes at every speed (``axis=-2`` of ``lam``).

    ``lam``: ``(..., n_speeds, 4)``, ``vec``: ``(..., n_speeds, 4, 4)``,
    ``mass_diagonal``: ``(..., n_speeds, 4)``. At each speed the label
    assignment with the most content (``_content_scores``) wins, so labels
    follow the physics through a veering. Where other assignments score within
    ``CONTENT_MARGIN`` of it (two modes sharing their content, as at a
    frequency coalescence), the one among them that best continues the
    previous speed wins: least change of mode shape (MAC) and of eigenvalue,
    the latter extrapolated linearly from the two previous speeds.
    Returns ``lam`` with its last axis in ``MODE_LABELS`` order.
    """
    n_speeds = lam.shape[-2]
    out_lam = np.empty_like(lam)
    out_vec = np.empty_like(vec)
    for i in range(n_speeds):
        new_lam, new_vec = lam[..., i, :], vec[..., i, :, :]
        scores = _content_scores(new_lam, new_vec, mass_diagonal[..., i, :])
        if i == 0:
            choice = np.argmax(scores, axis=-1)
        else:
            previous = out_lam[..., i - 1, :]
            predicted = 2 * previous - out_lam[..., i - 2, :] if i > 1 else previous
            costs = _continuity_costs(out_vec[..., i - 1, :, :], predicted, new_lam, new_vec)
            near_best = scores >= scores.max(axis=-1, keepdims=True) - CONTENT_MARGIN
            choice = np.argmin(np.where(near_best, costs, np.inf), axis=-1)
        perm = _PERMUTATIONS[choice]
        out_lam[..., i, :] = np.take_along_axis(new_lam, perm, axis=-1)
        out_vec[..., i, :, :] = np.take_along_axis(new_vec, perm[..., None, :], axis=-1)
    return out_lam


def modal_eigenvalues(model, rpm, xi1=None, xi2=None, amplitude=None):
    """Tracked eigenvalues per rev, ``(..., n_speeds, 4)`` in ``MODE_LABELS`` order, and ``Omega``.

    ``rpm`` is the last axis of the points; the other arguments broadcast
    against it (e.g. ``xi1`` of shape ``(n_locations, 1)``).
    """
    rpm = np.asarray(rpm, dtype=float)
    if rpm.ndim != 1 or rpm.size < 1 or (rpm.size > 1 and np.any(np.diff(rpm) <= 0)):
        raise ValidationError("rpm must be a one-dimensional, strictly increasing sequence of speeds")
    system = linear_system(model, rpm, xi1, xi2, amplitude)
    lam, vec = oscillatory_modes(state_matrix(system.M, system.C, system.K))
    return track_modes(lam, vec, np.diagonal(system.M, axis1=-2, axis2=-1)), system.Omega


def eigen_sweep(model, rpm):
    """Frequencies and decay rates of the four labelled modes versus rotor speed.

    Returns a DataFrame with one row per speed and mode: ``rpm``, ``mode``,
    ``freq_hz`` (``omega Omega/(2 pi)``), ``sigma_per_s`` (``sigma Omega``;
    ``> 0`` is unstable). ``df.attrs["warnings"]`` lists elastomer-range notes.
    """
    lam, Omega = modal_eigenvalues(model, rpm)
    rpm = np.asarray(rpm, dtype=float)
    frame = pd.DataFrame(
        {
            "rpm": np.repeat(rpm, 4),
            "mode": np.tile(MODE_LABELS, rpm.size),
            "freq_hz": (np.abs(lam.imag) * Omega[:, None] / (2 * np.pi)).ravel(),
            "sigma_per_s": (lam.real * Omega[:, None]).ravel(),
        }
    )
    frame.attrs["warnings"] = range_warnings(model, model.amplitude * model.length, what="elastomer amplitudes D = X L")
    return frame
