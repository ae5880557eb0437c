"""The operating point of the time-domain equations: each blade's mode, its modal integrals and the packed ``p``.

At rotor speed ``Omega`` (rad/s) the generated equations take one parameter
vector ``p``, packed by the generated ``rotor_fuselage_time_parameters`` from
the shared scalars, each blade's own scalars and each blade's modal integrals
``J`` (the packer's inputs are named in ``contract``; its layout is the
manifest's ``time_parameters``, so nothing here assumes an order).
Nondimensional (``m`` mass per length, ``L`` length); blade ``k`` at azimuth
``psi_k = tau + 2 pi k/N`` has the factors ``s_k`` (``blade_stiffness_scale``)
and ``d_k`` (``blade_damping_scale``) of the model (spec section 5):

- blade ``k``'s first rotating lag mode in the model's basis
  (``blade_modes.model_modes``: Rayleigh-Ritz on the cantilever functions, or
  finite elements) with ``alpha(Omega)`` and its elastomer stiffness
  ``s_k K1`` (nonlinear law: the small-amplitude mode, spec section 4) or
  ``s_k K_eq(X)`` (linear law, exactly as the eigenanalysis computes it):
  ``omega1_k`` per rev, ``Psi1_k`` its elastomer deformation,
  ``Phi1_k = int phi_1``, and its modal integrals ``J_k``
  (:func:`mode_integrals`); blades with the same ``s_k`` share one mode;
- ``alpha3_k = s_k K3 L/(m Omega^2)``, ``alpha5_k = s_k K5 L^3/(m Omega^2)``,
  ``alpha7_k = s_k K7 L^5/(m Omega^2)`` (zero above ``spring_order``),
  ``fhat_k = d_k F/(m Omega^2 L^2)``, ``hhat_k = d_k (h1/omega_e,k)/(m Omega L)``
  with ``omega_e,k = omega1_k Omega`` the hysteretic element's frequency
  (rad/s), ``epshat = eps/(L Omega)`` and ``xhat_c = x_c/L`` with
  ``x_c = calibrated_deflection_m`` (shared; the nonlinear law with
  ``extrapolation = "tangent"`` continues its spring along the tangent beyond
  ``|Delta_k| > xhat_c``, the generated ``..._nonlinear_tangent_elastomer_...``
  equations); linear law
  ``cstar_k = d_k C_eq,k/(m Omega L)``, ``C_eq,k = K''(X)/omega_e,k``
  (``K_eq = K'(X)`` follows the model's extrapolation);
- landing gear ``K_x = I_x omega_x^2``, ``C_x = 2 zeta_x omega_x I_x`` (per
  rev, likewise pitch).

With identical blades (every factor 1) every number is today's multiblade
operating point, bit for bit.
"""

from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np
from numpy.typing import ArrayLike

from .. import contract, generated
from .. import blade_fe
from ..blade_modes import RotatingModes, model_modes
from ..evaluate import evaluate_mapped
from ..elastomer import equivalent_elastomer, law_inputs
from ..parameters import Model
from ..operating_point import (
    blade_alpha,
    coulomb_ratio,
    damping_ratio_of_viscous,
    rpm_to_rad_s,
    spring_coefficients,
    stiffness_ratio,
    support_parameters,
)
from .constants import DEFAULT_EPS_M_S, QUADRATURE_POINTS
from .options import RunOptions, check_rpm, scalar


@lru_cache(maxsize=None)
def _quadrature():
    """Nodes, weights and the cantilever basis ``phi_j, phi_j', phi_j''`` at them (outer), and ``phi_j'`` at the nested nodes."""
    x, w = np.polynomial.legendre.leggauss(QUADRATURE_POINTS)
    x, w = (x + 1) / 2, w / 2
    d0, d1, d2 = evaluate_mapped(contract.CANTILEVER_BASIS, x)
    # S(xi) = int_0^xi phi'^2 = xi int_0^1 phi'(xi u)^2 du: nodes xi_i * x_k.
    _, inner, _ = evaluate_mapped(contract.CANTILEVER_BASIS, x[:, None] * x[None, :])
    return x, w, d0, d1, d2, inner


