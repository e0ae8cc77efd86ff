"""Progress bars on stderr for work over a second (tqdm, optional), as a context manager yielding a callback."""

from __future__ import annotations

import contextlib
import sys


@contextlib.contextmanager
def bar(desc, quiet=False, total=1.0):
    """Yield ``progress(fraction)`` driving a tqdm bar shown after 1 s (or None when quiet or tqdm is absent)."""
    if quiet:
        yield None
        return
    try:
        from tqdm import tqdm
    except ImportError:
        yield None
        return
    b = tqdm(total=total, file=sys.stderr, delay=1.0, leave=False, desc=desc, disable=None,  # None: only on a tty
             bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}<{remaining}")

    last = [0.0]

    def update(frac):
        frac = min(float(frac), total)
        if frac > last[0]:
            b.update(frac - last[0])  # tqdm redraws at most every mininterval
            last[0] = frac

    try:
        yield update
    finally:
        b.close()
