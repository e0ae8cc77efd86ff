"""The series cache is data: tampered, corrupt, wrong-typed or foreign entries are rebuilt, never trusted."""

import json
import pickle

import pytest
import sympy as sp
from hypothesis import HealthCheck, assume, given, settings, strategies as st

from yieldphonon.symbolic import cache as C


@pytest.fixture
def fresh(fresh_cache):
    return fresh_cache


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


# --------------------------------------------------------------------------- issue 17.8 and 13
N_PERTURBED = 80


def _committed_series():
    """The order-2 Hertz series as committed (exact strings), as a YieldSeries."""
    import importlib

    from yieldphonon.symbolic.expr import coefficient
    from yieldphonon.symbolic.series import Term
    from yieldphonon.symbolic.yielding import YieldSeries

    table = importlib.import_module("yieldphonon.numeric._generated.series_hertz").SERIES
    series = {k: [Term(sp.Rational(p, q), coefficient(c)) for p, q, c, _ in v] for k, v in table.items()}
    return YieldSeries(potential="hertz", alpha=sp.Rational(3, 2), order=2, series=series)


@pytest.fixture
def planted(fresh, monkeypatch):
    """A cache holding the committed order-2 series under its key; the derivation returns the committed series and
    counts its calls (a refused entry is recomputed, never derived for real here: that takes a minute)."""
    import yieldphonon.symbolic.yielding as Y

    good = _committed_series()
    calls = []

    def derive(*a, **k):
        calls.append(1)
        return good

    monkeypatch.setattr(Y, "yield_series", derive)
    key = C.derivation_key("hertz", 2)
    path = fresh / "series" / f"series-{key[:32]}.json"
    path.parent.mkdir(parents=True, exist_ok=True)

    def plant(ys):
        path.write_text(json.dumps(C._payload(ys, key), sort_keys=True))  # a checksum recomputed by the tamperer
        path.chmod(0o600)
        C._memo.cache_clear()

    return good, plant, calls, path


def _same(a, b):
    return all(len(a.series[n]) == len(b.series[n]) and all(
        x.power == y.power and sp.simplify(x.coefficient - y.coefficient) == 0 for x, y in zip(a.series[n], b.series[n]))
        for n in a.series)


def test_the_committed_series_passes_its_coefficient_check(planted):
    good, plant, calls, _ = planted
    plant(good)
    ys = C.load_or_derive("hertz", 2)
    assert not calls and _same(ys, good)


@st.composite
def perturbations(draw):
    from yieldphonon.symbolic.yielding import SERIES_NAMES

    name = draw(st.sampled_from(SERIES_NAMES))
    kind = draw(st.sampled_from(["add", "add", "add", "drop_last", "new_term", "power"]))
    j = draw(st.integers(0, 6))
    num = draw(st.integers(1, 999)) * draw(st.sampled_from([1, -1]))
    den = draw(st.sampled_from([1, 3, 7, 9])) * 10 ** draw(st.integers(0, 28))
    return name, kind, j, sp.Rational(num, den)


@settings(derandomize=True, max_examples=N_PERTURBED, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])  # plant() rewrites the entry each time
@given(p=perturbations())
def test_any_changed_coefficient_is_refused_or_recomputed(planted, p):
    """Issue 17.8: 1e-7 added to the leading gamma_c coefficient (checksum recomputed) was printed as exact."""
    from yieldphonon.symbolic.series import Term
    from yieldphonon.symbolic.series_check import TOL
    from yieldphonon.symbolic.symbols import UNITS
    from yieldphonon.symbolic.yielding import YieldSeries

    good, plant, calls, _ = planted
    name, kind, j, delta = p
    terms = list(good.series[name])
    j = j % len(terms)
    if kind == "add":
        c = float(sp.N(terms[j].coefficient.subs(UNITS)))
        assume(abs(float(delta)) > 10 * float(TOL) * max(1.0, abs(c)))  # a change above the stated tolerance
        terms[j] = Term(terms[j].power, terms[j].coefficient + delta)
    elif kind == "drop_last":
        terms = terms[:-1] or [Term(terms[0].power + 1, terms[0].coefficient)]
    elif kind == "new_term":  # a term at a power the series does not have (between or beyond)
        terms.append(Term(terms[-1].power + sp.Rational(1, 2) * (1 + j % 3), delta))
    else:
        terms[j] = Term(terms[j].power + sp.Rational(1, 1 + j % 2), terms[j].coefficient)
        terms.sort(key=lambda t: t.power)
    bad = YieldSeries(potential="hertz", alpha=good.alpha, order=2, series={**good.series, name: terms})
    plant(bad)
    n = len(calls)
    ys = C.load_or_derive("hertz", 2)
    assert len(calls) == n + 1 and _same(ys, good)  # recomputed: the changed coefficient never comes out


def test_the_issue_perturbation_is_refused(planted):
    from yieldphonon.symbolic.series import Term
    from yieldphonon.symbolic.yielding import YieldSeries

    good, plant, calls, _ = planted
    g = list(good.series["gamma_c"])
    g[0] = Term(g[0].power, g[0].coefficient + sp.Rational(1, 10**7))
    plant(YieldSeries(potential="hertz", alpha=good.alpha, order=2, series={**good.series, "gamma_c": g}))
    ys = C.load_or_derive("hertz", 2)
    assert calls and ys.series["gamma_c"][0].coefficient == 4 * sp.sqrt(3) / 3


@pytest.mark.parametrize("kind", ["fifo", "dev_zero", "symlink_to_good", "huge", "group_writable", "directory"])
def test_entries_that_are_not_trusted_regular_files_are_not_read(planted, kind, tmp_path):
    """Issue 17.13: a FIFO hung the load, a symlink to /dev/zero ate 2.7 GB."""
    import os

    good, plant, calls, path = planted
    plant(good)
    if kind == "fifo":
        path.unlink()
        os.mkfifo(path)
    elif kind == "dev_zero":
        path.unlink()
        path.symlink_to("/dev/zero")
    elif kind == "symlink_to_good":
        target = tmp_path / "elsewhere.json"
        target.write_bytes(path.read_bytes())
        path.unlink()
        path.symlink_to(target)
    elif kind == "huge":
        path.write_bytes(b" " * (C.MAX_ENTRY_BYTES + 1))
    elif kind == "group_writable":
        path.chmod(0o620)
    else:
        path.unlink()
        path.mkdir()
    ys = C.load_or_derive("hertz", 2)
    assert calls and _same(ys, good)
    if kind != "directory":
        assert path.is_file() and not path.is_symlink() and C._read_entry(path) is not None  # replaced by a good one
