"""The pair kernels of a potential: generated modules, loaded without SymPy.

Built-in potentials have committed modules ``yieldphonon/numeric/_generated/pair_<kernel>.py``
(NumPy) and ``pair_<kernel>_mp.py`` (mpmath, the 50-digit reference path),
written by ``yieldphonon codegen``. A user potential's modules are compiled,
the first time a model uses it (:data:`COMPILER`, SymPy), into the per-user
cache under a key made of its definition and the generator version; loading
them afterwards needs no SymPy. Each module defines ``pair(xi, *params)``
returning (phi, dphi/dr, d2phi/dr2, d3phi/dr3) of the gap xi = r_c - r
(zero for xi <= 0), units d = kappa = 1, and the NumPy one ``pair_stiffness(xi, *params)``, its
(dphi/dr, d2phi/dr2) alone.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from dataclasses import dataclass
from functools import lru_cache

from yieldphonon.errors import ParameterError

__all__ = ["PairKernel", "pair_kernel", "register", "user_module_name", "GENERATOR_VERSION", "BUILTIN_KERNELS"]

GENERATOR_VERSION = 4
"""Bumped whenever the generated code changes meaning (keys the user-kernel cache)."""
BUILTIN_KERNELS = ("hertz", "hooke", "wca", "powerlaw", "lj")

_REGISTRY: dict = {}


@dataclass(frozen=True)
class PairKernel:
    """The kernels of one potential with its runtime parameters bound.

    Attributes
    ----------
    module, module_mp : module
        Generated NumPy and mpmath modules.
    params : tuple of float
    """

    name: str
    module: object
    module_mp: object
    params: tuple
    exact_params: tuple

    def pair(self, xi):
        """(phi, dphi, ddphi, dddphi) at gaps ``xi`` (array), zero where xi <= 0."""
        return self.module.pair(xi, *self.params)

    def stiffness(self, xi):
        """(dphi, ddphi) at gaps ``xi`` (array): what the blocks K need (:func:`pair` without phi and dddphi)."""
        return self.module.pair_stiffness(xi, *self.params)

    def pair_mp(self, xi):
        """The same at one mpmath gap ``xi`` (parameters as exact mpf at the working precision)."""
        import mpmath as mp

        return self.module_mp.pair(xi, *(mp.mpf(p.numerator) / p.denominator for p in self.exact_params))


def user_module_name(potential) -> str:
    """The cache key (module name) of a user potential's kernels."""
    import hashlib

    import yieldphonon

    raw = f"{GENERATOR_VERSION}|{yieldphonon.__version__}|{potential.definition()}"
    return f"yp_{potential.name}_{hashlib.sha256(raw.encode()).hexdigest()[:20]}"


def register(potential, module, module_mp):
    """Record compiled user kernels for this process (called by the code generator)."""
    _REGISTRY[user_module_name(potential)] = (module, module_mp)


def _load_cached(potential):
    """The user kernels from the cache directory, if present, trusted and intact (no SymPy)."""
    from yieldphonon._cache import cache_dir, trusted_file
    from yieldphonon._header import verify

    key = user_module_name(potential)
    mods = []
    for suffix in ("", "_mp"):
        path = cache_dir() / "kernels" / f"{key}{suffix}.py"
        if not trusted_file(path):
            return None
        text = path.read_text()
        if not verify(text, expected_key=key + suffix):
            return None
        name = f"yieldphonon_user_kernels.{key}{suffix}"
        if name in sys.modules:
            mods.append(sys.modules[name])
            continue
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        sys.modules[name] = mod
        mods.append(mod)
    return tuple(mods)


class _OnFirstUse:
    """A module imported when first used (the mpmath twins: ``import mpmath`` is ~50 ms a float64 run never needs)."""

    def __init__(self, name):
        self._name = name

    def __getattr__(self, attr):
        mod = importlib.import_module(self._name)
        self.__dict__.update(vars(mod))
        return getattr(mod, attr)


@lru_cache(maxsize=None)
def _builtin(kernel):
    return (importlib.import_module(f"yieldphonon.numeric._generated.pair_{kernel}"),
            _OnFirstUse(f"yieldphonon.numeric._generated.pair_{kernel}_mp"))


COMPILER = "yieldphonon.codegen.user:compile_potential"
"""Where a user potential's kernels are made, the first time it is used and not in the cache: looked up by name
(the model layer is data and imports no code generator; this is the one place it asks for one). It needs SymPy,
once per potential; afterwards the kernels load from the per-user cache without it."""


def _compile(potential):
    mod, _, fn = COMPILER.partition(":")
    return getattr(importlib.import_module(mod), fn)(potential)


def pair_kernel(potential) -> PairKernel:
    """The :class:`PairKernel` of ``potential`` (built-in, registered, cached, or compiled now).

    Raises
    ------
    ParameterError
        A user potential whose kernels cannot be made (the code generator refuses it).
    """
    from fractions import Fraction

    if potential.kernel in BUILTIN_KERNELS:
        mod, mod_mp = _builtin(potential.kernel)
    else:
        key = user_module_name(potential)
        found = _REGISTRY.get(key) or _load_cached(potential)
        if found is None:
            found = _compile(potential)  # registers them for this process and caches them
        _REGISTRY[key] = found
        mod, mod_mp = found
    params = potential.params
    return PairKernel(name=potential.name, module=mod, module_mp=mod_mp, params=tuple(float(v) for _, v in params),
                      exact_params=tuple(Fraction(v) for _, v in params))
