"""The result of one time-domain run, its checks and its transforms.

- :class:`SimulationResult`: status, message and samples in the manner of
  SciPy's ``OdeResult``, the verdict, the options it was run with, and the
  time histories as a DataFrame (:meth:`SimulationResult.to_frame`).
- :func:`multiblade`: the blade histories in the fixed frame. With blade
  ``k`` at azimuth ``psi_k = tau + 2 pi k/N`` (``derive/rotor_fuselage.azimuth``),
  ``z_k = z_0 + sum_m (z_cm cos(m psi_k) + z_sm sin(m psi_k)) [+ z_d (-1)^k]``
  (``m = 1 .. (N - 1) // 2``, ``z_d`` for even ``N``), inverted exactly:
  ``z_0 = (1/N) sum_k z_k``, ``z_cm = (2/N) sum_k z_k cos(m psi_k)``,
  ``z_sm = (2/N) sum_k z_k sin(m psi_k)``, ``z_d = (1/N) sum_k (-1)^k z_k``.
- :func:`jacobi_integral`: the energy check.
"""

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..evaluate import evaluate_mapped
from .hub import HubInitialCondition, hub_displacement_m
from .options import InitialCondition, RunOptions
from .system import TimeDomainSystem
from .verdict import Verdict


def multiblade(lag: ArrayLike, tau: ArrayLike) -> tuple[list[str], np.ndarray]:
    """Fixed-frame multiblade coordinates of the blade histories (see the module docstring).

    Parameters
    ----------
    lag : array_like, shape (n_t, N)
        ``z_k`` of the ``N`` blades.
    tau : array_like, shape (n_t,)
        ``Omega t`` at the samples.

    Returns
    -------
    names : list of str
        ``z_collective``, ``z_cos_1``, ``z_sin_1``, ..., and ``z_differential`` for even ``N``.
    coordinates : numpy.ndarray, shape (n_t, N)
        In the order of ``names``.
    """
    lag = np.asarray(lag, dtype=float)
    N = lag.shape[1]
    psi = np.asarray(tau, dtype=float)[:, None] + 2 * np.pi * np.arange(N)[None, :] / N
    names, columns = ["z_collective"], [lag.mean(axis=1)]
    for m in range(1, (N - 1) // 2 + 1):
        names += [f"z_cos_{m}", f"z_sin_{m}"]
        columns += [2 / N * np.sum(lag * np.cos(m * psi), axis=1), 2 / N * np.sum(lag * np.sin(m * psi), axis=1)]
    if N % 2 == 0:
        names.append("z_differential")
        columns.append(lag @ (-1.0) ** np.arange(N) / N)
    return names, np.column_stack(columns)


def json_ready(value):
    """``value`` with NumPy types as Python ones and NaN or infinity as ``None`` (valid JSON), recursively."""
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value


class Samples:
    """What every run's result derives from its ``status``, ``tau``, ``state`` and ``system``: ``success``, ``t`` (s), ``y``."""

    @property
    def success(self):
        return self.status >= 0

    @property
    def t(self):
        return self.tau / self.system.Omega

    @property
    def y(self):
        return self.state.T


@dataclass(frozen=True)
class SimulationResult(Samples):
    """The response of one run.

    Attributes
    ----------
    status : int
        0 reached the end; 1 stopped at a divergence bound; 2 stopped early
        after decaying below the floor (``stop_when_decayed``); -1 the solver
        failed; -2 the step budget ran out (the samples before are kept).
    message : str
        What happened, with the solver's own message on failure.
    tau : numpy.ndarray, shape (n_t,)
        Nondimensional sample times ``Omega t``, from 0.
    state : numpy.ndarray, shape (n_t, 2 (N + 2))
        ``Y = (z_0..z_{N-1}, theta_y, theta_x)`` (nondimensional, rad; on
        the translating hub ``(z_0..z_{N-1}, x/L, y/L)``) then
        ``Y' = dY/dtau``, one row per sample.
    system : TimeDomainSystem
        The operating point (``p``).
    verdict : Verdict
        Stable, unstable, limit cycle or solver failure, the growth rate and
        the elastomer flags.
    nsteps : int
        Solver steps taken (failed attempts included).
    options : RunOptions
        The options of the run (``backend`` resolved).
    initial : InitialCondition or hub.HubInitialCondition
        Where it started (the second on the translating hub).
    escape_deflection_m, negative_stiffness_onset_m : float
        The divergence bound's escape deflection and the run's law's onset of
        negative stiffness (m; ``inf`` if none: the tangent extrapolation, the linear law).

    Derived: ``success`` (``status >= 0``); ``t`` the sample times in s and
    ``y = state.T`` (SciPy's ``OdeResult`` layout, ``(n_states, n_t)``);
    ``lag`` ``(n_t, N)``, ``deflection_mm`` (``D_k = L Psi_1 z_k`` in mm),
    ``pitch_deg``, ``roll_deg`` (the pitch/roll support's), ``hub_mm`` (the
    hub's ``x, y`` in mm on either support), ``lag_fixed_frame``
    (:func:`multiblade`), ``settings`` (the options and the initial condition
    as one dict).
    """

    status: int
    message: str
    tau: np.ndarray
    state: np.ndarray
    system: TimeDomainSystem
    verdict: Verdict
    nsteps: int
    options: RunOptions
    initial: InitialCondition | HubInitialCondition
    escape_deflection_m: float
    negative_stiffness_onset_m: float

    @property
    def lag(self):
        return self.state[:, : self.system.blades]

    @property
    def deflection_mm(self):
        return self.system.deflection_m(self.lag) * 1e3

    @property
    def pitch_deg(self):
        return np.degrees(self._fuselage_angles()[:, 0])

    @property
    def roll_deg(self):
        return np.degrees(self._fuselage_angles()[:, 1])

    def _fuselage_angles(self):
        """``(theta_y, theta_x)`` (rad) at each sample; ``AttributeError`` on the translating hub, which has none."""
        if self.system.support == "hub_xy":
            raise AttributeError("a run on the translating hub has no fuselage pitch or roll: its support's motion is hub_mm")
        return self.state[:, self.system.blades : self.system.blades + 2]

    @property
    def hub_mm(self):
        return hub_displacement_m(self.state, self.system.blades, self.system.hub_scale) * 1e3

    @property
    def lag_fixed_frame(self):
        """``(names, coordinates)`` of :func:`multiblade` for this run."""
        return multiblade(self.lag, self.tau)

    @property
    def settings(self):
        """The run's options and initial condition as one dict (with the escape deflection in mm)."""
        return {**self.options.to_dict(), **self.initial.to_dict(), "escape_deflection_mm": self.escape_deflection_m * 1e3}

    def to_frame(self):
        """The time histories as a DataFrame indexed by time ``t_s`` (s).

        Columns: ``tau``; ``z_k`` and ``deflection_k_mm`` of each blade;
        ``pitch_deg``, ``roll_deg``; the rates ``z_k_rate`` (``dz_k/dtau``),
        ``pitch_rate_deg_s``, ``roll_rate_deg_s``; the fixed-frame lag
        coordinates of :func:`multiblade`. On the translating hub ``x_mm``,
        ``y_mm`` and ``x_rate_mm_s``, ``y_rate_mm_s`` in place of the angles
        and their rates. ``to_frame().reset_index()`` is the CSV that
        ``groundres simulate --out`` writes.
        """
        import pandas as pd

        N = self.system.blades
        rates = self.state[:, N + 2 :]
        columns = {"tau": self.tau}
        columns.update({f"z_{k}": self.lag[:, k] for k in range(N)})
        columns.update({f"deflection_{k}_mm": self.deflection_mm[:, k] for k in range(N)})
        on_hub = self.system.support == "hub_xy"
        if on_hub:
            columns["x_mm"], columns["y_mm"] = self.hub_mm.T
        else:
            columns["pitch_deg"], columns["roll_deg"] = self.pitch_deg, self.roll_deg
        columns.update({f"z_{k}_rate": rates[:, k] for k in range(N)})
        if on_hub:
            columns["x_rate_mm_s"], columns["y_rate_mm_s"] = (hub_displacement_m(rates, N, self.system.hub_scale)
                                                              * self.system.Omega * 1e3).T
        else:
            columns["pitch_rate_deg_s"] = np.degrees(rates[:, N] * self.system.Omega)
            columns["roll_rate_deg_s"] = np.degrees(rates[:, N + 1] * self.system.Omega)
        names, fixed = self.lag_fixed_frame
        columns.update(dict(zip(names, fixed.T)))
        return pd.DataFrame(columns, index=pd.Index(self.t, name="t_s"))

    def summary(self):
        """A dict that is valid JSON (``None`` for an undefined number): operating point, options, status, verdict."""
        o, i = self.options, self.initial
        return json_ready({
            "rpm": self.system.rpm, "elastomer": o.elastomer, "kinematics": o.kinematics,
            **(i.to_dict() if self.system.support == "hub_xy" else {"roll0_deg": i.roll0_deg, "pitch0_deg": i.pitch0_deg}),
            "revs": o.revs, "solver": o.solver, "eps_m_s": o.eps_m_s,
            "status": self.status, "message": self.message, "success": self.success, "nsteps": self.nsteps,
            **self.verdict.to_dict(),
            "escape_deflection_mm": self.escape_deflection_m * 1e3,
            "negative_stiffness_onset_mm": self.negative_stiffness_onset_m * 1e3,
            "options": o.to_dict(), "initial": i.to_dict(),
        })


def jacobi_integral(result: SimulationResult, backend: str | None = None) -> np.ndarray:
    """The generated Jacobi integral along ``result``, less its value at rest (nondimensional energy).

    ``h = sum q' dL/dq' - L`` (``L = T - V``, energies over ``m Omega^2 L^3``);
    at rest ``h = -T0``, minus the kinetic energy of the undeflected blades'
    rotation, which is subtracted so that what is left is the energy of the
    motion: with the fuselage locked (hub fixed) it is the blades' energy in
    the rotating frame, constant without damping.

    Parameters
    ----------
    result : SimulationResult
    backend : {None, "c", "casadi"}

    Returns
    -------
    numpy.ndarray, shape (n_t,)
    """
    system = result.system
    n = system.blades + 2
    h = system.code.load(system.function("energy"), backend)
    tau = np.mod(result.tau, 2 * np.pi)
    (values,) = evaluate_mapped(h, tau, result.state[:, :n], result.state[:, n:], system.p)
    (rest,) = evaluate_mapped(h, 0.0, np.zeros(n), np.zeros(n), system.p)
    return values[..., 0] - rest[0]
