"""Stability map of the nonlinear rotor/fuselage over rotor speed x initial roll disturbance.

Each cell ``(rpm, roll0_deg)`` is one :func:`~groundres.runtime.timedomain.simulate`
run (every other initial condition zero) and its verdict. The map:

- runs the cells in parallel: a pool of ``jobs`` worker processes (each
  loads the generated functions once, in its initializer, and keeps its own
  integrator cache), or the workers of a Dask ``distributed`` scheduler given
  its address; ``jobs=1`` runs in this process;
- shows a progress bar (tqdm, on stderr);
- appends every finished cell to the output CSV at once (one line, flushed),
  so that a rerun after an interruption skips the cells already there. The
  settings of the map (model and run options) are kept beside it in
  ``<out>.settings.json``; resuming with other settings is refused, and a
  lock on ``<out>.lock`` keeps two maps from writing one file;
- in *boundary* mode, instead of the full grid, bisects the initial roll at
  each speed between the smallest and largest of ``roll0_deg`` down to their
  spacing, for the threshold where the response stops being stable.

A cell never crashes the map: a solver failure is the verdict
``solver_failed``; an unexpected error in a worker becomes the same verdict
with the error in ``message``.

CSV columns (``COLUMNS``): ``rpm, roll0_deg, verdict, growth_rate_per_s,
max_elastomer_deflection_mm, left_calibrated_range,
negative_stiffness_reached, status``.
"""

import csv
import fcntl
import json
import os
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor
from concurrent.futures import wait as wait_local
from dataclasses import asdict
from multiprocessing import get_context
from pathlib import Path

import numpy as np
import pandas as pd

from . import contract, generated
from .errors import ValidationError
from .operating_point import check_rpm
from .timedomain import DEFAULT_EPS_M_S, ELASTOMERS, KINEMATICS, function_name, simulate, time_domain_system
from .verdict import VERDICTS

COLUMNS = (
    "rpm",
    "roll0_deg",
    "verdict",
    "growth_rate_per_s",
    "max_elastomer_deflection_mm",
    "left_calibrated_range",
    "negative_stiffness_reached",
    "status",
)
BOUNDARY_COLUMNS = ("rpm", "roll0_stable_deg", "roll0_not_stable_deg", "boundary_roll0_deg", "verdict_above", "note")

#: Options of ``simulate`` a map passes through, with the map's defaults.
#: ``stop_when_decayed``: a cell whose roll has decayed below the floor is
#: stable whatever follows, so the map stops it there.
DEFAULT_OPTIONS = {"revs": 100, "elastomer": "nonlinear", "kinematics": "nonlinear", "stop_when_decayed": True}


def _key(rpm, roll0_deg):
    """Cell key as written to the CSV (``%.10g``), so that a rerun matches what it reads back."""
    return (float(f"{rpm:.10g}"), float(f"{roll0_deg:.10g}"))


def _watch_parent(parent):
    """End this worker when the process that started it is gone (killed maps leave no orphans)."""
    while True:
        time.sleep(1.0)
        if os.getppid() != parent:
            os._exit(1)


def _local_worker(backend, parent):
    """Initializer of a pool worker: watch the parent, then :func:`_warm`."""
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    _warm(backend)


def _warm(backend=None):
    """Worker initializer: load the generated functions this process will call, once."""
    for elastomer in ELASTOMERS:
        for kinematics in KINEMATICS:
            for part in ("dae", "mass", "forcing"):
                generated.load(function_name(elastomer, kinematics, part), backend)
    for name in (contract.TIME_PARAMETER_PACKER, contract.MODAL_INTEGRANDS, contract.CANTILEVER_BASIS, contract.BLADE_RITZ):
        generated.load(name, backend)


def run_cell(model, rpm, roll0_deg, options):
    """One cell: ``simulate`` and its row (a dict of ``COLUMNS`` plus ``message``); never raises."""
    try:
        result = simulate(model, rpm, roll0_deg, **options)
        v = result.verdict
        return {
            "rpm": rpm, "roll0_deg": roll0_deg, "verdict": v.verdict, "growth_rate_per_s": v.growth_rate_per_s,
            "max_elastomer_deflection_mm": v.max_elastomer_deflection_mm,
            "left_calibrated_range": bool(v.left_calibrated_range),
            "negative_stiffness_reached": bool(v.negative_stiffness_reached),
            "status": result.status, "message": result.message,
        }
    except Exception as err:  # a cell must not end the map
        return {
            "rpm": rpm, "roll0_deg": roll0_deg, "verdict": "solver_failed", "growth_rate_per_s": np.nan,
            "max_elastomer_deflection_mm": np.nan, "left_calibrated_range": False,
            "negative_stiffness_reached": False, "status": -1, "message": f"{type(err).__name__}: {err}",
        }


