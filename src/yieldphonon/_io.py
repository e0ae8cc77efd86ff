"""Atomic output files: write to a temporary name in the target directory, then rename.

A reader (or a crashed run) never sees a half-written file, and a failed write
leaves nothing at the target path. Standard library only.

Results are never lost to a failing write (:func:`deliver`): the files of one
output are written beside the target and renamed; if that fails after the
work (a directory that vanished, a full disk, a path the up-front check could
not see through, such as ``/proc`` as root), all of them go to a fallback
directory under the cache (``<cache>/unsaved/``, else the system's temporary
directory) and :class:`OutputError` says where.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
import time

from yieldphonon.errors import ParameterError

__all__ = ["check_writable", "atomic_output", "atomic_write", "deliver", "OutputError", "fallback_dir", "shown"]


def shown(path) -> str:
    """``path`` for a one-line message: as is if printable, else quoted with escapes (a name may hold a newline)."""
    text = os.fspath(path)
    text = text.decode("utf-8", "backslashreplace") if isinstance(text, bytes) else text
    return text if text.isprintable() else repr(text)


class OutputError(ParameterError):
    """An output could not be written where asked; ``saved_to`` lists where its files went instead.

    A :class:`~yieldphonon.errors.ParameterError` (exit code 2 on the command
    line, the flag named). ``saved_to`` is empty if even the fallback failed;
    ``result`` may carry the result object itself (e.g. a DEM run's).
    """

    def __init__(self, name, message, saved_to=(), result=None):
        super().__init__(name, message)
        self.saved_to = list(saved_to)
        self.result = result

    def renamed(self, name):
        new = OutputError(name, self.message, self.saved_to, self.result)
        return new


_TMP_EXTRA = 40
"""Room the temporary names of :func:`atomic_output` (and a ``.json`` sidecar) need beyond the file name."""


def check_writable(path, name="--out", directory=False):
    """Raise ParameterError(name) unless ``path`` (a file, or a directory) can be written.

    For a file, its directory must exist and be writable; for ``directory=True``,
    the directory itself may not exist yet but its parent must be writable.
    """
    try:
        path = os.path.abspath(os.fspath(path))
        if "\0" in path:
            raise ValueError("embedded null byte")
    except (TypeError, ValueError) as exc:
        raise ParameterError(name, f"is not a usable path ({exc}): {path!r}") from None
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
    if not directory:
        try:
            name_max = os.pathconf(probe, "PC_NAME_MAX")
        except (OSError, ValueError, AttributeError):
            name_max = 255
        if len(os.path.basename(path).encode("utf-8", "surrogateescape")) + _TMP_EXTRA > name_max:
            raise ParameterError(name, f"the file name is too long (at most {name_max - _TMP_EXTRA} bytes here): "
                                       f"{os.path.basename(path)[:40]!r}...")
    # os.access says yes to root everywhere (/proc, /sys, read-only mounts): create a file there to know
    try:
        fd, tmp = tempfile.mkstemp(dir=probe, prefix=".yieldphonon-probe-")
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        raise ParameterError(name, f"cannot create a file in {probe!r}: {exc.strerror or exc}") from None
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


def fallback_dir() -> str:
    """A fresh directory for outputs that could not be written where asked: ``<cache>/unsaved/<time>-<pid>``.

    The system's temporary directory is used when the cache cannot be written.
    """
    stamp = time.strftime("%Y%m%d-%H%M%S") + f"-{os.getpid()}"
    try:
        from yieldphonon._cache import writable_cache_dir

        base = writable_cache_dir("unsaved")
    except Exception:  # noqa: BLE001 - any trouble with the cache: use the temporary directory
        base = None
    for root in ([str(base)] if base is not None else []) + [tempfile.gettempdir()]:
        try:
            return tempfile.mkdtemp(prefix=stamp + "-", dir=root)
        except OSError:
            continue
    raise OSError("no writable fallback directory (cache and temporary directory)")


def deliver(path, writers, name="--out", result=None):
    """Write one output, its files ``path + suffix`` for each ``(suffix, write)`` in ``writers``, atomically.

    ``write(tmp)`` writes one file at the temporary path ``tmp``. All files are
    written beside the target and renamed into place; if any of that fails
    with an OSError, the ones already renamed are removed again (an output is
    all its files or none) and every file is written to :func:`fallback_dir`.

    Returns
    -------
    list of str
        The paths written (at the target).

    Raises
    ------
    OutputError
        Named ``name``: the target could not be written; the message and
        ``saved_to`` say where the files went (``result`` is attached).
    """
    path = os.fspath(path)
    done = []
    try:
        for suffix, write in writers:
            with atomic_output(path + suffix, suffix=os.path.splitext(path + suffix)[1]) as tmp:
                write(tmp)
            done.append(path + suffix)
        return done
    except OSError as exc:
        why = f"{exc.strerror or exc}" + (f": {shown(exc.filename)}" if getattr(exc, "filename", None) else "")
        for p in done:
            with contextlib.suppress(OSError):
                os.unlink(p)
    try:
        where = fallback_dir()
        saved = []
        base = os.path.basename(path) or "output"
        if len(base.encode("utf-8", "surrogateescape")) > 200:  # the fallback keeps a name it can write
            base = base[:100]
        for suffix, write in writers:
            target = os.path.join(where, base + suffix)
            with atomic_output(target, suffix=os.path.splitext(target)[1]) as tmp:
                write(tmp)
            saved.append(target)
    except OSError as exc2:
        raise OutputError(name, f"cannot write {shown(path)} ({why}), nor a copy in a fallback directory "
                                f"({exc2.strerror or exc2}): the output is lost", (), result) from None
    files = shown(saved[0]) + (f" (and {', '.join(shown(os.path.basename(p)) for p in saved[1:])} beside it)"
                               if saved[1:] else "")
    raise OutputError(name, f"cannot write {shown(path)} ({why}); the result was saved to {files} instead", saved,
                      result)
