"""Where a stability map's wall time goes: its start-up, its cells, its end; and what its cells cost on their own.

1. **Timeline** of ``groundres stability-map`` on the report's default map
   (``bench_maps.MAP``, ``--jobs JOBS``, ``--adaptive`` unless ``--full``), in
   a new process per map: the command line runs with ``maps._run`` and
   ``MapTable.append`` wrapped, and it prints, in seconds from the start of its
   script (after the interpreter's own start-up), when the cells start
   (``_run`` called), when the first and the last row arrive and when it ends;
   the CPU time of the map's own process (in all, and at the first and the
   last row: the difference is what it spends while the cells run) and of its
   workers. With ``--against DIR`` the tree in ``DIR`` (``DIR/groundres``) runs
   the same map in alternating rounds; medians over ``--rounds``.
2. ``--serial``: the cells an adaptive map runs (those its CSV marks
   ``computed``), each run by ``maps.run_cell`` one after the other in one warm
   process: their CPU time (user and system) is what the map's workers must
   spend whatever its start-up, ``CPU / JOBS`` the least wall time of those cells.

Reproduce (from the repository root; ``DIR`` as for ``bench_maps.py``)::

    python benchmarks/map_timeline.py --against DIR --rounds 3
    python benchmarks/map_timeline.py --serial
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_maps import HERE, MAP  # noqa: E402

#: One map in this process, its timeline as the last line of output (JSON). The map's workers import this
#: code as their main module: everything runs under the main guard.
TIMELINE = """
import json, resource, sys, time
START = time.perf_counter()
if __name__ == "__main__":
    arguments, out = json.loads(sys.argv[1])
    from groundres.runtime.timedomain import maps
    marks = {}
    run, append = maps._run, maps.MapTable.append
    def timed_run(*args, **kwargs):
        marks["cells start"] = time.perf_counter() - START
        return run(*args, **kwargs)
    def timed_append(self, *rows):
        now, use = time.perf_counter() - START, resource.getrusage(resource.RUSAGE_SELF)
        marks.setdefault("first row", now)
        marks.setdefault("its CPU at the first row", use.ru_utime + use.ru_stime)
        marks["last row"], marks["its CPU at the last row"] = now, use.ru_utime + use.ru_stime
        return append(self, *rows)
    maps._run, maps.MapTable.append = timed_run, timed_append
    from groundres.runtime.cli import main
    code = main(["stability-map", *arguments, "--no-progress", "--out", out])
    marks["end"] = time.perf_counter() - START
    me, workers = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    marks["CPU, the map's process"] = me.ru_utime + me.ru_stime
    marks["CPU, its workers"] = workers.ru_utime + workers.ru_stime
    print(json.dumps({"code": code, **marks}))
"""

#: The CPU of each computed cell of a map's CSV, run one after the other in this process (after one warm-up run).
SERIAL = """
import json, resource, sys
import pandas as pd
from groundres.runtime.parameters import time_domain_model
from groundres.runtime.timedomain.maps import MAP_OPTIONS, run_cell
from groundres.runtime.timedomain.table import key
frame = pd.read_csv(sys.argv[1], keep_default_na=False)
cells = [key(r, a) for r, a, c in zip(frame["rpm"], frame["roll0_deg"], frame["computed"].astype(str)) if c == "True"]
model = time_domain_model()
run_cell(model, cells[0], MAP_OPTIONS)
before = resource.getrusage(resource.RUSAGE_SELF)
for cell in cells:
    run_cell(model, cell, MAP_OPTIONS)
after = resource.getrusage(resource.RUSAGE_SELF)
print(json.dumps({"cells": len(cells), "user": after.ru_utime - before.ru_utime, "system": after.ru_stime - before.ru_stime}))
"""

MARKS = ("cells start", "first row", "last row", "end", "CPU, the map's process", "its CPU at the first row",
         "its CPU at the last row", "CPU, its workers")


def child(code, argument, tree=None):
    """Run ``code`` in a new process from a file (the map's spawned workers import their parent's main module)."""
    env = {**os.environ, "PYTHONPATH": tree} if tree else dict(os.environ)
    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as script:
        script.write(code)
    try:
        done = subprocess.run([sys.executable, script.name, argument], env=env, cwd=tree or HERE, capture_output=True,
                              text=True, check=True)
    finally:
        os.unlink(script.name)
    return json.loads(done.stdout.splitlines()[-1])


def timelines(trees, rounds, arguments, folder):
    found = {name: [] for name in trees}
    for index in range(rounds):
        for name, tree in trees.items():
            out = os.path.join(folder, f"{name.replace(' ', '_')}_{index}.csv")
            found[name].append(child(TIMELINE, json.dumps([arguments, out]), tree))
    print(f"groundres stability-map {' '.join(arguments)}: seconds from the script's start, median (range) of {rounds} rounds")
    for name, runs in found.items():
        print(f"  {name}")
        for mark in MARKS:
            values = [r[mark] for r in runs]
            print(f"    {mark:24s} {statistics.median(values):6.2f} ({min(values):.2f}-{max(values):.2f})")
    return found


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--against", metavar="DIR", help="the tree before a change (DIR/groundres)")
    parser.add_argument("--rounds", type=int, default=3, help="alternating rounds (default 3)")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--full", action="store_true", help="the full map rather than the adaptive one")
    parser.add_argument("--serial", action="store_true", help="also the CPU of the adaptive map's cells run one after the other")
    args = parser.parse_args()
    print(f"cores {os.cpu_count()}, load average {os.getloadavg()[0]:.1f} at the start")
    arguments = [*MAP, "--jobs", str(args.jobs), *([] if args.full else ["--adaptive"])]
    trees = {"this tree": None, **({"before": os.path.abspath(args.against)} if args.against else {})}
    with tempfile.TemporaryDirectory() as folder:
        timelines(trees, args.rounds, arguments, folder)
        if args.serial:
            out = os.path.join(folder, "this_tree_0.csv" if not args.full else "adaptive.csv")
            if args.full:  # the cells of the adaptive map
                child(TIMELINE, json.dumps([[*MAP, "--jobs", str(args.jobs), "--adaptive"], out]))
            cost = child(SERIAL, out)
            cpu = cost["user"] + cost["system"]
            print(f"the adaptive map's {cost['cells']} computed cells one after the other in one process: CPU {cpu:.1f} s "
                  f"(user {cost['user']:.1f}, system {cost['system']:.1f}), {cpu / args.jobs:.2f} s on {args.jobs} cores")
    print(f"load average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
