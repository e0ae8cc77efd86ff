"""Work-precision report: error against a stated reference versus run time.

:func:`work_precision` measures each headline quantity over a ladder of costs
and returns rows ``{"quantity", "method", "parameters", "error", "reference",
"seconds"}`` (``yieldphonon report precision`` prints or plots them):

``gamma_c lattice``
    The Nx = Ny = N finite-size yield strain (brentq on min_k omega_-^2) against N,
    relative to the continuum gamma_c (the 30-digit root of
    :func:`yieldphonon.symbolic.root.yield_point`, SymPy-lambdified, independent
    of the generated kernels).
``gamma_c continuum``, ``theta_c continuum``
    The float64 Newton solve on the quartic kernels and the mpmath-kernel solve,
    relative to the same 30-digit root.
``gamma_c series``, ``theta_c series``
    The exact h-series truncated at order 1 (the paper's print), 2 (one more term,
    :data:`~yieldphonon.numeric._generated.series_hertz.SERIES`) and 3 (from the
    symbolic cache; full report only), relative to the 30-digit root.
``omega2_minus``
    omega_-^2 along theta_c at small k near yield, several Delta_gamma:
    float64 and np.longdouble kernels (relative to mpmath at 50 digits at the
    *same* rounded inputs: the kernel's own error), float64 with gamma =
    gamma_c - dgamma formed in float64, :func:`~yieldphonon.numeric.precision.omega2_checked`
    (automatic switch) and mpmath at 20 and 30 digits (relative to 50 digits at
    the exact requested Delta_gamma: the whole pipeline's error).
``vdos exponent``, ``vdos prefactor_ratio``
    The low-omega fit of D(omega) of N x N lattices at Delta_gamma = 1e-8,
    histogram and triangle methods, against the analytic limit
    (eqmain:analytical_vdos: exponent 1/2; prefactor ratio 1 + (c_1/c_0) h from
    the two-term h-series of the prefactor, 0.953 at h = 0.05).
``dispersion scaled``
    y = omega_- Delta_gamma^{-1} h^{11/4} against x = k Delta_gamma^{-1/2} h^2 along
    theta_c: the asymptotic curve (eqmain:scaled_omega: leading, two-term and
    exact coefficients) and the float64 numerics, relative to the numerics with
    the mpmath kernels at 50 digits, against Delta_gamma.

Errors are relative (max over the sampled points) unless the row's
``reference`` says otherwise; ``seconds`` is the median wall time of repeated
runs for cheap measurements (single runs above ~0.3 s). SymPy is imported only
for the 30-digit root and the order-3 series (never by the numeric core).
"""

from __future__ import annotations

import math
import statistics
import time

import numpy as np

from yieldphonon.errors import ParameterError

KEYS = ("quantity", "method", "parameters", "error", "reference", "seconds")
QUANTITIES = ("gamma_c lattice", "gamma_c continuum", "theta_c continuum", "gamma_c series", "theta_c series",
              "omega2_minus", "vdos exponent", "vdos prefactor_ratio", "dispersion scaled")


def _timed(fn, budget=0.3, max_repeats=15):
    """(result, median seconds): repeat ``fn`` while cheap (total <= ``budget`` s)."""
    times = []
    t0 = time.perf_counter()
    out = fn()
    times.append(time.perf_counter() - t0)
    while len(times) < max_repeats and sum(times) + times[0] <= budget:
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return out, statistics.median(times)


def _row(quantity, method, parameters, error, reference, seconds):
    return {"quantity": quantity, "method": method, "parameters": parameters, "error": float(error),
            "reference": reference, "seconds": float(seconds)}


def _root(h, digits=30):
    from yieldphonon.symbolic.root import (
        yield_point,  # SymPy: the report's independent reference only
    )

    yp = yield_point(h, digits=digits)
    return yp.gamma_c, yp.theta_c


