"""The exact 3D h-series (fcc, Hertz) against the 30-digit root and the generated kernels' near-yield numbers.

Rung 4 of the ladder: each truncation of the series approaches the numerical
root of ``continuum_yield(precise=True)`` (mpmath on the model's exact
definition, the generated mpmath pair kernels) with the log-log slope of the
first omitted order, measured over a decade of h; the leading terms of
d_gamma Omega_2, the curvatures, Omega_4 and C approach the numbers that
``near_yield`` computes from the generated float64 kernels at the model's h,
with relative error ~ h.
"""

from __future__ import annotations

from functools import cache

import mpmath as mp
import pytest
import sympy as sp

import yieldphonon as yp
from yieldphonon.errors import ParameterError
from yieldphonon.symbolic.symbols import UNITS

CASES = {
    "110-111+": ("x=[1-10],y=[111]", "positive"),
    "112-111+": ("x=[11-2],y=[111]", "positive"),
    "112-111-": ("x=[11-2],y=[111]", "negative"),
    "cube+": ("x=[100],y=[010]", "positive"),
}
FAST = ["110-111+"]
PARAMS = [pytest.param(c, marks=() if c in FAST else pytest.mark.slow) for c in CASES]
H_DECADE = (mp.mpf("1e-3"), mp.mpf("1e-4"))


def model(case, h=0.01):
    o, s = CASES[case]
    return yp.Model("fcc", "hertz", h=float(h), orientation=o, sense=s)


@cache
def series(case, order=1):
    """The series through the per-user cache (derived on a miss; a hit is re-measured by its mpmath check on load):
    `codegen --check` and these tests share one derivation per case."""
    from yieldphonon.symbolic.cache import cached_yield_series

    return cached_yield_series("hertz", order, model=model(case))


@cache
def root(case, h):
    cy = yp.continuum_yield(model(case, h), precise=True, digits=30)
    return cy.precise


def value(terms, h, upto=None):
    with mp.workdps(40):
        return sum(mp.mpf(str(sp.N(t.coefficient.subs(UNITS), 45))) * h ** (mp.mpf(t.power.p) / t.power.q)
                   for t in terms if upto is None or t.power <= upto)


def slope(errs):
    (h1, e1), (h2, e2) = errs
    return float(mp.log(abs(e1) / abs(e2)) / mp.log(h1 / h2))


@pytest.mark.parametrize("case", PARAMS)
def test_gamma_c_truncations_approach_the_root(case):
    """gamma_c truncated at h^n misses the 30-digit root by O(h^{n+1}) (n = 1..4), slope over h = 1e-3..1e-4."""
    ys = series(case)
    powers = [t.power for t in ys.series["gamma_c"]]
    assert powers[-1] == 4 and powers[0] == 1
    with mp.workdps(40):
        for n in range(1, 5):
            errs = [(h, root(case, h)[0] - value(ys.series["gamma_c"], h, upto=n)) for h in H_DECADE]
            s = slope(errs)
            assert s > n + 1 - 0.15, (n, s, errs)


@pytest.mark.parametrize("case", PARAMS)
def test_gamma_c_leading_is_the_opening_strain(case):
    """gamma_c -> 2 h / lin of the opening bond: sqrt6, 3/sqrt2, -3 sqrt2, 2 (README, "Small h in 3D")."""
    c1 = {"110-111+": sp.sqrt(6), "112-111+": 3 / sp.sqrt(2), "112-111-": -3 * sp.sqrt(2), "cube+": sp.Integer(2)}
    assert sp.simplify(series(case).leading("gamma_c").coefficient - c1[case]) == 0


@pytest.mark.parametrize("case", PARAMS)
def test_u_c_approaches_the_root(case):
    """u_0 + h u_1 misses the root's unit soft direction by O(h^2); u_0 alone by O(h) unless u_1 = 0."""
    ys = series(case)
    names = ("u_c_x", "u_c_y", "u_c_z")
    with mp.workdps(40):
        for n in (0, 1):
            errs = []
            for h in H_DECADE:
                u = [mp.mpf(x) for x in root(case, h)[1]]
                nu = mp.sqrt(sum(x * x for x in u))
                ser = [value(ys.series[k], h, upto=n) for k in names]
                sgn = 1 if sum(a * b for a, b in zip(u, ser)) > 0 else -1  # u and -u are one direction
                errs.append((h, mp.sqrt(sum((sgn * a / nu - b) ** 2 for a, b in zip(u, ser)))))
            assert slope(errs) > n + 1 - 0.15, (n, errs)


