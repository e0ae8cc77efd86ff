"""Fig. 2: the 6 x 6 crystal at h = 0.05 under shear (figmain:rheology).

fig2a
    min_{k != 0} omega_-^2 against gamma (lattice of eqmain:eigenvalue), the
    finite-size gamma_c (red dotted), the continuum gamma_c (grey dashed); inset:
    log-log min omega_-^2 against Delta_gamma with the slope 1.
fig2b
    sigma_xy(gamma) of the perfect crystal (eqmain:stress, red) against a DEM
    run (grey symbols: the embedded AQS engine, or LAMMPS with
    ``engine="lammps"``), gamma_c dotted; inset: the soft mode at yield
    (plane wave, red arrows).
"""

from __future__ import annotations

import numpy as np

from yieldphonon.scenes._plot import (RED, SceneResult, Timer, figure, mark_vertical, out_paths, panel_label,
                                      save_csv, save_npz, save_png, slope_guide, stamp, style)

H = 0.05
N = 6
# LAMMPS is slow at the paper's rate from gamma = 0 (~1e8 steps): start just below yield
LAMMPS_WINDOW = (-5e-4, 3e-4)
"""The LAMMPS run of fig2b spans gamma_c + these offsets (gamma_c of the lattice)."""


def fig2a(out_dir, quick=False, h=H, N=N, **opts) -> SceneResult:
    """min omega_-^2 against gamma, 6 x 6 lattice (Fig. 2a).

    Metrics
    -------
    ``gamma_c_lattice``, ``gamma_c_continuum``, ``inset_exponent`` (log-log slope
    of min omega_-^2 against Delta_gamma, 1 in the paper), and the seconds of the
    yield solves (``seconds_gamma_c_lattice``, ``seconds_gamma_c_continuum``).
    """
    from yieldphonon.numeric import gamma_c_continuum, gamma_c_lattice, min_omega2

    with Timer() as t:
        with Timer() as t_lat:
            y = gamma_c_lattice(h, N, N)
        with Timer() as t_con:
            c = gamma_c_continuum(h)
        n = 121 if quick else 401
        gam = np.linspace(0.0, y.gamma_c, n)
        w = np.asarray(min_omega2(N, N, gam, h))
        dg = np.logspace(-8, -2, 13 if quick else 25)
        wi = np.asarray(min_omega2(N, N, y.gamma_c - dg, h))
        slope = float(np.polyfit(np.log(dg[:9]), np.log(wi[:9]), 1)[0])

        png, data = out_paths(out_dir, "fig2a", "npz")
        save_npz(data, gamma=gam, min_omega2=w, inset_dgamma=dg, inset_min_omega2=wi, gamma_c_lattice=y.gamma_c,
                 gamma_c_continuum=c.gamma_c, h=h, N=N)

        with style():
            fig = _draw_2a(gam, w, dg, wi, y.gamma_c, c.gamma_c, h, N, quick)
        save_png(fig, png)
    return SceneResult("fig2a", png, data, t.seconds, {
        "gamma_c_lattice": y.gamma_c, "gamma_c_continuum": c.gamma_c, "inset_exponent": slope,
        "seconds_gamma_c_lattice": t_lat.seconds, "seconds_gamma_c_continuum": t_con.seconds, "h": h, "N": N})


def _draw_2a(gam, w, dg, wi, gcl, gcc, h, N, quick):
    fig = figure(3.4, 2.7)
    if True:
        ax = fig.add_subplot()
        ax.plot(gam, w, color="k", lw=1.3)
        ax.set_xlabel(r"$\gamma$")
        ax.set_ylabel(r"$\min_{\mathbf{k}\neq 0}\,\omega_-^2$")
        ax.set_xlim(0, gcl * 1.05)
        ax.set_ylim(-0.03 * w.max(), 1.08 * w.max())
        ax.axhline(0, color="0.6", lw=0.6)
        mark_vertical(ax, gcl, None)
        ax.axvline(gcc, color="0.5", ls="--", lw=0.8)
        ax.text(gcl, 0.97, rf"$\gamma_c={gcl:.6f}$ ({N}$\times${N}) ", transform=ax.get_xaxis_transform(),
                color=RED, fontsize=6, ha="right", va="top")
        ax.text(gcc, 0.90, f"continuum {gcc:.6f} ", transform=ax.get_xaxis_transform(), color="0.4",
                fontsize=6, ha="right", va="top")
        panel_label(ax, "(a)")
        ax.text(0.55, 0.50, rf"$N_x=N_y={N}$, $h={h:g}$", transform=ax.transAxes, fontsize=7, va="top")
        ins = ax.inset_axes([0.15, 0.13, 0.36, 0.38])
        ins.loglog(dg, wi, "o", ms=2.5, color="k", mfc="none")
        ins.set_xlabel(r"$\Delta\gamma=\gamma_c-\gamma$", fontsize=6, labelpad=1)
        ins.set_ylabel(r"$\min\,\omega_-^2$", fontsize=6, labelpad=1)
        ins.tick_params(labelsize=5, pad=1)
        ins.set_xticks([1e-8, 1e-5, 1e-2])
        slope_guide(ins, 1.0, 1e-7, wi[2] / 20, decades=3, label="1", where="below")
        stamp(fig, quick)
    return fig


