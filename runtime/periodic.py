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
"""

from functools import lru_cache

import casadi as ca
import numpy as np

from . import generated
from .contract import time_function
from .parameters import Model
from .timedomain.options import RunOptions
from .timedomain.system import TimeDomainSystem, system_at

#: The variant of the generated equations: the linear law and linear kinematics.
LINEAR = RunOptions(elastomer="linear", kinematics="linear")


def periodic_system(model: Model, rpm: float) -> TimeDomainSystem:
    """The operating point of the linear periodic system at ``rpm`` (each blade's mode and law, the packed ``p``).

    Parameters
    ----------
    model : Model
        Its per-blade factors give each blade's elastomer.
    rpm : float
        One rotor speed, within the time domain's ``constants.RPM_RANGE``.

    Returns
    -------
    TimeDomainSystem
        ``timedomain.system_at`` with the linear law and linear kinematics.
    """
    return system_at(model, rpm, LINEAR)


@lru_cache(maxsize=None)
def state_matrix_function(code: generated.GeneratedCode) -> ca.Function:
    """``A(tau, p)``, the ``2 (N + 2)``-square state matrix of the set ``code`` (module docstring), as an SX function.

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
    mass, forcing = (code.load(time_function(LINEAR.elastomer, LINEAR.kinematics, part), "casadi") for part in ("mass", "forcing"))
    n = mass.size1_out(0)
    tau, p = ca.SX.sym("tau"), ca.SX.sym("p", mass.size1_in(2))
    q, qd = ca.SX.sym("q", n), ca.SX.sym("qd", n)
    F = forcing(tau, q, qd, p)
    state = ca.vertcat(q, qd)
    # the Jacobians do not depend on the state (F is linear in it); evaluated at rest all the same
    stiffness, damping = (ca.substitute(ca.jacobian(F, y), state, ca.DM.zeros(2 * n)) for y in (q, qd))
    M = ca.substitute(mass(tau, q, p), q, ca.DM.zeros(n))
    bottom = ca.solve(M, ca.horzcat(stiffness, damping))
    A = ca.vertcat(ca.horzcat(ca.SX.zeros(n, n), ca.SX.eye(n)), bottom)
    return ca.Function("periodic_state_matrix", [tau, p], [A], ["tau", "p"], ["A"])


def state_matrix(system: TimeDomainSystem, tau) -> np.ndarray:
    """``A(tau)`` of ``system`` (a :func:`periodic_system`) at the times ``tau``.

    Parameters
    ----------
    system : TimeDomainSystem
        The linear law and linear kinematics (``periodic_system``).
    tau : float or array_like
        Nondimensional times ``Omega t``.

    Returns
    -------
    numpy.ndarray
        ``(..., 2 (N + 2), 2 (N + 2))`` over the shape of ``tau``, acting on
        ``x = (Y, Y')``; per rev.
    """
    if (system.elastomer, system.kinematics) != (LINEAR.elastomer, LINEAR.kinematics):
        raise ValueError("the state matrix is that of the linear law and linear kinematics (periodic_system)")
    f = state_matrix_function(generated.shipped())
    tau = np.asarray(tau, dtype=float)
    out = np.array([f(t, system.p).full() for t in tau.ravel()])
    return out.reshape(tau.shape + out.shape[1:])
