"""Bands along high-symmetry paths: omega_j against the spectrum and a brute-force reference, the labelled
points where they belong (fcc, bcc, sc, triangular, square), the path under strain (F^-T), the soft branch
past yield, band.yaml and the Dataset read back, the CLI, hostile input, the scene's figure anatomy."""

import importlib.util
import itertools
import math
import pathlib

import numpy as np
import pytest

from reference import crystal as ref
from yieldphonon.errors import ParameterError
from yieldphonon.model import Model
from yieldphonon.numeric.bandpath import BandPath, band_path, soft_point, tex_label
from yieldphonon.numeric.modefile import write_band_yaml
from yieldphonon.numeric.spectrum import omega2
from yieldphonon.numeric.yielding import continuum_yield

pytest.importorskip("seekpath")

X110 = "x=[1-10],y=[111]"
X110_REF = ((1, -1, 0), (1, 1, 1))


@pytest.fixture(scope="module")
def fcc():
    return Model("fcc", "hertz", h=0.05, orientation=X110)


@pytest.fixture(scope="module")
def tri():
    return Model("triangular", "hertz", h=0.05)


def _crystal_k(model, k):
    """Lab k -> the crystal frame (lab = Q crystal)."""
    return np.asarray(k) @ model.orientation.Q


def _on_zone_boundary(model, k, gamma):
    """|k| equals the distance to the nearest reciprocal lattice point (k on the first zone's surface)."""
    B = model.reciprocal_vectors(gamma)
    G = np.array(list(itertools.product(range(-3, 4), repeat=model.dim))) @ B
    d = np.linalg.norm(k - G, axis=1)
    r = np.linalg.norm(k)
    return abs(d.min() - r) <= 1e-12 * r and np.sum(d < r * (1 + 1e-9)) >= 2


# --------------------------------------------------------------------------- the numbers
@pytest.mark.parametrize("case", ["fcc", "tri"])
def test_frequencies_equal_omega2_at_every_strain(case, fcc, tri):
    model = fcc if case == "fcc" else tri
    gc = continuum_yield(model).gamma_c
    gammas = [0.0, 0.05, 0.5 * gc, -0.03]
    bp = band_path(model, gamma=gammas, points=9)
    assert isinstance(bp, BandPath) and bp.omega2.shape == (4, len(bp.q), model.dim)
    for s, g in enumerate(gammas):
        assert np.array_equal(bp.k[s], bp.q @ model.reciprocal_vectors(g))
        assert np.array_equal(bp.omega2[s], omega2(model, bp.k[s], g))
        # k_sheared = F^-T k_unsheared (row vectors: k F^-1)
        F = model.loading.F(g)
        assert np.allclose(bp.k[s], bp.k[0] @ np.linalg.inv(F), rtol=0, atol=1e-13)
    assert np.array_equal(bp.omega, np.sign(bp.omega2) * np.sqrt(np.abs(bp.omega2)))
    assert np.array_equal(bp.distance_strained[0], bp.distance)
    assert not np.allclose(bp.distance_strained[1], bp.distance)


@pytest.mark.parametrize("lattice,pot,kw,ori", [("fcc", "hertz", {"h": 0.05, "orientation": X110}, X110_REF),
                                                ("fcc", "hertz", {"h": 0.05}, None),
                                                ("bcc", "hertz", {"h": 0.05}, None),
                                                ("sc", "lj:2.5", {}, None),
                                                ("triangular", "hertz", {"h": 0.05}, None),
                                                ("square", "wca", {}, None)])
@pytest.mark.parametrize("gamma", [0.0, 0.07])
def test_labelled_points_against_the_brute_force_reference(lattice, pot, kw, ori, gamma):
    m = Model(lattice, pot, **kw)
    bp = band_path(m, gamma=gamma, points=3)
    S = ref.primitive_lab(lattice, m.spacing, gamma, ref.rotation(ori))
    labels = list(bp.points)
    K = np.array([bp.points[p] for p in labels]) @ m.reciprocal_vectors(gamma)
    want = np.linalg.eigvalsh(ref.dynmat(S, ref.POTS[pot], K))
    got = omega2(m, K, gamma)
    assert np.allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
    # and the band path holds exactly these values at its labelled points
    pos, tick = bp.ticks()
    for p, name in zip(pos, tick):
        j = int(np.argmin(np.abs(bp.distance - p)))
        first = name.split("|")[0]
        assert np.allclose(bp.omega2[0, j], want[labels.index(first)], rtol=1e-12, atol=1e-12 * np.abs(want).max())


