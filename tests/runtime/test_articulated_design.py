"""Stability planes and optimization of the articulated rotor (Hammond 1974) against independent routes.

- the plane's vectorized eigenanalysis (fields given at points, ties) against
  ``eigen_sweep`` of each point's model (``ArticulatedModel.replace``);
- the plane at Hammond's dampers and without any against the numbers of the
  Floquet analysis (``docs/articulated.md``, a time integration);
- the least lag damper of ``optimize_design`` (IPOPT, derivatives by CasADi)
  against a bisection on ``c_lag`` of ``eigen_sweep``;
- the derivatives of ``ArticulatedEigenvalueChain`` (CasADi AD of the
  serialized generated functions, eigenvector formula) against central
  differences of the eigenvalues of ``articulated.linear_system`` (compiled C).
"""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import brentq

from groundres.runtime import articulated, eigen
from groundres.runtime.cli import main
from groundres.runtime.errors import ValidationError
from groundres.runtime.optimize import optimize_design
from groundres.runtime.parameters import Model, load_model
from groundres.runtime.plane import speed_sweeps, stability_plane
from groundres.runtime.sensitivity import ArticulatedEigenvalueChain, eigenvalue_chain

HAMMOND = load_model("hammond1974")
RPM = np.arange(100.0, 400.1, 5.0)
C_LAG, C_X = "lag_damper_n_m_s_per_rad", "hub_damping_x_n_s_per_m"
#: Hammond's C_y = C_x / 2.
TIE = "hub_damping_y_n_s_per_m=0.5*hub_damping_x_n_s_per_m"


def _worst_of_sweep(model, rpm=RPM):
    """Largest sigma over every speed and mode of ``eigen_sweep`` (the per-model route), its rpm and mode."""
    sweep = eigen.eigen_sweep(model, rpm)
    row = sweep.loc[sweep["sigma_per_s"].idxmax()]
    return row["sigma_per_s"], row["rpm"], row["mode"], sweep


def test_plane_equals_sweeps_of_replaced_models():
    frame = stability_plane(HAMMOND, RPM, C_LAG, [0.0, 2500.0, 4067.5], C_X, [0.0, 51078.7], ties=[TIE])
    labels = ("lag_regressive", "lag_progressive", "hub_x", "hub_y", "lag_collective", "lag_differential")
    assert [c for c in frame.columns if c.startswith("max_sigma_") and c != "max_sigma_per_s"] == [f"max_sigma_{m}_per_s" for m in labels]
    assert frame["valid"].all() and frame.attrs["warnings"] == []
    for row in frame.itertuples():
        model = HAMMOND.replace(lag_damper_n_m_s_per_rad=row.x, hub_damping_x_n_s_per_m=row.y, hub_damping_y_n_s_per_m=0.5 * row.y)
        sigma, rpm, mode, sweep = _worst_of_sweep(model)
        assert row.hub_damping_y_n_s_per_m == pytest.approx(0.5 * row.y)
        assert row.max_sigma_per_s == pytest.approx(sigma, rel=1e-10, abs=1e-12)
        assert (row.rpm_at_max, row.mode_at_max) == (rpm, mode)
        per_mode = sweep.groupby("mode")["sigma_per_s"].max()
        for label in labels:
            assert getattr(row, f"max_sigma_{label}_per_s") == pytest.approx(per_mode[label], rel=1e-10, abs=1e-12)
    assert frame.attrs["eigen_evaluations"] == 6 * RPM.size


def test_hammond_on_the_plane_is_what_floquet_gives():
    """Every damper: stable, worst -0.330 1/s at 250 rpm; no damper at all: unstable exactly inside Floquet's ranges."""
    frame = stability_plane(HAMMOND, RPM, C_LAG, [0.0, HAMMOND.lag_damper_n_m_s_per_rad], C_X, [0.0, HAMMOND.hub_damping_x_n_s_per_m],
                            ties=[TIE]).set_index(["x", "y"])
    every = frame.loc[(HAMMOND.lag_damper_n_m_s_per_rad, HAMMOND.hub_damping_x_n_s_per_m)]
    assert (round(every["max_sigma_per_s"], 3), every["rpm_at_max"], every["mode_at_max"]) == (-0.330, 250.0, "lag_regressive")
    none = frame.loc[(0.0, 0.0)]
    assert (round(none["max_sigma_per_s"], 3), none["rpm_at_max"]) == (1.884, 255.0)
    # the speeds of the 5-rpm grid where the undamped rotor grows are those inside Floquet's 134.89-183.78 and 200.63-305.95 rpm
    undamped = speed_sweeps(HAMMOND, RPM, {C_LAG: [0.0], C_X: [0.0], "hub_damping_y_n_s_per_m": [0.0]}).worst_per_speed()[0]
    floquet = ((RPM > 134.89) & (RPM < 183.78)) | ((RPM > 200.63) & (RPM < 305.95))
    np.testing.assert_array_equal(undamped > 1e-6, floquet)
    assert np.abs(undamped[~floquet]).max() < 1e-9  # neutral outside: no damper at all


