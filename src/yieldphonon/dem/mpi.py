"""Running a LAMMPS job on P MPI ranks with the mpich wheel's ``mpiexec`` (no system MPI).

The ``lammps[mpi]`` wheel links the ``mpich`` wheel's ``libmpi.so.12``, and
that wheel ships Hydra's ``mpiexec`` in ``sys.prefix/bin``. Measured here
(mpich 5.0.2): a process that initialises MPI outside a launcher is a
singleton (one rank; the embedded default), ``mpiexec -n P`` starts P ranks
that find each other through ``PMI_*`` variables it sets (``PMI_RANK``,
``PMI_SIZE``, ``PMI_FD``), works from an empty environment, and
oversubscribes cores without complaint.

:func:`run_job` writes the job to a private directory, starts
``mpiexec -launcher fork -n P python -m yieldphonon.dem.worker DIR`` in a new
session (so a terminal Ctrl-C reaches only this process), with the
inherited ``PMI_*``/``HYDRA_*``/``MPIR_*`` variables of any enclosing MPI job
removed and ``OMP_NUM_THREADS=1``; it relays the worker's progress lines to
the :class:`~yieldphonon.dem.progress.Monitor` and turns a stop request
(SIGINT) into the file ``DIR/stop``, which the worker obeys at the next
chunk. A launcher that cannot start, a worker that dies, or an error inside
LAMMPS ends in a one-paragraph :class:`MpiError` with the exit code and the
end of stderr.
"""

from __future__ import annotations

import json
import os
import queue
import shutil
import subprocess
import sys
import tempfile
import threading

from yieldphonon.errors import ParameterError

__all__ = ["mpiexec_path", "run_job", "MpiError", "worker_env", "max_ranks"]

_DROP = ("PMI_", "PMIX_", "HYDRA_", "MPIR_", "MPI_LOCAL", "OMPI_", "I_MPI_")


def max_ranks() -> int:
    """The most MPI ranks a run may ask for: 4 x ``os.cpu_count()`` (oversubscription beyond that only thrashes)."""
    return 4 * (os.cpu_count() or 1)


class MpiError(RuntimeError):
    """The MPI launcher or a worker rank failed (exit code and the end of stderr in the message)."""


def mpiexec_path() -> str:
    """The mpich wheel's ``mpiexec`` (``sys.prefix/bin/mpiexec``).

    Raises
    ------
    ParameterError
        Named ``np``, if it is missing or not executable.
    """
    path = os.path.join(sys.prefix, "bin", "mpiexec")
    if os.path.isfile(path) and os.access(path, os.X_OK):
        return path
    raise ParameterError("np", f"np > 1 needs the mpich wheel's mpiexec in {os.path.dirname(path)} "
                               "(pip install 'yieldphonon[dem]'); use np=1 for one in-process rank")


