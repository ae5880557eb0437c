"""The elastomer alone: describing functions against quadrature, hysteresis loops, the CLI."""

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import brentq

from groundres.runtime import elastomer
from groundres.runtime.cli import main
from groundres.runtime.errors import GroundresWarning, ValidationError
from groundres.runtime.parameters import Model

MODEL = Model()
AMPLITUDES_M = np.array([0.25, 0.5, 1.0, 1.5, 2.0, 2.5]) * 1e-3
OMEGA = 25.0  # rad/s; the describing functions do not depend on it


def _fourier_by_quadrature(amplitude_m, nodes=40):
    """``K'``, ``K''`` from 1/(pi X) int f cos, -1/(pi X) int f sin of the generated force.

    Gauss-Legendre on each half cycle, where ``xdot`` has one sign and the force is a
    trigonometric polynomial (degree 7): exact to rounding.
    """
    x, w = np.polynomial.legendre.leggauss(nodes)
    theta = np.concatenate([np.pi / 2 * (x + 1), np.pi / 2 * (x + 3)])
    weight = np.concatenate([w, w]) * np.pi / 2
    X = np.asarray(amplitude_m)[:, None]
    f = elastomer.force(MODEL, X * np.cos(theta), -X * OMEGA * np.sin(theta), OMEGA)
    return (f * np.cos(theta)) @ weight / (np.pi * X[:, 0]), -(f * np.sin(theta)) @ weight / (np.pi * X[:, 0])


def test_exact_describing_functions_equal_fourier_components():
    k_in, k_quad = elastomer.describing_functions(MODEL, AMPLITUDES_M, "exact")
    q_in, q_quad = _fourier_by_quadrature(AMPLITUDES_M)
    assert k_in == pytest.approx(q_in, rel=1e-12)
    assert k_quad == pytest.approx(q_quad, rel=1e-12)


def test_published_differs_by_the_c7_term_exactly():
    k_pub, k_quad_pub = elastomer.describing_functions(MODEL, AMPLITUDES_M, "published")
    q_in, q_quad = _fourier_by_quadrature(AMPLITUDES_M)
    expected = (35 / 64 - 1 / 2) * MODEL.K7 * AMPLITUDES_M**6
    # rounding of K' (about 1e-16 of 2.7e6 N/m) against differences from 6 N/m (0.25 mm)
    assert k_pub - q_in == pytest.approx(expected, rel=1e-7)
    assert k_quad_pub == pytest.approx(q_quad, rel=1e-12)


def test_c7_difference_table():
    """Against the spec's closed form, typed in here: K' = K1 - 3/4 K3 X^2 + 5/8 K5 X^4 - 35/64 K7 X^6."""
    table = elastomer.c7_difference_table(MODEL)
    X = table["amplitude_mm"].to_numpy() * 1e-3
    m = MODEL
    exact = m.K1 - 3 / 4 * m.K3 * X**2 + 5 / 8 * m.K5 * X**4 - 35 / 64 * m.K7 * X**6
    assert table["difference_n_per_m"].to_numpy() == pytest.approx(3 / 64 * m.K7 * X**6, rel=1e-9)
    assert table["relative_difference"].to_numpy() == pytest.approx(3 / 64 * m.K7 * X**6 / exact, rel=1e-9)


@pytest.mark.parametrize("amplitude_mm", [1.5, 2.0])
def test_loop_recovers_describing_functions(amplitude_mm):
    X = amplitude_mm * 1e-3
    samples = 4096
    loop = elastomer.hysteresis_loop(MODEL, X, elastomer.working_frequency(MODEL), samples=samples)
    assert loop.k_in_phase == pytest.approx(loop.k_in_phase_closed, rel=1e-13)
    assert loop.quadrature_error == pytest.approx(loop.k_quadrature / loop.k_quadrature_closed - 1, rel=1e-12)
    # The Coulomb part 4F/(pi X) comes from a midpoint rule of |sin|: factor (h/2)/sin(h/2).
    h = 2 * np.pi / samples
    coulomb = 4 * MODEL.F / (np.pi * X)
    predicted = coulomb * ((h / 2) / np.sin(h / 2) - 1)
    error = loop.k_quadrature - loop.k_quadrature_closed
    assert error == pytest.approx(predicted, rel=1e-4)
    assert abs(error / loop.k_quadrature_closed) < 5e-8
    assert loop.dissipated_j == pytest.approx(np.pi * X**2 * loop.k_quadrature, rel=1e-12)


