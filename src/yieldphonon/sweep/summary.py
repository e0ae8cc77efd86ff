"""What a sweep found, in a few numbers: points, failures, and the weakest point with its values."""

from __future__ import annotations

import numpy as np

__all__ = ["summarize", "point_of", "text"]

MAX_FAILURES = 10


def _py(x):
    x = x.item() if hasattr(x, "item") else x
    if isinstance(x, float) and not np.isfinite(x):
        return None
    return x


def point_of(ds, idx) -> dict:
    """{dim: coordinate value} of the point at index tuple ``idx`` (the map form adds the normal's vector)."""
    out = {}
    for d, i in zip(_sweep_dims(ds), idx):
        out[d] = _py(ds[d].values[i])
        if d == "normal":
            out["normal_vector"] = [float(v) for v in ds["normal_vector"].values[i]]
            out["normal_label"] = str(ds["normal_label"].values[i])
    return out


def _sweep_dims(ds):
    return tuple(ds.attrs["dims"].split(","))


def _values(ds, idx):
    out = {}
    for name, v in ds.data_vars.items():
        if name in ("error", "done"):
            continue
        a = v.values[idx]
        out[name] = [_py(x) for x in a] if np.ndim(a) else _py(a)
    return out


def summarize(ds) -> dict:
    """JSON-ready summary of a sweep dataset.

    Keys: ``quantity``, ``dims`` ({name: length}), ``points``, ``done``, ``failed`` (points
    with an error), ``failures`` (up to 10: ``point``, ``error``), ``weakest`` (the point of
    smallest |gamma_c|: ``point`` and every value there; None without gamma_c),
    ``seconds_total`` and ``seconds_median`` (worker seconds per point).
    """
    dims = _sweep_dims(ds)
    shape = tuple(ds.sizes[d] for d in dims)
    done = ds["done"].values
    err = ds["error"].values.astype(str)
    failed = np.argwhere(err != "")
    out = {"quantity": ds.attrs.get("quantity"), "dims": {d: int(n) for d, n in zip(dims, shape)},
           "points": int(np.prod(shape)), "done": int(done.sum()), "failed": int(len(failed)),
           "failures": [{"point": point_of(ds, tuple(i)), "error": str(err[tuple(i)])} for i in failed[:MAX_FAILURES]],
           "weakest": None}
    if "gamma_c" in ds:
        g = np.abs(ds["gamma_c"].values)
        if np.any(np.isfinite(g)):
            idx = np.unravel_index(int(np.nanargmin(g)), g.shape)
            out["weakest"] = {"point": point_of(ds, idx), **_values(ds, idx)}
    sec = ds["seconds"].values[done]
    out["seconds_total"] = float(np.nansum(sec)) if sec.size else 0.0
    out["seconds_median"] = float(np.nanmedian(sec)) if sec.size else None
    return out


def text(summary, store=None) -> str:
    """The summary as a few lines of text."""
    s = summary
    dims = " x ".join(f"{n} {d}" for d, n in s["dims"].items())
    lines = [f"sweep of {s['quantity']}: {s['points']} points ({dims}), {s['done']} done, {s['failed']} failed"
             + (f"; store {store}" if store else "")]
    for f in s["failures"][:3]:
        lines.append(f"  failed at {f['point']}: {f['error'][:200]}")
    if s["failed"] > 3:
        lines.append(f"  ... and {s['failed'] - 3} more (the error variable of the dataset)")
    w = s["weakest"]
    if w is not None:
        extra = ", ".join(f"{k} = {w[k]}" for k in ("instability", "first") if k in w and w[k])
        lines.append(f"  weakest: gamma_c = {w['gamma_c']:.12g} at {w['point']}" + (f" ({extra})" if extra else ""))
    if s["seconds_median"] is not None:
        lines.append(f"  worker time: {s['seconds_total']:.3g} s in all, median {s['seconds_median']:.3g} s per point")
    return "\n".join(lines)
