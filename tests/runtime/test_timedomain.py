"""Time-domain runs: independent routes to the same trajectories, conservation, regularisation, the API's contract.

Each physics test compares two routes that could disagree: IDAS on the implicit DAE
against SciPy's Radau on the explicit ``M^-1 F`` of the same generated
functions; compiled and interpreted integrators and IDAS on the emitted C library;
the generated Jacobi integral against the trajectory; two widths of the
Coulomb regularisation; the quadrature's modal integrals against the
Rayleigh-Ritz mode's normalisation; the multiblade coordinates against the
eigenanalysis's fixed-frame frequency.
"""

import json
import warnings

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from groundres.runtime import eigen, generated, integrators, timedomain as td
from groundres.runtime.blade_modes import rotating_modes
from groundres.runtime.cli import main
from groundres.runtime.contract import time_function
from groundres.runtime.errors import ValidationError
from groundres.runtime.parameters import Model, time_domain_model
from groundres.runtime.timedomain import forms

MODEL = Model(zeta_roll=0.082, zeta_pitch=0.0529)
TIGHT = {"rtol": 1e-10, "atol": 1e-12}
#: For the energy: at rtol 1e-10 the integration error alone wanders up to ~8e-9.
TIGHTER = {"rtol": 1e-11, "atol": 1e-13}


