"""Time domain of the articulated rotor on the translating hub (Hammond's): independent routes to its growth rates.

- the growth rate of a small response against the eigenanalysis's ``sigma``
  (the multiblade equations, a route that shares nothing with the rotating-frame
  integration but the derivation's energies), undamped inside Coleman's range and
  with every damper;
- one damper inoperative (a periodic system): against the largest Floquet
  exponent of a monodromy matrix built here by SciPy (``solve_ivp`` of the
  explicit ``M^-1 F`` from unit perturbations over one revolution);
- the compiled and the interpreted integrators, and SciPy's on the same equations;
- a seed run and an articulated run in one process, each as it is alone;
- the map (schema, settings, resuming, Ctrl-C, adaptive) and the command line.

The page's time-domain tables are checked against the code in ``test_articulated.py``.
"""

import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from groundres.runtime import generated, integrators, timedomain as td
from groundres.runtime.articulated import eigen_sweep
from groundres.runtime.cli import main
from groundres.runtime.errors import ValidationError
from groundres.runtime.parameters import load_model, time_domain_model
from groundres.runtime.timedomain import articulated_system as asys, maps
from groundres.runtime.timedomain.table import ARTICULATED_COLUMNS

HAMMOND = load_model("hammond1974")
UNDAMPED = HAMMOND.replace(lag_damper_n_m_s_per_rad=0.0, hub_damping_x_n_s_per_m=0.0, hub_damping_y_n_s_per_m=0.0)
ONE_DAMPER_OUT = HAMMOND.replace(blade_damping_scale=[0.0, 1.0, 1.0, 1.0])


def _largest_sigma(model, rpm):
    return float(eigen_sweep(model, [rpm])["sigma_per_s"].max())


def test_growth_inside_colemans_range_is_the_eigenvalues():
    # 160 rpm, no damper: the regressive lag coalesces with the x hub mode (sigma 0.959 1/s);
    # from 10 um the response stays small (below 1 deg of lag) over 20 revs
    result = td.simulate(UNDAMPED, 160, hub_x0_mm=0.01, revs=20, rtol=1e-9, atol=1e-14, options=td.RunOptions(fit_revs=8))
    v = result.verdict
    assert result.status == 0 and v.verdict == "unstable" and v.max_lag_deg < 1.0
    assert v.growth_rate_per_s == pytest.approx(_largest_sigma(UNDAMPED, 160), rel=0.02)


def test_decay_with_every_damper_is_the_least_damped_eigenvalue():
    result = td.simulate(HAMMOND, 250, hub_x0_mm=10)
    assert result.verdict.verdict == "stable"
    assert result.verdict.growth_rate_per_s == pytest.approx(_largest_sigma(HAMMOND, 250), rel=0.02)


def _floquet_sigma(model, rpm, eps=1e-7):
    """Largest ``ln|mu| Omega / (2 pi)`` of the monodromy matrix, column by column from SciPy runs of ``eps`` perturbations."""
    system = asys.articulated_system(model, rpm)
    rhs = td.explicit_rhs(system, "casadi")
    n = 2 * (system.blades + 2)
    monodromy = np.column_stack([
        solve_ivp(rhs, (0, 2 * np.pi), eps * np.eye(n)[i], method="DOP853", rtol=1e-11, atol=1e-18).y[:, -1] / eps for i in range(n)
    ])
    return float(np.log(np.abs(np.linalg.eigvals(monodromy))).max() * system.Omega / (2 * np.pi))


def test_one_damper_inoperative_grows_at_the_floquet_exponent():
    sigma = _floquet_sigma(ONE_DAMPER_OUT, 250)
    assert sigma > 0.1  # Hammond's rotor is unstable there with one damper out (stable with all, above)
    result = td.simulate(ONE_DAMPER_OUT, 250, hub_x0_mm=10, revs=60, rtol=1e-8, atol=1e-12)
    assert result.verdict.verdict == "unstable"
    assert result.verdict.growth_rate_per_s == pytest.approx(sigma, rel=0.02)


