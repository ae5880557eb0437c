"""The articulated rotor in the time domain (``parameters.ArticulatedModel``), on the translating hub or the pitch/roll support.

The generated equations (``derive/articulated.py``) of the ``N`` rigid blades,
each on its lag hinge in its rotating frame, and of the support::

    Y = (zeta_0 .. zeta_{N-1}, s_1, s_2),   M(tau, Y) Y'' = F(tau, Y, Y'),

``zeta_k`` blade ``k``'s lag angle (rad) at azimuth ``psi_k = tau + 2 pi k/N``,
``(s_1, s_2)`` the hub's displacement ``(x, y)`` (m) on the translating hub,
or the fuselage's pitch and roll ``(theta_y, theta_x)`` (rad) on the pitch/roll
support, which move the hub by ``(x, y) = h (theta_y, -theta_x)``
(``ArticulatedSystem.hub_scale``: the hub's metres per unit of each support
coordinate), ``tau = Omega t``, the equations SI over ``Omega^2``, exact in
the lag angles (the hinge kinematics are not linearised). On either support
the run starts from, is bounded by and is judged on the hub's displacement. Blade ``k`` has its own lag spring
``s_k k_lag`` and damper ``d_k c_lag`` (``blade_stiffness_scale``,
``blade_damping_scale``): one damper inoperative gives a periodic system.
The lag dampers and the hub's springs and dampers are linear.

A run (:func:`run`) goes through the seed's stages (:mod:`.solver`,
:mod:`.forms`) with this configuration's pieces:

- the operating point :class:`ArticulatedSystem` (the packed ``p`` of
  ``articulated.time_parameters``);
- the initial condition :class:`HubInitialCondition`: the hub displaced by
  ``hub_x0_mm`` (and ``hub_y0_mm``), at rest, the blades at rest;
- the terminal events: a hub displacement past ``HUB_DIVERGENCE_MM`` in
  ``x`` or ``y`` or a lag angle past ``LAG_DIVERGENCE_DEG`` (status 1,
  :func:`hub_bounds`), and, when asked for, the hub below the verdict's floor
  over a whole window of the decay check (status 2, :class:`HubDecay`);
- the verdict (:func:`judge_hub`): :func:`.verdict.envelope` of the hub
  displacement's largest component, ``h(t) = max(|x|, |y|)`` (of a whirl in
  any direction, as of a motion along one axis, its peaks follow the
  envelope); a stationary envelope is ``neutral`` (no element of this rotor
  has an amplitude-dependent law that would make a limit cycle; its
  undamped neutral modes hold their amplitude);
- the result :class:`ArticulatedResult`.

The run options are the seed's (:class:`~.options.RunOptions`) but for its
elastomer and kinematics (``SEED_OPTIONS``, refused when not at their
defaults); ``fuselage = "locked"`` holds the hub (``x'' = y'' = 0``).
"""

import math
from dataclasses import asdict, dataclass, field
from functools import lru_cache

import numpy as np

from .. import articulated, contract, generated
from ..errors import ValidationError
from ..operating_point import rpm_to_rad_s
from ..parameters import ArticulatedModel
from .bounds import Bounds
from .constants import HUB_DIVERGENCE_MM, LAG_DIVERGENCE_DEG
from .forms import Equations
from .hub import HubDecay, HubInitialCondition, hub_displacement_m, hub_signal
from .options import RunOptions, check_rpm, scalar
from .result import Samples, json_ready, multiblade
from .solver import Solver, sample_times
from .verdict import envelope

#: Run options of the seed's elastomer and kinematics: an articulated run leaves them at their defaults.
SEED_OPTIONS = ("elastomer", "kinematics", "eps_m_s", "spring_order")