def test_fcc_points_are_where_they_belong(fcc):
    bp = band_path(fcc, points=2)
    a = math.sqrt(2) * fcc.spacing  # the cube
    B = fcc.reciprocal_vectors(0.0)
    want = {"X": (0, 0, 2), "L": (1, 1, 1), "W": (0, 1, 2), "K": (0, 1.5, 1.5), "U": (0.5, 0.5, 2)}  # in pi / a
    dist = {"X": 2.0, "L": math.sqrt(3), "W": math.sqrt(5), "K": 3 / math.sqrt(2), "U": 3 / math.sqrt(2)}
    assert set(want) <= set(bp.points) and np.array_equal(bp.points["GAMMA"], np.zeros(3))
    for name, comps in want.items():
        k = bp.points[name] @ B
        assert abs(np.linalg.norm(k) * a / math.pi - dist[name]) < 1e-12, name
        kc = np.sort(np.abs(_crystal_k(fcc, k))) * a / math.pi  # cube components, up to the cubic symmetry
        assert np.allclose(kc, comps, rtol=0, atol=1e-12), name
        assert _on_zone_boundary(fcc, k, 0.0), name
    # the ticks sit at the cumulative segment lengths: Gamma-X is 2 pi / a
    pos, lab = bp.ticks()
    assert lab[:3] == ["GAMMA", "X", "U|K"] and abs(pos[1] - 2 * math.pi / a) < 1e-12
    assert "seekpath" in bp.source and "cF" in bp.source


@pytest.mark.parametrize("lattice,points", [("bcc", {"H": 2.0, "N": math.sqrt(2), "P": math.sqrt(3)}),
                                            ("sc", {"X": 1.0, "M": math.sqrt(2), "R": math.sqrt(3)})])
def test_bcc_and_sc_points(lattice, points):
    m = Model(lattice, "hertz", h=0.05)
    a = m.spacing * {"bcc": 2 / math.sqrt(3), "sc": 1.0}[lattice]
    bp = band_path(m, points=2)
    for name, d in points.items():
        k = bp.points[name] @ m.reciprocal_vectors(0.0)
        assert abs(np.linalg.norm(k) * a / math.pi - d) < 1e-12, name
        assert _on_zone_boundary(m, k, 0.0), name


def test_2d_points_and_paths(tri):
    bp = band_path(tri, points=2)
    a = tri.spacing
    assert [s for s in bp.segments] == [("GAMMA", "M"), ("M", "K"), ("K", "GAMMA")]
    M, K = (bp.points[p] @ tri.reciprocal_vectors(0.0) for p in ("M", "K"))
    assert abs(np.linalg.norm(M) - 2 * math.pi / (math.sqrt(3) * a)) < 1e-12
    assert abs(np.linalg.norm(K) - 4 * math.pi / (3 * a)) < 1e-12
    assert abs((K - M) @ M) < 1e-12  # M is the middle of a zone edge, K its end
    assert _on_zone_boundary(tri, M, 0.0) and _on_zone_boundary(tri, K, 0.0)
    # K is a corner: three lattice points at the same distance
    G = np.array(list(itertools.product(range(-2, 3), repeat=2))) @ tri.reciprocal_vectors(0.0)
    assert np.sum(np.abs(np.linalg.norm(K - G, axis=1) - np.linalg.norm(K)) < 1e-12) == 3
    sq = Model("square", "hertz", h=0.05)
    bs = band_path(sq, points=2)
    assert [s for s in bs.segments] == [("GAMMA", "X"), ("X", "M"), ("M", "GAMMA")]
    X, Mq = (bs.points[p] @ sq.reciprocal_vectors(0.0) for p in ("X", "M"))
    assert abs(np.linalg.norm(X) - math.pi / sq.spacing) < 1e-12
    assert abs(np.linalg.norm(Mq) - math.sqrt(2) * math.pi / sq.spacing) < 1e-12


