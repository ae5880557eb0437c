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

Every emitted function takes one parameter vector ``p`` packed by
``rotor_fuselage_time_parameters`` from the shared scalars
(``contract.TIME_SHARED_PARAMETERS``), each blade's own scalars
(``contract.TIME_BLADE_PARAMETERS``, one column of ``N`` entries each) and
each blade's modal integrals (the matrix ``J``, one column per blade, rows in
the order of ``modal_integrands``): blade ``k`` has its own mode, its own
``omega_e`` and its own elastomer coefficients (dissimilar blades, spec
section 5). The manifest records the layout (``contract.TIME_PARAMETER_LAYOUT``),
so the runtime never assumes an order.

Variants (``VARIANTS``): elastomer ``linear`` (``K_eq``, ``C_eq`` through
``cstar``) or ``nonlinear`` (the full law with the ``tanh`` Coulomb element,
width ``epshat = eps/(L Omega)``); kinematics ``nonlinear`` (full Lagrange
result) or ``linear`` (linearised, elastomer kept nonlinear); the nonlinear
elastomer's spring also with the ``tangent`` extrapolation beyond
``|Delta_k| > xhat_c = x_c/L`` (``EXTRAPOLATED_VARIANTS``, named
``..._nonlinear_tangent_elastomer_...``; a ``Piecewise`` of the tangent
energy, emitted as CasADi ``if_else``; ``xhat_c`` is an entry of ``p``, which
the polynomial variants do not read). For each the mass matrix, the forcing, the DAE residual in CasADi's ``(t, x, z, p, u) ->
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
from . import blade, hub_xy
from . import rotor_fuselage as rf
from .blade import tau, xi
from .modal import S, phi
from .modal import blade_symbol as modal_blade_symbol
from .to_casadi import function

#: (elastomer, kinematics) pairs that are emitted with the polynomial spring.
VARIANTS = tuple((e, k) for e in rf.ELASTOMERS for k in rf.KINEMATICS)

#: (elastomer, kinematics, extrapolation) of every emitted variant: ``VARIANTS``
#: with the polynomial, and the laws of ``contract.TIME_EXTRAPOLATED_LAWS``
#: with each other extrapolation.
EXTRAPOLATED_VARIANTS = tuple((e, k, "polynomial") for e, k in VARIANTS) + tuple(
    (e, k, x) for x in contract.EXTRAPOLATIONS if x != "polynomial" for e, k in VARIANTS if e in contract.TIME_EXTRAPOLATED_LAWS
)


_SHARED = {str(s): s for s in (rf.xi_h, rf.I_x, rf.I_y, rf.K_x, rf.K_y, rf.C_x, rf.C_y, rf.epshat, blade.xhat_c, hub_xy.mu_x,
                               hub_xy.mu_y, hub_xy.kappa_x, hub_xy.kappa_y, hub_xy.gamma_x, hub_xy.gamma_y)}


def shared_parameters(support="pitch_roll"):
    """The shared scalar parameters of the time-domain functions, in the order of ``p`` (``contract.TIME_SUPPORT_SHARED``)."""
    return tuple(_SHARED[name] for name in contract.TIME_SUPPORT_SHARED[support])


def blade_parameters(N):
    """``{name: (blade 0's symbol, .., blade N-1's)}`` of ``contract.TIME_BLADE_PARAMETERS``."""
    return {name: tuple(rf.blade_parameters(k)[name] for k in range(N)) for name in contract.TIME_BLADE_PARAMETERS}


def blade_integrals(N, support="pitch_roll"):
    """The modal integrals of every blade: ``(J_0[..] in registry order, .., J_{N-1}[..])``."""
    return tuple(tuple(modal_blade_symbol(j, k) for j in modal_integral_symbols(N, support)) for k in range(N))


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


def accelerations_form(rotating):
    """``(M, F)`` of ``EOM = M Y'' - F`` of any ``RotatingFrameEquations`` in the plain state symbols.

    Raises ``ValueError`` if an equation is not linear in the accelerations.
    """
    q, qd, qdd = state_symbols(rotating.N)
    eom = sp.Matrix([_to_plain(e, rotating.coordinates, q, qd, qdd) for e in rotating.equations])
    M = eom.jacobian(qdd)
    if any(sp.expand(entry) != 0 for a in qdd for entry in M.diff(a)):
        raise ValueError("the equations of motion are not linear in the accelerations")
    F = -eom.subs({a: 0 for a in qdd})
    return M.applyfunc(sp.expand), F.applyfunc(sp.expand)


