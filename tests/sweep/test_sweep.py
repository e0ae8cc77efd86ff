"""Sweeps: values equal the single-model calls (same floats), failures are recorded, resume and Ctrl-C keep the
store, a cluster started by address works, a killed worker loses no point; the axes and the CLI refuse bad input.

The independent reference of every sweep value is the public single-model call
(``yp.stability``, ``yp.continuum_yield``) on ``base.with_(**changes)``, and the README's fcc
table. Sweeps are small (a 2D stability point takes ~0.3 s, an fcc one ~3 s today).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

pytest.importorskip("distributed")
pytest.importorskip("zarr")
xr = pytest.importorskip("xarray")

import yieldphonon as yp  # noqa: E402
from yieldphonon.errors import ParameterError  # noqa: E402

A, B = "x=[1-10],y=[111]", "x=[11-2],y=[111]"
TRI = yp.Model("triangular", "hertz", h=0.05)


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0")
    c = Client(cluster)
    try:
        yield c
    finally:
        c.close()
        cluster.close()


def _same(a, b):
    """Exactly equal floats (NaN equal to NaN)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))


def _nan(x):
    return math.nan if x is None else x


def _check_stability_point(ds, sel, model):
    r = yp.stability(model)
    p = ds.sel(sel)
    assert p.error.item() == "" and bool(p.done)
    assert _same(p.gamma_c, _nan(r.gamma_c))
    assert _same(p.gamma_long_wave, _nan(r.long_wave.gamma))
    assert _same(p.gamma_finite_k, _nan(r.finite_k.gamma))
    assert _same(p.gamma_born, _nan(r.born.gamma))
    assert p.first.item() == (r.first or "") and p.instability.item() == (r.instability or "")
    assert bool(p.stable_at_rest) == r.stable_at_rest
    assert _same(p.u_c, r.long_wave.detail.get("soft_direction", [math.nan] * model.dim))
    assert _same(p.relative_error, r.long_wave.detail.get("relative_error", math.nan))
    return r


# --------------------------------------------------------------------------- #
# values equal the single-model calls
# --------------------------------------------------------------------------- #
def test_2d_stability_sweep_equals_the_single_model_calls(client):
    ds = yp.sweep(TRI, client=client, h=[0.02, 0.05], sense=["positive", "negative"])
    assert ds.gamma_c.dims == ("h", "sense") and ds.u_c.dims == ("h", "sense", "xyz")
    assert list(ds.sense.values) == ["positive", "negative"] and list(ds.h.values) == [0.02, 0.05]
    for h in (0.02, 0.05):
        for s in ("positive", "negative"):
            _check_stability_point(ds, {"h": h, "sense": s}, TRI.with_(h=h, sense=s))
    assert round(ds.gamma_c.sel(h=0.05, sense="positive").item(), 12) == 0.111406732611  # the README's number
    assert math.isclose(ds.gamma_c.sel(h=0.05, sense="negative").item(), -ds.gamma_c.sel(h=0.05, sense="positive"),
                        rel_tol=1e-14)  # the mirror image
    # every variable says what it is, once; the dataset says what made it
    for name, v in ds.data_vars.items():
        assert v.attrs["long_name"], name
    assert ds.gamma_c.attrs["units"] == "1" and ds.seconds.attrs["units"] == "s"
    assert json.loads(ds.attrs["model"])["lattice"] == "triangular" and ds.attrs["version"] == yp.__version__


