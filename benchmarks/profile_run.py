"""Where the Python time of one 100-revolution run goes: CPU outside the integrator, and a breakdown by stage.

On the map cells of ``bench_maps.MAP_CELLS`` (stopped when decayed, as in a
map), two passes in this process:

1. **Unwrapped**: each run's CPU time and the CPU time of its integrator
   calls (the integrators' ``FunctionBuffer`` evaluations timed, nothing else
   touched), the difference being the Python outside the integrator; medians
   over ``--repeat`` runs per cell, then over the cells, with the number of
   integrator calls per run.
2. **By stage**: the run's functions wrapped by timers (``STAGES``; each
   wrapper adds about a microsecond), exclusive wall time per stage (its own,
   less that of the stages it calls), median over the cells of the per-cell
   median, in microseconds per run. ``run, rest`` is :func:`simulation.run`
   itself (its arrays and the result); ``simulate, door`` the checks of the
   arguments.

Reproduce (from the repository root)::

    python benchmarks/profile_run.py --repeat 5
"""

import argparse
import importlib
import os
import statistics
import sys
import time
from collections import defaultdict

import casadi as ca

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_maps import MAP_CELLS  # noqa: E402

#: (module, attribute, label) of the functions timed in the second pass.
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

_inside = [0.0, 0]  # CPU s in compiled-function calls, calls
_staged = [False]  # second pass: the calls are a stage of their own
_buffer = ca.Function.buffer


def _timed_buffer(self):
    made, evaluate = _buffer(self)
    staged = None

    def timed():
        nonlocal staged
        if _staged[0]:
            staged = staged or _wrap(evaluate, "compiled calls (IDAS, M, F)")
            return staged()
        start = time.process_time()
        try:
            evaluate()
        finally:
            _inside[0] += time.process_time() - start
            _inside[1] += 1

    return made, timed


ca.Function.buffer = _timed_buffer  # before any integrator exists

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
    for module_name, attribute, label in STAGES:
        module = importlib.import_module(module_name)
        owner, name = (module, attribute) if "." not in attribute else (getattr(module, attribute.split(".")[0]), attribute.split(".")[1])
        setattr(owner, name, _wrap(getattr(owner, name), label))
    _staged[0] = True


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs per cell (default 5)")
    args = parser.parse_args()
    from groundres.runtime.parameters import time_domain_model
    from groundres.runtime.timedomain import simulation

    model = time_domain_model()

    def run(cell):
        return simulation.simulate(model, *cell, stop_when_decayed=True)

    print(f"cores {os.cpu_count()}, load average {os.getloadavg()[0]:.1f} at the start")
    for cell in MAP_CELLS:
        run(cell)
    total, outside, calls = [], [], []
    for cell in MAP_CELLS:
        t, o, c = [], [], []
        for _ in range(args.repeat):
            _inside[:] = [0.0, 0]
            start = time.process_time()
            run(cell)
            t.append(time.process_time() - start)
            o.append(t[-1] - _inside[0])
            c.append(_inside[1])
        total.append(statistics.median(t))
        outside.append(statistics.median(o))
        calls.append(statistics.median(c))
    print(f"{len(MAP_CELLS)} cells x {args.repeat} runs, CPU: run {1e3 * statistics.median(total):.2f} ms, Python outside the "
          f"integrator {1e3 * statistics.median(outside):.3f} ms (mean {1e3 * statistics.mean(outside):.3f}), compiled-function "
          f"calls per run {statistics.median(calls):g} (median over the cells)")

    _install()
    per_cell = defaultdict(list)
    for cell in MAP_CELLS:
        samples = defaultdict(list)
        for _ in range(args.repeat):
            _spent.clear()
            run(cell)
            for name in [s[2] for s in STAGES] + ["compiled calls (IDAS, M, F)"]:
                samples[name].append(_spent[name])
        for name, values in samples.items():
            per_cell[name].append(statistics.median(values))
    print("by stage, wall us per run (median over the cells; exclusive of the stages each calls):")
    for name, values in per_cell.items():
        print(f"  {name:26s} {1e6 * statistics.median(values):8.1f}  (mean {1e6 * statistics.mean(values):8.1f})")
    print(f"load average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
