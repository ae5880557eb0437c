"""Describing-function stability against the time domain, crossing kinds, the linear side of the tangent law, the CLI."""

import json
import subprocess
import sys
import warnings

import numpy as np
import pandas as pd
import pytest

from groundres.runtime import describing_stability as ds
from groundres.runtime import eigen, elastomer
from groundres.runtime.cli import main
from groundres.runtime.errors import GroundresWarning, ValidationError
from groundres.runtime.parameters import Model, time_domain_model

MODEL = time_domain_model()
TANGENT = MODEL.replace(extrapolation="tangent")


def _study(model, rpm, amplitude_mm=ds.DEFAULT_AMPLITUDES_MM):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GroundresWarning)
        return ds.describing_stability(model, rpm, amplitude_mm)


@pytest.fixture(scope="module")
def study():
    return _study(MODEL, [470.0, 500.0, 560.0, 680.0])


# --------------------------------------------------------------------------- crossing kinds, constructed curves

@pytest.mark.parametrize("sigma, kinds", [
    ((np.linspace(0, 4, 41) - 1) * (np.linspace(0, 4, 41) - 2.05) * (np.linspace(0, 4, 41) - 3.05),
     [(10, "threshold"), (20, "limit_cycle"), (30, "unstable_cycle")]),
    ((np.linspace(0, 4, 41) - 1.05) * (np.linspace(0, 4, 41) - 2.05), [(0, "unstable_at_rest"), (10, "limit_cycle"), (20, "unstable_cycle")]),
    (np.linspace(-1, -0.1, 10), []),
    (np.linspace(0.1, 1, 10), [(0, "unstable_at_rest")]),
    (np.array([-1.0, 0.0, 1.0, np.nan, -1.0]), [(1, "threshold")]),  # sigma = 0 is not growing; the curve ends at NaN
])
def test_crossing_kinds_of_constructed_curves(sigma, kinds):
    assert ds.crossing_kinds(sigma) == kinds


# --------------------------------------------------------------------------- the study

def test_crossings_are_zeros_of_sigma_with_the_signs_of_their_kind(study):
    """Each refined D against the tracked eigenanalysis just below and above it (another route than the refinement's)."""
    frame = study.crossings
    assert list(frame.columns) == list(ds.COLUMNS)
    assert set(frame["kind"]) == {"threshold", "limit_cycle"} and frame["mode"].eq("lag_regressive").all()
    for row in frame.itertuples():
        D = row.deflection_mm * 1e-3 * np.array([1 - 1e-6, 1 + 1e-6])
        shapes = eigen.mode_shapes(MODEL, [row.rpm], amplitude=(D / MODEL.length)[:, None])
        below, above = shapes.sigma_per_s.max(axis=-1)[:, 0]
        assert (below < 0 < above) if row.kind == "threshold" else (below > 0 > above)
        assert abs(below + above) < 1e-3 * abs(below - above)  # the zero is midway, to 1e-9 of D
    assert frame.groupby("rpm")["kind"].apply(list).to_dict() == {
        470.0: ["threshold"], 500.0: ["threshold"], 560.0: ["threshold"], 680.0: ["threshold", "limit_cycle"]}


def test_the_curves_are_the_least_stable_mode_of_the_eigenanalysis(study):
    j = 1  # 500 rpm
    i = np.array([0, 9, 39])
    shapes = eigen.mode_shapes(MODEL, [500.0], amplitude=(study.deflection_mm[i] * 1e-3 / MODEL.length)[:, None])
    np.testing.assert_allclose(study.sigma_per_s[i, j], shapes.sigma_per_s[:, 0].max(axis=-1), rtol=1e-12)


def test_polynomial_curves_end_where_k_in_phase_vanishes_and_the_tangent_ones_go_on(study):
    zero = elastomer.in_phase_zero(MODEL) * 1e3
    assert study.end_mm == pytest.approx(2.821, abs=1e-3) and study.end_mm == zero
    last = np.flatnonzero(np.isfinite(study.sigma_per_s[:, 0]))[-1]
    assert study.deflection_mm[last] < zero < study.deflection_mm[last + 1]
    assert np.all(np.isnan(study.sigma_per_s[last + 1:])) and np.all(study.mode[last + 1:] == "")
    assert any("the curves end at D = 2.8 mm" in note for note in study.warnings)
    tangent = _study(TANGENT, [680.0])
    assert tangent.end_mm == np.inf and np.all(np.isfinite(tangent.sigma_per_s))
    assert list(tangent.crossings["kind"]) == ["threshold"]  # the polynomial's limit cycle near 2.7 mm is its artefact
    below = study.deflection_mm <= 2.0
    np.testing.assert_array_equal(tangent.sigma_per_s[below, 0], study.sigma_per_s[below, 3])


