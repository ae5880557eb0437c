"""The rotor on a fuselage that pitches and rolls on its landing gear.

Energies (nondimensional, spec sections 3-5):

- ``N`` blades at azimuths ``psi_k = tau + 2 pi k/N``, ``k = 0 .. N-1``, each
  deflected in its own first rotating lag mode ``v_k = phi_k(xi) z_k`` with
  foreshortening; kinetic energy written in full
  (``blade.kinetic_energy_density``) with the hub moved in the rotor plane by
  the fuselage: ``h = xi_h (theta_y, -theta_x)`` (pitch moves the hub forward,
  roll sideways; the rotor plane does not tilt). Bending
  ``alpha/2 int phi_k''^2 z_k^2``.
- Fuselage about its c.g.: ``1/2 (I_x - N xi_h^2) theta_x'^2 + 1/2 (I_y - N xi_h^2) theta_y'^2``
  (``I_x``, ``I_y`` are the totals with the blades carried bodily by the hub),
  landing gear ``1/2 K_x theta_x^2 + 1/2 K_y theta_y^2``, dissipation
  ``1/2 C_x theta_x'^2 + 1/2 C_y theta_y'^2``. Or (``support = "hub_xy"``)
  the hub translating by ``(x, y)`` (over ``L``) on springs and dampers,
  ``hub_xy.nondimensional_energies``; the coordinates are then
  ``(z_0 .. z_{N-1}, x, y)``.
- Elastomer of blade ``k`` on ``Delta_k = Psi1_k z_k``, selectable (``ELASTOMERS``):
  ``"linear"``, the equivalent elements, energy ``1/2 khat_k Delta_k^2`` and
  dissipation ``1/2 cstar_k Delta_k'^2`` with ``cstar_k = C_eq,k/(m Omega L)``;
  ``"nonlinear"``, the full law of spec section 1 on ``D_k = L Delta_k``:
  spring energy ``blade.elastomer_spring_energy(Delta_k, order, extrapolation)``
  with blade ``k``'s ``khat_k, alpha3_k, alpha5_k, alpha7_k`` (``extrapolation``
  ``"polynomial"``, or ``"tangent"``: beyond ``|Delta_k| > xhat_c = x_c/L``
  the polynomial's tangent at ``+-xhat_c``, spec section 5; ``xhat_c`` is
  shared by the blades), the hysteretic element as
  dissipation ``1/2 hhat_k Delta_k'^2`` with ``hhat_k = (h1_k/omega_e,k)/(m Omega L)``,
  and the Coulomb element as the generalized force
  ``Q_k = -fhat_k tanh(Delta_k'/epshat) dDelta_k/dq``, ``fhat_k = F_k/(m Omega^2 L^2)``:
  ``sgn(Ddot)`` regularised as ``tanh(Ddot/eps)``, ``epshat = eps/(L Omega)``
  (``Ddot/eps = Delta'/epshat``).
- ``kinematics="linear"`` linearises everything but the elastomer (the
  elastomer nonlinearity alone); ``"nonlinear"`` keeps the full Lagrange result.

Dissimilar blades (spec section 5): every blade has its own symbols
(:func:`blade_parameters`: ``omega1_k, Psi1_k, Phi1_k, khat_k, cstar_k,
alpha3_k .. hhat_k``) and its own modal integrals ``J_k[...]``
(``modal.blade_symbol``), so that a blade with another elastomer stiffness or
damping has its own mode and its own law. :func:`identical_blades` maps them
all back to the common symbols (``omega1``, ``J[...]``, ...): the linear
multiblade model is derived for identical blades through it.

Lagrange's equations, one per coordinate ``q``::

    EOM = d/dtau dT/dq' - dT/dq + dV/dq + dR/dq' - Q_q = 0

Each blade's mode is mass-normalised (``int phi_k^2 = 1``) and is its first
rotating mode, so its Rayleigh quotient gives ``omega1_k^2 = alpha int phi_k''^2 +
1/2 int (1 - xi^2) phi_k'^2 - int phi_k^2 + khat_k Psi1_k^2``; both facts are
substituted so that the equations read in ``omega1_k``.
"""

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from ..runtime.contract import EXTRAPOLATIONS, KINEMATICS, LAWS
from . import blade, hub_xy
from .blade import alpha, alpha3, alpha5, alpha7, khat, tau, xi
from .modal import ModalIntegrals, blade_symbol, mode_deflection, phi

