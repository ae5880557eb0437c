"""Model parameters: defaults, validation messages, TOML files."""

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
        ({"amplitude": -1.0}, "amplitude must be > 0"),
        ({"mass_per_length": 0.0}, "mass_per_length must be > 0"),
        ({"K1": -5.0}, "K1 must be > 0"),
        ({"modes": 0}, "modes must be >= 1"),
        ({"zeta_roll": 1.5}, "zeta_roll"),
        ({"describing": "soft"}, "exact, published"),
        ({"I_x": 0.1}, "N xi_h^2"),
        ({"modes": 2.5}, "modes must be of type int"),
        ({"length": float("nan")}, "finite"),
    ],
)
def test_bad_values_name_the_parameter_and_its_range(changes, words):
    with pytest.raises(ValidationError, match=words.replace("^", r"\^")):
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
