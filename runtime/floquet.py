"""Floquet stability of a rotor with dissimilar blades (one damper inoperative, mistuned blades).

Every configuration (``LAYOUTS``), one code path: the seed's bearingless
rotor on the pitching and rolling fuselage (``Model``: support coordinates
``theta_y, theta_x``) or on the translating hub (``BearinglessHubModel``:
``x/L, y/L``), and the articulated rotor on the translating hub
(``ArticulatedModel``: ``x, y``) or on the pitch/roll support (``theta_y,
theta_x``); the articulated rotor's per-blade factors scale each blade's
``c_lag``, ``k_lag``. What differs between them is a
:class:`Layout` (:func:`layout`): the support's coordinates, the labels of
the four coupled modes, the support's fraction columns and the
kinetic-energy weights (:func:`fixed_frame_weights`).

With dissimilar blades (``Model.blade_damping_scale``, ``blade_stiffness_scale``,
spec section 5) no multiblade transformation makes the linear equations
constant: :mod:`.periodic` gives them in the rotating frame as
``x' = A(tau) x``, ``A`` of period ``2 pi`` in ``tau = Omega t`` (one
revolution, ``T = 2 pi/Omega`` s). Floquet theory:

1. the transition matrix ``Phi(tau)``, ``Phi' = A Phi``, ``Phi(0) = I``, by a
   CasADi CVODES integrator on the ``2n x 2n`` matrix ODE (``n = N + 2``;
   Adams' method with functional iteration: the system is not stiff, and no
   Jacobian of the ``4 n^2`` states is formed), mapped over the rotor speeds
   on the usable cores, with outputs at ``SAMPLES`` instants
   ``tau_j = 2 pi j/SAMPLES`` of the revolution; the monodromy matrix is
   ``Phi(2 pi)``;
2. its eigenvalues, the characteristic multipliers ``mu`` (eigenvectors
   ``v``), and the characteristic exponents ``lambda = ln(mu)/T``:
   ``sigma = Re(lambda) = ln|mu|/T`` (1/s) is unique, ``> 0`` unstable; the
   imaginary part is known up to multiples of ``Omega``;
3. the frequency convention: each Floquet solution ``x(t) = Phi(t) v`` is
   ``exp(lambda t) p(t)`` with ``p`` periodic. ``p`` is written in the
   fixed-frame coordinates, the support's (fuselage angles, or the hub's
   displacement) and the blades' multiblade
   coordinates (collective ``z_0``, cyclic ``z_cm, z_sm``, differential
   ``z_d`` for even ``N``; ``timedomain.multiblade``), and Fourier-analysed over
   the revolution: ``p(tau) = sum_h c_h exp(i h tau)``. The harmonic ``h*``
   with the most kinetic energy ``sum_i w_i |c_hi|^2`` (weights of the
   fixed-frame coordinates: ``N`` for ``z_0, z_d``, ``N/2`` for a cyclic
   coordinate, ``I_y``, ``I_x`` for the angles; the articulated rotor's in
   SI, :func:`fixed_frame_weights`) fixes the frequency
   ``omega = Im(lambda) + h* Omega`` (rad/s; reported as ``|omega|/(2 pi)`` Hz).
   With identical blades the multiblade coordinates of a Floquet solution
   are ``exp(s t)`` times a constant (``s`` an eigenvalue of ``eigen``): one
   harmonic holds all the energy and ``omega = Im(s)``, eigen's frequency;
4. rows: one per conjugate pair of multipliers (the member with
   ``omega >= 0``) and one per real multiplier; each with its kinetic-energy
   fractions (over the revolution, Parseval) and ``harmonic_fraction``, the
   share of its energy in the dominant harmonic (1 for identical blades);
5. labels like ``eigen``'s where the content allows: the rows are assigned by
   content (Hungarian assignment) to the slots of the fixed-frame groups: four
   coupled modes (``z_c1, z_s1``, pitch, roll), ``lag_collective``,
   ``lag_differential`` (even ``N``) and, for ``N >= 5``, two per higher
   cyclic order ``m`` (``lag_cyclic{m}_regressive``/``_progressive`` by
   frequency); the four coupled ones are labelled and tracked along the
   speeds by ``eigen.tracking_order`` on their dominant harmonic's shape
   (``lag_regressive``, ``lag_progressive``, ``body_pitch``, ``body_roll``;
   the articulated rotor's ``hub_x``, ``hub_y`` in place of the body modes).
   Rows beyond the slots (a real pair) are ``unlabelled``.

Multipliers that coincide (within ``CLUSTER_TOLERANCE``) span an invariant
subspace whose eigenvectors any combination is: with identical blades the
collective and differential lag modes, both of ``s^2 + Cbar s + omega_1^2 = 0``,
give a double multiplier. Within such a cluster the basis that separates the
fixed-frame coordinates' energies (the eigenvectors of
``sum_i (i + 1) G_i`` relative to ``sum_i G_i``, ``G_i`` the coordinate
``i``'s energy matrix of the cluster) is used, so that each row is a pure
mode where one exists; ``multiplicity`` says how many multipliers a row's
cluster has.

Accuracy: ``RTOL``, ``ATOL`` of CVODES on ``Phi`` (entries of order 1); the
monodromy agrees with SciPy's DOP853 to 1e-8 and the exponents with the
multiblade eigenvalues of identical blades to ``|d sigma| <= 1e-6 |lambda|``
(tests). docs/floquet.md says more.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy.linalg import eigh
from scipy.optimize import brentq, linear_sum_assignment

from . import articulated, generated
from .eigen import FRACTIONS, MODE_LABELS, tracking_order
from .elastomer import range_warnings
from .errors import ValidationError
from .evaluate import threads
from .parameters import ArticulatedModel, BearinglessHubModel, Model
from .periodic import periodic_system, state_matrix_function
from .studies import speed_ranges
from .timedomain.capture import interrupts, solver_output
from .timedomain.forms import casadi_ode, integrator
from .timedomain.options import check_rpm
from .timedomain.result import multiblade

#: Instants of the revolution at which ``Phi`` is output (the Fourier analysis of ``p``).
SAMPLES = 64

#: CVODES tolerances on the transition matrix, its method, and its most steps between two samples.
RTOL, ATOL = 1e-11, 1e-13
CVODES_METHOD = {"linear_multistep_method": "adams", "nonlinear_solver_iteration": "functional"}
MAX_STEPS = 100_000

#: Speeds integrated together (one mapped call): bounds the memory of a sweep.
BLOCK_SPEEDS = 256

#: Multipliers closer than this, relative to their modulus, form one cluster.
CLUSTER_TOLERANCE = 1e-6

UNLABELLED = "unlabelled"


@dataclass(frozen=True)
class Layout:
    """What the Floquet table of one configuration ``(rotor, support)`` is made of.

    Attributes
    ----------
    support : tuple of str
        The support's two coordinates, in the order of ``Y`` after the blades
        (the first goes with ``mode_labels[2]``, the second with ``mode_labels[3]``).
    mode_labels : tuple of str
        The four coupled modes (``eigen.MODE_LABELS``, ``articulated.MODE_LABELS``).
    fractions : dict
        The support's fraction columns: name -> its coordinate (``roll`` ->
        ``theta_x``; ``hub_x`` -> ``x``).
    """

    support: tuple
    mode_labels: tuple
    fractions: dict

    @property
    def columns(self) -> tuple[str, ...]:
        """The columns of :func:`floquet_sweep`, in order."""
        return ("rpm", "mode", "freq_hz", "sigma_per_s", "damping_ratio", "multiplier_abs", "multiplicity", "harmonic_fraction",
                "lag_fraction", *(f"{name}_fraction" for name in self.fractions),
                "collective_fraction", "cyclic_fraction", "differential_fraction")


_PITCH_ROLL = Layout(("theta_y", "theta_x"), MODE_LABELS, {name: coordinates[0] for name, coordinates in FRACTIONS.items() if name != "lag"})
_HUB_XY = Layout(("x", "y"), articulated.MODE_LABELS,
                 {name: coordinates[0] for name, coordinates in articulated.SUPPORT_FRACTIONS["hub_xy"].items() if name != "lag"})
#: The layouts of the configurations: the two supports' (their coordinates, coupled labels and fraction columns).
LAYOUTS = {
    ("bearingless", "pitch_roll"): _PITCH_ROLL,
    ("articulated", "hub_xy"): _HUB_XY,
    ("articulated", "pitch_roll"): _PITCH_ROLL,
    ("bearingless", "hub_xy"): _HUB_XY,
}

#: The columns of :func:`floquet_sweep` of the seed's rotor, in order (the articulated rotor's: ``layout(model).columns``).
COLUMNS = LAYOUTS["bearingless", "pitch_roll"].columns


def layout(model: Model | BearinglessHubModel | ArticulatedModel) -> Layout:
    """The :class:`Layout` of the configuration of ``model`` (``LAYOUTS``).

    Parameters
    ----------
    model : Model, BearinglessHubModel or ArticulatedModel

    Returns
    -------
    Layout
    """
    return LAYOUTS[model.rotor, model.support]


def fixed_frame_coordinates(N: int, support: tuple[str, str] = LAYOUTS["bearingless", "pitch_roll"].support) -> tuple[str, ...]:
    """Names of the fixed-frame coordinates: the blades' multiblade coordinates (``timedomain.multiblade``), then ``support``.

    Parameters
    ----------
    N : int
        Number of blades.
    support : pair of str
        The support's coordinates (``Layout.support``); default the seed's ``theta_y``, ``theta_x``.

    Returns
    -------
    tuple of str
    """
    names = ["z_collective"]
    for m in range(1, (N - 1) // 2 + 1):
        names += [f"z_cos_{m}", f"z_sin_{m}"]
    if N % 2 == 0:
        names.append("z_differential")
    return (*names, *support)


def fixed_frame_weights(model: Model | BearinglessHubModel | ArticulatedModel) -> np.ndarray:
    """Kinetic-energy weights of the fixed-frame coordinates (:func:`fixed_frame_coordinates`).

    The seed's rotor (nondimensional): ``N`` (collective, differential),
    ``N/2`` (cyclic), ``I_y``, ``I_x``. Each blade's mode is mass-normalised,
    so ``sum_k z_k^2`` of ``z_k = z_0`` is ``N z_0^2`` and of
    ``z_k = z_c cos(psi_k)`` is ``N/2 z_c^2``; the angles carry the
    fuselage's totals (``eigen.kinetic_energy_weights``).

    The articulated rotor (SI: kg m^2 for the lag angles in rad, kg for the
    hub's displacement in m): ``N I_b`` (collective, differential), ``N/2 I_b``
    (cyclic), ``M_x + N m_b``, ``M_y + N m_b``. Each blade's kinetic energy
    about its hinge is ``1/2 I_b zeta_k'^2`` (``I_b`` about the hinge), so the
    same sums of ``zeta_k^2`` give ``N I_b`` and ``N/2 I_b``; the hub moves
    the fuselage's own mass and the ``N`` blades' (the diagonal of the
    multiblade mass matrix, as ``articulated.eigen_sweep`` weighs them
    through ``eigen.kinetic_energy_weights``); on the pitch/roll support the
    angles carry the fuselage's own inertias and the blades' ``N m_b h^2``
    (kg m^2).

    Parameters
    ----------
    model : Model, BearinglessHubModel or ArticulatedModel

    Returns
    -------
    numpy.ndarray
        One weight per coordinate, in :func:`fixed_frame_coordinates` order.
    """
    N = model.blades
    if isinstance(model, ArticulatedModel) and model.support == "hub_xy":
        blade = model.blade_inertia_kg_m2
        support = {"x": model.hub_mass_x_kg + N * model.blade_mass_kg, "y": model.hub_mass_y_kg + N * model.blade_mass_kg}
    elif isinstance(model, ArticulatedModel):
        blade, carried = model.blade_inertia_kg_m2, N * model.blade_mass_kg * model.hub_height_m**2
        support = {"theta_y": model.fuselage_pitch_inertia_kg_m2 + carried, "theta_x": model.fuselage_roll_inertia_kg_m2 + carried}
    elif model.support == "hub_xy":  # the bearingless rotor on the hub, over m L: the hub's mass and the blades' N
        blade = 1.0
        support = {"x": model.hub_mass_x_kg / (model.mass_per_length * model.length) + N,
                   "y": model.hub_mass_y_kg / (model.mass_per_length * model.length) + N}
    else:
        blade = 1.0
        support = {"theta_y": model.I_y, "theta_x": model.I_x}
    names = fixed_frame_coordinates(N, layout(model).support)
    return np.array([support[n] if n in support else blade * (N / 2 if n.startswith(("z_cos", "z_sin")) else N) for n in names])


def _groups(N, support):
    """Label groups of the fixed-frame coordinates: name -> coordinate indices."""
    names = fixed_frame_coordinates(N, support)
    where = {name: i for i, name in enumerate(names)}
    groups = {"coupled": [where["z_cos_1"], where["z_sin_1"], where[support[0]], where[support[1]]],
              "lag_collective": [where["z_collective"]]}
    for m in range(2, (N - 1) // 2 + 1):
        groups[f"lag_cyclic{m}"] = [where[f"z_cos_{m}"], where[f"z_sin_{m}"]]
    if N % 2 == 0:
        groups["lag_differential"] = [where["z_differential"]]
    return groups


def labels(N: int, mode_labels: tuple[str, ...] = MODE_LABELS) -> tuple[str, ...]:
    """Every label a row of an ``N``-bladed rotor may get (besides ``UNLABELLED``), in the table's order.

    Parameters
    ----------
    N : int
        Number of blades.
    mode_labels : tuple of str
        The four coupled modes (``Layout.mode_labels``); default the seed's.

    Returns
    -------
    tuple of str
    """
    out = list(mode_labels) + ["lag_collective"]
    for m in range(2, (N - 1) // 2 + 1):
        out += [f"lag_cyclic{m}_regressive", f"lag_cyclic{m}_progressive"]
    if N % 2 == 0:
        out.append("lag_differential")
    return tuple(out)


@lru_cache(maxsize=None)
def _transition_oracle(code):
    """``Phi' = A(tau, p) Phi`` on ``vec(Phi)``, as a CasADi ODE."""
    A = state_matrix_function(code)
    size = A.size1_out(0)
    t, X, p = ca.SX.sym("t"), ca.SX.sym("Phi", size * size), ca.SX.sym("p", A.size1_in(1))
    return casadi_ode(t, X, p, ca.vec(ca.mtimes(A(t, p), ca.reshape(X, size, size))))


def _transitions(systems):
    """``Phi(tau_j)``, ``j = 0 .. SAMPLES``, of each system: ``(speeds, SAMPLES + 1, 2n, 2n)``.

    One integrator per set of generated code (its ``key`` in the integrator's):
    the seed's and the articulated rotor's in one process.
    """
    code = systems[0].equations.code
    size = 2 * (systems[0].blades + 2)
    grid = 2 * np.pi * np.arange(1, SAMPLES + 1) / SAMPLES
    solver, lock = integrator("floquet_transition", "cvodes", lambda: _transition_oracle(code), grid, key=("floquet_transition",),
                              rtol=RTOL, atol=ATOL, max_num_steps=MAX_STEPS, code=code, **CVODES_METHOD)
    count = len(systems)
    mapped = _mapped(solver, count, min(threads(), count))
    x0 = np.tile(np.eye(size).ravel(order="F")[:, None], (1, count))
    p = np.column_stack([s.p for s in systems])
    with interrupts() as interrupted, lock, solver_output() as said:
        try:
            xf = mapped(x0=x0, p=p)["xf"].full()  # (size^2, SAMPLES * count), speed by speed
            failure = None if np.isfinite(xf).all() else "not finite"
        except RuntimeError:
            failure = " ".join(said().split())[-300:] or "CVODES failed"
    interrupted.check()  # a Ctrl-C that CasADi swallowed, not a failure
    if failure is not None:
        raise ValidationError(f"the transition matrix over one revolution could not be integrated between {systems[0].rpm:g} and "
                              f"{systems[-1].rpm:g} rpm ({failure}): bring the model's parameters into their ranges")
    Phi = xf.reshape(size, size, SAMPLES, count, order="F").transpose(3, 2, 0, 1)  # (speed, sample, row, column)
    return np.concatenate([np.broadcast_to(np.eye(size), (count, 1, size, size)), Phi], axis=1)


@lru_cache(maxsize=16)
def _mapped(solver, count, n_threads):
    return solver.map(count, "thread", n_threads)


@dataclass(frozen=True)
class FloquetModes:
    """The Floquet analysis of a rotor at a set of speeds.

    Attributes
    ----------
    rpm, Omega : numpy.ndarray
        Rotor speeds (rpm, rad/s), ``(n_speeds,)``.
    monodromy : numpy.ndarray
        ``Phi(T)``, ``(n_speeds, 2n, 2n)``, on ``x = (Y, Y')`` (``Y = (z_0 .. z_{N-1},
        theta_y, theta_x)``, the articulated rotor's ``(z_0 .. z_{N-1}, x, y)``; rates per rev).
    multipliers : numpy.ndarray
        Its eigenvalues ``mu``, ``(n_speeds, 2n)``, complex.
    table : pandas.DataFrame
        :data:`COLUMNS`, one row per conjugate pair (or real multiplier) and speed.
    """

    rpm: np.ndarray
    Omega: np.ndarray
    monodromy: np.ndarray
    multipliers: np.ndarray
    table: pd.DataFrame

    @property
    def sigma_per_s(self) -> np.ndarray:
        """``ln|mu|/T`` of every multiplier (1/s), ``(n_speeds, 2n)``."""
        return np.log(np.abs(self.multipliers)) * self.Omega[:, None] / (2 * np.pi)

    @property
    def max_sigma_per_s(self) -> np.ndarray:
        """The largest exponent's real part at each speed (1/s), ``(n_speeds,)``."""
        return self.sigma_per_s.max(axis=-1)


def _check_speeds(rpm):
    rpm = np.atleast_1d(np.asarray(check_rpm(rpm), dtype=float))
    if rpm.ndim != 1 or (rpm.size > 1 and not np.all(np.diff(rpm) > 0)):
        raise ValidationError("rpm must be one speed or a one-dimensional, strictly increasing sequence of speeds", "rpm")
    return rpm


def _separate(coefficients, weights):
    """The basis of a cluster's members that separates the fixed-frame coordinates' energies (module docstring).

    ``coefficients``: ``(harmonics, coordinates, m)``. Returns the ``m x m``
    combination, the identity where the energy matrix is singular (a
    defective cluster: nothing to separate).
    """
    content = np.einsum("i,hia,hib->iab", weights, np.conj(coefficients), coefficients)
    total = content.sum(axis=0)
    ranked = np.einsum("i,iab->ab", np.arange(1.0, weights.size + 1), content)
    try:
        _, combination = eigh(ranked, total)
    except np.linalg.LinAlgError:
        return np.eye(coefficients.shape[-1])
    return combination


def _rows_at(Phi, weights, N):
    """The rows of one speed: exponents per rev, dominant shapes, fractions (see the module docstring).

    ``Phi``: ``(SAMPLES + 1, 2n, 2n)``. Returns a dict of arrays, one entry per row.
    """
    n = N + 2
    mu, V = np.linalg.eig(Phi[-1])
    lam = np.log(mu) / (2 * np.pi)  # per rev, principal branch
    tau = 2 * np.pi * np.arange(SAMPLES) / SAMPLES
    # clusters of (near-)equal multipliers share one exponent and are separated by content below
    cluster = np.arange(mu.size)
    for i in range(mu.size):
        close = np.flatnonzero(np.abs(mu - mu[i]) <= CLUSTER_TOLERANCE * np.abs(mu[i]))
        cluster[close] = cluster[close].min()
    for c in np.unique(cluster):
        members = cluster == c
        lam[members] = np.log(mu[members].mean()) / (2 * np.pi)
    periodic = np.einsum("jab,bk->jak", Phi[:-1], V)[:, :n, :] * np.exp(-np.outer(tau, lam))[:, None, :]
    lag = np.moveaxis(periodic[:, :N, :], -1, 0)  # (members, samples, N)
    flat = lag.reshape(-1, N)
    tiled = np.tile(tau, mu.size)
    _, real = multiblade(flat.real, tiled)
    _, imag = multiblade(flat.imag, tiled)
    fixed = np.concatenate([(real + 1j * imag).reshape(mu.size, SAMPLES, N), np.moveaxis(periodic[:, N:, :], -1, 0)], axis=-1)
    coefficients = np.moveaxis(np.fft.fft(fixed, axis=1) / SAMPLES, 0, -1)  # (harmonics, coordinates, members)
    harmonics = np.rint(np.fft.fftfreq(SAMPLES, 1 / SAMPLES)).astype(int)
    multiplicity = np.array([np.count_nonzero(cluster == c) for c in cluster])
    for c in np.unique(cluster[multiplicity > 1]):
        members = np.flatnonzero(cluster == c)
        coefficients[..., members] = coefficients[..., members] @ _separate(coefficients[..., members], weights)
    energy = np.einsum("i,hik->hk", weights, np.abs(coefficients) ** 2)
    keep = np.flatnonzero(mu.imag >= 0)
    dominant = np.argmax(energy[:, keep], axis=0)
    omega = lam[keep].imag + harmonics[dominant]
    shapes = coefficients[dominant, :, keep]  # (rows, coordinates)
    flip = omega < 0  # the conjugate member of the pair is the one at +|omega|
    shapes = np.where(flip[:, None], np.conj(shapes), shapes)
    share = np.einsum("i,hik->ik", weights, np.abs(coefficients[..., keep]) ** 2)
    return {
        "exponent": lam[keep].real + 1j * np.abs(omega),
        "multiplier_abs": np.abs(mu[keep]),
        "multiplicity": multiplicity[keep],
        "harmonic_fraction": energy[dominant, keep] / energy[:, keep].sum(axis=0),
        "fractions": (share / share.sum(axis=0)).T,  # (rows, coordinates)
        "shape": shapes,
    }


def _assign(rows, N, support):
    """Hungarian assignment of the rows of one speed to the group slots by content: ``(coupled rows, labels)``."""
    groups = _groups(N, support)
    slots = ["coupled"] * 4 + [g for g in groups if g != "coupled" for _ in range(1 if g in ("lag_collective", "lag_differential") else 2)]
    content = np.stack([rows["fractions"][:, groups[g]].sum(axis=1) for g in slots], axis=1)
    picked, slot = linear_sum_assignment(content, maximize=True)
    names = np.full(len(rows["exponent"]), UNLABELLED, dtype=object)
    coupled = []
    for row, s in zip(picked, slot):
        group = slots[s]
        if group == "coupled":
            coupled.append(row)
        elif group.startswith("lag_cyclic"):
            pair = picked[[slots[t] == group for t in slot]]
            faster = pair[np.argmax(np.abs(rows["exponent"][pair].imag))]
            names[row] = f"{group}_{'progressive' if row == faster else 'regressive'}"
        else:
            names[row] = group
    return np.array(sorted(coupled)), names


def _analyse(model, rpm, history):
    """The rows of the speeds ``rpm`` (one block), the coupled modes tracked from ``history``."""
    N = model.blades
    shape = layout(model)
    systems = [periodic_system(model, float(r)) for r in rpm]
    Phi = _transitions(systems)
    weights = fixed_frame_weights(model)
    groups = _groups(N, shape.support)
    per_speed = [_rows_at(P, weights, N) for P in Phi]
    assigned = [_assign(rows, N, shape.support) for rows in per_speed]
    coupled_lam = np.stack([rows["exponent"][c] for rows, (c, _) in zip(per_speed, assigned)])
    coupled_vec = np.stack([rows["shape"][c][:, groups["coupled"]].T for rows, (c, _) in zip(per_speed, assigned)])
    coupled_w = np.broadcast_to(weights[groups["coupled"]], coupled_lam.shape)
    order = tracking_order(coupled_lam, coupled_vec, coupled_w, history)
    for (coupled, names), perm in zip(assigned, order):
        names[coupled[perm]] = shape.mode_labels
    tracked_lam = np.take_along_axis(coupled_lam, order, axis=-1)
    tracked_vec = np.take_along_axis(coupled_vec, order[:, None, :], axis=-1)
    past = tracked_lam if history is None else np.concatenate([history[0], tracked_lam])
    frames = [_frame(float(r), rows, names, model) for r, rows, (_, names) in zip(rpm, per_speed, assigned)]
    monodromy = Phi[:, -1]
    return frames, monodromy, np.linalg.eigvals(monodromy), (past[-2:], tracked_vec[-1])


def _frame(rpm, rows, names, model):
    """The table's rows of one speed, in label order."""
    N = model.blades
    shape = layout(model)
    Omega = rpm * 2 * np.pi / 60
    coordinates = fixed_frame_coordinates(N, shape.support)
    blade = [i for i, c in enumerate(coordinates) if c.startswith("z_")]
    cyclic = [i for i, c in enumerate(coordinates) if c.startswith(("z_cos", "z_sin"))]
    lam = rows["exponent"]
    with np.errstate(invalid="ignore"):
        damping = -lam.real / np.abs(lam)
    frame = pd.DataFrame({
        "rpm": rpm,
        "mode": names,
        "freq_hz": lam.imag * Omega / (2 * np.pi),
        "sigma_per_s": lam.real * Omega,
        "damping_ratio": damping,
        "multiplier_abs": rows["multiplier_abs"],
        "multiplicity": rows["multiplicity"],
        "harmonic_fraction": rows["harmonic_fraction"],
        "lag_fraction": rows["fractions"][:, blade].sum(axis=1),
        **{f"{name}_fraction": rows["fractions"][:, coordinates.index(c)] for name, c in shape.fractions.items()},
        "collective_fraction": rows["fractions"][:, coordinates.index("z_collective")],
        "cyclic_fraction": rows["fractions"][:, cyclic].sum(axis=1),
        "differential_fraction": rows["fractions"][:, coordinates.index("z_differential")] if N % 2 == 0 else 0.0,
    })
    rank = {name: i for i, name in enumerate(labels(N, shape.mode_labels))}
    frame["_rank"] = [rank.get(m, len(rank)) for m in frame["mode"]]
    return frame.sort_values(["_rank", "freq_hz"], kind="stable").drop(columns="_rank")


def floquet_analysis(model: Model | BearinglessHubModel | ArticulatedModel, rpm: ArrayLike) -> FloquetModes:
    """Floquet multipliers, exponents and labelled modes of the linear periodic system at each speed.

    Parameters
    ----------
    model : Model, BearinglessHubModel or ArticulatedModel
        The rotor and its support; its per-blade factors make the blades
        dissimilar (the seed's rotor: the linear law at its amplitude ``X``,
        each blade scaled; the articulated rotor: each blade's ``c_lag``,
        ``k_lag`` scaled, the equations linearised at rest).
    rpm : float or array_like
        One speed, or a one-dimensional strictly increasing sequence (rpm,
        within the time domain's 10 to 10000): the axis along which the
        coupled modes are tracked.

    Returns
    -------
    FloquetModes

    Raises
    ------
    ValidationError
        For speeds out of range or not increasing, and whatever the model and
        the operating point refuse (``blades`` other than the generated code's,
        an amplitude with ``K'(X) <= 0``).
    """
    if not isinstance(model, (Model, ArticulatedModel, BearinglessHubModel)):
        raise ValidationError(f"model must be a Model, a BearinglessHubModel or an ArticulatedModel, got {type(model).__name__}", "model")
    rpm = _check_speeds(rpm)
    generated.for_model(model).check_blades(model)
    frames, monodromy, multipliers, history = [], [], [], None
    for start in range(0, rpm.size, BLOCK_SPEEDS):
        block, M, mu, history = _analyse(model, rpm[start : start + BLOCK_SPEEDS], history)
        frames += block
        monodromy.append(M)
        multipliers.append(mu)
    table = pd.concat(frames, ignore_index=True)[list(layout(model).columns)]
    return FloquetModes(rpm, rpm * 2 * np.pi / 60, np.concatenate(monodromy), np.concatenate(multipliers), table)


def floquet_sweep(model: Model | BearinglessHubModel | ArticulatedModel, rpm: ArrayLike) -> pd.DataFrame:
    """The Floquet table versus rotor speed (``groundres floquet --out``): one row per exponent pair and speed.

    Parameters
    ----------
    model : Model, BearinglessHubModel or ArticulatedModel
        The rotor and its support, its per-blade factors included.
    rpm : float or array_like
        One speed or a strictly increasing sequence (rpm).

    Returns
    -------
    pandas.DataFrame
        ``layout(model).columns`` (the seed's :data:`COLUMNS`): ``rpm``; ``mode`` (label, module docstring);
        ``freq_hz`` (the documented convention, ``|omega|/(2 pi)``);
        ``sigma_per_s`` (``ln|mu|/T``, ``> 0`` unstable); ``damping_ratio``
        (``-sigma/|lambda|``); ``multiplier_abs`` (``|mu|``); ``multiplicity``
        (multipliers in its cluster); ``harmonic_fraction``; kinetic-energy
        fractions: ``lag`` (every blade coordinate), ``roll``, ``pitch``
        (the articulated rotor's ``hub_x``, ``hub_y``; summing to 1 with
        ``lag``), and the blades' ``collective``, ``cyclic``,
        ``differential`` shares (summing to ``lag``).
        ``attrs["warnings"]`` lists elastomer-range notes (none for the
        articulated rotor, whose lag damper is linear).
    """
    frame = floquet_analysis(model, rpm).table
    frame.attrs["warnings"] = [] if isinstance(model, ArticulatedModel) else range_warnings(
        model, model.amplitude * model.length, what="elastomer amplitudes D = X L")
    return frame


def unstable_speeds(model: Model | BearinglessHubModel | ArticulatedModel, rpm: ArrayLike, threshold: float = 0.0,
                    xtol: float = 1e-4) -> list[tuple[float, float]]:
    """Speed ranges where the largest exponent's real part exceeds ``threshold``, their edges located between grid speeds.

    The largest ``sigma`` (:attr:`FloquetModes.max_sigma_per_s`) on the grid
    ``rpm`` flags runs of speeds; each edge inside the grid is the root of
    ``max sigma(rpm) - threshold`` between the last speed below and the first
    above it (Brent's method, ``scipy.optimize.brentq``, each evaluation a
    Floquet analysis at one speed). An edge is missed where the exponent
    crosses and recrosses the threshold between two grid speeds.

    Parameters
    ----------
    model : Model, BearinglessHubModel or ArticulatedModel
    rpm : array_like
        Strictly increasing speeds (rpm), the grid of the search.
    threshold : float
        Decay rate (1/s): ``0`` for a damped system; an undamped one's neutral
        modes have ``|sigma|`` of the integration error (about ``1e-9`` 1/s),
        so ``1e-6`` there.
    xtol : float
        Tolerance of the edges (rpm).

    Returns
    -------
    list of (float, float)
        ``(low, high)`` of each range, ascending; a range that reaches an end
        of the grid has that end as its edge. Empty if none.
    """
    result = floquet_analysis(model, rpm)
    speeds = result.rpm

    def excess(r):
        return float(floquet_analysis(model, [r]).max_sigma_per_s[0]) - threshold

    edges = []
    for low, high in speed_ranges(speeds, result.max_sigma_per_s > threshold):
        i, j = np.searchsorted(speeds, low), np.searchsorted(speeds, high)
        low = low if i == 0 else brentq(excess, speeds[i - 1], speeds[i], xtol=xtol)
        high = high if j == speeds.size - 1 else brentq(excess, speeds[j], speeds[j + 1], xtol=xtol)
        edges.append((float(low), float(high)))
    return edges
