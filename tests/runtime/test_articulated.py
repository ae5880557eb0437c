"""The articulated rotor on the translating hub: Coleman's instability range, Hammond's rotor, its model files and commands."""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from groundres.runtime import articulated
from groundres.runtime.cli import main
from groundres.runtime.eigen import eigen_sweep
from groundres.runtime.errors import ValidationError
from groundres.runtime.parameters import ArticulatedModel, Model, load_model

HAMMOND = load_model("hammond1974")


def isotropic_undamped():
    """Hammond's blades on an isotropic hub (his x values in both directions), every damper removed."""
    return HAMMOND.replace(hub_mass_y_kg=HAMMOND.hub_mass_x_kg, lag_damper_n_m_s_per_rad=0.0,
                           hub_damping_x_n_s_per_m=0.0, hub_damping_y_n_s_per_m=0.0)


def coleman_discriminant(model, rpm):
    """Discriminant of Coleman's frequency equation at ``rpm``: > 0 stable (four real roots), < 0 unstable.

    For the isotropic hub without dampers the cyclic lag ``Z = zeta_c + i zeta_s``
    and the hub ``W = x + i y`` of the classical equations
    (``tests/derive/test_articulated.py``) in ``e^{i omega t}`` give
    Coleman and Feingold's frequency equation (NACA Report 1351, 1958;
    Johnson, Helicopter Theory, section 12.4)::

        (nu^2 - (omega - Omega)^2) (omega_h^2 - omega^2) = mu omega^4

    with the rotating lag frequency ``nu^2 = (k_lag + e S_b Omega^2)/I_b``, the
    hub's ``omega_h^2 = K/(M + N m_b)`` and the mass-coupling parameter
    ``mu = N S_b^2/(2 I_b (M + N m_b))``. The system is neutrally stable
    while the quartic in ``omega`` has four real roots, unstable where two
    of them are complex: the regressive lag (``omega ~ Omega - nu``) and the
    hub mode coalesce. The boundaries of the unstable range are the zeros of
    the discriminant ``prod_{i<j} (omega_i - omega_j)^2``.
    """
    N, m_b, S_b, I_b = model.blades, model.blade_mass_kg, model.blade_first_moment_kg_m, model.blade_inertia_kg_m2
    mass = model.hub_mass_x_kg + N * m_b
    Omega = rpm * 2 * math.pi / 60
    nu2 = (model.lag_spring_n_m_per_rad + model.hinge_offset_m * S_b * Omega**2) / I_b
    wh2 = model.hub_stiffness_x_n_per_m / mass
    mu = N * S_b**2 / (2 * I_b * mass)
    # (nu^2 - Omega^2 + 2 Omega w - w^2)(wh2 - w^2) - mu w^4, highest power first
    a = np.poly1d([-1.0, 2 * Omega, nu2 - Omega**2])
    quartic = a * np.poly1d([-1.0, 0.0, wh2]) - np.poly1d([mu, 0, 0, 0, 0])
    roots = quartic.roots
    return float(np.real(np.prod([(roots[i] - roots[j]) ** 2 for i in range(4) for j in range(i + 1, 4)])))


def test_isotropic_undamped_hub_is_unstable_between_colemans_boundaries():
    model = isotropic_undamped()
    grid = np.arange(50.0, 400.0, 1.0)
    signs = np.sign([coleman_discriminant(model, r) for r in grid])
    changes = np.flatnonzero(np.diff(signs) != 0)
    assert len(changes) == 2  # one unstable range
    low, high = (brentq(lambda r: coleman_discriminant(model, r), grid[i], grid[i + 1], xtol=1e-9) for i in changes)
    step = 0.1
    frame = eigen_sweep(model, np.arange(100.0, 250.0, step))
    unstable = frame[frame["sigma_per_s"] > 1e-6]
    assert set(unstable["mode"]) <= {"lag_regressive", "hub_x", "hub_y"}
    # the sweep's first and last unstable speeds lie within one step inside the closed form's boundaries
    assert low <= unstable["rpm"].min() < low + step + 1e-9
    assert high - step - 1e-9 < unstable["rpm"].max() <= high
    assert 120 < low < 140 and 180 < high < 200  # about Omega (1 - sqrt(e S_b/I_b)) = omega_h, 162 rpm, +- 30 rpm


