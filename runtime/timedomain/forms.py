"""The forms of the time-domain equations the integrators solve, from the generated functions.

The generated equations (``derive/nonlinear.py``) of the ``N`` blades, each in
its rotating frame, and of fuselage pitch and roll::

    Y = (z_0 .. z_{N-1}, theta_y, theta_x),   M(Y, tau) Y'' = F(Y, Y', tau),

nondimensional: ``tau = Omega t``, ``z_k`` the first rotating lag mode's
coordinate of blade ``k`` (``v_k = phi_1(xi) z_k``), angles in rad. Three forms:

- implicit DAE (IDAS), in CasADi's ``(t, x, z, p, u)`` form: ``x = (Y, Y')``,
  ``z = Y''``, ``x' = (Y', z)``, ``0 = M z - F`` (the generated ``dae``);
- explicit ODE (CVODES): ``x' = (Y', M^-1 F)``, ``M^-1 F`` a numeric solve
  (CasADi's ``qr``);
- explicit ODE for NumPy/SciPy (:func:`explicit_rhs`): the same with
  ``numpy.linalg.solve``, an independent route to the same equations.

With the fuselage locked, ``theta'' = 0`` replaces the fuselage equations.

The same forms serve every configuration whose ``Y`` is the ``N`` blades'
coordinates then two of the support (the articulated rotor on the
translating hub, :mod:`.articulated_system`: lag angles, then the hub's
``x, y``): a system names its generated functions by its :class:`Equations`.

:func:`casadi_ode` and :func:`integrator` are the builders every CasADi
integrator of the runtime goes through (the isolated lag's too).
"""

from collections.abc import Callable
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .. import generated, integrators
from ..contract import time_function
from ..generated import GeneratedCode
from .system import TimeDomainSystem


def casadi_ode(t, x, p, rhs):
    """``x' = rhs`` as a CasADi integrator's oracle: a ``Function`` in CasADi's DAE form ``(t, x, z, p, u)``, no ``z``, no ``u``."""
    none = type(x)(0, 1)
    return ca.Function("ode", [t, x, none, p, none], [rhs, none, none, none], ca.dyn_in(), ca.dyn_out())


def casadi_dae(t, x, z, p, ode, alg):
    """``x' = ode``, ``0 = alg`` as a CasADi integrator's oracle (CasADi's DAE form, no ``u``)."""
    none = type(x)(0, 1)
    return ca.Function("dae", [t, x, z, p, none], [ode, alg, none, none], ca.dyn_in(), ca.dyn_out())


def integrator(name, solver, oracle, grid, *, key, rtol, atol, max_num_steps, compiled=False, code=None, **options):
    """``(integrator, lock)`` of CasADi's ``solver`` on ``oracle()`` with outputs at ``grid`` (from ``t = 0``).

    Kept by :func:`groundres.runtime.integrators.get` under ``key`` (which
    names the oracle) with the grid and every option, so that two calls that
    differ in either never share an integrator.

    Parameters
    ----------
    name, solver : str
        Integrator name and CasADi plugin (``"idas"``, ``"cvodes"``).
    oracle : callable
        Returns the oracle ``Function`` (:func:`casadi_ode`, :func:`casadi_dae`);
        called only when the integrator is not cached.
    grid : numpy.ndarray
        Output times after ``t = 0``.
    key : tuple
        What identifies the oracle.
    rtol, atol, max_num_steps
        SUNDIALS' ``reltol``, ``abstol`` and most steps per output interval.
    compiled : bool
        CasADi compiles the oracle's functions (``integrators`` module docstring).
    code : runtime.generated.GeneratedCode, optional
        The set of generated code the oracle comes from (default the shipped
        set): its key is part of the integrator's.
    **options
        Further CasADi integrator options.
    """
    options = {"abstol": atol, "reltol": rtol, "max_num_steps": max_num_steps, **options}
    full_key = (key, solver, grid.size, float(grid[0]), float(grid[-1]), tuple(sorted(options.items())))
    return integrators.get(full_key, name, solver, oracle, grid, options, compiled, code)


@dataclass(frozen=True)
class Equations:
    """Which generated time-domain functions a system integrates: the set of code and the names of its parts.

    Attributes
    ----------
    code : runtime.generated.GeneratedCode
        The set (compared by its ``key``).
    key : str
        ``code.key``.
    names : tuple of (str, str)
        ``(part, function name)`` of the parts ``dae``, ``mass``, ``forcing``.

    Compared and hashed by ``key`` and ``names``: the integrators of two
    configurations, or of two variants of one, are never shared.
    """

    code: GeneratedCode = field(compare=False, repr=False)
    key: str
    names: tuple

    @classmethod
    def of(cls, code: GeneratedCode, name: Callable[[str], str]) -> "Equations":
        """The equations of ``code`` whose part ``part`` is the function ``name(part)``."""
        return cls(code, code.key, tuple((part, name(part)) for part in ("dae", "mass", "forcing")))

    def load(self, part: str, backend: str | None = None):
        """The generated function of ``part`` (``"dae"``, ``"mass"``, ``"forcing"``)."""
        return self.code.load(dict(self.names)[part], backend)


