"""The nonlinear rotating-frame equations: one source of truth with the linear model.

The nonlinear model (full elastomer law on each blade, full kinematics),
linearised and transformed to multiblade coordinates by the same machinery as
the linear model (``rotor_fuselage.multiblade_projection``), must give the
linear model's ``M, C, K`` with the elastomer's tangent damping in place of
``cstar``: the spring's quadratic energy gives ``khat``, absorbed in
``omega1`` by the Rayleigh quotient, and the tangents of the hysteretic and
Coulomb elements are ``hhat`` and ``fhat/epshat`` (``tanh(x) ~ x``).
"""

import pytest
import sympy as sp

from groundres.derive import blade, modal, nonlinear
from groundres.runtime import contract
from groundres.derive import rotor_fuselage as rf

N = 4


def _same(a, b):
    return sp.simplify(sp.Matrix(a) - sp.Matrix(b)) == sp.zeros(*sp.Matrix(a).shape)


@pytest.mark.parametrize("kinematics", ["nonlinear", "linear"])
def test_linearised_nonlinear_model_in_multiblade_coordinates_is_the_linear_model(kinematics):
    M, C, K, others = rf.multiblade_projection(rf.rotating_frame_equations(N, "nonlinear", kinematics))
    tangent = {rf.cstar: rf.hhat + rf.fhat / rf.epshat}
    M_lin, C_lin, K_lin, _ = rf.multiblade_equations(N)
    for derived, target in zip((M, C, K), (M_lin, C_lin, K_lin)):
        assert _same(derived, target.subs(tangent))
    assert all(sp.simplify(c) == 0 for c in others)
    # the spring's higher orders drop out of the linear equations
    assert not (M.free_symbols | C.free_symbols | K.free_symbols) & {blade.alpha3, blade.alpha5, blade.alpha7}


def test_linear_elastomer_with_linear_kinematics_is_the_linear_model_and_the_default_is_unchanged():
    M, C, K, _ = rf.multiblade_projection(rf.rotating_frame_equations(N, "linear", "linear"))
    for derived, target in zip((M, C, K), rf.multiblade_equations(N)[:3]):
        assert _same(derived, target)
    default, explicit = rf.rotating_frame_equations(N), rf.rotating_frame_equations(N, "linear", "nonlinear")
    assert all(sp.expand(a - b) == 0 for a, b in zip(default.equations, explicit.equations))


@pytest.mark.parametrize("k", [0, 2])
def test_nonlinear_blade_equation_has_the_full_law_of_its_own_elastomer_and_the_kinematic_terms(k):
    eqs = rf.rotating_frame_equations(N, "nonlinear", "nonlinear")
    z = eqs.coordinates[k]
    own = rf.blade_parameters(k)
    Psi1, a3, a5, a7, fhat, hhat = (own[name] for name in ("Psi1", "alpha3", "alpha5", "alpha7", "fhat", "hhat"))
    equation = eqs.equations[k]
    delta_rate = Psi1 * z.diff(rf.tau)
    # spring: d/dz of 1/2 khat_k D^2 - 1/4 alpha3_k D^4 + ... with D = Psi1_k z_k, khat_k absorbed in omega1_k
    spring = -a3 * Psi1**4 * z**3 + a5 * Psi1**6 * z**5 - a7 * Psi1**8 * z**7
    coulomb = fhat * Psi1 * sp.tanh(delta_rate / rf.epshat)
    hysteretic = hhat * Psi1 * delta_rate
    rest = sp.expand(equation - spring - coulomb - hysteretic)
    assert not rest.has(a3, a5, a7, fhat, hhat, sp.tanh)
    assert modal.blade_symbol(eqs.modal.symbol(modal.S**2), k) in rest.free_symbols  # foreshortening (Coriolis) terms kept
    # no other blade's elastomer or mode acts on this blade's equation
    others = {s for j in range(N) if j != k for s in rf.blade_parameters(j).values()}
    assert not rest.free_symbols & (others - {rf.blade_parameters(j)["Phi1"] for j in range(N)})


def test_linear_kinematics_keep_only_the_elastomer_nonlinearity():
    eqs = rf.rotating_frame_equations(N, "nonlinear", "linear")
    law = {rf.blade_parameters(k)[name]: 0 for k in range(N) for name in ("alpha3", "alpha5", "alpha7", "fhat")}
    for e in eqs.equations:
        without_elastomer = e.subs(law)
        assert sp.expand(without_elastomer - rf.linearize(without_elastomer, eqs.coordinates)) == 0
    assert eqs.equations[0].has(sp.tanh) and rf.blade_parameters(0)["alpha7"] in eqs.equations[0].free_symbols


def test_mass_matrix_is_symmetric_and_rebuilds_the_equations():
    M, F, rotating = nonlinear.mass_and_forcing(N, "nonlinear", "nonlinear")
    assert sp.simplify(M - M.T) == sp.zeros(N + 2, N + 2)
    q, qd, qdd = nonlinear.state_symbols(N)
    for i, e in enumerate(rotating.equations):
        plain = nonlinear._to_plain(e, rotating.coordinates, q, qd, qdd)
        assert sp.expand(plain - (M[i, :] * qdd)[0] + F[i]) == 0
    # the blades' rows carry tau (they rotate), the fuselage's inertia does not depend on it alone
    assert M[0, N].has(rf.tau) and not M[N, N].has(rf.tau)


def test_the_parameter_vector_holds_the_shared_scalars_then_every_blade_its_own():
    layout = nonlinear.parameter_layout(N)
    J = [str(j) for j in nonlinear.modal_integral_symbols(N)]
    per_blade = [f"{name}_{k}" for name in contract.TIME_BLADE_PARAMETERS for k in range(N)]
    integrals = [j.replace("J[", f"J_{k}[", 1) for k in range(N) for j in J]
    assert layout["p"] == list(contract.TIME_SHARED_PARAMETERS) + per_blade + integrals
    assert layout["modal_integrals"] == J
    # every symbol of every variant's equations is an entry of p (or the time)
    for elastomer, kinematics in nonlinear.VARIANTS:
        M, F, _ = nonlinear.mass_and_forcing(N, elastomer, kinematics)
        q, qd, _ = nonlinear.state_symbols(N)
        assert {str(s) for s in (M.free_symbols | F.free_symbols) - set(q) - set(qd)} <= set(layout["p"]) | {"tau"}


def test_every_variant_uses_the_same_modal_integrals_in_registry_order():
    J = nonlinear.modal_integral_symbols(N)
    f = nonlinear.modal_integrand_function(N)
    assert f.size1_out(0) == len(J)
    assert f.name_in() == ["xi", "phi", "dphi", "ddphi", "S"]
    # phi^2 integrates to the mass normalisation: its integrand is phi^2
    assert float(f(0.3, 2.0, 0.0, 0.0, 0.0)[J.index(sp.Symbol("J[phi**2]", real=True))]) == pytest.approx(4.0)


def test_the_jacobi_integral_of_the_linear_kinematics_is_quadratic_in_the_blades():
    h = nonlinear.jacobi_integral(N, "linear", "linear")
    q, qd, _ = nonlinear.state_symbols(N)
    eps = sp.Symbol("eps")
    scaled = sp.expand(h.subs({s: eps * s for s in list(q) + list(qd)}))
    assert sp.Poly(scaled, eps).degree() == 2
