"""Emit the derived model: CasADi functions, C source, manifest.

Every function is written twice, as a serialized ``casadi.Function``
(``<name>.casadi``) and into one C file (``groundres_generated.c``) by CasADi's
code generator. ``manifest.json`` records what made them: a hash of the
derivation sources, the SymPy/CasADi/Python versions, the derivation settings
(``contract.DERIVATION_SETTINGS``), every function's inputs and outputs, a hash
of every emitted file, and a digest of the manifest itself
(``contract.manifest_digest``), so that an edit of any of them is seen.

**What**: the families of the settings' configuration (``CONFIGURATION_FAMILIES``:
the bearingless rotor on the pitch/roll support, the articulated rotor on the
translating hub or on the pitch/roll support).

**Where** (:func:`destination`): the folder given (``groundres derive --out
DIR``); else, in a development checkout (:func:`development_checkout`) and for
the settings of a shipped set (``contract.SHIPPED_SETTINGS``), the package's
``generated/`` or its folder of that configuration
(``generated/articulated_hub_xy``); else the user cache folder of the settings
(``runtime.generated.derived_dir``), where the runtime finds it. An installed
package is never written over.

**How**: the destination is checked first (created, and a staging folder made
in it, before the derivation's tens of seconds), the files are written into
that staging folder, beside their destination and so on its file system, and
moved in one by one with ``os.replace`` (the manifest last), so that a reader
never sees a half-written file.

**Reproducible**: the same sources and tool versions give the same bytes, on
any machine and for any ``PYTHONHASHSEED``. The only floating-point work of
the derivation, the Rayleigh-Ritz quadrature, runs in mpmath
(``blade.QUADRATURE_DIGITS``); the SymPy expressions, their common
subexpressions and the CasADi graphs are built in an order that depends on the
expressions alone; the manifest is written with sorted keys. ``tests/derive/
test_emit.py`` derives in two processes (other hash seed, other CPU dispatch
of NumPy and OpenBLAS) and compares every byte.
"""

import json
import os
import platform
from importlib import metadata
from pathlib import Path

import casadi as ca
import sympy as sp

from ..runtime import cache, contract, generated
from ..runtime.errors import ValidationError
from . import articulated, blade, blade_fe, elastomer, hub_xy, isolated_lag, nonlinear, rotor_fuselage
from .to_casadi import function

DERIVE_DIR = Path(__file__).resolve().parent
GENERATED_DIR = DERIVE_DIR.parent / "generated"
C_SOURCE = "groundres_generated.c"

#: Settings of the derivation, the shipped configuration (``contract.DERIVATION_SETTINGS``).
DEFAULT_SETTINGS = contract.DERIVATION_SETTINGS

#: Prefix of the staging folder made in the destination while deriving.
STAGING_PREFIX = ".derive-"


def source_hash():
    """SHA-256 over the derivation sources (``derive/*.py`` and ``runtime/contract.py``)."""
    return contract.source_hash(DERIVE_DIR)


def _column(symbols):
    return sp.Matrix(list(symbols))


