"""The n-mode nonlinear lag equations: Gamma form, single-mode reduction, coupling, emitted functions."""

import numpy as np
import pytest
import sympy as sp

from groundres.derive import blade, isolated_lag, multiple_scales

ALPHAS = (blade.alpha3, blade.alpha5, blade.alpha7)


@pytest.mark.parametrize("n", [1, 2, 3])
@pytest.mark.parametrize("order", [3, 5, 7])
def test_lagrange_equations_equal_gamma_sums(n, order):
    zddot, _ = isolated_lag.modal_equations(n, order)
    difference = sp.expand(zddot - isolated_lag.gamma_form(n, order))
    assert difference == sp.zeros(n, 1)


def test_gamma_form_has_the_full_symmetric_products():
    """Coefficient of z_1 z_2^2 in mode 1's cubic term is 3 Psi1^2 Psi2^2 (the 3 orderings of Gamma_1122)."""
    _, (_, Psi, z, _) = isolated_lag.modal_equations(2)
    cubic = isolated_lag.gamma_form(2, 3)[0].coeff(blade.alpha3)
    assert sp.Poly(cubic, *z).coeff_monomial(z[0] * z[1] ** 2) == 3 * Psi[0] ** 2 * Psi[1] ** 2


def test_truncation_is_setting_the_higher_alphas_to_zero():
    full, _ = isolated_lag.modal_equations(3, 7)
    for order, zeros in ((5, {blade.alpha7: 0}), (3, {blade.alpha5: 0, blade.alpha7: 0})):
        truncated, _ = isolated_lag.modal_equations(3, order)
        assert sp.expand(full.subs(zeros) - truncated) == sp.zeros(3, 1)


def test_one_mode_is_the_multiple_scales_oscillator():
    (zddot,), ((w,), (psi,), (z,), _) = isolated_lag.modal_equations(1)
    a3, a5, a7 = isolated_lag.single_mode_coefficients()
    assert (a3, a5, a7) == (blade.alpha3 * psi**4, blade.alpha5 * psi**6, blade.alpha7 * psi**8)
    s = multiple_scales.oscillator_symbols()
    oscillator = w**2 * z - s.a3 * z**3 + s.a5 * z**5 - s.a7 * z**7  # z'' + oscillator = 0
    assert sp.expand(zddot + oscillator.subs({s.a3: a3, s.a5: a5, s.a7: a7})) == 0


def test_linear_part_is_the_modal_frequencies():
    zddot, (omega, _, z, _) = isolated_lag.modal_equations(3)
    linear = zddot.subs({a: 0 for a in ALPHAS})
    assert linear == sp.Matrix([-omega[i] ** 2 * z[i] for i in range(3)])


def test_coupling_correction_matches_hand_harmonic_balance():
    """-(3 alpha3^2 Psi1^6 A^4 / (2 w)) sum_j Psi_j^2 (9/16/(w_j^2 - w^2) + 1/16/(w_j^2 - 9 w^2))."""
    shift, A = isolated_lag.coupling_correction(3)
    omega, Psi, _, _ = isolated_lag.modal_symbols(3)
    w = omega[0]
    hand = -(3 * blade.alpha3**2 * Psi[0] ** 6 * A**4 / (2 * w)) * sum(
        Psi[j] ** 2 * (sp.Rational(9, 16) / (omega[j] ** 2 - w**2) + sp.Rational(1, 16) / (omega[j] ** 2 - 9 * w**2))
        for j in (1, 2)
    )
    assert sp.simplify(shift - hand) == 0


@pytest.fixture(scope="module")
def emitted():
    return {f.name(): f for f, _ in isolated_lag.functions({})}


def test_emitted_modal_equations_match_sympy(emitted):
    n = 3
    zddot, (omega, Psi, z, zdot) = isolated_lag.modal_equations(n)
    rng = np.random.default_rng(1)
    values = {
        "omega": [0.78, 4.5, 11.7], "Psi": [-0.033, -0.014, 0.32],
        "alpha3": 8.3e8, "alpha5": 9.7e15, "alpha7": 3.8e22,
        "z": rng.normal(scale=2e-3, size=n), "zdot": rng.normal(scale=1e-3, size=n),
    }
    reference = sp.lambdify([omega, Psi, *ALPHAS, z], list(zddot), "numpy")(
        values["omega"], values["Psi"], values["alpha3"], values["alpha5"], values["alpha7"], values["z"])
    out = np.asarray(emitted[f"isolated_lag_modal_{n}"](*values.values())).ravel()
    assert out == pytest.approx(reference, rel=1e-13)


def test_emitted_frequency_amplitude_matches_derivation(emitted):
    s = multiple_scales.oscillator_symbols()
    point = {s.w: 0.776, s.a3: 997.0, s.a5: 1.27e7, s.a7: 5.47e10, s.A: 0.004}
    for order in isolated_lag.ORDERS:
        expected = float(multiple_scales.frequency_amplitude(order).subs(point))
        assert float(emitted[f"isolated_lag_frequency_amplitude_{order}"](*point.values())) == pytest.approx(expected, rel=1e-14)
    published = float(multiple_scales.published_frequency_amplitude().subs(point))
    assert float(emitted["isolated_lag_frequency_amplitude_published"](*point.values())) == pytest.approx(published, rel=1e-14)


def test_every_mode_count_is_emitted(emitted):
    names = set(emitted)
    assert {f"isolated_lag_modal_{n}" for n in range(1, isolated_lag.N_MODES_MAX + 1)} <= names
    assert {f"isolated_lag_coupling_{n}" for n in range(2, isolated_lag.N_MODES_MAX + 1)} <= names
