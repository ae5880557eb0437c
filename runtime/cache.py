"""The user cache: where it is, what may be loaded from it, how large it may grow.

Location (:func:`location`): ``$GROUNDRES_CACHE``, else ``$XDG_CACHE_HOME/groundres``,
else ``~/.cache/groundres``. It holds::

    <set key>/build-*/groundres_generated.so     the compiled C library of one set of generated code
    <set key>/groundres_generated.record.json    ... published by its record
    <set key>/integrators/build-*/               one compiled integrator each (serialized + its library)
    <set key>/integrators/<digest>.record.json   ... published by its record
    derived/<settings key>/                      generated code written by ``groundres derive``

(``<set key>`` names one set of generated code, ``runtime.generated.GeneratedCode.key``.)

The rules, in the order a reader meets them:

1. **Usable or not at all.** The cache is used when its folder can be created, belongs to
   this user and can be written (:func:`usable`). Otherwise the process warns once and runs
   without it: the serialized CasADi functions and interpreted integrators, same numbers.
2. **Published whole.** A compiled entry is built in a folder ``build-*`` of its own, locked
   (``flock``) while it is built, and published by writing its *record* last with
   ``os.replace``: the size and SHA-256 of every file of the entry (:class:`Build`).
3. **Verified before it is loaded.** :func:`verified` checks the record's sizes and
   hashes (and that the files belong to this user) before anything is passed to
   ``dlopen``: a truncated or overwritten library raises :class:`Damaged`, and the caller
   removes the entry, warns and builds it again (or falls back).
4. **No orphans.** A ``build-*`` folder that no record names, not locked and older than
   ``ORPHAN_AGE_S`` (a process killed while compiling) is removed by :func:`remove_orphans`,
   which runs before each build.
5. **Bounded.** After each publication, :func:`enforce_bound` removes the least recently
   used entries (a record's modification time is renewed at every load) until the compiled
   entries take at most :func:`max_bytes` (``$GROUNDRES_CACHE_MAX_MB``, default 1024 MB).
   ``groundres cache --clear`` (:func:`clear`) empties the cache.

Plain Python (no CasADi): ``groundres derive`` uses :class:`Build` for its staging folder.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import shutil
import tempfile
import time
import warnings
from collections.abc import Sequence
from pathlib import Path

try:
    import fcntl
except ImportError:  # not POSIX: build folders are then told apart by age alone
    fcntl = None

#: Default bound of the compiled entries (MB); ``$GROUNDRES_CACHE_MAX_MB`` changes it.
DEFAULT_MAX_MB = 1024

#: A build folder that no record names, unlocked and this old (s), is an orphan.
ORPHAN_AGE_S = 15 * 60

#: Prefix of the folders entries are built in, and the lock file inside them.
BUILD_PREFIX = "build-"
_LOCK = ".lock"

#: Suffix of a record (``<name>.record.json``).
RECORD_SUFFIX = ".record.json"

#: Folder of the generated code written by ``groundres derive`` outside a development checkout.
DERIVED = "derived"

_SET_KEY = re.compile(r"^[0-9a-f]{16}$")
_checked = {}  # cache folder -> reason it cannot be used, or None
_warned = set()  # cache folders this process has warned about


class Damaged(Exception):
    """A published entry whose files no longer match their record (the message says how)."""


def location() -> Path | None:
    """The cache folder (absolute), or ``None`` when none can be named.

    ``$GROUNDRES_CACHE``, else ``$XDG_CACHE_HOME/groundres``, else
    ``~/.cache/groundres``; ``None`` when neither variable is set and the
    home folder is unknown (``HOME`` unset and no password entry).

    Returns
    -------
    pathlib.Path or None
    """
    if os.environ.get("GROUNDRES_CACHE"):
        return Path(os.environ["GROUNDRES_CACHE"]).absolute()
    if os.environ.get("XDG_CACHE_HOME"):
        return Path(os.environ["XDG_CACHE_HOME"]).absolute() / "groundres"
    home = os.path.expanduser("~")
    return Path(home) / ".cache" / "groundres" if os.path.isabs(home) else None


def problem(folder: Path | None = None) -> str | None:
    """Why the cache folder cannot be used (``None`` when it can); it is created if need be.

    Parameters
    ----------
    folder : pathlib.Path, optional
        Default :func:`location`.

    Returns
    -------
    str or None
        For instance ``"Not a directory"``, ``"it belongs to another user (uid 1000)"``.
    """
    folder = location() if folder is None else Path(folder)
    if folder is None:
        return "there is no cache folder: none of GROUNDRES_CACHE, XDG_CACHE_HOME and HOME is set"
    if folder in _checked:
        return _checked[folder]
    reason = None
    try:
        folder.mkdir(parents=True, exist_ok=True)
        if hasattr(os, "geteuid") and folder.stat().st_uid != os.geteuid():
            reason = f"it belongs to another user (uid {folder.stat().st_uid})"
        else:
            fd, probe = tempfile.mkstemp(dir=folder, prefix=".probe-")
            os.close(fd)
            os.unlink(probe)
    except OSError as err:
        reason = err.strerror or str(err)
    _checked[folder] = reason
    return reason


def usable() -> Path | None:
    """The cache folder when it can be used; else ``None``, after one warning per process.

    Returns
    -------
    pathlib.Path or None
    """
    folder = location()
    reason = problem(folder)
    if reason is None:
        return folder
    if folder not in _warned:
        _warned.add(folder)
        where = f"the cache {folder}" if folder is not None else "the cache"
        warnings.warn(
            f"{where} cannot be used ({reason}): using the serialized CasADi functions "
            "and interpreted integrators; set GROUNDRES_CACHE to a folder of your own to compile them",
            stacklevel=3,
        )
    return None


def max_bytes() -> int:
    """The bound of the compiled entries in bytes: ``$GROUNDRES_CACHE_MAX_MB`` (default 1024) MB.

    Returns
    -------
    int
    """
    text = os.environ.get("GROUNDRES_CACHE_MAX_MB")
    if text is None:
        return DEFAULT_MAX_MB * 2**20
    try:
        megabytes = float(text)
        if not megabytes >= 0 or megabytes == float("inf"):
            raise ValueError
    except ValueError:
        warnings.warn(f"GROUNDRES_CACHE_MAX_MB must be a number of megabytes >= 0, got {text!r}: using {DEFAULT_MAX_MB}", stacklevel=2)
        return DEFAULT_MAX_MB * 2**20
    return int(megabytes * 2**20)


def sha256(path: str | os.PathLike) -> str:
    """SHA-256 (hex) of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _locked(folder: Path) -> bool:
    """True when a live process holds the lock of a build folder."""
    if fcntl is None:
        return False
    try:
        fh = open(Path(folder) / _LOCK, "a")
    except OSError:
        return False  # no lock file: the builder never locked it, or it is gone
    with fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return True
        fcntl.flock(fh, fcntl.LOCK_UN)
        return False


