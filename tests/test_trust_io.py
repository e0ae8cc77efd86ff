"""No silent wrong answer at the edges (issue 17: items 10, 12, 13, 15): outputs, integer flags, files, Ctrl-C.

Property tests over generated inputs (Hypothesis, derandomized, no database); each asserts how many inputs it
covered, so the number quoted in the issue's closing note is checked here:

* :func:`test_a_failing_write_never_loses_the_output` (N_DELIVER): one output of 1-3 files with a failure
  injected at a random stage (temporary file, write, rename) of a random file;
* :func:`test_failing_output_paths_are_refused_up_front` (N_PATHS): generated unusable paths;
* :func:`test_integer_flags_take_ascii_digits_only` (N_INTEGERS) and :func:`test_cells_flag_takes_ascii_digits_only`
  (N_CELLS): random strings of Unicode digits (Nd, No, Nl), ASCII digits, signs and spaces;
* :func:`test_number_flags_take_ascii_only` (N_FLOATS);
* :func:`test_a_potential_file_that_is_not_utf8_is_refused` (N_TOML): random byte strings that are not UTF-8.
"""

from __future__ import annotations

import argparse
import errno
import os
import re
import signal
import subprocess
import sys
import textwrap

import pytest
from hypothesis import HealthCheck, assume, given, settings, strategies as st

from yieldphonon import _io
from yieldphonon._io import OutputError, check_writable, deliver
from yieldphonon.cli.args import cells_flag, finite_float, integer
from yieldphonon.errors import ParameterError

N_DELIVER = 200
N_PATHS = 120
N_INTEGERS = 400
N_CELLS = 300
N_FLOATS = 300
N_TOML = 100
PROP = dict(derandomize=True, deadline=None, database=None, suppress_health_check=list(HealthCheck))


# --------------------------------------------------------------------------- item 10: outputs
def _listing(d):
    return sorted(os.listdir(d)) if os.path.isdir(d) else []


def test_a_failing_write_never_loses_the_output(tmp_path, monkeypatch):
    """Every output is either all at its target or all in the fallback directory, named in one line; no temp file."""
    monkeypatch.setenv("YIELDPHONON_CACHE", str(tmp_path / "cache"))
    seen = []
    real_mkstemp, real_replace = _io.tempfile.mkstemp, os.replace

    @settings(max_examples=N_DELIVER, **PROP)
    @given(n_files=st.integers(1, 3), fail_file=st.integers(0, 2), stage=st.sampled_from(["none", "tmp", "write",
                                                                                          "rename"]),
           err=st.sampled_from([errno.ENOSPC, errno.EACCES, errno.ENOENT, errno.EROFS, errno.EIO]),
           name=st.text(st.characters(codec="utf-8", exclude_characters="/\0", exclude_categories=("Cs",)),
                        min_size=1, max_size=30).filter(lambda s: s not in (".", "..")),
           payload=st.binary(max_size=200))
    def prop(n_files, fail_file, stage, err, name, payload):
        seen.append(1)
        target_dir = tmp_path / f"case{len(seen)}"
        target_dir.mkdir()
        path = str(target_dir / name)
        suffixes = ["", ".json", ".extra"][:n_files]
        fail_file_ = min(fail_file, n_files - 1)
        fail_suffix = suffixes[fail_file_] if stage != "none" else None

        def in_target(p):
            return os.path.dirname(os.path.abspath(p)) == str(target_dir)

        def mkstemp(*a, **kw):
            d = kw.get("dir")
            if stage == "tmp" and d == str(target_dir) and kw.get("prefix", "").startswith("." + name + fail_suffix
                                                                                                + "."):
                raise OSError(err, os.strerror(err))
            return real_mkstemp(*a, **kw)

        def replace(src, dst):
            if stage == "rename" and in_target(dst) and os.path.basename(dst) == name + fail_suffix:
                raise OSError(err, os.strerror(err), dst)
            return real_replace(src, dst)

        def writer(suffix):
            def write(tmp):
                if stage == "write" and suffix == fail_suffix and in_target(tmp):
                    raise OSError(err, os.strerror(err), tmp)
                with open(tmp, "wb") as fh:
                    fh.write(payload + suffix.encode())

            return write

        monkeypatch.setattr(_io.tempfile, "mkstemp", mkstemp)
        monkeypatch.setattr(os, "replace", replace)
        try:
            if stage == "none":
                written = deliver(path, [(s, writer(s)) for s in suffixes], "--out")
                assert written == [path + s for s in suffixes]
                for s in suffixes:
                    assert open(path + s, "rb").read() == payload + s.encode()
            else:
                with pytest.raises(OutputError) as exc:
                    deliver(path, [(s, writer(s)) for s in suffixes], "--out")
                e = exc.value
                assert e.name == "--out" and "\n" not in str(e) and len(e.saved_to) == n_files
                assert _io.shown(e.saved_to[0]) in str(e) and str(tmp_path / "cache" / "unsaved") in e.saved_to[0]
                for s, p in zip(suffixes, e.saved_to):
                    assert p.endswith(s) and open(p, "rb").read() == payload + s.encode()
                assert not any(os.path.exists(path + s) for s in suffixes)  # all or nothing at the target
        finally:
            monkeypatch.setattr(_io.tempfile, "mkstemp", real_mkstemp)
            monkeypatch.setattr(os, "replace", real_replace)
        assert not [f for f in _listing(target_dir) if f.endswith(".new")]  # no temporary file left

    prop()
    assert len(seen) == N_DELIVER


