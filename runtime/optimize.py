"""The best design in a box of parameters: IPOPT on the eigenvalues, from several starts.

Two questions, over the rotor speeds ``rpm_j`` and the box ``low <= p <= high``
of the varied fields (constraints between fields hold: ``xi2 - xi1 >= 1e-3``,
a tied field within its range, ``design_space.linear_constraints``):

- ``worst_sigma``, in epigraph form::

      min t   subject to   sigma_i(p, rpm_j) <= t   for every mode i and speed j

  (``sigma_i = Re(lambda_i) Omega``, 1/s), whose solution is the least worst
  decay rate; ``t`` is free, so a box with only unstable designs still has one;
- ``minimize FIELD`` with margin ``M``::

      min p_FIELD   subject to   sigma_i(p, rpm_j) <= -M

  the least value of one varied field that keeps every mode at every speed
  damped by at least ``M``. When no point of the box meets it, the result says
  so (``feasible`` false) and gives the least worst sigma found.

Method (CasADi ``nlpsol`` with IPOPT, quasi-Newton Hessian):

1. A coarse grid over the box (``grid_points`` per axis) is swept in one
   vectorized eigenanalysis; its discrete local minima of the worst sigma are
   the starting points (the landscape is not convex: landing-gear damping
   can make a rotor stable, then unstable, then stable again).
2. From each start, the constraints are the linear ones between fields and
   one eigenvalue per mode (the four coupled modes' oscillatory ones, and
   the articulated rotor's collective lag) at the speeds around each peak of
   ``max_i sigma_i(p, rpm_j)`` over ``j`` that come within ``PEAK_BAND`` of
   the worst (or of ``-M``), two speeds either side; their values and
   Jacobian come from the model's chain (``sensitivity.eigenvalue_chain``:
   ``EigenvalueChain`` for the seed, ``ArticulatedEigenvalueChain`` for the
   articulated rotor; eigenvector formula, automatic differentiation through
   the whole chain, no finite differences). Each
   eigenvalue keeps its row from one evaluation to the next by least
   displacement in the complex plane, so the rows are smooth functions of
   ``p``. Where the elastomer's amplitude or coefficients vary, ``K'(X L) > 0``
   is a constraint too (automatic differentiation of the describing
   function). A point that breaks another constraint of the model
   (``I_x > N xi_h^2``) evaluates to NaN and IPOPT shortens its step.
3. At the solution a full eigen sweep over every speed checks it; a speed whose
   sigma exceeds the bound joins the active set and the problem is solved again
   from the same start (an exchange method for the speed range), at most
   ``EXCHANGE_ROUNDS`` times.
4. For ``minimize``, steps 2-3 first minimize the worst sigma from every start
   (to find feasible designs), then minimize the field from the feasible grid
   points of least field value, from the grid's local minima (IPOPT restores
   feasibility near an infeasible start) and from the first stage's optima. If
   neither stage nor the grid has a design within the margin, the answer is
   infeasible, with the least worst sigma found.

Every state-matrix eigen-decomposition at one (parameter point, speed) counts
as one eigen evaluation: the coarse grid, every point IPOPT asks for (values
and Jacobian come from one decomposition) and every checking sweep.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import linear_sum_assignment

from .design_space import Tie, check_box, check_ties, linear_constraints, with_ties
from .errors import ValidationError
from .model_points import amplitude_warnings, point_validity
from .parameters import Model
from .plane import check_speeds, speed_sweeps
from .sensitivity import eigenvalue_chain, require_differentiable

#: A peak of the worst sigma over the speeds joins the active set when within this of the bound (1/s).
PEAK_BAND = 0.3
#: Speeds either side of a peak in the active set.
PEAK_NEIGHBOURS = 2
#: Re-solves with an enlarged active set after a checking sweep.
EXCHANGE_ROUNDS = 4
#: A speed outside the active set breaks the bound when its sigma exceeds it by this (1/s).
EXCHANGE_TOLERANCE = 1e-6
#: The solver aims this far inside the bound ``sigma <= -M`` (1/s), beyond its own tolerance.
BOUND_INSIDE = 1e-7
#: Two starts agree when their objectives differ by less than this (1/s, or a fraction of the field's box).
AGREEMENT = 1e-4
#: IPOPT's options; the Hessian of the Lagrangian is approximated (L-BFGS).
IPOPT_OPTIONS = {
    "ipopt.hessian_approximation": "limited-memory",
    "ipopt.tol": 1e-8,
    "ipopt.acceptable_tol": 1e-6,
    "ipopt.max_iter": 80,
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "print_time": False,
    "show_eval_warnings": False,  # a point that breaks a non-linear constraint of the model evaluates to NaN
}


@dataclass(frozen=True)
class StartResult:
    """The outcome from one starting point (field -> value dictionaries)."""

    start: dict
    optimum: dict
    objective_value: float
    worst_sigma_per_s: float
    rpm_at_worst: float
    mode_at_worst: str
    feasible: bool
    iterations: int
    status: str


@dataclass(frozen=True)
class DesignOptimum:
    """The best design found, with how it was found.

    ``optimum``: varied field -> value; ``tied``: tied field -> value;
    ``worst_sigma_per_s``, ``rpm_at_worst``, ``mode_at_worst``: the worst
    mode over every speed, from a full eigen sweep at the optimum;
    ``feasible``: every constraint holds (for ``minimize``: every sigma
    <= ``-margin``; when no design of the box meets it, false, and the optimum
    is the design of least worst sigma found); ``iterations``: IPOPT
    iterations over all starts; ``eigen_evaluations``: see the module
    docstring; ``starts_agree``: the best objective was reached from more
    than one start (``starts_at_best`` of ``len(starts)``); ``warnings``:
    elastomer-range notes at the optimum; ``starts``: each start's
    ``StartResult`` as a dictionary.
    """

    objective: str
    margin_per_s: float | None
    optimum: dict
    tied: dict
    worst_sigma_per_s: float
    rpm_at_worst: float
    mode_at_worst: str
    feasible: bool
    iterations: int
    eigen_evaluations: int
    starts_agree: bool
    starts_at_best: int
    message: str
    warnings: list = field(default_factory=list)
    starts: list = field(default_factory=list)

    def to_dict(self) -> dict:
        """A JSON-ready dictionary of every field; a number that is not finite becomes ``None``."""
        return _finite_or_none(asdict(self))


def _finite_or_none(value):
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite_or_none(v) for v in value]
    return None if isinstance(value, float) and not math.isfinite(value) else value


class _Problem:
    """The box, the ties and the speeds of one optimization, with the evaluation count."""

    def __init__(self, model, rpm, vary, ties):
        self.model = model
        self.rpm = rpm
        self.names = tuple(vary)
        self.low = np.array([vary[n][0] for n in self.names], dtype=float)
        self.high = np.array([vary[n][1] for n in self.names], dtype=float)
        self.ties = ties
        self.evaluations = 0
        self.iterations = 0
        self._chains = {}
        self._checked = {}
        a, B, _ = linear_constraints(model, self.names, ties)
        # a + B p >= 0 with p = low + (high - low) u
        self.lin_constant = a + B @ self.low
        self.lin_matrix = B * (self.high - self.low)

    def fields(self, u):
        """Field -> values (varied and tied) at the scaled points ``u`` (``(n, k)`` in ``[0, 1]``)."""
        p = self.low + (self.high - self.low) * np.atleast_2d(u)
        return with_ties({name: p[:, i] for i, name in enumerate(self.names)}, self.ties)

    def sweep(self, u):
        """``(valid, SpeedSweeps of the valid points)`` over every speed, counted."""
        values = self.fields(u)
        valid, _ = point_validity(self.model, **values)
        sweeps = speed_sweeps(self.model, self.rpm, {n: v[valid] for n, v in values.items()}) if valid.any() else None
        self.evaluations += 0 if sweeps is None else sweeps.evaluations
        return valid, sweeps

    def check(self, u):
        """Full sweep at one scaled point ``u``: ``(worst, rpm, mode, worst per speed)``, ``None`` if invalid; cached."""
        key = np.asarray(u, dtype=float).tobytes()
        if key not in self._checked:
            self.sweep_grid(np.asarray(u, dtype=float)[None, :])
        return self._checked[key]

    def sweep_grid(self, u):
        """Full sweeps at the points ``u`` (``(n, k)``), cached for ``check``; returns ``(worst, worst per speed)``, NaN where invalid."""
        valid, sweeps = self.sweep(u)
        worst = np.full(len(u), np.nan)
        per_speed = np.full((len(u), self.rpm.size), np.nan)
        for i in range(len(u)):
            self._checked[np.asarray(u[i], dtype=float).tobytes()] = None
        if sweeps is not None:
            sigma, rpm, mode, _ = sweeps.worst()
            worst[valid], per_speed[valid] = sigma, sweeps.worst_per_speed()
            for j, i in enumerate(np.flatnonzero(valid)):
                self._checked[np.asarray(u[i], dtype=float).tobytes()] = (float(sigma[j]), float(rpm[j]), str(mode[j]), per_speed[i])
        return worst, per_speed

    def chain(self, speeds):
        """The model's chain of derivatives (``sensitivity.eigenvalue_chain``) at the speed indices ``speeds`` (built once per set)."""
        key = tuple(speeds)
        if key not in self._chains:
            self._chains[key] = eigenvalue_chain(self.model, self.names, self.rpm[list(speeds)], self.ties)
        return self._chains[key]


