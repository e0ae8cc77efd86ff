"""The phonopy bridge (yieldphonon.interop): phonopy's D(k) and frequencies against Lambda(k) and yp.omega2,
the supercell rules, the mesh DOS against yp.vdos, the written file, hostile input."""

import ast
import importlib
import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest

phonopy = pytest.importorskip("phonopy")

import yieldphonon as yp
from yieldphonon.errors import ParameterError
from yieldphonon.interop import (FACTOR, MAX_ATOMS, default_supercell, read_phonopy, reduced_q, to_phonopy,
                                 write_phonopy)
from yieldphonon.numeric.dynmat import lam, state
from yieldphonon.numeric.geometry import bond_arrays

SRC = pathlib.Path(__file__).resolve().parents[2] / "src" / "yieldphonon"
ORIENTED = "x=[1-10],y=[111]"
TOL = 1e-12
bridge = importlib.import_module("yieldphonon.interop.phonopy_bridge")


def strain_of(model, kw):
    return yp.resolve_strain(model, **kw).gamma


def random_k(model, gamma, rng, n=64):
    """Wave vectors (n, d) over 1.5 times the zone (reduced coordinates in [-1.5, 1.5)), 1/d, 2 pi included."""
    return rng.uniform(-1.5, 1.5, (n, model.dim)) @ model.reciprocal_vectors(gamma)


def signed_square(f):
    return np.sign(f) * f**2


def in_plane(result):
    """The phonopy omega^2 (n, 2) of a slab's in-plane branches and (n,) of its out-of-plane branch (the
    eigenvector with the largest z component)."""
    w2 = signed_square(result.frequencies)
    iz = np.argmax(np.abs(result.eigenvectors[:, 2, :]), axis=1)
    rows = np.arange(len(w2))
    keep = np.ones_like(w2, dtype=bool)
    keep[rows, iz] = False
    return w2[keep].reshape(len(w2), 2), w2[rows, iz]


def compare(model, kw, rng):
    """max |omega^2_phonopy - omega^2| / max_branch |omega^2(k)| at random k (asserted <= TOL)."""
    g = strain_of(model, kw)
    ph = to_phonopy(model, **kw)
    k = random_k(model, g, rng)
    res = ph.run_qpoints(reduced_q(ph, k), with_eigenvectors=model.dim == 2)
    w = yp.omega2(model, k, g)
    if model.dim == 2:
        w2, wz = in_plane(res)
        assert np.all(np.abs(wz) <= TOL * np.abs(w).max()), "the out-of-plane branch is not at 0"
    else:
        w2 = signed_square(res.frequencies)
    scale = np.abs(w).max(axis=-1, keepdims=True)
    rel = float(np.max(np.abs(w2 - w) / scale))
    assert rel <= TOL, rel
    return rel


# --------------------------------------------------------------------------- frequencies = yp.omega2
STRAINS = [{"gamma": 0.0}, {"dgamma": 1e-6}]


@pytest.mark.parametrize("kw", STRAINS, ids=["rest", "near-yield"])
@pytest.mark.parametrize("sense", ["positive", "negative"])
@pytest.mark.parametrize("orientation", [None, ORIENTED], ids=["default", "oriented"])
def test_fcc_frequencies_equal_omega2(orientation, sense, kw):
    rng = np.random.default_rng(101)
    model = yp.Model("fcc", "hertz", h=0.05, orientation=orientation, sense=sense)
    compare(model, kw, rng)


@pytest.mark.parametrize("kw", STRAINS, ids=["rest", "near-yield"])
@pytest.mark.parametrize("sense", ["positive", "negative"])
def test_triangular_slab_frequencies_equal_omega2(sense, kw):
    rng = np.random.default_rng(202)
    compare(yp.Model("triangular", "hertz", h=0.05, sense=sense), kw, rng)


