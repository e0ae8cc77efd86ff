"""Kernels of user potentials: compiled on request, cached per user, loaded later without SymPy.

:func:`compile_potential` prints the pair kernels of a potential (parsed from
safe text, so the generated code contains only arithmetic of our own
printing), writes them into ``<cache>/kernels/<key>.py`` (mode 0600, atomic)
under a key of the definition, generator and package version, and registers
them for this process. A cache that cannot be written is a warning: the
modules are then built in memory. On later runs
:func:`yieldphonon.model.kernels.pair_kernel` finds them by key, checks that
the file is the user's own, not writable by others, and intact (body hash),
and imports it; anything else is regenerated, never trusted.
"""

from __future__ import annotations

import sys
import types

from yieldphonon.errors import ParameterError
from yieldphonon._cache import writable_cache_dir
from yieldphonon._io import atomic_write
from yieldphonon.model.kernels import register, user_module_name

__all__ = ["compile_potential"]


def _module_from_text(name, text):
    mod = types.ModuleType(name)
    mod.__file__ = f"<{name}>"
    exec(compile(text, mod.__file__, "exec"), mod.__dict__)  # noqa: S102 - text printed by our generator
    sys.modules[name] = mod
    return mod


def compile_potential(potential):
    """Generate, cache and register the pair kernels of a user ``potential``; returns (module, module_mp).

    Needs SymPy. Built-in potentials need no compilation (their modules are committed).
    """
    from yieldphonon.codegen.targets import pair_modules
    from yieldphonon.model.kernels import _load_cached

    found = _load_cached(potential)
    if found is not None:
        register(potential, *found)
        return found
    key = user_module_name(potential)
    try:
        texts = pair_modules("user", potential, key=key)
    except ParameterError:
        raise
    except Exception as exc:  # noqa: BLE001 - user text at the boundary: refused by name, never a traceback
        first = (str(exc).splitlines() or [""])[0][:160]
        raise ParameterError("energy", f"the kernels of {potential.name} cannot be generated from its energy "
                                       f"({type(exc).__name__}: {first})") from None
    directory = writable_cache_dir("kernels")
    mods = []
    for fname, text in texts:
        stem = fname[:-3]
        if directory is not None:
            try:
                atomic_write(directory / fname, text, mode=0o600)
            except OSError:
                directory = None
        mods.append(_module_from_text(f"yieldphonon_user_kernels.{stem}", text))
    register(potential, mods[0], mods[1])
    return mods[0], mods[1]
