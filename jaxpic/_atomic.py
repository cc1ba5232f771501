"""Whole-or-absent writes: a file appears at its path only once it is complete."""

from __future__ import annotations

import contextlib
import os
import tempfile


@contextlib.contextmanager
def replaced(path, suffix: str):
    """``with replaced(path, ".h5") as tmp:`` a temporary path beside ``path`` to write; renamed
    onto ``path`` (with the umask's permissions) when the block completes, removed on any error."""
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=suffix + ".tmp", dir=directory)
    os.close(fd)
    try:
        yield tmp
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
