r"""Work-precision report: error against a stated reference versus run time, on the model API.

:func:`work_precision` measures each headline quantity of the paper's crystal
(triangular Hertz, h = 0.05) over a ladder of costs and returns rows
``{"quantity", "method", "parameters", "error", "reference", "seconds"}``:

``gamma_c lattice``
    The N x N yield strain (:func:`~yieldphonon.numeric.lattice.lattice_yield`)
    against N, relative to the continuum gamma_c at 40 digits.
``gamma_c continuum``, ``theta_c continuum``
    The float64 solve and the mpmath refinement at 20 and 30 digits
    (:func:`~yieldphonon.numeric.yielding.continuum_yield`), relative to 40 digits.
``gamma_c series``, ``theta_c series``
    The exact h-series truncated at order 1 (the paper's print), 2 (the
    committed data) and, on request, 3 (the symbolic cache; SymPy, imported
    then only), at h = 0.01 and h, relative to the 40-digit root.
``gamma_c series 3D``, ``gamma_c continuum 3D``
    The exact fcc h-series (full report only): :mod:`yieldphonon.reports.series3d_rows`.
``omega2_minus``
    omega_-^2 along theta_c at small k near yield, several Delta_gamma: the
    float64 kernel against mpmath at the same rounded inputs (the kernel's own
    error); float64 with gamma = gamma_c - Delta_gamma formed in float64,
    :func:`~yieldphonon.numeric.precision.omega2_checked` and
    :func:`~yieldphonon.numeric.precision.omega2_precise` at 20 and 30 digits
    against 50 digits at the exact Delta_gamma (the whole pipeline's error).
``vdos exponent``, ``vdos prefactor_ratio``
    The low-omega fit of D(omega) of N x N crystals at Delta_gamma = 1e-8,
    histogram and triangle methods, against the analytic limit (exponent 1/2;
    ratio 1 to the law C omega^{1/2} with C exact at h, :func:`~yieldphonon.numeric.asymptotics.near_yield`).
``vdos cumulative``, ``vdos3d cumulative``
    N(< omega) at low frequencies (2D: 0.01, 0.032, 0.1; fcc: 0.03, 0.055, 0.1) at Delta_gamma = 1e-8: the
    adaptive ray count at rtol 1e-2, 1e-4, 1e-6 (fcc: 1e-2, 1e-3, 1e-4) and the uniform grids (histogram,
    simplices) against the adaptive count at rtol 1e-9 (fcc: 1e-6)
    (:func:`~yieldphonon.numeric.vdos.adaptive.cumulative`).
``dispersion scaled``
    omega_- along theta_c against the numerics at 50 digits: the float64
    numerics and the asymptotic curve sqrt(A Delta_gamma k^2 + B k^4) with the
    paper's leading coefficients, two series terms, and A, B exact at h.

Timings use :meth:`timeit.Timer.autorange` (seconds per call). The solvers
are timed through their uncached forms (the public functions memoise per
model). Errors are relative (max over the sampled points) unless the row's
``reference`` says otherwise. No SymPy at module level, no matplotlib backend set.
"""

from __future__ import annotations

import math
import timeit

import numpy as np

from yieldphonon.model.model import FCC_ORIENTATIONS, paper_model

__all__ = ["work_precision", "KEYS", "QUANTITIES", "markdown_table", "text_table", "slug", "plot_quantity",
           "write_outputs", "check_out_dir", "SECTIONS"]

KEYS = ("quantity", "method", "parameters", "error", "reference", "seconds")
QUANTITIES = ("gamma_c lattice", "gamma_c continuum", "theta_c continuum", "gamma_c series", "theta_c series",
              "omega2_minus", "vdos exponent", "vdos prefactor_ratio", "vdos cumulative", "vdos3d exponent",
              "vdos3d prefactor_ratio", "vdos3d cumulative", "dispersion scaled")
SECTIONS = ("reference roots", "gamma_c", "series", "series3d", "omega2", "vdos", "vdos3d", "dispersion")
REF_DIGITS = 40
K_MAX = 0.2
"""Largest wave number of the scaled-dispersion rows (beyond it the deviation measures the zone)."""


