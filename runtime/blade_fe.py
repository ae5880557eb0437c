"""The finite-element blade: mesh, assembly, boundary conditions, and the shape of a mode.

Nondimensional (spec section 2): ``xi = x/L``, ``v = vbar/L``, frequencies
per rev, energies over ``m Omega^2 L^3``.

**Mesh** (:func:`mesh`). ``E`` Hermite cubic elements on ``0 <= xi <= 1`` with
nodes at the elastomer station ``xi1`` and the torque-tube attachment ``xi2``:
the three segments ``[0, xi1]``, ``[xi1, xi2]``, ``[xi2, 1]`` get elements in
proportion to their lengths (at least one each, largest remainders for the
rest; :func:`element_counts`), uniform within a segment. The elastomer's point
loads then sit on nodes, where the Hermite cubics carry the jumps of the
shear force and the bending moment they cause: the elastomer deformation is
represented exactly and converges like the element's own error, ``h^4``.

**Assembly** (:func:`matrices`). Node ``k`` carries ``(v_k, v'_k)``
(``contract.BLADE_FE_NODE_DOFS``); element ``e`` joins nodes ``e`` and
``e + 1``, and its generated matrices (``blade_fe_element``:
``M_e``, ``Kb_e``, ``Kc_e``, ``Ks_e``, ``Phi_e``, see ``derive/blade_fe.py``)
add into the rows and columns ``2e .. 2e + 3``::

    M = sum_e M_e,    K = sum_e (alpha Kb_e + Kc_e + Ks_e) + T^T K_el T,    Phi = sum_e Phi_e,

with ``K_el = khat Psi_el Psi_el^T`` the elastomer's stiffness on
``(v(xi1), v(xi2), v'(xi2))`` (``blade_fe_elastomer``) and ``T`` the 0/1
matrix that picks those three unknowns. **Boundary conditions**: the blade is
cantilevered at ``xi = 0`` (``v(0) = v'(0) = 0``, essential: the two root
unknowns are removed); the tip is free (natural: nothing to impose). The
``2E`` unknowns left are the *free* ones; a mode's vector is written on all
``2(E + 1)`` nodal unknowns, the root's two zeros included
(:func:`with_root`).

**A mode's shape** (:func:`mode_values`, :func:`foreshortening`,
:func:`span_quadrature`): ``phi``, ``phi'``, ``phi''`` at any ``xi`` from the
Hermite cubics of the element that holds it (``blade_fe_shape``), the
foreshortening integral ``S(xi) = int_0^xi phi'^2`` exactly (a polynomial of
degree 5 per element), and a Gauss-Legendre rule per element, exact for
polynomials of degree ``2 QUADRATURE_POINTS_PER_ELEMENT - 1`` on each: the
span integrals of a mode are piecewise polynomials, smooth only within an
element (``phi''`` jumps at ``xi1`` and ``xi2``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from . import contract, generated
from .evaluate import evaluate_mapped

#: Fewest elements: one in each of ``[0, xi1]``, ``[xi1, xi2]``, ``[xi2, 1]``.
MIN_ELEMENTS = contract.FE_ELEMENTS_RANGE[0]

#: Gauss-Legendre points per element of :func:`span_quadrature`: exact for a
#: polynomial of degree 11 on each element, which holds every modal integrand
#: of the time-domain equations (``S^2`` has degree 10).
QUADRATURE_POINTS_PER_ELEMENT = 6

#: Nodal unknowns removed by the cantilever's boundary conditions at ``xi = 0``.
ROOT_DOFS = len(contract.BLADE_FE_NODE_DOFS)


@dataclass(frozen=True)
class Mesh:
    """Nodes of a mesh with nodes at ``xi1`` and ``xi2``, at a stack of points (shape ``Q``).

    ``nodes``: positions over ``L``, ``Q + (E + 1,)``, increasing from 0 to 1.
    ``elastomer_node``, ``attachment_node``: indices of the nodes at ``xi1``
    and ``xi2``, ``Q`` (integers).
    """

    nodes: np.ndarray
    elastomer_node: np.ndarray
    attachment_node: np.ndarray

    @property
    def elements(self) -> int:
        """Number of elements ``E``."""
        return self.nodes.shape[-1] - 1


def element_counts(xi1: ArrayLike, xi2: ArrayLike, elements: int) -> np.ndarray:
    """Elements of the segments ``[0, xi1]``, ``[xi1, xi2]``, ``[xi2, 1]`` of a mesh of ``elements``.

    In proportion to the segments' lengths ``l_k``: ``floor(E l_k)``, at
    least 1, then one more for the largest remainders ``E l_k - n_k`` while
    some are missing, or one less from the segments with the most elements
    beyond their share while there are too many.

    Parameters
    ----------
    xi1, xi2 : float or array_like
        ``0 < xi1 < xi2 < 1``, broadcast to ``Q``.
    elements : int
        ``E >= MIN_ELEMENTS``.

    Returns
    -------
    numpy.ndarray
        ``Q + (3,)`` integers summing to ``E``.
    """
    xi1, xi2 = np.broadcast_arrays(np.asarray(xi1, float), np.asarray(xi2, float))
    share = elements * np.stack([xi1, xi2 - xi1, 1 - xi2], axis=-1)
    counts = np.maximum(np.floor(share), 1).astype(int)
    for _ in range(3):
        missing = elements - counts.sum(axis=-1)
        more = np.argmax(share - counts, axis=-1)
        fewer = np.argmax(np.where(counts > 1, counts - share, -np.inf), axis=-1)
        segment = np.where(missing > 0, more, fewer)
        np.add.at(counts.reshape(-1, 3), (np.arange(counts.size // 3), segment.ravel()), np.sign(missing).ravel())
    return counts


def mesh(xi1: ArrayLike, xi2: ArrayLike, elements: int) -> Mesh:
    """The mesh of ``elements`` elements with nodes at ``xi1`` and ``xi2`` (module docstring).

    Parameters
    ----------
    xi1, xi2 : float or array_like
        Elastomer station and torque-tube attachment over ``L``,
        ``0 < xi1 < xi2 < 1``, broadcast to ``Q``.
    elements : int
        ``E >= MIN_ELEMENTS``.

    Returns
    -------
    Mesh
        The nodes at ``xi1`` and ``xi2`` are those numbers exactly.
    """
    xi1, xi2 = (a[..., None] for a in np.broadcast_arrays(np.asarray(xi1, float), np.asarray(xi2, float)))
    counts = element_counts(xi1[..., 0], xi2[..., 0], elements)
    first, second = counts[..., :1], counts[..., :1] + counts[..., 1:2]
    k = np.arange(elements + 1)
    t0, t1, t2 = k / counts[..., :1], (k - first) / counts[..., 1:2], (k - second) / counts[..., 2:]
    nodes = np.where(k <= first, xi1 * t0, np.where(k <= second, (1 - t1) * xi1 + t1 * xi2, (1 - t2) * xi2 + t2))
    return Mesh(nodes, first[..., 0], second[..., 0])


def _assemble(element: np.ndarray, square: bool) -> np.ndarray:
    """Element arrays summed into the ``2(E + 1)`` nodal unknowns, the root's two left out.

    ``element``: ``Q + (E, 4, 4)`` (``square``) or ``Q + (E, 4)``; element
    ``e`` adds into the unknowns ``2e .. 2e + 3``. Returns ``Q + (2E, 2E)``
    (or ``Q + (2E,)``).
    """
    E = element.shape[-3 if square else -2]
    size = 2 * (E + 1)
    lead = element.shape[: -3 if square else -2]
    out = np.zeros(lead + ((size, size) if square else (size,)))
    for e in range(E):
        block = slice(2 * e, 2 * e + 4)
        if square:
            out[..., block, block] += element[..., e, :, :]
        else:
            out[..., block] += element[..., e, :]
    return out[..., ROOT_DOFS:, ROOT_DOFS:] if square else out[..., ROOT_DOFS:]


@dataclass(frozen=True)
class FEMatrices:
    """The assembled blade on its free unknowns at a stack of points ``P`` (``D = 2E``).

    ``M``, ``K``: mass and stiffness ``P + (D, D)`` (``K`` with the
    elastomer); ``Phi``: ``int N_i``, ``P + (D,)``; ``Psi``: the elastomer
    deformation row, ``Delta = Psi . q``, ``P + (D,)``; ``mesh`` its nodes.
    """

    M: np.ndarray
    K: np.ndarray
    Phi: np.ndarray
    Psi: np.ndarray
    mesh: Mesh


def matrices(alpha: ArrayLike, khat: ArrayLike, xi1: ArrayLike, xi2: ArrayLike, elements: int,
             code: generated.GeneratedCode | None = None) -> FEMatrices:
    """Mass and stiffness of the cantilevered blade with the elastomer on ``elements`` elements.

    Parameters
    ----------
    alpha, khat : float or array_like
        ``alpha = EI/(m Omega^2 L^4)``, ``khat = K/(m Omega^2 L)``.
    xi1, xi2 : float or array_like
        Stations over ``L``, ``0 < xi1 < xi2 < 1``. All four broadcast to ``P``.
    elements : int
        ``E >= MIN_ELEMENTS`` (checked by the caller).
    code : generated.GeneratedCode, optional
        The set of generated code (default: the shipped one).

    Returns
    -------
    FEMatrices
        On the ``2E`` free unknowns (the root's two removed).
    """
    code = code or generated.shipped()
    alpha, khat, xi1, xi2 = np.broadcast_arrays(*(np.asarray(a, float) for a in (alpha, khat, xi1, xi2)))
    grid = mesh(xi1, xi2, elements)
    parts = evaluate_mapped(code.load(contract.BLADE_FE_ELEMENT), grid.nodes[..., :-1], grid.nodes[..., 1:])
    M, K_bending, K_centrifugal, K_softening = (_assemble(p, square=True) for p in parts[:4])
    Phi = _assemble(parts[4], square=False)
    Psi_el, K_el = evaluate_mapped(code.load(contract.BLADE_FE_ELASTOMER), khat, xi1, xi2)
    at = np.stack([2 * grid.elastomer_node, 2 * grid.attachment_node, 2 * grid.attachment_node + 1], axis=-1) - ROOT_DOFS
    pick = (np.arange(2 * elements) == at[..., None]).astype(float)  # T, P + (3, D)
    with np.errstate(invalid="ignore", over="ignore"):  # what is not finite the caller reports by name
        K = (alpha[..., None, None] * K_bending + K_centrifugal + K_softening
             + np.einsum("...ai,...ab,...bj->...ij", pick, K_el, pick))
    return FEMatrices(M, K, Phi, np.einsum("...a,...ai->...i", Psi_el, pick), grid)


def with_root(vectors: np.ndarray) -> np.ndarray:
    """Vectors on the free unknowns, ``(..., 2E, m)``, with the root's two zeros put back: ``(..., 2(E + 1), m)``."""
    pad = [(0, 0)] * vectors.ndim
    pad[-2] = (ROOT_DOFS, 0)
    return np.pad(vectors, pad)


def _check_mesh(nodes, dofs):
    nodes, dofs = np.asarray(nodes, float), np.asarray(dofs, float)
    if nodes.ndim != 1 or dofs.shape[0] != 2 * nodes.size:
        raise ValueError(f"one mesh (nodes of shape (E + 1,)) and its 2 (E + 1) nodal unknowns, got shapes {nodes.shape}, {dofs.shape}")
    return nodes, dofs


def _element_of(nodes, xi):
    """Index of the element that holds each ``xi`` (the inboard one at a node)."""
    return np.clip(np.searchsorted(nodes, xi, side="left") - 1, 0, nodes.size - 2)


def _element_dofs(dofs, e):
    """The four nodal unknowns of elements ``e``: ``e.shape + (4,) + dofs.shape[1:]``."""
    return dofs[2 * np.asarray(e)[..., None] + np.arange(4)]


def mode_values(nodes: ArrayLike, dofs: ArrayLike, xi: ArrayLike, code: generated.GeneratedCode | None = None):
    """``phi``, ``phi'``, ``phi''`` of finite-element modes at the points ``xi``.

    ``phi(xi) = sum_i q_i N_i(xi)`` on the element that holds ``xi``
    (``blade_fe_shape``); at a node, the inboard element's value (``phi''``
    jumps at ``xi1`` and ``xi2``).

    Parameters
    ----------
    nodes : array_like, shape (E + 1,)
        The mesh (``RotatingModes.nodes`` at one operating point).
    dofs : array_like, shape (2 (E + 1),) or (2 (E + 1), m)
        Nodal unknowns of one mode, or of ``m`` modes (``RotatingModes.vectors``).
    xi : float or array_like
        Points over ``L``, ``0 <= xi <= 1``, any shape ``X``.
    code : generated.GeneratedCode, optional

    Returns
    -------
    (numpy.ndarray, numpy.ndarray, numpy.ndarray)
        ``phi``, ``phi'``, ``phi''`` of shape ``X`` (or ``X + (m,)``).
    """
    code = code or generated.shipped()
    nodes, dofs = _check_mesh(nodes, dofs)
    xi = np.asarray(xi, float)
    e = _element_of(nodes, xi)
    N, dN, ddN, _ = evaluate_mapped(code.load(contract.BLADE_FE_SHAPE), nodes[e], nodes[e + 1], xi)
    q = _element_dofs(dofs.reshape(dofs.shape[0], -1), e)  # X + (4, m)
    return tuple(np.einsum("...i,...ij->...j", values, q).reshape(xi.shape + dofs.shape[1:]) for values in (N, dN, ddN))


def foreshortening(nodes: ArrayLike, dofs: ArrayLike, xi: ArrayLike, code: generated.GeneratedCode | None = None) -> np.ndarray:
    """``S(xi) = int_0^xi phi'^2`` of a finite-element mode, exactly.

    The elements wholly inboard of ``xi`` contribute ``q_e^T G_e(xi_b) q_e``,
    the element that holds ``xi`` ``q_e^T G_e(xi) q_e``, with
    ``G_ij(xi) = int_{xi_a}^{xi} N_i' N_j'`` (``blade_fe_shape``). The
    foreshortening of the mode's element at ``xi`` is ``u = -1/2 S(xi) z^2``
    (``derive/modal.py``).

    Parameters
    ----------
    nodes : array_like, shape (E + 1,)
    dofs : array_like, shape (2 (E + 1),)
        One mode's nodal unknowns.
    xi : float or array_like
        Points, ``0 <= xi <= 1``, shape ``X``.
    code : generated.GeneratedCode, optional

    Returns
    -------
    numpy.ndarray
        ``S``, shape ``X``.
    """
    code = code or generated.shipped()
    nodes, dofs = _check_mesh(nodes, dofs)
    if dofs.ndim != 1:
        raise ValueError(f"one mode's nodal unknowns, shape (2 (E + 1),), got {dofs.shape}")
    xi = np.asarray(xi, float)
    shape = code.load(contract.BLADE_FE_SHAPE)
    elements = np.arange(nodes.size - 1)
    q_all = _element_dofs(dofs, elements)
    whole = np.einsum("ei,eij,ej->e", q_all, evaluate_mapped(shape, nodes[:-1], nodes[1:], nodes[1:])[3], q_all)
    inboard = np.concatenate([[0.0], np.cumsum(whole)])
    e = _element_of(nodes, xi)
    q = _element_dofs(dofs, e)
    partial = np.einsum("...i,...ij,...j->...", q, evaluate_mapped(shape, nodes[e], nodes[e + 1], xi)[3], q)
    return inboard[e] + partial


def span_quadrature(nodes: ArrayLike, points: int = QUADRATURE_POINTS_PER_ELEMENT) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights over ``0 <= xi <= 1``, ``points`` in each element.

    ``int_0^1 f dxi = sum_k w_k f(x_k)``, exact when ``f`` is a polynomial of
    degree ``<= 2 points - 1`` on each element.

    Parameters
    ----------
    nodes : array_like, shape (E + 1,)
    points : int, optional

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        ``x`` and ``w``, shape ``(E points,)``, ``x`` increasing.
    """
    nodes = np.asarray(nodes, float)
    g, wg = np.polynomial.legendre.leggauss(points)
    h = np.diff(nodes)[:, None]
    x = nodes[:-1, None] + h * (g + 1) / 2
    return x.ravel(), (h * wg / 2).ravel()


def span_samples(nodes: ArrayLike, dofs: ArrayLike, code: generated.GeneratedCode | None = None):
    """One mode at the points of :func:`span_quadrature`: what the modal integrands take.

    ``int_0^1 f(xi, phi, phi', phi'', S) dxi = w @ f(x, phi, phi', phi'', S)``
    for the time domain's modal integrals (generated ``modal_integrands``),
    exact for their polynomial integrands.

    Parameters
    ----------
    nodes : array_like, shape (E + 1,)
    dofs : array_like, shape (2 (E + 1),)
        One mode's nodal unknowns (a column of ``RotatingModes.vectors``).
    code : generated.GeneratedCode, optional

    Returns
    -------
    tuple of numpy.ndarray
        ``x, w, phi, phi', phi'', S``, each of shape ``(E QUADRATURE_POINTS_PER_ELEMENT,)``.
    """
    x, w = span_quadrature(nodes)
    phi, dphi, ddphi = mode_values(nodes, dofs, x, code)
    return x, w, phi, dphi, ddphi, foreshortening(nodes, dofs, x, code)