@pytest.mark.parametrize("case", ["fcc", "tri"])
def test_labels_keep_their_phases_under_strain(case, fcc, tri, rng):
    """The same reduced q at every strain: e^{i k.R} on each lattice vector R = n.s is the unsheared one
    (k.R = 2 pi q.n), so a labelled point keeps its mode pattern. F^-T is not a rotation: the sheared point is
    not on the sheared zone's own boundary (that moves differently), only on the image of the unsheared one."""
    model = fcc if case == "fcc" else tri
    bp = band_path(model, gamma=[0.0, 0.04, 0.09], points=2)
    n = rng.integers(-5, 6, size=(20, model.dim))
    for s, st in enumerate(bp.strains):
        R = n @ model.primitive_vectors(st.gamma)
        for name, q in bp.points.items():
            k = q @ model.reciprocal_vectors(st.gamma)
            assert np.allclose(R @ k, 2 * np.pi * (n @ q), rtol=0, atol=1e-12), (name, st.gamma)
            if st.gamma == 0 and name != "GAMMA":
                assert _on_zone_boundary(model, k, 0.0), name
    sheared = [_on_zone_boundary(model, q @ model.reciprocal_vectors(0.09), 0.09) for p, q in bp.points.items()
               if p != "GAMMA"]
    assert not all(sheared)


# --------------------------------------------------------------------------- past yield
@pytest.mark.parametrize("case", ["fcc", "tri"])
def test_soft_branch_goes_negative_past_yield(case, fcc, tri):
    model = fcc if case == "fcc" else tri
    cy = continuum_yield(model)
    # S_c lies on the zone boundary along u_c at gamma_c
    k = soft_point(model) @ model.reciprocal_vectors(cy.gamma_c)
    assert np.allclose(k / np.linalg.norm(k), cy.u_c, atol=1e-12)
    assert _on_zone_boundary(model, k, cy.gamma_c)
    below = band_path(model, dgamma=[1e-2, 1e-4], path="GAMMA-S_c", points=41)
    past = band_path(model, gamma=1.02 * cy.gamma_c, path="G-S_c", points=41)
    assert np.all(below.omega[:, 1:, 0] > 0)
    w = past.omega[0, :, 0]
    assert w[0] == 0 and np.all(w[1:6] < 0) and np.min(w) < -0.05
    assert any("past the yield strain" in x for x in past.warnings)
    # the same with the point given by hand, along u_c half-way to the boundary (special=)
    q = 0.5 * soft_point(model)
    mine = band_path(model, gamma=1.02 * cy.gamma_c, path=[("O", "half")], points=21,
                     special={"O": np.zeros(model.dim), "half": q})
    assert np.all(mine.omega[0, 1:, 0] < 0) and mine.source == "given points"
    # the standard path does not pass through the soft direction: it stays positive there
    std = band_path(model, gamma=1.02 * cy.gamma_c, points=21)
    assert np.all(std.omega[0][np.any(std.q != 0, axis=1), 0] > 0)


# --------------------------------------------------------------------------- files
def test_band_yaml_round_trip(tmp_path, fcc, tri):
    yaml = pytest.importorskip("yaml")
    for model in (fcc, tri):
        bp = band_path(model, dgamma=[1e-2, 1e-5], points=7)
        with pytest.raises(ParameterError, match="strain"):
            write_band_yaml(bp, tmp_path / "x.yaml")
        for s in (0, 1):
            path = tmp_path / f"band{model.dim}_{s}.yaml"
            write_band_yaml(bp, path, strain=s)
            d = yaml.safe_load(path.read_text())
            n = len(bp.q)
            assert d["nqpoint"] == n and d["npath"] == len(bp.segments) == len(d["labels"])
            assert d["segment_nqpoint"] == list(bp.segment_nqpoint) and d["natom"] == 1
            assert d["labels"] == [[tex_label(a), tex_label(b)] for a, b in bp.segments]
            q = np.array([p["q-position"] for p in d["phonon"]])
            assert q.shape == (n, 3) and np.array_equal(q[:, :model.dim], bp.q)
            dist = np.array([p["distance"] for p in d["phonon"]])
            assert np.array_equal(dist, bp.distance_strained[s] / (2 * np.pi))
            freq = np.array([[b["frequency"] for b in p["band"]] for p in d["phonon"]])
            assert np.array_equal(freq, bp.omega[s])
            rec = np.array(d["reciprocal_lattice"])[:model.dim, :model.dim]
            assert np.allclose(2 * np.pi * rec, model.reciprocal_vectors(bp.strains[s].gamma), rtol=1e-15)
            y = d["yieldphonon"]
            assert y["gamma"] == bp.strains[s].gamma and y["provenance"]["model"]["lattice"] == model.lattice.name
    # phonopy's own reader: labels and the break X-U | K-Gamma
    bp_script = pytest.importorskip("phonopy.cui.phonopy_bandplot_script")
    bp = band_path(fcc, points=5)
    write_band_yaml(bp, tmp_path / "band.yaml")
    dist, freq, qs, seg, labels = bp_script._read_band_yaml(str(tmp_path / "band.yaml"))
    assert np.array_equal(freq, bp.omega[0]) and list(seg) == [5] * 6
    names, connections, *_ = bp_script._arrange_band_data(dist, freq, qs, seg, labels)
    assert names == [tex_label(x) for x in ("GAMMA", "X", "U", "K", "GAMMA", "L", "W", "X")]
    assert connections == [True, False, True, True, True, False]


