"""The exact h-series of the yield point as data (no SymPy).

``numeric/_generated/series_<potential>.py`` is written by ``yieldphonon
codegen`` from :func:`yieldphonon.symbolic.yielding.yield_series`; each entry
is ``(p, q, exact coefficient, float)`` for a term c h^(p/q), m = d = kappa = 1.
"""

from __future__ import annotations

import importlib
from functools import lru_cache


@lru_cache(maxsize=None)
def table(potential="hertz"):
    """``{name: [(p, q, exact, value), ...]}`` for ``potential``, or None if it has no series."""
    if not isinstance(potential, str):
        return None
    try:
        return importlib.import_module(f"yieldphonon.numeric._generated.series_{potential}").SERIES
    except ImportError:
        return None


def evaluate(name, h, potential="hertz", terms=None):
    """The truncated series ``name`` at ``h`` (first ``terms`` terms; all by default)."""
    rows = table(potential)[name]
    return sum(c * h ** (p / q) for p, q, _, c in rows[: terms if terms is not None else len(rows)])


def leading(name, potential="hertz"):
    """(coefficient, power) of the first term of ``name``."""
    p, q, _, c = table(potential)[name][0]
    return c, p / q
