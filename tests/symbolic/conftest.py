"""Fixtures of the symbolic tests."""

import pytest


@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    """An empty per-user series cache for the test (YIELDPHONON_CACHE = tmp_path), the in-process memo cleared."""
    from yieldphonon.symbolic import cache as C

    monkeypatch.setenv("YIELDPHONON_CACHE", str(tmp_path))
    C._memo.cache_clear()
    yield tmp_path
    C._memo.cache_clear()