# --------------------------------------------------------------------------- #
def _gamma_c_rows(h, Ns, root):
    import mpmath as mp

    from yieldphonon.numeric.yielding import gamma_c_continuum, gamma_c_lattice

    gref, tref = root
    ref = "continuum gamma_c, 30-digit root (symbolic.root.yield_point); relative"
    rows = []
    gamma_c_lattice(h, 6)  # warm-up: SciPy import and caches
    for N in Ns:
        y, s = _timed(lambda N=N: gamma_c_lattice(h, N), budget=0.5)
        rows.append(_row("gamma_c lattice", "brentq on min omega_-^2 (float64)", {"h": h, "N": N},
                         abs(mp.mpf(y.gamma_c) / gref - 1), ref, s))
    c, s = _timed(lambda: gamma_c_continuum(h))
    rows.append(_row("gamma_c continuum", "float64 Newton, quartic kernels", {"h": h}, abs(mp.mpf(c.gamma_c) / gref - 1), ref, s))
    rows.append(_row("theta_c continuum", "float64 Newton, quartic kernels", {"h": h}, abs(mp.mpf(c.theta_c) / tref - 1),
                     "continuum theta_c, 30-digit root; relative", s))
    for dps in (20, 30):
        cp, s = _timed(lambda dps=dps: gamma_c_continuum(h, precise=True, digits=dps))
        g, t = cp.precise
        rows.append(_row("gamma_c continuum", f"mpmath kernels, {dps} digits", {"h": h, "dps": dps},
                         abs(g / gref - 1), ref, s))
        rows.append(_row("theta_c continuum", f"mpmath kernels, {dps} digits", {"h": h, "dps": dps},
                         abs(t / tref - 1), "continuum theta_c, 30-digit root; relative", s))
    return rows


def _series_terms(order):
    """{name: [(power float, coefficient float)]} of the h-series at ``order``."""
    from yieldphonon.numeric._generated.series_hertz import ORDER, SERIES

    if order <= ORDER:
        drop = ORDER - order
        return {name: [(p / q, c) for p, q, _, c in (terms[:len(terms) - drop] if drop else terms)]
                for name, terms in SERIES.items() if name in ("gamma_c", "theta_c")}
    import sympy as sp  # the report only

    from yieldphonon.symbolic.cache import cached_yield_series
    from yieldphonon.symbolic.symbols import UNITS

    ys = cached_yield_series("hertz", order)
    return {name: [(float(t.power), float(sp.N(sp.sympify(t.coefficient).subs(UNITS), 30))) for t in ys.series[name]]
            for name in ("gamma_c", "theta_c")}


def _series_rows(hs, orders, roots):
    rows = []
    for order in orders:
        terms = _series_terms(order)
        for h in hs:
            gref, tref = roots[h]
            for name in ("gamma_c", "theta_c"):
                tt = terms[name]
                val, s = _timed(lambda tt=tt, h=h: sum(c * h**p for p, c in tt))
                ref = f"continuum {name}, 30-digit root; relative"
                rows.append(_row(f"{name} series", f"h-series order {order} ({len(tt)} terms)",
                                 {"h": h, "order": order, "terms": len(tt)}, abs(val / float(gref if name == 'gamma_c' else tref) - 1),
                                 ref, s))
    return rows


# --------------------------------------------------------------------------- #
def _ld_to_mpf(x):
    """The exact value of a np.longdouble as an mpmath number (hi + lo split)."""
    import mpmath as mp

    hi = float(x)
    lo = float(np.longdouble(x) - np.longdouble(hi))
    return mp.mpf(hi) + mp.mpf(lo)


