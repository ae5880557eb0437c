"""The finite-element blade against exact beam results, a boundary-value solution and the cantilever basis."""

import re

import numpy as np
import pytest
from scipy.integrate import solve_bvp
from scipy.linalg import eigh
from scipy.optimize import brentq

from groundres.runtime import blade_fe, blade_modes
from groundres.runtime.blade_modes import rotating_modes
from groundres.runtime.eigen import linear_system
from groundres.runtime.elastomer import equivalent_elastomer
from groundres.runtime.errors import ValidationError
from groundres.runtime.generated import manifest
from groundres.runtime.operating_point import blade_alpha, stiffness_ratio
from groundres.runtime.parameters import Model
from groundres.runtime.isolated_lag import isolated_blade
from groundres.runtime.optimize import optimize_design
from groundres.runtime.sensitivity import EigenvalueChain
from groundres.runtime.studies import basis_convergence, convergence_in_modes
from groundres.runtime.timedomain.system import modal_integrals, mode_integrals, time_domain_system

MODEL = Model()
XI1, XI2 = MODEL.xi1, MODEL.xi2


@pytest.fixture(scope="module")
def nominal():
    """``(alpha, khat)`` at the nominal 32.8 rad/s (313.2 rpm), the elastomer at K'(X) of the default amplitude."""
    Omega = MODEL.omega_nominal_rad_s
    k_eq, _ = equivalent_elastomer(MODEL)
    return float(blade_alpha(MODEL, Omega)), float(stiffness_ratio(MODEL, k_eq, Omega))


def boundary_value_mode(alpha, khat, xi1, xi2, guess):
    """The first mode of the rotating beam's differential equation by collocation (``scipy.integrate.solve_bvp``).

    ``alpha phi'''' - (1/2 (1 - xi^2) phi')' - phi = omega^2 phi`` on the three
    segments between ``0, xi1, xi2, 1``; ``phi = phi' = 0`` at the root,
    ``phi'' = phi''' = 0`` at the tip; ``phi``, ``phi'`` continuous; the
    elastomer's point force ``khat Delta`` at ``xi1`` and ``-khat Delta`` at
    ``xi2`` and its point moment ``-khat Delta (xi2 - xi1)`` at ``xi2`` as jumps
    of ``alpha phi'''`` and ``alpha phi''`` (the weak form's point terms);
    ``int phi^2 = 1`` through a fifth state. Started from ``guess`` (modes).
    Returns ``(omega_1, Psi_1, phi_1(1))``.
    """
    starts, lengths = np.array([0, xi1, xi2]), np.array([xi1, xi2 - xi1, 1 - xi2])

    def rhs(t, y, p):
        out = np.empty_like(y)
        for k in range(3):
            x = starts[k] + lengths[k] * t
            phi, d1, d2, d3, _ = y[5 * k: 5 * k + 5]
            d4 = (0.5 * (1 - x**2) * d2 - x * d1 + (1 + p[0]) * phi) / alpha
            out[5 * k: 5 * k + 5] = lengths[k] * np.array([d1, d2, d3, d4, phi**2])
        return out

    def deformation(end):
        return end[5] - (xi2 - xi1) * end[6] - end[0]

    def bc(ya, yb, p):
        a, b = ya.reshape(3, 5), yb.reshape(3, 5)
        jump = khat * deformation(yb) / alpha
        return np.array([
            a[0, 0], a[0, 1], a[0, 4],
            *(a[1, :3] - b[0, :3]), a[1, 3] - b[0, 3] - jump, a[1, 4] - b[0, 4],
            *(a[2, :2] - b[1, :2]), a[2, 2] - b[1, 2] + jump * (xi2 - xi1), a[2, 3] - b[1, 3] + jump, a[2, 4] - b[1, 4],
            b[2, 2], b[2, 3], b[2, 4] - 1,
        ])

    t = np.linspace(0, 1, 41)
    y = np.zeros((15, t.size))
    for k in range(3):
        x = starts[k] + lengths[k] * t
        phi, d1, d2 = (values[:, 0] for values in guess.values(x))
        y[5 * k: 5 * k + 4] = phi, d1, d2, np.gradient(d2, x)
    solution = solve_bvp(rhs, bc, t, y, p=[guess.omega[0] ** 2], tol=1e-8, max_nodes=20000)
    assert solution.success, solution.message
    return float(np.sqrt(solution.p[0])), float(deformation(solution.sol(1.0))), float(solution.sol(1.0)[10])


