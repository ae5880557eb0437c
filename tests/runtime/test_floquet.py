"""Floquet analysis of dissimilar blades against independent routes.

- identical blades: the multiblade eigenanalysis (``eigen``: constant-coefficient
  equations, another derivation path and another solver) for the coupled
  modes, and the roots of each blade's ``s^2 + Cbar s + omega_1^2 = 0`` for the
  collective and differential lag modes;
- decoupled blades (``xi_h = 0``): every blade's own roots, with its own mode
  and damping (in either blade basis);
- identical blades in the finite-element basis: ``eigen`` of that basis;
- dissimilar blades: the growth rate of a time response of the generated
  time-domain equations (CVODES on ``M^-1 F``); the monodromy of SciPy's DOP853
  on ``A(tau)`` from the compiled C Jacobians of the forcing; a failed damper
  on another blade (a time shift of the periodic system: the same exponents);
- the multiblade eigenanalysis' uniform factors and its refusal of others.
"""

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import linear_sum_assignment

from groundres.runtime import eigen, floquet, floquet_figures, generated, periodic
from groundres.runtime import timedomain as td
from groundres.runtime.cli import main
from groundres.runtime.contract import time_function
from groundres.runtime.errors import ValidationError
from groundres.runtime.model_points import uniform_factor
from groundres.runtime.parameters import Model, time_domain_model

SWEEP = np.arange(300.0, 701.0, 20.0)
FAILED = (0.0, 1.0, 1.0, 1.0)
#: The rotor of the damper-failure studies: published as stable, weakly unstable with four dampers.
ROTOR = Model(xi1=0.04, zeta_roll=0.20, zeta_pitch=0.0529)


def _distance(a, b):
    """Largest distance between two sets of complex numbers, matched one to one (least total distance)."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    rows, cols = linear_sum_assignment(np.abs(a[:, None] - b[None, :]))
    return np.abs(a[rows] - b[cols]).max()


def _roots(cbar, omega1):
    """``s^2 + Cbar s + omega_1^2 = 0``, the root with ``Im s >= 0`` (per rev)."""
    return -cbar / 2 + 1j * np.sqrt(omega1**2 - cbar**2 / 4 + 0j)


def _assert_exponents_are_the_multiblade_eigenvalues(model, rpm):
    """Identical blades: Floquet's rows at ``rpm`` against ``eigen``'s modes and each blade's lag roots (module docstring)."""
    table = floquet.floquet_sweep(model, rpm)
    sweep = eigen.eigen_sweep(model, rpm)
    # one row per conjugate pair: the four coupled modes, the collective and the differential, each labelled once
    assert all(sorted(modes) == sorted(floquet.labels(4)) for _, modes in table.groupby("rpm")["mode"])
    coupled = table.merge(sweep, on=["rpm", "mode"], suffixes=("", "_eigen"))
    assert len(coupled) == 4 * rpm.size
    lam = np.hypot(coupled["sigma_per_s_eigen"], 2 * np.pi * coupled["freq_hz_eigen"])
    assert (np.abs(coupled["sigma_per_s"] - coupled["sigma_per_s_eigen"]) <= 1e-6 * lam).all()
    assert np.abs(coupled["freq_hz"] / coupled["freq_hz_eigen"] - 1).max() < 1e-8
    assert np.abs(coupled["lag_fraction"] - coupled["lag_fraction_eigen"]).max() < 1e-6
    assert (coupled["harmonic_fraction"] > 1 - 1e-9).all()
    # collective and differential: a double multiplier, the roots of one blade's equation (eigen's blade mode)
    system = eigen.linear_system(model, rpm)
    s = _roots(system.cstar * system.Psi1**2, system.omega1) * system.Omega
    for label in ("lag_collective", "lag_differential"):
        rows = table[table["mode"] == label]
        assert (rows["multiplicity"] == 2).all()
        assert np.abs(rows["sigma_per_s"].to_numpy() - s.real).max() <= 1e-6 * np.abs(s).min()
        assert np.abs(2 * np.pi * rows["freq_hz"].to_numpy() / s.imag - 1).max() < 1e-8
        assert (rows[f"{label.split('_')[1]}_fraction"] > 1 - 1e-9).all()
    return sweep


