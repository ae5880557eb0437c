"""The verdict of one time-domain run: stable, unstable, limit cycle, neutral or solver failure.

Criterion (also in ``docs/timedomain.md``), on the *response* sampled
uniformly: the fuselage roll ``theta_x(t)`` on the pitch/roll support, the
hub's ``h(t) = max(|x|, |y|)`` on the translating hub (:mod:`.hub`):

1. **Peaks.** The local maxima of ``|response|`` (refined by a parabola through
   the three samples around each), minus small wiggles: a peak lower than
   half of both its neighbours is dropped. Only peaks above the *floor*
   count: ``max(DECAY_FLOOR * max|response|, FLOOR_ATOL_FACTOR * atol)``.
2. **Growth rate.** ``sigma`` (1/s) is the least-squares slope of
   ``log(peak)`` against time (:func:`slope`) over the peaks in the fit window: the last
   ``fit_revs`` revolutions of the record (default ``FIT_FRACTION`` of the
   record, at least ``MIN_FIT_REVS``). If the response has fallen below the
   floor before the end, the window ends at the last peak above it.
3. **Verdict**, in this order:

   - ``solver_failed``: the solver failed (status -1), or the run's step
     budget ran out (status -2), before the elastomer reached the
     negative-stiffness region; if it had reached it, the failure is the
     blow-up of the polynomial spring and the verdict is ``unstable``;
   - ``unstable``: the run passed a divergence bound (status 1), or the
     envelope grows by more than ``ENVELOPE_TOLERANCE`` (10 %) across the fit
     window, ``sigma T_fit > log(1.1)``;
   - ``stable``: the response fell below the floor, or the envelope decays by
     more than 10 % across the window, ``sigma T_fit < -log(1.1)``;
   - otherwise the envelope holds within 10 % over the window, above the
     floor; then ``limit_cycle`` when the response is a settled
     self-sustained oscillation of the nonlinear law: (a) *stationary*, its
     envelope changes by less than ``STATIONARY_TOLERANCE`` (2 %) across a
     window of at least ``STATIONARY_MIN_REVS`` (20) revolutions,
     ``|sigma| T_fit < log(1.02)`` (a shorter window cannot tell a settled
     cycle from the slow drift near an unstable one), and (b) *beyond the law's linear
     regime*, its settled elastomer amplitude (the largest ``|D_k|`` over the
     window) above ``linear_below_m`` (the linear law: ``inf``, it has no
     limit cycle; the nonlinear law: ``eps/omega_e``, below which the
     regularised Coulomb element is a linear viscous one and the blades are
     stuck); ``neutral`` otherwise: a linear response near neutral stability,
     or a nonlinear one still drifting (within 10 % but not settled, as near
     the unstable cycle of a threshold). With too few peaks to fit a rate the
     verdict is ``neutral``.

A ``limit_cycle`` verdict carries the settled amplitudes over the window:
``settled_deflection_mm`` (largest ``|D_k|``) and ``settled_roll_deg``
(largest ``|theta_x|``) or, on the translating hub, ``settled_hub_mm``
(largest ``h``); ``neutral`` carries them too (NaN otherwise).

Every verdict also carries the largest elastomer deflection over the run and
two flags: ``left_calibrated_range`` (beyond the model's
``calibrated_deflection_m``, 2 mm by default, the range the polynomial was
fitted to) and ``negative_stiffness_reached`` (at or beyond the deflection
where the law's static force ``f(x, 0)`` changes sign, computed from the
generated law of the model's extrapolation: never with the tangent law).
"""

import math
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..elastomer import CALIBRATED_AMPLITUDE_M

VERDICTS = ("stable", "unstable", "limit_cycle", "neutral", "solver_failed")

#: Relative change of the envelope across the fit window below which it is neither stable nor unstable.
ENVELOPE_TOLERANCE = 0.1
#: ... and below which it is stationary (a settled limit cycle, beyond the law's linear regime),
#: over a fit window of at least ``STATIONARY_MIN_REVS`` revolutions.
STATIONARY_TOLERANCE = 0.02
STATIONARY_MIN_REVS = 20.0
#: Peaks below this fraction of the largest roll do not count (decayed).
DECAY_FLOOR = 1e-3
#: ... nor peaks below this multiple of the integrator's absolute tolerance.
FLOOR_ATOL_FACTOR = 100.0
#: Default fit window: this fraction of the record, at least ``MIN_FIT_REVS`` revolutions.
FIT_FRACTION = 0.3
MIN_FIT_REVS = 5.0
#: Fewest peaks for a fitted rate.
MIN_PEAKS = 3


