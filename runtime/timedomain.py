"""Nonlinear time-domain response of the rotor/fuselage (spec section 4), by IDAS.

The generated equations (``derive/nonlinear.py``) are those of the ``N``
blades, each in its rotating frame, and of fuselage pitch and roll::

    Y = (z_0 .. z_{N-1}, theta_y, theta_x),   M(Y, tau) Y'' = F(Y, Y', tau),

nondimensional: ``tau = Omega t``, ``z_k`` the first rotating lag mode's
coordinate of blade ``k`` (``v_k = phi_1(xi) z_k``), angles in rad. The
elastomer of blade ``k`` deforms by ``D_k = L Psi_1 z_k`` (m).

One run (:func:`simulate`):

1. the operating point (:func:`time_domain_system`): ``Omega``,
   ``alpha(Omega)``, the blade's first rotating mode by Rayleigh-Ritz with the
   elastomer stiffness ``K1`` (nonlinear elastomer) or ``K_eq(X)`` (linear
   elastomer), its modal integrals ``J`` by Gauss quadrature
   (:func:`modal_integrals`), and the parameter vector ``p`` packed by the
   generated ``rotor_fuselage_time_parameters``;
2. consistent initial accelerations ``Y''(0) = M^-1 F`` (a numeric solve);
3. integration in chunks of whole revolutions (the equations are
   ``2 pi``-periodic in ``tau``, so every chunk starts at ``tau = 0``) by a
   CasADi ``integrator``: IDAS on the implicit DAE (accelerations as
   algebraic variables, passed consistent; ``calc_ic`` gives IDAS the
   consistent ``x'``; algebraic variables out of the error test) or CVODES on the explicit
   ``x' = (Y', M^-1 F)``. After each chunk the samples are checked against
   the divergence bounds; the run stops at the first sample past them. A
   solver failure in a chunk is retried one revolution at a time to keep
   every good sample; what remains becomes ``status = -1`` with the solver's
   message. Nothing raises mid-run except bad input.

Integrators come from :func:`groundres.runtime.integrators.get`: kept in
memory, and with the ``"c"`` backend compiled once per machine by CasADi from
the serialized generated functions. The run's regular chunks (power-of-two
revolutions from a whole revolution) use compiled integrators; the rare other
pieces (a last part of a revolution, the retries after a failure) use
interpreted ones, so that the compiled set stays small. The ``"casadi"``
backend interprets everything.

Elastomer laws (``elastomer=``): ``"nonlinear"``, the full law of spec
section 1 on each ``D_k``, with ``sgn(Ddot)`` regularised as
``tanh(Ddot/eps)``, ``eps = eps_m_s`` (m/s, default ``DEFAULT_EPS_M_S``), and
the hysteretic element's ``omega`` the blade's first rotating lag frequency at
the simulated speed, dimensional (``omega_1 Omega`` of the ``K1`` mode);
``"linear"``, the equivalent elements ``K_eq = K'(X)``,
``C_eq = K''(X)/omega_e`` at the model's reference amplitude ``X``, with the
blade mode computed at ``K_eq`` exactly as the eigenanalysis does (so that
with ``kinematics="linear"`` the two describe the same linear system).
"""

import contextlib
import io
import os
import re
import sys
import tempfile
import threading
from dataclasses import dataclass, field
from functools import lru_cache

import casadi as ca
import numpy as np
import pandas as pd

from . import contract, generated, integrators
from .blade_modes import evaluate_mapped, rotating_modes
from .elastomer import equivalent_elastomer, negative_stiffness_onset
from .operating_point import (
    blade_alpha,
    check_rpm,
    coulomb_ratio,
    damping_ratio_of_viscous,
    landing_gear,
    rpm_to_rad_s,
    spring_coefficients,
    stiffness_ratio,
)
from .errors import ValidationError
from .parameters import Model
from .verdict import Verdict, decayed, judge

ELASTOMERS = contract.LAWS
KINEMATICS = contract.KINEMATICS
SOLVERS = ("idas", "cvodes")
FUSELAGE = ("free", "locked")
SPRING_ORDERS = contract.SPRING_ORDERS

#: Width of the Coulomb regularisation ``tanh(Ddot/eps)``, m/s: 0.2 % of the
#: elastomer's peak rate at 1 mm and the blade's lag frequency (~0.028 m/s).
#: Halving it changes no verdict and the peak responses by < 1 % (tests).
DEFAULT_EPS_M_S = 5e-5

#: Integration tolerances (IDAS/CVODES ``reltol``, ``abstol`` on the
#: nondimensional states: ``z_k``, angles in rad, their ``tau`` rates).
DEFAULT_RTOL = 1e-6
DEFAULT_ATOL = 1e-8

