"""Evaluation of a generated CasADi function at many points at once.

``evaluate_mapped(f, *inputs)`` broadcasts NumPy inputs to a common shape of
points and runs them through ``f.map(size, "thread", threads)``: at most
``CHUNK`` points per call, NumPy buffers passed in and out (no copies through
``casadi.DM``).

Threads. A map runs its points on ``threads()`` threads: by default the cores
this process may use (``os.sched_getaffinity``), or ``$GROUNDRES_THREADS``.
A pool of worker processes that each evaluate maps would otherwise run
``workers x cores`` threads on ``cores`` cores: its initializer should call
``set_threads(1)`` (or ``set_threads(cores // workers)``).
"""

import os
from collections import OrderedDict

import casadi as ca
import numpy as np

from . import generated
from .errors import ValidationError

#: Most points per call of a mapped function. Building a map costs time in
#: proportion to its size, so maps are built once per function, size (the
#: power of two that fits the points, at most this) and thread count, and
#: reused for every chunk.
CHUNK = 2048

#: Mapped functions kept at most (least recently used dropped first).
MAPS_KEPT = 64

_threads = None
_maps = OrderedDict()


def _usable_cores():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on every platform
        return os.cpu_count() or 1


def set_threads(n: int | None) -> None:
    """Threads of every map built from now on; ``None`` restores the default.

    Parameters
    ----------
    n : int or None
        Threads per mapped evaluation, ``>= 1``. A worker process of a pool
        of ``w`` processes on ``c`` cores should use ``max(1, c // w)``
        (``1`` for a pool of one worker per core). ``None``: the default,
        ``$GROUNDRES_THREADS`` or the cores this process may use.
    """
    global _threads
    if n is not None:
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValidationError(f"n must be an integer >= 1 (threads per mapped evaluation), got {n!r}", "n")
        n = int(n)
    _threads = n


def threads() -> int:
    """Threads per mapped evaluation: the last ``set_threads``, else ``$GROUNDRES_THREADS``, else the usable cores."""
    if _threads is not None:
        return _threads
    text = os.environ.get("GROUNDRES_THREADS")
    if text is None:
        return _usable_cores()
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise ValidationError(f"GROUNDRES_THREADS must be an integer >= 1, got {text!r}", "GROUNDRES_THREADS")
    return value


def _chunk_map(f: ca.Function, size: int) -> ca.Function:
    """``f`` mapped over ``size`` points on ``threads()`` threads.

    Kept per function object (not per name: the ``"c"`` and ``"casadi"``
    backends give functions of the same name), size and thread count. An entry
    holds ``f`` itself, so the ``id`` in its key cannot be reused while it lives.
    """
    n_threads = min(threads(), size)
    key = (id(f), size, n_threads)
    if key in _maps:
        _maps.move_to_end(key)
    else:
        _maps[key] = (f, f.map(size, "thread", n_threads))
        if len(_maps) > MAPS_KEPT:
            _maps.popitem(last=False)
    return _maps[key][1]


def evaluate_mapped(f: ca.Function | str, *inputs) -> list[np.ndarray]:
    """Evaluate a generated function (or its name) at many points at once.

    Parameters
    ----------
    f : casadi.Function or str
        The function, or the name of a function in ``generated/``
        (``generated.load``, default backend).
    *inputs : array_like
        One per input of ``f``. An input of ``r > 1`` entries is an array of
        shape ``P_i + (r,)``, a scalar input an array (or number) of shape
        ``P_i``; the ``P_i`` broadcast to a common shape ``P``.

    Returns
    -------
    list of numpy.ndarray
        One per output of ``f``, of shape ``P + (rows,)`` (a column output)
        or ``P + (rows, cols)``.
    """
    f = generated.load(f) if isinstance(f, str) else f
    arrays = [np.asarray(x, dtype=float) for x in inputs]
    sizes = [f.size1_in(i) for i in range(f.n_in())]
    leads = [a.shape[:-1] if r > 1 else a.shape for a, r in zip(arrays, sizes)]
    shape = np.broadcast_shapes(*leads)
    count = int(np.prod(shape))
    chunk = min(CHUNK, 1 << (count - 1).bit_length())
    padded = -(-count // chunk) * chunk
    columns = []
    for a, r in zip(arrays, sizes):
        flat = np.broadcast_to(a, shape + ((r,) if r > 1 else ())).reshape(count, r)
        columns.append(np.ascontiguousarray(np.concatenate([flat, np.repeat(flat[-1:], padded - count, axis=0)])))
    results = [np.empty((padded, f.size2_out(i), f.size1_out(i))) for i in range(f.n_out())]
    buffer, evaluate = _chunk_map(f, chunk).buffer()
    for start in range(0, padded, chunk):
        for i, column in enumerate(columns):
            buffer.set_arg(i, memoryview(column[start : start + chunk]))
        for i, result in enumerate(results):
            buffer.set_res(i, memoryview(result[start : start + chunk]))
        evaluate()
    out = []
    for i, result in enumerate(results):
        rows, cols = f.size_out(i)
        block = np.swapaxes(result[:count], -1, -2)  # column-major (cols, rows) -> (rows, cols)
        out.append(block.reshape(shape + ((rows, cols) if cols > 1 else (rows,))))
    return out