def test_compiled_interpreted_and_scipy_give_one_trajectory():
    runs = {b: td.simulate(ONE_DAMPER_OUT, 250, hub_x0_mm=10, revs=4, rtol=1e-10, atol=1e-13, backend=b) for b in ("c", "casadi")}
    c, casadi = runs["c"], runs["casadi"]
    scale = np.abs(casadi.state).max(axis=0)
    assert np.all(np.abs(c.state - casadi.state) <= 1e-7 * scale)
    reference = solve_ivp(td.explicit_rhs(casadi.system), (0, casadi.tau[-1]), casadi.state[0], method="Radau",
                          t_eval=casadi.tau, rtol=1e-11, atol=1e-14)
    assert np.all(np.abs(reference.y.T - casadi.state) <= 1e-6 * scale)


def test_a_seed_run_and_an_articulated_run_share_no_integrator():
    seed = time_domain_model()

    def runs():
        return (td.simulate(seed, 450, 1.0, revs=2, backend="casadi").state,
                td.simulate(HAMMOND, 250, hub_x0_mm=10, revs=2, backend="casadi").state)

    integrators.clear()
    hammond_alone = td.simulate(HAMMOND, 250, hub_x0_mm=10, revs=2, backend="casadi").state
    integrators.clear()
    seed_alone = td.simulate(seed, 450, 1.0, revs=2, backend="casadi").state
    seed_both, hammond_both = runs()
    np.testing.assert_array_equal(seed_both, seed_alone)
    np.testing.assert_array_equal(hammond_both, hammond_alone)
    sets = {key[0] for key in integrators._CACHE}
    assert sets == {generated.shipped().key, generated.for_model(HAMMOND).key}
    integrators.clear()


def test_divergence_bounds_and_a_neutral_response():
    diverged = td.simulate(UNDAMPED, 250, hub_x0_mm=50)  # sigma 1.885 1/s: past a bound within a few revs
    assert diverged.status == 1 and diverged.verdict.verdict == "unstable"
    assert diverged.verdict.max_lag_deg > 30 or diverged.verdict.max_hub_mm > 500
    assert len(diverged.tau) < 100 * 32
    neutral = td.simulate(UNDAMPED, 310, hub_x0_mm=10, revs=100)  # above both coalescences, no damper
    assert neutral.verdict.verdict == "neutral" and abs(neutral.verdict.growth_rate_per_s) < 0.01


def test_result_frame_and_summary():
    result = td.simulate(HAMMOND, 250, hub_x0_mm=10, hub_y0_mm=-5, revs=1)
    frame = result.to_frame()
    assert list(frame.columns[:7]) == ["tau", "zeta_0_deg", "zeta_1_deg", "zeta_2_deg", "zeta_3_deg", "x_mm", "y_mm"]
    assert frame["x_mm"].iloc[0] == 10 and frame["y_mm"].iloc[0] == -5
    summary = json.loads(json.dumps(result.summary()))
    assert summary["rotor"] == "articulated" and summary["hub_x0_mm"] == 10 and summary["verdict"] in td.VERDICTS


@pytest.mark.parametrize("given, name", [
    ({"roll0_deg": 1.0}, "roll0_deg"), ({"elastomer": "nonlinear"}, "elastomer"), ({"kinematics": "linear"}, "kinematics"),
    ({"eps_m_s": 1e-4}, "eps_m_s"), ({"hub_x0_mm": 500.0}, "hub_x0_mm"),
])
def test_the_seeds_arguments_are_refused_on_the_articulated_rotor(given, name):
    with pytest.raises(ValidationError) as err:
        td.simulate(HAMMOND, 250, **{"hub_x0_mm": 10.0, **given})
    assert err.value.parameter == name and name in str(err.value)


def test_the_hub_displacement_is_refused_on_the_seed():
    with pytest.raises(ValidationError, match="hub_x0_mm .*pitch_roll") as err:
        td.simulate(time_domain_model(), 450, hub_x0_mm=10.0)
    assert err.value.parameter == "hub_x0_mm"
    with pytest.raises(ValidationError, match="roll0_deg"):
        td.stability_map(HAMMOND, [250], roll0_deg=[1.0])
    with pytest.raises(ValidationError, match="kinematics"):
        td.stability_map(HAMMOND, [250], hub_x0_mm=[1.0], kinematics="linear")


