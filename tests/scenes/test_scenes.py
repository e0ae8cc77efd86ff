"""The scenes: every one runs at quick size; the figures are fit to publish; the metrics are the numeric layer's.

Figure properties checked on every scene: no text below 8 pt, every legend entry
a visible artist with data inside its axes, the quick stamp; per scene: the exact
zone polygon (fig3a), the kink (fig2a), Delta_gamma = 1e-6 visible over 1e-8
(fig3b), the inset clear of the slope guides (fig4), the crossover explained
(fig5), no D / law ratio at gamma = 0 (fig3d, fcc_vdos). Saving writes PNG, PDF and
SVG with metadata, and the data with provenance. A fresh interpreter proves that
running all of them imports neither SymPy nor pyplot.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

pytest.importorskip("matplotlib")

NO_LEGEND = {"fig2a", "fig3a"}  # like the paper: one curve and annotations; colour maps
NAMES = ["fig2a", "fig2b", "fig3a", "fig3b", "fig3c", "fig3d", "fig4", "fig5",
         "fcc_criteria", "fcc_angular", "fcc_line", "fcc_vdos", "fcc_collapse", "fcc_surface", "band_paths", "hcp"]


def test_registry_lists_every_panel_and_the_3d_scenes():
    from yieldphonon.scenes import PAPER_SCENES, SCENES, SCENES_3D

    assert list(SCENES) == NAMES
    assert PAPER_SCENES == tuple(NAMES[:8]) and SCENES_3D == tuple(NAMES[8:14])


def test_unknown_scene_is_a_parameter_error():
    from yieldphonon.errors import ParameterError
    from yieldphonon.scenes import get

    with pytest.raises(ParameterError, match="SCENE"):
        get("fig9")


# --------------------------------------------------------------------------- #
# every scene, in process
# --------------------------------------------------------------------------- #
@pytest.fixture(scope="module")
def results():
    from yieldphonon.scenes import get

    return {n: get(n)(quick=True) for n in NAMES}


def _drawn(fig):
    from yieldphonon.scenes import style

    with style():
        fig.canvas.draw()
    return fig


def _texts(fig):
    from matplotlib.text import Text

    return [t for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_scene_result(results, name):
    from matplotlib.figure import Figure

    from yieldphonon.outputs import Variable

    r = results[name]
    assert r.name == name and r.quick and r.size == "quick"
    assert isinstance(r.figure, Figure) and r.figure.canvas.__class__.__name__ == "FigureCanvasAgg"
    assert r.data and all(isinstance(v, Variable) for v in r.data.values())
    assert r.metrics and r.seconds > 0
    json.dumps(r.provenance())
    from yieldphonon.outputs import json_metrics

    json.dumps(json_metrics(r.metrics))


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_no_text_below_8_pt(results, name):
    fig = _drawn(results[name].figure)
    small = [(t.get_text()[:30], t.get_fontsize()) for t in _texts(fig) if t.get_fontsize() < 8 - 1e-9]
    assert not small


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_quick_figures_say_so(results, name):
    fig = results[name].figure
    assert any(t.get_gid() == "stamp-quick" and "QUICK" in t.get_text() for t in _texts(fig))


def _artists_with_label(fig, label):
    out = []
    for ax in fig.axes:
        for a in list(ax.lines) + list(ax.collections) + list(ax.patches):
            if a.get_label() == label:
                out.append((ax, a))
    return out


def _has_visible_data(ax, artist):
    from matplotlib.lines import Line2D

    if not artist.get_visible():
        return False
    if isinstance(artist, Line2D):
        x, y = (np.asarray(v, dtype=float) for v in artist.get_data())
        (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
        inside = np.isfinite(x) & np.isfinite(y) & (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
        return bool(np.any(inside)) and (artist.get_linestyle() not in ("None", "", " ") or artist.get_marker()
                                         not in ("None", "", " ", None))
    return True


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_every_legend_entry_is_a_visible_curve(results, name):
    fig = _drawn(results[name].figure)
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)
    legends += [a for ax in fig.axes for a in ax.artists if a.__class__.__name__ == "Legend"]
    assert legends or name in NO_LEGEND
    fb = fig.bbox
    for leg in legends:
        assert leg.get_visible()
        lb = leg.get_window_extent()
        assert lb.x0 >= fb.x0 - 1 and lb.x1 <= fb.x1 + 1 and lb.y0 >= fb.y0 - 1 and lb.y1 <= fb.y1 + 1
        for text in leg.get_texts():
            found = _artists_with_label(fig, text.get_text())
            assert found, f"legend entry {text.get_text()!r} has no artist"
            assert any(_has_visible_data(ax, a) for ax, a in found), f"{text.get_text()!r} is not visible"


@pytest.mark.slow
def test_fig3a_zone_is_the_exact_polygon(results):
    from yieldphonon.numeric.zone import zone_polygon

    r = results["fig3a"]
    gammas = r.data["gamma"].data
    lines = {l.get_gid(): l for ax in r.figure.axes for l in ax.lines if (l.get_gid() or "").startswith("zone-")}
    assert len(lines) == len(gammas) == 3
    for i, g in enumerate(gammas):
        z = zone_polygon(r.model, float(g))
        x, y = lines[f"zone-{i}"].get_data()
        closed = np.vstack([z, z[:1]])
        assert np.array_equal(np.column_stack([x, y]), closed)
        assert np.array_equal(r.data[f"zone_{i}"].data, z)
    assert r.metrics["zone_vertices"] == [6, 6, 6]
    # the soft cross: the soft part of the zone grows near yield
    f = r.metrics["soft_fraction"]
    assert f[0] < f[1] <= f[2]


@pytest.mark.slow
def test_fig2a_kink_marked_and_explained(results):
    r = results["fig2a"]
    (k,) = r.metrics["kinks"]
    assert 0.087 < k["gamma"] < 0.088
    assert k["from"] == ["1/6", "1/6"] and k["to"] == ["0", "1/6"]
    fig = r.figure
    assert any(l.get_gid() == "kink" for ax in fig.axes for l in ax.lines)
    assert any("kink" in t.get_text() and "softest" in t.get_text() for t in _texts(fig))
    assert any("kink" in n for n in r.notes)


@pytest.mark.slow
def test_fig3b_1e6_not_hidden_under_1e8(results):
    r = results["fig3b"]
    ax = r.figure.axes[0]
    by = {l.get_label(): l for l in ax.lines}
    a, b = by[r"$\Delta\gamma=10^{-6}$"], by[r"$\Delta\gamma=10^{-8}$"]
    assert a.get_zorder() > b.get_zorder()
    assert a.get_linestyle() != b.get_linestyle()
    # where they coincide the panel says so
    k = r.parameters["k"]
    for j, pairs in enumerate(r.metrics["coinciding"]):
        if pairs:
            notes = [t.get_text() for t in r.figure.axes[j].texts if t.get_gid() == "note"]
            assert any("coincide" in n for n in notes), k[j]
    assert any(r.metrics["coinciding"])


@pytest.mark.slow
def test_fig4_inset_hides_no_slope_guide(results):
    fig = _drawn(results["fig4"].figure)
    ax = fig.axes[0]
    (ins,) = ax.child_axes
    ib = ins.get_window_extent()
    guides = [l for l in ax.lines if (l.get_gid() or "").startswith("slope-")]
    assert {g.get_gid() for g in guides} == {"slope-1", "slope-2"}
    for g in guides:
        gb = g.get_window_extent()
        assert not gb.overlaps(ib), g.get_gid()


@pytest.mark.slow
def test_fig5_crossover_against_the_caption(results):
    from yieldphonon.numeric.asymptotics import near_yield

    r = results["fig5"]
    ny = near_yield(r.model)
    assert r.metrics["x_crossover"] == math.sqrt(ny.A / ny.B)
    assert 19 < r.metrics["x_crossover"] < 22 and r.metrics["x_crossover_caption"] == 1
    assert any("caption" in t.get_text() for t in _texts(r.figure))
    assert any(l.get_gid() == "crossover" for l in r.figure.axes[0].lines)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["fig3d", "fcc_vdos"])
def test_no_law_ratio_where_the_law_does_not_apply(results, name):
    m = results[name].metrics
    first = m["strains"][0]
    assert first["dgamma"] is None and first["law_applies"] is False
    assert first["ratio_exact"] is None and first["ratio_paper"] is None
    assert m["strains"][-1]["law_applies"] is True and m["ratio_exact_near"] is not None


# --------------------------------------------------------------------------- #
# metrics are the numeric layer's
# --------------------------------------------------------------------------- #
@pytest.mark.slow
def test_metrics_equal_the_numeric_layer(results):
    from yieldphonon.numeric.asymptotics import near_yield
    from yieldphonon.numeric.dispersion import collapse
    from yieldphonon.numeric.lattice import lattice_yield
    from yieldphonon.numeric.stability import stability
    from yieldphonon.numeric.yielding import continuum_yield

    m2 = results["fig2a"].model
    assert results["fig2a"].metrics["gamma_c_lattice"] == lattice_yield(m2, 6).gamma_c
    assert results["fig2a"].metrics["gamma_c_continuum"] == continuum_yield(m2).gamma_c
    assert results["fig2b"].metrics["gamma_c_lattice"] == lattice_yield(m2, 6).gamma_c
    assert results["fig3b"].metrics["theta_c"] == continuum_yield(m2).theta_c
    ny = near_yield(m2)
    assert results["fig3c"].metrics["A"] == ny.A and results["fig3c"].metrics["B"] == ny.B
    assert results["fig3d"].metrics["law_C"] == ny.vdos_C
    r4 = results["fig4"]
    c = collapse(r4.model, hs=(0.02, 0.05, 0.1), dgammas={0.02: (1e-11, 1e-12), 0.05: (1e-9, 1e-10, 1e-11),
                                                          0.1: (1e-8, 1e-9, 1e-10)}, x=np.logspace(-2, 1, 25))
    for k in ("leading", "next", "exact"):
        assert r4.metrics[f"deviation_{k}"] == float(np.max(c.deviation[k]))
    w = results["fig5"]
    assert w.metrics["A"] == near_yield(w.model).A and w.metrics["B"] == near_yield(w.model).B
    f = results["fcc_criteria"]
    rep = stability(f.model)
    assert f.metrics["gamma_long_wave"] == continuum_yield(f.model).gamma_c == rep.long_wave.gamma
    assert f.metrics["gamma_born"] == rep.born.gamma and f.metrics["gamma_finite_k"] == rep.finite_k.gamma
    assert results["fcc_line"].metrics["A"] == near_yield(f.model).A
    assert results["fcc_collapse"].metrics["deviation_exact"] == float(
        np.max(collapse(f.model, hs=(0.05,), dgammas=(1e-8, 1e-9, 1e-10), x=np.logspace(-1, 3, 30)).deviation["exact"]))


@pytest.mark.slow
@pytest.mark.parametrize("name,cells,method,bins", [("fig3d", 2000, "histogram", 120), ("fcc_vdos", 64, "tetrahedron", 60)])
def test_vdos_metrics_equal_vdos(results, name, cells, method, bins):
    from yieldphonon.numeric.asymptotics import near_yield
    from yieldphonon.numeric.strain import resolve_strain
    from yieldphonon.numeric.vdos import vdos

    r = results[name]
    ny = near_yield(r.model)
    near = vdos(r.model, resolve_strain(r.model, dgamma=1e-8).gamma, cells=cells, method=method, bins=bins,
                law=(ny.vdos_C, ny.vdos_exponent))
    rest = vdos(r.model, 0.0, cells=cells, method=method, bins=bins)
    assert r.metrics["exponent_near"] == near.low_omega_exponent
    assert r.metrics["exponent_gamma0"] == rest.low_omega_exponent
    assert r.metrics["ratio_exact_near"] == pytest.approx(near.prefactor_ratio, rel=1e-12)


@pytest.mark.slow
def test_the_paper_numbers_are_those_before_the_refactor(results):
    """The quick-size numbers of /work/report_before_quick.md (the baseline before the model-object refactor)."""
    a = results["fig2a"].metrics
    assert round(a["gamma_c_lattice"], 12) == 0.111837508581
    assert round(a["gamma_c_continuum"], 12) == 0.111406732611
    assert round(a["inset_exponent"], 4) == 0.9989
    assert round(results["fig3b"].metrics["theta_c_over_pi"], 8) == 0.53100303
    c = results["fig3c"].metrics
    assert round(c["slope_small_k_gamma0"], 4) == 1.0 and round(c["slope_small_k_near"], 4) == 1.9735
    d = results["fig3d"].metrics
    assert [round(s["exponent"], 4) for s in d["strains"]] == [0.9928, 1.0114, 0.8139, 0.5571]
    assert round(d["ratio_paper_near"], 4) == 1.1211
    f4 = results["fig4"].metrics
    assert (round(f4["deviation_leading"], 4), round(f4["deviation_next"], 4)) == (0.3409, 0.1723)
    assert f"{f4['deviation_exact']:.3e}" == "2.949e-04"
    f5 = results["fig5"].metrics
    assert (round(f5["A"], 3), round(f5["B"], 5), round(f5["gamma_c"], 12)) == (617.654, 1.47387, 0.157215097719)
    assert f"{f5['deviation_exact']:.3e}" == "2.070e-04"


@pytest.mark.slow
def test_the_3d_scenes_see_the_3d_physics(results):
    f = results["fcc_criteria"].metrics
    assert f["instability"] == "long-wave" and f["gamma_long_wave"] < f["gamma_born"]
    line = results["fcc_line"].metrics
    assert abs(line["slope_small_k_gamma0"] - 1) < 1e-3 and abs(line["slope_small_k_near"] - 2) < 0.05
    assert results["fcc_angular"].metrics["angle_min_near"] == 0.0  # the dip is at u_c
    v = results["fcc_vdos"].metrics
    assert v["law_p"] == 1.5 and v["debye_exponent"] == 2
    assert 1.5 < v["exponent_near"] < v["exponent_gamma0"]
    # the adaptive count at gamma_c reaches the law the grid cannot: D / C omega^(3/2) -> 1 from above
    ad = v["adaptive"]
    assert ad["omega"][0] == 1e-6 and abs(v["adaptive_ratio_lowest"] - 1) < 5e-3
    assert all(a < b for a, b in zip(ad["D_ratio"], ad["D_ratio"][1:]))
    assert all(e < 2e-3 * r for e, r in zip(ad["D_ratio_error"], ad["D_ratio"]))
    assert abs(results["fig3d"].metrics["adaptive_ratio_lowest"] - 1) < 2e-3
    assert results["fcc_collapse"].metrics["deviation_exact"] < 1e-3


@pytest.mark.slow
def test_scenes_leave_pyplot_and_rcparams_alone(results):
    import matplotlib

    before = dict(matplotlib.rcParams)
    from yieldphonon.scenes import fig3c

    fig3c(quick=True)
    assert dict(matplotlib.rcParams) == before
    if "matplotlib.pyplot" in sys.modules:
        assert sys.modules["matplotlib.pyplot"].get_fignums() == []


# --------------------------------------------------------------------------- #
# saving: formats, metadata, provenance, size
# --------------------------------------------------------------------------- #
def test_save_writes_png_pdf_svg_with_metadata_and_the_data(tmp_path):
    from PIL import Image

    from yieldphonon import __version__
    from yieldphonon.outputs import open_dataset, provenance_of
    from yieldphonon.scenes import fig3c, save

    r = fig3c(quick=True)
    paths = save(r, tmp_path, formats=("png", "pdf", "svg"))
    names = sorted(p.name for p in paths)
    assert names == ["fig3c.npz", "fig3c.npz.json", "fig3c.pdf", "fig3c.png", "fig3c.svg"]
    text = Image.open(tmp_path / "fig3c.png").text
    desc = json.loads(text["Description"])
    assert desc["version"] == __version__ and desc["scene"] == "fig3c" and desc["size"] == "quick"
    assert desc["model"]["lattice"] == "triangular" and desc["parameters"]["n_k"] == 60
    assert __version__ in text["Software"]
    pdf = (tmp_path / "fig3c.pdf").read_bytes()
    assert b"yieldphonon fig3c" in pdf and __version__.encode() in pdf
    svg = (tmp_path / "fig3c.svg").read_text()
    assert "<dc:title>yieldphonon fig3c" in svg and "triangular" in svg
    ds = open_dataset(tmp_path / "fig3c.npz")
    assert ds.attrs["version"] == __version__ and provenance_of(ds)["parameters"]["scene"] == "fig3c"
    ds.to_netcdf(tmp_path / "fig3c_again.nc", engine="scipy")  # netCDF-safe attributes (issue 19)
    assert ds["omega_minus"].dims == ("strain", "k") and ds["k"].attrs["reduced_units"] == "d^(-1)"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # atomic: no temporaries


def test_save_size_and_dpi(tmp_path):
    from PIL import Image

    from yieldphonon.scenes import fig3c, save

    r = fig3c(quick=True)
    save(r, tmp_path, size=(5.0, 4.0), dpi=100)
    assert Image.open(tmp_path / "fig3c.png").size == (500, 400)


def test_save_rejects_bad_input(tmp_path):
    from yieldphonon.errors import ParameterError
    from yieldphonon.scenes import fig3c, save

    r = fig3c(quick=True)
    for kw, name in (({"formats": ("gif",)}, "format"), ({"size": (0.1, 3)}, "size"), ({"dpi": -1}, "dpi")):
        with pytest.raises(ParameterError, match=name):
            save(r, tmp_path, **kw)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ParameterError, match="out"):
        save(r, blocker / "sub")


def test_fig2b_writes_the_dem_table(tmp_path):
    from yieldphonon.outputs import open_table
    from yieldphonon.scenes import fig2b, save

    r = fig2b(quick=True)
    save(r, tmp_path)
    df = open_table(tmp_path / "fig2b.dem.csv")
    assert list(df.columns) == ["gamma", "sigma_xy", "sigma_xy_eq2", "energy", "contacts", "step"]
    assert df.attrs["provenance"]["parameters"]["engine"] == "aqs"
    assert abs(r.metrics["drop_minus_gamma_c"]) < 1e-6 and r.metrics["sigma_rel_error"] < 1e-10


# --------------------------------------------------------------------------- #
# a fresh interpreter: all scenes, no SymPy, no pyplot
# --------------------------------------------------------------------------- #
_RUN = textwrap.dedent("""
    import json, sys
    from yieldphonon.scenes import run
    res = run(None, sys.argv[1], quick=True, formats=("png", "pdf", "svg"))
    print(json.dumps({"sympy": "sympy" in sys.modules, "pyplot": "matplotlib.pyplot" in sys.modules,
                      "symbolic": any(m.startswith("yieldphonon.symbolic") for m in sys.modules),
                      "report": str(res.report), "scenes": [r.name for r in res.results]}))
