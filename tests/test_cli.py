"""The command line: right answers or a one-line refusal naming the flag (exit 2), valid JSON, provenance."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from reference import crystal as ref

PY = [sys.executable, "-m", "yieldphonon"]


def run(*argv, check=True, timeout=600, env=None):
    r = subprocess.run([*PY, *argv], capture_output=True, text=True, timeout=timeout,
                       env={**os.environ, **(env or {})})
    if check:
        assert r.returncode == 0, r.stderr
    return r


def jrun(*argv, **kw):
    r = run(*argv, "--json", **kw)

    def no_nan(x):
        raise ValueError(f"non-JSON constant {x}")

    out = json.loads(r.stdout, parse_constant=no_nan)
    assert out["provenance"]["package"] == "yieldphonon" and "version" in out["provenance"]
    assert isinstance(out["warnings"], list)
    return out, r


def test_version_and_help():
    import yieldphonon

    assert run("--version").stdout.strip() == f"yieldphonon {yieldphonon.__version__}"
    h = run("--help").stdout
    assert "subcommands:" in h and "examples:" in h and ":func:" not in h
    for cmd in ("yield", "crystal", "vdos", "dispersion", "dem", "series", "reproduce", "codegen"):
        sub = run(cmd, "--help").stdout
        assert "example" in sub and "default" in sub, cmd


def test_short_h_is_refused_not_help():
    r = run("vdos", "-h", "0.05", "--dgamma", "1e-8", check=False)
    assert r.returncode == 2 and "--h 0.05" in r.stderr and r.stdout == ""


def test_yield_paper_and_mirror_root():
    out, _ = jrun("yield", "--h", "0.05")
    assert abs(out["gamma_c"] - 0.111406732611455) < 1e-13 and out["instability"] == "long-wave"
    assert out["stable_at_rest"] is True and abs(out["theta_c"] / np.pi - 0.531003) < 1e-6
    out, _ = jrun("yield", "--h", "0.27")  # the old code returned the mirror root -0.175
    assert abs(out["gamma_c"] - 0.17498762028065) < 1e-12
    out, _ = jrun("yield", "--h", "0.05", "--sense", "negative")
    assert abs(out["gamma_c"] + 0.111406732611455) < 1e-13
    out, _ = jrun("yield", "--h", "0.05", "--N", "6")
    assert abs(out["gamma_c"] - 0.111837508581) < 1e-11 and "k_set" in out and len(out["k_soft"]) == 5


def test_yield_lj_against_the_slow_reference():
    out, _ = jrun("yield", "--potential", "lj:2.5")
    a = 2 ** (1 / 6) - 0.1
    g, u = ref.continuum_gamma_c("triangular", ref.POTS["lj:2.5"], a, n_dir=4000)
    assert abs(out["gamma_c"] / g - 1) < 1e-8
    th = np.mod(np.arctan2(u[1], u[0]), np.pi)
    assert abs(out["theta_c"] - th) < 2e-3  # the reference's direction grid (pi/4000, zoomed)


def test_unstable_at_rest_is_reported_with_exit_0():
    out, r = jrun("yield", "--lattice", "square", "--h", "0.05")
    assert out["gamma_c"] is None and out["stable_at_rest"] is False and out["instability"] is None
    assert "unstable at rest" in r.stderr and out["unstable_mode"]["lambda_min"] < 0


@pytest.mark.slow
def test_crystal_report_fcc():
    out, _ = jrun("crystal", "--lattice", "fcc", "--h", "0.05", "--orientation", "x=[1-10],y=[111]")
    assert out["stable_at_rest"] and out["instability"] == "long-wave"
    assert set(out["criteria"]) == {"long-wave", "finite-k", "born"}
    assert out["near_yield"]["vdos_exponent"] == 1.5
    for lat in ("sc", "bcc"):
        o, _ = jrun("crystal", "--lattice", lat, "--h", "0.05")
        assert o["stable_at_rest"] is False


def test_vdos_outputs_carry_provenance(tmp_path):
    xr = pytest.importorskip("xarray")
    del xr
    from yieldphonon.outputs import open_dataset, provenance_of

    f = tmp_path / "v.npz"
    out, _ = jrun("vdos", "--h", "0.05", "--dgamma", "1e-6", "--N", "400", "--out", str(f))
    ds = open_dataset(f)
    prov = provenance_of(ds)
    assert prov["model"]["h"] == 0.05 and prov["parameters"]["dgamma"] == pytest.approx(1e-6, rel=1e-6)
    ds.to_netcdf(tmp_path / "again.nc", engine="scipy")  # attributes are strings and numbers: it round-trips
    assert provenance_of(open_dataset(tmp_path / "again.nc"))["model"] == prov["model"]
    assert ds["D"].attrs["units"] == "1" and ds["D"].dims == ("omega",)  # CF: a number of the reduced system
    assert ds["D"].attrs["reduced_units"] == "sqrt(m/kappa) d^(-1/4)" and ds["omega"].attrs["reduced_units"] == \
        "sqrt(kappa/m) d^(1/4)"  # Hertz: omega in sqrt(kappa d^(1/2) / m)
    assert abs(float((ds["D"] * np.diff(ds["omega_edges"].values)).sum()) - out["integral"]) < 1e-12
    nc = tmp_path / "v.nc"
    run("vdos", "--h", "0.05", "--gamma", "0", "--N", "200", "--out", str(nc))
    assert open_dataset(nc)["counts"].sum() > 0


def test_small_vdos_is_valid_json_with_a_warning():
    out, _ = jrun("vdos", "--h", "0.05", "--gamma", "0", "--N", "4")
    assert out["low_omega_exponent"] is None and out["warnings"]


def test_dispersion_prints_data(tmp_path):
    r = run("dispersion", "line", "--h", "0.05", "--dgamma", "1e-8", "--k", "0.01,0.1")
    assert "k" in r.stdout and len(r.stdout.splitlines()) >= 3
    out, _ = jrun("dispersion", "line", "--h", "0.05", "--dgamma", "1e-8,1e-4", "--k", "0.01,0.1")
    assert np.array(out["omega_minus"]).shape == (2, 2)
    out, _ = jrun("dispersion", "angle", "--h", "0.05", "--gamma", "0", "--k", "0.1")
    assert np.array(out["omega_over_k"]).shape[:2] == (1, 1)
    out, _ = jrun("dispersion", "collapse")
    assert max(out["deviation"]["exact"]) < 1e-3  # the defaults collapse (Fig. 4's Delta_gamma)


def test_dem_csv_with_sidecar(tmp_path):
    pd = pytest.importorskip("pandas")
    del pd
    from yieldphonon.outputs import open_table

    f = tmp_path / "c.csv"
    out, _ = jrun("dem", "--h", "0.05", "--out", str(f))
    assert abs(out["gamma_drop"] - out["gamma_c_hessian"]) < 1e-8
    df = open_table(f)
    assert df["contacts"].dtype.kind == "i" and df.attrs["provenance"]["model"]["h"] == 0.05


BAD = [
    (["yield", "--h", "0"], "--h"), (["yield", "--h", "nan"], "--h"), (["yield", "--h", "1.5"], "--h"),
    (["yield", "--h", "0.05", "--N", "0"], "--N"), (["yield", "--h", "0.05", "--N", "1e9"], "--N"),
    (["yield", "--h", "0.05", "--N", "10**21"], "--N"), (["yield", "--h", "0.05", "--N", "1000000000"], "--N"),
    (["yield", "--h", "0.05", "--cells", "6,a"], "--cells"),
    (["yield", "--potential", "powerlaw:__import__('os').system('echo PWNED')", "--h", "0.05"], "--potential"),
    (["yield", "--potential", "powerlaw:0.5", "--h", "0.05"], "--potential"),
    (["yield", "--potential", "powerlaw:1e9", "--h", "0.05"], "--potential"),
    (["yield", "--lattice", "fcc", "--h", "0.05", "--orientation", "x=[100],y=[110]"], "--orientation"),
    (["yield", "--lattice", "hex", "--h", "0.05"], "--lattice"), (["yield", "--h", "0.05", "--gamma-max", "5"], "--gamma-max"),
    (["series", "--order", "100"], "--order"), (["series", "--potential", "wca"], "--potential"),
    (["vdos", "--h", "0.05", "--gamma", "5"], "--gamma"), (["vdos", "--h", "0.05", "--dgamma", "100"], "--dgamma"),
    (["vdos", "--h", "0.05", "--dgamma", "0"], "--dgamma"), (["vdos", "--h", "0.05", "--gamma", "0", "--bins", "1"], "--bins"),
    (["vdos", "--h", "0.05", "--gamma", "0", "--bins", "1e9"], "--bins"),
    (["vdos", "--h", "0.05", "--gamma", "0", "--N", "1000000000"], "--N"),
    (["vdos", "--h", "0.05", "--gamma", "0", "--method", "tetrahedron"], "--method"),
    (["vdos", "--h", "0.05", "--gamma", "0", "--out", ""], "--out"),
    (["vdos", "--h", "0.05", "--gamma", "0", "--out", "/nonexistent/dir/v.npz"], "--out"),
    (["vdos", "--h", "0.05", "--gamma", "0", "--out", "v.txt"], "--out"),
    (["dispersion", "line", "--h", "0.05", "--dgamma", "1e-8", "--k", "0"], "--k"),
    (["dispersion", "map", "--h", "0.05", "--gamma", "0", "--n", "1000000000"], "--n"),
    (["dem", "--h", "0.05", "--gamma-end", "1e6"], "--gamma-end"),
    (["dem", "--engine", "lammps", "--h", "0.05", "--rate", "1e300"], "--rate"),
    (["dem", "--engine", "lammps", "--h", "0.05", "--rate", "1e-300"], "--rate"),
    (["dem", "--potential", "powerlaw:0.5", "--h", "0.05"], "--potential"),
    (["dem", "--h", "0.05", "--N", "100000"], "--N"),
    (["dem", "--engine", "lammps", "--potential", "wca"], "--potential|--engine"),
    # issue 17 (items 11, 12, 14): Unicode digits, empty and oversized boxes, limits quoted as they are
    (["yield", "--h", "0.05", "--cells", "²,2"], "--cells"), (["yield", "--h", "0.05", "--cells", ""], "--cells"),
    (["vdos", "--h", "0.05", "--gamma", "0", "--cells", "٣,٣"], "--cells"),
    (["dem", "--h", "0.05", "--cells", ""], "--cells"), (["dem", "--h", "0.05", "--cells", "3100,3100"], "--cells"),
    (["dem", "--lattice", "fcc", "--h", "0.05", "--cells", "118,118,118"], "--cells"),
    (["dem", "--engine", "lammps", "--np", "0"], f"[1, {4 * (os.cpu_count() or 1)}]"),
    (["dem", "--engine", "lammps", "--h", "0.05", "--loading", "pure-shear"], "--loading"),
    (["dem", "--engine", "lammps", "--h", "0.05", "--resume", "--restart-dir", "/nonexistent/run"], "--resume"),
    (["dem", "--h", "0.05", "--out", "/proc/x.csv"], "--out"),
    (["vdos", "--h", "0.05", "--gamma", "0", "--out", "/proc/x.npz"], "--out"),
    (["dem", "--engine", "lammps", "--h", "0.05", "--restart-dir", "/proc/x"], "--restart-dir"),
    (["dispersion", "collapse", "--hs", "1e-12"], "--hs"),
]


@pytest.mark.parametrize("argv,flag", BAD, ids=[" ".join(a)[:60] for a, _ in BAD])
def test_bad_input_one_line_exit_2_naming_the_flag(argv, flag, tmp_path):
    t = time.perf_counter()
    r = run(*argv, check=False, timeout=60, env={"YIELDPHONON_CACHE": str(tmp_path)})
    assert r.returncode == 2, (r.returncode, r.stderr[-500:])
    lines = [x for x in r.stderr.splitlines() if x.strip() and not x.startswith("yieldphonon: ")]
    assert len(lines) == 1 and any(f in lines[0] for f in flag.split("|")) and "Traceback" not in r.stderr, r.stderr
    assert "PWNED" not in r.stdout.splitlines() + r.stderr.splitlines()  # quoted back, never executed
    assert time.perf_counter() - t < 15  # the size checks come before any work (plus interpreter start-up)


def _default_sigint():
    """The child starts with SIGINT at its default, whatever this process has (a background job ignores it)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize("argv", [
    ("vdos", "--h", "0.05", "--gamma", "0", "--N", "30000", "--backend", "numpy"),
    ("vdos", "--lattice", "fcc", "--h", "0.05", "--gamma", "0", "--N", "900", "--backend", "numba"),
    ("yield", "--h", "0.05", "--N", "20000"),
], ids=["vdos-numpy", "vdos-numba-3d", "yield-lattice"])
def test_ctrl_c_stops_at_the_next_block_and_writes_nothing(argv, tmp_path):
    f = tmp_path / "v.npz"
    out = ("--out", str(f)) if argv[0] == "vdos" else ()
    p = subprocess.Popen([*PY, *argv, *out], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env={**os.environ, "YIELDPHONON_CACHE": str(tmp_path / "cache")}, preexec_fn=_default_sigint)
    time.sleep(3.0)
    assert p.poll() is None, "finished before the interrupt: make the case larger"
    t = time.perf_counter()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=30)
    # the runs have >= 13 s of work left here (vdos 16.5 s in all, yield minutes): 5 s tells "stops at the next
    # block" (measured 0.1-0.3 s) from "runs to the end" without failing on a loaded CI machine
    assert time.perf_counter() - t < 5.0 and p.returncode == 130 and "interrupted" in err, (p.returncode, err[-500:])
    assert not f.exists() and not list(tmp_path.glob("v.npz*"))