def oracle(elastomer, kinematics, extrapolation, solver, fuselage, offset):
    """The DAE (IDAS) or ODE (CVODES) of a variant of the seed (``contract.time_function``): :func:`equations_oracle`."""
    seed = Equations.of(generated.shipped(), lambda part: time_function(elastomer, kinematics, part, extrapolation))
    return equations_oracle(seed, solver, fuselage, offset)


def equations_oracle(equations, solver, fuselage, offset):
    """The DAE (IDAS) or ODE (CVODES) of ``equations``, from their serialized generated functions.

    ``Y`` holds the ``N`` blades' coordinates then the two of the support
    (``N`` from the size of the DAE's ``z``); ``fuselage = "locked"`` holds the
    support's. ``offset``: ``p`` gains a last entry ``tau0`` and the equations
    are evaluated at ``t + tau0``, for pieces that do not start on a whole revolution.
    """
    dae, mass, forcing = (equations.load(part, "casadi") for part in ("dae", "mass", "forcing"))
    n = dae.size1_in(2)
    N = n - 2
    size_p = dae.size1_in(3)
    X = ca.SX if solver == "idas" else ca.MX
    t, x, P = X.sym("t"), X.sym("x", 2 * n), X.sym("p", size_p + (1 if offset else 0))
    p, tau = (P[:size_p], t + P[size_p]) if offset else (P, t)
    q, qd = x[:n], x[n:]
    if solver == "idas":
        z = X.sym("z", n)
        ode, alg, _, _ = dae(tau, x, z, p, X(0, 1))
        if fuselage == "locked":
            alg = ca.vertcat(alg[:N], z[N:])
        return casadi_dae(t, x, z, P, ode, alg)
    M, F = mass(tau, q, p), forcing(tau, q, qd, p)
    if fuselage == "locked":
        acc = ca.vertcat(ca.solve(M[:N, :N], F[:N], "qr"), X.zeros(n - N))
    else:
        acc = ca.solve(M, F, "qr")
    return casadi_ode(t, x, P, ca.vertcat(qd, acc))


def explicit_rhs(system: TimeDomainSystem, backend: str | None = None, fuselage: str = "free") -> Callable[[float, np.ndarray], np.ndarray]:
    """``f(tau, x) = (Y', M^-1 F)`` of the generated mass matrix and forcing, for NumPy/SciPy integrators.

    Parameters
    ----------
    system : TimeDomainSystem
    backend : {None, "c", "casadi"}
    fuselage : {"free", "locked"}
        ``"locked"`` holds the angles (their accelerations are zero).

    Returns
    -------
    callable
        ``f(tau, x)`` with ``x = (Y, Y')`` of shape ``(2 (N + 2),)``; one
        ``numpy.linalg.solve`` of ``M`` per call. ``M`` and ``F`` are
        evaluated through one ``FunctionBuffer`` each, so ``f`` is not to be
        shared between threads.
    """
    N = system.blades
    n = N + 2
    mass = system.equations.load("mass", backend)
    forcing = system.equations.load("forcing", backend)
    p = system.p
    t, M, F = np.zeros(1), np.empty((n, n), order="F"), np.empty(n)  # CasADi writes M column by column
    mass_at = _buffered(mass, (t, None, p), (M.T,))
    forcing_at = _buffered(forcing, (t, None, None, p), (F,))

    def f(tau, x):
        x = np.ascontiguousarray(x, dtype=float)
        q, qd = x[:n], x[n:]
        t[0] = tau
        mass_at(q)
        forcing_at(q, qd)
        acc = np.zeros(n)
        if fuselage == "locked":
            acc[:N] = np.linalg.solve(M[:N, :N], F[:N])
        else:
            acc = np.linalg.solve(M, F)
        return np.concatenate([qd, acc])

    return f


def _buffered(function, inputs, outputs):
    """``call(*arrays)``: ``function`` evaluated into ``outputs`` with the ``None`` slots of ``inputs`` set to ``arrays``."""
    buffer, evaluate = function.buffer()
    for i, value in enumerate(inputs):
        if value is not None:
            buffer.set_arg(i, memoryview(value))
    for i, value in enumerate(outputs):
        buffer.set_res(i, memoryview(value))
    free = [i for i, value in enumerate(inputs) if value is None]

    def call(*arrays, _kept=(inputs, outputs)):  # the buffer holds their addresses: they live as long as it
        for i, value in zip(free, arrays):
            buffer.set_arg(i, memoryview(value))
        evaluate()

    return call


def initial_accelerations(system: TimeDomainSystem, q: np.ndarray, qd: np.ndarray, backend: str | None = None, tau: float = 0.0,
                          fuselage: str = "free") -> np.ndarray:
    """Consistent ``Y'' = M^-1 F`` at ``tau`` (a numeric solve); with the fuselage locked its accelerations are zero."""
    return explicit_rhs(system, backend, fuselage)(tau, np.concatenate([q, qd]))[q.size :]
