"""The runtime never pays for the algebra: no SymPy, no derivation module, after a whole study.

The CLI loads the ``derive`` command's registration (``groundres.derive.cli``,
through an entry point); that module imports nothing until the command runs.
"""

import subprocess
import sys

SCRIPT = """
import sys
import groundres.runtime
from groundres.runtime.parameters import Model
from groundres.runtime.eigen import eigen_sweep
from groundres.runtime.cli import build_parser
eigen_sweep(Model(), [300.0, 520.0])
build_parser()
allowed = {"groundres.derive", "groundres.derive.cli"}
bad = sorted(m for m in sys.modules if m == "sympy" or m.startswith(("sympy.", "groundres.derive")) and m not in allowed)
print(",".join(bad))
"""


def test_runtime_imports_neither_sympy_nor_derive():
    result = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == ""
