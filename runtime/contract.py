"""What ``derive/`` and ``runtime/`` must agree on, in one SymPy-free place.

The derivation emits functions under these names, with inputs in these orders
and for these variants; the runtime loads them by the same names. Neither side
spells a name or an order of its own: both import this module (the runtime
never imports ``derive``; ``derive`` may import the runtime's plain-Python
modules). What depends on the derivation itself, such as the order of the
modal integrals ``J`` of the time-domain equations, is written by ``derive``
into ``generated/manifest.json`` as data (``manifest["modal_integrals"]``)
and read from there.

Because the emitted code depends on this file as much as on ``derive/*.py``,
the source hash of the derivation (:func:`source_hash`) covers both.
"""

import hashlib
import json
from pathlib import Path

from .errors import ValidationError

#: Elastomer parameters in the order of the generated elastomer functions
#: (``params`` input): spring ``K1, K3, K5, K7`` (N/m^k), Coulomb ``F`` (N),
#: hysteretic ``h1`` (N/m).
ELASTOMER_PARAMETERS = ("K1", "K3", "K5", "K7", "F", "h1")

#: Variants of the in-phase describing function ``K'(X)``: harmonic balance
#: (``c7 = 35/64``) or the published source's ``c7 = 1/2``.
DESCRIBING_VARIANTS = ("exact", "published")

#: Extrapolations of the elastomer's spring beyond its calibrated deflection
#: ``x_c`` (spec section 5): the fitted polynomial everywhere (the published
#: law), or its tangent at ``x_c``.
EXTRAPOLATIONS = ("polynomial", "tangent")

#: Name of the extra input ``x_c`` (m) of the generated functions of the tangent law.
CALIBRATED_DEFLECTION_INPUT = "x_c"

#: Elastomer laws of the time-domain equations: the full law of spec section 1,
#: or the equivalent linear elements ``K_eq``, ``C_eq``.
LAWS = ("nonlinear", "linear")

#: Kinematics of the time-domain equations: the full Lagrange result, or
#: linearised (the elastomer's nonlinearity alone).
KINEMATICS = ("nonlinear", "linear")

#: Spring truncations: the highest power of the elastomer's spring force.
SPRING_ORDERS = (3, 5, 7)

#: Number of cantilever comparison functions emitted (``blade_ritz`` and
#: ``cantilever_basis``); a study with ``n`` uses the leading ``n x n`` blocks.
RITZ_FUNCTIONS_MAX = 16

#: Largest number of modes of the emitted isolated-lag modal equations.
ISOLATED_LAG_MODES_MAX = 8

#: Parameters of the time-domain functions that all blades share: the hub
#: height ``xi_h``, the fuselage's ``I_x, I_y``, the landing gear
#: ``K_x, K_y, C_x, C_y``, the Coulomb width ``epshat = eps/(L Omega)`` and
#: the calibrated deflection ``xhat_c = x_c/L`` (used by the tangent law only).
TIME_SHARED_PARAMETERS = ("xi_h", "I_x", "I_y", "K_x", "K_y", "C_x", "C_y", "epshat", "xhat_c")

#: Laws of the time-domain equations emitted with every extrapolation
#: (``EXTRAPOLATIONS``); the others with the polynomial only (the linear law's
#: ``K_eq`` already follows the model's extrapolation through ``K'(X)``).
TIME_EXTRAPOLATED_LAWS = ("nonlinear",)

#: Parameters every blade has of its own (dissimilar blades, spec section 5):
#: its first rotating lag mode ``omega1`` (per rev), ``Psi1`` (elastomer
#: deformation), ``Phi1`` (``int phi_1``); linear law ``cstar = C_eq/(m Omega L)``;
#: nonlinear law ``alpha3, alpha5, alpha7, fhat, hhat``. Besides these, each
#: blade has its own modal integrals ``J`` (the registry of the manifest's
#: ``modal_integrals``).
TIME_BLADE_PARAMETERS = ("omega1", "Psi1", "Phi1", "cstar", "alpha3", "alpha5", "alpha7", "fhat", "hhat")

#: Input of ``TIME_PARAMETER_PACKER`` holding the blades' modal integrals:
#: one column per blade, rows in the manifest's ``modal_integrals`` order.
TIME_MODAL_INTEGRALS = "J"

