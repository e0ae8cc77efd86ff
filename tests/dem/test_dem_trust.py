"""DEM runs give the right answer or a one-line refusal (issue 17: items 5, 9, 10, 11, 12).

Property tests over generated inputs (Hypothesis, derandomized, no database); each asserts how many inputs it
covered, so the numbers quoted in the issue's closing note are checked here:

* :func:`test_damaged_restart_sets_are_refused` (N_DAMAGED): one part of a real restart set (state, LAMMPS
  restart, snapshot, curve) truncated, a byte flipped, bytes appended, replaced by random bytes, deleted, made a
  directory or a symlink, a field retyped or edited, curve lines cut, or swapped for the same part of another set;
* :func:`test_resealed_restart_sets_are_refused_by_their_cross_checks` (N_RESEALED): the same set damaged and its
  hashes and digest recomputed (a deliberate edit): cut curves, edited steps, sample counts and completeness,
  the last sample's energy or contacts, perturbed positions, velocities or spins (those through LAMMPS);
* :func:`test_box_sizes_are_refused_before_anything_is_built` (N_SIZES): cell counts and supercell matrices
  beyond the engines' limits, 2D and 3D;
* :func:`test_non_finite_potentials_stop_the_minimiser_at_once` (N_NAN): NaN or infinite phi, phi' or phi'' at
  a random evaluation, on random pairs.

What the cross-checks cannot see (said in :mod:`yieldphonon.dem.restart`): an interior value of the curve edited
and resealed has no second source, only its hash.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from yieldphonon.dem import DemInterrupted, read_curve, run_dem
from yieldphonon.dem.boxes import build_cell
from yieldphonon.dem.cell import orthogonal_supercell
from yieldphonon.dem.job import job_key, make_job
from yieldphonon.dem.restart import claim, sha256_file, state_digest, verify
from yieldphonon.errors import ParameterError
from yieldphonon.model import Model

PAPER = Model("triangular", "hertz", h=0.05)
GC = 0.11183750858120159
KW = dict(gamma_start=GC - 1e-4, gamma_end=GC + 2e-4, rate=1e-7)  # 30 000 steps through the drop, 301 samples
N_DAMAGED = 250
N_RESEALED = 60
N_SIZES = 300
N_NAN = 80
PROP = dict(derandomize=True, deadline=None, database=None, suppress_health_check=list(HealthCheck))
PARTS = ("state", "restart", "snapshot", "curve")


def _job(rdir, **kw):
    kw = {**KW, **kw}
    return make_job(PAPER, build_cell(PAPER), gamma_start=kw["gamma_start"], gamma_end=kw["gamma_end"],
                    rate=kw["rate"], restart_dir=rdir, resume=True)


def _stop_at(n):
    def cb(info):
        if info["done"] >= n:
            raise KeyboardInterrupt

    return cb


@pytest.fixture(scope="module")
def sets(tmp_path_factory):
    """Two real restart sets of one job: interrupted at step 12 000, and complete (after the drop)."""
    pytest.importorskip("lammps")
    root = tmp_path_factory.mktemp("sets")
    part, full = root / "part", root / "full"
    with pytest.raises(DemInterrupted):
        run_dem(PAPER, "lammps", restart_dir=part, progress=_stop_at(12_000), **KW)
    res = run_dem(PAPER, "lammps", restart_dir=full, **KW)
    for d in (part, full):
        assert json.loads((d / "state.json").read_text())["job_key"] == job_key(_job(str(d)))
        verify(str(d), _job(str(d)))  # the undamaged sets check
    return {"part": part, "full": full, "result": res}


def _files(d):
    st_ = json.loads((d / "state.json").read_text())
    return {"state": d / "state.json", **{k: d / f["name"] for k, f in st_["files"].items()}}


def _reseal(d):
    """Recompute every hash, size and the digest: what a deliberate edit would do."""
    p = d / "state.json"
    st_ = json.loads(p.read_text())
    for f in st_["files"].values():
        q = d / f["name"]
        if q.is_file():
            f["sha256"], f["bytes"] = sha256_file(q), q.stat().st_size
    st_["digest"] = state_digest(st_)
    p.write_text(json.dumps(st_))


def _refused(fn):
    with pytest.raises(ParameterError) as exc:
        fn()
    assert exc.value.name == "resume", str(exc.value)
    assert "\n" not in str(exc.value)
    return str(exc.value)


# --------------------------------------------------------------------------- item 5: damaged restart sets
STATE_KEYS = ("format", "job_key", "step", "total_steps", "samples", "ranks", "seconds", "complete", "files",
              "digest", "job")
WRONG = st.sampled_from([None, "12000", 12000.5, True, [], {}, -1, 0, 10**30, "", float("1e308")])
DAMAGE = st.one_of(
    st.tuples(st.just("truncate"), st.sampled_from(PARTS), st.floats(0, 1, exclude_max=True)),
    st.tuples(st.just("flip"), st.sampled_from(PARTS), st.floats(0, 1, exclude_max=True), st.integers(1, 255)),
    st.tuples(st.just("append"), st.sampled_from(PARTS), st.binary(min_size=1, max_size=64)),
    st.tuples(st.just("replace"), st.sampled_from(PARTS), st.binary(max_size=300)),
    st.tuples(st.just("delete"), st.sampled_from(PARTS)),
    st.tuples(st.just("directory"), st.sampled_from(PARTS)),
    st.tuples(st.just("symlink"), st.sampled_from(PARTS), st.sampled_from(["/dev/zero", "copy"])),
    st.tuples(st.just("retype"), st.sampled_from(STATE_KEYS), WRONG),
    st.tuples(st.just("edit"), st.sampled_from(["step", "samples", "total_steps", "complete", "ranks", "seconds"]),
              st.integers(-3, 3).filter(bool)),
    st.tuples(st.just("cut"), st.integers(0, 120)),
    st.tuples(st.just("swap"), st.sampled_from(PARTS)),
)


def _damage(d, other, how):
    files = _files(d)
    kind, *arg = how
    if kind in ("truncate", "flip", "append", "replace", "delete", "directory", "symlink", "swap"):
        p = files[arg[0]]
        data = p.read_bytes()
        if kind == "truncate":
            p.write_bytes(data[: int(arg[1] * len(data))])
        elif kind == "flip":
            b = bytearray(data)
            b[int(arg[1] * len(b))] ^= arg[2]
            p.write_bytes(bytes(b))
        elif kind == "append":
            p.write_bytes(data + arg[1])
        elif kind == "replace":
            p.write_bytes(arg[1] if arg[1] != data else arg[1] + b"x")
        elif kind == "delete":
            p.unlink()
        elif kind == "directory":
            p.unlink()
            p.mkdir()
        elif kind == "symlink":
            p.unlink()
            if arg[1] == "copy":
                (d / "elsewhere").write_bytes(data)
                os.symlink(d / "elsewhere", p)
            else:
                os.symlink(arg[1], p)
        else:  # the same part of the other (complete) set, under this set's name
            q = _files(other)[arg[0]]
            p.write_bytes(q.read_bytes())
    elif kind in ("retype", "edit"):
        p = files["state"]
        st_ = json.loads(p.read_text())
        if kind == "retype":
            st_[arg[0]] = arg[1] if st_.get(arg[0]) != arg[1] else "changed"
        else:
            k = arg[0]
            st_[k] = (not st_[k]) if isinstance(st_[k], bool) else st_[k] + arg[1]
        p.write_text(json.dumps(st_))
    else:  # cut the curve to its first lines (header included)
        p = files["curve"]
        lines = p.read_text().splitlines(True)
        p.write_text("".join(lines[: min(arg[0], len(lines) - 1)]))


def test_damaged_restart_sets_are_refused(sets, tmp_path):
    """Any damage to any part of a set is refused before LAMMPS starts (ParameterError resume, one line)."""
    seen = []

    @settings(max_examples=N_DAMAGED, **PROP)
    @given(base=st.sampled_from(["part", "full"]), how=DAMAGE)
    def prop(base, how):
        seen.append(how[0])
        d = tmp_path / f"d{len(seen)}"
        shutil.copytree(sets[base], d)
        _damage(d, sets["full" if base == "part" else "part"], how)
        job = _job(str(d))
        _refused(lambda: verify(str(d), job))
        _refused(lambda: claim(str(d), job, resume=True)[0].release())
        shutil.rmtree(d)

    prop()
    assert len(seen) == N_DAMAGED and len(set(seen)) == 11  # every kind of damage was tried


RESEAL = st.one_of(
    st.tuples(st.just("cut"), st.integers(2, 120), st.booleans()),
    st.tuples(st.just("state"), st.sampled_from(["step", "samples", "total_steps", "complete"]),
              st.integers(-3, 3).filter(bool)),
    st.tuples(st.just("last-row"), st.sampled_from(["energy", "contacts"]), st.floats(1e-11, 1e-3)),
    st.tuples(st.just("snapshot"), st.sampled_from(["x", "v", "omega"]), st.integers(0, 35), st.integers(0, 1),
              st.floats(1e-11, 1e-3)),
)


def _restart_check(d, job):
    """What drive does after verify: read the LAMMPS restart and compare it with the snapshot."""
    from yieldphonon.dem.contact import RESTITUTION
    from yieldphonon.dem.lammps import new_instance
    from yieldphonon.dem.md import _read_restart

    st_ = verify(str(d), job)
    files = {k: os.path.join(d, f["name"]) for k, f in st_["files"].items()}
    with np.load(files["snapshot"]) as z:
        snap = {k: z[k] for k in z.files}
    lmp = new_instance()
    try:
        _read_restart(lmp, files["restart"], RESTITUTION, st_["step"], snap, build_cell(PAPER), str(d))
    finally:
        lmp.close()


def test_resealed_restart_sets_are_refused_by_their_cross_checks(sets, tmp_path):
    """Edited on purpose, hashes recomputed: the parts still disagree with each other (or with LAMMPS's restart)."""
    seen = []

    @settings(max_examples=N_RESEALED, **PROP)
    @given(base=st.sampled_from(["part", "full"]), how=RESEAL)
    def prop(base, how):
        seen.append(how[0])
        d = tmp_path / f"r{len(seen)}"
        shutil.copytree(sets[base], d)
        files = _files(d)
        kind, *arg = how
        st_ = json.loads(files["state"].read_text())
        if kind == "cut":
            lines = files["curve"].read_text().splitlines(True)
            k = min(arg[0], len(lines) - 1)
            files["curve"].write_text("".join(lines[:k]))
            if arg[1]:  # and the state made to agree with the cut curve's length
                st_["samples"] = k - 1
        elif kind == "state":
            st_[arg[0]] = (not st_[arg[0]]) if isinstance(st_[arg[0]], bool) else st_[arg[0]] + arg[1]
        elif kind == "last-row":
            c = read_curve(files["curve"])
            c[arg[0]][-1] = c[arg[0]][-1] * (1 + arg[1]) if arg[0] == "energy" else c[arg[0]][-1] + 1
            from yieldphonon.dem.result import write_curve

            write_curve(files["curve"], c)
        else:
            with np.load(files["snapshot"]) as z:
                snap = {k: z[k].copy() for k in z.files}
            a = snap[arg[0]]
            a[arg[1], arg[2]] += arg[3] * (1.0 if arg[0] != "v" else max(1e-300, float(np.abs(a).max())))
            np.savez(files["snapshot"], **snap)
        files["state"].write_text(json.dumps(st_))
        _reseal(d)
        job = _job(str(d))
        _refused(lambda: _restart_check(d, job))
        shutil.rmtree(d)

    prop()
    assert len(seen) == N_RESEALED and len(set(seen)) == 4


PY = [sys.executable, "-m", "yieldphonon"]
CLI = ["dem", "--engine", "lammps", "--h", "0.05", "--gamma-start", repr(KW["gamma_start"]), "--gamma-end",
       repr(KW["gamma_end"]), "--rate", "1e-7", "--resume"]


def _cut_to(n):
    def fn(d):
        p = _files(d)["curve"]
        p.write_text("".join(p.read_text().splitlines(True)[: n + 1]))

    return fn


def _state_edit(**kw):
    def fn(d):
        p = d / "state.json"
        p.write_text(json.dumps({**json.loads(p.read_text()), **kw}))

    return fn


def _truncate(part):
    def fn(d):
        p = _files(d)[part]
        p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])

    return fn


