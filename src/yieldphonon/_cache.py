"""The per-user cache directory (derived series, compiled user kernels).

``$YIELDPHONON_CACHE`` if set, else the platform's user cache directory
(:func:`platformdirs.user_cache_dir`, e.g. ``~/.cache/yieldphonon`` on Linux).
An unwritable cache is not an error: callers fall back to memory with a
warning (:func:`writable_cache_dir`).
"""

from __future__ import annotations

import logging
import os
from pathlib import Path

log = logging.getLogger("yieldphonon")
_WARNED: set = set()


def cache_dir() -> Path:
    """The cache directory (not created)."""
    env = os.environ.get("YIELDPHONON_CACHE")
    if env:
        return Path(env)
    import platformdirs

    return Path(platformdirs.user_cache_dir("yieldphonon", appauthor=False))


def writable_cache_dir(sub: str) -> Path | None:
    """``cache_dir()/sub``, created; None (with one warning per process) if it cannot be written."""
    path = cache_dir() / sub
    try:
        path.mkdir(parents=True, exist_ok=True)
        if not os.access(path, os.W_OK | os.X_OK):
            raise PermissionError("not writable")
        return path
    except OSError as exc:
        if str(path) not in _WARNED:
            _WARNED.add(str(path))
            log.warning("cache directory %s is not usable (%s); working in memory", path, exc)
        return None


def trusted_file(path: Path) -> bool:
    """True if ``path`` is a regular file owned by this user and not writable by others.

    Generated modules in the cache are imported: one that someone else could
    have written is not trusted (it is regenerated instead).
    """
    try:
        st = os.lstat(path)
    except OSError:
        return False
    import stat as _stat

    if not _stat.S_ISREG(st.st_mode):
        return False
    if hasattr(os, "getuid") and st.st_uid != os.getuid():
        return False
    return not st.st_mode & (_stat.S_IWGRP | _stat.S_IWOTH)