@lru_cache(maxsize=None)
def mass_and_forcing(N, elastomer="nonlinear", kinematics="nonlinear", extrapolation="polynomial", support="pitch_roll"):
    """``(M, F, rotating)``: ``EOM = M Y'' - F`` in the plain state symbols (:func:`accelerations_form`).

    ``rotating`` is the ``RotatingFrameEquations`` they come from.
    """
    rotating = rf.rotating_frame_equations(N, elastomer, kinematics, extrapolation=extrapolation, support=support)
    return (*accelerations_form(rotating), rotating)


def _second_order(expr, coordinates):
    """Terms of ``expr`` up to second order in the coordinates and their derivatives."""
    eps = sp.Symbol("epsilon")
    scaled = sp.expand(expr.subs({c: eps * c for c in coordinates}).doit())
    return sum(scaled.coeff(eps, k) for k in range(3))


@lru_cache(maxsize=None)
def jacobi_integral(N, elastomer="nonlinear", kinematics="nonlinear", extrapolation="polynomial", support="pitch_roll"):
    """``h = sum_q q' dL/dq' - L`` in the plain state symbols (mode substitutions applied)."""
    rotating = rf.rotating_frame_equations(N, elastomer, kinematics, extrapolation=extrapolation, support=support)
    T, V = rotating.energies
    if kinematics == "linear":
        T = _second_order(T, rotating.coordinates)
    L = T - V
    h = sum(c.diff(tau) * L.diff(c.diff(tau)) for c in rotating.coordinates) - L
    h = sp.expand(h.xreplace(rf.mode_substitutions(rotating.modal, N)))
    q, qd, qdd = state_symbols(N)
    return sp.expand(_to_plain(h, rotating.coordinates, q, qd, qdd))


def modal_integral_symbols(N, support="pitch_roll"):
    """The modal integral symbols ``J[...]`` in registry order (shared by all variants, ``EXTRAPOLATED_VARIANTS``)."""
    orders = {tuple(rf.rotating_frame_equations(N, e, k, extrapolation=x, support=support).modal.integrands)
              for e, k, x in EXTRAPOLATED_VARIANTS}
    if len(orders) != 1:
        raise ValueError(f"the variants use different modal integrals: {orders}")
    return orders.pop()


def modal_integrand_function(N, support="pitch_roll"):
    """``modal_integrands(xi, phi, dphi, ddphi, S) -> J``, the integrands in registry order."""
    elastomer, kinematics, extrapolation = EXTRAPOLATED_VARIANTS[0]
    registry = rf.rotating_frame_equations(N, elastomer, kinematics, extrapolation=extrapolation, support=support).modal.integrands
    slots = sp.symbols("phi_ dphi ddphi S_", real=True)
    rule = {phi.diff(xi, 2): slots[2], phi.diff(xi): slots[1], phi: slots[0], S: slots[3]}
    integrands = [registry[j].subs(rule) for j in modal_integral_symbols(N, support)]
    return function(
        contract.MODAL_INTEGRANDS,
        [("xi", [xi]), ("phi", [slots[0]]), ("dphi", [slots[1]]), ("ddphi", [slots[2]]), ("S", [slots[3]])],
        [("J", sp.Matrix(integrands))],
    )


def parameter_symbols(N, support="pitch_roll"):
    """The entries of ``p`` in order: shared scalars, each per-blade scalar for blades ``0 .. N-1``, each blade's ``J``."""
    per_blade = [s for symbols in blade_parameters(N).values() for s in symbols]
    return [*shared_parameters(support), *per_blade, *(j for own in blade_integrals(N, support) for j in own)]


def _parameter_vector(N, support="pitch_roll"):
    return sp.Matrix(parameter_symbols(N, support))


def parameter_layout(N, support="pitch_roll"):
    """The manifest's record of ``p`` (``contract.TIME_PARAMETER_LAYOUT``)."""
    return {
        "shared": list(contract.TIME_SUPPORT_SHARED[support]),
        "per_blade": list(contract.TIME_BLADE_PARAMETERS),
        "modal_integrals": [str(j) for j in modal_integral_symbols(N, support)],
        "p": [str(s) for s in parameter_symbols(N, support)],
    }