# --------------------------------------------------------------------------- executors


class _Inline:
    """Runs each cell when submitted (``jobs=1``)."""

    class _Done:
        def __init__(self, value):
            self._value = value

        def result(self):
            return self._value

    def submit(self, fn, *args):
        return self._Done(fn(*args))

    def wait(self, pending):
        return list(pending)

    def close(self, cancel=False):
        pass


class _Local:
    """A pool of worker processes (spawned, so that no solver state or thread is forked)."""

    def __init__(self, jobs, backend):
        self.executor = ProcessPoolExecutor(
            jobs, mp_context=get_context("spawn"), initializer=_local_worker, initargs=(backend, os.getpid())
        )

    def submit(self, fn, *args):
        return self.executor.submit(fn, *args)

    def wait(self, pending):
        done, _ = wait_local(list(pending), return_when=FIRST_COMPLETED)
        return done

    def close(self, cancel=False):
        self.executor.shutdown(wait=not cancel, cancel_futures=cancel)


class _Dask:
    """The workers of a Dask ``distributed`` scheduler."""

    def __init__(self, address, backend):
        try:
            from distributed import Client
        except ImportError as err:  # pragma: no cover - a declared dependency
            raise ValidationError("--scheduler needs dask[distributed]: pip install 'dask[distributed]'") from err
        try:
            self.client = Client(address, timeout="10s")
        except (OSError, TimeoutError, ValueError) as err:
            raise ValidationError(f"--scheduler {address}: cannot connect to a Dask scheduler there ({err})") from err
        self.client.run(_warm, backend)

    def submit(self, fn, *args):
        return self.client.submit(fn, *args, pure=False)

    def wait(self, pending):
        from distributed import wait

        return wait(list(pending), return_when="FIRST_COMPLETED").done

    def close(self, cancel=False):
        self.client.close()


def _executor(jobs, scheduler, backend):
    if scheduler:
        return _Dask(scheduler, backend)
    jobs = jobs or os.cpu_count() or 1
    if not (isinstance(jobs, (int, np.integer)) and jobs >= 1):
        raise ValidationError(f"jobs must be an integer >= 1, got {jobs!r}")
    return _Inline() if jobs == 1 else _Local(int(jobs), backend)


# --------------------------------------------------------------------------- the CSV


class _Table:
    """The output CSV: rows already there, and appending one row at a time.

    While a map writes, it holds an exclusive lock on ``<out>.lock`` (released
    when the process ends, however it ends), so two maps never append to one
    file. Rows cut short by a kill (no valid verdict) are ignored on reading.
    """

    def __init__(self, path, settings):
        self.path = Path(path) if path else None
        self.rows = {}
        self._lock = None
        if self.path is None:
            return
        self._lock = open(self.path.with_name(self.path.name + ".lock"), "a")
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._lock.close()
            raise ValidationError(f"--out {self.path} is being written by another stability map; wait for it or choose another file") from None
        meta = self.path.with_name(self.path.name + ".settings.json")
        if self.path.exists() and self.path.stat().st_size > 0:
            try:
                frame = pd.read_csv(self.path)
            except (pd.errors.ParserError, UnicodeDecodeError) as err:
                raise ValidationError(f"--out {self.path} exists and is not a stability-map CSV: {err}") from err
            if tuple(frame.columns) != COLUMNS:
                raise ValidationError(
                    f"--out {self.path} exists with columns {','.join(frame.columns)}, not a stability map "
                    f"({','.join(COLUMNS)}); remove it or choose another file"
                )
            if meta.exists() and json.loads(meta.read_text()) != settings:
                raise ValidationError(
                    f"--out {self.path} holds a map made with other settings (see {meta.name}); "
                    "remove both files or choose another --out to start a new map"
                )
            complete = frame["verdict"].isin(VERDICTS) & pd.to_numeric(frame["status"], errors="coerce").notna()
            for row in frame[complete].to_dict("records"):
                row["left_calibrated_range"] = str(row["left_calibrated_range"]) == "True"
                row["negative_stiffness_reached"] = str(row["negative_stiffness_reached"]) == "True"
                row["status"] = int(float(row["status"]))
                for column in ("rpm", "roll0_deg", "growth_rate_per_s", "max_elastomer_deflection_mm"):
                    row[column] = float(row[column])
                self.rows[_key(row["rpm"], row["roll0_deg"])] = row
            with open(self.path, "rb+") as fh:  # a row cut short without its newline must not swallow the next
                fh.seek(-1, os.SEEK_END)
                if fh.read(1) != b"\n":
                    fh.write(b"\n")
        else:
            with open(self.path, "w", newline="") as fh:
                csv.writer(fh).writerow(COLUMNS)
        meta.write_text(json.dumps(settings, indent=2, sort_keys=True) + "\n")

    def close(self):
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def append(self, row):
        self.rows[_key(row["rpm"], row["roll0_deg"])] = row
        if self.path is None:
            return
        values = [row[c] for c in COLUMNS]
        # an undefined number (a rate not fitted) is an empty cell, as pandas writes it
        text = [("" if np.isnan(v) else f"{v:.10g}") if isinstance(v, (float, np.floating)) else str(v) for v in values]
        with open(self.path, "a", newline="") as fh:
            csv.writer(fh).writerow(text)
            fh.flush()

    def frame(self, keys=None):
        rows = [self.rows[k] for k in keys] if keys is not None else list(self.rows.values())
        frame = pd.DataFrame(rows, columns=COLUMNS) if rows else pd.DataFrame(columns=COLUMNS)
        return frame.sort_values(["rpm", "roll0_deg"], ignore_index=True)


