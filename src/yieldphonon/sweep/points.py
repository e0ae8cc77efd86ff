"""One point of a sweep, as a pure task: a model spec and changes in, a small dict of values out.

:func:`evaluate_batch` is what runs on a worker. It builds each model exactly as
``base.with_(**changes)`` would (so the values are the single-model calls' own floats),
calls the quantity's function and keeps the variables of :mod:`.variables`. A point that
raises (any exception: a :class:`~yieldphonon.errors.YieldphononError`, or a bug) becomes
``{"error": "Type: message"}``; the batch always returns.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from yieldphonon.errors import ParameterError

__all__ = ["evaluate_batch", "evaluate", "point_model", "OPTIONS", "BASIS_OPTIONS", "check_options", "QUANTITY_HELP",
           "basis_spec", "BASIS_KEY"]

OPTIONS: dict[str, dict[str, Any]] = {"stability": {"path": "full"}, "continuum": {"rtol": 1e-12},
                                     "lattice": {"cells": 6},
                                     "vdos_exponent": {"cells": None, "dgamma": 1e-8, "method": "histogram", "bins": 200}}
"""Quantity -> its options and their defaults."""
BASIS_OPTIONS: dict[str, dict[str, Any]] = {"stability": {"cells": 6}, "lattice": {"cells": 6}}
"""Quantity -> its options and their defaults for a crystal with a basis (``cells``: the periodic N^d crystal)."""
BASIS_KEY = "_basis"
"""The key of a spec that builds a :class:`~yieldphonon.model.BasisModel` (:func:`basis_spec`)."""
QUANTITY_HELP = {
    "stability": "yp.stability: the three criteria, the first dynamical instability (gamma_c) and the first to fail",
    "continuum": "yp.continuum_yield(model, rtol=): gamma_c, u_c, theta_c, error bound",
    "lattice": "yp.lattice_yield(model, cells): the periodic crystal's gamma_c and a soft k",
    "vdos_exponent": "yp.vdos at gamma_c - s dgamma (cells, method, bins): the low-omega exponent",
}


def _check_basis_options(quantity, options, dim) -> dict:
    if quantity not in BASIS_OPTIONS:
        raise ParameterError("quantity", f"{quantity!r} is for Bravais lattices; a crystal with a basis takes "
                                         f"{' or '.join(BASIS_OPTIONS)} (the relaxed long-wave gamma_c and u_c are "
                                         "gamma_long_wave and u_c of stability)")
    allowed = BASIS_OPTIONS[quantity]
    bad = [k for k in options if k not in allowed]
    if bad:
        raise ParameterError(bad[0], f"is not an option of the quantity {quantity!r} for a crystal with a basis; it "
                                     f"takes {', '.join(allowed)}")
    out = {**allowed, **options}
    c = out["cells"]
    vals = c.tolist() if isinstance(c, np.ndarray) else c
    if not isinstance(vals, (list, tuple)):
        vals = [vals] * dim
    if (len(vals) != dim or
            any(isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) or not 1 <= v <= 64
                for v in vals)):
        raise ParameterError("cells", f"a crystal with a basis takes N (an integer in [1, 64]) or {dim} such integers "
                                      f"(cells along each primitive vector), got {c!r:.80}")
    out["cells"] = int(vals[0]) if isinstance(c, (int, np.integer)) else [int(v) for v in vals]
    return out


def check_options(quantity, options, dim, basis=False) -> dict:
    """The options of ``quantity`` with defaults filled in, checked (ParameterError naming the option); ``basis``:
    for a crystal with a basis (:data:`BASIS_OPTIONS`)."""
    from yieldphonon.sweep.variables import QUANTITIES

    if basis:
        return _check_basis_options(quantity, options, dim)
    if quantity not in QUANTITIES:
        raise ParameterError("quantity", f"must be one of {', '.join(QUANTITIES)}, got {quantity!r:.80}")
    allowed = OPTIONS[quantity]
    bad = [k for k in options if k not in allowed]
    if bad:
        extra = f"; {quantity} takes {', '.join(allowed)}" if allowed else f"; {quantity} takes none"
        raise ParameterError(bad[0], f"is not an option of the quantity {quantity!r}{extra}")
    out = {**allowed, **options}
    if "path" in out:
        from yieldphonon.numeric.stability import PATHS

        if out["path"] not in PATHS:
            raise ParameterError("path", f"must be one of {', '.join(PATHS)}, got {out['path']!r:.80}")
    if "rtol" in out:
        r = out["rtol"]
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not (math.isfinite(r) and 0 < r < 1):
            raise ParameterError("rtol", f"must be a number in (0, 1), got {r!r:.80}")
        out["rtol"] = float(r)
    if out.get("cells") is not None:
        from yieldphonon.numeric.lattice import parse_cells

        parse_cells(out["cells"], dim)
        if isinstance(out["cells"], np.ndarray):
            out["cells"] = out["cells"].tolist()
    if "dgamma" in out:
        d = out["dgamma"]
        if isinstance(d, bool) or not isinstance(d, (int, float)) or not (math.isfinite(d) and 0 < d < 1):
            raise ParameterError("dgamma", f"must be a number in (0, 1), got {d!r:.80}")
        out["dgamma"] = float(d)
    if "method" in out:
        from yieldphonon.numeric.vdos import METHODS

        if out["method"] not in METHODS[dim]:
            raise ParameterError("method", f"must be one of {', '.join(METHODS[dim])} in {dim}D, got "
                                           f"{out['method']!r:.80}")
    if "bins" in out:
        b = out["bins"]
        if isinstance(b, bool) or not isinstance(b, (int, np.integer)) or not 2 <= b <= 10**6:
            raise ParameterError("bins", f"must be an integer in [2, 1e6], got {b!r:.80}")
        out["bins"] = int(b)
    return out


def basis_spec(model) -> dict:
    """The spec of a :class:`~yieldphonon.model.BasisModel` as a task carries it: its lattice by name.

    A built-in basis lattice (``hcp``, ``square-ab``, ``triangular-ab``) or a 1-site basis of a
    built-in Bravais lattice travels as its name; a custom :class:`~yieldphonon.model.BasisLattice`
    is refused (ParameterError naming ``model``).
    """
    from yieldphonon.model.basis import BASIS_LATTICES, get_basis_lattice
    from yieldphonon.model.lattices import LATTICES

    lat = model.lattice
    name = lat.name
    if not (isinstance(name, str) and (name in BASIS_LATTICES or name in LATTICES)
            and get_basis_lattice(name).key == lat.key):
        raise ParameterError("model", f"a sweep carries a crystal with a basis to its workers by name: the built-in "
                                      f"{', '.join(BASIS_LATTICES)}; the custom basis lattice {name!r:.60} is not "
                                      "one (sweep a loop of basis_stability calls instead)")
    return {**model.spec(), "lattice": name, BASIS_KEY: True}


def point_model(spec, changes):
    """The model ``Model(**spec).with_(**changes)`` (``BasisModel`` for a :func:`basis_spec`): ``h`` / ``spacing``
    set to None are left to the model's rules."""
    kw = {**spec, **changes}
    for k in ("h", "spacing"):
        if kw.get(k) is None:
            kw.pop(k, None)
    if kw.pop(BASIS_KEY, False):
        from yieldphonon.model.basis_model import BasisModel

        return BasisModel(**kw)
    from yieldphonon.model import Model

    return Model(**kw)


