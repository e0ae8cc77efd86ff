"""Sweeps of crystals with a basis: every point is BasisModel(**spec).with_(**changes) on its relaxed path, its values
are the single :func:`basis_stability` call's own floats; failures are recorded; the CLI writes the store; what is
for Bravais lattices only is refused before any work.

The independent reference of every value is the public single-model call in this process
(the sweep's points ran on other worker processes, or, for the in-process sweep, after the
criteria cache was cleared). hcp Hertz points take ~3-5 s (~2.5-3.5 s with gamma_max 0.15 and a 2^3 periodic
crystal, as here: every criterion of these shears fails below 0.115), square-ab ones ~1 s: few points.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("distributed")
pytest.importorskip("zarr")
pytest.importorskip("xarray")

import yieldphonon as yp  # noqa: E402
from yieldphonon.errors import ParameterError  # noqa: E402
from yieldphonon.model import BasisLattice, BasisModel  # noqa: E402
from yieldphonon.numeric.basis import criteria  # noqa: E402
from yieldphonon.numeric.basis.criteria import basis_stability  # noqa: E402

BASAL, PRISM = "x=[2-1-10],y=[0001]", "x=[01-10],y=[0001]"
HCP = BasisModel("hcp", "hertz", h=0.05, orientation=BASAL, gamma_max=0.15)
SQ = BasisModel("square-ab", "hertz", h=0.05)


def _same(a, b):
    """Exactly equal floats (NaN equal to NaN)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))


def _nan(x):
    return math.nan if x is None else x


def _vec(v, d):
    return np.full(d, math.nan) if v is None else np.asarray(v, dtype=float)


def _check_point(p, r, d):
    """A dataset point ``p`` holds exactly the values of :class:`BasisStability` ``r``."""
    assert p.error.item() == "" and bool(p.done)
    assert _same(p.gamma_c, _nan(r.gamma_c))
    assert _same(p.gamma_long_wave, _nan(r.long_wave.gamma))
    assert _same(p.gamma_long_wave_unrelaxed, _nan(r.long_wave_unrelaxed.gamma))
    assert _same(p.gamma_optical, _nan(r.optical.gamma))
    assert _same(p.gamma_finite_k, _nan(r.finite_k.gamma))
    assert _same(p.gamma_born, _nan(r.born.gamma))
    assert _same(p.gamma_lattice, _nan(r.lattice.gamma))
    assert p.first.item() == (r.first or "") and p.instability.item() == (r.instability or "")
    assert p.simultaneous.item() == ",".join(r.simultaneous)
    assert bool(p.stable_at_rest) == r.stable_at_rest
    assert _same(p.u_c, _vec(r.long_wave.soft_direction, d)) and _same(p.k_soft, _vec(r.finite_k.k, d))
    assert p.seconds.item() > 0


@pytest.fixture(scope="module")
def hcp_sweep():
    """hcp, two orientations x two senses, in this process (on this shared 2-core machine a LocalCluster's workers
    took 8-10 s per point; the cluster path is the square-ab test's), then the criteria cache cleared."""
    ds = yp.sweep(HCP, workers=0, progress=False, cells=2, orientation=[BASAL, PRISM], sense=["positive", "negative"])
    criteria._cached.cache_clear()  # the references are computed afresh, not read back from the sweep's calls
    return ds


