r"""Fig. 4 (figmain:dispersion-scaled): omega_- Delta_gamma^{-1} h^{11/4} against k Delta_gamma^{-1/2} h^2.

Symbols: the continuum omega_- along theta_c (Eq. (8)) for h = 0.02, 0.05, 0.1
and several Delta_gamma (colour: h; marker: the Delta_gamma of that h); black:
Eq. (A23), y = x sqrt(c + x^2) with the paper's c = sqrt(3/2) 243/4096. The
powers 2 and 11/4 come from the leading powers of the committed series
(:func:`yieldphonon.numeric.series.collapse_powers`). Inset (upper left, clear
of the slope guides): the same data unscaled. Lower panel: |y / y_pred - 1|
at the smallest Delta_gamma of each h, for three predictions (the paper's
leading coefficients, two terms of the exact series, and -d_gamma Omega_2,
Omega_4 exact at h), :func:`yieldphonon.numeric.dispersion.collapse`.

Choice of Delta_gamma: with x up to 10, k = x Delta_gamma^{1/2} / h^2 must stay
in the small-k regime (k d << 1), so Delta_gamma ~ 1e-4 h^4 and below for each
h (k <= 0.13 here); larger Delta_gamma would reach the zone boundary, where
the deviation measures the zone, not the asymptotics.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from yieldphonon.reports.paper import eq_ref, printed_value
from yieldphonon.figures import TITLES
from yieldphonon.scenes._base import SceneResult, Timer, collapse_axes, style
from yieldphonon.scenes._draw import exp_label, panel_label, slope_guide, stamp
from yieldphonon.scenes.fig2 import paper_model

__all__ = ["fig4", "DGAMMAS", "SIZES", "H_COLOURS"]

DGAMMAS = {0.02: (1e-11, 1e-12), 0.05: (1e-9, 1e-10, 1e-11), 0.1: (1e-8, 1e-9, 1e-10)}
"""Fig. 4's Delta_gamma per h (~1e-4 h^4 and below keeps k in the small-k regime)."""
SIZES = {"quick": {"n_x": 25}, "full": {"n_x": 60}}
H_COLOURS = ("#0072B2", "#009E73", "#D55E00", "#CC79A7", "#E69F00")
MARKERS = ("o", "s", "^", "D", "v")
HOW = {"leading": ("-", "paper's coefficients"), "next": ((0, (4, 1.5)), "two series terms"),
       "exact": ((0, (1, 1.2)), "exact at $h$")}


def fig4(quick=False, *, model=None, dgammas=None, x=None) -> SceneResult:
    """The scaled dispersion of Fig. 4 and its deviation from Eq. (A23), three ways.

    Parameters
    ----------
    model : Model, optional
        The paper's crystal (any h; the h of each curve comes from ``dgammas``).
    dgammas : dict of h -> sequence of Delta_gamma, optional
        Default :data:`DGAMMAS`.
    x : array_like, optional
        Scaled wave numbers (default log-spaced in [0.01, 10]).

    Metrics
    -------
    ``deviation_leading``, ``deviation_next``, ``deviation_exact``: max over all
    curves and x of |y / y_pred - 1|; ``rms_*`` likewise (rms over x, max over
    curves); ``curves``: per curve h, dgamma, l_c and the three deviations;
    ``k_max``; ``powers`` (x and y powers of h, derived); ``c_paper`` and
    ``x_crossover_paper`` = sqrt(c) (the caption's crossover "~ 1").
    """
    from yieldphonon.numeric.dispersion import collapse, power_text

    table = DGAMMAS if dgammas is None else {float(h): tuple(v) for h, v in dgammas.items()}
    model = model or paper_model()
    n_x = SIZES["quick" if quick else "full"]["n_x"]
    xs = np.logspace(-2, 1, n_x) if x is None else np.asarray(x, dtype=float)
    with Timer() as t_all:
        with Timer() as t_c:
            c = collapse(model, hs=tuple(table), dgammas=table, x=xs)
        c_paper = -float(printed_value("dgamma_Omega2", "-3/2"))
        with style():
            fig = _draw(c, c_paper, quick)
    px, py = c.powers
    data = c.variables()
    keys = list(c.deviation)
    metrics: dict[str, Any] = {f"deviation_{k}": float(np.max(c.deviation[k])) for k in keys}
    metrics.update({f"rms_{k}": float(np.max(c.rms[k])) for k in keys})
    metrics["curves"] = [{"h": float(c.h[i]), "dgamma": float(c.dgamma[i]), "l_c": float(c.l_c[i]),
                          "l_c_paper": float(c.h[i] ** 2 / math.sqrt(c.dgamma[i])),
                          **{k: float(c.deviation[k][i]) for k in keys}} for i in range(len(c.h))]
    metrics.update(k_max=float(c.k_max), powers=[power_text(px), power_text(py)], c_paper=c_paper,
                   x_crossover_paper=math.sqrt(c_paper))
    timings = {f"deviation_{k}": t_c.seconds for k in keys}
    params = {"dgammas": {str(h): list(v) for h, v in table.items()}, "n_x": int(xs.size), "x_range": [float(xs[0]),
                                                                                                        float(xs[-1])]}
    return SceneResult("fig4", TITLES["fig4"], fig, data,
                       metrics, timings, t_all.seconds, quick, model, params)