def _perturb(d):
    p = _files(d)["snapshot"]
    with np.load(p) as z:
        snap = {k: z[k].copy() for k in z.files}
    snap["x"][3, 0] += 1e-6
    np.savez(p, **snap)


@pytest.mark.parametrize("base, damage, np_", [
    ("full", _cut_to(150), 1),  # the issue: a cut curve came back "complete" with a wrong drop strain
    ("part", _state_edit(complete=True), 1),  # the issue: the partial curve came back as complete
    ("part", _perturb, 1),  # the issue: perturbed positions were used silently
    ("part", _truncate("restart"), 1),
    ("part", _truncate("restart"), 2),
    ("part", _truncate("snapshot"), 1),
    ("part", _state_edit(step="12000", samples=None), 1),
    ("part", lambda d: _files(d)["curve"].write_bytes(os.urandom(2000)), 1),
], ids=["cut-curve", "complete-edited", "perturbed-snapshot", "truncated-lmp", "truncated-lmp-2-ranks",
        "truncated-snapshot", "wrong-types", "garbage-curve"])
def test_resume_from_a_damaged_set_is_one_line_exit_2(sets, tmp_path, base, damage, np_):
    d = tmp_path / "r"
    shutil.copytree(sets[base], d)
    damage(d)
    r = subprocess.run([*PY, *CLI, "--restart-dir", str(d), "--np", str(np_)], capture_output=True, text=True,
                       timeout=300, check=False, env={**os.environ, "YIELDPHONON_CACHE": str(tmp_path / "cache")})
    lines = [x for x in r.stderr.splitlines() if x.strip() and not x.startswith("yieldphonon: ")]
    assert r.returncode == 2 and len(lines) == 1 and "--resume" in lines[0] and "damaged" in lines[0], r.stderr
    assert "Traceback" not in r.stderr and r.stdout == ""


