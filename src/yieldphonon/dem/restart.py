r"""Restart directories of LAMMPS runs (:mod:`.md`): one run per directory, a set written and checked as a whole.

A restart *set* is four files written together at one MD step by
:class:`RestartWriter`: ``restart-STEP.lmp`` (LAMMPS ``write_restart``),
``snapshot-STEP.npz`` (x, v, omega, image by atom ID), ``curve-STEP.csv``
(the samples so far) and ``state.json``, which names the other three and
records, when they are written, their sha256 and sizes, the step, the sample
count, whether the run is complete, the job key (the hash of the job's
physics), and a digest of itself. Nothing in a restart directory is trusted:

* :func:`claim` gives one run the directory for its whole duration (an
  exclusive ``flock`` on ``DIR/.lock``, released by the kernel if the process
  dies), so two runs, e.g. two identical ones sharing the default directory
  in the cache, never write into one directory; a run that does not resume
  refuses a directory that holds a restart (its own or another run's)
  instead of replacing it, and ``resume`` refuses a directory without one.
* :func:`verify` checks a set before anything is run: ``state.json``'s types,
  names and digest (an edited ``"complete": true`` fails here), the job key,
  each file's size and sha256 (a truncated, perturbed or swapped file fails
  here), and the parts against each other, independently of the hashes: the
  curve's sample count, sample steps (0, e, 2e, ... capped at the total, e the
  sampling interval) and strains against the state and the job; whether the
  run is complete, recomputed from the curve (the end of the strain window, or
  ``stop_after_drop`` past the first drop); the snapshot's shapes, types and
  finiteness, and its pair energy and contact count in the box of the last
  sample against the curve's last row. :func:`yieldphonon.dem.md.drive`
  compares the LAMMPS restart's step, atom count and positions with the
  snapshot after reading it.
* A writer only ever removes files it wrote itself (the previous set of the
  same run), never other files in the directory.

Every refusal is a one-line :class:`~yieldphonon.errors.ParameterError` named
``resume`` (a damaged set, nothing to resume) or ``restart_dir`` (a directory
in use or holding another restart), raised before LAMMPS is started.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import stat

import numpy as np

from yieldphonon._io import atomic_output, atomic_write, shown
from yieldphonon.errors import ParameterError

__all__ = ["claim", "verify", "refused", "RestartWriter", "Claim", "FORMAT", "STATE", "LOCK", "set_names",
           "state_digest", "sha256_file", "first_done"]

FORMAT = 2
"""Version of ``state.json`` (1: before hashes; refused)."""
STATE = "state.json"
LOCK = ".lock"
MAX_STATE_BYTES = 1 << 20
_KINDS = ("restart", "snapshot", "curve")
_HOW = ("remove the directory to start again, or choose another restart directory (restart_dir, --restart-dir)")


def set_names(step: int) -> dict:
    """The file names of the set at ``step``: ``restart``, ``snapshot``, ``curve``."""
    return {"restart": f"restart-{step}.lmp", "snapshot": f"snapshot-{step}.npz", "curve": f"curve-{step}.csv"}


def sha256_file(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def state_digest(state: dict) -> str:
    """sha256 of ``state`` without its ``digest`` (canonical JSON: sorted keys, no spaces)."""
    body = {k: v for k, v in state.items() if k != "digest"}
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False).encode()).hexdigest()


class Damaged(Exception):
    """A part of a restart set that does not check (internal; becomes a ParameterError ``resume``)."""


def refused(rdir, what) -> ParameterError:
    """The one-line refusal of a damaged set in ``rdir`` (named ``resume``)."""
    return ParameterError("resume", f"the restart in {shown(rdir)} is damaged ({what}); nothing was run: {_HOW}")


# --------------------------------------------------------------------------- claim
class Claim:
    """This process's exclusive hold on a restart directory (``flock`` on ``DIR/.lock``); release when done."""

    def __init__(self, path, fd):
        self.path, self._fd = path, fd

    def release(self):
        if self._fd is not None:
            with contextlib.suppress(OSError):
                os.close(self._fd)  # closing the descriptor releases the flock
            self._fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()
        return False


