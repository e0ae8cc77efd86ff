"""``eigenmode`` and ``dispersion mode`` of crystals with a basis (hcp, square-ab), against a real-space reference.

Reference (tests/reference/basis_supercell.py, nothing of the package): the periodic supercell's box, radii and
masses written out there, its brute-force pair Hessian at the mode's particle positions; the mode's field must be
an eigenvector of the mass-weighted Hessian, H_mw (sqrt(m) u) = omega^2 (sqrt(m) u), at a commensurate k. The
positions themselves are checked as the supercell's equilibrium (reference forces ~ 0) on its lattice.
"""

import contextlib
import io
import math

import numpy as np
import pytest

pytest.importorskip("scipy")

from reference import basis_lattice_sum as lattice_sum
from reference import basis_supercell as ref

import yieldphonon as yp
from yieldphonon.errors import ParameterError
from yieldphonon.model import BasisModel
from yieldphonon.numeric.eigenmode import eigenmode

HCP_CELL, HCP_SITES = lattice_sum.HCP_CELL, lattice_sum.HCP_SITES
BASAL = "x=[2-1-10],y=[0001]"
HCP = ("--lattice", "hcp", "--h", "0.05", "--orientation", BASAL)


@pytest.fixture(autouse=True)
def _cache(tmp_path, monkeypatch):
    monkeypatch.setenv("YIELDPHONON_CACHE", str(tmp_path / "cache"))


def _hcp():
    m = BasisModel("hcp", "hertz", h=0.05, orientation=BASAL)
    return m, (HCP_CELL, HCP_SITES, [0.5, 0.5], [1.0, 1.0], 0.95, lattice_sum.hex_frame((2, -1, -1, 0), (0, 0, 0, 1)))


def _square_ab():
    rs = (math.sqrt(2) - 1) / 2
    m = BasisModel("square-ab", "hertz", h=0.05)
    return m, (np.eye(2), [(0, 0), (0.5, 0.5)], [0.5, rs], [1.0, (2 * rs) ** 2], 0.95, np.eye(2))


def _reference(spec, gamma, reps, mode):
    """The reference supercell (box, radii, masses written out) with the mode's particles, checked on its lattice."""
    cell, sites, radii, masses, a, Q = spec
    sc = ref.build(cell, sites, radii, masses, a, Q, gamma, reps)
    site = np.asarray(mode.site)
    assert len(site) == sc.n and np.array_equal(np.bincount(site), np.bincount(sc.site))
    # every particle of site 0 is a lattice site of the reference supercell (site 0 carries no shift)
    inv = np.linalg.inv(sc.box)
    x0 = sc.x0[sc.site == 0]
    for x in mode.positions[site == 0]:
        f = (x0 - x) @ inv
        assert np.min(np.max(np.abs(f - np.round(f)), axis=1)) < 1e-12
    sup = ref.Supercell(x0=np.asarray(mode.positions, float), box=sc.box, radius=np.asarray(radii)[site],
                        mass=np.asarray(masses, float)[site], site=site, cell=np.zeros((sc.n, sc.dim)))
    g = ref.gradient(sup, sup.x0)
    assert np.max(np.abs(g)) < 1e-13  # the mode's positions are the relaxed supercell (forces ~ 0)
    return sup


def _residual(sup, u, omega2):
    """||H_mw v - omega^2 v|| / (||H_mw|| ||v||) and / (omega^2 ||v||), v = sqrt(m) u, H from the reference."""
    H = ref.hessian(sup, sup.x0)
    w = 1 / np.sqrt(np.repeat(sup.mass, sup.dim))
    Hmw = H * w[:, None] * w[None, :]
    v = (np.sqrt(sup.mass)[:, None] * u).ravel()
    r = np.linalg.norm(Hmw @ v - omega2 * v)
    return r / (np.linalg.norm(Hmw, 2) * np.linalg.norm(v)), r / (abs(omega2) * np.linalg.norm(v))