def _numeric(case, h):
    from yieldphonon.numeric.asymptotics import near_yield

    ny = near_yield(model(case, h))
    k1, k2 = sorted(float(x) for x in ny.curvatures)
    return {"dgamma_Omega2": -ny.A, "kappa_1": k1, "kappa_2": k2, "Omega4": ny.B, "vdos_prefactor": ny.vdos_C}


@pytest.mark.parametrize("case", PARAMS)
def test_leading_terms_against_the_generated_kernels(case):
    """Each leading term is right to O(h) against near_yield (generated kernels at the model's h = 1e-3, 1e-4).

    The relative corrections are c h with |c| < 10 in every case (C of x || [1-10]: c = 0.02, so a slope
    would measure the h^2 term there); a wrong leading coefficient or power misses by O(1).
    """
    ys = series(case)
    for h in (1e-3, 1e-4):
        num = _numeric(case, h)
        for name in ("dgamma_Omega2", "kappa_1", "kappa_2", "Omega4", "vdos_prefactor"):
            t = ys.leading(name)
            c = float(sp.N(t.coefficient.subs(UNITS)))
            rel = abs(c * h ** float(t.power) / num[name] - 1)
            assert rel < 20 * h, (name, h, rel)


@pytest.mark.slow
def test_second_terms_against_the_generated_kernels():
    """Order 2 (x || [1-10]): with the second terms of d_gamma Omega_2, Omega_4 and C the error is O(h^2).

    At h = 1e-2 and 1e-3 (Omega_4 ~ h^{5/2} comes out of a cancellation of order h^2 in float64, so the
    kernels' B is good to ~3e-7 only at h = 1e-4): below 40 h^2, where the first-order errors are 8.2 h,
    4.3 h and 0.02 h - 25 h^2. The slope is measured against the mpmath root below.
    """
    ys = series("110-111+", order=2)
    for h in (1e-2, 1e-3):
        num = _numeric("110-111+", h)
        for name in ("dgamma_Omega2", "Omega4", "vdos_prefactor"):
            assert len(ys.series[name]) == 2
            t0, t1 = ys.series[name]
            assert t1.power - t0.power == 1
            rel = abs(float(value(ys.series[name], mp.mpf(h))) / num[name] - 1)
            assert rel < 40 * h**2, (name, h, rel)


@pytest.mark.slow
def test_second_terms_approach_the_mpmath_root():
    """Order 2 (x || [1-10]) against the independent mpmath root (series3d_check, 50 digits), h = 1e-3 .. 1e-4:
    the two-term error of every quantity with two terms, and of gamma_c to h^5, falls with slope > order + 1 - 0.15."""
    from yieldphonon.symbolic.series3d import tangent_basis
    from yieldphonon.symbolic.series3d_check import _Crystal

    ys = series("110-111+", order=2)
    m = model("110-111+")
    u0 = sp.Matrix(ys.u0)
    errs = {}
    with mp.workdps(60):
        cr = _Crystal(m, sp.Rational(3, 2), u0, tangent_basis(u0), 60)
        for h in H_DECADE:
            g0 = value(ys.series["gamma_c"], h)
            uy = value(ys.series["u_c_y"], h)
            s0 = (value(ys.series["u_c_x"], h) / uy, value(ys.series["u_c_z"], h) / uy)
            g, s1, s2 = mp.findroot(cr.conditions(h), (g0, s0[0], s0[1]))
            q = cr.quantities(h, g, (s1, s2), 1 / mp.sqrt(2))
            for name in ("gamma_c", "dgamma_Omega2", "Omega4", "vdos_prefactor"):
                errs.setdefault(name, []).append((h, value(ys.series[name], h) / q[name] - 1))
    expected = {"gamma_c": 5, "dgamma_Omega2": 2, "Omega4": 2, "vdos_prefactor": 2}  # relative: h^5 / h, h^2
    for name, e in errs.items():
        assert slope(e) > expected[name] - 0.15, (name, e)


