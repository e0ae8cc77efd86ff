"""An on-disk cache of derived h-series, as data that cannot execute.

Each entry is a JSON file ``<cache>/series/series-<key>.json`` with the exact
coefficients as SymPy's plain-text print (``sstr``), read back through the safe
expression parser (:mod:`yieldphonon.symbolic.expr`: no ``sympify``, no
``eval``, no pickle) and a sha256 checksum of its content. The key covers the
format, the package and SymPy versions, the potential's definition, the order,
the model's bonds and loading sense and the source of the derivation modules.
On load an entry must be a trusted regular file of bounded size (the kernel
cache's rule: no FIFO, device or symlink) and pass a check of *every*
coefficient against an independent mpmath measurement
(:mod:`yieldphonon.symbolic.series_check`, to 1e-30 relative), so a changed
coefficient with a recomputed checksum is caught at any order. A
corrupt, tampered, wrong-typed or stale entry is rebuilt, never trusted; an
unwritable cache directory is a warning, and the series is then kept in memory.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

import sympy as sp

import yieldphonon
from yieldphonon._cache import writable_cache_dir
from yieldphonon.errors import ParameterError
from yieldphonon._io import atomic_write
from yieldphonon.expressions import parse_number
from yieldphonon.symbolic.expr import coefficient
from yieldphonon.symbolic.series import Term

if TYPE_CHECKING:
    from yieldphonon.symbolic.yielding import YieldSeries

log = logging.getLogger("yieldphonon")
FORMAT = 3
_SOURCES = ("yielding.py", "yielding_alpha.py", "series.py", "asymptotics.py", "lattice.py", "contact.py",
            "potential.py", "expr.py", "tidy.py", "dynmat.py", "small_k.py")
_SOURCES_3D = ("series3d.py", "series3d_geometry.py", "series3d_derived.py", "series3d_result.py", "vdos_law.py")
"""The 3D derivation's own modules: in the key of 3D entries only (a 3D change leaves the 2D keys alone)."""


def _hash_files(names):
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for name in names:
        h.update(name.encode())
        h.update((root / name).read_bytes())
    return h.hexdigest()


@lru_cache(maxsize=1)
def _source_hash_3d():
    return _hash_files(_SOURCES_3D)


@lru_cache(maxsize=1)
def _source_hash():
    return _hash_files(_SOURCES)


def _model_key(model):
    return f"{model.lattice.name}|{model.bonds.n.tolist()}|{model.orientation.label}|{model.loading.G_exact}|{model.sense}"


def derivation_key(potential, order, model=None) -> str:
    """The cache key of a series: everything its value depends on."""
    from yieldphonon.symbolic.dynmat import paper_model
    from yieldphonon.symbolic.potential import sym

    pot = sym(potential).model
    model = model or paper_model()
    mk = _model_key(model)
    raw = (f"{FORMAT}|{yieldphonon.__version__}|{sp.__version__}|{pot.definition()}|{order}|{mk}|"
           f"{_source_hash()}" + (f"|{_source_hash_3d()}" if model.dim == 3 else ""))
    return hashlib.sha256(raw.encode()).hexdigest()


def _payload(ys, key):
    series = {name: [[str(sp.Rational(t.power)), sp.sstr(t.coefficient)] for t in terms]
              for name, terms in ys.series.items()}
    body = {"format": FORMAT, "key": key, "potential": ys.potential, "alpha": str(ys.alpha), "order": ys.order,
            "series": series}
    if getattr(ys, "dim", 2) == 3:
        body["dim"] = 3
    text = json.dumps(body, sort_keys=True)
    return {**body, "checksum": hashlib.sha256(text.encode()).hexdigest()}


def _decode(data, key):
    """The YieldSeries of a JSON payload, or None if it is not exactly what we wrote."""
    from yieldphonon.symbolic.yielding import SERIES_NAMES, YieldSeries

    if not isinstance(data, dict) or data.get("format") != FORMAT or data.get("key") != key:
        return None
    check = data.get("checksum")
    body = {k: v for k, v in data.items() if k != "checksum"}
    if not isinstance(check, str) or hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest() != check:
        return None
    series = data.get("series")
    dim = data.get("dim", 2)
    if dim not in (2, 3):
        return None
    if dim == 3:
        from yieldphonon.symbolic.series3d_derived import SERIES3D_NAMES as names
    else:
        names = SERIES_NAMES
    if not isinstance(series, dict) or set(series) != set(names):
        return None
    out = {}
    for name, rows in series.items():
        if not isinstance(rows, list) or not rows:
            return None
        terms = []
        for row in rows:
            if not (isinstance(row, list) and len(row) == 2 and all(isinstance(x, str) for x in row)):
                return None
            p = parse_number(row[0], "power")
            terms.append(Term(sp.Rational(p.numerator, p.denominator), coefficient(row[1])))
        out[name] = terms
    if not isinstance(data.get("order"), int) or not isinstance(data.get("potential"), str):
        return None
    alpha = parse_number(data["alpha"], "alpha")
    if dim == 3:
        from yieldphonon.symbolic.series3d_result import YieldSeries3D

        u0 = tuple(out[k][0].coefficient if out[k][0].power == 0 else sp.Integer(0) for k in ("u_c_x", "u_c_y", "u_c_z"))
        return YieldSeries3D(potential=data["potential"], alpha=sp.Rational(alpha.numerator, alpha.denominator),
                             order=data["order"], series=out, u0=u0)
    return YieldSeries(potential=data["potential"], alpha=sp.Rational(alpha.numerator, alpha.denominator),
                       order=data["order"], series=out)


