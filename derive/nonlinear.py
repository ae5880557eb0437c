"""Nonlinear time-domain equations of the rotor/fuselage, ready for IDAS (spec section 4).

Source: ``rotor_fuselage.rotating_frame_equations(N, elastomer, kinematics)``,
Lagrange's equations of the ``N`` blades in their rotating frames plus
fuselage pitch and roll, derived from the same energies as the linear model.
Here they are put in the form the integrators need and emitted.

State (nondimensional, time ``tau = Omega t``, primes ``d/dtau``)::

    Y = (z_0 .. z_{N-1}, theta_y, theta_x),   EOM(Y'', Y', Y, tau) = 0,
    EOM = M(Y, tau) Y'' - F(Y, Y', tau)         (EOM is linear in Y''),
    M = dEOM/dY'',   F = -EOM|_{Y''=0}.

``M`` and ``F`` are emitted separately; nothing inverts ``M`` symbolically.
The integrators solve with them:

- IDAS, implicit DAE with the accelerations as algebraic variables
  (index 1: ``M`` is positive definite)::

      x = (Y, Y'),  z = Y'',   x' = (Y', z),   0 = M(Y, tau) z - F(Y, Y', tau);

- CVODES/SciPy, explicit ``x' = (Y', M^-1 F)`` with ``M^-1 F`` a numeric solve.

Every emitted function takes one parameter vector ``p`` whose layout is the
input list of ``rotor_fuselage_time_parameters`` (named scalars, then the
vector ``J`` of modal integrals in the order of ``modal_integrands``): the
manifest records both, so the runtime never assumes an order.

Variants (``VARIANTS``): elastomer ``linear`` (``K_eq``, ``C_eq`` through
``cstar``) or ``nonlinear`` (the full law with the ``tanh`` Coulomb element,
width ``epshat = eps/(L Omega)``); kinematics ``nonlinear`` (full Lagrange
result) or ``linear`` (linearised, elastomer kept nonlinear). For each the
mass matrix, the forcing, the DAE residual in CasADi's ``(t, x, z, p, u) ->
(ode, alg, quad, zero)`` form and the Jacobi integral (energy) are emitted,
and the Jacobians ``jac_<name>`` of the first three: a compiled external
function without its Jacobian in the same library is refused by IDAS.

Jacobi integral: with ``L = T - V``, ``h = sum_q q' dL/dq' - L``. Its rate is
``dh/dtau = -dL/dtau|_explicit - (dissipation and Coulomb power)``: with the
fuselage locked and no damping it is constant, a check of the derivation and
of the integration (``T`` is truncated to second order for the linear
kinematics, so that ``h`` is the integral of the linearised equations).
"""

from functools import lru_cache

import casadi as ca
import sympy as sp

from ..runtime import contract
from . import blade
from . import rotor_fuselage as rf
from .blade import tau, xi
from .modal import S, phi
from .to_casadi import function

#: (elastomer, kinematics) pairs that are emitted.
VARIANTS = tuple((e, k) for e in rf.ELASTOMERS for k in rf.KINEMATICS)

_SYMBOLS = {
    str(s): s
    for s in (rf.omega1, rf.Psi1, rf.Phi1, rf.xi_h, rf.I_x, rf.I_y, rf.K_x, rf.K_y, rf.C_x, rf.C_y,
              rf.cstar, blade.alpha3, blade.alpha5, blade.alpha7, rf.fhat, rf.hhat, rf.epshat)
}

#: Named scalar parameters of the time-domain functions, in the order of ``p``
#: (``contract.TIME_PARAMETERS``). Linear elastomer: ``cstar``; nonlinear:
#: ``alpha3, alpha5, alpha7, fhat, hhat, epshat``; the others are shared
#: (section 3 symbols).
PARAMETERS = tuple(_SYMBOLS[name] for name in contract.TIME_PARAMETERS)

#: Name of an emitted function, e.g. ``rotor_fuselage_nonlinear_elastomer_nonlinear_kinematics_dae``.
function_name = contract.time_function


def state_symbols(N):
    """Plain symbols ``(q, qd, qdd)`` for ``Y``, ``Y'``, ``Y''`` (``N + 2`` each)."""
    n = N + 2
    return tuple(sp.Matrix(sp.symbols(f"{name}_0:{n}", real=True)) for name in ("q", "qd", "qdd"))


def _to_plain(expr, coordinates, q, qd, qdd):
    """Replace ``Y(tau)`` and its derivatives by the plain state symbols."""
    rule = {}
    for i, c in enumerate(coordinates):
        rule[c.diff(tau, 2)] = qdd[i]
        rule[c.diff(tau)] = qd[i]
    expr = expr.subs(rule)
    return expr.subs({c: q[i] for i, c in enumerate(coordinates)})


@lru_cache(maxsize=None)
def mass_and_forcing(N, elastomer="nonlinear", kinematics="nonlinear"):
    """``(M, F, rotating)``: ``EOM = M Y'' - F`` in the plain state symbols.

    ``rotating`` is the ``RotatingFrameEquations`` they come from. Raises
    ``ValueError`` if an equation is not linear in the accelerations.
    """
    rotating = rf.rotating_frame_equations(N, elastomer, kinematics)
    q, qd, qdd = state_symbols(N)
    eom = sp.Matrix([_to_plain(e, rotating.coordinates, q, qd, qdd) for e in rotating.equations])
    M = eom.jacobian(qdd)
    if any(sp.expand(entry) != 0 for a in qdd for entry in M.diff(a)):
        raise ValueError("the equations of motion are not linear in the accelerations")
    F = -eom.subs({a: 0 for a in qdd})
    return M.applyfunc(sp.expand), F.applyfunc(sp.expand), rotating


