"""Floquet analysis of the articulated rotor on the translating hub (Hammond's) against independent routes.

- identical blades: the multiblade eigenanalysis (``articulated.eigen_sweep``:
  the generated constant-coefficient multiblade equations, another derivation
  path and another solver) for the coupled modes, also inside the unstable
  ranges of the undamped rotor; the roots of one blade on a fixed hub,
  ``I_b s^2 + c_lag s + k_lag + e S_b Omega^2 = 0``, for the collective and
  differential lag;
- one damper inoperative: the monodromy of SciPy's DOP853 on the rotating-frame
  equations written here from Newton-Euler (each blade's moment about its
  hinge, the hub's forces), in physical time and SI;
- the state matrix from the generated functions at random instants against
  the same closed form; rest is an equilibrium;
- the undamped isotropic hub: the edges of the unstable range
  (``floquet.unstable_speeds``) at the zeros of the discriminant of Coleman's
  frequency equation (``test_articulated.coleman_discriminant``);
- the command line, its factors and its refusals.
"""

import importlib.util
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, linear_sum_assignment

from groundres.runtime import articulated, floquet, periodic
from groundres.runtime.cli import main
from groundres.runtime.contract import articulated_time_function
from groundres.runtime.parameters import Model, load_model

HAMMOND = load_model("hammond1974")
UNDAMPED = {"lag_damper_n_m_s_per_rad": 0.0, "hub_damping_x_n_s_per_m": 0.0, "hub_damping_y_n_s_per_m": 0.0}
FAILED = (0.0, 1.0, 1.0, 1.0)


def newton_euler(model, rpm):
    """``M(t), G(t), K(t)`` of ``M Y'' + G Y' + K Y = 0`` in ``Y = (zeta_0 .. zeta_{N-1}, x, y)``, physical time, SI.

    Linearised about rest. Blade ``k`` at ``psi_k = Omega t + 2 pi k/N``, its
    element at ``rho`` outboard of the hinge at ``h + e e_r + rho e_r(psi_k + zeta_k)``
    (``e_r = (cos, sin)``, ``e_t = (-sin, cos)``):

    - the moment about its hinge: ``I_b zeta_k'' + c_k zeta_k' + (k_k + e S_b Omega^2) zeta_k
      + S_b e_t(psi_k) . h'' = 0`` (the centrifugal restoring moment ``e S_b Omega^2``, the
      hub's acceleration on the blade's first moment);
    - the hub's forces: ``(M_x + N m_b) x'' + C_x x' + K_x x + S_b sum_k [zeta_k e_t]''_x = 0``
      and likewise in ``y``, where ``[zeta e_t]'' = (zeta'' - Omega^2 zeta) e_t - 2 Omega zeta' e_r``
      (the blades' first moments displaced along ``e_t``).
    """
    N, m_b, S_b, I_b, e = (model.blades, model.blade_mass_kg, model.blade_first_moment_kg_m, model.blade_inertia_kg_m2,
                           model.hinge_offset_m)
    Omega = rpm * 2 * np.pi / 60
    c = model.lag_damper_n_m_s_per_rad * np.asarray(model.blade_damping_scale)
    k = model.lag_spring_n_m_per_rad * np.asarray(model.blade_stiffness_scale)
    x, y = N, N + 1

    def matrices(t):
        psi = Omega * t + 2 * np.pi * np.arange(N) / N
        M, G, K = (np.zeros((N + 2, N + 2)) for _ in range(3))
        blades = np.arange(N)
        M[blades, blades] = I_b
        G[blades, blades] = c
        K[blades, blades] = k + e * S_b * Omega**2
        M[blades, x], M[blades, y] = -S_b * np.sin(psi), S_b * np.cos(psi)
        M[x, x], M[y, y] = model.hub_mass_x_kg + N * m_b, model.hub_mass_y_kg + N * m_b
        G[x, x], G[y, y] = model.hub_damping_x_n_s_per_m, model.hub_damping_y_n_s_per_m
        K[x, x], K[y, y] = model.hub_stiffness_x_n_per_m, model.hub_stiffness_y_n_per_m
        M[x, blades], G[x, blades], K[x, blades] = -S_b * np.sin(psi), -2 * Omega * S_b * np.cos(psi), Omega**2 * S_b * np.sin(psi)
        M[y, blades], G[y, blades], K[y, blades] = S_b * np.cos(psi), -2 * Omega * S_b * np.sin(psi), -Omega**2 * S_b * np.cos(psi)
        return M, G, K

    return Omega, matrices