class Build:
    """A new folder ``<parent>/<prefix>*``, made and locked at once; used as a ``with`` block.

    An entry is built in it and published with :meth:`publish`; a folder that
    was not published is removed when the block ends, whatever ends it. A
    process killed inside the block leaves the folder, unlocked: an orphan
    for :func:`remove_orphans`.

    Parameters
    ----------
    parent : pathlib.Path
        Where the folder is made (beside what it builds, on the same file system).
    prefix : str
        Start of the folder's name.

    Raises
    ------
    OSError
        When ``parent`` cannot be written.
    """

    def __init__(self, parent: str | os.PathLike, prefix: str = BUILD_PREFIX) -> None:
        self.path = Path(tempfile.mkdtemp(prefix=prefix, dir=parent))
        self.published = False
        self._lock = open(self.path / _LOCK, "w")
        if fcntl is not None:
            fcntl.flock(self._lock, fcntl.LOCK_EX)

    def __enter__(self) -> Build:
        return self

    def publish(self, record: str | os.PathLike, names: Sequence[str] | None = None) -> None:
        """Publish the files ``names`` of this folder (default all) under ``record``, written last, atomically."""
        if names is None:
            names = sorted(p.name for p in self.path.iterdir() if p.is_file() and p.name != _LOCK)
        files = {name: {"size": (self.path / name).stat().st_size, "sha256": sha256(self.path / name)} for name in names}
        _write_json(Path(record), {"folder": self.path.name, "files": files})
        self.published = True

    def __exit__(self, *exc) -> bool:
        self._lock.close()
        if self.published:
            (self.path / _LOCK).unlink(missing_ok=True)
        else:
            shutil.rmtree(self.path, ignore_errors=True)
        return False


def _write_json(path: Path, data: dict) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    try:
        with os.fdopen(fd, "w") as fh:
            json.dump(data, fh, sort_keys=True)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _read_record(record):
    try:
        data = json.loads(Path(record).read_text())
        folder, files = data["folder"], data["files"]
        if not isinstance(folder, str) or os.sep in folder or not isinstance(files, dict):
            raise ValueError
        return folder, files
    except FileNotFoundError:
        return None
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise Damaged(f"its record {record} is unreadable ({type(err).__name__})") from None


def verified(record: str | os.PathLike) -> Path | None:
    """The folder of the entry that ``record`` publishes, after checking every file it lists.

    Renews the record's modification time (the cache's least-recently-used
    order).

    Parameters
    ----------
    record : pathlib.Path
        A ``*.record.json`` written by :meth:`Build.publish`.

    Returns
    -------
    pathlib.Path or None
        ``None`` when nothing is published under ``record``.

    Raises
    ------
    Damaged
        When a file is missing, has another size or SHA-256 than when it was
        published, or belongs to another user.
    """
    record = Path(record)
    entry = _read_record(record)
    if entry is None:
        return None
    folder = record.parent / entry[0]
    for name, expected in entry[1].items():
        path = folder / name
        try:
            stat = path.stat()
        except OSError as err:
            raise Damaged(f"{path}: {err.strerror}") from None
        if hasattr(os, "geteuid") and stat.st_uid != os.geteuid():
            raise Damaged(f"{path} belongs to another user (uid {stat.st_uid})")
        if stat.st_size != expected.get("size"):
            raise Damaged(f"{path} has {stat.st_size} bytes, {expected.get('size')} when it was built")
        if sha256(path) != expected.get("sha256"):
            raise Damaged(f"{path} differs from what was built (SHA-256)")
    with contextlib.suppress(OSError):
        os.utime(record)
    return folder