def test_default_model_is_the_time_domain_one_and_a_given_model_is_used_as_is():
    default = _study(None, [520.0], [0.5, 1.0])
    assert (default.model.zeta_roll, default.model.zeta_pitch) == (0.082, 0.0529)
    undamped = _study(Model(), [520.0], [0.5, 1.0])
    assert undamped.model.zeta_roll == 0.0 and np.all(undamped.sigma_per_s > default.sigma_per_s)


def test_the_published_baseline_is_unstable_at_rest():
    """Without support damping the linear baseline (about 1 mm) is unstable near 520 rpm (1.68 1/s, docs/eigen.md)."""
    study = _study(Model(), [520.0], [1.0, 1.5])
    (row,) = study.crossings.itertuples()
    assert (row.kind, row.deflection_mm) == ("unstable_at_rest", 1.0) and np.isnan(row.sigma_slope_per_s_per_mm)
    assert study.sigma_per_s[0, 0] == pytest.approx(1.676, abs=2e-3)


def test_roll_amplitude_is_that_of_the_critical_mode_at_the_crossing(study):
    row = study.crossings.iloc[1]  # the threshold at 500 rpm
    D = row.deflection_mm * 1e-3
    shapes = eigen.mode_shapes(MODEL, [row.rpm], amplitude=D / MODEL.length)
    system = eigen.linear_system(MODEL, row.rpm, amplitude=D / MODEL.length)
    x = shapes.vectors[0, :, eigen.MODE_LABELS.index("lag_regressive")]
    blade_harmonic = abs(x[0] + 1j * x[1]) / 2  # regressive: the harmonic at |omega - 1|
    assert row.roll_deg == pytest.approx(np.degrees(abs(x[3])) * D / (MODEL.length * abs(system.Psi1) * blade_harmonic), rel=1e-9)
    assert 1 < row.peak_deflection_mm / row.deflection_mm < 1.05


@pytest.mark.parametrize("call, words", [
    (lambda: ds.describing_stability(MODEL, [500.0], [1.0]), "amplitude_mm must be a one-dimensional, strictly increasing"),
    (lambda: ds.describing_stability(MODEL, [500.0], [2.0, 1.0]), "strictly increasing"),
    (lambda: ds.describing_stability(MODEL, [500.0], [0.0, 1.0]), "amplitude_mm must satisfy 1e-06 <= amplitude_mm <= 100 mm"),
    (lambda: ds.describing_stability(MODEL, [500.0], [1.0, np.nan]), "amplitude_mm must satisfy"),
    (lambda: ds.describing_stability(MODEL, [500.0], [1.0, 1e308]), "amplitude_mm must satisfy"),
    (lambda: ds.describing_stability(MODEL, [500.0], [-1.0, 1.0]), "amplitude_mm must satisfy"),
    (lambda: ds.describing_stability(MODEL, [500.0], [3.0, 4.0]), "K'(D) <= 0 at every amplitude"),
    (lambda: ds.describing_stability(MODEL, [600.0, 500.0], [1.0, 2.0]), "rpm must be one speed"),
    (lambda: ds.describing_stability(MODEL, [np.inf], [1.0, 2.0]), "rpm must satisfy"),
    (lambda: ds.describing_stability(MODEL, [0.0], [1.0, 2.0]), "rpm must satisfy"),
])
def test_bad_input_is_refused_with_the_python_name(call, words):
    with pytest.raises(ValidationError) as err:
        call()
    assert words in str(err.value) and "--" not in str(err.value)


# --------------------------------------------------------------------------- against the time domain

def _fixed_frame(result):
    """``(z_c, z_s, theta_y, theta_x)`` of a run: ``z_c = (2/N) sum_k z_k cos psi_k``, ``psi_k = tau + 2 pi k/N``."""
    lag = result.lag
    N = lag.shape[1]
    psi = result.tau[:, None] + 2 * np.pi * np.arange(N) / N
    return np.column_stack([2 / N * np.sum(lag * np.cos(psi), axis=1), 2 / N * np.sum(lag * np.sin(psi), axis=1),
                            np.radians(result.pitch_deg), np.radians(result.roll_deg)])


def _growth_rates(result):
    """Decay rates (1/s) of a linear response, fitted to its samples.

    The fixed-frame coordinates of a linear, isotropic rotor obey ``q_{n+1} = Phi q_n`` on
    the state ``(q(tau_n), q(tau_n + h))``; ``Phi`` by least squares over the samples, its
    eigenvalues ``mu = e^{lambda h}``, ``sigma = Re(log mu)/h Omega``.
    """
    q = _fixed_frame(result)
    q = q / q.std(axis=0)
    state = np.hstack([q[:-1], q[1:]])
    Phi = state[1:].T @ np.linalg.pinv(state[:-1].T)
    h = result.tau[1] - result.tau[0]
    return np.sort(np.log(np.linalg.eigvals(Phi).astype(complex)).real / h * result.system.Omega)[::-1]


