"""The articulated rotor: rigid blades on lag hinges, on the translating hub or the pitch/roll support.

The supports: ``derive/hub_xy.py`` and ``derive/pitch_roll.py`` (SI).

Blade ``k`` at azimuth ``psi_k = tau + 2 pi k/N`` (``rotor_fuselage.azimuth``)
turns about its lag hinge at radius ``e`` by the lag angle ``zeta_k`` (rad,
positive in the direction of rotation, as the bearingless blade's ``v``). Its
element at distance ``rho`` outboard of the hinge sits at::

    r = h + e e_r(psi_k) + rho e_r(psi_k + zeta_k)

with ``h`` the hub's displacement (the support's ``hub_position``: ``(x, y)``
on the translating hub, ``h (theta_y, -theta_x)`` on the pitch/roll support)
and ``e_r`` the radial unit vector
(``blade.unit_vectors``). The kinetic energy ``1/2 int |dr/dtau|^2 dm`` is a
polynomial of degree 2 in ``rho``; its integrals over the blade are its mass
``m_b = int dm`` (kg), first moment ``S_b = int rho dm`` (kg m) and inertia
``I_b = int rho^2 dm`` (kg m^2) about the hinge. Lag spring and damper:
``k_lag zeta_k^2/(2 Omega^2)`` and ``c_lag zeta_k'^2/(2 Omega)`` (SI, the
scalings of ``derive/hub_xy.py``: energies over ``Omega^2``, time ``tau``).

Each blade has its own lag spring ``k_lag_k`` and damper ``c_lag_k``
(:func:`blade_parameters`): dissimilar blades, one damper inoperative
(``c_lag_k = 0``), for the time domain and Floquet analysis
(:func:`time_functions`); the multiblade equations are those of identical
blades (:func:`identical_blades`).

Lagrange's equations, their linearisation and the multiblade transformation
are the bearingless rotor's (``rotor_fuselage``); the blade coordinates are
called ``z_k`` there, so that the fixed-frame coordinates are ``z_0, z_c1,
z_s1, ..., z_d`` of ``rotor_fuselage.multiblade_coordinates`` (here angles).

Time domain (:func:`time_functions`): the rotating-frame equations, nonlinear
in the lag angles, in the form of ``derive/nonlinear.py``::

    M(Y, tau) Y'' = F(Y, Y', tau),   Y = (z_0 .. z_{N-1}, x, y) or (z_0 .. z_{N-1}, theta_y, theta_x),

dimensional over ``Omega^2`` (blade and angle rows N m, hub rows N), time
``tau``; one parameter vector ``p`` packed by
``contract.articulated_time_packer(support)`` from the shared scalars
(``contract.ARTICULATED_TIME_SHARED[support]``) and a column of ``N`` per
blade parameter (``contract.ARTICULATED_TIME_BLADE``).
"""

from dataclasses import replace
from functools import lru_cache

import sympy as sp

from ..runtime import contract
from . import blade, hub_xy, nonlinear, pitch_roll
from .blade import tau
from .modal import ModalIntegrals
from .rotor_fuselage import (
    RotatingFrameEquations,
    azimuth,
    coefficient_matrices,
    fixed_frame_equations,
    lag_coordinates,
    lagrange_equations,
    multiblade_projection,
)
from .to_casadi import function

m_b, S_b, I_b = sp.symbols("m_b S_b I_b", positive=True)
e = sp.Symbol("e", nonnegative=True)
k_lag, c_lag = sp.symbols("k_lag c_lag", nonnegative=True)
rho = sp.Symbol("rho", positive=True)

#: The supports (``contract.SUPPORTS``) of the articulated rotor: their modules give ``COORDINATES``, ``hub_position``, ``energies``.
SUPPORTS = {"hub_xy": hub_xy, "pitch_roll": pitch_roll}


def kinetic_energy(zeta, psi, hub):
    """``1/2 int |dr/dtau|^2 dm`` of one blade in ``m_b, S_b, I_b`` (over ``Omega^2``); ``zeta``, ``psi``, ``hub`` depend on tau."""
    hinge = sp.Matrix(hub) + e * blade.unit_vectors(psi)[0]
    r = hinge + rho * blade.unit_vectors(psi + zeta)[0]
    r_tau = r.diff(tau)
    density = sp.Poly(sp.expand(r_tau.dot(r_tau) / 2), rho)
    moments = {0: m_b, 1: S_b, 2: I_b}
    return sp.expand(sum(coefficient * moments[power] for (power,), coefficient in density.terms()))


def blade_parameters(k):
    """Blade ``k``'s own lag spring and damper ``k_lag_k``, ``c_lag_k``: name -> symbol (``contract.ARTICULATED_TIME_BLADE``)."""
    return {name: sp.Symbol(f"{name}_{k}", nonnegative=True) for name in contract.ARTICULATED_TIME_BLADE}


def identical_blades(N):
    """Every blade's own ``k_lag_k``, ``c_lag_k`` -> the common ``k_lag``, ``c_lag``."""
    common = {"k_lag": k_lag, "c_lag": c_lag}
    return {own: common[name] for k in range(N) for name, own in blade_parameters(k).items()}


def hinge_energies(zeta, spring=k_lag, damper=c_lag):
    """``(V, R)`` of one blade's lag spring and damper (over ``Omega^2``, ``R`` over ``Omega^3``)."""
    return spring * zeta**2 / (2 * hub_xy.Omega**2), damper * zeta.diff(tau) ** 2 / (2 * hub_xy.Omega)