def test_loop_in_the_x_f_plane_does_not_depend_on_frequency():
    slow = elastomer.hysteresis_loop(MODEL, 1.5e-3, 5.0, samples=512)
    fast = elastomer.hysteresis_loop(MODEL, 1.5e-3, 80.0, samples=512)
    assert fast.force_n == pytest.approx(slow.force_n, rel=1e-12, abs=1e-9)
    assert fast.deflection_m == pytest.approx(slow.deflection_m, rel=1e-12)


def test_working_frequency_is_first_lag_mode_at_nominal_speed():
    assert elastomer.working_frequency(MODEL) == pytest.approx(0.776421 * 32.8, rel=1e-5)


def test_negative_stiffness_onset_near_2_6_mm():
    """The scan of the generated law (to 1e-15 m, at or past the zero) against the roots of the polynomial."""
    onset = elastomer.negative_stiffness_onset(MODEL)
    roots = np.roots([-MODEL.K7, MODEL.K5, -MODEL.K3, MODEL.K1])  # f(x)/x in x^2
    real = roots.real[(abs(roots.imag) < 1e-9 * abs(roots)) & (roots.real > 0)]
    assert -1e-17 <= onset - np.sqrt(real.min()) <= 1.01e-15
    assert onset == pytest.approx(2.611e-3, abs=1e-6)
    assert elastomer.in_phase_zero(MODEL, "exact") == pytest.approx(2.821e-3, abs=1e-6)
    assert elastomer.in_phase_zero(MODEL, "published") == pytest.approx(3.007e-3, abs=1e-6)


@pytest.mark.parametrize("variant", ["exact", "published"])
def test_in_phase_zero_against_brentq(variant):
    """The zero of the generated K'(X) by the scan against SciPy's brentq on the same function, near it."""
    zero = elastomer.in_phase_zero(MODEL, variant)
    root = brentq(lambda X: float(elastomer.describing_functions(MODEL, X, variant)[0]), zero - 1e-6, zero + 1e-6, xtol=1e-18, rtol=1e-15)
    assert -1e-17 <= zero - root <= 1.01e-15


def test_first_zero_finds_the_first_change_of_sign_to_a_femtometre():
    a, b = 1.2345678901234e-3, 1.5e-3 + np.pi * 1e-7
    two = elastomer.first_zero(lambda x: (x - a) * (x - b), 0.01)  # positive, negative from a to b, positive
    assert 0 <= two - a <= 1.01e-15
    assert elastomer.first_zero(lambda x: np.cos(x * 1e3), 0.01) == pytest.approx(np.pi / 2 * 1e-3, abs=1.01e-15)
    assert elastomer.first_zero(lambda x: 1 + x, 0.01) == np.inf
    assert elastomer.first_zero(lambda x: -x, 0.01) == 1e-6  # not positive anywhere: the first point


def test_table_warns_beyond_calibration_and_negative_k_in_phase():
    with pytest.warns(GroundresWarning) as record:
        table = elastomer.describing_table(MODEL, np.array([1.0, 2.0, 2.5, 2.9]))
    assert [str(w.message) for w in record] == table.attrs["warnings"]
    notes = " ".join(table.attrs["warnings"])
    assert "exceed 2 mm" in notes and "2.611 mm" in notes
    assert "K'(X) <= 0 from 2.9 mm" in notes
    assert table["loss_factor"].to_numpy() == pytest.approx(table["k_quadrature_n_per_m"] / table["k_in_phase_n_per_m"])
    calm = elastomer.describing_table(MODEL, np.array([0.5, 1.0, 2.0]))
    assert calm.attrs["warnings"] == []


