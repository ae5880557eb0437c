"""Stability map of the nonlinear rotor/fuselage over rotor speed x initial roll disturbance, and its boundary.

Each cell ``(rpm, roll0_deg)`` is one time-domain run (every other initial
condition zero) and its verdict; for a model judged on the hub
(:func:`.hub.disturbance_of`) a cell is ``(rpm, hub_x0_mm)``, the hub displaced in x,
and the CSV's columns are ``table.HUB_COLUMNS`` (the bearingless rotor on the
translating hub) or ``table.ARTICULATED_COLUMNS`` (the articulated rotor, an
``ArticulatedModel`` on either support, :mod:`.articulated_system`). A map:

- checks every input once, at the door (the run options by
  :class:`~.options.RunOptions`, the speeds and angles by their ranges, the
  grid's size by ``MAX_MAP_CELLS``);
- runs the cells on an executor (:mod:`.executors`): this process
  (``jobs=1``, the default of the Python function, safe in a plain script),
  a pool of ``jobs`` worker processes, or a Dask scheduler;
- writes every finished cell to the CSV at once (:mod:`.table`: schema,
  settings file, lock, resuming), in every execution mode, so that a rerun
  after an interruption skips the cells already there; Ctrl-C stops it
  promptly, keeping every finished cell;
- shows a progress bar (tqdm, on stderr) that says how many cells remain.

An *adaptive* map (``adaptive=True``, :mod:`.refine`) runs a coarse subgrid
first and then, level by level down to the requested grid, only the cells
whose neighbours on the level before disagree; the others are inferred from
them (``computed`` false). Every requested cell gets a row either way.

In *boundary* mode (:func:`stability_boundary`), instead of the full grid,
the initial roll (the initial hub displacement of a model judged on the
hub) is bisected at each speed for the threshold where the response stops
being stable.

A cell never crashes the map: a solver failure is the verdict
``solver_failed`` with the solver's message; an unexpected error in a cell
becomes the same verdict with the error in ``message``.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
from collections import ChainMap, deque
from typing import TYPE_CHECKING
from concurrent.futures.process import BrokenProcessPool

import numpy as np
from numpy.typing import ArrayLike

from ..errors import GroundresError, ValidationError
from ..parameters import ArticulatedModel, BearinglessHubModel, Model, time_domain_model
from .hub import HubInitialCondition, disturbance_of
from .constants import DEFAULT_COARSE, HUB_RANGE_MM, MAX_COARSE, MAX_MAP_CELLS
from .executors import executor as make_executor
from .options import InitialCondition, RunOptions, check_angles, check_rpm, scalar
from .refine import Frontier, Refinement, inferred_row
from .simulation import checked, run
from .system import check_extrapolation
from .table import ARTICULATED_COLUMNS, COLUMNS, HUB_COLUMNS, SETTINGS_FORMAT, MapTable, key, one_line

#: The run options of a map unless given: a cell whose roll has decayed below
#: the floor is stable whatever follows, so the map stops it there.
MAP_OPTIONS = RunOptions(stop_when_decayed=True)

if TYPE_CHECKING:
    import pandas as pd

BOUNDARY_COLUMNS = ("rpm", "roll0_stable_deg", "roll0_not_stable_deg", "boundary_roll0_deg", "verdict_above", "note")
#: The boundary's columns of a model judged on the hub: its initial displacement in x (mm) in place of the roll.
HUB_BOUNDARY_COLUMNS = ("rpm", "hub_x0_stable_mm", "hub_x0_not_stable_mm", "boundary_hub_x0_mm", "verdict_above", "note")


def map_columns(model: Model | BearinglessHubModel | ArticulatedModel) -> tuple:
    """The CSV's columns of a map of ``model``: ``COLUMNS``, ``table.HUB_COLUMNS`` or ``table.ARTICULATED_COLUMNS``."""
    if isinstance(model, ArticulatedModel):
        return ARTICULATED_COLUMNS
    return COLUMNS if disturbance_of(model) == "roll0_deg" else HUB_COLUMNS


