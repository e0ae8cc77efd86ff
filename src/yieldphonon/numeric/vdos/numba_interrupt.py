"""A Ctrl-C during numba's compilation or a compiled call is never swallowed (issue 17, item 13).

LLVM runs in C, so a SIGINT stays pending until Python code runs again, and that may be inside
llvmlite's ctypes callback ``_raw_object_cache_notify``: ctypes prints the KeyboardInterrupt and
drops it, and compilation (tens of seconds on a fresh cache) goes on. :func:`interruptible` records
the signal, and any KeyboardInterrupt ctypes drops (through ``sys.unraisablehook``, so nothing is
printed), and raises it at the next numba compiler event or when the block ends.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from typing import TYPE_CHECKING

import numba.core.event

if TYPE_CHECKING:
    from collections.abc import Iterator

__all__ = ["interruptible"]


class _PendingInterrupt:
    """A SIGINT seen during numba work, re-raised until it reaches the caller (see the module docstring)."""

    def __init__(self):
        self.pending = False
        self.active = False

    def check(self) -> None:
        if self.pending:
            raise KeyboardInterrupt


_STATE = _PendingInterrupt()


class _Reraise(numba.core.event.Listener):
    """Raise a recorded SIGINT at the next numba compiler event (outside llvmlite's callbacks)."""

    def on_start(self, event) -> None:
        _STATE.check()

    def on_end(self, event) -> None:
        _STATE.check()


@contextlib.contextmanager
def interruptible() -> Iterator[None]:
    """Numba compiles and calls in which a Ctrl-C is never swallowed (module docstring, "Ctrl-C during ...").

    The SIGINT handler in force (Python's, the CLI's) is wrapped: the signal
    is recorded, then passed on; a handler that does not raise (a stop
    request) is left to decide. Nested use, and use outside the main thread
    (where no signal arrives), are no-ops.
    """
    if _STATE.active or threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.getsignal(signal.SIGINT)
    if not callable(old):  # SIG_IGN / SIG_DFL / not set from Python: nothing raises, nothing to keep
        yield
        return

    def on_sigint(signum, frame) -> None:
        if old is signal.default_int_handler:
            _STATE.pending = True
        old(signum, frame)

    old_hook = sys.unraisablehook

    def unraisable(u) -> None:  # a KeyboardInterrupt dropped by ctypes: recorded (re-raised below), not printed
        if isinstance(u.exc_value, KeyboardInterrupt):
            _STATE.pending = True
        else:
            old_hook(u)

    signal.signal(signal.SIGINT, on_sigint)
    sys.unraisablehook = unraisable
    _STATE.active, _STATE.pending = True, False
    listener = _Reraise()
    try:
        with contextlib.ExitStack() as stack:
            for kind in ("numba:compile", "numba:run_pass", "numba:llvm_lock"):
                stack.enter_context(numba.core.event.install_listener(kind, listener))
            yield
            _STATE.check()  # swallowed inside a callback and no compiler event since: raise it here
    except KeyboardInterrupt:
        _STATE.pending = False
        raise
    finally:
        _STATE.active = False
        sys.unraisablehook = old_hook
        signal.signal(signal.SIGINT, old)
