"""dem --write-input: the written data.lmp and in.shear, run by a plain ``lmp``, are the package's LAMMPS run.

One small run of the paper's 6 x 6 crystal through its drop (gamma_c - 1e-4 to gamma_c + 6e-4 at rate
1e-6: 7000 MD steps, a sample every 10) is made twice: by the package (``dem --engine lammps --out``) and by
``lmp -in in.shear`` inside the written directory. On one rank the curves are equal bit for bit (the same
commands in the same order, the same chunks, the same floats: tolerance 0, which is the claim); on two
ranks (``mpiexec -n 2``) the force sums run in another order, so they agree to rounding while the crystal is
stable (|delta sigma| <= 1e-12 max|sigma| below gamma_c; measured 1.6e-17 absolute, 1e-15 relative) and only
to the amplified rounding after the instability (the drop is still found at the same sample).
"""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

from yieldphonon.dem.boxes import build_cell
from yieldphonon.errors import ParameterError
from yieldphonon.model import Model
from yieldphonon.numeric.lattice import lattice_yield

pytestmark = pytest.mark.lammps

PAPER = Model("triangular", "hertz", h=0.05)
RATE = 1e-6


@pytest.fixture(scope="module", autouse=True)
def _need_lammps():
    pytest.importorskip("lammps")
    from yieldphonon.dem.lammps import load_lammps

    load_lammps()


def _gc():
    return lattice_yield(PAPER, build_cell(PAPER).supercell).gamma_c


def _window(before=1e-4, after=6e-4):
    gc = _gc()
    return ["--gamma-start", repr(gc - before), "--gamma-end", repr(gc + after)]


