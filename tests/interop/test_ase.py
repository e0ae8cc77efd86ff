"""The ASE bridge (yieldphonon.interop.ase_bridge): to_ase against ASE's own cells (volumes, neighbour
distances, the lattice itself) at rest and sheared in both senses, model_from_ase of one-atom cells (fcc, bcc,
sc, rotated and left-handed cells, 2D slabs) and of cells with a basis (hcp against the built-in hcp, a cubic
fcc cell against the folded fcc spectrum, a binary cell), the frame convention, the DEM box, files, hostile
input."""

import json
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("ase")

import ase
import ase.build
import ase.io
from ase.neighborlist import neighbor_list

import yieldphonon as yp
from yieldphonon.errors import ParameterError
from yieldphonon.interop.ase_bridge import MAX_ASE_ATOMS, lattice_from_ase, model_from_ase, to_ase
from yieldphonon.model.lattices import LATTICES

H = 0.05
NN = 1 - H  # the models' spacing (d); the ASE cells below are built with this nearest-neighbour distance
ORIENTED = "x=[1-10],y=[111]"


def paper():
    """The paper's crystal (triangular, a bond along lab x, Hertz, h = 0.05)."""
    return yp.Model("triangular", "hertz", h=H)
REL = 1e-14  # measured: <= 6e-16


def triangular_slab(nn=NN, vacuum=10.0):
    """A one-atom triangular slab built by ASE (the (111) layer of fcc, a_1 along x)."""
    return ase.build.fcc111("Ar", size=(1, 1, 1), a=nn * np.sqrt(2), vacuum=vacuum)


def square_slab(nn=NN):
    return ase.Atoms("Ar", cell=[[nn, 0, 0], [0, nn, 0], [0, 0, 12.0]], pbc=(True, True, False))


def rotated(atoms, seed=3):
    """ASE's cell turned by a seeded random rotation (cell and atom together)."""
    rng = np.random.default_rng(seed)
    a = atoms.copy()
    a.rotate(float(rng.uniform(10, 80)), tuple(rng.normal(size=3)), rotate_cell=True)
    return a


CELLS = {
    "fcc": lambda: ase.build.bulk("Ar", "fcc", a=NN * np.sqrt(2)),
    "bcc": lambda: ase.build.bulk("Fe", "bcc", a=NN * 2 / np.sqrt(3)),
    "sc": lambda: ase.build.bulk("Po", "sc", a=NN),
    "fcc-rotated": lambda: rotated(ase.build.bulk("Ar", "fcc", a=NN * np.sqrt(2))),
    "triangular-slab": triangular_slab,
    "square-slab": square_slab,
}


def embed(F):
    """A 2D deformation gradient as ASE's 3 x 3 (z untouched)."""
    if len(F) == 3:
        return F
    F3 = np.eye(3)
    F3[:2, :2] = F
    return F3


def theirs(atoms, model, gamma):
    """ASE's own cell, turned by the model's orientation and sheared by its F(gamma), by ASE (lab = F Q ase)."""
    a = atoms.copy()
    Q, F = embed(model.orientation.Q), embed(model.loading.F(gamma))
    a.set_cell(np.asarray(atoms.cell[:]) @ Q.T @ F.T, scale_atoms=True)
    return a


def distances(atoms, cutoff):
    """Sorted neighbour distances of atom 0 (periodic images included) below ``cutoff``; none near it."""
    i, d = neighbor_list("id", atoms, cutoff)
    near = np.abs(neighbor_list("d", atoms, cutoff * 1.01) - cutoff)
    assert near.min() > 1e-6, "the test's cutoff falls on a neighbour shell"
    return np.sort(d[i == 0])


def area_or_volume(atoms, dim):
    return atoms.cell.area(2) if dim == 2 else atoms.get_volume()


