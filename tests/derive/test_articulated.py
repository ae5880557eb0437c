"""The articulated rotor on the translating hub, derived from its energies, equals Coleman and Feingold's equations.

The classical equations (Coleman and Feingold, NACA Report 1351, 1958; in the
form of Johnson, Helicopter Theory, 1980, section 12.4, and Rotorcraft
Aeromechanics, 2013, chapter 17), typed here in physical time ``t`` for the
cyclic lag angles ``zeta_c, zeta_s`` of ``zeta_k = zeta_c cos psi_k + zeta_s
sin psi_k`` and the hub's ``x, y`` in the fixed frame, ``zeta`` positive in the
direction of rotation (the literature's lag-positive ``zeta`` is ``-zeta``
here, which flips the sign of every ``S_b`` coupling term)::

    I_b (zc'' + 2 Omega zs' - Omega^2 zc) + c_lag (zc' + Omega zs) + (k_lag + e S_b Omega^2) zc + S_b y'' = 0
    I_b (zs'' - 2 Omega zc' - Omega^2 zs) + c_lag (zs' - Omega zc) + (k_lag + e S_b Omega^2) zs - S_b x'' = 0
    (M_x + N m_b) x'' + C_x x' + K_x x - N/2 S_b zs'' = 0
    (M_y + N m_b) y'' + C_y y' + K_y y + N/2 S_b zc'' = 0

The derived equations are in ``tau = Omega t`` over ``Omega^2``: ``M`` is
the same, ``C`` is the physical damping matrix over ``Omega``, ``K`` the
stiffness matrix over ``Omega^2``.
"""

import pytest
import sympy as sp

from groundres.derive import articulated as a
from groundres.derive import hub_xy as h


def coleman_feingold(N):
    """``M, C, K`` of the classical equations in physical time, rows and columns ``(zeta_c, zeta_s, x, y)``."""
    I_b, S_b, m_b, e, k, c, W = a.I_b, a.S_b, a.m_b, a.e, a.k_lag, a.c_lag, h.Omega
    half = sp.Rational(N, 2)
    M = sp.Matrix([[I_b, 0, 0, S_b], [0, I_b, -S_b, 0], [0, -half * S_b, h.M_x + N * m_b, 0], [half * S_b, 0, 0, h.M_y + N * m_b]])
    C = sp.Matrix([[c, 2 * W * I_b, 0, 0], [-2 * W * I_b, c, 0, 0], [0, 0, h.C_x, 0], [0, 0, 0, h.C_y]])
    stiff = k + e * S_b * W**2 - I_b * W**2
    K = sp.Matrix([[stiff, W * c, 0, 0], [-W * c, stiff, 0, 0], [0, 0, h.K_x, 0], [0, 0, 0, h.K_y]])
    return M, C, K


@pytest.mark.parametrize("N", [3, 4, 5])
def test_multiblade_equations_are_coleman_and_feingolds(N):
    M, C, K, others, collective = a.multiblade_equations(N)
    M_t, C_t, K_t = coleman_feingold(N)
    assert sp.simplify(M - M_t) == sp.zeros(4, 4)
    assert sp.simplify(C - C_t / h.Omega) == sp.zeros(4, 4)
    assert sp.simplify(K - K_t / h.Omega**2) == sp.zeros(4, 4)
    # collective, differential and higher cyclic lag decouple from the hub
    assert all(sp.simplify(o) == 0 for o in others)
    # the collective lag is one blade on a fixed hub: I_b zeta'' + c zeta' + (k + e S_b Omega^2) zeta = 0, over Omega^2
    target = (a.I_b, a.c_lag / h.Omega, (a.k_lag + a.e * a.S_b * h.Omega**2) / h.Omega**2)
    assert all(sp.simplify(d - t) == 0 for d, t in zip(collective, target))