def _measure(fn):
    """(result, seconds per call): one call for the result, then :meth:`timeit.Timer.autorange`."""
    out = fn()
    n, total = timeit.Timer(fn).autorange()
    return out, total / n


def _row(quantity, method, parameters, error, reference, seconds):
    return {"quantity": quantity, "method": method, "parameters": parameters, "error": float(error),
            "reference": reference, "seconds": float(seconds)}


def _root(model, digits=REF_DIGITS):
    """(gamma_c, theta_c) of the continuum as mpmath numbers to ``digits`` digits."""
    from yieldphonon.numeric.yielding import continuum_yield

    return continuum_yield(model, precise=True, digits=digits).precise


# --------------------------------------------------------------------------- #
def _gamma_c_rows(model, Ns, root):
    import mpmath as mp

    from yieldphonon.numeric.lattice import _lattice_yield
    from yieldphonon.numeric.yielding import _continuum_yield

    gref, tref = root
    ref = f"continuum gamma_c, {REF_DIGITS}-digit root (continuum_yield precise); relative"
    tref_text = f"continuum theta_c, {REF_DIGITS}-digit root; relative"
    rows = []
    h = model.h
    _lattice_yield(model, 6)  # warm-up: SciPy import and caches
    for N in Ns:
        y, s = _measure(lambda N=N: _lattice_yield(model, N))
        rows.append(_row("gamma_c lattice", "brentq on min_k lambda_min (float64)", {"h": h, "N": N},
                         abs(mp.mpf(y.gamma_c) / gref - 1), ref, s))
    c, s = _measure(lambda: _continuum_yield(model))
    rows.append(_row("gamma_c continuum", "float64 (bracket + brentq, Newton on the sphere)", {"h": h},
                     abs(mp.mpf(c.gamma_c) / gref - 1), ref, s))
    rows.append(_row("theta_c continuum", "float64 (bracket + brentq, Newton on the sphere)", {"h": h},
                     abs(mp.mpf(c.theta_c) / tref - 1), tref_text, s))
    for dps in (20, 30):
        cp, s = _measure(lambda dps=dps: _continuum_yield(model, precise=True, digits=dps))
        g, t = cp.precise
        rows.append(_row("gamma_c continuum", f"mpmath refinement, {dps} digits", {"h": h, "dps": dps},
                         abs(g / gref - 1), ref, s))
        rows.append(_row("theta_c continuum", f"mpmath refinement, {dps} digits", {"h": h, "dps": dps},
                         abs(t / tref - 1), tref_text, s))
    return rows


def _series_terms(order):
    """{name: [(power, coefficient float)]} of gamma_c and theta_c at ``order`` (1 = the paper's print)."""
    from yieldphonon.numeric import series

    table = series.table("hertz")
    committed = int(_committed_order())
    if order <= committed:
        drop = committed - order
        return {name: [(p / q, c) for p, q, _, c in (rows[:len(rows) - drop] if drop else rows)]
                for name, rows in table.items() if name in ("gamma_c", "theta_c")}
    import sympy as sp  # the order beyond the committed data only: the symbolic cache (may derive)

    from yieldphonon.symbolic.cache import cached_yield_series
    from yieldphonon.symbolic.symbols import UNITS

    ys = cached_yield_series("hertz", order)
    return {name: [(float(t.power), float(sp.N(sp.sympify(t.coefficient, strict=True).subs(UNITS), 30))) for t in ys.series[name]]
            for name in ("gamma_c", "theta_c")}


def _committed_order():
    """The order of the committed series data."""
    import importlib

    return importlib.import_module("yieldphonon.numeric._generated.series_hertz").ORDER


def _series_rows(hs, orders, roots):
    rows = []
    for order in orders:
        terms = _series_terms(order)
        for h in hs:
            gref, tref = roots[h]
            for name in ("gamma_c", "theta_c"):
                tt = terms[name]
                val, s = _measure(lambda tt=tt, h=h: sum(c * h**p for p, c in tt))
                ref = float(gref if name == "gamma_c" else tref)
                rows.append(_row(f"{name} series", f"h-series order {order} ({len(tt)} terms)",
                                 {"h": h, "order": order, "terms": len(tt)}, abs(val / ref - 1),
                                 f"continuum {name}, {REF_DIGITS}-digit root; relative", s))
    return rows


