r"""Work-precision rows of the exact 3D h-series (fcc, :mod:`yieldphonon.symbolic.series3d`): error against h and
against run time.

``gamma_c series 3D``
    For each README fcc case (x || [1-10], y || [111]; x || [11-2], y || [111] in both senses; the cube axes),
    the exact series of gamma_c truncated at h^n (n = 1 .. 4) at several h, against the 30-digit root of
    :func:`~yieldphonon.numeric.yielding.continuum_yield` (``precise=True``): the error falls like h^{n+1}
    and costs microseconds (a few float multiplications), where the float64 solve costs milliseconds and the
    mpmath root seconds; both are rows too (``gamma_c continuum 3D``).

The series come from the committed data (``numeric/_generated/series3d_fcc.py``, written by ``yieldphonon
codegen``); the 30-digit roots take seconds per case and h, so these rows are part of the full report only.
"""

from __future__ import annotations

import timeit

__all__ = ["CASES", "series3d_rows", "QUANTITIES_3D"]

from yieldphonon.numeric.series import SERIES3D_CASES as CASES  # label -> (orientation, sense)
QUANTITIES_3D = ("gamma_c series 3D", "gamma_c continuum 3D")


def _seconds(fn) -> float:
    n, total = timeit.Timer(fn).autorange()
    return total / n


def series3d_rows(cases=None, hs=(1e-2, 1e-3), series=None, digits=30) -> list:
    """The rows (the keys of :data:`yieldphonon.reports.work_precision.KEYS`) for ``cases`` (labels of :data:`CASES`,
    default all) at overlaps ``hs``; ``series(label)``, a case's series object (default: the committed data)."""
    import mpmath as mp

    import yieldphonon as yp
    from yieldphonon.numeric.series import table3d
    from yieldphonon.numeric.yielding import _continuum_yield

    def model(label, h):
        o, s = CASES[label]
        return yp.Model("fcc", "hertz", h=float(h), orientation=o, sense=s)

    rows = []
    committed = table3d() if series is None else None
    if series is None and committed is None:
        raise RuntimeError("no committed 3D series (numeric/_generated/series3d_fcc.py): run `yieldphonon codegen`")
    for label in cases or CASES:
        if committed is not None:  # the committed data (numeric/_generated/series3d_fcc.py): no SymPy
            terms = [(p / q, c) for p, q, _, c in committed[label]["gamma_c"]]
        else:
            import sympy as sp

            from yieldphonon.symbolic.symbols import UNITS

            terms = [(float(sp.Rational(t.power)), float(sp.N(t.coefficient.subs(UNITS), 30)))
                     for t in series(label).series["gamma_c"]]
        for h in hs:
            root = _continuum_yield(model(label, h), precise=True, digits=digits).precise
            assert root is not None  # precise=True always refines
            ref = root[0]
            ref_text = f"continuum gamma_c, {digits}-digit root (continuum_yield precise); relative"
            for n in range(1, len(terms) + 1):
                tt = terms[:n]
                val = sum(c * h**p for p, c in tt)
                s = _seconds(lambda tt=tt, h=h: sum(c * h**p for p, c in tt))
                rows.append({"quantity": "gamma_c series 3D", "method": f"h-series to h^{tt[-1][0]:g} ({label})",
                             "parameters": {"h": float(h), "terms": n, "case": label},
                             "error": float(abs(mp.mpf(val) / ref - 1)), "reference": ref_text, "seconds": s})
            m = model(label, h)
            c = _continuum_yield(m, rtol=1e-8)
            rows.append({"quantity": "gamma_c continuum 3D", "method": f"float64 solve, rtol 1e-8 ({label})",
                         "parameters": {"h": float(h), "case": label},
                         "error": float(abs(mp.mpf(c.gamma_c) / ref - 1)), "reference": ref_text,
                         "seconds": _seconds(lambda m=m: _continuum_yield(m, rtol=1e-8))})
    return rows
