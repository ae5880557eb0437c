"""Where a run stops: the divergence bounds and the decay floor (terminal events), and the law's physical range.

Terminal events, checked by the solver on the samples it produces:

- :class:`DivergenceBounds` (status 1), at every sample: an elastomer
  deflection ``|D_k| = |L Psi_1 z_k|`` past ``DIVERGENCE_FACTOR`` times the
  escape deflection (:func:`escape_deflection_m`; ``LINEAR_DEFLECTION_BOUND_M``
  when there is none, as with the linear law), a fuselage angle past
  ``DIVERGENCE_ANGLE_DEG`` (on the translating hub: a hub displacement in x
  or y past ``HUB_DIVERGENCE_MM``), or a sample that is not finite. The run keeps the
  samples up to and including the first one past a bound.
- :class:`Decay` (status 2), at the end of each window of ``solver.chunks``
  (1, 2, 4, ... revolutions), when asked for (``stop_when_decayed``): the roll
  has stayed below the verdict's floor (``verdict.floor``) over the whole window; such a run is stable whatever
  follows (on the translating hub, the hub's ``h``: ``hub.HubDecay``).

The law's physical range: :func:`negative_stiffness_onset_m`, where the
static force of the elastomer law (the model's extrapolation beyond its
calibrated deflection) changes sign (the verdict's
``negative_stiffness_reached`` flag); none with the tangent law. The escape
deflection follows the generated equations of the model's law as well: with
the tangent law the blade's restoring force does not vanish (``inf``), and the
deflection bound is ``LINEAR_DEFLECTION_BOUND_M``.
"""

from functools import lru_cache

import numpy as np

from ..evaluate import evaluate_mapped
from ..elastomer import negative_stiffness_onset
from ..parameters import Model
from .constants import (DECAYED, DIVERGED, DIVERGENCE_ANGLE_DEG, DIVERGENCE_FACTOR, HUB_DIVERGENCE_MM, LINEAR_DEFLECTION_BOUND_M,
                        STATUS_MESSAGES)
from .system import TimeDomainSystem
from .verdict import floor_of


#: Deflection steps of the escape scan evaluated at once (5 mm of 10 um steps): most rotors escape within the first block.
ESCAPE_BLOCK = 500


@lru_cache(maxsize=16)
def _negative_stiffness_onset(params, extrapolation, calibrated_deflection_m):
    """Onset (m) of negative static stiffness of the law with ``params`` and its extrapolation (generated ``elastomer_force[_tangent]``)."""
    K1, K3, K5, K7, F, h1 = params
    law = Model(K1=K1, K3=K3, K5=K5, K7=K7, F=F, h1=h1, extrapolation=extrapolation, calibrated_deflection_m=calibrated_deflection_m)
    return float(negative_stiffness_onset(law))


def negative_stiffness_onset_m(model: Model) -> float:
    """Smallest deflection (m) where the law's static force ``f(x, 0)`` changes sign.

    ``runtime.elastomer.negative_stiffness_onset`` on the generated law of
    ``model.extrapolation`` beyond ``model.calibrated_deflection_m`` at
    ``xdot = 0``, cached per law.

    Parameters
    ----------
    model : groundres.runtime.parameters.Model

    Returns
    -------
    float
        The onset in m (2.61e-3 for the spec's polynomial law), ``inf`` if none
        (the tangent law, whose slope beyond ``x_c`` is positive).
    """
    return _negative_stiffness_onset(model.elastomer_params, model.extrapolation, model.calibrated_deflection_m)


def escape_deflection_m(system: TimeDomainSystem, backend: str | None = None, search_m: float = 0.05) -> float:
    """Smallest elastomer deflection (m) where a blade's static restoring force vanishes.

    The restoring force of blade ``k`` held at ``z`` (all rates and the other
    coordinates zero, ``tau = 0``) is ``-F_k`` of the generated forcing: the
    blade's structure plus its elastomer spring (and, with the nonlinear
    kinematics, the foreshortening). Past the first sign change the blade
    escapes (the top of its potential barrier): the run has diverged.
    Scanned on 10 um steps of ``D = L Psi1_k z`` up to ``search_m``, for every
    blade, ``ESCAPE_BLOCK`` steps at a time from the smallest, up to the first
    block with a change (the same first step as one scan of the whole range,
    at a tenth of the work of the usual 4 mm); the least of the blades'
    (identical blades: blade 0's).

    Parameters
    ----------
    system : TimeDomainSystem
    backend : {None, "c", "casadi"}
    search_m : float
        Largest deflection scanned (m).

    Returns
    -------
    float
        The escape deflection in m (about 3.7-4.3 mm over 250-700 rpm for the
        default rotor), ``inf`` if none below ``search_m``.
    """
    n = system.blades + 2
    D = np.arange(1, int(search_m * 1e5) + 1) * 1e-5
    forcing = system.code.load(system.function("forcing"), backend)
    escape = np.inf
    identical = len(set(system.stiffness_scale)) == 1
    for k in range(1 if identical else system.blades):
        for block in range(0, D.size, ESCAPE_BLOCK):
            d = D[block : block + ESCAPE_BLOCK]
            q = np.zeros((d.size, n))
            q[:, k] = d / (system.length * abs(system.Psi1[k]))
            (F,) = evaluate_mapped(forcing, 0.0, q, np.zeros(n), system.p)
            change = np.flatnonzero(-F[:, k] <= 0)
            if change.size:
                escape = min(escape, float(d[change[0]]))
                break
    return escape


