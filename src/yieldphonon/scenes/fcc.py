r"""The 3D crystal: fcc Hertz, h = 0.05, oriented x || [1-10], y || [111], under simple shear.

fcc_criteria
    The three stability criteria against gamma (:func:`yieldphonon.numeric.stability.criteria_curves`):
    long-wave (strong ellipticity, min_u lambda_min(Lambda_2(u))), finite-k
    (the lowest zone-interior local minimum of lambda_min(Lambda(k)) on the zone grid) and
    Born's (the smallest eigenvalue of the stressed stiffness), each divided by
    its value at gamma = 0, with the strain where each fails
    (:func:`~yieldphonon.numeric.stability.stability`).
fcc_angular
    omega_-/k against the angle from u_c in the plane of u_c and the widest soft
    valley (the 3D analogue of Fig. 3b).
fcc_line
    omega_- along u_c: omega ~ k crosses over to omega ~ k^2 (Fig. 3c).
fcc_collapse
    The collapse with A = -d_gamma Omega_2 and B = Omega_4 exact at each h
    (Fig. 4; fcc has no h-series): Y = y sqrt(B)/A against X = x sqrt(B/A) = k l_c
    (x = k Delta_gamma^{-1/2}, y = omega_-/Delta_gamma), on which every h and
    Delta_gamma falls on X sqrt(1 + X^2).

The VDOS (Fig. 3d's analogue) is :mod:`.fcc_vdos`.
"""

from __future__ import annotations

import math

import numpy as np

from yieldphonon.model.model import FCC_ORIENTATIONS
from yieldphonon.figures import TITLES
from yieldphonon.scenes._base import SceneResult, Timer, collapse_axes, new_figure, style
from yieldphonon.scenes._common import angular_scene, line_scene
from yieldphonon.scenes._draw import exp_label, mark_vertical, note, panel_label, stamp

__all__ = ["fcc_model", "fcc_criteria", "fcc_angular", "fcc_line", "fcc_collapse", "SIZES", "ORIENTATION"]

ORIENTATION = FCC_ORIENTATIONS[0]
H = 0.05
DGAMMAS = (1e-2, 1e-4, 1e-6, 1e-8)
SIZES = {
    "fcc_criteria": {"quick": {"n_gamma": 24}, "full": {"n_gamma": 81}},
    "fcc_angular": {"quick": {"n_angle": 181, "n_fine": 41}, "full": {"n_angle": 721, "n_fine": 161}},
    "fcc_line": {"quick": {"n_k": 60}, "full": {"n_k": 200}},
    "fcc_collapse": {"quick": {"hs": (0.05, 0.1), "n_x": 30}, "full": {"hs": (0.02, 0.05, 0.1), "n_x": 80}},
}
CRITERIA = (("long_wave", "long-wave", "long-wave: $\\min_u\\lambda_{\\min}(\\Lambda_2)$", "#D55E00", "-"),
            ("finite_k", "finite-k", "finite-k: isolated $\\min\\lambda_{\\min}(\\Lambda(k))$", "#0072B2", (0, (4, 1.6))),
            ("born", "born", "Born: $\\lambda_{\\min}(B)$", "#009E73", (0, (1.2, 1.2))))
CRITERION_KIND = {"long_wave": "Omega2", "finite_k": "frequency^2", "born": "stress"}
"""What each criterion's value is: lambda_min of Lambda_2 (omega^2/k^2), of Lambda(k) (omega^2), of Born's B (a stress)."""


def fcc_model(h=H):
    """The 3D crystal of these scenes: fcc Hertz, overlap ``h``, x || [1-10], y || [111]."""
    from yieldphonon.model import Model

    return Model("fcc", "hertz", h=h, orientation=ORIENTATION)


def _size(name, quick):
    return SIZES[name]["quick" if quick else "full"]


