"""The rotating blade in lag: energies, foreshortening, and Rayleigh-Ritz matrices.

Nondimensional throughout (spec section 2): ``xi = x/L``, ``tau = Omega t``,
``v = vbar/L``, energies over ``m Omega^2 L^3``.

A blade element at ``xi`` of a blade at azimuth ``psi``, with the hub at
``h`` (in the rotor plane, fixed axes) sits at::

    r = h + (xi + u) e_r(psi) + v e_t(psi),   u = -1/2 int_0^xi v_s^2 ds

(lag ``v`` positive in the direction of rotation, inextensible beam, zero hub
offset). Its kinetic energy density is ``1/2 |dr/dtau|^2``; the bending energy
density is ``alpha/2 v_xixi^2`` with ``alpha = EI/(m Omega^2 L^4)``.

Terms of the kinetic energy linear in ``u`` are integrated by parts
(``int_0^1 g(xi) u dxi = -1/2 int_0^1 v_xi^2 G(xi) dxi`` with
``G(xi) = int_xi^1 g``): this is where the centrifugal stiffening
``1/4 int (1 - xi^2) v'^2`` comes from.
"""

from functools import lru_cache

import mpmath
import sympy as sp
from mpmath.calculus.quadrature import GaussLegendre

from ..runtime.contract import RITZ_FUNCTIONS_MAX
from . import elastomer

xi, s, tau = sp.symbols("xi s tau", real=True)
alpha, khat = sp.symbols("alpha khat", positive=True)
xi1, xi2 = sp.symbols("xi1 xi2", positive=True)
alpha3, alpha5, alpha7 = sp.symbols("alpha3 alpha5 alpha7", positive=True)
#: The calibrated deflection over the blade length, ``xhat_c = x_c/L``: where the tangent law leaves the polynomial.
xhat_c = sp.Symbol("xhat_c", positive=True)

#: Highest number of comparison functions emitted (``contract.RITZ_FUNCTIONS_MAX``).
N_MAX = RITZ_FUNCTIONS_MAX

#: Gauss-Legendre rule for the integrals of products of comparison functions:
#: mpmath's degree 7, ``3 * 2**6 = 192`` points (against 384 points the
#: bending matrix on 16 functions agrees to 4e-29 relative).
QUADRATURE_DEGREE = 7

#: Decimal digits of the quadrature (mpmath). The integrals are rounded to
#: doubles only when emitted, so every machine emits the same bytes: nothing
#: here goes through NumPy's vectorised ``exp``/``sin`` or a BLAS reduction,
#: whose last bits depend on the CPU.
QUADRATURE_DIGITS = 30


def unit_vectors(psi):
    """Radial and tangential (lead) unit vectors of a blade at azimuth ``psi``."""
    return sp.Matrix([sp.cos(psi), sp.sin(psi)]), sp.Matrix([-sp.sin(psi), sp.cos(psi)])


def kinetic_energy_density(v, u, psi, hub=(0, 0)):
    """``1/2 |dr/dtau|^2`` of the element at ``xi``; ``v``, ``u``, ``psi``, ``hub`` depend on tau."""
    e_r, e_t = unit_vectors(psi)
    r = sp.Matrix(hub) + (xi + u) * e_r + v * e_t
    r_tau = r.diff(tau)
    density = sp.expand(r_tau.dot(r_tau) / 2)
    return sp.expand(density.subs(sp.sin(psi) ** 2, 1 - sp.cos(psi) ** 2))


def bending_energy_density(v):
    """``alpha/2 v_xixi^2``."""
    return alpha / 2 * v.diff(xi, 2) ** 2


def elastomer_deformation(v):
    """``Delta = v(xi2) - (xi2 - xi1) v'(xi2) - v(xi1)`` for the deflection ``v(xi)``.

    The torque tube is rigid from ``xi2`` inboard to ``xi1``; the elastomer sits
    between its inboard end and the flexbeam at ``xi1``.
    """
    slope = v.diff(xi)
    return v.subs(xi, xi2) - (xi2 - xi1) * slope.subs(xi, xi2) - v.subs(xi, xi1)


