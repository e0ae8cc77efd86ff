"""DEM for crystals with a basis (issue 21, item 5): the box, AQS against the relaxed path, the drop, LAMMPS.

References, each independent of the DEM code: the relaxed path of numeric/basis (Newton on the internal
shifts of the bond set, tests/numeric/basis checks it against a real-space supercell); the periodic
crystal's Hessian instability computed here from numeric/basis's dynamical matrix at the box's commensurate
wave vectors (enumerated here by brute force), cross-checked against the full real-space Hessian of
tests/reference/basis_supercell.py; for LAMMPS, the AQS/relaxed stress. Minimiser tolerance: the AQS engine's
``gtol = 1e-13`` on the gradient norm (units kappa d^alpha) plus its Newton polish (a basis), the relaxed
path's Newton to its rounding floor.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from reference import basis_supercell as ref

from yieldphonon.dem import build_cell, run_dem
from yieldphonon.dem.aqs import relax
from yieldphonon.dem.basis_cell import BasisCell
from yieldphonon.model.basis_model import BasisModel
from yieldphonon.numeric.basis import dynamical_matrix, relaxed_path, relaxed_state

H = 0.05
HCP = BasisModel("hcp", "hertz", h=H)  # x = a_1 = [2-1-10], y = [01-10], z = c: basal shear along a close-packed row
HCP_BASAL_C = BasisModel("hcp", "hertz", h=H, orientation="x=[2-1-10],y=[0001]")
TRI_AB = BasisModel("triangular-ab", "hertz", h=H)  # two species: radii 1/2 and 1/sqrt3 - 1/2
HCP_CELLS = (2, 1, 2)  # 2 x 1 x 2 orthohexagonal cells: 16 particles
TRI_CELLS = (3, 3)


# ------------------------------------------------------------------ independent reference: the box's gamma_c
def _k_set(S, P):
    """Wave vectors k (rows, lab, 2 pi included) with k . (S P)_i in 2 pi Z, one per class modulo the primitive
    reciprocal lattice: brute force over integer n in a box, deduplicated by the fractions S^-1 n mod 1."""
    S = np.asarray(S, dtype=float)
    reach = int(np.abs(S).sum(axis=0).max()) + 1
    seen = {}
    for n in itertools.product(range(-reach, reach + 1), repeat=S.shape[0]):
        f = np.linalg.solve(S, np.array(n, dtype=float))
        f = f - np.floor(f + 1e-9)
        seen.setdefault(tuple(np.round(f, 9)), f)
    F = np.array(list(seen.values()))
    assert len(F) == round(abs(np.linalg.det(S)))
    return 2 * np.pi * F @ np.linalg.inv(P).T


def _lam_min(model, S, gamma):
    """Lowest omega^2 of the relaxed crystal over the box's k-set, the d translations at k = 0 excluded."""
    st = relaxed_state(model, gamma)
    ks = _k_set(S, model.primitive_vectors(gamma))
    vals = []
    for k in ks:
        w = np.linalg.eigvalsh(dynamical_matrix(st, k))
        vals.append(w[model.dim:] if np.allclose(k, 0) else w)
    return float(np.min(np.concatenate(vals)))


def _gamma_c_reference(model, S, lo, hi, tol=1e-11):
    """Bisection of the sign change of :func:`_lam_min` in [lo, hi] (stable at lo, unstable at hi: asserted)."""
    assert _lam_min(model, S, lo) > 0 > _lam_min(model, S, hi)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _lam_min(model, S, mid) > 0 else (lo, mid)
    return lo, hi


# ------------------------------------------------------------------ the box
def test_hcp_orthohexagonal_cell():
    c = build_cell(HCP, 1)
    assert isinstance(c, BasisCell) and c.kind == "orthogonal"
    assert c.n_cells == 2 and c.particles == 4  # the orthohexagonal cell: two primitive cells, four particles
    a = (1 - H)
    np.testing.assert_allclose(c.box(0.0), np.diag([a, math.sqrt(3) * a, math.sqrt(8 / 3) * a]), atol=1e-15)
    c2 = build_cell(HCP_BASAL_C, 1)
    np.testing.assert_allclose(c2.box(0.0), np.diag([a, math.sqrt(8 / 3) * a, math.sqrt(3) * a]), atol=1e-15)
    assert c.lammps_compatible and c2.lammps_compatible
    big = build_cell(HCP, HCP_CELLS)
    assert big.particles == 16 and np.bincount(big.site_index).tolist() == [8, 8]
    assert big.lammps_types() == [(1.0, 1.0), (1.0, 1.0)]
    with pytest.raises(Exception, match="max_particles"):
        build_cell(HCP, (4, 4, 4), max_particles=100)


