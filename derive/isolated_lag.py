"""Nonlinear modal equations of the isolated rotating blade in lag (spec section 2).

The blade deflects in its first ``n`` rotating lag modes, ``v(xi, tau) = sum_i phi_i(xi) z_i(tau)``.
The modes are the Rayleigh-Ritz modes with the elastomer's *linear* stiffness ``K1``
(``runtime.blade_modes.rotating_modes`` at ``khat = K1/(m Omega^2 L)``): mass-normalised,
``int phi_i phi_j dxi = delta_ij``, with frequencies ``omega_i`` per rev (rotating frame,
rotational softening included) and elastomer deformations ``Psi_i = Delta[phi_i]``. In
these coordinates the Lagrangian (nondimensional, over ``m Omega^2 L^3``; ``' = d/dtau``) is::

    T = 1/2 sum_i z_i'^2
    V = 1/2 sum_i omega_i^2 z_i^2 + U(Delta) - 1/2 khat Delta^2,     Delta = sum_i Psi_i z_i
    U(Delta) = 1/2 khat Delta^2 - 1/4 alpha3 Delta^4 + 1/6 alpha5 Delta^6 - 1/8 alpha7 Delta^8

(``blade.elastomer_spring_energy``; its quadratic part ``1/2 khat Delta^2`` is already inside
``omega_i^2`` and is taken out again). Lagrange's equations
``d/dtau dL/dz_i' - dL/dz_i = 0`` give, with the identity mass matrix,::

    z_i'' + omega_i^2 z_i - alpha3 sum_jkl Gamma_ijkl z_j z_k z_l
                          + alpha5 sum_jklmn Gamma_ijklmn z_j z_k z_l z_m z_n
                          - alpha7 sum_j..p Gamma_ij..p z_j ... z_p = 0,

    Gamma_ij... = Psi_i Psi_j ...   (products of modal deformations),

i.e. ``z_i'' + omega_i^2 z_i + Psi_i U_nl'(Delta) = 0``. Only the spring is nonlinear here:
this is the isolated-blade model of the spec, in which the kinematic (foreshortening and
Coriolis) nonlinearities are left out, and the Coulomb and hysteretic elements too (the
oscillator is conservative).

On one mode (``n = 1``) the equation is the oscillator of ``multiple_scales``,
``z'' + w^2 z - a3 z^3 + a5 z^5 - a7 z^7 = 0`` with ``w = omega_1`` and
``a3 = alpha3 Psi1^4``, ``a5 = alpha5 Psi1^6``, ``a7 = alpha7 Psi1^8`` (read off the derived
equation by :func:`single_mode_coefficients`, not typed in).
"""

from functools import lru_cache

import sympy as sp
from sympy.physics.mechanics import LagrangesMethod, dynamicsymbols

from ..runtime import contract
from . import blade, multiple_scales
from .to_casadi import function

#: Largest number of modes for which the modal equations are emitted
#: (``isolated_lag_modal_1`` .. ``isolated_lag_modal_8``: as many as the default Ritz basis of ``Model.modes``).
N_MODES_MAX = contract.ISOLATED_LAG_MODES_MAX

#: Spring truncations (highest power of the force) of the frequency-amplitude relation.
ORDERS = contract.SPRING_ORDERS

_tau = dynamicsymbols._t  # the time of sympy.physics.mechanics, here tau = Omega t


def modal_symbols(n):
    """``(omega, Psi, z, zdot)``: lists of the ``n`` symbols ``omega_i``, ``Psi_i``, ``z_i``, ``zdot_i``."""
    return tuple(list(sp.symbols(f"{name}1:{n + 1}", real=True)) for name in ("omega", "Psi", "z", "zdot"))


@lru_cache(maxsize=None)
def modal_equations(n, order=7):
    """Accelerations ``z_i''`` of the ``n``-mode equations (module docstring), by Lagrange.

    ``order`` truncates the spring (3, 5 or 7; 1 leaves the linear modes). Returns
    ``(zddot, symbols)``: a column of ``n`` expressions in ``omega_i, Psi_i, alpha3, alpha5,
    alpha7, z_i`` and the tuple of :func:`modal_symbols`.
    """
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    omega, Psi, z, zdot = modal_symbols(n)
    q = dynamicsymbols(f"q1:{n + 1}")
    qd = [qi.diff(_tau) for qi in q]
    d = sp.Symbol("Delta", real=True)
    spring = blade.elastomer_spring_energy(d, order)
    # U - 1/2 khat Delta^2: the linear spring is part of omega_i^2 already
    nonlinear = sp.expand(spring - spring.coeff(blade.khat) * blade.khat)
    if nonlinear.has(blade.khat) or sp.expand(spring - nonlinear) != blade.khat * d**2 / 2:
        raise ArithmeticError(f"the linear elastomer spring did not separate from the spring energy {spring}")
    delta = sp.Add(*(p * qi for p, qi in zip(Psi, q)))
    T = sp.Rational(1, 2) * sum(v**2 for v in qd)
    V = sp.Rational(1, 2) * sum(w**2 * qi**2 for w, qi in zip(omega, q)) + nonlinear.subs(d, delta)
    lagrange = LagrangesMethod(T - V, q)
    lagrange.form_lagranges_equations()
    # EOM: M q'' - forcing = 0, with M the identity for mass-normalised modes
    if lagrange.mass_matrix != sp.eye(n):
        raise ArithmeticError(f"mass matrix of mass-normalised modes is not the identity: {lagrange.mass_matrix}")
    plain = {**{v: s for v, s in zip(qd, zdot)}, **{qi: s for qi, s in zip(q, z)}}
    zddot = sp.Matrix([f.xreplace(plain) for f in lagrange.forcing])
    return zddot, (omega, Psi, z, zdot)