def test_isotropic_undamped_hub_is_neutral_outside_the_unstable_range():
    frame = eigen_sweep(isotropic_undamped(), np.array([100.0, 250.0, 350.0]))
    assert np.abs(frame["sigma_per_s"]).max() < 1e-6


def test_hammond_with_every_damper_is_stable_from_100_to_400_rpm():
    """Hammond's rotor with its lag dampers and hub dampers: stable; the least damped mode is the regressive lag."""
    frame = eigen_sweep(HAMMOND, np.arange(100.0, 401.0, 5.0))
    assert frame["sigma_per_s"].max() < 0
    worst = frame.loc[frame["sigma_per_s"].idxmax()]
    assert worst["mode"] == "lag_regressive"
    assert 230 <= worst["rpm"] <= 270  # where the regressive lag meets the lighter hub_y mode


def test_sweep_has_the_articulated_labels_and_fractions():
    frame = articulated.eigen_sweep(HAMMOND, [200.0, 300.0])
    assert list(frame["mode"][:6]) == ["lag_regressive", "lag_progressive", "hub_x", "hub_y", "lag_collective", "lag_differential"]
    assert list(frame.columns[-3:]) == ["lag_fraction", "hub_x_fraction", "hub_y_fraction"]
    np.testing.assert_allclose(frame[["lag_fraction", "hub_x_fraction", "hub_y_fraction"]].sum(axis=1), 1.0)
    # the collective lag: I_b z'' + c z' + e S_b Omega^2 z = 0, sigma = -c/(2 I_b)
    collective = frame[frame["mode"] == "lag_collective"]
    np.testing.assert_allclose(collective["sigma_per_s"], -HAMMOND.lag_damper_n_m_s_per_rad / (2 * HAMMOND.blade_inertia_kg_m2))
    Omega = collective["rpm"].to_numpy() * 2 * np.pi / 60
    wn2 = HAMMOND.hinge_offset_m * HAMMOND.blade_first_moment_kg_m * Omega**2 / HAMMOND.blade_inertia_kg_m2
    damped = np.sqrt(wn2 - (HAMMOND.lag_damper_n_m_s_per_rad / (2 * HAMMOND.blade_inertia_kg_m2)) ** 2)
    np.testing.assert_allclose(collective["freq_hz"], damped / (2 * np.pi))


def test_hammond1974_is_the_issues_values():
    assert HAMMOND.blades == 4 and HAMMOND.blade_mass_kg == 94.9 and HAMMOND.hub_stiffness_y_n_per_m == 1240481.8
    assert load_model("seed") == Model()


@pytest.mark.parametrize("change, name", [
    ({"blade_mass_kg": -1.0}, "blade_mass_kg"),
    ({"hub_damping_x_n_s_per_m": float("nan")}, "hub_damping_x_n_s_per_m"),
    ({"blade_first_moment_kg_m": 400.0}, "blade_first_moment_kg_m"),  # S_b^2 > m_b I_b
])
def test_bad_fields_are_named(change, name):
    with pytest.raises(ValidationError, match=name):
        HAMMOND.replace(**change)


def test_missing_field_is_named_with_its_range(tmp_path):
    path = tmp_path / "rotor.toml"
    text = (load_model.__globals__["model_path"]("hammond1974")).read_text()
    path.write_text("\n".join(line for line in text.splitlines() if not line.startswith("hinge_offset_m")))
    with pytest.raises(ValidationError, match=r"hinge_offset_m is missing.*0 <= hinge_offset_m <= 100 m"):
        load_model(path)