@lru_cache(maxsize=None)
def rotating_frame_equations(N, support="hub_xy"):
    """Lagrange's equations of ``N`` articulated blades on ``support``, coordinates ``(z_0 .. z_{N-1}, *SUPPORTS[support].COORDINATES)``.

    Each equation is the dimensional one (N m for a blade and a fuselage
    angle, N for the hub's displacement) over ``Omega^2``, in ``tau``;
    nonlinear (the linearisation is the multiblade step's); blade ``k`` has
    its own ``k_lag_k``, ``c_lag_k``.
    """
    if N < 3:
        raise ValueError(f"the number of blades N must be at least 3, got {N}")
    if support not in SUPPORTS:
        raise ValueError(f"support must be one of {tuple(SUPPORTS)}, got {support!r}")
    parts = SUPPORTS[support]
    T, V, R = parts.energies()
    zeta = lag_coordinates(N)
    for k, zeta_k in enumerate(zeta):
        T += kinetic_energy(zeta_k, azimuth(k, N), parts.hub_position())
        spring, damper = hinge_energies(zeta_k, *blade_parameters(k).values())
        V += spring
        R += damper
    coordinates = (*zeta, *parts.COORDINATES)
    equations = lagrange_equations(T, V, R, coordinates)
    return RotatingFrameEquations(N, coordinates, tuple(equations), ModalIntegrals(), energies=(T, V))


@lru_cache(maxsize=None)
def identical_blade_equations(N, support="hub_xy"):
    """:func:`rotating_frame_equations` of ``N`` identical blades: every ``k_lag_k``, ``c_lag_k`` the common ``k_lag``, ``c_lag``."""
    dissimilar = rotating_frame_equations(N, support)
    same = identical_blades(N)
    return replace(dissimilar, equations=tuple(e.xreplace(same) for e in dissimilar.equations))


@lru_cache(maxsize=None)
def multiblade_equations(N, support="hub_xy"):
    """``M X'' + C X' + K X = 0`` in ``X = (z_c, z_s, *support coordinates)`` and the equation of the collective lag.

    Returns ``(M, C, K, others, collective)``: ``M, C, K, others`` as
    ``rotor_fuselage.multiblade_projection`` (``others`` all zero: the
    collective, differential and higher cyclic lag decouple from the hub),
    and ``collective = (M_0, C_0, K_0)``, the coefficients of ``z_0'', z_0',
    z_0`` in ``(1/N) sum_k EOM_k``: one blade on a fixed hub,
    ``I_b z'' + c_lag/Omega z' + (k_lag/Omega^2 + e S_b) z = 0``.
    """
    rotating = identical_blade_equations(N, support)
    M, C, K, others = multiblade_projection(rotating)
    fixed, linear = fixed_frame_equations(rotating)
    collective = coefficient_matrices([sum(linear[:N]) / N], [fixed["z_0"]])
    return M, C, K, others, tuple(m[0, 0] for m in collective)


def time_parameter_symbols(N, support):
    """The entries of ``p`` in order: the shared scalars of ``support``, then each blade parameter for blades ``0 .. N-1``."""
    shared = {"Omega": hub_xy.Omega, "m_b": m_b, "S_b": S_b, "I_b": I_b, "e": e}
    names = contract.ARTICULATED_TIME_SHARED[support]
    per_blade = [blade_parameters(k)[name] for name in contract.ARTICULATED_TIME_BLADE for k in range(N)]
    return [shared[name] if name in shared else getattr(SUPPORTS[support], name) for name in names] + per_blade


def time_functions(settings):
    """The time-domain functions of the articulated rotor on the settings' support, their Jacobians and the packer of ``p``."""
    N, support = settings["blades"], settings["support"]
    M, F = nonlinear.accelerations_form(rotating_frame_equations(N, support))
    symbols = time_parameter_symbols(N, support)
    shared = symbols[: len(contract.ARTICULATED_TIME_SHARED[support])]
    columns = [symbols[len(shared) + i * N: len(shared) + (i + 1) * N] for i in range(len(contract.ARTICULATED_TIME_BLADE))]
    packer = function(
        contract.articulated_time_packer(support),
        [(str(s), [s]) for s in shared] + [(name, sp.Matrix(c)) for name, c in zip(contract.ARTICULATED_TIME_BLADE, columns)],
        [("p", sp.Matrix(symbols))],
    )
    name = lambda part: contract.articulated_time_function(part, support)  # noqa: E731
    out = [(packer, f"Packs the shared parameters (SI: {', '.join(contract.ARTICULATED_TIME_SHARED[support])}) and each blade's lag "
                    f"spring k_lag (N m/rad) and damper c_lag (N m s/rad), a column of {N} (blade k = 0..{N - 1} at psi_k = tau + "
                    f"2 pi k/{N}), into the parameter vector p of the {name('*')} functions.")]
    docs = {"mass": "mass matrix M(tau, q) of M Y'' = F", "forcing": "forcing F(tau, q, qd) of M Y'' = F",
            "dae": "IDAS residual: x = (Y, Y'), z = Y'', ode = (Y', z), alg = M z - F"}
    support_state = {"hub_xy": "x, y in m", "pitch_roll": "theta_y, theta_x in rad"}[support]
    what = (f"Time domain of the articulated rotor on the support {support}, Y = (z_0..z_{N - 1} lag angles in rad, "
            f"{support_state}), SI equations over Omega^2, tau = Omega t")
    for f in nonlinear.state_functions(name, M, F, sp.Matrix(symbols)):
        part = f.name().rsplit("_", 1)[1]
        out += [(f, f"{what}: {docs[part]}."), (f.jacobian(), f"Jacobian of {f.name()} (for IDAS with the compiled library).")]
    return out
