"""Model parameters: defaults, validation messages, TOML files."""

import re

import numpy as np
import pytest

from groundres.runtime.errors import ValidationError
from groundres.runtime.parameters import Model


def test_defaults_are_the_spec_baseline():
    m = Model()
    assert (m.xi1, m.xi2, m.amplitude, m.zeta_roll, m.zeta_pitch, m.blades) == (0.1, 0.25, 0.00015, 0.0, 0.0, 4)
    assert m.elastomer_params == (2.6739e6, 1.3152e12, 3.5195e17, 3.17625e22, 4.7973e2, 4.5691e5)


@pytest.mark.parametrize(
    "changes, words",
    [
        ({"xi1": 0.3, "xi2": 0.2}, "0 < xi1 < xi2 < 1"),
        ({"xi2": 1.2}, "xi2"),
        ({"amplitude": -1.0}, "amplitude must satisfy 1e-10 <= amplitude <= 0.01, got -1"),
        ({"mass_per_length": 0.0}, "mass_per_length must satisfy 0.1 <= mass_per_length <= 1000 kg/m"),
        ({"K1": -5.0}, "K1 must satisfy 100 <= K1 <= 1e+10 N/m, got -5"),
        ({"modes": 0}, "modes must satisfy 1 <= modes <= 16"),
        ({"blades": 2}, "blades must satisfy 3 <= blades <= 100"),
        ({"length": 1e-300}, "length must satisfy 0.1 <= length <= 200 m"),
        ({"F": 1e300}, "F must satisfy 0 <= F <= 100000 N"),
        ({"K3": 1e300}, "K3 must satisfy 0 <= K3 <= 1e+16"),
        ({"zeta_roll": 1.5}, "zeta_roll"),
        ({"describing": "soft"}, "exact, published"),
        ({"I_x": 0.1}, "N xi_h^2"),
        ({"modes": 2.5}, "modes must be of type int"),
        ({"length": float("nan")}, "finite"),
    ],
)
def test_bad_values_name_the_parameter_and_its_range(changes, words):
    with pytest.raises(ValidationError, match=re.escape(words)):
        Model(**changes)


def test_toml_round_trip(tmp_path):
    path = tmp_path / "model.toml"
    model = Model(xi1=0.05, amplitude=2e-4, describing="published")
    model.save(path)
    assert Model.load(path) == model
    assert Model.load(path, xi2=0.3).xi2 == 0.3


