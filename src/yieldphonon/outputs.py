"""Output files that carry their own provenance, and loaders that give them back with it.

Every file the package writes records the package version, the date, the
command line or call, the model and every parameter, and the units:

``.json``
    One object with a ``"provenance"`` key (:func:`provenance`), NaN and
    infinities written as ``null`` (always valid JSON).
``.npz`` + ``.npz.json``
    The arrays, and a sidecar with the provenance and, per array, its
    dimensions, units and meaning (a CF-like schema). :func:`open_dataset`
    turns the pair into an :class:`xarray.Dataset` with the provenance in
    ``attrs`` (needs the ``xarray`` extra). npz keeps the core free of netCDF
    libraries; the sidecar keeps the file self-describing.
``.nc``
    netCDF written through xarray (the ``xarray`` extra; SciPy's netCDF3
    backend, no netCDF4 library needed), provenance in the global attributes.
``.csv`` + ``.csv.json``
    A table (integer columns as integers) and the same sidecar;
    :func:`open_table` returns a :class:`pandas.DataFrame` with the
    provenance in ``attrs``.

All writes are atomic (:mod:`yieldphonon._io`), and an output whose write
fails after the work is not lost: its files go to a fallback directory and
:class:`~yieldphonon._io.OutputError` (a ParameterError naming ``--out``) says
where (:func:`yieldphonon._io.deliver`).
"""

from __future__ import annotations

import datetime
import json
import math
import os
import platform
import sys

import numpy as np

from yieldphonon._io import deliver
from yieldphonon.errors import ParameterError
from yieldphonon.variables import cf_units, check_kind, reduced_units

__all__ = ["provenance", "json_safe", "dumps", "write_json", "write_arrays", "write_csv", "open_dataset", "open_table",
           "Variable", "netcdf_attrs", "provenance_of", "json_metrics", "Described", "strain_variables", "label_axes",
           "AXIS_LABELS", "COMPONENT_AXES"]

UNITS = "d = m = kappa = 1 (lengths in d, frequencies in sqrt(kappa d^(alpha-1) / m)); k includes 2 pi"


def _command():
    prog = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "python"
    if prog in ("-c", ""):
        prog = "python"
    return " ".join([prog, *sys.argv[1:]])


def provenance(model=None, parameters=None, command=None) -> dict:
    """What made an output: package, version, date (UTC), command line or call, model, parameters, units."""
    import yieldphonon

    out = {
        "package": "yieldphonon", "version": yieldphonon.__version__,
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "command": command or _command(), "python": platform.python_version(), "numpy": np.__version__,
        "units": UNITS,
    }
    if model is not None:
        out["model"] = model.describe()
    if parameters:
        out["parameters"] = json_safe(parameters)
    return out


def json_safe(obj):
    """``obj`` with NaN/inf -> None, numpy scalars/arrays -> Python, tuples -> lists (recursively)."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    return obj


def dumps(obj, **kw) -> str:
    """Valid JSON of ``obj`` (:func:`json_safe`; refuses anything that would still be NaN)."""
    return json.dumps(json_safe(obj), allow_nan=False, **kw)


def _text(data):
    def write(tmp):
        with open(tmp, "w") as fh:
            fh.write(data)

    return write


def write_json(path, obj, provenance_=None, name="--out"):
    """``obj`` (a dict) with its provenance, atomically (:func:`~yieldphonon._io.deliver`)."""
    data = dict(obj)
    if provenance_ is not None:
        data["provenance"] = provenance_
    deliver(path, [("", _text(dumps(data, indent=1) + "\n"))], name)
    return path


class Variable:
    """An array with its dimension names, the kind of quantity it is and its meaning (for the sidecar and xarray).

    ``kind`` is one of :data:`yieldphonon.variables.KINDS` (``"frequency"``, ``"wavenumber"``, ``"1"``, ...):
    the units are computed from it when the array is written (:func:`unit_attrs`), never typed by a writer.
    """

    def __init__(self, data, dims, kind="1", long_name=""):
        self.data = np.asarray(data)
        self.dims = tuple(dims)
        if len(self.dims) != self.data.ndim:
            raise ValueError(f"{long_name or 'variable'}: dims {self.dims} for an array of shape {self.data.shape}")
        self.kind = check_kind(kind)
        self.long_name = long_name

    @property
    def units(self) -> str:
        """CF/udunits text (``"1"``: a number of the reduced system; ``"rad"``, ``"degree"``)."""
        return cf_units(self.kind)


class Described:
    """A result that describes itself (issue 19): its type defines ``variables()`` (each array once, with its
    dimensions, kind of quantity and long name), ``summary()`` (JSON-ready) and ``text()`` (what the command line
    prints); :meth:`to_dataset` and :meth:`to_json` follow from them. The command line, the scenes and the files
    only choose and lay out."""

    def variables(self) -> dict:
        """``{name: Variable}``: the result's arrays (0-d for its numbers)."""
        raise NotImplementedError

    def summary(self) -> dict:
        raise NotImplementedError

    def text(self) -> str:
        raise NotImplementedError

    def to_json(self) -> dict:
        """:meth:`summary` as plain JSON data (NaN and inf as None, arrays as lists)."""
        return json.loads(dumps(self.summary()))

    def to_dataset(self, parameters=None):
        """An :class:`xarray.Dataset` of :meth:`variables`, units and long names on each, the provenance (model,
        ``parameters``) in its attributes and a coordinate on every axis (:func:`label_axes`)."""
        model = getattr(self, "model", None)
        model = model if hasattr(model, "describe") else None
        return _to_xarray(self.variables(), provenance(model, parameters))


