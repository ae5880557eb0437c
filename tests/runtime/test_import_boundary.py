"""What the runtime imports: never SymPy or the derivation; the figures leave Matplotlib's backend alone.

(That registering a command imports no analysis is ``tests/runtime/test_cli.py``'s.)

The CLI loads the ``derive`` command's registration (``groundres.derive.cli``,
through an entry point); that module imports nothing until the command runs.
"""

import os
import subprocess
import sys

#: A whole study: the eigenanalysis, a time-domain run, a stability map and the parser.
STUDY = """
import sys
import groundres.runtime
from groundres.runtime.parameters import Model
from groundres.runtime.eigen import eigen_sweep
from groundres.runtime.timedomain import simulate, stability_map
from groundres.runtime import timedomain_figures
from groundres.runtime.cli import build_parser
eigen_sweep(Model(), [300.0, 520.0])
simulate(Model(), 450.0, 1.0, revs=2)
stability_map(Model(), [450.0], [1.0], progress=False, revs=2)
build_parser()
allowed = {"groundres.derive", "groundres.derive.cli"}
bad = sorted(m for m in sys.modules if m == "sympy" or m.startswith(("sympy.", "groundres.derive")) and m not in allowed)
print(",".join(bad))
"""

#: The time-domain figures imported with a backend chosen by the user (as a notebook does).
FIGURES = """
import matplotlib
from groundres.runtime import timedomain_figures
print(matplotlib.get_backend())
"""


def _run(script, **env):
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True, env={**os.environ, **env})
    return done.stdout.splitlines()


def test_runtime_imports_neither_sympy_nor_derive():
    assert _run(STUDY) == [""]


def test_importing_the_time_domain_figures_leaves_the_backend_alone():
    assert _run(FIGURES, MPLBACKEND="pdf") == ["pdf"]  # not switched to Agg


#: What a map's worker process loads to run a cell of the bearingless rotor (the pool's initializer, then a cell),
#: and what the command line has loaded after a map without a figure: the modules it does not need stay out.
WORKER = """
import sys
from groundres.runtime.parameters import time_domain_model
from groundres.runtime.timedomain import executors, maps
executors.warm()
row = maps.run_cell(time_domain_model(), (450.0, 1.0), maps.MAP_OPTIONS.replace(revs=2))
assert row["computed"] and row["status"] >= 0, row
print(",".join(m for m in ("pandas", "scipy", "matplotlib", "groundres.runtime.articulated", "groundres.runtime.eigen") if m in sys.modules))
"""

MAP_COMMAND = """
import sys
from groundres.runtime.cli import main
code = main(["stability-map", "--rpm", "450", "--roll0-deg", "1", "--revs", "2", "--no-progress", "--out", sys.argv[1]])
print(code, ",".join(m for m in ("matplotlib", "groundres.runtime.eigen") if m in sys.modules))
"""


def test_a_map_worker_loads_neither_pandas_nor_scipy_nor_matplotlib_nor_the_articulated_rotor():
    """Each worker of a map imports what a run needs only (each import is paid again by every worker at its start)."""
    assert _run(WORKER) == [""]


def test_a_map_without_a_figure_loads_neither_matplotlib_nor_the_eigenanalysis(tmp_path):
    done = subprocess.run([sys.executable, "-c", MAP_COMMAND, str(tmp_path / "map.csv")], capture_output=True, text=True,
                          check=True)
    assert done.stdout.splitlines()[-1] == "0 "
