"""The bearingless rotor on the translating hub (``BearinglessHubModel``): its eigen, Floquet and time-domain analyses against the seed's.

The seed's fuselage moves the hub in the rotor plane only, by ``xi_h L (theta_y, -theta_x)``: a
translating hub with the fuselage's own pitch (roll) inertia, landing-gear spring and damper
over ``(xi_h L)^2`` in x (y) is the same system (``tests/derive/test_bearingless_hub_xy.py``
checks the equations symbolically); its modes must be the seed's, pitch as ``hub_x`` and roll as
``hub_y``, and its nonlinear time response the seed's with ``(x, y) = xi_h L (theta_y, -theta_x)``.
The hub's generated code is not shipped: it is derived into a temporary cache.
"""

import math

import numpy as np
import pytest

from groundres.runtime.cli import main
from groundres.runtime.eigen import eigen_sweep
from groundres.runtime.errors import ValidationError
from groundres.runtime.parameters import BearinglessHubModel, Model, load_model

SEED = Model(zeta_roll=0.05, zeta_pitch=0.03)


def hub_equivalent(model):
    """The ``BearinglessHubModel`` whose hub moves as ``model``'s fuselage moves it (module docstring), in SI."""
    rotor = {k: v for k, v in model.to_dict().items() if k in {f for f in BearinglessHubModel.__dataclass_fields__}}
    mL, h2, N = model.mass_per_length * model.length, model.xi_h**2, model.blades
    hub = {}
    for axis, inertia, frequency, zeta in (("x", model.I_y, model.pitch_frequency_hz, model.zeta_pitch),
                                          ("y", model.I_x, model.roll_frequency_hz, model.zeta_roll)):
        w = 2 * math.pi * frequency
        hub[f"hub_mass_{axis}_kg"] = (inertia - N * h2) / h2 * mL
        hub[f"hub_stiffness_{axis}_n_per_m"] = inertia * w**2 / h2 * mL
        hub[f"hub_damping_{axis}_n_s_per_m"] = 2 * zeta * w * inertia / h2 * mL
    return BearinglessHubModel(**rotor, **hub)


@pytest.fixture(scope="module")
def derived(tmp_path_factory):
    """The hub's set of generated code, derived into a cache of this module's (the families eigen and floquet need)."""
    from groundres.derive import emit

    cache = tmp_path_factory.mktemp("cache")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("GROUNDRES_CACHE", str(cache))
        emit.emit(settings={"rotor": "bearingless", "support": "hub_xy"},
                  families=("elastomer", "blade", "rotor_fuselage_linear", "time_domain"))
        yield cache


