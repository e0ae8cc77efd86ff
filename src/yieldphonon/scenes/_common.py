r"""Scene builders shared by the 2D paper figures and their 3D fcc analogues.

:func:`angular_scene` (Figs. 3b), :func:`line_scene` (3c) and
:func:`vdos_scene` (3d) take any model: in 2D the angle is the polar angle
theta and the soft direction theta_c; in 3D the angle is measured from u_c
in the plane of u_c and the widest soft valley
(:func:`yieldphonon.numeric.dispersion.map_plane`). Delta_gamma is measured
from the continuum gamma_c, as in the paper.
"""

from __future__ import annotations

import math

import numpy as np

from yieldphonon.scenes._base import SceneResult, Timer, new_figure, style
from yieldphonon.scenes._draw import (coinciding, exp_label, finite_limits, mark_vertical, note, panel_label, slope_guide,
                                      stamp, strain_label, strain_style)

__all__ = ["angular_scene", "line_scene", "vdos_scene", "law_applies"]


def _strain_names(dgammas):
    return [strain_label(None)] + [strain_label(d) for d in dgammas]


# --------------------------------------------------------------------------- #
# omega_-/k against the angle (Fig. 3b and its 3D analogue)
# --------------------------------------------------------------------------- #
def angular_scene(name, title, model, quick, *, k, dgammas, n_angle, n_fine, panel="(b)", width=7.0, height=2.7):
    """omega_-/k against the angle at several k and strains; the soft direction marked; coinciding curves noted."""
    from yieldphonon.numeric.asymptotics import near_yield
    from yieldphonon.numeric.dispersion import angular
    from yieldphonon.numeric.yielding import continuum_yield

    d = model.dim
    with Timer() as t_all:
        cy = continuum_yield(model)
        ny = near_yield(model)
        if d == 2:
            centre = cy.theta_c
            base = np.linspace(0.0, np.pi, n_angle)[1:-1]
        else:
            centre = 0.0
            base = np.linspace(-np.pi / 2, np.pi / 2, n_angle)
        ang = np.unique(np.concatenate([base, centre + np.linspace(-0.02, 0.02, n_fine)]))
        with Timer() as t_scan:
            a0 = angular(model, k=k, gamma=0.0, angles=ang)
            a1 = angular(model, k=k, dgamma=list(dgammas), angles=ang)
        R = np.concatenate([a0["omega_over_k"], a1["omega_over_k"]])  # (strain, k, angle)
        strains = a0["strains"] + a1["strains"]
        dg = np.array([math.nan] + [s.dgamma for s in a1["strains"]])
        gam = np.array([s.gamma for s in strains])
        labels = _strain_names(dgammas)
        jmin = np.argmin(R, axis=-1)  # (strain, k)
        ang_min = ang[jmin]
        # the dip at the soft direction against omega_-/k = sqrt(A dg + B k^2) (Eq. (A19), Delta_theta = 0)
        jc = int(np.argmin(np.abs(ang - centre)))
        pred = np.sqrt(ny.A * dg[-1] + ny.B * np.asarray(k) ** 2)
        dip_ratio = (R[-1, :, jc] / pred).tolist()
        same = [coinciding([R[i, j] for i in range(1, len(R))], labels[1:]) for j in range(len(k))]
        same_plain = [coinciding([R[i, j] for i in range(1, len(R))], [f"Delta_gamma = {v:g}" for v in dgammas])
                      for j in range(len(k))]
        with style():
            fig = _draw_angular(ang, np.asarray(k), R, dg, labels, centre, d, same, quick, panel, width, height, model)
    from yieldphonon.outputs import Variable, strain_variables

    what_ang = "polar angle theta of k" if d == 2 else "angle of k from u_c in the map plane"
    data = {"angle": Variable(ang, ("angle",), "rad", what_ang),
            "k": Variable(np.asarray(k, float), ("k",), "wavenumber", "wave number"),
            "omega_over_k": Variable(R, ("strain", "k", "angle"), "velocity", "omega_-/k (signed)"),
            **strain_variables(gam, [None, *dgammas], dg)}
    metrics = {"gamma_c": cy.gamma_c, "soft_direction": cy.u_c.tolist(),
               "angle_min": ang_min.tolist(), "angle_min_near": float(ang_min[-1, 0]),
               "dip_ratio": dip_ratio, "coinciding": [[list(p) for p in s] for s in same_plain]}
    if d == 2:
        metrics.update(theta_c=cy.theta_c, theta_c_over_pi=cy.theta_c / np.pi,
                       theta_min_over_pi=float(ang_min[-1, 0] / np.pi))
    timings = {"gamma_c": cy.seconds, "theta_c": cy.seconds, "scan": t_scan.seconds}
    notes = [f"k d = {kv:g}: {a} and {b} coincide (to 2 %); {b} is drawn solid, {a} dashed on top"
             for kv, s in zip(k, same_plain) for a, b in s]
    params = {"k": list(map(float, k)), "dgammas": list(map(float, dgammas)), "n_angle": int(ang.size)}
    return SceneResult(name, title, fig, data, metrics, timings, t_all.seconds, quick, model, params, notes=notes)