class _EigenConstraints:
    """``sigma`` of every mode (``EigenDerivatives.oscillatory``) at the active speeds, and its Jacobian in ``u``, cached per point."""

    def __init__(self, problem, speeds):
        self.problem = problem
        self.chain = problem.chain(speeds)
        self.rows = sum(size // 2 for size in self.chain.blocks) * len(speeds)
        self._u = None
        self._reference = None

    def _at(self, u):
        u = np.asarray(u, dtype=float).ravel()
        if self._u is not None and np.array_equal(u, self._u):
            return
        self._u = u.copy()
        values = self.problem.fields(u)
        valid, _ = point_validity(self.problem.model, **values)
        if not valid[0]:  # IPOPT treats NaN as an evaluation error and shortens its step
            self.sigma = np.full(self.rows, np.nan)
            self.jacobian = np.full((self.rows, u.size), np.nan)
            return
        derivatives = self.chain.evaluate([values[n][0] for n in self.problem.names])
        self.problem.evaluations += self.chain.rpm.size
        index = derivatives.oscillatory()
        lam = np.take_along_axis(derivatives.lam, index, axis=-1)
        if self._reference is not None:  # keep each eigenvalue in its row
            for j in range(lam.shape[0]):
                _, order = linear_sum_assignment(np.abs(self._reference[j][:, None] - lam[j][None, :]))
                index[j] = index[j][order]
            lam = np.take_along_axis(derivatives.lam, index, axis=-1)
        self._reference = lam
        sigma = np.take_along_axis(derivatives.sigma_per_s, index, axis=-1)
        dsigma = np.take_along_axis(derivatives.dsigma_per_s, index[..., None], axis=1)
        self.sigma = sigma.ravel()
        self.jacobian = (dsigma * (self.problem.high - self.problem.low)).reshape(self.rows, u.size)

    def values(self, u):
        self._at(u)
        return self.sigma

    def jacobian_at(self, u):
        self._at(u)
        return self.jacobian


class _Callback(ca.Callback):
    """``u -> sigma`` of ``_EigenConstraints`` for CasADi, with its exact Jacobian."""

    def __init__(self, name, constraints, jacobian=False):
        ca.Callback.__init__(self)
        self.constraints = constraints
        self.is_jacobian = jacobian
        self.k = len(constraints.problem.names)
        self._keep = None
        self.construct(name, {"enable_fd": False})

    def get_n_in(self):
        return 2 if self.is_jacobian else 1

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.k, 1) if i == 0 else ca.Sparsity.dense(self.constraints.rows, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(self.constraints.rows, self.k if self.is_jacobian else 1)

    def eval(self, arg):
        u = np.asarray(arg[0]).ravel()
        return [self.constraints.jacobian_at(u) if self.is_jacobian else self.constraints.values(u)]

    def has_jacobian(self):
        return not self.is_jacobian

    def get_jacobian(self, name, inames, onames, opts):
        self._keep = _Callback(name, self.constraints, jacobian=True)
        return self._keep


def _active_speeds(worst_per_speed, bound):
    """Indices of the speeds around each peak of ``worst_per_speed`` within ``PEAK_BAND`` of ``bound``."""
    s = np.asarray(worst_per_speed)
    padded = np.concatenate([[-np.inf], s, [-np.inf]])
    peaks = np.flatnonzero((padded[1:-1] >= padded[:-2]) & (padded[1:-1] >= padded[2:]) & (s >= bound - PEAK_BAND))
    if peaks.size == 0:
        peaks = np.array([np.argmax(s)])
    near = peaks[:, None] + np.arange(-PEAK_NEIGHBOURS, PEAK_NEIGHBOURS + 1)
    return np.unique(np.clip(near, 0, s.size - 1))


def _solve(problem, u0, speeds, minimize_index, margin):
    """One IPOPT solve over the active ``speeds`` from ``u0``; returns ``(u, iterations, status)``."""
    constraints = _EigenConstraints(problem, speeds)
    callback = _Callback("eigen_sigma", constraints)
    k = len(problem.names)
    u = ca.MX.sym("u", k)
    sigma = callback(u)
    linear = problem.lin_constant + ca.mtimes(ca.DM(problem.lin_matrix), u) if problem.lin_constant.size else ca.MX(0, 1)
    stiffness = constraints.chain.in_phase_stiffness
    if stiffness is not None:  # K'(X L) > 0 where the elastomer's amplitude or coefficients vary
        linear = ca.vertcat(linear, stiffness(problem.low + (problem.high - problem.low) * u) / problem.model.K1)
    n_lin = linear.shape[0]
    if minimize_index is None:
        t = ca.MX.sym("t")
        x, f, g_eig = ca.vertcat(u, t), t, sigma - t
        start = np.append(u0, np.nanmax(constraints.values(u0)))
        lbx, ubx = np.append(np.zeros(k), -np.inf), np.append(np.ones(k), np.inf)
        upper = 0.0
    else:
        x, f, g_eig = u, u[minimize_index], sigma
        start, lbx, ubx = np.asarray(u0, dtype=float), np.zeros(k), np.ones(k)
        upper = -margin - BOUND_INSIDE
    solver = ca.nlpsol("design", "ipopt", {"x": x, "f": f, "g": ca.vertcat(g_eig, linear)}, IPOPT_OPTIONS)
    solution = solver(
        x0=start, lbx=lbx, ubx=ubx,
        lbg=np.concatenate([np.full(constraints.rows, -np.inf), np.zeros(n_lin)]),
        ubg=np.concatenate([np.full(constraints.rows, upper), np.full(n_lin, np.inf)]),
    )
    stats = solver.stats()
    iterations = int(stats.get("iter_count", 0))
    problem.iterations += iterations
    return np.clip(np.asarray(solution["x"]).ravel()[:k], 0.0, 1.0), iterations, str(stats.get("return_status", ""))


def _from_start(problem, u0, sweep0, minimize_index, margin):
    """Solve from ``u0`` (whose per-speed worst sigma is ``sweep0``), exchanging speeds until a full sweep agrees.

    Returns ``(u, StartResult)``.
    """
    bound = -margin if minimize_index is not None else float(np.max(sweep0))
    speeds = _active_speeds(sweep0, bound)
    u, iterations, status, checked = u0, 0, "not run", None
    for _ in range(EXCHANGE_ROUNDS + 1):
        u, its, status = _solve(problem, u0, speeds, minimize_index, margin)
        iterations += its
        checked = problem.check(u)
        if checked is None:
            break
        per_speed = checked[3]
        limit = -margin if minimize_index is not None else np.max(per_speed[speeds])
        breaking = np.where(per_speed > limit + EXCHANGE_TOLERANCE, per_speed, -np.inf)
        breaking[speeds] = -np.inf
        if not np.isfinite(breaking).any():
            break
        speeds = np.union1d(speeds, _active_speeds(breaking, limit))
    return u, _start_result(problem, u0, u, checked, minimize_index, margin, iterations, status)


def _grid(problem, points):
    """The coarse grid over the box, ``(n, k)`` in ``[0, 1]``."""
    axes = [np.linspace(0.0, 1.0, points)] * len(problem.names)
    return np.stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")], axis=-1), (points,) * len(problem.names)


def _local_minima(worst, shape):
    """Flat indices of the grid points whose worst sigma is no larger than any valid neighbour's, best first."""
    grid = worst.reshape(shape)
    padded = np.pad(grid, 1, constant_values=np.nan)
    minimum = np.ones(shape, dtype=bool) & np.isfinite(grid)
    for axis in range(len(shape)):
        for step in (-1, 1):
            neighbour = np.roll(padded, step, axis=axis)[tuple(slice(1, -1) for _ in shape)]
            minimum &= ~(neighbour < grid)
    found = np.flatnonzero(minimum.ravel())
    return found[np.argsort(worst[found])]


def _check_inputs(model, rpm, vary, minimize, margin, ties, starts, grid_points):
    require_differentiable(model)
    rpm = check_speeds(rpm)
    if not vary:
        raise ValidationError("vary must name at least one field with its range, e.g. {'xi1': (0.01, 0.2)}", "vary")
    for name, box in vary.items():
        if len(box) != 2:
            raise ValidationError(f"vary[{name!r}] must be (low, high), got {box!r}", "vary")
        check_box(name, float(box[0]), float(box[1]), model=model)
    ties = tuple(Tie.parse(t) if isinstance(t, str) else t for t in ties)
    check_ties(ties, tuple(vary), model)
    if minimize is not None:
        if minimize not in vary:
            raise ValidationError(f"minimize must be one of the varied fields ({', '.join(vary)}), got {minimize!r}", "minimize")
        if margin is None or not math.isfinite(margin) or margin < 0:
            raise ValidationError(f"margin must be a finite number >= 0 (1/s), got {margin}", "margin")
    if not (isinstance(starts, int) and starts >= 1):
        raise ValidationError(f"starts must be an integer >= 1, got {starts!r}", "starts")
    if grid_points is not None and not (isinstance(grid_points, int) and grid_points >= 2):
        raise ValidationError(f"grid_points must be an integer >= 2, got {grid_points!r}", "grid_points")
    return rpm, ties


def optimize_design(model: Model, rpm: ArrayLike, vary: dict[str, tuple[float, float]], minimize: str | None = None,
                    margin: float | None = None, ties: Sequence[Tie | str] = (), starts: int = 3,
                    grid_points: int | None = None) -> DesignOptimum:
    """The design of least worst sigma in a box, or the least value of one field with a margin.

    Parameters
    ----------
    model : Model or ArticulatedModel
        Every field neither varied nor tied (the seed's configuration, or the
        articulated rotor on either support).
    rpm : array_like
        Rotor speeds (rpm), one-dimensional and increasing: the speed range
        every design is judged over.
    vary : dict
        Field (``model_points.variable_fields(model)``) -> ``(low, high)``,
        the box, e.g. ``{"lag_damper_n_m_s_per_rad": (0.0, 8000.0)}``.
    minimize : str, optional
        ``None``: minimize the worst sigma. A varied field: its least value
        with every sigma at every speed ``<= -margin``.
    margin : float, optional
        ``M`` (1/s, >= 0) for ``minimize``.
    ties : sequence of Tie or str
        E.g. ``"zeta_pitch=0.645*zeta_roll"``, ``"hub_damping_y_n_s_per_m=0.5*hub_damping_x_n_s_per_m"``.
    starts : int
        Most starting points taken from the coarse grid.
    grid_points : int, optional
        Points per axis of the coarse grid (default 17 for one field, 5 for
        two, 3 for more).

    Returns
    -------
    DesignOptimum
    """
    rpm, ties = _check_inputs(model, rpm, vary, minimize, margin, ties, starts, grid_points)
    problem = _Problem(model, rpm, {n: (float(a), float(b)) for n, (a, b) in vary.items()}, ties)
    grid, shape = _grid(problem, grid_points or {1: 17, 2: 5}.get(len(problem.names), 3))
    worst, per_speed = problem.sweep_grid(grid)
    valid = np.isfinite(worst)
    if not valid.any():
        _, reason = point_validity(model, **problem.fields(grid[:1]))
        raise ValidationError(f"no point of the box satisfies the model's constraints (e.g. {reason[0]})", "vary")
    order = list(_local_minima(worst, shape)) + [i for i in np.argsort(worst) if valid[i]]
    first = _distinct_indices(grid, order)[:starts]
    phase1 = [_from_start(problem, grid[i], per_speed[i], None, None) for i in first]
    if minimize is None:
        return _summary(problem, "worst_sigma", None, phase1, scale=1.0)

    index = problem.names.index(minimize)
    feasible_grid = sorted((i for i in np.flatnonzero(valid) if worst[i] <= -margin), key=lambda i: grid[i][index])
    if min(r.worst_sigma_per_s for _, r in phase1) > -margin and not feasible_grid:
        least = min((r for _, r in phase1), key=lambda r: r.worst_sigma_per_s)
        message = (f"no design found in the box keeps every sigma <= -{margin:g} 1/s (from {len(phase1)} starts); the least "
                   f"worst sigma found is {least.worst_sigma_per_s:.4g} 1/s at {least.rpm_at_worst:g} rpm")
        return _summary(problem, f"minimize {minimize}", margin, phase1, scale=1.0, feasible=False, message=message)
    # IPOPT restores feasibility near an infeasible start: the grid's local minima are starts too.
    candidates = np.array([grid[i] for i in feasible_grid[:starts]] + [grid[i] for i in first] + [u for u, _ in phase1])
    phase2 = []
    for i in _distinct_indices(candidates, range(len(candidates))):
        u0 = candidates[i]
        u, result = _from_start(problem, u0, problem.check(u0)[3], index, margin)
        if not result.feasible and problem.check(u0)[0] <= -margin:  # the start itself is a feasible design
            u, result = u0, _start_result(problem, u0, u0, problem.check(u0), index, margin, 0, f"start kept ({result.status})")
        phase2.append((u, result))
    return _summary(problem, f"minimize {minimize}", margin, phase2, scale=problem.high[index] - problem.low[index])


def _distinct_indices(points, order, tolerance=1e-3):
    """The indices of ``order`` whose point is not within ``tolerance`` (max norm) of an earlier one."""
    kept = []
    for i in order:
        if all(np.max(np.abs(points[i] - points[j])) > tolerance for j in kept):
            kept.append(i)
    return kept


def _start_result(problem, u0, u, checked, minimize_index, margin, iterations, status):
    """The ``StartResult`` of the point ``u`` reached from ``u0`` (``checked``: its full sweep)."""
    start = {n: float(v[0]) for n, v in problem.fields(u0[None, :]).items()}
    optimum = {n: float(v[0]) for n, v in problem.fields(u[None, :]).items()}
    if checked is None:
        return StartResult(start, optimum, math.nan, math.nan, math.nan, "", False, iterations, status + "; optimum invalid")
    worst, rpm, mode, _ = checked
    if minimize_index is None:
        return StartResult(start, optimum, worst, worst, rpm, mode, True, iterations, status)
    value = optimum[problem.names[minimize_index]]
    return StartResult(start, optimum, value, worst, rpm, mode, worst <= -margin + EXCHANGE_TOLERANCE, iterations, status)


def _summary(problem, objective, margin, results, scale, feasible=True, message=""):
    """The ``DesignOptimum`` of the best of ``results`` (pairs ``(u, StartResult)``)."""
    usable = [r for _, r in results if r.feasible] or [r for _, r in results]
    best = min(usable, key=lambda r: r.objective_value if np.isfinite(r.objective_value) else np.inf)
    at_best = int(sum(abs(r.objective_value - best.objective_value) <= AGREEMENT * scale for r in usable))
    varied = {n: best.optimum[n] for n in problem.names}
    tied = {tie.target: best.optimum[tie.target] for tie in problem.ties}
    if not message:
        stable = "stable" if best.worst_sigma_per_s < 0 else "unstable"
        message = (f"{objective}: worst sigma {best.worst_sigma_per_s:.4g} 1/s at {best.rpm_at_worst:g} rpm "
                   f"({best.mode_at_worst}, {stable}); best objective reached from {at_best} of {len(results)} starts")
    return DesignOptimum(
        objective=objective,
        margin_per_s=margin,
        optimum=varied,
        tied=tied,
        worst_sigma_per_s=best.worst_sigma_per_s,
        rpm_at_worst=best.rpm_at_worst,
        mode_at_worst=best.mode_at_worst,
        feasible=bool(feasible and best.feasible),
        iterations=problem.iterations,
        eigen_evaluations=problem.evaluations,
        starts_agree=at_best > 1,
        starts_at_best=at_best,
        message=message,
        warnings=amplitude_warnings(problem.model, best.optimum),
        starts=[asdict(r) for _, r in results],
    )
