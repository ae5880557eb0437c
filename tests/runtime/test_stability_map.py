"""The stability map: the same verdicts serially, on a process pool and on Dask; resumable CSV; bisection."""

import json

import numpy as np
import pandas as pd
import pytest

from groundres.runtime import stability_map as sm
from groundres.runtime.cli import main
from groundres.runtime.errors import ValidationError
from groundres.runtime.parameters import Model

MODEL = Model(zeta_roll=0.082, zeta_pitch=0.0529)
RPM = [450.0, 550.0]
ROLL = [0.1, 1.0, 10.0]
OPTIONS = {"revs": 12}


@pytest.fixture(scope="module")
def serial():
    return sm.stability_map(MODEL, RPM, ROLL, jobs=1, progress=False, **OPTIONS)


def test_map_rows_and_columns(serial):
    assert tuple(serial.columns) == sm.COLUMNS
    assert len(serial) == 6
    assert serial[["rpm", "roll0_deg"]].values.tolist() == [[r, a] for r in RPM for a in ROLL]
    assert set(serial["verdict"]) <= set(("stable", "unstable", "limit_cycle", "solver_failed"))
    big = serial[serial["roll0_deg"] == 10.0]
    assert (big["verdict"] == "unstable").all() and big["negative_stiffness_reached"].all()


def test_csv_is_appended_and_a_rerun_skips_finished_cells(tmp_path, serial, monkeypatch):
    out = tmp_path / "map.csv"
    first = sm.stability_map(MODEL, RPM, ROLL[:2], out=out, jobs=1, progress=False, **OPTIONS)
    assert len(pd.read_csv(out)) == 4
    assert json.loads((tmp_path / "map.csv.settings.json").read_text())["mode"] == "grid"
    calls = []
    real = sm.run_cell
    monkeypatch.setattr(sm, "run_cell", lambda *a: calls.append(a[1:3]) or real(*a))
    again = sm.stability_map(MODEL, RPM, ROLL, out=out, jobs=1, progress=False, **OPTIONS)
    assert sorted(calls) == [(450.0, 10.0), (550.0, 10.0)]  # only the cells not in the file
    pd.testing.assert_frame_equal(again, serial)
    pd.testing.assert_frame_equal(first, serial[serial["roll0_deg"] < 5].reset_index(drop=True))
    assert len(pd.read_csv(out)) == 6


def test_resuming_with_other_settings_is_refused(tmp_path):
    out = tmp_path / "map.csv"
    sm.stability_map(MODEL, [450.0], [1.0], out=out, jobs=1, progress=False, **OPTIONS)
    with pytest.raises(ValidationError, match="other settings"):
        sm.stability_map(MODEL.replace(zeta_roll=0.05), [450.0], [1.0], out=out, jobs=1, progress=False, **OPTIONS)


def test_process_pool_gives_the_serial_verdicts(serial):
    pooled = sm.stability_map(MODEL, RPM, ROLL, jobs=2, progress=False, **OPTIONS)
    pd.testing.assert_frame_equal(pooled, serial)


def test_dask_local_cluster_gives_the_serial_verdicts(serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        on_dask = sm.stability_map(MODEL, RPM, ROLL, scheduler=cluster.scheduler_address, progress=False, **OPTIONS)
    pd.testing.assert_frame_equal(on_dask, serial)


def test_boundary_bisection_brackets_the_threshold(tmp_path):
    out = tmp_path / "boundary.csv"
    runs, boundary = sm.stability_boundary(MODEL, [550.0], np.arange(0.1, 2.01, 0.1), out=out, jobs=1, progress=False, revs=20)
    row = boundary.iloc[0]
    assert row["roll0_not_stable_deg"] - row["roll0_stable_deg"] <= 0.1 + 1e-12
    stable = runs[np.isclose(runs["roll0_deg"], row["roll0_stable_deg"])]["verdict"].iloc[0]
    above = runs[np.isclose(runs["roll0_deg"], row["roll0_not_stable_deg"])]["verdict"].iloc[0]
    assert stable == "stable" and above != "stable"
    assert len(runs) <= 2 + 6  # the endpoints and about log2(19) midpoints, not the 20 grid cells
    # resuming the bisection runs nothing new and finds the same boundary
    again_runs, again = sm.stability_boundary(MODEL, [550.0], np.arange(0.1, 2.01, 0.1), out=out, jobs=1, progress=False, revs=20)
    pd.testing.assert_frame_equal(again, boundary)


def test_cli_map_with_plot_and_bad_input(tmp_path, capsys):
    out, plot = tmp_path / "m.csv", tmp_path / "m.png"
    code = main(["stability-map", "--rpm", "450:550:100", "--roll0-deg", "1,10", "--revs", "8", "--jobs", "1",
                 "--no-progress", "--out", str(out), "--plot", str(plot)])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    frame = pd.read_csv(out)
    assert list(frame.columns[:5]) == ["rpm", "roll0_deg", "verdict", "growth_rate_per_s", "max_elastomer_deflection_mm"]
    assert len(frame) == 4 and plot.stat().st_size > 10_000
    assert "negative-stiffness" in captured.err
    try:
        code = main(["stability-map", "--rpm", "700:250:10", "--roll0-deg", "1", "--out", str(out)])
    except SystemExit as exit:
        code = exit.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--rpm" in err[0]


def test_a_row_cut_short_is_run_again_and_a_second_writer_is_refused(tmp_path, serial):
    import fcntl

    out = tmp_path / "map.csv"
    sm.stability_map(MODEL, RPM[:1], ROLL[:1], out=out, jobs=1, progress=False, **OPTIONS)
    with open(out, "a") as fh:
        fh.write("450,1,sta")  # killed mid-line
    again = sm.stability_map(MODEL, RPM, ROLL, out=out, jobs=1, progress=False, **OPTIONS)
    pd.testing.assert_frame_equal(again, serial)
    with open(tmp_path / "map.csv.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with pytest.raises(ValidationError, match="another stability map"):
            sm.stability_map(MODEL, RPM, ROLL, out=out, jobs=1, progress=False, **OPTIONS)