@pytest.mark.parametrize("factors", [{}, {"blade_damping_scale": (0.5,) * 4, "blade_stiffness_scale": (1.3,) * 4}],
                         ids=["nominal", "uniform factors"])
def test_identical_blades_exponents_are_the_multiblade_eigenvalues(factors):
    _assert_exponents_are_the_multiblade_eigenvalues(time_domain_model(**factors), SWEEP)


@pytest.mark.parametrize("factors", [{}, {"blade_damping_scale": (0.5,) * 4, "blade_stiffness_scale": (1.3,) * 4}],
                         ids=["nominal", "uniform factors"])
def test_identical_blades_in_the_finite_element_basis_give_the_eigenvalues_of_that_basis(factors):
    """The periodic system takes each blade's finite-element mode: Floquet equals ``eigen`` of the same basis.

    The two bases differ by far more than the agreement asked (the roll
    ``sigma`` by about 0.1 1/s, frequencies by percents), so a Floquet analysis
    on the cantilever mode would fail here.
    """
    rpm = np.arange(300.0, 701.0, 50.0)
    model = time_domain_model(blade_basis="fe", elements=20, **factors)
    fe = _assert_exponents_are_the_multiblade_eigenvalues(model, rpm)
    cantilever = eigen.eigen_sweep(model.replace(blade_basis="cantilever"), rpm)
    both = fe.merge(cantilever, on=["rpm", "mode"], suffixes=("", "_cantilever"))
    assert np.abs(both["sigma_per_s"] - both["sigma_per_s_cantilever"]).max() > 0.05


@pytest.mark.parametrize("basis, integration", [({}, 1e-9), ({"blade_basis": "fe", "elements": 20}, 5e-9)], ids=["cantilever", "fe"])
def test_decoupled_blades_each_have_their_own_mode_and_damping(basis, integration):
    """With the hub at the c.g. (xi_h = 0) nothing couples: each blade's roots, a neutral pair for the undamped one.

    Each blade's mode is that of the model's basis with its own stiffness
    (``eigen.linear_system`` of a model with the scaled law, in that basis).
    Decoupled, ``A`` is constant: its eigenvalues are the roots to rounding,
    and the multipliers differ from them by CVODES' global error over the
    revolution (``integration``; measured 9.6e-11 and 1.2e-9 with these two
    bases' frequencies, for RTOL = 1e-11).
    """
    nominal = Model(**basis)
    model = nominal.replace(xi_h=0.0, blade_damping_scale=(0.0, 1.0, 0.5, 1.0), blade_stiffness_scale=(1.0, 1.0, 1.0, 1.4))
    rpm = 450.0
    result = floquet.floquet_analysis(model, rpm)
    system = periodic.periodic_system(model, rpm)
    blade = _roots(system.values["cstar"] * system.Psi1**2, system.omega1)
    gear = system.values
    fuselage = [_roots(gear["C_y"] / gear["I_y"], np.sqrt(gear["K_y"] / gear["I_y"])),
                _roots(gear["C_x"] / gear["I_x"], np.sqrt(gear["K_x"] / gear["I_x"]))]
    roots = np.concatenate([blade, fuselage])
    roots = np.concatenate([roots, np.conj(roots)])
    assert _distance(np.linalg.eigvals(periodic.state_matrix(system, 0.0)), roots) < 1e-12
    # blades 1 and 3 share the damping but not the stiffness; blade 0 is undamped: |mu| = 1, sigma = 0
    assert _distance(result.multipliers[0], np.exp(2 * np.pi * roots)) < integration
    assert np.sort(np.abs(result.multipliers[0] - 0) - 1)[-2:] == pytest.approx([0, 0], abs=1e-10)
    assert result.max_sigma_per_s[0] == pytest.approx(0, abs=1e-8)
    # the stiffer blade's own mode: its frequency in the model's basis with 1.4 K_eq; the others' with K_eq
    plain = eigen.linear_system(nominal, [rpm])
    stiff = eigen.linear_system(nominal.replace(**{k: 1.4 * getattr(nominal, k) for k in ("K1", "K3", "K5", "K7")}), [rpm])
    assert stiff.k_eq[0] == pytest.approx(1.4 * plain.k_eq[0], rel=1e-12)
    assert system.omega1[3] == pytest.approx(stiff.omega1[0], rel=1e-12) and system.omega1[0] == system.omega1[1]
    assert system.omega1[:3] == pytest.approx(plain.omega1[0], rel=1e-12) and system.Psi1[3] == pytest.approx(stiff.Psi1[0], rel=1e-12)


