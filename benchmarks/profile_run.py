"""Where the Python time of one 100-revolution run goes: CPU outside the integrator, and a breakdown by stage.

On the map cells of ``bench_maps.MAP_CELLS`` (stopped when decayed, as in a
map), in this process, after two runs of each cell, the second of which
records what each of its compiled-function calls wrote (its results, and the
error and printed text of a failed call; the buffer that records them adds
about a microsecond a call to every pass):

1. **Unwrapped**: each run's CPU time and the CPU time of its compiled-function
   calls (the ``FunctionBuffer`` evaluations of the integrators and of the
   initial accelerations' ``M`` and ``F`` timed, nothing else touched), the
   difference being the Python outside the integrator; medians over
   ``--repeat`` runs per cell, then over the cells, with the number of calls
   per run.
2. **Replayed**: the same runs with every compiled-function call replaced by
   a copy of what it wrote in the recording (the same samples, so the same
   path through the same Python: the same calls, checks and verdict, checked
   on each cell's samples, status and verdict), timed as in pass 1. The
   difference from pass 1 is what the integrator's calls cost the Python
   around them (the caches and branch predictors they leave to the code and
   the samples that follow), not work that Python does. With ``--evict MB``
   each replayed call also writes that many megabytes, to tell how much of it
   the data caches alone explain.
3. **By stage**: the run's functions wrapped by timers (``STAGES``; each
   wrapper adds about a microsecond), exclusive wall time per stage (its own,
   less that of the stages it calls), median over the cells of the per-cell
   median, in microseconds per run, with the real calls and replayed.
   ``run, rest`` is :func:`simulation.run` itself (its arrays and the result);
   ``simulate, door`` the checks of the arguments.

Reproduce (from the repository root)::

    python benchmarks/profile_run.py --repeat 5 --evict 4
"""

import argparse
import importlib
import os
import statistics
import sys
import time
from collections import defaultdict

import casadi as ca
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_maps import MAP_CELLS  # noqa: E402

#: (module, attribute, label) of the functions timed in the third pass.
STAGES = [
    ("groundres.runtime.timedomain.simulation", "simulate", "simulate, door"),
    ("groundres.runtime.timedomain.simulation", "run", "run, rest"),
    ("groundres.runtime.timedomain.solver", "Solver.solve", "solve loop"),
    ("groundres.runtime.timedomain.solver", "Solver._accelerations", "initial accelerations"),
    ("groundres.runtime.timedomain.solver", "Solver._piece", "piece: arguments, locks"),
    ("groundres.runtime.timedomain.solver", "_steps", "stats()"),
    ("groundres.runtime.timedomain.solver", "_evaluate", "output capture"),
    ("groundres.runtime.timedomain.bounds", "Bounds.first", "divergence check"),
    ("groundres.runtime.timedomain.bounds", "Decay.reached", "decay check"),
    ("groundres.runtime.timedomain.simulation", "judge", "verdict"),
]
CALLS = "compiled calls (IDAS, M, F)"


class _Calls:
    """What the compiled-function calls do: ``"record"``, ``"time"`` or ``"replay"``; their CPU time and count; the records."""

    mode = "record"
    staged = False  # pass 3: the calls are a stage of their own
    inside, count = 0.0, 0
    records = defaultdict(list)  # cell -> [(results, (error, printed) or None)] in call order
    cell, position = None, 0
    evict = None  # an array written by each replayed call (--evict)


class _Buffer:
    """A ``FunctionBuffer`` that keeps the arrays its results are written to, for :meth:`evaluate` to record or replay."""

    def __init__(self, made, evaluate):
        self.made, self._evaluate, self.results = made, evaluate, {}
        self.timed = None

    def set_arg(self, i, view):
        self.made.set_arg(i, view)

    def set_res(self, i, view):
        self.made.set_res(i, view)
        self.results[i] = np.asarray(view)

    def stats(self):
        return self.made.stats()  # its cost; in a replay, the values of another run (the budget is far from reached)

    def evaluate(self):
        if _Calls.mode == "record":
            return self._record()
        if _Calls.staged:
            self.timed = self.timed or _wrap(self._call, CALLS)
            return self.timed()
        start = time.process_time()
        try:
            self._call()
        finally:
            _Calls.inside += time.process_time() - start
            _Calls.count += 1

    def _call(self):
        self._replay() if _Calls.mode == "replay" else self._evaluate()

    def _record(self):
        failure = None
        try:
            self._evaluate()
        except RuntimeError as err:
            failure = (err, sys.stderr.getvalue() if hasattr(sys.stderr, "getvalue") else "")
            raise
        finally:
            _Calls.records[_Calls.cell].append(({i: r.copy() for i, r in self.results.items()}, failure))

    def _replay(self):
        results, failure = _Calls.records[_Calls.cell][_Calls.position]
        _Calls.position += 1
        for i, r in results.items():
            self.results[i][...] = r
        if _Calls.evict is not None:
            _Calls.evict += 1.0
        if failure is not None:
            sys.stderr.write(failure[1])
            raise failure[0]


_buffer = ca.Function.buffer


def _recorded_buffer(self):
    made = _Buffer(*_buffer(self))
    return made, made.evaluate


ca.Function.buffer = _recorded_buffer  # before any integrator exists

_spent = defaultdict(float)
_stack = []