def test_cli_elastomer_writes_columns(tmp_path, capsys):
    out = tmp_path / "e.csv"
    assert main(["elastomer", "--amplitude-mm", "0.5:2:0.5", "--elastomer", "published", "--out", str(out), "--plot", str(tmp_path / "e.png")]) == 0
    frame = pd.read_csv(out)
    assert list(frame.columns) == ["amplitude_mm", "k_in_phase_n_per_m", "k_quadrature_n_per_m", "loss_factor"]
    k_pub, _ = elastomer.describing_functions(MODEL, frame["amplitude_mm"].to_numpy() * 1e-3, "published")
    assert frame["k_in_phase_n_per_m"].to_numpy() == pytest.approx(k_pub, rel=1e-9)
    assert (tmp_path / "e.png").stat().st_size > 0


@pytest.mark.parametrize("argv, needle", [
    (["elastomer", "--amplitude-mm", "0:2:0.5"], "--amplitude-mm"),
    (["elastomer", "--amplitude-mm", "2:1:0.5"], "--amplitude-mm"),
    (["hysteresis", "--amplitude-mm", "-1"], "--amplitude-mm"),
    (["hysteresis", "--samples", "7"], "--samples"),
    (["hysteresis", "--frequency-rad-s", "0"], "--frequency-rad-s"),
])
def test_cli_bad_input_exits_2(tmp_path, capsys, argv, needle):
    if argv[0] == "elastomer":
        argv = argv + ["--out", str(tmp_path / "x.csv")]
    with pytest.raises(SystemExit) as exit_info:
        code = main(argv)
        raise SystemExit(code)
    assert exit_info.value.code == 2
    assert needle in capsys.readouterr().err


def test_cli_hysteresis_prints_recovery(tmp_path, capsys):
    out = tmp_path / "h.csv"
    assert main(["hysteresis", "--amplitude-mm", "1.5,2", "--samples", "1024", "--out", str(out), "--plot", str(tmp_path / "h.png")]) == 0
    text = capsys.readouterr().out
    assert "1.5" in text and "K'_loop" in text
    frame = pd.read_csv(out)
    assert sorted(frame["amplitude_mm"].unique()) == [1.5, 2.0]
    assert len(frame) == 2048


@pytest.mark.parametrize("call, words", [
    (lambda: elastomer.hysteresis_loop(MODEL, 1.5, OMEGA), "amplitude_m must satisfy 1e-09 <= amplitude_m <= 0.1 m, got 1.5"),
    (lambda: elastomer.hysteresis_loop(MODEL, np.array([1e-3, 2e-3]), OMEGA), "amplitude_m must be one number (one loop)"),
    (lambda: elastomer.hysteresis_loop(MODEL, 1e-3, np.inf), "frequency_rad_s must satisfy 0.001 <= frequency_rad_s <= 1000000 rad/s"),
    (lambda: elastomer.hysteresis_loop(MODEL, 1e-3, OMEGA, samples=4096.0), "samples must be an even integer"),
    (lambda: elastomer.hysteresis_loop(MODEL, 1e-3, OMEGA, samples=1 << 22), "samples must satisfy 16 <= samples <= 1048576"),
    (lambda: elastomer.describing_functions(MODEL, [1e-3, 1e-320]), "amplitude_m must satisfy"),
    (lambda: elastomer.describing_functions(MODEL, 1e-3, "soft"), "variant must be one of exact, published"),
    (lambda: elastomer.describing_table(MODEL, [1e308]), "amplitude_mm must satisfy 1e-06 <= amplitude_mm <= 100 mm"),
    (lambda: elastomer.describing_table(MODEL, "large"), "amplitude_mm must be a number or an array of numbers"),
    (lambda: elastomer.hysteresis_loops(MODEL, [1.5], 1e308), "frequency_rad_s must satisfy"),
])
def test_python_inputs_are_checked_with_python_names_and_units(call, words):
    with pytest.raises(ValidationError) as err:
        call()
    assert words in str(err.value) and "--" not in str(err.value)


def test_loops_in_mm_are_the_loops_in_m():
    loops = elastomer.hysteresis_loops(MODEL, [1.5, 2.0], OMEGA, samples=512)
    for loop, X in zip(loops, (1.5e-3, 2e-3)):
        single = elastomer.hysteresis_loop(MODEL, X, OMEGA, samples=512)
        assert loop.force_n == pytest.approx(single.force_n, rel=1e-15) and loop.amplitude_m == X
    assert elastomer.hysteresis_loops(MODEL, 1.0, samples=16)[0].frequency_rad_s == elastomer.working_frequency(MODEL)