#: Manifest entry of the packed vector's layout: ``{"shared": [...],
#: "per_blade": [...], "modal_integrals": [...], "p": [...]}``, ``p`` naming
#: every entry of ``p`` in order (``omega1_2`` is blade 2's ``omega1``,
#: ``J_2[phi]`` its ``J[phi]``). The runtime packs ``p`` with the packer and
#: never assumes this order; the entry documents it.
TIME_PARAMETER_LAYOUT = "time_parameters"

#: Parts emitted for each time-domain variant, and those emitted with a Jacobian.
TIME_PARTS = ("mass", "forcing", "dae", "energy")
TIME_PARTS_WITH_JACOBIAN = ("mass", "forcing", "dae")

#: The functions that pack ``p`` (inputs: ``TIME_SHARED_PARAMETERS`` as
#: scalars, ``TIME_BLADE_PARAMETERS`` as columns of one entry per blade,
#: ``TIME_MODAL_INTEGRALS``) and give the modal integrands.
TIME_PARAMETER_PACKER = "rotor_fuselage_time_parameters"
MODAL_INTEGRANDS = "modal_integrands"

#: The linear multiblade equations and the blade's Rayleigh-Ritz matrices.
LINEAR_MULTIBLADE = "rotor_fuselage_linear"
BLADE_RITZ = "blade_ritz"

#: The inputs of the bearingless rotor's linear multiblade equations that are the blade's, on either
#: support: the blade mode's ``omega1, Psi1, Phi1`` and the elastomer's ``cstar``.
LINEAR_BLADE_INPUTS = ("omega1", "Psi1", "Phi1", "cstar")

#: Inputs of ``LINEAR_MULTIBLADE`` in order (scalars, spec section 3): the
#: blade's (``LINEAR_BLADE_INPUTS``), the hub height ``xi_h``, the fuselage's
#: ``I_x, I_y`` and landing gear ``K_x, K_y, C_x, C_y``; its outputs are ``M, C, K``.
LINEAR_MULTIBLADE_INPUTS = (*LINEAR_BLADE_INPUTS, "xi_h", "I_x", "I_y", "K_x", "K_y", "C_x", "C_y")

#: The bearingless rotor's linear multiblade equations on the translating hub, ``X = (z_c, z_s, x/L, y/L)``,
#: and their inputs: the blade's (``LINEAR_BLADE_INPUTS``), then the hub's (``HUB_XY_INPUTS``)
#: nondimensional masses ``mu = M/(m L)``, springs ``kappa = K/(m L Omega^2)`` and dampers
#: ``gamma = C/(m L Omega)`` in x and y; its outputs are ``M, C, K``.
BEARINGLESS_HUB_XY_LINEAR = "bearingless_hub_xy_linear"
HUB_XY_INPUTS = ("mu_x", "mu_y", "kappa_x", "kappa_y", "gamma_x", "gamma_y")
BEARINGLESS_HUB_XY_INPUTS = (*LINEAR_BLADE_INPUTS, *HUB_XY_INPUTS)

#: The shared scalars of ``p`` of each support of the bearingless rotor: the pitch/roll support's
#: (``TIME_SHARED_PARAMETERS``), the translating hub's (``HUB_XY_INPUTS``, then the elastomer's
#: ``epshat``, ``xhat_c`` as on the pitch/roll support).
TIME_SUPPORT_SHARED = {
    "pitch_roll": TIME_SHARED_PARAMETERS,
    "hub_xy": (*HUB_XY_INPUTS, "epshat", "xhat_c"),
}

#: Inputs and outputs of ``BLADE_RITZ``, in order: ``alpha = EI/(m Omega^2 L^4)``,
#: ``khat = K/(m Omega^2 L)``, the stations ``xi1, xi2``; the mass and stiffness
#: matrices, ``int phi_j`` and the elastomer deformations ``Psi_j``.
BLADE_RITZ_INPUTS = ("alpha", "khat", "xi1", "xi2")
BLADE_RITZ_OUTPUTS = ("M", "K", "Phi", "Psi")
CANTILEVER_BASIS = "cantilever_basis"

#: Bases of the blade's lag modes (``Model.blade_basis``): Rayleigh-Ritz on the
#: cantilever functions (the published method), or Hermite cubic finite elements.
BLADE_BASES = ("cantilever", "fe")

#: Fewest and most elements of the finite-element blade (``Model.elements``):
#: at least one in each of ``[0, xi1]``, ``[xi1, xi2]``, ``[xi2, 1]``; at most
#: 200 (400 unknowns; the eigenproblem's cost grows as their cube per point).
FE_ELEMENTS_RANGE = (3, 200)