def _draw_angular(ang, k, R, dg, labels, centre, d, same, quick, panel, width, height, model):
    from matplotlib.ticker import NullFormatter

    fig = new_figure(width, height)
    axes = fig.subplots(1, len(k), sharey=True)  # one scale: how deep the dip is at each k reads across the panels
    axes = np.atleast_1d(axes)
    x = ang / np.pi
    for j, (ax, kv) in enumerate(zip(axes, k)):
        for i in range(len(R)):
            st = strain_style(dg[i])
            ax.semilogy(x, np.where(R[i, j] > 0, R[i, j], np.nan), color=st["color"], ls=st["ls"], lw=st["lw"],
                        zorder=st["zorder"], label=labels[i])
        mark_vertical(ax, centre / np.pi, r"$\theta_c$" if d == 2 else r"$\mathbf{u}_c$", text_y=0.9,
                      gid="soft-direction")
        ax.set_xlabel(r"$\theta/\pi$" if d == 2 else r"angle from $\mathbf{u}_c$ $/\pi$")
        ax.set_title(rf"$kd={kv:g}$")
        ax.set_xlim(x.min(), x.max())
        ax.yaxis.set_minor_formatter(NullFormatter())
        if same[j]:
            a, b = same[j][0]
            note(ax, f"{a} and ${b.split('=')[-1]}\ncoincide (2 %)", x=0.03, y=0.04, ha="left")
    axes[0].set_ylabel(r"$\omega_-/k$")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside right upper", ncol=1)
    panel_label(axes[0], panel, outside=True)
    where = f"continuum, {model.label}" if d == 2 else f"continuum, {model.label}; map plane: u_c and the widest valley"
    stamp(fig, quick, where)
    return fig


# --------------------------------------------------------------------------- #
# omega_- along the soft direction (Fig. 3c)
# --------------------------------------------------------------------------- #
def line_scene(name, title, model, quick, *, n_k, dgammas, panel="(c)", width=3.4, height=3.3):
    """omega_- against k along u_c (log-log) with the slopes 1 and 2 and each curve's crossover k = 1/l_c."""
    from yieldphonon.numeric.asymptotics import near_yield
    from yieldphonon.numeric.dispersion import along_soft_direction

    with Timer() as t_all:
        ny = near_yield(model)
        kk = np.logspace(-4, math.log10(math.pi), n_k)
        with Timer() as t_line:
            r0 = along_soft_direction(model, k=kk, gamma=0.0)
            r1 = along_soft_direction(model, k=kk, dgamma=list(dgammas))
        W = np.concatenate([r0["omega_minus"], r1["omega_minus"]])
        strains = r0["strains"] + r1["strains"]
        dg = np.array([math.nan] + [s.dgamma for s in r1["strains"]])
        gam = np.array([s.gamma for s in strains])
        labels = _strain_names(dgammas)

        def slope(w, lo, hi):
            m = (kk >= lo) & (kk <= hi) & (w > 0)
            return float(np.polyfit(np.log(kk[m]), np.log(w[m]), 1)[0])

        s0 = slope(W[0], 1e-4, 1e-3)
        s1 = slope(W[-1], 3e-2, 2e-1)
        kx = 1.0 / ny.l_c(dg[1:])  # crossover wave numbers sqrt(A dg / B)
        with style():
            fig = _draw_line(kk, W, dg, labels, kx, ny, model, quick, panel, width, height)
    from yieldphonon.outputs import Variable, strain_variables

    data = {"k": Variable(kk, ("k",), "wavenumber", "wave number along u_c"),
            "omega_minus": Variable(W, ("strain", "k"), "frequency", "omega_- along u_c (signed)"),
            **strain_variables(gam, [None, *dgammas], dg),
            "k_crossover": Variable(kx, ("near",), "wavenumber", "1/l_c = sqrt(A Delta_gamma / B)"),
            "direction": Variable(r0["direction"], ("dim",), "1", "u_c")}
    metrics = {"slope_small_k_gamma0": s0, "slope_small_k_near": s1, "k_crossover": kx.tolist(), "A": ny.A,
               "B": ny.B, "direction": r0["direction"].tolist(), "dgammas": list(map(float, dgammas))}
    if ny.theta_c is not None:
        metrics["theta_c_over_pi"] = ny.theta_c / math.pi
    timings = {"slope_small_k_gamma0": t_line.seconds, "slope_small_k_near": t_line.seconds}
    return SceneResult(name, title, fig, data, metrics, timings, t_all.seconds, quick, model,
                       {"n_k": n_k, "dgammas": list(map(float, dgammas)), "slope_windows": [[1e-4, 1e-3], [3e-2, 2e-1]]})


