"""Tests of the athermal quasistatic DEM engine (issue 5) and the shared DEM pieces.

References are independent of the engine: the finite-size γc is the numeric
core's ``yieldphonon.numeric.yielding.gamma_c_lattice`` and the stress its
``yieldphonon.numeric.stress.sigma_xy`` (eqmain:stress with the sign σ = −P); the
pair sums are checked against the slow real-space reference
(``tests/reference/realspace.py``) and finite differences.
"""

from __future__ import annotations

import functools
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from reference import kspace, realspace

from yieldphonon.errors import ParameterError
from yieldphonon.numeric.dem import DemResult, common, run_dem
from yieldphonon.numeric.dem.aqs import relax, run_aqs
from yieldphonon.numeric.kernels import load
from yieldphonon.numeric.stress import sigma_xy
from yieldphonon.numeric.yielding import gamma_c_lattice

H, N = 0.05, 6
H_WCA = load("wca").DEFAULT_H
POTENTIALS = [("hertz", H, kspace.pot_hertz), ("wca", H_WCA, kspace.pot_wca)]


@functools.lru_cache(maxsize=None)
def gamma_c(h=H, n=N, potential="hertz"):
    """Finite-size γc of the n × n lattice (numeric core)."""
    return gamma_c_lattice(h, n, n, potential=potential).gamma_c


@pytest.fixture(scope="module")
def aqs_run():
    return run_aqs(H, N, seed=0)


# --------------------------------------------------------- shared pair sums


def _perturbed(rng, h=H, gamma=0.05, amp=0.02):
    box = common.lattice_box(h, N, N, gamma)
    return common.lattice_positions(h, N, N, gamma) + amp * rng.standard_normal((N * N, 2)), box


@pytest.mark.parametrize("gamma", [0.0, 0.07, 0.111])
@pytest.mark.parametrize("potential, h, pot", POTENTIALS, ids=[p[0] for p in POTENTIALS])
def test_hessian_at_the_perfect_lattice_matches_realspace_reference(potential, h, pot, gamma):
    ref = realspace.hessian(N, N, gamma, h, pot())
    Hm = common.pair_hessian(common.lattice_positions(h, N, N, gamma), common.lattice_box(h, N, N, gamma), potential)
    np.testing.assert_allclose(Hm, ref, rtol=1e-12, atol=1e-12 * np.max(np.abs(ref)))


@pytest.mark.parametrize("potential, h", [(p, h) for p, h, _ in POTENTIALS], ids=[p[0] for p in POTENTIALS])
def test_gradient_and_hessian_match_finite_differences(rng, potential, h):
    pos, box = _perturbed(rng, h)
    e0 = common.pair_energy(pos, box, potential)
    g = common.pair_gradient(pos, box, potential)
    Hm = common.pair_hessian(pos, box, potential)
    eps = 1e-6
    for p, a in [(0, 0), (7, 1), (20, 0), (35, 1)]:
        d = np.zeros_like(pos)
        d[p, a] = eps
        fd = (common.pair_energy(pos + d, box, potential) - common.pair_energy(pos - d, box, potential)) / (2 * eps)
        assert fd == pytest.approx(g[p, a], rel=1e-7, abs=1e-12 * max(1.0, abs(e0)))
        fdh = (common.pair_gradient(pos + d, box, potential) - common.pair_gradient(pos - d, box, potential)).ravel()
        np.testing.assert_allclose(Hm[:, 2 * p + a], fdh / (2 * eps), rtol=1e-5, atol=1e-8 * np.max(np.abs(Hm)))
    assert np.isfinite(e0)
    np.testing.assert_allclose(g.sum(axis=0), 0.0, atol=1e-13 * np.max(np.abs(g)))  # Newton's third law


@pytest.mark.parametrize("potential, h", [(p, h) for p, h, _ in POTENTIALS], ids=[p[0] for p in POTENTIALS])
def test_virial_is_affine_energy_derivative(rng, potential, h):
    """A σ_xy = ∂E/∂γ at fixed fractional coordinates: checks sign and normalisation."""
    pos, box = _perturbed(rng, h)
    frac = np.linalg.solve(box.matrix, pos.T).T
    eps = 1e-6

    def energy_at(dg):
        b = common.Box(box.lx, box.ly, box.xy + dg * box.ly)
        return common.pair_energy(frac @ b.matrix.T, b, potential)

    dEdg = (energy_at(eps) - energy_at(-eps)) / (2 * eps)
    assert common.pair_sigma_xy(pos, box, potential) * box.area == pytest.approx(dEdg, rel=1e-7)


@pytest.mark.parametrize("potential, h", [(p, h) for p, h, _ in POTENTIALS], ids=[p[0] for p in POTENTIALS])
def test_pair_sum_stress_of_the_lattice_is_the_cores_sigma_xy(potential, h):
    g = np.array([0.0, 0.01, 0.05, 0.1, 0.111])
    s = sigma_xy(g, h, potential=potential)
    for gi, si in zip(g, s):
        box = common.lattice_box(h, N, N, gi)
        pos = common.lattice_positions(h, N, N, gi)
        assert common.pair_sigma_xy(pos, box, potential) == pytest.approx(si, rel=1e-12, abs=1e-15 * abs(s).max())
    assert s[1] > 0  # positive under positive shear


