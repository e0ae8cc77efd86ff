"""Tests of the athermal quasistatic DEM engine (issue 5) and the shared DEM pieces.

References are independent of the engine: the finite-size γc comes from the
numeric core (``yieldphonon.numeric.yielding.gamma_c_lattice``) when it exists,
else from a brute-force real-space Hessian of the perfect 6 × 6 box
(``tests/reference/realspace.py`` + ``numpy.linalg.eigvalsh`` + brentq); the
stress from ``yieldphonon.numeric.stress.sigma_xy`` or else
``reference.kspace.sigma`` (eqmain:stress with the sign σ = −P).
"""

from __future__ import annotations

import functools
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import brentq

from yieldphonon.errors import ParameterError
from yieldphonon.numeric.dem import DemResult, run_dem
from yieldphonon.numeric.dem import common
from yieldphonon.numeric.dem.aqs import relax, run_aqs

H, N = 0.05, 6


# ----------------------------------------------------------------- references


@functools.lru_cache(maxsize=None)
def gamma_c_reference(h=H, n=N):
    """Finite-size γc: smallest nonzero Hessian eigenvalue of the perfect lattice = 0."""
    try:
        from yieldphonon.numeric.yielding import gamma_c_lattice
    except ImportError:
        pass
    else:
        return float(gamma_c_lattice(h, n, n, potential="hertz").gamma_c)
    from reference import kspace, realspace

    pot = kspace.pot_hertz()

    def lam_min(g):
        w = np.linalg.eigvalsh(realspace.hessian(n, n, g, h, pot))
        return w[2]  # w[0], w[1]: the two uniform translations (0 up to rounding)

    # bracket: stable at γ = 0, unstable at the contact loss of the stretched bond
    a = 1.0 - h
    g_loss = (-math.sqrt(3) / 2 + math.sqrt(3 / 4 + 3 * (1 / a**2 - 1))) / 1.5
    return brentq(lam_min, 0.0, g_loss - 1e-6, xtol=1e-14)


def sigma_reference(gamma, h=H):
    """eqmain:stress, σ_xy = −P_xy (positive under positive shear)."""
    try:
        from yieldphonon.numeric.stress import sigma_xy
    except ImportError:
        from reference import kspace

        pot = kspace.pot_hertz()
        return np.array([kspace.sigma(float(g), h, pot)[0, 1] for g in np.atleast_1d(gamma)])
    return np.array([float(sigma_xy(float(g), h, potential="hertz")) for g in np.atleast_1d(gamma)])


@pytest.fixture(scope="module")
def aqs_run():
    return run_aqs(H, N, seed=0)


# --------------------------------------------------------- shared pair sums


def _perturbed(rng, gamma=0.05, amp=0.02):
    box = common.lattice_box(H, N, N, gamma)
    return common.lattice_positions(H, N, N, gamma) + amp * rng.standard_normal((N * N, 2)), box


def test_gradient_and_hessian_match_finite_differences(rng):
    pos, box = _perturbed(rng)
    e0 = common.hertz_energy(pos, box)
    g = common.hertz_gradient(pos, box)
    Hm = common.hertz_hessian(pos, box)
    eps = 1e-6
    for p, a in [(0, 0), (7, 1), (20, 0), (35, 1)]:
        d = np.zeros_like(pos)
        d[p, a] = eps
        fd = (common.hertz_energy(pos + d, box) - common.hertz_energy(pos - d, box)) / (2 * eps)
        assert fd == pytest.approx(g[p, a], rel=1e-7, abs=1e-12)
        fdh = (common.hertz_gradient(pos + d, box) - common.hertz_gradient(pos - d, box)).ravel() / (2 * eps)
        np.testing.assert_allclose(Hm[:, 2 * p + a], fdh, rtol=1e-5, atol=1e-9)
    assert np.isfinite(e0)
    np.testing.assert_allclose(g.sum(axis=0), 0.0, atol=1e-15)  # Newton's third law