def same_lattice(H1, H2):
    """Whether the rows of H1 and H2 span one lattice: H1 = U H2 with U integer, |det U| = 1."""
    U = H1 @ np.linalg.inv(H2)
    return np.abs(U - np.rint(U)).max() < 1e-9 and abs(abs(round(np.linalg.det(np.rint(U)))) - 1) == 0


# ----------------------------------------------------------------------------- round trips against ASE
@pytest.mark.parametrize("case", list(CELLS))
@pytest.mark.parametrize("sense, gamma", [("positive", 0.0), ("positive", 0.1), ("negative", -0.1),
                                          ("positive", -0.05)])
def test_round_trip_volume_neighbours_and_lattice_equal_ases_own(case, sense, gamma):
    atoms = CELLS[case]()
    model = model_from_ase(atoms, "hertz", h=H, sense=sense)
    dim = model.dim
    ours = to_ase(model, gamma)
    ref = theirs(atoms, model, gamma)
    # the cell is the model's primitive vectors at gamma, exactly
    assert np.array_equal(ours.cell[:dim, :dim], model.primitive_vectors(gamma))
    assert ours.cell.rank == 3 and len(ours) == 1
    # the same lattice as ASE's own cell sheared in ASE's frame
    assert same_lattice(ours.cell[:dim, :dim], ref.cell[:dim, :dim])
    # volume (area) and neighbour distances, by ASE
    assert area_or_volume(ours, dim) == pytest.approx(area_or_volume(ref, dim), rel=REL)
    assert area_or_volume(ours, dim) == pytest.approx(model.volume(gamma), rel=REL)
    cut = 2.2 * NN
    mine, their = distances(ours, cut), distances(ref, cut)
    assert len(mine) == len(their) > 0
    np.testing.assert_allclose(mine, their, rtol=REL, atol=0)
    if gamma == 0:
        assert mine[0] == pytest.approx(NN, rel=REL)


@pytest.mark.parametrize("sense, gamma", [("positive", 0.0), ("positive", 0.12), ("negative", -0.12)])
@pytest.mark.parametrize("orientation", [None, ORIENTED, "x=[11-2],y=[111]"])
def test_fcc_orientations_match_the_built_in_fcc_and_ases_rotated_cell(orientation, sense, gamma):
    atoms = ase.build.bulk("Cu", "fcc", a=3.615)  # angstrom: only the shape is read
    model = model_from_ase(atoms, "hertz", h=H, orientation=orientation, sense=sense)
    builtin = yp.Model("fcc", "hertz", h=H, orientation=orientation, sense=sense)
    assert model.lattice.gram == LATTICES["fcc"].gram  # ASE's floats 1.8075 read exactly: the fcc shape
    assert model.orientation == builtin.orientation
    assert same_lattice(model.primitive_vectors(gamma), builtin.primitive_vectors(gamma))
    assert len(model.bonds) == len(builtin.bonds)
    ours = to_ase(model, gamma)
    ref = theirs(atoms, model, gamma)
    s = NN / (3.615 / np.sqrt(2))  # ASE's angstrom cell at the model's spacing
    ref.set_cell(ref.cell[:] * s, scale_atoms=True)
    assert same_lattice(ours.cell[:], ref.cell[:])
    assert ours.get_volume() == pytest.approx(ref.get_volume(), rel=REL)
    np.testing.assert_allclose(distances(ours, 2.2 * NN), distances(ref, 2.2 * NN), rtol=REL)
    np.testing.assert_allclose(distances(ours, 2.2 * NN), distances(to_ase(builtin, gamma), 2.2 * NN), rtol=REL)


