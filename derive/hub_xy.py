"""The support ``hub_xy``: the hub translating in x and y on springs and dampers.

Dimensional (SI), time over ``1/Omega`` (``tau = Omega t``, ``' = d/dtau``),
every energy over ``Omega^2`` so that Lagrange's equations in ``tau`` are the
dimensional ones over ``Omega^2``:

- hub displacement ``(x, y)`` (m) in the fixed frame, ``x`` forward, ``y``
  to the side (the rotor turns from ``x`` towards ``y``);
- kinetic energy of the fuselage's own masses (the blades' masses enter
  through their own kinetic energy) ``1/2 (M_x x'^2 + M_y y'^2)``;
- springs ``(K_x x^2 + K_y y^2)/(2 Omega^2)``;
- dissipation ``1/2 (C_x xdot^2 + C_y ydot^2)`` over ``Omega^3``:
  ``(C_x x'^2 + C_y y'^2)/(2 Omega)`` (``R`` enters Lagrange's equations as
  ``dR/dq'``, which is then ``C_x x'/Omega = C_x xdot/Omega^2``).
"""

import sympy as sp

from .blade import tau

Omega = sp.Symbol("Omega", positive=True)
M_x, M_y, K_x, K_y = sp.symbols("M_x M_y K_x K_y", positive=True)
C_x, C_y = sp.symbols("C_x C_y", nonnegative=True)

mu_x, mu_y, kappa_x, kappa_y = sp.symbols("mu_x mu_y kappa_x kappa_y", positive=True)
gamma_x, gamma_y = sp.symbols("gamma_x gamma_y", nonnegative=True)

x, y = sp.Function("x")(tau), sp.Function("y")(tau)

#: The support's coordinates, in the order of the equations (after the blades').
COORDINATES = (x, y)


def hub_position():
    """Hub displacement in the rotor plane, fixed axes: ``(x, y)``."""
    return (x, y)


def energies():
    """``(T, V, R)`` of the support over ``Omega^2`` (``R`` over ``Omega^3``), see the module docstring."""
    T = (M_x * x.diff(tau) ** 2 + M_y * y.diff(tau) ** 2) / 2
    V = (K_x * x**2 + K_y * y**2) / (2 * Omega**2)
    R = (C_x * x.diff(tau) ** 2 + C_y * y.diff(tau) ** 2) / (2 * Omega)
    return T, V, R


def nondimensional_energies():
    """``(T, V, R)`` of the support over ``m Omega^2 L^3`` in ``x/L``, ``y/L`` (the bearingless rotor's; module docstring)."""
    T = (mu_x * x.diff(tau) ** 2 + mu_y * y.diff(tau) ** 2) / 2
    V = (kappa_x * x**2 + kappa_y * y**2) / 2
    R = (gamma_x * x.diff(tau) ** 2 + gamma_y * y.diff(tau) ** 2) / 2
    return T, V, R
