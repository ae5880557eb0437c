"""Benchmark of the stability map and of one run, side by side: a tree before a change (``--against DIR``) and this one.

Measured, on the report's default map (``250:700:10`` rpm x ``0.1:10:0.1`` deg,
100 revolutions, default tolerances, ``time_domain_model()``):

1. **Maps**, ``groundres stability-map ... --jobs JOBS`` in a new process, wall
   time: the full map of the tree in ``DIR``, the full map of this tree, and
   this tree's adaptive map (``--adaptive``), in alternating rounds. Their
   verdicts are compared cell by cell (this full map against ``DIR``'s, the
   adaptive one against this full map) and the cells the adaptive map ran are
   counted.
2. **One 100-revolution run**, median over the map cells ``MAP_CELLS`` of the
   per-cell median of ``--repeat`` runs, in CPU time, in one child process per
   tree, interleaved run by run (each run of a cell in the tree before, then
   the same run in this tree, so that both see the same load); with the Python outside the integrator calls (the run's CPU
   time less that of the integrator's ``FunctionBuffer`` calls) and the error
   against a run at ``rtol 1e-11, atol 1e-13`` (largest state difference over
   the run, relative to the largest state; median over the cells).
3. ``--options``: IDAS options against CasADi's defaults (``solver.IDAS_OPTIONS``
   empty; the runs' own default is ``linear_solver csparse``) on the same cells,
   interleaved run by run (ratio of per-cell medians), with their errors
   against the same reference and their verdicts.

Ratios are given as the range over rounds as well as of the medians: the
machine (2 cores shared with other work) is noisy.

With ``--against`` it ends with one Markdown table of the goals (before, this
tree, ratio, goal), the one in docs/timedomain.md.

Reproduce (from the repository root; ``DIR`` holds ``DIR/groundres``, e.g.
``git archive a212634 runtime generated derive --prefix=groundres/ | tar -x -C DIR``)::

    python benchmarks/bench_maps.py --against DIR --rounds 2 --repeat 5
    python benchmarks/bench_maps.py --options
"""

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import pandas as pd

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MAP = ["--rpm", "250:700:10", "--roll0-deg", "0.1:10:0.1"]
#: Cells of the per-run timing: the mix of a stability map (stable, diverging, self-sustained).
MAP_CELLS = [(r, a) for r in (300.0, 400.0, 450.0, 500.0, 550.0, 600.0, 650.0, 700.0) for a in (0.3, 1.0, 3.0, 10.0)]
REFERENCE = {"rtol": 1e-11, "atol": 1e-13}
#: What an adaptive map infers besides the verdict.
FLAGS = ["left_calibrated_range", "negative_stiffness_reached", "status"]

#: A child serving runs, one per line asked for: a cell's index -> its CPU time and the Python outside the integrator;
#: "errors" -> the error of each cell's last run against the reference, and its verdict.
#: Only what every version of the API has: simulate(model, rpm, roll0, ...) and its result's state and verdict.
PER_RUN = """
import json, sys, time
import casadi as ca
import numpy as np
from groundres.runtime.parameters import time_domain_model
from groundres.runtime.timedomain import simulate
cells, reference = json.loads(sys.argv[1])
model = time_domain_model()
inside = [0.0]
buffer = ca.Function.buffer
def timed_buffer(self):
    made, evaluate = buffer(self)
    def timed():
        start = time.process_time()
        try:
            evaluate()
        finally:
            inside[0] += time.process_time() - start
    return made, timed
ca.Function.buffer = timed_buffer
run = lambda cell: simulate(model, *cell, stop_when_decayed=True)
last = [run(cell) for cell in cells]
print("ready", flush=True)
for line in sys.stdin:
    if line.strip() == "errors":
        errors = []
        for cell, result in zip(cells, last):
            tight = simulate(model, *cell, **reference)
            k = min(len(result.state), len(tight.state))
            errors.append(float(np.abs(result.state[:k] - tight.state[:k]).max() / np.abs(tight.state[:k]).max()))
        print(json.dumps({"errors": errors, "verdicts": [r.verdict.verdict for r in last]}), flush=True)
        break
    i = int(line)
    inside[0] = 0.0
    start = time.process_time()
    last[i] = run(cells[i])
    total = time.process_time() - start
    print(json.dumps([total, total - inside[0]]), flush=True)
"""

