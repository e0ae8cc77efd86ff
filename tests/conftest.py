"""Shared pytest fixtures.

``tests/`` is put on ``sys.path`` so the slow references import as
``from reference import kspace, realspace`` under any pytest import mode.
"""

import pathlib
import sys

import numpy as np
import pytest

_TESTS = str(pathlib.Path(__file__).resolve().parent)
if _TESTS not in sys.path:
    sys.path.insert(0, _TESTS)


@pytest.fixture
def rng():
    """A freshly seeded generator, the same in every test."""
    return np.random.default_rng(20261213)


# In CI (.ci/run sets CI=true and installs every extra) a skipped test means a
# dependency failed to install or a check silently stopped running: fail the run.
_SKIPPED = []


def pytest_runtest_logreport(report):
    if report.skipped:
        _SKIPPED.append(report.nodeid)


def pytest_sessionfinish(session, exitstatus):
    import os

    if os.environ.get("CI") and _SKIPPED and exitstatus == 0:
        print(f"\nCI: {len(_SKIPPED)} test(s) skipped, which CI does not allow: {_SKIPPED[:5]}")
        session.exitstatus = 1