CASES = [  # (builder, gamma, cells, k as integers of the supercell's reciprocal vectors, branches)
    (_hcp, 0.05, 2, (1, 0, 1), (0, 4)),
    (_hcp, 0.05, (2, 2, 2), (1, 1, 0), (2, 5)),
    (_square_ab, 0.05, 4, (1, 2), (0, 3)),
]


@pytest.mark.parametrize("build, gamma, cells, n, branches", CASES)
def test_the_field_is_an_eigenvector_of_the_real_space_supercell(build, gamma, cells, n, branches):
    model, spec = build()
    reps = (cells,) * model.dim if np.ndim(cells) == 0 else tuple(cells)
    sc = ref.build(*spec, gamma, reps)
    k = np.array(n) @ (2 * np.pi * np.linalg.inv(sc.box).T)  # commensurate with the reference box
    sup = None
    for b in branches:
        mode = eigenmode(model, cells, k, gamma=gamma, branch=b)
        sup = sup or _reference(spec, gamma, reps, mode)
        assert mode.displacement.shape == (sup.n, model.dim)
        assert np.max(np.linalg.norm(mode.displacement, axis=1)) == pytest.approx(1.0, rel=1e-14)
        e = mode.site_polarisation
        assert e.shape == (model.n_sites, model.dim) and np.linalg.norm(e) == pytest.approx(1.0, rel=1e-13)
        rel_h, rel_w = _residual(sup, mode.displacement, mode.omega2)
        assert rel_h < 1e-10 and rel_w < 1e-8, (b, rel_h, rel_w)
        # the field is u = c Re(e_s / sqrt(m_s) exp(i k . x)) at the particles' positions
        ms = np.asarray(mode.masses)[mode.site]
        u = mode.amplitude * (e[mode.site] / np.sqrt(ms)[:, None]
                              * np.exp(1j * mode.positions @ k)[:, None]).real
        assert np.allclose(u, mode.displacement, rtol=0, atol=1e-14)
        # the gauge matters: the phases of the cells (site 0's lattice point), not of the actual positions, give
        # no eigenvector
        cell_origin = np.repeat(mode.positions.reshape(-1, model.n_sites, model.dim)[:, 0], model.n_sites, axis=0)
        wrong = (e[mode.site] / np.sqrt(ms)[:, None] * np.exp(1j * cell_origin @ k)[:, None]).real
        assert _residual(sup, wrong, mode.omega2)[1] > 1e-2
        # branch b is the b-th eigenvalue (ascending) of the reference Hessian's Bloch transform at k
        sup.x_relaxed = sup.x0
        cell0 = [int(np.nonzero(mode.site == p)[0][0]) for p in range(model.n_sites)]
        w = np.linalg.eigvalsh(ref.bloch(sup, ref.hessian(sup, sup.x0), k, cell0))
        assert mode.omega2 == pytest.approx(w[b], rel=1e-10)


def test_a_one_site_basis_gives_the_bravais_mode():
    for lattice, kw, k, cells in [("triangular", {"potential": "wca"}, [0.7, 0.3], 5),
                                  ("fcc", {"potential": "hertz", "h": 0.05, "orientation": "x=[1-10],y=[111]"},
                                   [0.4, -0.2, 0.9], (2, 3, 2))]:
        m, mb = yp.Model(lattice, **kw), BasisModel(lattice, **kw)
        for branch in range(m.dim):
            a = eigenmode(m, cells, k, gamma=0.05, branch=branch)
            b = eigenmode(mb, cells, k, gamma=0.05, branch=branch)
            assert np.allclose(b.positions, a.positions, rtol=0, atol=1e-13)
            assert a.omega2 == pytest.approx(b.omega2, rel=1e-12)
            sign = np.sign(np.vdot(a.displacement.ravel(), b.displacement.ravel()))
            assert np.allclose(b.displacement, sign * a.displacement, rtol=0, atol=1e-12)
            assert a.site_polarisation is None and b.site_polarisation.shape == (1, m.dim)