#: A child of --options: each option set against CasADi's defaults, interleaved run by run.
OPTIONS = """
import json, statistics, sys, time
import numpy as np
from groundres.runtime import integrators
from groundres.runtime.parameters import time_domain_model
from groundres.runtime.timedomain import simulate, solver
cells, repeat, reference, candidates = json.loads(sys.argv[1])
model = time_domain_model()
def run(cell, extra):
    solver.IDAS_OPTIONS.clear()
    solver.IDAS_OPTIONS.update(extra)
    start = time.process_time()
    result = simulate(model, *cell, stop_when_decayed=True)
    return time.process_time() - start, result
out = {}
for name, extra in candidates.items():
    for cell in cells:
        run(cell, {}), run(cell, extra)
    ratios, errors, base_errors, same = [], [], [], 0
    for cell in cells:
        base, other = [], []
        for _ in range(repeat):
            t, default = run(cell, {})
            base.append(t)
            t, result = run(cell, extra)
            other.append(t)
        ratios.append(statistics.median(base) / statistics.median(other))
        solver.IDAS_OPTIONS.clear()
        tight = simulate(model, *cell, **reference)
        for found, into in ((result, errors), (default, base_errors)):
            k = min(len(found.state), len(tight.state))
            into.append(float(np.abs(found.state[:k] - tight.state[:k]).max() / np.abs(tight.state[:k]).max()))
        same += result.verdict.verdict == tight.verdict.verdict
    out[name] = {"ratios": ratios, "errors": errors, "base_errors": base_errors, "same": same}
print(json.dumps(out))
"""


def child(code, argument, tree=None):
    """Run ``code`` in a new process (``tree`` first on the path); its last line of output as JSON."""
    env = {**os.environ, "PYTHONPATH": tree} if tree else dict(os.environ)
    done = subprocess.run([sys.executable, "-c", code, json.dumps(argument)], env=env, cwd=tree or HERE, capture_output=True,
                          text=True, check=True)
    return json.loads(done.stdout.splitlines()[-1])


def _children_cpu():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed_map(tree, jobs, adaptive, folder):
    """Wall time (s), CPU time of the map and its workers (s), and frame of one map in a new process."""
    out = os.path.join(folder, f"map_{time.monotonic_ns()}.csv")
    env = {**os.environ, "PYTHONPATH": tree} if tree else dict(os.environ)
    command = [sys.executable, "-m", "groundres.runtime.cli", "stability-map", *MAP, "--jobs", str(jobs), "--no-progress",
               "--out", out, *(["--adaptive"] if adaptive else [])]
    start, cpu = time.perf_counter(), _children_cpu()
    done = subprocess.run(command, env=env, cwd=tree or HERE, capture_output=True, text=True)
    elapsed, cpu = time.perf_counter() - start, _children_cpu() - cpu
    if done.returncode != 0:
        raise RuntimeError(done.stderr[-2000:])
    frame = pd.read_csv(out, keep_default_na=False).sort_values(["rpm", "roll0_deg"], ignore_index=True)
    return elapsed, cpu, frame


def spread(values, scale=1.0, digits=1):
    values = [v * scale for v in values]
    return f"{statistics.median(values):.{digits}f} ({min(values):.{digits}f}-{max(values):.{digits}f})"