# --------------------------------------------------------------------------- #
def _omega2_rows(model, dgammas, n_k):
    import mpmath as mp

    from yieldphonon.numeric.precision import gamma_c_precise, omega2_checked, omega2_precise
    from yieldphonon.numeric.spectrum import omega2
    from yieldphonon.numeric.strain import resolve_strain

    h = model.h
    gc_p, tc_p = gamma_c_precise(model, 50)
    kk = np.logspace(-4, 0, n_k)
    K = np.stack([kk * math.cos(float(tc_p)), kk * math.sin(float(tc_p))], -1)  # float64 k along theta_c
    same = "mpmath 50 digits at the same rounded inputs (kernel error); max relative over k"
    exact = "mpmath 50 digits at the exact requested dgamma (pipeline error); max relative over k"
    rows = []

    def rel(a, b):
        with mp.workdps(50):
            return float(max(abs(mp.mpf(float(x)) / y - 1) if not isinstance(x, mp.mpf) else abs(x / y - 1)
                             for x, y in zip(a, b)))

    for dg in dgammas:
        par = {"h": h, "dgamma": dg, "k": [1e-4, 1.0], "n_k": n_k, "theta": "theta_c"}
        ref_exact = omega2_precise(model, K, dgamma=dg, dps=50)[:, 0]
        with mp.workdps(60):
            g64 = float(gc_p - mp.mpf(dg))
        w, s = _measure(lambda g64=g64: omega2(model, K, g64))
        ref_same = omega2_precise(model, K, gamma=mp.mpf(g64), dps=50)[:, 0]
        rows.append(_row("omega2_minus", "float64 kernels", par, rel(w[:, 0], ref_same), same, s))
        st = resolve_strain(model, dgamma=dg)
        w, s = _measure(lambda st=st: omega2(model, K, st.gamma))
        rows.append(_row("omega2_minus", "float64, gamma = gamma_c - dgamma in float64", par, rel(w[:, 0], ref_exact),
                         exact, s))
        r, s = _measure(lambda dg=dg: omega2_checked(model, K, dgamma=dg, rtol=1e-8))
        rows.append(_row("omega2_minus", "omega2_checked (rtol 1e-8, mpmath where flagged)",
                         {**par, "precise_points": int(np.count_nonzero(r.precise))}, rel(r.omega2_minus, ref_exact),
                         exact, s))
        for dps in (20, 30):
            wp, s = _measure(lambda dg=dg, dps=dps: omega2_precise(model, K, dgamma=dg, dps=dps))
            rows.append(_row("omega2_minus", f"mpmath kernels, {dps} digits", {**par, "dps": dps}, rel(wp[:, 0], ref_exact),
                             "mpmath 50 digits, same k, exact dgamma; max relative over k", s))
    return rows


# --------------------------------------------------------------------------- #
def _vdos_rows(model, dgamma, ladders, prefix="vdos"):
    """Exponent and D / C omega^p against the law exact at h, for each method and grid size.

    In 3D (``prefix="vdos3d"``, fcc) the omega^(3/2) regime lies below what
    these grids resolve, so the error measures how far the grid is from it.
    """
    from yieldphonon.numeric.asymptotics import near_yield
    from yieldphonon.numeric.strain import resolve_strain
    from yieldphonon.numeric.vdos import vdos

    ny = near_yield(model)
    g = resolve_strain(model, dgamma=dgamma).gamma
    law = (ny.vdos_C, ny.vdos_exponent)
    p = f"{float(ny.vdos_exponent):g}"
    eq = " (Eq. (A27))" if model.dim == 2 else f" (D ~ C omega^{p}, fcc {model.orientation.label})"
    rows = []
    for method, Ns in ladders.items():
        for N in Ns:
            r, s = _measure(lambda N=N, method=method: vdos(model, g, cells=N, method=method, bins=120, law=law,
                                                           backend="numpy"))
            par = {"h": model.h, "dgamma": dgamma, "N": N, "fit_range": list(r.fit_range)}
            rows.append(_row(f"{prefix} exponent", method, {**par, "value": r.low_omega_exponent},
                             abs(r.low_omega_exponent - ny.vdos_exponent),
                             f"analytic limit {p}{eq}; absolute", s))
            rows.append(_row(f"{prefix} prefactor_ratio", method, {**par, "value": r.prefactor_ratio},
                             abs(r.prefactor_ratio - 1),
                             f"analytic limit 1: D / C omega^{p}, C = {ny.vdos_C:.6g} exact at h; absolute", s))
    return rows