def fcc_criteria(quick=False, *, model=None, n_gamma=None, M=None) -> SceneResult:
    """The three stability criteria of the infinite crystal against gamma, each normalised at gamma = 0.

    Metrics
    -------
    ``gamma_long_wave``, ``gamma_finite_k``, ``gamma_born`` (None: does not fail
    for |gamma| <= gamma_max), ``instability`` (the first dynamical one),
    ``gamma_c``, ``first`` (the first of all three), ``stable_at_rest``,
    ``soft_direction`` (u_c), ``at_rest`` (values at gamma = 0).
    """
    from yieldphonon.numeric.stability import criteria_curves, stability

    model = model or fcc_model()
    n_gamma = n_gamma or _size("fcc_criteria", quick)["n_gamma"]
    with Timer() as t_all:
        rep = stability(model, M)
        marks = [abs(c.gamma) for c in (rep.long_wave, rep.finite_k, rep.born) if c.gamma is not None]
        g_hi = min(model.gamma_max, 1.3 * max(marks)) if marks else model.gamma_max
        gam = model.sense * np.linspace(0.0, g_hi, n_gamma)
        with Timer() as t_cc:
            cc = criteria_curves(model, gam, M=M)
        norm = {}
        for key, *_ in CRITERIA:
            v = np.where(np.isfinite(cc[key]), cc[key], np.nan)
            norm[key] = v / v[0] if np.isfinite(v[0]) and v[0] > 0 else v
        with style():
            fig = _draw_criteria(np.abs(gam), norm, rep, model, quick)
    from yieldphonon.outputs import Variable

    data = {"gamma": Variable(gam, ("gamma",), "1", "strain (signed)")}
    for key, _, text, *_ in CRITERIA:
        data[key] = Variable(cc[key], ("gamma",), CRITERION_KIND[key], f"{key.replace('_', '-')} criterion (> 0: holds)")
    lw = rep.long_wave
    metrics = {"gamma_long_wave": rep.long_wave.gamma, "gamma_finite_k": rep.finite_k.gamma,
               "gamma_born": rep.born.gamma, "instability": rep.instability, "gamma_c": rep.gamma_c,
               "first": rep.first, "stable_at_rest": rep.stable_at_rest,
               "soft_direction": None if lw.soft_direction is None else list(lw.soft_direction),
               "polarisation": None if lw.polarisation is None else list(lw.polarisation),
               "at_rest": {k: float(cc[k][0]) for k, *_ in CRITERIA}, "finite_k_detail": rep.finite_k.detail,
               "orientation": ORIENTATION}
    timings = {"gamma_long_wave": rep.seconds, "gamma_finite_k": rep.seconds, "gamma_born": rep.seconds,
               "gamma_c": rep.seconds, "curves": t_cc.seconds}
    return SceneResult("fcc_criteria", TITLES["fcc_criteria"], fig, data, metrics, timings,
                       t_all.seconds, quick, model, {"n_gamma": n_gamma, "M": M})


def _draw_criteria(g, norm, rep, model, quick):
    fig = new_figure(3.4, 3.0)
    ax = fig.add_subplot()
    crit = {"long_wave": rep.long_wave, "finite_k": rep.finite_k, "born": rep.born}
    for key, name, text, col, ls in CRITERIA:
        ax.plot(g, norm[key], color=col, ls=ls, lw=1.3, label=text)
    ax.axhline(0, color="0.5", lw=0.6)
    missing = []
    for j, (key, name, text, col, ls) in enumerate(CRITERIA):
        c = crit[key]
        if c.gamma is None:
            missing.append(name)
            continue
        mark_vertical(ax, abs(c.gamma), None, color=col, ls=":", lw=1.0, gid=f"criterion-{key}")
        ax.text(abs(c.gamma), 0.52 - 0.11 * j, rf" $\gamma={abs(c.gamma):.4f}$", transform=ax.get_xaxis_transform(),
                color=col, ha="left" if j != 2 else "right")
    ax.set_xlabel(r"$|\gamma|$")
    ax.set_ylabel("criterion / its value at $\\gamma=0$")
    ax.set_xlim(0, float(g.max()))
    ax.legend(loc="lower left")
    lines = [f"{m}: holds for $|\\gamma|\\leq{model.gamma_max:g}$" for m in missing]
    if "finite-k" in missing:
        lines.append("(its curve follows the soft valley\njust outside the long-wave region)")
    if lines:
        note(ax, "\n".join(lines), x=0.03, y=0.30, ha="left", va="bottom")
    stamp(fig, quick, f"{model.label}; first instability: {rep.instability}")
    return fig


def fcc_angular(quick=False, *, model=None, k=(0.01, 0.1, 1.0), dgammas=DGAMMAS) -> SceneResult:
    """omega_-/k against the angle from u_c (3D analogue of Fig. 3b); metrics as :func:`~yieldphonon.scenes.fig3b`
    (without theta_c: the angle is measured from u_c)."""
    s = _size("fcc_angular", quick)
    return angular_scene("fcc_angular", TITLES["fcc_angular"], model or fcc_model(), quick, k=k,
                         dgammas=dgammas, n_angle=s["n_angle"], n_fine=s["n_fine"], panel="")


def fcc_line(quick=False, *, model=None, dgammas=DGAMMAS) -> SceneResult:
    """omega_- along u_c, slopes 1 and 2 (3D analogue of Fig. 3c); metrics as :func:`~yieldphonon.scenes.fig3c`."""
    return line_scene("fcc_line", TITLES["fcc_line"], model or fcc_model(), quick,
                      n_k=_size("fcc_line", quick)["n_k"], dgammas=dgammas, panel="")