def gamma_form(n, order=7):
    """The accelerations written out as sums of ``Gamma`` products (for tests and docs).

    ``z_i'' = -omega_i^2 z_i + alpha3 sum_jkl Psi_i Psi_j Psi_k Psi_l z_j z_k z_l - ...``,
    expanded; it must equal ``modal_equations(n, order)`` expanded.
    """
    omega, Psi, z, _ = modal_symbols(n)
    out = []
    for i in range(n):
        total = -omega[i] ** 2 * z[i]
        for power, sign, coefficient in ((3, 1, blade.alpha3), (5, -1, blade.alpha5), (7, 1, blade.alpha7)):
            if power > order:
                continue
            # sum over j, k, ... of Gamma_ij.. z_j z_k ... = Psi_i (sum_j Psi_j z_j)^power
            total += sign * coefficient * Psi[i] * sp.expand(sp.Add(*(p * zj for p, zj in zip(Psi, z))) ** power)
        out.append(sp.expand(total))
    return sp.Matrix(out)


@lru_cache(maxsize=None)
def single_mode_coefficients():
    """``(a3, a5, a7)`` of ``z'' + w^2 z - a3 z^3 + a5 z^5 - a7 z^7 = 0``, read off the 1-mode equation.

    Returns SymPy expressions in ``Psi1, alpha3, alpha5, alpha7``:
    ``alpha3 Psi1^4, alpha5 Psi1^6, alpha7 Psi1^8``.
    """
    (zddot,), (omega, _, (z,), _) = modal_equations(1)
    residual = sp.Poly(sp.expand(-zddot), z)  # z'' + residual = 0
    if residual.coeff_monomial(z) != omega[0] ** 2:
        raise ArithmeticError(f"linear term of the 1-mode equation is {residual.coeff_monomial(z)}, expected omega1^2")
    if any(residual.coeff_monomial(z**p) != 0 for p in (0, 2, 4, 6, 8)):
        raise ArithmeticError("the 1-mode equation has even powers of z")
    return (-residual.coeff_monomial(z**3), residual.coeff_monomial(z**5), -residual.coeff_monomial(z**7))


@lru_cache(maxsize=None)
def coupling_correction(n):
    """Leading shift of mode 1's frequency by its coupling to modes ``2 .. n``, per rev.

    Harmonic balance on the ``n``-mode equations with the cubic spring, to the first order
    in the other modes (the ``a3`` part of the single-mode result is not included):

    1. mode 1 alone, ``z_1 = A cos(theta)``, ``theta = w tau``, ``w = omega_1``;
    2. it forces every other mode through the spring, ``z_j'' + omega_j^2 z_j = G_j``
       (``G_j = alpha3 Psi_j Psi_1^3 A^3 cos^3(theta)``); the particular solution of each
       harmonic ``E^m``, ``E = exp(i theta)``, is ``G_jm E^m/(omega_j^2 - m^2 w^2)``;
    3. the responses act back on mode 1 through ``sum_j dz_1''/dz_j z_j``; its first
       harmonic ``H`` (coefficient of ``E``) changes ``-omega^2 A/2 = [z_1'']_E`` by
       ``d(omega^2) = -2 H/A``, i.e. ``d omega = -H/(A w)``.

    The result is ``-(3 alpha3^2 Psi_1^6 A^4/(2 w)) sum_j Psi_j^2 (9/16/(omega_j^2 - w^2)
    + 1/16/(omega_j^2 - 9 w^2))``; for ``omega_j >> w`` it is the static condensation of the
    other modes, an extra softening ``-3 S alpha3^2 Psi_1^6 z^5`` with
    ``S = sum_j Psi_j^2/omega_j^2``. Valid while no ``omega_j`` is near ``w`` or ``3 w``.
    Returns ``(d_omega, A)``: an expression in the symbols of :func:`modal_symbols` and
    ``alpha3``, and the amplitude symbol.
    """
    zddot, (omega, Psi, z, _) = modal_equations(n, order=3)
    A = sp.Symbol("A", positive=True)
    E = sp.Symbol("E")
    w = omega[0]
    base = {z[0]: A * (E + 1 / E) / 2, **{zj: 0 for zj in z[1:]}}
    shift = 0
    for j in range(1, n):
        forcing = sp.expand((zddot[j] + omega[j] ** 2 * z[j]).xreplace(base))
        response = sum(c * E**m / (omega[j] ** 2 - m**2 * w**2) for m, c in _harmonics(forcing, E).items())
        first = _harmonics(sp.diff(zddot[0], z[j]).xreplace(base) * response, E).get(1, 0)
        shift += sp.factor(-first / (A * w))  # one term per mode j
    return shift, A