def remove(record: str | os.PathLike) -> None:
    """Remove a published entry: its record first (no reader finds it any more), then its folder."""
    record = Path(record)
    try:
        entry = _read_record(record)
    except Damaged:
        entry = None
    record.unlink(missing_ok=True)
    if entry is not None:
        shutil.rmtree(record.parent / entry[0], ignore_errors=True)


def remove_orphans(parent: str | os.PathLike, prefix: str = BUILD_PREFIX, age_s: float = ORPHAN_AGE_S) -> list[Path]:
    """Remove the build folders in ``parent`` that no record names, unlocked and older than ``age_s``.

    Returns
    -------
    list of pathlib.Path
        The folders removed.
    """
    parent = Path(parent)
    named = set()
    for record in parent.glob("*" + RECORD_SUFFIX):
        with contextlib.suppress(Damaged):
            entry = _read_record(record)
            if entry is not None:
                named.add(entry[0])
    removed = []
    now = time.time()
    for folder in parent.glob(prefix + "*"):
        try:
            old = now - folder.stat().st_mtime > age_s
        except OSError:
            continue
        if folder.is_dir() and folder.name not in named and old and not _locked(folder):
            shutil.rmtree(folder, ignore_errors=True)
            removed.append(folder)
    return removed


def _records(root):
    """Every record of the cache: ``<set key>/*.record.json`` and ``<set key>/integrators/*.record.json``."""
    out = []
    for folder in Path(root).iterdir() if Path(root).is_dir() else ():
        if _SET_KEY.match(folder.name) and folder.is_dir():
            out += list(folder.glob("*" + RECORD_SUFFIX)) + list(folder.glob("integrators/*" + RECORD_SUFFIX))
    return out


def _entry_bytes(record):
    try:
        entry = _read_record(record)
    except Damaged:
        return 0
    return sum(int(f.get("size", 0)) for f in entry[1].values()) if entry else 0


def enforce_bound(root: str | os.PathLike, keep: str | os.PathLike | None = None) -> int:
    """Remove least recently used entries until the compiled entries take at most :func:`max_bytes`.

    Parameters
    ----------
    root : pathlib.Path
        The cache folder.
    keep : pathlib.Path, optional
        A record never removed (the entry just published).

    Returns
    -------
    int
        Bytes removed.
    """
    entries = []
    for record in _records(root):
        with contextlib.suppress(OSError):
            entries.append((record.stat().st_mtime, record, _entry_bytes(record)))
    total, bound, removed = sum(e[2] for e in entries), max_bytes(), 0
    for _, record, size in sorted(entries, key=lambda e: e[0]):
        if total <= bound:
            break
        if keep is not None and Path(record) == Path(keep):
            continue
        remove(record)
        total -= size
        removed += size
    return removed


def _folder_bytes(folder):
    return sum(p.stat().st_size for p in Path(folder).rglob("*") if p.is_file() and not p.is_symlink())


def summary(root: str | os.PathLike | None = None) -> dict:
    """What the cache holds, for ``groundres cache``.

    Returns
    -------
    dict
        ``location``, ``problem`` (``None`` when usable), ``libraries`` and
        ``integrators`` (count, bytes), ``derived`` (a list of ``(folder,
        bytes, settings)``, settings ``None`` when unreadable), ``total_bytes``,
        ``max_bytes``.
    """
    root = location() if root is None else Path(root)
    out = {"location": root, "problem": problem(root),
           "libraries": [0, 0], "integrators": [0, 0], "derived": [], "total_bytes": 0, "max_bytes": max_bytes()}
    if out["problem"] is not None:
        return out
    for record in _records(root):
        kind = out["integrators"] if record.parent.name == "integrators" else out["libraries"]
        kind[0] += 1
        kind[1] += _entry_bytes(record)
    for folder in sorted((root / DERIVED).glob("*")):
        if folder.is_dir():
            try:
                settings = json.loads((folder / "manifest.json").read_text())["settings"]
            except (OSError, ValueError, KeyError, TypeError):
                settings = None
            out["derived"].append((folder, _folder_bytes(folder), settings))
    out["total_bytes"] = sum(_folder_bytes(p) for p in root.iterdir() if p.is_dir())
    return out


def clear(root: str | os.PathLike | None = None) -> int:
    """Remove everything groundres put in the cache (compiled entries, derived code); other files stay.

    Returns
    -------
    int
        Bytes removed.
    """
    root = location() if root is None else Path(root)
    removed = 0
    for folder in root.iterdir() if root is not None and root.is_dir() else ():
        if folder.is_dir() and (_SET_KEY.match(folder.name) or folder.name == DERIVED):
            removed += _folder_bytes(folder)
            shutil.rmtree(folder, ignore_errors=True)
    return removed