def _g(c):
    return math.nan if c.gamma is None else float(c.gamma)


def _vec(v, n):
    out = np.full(n, np.nan)
    if v is not None:
        a = np.asarray(v, dtype=float).reshape(-1)[:n]
        out[: a.size] = a
    return out


def _stability(model, n, path="full"):
    from yieldphonon.numeric.stability import stability

    r = stability(model, path=path)
    lw = r.long_wave
    return {"gamma_c": math.nan if r.gamma_c is None else float(r.gamma_c), "gamma_long_wave": _g(r.long_wave),
            "gamma_finite_k": _g(r.finite_k), "gamma_born": _g(r.born), "first": r.first or "",
            "instability": r.instability or "", "simultaneous": ",".join(r.simultaneous),
            "stable_at_rest": bool(r.stable_at_rest), "u_c": _vec(lw.soft_direction, n),
            "k_soft": _vec(r.finite_k.k, n),
            "relative_error": math.nan if lw.relative_error is None else float(lw.relative_error)}


def _continuum(model, n, rtol):
    from yieldphonon.numeric.yielding import continuum_yield

    c = continuum_yield(model, rtol=rtol)
    return {"gamma_c": float(c.gamma_c), "u_c": _vec(c.u_c, n),
            "theta_c": math.nan if c.theta_c is None else float(c.theta_c), "relative_error": float(c.error)}


