"""The design space's intervals against Model's own checks; ties; the optimizer's linear constraints."""

import math

import numpy as np
import pytest

from groundres.runtime.design_space import STATION_GAP, Tie, check_box, check_ties, field_interval, linear_constraints
from groundres.runtime.errors import ValidationError
from groundres.runtime.model_points import SCALAR_FIELDS, UNIFORM_BLADE_FACTORS, variable_fields
from groundres.runtime.parameters import Model, load_model

HAMMOND = load_model("hammond1974")

#: Companion changes that keep the cross-field checks (xi1 < xi2, I > N xi_h^2) slack while a field is probed.
_SLACK = {"xi1": {"xi2": 1 - 1e-12}, "xi2": {"xi1": 1e-12}, "I_x": {"xi_h": 0.0}, "I_y": {"xi_h": 0.0},
          "xi_h": {"I_x": 1000.0, "I_y": 1000.0}}


#: The same for the articulated blade's S_b^2 <= m_b I_b.
_ARTICULATED_SLACK = {"blade_first_moment_kg_m": {"blade_mass_kg": 1e5, "blade_inertia_kg_m2": 1e8},
                      "blade_mass_kg": {"blade_first_moment_kg_m": 1e-12}, "blade_inertia_kg_m2": {"blade_first_moment_kg_m": 1e-12}}


def _accepted(name, value, model=Model(), slack=_SLACK):
    try:
        model.replace(**{name: value, **slack.get(name, {})})
        return True
    except ValidationError:
        return False


@pytest.mark.parametrize("model, name", [(Model(), name) for name in SCALAR_FIELDS]
                         + [(HAMMOND, name) for name in variable_fields(HAMMOND) if name not in UNIFORM_BLADE_FACTORS])
def test_interval_is_what_model_accepts(model, name):
    """Just inside every finite end the model's class accepts the field, just outside it refuses it."""
    interval = field_interval(name, model)
    slack = _SLACK if isinstance(model, Model) else _ARTICULATED_SLACK
    for end, included, outward in ((interval.low, not interval.open_low, -1), (interval.high, not interval.open_high, 1)):
        if not math.isfinite(end):
            continue
        step = 1e-9 * max(1.0, abs(end))
        assert _accepted(name, end - outward * step, model, slack)
        assert _accepted(name, end, model, slack) == included
        assert not _accepted(name, end + outward * step, model, slack)


def test_box_outside_the_field_range_is_refused():
    check_box("xi1", 0.01, 0.2)
    for name, low, high, words in (("zeta_roll", 0.0, 1.0, "0 <= zeta_roll < 1"), ("K1", -1.0, 2.0, "100 <= K1 <= 1e"),
                                   ("xi1", 0.2, 0.1, "low < high"), ("xi2", 0.1, math.inf, "finite")):
        with pytest.raises(ValidationError, match=words):
            check_box(name, low, high)


def test_ties_parse_and_check():
    assert Tie.parse("zeta_pitch=0.645*zeta_roll") == Tie("zeta_pitch", 0.645, "zeta_roll")
    assert Tie.parse(" zeta_pitch = zeta_roll * 2 ") == Tie("zeta_pitch", 2.0, "zeta_roll")
    assert Tie.parse("zeta_pitch=zeta_roll") == Tie("zeta_pitch", 1.0, "zeta_roll")
    for text in ("zeta_pitch", "zeta_pitch=a*zeta_roll", "zeta_pitch=1*2*zeta_roll"):
        with pytest.raises(ValidationError, match="tie"):
            Tie.parse(text)
    with pytest.raises(ValidationError, match="tied more than once"):
        check_ties([Tie("zeta_pitch", 1.0, "zeta_roll"), Tie("zeta_pitch", 2.0, "zeta_roll")], ("zeta_roll",))
    with pytest.raises(ValidationError, match="finite"):
        check_ties([Tie("zeta_pitch", math.nan, "zeta_roll")], ("zeta_roll",))


def test_linear_constraints():
    """xi2 - xi1 >= gap, and a tied damping ratio below 1, as a + B p >= 0."""
    model = Model()
    a, B, labels = linear_constraints(model, ("xi1", "zeta_roll"), [Tie("zeta_pitch", 1.25, "zeta_roll")])
    assert len(labels) == 3
    p = np.array([0.1, 0.5])
    np.testing.assert_allclose(a + B @ p, [model.xi2 - 0.1 - STATION_GAP, 1.25 * 0.5, 1 - 1.25 * 0.5 - 1e-9])
