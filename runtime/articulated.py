"""Linear eigenanalysis of the articulated rotor on the translating hub (``parameters.ArticulatedModel``).

At each rotor speed ``Omega`` (rad/s):

1. the generated multiblade equations (``contract.articulated_linear("hub_xy")``,
   derived in ``derive/articulated.py``) ``M X'' + C X' + K X = 0`` in
   ``X = (z_c, z_s, x, y)``: the cyclic lag angles (rad) and the hub's
   displacement (m), time ``tau = Omega t``; they are Coleman and Feingold's
   equations (``tests/derive/test_articulated.py``);
2. the eigenvalues of the state matrix ``[[0, I], [-M^-1 K, -M^-1 C]]``
   (``eigen.state_matrix``): ``s = sigma +- i omega`` per rev, dimensional
   ``sigma Omega`` (1/s) and ``omega Omega/(2 pi)`` (Hz, fixed frame);
3. the four coupled modes labelled ``lag_regressive``, ``lag_progressive``,
   ``hub_x``, ``hub_y`` (``body_pitch``, ``body_roll`` on the pitch/roll
   support) by their kinetic-energy fractions and tracked along speed by
   ``eigen.track_modes`` (the rows ``x``, ``y`` take the places of the seed's
   ``theta_y``, ``theta_x``);
4. the collective lag ``z_0`` (and, for an even number of blades, the
   differential lag, which obeys the same equation): one blade on a fixed
   hub, ``M0 z'' + C0 z' + K0 z = 0``, ``lag_collective`` and ``lag_differential``.

Dissimilar blades (each blade's own ``k_lag``, ``c_lag``) are the rotating-frame
equations' (:func:`time_parameters` packs their ``p``; ``floquet`` analyses them).
"""

import numpy as np
import pandas as pd

from . import contract, eigen, generated
from .evaluate import evaluate_mapped
from .model_points import ModelPoints, check_points, uniform_factor
from .operating_point import check_rpm, rpm_to_rad_s
from .parameters import ArticulatedModel

#: Labels of the four coupled modes of each support, in the order of every mode axis.
SUPPORT_MODE_LABELS = {"hub_xy": ("lag_regressive", "lag_progressive", "hub_x", "hub_y"), "pitch_roll": eigen.MODE_LABELS}
MODE_LABELS = SUPPORT_MODE_LABELS["hub_xy"]

#: Labels of the lag modes that decouple from the hub: the collective, and for an even number of blades the differential.
DECOUPLED_LABELS = ("lag_collective", "lag_differential")

#: Coordinates of the multiblade equations of each support: rows of ``M``, ``C``, ``K`` and of the mode shapes.
SUPPORT_COORDINATES = {"hub_xy": ("z_c", "z_s", "x", "y"), "pitch_roll": eigen.COORDINATES}

#: The energy fractions of ``eigen_sweep`` of each support, in its column order: name -> coordinates summed.
SUPPORT_FRACTIONS = {"hub_xy": {"lag": ("z_c", "z_s"), "hub_x": ("x",), "hub_y": ("y",)}, "pitch_roll": eigen.FRACTIONS}

#: The model's field of each input of the generated functions (``contract.ARTICULATED_LINEAR_INPUTS``,
#: ``contract.ARTICULATED_TIME_SHARED``) but ``Omega``.
INPUT_FIELDS = {
    "m_b": "blade_mass_kg", "S_b": "blade_first_moment_kg_m", "I_b": "blade_inertia_kg_m2", "e": "hinge_offset_m",
    "k_lag": "lag_spring_n_m_per_rad", "c_lag": "lag_damper_n_m_s_per_rad",
    "M_x": "hub_mass_x_kg", "M_y": "hub_mass_y_kg", "K_x": "hub_stiffness_x_n_per_m", "K_y": "hub_stiffness_y_n_per_m",
    "C_x": "hub_damping_x_n_s_per_m", "C_y": "hub_damping_y_n_s_per_m",
    "h": "hub_height_m", "I_pitch": "fuselage_pitch_inertia_kg_m2", "I_roll": "fuselage_roll_inertia_kg_m2",
    "K_pitch": "pitch_stiffness_n_m_per_rad", "K_roll": "roll_stiffness_n_m_per_rad",
    "C_pitch": "pitch_damping_n_m_s_per_rad", "C_roll": "roll_damping_n_m_s_per_rad",
}