def elastomer_spring_energy(delta, order=7, extrapolation="polynomial"):
    """Nondimensional spring energy ``1/2 khat D^2 - 1/4 alpha3 D^4 + 1/6 alpha5 D^6 - 1/8 alpha7 D^8``.

    Obtained from the dimensional ``int f_spring dx`` at ``D = L Delta`` over
    ``m Omega^2 L^3`` with ``khat = K1/(m Omega^2 L)``, ``alpha3 = K3 L/(m Omega^2)``,
    ``alpha5 = K5 L^3/(m Omega^2)``, ``alpha7 = K7 L^5/(m Omega^2)``; ``order``
    truncates the spring at that power of the force (1 keeps the linear spring).

    ``extrapolation="tangent"``: ``elastomer.spring_energy(D, "tangent")``, the
    polynomial's energy for ``|Delta| <= xhat_c = x_c/L`` and that of its
    tangent at ``+-xhat_c`` beyond (a ``Piecewise`` in ``Delta``). The
    nondimensional law is the dimensional one with ``K1 .. K7, x_c, D``
    replaced by ``khat .. alpha7, xhat_c, Delta``: every term of the energy is
    ``m Omega^2 L^3`` times a function of these (the polynomial's route below
    shows it term by term; ``tests/derive/test_blade.py`` compares the two).
    """
    if extrapolation == "tangent":
        scale = {elastomer.K1: khat, elastomer.K3: alpha3, elastomer.K5: alpha5, elastomer.K7: alpha7, elastomer.x_c: xhat_c}
        for power, k in ((3, elastomer.K3), (5, elastomer.K5), (7, elastomer.K7)):
            if power > order:
                scale[k] = 0
        D = sp.Dummy("D")
        energy = elastomer.spring_energy(D, "tangent").xreplace(scale)
        linear = khat / 2 * delta**2  # K1 x is its own tangent: the same term on every piece, outside the Piecewise
        pieces = [(sp.expand(branch.xreplace({D: delta}) - linear), condition.xreplace({D: delta})) for branch, condition in energy.args]
        if any(branch.has(khat) for branch, _ in pieces):
            raise ArithmeticError(f"the tangent law's pieces differ in their linear term: {energy}")
        return linear + sp.Piecewise(*pieces)
    m, Omega, L, D = sp.symbols("m Omega L D", positive=True)
    scale = {
        elastomer.K1: khat * m * Omega**2 * L,
        elastomer.K3: alpha3 * m * Omega**2 / L,
        elastomer.K5: alpha5 * m * Omega**2 / L**3,
        elastomer.K7: alpha7 * m * Omega**2 / L**5,
    }
    for power, k in ((3, elastomer.K3), (5, elastomer.K5), (7, elastomer.K7)):
        if power > order:
            scale[k] = 0
    energy = elastomer.spring_energy(D, extrapolation).subs(scale).subs(D, L * delta) / (m * Omega**2 * L**3)
    return sp.expand(energy)


def integrate_foreshortening(density, u, v):
    """Replace ``int g(xi) u dxi`` by ``-1/2 int G(xi) v_xi^2 dxi``, ``G = int_xi^1 g``.

    ``density`` must be linear in ``u`` with a coefficient that depends on
    ``xi`` only (true of the quadratic Lagrangian of the blade). The double
    integral ``int_0^1 g(xi) int_0^xi w(s) ds dxi`` is swapped to
    ``int_0^1 w(s) int_s^1 g(xi) dxi ds``.
    """
    g = sp.expand(density).coeff(u)
    if g.has(tau) or sp.expand(density - g * u).has(u):
        raise ValueError("the foreshortening enters the density nonlinearly or with time-varying weight")
    G = sp.integrate(g, (xi, s, 1)).subs(s, xi)
    return sp.expand(density - g * u - sp.Rational(1, 2) * G * v.diff(xi) ** 2)


