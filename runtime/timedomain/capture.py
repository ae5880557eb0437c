"""What the solver does not return itself: the text SUNDIALS prints, and an interrupt it swallows.

- :func:`solver_output`: SUNDIALS' error handler prints through CasADi, which
  writes to Python's ``sys.stderr``; that stream is swapped for a buffer
  during every integrator call (about a microsecond), so that a failed run's
  message carries the solver's own words (:class:`SolverFailure`) and a map's
  terminal stays clean. C code may also write to file descriptor 2: with
  ``descriptor=True`` that is redirected too (three system calls and a
  temporary file, so only for the second attempt of a failed call whose
  message did not come through ``sys.stderr``).
- :func:`interrupts`: CasADi checks for Ctrl-C while it integrates and
  swallows the ``KeyboardInterrupt`` (IDAS then reports ``IDA_RES_FAIL``, or
  simply carries on). While a run is in progress, SIGINT is also recorded
  here, and :meth:`Interrupts.check` raises ``KeyboardInterrupt`` after the
  integrator call, so that an interrupt is never taken for a solver failure
  (and retried) nor lost.
"""

import contextlib
import io
import os
import re
import signal
import sys
import tempfile
import threading

import numpy as np

_STDERR_LOCK = threading.RLock()
_SINK = None  # (pid, file) receiving file descriptor 2 during a solve, emptied before each


class _PythonStream:
    """The block with ``sys.stderr`` swapped for a buffer (under ``_STDERR_LOCK``); ``as`` gives the buffer's reader.

    A class rather than a generator: it wraps every integrator call.
    """

    __slots__ = ("saved",)

    def __enter__(self):
        _STDERR_LOCK.acquire()
        self.saved, sys.stderr = sys.stderr, io.StringIO()
        return sys.stderr.getvalue

    def __exit__(self, *exc):
        sys.stderr = self.saved
        _STDERR_LOCK.release()


def solver_output(descriptor: bool = False):
    """Redirect ``sys.stderr`` (and, with ``descriptor``, file descriptor 2) during a solve; yields a reader of what was printed."""
    return _descriptor_output() if descriptor else _PythonStream()


@contextlib.contextmanager
def _descriptor_output():
    global _SINK
    python = _PythonStream()
    with python as said:
        if _SINK is None or _SINK[0] != os.getpid():  # one per process (a forked child makes its own)
            _SINK = (os.getpid(), tempfile.TemporaryFile(mode="w+b"))
        sink = _SINK[1]
        sink.seek(0)
        sink.truncate()
        try:
            python.saved.flush()
        except (AttributeError, ValueError, OSError):
            pass
        saved = os.dup(2)
        os.dup2(sink.fileno(), 2)
        try:
            yield lambda: said() + _read(sink)
        finally:
            os.dup2(saved, 2)
            os.close(saved)


def _read(sink):
    sink.flush()
    sink.seek(0)
    return sink.read().decode(errors="replace")


_SUNDIALS_TIME = re.compile(r"At t = ([-+0-9.eE]+)( and h = [-+0-9.eE]+)?,[\s,]*")


class SolverFailure(RuntimeError):
    """A failed solve: the solver's flag and what SUNDIALS printed (with the time it failed at, if given), and its steps."""

    def __init__(self, error, printed, steps=0):
        self.steps = steps
        flag = solver_message(error)
        times = [float(m.group(1)) for m in _SUNDIALS_TIME.finditer(printed)]
        self.time = times[-1] if times else None
        # SUNDIALS' "At t = <time within the call>" prefix goes: the message gives the run's own time
        text = " ".join(line.strip() for line in _SUNDIALS_TIME.sub("", printed).splitlines() if line.strip())
        super().__init__(f"{flag}; {text[:300]}" if text else flag)

    def samples_before(self, points_per_rev):
        """Whole samples before the failure time (0 if unknown)."""
        return int(np.floor(self.time * points_per_rev / (2 * np.pi) * (1 - 1e-12))) if self.time else 0


def solver_message(error):
    """The useful line of a CasADi/SUNDIALS error (the flag name when present)."""
    text = str(error)
    for flag in ("IDA_", "CV_"):
        at = text.find(flag)
        if at >= 0:
            end = text.find('"', at)
            return text[at : end if end > at else None]
    return text.strip().splitlines()[-1][:200] if text.strip() else "unknown solver error"


class Interrupts:
    """SIGINTs received while a run integrates (see the module docstring)."""

    def __init__(self):
        self.received = False

    def check(self):
        """Raise ``KeyboardInterrupt`` if a SIGINT arrived since the run began."""
        if self.received:
            raise KeyboardInterrupt


@contextlib.contextmanager
def interrupts():
    """Record SIGINT during the block (main thread, Python's own handler in place); yields an :class:`Interrupts`.

    The handler records the signal and then calls the handler it replaced
    (``signal.default_int_handler`` raises ``KeyboardInterrupt``). Elsewhere
    (another thread, SIGINT ignored as in the map's workers, or a handler of
    the user's) nothing is installed and nothing recorded.
    """
    record = Interrupts()
    previous = signal.getsignal(signal.SIGINT) if threading.current_thread() is threading.main_thread() else None
    if previous is not signal.default_int_handler:
        yield record
        return

    def handler(signum, frame):
        record.received = True
        previous(signum, frame)

    signal.signal(signal.SIGINT, handler)
    try:
        yield record
    finally:
        signal.signal(signal.SIGINT, previous)