#: Divergence bounds: the run stops at the first sample past either. An
#: elastomer deflection past this multiple of the escape deflection (where a
#: blade's static restoring force vanishes, see ``escape_deflection_m``), or
#: past ``LINEAR_DEFLECTION_BOUND_M`` when there is none (linear law); a
#: fuselage angle past ``DIVERGENCE_ANGLE_DEG``.
DIVERGENCE_FACTOR = 1.1
LINEAR_DEFLECTION_BOUND_M = 0.05
DIVERGENCE_ANGLE_DEG = 30.0

#: ``max_num_steps`` per sample interval: ordinary sample intervals take a
#: few steps, a blow-up exhausts these quickly and fails fast.
MAX_STEPS_PER_SAMPLE = 500

#: Gauss-Legendre points of the modal integrals (outer and nested for ``S``).
QUADRATURE_POINTS = 96

STATUS_MESSAGES = {
    0: "the integration reached the end of the run",
    1: "the response passed a divergence bound; the run stopped there",
    2: "the response decayed below the floor; the run stopped early (stable)",
    -1: "the solver failed",
}


#: Name of a generated time-domain function (see ``derive/nonlinear.py``).
function_name = contract.time_function


# --------------------------------------------------------------------------- operating point


@lru_cache(maxsize=None)
def _quadrature():
    """Nodes, weights and the cantilever basis ``phi_j, phi_j', phi_j''`` at them (outer), and ``phi_j'`` at the nested nodes."""
    x, w = np.polynomial.legendre.leggauss(QUADRATURE_POINTS)
    x, w = (x + 1) / 2, w / 2
    d0, d1, d2 = evaluate_mapped(contract.CANTILEVER_BASIS, x)
    # S(xi) = int_0^xi phi'^2 = xi int_0^1 phi'(xi u)^2 du: nodes xi_i * x_k.
    _, inner, _ = evaluate_mapped(contract.CANTILEVER_BASIS, x[:, None] * x[None, :])
    return x, w, d0, d1, d2, inner


def modal_integrals(vector):
    """Modal integrals ``J`` of the mode with Ritz coefficients ``vector`` (first ``n`` functions).

    Gauss-Legendre over the span of the generated ``modal_integrands`` at the
    mode's ``phi, phi', phi''`` and ``S(xi) = int_0^xi phi'^2`` (nested
    quadrature on ``[0, xi]``). Returns a vector in the order of the
    generated functions' ``J`` (the registry order recorded in the manifest).
    """
    x, w, d0, d1, d2, inner = _quadrature()
    a = np.asarray(vector, dtype=float)
    n = a.size
    phi, dphi, ddphi = d0[:, :n] @ a, d1[:, :n] @ a, d2[:, :n] @ a
    S = x * ((inner[..., :n] @ a) ** 2 @ w)
    (integrands,) = evaluate_mapped(contract.MODAL_INTEGRANDS, x, phi, dphi, ddphi, S)
    return w @ integrands


@dataclass(frozen=True, eq=False)
class TimeDomainSystem:
    """One operating point of the time-domain model: the numbers behind ``p``.

    ``Omega`` rad/s; ``omega1`` per rev (rotating frame) of the mode used,
    ``Psi1`` its elastomer deformation, ``Phi1 = int phi_1``, ``vector`` its
    Ritz coefficients, ``J`` its modal integrals; ``k_mode`` the elastomer
    stiffness (N/m) the mode was computed with (``K1`` or ``K_eq``);
    ``omega_e`` (rad/s) the hysteretic element's frequency (nonlinear law) or
    the working frequency of ``C_eq`` (linear); ``values`` the named
    parameters; ``p`` the packed vector. Compared and hashed by identity
    (``time_domain_system`` caches one per operating point).
    """

    rpm: float
    Omega: float
    elastomer: str
    kinematics: str
    eps_m_s: float
    spring_order: int
    omega1: float
    Psi1: float
    Phi1: float
    vector: np.ndarray = field(repr=False)
    J: np.ndarray = field(repr=False)
    k_mode: float = 0.0
    omega_e: float = 0.0
    values: dict = field(default_factory=dict, repr=False)
    p: np.ndarray = field(default=None, repr=False)
    length: float = 0.0
    blades: int = 4

    def deflection_m(self, z):
        """Elastomer deflection ``D = L Psi_1 z`` (m) of modal coordinates ``z``."""
        return self.length * self.Psi1 * np.asarray(z)


def _check_choice(name, value, choices):
    if value not in choices:
        raise ValidationError(f"{name} must be one of {', '.join(map(str, choices))}, got {value!r}")