def cantilever_roots(count):
    return np.array([brentq(lambda b: np.cos(b) * np.cosh(b) + 1, (j - 0.5) * np.pi - 1, (j - 0.5) * np.pi + 1)
                     for j in range(1, count + 1)])


def test_mesh_has_nodes_at_the_stations_and_elements_in_proportion():
    mesh = blade_fe.mesh(np.array([0.1, 0.013, 0.3]), np.array([0.25, 0.35, 0.31]), 20)
    rows = np.arange(3)
    assert np.array_equal(mesh.nodes[rows, mesh.elastomer_node], [0.1, 0.013, 0.3])
    assert np.array_equal(mesh.nodes[rows, mesh.attachment_node], [0.25, 0.35, 0.31])
    assert np.all(np.diff(mesh.nodes, axis=-1) > 0) and np.all(mesh.nodes[:, [0, -1]] == [0, 1])
    counts = blade_fe.element_counts([0.1, 0.013, 0.3], [0.25, 0.35, 0.31], 20)
    assert counts.tolist() == [[2, 3, 15], [1, 6, 13], [6, 1, 13]]
    assert blade_fe.element_counts(0.1, 0.25, 3).tolist() == [1, 1, 1]


def test_non_rotating_blade_has_the_exact_cantilever_frequencies():
    """Bending alone: omega_j = beta_j^2 sqrt(alpha), cos(beta) cosh(beta) = -1 (the rotation terms subtracted)."""
    stiff, plain = (blade_fe.matrices(alpha, 0.0, XI1, XI2, 40) for alpha in (1.0, 0.0))
    omega = np.sqrt(eigh(stiff.K - plain.K, stiff.M, eigvals_only=True)[:4])
    exact = cantilever_roots(4) ** 2
    assert omega == pytest.approx(exact, rel=1e-5)
    assert abs(omega[0] / exact[0] - 1) < 1e-8


def test_rotating_blade_without_elastomer_equals_the_converged_cantilever_basis():
    """khat = 0: no point loads, and 16 cantilever functions converge (like n^-5); both bases bound omega from above."""
    fe = rotating_modes(0.0301, 0.0, XI1, XI2, 80, basis="fe")
    ritz = rotating_modes(0.0301, 0.0, XI1, XI2, 16)
    assert fe.omega[:3] == pytest.approx(ritz.omega[:3], rel=1e-6)
    assert fe.Phi[0] == pytest.approx(ritz.Phi[0], rel=1e-6)
    omega_ref, _, _ = boundary_value_mode(0.0301, 0.0, XI1, XI2, fe)
    assert omega_ref < fe.omega[0] < ritz.omega[0] < omega_ref * (1 + 1e-6)
    assert fe.omega[0] == pytest.approx(omega_ref, rel=1e-8)


def test_first_mode_converges_to_the_boundary_value_solution(nominal):
    """At 313.2 rpm with K'(X): Psi_1 to 1e-4 with 40 elements (far better, in fact), at the h^4 rate; Richardson agrees."""
    alpha, khat = nominal
    runs = {E: rotating_modes(alpha, khat, XI1, XI2, E, basis="fe") for E in (20, 40, 80)}
    omega_ref, Psi_ref, _ = boundary_value_mode(alpha, khat, XI1, XI2, runs[20])
    Psi = np.array([runs[E].Psi[0] for E in runs])
    omega = np.array([runs[E].omega[0] for E in runs])
    assert abs(Psi[1] / Psi_ref - 1) < 1e-4 and abs(omega[1] / omega_ref - 1) < 1e-4  # 40 elements
    assert abs(Psi[1] / Psi_ref - 1) < 1e-6
    order = np.log2(np.abs(np.diff(Psi)[0] / np.diff(Psi)[1]))
    assert 3.8 < order < 4.2
    richardson = Psi[-1] + (Psi[-1] - Psi[-2]) / (2**order - 1)
    assert richardson == pytest.approx(Psi_ref, rel=1e-9)
    assert np.all(np.diff(omega) < 0) and omega[-1] > omega_ref  # a conforming Ritz method: bounds from above


