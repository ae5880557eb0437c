"""Eigenvalue derivatives of ``sensitivity.EigenvalueChain`` against central differences of ``eigen.linear_system``.

Route A: CasADi automatic differentiation of the generated functions, the
modal expansion of the Ritz mode's derivative and the eigenvector formula
``d lambda = y^H dA x / (y^H x)``. Route B: eigenvalues of the state matrix of
the numeric chain (``linear_system``, the compiled C functions) at ``p +- h``,
matched to the unperturbed ones by distance.
"""

import numpy as np
import pytest

from groundres.runtime import eigen
from groundres.runtime.errors import ValidationError
from groundres.runtime.parameters import Model
from groundres.runtime.sensitivity import EigenvalueChain

#: Every kind of parameter: elastomer stations and amplitude (through the Ritz
#: eigenproblem and K'(X)), elastomer coefficients, blade, fuselage and landing gear.
NAMES = ("xi1", "xi2", "amplitude", "K1", "K3", "h1", "F", "alpha_nominal", "xi_h", "I_x", "roll_frequency_hz", "zeta_roll")


def _eigenvalues(model, rpm, values):
    system = eigen.linear_system(model, rpm, **values)
    return np.linalg.eigvals(eigen.state_matrix(system.M, system.C, system.K))


def _central_difference(model, rpm, names, p, reference, i, ties=lambda v: v, relative=1e-6):
    h = relative * abs(p[i])
    plus, minus = (p + s * h * np.eye(len(p))[i] for s in (1, -1))
    matched = []
    for q in (plus, minus):
        lam = _eigenvalues(model, rpm, ties(dict(zip(names, q))))
        matched.append(np.take_along_axis(lam, np.argmin(np.abs(lam[:, None, :] - reference[:, :, None]), axis=-1), axis=-1))
    return (matched[0] - matched[1]) / (2 * h)


def test_chain_reproduces_the_numeric_system():
    """The symbolic chain (serialized CasADi functions) gives the M, C, K of linear_system (compiled C)."""
    model = Model(zeta_roll=0.082, zeta_pitch=0.0529)
    rpm = np.array([300.0, 525.0, 650.0])
    values = {"xi1": 0.05, "xi2": 0.3, "amplitude": 0.0002}
    derivatives = EigenvalueChain(model, tuple(values), rpm).evaluate(list(values.values()))
    system = eigen.linear_system(model, rpm, **values)
    for ours, theirs in ((derivatives.M, system.M), (derivatives.C, system.C), (derivatives.K, system.K)):
        np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-12 * np.abs(theirs).max())


def test_derivatives_equal_central_differences():
    model = Model(zeta_roll=0.082, zeta_pitch=0.0529)
    rpm = np.array([300.0, 450.0, 525.0, 650.0])
    p = np.array([getattr(model, name) for name in NAMES])
    derivatives = EigenvalueChain(model, NAMES, rpm).evaluate(p)
    for i, name in enumerate(NAMES):
        fd = _central_difference(model, rpm, NAMES, p, derivatives.lam, i)
        ad = derivatives.dlam[..., i]
        scale = np.abs(ad).max()
        assert scale > 0, name
        assert np.abs(fd - ad).max() <= 2e-6 * scale, name


def test_derivatives_near_a_coalescence():
    """Two eigenvalues 2e-3 per rev apart, 6e-5 in zeta from their coalescence (479.114 rpm, zeta 0.017263): still exact."""
    model = Model(zeta_roll=0.01732, zeta_pitch=0.01732)
    rpm = np.array([479.114])
    names = ("zeta_roll", "xi1", "amplitude")
    tie = lambda values: {**values, "zeta_pitch": values["zeta_roll"]}  # noqa: E731
    p = np.array([0.01732, model.xi1, model.amplitude])
    derivatives = EigenvalueChain(model, names, rpm, ties=["zeta_pitch=zeta_roll"]).evaluate(p)
    upper = derivatives.lam[0][derivatives.lam[0].imag > 0]
    gaps = np.abs(upper[:, None] - upper[None, :]) + np.eye(upper.size)
    assert gaps.min() < 2e-3  # the test is where it says it is
    away = EigenvalueChain(model, names, [300.0], ties=["zeta_pitch=zeta_roll"]).evaluate(p)
    assert np.abs(derivatives.dlam[..., 0]).max() > 5 * np.abs(away.dlam[..., 0]).max()  # 10x larger than at 300 rpm
    for i, name in enumerate(names):
        fd = _central_difference(model, rpm, names, p, derivatives.lam, i, ties=tie, relative=1e-7)
        ad = derivatives.dlam[..., i]
        assert np.abs(fd - ad).max() <= 2e-5 * np.abs(ad).max(), name


def test_uniform_blade_factors_are_parameters_of_the_chain():
    """d/d blade_damping_scale and d/d blade_stiffness_scale (every blade alike) against central differences."""
    model = Model(zeta_roll=0.082, zeta_pitch=0.0529, blade_damping_scale=(0.8,) * 4)
    rpm = np.array([450.0, 525.0, 650.0])
    names = ("blade_damping_scale", "blade_stiffness_scale")
    p = np.array([0.8, 1.0])
    derivatives = EigenvalueChain(model, names, rpm).evaluate(p)
    system = eigen.linear_system(model, rpm)
    np.testing.assert_allclose(derivatives.C, system.C, rtol=1e-12, atol=1e-12 * np.abs(system.C).max())
    for i, name in enumerate(names):
        fd = _central_difference(model, rpm, names, p, derivatives.lam, i)
        ad = derivatives.dlam[..., i]
        assert np.abs(ad).max() > 0 and np.abs(fd - ad).max() <= 2e-6 * np.abs(ad).max(), name
    with pytest.raises(ValidationError, match="differs between blades"):
        EigenvalueChain(model.replace(blade_damping_scale=(0.0, 1.0, 1.0, 1.0)), ["zeta_roll"], rpm)


def test_tied_field_follows_its_source():
    """d/d zeta_roll with zeta_pitch = 0.645 zeta_roll is the sum of both partial derivatives."""
    model = Model(zeta_roll=0.3, zeta_pitch=0.645 * 0.3)
    rpm = np.array([400.0, 600.0])
    tied = EigenvalueChain(model, ["zeta_roll"], rpm, ties=["zeta_pitch=0.645*zeta_roll"]).evaluate([0.3])
    both = EigenvalueChain(model, ["zeta_roll", "zeta_pitch"], rpm).evaluate([0.3, 0.645 * 0.3])
    np.testing.assert_allclose(tied.dlam[..., 0], both.dlam[..., 0] + 0.645 * both.dlam[..., 1], rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("names, ties, words", [
    (["xi3"], [], "not a scalar model field"),
    (["blades"], [], "not a scalar model field"),
    (["xi1", "xi1"], [], "distinct"),
    (["zeta_roll"], ["zeta_roll=2*zeta_roll"], "is varied"),
    (["zeta_roll"], ["zeta_pitch=0.6*xi1"], "must be one of the varied"),
])
def test_bad_parameters_are_refused(names, ties, words):
    with pytest.raises(ValidationError, match=words):
        EigenvalueChain(Model(), names, [400.0], ties=ties)
