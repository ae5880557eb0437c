"""The derived multiblade equations equal the four equations of spec section 3."""

import pytest
import sympy as sp

from groundres.derive import modal
from groundres.derive import rotor_fuselage as rf


def spec_matrices(N):
    """Spec section 3, X = (z_c, z_s, theta_y, theta_x), with p = xi_h int phi_1, Cbar = C* Psi_1^2."""
    p = rf.xi_h * rf.Phi1
    cbar = rf.cstar * rf.Psi1**2
    w2 = rf.omega1**2
    h = sp.Rational(N, 2)
    M = sp.Matrix([[1, 0, 0, -p], [0, 1, -p, 0], [0, -h * p, rf.I_y, 0], [-h * p, 0, 0, rf.I_x]])
    C = sp.Matrix([[cbar, 2, 0, 0], [-2, cbar, 0, 0], [0, 0, rf.C_y, 0], [0, 0, 0, rf.C_x]])
    K = sp.Matrix([[w2 - 1, cbar, 0, 0], [-cbar, w2 - 1, 0, 0], [0, 0, rf.K_y, 0], [0, 0, 0, rf.K_x]])
    return M, C, K


@pytest.mark.parametrize("N", [3, 4, 5])
def test_multiblade_equations_equal_the_spec(N):
    M, C, K, others = rf.multiblade_equations(N)
    for derived, target in zip((M, C, K), spec_matrices(N)):
        assert sp.simplify(derived - target) == sp.zeros(4, 4)
    # collective, differential and higher cyclic coordinates drop out of these four equations
    assert all(sp.simplify(c) == 0 for c in others)


def test_rotating_frame_equations_keep_the_kinematic_nonlinearities():
    """The full equations of one blade contain foreshortening terms (int S^2) that vanish on linearisation."""
    eqs = rf.rotating_frame_equations(4)
    S2 = modal.blade_symbol(eqs.modal.symbol(modal.S**2), 0)  # blade 0's own integral J_0[S**2]
    blade0 = eqs.equations[0]
    assert S2 in blade0.free_symbols
    assert S2 not in rf.linearize(blade0, eqs.coordinates).free_symbols


def test_fewer_than_three_blades_is_rejected():
    with pytest.raises(ValueError, match="at least 3"):
        rf.rotating_frame_equations(2)