def test_virial_is_affine_energy_derivative(rng):
    """A σ_xy = ∂E/∂γ at fixed fractional coordinates: checks sign and normalisation."""
    pos, box = _perturbed(rng)
    frac = np.linalg.solve(box.matrix, pos.T).T
    eps = 1e-6

    def energy_at(dg):
        b = common.Box(box.lx, box.ly, box.xy + dg * box.ly)
        return common.hertz_energy(frac @ b.matrix.T, b)

    dEdg = (energy_at(eps) - energy_at(-eps)) / (2 * eps)
    assert common.hertz_sigma_xy(pos, box) * box.area == pytest.approx(dEdg, rel=1e-7)


def test_lattice_stress_formula_matches_reference_and_pair_sum():
    g = np.array([0.0, 0.01, 0.05, 0.1, 0.111])
    s = common.sigma_xy_lattice(g, H)
    np.testing.assert_allclose(s, sigma_reference(g), rtol=1e-12, atol=1e-16)
    for gi, si in zip(g, s):
        box = common.lattice_box(H, N, N, gi)
        assert common.hertz_sigma_xy(common.lattice_positions(H, N, N, gi), box) == pytest.approx(si, rel=1e-12, abs=1e-16)
    assert s[1] > 0  # positive under positive shear


def test_lattice_box_spans_the_papers_supercell():
    from reference import realspace

    for g in (0.0, 0.07):
        box = common.lattice_box(H, N, N, g)
        ref = realspace.box_vectors(N, N, g, H)  # rows N_x s_1, N_y s_2
        m = box.matrix
        # same lattice: the reference vectors are integer combinations of ours, det ±1
        c = np.linalg.solve(m, ref.T)
        np.testing.assert_allclose(c, np.round(c), atol=1e-12)
        assert abs(np.linalg.det(np.round(c))) == pytest.approx(1.0)
        assert abs(box.xy) <= box.lx / 2 + 1e-12


def test_relax_escapes_the_saddle_above_gamma_c():
    g = gamma_c_reference() + 1e-3
    box = common.lattice_box(H, N, N, g)
    pos = common.lattice_positions(H, N, N, g)  # exact saddle: zero force
    assert np.max(np.abs(common.hertz_gradient(pos, box))) < 1e-14
    new, info = relax(pos, box)
    assert info["restarts"] >= 1 and info["lam_min"] > -1e-10
    assert common.hertz_energy(new, box) < common.hertz_energy(pos, box) - 1e-6


# ------------------------------------------------------------------ AQS runs


def test_aqs_drop_at_finite_size_gamma_c(aqs_run):
    gc = gamma_c_reference()
    assert aqs_run.engine == "aqs"
    assert abs(aqs_run.gamma_drop - gc) < 1e-6
    assert aqs_run.gamma_drop <= gc + 1e-9  # the last *stable* strain
    assert aqs_run.sigma_before_drop == pytest.approx(sigma_reference(aqs_run.gamma_drop)[0], rel=1e-6)
    i = int(np.searchsorted(aqs_run.gamma, aqs_run.gamma_drop))
    assert aqs_run.gamma[i] == aqs_run.gamma_drop
    assert aqs_run.sigma_xy[i + 1] < 0.5 * aqs_run.sigma_xy[i]  # a real drop
    assert aqs_run.energy[i + 1] < aqs_run.energy[i]
    # the generic detector on the curve finds the same sample
    assert DemResult(aqs_run.gamma, aqs_run.sigma_xy, aqs_run.energy, aqs_run.contacts, "aqs").gamma_drop == aqs_run.gamma_drop
    assert aqs_run.meta["lam_min_before_drop"] >= 0
    assert aqs_run.seconds < 60


def test_aqs_stress_below_drop_matches_eqmain_stress(aqs_run):
    below = (aqs_run.gamma <= aqs_run.gamma_drop) & (aqs_run.gamma > 0)
    assert below.sum() > 100
    ref = sigma_reference(aqs_run.gamma[below])
    np.testing.assert_allclose(aqs_run.sigma_xy[below], ref, rtol=1e-6)
    assert abs(aqs_run.sigma_xy[0]) < 1e-12  # γ = 0: no shear stress


