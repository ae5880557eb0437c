"""The solver of one time-domain run: integrator choice, tolerances, sampling, chunking, terminal events, step budget.

In the manner of SciPy's ``OdeSolver`` and PyBaMM's ``CasadiSolver``, a
:class:`Solver` is made for one operating point and one :class:`~.options.RunOptions`
and :meth:`Solver.solve` integrates from a state. Its contract:

1. Output on a uniform grid, ``points_per_rev`` samples per revolution from
   ``tau = 0``, ``round(revs x points_per_rev)`` samples after the initial one.
2. Integration in calls of whole revolutions (:func:`chunks` without its
   growing start: ``chunk_revs`` revolutions repeated, then the rest): the
   equations are ``2 pi``-periodic in ``tau``, so a call that starts on a
   whole revolution restarts at ``tau = 0``; other pieces evaluate the
   equations at ``t + tau0`` (``forms.equations_oracle(offset=True)``).
3. IDAS (default) on the implicit DAE with consistent accelerations carried
   from call to call (``calc_ic`` gives IDAS the consistent ``x'``; the
   accelerations are out of the error test), or CVODES on the explicit ODE.
4. Terminal events on the samples of every piece: the divergence bounds
   (:class:`~.bounds.DivergenceBounds`, status 1) at every sample, the decay
   (:class:`~.bounds.Decay`, status 2) at the end of each window of
   :func:`chunks` (1, 2, 4, ... revolutions) that ends before the first
   sample past a bound; the run keeps the samples up to the event. A run
   therefore stops at the sample where it would stop if each window were
   integrated by a call of its own (more calls, more restarts): the calls
   only go on past an event to the end of the call it falls in.
5. A solver failure in a piece splits it at the time the solver reports: the
   samples the call reached before it are kept (a call over them alone gives
   the same, bit for bit; with the time unknown, the piece is halved and
   integrated again) and the rest is retried down to one sample interval;
   the last that fails ends the run, status -1, with the solver's message
   (:mod:`.capture`). A blow-up past a divergence bound mostly ends its call
   in such a failure: the bound is found among the samples kept.
6. A step budget (``RunOptions.step_budget``) ends the run with status -2
   once spent (checked before each piece: the piece that spends it runs to
   its end): the work of any run is bounded by a count of steps, never by
   a clock. A failed call counts ``max_num_steps`` (SUNDIALS reports no steps
   for it), a bound on what it took in the interval where it failed.
7. Ctrl-C raises ``KeyboardInterrupt`` promptly, even when the solver
   swallowed it (:func:`.capture.interrupts`); nothing else raises.

Integrators come from :func:`.forms.integrator` (:mod:`groundres.runtime.integrators`):
kept in memory, and with the ``"c"`` backend compiled once per machine. The
regular chunks (power-of-two revolutions from a whole revolution) use compiled
integrators; the rare other pieces (a last part of a revolution, the retries
after a failure) interpreted ones, so that the compiled set stays small. The
entries of the last ``integrators.CACHE_SIZE`` piece shapes are also kept
here, keyed by the run's options, so that a run finds its integrators without
building their keys again; each is called through its one kept
``FunctionBuffer``, writing the samples straight into the run's array.
"""

import itertools
import threading
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .. import generated, integrators
from .capture import SolverFailure, interrupts, solver_output
from .constants import BUDGET, END, FAILED, STATUS_MESSAGES
from .forms import equations_oracle, explicit_rhs, integrator


#: Further CasADi options of every IDAS integrator of a run: CSparse's sparse LU
#: for the Newton systems rather than CasADi's default sparse QR, about 6 % faster
#: at the same accuracy (``benchmarks/bench_maps.py --options``, which changes this dict).
IDAS_OPTIONS = {"linear_solver": "csparse"}