def run_cell(model: Model | BearinglessHubModel | ArticulatedModel, cell: tuple[float, float], options: RunOptions) -> dict:
    """One cell ``(rpm, roll0_deg)``: its row (a dict of ``COLUMNS``); never raises but on Ctrl-C.

    A cell of a model judged on the hub is ``(rpm, hub_x0_mm)``, its row the
    same dict (:func:`map_columns` spells it): ``roll0_deg`` holds
    ``hub_x0_mm``; an ``ArticulatedModel``'s ``max_elastomer_deflection_mm``
    holds the largest lag angle (deg), its elastomer's flags are false.
    """
    rpm, roll0_deg = cell
    try:
        if isinstance(model, ArticulatedModel):
            from . import articulated_system  # on first use: a worker of the bearingless rotor never loads the articulated rotor

            result = articulated_system.run(model, rpm, HubInitialCondition(hub_x0_mm=roll0_deg), options)
            v = result.verdict
            largest, left, negative = v.max_lag_deg, False, False
        else:
            on_hub = disturbance_of(model) == "hub_x0_mm"
            result = run(model, rpm, HubInitialCondition(hub_x0_mm=roll0_deg) if on_hub else InitialCondition(roll0_deg=roll0_deg),
                         options)
            v = result.verdict
            largest, left, negative = v.max_elastomer_deflection_mm, v.left_calibrated_range, v.negative_stiffness_reached
        return {
            "rpm": rpm, "roll0_deg": roll0_deg, "verdict": v.verdict, "growth_rate_per_s": v.growth_rate_per_s,
            "max_elastomer_deflection_mm": largest, "left_calibrated_range": bool(left),
            "negative_stiffness_reached": bool(negative), "status": result.status,
            "message": one_line(result.message), "computed": True,
        }
    except Exception as err:  # a cell must not end the map
        return {
            "rpm": rpm, "roll0_deg": roll0_deg, "verdict": "solver_failed", "growth_rate_per_s": math.nan,
            "max_elastomer_deflection_mm": math.nan, "left_calibrated_range": False, "negative_stiffness_reached": False,
            "status": -1, "message": one_line(f"{type(err).__name__}: {err}"), "computed": True,
        }


def _values(name, values):
    """``values`` as a 1-d float array of one or more numbers, or ``ValidationError``."""
    try:
        array = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise ValidationError(f"{name} must be one or more numbers, got {values!r}", parameter=name) from None
    if array.ndim != 1 or array.size == 0:
        raise ValidationError(f"{name} must be one number or a 1-d sequence of numbers, got shape {array.shape}", parameter=name)
    return array


def _inputs(model, rpm, roll0_deg, options, fields, hub_x0_mm=None):
    """The map's inputs checked once, at the door: ``(model, speeds, angles, options)`` (speeds and angles as keys).

    The "angles" of a model judged on the hub are its initial hub displacements ``hub_x0_mm``.
    """
    model = checked("model", model, (Model, BearinglessHubModel, ArticulatedModel)) or time_domain_model()
    on_hub = disturbance_of(model) == "hub_x0_mm"
    name, given = ("hub_x0_mm", hub_x0_mm) if on_hub else ("roll0_deg", roll0_deg)
    if (roll0_deg if on_hub else hub_x0_mm) is not None:
        wrong = "roll0_deg" if on_hub else "hub_x0_mm"
        raise ValidationError(f"{wrong} is not a disturbance of this model ({describe(model)}): the map's disturbance is {name}",
                              parameter=wrong)
    if rpm is None or given is None:
        raise ValidationError(f"rpm and {name} (the speeds and initial disturbances of the map) are required",
                              parameter="rpm" if rpm is None else name)
    options = checked("options", options, RunOptions, MAP_OPTIONS).replace(**fields)
    speeds = check_rpm(_values("rpm", rpm))
    from .. import generated

    angles = np.asarray(HUB_RANGE_MM.check(name, _values(name, given)), dtype=float) if on_hub else check_angles(name, _values(name, given))
    if isinstance(model, ArticulatedModel):
        from . import articulated_system

        articulated_system.check_model(model)
        articulated_system.check_options(options)
    else:
        generated.for_model(model).check_blades(model)
        check_extrapolation(model, options)  # before any cell: a refused law is bad input, not a map of failed cells
    speeds = list(dict.fromkeys(key(r, 0.0)[0] for r in speeds))
    angles = list(dict.fromkeys(key(0.0, a)[1] for a in angles))
    return model, speeds, angles, options