def time_parameters(model: ArticulatedModel, rpm: float) -> np.ndarray:
    """The parameter vector ``p`` of the generated rotating-frame equations (``contract.articulated_time_function``) at ``rpm``.

    Packed by the generated ``contract.articulated_time_packer`` of the
    model's support from the shared scalars (``contract.ARTICULATED_TIME_SHARED``,
    SI: ``Omega`` in rad/s, then the model's fields) and each blade's own lag
    spring ``s_k k_lag`` (N m/rad) and damper ``d_k c_lag`` (N m s/rad),
    ``s_k``, ``d_k`` the model's ``blade_stiffness_scale``,
    ``blade_damping_scale`` (blade ``k`` at ``psi_k = tau + 2 pi k/N``).

    Parameters
    ----------
    model : ArticulatedModel
        Any per-blade factors.
    rpm : float
        One rotor speed, rpm, within ``operating_point.RPM_RANGE``.

    Returns
    -------
    numpy.ndarray
        ``p``, one-dimensional.
    """
    code = generated.for_model(model)
    code.check_blades(model)
    Omega = float(rpm_to_rad_s(check_rpm(float(rpm))))
    shared = {"Omega": Omega, **{name: float(getattr(model, INPUT_FIELDS[name]))
                                 for name in contract.ARTICULATED_TIME_SHARED[model.support][1:]}}
    scale = {"k_lag": model.blade_stiffness_scale, "c_lag": model.blade_damping_scale}
    blades = {name: getattr(model, INPUT_FIELDS[name]) * np.asarray(scale[name]) for name in contract.ARTICULATED_TIME_BLADE}
    return code.load(contract.articulated_time_packer(model.support))(**shared, **blades)["p"].full().ravel()


def linear_inputs(model) -> list:
    """The inputs of the generated ``contract.articulated_linear(support)`` but ``Omega``, in order, from the model's fields.

    ``ARTICULATED_LINEAR_INPUTS[support][1:]`` (SI), the lag spring and
    damper times the blades' uniform factors (``blade_stiffness_scale`` on
    ``k_lag``, ``blade_damping_scale`` on ``c_lag``,
    ``model_points.uniform_factor``).

    Parameters
    ----------
    model : ArticulatedModel or model_points.ModelPoints
        Fields given at points are arrays (shape ``P``) or CasADi
        expressions; they are passed on as they are.

    Returns
    -------
    list
        Numbers, arrays or expressions, one per input.
    """
    factors = {"k_lag": uniform_factor(model, "blade_stiffness_scale"), "c_lag": uniform_factor(model, "blade_damping_scale")}
    return [getattr(model, INPUT_FIELDS[name]) * factors.get(name, 1.0) for name in contract.ARTICULATED_LINEAR_INPUTS[model.support][1:]]


def linear_system(model: ArticulatedModel, rpm, **fields) -> tuple[np.ndarray, ...]:
    """The multiblade matrices of the coupled and of the collective lag at each operating point.

    Parameters
    ----------
    model : ArticulatedModel
        Identical blades: a per-blade factor (``blade_damping_scale`` on
        ``c_lag``, ``blade_stiffness_scale`` on ``k_lag``) the same on every
        blade; dissimilar blades are ``floquet``'s.
    rpm : float or array_like
        Rotor speed(s), rpm, within ``operating_point.RPM_RANGE``.
    **fields : float or array_like, optional
        Scalar fields of the model's configuration
        (``model_points.variable_fields``) at points, broadcasting against
        ``rpm`` (e.g. ``lag_damper_n_m_s_per_rad=c[:, None]``); every point
        must pass the model's checks (``model_points.point_validity`` finds
        those that do).

    Returns
    -------
    tuple of numpy.ndarray
        ``(Omega, M, C, K, M0, C0, K0)``: ``Omega`` (rad/s) of shape ``P``,
        the broadcast shape of ``rpm`` and the fields; ``M, C, K`` of shape
        ``P + (4, 4)`` in ``SUPPORT_COORDINATES`` order (SI over ``Omega^2``,
        time over ``1/Omega``); ``M0, C0, K0`` of shape ``P + (1, 1)``.
    """
    code = generated.for_model(model)
    code.check_blades(model)
    check_points(model, **fields)
    values = linear_inputs(ModelPoints(model, **fields))
    Omega = rpm_to_rad_s(check_rpm(rpm))
    shape = np.broadcast_shapes(Omega.shape, *(np.shape(v) for v in values))
    M, C, K, *collective = evaluate_mapped(code.load(contract.articulated_linear(model.support)), Omega, *values)
    return (np.broadcast_to(Omega, shape), M, C, K, *(np.reshape(c, shape + (1, 1)) for c in collective))


def mode_labels(model: ArticulatedModel) -> tuple:
    """The labels of every mode of the eigenanalysis, in the order of its mode axis.

    The four coupled modes of the support (``SUPPORT_MODE_LABELS``), then
    ``lag_collective`` and, for an even number of blades, ``lag_differential``
    (the same eigenvalue: it obeys the collective's equation).
    """
    return SUPPORT_MODE_LABELS[model.support] + DECOUPLED_LABELS[:2 if model.blades % 2 == 0 else 1]


def _collective_mode(M0, C0, K0):
    """The less stable eigenvalue (per rev) of ``M0 z'' + C0 z' + K0 z = 0`` with ``omega >= 0``, shape ``P``."""
    lam, _ = eigen.oscillatory_modes(eigen.state_matrix(M0, C0, K0))
    return lam[..., 0]