# --------------------------------------------------------------------------- item 9: never overwrite another run
def test_a_run_without_resume_never_replaces_a_restart(sets, tmp_path):
    for base, rate in (("part", 2e-7), ("part", 1e-7), ("full", 1e-7)):  # another run's, this run's, complete
        d = tmp_path / f"{base}-{rate:g}"
        shutil.copytree(sets[base], d)
        before = {f: sha256_file(d / f) for f in os.listdir(d) if (d / f).is_file()}
        with pytest.raises(ParameterError, match="pass resume") as exc:
            run_dem(PAPER, "lammps", restart_dir=d, **{**KW, "rate": rate})
        assert exc.value.name == "restart_dir" and "\n" not in str(exc.value)
        assert {f: sha256_file(d / f) for f in os.listdir(d) if (d / f).is_file()} == before


def test_a_run_removes_only_its_own_files(tmp_path):
    pytest.importorskip("lammps")
    d = tmp_path / "shared"
    d.mkdir()
    mine = {"curve-final.csv": "keep me", "restart-notes.txt": "and me", "snapshot-1.npz": "me too"}
    for f, text in mine.items():
        (d / f).write_text(text)
    res = run_dem(PAPER, "lammps", restart_dir=d, restart_every=0, gamma_start=0.1, gamma_end=0.1 + 2e-5,
                  rate=1e-6)  # a restart set at every chunk: each replaces the run's previous one
    assert res.complete
    for f, text in mine.items():
        assert (d / f).read_text() == text
    st_ = json.loads((d / "state.json").read_text())
    ours = {f["name"] for f in st_["files"].values()}
    assert set(os.listdir(d)) == set(mine) | ours | {"state.json", ".lock"}


