"""Derivatives of the eigenvalues with respect to model parameters, through the whole chain.

The design parameters ``p`` are scalar model fields (``model_points``; a
``Tie`` makes a field follow one of them). At each rotor speed ``Omega`` of a
fixed set the eigenanalysis of ``eigen`` is the chain

1. elastomer: ``s K'(X L)``, ``d K''(X L)`` (generated describing functions
   of ``X`` and ``K1 .. h1``; ``s``, ``d`` the blades' uniform stiffness and
   damping factors, ``model_points.uniform_factor``);
2. blade: ``M_r``, ``K_r``, ``Phi``, ``Psi`` of the Ritz basis (generated
   ``blade_ritz`` of ``alpha = alpha_0 (Omega_0/Omega)^2``,
   ``khat = K'/(m Omega^2 L)``, ``xi1``, ``xi2``), the first mode
   ``K_r a_1 = w_1^2 M_r a_1`` with ``a_1^T M_r a_1 = 1``, and
   ``omega_1 = w_1``, ``Psi_1 = Psi . a_1``, ``Phi_1 = Phi . a_1``;
3. ``C* = K''/(omega_1 Omega) / (m Omega L)``, the landing gear, and ``M``,
   ``C``, ``K`` of the generated multiblade equations;
4. ``A = [[0, I], [-M^-1 K, -M^-1 C]]``, ``A x_i = lambda_i x_i``.

Derivatives (no finite differences anywhere):

- steps 1-3 by CasADi's automatic differentiation of the serialized generated
  functions, composed with the nondimensional groups of ``operating_point``
  (the same functions the numeric chain uses, applied to CasADi symbols);
- the Ritz mode by its modal expansion over all ``n`` Ritz modes (exact in the
  Ritz space, for a simple ``w_1``)::

      d(w_1^2) = a_1^T (dK_r - w_1^2 dM_r) a_1
      da_1     = sum_{m > 1} a_m [a_m^T (dK_r - w_1^2 dM_r) a_1] / (w_1^2 - w_m^2) - 1/2 (a_1^T dM_r a_1) a_1

  so ``d omega_1 = d(w_1^2)/(2 w_1)``, ``dPsi_1 = dPsi . a_1 + Psi . da_1``;
- ``d(M^-1 K) = M^-1 (dK - dM M^-1 K)`` (likewise ``C``), and the eigenvalues
  by the eigenvector formula ``d lambda_i = y_i^H dA x_i / (y_i^H x_i)``, the
  left eigenvectors ``y_i^H`` being the rows of ``X^-1`` (so ``y_i^H x_i = 1``).

Eigenvalues are per rev; ``sigma = Re(lambda) Omega`` in 1/s. Near a
coalescence of two eigenvalues ``X`` is ill-conditioned and the derivatives
are large: that is the eigenvalues' own behaviour, not an error.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from . import contract, generated
from .blade_modes import rotating_modes
from .design_space import Tie, check_ties, with_ties
from .elastomer import law_inputs
from .eigen import state_matrix
from .errors import ValidationError
from .model_points import ModelPoints, check_field_name, uniform_factor
from .parameters import Model
from .operating_point import blade_alpha, check_rpm, damping_ratio_of_viscous, landing_gear, rpm_to_rad_s, stiffness_ratio


def require_cantilever_basis(model: Model) -> None:
    """Raise ``ValidationError`` naming ``blade_basis`` unless ``model`` is in the cantilever basis.

    The derivatives go through the generated Rayleigh-Ritz matrices
    (``blade_ritz``); the finite-element basis has no such chain yet.
    """
    if model.blade_basis != "cantilever":
        raise ValidationError(f"the derivatives go through the Rayleigh-Ritz matrices of the cantilever basis; "
                              f"blade_basis must be cantilever here, got {model.blade_basis!r}", "blade_basis")


@dataclass(frozen=True)
class EigenDerivatives:
    """The eigenvalues at each speed and their derivatives with respect to ``p``.

    ``lam``: ``(n_speeds, 8)`` per rev (the eigenvalues of ``A``, NumPy's
    order); ``dlam``: ``(n_speeds, 8, k)``, ``d lambda/d p_k``; ``Omega``:
    ``(n_speeds,)`` rad/s; ``M``, ``C``, ``K``: ``(n_speeds, 4, 4)``.
    """

    rpm: np.ndarray
    Omega: np.ndarray
    lam: np.ndarray
    dlam: np.ndarray
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray

    @property
    def sigma_per_s(self) -> np.ndarray:
        """``Re(lambda) Omega`` (1/s), ``(n_speeds, 8)``."""
        return self.lam.real * self.Omega[:, None]

    @property
    def dsigma_per_s(self) -> np.ndarray:
        """``d sigma/d p`` (1/s per unit of each parameter), ``(n_speeds, 8, k)``."""
        return self.dlam.real * self.Omega[:, None, None]


def _per_speed(value, count):
    """A number or expression per speed as a ``count x 1`` CasADi column."""
    if isinstance(value, ca.MX):
        return value if value.shape == (count, 1) else ca.repmat(value, count, 1)
    numbers = value.full() if isinstance(value, ca.DM) else np.asarray(value, dtype=float)
    return ca.DM(np.broadcast_to(numbers.ravel(), (count,)) if numbers.size == 1 else numbers.reshape(count))


def _stacked(matrices, count, rows, cols, k):
    """Column-major ``vec`` blocks of ``count`` matrices (and ``k`` derivatives) as NumPy ``(count, [k,] rows, cols)``."""
    array = np.asarray(matrices).reshape(count, cols, rows, *((k,) if k else ()))
    return np.moveaxis(array, (1, 2), (-1, -2)) if not k else np.moveaxis(array, (1, 2, 3), (3, 2, 1))


class EigenvalueChain:
    """The eigenanalysis at fixed speeds as a function of design parameters, with derivatives.

    The CasADi functions of the chain are built once here; ``evaluate(p)``
    gives the eigenvalues and their derivatives at one parameter point.

    Parameters
    ----------
    model : Model
        Every field that is not a parameter.
    names : sequence of str
        The parameters ``p`` (fields of ``model_points.VARIABLE_FIELDS``), in order.
    rpm : array_like
        The rotor speeds (rpm), one-dimensional.
    ties : sequence of Tie or str
        Fields that follow a parameter, ``target = factor * source``.
    """

    def __init__(self, model: Model, names: Sequence[str], rpm: ArrayLike, ties: Sequence[Tie | str] = ()):
        require_cantilever_basis(model)
        self.model = model
        self.names = tuple(names)
        for name in self.names:
            check_field_name(name)
        if len(set(self.names)) != len(self.names):
            raise ValidationError(f"parameters must be distinct, got {', '.join(self.names)}", "names")
        self.ties = tuple(Tie.parse(t) if isinstance(t, str) else t for t in ties)
        check_ties(self.ties, self.names)
        self.rpm = check_rpm(np.atleast_1d(rpm))
        if self.rpm.ndim != 1:
            raise ValidationError("rpm must be one-dimensional", "rpm")
        generated.check_blades(model)
        self._build()

    def _build(self):
        count, k, n = self.rpm.size, len(self.names), self.model.modes
        p = ca.MX.sym("p", k)
        point = ModelPoints(self.model, **with_ties({name: p[i] for i, name in enumerate(self.names)}, self.ties))
        Omega = rpm_to_rad_s(self.rpm)
        describing = generated.load(contract.describing_function(self.model.describing, self.model.extrapolation), "casadi")
        k_in, k_quad = describing(point.amplitude * point.length, point.elastomer_params, *law_inputs(point))
        #: ``K'(X L)`` (N/m) as a CasADi function of ``p``, for constraints (``None`` if it does not depend on ``p``).
        self.in_phase_stiffness = ca.Function("design_k_in", [p], [k_in]) if ca.depends_on(ca.MX(k_in), p) else None
        k_in = k_in * uniform_factor(point, "blade_stiffness_scale")
        k_quad = k_quad * uniform_factor(point, "blade_damping_scale")
        # Steps 1-2: the Ritz matrices and their derivatives.
        alpha = _per_speed(blade_alpha(point, Omega), count)
        khat = _per_speed(stiffness_ratio(point, k_in, Omega), count)
        xi1, xi2 = _per_speed(point.xi1, 1), _per_speed(point.xi2, 1)
        ritz = generated.load(contract.BLADE_RITZ, "casadi")
        blocks = [ritz(alpha[j], khat[j], xi1, xi2) for j in range(count)]
        ritz_parts = [ca.vertcat(*[ca.vec(b[i][:n, :n] if i < 2 else b[i][:n]) for b in blocks]) for i in range(4)]
        self._blade = ca.Function(
            "design_blade", [p], [alpha, khat, xi1, xi2, *(ca.jacobian(part, p) for part in ritz_parts)]
        )
        # Step 3: M, C, K from the blade mode and their directional derivatives.
        omega1, Psi1, Phi1 = (ca.MX.sym(name, count) for name in ("omega1", "Psi1", "Phi1"))
        cstar = _per_speed(damping_ratio_of_viscous(point, k_quad / (omega1 * Omega), Omega), count)
        gear = [_per_speed(g, count) for g in landing_gear(point, Omega)]
        linear = generated.load(contract.LINEAR_MULTIBLADE, "casadi")
        fixed = [_per_speed(v, 1) for v in (point.xi_h, point.I_x, point.I_y)]
        outputs = []
        for j in range(count):
            M, C, K = linear(omega1[j], Psi1[j], Phi1[j], cstar[j], *fixed, *(g[j] for g in gear))
            outputs += [ca.vec(M), ca.vec(C), ca.vec(K)]
        out = ca.vertcat(*outputs)
        inputs = ca.vertcat(p, omega1, Psi1, Phi1)
        seeds = ca.MX.sym("seeds", inputs.shape[0], k)
        self._state = ca.Function("design_state", [p, omega1, Psi1, Phi1, seeds], [out, ca.jtimes(out, inputs, seeds)])

    def evaluate(self, p: ArrayLike) -> EigenDerivatives:
        """Eigenvalues and their derivatives at the parameter values ``p`` (in ``names`` order).

        Parameters
        ----------
        p : array_like
            One value per parameter (the fields' units).

        Returns
        -------
        EigenDerivatives
        """
        p = np.asarray(p, dtype=float).reshape(-1)
        count, k, n = self.rpm.size, len(self.names), self.model.modes
        alpha, khat, xi1, xi2, dM_r, dK_r, dPhi, dPsi = (v.full() for v in self._blade(p))
        modes = rotating_modes(alpha.ravel(), khat.ravel(), float(xi1[0, 0]), float(xi2[0, 0]), n)
        w_sq = modes.omega**2
        a1 = modes.vectors[..., 0]
        dM_r, dK_r = (_stacked(d, count, n, n, k) for d in (dM_r, dK_r))  # (count, k, n, n)
        dPhi, dPsi = (np.asarray(d).reshape(count, n, k).swapaxes(-1, -2) for d in (dPhi, dPsi))  # (count, k, n)
        dM_a1 = np.einsum("skrc,sc->skr", dM_r, a1)
        g = np.einsum("srm,skr->skm", modes.vectors, np.einsum("skrc,sc->skr", dK_r, a1) - w_sq[:, None, :1] * dM_a1)
        gap = np.where(np.arange(n) > 0, w_sq[:, :1] - w_sq, np.inf)
        c = g / gap[:, None, :]
        c[..., 0] = -0.5 * np.einsum("sr,skr->sk", a1, dM_a1)
        d_omega1 = g[..., 0] / (2 * modes.omega[:, None, 0])
        d_Psi1 = np.einsum("skr,sr->sk", dPsi, a1) + np.einsum("sm,skm->sk", modes.Psi, c)
        d_Phi1 = np.einsum("skr,sr->sk", dPhi, a1) + np.einsum("sm,skm->sk", modes.Phi, c)
        seeds = np.concatenate([np.eye(k), d_omega1, d_Psi1, d_Phi1], axis=0)
        out, d_out = self._state(p, modes.omega[:, 0], modes.Psi[:, 0], modes.Phi[:, 0], seeds)
        M, C, K = np.moveaxis(_stacked(out.full(), count * 3, 4, 4, 0).reshape(count, 3, 4, 4), 1, 0)
        dM, dC, dK = np.moveaxis(_stacked(d_out.full(), count * 3, 4, 4, k).reshape(count, 3, k, 4, 4), 1, 0)
        A = state_matrix(M, C, K)
        lam, X = np.linalg.eig(A)
        M_k = M[:, None]
        d_bottom = np.concatenate(
            [-np.linalg.solve(M_k, dK - dM @ np.linalg.solve(M, K)[:, None]),
             -np.linalg.solve(M_k, dC - dM @ np.linalg.solve(M, C)[:, None])],
            axis=-1,
        )  # (count, k, 4, 8): the bottom block rows of dA
        left = np.linalg.inv(X)[:, :, 4:]  # y_i^H restricted to the rows where dA is not zero
        dlam = np.einsum("sir,skrc,sci->sik", left, d_bottom, X)
        return EigenDerivatives(self.rpm, rpm_to_rad_s(self.rpm), lam, dlam, M, C, K)
