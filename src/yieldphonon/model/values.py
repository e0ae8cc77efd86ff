"""Immutable values of the model layer: the arrays a model hands out cannot be changed in place.

A :class:`~yieldphonon.model.Model` is a value (equality, hash, the caches of every criterion), so nothing
reachable from it may change: its attributes refuse assignment and its arrays are read-only.
"""

from __future__ import annotations

import numpy as np

__all__ = ["read_only"]


def read_only(a: np.ndarray) -> np.ndarray:
    """``a`` with its WRITEABLE flag cleared (in place; returned for chaining)."""
    a.flags.writeable = False
    return a
