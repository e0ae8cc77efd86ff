r"""``report.md``: the reproduction against the paper, figure by figure, rendered from ``manifest.json``.

Every number comes with the run time of the computation behind it and the
paper's equation numbers (:mod:`.paper`); the series coefficients are read
from the committed data (no SymPy) and compared with the paper's printed
values at 30 digits (the exact equality is asserted by the tests). The report
is rendered from the whole manifest (:mod:`.manifest`), so running one scene
updates its section and keeps the others; entries of another size than the
latest run are flagged at the top and in their section.
"""

from __future__ import annotations

import time
from pathlib import Path

from yieldphonon.figures import TITLES
from yieldphonon.reports import markdown as md
from yieldphonon.reports.paper import eq_ref, series_comparison

__all__ = ["render", "write_report", "SECTIONS", "REPORT_NAME"]

REPORT_NAME = "report.md"
TITLE = "# Reproduction of *Anomalous phonon dispersion near yielding in athermal crystals*"


def _sec(entry, key, name=None):
    s = (entry.get("timings") or {}).get(key if name is None else name)
    return md.fmt_seconds(s)


def _head(name, entry, heading, level=2):
    lines = [f"{'#' * level} {heading}", ""]
    status = f"Size **{entry['size']}**, run {entry['run']} ({entry['date']}), {md.fmt_seconds(entry['seconds'])} in all"
    if entry.get("model"):
        status += f"; model: {entry['model']}"
    lines += [status + ".", ""]
    if entry.get("stale"):
        lines += [f"> ⚠ **Stale:** {entry['stale']}.", ""]
    return lines


def _notes(entry):
    return [f"- {n}" for n in entry.get("notes") or []] + ([""] if entry.get("notes") else [])


# --------------------------------------------------------------------------- #
# sections, one per scene
# --------------------------------------------------------------------------- #
def _fig2a(e):
    m = e["metrics"]
    rows = [[f"gamma_c, {' x '.join(map(str, m['cells']))} crystal (red dotted line)", md.fmt(m["gamma_c_lattice"], 12),
             f"{eq_ref('eqmain:eigenvalue')}", _sec(e, "gamma_c_lattice")],
            ["gamma_c, continuum", md.fmt(m["gamma_c_continuum"], 12), eq_ref("eqmain:lambda_0", "eqmain:lambda_theta_0"),
             _sec(e, "gamma_c_continuum")],
            ["lattice - continuum (finite size)", md.fmt(m["lattice_minus_continuum"], 4), "", ""],
            ["exponent of min omega_-^2 against Delta_gamma (inset; paper: 1)", md.fmt(m["inset_exponent"], 5),
             eq_ref("eqmain:lambda_expansion_yielding"), _sec(e, "inset_exponent")]]
    for k in m.get("kinks", []):
        rows.append([f"kink: softest allowed k changes {k['from_text']} -> {k['to_text']}".replace("\\mathbf{b}", "b")
                     .replace("_", ""), md.fmt(k["gamma"], 8), "", _sec(e, "kinks")])
    lines = md.table(["quantity", "value", "paper", "seconds"], rows, "lrll") + [""]
    lines += ["The soft wave vectors of the finite crystal at gamma_c lie at theta/pi = "
              f"{', '.join(md.fmt(t, 6) for t in sorted(set(m['soft_k_theta_over_pi'] or [])))}; "
              "the kink in the curve is where the softest allowed k switches branch (marked in the figure), not a "
              "change of the physics.", ""]
    return lines


def _fig2b(e):
    m = e["metrics"]
    start = f" from gamma = {m['gamma_start']:.6g} (affine, just below yield)" if m["engine"] == "lammps" else ""
    rows = [["engine", f"{m['engine']}{start}", "", ""],
            ["drop strain (last gamma before the stress drop)", md.fmt(m["gamma_drop"], 10), "red dotted line",
             _sec(e, "dem")],
            ["Hessian gamma_c of the same box", md.fmt(m["gamma_c_lattice"], 10), eq_ref("eqmain:eigenvalue"),
             _sec(e, "gamma_c_lattice")],
            ["drop - gamma_c", md.fmt(m["drop_minus_gamma_c"], 4), "0", ""],
            ["sigma_xy before the drop", md.fmt(m["sigma_before_drop"], 8), "", ""],
            ["max relative difference of the DEM sigma_xy from Eq. (2) below the drop", md.fmt(m["sigma_rel_error"], 3),
             eq_ref("eqmain:stress") + " (sigma = -P)", _sec(e, "sigma_rel_error")],
            ["DEM steps, particles", f"{m['dem_steps']}, {m['particles']}", eq_ref("eqmain:eom_dem"), ""]]
    return md.table(["quantity", "value", "paper", "seconds"], rows, "llll") + [""]