def test_cantilever_basis_approaches_the_finite_element_values(nominal):
    """The published basis converges slowly (like 1/n) towards the finite-element mode: omega_1 and Psi_1 for n = 4 .. 16."""
    alpha, khat = nominal
    fe = rotating_modes(alpha, khat, XI1, XI2, 40, basis="fe")
    n = np.arange(4, 17, 2)
    ritz = [rotating_modes(alpha, khat, XI1, XI2, int(k)) for k in n]
    omega_error = np.array([r.omega[0] - fe.omega[0] for r in ritz])
    Psi_error = np.array([abs(r.Psi[0] - fe.Psi[0]) for r in ritz])
    assert np.all(omega_error > 0) and np.all(np.diff(omega_error) < 0)
    assert np.all(np.diff(Psi_error) < 0)
    assert Psi_error[-1] / abs(fe.Psi[0]) > 0.05  # still 8 % off with 16 functions


def test_modes_are_mass_normalised_signed_and_carry_their_deformation(nominal):
    """Independent routes through the shape: int phi^2 = 1 and int phi = Phi by quadrature, Delta from the values at xi1, xi2."""
    alpha, khat = nominal
    modes = rotating_modes(alpha, khat, XI1, XI2, 20, basis="fe")
    assert modes.omega.shape == (blade_modes.FE_MODES_KEPT,) and modes.vectors.shape == (42, blade_modes.FE_MODES_KEPT)
    x, w = blade_fe.span_quadrature(modes.nodes)
    phi, _, _ = modes.values(x)
    assert phi.T @ (w[:, None] * phi) == pytest.approx(np.eye(phi.shape[1]), abs=1e-12)
    assert w @ phi == pytest.approx(modes.Phi, rel=1e-12) and modes.Phi[0] > 0
    (at1, at2), (_, slope2), _ = modes.values([XI1, XI2])
    assert at2 - (XI2 - XI1) * slope2 - at1 == pytest.approx(modes.Psi, rel=1e-12)
    tip, _, _ = modes.values(1.0)
    assert tip == pytest.approx(modes.vectors[-2], rel=1e-14)


def test_foreshortening_is_the_integral_of_the_slope_squared(nominal):
    """S(xi) = int_0^xi phi'^2 from the element polynomials G, against Gauss quadrature of phi'^2 from the values.

    ``phi'^2`` is a quartic on each element: 3-point Gauss on each piece of
    ``[0, xi]`` between nodes is exact.
    """
    alpha, khat = nominal
    modes = rotating_modes(alpha, khat, XI1, XI2, 12, basis="fe")
    mode = modes.vectors[:, 0]
    points = np.array([0.0, 0.05, XI1, 0.2, XI2, 0.6, 1.0])
    g, wg = np.polynomial.legendre.leggauss(3)
    expected = []
    for p in points:
        ends = np.concatenate([modes.nodes[modes.nodes < p], [p]])
        a, b = ends[:-1, None], ends[1:, None]
        x = a + (b - a) * (g + 1) / 2
        _, slope, _ = blade_fe.mode_values(modes.nodes, mode, x)
        expected.append(np.sum((b - a) / 2 * wg * slope**2))
    assert blade_fe.foreshortening(modes.nodes, mode, points) == pytest.approx(expected, rel=1e-13, abs=1e-16)


def test_modal_integrals_of_the_finite_element_mode_equal_the_cantilever_ones_where_those_converge():
    """khat = 0 (a smooth mode): the time domain's J from the finite-element samples against system.modal_integrals.

    The cantilever basis' J approach the finite-element ones as n grows
    (8, 12, 16), and those agree between 40 and 80 elements.
    """
    def fe_integrals(elements):
        return mode_integrals(rotating_modes(0.0301, 0.0, XI1, XI2, elements, basis="fe"))

    J = fe_integrals(80)
    assert fe_integrals(40) == pytest.approx(J, rel=1e-6)
    errors = [np.abs(modal_integrals(rotating_modes(0.0301, 0.0, XI1, XI2, n).vectors[:, 0]) / J - 1).max() for n in (8, 12, 16)]
    assert np.all(np.diff(errors) < 0) and errors[-1] < 1e-5