def elastomer_functions(settings):
    """The elastomer's describing functions (both variants, both extrapolations), its force law and its spring, with a docstring each.

    The polynomial law's functions take ``params``; the tangent law's also its
    calibrated deflection ``x_c`` (m). ``elastomer_spring_<extrapolation>``
    gives the static force ``f_s(x)`` and its Jacobian ``df_s/dx`` (N/m).
    The tangent law's functions and the springs are converted without common
    subexpressions (they are small), so that within ``x_c`` their branch is the
    polynomial law's graph, operation for operation: the two laws give the same
    bits there.
    """
    del settings  # the elastomer does not depend on the derivation settings
    params = _column(elastomer.symbols_in_order())
    X = sp.Matrix([elastomer.X])
    calibrated = (contract.CALIBRATED_DEFLECTION_INPUT, [elastomer.x_c])
    law = {"polynomial": [], "tangent": [calibrated]}
    out = []
    for extrapolation in elastomer.EXTRAPOLATIONS:
        for variant in elastomer.VARIANTS:
            k_in, k_quad = elastomer.describing_functions(variant, extrapolation)
            out.append(
                (
                    function(contract.describing_function(variant, extrapolation), [("X", X), ("params", params), *law[extrapolation]],
                             [("k_in", [k_in]), ("k_quad", [k_quad])], cse=extrapolation == "polynomial"),
                    f"Describing functions K'(X), K''(X) in N/m of the elastomer ({variant} harmonic balance, {extrapolation} "
                    f"extrapolation) at amplitude X in m; params = {elastomer.PARAMETERS}"
                    + ("; x_c in m the calibrated deflection." if law[extrapolation] else "."),
                )
            )
    for extrapolation in elastomer.EXTRAPOLATIONS:
        out.append(
            (
                function(
                    contract.elastomer_force(extrapolation),
                    [("x", [elastomer.x]), ("xdot", [elastomer.xdot]), ("omega", [elastomer.omega]), ("params", params), *law[extrapolation]],
                    [("f", [elastomer.force(extrapolation=extrapolation)])],
                    cse=extrapolation == "polynomial",
                ),
                f"Elastomer force f(x, xdot) in N (spec section 1; {extrapolation} extrapolation beyond x_c, spec section 5), "
                "exact sgn; omega in rad/s is the frequency of the hysteretic element.",
            )
        )
    for extrapolation in elastomer.EXTRAPOLATIONS:
        spring = elastomer.spring_force(elastomer.x, extrapolation)
        out.append(
            (
                function(contract.elastomer_spring(extrapolation), [("x", [elastomer.x]), ("params", params), calibrated],
                         [("f_s", [spring]), ("k_s", [spring.diff(elastomer.x)])], cse=False),
                f"Static spring force f_s(x) in N and its Jacobian df_s/dx in N/m ({extrapolation} extrapolation beyond x_c, "
                "x_c in m; the polynomial law does not use it).",
            )
        )
    return out


def blade_functions(settings):
    """The blade's Rayleigh-Ritz matrices and its comparison functions on ``n_max`` functions, with a docstring each."""
    ritz = blade.ritz_matrices(settings["n_max"])
    basis = blade.cantilever_functions(settings["n_max"])
    return [
        (
            function(
                contract.BLADE_RITZ,
                [(name, [getattr(blade, name)]) for name in contract.BLADE_RITZ_INPUTS],
                [(name, ritz[name]) for name in contract.BLADE_RITZ_OUTPUTS],
            ),
            "Rayleigh-Ritz mass M and stiffness K of the rotating blade with the elastomer, int phi_j (Phi) and elastomer deformation Psi_j, on the cantilever functions.",
        ),
        (
            function(
                contract.CANTILEVER_BASIS,
                [("xi", [blade.xi])],
                [(f"d{k}phi", [phi.diff(blade.xi, k) for phi in basis]) for k in range(3)],
            ),
            "The cantilever comparison functions phi_j and their first two derivatives at xi.",
        ),
    ]


def linear_functions(settings):
    """The linear multiblade equations of the bearingless rotor for ``blades`` blades on the settings' ``support``, with a docstring."""
    support = settings["support"]
    M, C, K, _ = rotor_fuselage.multiblade_equations(settings["blades"], support)
    if support == "pitch_roll":
        name, names, what = contract.LINEAR_MULTIBLADE, contract.LINEAR_MULTIBLADE_INPUTS, "(z_c, z_s, theta_y, theta_x), of the rotor/fuselage"
    else:
        name, names, what = contract.BEARINGLESS_HUB_XY_LINEAR, contract.BEARINGLESS_HUB_XY_INPUTS, "(z_c, z_s, x/L, y/L), of the rotor on the translating hub"
    module = rotor_fuselage if support == "pitch_roll" else hub_xy  # the blade's inputs are rotor_fuselage's, the support's its own
    inputs = [(n, [getattr(rotor_fuselage if n in contract.LINEAR_BLADE_INPUTS else module, n)]) for n in names]
    return [(function(name, inputs, [("M", M), ("C", C), ("K", K)]), f"Linear multiblade equations M X'' + C X' + K X = 0, X = {what}.")]


def articulated_linear_functions(settings):
    """The linear multiblade equations of the articulated rotor for ``blades`` blades on the settings' ``support``, with a docstring."""
    support = settings["support"]
    M, C, K, _, collective = articulated.multiblade_equations(settings["blades"], support)
    parts = articulated.SUPPORTS[support]
    symbols = {"Omega": hub_xy.Omega, **{name: getattr(articulated, name) for name in ("m_b", "S_b", "I_b", "e", "k_lag", "c_lag")}}
    inputs = [(name, [symbols[name] if name in symbols else getattr(parts, name)]) for name in contract.ARTICULATED_LINEAR_INPUTS[support]]
    outputs = dict(zip(contract.ARTICULATED_LINEAR_OUTPUTS, (M, C, K, *(sp.Matrix([[c]]) for c in collective))))
    coordinates = ", ".join(str(c.func) for c in parts.COORDINATES)
    return [
        (
            function(contract.articulated_linear(support), inputs, list(outputs.items())),
            f"Linear multiblade equations M X'' + C X' + K X = 0, X = (z_c, z_s, {coordinates}), of the articulated rotor on "
            f"the support {support} (SI, over Omega^2, time over 1/Omega), and M0, C0, K0 of the collective lag z_0.",
        )
    ]


