"""The elastomer alone: describing functions against quadrature, hysteresis loops, the CLI."""

import numpy as np
import pandas as pd
import pytest

from groundres.runtime import elastomer
from groundres.runtime.cli import main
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
    table = elastomer.c7_difference_table(MODEL)
    X = table["amplitude_mm"].to_numpy() * 1e-3
    assert table["difference_n_per_m"].to_numpy() == pytest.approx(3 / 64 * MODEL.K7 * X**6, rel=1e-9)
    assert table["relative_difference"].iloc[1] == pytest.approx(7.88e-4, rel=1e-3)  # 1 mm
    assert table["relative_difference"].iloc[4] == pytest.approx(0.4223, rel=1e-3)  # 2.5 mm


@pytest.mark.parametrize("amplitude_mm", [1.5, 2.0])
def test_loop_recovers_describing_functions(amplitude_mm):
    X = amplitude_mm * 1e-3
    samples = 4096
    loop = elastomer.hysteresis_loop(MODEL, X, elastomer.working_frequency(MODEL), samples=samples)
    assert loop.k_in_phase == pytest.approx(loop.k_in_phase_closed, rel=1e-13)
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
    table = elastomer.describing_table(MODEL, np.array([1.0, 2.0, 2.5, 2.9]))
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