def _fig3a(e):
    m = e["metrics"]
    labels = ["gamma = 0"] + [f"Delta_gamma = {d:g}" for d in m["dgammas"]]
    rows = [[lab, md.fmt(f, 4), str(v)] for lab, f, v in zip(labels, m["soft_fraction"], m["zone_vertices"])]
    return (md.table(["map", "part of the zone with omega_- < 5 % of its gamma = 0 maximum", "zone vertices"], rows,
                     "lrr")
            + ["", f"{m['n']} x {m['n']} points per map ({md.fmt_seconds(e['timings']['maps'])}); the zone is the exact "
                   "polygon of each strain (`numeric.zone.zone_polygon`).", ""])


def _fig3b(e):
    m = e["metrics"]
    rows = [["theta_c, continuum", f"{md.fmt(m['theta_c'], 12)} rad = {md.fmt(m['theta_c_over_pi'], 9)} pi",
             f"~0.5 pi; series {eq_ref('eqmain:thetac_expansion')}", _sec(e, "theta_c")],
            ["minimum of omega_-/k at k d = 0.01, smallest Delta_gamma", f"{md.fmt(m['theta_min_over_pi'], 9)} pi",
             "theta_c", _sec(e, "scan")]]
    for kv, r in zip(e["parameters"]["k"], m["dip_ratio"]):
        rows.append([f"dip at theta_c, k d = {kv:g}: omega_-/k / sqrt(A dg + B k^2)", md.fmt(r, 6),
                     eq_ref("eqmain:lambda_expansion_yielding"), ""])
    return md.table(["quantity", "value", "paper", "seconds"], rows, "llll") + [""]


def _fig3c(e, analogue=False):
    m = e["metrics"]
    pre = "2D analogue: " if analogue else ""
    rows = [["log-log slope, k in [1e-4, 1e-3], gamma = 0", md.fmt(m["slope_small_k_gamma0"], 5), "omega ~ k",
             _sec(e, "slope_small_k_gamma0")],
            [f"log-log slope, k in [0.03, 0.2], Delta_gamma = {m['dgammas'][-1]:g}", md.fmt(m["slope_small_k_near"], 5),
             "omega ~ k^2", _sec(e, "slope_small_k_near")],
            ["A = -d_gamma Omega_2, B = Omega_4 at u_c (exact at h)", f"{md.fmt(m['A'], 7)}, {md.fmt(m['B'], 7)}",
             pre + eq_ref("eqmain:O2g", "eqmain:O4"), ""]]
    rows += [[f"crossover k = 1/l_c = sqrt(A Delta_gamma / B) at Delta_gamma = {d:g}", md.fmt(k, 5),
              pre + "k ~ Delta_gamma^{1/2}/h^2", ""] for d, k in zip(m["dgammas"], m["k_crossover"])]
    return md.table(["quantity", "value", "paper", "seconds"], rows, "llll") + [""]


def _vdos_rows(m, e, paper):
    rows = []
    for r in m["strains"]:
        lab = "gamma = 0" if r["dgamma"] is None else f"Delta_gamma = {r['dgamma']:g}"
        win = f"[{md.fmt(r['fit_range'][0], 3)}, {md.fmt(r['fit_range'][1], 3)}]"
        cells = [lab, md.fmt(r["exponent"], 4), win]
        if paper:
            cells.append(md.fmt(r["ratio_paper"], 5) if r["law_applies"] else "— (law does not apply)")
        cells += [md.fmt(r["ratio_exact"], 5) if r["law_applies"] else "— (law does not apply)",
                  md.fmt_seconds(r["seconds"])]
        rows.append(cells)
    return rows


