"""Time-domain runs: independent routes to the same trajectories, conservation, regularisation.

Each test compares two routes that could disagree: IDAS on the implicit DAE
against SciPy's Radau on the explicit ``M^-1 F`` of the same generated
functions; compiled and interpreted integrators and IDAS on the emitted C library;
the generated Jacobi integral against the trajectory; two widths of the
Coulomb regularisation; the quadrature's modal integrals against the
Rayleigh-Ritz mode's normalisation.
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
from groundres.runtime.errors import ValidationError
from groundres.runtime.parameters import Model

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
    assert _relative(result.state, reference.y.T) < 1e-6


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
        "emitted", "idas", generated.load(td.function_name("nonlinear", "nonlinear", "dae"), "c"), 0.0, compiled.tau[1:],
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
#: diverged), limit cycles, at 40 revolutions.
REFERENCE_RUNS = [(300, 5.0), (450, 2.0), (500, 0.2), (600, 0.3), (650, 3.0), (700, 5.0), (450, 10.0), (550, 1.0), (600, 1.0)]


def _peaks(result):
    late = result.tau > 2 * np.pi
    return result.verdict.max_elastomer_deflection_mm, np.abs(result.roll_deg[late]).max()


def test_halving_the_coulomb_width_changes_no_verdict_and_peaks_by_less_than_one_percent():
    verdicts = set()
    for rpm, roll0 in REFERENCE_RUNS:
        a = td.simulate(MODEL, rpm, roll0, revs=40)
        b = td.simulate(MODEL, rpm, roll0, revs=40, eps_m_s=td.DEFAULT_EPS_M_S / 2)
        assert a.verdict.verdict == b.verdict.verdict, (rpm, roll0)
        verdicts.add(a.verdict.verdict)
        for peak_a, peak_b in zip(_peaks(a), _peaks(b)):
            assert peak_b == pytest.approx(peak_a, rel=1e-2), (rpm, roll0)
    assert verdicts == {"stable", "unstable", "limit_cycle"}


def test_modal_integrals_reproduce_the_ritz_mode_normalisation():
    system = td.time_domain_system(MODEL, 450.0)
    names = [n.strip() for n in _modal_names()]
    J = dict(zip(names, system.J))
    assert J["J[phi**2]"] == pytest.approx(1.0, abs=1e-10)
    assert J["J[phi]"] == pytest.approx(system.Phi1, rel=1e-10)
    # the Rayleigh quotient: alpha int phi''^2 + 1/2 int (1 - xi^2) phi'^2 - int phi^2 + khat Psi1^2 = omega1^2
    Omega = system.Omega
    alpha = MODEL.alpha_nominal * (MODEL.omega_nominal_rad_s / Omega) ** 2
    khat = MODEL.K1 / (MODEL.mass_per_length * Omega**2 * MODEL.length)
    quotient = alpha * J["J[ddphi**2]"] + J["J[-(xi-1)*(xi+1)*dphi**2/2]"] - 1 + khat * system.Psi1**2
    assert quotient == pytest.approx(system.omega1**2, rel=1e-8)


def _modal_names():
    from groundres.runtime import generated

    return generated.manifest()["modal_integrals"]


def test_linear_elastomer_uses_the_eigenanalysis_operating_point():
    system = td.time_domain_system(MODEL, 525.0, elastomer="linear")
    linear = eigen.linear_system(MODEL, np.array([525.0]))
    assert system.omega1 == pytest.approx(linear.omega1[0], rel=1e-12)
    assert system.Psi1 == pytest.approx(linear.Psi1[0], rel=1e-12)
    assert system.values["cstar"] == pytest.approx(linear.cstar[0], rel=1e-12)
    # the nonlinear law's mode is the small-amplitude one (K1), hysteretic omega = omega_1 Omega of it
    nl = td.time_domain_system(MODEL, 525.0)
    Omega = nl.Omega
    alpha = MODEL.alpha_nominal * (MODEL.omega_nominal_rad_s / Omega) ** 2
    k1 = rotating_modes(alpha, MODEL.K1 / (MODEL.mass_per_length * Omega**2 * MODEL.length), MODEL.xi1, MODEL.xi2, MODEL.modes)
    assert nl.omega1 == pytest.approx(k1.omega[0], rel=1e-12)
    assert nl.values["hhat"] == pytest.approx(MODEL.h1 / (nl.omega1 * Omega) / (MODEL.mass_per_length * Omega * MODEL.length))


def test_a_divergence_is_a_status_and_a_verdict_not_an_exception():
    result = td.simulate(MODEL, 450, 10.0, revs=20)
    assert result.status == 1 and result.success
    assert result.verdict.verdict == "unstable"
    assert result.verdict.left_calibrated_range and result.verdict.negative_stiffness_reached
    assert result.tau[-1] < 2 * np.pi * 20  # stopped early
    assert np.all(np.isfinite(result.state))


def test_a_solver_failure_is_recorded_with_its_message():
    result = td.simulate(MODEL, 450, 2.0, revs=2, max_num_steps=1)
    assert result.status == -1 and not result.success
    assert result.verdict.verdict == "solver_failed"
    assert "IDA_TOO_MUCH_WORK" in result.message
    assert result.state.shape[0] >= 1


def test_outputs_on_the_grid_and_the_frame():
    result = td.simulate(MODEL, 450, 1.0, pitch0_deg=0.5, revs=3, points_per_rev=16)
    assert result.tau.shape == (3 * 16 + 1,) and result.t[-1] == pytest.approx(3 * 60 / 450)
    assert result.roll_deg[0] == pytest.approx(1.0) and result.pitch_deg[0] == pytest.approx(0.5)
    assert result.deflection_mm.shape == (49, 4)
    np.testing.assert_allclose(result.deflection_mm, result.lag * MODEL.length * result.system.Psi1 * 1e3)
    frame = result.to_frame()
    assert list(frame.columns[:2]) == ["t_s", "tau"] and "deflection_3_mm" in frame and "roll_deg" in frame
    summary = json.loads(json.dumps(result.summary(), default=float))
    for key in ("verdict", "growth_rate_per_s", "max_elastomer_deflection_mm", "left_calibrated_range", "negative_stiffness_reached"):
        assert key in summary


def test_negative_stiffness_onset_comes_from_the_generated_law():
    onset = td.negative_stiffness_onset_m(MODEL)
    K1, K3, K5, K7 = MODEL.K1, MODEL.K3, MODEL.K5, MODEL.K7
    f = lambda x: K1 * x - K3 * x**3 + K5 * x**5 - K7 * x**7  # noqa: E731
    assert f(onset * (1 - 1e-6)) > 0 > f(onset * (1 + 1e-6))
    assert 2.5e-3 < onset < 2.7e-3


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"rpm": -1.0}, "rpm"),
        ({"elastomer": "rubber"}, "elastomer"),
        ({"kinematics": "fast"}, "kinematics"),
        ({"lag0": [0.1, 0.2]}, "lag0"),
        ({"revs": 0}, "revs"),
        ({"eps_m_s": 0.0}, "eps_m_s"),
        ({"roll0_deg": 45.0}, "roll0_deg"),
        ({"solver": "rk4"}, "solver"),
        ({"fuselage": "loose"}, "fuselage"),
    ],
)
def test_bad_input_is_refused_at_the_door(kwargs, match):
    args = {"model": MODEL, "rpm": 450.0, "roll0_deg": 1.0, "revs": 1, **kwargs}
    with pytest.raises(ValidationError, match=match):
        td.simulate(**args)


def test_integrator_cache_is_bounded():
    integrators.clear()
    for ppr in range(4, 4 + integrators.CACHE_SIZE + 5):
        td._integrator("linear", "linear", False, "idas", "free", 2, ppr, 1e-6, 1e-8, 100)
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
    for key in ("growth_rate_per_s", "max_elastomer_deflection_mm", "left_calibrated_range"):
        assert key in summary
    assert out.stat().st_size > 0 and plot.stat().st_size > 0


@pytest.mark.parametrize(
    "args, option",
    [
        (["--rpm", "0", "--roll0-deg", "1"], "--rpm"),
        (["--rpm", "450", "--roll0-deg", "x"], "--roll0-deg"),
        (["--rpm", "450", "--roll0-deg", "1", "--revs", "-3"], "--revs"),
        (["--rpm", "450", "--roll0-deg", "1", "--elastomer", "rubber"], "--elastomer"),
        (["--rpm", "450", "--roll0-deg", "1", "--zeta-roll", "2"], "zeta_roll"),
    ],
)
def test_cli_bad_input_is_one_line_naming_the_option(args, option, capsys):
    code, _, stderr = _cli(capsys, "simulate", *args)
    assert code == 2
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and option in lines[0]


def test_no_warnings_from_a_plain_run():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        td.simulate(MODEL, 450, 1.0, revs=2)


def test_time_domain_and_map_import_neither_sympy_nor_the_derivation():
    import subprocess
    import sys

    script = """
import sys
from groundres.runtime.parameters import Model
from groundres.runtime.timedomain import simulate
from groundres.runtime.stability_map import stability_map
from groundres.runtime import timedomain_figures
from groundres.runtime.cli import timedomain
simulate(Model(), 450.0, 1.0, revs=2)
stability_map(Model(), [450.0], [1.0], jobs=1, progress=False, revs=2)
print(",".join(sorted(m for m in sys.modules if m == "sympy" or m.startswith(("sympy.", "groundres.derive")))))
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == ""