def test_positions_are_the_relaxed_crystal_and_the_shift_reads_back():
    for model, cells, g in ((HCP, HCP_CELLS, 0.07), (TRI_AB, TRI_CELLS, 0.07)):
        c = build_cell(model, cells)
        x = c.positions(g)
        p = relaxed_path(model, [g])
        s, spread = c.read_shifts(x, g)
        np.testing.assert_allclose(s, p.s[0], atol=1e-15)
        assert spread < 1e-14
        assert np.max(np.abs(p.s[0])) > 1e-3  # the basis really relaxes here
        ps = c.pair_system(c.box(g))
        assert np.max(np.abs(ps.gradient(x))) < 1e-14  # an equilibrium of the box
        assert ps.energy(x) / c.n_cells == pytest.approx(p.energy[0], rel=1e-13)
        np.testing.assert_allclose(ps.stress(x), p.stress[0], rtol=1e-12, atol=1e-16)
        xa = c.positions(g, relaxed=False)
        assert np.max(np.abs(ps.gradient(xa))) > 1e-4  # the affine crystal is not (species pair laws matter)


# ------------------------------------------------------------------ AQS
@pytest.mark.parametrize("model,cells,gammas", [(HCP, HCP_CELLS, (0.03, 0.08, 0.112)),
                                                (TRI_AB, TRI_CELLS, (0.04, 0.11))])
def test_engine_minimisation_finds_the_internal_shift(model, cells, gammas):
    """From the affinely sheared crystal (s = 0) plus seeded noise, the engine's minimiser (trust-exact to
    gtol 1e-13, then the Newton polish to the gradient's rounding floor, as run_aqs does for a basis) lands on
    the relaxed path: s(gamma) read from the particle positions, energy and stress per cell (measured to
    ~1e-15)."""
    c = build_cell(model, cells)
    p = relaxed_path(model, list(gammas))
    for i, g in enumerate(gammas):
        ps = c.pair_system(c.box(g))
        x, info = relax(ps, c.positions(g, noise=1e-3, seed=7 + i, relaxed=False), polish=True)
        assert info["lam_min"] > 0
        s, spread = c.read_shifts(x, g)
        assert spread < 1e-12  # every primitive cell alike
        np.testing.assert_allclose(s, p.s[i], rtol=0, atol=1e-10 * np.max(np.abs(p.s[i])))
        assert ps.energy(x) / c.n_cells == pytest.approx(p.energy[i], rel=1e-12)
        assert ps.stress(x)[0, 1] == pytest.approx(p.stress[i, 0, 1], rel=1e-10)


def test_aqs_curve_is_the_relaxed_path_and_drops_at_the_box_hessian_gamma_c():
    dgamma = 5e-3
    r = run_dem(HCP, "aqs", cells=HCP_CELLS, gamma_end=0.125, dgamma=dgamma)
    lo, hi = _gamma_c_reference(HCP, build_cell(HCP, HCP_CELLS).basis, 0.11, 0.115)
    assert lo - dgamma < r.gamma_drop <= hi  # the drop brackets the reference within the strain step
    assert abs(r.gamma_drop - lo) < 1e-8  # and, bisected, far better
    assert r.gamma_c_hessian["gamma_c"] == pytest.approx(lo, abs=1e-9)
    s_drop = np.array(r.meta["shift_before_drop"])  # read from the AQS particle positions at gamma_drop
    s_ref = relaxed_state(HCP, r.gamma_drop).s
    assert np.max(np.abs(s_ref)) > 0.03
    np.testing.assert_allclose(s_drop, s_ref, rtol=0, atol=1e-10 * np.max(np.abs(s_ref)))
    before = r.gamma <= r.gamma_drop
    p = relaxed_path(HCP, r.gamma[before])
    n_cells = r.particles // 2
    np.testing.assert_allclose(r.sigma_xy[before][1:], p.stress[1:, 0, 1], rtol=1e-10)
    np.testing.assert_allclose(r.energy[before][1:] / n_cells, p.energy[1:], rtol=1e-10)
    after = r.gamma > r.gamma_drop
    # past gamma_c the box leaves the periodic branch for a lower one (a bifurcation in this small box: the
    # stress falls by 4e-4 at the departure and stays 1% under the periodic crystal's, whose state continues as a
    # saddle on the relaxed path)
    p_after = relaxed_path(HCP, r.gamma[after])
    assert np.all(r.sigma_xy[after] < (1 - 2e-4) * p_after.stress[:, 0, 1])
    assert r.sigma_xy[after][0] < r.sigma_before_drop