def test_map_schema_cells_settings_and_resume(tmp_path, monkeypatch):
    out = tmp_path / "map.csv"
    frame = td.stability_map(HAMMOND, [200, 250], hub_x0_mm=[1, 10], out=out, revs=10, progress=False)
    assert tuple(frame.columns) == ARTICULATED_COLUMNS
    assert out.read_text().splitlines()[0] == ",".join(ARTICULATED_COLUMNS)
    cell = frame[(frame["rpm"] == 250) & (frame["hub_x0_mm"] == 10)].iloc[0]
    alone = td.simulate(HAMMOND, 250, hub_x0_mm=10, revs=10, stop_when_decayed=True)
    assert cell["growth_rate_per_s"] == pytest.approx(alone.verdict.growth_rate_per_s, rel=1e-9)
    assert cell["max_lag_deg"] == pytest.approx(alone.verdict.max_lag_deg, rel=1e-9)
    settings = json.loads((tmp_path / "map.csv.settings.json").read_text())
    assert (settings["model"]["rotor"], settings["model"]["support"]) == ("articulated", "hub_xy")
    calls = []
    real = maps.run_cell
    monkeypatch.setattr(maps, "run_cell", lambda *a: calls.append(a[1]) or real(*a))
    again = td.stability_map(HAMMOND, [200, 250, 300], hub_x0_mm=[1, 10], out=out, revs=10, progress=False)
    assert sorted(calls) == [(300.0, 1.0), (300.0, 10.0)] and len(again) == 6
    with pytest.raises(ValidationError, match="hub_x0_mm"):  # a seed map on the articulated map's file
        td.stability_map(time_domain_model(), [450], [1.0], out=out, revs=1, progress=False)


def test_ctrl_c_keeps_the_finished_cells(tmp_path, monkeypatch):
    out = tmp_path / "map.csv"
    real, calls = asys.run, []

    def interrupted(*args):
        calls.append(args)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(asys, "run", interrupted)
    with pytest.raises(KeyboardInterrupt):
        td.stability_map(HAMMOND, [200, 250], hub_x0_mm=[1, 10], out=out, revs=5, progress=False)
    assert len(out.read_text().splitlines()) == 1 + 2


def test_adaptive_map_infers_along_the_hub_axis():
    frame = td.stability_map(HAMMOND, [200, 225, 250], hub_x0_mm=[1, 5, 10], revs=5, adaptive=True, coarse=2, progress=False)
    inferred = frame[~frame["computed"]]
    assert len(frame) == 9 and len(inferred) > 0
    assert inferred["message"].str.contains("x hub_x0 ").all()


def _cli(capsys, *args):
    code = main(list(args))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_cli_simulate_and_map(tmp_path, capsys):
    out, plot = tmp_path / "run.csv", tmp_path / "run.png"
    code, stdout, stderr = _cli(capsys, "simulate", "--config", "hammond1974", "--rpm", "250", "--hub-x0-mm", "10", "--revs", "2",
                                "--json", "--out", str(out), "--plot", str(plot))
    assert code == 0, stderr
    assert json.loads(stdout)["hub_x0_mm"] == 10
    assert out.read_text().splitlines()[0].startswith("t_s,tau,zeta_0_deg") and plot.stat().st_size > 0
    code, stdout, stderr = _cli(capsys, "stability-map", "--config", "hammond1974", "--rpm", "240:250:10", "--hub-x0-mm", "1:6:5",
                                "--revs", "2", "--jobs", "1", "--no-progress", "--out", str(tmp_path / "map.csv"))
    assert code == 0, stderr
    assert (tmp_path / "map.csv").read_text().startswith(",".join(ARTICULATED_COLUMNS))


@pytest.mark.parametrize("flags, named", [
    (["--roll0-deg", "1"], "--roll0-deg"), (["--elastomer", "nonlinear"], "--elastomer"), (["--describing", "exact"], "--describing"),
    (["--extrapolation", "tangent"], "--extrapolation"), (["--calibrated-deflection-m", "0.002"], "--calibrated-deflection-m"),
    (["--kinematics", "nonlinear"], "--kinematics"), (["--eps", "1e-4"], "--eps"), (["--zeta-roll", "0.1"], "--zeta-roll"),
])
def test_cli_refuses_the_seeds_flags_on_the_articulated_rotor(capsys, flags, named):
    code, stdout, stderr = _cli(capsys, "simulate", "--config", "hammond1974", "--rpm", "250", "--hub-x0-mm", "10", *flags)
    assert code == 2 and len(stderr.strip().splitlines()) == 1
    assert named in stderr and "rotor = articulated" in stderr