def state_matrix_physical(matrices, t):
    """``[[0, I], [-M^-1 K, -M^-1 G]]`` at ``t`` (1/s)."""
    M, G, K = matrices(t)
    n = M.shape[0]
    return np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, np.hstack([K, G]))]])


def _match(a, b):
    """Indices pairing two sets of complex numbers one to one (least total distance)."""
    return linear_sum_assignment(np.abs(np.asarray(a)[:, None] - np.asarray(b)[None, :]))


@pytest.mark.parametrize("changes, rpm", [({}, [120.0, 160.0, 250.0, 380.0]), (UNDAMPED, [120.0, 160.0, 250.0, 320.0]),
                                          ({"blade_damping_scale": (0.5,) * 4, "lag_spring_n_m_per_rad": 2e4,
                                            "blade_stiffness_scale": (1.5,) * 4}, [160.0, 250.0])],
                         ids=["every damper", "no damper (160, 250 rpm unstable)", "uniform factors"])
def test_identical_blades_exponents_are_the_multiblade_eigenvalues(changes, rpm):
    model = HAMMOND.replace(**changes)
    table = floquet.floquet_sweep(model, rpm)
    sweep = articulated.eigen_sweep(model, rpm)
    assert tuple(table.columns) == floquet.layout(model).columns
    for speed in rpm:
        ours, theirs = (frame[frame["rpm"] == speed] for frame in (table, sweep))
        assert sorted(ours["mode"]) == sorted(floquet.labels(4, articulated.MODE_LABELS))
        coupled = ours[ours["mode"].isin(articulated.MODE_LABELS)]
        reference = theirs[theirs["mode"].isin(articulated.MODE_LABELS)]
        lam, ref = (f["sigma_per_s"].to_numpy() + 2j * np.pi * f["freq_hz"].to_numpy() for f in (coupled, reference))
        i, j = _match(lam, ref)
        assert (np.abs(lam[i].real - ref[j].real) <= 1e-6 * np.abs(ref[j])).all()
        assert np.abs(lam[i].imag / ref[j].imag - 1).max() < 1e-8
        assert np.abs(coupled["lag_fraction"].to_numpy()[i] - reference["lag_fraction"].to_numpy()[j]).max() < 1e-6
        assert (coupled["harmonic_fraction"] > 1 - 1e-9).all()
        # one blade on a fixed hub: I_b s^2 + c s + k + e S_b Omega^2 = 0
        Omega = speed * 2 * np.pi / 60
        c = model.lag_damper_n_m_s_per_rad * model.blade_damping_scale[0]
        k = model.lag_spring_n_m_per_rad * model.blade_stiffness_scale[0]
        s = np.roots([model.blade_inertia_kg_m2, c, k + model.hinge_offset_m * model.blade_first_moment_kg_m * Omega**2])
        s = s[np.argmax(s.imag)]
        for label in ("lag_collective", "lag_differential"):
            row = ours[ours["mode"] == label].iloc[0]
            assert row["multiplicity"] == 2 and row[f"{label.split('_')[1]}_fraction"] > 1 - 1e-9
            assert abs(row["sigma_per_s"] - s.real) <= 1e-6 * abs(s)
            assert 2 * np.pi * row["freq_hz"] / s.imag == pytest.approx(1, abs=1e-8)
    if not changes:  # distinct modes: the labels are eigen's
        merged = table.merge(sweep, on=["rpm", "mode"], suffixes=("", "_eigen"))
        np.testing.assert_allclose(merged["sigma_per_s"], merged["sigma_per_s_eigen"], atol=1e-6)
        assert len(merged) == 6 * len(rpm)


def test_undamped_rotor_is_unstable_where_the_eigenanalysis_says():
    """Between the coalescences the undamped rotor is neutral (|mu| = 1 to the integration error); inside, sigma > 0."""
    model = HAMMOND.replace(**UNDAMPED)
    rpm = np.array([120.0, 160.0, 195.0, 250.0, 330.0])
    result = floquet.floquet_analysis(model, rpm)
    eigen = articulated.eigen_sweep(model, rpm).groupby("rpm")["sigma_per_s"].max().to_numpy()
    np.testing.assert_allclose(result.max_sigma_per_s, eigen, atol=1e-8)
    assert list(result.max_sigma_per_s > 1e-6) == [False, True, False, True, False]