def test_fields_of_another_configuration_are_named(tmp_path):
    path = tmp_path / "rotor.toml"
    path.write_text('rotor = "articulated"\nsupport = "hub_xy"\nI_x = 2.0\nxi1 = 0.1\n')
    with pytest.raises(ValidationError, match=r"I_x \(support = pitch_roll of rotor = bearingless\), xi1 \(rotor = bearingless\)"):
        load_model(path)
    path.write_text("hub_mass_x_kg = 100.0\n")
    with pytest.raises(ValidationError, match=r"hub_mass_x_kg \(support = hub_xy of rotor = articulated\)"):
        load_model(path)


@pytest.mark.parametrize("text, message", [('rotor = "teetering"\n', "rotor must be one of bearingless, articulated, got 'teetering'"),
                                           ("support = 3\n", "support must be one of pitch_roll, hub_xy, got 3")])
def test_unknown_rotor_or_support_is_named(tmp_path, text, message):
    path = tmp_path / "rotor.toml"
    path.write_text(text)
    for load in (load_model, Model.load):
        with pytest.raises(ValidationError, match=message):
            load(path)


def test_model_file_round_trip(tmp_path):
    HAMMOND.save(tmp_path / "h.toml")
    assert load_model(tmp_path / "h.toml") == HAMMOND
    assert isinstance(ArticulatedModel.load(tmp_path / "h.toml"), ArticulatedModel)


def test_eigen_command_runs_hammond(tmp_path, capsys):
    out = tmp_path / "h.csv"
    assert main(["eigen", "--config", "hammond1974", "--rpm", "100:400:5", "--out", str(out)]) == 0
    header = out.read_text().splitlines()[0]
    assert header == "rpm,mode,freq_hz,sigma_per_s,damping_ratio,lag_fraction,hub_x_fraction,hub_y_fraction"
    assert len(out.read_text().splitlines()) == 1 + 61 * 6