@lru_cache(maxsize=256)
def time_domain_system(model, rpm, elastomer="nonlinear", kinematics="nonlinear", eps_m_s=DEFAULT_EPS_M_S, spring_order=7):
    """The :class:`TimeDomainSystem` of ``model`` at ``rpm``; see the module docstring.

    Nondimensional parameters (``m`` mass per length, ``L`` length):
    ``alpha3 = K3 L/(m Omega^2)``, ``alpha5 = K5 L^3/(m Omega^2)``,
    ``alpha7 = K7 L^5/(m Omega^2)`` (zero above ``spring_order``),
    ``fhat = F/(m Omega^2 L^2)``, ``hhat = (h1/omega_e)/(m Omega L)``,
    ``epshat = eps/(L Omega)``; linear law ``cstar = C_eq/(m Omega L)``;
    landing gear ``K_x = I_x omega_x^2``, ``C_x = 2 zeta_x omega_x I_x``
    (per rev, likewise pitch).
    """
    _check_choice("elastomer", elastomer, ELASTOMERS)
    _check_choice("kinematics", kinematics, KINEMATICS)
    _check_choice("spring_order", spring_order, SPRING_ORDERS)
    generated.check_blades(model)
    rpm = float(check_rpm(rpm))
    if not (np.isfinite(eps_m_s) and eps_m_s > 0):
        raise ValidationError(f"eps_m_s (the Coulomb regularisation width) must be > 0 m/s, got {eps_m_s:g}")
    L = model.length
    Omega = float(rpm_to_rad_s(rpm))
    if elastomer == "nonlinear":
        k_mode, k_quad = model.K1, 0.0
    else:
        k_mode, k_quad = (float(v) for v in equivalent_elastomer(model))
    modes = rotating_modes(blade_alpha(model, Omega), stiffness_ratio(model, k_mode, Omega), model.xi1, model.xi2, model.modes)
    omega1, Psi1, Phi1 = float(modes.omega[0]), float(modes.Psi[0]), float(modes.Phi[0])
    vector = modes.vectors[:, 0]
    J = modal_integrals(vector)
    omega_e = omega1 * Omega
    K_x, K_y, C_x, C_y = (float(v) for v in landing_gear(model, Omega))
    spring = dict(zip(("alpha3", "alpha5", "alpha7"), (float(a) for a in spring_coefficients(model, Omega, spring_order))))
    nonlinear = elastomer == "nonlinear"
    values = {
        "omega1": omega1, "Psi1": Psi1, "Phi1": Phi1, "xi_h": model.xi_h, "I_x": model.I_x, "I_y": model.I_y,
        "K_x": K_x, "K_y": K_y, "C_x": C_x, "C_y": C_y,
        "cstar": 0.0 if nonlinear else float(damping_ratio_of_viscous(model, k_quad / omega_e, Omega)),
        "alpha3": spring["alpha3"] if nonlinear else 0.0,
        "alpha5": spring["alpha5"] if nonlinear else 0.0,
        "alpha7": spring["alpha7"] if nonlinear else 0.0,
        "fhat": float(coulomb_ratio(model, Omega)) if nonlinear else 0.0,
        "hhat": float(damping_ratio_of_viscous(model, model.h1 / omega_e, Omega)) if nonlinear else 0.0,
        # epshat only divides inside tanh, which is multiplied by fhat = 0 for the linear law
        "epshat": eps_m_s / (L * Omega) if nonlinear else 1.0,
    }
    pack = generated.load(contract.TIME_PARAMETER_PACKER)
    p = np.asarray(pack(**values, J=J)["p"], dtype=float).ravel()
    return TimeDomainSystem(
        rpm, Omega, elastomer, kinematics, float(eps_m_s), spring_order, omega1, Psi1, Phi1, vector, J,
        float(k_mode), omega_e, values, p, L, model.blades,
    )


# --------------------------------------------------------------------------- integrators


def _oracle(elastomer, kinematics, solver, fuselage, offset):
    """The DAE (IDAS) or ODE (CVODES) in CasADi's ``(t, x, z, p, u)`` form, from the serialized generated functions.

    IDAS: ``ode = (Y', z)``, ``alg = M z - F`` (the generated residual); with
    the fuselage locked ``theta'' = 0`` replaces the fuselage equations.
    CVODES: ``x' = (Y', M^-1 F)``, ``M^-1 F`` a numeric QR solve (CasADi's
    ``qr`` linear solver). ``offset``: ``p`` gains a last entry ``tau0`` and
    the equations are evaluated at ``t + tau0``, for pieces that do not start
    on a whole revolution.
    """
    N = generated.settings()["blades"]
    n = N + 2
    dae, mass, forcing = (generated.load(function_name(elastomer, kinematics, part), "casadi") for part in ("dae", "mass", "forcing"))
    size_p = dae.size1_in(3)
    X = ca.SX if solver == "idas" else ca.MX
    t, x, P = X.sym("t"), X.sym("x", 2 * n), X.sym("p", size_p + (1 if offset else 0))
    p, tau = (P[:size_p], t + P[size_p]) if offset else (P, t)
    q, qd = x[:n], x[n:]
    none = X(0, 1)
    if solver == "idas":
        z = X.sym("z", n)
        ode, alg, _, _ = dae(tau, x, z, p, none)
        if fuselage == "locked":
            alg = ca.vertcat(alg[:N], z[N:])
        return ca.Function("dae", [t, x, z, P, none], [ode, alg, none, none], ca.dyn_in(), ca.dyn_out())
    M, F = mass(tau, q, p), forcing(tau, q, qd, p)
    if fuselage == "locked":
        acc = ca.vertcat(ca.solve(M[:N, :N], F[:N], "qr"), X.zeros(n - N))
    else:
        acc = ca.solve(M, F, "qr")
    return ca.Function("ode", [t, x, none, P, none], [ca.vertcat(qd, acc), none, none, none], ca.dyn_in(), ca.dyn_out())