@dataclass(frozen=True)
class Verdict:
    """The verdict of one run.

    Attributes
    ----------
    verdict : str
        One of ``VERDICTS``.
    growth_rate_per_s : float
        ``sigma`` (1/s) of the response's envelope (the roll, or the hub's
        ``h``); NaN when too few peaks, or when the run stopped at a divergence bound.
    max_elastomer_deflection_mm : float
        Largest ``|D_k|`` over the run and the blades (mm).
    left_calibrated_range, negative_stiffness_reached : bool
        The elastomer flags (module docstring).
    reason : str
        Why this verdict.
    peaks : int
        Peaks of the response in the fit.
    settled_deflection_mm, settled_roll_deg : float
        Largest ``|D_k|`` (mm) and ``|theta_x|`` (deg) over the fit window
        of a ``limit_cycle`` or ``neutral`` run (NaN for the other verdicts;
        ``settled_roll_deg`` NaN on the translating hub).
    settled_hub_mm : float
        Largest ``h`` (mm) over the fit window, likewise, on the translating
        hub (NaN on the pitch/roll support).
    """

    verdict: str
    growth_rate_per_s: float
    max_elastomer_deflection_mm: float
    left_calibrated_range: bool
    negative_stiffness_reached: bool
    reason: str
    peaks: int = 0
    settled_deflection_mm: float = float("nan")
    settled_roll_deg: float = float("nan")
    settled_hub_mm: float = float("nan")

    def to_dict(self):
        """The fields as a dict of Python values (NaN stays NaN; ``SimulationResult.summary`` makes it JSON)."""
        return {k: (bool(v) if isinstance(v, np.bool_) else v) for k, v in asdict(self).items()}


def peaks(t, signal):
    """Times and values of the local maxima of ``|signal|``, parabola-refined, wiggles dropped."""
    a = np.abs(np.asarray(signal, dtype=float))
    t = np.asarray(t, dtype=float)
    if a.size < 3:
        return np.zeros(0), np.zeros(0)
    middle = a[1:-1]
    i = np.flatnonzero((middle > a[:-2]) & (middle >= a[2:])) + 1
    y0, y1, y2 = a[i - 1], a[i], a[i + 1]
    curvature = y0 - 2 * y1 + y2
    shift = np.zeros(i.size)
    bent = curvature < 0
    shift[bent] = 0.5 * (y0 - y2)[bent] / curvature[bent]
    np.clip(shift, -0.5, 0.5, out=shift)
    values = y1 - 0.25 * (y0 - y2) * shift
    dt = t[1] - t[0]
    times = t[i] + shift * dt
    if values.size >= 3:
        half = 0.5 * values
        wiggle = np.zeros(values.size, dtype=bool)  # lower than half of both neighbours (the ends have one)
        wiggle[1:-1] = (values[1:-1] < half[:-2]) & (values[1:-1] < half[2:])
        wiggle[0] = values[0] < half[1]
        wiggle[-1] = values[-1] < half[-2]
        times, values = times[~wiggle], values[~wiggle]
    return times, values


def floor(signal, atol):
    """The level below which a response counts as decayed."""
    return floor_of(np.max(np.abs(signal)) if np.size(signal) else 0.0, atol)


def floor_of(largest, atol):
    """:func:`floor` of a response whose largest magnitude is ``largest``: ``max(DECAY_FLOOR largest, FLOOR_ATOL_FACTOR atol)``."""
    return max(DECAY_FLOOR * largest, FLOOR_ATOL_FACTOR * atol)


def growth_rate(t, signal, window_s, atol):
    """``(sigma, n_peaks, decayed)``: growth rate (1/s) of the envelope of ``signal`` over the last ``window_s``; see the module docstring."""
    times, values = peaks(t, signal)
    level = floor(signal, atol)
    above = values > level
    has_decayed = bool(values.size == 0 or not above[-1] or np.max(np.abs(signal[-3:])) < level)
    times, values = times[above], values[above]
    if times.size == 0:
        return np.nan, 0, True
    end = times[-1] if has_decayed else t[-1]
    chosen = times >= end - window_s
    times, values = times[chosen], values[chosen]
    if times.size < MIN_PEAKS:
        return np.nan, int(times.size), has_decayed
    return slope(times, np.log(values)), int(times.size), has_decayed