def test_a_directory_in_use_is_refused(tmp_path):
    pytest.importorskip("lammps")
    d = tmp_path / "busy"
    job = _job(str(d))
    held, state = claim(str(d), job, resume=False)
    try:
        assert state is None
        with pytest.raises(ParameterError, match="in use by another running job") as exc:
            run_dem(PAPER, "lammps", restart_dir=d, **KW)
        assert exc.value.name == "restart_dir" and str(os.getpid()) in str(exc.value)
    finally:
        held.release()
    assert not (d / "state.json").exists()


RUNNER = """
import sys
import yieldphonon.dem.run as r
r.AUTO_RESTART_WORK = 0  # this small run keeps its restart in the cache, like a long one
from yieldphonon.model import Model
seen = []
def cb(info):
    if not seen:
        seen.append(1)
        print("running", flush=True)
        sys.stdin.readline()  # hold the directory until the test says go
res = r.run_dem(Model("triangular", "hertz", h=0.05), "lammps", gamma_start=%r, gamma_end=%r, rate=1e-7, progress=cb)
print("done", res.complete, flush=True)
"""


def test_two_identical_runs_never_share_the_default_restart_directory(tmp_path, monkeypatch):
    """The second of two identical runs is refused while the first runs, and afterwards (it would replace it)."""
    pytest.importorskip("lammps")
    import yieldphonon.dem.run as run_mod

    monkeypatch.setenv("YIELDPHONON_CACHE", str(tmp_path / "cache"))
    code = RUNNER % (KW["gamma_start"], KW["gamma_end"])
    p = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                         env={**os.environ, "YIELDPHONON_CACHE": str(tmp_path / "cache")})
    try:
        assert p.stdout.readline().strip() == "running"
        monkeypatch.setattr(run_mod, "AUTO_RESTART_WORK", 0)
        with pytest.raises(ParameterError, match="in use by another running job") as exc:
            run_dem(PAPER, "lammps", **KW)
        assert exc.value.name == "restart_dir" and f"pid {p.pid}" in str(exc.value)
        p.stdin.write("go\n")
        p.stdin.flush()
        assert p.stdout.readline().strip() == "done True"
    finally:
        p.kill()
        p.wait()
    (d,) = (tmp_path / "cache" / "dem-runs").iterdir()
    verify(str(d), _job(str(d)))  # the first run's set is whole
    with pytest.raises(ParameterError, match=r"holds this run's restart \(complete\)"):
        run_dem(PAPER, "lammps", **KW)
    again = run_dem(PAPER, "lammps", resume=True, **KW)  # what the message says to do
    assert again.complete and again.meta["resumed_from_step"] == 30_000


