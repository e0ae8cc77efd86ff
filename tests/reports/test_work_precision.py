"""The work-precision report at reduced size: documented keys, errors fall along the ladders, outputs written."""

import json
import os
import subprocess
import sys

import pytest

from yieldphonon.reports import work_precision as W

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def rows():
    return W.work_precision(quick=True)


def _sel(rows, quantity, method=None, **params):
    out = [r for r in rows if r["quantity"] == quantity and (method is None or r["method"].startswith(method))]
    return [r for r in out if all(r["parameters"].get(k) == v for k, v in params.items())]


def test_rows_have_the_documented_keys(rows):
    assert rows
    for r in rows:
        assert set(r) == set(W.KEYS)
        assert isinstance(r["parameters"], dict) and isinstance(r["reference"], str) and r["reference"]
        assert r["error"] >= 0 and r["seconds"] > 0
    json.dumps({"rows": rows})
    assert {r["quantity"] for r in rows} == set(W.QUANTITIES)


def test_finite_size_gamma_c_converges_with_N(rows):
    rs = sorted(_sel(rows, "gamma_c lattice"), key=lambda r: r["parameters"]["N"])
    errs = [r["error"] for r in rs]
    assert all(b <= a * (1 + 1e-9) for a, b in zip(errs, errs[1:]))
    assert errs[-1] < 0.5 * errs[0]


def test_continuum_solvers_against_the_root(rows):
    for q in ("gamma_c continuum", "theta_c continuum"):
        assert _sel(rows, q, "float64")[0]["error"] < 1e-14
        errs = [(r["parameters"], r["error"]) for r in _sel(rows, q, "mpmath")]
        assert errs and all(e < 1e-19 for _, e in errs), (q, errs)


def test_series_error_falls_with_order_at_small_h(rows):
    for q in ("gamma_c series", "theta_c series"):
        rs = sorted(_sel(rows, q, h=0.01), key=lambda r: r["parameters"]["order"])
        errs = [r["error"] for r in rs]
        assert len(errs) >= 2 and all(b < a for a, b in zip(errs, errs[1:]))


def test_omega2_ladders(rows):
    dgs = sorted({r["parameters"]["dgamma"] for r in _sel(rows, "omega2_minus")}, reverse=True)
    f64 = [_sel(rows, "omega2_minus", "float64 kernels", dgamma=d)[0]["error"] for d in dgs]
    # float64 loses accuracy as dgamma -> 0 (the conditioning); the checked and mpmath paths do not
    assert f64[0] < 1e-13 and f64[-1] > 1e-8 and f64 == sorted(f64)
    for d in dgs:
        assert _sel(rows, "omega2_minus", "omega2_checked", dgamma=d)[0]["error"] <= 1e-8
        e20 = _sel(rows, "omega2_minus", "mpmath kernels, 20", dgamma=d)[0]["error"]
        e30 = _sel(rows, "omega2_minus", "mpmath kernels, 30", dgamma=d)[0]["error"]
        assert e30 < e20 < 1e-9


def test_vdos_prefactor_ratio_converges_with_N(rows):
    for method in ("histogram", "triangle"):
        rs = sorted(_sel(rows, "vdos prefactor_ratio", method), key=lambda r: r["parameters"]["N"])
        errs = [r["error"] for r in rs]
        assert len(errs) >= 2 and all(b < a for a, b in zip(errs, errs[1:]))


def test_3d_vdos_rows_approach_the_omega_3_2_law_with_N(rows):
    """fcc: D / C omega^(3/2) (C exact at h) approaches 1 from above as the grid refines, for both methods."""
    for method in ("histogram", "tetrahedron"):
        rs = sorted(_sel(rows, "vdos3d prefactor_ratio", method), key=lambda r: r["parameters"]["N"])
        assert len(rs) >= 2 and all(r["parameters"]["value"] > 1 for r in rs)
        errs = [r["error"] for r in rs]
        assert all(b < a for a, b in zip(errs, errs[1:])) and all(r["seconds"] > 0 for r in rs)
    assert all("3/2" in r["reference"] or "1.5" in r["reference"] for r in _sel(rows, "vdos3d exponent"))


def test_cumulative_rows_the_adaptive_count_meets_its_rtol_where_grids_do_not(rows):
    """N(< omega) at low omega: the adaptive count's error is below its rtol (and below its stated error bound),
    and the finest grid's is larger (2D and fcc)."""
    for prefix in ("vdos", "vdos3d"):
        ad = sorted(_sel(rows, f"{prefix} cumulative", "adaptive"), key=lambda r: -r["parameters"]["rtol"])
        assert len(ad) >= 2 and all(r["error"] <= r["parameters"]["rtol"] for r in ad)
        assert all(r["error"] <= r["parameters"]["stated"] for r in ad)
        grids = [r for r in _sel(rows, f"{prefix} cumulative") if "N" in r["parameters"]]
        finest = max(grids, key=lambda r: r["parameters"]["N"])
        assert finest["error"] > ad[1]["error"] and all(r["seconds"] > 0 for r in grids)


def test_dispersion_asymptote_approached_as_dgamma_falls(rows):
    rs = sorted(_sel(rows, "dispersion scaled", "asymptotic, A, B exact"), key=lambda r: -r["parameters"]["dgamma"])
    errs = [r["error"] for r in rs]
    assert all(b < a for a, b in zip(errs, errs[1:])) and errs[-1] < 1e-5
    lead = _sel(rows, "dispersion scaled", "asymptotic, the paper's")
    assert all(0.1 < r["error"] < 1 for r in lead)  # the leading coefficients plateau (h-corrections)
    num = sorted(_sel(rows, "dispersion scaled", "numeric"), key=lambda r: -r["parameters"]["dgamma"])
    assert num[0]["error"] < 1e-9 < num[-1]["error"] < 1e-3


def test_outputs_written(rows, tmp_path):
    out = tmp_path / "wp"
    written = W.write_outputs(rows, out, quick=True)
    names = sorted(os.listdir(out))
    assert "work_precision.md" in names and "work_precision.json" in names
    assert {f"wp_{W.slug(q)}.png" for q in W.QUANTITIES} <= set(names)
    assert not [n for n in names if n.startswith(".")]
    assert all(os.path.getsize(p) > 0 for p in written)
    data = json.loads((out / "work_precision.json").read_text())
    assert data["rows"][0].keys() == set(W.KEYS) and data["provenance"]["parameters"]["quick"] is True
    assert "| quantity | method |" in (out / "work_precision.md").read_text()


def test_bad_h():
    from yieldphonon.errors import ParameterError

    with pytest.raises(ParameterError, match="h"):
        W.work_precision(quick=True, h=1.5)


def test_module_imports_neither_sympy_nor_pyplot():
    code = ("import sys, yieldphonon.reports.work_precision, yieldphonon.reports.report, yieldphonon.reports.paper;"
            "print('sympy' in sys.modules, 'matplotlib.pyplot' in sys.modules, 'matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False", "False"]


def test_cli_report_precision_json():
    import contextlib
    import io

    from yieldphonon.cli import main

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
        code = main(["report", "precision", "--quick", "--json"])
    assert code == 0
    data = json.loads(buf.getvalue())
    assert data["rows"] and data["provenance"]["parameters"] == {"quick": True, "h": 0.05}
