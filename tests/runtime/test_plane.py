"""Stability planes against the location study and against separate sweeps of validated models."""

import numpy as np
import pandas as pd
import pytest

from groundres.runtime import eigen, plane
from groundres.runtime.cli import main
from groundres.runtime.errors import ValidationError
from groundres.runtime.model_points import point_validity
from groundres.runtime.parameters import Model

DAMPED = Model(zeta_roll=0.082, zeta_pitch=0.0529)
RPM = np.arange(450.0, 600.5, 10.0)


def _worst_of_sweep(model, rpm):
    """Largest sigma over speeds and modes of an eigen_sweep (independent route), its rpm and mode."""
    sweep = eigen.eigen_sweep(model, rpm)
    row = sweep.loc[sweep["sigma_per_s"].idxmax()]
    return row["sigma_per_s"], row["rpm"], row["mode"]


def test_any_field_plane_equals_sweeps_of_replaced_models():
    """Fields given as arrays (with a tie) against Model.replace of each point: K1 x zeta_roll."""
    frame = plane.stability_plane(DAMPED, RPM, "K1", [2.0e6, 3.2e6], "zeta_roll", [0.1, 0.4], ties=["zeta_pitch=0.645*zeta_roll"])
    assert list(frame.columns[:5]) == ["x", "y", "max_sigma_per_s", "rpm_at_max", "mode_at_max"]
    for row in frame.itertuples():
        sigma, rpm, mode = _worst_of_sweep(DAMPED.replace(K1=row.x, zeta_roll=row.y, zeta_pitch=0.645 * row.y), RPM)
        assert row.zeta_pitch == pytest.approx(0.645 * row.y)
        assert row.max_sigma_per_s == pytest.approx(sigma, rel=1e-10)
        assert (row.rpm_at_max, row.mode_at_max) == (rpm, mode)
    assert frame.attrs["eigen_evaluations"] == 4 * RPM.size


def test_points_that_break_a_constraint_are_invalid_with_a_reason():
    frame = plane.stability_plane(Model(), RPM, "zeta_roll", [0.5, 0.9], "xi1", [0.1, 0.3], ties=["zeta_pitch=1.5*zeta_roll"])
    by_point = frame.set_index(["x", "y"])
    assert by_point.loc[(0.5, 0.1), "valid"]
    for point, words in (((0.9, 0.1), "zeta_pitch must satisfy 0 <= zeta_pitch < 1"),
                         ((0.5, 0.3), "0 < xi1 < xi2 < 1")):
        row = by_point.loc[point]
        assert not row["valid"] and words in row["reason"]
        assert np.isnan(row["max_sigma_per_s"]) and row["mode_at_max"] == ""
    # the elastomer's equivalent stiffness K'(X) turns negative at large amplitudes
    valid, reason = point_validity(Model(), amplitude=np.array([0.00015, 0.0008]))
    assert list(valid) == [True, False] and "K'(X) <= 0" in reason[1]


def test_linear_system_refuses_invalid_points_and_unknown_fields():
    with pytest.raises(ValidationError, match="zeta_roll must satisfy"):
        eigen.linear_system(Model(), RPM, zeta_roll=np.array([[0.1], [1.2]]))
    with pytest.raises(ValidationError, match="not a scalar model field"):
        eigen.linear_system(Model(), RPM, zeta_rol=0.1)
    with pytest.raises(ValidationError, match="every location must be valid"):
        plane.location_plane(Model(), [0.1, 0.3], [0.2], RPM)


def test_plane_command(tmp_path, capsys):
    out, figure = tmp_path / "plane.csv", tmp_path / "plane.png"
    code = main(["plane", "--rpm", "450:600:25", "--x", "xi1=0.02:0.3:0.14", "--y", "xi2=0.2:0.3:0.1",
                 "--zeta-roll", "0.082", "--zeta-pitch", "0.0529", "--out", str(out), "--plot", str(figure)])
    assert code == 0 and figure.stat().st_size > 0
    frame = pd.read_csv(out, keep_default_na=False, na_values=[""])
    assert list(frame.columns[:5]) == ["x", "y", "max_sigma_per_s", "rpm_at_max", "mode_at_max"]
    assert len(frame) == 6 and frame["valid"].sum() == 4  # xi1 = 0.3 is beyond both xi2
    assert "got xi1=0.3, xi2=0.2" in frame["reason"].iloc[4]  # grid values without rounding noise


def test_interrupted_plane_keeps_the_finished_points(tmp_path, monkeypatch, capsys):
    real = plane.plane_chunks

    def chunks(*args, **kwargs):
        yield next(real(*args, **kwargs))
        raise KeyboardInterrupt

    monkeypatch.setattr(plane, "plane_chunks", chunks)
    monkeypatch.setattr(plane.eigen, "BLOCK_POINTS", 14)  # two points of seven speeds per chunk
    out = tmp_path / "plane.csv"
    code = main(["plane", "--rpm", "450:600:25", "--x", "xi1=0.02:0.06:0.02", "--y", "xi2=0.2:0.3:0.1", "--out", str(out)])
    assert code == 130
    assert len(pd.read_csv(out)) == 2
    assert "interrupted" in capsys.readouterr().err


@pytest.mark.parametrize("args, words", [
    (["--x", "xi3=0.1:0.2:0.1", "--y", "xi2=0.2:0.3:0.1"], "--x: 'xi3' is not a scalar model field"),
    (["--x", "xi1=0.1:0.2:0.1", "--y", "xi1=0.2:0.3:0.1"], "different fields"),
    (["--x", "xi1", "--y", "xi2=0.2:0.3:0.1"], "must read NAME=start:stop:step"),
    (["--x", "xi1=0.2:0.1:0.1", "--y", "xi2=0.2:0.3:0.1"], "stop must be >= start"),
    (["--x", "zeta_roll=0.1:0.2:0.1", "--y", "xi2=0.2:0.3:0.1", "--tie", "zeta_pitch=a*zeta_roll"], "--tie"),
    (["--x", "zeta_roll=0.1:0.2:0.1", "--y", "xi2=0.2:0.3:0.1", "--tie", "zeta_pitch=0.5*xi1"], "must be one of the varied"),
])
def test_plane_bad_input_is_one_line_and_exit_2(args, words, tmp_path, capsys):
    code = main(["plane", *args, "--out", str(tmp_path / "p.csv")])
    err = capsys.readouterr().err
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1