@pytest.mark.parametrize("argv", [
    ["locations", "--out", "x.csv"],
    ["describing-stability", "--out", "x.csv"],
    ["frequency-amplitude", "--out", "x.csv"],
    ["hysteresis", "--out", "x.csv"],
])
def test_other_commands_refuse_the_articulated_rotor_in_one_line(tmp_path, monkeypatch, capsys, argv):
    monkeypatch.chdir(tmp_path)
    assert main([*argv, "--config", "hammond1974"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "rotor = articulated with support = hub_xy" in err and "bearingless" in err


def test_bearingless_options_are_refused_with_the_articulated_rotor(tmp_path, capsys):
    assert main(["eigen", "--config", "hammond1974", "--xi1", "0.1", "--out", str(tmp_path / "x.csv")]) == 2
    assert "--xi1" in capsys.readouterr().err


def _tables():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "docs" / "articulated_tables.py"
    spec = importlib.util.spec_from_file_location("articulated_tables", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("name", ["hammond-stability", "coleman", "hammond-floquet"])
def test_docs_tables_are_what_the_code_gives(name):
    tables = _tables()
    assert tables.TABLES[name][1]() == tables.in_page(name), f"run python docs/articulated_tables.py --write ({name})"


def test_analyses_of_the_bearingless_rotor_refuse_the_articulated_one_in_python():
    """An analysis that asks for a field of the bearingless rotor gets a ValidationError naming rotor and support."""
    from groundres.runtime.studies import location_study

    with pytest.raises(ValidationError, match=r"rotor = bearingless.*rotor = articulated with support = hub_xy") as info:
        location_study(HAMMOND, [0.1], [0.2], [300.0])
    assert info.value.parameters == ("rotor", "support")
    with pytest.raises(ValidationError, match="a field of support = pitch_roll"):
        HAMMOND.I_x
    assert not hasattr(HAMMOND, "no_such_field")


def test_uniform_blade_factors_scale_the_lag_damper_and_spring():
    """A factor the same on every blade is the damper (spring) scaled: eigen equals that of the scaled field; a differing one is refused."""
    model = load_model("hammond1974").replace(lag_spring_n_m_per_rad=2.0e4)
    scaled = model.replace(blade_damping_scale=[0.5] * 4, blade_stiffness_scale=[3.0] * 4)
    direct = model.replace(lag_damper_n_m_s_per_rad=0.5 * model.lag_damper_n_m_s_per_rad, lag_spring_n_m_per_rad=6.0e4)
    rpm = [150.0, 250.0]
    a, b = articulated.eigen_sweep(scaled, rpm), articulated.eigen_sweep(direct, rpm)
    np.testing.assert_allclose(a.sigma_per_s, b.sigma_per_s, rtol=1e-12)
    assert not np.allclose(a.sigma_per_s, articulated.eigen_sweep(model, rpm).sigma_per_s)
    with pytest.raises(ValidationError, match="blade_damping_scale = 0,1,1,1 differs between blades.*floquet"):
        articulated.eigen_sweep(model.replace(blade_damping_scale=[0, 1, 1, 1]), rpm)


def pitch_roll_equivalent(model, h):
    """The articulated rotor on the pitch/roll support whose hub, ``h`` above the c.g., moves as ``model``'s hub does.

    ``(x, y) = h (theta_y, -theta_x)``: the fuselage's own inertias, springs and dampers are the hub's times ``h^2``.
    """
    rotor = {name: getattr(model, name) for name in ("blades", "blade_mass_kg", "blade_first_moment_kg_m", "blade_inertia_kg_m2",
                                                     "hinge_offset_m", "lag_spring_n_m_per_rad", "lag_damper_n_m_s_per_rad",
                                                     "blade_damping_scale", "blade_stiffness_scale")}
    return ArticulatedModel(
        support="pitch_roll", **rotor, hub_height_m=h,
        fuselage_pitch_inertia_kg_m2=model.hub_mass_x_kg * h**2, fuselage_roll_inertia_kg_m2=model.hub_mass_y_kg * h**2,
        pitch_stiffness_n_m_per_rad=model.hub_stiffness_x_n_per_m * h**2, roll_stiffness_n_m_per_rad=model.hub_stiffness_y_n_per_m * h**2,
        pitch_damping_n_m_s_per_rad=model.hub_damping_x_n_s_per_m * h**2, roll_damping_n_m_s_per_rad=model.hub_damping_y_n_s_per_m * h**2,
    )


def test_on_the_pitch_roll_support_the_fuselage_moving_the_hub_as_hammonds_has_hammonds_modes(tmp_path, monkeypatch):
    """Derived on demand into the cache (``derive --config``), the pitch/roll support's eigenanalysis equals Hammond's on
    the translating hub when the fuselage moves the hub as that hub moves: pitch as x, roll as -y."""
    from groundres.derive import emit

    monkeypatch.setenv("GROUNDRES_CACHE", str(tmp_path))
    hammond = load_model("hammond1974").replace(lag_damper_n_m_s_per_rad=1000.0)
    model = pitch_roll_equivalent(hammond, h=1.7)
    with pytest.raises(ValidationError, match="groundres derive --config"):
        articulated.eigen_sweep(model, 200.0)
    emit.emit(settings={"rotor": "articulated", "support": "pitch_roll"})
    rpm = np.linspace(100.0, 300.0, 9)
    on_hub, on_angles = articulated.eigen_sweep(hammond, rpm), eigen_sweep(model, rpm)
    renamed = {"hub_x": "body_pitch", "hub_y": "body_roll"}
    assert list(on_angles["mode"]) == [renamed.get(m, m) for m in on_hub["mode"]]
    for column in ("freq_hz", "sigma_per_s"):
        np.testing.assert_allclose(on_angles[column], on_hub[column], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(on_angles.pitch_fraction, on_hub.hub_x_fraction, atol=1e-9)
    np.testing.assert_allclose(on_angles.roll_fraction, on_hub.hub_y_fraction, atol=1e-9)
    assert on_hub.sigma_per_s.max() > 0  # the comparison covers an unstable range (c_lag 1000 N m s/rad)


def test_the_floquet_prose_quotes_its_table():
    """The numbers the page's prose repeats from the Floquet table (which the test above checks against the code)."""
    tables = _tables()
    rows = [[cell.strip() for cell in line.strip("|").split("|")] for line in tables.in_page("hammond-floquet").splitlines()[2:]]
    by_case = {(dampers, analysis): (unstable, peak) for dampers, analysis, unstable, peak in rows}
    failed, failed_peak = by_case["blade 0's inoperative", "Floquet"]
    low, high = failed.split("-")
    every = by_case["every damper", "Floquet"][1].split()[0]
    x_range, y_range = by_case["none", "Floquet"][0].split(", ")
    text = " ".join((Path(__file__).resolve().parents[2] / "docs" / "articulated.md").read_text().split())
    for phrase in (f"unstable from {low} to {high} rpm", f"near {failed_peak.split()[2]} rpm, where it grows at "
                   f"{failed_peak.split()[0].lstrip('+')} 1/s (it decays at {every.lstrip('-')} 1/s with four dampers)",
                   f"{x_range} rpm ($x$) and {y_range} rpm ($y$)", "[(" + failed.replace("-", ", ") + ")]"):
        assert phrase in text, phrase
    floquet_page = " ".join((Path(__file__).resolve().parents[2] / "docs" / "floquet.md").read_text().split())
    assert f"unstable from {low} to {high} rpm" in floquet_page


def test_the_pages_time_domain_table_is_what_the_code_gives():
    tables = _tables()
    assert tables.time_domain_table() == tables.in_page("hammond-time-domain"), "run python docs/articulated_tables.py --write"


@pytest.mark.slow
def test_the_pages_one_damper_sweep_is_what_the_code_gives():
    tables = _tables()
    assert tables.one_damper_sweep_table() == tables.in_page("hammond-one-damper-time-domain"), "run python docs/articulated_tables.py --write"


def test_floquet_on_the_pitch_roll_support_is_hammonds_on_the_equivalent_hub(tmp_path, monkeypatch):
    """Blade 0's damper inoperative: the Floquet exponents of the fuselage that moves the hub as Hammond's hub moves are
    Hammond's (their time-domain equations derived on each support); with every damper they are the eigenvalues."""
    from groundres.derive import emit
    from groundres.runtime import floquet

    monkeypatch.setenv("GROUNDRES_CACHE", str(tmp_path))
    emit.emit(settings={"rotor": "articulated", "support": "pitch_roll"})
    rpm = [200.0, 250.0, 300.0]
    failed = HAMMOND.replace(blade_damping_scale=[0.0, 1.0, 1.0, 1.0])
    on_hub, on_angles = floquet.floquet_sweep(failed, rpm), floquet.floquet_sweep(pitch_roll_equivalent(failed, h=1.7), rpm)
    assert list(on_angles.columns) == list(floquet.COLUMNS)
    for speed in rpm:
        a, b = (f[f["rpm"] == speed].sort_values("sigma_per_s") for f in (on_hub, on_angles))
        np.testing.assert_allclose(b["sigma_per_s"], a["sigma_per_s"], rtol=1e-7, atol=1e-8)
        np.testing.assert_allclose(b["freq_hz"], a["freq_hz"], rtol=1e-7, atol=1e-8)
    assert on_angles["sigma_per_s"].max() > 0  # the one-damper-inoperative instability is in the comparison
    every = pitch_roll_equivalent(HAMMOND, h=1.7)
    coupled = floquet.floquet_sweep(every, rpm)
    coupled = coupled[coupled["mode"].isin(floquet.MODE_LABELS)].sort_values(["rpm", "mode"])
    linear = eigen_sweep(every, rpm)
    linear = linear[linear["mode"].isin(floquet.MODE_LABELS)].sort_values(["rpm", "mode"])
    np.testing.assert_allclose(coupled["sigma_per_s"], linear["sigma_per_s"], rtol=1e-6, atol=1e-8)