@pytest.mark.parametrize("case", FAST)  # (every case's check accepts it on load: the CLI test loads 112-111-)
def test_cache_check_accepts_the_series_and_refuses_a_change(case):
    """The cache's mpmath check (series3d_check) re-measures every coefficient: it accepts the derived series and
    refuses one whose h^4 coefficient of gamma_c is off by one part in 10^20."""
    import dataclasses

    from yieldphonon.symbolic.series import Term
    from yieldphonon.symbolic.series3d_check import verify_series_3d

    ys = series(case)
    m = model(case, 0.05)
    assert verify_series_3d(ys, m, 1)
    g = list(ys.series["gamma_c"])
    g[-1] = Term(g[-1].power, g[-1].coefficient * (1 + sp.Rational(1, 10**20)))
    assert not verify_series_3d(dataclasses.replace(ys, series={**ys.series, "gamma_c": g}), m, 1)


def test_exact_numbers_and_structure():
    """Every coefficient is an exact SymPy number (radicals, pi): no Float anywhere."""
    ys = series("110-111+")
    for name, terms in ys.series.items():
        for t in terms:
            assert not t.coefficient.atoms(sp.Float), (name, t)
            assert isinstance(t.power, sp.Rational)
    assert ys.u0 == (0, 1, 0)


def test_refusals():
    """Non-power-law contacts and 2D-only orders are refused with a ParameterError naming the parameter."""
    from yieldphonon.symbolic.yielding import yield_series

    with pytest.raises(ParameterError):
        yield_series("wca", 1, model=yp.Model("fcc", "wca", h=0.05, orientation="x=[1-10],y=[111]"))
    with pytest.raises(ParameterError):
        yield_series("hertz", 9, model=model("110-111+"))


def test_inequivalent_opening_bonds_are_refused():
    """Two bonds reaching the largest stretch with different lengths along the path: refused by name."""
    from yieldphonon.symbolic.series3d import check_opening

    e1, e2 = sp.Matrix([1, 0, 0]), sp.Matrix([0, 1, 0])
    bonds = [(e1, None, sp.Integer(1), sp.Rational(1, 2)), (e2, None, sp.Integer(1), sp.Integer(1))]
    with pytest.raises(ParameterError, match="inequivalent"):
        check_opening(bonds, [True, True], "fake")
    check_opening(bonds[:1] + [(e2, None, sp.Integer(1), sp.Rational(1, 2))], [True, True], "mirror pair")


@pytest.mark.slow
def test_cache_round_trip_and_a_changed_coefficient(fresh_cache, monkeypatch):
    """A 3D entry is data checked on load: read back equal; a changed number with a recomputed checksum is rebuilt."""
    import hashlib
    import json

    import yieldphonon.symbolic.yielding as Y
    from yieldphonon.symbolic import cache as C

    m = model("110-111+", 0.05)
    ys = series("110-111+")  # derived once for the file; a rebuild below hands it back (counted, not re-derived)
    calls = []
    monkeypatch.setattr(Y, "yield_series", lambda *a, **k: calls.append(1) or ys)
    assert C.load_or_derive("hertz", 1, model=m) is ys and calls == [1]  # an empty cache: "derived" and stored
    calls.clear()
    files = list((fresh_cache / "series").glob("series-*.json"))
    assert len(files) == 1
    data = json.loads(files[0].read_text())
    assert data["dim"] == 3
    again = C.load_or_derive("hertz", 1, model=m)
    assert not calls and type(again).__name__ == "YieldSeries3D"
    assert all(sp.simplify(a.coefficient - b.coefficient) == 0 and a.power == b.power
               for n in ys.series for a, b in zip(ys.series[n], again.series[n], strict=True))
    # the h^4 coefficient of gamma_c off by one part in 10^20, checksum recomputed: caught by the mpmath check
    row = data["series"]["gamma_c"][3]
    row[1] = f"({row[1]})*(1 + 1/100000000000000000000)"
    body = {k: v for k, v in data.items() if k != "checksum"}
    data["checksum"] = hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()
    files[0].write_text(json.dumps(data))
    rebuilt = C.load_or_derive("hertz", 1, model=m)
    assert calls == [1] and rebuilt is ys  # refused by the check, rebuilt
    # code in a coefficient is never run: parsed as data, refused, rebuilt
    data["series"]["gamma_c"][0][1] = "__import__('os').system('echo PWNED')"
    files[0].write_text(json.dumps(data))
    n = len(calls)
    C.load_or_derive("hertz", 1, model=m)
    assert len(calls) == n + 1