def slope(x, y):
    """Least-squares slope of ``y`` against ``x``: ``sum((x - mean x)(y - mean y)) / sum((x - mean x)^2)``."""
    dx = x - x.mean()
    return float(dx @ (y - y.mean()) / (dx @ dx))


@dataclass(frozen=True)
class Envelope:
    """What the envelope of one run's response says, before any configuration's own test (see :func:`envelope`).

    Attributes
    ----------
    verdict : str
        One of ``VERDICTS`` but ``limit_cycle``, or ``"stationary"``: the
        envelope holds within ``STATIONARY_TOLERANCE`` over a window of at
        least ``STATIONARY_MIN_REVS`` (a limit cycle if the configuration's
        nonlinearity says so, else ``neutral``).
    growth_rate_per_s : float
        ``sigma`` of the envelope (1/s), NaN when not fitted.
    reason : str
        Why (for ``"stationary"``: the first half of the sentence).
    peaks : int
        Peaks in the fit.
    window : numpy.ndarray of bool or None
        The samples of the fit window, for the settled amplitudes of a
        ``neutral`` or stationary run (``None`` for the other verdicts).
    revs : float
        The fit window in revolutions.
    """

    verdict: str
    growth_rate_per_s: float
    reason: str
    peaks: int
    window: np.ndarray | None
    revs: float


def envelope(t_s: ArrayLike, signal: ArrayLike, status: int, message: str, revolution_s: float, fit_revs: float | None = None,
             atol: float = 1e-8, name: str = "roll") -> Envelope:
    """The verdict of the envelope of ``signal`` (steps 1-3 of the module docstring, without the limit-cycle test).

    Parameters
    ----------
    t_s : array_like, shape (n_t,)
        Sample times (s), uniform.
    signal : array_like, shape (n_t,)
        The response judged (the seed's roll in rad; the articulated rotor's
        hub displacement in m); rows that are not finite are left out.
    status, message, revolution_s, fit_revs, atol
        As :func:`judge`'s.
    name : str
        The response's name in the reasons (``"roll"``, ``"hub"``).

    Returns
    -------
    Envelope
    """
    t_s = np.asarray(t_s, dtype=float)
    record_revs = (t_s[-1] - t_s[0]) / revolution_s if t_s.size > 1 else 0.0
    revs = fit_revs if fit_revs is not None else max(MIN_FIT_REVS, FIT_FRACTION * record_revs)
    window_s = revs * revolution_s
    signal = np.asarray(signal, dtype=float)
    finite_rows = np.isfinite(signal)
    if not finite_rows.all():
        t_s, signal = t_s[finite_rows], signal[finite_rows]
    sigma, count, has_decayed = growth_rate(t_s, signal, window_s, atol) if finite_rows.size > 3 else (np.nan, 0, False)
    if status < 0:
        return Envelope("solver_failed", sigma, message, count, None, revs)
    if status == 1:  # ended at a bound: no window of peaks describes the runaway
        return Envelope("unstable", np.nan, f"{message}; no growth rate is fitted to a run stopped at a bound", count, None, revs)
    if has_decayed:
        return Envelope("stable", sigma, f"the {name} response decayed below the floor", count, None, revs)
    change = sigma * window_s
    limit = np.log1p(ENVELOPE_TOLERANCE)
    if np.isfinite(sigma) and change > limit:
        return Envelope("unstable", sigma, f"{name} envelope grows by {np.expm1(change):.1%} over the last {revs:g} revs", count, None, revs)
    if np.isfinite(sigma) and change < -limit:
        return Envelope("stable", sigma, f"{name} envelope decays by {-np.expm1(change):.1%} over the last {revs:g} revs", count, None, revs)
    if not np.isfinite(sigma) and not count:
        return Envelope("stable", sigma, f"no {name} peaks above the floor in the fit window", count, None, revs)
    window = t_s >= t_s[-1] - window_s
    if not finite_rows.all():
        window = np.isin(np.arange(finite_rows.size), np.flatnonzero(finite_rows)[window])
    if not np.isfinite(sigma):
        return Envelope("neutral", sigma, f"too few {name} peaks in the fit window to fit a rate", count, window, revs)
    holds = f"{name} envelope holds within {ENVELOPE_TOLERANCE:.0%} over the last {revs:g} revs"
    if revs < STATIONARY_MIN_REVS:
        return Envelope("neutral", sigma, f"{holds}, too short a window to show that it has settled "
                        f"(at least {STATIONARY_MIN_REVS:g} revs)", count, window, revs)
    if abs(change) >= np.log1p(STATIONARY_TOLERANCE):
        return Envelope("neutral", sigma, f"{holds} but changes by {np.expm1(change):+.1%}: not settled", count, window, revs)
    return Envelope("stationary", sigma, holds, count, window, revs)


