"""Writing results: atomic files and early checks of output paths.

A result goes to a temporary file beside its destination, which is then
renamed onto it (``os.replace``): an interrupted or failed write leaves the
previous file, never half of a new one. A destination that exists and is not
a regular file (``/dev/null``, ``/dev/stdout``, a FIFO, a device) is written
to directly instead: renaming onto it would replace the special file by a
regular one. A write that fails (full disk, folder gone) raises
:class:`~groundres.runtime.errors.OutputError` naming the file.
"""

import contextlib
import os
import stat
import tempfile
from pathlib import Path

from .errors import OutputError, ValidationError


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _special(path):
    """Whether ``path`` exists and is not a regular file (a device, FIFO or socket; folders aside)."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return not stat.S_ISREG(mode) and not stat.S_ISDIR(mode)


def check_writable(path, option):
    """Fail before any computation when ``path`` cannot be written; ``option`` names the flag."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise ValidationError(f"{option} {path} is a directory, expected a file name")
    if _special(path):
        if not os.access(path, os.W_OK):
            raise ValidationError(f"{option} {path} is not writable")
        return
    if not folder.is_dir():
        raise ValidationError(f"{option} {path}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise ValidationError(f"{option} {path}: folder {folder} is not writable")


@contextlib.contextmanager
def atomic_path(path):
    """Yield a path to write ``path``'s new content to; see the module docstring.

    A temporary file beside ``path``, moved into place with ``os.replace`` when
    the block succeeds (``path`` itself when it is a special file). An
    ``OSError`` in the block or the move becomes ``OutputError``.
    """
    path = Path(path)
    if _special(path):
        try:
            yield str(path)
        except OSError as err:
            raise OutputError(f"cannot write {path}: {err.strerror or err}") from err
        return
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent if str(path.parent) else ".", prefix=f".{path.name}.", suffix=".part")
        os.close(fd)
    except OSError as err:
        raise OutputError(f"cannot write {path}: {err.strerror or err}") from err
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except OSError as err:
        raise OutputError(f"cannot write {path}: {err.strerror or err}") from err
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_csv(frame, path):
    """Write a DataFrame to CSV atomically (``%.10g`` floats, no index, NaN as an empty cell)."""
    with atomic_path(path) as tmp:
        frame.to_csv(tmp, index=False, float_format="%.10g")