def test_failing_output_paths_are_refused_up_front(tmp_path):
    """check_writable creates a file to know: /proc and /sys (root passes os.access), files as directories, NUL."""
    afile = tmp_path / "a-file"
    afile.write_text("x")
    seen = []

    @settings(max_examples=N_PATHS, **PROP)
    @given(base=st.sampled_from(["/proc", "/proc/self", "/sys", str(afile), str(tmp_path / "missing" / "deeper"),
                                 "/nonexistent"]),
           name=st.text(st.characters(codec="utf-8", exclude_characters="/\0", exclude_categories=("Cs",)),
                        min_size=1, max_size=20).filter(lambda s: s not in (".", "..")),
           nul=st.booleans(), directory=st.booleans())
    def prop(base, name, nul, directory):
        seen.append(1)
        path = os.path.join(base, name + ("\0x" if nul else ""))
        creatable = base in ("/nonexistent", str(tmp_path / "missing" / "deeper")) and not nul
        if directory and creatable:  # a restart directory may not exist yet: its first existing parent is written
            assert check_writable(path, "--restart-dir", directory=True) == os.path.abspath(path)
            return
        with pytest.raises(ParameterError) as exc:
            check_writable(path, "--out", directory=directory)
        assert exc.value.name == "--out" and "\n" not in str(exc.value)

    prop()
    assert len(seen) == N_PATHS


def test_outputs_of_a_vanished_directory_go_to_the_fallback(tmp_path, monkeypatch):
    """A real failure after the check (no injection): the target directory was replaced by a file meanwhile."""
    import numpy as np

    from yieldphonon.outputs import Variable, _sidecar, _text, dumps

    monkeypatch.setenv("YIELDPHONON_CACHE", str(tmp_path / "cache"))
    d = tmp_path / "out"
    d.mkdir()
    check_writable(d / "a.npz")  # passes: the run starts
    d.rmdir()
    d.write_text("now a file")  # ... and when it ends, makedirs and mkstemp fail for real
    var = {"x": Variable(np.arange(3.0), ("i",), "1", "x")}

    def npz(tmp):
        with open(tmp, "wb") as fh:
            np.savez(fh, **{k: v.data for k, v in var.items()})

    with pytest.raises(OutputError, match="saved to") as exc:
        deliver(str(d / "a.npz"), [("", npz), (".json", _text(dumps(_sidecar(var, {}))))], "--out")
    saved = exc.value.saved_to
    assert [os.path.basename(p) for p in saved] == ["a.npz", "a.npz.json"]
    assert np.load(saved[0])["x"].tolist() == [0.0, 1.0, 2.0] and d.read_text() == "now a file"


# --------------------------------------------------------------------------- item 12: integer flags
DIGITS = st.characters(categories=("Nd", "No", "Nl"))
TOKEN = st.text(st.one_of(DIGITS, st.sampled_from("0123456789+- \t_.e")), max_size=14)
ASCII_INT = re.compile(r"[ \t]*[+-]?[0-9]{1,12}[ \t]*")


def test_integer_flags_take_ascii_digits_only():
    """Accepted exactly when the text is ASCII digits (and in range); then the value is int() of them."""
    conv = integer("--N", 1, 10**9)
    seen = []

    @settings(max_examples=N_INTEGERS, **PROP)
    @given(TOKEN)
    def prop(text):
        seen.append(1)
        if ASCII_INT.fullmatch(text) and 1 <= int(text) <= 10**9:
            assert conv(text) == int(text)
        else:
            with pytest.raises(argparse.ArgumentTypeError, match="--N"):
                conv(text)

    prop()
    assert len(seen) == N_INTEGERS