def _harmonics(expr, E):
    """``{m: coefficient of E^m}`` of a Laurent polynomial in ``E``."""
    out = {}
    for term in sp.Add.make_args(sp.expand(expr)):
        coefficient, m = term.as_coeff_exponent(E)
        out[m] = out.get(m, 0) + coefficient
    return out


def functions(settings):
    """The ``casadi.Function`` objects of the isolated lag dynamics, with a docstring each.

    - ``isolated_lag_modal_<n>``, ``n = 1 .. N_MODES_MAX``: the accelerations of the
      ``n``-mode equations (7th-order spring; a truncation sets ``alpha5``/``alpha7`` to 0,
      which is exact because the equations are linear in them);
    - ``isolated_lag_coupling_<n>``, ``n = 2 .. N_MODES_MAX``: :func:`coupling_correction`;
    - ``isolated_lag_single_mode``: ``(a3, a5, a7)`` from ``Psi1`` and ``alpha3, alpha5, alpha7``;
    - ``isolated_lag_frequency_amplitude_<order>``, ``order = 3, 5, 7``: ``omega_N(A)`` per rev
      by multiple scales, ``A`` the first-harmonic amplitude of the modal coordinate;
    - ``isolated_lag_frequency_amplitude_published``: the source's printed ``omega_N(A)``.
    """
    del settings  # nothing of the isolated blade depends on the derivation settings
    alphas = [("alpha3", [blade.alpha3]), ("alpha5", [blade.alpha5]), ("alpha7", [blade.alpha7])]
    out = []
    for n in range(1, N_MODES_MAX + 1):
        zddot, (omega, Psi, z, zdot) = modal_equations(n)
        out.append(
            (
                function(
                    contract.isolated_lag_modal(n),
                    [("omega", omega), ("Psi", Psi), *alphas, ("z", z), ("zdot", zdot)],
                    [("zddot", zddot)],
                ),
                f"Accelerations z_i'' of the {n}-mode nonlinear lag equations of the isolated blade, "
                "z_i'' + omega_i^2 z_i + Psi_i dU_nl/dDelta = 0, Delta = sum Psi_i z_i "
                "(nondimensional, tau = Omega t, 7th-order spring, zdot unused: conservative).",
            )
        )
    for n in range(2, N_MODES_MAX + 1):
        shift, A = coupling_correction(n)
        omega, Psi, _, _ = modal_symbols(n)
        out.append(
            (
                function(contract.isolated_lag_coupling(n), [("omega", omega), ("Psi", Psi), alphas[0], ("A", [A])], [("d_omega", [shift])]),
                f"Leading shift (per rev, O(alpha3^2 A^4)) of mode 1's frequency by its coupling to modes 2..{n} "
                "through the cubic spring, harmonic balance; A is mode 1's first-harmonic amplitude.",
            )
        )
    Psi1 = sp.Symbol("Psi1", real=True)
    coefficients = [c.subs(modal_symbols(1)[1][0], Psi1) for c in single_mode_coefficients()]
    out.append(
        (
            function(
                contract.ISOLATED_LAG_SINGLE_MODE,
                [("Psi1", [Psi1]), *alphas],
                [(name, [c]) for name, c in zip(("a3", "a5", "a7"), coefficients)],
            ),
            "Spring coefficients (a3, a5, a7) of the 1-mode lag oscillator z'' + w^2 z - a3 z^3 + a5 z^5 - a7 z^7 = 0.",
        )
    )
    s = multiple_scales.oscillator_symbols()
    inputs = [(str(symbol), [symbol]) for symbol in s]
    for order in ORDERS:
        out.append(
            (
                function(contract.frequency_amplitude(order), inputs, [("omega", [multiple_scales.frequency_amplitude(order)])]),
                f"Lag frequency omega_N(A) per rev by multiple scales (third order in eps, spring truncated at z^{order}); "
                "A is the first-harmonic amplitude of the modal coordinate.",
            )
        )
    out.append(
        (
            function(contract.frequency_amplitude("published"), inputs, [("omega", [multiple_scales.published_frequency_amplitude()])]),
            "The published omega_N(A) (typed in; differs from the derivation in the a3^3 A^6 coefficient).",
        )
    )
    return out
