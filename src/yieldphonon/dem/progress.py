"""Progress, time left and clean interruption of DEM runs.

:class:`Monitor` is the one place the engines report progress to: a tqdm bar
on stderr (``progress=True``; the optional dependency ``tqdm``), a callable
``progress(info)`` or nothing. While it is active, SIGINT (Ctrl-C) does not
raise in the middle of a chunk: it sets :attr:`Monitor.stop`, and the engine
stops at the next chunk boundary, writes what it has and raises
:class:`~yieldphonon.dem.result.DemInterrupted`. A KeyboardInterrupt raised by
the callable (how the tests interrupt a run) has the same effect.

The ``info`` dict passed to a callable has the keys ``engine``, ``done`` and
``total`` (MD steps or strain steps), ``gamma``, ``sigma_xy``, ``elapsed``
and ``eta`` (seconds left, from the rate since the monitor started; None
until the first chunk).
"""

from __future__ import annotations

import signal
import sys
import threading
import time

__all__ = ["Monitor"]


class Monitor:
    """Report progress and catch SIGINT between chunks.

    Parameters
    ----------
    progress : None, bool or callable
        None/False: silent; True: tqdm on stderr; ``"tty"``: tqdm only where stderr is a terminal
        (the command line: no bar frames in a log file); callable: ``progress(info)``.
    total : int
        Work units of the whole run.
    done : int
        Units already done (a resumed run).
    engine : str
    unit : str
        tqdm unit label.
    """

    def __init__(self, progress, total, done=0, engine="dem", unit="step"):
        self.total = int(total)
        self.start_done = int(done)
        self.done = int(done)
        self.engine = engine
        self.stop = False
        self._cb = progress if callable(progress) else None
        self._bar = None
        tty = isinstance(progress, str) and progress == "tty"
        if progress is True or tty:
            try:
                from tqdm import tqdm
            except ImportError:
                from yieldphonon.errors import ParameterError

                raise ParameterError("progress", "progress=True needs tqdm (pip install tqdm); pass a callable "
                                                 "or None") from None

            self._bar = tqdm(total=self.total, initial=self.done, desc=engine, unit=unit, unit_scale=True,
                             leave=False, file=sys.stderr, dynamic_ncols=True, disable=None if tty else False)
        self._t0 = time.perf_counter()
        self._old = None

    # ------------------------------------------------------------ context
    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            try:
                self._old = signal.signal(signal.SIGINT, self._on_sigint)
            except ValueError:  # not in the main interpreter thread
                self._old = None
        return self

    def __exit__(self, *exc):
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
            self._old = None
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        return False

    def _on_sigint(self, signum, frame):
        if self.stop:  # a second Ctrl-C: give up at once
            raise KeyboardInterrupt
        self.stop = True

    # ------------------------------------------------------------ reporting
    def resume(self, done):
        """A resumed run starts at ``done``: the rate (and the time left) count from here."""
        self.start_done = self.done = int(done)
        self._t0 = time.perf_counter()
        if self._bar is not None:
            self._bar.reset(total=self.total)
            self._bar.update(self.done)

    def eta(self):
        """Seconds left at the rate since the monitor started (None before any progress)."""
        rate = (self.done - self.start_done) / max(time.perf_counter() - self._t0, 1e-9)
        if self.done <= self.start_done or rate <= 0:
            return None
        return max(self.total - self.done, 0) / rate

    def update(self, done, gamma=None, sigma_xy=None):
        """Record progress ``done`` (absolute units) and report it."""
        step = int(done) - self.done
        self.done = int(done)
        if self._bar is not None and step:
            self._bar.update(step)
            if gamma is not None:
                self._bar.set_postfix(gamma=f"{gamma:.6g}", refresh=False)
        if self._cb is not None:
            info = {"engine": self.engine, "done": self.done, "total": self.total, "gamma": gamma,
                    "sigma_xy": sigma_xy, "elapsed": time.perf_counter() - self._t0, "eta": self.eta()}
            try:
                self._cb(info)
            except KeyboardInterrupt:
                self.stop = True