def _cumulative_rows(model, dgamma, omegas, ladders, prefix="vdos", rtols=(1e-2, 1e-4, 1e-6), tight=1e-9):
    """N(< omega) at low frequencies: the adaptive ray count at several rtol and the uniform grids (histogram,
    simplices) of N^d crystals, against an adaptive run at a tight rtol (the infinite crystal's count).
    ``omegas`` = (lowest, highest, count): geometric, so that they are the grids' bin edges."""
    from yieldphonon.numeric.strain import resolve_strain
    from yieldphonon.numeric.vdos import vdos

    g = resolve_strain(model, dgamma=dgamma).gamma
    w = np.geomspace(omegas[0], omegas[1], omegas[2])  # the grids' log bin edges are these frequencies
    ref = vdos(model, g, method="adaptive", omega=w, rtol=tight, law=False)
    desc = (f"N(< omega) of the infinite crystal, adaptive rays at rtol {tight:g} (stated error "
            f"{float(np.max(ref.N_error / ref.N)):.1e}), at omega = {', '.join(f'{x:g}' for x in w)}; max relative")
    par = {"h": model.h, "dgamma": dgamma, "omega": [float(x) for x in w]}
    rows = []
    for rt in rtols:
        r, s = _measure(lambda rt=rt: vdos(model, g, method="adaptive", omega=w, rtol=rt, law=False))
        rows.append(_row(f"{prefix} cumulative", "adaptive (rays, Gauss-Kronrod over directions)",
                         {**par, "rtol": rt, "stated": float(np.max(r.N_error / r.N))},
                         np.max(np.abs(r.N / ref.N - 1)), desc, s))
    for method, Ns in ladders.items():
        for N in Ns:
            r, s = _measure(lambda N=N, method=method: vdos(model, g, cells=N, method=method, bins=len(w) - 1,
                                                           omega_range=(float(w[0]), float(w[-1])), backend="numpy"))
            if not np.allclose(r.omega_edges, w, rtol=1e-12, atol=0):  # pragma: no cover - internal consistency
                raise RuntimeError("the bin edges are not the frequencies of the reference")
            at_edges = r.zero_modes + r.below + np.concatenate([[0.0], np.cumsum(r.counts)])
            rows.append(_row(f"{prefix} cumulative", method, {**par, "N": N},
                             np.max(np.abs(at_edges / r.modes / ref.N - 1)), desc, s))
    return rows


def _dispersion_rows(model, dgammas, n_x):
    from yieldphonon.numeric import series
    from yieldphonon.numeric.asymptotics import near_yield
    from yieldphonon.numeric.dispersion import along_soft_direction

    h = model.h
    ny = near_yield(model)
    xs = np.logspace(-2, 1, n_x)
    coef = {"leading": (-series.evaluate("dgamma_Omega2", h, terms=1), series.evaluate("Omega4", h, terms=1)),
            "next": (-series.evaluate("dgamma_Omega2", h, terms=2), series.evaluate("Omega4", h, terms=2)),
            "exact": (ny.A, ny.B)}
    labels = {"leading": "asymptotic, the paper's leading coefficients (Eq. (A23))",
              "next": "asymptotic, two-term h-series A, B", "exact": "asymptotic, A, B exact at this h"}
    ref = ("numeric omega_- along theta_c, mpmath 50 digits; max relative over x = k dgamma^(-1/2) h^2 in [0.01, 10] "
           f"with k <= {K_MAX:g} (the small-k regime)")
    rows = []
    for dg in dgammas:
        k = xs * math.sqrt(dg) / h**2
        k = k[k <= K_MAX]
        w_ref = along_soft_direction(model, k=k, dgamma=dg, precise=True, dps=50)["omega_minus"][0]
        par = {"h": h, "dgamma": dg, "n_x": int(k.size), "k_max": float(k.max())}
        num, s = _measure(lambda k=k, dg=dg: along_soft_direction(model, k=k, dgamma=dg))
        rows.append(_row("dispersion scaled", "numeric, float64 kernels", par,
                         np.max(np.abs(num["omega_minus"][0] / w_ref - 1)), ref, s))
        for how, (A, B) in coef.items():
            pred, s = _measure(lambda A=A, B=B, k=k, dg=dg: np.sqrt(A * dg * k**2 + B * k**4))
            rows.append(_row("dispersion scaled", labels[how], par, np.max(np.abs(pred / w_ref - 1)), ref, s))
    return rows