def _integrator(elastomer, kinematics, compiled, solver, fuselage, samples, points_per_rev, rtol, atol, max_num_steps, offset=False):
    """``(integrator, lock)`` over ``samples`` output points ``2 pi/points_per_rev`` apart from ``t = 0`` (``integrators.get``).

    With ``offset`` its parameter vector ends with ``tau0`` (see ``_oracle``);
    ``compiled`` picks CasADi's compiled or interpreted evaluation.
    """
    grid = 2 * np.pi * np.arange(1, samples + 1) / points_per_rev
    options = {"abstol": atol, "reltol": rtol, "max_num_steps": max_num_steps}
    if solver == "idas":
        # CasADi starts IDAS with x' = 0, which is not (Y', Y''): IDACalcIC
        # computes x' (and refines z from the consistent accelerations passed
        # in) up to the first output time; without it the first steps fail the
        # error test below about rtol = 1e-10. Keeping the accelerations out of
        # the error test saves most of the steps at the Coulomb element's tanh.
        options.update({"calc_ic": True, "first_time": float(grid[0]), "suppress_algebraic": True})
    key = (elastomer, kinematics, solver, fuselage, samples, points_per_rev, rtol, atol, max_num_steps, offset)
    return integrators.get(
        key, f"{solver}_{samples}", solver, lambda: _oracle(elastomer, kinematics, solver, fuselage, offset), grid, options, compiled
    )


# --------------------------------------------------------------------------- result


@dataclass(frozen=True)
class SimulationResult:
    """The response of one run, in the manner of SciPy's ``OdeResult``.

    Fields:

    - ``status``: 0 reached the end; 1 stopped at a divergence bound;
      2 stopped early after decaying below the floor (``stop_when_decayed``);
      -1 the solver failed (the samples before the failure are kept).
    - ``message``: what happened, with the solver's own message on failure.
    - ``success``: ``status >= 0``.
    - ``tau``: nondimensional sample times ``Omega t`` (``(n_t,)``), from 0.
    - ``t``: the same in s.
    - ``state``: ``(n_t, 2 (N + 2))``: ``Y = (z_0..z_{N-1}, theta_y, theta_x)``
      (nondimensional, rad) then ``Y' = dY/dtau``.
    - ``lag``: ``(n_t, N)`` modal lag coordinates ``z_k``; ``deflection_mm``
      the elastomer deflections ``D_k = L Psi_1 z_k`` in mm; ``pitch_deg``,
      ``roll_deg`` the fuselage angles in degrees.
    - ``system``: the :class:`TimeDomainSystem` (operating point, ``p``).
    - ``verdict``: the :class:`~groundres.runtime.verdict.Verdict` (stable,
      unstable, limit_cycle or solver_failed, growth rate, elastomer range
      flags).
    - ``nsteps``: solver steps taken; ``settings``: the options of the run.
    """

    status: int
    message: str
    tau: np.ndarray
    state: np.ndarray
    system: TimeDomainSystem
    verdict: Verdict
    nsteps: int = 0
    settings: dict = field(default_factory=dict)

    @property
    def success(self):
        return self.status >= 0

    @property
    def t(self):
        return self.tau / self.system.Omega

    @property
    def lag(self):
        return self.state[:, : self.system.blades]

    @property
    def deflection_mm(self):
        return self.system.deflection_m(self.lag) * 1e3

    @property
    def pitch_deg(self):
        return np.degrees(self.state[:, self.system.blades])

    @property
    def roll_deg(self):
        return np.degrees(self.state[:, self.system.blades + 1])

    def to_frame(self):
        """The time histories as a DataFrame: ``t_s, tau, z_k, deflection_k_mm, pitch_deg, roll_deg``."""
        columns = {"t_s": self.t, "tau": self.tau}
        for k in range(self.system.blades):
            columns[f"z_{k}"] = self.lag[:, k]
        for k in range(self.system.blades):
            columns[f"deflection_{k}_mm"] = self.deflection_mm[:, k]
        columns["pitch_deg"] = self.pitch_deg
        columns["roll_deg"] = self.roll_deg
        return pd.DataFrame(columns)

    def summary(self):
        """A JSON-ready dict: operating point, status and the verdict's numbers."""
        return {
            "rpm": self.system.rpm,
            "elastomer": self.system.elastomer,
            "kinematics": self.system.kinematics,
            **{k: v for k, v in self.settings.items() if k in ("roll0_deg", "pitch0_deg", "revs", "solver", "eps_m_s")},
            "status": self.status,
            "message": self.message,
            "success": self.success,
            "nsteps": self.nsteps,
            **self.verdict.to_dict(),
        }