def _lock(path):
    """Open and flock ``path/.lock`` (ParameterError ``restart_dir`` if another process holds it)."""
    lock = os.path.join(path, LOCK)
    try:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0), 0o644)
    except OSError as exc:
        raise ParameterError("restart_dir", f"cannot create {shown(lock)}: {exc.strerror or exc}") from None
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: no locking, the other checks still apply
        return fd
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        try:
            holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip() or "?"
        except OSError:
            holder = "?"
        os.close(fd)
        raise ParameterError("restart_dir", f"{shown(path)} is in use by another running job (pid {holder}): wait "
                                            "for it to finish, or choose another restart directory (restart_dir, "
                                            "--restart-dir)") from None
    with contextlib.suppress(OSError):
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
    return fd


def _describe(path):
    """A short description of the restart in ``path`` (for a refusal), from whatever part of state.json reads."""
    try:
        with open(os.path.join(path, STATE), "rb") as fh:
            st = json.loads(fh.read(MAX_STATE_BYTES).decode())
        return st if isinstance(st, dict) else {}
    except (OSError, ValueError):
        return {}


def claim(restart_dir, job, resume, model=None, default=False):
    """Take ``restart_dir`` for the run of ``job`` and return ``(Claim, state)`` (state: the verified set, or None).

    Parameters
    ----------
    restart_dir : path
    job : dict
        :func:`yieldphonon.dem.md.make_job`.
    resume : bool
        Continue from the set in the directory (which must hold one, of this job, undamaged).
    model : Model, optional
        For the snapshot's energy check (:func:`verify`); rebuilt from the job if None.
    default : bool
        The directory is the run's default one in the cache (only changes the messages).

    Raises
    ------
    ParameterError
        ``resume``: nothing to resume, or a damaged set (:func:`verify`); ``restart_dir``: the directory cannot be
        created, is in use by another running job, or holds a restart and ``resume`` is False.
    """
    from yieldphonon.dem.job import job_key

    from yieldphonon.dem.lammps import quoted

    path = os.path.abspath(os.fspath(restart_dir))
    quoted(path)  # LAMMPS must be able to take it: refused now, not after the work
    what = f"the default restart directory of this run, {shown(path)}," if default else shown(path)
    if resume and not os.path.lexists(os.path.join(path, STATE)):
        there = "does not exist" if not os.path.lexists(path) else "holds no restart (no state.json)"
        raise ParameterError("resume", f"{what} {there}: nothing to resume; run without resume (--resume) to start "
                                       "the run")
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as exc:
        raise ParameterError("restart_dir", f"cannot create {shown(path)}: {exc.strerror or exc}") from None
    if not os.path.isdir(path):
        raise ParameterError("restart_dir", f"{shown(path)} is not a directory")
    fd = _lock(path)
    held = Claim(path, fd)
    try:
        if not resume:
            if os.path.lexists(os.path.join(path, STATE)):
                st = _describe(path)
                mine = st.get("job_key") == job_key(job)
                at = (f" at step {st['step']} of {st['total_steps']}" if isinstance(st.get("step"), int)
                      and isinstance(st.get("total_steps"), int) else "")
                whose = ("this run's restart" + (" (complete)" if st.get("complete") is True else at) if mine
                         else "the restart of another run" + at)
                raise ParameterError("restart_dir", f"{what} holds {whose}, which a new run would replace: pass "
                                                    "resume (--resume) to continue it, or choose another restart "
                                                    "directory (restart_dir, --restart-dir)")
            return held, None
        return held, verify(path, job, model=model)
    except BaseException:
        held.release()
        raise


# --------------------------------------------------------------------------- verify
def _is_int(x, lo=0):
    return isinstance(x, int) and not isinstance(x, bool) and x >= lo


def _regular(path, what):
    try:
        st = os.lstat(path)
    except OSError as exc:
        raise Damaged(f"{what} {os.path.basename(path)} is missing ({exc.strerror or exc})") from None
    if not stat.S_ISREG(st.st_mode):
        raise Damaged(f"{what} {os.path.basename(path)} is not a regular file")
    return st.st_size