def _tracked_modes(model, rpm, fields):
    """``(Omega, lam, vec, weights)`` at the points ``P = fields' shape + (n_speeds,)``.

    ``lam``: every mode's eigenvalue per rev, ``P + (n_modes,)`` in
    ``mode_labels`` order, the coupled ones tracked along the last axis of
    ``P`` (``eigen.track_modes``); ``vec``, ``weights``: the coupled modes'
    displacement vectors ``P + (4, 4)`` and kinetic-energy weights ``P + (4,)``.
    """
    Omega, M, C, K, M0, C0, K0 = linear_system(model, rpm, **fields)
    lam, vec = eigen.oscillatory_modes(eigen.state_matrix(M, C, K))
    weights = eigen.kinetic_energy_weights(model, M)
    lam, vec = eigen.track_modes(lam, vec, weights)
    decoupled = len(mode_labels(model)) - lam.shape[-1]
    lam = np.concatenate([lam, np.repeat(_collective_mode(M0, C0, K0)[..., None], decoupled, axis=-1)], axis=-1)
    return Omega, lam, vec, weights


def modal_eigenvalues(model: ArticulatedModel, rpm, **fields) -> tuple[np.ndarray, np.ndarray]:
    """Every mode's eigenvalue per rev, in ``mode_labels(model)`` order, at many points, and ``Omega``.

    The articulated rotor's counterpart of ``eigen.modal_eigenvalues``, for
    the design studies (``plane``, ``optimize``).

    Parameters
    ----------
    model : ArticulatedModel
        The fields not given.
    rpm : array_like
        One-dimensional, strictly increasing speeds (rpm): the axis along
        which the coupled modes are tracked.
    **fields : array_like
        Fields of ``model_points.variable_fields(model)`` at points, shape
        ``P' + (1,)`` or broadcasting against ``rpm`` on the last axis; every
        point valid (``model_points.point_validity``).

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Eigenvalues ``s = sigma + i omega`` per rev, ``P + (n_modes,)`` with
        ``P`` the broadcast shape of the fields and ``rpm``, and ``Omega``
        (rad/s) broadcast to ``P``.
    """
    Omega, lam, _, _ = _tracked_modes(model, eigen.speed_axis(rpm), fields)
    return lam, Omega


def eigen_sweep(model: ArticulatedModel, rpm) -> pd.DataFrame:
    """Frequencies, decay rates and energy fractions of the articulated rotor's modes versus rotor speed.

    Parameters
    ----------
    model : ArticulatedModel
    rpm : float or array_like
        One speed, or a one-dimensional, strictly increasing sequence of speeds, rpm.

    Returns
    -------
    pandas.DataFrame
        One row per speed and mode (``mode_labels``: those of the model's
        support, ``SUPPORT_MODE_LABELS``, then ``lag_collective`` and, for an
        even number of blades, ``lag_differential``): ``rpm``, ``mode``,
        ``freq_hz``, ``sigma_per_s`` (``> 0`` is unstable), ``damping_ratio``
        (``-sigma/|s|``) and the kinetic-energy fractions
        (``SUPPORT_FRACTIONS``; they sum to 1): ``lag_fraction``,
        ``hub_x_fraction``, ``hub_y_fraction`` on the translating hub,
        ``lag_fraction``, ``roll_fraction``, ``pitch_fraction`` on the
        pitch/roll support. ``attrs["warnings"]`` is empty.
    """
    rpm = eigen.speed_axis(rpm)
    Omega, lam, vec, weights = _tracked_modes(model, rpm, {})
    fractions = eigen.energy_fractions(vec, weights)
    names, coordinates = SUPPORT_FRACTIONS[model.support], SUPPORT_COORDINATES[model.support]
    # energy fractions by name, (speeds, names, modes): the coupled modes' from their shapes, the decoupled pure lag
    coupled = np.stack([fractions[:, [coordinates.index(c) for c in summed], :].sum(axis=1) for summed in names.values()], axis=1)
    labels = mode_labels(model)
    decoupled = np.zeros((rpm.size, len(names), len(labels) - coupled.shape[-1]))
    decoupled[:, list(names).index("lag"), :] = 1.0
    by_name = np.concatenate([coupled, decoupled], axis=2)
    with np.errstate(invalid="ignore"):
        damping_ratio = -lam.real / np.abs(lam)
    n = len(labels)
    columns = {
        "rpm": np.repeat(rpm, n),
        "mode": np.tile(labels, rpm.size),
        "freq_hz": (np.abs(lam.imag) * Omega[:, None] / (2 * np.pi)).ravel(),
        "sigma_per_s": (lam.real * Omega[:, None]).ravel(),
        "damping_ratio": damping_ratio.ravel(),
    }
    columns.update({f"{name}_fraction": by_name[:, i, :].ravel() for i, name in enumerate(names)})
    frame = pd.DataFrame(columns)
    frame.attrs["warnings"] = []
    return frame