def test_lattice_positions_are_the_cores_shifted_and_wrapped():
    from yieldphonon.numeric.eigenmode import lattice_positions

    g = 0.07
    box = common.lattice_box(H, N, N, g)
    d = common.lattice_positions(H, N, N, g) - lattice_positions(N, N, g, H)
    frac = np.linalg.solve(box.matrix, (d - d[0]).T).T  # a common shift modulo the box
    np.testing.assert_allclose(frac, np.round(frac), atol=1e-12)
    assert np.all(np.linalg.solve(box.matrix, common.lattice_positions(H, N, N, g).T) >= 0)


def test_lattice_box_spans_the_papers_supercell():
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
    g = gamma_c() + 1e-3
    box = common.lattice_box(H, N, N, g)
    pos = common.lattice_positions(H, N, N, g)  # exact saddle: zero force
    assert np.max(np.abs(common.pair_gradient(pos, box))) < 1e-14
    new, info = relax(pos, box)
    assert info["restarts"] >= 1 and info["lam_min"] > -1e-10
    assert common.pair_energy(new, box) < common.pair_energy(pos, box) - 1e-6


# ------------------------------------------------------------------ AQS runs


def test_aqs_drop_at_finite_size_gamma_c(aqs_run):
    gc = gamma_c()
    assert aqs_run.engine == "aqs" and aqs_run.meta["potential"] == "hertz"
    assert abs(aqs_run.gamma_drop - gc) < 1e-7
    assert aqs_run.gamma_drop <= gc + 1e-9  # the last *stable* strain
    assert aqs_run.sigma_before_drop == pytest.approx(sigma_xy(aqs_run.gamma_drop, H), rel=1e-6)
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
    ref = sigma_xy(aqs_run.gamma[below], H)
    np.testing.assert_allclose(aqs_run.sigma_xy[below], ref, rtol=1e-6)
    assert abs(aqs_run.sigma_xy[0]) < 1e-12  # γ = 0: no shear stress


def test_aqs_energy_and_contacts_on_the_branch(aqs_run):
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
    gc = gamma_c()
    assert abs(a.gamma_drop - gc) < 1e-6 and abs(c.gamma_drop - gc) < 1e-6


def test_aqs_wca_default_spacing_drops_at_its_gamma_c():
    """Any core potential: WCA at its default spacing (h = None -> DEFAULT_H)."""
    gc = gamma_c(None, N, "wca")
    r = run_aqs(None, N, gc - 5e-3, gc + 2e-3, potential="wca")
    assert r.meta["h"] == H_WCA and r.meta["potential"] == "wca"
    assert abs(r.gamma_drop - gc) < 1e-7
    below = r.gamma <= r.gamma_drop
    np.testing.assert_allclose(r.sigma_xy[below], sigma_xy(r.gamma[below], potential="wca"), rtol=1e-6)
    assert np.all(r.contacts[below] == 3 * N * N)
    i = int(np.searchsorted(r.gamma, r.gamma_drop))
    assert r.sigma_xy[i + 1] < 0.9 * r.sigma_xy[i]


def test_run_dem_aqs_and_summary():
    r = run_dem("aqs", H, N, gamma_start=0.11, gamma_end=0.113)
    s = r.summary()
    assert set(s) == {"engine", "gamma_drop", "sigma_before_drop", "steps", "seconds"}
    assert s["engine"] == "aqs" and s["steps"] == r.steps > 0
    assert abs(s["gamma_drop"] - gamma_c()) < 1e-7


@pytest.mark.parametrize(
    "args, kwargs, name",
    [
        (("fem", H, N), {}, "--engine"),
        (("aqs", 1.5, N), {}, "--h"),
        (("aqs", None, N), {}, "--h"),  # Hertz has no default spacing
        (("aqs", -0.2, N), {"potential": "wca"}, "--h"),  # a = 1.2 beyond the WCA cutoff
        (("aqs", H, N), {"potential": "lj"}, "--potential"),
        (("lammps", H, N), {"potential": "wca"}, "--potential"),  # checked before loading LAMMPS
        (("aqs", H, 2), {}, "--N"),
        (("aqs", H, 6.5), {}, "--N"),
        (("aqs", H, N, 0.1, 0.05), {}, "--gamma-end"),
        (("aqs", H, N, float("nan")), {}, "--gamma-start"),
        (("aqs", H, N, None, None, 1e-8), {}, "--rate"),
        (("lammps", H, N, None, None, -1.0), {}, "--rate"),
    ],
)
def test_run_dem_bad_input(args, kwargs, name):
    with pytest.raises(ParameterError) as exc:
        run_dem(*args, **kwargs)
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
    s_mid = np.ones(11)  # a sample caught mid-event: the fall starts after sample 5
    s_mid[6] = 0.98
    s_mid[7:] = 0.5
    r3 = DemResult(g, s_mid, np.zeros(11), np.zeros(11, int), "lammps")
    assert r3.gamma_drop == g[5]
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