@dataclass(frozen=True, eq=False)
class ArticulatedSystem:
    """One operating point of the articulated rotor's time domain: the numbers behind ``p``.

    Attributes
    ----------
    rpm, Omega : float
        Rotor speed in rpm and rad/s.
    blades : int
        ``N``.
    p : numpy.ndarray
        The packed parameter vector of the generated functions (``articulated.time_parameters``).
    stiffness_scale, damping_scale : tuple of float
        The model's per-blade factors.
    support : str
        The model's support.
    hub_scale : tuple of float
        The hub's displacement (m) per unit of each support coordinate:
        ``(1, 1)`` on the translating hub, ``(h, -h)`` on the pitch/roll support.
    equations : forms.Equations
        The generated functions (the model's set, ``contract.articulated_time_function``).

    Compared and hashed by identity (:func:`articulated_system` caches one per operating point).
    """

    rpm: float
    Omega: float
    blades: int
    p: np.ndarray = field(repr=False)
    stiffness_scale: tuple
    damping_scale: tuple
    support: str
    hub_scale: tuple
    equations: Equations = field(repr=False)


def articulated_system(model: ArticulatedModel, rpm: float) -> ArticulatedSystem:
    """The operating point of ``model`` at ``rpm`` (see the module docstring).

    Parameters
    ----------
    model : ArticulatedModel
    rpm : float
        Rotor speed, within ``constants.RPM_RANGE``.

    Returns
    -------
    ArticulatedSystem
        Cached per ``(model, rpm)``.
    """
    rpm = float(check_rpm(scalar("rpm", rpm, hint="; a run is at one rotor speed (a sweep over speeds is stability_map's)")))
    check_model(model)
    return _system(model, rpm)


def check_model(model: ArticulatedModel) -> None:
    """``ValidationError`` unless ``model`` has the generated code's blade count."""
    generated.for_model(model).check_blades(model)


@lru_cache(maxsize=256)
def _system(model, rpm):
    equations = Equations.of(generated.for_model(model), lambda part: contract.articulated_time_function(part, model.support))
    hub_scale = (1.0, 1.0) if model.support == "hub_xy" else (model.hub_height_m, -model.hub_height_m)
    return ArticulatedSystem(rpm, float(rpm_to_rad_s(rpm)), model.blades, articulated.time_parameters(model, rpm),
                             model.blade_stiffness_scale, model.blade_damping_scale, model.support, hub_scale, equations)


def hub_bounds(system: ArticulatedSystem) -> Bounds:
    """The divergence bounds: each ``|zeta_k|`` within ``LAG_DIVERGENCE_DEG``, the hub's ``|x|`` and ``|y|`` within ``HUB_DIVERGENCE_MM``."""
    return Bounds(system.blades, np.radians(LAG_DIVERGENCE_DEG), HUB_DIVERGENCE_MM * 1e-3 / abs(system.hub_scale[0]))


@dataclass(frozen=True)
class ArticulatedVerdict:
    """The verdict of one articulated run.

    Attributes
    ----------
    verdict : str
        ``stable``, ``unstable``, ``neutral`` or ``solver_failed`` (``verdict.VERDICTS``).
    growth_rate_per_s : float
        ``sigma`` (1/s) of the envelope of ``h = max(|x|, |y|)``; NaN when
        too few peaks, or when the run stopped at a divergence bound.
    max_hub_mm, max_lag_deg : float
        Largest ``h`` (mm) and largest ``|zeta_k|`` over the blades (deg) over the run.
    reason : str
        Why this verdict.
    peaks : int
        Peaks of ``h`` in the fit.
    settled_hub_mm, settled_lag_deg : float
        Largest ``h`` and ``|zeta_k|`` over the fit window of a ``neutral`` run (NaN otherwise).
    """

    verdict: str
    growth_rate_per_s: float
    max_hub_mm: float
    max_lag_deg: float
    reason: str
    peaks: int = 0
    settled_hub_mm: float = float("nan")
    settled_lag_deg: float = float("nan")

    def to_dict(self):
        """The fields as a dict of Python values."""
        return asdict(self)


def _largest(values, rows=None):
    values = np.abs(values if rows is None else values[rows])
    finite = values[np.isfinite(values)]
    return float(finite.max()) if finite.size else 0.0