#: The finite-element blade (``derive/blade_fe.py``). Degrees of freedom of a
#: node, in order: the deflection ``v`` and the slope ``dv/dxi``; an element's
#: are those of its inboard node, then its outboard node.
BLADE_FE_NODE_DOFS = ("v", "dv")
#: One element ``[xi_a, xi_b]``: mass, bending (the coefficient of ``alpha``),
#: centrifugal stiffening and rotational softening (4 x 4), ``int N_i`` (4 x 1).
BLADE_FE_ELEMENT = "blade_fe_element"
BLADE_FE_ELEMENT_INPUTS = ("xi_a", "xi_b")
BLADE_FE_ELEMENT_OUTPUTS = ("M", "K_bending", "K_centrifugal", "K_softening", "Phi")
#: The elastomer on the nodal unknowns ``(v(xi1), v(xi2), v'(xi2))``: its
#: deformation row ``Psi`` (3 x 1) and stiffness ``K = khat Psi Psi^T`` (3 x 3).
BLADE_FE_ELASTOMER = "blade_fe_elastomer"
BLADE_FE_ELASTOMER_INPUTS = ("khat", "xi1", "xi2")
BLADE_FE_ELASTOMER_OUTPUTS = ("Psi", "K")
#: The element's shape functions at ``xi``: ``N``, ``N'``, ``N''`` (4 x 1) and
#: ``G_ij = int_{xi_a}^{xi} N_i' N_j'`` (4 x 4).
BLADE_FE_SHAPE = "blade_fe_shape"
BLADE_FE_SHAPE_INPUTS = ("xi_a", "xi_b", "xi")
BLADE_FE_SHAPE_OUTPUTS = ("N", "dN", "ddN", "G")
ELASTOMER_FORCE = "elastomer_force"
ISOLATED_LAG_SINGLE_MODE = "isolated_lag_single_mode"


def time_function(law, kinematics, part, extrapolation="polynomial"):
    """Name of a generated time-domain function, e.g. ``rotor_fuselage_nonlinear_elastomer_nonlinear_kinematics_dae``.

    The tangent law's carry its extrapolation after the law:
    ``rotor_fuselage_nonlinear_tangent_elastomer_nonlinear_kinematics_dae``.
    """
    law = law if extrapolation == "polynomial" else f"{law}_{extrapolation}"
    return f"rotor_fuselage_{law}_elastomer_{kinematics}_kinematics_{part}"


def describing_function(variant, extrapolation="polynomial"):
    """Name of the generated describing functions ``(K'(X), K''(X))`` of ``variant``.

    The polynomial law's take ``(X, params)``; the tangent law's
    (``elastomer_describing_<variant>_tangent``) also ``x_c``.
    """
    return f"elastomer_describing_{variant}" + ("" if extrapolation == "polynomial" else f"_{extrapolation}")


def elastomer_force(extrapolation="polynomial"):
    """Name of the generated law ``f(x, xdot, omega, params[, x_c])``: ``ELASTOMER_FORCE`` or ``elastomer_force_tangent``."""
    return ELASTOMER_FORCE + ("" if extrapolation == "polynomial" else f"_{extrapolation}")


def elastomer_spring(extrapolation):
    """Name of the generated spring ``(x, params, x_c) -> (f_s, df_s/dx)`` of ``extrapolation``."""
    return f"elastomer_spring_{extrapolation}"


def isolated_lag_modal(n):
    """Name of the generated accelerations of the ``n``-mode isolated-lag equations."""
    return f"isolated_lag_modal_{n}"


def isolated_lag_coupling(n):
    """Name of the generated frequency shift of mode 1 by its coupling to modes ``2 .. n``."""
    return f"isolated_lag_coupling_{n}"


def frequency_amplitude(order):
    """Name of the generated multiple-scales ``omega_N(A)`` with the spring to ``order`` (or ``"published"``)."""
    return f"isolated_lag_frequency_amplitude_{order}"


#: Rotors and supports of a configuration (``rotor``, ``support`` of a model
#: file): the bearingless blade (flexbeam, torque tube, elastomer) or the
#: articulated blade (rigid, on a lag hinge); the fuselage pitching and
#: rolling on its landing gear, or the hub translating in x and y.
ROTORS = ("bearingless", "articulated")
SUPPORTS = ("pitch_roll", "hub_xy")

