"""Fig. 4: the collapse omega_- Delta_gamma^{-1} h^{11/4} against k Delta_gamma^{-1/2} h^2 (figmain:dispersion-scaled).

Symbols: the continuum omega_- along theta_c (eqmain:eigenvalue) for several h
and Delta_gamma; black curve: eqmain:scaled_omega, F(x) = x sqrt(c + x^2),
c = sqrt(3/2) 243/4096. Inset: the same data unscaled.

Choice of Delta_gamma: with x up to 10, k = x Delta_gamma^{1/2} / h^2 must stay
in the small-k regime of the expansion (k d << 1), so Delta_gamma is taken
~ 1e-4 h^4 and below for each h (k <= 0.13 here); for larger Delta_gamma the
largest x would reach the zone boundary and the deviation would measure the
Brillouin zone, not the asymptotics.

The deviation from the curve is reported three ways (:func:`yieldphonon.numeric.dispersion.collapse`):
with the paper's leading coefficients, with two terms of the exact h-series,
and with d_gamma Omega_2 and Omega_4 evaluated exactly at each h.
"""

from __future__ import annotations

import numpy as np

from yieldphonon.scenes._plot import (SceneResult, Timer, figure, out_paths, panel_label, save_npz, save_png,
                                      slope_guide, stamp, strain_colour, strain_label, style)

DGAMMAS = {0.02: (1e-11, 1e-12), 0.05: (1e-9, 1e-10, 1e-11), 0.1: (1e-8, 1e-9, 1e-10)}
MARKERS = {0.02: "o", 0.05: "s", 0.1: "^"}


def fig4(out_dir, quick=False, dgammas=None, **opts) -> SceneResult:
    """The scaled dispersion of Fig. 4 and its deviation from eqmain:scaled_omega.

    Metrics
    -------
    ``deviation_leading``, ``deviation_next``, ``deviation_exact``: max over all
    curves and x of |y / y_pred - 1|; ``rms_leading`` ... likewise (rms over x,
    max over curves); ``curves``: per curve h, dgamma, l_c and the three
    deviations.
    """
    from yieldphonon.numeric.dispersion import C_SCALED, collapse

    table = DGAMMAS if dgammas is None else dgammas
    xs = np.logspace(-2, 1, 25 if quick else 60)
    with Timer() as t:
        parts = [collapse(hs=(h,), dgammas=dgs, x=xs) for h, dgs in table.items()]
        h = np.concatenate([p.h for p in parts])
        dg = np.concatenate([p.dgamma for p in parts])
        X = np.concatenate([p.x for p in parts])
        Y = np.concatenate([p.y for p in parts])
        lc = np.concatenate([p.l_c for p in parts])
        keys = list(parts[0].deviation)
        dev = {k: np.concatenate([p.deviation[k] for p in parts]) for k in keys}
        rms = {k: np.concatenate([p.rms[k] for p in parts]) for k in keys}
        curves = {k: np.concatenate([p.curves[k] for p in parts]) for k in keys}
        png, data = out_paths(out_dir, "fig4", "npz")
        save_npz(data, h=h, dgamma=dg, x=X, y=Y, l_c=lc, **{f"curve_{k}": v for k, v in curves.items()},
                 **{f"deviation_{k}": v for k, v in dev.items()}, **{f"rms_{k}": v for k, v in rms.items()})
        with style():
            fig = figure(3.4, 3.0)
            ax = fig.add_subplot()
            for i in range(len(h)):
                ax.loglog(X[i], Y[i], MARKERS.get(float(h[i]), "D"), ms=2.8, mfc="none", mew=0.7,
                          color=strain_colour(dg[i]), label=rf"$h={h[i]:g}$, " + strain_label(1.0, dg[i]))
            xf = np.logspace(-2, 1, 200)
            ax.loglog(xf, xf * np.sqrt(C_SCALED + xf**2), "k-", lw=1.0, label="Eq. (scaled omega)", zorder=5)
            ax.set_xlabel(r"$k\,\Delta\gamma^{-1/2}h^{2}$")
            ax.set_ylabel(r"$\omega_-\,\Delta\gamma^{-1}h^{11/4}$")
            slope_guide(ax, 1.0, 1.5e-2, 2e-2 * np.sqrt(C_SCALED) * 0.25, decades=1.0, where="below")
            slope_guide(ax, 2.0, 1.0, 0.12, decades=0.9, where="below")
            ax.legend(loc="upper left", bbox_to_anchor=(0.0, 0.92), fontsize=4.5, frameon=False, ncol=1,
                      handletextpad=0.3, labelspacing=0.25)
            panel_label(ax, "")
            ins = ax.inset_axes([0.60, 0.10, 0.37, 0.33])
            for i in range(len(h)):
                k = X[i] * np.sqrt(dg[i]) / h[i] ** 2
                w = Y[i] * dg[i] / h[i] ** 2.75
                ins.loglog(k, w, MARKERS.get(float(h[i]), "D"), ms=1.4, mfc="none", mew=0.4, color=strain_colour(dg[i]))
            ins.set_xlabel(r"$kd$", fontsize=5, labelpad=0)
            ins.set_ylabel(r"$\omega_-$", fontsize=5, labelpad=0)
            ins.tick_params(labelsize=4, pad=1)
            ins.xaxis.set_major_locator(_log_locator())
            ins.yaxis.set_major_locator(_log_locator())
            note = "max deviation: leading {:.2g}, next {:.2g}, exact-at-h {:.2g}".format(
                dev["leading"].max(), dev["next"].max(), dev["exact"].max())
            stamp(fig, quick, note=note)
            save_png(fig, png)
    metrics = {f"deviation_{k}": float(v.max()) for k, v in dev.items()}
    metrics.update({f"rms_{k}": float(v.max()) for k, v in rms.items()})
    metrics["curves"] = [{"h": float(h[i]), "dgamma": float(dg[i]), "l_c": float(lc[i]),
                          **{k: float(dev[k][i]) for k in keys}} for i in range(len(h))]
    metrics["k_max"] = float(max((X[i] * np.sqrt(dg[i]) / h[i] ** 2).max() for i in range(len(h))))
    return SceneResult("fig4", png, data, t.seconds, metrics)


def _log_locator():
    from matplotlib.ticker import LogLocator

    return LogLocator(base=10, numticks=4)