# --------------------------------------------------------------------------- item 10: a failing write after the run
def test_a_failing_out_write_keeps_the_curve(tmp_path, monkeypatch):
    from yieldphonon._io import OutputError

    monkeypatch.setenv("YIELDPHONON_CACHE", str(tmp_path / "cache"))
    out_dir = tmp_path / "out"
    out_dir.mkdir()

    def vanish(info):  # the directory is replaced by a file while the run goes on
        if info["done"] >= 1 and out_dir.is_dir():
            out_dir.rmdir()
            out_dir.write_text("a file now")

    with pytest.raises(OutputError, match="saved to") as exc:
        run_dem(PAPER, gamma_start=0.1, gamma_end=0.103, out=out_dir / "c.csv", progress=vanish)
    e = exc.value
    assert e.name == "out" and e.result is not None and e.result.complete
    np.testing.assert_array_equal(read_curve(e.saved_to[0])["sigma_xy"], e.result.sigma_xy)


def test_cli_outputs_that_fail_after_the_work_are_saved_elsewhere(tmp_path, monkeypatch, capsys):
    """dem --out and vdos --out: the directory vanishes during the work; exit 2, one line saying where it went."""
    import yieldphonon.dem
    import yieldphonon.numeric.vdos
    from yieldphonon.cli import main

    monkeypatch.setenv("YIELDPHONON_CACHE", str(tmp_path / "cache"))
    for cmd, module, fn, name in (
            (["dem", "--h", "0.05", "--gamma-start", "0.1", "--gamma-end", "0.102"], yieldphonon.dem, "run_dem",
             "c.csv"),
            (["vdos", "--h", "0.05", "--gamma", "0", "--N", "50"], yieldphonon.numeric.vdos, "vdos", "v.npz")):
        out_dir = tmp_path / name
        out_dir.mkdir()
        real = getattr(module, fn)

        def work(*a, real=real, out_dir=out_dir, **kw):
            res = real(*a, **kw)
            out_dir.rmdir()
            out_dir.write_text("a file now")
            return res

        monkeypatch.setattr(module, fn, work)
        assert main(["-q", *cmd, "--out", str(out_dir / name)]) == 2
        err = capsys.readouterr().err
        lines = [x for x in err.splitlines() if x.strip() and not x.startswith("yieldphonon: ")]
        assert len(lines) == 1 and "--out" in lines[0] and "saved to" in lines[0], err
        saved = lines[0].split("saved to ")[1].split(" (and")[0]
        assert os.path.getsize(saved) > 0 and os.path.exists(saved + ".json")