@pytest.mark.parametrize("N", [3, 4, 5])
def test_on_the_pitch_roll_support_they_are_coleman_and_feingolds_with_the_hub_moved_by_the_angles(N):
    """On the pitch/roll support the hub moves by ``(x, y) = h (theta_y, -theta_x)``: Coleman and Feingold's equations in
    those coordinates, ``T^T M T`` with ``T = diag(1, 1, h, -h)`` (the hub rows are the angles' moments, ``h`` times the
    forces), with the fuselage's own inertia, springs and dampers over ``h^2`` in place of the hub's."""
    from groundres.derive import pitch_roll as pr

    M, C, K, others, _ = a.multiblade_equations(N, "pitch_roll")
    hub = {h.M_x: pr.I_pitch / pr.h**2, h.M_y: pr.I_roll / pr.h**2, h.K_x: pr.K_pitch / pr.h**2, h.K_y: pr.K_roll / pr.h**2,
           h.C_x: pr.C_pitch / pr.h**2, h.C_y: pr.C_roll / pr.h**2}
    T = sp.diag(1, 1, pr.h, -pr.h)
    for derived, classical, scale in zip((M, C, K), coleman_feingold(N), (1, h.Omega, h.Omega**2)):
        assert sp.simplify(derived - T.T * classical.xreplace(hub) * T / scale) == sp.zeros(4, 4)
    assert all(sp.simplify(o) == 0 for o in others)


def test_differential_lag_has_the_collective_equation():
    """For even N the differential lag ``z_d (-1)^k`` obeys the collective's equation (the runtime uses it for both)."""
    from groundres.derive.rotor_fuselage import coefficient_matrices, fixed_frame_equations

    N = 4
    fixed, linear = fixed_frame_equations(a.identical_blade_equations(N))
    differential = coefficient_matrices([sum((-1) ** k * e for k, e in enumerate(linear[:N])) / N], [fixed["z_d"]])
    *_, collective = a.multiblade_equations(N)
    assert all(sp.simplify(d[0, 0] - c) == 0 for d, c in zip(differential, collective))


def test_blade_kinetic_energy_from_its_moments():
    """On a fixed hub and a blade at rest in the rotating frame, T = 1/2 (I_b + 2 e S_b + e^2 m_b) Omega^2 (over Omega^2)."""
    T = a.kinetic_energy(sp.Integer(0), a.tau, (0, 0))
    assert sp.simplify(T - (a.I_b + 2 * a.e * a.S_b + a.e**2 * a.m_b) / 2) == 0


def test_fewer_than_three_blades_is_rejected():
    with pytest.raises(ValueError, match="at least 3"):
        a.rotating_frame_equations(2)


