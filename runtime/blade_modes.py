"""Rotating lag modes of the blade with the elastomer, in one of two bases.

``basis = "cantilever"`` (the published method): Rayleigh-Ritz on the first
``n`` cantilever functions; the generated ``blade_ritz`` gives ``M`` and
``K(alpha, khat, xi1, xi2)`` on them. ``basis = "fe"``: ``n`` Hermite cubic
finite elements with nodes at ``xi1`` and ``xi2``, assembled and cantilevered
at the root by ``blade_fe.matrices``. Either way the modes solve
``K a = omega^2 M a`` (``omega`` per rev, rotating frame, with the
rotational softening); each is mass-normalised (``a^T M a = int phi^2 = 1``)
with ``int phi = Phi . a > 0``; its elastomer deformation is ``Psi . a``.

Everything is vectorized over operating points: inputs broadcast to one shape
and the eigenproblems are solved as stacked NumPy calls (the finite-element
ones in chunks of at most ``FE_CHUNK_ENTRIES`` matrix entries, keeping the
lowest ``FE_MODES_KEPT`` modes).
"""

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from . import blade_fe, contract, generated
from .errors import ValidationError
from .evaluate import evaluate_mapped

#: Modes the finite-element basis keeps (the lowest): as many as the isolated
#: lag's modal equations take.
FE_MODES_KEPT = contract.ISOLATED_LAG_MODES_MAX

#: Most entries of the stacked finite-element matrices solved at once (points
#: x (2E)^2): bounds the working memory at about 8 MB per matrix.
FE_CHUNK_ENTRIES = 1 << 20