def _monodromy_dop853(system):
    """``Phi(2 pi)`` by SciPy's DOP853 on ``Phi' = A Phi``, ``A`` from the compiled C mass matrix and forcing Jacobian."""
    n = system.blades + 2
    mass = generated.load(time_function("linear", "linear", "mass"), "c")
    jacobian = generated.load("jac_" + time_function("linear", "linear", "forcing"), "c")
    rest = np.zeros(n)

    def rhs(tau, x):
        M = mass(tau, rest, system.p).full()
        _, dq, dqd, _ = jacobian(tau, rest, rest, system.p, 0)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [np.linalg.solve(M, np.hstack([dq.full(), dqd.full()]))]])
        return (A @ x.reshape(2 * n, 2 * n)).ravel()

    solution = solve_ivp(rhs, (0, 2 * np.pi), np.eye(2 * n).ravel(), method="DOP853", rtol=1e-12, atol=1e-14)
    assert solution.success
    return solution.y[:, -1].reshape(2 * n, 2 * n)


def test_monodromy_from_two_integrators_agrees():
    model = ROTOR.replace(blade_damping_scale=FAILED, blade_stiffness_scale=(1.0, 0.8, 1.0, 1.0))
    result = floquet.floquet_analysis(model, [560.0])
    theirs = _monodromy_dop853(periodic.periodic_system(model, 560.0))
    assert np.abs(result.monodromy[0] - theirs).max() <= 1e-8 * np.abs(theirs).max()


def test_forcing_is_linear_and_its_jacobians_give_it_whole():
    system = periodic.periodic_system(ROTOR.replace(blade_damping_scale=FAILED), 500.0)
    forcing = generated.load(time_function("linear", "linear", "forcing"))
    mass = generated.load(time_function("linear", "linear", "mass"))
    rng = np.random.default_rng(5)
    for tau in rng.uniform(0, 2 * np.pi, 3):
        x = rng.normal(size=12)
        A = periodic.state_matrix(system, tau)
        acceleration = np.linalg.solve(mass(tau, x[:6], system.p).full(), forcing(tau, x[:6], x[6:], system.p).full()).ravel()
        np.testing.assert_allclose(A @ x, np.concatenate([x[6:], acceleration]), rtol=1e-11, atol=1e-13)


MISTUNED = {"blade_damping_scale": (1.0, 0.5, 1.0, 0.7), "blade_stiffness_scale": (1.0, 1.0, 1.0, 1.3)}


@pytest.mark.parametrize("rpm, factors", [(560.0, {"blade_damping_scale": FAILED}), (560.0, MISTUNED),
                                          (560.0, {**MISTUNED, "blade_basis": "fe", "elements": 20})],
                         ids=["failed damper", "mistuned blades", "mistuned blades, finite elements"])