def test_the_default_orientation_keeps_ases_frame():
    """The lattice read from ASE is ASE's cell, reduced and rescaled, never rotated: orientation None is ASE's
    frame (a rotated ASE cell gives a rotated lattice), and the shear runs along ASE's x."""
    for atoms in (rotated(ase.build.bulk("Cu", "fcc", a=3.6)), triangular_slab()):
        lat = lattice_from_ase(atoms)
        dim = lat.dim
        nn = distances(atoms, 1.2 * np.max(np.linalg.norm(atoms.cell[:dim], axis=1)))[0]
        assert same_lattice(lat.primitive * nn, atoms.cell[:dim, :dim])
        assert model_from_ase(atoms, "hertz", h=H).orientation.is_identity
    m = model_from_ase(triangular_slab(), "hertz", h=H)
    p = paper()
    assert same_lattice(m.primitive_vectors(0.1), p.primitive_vectors(0.1))  # fcc111: a_1 along ASE's x
    assert yp.continuum_yield(m).gamma_c == pytest.approx(yp.continuum_yield(p).gamma_c, rel=1e-12)


@pytest.mark.parametrize("structure, a, name", [("fcc", 3.615, "fcc"), ("bcc", 2.87, "bcc"), ("sc", 3.35, "sc")])
def test_lattice_from_ase_is_exact_for_bulk_cells_and_nn_is_one(structure, a, name):
    lat = lattice_from_ase(ase.build.bulk("Cu", structure, a=a))
    assert lat.gram == LATTICES[name].gram
    assert lat.name == "ase:Cu" and lattice_from_ase(ase.build.bulk("Cu", structure, a=a), name="mine").name == "mine"
    assert same_lattice(lat.primitive, LATTICES[name].primitive)
    flat = ase.Atoms("Ar", cell=[[2.5, 0, 0], [1.25, 2.5 * np.sqrt(3) / 2, 0], [0, 0, 0]], pbc=(True, True, False))
    assert same_lattice(lattice_from_ase(flat).primitive, lattice_from_ase(triangular_slab(nn=2.5)).primitive)
    slab = lattice_from_ase(triangular_slab(nn=2.5))
    assert slab.dim == 2
    np.testing.assert_allclose(slab.gram_float, [[1, 0.5], [0.5, 1]], atol=1e-15)
    assert np.sqrt(slab.norm2(np.array([[1, 0], [0, 1], [1, -1]]))).min() == 1.0


def test_left_handed_cell_is_the_same_lattice_right_handed():
    atoms = ase.build.bulk("Cu", "fcc", a=3.6)
    flipped = atoms.copy()
    flipped.set_cell(atoms.cell[:][[1, 0, 2]])
    assert np.linalg.det(flipped.cell[:]) < 0
    lat = lattice_from_ase(flipped)
    assert np.linalg.det(lat.primitive) > 0 and same_lattice(lat.primitive, LATTICES["fcc"].primitive)
    assert sorted(np.diag(lat.gram)) == [1, 1, 1]  # an exact fcc basis, reduced


# ----------------------------------------------------------------------------- to_ase
@pytest.mark.parametrize("make, cells", [
    (lambda: yp.Model("fcc", "hertz", h=H, orientation=ORIENTED), (2, 3, 4)),
    (lambda: yp.Model("bcc", "hertz", h=H, sense="negative"), 2),
    (paper, (3, 5)),
])
def test_supercell_atoms_cell_and_neighbours(make, cells):
    model = make()
    g = 0.08 * model.sense
    one, many = to_ase(model, g), to_ase(model, g, cells=cells)
    reps = np.broadcast_to(cells, (model.dim,))
    dim = model.dim
    assert len(many) == np.prod(reps) and many.info["cells"] == list(reps)
    np.testing.assert_array_equal(many.cell[:dim, :dim], reps[:, None] * model.primitive_vectors(g))
    assert area_or_volume(many, dim) == pytest.approx(np.prod(reps) * model.volume(g), rel=REL)
    frac = many.get_scaled_positions(wrap=False)[:, :dim] * reps
    assert np.abs(frac - np.rint(frac)).max() < 1e-12 and frac.min() > -1e-12 and np.all(frac < reps - 0.5)
    assert len({tuple(r) for r in np.rint(frac).astype(int)}) == len(many)
    assert np.all(many.positions[:, 2] == 0) if dim == 2 else True
    # every atom sees the one-cell crystal's neighbours (the supercell is periodic and complete)
    cut = 1.9 * model.spacing
    ref = distances(one, cut)
    i, d = neighbor_list("id", many, cut)
    for a in range(len(many)):
        np.testing.assert_allclose(np.sort(d[i == a]), ref, rtol=REL)
    # mic distances: the nearest neighbour of the sheared crystal
    if np.prod(reps) >= 8:
        D = many.get_all_distances(mic=True)
        assert D[~np.eye(len(many), dtype=bool)].min() == pytest.approx(ref[0], rel=REL)