def test_in_process_sweep_equals_the_cluster_sweep_and_the_single_calls(client, tmp_path):
    """workers=0 computes in this process (no cluster): the same dataset, the same resumable store."""
    axes = {"h": [0.02, 0.05, 0.3], "sense": ["positive", "negative"]}
    a = yp.sweep(TRI, "continuum", workers=0, store=str(tmp_path / "a.zarr"), **axes)
    b = yp.sweep(TRI, "continuum", client=client, **axes)
    for name in ("gamma_c", "theta_c", "relative_error"):
        assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name
    assert list(a.error.values.ravel()) == list(b.error.values.ravel())
    again = yp.sweep(TRI, "continuum", workers=0, store=str(tmp_path / "a.zarr"), **axes)  # resumed: nothing to do
    assert np.array_equal(again.seconds.values, a.seconds.values)
    assert a.gamma_c.sel(h=0.05, sense="positive").item() == yp.continuum_yield(TRI).gamma_c


def test_failing_points_are_recorded_and_the_rest_is_intact(client):
    ds = yp.sweep(TRI, "continuum", client=client, lattice=["triangular", "square"], h=[0.05, 2.0])
    assert bool(ds.done.all())
    ok = ds.sel(lattice="triangular", h=0.05)
    c = yp.continuum_yield(TRI)
    assert ok.error.item() == "" and ok.gamma_c.item() == c.gamma_c and ok.theta_c.item() == c.theta_c
    assert _same(ok.u_c, c.u_c) and ok.relative_error.item() == c.error
    sq = ds.error.sel(lattice="square", h=0.05).item()
    assert sq.startswith("UnstableAtRest: ") and "unstable at rest" in sq
    for lat in ("triangular", "square"):
        e = ds.error.sel(lattice=lat, h=2.0).item()
        assert e.startswith("ParameterError: h: must be in [1e-12, 1)"), e
        assert math.isnan(ds.gamma_c.sel(lattice=lat, h=2.0).item())


def test_lattice_and_vdos_exponent_sweeps_equal_their_single_calls(client):
    ds = yp.sweep(TRI, "lattice", client=client, cells=6, h=[0.05, 0.1])
    for h in (0.05, 0.1):
        ly = yp.lattice_yield(TRI.with_(h=h), 6)
        p = ds.sel(h=h)
        assert p.gamma_c.item() == ly.gamma_c and _same(p.k_soft, ly.k_soft[0]) and p.n_soft.item() == len(ly.k_soft)
    assert ds.k_soft.attrs["units"] == "1/d" and ds.attrs["quantity"] == "lattice"
    v = yp.sweep(TRI, "vdos_exponent", client=client, cells=64, bins=40, sense=["positive", "negative"])
    for s in ("positive", "negative"):
        m = TRI.with_(sense=s)
        st = yp.resolve_strain(m, dgamma=1e-8)
        ref = yp.vdos(m, st.gamma, cells=64, bins=40)
        p = v.sel(sense=s)
        assert p.gamma.item() == st.gamma and p.low_omega_exponent.item() == ref.low_omega_exponent
        assert p.negative_modes.item() == ref.negative_modes


def test_an_unexpected_exception_is_recorded_with_its_type(monkeypatch):
    """The task itself (pure function, in process): a bug in a quantity becomes the point's error."""
    from yieldphonon.sweep import points

    def boom(model, n):
        raise RuntimeError("boom\nsecond line")

    monkeypatch.setitem(points._FUNCTIONS, "stability", boom)
    out = points.evaluate_batch(TRI.spec(), "stability", {}, 2, [(0, {"h": 0.05}), (1, {"h": 0.1})])
    assert [i for i, _ in out] == [0, 1]
    assert out[0][1]["error"] == "RuntimeError: boom second line" and out[0][1]["seconds"] >= 0


FCC = yp.Model("fcc", "hertz", h=0.05)


@pytest.fixture(scope="module")
def fcc_map(client):
    """The map form over two corners of the triangle and three shear angles (6 fcc systems; [101] at psi = 90
    takes ~20 s today, so it is left out)."""
    return yp.sweep(FCC, client=client, normal=["[001]", "[111]"], shear_angle=[0, 90, 270])


