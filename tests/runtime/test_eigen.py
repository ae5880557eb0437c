"""Linear eigenanalysis: the published peak, time responses, labels through coalescence,
mode shapes and energy fractions, blocks of work, the docs' tables."""

import importlib.util
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.signal import find_peaks

from groundres.runtime import eigen, generated
from groundres.runtime.errors import ValidationError
from groundres.runtime.parameters import TIME_DOMAIN_DAMPING, Model
from groundres.runtime.studies import configuration_sweeps, convergence_in_modes, least_stable, location_study, unstable_ranges

DOCS = Path(__file__).resolve().parents[2] / "docs"
DAMPED = Model(**TIME_DOMAIN_DAMPING)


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


@pytest.mark.parametrize("model", [Model(), DAMPED], ids=["baseline", "support damping"])
def test_location_study_equals_separate_sweeps(model):
    """Route A: one vectorized study; route B: one eigen_sweep per location, reduced here."""
    rpm = np.arange(450, 600.5, 5.0)
    study = location_study(model, [0.05, 0.1], [0.2, 0.3], rpm)
    for row in study.itertuples():
        sweep = eigen.eigen_sweep(model.replace(xi1=row.xi1, xi2=row.xi2), rpm)
        for mode, sigma, at in (("body_roll", row.max_sigma_roll_per_s, row.rpm_at_max_roll),
                                ("body_pitch", row.max_sigma_pitch_per_s, row.rpm_at_max_pitch)):
            modal = sweep[sweep["mode"] == mode]
            worst = modal.loc[modal["sigma_per_s"].idxmax()]
            assert sigma == pytest.approx(worst["sigma_per_s"], rel=1e-10) and at == worst["rpm"]
        worst = sweep.loc[sweep["sigma_per_s"].idxmax()]
        assert row.max_sigma_per_s == pytest.approx(worst["sigma_per_s"], rel=1e-10)
        assert (row.rpm_at_max, row.mode_at_max) == (worst["rpm"], worst["mode"])


def test_location_study_names_the_unstable_mode_whatever_its_label():
    """The issue's reproducer: with support damping every roll and pitch peak is negative, yet the
    lag-labelled coupled mode is unstable (+0.88 1/s near 525 rpm at the baseline stations)."""
    study = location_study(DAMPED, [0.02, 0.05, 0.1], [0.2, 0.25, 0.3], np.arange(250, 701, 5))
    assert (study["max_sigma_roll_per_s"] < 0).all() and (study["max_sigma_pitch_per_s"] < 0).all()
    baseline = study[(study["xi1"] == 0.1) & (study["xi2"] == 0.25)].iloc[0]
    assert baseline["max_sigma_per_s"] == pytest.approx(0.88, abs=0.01)
    assert baseline["mode_at_max"] == "lag_regressive" and 515 <= baseline["rpm_at_max"] <= 535
    unstable = study[study["max_sigma_per_s"] > 0]
    assert len(unstable) > 0 and (unstable["mode_at_max"] == "lag_regressive").all()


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


def test_headline_result_to_the_precision_quoted():
    """docs/eigen.md, docs/index.md and the README quote 1.680 1/s at 523 rpm (n = 8, 0.5-rpm grid).

    A pin of a number the code produced: the published value it is compared with
    independently is ``about 1.67 near 520`` (test_published_baseline_roll_instability);
    this test keeps the printed digits true.
    """
    frame = eigen.eigen_sweep(Model(), np.arange(440, 620.25, 0.5))
    worst = least_stable(frame)
    assert (worst["mode"], round(worst["sigma_per_s"], 3), worst["rpm"]) == ("body_roll", 1.680, 523.0)


