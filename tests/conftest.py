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