def test_triangular_ab_drop_two_species():
    r = run_dem(TRI_AB, "aqs", cells=TRI_CELLS, gamma_end=0.12, dgamma=1e-2)
    lo, hi = _gamma_c_reference(TRI_AB, build_cell(TRI_AB, TRI_CELLS).basis, 0.11, 0.115)
    assert lo - 1e-2 < r.gamma_drop <= hi
    assert abs(r.gamma_drop - lo) < 1e-8
    before, after = r.gamma <= r.gamma_drop, r.gamma > r.gamma_drop
    np.testing.assert_allclose(r.sigma_xy[before][1:], relaxed_path(TRI_AB, r.gamma[before][1:]).stress[:, 0, 1],
                               rtol=1e-10)
    assert np.all(r.sigma_xy[after] < (1 - 1e-3) * relaxed_path(TRI_AB, r.gamma[after]).stress[:, 0, 1])


@pytest.mark.slow
def test_aqs_real_drop_in_a_6x6_two_species_box():
    """triangular-ab 6 x 6: past gamma_c the stress falls from +0.0118 to about -0.009 (a slip event), at the
    reference gamma_c (AQS, about 80 s)."""
    cells = (6, 6)
    gc, hi = _gamma_c_reference(TRI_AB, build_cell(TRI_AB, cells).basis, 0.11, 0.115)
    r = run_dem(TRI_AB, "aqs", cells=cells, gamma_end=0.12, dgamma=1e-2)
    assert gc - 1e-2 < r.gamma_drop <= hi and abs(r.gamma_drop - gc) < 1e-8
    assert r.sigma_xy[r.gamma > r.gamma_drop][0] < -0.5 * r.sigma_before_drop


def test_k_set_reference_equals_the_real_space_hessian():
    """The reference k-set and dynamical matrix give the real-space supercell Hessian's lowest non-trivial
    eigenvalue (tests/reference/basis_supercell.py: brute-force pairs, Hertz written out there)."""
    g = 0.1
    c = build_cell(HCP, HCP_CELLS)
    x = c.positions(g)
    n = c.particles
    sc = ref.Supercell(x0=x, box=c.box(g), radius=np.full(n, 0.5), mass=np.ones(n), site=c.site_index,
                       cell=c.sites)
    w = np.linalg.eigvalsh(ref.hessian(sc, x))
    assert np.all(np.abs(w[:3]) < 1e-12)
    assert w[3] == pytest.approx(_lam_min(HCP, c.basis, g), rel=1e-9)


# ------------------------------------------------------------------ LAMMPS
@pytest.mark.lammps
@pytest.mark.parametrize("model,cells", [(HCP, HCP_CELLS), (TRI_AB, TRI_CELLS)])
def test_lammps_stress_equals_the_relaxed_path(model, cells):
    """At rate 1e-7 from the relaxed crystal at gamma_start, LAMMPS's -pxy is the relaxed path's sigma_xy to
    the rate's viscous part (measured 8e-7 relative; the Bravais tests allow 1e-5 for fcc): per-type diameter,
    mass and pair stiffness k_n sqrt(d / 4 R_eff)."""
    pytest.importorskip("lammps")
    r = run_dem(model, "lammps", cells=cells, gamma_start=0.05, gamma_end=0.0502, rate=1e-7, sample_dgamma=2e-5)
    p = relaxed_path(model, r.gamma)
    np.testing.assert_allclose(r.sigma_xy[1:], p.stress[1:, 0, 1], rtol=1e-5)
    np.testing.assert_allclose(r.sigma_xy[0], p.stress[0, 0, 1], rtol=1e-5)


