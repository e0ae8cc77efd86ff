"""Atomic output files: write to a temporary name in the target directory, then rename.

A reader (or a crashed run) never sees a half-written file, and a failed write
leaves nothing at the target path. Standard library only.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile

from yieldphonon.errors import ParameterError


def check_writable(path, name="--out", directory=False):
    """Raise ParameterError(name) unless ``path`` (a file, or a directory) can be written.

    For a file, its directory must exist and be writable; for ``directory=True``,
    the directory itself may not exist yet but its parent must be writable.
    """
    path = os.path.abspath(os.fspath(path))
    target = path if directory else os.path.dirname(path)
    probe = target
    while directory and not os.path.exists(probe):
        probe = os.path.dirname(probe)
    if not os.path.isdir(probe):
        raise ParameterError(name, f"directory does not exist: {probe!r}")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise ParameterError(name, f"directory is not writable: {probe!r}")
    if not directory and os.path.isdir(path):
        raise ParameterError(name, f"is a directory, expected a file path: {path!r}")
    return path


@contextlib.contextmanager
def atomic_output(path, suffix="", mode=None):
    """Yield a temporary file name next to ``path``; rename it onto ``path`` on success.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "out.txt")
    >>> with atomic_output(path) as tmp, open(tmp, "w") as fh:
    ...     _ = fh.write("data")
    >>> open(path).read()
    'data'
    """
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=directory, prefix="." + os.path.basename(path) + ".", suffix=suffix + ".new")
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, _file_mode() if mode is None else mode)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _file_mode():
    """0666 minus the process umask (what ``open(path, "w")`` would give), not mkstemp's 0600."""
    mask = os.umask(0)
    os.umask(mask)
    return (stat.S_IRUSR | stat.S_IWUSR | stat.S_IRGRP | stat.S_IWGRP | stat.S_IROTH | stat.S_IWOTH) & ~mask


def atomic_write(path, data, mode=None):
    """Write ``data`` (str or bytes) to ``path`` atomically (file ``mode``: default 0666 & ~umask)."""
    how = "wb" if isinstance(data, (bytes, bytearray)) else "w"
    with atomic_output(path, mode=mode) as tmp, open(tmp, how) as fh:
        fh.write(data)
