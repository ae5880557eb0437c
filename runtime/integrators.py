"""CasADi integrators of the generated equations: kept in memory, compiled once per machine.

:func:`get` returns ``(integrator, lock)`` for ``casadi.integrator(name, solver,
oracle, 0, grid, options)``; the lock serialises calls from threads (an
integrator holds one SUNDIALS memory), and ``entry.buffer()`` gives the one
``FunctionBuffer`` kept for it, the cheapest way to call it repeatedly.

- In memory: a bounded LRU cache (``CACHE_SIZE`` integrators) keyed by the
  set of generated code (its :attr:`~groundres.runtime.generated.GeneratedCode.key`)
  and the caller's key, not hung on model objects: a seed run and an
  articulated-rotor run in one process never share an integrator.
- ``compiled=True``: CasADi generates C for the integrator's own functions
  (the residual or right-hand side and its Jacobian, from the oracle) and
  compiles it (its ``jit`` option). Evaluated through CasADi's virtual machine
  instead, the same functions cost about 1.4 times more per step (measured in
  ``benchmarks/bench_timedomain.py``). CasADi writes its temporary C sources
  into the working directory, so the compilation runs in a child process
  (``python -m groundres.runtime.integrators``) whose working directory is a
  new build folder (``runtime/cache.py``: locked while it is built) in the
  set's ``cache_dir() / "integrators"``. The child saves the integrator there
  with ``jit_serialize="link"`` (the file names the compiled library beside
  it), and the parent publishes it under a hash of the serialized oracle, the
  grid, the options, the compiler flags and the CasADi version: a record with
  the size and SHA-256 of both files, written last. Later processes verify the
  record before they load the integrator (a damaged one is removed and
  compiled again, with a warning): nothing is compiled twice, nothing
  truncated is ever loaded. If the child fails (no compiler, for instance) or
  the cache cannot be used, a warning names the reason and the interpreted
  integrator is used.
- ``compiled=False``: the oracle evaluated by CasADi's virtual machine.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import threading
import warnings
from collections import OrderedDict
from collections.abc import Callable, Hashable, Sequence
from pathlib import Path

import casadi as ca

from . import cache, generated
from .generated import GeneratedCode

#: Most integrators kept in memory (each holds its SUNDIALS memory).
CACHE_SIZE = 32

#: Flags of the compiler for the integrators' generated C.
COMPILER_FLAGS = ["-O2"]

#: Longest a child compilation may take (s).
COMPILE_TIMEOUT_S = 600

_CACHE = OrderedDict()
_CACHE_LOCK = threading.Lock()
_GENERATION = 0

#: Files of the child: the oracle, the rest of the ``casadi.integrator`` call, its output.
_ORACLE, _CALL, _OUTPUT = "oracle.casadi", "call.json", "integrator.casadi"


class Entry(tuple):
    """``(integrator, lock)``, as :func:`get` returns it, with the integrator's one reusable buffer (:meth:`buffer`)."""

    def buffer(self) -> tuple[ca.FunctionBuffer, Callable[[], None]]:
        """``(FunctionBuffer, evaluate)`` of the integrator, made on first use and kept (use it under the lock).

        One buffer per integrator saves making one (and checking out a
        memory) per call; its arguments and results are set before each call.
        """
        made = self.__dict__.get("_buffer")
        if made is None:
            made = self.__dict__["_buffer"] = self[0].buffer()
        return made