def test_toml_with_unknown_key_or_wrong_type_is_rejected(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("xi1 = 0.1\nrotor_radius = 3\n")
    with pytest.raises(ValidationError, match="unknown key.*rotor_radius"):
        Model.load(path)
    path.write_text('xi1 = "near the root"\n')
    with pytest.raises(ValidationError, match="xi1 must be of type float"):
        Model.load(path)
    path.write_text("xi1 = \n")
    with pytest.raises(ValidationError, match="not valid TOML"):
        Model.load(path)


def test_toml_key_elastomer_is_the_old_name_of_describing(tmp_path):
    path = tmp_path / "old.toml"
    path.write_text('elastomer = "published"\n')
    with pytest.warns(DeprecationWarning, match="describing"):
        assert Model.load(path).describing == "published"
    path.write_text('elastomer = "published"\ndescribing = "exact"\n')
    with pytest.raises(ValidationError, match="once"):
        Model.load(path)


def test_time_domain_model_is_the_baseline_with_the_support_damping_of_section_4():
    from groundres.runtime.parameters import time_domain_model

    assert time_domain_model() == Model(zeta_roll=0.082, zeta_pitch=0.0529)
    assert time_domain_model(xi1=0.05).xi1 == 0.05 and time_domain_model(zeta_roll=0.0).zeta_roll == 0.0


def test_numpy_scalars_are_accepted_and_stored_as_python_numbers():
    model = Model(modes=np.int64(6), xi1=np.float32(0.125), amplitude=np.float64(2e-4), blades=np.int32(4))
    assert (model.modes, model.xi1, model.amplitude) == (6, 0.125, 2e-4)
    assert type(model.modes) is int and type(model.xi1) is float and type(model.blades) is int
    with pytest.raises(ValidationError, match="modes must be of type int"):
        Model(modes=np.float64(6.0))
    with pytest.raises(ValidationError, match="xi1 must be of type float"):
        Model(xi1=True)


def test_convergence_in_modes_takes_a_numpy_range_of_modes():
    from groundres.runtime.studies import convergence_in_modes

    frame = convergence_in_modes(Model(), np.array([450.0, 500.0]), modes=np.arange(4, 9, 2))
    assert list(frame["modes"]) == [4, 6, 8]


def test_every_field_has_a_range_holding_the_spec_value_and_the_docstring_lists_it():
    ranges = Model.ranges()
    defaults = Model().to_dict()
    assert set(ranges) == set(defaults) - {"describing", "extrapolation", "blade_basis"}  # the string fields have choices
    for name, allowed in ranges.items():
        assert np.all(allowed.contains(np.asarray(defaults[name]))), name
        assert allowed.describe(name) in Model.__doc__
    # the nominal blade's elastomer amplitude D = X L at both ends of the amplitude range
    assert Model.ranges()["amplitude"].high * Model().length <= 0.1


def test_help_text_gives_unit_range_and_default():
    from groundres.runtime.parameters import help_text

    assert help_text("amplitude") == ("elastomer amplitude X = D/L, nondimensional (D in m is X times length); "
                                      "1e-10 <= amplitude <= 0.01 (default 0.00015)")
    assert "[Hz]; 0.01 <= roll_frequency_hz <= 100 (default 4.0)" in help_text("roll_frequency_hz")


def test_config_that_is_not_utf8_is_refused(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes('xi1 = 0.1 # r\xe9glage\n'.encode("latin-1"))
    with pytest.raises(ValidationError, match="is not UTF-8 text"):
        Model.load(path)


def test_per_blade_factors_default_to_one_on_every_blade_and_take_sequences_and_arrays():
    model = Model()
    assert model.blade_damping_scale == model.blade_stiffness_scale == (1.0, 1.0, 1.0, 1.0) and model.uniform_blades
    failed = Model(blade_damping_scale=np.array([0, 1, 1, 1]), blade_stiffness_scale=[1, 1.2, 1, 1])
    assert failed.blade_damping_scale == (0.0, 1.0, 1.0, 1.0) and type(failed.blade_damping_scale[0]) is float
    assert failed.blade_stiffness_scale == (1.0, 1.2, 1.0, 1.0) and not failed.uniform_blades
    assert Model(blades=5).blade_damping_scale == (1.0,) * 5
    # a change of blade count keeps factors of 1 at 1 on every blade, and refuses a list of the old length otherwise
    assert Model().replace(blades=3).blade_damping_scale == (1.0,) * 3
    with pytest.raises(ValidationError, match="blade_damping_scale must be 3 numbers"):
        failed.replace(blades=3)
    assert "blade_damping_scale=0,1,1,1" in failed.describe() and hash(failed) != hash(Model())


@pytest.mark.parametrize(
    "value, words",
    [
        ([1.0, 1.0, 1.0], "blade_damping_scale must be 4 numbers >= 0, one per blade (blade k at psi_k = Omega t + 2 pi k/4), got 3 numbers"),
        ([1.0, -0.5, 1.0, 1.0], "got -0.5 for blade 1"),
        ([1.0, 1.0, float("nan"), 1.0], "got nan for blade 2"),
        ([float("inf"), 1.0, 1.0, 1.0], "got inf for blade 0"),
        ("0,1,1,1", "got '0,1,1,1'"),
        (1.0, "got 1.0"),
        ([True, 1, 1, 1], "got [True, 1, 1, 1]"),
        ([[1, 1], [1, 1]], "one per blade"),
    ],
)
def test_bad_per_blade_factors_are_one_line_naming_the_field(value, words):
    with pytest.raises(ValidationError, match=re.escape(words)) as err:
        Model(blade_damping_scale=value)
    assert err.value.parameter == "blade_damping_scale" and "\n" not in str(err.value)


def test_per_blade_factors_in_toml_files(tmp_path):
    path = tmp_path / "failed.toml"
    path.write_text("blade_damping_scale = [0, 1, 1, 1]\nblade_stiffness_scale = [1.0, 1.0, 0.9, 1.0]\n")
    model = Model.load(path)
    assert model.blade_damping_scale == (0.0, 1.0, 1.0, 1.0) and model.blade_stiffness_scale == (1.0, 1.0, 0.9, 1.0)
    model.save(tmp_path / "again.toml")
    assert Model.load(tmp_path / "again.toml") == model
    assert model.to_dict()["blade_damping_scale"] == [0.0, 1.0, 1.0, 1.0]  # JSON- and TOML-ready
    path.write_text("blade_damping_scale = [0, 1, 1]\n")
    with pytest.raises(ValidationError, match="blade_damping_scale must be 4 numbers"):
        Model.load(path)