def _cli(argv, capsys):
    from yieldphonon.cli import main

    code = main(["-q", "dem", "--engine", "lammps", "--h", "0.05", "--rate", repr(RATE), *argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def _lmp():
    exe = shutil.which("lmp")
    if exe is None:
        pytest.skip("no lmp executable on PATH (the lammps wheel installs one)")
    return exe


def _run_deck(directory, ranks=1, timeout=300):
    """``lmp -in in.shear`` (or under ``mpiexec -n ranks``) inside ``directory``; the CompletedProcess."""
    cmd = [_lmp(), "-in", "in.shear"]
    env = None
    if ranks > 1:
        mpiexec = shutil.which("mpiexec")
        if mpiexec is None:
            pytest.skip("no mpiexec on PATH")
        from yieldphonon.dem.mpi import worker_env

        cmd, env = [mpiexec, "-n", str(ranks), *cmd], worker_env()  # no enclosing MPI job's variables
    r = subprocess.run(cmd, cwd=directory, capture_output=True, text=True, timeout=timeout, check=False, env=env,
                       start_new_session=True)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    return r


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The written deck (JSON), and the package's own run of the same arguments (its CSV and --json)."""
    tmp = tmp_path_factory.mktemp("deck")
    mp = pytest.MonkeyPatch()
    mp.setenv("YIELDPHONON_CACHE", str(tmp / "cache"))
    from yieldphonon.cli import main

    cap = _Capture()
    try:
        with cap:
            assert main(["-q", "dem", "--engine", "lammps", "--h", "0.05", "--rate", repr(RATE), *_window(),
                         "--write-input", str(tmp / "deck"), "--json"]) == 0
        deck = json.loads(cap.text)
        with cap:
            assert main(["-q", "dem", "--engine", "lammps", "--h", "0.05", "--rate", repr(RATE), *_window(),
                         "--out", str(tmp / "pkg.csv"), "--dump-near-drop", str(tmp / "near"), "--json"]) == 0
        run = json.loads(cap.text)
    finally:
        mp.undo()
    return {"tmp": tmp, "deck": deck, "run": run, "csv": tmp / "pkg.csv"}


class _Capture:
    """stdout of a block as text (a module-scoped fixture cannot use capsys)."""

    def __enter__(self):
        import contextlib
        import io

        self.buf = io.StringIO()
        self._cm = contextlib.redirect_stdout(self.buf)
        self._cm.__enter__()
        return self

    def __exit__(self, *exc):
        self._cm.__exit__(*exc)
        self.text = self.buf.getvalue()


def test_write_input_writes_the_files_and_does_not_run(runs):
    d = runs["deck"]
    assert os.path.isfile(d["data"]) and os.path.isfile(d["input"]) and not os.path.exists(d["curve"])
    assert d["commands"] == {"serial": "lmp -in in.shear", "mpi": "mpiexec -n 2 lmp -in in.shear"}
    assert d["md_steps"] == 7000 and d["sample_every"] == 10 and d["samples"] == 701 and d["particles"] == 36
    assert d["job_key"] == runs["run"]["meta"]["job_key"]  # the deck's physics is the run's
    assert d["restitution_passed"] == runs["run"]["meta"]["restitution_passed"]
    text = pathlib.Path(d["data"]).read_text()
    assert "36 atoms" in text and " xy xz yz" in text and "Atoms # sphere" in text
    assert "read_data data.lmp" in pathlib.Path(d["input"]).read_text()


def test_the_deck_run_by_lmp_is_the_packages_curve_bit_for_bit(runs):
    from yieldphonon.dem import read_curve

    d = runs["deck"]
    _run_deck(d["directory"], timeout=120)
    mine, pkg = read_curve(d["curve"]), read_curve(runs["csv"])
    assert runs["run"]["gamma_drop"] is not None  # the comparison covers the instability and the drop
    for k in ("gamma", "sigma_xy", "contacts", "step"):
        np.testing.assert_array_equal(mine[k], pkg[k], err_msg=k)  # tolerance 0: the same commands and floats
    assert np.all(np.isnan(mine["energy"])) and np.all(np.isfinite(pkg["energy"]))  # granular styles: no energy


def test_the_deck_on_two_mpi_ranks_agrees_to_rounding_before_the_instability(runs, tmp_path):
    from yieldphonon.dem import read_curve
    from yieldphonon.dem.result import detect_drop

    src = runs["deck"]["directory"]
    for f in ("data.lmp", "in.shear"):
        shutil.copy(os.path.join(src, f), tmp_path / f)
    _run_deck(tmp_path, ranks=2)
    mine, pkg = read_curve(tmp_path / "curve.csv"), read_curve(runs["csv"])
    for k in ("gamma", "step"):
        np.testing.assert_array_equal(mine[k], pkg[k], err_msg=k)  # the tilt does not depend on the ranks
    below = pkg["gamma"] <= _gc()
    scale = np.abs(pkg["sigma_xy"]).max()
    assert below.sum() > 50
    assert np.abs(mine["sigma_xy"] - pkg["sigma_xy"])[below].max() <= 1e-12 * scale
    np.testing.assert_array_equal(mine["contacts"][below], pkg["contacts"][below])
    i, j = detect_drop(pkg["sigma_xy"]), detect_drop(mine["sigma_xy"])
    assert i is not None and abs(i - j) <= 1


def test_the_deck_holds_the_commands_the_engine_sends(monkeypatch, tmp_path):
    """Every command of the engine's run (recorded from the LAMMPS instance), in order, is the deck's protocol."""
    from yieldphonon.dem import md, run_dem
    from yieldphonon.dem.deck import plan, protocol
    from yieldphonon.dem.job import job_key

    monkeypatch.setenv("YIELDPHONON_CACHE", str(tmp_path / "cache"))
    sent, atoms = [], []

    class Recorder:
        def __init__(self, lmp):
            self._lmp = lmp

        def command(self, c):
            sent.append(c)
            return self._lmp.command(c)

        def commands_string(self, s):
            sent.extend(x for x in s.splitlines() if x.strip())
            return self._lmp.commands_string(s)

        def create_atoms(self, n, ids, types, x, *a, **kw):
            sent.append("<create_atoms>")
            atoms.append(np.array(x).reshape(n, 3))
            return self._lmp.create_atoms(n, ids, types, x, *a, **kw)

        def __getattr__(self, name):
            return getattr(self._lmp, name)

    real = md.new_instance
    monkeypatch.setattr(md, "new_instance", lambda: Recorder(real()))
    g0 = _gc() - 1e-4
    kw = {"gamma_start": g0, "gamma_end": g0 + 25 * RATE * 0.1, "rate": RATE, "seed": 5}
    res = run_dem(PAPER, "lammps", **kw)
    job, _, _ = plan(PAPER, **kw)
    assert job_key(job) == res.meta["job_key"]
    p = protocol(job)
    assert p.restitution_passed == res.meta["restitution_passed"] and p.chunks == (2, 5)
    assert sent == [*p.setup, *p.region, "<create_atoms>", *p.physics, "run 0", "run 10", "run 10", "run 5"]
    np.testing.assert_array_equal(atoms[0][:, :2], p.positions)
    deck = [x for x in p.deck(["a header"]).splitlines() if x.strip() and not x.startswith("#")]
    assert deck == [*p.setup, "read_data data.lmp", *p.physics, *p.output_lines(), *p.run_lines()]
    assert [x for x in p.run_lines() if x.startswith("run ")] == ["run 0", "run 10", "run 5"]  # 10 inside the loop
    rows = [line.split() for line in p.data().splitlines() if line[:1].isdigit() and len(line.split()) == 7]
    np.testing.assert_array_equal(np.array([[float(v) for v in r[4:6]] for r in rows]), p.positions)


def test_dump_near_drop_replays_the_run_and_the_event_moves_along_the_soft_modes(runs):
    nd = runs["run"]["near_drop"]
    assert nd is not None and nd["replay_sigma_error"] == 0.0  # the replay is the run, bit for bit
    assert nd["step_before"] < nd["onset"]["step"] <= nd["step_after"]
    assert nd["gamma_before"] == pytest.approx(runs["run"]["gamma_drop"])
    assert nd["sigma_after"] < 0.5 * nd["sigma_before"]  # after the fall
    sm = nd["soft_mode"]
    assert sm["modes"] == 5 and sm["gamma_c"] == pytest.approx(_gc())
    assert nd["onset"]["overlap"] > 0.99 and sm["random_overlap"] < 0.3  # measured 0.9994 (random: 0.27)
    assert sm["overlap"] > 0.8  # the whole drop, nonlinear: measured 0.93
    for key, step in (("before", nd["step_before"]), ("after", nd["step_after"])):
        lines = pathlib.Path(nd[key]).read_text().splitlines()
        assert lines[0] == "ITEM: TIMESTEP" and int(lines[1]) == step and int(lines[3]) == 36
        assert lines[8].startswith("ITEM: ATOMS id type radius x y z") and len(lines) == 9 + 36


HOSTILE = 'run $(touch PWNED) ${x} `touch PWNED2`; "q" \'s\' """ #c & \\\n'


def test_a_directory_name_that_looks_like_code_never_enters_the_deck(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("YIELDPHONON_CACHE", str(tmp_path / "cache"))
    monkeypatch.chdir(tmp_path)
    target = tmp_path / HOSTILE / "deck"
    code, out, err = _cli([*_window(1e-4, -1e-4 + 100 * RATE * 0.1), "--write-input", str(target), "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert d["directory"] == str(target) and d["md_steps"] == 100
    text = (target / "in.shear").read_text() + (target / "data.lmp").read_text()
    assert "PWNED" not in text and "$(touch" not in text and HOSTILE.strip() not in text
    _run_deck(target, timeout=120)
    assert (target / "curve.csv").is_file()
    assert not any(p.name.startswith("PWNED") for p in tmp_path.rglob("*"))


@pytest.mark.parametrize("argv, flag, why", [
    (["--engine", "aqs", "--write-input", "DIR"], "--write-input", "--engine lammps"),
    (["--engine", "aqs", "--dump-near-drop", "DIR"], "--dump-near-drop", "--engine lammps"),
    (["--engine", "lammps", "--write-input", "FILE"], "--write-input", "is a file"),
    (["--engine", "lammps", "--write-input", "FILE/sub"], "--write-input", "does not exist"),
    (["--engine", "lammps", "--dump-near-drop", "FILE"], "--dump-near-drop", "is a file"),
    (["--engine", "lammps", "--write-input", "DIR", "--out", "c.csv"], "--write-input", "--out"),
    (["--engine", "lammps", "--write-input", "DIR", "--resume"], "--write-input", "--resume"),
    (["--engine", "lammps", "--write-input", "DIR", "--potential", "wca"], "--engine", "aqs"),
    (["--engine", "lammps", "--write-input", "DIR", "--loading", "pure-shear"], "--loading", "simple shear"),
    (["--engine", "lammps", "--write-input", "DIR", "--gamma-start", "0.1", "--gamma-end", "0.05"], "--gamma-end",
     "beyond"),
])
def test_write_input_refusals_are_one_line_exit_2(argv, flag, why, tmp_path, capsys, monkeypatch):
    from yieldphonon.cli import main

    monkeypatch.setenv("YIELDPHONON_CACHE", str(tmp_path / "cache"))
    (tmp_path / "FILE").write_text("a file")
    argv = [str(tmp_path / a) if a in ("DIR", "FILE", "FILE/sub") else a for a in argv]
    if "--potential" not in argv:
        argv += ["--h", "0.05"]
    assert main(["-q", "dem", *argv]) == 2
    err = capsys.readouterr().err
    lines = [x for x in err.splitlines() if x.strip() and not x.startswith("yieldphonon: ")]
    assert len(lines) == 1 and flag in lines[0] and why in lines[0] and "Traceback" not in err, err
    assert not (tmp_path / "DIR").exists() and (tmp_path / "FILE").read_text() == "a file"


def test_write_deck_api_refusals(tmp_path):
    from yieldphonon.dem.deck import plan, write_deck

    with pytest.raises(ParameterError) as exc:
        plan(PAPER, gamma_end=0.1, stop_after_drop=1e-5)
    assert exc.value.name == "stop_after_drop"
    with pytest.raises(ParameterError) as exc:
        plan(PAPER, gamma_end=0.1, rate=1e-13)
    assert exc.value.name == "rate"
    (tmp_path / "f").write_text("x")
    with pytest.raises(ParameterError) as exc:
        write_deck(PAPER, tmp_path / "f", gamma_end=0.1, rate=1e-4)
    assert exc.value.name == "directory" and (tmp_path / "f").read_text() == "x"
