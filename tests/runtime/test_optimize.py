"""The optimizer against stability planes (an independent exhaustive route) and eigen sweeps at its optima."""

import json

import numpy as np
import pytest

from groundres.runtime import eigen
from groundres.runtime.cli import main
from groundres.runtime.errors import ValidationError
from groundres.runtime.optimize import optimize_design
from groundres.runtime.parameters import Model
from groundres.runtime.plane import best_point, stability_plane

DAMPED = Model(zeta_roll=0.082, zeta_pitch=0.0529)
RPM = np.arange(250.0, 700.1, 10.0)
TIE = "zeta_pitch=0.645*zeta_roll"


def _worst(model, rpm=RPM):
    sweep = eigen.eigen_sweep(model, rpm)
    return sweep["sigma_per_s"].max()


def test_worst_sigma_optimum_beats_the_plane_with_a_tenth_of_its_evaluations():
    """Seed rotor with support damping, xi1 in [0.01, 0.2], xi2 in [0.1, 0.5]: the 0.01-step plane's best point."""
    xi1, xi2 = np.round(np.arange(0.01, 0.2001, 0.01), 10), np.round(np.arange(0.1, 0.5001, 0.01), 10)
    frame = stability_plane(DAMPED, RPM, "xi1", xi1, "xi2", xi2)
    best = best_point(frame)
    result = optimize_design(DAMPED, RPM, {"xi1": (0.01, 0.2), "xi2": (0.1, 0.5)})
    assert result.feasible
    assert result.worst_sigma_per_s <= best["max_sigma_per_s"]
    assert result.eigen_evaluations <= frame.attrs["eigen_evaluations"] / 10
    # the reported worst is that of an eigen sweep of the optimum's model
    optimum = DAMPED.replace(**result.optimum)
    assert result.worst_sigma_per_s == pytest.approx(_worst(optimum), rel=1e-10)
    assert 0.01 <= result.optimum["xi1"] and result.optimum["xi2"] <= 0.5


def test_least_roll_damping_with_a_margin_is_the_least_of_a_scan():
    """xi1 = 0.04: the stable windows of zeta_roll are not one interval; the least value with margin 0.05 1/s."""
    model = Model(xi1=0.04)
    margin = 0.05
    result = optimize_design(model, RPM, {"zeta_roll": (0.0, 0.9)}, minimize="zeta_roll", margin=margin, ties=[TIE])
    assert result.feasible
    least = result.optimum["zeta_roll"]
    assert result.tied["zeta_pitch"] == pytest.approx(0.645 * least)
    assert _worst(model.replace(zeta_roll=least, zeta_pitch=0.645 * least)) <= -margin + 1e-6
    # every smaller damping on a 0.005 scan misses the margin (including the scan's window edge)
    scan = stability_plane(model, RPM, "zeta_roll", np.round(np.arange(0.0, least, 0.005), 10), "xi1", [0.04], ties=[TIE])
    assert (scan["max_sigma_per_s"] > -margin).all()
    assert 0.2 < least < 0.3  # the first window, not the one above 0.78


def test_no_design_meets_the_margin():
    """xi1 = 0.1: no roll damping up to 0.9 makes the rotor stable; the least worst sigma is reported."""
    model = Model(xi1=0.1)
    result = optimize_design(model, RPM, {"zeta_roll": (0.0, 0.9)}, minimize="zeta_roll", margin=0.0, ties=[TIE])
    assert not result.feasible and "no design" in result.message
    scan = stability_plane(model, RPM, "zeta_roll", np.round(np.arange(0.0, 0.9001, 0.02), 10), "xi1", [0.1], ties=[TIE])
    assert result.worst_sigma_per_s > 0
    assert result.worst_sigma_per_s <= scan["max_sigma_per_s"].min() + 1e-9


def test_a_tie_keeps_the_tied_field_in_its_range():
    """zeta_pitch = 1.25 zeta_roll < 1 bounds zeta_roll below 0.8 although its box reaches 0.95."""
    result = optimize_design(Model(xi1=0.04), RPM, {"zeta_roll": (0.5, 0.95)}, ties=["zeta_pitch=1.25*zeta_roll"])
    assert result.tied["zeta_pitch"] < 1 and result.optimum["zeta_roll"] <= 0.8


@pytest.mark.parametrize("kwargs, words", [
    ({"vary": {"xi3": (0.0, 1.0)}}, "not a scalar model field"),
    ({"vary": {"zeta_roll": (0.0, 1.0)}}, "outside the field's range 0 <= zeta_roll < 1"),
    ({"vary": {"zeta_roll": (0.0, 0.5)}, "minimize": "zeta_roll", "margin": float("inf")}, "margin must be a finite"),
    ({"vary": {"zeta_roll": (0.0, 0.5)}, "minimize": "xi1", "margin": 0.1}, "minimize must be one of the varied"),
    ({"vary": {"xi1": (0.3, 0.4), "xi2": (0.1, 0.2)}}, "no point of the box"),
])
def test_bad_input_is_refused(kwargs, words):
    with pytest.raises(ValidationError, match=words):
        optimize_design(Model(), RPM, **kwargs)


def test_optimize_command_json(capsys):
    code = main(["optimize", "--rpm", "450:600:10", "--vary", "zeta_roll=0.05:0.6", "--tie", TIE,
                 "--minimize", "zeta_roll", "--margin", "0.02", "--xi1", "0.04", "--grid", "9", "--starts", "2", "--json"])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("optimum", "worst_sigma_per_s", "rpm_at_worst", "feasible", "iterations", "eigen_evaluations", "starts_agree"):
        assert key in data
    assert data["feasible"] and data["worst_sigma_per_s"] <= -0.02 + 1e-6


@pytest.mark.parametrize("args, words", [
    (["--vary", "zeta_roll=0:1"], "--vary: zeta_roll = 1 is outside the field's range"),
    (["--vary", "zeta_rol=0:0.5"], "--vary: 'zeta_rol' is not a scalar model field"),
    (["--vary", "zeta_roll=0:0.5", "--minimize", "zeta_roll", "--margin", "nan"], "--margin must be finite"),
    (["--vary", "zeta_roll=0:0.5", "--margin", "0.1"], "--margin needs --minimize"),
    (["--vary", "zeta_roll=0"], "low:high must be two finite numbers"),
])
def test_optimize_bad_input_is_one_line_and_exit_2(args, words, capsys):
    code = main(["optimize", "--rpm", "450:600:50", *args])
    err = capsys.readouterr().err
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1