def test_cells_flag_takes_ascii_digits_only():
    seen = []

    @settings(max_examples=N_CELLS, **PROP)
    @given(st.lists(TOKEN, min_size=0, max_size=4), st.integers(2, 3), st.booleans())
    def prop(tokens, dim, matrix):
        seen.append(1)
        if matrix:
            text = ";".join(",".join(tokens) for _ in range(dim))
        else:
            text = ",".join(tokens)
        ok = all(re.fullmatch(r"[ \t]*[+-]?[0-9]{1,9}[ \t]*", t) for t in tokens) and len(tokens) == dim
        if ok and not matrix:
            ok = all(int(t) >= 1 for t in tokens)
        if ok:
            got = cells_flag(text, dim)
            want = [int(t) for t in tokens]
            assert got == ([want] * dim if matrix else tuple(want))
        else:
            with pytest.raises(ParameterError) as exc:
                cells_flag(text, dim)
            assert exc.value.name == "--cells" and "\n" not in str(exc.value)

    prop()
    assert len(seen) == N_CELLS


def test_number_flags_take_ascii_only():
    conv = finite_float("--h", 0, 1)
    seen = []

    @settings(max_examples=N_FLOATS, **PROP)
    @given(st.text(st.one_of(DIGITS, st.sampled_from("0123456789+-.eE _infa")), max_size=12))
    def prop(text):
        seen.append(1)
        plain = re.fullmatch(r"[ \t]*[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?[ \t]*", text)
        if plain and 0 <= float(text) <= 1:
            assert conv(text) == float(text)
        else:
            with pytest.raises(argparse.ArgumentTypeError, match="--h"):
                conv(text)

    prop()
    assert len(seen) == N_FLOATS


@pytest.mark.parametrize("argv, flag", [
    (["yield", "--h", "0.05", "--cells", "²,2"], "--cells"),
    (["yield", "--h", "0.05", "--cells", "٣,٣"], "--cells"),
    (["yield", "--h", "0.05", "--N", "٣"], "--N"),
    (["yield", "--h", "0.05", "--cells", ""], "--cells"),
    (["vdos", "--h", "0.05", "--gamma", "0", "--cells", ""], "--cells"),
    (["dem", "--h", "0.05", "--cells", ""], "--cells"),
    (["dem", "--h", "0.05", "--cells", "6,6;6"], "--cells"),
    (["dem", "--h", "0.05", "--seed", "¹"], "--seed"),
    (["vdos", "--h", "0.٠5", "--gamma", "0"], "--h"),
])
def test_unicode_digits_and_empty_cells_are_refused_in_process(argv, flag, capsys):
    from yieldphonon.cli import main

    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse's own refusals exit 2 from inside parse_args
        rc = exc.code
    err = capsys.readouterr().err
    lines = [x for x in err.splitlines() if x.strip() and not x.startswith("yieldphonon: ")]
    assert rc == 2 and len(lines) == 1 and flag in lines[0] and "Traceback" not in err, err


# --------------------------------------------------------------------------- item 12: TOML files
def test_a_potential_file_that_is_not_utf8_is_refused(tmp_path):
    from yieldphonon.model.potentials import from_toml

    seen = []

    @settings(max_examples=N_TOML, **PROP)
    @given(st.binary(min_size=1, max_size=200), st.binary(max_size=20))
    def prop(body, prefix):
        data = b'name = "x"\n' + prefix + body
        try:
            data.decode("utf-8")
            assume(False)
        except UnicodeDecodeError:
            pass
        seen.append(1)
        f = tmp_path / f"p{len(seen)}.toml"
        f.write_bytes(data)
        with pytest.raises(ParameterError) as exc:
            from_toml(str(f))
        assert exc.value.name == "--potential" and "\n" not in str(exc.value)

    prop()
    assert len(seen) >= N_TOML * 0.9


# --------------------------------------------------------------------------- items 13, 15: Ctrl-C
PY = [sys.executable, "-m", "yieldphonon"]


def _ignore_sigint():
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # what a shell does to the children of a background job


def test_the_cli_is_stoppable_even_when_started_with_sigint_ignored(tmp_path):
    """A background job (`cmd &` in a script) inherits SIG_IGN; the CLI installs its own handler (item 15)."""
    f = tmp_path / "v.npz"
    p = subprocess.Popen([*PY, "yield", "--h", "0.05", "--N", "20000"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, preexec_fn=_ignore_sigint,
                         env={**os.environ, "YIELDPHONON_CACHE": str(tmp_path / "cache")})
    try:
        import time

        time.sleep(3.0)
        assert p.poll() is None, "finished before the interrupt"
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
    finally:
        p.kill()
    assert p.returncode == 130 and "interrupted" in err and "Traceback" not in err, err[-500:]
    assert not f.exists()


def test_main_restores_the_callers_sigint_handler(capsys):
    from yieldphonon.cli import main

    def mine(signum, frame):
        pass

    old = signal.signal(signal.SIGINT, mine)
    try:
        assert main(["yield", "--h", "0.05", "--N", "6", "--json"]) == 0
        assert signal.getsignal(signal.SIGINT) is mine
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        assert main(["yield", "--h", "0"]) == 2
        assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, old)
    capsys.readouterr()