def _lattice(model, n, cells):
    from yieldphonon.numeric.lattice import lattice_yield

    ly = lattice_yield(model, cells)
    return {"gamma_c": float(ly.gamma_c), "k_soft": _vec(ly.k_soft[0] if len(ly.k_soft) else None, n),
            "n_soft": int(len(ly.k_soft))}


def _vdos_exponent(model, n, cells, dgamma, method, bins):
    from yieldphonon.numeric.strain import resolve_strain
    from yieldphonon.numeric.vdos import vdos

    st = resolve_strain(model, dgamma=dgamma)
    v = vdos(model, st.gamma, cells=cells, method=method, bins=bins, threads=1)  # the workers are the parallelism
    p = v.low_omega_exponent
    return {"low_omega_exponent": math.nan if p is None else float(p), "gamma": float(st.gamma),
            "negative_modes": int(v.negative_modes)}


_FUNCTIONS: dict[str, Callable[..., dict]] = {"stability": _stability, "continuum": _continuum, "lattice": _lattice,
                                              "vdos_exponent": _vdos_exponent}


def _basis_stability(model, n, cells):
    from yieldphonon.numeric.basis.criteria import basis_stability

    r = basis_stability(model, N=cells)
    return {"gamma_c": math.nan if r.gamma_c is None else float(r.gamma_c), "gamma_long_wave": _g(r.long_wave),
            "gamma_long_wave_unrelaxed": _g(r.long_wave_unrelaxed), "gamma_optical": _g(r.optical),
            "gamma_finite_k": _g(r.finite_k), "gamma_born": _g(r.born), "gamma_lattice": _g(r.lattice),
            "first": r.first or "", "instability": r.instability or "", "simultaneous": ",".join(r.simultaneous),
            "stable_at_rest": bool(r.stable_at_rest), "u_c": _vec(r.long_wave.soft_direction, n),
            "k_soft": _vec(r.finite_k.k, n)}


def _basis_lattice(model, n, cells):
    from yieldphonon.numeric.basis.criteria import basis_stability

    lat = basis_stability(model, N=cells).lattice  # as `yieldphonon yield --lattice hcp --N N` computes it
    return {"gamma_c": _g(lat), "k_soft": _vec(lat.k_soft[0] if len(lat.k_soft) else None, n),
            "n_soft": int(len(lat.k_soft))}


_BASIS_FUNCTIONS: dict[str, Callable[..., dict]] = {"stability": _basis_stability, "lattice": _basis_lattice}


def evaluate(spec, changes, quantity, options, n_xyz) -> dict:
    """The values of one point (``error`` set, the rest missing, where it failed), with its ``seconds``."""
    t0 = time.perf_counter()
    try:
        table = _BASIS_FUNCTIONS if spec.get(BASIS_KEY) else _FUNCTIONS
        values = table[quantity](point_model(spec, changes), n_xyz, **options)
        values["error"] = ""
    except Exception as exc:  # every failure is data: the sweep goes on
        values = {"error": error_text(exc)}
    values["seconds"] = time.perf_counter() - t0
    return values


def error_text(exc) -> str:
    """``"Type: message"`` of an exception, on one line, at most 2000 characters."""
    msg = " ".join(str(exc).split())
    text = f"{type(exc).__name__}: {msg}" if msg else type(exc).__name__
    return text[:2000]


_MODULES = {"stability": ("yieldphonon.numeric.stability", "yieldphonon.numeric.yielding"),
            "continuum": ("yieldphonon.numeric.yielding",), "lattice": ("yieldphonon.numeric.lattice",),
            "vdos_exponent": ("yieldphonon.numeric.strain", "yieldphonon.numeric.vdos")}


def warm(quantity, basis=False):
    """Import what ``quantity`` needs (once per worker process), so that a point's ``seconds`` is its own."""
    import importlib

    mods = ("yieldphonon.model.basis_model", "yieldphonon.numeric.basis.criteria") if basis else _MODULES[quantity]
    for mod in ("yieldphonon.model", *mods, "scipy.optimize"):
        importlib.import_module(mod)


def evaluate_batch(spec, quantity, options, n_xyz, points) -> list:
    """[(flat index, values)] of ``points`` = [(flat index, changes)] (the task a worker runs)."""
    warm(quantity, bool(spec.get(BASIS_KEY)))
    return [(flat, evaluate(spec, changes, quantity, options, n_xyz)) for flat, changes in points]