def _draw_line(kk, W, dg, labels, kx, ny, model, quick, panel, width, height):
    fig = new_figure(width, height)
    ax = fig.add_subplot()
    for i in range(len(W)):
        st = strain_style(dg[i])
        ax.loglog(kk, np.where(W[i] > 0, W[i], np.nan), color=st["color"], ls=st["ls"], lw=st["lw"],
                  zorder=st["zorder"], label=labels[i])
    first = True
    for i, kc in enumerate(kx, 1):
        if kk[0] <= kc <= kk[-1]:
            y = float(np.interp(math.log(kc), np.log(kk), W[i]))
            ax.plot([kc], [y], "o", ms=3.8, mfc="white", mec="k", mew=0.9, zorder=6,
                    gid="crossover", label=r"$k=1/l_c=\sqrt{A\Delta\gamma/B}$" if first else None)
            first = False
    ax.set_xlabel(r"$kd$ along $\theta_c$" if model.dim == 2 else r"$kd$ along $\mathbf{u}_c$")
    ax.set_ylabel(r"$\omega_-$")
    slope_guide(ax, 1.0, 1.5e-4, W[-1, 0] / 8, decades=1.3, label="1", where="below")
    j = int(np.searchsorted(kk, 3e-2))
    slope_guide(ax, 2.0, 3e-2, W[-1, j] / 12, decades=1.0, label="2", where="below")
    lo, hi = finite_limits(W, positive=True)
    ax.set_ylim(bottom=max(lo, 1e-12) / 60, top=hi * 30)
    hs, ls = ax.get_legend_handles_labels()
    cross = [i for i, lab in enumerate(ls) if lab.startswith("$k=1/l_c")]
    leg = ax.legend([h for i, h in enumerate(hs) if i not in cross], [lab for i, lab in enumerate(ls) if i not in cross],
                    loc="upper left", bbox_to_anchor=(0.0, 0.91))
    if cross:
        ax.add_artist(leg)
        ax.legend([hs[cross[0]]], [ls[cross[0]]], loc="lower right")
    panel_label(ax, panel)
    stamp(fig, quick, f"continuum, {model.label}")
    return fig


# --------------------------------------------------------------------------- #
# VDOS (Fig. 3d)
# --------------------------------------------------------------------------- #
def law_applies(ny, dgamma, fit_range):
    """Whether D ~ C omega^p (at gamma_c) applies in ``fit_range`` at ``dgamma``: the crossover frequency
    sqrt(2) A Delta_gamma / sqrt(B) of the soft line lies below the window (a factor 3); False at gamma = 0."""
    if dgamma is None or not np.isfinite(dgamma):
        return False
    w_x = math.sqrt(2.0) * ny.A * dgamma / math.sqrt(ny.B)
    return bool(w_x < fit_range[0] / 3)


ADAPTIVE_OMEGA = (1e-6, 3e-2)
"""The frequencies of the adaptive count drawn beside the grids (at gamma_c itself)."""