@pytest.mark.lammps
def test_a_restart_directory_that_vanishes_mid_run_does_not_lose_the_run(tmp_path):
    pytest.importorskip("lammps")
    full = run_dem(PAPER, "lammps", **KW)
    d = tmp_path / "r"

    def vanish(info):
        if info["done"] >= 10_000 and d.is_dir():
            shutil.rmtree(d)
            d.write_text("a file now")

    res = run_dem(PAPER, "lammps", restart_dir=d, restart_every=0, progress=vanish, **KW)
    assert res.complete and "no further restarts" in res.meta["restart_error"]
    assert res.summary()["warnings"] == [res.meta["restart_error"]]
    np.testing.assert_array_equal(res.sigma_xy, full.sigma_xy)  # the run itself is untouched


# --------------------------------------------------------------------------- item 11: sizes, NaN potentials
FCC = Model("fcc", "hertz", h=0.05, orientation="x=[1-10],y=[111]")


def test_box_sizes_are_refused_before_anything_is_built(monkeypatch):
    import yieldphonon.dem.aqs
    import yieldphonon.dem.cell
    import yieldphonon.dem.md
    import yieldphonon.dem.run
    from yieldphonon.dem.run import MAX_PARTICLES

    def never(*a, **k):
        raise AssertionError("built or started before the size was checked")

    for mod, fn in ((yieldphonon.dem.cell, "_sites"), (yieldphonon.dem.aqs, "run_aqs"),
                    (yieldphonon.dem.md, "drive"), (yieldphonon.dem.run, "_hessian")):
        monkeypatch.setattr(mod, fn, never)
    seen = []

    @settings(max_examples=N_SIZES, **PROP)
    @given(model=st.sampled_from([PAPER, FCC, Model("fcc", "hertz", h=0.05)]), engine=st.sampled_from(["aqs", "lammps"]),
           counts=st.lists(st.integers(1, 10**6), min_size=3, max_size=3), matrix=st.booleans(),
           extra=st.lists(st.integers(-5, 5), min_size=9, max_size=9))
    def prop(model, engine, counts, matrix, extra):
        dim = model.dim
        counts = counts[:dim]
        unit = 1 if matrix or dim == 2 else abs(round(np.linalg.det(orthogonal_supercell(model))))
        limit = MAX_PARTICLES[engine]
        i = 0
        while int(np.prod(counts, dtype=object)) * unit <= limit:  # grow the box past the engine's limit
            counts[i % dim] = min(10**6, 2 * counts[i % dim] + 1)
            i += 1
        if matrix:  # a supercell matrix: the counts on the diagonal, small entries below it (det = product)
            cells = [[counts[i] if i == j else (extra[3 * i + j] if j < i else 0) for j in range(dim)]
                     for i in range(dim)]
        else:
            cells = tuple(counts)
        seen.append(int(np.prod(counts, dtype=object)) * unit)
        with pytest.raises(ParameterError) as exc:
            run_dem(model, engine, cells=cells, gamma_end=0.01 * model.sense)
        assert exc.value.name == "cells" and "max_particles" in str(exc.value), str(exc.value)

    prop()
    assert len(seen) == N_SIZES and min(seen) > MAX_PARTICLES["aqs"]
    # at the limit itself the box is accepted (and still not built: its sites are enumerated when first used)
    assert build_cell(PAPER, (250, 200), max_particles=MAX_PARTICLES["aqs"]).particles == 50_000
    with pytest.raises(ParameterError, match="max_particles = 50000"):
        build_cell(PAPER, (250, 201), max_particles=MAX_PARTICLES["aqs"])


