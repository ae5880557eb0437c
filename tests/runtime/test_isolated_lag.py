"""Isolated lag frequency against amplitude: perturbation vs exact vs time integration, and the CLI."""

import numpy as np
import pandas as pd
import pytest

from groundres.runtime import isolated_lag as il
from groundres.runtime.blade_modes import rotating_modes
from groundres.runtime.evaluate import evaluate_mapped
from groundres.runtime.cli import main
from groundres.runtime.errors import GroundresWarning, ValidationError
from groundres.runtime.parameters import Model

MODEL = Model()


@pytest.fixture(scope="module")
def blade():
    return il.isolated_blade(MODEL)


def test_nondimensional_parameters_at_nominal_speed(blade):
    m, L, Omega = MODEL.mass_per_length, MODEL.length, 32.8
    assert blade.Omega == pytest.approx(Omega, rel=1e-12)
    assert blade.alpha == pytest.approx(0.0301, rel=1e-12)
    assert blade.khat == pytest.approx(MODEL.K1 / (m * Omega**2 * L), rel=1e-12)
    assert blade.alpha3 == pytest.approx(MODEL.K3 * L / (m * Omega**2), rel=1e-12)
    assert blade.alpha5 == pytest.approx(MODEL.K5 * L**3 / (m * Omega**2), rel=1e-12)
    assert blade.alpha7 == pytest.approx(MODEL.K7 * L**5 / (m * Omega**2), rel=1e-12)


def test_single_mode_coefficients_are_projections(blade):
    osc = il.single_mode(blade, 1, 7)
    psi = blade.Psi[0]
    assert (osc.w, osc.a3, osc.a5, osc.a7) == pytest.approx(
        (blade.omega[0], blade.alpha3 * psi**4, blade.alpha5 * psi**6, blade.alpha7 * psi**8), rel=1e-13)
    assert il.single_mode(blade, 1, 3).a5 == 0 and il.single_mode(blade, 1, 5).a7 == 0


def test_tip_is_mass_normalised_mode_at_xi_1(blade):
    one = il.isolated_blade(MODEL.replace(modes=1))
    assert abs(one.tip[0]) == pytest.approx(2.0, rel=1e-12)  # the first cantilever function
    # phi_1(1) by the generated basis and the Ritz vector, independently assembled
    modes = rotating_modes(blade.alpha, blade.khat, MODEL.xi1, MODEL.xi2, MODEL.modes)
    (phi,) = evaluate_mapped("cantilever_basis", 1.0)[:1]
    assert blade.tip == pytest.approx(phi[: MODEL.modes] @ modes.vectors, rel=1e-14)


def test_perturbation_against_exact(blade):
    """The generated multiple-scales series against the energy-integral quadrature (two independent routes).

    A complete three-term expansion errs as ``A^8`` (fitted slope at small ``A``), and an
    asymptotic series errs by less than its last retained correction.
    """
    osc = il.single_mode(blade, 1, 7)
    A = np.array([0.002, 0.005, 0.01, 0.02]) / abs(blade.tip[0])
    exact, confined = il.exact_frequency(osc, A)
    assert confined.all()
    error = np.abs(il.perturbation_frequency(osc, A) - exact)
    assert np.all(error < np.abs(il.perturbation_terms(osc, A)[:, -1]))
    assert np.all(np.diff(error) > 0)
    small = np.array([0.0005, 0.001])
    e_small, _ = il.exact_frequency(osc, small)
    slope = np.diff(np.log(np.abs(il.perturbation_frequency(osc, small) - e_small))) / np.log(2)
    assert slope == pytest.approx(8.0, abs=0.05)


def test_perturbation_terms_are_the_orders_of_the_series(blade):
    """``omega_n`` is the ``A^(2n)`` part; ``omega_1`` is the textbook ``-3 a3 A^2/(8 w)``; they sum to the series."""
    osc = il.single_mode(blade, 1, 7)
    A = np.array([0.001, 0.004, 0.012])
    terms = il.perturbation_terms(osc, A)
    assert terms[:, 0] == pytest.approx(-3 * osc.a3 * A**2 / (8 * osc.w), rel=1e-13)
    assert il.perturbation_terms(osc, 2 * A) == pytest.approx(terms * [4, 16, 64], rel=1e-12)
    assert osc.w + terms.sum(axis=1) == pytest.approx(il.perturbation_frequency(osc, A), rel=1e-15)
    cubic = il.single_mode(blade, 1, 3)  # the cubic alone: omega_2 = -15 a3^2 A^4/(256 w^3)
    assert il.perturbation_terms(cubic, A, 3)[:, 1] == pytest.approx(-15 * cubic.a3**2 * A**4 / (256 * cubic.w**3), rel=1e-12)