def _fig3d(e):
    m = e["metrics"]
    heads = ["strain", "low-omega exponent", "fit window (omega)", f"D / {eq_ref('eqmain:analytical_vdos')}",
             "D / C omega^{1/2}, C exact at h", "seconds"]
    lines = [f"{m['cells']} x {m['cells']} crystal ({m['modes']:,} modes), method {m['method']}.", ""]
    lines += md.table(heads, _vdos_rows(m, e, True), "lllllr") + [""]
    lines += [f"Paper: exponent 1 (Debye) far from yield, 1/2 near it, with the prefactor of "
              f"{eq_ref('eqmain:analytical_vdos')}, C = {md.fmt(m.get('paper_law_C'), 6)} at this h (exact at h: "
              f"{md.fmt(m['law_C'], 6)}). The ratio is given only where the law applies: its crossover frequency "
              "sqrt(2) A Delta_gamma / sqrt(B) lies below the fit window (not at gamma = 0, Debye regime). "
              f"Modes with omega_-^2 < 0: {m['negative_modes']}.", ""]
    return lines


def _fig4(e):
    m = e["metrics"]
    rows = [[md.fmt(c["h"]), md.fmt(c["dgamma"], 3), md.fmt(c.get("l_c_paper"), 4), md.fmt(c["l_c"], 4),
             md.fmt(c["leading"], 4), md.fmt(c["next"], 4), md.fmt(c["exact"], 4)] for c in m["curves"]]
    rows.append(["all", "", "", "", f"**{md.fmt(m['deviation_leading'], 4)}**", f"**{md.fmt(m['deviation_next'], 4)}**",
                 f"**{md.fmt(m['deviation_exact'], 4)}**"])
    lines = [f"Deviation max over x of |y / y_pred - 1|, x = k Delta_gamma^(-1/2) h^{m['powers'][0]}, y = omega_- "
             f"Delta_gamma^(-1) h^{m['powers'][1]} (powers derived from the series; the paper: 2 and 11/4), "
             f"k <= {md.fmt(m['k_max'], 3)}, computed in {_sec(e, 'deviation_exact')}. Columns: the paper's leading "
             f"coefficients ({eq_ref('eqmain:scaled_omega')}), two terms of the exact series, and -d_gamma Omega_2, "
             f"Omega_4 exact at each h ({eq_ref('eqmain:O2g', 'eqmain:O4')}).", ""]
    lines += md.table(["h", "Delta_gamma", "l_c = h^2 Delta_gamma^(-1/2) (paper)", "sqrt(B/(A Delta_gamma)) (exact)",
                       "leading", "next order", "exact at h"], rows, "rrrrrrr") + [""]
    lines += [f"The caption's crossover at x ~ 1: with the paper's c = {md.fmt(m['c_paper'], 6)} the two terms of "
              f"{eq_ref('eqmain:scaled_omega')} balance at x = sqrt(c) = {md.fmt(m['x_crossover_paper'], 4)}. The "
              "leading-order curve is off by the h-corrections of d_gamma Omega_2 and Omega_4 (the paper's 'minor "
              "deviations'); with the coefficients exact at h what remains is O(Delta_gamma).", ""]
    return lines


def _fig5(e):
    m = e["metrics"]
    rows = [["spacing (2^(1/6) - 0.1)", md.fmt(m["spacing"], 12), "Fig. 5 caption", ""],
            ["gamma_c, continuum", md.fmt(m["gamma_c"], 12), "", _sec(e, "gamma_c")],
            ["theta_c", f"{md.fmt(m['theta_c_over_pi'], 9)} pi", "", _sec(e, "theta_c")],
            ["A = -d_gamma Omega_2 (exact)", md.fmt(m["A"], 7), "", _sec(e, "A")],
            ["B = Omega_4 (exact)", md.fmt(m["B"], 7), "", _sec(e, "B")],
            ["crossover x_c = sqrt(A/B)", md.fmt(m["x_crossover"], 4), f"caption: ~{m['x_crossover_caption']}", ""],
            ["max deviation from x sqrt(A + B x^2)", md.fmt(m["deviation_exact"], 4),
             eq_ref("eqmain:scaled_omega") + " form",
             _sec(e, "deviation_exact")]]
    rows += [[f"  deviation at Delta_gamma = {d['dgamma']:.0e}", md.fmt(d["deviation"], 3), "", ""]
             for d in m["deviations"]]
    lines = md.table(["quantity", "value", "paper", "seconds"], rows, "llll") + [""]
    lines += [f"The crossover of the WCA collapse sits at x_c = sqrt(A/B) = {md.fmt(m['x_crossover'], 3)} in units "
              "m = d = epsilon = 1, not at ~1 as the caption reads: A and B are exact here, and x ~ 1 would need "
              "A ~ B. In the variable X = x sqrt(B/A) = k l_c the crossover is at 1 (see the fcc collapse).", ""]
    return lines