def test_the_hub_moved_as_the_fuselage_moves_it_has_the_seeds_modes(derived, monkeypatch):
    monkeypatch.setenv("GROUNDRES_CACHE", str(derived))
    rpm = np.arange(250.0, 701.0, 50.0)
    seed, hub = eigen_sweep(SEED, rpm), eigen_sweep(hub_equivalent(SEED), rpm)
    renamed = {"body_pitch": "hub_x", "body_roll": "hub_y"}
    assert list(hub["mode"]) == [renamed.get(m, m) for m in seed["mode"]]
    assert list(hub.columns) == ["rpm", "mode", "freq_hz", "sigma_per_s", "damping_ratio", "lag_fraction", "hub_x_fraction", "hub_y_fraction"]
    for column in ("freq_hz", "sigma_per_s", "damping_ratio", "lag_fraction"):
        np.testing.assert_allclose(hub[column], seed[column], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(hub["hub_x_fraction"], seed["pitch_fraction"], atol=1e-9)
    np.testing.assert_allclose(hub["hub_y_fraction"], seed["roll_fraction"], atol=1e-9)
    assert seed.sigma_per_s.max() > 0  # the seed's ground resonance is in the comparison


def test_model_file_and_cli(derived, monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("GROUNDRES_CACHE", str(derived))
    model = hub_equivalent(SEED)
    model.save(tmp_path / "hub.toml")
    assert load_model(tmp_path / "hub.toml") == model
    assert main(["eigen", "--config", str(tmp_path / "hub.toml"), "--rpm", "400:600:100", "--out", str(tmp_path / "m.csv")]) == 0
    assert "hub_x_fraction" in (tmp_path / "m.csv").read_text().splitlines()[0]
    text = (tmp_path / "hub.toml").read_text().replace("hub_damping_y_n_s_per_m", "I_x")
    (tmp_path / "bad.toml").write_text(text)
    with pytest.raises(ValidationError, match=r"I_x \(support = pitch_roll of rotor = bearingless\)"):
        load_model(tmp_path / "bad.toml")
    assert main(["simulate", "--config", str(tmp_path / "hub.toml"), "--rpm", "400", "--roll0-deg", "1", "--out", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err
    assert "--roll0-deg is the pitch/roll support's" in err and "rotor = bearingless with support = hub_xy" in err and "--hub-x0-mm" in err
    assert main(["floquet", "--config", str(tmp_path / "hub.toml"), "--rpm", "400:600:100", "--blade-damping", "0,1,1,1",
                 "--out", str(tmp_path / "f.csv")]) == 0
    assert "hub_x_fraction" in (tmp_path / "f.csv").read_text().splitlines()[0]


def test_the_hub_fields_are_required_and_checked():
    with pytest.raises(ValidationError, match=r"hub_mass_x_kg is missing: rotor = bearingless with support = hub_xy needs it"):
        BearinglessHubModel()
    good = hub_equivalent(SEED)
    with pytest.raises(ValidationError, match="hub_stiffness_x_n_per_m must satisfy"):
        good.replace(hub_stiffness_x_n_per_m=-1.0)
    with pytest.raises(ValidationError, match="a field of support = pitch_roll of rotor = bearingless"):
        good.I_x


def test_floquet_of_the_hub_moved_as_the_fuselage_moves_it_is_the_seeds(derived, monkeypatch):
    """Blade 0's damper inoperative: the Floquet exponents of the hub equivalent to the seed's fuselage are the seed's (the
    hub's rotating-frame equations derived with its own energies); with identical blades they are its eigenvalues."""
    from groundres.runtime import floquet

    monkeypatch.setenv("GROUNDRES_CACHE", str(derived))
    rpm = [450.0, 520.0, 600.0]
    failed = SEED.replace(blade_damping_scale=[0.0, 1.0, 1.0, 1.0])
    seed, hub = floquet.floquet_sweep(failed, rpm), floquet.floquet_sweep(hub_equivalent(failed), rpm)
    assert "hub_x_fraction" in hub.columns and "roll_fraction" not in hub.columns
    for speed in rpm:
        a, b = (f[f["rpm"] == speed].sort_values("sigma_per_s") for f in (seed, hub))
        np.testing.assert_allclose(b["sigma_per_s"], a["sigma_per_s"], rtol=1e-7, atol=1e-8)
        np.testing.assert_allclose(b["freq_hz"], a["freq_hz"], rtol=1e-7, atol=1e-8)
    assert hub["sigma_per_s"].max() > 0
    every = hub_equivalent(SEED)
    coupled = floquet.floquet_sweep(every, rpm)
    labels = ["lag_regressive", "lag_progressive", "hub_x", "hub_y"]
    coupled = coupled[coupled["mode"].isin(labels)].sort_values(["rpm", "mode"])
    linear = eigen_sweep(every, rpm)
    linear = linear[linear["mode"].isin(labels)].sort_values(["rpm", "mode"])
    np.testing.assert_allclose(coupled["sigma_per_s"], linear["sigma_per_s"], rtol=1e-6, atol=1e-8)


TIME_DOMAIN = Model(zeta_roll=0.082, zeta_pitch=0.0529)  # the time-domain studies' landing-gear damping


@pytest.mark.parametrize("rpm, elastomer", [(450.0, "nonlinear"), (600.0, "nonlinear"), (600.0, "linear")])
def test_time_response_of_the_hub_moved_as_the_fuselage_moves_it_is_the_seeds(derived, monkeypatch, rpm, elastomer):
    """The nonlinear equations (nonlinear elastomer and kinematics) of the two supports, each from its own energies: the seed
    from 1 deg of roll, the equivalent hub from ``y0 = -xi_h L theta_x(0)``; the same motion to the integration's tolerance
    (tight: the supports' coordinates differ in scale), the same verdict (stable at 450 rpm, ground resonance at 600), the
    same growth rate where the response is the roll's."""
    from groundres.runtime.timedomain import simulate

    monkeypatch.setenv("GROUNDRES_CACHE", str(derived))
    scale = TIME_DOMAIN.xi_h * TIME_DOMAIN.length * 1e3  # mm of hub per rad of fuselage angle
    tight = {"revs": 40, "elastomer": elastomer, "rtol": 1e-8, "atol": 1e-11}
    seed = simulate(TIME_DOMAIN, rpm, roll0_deg=1.0, **tight)
    hub = simulate(hub_equivalent(TIME_DOMAIN), rpm, hub_y0_mm=-scale * math.radians(1.0), **tight)
    assert seed.success and hub.success and hub.tau.shape == seed.tau.shape
    expected = scale * np.radians(np.column_stack([seed.pitch_deg, -seed.roll_deg]))
    np.testing.assert_allclose(hub.hub_mm, expected, atol=1e-5 * np.abs(expected).max())
    np.testing.assert_allclose(hub.deflection_mm, seed.deflection_mm, atol=1e-5 * np.abs(seed.deflection_mm).max())
    assert hub.verdict.verdict == seed.verdict.verdict == ("stable" if rpm == 450.0 else "unstable")
    if rpm == 600.0:  # the roll dominates h: the same envelope
        assert hub.verdict.growth_rate_per_s == pytest.approx(seed.verdict.growth_rate_per_s, rel=2e-3)
    assert list(hub.to_frame().columns[9:11]) == ["x_mm", "y_mm"] and "roll_deg" not in hub.to_frame()
    assert hub.summary()["hub_y0_mm"] == pytest.approx(-scale * math.radians(1.0)) and "roll0_deg" not in hub.summary()
    with pytest.raises(AttributeError, match="hub_mm"):
        hub.roll_deg


def test_hub_runs_refuse_the_fuselages_disturbance_and_maps_run_on_the_hub(derived, monkeypatch, tmp_path):
    from groundres.runtime.timedomain import simulate, stability_boundary, stability_map
    from groundres.runtime.timedomain.table import HUB_COLUMNS

    monkeypatch.setenv("GROUNDRES_CACHE", str(derived))
    model = hub_equivalent(TIME_DOMAIN)
    for given in ({"roll0_deg": 1.0}, {"pitch0_deg": 1.0}, {"lag0": [0.01] * 4}):
        with pytest.raises(ValidationError, match=f"{next(iter(given))} is an initial condition of the pitch/roll support.*hub_x0_mm"):
            simulate(model, 500.0, **given)
    with pytest.raises(ValidationError, match="hub_x0_mm must satisfy"):
        simulate(model, 500.0, hub_x0_mm=600.0)
    with pytest.raises(ValidationError, match="roll0_deg is not a disturbance of this model"):
        stability_map(model, [500.0], roll0_deg=[1.0], hub_x0_mm=[5.0])
    with pytest.raises(ValidationError, match="roll0_deg is not a disturbance of this model"):
        stability_boundary(model, [500.0], [1.0, 2.0])
    with pytest.raises(ValidationError, match="tolerance_deg is not a tolerance of this model's disturbance.*tolerance_mm"):
        stability_boundary(model, [500.0], hub_x0_mm=[1.0, 2.0], tolerance_deg=0.1)
    frame = stability_map(model, [450.0, 600.0], hub_x0_mm=[10.0], out=tmp_path / "m.csv", progress=False, revs=20)
    assert (tmp_path / "m.csv").read_text().splitlines()[0] == ",".join(HUB_COLUMNS)
    for _, row in frame.iterrows():  # each cell is the run from that hub displacement
        run = simulate(model, row["rpm"], hub_x0_mm=row["hub_x0_mm"], revs=20, stop_when_decayed=True)
        assert row["verdict"] == run.verdict.verdict and row["status"] == run.status
        assert row["max_elastomer_deflection_mm"] == pytest.approx(run.verdict.max_elastomer_deflection_mm, rel=1e-9)


def test_simulate_and_stability_map_commands_on_the_hub(derived, monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("GROUNDRES_CACHE", str(derived))
    config = tmp_path / "hub.toml"
    hub_equivalent(TIME_DOMAIN).save(config)
    assert main(["simulate", "--config", str(config), "--rpm", "600", "--hub-x0-mm", "10", "--revs", "10", "--elastomer", "linear",
                 "--out", str(tmp_path / "s.csv")]) == 0
    assert "600 rpm, hub x0 10 mm:" in capsys.readouterr().out
    assert ",x_mm,y_mm," in (tmp_path / "s.csv").read_text().splitlines()[0]
    assert main(["simulate", "--config", str(config), "--rpm", "600", "--hub-x0-mm", "10", "--pitch0-deg", "1"]) == 2
    assert "--pitch0-deg is the pitch/roll support's" in capsys.readouterr().err
    assert main(["stability-map", "--config", str(config), "--rpm", "600", "--hub-x0-mm", "10", "--revs", "10", "--jobs", "1",
                 "--no-progress", "--out", str(tmp_path / "m.csv")]) == 0
    assert (tmp_path / "m.csv").read_text().startswith("rpm,hub_x0_mm,verdict,")


def test_boundary_in_hub_displacement_brackets_the_maps_change_of_verdict(derived, monkeypatch, tmp_path, capsys):
    """The bisection in ``hub_x0_mm`` against a grid map of the same speed and each end's own run; its command writes the hub's columns."""
    from groundres.runtime.timedomain import HUB_BOUNDARY_COLUMNS, simulate, stability_boundary, stability_map

    monkeypatch.setenv("GROUNDRES_CACHE", str(derived))
    model, grid = hub_equivalent(TIME_DOMAIN), np.arange(5.0, 201.0, 5.0)
    runs, boundary = stability_boundary(model, [450.0, 500.0], hub_x0_mm=grid, progress=False, revs=50)
    assert list(boundary.columns) == list(HUB_BOUNDARY_COLUMNS) and "hub_x0_mm" in runs
    assert boundary.iloc[0]["note"] == "stable up to 200 mm"  # below the ground resonance's speeds
    row = boundary.iloc[1]
    low, high = row["hub_x0_stable_mm"], row["hub_x0_not_stable_mm"]
    assert 0 < high - low <= 5.0 and row["boundary_hub_x0_mm"] == pytest.approx(0.5 * (low + high))
    for displacement, stable in ((low, True), (high, False)):  # each end is its own run's verdict
        run = simulate(model, 500.0, hub_x0_mm=displacement, revs=50, stop_when_decayed=True)
        assert (run.verdict.verdict == "stable") == stable
    frame = stability_map(model, [500.0], hub_x0_mm=grid, progress=False, revs=50)
    stable = frame["verdict"] == "stable"
    assert stable.iloc[0] and not stable.iloc[-1]
    assert frame["hub_x0_mm"][stable].max() < high and frame["hub_x0_mm"][~stable].min() > low  # one change, inside the bracket
    config, out = tmp_path / "hub.toml", tmp_path / "m.csv"
    model.save(config)
    assert main(["stability-map", "--config", str(config), "--rpm", "500", "--hub-x0-mm", "5:200:5", "--revs", "50", "--boundary",
                 "--jobs", "1", "--no-progress", "--out", str(out), "--plot", str(tmp_path / "m.png")]) == 0
    written = (tmp_path / "m_boundary.csv").read_text().splitlines()
    assert written[0] == ",".join(HUB_BOUNDARY_COLUMNS) and [float(v) for v in written[1].split(",")[:3]] == [500.0, low, high]
    assert out.read_text().startswith("rpm,hub_x0_mm,verdict,")


def test_the_rotor_alone_commands_take_the_hub_model_and_give_the_seeds_numbers(tmp_path):
    """The elastomer and the isolated blade do not see the support: the same CSV as the seed's for the same rotor fields."""
    hub_equivalent(SEED).save(tmp_path / "hub.toml")
    SEED.save(tmp_path / "seed.toml")
    for command in (["elastomer", "--amplitude-mm", "0.5,1.5"], ["frequency-amplitude", "--tip-amplitude", "0:0.01:0.005"],
                    ["hysteresis", "--amplitude-mm", "1.5", "--samples", "256"]):
        texts = []
        for config in ("hub", "seed"):
            assert main([*command, "--config", str(tmp_path / f"{config}.toml"), "--out", str(tmp_path / f"{config}.csv")]) == 0
            texts.append((tmp_path / f"{config}.csv").read_text())
        assert texts[0] == texts[1], command[0]


DESIGN_RPM = np.arange(400.0, 651.0, 25.0)


def test_stability_plane_of_the_hub_is_the_eigenanalysis_of_each_point(derived, monkeypatch):
    from groundres.runtime.plane import stability_plane

    monkeypatch.setenv("GROUNDRES_CACHE", str(derived))
    model = hub_equivalent(SEED)
    frame = stability_plane(model, DESIGN_RPM, "xi1", [0.05, 0.1], "hub_damping_y_n_s_per_m", [1e3, 2e4, 2e5])
    assert {"max_sigma_hub_x_per_s", "max_sigma_hub_y_per_s"} <= set(frame.columns) and frame["valid"].all()
    for _, row in frame.iterrows():  # the vectorised plane against one eigen_sweep of each point's own model
        sweep = eigen_sweep(model.replace(xi1=row["x"], hub_damping_y_n_s_per_m=row["y"]), DESIGN_RPM)
        worst = sweep.loc[sweep["sigma_per_s"].idxmax()]
        assert row["max_sigma_per_s"] == pytest.approx(worst["sigma_per_s"], rel=1e-12)
        assert (row["mode_at_max"], row["rpm_at_max"]) == (worst["mode"], worst["rpm"])
        hub_y = sweep[sweep["mode"] == "hub_y"]["sigma_per_s"].max()
        assert row["max_sigma_hub_y_per_s"] == pytest.approx(hub_y, rel=1e-12)


def test_derivatives_of_the_hubs_eigenvalues_against_central_differences(derived, monkeypatch):
    from groundres.runtime.sensitivity import eigenvalue_chain

    monkeypatch.setenv("GROUNDRES_CACHE", str(derived))
    model = hub_equivalent(SEED)
    names = ("xi1", "hub_damping_y_n_s_per_m", "hub_stiffness_y_n_per_m", "hub_mass_x_kg", "K1")
    p = np.array([getattr(model, name) for name in names])
    chain = eigenvalue_chain(model, names, DESIGN_RPM)
    at = chain.evaluate(p)
    order = np.argsort(at.lam, axis=-1)
    assert at.sigma_per_s.max() == pytest.approx(eigen_sweep(model, DESIGN_RPM)["sigma_per_s"].max(), rel=1e-10)
    for k in range(len(names)):
        step = np.zeros(len(names))
        step[k] = 1e-5 * p[k]
        central = (np.sort_complex(chain.evaluate(p + step).lam) - np.sort_complex(chain.evaluate(p - step).lam)) / (2 * step[k])
        exact = np.take_along_axis(at.dlam[..., k], order, axis=-1)
        assert np.abs(central - exact).max() < 1e-6 * np.abs(exact).max(), names[k]


def test_least_hub_damping_for_stability_is_the_bisections(derived, monkeypatch):
    """IPOPT with the chain's gradients against a bracketing root search on plain eigen sweeps (no gradients)."""
    from scipy.optimize import brentq

    from groundres.runtime.optimize import optimize_design

    monkeypatch.setenv("GROUNDRES_CACHE", str(derived))
    model = hub_equivalent(SEED)
    field = "hub_damping_y_n_s_per_m"
    result = optimize_design(model, DESIGN_RPM, {field: (0.0, 4e5)}, minimize=field, margin=0.0)
    worst = lambda c: eigen_sweep(model.replace(**{field: c}), DESIGN_RPM)["sigma_per_s"].max()  # noqa: E731
    expected = brentq(worst, 1e5, 2e5, xtol=1e-3)
    assert result.feasible and result.optimum[field] == pytest.approx(expected, rel=1e-5)
    infeasible = optimize_design(model, DESIGN_RPM, {field: (0.0, 1e5)}, minimize=field, margin=0.0)
    assert not infeasible.feasible and infeasible.worst_sigma_per_s == pytest.approx(worst(1e5), rel=1e-6)


def test_plane_and_optimize_commands_take_the_hub(derived, monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("GROUNDRES_CACHE", str(derived))
    config = tmp_path / "hub.toml"
    hub_equivalent(SEED).save(config)
    assert main(["plane", "--config", str(config), "--rpm", "400:650:50", "--x", "xi1=0.05:0.1:0.05",
                 "--y", "hub_damping_y_n_s_per_m=10000:200000:95000", "--out", str(tmp_path / "p.csv")]) == 0
    assert "max_sigma_hub_y_per_s" in (tmp_path / "p.csv").read_text().splitlines()[0]
    assert main(["optimize", "--config", str(config), "--rpm", "400:650:50", "--vary", "hub_damping_y_n_s_per_m=0:400000",
                 "--minimize", "hub_damping_y_n_s_per_m", "--json"]) == 0
    assert '"feasible": true' in capsys.readouterr().out
    assert main(["plane", "--config", str(config), "--rpm", "400:650:50", "--x", "zeta_roll=0:0.1:0.05", "--y", "xi1=0.05:0.1:0.05",
                 "--out", str(tmp_path / "q.csv")]) == 2
    assert "zeta_roll" in capsys.readouterr().err


def test_location_study_of_the_hub_moved_as_the_fuselage_moves_it_is_the_seeds(derived, monkeypatch, tmp_path):
    """The stations' study on the hub: the seed's table, roll as ``hub_y`` and pitch as ``hub_x``; its command and figure."""
    from groundres.runtime.studies import location_study

    monkeypatch.setenv("GROUNDRES_CACHE", str(derived))
    xi1, xi2 = [0.03, 0.06, 0.1], [0.2, 0.3]
    seed, hub = location_study(SEED, xi1, xi2, DESIGN_RPM), location_study(hub_equivalent(SEED), xi1, xi2, DESIGN_RPM)
    renamed = {"max_sigma_roll_per_s": "max_sigma_hub_y_per_s", "rpm_at_max_roll": "rpm_at_max_hub_y",
               "max_sigma_pitch_per_s": "max_sigma_hub_x_per_s", "rpm_at_max_pitch": "rpm_at_max_hub_x"}
    assert list(hub.columns) == [renamed.get(c, c) for c in seed.columns]
    for column in seed.columns:
        if seed[column].dtype.kind == "f":
            np.testing.assert_allclose(hub[renamed.get(column, column)], seed[column], rtol=1e-9, atol=1e-12)
        else:
            assert list(hub[column]) == list(seed[column]), column
    assert seed["max_sigma_per_s"].max() > 0  # the seed's ground resonance is in the comparison
    config = tmp_path / "hub.toml"
    hub_equivalent(SEED).save(config)
    out, plot = tmp_path / "l.csv", tmp_path / "l.png"
    assert main(["locations", "--config", str(config), "--xi1", "0.03,0.06,0.1", "--xi2", "0.2,0.3", "--rpm", "400:650:25",
                 "--out", str(out), "--plot", str(plot)]) == 0
    assert out.read_text().splitlines()[0].split(",") == list(hub.columns) and plot.stat().st_size > 0


def test_report_of_the_hub_has_the_location_study_of_its_support_modes(derived, monkeypatch, tmp_path):
    """``report --config`` of the bearingless rotor on the hub: its configuration's studies, the location study last, whose table is ``location_study``'s."""
    import re

    import pandas as pd

    from groundres.runtime.report import location_stations
    from groundres.runtime.studies import location_study

    monkeypatch.setenv("GROUNDRES_CACHE", str(derived))
    config, out = tmp_path / "hub.toml", tmp_path / "r"
    model = hub_equivalent(TIME_DOMAIN)
    model.save(config)
    assert main(["report", "--config", str(config), "--quick", "--rpm", "450:600:50", "--hub-x0-mm", "10,40", "--out", str(out)]) == 0
    page = (out / "index.html").read_text()
    titles = re.findall(r"<h2 id='[^']+'>([^<]+)</h2>", page)
    assert titles[-1] == "Elastomer location: worst sigma over the speed range" and "hub-y and of the hub-x mode" in page
    assert "describing-function threshold as initial hub displacement over the map" in page  # the map's prediction
    table = pd.read_csv(out / "locations.csv")
    expected = location_study(model, *location_stations(True), [450.0, 500.0, 550.0, 600.0])
    assert list(table.columns) == list(expected.columns) and "max_sigma_hub_y_per_s" in table
    np.testing.assert_allclose(table["max_sigma_per_s"], expected["max_sigma_per_s"], rtol=1e-9)


def test_describing_stability_of_the_hub_moved_as_the_fuselage_moves_it_is_the_seeds(derived, monkeypatch, tmp_path, capsys):
    """The describing function on the hub: the seed's crossings, its roll amplitude as the hub's y (``y = -xi_h L theta_x``);
    the threshold as an initial hub displacement against the time domain's bisection; the command."""
    import warnings

    from groundres.runtime import describing_stability as ds
    from groundres.runtime.eigen import HUB_XY_LABELS
    from groundres.runtime.timedomain import stability_boundary

    monkeypatch.setenv("GROUNDRES_CACHE", str(derived))
    hub, rpm = hub_equivalent(TIME_DOMAIN), np.arange(450.0, 651.0, 50.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the polynomial law's range notes, the same for both
        seed_study, hub_study = ds.describing_stability(TIME_DOMAIN, rpm), ds.describing_stability(hub, rpm)
    seed, found = seed_study.crossings, hub_study.crossings
    assert list(found.columns) == list(ds.columns(hub)) and "hub_y_mm" in found and len(found) == len(seed) > 0
    for column in ("rpm", "deflection_mm", "sigma_slope_per_s_per_mm", "peak_deflection_mm"):
        np.testing.assert_allclose(found[column], seed[column], rtol=1e-8)
    assert list(found["kind"]) == list(seed["kind"]) and list(found["mode"]) == list(seed["mode"].replace(HUB_XY_LABELS))
    scale = TIME_DOMAIN.xi_h * TIME_DOMAIN.length * 1e3  # mm of y per rad of roll
    np.testing.assert_allclose(found["hub_y_mm"], np.radians(seed["roll_deg"]) * scale, rtol=1e-8)
    np.testing.assert_allclose(hub_study.hub_y_mm, np.radians(seed_study.roll_deg) * scale, rtol=1e-8)
    with pytest.raises(AttributeError, match="hub_y_mm"):
        hub_study.roll_deg
    with pytest.raises(ValidationError, match="hub_x0_mm"):
        ds.threshold_initial_roll_deg(hub, 500.0, 1e-4)
    # the threshold as an initial hub displacement in x against the time domain's bisection of it (100 revolutions):
    # the describing function's projection is within the seed's spread of -20 % to +68 % (docs/nonlinear_stability.md)
    threshold = found[(found["rpm"] == 500.0) & (found["kind"] == "threshold")].iloc[0]
    predicted = float(ds.threshold_initial_disturbance(hub, 500.0, threshold["deflection_mm"] * 1e-3))
    _, boundary = stability_boundary(hub, [500.0], hub_x0_mm=[5.0, 200.0], tolerance_mm=1.0, progress=False)
    measured = boundary["boundary_hub_x0_mm"].iloc[0]
    assert np.isfinite(measured) and 0.8 < predicted / measured < 1.7
    config, out = tmp_path / "hub.toml", tmp_path / "d.csv"
    hub.save(config)
    assert main(["describing-stability", "--config", str(config), "--rpm", "450:650:50", "--out", str(out),
                 "--plot", str(tmp_path / "d.png")]) == 0
    assert out.read_text().splitlines()[0] == ",".join(ds.columns(hub)) and "hub y" in capsys.readouterr().out