def test_hcp_stability_sweep_equals_basis_stability(hcp_sweep):
    ds = hcp_sweep
    assert ds.gamma_c.dims == ("orientation", "sense") and ds.u_c.dims == ("orientation", "sense", "xyz")
    assert list(ds.orientation.values) == [BASAL, PRISM]
    for o in (BASAL, PRISM):
        for s in ("positive", "negative"):
            m = HCP.with_(orientation=o, sense=s)
            _check_point(ds.sel(orientation=o, sense=s), basis_stability(m, N=2), 3)
    # the hcp physics the numbers carry: the relaxed long waves fail first, the affine crystal much later
    p = ds.sel(orientation=BASAL, sense="positive")
    assert p.first.item() == "long-wave" and p.gamma_c.item() == p.gamma_long_wave.item() > 0
    unrelaxed = p.gamma_long_wave_unrelaxed.item()  # the affine crystal holds longer (here past gamma_max 0.15)
    assert math.isnan(unrelaxed) or abs(unrelaxed) > abs(p.gamma_long_wave.item())
    assert np.all(np.sign(ds.gamma_c.sel(sense="negative").values) == -1)
    # the dataset says that it is the relaxed crystal, and what made it
    assert "relaxed" in ds.attrs["crystal"] and json.loads(ds.attrs["sweep_definition"])["crystal"] == "relaxed"
    model = json.loads(ds.attrs["model"])
    assert model["lattice"] == "hcp" and model["sites"] == 2 and json.loads(ds.attrs["options"]) == {"cells": 2}
    assert "relaxed" in ds.gamma_long_wave.attrs["long_name"]
    assert "affine" in ds.gamma_long_wave_unrelaxed.attrs["long_name"]
    for name, v in ds.data_vars.items():
        assert v.attrs["long_name"], name
    assert ds.gamma_optical.attrs["units"] == "1" and ds.k_soft.attrs["units"] == "1/d"


def test_lattice_on_a_cluster_and_stability_with_a_failing_point(tmp_path):
    """square-ab (fails first by its optical mode): the periodic crystal's yield on a LocalCluster of two workers
    (the spec travels to other processes), the criteria in this process (workers=0); a point with h out of range
    is recorded and the others are intact; the store resumes."""
    store = str(tmp_path / "sq.zarr")
    lat = yp.sweep(SQ, "lattice", workers=2, progress=False, cells=4, store=store, h=[0.05, 1.5])
    st = yp.sweep(SQ, workers=0, progress=False, cells=[4, 4], h=[0.05, 1.5])
    criteria._cached.cache_clear()  # the references below are computed afresh
    r = basis_stability(SQ, N=4)
    ref = r.lattice
    p = lat.sel(h=0.05)
    assert p.error.item() == "" and p.gamma_c.item() == ref.gamma and p.n_soft.item() == len(ref.k_soft)
    assert _same(p.k_soft, ref.k_soft[0])
    _check_point(st.sel(h=0.05), r, 2)
    assert st.first.sel(h=0.05).item() == "optical-gamma" and st.gamma_c.sel(h=0.05) == st.gamma_optical.sel(h=0.05)
    for ds in (lat, st):
        e = ds.error.sel(h=1.5).item()
        assert e.startswith("ParameterError: h: must be in [1e-12, 1)"), e
        assert bool(ds.done.sel(h=1.5)) and math.isnan(ds.gamma_c.sel(h=1.5).item())
    again = yp.sweep(SQ, "lattice", workers=0, cells=4, store=store, h=[0.05, 1.5])  # resumed: nothing computed
    assert np.array_equal(again.seconds.values, lat.seconds.values)
    with pytest.raises(ParameterError, match="holds another sweep"):
        yp.sweep(SQ, "lattice", workers=0, cells=6, store=store, h=[0.05, 1.5])


def test_cli_sweep_lattice_hcp_writes_the_store(hcp_sweep, tmp_path):
    env = {**os.environ, "MPLBACKEND": "Agg"}
    r = subprocess.run([sys.executable, "-m", "yieldphonon", "sweep", "--lattice", "hcp", "--h", "0.05,1.5",
                        "--orientation", BASAL, "--gamma-max", "0.15", "--N", "2", "--workers", "0", "--out",
                        "hcp.zarr", "--json"],
                       capture_output=True, text=True, cwd=tmp_path, env=env, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout)
    assert out["points"] == 2 and out["done"] == 2 and out["failed"] == 1 and out["dims"] == {"h": 2}
    assert out["failures"][0]["point"] == {"h": 1.5} and "ParameterError" in out["failures"][0]["error"]
    ref = hcp_sweep.sel(orientation=BASAL, sense="positive")
    assert out["weakest"]["gamma_c"] == ref.gamma_c.item() and out["weakest"]["first"] == "long-wave"
    assert out["provenance"]["model"]["lattice"] == "hcp" and out["store"] == "hcp.zarr"
    from yieldphonon.sweep import load

    ds = load(str(tmp_path / "hcp.zarr"))
    assert ds.attrs["crystal"] == hcp_sweep.attrs["crystal"] and set(ds.data_vars) == set(hcp_sweep.data_vars)
    p = ds.sel(h=0.05)
    for name in ("gamma_c", "gamma_long_wave", "gamma_long_wave_unrelaxed", "gamma_optical", "gamma_finite_k",
                 "gamma_born", "gamma_lattice", "u_c", "k_soft"):
        assert _same(p[name], ref[name]), name
    assert p.first.item() == ref.first.item() and bool(p.stable_at_rest) == bool(ref.stable_at_rest)


