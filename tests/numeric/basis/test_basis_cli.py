"""The commands on crystals with a basis: crystal --json lists the five criteria (relaxed and affine), yield gives
the first relaxed one or the N x N x N crystal's, and what they refuse."""

import json

import pytest

from yieldphonon.cli import main
from yieldphonon.model import BasisModel
from yieldphonon.numeric.basis.criteria import basis_stability

PRISMATIC = "x=[2-1-10],y=[01-10]"


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_crystal_json_lists_every_criterion_and_the_first(capsys):
    code, out, err = _run(capsys, "crystal", "--lattice", "hcp", "--h", "0.05", "--orientation", PRISMATIC, "--json")
    assert code == 0, err
    d = json.loads(out)
    assert set(d["criteria"]) == {"long-wave", "long-wave-unrelaxed", "optical-gamma", "finite-k", "born"}
    assert d["criteria"]["long-wave-unrelaxed"]["crystal"].startswith("affine")
    assert all(v["crystal"] == "relaxed" for k, v in d["criteria"].items() if k != "long-wave-unrelaxed")
    r = basis_stability(BasisModel("hcp", "hertz", h=0.05, orientation=PRISMATIC))
    assert d["criteria"]["long-wave"]["gamma"] == r.long_wave.gamma and d["first"] == r.first == "long-wave"
    assert d["criteria"]["optical-gamma"]["gamma"] is None and d["criteria"]["born"]["gamma"] == r.born.gamma
    assert d["near_yield"]["crystal"] == "relaxed" and d["near_yield"]["gamma_c"] == r.long_wave.gamma
    assert d["model"]["sites"] == 2


def test_yield_gives_the_first_relaxed_criterion_or_the_periodic_crystal(capsys):
    code, out, err = _run(capsys, "yield", "--lattice", "square-ab", "--h", "0.05", "--json")
    assert code == 0, err
    d = json.loads(out)
    r = basis_stability(BasisModel("square-ab", "hertz", h=0.05))
    assert d["gamma_c"] == r.gamma_c and d["instability"] == r.instability == "optical-gamma"  # a shuffle first
    assert d["crystal"] == "relaxed" and set(d["criteria"]) == {"long-wave", "optical-gamma", "finite-k"}
    code, out, err = _run(capsys, "yield", "--lattice", "square-ab", "--h", "0.05", "--N", "4", "--json")
    assert code == 0, err
    assert json.loads(out)["gamma_c"] == basis_stability(BasisModel("square-ab", "hertz", h=0.05), N=4).lattice.gamma


@pytest.mark.parametrize("argv, flag", [
    (["yield", "--lattice", "hcp", "--h", "0.05", "--cells", "2,2,2"], "--cells"),
    (["crystal", "--lattice", "hcp", "--h", "0.05", "--orientation", "x=[2-1-11],y=[0001]"], "--orientation"),
    (["vdos", "--lattice", "hcp", "--h", "0.05", "--gamma", "0", "--method", "adaptive", "--omega", "1e-3"], "--method"),
    (["dispersion", "mode", "--lattice", "hcp", "--h", "0.05", "--gamma", "0", "--cells", "2", "--k", "0.1,0,0",
      "--branch", "6"], "--branch"),  # hcp has n_sites d = 6 branches: 0..5
])
def test_refusals_name_the_flag(capsys, argv, flag):
    code, out, err = _run(capsys, *argv)
    assert code == 2 and flag in err and len(err.strip().splitlines()) == 1, err


def test_away_from_h_0_05_a_result_or_a_refusal_never_a_traceback(capsys):
    # unstable at rest: gamma_c null (as for Bravais crystals), exit 0 with a note
    code, out, err = _run(capsys, "yield", "--lattice", "hcp", "--h", "0.3", "--json")
    assert code == 0 and json.loads(out)["gamma_c"] is None and "UNSTABLE at rest" in err
    # a periodic crystal too large to check: refused before any work
    code, out, err = _run(capsys, "yield", "--lattice", "hcp", "--h", "0.05", "--N", "100000")
    assert code == 2 and "--N" in err and len(err.strip().splitlines()) == 1