def test_refusals():
    m, _ = _hcp()
    for kw, name in [({"branch": 6}, "branch"), ({"branch": -1}, "branch"), ({"k": [0.1, math.nan, 0]}, "k"),
                     ({"k": [0.1, 0]}, "k"), ({"cells": 10**4}, "cells"), ({"cells": (100, 100, 51)}, "cells")]:
        args = {"cells": 2, "k": [0.1, 0, 0], "branch": 0, **kw}
        with pytest.raises(ParameterError) as e:
            eigenmode(m, args["cells"], args["k"], gamma=0.05, branch=args["branch"])
        assert e.value.name == name, (kw, e.value)
    assert eigenmode(m, 2, [0.1, 0, 0], gamma=0.05, branch=5).branch == 5  # the top optical branch is reachable


def _cli(*argv):
    from yieldphonon.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(argv))
        except SystemExit as exc:
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def test_cli_writes_an_extxyz_that_ase_reads(tmp_path):
    ase_io = pytest.importorskip("ase.io")
    out = tmp_path / "mode.extxyz"
    code, text, err = _cli("dispersion", "mode", *HCP, "--gamma", "0.05", "--cells", "2,2,2", "--k", "0.3,0.1,0.2",
                           "--branch", "4", "--out", str(out))
    assert code == 0, err
    assert f"wrote {out}" in text
    atoms = ase_io.read(out)
    m, _ = _hcp()
    r = eigenmode(m, (2, 2, 2), [0.3, 0.1, 0.2], gamma=0.05, branch=4)
    assert len(atoms) == 16 and atoms.get_chemical_symbols() == ["H"] * 16  # hcp: one species
    assert np.allclose(atoms.positions, r.positions, rtol=0, atol=1e-14)
    assert np.array_equal(atoms.arrays["displacement"], r.displacement) and atoms.info["branch"] == 4
    assert np.array_equal(atoms.arrays["site"], r.site) and atoms.info["sites"] == 2
    e = np.asarray(atoms.info["site_polarisation_re"]) + 1j * np.asarray(atoms.info["site_polarisation_im"])
    assert np.array_equal(e.reshape(2, 3), r.site_polarisation)
    out = tmp_path / "ab.extxyz"
    code, text, err = _cli("dispersion", "mode", "--lattice", "square-ab", "--h", "0.05", "--gamma", "0.05",
                           "--cells", "3", "--k", "0.3,0.1", "--branch", "3", "--out", str(out))
    assert code == 0, err
    atoms = ase_io.read(out)
    assert len(atoms) == 18 and atoms.get_chemical_symbols()[:4] == ["H", "He", "H", "He"]
    assert np.allclose(atoms.get_masses()[:2], [1.0, (math.sqrt(2) - 1) ** 2], rtol=1e-14)
    assert np.all(atoms.positions[:, 2] == 0) and list(atoms.pbc) == [True, True, False]
    for suffix in (".npz", ".nc"):
        code, text, err = _cli("dispersion", "mode", "--lattice", "square-ab", "--h", "0.05", "--gamma", "0.05",
                               "--cells", "3", "--k", "0.3,0.1", "--branch", "3", "--out", str(tmp_path / f"a{suffix}"))
        assert code == 0, err
    with np.load(tmp_path / "a.npz") as f:
        assert f["displacement"].shape == (18, 2) and f["site_polarisation_re"].shape == (2, 2)


@pytest.mark.parametrize("argv, flag", [
    (("--cells", "2", "--k", "0.1,0,0", "--branch", "6"), "--branch"),
    (("--cells", "2", "--k", "0.1,nan,0"), "--k"),
    (("--cells", "100000", "--k", "0.1,0,0"), "--cells"),
    (("--cells", "100,100,51", "--k", "0.1,0,0"), "--cells"),
])
def test_cli_refusals_are_one_line_exit_2(argv, flag):
    code, _out, err = _cli("dispersion", "mode", *HCP, "--gamma", "0.05", *argv)
    assert code == 2 and flag in err and len(err.strip().splitlines()) == 1, err
