"""LAMMPS on several MPI ranks through the mpich wheel's mpiexec (yieldphonon.dem.mpi, .worker).

On the stable branch (gamma <= gamma_c) the 2-rank curve equals the 1-rank
curve to rounding: the ranks only reorder the force sums. Between gamma_c
and the drop the crystal is unstable and rounding differences grow
exponentially, so the comparison stops at gamma_c (the drop itself still
lands on the same sample).
"""

from __future__ import annotations

import json
import os
import sys

import numpy as np
import pytest

from yieldphonon.dem import run_dem
from yieldphonon.dem.boxes import build_cell
from yieldphonon.errors import ParameterError
from yieldphonon.model import Model
from yieldphonon.numeric.lattice import lattice_yield

pytestmark = pytest.mark.lammps

H = 0.05
PAPER = Model("triangular", "hertz", h=H)
FCC = Model("fcc", "hertz", h=H, orientation="x=[1-10],y=[111]")


@pytest.fixture(scope="module", autouse=True)
def _need_lammps():
    pytest.importorskip("lammps")
    from yieldphonon.dem.mpi import mpiexec_path

    mpiexec_path()


def _gc(model, cells=None):
    return lattice_yield(model, build_cell(model, cells).supercell).gamma_c


def _same_to_rounding(a, b, gc, sense=1):
    assert a.gamma.size == b.gamma.size
    np.testing.assert_array_equal(a.step, b.step)
    np.testing.assert_allclose(a.gamma, b.gamma, rtol=0, atol=1e-15)
    stable = sense * (a.gamma - gc) <= 0
    assert stable.sum() > 50
    np.testing.assert_allclose(b.sigma_xy[stable], a.sigma_xy[stable], rtol=1e-13)
    np.testing.assert_allclose(b.energy[stable], a.energy[stable], rtol=1e-13)
    np.testing.assert_array_equal(b.contacts[stable], a.contacts[stable])


def test_two_ranks_give_the_one_rank_curve_2d():
    gc = _gc(PAPER)
    kw = dict(gamma_start=gc - 1e-4, gamma_end=gc + 6e-4, rate=1e-7, stop_after_drop=2e-5)
    one = run_dem(PAPER, "lammps", **kw)
    two = run_dem(PAPER, "lammps", np=2, **kw)
    assert one.ranks == 1 and two.ranks == 2
    _same_to_rounding(one, two, gc)
    assert two.gamma_drop == one.gamma_drop and gc < two.gamma_drop < gc + 5e-4


@pytest.mark.slow
def test_two_ranks_give_the_one_rank_curve_3d():
    gc = _gc(FCC, (4, 2, 2))
    kw = dict(cells=(4, 2, 2), gamma_start=gc - 2e-4, gamma_end=gc + 2e-3, rate=1e-7, stop_after_drop=2e-5)
    one = run_dem(FCC, "lammps", **kw)
    two = run_dem(FCC, "lammps", np=2, **kw)
    _same_to_rounding(one, two, gc)
    assert two.gamma_drop == one.gamma_drop and gc < two.gamma_drop < gc + 1e-3


def test_one_rank_through_mpiexec_is_bitwise_the_embedded_run():
    from yieldphonon.dem.md import drive, make_job
    from yieldphonon.dem.mpi import run_job

    c = build_cell(PAPER)
    job = make_job(PAPER, c, gamma_start=0.1, gamma_end=0.1 + 3e-5, rate=1e-6)
    a, b = drive(job), run_job(job, 1)
    assert a["curve"] == b["curve"] and b["ranks"] == 1


def test_worker_environment_drops_an_enclosing_mpi_job(monkeypatch):
    from yieldphonon.dem.mpi import worker_env

    monkeypatch.setenv("PMI_RANK", "3")
    monkeypatch.setenv("HYDRA_CONTROL_FD", "9")
    env = worker_env()
    assert "PMI_RANK" not in env and "HYDRA_CONTROL_FD" not in env and env["OMP_NUM_THREADS"] == "1"
    assert os.path.isdir(env["PYTHONPATH"].split(os.pathsep)[0])


