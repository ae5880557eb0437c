"""Random models thrown at the API: finite results or the project's own ValidationError, nothing else."""

import numpy as np
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from groundres.runtime.eigen import eigen_sweep
from groundres.runtime.errors import ValidationError
from groundres.runtime.parameters import Model

#: (low, high) of draws inside the allowed range, and past it on both sides.
RANGES = {
    "xi1": ((0.005, 0.2), (-0.2, 1.2)),
    "xi2": ((0.21, 0.6), (-0.2, 1.2)),
    "amplitude": ((1e-6, 3e-4), (-1e-4, 1e-3)),
    "zeta_roll": ((0.0, 0.3), (-0.5, 1.5)),
    "zeta_pitch": ((0.0, 0.3), (-0.5, 1.5)),
    "xi_h": ((0.0, 0.4), (-0.1, 0.6)),
    "I_x": ((0.8, 6.0), (-1.0, 10.0)),
    "I_y": ((0.8, 6.0), (-1.0, 10.0)),
    "roll_frequency_hz": ((0.5, 10.0), (-1.0, 20.0)),
    "pitch_frequency_hz": ((0.5, 10.0), (-1.0, 20.0)),
    "K1": ((5e5, 8e6), (-1e6, 1e7)),
    "F": ((0.0, 2000.0), (-100.0, 5000.0)),
    "h1": ((0.0, 2e6), (-1e5, 1e7)),
}


def models(valid):
    fields = {}
    for name, (inside, outside) in RANGES.items():
        if valid:
            fields[name] = st.floats(*inside)
        else:
            special = st.sampled_from([float("nan"), float("inf"), -float("inf")])
            fields[name] = st.one_of(st.floats(*outside), special)
    fields["modes"] = st.integers(1, 16) if valid else st.integers(-2, 20)
    fields["describing"] = st.sampled_from(["exact", "published"] + ([] if valid else ["other"]))
    return st.fixed_dictionaries({}, optional=fields)


speeds = st.lists(st.floats(20, 1200), min_size=1, max_size=4, unique=True).map(sorted)


def _finite_sweep(changes, rpm):
    frame = eigen_sweep(Model(**changes), np.array(rpm))
    assert np.all(np.isfinite(frame.drop(columns="mode").to_numpy()))  # every numeric column, fractions included
    assert len(frame) == 4 * len(rpm)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(models(valid=False), st.lists(st.floats(-100, 2000), min_size=1, max_size=4, unique=True).map(sorted))
def test_any_input_gives_finite_numbers_or_a_validation_error(changes, rpm):
    try:
        _finite_sweep(changes, rpm)
        event("computed")
    except ValidationError as err:
        assert str(err)
        event("rejected")


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(models(valid=True), speeds)
def test_inputs_in_range_give_finite_numbers(changes, rpm):
    assume(changes.get("xi1", 0.1) < changes.get("xi2", 0.25))
    try:
        _finite_sweep(changes, rpm)
        event("computed")
    except ValidationError as err:  # the inertia or amplitude limits that depend on other fields
        assert "N xi_h^2" in str(err) or "K'(X) <= 0" in str(err), str(err)
        event("rejected by a joint limit")