def test_loop_without_friction_or_hysteresis_has_a_finite_error():
    """F = h1 = 0: K'' = 0 in closed form; the quadrature error is then measured against |K' + i K''|."""
    elastic = MODEL.replace(F=0.0, h1=0.0)
    loop = elastomer.hysteresis_loop(elastic, 1.5e-3, OMEGA, samples=512)
    assert loop.k_quadrature_closed == 0.0 and abs(loop.k_quadrature) < 1e-9
    assert abs(loop.quadrature_error) < 1e-15 and abs(loop.in_phase_error) < 1e-13


# --------------------------------------------------------------------------- the tangent law beyond x_c (spec section 5)

TANGENT = MODEL.replace(extrapolation="tangent")


def test_both_extrapolations_agree_exactly_below_x_c():
    X = np.linspace(1e-5, 2e-3, 200)
    rate = np.linspace(-0.1, 0.1, 200)
    for variant in ("exact", "published"):
        np.testing.assert_array_equal(elastomer.describing_functions(TANGENT, X, variant),
                                      elastomer.describing_functions(MODEL, X, variant))
    np.testing.assert_array_equal(elastomer.force(TANGENT, X, rate, OMEGA), elastomer.force(MODEL, X, rate, OMEGA))
    np.testing.assert_array_equal(elastomer.force(TANGENT, -X, rate, OMEGA), elastomer.force(MODEL, -X, rate, OMEGA))
    np.testing.assert_array_equal(elastomer.spring(TANGENT, X), elastomer.spring(MODEL, X))


def test_tangent_law_continues_along_the_polynomial_tangent_at_x_c():
    """sgn(x) [f_s(x_c) + f_s'(x_c) (|x| - x_c)], against the polynomial typed in here."""
    m, x_c = MODEL, 2e-3
    f_c = m.K1 * x_c - m.K3 * x_c**3 + m.K5 * x_c**5 - m.K7 * x_c**7
    slope = m.K1 - 3 * m.K3 * x_c**2 + 5 * m.K5 * x_c**4 - 7 * m.K7 * x_c**6
    x = np.array([2.5e-3, 4e-3, 1e-2, -3e-3])
    f, k = elastomer.spring(TANGENT, x)
    assert f == pytest.approx(np.sign(x) * (f_c + slope * (np.abs(x) - x_c)), rel=1e-12)
    assert k == pytest.approx(np.full(4, slope), rel=1e-12)
    assert slope == pytest.approx(0.8179e6, rel=1e-4)  # spec section 5: about 0.82e6 N/m
    # continuous in force and slope across x_c
    eps = 1e-12
    (f_in, f_out), (k_in, k_out) = elastomer.spring(TANGENT, np.array([x_c - eps, x_c + eps]))
    assert f_out - f_in == pytest.approx(2 * eps * slope, abs=1e-6)
    assert k_out == pytest.approx(k_in, rel=1e-7)


@pytest.mark.parametrize("amplitude_mm", [2.5, 3.0, 5.0, 10.0])
def test_tangent_loop_recovers_its_describing_functions_to_1e_8(amplitude_mm):
    """The law driven in time (hysteresis_loop's route) against the closed form split at theta_c."""
    X = amplitude_mm * 1e-3
    loop = elastomer.hysteresis_loop(TANGENT, X, elastomer.working_frequency(MODEL), samples=4096)
    assert loop.extrapolation == "tangent"
    assert abs(loop.in_phase_error) < 1e-8
    h = 2 * np.pi / 4096
    coulomb_error = 4 * MODEL.F / (np.pi * X) * ((h / 2) / np.sin(h / 2) - 1)  # the midpoint rule of the Coulomb jump
    assert loop.k_quadrature - loop.k_quadrature_closed == pytest.approx(coulomb_error, rel=1e-4)
    assert loop.dissipated_j == pytest.approx(np.pi * X**2 * loop.k_quadrature, rel=1e-12)


