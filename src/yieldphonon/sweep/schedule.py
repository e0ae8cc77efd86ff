"""The points of a sweep on dask.distributed: the cluster, adaptive batches of points, results as they finish.

How it works
------------
Every task is :func:`~yieldphonon.sweep.points.evaluate_batch` on a few points (the base
model's spec and each point's changes in, small dicts out; ``pure=False``, unique keys). The
first tasks hold one point each; from the measured seconds per point the batch grows so
that a task takes about :data:`TARGET_TASK_SECONDS` (a point of ~10 ms then rides with ~50
others, and the scheduler's ~ms per task stops mattering), never so large that the tail of
the sweep leaves workers idle. About two tasks per worker thread are in flight; a new one is
submitted as each finishes (``distributed.as_completed``). A worker that dies takes its
tasks to the others (the scheduler reschedules them; after ``distributed.scheduler.
allowed-failures`` deaths a task is given up as KilledWorker, its points recorded with that
error but not marked done, so a rerun retries them). Results are flushed to the store at
most every :data:`FLUSH_SECONDS`, and on any exit (a Ctrl-C included).
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import time
import uuid

from yieldphonon.errors import ParameterError

__all__ = ["open_client", "run_points", "TARGET_TASK_SECONDS", "FLUSH_SECONDS", "MAX_BATCH"]

TARGET_TASK_SECONDS = 0.5
FLUSH_SECONDS = 1.0
MAX_BATCH = 256

log = logging.getLogger("yieldphonon")


def _import_distributed(name="client"):
    try:
        import distributed
    except ImportError:
        raise ParameterError(name, "sweeps need dask.distributed: pip install 'yieldphonon[sweep]'") from None
    return distributed


@contextlib.contextmanager
def open_client(client=None, scheduler=None, workers=None):
    """Yield a ``distributed.Client``: ``client`` as given, one connected to ``scheduler`` (an address or a
    scheduler file), or a LocalCluster of ``workers`` single-threaded worker processes (default: one per core).

    Only what is opened here is closed here (a given client and a remote cluster stay up).
    """
    if client is not None:
        if scheduler is not None:
            raise ParameterError("scheduler", "give a client or a scheduler address, not both")
        yield client
        return
    distributed = _import_distributed("scheduler" if scheduler else "client")
    if scheduler is not None:
        if not isinstance(scheduler, str) or not scheduler.strip() or len(scheduler) > 1000:
            raise ParameterError("scheduler", f"must be a scheduler address such as tcp://HOST:8786 or a scheduler "
                                              f"file, got {scheduler!r:.80}")
        kw = {"scheduler_file": scheduler} if scheduler.endswith(".json") else {"address": scheduler}
        try:
            c = distributed.Client(timeout="20s", **kw)
        except (OSError, TimeoutError, ValueError) as exc:
            raise ParameterError("scheduler", f"cannot connect to {scheduler!r}: {exc}") from None
        try:
            yield c
        finally:
            c.close()
        return
    n = (os.cpu_count() or 1) if workers is None else workers
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 4 * (os.cpu_count() or 1):
        raise ParameterError("workers", f"must be an integer in [1, {4 * (os.cpu_count() or 1)}] (4 x the cores), "
                                        f"got {workers!r:.80}")
    cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                                       silence_logs=logging.ERROR)
    try:
        c = distributed.Client(cluster)
        try:
            yield c
        finally:
            c.close()
    finally:
        cluster.close()


def _threads(client):
    try:
        return max(1, sum(client.nthreads().values()))
    except Exception:  # a scheduler that is restarting: keep going with one
        return 1


class _Batcher:
    """Batch sizes from the running median of the seconds per point."""

    def __init__(self):
        self.samples = []

    def add(self, seconds):
        self.samples.append(seconds)
        del self.samples[:-200]

    def size(self, remaining, threads):
        if len(self.samples) < min(2 * threads, 4):
            return 1
        per = sorted(self.samples)[len(self.samples) // 2]
        want = max(1, int(TARGET_TASK_SECONDS / max(per, 1e-6)))
        fair = max(1, math.ceil(remaining / (2 * threads)))
        return max(1, min(want, fair, MAX_BATCH))


def run_serial(results, spec, quantity, options, progress=None):
    """Compute every point not done in this process, one after another (``workers=0``: no dask at all).

    For small sweeps (a quick scene, a test), where starting a cluster costs more than the points; the same
    store, resume and flushing as :func:`run_points`. Returns the number of points computed.
    """
    from yieldphonon.sweep.points import evaluate_batch

    grid = results.grid
    computed, last_flush = 0, time.monotonic()
    try:
        for flat in results.todo():
            for i, values in evaluate_batch(spec, quantity, options, results.n_xyz, [(flat, grid.changes(flat))]):
                results.record(i, values)
            computed += 1
            if time.monotonic() - last_flush >= FLUSH_SECONDS:
                results.flush()
                last_flush = time.monotonic()
            if progress is not None:
                progress(results.n_done, grid.size)
    finally:
        results.flush()
    return computed


def run_points(client, results, spec, quantity, options, progress=None):
    """Compute every point of ``results`` not done (:class:`~yieldphonon.sweep.store.Results`), recording as they
    finish; ``progress(done, total)`` is called after each task. Returns the number of points computed.

    Any exception out of here (a KeyboardInterrupt included) leaves the store flushed and the tasks cancelled.
    """
    distributed = _import_distributed()
    from yieldphonon.sweep.points import error_text, evaluate_batch

    grid = results.grid
    todo = results.todo()
    pending = list(reversed(todo))  # pop() from the end: C order
    total = grid.size
    batcher = _Batcher()
    tag = uuid.uuid4().hex[:12]
    inflight = {}
    ac = distributed.as_completed()
    threads = _threads(client)
    counter = [0]
    computed = 0
    last_flush = time.monotonic()
    last_threads = last_flush

    def submit():
        size = batcher.size(len(pending), threads)
        batch = [pending.pop() for _ in range(min(size, len(pending)))]
        counter[0] += 1
        fut = client.submit(evaluate_batch, spec, quantity, options, results.n_xyz,
                            [(i, grid.changes(i)) for i in batch], key=f"yieldphonon-sweep-{tag}-{counter[0]}",
                            pure=False)
        inflight[fut] = batch
        ac.add(fut)

    try:
        while pending and len(inflight) < 2 * threads:
            submit()
        for fut in ac:
            batch = inflight.pop(fut)
            if fut.status == "finished":
                for flat, values in fut.result():
                    results.record(flat, values)
                    batcher.add(values.get("seconds", 0.0))
                    computed += 1
            else:  # the task itself failed (a killed worker, a lost connection): not the points' fault
                exc = fut.exception() if fut.status == "error" else None
                text = error_text(exc) if exc is not None else f"task {fut.status}"
                for flat in batch:
                    results.record(flat, {"error": text}, done=False)
                log.warning("sweep: a task of %d points failed (%s); a rerun retries them", len(batch), text)
            fut.release()
            now = time.monotonic()
            if now - last_threads > 5.0:
                threads, last_threads = _threads(client), now
            while pending and len(inflight) < 2 * threads:
                submit()
            if now - last_flush >= FLUSH_SECONDS:
                results.flush()
                last_flush = now
            if progress is not None:
                progress(results.n_done, total)
    finally:
        if inflight:
            with contextlib.suppress(Exception):
                client.cancel(list(inflight))
        results.flush()
    return computed
