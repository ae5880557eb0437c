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
from pathlib import Path

#: Elastomer parameters in the order of the generated elastomer functions
#: (``params`` input): spring ``K1, K3, K5, K7`` (N/m^k), Coulomb ``F`` (N),
#: hysteretic ``h1`` (N/m).
ELASTOMER_PARAMETERS = ("K1", "K3", "K5", "K7", "F", "h1")

#: Variants of the in-phase describing function ``K'(X)``: harmonic balance
#: (``c7 = 35/64``) or the published source's ``c7 = 1/2``.
DESCRIBING_VARIANTS = ("exact", "published")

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

#: Named scalar parameters of the time-domain functions, in the order of the
#: packed vector ``p`` (the modal integrals ``J`` follow them). Linear law:
#: ``cstar``; nonlinear law: ``alpha3, alpha5, alpha7, fhat, hhat, epshat``.
TIME_PARAMETERS = (
    "omega1", "Psi1", "Phi1", "xi_h", "I_x", "I_y", "K_x", "K_y", "C_x", "C_y",
    "cstar", "alpha3", "alpha5", "alpha7", "fhat", "hhat", "epshat",
)

#: Parts emitted for each time-domain variant, and those emitted with a Jacobian.
TIME_PARTS = ("mass", "forcing", "dae", "energy")
TIME_PARTS_WITH_JACOBIAN = ("mass", "forcing", "dae")

#: The functions that pack ``p`` and give the modal integrands.
TIME_PARAMETER_PACKER = "rotor_fuselage_time_parameters"
MODAL_INTEGRANDS = "modal_integrands"

#: The linear multiblade equations and the blade's Rayleigh-Ritz matrices.
LINEAR_MULTIBLADE = "rotor_fuselage_linear"
BLADE_RITZ = "blade_ritz"
CANTILEVER_BASIS = "cantilever_basis"
ELASTOMER_FORCE = "elastomer_force"
ISOLATED_LAG_SINGLE_MODE = "isolated_lag_single_mode"


def time_function(law, kinematics, part):
    """Name of a generated time-domain function, e.g. ``rotor_fuselage_nonlinear_elastomer_nonlinear_kinematics_dae``."""
    return f"rotor_fuselage_{law}_elastomer_{kinematics}_kinematics_{part}"


def describing_function(variant):
    """Name of the generated describing functions ``(K'(X), K''(X))`` of ``variant``."""
    return f"elastomer_describing_{variant}"


def isolated_lag_modal(n):
    """Name of the generated accelerations of the ``n``-mode isolated-lag equations."""
    return f"isolated_lag_modal_{n}"


def isolated_lag_coupling(n):
    """Name of the generated frequency shift of mode 1 by its coupling to modes ``2 .. n``."""
    return f"isolated_lag_coupling_{n}"


def frequency_amplitude(order):
    """Name of the generated multiple-scales ``omega_N(A)`` with the spring to ``order`` (or ``"published"``)."""
    return f"isolated_lag_frequency_amplitude_{order}"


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
