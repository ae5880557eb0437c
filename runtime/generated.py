"""Load the functions that ``groundres derive`` wrote into ``generated/``.

Two backends give the same numbers:

- ``"c"`` (default): the C source is compiled once into a shared library,
  cached under ``$GROUNDRES_CACHE`` (default ``~/.cache/groundres``) in a
  folder named after the manifest's hash, and published with ``os.replace``
  so that concurrent processes never load a half-written library;
- ``"casadi"``: the serialized ``casadi.Function`` objects, used when no C
  compiler is found or the compilation fails (with a warning).

``GROUNDRES_BACKEND=casadi`` forces the second. The runtime never imports the
derivation: it only reads ``derive/*.py`` as bytes to warn when they no longer
match the manifest.
"""

import hashlib
import json
import os
import shutil
import subprocess
import tempfile
import warnings
from functools import lru_cache
from importlib import resources
from importlib.util import find_spec
from pathlib import Path

import casadi as ca

from . import contract
from .errors import GeneratedCodeError, ValidationError

BACKENDS = ("c", "casadi")


def generated_dir():
    """The folder of the installed ``groundres.generated`` package."""
    return Path(str(resources.files("groundres.generated")))


@lru_cache(maxsize=None)
def manifest():
    """The manifest written by ``groundres derive``, checked once per process."""
    path = generated_dir() / "manifest.json"
    if not path.exists():
        raise GeneratedCodeError(f"{path} is missing: run `groundres derive` to generate the model")
    data = json.loads(path.read_text())
    if data["versions"]["casadi"] != ca.__version__:
        warnings.warn(
            f"generated/ was written with CasADi {data['versions']['casadi']}, this is CasADi {ca.__version__}; "
            "install the pinned version or run `groundres derive`",
            stacklevel=2,
        )
    shipped = _derivation_source_hash()
    if shipped is not None and shipped != data["source_hash"]:
        warnings.warn(
            "generated/ does not match the derivation sources installed beside it "
            "(derive/ changed): run `groundres derive` to regenerate",
            stacklevel=2,
        )
    return data


def _derivation_source_hash():
    """The hash ``derive`` would write, computed from its files without importing it."""
    spec = find_spec("groundres.derive")
    if spec is None or not spec.submodule_search_locations:
        return None
    return contract.source_hash(list(spec.submodule_search_locations)[0])


def settings():
    """Derivation settings recorded in the manifest (``blades``, ``n_max``)."""
    return manifest()["settings"]


def check_blades(model):
    """Raise ``ValidationError`` unless ``model.blades`` is the blade count generated/ was derived for."""
    derived = settings()["blades"]
    if model.blades != derived:
        raise ValidationError(
            f"blades must equal the {derived} blades generated/ was derived for, got {model.blades}: "
            f"set blades = {derived} in the model file, or run `groundres derive --blades {model.blades}`"
        )


def cache_dir():
    """The cache folder of this generated/: ``$GROUNDRES_CACHE`` (default ``~/.cache/groundres``) / hash of the manifest's files."""
    root = os.environ.get("GROUNDRES_CACHE") or Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "groundres"
    key = hashlib.sha256(json.dumps(manifest()["files"], sort_keys=True).encode()).hexdigest()[:16]
    return Path(root) / key


def compiler():
    """The C compiler: ``$CC``, else ``cc`` or ``gcc`` on the path; ``None`` if there is none."""
    return os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")


@lru_cache(maxsize=None)
def compiled_library():
    """Path of the compiled shared library, building it on first use; ``None`` if impossible."""
    target = cache_dir() / "groundres_generated.so"
    if target.exists():
        return target
    compiler_path = compiler()
    if compiler_path is None:
        warnings.warn("no C compiler found: using the serialized CasADi functions", stacklevel=2)
        return None
    target.parent.mkdir(parents=True, exist_ok=True)
    source = generated_dir() / manifest()["c_source"]
    with tempfile.TemporaryDirectory(dir=target.parent) as tmp:
        partial = Path(tmp) / target.name
        command = [compiler_path, "-O2", "-shared", "-fPIC", "-o", str(partial), str(source), "-lm"]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            warnings.warn(
                f"compiling {source.name} failed, using the serialized CasADi functions:\n{result.stderr[-2000:]}",
                stacklevel=2,
            )
            return None
        os.replace(partial, target)
    return target


def backend():
    """The backend in use: ``$GROUNDRES_BACKEND`` or ``"c"``."""
    choice = os.environ.get("GROUNDRES_BACKEND", "c")
    if choice not in BACKENDS:
        raise GeneratedCodeError(f"GROUNDRES_BACKEND must be one of {BACKENDS}, got {choice!r}")
    return choice


@lru_cache(maxsize=None)
def load(name, which=None):
    """The generated ``casadi.Function`` called ``name``.

    ``which`` picks the backend (``"c"`` or ``"casadi"``); by default
    ``backend()``, falling back to ``"casadi"`` where the C library cannot be
    built.
    """
    entries = manifest()["functions"]
    if name not in entries:
        raise GeneratedCodeError(f"generated/ has no function {name!r}; it has {sorted(entries)}")
    which = which or backend()
    if which == "c":
        library = compiled_library()
        if library is not None:
            return ca.external(name, str(library))
    return ca.Function.load(str(generated_dir() / entries[name]["file"]))
