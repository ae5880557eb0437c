"""The bearingless rotor on the translating hub (``BearinglessHubModel``): its eigenanalysis against the seed's.

The seed's fuselage moves the hub in the rotor plane only, by ``xi_h L (theta_y, -theta_x)``: a
translating hub with the fuselage's own pitch (roll) inertia, landing-gear spring and damper
over ``(xi_h L)^2`` in x (y) is the same system (``tests/derive/test_bearingless_hub_xy.py``
checks the equations symbolically); its modes must be the seed's, pitch as ``hub_x`` and roll as
``hub_y``. The hub's generated code is not shipped: it is derived into a temporary cache.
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
    assert "rotor = bearingless with support = hub_xy" in capsys.readouterr().err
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