def _omega2_rows(h, dgammas, n_k=24):
    import mpmath as mp

    from yieldphonon.numeric.kernels import load
    from yieldphonon.numeric.precision import (
        gamma_c_precise,
        omega2_checked,
        omega2_longdouble,
        omega2_precise,
    )
    from yieldphonon.numeric.yielding import gamma_c_continuum

    mod = load("hertz")
    mm = load("hertz", "mpmath")
    rows = []
    gc_p, tc_p = gamma_c_precise(h, "hertz", 50)
    gc64 = gamma_c_continuum(h).gamma_c
    kk = np.logspace(-4, 0, n_k)
    params_k = {"k": [1e-4, 1.0], "n_k": n_k, "theta": "theta_c"}
    same = "mpmath 50 digits at the same rounded inputs (kernel error); max relative over k"
    exact = "mpmath 50 digits at the exact requested dgamma (pipeline error); max relative over k"

    def mp_at(kx, ky, g, hh):
        with mp.workdps(50):
            return [mm.omega2(a, b, g, hh)[0] for a, b in zip(kx, ky)]

    for dg in dgammas:
        with mp.workdps(60):
            g_exact = gc_p - mp.mpf(dg)
            kx_e = [mp.mpf(k) * mp.cos(tc_p) for k in kk]
            ky_e = [mp.mpf(k) * mp.sin(tc_p) for k in kk]
        ref_exact = mp_at(kx_e, ky_e, g_exact, mp.mpf(h))
        par = {"h": h, "dgamma": dg, **params_k}
        # float64 kernel at float64-rounded inputs
        kx64 = np.array([float(v) for v in kx_e])
        ky64 = np.array([float(v) for v in ky_e])
        g64 = float(g_exact)
        (wm, wp), s = _timed(lambda: mod.omega2(kx64, ky64, g64, h))
        ref = mp_at([mp.mpf(v) for v in kx64], [mp.mpf(v) for v in ky64], mp.mpf(g64), mp.mpf(h))
        err = max(abs(mp.mpf(float(a)) / b - 1) for a, b in zip(wm, ref))
        rows.append(_row("omega2_minus", "float64 kernels", par, err, same, s))
        # longdouble kernel at longdouble-rounded inputs
        ld = np.longdouble
        kxl = np.array([ld(mp.nstr(v, 30)) for v in kx_e])
        kyl = np.array([ld(mp.nstr(v, 30)) for v in ky_e])
        gl = ld(mp.nstr(g_exact, 30))
        (wml, _), s = _timed(lambda: omega2_longdouble(kxl, kyl, gamma=gl, h=h))
        ref = mp_at([_ld_to_mpf(v) for v in kxl], [_ld_to_mpf(v) for v in kyl], _ld_to_mpf(gl), mp.mpf(h))
        err = max(abs(_ld_to_mpf(a) / b - 1) for a, b in zip(wml, ref))
        rows.append(_row("omega2_minus", "longdouble kernels (float64 constants)", par, err, same, s))
        # float64 end to end: gamma = gamma_c(float64) - dgamma
        (wm, wp), s = _timed(lambda: mod.omega2(kx64, ky64, gc64 - dg, h))
        err = max(abs(mp.mpf(float(a)) / b - 1) for a, b in zip(wm, ref_exact))
        rows.append(_row("omega2_minus", "float64, gamma = gamma_c - dgamma in float64", par, err, exact, s))
        # checked: float64 with the automatic switch to mpmath
        r, s = _timed(lambda: omega2_checked(kx64, ky64, dgamma=dg, h=h, rtol=1e-8))
        err = max(abs(mp.mpf(float(a)) / b - 1) for a, b in zip(r.omega2_minus, ref_exact))
        rows.append(_row("omega2_minus", "omega2_checked (rtol 1e-8, mpmath where flagged)",
                         {**par, "precise_points": int(r.precise.sum())}, err, exact, s))
        for dps in (20, 30):
            # the whole mpmath path at dps digits from the float64 wave numbers
            (pm, _), s = _timed(lambda dps=dps: omega2_precise(kx64, ky64, dgamma=dg, h=h, dps=dps), budget=0.3)
            refp = mp_at([mp.mpf(v) for v in kx64], [mp.mpf(v) for v in ky64], g_exact, mp.mpf(h))
            with mp.workdps(50):
                err = max(abs(a / b - 1) for a, b in zip(pm, refp))
            rows.append(_row("omega2_minus", f"mpmath kernels, {dps} digits", {**par, "dps": dps}, err,
                             "mpmath 50 digits, same k, exact dgamma; max relative over k", s))
    return rows