def _relative(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


def test_idas_matches_radau_on_the_same_generated_equations():
    result = td.simulate(MODEL, 450, 2.0, revs=2, **TIGHT)
    assert result.status == 0
    reference = solve_ivp(td.explicit_rhs(result.system), (0, result.tau[-1]), result.state[0], method="Radau",
                          t_eval=result.tau, **TIGHT)
    assert reference.success
    assert _relative(result.y, reference.y) < 1e-6  # SciPy's layout: y is (n_states, n_t)


def test_tight_tolerances_start_without_failing():
    # CasADi starts IDAS with x' = 0; without IDACalcIC the first step fails at rtol 1e-11 here
    result = td.simulate(MODEL, 300, 5.0, revs=1, rtol=1e-11, atol=1e-13)
    assert result.status == 0, result.message


def test_cvodes_on_the_explicit_form_matches_idas():
    idas = td.simulate(MODEL, 550, 1.0, revs=5, **TIGHT)
    cvodes = td.simulate(MODEL, 550, 1.0, revs=5, solver="cvodes", **TIGHT)
    assert _relative(cvodes.state, idas.state) < 1e-6


def test_compiled_interpreted_and_emitted_c_routes_give_the_same_trajectories():
    compiled = td.simulate(MODEL, 600, 1.0, revs=5, backend="c", **TIGHT)
    interpreted = td.simulate(MODEL, 600, 1.0, revs=5, backend="casadi", **TIGHT)
    assert compiled.status == interpreted.status == 0
    assert _relative(compiled.state, interpreted.state) < 1e-9
    # IDAS on the residual and Jacobian of the C library written by `groundres derive`, in one call
    system = compiled.system
    emitted = ca.integrator(
        "emitted", "idas", generated.load(time_function("nonlinear", "nonlinear", "dae"), "c"), 0.0, compiled.tau[1:],
        {"reltol": TIGHT["rtol"], "abstol": TIGHT["atol"], "calc_ic": True, "first_time": compiled.tau[1], "suppress_algebraic": True},
    )
    x0 = compiled.state[0]
    z0 = td.initial_accelerations(system, x0[:6], x0[6:], backend="c")
    states = np.asarray(emitted(x0=x0, z0=z0, p=system.p)["xf"]).T
    assert _relative(states, compiled.state[1:]) < 1e-7


@pytest.mark.parametrize("kinematics", ["nonlinear", "linear"])
def test_blade_energy_is_constant_with_the_fuselage_locked_and_no_damping(kinematics):
    undamped = Model(F=0.0, h1=0.0, zeta_roll=0.0, zeta_pitch=0.0)
    result = td.simulate(
        undamped, 450, 0.0, revs=5, kinematics=kinematics, fuselage="locked",
        lag0=[0.012, -0.006, 0.003, 0.0], lag_rate0=[0.0, 0.004, 0.0, -0.01], **TIGHTER,
    )
    assert result.status == 0
    assert result.verdict.max_elastomer_deflection_mm > 2.0  # well into the nonlinear spring
    assert np.all(result.roll_deg == 0) and np.all(result.pitch_deg == 0)
    energy = td.jacobi_integral(result)
    assert np.abs(energy - energy[0]).max() / energy[0] < 1e-8
    # the same energy is not conserved when the hub moves (the rotor drive does work)
    free = td.simulate(undamped, 450, 1.0, revs=2, kinematics=kinematics, **TIGHT)
    drift = td.jacobi_integral(free)
    assert np.abs(drift - drift[0]).max() / np.abs(drift).max() > 1e-3


#: Reference runs of the regularisation test: stable, unstable (growing and
#: diverged), holding (neutral: 40 revolutions are too short to show a settled cycle).
REFERENCE_RUNS = [(300, 5.0), (450, 2.0), (500, 0.2), (600, 0.3), (650, 3.0), (700, 5.0), (450, 10.0), (550, 1.0), (600, 1.0)]


def _peaks(result):
    late = result.tau > 2 * np.pi
    return result.verdict.max_elastomer_deflection_mm, np.abs(result.roll_deg[late]).max()


def test_halving_the_coulomb_width_changes_no_verdict_and_peaks_by_less_than_one_percent():
    verdicts = set()
    for rpm, roll0 in REFERENCE_RUNS:
        a = td.simulate(MODEL, rpm, roll0, revs=40)
        b = td.simulate(MODEL, rpm, roll0, revs=40, eps_m_s=td.constants.DEFAULT_EPS_M_S / 2)
        assert a.verdict.verdict == b.verdict.verdict, (rpm, roll0)
        verdicts.add(a.verdict.verdict)
        for peak_a, peak_b in zip(_peaks(a), _peaks(b)):
            assert peak_b == pytest.approx(peak_a, rel=1e-2), (rpm, roll0)
    assert verdicts == {"stable", "unstable", "neutral"}


def test_a_settled_limit_cycle_is_stationary_over_its_last_revolutions():
    """The spring to the fifth power hardens beyond 1.4 mm: at 550 rpm from 3 deg the rotor settles on a limit cycle.
    Its envelope over the last revolutions, block by block, and that of a run twice as long agree to 1 %; a response
    drifting near the threshold's unstable cycle (700 rpm, 5 deg, the full law) holds within 10 % but is neutral."""
    options = td.RunOptions(spring_order=5, revs=150)
    cycle = td.simulate(MODEL, 550.0, 3.0, options=options)
    v = cycle.verdict
    assert v.verdict == "limit_cycle" and v.settled_deflection_mm > 2.0  # mm: beyond x_c, where the hardening holds it
    per_rev = cycle.options.points_per_rev
    blocks = np.abs(cycle.deflection_mm[-50 * per_rev:]).max(axis=1).reshape(5, 10 * per_rev).max(axis=1)  # 5 blocks of 10 revs
    assert np.ptp(blocks) <= 0.01 * blocks.mean()
    assert v.settled_deflection_mm == pytest.approx(blocks.mean(), rel=0.01)
    longer = td.simulate(MODEL, 550.0, 3.0, options=options.replace(revs=300)).verdict
    assert longer.verdict == "limit_cycle"
    assert longer.settled_deflection_mm == pytest.approx(v.settled_deflection_mm, rel=0.01)
    assert longer.settled_roll_deg == pytest.approx(v.settled_roll_deg, rel=0.01)
    drifting = td.simulate(MODEL, 700.0, 5.0, revs=100).verdict
    assert drifting.verdict == "neutral" and "not settled" in drifting.reason


@pytest.mark.parametrize("model", [MODEL, MODEL.replace(blade_basis="fe", elements=30)], ids=["cantilever", "fe"])
def test_modal_integrals_reproduce_the_ritz_mode_normalisation(model):
    """The J of the time domain's mode against its own omega1, Psi1, Phi1, in either blade basis."""
    system = td.time_domain_system(model, 450.0)
    names = [n.strip() for n in generated.manifest()["modal_integrals"]]
    J = dict(zip(names, system.J[0]))  # blade 0's (one row per blade)
    assert J["J[phi**2]"] == pytest.approx(1.0, abs=1e-10)
    assert J["J[phi]"] == pytest.approx(system.Phi1[0], rel=1e-10)
    # the Rayleigh quotient: alpha int phi''^2 + 1/2 int (1 - xi^2) phi'^2 - int phi^2 + khat Psi1^2 = omega1^2
    Omega = system.Omega
    alpha = MODEL.alpha_nominal * (MODEL.omega_nominal_rad_s / Omega) ** 2
    khat = MODEL.K1 / (MODEL.mass_per_length * Omega**2 * MODEL.length)
    quotient = alpha * J["J[ddphi**2]"] + J["J[-(xi-1)*(xi+1)*dphi**2/2]"] - 1 + khat * system.Psi1[0]**2
    assert quotient == pytest.approx(system.omega1[0]**2, rel=1e-8)


@pytest.mark.parametrize("model", [MODEL, MODEL.replace(blade_basis="fe", elements=30)], ids=["cantilever", "fe"])
def test_linear_elastomer_uses_the_eigenanalysis_operating_point(model):
    system = td.time_domain_system(model, 525.0, elastomer="linear")
    linear = eigen.linear_system(model, np.array([525.0]))
    assert system.omega1 == pytest.approx(linear.omega1[0], rel=1e-12)
    assert system.Psi1 == pytest.approx(linear.Psi1[0], rel=1e-12)
    assert system.values["cstar"] == pytest.approx(linear.cstar[0], rel=1e-12)
    # the nonlinear law's mode is the small-amplitude one (K1), hysteretic omega = omega_1 Omega of it
    nl = td.time_domain_system(model, 525.0)
    Omega = nl.Omega
    alpha = MODEL.alpha_nominal * (MODEL.omega_nominal_rad_s / Omega) ** 2
    size = model.elements if model.blade_basis == "fe" else model.modes
    k1 = rotating_modes(alpha, MODEL.K1 / (MODEL.mass_per_length * Omega**2 * MODEL.length), MODEL.xi1, MODEL.xi2, size,
                        basis=model.blade_basis)
    assert nl.omega1 == pytest.approx(k1.omega[0], rel=1e-12) and nl.Psi1 == pytest.approx(k1.Psi[0], rel=1e-12)
    assert nl.values["hhat"] == pytest.approx(MODEL.h1 / (nl.omega1 * Omega) / (MODEL.mass_per_length * Omega * MODEL.length))


def test_a_divergence_is_a_status_and_a_verdict_not_an_exception():
    result = td.simulate(MODEL, 450, 10.0, revs=20)
    assert result.status == 1 and result.success
    assert result.verdict.verdict == "unstable"
    assert result.verdict.left_calibrated_range and result.verdict.negative_stiffness_reached
    assert result.tau[-1] < 2 * np.pi * 20  # stopped early
    assert np.all(np.isfinite(result.state))


def test_the_linear_law_never_reaches_negative_stiffness():
    # 10 deg at 450 rpm: the linear law's blades pass 8 mm, beyond the nonlinear law's onset (2.61 mm)
    nonlinear_onset = td.simulate(MODEL, 450, 10.0, revs=2).negative_stiffness_onset_m
    result = td.simulate(MODEL, 450, 10.0, revs=20, elastomer="linear")
    assert result.verdict.max_elastomer_deflection_mm > 2 * nonlinear_onset * 1e3
    assert result.negative_stiffness_onset_m == np.inf and not result.verdict.negative_stiffness_reached
    assert result.summary()["negative_stiffness_onset_mm"] is None  # infinity as JSON null
    assert result.verdict.left_calibrated_range  # that flag is the law's calibration, whatever the law


def test_a_solver_failure_is_recorded_with_its_message():
    result = td.simulate(MODEL, 450, 2.0, options=td.RunOptions(revs=2, max_num_steps=1))
    assert result.status == -1 and not result.success
    assert result.verdict.verdict == "solver_failed"
    assert "IDA_TOO_MUCH_WORK" in result.message and "max_num_steps" in result.message
    assert result.state.shape[0] >= 1


def test_a_failed_call_keeps_the_samples_it_reached_as_a_call_over_them_alone_gives_them(monkeypatch):
    from groundres.runtime.timedomain import solver
    from groundres.runtime.timedomain.bounds import DivergenceBounds
    from groundres.runtime.timedomain.capture import Interrupts

    calls, real = [], solver.Solver._piece

    def piece(self, start, count, x, z, out, zs, interrupted):
        calls.append([start, count, x.copy(), z.copy(), "ok"])
        try:
            return real(self, start, count, x, z, out, zs, interrupted)
        except solver.SolverFailure as err:
            calls[-1][-1] = err.samples_before(self.options.points_per_rev)  # the samples it reached
            raise

    monkeypatch.setattr(solver.Solver, "_piece", piece)
    result = td.simulate(MODEL, 450.0, 10.0, revs=20)  # the blow-up past the bound ends its first call (16 revs) in a failure
    monkeypatch.undo()
    assert result.status == 1 and len(calls) == 1  # the bound found among the samples kept: none integrated twice
    start, count, x, z, reached = calls[-1]
    kept = len(result.state) - 1 - start  # up to the first sample past the bound
    assert 0 < kept <= reached < count
    out, zs = np.empty((reached, 12)), np.empty((reached, 6))  # what the run integrated again before: the samples reached
    runner = solver.Solver(result.system, result.options, DivergenceBounds(result.system, result.options.backend))
    runner._piece(start, reached, x, z, out, zs, Interrupts())
    np.testing.assert_array_equal(result.state[start + 1 :], out[:kept])


def test_the_step_budget_ends_a_run_with_a_recorded_status():
    budget = td.RunOptions(revs=5, max_steps_per_rev=10)  # 50 steps; a revolution takes about 100 here
    result = td.simulate(MODEL, 450, 2.0, options=budget)
    assert result.status == -2 and not result.success
    assert result.verdict.verdict == "solver_failed" and "step budget" in result.message
    assert 50 <= result.nsteps < 50 + 500 * 32  # stopped after the piece that spent it
    assert result.tau[-1] < 2 * np.pi * 5
    assert td.simulate(MODEL, 450, 2.0, revs=5).status == 0  # the default budget does not cut the same run


def test_outputs_on_the_grid_the_frame_and_the_summary():
    result = td.simulate(MODEL, 450, 1.0, options=td.RunOptions(revs=3, points_per_rev=16), pitch0_deg=0.5)
    assert result.tau.shape == (3 * 16 + 1,) and result.t[-1] == pytest.approx(3 * 60 / 450)
    assert result.y.shape == (12, 49) and np.shares_memory(result.y, result.state)
    assert result.roll_deg[0] == pytest.approx(1.0) and result.pitch_deg[0] == pytest.approx(0.5)
    np.testing.assert_allclose(result.deflection_mm, result.lag * MODEL.length * result.system.Psi1 * 1e3)
    frame = result.to_frame()
    assert frame.index.name == "t_s" and frame.index[-1] == pytest.approx(3 * 60 / 450)
    expected = (["tau"] + [f"z_{k}" for k in range(4)] + [f"deflection_{k}_mm" for k in range(4)] + ["pitch_deg", "roll_deg"]
                + [f"z_{k}_rate" for k in range(4)] + ["pitch_rate_deg_s", "roll_rate_deg_s"]
                + ["z_collective", "z_cos_1", "z_sin_1", "z_differential"])
    assert list(frame.columns) == expected
    np.testing.assert_allclose(frame["z_2_rate"], result.state[:, 6 + 2])
    # roll rate in deg/s against a finite difference of the roll angle over time
    middle = np.gradient(frame["roll_deg"].to_numpy(), frame.index.to_numpy(), edge_order=2)
    assert np.abs(middle - frame["roll_rate_deg_s"]).max() < 0.02 * np.abs(frame["roll_rate_deg_s"]).max()
    settings = result.settings
    assert settings["points_per_rev"] == 16 and settings["pitch0_deg"] == 0.5 and settings["backend"] in ("c", "casadi")


def test_summary_is_valid_json_with_null_for_an_undefined_rate():
    result = td.simulate(MODEL, 450, 10.0, revs=5)  # stopped at a bound: no growth rate
    text = json.dumps(result.summary(), allow_nan=False)
    summary = json.loads(text)
    assert summary["growth_rate_per_s"] is None and summary["verdict"] == "unstable"
    assert summary["negative_stiffness_reached"] is True and summary["options"]["revs"] == 5.0
    for key in ("max_elastomer_deflection_mm", "left_calibrated_range", "status", "message", "initial"):
        assert key in summary


def test_multiblade_coordinates_invert_to_the_blades():
    rng = np.random.default_rng(1)
    for N in (3, 4, 5, 6):
        lag, tau = rng.normal(size=(7, N)), rng.uniform(0, 20, size=7)
        names, fixed = td.multiblade(lag, tau)
        assert len(names) == N and ("z_differential" in names) == (N % 2 == 0)
        psi = tau[:, None] + 2 * np.pi * np.arange(N) / N
        values = dict(zip(names, fixed.T))
        rebuilt = values["z_collective"][:, None] + values.get("z_differential", 0 * tau)[:, None] * (-1.0) ** np.arange(N)
        for m in range(1, (N - 1) // 2 + 1):
            rebuilt = rebuilt + values[f"z_cos_{m}"][:, None] * np.cos(m * psi) + values[f"z_sin_{m}"][:, None] * np.sin(m * psi)
        np.testing.assert_allclose(rebuilt, lag, atol=1e-12)


def _frequency_hz(t, signal):
    """Mean frequency of the zero crossings of ``signal`` over ``t``."""
    up = np.flatnonzero((signal[:-1] < 0) & (signal[1:] >= 0))
    crossings = t[up] - signal[up] * (t[up + 1] - t[up]) / (signal[up + 1] - signal[up])
    return (crossings.size - 1) / (crossings[-1] - crossings[0])


def test_the_cyclic_lag_coordinates_move_at_the_eigenanalysis_fixed_frame_frequency():
    # linear law and kinematics at 525 rpm: the unstable mode dominates late in the run; in the fixed
    # frame its cyclic lag coordinates oscillate at the eigenanalysis's frequency (the blades' own
    # coordinates z_k at that frequency -+ Omega), and the collective and differential are not excited
    result = td.simulate(MODEL, 525.0, 1e-3, revs=100, elastomer="linear", kinematics="linear", rtol=1e-8, atol=1e-13)
    sweep = eigen.eigen_sweep(MODEL, [525.0])
    unstable = sweep.loc[sweep["sigma_per_s"].idxmax()]
    frame = result.to_frame()
    late = frame.index > 0.6 * frame.index[-1]
    t = frame.index[late].to_numpy()
    for name in ("z_cos_1", "z_sin_1"):
        assert _frequency_hz(t, frame[name][late].to_numpy()) == pytest.approx(unstable["freq_hz"], rel=5e-3)
    blade = _frequency_hz(t, frame["z_0"][late].to_numpy())
    rev_hz = 525.0 / 60
    assert min(abs(blade - (unstable["freq_hz"] + rev_hz)), abs(blade - abs(unstable["freq_hz"] - rev_hz))) < 0.02 * rev_hz
    cyclic = np.abs(frame[["z_cos_1", "z_sin_1"]][late]).to_numpy().max()
    assert np.abs(frame[["z_collective", "z_differential"]]).to_numpy().max() < 1e-6 * cyclic


def test_negative_stiffness_onset_comes_from_the_generated_law():
    onset = td.negative_stiffness_onset_m(MODEL)
    K1, K3, K5, K7 = MODEL.K1, MODEL.K3, MODEL.K5, MODEL.K7
    f = lambda x: K1 * x - K3 * x**3 + K5 * x**5 - K7 * x**7  # noqa: E731
    assert f(onset * (1 - 1e-6)) > 0 > f(onset * (1 + 1e-6))
    assert 2.5e-3 < onset < 2.7e-3


@pytest.mark.parametrize(
    "kwargs, parameter, words",
    [
        ({"rpm": -1.0}, "rpm", "10 <= rpm <= 10000"),
        ({"rpm": 1.0}, "rpm", "10 <= rpm <= 10000"),  # used to end as solver_failed at tau = 0
        ({"rpm": [450.0, 500.0]}, "rpm", "one value"),  # used to raise TypeError: unhashable
        ({"elastomer": "rubber"}, "elastomer", "one of nonlinear, linear"),
        ({"kinematics": "fast"}, "kinematics", "one of"),
        ({"lag0": [0.1, 0.2]}, "lag0", "4 numbers"),
        ({"revs": 0}, "revs", "0.03125 <= revs <= 31250"),
        ({"revs": 1e308}, "revs", "0.03125 <= revs <= 31250"),
        ({"eps_m_s": 0.0}, "eps_m_s", "1e-09 <= eps_m_s <= 0.001"),
        ({"eps_m_s": 1e-12}, "eps_m_s", "1e-09 <= eps_m_s <= 0.001"),  # used to end as solver_failed at tau = 0
        ({"atol": 1e-300}, "atol", "1e-20 <= atol <= 1e-05"),  # used to hang inside IDAS
        ({"rtol": 1e-16}, "rtol", "1e-13 <= rtol <= 0.01"),
        ({"rtol": float("nan")}, "rtol", "finite"),
        ({"roll0_deg": 45.0}, "roll0_deg", "-30 < roll0_deg < 30"),
        ({"pitch0_deg": float("inf")}, "pitch0_deg", "finite"),
        ({"solver": "rk4"}, "solver", "idas, cvodes"),
        ({"fuselage": "loose"}, "fuselage", "free, locked"),
        ({"backend": "fortran"}, "backend", "c, casadi"),
        ({"stop_when_decayed": "yes"}, "stop_when_decayed", "True or False"),
    ],
)
def test_bad_input_is_refused_at_the_door_naming_the_parameter_and_its_range(kwargs, parameter, words):
    args = {"model": MODEL, "rpm": 450.0, "roll0_deg": 1.0, "revs": 1, **kwargs}
    with pytest.raises(ValidationError, match=words) as refused:
        td.simulate(**args)
    assert refused.value.parameter == parameter
    assert "--" not in str(refused.value)  # Python errors name Python parameters, not flags


@pytest.mark.parametrize(
    "fields, parameter",
    [({"points_per_rev": 2}, "points_per_rev"), ({"chunk_revs": 0}, "chunk_revs"), ({"max_num_steps": 1.5}, "max_num_steps"),
     ({"spring_order": 4}, "spring_order"), ({"fit_revs": -1.0}, "fit_revs"), ({"max_steps_per_rev": 0}, "max_steps_per_rev")],
)
def test_run_options_validate_every_field(fields, parameter):
    with pytest.raises(ValidationError) as refused:
        td.RunOptions(**fields)
    assert refused.value.parameter == parameter and parameter in str(refused.value)
    with pytest.raises(ValidationError, match="unknown run option"):
        td.RunOptions().replace(rvs=3)


def test_numpy_scalars_are_accepted_and_recorded_as_python_numbers():
    result = td.simulate(MODEL, np.float64(450), np.int64(2), revs=np.float32(2), rtol=np.float64(1e-6))
    plain = td.simulate(MODEL, 450.0, 2.0, revs=2.0)
    np.testing.assert_array_equal(result.state, plain.state)
    assert type(result.options.revs) is float and type(result.initial.roll0_deg) is float
    assert result.options == td.RunOptions(revs=2.0, backend=plain.options.backend)


def test_keywords_equal_to_valid_ones_but_of_another_type_are_still_checked():
    # simulate keeps the options it validated per set of keyword values: 1 == True and 2 == 2.0 must not share them
    td.simulate(MODEL, 450.0, 1.0, revs=2.0, stop_when_decayed=True)
    with pytest.raises(ValidationError) as err:
        td.simulate(MODEL, 450.0, 1.0, revs=2.0, stop_when_decayed=1)
    assert err.value.parameter == "stop_when_decayed"
    assert td.simulate(MODEL, 450.0, 1.0, revs=2, stop_when_decayed=True).options.revs == 2.0
    with pytest.raises(ValidationError):
        td.simulate(MODEL, 450.0, 1.0, revs=[2.0])  # unhashable: checked without the cache


def test_options_object_and_keywords_give_the_same_run():
    options = td.RunOptions(revs=3, elastomer="linear", rtol=1e-7)
    a = td.simulate(MODEL, 500, 1.0, options=options)
    b = td.simulate(MODEL, 500, 1.0, revs=3, elastomer="linear", rtol=1e-7)
    np.testing.assert_array_equal(a.state, b.state)
    c = td.simulate(MODEL, 500, options=options, initial=td.InitialCondition(roll0_deg=1.0), revs=2)  # a keyword overrides
    assert c.options.revs == 2 and c.options.elastomer == "linear"


def test_no_model_means_the_time_domain_model_and_a_model_passed_is_used_as_given():
    default = td.simulate(rpm=450, roll0_deg=1.0, revs=2)
    named = td.simulate(time_domain_model(), 450, 1.0, revs=2)
    np.testing.assert_array_equal(default.state, named.state)
    assert default.system.values["C_x"] > 0
    bare = td.simulate(Model(), 450, 1.0, revs=2)  # no support damping, as given
    assert bare.system.values["C_x"] == 0 and bare.system.values["C_y"] == 0


def test_integrator_cache_is_bounded():
    integrators.clear()
    for ppr in range(4, 4 + integrators.CACHE_SIZE + 5):
        grid = 2 * np.pi * np.arange(1, 3) / ppr
        forms.integrator("t", "idas", lambda: forms.oracle("linear", "linear", "polynomial", "idas", "free", False), grid,
                         key=("test",), rtol=1e-6, atol=1e-8, max_num_steps=100)
    assert integrators.cached() == integrators.CACHE_SIZE
    integrators.clear()


def _cli(capsys, *args):
    try:
        code = main(list(args))
    except SystemExit as exit:  # argparse
        code = exit.code
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_cli_simulate_json_and_files(tmp_path, capsys):
    out, plot = tmp_path / "run.csv", tmp_path / "run.png"
    code, stdout, stderr = _cli(capsys, "simulate", "--rpm", "450", "--roll0-deg", "10", "--revs", "5", "--json",
                                "--out", str(out), "--plot", str(plot))
    assert code == 0, stderr
    summary = json.loads(stdout)
    assert summary["verdict"] == "unstable" and summary["negative_stiffness_reached"] is True
    assert summary["growth_rate_per_s"] is None  # null, not NaN
    assert out.read_text().splitlines()[0].startswith("t_s,tau,z_0,z_1,z_2,z_3,deflection_0_mm")
    assert plot.stat().st_size > 0


def test_cli_simulate_takes_the_extrapolation(capsys):
    code, stdout, stderr = _cli(capsys, "simulate", "--rpm", "450", "--roll0-deg", "10", "--revs", "5", "--json",
                                "--extrapolation", "tangent", "--calibrated-deflection-m", "0.002")
    assert code == 0, stderr
    python = td.simulate(time_domain_model(extrapolation="tangent"), 450, 10, revs=5).summary()
    assert json.loads(stdout) == json.loads(json.dumps(python))
    assert python["negative_stiffness_onset_mm"] is None and python["negative_stiffness_reached"] is False  # no onset: null


def test_cli_and_python_answer_the_same_question_the_same_way(tmp_path, capsys):
    # simulate --rpm 450 --roll0-deg 4 used to be stable in the CLI (time-domain damping) and to
    # diverge in Python (Model() without it): both now start from time_domain_model()
    code, stdout, stderr = _cli(capsys, "simulate", "--rpm", "450", "--roll0-deg", "4", "--revs", "10", "--json")
    assert code == 0, stderr
    python = td.simulate(rpm=450, roll0_deg=4, revs=10).summary()
    assert json.loads(stdout) == json.loads(json.dumps(python))
    # a config that does not set the support damping keeps that of the time domain; one that does is used
    config = tmp_path / "m.toml"
    config.write_text("xi1 = 0.1\n")
    code, stdout, _ = _cli(capsys, "simulate", "--rpm", "450", "--roll0-deg", "4", "--revs", "10", "--json", "--config", str(config))
    assert json.loads(stdout) == json.loads(json.dumps(python))
    config.write_text("zeta_roll = 0.0\n")
    code, stdout, _ = _cli(capsys, "simulate", "--rpm", "450", "--roll0-deg", "4", "--revs", "10", "--json", "--config", str(config))
    assert json.loads(stdout) == json.loads(json.dumps(td.simulate(time_domain_model(zeta_roll=0.0), 450, 4, revs=10).summary()))


@pytest.mark.parametrize(
    "args, flag",
    [
        (["--rpm", "0", "--roll0-deg", "1"], "--rpm"),
        (["--rpm", "1", "--roll0-deg", "1"], "--rpm"),
        (["--rpm", "450", "--roll0-deg", "x"], "--roll0-deg"),
        (["--rpm", "450", "--roll0-deg", "45"], "--roll0-deg"),
        (["--rpm", "450", "--roll0-deg", "1", "--revs", "-3"], "--revs"),
        (["--rpm", "450", "--roll0-deg", "1", "--revs", "1e308"], "--revs"),
        (["--rpm", "450", "--roll0-deg", "1", "--eps", "1e-12"], "--eps"),
        (["--rpm", "450", "--roll0-deg", "1", "--atol", "1e-300"], "--atol"),
        (["--rpm", "450", "--roll0-deg", "1", "--rtol", "2"], "--rtol"),
        (["--rpm", "450", "--roll0-deg", "1", "--elastomer", "rubber"], "--elastomer"),
        (["--rpm", "450", "--roll0-deg", "1", "--zeta-roll", "2"], "zeta_roll"),
        (["--rpm", "450", "--roll0-deg", "1", "--extrapolation", "cubic"], "--extrapolation"),
        (["--rpm", "450", "--roll0-deg", "1", "--extrapolation", "tangent", "--calibrated-deflection-m", "0.003"], "calibrated"),
    ],
)
def test_cli_bad_input_is_one_line_naming_the_option(args, flag, capsys):
    code, _, stderr = _cli(capsys, "simulate", *args)
    assert code == 2
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and flag in lines[0] and lines[0].startswith("groundres simulate: error:")


def test_no_warnings_from_a_plain_run():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        td.simulate(MODEL, 450, 1.0, revs=2)


def test_figures_draw_into_given_axes_return_the_figure_and_save_only_with_a_path(tmp_path):
    import matplotlib.pyplot as plt

    from groundres.runtime import timedomain_figures

    nonlinear = td.simulate(MODEL, 450, 4.0, revs=3)
    linear = td.simulate(MODEL, 450, 4.0, revs=3, elastomer="linear")
    fig = timedomain_figures.time_histories(nonlinear)
    lines = len(fig.axes[1].lines)
    assert timedomain_figures.time_histories(linear, axes=fig.axes) is fig  # two runs on one figure
    assert len(fig.axes[1].lines) == 2 * lines and not list(tmp_path.iterdir())
    _, ax = plt.subplots()
    frame = td.stability_map(MODEL, [450.0, 550.0], [1.0, 10.0], progress=False, revs=3)
    assert timedomain_figures.stability_map(frame, ax=ax) is ax.figure
    path = tmp_path / "c.svg"
    assert timedomain_figures.elastomer_comparison(nonlinear, linear, path) is not None and path.stat().st_size > 0
    plt.close("all")


def test_a_failing_run_prints_nothing_and_keeps_the_solvers_words(capfd):
    # SUNDIALS' text goes through sys.stderr during every integrator call: none of it reaches the terminal
    result = td.simulate(MODEL, 450, 2.0, options=td.RunOptions(revs=2, max_num_steps=1))
    captured = capfd.readouterr()
    assert captured.err == "" and captured.out == ""
    assert "IDA_TOO_MUCH_WORK" in result.message and "mxstep steps taken" in result.message


def test_the_buffered_explicit_rhs_equals_the_generated_functions_called_directly():
    system = td.time_domain_system(MODEL, 550.0)
    rng = np.random.default_rng(3)
    x = np.r_[rng.normal(scale=1e-3, size=4), 0.01, -0.02, rng.normal(scale=1e-3, size=6)]
    mass = generated.load(time_function("nonlinear", "nonlinear", "mass"))
    forcing = generated.load(time_function("nonlinear", "nonlinear", "forcing"))
    for tau in (0.0, 1.3):
        M = np.asarray(mass(tau, x[:6], system.p))
        F = np.asarray(forcing(tau, x[:6], x[6:], system.p)).ravel()
        np.testing.assert_array_equal(td.explicit_rhs(system)(tau, x), np.r_[x[6:], np.linalg.solve(M, F)])
        locked = td.explicit_rhs(system, fuselage="locked")(tau, list(x))  # any sequence
        np.testing.assert_array_equal(locked[6:], np.r_[np.linalg.solve(M[:4, :4], F[:4]), 0.0, 0.0])


def test_a_run_repeated_on_the_kept_buffers_is_the_same_run():
    first = td.simulate(MODEL, 650, 3.0, revs=20)
    td.simulate(MODEL, 450, 10.0, revs=20)  # another run on the same integrators in between
    again = td.simulate(MODEL, 650, 3.0, revs=20)
    np.testing.assert_array_equal(first.state, again.state)
    assert first.nsteps == again.nsteps and first.verdict == again.verdict


def test_the_divergence_check_finds_what_its_full_form_finds():
    from groundres.runtime.timedomain.bounds import DivergenceBounds

    system = td.time_domain_system(MODEL, 450.0)
    bounds = DivergenceBounds(system)
    samples = np.zeros((40, 12))
    assert bounds.first(samples) is None
    for row, column, value in ((7, 11, np.nan), (5, 2, 1.0), (9, 5, np.radians(31.0)), (3, 8, np.inf), (12, 0, -np.inf)):
        bad = samples.copy()
        bad[row, column] = value
        assert bounds.first(bad) == row, (row, column, value)
    samples[4, 9] = 1e305  # a huge rate, finite: within the bounds
    assert bounds.first(samples) is None
    # states about as large as the bounds, against the bounds written out: |D_k| at most the deflection bound, both
    # angles at most 30 deg, every sample finite
    z_bound = bounds.deflection_m / np.abs(system.deflection_m(np.ones(4)))
    limits = np.r_[z_bound, np.full(2, np.radians(30.0)), np.full(6, np.inf)]
    rng = np.random.default_rng(3)
    for scale in (0.3, 0.9, 1.05):
        samples = rng.uniform(-1, 1, (200, 12)) * scale * np.r_[z_bound, np.full(2, np.radians(30.0)), np.full(6, 2.0)]
        outside = np.flatnonzero((np.abs(samples) > limits).any(axis=1))
        assert bounds.first(samples) == (int(outside[0]) if outside.size else None), scale


def test_the_escape_scan_by_blocks_finds_the_step_one_scan_of_the_whole_range_finds(monkeypatch):
    from groundres.runtime.timedomain import bounds

    dissimilar = MODEL.replace(blade_stiffness_scale=(1.0, 0.7, 1.0, 1.0))  # dissimilar blades: each blade scanned
    systems = [td.time_domain_system(m, rpm) for m in (MODEL, dissimilar) for rpm in (250.0, 450.0, 700.0)]
    systems.append(td.time_domain_system(MODEL.replace(extrapolation="tangent"), 450.0))  # no escape below 50 mm: inf
    found, default = {}, bounds.ESCAPE_BLOCK
    for block in (default, 7, 10**6):  # the default, blocks that cut the range anywhere, one block
        monkeypatch.setattr(bounds, "ESCAPE_BLOCK", block)
        found[block] = [bounds.escape_deflection_m(system) for system in systems]
    assert found[7] == found[10**6] == found[default]
    assert all(3e-3 < e < 5e-3 for e in found[7][:6]) and np.isinf(found[7][6])


def test_the_decay_event_equals_the_floor_of_the_whole_record():
    from groundres.runtime.timedomain import verdict
    from groundres.runtime.timedomain.bounds import Decay

    rng = np.random.default_rng(5)
    roll = np.r_[rng.normal(size=50), 1e-4 * rng.normal(size=200), 1e-7 * rng.normal(size=300)]
    record = np.zeros((roll.size, 12))
    record[:, 5] = roll
    decay, done = Decay(4, 1e-10), 1
    for count in (16, 32, 64, 128, 128, 128, 50):
        done = min(done + count, roll.size)
        tail = roll[:done]
        expected = tail.size > count and np.max(np.abs(tail[-count:])) < verdict.floor(tail, 1e-10)
        assert decay.reached(record[:done], count) == expected


def test_fewer_calls_stop_a_run_where_one_call_per_decay_window_stops_it(monkeypatch):
    """Two routes: the run's calls (32, 32, 32, 4 revolutions, the decay checked at each window's end on their samples)
    against one call per window (1, 2, 4, ..., the windows' own restarts): the same stops, trajectories within the
    integration error."""
    from groundres.runtime.timedomain import solver

    fewer = [td.simulate(MODEL, rpm, roll0, stop_when_decayed=True) for rpm, roll0 in ((300.0, 1.0), (500.0, 1.0))]
    monkeypatch.setattr(solver, "_calls", lambda total, points_per_rev, chunk_revs: solver.chunks(total, points_per_rev, chunk_revs))
    windows = [td.simulate(MODEL, rpm, roll0, stop_when_decayed=True) for rpm, roll0 in ((300.0, 1.0), (500.0, 1.0))]
    (decayed, diverged), (decayed_w, diverged_w) = fewer, windows
    assert decayed.status == decayed_w.status == 2 and len(decayed.tau) == len(decayed_w.tau) == 63 * 32 + 1  # at 63 revs
    assert diverged.status == diverged_w.status == 1 and abs(len(diverged.tau) - len(diverged_w.tau)) <= 2  # the sample past the bound
    for a, b, bound in zip(fewer, windows, (1e-4, 2e-3)):  # measured 2.1e-5, 6.5e-4 (the growth to the blow-up amplifies it)
        assert a.verdict.verdict == b.verdict.verdict
        n = min(len(a.tau), len(b.tau)) - 3  # before the last samples of the blow-up
        assert _relative(a.state[:n], b.state[:n]) < bound


def test_the_growth_rate_slope_is_the_least_squares_one():
    from groundres.runtime.timedomain import verdict

    rng = np.random.default_rng(7)
    x, y = np.sort(rng.uniform(0, 30, 40)), rng.normal(size=40)
    assert verdict.slope(x, y) == pytest.approx(np.polyfit(x, y, 1)[0], rel=1e-12)


def test_the_nonlinear_law_takes_the_tangent_extrapolation_and_refuses_one_without_a_positive_slope():
    """The tangent model runs its own equations; a calibrated deflection where the fit's slope is negative is refused."""
    system = td.time_domain_system(Model(extrapolation="tangent"), 450.0)
    assert system.extrapolation == "tangent" and "nonlinear_tangent_elastomer" in system.function("dae")
    assert td.time_domain_system(Model(extrapolation="tangent"), 450.0, elastomer="linear").extrapolation == "polynomial"
    with pytest.raises(ValidationError, match="calibrated_deflection_m") as refused:
        td.simulate(Model(extrapolation="tangent", calibrated_deflection_m=0.003), 450.0, 1.0, revs=1)
    assert refused.value.parameter == "calibrated_deflection_m"