@pytest.mark.slow
def test_fcc_readme_table_is_a_slice_of_the_sweep(client, fcc_map):
    ds = yp.sweep(FCC, client=client, orientation=[A, B], sense=["positive", "negative"])
    assert list(ds.orientation.values) == [A, B]  # the coordinate holds the strings as given
    table = {(A, "positive"): (0.114732279016, 0.116856504878), (B, "positive"): (0.102084960202, 0.103543507883),
             (B, "negative"): (-0.155931531003, -0.169124409822)}
    for (o, s), (lw, born) in table.items():
        p = ds.sel(orientation=o, sense=s)
        assert round(p.gamma_long_wave.item(), 12) == lw and round(p.gamma_born.item(), 12) == born
        assert p.first.item() == "long-wave" and p.instability.item() == "long-wave" and p.gamma_c == p.gamma_long_wave
        assert math.isnan(p.gamma_finite_k.item())
    _check_stability_point(ds, {"orientation": B, "sense": "negative"}, FCC.with_(orientation=B, sense="negative"))
    # the map form: on the (111) plane psi = 0, 90, 270 are A, B and B in the negative sense
    m = fcc_map
    assert m.gamma_c.dims == ("normal", "shear_angle") and m.normal_label.values.tolist() == ["[001]", "[111]"]
    for psi, (o, s) in zip((0, 90, 270), ((A, "positive"), (B, "positive"), (B, "negative"))):
        got = m.gamma_c.sel(normal=1, shear_angle=psi).item()
        assert math.isclose(got, abs(ds.gamma_c.sel(orientation=o, sense=s).item()), rel_tol=1e-11), (psi, got)
    # a point of the map is the single call on its shear system
    n = m.normal_vector.values[1]
    from yieldphonon.sweep.systems import shear_direction

    one = FCC.with_(orientation={"normal": list(n), "direction": list(shear_direction(n, 90.0))})
    _check_stability_point(m, {"normal": 1, "shear_angle": 90}, one)


@pytest.mark.slow
def test_fcc_surface_scene_draws_the_map(fcc_map, tmp_path):
    pytest.importorskip("matplotlib")
    from yieldphonon.reports.report import SECTIONS
    from yieldphonon.scenes import SCENES, get, save
    from yieldphonon.outputs import json_metrics

    assert "fcc_surface" in SCENES and "fcc_surface" in SECTIONS
    r = get("fcc_surface")(quick=True, dataset=fcc_map)
    g = np.abs(fcc_map.gamma_c.values)
    w = r.metrics["weakest"]
    assert w["gamma_c"] == fcc_map.gamma_c.values.flat[int(np.nanargmin(g))] and abs(w["gamma_c"]) == np.nanmin(g)
    assert r.metrics["marked"]["A"] == fcc_map.gamma_c.sel(normal=1, shear_angle=0).item()
    assert r.metrics["marked"]["cube axes"] is None  # psi = 45 is not on this grid
    assert sum(r.metrics["first_counts"].values()) == 2 and r.metrics["systems"] == 6
    assert np.array_equal(r.data["gamma_c_min"].data, np.nanmin(g, axis=1))
    files = save(r, tmp_path)
    assert (tmp_path / "fcc_surface.png").stat().st_size > 10_000 and len(files) >= 3
    text = "\n".join(SECTIONS["fcc_surface"][1]({"metrics": json_metrics(r.metrics), "timings": r.timings}))
    assert "weakest shear system" in text and "6 shear systems" in text


# --------------------------------------------------------------------------- #
# the store: resume, interruption, another sweep refused, netCDF
# --------------------------------------------------------------------------- #
AXES = {"h": [0.02, 0.05, 0.1], "sense": ["positive", "negative"]}


def _without_seconds(ds):
    return ds.drop_vars("seconds")