@lru_cache(maxsize=256)
def _escape(system, backend):
    return escape_deflection_m(system, backend)


class Bounds:
    """Bounds on each blade coordinate ``|Y_k|`` and on each support coordinate, as a terminal event (status 1).

    Parameters
    ----------
    blades : int
        ``N``: ``Y`` is the blades' ``N`` coordinates, then the support's two.
    blade_bound : float or array_like of shape (N,)
        The bound on each ``|Y_k|``, ``k < N``.
    support_bound : float
        The bound on each support coordinate.
    """

    status = DIVERGED

    def __init__(self, blades, blade_bound, support_bound):
        self.blades = blades
        self._z = blade_bound
        self._angle = support_bound
        # |state| times these is at most 1 within the bounds and finite; the rates weigh next to nothing
        # (tiny x inf is inf, NaN stays NaN), so that one product and one maximum check everything at once
        n = blades + 2
        self._scale = np.r_[np.broadcast_to(1 / np.asarray(blade_bound), blades), np.full(2, 1 / support_bound), np.full(n, 1e-300)]
        self._inside = float(min(np.min(blade_bound), support_bound))  # every |state| below this is within every bound

    def first(self, samples):
        """Index of the first of ``samples`` (``(n, 2 (N + 2))``) past a bound or not finite; ``None`` if none."""
        if max(samples.max(), -samples.min()) <= self._inside:  # NaN (both, if any sample is NaN) is not
            return None  # the usual case, in two passes without temporaries
        if np.max(np.abs(samples) * self._scale) <= 1.0:
            return None
        N = self.blades
        lag, angles = np.abs(samples[:, :N]), np.abs(samples[:, N : N + 2])
        bad = np.flatnonzero(~np.isfinite(samples).all(axis=1) | (lag > self._z).any(axis=1) | (angles.max(axis=1) > self._angle))
        return int(bad[0]) if bad.size else None  # (a rate above 1e300 alone is within the bounds)

    @staticmethod
    def message(tau):
        return f"{STATUS_MESSAGES[DIVERGED]} (tau = {tau:.6g}, {tau / (2 * np.pi):.4g} revs)"


class DivergenceBounds(Bounds):
    """The divergence bounds of one operating point of the seed (module docstring), as a terminal event (status 1)."""

    def __init__(self, system, backend=None):
        self.escape_m = _escape(system, backend)
        self.deflection_m = DIVERGENCE_FACTOR * self.escape_m if np.isfinite(self.escape_m) else LINEAR_DEFLECTION_BOUND_M
        z = self.deflection_m / abs(system.deflection_m(np.ones(system.blades)))  # the deflection bound on each |z_k|
        support = HUB_DIVERGENCE_MM * 1e-3 / system.length if system.support == "hub_xy" else np.radians(DIVERGENCE_ANGLE_DEG)
        super().__init__(system.blades, z, support)


class Decay:
    """The roll below the verdict's floor over a whole window, as a terminal event (status 2)."""

    status = DECAYED
    message = STATUS_MESSAGES[DECAYED]

    def __init__(self, blades, atol):
        self.roll = blades + 1
        self.atol = atol
        self._seen, self._largest = 0, 0.0  # rows of the record looked at, and their largest |roll|

    def signal(self, samples):
        """The response the verdict judges, at ``samples``: the roll (a configuration's subclass names its own)."""
        return samples[:, self.roll]

    def reached(self, samples, window):
        """Whether the roll of ``samples`` (the whole record so far) has stayed below the floor over its last ``window``.

        ``verdict.decayed`` of the record, with its largest roll kept from one
        call to the next (the record only grows), so that each call reads the
        new samples only.
        """
        roll = self.signal(samples)
        new = roll[self._seen :]
        self._seen = roll.size
        recent = np.max(np.abs(roll[-window:])) if window else 0.0
        self._largest = max(self._largest, np.max(np.abs(new)) if new.size else 0.0)
        return roll.size > window and recent < floor_of(self._largest, self.atol)
