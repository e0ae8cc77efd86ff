r"""The yield surface of fcc: the weakest shear system of every plane, as a stereographic pole figure.

fcc_surface
    For each shear-plane normal n over the standard stereographic triangle [001]-[101]-[111]
    and each shear direction s in the plane (the full circle of the shear angle psi, which
    holds both senses; :mod:`yieldphonon.sweep.systems`), the stability report of fcc Hertz
    (h = 0.05) sheared along s on the planes n, computed by :func:`yieldphonon.sweep`. Panel
    (a): the weakest direction of each plane, min over psi of |gamma_c| (gamma_c the first
    dynamical instability, as ``yield`` defines it), as a colour map on the stereographic
    projection; panel (b): which criterion fails first in that system (long-wave, finite-k,
    Born, or whatever kinds the criteria report). The README's orientations are marked:
    A (x [1-10], y [111]) and B (x [11-2], y [111]) share the normal [111]; the cube axes
    (x [100], y [010]) are the normal [001] at psi = 45 by cubic symmetry.

Sizes: quick, 6 normals (the corners and edge midpoints) x 8 directions (every 45 degrees,
which holds A, B in both senses and the cube axes); full, 153 normals x 72 directions (5
degrees), 11,016 shear systems, written to a resumable store in the cache directory
(``$YIELDPHONON_CACHE/sweeps``; delete it to recompute).
"""

from __future__ import annotations

import math

import numpy as np

from yieldphonon.figures import TITLES
from yieldphonon.scenes._base import SceneResult, Timer, new_figure, style
from yieldphonon.scenes._draw import panel_label, stamp

__all__ = ["fcc_surface", "SIZES", "surface"]

H = 0.05
SIZES = {"fcc_surface": {"quick": {"n_normals": 6, "step": 45.0}, "full": {"n_normals": 150, "step": 5.0}}}
COLOURS = {"long-wave": "#D55E00", "finite-k": "#0072B2", "born": "#009E73"}
OTHER_COLOURS = ("#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")
NONE = "none on the path"
MARKS = (("A, B", (1, 1, 1), "*"), ("cube axes", (0, 0, 1), "s"))


def _store_path(model, n_normals, step):
    """The resumable store of a full-size map (None where the cache cannot be written)."""
    from yieldphonon import __version__
    from yieldphonon._cache import writable_cache_dir

    d = writable_cache_dir("sweeps")
    if d is None:
        return None
    pot = model.potential.name.replace(":", "_").replace("/", "_")
    return str(d / f"fcc_surface-{pot}-h{model.h:g}-n{n_normals}-step{step:g}-first-v{__version__}.zarr")


def surface(ds) -> dict:
    """Per normal, the weakest direction of a (normal, shear_angle) stability sweep.

    Returns
    -------
    dict of ndarray, shape (n_normal,)
        ``gamma_c_min`` (min over psi of |gamma_c|; NaN: no instability on the path in any
        direction), ``psi_weakest`` (degrees), ``first`` and ``instability`` (text, ""
        where none) at that direction.
    """
    g = np.abs(ds["gamma_c"].transpose("normal", "shear_angle").values)
    first = ds["first"].transpose("normal", "shear_angle").values
    inst = ds["instability"].transpose("normal", "shear_angle").values
    psi = ds["shear_angle"].values
    n = g.shape[0]
    gmin, pw = np.full(n, np.nan), np.full(n, np.nan)
    fw, iw = np.full(n, "", dtype=object), np.full(n, "", dtype=object)
    for i in range(n):
        if np.any(np.isfinite(g[i])):
            j = int(np.nanargmin(g[i]))
            gmin[i], pw[i], fw[i], iw[i] = g[i, j], psi[j], first[i, j], inst[i, j]
    return {"gamma_c_min": gmin, "psi_weakest": pw, "first": fw, "instability": iw}


def _categories(first):
    names = sorted({str(x) for x in first if x}, key=lambda x: (x not in COLOURS, list(COLOURS).index(x)
                                                                 if x in COLOURS else 0, x))
    colours, k = {}, 0
    for nm in names:
        if nm in COLOURS:
            colours[nm] = COLOURS[nm]
        else:
            colours[nm] = OTHER_COLOURS[k % len(OTHER_COLOURS)]
            k += 1
    if any(not x for x in first):
        colours[NONE] = "0.6"
    return colours