SITE = textwrap.dedent('''
    import os, signal
    _out = os.environ.get("YP_TEST_SIGINT_IN_CALLBACK")
    if _out:
        import atexit
        import llvmlite.binding.executionengine as ee
        _orig = ee.ExecutionEngine._raw_object_cache_notify
        _n = [0]
        def _notify(engine, data):
            _n[0] += 1
            if _n[0] == 1:  # Python's SIGINT handler runs at the next bytecode: inside this ctypes callback
                signal.raise_signal(signal.SIGINT)
            return _orig(engine, data)
        ee._notify_c_hook = ee._ObjectCacheNotifyFunc(_notify)
        atexit.register(lambda: open(_out, "w").write(str(_n[0])))
''')


def test_ctrl_c_in_the_first_numba_compile_is_not_swallowed(tmp_path):
    """The issue's llvmlite traceback, made deterministic: SIGINT handled inside llvmlite's object-cache callback.

    Without the fix ctypes prints and drops the KeyboardInterrupt, ~75 more modules compile, exit 0 and the
    file is written; with it: exit 130, no traceback, no file, and the compile stops at once (modules counted by
    the callback, not timed).
    """
    pytest.importorskip("numba")
    (tmp_path / "site").mkdir()
    (tmp_path / "site" / "sitecustomize.py").write_text(SITE)
    count, out = tmp_path / "count", tmp_path / "v.npz"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path / "site"), os.environ.get("PYTHONPATH", "")]),
           "YP_TEST_SIGINT_IN_CALLBACK": str(count), "NUMBA_CACHE_DIR": str(tmp_path / "numba"),
           "YIELDPHONON_CACHE": str(tmp_path / "cache")}
    r = subprocess.run([*PY, "vdos", "--lattice", "fcc", "--h", "0.05", "--gamma", "0", "--N", "8", "--backend",
                        "numba", "--out", str(out)], capture_output=True, text=True, env=env, timeout=600,
                       preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert r.returncode == 130 and "interrupted" in r.stderr, r.stderr[-2000:]
    assert "Traceback" not in r.stderr and "Exception ignored" not in r.stderr, r.stderr[-2000:]
    assert not out.exists() and not list(tmp_path.glob("v.npz*"))
    assert 1 <= int(count.read_text()) <= 5  # the interrupt reached the caller within a few modules


def test_units_are_defined_once_per_quantity_and_follow_from_the_model(tmp_path):
    """Every array written names a kind of quantity, never unit text: the units come from one place
    (yieldphonon.variables) with the model's force exponent, so writers cannot disagree (issue 19). The reduced
    units are checked against the dimensional analysis by hand: Hertz omega ~ sqrt(kappa d^(1/2) / m)."""
    import json
    import pathlib
    from fractions import Fraction

    import numpy as np

    from yieldphonon.outputs import Variable
    from yieldphonon.variables import KINDS, reduced_units

    with pytest.raises(ValueError, match="unknown kind"):
        Variable(np.arange(3.0), ("i",), "sqrt(kappa/m)", "free text is refused")
    assert reduced_units("frequency", "3/2") == "sqrt(kappa/m) d^(1/4)"
    assert reduced_units("frequency", None) == "sqrt(kappa/m) d^(-1)"  # WCA, LJ: kappa an energy, d the length
    assert reduced_units("stress", "3/2", 2) == "kappa d^(1/2)" and reduced_units("stress", "3/2", 3) == "kappa d^(-1/2)"
    assert reduced_units("Omega2", "3/2") == "kappa/m d^(5/2)" and reduced_units("energy", Fraction(1)) == "kappa d^2"
    # every writer's sidecar: one unit text per variable name across the CLI and the scenes
    seen = {}
    from yieldphonon.scenes import fig3b, fig3c

    for r in (fig3b(quick=True), fig3c(quick=True)):
        for k, v in r.data.items():
            seen.setdefault(k, set()).add(v.kind)
    for cmd in (["vdos", "--h", "0.05", "--dgamma", "1e-6", "--N", "60"], ["dispersion", "line", "--h", "0.05",
                                                                           "--dgamma", "1e-6"],
                ["dispersion", "angle", "--h", "0.05", "--dgamma", "1e-6"]):
        f = tmp_path / f"{cmd[0]}{len(seen)}.npz"
        subprocess.run([sys.executable, "-m", "yieldphonon", *cmd, "--out", str(f)], check=True, capture_output=True)
        side = json.loads(pathlib.Path(str(f) + ".json").read_text())
        for k, v in side["variables"].items():
            assert v["kind"] in KINDS and v["units"] in ("1", "rad", "degree")
            seen.setdefault(k, set()).add(v["kind"])
    assert {k: s for k, s in seen.items() if len(s) > 1} == {}