def fig2b(out_dir, quick=False, h=H, N=N, engine="aqs", **opts) -> SceneResult:
    """sigma_xy(gamma): the virial formula against DEM; inset: the soft mode (Fig. 2b).

    Parameters
    ----------
    engine : {"aqs", "lammps"}
        The DEM engine. ``"lammps"`` starts from the affinely sheared crystal at
        gamma = 0.1113 (just below yield, exact there) to keep the run short.

    Metrics
    -------
    ``engine``, ``gamma_drop`` (last strain before the DEM stress drop),
    ``gamma_c_lattice``, ``drop_minus_gamma_c``, ``sigma_rel_error`` (max relative
    difference of the DEM stress below the drop from eqmain:stress),
    ``dem_seconds``, ``dem_steps``, ``gamma_start``.
    """
    from yieldphonon.numeric import sigma_xy, soft_mode_at_yield
    from yieldphonon.numeric.dem import run_dem

    with Timer() as t:
        mode = soft_mode_at_yield(h, N)
        gc = mode.gamma
        kw = {}
        if engine == "lammps":
            kw = {"gamma_start": gc + LAMMPS_WINDOW[0], "gamma_end": gc + LAMMPS_WINDOW[1]}
        d = run_dem(engine, h, N, progress=False, **kw)
        g0 = float(d.gamma[0])
        gmax = float(max(d.gamma.max(), 1.25 * gc)) if engine == "aqs" else float(d.gamma.max())
        gx = np.linspace(0.0 if engine == "aqs" else g0, gmax, 400)
        sx = np.asarray(sigma_xy(gx, h))
        below = (d.gamma <= d.gamma_drop) & (d.gamma > 0)
        s_ref = np.asarray(sigma_xy(d.gamma[below], h))
        rel = float(np.max(np.abs(d.sigma_xy[below] / s_ref - 1))) if np.any(below) else float("nan")

        png, data = out_paths(out_dir, "fig2b", "csv")
        save_csv(data, {"gamma": d.gamma, "sigma_xy_dem": d.sigma_xy, "sigma_xy_virial": sigma_xy(d.gamma, h),
                        "energy": d.energy, "contacts": d.contacts})
        save_npz(png.with_suffix(".mode.npz"), positions=mode.positions, displacement=mode.displacement, k=mode.k,
                 gamma=gc, curve_gamma=gx, curve_sigma_xy=sx)

        with style():
            fig = _draw_2b(gx, sx, d, mode, gc, g0, engine, quick)
        save_png(fig, png)
    return SceneResult("fig2b", png, data, t.seconds, {
        "engine": engine, "gamma_drop": float(d.gamma_drop), "gamma_c_lattice": gc,
        "drop_minus_gamma_c": float(d.gamma_drop - gc), "sigma_before_drop": float(d.sigma_before_drop),
        "sigma_rel_error": rel, "dem_seconds": float(d.seconds), "dem_steps": int(d.steps), "gamma_start": g0})


def _draw_2b(gx, sx, d, mode, gc, g0, engine, quick):
    fig = figure(3.4, 2.7)
    if True:
        ax = fig.add_subplot()
        ax.plot(gx, sx * 1e3, color=RED, lw=1.4, label="Eq. (stress)", zorder=2)
        step = max(1, len(d.gamma) // 60)
        ax.plot(d.gamma[::step], d.sigma_xy[::step] * 1e3, "o", ms=3, color="0.55", mfc="0.75", mew=0.5,
                label=f"DEM ({engine.upper()})", zorder=1)
        mark_vertical(ax, gc, None)
        ax.set_xlabel(r"$\gamma$")
        ax.set_ylabel(r"$\sigma_{xy}\ (10^{-3}\,\kappa d^{-1/2})$")
        ax.margins(y=0.12)
        if engine == "aqs":
            ax.legend(loc="upper left", bbox_to_anchor=(0.06, 1.0), fontsize=6, frameon=False)
        else:
            ax.legend(loc="upper left", bbox_to_anchor=(0.02, 0.86), fontsize=6, frameon=False)
        panel_label(ax, "(b)")
        ax.text(gc, 0.62, r" $\gamma_c$", transform=ax.get_xaxis_transform(), color=RED, fontsize=7)
        if engine == "lammps":
            ax.text(0.97, 0.55, rf"LAMMPS from $\gamma_0={g0:g}$" "\n(affine start near yield)",
                    transform=ax.transAxes, fontsize=6, va="center", ha="right")
        # inset: the soft mode on the 6 x 6 crystal
        ins = ax.inset_axes([0.40, 0.06, 0.40, 0.48] if engine == "aqs" else [0.06, 0.08, 0.40, 0.42])
        p, u = mode.positions, mode.displacement
        ins.plot(p[:, 0], p[:, 1], "o", ms=2.2, color="0.3")
        ins.quiver(p[:, 0], p[:, 1], u[:, 0], u[:, 1], color=RED, angles="xy", scale_units="xy", scale=1.1,
                   width=0.014, headwidth=3.0, headlength=3.0, headaxislength=2.8)
        ins.set_aspect("equal")
        ins.set_xticks([])
        ins.set_yticks([])
        ins.set_xlim(p[:, 0].min() - 0.9, p[:, 0].max() + 0.9)
        ins.set_ylim(p[:, 1].min() - 0.9, p[:, 1].max() + 0.9)
        ins.set_title(r"soft mode at $\gamma_c$", fontsize=6, pad=1)
        stamp(fig, quick, note=f"DEM: {engine}, {d.steps} steps, {d.seconds:.1f} s")
    return fig