def test_points_that_break_a_constraint_are_invalid_with_a_reason():
    """S_b^2 <= m_b I_b (S_b 330 kg m > 320.8), and a tie that makes the y damper negative."""
    frame = stability_plane(HAMMOND, RPM, "blade_first_moment_kg_m", [289.1, 330.0], C_X, [0.0, 50000.0],
                            ties=["hub_damping_y_n_s_per_m=-0.5*hub_damping_x_n_s_per_m"]).set_index(["x", "y"])
    assert frame.loc[(289.1, 0.0), "valid"]
    for point, words in (((330.0, 0.0), "S_b^2 <= m_b I_b"), ((289.1, 50000.0), "hub_damping_y_n_s_per_m must satisfy 0 <=")):
        row = frame.loc[point]
        assert not row["valid"] and words in row["reason"] and np.isnan(row["max_sigma_per_s"]) and row["mode_at_max"] == ""


@pytest.mark.parametrize("model, name, owner", [
    (HAMMOND, "xi1", "a field of rotor = bearingless, not of this model's rotor = articulated with support = hub_xy"),
    (HAMMOND, "hub_height_m", "a field of support = pitch_roll of rotor = articulated"),
    (Model(), C_LAG, "a field of rotor = articulated, not of this model's rotor = bearingless with support = pitch_roll"),
])
def test_a_field_of_another_configuration_is_named_with_it(model, name, owner):
    own = C_X if model is HAMMOND else "zeta_roll"
    for call in (lambda: stability_plane(model, RPM, name, [0.1, 0.2], own, [0.0, 0.1]),
                 lambda: optimize_design(model, RPM, {name: (0.1, 0.2)}),
                 lambda: stability_plane(model, RPM, own, [0.0, 0.1], "blade_damping_scale", [1.0], ties=[f"{name}=2*{own}"])):
        with pytest.raises(ValidationError, match=owner) as info:
            call()
        assert name in info.value.parameters or info.value.parameters == ("ties",)


def _least_lag_damper_by_bisection(margin):
    """The c_lag where the worst sigma of ``eigen_sweep`` over RPM crosses -margin (Brent on [0, 6000], where it falls monotonically)."""
    return brentq(lambda c: _worst_of_sweep(HAMMOND.replace(lag_damper_n_m_s_per_rad=c))[0] + margin, 0.0, 6000.0, xtol=1e-6)


@pytest.mark.parametrize("margin", [0.0, 0.1])
def test_least_lag_damper_for_a_margin_is_the_bisections(margin):
    result = optimize_design(HAMMOND, RPM, {C_LAG: (0.0, 10000.0)}, minimize=C_LAG, margin=margin, grid_points=9, starts=2)
    least = _least_lag_damper_by_bisection(margin)
    assert result.feasible and result.optimum[C_LAG] == pytest.approx(least, rel=1e-5)
    assert result.worst_sigma_per_s == pytest.approx(_worst_of_sweep(HAMMOND.replace(lag_damper_n_m_s_per_rad=result.optimum[C_LAG]))[0],
                                                     rel=1e-10)
    assert result.mode_at_worst == "lag_regressive" and 245 <= result.rpm_at_worst <= 260


def _eigenvalues(model, rpm, values):
    """The coupled system's eight and the collective lag's two eigenvalues of ``articulated.linear_system`` (compiled C)."""
    _, M, C, K, M0, C0, K0 = articulated.linear_system(model, rpm, **values)
    return np.concatenate([np.linalg.eigvals(eigen.state_matrix(M, C, K)), np.linalg.eigvals(eigen.state_matrix(M0, C0, K0))], axis=-1)


def _central_differences(model, rpm, names, p, reference, ties=lambda v: v, relative=1e-6):
    """``d lambda/d p_i`` by central differences, each perturbed eigenvalue matched to the nearest of ``reference``."""
    columns = []
    for i in range(len(p)):
        h = relative * abs(p[i])
        matched = []
        for q in (p + h * np.eye(len(p))[i], p - h * np.eye(len(p))[i]):
            lam = _eigenvalues(model, rpm, ties(dict(zip(names, q))))
            matched.append(np.take_along_axis(lam, np.argmin(np.abs(lam[:, None, :] - reference[:, :, None]), axis=-1), axis=-1))
        columns.append((matched[0] - matched[1]) / (2 * h))
    return np.stack(columns, axis=-1)


