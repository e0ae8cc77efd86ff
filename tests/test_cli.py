"""The command line: documented JSON, readable output, one-line errors, exit 2."""

import json
import subprocess
import sys

import pytest
import sympy as sp


def run(*args):
    return subprocess.run([sys.executable, "-m", "yieldphonon", *args], capture_output=True, text=True)


def test_series_json_schema_and_values():
    r = run("series", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["potential"] == "hertz"
    names = {"gamma_c", "theta_c", "dgamma_Omega2", "dtheta2_Omega2", "Omega4", "vdos_prefactor"}
    assert set(out["series"]) == names
    g = out["series"]["gamma_c"]
    assert g["variable"] == "h"
    assert [t["power"] for t in g["terms"]] == ["1", "2", "3", "4", "5"]
    assert sp.simplify(sp.sympify(g["terms"][2]["coefficient"]) + sp.Rational(752, 243) * sp.sqrt(3)) == 0
    assert out["series"]["dgamma_Omega2"]["terms"][0]["power"] == "-3/2"
    for terms in out["series"].values():
        for t in terms["terms"]:
            assert abs(float(sp.N(sp.sympify(t["coefficient"]))) - t["value"]) <= 1e-12 * abs(t["value"])


def test_series_table_is_readable():
    r = run("series", "--order", "1")
    assert r.returncode == 0 and "gamma_c" in r.stdout and "752*sqrt(3)/243" in r.stdout


def test_yield_json():
    out = json.loads(run("yield", "--h", "0.05", "--N", "6", "--json").stdout)
    assert abs(out["gamma_c"] - 0.1118375085812) < 1e-12
    assert out["theta_c"] == pytest.approx(1.5707963267948966)
    assert len(out["k_soft"]) == 5 and all(len(k) == 2 for k in out["k_soft"])
    out = json.loads(run("yield", "--h", "0.05", "--json").stdout)
    assert abs(out["gamma_c"] - 0.11140673261145540) < 1e-13 and out["k_soft"] == []


@pytest.mark.parametrize("args,word", [
    (("series", "--order", "0"), "order"),
    (("series", "--order", "x"), "--order"),
    (("series", "--potential", "wca"), "potential"),
    (("yield", "--h", "0"), "h"),
    (("yield", "--h", "1"), "h"),
    (("yield", "--h", "nan"), "--h"),
    (("yield", "--h", "inf"), "--h"),
    (("yield", "--h", "0.05", "--N", "0"), "N"),
    (("yield", "--h", "0.05", "--N", "3.5"), "--N"),
    (("yield", "--h", "0.05", "--potential", "foo"), "potential"),
    (("nosuchcommand",), "invalid choice"),
])
def test_bad_input_one_line_exit_2(args, word):
    r = run(*args)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and word in lines[0]