def test_a_launcher_that_fails_gives_a_clear_error(monkeypatch, tmp_path):
    from yieldphonon.dem import mpi

    fake = tmp_path / "mpiexec"
    fake.write_text("#!/bin/sh\necho 'hydra: cannot start proxies' >&2\nexit 7\n")
    fake.chmod(0o755)
    monkeypatch.setattr(mpi, "mpiexec_path", lambda: str(fake))
    with pytest.raises(mpi.MpiError, match="exited with code 7") as exc:
        run_dem(PAPER, "lammps", np=2, gamma_start=0.1, gamma_end=0.10001, rate=1e-6)
    assert "cannot start proxies" in str(exc.value)
    monkeypatch.undo()
    monkeypatch.setattr(sys, "prefix", str(tmp_path / "nowhere"))
    with pytest.raises(ParameterError, match="mpiexec") as exc2:
        mpi.mpiexec_path()
    assert exc2.value.name == "np"


def test_a_foreign_launcher_starting_singletons_is_detected(monkeypatch, tmp_path):
    """Another MPI's mpiexec would start P independent 'rank 0 of 1' processes: refused, not run P times."""
    from yieldphonon.dem import mpi

    fake = tmp_path / "mpiexec"
    fake.write_text('#!/bin/sh\nshift 4\n"$@" & "$@"\nwait\n')  # drops "-launcher fork -n 2"
    fake.chmod(0o755)
    monkeypatch.setattr(mpi, "mpiexec_path", lambda: str(fake))
    with pytest.raises(mpi.MpiError, match="sees 1 MPI rank"):
        run_dem(PAPER, "lammps", np=2, gamma_start=0.1, gamma_end=0.10001, rate=1e-6)


def test_a_launcher_that_hangs_times_out(monkeypatch, tmp_path):
    from yieldphonon.dem import mpi
    from yieldphonon.dem.md import make_job

    fake = tmp_path / "mpiexec"
    fake.write_text("#!/bin/sh\necho 'waiting for proxies' >&2\nsleep 30\n")
    fake.chmod(0o755)
    monkeypatch.setattr(mpi, "mpiexec_path", lambda: str(fake))
    job = make_job(PAPER, build_cell(PAPER), gamma_start=0.1, gamma_end=0.10001, rate=1e-6)
    with pytest.raises(mpi.MpiError, match="within 1 s") as exc:
        mpi.run_job(job, 2, start_timeout=1.0)
    assert "waiting for proxies" in str(exc.value)


def test_an_error_inside_the_worker_comes_back(tmp_path):
    from yieldphonon.dem.md import make_job
    from yieldphonon.dem.mpi import MpiError, run_job

    job = make_job(PAPER, build_cell(PAPER), gamma_start=0.1, gamma_end=0.10001, rate=1e-6)
    job["basis"] = [[0, 0], [0, 0]]  # a damaged job file: data, never code
    with pytest.raises(ParameterError) as exc:
        run_job(job, 2, jobdir=str(tmp_path))
    assert exc.value.name == "cells"
    # whichever rank got there first left the record (rank 1 can exit before rank 0 writes: seen in CI)
    records = sorted(tmp_path.glob("error*.json"))
    assert records and all(json.loads(f.read_text())["type"] == "ParameterError" for f in records)
    job = make_job(PAPER, build_cell(PAPER), gamma_start=0.1, gamma_end=0.10001, rate=1e-6)
    job["restitution"] = 5.0  # LAMMPS rejects it: a LAMMPS error on every rank
    with pytest.raises(MpiError, match="worker"):
        run_job(job, 2)