def judge_hub(t_s, hub_m, lag_rad, status, message, revolution_s, fit_revs=None, atol=1e-8) -> ArticulatedVerdict:
    """The :class:`ArticulatedVerdict` of a run's samples (module docstring).

    Parameters
    ----------
    t_s : array_like, shape (n_t,)
        Sample times (s), uniform.
    hub_m : array_like, shape (n_t, 2)
        Hub displacement ``x, y`` (m).
    lag_rad : array_like, shape (n_t, N)
        Lag angles (rad).
    status, message, revolution_s, fit_revs, atol
        As :func:`.verdict.judge`'s (``atol`` on the states: m and rad).

    Returns
    -------
    ArticulatedVerdict
    """
    hub = hub_signal(np.asarray(hub_m, dtype=float))
    lag = np.asarray(lag_rad, dtype=float)
    e = envelope(t_s, hub, status, message, revolution_s, fit_revs, atol, name="hub")
    largest = (_largest(hub) * 1e3, math.degrees(_largest(lag)))
    if e.window is None:
        return ArticulatedVerdict(e.verdict, e.growth_rate_per_s, *largest, e.reason, e.peaks)
    settled = (_largest(hub, e.window) * 1e3, math.degrees(_largest(lag, e.window)))
    if e.verdict == "stationary":
        return ArticulatedVerdict("neutral", e.growth_rate_per_s, *largest, f"{e.reason} and is stationary: a neutral oscillation "
                                  "(the rotor's elements are linear, none makes a limit cycle)", e.peaks, *settled)
    return ArticulatedVerdict(e.verdict, e.growth_rate_per_s, *largest, e.reason, e.peaks, *settled)


@dataclass(frozen=True)
class ArticulatedResult(Samples):
    """The response of one articulated run (as :class:`~.result.SimulationResult`, in this rotor's coordinates).

    Attributes
    ----------
    status, message, tau, nsteps, options
        As :class:`~.result.SimulationResult`'s.
    state : numpy.ndarray, shape (n_t, 2 (N + 2))
        ``Y = (zeta_0..zeta_{N-1}, x, y)`` (rad, m) then ``Y' = dY/dtau``.
    system : ArticulatedSystem
    verdict : ArticulatedVerdict
    initial : HubInitialCondition

    Derived: ``success``, ``t`` (s), ``y = state.T``, ``lag_deg`` ``(n_t, N)``,
    ``hub_mm`` ``(n_t, 2)``, ``lag_fixed_frame`` (:func:`~.result.multiblade`
    of the lag angles, deg), ``settings``.
    """

    status: int
    message: str
    tau: np.ndarray
    state: np.ndarray
    system: ArticulatedSystem
    verdict: ArticulatedVerdict
    nsteps: int
    options: RunOptions
    initial: HubInitialCondition

    @property
    def lag_deg(self):
        return np.degrees(self.state[:, : self.system.blades])

    @property
    def hub_mm(self):
        return hub_displacement_m(self.state, self.system.blades, self.system.hub_scale) * 1e3

    @property
    def lag_fixed_frame(self):
        """``(names, coordinates)`` of :func:`~.result.multiblade` of the lag angles (deg)."""
        return multiblade(self.lag_deg, self.tau)

    @property
    def settings(self):
        """The run's options and initial condition as one dict."""
        return {**self.options.to_dict(), **self.initial.to_dict()}

    def to_frame(self):
        """The time histories as a DataFrame indexed by time ``t_s`` (s).

        Columns: ``tau``; ``zeta_k_deg`` of each blade; ``x_mm``, ``y_mm``;
        the rates ``zeta_k_rate_deg_s``, ``x_rate_mm_s``, ``y_rate_mm_s``; the
        fixed-frame lag coordinates of :func:`~.result.multiblade` in degrees
        (``z_collective_deg``, ``z_cos_1_deg``, ...). ``to_frame().reset_index()``
        is the CSV that ``groundres simulate --out`` writes.
        """
        import pandas as pd

        N, Omega = self.system.blades, self.system.Omega
        rates = self.state[:, N + 2 :]
        columns = {"tau": self.tau}
        columns.update({f"zeta_{k}_deg": self.lag_deg[:, k] for k in range(N)})
        columns["x_mm"], columns["y_mm"] = self.hub_mm.T
        columns.update({f"zeta_{k}_rate_deg_s": np.degrees(rates[:, k] * Omega) for k in range(N)})
        columns["x_rate_mm_s"], columns["y_rate_mm_s"] = (hub_displacement_m(rates, N, self.system.hub_scale) * Omega * 1e3).T
        if self.system.support == "pitch_roll":
            columns["theta_y_deg"], columns["theta_x_deg"] = np.degrees(self.state[:, N : N + 2]).T
        names, fixed = self.lag_fixed_frame
        columns.update({f"{name}_deg": values for name, values in zip(names, fixed.T)})
        return pd.DataFrame(columns, index=pd.Index(self.t, name="t_s"))

    def summary(self):
        """A dict that is valid JSON (``None`` for an undefined number): configuration, operating point, options, status, verdict."""
        o, i = self.options, self.initial
        return json_ready({
            "rotor": "articulated", "support": self.system.support, "rpm": self.system.rpm, **i.to_dict(), "revs": o.revs, "solver": o.solver,
            "status": self.status, "message": self.message, "success": self.success, "nsteps": self.nsteps,
            **self.verdict.to_dict(), "options": o.to_dict(), "initial": i.to_dict(),
        })