def _fcc_criteria(e):
    m = e["metrics"]

    def g(v):
        return md.fmt(v, 10) if v is not None else "does not fail for |gamma| <= gamma_max"

    rows = [["long-wave (strong ellipticity, continuum gamma_c)", g(m["gamma_long_wave"]), _sec(e, "gamma_long_wave")],
            ["finite-k (zone-interior phonon)", g(m["gamma_finite_k"]), _sec(e, "gamma_finite_k")],
            ["Born (stressed stiffness)", g(m["gamma_born"]), _sec(e, "gamma_born")]]
    lines = md.table(["criterion", "fails at gamma", "seconds"], rows, "lll") + [""]
    u = m.get("soft_direction")
    lines += [f"First dynamical instability: **{m['instability']}** at gamma_c = {md.fmt(m['gamma_c'], 10)}"
              + (f", soft direction u_c = ({', '.join(md.fmt(x, 6) for x in u)}) (lab frame, x || [1-10], y || [111])"
                 if u else "") + f"; first of all three: {m['first']}. The curves "
              f"({md.fmt_seconds(e['timings'].get('curves'))}) are each divided by their value at gamma = 0.", ""]
    return lines


def _fcc_angular(e):
    m = e["metrics"]
    rows = [["continuum gamma_c", md.fmt(m["gamma_c"], 10), _sec(e, "gamma_c")],
            ["angle of the minimum at k d = 0.01, smallest Delta_gamma (from u_c)", md.fmt(m["angle_min_near"], 6),
             _sec(e, "scan")]]
    rows += [[f"dip at u_c, k d = {kv:g}: omega_-/k / sqrt(A dg + B k^2)", md.fmt(r, 6), ""]
             for kv, r in zip(e["parameters"]["k"], m["dip_ratio"])]
    return md.table(["quantity", "value", "seconds"], rows, "lll") + [""]


def _fcc_line(e):
    return _fig3c(e, analogue=True)


def _fcc_vdos(e):
    m = e["metrics"]
    heads = ["strain", "low-omega exponent", "fit window (omega)", "D / C omega^{3/2}, C exact at h", "seconds"]
    lines = [f"{m['cells']}^3 crystal ({m['modes']:,} modes), method {m['method']}; the grid resolves omega >= "
             f"{md.fmt(m['omega_resolution'], 3)}. Law: D ~ C omega^{{3/2}}, C = {md.fmt(m['law_C'], 6)} "
             "(near_yield, exact at h).", ""]
    lines += md.table(heads, _vdos_rows(m, e, False), "lllll") + [""]
    lines += [f"Debye exponent {m['debye_exponent']} at gamma = 0; near yield the fitted exponent lies between 3/2 and "
              f"2 because the fit window sits above the asymptotic regime (the 3D soft set is a line with two stiff "
              f"transverse directions); D / C omega^{{3/2}} = {md.fmt(m['ratio_at_window_start'], 4)} at the lower edge "
              "of the window and falls towards 1 as omega decreases (lower panel of the figure).", ""]
    return lines


def _fcc_collapse(e):
    m = e["metrics"]
    rows = [[md.fmt(c["h"]), md.fmt(c["dgamma"], 3), md.fmt(c["A"], 6), md.fmt(c["B"], 6), md.fmt(c["l_c"], 5),
             md.fmt(c["deviation"], 4)] for c in m["curves"]]
    lines = md.table(["h", "Delta_gamma", "A (exact)", "B (exact)", "l_c", "max deviation"], rows, "rrrrrr") + [""]
    lines += [f"Max over all curves {md.fmt(m['deviation_exact'], 4)} (k <= {md.fmt(m['k_max'], 3)}; "
              f"{_sec(e, 'deviation_exact')}); every h and Delta_gamma falls on X sqrt(1 + X^2), X = k l_c.", ""]
    return lines