def strain_variables(gammas, dgammas=None, realised=None) -> dict:
    """The ``strain`` axis of a result at several strains: ``gamma`` (signed) and, where strains were asked for as
    Delta_gamma from the yield point, ``dgamma`` as asked (NaN at a strain given directly) and ``dgamma_realised``
    = s (gamma_c - gamma) in float64 (it differs from the asked value by the rounding of gamma, ~1e-16 absolute).
    ``gamma`` and ``dgamma`` label the axis (:data:`AXIS_LABELS`: ``ds.sel(dgamma=1e-8)``)."""
    def column(vals):
        return np.array([math.nan if v is None else float(v) for v in vals])

    out = {"gamma": Variable(np.asarray(gammas, dtype=float), ("strain",), "1", "strain (signed)")}
    if dgammas is not None and any(v is not None and not math.isnan(v) for v in dgammas):
        out["dgamma"] = Variable(column(dgammas), ("strain",), "1", "Delta_gamma asked for (nan: the strain given)")
        if realised is not None:
            out["dgamma_realised"] = Variable(column(realised), ("strain",), "1",
                                              "Delta_gamma = s (gamma_c - gamma) realised in float64")
    return out


def unit_attrs(kind, prov) -> dict:
    """``units`` (CF), ``reduced_units`` (the unit of d = m = kappa = 1 for this model) and ``kind`` of a quantity,
    with the model's force exponent and dimension from the provenance ``prov``."""
    model = (prov or {}).get("model") or {}
    alpha = (model.get("potential") or {}).get("exponent")
    dim = model.get("dimension")
    try:
        red = reduced_units(kind, alpha, dim)
    except ValueError:  # a stress without a model: the generic form
        red = "kappa d^(alpha + 1 - dim)"
    return {"units": cf_units(kind), "reduced_units": red, "kind": kind}


def _sidecar(variables, prov):
    return {"format": "yieldphonon-arrays-1", "provenance": prov,
            "variables": {k: {"dims": list(v.dims), "shape": list(v.data.shape), **unit_attrs(v.kind, prov),
                              "long_name": v.long_name, "dtype": str(v.data.dtype)} for k, v in variables.items()}}


def write_arrays(path, variables: dict, prov: dict, name="--out"):
    """Write ``{name: Variable}`` to ``path`` (.npz + sidecar, or .nc via xarray), atomically; returns the paths.

    Raises :class:`~yieldphonon._io.OutputError` (the files saved elsewhere) if the write fails.
    """
    path = os.fspath(path)  # not checked again here: after the work, a failing path means a fallback, not a loss
    if path.endswith(".nc"):
        ds = _to_xarray(variables, prov)
        return deliver(path, [("", lambda tmp: ds.to_netcdf(tmp, engine="scipy"))], name)
    if not path.endswith(".npz"):
        raise ParameterError(name, f"array outputs end in .npz or .nc, got {path!r}")

    def npz(tmp):
        with open(tmp, "wb") as fh:
            np.savez(fh, **{k: v.data for k, v in variables.items()})

    return deliver(path, [("", npz), (".json", _text(dumps(_sidecar(variables, prov), indent=1) + "\n"))], name)


def write_csv(path, columns: dict, prov: dict, units: dict | None = None, name="--out", summary=None):
    """A CSV of 1-D ``columns`` (ints stay ints, floats to 17 digits) and its sidecar, atomically.

    ``units``: column -> kind (:data:`yieldphonon.variables.KINDS`; default ``"1"``).

    ``summary`` (a dict) is stored in the sidecar. Raises :class:`~yieldphonon._io.OutputError` (the files
    saved elsewhere) if the write fails.
    """
    path = os.fspath(path)  # checked before the work by the caller (check_writable); here a failure falls back
    names = list(columns)
    cols = [np.asarray(columns[n]) for n in names]
    n = len(cols[0]) if cols else 0

    def fmt(x, kind):
        if kind in "iub":
            return str(int(x))
        v = float(x)
        return f"{v:.17g}" if math.isfinite(v) else ""

    def table(tmp):
        with open(tmp, "w", newline="") as fh:
            fh.write(",".join(names) + "\n")
            for i in range(n):
                fh.write(",".join(fmt(c[i], c.dtype.kind) for c in cols) + "\n")

    side = {"format": "yieldphonon-table-1", "provenance": prov,
            "columns": {k: {**unit_attrs((units or {}).get(k, "1"), prov), "dtype": str(np.asarray(columns[k]).dtype)}
                        for k in names}}
    if summary is not None:
        side["summary"] = summary
    return deliver(path, [("", table), (".json", _text(dumps(side, indent=1) + "\n"))], name)