@lru_cache(maxsize=None)
def quadratic_lagrangian_density():
    """Lagrangian density ``T2 - V2`` of the isolated blade to second order in ``v``.

    Returned with the foreshortening integrated by parts, in terms of
    ``v(xi, tau)`` alone. Constant terms and the total derivative
    ``xi v_tau`` are dropped.
    """
    v = sp.Function("v")(xi, tau)
    u = sp.Function("u")(xi, tau)
    eps = sp.Symbol("epsilon")
    T = kinetic_energy_density(eps * v, eps**2 * u, tau)
    T2 = sp.expand(T).coeff(eps, 2)
    T2 = integrate_foreshortening(T2, u, v)
    return sp.expand(T2 - bending_energy_density(v)), v


@lru_cache(maxsize=None)
def bilinear_integrands():
    """Integrands of the Rayleigh-Ritz mass and stiffness matrices.

    With ``v = q_a phi_a(xi) + q_b phi_b(xi)`` in the quadratic Lagrangian
    density ``l2``::

        M_ab = int d^2 l2 / (dq_a' dq_b') dxi
        K_ab = -int d^2 l2 / (dq_a dq_b) dxi + khat Psi_a Psi_b

    Returns ``(m_ab, k_ab, phi_a, phi_b)``: the two integrands as SymPy
    expressions of the generic shape functions.
    """
    l2, v = quadratic_lagrangian_density()
    qa, qb = sp.Function("q_a")(tau), sp.Function("q_b")(tau)
    phi_a, phi_b = sp.Function("phi_a")(xi), sp.Function("phi_b")(xi)
    density = l2.subs(v, qa * phi_a + qb * phi_b).doit()
    qa_t, qb_t = qa.diff(tau), qb.diff(tau)
    gyroscopic = sp.expand(density.diff(qa).diff(qb_t) - density.diff(qa_t).diff(qb))
    if gyroscopic != 0:
        raise ValueError(f"unexpected gyroscopic coupling in the isolated blade: {gyroscopic}")
    m_ab = sp.expand(density.diff(qa_t).diff(qb_t))
    k_ab = sp.expand(-density.diff(qa).diff(qb))
    return m_ab, k_ab, phi_a, phi_b


def cantilever_eigenvalues(n):
    """First ``n`` roots ``beta_j`` of ``cos(beta) cosh(beta) = -1``, solved as ``cos(beta) + 1/cosh(beta) = 0`` (mpmath, 30 digits)."""
    with mpmath.workdps(30):
        return [
            mpmath.findroot(lambda b: mpmath.cos(b) + 1 / mpmath.cosh(b), (2 * j - 1) * mpmath.pi / 2)
            for j in range(1, n + 1)
        ]


@lru_cache(maxsize=None)
def cantilever_functions(n=N_MAX):
    """Non-rotating clamped-free beam modes, ``int_0^1 phi_j^2 = 1``, ``phi_j(1) = +-2``.

    ``phi_j = cosh(b xi) - cos(b xi) - sigma_j (sinh(b xi) - sin(b xi))`` with
    ``sigma_j = (cosh b + cos b)/(sinh b + sin b)``, written in the form
    ``c_j e^{b (xi - 1)} + d_j e^{-b xi} - cos(b xi) + sigma_j sin(b xi)``
    that does not cancel catastrophically for large ``b``.
    """
    functions = []
    with mpmath.workdps(30):
        for b in cantilever_eigenvalues(n):
            sigma = (mpmath.cosh(b) + mpmath.cos(b)) / (mpmath.sinh(b) + mpmath.sin(b))
            one_minus_sigma = (mpmath.sin(b) - mpmath.cos(b) - mpmath.exp(-b)) / (mpmath.sinh(b) + mpmath.sin(b))
            c = sp.Float(one_minus_sigma * mpmath.exp(b) / 2, 20)
            d = sp.Float((1 + sigma) / 2, 20)
            bb = sp.Float(b, 20)
            functions.append(
                c * sp.exp(bb * (xi - 1)) + d * sp.exp(-bb * xi) - sp.cos(bb * xi) + sp.Float(sigma, 20) * sp.sin(bb * xi)
            )
    return functions


