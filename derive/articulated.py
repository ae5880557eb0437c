"""The articulated rotor: rigid blades on lag hinges, here on the translating hub (``derive/hub_xy.py``).

Blade ``k`` at azimuth ``psi_k = tau + 2 pi k/N`` (``rotor_fuselage.azimuth``)
turns about its lag hinge at radius ``e`` by the lag angle ``zeta_k`` (rad,
positive in the direction of rotation, as the bearingless blade's ``v``). Its
element at distance ``rho`` outboard of the hinge sits at::

    r = h + e e_r(psi_k) + rho e_r(psi_k + zeta_k)

with ``h`` the hub's displacement and ``e_r`` the radial unit vector
(``blade.unit_vectors``). The kinetic energy ``1/2 int |dr/dtau|^2 dm`` is a
polynomial of degree 2 in ``rho``; its integrals over the blade are its mass
``m_b = int dm`` (kg), first moment ``S_b = int rho dm`` (kg m) and inertia
``I_b = int rho^2 dm`` (kg m^2) about the hinge. Lag spring and damper:
``k_lag zeta_k^2/(2 Omega^2)`` and ``c_lag zeta_k'^2/(2 Omega)`` (SI, the
scalings of ``derive/hub_xy.py``: energies over ``Omega^2``, time ``tau``).

Lagrange's equations, their linearisation and the multiblade transformation
are the bearingless rotor's (``rotor_fuselage``); the blade coordinates are
called ``z_k`` there, so that the fixed-frame coordinates are ``z_0, z_c1,
z_s1, ..., z_d`` of ``rotor_fuselage.multiblade_coordinates`` (here angles).
"""

from functools import lru_cache

import sympy as sp

from . import blade, hub_xy
from .blade import tau
from .modal import ModalIntegrals
from .rotor_fuselage import (
    RotatingFrameEquations,
    azimuth,
    coefficient_matrices,
    fixed_frame_equations,
    lag_coordinates,
    lagrange_equations,
    multiblade_projection,
)

m_b, S_b, I_b = sp.symbols("m_b S_b I_b", positive=True)
e = sp.Symbol("e", nonnegative=True)
k_lag, c_lag = sp.symbols("k_lag c_lag", nonnegative=True)
rho = sp.Symbol("rho", positive=True)


def kinetic_energy(zeta, psi, hub):
    """``1/2 int |dr/dtau|^2 dm`` of one blade in ``m_b, S_b, I_b`` (over ``Omega^2``); ``zeta``, ``psi``, ``hub`` depend on tau."""
    hinge = sp.Matrix(hub) + e * blade.unit_vectors(psi)[0]
    r = hinge + rho * blade.unit_vectors(psi + zeta)[0]
    r_tau = r.diff(tau)
    density = sp.Poly(sp.expand(r_tau.dot(r_tau) / 2), rho)
    moments = {0: m_b, 1: S_b, 2: I_b}
    return sp.expand(sum(coefficient * moments[power] for (power,), coefficient in density.terms()))


def hinge_energies(zeta):
    """``(V, R)`` of one blade's lag spring and damper (over ``Omega^2``, ``R`` over ``Omega^3``)."""
    return k_lag * zeta**2 / (2 * hub_xy.Omega**2), c_lag * zeta.diff(tau) ** 2 / (2 * hub_xy.Omega)


@lru_cache(maxsize=None)
def rotating_frame_equations(N):
    """Lagrange's equations of ``N`` articulated blades on the translating hub, coordinates ``(z_0 .. z_{N-1}, x, y)``.

    Each equation is the dimensional one (N m for a blade, N for the hub)
    over ``Omega^2``, in ``tau``; nonlinear (the linearisation is the
    multiblade step's).
    """
    if N < 3:
        raise ValueError(f"the number of blades N must be at least 3, got {N}")
    T, V, R = hub_xy.energies()
    zeta = lag_coordinates(N)
    for k, zeta_k in enumerate(zeta):
        T += kinetic_energy(zeta_k, azimuth(k, N), hub_xy.hub_position())
        spring, damper = hinge_energies(zeta_k)
        V += spring
        R += damper
    coordinates = (*zeta, *hub_xy.COORDINATES)
    equations = lagrange_equations(T, V, R, coordinates)
    return RotatingFrameEquations(N, coordinates, tuple(equations), ModalIntegrals(), energies=(T, V))


@lru_cache(maxsize=None)
def multiblade_equations(N):
    """``M X'' + C X' + K X = 0`` in ``X = (z_c, z_s, x, y)`` and the equation of the collective lag.

    Returns ``(M, C, K, others, collective)``: ``M, C, K, others`` as
    ``rotor_fuselage.multiblade_projection`` (``others`` all zero: the
    collective, differential and higher cyclic lag decouple from the hub),
    and ``collective = (M_0, C_0, K_0)``, the coefficients of ``z_0'', z_0',
    z_0`` in ``(1/N) sum_k EOM_k``: one blade on a fixed hub,
    ``I_b z'' + c_lag/Omega z' + (k_lag/Omega^2 + e S_b) z = 0``.
    """
    rotating = rotating_frame_equations(N)
    M, C, K, others = multiblade_projection(rotating)
    fixed, linear = fixed_frame_equations(rotating)
    collective = coefficient_matrices([sum(linear[:N]) / N], [fixed["z_0"]])
    return M, C, K, others, tuple(m[0, 0] for m in collective)
