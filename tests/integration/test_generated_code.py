"""SymPy expression, serialized CasADi function and compiled C agree at random points; sets of code side by side.

The SymPy side is derived afresh in this process (derive/); the CasADi and C
sides are what generated/ holds, loaded through the runtime.
"""

import numpy as np
import pytest
import sympy as sp

from groundres.derive import blade, elastomer, emit
from groundres.derive import rotor_fuselage as rf
from groundres.runtime import contract, generated

RNG = np.random.default_rng(20261213)
ELASTOMER = np.array([2.6739e6, 1.3152e12, 3.5195e17, 3.17625e22, 4.7973e2, 4.5691e5])

#: Domains of the inputs that need one; every other input is drawn from U(0.1, 0.9).
DOMAINS = {
    "X": lambda n: RNG.uniform(1e-4, 3e-3, (n, 1)),
    "x": lambda n: RNG.uniform(-3e-3, 3e-3, (n, 1)),
    "xdot": lambda n: RNG.uniform(-0.2, 0.2, (n, 1)),
    "omega": lambda n: RNG.uniform(10, 40, (n, 1)),
    "params": lambda n: ELASTOMER * RNG.uniform(0.5, 1.5, (n, 6)),
    "xi": lambda n: RNG.uniform(0, 1, (n, 1)),
    "khat": lambda n: RNG.uniform(0, 80, (n, 1)),
}


def random_inputs(f, n=25):
    points = []
    draws = []
    for i, name in enumerate(f.name_in()):
        size = f.size1_in(i) * f.size2_in(i)
        draws.append(DOMAINS[name](n) if name in DOMAINS and size == DOMAINS[name](1).size else RNG.uniform(0.1, 0.9, (n, size)))
    shapes = [f.size_in(i) for i in range(f.n_in())]
    for k in range(n):
        points.append([np.reshape(d[k], shape, order="F") for d, shape in zip(draws, shapes)])
    return points


def close(a, b, rtol=1e-12):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(np.nanmax(np.abs(a)), 1e-300) if np.any(np.isfinite(a)) else 1.0
    return np.array_equal(np.isnan(a), np.isnan(b)) and np.nanmax(np.abs(a - b), initial=0.0) <= rtol * scale


@pytest.mark.parametrize("name", sorted(generated.manifest()["functions"]))
def test_compiled_c_equals_serialized_casadi(name):
    serialized = generated.load(name, "casadi")
    compiled = generated.load(name, "c")
    for point in random_inputs(serialized, n=10):
        for a, b in zip(serialized.call(point), compiled.call(point)):
            assert close(a.full(), b.full()), name


def _sympy_cases():
    ritz = blade.ritz_matrices(emit.DEFAULT_SETTINGS["n_max"])
    basis = blade.cantilever_functions(emit.DEFAULT_SETTINGS["n_max"])
    M, C, K, _ = rf.multiblade_equations(generated.settings()["blades"])
    linear_inputs = [rf.omega1, rf.Psi1, rf.Phi1, rf.cstar, rf.xi_h, rf.I_x, rf.I_y, rf.K_x, rf.K_y, rf.C_x, rf.C_y]
    params = list(elastomer.symbols_in_order())
    cases = {
        "blade_ritz": ([blade.alpha, blade.khat, blade.xi1, blade.xi2], [ritz[k] for k in ("M", "K", "Phi", "Psi")]),
        "cantilever_basis": ([blade.xi], [sp.Matrix([phi.diff(blade.xi, k) for phi in basis]) for k in range(3)]),
        "rotor_fuselage_linear": (linear_inputs, [M, C, K]),
        "elastomer_force": ([elastomer.x, elastomer.xdot, elastomer.omega, params], [elastomer.force()]),
    }
    for variant in elastomer.VARIANTS:
        cases[f"elastomer_describing_{variant}"] = ([elastomer.X, params], list(elastomer.describing_functions(variant)))
    return cases


@pytest.fixture(scope="module")
def sympy_cases():
    return _sympy_cases()


@pytest.mark.parametrize(
    "name",
    ["blade_ritz", "cantilever_basis", "rotor_fuselage_linear", "elastomer_force",
     "elastomer_describing_exact", "elastomer_describing_published"],
)
def test_sympy_expression_equals_generated_functions(name, sympy_cases):
    symbols, outputs = sympy_cases[name]
    evaluate = sp.lambdify(symbols, outputs, modules="mpmath")
    serialized = generated.load(name, "casadi")
    compiled = generated.load(name, "c")
    for point in random_inputs(serialized, n=8):
        args = [list(p.ravel()) if isinstance(s, list) else float(p.ravel()[0]) for s, p in zip(symbols, point)]
        expected = [np.array(sp.Matrix(o).evalf(30) if isinstance(o, sp.MatrixBase) else o, dtype=float)
                    for o in evaluate(*args)]
        for backend in (serialized, compiled):
            for e, got in zip(expected, backend.call(point)):
                assert close(np.reshape(e, got.shape), got.full()), name