def test_perturbation_is_empty_where_its_series_is_not_asymptotic():
    """On the command's default grid no negative frequency survives; each empty row has its reason."""
    tips = np.arange(0, 0.0601, 0.002)
    with pytest.warns(GroundresWarning) as record:
        frame = il.frequency_amplitude(MODEL, tips)
    blade = il.isolated_blade(MODEL)
    osc = il.single_mode(blade, 1, 7)
    A = frame["modal_amplitude"].to_numpy()
    raw = il.perturbation_frequency(osc, A)
    terms = il.perturbation_terms(osc, A)
    assert np.any(raw < 0)  # what the series gives out there
    expected_empty = (np.abs(terms[:, 2]) > np.abs(terms[:, 1])) | (raw <= 0)
    kept = frame["omega_perturbation_per_rev"].to_numpy()
    assert np.array_equal(np.isnan(kept), expected_empty) and np.all(kept[~expected_empty] > 0)
    assert expected_empty[tips >= 0.042].all() and not expected_empty[tips <= 0.03].any()
    # where kept and the exact frequency exists, it errs by less than its last retained correction
    both = ~expected_empty & frame["omega_exact_per_rev"].notna().to_numpy()
    assert np.all(np.abs(kept - frame["omega_exact_per_rev"])[both] <= np.abs(terms[both, 2]))
    messages = [str(w.message) for w in record]
    assert messages == frame.attrs["warnings"]
    assert any("not asymptotic" in m for m in messages) and any("frequency <= 0" in m for m in messages)


@pytest.mark.parametrize("kwargs, words", [
    ({"tip_amplitude": [-0.01]}, "tip_amplitude must satisfy tip_amplitude = 0 or 1e-08 <= tip_amplitude <= 1, got -0.01"),
    ({"tip_amplitude": [1e308]}, "tip_amplitude must satisfy"),
    ({"tip_amplitude": [1e-320]}, "tip_amplitude must satisfy"),
    ({"tip_amplitude": [[0.01]]}, "tip_amplitude must be a number or a 1-D array"),
    ({"mode": 0}, "mode must be an integer with 1 <= mode <= 8"),
    ({"mode": 2.0}, "mode must be an integer"),
    ({"order": 4}, "order must be one of 3, 5, 7"),
    ({"rpm": -5.0}, "rpm must satisfy 1 <= rpm <= 10000"),
    ({"rpm": [300.0, 400.0]}, "rpm must be one rotor speed"),
    ({"integrate": 9}, "integrate must be an integer with 0 <= integrate <= 8"),
    ({"integrate": 1, "mode": 2}, "integrate must include mode"),
])
def test_python_errors_name_python_parameters(kwargs, words):
    kwargs = {"tip_amplitude": [0.01], **kwargs}
    with pytest.raises(ValidationError) as err:
        il.frequency_amplitude(MODEL, **kwargs)
    assert words in str(err.value) and "--" not in str(err.value)


def test_numpy_integers_and_a_scalar_amplitude_are_accepted():
    frame = il.frequency_amplitude(MODEL, 0.01, mode=np.int64(1), order=np.int64(5))
    assert len(frame) == 1 and frame["omega_perturbation_per_rev"].notna().all()


def test_one_mode_time_integration_equals_exact(blade):
    osc = il.single_mode(blade, 1, 7)
    for A in (0.002, 0.008, 0.014):
        run = il.free_vibration(blade, float(osc.peak_for_first_harmonic(A)), modes=1)
        assert run.success
        assert run.modal_amplitude == pytest.approx(A, rel=1e-8)
        assert run.frequency == pytest.approx(float(osc.frequency_at_first_harmonic(A)), rel=1e-10)