def _wrap(function, label):
    def timed(*args, **kwargs):
        start = time.perf_counter()
        _stack.append(0.0)
        try:
            return function(*args, **kwargs)
        finally:
            elapsed = time.perf_counter() - start
            children = _stack.pop()
            _spent[label] += elapsed - children
            if _stack:
                _stack[-1] += elapsed

    return timed


def _install():
    """Wrap the stages (and the calls) by timers."""
    for module_name, attribute, label in STAGES:
        module = importlib.import_module(module_name)
        owner, name = (module, attribute) if "." not in attribute else (getattr(module, attribute.split(".")[0]), attribute.split(".")[1])
        setattr(owner, name, _wrap(getattr(owner, name), label))
    _Calls.staged = True


def _timed(run, mode, repeat):
    """Pass 1 or 2: per cell, the medians of the run's CPU, its CPU outside the calls, and its calls."""
    _Calls.mode = mode
    total, outside, calls = [], [], []
    for cell in MAP_CELLS:
        _Calls.cell = cell
        t, o, c = [], [], []
        for _ in range(repeat):
            _Calls.inside, _Calls.count, _Calls.position = 0.0, 0, 0
            start = time.process_time()
            run(cell)
            t.append(time.process_time() - start)
            o.append(t[-1] - _Calls.inside)
            c.append(_Calls.count)
        total.append(statistics.median(t))
        outside.append(statistics.median(o))
        calls.append(statistics.median(c))
    return total, outside, calls


def _staged(run, mode, repeat):
    """Pass 3: per stage, the median over the cells of the per-cell median of its exclusive wall time."""
    _Calls.mode = mode
    per_cell = defaultdict(list)
    for cell in MAP_CELLS:
        _Calls.cell = cell
        samples = defaultdict(list)
        for _ in range(repeat):
            _spent.clear()
            _Calls.position = 0
            run(cell)
            for name in [s[2] for s in STAGES] + [CALLS]:
                samples[name].append(_spent[name])
        for name, values in samples.items():
            per_cell[name].append(statistics.median(values))
    return per_cell


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs per cell (default 5)")
    parser.add_argument("--evict", type=float, default=0.0, metavar="MB",
                        help="megabytes each replayed call writes, in a further replayed pass (default: no such pass)")
    args = parser.parse_args()
    if args.repeat < 1:
        parser.error(f"--repeat must be an integer >= 1, got {args.repeat}")
    if not 0 <= args.evict <= 1024:  # NaN too
        parser.error(f"--evict must satisfy 0 <= MB <= 1024, got {args.evict:g}")
    from groundres.runtime.parameters import time_domain_model
    from groundres.runtime.timedomain import simulation

    model = time_domain_model()

    def run(cell):
        return simulation.simulate(model, *cell, stop_when_decayed=True)

    print(f"cores {os.cpu_count()}, load average {os.getloadavg()[0]:.1f} at the start")
    recorded = {}
    for mode in ("time", "record"):  # the first runs make what the later ones find kept
        _Calls.mode = mode
        for cell in MAP_CELLS:
            _Calls.cell = cell
            recorded[cell] = run(cell)
    real = _timed(run, "time", args.repeat)
    _Calls.mode = "replay"
    for cell in MAP_CELLS:  # a replay follows the recorded run's path: the same samples, status and verdict
        _Calls.cell, _Calls.position = cell, 0
        again, first = run(cell), recorded[cell]
        if not (np.array_equal(again.state, first.state, equal_nan=True) and again.status == first.status
                and again.verdict.verdict == first.verdict.verdict and _Calls.position == len(_Calls.records[cell])):
            raise SystemExit(f"the replay of cell {cell} left the recorded run's path")
    replayed = _timed(run, "replay", args.repeat)
    passes = [("real calls", real), ("replayed", replayed)]
    if args.evict:
        _Calls.evict = np.zeros(int(args.evict * 2**20 / 8))
        passes.append((f"replayed, {args.evict:g} MB written a call", _timed(run, "replay", args.repeat)))
        _Calls.evict = None
    print(f"{len(MAP_CELLS)} cells x {args.repeat} runs, CPU a run (median over the cells of the per-cell medians):")
    for name, (total, outside, calls) in passes:
        print(f"  {name:34s} run {1e3 * statistics.median(total):6.2f} ms, Python outside the compiled calls "
              f"{1e3 * statistics.median(outside):6.3f} ms (mean {1e3 * statistics.mean(outside):.3f}), "
              f"calls {statistics.median(calls):g}")
    ratios = [a / b for a, b in zip(real[1], replayed[1])]
    print(f"  outside the calls, real over replayed: median {statistics.median(ratios):.2f} "
          f"(cells {min(ratios):.2f}-{max(ratios):.2f})")

    _install()
    stages = {"real": _staged(run, "time", args.repeat), "replayed": _staged(run, "replay", args.repeat)}
    print("by stage, wall us per run (median over the cells; exclusive of the stages each calls):")
    print(f"  {'':28s} {'real':>8s} {'replayed':>9s}")
    for name in [s[2] for s in STAGES] + [CALLS]:
        print(f"  {name:28s} {1e6 * statistics.median(stages['real'][name]):8.1f} "
              f"{1e6 * statistics.median(stages['replayed'][name]):9.1f}")
    print(f"load average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
