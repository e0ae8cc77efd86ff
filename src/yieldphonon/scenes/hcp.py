r"""The crystal with a basis: hcp Hertz, h = 0.05, prismatic shear x || [2-1-10], y || [01-10], positive sense.

hcp
    Four panels on the relaxed path (:mod:`yieldphonon.numeric.basis`), every criterion's strain from
    :func:`~yieldphonon.numeric.basis.criteria.basis_stability` (none re-derived here):

    (a) the criteria against gamma, each divided by its value at gamma = 0: min over directions of
        lambda_min of the relaxed acoustic tensor Lambda_2 (the Schur complement of the optical block) and of the
        affine one (sublattices clamped, dashed, for contrast), both by
        :func:`~yieldphonon.numeric.basis.homogeneous.ellipticity_value`; the lowest eigenvalue of the zone-centre
        Hessian H_ss of the internal shifts (optical-Gamma, :func:`~yieldphonon.numeric.basis.relaxed_path`'s
        ``h_min``); Born's lowest eigenvalue with the relaxed elastic constants
        (:func:`~yieldphonon.numeric.basis.homogeneous.born_value`); each crossing marked at its strain;
    (b) the internal shift |s(gamma)| of the second sublattice (:func:`~yieldphonon.numeric.basis.relaxed_path`);
    (c) sigma_xy of the relaxed crystal and of the affine one;
    (d) every branch (3 acoustic, 3 optical) along seekpath's hcp path
        (:func:`~yieldphonon.numeric.bandpath.band_path`) at rest and at ``near`` times the first instability's
        strain.
"""

from __future__ import annotations

import numpy as np

from yieldphonon.figures import TITLES
from yieldphonon.scenes._base import SceneResult, Timer, new_figure, style
from yieldphonon.scenes._draw import RED, mark_vertical, note, stamp

__all__ = ["ORIENTATION", "SIZES", "H", "hcp", "hcp_model"]

ORIENTATION = "x=[2-1-10],y=[01-10]"
H = 0.05
SIZES = {"quick": {"n_gamma": 13, "points": 9, "M": 6}, "full": {"n_gamma": 41, "points": 41, "M": None}}
"""Strains on the curves, points per band segment, zone grid of the finite-k search (None: the package's)."""
CURVES = (("long_wave", "long-wave: $\\min_u\\lambda_{\\min}(\\Lambda_2)$, relaxed", "#D55E00", "-"),
          ("long_wave_unrelaxed", "long-wave, affine (contrast)", "#D55E00", (0, (4, 1.6))),
          ("optical", "optical-$\\Gamma$: $\\lambda_{\\min}(H_{ss})$", "#0072B2", "-"),
          ("born", "Born: $\\lambda_{\\min}(B)$, relaxed", "#009E73", (0, (1.2, 1.2))))
NAMES = {"long_wave": "long-wave", "long_wave_unrelaxed": "long-wave-unrelaxed", "optical": "optical-gamma",
         "born": "born", "finite_k": "finite-k"}
KIND = {"long_wave": "Omega2", "long_wave_unrelaxed": "Omega2", "born": "stress"}


def hcp_model(h=H, orientation=ORIENTATION):
    """The crystal of this scene: hcp Hertz, overlap ``h``, prismatic shear (x || [2-1-10], y || [01-10])."""
    from yieldphonon.model import BasisModel

    return BasisModel("hcp", "hertz", h=h, orientation=orientation)


def _size(quick):
    return SIZES["quick" if quick else "full"]