# --------------------------------------------------------------------------- #
def _vdos_rows(h, dgamma, ladders):
    from yieldphonon.numeric._generated.series_hertz import SERIES
    from yieldphonon.numeric.vdos import vdos

    (_, _, _, c0), (_, _, _, c1) = SERIES["vdos_prefactor"][:2]
    ratio_ref = 1 + c1 / c0 * h
    rows = []
    for method, Ns in ladders.items():
        for N in Ns:
            r, s = _timed(lambda N=N: vdos(h, dgamma=dgamma, Nx=N, method=method), budget=0.3, max_repeats=5)
            par = {"h": h, "dgamma": dgamma, "N": N, "fit_range": list(r.fit_range)}
            rows.append(_row("vdos exponent", method, {**par, "value": r.low_omega_exponent}, abs(r.low_omega_exponent - 0.5),
                             "analytic limit 1/2 (eqmain:analytical_vdos); absolute", s))
            rows.append(_row("vdos prefactor_ratio", method, {**par, "value": r.prefactor_ratio},
                             abs(r.prefactor_ratio - ratio_ref),
                             f"analytic limit 1 + (c1/c0) h = {ratio_ref:.4f} (two-term eqmain:analytical_vdos); absolute", s))
    return rows


def _dispersion_rows(h, dgammas, n_x=30):
    from yieldphonon.numeric.dispersion import along_theta_c, coefficients, scaled_omega

    xs = np.logspace(-2, 1, n_x)
    coef = {how: coefficients(h, how) for how in ("leading", "next", "exact")}
    labels = {"leading": "asymptotic F(x), leading coefficients (eqmain:scaled_omega)",
              "next": "asymptotic, two-term h-series A, B", "exact": "asymptotic, exact A, B at this h"}
    ref = "numeric omega_- along theta_c, mpmath kernels 50 digits; max relative over x in [0.01, 10]"
    rows = []
    for dg in dgammas:
        k = xs * math.sqrt(dg) / h**2
        precise = along_theta_c(h, k=k, dgamma=dg, precise=True, digits=50)
        y_ref = precise["omega_minus"][0] * h**2.75 / dg
        par = {"h": h, "dgamma": dg, "n_x": n_x}
        num, s = _timed(lambda k=k, dg=dg: along_theta_c(h, k=k, dgamma=dg))
        y = num["omega_minus"][0] * h**2.75 / num["dgamma"][0]
        rows.append(_row("dispersion scaled", "numeric, float64 kernels", par, np.max(np.abs(y / y_ref - 1)), ref, s))
        for how, (A, B) in coef.items():
            pred, s = _timed(lambda A=A, B=B: scaled_omega(xs, A * h**1.5, B * h**-2.5))
            rows.append(_row("dispersion scaled", labels[how], par, np.max(np.abs(pred / y_ref - 1)), ref, s))
    return rows


# --------------------------------------------------------------------------- #
def work_precision(quick=False, h=0.05, progress=None):
    """All rows of the work-precision report (see the module docstring).

    Parameters
    ----------
    quick : bool
        Reduced ladders (a few seconds; for the tests).
    h : float
        Overlap parameter of the Hertz crystal (the series also at h = 0.01).
    progress : callable, optional
        Called with a short label before each section.

    Returns
    -------
    list of dict
        Rows with the keys :data:`KEYS`; ``parameters`` is a JSON-able dict.
    """
    from yieldphonon.errors import check_h

    check_h(h)
    h = float(h)
    say = progress or (lambda label: None)
    rows = []
    hs = sorted({0.01, h})
    say("30-digit roots")
    roots = {hv: _root(hv) for hv in hs}
    say("gamma_c lattice and continuum")
    import mpmath as mp

    with mp.workdps(50):  # for the error arithmetic; each method sets its own precision
        rows += _gamma_c_rows(h, (6, 12, 24, 48) if quick else (6, 12, 24, 48, 96), roots[h])
    say("series")
    rows += _series_rows(hs, (1, 2) if quick else (1, 2, 3), roots)
    say("omega2")
    with mp.workdps(50):
        rows += _omega2_rows(h, (1e-2, 1e-6, 1e-10, 1e-12) if quick else (1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12),
                             n_k=8 if quick else 24)
    say("vdos")
    ladders = ({"histogram": (250, 500, 1000), "triangle": (250, 500)} if quick
               else {"histogram": (250, 500, 1000, 2000, 4000), "triangle": (250, 500, 1000, 2000)})
    rows += _vdos_rows(h, 1e-8, ladders)
    say("dispersion")
    rows += _dispersion_rows(h, (1e-4, 1e-6, 1e-8, 1e-10, 1e-12) if not quick else (1e-4, 1e-6, 1e-8, 1e-12),
                             n_x=12 if quick else 30)
    for r in rows:
        if set(r) != set(KEYS):  # pragma: no cover - internal consistency
            raise RuntimeError(f"bad row {r}")
    return rows


