"""The model's nondimensional groups at a rotor speed (spec sections 1-3).

Energies are over ``m Omega^2 L^3``, time over ``1/Omega``. At rotor speed
``Omega`` (rad/s):

- blade stiffness ``alpha = EI/(m Omega^2 L^4) = alpha_nominal (Omega_nominal/Omega)^2``
  (``EI`` is a property of the blade);
- elastomer ``khat = K/(m Omega^2 L)``, ``alpha3 = K3 L/(m Omega^2)``,
  ``alpha5 = K5 L^3/(m Omega^2)``, ``alpha7 = K7 L^5/(m Omega^2)``,
  Coulomb ``fhat = F/(m Omega^2 L^2)``, a viscous ``C`` as ``C/(m Omega L)``;
- landing gear ``omega_x = 2 pi f_roll/Omega`` per rev, ``K_x = I_x omega_x^2``,
  ``C_x = 2 zeta_x omega_x I_x`` (likewise in pitch).

All functions take arrays of ``Omega`` as well as numbers.
"""

import numpy as np

from .contract import HUB_XY_INPUTS
from .errors import ValidationError
from .parameters import INPUT_RANGES

#: Rotor speeds (rpm) the analyses accept (``parameters.INPUT_RANGES["rpm"]``): the blade stiffness alpha grows as 1/rpm^2.
RPM_RANGE = (INPUT_RANGES["rpm"].low, INPUT_RANGES["rpm"].high)


def check_rpm(rpm, name="rpm"):
    """``rpm`` as a float array, or ``ValidationError`` (naming ``name``) unless every speed is in ``RPM_RANGE``."""
    rpm = np.asarray(rpm, dtype=float)
    inside = (RPM_RANGE[0] <= rpm) & (rpm <= RPM_RANGE[1])  # False for NaN
    if not np.all(inside):
        bad = rpm[~inside].ravel()[0] if rpm.ndim else float(rpm)
        raise ValidationError(f"{name} must satisfy {RPM_RANGE[0]:g} <= rpm <= {RPM_RANGE[1]:g}, got {bad:g}")
    return rpm


def rpm_to_rad_s(rpm):
    """Rotor speed in rad/s from rpm."""
    return np.asarray(rpm, dtype=float) * 2 * np.pi / 60


def blade_alpha(model, Omega):
    """``alpha = alpha_nominal (Omega_nominal/Omega)^2``."""
    return model.alpha_nominal * (model.omega_nominal_rad_s / np.asarray(Omega, dtype=float)) ** 2


def stiffness_ratio(model, stiffness_n_per_m, Omega):
    """``khat = K/(m Omega^2 L)`` of an elastomer stiffness ``K`` (N/m)."""
    return stiffness_n_per_m / (model.mass_per_length * np.asarray(Omega, dtype=float) ** 2 * model.length)


def damping_ratio_of_viscous(model, damping_n_s_per_m, Omega):
    """``C* = C/(m Omega L)`` of a viscous coefficient ``C`` (N s/m)."""
    return damping_n_s_per_m / (model.mass_per_length * np.asarray(Omega, dtype=float) * model.length)


def spring_coefficients(model, Omega, order=7):
    """``(alpha3, alpha5, alpha7)`` of the elastomer polynomial, truncated at the power ``order``."""
    scale = model.mass_per_length * np.asarray(Omega, dtype=float) ** 2
    L = model.length
    alpha3 = model.K3 * L / scale
    alpha5 = model.K5 * L**3 / scale if order >= 5 else 0.0 * scale
    alpha7 = model.K7 * L**5 / scale if order >= 7 else 0.0 * scale
    return alpha3, alpha5, alpha7


def coulomb_ratio(model, Omega):
    """``fhat = F/(m Omega^2 L^2)``."""
    return model.F / (model.mass_per_length * np.asarray(Omega, dtype=float) ** 2 * model.length**2)


def hub_support(model, Omega):
    """``(mu_x, mu_y, kappa_x, kappa_y, gamma_x, gamma_y)`` of the translating hub, nondimensional (``derive/hub_xy.py``).

    From the hub's SI fields and the blade's ``m`` (``mass_per_length``) and ``L`` (``length``):
    ``mu = M/(m L)``, ``kappa = K/(m L Omega^2)``, ``gamma = C/(m L Omega)``.
    """
    Omega = np.asarray(Omega, dtype=float)
    mL = model.mass_per_length * model.length
    return (
        model.hub_mass_x_kg / mL * np.ones_like(Omega),  # a product, not np.full: the fields may be CasADi symbols
        model.hub_mass_y_kg / mL * np.ones_like(Omega),
        model.hub_stiffness_x_n_per_m / (mL * Omega**2),
        model.hub_stiffness_y_n_per_m / (mL * Omega**2),
        model.hub_damping_x_n_s_per_m / (mL * Omega),
        model.hub_damping_y_n_s_per_m / (mL * Omega),
    )


def support_parameters(model, Omega, support):
    """The support's inputs of the generated equations by name, nondimensional, in their order.

    ``support = "pitch_roll"``: ``xi_h``, ``I_x``, ``I_y`` and the landing
    gear's ``K_x, K_y, C_x, C_y`` (:func:`landing_gear`), the inputs of
    ``contract.LINEAR_MULTIBLADE`` after the blade's; ``"hub_xy"``: the
    translating hub's ``mu, kappa, gamma`` (:func:`hub_support`,
    ``contract.HUB_XY_INPUTS``). ``model`` holds the fields (a model or its
    points), ``support`` is the model's.
    """
    if support == "hub_xy":
        return dict(zip(HUB_XY_INPUTS, hub_support(model, Omega)))
    return {"xi_h": model.xi_h, "I_x": model.I_x, "I_y": model.I_y, **dict(zip(("K_x", "K_y", "C_x", "C_y"), landing_gear(model, Omega)))}


def landing_gear(model, Omega):
    """``(K_x, K_y, C_x, C_y)`` of the landing gear, nondimensional."""
    Omega = np.asarray(Omega, dtype=float)
    w_x = 2 * np.pi * model.roll_frequency_hz / Omega
    w_y = 2 * np.pi * model.pitch_frequency_hz / Omega
    return (
        model.I_x * w_x**2,
        model.I_y * w_y**2,
        2 * model.zeta_roll * w_x * model.I_x,
        2 * model.zeta_pitch * w_y * model.I_y,
    )