#: The derivation, part by part: name -> function of the settings giving
#: ``[(casadi.Function, docstring), ...]``. A set of generated code holds
#: those of its configuration (``CONFIGURATION_FAMILIES``); tests derive a few.
FAMILIES = {
    "elastomer": elastomer_functions,
    "blade": blade_functions,
    "blade_fe": blade_fe.functions,
    "rotor_fuselage_linear": linear_functions,
    "isolated_lag": isolated_lag.functions,
    "time_domain": nonlinear.functions,
    "articulated_linear": articulated_linear_functions,
    "articulated_time_domain": articulated.time_functions,
}

#: The families of each configuration ``(rotor, support)`` (``contract.CONFIGURATIONS``).
CONFIGURATION_FAMILIES = {
    ("bearingless", "pitch_roll"): ("elastomer", "blade", "blade_fe", "rotor_fuselage_linear", "isolated_lag", "time_domain"),
    ("articulated", "hub_xy"): ("articulated_linear", "articulated_time_domain"),
    ("articulated", "pitch_roll"): ("articulated_linear", "articulated_time_domain"),
    ("bearingless", "hub_xy"): ("elastomer", "blade", "blade_fe", "rotor_fuselage_linear", "time_domain"),
}


def families_of(settings):
    """The families of a set of ``settings`` (complete derivation settings): those of its configuration."""
    return CONFIGURATION_FAMILIES[contract.configuration(settings)]


def functions(settings, families=None):
    """The ``casadi.Function`` objects of the model, with a docstring each.

    Parameters
    ----------
    settings : dict
        Complete derivation settings (``contract.derivation_settings``).
    families : sequence of str, optional
        Keys of ``FAMILIES`` (default those of the configuration, :func:`families_of`).

    Returns
    -------
    list of (casadi.Function, str)
    """
    families = families_of(settings) if families is None else families
    unknown = sorted(set(families) - set(FAMILIES))
    if unknown:
        raise ValueError(f"unknown families {unknown}; the families are {list(FAMILIES)}")
    return [made for name in families for made in FAMILIES[name](settings)]


def _signature(f):
    def io(names, sparsity):
        return [{"name": n, "shape": list(sparsity(i).shape)} for i, n in enumerate(names)]

    return {"inputs": io(f.name_in(), f.sparsity_in), "outputs": io(f.name_out(), f.sparsity_out)}


def development_checkout():
    """True when ``derive/`` and ``generated/`` sit in a source tree with ``pyproject.toml`` beside them.

    That is a checkout of the repository (installed with ``pip install -e .``),
    whose ``generated/`` is the one the runtime loads: the only place where
    ``groundres derive`` writes the package's own generated code.
    """
    root = DERIVE_DIR.parent
    return (root / "pyproject.toml").is_file() and generated.generated_dir().resolve() == GENERATED_DIR.resolve()


def destination(settings, out_dir=None):
    """The folder the set of ``settings`` is written into (see the module docstring).

    Parameters
    ----------
    settings : dict
        Complete derivation settings.
    out_dir : str or os.PathLike, optional
        A folder chosen by the caller (``--out``).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ValidationError
        When the folder would be the user cache and no cache folder can be
        named (``HOME``, ``XDG_CACHE_HOME`` and ``GROUNDRES_CACHE`` unset).
    """
    if out_dir is not None:
        return Path(out_dir).absolute()
    if development_checkout() and settings in contract.SHIPPED_SETTINGS:
        return GENERATED_DIR / contract.shipped_folder(settings)
    folder = generated.derived_dir(settings)
    if folder is None:
        raise ValidationError("no cache folder to derive into (none of GROUNDRES_CACHE, XDG_CACHE_HOME and HOME is set): give --out DIR", "out_dir")
    return folder