def vdos_scene(name, title, model, quick, *, cells, dgammas, method, bins, paper_law=None, panel="(d)",
               min_counts=20, width=3.4, height=3.6):
    """D(omega) at gamma = 0 and near yield, the Debye and near-yield slopes, the law C omega^p and D / law,
    and D at gamma_c itself from rays and adaptive quadrature down to omega = 1e-6 (with its error band):
    the regime of the law, below every grid's resolution.

    ``paper_law`` = (C, p, label): a second law to compare with (the paper's printed Eq. (A27) in 2D).
    """
    from yieldphonon.numeric.asymptotics import near_yield
    from yieldphonon.numeric.strain import resolve_strain
    from yieldphonon.numeric.vdos import vdos

    d = model.dim
    with Timer() as t_all:
        ny = near_yield(model)
        law = (ny.vdos_C, ny.vdos_exponent)
        runs, dgs, realised = [], [None] + list(dgammas), []
        for dgv in dgs:
            st = None if dgv is None else resolve_strain(model, dgamma=dgv)
            g = 0.0 if st is None else st.gamma
            realised.append(None if st is None else st.dgamma)
            runs.append(vdos(model, g, cells=cells, method=method, bins=bins,
                             law=None if dgv is None else (paper_law[:2] if paper_law else law)))
        rows = []
        for dgv, r in zip(dgs, runs):
            ok = law_applies(ny, dgv, r.fit_range)
            row = {"dgamma": dgv, "gamma": r.gamma, "exponent": r.low_omega_exponent, "fit_range": list(r.fit_range),
                   "negative_modes": int(r.negative_modes), "modes": int(r.modes), "seconds": r.seconds,
                   "law_applies": ok, "ratio_exact": None, "ratio_paper": None}
            if ok and r.prefactor_ratio is not None:
                if paper_law:
                    row["ratio_paper"] = float(r.prefactor_ratio)
                    row["ratio_exact"] = float(r.prefactor_ratio * paper_law[0] / ny.vdos_C)
                else:
                    row["ratio_exact"] = float(r.prefactor_ratio)
            rows.append(row)
        n = int(np.round(runs[0].k_points ** (1 / d)))
        w_res = resolution(model, ny, n)
        same = _coinciding_vdos(runs, dgs, min_counts, w_res)
        with Timer() as t_ad:
            ad = vdos(model, resolve_strain(model, dgamma=0.0, zero_ok=True).gamma, method="adaptive",
                      omega=np.geomspace(*ADAPTIVE_OMEGA, 6 if quick else 10), rtol=1e-3)
        with style():
            fig = _draw_vdos(runs, dgs, rows, ny, paper_law, model, w_res, method, quick, panel, min_counts,
                             width, height, same, ad)
    from yieldphonon.outputs import Variable, strain_variables

    data = {"omega": Variable(np.array([r.omega for r in runs]), ("strain", "bin"), "frequency", "bin centres"),
            "omega_edges": Variable(np.array([r.omega_edges for r in runs]), ("strain", "edge"), "frequency",
                                    "logarithmic bin edges"),
            "D": Variable(np.array([r.D for r in runs]), ("strain", "bin"), "inverse_frequency", "VDOS D(omega)"),
            "counts": Variable(np.array([r.counts for r in runs]), ("strain", "bin"), "1", "modes per bin"),
            **strain_variables([r.gamma for r in runs], dgs, realised)}
    near = rows[-1]
    D_ratio = ad.D / (ny.vdos_C * ad.omega ** ny.vdos_exponent)
    data["omega_adaptive"] = Variable(ad.omega, ("adaptive",), "frequency", "frequencies of the adaptive count")
    data["D_adaptive"] = Variable(ad.D, ("adaptive",), "inverse_frequency", "D(omega) at gamma_c, rays")
    data["D_adaptive_error"] = Variable(ad.D_error, ("adaptive",), "inverse_frequency", "its error estimate")
    metrics = {"adaptive": {"omega": ad.omega.tolist(), "D_ratio": D_ratio.tolist(),
                            "D_ratio_error": (ad.D_error / (ny.vdos_C * ad.omega ** ny.vdos_exponent)).tolist(),
                            "N_ratio": None if ad.ratio is None else ad.ratio.tolist(), "correction": ad.correction,
                            "seconds": ad.seconds},
               "adaptive_ratio_lowest": float(D_ratio[0]),
               "cells": n, "omega_resolution": w_res, "modes": int(runs[0].modes), "method": method, "strains": rows,
               "exponent_gamma0": rows[0]["exponent"], "exponent_near": near["exponent"],
               "ratio_exact_near": near["ratio_exact"], "ratio_paper_near": near["ratio_paper"],
               "law_C": ny.vdos_C, "law_p": ny.vdos_exponent, "debye_exponent": d - 1,
               "negative_modes": int(sum(r["negative_modes"] for r in rows))}
    if paper_law:
        metrics["paper_law_C"] = paper_law[0]
    timings = {"adaptive_ratio_lowest": t_ad.seconds, "exponent_gamma0": runs[0].seconds, "exponent_near": runs[-1].seconds,
               "ratio_exact_near": runs[-1].seconds, "ratio_paper_near": runs[-1].seconds}
    params = {"cells": n, "method": method, "bins": bins, "dgammas": list(map(float, dgammas)),
              "law": "near_yield(model): C omega^p at gamma_c, exact at h"}
    metrics["coinciding"] = [[f"Delta_gamma = {a:g}", f"Delta_gamma = {b:g}"] for a, b in same]
    notes = [f"D(omega) at Delta_gamma = {a:g} and {b:g} look the same above the grid resolution (half the bins "
             f"within 5 %); {a:g} is dashed and drawn over {b:g}" for a, b in same]
    return SceneResult(name, title, fig, data, metrics, timings, t_all.seconds, quick, model, params, notes=notes)