def test_resume_after_an_interrupted_sweep_gives_the_same_dataset(client, tmp_path):
    store = str(tmp_path / "map.zarr")
    stop_at = 2

    def interrupt(done, total):
        if done >= stop_at:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        yp.sweep(TRI, "continuum", client=client, store=store, progress=interrupt, **AXES)
    from yieldphonon.sweep import load

    kept = load(store)
    n_kept = int(kept.done.sum())
    assert stop_at <= n_kept < 6  # what was done is in the store, the rest is not
    seen = []
    full = yp.sweep(TRI, "continuum", client=client, store=store, progress=lambda d, t: seen.append(d), **AXES)
    assert bool(full.done.all()) and seen[0] > n_kept and len(seen) <= 6 - n_kept
    # the points done before the interruption were not recomputed (their timings are the stored ones)
    mask = kept.done.values
    assert np.array_equal(full.seconds.values[mask], kept.seconds.values[mask])
    ref = yp.sweep(TRI, "continuum", client=client, store=str(tmp_path / "ref.zarr"), **AXES)
    xr.testing.assert_identical(_without_seconds(full), _without_seconds(ref))
    xr.testing.assert_identical(_without_seconds(load(store)), _without_seconds(load(str(tmp_path / "ref.zarr"))))
    # a store of another sweep is refused, with what differs
    with pytest.raises(ParameterError, match=r"holds another sweep.*axes\[0\]\.values\[2\]"):
        yp.sweep(TRI, "continuum", client=client, store=store, h=[0.02, 0.05, 0.2], sense=AXES["sense"])
    with pytest.raises(ParameterError, match="holds another sweep.*quantity"):
        yp.sweep(TRI, "stability", client=client, store=store, **AXES)
    # a finished store resumes to itself without any work (no client needed)
    again = yp.sweep(TRI, "continuum", store=store, **AXES)
    xr.testing.assert_identical(again, full)


def test_netcdf_holds_the_same_values(client, tmp_path):
    nc = str(tmp_path / "map.nc")
    ds = yp.sweep(TRI, "continuum", client=client, netcdf=nc, h=[0.05, 1.5])
    back = xr.open_dataset(nc, engine="scipy")
    assert _same(back.gamma_c, ds.gamma_c) and _same(back.u_c, ds.u_c)
    assert [str(x) for x in back.error.values] == list(ds.error.values)
    assert back.attrs["sweep_definition"] == ds.attrs["sweep_definition"]