def test_n_mode_time_integration_against_single_mode_and_coupling(blade):
    """8 modes soften more than the single mode; the harmonic-balance coupling explains it at small A."""
    osc = il.single_mode(blade, 1, 7)
    for A, explained in ((0.001, 2e-3), (0.002, 2e-3)):
        run = il.free_vibration(blade, float(osc.peak_for_first_harmonic(A)), modes=8, periods=12)
        assert run.success
        single = float(osc.frequency_at_first_harmonic(run.modal_amplitude))
        coupling = float(il.coupling_shift(blade, run.modal_amplitude, 8))
        assert run.frequency < single and coupling < 0
        assert abs(run.frequency - single - coupling) < explained * abs(coupling)
        assert abs(run.frequency - single) / single < 3e-4


def test_time_integrated_frequency_reports_escape(blade):
    omega, measured, reasons = il.time_integrated_frequency(blade, np.array([0.0, 0.004, 0.012]), modes=8, periods=8)
    assert omega[0] == blade.omega[0] and np.isfinite(omega[1]) and np.isnan(omega[2])
    assert measured[1] == pytest.approx(0.004, rel=2e-3)
    assert reasons and "static equilibrium" in reasons[0]


def test_frequency_amplitude_frame_marks_unconfined_rows(blade):
    with pytest.warns(GroundresWarning) as record:
        frame = il.frequency_amplitude(MODEL, np.array([0.0, 0.01, 0.03, 0.05]), mode=1, order=7)
    assert [str(w.message) for w in record] == frame.attrs["warnings"]
    assert list(frame.columns) == ["tip_amplitude", "modal_amplitude", "omega_linear_per_rev",
                                   "omega_perturbation_per_rev", "omega_exact_per_rev"]
    assert frame["modal_amplitude"].to_numpy() == pytest.approx(frame["tip_amplitude"] / abs(blade.tip[0]))
    assert frame["omega_exact_per_rev"].iloc[0] == frame["omega_linear_per_rev"].iloc[0]
    assert np.isfinite(frame["omega_exact_per_rev"].iloc[1:3]).all() and np.isnan(frame["omega_exact_per_rev"].iloc[3])
    notes = " ".join(frame.attrs["warnings"])
    assert "omega_exact_per_rev is empty for 1 rows" in notes and "beyond 2 mm" in notes
    assert frame.attrs["tip_at_calibrated_limit"] == pytest.approx(2e-3 / (MODEL.length * abs(blade.Psi[0])) * abs(blade.tip[0]))


def test_mode_2_uses_its_own_projection(blade):
    frame = il.frequency_amplitude(MODEL, np.array([0.02]), mode=2, order=3)
    psi = blade.Psi[1]
    A = 0.02 / abs(blade.tip[1])
    w = blade.omega[1]
    leading = w - 3 * blade.alpha3 * psi**4 * A**2 / (8 * w)
    assert frame["omega_perturbation_per_rev"].iloc[0] == pytest.approx(leading, abs=1e-8)  # the A^4 term is 5e-9
    assert frame["omega_exact_per_rev"].iloc[0] == pytest.approx(frame["omega_perturbation_per_rev"].iloc[0], rel=1e-9)


def test_cli_frequency_amplitude(tmp_path, capsys):
    out = tmp_path / "fa.csv"
    code = main(["frequency-amplitude", "--tip-amplitude", "0:0.05:0.025", "--order", "5", "--out", str(out), "--plot", str(tmp_path / "fa.png")])
    assert code == 0
    frame = pd.read_csv(out)
    assert list(frame.columns) == ["tip_amplitude", "modal_amplitude", "omega_linear_per_rev",
                                   "omega_perturbation_per_rev", "omega_exact_per_rev"]
    assert len(frame) == 3 and frame["omega_exact_per_rev"].notna().all()  # 5th order: hardening, always confined
    assert "beyond 2 mm" in capsys.readouterr().err


def test_cli_frequency_amplitude_empty_exact_is_blank_not_nan(tmp_path, capsys):
    out = tmp_path / "fa.csv"
    assert main(["frequency-amplitude", "--tip-amplitude", "0.05", "--out", str(out)]) == 0
    line = out.read_text().splitlines()[1]
    assert line.endswith(",,") and "nan" not in line.lower()  # neither the perturbation nor the exact value
    assert "omega_exact_per_rev is empty" in capsys.readouterr().err


