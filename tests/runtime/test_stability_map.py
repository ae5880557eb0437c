"""The stability map: the same verdicts serially, on a process pool and on Dask; the CSV, resuming, bisection."""

import json
import re
import subprocess
import sys
import warnings

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from groundres.runtime import timedomain as td
from groundres.runtime.cli import main
from groundres.runtime.errors import GroundresWarning, ValidationError
from groundres.runtime.parameters import Model, time_domain_model
from groundres.runtime.timedomain import executors, maps, refine, table

MODEL = Model(zeta_roll=0.082, zeta_pitch=0.0529)
RPM = [450.0, 550.0]
ROLL = [0.1, 1.0, 10.0]
OPTIONS = {"revs": 12}


@pytest.fixture(scope="module")
def serial():
    return td.stability_map(MODEL, RPM, ROLL, progress=False, **OPTIONS)


def test_map_rows_and_columns(serial):
    assert tuple(serial.columns) == td.COLUMNS == (
        "rpm", "roll0_deg", "verdict", "growth_rate_per_s", "max_elastomer_deflection_mm", "left_calibrated_range",
        "negative_stiffness_reached", "status", "message", "computed",
    )
    assert len(serial) == 6
    assert serial[["rpm", "roll0_deg"]].values.tolist() == [[r, a] for r in RPM for a in ROLL]
    assert set(serial["verdict"]) <= set(td.VERDICTS)
    assert serial["computed"].all()
    big = serial[serial["roll0_deg"] == 10.0]
    assert (big["verdict"] == "unstable").all() and big["negative_stiffness_reached"].all()
    assert big["message"].str.contains("divergence bound").all()  # each cell keeps its run's message


def test_each_cell_is_the_run_of_simulate(serial):
    for row in serial.itertuples():
        run = td.simulate(MODEL, row.rpm, row.roll0_deg, revs=12, stop_when_decayed=True)
        assert (row.verdict, row.status, row.message) == (run.verdict.verdict, run.status, run.message)


def test_csv_is_appended_and_a_rerun_skips_finished_cells(tmp_path, serial, monkeypatch):
    out = tmp_path / "map.csv"
    first = td.stability_map(MODEL, RPM, ROLL[:2], out=out, progress=False, **OPTIONS)
    assert len(pd.read_csv(out)) == 4
    settings = json.loads((tmp_path / "map.csv.settings.json").read_text())
    assert settings["mode"] == "grid" and settings["options"]["revs"] == 12 and settings["options"]["stop_when_decayed"]
    calls = []
    real = maps.run_cell
    monkeypatch.setattr(maps, "run_cell", lambda *a: calls.append(a[1]) or real(*a))
    again = td.stability_map(MODEL, RPM, ROLL, out=out, progress=False, **OPTIONS)
    assert sorted(calls) == [(450.0, 10.0), (550.0, 10.0)]  # only the cells not in the file
    pd.testing.assert_frame_equal(again, serial)
    pd.testing.assert_frame_equal(first, serial[serial["roll0_deg"] < 5].reset_index(drop=True))
    assert len(pd.read_csv(out)) == 6


def test_the_csv_has_lf_line_ends_and_one_line_per_cell(tmp_path):
    out = tmp_path / "map.csv"
    td.stability_map(MODEL, [450.0], [1.0, 10.0], out=out, progress=False, revs=4)
    data = out.read_bytes()
    assert b"\r" not in data and data.endswith(b"\n") and data.count(b"\n") == 3


def test_resuming_with_other_settings_is_refused_naming_the_setting(tmp_path):
    out = tmp_path / "map.csv"
    td.stability_map(MODEL, [450.0], [1.0], out=out, progress=False, **OPTIONS)
    with pytest.raises(ValidationError, match=r"model\.zeta_roll is 0\.082 there, 0\.05 now") as refused:
        td.stability_map(MODEL.replace(zeta_roll=0.05), [450.0], [1.0], out=out, progress=False, **OPTIONS)
    assert refused.value.parameter == "out"
    with pytest.raises(ValidationError, match=r"options\.rtol is 1e-06 there, 0\.0001 now"):
        td.stability_map(MODEL, [450.0], [1.0], out=out, progress=False, rtol=1e-4, **OPTIONS)
    # the backend changes no result: a map may be resumed on another
    td.stability_map(MODEL, [450.0], [1.0], out=out, progress=False, backend="casadi", **OPTIONS)