def check_options(options: RunOptions) -> None:
    """``ValidationError`` unless the seed's elastomer and kinematics options (``SEED_OPTIONS``) are at their defaults.

    The articulated rotor's lag dampers are linear and its hinge kinematics
    exact: those options do not apply to it.
    """
    default = RunOptions()
    for name in SEED_OPTIONS:
        if getattr(options, name) != getattr(default, name):
            refuse(name)


def refuse(name: str) -> None:
    """Raise the ``ValidationError`` of an option of the seed's elastomer or kinematics given for the articulated rotor."""
    raise ValidationError(
        f"{name} is an option of the bearingless rotor's elastomer and kinematics; the model is rotor = articulated, whose lag "
        "dampers are linear and whose hinge kinematics are exact: leave it out", parameter=name,
    )


def run(model: ArticulatedModel, rpm: float, initial: HubInitialCondition, options: RunOptions) -> ArticulatedResult:
    """:func:`~.simulation.simulate` of an ``ArticulatedModel`` on a speed and validated ``initial`` and ``options``."""
    from .simulation import _resolved

    check_options(options)
    system = articulated_system(model, rpm)
    q, qd = initial.state(system.blades, system.hub_scale)
    options = _resolved(options)
    bounds = hub_bounds(system)
    decay = HubDecay(system.blades, options.atol, system.hub_scale) if options.stop_when_decayed else None
    solution = Solver(system, options, bounds, decay).solve(q, qd)
    N = system.blades
    tau = sample_times(options.samples, options.points_per_rev, solution.state.shape[0])
    hub_m = hub_displacement_m(solution.state, N, system.hub_scale)
    verdict = judge_hub(tau / system.Omega, hub_m, solution.state[:, :N], solution.status, solution.message,
                        2 * np.pi / system.Omega, options.fit_revs, options.atol)
    return ArticulatedResult(solution.status, solution.message, tau, solution.state, system, verdict, solution.nsteps, options, initial)


def simulate_hub(model: ArticulatedModel, rpm, seed_only: dict, hub: dict, options: RunOptions | None,
                 initial: HubInitialCondition | None, option_fields: dict) -> ArticulatedResult:
    """The articulated branch of :func:`~.simulation.simulate`: its arguments given, checked for this configuration.

    Parameters
    ----------
    model : ArticulatedModel
    rpm : float
    seed_only : dict
        The arguments of the seed's initial condition and elastomer given (refused, naming the first).
    hub : dict
        ``hub_x0_mm``, ``hub_y0_mm`` given.
    options : RunOptions or None
    initial : HubInitialCondition or None
    option_fields : dict
        Further run options given.
    """
    from .simulation import checked

    check_model(model)
    for name in seed_only:
        if name in SEED_OPTIONS:
            refuse(name)
        raise ValidationError(f"{name} is an initial condition of the bearingless rotor; the model is rotor = articulated: give "
                              "hub_x0_mm (and hub_y0_mm), the initial hub displacement in mm", parameter=name)
    options = checked("options", options, RunOptions, RunOptions()).replace(**option_fields)
    initial = checked("initial", initial, HubInitialCondition, HubInitialCondition())
    initial = HubInitialCondition(**{**initial.to_dict(), **hub}) if hub else initial
    return run(model, rpm, initial, options)