def test_growth_of_a_time_response_is_the_largest_exponent(rpm, factors):
    """The generated time-domain equations (linear law and kinematics, CVODES), disturbed in roll: their growth rate."""
    model = ROTOR.replace(**factors)
    largest = floquet.floquet_analysis(model, [rpm]).max_sigma_per_s[0]
    assert largest > 0.05  # the unstable mode dominates the response
    run = td.simulate(model, rpm, 1e-3, revs=150, elastomer="linear", kinematics="linear", solver="cvodes", rtol=1e-10, atol=1e-14)
    assert run.status == 0
    peaks = np.abs(run.state).reshape(-1)[: (run.state.size // (32 * 12)) * 32 * 12].reshape(-1, 32 * 12).max(axis=1)
    late = np.arange(peaks.size) >= peaks.size // 2
    rate = np.polyfit(np.arange(peaks.size)[late], np.log(peaks[late]), 1)[0] * rpm / 60
    assert rate == pytest.approx(largest, rel=1e-2)
    assert run.verdict.growth_rate_per_s == pytest.approx(largest, rel=2e-2)


def test_which_blade_has_the_failed_damper_does_not_change_the_exponents():
    rpm = [450.0, 560.0, 650.0]
    reference = floquet.floquet_analysis(ROTOR.replace(blade_damping_scale=FAILED), rpm)
    for failed in ((1.0, 0.0, 1.0, 1.0), (1.0, 1.0, 1.0, 0.0)):
        other = floquet.floquet_analysis(ROTOR.replace(blade_damping_scale=failed), rpm)
        for a, b in zip(reference.multipliers, other.multipliers):
            assert _distance(a, b) < 1e-9
        for (_, ours), (_, theirs) in zip(other.table.groupby("rpm"), reference.table.groupby("rpm")):
            lam = [rows["sigma_per_s"].to_numpy() + 2j * np.pi * rows["freq_hz"].to_numpy() for rows in (ours, theirs)]
            assert _distance(*lam) < 1e-8
            # the coupled modes keep their labels (the collective and differential ones of opposite blades mix: a judgement)
            coupled = [rows.set_index("mode").loc[list(eigen.MODE_LABELS), ["freq_hz", "sigma_per_s"]] for rows in (ours, theirs)]
            pd.testing.assert_frame_equal(*coupled, atol=1e-8, rtol=0)


def test_the_eigenanalysis_applies_uniform_factors_and_refuses_others():
    model = Model()
    halved = eigen.linear_system(model.replace(blade_damping_scale=(0.5,) * 4), [500.0])
    nominal = eigen.linear_system(model, [500.0])
    assert halved.cstar[0] == pytest.approx(0.5 * nominal.cstar[0], rel=1e-14)
    # a plane over the uniform factor: the same as the model holding it
    at_points = eigen.linear_system(model, [500.0], blade_damping_scale=np.array([0.5]))
    np.testing.assert_array_equal(at_points.C, halved.C)
    for changes in ({"blade_damping_scale": FAILED}, {"blade_stiffness_scale": (1.0, 1.0, 1.1, 1.0)}):
        with pytest.raises(ValidationError, match="differs between blades.*floquet") as err:
            eigen.eigen_sweep(model.replace(**changes), [500.0])
        assert err.value.parameter == next(iter(changes))
    assert uniform_factor(model, "blade_damping_scale") == 1.0


def test_labels_and_columns_of_the_sweep():
    table = floquet.floquet_sweep(ROTOR.replace(blade_damping_scale=FAILED), [500.0, 510.0])
    assert tuple(table.columns) == floquet.COLUMNS
    assert list(table["mode"][:6]) == list(floquet.labels(4))
    fractions = table[["lag_fraction", "roll_fraction", "pitch_fraction"]].sum(axis=1)
    blades = table[["collective_fraction", "cyclic_fraction", "differential_fraction"]].sum(axis=1)
    np.testing.assert_allclose(fractions, 1, rtol=1e-12)
    np.testing.assert_allclose(blades, table["lag_fraction"], rtol=1e-10)
    assert (table["freq_hz"] >= 0).all() and table["sigma_per_s"].notna().all()


@pytest.mark.parametrize("rpm, words", [([5.0], "rpm must satisfy 10 <= rpm"), ([500.0, 400.0], "strictly increasing")])
def test_bad_speeds_are_refused(rpm, words):
    with pytest.raises(ValidationError, match=words):
        floquet.floquet_sweep(Model(), rpm)


@pytest.mark.parametrize("flags, basis", [([], {}), (["--blade-basis", "fe", "--elements", "12"], {"blade_basis": "fe", "elements": 12})],
                         ids=["cantilever", "fe"])
def test_command_line_writes_the_table_and_the_figure(flags, basis, tmp_path, capsys):
    out, plot = tmp_path / "floquet.csv", tmp_path / "floquet.png"
    code = main(["floquet", "--rpm", "480:520:20", "--blade-damping", "0,1,1,1", "--xi1", "0.04", "--zeta-roll", "0.2",
                 "--zeta-pitch", "0.0529", *flags, "--out", str(out), "--plot", str(plot)])
    assert code == 0, capsys.readouterr().err
    frame = pd.read_csv(out)
    assert list(frame.columns[:4]) == ["rpm", "mode", "freq_hz", "sigma_per_s"] and len(frame) == 3 * 6
    expected = floquet.floquet_sweep(ROTOR.replace(blade_damping_scale=FAILED, **basis), [480.0, 500.0, 520.0])
    np.testing.assert_allclose(frame["sigma_per_s"], expected["sigma_per_s"], rtol=1e-9)
    assert plot.stat().st_size > 10_000


@pytest.mark.parametrize("args, words", [
    (["--blade-damping", "0,1,1"], "--blade-damping must be 4 numbers >= 0, one per blade"),
    (["--blade-stiffness", "1,-1,1,1"], "--blade-stiffness must be 4 numbers >= 0, one per blade (blade k at psi_k = Omega t + 2 pi k/4), got -1 for blade 1"),
    (["--blade-damping", "a,b,c,d"], "give one number per blade"),
    (["--rpm", "5:20:5"], "--rpm must satisfy 10 <= rpm"),
])
def test_command_line_refuses_bad_factors_in_one_line(args, words, tmp_path, capsys):
    code = main(["floquet", *args, "--out", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and words in err and "Traceback" not in err


def test_factors_from_a_model_file_reach_floquet_and_eigen_refuses_them(tmp_path, capsys):
    config = tmp_path / "failed.toml"
    config.write_text("blade_damping_scale = [0, 1, 1, 1]\n")
    assert main(["floquet", "--config", str(config), "--rpm", "500", "--out", str(tmp_path / "f.csv")]) == 0
    assert main(["eigen", "--config", str(config), "--out", str(tmp_path / "e.csv")]) == 2
    err = capsys.readouterr().err
    assert "differs between blades" in err and "floquet" in err and str(config) in err


def test_figure_draws_into_given_axes_and_writes_only_to_a_path(tmp_path):
    import matplotlib.pyplot as plt

    table = floquet.floquet_sweep(ROTOR.replace(blade_damping_scale=FAILED), [500.0, 520.0])
    fig, axes = plt.subplots(2, 1)
    assert floquet_figures.exponents(table, axes=axes, comparison=eigen.eigen_sweep(ROTOR, [500.0, 520.0])) is fig
    assert not list(tmp_path.iterdir())
    floquet_figures.exponents(table, tmp_path / "f.png")
    assert (tmp_path / "f.png").stat().st_size > 0
    plt.close("all")


def test_the_extrapolation_reaches_floquet_through_k_eq(tmp_path):
    """Beyond x_c the linear law's K_eq = K'(X) is the tangent law's: floquet --extrapolation tangent at X = 2.5 mm is
    the multiblade eigenanalysis of the tangent law there (identical blades), and not the polynomial's."""
    out = tmp_path / "f.csv"
    assert main(["floquet", "--rpm", "500", "--amplitude", "0.00038", "--extrapolation", "tangent", "--out", str(out)]) == 0
    table = pd.read_csv(out)
    tangent, polynomial = (Model(amplitude=0.00038, extrapolation=e) for e in ("tangent", "polynomial"))
    coupled = table.merge(eigen.eigen_sweep(tangent, [500.0]), on=["rpm", "mode"], suffixes=("", "_eigen"))
    assert len(coupled) == 4
    lam = np.hypot(coupled["sigma_per_s_eigen"], 2 * np.pi * coupled["freq_hz_eigen"])
    assert (np.abs(coupled["sigma_per_s"] - coupled["sigma_per_s_eigen"]) <= 1e-6 * lam).all()
    other = eigen.eigen_sweep(polynomial, [500.0]).set_index("mode").loc[coupled["mode"], "sigma_per_s"].to_numpy()
    assert np.abs(coupled["sigma_per_s"].to_numpy() - other).max() > 1e-3