def _cli(*argv, env):
    import os
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "yieldphonon", *argv], check=False, capture_output=True, text=True,
                          timeout=900,
                          env={**os.environ, **env})


def test_cli_refusals(tmp_path):
    """Exit 2 with the flag named: a contact that is not a power law, an order beyond the 3D limit, no opening bond."""
    env = {"YIELDPHONON_CACHE": str(tmp_path)}
    fcc = ["series", "--lattice", "fcc", "--orientation", "x=[1-10],y=[111]"]
    for args, flag in ((fcc + ["--potential", "wca"], "--potential"), (fcc + ["--order", "4"], "--order"),
                       (["series", "--lattice", "sc", "--order", "1"], "--lattice")):
        r = _cli(*args, env=env)
        assert r.returncode == 2 and flag in r.stderr, (args, r.stderr)


@pytest.mark.slow
def test_cli_json_fcc(tmp_path):
    """`yieldphonon series --lattice fcc ... --json`: the exact terms (from the per-user cache, checked on load),
    twice the same."""
    import json

    series("112-111-")  # in the per-user cache now: the command loads it (and checks it) instead of deriving
    env: dict = {}
    argv = ["series", "--lattice", "fcc", "--orientation", "x=[11-2],y=[111]", "--sense", "negative", "--order", "1",
            "--json"]
    first = _cli(*argv, env=env)
    assert first.returncode == 0, first.stderr
    out = json.loads(first.stdout)
    g = out["series"]["gamma_c"]["terms"]
    assert [t["power"] for t in g] == ["1", "2", "3", "4"]
    assert g[0]["coefficient"] == "-3*sqrt(2)" and abs(g[0]["value"] + 3 * 2**0.5) < 1e-15
    assert out["series"]["u_c_y"]["terms"][0] == {"power": "0", "coefficient": "1", "value": 1.0}
    second = _cli(*argv, env=env)
    assert second.returncode == 0 and json.loads(second.stdout)["series"] == out["series"]


def test_work_precision_rows_of_the_3d_series():
    """`report precision`'s 3D rows (reports/series3d_rows.py): each term lowers the error against the 30-digit root
    (h = 1e-3: from ~h^2 to ~h^5), at microseconds against the float64 solve's milliseconds."""
    from yieldphonon.reports.series3d_rows import series3d_rows
    from yieldphonon.reports.work_precision import KEYS

    rows = series3d_rows(["x=[1-10],y=[111] +"], hs=(1e-3,), series=lambda label: series("110-111+"))
    assert all(set(r) == set(KEYS) for r in rows)
    ser = [r for r in rows if r["quantity"] == "gamma_c series 3D"]
    errs = [r["error"] for r in ser]
    assert [r["parameters"]["terms"] for r in ser] == [1, 2, 3, 4]
    assert all(b < a * 0.05 for a, b in zip(errs, errs[1:])), errs
    # what is left is the h^5 term of order 2, -(3917 sqrt6/18 + 15961 sqrt3/324) h^5, relative to sqrt6 h
    c5 = (3917 * 6**0.5 / 18 + 15961 * 3**0.5 / 324) / 6**0.5
    assert abs(errs[-1] / (c5 * 1e-3**4) - 1) < 0.05, errs
    (solve,) = [r for r in rows if r["quantity"] == "gamma_c continuum 3D"]
    assert solve["error"] < 1e-8 and solve["seconds"] > 10 * max(r["seconds"] for r in ser)