@pytest.mark.parametrize("model, rpm, amplitude_mm", [
    (MODEL, 500.0, 1.0),     # unstable
    (MODEL, 450.0, 0.5),     # stable
    (TANGENT, 560.0, 3.0),   # the tangent law beyond x_c
])
def test_sigma_equals_the_growth_rate_of_a_time_response_of_the_linear_law(model, rpm, amplitude_mm):
    """The describing-function sigma at D against a run of the linear law at K_eq(D), C_eq(D), linear kinematics."""
    from groundres.runtime.timedomain import simulate

    result = simulate(model.replace(amplitude=amplitude_mm * 1e-3 / model.length), rpm, 0.01, revs=40,
                      elastomer="linear", kinematics="linear", rtol=1e-11, atol=1e-16)
    assert result.status == 0
    sigma = _study(model, [rpm], [amplitude_mm, 1.01 * amplitude_mm]).sigma_per_s[0, 0]
    assert _growth_rates(result)[0] == pytest.approx(sigma, rel=1e-8)


def test_roll_relation_holds_on_the_neutral_cycle_in_the_time_domain(study):
    """At a threshold the critical mode is neutral: after the others have decayed, a run of the linear law there
    keeps a constant cycle whose roll over elastomer amplitude is the predicted ``roll_deg / deflection_mm``.

    Amplitudes from Hann-windowed RMS values (the two rotating-frame harmonics of a blade add in
    quadrature: ``sqrt(1 + ratio^2)``, ``ratio = peak/D - 1``).
    """
    from groundres.runtime.timedomain import simulate

    row = study.crossings.iloc[1]
    D = row.deflection_mm * 1e-3
    result = simulate(MODEL.replace(amplitude=D / MODEL.length), row.rpm, 0.05, revs=300,
                      elastomer="linear", kinematics="linear", rtol=1e-10, atol=1e-15)
    points = 32 * 100
    window = np.hanning(points)

    def rms(x):
        return np.sqrt(window @ x[-points:] ** 2 / window.sum())

    ratio = row.peak_deflection_mm / row.deflection_mm - 1
    measured = rms(result.roll_deg) / np.array([rms(d) for d in result.deflection_mm.T]) * np.sqrt(1 + ratio**2)
    np.testing.assert_allclose(measured, row.roll_deg / row.deflection_mm, rtol=1e-5)


# --------------------------------------------------------------------------- the linear side of the tangent law

def test_eigenanalysis_and_its_derivatives_follow_the_extrapolation():
    from groundres.runtime.sensitivity import EigenvalueChain

    beyond = 3e-3 / MODEL.length
    with pytest.raises(ValidationError, match="K'.X. <= 0"):
        eigen.modal_eigenvalues(MODEL, [500.0], amplitude=beyond)
    lam, _ = eigen.modal_eigenvalues(TANGENT, [480.0, 500.0], amplitude=beyond)
    k_eq, _ = elastomer.describing_functions(TANGENT, 3e-3)
    assert eigen.linear_system(TANGENT, 500.0, amplitude=beyond).k_eq == pytest.approx(k_eq, rel=1e-15)
    chain = EigenvalueChain(TANGENT.replace(amplitude=beyond), ["amplitude"], [480.0, 500.0])
    full = chain.evaluate([beyond]).lam[1]  # the state matrix's 8 at 500 rpm
    np.testing.assert_allclose(np.sort_complex(full[full.imag > 0]), np.sort_complex(lam[1]), rtol=1e-10)
    below = 1e-3 / MODEL.length
    np.testing.assert_array_equal(eigen.modal_eigenvalues(TANGENT, [500.0], amplitude=below)[0],
                                  eigen.modal_eigenvalues(MODEL, [500.0], amplitude=below)[0])
    frame = eigen.eigen_sweep(TANGENT.replace(amplitude=beyond), [500.0])
    assert "continues along its tangent" in frame.attrs["warnings"][0]


def test_cli_eigen_takes_the_extrapolation(tmp_path, capsys):
    out = tmp_path / "e.csv"
    assert main(["eigen", "--rpm", "500", "--amplitude", "0.0005", "--out", str(out)]) == 2
    assert "extrapolation = tangent" in capsys.readouterr().err
    assert main(["eigen", "--rpm", "500", "--amplitude", "0.0005", "--extrapolation", "tangent", "--out", str(out)]) == 0
    frame = pd.read_csv(out)
    expected = eigen.eigen_sweep(Model(extrapolation="tangent", amplitude=0.0005), [500.0])
    np.testing.assert_allclose(frame["sigma_per_s"], expected["sigma_per_s"], rtol=1e-9)