@pytest.mark.parametrize("rpm", [None, 450.0])
def test_the_isolated_lag_and_the_time_domain_take_the_finite_element_mode(rpm):
    """With K1 (the small-amplitude elastomer): omega_1, Psi_1 and the tip deflection against the boundary-value solution.

    The cantilever basis (8 functions) is 29 % off in Psi_1 at the nominal
    speed; the finite-element model is within 1e-6 with 40 elements (4e-7 at
    450 rpm, its discretisation error: 2.5e-8 with 80).
    """
    model = Model(blade_basis="fe", elements=40)
    blade = isolated_blade(model, rpm)
    guess = rotating_modes(blade.alpha, blade.khat, XI1, XI2, 20, basis="fe")
    omega_ref, Psi_ref, tip_ref = boundary_value_mode(blade.alpha, blade.khat, XI1, XI2, guess)
    assert (blade.omega[0], blade.Psi[0], blade.tip[0]) == pytest.approx((omega_ref, Psi_ref, tip_ref), rel=1e-6)
    assert abs(isolated_blade(MODEL, rpm).Psi[0] / Psi_ref - 1) > 0.1
    if rpm is not None:
        system = time_domain_system(model, rpm)
        assert system.omega1 == pytest.approx(omega_ref, rel=1e-6) and system.Psi1 == pytest.approx(Psi_ref, rel=1e-6)


def test_modes_are_vectorized_over_operating_points_and_chunks(monkeypatch, nominal):
    alpha, khat = nominal
    xi1 = np.array([[0.05], [0.1], [0.15]])
    alphas = alpha * np.array([0.5, 1.0, 2.0, 4.0])
    stacked = rotating_modes(alphas, khat, xi1, XI2, 15, basis="fe")
    assert stacked.omega.shape == (3, 4, 8) and stacked.nodes.shape == (3, 4, 16)
    monkeypatch.setattr(blade_modes, "FE_CHUNK_ENTRIES", 1)  # one point per chunk
    for i in range(3):
        for j in range(4):
            one = rotating_modes(alphas[j], khat, float(xi1[i, 0]), XI2, 15, basis="fe")
            assert one.omega == pytest.approx(stacked.omega[i, j], rel=1e-12)
            assert one.Psi == pytest.approx(stacked.Psi[i, j], rel=1e-10)
            assert np.array_equal(one.nodes, stacked.nodes[i, j])


def test_the_eigenanalysis_uses_the_basis_of_the_model(nominal):
    alpha, khat = nominal
    rpm = MODEL.omega_nominal_rad_s * 60 / (2 * np.pi)
    fe = linear_system(MODEL.replace(blade_basis="fe", elements=24), rpm)
    published = linear_system(MODEL, rpm)
    direct = rotating_modes(alpha, khat, XI1, XI2, 24, basis="fe")
    assert (fe.omega1, fe.Psi1, fe.Phi1) == pytest.approx((direct.omega[0], direct.Psi[0], direct.Phi[0]), rel=1e-12)
    assert published.Psi1 == pytest.approx(rotating_modes(alpha, khat, XI1, XI2, MODEL.modes).Psi[0], rel=1e-14)