def fcc_surface(quick=False, *, model=None, n_normals=None, step=None, store=None, dataset=None, client=None,
                workers=None) -> SceneResult:
    """The fcc yield surface as a stereographic pole figure (see the module notes).

    Parameters
    ----------
    quick : bool
    model : Model, optional
        Default fcc Hertz, h = 0.05 (any 3D model: e.g. ``potential="lj:2.5"``).
    n_normals : int, optional
        About this many plane normals (:func:`yieldphonon.sweep.triangle_normals`).
    step : float, optional
        Shear angle step, degrees (psi = 0, step, ... < 360).
    store : path, optional
        zarr store of the sweep (resumed); default for the full size: one in the cache.
    dataset : xarray.Dataset, optional
        A (normal, shear_angle) stability sweep already computed: drawn as it is.
    client, workers
        Passed to :func:`yieldphonon.sweep` (default: a local cluster, one worker per core).

    Metrics
    -------
    ``systems``, ``normals``, ``directions``; ``weakest`` (the weakest system of the map:
    ``normal`` (unit, crystal frame), ``normal_label``, ``shear_angle``, ``direction`` (s,
    crystal frame), ``gamma_c``, ``instability``, ``first``, ``u_c`` (lab frame));
    ``first_counts`` ({criterion: planes whose weakest system fails first by it});
    ``marked`` (gamma_c of A, B (positive and negative sense) and the cube axes where the
    grid holds them, else None); ``failed`` (points with an error); ``gamma_c_min_range``.
    """
    from yieldphonon.model import Model
    from yieldphonon.sweep.systems import shear_direction, triangle_normals

    size = SIZES["fcc_surface"]["quick" if quick else "full"]
    n_normals = n_normals or size["n_normals"]
    step = float(step or size["step"])
    model = model or Model("fcc", "hertz", h=H)
    with Timer() as t_all:
        with Timer() as t_sweep:
            if dataset is None:
                from yieldphonon.sweep import sweep

                if store is None and not quick:
                    store = _store_path(model, n_normals, step)
                normals = triangle_normals(n_normals)
                angles = np.arange(0.0, 360.0 - 1e-9, step)
                if quick and client is None and workers is None:
                    workers = 0  # 48 points: a cluster's start would cost more than they do
                dataset = sweep(model, "stability", client=client, workers=workers, store=store, progress=None,
                                normal=normals, shear_angle=angles, path="first")
        ds = dataset
        s = surface(ds)
        nv = ds["normal_vector"].values
        xy = np.stack([ds["stereo_x"].values, ds["stereo_y"].values], axis=-1)
        colours = _categories(s["first"])
        with style():
            fig = _draw(xy, s, colours, model, quick, ds)
    g = np.abs(ds["gamma_c"].transpose("normal", "shear_angle").values)
    weakest = None
    if np.any(np.isfinite(g)):
        i, j = np.unravel_index(int(np.nanargmin(g)), g.shape)
        p = ds.isel(normal=i, shear_angle=j)
        weakest = {"normal": nv[i].tolist(), "normal_label": str(ds["normal_label"].values[i]),
                   "shear_angle": float(ds["shear_angle"].values[j]),
                   "direction": shear_direction(nv[i], float(ds["shear_angle"].values[j])).tolist(),
                   "gamma_c": float(p["gamma_c"]), "instability": str(p["instability"].item()),
                   "first": str(p["first"].item()), "u_c": [float(x) for x in p["u_c"].values]}
    counts: dict[str, int] = {}
    for x in s["first"]:
        counts[str(x) or NONE] = counts.get(str(x) or NONE, 0) + 1
    from yieldphonon.outputs import Variable

    codes = list(colours)
    first_code = np.array([codes.index(str(x) or NONE) for x in s["first"]], dtype=np.int64)
    data = {"normal_vector": Variable(nv, ("normal", "hkl"), "1", "unit plane normal n (crystal frame)"),
            "stereo_xy": Variable(xy, ("normal", "xy"), "1", "stereographic projection of n (pole [001])"),
            "shear_angle": Variable(ds["shear_angle"].values, ("shear_angle",), "degree",
                                    "shear angle psi from the projection of [1-10] on the plane"),
            "gamma_c": Variable(ds["gamma_c"].transpose("normal", "shear_angle").values, ("normal", "shear_angle"), "1",
                                "first dynamical instability (signed; NaN: none on the path)"),
            "gamma_c_min": Variable(s["gamma_c_min"], ("normal",), "1", "min over psi of |gamma_c|"),
            "psi_weakest": Variable(s["psi_weakest"], ("normal",), "degree", "shear angle of the weakest direction"),
            "first_code": Variable(first_code, ("normal",), "1", "criterion failing first in the weakest system: "
                                   + ", ".join(f"{k} = {c}" for k, c in enumerate(codes)))}
    metrics = {"systems": int(g.size), "normals": int(g.shape[0]), "directions": int(g.shape[1]), "weakest": weakest,
               "first_counts": counts, "marked": _marked(ds), "failed": int(np.sum(ds["error"].values != "")),
               "gamma_c_min_range": [_f(np.nanmin(s["gamma_c_min"])), _f(np.nanmax(s["gamma_c_min"]))]
               if np.any(np.isfinite(s["gamma_c_min"])) else [None, None],
               "model": model.label}
    timings = {k: t_sweep.seconds for k in ("weakest", "first_counts", "marked", "gamma_c_min_range")}
    timings["sweep"] = t_sweep.seconds
    return SceneResult("fcc_surface", TITLES["fcc_surface"], fig, data,
                       metrics, timings, t_all.seconds, quick, model,
                       {"n_normals": int(g.shape[0]), "step": step, "store": None if store is None else str(store)})