@pytest.mark.parametrize("model, kw, unstable", [
    (yp.Model("square", "hertz", h=0.05), {"gamma": 0.0}, True),  # unstable at rest
    (yp.Model("triangular", "hertz", h=0.05), {"gamma": 0.13}, True),  # past yield
    (yp.Model("triangular", "lj:2.5"), {"gamma": 0.2}, True),
    (yp.Model("fcc", "lj:2.5"), {"gamma": 0.1}, False),  # 39 interacting pairs, a 5^3 supercell
], ids=["square-unstable", "past-yield", "lj-2d", "lj-fcc"])
def test_other_models_and_unstable_modes(model, kw, unstable):
    """Negative omega^2 come out as negative frequencies with sign(f) f^2 = omega^2."""
    rng = np.random.default_rng(303)
    compare(model, kw, rng)
    g = strain_of(model, kw)
    k = random_k(model, g, np.random.default_rng(303))
    assert bool((yp.omega2(model, k, g) < 0).any()) == unstable


def test_dynamical_matrix_equals_lambda_entrywise():
    """The sign convention: phonopy's D(q) = Lambda(k) as matrices, q = P k / 2 pi (not only the spectra)."""
    rng = np.random.default_rng(404)
    for model in (yp.Model("fcc", "hertz", h=0.05, orientation=ORIENTED), yp.Model("triangular", "hertz", h=0.05)):
        g = strain_of(model, {"dgamma": 1e-6})
        ph = to_phonopy(model, dgamma=1e-6)
        k = random_k(model, g, rng, 16)
        D = ph.run_qpoints(reduced_q(ph, k), with_dynamical_matrices=True).dynamical_matrices
        L = lam(state(bond_arrays(model), g), k)
        d = model.dim
        assert np.abs(D[:, :d, :d] - L).max() <= 1e-14 * np.abs(L).max()
        assert np.all(D[:, d:, :] == 0) and np.all(D[:, :, d:] == 0)


def test_cell_symmetry_units():
    """The primitive cell is the sheared cell itself, point group 1, mass 1, factor 1, compact fc."""
    model = yp.Model("fcc", "hertz", h=0.05, orientation=ORIENTED)
    g = 1e-7  # spglib would find the cubic point group within its tolerance here
    ph = to_phonopy(model, gamma=g)
    assert np.abs(ph.primitive.cell - model.primitive_vectors(g)).max() <= 4e-16  # phonopy's P^-1 P: 1 ulp
    assert np.array_equal(ph.unitcell.cell, model.primitive_vectors(g))
    assert len(ph.primitive_symmetry.pointgroup_operations) == 1
    assert len(ph.symmetry.pointgroup_operations) == 1
    assert ph.primitive.masses.tolist() == [1.0]
    assert ph.unit_conversion_factor == FACTOR == 1.0
    assert ph.force_constants.shape == (1, 27, 3, 3)
    fc = ph.force_constants[0]
    assert np.abs(fc.sum(axis=0)).max() <= 1e-14 * np.abs(fc).max()  # acoustic sum rule
    slab = to_phonopy(yp.Model("triangular", "hertz", h=0.05), gamma=0.0)
    c = slab.primitive.cell
    assert c[2, 2] >= bridge.SLAB_HEIGHT and np.all(c[:2, 2] == 0) and np.all(c[2, :2] == 0)


# --------------------------------------------------------------------------- the supercell
def test_default_supercell_holds_the_bonds():
    assert default_supercell(yp.Model("fcc", "hertz", h=0.05), gamma=0.0).tolist() == np.diag([3, 3, 3]).tolist()
    assert default_supercell(yp.Model("triangular", "hertz", h=0.05), gamma=0.0).tolist() == [[3, 0], [0, 3]]
    S = default_supercell(yp.Model("fcc", "lj:2.5"), gamma=0.1)
    assert S[0, 0] >= 5