def _custom():
    """square-ab's cell and sites with another radius ratio: a basis lattice that is not a built-in."""
    return BasisLattice.build("square", [[0, 0], ["1/2", "1/2"]], species=[0, 1], radii=["1/2", "1/5"],
                              masses=["1", "1/4"], name="square-ab")


@pytest.mark.parametrize("model,quantity,axes,name,msg", [
    (HCP, "continuum", {"h": [0.05, 0.1]}, "quantity", "for Bravais lattices"),
    (HCP, "vdos_exponent", {"h": [0.05, 0.1]}, "quantity", "for Bravais lattices"),
    (HCP, "stability", {"h": [0.05, 0.1], "path": "first"}, "path", "not an option"),
    (HCP, "stability", {"h": [0.05, 0.1], "cells": 0}, "cells", "integer in [1, 64]"),
    (HCP, "stability", {"h": [0.05, 0.1], "cells": [2, 2]}, "cells", "3 such integers"),
    (HCP, "stability", {"normal": ["[111]"], "shear_angle": [0, 90]}, "normal", "has a basis"),
    (HCP, "stability", {"lattice": ["hcp", "wurtzite"]}, "lattice", "built-in basis lattices"),
    (HCP, "stability", {"lattice": ["hcp", "fcc"]}, "lattice", "built-in basis lattices"),
    (HCP, "stability", {"orientation": [BASAL, "x=[1-10],y=[111]"]}, "orientation", "Miller-Bravais"),
    (HCP, "stability", {"orientation": [BASAL, "__import__('os')"]}, "orientation", None),
    (HCP, "stability", {"sense": ["positive", "sideways"]}, "sense", "positive or negative"),
    ("custom", "stability", {"h": [0.05, 0.1]}, "model", "not one"),
])
def test_hostile_input_is_refused_before_any_work(model, quantity, axes, name, msg):
    m = BasisModel(_custom(), "hertz", h=0.05) if model == "custom" else model
    with pytest.raises(ParameterError) as e:
        yp.sweep(m, quantity, workers=0, progress=False, **axes)
    assert e.value.name == name and (msg is None or msg in str(e.value)), str(e.value)


@pytest.mark.parametrize("args,flag", [
    (["--lattice", "hcp", "--quantity", "continuum", "--h", "0.05,0.1"], "--quantity"),
    (["--lattice", "hcp", "--quantity", "vdos_exponent", "--h", "0.05,0.1"], "--quantity"),
    (["--lattice", "hcp", "--h", "0.05,0.1", "--path", "first"], "--path"),
    (["--lattice", "hcp", "--h", "0.05", "--normals", "3", "--shear-angles", "90"], "--normals"),
    (["--lattice", "hcp", "--h", "0.05,0.1", "--cells", "2,2,2"], "--cells"),
    (["--lattice", "hcp", "--h", "0.05", "--orientation", BASAL, "--orientation", "x=[1-10],y=[111]"],
     "--orientation"),
    (["--lattice", "wurtzite", "--h", "0.05,0.1"], "--lattice"),
])
def test_cli_hostile_input_is_refused_with_exit_2(args, flag, capsys):
    from yieldphonon.cli import main

    try:
        rc = main(["sweep", *args])
    except SystemExit as exc:
        rc = exc.code
    assert rc == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and flag in err, err