def test_dataset_coordinates_and_netcdf(tmp_path, fcc):
    xr = pytest.importorskip("xarray")
    bp = band_path(fcc, dgamma=[1e-2, 1e-4], points=5)
    ds = bp.to_dataset({"what": "test"}, [1e-2, 1e-4])
    assert dict(ds["omega"].sizes) == {"strain": 2, "point": 30, "branch": 3}
    assert {"distance", "tick_distance", "tick_label", "segment"} <= set(ds.coords)
    assert list(ds["tick_label"].values) == bp.ticks()[1]
    assert float(ds.sel(dgamma=1e-4)["gamma"]) == bp.strains[1].gamma
    ds.to_netcdf(tmp_path / "b.nc", engine="scipy")
    back = xr.open_dataset(tmp_path / "b.nc", engine="scipy")
    assert np.array_equal(back["omega"].values, bp.omega) and list(back["tick_label"].values) == bp.ticks()[1]
    s = bp.to_json()
    assert s["tick_labels"] == bp.ticks()[1] and len(s["omega"]) == 2 and "GAMMA" in bp.text()


# --------------------------------------------------------------------------- hostile input
@pytest.mark.parametrize("kw,name", [
    ({"gamma": float("nan")}, "gamma"), ({"gamma": [0.0, float("inf")]}, "gamma"),
    ({"dgamma": [1e-2, float("nan")]}, "dgamma"),
    ({"gamma": 0.0, "dgamma": 1e-3}, "gamma"), ({"gamma": "0.1"}, "gamma"),
    ({"path": "GAMMA-Q"}, "path"), ({"path": "GAMMA"}, "path"), ({"path": "GAMMA-X--M"}, "path"),
    ({"path": "__import__('os').system('touch PWNED')"}, "path"), ({"path": "GAMMA-X; import os"}, "path"),
    ({"path": "{0.__class__}"}, "path"), ({"path": "G-" * 300 + "G"}, "path"), ({"path": [("GAMMA",)]}, "path"),
    ({"path": 42}, "path"), ({"path": [("GAMMA", "M")] * 101}, "path"),
    ({"points": 1}, "points"), ({"points": 10**9}, "points"), ({"points": 2.5}, "points"), ({"points": True}, "points"),
    ({"special": {"bad label": (0.1, 0.0)}}, "special"), ({"special": {"P": (float("nan"), 0.0)}}, "special"),
    ({"special": {"P": (0.1, 0.2, 0.3)}}, "special"), ({"special": {"P": (1e9, 0.0)}}, "special"),
    ({"gamma": list(np.linspace(0, 0.1, 101))}, "gamma"),
])
def test_hostile_input_is_a_parameter_error(kw, name, tri, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ParameterError) as err:
        band_path(tri, **kw)
    assert err.value.name == name
    assert not (tmp_path / "PWNED").exists()