def _staging(out_dir):
    """A locked staging folder (``cache.Build``) in ``out_dir``, made now; a ``ValidationError`` when it cannot be."""
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        cache.remove_orphans(out_dir, STAGING_PREFIX)
        return cache.Build(out_dir, STAGING_PREFIX)
    except OSError as err:
        raise ValidationError(f"cannot write the generated code into {out_dir}: {err.strerror or err}", "out_dir") from None


def emit(out_dir=None, settings=None, families=None):
    """Derive, then write every function, the C source and the manifest.

    Parameters
    ----------
    out_dir : str or os.PathLike, optional
        Where to write; default :func:`destination`.
    settings : dict, optional
        Derivation settings; missing ones take their defaults.
    families : sequence of str, optional
        Parts of the derivation (``FAMILIES``); default those of the
        configuration (:func:`families_of`); only tests emit fewer.

    Returns
    -------
    dict
        The manifest written, with ``"folder"`` added (not written).

    Raises
    ------
    ValidationError
        For settings out of range, or a destination that cannot be written
        (checked before deriving).
    """
    settings = contract.derivation_settings(**(settings or {}))
    families = families_of(settings) if families is None else families
    out_dir = destination(settings, out_dir)
    with _staging(out_dir) as staging:
        manifest = _write(functions(settings, families), settings, families, staging.path, out_dir)
    return {**manifest, "folder": out_dir}


def _write(made, settings, families, tmp, out_dir):
    entries = {}
    generator = ca.CodeGenerator(C_SOURCE, {"with_header": False})
    for f, doc in made:
        f.save(str(tmp / f"{f.name()}.casadi"))
        generator.add(f)
        entries[f.name()] = {"doc": doc, "file": f"{f.name()}.casadi", **_signature(f)}
    generator.generate(str(tmp) + os.sep)
    files = sorted(p.name for p in tmp.iterdir() if p.suffix in (".casadi", ".c"))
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
        "files": {name: cache.sha256(tmp / name) for name in files},
    }
    if "time_domain" in families:
        manifest["modal_integrals"] = [str(j) for j in nonlinear.modal_integral_symbols(settings["blades"], settings["support"])]
        manifest[contract.TIME_PARAMETER_LAYOUT] = nonlinear.parameter_layout(settings["blades"], settings["support"])
    manifest[contract.MANIFEST_DIGEST] = contract.manifest_digest(manifest)
    (tmp / "manifest.json").write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    previous = _read_manifest(out_dir / "manifest.json")
    for name in files + ["manifest.json"]:
        os.replace(tmp / name, out_dir / name)
    # files of the previous set that this one no longer has (only those: --out may name a folder of other files)
    for name in set(previous.get("files", {}) if isinstance(previous, dict) else ()) - set(files):
        if Path(name).name == name:
            (out_dir / name).unlink(missing_ok=True)
    return manifest


def _read_manifest(path):
    """The JSON of ``path``; ``None`` when it does not exist, the exception when it is not JSON."""
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as err:
        return err


def check(out_dir=GENERATED_DIR, settings=None):
    """Reasons why the generated code in ``out_dir`` is stale (empty when it is up to date).

    Parameters
    ----------
    out_dir : str or os.PathLike
        A folder written by :func:`emit` (default the package's ``generated/``).
    settings : dict, optional
        The derivation settings it must have been derived for.

    Returns
    -------
    list of str
        Stale means: no manifest, a manifest that is not JSON or was edited
        after it was written, other settings than ``settings``, derivation
        sources changed since, or an emitted file missing or edited by hand.
    """
    out_dir = Path(out_dir)
    path = out_dir / "manifest.json"
    manifest = _read_manifest(path)
    if manifest is None:
        return [f"{path} does not exist"]
    if isinstance(manifest, Exception):
        return [f"{path} is not valid JSON ({manifest})"]
    if not isinstance(manifest, dict) or manifest.get(contract.MANIFEST_DIGEST) != contract.manifest_digest(manifest):
        return [f"{path} was changed after derive wrote it (its digest does not match)"]
    problems = []
    if settings is not None and manifest["settings"] != contract.derivation_settings(**settings):
        problems.append(f"it was derived for {manifest['settings']}, not {contract.derivation_settings(**settings)}")
    if manifest["source_hash"] != source_hash():
        problems.append("derive/ changed since generated/ was written (source hash differs)")
    for name, digest in manifest["files"].items():
        if not (out_dir / name).exists():
            problems.append(f"{name} is missing")
        elif cache.sha256(out_dir / name) != digest:
            problems.append(f"{name} differs from what derive wrote")
    return problems