@dataclass(frozen=True)
class RotatingModes:
    """Modes at a stack of operating points (leading axes = the points' shape ``P``).

    Attributes
    ----------
    omega : numpy.ndarray
        Frequencies per rev, ``P + (m,)`` ascending.
    vectors : numpy.ndarray
        Column ``j`` is mode ``j``, mass-normalised and signed so that
        ``int phi_j > 0``: cantilever basis, its Ritz coefficients on the
        functions, ``P + (n, n)``; finite elements, its nodal unknowns
        ``(v_0, v'_0, v_1, v'_1, ...)`` on ``nodes``, the root's zeros
        included, ``P + (2(E + 1), m)``.
    Psi, Phi : numpy.ndarray
        Elastomer deformation ``Delta`` and ``int phi_j`` of each mode, ``P + (m,)``.
    basis : str
        ``"cantilever"`` or ``"fe"`` (``contract.BLADE_BASES``).
    nodes : numpy.ndarray or None
        Finite elements: the mesh, ``P + (E + 1,)`` positions over ``L``.
    """

    omega: np.ndarray
    vectors: np.ndarray
    Psi: np.ndarray
    Phi: np.ndarray
    basis: str = "cantilever"
    nodes: np.ndarray | None = None

    def values(self, xi, code=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``phi_j``, ``phi_j'``, ``phi_j''`` of every mode at the points ``xi``, at one operating point.

        Parameters
        ----------
        xi : float or array_like
            Points over ``L``, ``0 <= xi <= 1``, shape ``X``.
        code : generated.GeneratedCode, optional
            The set of generated code (default: the shipped one).

        Returns
        -------
        (numpy.ndarray, numpy.ndarray, numpy.ndarray)
            Each ``X + (m,)``. ``phi_j(1)`` is the tip deflection of mode ``j``.
        """
        if self.vectors.ndim != 2:
            raise ValueError(f"values are given at one operating point; these modes have points of shape {self.vectors.shape[:-2]}")
        if self.basis == "fe":
            return blade_fe.mode_values(self.nodes, self.vectors, xi, code)
        code = code or generated.shipped()
        n = self.vectors.shape[0]
        return tuple(d[..., :n] @ self.vectors for d in evaluate_mapped(code.load(contract.CANTILEVER_BASIS), xi))


@lru_cache(maxsize=None)
def _ritz_on_first(n, code):
    """``blade_ritz`` of the generated set ``code`` restricted to the first ``n`` comparison functions (leading blocks)."""
    ritz = code.load(contract.BLADE_RITZ)
    args = [ca.MX.sym(name) for name in ritz.name_in()]
    M, K, Phi, Psi = ritz(*args)
    return ca.Function(f"blade_ritz_{n}", args, [M[:n, :n], K[:n, :n], Phi[:n], Psi[:n]], ritz.name_in(), ritz.name_out())


def _matrices_failure(what, alpha, khat, bad):
    """``ValidationError`` for the first point whose mass and stiffness matrices are not usable."""
    a, k = (np.broadcast_to(v, bad.shape)[bad].ravel()[0] for v in (np.asarray(alpha, float), np.asarray(khat, float)))
    return ValidationError(
        f"the blade's {what} are not finite (or have no eigenvalues) at alpha = {a:g}, khat = {k:g}: "
        "alpha = EI/(m Omega^2 L^4) comes from alpha_nominal and omega_nominal_rad_s, khat = K/(m Omega^2 L) from the "
        "elastomer's stiffness, mass_per_length and length; bring them into their ranges"
    )


def _lowest_modes(M, K, Phi, Psi, keep, failure, inverse=False):
    """The ``keep`` lowest modes of ``K a = w^2 M a`` at each point: ``(omega, vectors, Psi . a, Phi . a)``.

    With ``M = L L^T`` the problem is the symmetric ``(L^-1 K L^-T) y = w^2 y``,
    ``a = L^-T y``, so that ``a^T M a = 1``. With ``inverse`` it is solved as
    ``(R^-1 M R^-T) y = mu y``, ``K = R R^T``, ``mu = 1/w^2``, the largest
    ``mu`` first, ``a = R^-T y / sqrt(mu)``: the roundoff of a symmetric
    eigensolver is relative to the largest eigenvalue, which is then
    ``1/w_1^2`` rather than the highest frequency of the discretisation (it
    grows like ``E^4`` on ``E`` elements); ``K`` must be positive definite.
    Each ``a`` is signed so that ``Phi . a > 0``. ``failure(bad)`` makes the
    error for the points ``bad`` where the matrices are not usable.
    """
    finite = np.isfinite(M).all(axis=(-2, -1)) & np.isfinite(K).all(axis=(-2, -1))
    if not finite.all():
        raise failure(~finite)
    first, second = (K, M) if inverse else (M, K)
    try:
        chol = np.linalg.cholesky(first)
        left = np.linalg.solve(chol, second)
        reduced = np.linalg.solve(chol, np.swapaxes(left, -1, -2))
        reduced = (reduced + np.swapaxes(reduced, -1, -2)) / 2
        eigenvalues, y = np.linalg.eigh(reduced)
    except np.linalg.LinAlgError as err:
        raise failure(np.ones(M.shape[:-2], bool)) from err
    if inverse:
        mu, y = eigenvalues[..., ::-1][..., :keep], y[..., ::-1][..., :keep]
        omega_sq, y = 1 / mu, y / np.sqrt(mu)[..., None, :]
    else:
        omega_sq, y = eigenvalues[..., :keep], y[..., :keep]
    vectors = np.linalg.solve(np.swapaxes(chol, -1, -2), y)
    sign = np.where(np.einsum("...j,...jk->...k", Phi, vectors) < 0, -1.0, 1.0)
    vectors = vectors * sign[..., None, :]
    with np.errstate(invalid="ignore"):
        omega = np.sqrt(omega_sq)
    return omega, vectors, np.einsum("...j,...jk->...k", Psi, vectors), np.einsum("...j,...jk->...k", Phi, vectors)


def _cantilever_modes(alpha, khat, xi1, xi2, n, code):
    n_max = code.settings["n_max"]
    if not 1 <= n <= n_max:
        raise ValidationError(f"modes must satisfy 1 <= modes <= {n_max} (the functions in generated/), got {n}", "modes")
    M, K, Phi, Psi = evaluate_mapped(_ritz_on_first(int(n), code), alpha, khat, xi1, xi2)
    if n == 1:  # 1 x 1 outputs come back as vectors of one entry
        M, K = M[..., None], K[..., None]
    failure = lambda bad: _matrices_failure("Rayleigh-Ritz matrices", alpha, khat, bad)  # noqa: E731
    omega, vectors, Psi_modes, Phi_modes = _lowest_modes(M, K, Phi, Psi, n, failure)
    return RotatingModes(omega=omega, vectors=vectors, Psi=Psi_modes, Phi=Phi_modes)


def _fe_modes(alpha, khat, xi1, xi2, elements, code):
    low, high = contract.FE_ELEMENTS_RANGE
    if isinstance(elements, bool) or not isinstance(elements, (int, np.integer)) or not low <= elements <= high:
        raise ValidationError(f"elements must be an integer with {low} <= elements <= {high}, got {elements!r}", "elements")
    elements = int(elements)
    inputs = np.broadcast_arrays(*(np.asarray(a, float) for a in (alpha, khat, xi1, xi2)))
    shape, flat = inputs[0].shape, [a.ravel() for a in inputs]
    count, size, keep = flat[0].size, 2 * elements, min(2 * elements, FE_MODES_KEPT)
    omega, Psi, Phi = (np.empty((count, keep)) for _ in range(3))
    vectors, nodes = np.empty((count, size + blade_fe.ROOT_DOFS, keep)), np.empty((count, elements + 1))
    step = max(1, FE_CHUNK_ENTRIES // size**2)
    for start in range(0, count, step):
        chunk = slice(start, start + step)
        part = [a[chunk] for a in flat]
        fem = blade_fe.matrices(*part, elements, code)
        failure = lambda bad: _matrices_failure("finite-element matrices", part[0], part[1], bad)  # noqa: E731
        omega[chunk], free, Psi[chunk], Phi[chunk] = _lowest_modes(fem.M, fem.K, fem.Phi, fem.Psi, keep, failure, inverse=True)
        vectors[chunk], nodes[chunk] = blade_fe.with_root(free), fem.mesh.nodes
    return RotatingModes(omega=omega.reshape(shape + (keep,)), vectors=vectors.reshape(shape + vectors.shape[1:]),
                         Psi=Psi.reshape(shape + (keep,)), Phi=Phi.reshape(shape + (keep,)), basis="fe",
                         nodes=nodes.reshape(shape + (elements + 1,)))


def rotating_modes(alpha, khat, xi1, xi2, n: int, code=None, basis: str = "cantilever") -> RotatingModes:
    """The blade's rotating lag modes at each point; see the module docstring.

    Parameters
    ----------
    alpha, khat : float or array_like
        ``alpha = EI/(m Omega^2 L^4)`` and the elastomer's stiffness
        ``khat = K/(m Omega^2 L)``, nondimensional.
    xi1, xi2 : float or array_like
        Elastomer station and torque-tube attachment over ``L``, ``xi1 < xi2``.
        All four broadcast to the points' shape ``P``.
    n : int
        Cantilever basis: the number of comparison functions,
        ``1 <= n <= n_max`` of the generated code (``Model.modes``). Finite
        elements: the number of elements, within ``contract.FE_ELEMENTS_RANGE``
        (``Model.elements``).
    code : generated.GeneratedCode, optional
        The set of generated code (default: the shipped one).
    basis : {"cantilever", "fe"}, optional
        ``contract.BLADE_BASES`` (``Model.blade_basis``).

    Returns
    -------
    RotatingModes
        Cantilever basis: all ``n`` modes, arrays of shape ``P + (n,)``
        (``vectors``: ``P + (n, n)``). Finite elements: the lowest
        ``min(2n, FE_MODES_KEPT)`` modes, with the mesh.

    Raises
    ------
    ValidationError
        If ``basis`` or ``n`` is out of range, or the matrices are not finite
        at some point (non-finite or overflowing ``alpha``, ``khat``).
    """
    code = code or generated.shipped()
    if basis not in contract.BLADE_BASES:
        raise ValidationError(f"blade_basis must be one of {', '.join(contract.BLADE_BASES)}, got {basis!r}", "blade_basis")
    if basis == "fe":
        return _fe_modes(alpha, khat, xi1, xi2, n, code)
    return _cantilever_modes(alpha, khat, xi1, xi2, n, code)


def basis_size(model) -> int:
    """The size of ``model``'s blade basis: ``elements`` for ``blade_basis = "fe"``, else ``modes``."""
    return model.elements if model.blade_basis == "fe" else model.modes


def describe_basis(model) -> str:
    """``model``'s blade basis in words, e.g. ``8 cantilever functions`` or ``20 finite elements``."""
    return f"{model.elements} finite elements" if model.blade_basis == "fe" else f"{model.modes} cantilever functions"


def model_modes(model, alpha, khat, xi1=None, xi2=None, code=None) -> RotatingModes:
    """:func:`rotating_modes` in the basis of ``model``: ``blade_basis`` with ``modes`` or ``elements``.

    Parameters
    ----------
    model : Model or model_points.ModelPoints
        For ``blade_basis``, ``modes``, ``elements`` (and ``xi1``, ``xi2``
        unless given).
    alpha, khat : float or array_like
        As for :func:`rotating_modes`.
    xi1, xi2 : float or array_like, optional
        The stations, default the model's.
    code : generated.GeneratedCode, optional

    Returns
    -------
    RotatingModes
    """
    xi1 = model.xi1 if xi1 is None else xi1
    xi2 = model.xi2 if xi2 is None else xi2
    return rotating_modes(alpha, khat, xi1, xi2, basis_size(model), code, model.blade_basis)