def modal_integrals(vector: ArrayLike, code: generated.GeneratedCode | None = None) -> np.ndarray:
    """Modal integrals ``J`` of the mode with Ritz coefficients ``vector`` (on the first ``n`` cantilever functions).

    Gauss-Legendre (``QUADRATURE_POINTS``) over the span of the generated
    ``modal_integrands`` at the mode's ``phi, phi', phi''`` and
    ``S(xi) = int_0^xi phi'^2`` (nested quadrature on ``[0, xi]``).

    Parameters
    ----------
    vector : array_like, shape (n,)
        Ritz coefficients of the mode.
    code : generated.GeneratedCode, optional
        The set whose ``modal_integrands`` give ``J`` (default the shipped set).

    Returns
    -------
    numpy.ndarray
        ``J`` in the order of the generated functions' input (the registry
        order recorded in the manifest, ``manifest["modal_integrals"]``).
    """
    x, w, d0, d1, d2, inner = _quadrature()
    a = np.asarray(vector, dtype=float)
    n = a.size
    phi, dphi, ddphi = d0[:, :n] @ a, d1[:, :n] @ a, d2[:, :n] @ a
    S = x * ((inner[..., :n] @ a) ** 2 @ w)
    (integrands,) = evaluate_mapped((code or generated.shipped()).load(contract.MODAL_INTEGRANDS), x, phi, dphi, ddphi, S)
    return w @ integrands


def mode_integrals(modes: RotatingModes, code: generated.GeneratedCode | None = None) -> np.ndarray:
    """Modal integrals ``J`` of the first mode of ``modes`` at each operating point, in either basis.

    Cantilever basis: :func:`modal_integrals` of its Ritz coefficients.
    Finite elements: the generated ``modal_integrands`` at the Gauss-Legendre
    points of each element (``blade_fe.span_samples``: the mode's ``phi``,
    ``phi'``, ``phi''`` from its Hermite cubics and ``S(xi)`` exactly), which
    integrates their piecewise-polynomial integrands exactly.

    Parameters
    ----------
    modes : blade_modes.RotatingModes
        Modes at a stack of operating points of shape ``P`` (``()`` for one).
    code : generated.GeneratedCode, optional
        As :func:`modal_integrals`'.

    Returns
    -------
    numpy.ndarray
        ``J`` at each point, shape ``P + (n_J,)``, in the order of :func:`modal_integrals`.
    """
    points = modes.omega.shape[:-1]
    J = [_first_mode_integrals(modes, point, code) for point in np.ndindex(points)]
    return np.stack(J).reshape(points + J[0].shape)


def _first_mode_integrals(modes, point, code):
    """:func:`mode_integrals` of the first mode at the operating point of index ``point``."""
    if modes.basis != "fe":
        return modal_integrals(modes.vectors[point][:, 0], code)
    x, w, *samples = blade_fe.span_samples(modes.nodes[point], modes.vectors[point][:, 0])
    (integrands,) = evaluate_mapped((code or generated.shipped()).load(contract.MODAL_INTEGRANDS), x, *samples)
    return w @ integrands