def _f(x):
    x = float(x)
    return x if math.isfinite(x) else None


def _marked(ds):
    """gamma_c of the README's orientations where the grid holds them (normal [111]: psi 0, 90, 270; [001]: 45)."""
    nv = ds["normal_vector"].values
    psi = ds["shear_angle"].values
    out = {}
    for name, n, angle in (("A", (1, 1, 1), 0.0), ("B", (1, 1, 1), 90.0), ("B negative", (1, 1, 1), 270.0),
                           ("cube axes", (0, 0, 1), 45.0)):
        u = np.array(n, dtype=float) / np.linalg.norm(n)
        i = np.nonzero(np.linalg.norm(nv - u, axis=1) < 1e-12)[0]
        j = np.nonzero(np.abs(psi - angle) < 1e-9)[0]
        out[name] = (_f(ds["gamma_c"].isel(normal=int(i[0]), shear_angle=int(j[0])).item())
                     if i.size and j.size else None)
    return out


def _outline(ax):
    """The triangle [001]-[101]-[111] on the stereographic projection, its corners labelled."""
    from yieldphonon.sweep.systems import CORNERS, stereographic

    A, B, C = (np.array(v) for v in CORNERS.values())
    t = np.linspace(0, 1, 60)[:, None]
    arcs = [(1 - t) * A + t * B, (1 - t) * B + t * C, (1 - t) * C + t * A]
    for a in arcs:
        p = stereographic(a / np.linalg.norm(a, axis=1, keepdims=True))
        ax.plot(p[:, 0], p[:, 1], color="0.2", lw=0.8, label="_outline")
    for (lab, v), (dx, dy, ha) in zip(CORNERS.items(), ((-0.012, -0.012, "right"), (0.012, -0.012, "left"),
                                                         (0.012, 0.008, "left"))):
        p = stereographic(np.array(v))
        ax.text(p[0] + dx, p[1] + dy, lab, ha=ha, va="top" if dy < 0 else "bottom", fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlim(-0.09, 0.50)
    ax.set_ylim(-0.06, 0.42)
    ax.set_xticks([])
    ax.set_yticks([])
    for sp in ax.spines.values():
        sp.set_visible(False)


def _marks(ax):
    from yieldphonon.sweep.systems import stereographic

    for text, n, m in MARKS:
        u = np.array(n, dtype=float) / np.linalg.norm(n)
        p = stereographic(u)
        ax.plot([p[0]], [p[1]], marker=m, ms=8 if m == "*" else 5, mfc="none", mec="k", mew=1.0, ls="none",
                label="_mark", gid=f"mark-{text}")
        dy = 0.03 if n == (1, 1, 1) else 0.035
        ax.text(p[0] - 0.01, p[1] + dy, text, ha="center", va="bottom", fontsize=8)


def _draw(xy, s, colours, model, quick, ds):
    import matplotlib.tri as mtri

    fig = new_figure(6.8, 3.0)
    ax1, ax2 = fig.subplots(1, 2)
    gmin = s["gamma_c_min"]
    finite = np.isfinite(gmin)
    im = None
    if finite.sum() >= 3:
        tri = mtri.Triangulation(xy[:, 0], xy[:, 1])
        bad = ~np.all(finite[tri.triangles], axis=1)
        tri.set_mask(bad)
        im = ax1.tripcolor(tri, np.where(finite, gmin, np.nanmean(gmin[finite])), shading="gouraud", cmap="viridis",
                           vmin=float(np.nanmin(gmin)), vmax=float(np.nanmax(gmin)))
    ax1.scatter(xy[finite, 0], xy[finite, 1], s=4, c="k", linewidths=0, label="_normals")
    if np.any(~finite):
        ax1.scatter(xy[~finite, 0], xy[~finite, 1], s=12, marker="x", c="0.4", linewidths=0.8, label="_none")
    _outline(ax1)
    _marks(ax1)
    if im is not None:
        cb = fig.colorbar(im, ax=ax1, shrink=0.85, pad=0.02)
        cb.set_label(r"$\min_\psi |\gamma_c|$ (weakest direction)")
    panel_label(ax1, "(a)")
    for name, col in colours.items():
        sel = np.array([(str(x) or NONE) == name for x in s["first"]])
        ax2.scatter(xy[sel, 0], xy[sel, 1], s=30 if len(xy) < 400 else 12, c=col, marker="o", linewidths=0, label=name)
    _outline(ax2)
    _marks(ax2)
    ax2.legend(loc="upper left", bbox_to_anchor=(0.0, 0.93), title="fails first", handletextpad=0.3, borderaxespad=0.2)
    panel_label(ax2, "(b)")
    n, k = ds.sizes["normal"], ds.sizes["shear_angle"]
    stamp(fig, quick, f"{model.label}: {n} plane normals x {k} directions = {n * k} shear systems (both senses)")
    return fig