@pytest.mark.parametrize("call, message", [
    (lambda: rotating_modes(0.03, 27.0, XI1, XI2, 2, basis="fe"), "elements must be an integer with 3 <= elements <= 200, got 2"),
    (lambda: rotating_modes(0.03, 27.0, XI1, XI2, 201, basis="fe"), "elements must be an integer with 3 <= elements <= 200"),
    (lambda: rotating_modes(0.03, 27.0, XI1, XI2, 8, basis="ritz"), "blade_basis must be one of cantilever, fe, got 'ritz'"),
    (lambda: Model(blade_basis="FE"), "blade_basis must be one of cantilever, fe, got 'FE'"),
    (lambda: Model(elements=1), "elements must satisfy 3 <= elements <= 200, got 1"),
    (lambda: Model(blade_basis="fe", elements=0), "elements must satisfy 3 <= elements <= 200, got 0"),
    (lambda: Model(blade_basis="fe", elements=-20), "elements must satisfy 3 <= elements <= 200, got -20"),
    (lambda: Model(blade_basis="fe", elements=10**9), "elements must satisfy 3 <= elements <= 200, got 1e+09"),
    (lambda: Model(blade_basis="fe", elements=20.0), "elements must be of type int, got 20.0"),
    (lambda: Model(blade_basis=None), "blade_basis must be of type str, got None"),
    (lambda: rotating_modes(0.03, 27.0, XI1, XI2, 20.0, basis="fe"), "elements must be an integer with 3 <= elements <= 200, got 20.0"),
    (lambda: EigenvalueChain(Model(blade_basis="fe"), ["zeta_roll"], [500.0]), "blade_basis must be cantilever here, got 'fe'"),
    (lambda: optimize_design(Model(blade_basis="fe"), [500.0], {"zeta_roll": (0.0, 0.1)}), "blade_basis must be cantilever here"),
    (lambda: basis_convergence(MODEL, [500.0], {"cantilever": (8,)}), "with some fe elements as the reference"),
    (lambda: basis_convergence(MODEL, [500.0], {"fe": (10,), "ritz": (8,)}), "sizes must map blade bases (cantilever, fe)"),
    (lambda: rotating_modes(np.inf, 27.0, XI1, XI2, 10, basis="fe"), "finite-element matrices are not finite"),
])
def test_bad_input_names_the_parameter_and_its_range(call, message):
    with pytest.raises(ValidationError, match=re.escape(message)):
        call()


def test_the_default_model_keeps_the_published_basis():
    assert (MODEL.blade_basis, MODEL.modes) == ("cantilever", 8)


def test_the_convergence_in_cantilever_functions_is_of_the_cantilever_basis_whatever_the_model_has():
    rpm = [500.0, 520.0]
    assert convergence_in_modes(Model(blade_basis="fe"), rpm, modes=(4, 8)).equals(convergence_in_modes(MODEL, rpm, modes=(4, 8)))


@pytest.mark.parametrize("elastomer", ["nonlinear", "linear"])
def test_the_time_domain_takes_each_blades_finite_element_mode_with_its_own_stiffness(elastomer):
    """Dissimilar elastomers (``blade_stiffness_scale``): blade k's mode is the finite-element one at ``s_k khat``.

    Against the modes solved directly for each blade, and each blade's row of
    ``J`` against its own mode by another route: ``int phi^2 = 1``,
    ``int phi = Phi1_k`` and the Rayleigh quotient
    ``alpha J[phi''^2] + J[(1 - xi^2) phi'^2/2] - 1 + s_k khat Psi1_k^2 = omega1_k^2``.
    """
    scales = (1.0, 1.3, 1.0, 0.8)
    model = MODEL.replace(blade_basis="fe", elements=24, blade_stiffness_scale=scales)
    system = time_domain_system(model, 480.0, elastomer=elastomer)
    Omega = system.Omega
    k_in = MODEL.K1 if elastomer == "nonlinear" else float(equivalent_elastomer(model)[0])
    alpha, khat = float(blade_alpha(model, Omega)), float(stiffness_ratio(model, k_in, Omega))
    names = [n.strip() for n in manifest()["modal_integrals"]]
    for k, s in enumerate(scales):
        direct = rotating_modes(alpha, s * khat, XI1, XI2, 24, basis="fe")
        assert (system.omega1[k], system.Psi1[k], system.Phi1[k]) == pytest.approx(
            (direct.omega[0], direct.Psi[0], direct.Phi[0]), rel=1e-12)
        assert system.J[k] == pytest.approx(mode_integrals(direct), rel=1e-12)
        J = dict(zip(names, system.J[k]))
        assert J["J[phi**2]"] == pytest.approx(1.0, abs=1e-12) and J["J[phi]"] == pytest.approx(system.Phi1[k], rel=1e-12)
        quotient = alpha * J["J[ddphi**2]"] + J["J[-(xi-1)*(xi+1)*dphi**2/2]"] - 1 + s * khat * system.Psi1[k] ** 2
        assert quotient == pytest.approx(system.omega1[k] ** 2, rel=1e-10)
    assert np.array_equal(system.J[0], system.J[2]) and len({float(w) for w in system.omega1}) == 3
    # the cantilever basis' modes differ by far more than these agreements
    assert abs(time_domain_system(model.replace(blade_basis="cantilever"), 480.0, elastomer=elastomer).Psi1[1] / system.Psi1[1] - 1) > 0.05
