"""The verdict criterion on signals whose envelope is known in closed form."""

import numpy as np
import pytest

from groundres.runtime.timedomain import verdict as vd

REV = 0.13  # s, about 460 rpm
T = np.arange(0, 100 * REV, REV / 32)


def judge(roll, deflection=None, status=0, onset=2.6e-3, **kw):
    deflection = np.full((T.size, 4), 1e-4) if deflection is None else deflection
    return vd.judge(T, roll, deflection, status, "msg", onset, REV, **kw)


@pytest.mark.parametrize("sigma", [-0.8, -0.05, 0.3, 1.2])
def test_growth_rate_of_a_damped_sinusoid_is_exact(sigma):
    roll = 0.01 * np.exp(sigma * T) * np.cos(2 * np.pi * 3.7 * T + 0.3)
    v = judge(roll)
    assert v.growth_rate_per_s == pytest.approx(sigma, rel=1e-3, abs=1e-4)


def test_the_three_verdicts_and_their_thresholds():
    window = vd.FIT_FRACTION * 100 * REV
    limit = np.log1p(vd.ENVELOPE_TOLERANCE) / window
    carrier = np.cos(2 * np.pi * 3.7 * T)
    assert judge(0.01 * np.exp(1.5 * limit * T) * carrier).verdict == "unstable"
    assert judge(0.01 * np.exp(-1.5 * limit * T) * carrier).verdict == "stable"
    # within 10 % but drifting by 5 %: neither stable nor unstable, and not settled
    assert judge(0.01 * np.exp(0.5 * limit * T) * carrier).verdict == "neutral"
    assert judge(0.01 * np.exp(-0.5 * limit * T) * carrier).verdict == "neutral"


def test_a_limit_cycle_is_stationary_and_beyond_the_linear_regime_else_neutral():
    window = vd.FIT_FRACTION * 100 * REV
    stationary = np.log1p(vd.STATIONARY_TOLERANCE) / window
    carrier = np.cos(2 * np.pi * 3.7 * T)
    deflection = 1e-3 * np.abs(carrier)[:, None] * np.ones(4)  # 1 mm on every blade
    for rate in (0.5 * stationary, -0.5 * stationary, 0.0):
        roll = 0.01 * np.exp(rate * T) * carrier
        v = judge(roll, deflection=deflection)
        assert v.verdict == "limit_cycle", rate
        assert v.settled_deflection_mm == pytest.approx(1.0)
        assert v.settled_roll_deg == pytest.approx(np.degrees(np.abs(roll[T >= T[-1] - window]).max()))
    assert judge(0.01 * np.exp(1.5 * stationary * T) * carrier, deflection=deflection).verdict == "neutral"  # drifts by 3 %
    # a linear law, or an amplitude within the nonlinear law's linear regime: neutral, however stationary
    assert judge(0.01 * carrier, deflection=deflection, linear_below_m=np.inf).verdict == "neutral"
    assert judge(0.01 * carrier, deflection=deflection, linear_below_m=2e-3).verdict == "neutral"
    v = judge(0.01 * np.exp(-1.5 * vd.ENVELOPE_TOLERANCE * T) * carrier, deflection=deflection)
    assert v.verdict == "stable" and np.isnan(v.settled_deflection_mm)
    # a window too short to show that it has settled
    assert judge(0.01 * carrier, deflection=deflection, fit_revs=0.5 * vd.STATIONARY_MIN_REVS).verdict == "neutral"


def test_a_limit_cycle_of_the_hub_carries_the_hubs_settled_amplitude():
    carrier = np.abs(np.cos(2 * np.pi * 3.7 * T))
    deflection = 1e-3 * carrier[:, None] * np.ones(4)
    v = judge(0.02 * carrier, deflection=deflection, response_name="hub")  # h = max(|x|, |y|) of a 20-mm whirl
    assert v.verdict == "limit_cycle" and "20 mm hub" in v.reason and "hub envelope" in v.reason
    assert v.settled_hub_mm == pytest.approx(20.0) and np.isnan(v.settled_roll_deg)
    assert np.isnan(judge(0.01 * carrier, deflection=deflection).settled_hub_mm)