def test_other_refusals(tmp_path, tri):
    with pytest.raises(ParameterError, match="model"):
        band_path("triangular")
    with pytest.raises(ParameterError, match="path"):  # an oblique lattice has no standard path ...
        band_path(Model([[1.0, 0.0], [0.3, 1.4]], "hertz", h=0.05))
    obl = band_path(Model([[1.0, 0.0], [0.3, 1.4]], "hertz", h=0.05), path="O-Y", points=3,  # ... but takes one
                    special={"O": (0.0, 0.0), "Y": (0.0, 0.5)})
    assert obl.omega.shape == (1, 3, 2)
    with pytest.raises(ParameterError, match="strains x segments x points"):
        band_path(tri, gamma=list(np.linspace(0, 0.1, 100)), path="G-M-K-G-M-K-G", points=10_001)
    bp = band_path(tri, points=3)
    with pytest.raises(ParameterError, match="strain"):
        write_band_yaml(bp, tmp_path / "b.yaml", strain=1)
    with pytest.raises(ParameterError, match="band_path"):
        write_band_yaml({"omega": 1}, tmp_path / "b.yaml")
    assert band_path(tri, path="g-m-k-Γ", points=2).segments == (("GAMMA", "M"), ("M", "K"), ("K", "GAMMA"))


# --------------------------------------------------------------------------- command line
def _cli(capsys, *argv):
    from yieldphonon.cli import main

    try:
        code = main(list(argv))
    except SystemExit as exc:  # argparse's refusals
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_path(tmp_path, capsys):
    yaml = pytest.importorskip("yaml")
    code, out, err = _cli(capsys, "dispersion", "path", "--h", "0.05", "--gamma", "0,0.114", "--path",
                          "GAMMA-M-K-GAMMA-S_c", "--points", "11", "--out", str(tmp_path / "b.yaml"))
    assert code == 0, err
    files = sorted(p.name for p in tmp_path.iterdir())
    assert files == ["b.0.yaml", "b.1.yaml"]
    d = yaml.safe_load((tmp_path / "b.1.yaml").read_text())
    assert min(b["frequency"] for p in d["phonon"] for b in p["band"]) < 0  # past yield, on Gamma-S_c
    code, out, err = _cli(capsys, "dispersion", "path", "--lattice", "fcc", "--h", "0.05", "--orientation", X110,
                          "--dgamma", "1e-2,1e-4", "--points", "5", "--json")
    assert code == 0, err
    import json

    j = json.loads(out)
    assert j["what"] == "path" and j["tick_labels"][:3] == ["GAMMA", "X", "U|K"] and len(j["omega"]) == 2
    for bad, flag in [(["--path", "__import__('os')"], "--path"), (["--path", "GAMMA-Q"], "--path"),
                      (["--points", "1"], "--points"), (["--out", str(tmp_path / "b.csv")], "--out")]:
        code, out, err = _cli(capsys, "dispersion", "path", "--h", "0.05", *bad)
        assert code == 2 and flag in err and len(err.strip().splitlines()) == 1, err


