"""The work-precision report at reduced size: documented keys, and errors fall along the ladders."""

import json
import os

import pytest

from yieldphonon.numeric import work_precision as W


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
    json.dumps({"rows": rows})  # JSON-able
    names = " ".join(r["quantity"] for r in rows)
    for word in ("gamma_c", "theta_c", "omega2", "vdos", "dispersion"):
        assert word in names


def test_finite_size_gamma_c_converges_with_N(rows):
    rs = sorted(_sel(rows, "gamma_c lattice"), key=lambda r: r["parameters"]["N"])
    errs = [r["error"] for r in rs]
    assert all(b <= a * (1 + 1e-9) for a, b in zip(errs, errs[1:]))
    assert errs[-1] < 0.5 * errs[0]


def test_continuum_solvers_against_the_root(rows):
    for q in ("gamma_c continuum", "theta_c continuum"):
        assert _sel(rows, q, "float64")[0]["error"] < 1e-14
        assert all(r["error"] < 1e-19 for r in _sel(rows, q, "mpmath"))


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
    assert _sel(rows, "vdos exponent", "histogram")


def test_dispersion_asymptote_approached_as_dgamma_falls(rows):
    rs = sorted(_sel(rows, "dispersion scaled", "asymptotic, exact"), key=lambda r: -r["parameters"]["dgamma"])
    errs = [r["error"] for r in rs]
    assert all(b < a for a, b in zip(errs, errs[1:]))
    # the float64 numerics degrade as dgamma -> 0 (measured against the 50-digit numerics)
    num = sorted(_sel(rows, "dispersion scaled", "numeric"), key=lambda r: -r["parameters"]["dgamma"])
    assert num[0]["error"] < 1e-10 < num[-1]["error"] < 1e-3


def test_outputs_written_atomically(rows, tmp_path):
    out = tmp_path / "wp"
    written = W.write_outputs(rows, out)
    names = sorted(os.listdir(out))
    assert "report.md" in names and "report.json" in names
    assert {f"{W.slug(q)}.png" for q in {r["quantity"] for r in rows}} <= set(names)
    assert not [n for n in names if n.startswith(".")]  # no temporaries left
    assert all(os.path.getsize(p) > 0 for p in written)
    with open(out / "gamma_c_lattice.png", "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    assert json.loads((out / "report.json").read_text())["rows"][0].keys() == set(W.KEYS)


def test_bad_h():
    from yieldphonon.errors import ParameterError

    with pytest.raises(ParameterError, match="h"):
        W.work_precision(quick=True, h=1.5)