""")


@pytest.mark.slow
def test_all_scenes_in_a_fresh_interpreter_import_no_sympy(tmp_path):
    p = subprocess.run([sys.executable, "-c", _RUN, str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert out["sympy"] is False and out["symbolic"] is False and out["pyplot"] is False
    assert out["scenes"] == NAMES
    for n in NAMES:
        for ext in ("png", "pdf", "svg", "npz", "npz.json"):
            assert (tmp_path / f"{n}.{ext}").stat().st_size > 0, (n, ext)
    text = (tmp_path / "report.md").read_text()
    assert "**Size: quick**" in text


# --------------------------------------------------------------------------- #
# the command line
# --------------------------------------------------------------------------- #
def _cli(argv):
    import contextlib
    import io

    from yieldphonon.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(argv))
        except SystemExit as exc:  # argparse's own errors (exit 2)
            code = exc.code
    return code, out.getvalue(), err.getvalue()


@pytest.mark.parametrize("argv,word", [
    (("reproduce", "fig9"), "SCENE"),
    (("reproduce", "--engine", "gromacs"), "--engine"),
    (("reproduce", "--format", "gif"), "--format"),
    (("reproduce", "--size", "3"), "--size"),
    (("reproduce", "--size", "100x3"), "--size"),
    (("reproduce", "--dpi", "0"), "--dpi"),
])
def test_cli_bad_input_one_line_exit_2(argv, word, tmp_path):
    code, out, err = _cli((*argv, "--out", str(tmp_path / "o")))
    assert code == 2 and "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and word in lines[0], err
    assert not (tmp_path / "o").exists()


def test_cli_unwritable_out(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, _, err = _cli(("reproduce", "fig3c", "--quick", "--out", str(blocker / "sub")))
    assert code == 2 and len(err.strip().splitlines()) == 1 and "--out" in err


def test_cli_one_scene(tmp_path):
    code, out, err = _cli(("reproduce", "fig3c", "--quick", "--out", str(tmp_path / "o"), "--format", "png,svg"))
    assert code == 0, err
    assert out.strip() == str(tmp_path / "o" / "report.md")
    assert (tmp_path / "o" / "fig3c.png").exists() and (tmp_path / "o" / "fig3c.svg").exists()
    assert "fig3c" in err  # progress on stderr


@pytest.mark.lammps
@pytest.mark.slow
def test_fig2b_lammps_engine():
    pytest.importorskip("lammps")
    from yieldphonon.scenes import fig2b

    r = fig2b(quick=True, engine="lammps")
    assert r.metrics["engine"] == "lammps"
    assert abs(r.metrics["drop_minus_gamma_c"]) < 5e-4


def _select_everywhere_and_rewrite(ds, path):
    """Select along every coordinate of ``ds`` (its last value) and write it back with to_netcdf (issue 19)."""
    import xarray as xr

    for dim in ds.dims:
        assert dim in ds.xindexes, f"{path}: dimension {dim!r} has no coordinate"
    for name in ds.xindexes:
        vals = ds[name].values
        ok = vals[~np.isnan(vals)] if vals.dtype.kind == "f" else vals
        if ok.size:
            ds.sel({name: ok[-1]})
    out = str(path) + ".rewritten.nc"
    ds.to_netcdf(out, engine="scipy")
    back = xr.open_dataset(out, engine="scipy")
    for k in ds.data_vars:
        np.testing.assert_array_equal(back[k].values, ds[k].values)
    return back


@pytest.mark.slow
def test_every_scene_file_has_coordinates_and_round_trips_netcdf(results, tmp_path):
    """Issue 19: every array file a scene writes (npz + sidecar, and .nc) opens with xarray with a coordinate on
    every axis (a scene's strains by gamma and dgamma: ds.sel(dgamma=1e-8)), selects along each, and writes back."""
    from yieldphonon.outputs import open_dataset, write_arrays

    for name, r in results.items():
        if not r.data:
            continue
        for ext in ("npz", "nc"):
            path = tmp_path / f"{name}.{ext}"
            write_arrays(path, r.data, r.provenance())
            ds = open_dataset(path)
            _select_everywhere_and_rewrite(ds, path)
            if "dgamma" in ds.variables and "gamma" in ds.variables and ds["dgamma"].dims == ("strain",):
                dg = ds["dgamma"].values
                last = dg[~np.isnan(dg)][-1]
                assert float(ds.sel(dgamma=last)["gamma"]) == float(ds["gamma"].values[list(dg).index(last)])


@pytest.mark.slow
def test_every_cli_array_file_has_coordinates_and_round_trips_netcdf(tmp_path):
    """Issue 19: the array files of `vdos`, `dispersion map|angle|line|collapse` and `sweep --netcdf`, as npz and
    nc: a coordinate on every axis, selection along each (the strains by the Delta_gamma asked for), to_netcdf."""
    import xarray as xr

    from yieldphonon.outputs import open_dataset

    near = ["--h", "0.05", "--dgamma", "1e-6,1e-4"]
    cmds = {"vdos": ["vdos", "--h", "0.05", "--dgamma", "1e-6", "--N", "40"],
            "map": ["dispersion", "map", *near, "--n", "21"], "angle": ["dispersion", "angle", *near],
            "line": ["dispersion", "line", *near], "collapse": ["dispersion", "collapse", "--hs", "0.05"],
            "map3d": ["dispersion", "map", "--lattice", "fcc", "--h", "0.05", "--gamma", "0.05", "--n", "11"]}
    for name, argv in cmds.items():
        for ext in ("npz", "nc"):
            path = tmp_path / f"{name}.{ext}"
            p = subprocess.run([sys.executable, "-m", "yieldphonon", *argv, "--out", str(path)], capture_output=True,
                               text=True)
            assert p.returncode == 0, (argv, p.stderr[-800:])
            ds = open_dataset(path)
            _select_everywhere_and_rewrite(ds, path)
            if name in ("map", "angle", "line"):
                assert 0 < float(ds.sel(dgamma=1e-4)["gamma"]) < float(ds.sel(dgamma=1e-6)["gamma"])
    nc = tmp_path / "sweep.nc"
    p = subprocess.run([sys.executable, "-m", "yieldphonon", "sweep", "--h", "0.04,0.05", "--senses",
                        "positive,negative", "--workers", "0", "--out", str(tmp_path / "sweep.zarr"), "--netcdf",
                        str(nc)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr[-800:]
    ds = xr.open_dataset(nc, engine="scipy")
    _select_everywhere_and_rewrite(ds, nc)
    assert float(ds.gamma_c.sel(h=0.05, sense="negative")) < 0


def _in_view(t, lim, i, log=False):
    lo, hi = sorted(lim)
    x = t.get_position()[i]
    if log:  # a log axis: the tolerance in decades (a linear one would admit every decade far below the view)
        if not (x > 0 and lo > 0):
            return False
        lo, hi, x = np.log10(lo), np.log10(hi), np.log10(x)
    return lo - 1e-9 * abs(hi - lo) <= x <= hi + 1e-9 * abs(hi - lo)


def _drawn_texts(fig):
    """Every text the reader sees: tick labels inside the view, axis labels, titles, texts, legends, figure texts."""
    out = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        if ax.axison:
            out += [t for t in ax.get_xticklabels() if _in_view(t, ax.get_xlim(), 0, ax.get_xscale() == "log")]
            out += [t for t in ax.get_yticklabels() if _in_view(t, ax.get_ylim(), 1, ax.get_yscale() == "log")]
            out += [ax.xaxis.label, ax.yaxis.label]
        out += [ax.title, ax._left_title, ax._right_title, *ax.texts]
        for leg in [ax.get_legend(), *[a for a in ax.artists if hasattr(a, "get_texts")]]:
            if leg is not None and leg.get_visible():
                out += [*leg.get_texts(), leg.get_title()]
    for leg in fig.legends:
        out += [*leg.get_texts(), leg.get_title()]
    return [t for t in [*out, *fig.texts] if t.get_visible() and t.get_text().strip()]


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_figure_anatomy(results, name):
    """Issue 19, item 6: every panel that shows tick labels names its axis (a colour bar included), no panel has a
    single labelled y tick, no text overlaps another, and every text lies inside the figure."""
    import itertools

    from yieldphonon.scenes import style

    fig = results[name].figure
    bad = []
    with style():
        fig.canvas.draw()
        ren = fig.canvas.get_renderer()
        for ax in fig.axes:
            if not (ax.get_visible() and ax.axison):
                continue
            xt = [t for t in ax.get_xticklabels() if t.get_visible() and t.get_text().strip()
                  and _in_view(t, ax.get_xlim(), 0, ax.get_xscale() == "log")]
            yt = [t for t in ax.get_yticklabels() if t.get_visible() and t.get_text().strip()
                  and _in_view(t, ax.get_ylim(), 1, ax.get_yscale() == "log")]
            if xt and not ax.get_xlabel().strip():
                bad.append(f"panel {ax.get_title()!r}: x tick labels without an x label")
            if yt and not ax.get_ylabel().strip():
                bad.append(f"panel {ax.get_title()!r}: y tick labels without a y label")
            if len(yt) == 1 and ax.get_label() != "<colorbar>":
                bad.append(f"panel {ax.get_title()!r}: a single labelled y tick")
        boxes = [(t, t.get_window_extent(ren)) for t in _drawn_texts(fig)]
        W, H = fig.bbox.width, fig.bbox.height
        bad += [f"outside the figure: {t.get_text()[:40]!r}" for t, b in boxes
                if b.x0 < -1 or b.y0 < -1 or b.x1 > W + 1 or b.y1 > H + 1]
        for (a, ba), (b, bb) in itertools.combinations(boxes, 2):
            ov = ba.intersection(ba, bb)
            if ov is not None and ov.width > 1 and ov.height > 1:
                bad.append(f"{a.get_text()[:30]!r} overlaps {b.get_text()[:30]!r} ({ov.width:.0f} x {ov.height:.0f} px)")
    assert not bad, "\n".join(bad)


@pytest.mark.slow
def test_hcp_metrics_are_basis_stability_and_the_curves_cross_there(results):
    """The hcp scene quotes basis_stability's strains (its quick zone grid), marks each where its curve changes
    sign, and quotes the relaxed path's shift and stresses at the first instability."""
    from yieldphonon.numeric.basis import basis_stability, relaxed_path

    r = results["hcp"]
    m = r.metrics
    rep = basis_stability(r.model, M=r.parameters["M"])
    assert (m["gamma_long_wave"], m["gamma_long_wave_unrelaxed"], m["gamma_born"], m["gamma_optical"],
            m["gamma_finite_k"], m["gamma_lattice"]) == (rep.long_wave.gamma, rep.long_wave_unrelaxed.gamma,
                                                         rep.born.gamma, rep.optical.gamma, rep.finite_k.gamma,
                                                         rep.lattice.gamma)
    assert m["first"] == rep.first == "long-wave" and m["gamma_first"] == rep.gamma_first
    assert m["gamma_first"] < m["gamma_born"] < m["gamma_long_wave_unrelaxed"]  # relaxed first, affine later
    p = relaxed_path(r.model, [rep.gamma_first])
    assert m["shift_at_first"] == float(np.linalg.norm(p.s[0, 1:], axis=-1).max()) > 0
    assert m["sigma_xy_at_first"] == float(p.stress[0, 0, 1]) < m["sigma_xy_affine_at_first"]
    g = np.abs(r.data["gamma"].data)
    marked = {l.get_gid(): l.get_xdata()[0] for ax in r.figure.axes for l in ax.lines
              if (l.get_gid() or "").startswith("criterion-")}
    assert set(marked) == {"criterion-long_wave", "criterion-long_wave_unrelaxed", "criterion-born"}
    for key in ("long_wave", "long_wave_unrelaxed", "born"):
        v, gc = r.data[key].data, abs(m[f"gamma_{key}"])
        assert marked[f"criterion-{key}"] == gc
        i = int(np.searchsorted(g, gc))  # the curve is > 0 on the grid below the strain and < 0 above it
        assert np.all(v[:i] > 0) and v[i] < 0, key
    assert np.all(r.data["h_ss_min_ratio"].data > 0)  # optical-Gamma holds on the path
    w = r.data["omega_bands"].data
    assert w.shape[0] == 2 and w.shape[-1] == 6 and np.all(w >= 0)  # stable at rest and at 0.98 gamma_first
    rest = w[0, :, 0]
    assert 0 < m["min_acoustic_near"] < float(np.min(rest[rest > 0]))  # the soft branch softens towards yield
    assert 0 < m["lowest_branch_ratio_min"] < 1
