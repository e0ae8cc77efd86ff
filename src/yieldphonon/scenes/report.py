"""``report.md``: the reproduction against the paper, figure by figure.

The series coefficients come from the generated data module
``numeric/_generated/series_hertz.py`` (derived by the symbolic layer, no
SymPy here). The paper's printed values are typed below as strings, used only
as the comparison column; the comparison is numerical (float64, relative
1e-12), the exact SymPy equality being asserted in ``tests/symbolic``.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

# The paper's printed coefficients (End Matter: eqmain:gammac_expansion, eqmain:thetac_expansion,
# eqmain:O2g, the d_theta^2 Omega_2 line, eqmain:O4, eqmain:analytical_vdos), keyed by the power of h.
PAPER = {
    "gamma_c": {"1": "4/sqrt(3)", "2": "-2/sqrt(3)", "3": "-752*sqrt(3)/243",
                "4": "-(11128*sqrt(3) + 65536*sqrt(6))/2187"},
    "theta_c": {"0": "pi/2", "1": "16*sqrt(3)/(9*sqrt(2))", "2": "(128*sqrt(3) - 242*sqrt(6))/81"},
    "dgamma_Omega2": {"-3/2": "-sqrt(3/2)*243/4096"},
    "dtheta2_Omega2": {"1/2": "9/4"},
    "Omega4": {"5/2": "1"},
    "vdos_prefactor": {"-7/8": "sqrt(3)*gamma(1/4)/(12*sqrt(2)*pi**(3/2)*gamma(3/4))"},
}
_NS = {"sqrt": math.sqrt, "pi": math.pi, "gamma": math.gamma, "__builtins__": {}}
REL_TOL = 1e-12


def _eval(text):
    return float(eval(text, _NS))  # noqa: S307 - constant strings of this module only


def _power(p, q):
    return f"{p}" if q == 1 else f"{p}/{q}"


def series_rows(potential="hertz"):
    """Rows (name, power, exact, float, paper, status) of every cached series coefficient."""
    import importlib

    S = importlib.import_module(f"yieldphonon.numeric._generated.series_{potential}").SERIES
    rows = []
    for name, terms in S.items():
        for p, q, exact, value in terms:
            pw = _power(p, q)
            paper = PAPER.get(name, {}).get(pw) if potential == "hertz" else None
            if paper is None:
                status = "beyond the paper"
            else:
                pv = _eval(paper)
                status = "equal" if abs(pv - value) <= REL_TOL * max(1.0, abs(pv)) else f"differs ({pv:.15g})"
            rows.append((name, pw, exact, value, paper or "", status))
    return rows


def _fmt(x, digits=6):
    if isinstance(x, float):
        if x == 0 or not math.isfinite(x):
            return f"{x}"
        if 1e-3 <= abs(x) < 1e4:
            return f"{x:.{digits}g}"
        return f"{x:.{digits - 1}e}"
    return str(x)


def _atomic_write(path, text):
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=".report.", suffix=".md.tmp", dir=path.parent)
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)
    return path


def render(results, quick=False, engine="aqs", seconds=None):
    """The report's Markdown text (links relative to the report's directory)."""
    by = {r.name: r for r in results}
    L = ["# Reproduction of *Anomalous phonon dispersion near yielding in athermal crystals*", ""]
    L.append(f"Size: {'**quick** (reduced grids; every figure says so)' if quick else 'full (paper scale)'}; "
             f"DEM engine of Fig. 2b: `{engine}`." + (f" Total run time {seconds:.1f} s." if seconds else ""))
    L.append("Units d = m = kappa = 1; Delta_gamma = gamma_c - gamma from the continuum gamma_c unless stated.")
    L.append("")

    # scenes
    L += ["## Figures", "", "| scene | figure | data | seconds |", "| --- | --- | --- | --- |"]
    for r in results:
        L.append(f"| {r.name} | [{r.png.name}]({r.png.name}) | [{r.data.name}]({r.data.name}) | {r.seconds:.2f} |")
    L.append("")

    # series
    L += ["## Series coefficients against the paper (End Matter)", "",
          "Terms c h^power of the exact h-series at the continuum yield point, from the cached symbolic "
          "derivation (`numeric/_generated/series_hertz.py`, read in well under a second); "
          f"status compares the float values to {REL_TOL:g} relative (the exact SymPy equality is asserted in "
          "`tests/symbolic`). `dgamma_Omega2`, `dtheta2_Omega2` and `Omega4` are at (theta_c, gamma_c); "
          "`vdos_prefactor` is the coefficient of h^power omega^{1/2} in D(omega).", "",
          "| name | power of h | exact | float | paper (printed) | status |", "| --- | --- | --- | --- | --- | --- |"]
    for name, pw, exact, value, paper, status in series_rows():
        L.append(f"| {name} | {pw} | `{exact}` | {value:.15g} | {('`' + paper + '`') if paper else ''} | {status} |")
    L.append("")

    # yield point
    L += ["## Yield point (h = 0.05)", "", "| quantity | value | paper | seconds |", "| --- | --- | --- | --- |"]
    if "fig2a" in by:
        m = by["fig2a"].metrics
        L.append(f"| gamma_c, {m['N']} x {m['N']} lattice | {m['gamma_c_lattice']:.12f} | red dotted line of Fig. 2 | "
                 f"{m['seconds_gamma_c_lattice']:.3f} |")
        L.append(f"| gamma_c, continuum | {m['gamma_c_continuum']:.12f} | series: "
                 f"{sum(_eval(v) * 0.05 ** int(k) for k, v in PAPER['gamma_c'].items()):.12f} | "
                 f"{m['seconds_gamma_c_continuum']:.4f} |")
        L.append(f"| exponent of min omega_-^2 against Delta_gamma (Fig. 2a inset) | {m['inset_exponent']:.4f} | 1 | |")
    if "fig3b" in by:
        m = by["fig3b"].metrics
        ser = sum(_eval(v) * 0.05 ** int(k) for k, v in PAPER["theta_c"].items())
        L.append(f"| theta_c, continuum | {m['theta_c']:.12f} rad = {m['theta_c_over_pi']:.8f} pi | series: "
                 f"{ser / math.pi:.8f} pi (Fig. 3b: ~0.5 pi) | {m['seconds_theta_c']:.4f} |")
    L.append("")

    if "fig2b" in by:
        m = by["fig2b"].metrics
        L += ["## DEM stress drop (Fig. 2b)", "", "| quantity | value |", "| --- | --- |",
              f"| engine | {m['engine']}" + (f" (started at gamma = {m['gamma_start']:g}, affine, just below yield)"
                                              if m["engine"] == "lammps" else "") + " |",
              f"| drop strain (last gamma before the stress drop) | {m['gamma_drop']:.10f} |",
              f"| lattice gamma_c (Hessian) | {m['gamma_c_lattice']:.10f} |",
              f"| drop - gamma_c | {m['drop_minus_gamma_c']:.3e} |",
              f"| sigma_xy before the drop | {m['sigma_before_drop']:.8g} |",
              f"| max relative difference of DEM sigma_xy from eqmain:stress below the drop | {m['sigma_rel_error']:.2e} |",
              f"| DEM steps, seconds | {m['dem_steps']}, {m['dem_seconds']:.2f} |", ""]

    if "fig3c" in by:
        m = by["fig3c"].metrics
        L += ["## Dispersion along theta_c (Fig. 3c)", "",
              f"Log-log slope at small k: {m['slope_small_k_gamma0']:.4f} at gamma = 0 (paper: omega ~ k), "
              f"{m['slope_small_k_near']:.4f} at Delta_gamma = 1e-8 for k in [0.03, 0.2] (paper: omega ~ k^2). "
              f"Run time {by['fig3c'].seconds:.2f} s.", ""]

    if "fig3d" in by:
        m = by["fig3d"].metrics
        L += [f"## VDOS (Fig. 3d, {m['N']} x {m['N']} lattice)", "",
              "| strain | low-omega exponent | D / eqmain:analytical_vdos | seconds |", "| --- | --- | --- | --- |"]
        labels = ["gamma = 0"] + [f"Delta_gamma = {d:g}" for d in (1e-2, 1e-4, 1e-8)]
        for lab, e, p, s in zip(labels, m["exponents"], m["prefactor_ratios"], m["vdos_seconds"]):
            L.append(f"| {lab} | {e:.4f} | {p:.4f} | {s:.3f} |")
        L += ["", f"Paper: exponent 1 (Debye) far from yield, 1/2 near it, with the prefactor of "
              f"eqmain:analytical_vdos (ratio 1). Modes with omega_-^2 < 0: {m['negative_modes']}.", ""]

    if "fig4" in by:
        m = by["fig4"].metrics
        L += ["## Collapse (Fig. 4)", "",
              "Deviation of the numerical omega_- along theta_c from y = x sqrt(A h^{3/2} + B h^{-5/2} x^2) "
              "(x = k Delta_gamma^{-1/2} h^2, y = omega_- Delta_gamma^{-1} h^{11/4}), three ways: A, B the paper's "
              "leading coefficients (eqmain:scaled_omega), two terms of the exact h-series, or exact at each h. "
              f"Max over x in [0.01, 10] (k <= {m['k_max']:.3g}). Run time {by['fig4'].seconds:.2f} s.", "",
              "| h | Delta_gamma | l_c | leading | next order | exact at h |", "| --- | --- | --- | --- | --- | --- |"]
        for c in m["curves"]:
            L.append(f"| {c['h']:g} | {c['dgamma']:.3g} | {c['l_c']:.4g} | {c['leading']:.3e} | {c['next']:.3e} | "
                     f"{c['exact']:.3e} |")
        L += [f"| all | | | **{m['deviation_leading']:.3e}** | **{m['deviation_next']:.3e}** | "
              f"**{m['deviation_exact']:.3e}** |", "",
              "The leading-order curve is off by the h-corrections of d_gamma Omega_2 and Omega_4 (the paper's "
              "'minor deviations'); with the coefficients exact at h, what remains is O(Delta_gamma) and falls "
              "tenfold per decade of Delta_gamma.", ""]

    if "fig5" in by:
        m = by["fig5"].metrics
        L += ["## WCA generality (Fig. 5)", "",
              f"Spacing {m['spacing']:.12f} (2^(1/6) - 0.1); continuum gamma_c = {m['gamma_c']:.12f}, "
              f"theta_c = {m['theta_c_over_pi']:.8f} pi; A = -d_gamma Omega_2 = {m['A']:.6g}, "
              f"B = Omega_4 = {m['B']:.6g} (exact at the WCA yield point); crossover x_c = sqrt(A/B) = "
              f"{m['x_crossover']:.4g}. Max deviation from x sqrt(A + B x^2): {m['deviation_exact']:.3e} "
              f"(per Delta_gamma: " + ", ".join(f"{d['dgamma']:.0e}: {d['deviation']:.2e}" for d in m["deviations"])
              + f"). Run time {by['fig5'].seconds:.2f} s.", ""]
    return "\n".join(L) + "\n"


def write_report(out_dir, results, quick=False, engine="aqs", seconds=None):
    """Write ``out_dir/report.md`` atomically; returns its path."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return _atomic_write(out_dir / "report.md", render(results, quick=quick, engine=engine, seconds=seconds))