def test_sites_are_the_dem_box_sites():
    """to_ase's block of N_x x N_y primitive cells and build_cell's paper box hold the same sites (the DEM box
    shifts them by a quarter of s_1 + s_2 and folds its tilt)."""
    from yieldphonon.dem.boxes import build_cell

    m = paper()
    g = 0.07
    atoms = to_ase(m, g, cells=(6, 4))
    box = build_cell(m, cells=(6, 4))
    P = m.primitive_vectors(g)
    dem = box.positions(g) - 0.25 * P.sum(axis=0)
    Hm = atoms.cell[:2, :2]
    reps = np.array([6, 4])

    def sites(pos):
        k = np.rint(pos[:, :2] @ np.linalg.inv(Hm) * reps).astype(int) % reps
        return sorted(map(tuple, k))

    assert sites(dem) == sites(atoms.positions)
    assert np.isclose(abs(np.linalg.det(box.box(g))), atoms.cell.area(2))


def test_slab_embedding():
    m = yp.Model("triangular", "lj:5", spacing=1.1)
    atoms = to_ase(m, 0.0)
    assert tuple(atoms.pbc) == (True, True, False)
    assert np.array_equal(atoms.cell[2], [0, 0, 10.0])  # c = max(10, 2 r_c)
    assert np.all(atoms.cell[:2, 2] == 0) and atoms.positions[0, 2] == 0
    assert to_ase(paper()).cell[2, 2] == 10.0


def test_info_spec_and_files(tmp_path):
    m = yp.Model("fcc", "hertz", h="0.05", orientation=ORIENTED, sense="negative", gamma_max=0.4)
    atoms = to_ase(m, -0.1, cells=2)
    info = atoms.info
    assert info["model"] == m.label and info["gamma"] == -0.1 and "dgamma" not in info
    spec = json.loads(json.dumps(info["model_spec"]))
    assert spec == info["model_spec"]
    assert yp.Model(**spec) == m  # built-in: the spec rebuilds the model, exactly
    m2 = model_from_ase(triangular_slab(), "hertz", h=H, loading="pure-shear")
    spec2 = json.loads(json.dumps(to_ase(m2).info["model_spec"]))
    np.testing.assert_allclose(yp.Model(**spec2).primitive_vectors(0.1), m2.primitive_vectors(0.1), rtol=0,
                               atol=1e-15)
    for fmt in ("extxyz", "traj"):
        path = tmp_path / f"crystal.{fmt}"
        ase.io.write(path, atoms, format=fmt)
        back = ase.io.read(path, format=fmt)
        np.testing.assert_allclose(back.positions, atoms.positions, atol=1e-12)
        np.testing.assert_allclose(back.cell[:], atoms.cell[:], atol=1e-12)
        assert back.info["model_spec"] == info["model_spec"] and float(back.info["gamma"]) == -0.1


def test_dgamma():
    m = model_from_ase(triangular_slab(), "hertz", h=H)
    atoms = to_ase(m, dgamma=1e-3)
    st = yp.resolve_strain(m, dgamma=1e-3)
    assert atoms.info["gamma"] == st.gamma and atoms.info["dgamma"] == st.dgamma
    assert atoms.info["gamma_c"] == pytest.approx(0.11140673261145548, rel=1e-12)
    np.testing.assert_array_equal(atoms.cell[:2, :2], m.primitive_vectors(st.gamma))


