"""Where a stability map's cells run: this process, a pool of worker processes, or a Dask cluster.

Every executor has the same small interface, used by ``maps._run``:
``submit(fn, *args)`` returns a future, ``wait(pending)`` returns the futures
of ``pending`` that are done (at least one), ``capacity`` is how many cells
are kept submitted at once, and ``close(cancel)`` ends it (``cancel=True``: at
once, dropping what has not finished). Whatever the executor, a cell's row is
written as soon as ``wait`` returns it.

- :class:`Inline` (``jobs=1``): runs one cell when it is waited for, in this
  process; a Ctrl-C interrupts the running cell.
- :class:`Pool` (``jobs > 1``): spawned worker processes (no solver state or
  thread is forked); each loads the generated functions once, in its
  initializer, keeps its own integrator cache, ignores SIGINT (the parent
  handles Ctrl-C and terminates them) and ends itself when its parent is gone.
- :class:`Dask`: the workers of a Dask ``distributed`` scheduler, given its
  address. Dask is an optional dependency (``pip install 'groundres[dask]'``).
"""

import os
import signal
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor
from concurrent.futures import wait as wait_local
from multiprocessing import get_context

from .. import contract, evaluate, generated
from ..errors import ValidationError
from .constants import ELASTOMERS, KINEMATICS
from .options import scalar

#: Seconds to wait for a Dask scheduler to answer.
DASK_CONNECT_TIMEOUT_S = 10


def warm(backend=None):
    """Load the generated functions a worker will call, once (worker initializer)."""
    for elastomer in ELASTOMERS:
        for extrapolation in contract.EXTRAPOLATIONS if elastomer in contract.TIME_EXTRAPOLATED_LAWS else ("polynomial",):
            for kinematics in KINEMATICS:
                for part in ("dae", "mass", "forcing"):
                    generated.load(contract.time_function(elastomer, kinematics, part, extrapolation), backend)
    for name in (contract.TIME_PARAMETER_PACKER, contract.MODAL_INTEGRANDS, contract.CANTILEVER_BASIS, contract.BLADE_RITZ):
        generated.load(name, backend)


def _watch_parent(parent):
    """End this worker when the process that started it is gone (killed maps leave no orphans)."""
    while True:
        time.sleep(1.0)
        if os.getppid() != parent:
            os._exit(1)


def _pool_worker(backend, parent):
    """Initializer of a pool worker: ignore SIGINT, watch the parent, one thread per mapped evaluation, then :func:`warm`.

    The pool already runs one worker per core it was given: threads inside
    each worker's mapped evaluations would oversubscribe the cores.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    evaluate.set_threads(1)
    warm(backend)


class _Deferred:
    """The future of :class:`Inline`: the call runs when its result is first asked for."""

    def __init__(self, fn, args):
        self._call = (fn, args)
        self._value = None

    def result(self):
        if self._call is not None:
            fn, args = self._call
            self._value = fn(*args)
            self._call = None
        return self._value


class Inline:
    """Runs the cells in this process, one at a time, each when it is waited for."""

    capacity = 1

    def submit(self, fn, *args):
        return _Deferred(fn, args)

    def wait(self, pending):
        future = next(iter(pending))
        future.result()
        return [future]

    def close(self, cancel=False):
        pass


class Pool:
    """A pool of ``jobs`` spawned worker processes."""

    def __init__(self, jobs, backend):
        self.capacity = 2 * jobs
        self.executor = ProcessPoolExecutor(jobs, mp_context=get_context("spawn"), initializer=_pool_worker,
                                            initargs=(backend, os.getpid()))

    def submit(self, fn, *args):
        return self.executor.submit(fn, *args)

    def wait(self, pending):
        done, _ = wait_local(list(pending), return_when=FIRST_COMPLETED)
        return done

    def close(self, cancel=False):
        if cancel:
            # Python 3.14 has terminate_workers(); before it, the pool's own processes
            terminate = getattr(self.executor, "terminate_workers", None)
            if terminate is not None:
                terminate()
            else:
                for process in list((getattr(self.executor, "_processes", None) or {}).values()):
                    process.terminate()
        self.executor.shutdown(wait=not cancel, cancel_futures=cancel)


class Dask:
    """The workers of the Dask ``distributed`` scheduler at ``address``."""

    def __init__(self, address, backend):
        try:
            from distributed import Client
        except ImportError:
            raise ValidationError("scheduler needs Dask, which is not installed: pip install 'groundres[dask]'",
                                  parameter="scheduler") from None
        try:
            self.client = Client(address, timeout=f"{DASK_CONNECT_TIMEOUT_S}s")
        except (OSError, TimeoutError, ValueError, TypeError) as err:
            raise ValidationError(f"scheduler {address}: cannot connect to a Dask scheduler there ({err})", parameter="scheduler") from err
        self.client.run(warm, backend)
        self.capacity = 2 * max(1, sum(self.client.nthreads().values()))

    def submit(self, fn, *args):
        return self.client.submit(fn, *args, pure=False)

    def wait(self, pending):
        from distributed import wait

        return wait(list(pending), return_when="FIRST_COMPLETED").done

    def close(self, cancel=False):
        self.client.close()


def executor(jobs, scheduler, backend, cells=None):
    """The executor of ``scheduler`` (a Dask address) if given, else of ``jobs`` worker processes (1: this process).

    ``cells``, the number of runs if known: no more workers than runs (a
    map of one cell runs in this process, without a pool's start-up).
    """
    if scheduler is not None:
        return Dask(scheduler, backend)
    jobs = scalar("jobs", jobs, int)
    if jobs < 1:
        raise ValidationError(f"jobs must be an integer >= 1, got {jobs}", parameter="jobs")
    jobs = min(jobs, max(1, cells)) if cells is not None else jobs
    return Inline() if jobs == 1 else Pool(jobs, backend)
