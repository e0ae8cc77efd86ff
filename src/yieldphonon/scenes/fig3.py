"""Fig. 3: dispersion and VDOS near yielding, h = 0.05 (figmain:dispersion).

fig3a
    The continuum omega_-(kx, ky) at gamma = 0 and Delta_gamma = 1e-4, 1e-8
    (colour), with the first Brillouin zone; the soft cross near yield.
fig3b
    omega_-/k against theta/pi at several k and Delta_gamma; theta_c marked.
fig3c
    omega_- against k along theta_c (log-log) with the slopes 1 and 2.
fig3d
    D(omega) of the 4000 x 4000 lattice (smaller with ``quick``), slopes 1
    and 1/2 and the asymptote eqmain:analytical_vdos.

Delta_gamma is measured from the continuum gamma_c (as in the paper).
"""

from __future__ import annotations

import math

import numpy as np

from yieldphonon.scenes._plot import (SceneResult, strain_colour, Timer, figure, mark_vertical, out_paths,
                                      panel_label, save_npz, save_png, slope_guide, stamp, strain_label, style)

H = 0.05
DGAMMAS_3A = (1e-4, 1e-8)
DGAMMAS = (1e-2, 1e-4, 1e-6, 1e-8)
DGAMMAS_3D = (1e-2, 1e-4, 1e-8)
K_3B = (0.01, 0.1, 1.0)
N_VDOS = 4000
N_VDOS_QUICK = 2000
BINS = 120
MIN_COUNTS = 20


def _strain_rows(fn, h, dgammas, **kw):
    """Run ``fn`` at gamma = 0 and at each Delta_gamma; returns (gamma=0 result, dgamma result)."""
    return fn(h, gamma=0.0, **kw), fn(h, dgamma=list(dgammas), **kw)


def _zone_mask(b, kx, ky):
    """1 inside the first Brillouin zone (Voronoi cell of 0 among n1 b1 + n2 b2), 0 outside."""
    KX, KY = np.meshgrid(kx, ky, indexing="xy")
    d0 = KX**2 + KY**2
    inside = np.ones_like(d0, dtype=bool)
    for n1 in range(-2, 3):
        for n2 in range(-2, 3):
            if n1 == 0 and n2 == 0:
                continue
            g = n1 * b[0] + n2 * b[1]
            inside &= d0 <= (KX - g[0]) ** 2 + (KY - g[1]) ** 2
    return inside.astype(float)


def fig3a(out_dir, quick=False, h=H, n=None, **opts) -> SceneResult:
    """omega_-(kx, ky) maps at gamma = 0 and near yield (Fig. 3a).

    Metrics
    -------
    ``n`` (grid points per axis), ``min_omega_on_axis_theta_c`` is not computed;
    ``soft_fraction`` per map: the fraction of the zone with omega_- below 5 % of
    its gamma = 0 maximum (grows near yield: the cross).
    """
    from yieldphonon.numeric.dispersion import dispersion_map

    n = (151 if quick else 401) if n is None else n
    with Timer() as t:
        m0, m1 = _strain_rows(dispersion_map, h, DGAMMAS_3A, n=n)
        W = np.concatenate([m0.omega_minus, m1.omega_minus])
        gam = np.concatenate([m0.gamma, m1.gamma])
        dg = np.concatenate([[np.nan], m1.dgamma])
        bs = np.concatenate([m0.b, m1.b])
        masks = np.array([_zone_mask(b, m0.kx, m0.ky) for b in bs])
        wmax = np.nanmax(W[0])
        frac = [float(np.nanmean(np.where(masks[i] > 0, W[i] < 0.05 * wmax, np.nan))) for i in range(len(W))]
        png, data = out_paths(out_dir, "fig3a", "npz")
        save_npz(data, kx=m0.kx, ky=m0.ky, omega_minus=W, gamma=gam, dgamma=dg, b=bs, h=h)
        with style():
            fig = figure(7.0, 2.55)
            axes = fig.subplots(1, 3, sharey=True)
            ext = [m0.kx[0], m0.kx[-1], m0.ky[0], m0.ky[-1]]
            for i, ax in enumerate(axes):
                im = ax.imshow(W[i], origin="lower", extent=ext, cmap="viridis", vmin=0, vmax=wmax,
                               interpolation="nearest")
                ax.contour(m0.kx, m0.ky, masks[i], levels=[0.5], colors="w", linewidths=0.6)
                ax.set_title(strain_label(0.0) if i == 0 else strain_label(gam[i], dg[i]), fontsize=8)
                ax.set_xlabel(r"$k_x d$")
                ax.set_aspect("equal")
            axes[0].set_ylabel(r"$k_y d$")
            panel_label(axes[0], "(a)")
            axes[0].texts[-1].set_color("w")
            cb = fig.colorbar(im, ax=list(axes), shrink=0.9, pad=0.01)
            cb.set_label(r"$\omega_-$")
            stamp(fig, quick, note=f"continuum, h = {h:g}, {n} x {n} points per map")
            save_png(fig, png)
    return SceneResult("fig3a", png, data, t.seconds, {"n": n, "soft_fraction": frac})