def get(
    key: Hashable,
    name: str,
    solver: str,
    oracle: Callable[[], ca.Function],
    grid: Sequence[float],
    options: dict,
    compiled: bool,
    code: GeneratedCode | None = None,
) -> tuple[ca.Function, threading.Lock]:
    """``(integrator, lock)`` for ``key``, from the cache or built (see the module docstring).

    Parameters
    ----------
    key : hashable
        What the caller's integrator depends on beyond ``code`` (variant,
        solver, grid, tolerances...).
    name, solver : str
        ``casadi.integrator``'s name and plugin (``"idas"``, ``"cvodes"``).
    oracle : callable
        Returns the DAE/ODE ``casadi.Function``; called only when ``key`` is
        not in memory.
    grid : sequence of float
        Output times after ``t0 = 0``.
    options : dict
        ``casadi.integrator`` options (JSON-serialisable).
    compiled : bool
        Compile the integrator's functions (cached per machine) or interpret them.
    code : runtime.generated.GeneratedCode, optional
        The set of generated code the oracle comes from (default the shipped
        set): its ``key`` is part of the in-memory key and names the folder
        of the compiled integrators.

    Returns
    -------
    Entry
        ``(casadi.Function, threading.Lock)``, and :meth:`Entry.buffer`.
    """
    code = generated.shipped() if code is None else code
    key = (code.key, key, compiled)  # per set of generated code: two configurations never share an integrator
    with _CACHE_LOCK:
        if key in _CACHE:
            _CACHE.move_to_end(key)
            return _CACHE[key]
    dae = oracle()
    call = {"name": name, "solver": solver, "grid": [float(t) for t in grid], "options": options}
    integrator = _compiled(dae, call, code) if compiled else None
    if integrator is None:
        integrator = ca.integrator(name, solver, dae, 0.0, call["grid"], options)
    entry = Entry((integrator, threading.Lock()))
    with _CACHE_LOCK:
        _CACHE[key] = entry
        while len(_CACHE) > CACHE_SIZE:
            _CACHE.popitem(last=False)
    return entry


def clear() -> None:
    """Empty the in-memory cache (the compiled files stay); :func:`generation` changes."""
    global _GENERATION
    with _CACHE_LOCK:
        _CACHE.clear()
        _GENERATION += 1


def generation() -> int:
    """How many times :func:`clear` has run: callers that keep integrators of their own key them by it.

    Returns
    -------
    int
    """
    return _GENERATION


def cached() -> int:
    """Number of integrators in memory.

    Returns
    -------
    int
    """
    return len(_CACHE)


def _digest(dae: ca.Function, call: dict) -> str:
    digest = hashlib.sha256(dae.serialize().encode())
    digest.update(json.dumps([call, COMPILER_FLAGS, ca.__version__], sort_keys=True).encode())
    return digest.hexdigest()[:24]


def _compiled(dae: ca.Function, call: dict, code: GeneratedCode) -> ca.Function | None:
    """The compiled integrator from ``code``'s cache, compiled in a child process on first use; ``None`` on failure."""
    root = cache.usable()
    if root is None:
        return None
    folder = root / code.key / "integrators"
    record = folder / f"{_digest(dae, call)}{cache.RECORD_SUFFIX}"
    try:
        built = cache.verified(record)
        if built is not None:
            return ca.Function.load(str(built / _OUTPUT))
    except (cache.Damaged, RuntimeError) as err:
        warnings.warn(f"the compiled integrator {call['name']} in {folder} is damaged ({err}): compiling it again", stacklevel=3)
        cache.remove(record)
    compiler = generated.compiler()
    if compiler is None:
        warnings.warn("no C compiler found: the integrator is interpreted", stacklevel=3)
        return None
    try:
        folder.mkdir(parents=True, exist_ok=True)
        cache.remove_orphans(folder)
        with cache.Build(folder) as build:
            dae.save(str(build.path / _ORACLE))
            (build.path / _CALL).write_text(json.dumps({**call, "compiler": compiler}))
            # the child finds groundres where this process did
            path = os.pathsep.join(str(Path(entry).resolve()) for entry in sys.path if entry)
            try:
                done = subprocess.run(
                    [sys.executable, "-m", __name__], cwd=build.path, env={**os.environ, "PYTHONPATH": path},
                    capture_output=True, text=True, timeout=COMPILE_TIMEOUT_S,
                )
                failed = done.stderr if done.returncode != 0 or not (build.path / _OUTPUT).exists() else None
            except (OSError, subprocess.TimeoutExpired) as err:
                failed = str(err)
            if failed is None:
                for used in (_ORACLE, _CALL):
                    (build.path / used).unlink()
                try:
                    integrator = ca.Function.load(str(build.path / _OUTPUT))
                except RuntimeError as err:
                    failed = str(err)
            if failed is not None:
                warnings.warn(f"compiling the integrator {call['name']} failed, it is interpreted:\n{failed[-2000:]}", stacklevel=3)
                return None
            # the integrator and its library (CasADi removes its temporary C source itself)
            build.publish(record, [_OUTPUT, *sorted(p.name for p in build.path.glob("*.so"))])
    except OSError as err:
        warnings.warn(f"cannot write the cache {folder} ({err.strerror or err}): the integrator is interpreted", stacklevel=3)
        return None
    cache.enforce_bound(root, keep=record)
    return integrator


def _compile_here() -> None:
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