def describe(model):
    """``rotor = ... with support = ...`` of ``model``, for messages."""
    return f"rotor = {model.rotor} with support = {model.support}"


def _settings(model, options, mode, **extra):
    return {"format": SETTINGS_FORMAT, "mode": mode, "model": model.to_dict(), "options": options.to_dict(), **extra}


def _check_progress(progress):
    if not isinstance(progress, (bool, np.bool_)):
        raise ValidationError(f"progress must be True or False, got {progress!r}", parameter="progress")


def stability_map(model: Model | None = None, rpm: ArrayLike | None = None, roll0_deg: ArrayLike | None = None,
                  out: str | os.PathLike | None = None, jobs: int = 1, scheduler: str | None = None, progress: bool = True, *,
                  adaptive: bool = False, coarse: int | None = None, options: RunOptions | None = None,
                  hub_x0_mm: ArrayLike | None = None, **option_fields) -> pd.DataFrame:
    """Verdict of every ``(rpm, roll0_deg)`` cell; see the module docstring.

    Parameters
    ----------
    model : Model, BearinglessHubModel or ArticulatedModel, optional
        Used as given. Default: :func:`~groundres.runtime.parameters.time_domain_model`
        (support damping ``zeta_roll = 0.082``, ``zeta_pitch = 0.0529``).
    rpm, roll0_deg : float or 1-d sequence of float
        Rotor speeds (10 to 10000 rpm) and initial roll angles (degrees,
        below 30 in magnitude); the map is their grid, at most ``MAX_MAP_CELLS`` cells.
    out : path-like, optional
        The CSV (:mod:`.table`): appended to as cells finish, resumed from;
        ``None`` keeps the results in memory.
    jobs : int
        Worker processes; 1 (default) runs the cells in this process, which
        is safe in any script. With ``jobs > 1`` a script must call the map
        under ``if __name__ == "__main__":`` (the workers are spawned and
        import the main module).
    scheduler : str, optional
        Address of a Dask ``distributed`` scheduler (overrides ``jobs``; needs
        ``pip install 'groundres[dask]'``).
    progress : bool
        A progress bar on stderr.
    adaptive : bool
        Run a coarse subgrid, then only the cells near a change of verdict,
        flags or status, level by level (:mod:`.refine`); the other cells are
        inferred (``computed`` false, no numbers). Default: every cell is run.
    coarse : int, optional
        Spacing of the adaptive map's first level, in grid cells: a power of
        two from 1 (every cell run) to ``MAX_COARSE`` (default
        ``DEFAULT_COARSE``, 8). Islands of one verdict smaller than it can be
        missed; a smaller one on the same ``out`` runs only the cells it adds.
    options : RunOptions, optional
        The options of every run (default ``MAP_OPTIONS``: 100 revolutions,
        stopped when decayed).
    hub_x0_mm : float or 1-d sequence of float
        For a model judged on the hub (:func:`.hub.disturbance_of`: a
        ``BearinglessHubModel`` or an ``ArticulatedModel``), in place of
        ``roll0_deg``: the initial hub displacements in x (mm, within
        ``constants.HUB_RANGE_MM``); the map's columns are then
        :func:`map_columns`'.
    **option_fields
        Fields of :class:`~.options.RunOptions` replacing those of ``options``
        (e.g. ``revs=50``, ``rtol=1e-7``).

    Returns
    -------
    pandas.DataFrame
        One row per cell, ``COLUMNS``, sorted by rpm, then roll0.
    """
    _check_progress(progress)
    coarse = _coarse(adaptive, coarse)
    model, speeds, angles, options = _inputs(model, rpm, roll0_deg, options, option_fields, hub_x0_mm)
    if len(speeds) * len(angles) > MAX_MAP_CELLS:
        raise ValidationError(f"rpm and {disturbance_of(model)} make {len(speeds)} x {len(angles)} = {len(speeds) * len(angles)} cells, at "
                              f"most {MAX_MAP_CELLS} allowed", parameter="rpm")
    cells = [(r, a) for r in speeds for a in angles]
    # before any file is written: a failure leaves none; an adaptive map's runs are not known yet
    runner = make_executor(jobs, scheduler, options.backend, None if coarse else len(cells))
    try:
        table = MapTable(out, _settings(model, options, "grid", adaptive={"coarse": coarse} if coarse else None),
                         MAP_OPTIONS.to_dict(), map_columns(model))
    except BaseException:
        runner.close(cancel=True)
        raise
    try:
        if coarse is None:
            todo = [c for c in cells if c not in table.rows]
            bar = _bar(len(cells), len(cells) - len(todo), progress)
            with _running(runner, bar):
                _run(model, todo, options, table, runner, bar, lambda: None)
        else:
            bar = _bar(len(cells), 0, progress)
            with _running(runner, bar):
                _refine(model, Refinement(sorted(speeds), sorted(angles), coarse), options, table, runner, bar)
        return table.frame(cells)
    finally:
        table.close()


