"""The report of a configuration other than the seed's (``configuration_report``): Hammond's articulated rotor.

Its sections come from the analysis functions; what is checked here is what the page says against an
independent route: the time-domain map's verdicts against the sign of the Floquet exponents (a
damper inoperative) at the same speeds, and the summary's lines against the analyses' own results.
"""

import re

import numpy as np
import pytest

from groundres.runtime.cli import main
from groundres.runtime.configuration_report import ConfigurationGrids
from groundres.runtime.floquet import floquet_sweep
from groundres.runtime.parameters import load_model
from groundres.runtime.report import run_report

HAMMOND = load_model("hammond1974")
FAILED = HAMMOND.replace(blade_damping_scale=(0.0, 1.0, 1.0, 1.0))


@pytest.fixture(scope="module")
def failed_report(tmp_path_factory):
    """A quick report of Hammond's rotor with blade 0's damper inoperative, on a coarse grid across its unstable range."""
    folder = tmp_path_factory.mktemp("report")
    grids = ConfigurationGrids.make(FAILED, quick=True, rpm=np.arange(150.0, 351.0, 25.0), hub_x0_mm=[10.0, 40.0])
    index = run_report(FAILED, folder, quick=True, grids=grids, progress=False)  # the configuration's studies
    return folder, index.read_text(), grids


def test_the_maps_verdicts_follow_the_sign_of_the_floquet_exponents(failed_report):
    import pandas as pd

    folder, _, grids = failed_report
    frame = pd.read_csv(folder / "stability_map.csv")
    sigma = floquet_sweep(FAILED, grids.map_rpm).groupby("rpm")["sigma_per_s"].max()
    assert (sigma > 0.05).any() and (sigma < -0.05).any()  # the grid crosses the unstable range
    for rpm, rate in sigma.items():
        verdicts = set(frame.loc[frame["rpm"] == rpm, "verdict"])
        if rate > 0.05:
            assert verdicts == {"unstable"}, rpm
        elif rate < -0.05:
            assert verdicts == {"stable"}, rpm


def test_the_page_has_every_study_and_the_summary_says_what_they_found(failed_report):
    folder, page, grids = failed_report
    titles = re.findall(r"<h2 id='[^']+'>([^<]+)</h2>", page)
    assert titles[0].startswith("Summary") and "groundres: ground resonance of the articulated rotor on the translating hub" in page
    assert [t for t in titles[1:] if not t.startswith("Time response")] == [
        "Frequency and damping versus rotor speed", "One damper inoperative",
        "Stability map over rotor speed and initial hub displacement",
        "Design plane: lag_damper_n_m_s_per_rad and hub_damping_y_n_s_per_m"]
    for name in ("eigen.csv", "damper_inoperative_floquet.csv", "stability_map.csv", "design_plane.csv", "time_response_linear.csv"):
        assert (folder / name).is_file()
    # the model has a damper inoperative: the eigen sections are of every damper, the time domain of the model as given
    assert "every damper (eigen)</td><td>stable" in page and "one damper inoperative (Floquet)</td><td><b>unstable" in page
    worst = floquet_sweep(FAILED, grids.rpm).sort_values("sigma_per_s").iloc[-1]
    assert f"Time response at {worst['rpm']:g} rpm" in page


def test_report_command_of_another_configuration(tmp_path, capsys):
    out = tmp_path / "h"
    assert main(["report", "--config", "hammond1974", "--quick", "--rpm", "200:300:50", "--hub-x0-mm", "10:20:10",
                 "--out", str(out)]) == 0
    assert "Design plane: lag_damper_n_m_s_per_rad" in (out / "index.html").read_text()
    capsys.readouterr()
    assert main(["report", "--quick", "--rpm", "200:300:50", "--out", str(tmp_path / "s")]) == 2
    assert "--rpm sets the grid of a report of another configuration" in capsys.readouterr().err
    assert not (tmp_path / "s").exists()


def test_a_configuration_without_its_code_is_refused_before_anything_is_written(tmp_path, monkeypatch, capsys):
    from groundres.runtime.parameters import BearinglessHubModel

    monkeypatch.setenv("GROUNDRES_CACHE", str(tmp_path / "empty"))
    hub = {"hub_mass_x_kg": 4709.2, "hub_mass_y_kg": 1426.2, "hub_stiffness_x_n_per_m": 784078.0, "hub_stiffness_y_n_per_m": 1062624.0,
           "hub_damping_x_n_s_per_m": 6601.4, "hub_damping_y_n_s_per_m": 6934.0}
    BearinglessHubModel(**hub).save(tmp_path / "hub.toml")
    assert main(["report", "--config", str(tmp_path / "hub.toml"), "--quick", "--out", str(tmp_path / "r")]) == 2
    assert "groundres derive --config" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_the_design_plane_on_the_pitch_roll_support_is_the_translating_hubs(tmp_path, monkeypatch):
    """Derived on demand: a fuselage whose inertias, springs and dampers are Hammond's hub's times ``h^2`` moves the hub
    as Hammond's, so its plane of lag damper by roll damping is Hammond's of lag damper by hub damping in y (times ``h^2``),
    point for point, and its least lag damper is the same."""
    import pandas as pd

    from groundres.derive import emit
    from groundres.runtime.configuration_report import design_plane_study

    monkeypatch.setenv("GROUNDRES_CACHE", str(tmp_path / "cache"))
    emit.emit(settings={"rotor": "articulated", "support": "pitch_roll"}, families=("articulated_linear",))
    h = 1.7
    fields = {"hub_mass": "fuselage_{}_inertia_kg_m2", "hub_stiffness": "{}_stiffness_n_m_per_rad", "hub_damping": "{}_damping_n_m_s_per_rad"}
    unit = {"hub_mass": "kg", "hub_stiffness": "n_per_m", "hub_damping": "n_s_per_m"}
    angles = {target.format(angle): getattr(HAMMOND, f"{part}_{axis}_{unit[part]}") * h**2
              for part, target in fields.items() for axis, angle in (("x", "pitch"), ("y", "roll"))}
    pitch_roll = HAMMOND.replace(support="pitch_roll", hub_height_m=h, **angles,
                                 **{f"{p}_{a}_{unit[p]}": None for p in fields for a in ("x", "y")})
    grids = ConfigurationGrids.make(HAMMOND, quick=True, rpm=np.arange(150.0, 351.0, 25.0), hub_x0_mm=[10.0])
    sections = {}
    for name, model in (("hub", HAMMOND), ("angles", pitch_roll)):
        (tmp_path / name).mkdir()
        sections[name] = design_plane_study(model, grids, tmp_path / name)
    hub, angles = (pd.read_csv(tmp_path / name / "design_plane.csv") for name in ("hub", "angles"))
    np.testing.assert_allclose(angles["y"], hub["y"] * h**2, rtol=1e-12)
    np.testing.assert_allclose(angles["max_sigma_per_s"], hub["max_sigma_per_s"], rtol=1e-8, atol=1e-10)
    least = [float(sections[name].numbers[0][1].split(",")[0]) for name in ("hub", "angles")]
    assert least[1] == pytest.approx(least[0], rel=1e-4) and 2500.0 < least[0] < 3500.0