@pytest.mark.lammps
def test_lammps_drops_after_the_box_hessian_gamma_c_two_species():
    """triangular-ab 6 x 6 (72 particles, radii 1/2 and 1/sqrt3 - 1/2), rate 1e-7 from just below yield: the
    stress follows the relaxed path, then drops (to a negative stress, as AQS) just after the reference gamma_c
    (measured lag 9e-5, the rate's, as for the Bravais crystals)."""
    pytest.importorskip("lammps")
    cells = (6, 6)
    gc, _ = _gamma_c_reference(TRI_AB, build_cell(TRI_AB, cells).basis, 0.11, 0.115)
    r = run_dem(TRI_AB, "lammps", cells=cells, gamma_start=gc - 2e-4, gamma_end=gc + 2e-3, rate=1e-7,
                sample_dgamma=1e-5, stop_after_drop=2e-4)
    assert r.particles == 72 and r.gamma_c == pytest.approx(gc, abs=1e-9)
    assert gc < r.gamma_drop < gc + 5e-4
    below = r.gamma <= gc
    np.testing.assert_allclose(r.sigma_xy[below], relaxed_path(TRI_AB, r.gamma[below]).stress[:, 0, 1], rtol=1e-5)
    i = int(np.searchsorted(r.gamma, r.gamma_drop))
    assert r.sigma_xy[i + 1:].min() < 0.0 < r.sigma_xy[i]


@pytest.mark.lammps
def test_write_input_has_one_type_per_site(tmp_path):
    pytest.importorskip("lammps")
    from yieldphonon.dem.deck import write_deck

    d = write_deck(TRI_AB, tmp_path / "deck", cells=TRI_CELLS, gamma_start=0.05, gamma_end=0.0502, rate=1e-7,
                   sample_dgamma=2e-5)
    with open(d.data) as fh:
        text = fh.read()
    assert "2 atom types" in text
    rows = [ln.split() for ln in text.split("Atoms # sphere")[1].strip().splitlines()]
    assert len(rows) == 18 and {r[1] for r in rows} == {"1", "2"}
    small = [r for r in rows if r[1] == "2"]
    assert float(small[0][2]) == pytest.approx(2 / math.sqrt(3) - 1, rel=1e-15)  # the small disc's diameter
    rho = float(small[0][3])
    assert rho * math.pi * float(small[0][2]) ** 3 / 6 == pytest.approx((2 / math.sqrt(3) - 1) ** 2, rel=1e-14)
    with open(d.input) as fh:
        deck = fh.read()
    assert "pair_coeff 1 2 hertz" in deck and "set type 2 diameter" in deck


@pytest.mark.lammps
def test_lammps_two_ranks_equals_one():
    pytest.importorskip("lammps")
    kw = {"cells": HCP_CELLS, "gamma_start": 0.05, "gamma_end": 0.0501, "rate": 1e-7, "sample_dgamma": 2e-5}
    a = run_dem(HCP, "lammps", **kw)
    b = run_dem(HCP, "lammps", np=2, **kw)
    np.testing.assert_allclose(b.sigma_xy, a.sigma_xy, rtol=1e-12)


def test_one_site_basis_is_the_bravais_box():
    """A Bravais lattice as a 1-site BasisModel: the same box, the same AQS curve and the same box Hessian gamma_c
    as the Bravais code (lattice_yield of the same S)."""
    from yieldphonon.dem.basis_cell import supercell_yield
    from yieldphonon.model import Model
    from yieldphonon.numeric.lattice import lattice_yield

    mb, m1 = Model("triangular", "hertz", h=H), BasisModel("triangular", "hertz", h=H)
    cb, c1 = build_cell(mb, (4, 4)), build_cell(m1, (4, 4))
    np.testing.assert_array_equal(cb.basis, c1.basis)
    np.testing.assert_allclose(c1.positions(0.01), cb.positions(0.01), atol=1e-14)
    a = run_dem(mb, "aqs", cells=(4, 4), gamma_end=0.03, dgamma=1e-2)
    b = run_dem(m1, "aqs", cells=(4, 4), gamma_end=0.03, dgamma=1e-2)
    np.testing.assert_allclose(b.sigma_xy, a.sigma_xy, rtol=1e-12, atol=1e-17)
    gc = lattice_yield(mb, cb.supercell).gamma_c
    assert supercell_yield(c1)["gamma_c"] == pytest.approx(gc, abs=1e-9)