def hcp(quick=False, *, model=None, n_gamma=None, points=None, M=None, near=0.98) -> SceneResult:
    """The criteria, the internal shift, the stress and every branch of a crystal with a basis on its relaxed path.

    Parameters
    ----------
    model : BasisModel, optional
        Default :func:`hcp_model`.
    n_gamma : int, optional
        Strains of the curves, from 0 to 1.3 times the largest criterion's strain (within the relaxed path).
    points : int, optional
        Points per segment of the band path.
    M : int, optional
        Zone grid of the finite-k search (:func:`~yieldphonon.numeric.basis.criteria.basis_stability`).
    near : float
        The bands' second strain, as a fraction of the first instability's.

    Metrics
    -------
    ``gamma_long_wave``, ``gamma_long_wave_unrelaxed``, ``gamma_optical``, ``gamma_finite_k``, ``gamma_born``,
    ``gamma_lattice`` (signed; None: holds on the relaxed path), ``first``, ``gamma_first``, ``instability``,
    ``reach``, ``u_c`` and ``polarisation`` (relaxed long-wave, lab frame), ``unrelaxed_over_relaxed`` (the affine
    long-wave strain over the relaxed one), ``shift_at_first`` (|s| at gamma_first, d), ``sigma_xy_at_first`` and
    ``sigma_xy_affine_at_first``, ``at_rest`` (each curve's value at gamma = 0), ``gamma_near``,
    ``min_acoustic_near`` (the lowest branch's minimum away from Gamma at gamma_near: its first point next to
    Gamma, resolution-bound), ``lowest_branch_ratio_min`` (min over the path, k != 0, of the lowest branch at
    gamma_near over its value at rest), ``optical_gamma_point``
    (the lowest optical omega at Gamma, at rest and near), ``tick_labels``, ``cells`` (the periodic crystal).
    """
    from yieldphonon.numeric.bandpath import band_path
    from yieldphonon.numeric.basis import basis_stability, relaxed_path
    from yieldphonon.numeric.basis.homogeneous import born_value, ellipticity_value
    from yieldphonon.numeric.basis.state import basis_state
    from yieldphonon.outputs import Variable, strain_variables

    model = model or hcp_model()
    s = _size(quick)
    n_gamma = int(n_gamma or s["n_gamma"])
    points = int(points or s["points"])
    M = M if M is not None else s["M"]
    timings = {}
    with Timer() as t_all:
        with Timer() as t:
            rep = basis_stability(model, M=M)
        for k in ("gamma_long_wave", "gamma_long_wave_unrelaxed", "gamma_optical", "gamma_finite_k", "gamma_born",
                  "gamma_lattice", "gamma_first"):
            timings[k] = rep.seconds
        timings["stability"] = t.seconds
        crit = {"long_wave": rep.long_wave, "long_wave_unrelaxed": rep.long_wave_unrelaxed, "optical": rep.optical,
                "born": rep.born, "finite_k": rep.finite_k}
        marks = [abs(c.gamma) for c in crit.values() if c.gamma is not None]
        g_hi = 1.3 * max(marks) if marks else model.gamma_max
        g_hi = min(g_hi, rep.reach * (1 - 1e-6))
        gam = model.sense * np.linspace(0.0, g_hi, n_gamma)
        with Timer() as t:
            path = relaxed_path(model, gam)
            states = [basis_state(model, float(g), path.s[i]) for i, g in enumerate(gam)]
            curves = {"long_wave": np.array([ellipticity_value(st, relaxed=True).value for st in states]),
                      "long_wave_unrelaxed": np.array([ellipticity_value(basis_state(model, float(g)),
                                                                           relaxed=False).value for g in gam]),
                      "optical": np.asarray(path.h_min, dtype=float),
                      "born": np.array([born_value(model, st)[0] for st in states])}
        timings["curves"] = t.seconds
        norm = {k: v / v[0] if np.isfinite(v[0]) and v[0] > 0 else v for k, v in curves.items()}
        shift = np.linalg.norm(path.s[:, 1:, :], axis=-1).max(axis=-1)  # the largest site shift, d
        gf = rep.gamma_first
        with Timer() as t:
            at_first = relaxed_path(model, [gf]) if gf is not None else None
        timings["shift_at_first"] = timings["sigma_xy_at_first"] = t.seconds
        g_near = near * gf if gf is not None else None
        with Timer() as t:
            bands = band_path(model, gamma=[0.0] if g_near is None else [0.0, g_near], points=points)
        timings["bands"] = t.seconds
        W = bands.omega
        away = np.any(bands.q != 0, axis=1)
        at_gamma = ~away
        d = model.dim
        with style():
            fig = _draw(np.abs(gam), norm, shift, path, crit, rep, bands, g_near, near, model, quick, points)
    lw = rep.long_wave
    metrics = {
        "gamma_long_wave": lw.gamma, "gamma_long_wave_unrelaxed": rep.long_wave_unrelaxed.gamma,
        "gamma_optical": rep.optical.gamma, "gamma_finite_k": rep.finite_k.gamma, "gamma_born": rep.born.gamma,
        "gamma_lattice": rep.lattice.gamma, "cells": list(rep.lattice.cells), "first": rep.first,
        "gamma_first": gf, "instability": rep.instability, "stable_at_rest": rep.stable_at_rest, "reach": rep.reach,
        "u_c": None if lw.soft_direction is None else list(lw.soft_direction),
        "polarisation": None if lw.polarisation is None else list(lw.polarisation),
        "unrelaxed_over_relaxed": (rep.long_wave_unrelaxed.gamma / lw.gamma
                                   if lw.gamma and rep.long_wave_unrelaxed.gamma is not None else None),
        "shift_at_first": None if at_first is None else float(np.linalg.norm(at_first.s[0, 1:], axis=-1).max()),
        "sigma_xy_at_first": None if at_first is None else float(at_first.stress[0, 0, 1]),
        "sigma_xy_affine_at_first": None if at_first is None else float(at_first.stress_affine[0, 0, 1]),
        "at_rest": {k: float(v[0]) for k, v in curves.items()}, "gamma_near": g_near,
        "min_acoustic_near": float(np.min(W[-1][away, 0])) if g_near is not None else None,
        "lowest_branch_ratio_min": (float(np.min(W[-1][away, 0] / W[0][away, 0])) if g_near is not None else None),
        "optical_gamma_point": [float(np.min(W[i][at_gamma, d])) for i in range(len(W))],
        "tick_labels": bands.ticks()[1], "orientation": model.orientation.label}
    data = {**strain_variables(gam),
            "shift": Variable(path.s, ("strain", "site", "axis"), "length",
                              "internal shift of each sublattice (site 0 fixed)"),
            "shift_norm": Variable(shift, ("strain",), "length", "largest |s| of the sublattices"),
            "sigma_xy": Variable(path.stress[:, 0, 1], ("strain",), "stress", "relaxed sigma_xy"),
            "sigma_xy_affine": Variable(path.stress_affine[:, 0, 1], ("strain",), "stress", "affine sigma_xy"),
            "omega2_optical": Variable(path.omega2_optical, ("strain",), "frequency^2",
                                       "lowest optical omega^2 at k = 0 (relaxed)"),
            "h_ss_min_ratio": Variable(norm["optical"], ("strain",), "1",
                                       "lowest eigenvalue of H_ss over its value at gamma = 0"),
            "long_wave": Variable(curves["long_wave"], ("strain",), "Omega2",
                                  "min over u of lambda_min(Lambda_2(u)), relaxed"),
            "long_wave_unrelaxed": Variable(curves["long_wave_unrelaxed"], ("strain",), "Omega2",
                                            "min over u of lambda_min(Lambda_2(u)), affine (sublattices clamped)"),
            "born": Variable(curves["born"], ("strain",), "stress", "Born's lowest eigenvalue (relaxed C)"),
            "band_gamma": Variable(np.array([st.gamma for st in bands.strains]), ("band_strain",), "1",
                                   "strains of the bands (signed)"),
            "omega_bands": Variable(W, ("band_strain", "point", "branch"), "frequency",
                                    "signed omega_j of every branch along the path (relaxed)"),
            "distance": Variable(bands.distance, ("point",), "wavenumber", "distance along the unsheared path"),
            "tick_distance": Variable(bands.ticks()[0], ("tick",), "wavenumber", "labelled points"),
            "tick_label": Variable(np.array(bands.ticks()[1]), ("tick",), "1", "labels (seekpath's)")}
    params = {"n_gamma": n_gamma, "points": points, "M": M, "near": near, "orientation": model.orientation.label}
    notes = [("long-wave-unrelaxed is the affine crystal (sublattices clamped, not in equilibrium): for contrast, "
              "never 'first'")]
    return SceneResult("hcp", TITLES["hcp"], fig, data, metrics, timings, t_all.seconds, quick, model, params,
                       notes=notes)