# --------------------------------------------------------------------------- simulate


@lru_cache(maxsize=16)
def _negative_stiffness_onset(params):
    """Onset (m) of negative static stiffness of the law with ``params`` (generated ``elastomer_force``)."""
    K1, K3, K5, K7, F, h1 = params
    return float(negative_stiffness_onset(Model(K1=K1, K3=K3, K5=K5, K7=K7, F=F, h1=h1)))


def negative_stiffness_onset_m(model):
    """Smallest deflection (m) where the law's static force ``f(x, 0)`` changes sign (``inf`` if none).

    ``runtime.elastomer.negative_stiffness_onset`` on the generated law at
    ``xdot = 0``, cached per set of elastomer parameters.
    """
    return _negative_stiffness_onset(model.elastomer_params)


def _initial_state(system, roll0_deg, pitch0_deg, lag0, lag_rate0):
    N = system.blades
    n = N + 2
    q = np.zeros(n)
    qd = np.zeros(n)
    for name, value, target in (("lag0", lag0, q), ("lag_rate0", lag_rate0, qd)):
        if value is not None:
            value = np.asarray(value, dtype=float)
            if value.shape != (N,) or not np.all(np.isfinite(value)):
                raise ValidationError(f"{name} must be {N} finite numbers (one per blade), got {value.tolist()}")
            target[:N] = value
    for name, value in (("roll0_deg", roll0_deg), ("pitch0_deg", pitch0_deg)):
        if not np.isfinite(value) or abs(value) >= DIVERGENCE_ANGLE_DEG:
            raise ValidationError(f"{name} must be a finite angle below {DIVERGENCE_ANGLE_DEG:g} degrees, got {value}")
    q[N], q[N + 1] = np.radians(pitch0_deg), np.radians(roll0_deg)
    return q, qd


def initial_accelerations(system, q, qd, backend=None, tau=0.0, fuselage="free"):
    """``Y'' = M^-1 F`` at ``tau`` from the generated mass matrix and forcing (a numeric solve).

    With the fuselage locked its accelerations are zero and the blades' solve
    ``M_bb a_b = F_b``.
    """
    return explicit_rhs(system, backend, fuselage)(tau, np.concatenate([q, qd]))[q.size :]


def _validate_numbers(revs, points_per_rev, chunk_revs, rtol, atol):
    if not (np.isfinite(revs) and revs > 0):
        raise ValidationError(f"revs must be > 0, got {revs}")
    if not (isinstance(points_per_rev, (int, np.integer)) and points_per_rev >= 4):
        raise ValidationError(f"points_per_rev must be an integer >= 4, got {points_per_rev!r}")
    if not (isinstance(chunk_revs, (int, np.integer)) and chunk_revs >= 1):
        raise ValidationError(f"chunk_revs must be an integer >= 1, got {chunk_revs!r}")
    if not (0 < rtol < 1 and 0 < atol < 1):
        raise ValidationError(f"rtol and atol must be in (0, 1), got rtol={rtol}, atol={atol}")
    if int(round(revs * points_per_rev)) < 1:
        raise ValidationError(f"revs x points_per_rev must give at least one sample, got {revs} x {points_per_rev}")


def escape_deflection_m(system, backend=None, search_m=0.05):
    """Smallest elastomer deflection (m) where a blade's static restoring force vanishes (``inf`` if none).

    The restoring force of blade 0 held at ``z`` (all rates and the other
    coordinates zero, ``tau = 0``) is ``-F_0`` of the generated forcing: the
    blade's structure plus the elastomer spring (and, with the nonlinear
    kinematics, the foreshortening). Past the first sign change the blade
    escapes (the top of its potential barrier): the run has diverged.
    Scanned on 10 um steps of ``D = L Psi_1 z`` up to ``search_m``.
    """
    n = system.blades + 2
    D = np.arange(1, int(search_m * 1e5) + 1) * 1e-5
    q = np.zeros((D.size, n))
    q[:, 0] = D / (system.length * abs(system.Psi1))
    forcing = generated.load(function_name(system.elastomer, system.kinematics, "forcing"), backend)
    (F,) = evaluate_mapped(forcing, 0.0, q, np.zeros(n), system.p)
    change = np.flatnonzero(-F[:, 0] <= 0)
    return float(D[change[0]]) if change.size else np.inf