def chunks(total, points_per_rev, chunk_revs, growing=True):
    """Sample counts of the windows between the decay checks: 1, 2, 4, ... revolutions up to ``chunk_revs``, then the rest.

    Every whole-revolution count is a power of two no larger than
    ``chunk_revs`` (the longest such is repeated, then the remainder is taken
    in its binary digits, largest first); a last part of a revolution, if
    any, ends the list (100 revolutions: 1, 2, 4, 8, 16, 32, 32, 4, 1). Short
    first windows let a disturbance that decays early stop the run early.
    With ``growing`` false, the same without the growing start (100
    revolutions: 32, 32, 32, 4): the integrator calls, so that a few compiled
    integrators serve every run and the restarts are few.
    """
    longest = 1 << (int(chunk_revs).bit_length() - 1)
    whole, part = divmod(total, points_per_rev)
    revs, first = [], 1
    while growing and whole and first < longest and first <= whole:
        revs.append(first)
        whole -= first
        first *= 2
    revs += [longest] * (whole // longest)
    whole %= longest
    revs += [1 << bit for bit in reversed(range(longest.bit_length())) if whole >> bit & 1]
    return [r * points_per_rev for r in revs] + ([part] if part else [])


def sample_times(samples, points_per_rev, count):
    """The first ``count`` sample times ``tau_i = 2 pi i / points_per_rev`` of a run of ``samples`` (a new array)."""
    return _sample_times(samples, points_per_rev)[:count].copy()


@lru_cache(maxsize=16)
def _sample_times(samples, points_per_rev):
    """``tau_i``, ``i = 0 .. samples``, kept per sampling (read-only; each run copies its own)."""
    tau = 2 * np.pi * np.arange(samples + 1) / points_per_rev
    tau.flags.writeable = False
    return tau


def _regular(start, count, points_per_rev):
    """Whether a piece is one of :func:`chunks`' shapes (whole start, power-of-two revolutions): these are compiled."""
    revs, part = divmod(count, points_per_rev)
    return start % points_per_rev == 0 and part == 0 and revs & (revs - 1) == 0


@dataclass(frozen=True)
class Solution:
    """What :meth:`Solver.solve` returns: ``state`` ``(n_t, 2 (N + 2))`` from the initial one, ``status``, ``message``, ``nsteps``."""

    state: np.ndarray
    status: int
    message: str
    nsteps: int


class Solver:
    """Integrates one operating point with one set of run options (see the module docstring).

    Parameters
    ----------
    system : TimeDomainSystem or ArticulatedSystem
        The operating point: its ``p``, ``blades`` and ``equations``
        (:class:`~.forms.Equations`, the generated functions it integrates).
    options : RunOptions
        Solver, tolerances, sampling, chunking, fuselage, step budget.
    bounds : DivergenceBounds
        Terminal event checked at every sample.
    decay : Decay or None
        Terminal event checked after every chunk (``stop_when_decayed``).
    """

    def __init__(self, system, options, bounds, decay=None):
        self.system = system
        self.options = options
        self.bounds = bounds
        self.decay = decay
        self.backend = options.backend or generated.backend()

    def _integrator(self, start, count):
        """The integrator's :class:`~groundres.runtime.integrators.Entry` for ``count`` samples from sample ``start``, and whether ``p`` needs ``tau0``."""
        o = self.options
        offset = start % o.points_per_rev != 0  # the equations are 2 pi-periodic: a whole start restarts at tau = 0
        compiled = self.backend == "c" and _regular(start, count, o.points_per_rev)
        system = self.system
        entry = _entry(system.equations, o, offset, count, compiled, tuple(sorted(IDAS_OPTIONS.items())), integrators.generation())
        return entry, offset

    def _piece(self, start, count, x, z, out, zs, interrupted):
        """Integrate ``count`` samples from sample ``start`` at ``(x, z)`` into ``out`` and ``zs`` (``count`` rows each): its steps.

        Raises :class:`~.capture.SolverFailure` (with the steps it took) on a
        failed solve, with what the solver printed
        (:func:`.capture.solver_output`); the rows of ``out`` and ``zs`` before
        the time it failed at hold the samples it reached.
        """
        entry, offset = self._integrator(start, count)
        p = np.append(self.system.p, 2 * np.pi * (start % self.options.points_per_rev) / self.options.points_per_rev) if offset else self.system.p
        with entry[1]:
            buffer, evaluate = entry.buffer()
            for i, a in enumerate((x, z, p)):
                buffer.set_arg(i, memoryview(a))
            buffer.set_res(0, memoryview(out))
            if z.size:
                buffer.set_res(1, memoryview(zs))
            failure, printed = _evaluate(evaluate, descriptor=False)
            steps = _steps(buffer)
            if failure is not None and not printed.strip():
                interrupted.check()  # a Ctrl-C the solver swallowed: not integrated again
                failure, printed = _evaluate(evaluate, descriptor=True)  # the message may have gone to file descriptor 2
        interrupted.check()  # a Ctrl-C the solver swallowed, not a failure
        if failure is not None:
            raise SolverFailure(failure, printed, steps) from failure
        return steps

    def solve(self, q, qd):
        """Integrate from ``Y = q``, ``Y' = qd`` at ``tau = 0``; returns a :class:`Solution`.

        The samples are written straight into one array of the run's
        ``samples + 1`` rows, which the solution holds (up to the last
        sample kept), the accelerations into another.
        """
        o = self.options
        x = np.concatenate([q, qd])
        z = self._accelerations(q, qd) if o.solver == "idas" else np.zeros(0)
        total, budget = o.samples, o.step_budget
        state = np.empty((total + 1, x.size))
        state[0] = x
        accelerations = np.empty((total, z.size))
        done = nsteps = 0
        status, message = END, STATUS_MESSAGES[END]
        checks = list(_decay_checks(total, o.points_per_rev, o.chunk_revs)) if self.decay is not None else []
        with interrupts() as interrupted:
            for count in _calls(total, o.points_per_rev, o.chunk_revs):
                # Spans still to integrate, last first. A failed span keeps the samples
                # before the time the solver reports; the rest is retried down to one sample.
                spans = [(done, count)]
                while spans and status == END:
                    if nsteps >= budget:
                        status, message = BUDGET, f"{STATUS_MESSAGES[BUDGET]}: {nsteps} steps by tau = {_at(done, o)}"
                        break
                    start, length = spans.pop()
                    xs, zs = state[start + 1 : start + 1 + length], accelerations[start : start + length]
                    try:
                        nsteps += self._piece(start, length, x, z, xs, zs, interrupted)
                    except SolverFailure as err:
                        nsteps += max(err.steps, o.max_num_steps)  # SUNDIALS reports no steps of a failed call
                        if length == 1:
                            status, message = FAILED, f"{STATUS_MESSAGES[FAILED]} after tau = {_at(start, o)}: {err}{_hint(err, o)}"
                            break
                        good = err.samples_before(o.points_per_rev)
                        if not (0 < good < length and nsteps < budget):
                            good = good if 0 < good < length else (1 if good == 0 else length // 2)
                            spans += [(start + good, length - good), (start, good)]
                            continue
                        # The samples reached before the failure are those a call over them alone
                        # gives (the same steps): kept as they are, the rest is retried.
                        spans.append((start + good, length - good))
                        xs, zs = xs[:good], zs[:good]
                    hit = self.bounds.first(xs)
                    # The decay checks of the windows that end before the first sample past a bound, in order
                    clean = start + (len(xs) if hit is None else hit)
                    while checks and checks[-1][0] <= clean:
                        end, window = checks.pop()
                        if self.decay.reached(state[: end + 1], window):
                            done, status, message = end, self.decay.status, self.decay.message
                            break
                    if status != END:
                        break
                    if hit is not None:
                        done = start + hit + 1
                        status, message = self.bounds.status, self.bounds.message(2 * np.pi * done / o.points_per_rev)
                        break
                    done = start + len(xs)
                    x, z = xs[-1], zs[-1] if z.size else z
                if status != END:
                    break
        return Solution(state[: done + 1], status, message, nsteps)

    def _accelerations(self, q, qd):
        """Consistent ``Y'' = M^-1 F`` at ``tau = 0`` (:func:`.forms.initial_accelerations`, its right-hand side kept per operating point)."""
        rhs = _explicit_rhs(self.system, self.options.backend, self.options.fuselage, threading.get_ident())
        return rhs(0.0, np.concatenate([q, qd]))[q.size :]


@lru_cache(maxsize=64)
def _calls(total, points_per_rev, chunk_revs):
    """The integrator calls of a run, :func:`chunks` without the growing start, kept per sampling."""
    return tuple(chunks(total, points_per_rev, chunk_revs, growing=False))


@lru_cache(maxsize=64)
def _decay_checks(total, points_per_rev, chunk_revs):
    """``[(end, window)]`` of the decay checks, last first: each window of :func:`chunks` that ends before the run does."""
    ends = itertools.accumulate(chunks(total, points_per_rev, chunk_revs))
    windows = chunks(total, points_per_rev, chunk_revs)
    return tuple((end, window) for end, window in zip(ends, windows) if end < total)[::-1]


@lru_cache(maxsize=256)
def _explicit_rhs(system, backend, fuselage, thread):
    """:func:`.forms.explicit_rhs`, kept per operating point and thread (it holds buffers)."""
    return explicit_rhs(system, backend, fuselage)


@lru_cache(maxsize=integrators.CACHE_SIZE)
def _entry(equations, o, offset, count, compiled, idas_options, generation):
    """The integrator of one piece (:func:`.forms.integrator`), kept for the next run of the same options.

    ``generation`` (of :func:`groundres.runtime.integrators.generation`) makes
    an emptied integrator cache empty this one too.
    """
    grid = 2 * np.pi * np.arange(1, count + 1) / o.points_per_rev
    extra = {}
    if o.solver == "idas":
        # CasADi starts IDAS with x' = 0, which is not (Y', Y''): IDACalcIC
        # computes x' (and refines z from the consistent accelerations passed
        # in) up to the first output time; without it the first steps fail the
        # error test below about rtol = 1e-10. Keeping the accelerations out of
        # the error test saves most of the steps at the Coulomb element's tanh.
        extra = {"calc_ic": True, "first_time": float(grid[0]), "suppress_algebraic": True, **dict(idas_options)}
    return integrator(
        f"{o.solver}_{count}", o.solver, lambda: equations_oracle(equations, o.solver, o.fuselage, offset), grid,
        key=(equations.names, o.fuselage, offset), rtol=o.rtol, atol=o.atol, max_num_steps=o.max_num_steps,
        compiled=compiled, code=equations.code, **extra,
    )


def _hint(failure, options):
    if "TOO_MUCH_WORK" not in str(failure):
        return ""
    return (f" (more than max_num_steps = {options.max_num_steps} steps in one sample interval: a blow-up, or a run "
            "too stiff for it; raise max_num_steps or points_per_rev, or loosen rtol and atol)")


def _at(sample, options):
    tau = 2 * np.pi * sample / options.points_per_rev
    return f"{tau:.6g} ({tau / (2 * np.pi):.4g} revs)"


def _evaluate(evaluate, descriptor):
    """Call ``evaluate()`` with the solver's output captured: ``(error or None, what it printed if it failed)``."""
    with solver_output(descriptor) as said:
        try:
            evaluate()
        except RuntimeError as err:
            return err, said()
    return None, ""


def _steps(buffer):
    try:
        return int(buffer.stats().get("nsteps", 0))
    except RuntimeError:
        return 0
