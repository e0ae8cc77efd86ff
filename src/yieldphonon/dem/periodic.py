"""Periodic boxes: wrapping positions into the box (shared by the cell, the pair search and the engines)."""

from __future__ import annotations

import numpy as np

__all__ = ["wrap"]


def wrap(pos, H) -> np.ndarray:
    """Wrap positions (n, dim) into the box with edge rows ``H``: fractional coordinates in [0, 1)."""
    frac = np.linalg.solve(H.T, pos.T).T
    frac -= np.floor(frac)
    frac[frac >= 1.0] = 0.0
    return frac @ H
