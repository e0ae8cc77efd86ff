"""The DEM box of a model and its pair sums (yieldphonon.dem.cell, yieldphonon.dem.pairs).

References are independent of the DEM code: the k-set spectrum of
``yieldphonon.numeric.lattice.lattice_spectrum`` for the same supercell S,
the Cauchy stress ``yieldphonon.numeric.elastic.stress`` (eqmain:stress,
sigma = -P), the slow brute-force references of ``tests/reference/crystal.py``
(real-space Hessian, stress, neighbour sums) and finite differences.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from reference import crystal

from yieldphonon.dem.boxes import build_cell
from yieldphonon.dem.cell import orthogonal_supercell
from yieldphonon.dem.pairs import PairSystem, find_pairs
from yieldphonon.errors import ParameterError
from yieldphonon.model import Model
from yieldphonon.numeric.elastic import stress
from yieldphonon.numeric.lattice import lattice_spectrum

H = 0.05
PAPER = Model("triangular", "hertz", h=H)
FCC = Model("fcc", "hertz", h=H, orientation="x=[1-10],y=[111]")
CASES = [  # (model, cells, gamma)
    (PAPER, None, 0.08),
    (Model("triangular", "wca"), (6, 6), 0.05),
    (Model("triangular", "lj:5/2"), (4, 4), 0.03),  # cutoff beyond the third shell, box < 2 r_c
    (FCC, (2, 1, 1), 0.1),  # edge 1.9 d: several images of one neighbour
    (Model("fcc", "hertz", h=H), (2, 2, 2), 0.05),
    (Model("triangular", "hertz", h=H, orientation=17), None, 0.05),  # triclinic fallback
]
IDS = ["paper", "wca", "lj2.5", "fcc111", "fcc-cube", "tri17deg"]


# ------------------------------------------------------------------ the box


def test_paper_box_is_six_by_six_with_the_tilt_towards_zero():
    c = build_cell(PAPER)
    a = 1 - H
    assert c.kind == "paper" and c.particles == 36 and c.lammps_compatible
    assert c.supercell.tolist() == [[6, 0], [0, 6]]
    assert c.basis.tolist() == [[6, 0], [-6, 6]]  # same superlattice, tilt -3a
    b = c.lammps_box(0.0)
    assert b["lx"] == pytest.approx(6 * a) and b["ly"] == pytest.approx(6 * a * math.sqrt(3) / 2)
    assert b["xy"] == pytest.approx(-3 * a)
    assert build_cell(PAPER.with_(sense="negative")).lammps_box(0.0)["xy"] == pytest.approx(3 * a)
    # the tilt grows by gamma l_y: simple shear x -> x + gamma y
    assert c.lammps_box(0.1)["xy"] - b["xy"] == pytest.approx(0.1 * b["ly"], rel=1e-14)


def test_fcc_orthogonal_supercell_along_the_lab_axes():
    S = orthogonal_supercell(FCC)
    assert S.tolist() == [[-1, 1, 0], [1, 1, 1], [1, 1, -2]] and round(np.linalg.det(S)) == 6
    c = build_cell(FCC, (4, 2, 2))
    assert c.kind == "orthogonal" and c.particles == 96 and c.lammps_compatible
    H0 = c.box(0.0)
    np.testing.assert_array_equal(H0, np.diag(np.diag(H0)))  # an orthogonal box, exactly
    a = 1 - H
    np.testing.assert_allclose(np.diag(H0), [4 * a, 2 * a * math.sqrt(6), 2 * a * math.sqrt(3)], rtol=1e-14)
    np.testing.assert_array_equal(c.supercell, np.diag([4, 2, 2]) @ S)
    # default: every edge at least 4 d
    d = build_cell(FCC)
    assert np.all(np.diag(d.box(0.0)) >= 4.0) and d.repeats == (5, 2, 3)


def test_cube_orientation_gives_the_conventional_cell():
    c = build_cell(Model("fcc", "hertz", h=H), 3)
    assert c.kind == "orthogonal" and round(np.linalg.det(c.unit)) == 4 and c.particles == 108


def test_general_orientation_falls_back_to_primitive_cells():
    c = build_cell(Model("triangular", "hertz", h=H, orientation=17))
    assert c.kind == "triclinic" and c.particles == 36 and not c.lammps_compatible


def test_given_supercell_matrix_and_bad_ones():
    c = build_cell(PAPER, [[4, 0], [2, 4]])
    assert c.kind == "given" and c.particles == 16
    for bad in ([[1, 0], [2, 0]], [[0, 1], [1, 0]], [[1, 2], [3]], "6", [[[1]]], 0, (6, 0), 2.5, [6, 6, 6]):
        with pytest.raises(ParameterError) as exc:
            build_cell(PAPER, bad)
        assert exc.value.name == "cells"
    with pytest.raises(ParameterError, match="exceeds"):
        build_cell(PAPER, 10**5)


@pytest.mark.parametrize("model, cells, gamma", CASES, ids=IDS)
def test_box_hessian_spectrum_is_the_k_set_spectrum_of_the_same_supercell(model, cells, gamma):
    """The box is the periodic crystal lattice_yield(model, S) sees: same modes, k = 0 as zeros."""
    c = build_cell(model, cells)
    ps = PairSystem(model, c.box(gamma))
    w = np.linalg.eigvalsh(ps.hessian(c.positions(gamma)).toarray())
    ref = np.sort(np.concatenate([lattice_spectrum(model, c.supercell, gamma).ravel(), np.zeros(model.dim)]))
    np.testing.assert_allclose(w, ref, atol=1e-13 * w.max())


@pytest.mark.parametrize("model, cells, gamma", CASES, ids=IDS)
def test_perfect_crystal_stress_is_eqmain_stress_and_forces_vanish(model, cells, gamma):
    c = build_cell(model, cells)
    ps = PairSystem(model, c.box(gamma))
    pos = c.positions(gamma)
    ref = stress(model, gamma)
    np.testing.assert_allclose(ps.stress(pos), ref, rtol=0, atol=1e-13 * np.abs(ref).max())
    assert np.abs(ps.gradient(pos)).max() < 1e-13 * max(1.0, np.abs(ref).max())
    assert ps.contacts(pos) == c.particles * len(model.bonds) or model.potential.name.startswith("lj")


@pytest.mark.parametrize("model, lattice, cells, Q", [
    (PAPER, "triangular", (6, 6), None),
    (Model("fcc", "hertz", h=H), "fcc", (3, 3, 3), None),
    (FCC, "fcc", (2, 2, 2), crystal.rotation(((1, -1, 0), (1, 1, 1)))),
], ids=["paper", "fcc-cube", "fcc111"])
def test_box_against_the_brute_force_reference(model, lattice, cells, Q):
    """Hessian spectrum, stress, energy and contacts of N primitive cells (S = diag N) vs tests/reference/crystal.py."""
    pot = crystal.POTS["hertz"]
    for g in (0.0, 0.07, 0.111):
        c = build_cell(model, np.diag(cells))
        ps = PairSystem(model, c.box(g))
        pos = c.positions(g)
        P = crystal.primitive_lab(lattice, 1 - H, g, Q)
        w = np.linalg.eigvalsh(ps.hessian(pos).toarray())
        np.testing.assert_allclose(w, np.linalg.eigvalsh(crystal.realspace_hessian(P, cells, pot)), atol=1e-13)
        np.testing.assert_allclose(ps.stress(pos), crystal.stress(P, pot), atol=1e-15)
        R = crystal.neighbours(P, pot.rc)
        n = c.particles
        assert ps.energy(pos) == pytest.approx(0.5 * n * pot.phi(np.linalg.norm(R, axis=1)).sum(), rel=1e-13)
        assert ps.contacts(pos) == n * len(R) // 2
    assert stress(model, 0.07)[0, 1] > 0  # positive under positive shear


@pytest.mark.parametrize("model, cells", [(PAPER, None), (Model("triangular", "lj:5/2"), (4, 4)), (FCC, (2, 1, 1))],
                         ids=["hertz2d", "lj2.5", "fcc"])
def test_gradient_hessian_and_virial_against_finite_differences(rng, model, cells):
    c = build_cell(model, cells)
    H0 = c.box(0.06)
    ps = PairSystem(model, H0)
    pos = c.positions(0.06) + 0.01 * rng.standard_normal((c.particles, model.dim))
    e0, g = ps.energy_gradient(pos)
    Hm = ps.hessian(pos).toarray()
    eps = 1e-6
    for p, a in [(0, 0), (3, 1), (c.particles - 1, model.dim - 1)]:
        d = np.zeros_like(pos)
        d[p, a] = eps
        fd = (ps.energy(pos + d) - ps.energy(pos - d)) / (2 * eps)
        assert fd == pytest.approx(g[p, a], rel=1e-6, abs=1e-9 * np.abs(g).max())
        col = (ps.gradient(pos + d) - ps.gradient(pos - d)).ravel() / (2 * eps)
        np.testing.assert_allclose(Hm[:, model.dim * p + a], col, atol=1e-6 * np.abs(Hm).max())
    np.testing.assert_allclose(g.sum(axis=0), 0.0, atol=1e-12 * np.abs(g).max())  # Newton's third law
    np.testing.assert_allclose(Hm, Hm.T, atol=1e-14 * np.abs(Hm).max())
    # virial: V sigma_xy = dE/dgamma at fixed fractional coordinates (sign and normalisation)
    frac = np.linalg.solve(H0.T, pos.T).T

    def energy_at(dg):
        Hg = H0 @ model.loading.F(dg).T
        return PairSystem(model, Hg).energy(frac @ Hg)

    dEdg = (energy_at(eps) - energy_at(-eps)) / (2 * eps)
    assert ps.stress(pos)[0, 1] * ps.volume == pytest.approx(dEdg, rel=1e-6)


def test_pairs_of_a_tiny_box_include_self_images():
    c = build_cell(FCC, (1, 1, 1))  # 6 particles, edge 0.95 d along x
    i, j, img = find_pairs(c.positions(0.0), c.box(0.0), 1.0 + 1e-9)
    assert np.count_nonzero(i == j) == 6  # each particle touches its own image along +-x once
    assert i.size == 6 * 6  # 12 neighbours per particle, each pair once
    ps = PairSystem(FCC, c.box(0.0))
    assert ps.contacts(c.positions(0.0)) == 36


def test_verlet_list_is_rebuilt_only_when_needed(rng):
    c = build_cell(PAPER)
    ps = PairSystem(PAPER, c.box(0.0))
    pos = c.positions(0.0)
    ps.energy(pos)
    ps.energy(pos + 0.01)
    assert ps.rebuilds == 1
    moved = pos + 0.2 * rng.standard_normal(pos.shape)
    e = ps.energy(moved)
    assert ps.rebuilds == 2
    assert e == pytest.approx(PairSystem(PAPER, c.box(0.0)).energy(moved), rel=1e-14)