# --------------------------------------------------------------------------- the map


def _check(model, rpm, roll0_deg, options):
    """Inputs checked once, at the door: ``ValidationError`` naming what is wrong."""
    rpm = np.atleast_1d(np.asarray(rpm, dtype=float))
    roll0_deg = np.atleast_1d(np.asarray(roll0_deg, dtype=float))
    if rpm.ndim != 1 or rpm.size == 0:
        raise ValidationError("rpm must be one or more speeds")
    check_rpm(rpm)
    if roll0_deg.ndim != 1 or roll0_deg.size == 0 or not np.all(np.isfinite(roll0_deg)):
        raise ValidationError("roll0_deg must be one or more finite angles")
    unknown = set(options) - {
        "revs", "elastomer", "kinematics", "eps_m_s", "spring_order", "solver", "backend", "points_per_rev",
        "chunk_revs", "rtol", "atol", "max_num_steps", "stop_when_decayed", "fit_revs", "pitch0_deg",
    }
    if unknown:
        raise ValidationError(f"unknown simulate option(s) for the map: {', '.join(sorted(unknown))}")
    for r in np.unique(rpm):
        time_domain_system(
            model, float(r), options.get("elastomer", "nonlinear"), options.get("kinematics", "nonlinear"),
            float(options.get("eps_m_s", DEFAULT_EPS_M_S)), options.get("spring_order", 7),
        )
    # a one-sample run validates every remaining option and the angles
    simulate(model, float(rpm[0]), float(roll0_deg.max()), **{**options, "revs": 1.0 / options.get("points_per_rev", 32)})
    return rpm, roll0_deg


def _settings(model, options, mode):
    return {"model": asdict(model), "options": {k: options[k] for k in sorted(options)}, "mode": mode}


def stability_map(model, rpm, roll0_deg, out=None, jobs=None, scheduler=None, progress=True, **options):
    """Verdict of every ``(rpm, roll0_deg)`` cell; see the module docstring.

    ``model`` with its support damping as given, ``rpm`` and ``roll0_deg``
    1-d sequences, ``out`` the CSV (appended to, resumed from; ``None`` keeps
    the results in memory), ``jobs`` worker processes (default: all cores),
    ``scheduler`` a Dask scheduler address (overrides ``jobs``),
    ``progress`` a progress bar, ``options`` passed to ``simulate``
    (defaults ``DEFAULT_OPTIONS``). Returns a DataFrame of ``COLUMNS``, one row
    per cell (rpm, then roll0 ascending).
    """
    options = {**DEFAULT_OPTIONS, **options}
    rpm, roll0_deg = _check(model, rpm, roll0_deg, options)
    table = _Table(out, _settings(model, options, "grid"))
    try:
        cells = [(float(r), float(a)) for r in rpm for a in roll0_deg]
        keys = [_key(*c) for c in cells]
        todo = [c for c, k in zip(cells, keys) if k not in table.rows]
        if todo:
            _run(model, todo, options, table, jobs, scheduler, progress)
        return table.frame(keys)
    finally:
        table.close()


def _progress_bar(total, enabled, initial=0):
    from tqdm import tqdm

    interactive = hasattr(sys.stderr, "isatty") and sys.stderr.isatty()
    return tqdm(total=total, initial=initial, disable=not enabled, file=sys.stderr, unit="run", dynamic_ncols=True,
                mininterval=0.2 if interactive else 15.0)


