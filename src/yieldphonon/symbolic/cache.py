"""An on-disk cache of derived series (pickled SymPy objects).

Keyed by potential (its source hash), order and package version. Entries are
written atomically (temporary file, then ``os.replace``); a corrupt, stale or
unreadable entry is rebuilt, never trusted. The directory is
``$YIELDPHONON_CACHE`` or ``~/.cache/yieldphonon``.
"""

from __future__ import annotations

import hashlib
import os
import pickle
from functools import lru_cache
from pathlib import Path

import sympy as sp

import yieldphonon
from yieldphonon._io import atomic_write
from yieldphonon.symbolic.potential import get_potential

_FORMAT = 2


def cache_dir() -> Path:
    """The cache directory (created on demand)."""
    base = os.environ.get("YIELDPHONON_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "yieldphonon")
    return Path(base)


def _key(potential, order) -> str:
    pot = get_potential(potential)
    raw = f"{_FORMAT}|{yieldphonon.__version__}|{sp.__version__}|{pot.source_hash()}|{order}"
    return hashlib.sha256(raw.encode()).hexdigest()[:32]


def atomic_write_bytes(path: Path, data: bytes):
    """Write ``data`` to ``path`` atomically (see :mod:`yieldphonon._io`)."""
    atomic_write(path, data)


def _load(path: Path, key: str):
    try:
        with open(path, "rb") as f:
            payload = pickle.load(f)
        if not isinstance(payload, dict) or payload.get("key") != key:
            return None
        return payload["value"]
    except Exception:  # corrupt or unreadable: rebuild
        return None


def cached_yield_series_uncached_memo(potential, order):
    """Load or derive (and store) :func:`~yieldphonon.symbolic.yielding.yield_series`."""
    from yieldphonon.symbolic.yielding import yield_series

    key = _key(potential, order)
    path = cache_dir() / f"series-{key}.pkl"
    value = _load(path, key)
    if value is not None:
        return value
    value = yield_series(potential, order)
    try:
        atomic_write_bytes(path, pickle.dumps({"key": key, "value": value}))
    except OSError:
        pass  # a read-only cache is not an error
    return value


@lru_cache(maxsize=32)
def _memo(name, order):
    return cached_yield_series_uncached_memo(name, order)


def cached_yield_series(potential="hertz", order: int = 2):
    """The yield series from memory, disk cache, or a fresh derivation."""
    pot = get_potential(potential)
    return _memo(pot.name if isinstance(potential, str) else pot, order)