def _coinciding_vdos(runs, dgs, min_counts, w_res, rtol=0.05):
    """Pairs of Delta_gamma whose D(omega) look the same: above ``w_res`` half the bins agree to ``rtol`` and
    80 % to 2 ``rtol`` (on a log axis spanning decades that is within the line width)."""
    out = []
    for i in range(1, len(runs)):
        for j in range(i + 1, len(runs)):
            a, b = runs[i], runs[j]
            ma = (a.counts >= min_counts) & (a.omega >= w_res) & (a.D > 0)
            mb = (b.counts >= min_counts) & (b.omega >= w_res) & (b.D > 0)
            if np.count_nonzero(ma) < 3 or np.count_nonzero(mb) < 3:
                continue
            w = a.omega[ma]
            w = w[(w >= b.omega[mb][0]) & (w <= b.omega[mb][-1])]
            if w.size < 3:
                continue
            da = np.interp(np.log(w), np.log(a.omega[ma]), np.log(a.D[ma]))
            db = np.interp(np.log(w), np.log(b.omega[mb]), np.log(b.D[mb]))
            rel = np.abs(np.expm1(da - db))
            if float(np.median(rel)) < rtol and float(np.quantile(rel, 0.8)) < 2 * rtol:
                out.append((dgs[i], dgs[j]))
    return out


def resolution(model, ny, n):
    """The lowest frequency an N-cell grid resolves near yield: sqrt(kappa_min / 2) |b|_min / N.

    The transverse dispersion of the soft line is omega^2 = (kappa_a / 2) k_perp^2
    (kappa_a the curvatures of Omega_2 on the unit sphere, Eq. (A24) in 2D), and
    the grid spacing is |b_i| / N.
    """
    b = np.min(np.linalg.norm(model.reciprocal_vectors(0.0), axis=1))
    return float(math.sqrt(float(np.min(ny.curvatures)) / 2) * b / n)