def json_metrics(metrics) -> dict:
    """``metrics`` as plain JSON (NaN -> None), for the manifest."""
    return json.loads(json.dumps(json_safe(metrics)))


def netcdf_attrs(prov: dict) -> dict:
    """The provenance as netCDF-safe attributes: strings and numbers only (a nested value as its JSON text,
    None as ""), so that any Dataset the package writes or opens round-trips through ``to_netcdf``."""
    return {k: json.dumps(v) if isinstance(v, (dict, list)) else ("" if v is None else v)
            for k, v in json_safe(prov).items()}


def provenance_of(ds) -> dict:
    """The provenance of a Dataset from :func:`open_dataset` (or a file the package wrote) as nested data."""
    out = {}
    for k, v in ds.attrs.items():
        if isinstance(v, str) and v[:1] in "[{":
            try:
                v = json.loads(v)
            except ValueError:
                pass
        out[k] = v
    return out


AXIS_LABELS = {"strain": ("gamma", "dgamma"), "curve": ("dgamma", "h", "gamma"), "sample": ("dem_gamma", "gamma"),
               "edge": ("omega_edges",)}
"""The 1-D variables that label a dimension of the written arrays: each becomes an indexed coordinate along it
(``ds.sel(dgamma=1e-8)`` on a scene's ``strain`` axis). A variable named like its dimension is its index anyway."""
COMPONENT_AXES = {"dim": "xyz", "xy": "xy", "xyz": "xyz", "hkl": "hkl"}
"""Dimensions of vector components: labelled by their letters (``ds.sel(dim="y")``)."""


def label_axes(ds):
    """``ds`` with a coordinate on every dimension (a Dataset the package writes or opens).

    A dimension without its own coordinate gets the variables of :data:`AXIS_LABELS` that lie along it as indexed
    coordinates, and as its own coordinate the component letters (:data:`COMPONENT_AXES`) or the positions 0..n-1.
    """
    for dim, n in dict(ds.sizes).items():
        if dim in ds.variables and ds[dim].dims != (dim,):
            continue  # a variable of more dimensions shares the name (older files): left as it is
        labels = [v for v in AXIS_LABELS.get(str(dim), ()) if v in ds.variables and ds[v].dims == (dim,)]
        if labels:
            ds = ds.set_coords(labels)
            for v in labels:
                if v not in ds.xindexes:
                    ds = ds.set_xindex(v)
        if dim not in ds.xindexes:
            letters = COMPONENT_AXES.get(str(dim), "")
            ds = ds.assign_coords({dim: list(letters[:n]) if 0 < n <= len(letters) else np.arange(n)})
    return ds


def _to_xarray(variables, prov):
    try:
        import xarray as xr
    except ImportError:
        raise ParameterError("--out", "netCDF output needs xarray: pip install 'yieldphonon[xarray]'") from None
    flat = netcdf_attrs(prov)
    data = {k: xr.Variable(v.dims, v.data, attrs={**unit_attrs(v.kind, prov), "long_name": v.long_name})
            for k, v in variables.items()}
    return label_axes(xr.Dataset(data, attrs=flat))


def open_dataset(path):
    """An :class:`xarray.Dataset` of an array output (.npz with its sidecar, or .nc), provenance in ``attrs``.

    The attributes are strings and numbers (nested provenance as JSON text: :func:`provenance_of` gives it back
    as data), so the Dataset can be written again with ``to_netcdf``; every dimension has a coordinate
    (:func:`label_axes`).
    """
    import xarray as xr

    path = os.fspath(path)
    if path.endswith(".nc"):
        return label_axes(xr.open_dataset(path, engine="scipy"))
    with open(path + ".json") as fh:
        side = json.load(fh)
    arrays = np.load(path)

    attrs = ("units", "reduced_units", "kind", "long_name")
    data = {k: xr.Variable(v["dims"], arrays[k], attrs={a: v[a] for a in attrs if a in v})
            for k, v in side["variables"].items()}
    return label_axes(xr.Dataset(data, attrs=netcdf_attrs(side["provenance"])))


def open_table(path):
    """A :class:`pandas.DataFrame` of a CSV output with its sidecar's provenance and units in ``attrs``."""
    import pandas as pd

    df = pd.read_csv(path)
    with open(os.fspath(path) + ".json") as fh:
        side = json.load(fh)
    df.attrs = {"provenance": side["provenance"], "columns": side.get("columns", {}),
                **({"summary": side["summary"]} if "summary" in side else {})}
    return df
