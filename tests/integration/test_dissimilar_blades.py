"""Derive -> generate -> run with a mode, a law and an operating point per blade (spec section 5).

- Identical blades reproduce the time domain of commit a212634, whose
  generated equations held one ``omega1, Psi1, J`` for every blade (the
  reference ``data/identical_blades_a212634.npz`` was recorded there by
  ``data/record_identical_blades.py``): the packed operating point bit for bit,
  the generated equations to rounding, the trajectories and the map's verdicts.
- The nonlinear law with dissimilar blades, linearised by a vanishing
  disturbance (no Coulomb element), is the Floquet analysis of the linear law
  at a vanishing amplitude: the time domain's per-blade factors (``s_k K1..K7``,
  ``d_k h1``, each blade's mode) against Floquet's (``s_k K'``, ``d_k K''``).
"""

import json
from pathlib import Path

import numpy as np
import pytest

from groundres.runtime import contract, floquet, generated, timedomain as td
from groundres.runtime.parameters import Model, time_domain_model

REFERENCE = np.load(Path(__file__).parent / "data" / "identical_blades_a212634.npz")
MODEL = time_domain_model()
TIGHT = {"rtol": 1e-10, "atol": 1e-12}
CASES = {"nonlinear_nonlinear_450": ("nonlinear", "nonlinear", 450.0), "linear_linear_550": ("linear", "linear", 550.0)}


@pytest.mark.parametrize("name", list(CASES))
def test_identical_blades_have_the_operating_point_and_equations_of_one_blade_mode(name):
    law, kinematics, rpm = CASES[name]
    system = td.time_domain_system(MODEL, rpm, elastomer=law, kinematics=kinematics)
    names = contract.TIME_SHARED_PARAMETERS + contract.TIME_BLADE_PARAMETERS
    recorded = [key for key in names if f"{name}_value_{key}" in REFERENCE.files]
    assert set(names) - set(recorded) == {"xhat_c"}  # added since (x_c/L, read by the tangent law's equations only)
    for key in recorded:
        assert np.all(system.values[key] == REFERENCE[f"{name}_value_{key}"]), key  # every blade, bit for bit
    assert np.array_equal(system.J, np.broadcast_to(REFERENCE[f"{name}_J"], system.J.shape))
    mass = generated.load(contract.time_function(law, kinematics, "mass"), "casadi")
    forcing = generated.load(contract.time_function(law, kinematics, "forcing"), "casadi")
    for i, (tau, q, qd) in enumerate(zip(REFERENCE["points_tau"], REFERENCE["points_q"], REFERENCE["points_qd"])):
        np.testing.assert_array_equal(mass(tau, q, system.p).full(), REFERENCE[f"{name}_mass"][i])
        expected = REFERENCE[f"{name}_forcing"][i]
        assert np.abs(forcing(tau, q, qd, system.p).full().ravel() - expected).max() <= 1e-15 * np.abs(expected).max()


def test_identical_blades_give_the_trajectories_and_the_map_of_one_blade_mode(monkeypatch):
    """The equations differ from the reference in the order of their sums only (rounding): CVODES keeps that to 1e-12;
    IDAS's Newton iterations, which stop at a tolerance, amplify it to about 2e-9 at rtol 1e-10. The runs are
    integrated in the calls of the recording, one per window of the decay check (1 and 2 revolutions), not in
    today's fewer calls (2 and 1), whose other restarts differ from it by the integration error (5e-9 here)."""
    from groundres.runtime.timedomain import solver

    monkeypatch.setattr(solver, "_calls", lambda total, points_per_rev, chunk_revs: solver.chunks(total, points_per_rev, chunk_revs))
    linear = td.simulate(MODEL, 550.0, 1.0, revs=3, elastomer="linear", kinematics="linear", solver="cvodes", **TIGHT)
    reference = REFERENCE["linear_linear_550_cvodes"]
    assert np.abs(linear.state - reference).max() <= 1e-12 * np.abs(reference).max()
    nonlinear = td.simulate(MODEL, 450.0, 2.0, revs=3, **TIGHT)
    monkeypatch.undo()
    reference = REFERENCE["nonlinear_nonlinear_450_idas"]
    assert np.abs(nonlinear.state - reference).max() <= 1e-8 * np.abs(reference).max()
    frame = td.stability_map(MODEL, [400.0, 500.0, 600.0], [0.5, 2.0, 8.0], progress=False, revs=40)
    assert list(frame["verdict"]) == list(REFERENCE["map_verdict"])
    np.testing.assert_allclose(frame["growth_rate_per_s"], REFERENCE["map_growth_rate_per_s"], rtol=1e-2)


def test_each_blade_has_its_own_mode_and_elastomer_in_the_nonlinear_law():
    model = MODEL.replace(blade_damping_scale=(0.0, 1.0, 1.0, 0.5), blade_stiffness_scale=(1.0, 1.2, 1.0, 1.0))
    system = td.time_domain_system(model, 500.0)
    nominal = td.time_domain_system(MODEL, 500.0)
    v, w = system.values, nominal.values
    np.testing.assert_array_equal(v["fhat"], w["fhat"] * [0.0, 1.0, 1.0, 0.5])
    assert v["hhat"][0] == 0 and v["hhat"][2] == w["hhat"][2] and v["hhat"][3] == 0.5 * w["hhat"][3]
    np.testing.assert_array_equal(v["alpha3"], w["alpha3"] * [1.0, 1.2, 1.0, 1.0])
    # blade 1's mode is its own (stiffer elastomer: higher frequency, another deformation), the others the nominal one
    assert system.omega1[1] > nominal.omega1[1] and system.Psi1[1] != nominal.Psi1[1]
    assert np.array_equal(system.omega1[[0, 2, 3]], nominal.omega1[[0, 2, 3]])
    assert not np.array_equal(system.J[1], nominal.J[1]) and np.array_equal(system.J[0], nominal.J[0])
    np.testing.assert_allclose(system.deflection_m(np.ones(4)), model.length * system.Psi1)


@pytest.mark.parametrize("kinematics", ["linear", "nonlinear"])
def test_nonlinear_law_of_dissimilar_blades_at_vanishing_amplitude_is_their_floquet_analysis(kinematics):
    rotor = Model(xi1=0.04, zeta_roll=0.20, zeta_pitch=0.0529, F=0.0,
                  blade_damping_scale=(0.0, 1.0, 1.0, 1.0), blade_stiffness_scale=(1.0, 1.0, 0.8, 1.0))
    rpm = 560.0
    largest = floquet.floquet_analysis(rotor.replace(amplitude=1e-9), [rpm]).max_sigma_per_s[0]
    assert largest > 0.1
    run = td.simulate(rotor, rpm, 1e-4, revs=100, kinematics=kinematics, **TIGHT)
    assert run.status == 0
    assert run.verdict.growth_rate_per_s == pytest.approx(largest, rel=2e-2)


def test_a_map_takes_the_factors_through_the_model_and_records_them(tmp_path):
    failed = MODEL.replace(xi1=0.04, zeta_roll=0.2, blade_damping_scale=(0.0, 1.0, 1.0, 1.0))
    out = tmp_path / "map.csv"
    frame = td.stability_map(failed, [560.0], [0.5], out=out, progress=False, revs=40)
    nominal = td.stability_map(failed.replace(blade_damping_scale=None), [560.0], [0.5], progress=False, revs=40)
    assert frame["growth_rate_per_s"][0] > nominal["growth_rate_per_s"][0]
    settings = json.loads(next(tmp_path.glob("*.json")).read_text())
    assert settings["model"]["blade_damping_scale"] == [0.0, 1.0, 1.0, 1.0]
