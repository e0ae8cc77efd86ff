"""Tests of the LAMMPS DEM engine: the paper's protocol (End Matter, issue 5).

Needs the extra ``pip install 'yieldphonon[dem]'``; skipped without it. The
finite-size γc and the stress references are the numeric core's
(``gamma_c_lattice``, ``sigma_xy``), independent of the engines.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from reference import kspace, realspace

from yieldphonon.numeric.stress import sigma_xy
from yieldphonon.numeric.yielding import gamma_c_lattice

pytestmark = pytest.mark.lammps

H, N = 0.05, 6


@pytest.fixture(scope="module", autouse=True)
def _need_lammps():
    from yieldphonon.errors import ParameterError
    from yieldphonon.numeric.dem.lammps import load_lammps

    try:
        load_lammps()
    except ParameterError:
        pytest.importorskip("lammps")
    pytest.importorskip("lammps")


@functools.lru_cache(maxsize=None)
def gamma_c(h=H, n=N):
    """Finite-size γc of the n × n Hertzian lattice (numeric core)."""
    return gamma_c_lattice(h, n, n, potential="hertz").gamma_c


def test_contact_law_k_n_tsuji_mass_and_version():
    from yieldphonon.numeric.dem.common import tsuji_alpha
    from yieldphonon.numeric.dem.lammps import PINNED_VERSION, probe_contact_law

    assert tsuji_alpha(0.5) == pytest.approx(0.34074, abs=5e-6)
    for delta in (0.01, 0.05, 0.2):
        p = probe_contact_law(delta=delta)
        assert p["F_over_delta32"] == pytest.approx(1.0, abs=1e-10)  # k_n = 2 κ
        assert p["mass"] == 1.0
        assert p["pe"] == 0.0  # granular styles report no energy
        if p["version"] == PINNED_VERSION:
            assert p["eta_ratio"] == pytest.approx(1.0, abs=1e-10)  # the paper's η
        else:  # newer LAMMPS: α multiplied by √2 (run_lammps compensates)
            assert p["eta_ratio"] == pytest.approx(math.sqrt(2.0), abs=1e-8)


def test_restitution_compensation_for_sqrt2_versions():
    from yieldphonon.numeric.dem.common import tsuji_alpha
    from yieldphonon.numeric.dem.lammps import _restitution_for

    e2 = _restitution_for(0.5, math.sqrt(2.0))
    assert math.sqrt(2.0) * tsuji_alpha(e2) == pytest.approx(tsuji_alpha(0.5), rel=1e-12)
    assert _restitution_for(0.5, 1.0) == 0.5


def test_stress_belongs_to_previous_steps_tilt():
    from yieldphonon.numeric.dem.lammps import probe_tilt_pairing

    p = probe_tilt_pairing(rate=1e-4)
    assert p["tilt_steps"] == pytest.approx(1.0, abs=1e-6)
    assert p["sigma_lammps"] == pytest.approx(p["sigma_prev_box"], rel=1e-12)
    assert abs(p["sigma_lammps"] / p["sigma_printed_box"] - 1) > 1e-5
    assert p["sigma_lammps"] > 0  # σ = −pxy > 0 under positive shear


@pytest.mark.slow
def test_lammps_drop_at_gamma_c_and_stress_below_it():
    """The CI run: from just below yield at the paper's rate 1e-8 (about 6 s)."""
    from yieldphonon.numeric.dem import run_dem

    gc = gamma_c()
    r = run_dem("lammps", H, N, gamma_start=gc - 5e-4, gamma_end=gc + 2.5e-4, rate=1e-8, seed=0)
    assert r.engine == "lammps" and r.seconds < 120 and r.meta["potential"] == "hertz"
    assert r.meta["lammps_version"] > 0 and r.meta["sample_every"] == 1000
    assert np.isfinite(r.gamma_drop)
    assert abs(r.gamma_drop - gc) < 5e-4
    assert r.gamma_drop >= gc - 1e-5  # no premature drop: the crystal is stable below γc
    assert r.sigma_before_drop == pytest.approx(sigma_xy(gc, H), rel=0.02)
    i = int(np.searchsorted(r.gamma, r.gamma_drop))
    assert r.sigma_xy[i + 1 : i + 4].min() < 0.5 * r.sigma_xy[i]  # a sample may land mid-event
    # below the drop (and the Hessian γc) the crystal is on the lattice branch:
    # eqmain:stress to 1e-6 over the whole window the run covers
    below = r.gamma <= min(gc, r.gamma_drop)
    assert below.sum() > 400 and r.gamma[below][0] == pytest.approx(gc - 5e-4, abs=1e-12)
    np.testing.assert_allclose(r.sigma_xy[below], sigma_xy(r.gamma[below], H), rtol=1e-6)
    # energy and contacts from the positions, against the perfect lattice
    pot = kspace.pot_hertz()
    for j in np.nonzero(below)[0][::100]:
        g = r.gamma[j]
        ref = realspace.energy(realspace.positions(N, N, g, H), realspace.box_vectors(N, N, g, H), pot)
        assert r.energy[j] == pytest.approx(ref, rel=1e-6)
    assert np.all(r.contacts[below] == 3 * N * N)
    # strains are the tilt's, one step behind (so the first interval is one step short)
    np.testing.assert_allclose(np.diff(r.gamma[1:50]), 1e-6, rtol=1e-6)
    assert r.gamma[1] - r.gamma[0] == pytest.approx(999e-9, rel=1e-6)


@pytest.mark.slow
def test_lammps_and_aqs_agree_and_rate_lag_is_positive():
    """A faster rate still drops at γc within the lag, and after the AQS drop."""
    from yieldphonon.numeric.dem.aqs import run_aqs
    from yieldphonon.numeric.dem.lammps import run_lammps

    gc = gamma_c()
    fast = run_lammps(H, N, gc - 2e-4, gc + 2e-3, rate=1e-7, sample_dgamma=1e-6, stop_after_drop=1e-5, seed=3)
    aqs = run_aqs(H, N, gc - 2e-4, gc + 1e-3)
    assert abs(aqs.gamma_drop - gc) < 1e-6
    assert aqs.gamma_drop < fast.gamma_drop < gc + 5e-4
    assert fast.gamma[-1] < gc + 1e-3  # stopped early after the drop
