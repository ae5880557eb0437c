"""Runs judged on the hub's motion: the initial hub displacement, the response ``h`` and its decay floor.

The articulated rotor (on either support, :mod:`.articulated_system`) and the
bearingless rotor on the translating hub (``support = "hub_xy"``,
:mod:`.simulation`) start from the hub displaced, at rest, and are judged on

    h(t) = max(|x(t)|, |y(t)|)   (m),

the larger of the hub's displacements in x and y. The support's two
coordinates ``(s_1, s_2)`` (the last two of ``Y``) move the hub by
``(x, y) = hub_scale * (s_1, s_2)``: ``hub_scale`` is ``(1, 1)`` for the
articulated rotor's hub in metres, ``(L, L)`` for the bearingless rotor's hub
in ``x/L, y/L``, and ``(h, -h)`` for a fuselage pitching and rolling with the
hub at height ``h``.
"""

from dataclasses import asdict, dataclass

import numpy as np

from .bounds import Decay
from .constants import HUB_RANGE_MM
from .options import scalar


def disturbance_of(model) -> str:
    """The initial disturbance of ``model``'s runs: ``roll0_deg`` on the seed's configuration, else ``hub_x0_mm``.

    The bearingless rotor on the pitch/roll support is disturbed and judged by
    the fuselage's roll; the other configurations (the bearingless rotor on the
    translating hub, the articulated rotor on either support) by the hub's
    displacement.
    """
    return "roll0_deg" if (model.rotor, model.support) == ("bearingless", "pitch_roll") else "hub_x0_mm"


@dataclass(frozen=True)
class HubInitialCondition:
    """Where a run judged on the hub starts: the hub displaced (mm), at rest; the blades at rest.

    Attributes
    ----------
    hub_x0_mm, hub_y0_mm : float
        Initial hub displacement in x and y (mm), within ``HUB_RANGE_MM``.
    """

    hub_x0_mm: float = 0.0
    hub_y0_mm: float = 0.0

    def __post_init__(self):
        for name in ("hub_x0_mm", "hub_y0_mm"):
            value = scalar(name, getattr(self, name))
            HUB_RANGE_MM.check(name, value)
            object.__setattr__(self, name, value)

    def to_dict(self):
        """The fields as a JSON-ready dict."""
        return asdict(self)

    def state(self, blades, hub_scale=(1.0, 1.0)):
        """``(Y, Y')`` at ``tau = 0``: the support's coordinates that displace the hub so (module docstring), ``Y' = 0``."""
        q = np.zeros(blades + 2)
        q[blades:] = np.array([self.hub_x0_mm, self.hub_y0_mm]) * 1e-3 / np.asarray(hub_scale)
        return q, np.zeros(blades + 2)


def hub_signal(hub_m):
    """The response the verdict judges: ``h = max(|x|, |y|)`` (m) of the hub displacements ``hub_m`` (last axis ``x, y``)."""
    return np.max(np.abs(hub_m), axis=-1)


def hub_displacement_m(state, blades, hub_scale):
    """The hub's ``(x, y)`` (m) at each sample of ``state`` (rows ``Y, Y'``): its support coordinates times ``hub_scale``."""
    return state[:, blades : blades + 2] * np.asarray(hub_scale)


class HubDecay(Decay):
    """The hub's ``h`` (:func:`hub_signal`) below the verdict's floor over a whole window, as a terminal event (status 2)."""

    def __init__(self, blades, atol, hub_scale=(1.0, 1.0)):
        super().__init__(blades, atol)
        self.blades, self.hub_scale = blades, hub_scale

    def signal(self, samples):
        return hub_signal(hub_displacement_m(samples, self.blades, self.hub_scale))
