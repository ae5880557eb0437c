"""The bearingless rotor on the translating hub, derived from its energies, against the seed's pitch/roll support.

The seed's fuselage moves the hub in the rotor plane only, by ``(x, y) = xi_h (theta_y, -theta_x)``
(over ``L``; spec section 3): the same rotor on a hub whose masses, springs and dampers are the
fuselage's own over ``xi_h^2`` has the seed's equations in those coordinates,
``M_seed = T^T M_hub T`` with ``T = diag(1, 1, xi_h, -xi_h)`` (the angles' rows are ``xi_h``
times the hub's).
"""

import pytest
import sympy as sp

from groundres.derive import hub_xy as h
from groundres.derive import rotor_fuselage as rf


@pytest.mark.parametrize("N", [3, 4])
def test_on_the_translating_hub_they_are_the_seeds_with_the_hub_moved_by_the_angles(N):
    seed = rf.multiblade_equations(N)
    M, C, K, others = rf.multiblade_equations(N, "hub_xy")
    own = {"x": rf.I_y - N * rf.xi_h**2, "y": rf.I_x - N * rf.xi_h**2}
    hub = {h.mu_x: own["x"] / rf.xi_h**2, h.mu_y: own["y"] / rf.xi_h**2, h.kappa_x: rf.K_y / rf.xi_h**2,
           h.kappa_y: rf.K_x / rf.xi_h**2, h.gamma_x: rf.C_y / rf.xi_h**2, h.gamma_y: rf.C_x / rf.xi_h**2}
    T = sp.diag(1, 1, rf.xi_h, -rf.xi_h)
    for on_angles, on_hub in zip(seed[:3], (M, C, K)):
        assert sp.simplify(on_angles - T.T * on_hub.xreplace(hub) * T) == sp.zeros(4, 4)
    assert all(sp.simplify(o) == 0 for o in others)