@pytest.mark.parametrize("amplitude_mm", [1.5, 3.0, 5.0])
def test_published_tangent_variant_is_the_loop_of_the_law_with_K7_scaled_by_32_35(amplitude_mm):
    X = amplitude_mm * 1e-3
    scaled = TANGENT.replace(K7=MODEL.K7 * 32 / 35)
    loop = elastomer.hysteresis_loop(scaled, X, OMEGA, samples=4096)
    published, _ = elastomer.describing_functions(TANGENT, X, "published")
    assert loop.k_in_phase == pytest.approx(published, rel=1e-8)


def test_tangent_law_has_no_negative_stiffness_and_keeps_k_in_phase_positive():
    assert elastomer.negative_stiffness_onset(TANGENT) == np.inf
    assert elastomer.in_phase_zero(TANGENT, "exact") == np.inf
    assert elastomer.in_phase_zero(TANGENT, "published") == np.inf
    k_in, _ = elastomer.describing_functions(TANGENT, np.geomspace(1e-6, 0.1, 400))
    assert np.all(k_in > 0)
    # towards the tangent's slope at large amplitude
    assert k_in[-1] == pytest.approx(elastomer.spring(TANGENT, 2e-3)[1], rel=0.01)
    with pytest.warns(GroundresWarning) as record:
        table = elastomer.describing_table(TANGENT, np.array([1.0, 2.5, 2.9, 5.0]))
    (note,) = table.attrs["warnings"]
    assert [str(w.message) for w in record] == [note]
    assert "exceed 2 mm" in note and "continues along its tangent" in note and "no negative-stiffness onset" in note
    assert "K' stays positive" in note and "0.8179 MN/m" in note


def test_calibrated_deflection_moves_the_warnings_and_the_tangent():
    model = TANGENT.replace(calibrated_deflection_m=1e-3)
    notes = elastomer.range_warnings(model, np.array([0.5e-3, 1.5e-3]))
    assert len(notes) == 1 and "exceed 1 mm" in notes[0]
    assert elastomer.range_warnings(MODEL.replace(calibrated_deflection_m=3e-3), np.array([2.5e-3])) == []
    f_1, _ = elastomer.spring(MODEL, 1e-3)
    _, k_1 = elastomer.spring(MODEL, 1e-3)
    assert elastomer.spring(model, 1.5e-3)[0] == pytest.approx(f_1 + k_1 * 0.5e-3, rel=1e-12)


@pytest.mark.parametrize("x_c", [1.25e-3, 2.2e-3, 5e-3])
def test_tangent_law_refuses_a_calibrated_deflection_where_the_polynomial_slopes_down(x_c):
    """f_s' <= 0 on (1.170, 1.373) mm and from 2.159 mm: the tangent would be negative stiffness."""
    model = TANGENT.replace(calibrated_deflection_m=x_c)
    for call in (lambda: elastomer.describing_functions(model, 1e-3), lambda: elastomer.force(model, 1e-3, 0.0, OMEGA),
                 lambda: elastomer.equivalent_elastomer(model)):
        with pytest.raises(ValidationError, match=r"calibrated_deflection_m = .* f_s'\(x_c\) there must be > 0") as err:
            call()
        assert err.value.parameter == "calibrated_deflection_m"
    elastomer.describing_functions(MODEL.replace(calibrated_deflection_m=x_c), 1e-3)  # the polynomial law does not mind


@pytest.mark.parametrize("value", [0.0, -2e-3, np.nan, np.inf, 1e308, 5e-5, 0.02])
def test_model_refuses_bad_calibrated_deflection(value):
    with pytest.raises(ValidationError, match="calibrated_deflection_m"):
        Model(calibrated_deflection_m=value)
    with pytest.raises(ValidationError, match="extrapolation must be one of polynomial, tangent, got 'linear'"):
        Model(extrapolation="linear")


def test_equivalent_elastomer_follows_the_extrapolation():
    amplitude = 3e-3 / MODEL.length
    with pytest.raises(ValidationError, match="K'.X. <= 0.*extrapolation = tangent"):
        elastomer.equivalent_elastomer(MODEL, amplitude)
    k_eq, k_quad = elastomer.equivalent_elastomer(TANGENT, amplitude)
    closed, quad = elastomer.describing_functions(TANGENT, 3e-3)
    assert (k_eq, k_quad) == (closed, quad) and k_eq > 0


