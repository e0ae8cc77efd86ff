r"""Fig. 3 (figmain:dispersion): dispersion and VDOS near yielding, h = 0.05.

fig3a
    The continuum omega_-(kx, ky) at gamma = 0 and Delta_gamma = 1e-4, 1e-8
    (colour, Eq. (8)) with the exact first Brillouin zone of each strain
    (:func:`yieldphonon.numeric.zone.zone_polygon`): the soft cross near yield.
fig3b
    omega_-/k against theta/pi at k d = 0.01, 0.1, 1 and several Delta_gamma;
    theta_c marked. Delta_gamma = 1e-6 is dashed and drawn over 1e-8, and
    curves that coincide are named in the panel.
fig3c
    omega_- against k along theta_c (log-log), slopes 1 and 2, and the
    crossover k = 1/l_c of each curve.
fig3d
    D(omega) of the 4000 x 4000 crystal (2000 x 2000 at the quick size), the
    slope 1 (Debye), the paper's Eq. (A27) and the law with C exact at h; the
    ratio D / C omega^{1/2} only where the law applies (near yield).

Delta_gamma is measured from the continuum gamma_c (as in the paper).
"""

from __future__ import annotations

import numpy as np

from yieldphonon.reports.paper import eq_ref
from yieldphonon.figures import TITLES
from yieldphonon.scenes._base import SceneResult, Timer, new_figure, style
from yieldphonon.scenes._common import angular_scene, line_scene, vdos_scene
from yieldphonon.scenes._draw import note, panel_label, stamp, strain_label
from yieldphonon.scenes.fig2 import paper_model

__all__ = ["fig3a", "fig3b", "fig3c", "fig3d", "SIZES"]

DGAMMAS = (1e-2, 1e-4, 1e-6, 1e-8)
SIZES = {
    "fig3a": {"quick": {"n": 151}, "full": {"n": 401}},
    "fig3b": {"quick": {"n_angle": 361, "n_fine": 41}, "full": {"n_angle": 1441, "n_fine": 161}},
    "fig3c": {"quick": {"n_k": 60}, "full": {"n_k": 200}},
    "fig3d": {"quick": {"cells": 2000}, "full": {"cells": 4000}},
}
SOFT = 0.05
"""fig3a's soft fraction: the part of the zone where omega_- < SOFT max omega_-(gamma = 0)."""
ZOOM = 1.0
"""|k d| of the lower row of Fig. 3(a): the crossover 1/l_c = sqrt(A Delta_gamma / B) is ~1 at Delta_gamma = 1e-4."""


def _size(name, quick):
    return SIZES[name]["quick" if quick else "full"]


