r"""Fig. 2 (figmain:rheology): the 6 x 6 crystal at h = 0.05 under shear.

fig2a
    min_{k != 0} omega_-^2 against gamma for the periodic 6 x 6 crystal
    (Eq. (8)), its gamma_c (red dotted), the continuum gamma_c (grey dashed)
    and the kink near gamma = 0.087 where the softest allowed k changes from
    (b_1 + b_2)/6 to b_2/6 (marked and explained); inset: min omega_-^2 against
    Delta_gamma = gamma_c - gamma, slope 1 (Eq. (A19) with Delta_theta = 0).
fig2b
    sigma_xy(gamma) of the perfect crystal (Eq. (2) with sigma = -P, red)
    against a DEM run (grey symbols: the embedded quasistatic engine, or the
    paper's LAMMPS protocol, Eq. (A1)); gamma_c dotted; inset: the soft mode at
    gamma_c (a plane wave, Eq. (9)).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from yieldphonon.model.model import PAPER_H, paper_model
from yieldphonon.reports.paper import eq_ref
from yieldphonon.figures import TITLES
from yieldphonon.scenes._base import SceneResult, Timer, new_figure, style
from yieldphonon.scenes._draw import GREY, RED, panel_label, slope_guide, stamp

__all__ = ["fig2a", "fig2b", "paper_model", "SIZES", "LAMMPS_WINDOW"]

H = PAPER_H
CELLS = 6
SIZES: dict[str, dict[str, dict[str, float]]] = {
    "fig2a": {"quick": {"n_gamma": 121, "n_inset": 13}, "full": {"n_gamma": 401, "n_inset": 25}},
    "fig2b": {"quick": {"aqs_dgamma": 4e-3}, "full": {"aqs_dgamma": 1e-3}},
}
LAMMPS_WINDOW = (-5e-4, 3e-4)
"""The LAMMPS run of fig2b spans gamma_c + these offsets (from the affinely sheared crystal just below yield)."""


def _canonical(x, n):
    """Reduced coordinates of +-k as one key (first non-zero component positive), exact fractions."""
    f = [Fraction(float(v)).limit_denominator(4 * n) for v in x]
    for v in f:
        if v != 0:
            return tuple(f) if v > 0 else tuple(-u for u in f)
    return tuple(f)


def k_text(key, plain=False):
    """``(b_1+b_2)/6`` for the reduced coordinates (1/6, 1/6) (mathtext without $, or ``plain`` text)."""
    den = math.lcm(*[v.denominator for v in key])
    nums = [int(v * den) for v in key]
    parts = []
    for i, c in enumerate(nums, 1):
        if c == 0:
            continue
        sgn = "-" if c < 0 else ("+" if parts else "")
        mag = "" if abs(c) == 1 else str(abs(c))
        parts.append(f"{sgn}{mag}b{i}" if plain else rf"{sgn}{mag}\mathbf{{b}}_{i}")
    body = "".join(parts)
    if den == 1:
        return body
    return rf"({body})/{den}" if len(parts) > 1 else rf"{body}/{den}"


def _softest_classes(model, cells, gammas):
    """Per strain, the set of +-k classes (reduced coordinates) on which lambda_min is smallest; and lambda per k."""
    from yieldphonon.numeric.lattice import k_vectors, lattice_spectrum

    k0 = k_vectors(model, cells, 0.0)
    x = k0 @ np.linalg.inv(model.reciprocal_vectors(0.0))
    keys = [_canonical(v, cells) for v in x]
    lam = np.array([lattice_spectrum(model, cells, g)[:, 0] for g in gammas])  # (n_gamma, n_k)
    sets = []
    for row in lam:
        tol = 1e-9 * max(abs(row).max(), 1e-300)
        sets.append(frozenset(keys[j] for j in np.nonzero(row <= row.min() + tol)[0]))
    return x, keys, lam, sets


def _kinks(model, cells, gammas, x, keys, sets):
    """Strains where the softest class changes (between non-degenerate neighbours), refined by brentq."""
    from scipy.optimize import brentq

    from yieldphonon.numeric.spectrum import omega2

    def lam_of(key, g):
        j = keys.index(key)
        return float(omega2(model, x[j] @ model.reciprocal_vectors(g), g)[0])

    out = []
    for i in range(1, len(gammas) - 1):
        a, b = sets[i], sets[i + 1]
        if a != b and len(a) == 1 and len(b) == 1:
            (ka,), (kb,) = a, b
            g = brentq(lambda s: lam_of(ka, s) - lam_of(kb, s), gammas[i], gammas[i + 1], xtol=1e-15)
            out.append({"gamma": float(g), "from": ka, "to": kb, "omega2": lam_of(kb, g)})
    return out


def fig2a(quick=False, *, model=None, cells=CELLS, n_gamma=None, n_inset=None) -> SceneResult:
    """min omega_-^2 against gamma of the periodic crystal (Fig. 2a), with the kink and the inset.

    Parameters
    ----------
    quick : bool
    model : Model, optional
        Default the paper's crystal at h = 0.05.
    cells : int or tuple
        The periodic crystal (paper: 6 x 6).
    n_gamma, n_inset : int, optional
        Strains of the curve and of the inset (defaults per size: :data:`SIZES`).

    Metrics
    -------
    ``gamma_c_lattice``, ``gamma_c_continuum``, ``theta_c_continuum`` (radians),
    ``lattice_minus_continuum``, ``inset_exponent`` (log-log slope of min
    omega_-^2 against Delta_gamma over the nine smallest, paper: 1), ``kinks``
    (list of {gamma, from, to, omega2}: the softest allowed k changes there),
    ``soft_k_theta_over_pi`` (angles of the lattice's soft k at gamma_c).
    """
    from yieldphonon.numeric.lattice import lattice_yield, min_eigenvalue
    from yieldphonon.numeric.yielding import continuum_yield

    size = SIZES["fig2a"]["quick" if quick else "full"]
    n_gamma = n_gamma or size["n_gamma"]
    n_inset = n_inset or size["n_inset"]
    model = model or paper_model()
    s = model.sense
    with Timer() as t_all:
        ly = lattice_yield(model, cells)
        cy = continuum_yield(model)
        gc = ly.gamma_c
        with Timer() as t_curve:
            gam = np.linspace(0.0, gc, n_gamma)
            w = min_eigenvalue(model, cells, gam)[0]
        with Timer() as t_kink:
            x, keys, lam, sets = _softest_classes(model, cells, gam)
            kinks = _kinks(model, cells, gam, x, keys, sets)
            soft_idx = np.argmin(lam, axis=1)
            soft_x = x[soft_idx]
        with Timer() as t_inset:
            dg = np.logspace(-8, -2, n_inset)
            wi = min_eigenvalue(model, cells, gc - s * dg)[0]
            slope = float(np.polyfit(np.log(dg[:9]), np.log(wi[:9]), 1)[0])
        with style():
            fig = _draw_2a(gam, w, dg, wi, gc, cy.gamma_c, kinks, model, np.diag(ly.supercell), quick)
    theta = None if ly.theta_soft is None else (np.asarray(ly.theta_soft) / np.pi).tolist()
    kink_rows = [{"gamma": k["gamma"], "from": [str(v) for v in k["from"]], "to": [str(v) for v in k["to"]],
                  "omega2": k["omega2"], "from_text": k_text(k["from"], True), "to_text": k_text(k["to"], True)}
                 for k in kinks]
    from yieldphonon.outputs import Variable

    data = {
        "gamma": Variable(gam, ("gamma",), "1", "shear strain"),
        "min_omega2": Variable(w, ("gamma",), "frequency^2", "min over k != 0 of omega_-^2 (Eq. (8))"),
        "softest_k_reduced": Variable(soft_x, ("gamma", "dim"), "1", "reduced coordinates of the softest k"),
        "inset_dgamma": Variable(dg, ("dgamma",), "1", "gamma_c(lattice) - gamma"),
        "inset_min_omega2": Variable(wi, ("dgamma",), "frequency^2", "min omega_-^2 at gamma_c - dgamma"),
        "k_soft": Variable(ly.k_soft, ("soft", "dim"), "wavenumber", "soft wave vectors at gamma_c (2 pi included)"),
    }
    metrics = {"gamma_c_lattice": gc, "gamma_c_continuum": cy.gamma_c, "theta_c_continuum": cy.theta_c,
               "lattice_minus_continuum": gc - cy.gamma_c, "inset_exponent": slope, "kinks": kink_rows,
               "soft_k_theta_over_pi": theta, "cells": list(np.diag(ly.supercell).tolist()), "h": model.h}
    timings = {"gamma_c_lattice": ly.seconds, "gamma_c_continuum": cy.seconds, "curve": t_curve.seconds,
               "kinks": t_kink.seconds, "inset_exponent": t_inset.seconds}
    notes = [f"kink at gamma = {k['gamma']:.6f}: the softest allowed k changes from {k_text(k['from'], True)} to "
             f"{k_text(k['to'], True)} (a change of branch, not of the physics)" for k in kinks]
    return SceneResult("fig2a", TITLES["fig2a"], fig, data, metrics, timings,
                       t_all.seconds, quick, model, {"cells": cells, "n_gamma": n_gamma, "n_inset": n_inset,
                                                     "inset_fit": "nine smallest dgamma"}, notes=notes)


def _draw_2a(gam, w, dg, wi, gcl, gcc, kinks, model, cells_diag, quick):
    fig = new_figure(3.4, 3.0)
    ax = fig.add_subplot()
    ax.plot(gam, w, color="k", lw=1.3)
    ax.set_xlabel(r"$\gamma$")
    ax.set_ylabel(r"$\mathrm{min}_{\mathbf{k}\neq 0}\,\omega_-^2$")
    ax.set_xlim(0, gcl * 1.06)
    top = float(np.max(w))
    ax.set_ylim(-0.04 * top, 1.12 * top)
    ax.axhline(0, color="0.6", lw=0.6)
    ax.axvline(gcl, color=RED, ls=":", lw=1.3, gid="gamma_c-lattice")
    ax.axvline(gcc, color=GREY, ls="--", lw=0.9, gid="gamma_c-continuum")
    ax.text(gcl, 0.985, rf"$\gamma_c={gcl:.5f}$ ", transform=ax.get_xaxis_transform(), color=RED, ha="right", va="top")
    ax.text(gcc, 0.90, "continuum ", transform=ax.get_xaxis_transform(), color=GREY, ha="right", va="top")
    for k in kinks:
        g, y = k["gamma"], k["omega2"]
        ax.plot([g], [y], "o", ms=4, mfc="none", mec=RED, mew=0.9, zorder=5, gid="kink")
        ax.annotate(f"kink: softest $\\mathbf{{k}}$\n${k_text(k['from'])}\\to{k_text(k['to'])}$\n"
                    f"at $\\gamma={g:.4f}$", xy=(g, y), xytext=(0.60, 0.76), textcoords="axes fraction",
                    ha="center", va="center", fontsize=8, arrowprops={"arrowstyle": "->", "lw": 0.7, "color": RED})
    panel_label(ax, "(a)")
    nx = " \\times ".join(str(int(v)) for v in cells_diag)
    ax.text(0.13, 0.97, rf"${nx}$, $h={model.h:g}$ (%s)" % eq_ref("eqmain:eigenvalue"), transform=ax.transAxes,
            ha="left", va="top")
    ins = ax.inset_axes([0.17, 0.19, 0.38, 0.36])
    ins.loglog(dg, wi, "o", ms=2.8, color="k", mfc="none", mew=0.6)
    ins.set_xlabel(r"$\Delta\gamma$", labelpad=0)
    ins.set_ylabel(r"$\omega_-^2$", labelpad=0)
    ins.set_xticks([1e-8, 1e-5, 1e-2])
    ins.minorticks_off()
    ins.set_facecolor("white")
    slope_guide(ins, 1.0, 1e-7, wi[2] / 12, decades=3, label="1", where="below")
    stamp(fig, quick)
    return fig


def fig2b(quick=False, *, model=None, cells=CELLS, engine="aqs", progress=None, dem_options=None) -> SceneResult:
    """sigma_xy(gamma): Eq. (2) against a DEM run; inset: the soft mode at gamma_c (Fig. 2b).

    Parameters
    ----------
    engine : {"aqs", "lammps"}
        ``"lammps"`` (the paper's protocol, needs the ``dem`` extra) starts from
        the affinely sheared crystal just below yield (:data:`LAMMPS_WINDOW`)
        to keep the run to seconds.
    progress : None, bool or callable
        Passed to :func:`yieldphonon.dem.run_dem`.
    dem_options : dict, optional
        More keyword arguments of :func:`~yieldphonon.dem.run_dem`.

    Metrics
    -------
    ``engine``, ``gamma_drop`` (last strain before the DEM stress drop),
    ``gamma_c_lattice`` (the Hessian gamma_c of the same box),
    ``drop_minus_gamma_c``, ``sigma_before_drop``, ``sigma_rel_error`` (max
    relative difference of the DEM stress below the drop from Eq. (2)),
    ``dem_seconds``, ``dem_steps``, ``gamma_start``, ``particles``.
    """
    from yieldphonon.dem import run_dem
    from yieldphonon.numeric.eigenmode import soft_mode_at_yield
    from yieldphonon.numeric.elastic import stress
    from yieldphonon.numeric.lattice import lattice_yield

    size = SIZES["fig2b"]["quick" if quick else "full"]
    model = model or paper_model()
    with Timer() as t_all:
        ly = lattice_yield(model, cells)
        with Timer() as t_mode:
            mode = soft_mode_at_yield(model, cells)
        gc = ly.gamma_c
        kw = dict(dem_options or {})
        if engine == "lammps":
            kw.setdefault("gamma_start", gc + model.sense * LAMMPS_WINDOW[0])
            kw.setdefault("gamma_end", gc + model.sense * LAMMPS_WINDOW[1])
        else:
            kw.setdefault("dgamma", size["aqs_dgamma"])
        d = run_dem(model, engine, cells=cells, progress=progress, **kw)
        g0 = float(d.gamma[0])
        g_hi = float(max(abs(d.gamma).max(), 1.25 * abs(gc))) * model.sense
        gx = np.linspace(0.0 if engine == "aqs" else g0, g_hi if engine == "aqs" else float(d.gamma[-1]), 400)
        with Timer() as t_stress:
            sx = stress(model, gx)[..., 0, 1]
            s_dem = stress(model, d.gamma)[..., 0, 1]
        below = (model.sense * (d.gamma - d.gamma_drop) <= 0) & (d.gamma != 0)
        rel = float(np.max(np.abs(d.sigma_xy[below] / s_dem[below] - 1))) if np.any(below) else math.nan
        with style():
            fig = _draw_2b(gx, sx, d, mode, d.gamma_c, g0, engine, quick)
    from yieldphonon.outputs import Variable

    data = {
        "gamma": Variable(gx, ("curve",), "1", "strain of the Eq. (2) curve"),
        "sigma_xy": Variable(sx, ("curve",), "stress", "sigma_xy of the perfect crystal (Eq. (2), sigma = -P)"),
        "dem_gamma": Variable(d.gamma, ("sample",), "1", "DEM strain"),
        "dem_sigma_xy": Variable(d.sigma_xy, ("sample",), "stress", f"DEM sigma_xy ({engine})"),
        "mode_positions": Variable(mode.positions, ("particle", "dim"), "length", "reference positions at gamma_c"),
        "mode_displacement": Variable(mode.displacement, ("particle", "dim"), "1", "soft mode U cos(k.R)"),
        "mode_k": Variable(mode.k, ("dim",), "wavenumber", "wave vector of the soft mode"),
    }
    cols = {"gamma": d.gamma, "sigma_xy": d.sigma_xy, "sigma_xy_eq2": s_dem, "energy": d.energy,
            "contacts": d.contacts, "step": d.step}
    units = {"gamma": "1", "sigma_xy": "stress", "sigma_xy_eq2": "stress", "energy": "energy", "contacts": "count",
             "step": "count"}
    metrics = {"engine": engine, "gamma_drop": float(d.gamma_drop), "gamma_c_lattice": float(d.gamma_c),
               "drop_minus_gamma_c": float(d.gamma_drop - d.gamma_c), "sigma_before_drop": float(d.sigma_before_drop),
               "sigma_rel_error": rel, "dem_seconds": float(d.seconds), "dem_steps": int(d.steps), "gamma_start": g0,
               "particles": int(d.particles), "samples": int(d.gamma.size),
               "mode_k": mode.k.tolist(), "mode_omega2": mode.omega2}
    timings = {"dem": float(d.seconds), "gamma_c_lattice": ly.seconds, "mode": t_mode.seconds,
               "sigma_rel_error": t_stress.seconds}
    params = {"cells": cells, "engine": engine, **{k: v for k, v in kw.items() if isinstance(v, (int, float, str))}}
    return SceneResult("fig2b", TITLES["fig2b"], fig, data, metrics,
                       timings, t_all.seconds, quick, model, params, tables={"dem": (cols, units)})


def _draw_2b(gx, sx, d, mode, gc, g0, engine, quick):
    fig = new_figure(3.4, 3.0)
    ax = fig.add_subplot()
    ax.plot(gx, sx * 1e3, color=RED, lw=1.4, label=r"%s, $\sigma=-P$" % eq_ref("eqmain:stress"), zorder=3)
    step = max(1, len(d.gamma) // 45)
    ax.plot(d.gamma[::step], d.sigma_xy[::step] * 1e3, "o", ms=3.2, color="0.45", mfc="0.8", mew=0.6,
            label=f"DEM ({engine.upper()})", zorder=2)
    ax.axvline(gc, color=RED, ls=":", lw=1.3, gid="gamma_c-lattice")
    ax.text(gc, 0.97, r" $\gamma_c$", transform=ax.get_xaxis_transform(), color=RED, va="top")
    ax.set_xlabel(r"$\gamma$")
    ax.set_ylabel(r"$\sigma_{xy}\ (10^{-3}\,\kappa d^{-1/2})$")
    lo = min(0.0, float(np.min(d.sigma_xy)) * 1e3)
    top = float(np.max(sx)) * 1e3
    ax.set_ylim(bottom=lo - 0.06 * (top - lo), top=top * (1.18 if engine == "aqs" else 1.45))
    if engine == "aqs":
        ax.legend(loc="upper left", bbox_to_anchor=(0.08, 1.0))
    else:
        ax.legend(loc="upper right", ncol=2)
        ax.text(0.03, 0.62, rf"LAMMPS from $\gamma_0={g0:.5g}$" "\n(affine start near yield)", transform=ax.transAxes)
    panel_label(ax, "(b)")
    ins = ax.inset_axes([0.44, 0.06, 0.42, 0.50] if engine == "aqs" else [0.06, 0.06, 0.42, 0.50])
    p, u = mode.positions, mode.displacement
    ins.plot(p[:, 0], p[:, 1], "o", ms=2.2, color="0.3")
    ins.quiver(p[:, 0], p[:, 1], u[:, 0], u[:, 1], color=RED, angles="xy", scale_units="xy", scale=1.1,
               width=0.014, headwidth=3.0, headlength=3.0, headaxislength=2.8)
    ins.set_aspect("equal")
    ins.set_xticks([])
    ins.set_yticks([])
    ins.set_xlim(p[:, 0].min() - 0.9, p[:, 0].max() + 0.9)
    ins.set_ylim(p[:, 1].min() - 0.9, p[:, 1].max() + 0.9)
    ins.set_title(r"soft mode at $\gamma_c$ (%s)" % eq_ref("eqmain:eigenvector"), fontsize=8, pad=1.5)
    stamp(fig, quick, f"DEM: {engine}, {d.steps} steps, {d.seconds:.1f} s")
    return fig
