"""CasADi integrators of the generated equations: kept in memory, compiled once per machine.

:func:`get` returns ``(integrator, lock)`` for ``casadi.integrator(name, solver,
oracle, 0, grid, options)``; the lock serialises calls from threads (an
integrator holds one SUNDIALS memory).

- In memory: a bounded LRU cache (``CACHE_SIZE`` integrators) keyed by the
  caller's key, not hung on model objects.
- ``compiled=True``: CasADi generates C for the integrator's own functions
  (the residual or right-hand side and its Jacobian, from the oracle) and
  compiles it (its ``jit`` option). Evaluated through CasADi's virtual machine
  instead, the same functions cost about 1.4 times more per step (measured in
  ``benchmarks/bench_timedomain.py``). CasADi writes its temporary C sources
  into the working directory, so the compilation runs in a child process
  (``python -m groundres.runtime.integrators``) whose working directory is a
  new folder of the cache ``generated.cache_dir() / "integrators"``: the
  child saves the integrator there with ``jit_serialize="link"`` (the file names
  the compiled library beside it), and the parent publishes the file under a
  hash of the serialized oracle, the grid, the options, the compiler flags and
  the CasADi version with ``os.replace``, as ``generated.compiled_library`` does.
  Later processes load that file: nothing is compiled twice. If the child
  fails (no compiler, for instance), a warning names the reason and the
  interpreted integrator is used.
- ``compiled=False``: the oracle evaluated by CasADi's virtual machine.
"""

import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import warnings
from collections import OrderedDict
from pathlib import Path

import casadi as ca

from . import generated

#: Most integrators kept in memory (each holds its SUNDIALS memory).
CACHE_SIZE = 32

#: Flags of the compiler for the integrators' generated C.
COMPILER_FLAGS = ["-O2"]

#: Longest a child compilation may take (s).
COMPILE_TIMEOUT_S = 600

_CACHE = OrderedDict()
_CACHE_LOCK = threading.Lock()

#: Files of the child: the oracle, the rest of the ``casadi.integrator`` call, its output.
_ORACLE, _CALL, _OUTPUT = "oracle.casadi", "call.json", "integrator.casadi"


def get(key, name, solver, oracle, grid, options, compiled):
    """``(integrator, lock)`` for ``key``, from the cache or built (see the module docstring).

    ``oracle`` is a callable returning the ``casadi.Function`` DAE/ODE, called
    only when ``key`` is not cached; ``grid`` the output times after ``t0 = 0``.
    """
    key = (key, compiled)
    with _CACHE_LOCK:
        if key in _CACHE:
            _CACHE.move_to_end(key)
            return _CACHE[key]
    dae = oracle()
    call = {"name": name, "solver": solver, "grid": [float(t) for t in grid], "options": options}
    integrator = _compiled(dae, call) if compiled else None
    if integrator is None:
        integrator = ca.integrator(name, solver, dae, 0.0, call["grid"], options)
    entry = (integrator, threading.Lock())
    with _CACHE_LOCK:
        _CACHE[key] = entry
        while len(_CACHE) > CACHE_SIZE:
            _CACHE.popitem(last=False)
    return entry


def clear():
    """Empty the in-memory cache (the compiled files stay)."""
    with _CACHE_LOCK:
        _CACHE.clear()


def cached():
    """Number of integrators in memory."""
    return len(_CACHE)


def _digest(dae, call):
    digest = hashlib.sha256(dae.serialize().encode())
    digest.update(json.dumps([call, COMPILER_FLAGS, ca.__version__], sort_keys=True).encode())
    return digest.hexdigest()[:24]


def _compiled(dae, call):
    """The compiled integrator from the cache, compiling it in a child process on first use; ``None`` on failure."""
    folder = generated.cache_dir() / "integrators"
    target = folder / f"{_digest(dae, call)}.casadi"
    if target.exists():
        try:
            return ca.Function.load(str(target))
        except RuntimeError:
            target.unlink(missing_ok=True)  # its library is gone: compile again
    compiler = generated.compiler()
    if compiler is None:
        warnings.warn("no C compiler found: the integrator is interpreted", stacklevel=3)
        return None
    try:
        folder.mkdir(parents=True, exist_ok=True)
        build = Path(tempfile.mkdtemp(prefix=target.stem + "-", dir=folder))
    except OSError as err:
        warnings.warn(f"cannot write the cache {folder} ({err}): the integrator is interpreted", stacklevel=3)
        return None
    try:
        dae.save(str(build / _ORACLE))
        (build / _CALL).write_text(json.dumps({**call, "compiler": compiler}))
        # the child finds groundres where this process did
        path = os.pathsep.join(str(Path(entry).resolve()) for entry in sys.path if entry)
        done = subprocess.run(
            [sys.executable, "-m", __name__], cwd=build, env={**os.environ, "PYTHONPATH": path},
            capture_output=True, text=True, timeout=COMPILE_TIMEOUT_S,
        )
        failed = done.stderr if done.returncode != 0 else None
    except (OSError, RuntimeError, subprocess.TimeoutExpired) as err:
        failed = str(err)
    if failed is None and (build / _OUTPUT).exists():
        os.replace(build / _OUTPUT, target)
        for used in (_ORACLE, _CALL):
            (build / used).unlink()
        try:
            return ca.Function.load(str(target))
        except RuntimeError as err:
            target.unlink(missing_ok=True)
            failed = str(err)
    warnings.warn(f"compiling the integrator {call['name']} failed, it is interpreted:\n{(failed or '')[-2000:]}", stacklevel=3)
    shutil.rmtree(build, ignore_errors=True)
    return None


def _compile_here():
    """The child: build the integrator described in the working directory with ``jit`` and save it."""
    call = json.loads(Path(_CALL).read_text())
    here = os.getcwd() + os.sep
    options = {
        **call["options"],
        "jit": True,
        "compiler": "shell",
        "jit_serialize": "link",
        "jit_options": {
            "compiler": call["compiler"], "linker": call["compiler"], "flags": COMPILER_FLAGS,
            "directory": here, "cleanup": False, "verbose": False,
        },
    }
    dae = ca.Function.load(_ORACLE)
    integrator = ca.integrator(call["name"], call["solver"], dae, 0.0, call["grid"], options)
    integrator.save(_OUTPUT)
    for leftover in Path(here).glob("*.o"):
        leftover.unlink()


if __name__ == "__main__":
    _compile_here()