# --------------------------------------------------------------------------- #
# a cluster started by hand: scheduler and two workers on localhost
# --------------------------------------------------------------------------- #
@contextlib.contextmanager
def _terminate_on_signals():
    """SIGTERM/SIGINT raise in the test, so that its finally blocks end the processes it started."""
    def raise_(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    old = {s: signal.signal(s, raise_) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def _stop(procs):
    """SIGTERM each process group (workers first), SIGKILL what is left after 3 s; always reaped."""
    for p in reversed(procs):
        if p.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(p.pid, signal.SIGTERM)
    deadline = time.monotonic() + 3
    for p in procs:
        try:
            p.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(p.pid, signal.SIGKILL)
            p.wait(timeout=10)


@pytest.fixture
def cluster_by_hand(tmp_path):
    """(scheduler address, scheduler file, [worker processes]): ``dask scheduler`` and two ``dask worker``s."""
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    sched_file = str(tmp_path / "scheduler.json")
    env = {**os.environ, "YIELDPHONON_CACHE": os.environ.get("YIELDPHONON_CACHE", str(tmp_path / "cache"))}
    procs = []
    with _terminate_on_signals():
        try:
            procs.append(subprocess.Popen(dask + ["--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                                  "--scheduler-file", sched_file], cwd=tmp_path, env=env,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
            deadline = time.monotonic() + 60
            while not os.path.exists(sched_file) and time.monotonic() < deadline:
                time.sleep(0.1)
            assert os.path.exists(sched_file), "the scheduler did not start"
            time.sleep(0.2)
            address = json.load(open(sched_file))["address"]
            workers = []
            for i in range(2):
                workers.append(subprocess.Popen(
                    [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1", "--no-nanny",
                     "--no-dashboard", "--host", "127.0.0.1", "--name", f"w{i}"], cwd=tmp_path, env=env,
                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
            procs += workers
            from distributed import Client

            with Client(address, timeout="30s") as c:
                c.wait_for_workers(2, timeout=60)
            yield address, sched_file, workers
        finally:
            _stop(procs)


@pytest.mark.slow
def test_sweep_through_a_scheduler_address_and_a_killed_worker_loses_no_point(cluster_by_hand, tmp_path):
    address, sched_file, workers = cluster_by_hand
    axes = {"h": [0.02, 0.035, 0.05, 0.1], "sense": ["positive", "negative"]}
    # by address, as the CLI's --scheduler does
    ds = yp.sweep(TRI, "continuum", scheduler=address, h=[0.05, 0.1])
    assert ds.gamma_c.sel(h=0.05).item() == yp.continuum_yield(TRI).gamma_c
    # SIGKILL one worker while it has work: its tasks go to the other, every point arrives once
    killed = {}

    def kill(done, total):
        if not killed and done >= 1:
            killed["at"] = (done, total)
            os.kill(workers[0].pid, signal.SIGKILL)

    got = yp.sweep(TRI, scheduler=sched_file, store=str(tmp_path / "k.zarr"), progress=kill, **axes)
    assert killed["at"][0] < killed["at"][1] and workers[0].wait(timeout=30) == -signal.SIGKILL
    assert bool(got.done.all()) and list(np.unique(got.error.values)) == [""]
    for h in axes["h"]:
        for s in axes["sense"]:
            _check_stability_point(got, {"h": h, "sense": s}, TRI.with_(h=h, sense=s))
    from yieldphonon.sweep import load

    xr.testing.assert_identical(load(str(tmp_path / "k.zarr")).drop_vars("seconds"), got.drop_vars("seconds"))


# --------------------------------------------------------------------------- #
# axes: checked before any work
# --------------------------------------------------------------------------- #
@pytest.mark.parametrize("axes,name,msg", [
    ({"h": [0.05, math.nan]}, "h", "finite"),
    ({"h": 0.05}, "h", "a list"),
    ({"h": [0.05, 0.05]}, "h", "twice"),
    ({"h": list(np.linspace(0.01, 0.5, 100_001))}, "h", "1 to 100000"),
    ({"h": np.linspace(0.01, 0.5, 1001), "sense": ["positive", "negative"], "potential": ["hertz"] * 1},
     None, None),
    ({"potential": ["hertz", "__import__('os').system('id')"]}, "potential", "unknown potential"),
    ({"orientation": ["0; import os"]}, "orientation", "number"),
    ({"sense": ["positive", "sideways"]}, "sense", "positive or negative"),
    ({"temperature": [1, 2]}, "temperature", "not a sweep axis"),
    ({"normal": ["[111]"], "shear_angle": [0]}, "normal", "3D"),
    ({"h": [True, 0.05]}, "h", "numbers"),
])
def test_bad_axes_are_refused_before_any_work(axes, name, msg):
    from yieldphonon.sweep.axes import Grid

    if name is None:  # a large valid grid is fine to define (1001 x 2 points)
        assert Grid(TRI, axes).size == 2002
        return
    with pytest.raises(ParameterError) as e:
        Grid(TRI, axes)
    assert e.value.name == name and msg in str(e.value)


def test_too_many_points_and_bad_options_are_refused():
    from yieldphonon.sweep.axes import MAX_POINTS, Grid

    with pytest.raises(ParameterError, match=f"at most {MAX_POINTS:,}"):
        Grid(TRI, {"h": np.linspace(0.01, 0.5, 2000), "gamma_max": np.linspace(0.1, 0.6, 1000)})
    with pytest.raises(ParameterError, match="not an option"):
        yp.sweep(TRI, "stability", h=[0.05, 0.1], cells=6)
    with pytest.raises(ParameterError, match="quantity"):
        yp.sweep(TRI, "yield_surface", h=[0.05, 0.1])


def test_importing_the_package_and_the_sweep_api_loads_no_dask_zarr_or_xarray():
    code = ("import sys, yieldphonon as yp, yieldphonon.sweep, yieldphonon.cli.sweep; yp.sweep; "
            "print(sorted(m for m in ('dask', 'distributed', 'zarr', 'xarray', 'tqdm') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "[]"


def test_shear_systems_of_the_stereographic_triangle():
    from yieldphonon.sweep.systems import reference_direction, shear_direction, triangle_normals

    n = triangle_normals(100)
    assert len(n) >= 100 and np.allclose(np.linalg.norm(n, axis=1), 1, atol=1e-15)
    assert np.all(n[:, 2] >= n[:, 0] - 1e-15) and np.all(n[:, 0] >= n[:, 1] - 1e-15) and np.all(n[:, 1] >= -1e-15)
    for corner in ([0, 0, 1], [1, 0, 1], [1, 1, 1]):
        c = np.array(corner) / np.linalg.norm(corner)
        assert np.min(np.linalg.norm(n - c, axis=1)) < 1e-15
    rng = np.random.default_rng(18)
    for i in rng.choice(len(n), 10, replace=False):
        psi = rng.uniform(0, 360)
        s = shear_direction(n[i], psi)
        assert abs(s @ n[i]) < 1e-14 and abs(np.linalg.norm(s) - 1) < 1e-14
        assert abs(shear_direction(n[i], psi + 180) @ s + 1) < 1e-14  # the opposite sense
        assert reference_direction(n[i]) @ np.array([1, -1, 0]) > 0
    n111 = np.ones(3) / np.sqrt(3)
    assert np.allclose(shear_direction(n111, 0), np.array([1, -1, 0]) / np.sqrt(2), atol=1e-15)
    assert np.allclose(shear_direction(n111, 90), np.array([1, 1, -2]) / np.sqrt(6), atol=1e-15)
    assert np.allclose(shear_direction([0, 0, 1], 45), [1, 0, 0], atol=1e-15)


def test_batches_grow_to_the_target_task_time():
    from yieldphonon.sweep.schedule import MAX_BATCH, TARGET_TASK_SECONDS, _Batcher

    b = _Batcher()
    assert b.size(1000, 2) == 1  # nothing measured yet: one point per task
    for _ in range(10):
        b.add(0.01)
    assert b.size(10_000, 2) == int(TARGET_TASK_SECONDS / 0.01)  # ~10 ms points ride together
    assert b.size(40, 2) == 10  # the tail stays spread over the workers
    for _ in range(300):
        b.add(1e-5)
    assert b.size(10**6, 2) == MAX_BATCH
    for _ in range(300):
        b.add(3.0)
    assert b.size(10**6, 2) == 1


# --------------------------------------------------------------------------- #
# the command line
# --------------------------------------------------------------------------- #
def _cli(args, tmp_path, timeout=300):
    env = {**os.environ, "MPLBACKEND": "Agg"}
    return subprocess.run([sys.executable, "-m", "yieldphonon", "sweep", *args], capture_output=True, text=True,
                          cwd=tmp_path, env=env, timeout=timeout)


@pytest.mark.slow
def test_cli_sweep_json_and_its_store(tmp_path):
    r = _cli(["--quantity", "continuum", "--h", "0.05,0.1,1.5", "--workers", "2", "--out", "m.zarr", "--json"],
             tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout)
    assert out["points"] == 3 and out["done"] == 3 and out["failed"] == 1 and out["dims"] == {"h": 3}
    assert out["failures"][0]["point"] == {"h": 1.5} and "ParameterError" in out["failures"][0]["error"]
    assert out["weakest"]["point"] == {"h": 0.05} and out["weakest"]["gamma_c"] == yp.continuum_yield(TRI).gamma_c
    assert out["provenance"]["version"] == yp.__version__ and out["store"] == "m.zarr"
    # the same command again resumes a finished store; another sweep on it is refused (exit 2, the flag named)
    r = _cli(["--quantity", "continuum", "--h", "0.05,0.1,1.5", "--out", "m.zarr", "--json"], tmp_path)
    assert r.returncode == 0 and json.loads(r.stdout)["done"] == 3
    r = _cli(["--quantity", "continuum", "--h", "0.05,0.2", "--out", "m.zarr"], tmp_path)
    assert r.returncode == 2 and "--out" in r.stderr and "holds another sweep" in r.stderr


@pytest.mark.slow
def test_cli_ctrl_c_keeps_the_store_and_exits_130(tmp_path):
    hs = ",".join(f"{h:.4f}" for h in np.linspace(0.01, 0.3, 100))  # 200 points: seconds of work even when fast
    args = ["--h", hs, "--senses", "positive,negative", "--workers", "1", "--out", "c.zarr"]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    p = subprocess.Popen([sys.executable, "-m", "yieldphonon", "sweep", *args], cwd=tmp_path, env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        done = 0
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and p.poll() is None:
            time.sleep(0.5)
            with contextlib.suppress(Exception):
                from yieldphonon.sweep import load

                done = int(load(str(tmp_path / "c.zarr")).done.sum())
            if done >= 1:
                break
        assert done >= 1 and p.poll() is None, "no point was stored while the sweep ran"
        os.killpg(p.pid, signal.SIGINT)  # Ctrl-C at a terminal reaches the whole process group
        out, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    assert p.returncode == 130, err[-2000:]
    assert "interrupted" in err and "kept in c.zarr" in err
    from yieldphonon.sweep import load

    kept = load(str(tmp_path / "c.zarr"))
    assert 1 <= int(kept.done.sum()) < 200
    good = kept.done.values & (kept.error.values == "")
    ref = yp.stability(TRI.with_(h=float(kept.h.values[np.argwhere(good)[0][0]]),
                                 sense=str(kept.sense.values[np.argwhere(good)[0][1]])))
    assert kept.gamma_c.values[tuple(np.argwhere(good)[0])] == ref.gamma_c


@pytest.mark.parametrize("args,flag", [
    (["--h", "nan,0.1"], "--h"),
    (["--h", ",".join(["0.05"] * 1001)], "--h"),
    (["--h", "0.05", "--potentials", "__import__('os').system('id'),hertz"], "--potentials"),
    (["--lattice", "fcc", "--h", "0.05", "--orientation", "x=[1-10],y=[111]", "--orientation", "exec('1')"],
     "--orientation"),
    (["--h", "0.05", "--senses", "positive,sideways"], "--senses"),
    (["--lattice", "fcc", "--h", "0.05", "--normals", "10"], "--shear-angles"),
    (["--lattice", "fcc", "--h", "0.05", "--normals", "100000", "--shear-angles", "5"], "--normals"),
    (["--lattice", "fcc", "--h", "0.05", "--normals", "10", "--shear-angles", "0"], "--shear-angles"),
    (["--h", "0.05", "--normals", "10", "--shear-angles", "30"], "--normals"),
    (["--h", "0.05,0.1", "--workers", "-1"], "--workers"),
    (["--h", "0.05,0.1", "--N", "6"], "--N"),
    (["--h", "0.05,0.1", "--out", "map.nc"], "--out"),
    (["--h", "0.05"], "--h"),
])
def test_cli_hostile_input_is_refused_with_exit_2(args, flag, capsys):
    from yieldphonon.cli import main

    try:
        rc = main(["sweep", *args])
    except SystemExit as exc:  # argparse's own errors
        rc = exc.code
    assert rc == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and flag in err, err