def _coarse(adaptive, coarse):
    """The first level's spacing of an adaptive map (``None``: every cell run), or ``ValidationError``."""
    if not isinstance(adaptive, (bool, np.bool_)):
        raise ValidationError(f"adaptive must be True or False, got {adaptive!r}", parameter="adaptive")
    if not adaptive:
        if coarse is not None:
            raise ValidationError("coarse is the first spacing of an adaptive map: it needs adaptive=True", parameter="coarse")
        return None
    coarse = DEFAULT_COARSE if coarse is None else scalar("coarse", coarse, int)
    if not 1 <= coarse <= MAX_COARSE or coarse & (coarse - 1):
        raise ValidationError(f"coarse must be a power of two from 1 to {MAX_COARSE} (grid cells), got {coarse}", parameter="coarse")
    return coarse


def _refine(model, refinement, options, table, runner, bar):
    """Run an adaptive map (:mod:`.refine`): each cell decided as soon as its neighbours have rows (:class:`.refine.Frontier`).

    The first level is queued at once; every finished row settles its cell,
    which may decide cells of the next level: those to run join the queue,
    the inferred get their rows at once (and settle in turn). A cell the table
    already holds as run (resumed, or run by a map on another grid or
    spacing) keeps its run rather than an inference.
    """
    frontier = Frontier(refinement)
    disturbance = "hub_x0 {} mm" if disturbance_of(model) == "hub_x0_mm" else "roll0 {} deg"

    def follow_up(row):  # a row's cell is (rpm, roll0_deg) whatever its CSV calls the disturbance (run_cell)
        run, settled, new = [], [key(row["rpm"], row["roll0_deg"])], {}
        rows = ChainMap(new, table.rows)  # the inferred rows are written together, once all are known
        while settled:
            more, inferred = frontier.settle(settled.pop(), rows)
            run += more
            for cell, neighbour, span in inferred:
                if cell not in rows:
                    new[cell] = inferred_row(cell, neighbour, span, disturbance)
                settled.append(cell)
            bar.update(len(inferred))
        table.append(*new.values())
        return run

    _run(model, refinement.first(), options, table, runner, bar, lambda: frontier.undecided, follow_up)


def _bar(total, done, enabled):
    from tqdm import tqdm

    interactive = hasattr(sys.stderr, "isatty") and sys.stderr.isatty()
    return tqdm(total=total, initial=done, disable=not enabled, file=sys.stderr, unit="cell", dynamic_ncols=True,
                mininterval=0.2 if interactive else 15.0)


@contextlib.contextmanager
def _running(runner, bar):
    """Close ``runner`` and ``bar`` after the block; on an error or Ctrl-C at once, dropping the cells not finished."""
    try:
        yield
    except BrokenProcessPool as err:
        runner.close(cancel=True)
        raise GroundresError(
            "the map's worker processes stopped: if this is a script that calls stability_map or stability_boundary "
            "with jobs > 1, call it under if __name__ == '__main__': (the workers import the main module), or use "
            "jobs=1; the cells finished so far are kept"
        ) from err
    except BaseException:
        runner.close(cancel=True)
        raise
    finally:
        bar.close()
    runner.close()