def worker_env() -> dict:
    """The environment of the workers: no enclosing MPI job's variables, one OpenMP thread, this package importable."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(_DROP)}
    env["OMP_NUM_THREADS"] = "1"
    import yieldphonon

    root = os.path.dirname(os.path.dirname(os.path.abspath(yieldphonon.__file__)))
    env["PYTHONPATH"] = os.pathsep.join([root] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    return env


def _reader(stream, q):
    for line in stream:
        q.put(line)
    q.put(None)


def run_job(job, np, monitor=None, jobdir=None, start_timeout=120.0):
    """Run ``job`` (:func:`yieldphonon.dem.md.make_job`) on ``np`` ranks; return rank 0's output of :func:`drive`.

    Parameters
    ----------
    job : dict
    np : int
        Ranks, >= 1 (1 also goes through mpiexec here; :func:`run_dem` runs np=1 in-process).
    monitor : Monitor, optional
    jobdir : str, optional
        Directory for the job files (default: a fresh temporary directory, removed afterwards).
    start_timeout : float
        Seconds the ranks have to initialise MPI and announce themselves.

    Raises
    ------
    MpiError
        The launcher or a rank failed.
    ParameterError
        Raised inside the worker (re-raised here under its name).
    """
    exe = mpiexec_path()
    own = jobdir is None
    jobdir = tempfile.mkdtemp(prefix="yieldphonon-dem-") if own else os.fspath(jobdir)
    try:
        with open(os.path.join(jobdir, "job.json"), "w") as fh:
            json.dump({**job, "ranks": int(np)}, fh)
        cmd = [exe, "-launcher", "fork", "-n", str(int(np)), sys.executable, "-m", "yieldphonon.dem.worker", jobdir]
        errpath = os.path.join(jobdir, "stderr.txt")
        with open(errpath, "w") as err:
            try:
                proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=err, stdin=subprocess.DEVNULL, text=True,
                                        env=worker_env(), start_new_session=True)
            except OSError as exc:
                raise MpiError(f"cannot start {exe}: {exc}") from None
            q: queue.Queue = queue.Queue()
            t = threading.Thread(target=_reader, args=(proc.stdout, q), daemon=True)
            t.start()
            from yieldphonon.dem.worker import PREFIX

            try:
                other = _relay(proc, q, monitor, jobdir, PREFIX, start_timeout)
            except BaseException:
                _kill(proc)
                raise
            rc = proc.wait()
        return _collect(jobdir, rc, np, errpath, other)
    finally:
        if own:
            shutil.rmtree(jobdir, ignore_errors=True)


def _kill(proc):
    """End the launcher we started (its own session, so its process group) and its ranks."""
    import signal

    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(proc.pid, sig)
        except (ProcessLookupError, PermissionError):
            return
        try:
            proc.wait(timeout=5)
            return
        except subprocess.TimeoutExpired:
            continue


def _relay(proc, q, monitor, jobdir, prefix, start_timeout):
    """Relay progress lines to ``monitor`` until the worker's stdout closes; turn ``monitor.stop`` into DIR/stop.

    Returns the last 20 other stdout lines (e.g. mpiexec's "BAD TERMINATION" notice), for error messages.
    Raises MpiError if the ranks have not announced themselves within ``start_timeout`` seconds.
    """
    import collections
    import time

    other = collections.deque(maxlen=20)
    stop_sent = started = False
    t0 = time.monotonic()
    while True:
        if monitor is not None and monitor.stop and not stop_sent:
            open(os.path.join(jobdir, "stop"), "w").close()
            stop_sent = True
        try:
            line = q.get(timeout=0.2)
        except queue.Empty:
            if not started and time.monotonic() - t0 > start_timeout:
                with open(os.path.join(jobdir, "stderr.txt")) as fh:
                    tail = fh.read()[-2000:].strip()
                raise MpiError(f"mpiexec did not start the MPI ranks within {start_timeout:g} s; stderr ends with:\n"
                               f"{tail or '(empty)'}") from None
            continue
        if line is None:
            return list(other)
        if not line.startswith(prefix):
            other.append(line.rstrip("\n"))
        else:
            info = json.loads(line[len(prefix):])
            if "started" in info:
                started = True
            elif monitor is None:
                pass
            elif "resume" in info:
                monitor.resume(info["resume"])
            else:
                monitor.update(info["done"], gamma=info["gamma"], sigma_xy=info["sigma_xy"])


def _error_record(jobdir, np):
    """The lowest rank's error record in ``jobdir`` (rank 0's ``error.json`` first), or None."""
    from yieldphonon.dem.worker import error_file

    for rank in range(int(np)):
        path = os.path.join(jobdir, error_file(rank))
        if os.path.exists(path):
            with open(path) as fh:
                return json.load(fh)
    return None


def _collect(jobdir, rc, np, errpath, stdout_tail=()):
    """Rank 0's result, or the error a rank recorded, or an MpiError with the exit code and the ends of the output."""
    from yieldphonon.dem.worker import RESULT_FILE

    res = os.path.join(jobdir, RESULT_FILE)
    err = _error_record(jobdir, np)
    if err is not None:
        if err.get("type") in ("ParameterError", "NoYieldError") and err.get("name"):
            raise ParameterError(err["name"], err["message"].split(": ", 1)[-1])
        where = f" (rank {err['rank']})" if err.get("rank") else ""
        raise MpiError(f"the MPI worker (np={np}) failed{where}: {err['type']}: {err['message']}")
    if rc != 0 or not os.path.exists(res):
        with open(errpath) as fh:
            tail = fh.read()[-2000:].strip()
        out = "\n".join(stdout_tail).strip()
        raise MpiError(f"mpiexec -n {np} exited with code {rc} and no result; stderr ends with:\n{tail or '(empty)'}"
                       + (f"\nstdout ends with:\n{out}" if out else ""))
    with open(res) as fh:
        return json.load(fh)