def _run(model, cells, options, table, jobs, scheduler, progress, follow_up=None):
    """Run ``cells`` (and what ``follow_up(row)`` asks for next) on the executor, appending each row as it arrives."""
    executor = _executor(jobs, scheduler, options.get("backend"))
    bar = _progress_bar(len(cells), progress)
    pending = {}
    cancel = True
    try:

        def submit(cell):
            key = _key(*cell)
            if key in table.rows:  # done before (resumed) or twice in a bisection
                return table.rows[key]
            pending[executor.submit(run_cell, model, cell[0], cell[1], options)] = cell
            return None

        queue = list(cells)
        while queue or pending:
            while queue:
                cell = queue.pop(0)
                row = submit(cell)
                if row is not None:
                    bar.update(1)
                    if follow_up:
                        for nxt in follow_up(row):
                            bar.total += 1
                            queue.append(nxt)
            if not pending:
                continue
            for future in executor.wait(pending):
                pending.pop(future)
                row = future.result()
                table.append(row)
                bar.update(1)
                if follow_up:
                    for nxt in follow_up(row):
                        bar.total += 1
                        queue.append(nxt)
        cancel = False
    finally:
        bar.close()
        executor.close(cancel=cancel)


def stability_boundary(model, rpm, roll0_deg, out=None, jobs=None, scheduler=None, progress=True, tolerance_deg=None, **options):
    """Threshold of initial roll at each speed by bisection; see the module docstring.

    Between ``lo = min(roll0_deg)`` and ``hi = max(roll0_deg)``: if ``lo`` is
    stable and ``hi`` is not, the interval is halved, keeping a stable lower
    end and a not-stable upper end, until it is shorter than
    ``tolerance_deg`` (default: the smallest spacing of ``roll0_deg``, or
    ``(hi - lo)/64``). Speeds are bisected in parallel. Every run is a row of
    ``out`` (resumable as for the map). Returns ``(runs, boundary)``:
    DataFrames of ``COLUMNS`` and ``BOUNDARY_COLUMNS`` (``boundary_roll0_deg``
    the midpoint of the last interval; NaN with a ``note`` when the range does
    not bracket a threshold).
    """
    options = {**DEFAULT_OPTIONS, **options}
    rpm, roll0_deg = _check(model, rpm, roll0_deg, options)
    lo, hi = float(roll0_deg.min()), float(roll0_deg.max())
    if not hi > lo:
        raise ValidationError("the boundary mode needs a range of initial roll with two or more values")
    if tolerance_deg is None:
        spacing = np.diff(np.unique(roll0_deg))
        tolerance_deg = float(spacing.min()) if spacing.size > 1 else (hi - lo) / 64
    if not tolerance_deg > 0:
        raise ValidationError(f"tolerance_deg must be > 0, got {tolerance_deg}")
    table = _Table(out, {**_settings(model, options, "boundary"), "tolerance_deg": tolerance_deg})
    state = {float(r): {"lo": None, "hi": None, "bracket": None, "done": False, "note": ""} for r in rpm}

    def stable(row):
        return row["verdict"] == "stable"

    def follow_up(row):
        r, a = _key(row["rpm"], row["roll0_deg"])
        s = state.get(r)
        if s is None or s["done"]:
            return []
        if s["bracket"] is None:
            s["lo" if a == _key(r, lo)[1] else "hi"] = row
            if s["lo"] is None or s["hi"] is None:
                return []
            if not stable(s["lo"]):
                s["done"], s["note"] = True, f"not stable already at {lo:g} deg"
                return []
            if stable(s["hi"]):
                s["done"], s["note"] = True, f"stable up to {hi:g} deg"
                return []
            s["bracket"] = [lo, hi]
        else:
            b = s["bracket"]
            if a == _key(r, 0.5 * (b[0] + b[1]))[1]:
                mid = 0.5 * (b[0] + b[1])
                if stable(row):
                    b[0] = mid
                else:
                    b[1] = mid
                    s["hi"] = row
            else:
                return []
        b = s["bracket"]
        if b[1] - b[0] <= tolerance_deg:
            s["done"] = True
            return []
        return [(r, 0.5 * (b[0] + b[1]))]

    cells = [(float(r), a) for r in rpm for a in (lo, hi)]
    try:
        _run(model, cells, options, table, jobs, scheduler, progress, follow_up=follow_up)
    finally:
        table.close()
    rows = []
    for r, s in state.items():
        b = s["bracket"]
        rows.append(
            {
                "rpm": r,
                "roll0_stable_deg": b[0] if b else np.nan,
                "roll0_not_stable_deg": b[1] if b else np.nan,
                "boundary_roll0_deg": 0.5 * (b[0] + b[1]) if b else np.nan,
                "verdict_above": s["hi"]["verdict"] if b and s["hi"] is not None else "",
                "note": s["note"],
            }
        )
    runs = table.frame([k for k in table.rows if k[0] in {_key(r, 0)[0] for r in rpm}])
    return runs, pd.DataFrame(rows, columns=BOUNDARY_COLUMNS)