def test_rows_without_their_settings_are_not_resumed(tmp_path):
    out = tmp_path / "map.csv"
    td.stability_map(MODEL, [450.0], [1.0, 2.0], out=out, progress=False, **OPTIONS)
    (tmp_path / "map.csv.settings.json").unlink()
    with pytest.raises(ValidationError, match="settings they were computed with are unknown"):
        td.stability_map(MODEL, [450.0], [1.0, 2.0], out=out, progress=False, rtol=1e-4, elastomer="linear", **OPTIONS)
    assert len(pd.read_csv(out)) == 2  # nothing mixed in


def test_a_legacy_eight_column_csv_is_resumed_once_rewritten(tmp_path, serial):
    out = tmp_path / "map.csv"
    legacy = serial[serial["rpm"] == 450.0][list(table.LEGACY_COLUMNS)]
    legacy.to_csv(out, index=False, float_format="%.10g")
    (tmp_path / "map.csv.settings.json").write_text(json.dumps(  # as the map wrote it before RunOptions
        {"model": {("elastomer" if k == "describing" else k): v for k, v in MODEL.to_dict().items()},
         "options": {"revs": 12, "elastomer": "nonlinear", "kinematics": "nonlinear", "stop_when_decayed": True}, "mode": "grid"}))
    again = td.stability_map(MODEL, RPM, ROLL, out=out, progress=False, **OPTIONS)
    written = pd.read_csv(out, keep_default_na=False)
    assert tuple(written.columns) == td.COLUMNS and len(written) == 6
    old = written[written["rpm"] == 450.0]
    assert (old["message"] == "").all() and old["computed"].all()
    pd.testing.assert_frame_equal(again.drop(columns="message"), serial.drop(columns="message"))