def test_cli_elastomer_and_hysteresis_follow_extrapolation(tmp_path, capsys):
    out = tmp_path / "e.csv"
    assert main(["elastomer", "--amplitude-mm", "1:5:1", "--extrapolation", "tangent", "--out", str(out),
                 "--plot", str(tmp_path / "e.png")]) == 0
    frame = pd.read_csv(out)
    k_in, _ = elastomer.describing_functions(TANGENT, frame["amplitude_mm"].to_numpy() * 1e-3)
    assert frame["k_in_phase_n_per_m"].to_numpy() == pytest.approx(k_in, rel=1e-9)  # the CSV's 10 digits
    assert "continues along its tangent" in capsys.readouterr().err
    loops = tmp_path / "h.csv"
    assert main(["hysteresis", "--amplitude-mm", "3", "--samples", "256", "--extrapolation", "tangent",
                 "--calibrated-deflection-m", "1.5e-3", "--out", str(loops)]) == 0
    frame = pd.read_csv(loops)
    f = elastomer.force(TANGENT.replace(calibrated_deflection_m=1.5e-3), frame["deflection_mm"] * 1e-3,
                        frame["rate_mm_s"] * 1e-3, elastomer.working_frequency(MODEL))
    assert frame["force_n"].to_numpy() == pytest.approx(f, rel=1e-9, abs=1e-9 * np.abs(f).max())  # the CSV's 10 digits


def test_config_file_sets_the_extrapolation(tmp_path, capsys):
    config = tmp_path / "m.toml"
    config.write_text('extrapolation = "tangent"\ncalibrated_deflection_m = 1.8e-3\n')
    out = tmp_path / "e.csv"
    assert main(["elastomer", "--amplitude-mm", "3", "--config", str(config), "--out", str(out)]) == 0
    capsys.readouterr()
    k_in, _ = elastomer.describing_functions(TANGENT.replace(calibrated_deflection_m=1.8e-3), 3e-3)
    assert pd.read_csv(out)["k_in_phase_n_per_m"].iloc[0] == pytest.approx(k_in, rel=1e-9)
    config.write_text('extrapolation = "tangent"\ncalibrated_deflection_m = 2.5e-3\n')
    assert main(["elastomer", "--amplitude-mm", "3", "--config", str(config), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "calibrated_deflection_m = 0.0025 m" in err and str(config) in err


@pytest.mark.parametrize("command", [["elastomer"], ["hysteresis"], ["frequency-amplitude"], ["eigen", "--rpm", "500"],
                                     ["locations", "--rpm", "500", "--xi1", "0.1", "--xi2", "0.25"]])
@pytest.mark.parametrize("option, value, words", [
    ("--extrapolation", "quadratic", "invalid choice"),
    ("--calibrated-deflection-m", "nan", "--calibrated-deflection-m must be a finite number"),
    ("--calibrated-deflection-m", "inf", "--calibrated-deflection-m must be a finite number"),
    ("--calibrated-deflection-m", "0", "--calibrated-deflection-m must satisfy 0.0001 <= calibrated_deflection_m <= 0.01 m, got 0"),
    ("--calibrated-deflection-m", "-2e-3", "--calibrated-deflection-m must satisfy"),
    ("--calibrated-deflection-m", "1e308", "--calibrated-deflection-m must satisfy"),
])
def test_cli_refuses_bad_law_options_in_one_line(command, option, value, words, tmp_path, capsys):
    code = main(command + [option, value, "--out", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and words in err, err


def test_a_polynomial_law_without_an_onset_says_so_not_inf():
    """A stiffening polynomial (K3 = K7 = 0) has no negative-stiffness onset: the note says so, never 'at inf mm'."""
    stiffening = MODEL.replace(K3=0.0, K7=0.0)
    assert elastomer.negative_stiffness_onset(stiffening) == np.inf
    (note,) = elastomer.range_warnings(stiffening, np.array([3e-3]))
    assert "inf" not in note and "stays positive (no negative-stiffness onset up to 20 mm)" in note