# --------------------------------------------------------------------------- the command

def test_cli_writes_the_crossings_of_the_python_function(tmp_path, capsys):
    out, plot = tmp_path / "df.csv", tmp_path / "df.png"
    assert main(["describing-stability", "--rpm", "480:500:20", "--amplitudes-mm", "0.05:3:0.05", "--out", str(out),
                 "--plot", str(plot)]) == 0
    text = capsys.readouterr()
    assert "threshold at 2 speeds" in text.out and "the curves end at D = 2.8 mm" in text.err
    frame = pd.read_csv(out, keep_default_na=False)
    expected = _study(MODEL, [480.0, 500.0], np.arange(1, 61) * 0.05).crossings
    assert list(frame.columns) == list(ds.COLUMNS) and list(frame.columns[:4]) == ["rpm", "deflection_mm", "roll_deg", "kind"]
    np.testing.assert_allclose(frame["deflection_mm"], expected["deflection_mm"], rtol=1e-9)
    assert list(frame["kind"]) == list(expected["kind"])
    assert plot.stat().st_size > 10_000


def test_cli_model_options_override_the_time_domain_damping_and_a_config_is_used_as_given(tmp_path):
    out = tmp_path / "df.csv"
    assert main(["describing-stability", "--rpm", "500", "--amplitudes-mm", "0.1,0.2", "--zeta-roll", "0",
                 "--out", str(out)]) == 0
    config = tmp_path / "m.toml"
    config.write_text("zeta_pitch = 0.01\n")
    assert main(["describing-stability", "--rpm", "500", "--amplitudes-mm", "0.1,0.2", "--config", str(config),
                 "--out", str(out)]) == 0
    expected = _study(Model(zeta_pitch=0.01), [500.0], [0.1, 0.2]).crossings
    np.testing.assert_allclose(pd.read_csv(out)["deflection_mm"], expected["deflection_mm"], rtol=1e-9)


@pytest.mark.parametrize("args, words", [
    (["--amplitudes-mm", "nan"], "--amplitudes-mm nan: every value must be finite"),
    (["--amplitudes-mm", "0:inf:1"], "every value must be finite"),
    (["--amplitudes-mm", "0,1"], "--amplitudes-mm must satisfy 1e-06 <= amplitude_mm <= 100 mm, got 0"),
    (["--amplitudes-mm", "-1,1"], "--amplitudes-mm must satisfy"),
    (["--amplitudes-mm", "1,1e308"], "--amplitudes-mm must satisfy"),
    (["--amplitudes-mm", "2,1"], "--amplitudes-mm must be a one-dimensional, strictly increasing"),
    (["--amplitudes-mm", "1"], "--amplitudes-mm must be a one-dimensional, strictly increasing"),
    (["--rpm", "nan"], "--rpm nan: every value must be finite"),
    (["--rpm", "0"], "--rpm must satisfy 1 <= rpm <= 10000"),
    (["--rpm", "-500"], "--rpm must satisfy 1 <= rpm <= 10000"),
    (["--rpm", "1e308"], "--rpm must satisfy"),
    (["--extrapolation", "cubic"], "invalid choice"),
    (["--calibrated-deflection-m", "nan"], "--calibrated-deflection-m must be a finite number"),
    (["--calibrated-deflection-m", "0"], "--calibrated-deflection-m must satisfy"),
    (["--calibrated-deflection-m", "1e308"], "--calibrated-deflection-m must satisfy"),
    (["--extrapolation", "tangent", "--calibrated-deflection-m", "0.003"], "f_s'(x_c) there must be > 0"),
    (["--zeta-roll", "inf"], "--zeta-roll must be a finite number"),
    (["--zeta-roll", "-1"], "--zeta-roll must satisfy 0 <= zeta_roll < 1"),
    (["--amplitude", "0.0001"], "unrecognized arguments: --amplitude"),
])
def test_cli_refuses_bad_input_in_one_line(args, words, tmp_path, capsys):
    code = main(["describing-stability", "--rpm", "500", "--amplitudes-mm", "0.1,0.2", *args, "--out", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and words in err, err


def test_registering_and_help_import_no_analysis():
    script = """
import json, sys
from groundres.runtime.cli import Parser
from groundres.runtime.cli.describing import register
register(Parser().add_subparsers(parser_class=Parser))
heavy = ("numpy", "pandas", "matplotlib", "scipy", "casadi", "sympy")
print(json.dumps(sorted(m for m in sys.modules if m.split(".")[0] in heavy or m.startswith("groundres.runtime.describing"))))
"""
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert json.loads(result.stdout) == []
