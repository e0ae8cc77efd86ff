"""Kernels of user-defined potentials: generated on first use into a cache.

The cache (``$YIELDPHONON_CACHE/kernels`` or ``~/.cache/yieldphonon/kernels``)
is keyed by the potential's source hash; writes are atomic and a corrupt or
stale file is regenerated, never trusted.
"""

from __future__ import annotations

import importlib.util
import sys

from yieldphonon.codegen.generator import read_header
from yieldphonon.codegen.kernels import source_hash
from yieldphonon.codegen.targets import potential_modules
from yieldphonon.symbolic.cache import atomic_write_bytes, cache_dir
from yieldphonon.symbolic.potential import get_potential


def _import(path, modname):
    spec = importlib.util.spec_from_file_location(modname, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    sys.modules[modname] = mod
    return mod


def ensure_user_module(potential, backend="numpy"):
    """The kernel module of ``potential`` (a Potential or a name such as ``powerlaw:2``)."""
    pot = get_potential(potential)
    src = source_hash(pot)
    suffix = "" if backend == "numpy" else "_mp"
    directory = cache_dir() / "kernels"
    path = directory / f"{pot.name}_{src[:16]}{suffix}.py"
    modname = f"yieldphonon_user_kernels.{pot.name}_{src[:16]}{suffix}"
    if modname in sys.modules:
        return sys.modules[modname]
    if path.exists():
        try:
            rec_src, rec_body, body = read_header(path.read_text())
            if rec_src == src and rec_body == body:
                return _import(path, modname)
        except Exception:  # corrupt: regenerate below
            pass
    texts = dict(potential_modules(pot))
    for fname, text in texts.items():
        atomic_write_bytes(directory / f"{pot.name}_{src[:16]}{'_mp' if fname.endswith('_mp.py') else ''}.py", text.encode())
    return _import(path, modname)