def test_chain_derivatives_equal_central_differences():
    """Every kind of field: dampers (with Hammond's tie), springs, masses, the blade, the uniform damper factor; 4 speeds."""
    names = (C_LAG, C_X, "hub_stiffness_y_n_per_m", "hub_mass_x_kg", "blade_first_moment_kg_m", "blade_inertia_kg_m2",
             "hinge_offset_m", "lag_spring_n_m_per_rad", "blade_damping_scale")
    model = HAMMOND.replace(lag_spring_n_m_per_rad=2.0e4, blade_damping_scale=[0.9] * 4)
    rpm = np.array([150.0, 200.0, 255.0, 350.0])
    p = np.array([getattr(model, n) for n in names[:-1]] + [0.9])
    chain = eigenvalue_chain(model, names, rpm, ties=[TIE])
    assert isinstance(chain, ArticulatedEigenvalueChain)
    derivatives = chain.evaluate(p)

    def tie(values):
        return {**values, "hub_damping_y_n_s_per_m": 0.5 * values[C_X]}

    _, M, C, K, *_ = articulated.linear_system(model, rpm, **tie(dict(zip(names, p))))
    for ours, theirs in ((derivatives.M, M), (derivatives.C, C), (derivatives.K, K)):
        np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-12 * np.abs(theirs).max())

    fd = _central_differences(model, rpm, names, p, derivatives.lam, ties=tie)
    for i, name in enumerate(names):
        ad = derivatives.dlam[..., i]
        assert np.abs(ad).max() > 0, name
        assert np.abs(fd[..., i] - ad).max() <= 1e-6 * np.abs(ad).max(), name
    # one eigenvalue per mode: the four coupled modes and the collective lag
    assert derivatives.lam[0, derivatives.oscillatory()[0]].imag.min() > 0


def test_optimum_of_two_dampers_beats_the_plane():
    """The least worst sigma over c_lag x C_x (C_y = C_x/2): no better than the plane's best point of a 0.5 kN grid, and checked by a sweep."""
    plane = stability_plane(HAMMOND, RPM, C_LAG, np.arange(0.0, 8001.0, 500.0), C_X, np.arange(0.0, 80001.0, 5000.0), ties=[TIE])
    best = plane.loc[plane["max_sigma_per_s"].idxmin()]
    result = optimize_design(HAMMOND, RPM, {C_LAG: (0.0, 8000.0), C_X: (0.0, 80000.0)}, ties=[TIE])
    assert result.worst_sigma_per_s <= best["max_sigma_per_s"] + 1e-9
    assert result.tied["hub_damping_y_n_s_per_m"] == pytest.approx(0.5 * result.optimum[C_X])
    model = HAMMOND.replace(**result.optimum, **result.tied)
    assert result.worst_sigma_per_s == pytest.approx(_worst_of_sweep(model)[0], rel=1e-10)
    assert result.eigen_evaluations < plane.attrs["eigen_evaluations"] / 3