def test_dem_ctrl_c_writes_the_curve_so_far_and_says_so(tmp_path):
    """dem keeps the partial curve on Ctrl-C (documented) and its message says where, not 'no partial output'."""
    f = tmp_path / "c.csv"
    # ~10 s of work on a quiet machine (12 x 12 finished in 3.5 s, before the interrupt); 64-128 curve points by 4 s
    p = subprocess.Popen([*PY, "dem", "--h", "0.05", "--cells", "24,24", "--gamma-end", "0.3", "--out", str(f)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=_default_sigint,
                         env={**os.environ, "YIELDPHONON_CACHE": str(tmp_path / "cache")})
    time.sleep(4.0)
    assert p.poll() is None, "finished before the interrupt: make the case larger"
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130 and f"wrote the curve so far to {f}" in err, err[-800:]
    assert "no partial output" not in err and "Traceback" not in err
    from yieldphonon.dem import read_curve

    c = read_curve(f)
    assert c["gamma"].size >= 2 and c["gamma"][0] == 0.0 and json.loads((tmp_path / "c.csv.json").read_text())[
        "summary"]["complete"] is False


def test_unstable_at_rest_with_cells_is_exit_0_like_the_continuum():
    for extra in (["--N", "6"], ["--cells", "4,0;2,4"]):
        out, r = jrun("yield", "--lattice", "square", "--h", "0.05", *extra)
        assert out["gamma_c"] is None and out["stable_at_rest"] is False and out["unstable_mode"]["lambda_min"] < 0
        assert "unstable at rest" in r.stderr


def test_cells_takes_a_supercell_matrix():
    out, _ = jrun("yield", "--h", "0.05", "--cells", "6,0;0,6")
    ref_, _ = jrun("yield", "--h", "0.05", "--N", "6")
    assert out["gamma_c"] == ref_["gamma_c"] and out["supercell"] == [[6, 0], [0, 6]]
    out, _ = jrun("dem", "--h", "0.05", "--cells", "4,0;2,4", "--gamma-start", "0.11", "--gamma-end", "0.113")
    assert out["cell"]["supercell"] == [[4, 0], [2, 4]] and out["particles"] == 16
    assert abs(out["gamma_drop"] - out["gamma_c_hessian"]) < 1e-8


def test_user_potential_file_from_series_to_dispersion(tmp_path):
    f = tmp_path / "soft.toml"
    f.write_text('name = "soft"\nenergy = "2*kappa*(d - r)**(5/2)/5 + kappa*(d - r)**3/30"\ncutoff = "d"\n'
                 'exponent = "3/2"\n')
    env = {"YIELDPHONON_CACHE": str(tmp_path / "cache")}
    out, _ = jrun("yield", "--potential", str(f), "--h", "0.05", env=env)
    assert 0.1 < out["gamma_c"] < 0.13
    out2, _ = jrun("dispersion", "line", "--potential", str(f), "--h", "0.05", "--dgamma", "1e-8", "--k", "0.05",
                   env=env)
    assert out2["omega_minus"][0][0] > 0
    # not the pure power law: the h-series would be wrong, so they are refused (exit 2, the flag named)
    r = run("series", "--potential", str(f), "--order", "1", check=False, env=env)
    assert r.returncode == 2 and "--potential" in r.stderr and "pure power-law" in r.stderr and not r.stdout


@pytest.mark.slow
def test_pure_user_contact_gets_the_exact_power_law_series(tmp_path):
    """A user file with phi = kappa (d - r)^3 / 3 is powerlaw:2: the same exact coefficients."""
    f = tmp_path / "cubic.toml"
    f.write_text('name = "cubic"\nenergy = "kappa*(d - r)**3/3"\ncutoff = "d"\nexponent = "2"\n')
    env = {"YIELDPHONON_CACHE": str(tmp_path / "cache")}
    user, _ = jrun("series", "--potential", str(f), "--order", "1", env=env)
    ref, _ = jrun("series", "--potential", "powerlaw:2", "--order", "1", env=env)
    assert user["series"] == ref["series"] and user["series"]["gamma_c"]["terms"][0]["value"] > 0


def test_main_in_process_leaves_the_callers_logging_alone(capsys):
    import logging

    from yieldphonon.cli import main

    log = logging.getLogger("yieldphonon")
    before = (log.handlers[:], log.level, log.propagate)
    assert main(["series", "--order", "1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["potential"]
    assert (log.handlers[:], log.level, log.propagate) == before


def test_slow_calls_log_what_ran_and_how_long_at_info(caplog, monkeypatch):
    """Issue 19: the API says what it did and how long it took for a call over a second (INFO, logger
    yieldphonon.timing), a failing call too; the command line shows it with -v only."""
    import logging

    from yieldphonon import _timing
    from yieldphonon.errors import ParameterError
    from yieldphonon.model import Model
    from yieldphonon.numeric.stability import stability

    m = Model("triangular", "hertz", h=0.0517)
    with caplog.at_level(logging.INFO, logger="yieldphonon.timing"):
        stability(m)  # well under a second: nothing
        assert not [r for r in caplog.records if r.name == "yieldphonon.timing"]
        monkeypatch.setattr(_timing, "SLOW_SECONDS", -1.0)
        stability(m)
        with pytest.raises(ParameterError):
            stability("not a model")
    lines = [r.getMessage() for r in caplog.records if r.name == "yieldphonon.timing"]
    ok = [x for x in lines if x.startswith("stability(triangular hertz (h = 0.0517)): ")]  # inner calls log too
    assert len(ok) == 1 and ok[0].endswith(" s") and lines[-1].startswith("stability: ")
    assert lines[-1].endswith("then ParameterError")
    monkeypatch.undo()
    code = ("import sys; from yieldphonon import _timing; _timing.SLOW_SECONDS = -1.0\n"
            "from yieldphonon.cli import main; sys.exit(main(sys.argv[1:]))")
    quiet = subprocess.run([sys.executable, "-c", code, "yield", "--h", "0.05"], capture_output=True, text=True)
    loud = subprocess.run([sys.executable, "-c", code, "-v", "yield", "--h", "0.05"], capture_output=True, text=True)
    assert quiet.returncode == loud.returncode == 0
    assert "stability(" not in quiet.stderr and "yieldphonon: stability(triangular hertz (h = 0.05)): " in loud.stderr


@pytest.mark.parametrize("bad", ["triangular", None, {"lattice": "fcc"}, 3.0])
def test_entry_points_refuse_what_is_not_a_model(bad):
    import yieldphonon as yp
    from yieldphonon.errors import ParameterError

    from yieldphonon.numeric.finite_k import finite_k_yield

    for fn in (yp.continuum_yield, yp.stability, yp.lattice_yield, yp.near_yield, finite_k_yield):
        with pytest.raises(ParameterError, match="model: must be a yieldphonon.Model"):
            fn(bad)
    with pytest.raises(ParameterError, match="model"):
        yp.vdos(bad, 0.0)
