"""Sets of generated code: the functions ``groundres derive`` wrote, one :class:`GeneratedCode` per folder.

A *set* is one folder written by ``groundres derive`` for one value of the derivation
settings (``contract.DERIVATION_SETTINGS``: the blade count, the number of Ritz
functions): serialized ``casadi.Function`` objects, one C source and ``manifest.json``.
Sets live in three places:

- **shipped**: the package's ``generated/`` (:func:`shipped`), the default settings (the seed's
  bearingless rotor on the pitch/roll support), and one folder in it per other shipped
  configuration (``contract.SHIPPED_SETTINGS``: ``generated/articulated_hub_xy/``);
- **derived**: ``<cache>/derived/<settings key>/`` (:func:`derived_dir`), written by
  ``groundres derive --blades N`` outside a development checkout;
- **anywhere**: :func:`from_folder` for a folder written by ``groundres derive --out DIR``.

:func:`for_settings` and :func:`for_model` find the set for given settings: the shipped one
when its manifest's settings are those, else the derived one, else a ``ValidationError``
that names the ``groundres derive`` command that makes it. Several sets can be used in one
process; each has its own compiled library and integrator cache (under its :attr:`key`).

Two backends give the same numbers:

- ``"c"`` (default): the set's C source compiled once per machine into a shared library in
  the user cache (``runtime/cache.py``: published with its size and SHA-256, verified
  before it is loaded, rebuilt with a warning when damaged);
- ``"casadi"``: the serialized functions; used, with one warning, when no C compiler is
  found, the compilation fails or the cache cannot be used.

``GROUNDRES_BACKEND=casadi`` forces the second. Opening a set checks its manifest (JSON,
its own digest, so that a hand edit is refused; the CasADi version, with a warning) and
whether the derivation sources installed beside the runtime still hash to the manifest's
``source_hash`` (a warning for the shipped set and a chosen folder; a derived set in the
cache is refused, so that code from an older derivation is never used); every file is
checked against the manifest's SHA-256 before it is loaded or compiled. The runtime never
imports the derivation: it reads ``derive/*.py`` as bytes.

The module-level functions (:func:`load`, :func:`manifest`, :func:`settings`,
:func:`check_blades`, :func:`cache_dir`, :func:`compiled_library`) act on the shipped set.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import threading
import warnings
from importlib import resources
from importlib.util import find_spec
from pathlib import Path
from typing import TYPE_CHECKING

import casadi as ca

from . import cache, contract
from .errors import GeneratedCodeError, ValidationError

if TYPE_CHECKING:
    from .parameters import Model

BACKENDS = ("c", "casadi")

#: Name of the compiled C library of a set, and of its record in the cache.
LIBRARY = "groundres_generated.so"
_LIBRARY_RECORD = "groundres_generated" + cache.RECORD_SUFFIX

#: Longest a compilation of a set's C source may take (s).
COMPILE_TIMEOUT_S = 600

#: Keys every manifest has.
_MANIFEST_KEYS = ("source_hash", "settings", "versions", "c_source", "functions", "files", contract.MANIFEST_DIGEST)


def generated_dir() -> Path:
    """The folder of the installed ``groundres.generated`` package (the shipped set).

    Returns
    -------
    pathlib.Path
    """
    return Path(str(resources.files("groundres.generated")))


def _derivation_source_hash() -> str | None:
    """The hash ``derive`` would write, computed from its files without importing it (``None`` without ``derive``)."""
    spec = find_spec("groundres.derive")
    if spec is None or not spec.submodule_search_locations:
        return None
    return contract.source_hash(list(spec.submodule_search_locations)[0])


def compiler() -> str | None:
    """The C compiler: ``$CC``, else ``cc`` or ``gcc`` on the path.

    Returns
    -------
    str or None
        ``None`` when there is none.
    """
    return os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")


def backend() -> str:
    """The backend asked for: ``$GROUNDRES_BACKEND`` or ``"c"``.

    Returns
    -------
    str
        One of ``BACKENDS``.

    Raises
    ------
    GeneratedCodeError
        When ``GROUNDRES_BACKEND`` names no backend.
    """
    choice = os.environ.get("GROUNDRES_BACKEND", "c")
    if choice not in BACKENDS:
        raise GeneratedCodeError(f"GROUNDRES_BACKEND must be one of {BACKENDS}, got {choice!r}")
    return choice


_backend_asked = backend  # for GeneratedCode.load, whose parameter is called backend


def derive_command(settings: dict) -> str:
    """The ``groundres derive`` command that writes the set of ``settings`` (for messages).

    Parameters
    ----------
    settings : dict
        Derivation settings (completed with the defaults).

    Returns
    -------
    str
    """
    settings = contract.derivation_settings(**settings)
    if contract.configuration(settings) != contract.configuration(contract.DERIVATION_SETTINGS):
        return "groundres derive --config <the model file>"
    if all(settings[k] == v for k, v in contract.DERIVATION_SETTINGS.items() if k not in contract.MODEL_SETTINGS):
        return "groundres derive " + " ".join(f"--{k} {settings[k]}" for k in contract.MODEL_SETTINGS)
    # settings that no model field holds: only the Python interface takes them
    return f'python -c "from groundres.derive import emit; emit.emit(settings={settings!r})"'


class GeneratedCode:
    """One set of generated code: a folder written by ``groundres derive``.

    Parameters
    ----------
    folder : str or os.PathLike
        The folder holding ``manifest.json``.
    stale : {"warn", "error"}
        What a manifest whose ``source_hash`` differs from the installed
        derivation sources gives: a warning, or a ``GeneratedCodeError``.

    Notes
    -----
    Nothing is read until it is needed; :attr:`manifest` raises
    ``GeneratedCodeError`` for a missing or unreadable manifest, one that is
    not JSON, or one edited after ``derive`` wrote it. Instances pickle as
    their folder (a worker process opens the set again). Use
    :func:`for_settings`, :func:`for_model`, :func:`shipped` or
    :func:`from_folder` rather than the constructor, so that one process opens
    each folder once.
    """

    def __init__(self, folder: str | os.PathLike, stale: str = "warn") -> None:
        if stale not in ("warn", "error"):
            raise ValueError(f"stale must be 'warn' or 'error', got {stale!r}")
        self.folder = Path(folder).absolute()
        self.stale = stale
        self._manifest = None
        self._functions = {}
        self._verified = set()
        self._library = None
        self._library_done = False
        self._key = None
        self._lock = threading.RLock()

    def __repr__(self) -> str:
        return f"GeneratedCode({str(self.folder)!r})"

    def __reduce__(self):
        return from_folder, (self.folder, self.stale)

    @property
    def manifest(self) -> dict:
        """The manifest (``dict``), read and checked on first use.

        Raises
        ------
        GeneratedCodeError
            Missing, not JSON, lacking a key, or edited after ``derive`` wrote it;
            with ``stale="error"``, derived from other derivation sources.
        """
        with self._lock:
            if self._manifest is None:
                self._manifest = self._read_manifest()
            return self._manifest

    def _read_manifest(self) -> dict:
        path = self.folder / "manifest.json"
        remedy = "reinstall groundres or run `groundres derive`"
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise GeneratedCodeError(f"{path} is missing: run `groundres derive` to generate the model") from None
        except OSError as err:
            raise GeneratedCodeError(f"cannot read {path}: {err.strerror}") from None
        except ValueError as err:  # JSONDecodeError and UnicodeDecodeError
            raise GeneratedCodeError(f"{path} is not valid JSON ({err}): {remedy}") from None
        missing = [k for k in _MANIFEST_KEYS if not isinstance(data, dict) or k not in data]
        if missing:
            raise GeneratedCodeError(f"{path} is not a manifest written by groundres derive (no {', '.join(missing)}): {remedy}")
        if data[contract.MANIFEST_DIGEST] != contract.manifest_digest(data):
            raise GeneratedCodeError(f"{path} was changed after groundres derive wrote it (its digest does not match): {remedy}")
        if data["versions"].get("casadi") != ca.__version__:
            warnings.warn(
                f"{self.folder} was written with CasADi {data['versions'].get('casadi')}, this is CasADi {ca.__version__}; "
                "install the pinned version or run `groundres derive`",
                stacklevel=4,
            )
        installed = _derivation_source_hash()
        if installed is not None and installed != data["source_hash"]:
            if self.stale == "error":
                raise GeneratedCodeError(
                    f"the generated code in {self.folder} was derived from other derivation sources than the installed ones: "
                    f"run `{derive_command(data['settings'])}` again"
                )
            warnings.warn(
                f"{self.folder} does not match the derivation sources installed beside it "
                "(derive/ changed): run `groundres derive` to regenerate",
                stacklevel=4,
            )
        return data

    @property
    def settings(self) -> dict:
        """The derivation settings of this set (``dict``: ``blades``, ``n_max``)."""
        return self.manifest["settings"]

    @property
    def key(self) -> str:
        """16 hex digits of the SHA-256 of the manifest's file hashes: the name of this set's folder in the cache.

        Computed once (the manifest is read once); every cache of compiled
        code and integrators is keyed by it, so two sets never share an entry.
        """
        with self._lock:
            if self._key is None:
                self._key = hashlib.sha256(json.dumps(self.manifest["files"], sort_keys=True).encode()).hexdigest()[:16]
            return self._key

    def names(self) -> list[str]:
        """The names of the functions of this set, sorted.

        Returns
        -------
        list of str
        """
        return sorted(self.manifest["functions"])

    def check_blades(self, model: Model) -> None:
        """Raise ``ValidationError`` unless ``model.blades`` is the blade count this set was derived for.

        Parameters
        ----------
        model : runtime.parameters.Model
        """
        derived = self.settings["blades"]
        if model.blades != derived:
            where = "generated/" if self.folder == generated_dir().absolute() else str(self.folder)
            raise ValidationError(
                f"blades must equal the {derived} blades {where} was derived for, got {model.blades}: "
                f"set blades = {derived} in the model file, or run `groundres derive --blades {model.blades}`",
                "blades",
            )

    def cache_dir(self) -> Path | None:
        """This set's folder in the user cache (compiled library, ``integrators/``), whether or not it exists.

        Returns
        -------
        pathlib.Path or None
            ``None`` when no cache folder can be named (``cache.location``).
        """
        root = cache.location()
        return None if root is None else root / self.key

    def path(self, name: str) -> Path:
        """The path of one of this set's files, after checking it against the manifest's SHA-256.

        Parameters
        ----------
        name : str
            A file of the manifest (``blade_ritz.casadi``, the C source).

        Returns
        -------
        pathlib.Path

        Raises
        ------
        GeneratedCodeError
            When the file is missing or differs from what ``derive`` wrote.
        """
        path = self.folder / name
        with self._lock:
            if name in self._verified:
                return path
            expected = self.manifest["files"].get(name)
            try:
                actual = cache.sha256(path)
            except OSError as err:
                raise GeneratedCodeError(f"cannot read {path}: {err.strerror}: reinstall groundres or run `groundres derive`") from None
            if actual != expected:
                raise GeneratedCodeError(f"{path} differs from what groundres derive wrote (SHA-256): reinstall groundres or run `groundres derive`")
            self._verified.add(name)
        return path

    def library(self) -> Path | None:
        """The compiled C library of this set, built on first use.

        Looked up in :meth:`cache_dir` and verified (size, SHA-256) before it
        is loaded; a damaged one is removed and built again, with a warning.

        Returns
        -------
        pathlib.Path or None
            ``None``, after a warning, where it cannot be had: no compiler, a
            failed compilation, a cache that cannot be used.
        """
        with self._lock:
            if not self._library_done:
                self._library = self._find_or_build_library()
                self._library_done = True
            return self._library

    def _find_or_build_library(self) -> Path | None:
        root = cache.usable()
        if root is None:
            return None
        folder = root / self.key
        record = folder / _LIBRARY_RECORD
        try:
            built = cache.verified(record)
        except cache.Damaged as err:
            warnings.warn(f"the compiled library of {self.folder} is damaged ({err}): compiling it again", stacklevel=4)
            cache.remove(record)
            built = None
        if built is not None:
            return built / LIBRARY
        compiler_path = compiler()
        if compiler_path is None:
            warnings.warn("no C compiler found: using the serialized CasADi functions", stacklevel=4)
            return None
        source = self.path(self.manifest["c_source"])
        try:
            folder.mkdir(parents=True, exist_ok=True)
            cache.remove_orphans(folder)
            with cache.Build(folder) as build:
                command = [compiler_path, "-O2", "-shared", "-fPIC", "-o", str(build.path / LIBRARY), str(source), "-lm"]
                try:
                    done = subprocess.run(command, capture_output=True, text=True, timeout=COMPILE_TIMEOUT_S)
                    failure = done.stderr if done.returncode != 0 else None
                except (OSError, subprocess.TimeoutExpired) as err:
                    failure = str(err)
                if failure is not None:
                    warnings.warn(
                        f"compiling {source.name} failed, using the serialized CasADi functions:\n{failure[-2000:]}", stacklevel=4
                    )
                    return None
                build.publish(record, [LIBRARY])
        except OSError as err:
            warnings.warn(f"cannot write the cache {folder} ({err.strerror or err}): using the serialized CasADi functions", stacklevel=4)
            return None
        cache.enforce_bound(root, keep=record)
        return build.path / LIBRARY

    def load(self, name: str, backend: str | None = None) -> ca.Function:
        """The generated ``casadi.Function`` called ``name``.

        Parameters
        ----------
        name : str
            A function of the manifest (names in ``runtime.contract``).
        backend : {"c", "casadi"}, optional
            Default :func:`backend`. ``"c"`` falls back to ``"casadi"``, with a
            warning, where the compiled library cannot be had or loaded.

        Returns
        -------
        casadi.Function

        Raises
        ------
        GeneratedCodeError
            For a name this set does not have, an unknown backend, or a file
            that differs from what ``derive`` wrote.
        """
        entries = self.manifest["functions"]
        if name not in entries:
            raise GeneratedCodeError(f"{self.folder} has no function {name!r}; it has {sorted(entries)}")
        which = backend or _backend_asked()
        if which not in BACKENDS:
            raise GeneratedCodeError(f"backend must be one of {BACKENDS}, got {which!r}")
        with self._lock:
            if (name, which) not in self._functions:
                self._functions[name, which] = self._load(name, which, entries[name]["file"])
            return self._functions[name, which]

    def _load(self, name: str, which: str, file: str) -> ca.Function:
        if which == "c":
            library = self.library()
            if library is not None:
                try:
                    return ca.external(name, str(library))
                except RuntimeError as err:
                    warnings.warn(f"cannot load {name} from {library} ({err}): using the serialized CasADi function", stacklevel=5)
        return ca.Function.load(str(self.path(file)))


_SETS = {}
_SETS_LOCK = threading.Lock()


def from_folder(folder: str | os.PathLike, stale: str = "warn") -> GeneratedCode:
    """The set of generated code in ``folder`` (written by ``groundres derive --out DIR``).

    One :class:`GeneratedCode` per folder and process, so that its functions,
    compiled library and integrators are loaded once.

    Parameters
    ----------
    folder : str or os.PathLike
    stale : {"warn", "error"}
        See :class:`GeneratedCode`.

    Returns
    -------
    GeneratedCode
    """
    folder = Path(folder).absolute()
    with _SETS_LOCK:
        if (folder, stale) not in _SETS:
            _SETS[folder, stale] = GeneratedCode(folder, stale)
        return _SETS[folder, stale]


def shipped(settings: dict | None = None) -> GeneratedCode:
    """A shipped set: the package's ``generated/`` (the seed's), or its folder of ``settings``.

    Parameters
    ----------
    settings : dict, optional
        One of ``contract.SHIPPED_SETTINGS`` (default the seed's); its set is
        ``generated/<contract.shipped_folder(settings)>``.

    Returns
    -------
    GeneratedCode
    """
    return from_folder(generated_dir() / contract.shipped_folder(settings or {}))


def derived_dir(settings: dict) -> Path | None:
    """Where ``groundres derive`` writes (and the runtime looks for) the set of ``settings`` in the user cache.

    Parameters
    ----------
    settings : dict
        Derivation settings; missing ones take their defaults.

    Returns
    -------
    pathlib.Path or None
        ``<cache>/derived/<settings key>``; ``None`` when no cache folder can be named.
    """
    root = cache.location()
    return None if root is None else root / cache.DERIVED / contract.settings_key(settings)


def for_settings(settings: dict | None = None) -> GeneratedCode:
    """The set of generated code derived for ``settings``.

    The shipped set when its manifest's settings are ``settings``; else the
    set ``groundres derive`` wrote into the user cache (:func:`derived_dir`).

    Parameters
    ----------
    settings : dict, optional
        Derivation settings (``blades``, ``n_max``); missing ones take their
        defaults (``contract.DERIVATION_SETTINGS``).

    Returns
    -------
    GeneratedCode

    Raises
    ------
    ValidationError
        When no set exists for ``settings``; the message names the
        ``groundres derive`` command that writes it.
    GeneratedCodeError
        When the set found is damaged or was derived from other sources.
    """
    settings = contract.derivation_settings(**(settings or {}))
    if settings in contract.SHIPPED_SETTINGS:
        code = shipped(settings)
        if code.settings == settings:
            return code
    folder = derived_dir(settings)
    if folder is not None and (folder / "manifest.json").is_file():
        code = from_folder(folder, stale="error")
        if code.settings != settings:
            raise GeneratedCodeError(f"{folder} holds the generated code of {code.settings}, not of {settings}: run `{derive_command(settings)}`")
        return code
    other_configuration = contract.configuration(settings) != contract.configuration(contract.DERIVATION_SETTINGS)
    named = contract.MODEL_SETTINGS + (contract.CONFIGURATION_SETTINGS if other_configuration else ())
    wanted = ", ".join(f"{k} = {v}" for k, v in settings.items() if contract.DERIVATION_SETTINGS[k] != v or k in named)
    ships = " and ".join(f"{s['blades']} blades of {contract.describe_configurations([contract.configuration(s)])}"
                         for s in contract.SHIPPED_SETTINGS)
    raise ValidationError(
        f"no generated code for {wanted} (the package ships {ships}): run `{derive_command(settings)}` (about a minute) to derive it",
        next(iter(contract.MODEL_SETTINGS)),
    )


def for_model(model: Model) -> GeneratedCode:
    """The set of generated code a model needs (its ``blades``; see :func:`for_settings`).

    Parameters
    ----------
    model : runtime.parameters.Model

    Returns
    -------
    GeneratedCode
    """
    return for_settings(contract.derivation_settings(model))


# The shipped set, for the callers that know no other.


def manifest() -> dict:
    """The manifest of the shipped set (``shipped().manifest``)."""
    return shipped().manifest


def settings() -> dict:
    """The derivation settings of the shipped set (``blades``, ``n_max``)."""
    return shipped().settings


def check_blades(model: Model) -> None:
    """Raise ``ValidationError`` unless ``model.blades`` is the blade count of the shipped set."""
    shipped().check_blades(model)


def cache_dir() -> Path | None:
    """The cache folder of the shipped set (``shipped().cache_dir()``)."""
    return shipped().cache_dir()


def compiled_library() -> Path | None:
    """The compiled C library of the shipped set, or ``None`` (``shipped().library()``)."""
    return shipped().library()


def load(name: str, which: str | None = None) -> ca.Function:
    """The function ``name`` of the shipped set (``shipped().load(name, which)``)."""
    return shipped().load(name, which)