def _fmt(g):
    return "never" if g is None else f"{abs(g):.4f}"


def _draw(g, norm, shift, path, crit, rep, bands, g_near, near, model, quick, points):
    from yieldphonon.numeric.bandpath import tex_label

    fig = new_figure(7.0, 5.6)
    gs = fig.add_gridspec(2, 3, height_ratios=(1.1, 0.9), width_ratios=(1.7, 1.0, 1.0))
    a, b, c = (fig.add_subplot(gs[0, i]) for i in range(3))
    x_hi = float(g.max())
    # (a) the criteria, each strain in its legend entry
    missing = []
    for key, text, col, ls in CURVES:
        cr = crit[key]
        at = "" if cr.gamma is None or abs(cr.gamma) > x_hi else rf", $\gamma={abs(cr.gamma):.4f}$"
        a.plot(g, norm[key], color=col, ls=ls, lw=1.3, label=text + at)
        if at:
            mark_vertical(a, abs(cr.gamma), None, color=col, ls=":", lw=1.0, gid=f"criterion-{key}")
        else:
            missing.append(NAMES[key])
    fk = crit["finite_k"]
    if fk.gamma is not None and abs(fk.gamma) <= x_hi:
        mark_vertical(a, abs(fk.gamma), None, color="0.3", ls=":", lw=1.0, gid="criterion-finite_k")
        note(a, rf"finite-k: $\gamma={abs(fk.gamma):.4f}$", x=0.97, y=0.55, color="0.3")
    else:
        missing.append("finite-k")
    a.axhline(0, color="0.5", lw=0.6)
    a.set_xlabel(r"$|\gamma|$")
    a.set_ylabel("criterion / its value at $\\gamma=0$")
    a.set_xlim(0, x_hi)
    a.set_ylim(-1.3, 1.1)
    a.set_title("(a) criteria", loc="left")
    gf = rep.gamma_first
    # (b) the internal shift
    b.plot(g, shift, color="0.15", lw=1.3, label="$|s|$, relaxed")
    b.set_xlabel(r"$|\gamma|$")
    b.set_ylabel("internal shift $|s|$ ($d$)")
    b.set_xlim(0, x_hi)
    b.set_title("(b) internal shift", loc="left")
    # (c) the stress
    c.plot(g, path.stress[:, 0, 1], color="0.15", lw=1.3, label="relaxed")
    c.plot(g, path.stress_affine[:, 0, 1], color="0.15", lw=1.1, ls=(0, (4, 1.6)), label="affine")
    c.set_xlabel(r"$|\gamma|$")
    c.set_ylabel(r"$\sigma_{xy}$")
    c.set_xlim(0, x_hi)
    c.set_title(r"(c) stress $\sigma_{xy}$", loc="left")
    c.legend(loc="lower right")
    if gf is not None:
        for ax in (b, c):
            mark_vertical(ax, abs(gf), None, color=RED, ls=":", lw=1.0, gid="gamma-first")
        note(b, rf"first: {rep.first}" + "\n" + rf"$\gamma={abs(gf):.4f}$", x=0.04, y=0.96, ha="left", va="top",
             color=RED)
    a.legend(loc="lower left", fontsize=8, handlelength=2.4, borderaxespad=0.3, title_fontsize=8,
             title=("holds on the path: " + ", ".join(missing)) if missing else None)
    # (d) every branch along the path
    d = fig.add_subplot(gs[1, :])
    x = bands.distance
    W = bands.omega
    n = bands.segment_nqpoint[0]
    starts = [0] + [i for i in range(1, len(bands.segments)) if bands.segments[i][0] != bands.segments[i - 1][1]]
    ends = starts[1:] + [len(bands.segments)]
    parts = [slice(p * n, q * n) for p, q in zip(starts, ends)]
    styles = [{"color": "0.25", "ls": "-", "lw": 1.1, "zorder": 2},
              {"color": RED, "ls": (0, (4, 1.6)), "lw": 1.1, "zorder": 3}]
    labels = [r"$\gamma=0$"] + ([rf"$\gamma={near:g}\,\gamma_{{\rm first}}={abs(g_near):.4f}$"] if g_near else [])
    for i in range(len(W)):
        for j, sl in enumerate(parts):
            for br in range(W.shape[-1]):
                d.plot(x[sl], W[i, sl, br], label=labels[i] if j == 0 and br == 0 else None, **styles[i])
    pos, lab = bands.ticks()
    for p in pos[1:-1]:
        d.axvline(p, color="0.6", lw=0.6, zorder=1)
    d.axhline(0.0, color="0.3", lw=0.7, zorder=1)
    d.set_xticks(pos)
    d.set_xticklabels(["|".join(tex_label(t) for t in s.split("|")) for s in lab])
    d.set_xlim(float(x[0]), float(x[-1]))
    d.set_xlabel("wave vector along the path (hcp, seekpath)")
    d.set_ylabel(r"$\omega_j$ (signed)")
    d.set_title(f"(d) every branch ({model.dim} acoustic, {W.shape[-1] - model.dim} optical), relaxed crystal",
                loc="left")
    d.set_ylim(min(0.0, float(np.min(W))) - 0.05, 1.25 * float(np.max(W)))
    d.legend(loc="upper center", ncol=2)
    stamp(fig, quick, f"hcp hertz, $h={model.h:g}$, x$\\parallel$[2$\\bar{{1}}\\bar{{1}}$0], "
                      f"y$\\parallel$[01$\\bar{{1}}$0], positive shear; {points} points per segment")
    return fig
