"""Access to the generated kernel modules (never imports SymPy for built-ins).

``load("hertz")`` returns :mod:`yieldphonon.numeric._generated.hertz`; a
``powerlaw:ALPHA`` name or a :class:`~yieldphonon.symbolic.potential.Potential`
is generated on first use (that path needs SymPy) and cached per user.
"""

from __future__ import annotations

import importlib
from functools import lru_cache

from yieldphonon.errors import ParameterError

BUILTIN = ("hertz", "wca", "hooke")


@lru_cache(maxsize=None)
def _builtin(name, backend):
    suffix = "" if backend == "numpy" else "_mp"
    return importlib.import_module(f"yieldphonon.numeric._generated.{name}{suffix}")


def load(potential="hertz", backend="numpy"):
    """The generated module of ``potential`` (``backend`` "numpy" or "mpmath")."""
    if backend not in ("numpy", "mpmath"):
        raise ParameterError("backend", f"must be 'numpy' or 'mpmath', got {backend!r}")
    if isinstance(potential, str):
        if potential in BUILTIN:
            return _builtin(potential, backend)
        if not potential.startswith("powerlaw:"):
            raise ParameterError("potential", f"unknown potential {potential!r}; valid: {', '.join(BUILTIN)}, powerlaw:ALPHA")
    from yieldphonon.codegen.user import ensure_user_module  # needs SymPy

    return ensure_user_module(potential, backend)


def eig2x2():
    """The potential-independent 2x2 eigen-pair kernels."""
    return importlib.import_module("yieldphonon.numeric._generated.eig2x2")