def numeric_check(ys, model, order=None) -> bool:
    """Every coefficient of every quantity agrees with an independent mpmath measurement to 1e-30 (3D: 1e-25).

    See :func:`yieldphonon.symbolic.series_check.verify_series` (the yield point
    solved at 50+ digits at a dozen tiny h and each order read off the
    interpolating polynomial); any error counts as a failed check.
    """
    from yieldphonon.symbolic.series3d_check import verify_series_3d
    from yieldphonon.symbolic.series_check import verify_series

    if model.dim == 3:  # the same rule in 3D: every coefficient re-measured in mpmath (series3d_check)
        verify_series = verify_series_3d
    try:
        return verify_series(ys, model, order)
    except (ValueError, TypeError, ArithmeticError, AttributeError, KeyError, ParameterError) as exc:
        log.debug("series check failed (%s)", exc)
        return False


MAX_ENTRY_BYTES = 1 << 20
"""Largest series-cache entry read (order 4 writes about 30 KB)."""


def _read_entry(path: Path):
    """The text of a cache entry if it is a trusted regular file of bounded size, else None.

    The same trust rule as the kernel cache (:func:`yieldphonon._cache.trusted_file`:
    a regular file of this user, not writable by others: no FIFO, device or
    symlink), checked again on the open descriptor (no race to a symlink), opened
    non-blocking and read to at most MAX_ENTRY_BYTES.
    """
    import os
    import stat

    from yieldphonon._cache import trusted_file

    if not trusted_file(path):
        return None
    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
    try:
        fd = os.open(path, flags)
    except OSError:
        return None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode) or st.st_size > MAX_ENTRY_BYTES:
            return None
        data = os.read(fd, MAX_ENTRY_BYTES + 1)
    except OSError:
        return None
    finally:
        os.close(fd)
    if len(data) > MAX_ENTRY_BYTES:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


def _path(key) -> Path | None:
    d = writable_cache_dir("series")
    return None if d is None else d / f"series-{key[:32]}.json"


def load_or_derive(potential, order, model=None):
    """The series from the disk cache if it is intact and passes :func:`numeric_check`, else derived (and stored)."""
    from yieldphonon.symbolic.dynmat import paper_model
    from yieldphonon.symbolic.potential import sym
    from yieldphonon.symbolic.yielding import yield_series

    pot = sym(potential)
    model = model or paper_model().with_(potential=pot.model)
    key = derivation_key(pot, order, model)
    path = _path(key)
    if path is not None and os.path.lexists(path):
        text = _read_entry(path)
        ys = None
        if text is not None:
            try:
                ys = _decode(json.loads(text), key)
            except (ValueError, TypeError, KeyError, AttributeError, ZeroDivisionError, RecursionError,
                    ParameterError) as exc:
                log.debug("series cache %s unreadable (%s): rebuilding", path, exc)
                ys = None
        if ys is not None and numeric_check(ys, model, order):
            return ys
        # a FIFO, device or symlink there is replaced by the fresh entry (an atomic rename), never followed
        log.warning("series cache entry %s is untrusted, corrupt or fails its coefficient check: rebuilding it",
                    path.name)
    ys = yield_series(pot.model, order, model=model)
    if path is not None:
        try:
            atomic_write(path, json.dumps(_payload(ys, key), sort_keys=True), mode=0o600)
        except OSError as exc:
            log.warning("cannot write the series cache (%s); keeping the series in memory", exc)
    return ys


@lru_cache(maxsize=32)
def _memo(definition, order, model_key, potential, model):
    return load_or_derive(potential, order, model)


def cached_yield_series(potential="hertz", order: int = 2, model=None) -> YieldSeries:
    """The yield series from memory, the disk cache, or a fresh derivation (:func:`load_or_derive`)."""
    from yieldphonon.symbolic.dynmat import paper_model
    from yieldphonon.symbolic.potential import sym

    pot = sym(potential)
    model = model or paper_model().with_(potential=pot.model)
    return _memo(pot.model.definition(), order, _model_key(model), pot.model, model)
