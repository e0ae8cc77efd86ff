"""Input checks shared by the numeric functions (one-line ParameterErrors)."""

from __future__ import annotations

import numpy as np

from yieldphonon.errors import ParameterError, check_finite, check_h
from yieldphonon.numeric.kernels import load


def resolve(potential, h):
    """(kernel module, h) after validating ``h`` for ``potential``.

    Contact potentials need 0 < h < 1; potentials with a default spacing (WCA)
    take h = 1 - a/d from it when ``h`` is None; every bond of the unsheared
    lattice must interact (spacing below the cutoff).
    """
    mod = load(potential)
    if h is None:
        if mod.DEFAULT_H is None:
            raise ParameterError("h", "is required for this potential (0 < h < 1)")
        h = mod.DEFAULT_H
    check_finite("h", h)
    if mod.IS_CONTACT:
        check_h(h)
    else:
        a = 1 - np.asarray(h, dtype=float)
        if np.any(a <= 0) or np.any(a >= mod.CUTOFF):
            raise ParameterError(
                "h", f"spacing a = 1 - h must be in (0, {mod.CUTOFF:.6g}) (no contact beyond the cutoff), got h = {h!r}"
            )
    return mod, h


def check_contacts(mod, gamma, h):
    """Raise if no bond interacts at (gamma, h) (total contact loss)."""
    gaps = np.array(mod.gaps(gamma, h))
    if np.any(np.all(gaps <= 0, axis=0)):
        raise ParameterError("gamma", f"no bond is in contact at gamma = {gamma!r}, h = {h!r} (total contact loss)")


def check_gamma(gamma, name="gamma"):
    """A finite shear strain."""
    return check_finite(name, gamma)