@pytest.mark.parametrize("model, supercell, why", [
    (yp.Model("fcc", "hertz", h=0.05), (3, 3, 1), "folds onto the origin"),
    (yp.Model("triangular", "hertz", h=0.05), (2, 1), "folds onto the origin"),
    (yp.Model("fcc", "lj:2.5"), 4, "another bond of a different K_R"),
    (yp.Model("fcc", "lj:2.5"), 3, "not phonopy's image"),
], ids=["fcc-331", "tri-21", "lj-4", "lj-3"])
def test_too_small_supercell_is_refused(model, supercell, why):
    with pytest.raises(ParameterError, match="too small") as err:
        to_phonopy(model, gamma=0.0 if model.potential.is_contact else 0.1, supercell=supercell)
    assert err.value.name == "supercell" and why in str(err.value)


@pytest.mark.parametrize("model", [yp.Model("fcc", "hertz", h=0.05, orientation=ORIENTED),
                                   yp.Model("triangular", "hertz", h=0.05)], ids=["fcc", "triangular"])
def test_r_and_minus_r_on_one_atom_is_exact(model):
    """S = 2 I puts R and -R on one atom: phonopy averages its two images, Lambda(k) at every k (accepted)."""
    g = strain_of(model, {"dgamma": 1e-6})
    ph = to_phonopy(model, dgamma=1e-6, supercell=2)
    k = random_k(model, g, np.random.default_rng(515))
    res = ph.run_qpoints(reduced_q(ph, k), with_eigenvectors=True)
    f = in_plane(res)[0] if model.dim == 2 else signed_square(res.frequencies)
    w = yp.omega2(model, k, g)
    assert np.abs(f - w).max() <= TOL * np.abs(w).max()


def test_larger_and_non_diagonal_supercells_are_exact():
    model = yp.Model("fcc", "hertz", h=0.05, orientation=ORIENTED)
    g = strain_of(model, {"dgamma": 1e-6})
    w = None
    for S in (4, (3, 4, 5), [[3, 1, 0], [0, 3, 0], [1, 0, -4]]):  # the last: det < 0, flipped to the same lattice
        ph = to_phonopy(model, dgamma=1e-6, supercell=S)
        k = random_k(model, g, np.random.default_rng(505))
        f = signed_square(ph.run_qpoints(reduced_q(ph, k)).frequencies)
        w = yp.omega2(model, k, g) if w is None else w
        assert np.abs(f - w).max() <= TOL * np.abs(w).max()


def test_folded_force_constants_exact_at_commensurate_k():
    """A too-small supercell folds K over the R that share an atom: exact at its own k-set (not beyond)."""
    model = yp.Model("fcc", "lj:2.5")
    g = 0.1
    S = 3 * np.eye(3, dtype=np.int64)
    ph = bridge._phonopy(model, g, S, strict=False)
    m = np.array(np.meshgrid(*[range(3)] * 3, indexing="ij")).reshape(3, -1).T
    k = (m / 3.0) @ model.reciprocal_vectors(g)  # the commensurate k of S = 3 I
    f = signed_square(ph.run_qpoints(reduced_q(ph, k)).frequencies)
    w = yp.omega2(model, k, g)
    assert np.abs(f - w).max() <= TOL * np.abs(w).max()
    k = random_k(model, g, np.random.default_rng(525))  # elsewhere: wrong, which is why it is refused
    f = signed_square(ph.run_qpoints(reduced_q(ph, k)).frequencies)
    w = yp.omega2(model, k, g)
    assert np.abs(f - w).max() > 1e-3 * np.abs(w).max()


# --------------------------------------------------------------------------- mesh DOS
def test_mesh_dos_against_vdos():
    """phonopy's tetrahedron DOS on a 16^3 mesh: 3 modes per atom, the same cumulative count as yp.vdos."""
    model = yp.Model("fcc", "hertz", h=0.05, orientation=ORIENTED)
    g = strain_of(model, {"dgamma": 1e-3})
    ph = to_phonopy(model, gamma=g)
    ph.run_mesh([16, 16, 16], is_gamma_center=True)
    v = yp.vdos(model, g, cells=16, method="tetrahedron", bins=40, backend="numpy")
    top = 1.01 * v.omega_edges[-1]
    ph.run_total_dos(freq_min=-0.0123, freq_max=top, freq_pitch=0.004)  # no sample point on omega = 0
    fp, dos = ph.total_dos.frequency_points, ph.total_dos.dos
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (dos[1:] + dos[:-1]) * np.diff(fp))])
    assert cum[-1] == pytest.approx(3.0, abs=1e-2)
    frac = (v.below + np.concatenate([[0.0], np.cumsum(v.counts)])) / v.modes
    for i in (10, 20, 30, 35):
        assert np.interp(v.omega_edges[i], fp, cum) / 3 == pytest.approx(frac[i], abs=1e-2)