def _fcc_surface(e):
    m = e["metrics"]
    w = m.get("weakest") or {}
    rows = [["weakest shear system: normal (crystal), shear direction s", f"{w.get('normal_label', '—')}, "
             f"s = ({', '.join(md.fmt(x, 4) for x in w.get('direction', []))}) at psi = {md.fmt(w.get('shear_angle'))}",
             _sec(e, "weakest")],
            ["its gamma_c (first dynamical instability); which fails first", f"{md.fmt(w.get('gamma_c'), 10)}; "
             f"{w.get('instability', '—')}, first of all: {w.get('first', '—')}", ""],
            ["min over directions of |gamma_c|, range over the planes",
             " to ".join(md.fmt(x, 6) for x in m["gamma_c_min_range"]), ""]]
    rows += [[f"gamma_c of {k} (README orientation, on the grid)", md.fmt(v, 10), ""] for k, v in m["marked"].items()]
    rows += [[f"planes whose weakest system fails first by {k}", str(v), ""] for k, v in m["first_counts"].items()]
    return (md.table(["quantity", "value", "seconds"], rows, "lll")
            + ["", f"{m['systems']} shear systems ({m['normals']} plane normals x {m['directions']} directions, both "
               f"senses), {m['failed']} failed points; computed by `yp.sweep` in {_sec(e, 'sweep')}.", ""])


def _band_paths(e):
    m, par = e["metrics"], e.get("parameters") or {}
    strains = (["gamma = 0"] + [f"Delta_gamma = {d:g}" for d in par.get("dgammas", (1e-2, 1e-4))]
               + [f"gamma = {par.get('past', 1.02):g} gamma_c"])
    lines = []
    for crystal in ("fcc", "triangular"):
        if f"{crystal}_min_omega" not in m:
            continue
        rows = [[st, md.fmt(w, 4), str(n)] for st, w, n in zip(strains, m[f"{crystal}_min_omega"],
                                                                 m[f"{crystal}_negative_points"])]
        lines += [f"{crystal}: path {' - '.join(m[f'{crystal}_tick_labels'])}, gamma_c = "
                  f"{md.fmt(m[f'{crystal}_gamma_c'], 10)}; the soft branch changes sign on it past yield: "
                  f"{m[f'{crystal}_sign_change']}.", ""]
        lines += md.table(["strain", "min omega_0 on the path (k != 0)", "points with omega^2 < 0"], rows, "lll")
        lines += [""]
    return lines