def test_time_domain_equations_are_newton_eulers():
    """The emitted rotating-frame equations (CasADi and compiled C) equal the Newton-Euler equations of the blades and the hub.

    With ``theta_k = psi_k + zeta_k`` (blade ``k``'s direction), in ``tau``
    and over ``Omega^2``: each blade's moment about its accelerating hinge,
    ``I_b zeta_k'' + S_b (-sin theta_k x'' + cos theta_k y'') + e S_b sin zeta_k
    + c_k zeta_k'/Omega + k_k zeta_k/Omega^2 = 0``, and the hub's momentum,
    ``(M_x + N m_b) x'' + S_b sum_k (cos theta_k)'' + C_x x'/Omega + K_x x/Omega^2 = 0``
    (``sin`` for ``y``), ``(cos theta)'' = -sin theta zeta'' - cos theta (1 + zeta')^2``.
    """
    import numpy as np

    from groundres.runtime import contract, generated

    N = 4
    code = generated.shipped(contract.SHIPPED_SETTINGS[1])
    rng = np.random.default_rng(7)
    shared = dict(zip(contract.ARTICULATED_TIME_SHARED["hub_xy"], rng.uniform(0.5, 2.0, len(contract.ARTICULATED_TIME_SHARED["hub_xy"]))))
    k_lag, c_lag = rng.uniform(0.0, 2.0, (2, N))
    p = code.load(contract.articulated_time_packer("hub_xy"))(*shared.values(), k_lag, c_lag)
    W, m_b, S_b, I_b, e = (shared[n] for n in ("Omega", "m_b", "S_b", "I_b", "e"))
    for backend in ("casadi", "c"):
        mass, forcing = (code.load(contract.articulated_time_function(part, "hub_xy"), backend) for part in ("mass", "forcing"))
        for _ in range(3):
            tau = rng.uniform(0, 2 * np.pi)
            q, qd = rng.normal(scale=0.5, size=(2, N + 2))
            zeta, zeta_d, (x_d, y_d), (x, y) = q[:N], qd[:N], qd[N:], q[N:]
            theta = tau + 2 * np.pi * np.arange(N) / N + zeta
            M = np.zeros((N + 2, N + 2))
            M[np.arange(N), np.arange(N)] = I_b
            M[:N, N], M[:N, N + 1] = -S_b * np.sin(theta), S_b * np.cos(theta)
            M[N, :N], M[N + 1, :N] = M[:N, N], M[:N, N + 1]
            M[N, N], M[N + 1, N + 1] = shared["M_x"] + N * m_b, shared["M_y"] + N * m_b
            spin = (1 + zeta_d) ** 2
            F = np.concatenate([
                -(e * S_b * np.sin(zeta) + c_lag * zeta_d / W + k_lag * zeta / W**2),
                [S_b * np.sum(np.cos(theta) * spin) - shared["C_x"] * x_d / W - shared["K_x"] * x / W**2,
                 S_b * np.sum(np.sin(theta) * spin) - shared["C_y"] * y_d / W - shared["K_y"] * y / W**2],
            ])
            np.testing.assert_allclose(mass(tau, q, p).full(), M, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(forcing(tau, q, qd, p).full().ravel(), F, rtol=1e-12, atol=1e-12)


def test_time_domain_equations_on_the_pitch_roll_support_are_the_hubs_moved_by_the_angles():
    """Nonlinear in the lag angles, the pitch/roll support's rotating-frame equations are the translating hub's with
    ``(x, y) = h (theta_y, -theta_x)``: ``M_pr = T^T M_hub T``, ``F_pr = T^T F_hub`` (``T = diag(1, .., 1, h, -h)``), the hub's
    masses, springs and dampers the fuselage's over ``h^2``; at random states and parameters."""
    import numpy as np

    from groundres.derive import nonlinear

    N = 3
    q, qd, _ = nonlinear.state_symbols(N)
    tau = sp.Symbol("tau", real=True)
    forms = {support: nonlinear.accelerations_form(a.rotating_frame_equations(N, support)) for support in ("hub_xy", "pitch_roll")}
    symbols = {support: a.time_parameter_symbols(N, support) for support in forms}
    evaluate = {support: sp.lambdify([tau, *q, *qd, *symbols[support]], [M, F], "numpy") for support, (M, F) in forms.items()}
    rng = np.random.default_rng(11)
    for _ in range(5):
        angles = dict(zip([str(s) for s in symbols["pitch_roll"]], rng.uniform(0.5, 2.0, len(symbols["pitch_roll"]))))
        h2 = angles["h"] ** 2
        hub = {**angles, "M_x": angles["I_pitch"] / h2, "M_y": angles["I_roll"] / h2, "K_x": angles["K_pitch"] / h2,
               "K_y": angles["K_roll"] / h2, "C_x": angles["C_pitch"] / h2, "C_y": angles["C_roll"] / h2}
        T = np.diag([1.0] * N + [angles["h"], -angles["h"]])
        t, y, yd = rng.uniform(0, 2 * np.pi), rng.normal(scale=0.3, size=N + 2), rng.normal(scale=0.3, size=N + 2)
        M_pr, F_pr = evaluate["pitch_roll"](t, *y, *yd, *(angles[str(s)] for s in symbols["pitch_roll"]))
        M_hub, F_hub = evaluate["hub_xy"](t, *(T @ y), *(T @ yd), *(hub[str(s)] for s in symbols["hub_xy"]))
        np.testing.assert_allclose(np.asarray(M_pr, float), T.T @ np.asarray(M_hub, float) @ T, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(np.ravel(F_pr).astype(float), T.T @ np.ravel(F_hub).astype(float), rtol=1e-12, atol=1e-12)