def test_plane_and_optimize_commands(tmp_path, capsys):
    out = tmp_path / "plane.csv"
    code = main(["plane", "--config", "hammond1974", "--rpm", "100:400:10", "--x", f"{C_LAG}=0:4000:2000", "--y", f"{C_X}=0:50000:50000",
                 "--tie", TIE, "--out", str(out), "--plot", str(tmp_path / "plane.png")])
    assert code == 0 and (tmp_path / "plane.png").stat().st_size > 0
    frame = pd.read_csv(out, keep_default_na=False, na_values=[""])
    assert list(frame.columns[:8]) == ["x", "y", "max_sigma_per_s", "rpm_at_max", "mode_at_max", "freq_hz_at_max", "x_name", "y_name"]
    assert {"hub_damping_y_n_s_per_m", "max_sigma_hub_y_per_s", "rpm_at_max_lag_collective"} <= set(frame.columns)
    assert len(frame) == 6 and frame["valid"].all()
    capsys.readouterr()
    code = main(["optimize", "--config", "hammond1974", "--rpm", "100:400:10", "--vary", f"{C_LAG}=0:10000", "--minimize", C_LAG,
                 "--margin", "0.1", "--grid", "9", "--starts", "2", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["feasible"] and data["worst_sigma_per_s"] <= -0.1 + 1e-6 and data["mode_at_worst"] == "lag_regressive"


@pytest.mark.parametrize("command, args, words", [
    ("plane", ["--x", "xi1=0.1:0.2:0.1", "--y", f"{C_X}=0:1:1"], "--x: 'xi1' is a field of rotor = bearingless"),
    ("plane", ["--x", f"{C_LAG}=0:1:1", "--y", f"{C_X}=0:1:1", "--tie", "zeta_pitch=0.5*hub_damping_x_n_s_per_m"],
     "--tie: 'zeta_pitch' is a field of support = pitch_roll of rotor = bearingless"),
    ("plane", ["--x", f"{C_LAG}=0:1:1", "--y", f"{C_X}=0:1:1", "--xi1", "0.1"], "--xi1"),
    ("optimize", ["--vary", f"{C_LAG}=-1:100"], f"--vary: {C_LAG} = -1 is outside the field's range 0 <= {C_LAG} <= 1e+09"),
    ("optimize", ["--vary", "hub_stiffness_x_n_per_m=0:100"], "hub_stiffness_x_n_per_m = 0 is outside the field's range 0 < hub_stiffness_x_n_per_m"),
    ("optimize", ["--vary", "zeta_roll=0:0.5"], "--vary: 'zeta_roll' is a field of support = pitch_roll of rotor = bearingless"),
])
def test_bad_input_is_one_line_and_exit_2(command, args, words, tmp_path, capsys):
    out = ["--out", str(tmp_path / "p.csv")] if command == "plane" else []
    code = main([command, "--config", "hammond1974", "--rpm", "100:400:50", *args, *out])
    err = capsys.readouterr().err
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1


def test_help_mentions_the_articulated_rotor(capsys):
    for command in ("plane", "optimize"):
        assert main([command, "--help"]) == 0
        text = " ".join(capsys.readouterr().out.split())
        assert "articulated rotor" in text and "hammond1974" in text and "lag_damper_n_m_s_per_rad" in text


def _pitch_roll_equivalent():
    path = Path(__file__).with_name("test_articulated.py")
    spec = importlib.util.spec_from_file_location("articulated_tests", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.pitch_roll_equivalent


def test_on_the_pitch_roll_support_the_plane_and_derivatives_are_the_hubs(tmp_path, monkeypatch):
    """Derived on demand: the fuselage moving the hub as Hammond's hub moves (h = 1.7 m) has the hub's plane and derivatives."""
    from groundres.derive import emit

    monkeypatch.setenv("GROUNDRES_CACHE", str(tmp_path))
    emit.emit(settings={"rotor": "articulated", "support": "pitch_roll"})
    h, rpm = 1.7, np.arange(120.0, 380.1, 20.0)
    angles = _pitch_roll_equivalent()(HAMMOND, h)
    on_hub = stability_plane(HAMMOND, rpm, C_LAG, [0.0, 3000.0], C_X, [0.0, 51078.7], ties=[TIE])
    on_angles = stability_plane(angles, rpm, C_LAG, [0.0, 3000.0], "pitch_damping_n_m_s_per_rad", [0.0, 51078.7 * h**2],
                                ties=["roll_damping_n_m_s_per_rad=0.5*pitch_damping_n_m_s_per_rad"])
    np.testing.assert_allclose(on_angles["max_sigma_per_s"], on_hub["max_sigma_per_s"], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(on_angles["max_sigma_body_roll_per_s"], on_hub["max_sigma_hub_y_per_s"], rtol=1e-9, atol=1e-9)
    d_hub = eigenvalue_chain(HAMMOND, [C_LAG, C_X], rpm).evaluate([3000.0, 51078.7])
    d_angles = eigenvalue_chain(angles, [C_LAG, "pitch_damping_n_m_s_per_rad"], rpm).evaluate([3000.0, 51078.7 * h**2])
    # each mode's eigenvalue on the angles matched to the hub's nearest; d/d c_lag alike, d/d (C_x h^2) is d/d C_x over h^2
    lam_a, lam_b = (np.take_along_axis(d.lam, d.oscillatory(), -1) for d in (d_angles, d_hub))
    dsigma_a, dsigma_b = (np.take_along_axis(d.dsigma_per_s, d.oscillatory()[..., None], 1) for d in (d_angles, d_hub))
    nearest = np.argmin(np.abs(lam_b[:, :, None] - lam_a[:, None, :]), axis=-1)
    np.testing.assert_allclose(np.take_along_axis(lam_a, nearest, -1), lam_b, rtol=1e-9)
    matched = np.take_along_axis(dsigma_a, nearest[..., None], 1) * np.array([1.0, h**2])
    np.testing.assert_allclose(matched, dsigma_b, rtol=1e-7, atol=1e-9 * np.abs(dsigma_b).max())