#: The configurations ``(rotor, support)`` derived so far.
CONFIGURATIONS = (("bearingless", "pitch_roll"), ("articulated", "hub_xy"), ("articulated", "pitch_roll"), ("bearingless", "hub_xy"))

#: The settings of a derivation (``groundres derive``) and their defaults, the
#: shipped configuration: ``blades``, the number of blades ``N >= 3`` (the
#: multiblade transformation and the time-domain equations depend on it),
#: ``n_max``, the number of cantilever functions emitted
#: (``1 <= n_max <= RITZ_FUNCTIONS_MAX``; the bearingless blade's), and the
#: configuration ``rotor``, ``support`` (one of ``CONFIGURATIONS``). One set
#: of generated code is derived for one value of these settings.
DERIVATION_SETTINGS = {"blades": 4, "n_max": RITZ_FUNCTIONS_MAX, "rotor": "bearingless", "support": "pitch_roll"}

#: The fields of a model (``runtime.parameters.Model``, a model file) that are
#: derivation settings: a model needs the generated code derived for them.
MODEL_SETTINGS = ("blades",)

#: The derivation settings a model holds as its configuration (class
#: attributes of ``Model``, fields of ``ArticulatedModel``).
CONFIGURATION_SETTINGS = ("rotor", "support")

#: The settings of the sets of generated code the package ships: the seed's
#: (in ``generated/``) and the articulated rotor on the translating hub's
#: (in ``generated/<shipped_folder>``).
SHIPPED_SETTINGS = (DERIVATION_SETTINGS, {**DERIVATION_SETTINGS, "rotor": "articulated", "support": "hub_xy"})

def articulated_linear(support):
    """Name of the generated linear multiblade equations of the articulated rotor on ``support``: ``articulated_<support>_linear``."""
    return f"articulated_{support}_linear"


#: Inputs of ``articulated_linear(support)`` in order (scalars, SI): the rotor
#: speed ``Omega`` (rad/s); the blade's mass ``m_b`` (kg), first moment ``S_b``
#: (kg m) and inertia ``I_b`` (kg m^2) about its hinge, the hinge offset
#: ``e`` (m), the lag spring ``k_lag`` (N m/rad) and damper ``c_lag``
#: (N m s/rad); then the support's: on ``hub_xy`` the fuselage's own masses
#: ``M_x, M_y`` (kg), springs ``K_x, K_y`` (N/m) and dampers ``C_x, C_y``
#: (N s/m) of the hub; on ``pitch_roll`` the hub height ``h`` (m) above the
#: c.g., the fuselage's own inertias ``I_pitch, I_roll`` (kg m^2) about it,
#: the landing gear's springs ``K_pitch, K_roll`` (N m/rad) and dampers
#: ``C_pitch, C_roll`` (N m s/rad).
ARTICULATED_LINEAR_INPUTS = {
    "hub_xy": ("Omega", "m_b", "S_b", "I_b", "e", "k_lag", "c_lag", "M_x", "M_y", "K_x", "K_y", "C_x", "C_y"),
    "pitch_roll": ("Omega", "m_b", "S_b", "I_b", "e", "k_lag", "c_lag", "h", "I_pitch", "I_roll", "K_pitch", "K_roll",
                   "C_pitch", "C_roll"),
}

#: Its outputs: ``M, C, K`` of ``X = (z_c, z_s, x, y)`` (``hub_xy``) or
#: ``(z_c, z_s, theta_y, theta_x)`` (``pitch_roll``), the dimensional
#: equations over ``Omega^2``, time over ``1/Omega``; and ``M0, C0, K0``
#: (1 x 1) of the collective lag ``z_0``, which the differential lag shares.
ARTICULATED_LINEAR_OUTPUTS = ("M", "C", "K", "M0", "C0", "K0")

#: The articulated rotor's time-domain functions on each support
#: (:func:`articulated_time_function`): the shared scalars of their parameter
#: vector ``p`` in order (SI, as ``ARTICULATED_LINEAR_INPUTS`` without the
#: lag spring and damper), then a column of ``N`` per blade parameter (each
#: blade's lag spring and damper), packed by :func:`articulated_time_packer`.
ARTICULATED_TIME_SHARED = {
    support: tuple(name for name in names if name not in ("k_lag", "c_lag")) for support, names in ARTICULATED_LINEAR_INPUTS.items()
}
ARTICULATED_TIME_BLADE = ("k_lag", "c_lag")