xi_h, I_x, I_y, K_x, K_y, C_x, C_y = sp.symbols("xi_h I_x I_y K_x K_y C_x C_y", positive=True)
Psi1, Phi1 = sp.symbols("Psi1 Phi1", real=True)
cstar, omega1 = sp.symbols("cstar omega1", positive=True)
fhat, hhat, epshat = sp.symbols("fhat hhat epshat", positive=True)

#: Elastomer laws and kinematics of ``rotating_frame_equations`` (``contract.LAWS``, ``contract.KINEMATICS``).
ELASTOMERS = LAWS

theta_x, theta_y = sp.Function("theta_x")(tau), sp.Function("theta_y")(tau)

#: The parameters every blade has of its own, as the common symbols of
#: identical blades: its mode (``omega1, Psi1, Phi1``) and its elastomer
#: (``khat``, which the Rayleigh quotient absorbs into ``omega1``; ``cstar``
#: of the linear law; ``alpha3 .. hhat`` of the nonlinear law).
BLADE_PARAMETERS = {
    "omega1": omega1, "Psi1": Psi1, "Phi1": Phi1, "khat": khat, "cstar": cstar,
    "alpha3": alpha3, "alpha5": alpha5, "alpha7": alpha7, "fhat": fhat, "hhat": hhat,
}


@lru_cache(maxsize=None)
def blade_parameters(k):
    """Blade ``k``'s own symbols ``<name>_k`` of ``BLADE_PARAMETERS``, name -> symbol.

    A frequency is positive, the mode's ``Psi1_k``, ``Phi1_k`` real; an
    elastomer coefficient is nonnegative (``0``: the damper, or the
    elastomer, is gone).
    """
    out = {}
    for name, common in BLADE_PARAMETERS.items():
        kind = {"positive": True} if name == "omega1" else {"real": True} if name in ("Psi1", "Phi1") else {"nonnegative": True}
        out[name] = sp.Symbol(f"{common.name}_{k}", **kind)
    return out


def blade_rule(k, modal):
    """Common symbols -> blade ``k``'s own: its parameters and its modal integrals ``J_k``."""
    own = blade_parameters(k)
    return {**{common: own[name] for name, common in BLADE_PARAMETERS.items()}, **modal.for_blade(k)}


def identical_blades(N, modal):
    """Every blade's own symbols -> the common ones (``omega1_k -> omega1``, ``J_k[..] -> J[..]``): identical blades."""
    rule = {}
    for k in range(N):
        rule.update({own: common for common, own in blade_rule(k, modal).items()})
    return rule


def azimuth(k, N):
    """``psi_k = tau + 2 pi k/N`` of blade ``k = 0 .. N-1``."""
    return tau + 2 * sp.pi * sp.Integer(k) / N


def hub_position():
    """Hub displacement in the rotor plane, fixed axes: ``xi_h (theta_y, -theta_x)``."""
    return (xi_h * theta_y, -xi_h * theta_x)


def lag_coordinates(N):
    """``z_k(tau)``, the modal lag coordinate of each blade."""
    return [sp.Function(f"z_{k}")(tau) for k in range(N)]


def lagrange_equations(T, V, R, coordinates):
    """``d/dtau dT/dq' - dT/dq + dV/dq + dR/dq'`` for each coordinate ``q``."""
    equations = []
    for q in coordinates:
        q_t = q.diff(tau)
        eom = T.diff(q_t).diff(tau) - T.diff(q) + V.diff(q) + R.diff(q_t)
        equations.append(sp.expand(eom))
    return equations


@dataclass(frozen=True)
class RotatingFrameEquations:
    """Equations ``EOM_i = 0`` of the blades (rotating frame) and the fuselage.

    ``coordinates`` are ``(z_0 .. z_{N-1}, theta_y, theta_x)``; ``modal`` is the
    registry of the modal integrals (blade ``k``'s are its symbols
    ``J_k[...]``); the equations are in every blade's own symbols
    (:func:`blade_parameters`).
    """

    N: int
    coordinates: tuple
    equations: tuple
    modal: ModalIntegrals
    elastomer: str = "linear"
    kinematics: str = "nonlinear"
    #: ``(T, V)`` before the mode substitutions: kinetic and potential energy
    #: (the elastomer spring included), for energy integrals.
    energies: tuple = ()
    #: The nonlinear spring beyond the calibrated deflection (``contract.EXTRAPOLATIONS``).
    extrapolation: str = "polynomial"