def _read_state(path):
    size = _regular(path, "the state file")
    if size > MAX_STATE_BYTES:
        raise Damaged(f"{STATE} is {size} bytes (at most {MAX_STATE_BYTES})")
    try:
        with open(path, "rb") as fh:
            state = json.loads(fh.read().decode("utf-8"), parse_constant=_no_constant)
    except (OSError, ValueError) as exc:  # UnicodeDecodeError and JSONDecodeError are ValueErrors
        raise Damaged(f"{STATE} is not valid JSON ({type(exc).__name__})") from None
    if not isinstance(state, dict):
        raise Damaged(f"{STATE} is not a JSON object")
    fmt = state.get("format")
    if fmt != FORMAT:
        raise Damaged(f"{STATE} has format {fmt!r}: another version of yieldphonon wrote it, this one reads format "
                      f"{FORMAT} (sets with hashes)")
    return state


def _no_constant(x):
    raise ValueError(f"non-JSON constant {x}")


def _check_types(state):
    """Types and names of every field (before anything is read from the files they name)."""
    need = {"job_key": str, "digest": str, "step": int, "total_steps": int, "samples": int, "ranks": int,
            "complete": bool, "seconds": (int, float), "files": dict}
    for k, t in need.items():
        v = state.get(k)
        if not isinstance(v, t) or (t is int and isinstance(v, bool)) or (k == "seconds" and isinstance(v, bool)):
            raise Damaged(f"{STATE}: {k!r} is {v!r}, expected {t.__name__ if isinstance(t, type) else 'a number'}")
    if not (_is_int(state["step"]) and _is_int(state["total_steps"], 1) and _is_int(state["samples"], 1)
            and _is_int(state["ranks"], 1)):
        raise Damaged(f"{STATE}: step, total_steps, samples and ranks must be non-negative integers")
    if not (math.isfinite(state["seconds"]) and state["seconds"] >= 0):
        raise Damaged(f"{STATE}: seconds is {state['seconds']!r}")
    names = set_names(state["step"])
    files = state["files"]
    if set(files) != set(_KINDS):
        raise Damaged(f"{STATE}: files must name {', '.join(_KINDS)}")
    for kind in _KINDS:
        f = files[kind]
        if not (isinstance(f, dict) and f.get("name") == names[kind] and isinstance(f.get("sha256"), str)
                and len(f["sha256"]) == 64 and _is_int(f.get("bytes"))):
            raise Damaged(f"{STATE}: the {kind} entry is {f!r}, expected name {names[kind]!r}, a sha256 and bytes")


def first_done(curve, job, total):
    """Index of the first sample at which :func:`~yieldphonon.dem.md.drive` ends the run (None: not done yet).

    The run ends after the chunk that reaches ``total`` steps, or (``stop_after_drop``) the first sample at least
    that much strain past the first drop (the last sample before a fall of more than ``DROP_REL`` of the running
    max |sigma_xy|, exactly as :func:`drive` detects it while running).
    """
    from yieldphonon.dem.result import DROP_REL

    from yieldphonon.dem.job import model_sense

    sense = model_sense(job)
    step = np.asarray(curve["step"])
    g = np.asarray(curve["gamma"], dtype=float)
    s = sense * np.asarray(curve["sigma_xy"], dtype=float)
    n = s.size
    cands = [int(i) for i in np.flatnonzero(step >= total)[:1]]
    sad = job.get("stop_after_drop")
    if sad is not None and n > 1:
        hits = np.flatnonzero(np.diff(s) < -DROP_REL * np.maximum.accumulate(np.abs(s))[1:])
        if hits.size:
            i0 = int(hits[0])
            past = np.flatnonzero(sense * (g[i0 + 1:] - g[i0]) >= sad)
            if past.size:
                cands.append(i0 + 1 + int(past[0]))
    cands = [i for i in cands if i > 0]  # the run checks after every chunk, never at the first sample
    return min(cands) if cands else None