def articulated_time_function(part, support):
    """Name of a generated time-domain function of the articulated rotor on ``support`` (``part`` of ``mass``, ``forcing``, ``dae``)."""
    return f"articulated_{support}_time_{part}"


def articulated_time_packer(support):
    """Name of the generated packer of the parameter vector ``p`` of the articulated rotor's time-domain functions on ``support``."""
    return f"articulated_{support}_time_parameters"


def shipped_folder(settings):
    """The folder of the shipped set of ``settings`` inside ``generated/``: ``"."`` for the seed's, else ``<rotor>_<support>``."""
    settings = derivation_settings(**settings)
    return "." if settings == DERIVATION_SETTINGS else f"{settings['rotor']}_{settings['support']}"


def configuration(settings):
    """``(rotor, support)`` of complete derivation settings."""
    return settings["rotor"], settings["support"]


def describe_configurations(configurations=CONFIGURATIONS):
    """``rotor = bearingless with support = pitch_roll, ...`` for messages."""
    return ", ".join(f"rotor = {rotor} with support = {support}" for rotor, support in configurations)


#: Key of the manifest entry that holds the SHA-256 of the rest of the
#: manifest (:func:`manifest_digest`): a manifest edited by hand fails it.
MANIFEST_DIGEST = "manifest_sha256"


def derivation_settings(model=None, **settings):
    """The complete, checked derivation settings.

    Parameters
    ----------
    model : runtime.parameters.Model or runtime.parameters.ArticulatedModel, optional
        Its ``MODEL_SETTINGS`` fields (``blades``) and its configuration
        (``CONFIGURATION_SETTINGS``) override the defaults.
    **settings
        Settings by name (``blades``, ``n_max``, ``rotor``, ``support``); they override the model's.

    Returns
    -------
    dict
        Every key of ``DERIVATION_SETTINGS``, in that order.

    Raises
    ------
    ValidationError
        For an unknown setting, or a value outside its range (the message
        names the setting and the range; ``rotor`` and ``support`` one of
        ``ROTORS``, ``SUPPORTS``: every pair is in ``CONFIGURATIONS``).
    """
    unknown = sorted(set(settings) - set(DERIVATION_SETTINGS))
    if unknown:
        raise ValidationError(
            f"unknown derivation setting(s) {', '.join(unknown)}; the settings are {', '.join(DERIVATION_SETTINGS)}", unknown[0]
        )
    given = {name: getattr(model, name) for name in MODEL_SETTINGS + CONFIGURATION_SETTINGS} if model is not None else {}
    out = {**DERIVATION_SETTINGS, **given, **settings}
    for name, allowed in (("rotor", ROTORS), ("support", SUPPORTS)):
        if out[name] not in allowed:
            raise ValidationError(f"{name} must be one of {', '.join(allowed)}, got {out[name]!r}", name)
    for name, low, high in (("blades", 3, None), ("n_max", 1, RITZ_FUNCTIONS_MAX)):
        value = out[name]
        if isinstance(value, bool) or not isinstance(value, int) or value < low or (high is not None and value > high):
            allowed = f">= {low}" if high is None else f"in {low} .. {high}"
            raise ValidationError(f"{name} must be an integer {allowed}, got {value!r}", name)
    return out


def settings_key(settings):
    """A folder name for one value of the derivation settings: 16 hex digits of the SHA-256 of their JSON."""
    text = json.dumps(derivation_settings(**settings), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def manifest_digest(manifest):
    """SHA-256 of a manifest's canonical JSON without its ``MANIFEST_DIGEST`` entry.

    ``derive`` writes it into the manifest; ``derive --check`` and the runtime
    recompute it, so that a manifest changed after it was written (say
    ``blades`` edited from 4 to 5) is refused rather than believed.
    """
    rest = {key: value for key, value in manifest.items() if key != MANIFEST_DIGEST}
    return hashlib.sha256(json.dumps(rest, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def derivation_sources(derive_folder):
    """The files the emitted code depends on: ``derive/*.py`` in name order, then this module."""
    return sorted(Path(derive_folder).glob("*.py")) + [Path(__file__).resolve()]


def source_hash(derive_folder):
    """SHA-256 over :func:`derivation_sources` (names and bytes).

    ``derive`` records this hash in the manifest; the runtime recomputes it
    (reading the files as bytes, never importing them) to notice that the
    derivation changed since ``generated/`` was written.
    """
    digest = hashlib.sha256()
    for path in derivation_sources(derive_folder):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()