def elastomer_terms(delta, elastomer="linear", order=7, extrapolation="polynomial"):
    """Energy ``V``, dissipation ``R`` and force ``Q`` along ``Delta`` of one elastomer (common symbols).

    ``delta`` is the deformation ``Delta(tau)``; see the module docstring for
    the two laws (``extrapolation``: the nonlinear spring's beyond ``xhat_c``). ``Q`` is the non-conservative force that is not derived from
    ``R`` (the Coulomb element), to be applied through ``dDelta/dq``. Blade
    ``k``'s terms are these with :func:`blade_rule`.
    """
    rate = delta.diff(tau)
    if elastomer == "linear":
        return blade.elastomer_spring_energy(delta, order=1), cstar / 2 * rate**2, sp.Integer(0)
    if elastomer == "nonlinear":
        spring = blade.elastomer_spring_energy(delta, order, extrapolation)
        return spring, hhat / 2 * rate**2, -fhat * sp.tanh(rate / epshat)
    raise ValueError(f"elastomer must be one of {ELASTOMERS}, got {elastomer!r}")


def support_parts(N, support):
    """``(hub position, (T, V, R), coordinates)`` of the support of ``N`` blades: ``"pitch_roll"`` (the fuselage) or ``"hub_xy"`` (over ``L``)."""
    if support == "pitch_roll":
        T = (I_x - N * xi_h**2) / 2 * theta_x.diff(tau) ** 2 + (I_y - N * xi_h**2) / 2 * theta_y.diff(tau) ** 2
        V = K_x / 2 * theta_x**2 + K_y / 2 * theta_y**2
        R = C_x / 2 * theta_x.diff(tau) ** 2 + C_y / 2 * theta_y.diff(tau) ** 2
        return hub_position(), (T, V, R), (theta_y, theta_x)
    if support == "hub_xy":
        return hub_xy.hub_position(), hub_xy.nondimensional_energies(), hub_xy.COORDINATES
    raise ValueError(f"support must be pitch_roll or hub_xy, got {support!r}")


@lru_cache(maxsize=None)
def rotating_frame_equations(N, elastomer="linear", kinematics="nonlinear", order=7, extrapolation="polynomial", support="pitch_roll"):
    """Lagrange's equations of the ``N``-blade rotor on the fuselage (``support = "pitch_roll"``) or the translating hub (``"hub_xy"``).

    ``elastomer`` (``"linear"`` or ``"nonlinear"``), ``kinematics``
    (``"nonlinear"`` or ``"linear"``) and the spring ``order`` (3, 5 or 7, the
    nonlinear law only) and its ``extrapolation`` beyond ``xhat_c``
    (``contract.EXTRAPOLATIONS``; the nonlinear law only) as in the module docstring. The elastomer's terms are
    added after the kinematic ones are (optionally) linearised.
    """
    if N < 3:
        raise ValueError(f"the number of blades N must be at least 3, got {N}")
    if elastomer not in ELASTOMERS:
        raise ValueError(f"elastomer must be one of {ELASTOMERS}, got {elastomer!r}")
    if kinematics not in KINEMATICS:
        raise ValueError(f"kinematics must be one of {KINEMATICS}, got {kinematics!r}")
    if order not in (3, 5, 7):
        raise ValueError(f"order must be 3, 5 or 7, got {order!r}")
    if extrapolation not in EXTRAPOLATIONS or (extrapolation != "polynomial" and elastomer != "nonlinear"):
        raise ValueError(f"extrapolation must be one of {EXTRAPOLATIONS} (not polynomial: the nonlinear elastomer only), got {extrapolation!r}")
    modal = ModalIntegrals()
    hub, (T, V, R), support_coordinates = support_parts(N, support)
    z = lag_coordinates(N)
    V_e, R_e, forces = sp.Integer(0), sp.Integer(0), []
    for k, z_k in enumerate(z):
        v, u = mode_deflection(z_k)
        kinetic = modal.integrate(blade.kinetic_energy_density(v, u, azimuth(k, N), hub))
        bending = modal.integrate(blade.bending_energy_density(v))
        own = blade_rule(k, modal)  # blade k deflects in its own mode: its integrals J_k, its parameters
        T += kinetic.xreplace(own)
        V += bending.xreplace(own)
        delta = Psi1 * z_k
        energy, dissipation, force = (term.xreplace(own) for term in elastomer_terms(delta, elastomer, order, extrapolation))
        delta = delta.xreplace(own)
        V_e += energy
        R_e += dissipation
        forces.append((force, delta))
    coordinates = (*z, *support_coordinates)
    equations = lagrange_equations(T, V, R, coordinates)
    if kinematics == "linear":
        equations = [linearize(e, coordinates) for e in equations]
    for i, (e, q) in enumerate(zip(lagrange_equations(sp.Integer(0), V_e, R_e, coordinates), coordinates)):
        equations[i] = equations[i] + e - sum(f * delta.diff(q) for f, delta in forces)
    equations = [sp.expand(e.xreplace(mode_substitutions(modal, N))) for e in equations]
    return RotatingFrameEquations(N, coordinates, tuple(equations), modal, elastomer, kinematics, (T, V + V_e), extrapolation)