def test_species_pair_laws_and_contact_restriction():
    """Per-pair contact diameters and the ``contacts`` restriction: a 2-species basis whose small discs would
    touch each other (d_11 = 0.98 > a = 0.95) gives the relaxed path's energy, stress and equilibrium with and
    without the small-small contacts, and the two differ; LAMMPS refuses the restricted one."""
    from yieldphonon.errors import ParameterError
    from yieldphonon.model.basis import BasisLattice

    def lattice(contacts):
        return BasisLattice.build("triangular", [[0, 0], ["1/3", "1/3"]], species=[0, 1], radii=["1/2", "49/100"],
                                  masses=["1", "1/2"], contacts=contacts, name="test-ab")

    energies = []
    for contacts in (None, [(0, 0), (0, 1)]):
        model = BasisModel(lattice(contacts), "hertz", h=H)
        c = build_cell(model, (3, 3))
        g = 0.02
        p = relaxed_path(model, [g])
        x = c.positions(g)
        ps = c.pair_system(c.box(g))
        assert np.max(np.abs(ps.gradient(x))) < 1e-13
        assert ps.energy(x) / c.n_cells == pytest.approx(p.energy[0], rel=1e-13)
        np.testing.assert_allclose(ps.stress(x), p.stress[0], rtol=1e-12, atol=1e-15)
        energies.append(p.energy[0])
        if contacts is not None:
            with pytest.raises(ParameterError, match="restricts which species touch"):
                c.lammps_types()
    assert abs(energies[0] - energies[1]) > 1e-4 * energies[0]


def test_lammps_restarts_are_refused_for_a_basis(tmp_path):
    from yieldphonon.errors import ParameterError

    with pytest.raises(ParameterError, match="restart"):
        run_dem(HCP, "lammps", cells=HCP_CELLS, gamma_start=0.05, gamma_end=0.0501, rate=1e-7,
                restart_dir=tmp_path / "r")


@pytest.mark.parametrize("potential", ["hooke", "lj:2.5"])
def test_other_potentials_shift_the_cutoff_per_pair(potential):
    """Non-Hertz pair laws (Hooke; lj:2.5, whose cutoff reaches past half the 4 x 4 box): the box at the
    relaxed crystal is an equilibrium with the relaxed path's energy and stress per cell."""
    model = BasisModel("triangular-ab", potential, h=H) if potential == "hooke" else BasisModel("triangular-ab",
                                                                                                 potential)
    c = build_cell(model, (4, 4))
    g = 0.03
    p = relaxed_path(model, [g])
    x = c.positions(g)
    ps = c.pair_system(c.box(g))
    scale = np.max(np.abs(p.stress[0]))
    assert np.max(np.abs(ps.gradient(x))) < 1e-11 * max(1.0, scale)
    assert ps.energy(x) / c.n_cells == pytest.approx(p.energy[0], rel=1e-12)
    np.testing.assert_allclose(ps.stress(x), p.stress[0], rtol=1e-12, atol=1e-14 * scale)


def test_the_cli_runs_a_basis_crystal_and_refuses_what_it_does_not_do(tmp_path, capsys):
    import json

    from yieldphonon.cli import main

    code = main(["dem", "--lattice", "triangular-ab", "--h", "0.05", "--N", "3", "--engine", "aqs", "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    s = json.loads(out)
    assert abs(s["gamma_drop"] - s["gamma_c_hessian"]) < 1e-8  # the drop at the box's relaxed Hessian gamma_c
    code = main(["dem", "--lattice", "hcp", "--h", "0.05", "--cells", "2,1,2", "--engine", "lammps",
                 "--write-input", str(tmp_path / "deck")])
    capsys.readouterr()
    assert code == 0 and "2 atom types" in (tmp_path / "deck" / "data.lmp").read_text()
    code = main(["dem", "--lattice", "hcp", "--h", "0.05", "--engine", "lammps", "--dump-near-drop",
                 str(tmp_path / "nd")])
    out, err = capsys.readouterr()
    assert code == 2 and "--dump-near-drop" in err and len(err.strip().splitlines()) == 1
