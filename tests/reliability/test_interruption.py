"""Nothing lost, nothing hangs: maps and runs interrupted by Ctrl-C or a kill, resumed; inputs that used to hang.

Each test drives the installed command line in a child process and signals it,
as a user's terminal or a scheduler would: finished cells must be on disk as
they finish (in every execution mode), Ctrl-C must end any command promptly
with exit code 130 and keep them, and a rerun must resume without losing or
repeating a cell.
"""

import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest

from groundres.runtime.cli import main
from groundres.runtime.timedomain import COLUMNS, VERDICTS

#: A map of 40 cells that takes several seconds: long enough to be interrupted.
GRID = ["--rpm", "450:600:50", "--roll0-deg", "0.5:5:0.5", "--revs", "300", "--no-progress"]
#: Most seconds from Ctrl-C to the exit of the command.
PROMPT_S = 5.0


#: ``groundres ARGS`` in a child that says ``ready`` once the solver is imported, so that a signal
#: sent after it lands in the computation, not in the imports. The child takes Python's own SIGINT
#: handler, as a command run from a terminal has it: started from a shell's background job, the
#: test process (and so the child) would inherit SIGINT ignored.
CHILD = """
import signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)
import groundres.runtime.timedomain.maps, groundres.runtime.timedomain_figures
from groundres.runtime.cli import main
print("ready", flush=True)
sys.exit(main(sys.argv[1:]))
"""