# --------------------------------------------------------------------------- #
# Renderings
# --------------------------------------------------------------------------- #
def _fmt_params(p):
    return ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in p.items() if k != "fit_range")


def markdown_table(rows):
    """A markdown table of the rows (one line each)."""
    lines = ["| quantity | method | parameters | error | seconds | reference |", "| --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        lines.append(f"| {r['quantity']} | {r['method']} | {_fmt_params(r['parameters'])} | {r['error']:.3g} | "
                     f"{r['seconds']:.3g} | {r['reference']} |")
    return "\n".join(lines) + "\n"


def text_table(rows):
    """A compact fixed-width table for the terminal."""
    out = [f"{'quantity':<22} {'method':<52} {'parameters':<40} {'error':>10} {'seconds':>10}"]
    for r in rows:
        out.append(f"{r['quantity']:<22} {r['method'][:52]:<52} {_fmt_params(r['parameters'])[:40]:<40} "
                   f"{r['error']:10.3g} {r['seconds']:10.3g}")
    return "\n".join(out)


def slug(quantity):
    """File-name form of a quantity name."""
    return "".join(c if c.isalnum() else "_" for c in quantity).strip("_")


def plot_quantity(rows, quantity, path):
    """Write the log-log work-precision plot (error against seconds) of ``quantity`` to ``path`` (PNG).

    One line per method (and per distinguishing parameter such as h), points
    ordered by cost; errors below 1e-300 (exact agreement) are drawn at 1e-300.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sel = [r for r in rows if r["quantity"] == quantity]
    groups = {}
    for r in sel:
        key = r["method"]
        if quantity.endswith("series"):
            key = f"h = {r['parameters']['h']:g}"
        groups.setdefault(key, []).append(r)
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for label, rs in groups.items():
        rs = sorted(rs, key=lambda r: r["seconds"])
        ax.loglog([max(r["seconds"], 1e-9) for r in rs], [max(r["error"], 1e-300) for r in rs], "o-", label=label[:60])
    ax.set_xlabel("seconds (median wall time)")
    ax.set_ylabel("error")
    ax.set_title(f"{quantity}\nreference: {sel[0]['reference'][:80]}" if sel else quantity, fontsize=8)
    ax.legend(fontsize=6)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=110)
    plt.close(fig)


def check_out_dir(out):
    """Validate an output directory before any work (ParameterError('--out'))."""
    import os

    from yieldphonon._io import check_writable

    path = check_writable(out, "--out", directory=True)
    if os.path.exists(path) and not os.path.isdir(path):
        raise ParameterError("--out", f"is not a directory: {path!r}")
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise ParameterError("--out", "the plots need matplotlib: pip install 'yieldphonon[plot]'") from None
    return path


def write_outputs(rows, out):
    """Write ``report.json``, ``report.md`` and one PNG per quantity into ``out``, atomically.

    Returns
    -------
    list of str
        The written paths.
    """
    import json
    import os

    from yieldphonon._io import atomic_output, atomic_write

    out = check_out_dir(out)
    os.makedirs(out, exist_ok=True)
    written = []
    for q in dict.fromkeys(r["quantity"] for r in rows):
        target = os.path.join(out, f"{slug(q)}.png")
        with atomic_output(target) as tmp:
            plot_quantity(rows, q, tmp)
        written.append(target)
    target = os.path.join(out, "report.md")
    atomic_write(target, "# Work-precision report\n\n" + markdown_table(rows))
    written.append(target)
    target = os.path.join(out, "report.json")
    atomic_write(target, json.dumps({"rows": rows}, indent=1) + "\n")
    written.append(target)
    return written
