"""The support ``pitch_roll`` in SI, for the articulated rotor: the fuselage pitching and rolling about its c.g.

The bearingless rotor's pitch/roll support is nondimensional
(``derive/rotor_fuselage.py``, spec section 3); this is the same support for a
rotor described in SI (``derive/articulated.py``), with the scalings of
``derive/hub_xy.py`` (time ``tau = Omega t``, every energy over ``Omega^2``,
so that Lagrange's equations in ``tau`` are the dimensional ones over
``Omega^2``):

- fuselage angles ``theta_y`` (pitch) and ``theta_x`` (roll), rad, the
  coordinates of ``rotor_fuselage``; the hub, at height ``h`` (m) above the
  c.g., moves in the rotor plane by ``h (theta_y, -theta_x)`` (the rotor
  plane does not tilt; spec section 3);
- kinetic energy of the fuselage's own inertias about the c.g. (the blades'
  masses enter through their own kinetic energy)
  ``1/2 (I_pitch theta_y'^2 + I_roll theta_x'^2)`` (kg m^2);
- landing-gear springs ``(K_pitch theta_y^2 + K_roll theta_x^2)/(2 Omega^2)``
  (N m/rad) and dampers ``(C_pitch theta_y'^2 + C_roll theta_x'^2)/(2 Omega)``
  (N m s/rad).
"""

import sympy as sp

from .blade import tau
from .hub_xy import Omega
from .rotor_fuselage import theta_x, theta_y

h = sp.Symbol("h", positive=True)
I_pitch, I_roll, K_pitch, K_roll = sp.symbols("I_pitch I_roll K_pitch K_roll", positive=True)
C_pitch, C_roll = sp.symbols("C_pitch C_roll", nonnegative=True)

#: The support's coordinates, in the order of the equations (after the blades').
COORDINATES = (theta_y, theta_x)


def hub_position():
    """Hub displacement in the rotor plane, fixed axes: ``h (theta_y, -theta_x)`` (m)."""
    return (h * theta_y, -h * theta_x)


def energies():
    """``(T, V, R)`` of the support over ``Omega^2`` (``R`` over ``Omega^3``), see the module docstring."""
    T = (I_pitch * theta_y.diff(tau) ** 2 + I_roll * theta_x.diff(tau) ** 2) / 2
    V = (K_pitch * theta_y**2 + K_roll * theta_x**2) / (2 * Omega**2)
    R = (C_pitch * theta_y.diff(tau) ** 2 + C_roll * theta_x.diff(tau) ** 2) / (2 * Omega)
    return T, V, R