# ----------------------------------------------------------------------------- hostile input
@pytest.mark.parametrize("gamma", [float("nan"), float("inf"), "0.1", True, 0.7, [0.1, 0.2], 1j])
def test_bad_gamma_is_refused_by_name(gamma):
    with pytest.raises(ParameterError) as e:
        to_ase(paper(), gamma)
    assert e.value.name == "gamma"


def test_bad_strain_combinations():
    m = paper()
    with pytest.raises(ParameterError, match="at most one"):
        to_ase(m, 0.1, dgamma=0.01)
    for dg in (float("nan"), "1e-3", -1e-3, 0.0):
        with pytest.raises(ParameterError) as e:
            to_ase(m, dgamma=dg)
        assert e.value.name == "dgamma"
    with pytest.raises(ParameterError) as e:
        to_ase("fcc", 0.0)
    assert e.value.name == "model"


@pytest.mark.parametrize("cells", [0, -2, 2.5, "2", True, (2, 2), (2, 2, 2, 2), [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
                                   1001, (10**6, 10**6, 10**6), 10**30, (2, 0, 2), None, {"x": 2}])
def test_bad_or_huge_cells_are_refused_before_allocating(cells):
    m = yp.Model("fcc", "hertz", h=H)
    with pytest.raises(ParameterError) as e:
        to_ase(m, cells=cells)
    assert e.value.name == "cells"


def test_the_atom_limit_is_inclusive(monkeypatch):
    import yieldphonon.interop.ase_bridge as bridge

    assert MAX_ASE_ATOMS == 10**6
    monkeypatch.setattr(bridge, "MAX_ASE_ATOMS", 1000)
    m = yp.Model("sc", "hertz", h=H)
    assert len(to_ase(m, cells=10)) == 1000
    with pytest.raises(ParameterError, match="1100 atoms exceeds the limit 1000") as e:
        to_ase(m, cells=(10, 10, 11))
    assert e.value.name == "cells"


@pytest.mark.parametrize("atoms, match", [
    (lambda: ase.Atoms("Cu2", positions=[[0, 0, 0], [0, 0, 0]], cell=[3, 3, 3], pbc=True), "coincide|same position"),
    (lambda: ase.Atoms("Cu2", positions=[[0, 0, 0], [3, 0, 0]], cell=[3, 3, 3], pbc=True), "coincide|same position"),
    (lambda: ase.Atoms("Cu2", positions=[[0, 0, 0], [0.5, 0.5, 1.0]], cell=[[1, 0, 0], [0, 1, 0], [0, 0, 12]],
                       pbc=(True, True, False)), "one plane"),
    (lambda: ase.Atoms("Cu2", positions=[[0, 0, 0], [np.nan, 0, 0]], cell=[3, 3, 3], pbc=True), "finite"),
    (lambda: ase.Atoms("Cu65", positions=np.zeros((65, 3)), cell=[3, 3, 3], pbc=True), "at most 64"),
    (lambda: ase.Atoms(), "no atoms"),
    (lambda: ase.Atoms("Cu", cell=[3, 3, 3], pbc=False), "not periodic"),
    (lambda: ase.Atoms("Cu", cell=[3, 3, 3], pbc=(True, False, False)), "pbc"),
    (lambda: ase.Atoms("Cu", cell=[3, 3, 3], pbc=(True, False, True)), "pbc"),
    (lambda: ase.Atoms("Cu", cell=[[1, 0, 0], [0, 1, 0], [1, 1, 0]], pbc=True), "zero volume"),
    (lambda: ase.Atoms("Cu", pbc=True), "zero volume"),
    (lambda: ase.Atoms("Cu", cell=[[1, 0, 0], [2, 0, 0], [0, 0, 10]], pbc=(True, True, False)), "zero area"),
    (lambda: ase.Atoms("Cu", cell=[[1, 0, 0], [0, 1, 0.5], [0, 0, 10]], pbc=(True, True, False)), "xy plane"),
    (lambda: ase.Atoms("Cu", cell=[[1, 0, 0], [0, 1, 0], [3, 0, 10]], pbc=(True, True, False)), "along z"),
    (lambda: rotated(triangular_slab()), "xy plane"),
    (lambda: ase.Atoms("Cu", cell=[[np.nan, 0, 0], [0, 1, 0], [0, 0, 1]], pbc=True), "finite"),
    (lambda: ase.Atoms("Cu", cell=[[1e-120, 0, 0], [0, 1e-120, 0], [0, 0, 1e-120]], pbc=True), "moderate"),
    (lambda: {"cell": np.eye(3)}, "ase.Atoms"),
    (lambda: np.eye(3), "ase.Atoms"),
])
def test_bad_atoms_are_refused_by_name(atoms, match):
    with pytest.raises(ParameterError, match=match) as e:
        lattice_from_ase(atoms())
    assert e.value.name == "atoms" and "\n" not in str(e.value)


def test_bad_names_and_kwargs():
    atoms = ase.build.bulk("Cu", "fcc", a=3.6)
    for name in (3, "", " ", "x" * 201):
        with pytest.raises(ParameterError) as e:
            lattice_from_ase(atoms, name=name)
        assert e.value.name == "name"
    with pytest.raises(ParameterError) as e:
        model_from_ase(atoms, "hertz", h=H, lattice="fcc")
    assert e.value.name == "lattice"
    with pytest.raises(ParameterError) as e:
        model_from_ase(atoms, "hertz")  # a contact needs h or spacing, as any Model
    assert e.value.name == "h"
    with pytest.raises(ParameterError) as e:
        model_from_ase(atoms, "hertz", spacing=2.55)  # ASE's angstrom are not d
    assert e.value.name == "spacing"


def test_the_core_package_does_not_import_ase():
    code = ("import sys, yieldphonon as yp, yieldphonon.interop.ase_bridge; "
            "yp.Model('fcc', 'hertz', h=0.05).bonds; assert 'ase' not in sys.modules, 'ase imported'")
    subprocess.run([sys.executable, "-c", code], check=True)


# ----------------------------------------------------------------------------- cells with a basis
def _folded_fcc(k, gamma):
    """omega^2 at k of fcc's 4-atom cubic cell: the Bravais branches at k + G over the cubic cell's four cosets."""
    a_c = np.sqrt(2) * NN
    F = np.eye(3)
    F[0, 1] = gamma
    G = (2 * np.pi / a_c) * np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]) @ np.linalg.inv(F)
    m = yp.Model("fcc", "hertz", h=H)
    return np.sort(np.concatenate([np.asarray(yp.omega2(m, k + g, gamma)) for g in G], axis=-1), axis=-1)


