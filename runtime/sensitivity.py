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

The articulated rotor's chain (``ArticulatedEigenvalueChain``) is steps 3-4
alone: its generated equations (``contract.articulated_linear``) take its SI
fields directly (``articulated.linear_inputs``), and its collective lag
``M0 z'' + C0 z' + K0 z = 0`` is a second state matrix whose eigenvalues and
derivatives come by the same formula. ``eigenvalue_chain`` gives the chain of
a model's configuration.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from . import articulated, contract, generated
from .blade_modes import rotating_modes
from .design_space import Tie, check_ties, with_ties
from .elastomer import law_inputs
from .eigen import state_matrix, support_inputs
from .errors import ValidationError
from .model_points import ModelPoints, check_field_name, uniform_factor
from .parameters import Model
from .operating_point import blade_alpha, check_rpm, damping_ratio_of_viscous, rpm_to_rad_s, stiffness_ratio


def require_differentiable(model) -> None:
    """Raise ``ValidationError`` naming ``blade_basis`` unless ``model`` has a chain of derivatives.

    Every configuration has one; the bearingless rotor's goes through the
    cantilever basis (``require_cantilever_basis``).
    """
    if model.rotor == "bearingless":
        require_cantilever_basis(model)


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

    ``lam``: ``(n_speeds, n)`` per rev, the eigenvalues of each state matrix
    in turn (NumPy's order within each): ``blocks`` gives their sizes, ``(8,)``
    for the seed's coupled system, ``(8, 2)`` for the articulated rotor's
    coupled system and its collective lag; ``dlam``: ``(n_speeds, n, k)``,
    ``d lambda/d p_k``; ``Omega``: ``(n_speeds,)`` rad/s; ``M``, ``C``, ``K``:
    ``(n_speeds, 4, 4)``, the coupled system's.
    """

    rpm: np.ndarray
    Omega: np.ndarray
    lam: np.ndarray
    dlam: np.ndarray
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    blocks: tuple = (8,)

    @property
    def sigma_per_s(self) -> np.ndarray:
        """``Re(lambda) Omega`` (1/s), ``(n_speeds, 8)``."""
        return self.lam.real * self.Omega[:, None]

    @property
    def dsigma_per_s(self) -> np.ndarray:
        """``d sigma/d p`` (1/s per unit of each parameter), ``(n_speeds, n, k)``."""
        return self.dlam.real * self.Omega[:, None, None]

    def oscillatory(self) -> np.ndarray:
        """Indices into ``lam`` of each block's half of largest imaginary part (a real pair: its larger one first), ``(n_speeds, n/2)``.

        One eigenvalue per mode: the four coupled modes (and the articulated
        rotor's collective lag), as ``eigen.oscillatory_modes`` picks them.
        """
        picked, start = [], 0
        for size in self.blocks:
            block = self.lam[:, start:start + size]
            picked.append(start + np.lexsort((-block.real, -np.round(block.imag, 12)), axis=-1)[:, :size // 2])
            start += size
        return np.concatenate(picked, axis=-1)


def eigenvalue_derivatives(M: np.ndarray, C: np.ndarray, K: np.ndarray, dM: np.ndarray, dC: np.ndarray,
                           dK: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues of ``A = [[0, I], [-M^-1 K, -M^-1 C]]`` and their derivatives by the eigenvector formula.

    ``d(M^-1 K) = M^-1 (dK - dM M^-1 K)`` (likewise ``C``) gives the bottom
    block rows of ``dA``, and ``d lambda_i = y_i^H dA x_i`` with the left
    eigenvectors ``y_i^H`` the rows of ``X^-1``.

    Parameters
    ----------
    M, C, K : numpy.ndarray
        ``(count, n, n)``.
    dM, dC, dK : numpy.ndarray
        Their derivatives with respect to ``k`` parameters, ``(count, k, n, n)``.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        ``lam`` ``(count, 2n)`` (NumPy's order) and ``dlam`` ``(count, 2n, k)``.
    """
    n = M.shape[-1]
    lam, X = np.linalg.eig(state_matrix(M, C, K))
    M_k = M[:, None]
    d_bottom = np.concatenate(
        [-np.linalg.solve(M_k, dK - dM @ np.linalg.solve(M, K)[:, None]),
         -np.linalg.solve(M_k, dC - dM @ np.linalg.solve(M, C)[:, None])],
        axis=-1,
    )  # (count, k, n, 2n): the bottom block rows of dA
    left = np.linalg.inv(X)[:, :, n:]  # y_i^H restricted to the rows where dA is not zero
    return lam, np.einsum("sir,skrc,sci->sik", left, d_bottom, X)


def check_parameters(model, names: Sequence[str], rpm: ArrayLike, ties: Sequence[Tie | str]) -> tuple:
    """``(names, ties, rpm)`` of a chain, checked: distinct fields of the model's configuration, consistent ties, speeds in range.

    Raises ``ValidationError`` naming ``names``, ``ties`` or ``rpm``.
    """
    names = tuple(names)
    for name in names:
        check_field_name(name, model=model)
    if len(set(names)) != len(names):
        raise ValidationError(f"parameters must be distinct, got {', '.join(names)}", "names")
    ties = tuple(Tie.parse(t) if isinstance(t, str) else t for t in ties)
    check_ties(ties, names, model)
    rpm = check_rpm(np.atleast_1d(rpm))
    if rpm.ndim != 1:
        raise ValidationError("rpm must be one-dimensional", "rpm")
    return names, ties, rpm


def eigenvalue_chain(model, names: Sequence[str], rpm: ArrayLike, ties: Sequence[Tie | str] = ()):
    """The chain of derivatives of ``model``'s configuration: ``EigenvalueChain`` or ``ArticulatedEigenvalueChain``.

    Parameters are those of ``EigenvalueChain``; ``ValidationError`` for a
    configuration without a chain (``require_differentiable``).
    """
    require_differentiable(model)
    chain = ArticulatedEigenvalueChain if model.rotor == "articulated" else EigenvalueChain
    return chain(model, names, rpm, ties)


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


class _Chain:
    """What every chain shares: its parameters, checked once, then ``_build``; ``evaluate``.

    A subclass sets ``blocks`` (the sizes of its state matrices), builds its
    CasADi functions in ``_build`` and computes ``EigenDerivatives`` at one
    point in ``_evaluate``.
    """

    #: Sizes of the state matrices whose eigenvalues ``evaluate`` gives (``EigenDerivatives.blocks``).
    blocks = (8,)
    #: ``K'(X L)`` (N/m) as a CasADi function of ``p`` where the elastomer's amplitude or coefficients vary, else ``None``.
    in_phase_stiffness = None

    def __init__(self, model, names: Sequence[str], rpm: ArrayLike, ties: Sequence[Tie | str] = ()):
        self.model = model
        self.names, self.ties, self.rpm = check_parameters(model, names, rpm, ties)
        self._build()

    def evaluate(self, p: ArrayLike) -> EigenDerivatives:
        """Eigenvalues and their derivatives at the parameter values ``p`` (in ``names`` order).

        Parameters
        ----------
        p : array_like
            One value per parameter (the fields' units).

        Returns
        -------
        EigenDerivatives
            ``lam`` of every state matrix of ``blocks`` in turn.
        """
        return self._evaluate(np.asarray(p, dtype=float).reshape(-1))


class EigenvalueChain(_Chain):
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
        generated.for_model(model).check_blades(model)
        super().__init__(model, names, rpm, ties)

    def _build(self):
        count, k, n = self.rpm.size, len(self.names), self.model.modes
        p = ca.MX.sym("p", k)
        point = ModelPoints(self.model, **with_ties({name: p[i] for i, name in enumerate(self.names)}, self.ties))
        Omega = rpm_to_rad_s(self.rpm)
        code = generated.for_model(self.model)
        describing = code.load(contract.describing_function(self.model.describing, self.model.extrapolation), "casadi")
        k_in, k_quad = describing(point.amplitude * point.length, point.elastomer_params, *law_inputs(point))
        #: ``K'(X L)`` (N/m) as a CasADi function of ``p``, for constraints (``None`` if it does not depend on ``p``).
        self.in_phase_stiffness = ca.Function("design_k_in", [p], [k_in]) if ca.depends_on(ca.MX(k_in), p) else None
        k_in = k_in * uniform_factor(point, "blade_stiffness_scale")
        k_quad = k_quad * uniform_factor(point, "blade_damping_scale")
        # Steps 1-2: the Ritz matrices and their derivatives.
        alpha = _per_speed(blade_alpha(point, Omega), count)
        khat = _per_speed(stiffness_ratio(point, k_in, Omega), count)
        xi1, xi2 = _per_speed(point.xi1, 1), _per_speed(point.xi2, 1)
        ritz = code.load(contract.BLADE_RITZ, "casadi")
        blocks = [ritz(alpha[j], khat[j], xi1, xi2) for j in range(count)]
        ritz_parts = [ca.vertcat(*[ca.vec(b[i][:n, :n] if i < 2 else b[i][:n]) for b in blocks]) for i in range(4)]
        self._blade = ca.Function(
            "design_blade", [p], [alpha, khat, xi1, xi2, *(ca.jacobian(part, p) for part in ritz_parts)]
        )
        # Step 3: M, C, K from the blade mode and their directional derivatives.
        omega1, Psi1, Phi1 = (ca.MX.sym(name, count) for name in ("omega1", "Psi1", "Phi1"))
        cstar = _per_speed(damping_ratio_of_viscous(point, k_quad / (omega1 * Omega), Omega), count)
        function, support, _ = support_inputs(point, Omega)  # the landing gear, or the translating hub
        support = [_per_speed(v, count) for v in support]
        linear = code.load(function, "casadi")
        outputs = []
        for j in range(count):
            M, C, K = linear(omega1[j], Psi1[j], Phi1[j], cstar[j], *(v[j] for v in support))
            outputs += [ca.vec(M), ca.vec(C), ca.vec(K)]
        out = ca.vertcat(*outputs)
        inputs = ca.vertcat(p, omega1, Psi1, Phi1)
        seeds = ca.MX.sym("seeds", inputs.shape[0], k)
        self._state = ca.Function("design_state", [p, omega1, Psi1, Phi1, seeds], [out, ca.jtimes(out, inputs, seeds)])

    def _evaluate(self, p):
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
        lam, dlam = eigenvalue_derivatives(M, C, K, dM, dC, dK)
        return EigenDerivatives(self.rpm, rpm_to_rad_s(self.rpm), lam, dlam, M, C, K)


class ArticulatedEigenvalueChain(_Chain):
    """The articulated rotor's eigenanalysis at fixed speeds as a function of its fields, with derivatives.

    At each speed the generated ``contract.articulated_linear(support)`` maps
    the fields (``articulated.linear_inputs``: SI, the lag spring and damper
    times the blades' uniform factors) to ``M, C, K`` of the coupled system
    and ``M0, C0, K0`` of the collective lag; CasADi differentiates that map
    (serialized functions applied to symbols), and ``eigenvalue_derivatives``
    gives both state matrices' eigenvalues and their derivatives.

    Parameters
    ----------
    model : ArticulatedModel
        Every field that is not a parameter.
    names : sequence of str
        The parameters ``p`` (``model_points.variable_fields(model)``), in order.
    rpm : array_like
        The rotor speeds (rpm), one-dimensional.
    ties : sequence of Tie or str
        Fields that follow a parameter, e.g. ``"hub_damping_y_n_s_per_m=0.5*hub_damping_x_n_s_per_m"``.
    """

    #: Sizes of the state matrices: the coupled system's (``lam[:, :8]``), the collective lag's (``lam[:, 8:]``).
    blocks = (8, 2)

    def _build(self):
        code = generated.for_model(self.model)
        code.check_blades(self.model)
        p = ca.MX.sym("p", len(self.names))
        point = ModelPoints(self.model, **with_ties({name: p[i] for i, name in enumerate(self.names)}, self.ties))
        linear = code.load(contract.articulated_linear(self.model.support), "casadi")
        values = articulated.linear_inputs(point)
        per_speed = [linear(Omega, *values) for Omega in rpm_to_rad_s(self.rpm)]
        # each output (M, C, K, M0, C0, K0) stacked over the speeds, column-major
        outputs = [ca.vertcat(*[ca.vec(matrices[i]) for matrices in per_speed]) for i in range(6)]
        self._matrices = ca.Function("design_articulated", [p], outputs + [ca.jacobian(out, p) for out in outputs])

    def _evaluate(self, p):
        count, k = self.rpm.size, len(self.names)
        results = [v.full() for v in self._matrices(p)]
        sizes = (4, 4, 4, 1, 1, 1)
        values = [_stacked(v, count, n, n, 0) for v, n in zip(results[:6], sizes)]
        derivatives = [_stacked(d, count, n, n, k) for d, n in zip(results[6:], sizes)]
        lam, dlam = eigenvalue_derivatives(*values[:3], *derivatives[:3])
        lam0, dlam0 = eigenvalue_derivatives(*values[3:], *derivatives[3:])
        return EigenDerivatives(self.rpm, rpm_to_rad_s(self.rpm), np.concatenate([lam, lam0], axis=-1),
                                np.concatenate([dlam, dlam0], axis=1), *values[:3], blocks=self.blocks)
