"""INFO log lines for the calls a user waits for: what ran and how long it took, for anything over a second.

Logger ``yieldphonon.timing`` (a child of ``yieldphonon``): silent by default in Python (no handler, and the
root logger's WARNING level), shown by ``logging.basicConfig(level=logging.INFO)`` or the command line's ``-v``.
"""

from __future__ import annotations

import functools
import logging
import time

__all__ = ["logged", "SLOW_SECONDS"]

log = logging.getLogger("yieldphonon.timing")
SLOW_SECONDS = 1.0
"""A call that takes longer logs one INFO line."""


def _what(name, args):
    model = args[0] if args else None
    label = getattr(model, "label", None)
    return f"{name}({label})" if isinstance(label, str) else name


def logged(fn):
    """Decorate a public entry point: one INFO line ``name(model label): 1.23 s`` when it takes over
    :data:`SLOW_SECONDS` (a failing call too, with what it raised)."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            out = fn(*args, **kwargs)
        except BaseException as exc:
            dt = time.perf_counter() - t0
            if dt > SLOW_SECONDS:
                log.info("%s: %.3g s, then %s", _what(fn.__name__, args), dt, type(exc).__name__)
            raise
        dt = time.perf_counter() - t0
        if dt > SLOW_SECONDS:
            log.info("%s: %.3g s", _what(fn.__name__, args), dt)
        return out

    return wrapper