@pytest.mark.parametrize("gamma", [0.0, 0.05, -0.03])
def test_a_cell_with_a_basis_is_the_same_crystal(gamma):
    from yieldphonon.model import BasisModel
    from yieldphonon.numeric.basis import omega2

    k = np.random.default_rng(7).standard_normal((16, 3))
    hcp = ase.build.bulk("Mg", "hcp", a=3.2, c=3.2 * np.sqrt(8 / 3))  # ASE's hcp cell is the built-in's
    a = np.sort(np.asarray(omega2(model_from_ase(hcp, "hertz", h=H), k, gamma)), axis=-1)
    b = np.sort(np.asarray(omega2(BasisModel("hcp", "hertz", h=H), k, gamma)), axis=-1)
    assert np.max(np.abs(a - b)) <= 1e-13 * np.max(np.abs(b))
    cubic = model_from_ase(ase.build.bulk("Cu", "fcc", a=3.6, cubic=True), "hertz", h=H)
    c = np.sort(np.asarray(omega2(cubic, k, gamma)), axis=-1)
    f = _folded_fcc(k, gamma)
    assert c.shape == f.shape == (16, 12) and np.max(np.abs(c - f)) <= 1e-13 * np.max(np.abs(f))


def test_a_binary_cell_has_its_species_masses_and_the_tightest_pair_touching():
    nacl = ase.build.bulk("NaCl", "rocksalt", a=5.6)
    lat = lattice_from_ase(nacl, radii={"Na": 0.4, "Cl": 0.6})
    assert lat.n_sites == 2 and lat.n_species == 2 and lat.name == "ase:ClNa"
    ratio = [float(x.node[1]) for x in lat.masses]
    assert ratio[0] == 1.0 and abs(ratio[1] - 35.45 / 22.99) < 1e-2  # ASE's masses, relative to the first
    A = lat.lattice.primitive
    cart = np.array([[float(x) for x in p] for p in lat.positions]) @ A
    n = np.stack(np.meshgrid(*[np.arange(-2, 3)] * 3, indexing="ij"), -1).reshape(-1, 3) @ A
    na_cl = np.min(np.linalg.norm(cart[1] - cart[0] + n, axis=1))
    same = np.min(np.linalg.norm(n[np.any(n != 0, axis=1)], axis=1))
    assert abs(na_cl - 1.0) < 1e-12  # Na-Cl touch (0.4 + 0.6 = 1) at unit spacing; Na-Na at 2 * 0.4 would not
    assert same > 0.8