def fcc_collapse(quick=False, *, model=None, hs=None, dgammas=(1e-8, 1e-9, 1e-10), x=None) -> SceneResult:
    """The collapse with exact-at-h coefficients (3D analogue of Fig. 4).

    Metrics
    -------
    ``deviation_exact`` (max over curves and x of |y / y_pred - 1|), ``curves``
    (per curve: h, dgamma, l_c, deviation, A, B), ``k_max``, ``coefficients``
    (per h: A, B, u_c).
    """
    from yieldphonon.numeric.asymptotics import near_yield
    from yieldphonon.numeric.dispersion import collapse

    model = model or fcc_model()
    s = _size("fcc_collapse", quick)
    hs = tuple(hs or s["hs"])
    xs = np.logspace(-1, 3, s["n_x"]) if x is None else np.asarray(x, dtype=float)
    with Timer() as t_all:
        with Timer() as t_c:
            c = collapse(model, hs=hs, dgammas=tuple(dgammas), x=xs)
            coef = {h: near_yield(model.with_(h=h)) for h in hs}
        A = np.array([coef[float(h)].A for h in c.h])
        B = np.array([coef[float(h)].B for h in c.h])
        X = c.x * np.sqrt(B / A)[:, None]
        Y = c.y * (np.sqrt(B) / A)[:, None]
        with style():
            fig = _draw_collapse(X, Y, c, hs, model, quick)
    from yieldphonon.outputs import Variable

    data = {"h": Variable(c.h, ("curve",), "1", "overlap h"), "dgamma": Variable(c.dgamma, ("curve",), "1", "Delta_gamma"),
            "x": Variable(c.x, ("curve", "point"), "1", "k Delta_gamma^(-1/2)"),
            "y": Variable(c.y, ("curve", "point"), "1", "omega_- Delta_gamma^(-1)"),
            "X": Variable(X, ("curve", "point"), "1", "x sqrt(B/A) = k l_c"),
            "Y": Variable(Y, ("curve", "point"), "1", "y sqrt(B)/A"),
            "A": Variable(A, ("curve",), "Omega2", "-d_gamma Omega_2 at yield, exact at h"),
            "B": Variable(B, ("curve",), "Omega4", "Omega_4 at yield, exact at h")}
    metrics = {"deviation_exact": float(np.max(c.deviation["exact"])), "k_max": float(c.k_max),
               "curves": [{"h": float(c.h[i]), "dgamma": float(c.dgamma[i]), "l_c": float(c.l_c[i]),
                           "deviation": float(c.deviation["exact"][i]), "A": float(A[i]), "B": float(B[i])}
                          for i in range(len(c.h))],
               "coefficients": {str(h): {"A": v.A, "B": v.B, "gamma_c": v.gamma_c, "u_c": v.u_c.tolist(),
                                         "curvatures": v.curvatures.tolist()} for h, v in coef.items()}}
    return SceneResult("fcc_collapse", TITLES["fcc_collapse"], fig, data, metrics,
                       {"deviation_exact": t_c.seconds}, t_all.seconds, quick, model,
                       {"hs": list(hs), "dgammas": list(map(float, dgammas)), "n_x": int(xs.size)})


def _draw_collapse(X, Y, c, hs, model, quick):
    from yieldphonon.scenes.fig4 import H_COLOURS, MARKERS

    fig, ax, axr, lax = collapse_axes(5.0, (3.0, 1.3, 0.8))
    colour = {float(h): H_COLOURS[i % len(H_COLOURS)] for i, h in enumerate(hs)}
    seen = {}
    for i in range(len(c.h)):
        h = float(c.h[i])
        j = seen.setdefault(h, [])
        j.append(i)
        mk = MARKERS[(len(j) - 1) % len(MARKERS)]
        ax.loglog(X[i], Y[i], mk, ms=3.0, mfc="none", mew=0.7, color=colour[h],
                  label=rf"${h:g},\,{exp_label(c.dgamma[i])}$", zorder=3)
        dev = np.abs(c.y[i] / c.curves["exact"][i] - 1)
        axr.loglog(X[i], np.where(dev > 0, dev, np.nan), mk, ms=2.4, mfc="none", mew=0.6, color=colour[h])
    xf = np.logspace(math.log10(np.nanmin(X)), math.log10(np.nanmax(X)), 200)
    ax.loglog(xf, xf * np.sqrt(1 + xf**2), "k-", lw=1.0, zorder=5, label=r"$X\sqrt{1+X^2}$")
    ax.axvline(1.0, color="0.5", ls=":", lw=0.9)
    ax.set_ylabel(r"$Y=\omega_-\sqrt{B}/(A\,\Delta\gamma)$")
    ax.set_xlabel(r"$X=k\,l_c$", labelpad=1)
    axr.set_xlabel(r"$X=k\,l_c=k\sqrt{B/(A\Delta\gamma)}$")
    axr.set_ylabel(r"$|y/y_{\rm pred}-1|$")
    panel_label(ax, "fcc")
    note(ax, "$A$, $B$ exact at each $h$:\nall symbols on one curve", x=0.97, y=0.04)
    h1, l1 = ax.get_legend_handles_labels()
    lax.legend(h1, l1, loc="upper left", ncol=3, title=r"symbols: $h,\ \Delta\gamma$ (lower panel: against $A$, $B$ exact)",
               fontsize=8, title_fontsize=8, borderaxespad=0.0, handletextpad=0.3, columnspacing=0.8,
               labelspacing=0.25, alignment="left")
    stamp(fig, quick, f"continuum, fcc hertz, {ORIENTATION}")
    return fig