def _chunks(total, points_per_rev, chunk_revs):
    """Sample counts of the integrator calls: 1, 2, 4, ... revolutions up to ``chunk_revs``, then the rest.

    Every whole-revolution count is a power of two no larger than
    ``chunk_revs`` (the longest such is repeated, then the remainder is taken
    in its binary digits, largest first), so that a few compiled integrators
    serve every run; a last part of a revolution, if any, ends the list. Short
    first chunks find an early blow-up (large disturbances) cheaply; long later
    ones keep the restarts few.
    """
    longest = 1 << (int(chunk_revs).bit_length() - 1)
    whole, part = divmod(total, points_per_rev)
    revs, first = [], 1
    while whole and first < longest and first <= whole:
        revs.append(first)
        whole -= first
        first *= 2
    revs += [longest] * (whole // longest)
    whole %= longest
    revs += [1 << bit for bit in reversed(range(longest.bit_length())) if whole >> bit & 1]
    return [r * points_per_rev for r in revs] + ([part] if part else [])


def _regular(start, count, points_per_rev):
    """Whether a piece is one of :func:`_chunks`' shapes (whole start, power-of-two revolutions): these are compiled."""
    revs, part = divmod(count, points_per_rev)
    return start % points_per_rev == 0 and part == 0 and revs & (revs - 1) == 0


def simulate(
    model,
    rpm,
    roll0_deg,
    pitch0_deg=0.0,
    revs=100,
    elastomer="nonlinear",
    kinematics="nonlinear",
    *,
    lag0=None,
    lag_rate0=None,
    eps_m_s=DEFAULT_EPS_M_S,
    spring_order=7,
    solver="idas",
    backend=None,
    fuselage="free",
    points_per_rev=32,
    chunk_revs=32,
    rtol=DEFAULT_RTOL,
    atol=DEFAULT_ATOL,
    max_num_steps=MAX_STEPS_PER_SAMPLE,
    stop_when_decayed=False,
    fit_revs=None,
):
    """Integrate the nonlinear rotor/fuselage from an initial disturbance; see the module docstring.

    ``model`` a :class:`~groundres.runtime.parameters.Model` (its support
    damping ``zeta_roll``, ``zeta_pitch`` is used as is), ``rpm`` rotor
    speed, ``roll0_deg``/``pitch0_deg`` initial fuselage angles (degrees; all
    rates zero), ``revs`` rotor revolutions, ``elastomer`` ``"nonlinear"`` or
    ``"linear"``, ``kinematics`` ``"nonlinear"`` or ``"linear"``. Optional:
    ``lag0``, ``lag_rate0`` initial ``z_k`` and ``dz_k/dtau`` of the ``N``
    blades; ``eps_m_s`` Coulomb width (m/s); ``spring_order`` 3, 5 or 7;
    ``solver`` ``"idas"`` (default) or ``"cvodes"``; ``backend`` ``"c"``
    (compiled integrators and C library) or ``"casadi"`` (interpreted; default
    as ``generated.backend()``); ``fuselage``
    ``"free"`` or ``"locked"`` (``theta_x = theta_y = 0`` held);
    ``points_per_rev`` samples per revolution; ``chunk_revs`` longest
    integrator call between divergence checks (revolutions); ``rtol``,
    ``atol``, ``max_num_steps`` (per sample interval: a blow-up fails fast);
    ``stop_when_decayed`` stop once the roll has stayed below the verdict's
    floor for a whole chunk (status 2); ``fit_revs`` window of the growth-rate
    fit (default: see :func:`~groundres.runtime.verdict.judge`).

    Divergence bounds, checked at every sample: an elastomer deflection past
    ``DIVERGENCE_FACTOR`` times :func:`escape_deflection_m` (or
    ``LINEAR_DEFLECTION_BOUND_M`` when there is no escape), or a fuselage
    angle past ``DIVERGENCE_ANGLE_DEG``.

    Returns a :class:`SimulationResult`. Raises ``ValidationError`` on bad
    input only.
    """
    _check_choice("solver", solver, SOLVERS)
    _check_choice("fuselage", fuselage, FUSELAGE)
    if backend is not None:
        _check_choice("backend", backend, generated.BACKENDS)
    _validate_numbers(revs, points_per_rev, chunk_revs, rtol, atol)
    system = time_domain_system(model, rpm, elastomer, kinematics, float(eps_m_s), spring_order)
    q, qd = _initial_state(system, float(roll0_deg), float(pitch0_deg), lag0, lag_rate0)
    settings = {
        "roll0_deg": float(roll0_deg), "pitch0_deg": float(pitch0_deg), "revs": float(revs), "solver": solver,
        "backend": backend or generated.backend(), "fuselage": fuselage, "eps_m_s": float(eps_m_s),
        "spring_order": spring_order, "points_per_rev": points_per_rev, "rtol": rtol, "atol": atol,
    }
    N = system.blades
    n = N + 2
    onset = negative_stiffness_onset_m(model)
    escape = _escape(system, backend)
    bound_m = DIVERGENCE_FACTOR * escape if np.isfinite(escape) else LINEAR_DEFLECTION_BOUND_M
    bound_rad = np.radians(DIVERGENCE_ANGLE_DEG)

    def run(start, count, x, z):
        """Integrate ``count`` samples from sample ``start`` at ``(x, z)``: samples ``(count, 2n)``, last accelerations, steps."""
        whole = start % points_per_rev == 0  # the equations are 2 pi-periodic: restart at tau = 0
        compiled = settings["backend"] == "c" and _regular(start, count, points_per_rev)
        integrator, lock = _integrator(
            elastomer, kinematics, compiled, solver, fuselage, count, points_per_rev, rtol, atol, max_num_steps, offset=not whole
        )
        xs = np.empty((count, 2 * n))
        zs = np.empty((count, z.size))
        p = system.p if whole else np.append(system.p, 2 * np.pi * (start % points_per_rev) / points_per_rev)
        args = [np.ascontiguousarray(x, dtype=float), np.ascontiguousarray(z, dtype=float), p]
        with lock, _solver_output() as said:
            buffer, evaluate = integrator.buffer()
            for i, a in enumerate(args):
                buffer.set_arg(i, memoryview(a))
            buffer.set_res(0, memoryview(xs))
            if z.size:
                buffer.set_res(1, memoryview(zs))
            try:
                evaluate()
            except RuntimeError as err:
                raise _SolverFailure(_solver_message(err), said()) from err
            finally:
                steps = _steps(buffer)
        return xs, (zs[-1] if z.size else z), steps

    bound_z = bound_m / abs(system.deflection_m(1.0))  # the deflection bound on |z_k|

    def first_past_bounds(xs):
        """Index of the first sample past a bound or not finite; ``None`` if none (one pass over ``xs`` then)."""
        lag, angles = np.abs(xs[:, :N]), np.abs(xs[:, N:n])
        if lag.max() <= bound_z and angles.max() <= bound_rad and np.isfinite(xs).all():
            return None
        bad = ~np.isfinite(xs).all(axis=1) | (lag.max(axis=1) > bound_z) | (angles.max(axis=1) > bound_rad)
        return int(np.flatnonzero(bad)[0])

    x = np.concatenate([q, qd])
    z = initial_accelerations(system, q, qd, backend, fuselage=fuselage) if solver == "idas" else np.zeros(0)
    total = int(round(revs * points_per_rev))
    samples = [x[None, :]]
    done = 0
    status, message, nsteps = 0, STATUS_MESSAGES[0], 0
    for count in _chunks(total, points_per_rev, chunk_revs):
        # Spans still to integrate, last first. A failed span is split at the
        # time the solver reports (the samples before it are the same
        # trajectory, integrated again); the rest is retried down to one sample.
        spans = [(done, count)]
        while spans and status == 0:
            start, length = spans.pop()
            try:
                xs, z_next, steps = run(start, length, x, z)
            except _SolverFailure as err:
                if length == 1:
                    tau = 2 * np.pi * start / points_per_rev
                    status, message = -1, f"{STATUS_MESSAGES[-1]} after tau = {tau:.6g} ({tau / (2 * np.pi):.4g} revs): {err}"
                    break
                good = err.samples_before(points_per_rev)
                good = good if 0 < good < length else (1 if good == 0 else length // 2)
                spans += [(start + good, length - good), (start, good)]
                continue
            nsteps += steps
            hit = first_past_bounds(xs)
            if hit is not None:
                samples.append(xs[: hit + 1])
                done += hit + 1
                tau = 2 * np.pi * done / points_per_rev
                status, message = 1, f"{STATUS_MESSAGES[1]} (tau = {tau:.6g}, {tau / (2 * np.pi):.4g} revs)"
                break
            samples.append(xs)
            done += length
            x, z = xs[-1], z_next
        if status != 0:
            break
        if stop_when_decayed and done < total and decayed(np.concatenate(samples)[:, N + 1], window=count, atol=atol):
            status, message = 2, STATUS_MESSAGES[2]
            break
    state = np.concatenate(samples)
    tau = 2 * np.pi * np.arange(state.shape[0]) / points_per_rev
    verdict = judge(
        t_s=tau / system.Omega,
        roll_rad=state[:, N + 1],
        deflection_m=system.deflection_m(state[:, :N]),
        status=status,
        message=message,
        negative_stiffness_onset_m=onset,
        revolution_s=2 * np.pi / system.Omega,
        fit_revs=fit_revs,
        atol=atol,
    )
    settings["escape_deflection_mm"] = escape * 1e3
    return SimulationResult(status, message, tau, state, system, verdict, nsteps, settings)


def _steps(buffer):
    try:
        return int(buffer.stats().get("nsteps", 0))
    except RuntimeError:
        return 0


@lru_cache(maxsize=256)
def _escape(system, backend):
    return escape_deflection_m(system, backend)


#: Capture what SUNDIALS prints on stderr during a solve (its error handler
#: writes there directly) and put it in the run's message instead.
CAPTURE_SOLVER_OUTPUT = True
_STDERR_LOCK = threading.RLock()
_SINK = None  # (pid, file) receiving file descriptor 2 during a solve, emptied before each


@contextlib.contextmanager
def _solver_output():
    """Capture what the solver prints during a solve; yields a reader of the text.

    SUNDIALS' error handler prints through CasADi, which writes to Python's
    ``sys.stderr`` (and C code may write to file descriptor 2): both are
    redirected for the duration of the call.
    """
    global _SINK
    if not CAPTURE_SOLVER_OUTPUT:
        yield lambda: ""
        return
    with _STDERR_LOCK:
        if _SINK is None or _SINK[0] != os.getpid():  # one per process (a forked child makes its own)
            _SINK = (os.getpid(), tempfile.TemporaryFile(mode="w+b"))
        sink = _SINK[1]
        sink.seek(0)
        sink.truncate()
        python_stream, sys.stderr = sys.stderr, io.StringIO()
        try:
            python_stream.flush()
        except (AttributeError, ValueError, OSError):
            pass
        saved = os.dup(2)
        os.dup2(sink.fileno(), 2)
        captured = sys.stderr
        try:
            yield lambda: captured.getvalue() + _read(sink)
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sys.stderr = python_stream


def _read(sink):
    sink.flush()
    sink.seek(0)
    return sink.read().decode(errors="replace")


_SUNDIALS_TIME = re.compile(r"At t = ([-+0-9.eE]+)( and h = [-+0-9.eE]+)?,[\s,]*")


class _SolverFailure(RuntimeError):
    """A failed solve: the solver's flag and what SUNDIALS printed (with the time it failed at, if given)."""

    def __init__(self, flag, printed):
        times = [float(m.group(1)) for m in _SUNDIALS_TIME.finditer(printed)]
        self.time = times[-1] if times else None
        # SUNDIALS' "At t = <time within the call>" prefix goes: the message gives the run's own time
        text = " ".join(line.strip() for line in _SUNDIALS_TIME.sub("", printed).splitlines() if line.strip())
        super().__init__(f"{flag}; {text[:300]}" if text else flag)

    def samples_before(self, points_per_rev):
        """Whole samples before the failure time (0 if unknown)."""
        return int(np.floor(self.time * points_per_rev / (2 * np.pi) * (1 - 1e-12))) if self.time else 0


def _solver_message(err):
    """The useful line of a CasADi/SUNDIALS error (the flag name when present)."""
    text = str(err)
    for flag in ("IDA_", "CV_"):
        at = text.find(flag)
        if at >= 0:
            end = text.find('"', at)
            return text[at : end if end > at else None]
    return text.strip().splitlines()[-1][:200] if text.strip() else "unknown solver error"


# --------------------------------------------------------------------------- energy


def jacobi_integral(result, backend=None):
    """The generated Jacobi integral along ``result``, less its value at rest (nondimensional energy).

    ``h = sum q' dL/dq' - L`` (``L = T - V``, energies over ``m Omega^2 L^3``);
    at rest ``h = -T0``, minus the kinetic energy of the undeflected blades'
    rotation, which is subtracted so that what is left is the energy of the
    motion: with the fuselage locked (hub fixed) it is the blades' energy in
    the rotating frame, constant without damping.
    """
    system = result.system
    n = system.blades + 2
    h = generated.load(function_name(system.elastomer, system.kinematics, "energy"), backend)
    tau = np.mod(result.tau, 2 * np.pi)
    (values,) = evaluate_mapped(h, tau, result.state[:, :n], result.state[:, n:], system.p)
    (rest,) = evaluate_mapped(h, 0.0, np.zeros(n), np.zeros(n), system.p)
    return values[..., 0] - rest[0]


def explicit_rhs(system, backend=None, fuselage="free"):
    """``f(tau, x) = (Y', M^-1 F)`` of the generated mass matrix and forcing, for NumPy/SciPy integrators.

    An independent route to the same equations as the DAE IDAS solves (a
    NumPy solve of ``M`` per call); ``fuselage="locked"`` holds the angles.
    """
    N = system.blades
    n = N + 2
    e, k = system.elastomer, system.kinematics
    mass = generated.load(function_name(e, k, "mass"), backend)
    forcing = generated.load(function_name(e, k, "forcing"), backend)
    p = system.p

    def f(tau, x):
        q, qd = x[:n], x[n:]
        M = np.asarray(mass(tau, q, p))
        F = np.asarray(forcing(tau, q, qd, p)).ravel()
        acc = np.zeros(n)
        if fuselage == "locked":
            acc[:N] = np.linalg.solve(M[:N, :N], F[:N])
        else:
            acc = np.linalg.solve(M, F)
        return np.concatenate([qd, acc])

    return f