def _hcp(e):
    m = e["metrics"]

    def g(v):
        return md.fmt(v, 10) if v is not None else "does not fail on the relaxed path"

    rows = [["long-wave, relaxed (strong ellipticity of the Schur complement)", g(m["gamma_long_wave"]),
             _sec(e, "gamma_long_wave")],
            ["long-wave, affine (sublattices clamped; contrast, never first)", g(m["gamma_long_wave_unrelaxed"]), ""],
            ["optical-Gamma (H_ss of the internal shifts)", g(m["gamma_optical"]), ""],
            ["finite-k (every branch over the zone)", g(m["gamma_finite_k"]), ""],
            ["Born (relaxed elastic constants, stress terms)", g(m["gamma_born"]), ""],
            [f"periodic {' x '.join(map(str, m['cells']))} crystal (every branch)", g(m["gamma_lattice"]), ""]]
    lines = md.table(["criterion", "fails at gamma", "seconds"], rows, "lll") + [""]
    u = m.get("u_c")
    lines += [f"First to fail: **{m['first']}** at gamma = {md.fmt(m['gamma_first'], 10)}"
              + (f", u_c = ({', '.join(md.fmt(x, 6) for x in u)}) (lab frame, {m['orientation']})" if u else "")
              + (f"; affine / relaxed long-wave strain {md.fmt(m['unrelaxed_over_relaxed'], 5)}"
                 if m.get("unrelaxed_over_relaxed") is not None else "") + ".", ""]
    if m.get("gamma_first") is not None:
        rows = [["largest internal shift |s| at gamma_first (d)", md.fmt(m["shift_at_first"], 6),
                 _sec(e, "shift_at_first")],
                ["sigma_xy at gamma_first: relaxed, affine", f"{md.fmt(m['sigma_xy_at_first'], 8)}, "
                 f"{md.fmt(m['sigma_xy_affine_at_first'], 8)}", ""],
                [f"lowest branch's minimum on the path (k != 0) at gamma = {md.fmt(m['gamma_near'], 6)}",
                 md.fmt(m["min_acoustic_near"], 5), _sec(e, "bands")],
                ["min over the path (k != 0) of the lowest branch near / at rest", md.fmt(m["lowest_branch_ratio_min"], 5),
                 ""],
                ["lowest optical omega at Gamma: at rest, near", ", ".join(md.fmt(x, 6)
                                                                           for x in m["optical_gamma_point"]), ""]]
        lines += md.table(["quantity", "value", "seconds"], rows, "lll") + [""]
    lines += [f"The curves ({md.fmt_seconds(e['timings'].get('curves'))}) are each divided by their value at gamma "
              f"= 0; the strains are those of `basis_stability` ({_sec(e, 'stability')}).", ""]
    return lines


_RENDER = {"band_paths": _band_paths, "fig2a": _fig2a, "fig2b": _fig2b, "fig3a": _fig3a, "fig3b": _fig3b, "fig3c": _fig3c, "fig3d": _fig3d,
           "fig4": _fig4, "fig5": _fig5, "fcc_criteria": _fcc_criteria, "fcc_angular": _fcc_angular,
           "fcc_line": _fcc_line, "fcc_vdos": _fcc_vdos, "fcc_collapse": _fcc_collapse, "fcc_surface": _fcc_surface,
           "hcp": _hcp}
SECTIONS = {name: (TITLES[name], _RENDER[name]) for name in TITLES}
"""Scene name -> (heading: the figure's one title, renderer of its section), in figure order."""


def _series_section():
    t0 = time.perf_counter()
    rows = series_comparison("hertz")
    secs = time.perf_counter() - t0
    lines = ["## Series coefficients against the paper (End Matter)", "",
             "Terms c h^power of the exact h-series at the continuum yield point, from the committed data "
             "(`numeric/_generated/series_hertz.py`, derived by `symbolic/`); the paper's printed values "
             "(`reports/paper.py`) are parsed as safe expressions and compared at 30 digits "
             f"({md.fmt_seconds(secs)} for the whole table); `tests/reports/test_paper.py` proves the exact equality "
             "with SymPy. `dgamma_Omega2`, `dtheta2_Omega2` and `Omega4` are at (theta_c, gamma_c); `vdos_prefactor` "
             "is the coefficient of h^power omega^(1/2) in D(omega).", ""]
    body = [[r["name"], f"({r['equation']})", r["power"], md.code(r["exact"]), md.fmt(r["value"], 15),
             md.code(r["printed"]) if r["printed"] else "", r["status"]] for r in rows]
    lines += md.table(["name", "Eq.", "power of h", "derived (exact)", "float", "paper (printed)", "status"], body,
                      "lllllll") + [""]
    return lines


def _series3d_section():
    from yieldphonon.numeric import series

    table = series.table3d()
    if not table:
        return []
    names = ("gamma_c", "dgamma_Omega2", "kappa_1", "kappa_2", "Omega4", "vdos_prefactor")
    lines = ["### The exact 3D h-series (fcc Hertz)", "",
             "Terms c h^power at the continuum yield point of fcc, order 1 (gamma_c to h^4, the leading term of the "
             "rest), from the committed data (`numeric/_generated/series3d_fcc.py`, derived by `symbolic/series3d*.py`); "
             "`tests/symbolic/test_series3d.py` confirms each against the 30-digit root (gamma_c truncated at h^n "
             "misses it by O(h^{n+1})) and the leading terms against the numbers exact at h. `kappa_1`, `kappa_2`: the "
             "principal curvatures of Omega_2 at u_c; `vdos_prefactor`: C of D = C omega^{3/2}.", ""]
    body = []
    for case, rows in table.items():
        for name in names:
            for p, q, exact, value in rows[name]:
                body.append([case, name, f"{p}/{q}" if q != 1 else str(p), md.code(exact), md.fmt(value, 12)])
    lines += md.table(["case", "name", "power of h", "exact", "float"], body, "lllll") + [""]
    return lines