def maps(other, rounds, jobs):
    names = ("full, before", "full, this tree", "adaptive, this tree")
    times = {name: [] for name in names}
    cpu = {name: [] for name in names}
    frames = {}
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(rounds):
            for name, tree, adaptive in zip(names, (other, None, None), (False, False, True)):
                elapsed, used, frames[name] = timed_map(tree, jobs, adaptive, folder)
                times[name].append(elapsed)
                cpu[name].append(used)
    before, full, adaptive = (frames[name] for name in names)
    cells = len(full)
    print(f"\nmaps {' '.join(MAP)}, 100 revs, --jobs {jobs}, {rounds} rounds: wall s and CPU s (the map and its workers), "
          "median (range)")
    for name in names:
        print(f"  {name:22s} wall {spread(times[name])} s, CPU {spread(cpu[name])} s")
    for what, measure in (("wall", times), ("CPU", cpu)):
        for a, label in ((names[2], "adaptive (this)"), (names[1], "full (this)")):
            ratio = [b / x for b, x in zip(measure[names[0]], measure[a])]
            print(f"  {what}: {label} against full (before): {statistics.median(measure[names[0]]) / statistics.median(measure[a]):.2f}x "
                  f"(rounds {min(ratio):.2f}x-{max(ratio):.2f}x)")
    same = int((full["verdict"] == before["verdict"]).sum())
    print(f"  full map, this tree against before: {same} of {cells} verdicts equal")
    agree = full["verdict"] == adaptive["verdict"]
    run = adaptive["computed"].astype(str) == "True"
    print(f"  adaptive map: {int(run.sum())} of {cells} cells run ({run.mean():.1%}); verdict equal to the full map's in "
          f"{int(agree.sum())} ({agree.mean():.2%}); differing cells: "
          f"{adaptive.loc[~agree, ['rpm', 'roll0_deg', 'verdict']].values.tolist()} (full: {full.loc[~agree, 'verdict'].tolist()})")
    for name, frame in frames.items():
        counts = frame["verdict"].value_counts().to_dict()
        print(f"  {name:22s} " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    inferred = ~run
    same_row = agree & (full[FLAGS] == adaptive[FLAGS]).all(axis=1)
    return {"wall": {name: statistics.median(times[name]) for name in names}, "cells": cells, "run": int(run.sum()),
            "agree": int(agree.sum()), "agree_rows": int(same_row.sum()), "inferred": int(inferred.sum()),
            "same_full": same}


class Server:
    """A child process serving :data:`PER_RUN`'s runs for the tree ``tree`` (``None``: this one)."""

    def __init__(self, tree):
        env = {**os.environ, "PYTHONPATH": tree} if tree else dict(os.environ)
        self.process = subprocess.Popen([sys.executable, "-c", PER_RUN, json.dumps([MAP_CELLS, REFERENCE])], env=env,
                                        cwd=tree or HERE, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        assert self.process.stdout.readline().strip() == "ready"

    def ask(self, line):
        self.process.stdin.write(f"{line}\n")
        self.process.stdin.flush()
        return json.loads(self.process.stdout.readline())

    def close(self):
        answer = self.ask("errors")
        self.process.wait()
        return answer


def per_run(other, rounds, repeat):
    """One run per cell, interleaved: each run of a cell in the tree before, then the same in this tree (two child processes)."""
    names = ("before", "this tree")
    servers = {name: Server(tree) for name, tree in zip(names, (other, None))}
    results = {name: [] for name in names}
    try:
        for _ in range(rounds):
            times = {name: [[] for _ in MAP_CELLS] for name in names}
            for _ in range(repeat):
                for i in range(len(MAP_CELLS)):
                    for name in names:
                        times[name][i].append(servers[name].ask(i))
            for name in names:
                results[name].append({"total": [statistics.median(t for t, _ in cell) for cell in times[name]],
                                      "outside": [statistics.median(o for _, o in cell) for cell in times[name]]})
    finally:
        final = {name: server.close() for name, server in servers.items()}
    for name in names:
        for r in results[name]:
            r.update(final[name])
    print(f"\none 100-revolution run (stopped when decayed, as in a map), {len(MAP_CELLS)} cells x {repeat} runs, CPU ms, "
          f"{rounds} rounds, each run of a cell in the tree before then in this tree: median over the cells (range over rounds)")
    medians = {}
    for name in names:
        total = [statistics.median(r["total"]) for r in results[name]]
        outside = [statistics.median(r["outside"]) for r in results[name]]
        errors = [statistics.median(r["errors"]) for r in results[name]]
        medians[name] = total
        print(f"  {name:10s} run {spread(total, 1e3, 2)} ms; Python outside the integrator {spread(outside, 1e3, 3)} ms; "
              f"error against rtol 1e-11: median {statistics.median(errors):.2e}, largest over the cells "
              f"{max(max(r['errors']) for r in results[name]):.2e}")
    ratio = [b / a for b, a in zip(*medians.values())]  # rounds
    print(f"  ratio before/this: {statistics.median(medians['before']) / statistics.median(medians['this tree']):.3f}x "
          f"(rounds {min(ratio):.3f}x-{max(ratio):.3f}x); same verdicts in every round: "
          f"{all(r['verdicts'] == results['before'][0]['verdicts'] for rs in results.values() for r in rs)}")
    cells = [statistics.median(b / a for b, a in zip(rb["total"], ra["total"])) for rb, ra in zip(results["before"], results["this tree"])]
    per_cell = [[b["total"][i] / a["total"][i] for b, a in zip(results["before"], results["this tree"])] for i in range(len(MAP_CELLS))]
    per_cell = [statistics.median(r) for r in per_cell]
    print(f"  ratio of the interleaved runs, cell by cell: median {statistics.median(per_cell):.3f}x (cells "
          f"{min(per_cell):.2f}x-{max(per_cell):.2f}x; rounds {min(cells):.3f}x-{max(cells):.3f}x)")
    return {name: {"run_ms": 1e3 * statistics.median(medians[name]),
                   "outside_ms": 1e3 * statistics.median(statistics.median(r["outside"]) for r in results[name]),
                   "error": statistics.median(statistics.median(r["errors"]) for r in results[name]),
                   "largest_error": max(max(r["errors"]) for r in results[name])} for name in names}


def table(run, grid, jobs, rounds):
    """The goals of the change in one Markdown table: before, this tree, ratio, goal."""
    before, this = run["before"], run["this tree"]
    rows = [("one 100-rev run, CPU ms (median over the cells)", f"{before['run_ms']:.2f}", f"{this['run_ms']:.2f}",
             f"{before['run_ms'] / this['run_ms']:.2f}x", ">= 1.15x faster"),
            ("Python outside the integrator per run, ms", f"{before['outside_ms']:.3f}", f"{this['outside_ms']:.3f}",
             f"{before['outside_ms'] / this['outside_ms']:.2f}x", "< 0.5 ms"),
            ("error against rtol 1e-11 (median; largest)", f"{before['error']:.1e}; {before['largest_error']:.1e}",
             f"{this['error']:.1e}; {this['largest_error']:.1e}", "", "unchanged")]
    if grid is not None:
        wall, cells = grid["wall"], grid["cells"]
        rows += [(f"full map, wall s (--jobs {jobs})", f"{wall['full, before']:.1f}", f"{wall['full, this tree']:.1f}",
                  f"{wall['full, before'] / wall['full, this tree']:.2f}x", ""),
                 (f"adaptive map, wall s (--jobs {jobs})", f"{wall['full, before']:.1f} (full)",
                  f"{wall['adaptive, this tree']:.1f}", f"{wall['full, before'] / wall['adaptive, this tree']:.2f}x",
                  ">= 4x faster than the full map before"),
                 ("adaptive map: cells run", "", f"{grid['run']} of {cells} ({grid['run'] / cells:.1%})", "", "<= 25 %"),
                 ("adaptive map: verdict equal to the full map's", "", f"{grid['agree']} of {cells} ({grid['agree'] / cells:.2%})",
                  "", ">= 99.5 %"),
                 ("adaptive map: verdict, flags and status equal", "",
                  f"{grid['agree_rows']} of {cells} ({grid['agree_rows'] / cells:.2%})", "", ""),
                 ("full map: verdicts equal, this tree against before", "", f"{grid['same_full']} of {cells}", "", "all")]
    print(f"\n{len(MAP_CELLS)} cells x --repeat runs for one run; map {' '.join(MAP)}; medians of {rounds} rounds\n")
    print("| measure | before | this tree | ratio | goal |\n|---|---|---|---|---|")
    for row in rows:
        print("| " + " | ".join(row) + " |")


def options(repeat):
    candidates = {"linear_solver csparse": {"linear_solver": "csparse"}, "max_multistep_order 4": {"max_multistep_order": 4},
                  "max_multistep_order 3": {"max_multistep_order": 3},
                  "csparse, max_multistep_order 4": {"linear_solver": "csparse", "max_multistep_order": 4},
                  "linear_solver lapacklu": {"linear_solver": "lapacklu"}, "linear_solver lapackqr": {"linear_solver": "lapackqr"},
                  "csparse, nonlin_conv_coeff 0.66": {"linear_solver": "csparse", "nonlin_conv_coeff": 0.66}}
    out = child(OPTIONS, [MAP_CELLS, repeat, REFERENCE, candidates])
    print(f"\nIDAS options against CasADi's defaults on {len(MAP_CELLS)} cells, interleaved, {repeat} runs each: "
          "speed-up (default/option) median over the cells (range), error against rtol 1e-11 (median, largest), verdicts as the reference")
    for name, r in out.items():
        print(f"  {name:24s} {statistics.median(r['ratios']):.3f}x ({min(r['ratios']):.2f}-{max(r['ratios']):.2f}); "
              f"error {statistics.median(r['errors']):.1e}, {max(r['errors']):.1e} (defaults {statistics.median(r['base_errors']):.1e}, "
              f"{max(r['base_errors']):.1e}); verdicts {r['same']}/{len(MAP_CELLS)}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--against", metavar="DIR", help="the tree before the change (DIR/groundres)")
    parser.add_argument("--rounds", type=int, default=2, help="alternating rounds (default 2)")
    parser.add_argument("--repeat", type=int, default=5, help="runs per cell and round (default 5)")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes of the maps (default 2)")
    parser.add_argument("--no-maps", action="store_true", help="skip the maps (only the per-run timing)")
    parser.add_argument("--options", action="store_true", help="IDAS options against CasADi's defaults")
    args = parser.parse_args()
    load = os.getloadavg()[0]
    print(f"cores {os.cpu_count()}, load average {load:.1f} at the start")
    if args.options:
        options(args.repeat)
    if args.against:
        run = per_run(os.path.abspath(args.against), args.rounds, args.repeat)
        grid = None if args.no_maps else maps(os.path.abspath(args.against), args.rounds, args.jobs)
        table(run, grid, args.jobs, args.rounds)
    print(f"load average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
