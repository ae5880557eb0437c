"""The elastomer alone: describing functions against quadrature, hysteresis loops, the CLI."""

import numpy as np
import pandas as pd
import pytest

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
    onset = elastomer.negative_stiffness_onset(MODEL)
    roots = np.roots([-MODEL.K7, MODEL.K5, -MODEL.K3, MODEL.K1])  # f(x)/x in x^2
    real = roots.real[(abs(roots.imag) < 1e-9 * abs(roots)) & (roots.real > 0)]
    assert onset == pytest.approx(np.sqrt(real.min()), rel=1e-10)
    assert onset == pytest.approx(2.611e-3, abs=1e-6)
    assert elastomer.in_phase_zero(MODEL, "exact") == pytest.approx(2.821e-3, abs=1e-6)
    assert elastomer.in_phase_zero(MODEL, "published") == pytest.approx(3.007e-3, abs=1e-6)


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