def state_functions(name, M, F, p, energy=None):
    """``(mass, forcing, dae[, energy])`` CasADi functions (SX, CSE'd) of ``M Y'' = F`` with parameters ``p``.

    ``name(part)`` names each; ``energy`` is an expression of ``(tau, q, qd, p)``.
    The DAE is CasADi's ``(t, x, z, p, u) -> (ode, alg, quad, zero)`` with
    ``x = (Y, Y')``, ``z = Y''``: ``ode = (Y', z)``, ``alg = M z - F``.
    """
    n = M.rows
    q, qd, _ = state_symbols(n - 2)
    t = sp.Matrix([tau])
    mass = function(name("mass"), [("tau", t), ("q", q), ("p", p)], [("M", M)])
    forcing = function(name("forcing"), [("tau", t), ("q", q), ("qd", qd), ("p", p)], [("F", F)])
    T = ca.SX.sym("t")
    x = ca.SX.sym("x", 2 * n)
    z = ca.SX.sym("z", n)
    P = ca.SX.sym("p", p.rows)
    alg = ca.mtimes(mass(T, x[:n], P), z) - forcing(T, x[:n], x[n:], P)
    dae = ca.Function(
        name("dae"), [T, x, z, P, ca.SX(0, 1)], [ca.vertcat(x[n:], z), alg, ca.SX(0, 1), ca.SX(0, 1)],
        ca.dyn_in(), ca.dyn_out(),
    )
    if energy is None:
        return mass, forcing, dae
    return mass, forcing, dae, function(name("energy"), [("tau", t), ("q", q), ("qd", qd), ("p", p)], [("h", [energy])])


def variant_functions(N, elastomer, kinematics, extrapolation="polynomial", support="pitch_roll"):
    """``(mass, forcing, dae, energy)`` CasADi functions of one variant (SX, CSE'd)."""
    M, F, _ = mass_and_forcing(N, elastomer, kinematics, extrapolation, support)
    name = lambda part: function_name(elastomer, kinematics, part, extrapolation)  # noqa: E731
    energy = jacobi_integral(N, elastomer, kinematics, extrapolation, support)
    return state_functions(name, M, F, _parameter_vector(N, support), energy)


def functions(settings):
    """The time-domain functions, their Jacobians and the parameter layout, with a docstring each."""
    N, support = settings["blades"], settings["support"]
    J = modal_integral_symbols(N, support)
    names = ", ".join(str(j) for j in J)
    out = [
        (
            modal_integrand_function(N, support),
            "Integrands of the modal integrals J of the time-domain equations at xi for a mode with values "
            f"phi, phi', phi'' and S = int_0^xi phi'^2; J = ({names}).",
        ),
        (
            function(
                contract.TIME_PARAMETER_PACKER,
                [(str(s), [s]) for s in shared_parameters(support)]
                + [(name, sp.Matrix(symbols)) for name, symbols in blade_parameters(N).items()]
                + [(contract.TIME_MODAL_INTEGRALS, sp.Matrix(blade_integrals(N, support)).T)],
                [("p", _parameter_vector(N, support))],
            ),
            f"Packs the shared parameters, the per-blade parameters (a column of {N}, blade k = 0..{N - 1} at "
            f"psi_k = tau + 2 pi k/{N}) and the blades' modal integrals J (one column per blade) into the "
            "parameter vector p of the rotor_fuselage_*_kinematics_* functions (layout: manifest time_parameters).",
        ),
    ]
    docs = {
        "mass": "mass matrix M(tau, q) of M Y'' = F",
        "forcing": "forcing F(tau, q, qd) of M Y'' = F",
        "dae": "IDAS residual: x = (Y, Y'), z = Y'', ode = (Y', z), alg = M z - F",
        "energy": "Jacobi integral h = sum q' dL/dq' - L (constant with the fuselage locked and no damping)",
    }
    support_state = {"pitch_roll": "theta_y, theta_x", "hub_xy": "x/L, y/L"}[support]
    for elastomer, kinematics, extrapolation in EXTRAPOLATED_VARIANTS:
        parts = dict(zip(contract.TIME_PARTS, variant_functions(N, elastomer, kinematics, extrapolation, support)))
        law = elastomer if extrapolation == "polynomial" else f"{elastomer} ({extrapolation} beyond xhat_c = x_c/L)"
        what = f"{law} elastomer, {kinematics} kinematics; Y = (z_0..z_{N - 1}, {support_state}), tau = Omega t"
        for part, f in parts.items():
            out.append((f, f"Time domain, {what}: {docs[part]}."))
            if part in contract.TIME_PARTS_WITH_JACOBIAN:
                out.append((f.jacobian(), f"Jacobian of {f.name()} (for IDAS/CVODES with the compiled library)."))
    return out
