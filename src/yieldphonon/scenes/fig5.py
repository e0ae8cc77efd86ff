"""Fig. 5: the WCA crystal of the "Generality" paragraph (figmain:dispersion_wca).

WCA pair potential (epsilon = sigma = m = 1, the numeric layer's ``"wca"``),
initial nearest-neighbour spacing 2^{1/6} - 0.1 (h = 1 - spacing < 0: WCA
particles are not overlapping discs). The continuum omega_- along the WCA
theta_c for several Delta_gamma (from the WCA continuum gamma_c), plotted as
omega_- Delta_gamma^{-1} against k Delta_gamma^{-1/2}; black curve:
y = x sqrt(A + B x^2) with A = -d_gamma Omega_2 and B = Omega_4 evaluated exactly
at the WCA yield point from the generated kernels (there is no h-series for
WCA: its spacing is fixed).

Delta_gamma <= 1e-8 keeps k = x Delta_gamma^{1/2} <= 0.1 (small-k regime)
over x in [0.1, 1000]; the WCA crossover sits at x_c = sqrt(A / B) ~ 20, not
at ~1 as the caption reads (in these units).
"""

from __future__ import annotations

import math

import numpy as np

from yieldphonon.scenes._plot import (SceneResult, Timer, figure, out_paths, panel_label, save_npz, save_png,
                                      slope_guide, stamp, strain_colour, strain_label, style)

DGAMMAS = (1e-8, 1e-9, 1e-10)
MARKERS = ("o", "s", "^", "D", "v")


def fig5(out_dir, quick=False, dgammas=DGAMMAS, **opts) -> SceneResult:
    """WCA collapse omega_- Delta_gamma^{-1} against k Delta_gamma^{-1/2} (Fig. 5).

    Metrics
    -------
    ``gamma_c``, ``theta_c`` (WCA continuum), ``spacing`` (2^{1/6} - 0.1),
    ``A``, ``B``, ``x_crossover`` = sqrt(A/B), ``deviation_exact`` (max over
    curves and x of |y / y_pred - 1|), ``deviations`` (per Delta_gamma).
    """
    from yieldphonon.numeric import gamma_c_continuum
    from yieldphonon.numeric.dispersion import along_theta_c, exact_coefficients
    from yieldphonon.numeric.kernels import load

    h = float(load("wca").DEFAULT_H)
    xs = np.logspace(-1, 3, 30 if quick else 80)
    with Timer() as t:
        cy = gamma_c_continuum(h, "wca")
        co = exact_coefficients(h, "wca")
        A, B = co["A"], co["B"]
        X, Y, DG = [], [], []
        for dg in dgammas:
            r = along_theta_c(h, dgamma=dg, k=xs * math.sqrt(dg), potential="wca")
            d_real = float(r["dgamma"][0])
            k = xs * math.sqrt(dg)
            X.append(k / math.sqrt(d_real))
            Y.append(r["omega_minus"][0] / d_real)
            DG.append(d_real)
        X, Y, DG = np.array(X), np.array(Y), np.array(DG)
        pred = X * np.sqrt(A + B * X**2)
        dev = np.max(np.abs(Y / pred - 1), axis=1)
        png, data = out_paths(out_dir, "fig5", "npz")
        save_npz(data, x=X, y=Y, dgamma=DG, y_exact=pred, A=A, B=B, gamma_c=cy.gamma_c, theta_c=cy.theta_c,
                 spacing=1 - h, h=h)
        with style():
            fig = figure(3.4, 2.8)
            ax = fig.add_subplot()
            for i in range(len(DG)):
                ax.loglog(X[i], Y[i], MARKERS[i % len(MARKERS)], ms=2.8, mfc="none", mew=0.7,
                          color=strain_colour(DG[i]), label=strain_label(1.0, DG[i]))
            xf = np.logspace(-1, 3, 200)
            ax.loglog(xf, xf * np.sqrt(A + B * xf**2), "k-", lw=1.0, zorder=5,
                      label=r"$x\sqrt{A+Bx^2}$ (exact $A$, $B$)")
            xc = math.sqrt(A / B)
            ax.axvline(xc, color="0.6", ls=":", lw=0.8)
            ax.text(xc, 0.03, r" $\sqrt{A/B}$", transform=ax.get_xaxis_transform(), fontsize=6, color="0.4")
            slope_guide(ax, 1.0, 0.2, 0.2 * math.sqrt(A) / 5, decades=1.0, where="below")
            slope_guide(ax, 2.0, 60, 60 * math.sqrt(A + B * 3600) / 8, decades=1.0, where="below")
            ax.set_xlabel(r"$k\,\Delta\gamma^{-1/2}$")
            ax.set_ylabel(r"$\omega_-\,\Delta\gamma^{-1}$")
            ax.legend(loc="upper left", bbox_to_anchor=(0.0, 0.92), fontsize=5.5, frameon=False)
            panel_label(ax, "WCA")
            ax.text(0.97, 0.30, rf"spacing $2^{{1/6}}-0.1$" "\n" rf"$\gamma_c={cy.gamma_c:.6f}$" "\n"
                    rf"$\theta_c={cy.theta_c / math.pi:.4f}\pi$", transform=ax.transAxes, fontsize=6, ha="right")
            stamp(fig, quick, note=f"A = {A:.4g}, B = {B:.4g}; max deviation {dev.max():.2g}")
            save_png(fig, png)
    return SceneResult("fig5", png, data, t.seconds, {
        "gamma_c": cy.gamma_c, "theta_c": cy.theta_c, "theta_c_over_pi": cy.theta_c / math.pi, "spacing": 1 - h,
        "A": A, "B": B, "x_crossover": math.sqrt(A / B), "deviation_exact": float(dev.max()),
        "deviations": [{"dgamma": float(d), "deviation": float(e)} for d, e in zip(DG, dev)]})
