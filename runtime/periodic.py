"""The linear periodic system of the rotor/fuselage in the rotating frame: ``x' = A(tau) x``.

The generated time-domain equations (``derive/nonlinear.py``) of the ``N``
blades, each in its rotating frame, and of fuselage pitch and roll, with the
linear elastomer law at the reference amplitude ``X`` (each blade ``k``:
``K_eq = s_k K'(X)``, ``C_eq = d_k K''(X)/omega_e,k``, its own mode: the
operating point of ``timedomain.system``) and linear kinematics::

    M(tau) Y'' = F(tau, Y, Y'),   Y = (z_0 .. z_{N-1}, theta_y, theta_x),

nondimensional, ``tau = Omega t``. ``F`` is linear in ``Y`` and ``Y'`` (the
linear law and kinematics), so its Jacobians ``dF/dY``, ``dF/dY'`` (CasADi's
automatic differentiation of the generated forcing, exact) give it whole::

    x = (Y, Y'),   A(tau) = [[0, I], [M^-1 dF/dY, M^-1 dF/dY']].

``A`` is ``2 pi``-periodic in ``tau`` (one revolution): blade ``k`` sits at
``psi_k = tau + 2 pi k/N``. With dissimilar blades no multiblade
transformation makes it constant (``floquet`` analyses it); with identical
blades it is the multiblade eigenanalysis' system (``eigen``), written in the
rotating frame.

The articulated rotor (``parameters.ArticulatedModel``) has its own generated
rotating-frame equations on each support (``derive/articulated.py``,
``contract.articulated_time_function``)::

    M(tau, Y) Y'' = F(tau, Y, Y'),   Y = (z_0 .. z_{N-1}, x, y) or (z_0 .. z_{N-1}, theta_y, theta_x),

the lag angles (rad) and the hub's displacement (m) or the fuselage's angles (rad), SI equations over
``Omega^2`` in ``tau``, nonlinear in the lag angles; blade ``k`` has its own
lag spring ``s_k k_lag`` and damper ``d_k c_lag`` (``articulated.time_parameters``; the operating point is
the time domain's, ``timedomain.articulated_system``).
Rest (``Y = Y' = 0``) is an equilibrium (``F(tau, 0, 0) = 0``: the blades'
centrifugal forces on the hub cancel), so the linearisation there is the same
``A(tau)``, the Jacobians and ``M`` evaluated at rest (the term
``(dM/dY dY) Y''`` vanishes with ``Y'' = 0``). :func:`state_matrix_function`
takes the functions of whichever configuration its set of generated code holds.
"""

from functools import lru_cache

import casadi as ca
import numpy as np

from . import generated
from .contract import articulated_time_function, configuration, time_function
from .parameters import ArticulatedModel, BearinglessHubModel, Model
from .timedomain.articulated_system import ArticulatedSystem, articulated_system
from .timedomain.options import RunOptions
from .timedomain.system import TimeDomainSystem, system_at

#: The variant of the generated equations: the linear law and linear kinematics.
LINEAR = RunOptions(elastomer="linear", kinematics="linear")


def periodic_system(model: Model | BearinglessHubModel | ArticulatedModel, rpm: float) -> TimeDomainSystem | ArticulatedSystem:
    """The operating point of the linear periodic system at ``rpm`` (each blade's own parameters, the packed ``p``).

    Parameters
    ----------
    model : Model, BearinglessHubModel or ArticulatedModel
        Its per-blade factors give each blade's elastomer (the bearingless
        rotor) or lag spring and damper (the articulated one).
    rpm : float
        One rotor speed, within the time domain's ``constants.RPM_RANGE``.

    Returns
    -------
    TimeDomainSystem or ArticulatedSystem
        ``timedomain.system_at`` with the linear law and linear kinematics;
        for an ``ArticulatedModel`` the time domain's operating point
        (``timedomain.articulated_system``). Either's ``equations.code`` is
        its set of generated code.
    """
    if isinstance(model, ArticulatedModel):
        return articulated_system(model, rpm)
    return system_at(model, rpm, LINEAR)


def _time_functions(code):
    """The generated mass matrix and forcing of the set ``code``: the articulated rotor's, or the seed's linear variant."""
    rotor, support = configuration(code.settings)
    if rotor == "articulated":
        names = [articulated_time_function(part, support) for part in ("mass", "forcing")]
    else:
        names = [time_function(LINEAR.elastomer, LINEAR.kinematics, part) for part in ("mass", "forcing")]
    return [code.load(name, "casadi") for name in names]


@lru_cache(maxsize=None)
def state_matrix_function(code: generated.GeneratedCode) -> ca.Function:
    """``A(tau, p)``, the ``2 (N + 2)``-square state matrix of the set ``code`` (module docstring), as an SX function.

    The equations are those of the configuration of ``code`` (its settings'
    ``rotor``, ``support``): the seed's linear law and linear kinematics, or
    the articulated rotor's, linearised at rest.

    Parameters
    ----------
    code : generated.GeneratedCode

    Returns
    -------
    casadi.Function
        ``state_matrix(tau, p) -> A``, from the serialized generated mass
        matrix and forcing (SX, so that ``dF/dY`` and ``dF/dY'`` are
        expressions and ``A`` can enter an integrator's right-hand side).
    """
    mass, forcing = _time_functions(code)
    n = mass.size1_out(0)
    tau, p = ca.SX.sym("tau"), ca.SX.sym("p", mass.size1_in(2))
    q, qd = ca.SX.sym("q", n), ca.SX.sym("qd", n)
    F = forcing(tau, q, qd, p)
    state = ca.vertcat(q, qd)
    # at rest: the seed's F is linear in the state (the Jacobians do not depend on it), the articulated one's is not
    stiffness, damping = (ca.substitute(ca.jacobian(F, y), state, ca.DM.zeros(2 * n)) for y in (q, qd))
    M = ca.substitute(mass(tau, q, p), q, ca.DM.zeros(n))
    bottom = ca.solve(M, ca.horzcat(stiffness, damping))
    A = ca.vertcat(ca.horzcat(ca.SX.zeros(n, n), ca.SX.eye(n)), bottom)
    return ca.Function("periodic_state_matrix", [tau, p], [A], ["tau", "p"], ["A"])


def state_matrix(system: TimeDomainSystem, tau) -> np.ndarray:
    """``A(tau)`` of ``system`` (a :func:`periodic_system`) at the times ``tau``.

    Parameters
    ----------
    system : TimeDomainSystem or ArticulatedSystem
        The linear law and linear kinematics (``periodic_system``), or the
        articulated rotor's system.
    tau : float or array_like
        Nondimensional times ``Omega t``.

    Returns
    -------
    numpy.ndarray
        ``(..., 2 (N + 2), 2 (N + 2))`` over the shape of ``tau``, acting on
        ``x = (Y, Y')``; per rev.
    """
    if isinstance(system, TimeDomainSystem) and (system.elastomer, system.kinematics) != (LINEAR.elastomer, LINEAR.kinematics):
        raise ValueError("the state matrix is that of the linear law and linear kinematics (periodic_system)")
    f = state_matrix_function(system.equations.code)
    tau = np.asarray(tau, dtype=float)
    out = np.array([f(t, system.p).full() for t in tau.ravel()])
    return out.reshape(tau.shape + out.shape[1:])