def _check_curve(rdir, state, job, total):
    from yieldphonon.dem.result import CSV_COLUMNS, read_curve

    from yieldphonon.dem.job import model_sense

    name = state["files"]["curve"]["name"]
    try:
        curve = read_curve(os.path.join(rdir, name))
    except (OSError, ValueError) as exc:
        raise Damaged(f"{name} is not a DEM curve ({exc})") from None
    n = curve["gamma"].size
    if n != state["samples"]:
        raise Damaged(f"{name} has {n} samples, {STATE} says {state['samples']}")
    if not all(np.all(np.isfinite(curve[k])) for k in CSV_COLUMNS):
        raise Damaged(f"{name} has non-finite values")
    every = int(job["sample_every"])
    expect = np.minimum(np.arange(n, dtype=np.int64) * every, total)
    if not np.array_equal(curve["step"], expect):
        raise Damaged(f"{name}: the sample steps are not 0, {every}, {2 * every}, ... (a cut or edited curve)")
    if int(curve["step"][-1]) != state["step"]:
        raise Damaged(f"{name} ends at step {int(curve['step'][-1])}, {STATE} says {state['step']}")
    # each sample's strain is the box tilt of the step before it (see md): g0 + sense rate dt (step - 1)
    sense = model_sense(job)
    rdt = job["rate"] * job["dt"]
    g_exp = job["gamma_start"] + sense * rdt * np.maximum(expect - 1, 0)
    tol = 1e-9 * (abs(job["gamma_end"] - job["gamma_start"]) + abs(job["gamma_start"]) + rdt)
    if np.max(np.abs(curve["gamma"] - g_exp)) > tol:
        raise Damaged(f"{name}: the strains do not follow the steps at this rate")
    done = first_done(curve, job, total)
    if state["complete"] != (done == n - 1) or (done is not None and done < n - 1):
        raise Damaged(f"{STATE} says complete = {state['complete']}, the curve says "
                      f"{'complete' if done == n - 1 else 'not complete' if done is None else 'it ended earlier'}")
    return curve


def _check_snapshot(rdir, state, curve, cell, model):
    from yieldphonon.dem.pairs import PairSystem

    name = state["files"]["snapshot"]["name"]
    n = cell.particles
    try:
        with np.load(os.path.join(rdir, name), allow_pickle=False) as z:
            if set(z.files) != {"x", "v", "omega", "image"}:
                raise Damaged(f"{name} holds {sorted(z.files)}, expected x, v, omega, image")
            snap = {k: z[k] for k in z.files}
    except Damaged:
        raise
    except Exception as exc:  # noqa: BLE001 - any malformed archive (allow_pickle=False: data only)
        raise Damaged(f"{name} is not a readable snapshot ({type(exc).__name__})") from None
    for k, dt in (("x", np.float64), ("v", np.float64), ("omega", np.float64), ("image", np.int32)):
        a = snap[k]
        if a.shape != (n, 3) or a.dtype != dt:
            raise Damaged(f"{name}: {k} has shape {a.shape} and type {a.dtype}, expected ({n}, 3) {np.dtype(dt)}")
        if k != "image" and not np.all(np.isfinite(a)):
            raise Damaged(f"{name}: {k} is not finite")
    g = float(curve["gamma"][-1])
    ps = PairSystem(model, cell.box(g))
    p = snap["x"][:, :cell.dim]
    e, c = ps.energy(p), ps.contacts(p)
    e0, c0 = float(curve["energy"][-1]), int(curve["contacts"][-1])
    if c != c0 or abs(e - e0) > 1e-12 * max(abs(e0), 1e-300) + 1e-300:
        raise Damaged(f"{name}: its positions give energy {e!r} and {c} contacts in the box of the last sample, "
                      f"the curve says {e0!r} and {c0}")
    return snap