_SLOW_RANK0 = """
import os, time
if os.environ.get("PMI_RANK") == "0":
    import yieldphonon._io as io
    _write = io.atomic_write
    def _late(path, *args, **kwargs):
        if os.path.basename(path) in ("result.json", "error.json"):  # not the checkpoints along the run
            time.sleep(float(os.environ.get("YP_RANK0_DELAY", "3")))
        return _write(path, *args, **kwargs)
    io.atomic_write = _late
"""


@pytest.fixture
def slow_rank_0(tmp_path, monkeypatch):
    """Workers whose rank 0 writes its record 3 s late (a sitecustomize on their PYTHONPATH)."""
    site = tmp_path / "site"
    site.mkdir()
    (site / "sitecustomize.py").write_text(_SLOW_RANK0)
    monkeypatch.setenv("PYTHONPATH", str(site))
    jobdir = tmp_path / "job"
    jobdir.mkdir()
    return jobdir


def test_an_error_comes_back_when_rank_0_is_killed_before_it_writes(slow_rank_0, monkeypatch):
    # The CI failure: every rank fails on a damaged job, rank 1 exits first, mpiexec kills rank 0 before it has
    # written error.json, and the user got "exited with code 1 and no result". Rank 0's write waits 120 s here:
    # on a loaded machine rank 1 reached its own error more than 3 s after rank 0 (seen in CI), and rank 0 must
    # be killed by mpiexec, not outrun (the wait costs nothing: the kill comes as soon as rank 1 exits).
    monkeypatch.setenv("YP_RANK0_DELAY", "120")
    from yieldphonon.dem.md import make_job
    from yieldphonon.dem.mpi import run_job

    job = make_job(PAPER, build_cell(PAPER), gamma_start=0.1, gamma_end=0.10001, rate=1e-6)
    job["basis"] = [[0, 0], [0, 0]]
    with pytest.raises(ParameterError) as exc:
        run_job(job, 2, jobdir=str(slow_rank_0))
    assert exc.value.name == "cells"
    assert not (slow_rank_0 / "error.json").exists()  # rank 0 really was killed first: the record is rank 1's
    assert json.loads((slow_rank_0 / "error.rank1.json").read_text())["rank"] == 1


def test_a_result_comes_back_when_rank_0_writes_last(slow_rank_0):
    # The same race on success: rank 1 exiting (code 0) made mpiexec end rank 0 before it wrote result.json
    # ("exited with code 0 and no result"); now the other ranks wait for rank 0's record.
    from yieldphonon.dem.md import make_job
    from yieldphonon.dem.mpi import run_job

    job = make_job(PAPER, build_cell(PAPER), gamma_start=0.1, gamma_end=0.10001, rate=1e-6)
    out = run_job(job, 2, jobdir=str(slow_rank_0))
    assert out["complete"] and len(out["curve"]["gamma"]) > 1


def test_collect_reports_the_lowest_failing_rank_and_the_launchers_output(tmp_path):
    from yieldphonon.dem.mpi import MpiError, _collect

    err = tmp_path / "stderr.txt"
    err.write_text("")
    with pytest.raises(MpiError, match="code 9 and no result(.|\n)*BAD TERMINATION"):
        _collect(str(tmp_path), 9, 3, str(err), ["= BAD TERMINATION OF ONE OF YOUR APPLICATION PROCESSES"])
    (tmp_path / "error.rank2.json").write_text(json.dumps({"type": "RuntimeError", "message": "two", "rank": 2}))
    (tmp_path / "error.rank1.json").write_text(json.dumps({"type": "RuntimeError", "message": "one", "rank": 1}))
    with pytest.raises(MpiError, match=r"failed \(rank 1\): RuntimeError: one"):
        _collect(str(tmp_path), 1, 3, str(err))
    (tmp_path / "error.json").write_text(json.dumps({"type": "ParameterError", "name": "h", "message": "h: bad"}))
    with pytest.raises(ParameterError) as exc:
        _collect(str(tmp_path), 1, 3, str(err))
    assert exc.value.name == "h"
