"""Immutable values of the model layer: the arrays a model hands out cannot be changed in place.

A :class:`~yieldphonon.model.Model` is a value (equality, hash, the caches of every criterion), so nothing
reachable from it may change: its attributes refuse assignment and its arrays are read-only.
"""

from __future__ import annotations

import numpy as np

__all__ = ["read_only", "key_hash"]


def read_only(a: np.ndarray) -> np.ndarray:
    """``a`` with its WRITEABLE flag cleared (in place; returned for chaining)."""
    a.flags.writeable = False
    return a


def key_hash(obj) -> int:
    """hash(obj.key), computed once per object (a lattice, orientation or loading is shared by the models built
    on it, and its exact key, expression trees of Fractions, hashes slowly: ~40 us of every new model)."""
    d = obj.__dict__
    h = d.get("_key_hash")
    if h is None:
        h = d["_key_hash"] = hash(obj.key)
    return h