def verify(rdir, job, model=None):
    """Check the restart set in ``rdir`` for ``job`` as a whole (module docstring); return its state.

    Raises
    ------
    ParameterError
        Named ``resume``: another run's set, or any part missing, damaged, edited or inconsistent.
    """
    from yieldphonon.dem.boxes import build_cell

    from yieldphonon.dem.job import job_key, md_steps, model_from_spec

    rdir = os.fspath(rdir)
    try:
        state = _read_state(os.path.join(rdir, STATE))
        _check_types(state)
        if state_digest(state) != state["digest"]:
            raise Damaged(f"{STATE} was edited after it was written (its digest does not match)")
    except Damaged as exc:
        raise refused(rdir, exc) from None
    if state["job_key"] != job_key(job):
        raise ParameterError("resume", f"{shown(rdir)} holds another run's restart (different model, box, strains, "
                                       f"rate or seed): {_HOW}")
    try:
        total = md_steps(job["gamma_start"], job["gamma_end"], job["rate"], job["dt"])
        if state["total_steps"] != total or state["step"] > total:
            raise Damaged(f"{STATE}: step {state['step']} of {state['total_steps']}, this run has {total} steps")
        for kind in _KINDS:
            f = state["files"][kind]
            path = os.path.join(rdir, f["name"])
            size = _regular(path, f"the {kind} file")
            if size != f["bytes"]:
                raise Damaged(f"{f['name']} has {size} bytes, {f['bytes']} were written")
            if sha256_file(path) != f["sha256"]:
                raise Damaged(f"{f['name']} differs from what was written (sha256)")
        model = model_from_spec(job["model"]) if model is None else model
        cell = build_cell(model, job["basis"])
        curve = _check_curve(rdir, state, job, total)
        _check_snapshot(rdir, state, curve, cell, model)
    except Damaged as exc:
        raise refused(rdir, exc) from None
    return state


# --------------------------------------------------------------------------- write
class RestartWriter:
    """Writes the sets of one run into its (claimed) directory, removing only its own previous set (rank 0).

    Parameters
    ----------
    rdir : str
    job : dict
    previous : dict, optional
        The verified state this run resumed from (its files become this run's).
    """

    def __init__(self, rdir, job, previous=None):
        self.rdir, self.job = rdir, job
        self.owned = {f["name"] for f in previous["files"].values()} if previous else set()
        self.error = None

    def ready(self) -> bool:
        """True if a set can be written now (a file can be created in the directory); records why not."""
        if self.error is not None:
            return False
        try:  # not re-created if it vanished: the claim (the lock) went with it
            if not os.path.isdir(self.rdir):
                raise FileNotFoundError(2, "the directory is gone")
            with atomic_output(os.path.join(self.rdir, ".probe")) as tmp:
                del tmp
            os.unlink(os.path.join(self.rdir, ".probe"))
            return True
        except OSError as exc:
            self.error = f"cannot write in {shown(self.rdir)} ({exc.strerror or exc}); no further restarts are written"
            return False

    def commit(self, step, total, snap, curve, ranks, seconds, complete) -> bool:
        """Finish the set at ``step`` (LAMMPS wrote ``restart-STEP.lmp.new``): files, hashes, state, cleanup.

        Returns False (and keeps the reason in :attr:`error`) if a write failed; the run goes on without restarts.
        """
        from yieldphonon.dem.result import write_curve

        from yieldphonon.dem.job import job_key, physics

        names = set_names(step)
        try:
            os.replace(os.path.join(self.rdir, names["restart"] + ".new"), os.path.join(self.rdir, names["restart"]))
            with atomic_output(os.path.join(self.rdir, names["snapshot"])) as tmp, open(tmp, "wb") as fh:
                np.savez(fh, **snap)
            write_curve(os.path.join(self.rdir, names["curve"]), curve)
            files = {}
            for kind, f in names.items():
                p = os.path.join(self.rdir, f)
                files[kind] = {"name": f, "sha256": sha256_file(p), "bytes": os.path.getsize(p)}
            st = {"format": FORMAT, "job_key": job_key(self.job), "step": int(step), "total_steps": int(total),
                  "samples": len(curve["gamma"]), "ranks": int(ranks), "seconds": float(seconds),
                  "complete": bool(complete), "files": files, "job": physics(self.job)}
            st["digest"] = state_digest(st)
            atomic_write(os.path.join(self.rdir, STATE), json.dumps(st, indent=1, allow_nan=False) + "\n")
        except OSError as exc:
            self.error = (f"writing the restart at step {step} in {shown(self.rdir)} failed "
                          f"({exc.strerror or exc}); no further restarts are written")
            return False
        keep = set(names.values())
        for f in self.owned - keep:
            with contextlib.suppress(OSError):
                os.unlink(os.path.join(self.rdir, f))
        self.owned = keep
        return True