def test_cut_and_junk_lines_are_dropped_on_resume_and_a_second_writer_is_refused(tmp_path, serial):
    import fcntl

    out = tmp_path / "map.csv"
    td.stability_map(MODEL, RPM[:1], ROLL[:1], out=out, progress=False, **OPTIONS)
    with open(out, "a") as fh:
        fh.write("550,1,sta\n450,1,st")  # a junk line left by an old version, and a line cut by a kill
    with pytest.warns(GroundresWarning, match="dropped 2"):
        again = td.stability_map(MODEL, RPM, ROLL, out=out, progress=False, **OPTIONS)
    pd.testing.assert_frame_equal(again, serial)
    written = pd.read_csv(out)
    assert len(written) == 6 and set(written["verdict"]) <= set(td.VERDICTS) and not written.duplicated(["rpm", "roll0_deg"]).any()
    with open(tmp_path / "map.csv.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with pytest.raises(ValidationError, match="another stability map"):
            td.stability_map(MODEL, RPM, ROLL, out=out, progress=False, **OPTIONS)


def test_a_non_regular_out_is_refused(tmp_path):
    with pytest.raises(ValidationError, match="not a regular file"):
        td.stability_map(MODEL, [450.0], [1.0], out="/dev/null", progress=False, revs=1)
    with pytest.raises(ValidationError, match="not a regular file"):
        td.stability_map(MODEL, [450.0], [1.0], out=tmp_path, progress=False, revs=1)


def test_process_pool_gives_the_serial_verdicts(serial):
    pooled = td.stability_map(MODEL, RPM, ROLL, jobs=2, progress=False, **OPTIONS)
    pd.testing.assert_frame_equal(pooled, serial)


def test_a_map_has_no_more_workers_than_runs(serial, monkeypatch):
    """A map of fewer cells than ``jobs`` starts one worker a cell; a map of one cell runs in this process, without a pool."""
    assert isinstance(executors.executor(4, None, None, cells=1), executors.Inline)
    assert isinstance(executors.executor(1, None, None, cells=0), executors.Inline)
    made = []
    monkeypatch.setattr(executors, "Pool", lambda jobs, backend: made.append(jobs) or executors.Inline())
    one = td.stability_map(MODEL, RPM[:1], ROLL[:1], jobs=2, progress=False, **OPTIONS)
    td.stability_map(MODEL, RPM, ROLL[:1], jobs=8, progress=False, **OPTIONS)
    assert made == [2]  # the second map's two cells, two workers; the first map's one cell, none
    pd.testing.assert_frame_equal(one, serial.iloc[:1])


def test_dask_local_cluster_gives_the_serial_verdicts(serial):
    distributed = pytest.importorskip("distributed", reason="Dask is optional: pip install 'groundres[dask]'")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        on_dask = td.stability_map(MODEL, RPM, ROLL, scheduler=cluster.scheduler_address, progress=False, **OPTIONS)
    pd.testing.assert_frame_equal(on_dask, serial)


def test_without_dask_a_scheduler_is_one_line_naming_the_extra(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed raises ImportError
    with pytest.raises(ValidationError, match=r"pip install 'groundres\[dask\]'") as refused:
        td.stability_map(MODEL, [450.0], [1.0], scheduler="tcp://127.0.0.1:8786", progress=False)
    assert refused.value.parameter == "scheduler"
    out = tmp_path / "m.csv"
    code = main(["stability-map", "--rpm", "450", "--roll0-deg", "1", "--scheduler", "tcp://127.0.0.1:8786", "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--scheduler needs Dask" in err[0] and "groundres[dask]" in err[0]
    assert not out.exists()
    # without --scheduler the map needs no Dask
    assert len(td.stability_map(MODEL, [450.0], [1.0], progress=False, revs=2)) == 1


def test_a_failed_scheduler_leaves_no_file_that_blocks_the_next_run(tmp_path, monkeypatch, capsys):
    pytest.importorskip("distributed", reason="Dask is optional: pip install 'groundres[dask]'")
    monkeypatch.setattr(executors, "DASK_CONNECT_TIMEOUT_S", 1)
    out = tmp_path / "m.csv"
    code = main(["stability-map", "--rpm", "450", "--roll0-deg", "1", "--revs", "2", "--scheduler", "tcp://127.0.0.1:1",
                 "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--scheduler tcp://127.0.0.1:1: cannot connect" in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == []
    code = main(["stability-map", "--rpm", "450", "--roll0-deg", "1", "--revs", "2", "--rtol", "1e-7", "--jobs", "1",
                 "--out", str(out), "--no-progress"])
    assert code == 0, capsys.readouterr().err


def test_boundary_bisection_brackets_the_threshold(tmp_path):
    out = tmp_path / "boundary.csv"
    runs, boundary = td.stability_boundary(MODEL, [550.0], np.arange(0.1, 2.01, 0.1), out=out, progress=False, revs=20)
    row = boundary.iloc[0]
    assert row["roll0_not_stable_deg"] - row["roll0_stable_deg"] <= 0.1 + 1e-12
    stable = runs[np.isclose(runs["roll0_deg"], row["roll0_stable_deg"])]["verdict"].iloc[0]
    above = runs[np.isclose(runs["roll0_deg"], row["roll0_not_stable_deg"])]["verdict"].iloc[0]
    assert stable == "stable" and above != "stable"
    assert len(runs) <= 2 + 6  # the endpoints and about log2(19) midpoints, not the 20 grid cells
    # resuming the bisection runs nothing new and finds the same boundary
    again_runs, again = td.stability_boundary(MODEL, [550.0], np.arange(0.1, 2.01, 0.1), out=out, progress=False, revs=20)
    pd.testing.assert_frame_equal(again, boundary)
    pd.testing.assert_frame_equal(again_runs, runs)


def test_every_speed_gets_its_boundary_or_a_note_whatever_its_float():
    # 400.1:400.3:0.1 holds 400.20000000000005, whose float did not survive the CSV key's rounding:
    # its row used to be left blank, with no note
    rpm = 400.1 + 0.1 * np.arange(3)
    assert rpm[1] != float(f"{rpm[1]:.10g}")
    _, boundary = td.stability_boundary(MODEL, rpm, np.arange(0.5, 9.01, 0.5), progress=False, revs=20)
    assert boundary["rpm"].tolist() == [400.1, 400.2, 400.3]
    for row in boundary.itertuples():
        assert np.isfinite(row.boundary_roll0_deg) or row.note, row


def test_cli_map_with_plot_and_bad_input(tmp_path, capsys):
    out, plot = tmp_path / "m.csv", tmp_path / "m.png"
    code = main(["stability-map", "--rpm", "450:550:100", "--roll0-deg", "1,10", "--revs", "8", "--jobs", "1",
                 "--no-progress", "--out", str(out), "--plot", str(plot)])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    frame = pd.read_csv(out)
    assert tuple(frame.columns) == td.COLUMNS
    assert len(frame) == 4 and plot.stat().st_size > 10_000
    assert "negative-stiffness" in captured.err
    for args, flag in ((["--rpm", "700:250:10", "--roll0-deg", "1"], "--rpm"), (["--rpm", "5", "--roll0-deg", "1"], "--rpm"),
                       (["--rpm", "450", "--roll0-deg", "1,31"], "--roll0-deg"), (["--rpm", "450", "--roll0-deg", "1", "--jobs", "0"], "--jobs"),
                       (["--rpm", "250:700:0.01", "--roll0-deg", "0.001:29:0.001"], "--rpm")):
        try:
            code = main(["stability-map", *args, "--out", str(tmp_path / "bad.csv")])
        except SystemExit as exit:
            code = exit.code
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1 and flag in err[0], (args, err)
    assert not (tmp_path / "bad.csv").exists()


def test_cli_boundary_into_a_folder_is_refused_before_computing(tmp_path, capsys, monkeypatch):
    (tmp_path / "b_boundary.csv").mkdir()
    monkeypatch.setattr(maps, "run_cell", lambda *a: pytest.fail("computed before refusing"))
    code = main(["stability-map", "--rpm", "450", "--roll0-deg", "1,2", "--boundary", "--jobs", "1", "--no-progress",
                 "--out", str(tmp_path / "b.csv")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--boundary" in err[0] and "is a directory" in err[0]
    assert not (tmp_path / "b.csv").exists()


def test_cli_and_python_maps_agree_and_share_settings(tmp_path, capsys):
    out = tmp_path / "cli.csv"
    assert main(["stability-map", "--rpm", "450,550", "--roll0-deg", "1,10", "--revs", "8", "--jobs", "1", "--no-progress",
                 "--out", str(out)]) == 0
    capsys.readouterr()
    python = td.stability_map(rpm=[450, 550], roll0_deg=[1, 10], revs=8, progress=False)
    cli = pd.read_csv(out, keep_default_na=False).sort_values(["rpm", "roll0_deg"], ignore_index=True)
    assert cli["verdict"].tolist() == python["verdict"].tolist()
    recorded = json.loads((tmp_path / "cli.csv.settings.json").read_text())
    assert recorded["model"] == time_domain_model().to_dict()
    # the Python map resumes the CLI's file: same settings
    again = td.stability_map(rpm=[450, 550], roll0_deg=[1, 10], revs=8, progress=False, out=out)
    assert again["verdict"].tolist() == python["verdict"].tolist()


def test_the_map_takes_numpy_inputs_and_refuses_bad_ones():
    frame = td.stability_map(MODEL, np.float64(450), np.arange(1, 3), progress=False, revs=np.int64(2))
    assert frame["roll0_deg"].tolist() == [1.0, 2.0]
    for kwargs, parameter in (({"rpm": "fast"}, "rpm"), ({"roll0_deg": [[1, 2]]}, "roll0_deg"), ({"jobs": 1.5}, "jobs"),
                              ({"progress": "no"}, "progress"), ({"rvs": 3}, "rvs")):
        with pytest.raises(ValidationError) as refused:
            td.stability_map(**{"model": MODEL, "rpm": 450, "roll0_deg": 1, "progress": False, **kwargs})
        assert refused.value.parameter == parameter


def test_the_maps_refuse_a_tangent_law_they_cannot_run_before_any_cell(tmp_path, monkeypatch):
    # the tangent law needs the polynomial rising at x_c: at 3 mm it falls, a bad input, not a map of failed cells
    monkeypatch.setattr(maps, "run_cell", lambda *a: pytest.fail("computed before refusing"))
    tangent = Model(zeta_roll=0.082, zeta_pitch=0.0529, extrapolation="tangent", calibrated_deflection_m=0.003)
    for call, extra in ((td.stability_map, {}), (td.stability_map, {"adaptive": True}), (td.stability_boundary, {})):
        with pytest.raises(ValidationError, match="calibrated_deflection_m") as refused:
            call(tangent, [450.0], [1.0, 2.0], out=tmp_path / "m.csv", progress=False, **extra)
        assert refused.value.parameter == "calibrated_deflection_m"
    assert not (tmp_path / "m.csv").exists()


def test_a_plain_script_without_a_main_guard_runs_the_map(tmp_path):
    script = tmp_path / "plain.py"
    script.write_text("from groundres.runtime.timedomain import stability_map\n"
                      "print(len(stability_map(rpm=[450, 550], roll0_deg=[1.0], revs=2, progress=False)))\n")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "2", done.stderr[-2000:]
    # asking for workers there is a clear error, not BrokenProcessPool
    script.write_text("from groundres.runtime.timedomain import stability_map\n"
                      "stability_map(rpm=[450, 550], roll0_deg=[1.0], revs=2, progress=False, jobs=2)\n")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    # the error the script ends with (the multiprocessing resource tracker may warn after it, about the
    # semaphores of the workers that the broken pool terminated)
    raised = [line for line in done.stderr.splitlines() if re.match(r"[\w.]+(Error|Exception|Pool): ", line)]
    assert done.returncode != 0 and raised[-1].startswith("groundres.runtime.errors.GroundresError: "), done.stderr[-2000:]
    assert "if __name__ == '__main__':" in raised[-1]


def test_progress_says_how_many_cells_remain(capsys):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        td.stability_map(MODEL, [450.0], [1.0, 2.0, 3.0], progress=True, revs=2)
    err = capsys.readouterr().err
    assert "0 cells remain" in err and "3/3" in err


# Adaptive maps (runtime/timedomain/refine.py): the rule on fields known in closed form, then on real runs.


def _refined(field, shape, coarse):
    """Replay the adaptive rule on ``field(i, j) -> verdict``: ``(rows of every cell, cells run)``."""
    speeds, angles = [float(i) for i in range(shape[0])], [float(j) for j in range(shape[1])]
    rows = {}

    def row(i, j):
        return {"verdict": field(i, j), "left_calibrated_range": False, "negative_stiffness_reached": False, "status": 0}

    refinement = refine.Refinement(speeds, angles, coarse)
    for cell in refinement.first():
        rows[cell] = row(*map(int, cell))
    run = set(rows)
    for spacing in refinement.spacings[:-1]:
        for stage in refinement.stages(spacing):
            cells, inferred = refine.decide(stage, rows)
            for cell in cells:
                rows[cell] = row(*map(int, cell))
            run |= set(cells)
            for cell, neighbour, span in inferred:
                rows[cell] = refine.inferred_row(cell, neighbour, span)
    return rows, run


def test_the_adaptive_rule_reproduces_a_boundary_and_runs_only_near_it():
    # a stability boundary roll0 = f(rpm) (a parabola) on a 46 x 100 grid: every cell exactly, about a fifth of them run
    def field(i, j):
        return "unstable" if j > 20 + 0.08 * (i - 23) ** 2 else "stable"

    rows, run = _refined(field, (46, 100), 8)
    assert all(rows[(float(i), float(j))]["verdict"] == field(i, j) for i in range(46) for j in range(100))
    assert len(rows) == 4600 and len(run) < 0.25 * 4600
    inferred = [row for cell, row in rows.items() if cell not in run]
    assert all(not row["computed"] and np.isnan(row["growth_rate_per_s"]) and "inferred" in row["message"] for row in inferred)


def test_an_island_smaller_than_the_coarse_spacing_is_missed_and_a_finer_start_finds_it():
    # what the docs say the rule can miss: a 2 x 2 pocket between the cells of the first level
    def field(i, j):
        return "limit_cycle" if (i, j) in {(10, 11), (10, 12), (11, 11), (11, 12)} else "stable"

    rows, _ = _refined(field, (20, 20), 8)
    assert all(row["verdict"] == "stable" for row in rows.values())
    rows, _ = _refined(field, (20, 20), 2)
    assert all(rows[(float(i), float(j))]["verdict"] == field(i, j) for i in range(20) for j in range(20))


def test_flags_and_status_refine_like_verdicts():
    speeds, angles = [float(i) for i in range(9)], [float(j) for j in range(9)]
    base = {"verdict": "stable", "left_calibrated_range": False, "negative_stiffness_reached": False, "status": 2}
    refinement = refine.Refinement(speeds, angles, 8)
    edges, centres = refinement.stages(8)
    for flag, value in (("left_calibrated_range", True), ("negative_stiffness_reached", True), ("status", 0), ("verdict", "unstable")):
        rows = {cell: dict(base) for cell in refinement.first()}
        rows[(8.0, 8.0)][flag] = value
        run, inferred = refine.decide(edges, rows)
        assert set(run) == {(4.0, 8.0), (8.0, 4.0)}, flag
        assert {cell for cell, _, _ in inferred} == {(0.0, 4.0), (4.0, 0.0)}, flag
        for cell, neighbour, _ in inferred:
            rows[cell] = neighbour
        for cell, seen in (((4.0, 8.0), value), ((8.0, 4.0), base[flag])):  # the corner's value reaches one edge cell
            rows[cell] = {**base, flag: seen}
        run, inferred = refine.decide(centres, rows)
        assert run == [(4.0, 4.0)] and not inferred, flag  # its edge cells disagree
        rows[(4.0, 8.0)] = dict(base)
        run, inferred = refine.decide(centres, rows)
        assert not run and [cell for cell, _, _ in inferred] == [(4.0, 4.0)], flag  # they agree: inferred, from closer than the corners


def test_a_centre_is_decided_from_the_edge_cells_around_it_and_runs_a_subset_of_what_the_corners_ask_for():
    """On a curved boundary the two-stage rule gives every cell as the field has it and runs no cell the corners alone would not."""
    def field(i, j):
        return "unstable" if (i - 3) ** 2 + (j - 40) ** 2 < 30 ** 2 else "stable"

    rows, run = _refined(field, (46, 100), 8)
    assert all(rows[(float(i), float(j))]["verdict"] == field(i, j) for i in range(46) for j in range(100))
    speeds, angles = [float(i) for i in range(46)], [float(j) for j in range(100)]
    refinement = refine.Refinement(speeds, angles, 8)
    corners = set(refinement.first())
    for spacing in refinement.spacings[:-1]:
        edges, centres = refinement.stages(spacing)
        for cell, neighbours, (low_i, high_i, low_j, high_j) in edges + centres:
            around = neighbours if len(neighbours) == 2 else [(low_i, low_j), (low_i, high_j), (high_i, low_j), (high_i, high_j)]
            if len({rows[c]["verdict"] for c in around}) > 1:  # a centre's box corners, rather than its edge cells
                corners.add(cell)
    assert run <= corners and len(run) < len(corners)


@settings(max_examples=150, deadline=None)
@given(st.integers(1, 33), st.integers(1, 33), st.sampled_from([1, 2, 4, 8, 16]), st.floats(0, 33), st.floats(0, 33),
       st.floats(0, 20), st.randoms(use_true_random=False))
def test_any_grid_gets_every_cell_and_the_frontier_runs_the_stage_rules_cells_in_any_order(m, n, coarse, x, y, radius, order):
    """A disc of one verdict on any grid and first spacing: every cell decided once, and the cells the frontier runs,
    with cells finishing in a random order, are those of the stage-by-stage rule, with the same verdicts."""
    def row(cell):
        inside = (cell[0] - x) ** 2 + (cell[1] - y) ** 2 < radius ** 2
        return {"verdict": "unstable" if inside else "stable", "left_calibrated_range": False, "negative_stiffness_reached": False,
                "status": 0}

    refinement = refine.Refinement([float(i) for i in range(m)], [float(j) for j in range(n)], coarse)
    by_stage, run = _refined(lambda i, j: row((i, j))["verdict"], (m, n), coarse)
    frontier, rows, pending = refine.Frontier(refinement), {}, list(refinement.first())
    ran = set(pending)
    while pending:
        settled = [pending.pop(order.randrange(len(pending)))]
        rows[settled[0]] = row(settled[0])
        while settled:
            more, inferred = frontier.settle(settled.pop(), rows)
            pending += more
            ran |= set(more)
            for cell, neighbour, span in inferred:
                rows[cell] = refine.inferred_row(cell, neighbour, span)
                settled.append(cell)
    assert len(rows) == len(by_stage) == m * n and frontier.undecided == 0
    assert ran == run and all(rows[c]["verdict"] == by_stage[c]["verdict"] for c in rows)


class _Finishing:
    """An executor whose cells finish one at a time, in an order chosen by ``pick(pending)``; it records what it was given."""

    capacity = 10**6

    def __init__(self, pick):
        self.pick, self.events = pick, []

    def submit(self, fn, *args):
        self.events.append(("submit", args[1]))
        return executors._Deferred(fn, args)

    def wait(self, pending):
        future = self.pick(list(pending))
        self.events.append(("finish", future._call[1][1]))
        future.result()
        return [future]

    def close(self, cancel=False):
        pass


def _field_row(model, cell, options):
    """A map row of the closed-form boundary ``roll0 > 6 + 0.05 (rpm - 110)^2``."""
    verdict = "unstable" if cell[1] > 6 + 0.05 * (cell[0] - 110) ** 2 else "stable"
    return {"rpm": cell[0], "roll0_deg": cell[1], "verdict": verdict, "growth_rate_per_s": 0.0, "max_elastomer_deflection_mm": 0.0,
            "left_calibrated_range": False, "negative_stiffness_reached": False, "status": 0, "message": "", "computed": True}


def test_the_adaptive_map_decides_a_cell_once_its_neighbours_finish_and_runs_the_cells_of_the_level_rule(monkeypatch):
    speeds, angles = [100.0 + i for i in range(21)], [float(j) for j in range(20)]
    by_index, run_index = _refined(lambda i, j: _field_row(None, (100.0 + i, j), None)["verdict"], (21, 20), 4)
    expected = {(100.0 + i, j): row for (i, j), row in by_index.items()}
    run = {(100.0 + i, j) for i, j in run_index}
    first = set(refine.Refinement(speeds, angles, 4).first())
    monkeypatch.setattr(maps, "run_cell", _field_row)
    rng = np.random.default_rng(1)
    for pick in (lambda pending: pending[0], lambda pending: pending[rng.integers(len(pending))], lambda pending: pending[-1]):
        runner = _Finishing(pick)
        monkeypatch.setattr(maps, "make_executor", lambda jobs, scheduler, backend, cells=None: runner)
        frame = td.stability_map(MODEL, speeds, angles, progress=False, adaptive=True, coarse=4)
        assert set(map(tuple, frame.loc[frame["computed"], ["rpm", "roll0_deg"]].values.tolist())) == run  # whatever the order
        assert frame["verdict"].tolist() == [expected[(i, j)]["verdict"] for i in speeds for j in angles]
        # the first cell beyond the first level is run while cells of the first level are still running
        at = next(k for k, (what, cell) in enumerate(runner.events) if what == "submit" and cell not in first)
        assert sum(what == "finish" for what, _ in runner.events[:at]) < len(first)


#: A small map with every verdict and islands of near-neutral responses: 7 speeds x 12 angles, 12 revolutions; from
#: ``coarse`` 2 the adaptive map finds every cell, from 4 it misses the islands.
A_RPM = [400.0, 450.0, 500.0, 550.0, 600.0, 650.0, 700.0]
A_ROLL = [0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0]


@pytest.fixture(scope="module")
def full_and_adaptive():
    full = td.stability_map(MODEL, A_RPM, A_ROLL, progress=False, **OPTIONS)
    adaptive = td.stability_map(MODEL, A_RPM, A_ROLL, progress=False, adaptive=True, coarse=2, **OPTIONS)
    return full, adaptive


def test_the_adaptive_map_gives_the_full_maps_verdicts_running_fewer_cells(full_and_adaptive):
    full, adaptive = full_and_adaptive
    assert tuple(adaptive.columns) == td.COLUMNS and len(adaptive) == len(full) == 84
    assert adaptive["verdict"].tolist() == full["verdict"].tolist()
    run = adaptive["computed"]
    assert 0 < run.sum() < len(adaptive)
    pd.testing.assert_frame_equal(adaptive[run].reset_index(drop=True), full[run].reset_index(drop=True))  # the runs are the full map's
    inferred = adaptive[~run]
    assert inferred["growth_rate_per_s"].isna().all() and inferred["max_elastomer_deflection_mm"].isna().all()
    assert inferred["message"].str.startswith("not run: inferred from the cells at rpm").all()
    signature = list(refine.SIGNATURE)
    pd.testing.assert_frame_equal(inferred[signature].reset_index(drop=True), full[~run][signature].reset_index(drop=True))


def test_islands_missed_from_a_coarse_start_are_inferred_and_a_finer_start_on_the_same_file_finds_them(full_and_adaptive, tmp_path,
                                                                                                          monkeypatch):
    full, finer = full_and_adaptive
    out = tmp_path / "m.csv"
    coarse = td.stability_map(MODEL, A_RPM, A_ROLL, out=out, progress=False, adaptive=True, coarse=4, **OPTIONS)
    missed = coarse["verdict"] != full["verdict"]
    assert missed.any() and not coarse.loc[missed, "computed"].any()  # every cell it gets wrong is one it inferred
    assert "neutral" in set(full.loc[missed, "verdict"])  # the islands of near-neutral responses at 500-550 and 600 rpm
    real, calls = maps.run_cell, []
    monkeypatch.setattr(maps, "run_cell", lambda *a: calls.append(a[1]) or real(*a))
    again = td.stability_map(MODEL, A_RPM, A_ROLL, out=out, progress=False, adaptive=True, coarse=2, **OPTIONS)
    assert again["verdict"].tolist() == full["verdict"].tolist()
    assert len(calls) == int(finer["computed"].sum() - (coarse["computed"] & finer["computed"]).sum())  # only the cells it adds


def test_the_cells_an_adaptive_map_runs_do_not_depend_on_the_workers(full_and_adaptive, tmp_path):
    _, serial = full_and_adaptive
    pooled = td.stability_map(MODEL, A_RPM, A_ROLL, jobs=2, progress=False, adaptive=True, coarse=2, **OPTIONS)
    pd.testing.assert_frame_equal(pooled, serial)


def test_an_interrupted_adaptive_map_resumes_to_the_cells_of_the_uninterrupted_one(full_and_adaptive, tmp_path, monkeypatch):
    _, uninterrupted = full_and_adaptive
    out = tmp_path / "adaptive.csv"
    real, calls = maps.run_cell, []

    def interrupted_after(limit):
        def run_cell(*args):
            if len(calls) == limit:
                raise KeyboardInterrupt
            calls.append(args[1])
            return real(*args)
        return run_cell

    monkeypatch.setattr(maps, "run_cell", interrupted_after(40))  # inside the second level (the first runs 28 cells)
    with pytest.raises(KeyboardInterrupt):
        td.stability_map(MODEL, A_RPM, A_ROLL, out=out, progress=False, adaptive=True, coarse=2, **OPTIONS)
    written = pd.read_csv(out, keep_default_na=False)
    assert (~written["computed"]).any()  # the second level's inferences were written before its runs
    first = list(calls)
    monkeypatch.setattr(maps, "run_cell", interrupted_after(10**9))
    resumed = td.stability_map(MODEL, A_RPM, A_ROLL, out=out, progress=False, adaptive=True, coarse=2, **OPTIONS)
    pd.testing.assert_frame_equal(resumed, uninterrupted)
    assert len(calls) == len(set(calls)) == int(uninterrupted["computed"].sum())  # every run once, no other
    assert set(calls) == set(map(tuple, uninterrupted.loc[uninterrupted["computed"], ["rpm", "roll0_deg"]].values.tolist()))
    again = pd.read_csv(out, keep_default_na=False)
    assert len(again) == len(uninterrupted) and not again.duplicated(["rpm", "roll0_deg"]).any()
    assert len(first) < len(calls)
    # a full map on the same file runs only the inferred cells
    calls.clear()
    full = td.stability_map(MODEL, A_RPM, A_ROLL, out=out, progress=False, **OPTIONS)
    assert len(calls) == int((~uninterrupted["computed"]).sum()) and full["computed"].all()
    pd.testing.assert_frame_equal(full, full_and_adaptive[0])


def test_the_adaptive_maps_figure_is_the_same_twice(full_and_adaptive, tmp_path):
    from groundres.runtime import timedomain_figures

    _, adaptive = full_and_adaptive
    again = td.stability_map(MODEL, A_RPM, A_ROLL, jobs=2, progress=False, adaptive=True, coarse=2, **OPTIONS)
    paths = [tmp_path / "a.png", tmp_path / "b.png"]
    for frame, path in zip((adaptive, again), paths):
        timedomain_figures.stability_map(frame, path)
    assert paths[0].read_bytes() == paths[1].read_bytes()


def test_adaptive_inputs_are_checked_at_the_door(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(maps, "run_cell", lambda *a: pytest.fail("computed before refusing"))
    for kwargs, parameter in (({"coarse": 4}, "coarse"), ({"adaptive": True, "coarse": 3}, "coarse"),
                              ({"adaptive": True, "coarse": 2048}, "coarse"), ({"adaptive": "yes"}, "adaptive")):
        with pytest.raises(ValidationError) as refused:
            td.stability_map(MODEL, [450.0], [1.0], progress=False, **kwargs)
        assert refused.value.parameter == parameter
    for args, flag in ((["--adaptive", "--coarse", "6"], "--coarse"), (["--coarse", "4"], "--coarse"),
                       (["--adaptive", "--boundary"], "--adaptive")):
        code = main(["stability-map", "--rpm", "450,500", "--roll0-deg", "1,2", *args, "--out", str(tmp_path / "m.csv")])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2 and len(err) == 1 and flag in err[0], (args, err)
    assert not (tmp_path / "m.csv").exists()


def test_the_cli_adaptive_map_says_how_many_cells_it_ran(tmp_path, capsys):
    out = tmp_path / "m.csv"
    assert main(["stability-map", "--rpm", "450:650:50", "--roll0-deg", "1,2,4,8,10", "--revs", "8", "--jobs", "1", "--adaptive",
                 "--coarse", "2", "--no-progress", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    frame = pd.read_csv(out, keep_default_na=False)
    run = int((frame["computed"].astype(str) == "True").sum())
    assert len(frame) == 25 and f"25 cells, {run} run, {25 - run} inferred" in printed


def test_cli_map_takes_the_extrapolation_and_a_resume_must_keep_it(tmp_path, capsys):
    """450 rpm, 10 deg: the polynomial's run diverges past its negative stiffness, the tangent law's decays."""
    out = tmp_path / "m.csv"
    args = ["stability-map", "--rpm", "450", "--roll0-deg", "10", "--revs", "40", "--jobs", "1", "--out", str(out)]
    assert main([*args, "--extrapolation", "tangent"]) == 0
    row = pd.read_csv(out).iloc[0]
    assert row["verdict"] == "stable" and row["left_calibrated_range"] and not row["negative_stiffness_reached"]
    assert json.loads((tmp_path / "m.csv.settings.json").read_text())["model"]["extrapolation"] == "tangent"
    capsys.readouterr()
    assert main(args) == 2  # the polynomial law on a tangent map: other settings
    assert "extrapolation" in capsys.readouterr().err
    polynomial = td.stability_map(time_domain_model(), [450.0], [10.0], progress=False, revs=40)
    assert polynomial["verdict"].iloc[0] == "unstable" and polynomial["negative_stiffness_reached"].iloc[0]
