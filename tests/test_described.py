"""Issue 19, item 1: every result type describes itself once (variables, summary, text), and the Dataset, the JSON
and the command line's text all come from that description."""

import contextlib
import io
import json
import math

import numpy as np
import pytest

import yieldphonon as yp
from yieldphonon.outputs import Described
from yieldphonon.variables import KINDS

MODELS = {"triangular": yp.Model("triangular", "hertz", h=0.05),
          "hooke": yp.Model("triangular", "hooke", h=0.05),
          "fcc": yp.Model("fcc", "hertz", h=0.05, orientation="x=[1-10],y=[111]"),
          "square": yp.Model("square", "hertz", h=0.05)}  # unstable at rest


def _results(name):
    from yieldphonon.numeric.dispersion import collapse, dispersion_map
    from yieldphonon.numeric.lattice import lattice_yield
    from yieldphonon.numeric.vdos import vdos

    m = MODELS[name]
    out = {"stability": yp.stability(m)}
    if name == "square":
        return out
    c = yp.continuum_yield(m)
    out.update(continuum=c, near_yield=yp.near_yield(m),
               vdos=vdos(m, c.gamma_c * (1 - 1e-6), cells=40 if m.dim == 2 else 8, law=None),
               map=dispersion_map(m, dgamma=[1e-6, 1e-4], n=11),
               angular=yp.angular(m, k=(0.01, 0.1), dgamma=[1e-6, 1e-4]),
               line=yp.along_soft_direction(m, k=[1e-3, 1e-2], dgamma=[1e-6, 1e-4]))
    if m.dim == 2:
        out["lattice"] = lattice_yield(m, 8)
    if name == "triangular":
        out["collapse"] = collapse(m, hs=[0.05], dgammas=[1e-6, 1e-7])
        out["dem"] = yp.run_dem(m, engine="aqs", cells=(6, 6), gamma_start=0.10, gamma_end=0.115)
        from yieldphonon.numeric.eigenmode import soft_mode_at_yield

        out["eigenmode"] = soft_mode_at_yield(m, 6)
    return out


@pytest.mark.parametrize("name", sorted(MODELS))
def test_every_result_is_its_own_dataset_json_and_text(name, tmp_path):
    import xarray as xr

    for what, r in _results(name).items():
        assert isinstance(r, Described), what
        ds = r.to_dataset()
        assert isinstance(ds, xr.Dataset) and ds.data_vars, what
        for dim in ds.dims:
            assert dim in ds.xindexes, (what, dim)  # a coordinate on every axis
        for k, v in ds.variables.items():
            if k in ds.dims and k not in r.variables():
                continue  # a position or letter coordinate added by label_axes
            assert v.attrs["kind"] in KINDS and v.attrs["long_name"] and "units" in v.attrs, (what, k)
        ds.to_netcdf(tmp_path / f"{name}_{what}.nc", engine="scipy")  # attributes are netCDF-safe
        back = xr.open_dataset(tmp_path / f"{name}_{what}.nc", engine="scipy")
        for k in r.variables():
            np.testing.assert_array_equal(back[k].values, ds[k].values)
        js = r.to_json()
        assert js == json.loads(json.dumps(js, allow_nan=False))
        text = r.text(MODELS[name].label) if what in ("dem", "line") else r.text()
        assert isinstance(text, str) and text.strip() and "nan" not in text.lower().replace("nanmin", ""), what
        gamma = getattr(r, "gamma_c", None)
        if gamma is not None and "gamma_c" in ds:
            assert float(ds["gamma_c"]) == gamma  # the Dataset's number is the result's own float
    r = yp.stability(MODELS[name])
    for crit, key in ((r.long_wave, "gamma_long_wave"), (r.finite_k, "gamma_finite_k"), (r.born, "gamma_born")):
        v = float(r.to_dataset()[key])
        assert (math.isnan(v) and crit.gamma is None) or v == crit.gamma


@pytest.mark.parametrize("argv, make", [
    (["crystal", "--h", "0.05"], lambda: yp.stability(MODELS["triangular"]).text()),
    (["crystal", "--lattice", "square", "--h", "0.05"], lambda: yp.stability(MODELS["square"]).text()),
    (["yield", "--h", "0.05"], lambda: yp.stability(MODELS["triangular"]).yield_text()),
    (["yield", "--potential", "hooke", "--h", "0.05"], lambda: yp.stability(MODELS["hooke"]).yield_text()),
    (["yield", "--h", "0.05", "--N", "8"], lambda: yp.lattice_yield(MODELS["triangular"], 8).text()),
])
def test_the_command_line_prints_the_results_own_text(argv, make):
    """The CLI only lays out: its lines are the result's text (the crystal report adds the near-yield line)."""
    from yieldphonon.cli import main

    f = io.StringIO()
    with contextlib.redirect_stdout(f):
        assert main(argv) == 0
    assert f.getvalue().startswith(make())


def test_the_h_series_describes_itself(tmp_path):
    """The exact series too: its JSON is `series --json`'s, its text the table, its Dataset the float coefficients
    (reduced units) that equal the exact ones to 1e-15."""
    import sympy as sp

    from yieldphonon.model import get_potential
    from yieldphonon.symbolic.cache import cached_yield_series
    from yieldphonon.symbolic.report import SERIES_NAMES

    ys = cached_yield_series(get_potential("hertz"), 1)
    assert isinstance(ys, Described) and ys.text().startswith("h-series")
    ds = ys.to_dataset()
    for name in SERIES_NAMES:
        for i, t in enumerate(ys.series[name]):
            exact = float(sp.N(t.coefficient.subs({sp.Symbol("kappa", positive=True): 1, sp.Symbol("d", positive=True): 1,
                                                     sp.Symbol("m", positive=True): 1}), 30))
            assert abs(float(ds[f"{name}_coefficient"][i]) - exact) <= 1e-15 * abs(exact)
            assert float(ds[f"{name}_power"][i]) == float(t.power)
    assert ys.to_json()["series"]["gamma_c"]["terms"][0]["power"] == str(ys.series["gamma_c"][0].power)
    ds.to_netcdf(tmp_path / "series.nc", engine="scipy")


def test_the_curves_still_read_by_key():
    """Angular and SoftLine replaced dictionaries: a["omega_over_k"], line["strains"], dict(line) still work."""
    m = MODELS["triangular"]
    a = yp.angular(m, k=(0.1,), dgamma=1e-6, angles=[1.0, 1.6])
    assert a["omega_over_k"] is a.omega_over_k and set(a) == {"angle", "k", "omega_over_k", "theta_c", "strains"}
    line = yp.along_soft_direction(m, k=[0.01], dgamma=1e-6)
    assert dict(line)["direction"] is line.direction and len(line) == 4
    with pytest.raises(KeyError):
        line["nope"]
