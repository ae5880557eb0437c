"""One nonlinear time-domain run from an initial disturbance: :func:`simulate`.

The stages, each in its module: the operating point (:mod:`.system`), the
forms of the equations (:mod:`.forms`), the solver with its terminal events
and step budget (:mod:`.solver`, :mod:`.bounds`), the verdict
(:mod:`.verdict`) and the result (:mod:`.result`). This module is the door:
it checks the inputs once, builds the options, and runs the stages.
"""

from collections.abc import Sequence
from functools import lru_cache

import numpy as np

from .. import generated
from ..errors import ValidationError
from ..parameters import ArticulatedModel, BearinglessHubModel, Model, time_domain_model
from .bounds import Decay, DivergenceBounds, negative_stiffness_onset_m
from .hub import HubDecay, HubInitialCondition
from .options import InitialCondition, RunOptions
from .result import SimulationResult
from .solver import Solver, sample_times
from .system import system_at
from .verdict import judge


_DEFAULT_OPTIONS = RunOptions()
_AT_REST = InitialCondition()


@lru_cache(maxsize=64)
def _named(options, default_backend):
    return options.replace(backend=default_backend)


def _resolved(options):
    """``options`` with the default backend named (what the result records)."""
    return options if options.backend is not None else _named(options, generated.backend())


def _given(**values):
    return {k: v for k, v in values.items() if v is not None}


def _replaced(options, changes):
    """``options.replace(**changes)``, validated once per set of values (the runs of a sweep repeat them)."""
    try:
        return _replaced_once(options, tuple((name, type(value), value) for name, value in changes.items()))
    except TypeError:  # an unhashable value: validated (and refused) without the cache
        return options.replace(**changes)


@lru_cache(maxsize=64)
def _replaced_once(options, changes):
    return options.replace(**{name: value for name, _, value in changes})


def checked(name, value, kind, default=None):
    """``value`` if it is a ``kind``, ``default`` if it is ``None``; else a ``ValidationError`` naming ``name``."""
    if value is None:
        return default
    if not isinstance(value, kind):
        names = " or ".join(k.__name__ for k in kind) if isinstance(kind, tuple) else kind.__name__
        raise ValidationError(f"{name} must be a {names}, got {type(value).__name__}", parameter=name)
    return value