def mode_substitutions(modal, N):
    """Mass normalisation and the Rayleigh quotient of every blade's first rotating mode.

    Blade ``k``: ``J_k[phi^2] = 1``, ``J_k[phi] = Phi1_k`` and
    ``alpha J_k[phi''^2] = omega1_k^2 - khat_k Psi1_k^2 - J_k[(1 - xi^2) phi'^2/2] + 1``
    (a rule to apply at once, ``xreplace``).
    """
    bending = modal.symbol(phi.diff(xi, 2) ** 2)
    centrifugal = modal.symbol(sp.expand((1 - xi**2) / 2 * phi.diff(xi) ** 2))
    common = {
        bending: (omega1**2 - khat * Psi1**2 - centrifugal + 1) / alpha,
        modal.symbol(phi): Phi1,
        modal.symbol(phi**2): sp.Integer(1),
    }
    rules = {}
    for k in range(N):
        own = blade_rule(k, modal)
        rules.update({blade_symbol(j, k): value.xreplace(own) for j, value in common.items()})
    return rules


def linearize(expr, coordinates):
    """First-order part of ``expr`` in the coordinates and their derivatives.

    ``d/deps expr(eps q)`` at ``eps = 0``: the coefficient of ``eps`` for a
    polynomial, and the tangent of a smooth law such as ``tanh``.
    """
    eps = sp.Symbol("epsilon")
    scaled = expr.subs({q: eps * q for q in coordinates}).doit()
    return sp.expand(sp.expand(scaled).diff(eps).subs(eps, 0))


