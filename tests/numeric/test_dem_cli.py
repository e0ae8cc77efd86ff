"""The ``yieldphonon dem`` subcommand, through :func:`yieldphonon.cli.main`.

Until ``yieldphonon._cli_numeric.register`` hooks in
:func:`yieldphonon.numeric.dem.cli.add_parser`, the fixture wraps ``register``
so that ``main`` sees ``dem``; once the hook exists it is used as is.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from yieldphonon import _cli_numeric, cli
from yieldphonon.numeric.dem import cli as dem_cli
from yieldphonon.numeric.stress import sigma_xy
from yieldphonon.numeric.yielding import gamma_c_lattice

H, N = 0.05, 6
GC = gamma_c_lattice(H, N).gamma_c
WINDOW = ["--gamma-start", f"{GC - 2e-3:.17g}", "--gamma-end", f"{GC + 1e-3:.17g}"]


@pytest.fixture(autouse=True)
def _dem_registered(monkeypatch):
    register = _cli_numeric.register

    def with_dem(sub, finite_float, integer):
        out = register(sub, finite_float, integer)
        if "dem" not in sub.choices:
            dem_cli.add_parser(sub, finite_float, integer)
        return out

    monkeypatch.setattr(_cli_numeric, "register", with_dem)


def run(argv):
    """``main(argv)``'s exit code, also when argparse exits."""
    try:
        return cli.main(argv)
    except SystemExit as exc:
        return exc.code


def test_dem_is_a_subcommand():
    args = cli.build_parser().parse_args(["dem"])
    assert args.func is dem_cli.run_cli
    assert (args.engine, args.h, args.N, args.potential, args.json) == ("aqs", None, 6, "hertz", False)


def test_aqs_json_keys_and_values(capsys):
    assert run(["dem", "--engine", "aqs", "--h", "0.05", "--N", "6", *WINDOW, "--json"]) == 0
    out, err = capsys.readouterr()
    d = json.loads(out)
    assert set(d) == {"engine", "gamma_drop", "sigma_before_drop", "steps", "seconds"}
    assert d["engine"] == "aqs"
    assert abs(d["gamma_drop"] - GC) < 1e-7
    assert d["sigma_before_drop"] == pytest.approx(sigma_xy(d["gamma_drop"], H), rel=1e-6)
    assert isinstance(d["steps"], int) and d["steps"] > 0 and d["seconds"] > 0
    assert err == ""  # no progress bar with --json


def test_aqs_defaults_and_human_summary(capsys):
    assert run(["dem", *WINDOW]) == 0  # --engine aqs --h 0.05 --N 6 --potential hertz
    out, _ = capsys.readouterr()
    assert out.startswith("aqs (hertz, h = 0.05, 6 x 6): stress drop after gamma = ")
    g = float(out.split("stress drop after gamma = ")[1].split(",")[0])
    assert abs(g - GC) < 1e-7 and "minimisations" in out


def test_wca_takes_its_default_spacing(capsys):
    from yieldphonon.numeric.kernels import load

    gc = gamma_c_lattice(None, N, potential="wca").gamma_c
    argv = ["dem", "--potential", "wca", "--gamma-start", f"{gc - 2e-3:.17g}", "--gamma-end", f"{gc + 1e-3:.17g}", "--json"]
    assert run(argv) == 0
    d = json.loads(capsys.readouterr().out)
    assert abs(d["gamma_drop"] - gc) < 1e-7
    assert load("wca").DEFAULT_H < 0  # spacing a = 1 - h above d: not the Hertz default 0.05


def test_csv_columns(tmp_path, capsys):
    path = tmp_path / "curve.csv"
    assert run(["dem", *WINDOW, "--out", str(path), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["curve.csv"]
    with open(path) as fh:
        assert fh.readline().strip() == "gamma,sigma_xy,energy,contacts"
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    assert data.shape[1] == 4 and data.shape[0] > 3
    assert np.all(np.diff(data[:, 0]) > 0)
    assert d["gamma_drop"] in data[:, 0]
    below = data[:, 0] <= d["gamma_drop"]
    np.testing.assert_allclose(data[below, 1], sigma_xy(data[below, 0], H), rtol=1e-6)
    assert np.all(data[below, 3] == 3 * N * N)


@pytest.mark.parametrize(
    "extra, name",
    [
        (["--h", "2"], "--h"),
        (["--h", "nan"], "--h"),
        (["--N", "0"], "--N"),
        (["--N", "six"], "--N"),
        (["--engine", "foo"], "--engine"),
        (["--out", "/nonexistent/dir/x.csv"], "--out"),
        (["--potential", "lj"], "--potential"),
        (["--engine", "lammps", "--potential", "wca"], "--potential"),
        (["--rate", "1e-8"], "--rate"),
        (["--gamma-start", "0.2", "--gamma-end", "0.1"], "--gamma-end"),
    ],
)
def test_bad_input_exit_2_one_line(extra, name, capsys):
    assert run(["dem", *extra]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and name in lines[0] and "error" in lines[0]


def test_unwritable_out_fails_before_the_run(tmp_path, capsys, monkeypatch):
    import yieldphonon.numeric.dem as dem

    def boom(*a, **k):
        raise AssertionError("run_dem must not be called")

    monkeypatch.setattr(dem, "run_dem", boom)
    assert run(["dem", "--out", str(tmp_path)]) == 2  # a directory
    assert run(["dem", "--out", str(tmp_path / "missing" / "x.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("--out") == 2


@pytest.mark.slow
@pytest.mark.lammps
def test_lammps_engine_json(capsys):
    pytest.importorskip("lammps")
    argv = ["dem", "--engine", "lammps", "--gamma-start", f"{GC - 2e-4:.17g}", "--gamma-end", f"{GC + 6e-4:.17g}",
            "--rate", "1e-7", "--json"]
    assert run(argv) == 0
    out, err = capsys.readouterr()
    d = json.loads(out)
    assert d["engine"] == "lammps" and abs(d["gamma_drop"] - GC) < 5e-4
    assert d["steps"] == pytest.approx(8e-4 / (1e-7 * 0.1), rel=1e-3)
    assert err == ""  # --json: no progress bar
