"""The quasistatic DEM engine in 2D and 3D (yieldphonon.dem.aqs through run_dem).

References: the Hessian yield strain of the *same* periodic crystal,
``lattice_yield(model, S)`` (numeric core, k-space), and the Cauchy stress
``stress(model, gamma)`` of the affinely sheared crystal (eqmain:stress).
"""

from __future__ import annotations

import functools
import json

import numpy as np
import pytest
from reference import crystal

from yieldphonon.dem import DemResult, run_dem
from yieldphonon.dem.aqs import relax
from yieldphonon.dem.boxes import build_cell
from yieldphonon.dem.pairs import PairSystem
from yieldphonon.model import Model
from yieldphonon.errors import ParameterError
from yieldphonon.numeric.elastic import stress
from yieldphonon.numeric.lattice import lattice_yield

H = 0.05
PAPER = Model("triangular", "hertz", h=H)
FCC = Model("fcc", "hertz", h=H, orientation="x=[1-10],y=[111]")
GC_PAPER = 0.111837508581  # lattice_yield(PAPER, 6), printed to 12 digits


@functools.lru_cache(maxsize=None)
def gamma_c(model, cells):
    return lattice_yield(model, build_cell(model, cells).supercell).gamma_c


@pytest.fixture(scope="module")
def paper_run():
    return run_dem(PAPER)  # the paper's run: 0 -> 1.25 gamma_c, 6 x 6


def _sigma_ref(model, g):
    return stress(model, g)[..., 0, 1]


def test_paper_drop_is_the_6x6_hessian_gamma_c(paper_run):
    r = paper_run
    assert r.engine == "aqs" and r.particles == 36 and r.ranks == 1 and r.complete
    assert r.cell["supercell"] == [[6, 0], [0, 6]]
    assert r.gamma_c == pytest.approx(GC_PAPER, abs=5e-13)
    assert "k_set" in r.gamma_c_hessian and r.gamma_c_hessian["k_points"] == 36
    assert abs(r.gamma_drop - GC_PAPER) < 1e-8
    assert r.gamma_drop <= r.gamma_c + 1e-12  # the last *stable* strain
    assert r.meta["lam_min_before_drop"] >= 0
    i = int(np.searchsorted(r.gamma, r.gamma_drop))
    assert r.gamma[i] == r.gamma_drop and r.sigma_xy[i] == r.sigma_before_drop
    assert r.sigma_xy[i + 1] < 0.5 * r.sigma_xy[i] and r.energy[i + 1] < r.energy[i]  # a real drop
    # the generic detector on the curve finds the same sample
    assert DemResult(r.gamma, r.sigma_xy, r.energy, r.contacts, r.step, "aqs").gamma_drop == r.gamma_drop
    json.dumps(r.summary())


