"""Command line: ``yieldphonon SUBCOMMAND ...`` (also ``python -m yieldphonon``).

Human-readable output by default, ``--json`` for machines. Bad input gives a
one-line message naming the flag as typed and exit code 2; a numerical method
that fails on valid input gives exit code 3; Ctrl-C stops within a second with
exit code 130 and leaves no partial output file (``dem`` keeps the curve so far
and its restart, and says where). Ctrl-C means SIGINT however it is delivered:
:func:`main` installs Python's KeyboardInterrupt handler for SIGINT at start-up
(and restores the caller's on return), so a run started from a shell that
ignores SIGINT in its children (a background job ``cmd &`` of a script, some
CI runners) still stops cleanly on ``kill -INT`` instead of only dying on
SIGTERM/SIGKILL, which would lose a DEM restart. Progress and notes go to
stderr through :mod:`logging` (``--verbose``, ``--quiet``). Each subcommand
lives in its own module and imports only what it needs (the numeric ones
never import SymPy).
"""

from __future__ import annotations

import importlib
import logging
import re
import signal
import sys
import threading

from yieldphonon.cli.args import Parser
from yieldphonon.errors import ConvergenceError, ParameterError, YieldphononError

SUBCOMMANDS = ("series", "yield", "crystal", "dispersion", "vdos", "dem", "sweep", "export", "reproduce", "report",
               "codegen")
_MODULE = {"yield": "yielding"}

DESCRIPTION = """Phonons of sheared athermal crystals near yielding.

subcommands:
  series      exact h-series at the continuum yield point (SymPy; the paper's crystal family)
  yield       yield strain of the continuum (with the soft direction) or of a periodic crystal
  crystal     stability report: stable at rest, long-wave / finite-k / Born criteria, near-yield laws
  dispersion  omega_-(k): map, angle, line (along the soft direction), collapse
  vdos        vibrational density of states of a periodic crystal
  dem         stress-strain run of a DEM engine (quasistatic, or LAMMPS on MPI ranks)
  sweep       a map of one quantity over model parameters on dask.distributed (zarr, resumable)
  export      the sheared crystal for another tool (phonopy_params.yaml with exact force constants)
  reproduce   the paper's figures (and the 3D fcc scenes) with report.md
  report      reports: `report precision` (error against run time)
  codegen     regenerate the generated kernels (--check: test they are current)

examples:
  yieldphonon yield --h 0.05 --json
  yieldphonon crystal --lattice fcc --h 0.05 --orientation 'x=[1-10],y=[111]'
  yieldphonon vdos --h 0.05 --dgamma 1e-8 --N 4000
  yieldphonon reproduce --quick
"""


def build_parser(only=None):
    """The argument parser (exposed for the docs and tests).

    ``only``: register just that subcommand (``main`` does, when the command line names one: the others'
    modules are not imported; ``yieldphonon -h`` and an unknown name still see them all).
    """
    from yieldphonon import __version__

    p = Parser(prog="yieldphonon", description=DESCRIPTION)
    p.add_argument("--version", action="version", version=f"yieldphonon {__version__}")
    p.add_argument("-v", "--verbose", action="store_true", help="more detail on stderr")
    p.add_argument("-q", "--quiet", action="store_true", help="only warnings and errors on stderr, no progress bars")
    sub = p.add_subparsers(dest="command", metavar="SUBCOMMAND", parser_class=Parser)
    sub.required = True
    for name in SUBCOMMANDS if only not in SUBCOMMANDS else (only,):
        importlib.import_module(f"yieldphonon.cli.{_MODULE.get(name, name)}").register(sub)
    return p


_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


def _guard_short_h(argv):
    """``-h 0.05`` would silently print help: refuse it (the overlap is ``--h`` or ``--overlap``)."""
    for i, a in enumerate(argv[:-1]):
        if a == "-h" and _NUMBER.match(argv[i + 1]):
            return f"-h is --help; the overlap is --h {argv[i + 1]} (or --overlap {argv[i + 1]})"
    return None


def _setup_logging(args):
    """Route the package's log to stderr for this command; returns the state to restore.

    ``main`` called from Python (a notebook, a test) must not leave the
    ``yieldphonon`` logger rewired: the caller's logging set-up is restored.
    """
    level = logging.DEBUG if args.verbose else logging.WARNING if args.quiet else logging.INFO
    log = logging.getLogger("yieldphonon")
    timing = logging.getLogger("yieldphonon.timing")  # how long each call took: with -v only
    saved = (log.handlers[:], log.level, log.propagate, timing.level)
    timing.setLevel(logging.INFO if args.verbose else logging.WARNING)
    h = logging.StreamHandler(sys.stderr)
    h.setFormatter(logging.Formatter("yieldphonon: %(message)s"))
    log.handlers[:] = [h]
    log.setLevel(level)
    log.propagate = False
    return saved


def _restore_logging(saved):
    if saved is not None:
        log = logging.getLogger("yieldphonon")
        log.handlers[:] = saved[0]
        log.setLevel(saved[1])
        log.propagate = saved[2]
        logging.getLogger("yieldphonon.timing").setLevel(saved[3])


def main(argv=None) -> int:
    """Entry point; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    bad = _guard_short_h(argv)
    if bad:
        print(f"yieldphonon: error: {bad}", file=sys.stderr)
        return 2
    cmd = "?"
    saved = None
    old_sigint = _own_sigint()
    try:  # a Ctrl-C during start-up (imports, parsing) is an interruption too, not a traceback
        parser = build_parser(next((a for a in argv if not a.startswith("-")), None))
        args = parser.parse_args(argv)
        saved = _setup_logging(args)
        cmd = args.command
        return int(args.func(args) or 0)
    except ParameterError as exc:
        print(f"yieldphonon {cmd}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except ConvergenceError as exc:
        print(f"yieldphonon {cmd}: error: {_one_line(exc)} (please report this with the command line)", file=sys.stderr)
        return 3
    except YieldphononError as exc:
        print(f"yieldphonon {cmd}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. piped into head
        return 0
    except KeyboardInterrupt:
        print(f"yieldphonon {cmd}: interrupted (no partial output written)", file=sys.stderr)
        return 130
    except MemoryError:
        print(f"yieldphonon {cmd}: error: out of memory (use a smaller size)", file=sys.stderr)
        return 2
    except SystemError as exc:  # numba's dispatcher wraps a Ctrl-C that lands inside it
        if _interrupted(exc):
            print(f"yieldphonon {cmd}: interrupted (no partial output written)", file=sys.stderr)
            return 130
        raise
    finally:
        _restore_logging(saved)
        if old_sigint is not _NOT_SET:
            signal.signal(signal.SIGINT, signal.SIG_DFL if old_sigint is None else old_sigint)


def _one_line(exc) -> str:
    """The message on one line: user text quoted back (a path, a flag value) may hold newlines or other controls."""
    text = str(exc)
    return text if text.isprintable() else "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _own_sigint():
    """Make SIGINT raise KeyboardInterrupt for this command, whatever the parent set (SIG_IGN in a background job).

    Returns the previous handler (to restore; None if it was not set from Python), or ``_NOT_SET`` when not in
    the main thread (signals cannot be set there).
    """
    if threading.current_thread() is not threading.main_thread():
        return _NOT_SET
    try:
        return signal.signal(signal.SIGINT, signal.default_int_handler)
    except (ValueError, OSError):  # pragma: no cover - no signals here (embedded interpreter)
        return _NOT_SET


_NOT_SET = object()


def _interrupted(exc):
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
