"""Writing results: atomic files and early checks of output paths."""

import contextlib
import os
import tempfile
from pathlib import Path

from .errors import ValidationError


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_writable(path, option):
    """Fail before any computation when ``path`` cannot be written; ``option`` names the flag."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise ValidationError(f"{option} {path} is a directory, expected a file name")
    if not folder.is_dir():
        raise ValidationError(f"{option} {path}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise ValidationError(f"{option} {path}: folder {folder} is not writable")


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; on success move it into place with ``os.replace``.

    An interrupted write leaves no half-written ``path`` behind.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent if str(path.parent) else ".", prefix=f".{path.name}.", suffix=".part")
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_csv(frame, path):
    """Write a DataFrame to CSV atomically (``%.10g`` floats, no index)."""
    with atomic_path(path) as tmp:
        frame.to_csv(tmp, index=False, float_format="%.10g")