@dataclass(frozen=True, eq=False)
class TimeDomainSystem:
    """One operating point of the time-domain model: the numbers behind ``p``.

    Attributes
    ----------
    rpm, Omega : float
        Rotor speed in rpm and rad/s.
    elastomer, kinematics : str
        The variant of the generated equations.
    extrapolation : str
        The generated equations' spring beyond ``calibrated_deflection_m``:
        the model's ``extrapolation`` with the nonlinear law; ``"polynomial"``
        with the linear law (its equations are linear; its ``K_eq`` follows
        the model's extrapolation).
    calibrated_deflection_m : float
        The model's ``x_c`` (m).
    omega1, Psi1, Phi1 : numpy.ndarray, shape (N,)
        Each blade's mode: frequency per rev (rotating frame), elastomer
        deformation ``Delta`` of the mode, ``int phi_1``.
    J : numpy.ndarray, shape (N, n_J)
        Each blade's modal integrals (:func:`mode_integrals`), a row per blade.
    values : dict
        The named parameters: the shared ones (``contract.TIME_SHARED_PARAMETERS``)
        as floats, the per-blade ones (``contract.TIME_BLADE_PARAMETERS``) as
        arrays of shape ``(N,)``.
    p : numpy.ndarray
        The packed parameter vector of the generated functions.
    length : float
        Blade length ``L`` (m).
    blades : int
        Number of blades ``N``.
    stiffness_scale, damping_scale : tuple of float
        The model's per-blade factors (``blade_stiffness_scale``, ``blade_damping_scale``).
    code : generated.GeneratedCode
        The model's set of generated code (the shipped one for a ``Model``).
    support : str
        The model's support: ``Y``'s last two coordinates are the fuselage's
        ``theta_y, theta_x`` (rad, ``"pitch_roll"``) or the hub's ``x/L, y/L``
        (``"hub_xy"``).
    hub_scale : tuple of float
        The hub's displacement (m) per unit of each support coordinate
        (:mod:`.hub`): ``(L, L)`` on the translating hub, ``(xi_h L, -xi_h L)``
        on the pitch/roll support.

    Compared and hashed by identity (:func:`time_domain_system` caches one per
    operating point).
    """

    rpm: float
    Omega: float
    elastomer: str
    kinematics: str
    extrapolation: str
    calibrated_deflection_m: float
    omega1: float
    Psi1: float
    Phi1: float
    J: np.ndarray = field(repr=False)
    values: dict = field(repr=False)
    p: np.ndarray = field(repr=False)
    length: float
    blades: int
    stiffness_scale: tuple
    damping_scale: tuple
    code: generated.GeneratedCode = field(repr=False)
    support: str
    hub_scale: tuple

    def function(self, part: str) -> str:
        """Name of the generated time-domain function ``part`` (``contract.TIME_PARTS``) of this variant."""
        return contract.time_function(self.elastomer, self.kinematics, part, self.extrapolation)

    @cached_property
    def equations(self):
        """The generated functions this system integrates (``forms.Equations``: the model's set, this variant's names)."""
        from .forms import Equations

        return Equations.of(self.code, self.function)

    def deflection_m(self, z):
        """Elastomer deflections ``D_k = L Psi1_k z_k`` (m) of modal coordinates ``z`` (last axis: the blades).

        A history ``(n_t, N)`` is formed blade by blade into a column-major
        array: its columns in a state array are strided, which a product over
        the whole block would read row by row, ``N`` values at a time.
        """
        scale, z = self.length * self.Psi1, np.asarray(z)
        if z.ndim != 2:
            return scale * z
        out = np.empty(z.shape, order="F")
        for k in range(z.shape[1]):
            np.multiply(scale[k], z[:, k], out=out[:, k])
        return out


def time_domain_system(
    model: Model, rpm: float, elastomer: str = "nonlinear", kinematics: str = "nonlinear", eps_m_s: float = DEFAULT_EPS_M_S,
    spring_order: int = 7,
) -> TimeDomainSystem:
    """The operating point of ``model`` at ``rpm`` (see the module docstring).

    Parameters
    ----------
    model : groundres.runtime.parameters.Model
        Used as given (support damping included).
    rpm : float
        Rotor speed, within ``constants.RPM_RANGE``.
    elastomer, kinematics, eps_m_s, spring_order
        As the fields of :class:`~.options.RunOptions` (validated by it).

    Returns
    -------
    TimeDomainSystem
        Cached per ``(model, rpm, law, kinematics, eps, order)``.
    """
    options = RunOptions(elastomer=elastomer, kinematics=kinematics, eps_m_s=eps_m_s, spring_order=spring_order)
    return system_at(model, rpm, options)