# --------------------------------------------------------------------------- the scene (not registered)
def _scene_tests():
    path = pathlib.Path(__file__).resolve().parents[1] / "scenes" / "test_scenes.py"
    spec = importlib.util.spec_from_file_location("_scene_tests", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_band_paths_scene_passes_the_figure_checks():
    pytest.importorskip("matplotlib")
    from yieldphonon.scenes.bands import band_paths

    r = band_paths(quick=True)
    ts = _scene_tests()
    res = {"band_paths": r}
    for check in (ts.test_scene_result, ts.test_no_text_below_8_pt, ts.test_quick_figures_say_so,
                  ts.test_every_legend_entry_is_a_visible_curve, ts.test_figure_anatomy):
        check(res, "band_paths")
    m = r.metrics
    assert m["fcc_sign_change"] and m["triangular_sign_change"]
    assert abs(m["fcc_label_k"]["X"] * math.sqrt(2) * 0.95 - 2 * math.pi) < 1e-12
    assert m["fcc_tick_labels"][-2:] == ["X|GAMMA", "S_c"]


# --------------------------------------------------------------------------- crystals with a basis
@pytest.mark.parametrize("gamma", [0.0, 0.04])
def test_hcp_bands_have_every_branch_and_the_hexagonal_points(gamma):
    from yieldphonon.model import BasisModel
    from yieldphonon.numeric.basis import omega2 as basis_omega2

    m = BasisModel("hcp", "hertz", h=0.05)  # crystal axes = lab axes: a1 along x, c along z
    bp = band_path(m, gamma=gamma, points=9)
    assert "hP" in bp.source and bp.omega2.shape == (1, 9 * len(bp.segments), 6)
    assert [s[0] for s in bp.segments[:4]] == ["GAMMA", "M", "K", "GAMMA"] and bp.segments[3][1] == "A"
    a, c = m.spacing, m.spacing * math.sqrt(8 / 3)
    k0 = {name: q @ m.reciprocal_vectors(0.0) for name, q in bp.points.items()}
    assert abs(np.linalg.norm(k0["A"]) - math.pi / c) <= 1e-12 * math.pi / c  # A = (0, 0, pi / c)
    assert abs(np.linalg.norm(k0["M"]) - 2 * math.pi / (math.sqrt(3) * a)) <= 1e-12
    assert abs(np.linalg.norm(k0["K"]) - 4 * math.pi / (3 * a)) <= 1e-12
    F = np.eye(3)
    F[0, 1] = gamma
    assert np.allclose(bp.k[0], (np.linalg.inv(F).T @ (bp.q @ m.reciprocal_vectors(0.0)).T).T, rtol=0, atol=1e-13)
    w = bp.omega2[0]
    direct = np.asarray(basis_omega2(m, bp.k[0], gamma))
    off = np.any(bp.k[0] != 0, axis=1)
    assert np.array_equal(w[off], direct[off])  # the relaxed crystal's branches, as numeric.basis gives them
    assert np.all(w[~off][:, :3] == 0) and np.all(w[~off][:, 3:] > 0.5)  # acoustic zeros, optical at Gamma
    assert np.all(w[off] > 0)  # stable along the whole path at these strains


def test_cli_path_of_a_basis_crystal_and_what_it_refuses(tmp_path, capsys):
    yaml = pytest.importorskip("yaml")
    code, out, err = _cli(capsys, "dispersion", "path", "--lattice", "hcp", "--h", "0.05", "--orientation",
                          "x=[2-1-10],y=[0001]", "--gamma", "0.05", "--points", "5", "--out", str(tmp_path / "h.yaml"))
    assert code == 0, err
    d = yaml.safe_load((tmp_path / "h.yaml").read_text())
    assert d["natom"] == 2 and all(len(p["band"]) == 6 for p in d["phonon"])
    code, out, err = _cli(capsys, "dispersion", "path", "--lattice", "square-ab", "--h", "0.05", "--json")
    assert code == 0, err
    import json

    assert json.loads(out)["tick_labels"][:3] == ["GAMMA", "X", "M"]
    code, out, err = _cli(capsys, "dispersion", "path", "--lattice", "hcp", "--h", "0.05", "--orientation",
                          "x=[2-1-10],y=[0001]", "--dgamma", "1e-3", "--points", "3", "--json")
    assert code == 0, err
    from yieldphonon.model import BasisModel
    from yieldphonon.numeric.basis.criteria import basis_stability

    r = basis_stability(BasisModel("hcp", "hertz", h=0.05, orientation="x=[2-1-10],y=[0001]"))
    assert r.first == "long-wave" and json.loads(out)["gamma"] == [r.long_wave.gamma - 1e-3]
    for argv, flag in [(["dispersion", "path", "--lattice", "square-ab", "--h", "0.05", "--dgamma", "1e-3"],
                        "--dgamma"),  # optical-gamma fails first: no Delta_gamma from the long-wave strain
                       (["dispersion", "angle", "--lattice", "square-ab", "--h", "0.05", "--dgamma", "1e-4"],
                        "--dgamma"),
                       (["dispersion", "mode", "--lattice", "hcp", "--h", "0.05", "--gamma", "0", "--cells", "2",
                         "--k", "0,0,0.1", "--branch", "6"], "--branch"),  # 6 branches: 0..5
                       (["dispersion", "path", "--lattice", "hcp", "--h", "0.05", "--orientation",
                         "x=[2-1-11],y=[0001]"], "--orientation")]:
        code, out, err = _cli(capsys, *argv)
        assert code == 2 and flag in err and len(err.strip().splitlines()) == 1, err
