"""Linear eigenanalysis: the published peak, time responses, labels through coalescence."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.signal import find_peaks

from groundres.runtime import eigen
from groundres.runtime.errors import ValidationError
from groundres.runtime.parameters import Model
from groundres.runtime.studies import location_study, unstable_ranges


@pytest.fixture(scope="module")
def baseline():
    return eigen.eigen_sweep(Model(), np.arange(50, 700.5, 1.0))


def test_published_baseline_roll_instability(baseline):
    """Published: largest roll-mode instability about 1.67 1/s near 520 rpm."""
    roll = baseline[baseline["mode"] == "body_roll"]
    worst = roll.loc[roll["sigma_per_s"].idxmax()]
    assert worst["sigma_per_s"] == pytest.approx(1.67, rel=0.05)
    assert worst["rpm"] == pytest.approx(520, abs=15)
    # With no support damping roll is marginally unstable (sigma ~ 1e-3) over a wide range;
    # the ground-resonance band proper, sigma > 0.1 1/s, is where roll meets regressive lag.
    band = roll[roll["sigma_per_s"] > 0.1]["rpm"]
    assert 460 < band.min() < 500 and 550 < band.max() < 590
    assert unstable_ranges(baseline, "body_roll")[-1][0] < band.min()


def _growth_rate_of_time_response(system, index, label_lam):
    """Integrate M x'' + C x' + K x = 0 from the real part of one mode; fit log of the roll peaks."""
    M, C, K = (a[index] for a in (system.M, system.C, system.K))
    A = eigen.state_matrix(M, C, K)
    lam, vec = np.linalg.eig(A)
    j = np.argmin(np.abs(lam - label_lam))
    y0 = np.real(vec[:, j]) / np.abs(vec[:, j]).max()
    period = 2 * np.pi / abs(lam[j].imag)
    t_end = 30 * period
    sol = solve_ivp(lambda t, y: A @ y, (0, t_end), y0, rtol=1e-11, atol=1e-13, dense_output=True, method="DOP853")
    t = np.linspace(0, t_end, 60000)
    roll = sol.sol(t)[3]
    peaks, _ = find_peaks(roll)
    slope = np.polyfit(t[peaks], np.log(roll[peaks]), 1)[0]
    return slope * system.Omega[index]


@pytest.mark.parametrize("rpm, zeta, label", [(520.0, 0.0, "body_roll"), (600.0, 0.05, "body_roll"), (300.0, 0.05, "body_pitch")])
def test_eigenvalue_equals_decay_rate_of_time_response(rpm, zeta, label):
    model = Model(zeta_roll=zeta, zeta_pitch=zeta)
    lam, Omega = eigen.modal_eigenvalues(model, [rpm])
    mode_lam = lam[0, eigen.MODE_LABELS.index(label)]
    system = eigen.linear_system(model, np.array([rpm]))
    measured = _growth_rate_of_time_response(system, 0, mode_lam)
    assert measured == pytest.approx(mode_lam.real * Omega[0], rel=1e-4)


def test_labels_follow_the_physics_without_swaps(baseline):
    freq = baseline.pivot(index="rpm", columns="mode", values="freq_hz")
    sigma = baseline.pivot(index="rpm", columns="mode", values="sigma_per_s")
    assert np.all(freq["lag_progressive"] > freq["lag_regressive"])
    assert np.all(freq["lag_progressive"] > freq["body_roll"])
    # body modes stay near their support frequencies, 2 Hz and 4 Hz, at every speed
    assert freq["body_pitch"].between(1.8, 2.25).all()
    assert freq["body_roll"].between(3.6, 4.4).all()
    # no jumps between neighbouring speeds (1 rpm apart), through the coalescences
    assert np.abs(np.diff(freq.to_numpy(), axis=0)).max() < 0.3
    assert np.abs(np.diff(sigma.to_numpy(), axis=0)).max() < 0.3


def test_location_study_equals_separate_sweeps():
    model = Model()
    rpm = np.arange(450, 600.5, 5.0)
    study = location_study(model, [0.05, 0.1], [0.2, 0.3], rpm)
    for row in study.itertuples():
        sweep = eigen.eigen_sweep(model.replace(xi1=row.xi1, xi2=row.xi2), rpm)
        roll = sweep[sweep["mode"] == "body_roll"]
        worst = roll.loc[roll["sigma_per_s"].idxmax()]
        assert row.max_sigma_roll_per_s == pytest.approx(worst["sigma_per_s"], rel=1e-10)
        assert row.rpm_at_max_roll == worst["rpm"]


def test_support_damping_stabilises_roll():
    rpm = np.arange(450, 600.5, 5.0)
    undamped = eigen.eigen_sweep(Model(), rpm)
    damped = eigen.eigen_sweep(Model(zeta_roll=0.082, zeta_pitch=0.0529), rpm)
    worst = lambda f: f[f["mode"] == "body_roll"]["sigma_per_s"].max()  # noqa: E731
    assert worst(damped) < worst(undamped) - 0.1


def test_amplitude_outside_the_elastomer_law_is_refused():
    with pytest.raises(ValidationError, match="K'\\(X\\) <= 0"):
        eigen.eigen_sweep(Model(amplitude=0.0006), [400.0])


def test_large_amplitude_is_flagged_as_extrapolation():
    frame = eigen.eigen_sweep(Model(amplitude=0.00035), [400.0])
    assert any("the range the elastomer polynomial was fitted to" in w for w in frame.attrs["warnings"])
    assert eigen.eigen_sweep(Model(), [400.0]).attrs["warnings"] == []


def test_blade_count_must_match_generated_code():
    with pytest.raises(ValidationError, match="groundres derive --blades 5"):
        eigen.eigen_sweep(Model(blades=5), [400.0])


def test_too_many_modes_is_refused():
    with pytest.raises(ValidationError, match="modes must satisfy 1 <= modes <= 16"):
        eigen.eigen_sweep(Model(modes=17), [400.0])
