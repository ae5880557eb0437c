"""Rotating lag modes of the blade with the elastomer, by Rayleigh-Ritz.

For each operating point the generated ``blade_ritz`` gives, on the first
``n`` cantilever functions, ``M`` and ``K(alpha, khat, xi1, xi2)``; the modes
solve ``K a = omega^2 M a`` (``omega`` per rev, rotating frame, with the
rotational softening). The first mode is mass-normalised (``a^T M a = 1``)
with ``int phi_1 = Phi . a > 0``; its elastomer deformation is
``Psi_1 = Psi . a``.

Everything is vectorized over operating points: inputs broadcast to one shape
and the eigenproblems are solved as one stacked NumPy call.
"""

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from . import contract, generated
from .errors import ValidationError
from .evaluate import evaluate_mapped


@dataclass(frozen=True)
class RotatingModes:
    """Modes at a stack of operating points (leading axes = the points' shape).

    ``omega``: frequencies per rev, ``(..., n)`` ascending. ``vectors``: Ritz
    coefficients ``(..., n, n)``, column ``j`` is mode ``j``, mass-normalised
    and signed so that ``int phi_j > 0``. ``Psi``, ``Phi``: elastomer
    deformation and ``int phi_j`` of each mode, ``(..., n)``.
    """

    omega: np.ndarray
    vectors: np.ndarray
    Psi: np.ndarray
    Phi: np.ndarray


@lru_cache(maxsize=None)
def _ritz_on_first(n, code):
    """``blade_ritz`` of the generated set ``code`` restricted to the first ``n`` comparison functions (leading blocks)."""
    ritz = code.load(contract.BLADE_RITZ)
    args = [ca.MX.sym(name) for name in ritz.name_in()]
    M, K, Phi, Psi = ritz(*args)
    return ca.Function(f"blade_ritz_{n}", args, [M[:n, :n], K[:n, :n], Phi[:n], Psi[:n]], ritz.name_in(), ritz.name_out())


def _ritz_failure(alpha, khat, bad):
    """``ValidationError`` for the first point whose Ritz matrices are not usable."""
    a, k = (np.broadcast_to(v, bad.shape)[bad].ravel()[0] for v in (np.asarray(alpha, float), np.asarray(khat, float)))
    return ValidationError(
        f"the blade's Rayleigh-Ritz matrices are not finite (or have no eigenvalues) at alpha = {a:g}, khat = {k:g}: "
        "alpha = EI/(m Omega^2 L^4) comes from alpha_nominal and omega_nominal_rad_s, khat = K/(m Omega^2 L) from the "
        "elastomer's stiffness, mass_per_length and length; bring them into their ranges"
    )


def rotating_modes(alpha, khat, xi1, xi2, n: int, code=None) -> RotatingModes:
    """Rayleigh-Ritz modes at each point; see the module docstring.

    Parameters
    ----------
    alpha, khat : float or array_like
        ``alpha = EI/(m Omega^2 L^4)`` and the elastomer's stiffness
        ``khat = K/(m Omega^2 L)``, nondimensional.
    xi1, xi2 : float or array_like
        Elastomer station and torque-tube attachment over ``L``, ``xi1 < xi2``.
        All four broadcast to the points' shape ``P``.
    n : int
        Number of cantilever comparison functions, ``1 <= n <= n_max`` of
        the generated code.
    code : generated.GeneratedCode, optional
        The set of generated code (default: the shipped one).

    Returns
    -------
    RotatingModes
        Arrays of shape ``P + (n,)`` (``vectors``: ``P + (n, n)``).

    Raises
    ------
    ValidationError
        If ``n`` is out of range, or the Ritz matrices are not finite at some
        point (non-finite or overflowing ``alpha``, ``khat``).
    """
    code = code or generated.shipped()
    n_max = code.settings["n_max"]
    if not 1 <= n <= n_max:
        raise ValidationError(f"modes must satisfy 1 <= modes <= {n_max} (the functions in generated/), got {n}", "modes")
    M, K, Phi, Psi = evaluate_mapped(_ritz_on_first(int(n), code), alpha, khat, xi1, xi2)
    if n == 1:  # 1 x 1 outputs come back as vectors of one entry
        M, K = M[..., None], K[..., None]
    finite = np.isfinite(M).all(axis=(-2, -1)) & np.isfinite(K).all(axis=(-2, -1))
    if not finite.all():
        raise _ritz_failure(alpha, khat, ~finite)
    # K a = w^2 M a  ->  (L^-1 K L^-T) y = w^2 y with M = L L^T, a = L^-T y.
    try:
        chol = np.linalg.cholesky(M)
        left = np.linalg.solve(chol, K)
        reduced = np.linalg.solve(chol, np.swapaxes(left, -1, -2))
        reduced = (reduced + np.swapaxes(reduced, -1, -2)) / 2
        omega_sq, y = np.linalg.eigh(reduced)
    except np.linalg.LinAlgError as err:
        raise _ritz_failure(alpha, khat, np.ones(M.shape[:-2], bool)) from err
    vectors = np.linalg.solve(np.swapaxes(chol, -1, -2), y)
    sign = np.where(np.einsum("...j,...jk->...k", Phi, vectors) < 0, -1.0, 1.0)
    vectors = vectors * sign[..., None, :]
    with np.errstate(invalid="ignore"):
        omega = np.sqrt(omega_sq)
    return RotatingModes(
        omega=omega,
        vectors=vectors,
        Psi=np.einsum("...j,...jk->...k", Psi, vectors),
        Phi=np.einsum("...j,...jk->...k", Phi, vectors),
    )
