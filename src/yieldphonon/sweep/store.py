"""The results of a sweep: arrays in memory, written incrementally to a zarr store, and the xarray Dataset.

How it works
------------
The store is created once with every variable at its fill value and the sweep's
definition (JSON text) in its attributes. Finished points are recorded in memory;
:meth:`Results.flush` writes the chunk-aligned slab of the leading dim that holds
them (an xarray region write), data variables first and the ``done`` mask last, so
a store read at any moment never marks a point done before its values are there
(zarr writes each chunk to a temporary file and renames it). A rerun with the same
store loads it, checks that it holds the same sweep (definition equal, else a
ParameterError naming the first difference) and computes only the points not done.
Attributes read back are parsed as JSON, nothing else.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import threading

import numpy as np

from yieldphonon.errors import ParameterError
from yieldphonon.sweep.axes import canonical
from yieldphonon.sweep.variables import RELAXED, UNITS_SYSTEM, attrs_of, empty, table_of, variables_of

__all__ = ["Results", "check_store_path", "deferred_interrupt", "FORMAT"]

FORMAT = "yieldphonon-sweep-1"
CHUNK_POINTS = 4096


def check_store_path(store, name="store"):
    """The absolute path of a zarr store (a directory ending in .zarr) that can be written."""
    from yieldphonon._io import check_writable

    if not isinstance(store, (str, os.PathLike)) or not os.fspath(store).endswith(".zarr"):
        raise ParameterError(name, f"a sweep store is a directory ending in .zarr, got {store!r:.80}")
    path = check_writable(store, name, directory=True)
    if os.path.exists(path) and not os.path.isdir(path):
        raise ParameterError(name, f"is a file, expected a zarr directory: {path!r}")
    return path


@contextlib.contextmanager
def deferred_interrupt():
    """Hold a Ctrl-C (SIGINT) until the block is done, then raise KeyboardInterrupt (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got = []
    old = signal.signal(signal.SIGINT, lambda *a: got.append(a))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
        if got:
            raise KeyboardInterrupt


def _diff(old, new, path="definition"):
    """The first difference between two JSON values, as text."""
    if isinstance(old, dict) and isinstance(new, dict):
        first = ("format", "quantity", "options", "axes", "name", "values", "model")
        for k in sorted(set(old) | set(new), key=lambda k: (first.index(k) if k in first else len(first), k)):
            if k not in old or k not in new or old[k] != new[k]:
                if k in old and k in new:
                    return _diff(old[k], new[k], f"{path}.{k}")
                return f"{path}.{k}: {'missing' if k not in old else json.dumps(old[k])[:120]} -> " \
                       f"{'missing' if k not in new else json.dumps(new[k])[:120]}"
    if isinstance(old, list) and isinstance(new, list) and len(old) == len(new):
        for i, (a, b) in enumerate(zip(old, new)):
            if a != b:
                return _diff(a, b, f"{path}[{i}]")
    return f"{path}: {json.dumps(old)[:120]} -> {json.dumps(new)[:120]}"


class Results:
    """The values of every point of a sweep, in memory and (with ``store``) in a zarr store.

    Parameters
    ----------
    grid : Grid
    quantity : str
    options : dict
    n_xyz : int
        Length of the ``xyz`` dim (vectors in the lab frame).
    store : path, optional
        A ``.zarr`` directory: created, or resumed if it holds the same sweep.
    resume : bool
        False: an existing store is overwritten.
    basis : bool
        A crystal with a basis (the variables of :data:`~yieldphonon.sweep.variables.BASIS_QUANTITIES`, on the
        relaxed crystal: the definition and the attributes say so).
    """

    def __init__(self, grid, quantity, options, n_xyz, store=None, resume=True, basis=False):
        self.grid, self.quantity, self.options, self.n_xyz = grid, quantity, options, n_xyz
        self.basis = bool(basis)
        self.variables = table_of(self.basis)
        self.names = variables_of(quantity, self.basis)
        self.arrays = empty(quantity, grid.shape, n_xyz, self.basis)
        self.definition = {"format": FORMAT, "quantity": quantity, "options": options, **grid.definition()}
        if self.basis:
            self.definition["crystal"] = "relaxed"
        self.store = None if store is None else check_store_path(store)
        self._dirty = set()
        self.resumed = 0
        if self.store is not None:
            if resume and os.path.isdir(self.store) and os.listdir(self.store):
                self._load()
            else:
                self._create(overwrite=os.path.exists(self.store))

    # ------------------------------------------------------------------ dataset
    def attrs(self) -> dict:
        from yieldphonon import __version__

        return {"title": f"yieldphonon sweep: {self.quantity}", "format": FORMAT, "quantity": self.quantity,
                "version": __version__, "model": json.dumps(self.grid.base.describe(), sort_keys=True),
                "options": json.dumps(self.options, sort_keys=True), "dims": ",".join(self.grid.dims),
                "sweep_definition": canonical(self.definition), "units_system": UNITS_SYSTEM,
                **({"crystal": RELAXED} if self.basis else {})}

    def dataset(self, arrays=None):
        """The :class:`xarray.Dataset`: dims = the sweep axes (+ ``xyz``), attrs as :meth:`attrs`."""
        import xarray as xr

        arrays = self.arrays if arrays is None else arrays
        dims = self.grid.dims
        data = {}
        for name in self.names:
            v = self.variables[name]
            data[name] = xr.Variable(dims + v.dims, arrays[name], attrs=attrs_of(name, self.quantity, self.basis))
        coords = {k: xr.Variable(d, a, attrs=at) for k, (d, a, at) in self.grid.coords().items()}
        if any(self.variables[n].dims for n in self.names):
            coords["xyz"] = xr.Variable(("xyz",), np.array(["x", "y", "z"][: self.n_xyz], dtype=object),
                                        attrs={"long_name": "lab axes"})
        return xr.Dataset(data, coords=coords, attrs=self.attrs())

    # -------------------------------------------------------------------- store
    def _chunks(self):
        shape = self.grid.shape
        rest = int(np.prod(shape[1:], dtype=np.int64)) if len(shape) > 1 else 1
        c0 = max(1, min(shape[0], math.ceil(CHUNK_POINTS / max(rest, 1))))
        self._c0 = c0
        return {name: {"chunks": (c0,) + tuple(shape[1:]) + ((self.n_xyz,) if self.variables[name].dims else ())}
                for name in self.names}

    def _create(self, overwrite):
        ds = self.dataset()
        with deferred_interrupt():
            ds.to_zarr(self.store, mode="w" if overwrite else "w-", encoding=self._chunks(), consolidated=False)

    def _load(self):
        import xarray as xr

        try:
            old = xr.open_zarr(self.store, consolidated=False)
        except Exception as exc:
            raise ParameterError("store", f"{self.store!r} is not a sweep store ({type(exc).__name__}: {exc}); give "
                                          "another path, or resume=False to overwrite it") from None
        text = old.attrs.get("sweep_definition")
        try:
            held = json.loads(text) if isinstance(text, str) else None
        except ValueError:
            held = None
        if not isinstance(held, dict) or held.get("format") != FORMAT:
            raise ParameterError("store", f"{self.store!r} is not a yieldphonon sweep store; give another path, or "
                                          "resume=False to overwrite it")
        new = json.loads(canonical(self.definition))
        if held != new:
            raise ParameterError("store", f"{self.store!r} holds another sweep ({_diff(held, new)}); give another "
                                          "store, or resume=False (--no-resume) to overwrite it")
        for name in self.names:
            a = old[name].values
            if a.shape != self.arrays[name].shape:
                raise ParameterError("store", f"{self.store!r}: variable {name} has shape {a.shape}, expected "
                                              f"{self.arrays[name].shape}")
            self.arrays[name] = a.astype(object) if self.variables[name].kind == "str" else a.astype(self.variables[name].dtype)
        self._chunks()
        self.resumed = int(self.arrays["done"].sum())

    def record(self, flat, values, done=True):
        """Keep the values of point ``flat`` (C order) in memory; ``done`` False: retried by a rerun."""
        idx = self.grid.index(flat)
        for name, arr in self.arrays.items():
            if name == "done":
                continue
            v = self.variables[name]
            if v.dims:
                arr[idx] = np.asarray(values.get(name, np.full(self.n_xyz, v.fill)))
            else:
                arr[idx] = values.get(name, v.fill)
        self.arrays["done"][idx] = bool(done)
        self._dirty.add(idx[0])

    @property
    def n_done(self) -> int:
        return int(self.arrays["done"].sum())

    def todo(self) -> list:
        """Flat indices of the points not done, in C order."""
        return np.flatnonzero(~self.arrays["done"].reshape(-1)).tolist()

    def flush(self):
        """Write the slabs of the leading dim that changed since the last flush (data first, ``done`` last)."""
        if self.store is None or not self._dirty:
            self._dirty.clear()
            return
        n0, c0 = self.grid.shape[0], self._c0
        lo = (min(self._dirty) // c0) * c0
        hi = min(n0, -(-(max(self._dirty) + 1) // c0) * c0)
        dim0 = self.grid.dims[0]
        ds = self.dataset().isel({dim0: slice(lo, hi)})
        ds = ds.drop_vars(list(ds.coords)).drop_attrs()
        region = {dim0: slice(lo, hi)}
        with deferred_interrupt():
            ds.drop_vars("done").to_zarr(self.store, region=region, mode="r+", consolidated=False)
            ds[["done"]].to_zarr(self.store, region=region, mode="r+", consolidated=False)
            self._dirty.clear()

    def write_netcdf(self, path):
        """The whole dataset as netCDF (SciPy's netCDF3 backend), atomically."""
        from yieldphonon._io import atomic_output, check_writable

        check_writable(path, "netcdf")
        ds = self.dataset()
        for name in ds.data_vars:
            if ds[name].dtype == bool:
                ds[name] = ds[name].astype(np.int8)
                ds[name].attrs = {**attrs_of(name, self.quantity, self.basis), "flag_values": "0 1",
                                  "flag_meanings": "false true"}
        with atomic_output(path, suffix=".nc") as tmp:
            ds.to_netcdf(tmp, engine="scipy")
        return path


def load(store):
    """The dataset of a sweep store, strings as Python str (its attributes are JSON text)."""
    import xarray as xr

    ds = xr.open_zarr(os.fspath(store), consolidated=False).load()
    for name in list(ds.variables):
        if ds[name].dtype.kind == "T" or ds[name].dtype == object:
            ds[name] = ds[name].astype(object)
    return ds