def fig3a(quick=False, *, model=None, n=None, dgammas=(1e-4, 1e-8)) -> SceneResult:
    """omega_-(kx, ky) maps at gamma = 0 and near yield with the exact Brillouin zone (Fig. 3a).

    Metrics
    -------
    ``n`` (points per axis), ``zone_vertices`` (per map), ``soft_fraction``
    (per map: the part of the zone with omega_- below 5 % of the gamma = 0
    maximum; it grows into the cross near yield).
    """
    from matplotlib.path import Path as MPath

    from yieldphonon.numeric.dispersion import dispersion_map

    n = n or _size("fig3a", quick)["n"]
    model = model or paper_model()
    with Timer() as t_all:
        with Timer() as t_map:
            m0 = dispersion_map(model, gamma=0.0, n=n)
            m1 = dispersion_map(model, dgamma=list(dgammas), n=n)
            # the zoom |k d| < 1 on a log scale: where Delta_gamma = 1e-4 and 1e-8 differ (omega ~ k against k^2)
            z0 = dispersion_map(model, gamma=0.0, n=n, kmax=ZOOM)
            z1 = dispersion_map(model, dgamma=list(dgammas), n=n, kmax=ZOOM)
        WZ = np.concatenate([z0.omega_minus, z1.omega_minus])
        W = np.concatenate([m0.omega_minus, m1.omega_minus])
        zones = list(m0.zone) + list(m1.zone)
        strains = list(m0.strains) + list(m1.strains)
        dg = [None] + [s.dgamma for s in m1.strains]
        S1, S2 = np.meshgrid(m0.s1, m0.s2, indexing="xy")
        pts = np.column_stack([S1.ravel(), S2.ravel()])
        wmax = float(np.nanmax(W[0]))
        frac = []
        for w, z in zip(W, zones):
            inside = MPath(z).contains_points(pts).reshape(S1.shape)
            frac.append(float(np.mean(w[inside & np.isfinite(w)] < SOFT * wmax)))
        with style():
            fig = _draw_3a(m0.s1, m0.s2, W, zones, dg, wmax, model, n, quick, (z0.s1, z0.s2, WZ))
    from yieldphonon.outputs import Variable, strain_variables

    data = {"kx": Variable(m0.s1, ("kx",), "wavenumber", "k_x"), "ky": Variable(m0.s2, ("ky",), "wavenumber", "k_y"),
            "omega_minus": Variable(W, ("strain", "ky", "kx"), "frequency", "signed omega_- (Eq. (8))"),
            **strain_variables([s.gamma for s in strains], [None, *dgammas], dg),
            "b": Variable(np.array([model.reciprocal_vectors(s.gamma) for s in strains]), ("strain", "i", "dim"),
                          "wavenumber", "reciprocal vectors b_i (rows)"),
            "kx_zoom": Variable(z0.s1, ("kx_zoom",), "wavenumber", "k_x of the zoom"),
            "ky_zoom": Variable(z0.s2, ("ky_zoom",), "wavenumber", "k_y of the zoom"),
            "omega_minus_zoom": Variable(WZ, ("strain", "ky_zoom", "kx_zoom"), "frequency",
                                         "signed omega_- for |k d| < 1 (the lower row, log colour)")}
    for i, z in enumerate(zones):
        data[f"zone_{i}"] = Variable(z, (f"vertex_{i}", "xy"), "wavenumber", f"first Brillouin zone of strain {i} (exact)")
    from yieldphonon.numeric.asymptotics import near_yield

    ny = near_yield(model)
    metrics = {"n": n, "soft_fraction": frac, "zone_vertices": [len(z) for z in zones],
               "dgammas": list(map(float, dgammas)), "wmax_gamma0": wmax, "zoom_kmax": ZOOM,
               "k_crossover": [float(1 / ny.l_c(x)) for x in dgammas]}
    return SceneResult("fig3a", TITLES["fig3a"], fig, data, metrics,
                       {"maps": t_map.seconds, "soft_fraction": t_map.seconds}, t_all.seconds, quick, model,
                       {"n": n, "dgammas": list(map(float, dgammas)), "soft_threshold": SOFT})


def _draw_3a(kx, ky, W, zones, dg, wmax, model, n, quick, zoom):
    from matplotlib.colors import LogNorm

    fig = new_figure(7.0, 5.3)
    grid = fig.subplots(2, len(W), sharey="row", sharex="row")
    ext = [kx[0], kx[-1], ky[0], ky[-1]]
    im = None
    for i, ax in enumerate(grid[0]):
        im = ax.imshow(W[i], origin="lower", extent=ext, cmap="viridis", vmin=0, vmax=wmax, interpolation="nearest")
        z = np.vstack([zones[i], zones[i][:1]])
        ax.plot(z[:, 0], z[:, 1], color="w", lw=0.8, gid=f"zone-{i}")
        ax.set_title(strain_label(dg[i]))
        ax.set_xlabel(r"$k_x d$")
        ax.set_aspect("equal")
        ax.set_xlim(ext[0], ext[1])
        ax.set_ylim(ext[2], ext[3])
    grid[0, 0].set_ylabel(r"$k_y d$")
    panel_label(grid[0, 0], "(a)", color="w")
    cb = fig.colorbar(im, ax=list(grid[0]), shrink=0.92, pad=0.015)
    cb.set_label(r"$\omega_-$ (%s)" % eq_ref("eqmain:eigenvalue"))
    zx, zy, WZ = zoom
    zext = [zx[0], zx[-1], zy[0], zy[-1]]
    pos = WZ[np.isfinite(WZ) & (WZ > 0)]
    norm = LogNorm(vmin=max(float(pos.min()), 1e-6), vmax=float(pos.max()))
    for i, ax in enumerate(grid[1]):
        im = ax.imshow(np.where(WZ[i] > 0, WZ[i], np.nan), origin="lower", extent=zext, cmap="magma", norm=norm,
                       interpolation="nearest")
        ax.set_xlabel(r"$k_x d$")
        ax.set_aspect("equal")
        ticks = [-0.5 * zx[-1], 0.0, 0.5 * zx[-1]]  # (no label at the panels' shared edges)
        ax.set_xticks(ticks)
        ax.set_yticks(ticks)
    grid[1, 0].set_ylabel(r"$k_y d$ (zoom)")
    cb = fig.colorbar(im, ax=list(grid[1]), shrink=0.92, pad=0.015)
    cb.set_label(r"$\omega_-$, log scale")
    note(grid[1, -1], r"$\omega_-\sim k$ out to $k\,l_c\sim1$" "\n" r"at $\Delta\gamma=10^{-4}$, $\sim k^2$ at $10^{-8}$",
         x=0.03, y=0.03, ha="left", color="w")
    stamp(fig, quick, f"continuum, {model.label}; {n} x {n} points per map; white: first Brillouin zone; "
                      f"lower row: |k d| < {zx[-1]:g}")
    return fig