def simulate(
    model: Model | None = None,
    rpm: float | None = None,
    roll0_deg: float | None = None,
    pitch0_deg: float | None = None,
    revs: float | None = None,
    elastomer: str | None = None,
    kinematics: str | None = None,
    *,
    rtol: float | None = None,
    atol: float | None = None,
    eps_m_s: float | None = None,
    solver: str | None = None,
    backend: str | None = None,
    fuselage: str | None = None,
    stop_when_decayed: bool | None = None,
    lag0: Sequence[float] | None = None,
    lag_rate0: Sequence[float] | None = None,
    hub_x0_mm: float | None = None,
    hub_y0_mm: float | None = None,
    options: RunOptions | None = None,
    initial: InitialCondition | None = None,
) -> SimulationResult:
    """Integrate the nonlinear rotor/fuselage from an initial disturbance (spec section 4).

    Each blade is in its own rotating frame, with the elastomer law of
    ``elastomer`` on its deflection ``D_k = L Psi_1 z_k``; the fuselage pitches
    and rolls on its landing gear. Elastomer laws: ``"nonlinear"``, the full law
    of spec section 1 with ``sgn(Ddot)`` regularised as ``tanh(Ddot/eps)``
    (``eps = eps_m_s``) and the hysteretic element's ``omega`` the blade's first
    rotating lag frequency at the simulated speed (of the ``K1`` mode);
    ``"linear"``, the equivalent elements ``K_eq = K'(X)``, ``C_eq = K''(X)/omega_e``
    at the model's reference amplitude ``X``, with the blade mode at ``K_eq``
    exactly as the eigenanalysis computes it.

    A ``BearinglessHubModel`` (the bearingless rotor on the translating hub)
    is run from the hub displaced by ``hub_x0_mm`` (and ``hub_y0_mm``), at
    rest, bounded by and judged on the hub's motion (:mod:`.hub`); the laws
    and options are the seed's, ``roll0_deg``, ``pitch0_deg``, ``lag0`` and
    ``lag_rate0`` are refused for it. An ``ArticulatedModel`` (the articulated
    rotor, on either support) is run by :mod:`.articulated_system`: its
    rotating-frame equations, exact in the lag angles, from the hub displaced
    likewise, the verdict on the hub's motion; the arguments of the seed's
    initial condition and elastomer (``roll0_deg``, ``pitch0_deg``, ``lag0``,
    ``lag_rate0``, ``elastomer``, ``kinematics``, ``eps_m_s``) are refused for
    it, as ``hub_x0_mm`` and ``hub_y0_mm`` are for a ``Model``.

    Parameters
    ----------
    model : Model, BearinglessHubModel or ArticulatedModel, optional
        Used as given (its support damping included). Default:
        :func:`~groundres.runtime.parameters.time_domain_model`, the spec's
        baseline with the landing-gear damping of spec section 4
        (``zeta_roll = 0.082``, ``zeta_pitch = 0.0529``), the model the
        command line starts from too.
    rpm : float
        Rotor speed, one number within ``constants.RPM_RANGE`` (10 to 10000).
    roll0_deg, pitch0_deg : float, optional
        Initial fuselage roll and pitch (degrees, below 30 in magnitude; rates
        zero). Default: those of ``initial`` (zero).
    revs, elastomer, kinematics, rtol, atol, eps_m_s, solver, backend, fuselage, stop_when_decayed : optional
        Fields of :class:`~.options.RunOptions`; each given one replaces that
        of ``options``. Defaults: 100 revolutions, ``"nonlinear"`` law and
        kinematics, ``rtol = 1e-6``, ``atol = 1e-8``, ``eps_m_s = 5e-5``,
        ``"idas"``, the default backend, ``"free"`` fuselage, not stopped when decayed.
    lag0, lag_rate0 : sequence of float, optional
        Initial ``z_k`` and ``dz_k/dtau`` of the ``N`` blades (fields of
        :class:`~.options.InitialCondition`).
    hub_x0_mm, hub_y0_mm : float, optional
        Initial hub displacement of a ``BearinglessHubModel`` or an ``ArticulatedModel`` (mm, within
        ``constants.HUB_RANGE_MM``; at rest, blades at rest). Default: those
        of ``initial`` (zero).
    options : RunOptions, optional
        All the options of the run (also ``spring_order``, ``points_per_rev``,
        ``chunk_revs``, ``max_num_steps``, ``max_steps_per_rev``, ``fit_revs``).
    initial : InitialCondition or hub.HubInitialCondition, optional
        The initial condition (the second for a model judged on the hub).

    Returns
    -------
    SimulationResult or articulated_system.ArticulatedResult
        (The first for a ``Model`` or a ``BearinglessHubModel``.)
        Status, samples, verdict and the options used. A divergence, a
        solver failure or a spent step budget is a status, not an exception.

    Raises
    ------
    ValidationError
        On bad input only, naming the parameter and its allowed range.
    KeyboardInterrupt
        On Ctrl-C, promptly.
    """
    model = checked("model", model, (Model, BearinglessHubModel, ArticulatedModel)) or time_domain_model()
    if rpm is None:
        raise ValidationError("rpm (the rotor speed) is required", parameter="rpm")
    hub = _given(hub_x0_mm=hub_x0_mm, hub_y0_mm=hub_y0_mm)
    if isinstance(model, ArticulatedModel):
        from .articulated_system import simulate_hub

        seed_only = _given(roll0_deg=roll0_deg, pitch0_deg=pitch0_deg, lag0=lag0, lag_rate0=lag_rate0, elastomer=elastomer,
                           kinematics=kinematics, eps_m_s=eps_m_s)
        return simulate_hub(model, rpm, seed_only, hub, options, initial, _given(
            revs=revs, rtol=rtol, atol=atol, solver=solver, backend=backend, fuselage=fuselage, stop_when_decayed=stop_when_decayed))
    options = _replaced(checked("options", options, RunOptions, _DEFAULT_OPTIONS), _given(
        revs=revs, elastomer=elastomer, kinematics=kinematics, rtol=rtol, atol=atol, eps_m_s=eps_m_s, solver=solver,
        backend=backend, fuselage=fuselage, stop_when_decayed=stop_when_decayed,
    ))
    fuselage_given = _given(roll0_deg=roll0_deg, pitch0_deg=pitch0_deg, lag0=lag0, lag_rate0=lag_rate0)
    if model.support == "hub_xy":
        if fuselage_given:
            name = next(iter(fuselage_given))
            raise ValidationError(f"{name} is an initial condition of the pitch/roll support; the model is rotor = bearingless "
                                  "with support = hub_xy: give hub_x0_mm (and hub_y0_mm), the initial hub displacement in mm",
                                  parameter=name)
        initial = checked("initial", initial, HubInitialCondition, HubInitialCondition())
        return run(model, rpm, HubInitialCondition(**{**initial.to_dict(), **hub}) if hub else initial, options)
    if hub:
        raise ValidationError(f"{next(iter(hub))} is an initial hub displacement of the translating hub or the articulated rotor; "
                              "the model is rotor = bearingless with support = pitch_roll: give roll0_deg (and pitch0_deg)",
                              parameter=next(iter(hub)))
    initial = checked("initial", initial, InitialCondition, _AT_REST).replace(**fuselage_given)
    return run(model, rpm, initial, options)