def test_bad_radii_are_refused_by_name():
    nacl = ase.build.bulk("NaCl", "rocksalt", a=5.6)
    for radii in ({"Na": 0.4}, {"Na": 0.4, "Cl": -1}, {"Na": 0.4, "Cl": float("nan")}, [0.4, 0.6], "Na=0.4"):
        with pytest.raises(ParameterError) as e:
            lattice_from_ase(nacl, radii=radii)
        assert e.value.name == "radii"
    with pytest.raises(ParameterError) as e:
        lattice_from_ase(ase.build.bulk("Cu", "fcc", a=3.6), radii={"Cu": 0.5})
    assert e.value.name == "radii"


@pytest.mark.parametrize("gamma", [0.0, 0.04, -0.06])
def test_to_ase_of_a_basis_model_is_the_relaxed_crystal(gamma):
    # the energy summed by ASE's own neighbour list over the written atoms equals the relaxed path's, per cell
    from yieldphonon.model import BasisModel
    from yieldphonon.numeric.basis import relaxed_state

    m = BasisModel("hcp", "hertz", h=H, orientation="x=[2-1-10],y=[01-10]")  # prismatic: hcp relaxes at first order
    atoms = to_ase(m, gamma, cells=3)
    assert len(atoms) == 27 * 2 and atoms.info["relaxed"] and atoms.info["model_description"]["sites"] == 2
    _, _, dist = neighbor_list("ijd", atoms, 1.0)
    energy = 0.5 * np.sum(0.4 * (1 - dist) ** 2.5) / 27  # Hertz, unit diameters
    st = relaxed_state(m, gamma)
    assert abs(energy - st.energy) <= 1e-13 * st.energy
    assert np.allclose(atoms.info["internal_shifts"], st.s, rtol=0, atol=0)
    if gamma != 0:
        assert np.max(np.abs(st.s)) > 1e-4  # the shift is there, not the affine crystal
    binary = to_ase(BasisModel("triangular-ab", "hertz", h=H), 0.05, cells=(2, 3))
    assert sorted(set(binary.numbers)) == [1, 2] and len(binary) == 12 and tuple(binary.pbc) == (True, True, False)
    with pytest.raises(ParameterError) as e:
        to_ase(m, dgamma=1e-3)
    assert e.value.name == "dgamma"
    with pytest.raises(ParameterError) as e:
        to_ase(m, 0.05, cells=(1000, 1000, 1))
    assert e.value.name == "cells"