# --------------------------------------------------------------------------- #
def work_precision(quick=False, h=0.05, progress=None, series_orders=None):
    """All rows of the work-precision report (see the module docstring).

    Parameters
    ----------
    quick : bool
        Reduced ladders (seconds; for the tests).
    h : float
        Overlap of the Hertz crystal (the series also at h = 0.01).
    progress : callable, optional
        Called with the name of each section (:data:`SECTIONS`) before it runs.
    series_orders : sequence of int, optional
        Orders of the truncated series (default (1, 2): the paper's and the
        committed data; 3 takes the symbolic cache and may derive it with SymPy).

    Returns
    -------
    list of dict
        Rows with the keys :data:`KEYS`; ``parameters`` is a JSON-able dict.
    """
    from yieldphonon.errors import check_h

    h = float(check_h(h))
    model = paper_model(h)
    say = progress or (lambda label: None)
    rows = []
    hs = sorted({0.01, h})
    say("reference roots")
    roots = {hv: _root(paper_model(hv)) for hv in hs}
    import mpmath as mp

    say("gamma_c")
    with mp.workdps(50):  # for the error arithmetic; each method sets its own precision
        rows += _gamma_c_rows(model, (6, 12, 24, 48) if quick else (6, 12, 24, 48, 96), roots[h])
    say("series")
    rows += _series_rows(hs, tuple(series_orders or (1, 2)), roots)
    if not quick:  # the exact 3D series (fcc): SymPy derives them once per user (reports/series3d_rows.py)
        from yieldphonon.reports.series3d_rows import series3d_rows

        say("series3d")
        rows += series3d_rows()
    say("omega2")
    rows += _omega2_rows(model, (1e-2, 1e-6, 1e-10, 1e-12) if quick else (1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12),
                         n_k=8 if quick else 24)
    say("vdos")
    ladders = ({"histogram": (250, 500, 1000), "triangle": (250, 500)} if quick
               else {"histogram": (250, 500, 1000, 2000, 4000), "triangle": (250, 500, 1000, 2000)})
    rows += _vdos_rows(model, 1e-8, ladders)
    rows += _cumulative_rows(model, 1e-8, (1e-2, 1e-1, 3), ladders)
    say("vdos3d")
    from yieldphonon.model import Model

    fcc = Model("fcc", "hertz", h=h, orientation=FCC_ORIENTATIONS[0])
    ladders3 = ({"histogram": (32, 64), "tetrahedron": (32, 64)} if quick
                else {"histogram": (32, 64, 128, 256), "tetrahedron": (32, 64, 128, 192)})
    rows += _vdos_rows(fcc, 1e-8, ladders3, prefix="vdos3d")
    rows += _cumulative_rows(fcc, 1e-8, (3e-2, 1e-1, 3), ladders3, prefix="vdos3d",
                             rtols=(1e-2, 1e-3) if quick else (1e-2, 1e-3, 1e-4), tight=1e-5 if quick else 1e-6)
    say("dispersion")
    rows += _dispersion_rows(model, (1e-6, 1e-8, 1e-12) if quick else (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12),
                             n_x=12 if quick else 30)
    for r in rows:
        if set(r) != set(KEYS):  # pragma: no cover - internal consistency
            raise RuntimeError(f"bad row {r}")
    return rows


# --------------------------------------------------------------------------- #
# renderings
# --------------------------------------------------------------------------- #
def _fmt_params(p):
    return ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in p.items()
                     if k not in ("fit_range", "k", "theta"))