def _units():
    return ("Units d = m = kappa = 1 (epsilon = 1 for WCA); k includes 2 pi; Delta_gamma = gamma_c - gamma from the "
            "continuum gamma_c unless stated. Equation numbers are the paper's: (1)-(9) main text, (A1)-(A27) End Matter.")


def render(manifest) -> str:
    """The Markdown text of ``report.md`` for a :class:`~yieldphonon.reports.manifest.Manifest` (links relative)."""
    from yieldphonon import __version__

    sc = manifest.scenes
    order = [n for n in SECTIONS if n in sc] + [n for n in sc if n not in SECTIONS]
    L = [TITLE, "", f"yieldphonon {__version__}. {_units()}", ""]
    sizes = manifest.sizes()
    latest = manifest.latest
    if len(sizes) == 1:
        (size,) = sizes
        L.append(f"**Size: {size}** for every scene here" + (" (reduced grids; every figure says so)." if size == "quick"
                                                              else " (the paper's scale)."))
    elif sizes:
        parts = "; ".join(f"{s}: {', '.join(n)}" for s, n in sorted(sizes.items()))
        L.append(f"**Mixed sizes** — {parts}. Entries marked ⚠ differ from the latest run "
                 f"({latest['size'] if latest else '?'}); rerun them to make the directory uniform.")
    runs = sorted({e["run"] for e in sc.values()})
    if len(runs) > 1:
        L.append(f"Scenes from {len(runs)} runs (" + ", ".join(
            f"run {r['id']}: {r['date']}, {r['size']}" for r in manifest.runs if r["id"] in runs) + ").")
    missing = [n for n in SECTIONS if n not in sc]
    if missing:
        L.append(f"Not in this directory: {', '.join(missing)} (`yieldphonon reproduce NAME --out DIR` adds them).")
    total = sum(e["seconds"] for e in sc.values())
    L += [f"Run time of the scenes listed: {md.fmt_seconds(total)}.", ""]
    L += ["## Figures", ""]
    rows = []
    for n in order:
        e = sc[n]
        figs = [f for f in e["files"] if f.rsplit(".", 1)[-1] in ("png", "pdf", "svg")]
        data = [f for f in e["files"] if f.endswith((".npz", ".csv", ".nc"))]
        rows.append([n, e["title"], e["size"] + (" ⚠" if e.get("stale") else ""),
                     " ".join(md.link(f.rsplit(".", 1)[-1], f) for f in figs), " ".join(md.link(f, f) for f in data),
                     md.fmt_seconds(e["seconds"])])
    L += md.table(["scene", "what", "size", "figure", "data (+ .json sidecar)", "seconds"], rows, "llllll") + [""]
    L += _series_section()
    in_3d = False
    for n in order:
        if n not in SECTIONS:
            continue
        if n.startswith("fcc") and not in_3d:
            in_3d = True
            L += ["## 3D: fcc Hertz crystal, h = 0.05, x || [1-10], y || [111]", "",
                  "The paper's analysis carried to 3D with the same numeric layer: the long-wave yield, the soft "
                  "direction u_c, the near-yield coefficients A, B and the VDOS law D ~ C omega^{3/2} (exact at h; their "
                  "exact h-series below).", ""]
            L += _series3d_section()
        heading, fn = SECTIONS[n]
        e = sc[n]
        L += _head(n, e, heading, 3 if n.startswith("fcc") else 2)
        L += fn(e)
        L += _notes(e)
    return "\n".join(L).rstrip() + "\n"


def write_report(manifest) -> Path:
    """Render and write ``report.md`` next to the manifest, atomically; returns its path."""
    from yieldphonon._io import atomic_write

    path = Path(manifest.out_dir) / REPORT_NAME
    atomic_write(path, render(manifest))
    return path