def fig3b(quick=False, *, model=None, k=(0.01, 0.1, 1.0), dgammas=DGAMMAS) -> SceneResult:
    """omega_-/k against theta at several k and Delta_gamma; theta_c marked (Fig. 3b).

    Metrics
    -------
    ``theta_c`` (radians, continuum), ``theta_c_over_pi``, ``theta_min_over_pi``
    (the minimum at the smallest k and Delta_gamma, which approaches theta_c),
    ``dip_ratio`` (per k: omega_-/k at theta_c against sqrt(A Delta_gamma + B k^2),
    Eq. (A19)), ``coinciding`` (per k: pairs of strains whose curves agree to 2 %).
    """
    s = _size("fig3b", quick)
    return angular_scene("fig3b", TITLES["fig3b"], model or paper_model(), quick, k=k, dgammas=dgammas,
                         n_angle=s["n_angle"], n_fine=s["n_fine"], panel="(b)")


def fig3c(quick=False, *, model=None, dgammas=DGAMMAS) -> SceneResult:
    """omega_- against k along theta_c, log-log, slopes 1 and 2 (Fig. 3c).

    Metrics
    -------
    ``slope_small_k_gamma0`` (log-log slope for k in [1e-4, 1e-3] at gamma = 0: 1),
    ``slope_small_k_near`` (k in [0.03, 0.2] at the smallest Delta_gamma: 2),
    ``k_crossover`` (1/l_c per Delta_gamma), ``A``, ``B`` (near_yield).
    """
    return line_scene("fig3c", TITLES["fig3c"], model or paper_model(), quick,
                      n_k=_size("fig3c", quick)["n_k"], dgammas=dgammas, panel="(c)")


def fig3d(quick=False, *, model=None, cells=None, dgammas=(1e-2, 1e-4, 1e-8), method="histogram", bins=120) -> SceneResult:
    """The VDOS D(omega) of the N x N crystal at gamma = 0 and near yield (Fig. 3d).

    Metrics
    -------
    ``cells`` (N), ``exponent_gamma0`` (low-omega log-log slope at gamma = 0: 1),
    ``exponent_near`` (smallest Delta_gamma: 1/2), ``ratio_paper_near`` (D against
    the paper's Eq. (A27)), ``ratio_exact_near`` (against C omega^{1/2} with C
    exact at h), ``strains`` (per strain: exponent, fit range, ratios only where
    the law applies), ``negative_modes``.
    """
    from yieldphonon.reports.paper import printed_value

    model = model or paper_model()
    cells = cells or _size("fig3d", quick)["cells"]
    paper = None
    if model.is_paper_family and model.potential.name == "hertz":
        c = float(printed_value("vdos_prefactor", "-7/8"))
        paper = (c * model.h ** (-7 / 8), 0.5, eq_ref("eqmain:analytical_vdos"))
    return vdos_scene("fig3d", TITLES["fig3d"], model, quick, cells=cells, dgammas=dgammas,
                      method=method, bins=bins, paper_law=paper, panel="(d)")