class _Poisoned:
    """The model's pair kernel, made non-finite from its ``when``-th call on, on some pairs."""

    def __init__(self, model, when, what, value, frac):
        self.model, self.when, self.what, self.value, self.frac = model, when, what, value, frac
        self.potential = model.potential
        self.kernel = self
        self.calls = self.after = 0

    def pair(self, xi):
        self.calls += 1
        out = [np.array(np.broadcast_to(x, np.shape(xi)), dtype=float) for x in self.model.kernel.pair(xi)]
        if self.calls > self.when:
            self.after += 1  # evaluated again after a non-finite value was returned
        if self.calls >= self.when and out[0].size:
            k = max(1, int(self.frac * out[0].size))
            out[self.what][:k] = self.value
        return tuple(out)


def test_non_finite_potentials_stop_the_minimiser_at_once():
    from yieldphonon.dem.aqs import relax
    from yieldphonon.dem.pairs import PairSystem

    cell = build_cell(PAPER, (4, 4))
    seen = []

    @settings(max_examples=N_NAN, **PROP)
    @given(when=st.integers(1, 12), what=st.integers(0, 2), value=st.sampled_from([np.nan, np.inf, -np.inf]),
           frac=st.floats(0, 1), gamma=st.floats(0, 0.1), seed=st.integers(0, 2**31))
    def prop(when, what, value, frac, gamma, seed):
        seen.append(1)
        poisoned = _Poisoned(PAPER, when, what, value, frac)
        system = PairSystem(poisoned, cell.box(gamma))
        pos = cell.positions(gamma, noise=1e-3, seed=seed)
        try:
            relax(system, pos)
        except ParameterError as exc:
            assert exc.name == "potential" and "not finite" in str(exc) and "\n" not in str(exc)
            assert poisoned.after == 0  # refused at the first non-finite value, not one evaluation later
        else:
            assert poisoned.calls < when  # converged before the poison: then nothing was non-finite

    prop()
    assert len(seen) == N_NAN


def test_a_nan_potential_in_the_cli_is_one_line_exit_2(tmp_path):
    f = tmp_path / "nan.toml"
    f.write_text('name = "nanpot"\nenergy = "kappa*log(r - d)"\ncutoff = "d"\n')
    r = subprocess.run([*PY, "dem", "--potential", str(f), "--h", "0.05", "--cells", "2,2", "--gamma-end", "0.1"],
                       capture_output=True, text=True, timeout=120, check=False,
                       env={**os.environ, "YIELDPHONON_CACHE": str(tmp_path / "cache")})
    lines = [x for x in r.stderr.splitlines() if x.strip() and not x.startswith("yieldphonon: ")]
    assert r.returncode == 2 and len(lines) == 1 and "--potential" in lines[0] and "Traceback" not in r.stderr, \
        r.stderr


def test_size_refusals_of_the_issue_in_the_cli(tmp_path):
    for argv in (["dem", "--h", "0.05", "--cells", "3100,3100"],
                 ["dem", "--lattice", "fcc", "--h", "0.05", "--cells", "118,118,118"],
                 ["dem", "--engine", "lammps", "--h", "0.05", "--cells", "1500,1500"]):
        r = subprocess.run([*PY, *argv], capture_output=True, text=True, timeout=120, check=False,
                           env={**os.environ, "YIELDPHONON_CACHE": str(tmp_path / "cache")})
        assert r.returncode == 2 and "--cells" in r.stderr and "max_particles" in r.stderr, r.stderr