def test_cli_refuses_the_hub_on_the_seed_and_requires_each_disturbance(capsys, tmp_path):
    for args in (["simulate", "--rpm", "450", "--hub-x0-mm", "10"], ["simulate", "--rpm", "450"],
                 ["simulate", "--config", "hammond1974", "--rpm", "250"],
                 ["stability-map", "--rpm", "450", "--hub-x0-mm", "10", "--out", str(tmp_path / "m.csv")],
                 ["stability-map", "--config", "hammond1974", "--rpm", "250", "--hub-x0-mm", "10", "--boundary",
                  "--out", str(tmp_path / "m.csv")]):
        code, stdout, stderr = _cli(capsys, *args)
        assert code == 2 and stderr.startswith(f"groundres {args[0]}: error: --") and len(stderr.strip().splitlines()) == 1


def test_boundary_of_hammonds_rotor_follows_its_floquet_verdict(tmp_path):
    """The linear lag dampers give no threshold in hub displacement: stable at every one with every damper, at none with blade 0's out (Floquet: +0.33 1/s at 250 rpm)."""
    from groundres.runtime.timedomain import stability_boundary

    for scale, note in (([1.0] * 4, "stable up to 40 mm"), ([0.0, 1.0, 1.0, 1.0], "not stable already at 5 mm")):
        runs, boundary = stability_boundary(HAMMOND.replace(blade_damping_scale=scale), [250.0], hub_x0_mm=[5.0, 40.0],
                                            progress=False, revs=40)
        assert list(boundary["note"]) == [note] and len(runs) == 2 and "max_lag_deg" in runs



def test_on_the_pitch_roll_support_the_fuselage_moving_the_hub_as_hammonds_responds_as_hammonds(tmp_path, monkeypatch):
    """Derived on demand, the pitch/roll support's run from the same hub displacement is Hammond's: the fuselage's own
    inertias, springs and dampers the hub's times ``h^2``, so ``(x, y) = h (theta_y, -theta_x)`` moves as Hammond's hub."""
    from groundres.derive import emit

    monkeypatch.setenv("GROUNDRES_CACHE", str(tmp_path))
    emit.emit(settings={"rotor": "articulated", "support": "pitch_roll"})
    h = 1.7
    for changes, rpm in (({"blade_damping_scale": [0.0, 1.0, 1.0, 1.0]}, 250.0), ({}, 250.0)):
        hub = HAMMOND.replace(**changes)
        angles = hub.replace(support="pitch_roll", hub_height_m=h, fuselage_pitch_inertia_kg_m2=hub.hub_mass_x_kg * h**2,
                             fuselage_roll_inertia_kg_m2=hub.hub_mass_y_kg * h**2,
                             pitch_stiffness_n_m_per_rad=hub.hub_stiffness_x_n_per_m * h**2,
                             roll_stiffness_n_m_per_rad=hub.hub_stiffness_y_n_per_m * h**2,
                             pitch_damping_n_m_s_per_rad=hub.hub_damping_x_n_s_per_m * h**2,
                             roll_damping_n_m_s_per_rad=hub.hub_damping_y_n_s_per_m * h**2, hub_mass_x_kg=None, hub_mass_y_kg=None,
                             hub_stiffness_x_n_per_m=None, hub_stiffness_y_n_per_m=None, hub_damping_x_n_s_per_m=None,
                             hub_damping_y_n_s_per_m=None)
        a, b = (td.simulate(m, rpm, hub_x0_mm=10.0, revs=30) for m in (hub, angles))
        assert b.verdict.verdict == a.verdict.verdict
        # envelope fits of two integrations at the default tolerances: each within 1.4e-3 of the rate at rtol 1e-9 (-0.32952 1/s)
        assert b.verdict.growth_rate_per_s == pytest.approx(a.verdict.growth_rate_per_s, rel=3e-3)
        n = min(len(a.t), len(b.t))
        # within the integration error (rtol 1e-6, atol 1e-8 on states of other units: m against rad)
        np.testing.assert_allclose(b.hub_mm[:n], a.hub_mm[:n], atol=5e-4 * np.abs(a.hub_mm).max())
        assert b.summary()["support"] == "pitch_roll" and "theta_x_deg" in b.to_frame()