def _draw_vdos(runs, dgs, rows, ny, paper_law, model, w_res, method, quick, panel, min_counts, width, height, same,
               ad):
    fig = new_figure(width, height)
    ax, axr = fig.subplots(2, 1, sharex=True, height_ratios=(3, 1.3))
    d = model.dim
    on_top = {x for x, _ in same}  # of two coinciding strains the first is dashed and drawn over the second
    for dgv, r in zip(dgs, runs):
        st = strain_style(dgv)
        if dgv in on_top:
            st.update(ls=(0, (3.2, 1.6)), zorder=4)
        m = r.counts >= min_counts  # bins with too few modes for a density are not drawn
        ax.loglog(r.omega[m], r.D[m], color=st["color"], ls=st["ls"], lw=st["lw"], zorder=st["zorder"],
                  label=strain_label(dgv))
    near = runs[-1]
    m = near.counts >= min_counts
    w_lo, w_hi = float(near.omega[m][0]), float(near.omega[m][-1])
    wg = np.logspace(math.log10(min(w_lo, float(ad.omega[0]))), math.log10(w_hi) - 0.3, 60)
    p = ny.vdos_exponent
    ax.loglog(wg, ny.vdos_C * wg**p, color="k", ls=(0, (4, 2)), lw=0.9, zorder=5,
              label=(r"$C\omega^{%s}$, $C$ exact at $h$" % _pstr(p)))
    if paper_law:
        ax.loglog(wg, paper_law[0] * wg ** paper_law[1], color="0.5", ls=":", lw=1.0, zorder=5, label=paper_law[2])
    law_ad = ny.vdos_C * ad.omega**p
    ax.loglog(ad.omega, ad.D, color="k", marker="o", ms=2.2, lw=0.8, zorder=6, label=r"rays at $\gamma_c$")
    axr.fill_between(ad.omega, (ad.D - ad.D_error) / law_ad, (ad.D + ad.D_error) / law_ad, color="0.6", lw=0,
                     zorder=1)
    axr.semilogx(ad.omega, ad.D / law_ad, color="k", marker="o", ms=2.2, lw=0.8, zorder=6)
    r0 = runs[0]
    j = int(np.searchsorted(r0.omega, r0.fit_range[0]))
    slope_guide(ax, float(d - 1), r0.omega[j], r0.D[j] / 5, decades=0.8, label=f"{d - 1}", where="below")
    ax.axvspan(*near.fit_range, color="0.9", zorder=0, lw=0)
    ax.set_ylabel(r"$D(\omega)$")
    ax.set_ylim(bottom=float(np.min(ad.D)) / 2)  # no decade tick label on the edge shared with the ratio panel
    ax.legend(loc="upper left", ncol=1)
    panel_label(ax, panel, x=0.86, y=0.14)
    if same:
        txt = "\n".join(f"${strain_label(x)[1:-1]}$, ${exp_label(y)}$ coincide" for x, y in same)
        note(ax, txt, x=0.97, y=0.30)
    if paper_law:
        diff = paper_law[0] / ny.vdos_C - 1
        note(ax, f"{paper_law[2]} and $C$ exact at $h$\ndiffer by {100 * diff:+.1f} %", x=0.80, y=0.97, va="top")
    # ratio panel: D / (C omega^p) at the nearest strain (the law is the one at gamma_c), above the grid resolution
    dgv, r, row = dgs[-1], runs[-1], rows[-1]
    if row["law_applies"]:
        st = strain_style(dgv)
        mm = (r.counts >= min_counts) & (r.omega >= w_res)
        axr.semilogx(r.omega[mm], r.D[mm] / (ny.vdos_C * r.omega[mm] ** p), color=st["color"], ls=st["ls"],
                     lw=st["lw"], label=strain_label(dgv))
        axr.text(0.02, 0.92, strain_label(dgv), transform=axr.transAxes, va="top", ha="left", color=st["color"])
    axr.axhline(1.0, color="k", lw=0.7, ls=(0, (4, 2)))
    for a in (ax, axr):
        a.axvline(w_res, color="0.4", ls=":", lw=0.9, gid="grid-resolution")
    ax.text(w_res, 0.04, " grid", transform=ax.get_xaxis_transform(), color="0.35", va="bottom")
    axr.axvspan(*near.fit_range, color="0.9", zorder=0, lw=0)
    axr.set_ylabel(r"$D/C\omega^{%s}$" % _pstr(p))
    axr.set_xlabel(r"$\omega$")
    lo, hi = axr.get_ylim()
    axr.set_ylim(max(0.0, min(lo, 0.8)), min(max(hi, 1.2), 4.0))
    n = int(np.round(r0.k_points ** (1 / d)))
    size = r"\times".join([str(n)] * d)
    stamp(fig, quick, f"{method}, ${size}$ cells, {r0.modes:,} modes\ngrey band: the exponent's fit range at "
                      f"{strain_label(dgs[-1])}\ndotted: the grid's lowest frequency\n"
                      f"dots: rays and adaptive quadrature at $\\gamma_c$ (band: its error)")
    return fig


def _pstr(p):
    return {0.5: "1/2", 1.5: "3/2"}.get(float(p), f"{p:g}")
