"""The series cache is data: tampered, corrupt, wrong-typed or foreign entries are rebuilt, never trusted."""

import json
import pickle

import pytest
import sympy as sp

from yieldphonon.symbolic import cache as C


@pytest.fixture
def fresh(tmp_path, monkeypatch):
    monkeypatch.setenv("YIELDPHONON_CACHE", str(tmp_path))
    C._memo.cache_clear()
    yield tmp_path
    C._memo.cache_clear()


def _entry(tmp_path):
    files = list((tmp_path / "series").glob("series-*.json"))
    assert len(files) == 1
    return files[0]


@pytest.mark.slow
def test_round_trip_and_tampering(fresh, monkeypatch):
    ys = C.load_or_derive("hertz", 1)
    f = _entry(fresh)
    data = json.loads(f.read_text())
    assert ys.series["gamma_c"][0].coefficient == 4 * sp.sqrt(3) / 3
    again = C.load_or_derive("hertz", 1)  # from the file
    assert all(sp.simplify(a.coefficient - b.coefficient) == 0
               for n in ys.series for a, b in zip(ys.series[n], again.series[n]))
    calls = []
    import yieldphonon.symbolic.yielding as Y

    orig = Y.yield_series

    def spy(*a, **k):
        calls.append(1)
        return orig(*a, **k)

    monkeypatch.setattr(Y, "yield_series", spy)
    # 1. a changed number with a recomputed checksum: caught by the numeric check
    data["series"]["gamma_c"][0][1] = "8*sqrt(3)/3"
    body = {k: v for k, v in data.items() if k != "checksum"}
    import hashlib

    data["checksum"] = hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()
    f.write_text(json.dumps(data))
    ys2 = C.load_or_derive("hertz", 1)
    assert calls and ys2.series["gamma_c"][0].coefficient == 4 * sp.sqrt(3) / 3
    # 2. wrong types, 3. garbage, 4. code in a coefficient: rebuilt each time
    for bad in ({**data, "series": {"gamma_c": [[1, 2]]}}, "{not json", {**data, "series": {
            **data["series"], "gamma_c": [["1", "__import__('os').system('echo PWNED')"]]}}):
        f.write_text(bad if isinstance(bad, str) else json.dumps(bad))
        n = len(calls)
        C.load_or_derive("hertz", 1)
        assert len(calls) == n + 1


@pytest.mark.slow
def test_a_pickle_in_the_cache_is_never_loaded(fresh):
    marker = fresh / "PWNED"

    class Evil:
        def __reduce__(self):
            return (open, (str(marker), "w"))

    (fresh / "series").mkdir(parents=True)
    key = C.derivation_key("hertz", 1)
    for name in (f"series-{key[:32]}.pkl", f"series-{key[:32]}.json"):
        (fresh / "series" / name).write_bytes(pickle.dumps(Evil()))
    ys = C.load_or_derive("hertz", 1)
    assert not marker.exists() and ys.order == 1


@pytest.mark.slow
def test_unwritable_cache_is_a_warning(tmp_path, monkeypatch, caplog):
    f = tmp_path / "file"
    f.write_text("")
    monkeypatch.setenv("YIELDPHONON_CACHE", str(f))
    with caplog.at_level("WARNING", logger="yieldphonon"):
        ys = C.load_or_derive("hertz", 1)
    assert ys.series["gamma_c"][0].power == 1
    assert "not usable" in caplog.text


def test_key_covers_the_derivation_source(monkeypatch):
    k1 = C.derivation_key("hertz", 1)
    monkeypatch.setattr(C, "_source_hash", lambda: "changed")
    assert C.derivation_key("hertz", 1) != k1
    monkeypatch.setattr(sp, "__version__", "0.0")
    assert C.derivation_key("hertz", 2) != k1