def _start(*args):
    process = subprocess.Popen([sys.executable, "-c", CHILD, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert process.stdout.readline().strip() == "ready", process.stderr.read()[-2000:]
    return process


def _rows(path):
    """Complete data lines of a map CSV (the header excluded)."""
    if not path.exists():
        return 0
    return max(0, path.read_bytes().count(b"\n") - 1)


def _wait_for_rows(process, path, count, timeout=120):
    """Wait until ``path`` holds ``count`` rows while ``process`` still runs; fails if it ends first."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if _rows(path) >= count:
            assert process.poll() is None, "the map finished before its rows were on disk"
            return
        if process.poll() is not None:
            pytest.fail(f"the command ended (exit {process.returncode}) with {_rows(path)} rows on disk: "
                        f"rows were not written as cells finished\n{process.stderr.read()[-2000:]}")
        time.sleep(0.02)
    pytest.fail("no rows on disk in time")


def _interrupt(process):
    """SIGINT to ``process`` (as Ctrl-C would); its exit code and the seconds it took to exit."""
    start = time.monotonic()
    process.send_signal(signal.SIGINT)
    try:
        code = process.wait(timeout=60)
    except subprocess.TimeoutExpired:
        process.kill()
        pytest.fail("the command did not stop within 60 s of Ctrl-C")
    return code, time.monotonic() - start


def _valid(path):
    frame = pd.read_csv(path)
    assert tuple(frame.columns) == COLUMNS
    assert frame["verdict"].isin(VERDICTS).all() and not frame.duplicated(["rpm", "roll0_deg"]).any()
    return frame


@pytest.fixture
def reap():
    """Kill whatever child process a test leaves running."""
    started = []
    yield started.append
    for process in started:
        if process.poll() is None:
            process.kill()
            process.wait()


def test_ctrl_c_stops_a_serial_map_at_once_keeping_the_cells_already_on_disk(tmp_path, reap, capsys):
    out = tmp_path / "m.csv"
    process = _start("stability-map", *GRID, "--jobs", "1", "--out", str(out))
    reap(process)
    _wait_for_rows(process, out, 2)  # cells on disk as they finish, with --jobs 1 too
    code, seconds = _interrupt(process)
    err = process.stderr.read()
    assert code == 130 and seconds < PROMPT_S, (code, seconds, err[-2000:])
    assert err.strip().splitlines()[-1] == "groundres stability-map: interrupted"
    kept = _valid(out)
    assert 2 <= len(kept) < 40
    with open(out, "a") as fh:
        fh.write("600,5,sta")  # as a kill would leave a line cut mid-write
    # the rerun drops the cut line, runs only the rest, and the map is complete
    assert main(["stability-map", *GRID, "--jobs", "1", "--out", str(out)]) == 0
    assert "dropped 1 incomplete" in capsys.readouterr().err
    done = _valid(out)
    assert len(done) == 40
    pd.testing.assert_frame_equal(done.iloc[: len(kept)], kept)  # the kept rows are untouched


def test_ctrl_c_stops_a_pool_map_and_its_workers(tmp_path, reap):
    out = tmp_path / "m.csv"
    process = _start("stability-map", *GRID, "--jobs", "2", "--out", str(out))
    reap(process)
    _wait_for_rows(process, out, 2)
    workers = subprocess.run(["pgrep", "-P", str(process.pid)], capture_output=True, text=True).stdout.split()
    code, seconds = _interrupt(process)
    assert code == 130 and seconds < PROMPT_S, (code, seconds, process.stderr.read()[-2000:])
    assert len(_valid(out)) >= 2
    time.sleep(0.5)
    alive = [pid for pid in workers if os.path.exists(f"/proc/{pid}") and "zombie" not in _state(pid)]
    assert not alive, f"workers left running: {alive}"


def _state(pid):
    try:
        with open(f"/proc/{pid}/status") as fh:
            return next(line for line in fh if line.startswith("State:")).lower()
    except (OSError, StopIteration):
        return "gone"


def test_ctrl_c_stops_a_long_simulation_that_the_solver_would_swallow(reap):
    # CasADi swallows the KeyboardInterrupt inside IDAS: the run used to carry on to its end with exit 0
    process = _start("simulate", "--rpm", "450", "--roll0-deg", "2", "--revs", "30000")
    reap(process)
    time.sleep(1.0)  # well into the integration (about 10 s in all)
    assert process.poll() is None
    code, seconds = _interrupt(process)
    assert code == 130 and seconds < PROMPT_S, (code, seconds, process.stderr.read()[-2000:])


def test_resuming_rows_whose_settings_are_unknown_is_refused(tmp_path, capsys):
    out = tmp_path / "m.csv"
    grid = ["--rpm", "450,500", "--roll0-deg", "1,2", "--revs", "4", "--jobs", "1", "--no-progress"]
    assert main(["stability-map", *grid, "--out", str(out)]) == 0
    partial = tmp_path / "g.csv"
    partial.write_text("".join(out.read_text().splitlines(keepends=True)[:3]))  # head -3, without its settings file
    code = main(["stability-map", *grid, "--rtol", "1e-4", "--elastomer", "linear", "--out", str(partial)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--out" in err[0] and "unknown" in err[0]
    assert len(pd.read_csv(partial)) == 2  # nothing mixed in
    code = main(["stability-map", *grid, "--rtol", "1e-4", "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "options.rtol is 1e-06 there, 0.0001 now" in err[0]


def test_a_tolerance_that_used_to_hang_inside_idas_is_one_line_and_exit_2():
    # atol 1e-300 ran for minutes inside one IDAS call (the weighted error norm overflows): a time limit
    # here keeps a regression from hanging the suite; the other extreme inputs are in test_timedomain.py
    done = subprocess.run([sys.executable, "-m", "groundres.runtime.cli", "simulate", "--rpm", "450", "--roll0-deg", "2",
                           "--revs", "2", "--atol", "1e-300"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "--atol must satisfy" in done.stderr, done.stderr


def test_ctrl_c_stops_an_adaptive_map_and_the_rerun_runs_the_cells_of_an_uninterrupted_one(tmp_path, reap, capsys):
    out, reference = tmp_path / "m.csv", tmp_path / "uninterrupted.csv"
    adaptive = [*GRID, "--adaptive", "--coarse", "2", "--jobs", "1"]
    process = _start("stability-map", *adaptive, "--out", str(out))
    reap(process)
    _wait_for_rows(process, out, 4)
    code, seconds = _interrupt(process)
    assert code == 130 and seconds < PROMPT_S, (code, seconds, process.stderr.read()[-2000:])
    kept = _valid(out)
    assert len(kept) < 40
    assert main(["stability-map", *adaptive, "--out", str(out)]) == 0
    assert main(["stability-map", *adaptive, "--out", str(reference)]) == 0
    capsys.readouterr()
    done, whole = _valid(out), _valid(reference)
    assert len(done) == 40
    key = ["rpm", "roll0_deg"]
    done, whole = done.sort_values(key, ignore_index=True), whole.sort_values(key, ignore_index=True)
    assert done["computed"].tolist() == whole["computed"].tolist() and done["verdict"].tolist() == whole["verdict"].tolist()
    ran_before = kept[kept["computed"]]
    merged = ran_before.merge(done, on=key, suffixes=("", "_after"))
    assert (merged["message"] == merged["message_after"]).all()  # the runs kept were not run again