@pytest.fixture(scope="module")
def three_blades(tmp_path_factory):
    """A set derived for three blades (the linear rotor/fuselage only, on 6 Ritz functions) in a cache of its own."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("GROUNDRES_CACHE", str(tmp_path_factory.mktemp("cache")))
        settings = {"blades": 3, "n_max": 6}
        manifest = emit.emit(settings=settings, families=("rotor_fuselage_linear",))
        assert manifest["folder"] == generated.derived_dir(settings)
        yield generated.for_settings(settings)


def test_three_and_four_blades_in_one_process(three_blades):
    """Each set's compiled multiblade equations carry its own N: M[theta_y, z_s] = -(N/2) xi_h Phi1 (spec section 3)."""
    four = generated.shipped()
    assert three_blades.library() != four.library() and three_blades.key != four.key
    omega1, Psi1, Phi1, cstar, xi_h = 1.1, 0.2, 0.78, 0.01, 0.2
    point = [omega1, Psi1, Phi1, cstar, xi_h, 1.0511, 3.1023, 60.0, 90.0, 0.5, 0.5]
    for code, N in ((three_blades, 3), (four, 4)):
        f = code.load(contract.LINEAR_MULTIBLADE, "c")
        assert f.class_name() == "External"
        M = f(*point)[0].full()
        assert M[2, 1] == pytest.approx(-N / 2 * xi_h * Phi1, rel=1e-14)
        assert M[3, 0] == pytest.approx(-N / 2 * xi_h * Phi1, rel=1e-14)
        assert M[0, 3] == pytest.approx(-xi_h * Phi1, rel=1e-14)


def test_articulated_set_equals_sympy_in_both_backends():
    """generated/articulated_hub_xy: serialized CasADi and compiled C against the SymPy matrices at random SI points."""
    from groundres.derive import articulated as a
    from groundres.derive import hub_xy as h

    code = generated.shipped(contract.SHIPPED_SETTINGS[1])
    assert code.folder != generated.shipped().folder and code.settings["rotor"] == "articulated"
    M, C, K, _, collective = a.multiblade_equations(code.settings["blades"])
    symbols = [h.Omega, a.m_b, a.S_b, a.I_b, a.e, a.k_lag, a.c_lag, h.M_x, h.M_y, h.K_x, h.K_y, h.C_x, h.C_y]
    assert [s.name for s in symbols] == list(contract.ARTICULATED_LINEAR_INPUTS["hub_xy"])
    evaluate = sp.lambdify(symbols, [M, C, K, *collective], modules="mpmath")
    scale = np.array([30, 90, 290, 1100, 0.3, 1e3, 4e3, 8e3, 3e3, 1.2e6, 1.2e6, 5e4, 2.5e4])
    for backend in ("casadi", "c"):
        f = code.load(contract.articulated_linear("hub_xy"), backend)
        for point in scale * RNG.uniform(0.5, 1.5, (8, scale.size)):
            expected = [np.array(sp.Matrix(o).evalf(30) if isinstance(o, sp.MatrixBase) else o, dtype=float) for o in evaluate(*point)]
            for e, got in zip(expected, f.call([float(p) for p in point])):
                assert close(np.reshape(e, got.shape), got.full())


def test_seed_and_articulated_sets_in_one_process():
    """The seed's and Hammond's eigenanalyses side by side: each model finds its own set, with its own cache key."""
    from groundres.runtime.eigen import eigen_sweep
    from groundres.runtime.parameters import Model, load_model

    hammond = load_model("hammond1974")
    seed, other = generated.for_model(Model()), generated.for_model(hammond)
    assert seed.folder != other.folder and seed.key != other.key
    assert set(eigen_sweep(hammond, [300.0])["mode"]) >= {"hub_x", "hub_y"}
    assert set(eigen_sweep(Model(), [300.0])["mode"]) >= {"body_roll", "body_pitch"}


def test_a_three_bladed_articulated_rotor_is_derived_into_the_cache_and_found(tmp_path, monkeypatch):
    """Before `derive` the runtime names the command; after it, the set in the cache serves the 3-bladed model."""
    from groundres.runtime.errors import ValidationError
    from groundres.runtime.eigen import eigen_sweep
    from groundres.runtime.parameters import load_model

    monkeypatch.setenv("GROUNDRES_CACHE", str(tmp_path / "cache"))
    three = load_model("hammond1974", blades=3)
    with pytest.raises(ValidationError, match="run `groundres derive --config"):
        eigen_sweep(three, [200.0])
    manifest = emit.emit(settings=contract.derivation_settings(three))
    assert manifest["folder"] == generated.derived_dir(contract.derivation_settings(three))
    frame = eigen_sweep(three, [200.0])
    assert list(frame["mode"]) == ["lag_regressive", "lag_progressive", "hub_x", "hub_y", "lag_collective"]