def _tables():
    spec = importlib.util.spec_from_file_location("linear_tables", DOCS / "linear_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("name", [n for n in _tables().TABLES if n not in _tables().SLOW])
def test_docs_tables_are_what_the_code_gives(name):
    tables = _tables()
    assert tables.TABLES[name][1]() == tables.in_page(name), f"run python docs/linear_tables.py --write ({name})"


@pytest.mark.slow
def test_three_blade_table_is_what_a_three_blade_derivation_gives():
    """docs/rederive.md's table: derives three blades into a temporary folder (about 40 s)."""
    tables = _tables()
    assert tables.blade_count_table() == tables.in_page("blade-count")


def test_quoted_ranges_state_their_criterion_and_match_the_tables():
    """The baseline ranges the overview pages quote are the table's, with the criterion beside them."""
    frame = eigen.eigen_sweep(Model(), np.arange(50, 700.5, 1.0))
    roll_strong = unstable_ranges(frame, "body_roll", threshold=0.1)
    roll, pitch = unstable_ranges(frame, "body_roll"), unstable_ranges(frame, "body_pitch")
    quoted = [rf"$\sigma > 0.1$ 1/s from {roll_strong[0][0]:g} to {roll_strong[0][1]:g} rpm",
              rf"$\sigma > 0$ from {roll[0][0]:g} to {roll[0][1]:g} rpm",
              rf"body pitch has $\sigma > 0$ from {pitch[0][0]:g} to {pitch[0][1]:g} rpm"]
    for page in (DOCS / "index.md", DOCS / "eigen.md"):
        text = " ".join(page.read_text().split())
        for phrase in quoted:
            assert phrase in text, f"{page.name}: {phrase!r}"


def test_kinetic_energy_weights_make_the_mass_matrix_symmetric():
    """The generated M has per-blade rows (z_c, z_s) and total fuselage rows: diag(w/diag M) M is the
    symmetric kinetic-energy matrix (its blade-fuselage terms -N p/2 on both sides)."""
    M = eigen.linear_system(Model(), np.array([250.0, 520.0]), xi1=np.array([0.05, 0.1])).M
    scale = eigen.kinetic_energy_weights(Model(), M) / np.diagonal(M, axis1=-2, axis2=-1)
    energy = scale[..., :, None] * M
    assert np.allclose(energy, np.swapaxes(energy, -1, -2), rtol=0, atol=1e-14)
    assert not np.allclose(M, np.swapaxes(M, -1, -2))  # the weights are what makes it symmetric
    assert np.allclose(scale, [generated.settings()["blades"] / 2] * 2 + [1, 1])


def test_energy_fractions_of_uncoupled_modes():
    """With the hub on the c.g. (xi_h = 0) nothing couples lag and fuselage: each mode is pure."""
    frame = eigen.eigen_sweep(Model(xi_h=0.0), np.arange(300, 601, 50.0))
    fractions = frame.set_index("mode")[["lag_fraction", "roll_fraction", "pitch_fraction"]]
    expected = {"lag_regressive": (1, 0, 0), "lag_progressive": (1, 0, 0), "body_pitch": (0, 0, 1), "body_roll": (0, 1, 0)}
    for mode, values in expected.items():
        assert np.allclose(fractions.loc[mode].to_numpy(), values, atol=1e-12), mode


def test_mode_shapes_solve_the_equations_in_label_order():
    """Route A: each column of mode_shapes with its eigenvalue; route B: (s^2 M + s C + K) x = 0 from linear_system."""
    rpm = np.array([300.0, 526.0, 650.0])
    shapes = eigen.mode_shapes(DAMPED, rpm)
    system = eigen.linear_system(DAMPED, rpm)
    s, x = shapes.eigenvalues, shapes.vectors
    residual = np.einsum("nij,njk->nik", system.M, x) * s[:, None, :] ** 2 + np.einsum("nij,njk->nik", system.C, x) * s[:, None, :] \
        + np.einsum("nij,njk->nik", system.K, x)
    assert np.abs(residual).max() < 1e-12
    assert np.allclose((shapes.weights[..., :, None] * np.abs(x) ** 2).sum(axis=-2), 1.0)
    lead = np.take_along_axis(x, np.argmax(shapes.fractions, axis=-2)[:, None, :], axis=-2)
    assert np.allclose(lead.imag, 0) and np.all(lead.real > 0)
    sweep = eigen.eigen_sweep(DAMPED, rpm)
    assert np.array_equal(sweep["sigma_per_s"].to_numpy(), shapes.sigma_per_s.ravel())
    assert np.allclose(sweep["lag_fraction"], shapes.fraction("lag").ravel())


def test_eigen_csv_columns_are_consistent():
    frame = eigen.eigen_sweep(DAMPED, np.arange(400, 651, 10.0))
    omega = 2 * np.pi * frame["freq_hz"]
    assert np.allclose(frame["damping_ratio"], -frame["sigma_per_s"] / np.hypot(frame["sigma_per_s"], omega), rtol=1e-12)
    assert np.allclose(frame[["lag_fraction", "roll_fraction", "pitch_fraction"]].sum(axis=1), 1.0)
    worst = least_stable(frame)
    # the unstable mode of the damped rotor is a coupled one: lag-labelled, with a third of its energy in roll
    assert worst["mode"] == "lag_regressive" and worst["sigma_per_s"] > 0.8 and 0.2 < worst["roll_fraction"] < 0.45


def test_blocks_give_the_numbers_of_one_block(monkeypatch):
    """Work split into blocks of 7 points, the tracking carried across them, changes nothing."""
    rpm = np.arange(80, 700.5, 4.0)  # through the veerings near 91, 225 and 365 rpm
    whole = eigen.mode_shapes(DAMPED, rpm, xi1=np.array([[0.05], [0.1]]))
    study = location_study(Model(), [0.05, 0.1], [0.2, 0.3], rpm)
    monkeypatch.setattr(eigen, "BLOCK_POINTS", 7)
    blocks = eigen.mode_shapes(DAMPED, rpm, xi1=np.array([[0.05], [0.1]]))
    assert np.array_equal(whole.eigenvalues, blocks.eigenvalues) and np.array_equal(whole.vectors, blocks.vectors)
    assert location_study(Model(), [0.05, 0.1], [0.2, 0.3], rpm).equals(study)


def test_working_memory_is_bounded_by_the_block(monkeypatch):
    def peak(block_points):
        monkeypatch.setattr(eigen, "BLOCK_POINTS", block_points)
        tracemalloc.start()
        location_study(Model(), np.arange(0.02, 0.11, 0.01), np.arange(0.15, 0.36, 0.01), np.arange(300, 620, 16.0))
        used = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        return used

    location_study(Model(), [0.05], [0.2], [400.0])  # load the generated code outside the measurement
    assert peak(256) < 0.25 * peak(8192)


def test_too_many_points_are_refused_before_computing():
    with pytest.raises(ValidationError, match=r"101 x 101 x 101 = 1,030,301 operating points.*xi1, xi2 or rpm"):
        location_study(Model(), np.linspace(0.01, 0.09, 101), np.linspace(0.15, 0.35, 101), np.linspace(250, 700, 101))


@pytest.mark.parametrize("rpm", [450, 450.0, np.float64(450), np.int64(450), [450.0], np.array([450.0])])
def test_one_speed_may_be_a_scalar(rpm):
    frame = eigen.eigen_sweep(Model(), rpm)
    assert frame["rpm"].tolist() == [450.0] * 4
    assert frame.equals(eigen.eigen_sweep(Model(), np.array([450.0])))
    lam, Omega = eigen.modal_eigenvalues(Model(), rpm)
    assert lam.shape == (1, 4) and Omega.shape == (1,)


def test_speeds_must_increase():
    with pytest.raises(ValidationError, match="strictly increasing"):
        eigen.eigen_sweep(Model(), [500.0, 450.0])


def test_unstable_ranges_are_python_floats_with_a_threshold():
    frame = eigen.eigen_sweep(Model(), np.arange(50, 700.5, 10.0))
    ranges = unstable_ranges(frame, "body_roll")
    assert ranges and all(type(v) is float for r in ranges for v in r)
    assert unstable_ranges(frame, "body_roll", threshold=0.1) == [(470.0, 570.0)]
    assert unstable_ranges(frame) == [(230.0, 700.0)]  # any mode: pitch from 230 rpm
    with pytest.raises(ValidationError, match="mode must be one of"):
        unstable_ranges(frame, "body-roll")
    with pytest.raises(ValidationError, match="one configuration"):
        unstable_ranges(configuration_sweeps(Model(), [450.0, 500.0], {"a": {}, "b": {"xi1": 0.05}}))


def test_configuration_sweeps_takes_models_too():
    three = Model(xi_h=0.15)
    frame = configuration_sweeps(Model(), [500.0], {"baseline": {}, "lower hub": three})
    assert frame[frame["configuration"] == "lower hub"].drop(columns="configuration").reset_index(drop=True).equals(
        eigen.eigen_sweep(three, [500.0]))


def test_convergence_takes_numpy_integers_and_any_mode():
    rpm = np.arange(500, 541, 4.0)
    frame = convergence_in_modes(Model(), rpm, modes=np.arange(4, 9, 2), mode=None)
    assert frame["modes"].tolist() == [4, 6, 8] and (frame["mode_at_max"] == "body_roll").all()
    assert list(frame.columns) == ["modes", "max_sigma_per_s", "rpm_at_max", "change_from_previous", "mode_at_max"]


@pytest.mark.parametrize("changes, words", [
    ({"F": 1e308}, "the elastomer's K'"),
    ({"amplitude": 1e-320}, "the elastomer's K'"),
    ({"K1": 1e300}, "the blade's first lag mode"),
    ({"omega_nominal_rad_s": 1e300}, "the blade stiffness alpha"),
    ({"roll_frequency_hz": 1e300}, "the landing gear"),
    ({"roll_frequency_hz": 1e-300}, "a mode with s = 0"),
])
def test_a_result_that_is_not_finite_is_an_error_naming_its_source(changes, words):
    """Extreme values never give a NaN/inf table: the model refuses them (naming the field and its
    range), or, where a combination in range still overflows, the eigenanalysis names its source."""
    (field,) = changes
    try:
        model = Model(**changes)
    except ValidationError as refused:
        assert refused.parameter == field and f"{field} must satisfy" in str(refused)
        return
    with pytest.raises(ValidationError, match="not finite at rpm = 450") as caught:
        eigen.eigen_sweep(model, [450.0, 500.0])
    assert words in str(caught.value) and "bring them into their ranges" in str(caught.value)

