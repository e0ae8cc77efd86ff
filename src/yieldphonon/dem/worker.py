"""The MPI worker: ``mpiexec -n P python -m yieldphonon.dem.worker JOBDIR`` (started by :mod:`.mpi`).

Every rank reads ``JOBDIR/job.json`` (plain JSON data, never code), checks
that MPI_COMM_WORLD has the ``ranks`` the launcher asked for (a foreign
``mpiexec`` would start singletons), and runs
:func:`yieldphonon.dem.md.drive` on it. Rank 0 announces ``YPDEM {"started": P}``, reports progress on
stdout as lines ``YPDEM {"done": ..., "gamma": ..., "sigma_xy": ...}``,
stops at the next chunk once ``JOBDIR/stop`` exists (the launcher's SIGINT
request) and finally writes ``JOBDIR/result.json`` (the curve as JSON
numbers, which round-trip doubles exactly) or ``JOBDIR/error.json``
atomically. A failing rank r > 0 writes ``JOBDIR/error.rank<r>.json`` before
it exits: when one rank exits non-zero, ``mpiexec`` kills the others, so
rank 0 may never get to write its own record (seen in CI on a loaded
machine). On success a rank r > 0 waits for rank 0's record before it
exits, for the same reason. The other ranks ignore SIGINT: the launcher decides.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import traceback

from yieldphonon._io import atomic_write

PREFIX = "YPDEM "
RESULT_FILE = "result.json"


def error_file(rank: int) -> str:
    """The name of rank ``rank``'s error record in JOBDIR: ``error.json`` for rank 0, ``error.rank<r>.json`` else."""
    return "error.json" if rank == 0 else f"error.rank{int(rank)}.json"


class _LineMonitor:
    """The :class:`~yieldphonon.dem.progress.Monitor` interface, reporting on stdout (rank 0)."""

    def __init__(self):
        self.stop = False
        signal.signal(signal.SIGINT, self._on_sigint)

    def _on_sigint(self, signum, frame):
        self.stop = True

    def resume(self, done):
        sys.stdout.write(PREFIX + json.dumps({"resume": int(done)}) + "\n")
        sys.stdout.flush()

    def update(self, done, gamma=None, sigma_xy=None):
        sys.stdout.write(PREFIX + json.dumps({"done": int(done), "gamma": gamma, "sigma_xy": sigma_xy}) + "\n")
        sys.stdout.flush()


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        sys.stderr.write("usage: python -m yieldphonon.dem.worker JOBDIR\n")
        return 2
    jobdir = argv[0]
    rank = 0
    try:
        with open(os.path.join(jobdir, "job.json")) as fh:
            job = json.load(fh)
        from yieldphonon.dem.lammps import new_instance

        lmp = new_instance()  # initialises MPI on MPI_COMM_WORLD
        size, rank = int(lmp.extract_setting("world_size")), int(lmp.extract_setting("world_rank"))
        lmp.close()
        if rank != 0:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        expected = int(job.get("ranks", size))
        if size != expected:
            # e.g. another MPI's mpiexec: every process is a singleton "rank 0 of 1"
            raise RuntimeError(f"this process sees {size} MPI rank(s), the launcher was asked for {expected}: the "
                               "mpiexec does not match the libmpi of the LAMMPS wheel")
        monitor = _LineMonitor() if rank == 0 else None
        if rank == 0:
            sys.stdout.write(PREFIX + json.dumps({"started": size}) + "\n")
            sys.stdout.flush()
        from yieldphonon.dem.md import drive

        out = drive(job, monitor=monitor, stop_file=os.path.join(jobdir, "stop"), workdir=jobdir)
        if rank == 0:  # a failing write (a full disk) is an error record like any other: the ranks wait for one
            atomic_write(os.path.join(jobdir, RESULT_FILE), json.dumps(out))
    except BaseException as exc:  # noqa: BLE001 - reported to the launcher
        err = {"type": type(exc).__name__, "message": str(exc), "traceback": traceback.format_exc(), "rank": rank}
        if hasattr(exc, "name"):
            err["name"] = exc.name
        atomic_write(os.path.join(jobdir, error_file(rank)), json.dumps(err))
        return 1
    return 0 if rank == 0 or _wait_for_rank_0(jobdir) else 1


def _wait_for_rank_0(jobdir, timeout=600.0, poll=0.05) -> bool:
    """Keep a rank r > 0 alive until rank 0 has written its result (or error) record.

    When any rank exits, even with code 0, mpiexec ends the others (no rank calls
    MPI_Finalize), so a rank that finished first would kill rank 0 before its
    write. Measured: with rank 0's write delayed by 3 s the launcher returned
    0 and no result. If rank 0 dies, mpiexec ends this rank too; ``timeout``
    only bounds a rank 0 that hangs.
    """
    import time

    names = [os.path.join(jobdir, n) for n in (RESULT_FILE, error_file(0))]
    t0 = time.monotonic()
    while not any(os.path.exists(n) for n in names):
        if time.monotonic() - t0 > timeout:
            sys.stderr.write(f"yieldphonon.dem.worker: rank 0 wrote no record within {timeout:g} s\n")
            return False
        time.sleep(poll)
    return True


if __name__ == "__main__":
    sys.exit(main())