def test_paper_stress_below_the_drop_is_eqmain_stress(paper_run):
    r = paper_run
    below = r.gamma <= r.gamma_drop
    assert below.sum() > 100 and r.gamma[0] == 0.0
    ref = _sigma_ref(PAPER, r.gamma[below])
    np.testing.assert_allclose(r.sigma_xy[below], ref, rtol=1e-13, atol=1e-17)
    assert np.all(r.contacts[below] == 108)
    pot = crystal.POTS["hertz"]
    for i in np.nonzero(below)[0][:: max(1, below.sum() // 6)]:
        R = crystal.neighbours(crystal.primitive_lab("triangular", 1 - H, r.gamma[i]), pot.rc)
        assert r.energy[i] == pytest.approx(18 * pot.phi(np.linalg.norm(R, axis=1)).sum(), rel=1e-12)


def test_negative_sense_drops_at_minus_gamma_c():
    m = PAPER.with_(sense="negative")
    r = run_dem(m, gamma_start=-GC_PAPER + 3e-3)
    assert r.gamma_c == pytest.approx(-GC_PAPER, abs=5e-13)
    assert abs(r.gamma_drop + GC_PAPER) < 1e-8 and r.gamma_drop >= r.gamma_c - 1e-12
    below = r.gamma >= r.gamma_drop
    np.testing.assert_allclose(r.sigma_xy[below], _sigma_ref(m, r.gamma[below]), rtol=1e-13)
    assert r.sigma_before_drop < 0


@pytest.mark.parametrize("cells, dense", [((2, 1, 1), True), ((4, 2, 2), False)], ids=["12-dense", "96-sparse"])
def test_fcc_111_drop_is_the_hessian_gamma_c_of_the_same_box(cells, dense):
    gc = gamma_c(FCC, cells)
    # a window not aligned with the strain steps, so the bisection does the work
    r = run_dem(FCC, cells=cells, gamma_start=gc - 2.7e-3, gamma_end=gc + 1.3e-3)
    assert r.meta["minimiser"] == ("trust-exact" if dense else "trust-ncg")
    assert abs(r.gamma_drop - gc) < 1e-6
    assert r.gamma_drop <= gc + 1e-12
    below = r.gamma <= r.gamma_drop
    np.testing.assert_allclose(r.sigma_xy[below], _sigma_ref(FCC, r.gamma[below]), rtol=1e-10)
    assert np.all(r.contacts[below] == 6 * r.particles)
    i = int(np.searchsorted(r.gamma, r.gamma_drop))
    assert r.sigma_xy[i + 1] < 0.8 * r.sigma_xy[i]


def test_any_potential_wca_drops_at_its_own_gamma_c():
    m = Model("triangular", "wca")
    gc = gamma_c(m, None)
    r = run_dem(m, gamma_start=gc - 3e-3, gamma_end=gc + 2e-3)
    assert abs(r.gamma_drop - gc) < 1e-8
    below = r.gamma <= r.gamma_drop
    np.testing.assert_allclose(r.sigma_xy[below], _sigma_ref(m, r.gamma[below]), rtol=1e-12)


def test_relax_escapes_the_saddle_above_gamma_c():
    c = build_cell(PAPER)
    g = GC_PAPER + 1e-3
    ps = PairSystem(PAPER, c.box(g))
    pos = c.positions(g)  # an exact saddle: zero force
    assert np.abs(ps.gradient(pos)).max() < 1e-14
    new, info = relax(ps, pos)
    assert info["restarts"] >= 1 and info["lam_min"] > -1e-10
    assert ps.energy(new) < ps.energy(pos) - 1e-6


def test_seeded_and_robust_to_seed_and_step():
    a = run_dem(PAPER, gamma_start=0.105, gamma_end=0.115, seed=1)
    b = run_dem(PAPER, gamma_start=0.105, gamma_end=0.115, seed=1)
    np.testing.assert_array_equal(a.sigma_xy, b.sigma_xy)
    c = run_dem(PAPER, gamma_start=0.1, gamma_end=0.115, seed=7, dgamma=3e-4)
    assert abs(a.gamma_drop - GC_PAPER) < 1e-8 and abs(c.gamma_drop - GC_PAPER) < 1e-8


def test_progress_bar_and_callback(capsys):
    seen = []
    run_dem(PAPER, gamma_start=0.1, gamma_end=0.105, progress=seen.append)
    assert seen and seen[-1]["done"] == seen[-1]["total"] == 5 and seen[-1]["engine"] == "aqs"
    assert {"gamma", "sigma_xy", "elapsed", "eta"} <= set(seen[-1])
    pytest.importorskip("tqdm")
    run_dem(PAPER, gamma_start=0.1, gamma_end=0.102, progress=True)
    out, err = capsys.readouterr()
    assert out == "" and "aqs" in err
    # what the command line asks for: a bar only on a terminal (pytest's stderr is not one), no frames in a log
    run_dem(PAPER, gamma_start=0.1, gamma_end=0.102, progress="tty")
    out, err = capsys.readouterr()
    assert out == "" and "aqs" not in err and "\r" not in err
    for bad in ("yes", np.array([1.0]), 3):
        with pytest.raises(ParameterError, match="progress"):
            run_dem(PAPER, gamma_start=0.1, gamma_end=0.102, progress=bad)
