"""Eigenmode files: extended XYZ read back by ASE (positions, cell, displacements, the mode's numbers), 2D as a
slab, a skewed supercell, the command line, and huge or mismatched crystals refused before anything is built."""

import json
import time
import tracemalloc

import numpy as np
import pytest

from yieldphonon.errors import ParameterError
from yieldphonon.model import Model
from yieldphonon.numeric.eigenmode import eigenmode
from yieldphonon.numeric.lattice import parse_cells
from yieldphonon.numeric.modefile import MAX_ATOMS, SLAB_HEIGHT, check_cells, write_extxyz

ase_io = pytest.importorskip("ase.io")

FCC = Model("fcc", "hertz", h=0.05, orientation="x=[1-10],y=[111]")
TRI = Model("triangular", "hertz", h=0.05)


def _read(path):
    atoms = ase_io.read(path)
    return atoms, np.asarray(atoms.arrays["displacement"])


@pytest.mark.parametrize("model,cells", [(FCC, 3), (FCC, (2, 3, 4)), (TRI, 6), (TRI, [[3, 1], [-1, 2]])])
def test_extxyz_round_trip_with_ase(model, cells, tmp_path, rng):
    k = rng.normal(size=model.dim)
    gamma = 0.05
    m = eigenmode(model, cells, k, gamma=gamma, branch=model.dim - 1)
    path = tmp_path / "mode.extxyz"
    assert write_extxyz(m, path, model=model, cells=cells) == [str(path)]
    atoms, disp = _read(path)
    n, d = m.positions.shape
    assert len(atoms) == n and set(atoms.get_chemical_symbols()) == {"H"}
    assert np.array_equal(atoms.positions[:, :d], m.positions) and np.array_equal(disp[:, :d], m.displacement)
    S = parse_cells(cells, d)
    cell = np.asarray(atoms.cell[:])
    assert np.array_equal(cell[:d, :d], S @ model.primitive_vectors(gamma))
    if d == 2:
        assert np.all(atoms.positions[:, 2] == 0) and np.all(disp[:, 2] == 0)
        assert np.array_equal(cell[2], [0.0, 0.0, SLAB_HEIGHT]) and not np.any(cell[:2, 2])
        assert list(atoms.pbc) == [True, True, False]
    else:
        assert all(atoms.pbc)
    info = atoms.info
    assert info["gamma"] == gamma and info["omega2"] == m.omega2 and info["branch"] == m.branch
    assert np.array_equal(np.asarray(info["k"])[:d], m.k) and np.array_equal(np.asarray(info["polarisation"])[:d],
                                                                            m.polarisation)
    assert np.array_equal(np.asarray(info["cells"]).reshape(d, d), S)
    assert info["model"] == model.label and info["generator"].startswith("yieldphonon")
    # the displacement is U cos(k . R_p)
    assert np.allclose(disp[:, :d], np.outer(np.cos(m.positions @ m.k), m.polarisation), rtol=0, atol=1e-15)


def test_ase_sees_a_periodic_crystal(tmp_path):
    """ASE's neighbour list on the written cell finds the 12 nearest neighbours of fcc at rest (periodic images)."""
    from ase.neighborlist import neighbor_list

    m = eigenmode(FCC, 3, [0.1, 0.2, 0.3], gamma=0.0)
    write_extxyz(m, tmp_path / "m.extxyz", model=FCC, cells=3)
    atoms, _ = _read(tmp_path / "m.extxyz")
    i, dist = neighbor_list("id", atoms, 1.01 * FCC.spacing)
    assert np.bincount(i).tolist() == [12] * len(atoms) and np.allclose(dist, FCC.spacing)


