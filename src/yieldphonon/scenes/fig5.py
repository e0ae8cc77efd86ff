r"""Fig. 5 (figmain:dispersion_wca): the WCA crystal of the "Generality" paragraph.

WCA pair potential (epsilon = sigma = m = 1), initial nearest-neighbour
spacing 2^{1/6} - 0.1 (the model's default for ``wca``). The continuum omega_-
along the WCA theta_c for several Delta_gamma (from the WCA continuum
gamma_c), plotted as omega_- Delta_gamma^{-1} against k Delta_gamma^{-1/2};
black: y = x sqrt(A + B x^2), the form of Eq. (A23), with A = -d_gamma Omega_2
and B = Omega_4 exact at the WCA yield point (:func:`yieldphonon.numeric.asymptotics.near_yield`;
there is no h-series for WCA: its spacing is fixed).

The crossover: the two terms balance at x_c = sqrt(A/B) ~ 20 in these units,
not at ~1 as the caption reads; the figure marks x_c and says so. (x_c is
where k equals 1/l_c; the caption's "~1" would need A ~ B.)

Delta_gamma <= 1e-8 keeps k = x Delta_gamma^{1/2} <= 0.1 (the small-k regime)
over x in [0.1, 1000].
"""

from __future__ import annotations

import math

import numpy as np

from yieldphonon.reports.paper import CAPTIONS, eq_ref
from yieldphonon.figures import TITLES
from yieldphonon.scenes._base import SceneResult, Timer, new_figure, style
from yieldphonon.scenes._draw import GREY, exp_label, note, panel_label, slope_guide, stamp, strain_style

__all__ = ["fig5", "wca_model", "DGAMMAS", "SIZES"]

DGAMMAS = (1e-8, 1e-9, 1e-10)
SIZES = {"quick": {"n_x": 30}, "full": {"n_x": 80}}
MARKERS = ("o", "s", "^", "D", "v")


def wca_model():
    """The paper's WCA crystal: triangular, spacing 2^{1/6} - 0.1."""
    from yieldphonon.model import Model

    return Model("triangular", "wca")


def fig5(quick=False, *, model=None, dgammas=DGAMMAS, x=None) -> SceneResult:
    """WCA collapse omega_- Delta_gamma^{-1} against k Delta_gamma^{-1/2} (Fig. 5).

    Metrics
    -------
    ``gamma_c``, ``theta_c``, ``theta_c_over_pi`` (WCA continuum), ``spacing``,
    ``A``, ``B``, ``x_crossover`` = sqrt(A/B) (against the caption's ~1),
    ``deviation_exact`` (max over curves and x of |y / y_pred - 1|),
    ``deviations`` (per Delta_gamma), ``k_max``.
    """
    from yieldphonon.numeric.asymptotics import near_yield
    from yieldphonon.numeric.dispersion import collapse

    model = model or wca_model()
    n_x = SIZES["quick" if quick else "full"]["n_x"]
    xs = np.logspace(-1, 3, n_x) if x is None else np.asarray(x, dtype=float)
    with Timer() as t_all:
        with Timer() as t_ny:
            ny = near_yield(model)
        with Timer() as t_c:
            c = collapse(model, dgammas=tuple(dgammas), x=xs)
        xc = math.sqrt(ny.A / ny.B)
        with style():
            fig = _draw(c, ny, xc, model, quick)
    from yieldphonon.numeric.yielding import continuum_yield
    from yieldphonon.outputs import Variable

    cy = continuum_yield(model)
    data = {"dgamma": Variable(c.dgamma, ("curve",), "1", "Delta_gamma"),
            "x": Variable(c.x, ("curve", "point"), "1", "k Delta_gamma^(-1/2)"),
            "y": Variable(c.y, ("curve", "point"), "1", "omega_- Delta_gamma^(-1)"),
            "y_exact": Variable(c.curves["exact"], ("curve", "point"), "1", "x sqrt(A + B x^2), A and B exact")}
    metrics = {"gamma_c": cy.gamma_c, "theta_c": cy.theta_c, "theta_c_over_pi": cy.theta_c / math.pi,
               "spacing": model.spacing, "A": ny.A, "B": ny.B, "x_crossover": xc,
               "x_crossover_caption": CAPTIONS["fig5"]["crossover"],
               "deviation_exact": float(np.max(c.deviation["exact"])), "k_max": float(c.k_max),
               "deviations": [{"dgamma": float(d), "deviation": float(e)} for d, e in zip(c.dgamma, c.deviation["exact"])]}
    timings = {"gamma_c": cy.seconds, "theta_c": cy.seconds, "A": t_ny.seconds, "B": t_ny.seconds,
               "deviation_exact": t_c.seconds}
    notes = [f"crossover x_c = sqrt(A/B) = {xc:.3g} in units m = d = epsilon = 1, not ~1 as the caption reads"]
    return SceneResult("fig5", TITLES["fig5"], fig, data, metrics, timings,
                       t_all.seconds, quick, model, {"dgammas": list(map(float, dgammas)), "n_x": int(xs.size)},
                       notes=notes)


def _draw(c, ny, xc, model, quick):
    fig = new_figure(3.4, 3.1)
    ax = fig.add_subplot()
    for i in range(len(c.dgamma)):
        st = strain_style(c.dgamma[i])
        ax.loglog(c.x[i], c.y[i], MARKERS[i % len(MARKERS)], ms=3.2, mfc="none", mew=0.7, color=st["color"],
                  label=rf"$\Delta\gamma={exp_label(c.dgamma[i])}$", zorder=3)
    xf = np.logspace(math.log10(np.nanmin(c.x)), math.log10(np.nanmax(c.x)), 200)
    ax.loglog(xf, ny.scaled(xf), "k-", lw=1.0, zorder=5,
              label=r"$x\sqrt{A+Bx^2}$ (%s form)" % eq_ref("eqmain:scaled_omega"))
    ax.axvline(xc, color=GREY, ls=":", lw=1.0, gid="crossover")
    ax.text(xc, 0.05, r" $x_c$", transform=ax.get_xaxis_transform(), color="0.3", va="bottom")
    slope_guide(ax, 1.0, 0.2, 0.2 * math.sqrt(ny.A) / 6, decades=1.0, label="1", where="below")
    slope_guide(ax, 2.0, 60, float(ny.scaled(60.0)) / 10, decades=1.0, label="2", where="below")
    ax.set_xlabel(r"$k\,\Delta\gamma^{-1/2}$")
    ax.set_ylabel(r"$\omega_-\,\Delta\gamma^{-1}$")
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, 0.92))
    panel_label(ax, "WCA")
    dev = float(np.max(c.deviation["exact"]))
    caption = CAPTIONS["fig5"]["crossover"]
    note(ax, f"$A={ny.A:.4g}$, $B={ny.B:.4g}$\n$x_c=\\sqrt{{A/B}}={xc:.3g}$\n(caption: $\\sim${caption})\n"
             f"{len(c.dgamma)} $\\Delta\\gamma$ coincide\n(to {dev:.0e})", x=0.97, y=0.04, ha="right", va="bottom")
    stamp(fig, quick, f"continuum, spacing $2^{{1/6}}-0.1$; $\\theta_c={ny.theta_c / math.pi:.4f}\\pi$")
    return fig