def test_slab_dos_holds_the_in_plane_modes():
    """2D: the tetrahedron DOS sees the two in-plane branches (the flat out-of-plane band at 0 is a delta
    that no sample point off 0 sees)."""
    model = yp.Model("triangular", "hertz", h=0.05)
    ph = to_phonopy(model, gamma=0.0)
    ph.run_mesh([48, 48, 1], is_gamma_center=True)
    ph.run_total_dos(freq_min=-0.0123, freq_max=2.2, freq_pitch=0.004)
    assert np.trapezoid(ph.total_dos.dos, ph.total_dos.frequency_points) == pytest.approx(2.0, abs=1e-2)


# --------------------------------------------------------------------------- the file
def test_write_and_load_back(tmp_path):
    rng = np.random.default_rng(606)
    for model in (yp.Model("fcc", "hertz", h=0.05, orientation=ORIENTED, sense="negative"),
                  yp.Model("triangular", "hertz", h=0.05)):
        out = tmp_path / model.lattice.name
        path = write_phonopy(model, dgamma=1e-6, out_dir=out)
        assert path == out / "phonopy_params.yaml" and path.is_file()
        g = strain_of(model, {"dgamma": 1e-6})
        k = random_k(model, g, rng, 16)
        mine = to_phonopy(model, dgamma=1e-6)
        f0 = mine.run_qpoints(reduced_q(mine, k)).frequencies
        loaded = phonopy.load(path)  # phonopy's own loader: the VASP factor, the same eigenvalues
        assert loaded.unit_conversion_factor != 1.0
        loaded.unit_conversion_factor = 1.0
        f1 = loaded.run_qpoints(reduced_q(loaded, k)).frequencies
        f2 = read_phonopy(path).run_qpoints(reduced_q(mine, k)).frequencies
        scale = np.abs(f0).max() ** 2
        for f in (f1, f2):  # the file holds 15 decimals
            assert np.abs(signed_square(f) - signed_square(f0)).max() <= TOL * scale
        text = path.read_text()
        assert "frequency_unit_conversion_factor: 1.000000" in text and f"gamma: \"{g!r}\"" in text


def test_phonopy_load_command_reads_the_file(tmp_path):
    """``phonopy-load --factor 1 --nosym --mesh``: its mesh.yaml frequencies (10 decimals) are omega."""
    import shutil

    import yaml

    exe = shutil.which("phonopy-load")
    if exe is None:
        pytest.skip("the phonopy-load command is not on PATH")
    model = yp.Model("fcc", "hertz", h=0.05, orientation=ORIENTED)
    g = strain_of(model, {"dgamma": 1e-6})
    write_phonopy(model, dgamma=1e-6, out_dir=tmp_path)
    subprocess.run([exe, "phonopy_params.yaml", "--factor", "1", "--nosym", "--mesh", "4", "4", "4"], cwd=tmp_path,
                   capture_output=True, text=True, check=True, timeout=300)
    mesh = yaml.safe_load((tmp_path / "mesh.yaml").read_text())["phonon"]
    k = np.array([p["q-position"] for p in mesh]) @ model.reciprocal_vectors(g)
    f = np.array([[b["frequency"] for b in p["band"]] for p in mesh])
    assert len(mesh) >= 32 and np.abs(signed_square(f) - yp.omega2(model, k, g)).max() <= 1e-8