def test_cli_prints_each_warning_once(tmp_path, capsys):
    assert main(["frequency-amplitude", "--out", str(tmp_path / "fa.csv")]) == 0
    err = capsys.readouterr().err.splitlines()
    assert all(line.startswith("groundres frequency-amplitude: warning: ") for line in err)
    assert len(err) == len(set(err)) == 4  # not asymptotic, frequency <= 0, no confined orbit, beyond 2 mm


@pytest.mark.parametrize("argv, needle", [
    (["--mode", "0"], "--mode"),
    (["--mode", "9"], "--mode"),
    (["--order", "4"], "--order"),
    (["--tip-amplitude", "-0.01"], "--tip-amplitude"),
    (["--rpm", "-5"], "--rpm"),
    (["--integrate", "9"], "--integrate"),
])
def test_cli_frequency_amplitude_bad_input_exits_2(tmp_path, capsys, argv, needle):
    with pytest.raises(SystemExit) as exit_info:
        raise SystemExit(main(["frequency-amplitude", *argv, "--out", str(tmp_path / "x.csv")]))
    assert exit_info.value.code == 2
    assert needle in capsys.readouterr().err


# --------------------------------------------------------------------------- the elastomer's tangent law

TANGENT = MODEL.replace(extrapolation="tangent")


def test_tangent_oscillator_is_the_generated_law_projected_on_the_mode():
    """f(z) = omega^2 z + Psi (f_s(L Psi z)/(m Omega^2 L^2) - khat Psi z) with f_s the generated tangent law."""
    from groundres.runtime import elastomer

    blade = il.isolated_blade(TANGENT)
    osc = il.single_mode(blade, 1, 7)
    psi, L = float(blade.Psi[0]), blade.length
    assert osc.tangent_from == pytest.approx(2e-3 / (L * abs(psi)), rel=1e-15)
    z = np.linspace(-5, 5, 41) * osc.tangent_from
    f_s, _ = elastomer.spring(TANGENT, L * psi * z)
    projected = blade.omega[0] ** 2 * z + psi * (f_s / (MODEL.mass_per_length * blade.Omega**2 * L**2) - blade.khat * psi * z)
    np.testing.assert_allclose(osc.restoring_force(z), projected, rtol=1e-9, atol=1e-12)


def test_frequency_amplitude_with_the_tangent_law(recwarn):
    tip = np.array([0.0, 0.005, 0.01, 0.03, 0.06, 0.2])
    polynomial = il.frequency_amplitude(MODEL, tip, integrate=2)
    tangent = il.frequency_amplitude(TANGENT, tip, integrate=2)
    x_c_tip = tangent.attrs["tip_at_calibrated_limit"]
    inside = tip < 0.8 * x_c_tip  # orbits whose elastomer deflection stays within x_c
    assert inside.sum() == 3
    for column in ("omega_perturbation_per_rev", "omega_exact_per_rev", "omega_time_integration_per_rev"):
        # the same law on these orbits (the peaks' root finding brackets differently: 1e-13)
        np.testing.assert_allclose(tangent[column][inside], polynomial[column][inside], rtol=1e-12)
        assert tangent[column][~inside].isna().all() != (column == "omega_exact_per_rev")
    # the tangent law confines every orbit; its frequency settles towards the tangent's
    exact = tangent["omega_exact_per_rev"].to_numpy()
    assert np.all(np.isfinite(exact)) and np.all(np.diff(exact) < 0)
    assert polynomial["omega_exact_per_rev"][~inside].isna().any()
    notes = " ".join(tangent.attrs["warnings"])
    assert "take the elastomer past x_c = 2 mm, where the tangent law leaves the polynomial" in notes
    assert "the elastomer deflection passes x_c = 2 mm" in notes
    assert "beyond it the law continues along its tangent (extrapolation = tangent)" in notes
    assert "turns negative" not in notes


def test_cli_frequency_amplitude_takes_the_extrapolation(tmp_path, capsys):
    out = tmp_path / "fa.csv"
    assert main(["frequency-amplitude", "--tip-amplitude", "0.01,0.1", "--extrapolation", "tangent", "--out", str(out),
                 "--plot", str(tmp_path / "fa.png")]) == 0
    frame = pd.read_csv(out)
    assert frame["omega_exact_per_rev"].notna().all() and frame["omega_perturbation_per_rev"].isna().tolist() == [False, True]
