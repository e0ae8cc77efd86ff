"""Lazy attributes of a package (PEP 562): names imported from their modules on first use."""

from __future__ import annotations

import importlib


def lazy(package: str, exports: dict, namespace: dict):
    """(__getattr__, __dir__) for ``package`` with ``exports`` {name: "module" or "module:attribute"}.

    A module path without a dot is taken relative to ``package``.
    """

    def __getattr__(name):
        target = exports.get(name)
        if target is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        mod, _, attr = target.partition(":")
        if "." not in mod:
            mod = f"{package}.{mod}"
        value = getattr(importlib.import_module(mod), attr or name)
        namespace[name] = value
        return value

    def __dir__():
        return sorted(set(namespace) | set(exports))

    return __getattr__, __dir__