@lru_cache(maxsize=256)
def _system(model, rpm, options):
    """:func:`.system.system_at`, kept per model, speed and options: the cells of a map at one speed share it."""
    return system_at(model, rpm, options)


@lru_cache(maxsize=256)
def _bounds(system, backend):
    """The :class:`~.bounds.DivergenceBounds` of an operating point (they hold no state of a run), kept like it."""
    return DivergenceBounds(system, backend)


def _linear_below_m(system, options):
    """Elastomer amplitude (m) up to which the run's law is linear (``verdict.judge``).

    The linear law: ``inf``. The nonlinear law: ``eps/omega_e``, the amplitude
    whose peak rate at the blade's lag frequency ``omega_e = omega1 Omega``
    is the Coulomb element's width (the largest over the blades).
    """
    if system.elastomer == "linear":
        return np.inf
    return float(np.max(options.eps_m_s / (system.omega1 * system.Omega)))


def _onset_m(model, system):
    """Deflection (m) where the run's law enters negative static stiffness (``verdict.judge``'s flag).

    The linear law: ``inf``, its spring ``K_eq D`` is linear and never turns
    negative. The nonlinear law: :func:`~.bounds.negative_stiffness_onset_m`
    of the model's law and extrapolation.
    """
    return np.inf if system.elastomer == "linear" else negative_stiffness_onset_m(model)


def run(model: Model | BearinglessHubModel, rpm: float, initial: InitialCondition | HubInitialCondition,
        options: RunOptions) -> SimulationResult:
    """:func:`simulate` on a bearingless rotor's model, a speed and validated ``initial`` and ``options`` (the map's cells call this).

    The response judged, its decay floor and the tolerance on it: the roll
    (rad, ``atol``) on the pitch/roll support; on the translating hub the
    hub's ``h`` (m, ``atol L``: the hub's coordinates are ``x/L, y/L``).
    """
    system = _system(model, rpm, options) if type(rpm) is float else system_at(model, rpm, options)
    options = _resolved(options)
    N = system.blades
    on_hub = system.support == "hub_xy"
    atol = options.atol * system.length if on_hub else options.atol
    if on_hub:
        q, qd = initial.state(N, system.hub_scale)
        decay = HubDecay(N, atol, system.hub_scale)
    else:
        q, qd = initial.state(N)
        decay = Decay(N, atol)
    bounds = _bounds(system, options.backend)
    solution = Solver(system, options, bounds, decay if options.stop_when_decayed else None).solve(q, qd)
    onset = _onset_m(model, system)
    tau = sample_times(options.samples, options.points_per_rev, solution.state.shape[0])
    verdict = judge(
        t_s=tau / system.Omega,
        response=decay.signal(solution.state),
        deflection_m=system.deflection_m(solution.state[:, :N]),
        status=solution.status,
        message=solution.message,
        negative_stiffness_onset_m=onset,
        revolution_s=2 * np.pi / system.Omega,
        fit_revs=options.fit_revs,
        atol=atol,
        calibrated_deflection_m=model.calibrated_deflection_m,
        linear_below_m=_linear_below_m(system, options),
        response_name="hub" if on_hub else "roll",
    )
    return SimulationResult(
        solution.status, solution.message, tau, solution.state, system, verdict, solution.nsteps, options, initial,
        bounds.escape_m, onset,
    )