def test_aqs_energy_and_contacts_on_the_branch(aqs_run):
    from reference import kspace, realspace

    pot = kspace.pot_hertz()
    below = np.nonzero(aqs_run.gamma <= aqs_run.gamma_drop)[0]
    for i in below[:: max(1, below.size // 7)]:
        g = aqs_run.gamma[i]
        ref = realspace.energy(realspace.positions(N, N, g, H), realspace.box_vectors(N, N, g, H), pot)
        assert aqs_run.energy[i] == pytest.approx(ref, rel=1e-9)
    assert np.all(aqs_run.contacts[below] == 3 * N * N)


def test_aqs_is_seeded_and_robust_to_seed_and_start():
    a = run_aqs(H, N, 0.105, 0.115, seed=1)
    b = run_aqs(H, N, 0.105, 0.115, seed=1)
    np.testing.assert_array_equal(a.sigma_xy, b.sigma_xy)
    c = run_aqs(H, N, 0.1, 0.115, seed=7, dgamma=3e-4)
    gc = gamma_c_reference()
    assert abs(a.gamma_drop - gc) < 1e-6 and abs(c.gamma_drop - gc) < 1e-6


def test_run_dem_aqs_and_summary():
    r = run_dem("aqs", H, N, gamma_start=0.11, gamma_end=0.113)
    s = r.summary()
    assert set(s) == {"engine", "gamma_drop", "sigma_before_drop", "steps", "seconds"}
    assert s["engine"] == "aqs" and s["steps"] == r.steps > 0
    assert abs(s["gamma_drop"] - gamma_c_reference()) < 1e-6


@pytest.mark.parametrize(
    "args, name",
    [
        (("fem", H, N), "--engine"),
        (("aqs", 1.5, N), "--h"),
        (("aqs", H, 2), "--N"),
        (("aqs", H, 6.5), "--N"),
        (("aqs", H, N, 0.1, 0.05), "--gamma-end"),
        (("aqs", H, N, float("nan")), "--gamma-start"),
        (("aqs", H, N, None, None, 1e-8), "--rate"),
        (("lammps", H, N, None, None, -1.0), "--rate"),
    ],
)
def test_run_dem_bad_input(args, name):
    with pytest.raises(ParameterError) as exc:
        run_dem(*args)
    assert exc.value.name == name
    assert "\n" not in str(exc.value)


def test_run_dem_lammps_missing_gives_install_hint(monkeypatch):
    monkeypatch.setitem(sys.modules, "lammps", None)  # import lammps -> ImportError
    with pytest.raises(ParameterError) as exc:
        run_dem("lammps", H, N, 0.11, 0.111)
    assert exc.value.name == "--engine"
    assert "pip install 'yieldphonon[dem]'" in str(exc.value)


def test_progress_bar_goes_to_stderr(capsys):
    pytest.importorskip("tqdm")
    run_aqs(H, N, 0.11, 0.112, progress=True)
    out, err = capsys.readouterr()
    assert out == ""
    assert "aqs" in err


def test_to_csv_atomic_roundtrip(tmp_path, aqs_run):
    path = tmp_path / "dem.csv"
    aqs_run.to_csv(path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dem.csv"]  # no temp file left
    with open(path) as fh:
        assert fh.readline().strip() == "gamma,sigma_xy,energy,contacts"
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(data[:, 0], aqs_run.gamma)
    np.testing.assert_array_equal(data[:, 1], aqs_run.sigma_xy)
    np.testing.assert_array_equal(data[:, 2], aqs_run.energy)
    np.testing.assert_array_equal(data[:, 3].astype(int), aqs_run.contacts)


def test_drop_detector_on_synthetic_curves():
    g = np.linspace(0, 1, 11)
    s = g.copy()
    s[7:] -= 0.5
    r = DemResult(g, s, np.zeros(11), np.zeros(11, int), "aqs")
    assert r.gamma_drop == g[6] and r.sigma_before_drop == s[6]
    r2 = DemResult(g, np.sin(g), np.zeros(11), np.zeros(11, int), "aqs")
    assert math.isnan(r2.gamma_drop) and r2.summary()["gamma_drop"] is None


def test_importing_dem_imports_neither_sympy_nor_lammps():
    code = (
        "import sys, yieldphonon.numeric, yieldphonon.numeric.dem, "
        "yieldphonon.numeric.dem.aqs, yieldphonon.numeric.dem.lammps; "
        "bad = [m for m in ('sympy', 'lammps', 'tqdm') if m in sys.modules]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONSTARTUP"}
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert res.returncode == 0, res.stdout + res.stderr
