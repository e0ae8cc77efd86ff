r"""Phonon bands along the high-symmetry paths at rest, near yield and past it (phonopy-style band structures).

band_paths
    Two panels: (a) fcc Hertz, h = 0.05, x || [1-10], y || [111] (seekpath's Gamma-X-U|K-Gamma-L-W-X), and
    (b) the paper's triangular Hertz crystal, h = 0.05 (Gamma-M-K-Gamma), each followed by Gamma-S_c, the
    segment to the zone boundary along the soft direction u_c. Every branch omega_j
    (eqmain:eigenvalue_equation, signed) at gamma = 0, Delta_gamma = 1e-2 and 1e-4 below the continuum
    gamma_c and at gamma = 1.02 gamma_c, past yield, where the lowest branch turns negative on Gamma-S_c.
    The labelled points are the unsheared crystal's, carried to each strain by F^{-T}
    (:func:`yieldphonon.numeric.bandpath.band_path`); the x axis is the distance along the unsheared path.
"""

from __future__ import annotations

import numpy as np

from yieldphonon.scenes._base import SceneResult, Timer, new_figure, style
from yieldphonon.scenes._draw import RED, exp_label, note, stamp, strain_style

__all__ = ["band_paths", "SIZES", "TITLE", "PATHS"]

TITLE = "Bands along the high-symmetry paths: at rest, near yield and past it (fcc and the paper's crystal)"
SIZES = {"quick": {"points": 21}, "full": {"points": 101}}
PATHS = {"fcc": "GAMMA-X-U|K-GAMMA-L-W-X|GAMMA-S_c", "triangular": "GAMMA-M-K-GAMMA-S_c"}
"""The standard paths (seekpath's for fcc, the fixed 2D one) and the soft segment Gamma-S_c."""
H = 0.05


def _models():
    from yieldphonon.scenes.fcc import fcc_model
    from yieldphonon.scenes.fig2 import paper_model

    return {"fcc": fcc_model(H), "triangular": paper_model()}


def band_paths(quick=False, *, models=None, dgammas=(1e-2, 1e-4), past=1.02, points=None) -> SceneResult:
    """Every branch along the standard path plus Gamma-S_c, at rest, near yield and past it, for two crystals.

    Parameters
    ----------
    models : dict, optional
        ``{"fcc": Model, "triangular": Model}`` (any two; the keys name the panels and the paths of
        :data:`PATHS`, a key not in it takes its model's standard path and Gamma-S_c).
    dgammas : sequence of float
        Delta_gamma below the continuum gamma_c.
    past : float or None
        The strain past yield, as a multiple of gamma_c (None: none).
    points : int, optional
        Points per segment (default 21 quick, 101 full).

    Metrics
    -------
    Per crystal (keys prefixed ``fcc_``, ``triangular_``): ``gamma_c``, ``min_omega`` (per strain, the lowest
    branch's minimum away from Gamma), ``negative_points`` (per strain), ``tick_labels``,
    ``tick_distance``, ``label_k`` (|k| of each labelled point at gamma = 0, 1/d), ``sign_change`` (the
    lowest branch is >= 0 at every strain below yield and < 0 somewhere past it).
    """
    from yieldphonon.numeric.bandpath import band_path, standard_path
    from yieldphonon.numeric.yielding import continuum_yield
    from yieldphonon.outputs import Variable, strain_variables

    models = models or _models()
    points = points or SIZES["quick" if quick else "full"]["points"]
    data, metrics, timings, results = {}, {}, {}, {}
    dg = [None, *map(float, dgammas)] + ([None] if past else [])
    with Timer() as t_all:
        for name, model in models.items():
            with Timer() as t:
                gc = continuum_yield(model).gamma_c
                path = PATHS.get(name) or "|".join(
                    "-".join([a, b]) for a, b in standard_path(model).segments) + "|GAMMA-S_c"
                r0 = band_path(model, gamma=0.0, path=path, points=points)
                r1 = band_path(model, dgamma=list(dgammas), path=path, points=points)
                rp = band_path(model, gamma=past * gc, path=path, points=points) if past else None
            timings[f"{name}_bands"] = t.seconds
            parts = [r for r in (r0, r1, rp) if r is not None]
            W = np.concatenate([r.omega for r in parts])
            strains = [s for r in parts for s in r.strains]
            results[name] = (r0, W, strains, gc)
            pos, lab = r0.ticks()
            away = np.any(r0.q != 0, axis=1)
            wmin = np.where(away, W[..., 0], np.inf).min(axis=1)
            below = [s.gamma * model.sense < gc * model.sense for s in strains]
            metrics.update({
                f"{name}_gamma_c": gc, f"{name}_min_omega": wmin.tolist(),
                f"{name}_negative_points": (W[..., 0] < 0).sum(axis=1).tolist(), f"{name}_tick_labels": lab,
                f"{name}_tick_distance": pos.tolist(),
                f"{name}_label_k": {p: float(np.linalg.norm(q @ model.reciprocal_vectors(0.0)))
                                    for p, q in r0.points.items()},
                f"{name}_sign_change": bool(all(w >= 0 for w, b in zip(wmin, below) if b)
                                            and any(w < 0 for w, b in zip(wmin, below) if not b))})
            data.update({f"omega_{name}": Variable(W, ("strain", f"point_{name}", f"branch_{name}"), "frequency",
                                                   f"{name}: signed omega_j (eqmain:eigenvalue_equation)"),
                         f"distance_{name}": Variable(r0.distance, (f"point_{name}",), "wavenumber",
                                                      f"{name}: distance along the unsheared path"),
                         f"q_{name}": Variable(r0.q, (f"point_{name}", f"dim_{name}"), "1",
                                               f"{name}: reduced coordinates of the b_i"),
                         f"tick_distance_{name}": Variable(pos, (f"tick_{name}",), "wavenumber",
                                                           f"{name}: labelled points"),
                         f"tick_label_{name}": Variable(np.array(lab), (f"tick_{name}",), "1", f"{name}: labels"),
                         f"gamma_{name}": Variable(np.array([s.gamma for s in strains]), ("strain",), "1",
                                                   f"{name}: strain (signed)")})
        data.update({k: v for k, v in strain_variables([0.0] * len(dg), dg).items() if k != "gamma"})
        with style():
            fig = _draw(results, models, dg, past, quick, points)
    first = next(iter(models.values()))
    params = {"dgammas": list(map(float, dgammas)), "past": past, "points": points,
              "paths": {n: PATHS.get(n, "standard|GAMMA-S_c") for n in models},
              "models": [m.label for m in models.values()]}
    return SceneResult("band_paths", TITLE, fig, data, metrics, timings, t_all.seconds, quick, first, params,
                       notes=[f"past yield: gamma = {past:g} gamma_c; the lowest branch is negative on Gamma-S_c"]
                       if past else [])