def _second_order(expr, coordinates):
    """Terms of ``expr`` up to second order in the coordinates and their derivatives."""
    eps = sp.Symbol("epsilon")
    scaled = sp.expand(expr.subs({c: eps * c for c in coordinates}).doit())
    return sum(scaled.coeff(eps, k) for k in range(3))


@lru_cache(maxsize=None)
def jacobi_integral(N, elastomer="nonlinear", kinematics="nonlinear"):
    """``h = sum_q q' dL/dq' - L`` in the plain state symbols (mode substitutions applied)."""
    rotating = rf.rotating_frame_equations(N, elastomer, kinematics)
    T, V = rotating.energies
    if kinematics == "linear":
        T = _second_order(T, rotating.coordinates)
    L = T - V
    h = sum(c.diff(tau) * L.diff(c.diff(tau)) for c in rotating.coordinates) - L
    h = sp.expand(h.subs(rf.mode_substitutions(rotating.modal)))
    q, qd, qdd = state_symbols(N)
    return sp.expand(_to_plain(h, rotating.coordinates, q, qd, qdd))


def modal_integral_symbols(N):
    """The modal integral symbols ``J[...]`` in registry order (shared by all variants)."""
    orders = {tuple(rf.rotating_frame_equations(N, e, k).modal.integrands) for e, k in VARIANTS}
    if len(orders) != 1:
        raise ValueError(f"the variants use different modal integrals: {orders}")
    return orders.pop()


def modal_integrand_function(N):
    """``modal_integrands(xi, phi, dphi, ddphi, S) -> J``, the integrands in registry order."""
    registry = rf.rotating_frame_equations(N, *VARIANTS[0]).modal.integrands
    slots = sp.symbols("phi_ dphi ddphi S_", real=True)
    rule = {phi.diff(xi, 2): slots[2], phi.diff(xi): slots[1], phi: slots[0], S: slots[3]}
    integrands = [registry[j].subs(rule) for j in modal_integral_symbols(N)]
    return function(
        contract.MODAL_INTEGRANDS,
        [("xi", [xi]), ("phi", [slots[0]]), ("dphi", [slots[1]]), ("ddphi", [slots[2]]), ("S", [slots[3]])],
        [("J", sp.Matrix(integrands))],
    )


def _parameter_vector(N):
    return sp.Matrix(list(PARAMETERS) + list(modal_integral_symbols(N)))


def variant_functions(N, elastomer, kinematics):
    """``(mass, forcing, dae, energy)`` CasADi functions of one variant (SX, CSE'd)."""
    M, F, _ = mass_and_forcing(N, elastomer, kinematics)
    q, qd, _ = state_symbols(N)
    p = _parameter_vector(N)
    t = sp.Matrix([tau])
    name = lambda part: function_name(elastomer, kinematics, part)  # noqa: E731
    mass = function(name("mass"), [("tau", t), ("q", q), ("p", p)], [("M", M)])
    forcing = function(name("forcing"), [("tau", t), ("q", q), ("qd", qd), ("p", p)], [("F", F)])
    energy = function(name("energy"), [("tau", t), ("q", q), ("qd", qd), ("p", p)], [("h", [jacobi_integral(N, elastomer, kinematics)])])
    n = N + 2
    T = ca.SX.sym("t")
    x = ca.SX.sym("x", 2 * n)
    z = ca.SX.sym("z", n)
    P = ca.SX.sym("p", p.rows)
    alg = ca.mtimes(mass(T, x[:n], P), z) - forcing(T, x[:n], x[n:], P)
    dae = ca.Function(
        name("dae"), [T, x, z, P, ca.SX(0, 1)], [ca.vertcat(x[n:], z), alg, ca.SX(0, 1), ca.SX(0, 1)],
        ca.dyn_in(), ca.dyn_out(),
    )
    return mass, forcing, dae, energy


def functions(settings):
    """The time-domain functions, their Jacobians and the parameter layout, with a docstring each."""
    N = settings["blades"]
    J = modal_integral_symbols(N)
    names = ", ".join(str(j) for j in J)
    out = [
        (
            modal_integrand_function(N),
            "Integrands of the modal integrals J of the time-domain equations at xi for a mode with values "
            f"phi, phi', phi'' and S = int_0^xi phi'^2; J = ({names}).",
        ),
        (
            function(
                contract.TIME_PARAMETER_PACKER,
                [(str(s), [s]) for s in PARAMETERS] + [("J", sp.Matrix(list(J)))],
                [("p", _parameter_vector(N))],
            ),
            "Packs the named parameters and the modal integrals J into the parameter vector p of the "
            "rotor_fuselage_*_kinematics_* functions (its input list is the layout of p).",
        ),
    ]
    docs = {
        "mass": "mass matrix M(tau, q) of M Y'' = F",
        "forcing": "forcing F(tau, q, qd) of M Y'' = F",
        "dae": "IDAS residual: x = (Y, Y'), z = Y'', ode = (Y', z), alg = M z - F",
        "energy": "Jacobi integral h = sum q' dL/dq' - L (constant with the fuselage locked and no damping)",
    }
    for elastomer, kinematics in VARIANTS:
        parts = dict(zip(contract.TIME_PARTS, variant_functions(N, elastomer, kinematics)))
        what = f"{elastomer} elastomer, {kinematics} kinematics; Y = (z_0..z_{N - 1}, theta_y, theta_x), tau = Omega t"
        for part, f in parts.items():
            out.append((f, f"Time domain, {what}: {docs[part]}."))
            if part in contract.TIME_PARTS_WITH_JACOBIAN:
                out.append((f.jacobian(), f"Jacobian of {f.name()} (for IDAS/CVODES with the compiled library)."))
    return out