def markdown_table(rows) -> str:
    """The rows as a Markdown table (:func:`yieldphonon.reports.markdown.table`)."""
    from yieldphonon.reports import markdown as md

    body = [[r["quantity"], r["method"], _fmt_params(r["parameters"]), md.fmt(r["error"], 3),
             md.fmt_seconds(r["seconds"]), r["reference"]] for r in rows]
    return "\n".join(md.table(["quantity", "method", "parameters", "error", "seconds", "reference"], body,
                              "lllrrl")) + "\n"


def text_table(rows) -> str:
    """A compact fixed-width table for the terminal."""
    out = [f"{'quantity':<22} {'method':<52} {'parameters':<40} {'error':>10} {'seconds':>10}"]
    for r in rows:
        out.append(f"{r['quantity']:<22} {r['method'][:52]:<52} {_fmt_params(r['parameters'])[:40]:<40} "
                   f"{r['error']:10.3g} {r['seconds']:10.3g}")
    return "\n".join(out)


def slug(quantity) -> str:
    """File-name form of a quantity name."""
    return "".join(c if c.isalnum() else "_" for c in quantity).strip("_")


def plot_quantity(rows, quantity):
    """The log-log work-precision Figure (error against seconds) of ``quantity`` (Agg canvas, the scenes' style).

    One line per method (per h for the series), points ordered by cost; an
    error of exactly 0 is drawn at 1e-300.
    """
    from yieldphonon.plotting import new_figure, style

    sel = [r for r in rows if r["quantity"] == quantity]
    groups = {}
    for r in sel:
        key = f"h = {r['parameters']['h']:g}" if quantity.endswith("series") else r["method"]
        groups.setdefault(key, []).append(r)
    with style():
        fig = new_figure(6.4, 4.2)
        ax = fig.add_subplot()
        for label, rs in groups.items():
            rs = sorted(rs, key=lambda r: r["seconds"])
            ax.loglog([max(r["seconds"], 1e-9) for r in rs], [max(r["error"], 1e-300) for r in rs], "o-", ms=3.5,
                      label=label[:60])
        ax.set_xlabel("seconds per call (timeit autorange)")
        ax.set_ylabel("error")
        ax.set_title(f"{quantity}\nreference: {sel[0]['reference'][:90]}" if sel else quantity, fontsize=8)
        ax.legend(fontsize=8)
        ax.grid(True, which="major", alpha=0.3)
    return fig


def check_out_dir(out):
    """Validate an output directory before any work (ParameterError('--out'))."""
    import os

    from yieldphonon._io import check_writable
    from yieldphonon.errors import ParameterError

    path = check_writable(out, "--out", directory=True)
    if os.path.exists(path) and not os.path.isdir(path):
        raise ParameterError("--out", f"is not a directory: {path!r}")
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise ParameterError("--out", "the plots need matplotlib: pip install 'yieldphonon[plot]'") from None
    return path


def write_outputs(rows, out, quick=False, h=0.05):
    """Write ``work_precision.md``, ``work_precision.json`` (with provenance) and one PNG per quantity into ``out``.

    Returns
    -------
    list of str
        The written paths.
    """
    import os

    from yieldphonon._io import atomic_output, atomic_write
    from yieldphonon.outputs import provenance, write_json
    from yieldphonon.plotting import style

    out = check_out_dir(out)
    os.makedirs(out, exist_ok=True)
    prov = provenance(paper_model(h), {"quick": quick, "h": h})
    written = []
    for q in dict.fromkeys(r["quantity"] for r in rows):
        target = os.path.join(out, f"wp_{slug(q)}.png")
        fig = plot_quantity(rows, q)
        with atomic_output(target, suffix=".png") as tmp, style():
            fig.savefig(tmp, format="png", dpi=150, metadata={"Title": f"work-precision: {q}",
                                                               "Software": f"yieldphonon {prov['version']}"})
        written.append(target)
    target = os.path.join(out, "work_precision.md")
    size = "quick (reduced ladders)" if quick else "full"
    atomic_write(target, f"# Work-precision report\n\nyieldphonon {prov['version']}, {prov['date']}; size {size}; "
                         f"triangular Hertz, h = {h:g}. Seconds per call from `timeit.Timer.autorange`.\n\n"
                 + markdown_table(rows))
    written.append(target)
    target = os.path.join(out, "work_precision.json")
    write_json(target, {"rows": rows}, prov)
    written.append(target)
    return written