def fig3b(out_dir, quick=False, h=H, k=K_3B, **opts) -> SceneResult:
    """omega_-/k against theta at several k and Delta_gamma; theta_c marked (Fig. 3b).

    Metrics
    -------
    ``theta_c`` (radians, continuum), ``theta_c_over_pi``, ``seconds_theta_c``
    (the continuum yield solve), ``theta_min_over_pi`` (the minimum of omega_-/k
    at the smallest k and Delta_gamma, which approaches theta_c).
    """
    from yieldphonon.numeric import gamma_c_continuum
    from yieldphonon.numeric.dispersion import angular

    with Timer() as t:
        with Timer() as t_c:
            cy = gamma_c_continuum(h)
        # a uniform grid, refined around theta_c where the dip is sharp, theta_c itself included
        th = np.linspace(0.0, np.pi, 361 if quick else 1441)[1:-1]
        th = np.unique(np.concatenate([th, cy.theta_c + np.linspace(-0.02, 0.02, 41 if quick else 161)]))
        a0, a1 = _strain_rows(angular, h, DGAMMAS, k=k, theta=th)
        R = np.concatenate([a0["omega_over_k"], a1["omega_over_k"]])  # (strain, k, theta)
        dg = np.concatenate([[np.nan], a1["dgamma"]])
        gam = np.concatenate([a0["gamma"], a1["gamma"]])
        jmin = int(np.argmin(R[-1, 0]))
        png, data = out_paths(out_dir, "fig3b", "npz")
        save_npz(data, theta=th, k=np.asarray(k), omega_over_k=R, gamma=gam, dgamma=dg, theta_c=cy.theta_c, h=h)
        with style():
            fig = figure(7.0, 2.4)
            axes = fig.subplots(1, len(k), sharey=False)
            for j, (ax, kv) in enumerate(zip(axes, k)):
                for i in range(len(R)):
                    ax.semilogy(th / np.pi, R[i, j], color=strain_colour(dg[i]), lw=1.0,
                                label=strain_label(0.0) if i == 0 else strain_label(gam[i], dg[i]))
                mark_vertical(ax, cy.theta_c / np.pi, r"$\theta_c$" if j == 0 else None, text_y=0.08)
                ax.set_xlabel(r"$\theta/\pi$")
                ax.set_title(rf"$kd={kv:g}$", fontsize=8)
                ax.set_xlim(0, 1)
            axes[0].set_ylabel(r"$\omega_-/k$")
            axes[0].legend(loc="lower left", fontsize=5.5, frameon=False, bbox_to_anchor=(0.0, 0.1))
            panel_label(axes[0], "(b)")
            stamp(fig, quick, note=rf"continuum, h = {h:g}; theta_c = {cy.theta_c / np.pi:.6f} pi")
            save_png(fig, png)
    return SceneResult("fig3b", png, data, t.seconds, {
        "theta_c": cy.theta_c, "theta_c_over_pi": cy.theta_c / np.pi, "seconds_theta_c": t_c.seconds,
        "gamma_c_continuum": cy.gamma_c, "theta_min_over_pi": float(th[jmin] / np.pi)})


def fig3c(out_dir, quick=False, h=H, **opts) -> SceneResult:
    """omega_- against k along theta_c, log-log, slopes 1 and 2 (Fig. 3c).

    Metrics
    -------
    ``slope_small_k_gamma0`` (log-log slope at the smallest k, gamma = 0: 1) and
    ``slope_small_k_near`` (at the smallest Delta_gamma, k in [0.03, 0.2], past the crossover: 2).
    """
    from yieldphonon.numeric.dispersion import along_theta_c

    kk = np.logspace(-4, math.log10(math.pi), 60 if quick else 200)
    with Timer() as t:
        r0, r1 = _strain_rows(along_theta_c, h, DGAMMAS, k=kk)
        W = np.concatenate([r0["omega_minus"], r1["omega_minus"]])
        dg = np.concatenate([[np.nan], r1["dgamma"]])
        gam = np.concatenate([r0["gamma"], r1["gamma"]])

        def slope(w, lo, hi):
            m = (kk >= lo) & (kk <= hi)
            return float(np.polyfit(np.log(kk[m]), np.log(w[m]), 1)[0])

        s0 = slope(W[0], 1e-4, 1e-3)
        s1 = slope(W[-1], 3e-2, 2e-1)
        png, data = out_paths(out_dir, "fig3c", "npz")
        save_npz(data, k=kk, omega_minus=W, gamma=gam, dgamma=dg, theta=r0["theta"], h=h)
        with style():
            fig = figure(3.4, 2.7)
            ax = fig.add_subplot()
            for i in range(len(W)):
                ax.loglog(kk, W[i], color=strain_colour(dg[i]), lw=1.1,
                          label=strain_label(0.0) if i == 0 else strain_label(gam[i], dg[i]))
            ax.set_xlabel(r"$kd$")
            ax.set_ylabel(r"$\omega_-$")
            slope_guide(ax, 1.0, 2e-4, 3 * W[0, np.searchsorted(kk, 2e-4)], decades=1.5, where="above")
            slope_guide(ax, 2.0, 1e-2, W[-1, np.searchsorted(kk, 1e-2)] / 30, decades=1.3, where="below")
            ax.legend(loc="lower right", fontsize=5.5, frameon=False)
            panel_label(ax, "(c)")
            ax.text(0.03, 0.86, rf"along $\theta_c={r0['theta'] / np.pi:.4f}\pi$", transform=ax.transAxes, fontsize=6)
            stamp(fig, quick, note=f"continuum, h = {h:g}")
            save_png(fig, png)
    return SceneResult("fig3c", png, data, t.seconds, {"slope_small_k_gamma0": s0, "slope_small_k_near": s1})