def test_read_refuses_unsafe_yaml(tmp_path):
    marker = tmp_path / "ran"
    bad = tmp_path / "bad.yaml"
    bad.write_text(f"phonopy: {{}}\nunit_cell: !!python/object/apply:os.system ['touch {marker}']\n")
    with pytest.raises(ParameterError) as err:
        read_phonopy(bad)
    assert err.value.name == "path" and not marker.exists()
    with pytest.raises(ParameterError):
        read_phonopy(tmp_path / "missing.yaml")
    (tmp_path / "other.yaml").write_text("a: 1\n")
    with pytest.raises(ParameterError, match="not a phonopy"):
        read_phonopy(tmp_path / "other.yaml")
    (tmp_path / "broken.yaml").write_text("phonopy: {}\nunit_cell: 1\n")
    with pytest.raises(ParameterError, match="cannot load"):
        read_phonopy(tmp_path / "broken.yaml")
    good = write_phonopy(MODEL, gamma=0.0, out_dir=tmp_path / "w")
    text = good.read_text().replace("frequency_unit_conversion_factor: 1.000000", "frequency_unit_conversion_factor: nan")
    (tmp_path / "nan.yaml").write_text(text)
    with pytest.raises(ParameterError, match="conversion_factor"):
        read_phonopy(tmp_path / "nan.yaml")


def test_write_refuses_bad_targets(tmp_path):
    model = yp.Model("triangular", "hertz", h=0.05)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ParameterError) as err:
        write_phonopy(model, gamma=0.0, out_dir=blocker / "sub")
    assert err.value.name == "out_dir"
    with pytest.raises(ParameterError) as err:
        write_phonopy(model, gamma=0.0, out_dir=tmp_path, filename="../escape.yaml")
    assert err.value.name == "filename"


# --------------------------------------------------------------------------- hostile input
MODEL = yp.Model("triangular", "hertz", h=0.05)


@pytest.mark.parametrize("kw, name", [
    ({"gamma": math.nan}, "gamma"), ({"gamma": "0.1"}, "gamma"), ({"gamma": math.inf}, "gamma"),
    ({"gamma": [0.0, 0.1]}, "gamma"), ({"gamma": 1j}, "gamma"), ({"gamma": 5.0}, "gamma"),
    ({"dgamma": -1e-3}, "dgamma"), ({"dgamma": math.nan}, "dgamma"), ({}, "gamma"),
    ({"gamma": 0.0, "dgamma": 1e-3}, "gamma"),
])
def test_bad_strain_is_refused(kw, name):
    with pytest.raises(ParameterError) as err:
        to_phonopy(MODEL, **kw)
    assert err.value.name == name


@pytest.mark.parametrize("supercell", [
    10**6, 10**30, (10**5, 10**5), [[10**9, 0], [0, 10**9]], [[MAX_ATOMS, 0], [0, 2]], True, 0, -3, 2.5, "3",
    [[1, 2], [2, 4]], np.eye(3, dtype=int) * 3, [3, 3, 3], [[1.5, 0], [0, 3]], math.nan,
])
def test_bad_supercell_is_refused_before_allocating(supercell):
    import tracemalloc

    tracemalloc.start()
    try:
        with pytest.raises(ParameterError) as err:
            to_phonopy(MODEL, gamma=0.0, supercell=supercell)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert err.value.name == "supercell"
    assert peak < 50e6


def test_not_a_model_and_bad_k():
    with pytest.raises(ParameterError) as err:
        to_phonopy("fcc", gamma=0.0)
    assert err.value.name == "model"
    ph = to_phonopy(MODEL, gamma=0.0)
    for k in ([np.nan, 0.0], [1.0], "k"):
        with pytest.raises(ParameterError):
            reduced_q(ph, k)


# --------------------------------------------------------------------------- import hygiene
def test_only_the_bridge_imports_phonopy():
    for path in SRC.rglob("*.py"):
        if path.parts[-2] == "interop":
            continue
        tree = ast.parse(path.read_text())
        names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        names |= {n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        assert not [x for x in names if x.split(".")[0] == "phonopy"], path
    code = "import sys, yieldphonon, yieldphonon.interop; print('phonopy' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True).stdout.strip() == "False"