def test_huge_cells_refused_before_allocating():
    tracemalloc.start()
    try:
        t0 = time.perf_counter()
        for cells in ((2, 30_000_000), 10**4, [[100_000, 0], [0, 100_000]], 10**5):
            with pytest.raises(ParameterError) as err:
                check_cells(TRI, cells)
            assert err.value.name == "cells"
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 1_000_000 and time.perf_counter() - t0 < 1.0
    assert check_cells(TRI, 1000).tolist() == [[1000, 0], [0, 1000]]  # exactly MAX_ATOMS
    with pytest.raises(ParameterError):
        check_cells(TRI, 1001)
    assert MAX_ATOMS == 10**6
    for bad in (0, -3, 2.5, "6", (3, 3, 3), [[1, 2], [2, 4]], True):
        with pytest.raises(ParameterError):
            check_cells(TRI, bad)


def test_mismatched_or_hostile_input(tmp_path):
    m = eigenmode(TRI, 4, [0.3, 0.1], gamma=0.02)
    with pytest.raises(ParameterError, match="cells"):
        write_extxyz(m, tmp_path / "a.extxyz", model=TRI, cells=5)
    with pytest.raises(ParameterError, match="model"):  # another strain: the positions are not its sites
        write_extxyz(m, tmp_path / "a.extxyz", model=TRI.with_(h=0.1), cells=4)
    with pytest.raises(ParameterError, match="cells"):
        write_extxyz(m, tmp_path / "a.extxyz", model=FCC, cells=4)
    with pytest.raises(ParameterError, match="eigenmode_result"):
        write_extxyz({"positions": 1}, tmp_path / "a.extxyz", model=TRI, cells=4)
    with pytest.raises(ParameterError, match="model"):
        write_extxyz(m, tmp_path / "a.extxyz", model="triangular", cells=4)
    assert not (tmp_path / "a.extxyz").exists()
    with pytest.raises(ParameterError):  # eigenmode itself: a NaN strain, a wrong k
        eigenmode(TRI, 4, [0.3, 0.1], gamma=float("nan"))
    with pytest.raises(ParameterError):
        eigenmode(TRI, 4, [0.3, 0.1, 0.0], gamma=0.0)


def test_cli_mode(tmp_path, capsys):
    from yieldphonon.cli import main

    def cli(*argv):
        try:
            code = main(list(argv))
        except SystemExit as exc:
            code = exc.code
        out, err = capsys.readouterr()
        return code, out, err

    out = tmp_path / "mode.extxyz"
    code, text, err = cli("dispersion", "mode", "--h", "0.05", "--gamma", "0.1", "--cells", "8", "--k", "0.5,0.2",
                          "--branch", "1", "--out", str(out))
    assert code == 0, err
    assert f"wrote {out}" in text
    atoms, disp = _read(out)
    m = eigenmode(TRI, 8, [0.5, 0.2], gamma=0.1, branch=1)
    assert len(atoms) == 64 and np.array_equal(disp[:, :2], m.displacement) and atoms.info["branch"] == 1
    code, text, err = cli("dispersion", "mode", "--lattice", "fcc", "--h", "0.05", "--dgamma", "1e-4", "--cells",
                          "2,3,4", "--k", "0.1,-0.2,0", "--json")
    assert code == 0, err
    j = json.loads(text)
    assert j["what"] == "mode" and j["particles"] == 24 and j["omega2"] > 0
    for argv, flag in [(("--cells", "2,30000000", "--k", "0.1,0.2"), "--cells"),
                       (("--cells", "8"), "--k"), (("--k", "0.1,0.2"), "--cells"),
                       (("--cells", "8", "--k", "0.1,0.2,0.3"), "--k"),
                       (("--cells", "8", "--k", "0.1,0.2", "--branch", "2"), "--branch"),
                       (("--cells", "8", "--k", "0.1,nan"), "--k"),
                       (("--cells", "os.system('x')", "--k", "0.1,0.2"), "--cells"),
                       (("--cells", "8", "--k", "0.1,0.2", "--out", str(tmp_path / "m.xyz")), "--out")]:
        code, text, err = cli("dispersion", "mode", "--h", "0.05", "--gamma", "0.1", *argv)
        assert code == 2 and flag in err and len(err.strip().splitlines()) == 1, (argv, err)
    code, text, err = cli("dispersion", "mode", "--h", "0.05", "--gamma", "0.1,0.2", "--cells", "8", "--k", "0.1,0.2")
    assert code == 2 and "one strain" in err