@lru_cache(maxsize=None)
def gauss_legendre(degree=QUADRATURE_DEGREE):
    """Nodes and weights (mpmath numbers) of Gauss-Legendre quadrature on ``0 <= xi <= 1``.

    mpmath's rule of ``3 * 2**(degree - 1)`` points on ``[-1, 1]``, mapped to
    ``[0, 1]``, at ``QUADRATURE_DIGITS`` digits.
    """
    with mpmath.workdps(QUADRATURE_DIGITS):
        rule = GaussLegendre(mpmath.mp).calc_nodes(degree, mpmath.mp.prec)
        return tuple((x + 1) / 2 for x, _ in rule), tuple(w / 2 for _, w in rule)


def _shape_values(phi, x):
    """``phi, phi', phi''`` of one SymPy shape function at the points ``x`` (mpmath)."""
    with mpmath.workdps(QUADRATURE_DIGITS):
        return [[f(point) for point in x] for f in (sp.lambdify(xi, phi.diff(xi, k), "mpmath") for k in range(3))]


def _quadrature(weights, values):
    """``sum_p w_p f_p`` in mpmath, as a SymPy ``Float`` of ``QUADRATURE_DIGITS`` digits."""
    with mpmath.workdps(QUADRATURE_DIGITS):
        return sp.Float(mpmath.fdot(weights, values), QUADRATURE_DIGITS)


def integrate_bilinear(integrand, phi_a, phi_b, basis):
    """``int_0^1 integrand(phi_i, phi_j) dxi`` for every pair of ``basis``, by Gauss-Legendre (mpmath).

    ``integrand`` is a SymPy expression of the generic shapes ``phi_a``,
    ``phi_b`` and their first two derivatives (from ``bilinear_integrands``).
    Returns a SymPy matrix of ``Float``.
    """
    x, w = gauss_legendre()
    slots = sp.symbols("a0 a1 a2 b0 b1 b2")
    rule = {phi.diff(xi, k) if k else phi: slots[3 * side + k] for side, phi in enumerate((phi_a, phi_b)) for k in range(3)}
    f = sp.lambdify([xi, *slots], integrand.xreplace(rule), "mpmath")
    values = [list(zip(*_shape_values(phi, x))) for phi in basis]  # per function: (phi, phi', phi'') at each point
    with mpmath.workdps(QUADRATURE_DIGITS):
        return sp.Matrix(
            [[_quadrature(w, [f(p, *a, *b) for p, a, b in zip(x, va, vb)]) for vb in values] for va in values]
        )


@lru_cache(maxsize=None)
def ritz_matrices(n=N_MAX):
    """Rayleigh-Ritz matrices on the first ``n`` cantilever functions.

    Returns a dict of SymPy matrices in ``alpha, khat, xi1, xi2``:
    ``M`` (mass), ``K`` (bending + centrifugal + rotational softening +
    elastomer ``khat Psi Psi^T``), ``Phi`` (``int phi_j``), ``Psi`` (elastomer
    deformation of each function).
    """
    basis = cantilever_functions(n)
    m_ab, k_ab, phi_a, phi_b = bilinear_integrands()
    k_bending = k_ab.coeff(alpha)
    k_rest = sp.expand(k_ab - alpha * k_bending)
    M = integrate_bilinear(m_ab, phi_a, phi_b, basis)
    K_bending = integrate_bilinear(k_bending, phi_a, phi_b, basis)
    K_rest = integrate_bilinear(k_rest, phi_a, phi_b, basis)
    x, w = gauss_legendre()
    Phi = [_quadrature(w, _shape_values(phi, x)[0]) for phi in basis]
    Psi = sp.Matrix([elastomer_deformation(phi) for phi in basis])
    spring = sp.expand(elastomer_spring_energy(sp.Symbol("Delta"), order=1))
    k_spring = spring.diff(sp.Symbol("Delta"), 2)  # khat
    return {
        "M": M,
        "K": alpha * K_bending + K_rest + k_spring * Psi * Psi.T,
        "Phi": sp.Matrix(Phi),
        "Psi": Psi,
    }