def _branches(r):
    """Slices of the points of each continuous branch of the path (a break starts a new one)."""
    n = r.segment_nqpoint[0]
    starts = [0] + [i for i in range(1, len(r.segments)) if r.segments[i][0] != r.segments[i - 1][1]]
    ends = starts[1:] + [len(r.segments)]
    return [slice(a * n, b * n) for a, b in zip(starts, ends)]


def _strain_text(dgamma, is_past, past):
    if is_past:
        return rf"$\gamma={past:g}\,\gamma_c$"
    return r"$\gamma=0$" if dgamma is None else rf"$\Delta\gamma={exp_label(dgamma)}$"


def _draw(results, models, dg, past, quick, points):
    from yieldphonon.numeric.bandpath import tex_label

    fig = new_figure(7.0, 3.1)
    axes = np.atleast_1d(fig.subplots(1, len(results), sharey=True))
    letters = "abcdefgh"
    for j, (ax, (name, (r0, W, strains, gc))) in enumerate(zip(axes, results.items())):
        x = r0.distance
        for i in range(len(W)):
            is_past = bool(past) and i == len(W) - 1
            st = {"color": RED, "ls": (0, (4, 1.6)), "lw": 1.1, "zorder": 5} if is_past else strain_style(dg[i])
            for g, sl in enumerate(_branches(r0)):  # no line across a break ("U|K")
                for b in range(W.shape[-1]):
                    first = j == 0 and b == 0 and g == 0
                    ax.plot(x[sl], W[i, sl, b], color=st["color"], ls=st["ls"], lw=st["lw"], zorder=st["zorder"],
                            label=_strain_text(dg[i], is_past, past) if first else None)
        pos, lab = r0.ticks()
        for p in pos[1:-1]:
            ax.axvline(p, color="0.6", lw=0.6, zorder=1)
        ax.axhline(0.0, color="0.3", lw=0.7, zorder=1)
        ax.set_xticks(pos)
        ax.set_xticklabels(["|".join(tex_label(t) for t in s.split("|")) for s in lab])
        ax.set_xlim(float(x[0]), float(x[-1]))
        ax.set_xlabel("wave vector along the path")
        short = "fcc, x$\\parallel$[1$\\bar{1}$0], y$\\parallel$[111]" if name == "fcc" else (
            "triangular (the paper's)" if name == "triangular" else name)
        ax.set_title(f"({letters[j]}) {short}, $h={models[name].h:g}$")
        if past:
            wneg = float(np.min(W[-1, :, 0]))
            note(ax, rf"$\omega_{{\min}}={wneg:.2f}$ past yield", x=0.03, y=0.04, ha="left")
    axes[0].set_ylabel(r"$\omega_j$ (signed)")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside right upper", ncol=1)
    stamp(fig, quick, f"{points} points per segment; labels of the unsheared zone, carried by $F^{{-T}}$; "
                      f"$S_c$: zone boundary along $\\mathbf{{u}}_c$; Hertz contacts")
    return fig