def _draw(c, c_paper, quick):
    from yieldphonon.numeric.dispersion import power_text

    fig, ax, axr, lax = collapse_axes(5.6, (3.0, 1.45, 1.1))
    px, py = c.powers
    hs = list(dict.fromkeys(float(h) for h in c.h))
    colour = {h: H_COLOURS[i % len(H_COLOURS)] for i, h in enumerate(hs)}
    rank = {}
    for i in range(len(c.h)):
        h = float(c.h[i])
        r = rank.setdefault(h, [])
        r.append(i)
        ax.loglog(c.x[i], c.y[i], MARKERS[(len(r) - 1) % len(MARKERS)], ms=3.2, mfc="none", mew=0.7, color=colour[h],
                  label=rf"${h:g},\,{exp_label(c.dgamma[i])}$", zorder=3)
    xf = np.logspace(math.log10(np.nanmin(c.x)), math.log10(np.nanmax(c.x)), 200)
    ax.loglog(xf, xf * np.sqrt(c_paper + xf**2), "k-", lw=1.0, zorder=5, label=eq_ref("eqmain:scaled_omega"))
    xlabel = r"$k\,\Delta\gamma^{-1/2}h^{%s}$" % power_text(px)
    ax.set_xlabel(xlabel, labelpad=1)
    ax.set_ylabel(r"$\omega_-\,\Delta\gamma^{-1}h^{%s}$" % power_text(py))
    slope_guide(ax, 1.0, 0.015, 0.015 * math.sqrt(c_paper) / 5, decades=0.9, label="1", where="below")
    slope_guide(ax, 2.0, 1.2, 1.2**2 / 6, decades=0.8, label="2", where="below")
    panel_label(ax, "", x=0.03)
    # inset: the unscaled data, in the empty upper-left corner (clear of both slope guides)
    ins = ax.inset_axes([0.20, 0.58, 0.34, 0.36])
    for i in range(len(c.h)):
        h = float(c.h[i])
        k = c.x[i] * np.sqrt(c.dgamma[i]) / h**px
        w = c.y[i] * c.dgamma[i] / h**py
        ins.loglog(k, w, MARKERS[rank[h].index(i) % len(MARKERS)], ms=1.6, mfc="none", mew=0.4, color=colour[h])
    ins.set_xlabel(r"$kd$", labelpad=0)
    ins.set_ylabel(r"$\omega_-$", labelpad=1)
    from matplotlib.ticker import LogLocator, NullFormatter

    for a in (ins.xaxis, ins.yaxis):
        a.set_major_locator(LogLocator(base=10, numticks=3))
        a.set_minor_formatter(NullFormatter())
    ins.tick_params(which="minor", length=0)
    # residuals at the smallest Delta_gamma of each h
    for h in hs:
        i = rank[h][-1]
        for how, (ls, text) in HOW.items():
            if how not in c.curves:
                continue
            dev = np.abs(c.y[i] / c.curves[how][i] - 1)
            axr.loglog(c.x[i], np.where(dev > 0, dev, np.nan), color=colour[h], ls=ls, lw=1.0,
                       label=text if h == hs[-1] else None)
    axr.set_xlabel(xlabel)
    axr.set_ylabel(r"$|y/y_{\rm pred}-1|$")
    lo, hi = axr.get_ylim()
    axr.set_ylim(lo, hi * 8)
    h1, l1 = ax.get_legend_handles_labels()
    kw = dict(fontsize=8, title_fontsize=8, borderaxespad=0.0, handletextpad=0.3, columnspacing=0.8,
              labelspacing=0.25, alignment="left")
    lax.add_artist(lax.legend(h1, l1, loc="upper left", ncol=2, title=r"symbols: $h,\ \Delta\gamma$", **kw))
    lax.legend(*axr.get_legend_handles_labels(), loc="upper right", handlelength=2.2,
               title=r"lower: at the smallest $\Delta\gamma$", **kw)
    stamp(fig, quick, "continuum, triangular hertz; colour: h\nthe symbols of each h fall on one curve")
    return fig
