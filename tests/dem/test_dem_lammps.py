"""The LAMMPS engine: the paper's protocol in 2D and 3D (yieldphonon.dem.lammps, .md through run_dem).

Needs the extra ``pip install 'yieldphonon[dem]'``. References: the Hessian
yield strain of the same periodic crystal (``lattice_yield(model, S)``) and
``stress(model, gamma)`` (eqmain:stress). At a finite rate the drop lags
gamma_c: the 1e-8 d perturbation, relaxed to rounding level below yield,
needs time to grow once the crystal is unstable (benchmarks/bench_dem_rate.py
measures the lag against the rate; it shrinks like a power of the rate).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from yieldphonon.dem import run_dem
from yieldphonon.dem.boxes import build_cell
from yieldphonon.errors import ParameterError
from yieldphonon.model import Model
from yieldphonon.numeric.elastic import stress
from yieldphonon.numeric.lattice import lattice_yield

pytestmark = pytest.mark.lammps

H = 0.05
PAPER = Model("triangular", "hertz", h=H)
FCC = Model("fcc", "hertz", h=H, orientation="x=[1-10],y=[111]")
FCC_CELLS = (4, 2, 2)


@pytest.fixture(scope="module", autouse=True)
def _need_lammps():
    pytest.importorskip("lammps")
    from yieldphonon.dem.lammps import load_lammps

    load_lammps()


def _gc(model, cells=None):
    return lattice_yield(model, build_cell(model, cells).supercell).gamma_c


@pytest.mark.parametrize("dim", [2, 3])
def test_contact_law_k_n_tsuji_mass_and_version(dim):
    from yieldphonon.dem.contact import tsuji_alpha
    from yieldphonon.dem.lammps import PINNED_VERSION, probe_contact_law

    assert tsuji_alpha(0.5) == pytest.approx(0.34074, abs=5e-6)
    for delta in (0.01, 0.05, 0.2):
        p = probe_contact_law(dim, delta=delta)
        assert p["F_over_delta32"] == pytest.approx(1.0, abs=1e-10)  # k_n = 2 kappa: R_eff = d/4 in 2D and 3D
        assert p["mass"] == 1.0 and p["pe"] == 0.0  # granular styles report no energy
        if p["version"] == PINNED_VERSION:
            assert p["eta_ratio"] == pytest.approx(1.0, abs=1e-10)  # the paper's eta
        else:  # newer LAMMPS: alpha times sqrt 2 (compensated through the restitution)
            assert p["eta_ratio"] == pytest.approx(math.sqrt(2.0), abs=1e-8)


def test_restitution_compensation_for_sqrt2_versions():
    from yieldphonon.dem.contact import restitution_for, tsuji_alpha, version_factor

    e2 = restitution_for(0.5, math.sqrt(2.0))
    assert math.sqrt(2.0) * tsuji_alpha(e2) == pytest.approx(tsuji_alpha(0.5), rel=1e-12)
    assert restitution_for(0.5, 1.0) == 0.5
    assert version_factor(1.0 + 1e-9) == 1.0 and version_factor(math.sqrt(2)) == math.sqrt(2)
    with pytest.raises(RuntimeError, match="unknown"):
        version_factor(1.3)


@pytest.mark.parametrize("model, cells", [(PAPER, None), (FCC, FCC_CELLS), (PAPER.with_(sense="negative"), None)],
                         ids=["2d", "3d", "2d-negative"])
def test_stress_belongs_to_the_previous_steps_tilt(model, cells):
    from yieldphonon.dem.lammps import probe_tilt_pairing

    c = build_cell(model, cells)
    p = probe_tilt_pairing(c, gamma=0.05 * model.sense, rate=1e-4 * model.sense)
    assert p["tilt_steps"] == pytest.approx(1.0, abs=1e-6)
    assert p["sigma_lammps"] == pytest.approx(p["sigma_prev_box"], rel=1e-12)
    assert abs(p["sigma_lammps"] / p["sigma_printed_box"] - 1) > 1e-5
    assert model.sense * p["sigma_lammps"] > 0


@pytest.mark.slow
def test_paper_2d_from_just_below_yield_at_the_papers_rate():
    """6 x 6, gamma_dot = 1e-8, dt = 0.1 (about 10 s): no premature drop, a lag of a few 1e-5."""
    gc = _gc(PAPER)
    r = run_dem(PAPER, "lammps", gamma_start=gc - 5e-4, gamma_end=gc + 2.5e-4, seed=0)
    assert r.engine == "lammps" and r.ranks == 1 and r.particles == 36 and r.complete
    assert r.meta["rate"] == 1e-8 and r.meta["dt"] == 0.1 and r.meta["sample_every"] == 1000
    assert r.gamma_c == pytest.approx(gc) and r.meta["lammps_version"] > 0
    assert gc <= r.gamma_drop < gc + 2e-4  # after gamma_c, within the rate lag
    assert r.steps == 750_000
    i = int(np.searchsorted(r.gamma, r.gamma_drop))
    assert r.sigma_xy[i + 1 : i + 4].min() < 0.5 * r.sigma_xy[i]  # a sample may land mid-event
    below = r.gamma <= gc
    assert below.sum() > 400 and r.gamma[0] == pytest.approx(gc - 5e-4, abs=1e-13)
    np.testing.assert_allclose(r.sigma_xy[below], stress(PAPER, r.gamma[below])[:, 0, 1], rtol=1e-6)
    assert np.all(r.contacts[below] == 108)
    # strains are the tilt's, one step behind: the first interval is one step short
    np.testing.assert_allclose(np.diff(r.gamma[1:50]), 1e-6, rtol=1e-6)
    assert r.gamma[1] - r.gamma[0] == pytest.approx(999e-9, rel=1e-6)
    assert r.summary()["drop_minus_gamma_c"] == pytest.approx(r.gamma_drop - gc)


def test_paper_2d_fast_rate_lags_more_and_stops_after_the_drop():
    gc = _gc(PAPER)
    r = run_dem(PAPER, "lammps", gamma_start=gc - 2e-4, gamma_end=gc + 2e-3, rate=1e-7, stop_after_drop=1e-5, seed=3)
    assert gc < r.gamma_drop < gc + 5e-4
    assert r.gamma[-1] < gc + 1e-3 and r.complete  # stopped early after the drop


def test_fcc_111_3d_from_just_below_yield():
    """fcc x=[1-10], y=[111], 96 particles, rate 1e-7: drops after the Hessian gamma_c of the same box."""
    gc = _gc(FCC, FCC_CELLS)
    r = run_dem(FCC, "lammps", cells=FCC_CELLS, gamma_start=gc - 2e-4, gamma_end=gc + 2e-3, rate=1e-7,
                stop_after_drop=2e-5)
    assert r.particles == 96 and r.cell["kind"] == "orthogonal" and r.gamma_c == pytest.approx(gc)
    assert gc < r.gamma_drop < gc + 1e-3
    below = r.gamma <= gc
    np.testing.assert_allclose(r.sigma_xy[below], stress(FCC, r.gamma[below])[:, 0, 1], rtol=1e-5)
    assert np.all(r.contacts[below] == 6 * 96)
    i = int(np.searchsorted(r.gamma, r.gamma_drop))
    assert r.sigma_xy[i + 1 : i + 4].min() < 0.8 * r.sigma_xy[i]


@pytest.mark.slow
def test_fcc_111_3d_at_the_papers_rate_lags_less():
    gc = _gc(FCC, FCC_CELLS)
    r = run_dem(FCC, "lammps", cells=FCC_CELLS, gamma_start=gc - 1e-4, gamma_end=gc + 1e-3, stop_after_drop=1e-5)
    assert gc < r.gamma_drop < gc + 1.5e-4
    below = r.gamma <= gc
    np.testing.assert_allclose(r.sigma_xy[below], stress(FCC, r.gamma[below])[:, 0, 1], rtol=1e-6)


def test_only_hertz_and_lattice_boxes_run_in_lammps():
    with pytest.raises(ParameterError, match="aqs") as exc:
        run_dem(Model("triangular", "wca"), "lammps")
    assert exc.value.name == "engine"
    with pytest.raises(ParameterError, match="aqs") as exc:
        run_dem(Model("triangular", "hertz", h=H, orientation=17), "lammps")
    assert exc.value.name == "orientation"  # what makes the box triclinic (the CLI names --orientation)
    with pytest.raises(ParameterError, match="aqs") as exc:
        run_dem(Model("triangular", "hertz", h=H), "lammps", cells=[[4, 1], [0, 4]])
    assert exc.value.name == "cells"  # a given supercell matrix that has no LAMMPS box
    with pytest.raises(ParameterError, match="simple shear") as exc:
        run_dem(Model("triangular", "hertz", h=H, loading="pure-shear"), "lammps")
    assert exc.value.name == "loading"  # the CLI names --loading, not --potential