def fig3d(out_dir, quick=False, h=H, N=None, **opts) -> SceneResult:
    """VDOS D(omega) of an N x N lattice at gamma = 0 and near yield (Fig. 3d).

    Metrics
    -------
    ``N``, ``exponent_gamma0`` (low-omega log-log slope at gamma = 0: 1),
    ``exponent_near`` and ``prefactor_ratio_near`` (at the smallest Delta_gamma:
    1/2 and D / eqmain:analytical_vdos), ``exponents`` and ``prefactor_ratios``
    (every strain), ``negative_modes`` (total), ``vdos_seconds`` (each VDOS).
    """
    from yieldphonon.numeric.vdos import vdos, vdos_prefactor_leading

    N = (N_VDOS_QUICK if quick else N_VDOS) if N is None else N
    with Timer() as t:
        runs = [vdos(h, gamma=0.0, Nx=N, bins=BINS)] + [vdos(h, dgamma=d, Nx=N, bins=BINS) for d in DGAMMAS_3D]
        c, p = vdos_prefactor_leading("hertz")
        png, data = out_paths(out_dir, "fig3d", "npz")
        save_npz(data, omega=np.array([r.omega for r in runs]), D=np.array([r.D for r in runs]),
                 omega_edges=np.array([r.omega_edges for r in runs]), gamma=np.array([r.gamma for r in runs]),
                 dgamma=np.array([np.nan] + [r.dgamma for r in runs[1:]]),
                 negative_modes=np.array([r.negative_modes for r in runs]), N=N, h=h)
        with style():
            fig = figure(3.4, 2.7)
            ax = fig.add_subplot()
            for i, r in enumerate(runs):
                m = r.counts >= MIN_COUNTS  # bins with too few modes for a density are not drawn
                ax.loglog(r.omega[m], r.D[m], color=strain_colour(np.nan if i == 0 else r.dgamma), lw=1.0,
                          label=strain_label(0.0) if i == 0 else strain_label(r.gamma, r.dgamma))
            near = runs[-1]
            wgrid = np.logspace(math.log10(near.omega[0]), math.log10(near.omega[-1]) - 0.3, 50)
            ax.loglog(wgrid, c * h**p * np.sqrt(wgrid), "k--", lw=0.8, label="Eq. (analytical VDOS)")
            w0 = runs[0]
            j = np.searchsorted(w0.omega, w0.fit_range[0])
            slope_guide(ax, 1.0, w0.omega[j], w0.D[j] / 6, decades=1.0, where="below")
            x0 = wgrid[0] * 2
            slope_guide(ax, 0.5, x0, c * h**p * math.sqrt(x0) / 4, decades=1.5, where="below")
            ax.set_xlabel(r"$\omega$")
            ax.set_ylabel(r"$D(\omega)$")
            ax.legend(loc="upper left", bbox_to_anchor=(0.0, 0.9), fontsize=5.5, frameon=False)
            panel_label(ax, "(d)")
            ax.text(0.97, 0.03, rf"$N_x=N_y={N}$", transform=ax.transAxes, fontsize=6, ha="right")
            stamp(fig, quick, note=f"h = {h:g}, {2 * (N * N - 1):,} modes per curve" + (" (paper: 4000 x 4000)" if N != 4000 else ""))
            save_png(fig, png)
    return SceneResult("fig3d", png, data, t.seconds, {
        "N": N, "exponent_gamma0": runs[0].low_omega_exponent, "exponent_near": near.low_omega_exponent,
        "prefactor_ratio_near": near.prefactor_ratio, "dgamma_near": near.dgamma,
        "exponents": [r.low_omega_exponent for r in runs], "prefactor_ratios": [r.prefactor_ratio for r in runs],
        "negative_modes": int(sum(r.negative_modes for r in runs)), "vdos_seconds": [r.seconds for r in runs]})