def judge(
    t_s: ArrayLike, response: ArrayLike, deflection_m: ArrayLike, status: int, message: str, negative_stiffness_onset_m: float,
    revolution_s: float, fit_revs: float | None = None, atol: float = 1e-8, calibrated_deflection_m: float = CALIBRATED_AMPLITUDE_M,
    linear_below_m: float = 0.0, response_name: str = "roll",
) -> Verdict:
    """The :class:`Verdict` of a run's samples; see the module docstring.

    Parameters
    ----------
    t_s : array_like, shape (n_t,)
        Sample times (s), uniform.
    response : array_like, shape (n_t,)
        The response judged: the roll angle ``theta_x`` (rad), or the hub's
        ``h = max(|x|, |y|)`` (m) with ``response_name = "hub"``.
    deflection_m : array_like, shape (n_t, N)
        Elastomer deflections ``D_k`` (m).
    status, message
        Of the integration: 0 end, 1 divergence bound, 2 decayed early,
        -1 solver failure, -2 step budget spent.
    negative_stiffness_onset_m : float
        Where the law's static force changes sign (m; ``inf`` if nowhere).
    revolution_s : float
        One revolution (s).
    fit_revs : float, optional
        Fit window in revolutions (default ``FIT_FRACTION`` of the record, at
        least ``MIN_FIT_REVS``).
    atol : float
        The integrator's absolute tolerance on the response (rad, or m for the hub).
    calibrated_deflection_m : float
        The law's calibrated deflection ``x_c`` (m; the model's), the bound of
        ``left_calibrated_range``.
    linear_below_m : float
        Elastomer amplitude (m) up to which the run's law is linear: a
        stationary response no larger is ``neutral``, not a ``limit_cycle``
        (``inf`` for the linear law; module docstring).
    response_name : {"roll", "hub"}
        Which response ``response`` is.

    Returns
    -------
    Verdict
    """
    deflection = np.asarray(deflection_m, dtype=float)
    largest = max(float(deflection.max()), -float(deflection.min())) if deflection.size else 0.0  # max |D|, without a copy
    if not np.isfinite(largest):  # a sample that is not finite (the run ended at it): the largest of the finite ones
        finite = np.abs(deflection[np.isfinite(deflection)])
        largest = float(finite.max()) if finite.size else 0.0
    left = largest > calibrated_deflection_m
    negative = bool(np.isfinite(negative_stiffness_onset_m) and largest >= negative_stiffness_onset_m)
    flags = (largest * 1e3, left, negative)
    response = np.asarray(response, dtype=float)
    e = envelope(t_s, response, status, message, revolution_s, fit_revs, atol, name=response_name)
    if e.verdict == "solver_failed" and negative:
        return Verdict("unstable", e.growth_rate_per_s, *flags, f"blow-up after the elastomer entered negative stiffness ({message})", e.peaks)
    if e.window is None:
        return Verdict(e.verdict, e.growth_rate_per_s, *flags, e.reason, e.peaks)
    settled_response = float(np.nanmax(np.abs(response[e.window])))
    hub = response_name == "hub"
    settled = (float(np.nanmax(np.abs(deflection[e.window]))) * 1e3, math.nan if hub else math.degrees(settled_response),
               settled_response * 1e3 if hub else math.nan)
    if e.verdict != "stationary":
        return Verdict(e.verdict, e.growth_rate_per_s, *flags, e.reason, e.peaks, *settled)
    if settled[0] * 1e-3 <= linear_below_m:
        return Verdict("neutral", e.growth_rate_per_s, *flags, f"{e.reason}, within the law's linear regime (amplitude {settled[0]:.3g} mm)",
                       e.peaks, *settled)
    return Verdict("limit_cycle", e.growth_rate_per_s, *flags, f"{e.reason} and is stationary (within {STATIONARY_TOLERANCE:.0%}): a limit "
                   f"cycle of {settled[0]:.3g} mm, " + (f"{settled[2]:.3g} mm hub" if hub else f"{settled[1]:.3g} deg roll"), e.peaks, *settled)
