"""Long LAMMPS runs: restart files, resume, clean interruption by SIGINT (yieldphonon.dem.md, .progress).

An interrupted run writes its restart (LAMMPS ``write_restart`` plus the exact
state by atom ID) and the curve so far, atomically; resuming reproduces the
uninterrupted curve bit for bit on the same number of ranks, and writing
restarts does not change a run.
"""

from __future__ import annotations

import json
import os
import signal

import numpy as np
import pytest

from yieldphonon.dem import DemInterrupted, read_curve, run_dem
from yieldphonon.errors import ParameterError
from yieldphonon.model import Model

pytestmark = pytest.mark.lammps

PAPER = Model("triangular", "hertz", h=0.05)
GC = 0.11183750858120159
KW = dict(gamma_start=GC - 1e-4, gamma_end=GC + 2e-4, rate=1e-7)  # 30 000 steps, through the drop
COLUMNS = ("gamma", "sigma_xy", "energy", "contacts", "step")


@pytest.fixture(scope="module", autouse=True)
def _need_lammps():
    pytest.importorskip("lammps")


@pytest.fixture(scope="module")
def uninterrupted():
    return run_dem(PAPER, "lammps", **KW)


def _stop_at(n, how="raise"):
    def cb(info):
        if info["done"] >= n:
            if how == "raise":
                raise KeyboardInterrupt
            os.kill(os.getpid(), signal.SIGINT)  # a real Ctrl-C, delivered mid-run

    return cb


def _identical(a, b):
    for k in COLUMNS:
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k), err_msg=k)


@pytest.mark.parametrize("how", ["raise", "sigint"])
def test_interrupt_writes_the_curve_and_restart_and_resume_is_bitwise(tmp_path, uninterrupted, how):
    rdir, out = tmp_path / "restart", tmp_path / "curve.csv"
    with pytest.raises(DemInterrupted) as exc:
        run_dem(PAPER, "lammps", restart_dir=rdir, out=out, progress=_stop_at(12_000, how), **KW)
    part = exc.value.result
    assert isinstance(exc.value, KeyboardInterrupt) and not part.complete
    assert exc.value.restart_dir == str(rdir) and "resume=True" in str(exc.value)
    step = int(part.step[-1])
    assert 12_000 <= step <= 13_000  # stopped at the next chunk boundary
    assert sorted(os.listdir(rdir)) == sorted([f"restart-{step}.lmp", f"snapshot-{step}.npz", f"curve-{step}.csv",
                                               "state.json", ".lock"])
    state = json.loads((rdir / "state.json").read_text())
    assert state["step"] == step and not state["complete"]
    saved = read_curve(out)  # the partial curve, atomically written, integers as integers
    assert saved["contacts"].dtype == np.int64 and saved["step"][-1] == step
    np.testing.assert_array_equal(saved["sigma_xy"], uninterrupted.sigma_xy[: saved["step"].size])
    assert not [f for f in os.listdir(tmp_path) if f.endswith(".new")]
    seen = []
    res = run_dem(PAPER, "lammps", restart_dir=rdir, resume=True, out=out, progress=seen.append, **KW)
    assert res.complete and res.meta["resumed_from_step"] == step
    assert seen[0]["done"] == step + 100 and seen[-1]["done"] == seen[-1]["total"] == 30_000  # progress resumes too
    assert all(i["eta"] is not None and i["eta"] >= 0 for i in seen)
    _identical(res, uninterrupted)
    assert res.gamma_drop == uninterrupted.gamma_drop
    np.testing.assert_array_equal(read_curve(out)["sigma_xy"], uninterrupted.sigma_xy)
    again = run_dem(PAPER, "lammps", restart_dir=rdir, resume=True, **KW)  # complete: nothing is run
    assert again.meta["resumed_from_step"] == int(uninterrupted.step[-1])
    _identical(again, uninterrupted)


def test_writing_restarts_does_not_change_the_run(tmp_path, uninterrupted):
    r = run_dem(PAPER, "lammps", restart_dir=tmp_path, restart_every=0, **KW)  # a restart at every chunk
    _identical(r, uninterrupted)
    assert json.loads((tmp_path / "state.json").read_text())["complete"]


def test_resume_refuses_another_run_and_a_directory_without_a_restart(tmp_path):
    with pytest.raises(DemInterrupted):
        run_dem(PAPER, "lammps", restart_dir=tmp_path, progress=_stop_at(1000), **KW)
    with pytest.raises(ParameterError, match="another run") as exc:
        run_dem(PAPER, "lammps", restart_dir=tmp_path, resume=True, **{**KW, "rate": 2e-7})
    assert exc.value.name == "resume"
    for empty in (tmp_path / "missing", tmp_path / "empty"):  # nothing to resume: refused, not started afresh
        if empty.name == "empty":
            empty.mkdir()
        with pytest.raises(ParameterError, match="nothing to resume") as exc:
            run_dem(PAPER, "lammps", restart_dir=empty, resume=True, gamma_start=0.1, gamma_end=0.1 + 2e-5, rate=1e-6)
        assert exc.value.name == "resume" and not (empty / "state.json").exists()
    assert not (tmp_path / "missing").exists()


@pytest.mark.slow
def test_two_rank_interrupt_and_resume_is_bitwise(tmp_path):
    full = run_dem(PAPER, "lammps", np=2, **KW)
    with pytest.raises(DemInterrupted) as exc:
        run_dem(PAPER, "lammps", np=2, restart_dir=tmp_path, progress=_stop_at(8_000), **KW)
    assert exc.value.result.ranks == 2 and not exc.value.result.complete
    res = run_dem(PAPER, "lammps", np=2, restart_dir=tmp_path, resume=True, **KW)
    assert res.meta["resumed_from_step"] == int(exc.value.result.step[-1])
    _identical(res, full)


def test_aqs_interrupt_returns_the_partial_curve(tmp_path):
    out = tmp_path / "aqs.csv"
    with pytest.raises(DemInterrupted) as exc:
        run_dem(PAPER, gamma_start=0.1, gamma_end=0.11, out=out, progress=_stop_at(3))
    r = exc.value.result
    assert not r.complete and exc.value.restart_dir is None and r.gamma[-1] == pytest.approx(0.103)
    assert read_curve(out)["gamma"].size == r.gamma.size