def _run(model, cells, options, table, runner, bar, remaining, follow_up=None):
    """Run ``cells`` (and what ``follow_up(row)`` asks for next) on ``runner``, writing each row as it finishes.

    ``remaining()`` is how many cells are still to run beyond those queued
    (``None``: none), for the progress bar. Call it within :func:`_running`.
    """
    queue, pending = deque(cells), {}

    def finished(row):
        bar.update(1)
        if follow_up is not None:
            queue.extend(follow_up(row))
        left = len(queue) + len(pending) + (remaining() or 0)
        bar.total = bar.n + left
        bar.set_postfix_str(f"{left} cells remain", refresh=False)

    while queue or pending:
        while queue and len(pending) < runner.capacity:
            cell = queue.popleft()
            if cell in table.rows:  # resumed, or asked twice in a bisection
                finished(table.rows[cell])
            elif cell not in pending.values():
                pending[runner.submit(run_cell, model, cell, options)] = cell
        for future in runner.wait(pending) if pending else ():
            del pending[future]
            row = future.result()
            table.append(row)
            finished(row)


class _Bisection:
    """The bisection of the initial disturbance at one speed, between ``lo`` and ``hi`` (in ``unit``) down to ``tolerance``."""

    def __init__(self, rpm, lo, hi, tolerance, unit):
        self.rpm, self.lo, self.hi, self.tolerance, self.unit = rpm, lo, hi, tolerance, unit
        self.ends = {}
        self.bracket = None
        self.above = None
        self.waiting = None
        self.note = ""

    @property
    def done(self):
        return bool(self.note) or (self.bracket is not None and self.waiting is None)

    def start(self):
        return [(self.rpm, self.lo), (self.rpm, self.hi)]

    def remaining(self):
        """Most runs still to come after those asked for."""
        if self.done:
            return 0
        low, high = self.bracket or (self.lo, self.hi)
        return max(0, math.ceil(math.log2((high - low) / self.tolerance))) if high - low > self.tolerance else 0

    def update(self, row):
        """Take a finished row of this speed; the next cell to run, if any."""
        stable = row["verdict"] == "stable"
        if self.bracket is None:
            self.ends[row["roll0_deg"]] = row
            if len(self.ends) < 2:
                return []
            lo, hi = self.ends[self.lo], self.ends[self.hi]
            if lo["verdict"] != "stable":
                self.note = f"not stable already at {self.lo:g} {self.unit}"
                return []
            if hi["verdict"] == "stable":
                self.note = f"stable up to {self.hi:g} {self.unit}"
                return []
            self.bracket, self.above = [self.lo, self.hi], hi
        elif row["roll0_deg"] == self.waiting:
            if stable:
                self.bracket[0] = self.waiting
            else:
                self.bracket[1], self.above = self.waiting, row
        else:
            return []
        self.waiting = None
        low, high = self.bracket
        mid = key(self.rpm, 0.5 * (low + high))[1]
        if high - low <= self.tolerance or not low < mid < high:
            return []
        self.waiting = mid
        return [(self.rpm, mid)]

    def row(self):
        """The speed's row of ``BOUNDARY_COLUMNS``."""
        b = self.bracket
        note = self.note or ("" if self.done else "the bisection did not finish")
        return {
            "rpm": self.rpm,
            "roll0_stable_deg": b[0] if b else math.nan,
            "roll0_not_stable_deg": b[1] if b else math.nan,
            "boundary_roll0_deg": 0.5 * (b[0] + b[1]) if b else math.nan,
            "verdict_above": self.above["verdict"] if b and self.above is not None else "",
            "note": note,
        }