def multiblade_coordinates(N):
    """Fixed-frame coordinates ``z_0, z_c1, z_s1, .., z_d`` and the blade motions they make.

    ``z_k = z_0 + sum_m (z_cm cos(m psi_k) + z_sm sin(m psi_k)) [+ z_d (-1)^k]``
    for ``m = 1 .. (N-1)//2``; the differential ``z_d`` exists for even ``N``.
    """
    names = ["z_0"]
    for m in range(1, (N - 1) // 2 + 1):
        names += [f"z_c{m}", f"z_s{m}"]
    if N % 2 == 0:
        names.append("z_d")
    fixed = {name: sp.Function(name)(tau) for name in names}
    motions = []
    for k in range(N):
        psi = azimuth(k, N)
        z_k = fixed["z_0"]
        for m in range(1, (N - 1) // 2 + 1):
            z_k += fixed[f"z_c{m}"] * sp.cos(m * psi) + fixed[f"z_s{m}"] * sp.sin(m * psi)
        if N % 2 == 0:
            z_k += fixed["z_d"] * (-1) ** k
        motions.append(z_k)
    return fixed, motions


def _constant_in_azimuth(expr):
    """Reduce a trigonometric polynomial in ``tau`` that must be constant, and check it is."""
    c, s = sp.symbols("c s")
    reduced = sp.expand(sp.expand_trig(sp.expand(expr)).subs({sp.cos(tau): c, sp.sin(tau): s}))
    reduced = sp.expand(sp.rem(reduced, s**2 + c**2 - 1, s))
    if reduced.has(c, s):
        raise ValueError(f"multiblade projection left a periodic coefficient: {reduced}")
    return sp.nsimplify(reduced, rational=False) if reduced.has(sp.Float) else sp.simplify(reduced)


@lru_cache(maxsize=None)
def multiblade_equations(N, support="pitch_roll"):
    """Linear equations in ``X = (z_c, z_s, theta_y, theta_x)`` (``(z_c, z_s, x, y)`` on ``hub_xy``): ``M X'' + C X' + K X = 0``.

    The rotating-frame equations are linearised, ``z_k`` replaced by its
    multiblade expansion, and the blade equations projected with
    ``(2/N) sum_k cos(psi_k) EOM_k`` and ``(2/N) sum_k sin(psi_k) EOM_k``.
    Returns ``(M, C, K, others)`` where ``others`` are the coefficients of the
    collective, differential and higher cyclic coordinates in these four
    equations (all zero: they decouple).
    """
    return multiblade_projection(rotating_frame_equations(N, support=support))


def fixed_frame_equations(rotating):
    """The linearised equations of identical blades (:func:`identical_blades`) with ``z_k`` replaced by its multiblade expansion.

    Returns ``(fixed, equations)``: the fixed-frame coordinates of
    :func:`multiblade_coordinates` and one expanded equation per rotating
    coordinate (the ``N`` blades', then the support's), still periodic in ``tau``.
    """
    N = rotating.N
    same = identical_blades(N, rotating.modal)
    linear = [linearize(e.xreplace(same), rotating.coordinates) for e in rotating.equations]
    fixed, motions = multiblade_coordinates(N)
    blade_motion = dict(zip(rotating.coordinates[:N], motions))
    return fixed, [sp.expand(e.subs(blade_motion).doit()) for e in linear]


def coefficient_matrices(equations, X):
    """``M, C, K`` of linear equations in ``X(tau)``: the coefficients of ``X''``, ``X'``, ``X``, each constant in azimuth (checked)."""
    M, C, K = (sp.zeros(len(equations), len(X)) for _ in range(3))
    for i, e in enumerate(equations):
        e = sp.expand(e)
        for j, x in enumerate(X):
            M[i, j] = _constant_in_azimuth(e.coeff(x.diff(tau, 2)))
            C[i, j] = _constant_in_azimuth(e.coeff(x.diff(tau)))
            K[i, j] = _constant_in_azimuth(e.subs({x.diff(tau, 2): 0, x.diff(tau): 0}).coeff(x))
    return M, C, K


def multiblade_projection(rotating):
    """``multiblade_equations`` of any ``RotatingFrameEquations``: identical blades (:func:`identical_blades`), linearised first.

    The support's coordinates are those that follow the blades' in
    ``rotating.coordinates`` (``theta_y, theta_x`` here; the hub's ``x, y``
    of ``derive/hub_xy.py``): ``X = (z_c, z_s, support...)``.
    """
    N = rotating.N
    fixed, linear = fixed_frame_equations(rotating)
    psi = [azimuth(k, N) for k in range(N)]
    projected = [
        sp.Rational(2, N) * sum(sp.cos(p) * e for p, e in zip(psi, linear[:N])),
        sp.Rational(2, N) * sum(sp.sin(p) * e for p, e in zip(psi, linear[:N])),
        *linear[N:],
    ]
    X = [fixed["z_c1"], fixed["z_s1"], *rotating.coordinates[N:]]
    M, C, K = coefficient_matrices(projected, X)
    others = []
    for name, x in fixed.items():
        if x in X:
            continue
        for e in projected:
            for order in (2, 1):
                others.append(_constant_in_azimuth(sp.expand(e).coeff(x.diff(tau, order))))
            others.append(_constant_in_azimuth(sp.expand(e).subs({x.diff(tau, 2): 0, x.diff(tau): 0}).coeff(x)))
    return M, C, K, others
