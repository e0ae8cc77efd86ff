"""The README's commands, run verbatim: every `yieldphonon ...` line of its bash blocks, its Python
blocks, and the worked example (TOML file, console session with the printed numbers)."""

import os
import pathlib
import re
import shlex
import subprocess
import sys

import pytest

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"
TEXT = README.read_text()


def _blocks(lang):
    return re.findall(rf"^```{lang}\n(.*?)^```", TEXT, flags=re.S | re.M)


def _commands():
    """`yieldphonon ...` commands of the bash blocks (continuations joined, comments dropped)."""
    out = []
    for block in _blocks("bash"):
        for line in block.replace("\\\n", " ").splitlines():
            line = re.sub(r"\s+#.*$", "", line).strip()
            if line.startswith("yieldphonon "):
                out.append(line)
    return out


def _run(argv, cwd, timeout=900):
    exe = [sys.executable, "-m", "yieldphonon"] if argv[0] == "yieldphonon" else []
    env = {**os.environ, "YIELDPHONON_CACHE": str(cwd / "cache"), "MPLBACKEND": "Agg"}
    return subprocess.run(exe + argv[1:], capture_output=True, text=True, cwd=cwd, env=env, timeout=timeout)


def test_readme_starts_with_the_two_setup_commands():
    first = _blocks("bash")[:2]
    assert first[0].strip() == "python -m pip install -e '.[plot]' && yieldphonon reproduce --quick"
    assert first[1].strip() == "python -m pip install -e '.[test,dem]' && python -m pytest"
    ci = (README.parent / ".ci" / "run").read_text()
    assert first[1].strip() in ci  # CI runs the README's test command verbatim


@pytest.mark.slow
@pytest.mark.parametrize("command", _commands())
def test_readme_command_runs(command, tmp_path):
    r = _run(shlex.split(command), tmp_path)
    assert r.returncode == 0, f"{command}\n{r.stderr[-2000:]}"


@pytest.mark.slow
def test_readme_python_blocks_run(tmp_path):
    for code in _blocks("python"):
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=600,
                           env={**os.environ, "YIELDPHONON_CACHE": str(tmp_path / "cache"), "MPLBACKEND": "Agg"})
        assert r.returncode == 0, f"{code}\n{r.stderr[-2000:]}"


@pytest.mark.slow
def test_readme_worked_example_prints_what_it_says(tmp_path):
    """The TOML file of the README, then each `$ ...` line of its console block: the numbers shown appear."""
    (toml,) = _blocks("toml")
    name = re.search(r"^# (\S+\.toml)", toml, flags=re.M).group(1)
    (tmp_path / name).write_text(toml)
    (session,) = _blocks("console")
    steps = re.split(r"^\$ ", session, flags=re.M)[1:]
    assert len(steps) >= 3
    for step in steps:
        command, *expected = step.splitlines()
        r = _run(shlex.split(command), tmp_path)
        printed = r.stdout + r.stderr
        for line in expected:
            if line.strip().startswith("yieldphonon ") and "error" in line:  # a refusal: exit 2 and its message
                assert r.returncode == 2 and line.split("...")[0].strip() in printed, (command, printed)
                continue
            assert r.returncode == 0, (command, r.stderr)
            for number in re.findall(r"-?\d+\.\d{4,}(?:e[-+]\d+)?", line):
                assert number in printed, (command, number, printed)


def test_every_quoted_run_time_is_the_measured_one():
    """Issue 19, item 7: every run time the README, the guide and --help quote ("about 25 s") is one of
    yieldphonon.measured.QUOTED, which benchmarks/bench_commands.py measures; the commands' own lines quote theirs."""
    from yieldphonon.cli.reproduce import HELP
    from yieldphonon.measured import QUOTED, quoted

    readme = README.read_text()
    guide = (README.parent / "docs" / "guide.md").read_text()
    allowed = {quoted(k) for k in QUOTED}
    pattern = re.compile(r"(?:about|under|~) ?\d+(?:\.\d+)? ?(?:s|min|minutes|seconds)\b")
    for name, text in (("README", readme), ("guide", guide), ("reproduce --help", HELP)):
        found = {m.group(0) for m in pattern.finditer(text)}
        assert found <= allowed, f"{name} quotes {sorted(found - allowed)}: not in yieldphonon.measured"
    intro = readme.split("\n\n", 4)[3]  # the paragraph under the two set-up commands
    for what in ("reproduce --quick", "reproduce", "suite"):
        assert quoted(what) in intro, what
    lines = {line.split("#")[0].strip(): line for line in guide.splitlines() if line.startswith("yieldphonon ")}
    assert quoted("reproduce --quick") in lines["yieldphonon reproduce --quick"]
    assert quoted("reproduce") in lines["yieldphonon reproduce"]
    assert {quoted("report precision --quick"), quoted("report precision")} <= set(
        re.findall(r"about \d+ (?:s|min)", lines["yieldphonon report precision --quick"]))
    assert quoted("reproduce --quick") in HELP and quoted("reproduce") in HELP
