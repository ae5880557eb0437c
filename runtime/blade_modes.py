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

import os
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from . import contract, generated
from .errors import ValidationError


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


#: Most points per call of a mapped function. Building a map costs time in
#: proportion to its size, so maps are built once per function and size (the
#: power of two that fits the points, at most this) and reused for every chunk.
CHUNK = 2048

_MAPS = {}


def _chunk_map(f, size):
    """``f`` mapped over ``size`` points on all cores, built once per function name and size."""
    key = (f.name(), size)
    if key not in _MAPS:
        _MAPS[key] = f.map(size, "thread", os.cpu_count() or 1)
    return _MAPS[key]


def evaluate_mapped(f, *inputs):
    """Evaluate a generated function (or its name) at many points at once.

    An input of ``r > 1`` entries is an array of shape ``P_i + (r,)``, a
    scalar input of shape ``P_i``; the ``P_i`` broadcast to a common ``P``.
    Each output comes back with shape ``P + (rows,)`` or ``P + (rows, cols)``.
    The points go through maps of ``f`` of at most ``CHUNK`` points whose
    inputs and outputs are NumPy buffers (no copies through ``casadi.DM``).
    """
    f = generated.load(f) if isinstance(f, str) else f
    arrays = [np.asarray(x, dtype=float) for x in inputs]
    sizes = [f.size1_in(i) for i in range(f.n_in())]
    leads = [a.shape[:-1] if r > 1 else a.shape for a, r in zip(arrays, sizes)]
    shape = np.broadcast_shapes(*leads)
    count = int(np.prod(shape))
    chunk = min(CHUNK, 1 << (count - 1).bit_length())
    padded = -(-count // chunk) * chunk
    columns = []
    for a, r in zip(arrays, sizes):
        flat = np.broadcast_to(a, shape + ((r,) if r > 1 else ())).reshape(count, r)
        columns.append(np.ascontiguousarray(np.concatenate([flat, np.repeat(flat[-1:], padded - count, axis=0)])))
    results = [np.empty((padded, f.size2_out(i), f.size1_out(i))) for i in range(f.n_out())]
    buffer, evaluate = _chunk_map(f, chunk).buffer()
    for start in range(0, padded, chunk):
        for i, column in enumerate(columns):
            buffer.set_arg(i, memoryview(column[start : start + chunk]))
        for i, result in enumerate(results):
            buffer.set_res(i, memoryview(result[start : start + chunk]))
        evaluate()
    out = []
    for i, result in enumerate(results):
        rows, cols = f.size_out(i)
        block = np.swapaxes(result[:count], -1, -2)  # column-major (cols, rows) -> (rows, cols)
        out.append(block.reshape(shape + ((rows, cols) if cols > 1 else (rows,))))
    return out


@lru_cache(maxsize=None)
def _ritz_on_first(n):
    """``blade_ritz`` restricted to the first ``n`` comparison functions (leading blocks)."""
    ritz = generated.load(contract.BLADE_RITZ)
    args = [ca.MX.sym(name) for name in ritz.name_in()]
    M, K, Phi, Psi = ritz(*args)
    return ca.Function(f"blade_ritz_{n}", args, [M[:n, :n], K[:n, :n], Phi[:n], Psi[:n]], ritz.name_in(), ritz.name_out())


def rotating_modes(alpha, khat, xi1, xi2, n):
    """Rayleigh-Ritz modes at each point; see the module docstring.

    ``alpha = EI/(m Omega^2 L^4)``, ``khat = K/(m Omega^2 L)`` (arrays that
    broadcast), ``xi1 < xi2`` stations, ``n`` comparison functions.
    """
    n_max = generated.settings()["n_max"]
    if not 1 <= n <= n_max:
        raise ValidationError(f"modes must satisfy 1 <= modes <= {n_max} (the functions in generated/), got {n}")
    M, K, Phi, Psi = evaluate_mapped(_ritz_on_first(n), alpha, khat, xi1, xi2)
    if n == 1:  # 1 x 1 outputs come back as vectors of one entry
        M, K = M[..., None], K[..., None]
    # K a = w^2 M a  ->  (L^-1 K L^-T) y = w^2 y with M = L L^T, a = L^-T y.
    chol = np.linalg.cholesky(M)
    left = np.linalg.solve(chol, K)
    reduced = np.linalg.solve(chol, np.swapaxes(left, -1, -2))
    reduced = (reduced + np.swapaxes(reduced, -1, -2)) / 2
    omega_sq, y = np.linalg.eigh(reduced)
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