def system_at(model: Model, rpm: float, options: RunOptions) -> TimeDomainSystem:
    """:func:`time_domain_system` with the law, kinematics, width and order of validated ``options``."""
    rpm = float(check_rpm(scalar("rpm", rpm, hint=_ONE_SPEED)))
    generated.for_model(model).check_blades(model)
    check_extrapolation(model, options)
    return _system(model, rpm, options.elastomer, options.kinematics, options.eps_m_s, options.spring_order)


def check_extrapolation(model: Model, options: RunOptions) -> None:
    """``ValidationError`` if the model's elastomer law cannot be run with ``options``.

    The tangent law (``extrapolation = "tangent"``) of the nonlinear law needs
    the polynomial's slope ``f_s'(x_c) > 0`` at ``calibrated_deflection_m``
    (the error names that field); the linear law's ``K_eq``, ``C_eq`` follow any
    extrapolation.

    Parameters
    ----------
    model : Model
        Its ``extrapolation`` and ``calibrated_deflection_m`` are checked.
    options : RunOptions
        Its ``elastomer`` law.
    """
    if options.elastomer == "nonlinear":
        law_inputs(model)


_ONE_SPEED = "; a run is at one rotor speed (a sweep over speeds is stability_map's)"


@lru_cache(maxsize=256)
def _system(model, rpm, elastomer, kinematics, eps_m_s, spring_order):
    L = model.length
    Omega = float(rpm_to_rad_s(rpm))
    nonlinear = elastomer == "nonlinear"
    if nonlinear:
        k_in, k_quad = model.K1, 0.0
    else:
        k_in, k_quad = (float(v) for v in equivalent_elastomer(model))
    stiffness, damping = np.asarray(model.blade_stiffness_scale), np.asarray(model.blade_damping_scale)
    scales, blade_mode = np.unique(stiffness, return_inverse=True)  # one mode per distinct elastomer stiffness
    modes = model_modes(model, blade_alpha(model, Omega), stiffness_ratio(model, scales * k_in, Omega))
    omega1, Psi1, Phi1 = (np.asarray(a[blade_mode, 0], dtype=float) for a in (modes.omega, modes.Psi, modes.Phi))
    code = generated.for_model(model)
    J = mode_integrals(modes, code)[blade_mode]
    omega_e = omega1 * Omega
    spring = [stiffness * float(a) for a in spring_coefficients(model, Omega, spring_order)]
    zero = np.zeros(model.blades)
    shared = {
        **{name: float(value) for name, value in support_parameters(model, Omega, model.support).items()},
        # epshat only divides inside tanh, which is multiplied by fhat = 0 for the linear law
        "epshat": eps_m_s / (L * Omega) if nonlinear else 1.0,
        "xhat_c": model.calibrated_deflection_m / L,
    }
    per_blade = {
        "omega1": omega1, "Psi1": Psi1, "Phi1": Phi1,
        "cstar": zero if nonlinear else damping * damping_ratio_of_viscous(model, k_quad / omega_e, Omega),
        "alpha3": spring[0] if nonlinear else zero,
        "alpha5": spring[1] if nonlinear else zero,
        "alpha7": spring[2] if nonlinear else zero,
        "fhat": damping * float(coulomb_ratio(model, Omega)) if nonlinear else zero,
        "hhat": damping * damping_ratio_of_viscous(model, model.h1 / omega_e, Omega) if nonlinear else zero,
    }
    pack = code.load(contract.TIME_PARAMETER_PACKER)
    p = np.asarray(pack(**shared, **per_blade, **{contract.TIME_MODAL_INTEGRALS: J.T})["p"], dtype=float).ravel()
    extrapolation = model.extrapolation if elastomer in contract.TIME_EXTRAPOLATED_LAWS else "polynomial"
    hub_scale = (L, L) if model.support == "hub_xy" else (model.xi_h * L, -model.xi_h * L)
    return TimeDomainSystem(rpm, Omega, elastomer, kinematics, extrapolation, model.calibrated_deflection_m, omega1, Psi1, Phi1, J,
                            {**shared, **per_blade}, p, L, model.blades, model.blade_stiffness_scale, model.blade_damping_scale, code,
                            model.support, hub_scale)