def test_a_response_below_the_floor_is_stable_and_its_rate_comes_before_the_floor():
    roll = 0.01 * np.exp(-3.0 * T) * np.cos(2 * np.pi * 3.7 * T)  # 1e-17 at the end: numerical noise level
    roll = roll + 1e-14 * np.sin(2 * np.pi * 11 * T)
    v = judge(roll)
    assert v.verdict == "stable" and v.growth_rate_per_s == pytest.approx(-3.0, rel=1e-2)


def test_beating_of_two_modes_does_not_spoil_the_rate():
    roll = 0.01 * np.exp(0.2 * T) * (np.cos(2 * np.pi * 3.7 * T) + 0.3 * np.cos(2 * np.pi * 4.9 * T))
    assert judge(roll).growth_rate_per_s == pytest.approx(0.2, rel=0.1)


def test_status_decides_before_the_envelope():
    roll = 0.01 * np.exp(-1.0 * T) * np.cos(2 * np.pi * 3.7 * T)
    assert judge(roll, status=1).verdict == "unstable"
    assert judge(roll, status=-1).verdict == "solver_failed"
    assert judge(roll, status=-2).verdict == "solver_failed"  # the step budget ran out: not judged stable
    big = np.full((T.size, 4), 1e-4)
    big[-1, 2] = 3e-3  # past the onset of negative stiffness before the failure: a blow-up
    v = judge(roll, deflection=big, status=-1)
    assert v.verdict == "unstable" and v.negative_stiffness_reached and v.left_calibrated_range
    assert v.max_elastomer_deflection_mm == pytest.approx(3.0)


def test_elastomer_flags():
    roll = 0.01 * np.cos(2 * np.pi * 3.7 * T)
    d = np.full((T.size, 4), 1e-3)
    v = judge(roll, deflection=d)
    assert not v.left_calibrated_range and not v.negative_stiffness_reached
    d[10, 1] = -2.1e-3
    v = judge(roll, deflection=d)
    assert v.left_calibrated_range and not v.negative_stiffness_reached
    assert set(v.to_dict()) >= {"verdict", "growth_rate_per_s", "max_elastomer_deflection_mm", "left_calibrated_range",
                                "negative_stiffness_reached"}


def test_a_sample_that_is_not_finite_leaves_the_settled_amplitudes_of_the_others():
    # the fit window of the finite samples was used to index all of them (an IndexError before)
    carrier = np.cos(2 * np.pi * 3.7 * T)
    roll, deflection = 0.01 * carrier, 1e-3 * np.abs(carrier)[:, None] * np.ones(4)
    roll[T.size // 2] = np.nan
    v = judge(roll, deflection=deflection)
    assert v.verdict == "limit_cycle" and v.settled_deflection_mm == pytest.approx(1.0)


def test_the_envelope_names_the_response_it_judges():
    e = vd.envelope(T, 0.01 * np.exp(-1.0 * T) * np.cos(2 * np.pi * 3.7 * T), 0, "msg", REV, name="hub")
    assert e.verdict == "stable" and "hub" in e.reason and "roll" not in e.reason


def test_the_largest_deflection_is_that_of_the_finite_samples():
    roll = 0.01 * np.exp(-0.3 * T) * np.cos(2 * np.pi * 3.7 * T)
    deflection = np.full((T.size, 4), 1e-4)
    deflection[100, 2] = 3e-3
    assert judge(roll, deflection=deflection).max_elastomer_deflection_mm == pytest.approx(3.0, rel=1e-12)
    for bad in (np.nan, np.inf, -np.inf):  # the last sample of a run stopped at a bound may not be finite
        broken = deflection.copy()
        broken[-1, 1] = bad
        assert judge(roll, deflection=broken, status=1).max_elastomer_deflection_mm == pytest.approx(3.0, rel=1e-12)
    assert judge(roll, deflection=np.full((T.size, 4), np.nan), status=1).max_elastomer_deflection_mm == 0.0