def stability_boundary(model: Model | None = None, rpm: ArrayLike | None = None, roll0_deg: ArrayLike | None = None,
                       out: str | os.PathLike | None = None, jobs: int = 1, scheduler: str | None = None, progress: bool = True,
                       tolerance_deg: float | None = None, *, options: RunOptions | None = None,
                       hub_x0_mm: ArrayLike | None = None, tolerance_mm: float | None = None,
                       **option_fields) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Threshold of initial roll (or hub displacement) at each speed, by bisection; see the module docstring.

    Between ``lo = min(roll0_deg)`` and ``hi = max(roll0_deg)``: if ``lo`` is
    stable and ``hi`` is not, the interval is halved, keeping a stable lower
    end and a not-stable upper end, until it is no longer than
    ``tolerance_deg``. Speeds are bisected in parallel; every run is a row of
    ``out`` (resumable as for the map). Every speed gets its boundary, or a
    note saying why it has none. A model judged on the hub
    (:func:`.hub.disturbance_of`) is bisected in ``hub_x0_mm`` down to
    ``tolerance_mm`` instead.

    Parameters
    ----------
    model, rpm, roll0_deg, out, jobs, scheduler, progress, options, hub_x0_mm, **option_fields
        As for :func:`stability_map`; ``roll0_deg`` (``hub_x0_mm``) needs two or more values.
    tolerance_deg : float, optional
        Default: the smallest spacing of ``roll0_deg``, or ``(hi - lo)/64``.
    tolerance_mm : float, optional
        The same for ``hub_x0_mm``, of a model judged on the hub.

    Returns
    -------
    runs : pandas.DataFrame
        Every run, ``map_columns(model)``.
    boundary : pandas.DataFrame
        ``BOUNDARY_COLUMNS`` (``HUB_BOUNDARY_COLUMNS`` on the hub), one row
        per speed: ``boundary_roll0_deg`` (``boundary_hub_x0_mm``) the
        midpoint of the last interval; NaN with a ``note`` when the range
        does not bracket a threshold.
    """
    import pandas as pd

    _check_progress(progress)
    model, speeds, angles, options = _inputs(model, rpm, roll0_deg, options, option_fields, hub_x0_mm)
    on_hub = disturbance_of(model) == "hub_x0_mm"
    name, unit = ("hub_x0_mm", "mm") if on_hub else ("roll0_deg", "deg")
    tolerance_name, other = ("tolerance_mm", "tolerance_deg") if on_hub else ("tolerance_deg", "tolerance_mm")
    if (tolerance_deg if on_hub else tolerance_mm) is not None:
        raise ValidationError(f"{other} is not a tolerance of this model's disturbance ({name}): give {tolerance_name}",
                              parameter=other)
    tolerance = tolerance_mm if on_hub else tolerance_deg
    lo, hi = min(angles), max(angles)
    if not hi > lo:
        raise ValidationError(f"{name} needs two or more values for the boundary (it is bisected between the smallest "
                              "and the largest)", parameter=name)
    if len(speeds) > MAX_MAP_CELLS:
        raise ValidationError(f"rpm has {len(speeds)} speeds, at most {MAX_MAP_CELLS} allowed", parameter="rpm")
    if tolerance is None:
        spacing = np.diff(np.unique(angles))
        tolerance = float(spacing.min()) if spacing.size > 1 else (hi - lo) / 64
    tolerance = scalar(tolerance_name, tolerance)
    if not tolerance > 0:
        raise ValidationError(f"{tolerance_name} must be > 0, got {tolerance:g}", parameter=tolerance_name)
    runner = make_executor(jobs, scheduler, options.backend, 2 * len(speeds))  # the runs that start the bisections
    try:
        table = MapTable(out, _settings(model, options, "boundary", **{tolerance_name: tolerance}), MAP_OPTIONS.to_dict(),
                         map_columns(model))
    except BaseException:
        runner.close(cancel=True)
        raise
    bisections = {r: _Bisection(r, lo, hi, tolerance, unit) for r in speeds}
    try:
        cells = [c for b in bisections.values() for c in b.start()]
        bar = _bar(len(cells), 0, progress)
        with _running(runner, bar):
            _run(model, cells, options, table, runner, bar, lambda: sum(b.remaining() for b in bisections.values()),
                 follow_up=lambda row: bisections[row["rpm"]].update(row))
    finally:
        table.close()
    runs = table.frame([k for k in table.rows if k[0] in bisections])
    boundary = pd.DataFrame([b.row() for b in bisections.values()], columns=list(BOUNDARY_COLUMNS))
    return runs, boundary.set_axis(list(HUB_BOUNDARY_COLUMNS if on_hub else BOUNDARY_COLUMNS), axis=1)
