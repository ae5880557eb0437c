"""Emit the derived model into ``generated/``: CasADi functions, C source, manifest.

Every function is written twice, as a serialized ``casadi.Function``
(``<name>.casadi``) and into one C file (``groundres_generated.c``) by CasADi's
code generator. ``manifest.json`` records what made them: a hash of the
derivation sources, the SymPy/CasADi/Python versions, the derivation settings,
every function's inputs and outputs, and a hash of every emitted file.
"""

import hashlib
import json
import os
import platform
import shutil
import tempfile
from importlib import metadata
from pathlib import Path

import casadi as ca
import sympy as sp

from . import blade, elastomer, isolated_lag, nonlinear, rotor_fuselage
from ..runtime import contract
from .to_casadi import function

DERIVE_DIR = Path(__file__).resolve().parent
GENERATED_DIR = DERIVE_DIR.parent / "generated"
C_SOURCE = "groundres_generated.c"

#: Settings of the derivation; ``groundres derive --blades N`` changes ``blades``.
DEFAULT_SETTINGS = {"blades": 4, "n_max": blade.N_MAX}


def source_hash():
    """SHA-256 over the derivation sources (``derive/*.py`` and ``runtime/contract.py``)."""
    return contract.source_hash(DERIVE_DIR)


def _column(symbols):
    return sp.Matrix(list(symbols))


def functions(settings):
    """The ``casadi.Function`` objects of the model, with a docstring each."""
    params = _column(elastomer.symbols_in_order())
    X = sp.Matrix([elastomer.X])
    out = []
    for variant in elastomer.VARIANTS:
        k_in, k_quad = elastomer.describing_functions(variant)
        out.append(
            (
                function(contract.describing_function(variant), [("X", X), ("params", params)], [("k_in", [k_in]), ("k_quad", [k_quad])]),
                f"Describing functions K'(X), K''(X) in N/m of the elastomer ({variant} harmonic balance) at amplitude X in m; params = {elastomer.PARAMETERS}.",
            )
        )
    out.append(
        (
            function(
                contract.ELASTOMER_FORCE,
                [("x", [elastomer.x]), ("xdot", [elastomer.xdot]), ("omega", [elastomer.omega]), ("params", params)],
                [("f", [elastomer.force()])],
            ),
            "Elastomer force f(x, xdot) in N (spec section 1), exact sgn; omega in rad/s is the frequency of the hysteretic element.",
        )
    )
    ritz = blade.ritz_matrices(settings["n_max"])
    out.append(
        (
            function(
                contract.BLADE_RITZ,
                [("alpha", [blade.alpha]), ("khat", [blade.khat]), ("xi1", [blade.xi1]), ("xi2", [blade.xi2])],
                [(name, ritz[name]) for name in ("M", "K", "Phi", "Psi")],
            ),
            "Rayleigh-Ritz mass M and stiffness K of the rotating blade with the elastomer, int phi_j (Phi) and elastomer deformation Psi_j, on the cantilever functions.",
        )
    )
    basis = blade.cantilever_functions(settings["n_max"])
    out.append(
        (
            function(
                contract.CANTILEVER_BASIS,
                [("xi", [blade.xi])],
                [(f"d{k}phi", [phi.diff(blade.xi, k) for phi in basis]) for k in range(3)],
            ),
            "The cantilever comparison functions phi_j and their first two derivatives at xi.",
        )
    )
    rf = rotor_fuselage
    M, C, K, _ = rf.multiblade_equations(settings["blades"])
    inputs = [rf.omega1, rf.Psi1, rf.Phi1, rf.cstar, rf.xi_h, rf.I_x, rf.I_y, rf.K_x, rf.K_y, rf.C_x, rf.C_y]
    out.append(
        (
            function(contract.LINEAR_MULTIBLADE, [(str(s), [s]) for s in inputs], [("M", M), ("C", C), ("K", K)]),
            "Linear multiblade equations M X'' + C X' + K X = 0, X = (z_c, z_s, theta_y, theta_x), of the rotor/fuselage.",
        )
    )
    out.extend(isolated_lag.functions(settings))
    out.extend(nonlinear.functions(settings))
    return out


def _sha256(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _signature(f):
    def io(names, sparsity):
        return [{"name": n, "shape": list(sparsity(i).shape)} for i, n in enumerate(names)]

    return {"inputs": io(f.name_in(), f.sparsity_in), "outputs": io(f.name_out(), f.sparsity_out)}


def emit(out_dir=GENERATED_DIR, settings=None):
    """Derive, then write every function, the C source and the manifest into ``out_dir``.

    The files are written into a temporary folder first and moved in one by
    one with ``os.replace``, so a reader never sees a half-written file.
    """
    settings = {**DEFAULT_SETTINGS, **(settings or {})}
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    made = functions(settings)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        entries = {}
        generator = ca.CodeGenerator(C_SOURCE, {"with_header": False})
        for f, doc in made:
            f.save(str(tmp / f"{f.name()}.casadi"))
            generator.add(f)
            entries[f.name()] = {"doc": doc, "file": f"{f.name()}.casadi", **_signature(f)}
        generator.generate(str(tmp) + os.sep)
        files = sorted(p.name for p in tmp.iterdir())
        manifest = {
            "source_hash": source_hash(),
            "settings": settings,
            "versions": {
                "python": platform.python_version(),
                "sympy": sp.__version__,
                "casadi": ca.__version__,
                "groundres": metadata.version("groundres"),
            },
            "c_source": C_SOURCE,
            "functions": entries,
            "modal_integrals": [str(j) for j in nonlinear.modal_integral_symbols(settings["blades"])],
            "files": {name: _sha256(tmp / name) for name in files},
        }
        (tmp / "manifest.json").write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
        for old in out_dir.iterdir():
            if old.suffix in (".casadi", ".c") and old.name not in files:
                old.unlink()
        for name in files + ["manifest.json"]:
            shutil.copyfile(tmp / name, tmp / (name + ".part"))
            os.replace(tmp / (name + ".part"), out_dir / name)
    return manifest


def check(out_dir=GENERATED_DIR):
    """Reasons why ``out_dir`` is stale (empty when it is up to date).

    Stale means: no manifest, derivation sources changed since it was
    written, or an emitted file missing or edited by hand.
    """
    out_dir = Path(out_dir)
    path = out_dir / "manifest.json"
    if not path.exists():
        return [f"{path} does not exist"]
    manifest = json.loads(path.read_text())
    problems = []
    if manifest["source_hash"] != source_hash():
        problems.append("derive/ changed since generated/ was written (source hash differs)")
    for name, digest in manifest["files"].items():
        if not (out_dir / name).exists():
            problems.append(f"{name} is missing")
        elif _sha256(out_dir / name) != digest:
            problems.append(f"{name} differs from what derive wrote")
    return problems


def current_settings(out_dir=GENERATED_DIR):
    """The settings recorded in ``out_dir``'s manifest (empty if there is none)."""
    path = Path(out_dir) / "manifest.json"
    return json.loads(path.read_text())["settings"] if path.exists() else {}