def _articulated_tests():
    spec = importlib.util.spec_from_file_location("test_articulated", Path(__file__).with_name("test_articulated.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_undamped_isotropic_hub_is_unstable_between_colemans_boundaries():
    """The edges of the unstable range by Brent's method on the largest Floquet sigma: Coleman's closed form."""
    closed_form = _articulated_tests()
    model = closed_form.isotropic_undamped()
    grid = np.arange(100.0, 250.0, 10.0)
    signs = np.sign([closed_form.coleman_discriminant(model, r) for r in grid])
    coleman = [brentq(lambda r: closed_form.coleman_discriminant(model, r), grid[i], grid[i + 1], xtol=1e-9)
               for i in np.flatnonzero(np.diff(signs) != 0)]
    (low, high), = floquet.unstable_speeds(model, grid, threshold=1e-6, xtol=1e-6)
    assert low == pytest.approx(coleman[0], abs=1e-4) and high == pytest.approx(coleman[1], abs=1e-4)


def test_unstable_speeds_keep_the_grid_ends_of_a_range_that_reaches_them():
    model = HAMMOND.replace(blade_damping_scale=FAILED)
    (low, high), = floquet.unstable_speeds(model, [250.0, 300.0, 320.0])
    assert low == 250.0 and 300.0 < high < 320.0
    assert floquet.floquet_analysis(model, [high]).max_sigma_per_s[0] == pytest.approx(0, abs=1e-6)
    assert floquet.unstable_speeds(HAMMOND, [250.0, 300.0]) == []


def test_rest_is_an_equilibrium_and_the_state_matrix_is_newton_eulers():
    model = HAMMOND.replace(blade_damping_scale=FAILED, lag_spring_n_m_per_rad=3e4, blade_stiffness_scale=(1.0, 1.2, 1.0, 0.7))
    rpm = 270.0
    system = periodic.periodic_system(model, rpm)
    forcing = system.equations.code.load(articulated_time_function("forcing", "hub_xy"))
    Omega, matrices = newton_euler(model, rpm)
    rng = np.random.default_rng(3)
    for tau in rng.uniform(0, 2 * np.pi, 4):
        assert np.abs(forcing(tau, np.zeros(6), np.zeros(6), system.p).full()).max() < 1e-9
        # per rev: A_tau = D^-1 A_t D / Omega on (Y, Y_tau), D = diag(I, Omega I)
        D = np.diag([1.0] * 6 + [Omega] * 6)
        expected = np.linalg.solve(D, state_matrix_physical(matrices, tau / Omega) @ D) / Omega
        np.testing.assert_allclose(periodic.state_matrix(system, tau), expected, rtol=1e-10, atol=1e-12 * np.abs(expected).max())


@pytest.mark.parametrize("rpm", [250.0, 330.0])
def test_monodromy_with_one_damper_inoperative_is_newton_eulers_by_dop853(rpm):
    """The monodromy against SciPy's DOP853 on the Newton-Euler equations (physical time, SI), over one revolution."""
    model = HAMMOND.replace(blade_damping_scale=FAILED)
    result = floquet.floquet_analysis(model, [rpm])
    Omega, matrices = newton_euler(model, rpm)
    n = 12

    def rhs(t, phi):
        return (state_matrix_physical(matrices, t) @ phi.reshape(n, n)).ravel()

    solution = solve_ivp(rhs, (0, 2 * np.pi / Omega), np.eye(n).ravel(), method="DOP853", rtol=1e-12, atol=1e-14)
    assert solution.success
    D = np.diag([1.0] * 6 + [Omega] * 6)
    theirs = np.linalg.solve(D, solution.y[:, -1].reshape(n, n) @ D)  # on (Y, Y_tau)
    assert np.abs(result.monodromy[0] - theirs).max() <= 1e-8 * np.abs(theirs).max()
    assert result.max_sigma_per_s[0] == pytest.approx(np.log(np.abs(np.linalg.eigvals(theirs))).max() * Omega / (2 * np.pi), abs=1e-8)


def test_one_damper_inoperative_is_unstable_and_which_blade_does_not_matter():
    rpm = [250.0, 350.0]
    reference = floquet.floquet_analysis(HAMMOND.replace(blade_damping_scale=FAILED), rpm)
    assert reference.max_sigma_per_s[0] > 0.2 and reference.max_sigma_per_s[1] < 0
    other = floquet.floquet_analysis(HAMMOND.replace(blade_damping_scale=(1.0, 1.0, 0.0, 1.0)), rpm)
    for a, b in zip(reference.multipliers, other.multipliers):
        i, j = _match(a, b)
        assert np.abs(a[i] - b[j]).max() < 1e-9
    fractions = reference.table[["lag_fraction", "hub_x_fraction", "hub_y_fraction"]].sum(axis=1)
    np.testing.assert_allclose(fractions, 1, rtol=1e-12)
    np.testing.assert_allclose(reference.table[["collective_fraction", "cyclic_fraction", "differential_fraction"]].sum(axis=1),
                               reference.table["lag_fraction"], rtol=1e-10)


def test_the_seed_and_hammond_in_one_process_keep_their_own_integrators():
    """Alternating configurations: each analysis gives what it gives alone (the integrator cache is per set of code)."""
    seed = Model(xi1=0.04, zeta_roll=0.2, zeta_pitch=0.0529, blade_damping_scale=FAILED)
    hammond = HAMMOND.replace(blade_damping_scale=FAILED)
    first = [floquet.floquet_analysis(m, [300.0]).monodromy[0] for m in (seed, hammond)]
    second = [floquet.floquet_analysis(m, [300.0]).monodromy[0] for m in (hammond, seed)]
    assert first[0].shape == first[1].shape == (12, 12)
    np.testing.assert_array_equal(first[0], second[1])
    np.testing.assert_array_equal(first[1], second[0])
    assert np.abs(first[0] - first[1]).max() > 0.1


def test_command_line_runs_hammond_with_a_damper_inoperative(tmp_path, capsys):
    out, plot = tmp_path / "h.csv", tmp_path / "h.png"
    code = main(["floquet", "--config", "hammond1974", "--rpm", "240:260:10", "--blade-damping-scale", "0,1,1,1",
                 "--out", str(out), "--plot", str(plot)])
    assert code == 0, capsys.readouterr().err
    frame = pd.read_csv(out)
    assert tuple(frame.columns) == floquet.layout(HAMMOND).columns and len(frame) == 3 * 6
    expected = floquet.floquet_sweep(HAMMOND.replace(blade_damping_scale=FAILED), [240.0, 250.0, 260.0])
    np.testing.assert_allclose(frame["sigma_per_s"], expected["sigma_per_s"], rtol=1e-9)
    assert plot.stat().st_size > 10_000
    # the other spelling, and the stiffness factors (the lag spring is zero: no change)
    assert main(["floquet", "--config", "hammond1974", "--rpm", "250", "--blade-damping", "0,1,1,1",
                 "--blade-stiffness-scale", "1,2,1,1", "--out", str(out)]) == 0
    np.testing.assert_allclose(pd.read_csv(out)["sigma_per_s"], expected[expected["rpm"] == 250]["sigma_per_s"], rtol=1e-9)


@pytest.mark.parametrize("args, words", [
    (["--blade-damping-scale", "0,1,1"], "--blade-damping must be 4 numbers >= 0, one per blade"),
    (["--blade-stiffness-scale", "1,-1,1,1"], "got -1 for blade 1"),
    (["--amplitude", "0.001"], "--amplitude: field(s) of rotor = bearingless with support = pitch_roll, and --config "
                               "hammond1974 is a model of rotor = articulated with support = hub_xy"),
    (["--describing", "exact"], "--describing: field(s) of rotor = bearingless"),
    (["--extrapolation", "tangent"], "--extrapolation: field(s) of rotor = bearingless"),
    (["--xi1", "0.05"], "--xi1: field(s) of rotor = bearingless"),
])
def test_command_line_refuses_bad_input_for_hammond_in_one_line(args, words, tmp_path, capsys):
    code = main(["floquet", "--config", "hammond1974", "--rpm", "250", *args, "--out", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and words in err and "Traceback" not in err
