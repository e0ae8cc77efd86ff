"""report.md and manifest.json: the sections, single-scene updates, and no silent mixing of sizes."""

from __future__ import annotations

import json
import re

import pytest

pytest.importorskip("matplotlib")

CHEAP = ["fig3c", "fig5"]  # cheap at both sizes


def _run(out, names, quick, **kw):
    from yieldphonon.scenes import run

    return run(names, out, quick=quick, **kw)


def test_markdown_table_helper():
    from yieldphonon.reports import markdown as md

    lines = md.table(["a", "b"], [["x|y", 1.5], ["z", None]])
    assert lines == ["| a | b |", "| --- | ---: |", "| x\\|y | 1.5 |", "| z | — |"]
    with pytest.raises(ValueError):
        md.table(["a"], [["x", "y"]])
    assert md.fmt(float("nan")) == "—" and md.fmt(2.5e-7, 3) == "2.50e-07" and md.fmt(3) == "3"
    assert md.fmt_seconds(0.0123) == "12.3 ms" and md.fmt_seconds(2.0) == "2.00 s"


def test_report_sections(tmp_path):
    res = _run(tmp_path, CHEAP, True)
    text = res.report.read_text()
    from yieldphonon.figures import TITLES

    for head in ("# Reproduction of", "## Figures", "## Series coefficients against the paper (End Matter)",
                 f"## {TITLES['fig3c']}", f"## {TITLES['fig5']}"):
        assert head in text
    assert "**Size: quick**" in text
    assert "(A23)" in text and "(A17)" in text and "(A27)" in text  # the paper's equation numbers
    series_rows = [l for l in text.splitlines() if l.startswith("| ") and "| (A" in l]
    assert sum(l.endswith("| equal |") for l in series_rows) == 11 and "differs" not in text
    assert "Not in this directory: fig2a" in text
    assert "x_c = sqrt(A/B)" in text and "caption" in text
    # every number with its run time: the rows of the Fig. 3(c) table end in a time or a dash
    sec = text.split("## Fig. 3(c)")[1].split("## ")[0]
    slopes = [l for l in sec.splitlines() if l.startswith("| log-log slope")]
    assert len(slopes) == 2 and all(re.search(r"\d (s|ms|µs) \|$", l) for l in slopes)
    m = json.loads(res.manifest.read_text())
    assert m["format"] == "yieldphonon-reproduce-1" and set(m["scenes"]) == set(CHEAP)
    assert m["scenes"]["fig3c"]["size"] == "quick" and m["scenes"]["fig3c"]["metrics"]["slope_small_k_near"] > 1.9


@pytest.mark.slow
def test_full_report_has_every_section(tmp_path):
    """The whole quick run: a section per scene, the 3D part, nothing stale."""
    res = _run(tmp_path, None, True)
    text = res.report.read_text()
    from yieldphonon.reports.report import SECTIONS

    for name, (heading, _) in SECTIONS.items():
        assert heading in text, name
    assert "## 3D: fcc Hertz crystal" in text and "### fcc: VDOS (3d)" in text
    assert "Not in this directory" not in text and "⚠" not in text and not res.stale


def test_single_scene_run_updates_its_section_and_keeps_the_others(tmp_path):
    first = _run(tmp_path, CHEAP, False)
    before = first.report.read_text()
    assert "## Fig. 3(c)" in before and "## Fig. 5" in before
    second = _run(tmp_path, ["fig5"], False)
    after = second.report.read_text()
    assert "## Fig. 3(c)" in after and "## Fig. 5" in after and "**Size: full**" in after
    m = json.loads(second.manifest.read_text())
    assert m["scenes"]["fig3c"]["run"] == 1 and m["scenes"]["fig5"]["run"] == 2 and len(m["runs"]) == 2
    assert not second.stale
    # the Fig. 3(c) section is unchanged apart from nothing
    sec = lambda t: t.split("## Fig. 3(c)")[1].split("## Fig. 5")[0]  # noqa: E731
    assert sec(before) == sec(after)


def test_quick_over_full_says_so(tmp_path):
    _run(tmp_path, CHEAP, False)
    res = _run(tmp_path, ["fig5"], True)
    text = res.report.read_text()
    assert "**Mixed sizes**" in text and "quick: fig5" in text and "full: fig3c" in text
    assert set(res.stale) == {"fig3c"}
    sec = text.split("## Fig. 3(c)")[1].split("## ")[0]
    assert "⚠ **Stale:**" in sec and "full size" in sec
    m = json.loads(res.manifest.read_text())
    assert m["scenes"]["fig5"]["size"] == "quick" and m["scenes"]["fig3c"]["stale"]


def test_full_over_quick_marks_the_quick_leftovers(tmp_path):
    _run(tmp_path, CHEAP, True)
    res = _run(tmp_path, ["fig3c"], False)
    assert set(res.stale) == {"fig5"}
    text = res.report.read_text()
    sec = text.split("## Fig. 5")[1]
    assert "⚠ **Stale:** quick size" in sec and "rerun `yieldphonon reproduce fig5`" in sec
    table = text.split("## Figures")[1].split("## Series")[0]
    assert "| fig5 |" in table and "quick ⚠" in table
    # the rest of the directory at one size again clears the marks
    res = _run(tmp_path, ["fig5"], False)
    assert not res.stale and "**Size: full**" in res.report.read_text()


def test_a_run_removes_its_own_files_of_formats_it_no_longer_writes(tmp_path):
    _run(tmp_path, ["fig3c"], True, formats=("png", "pdf"))
    assert (tmp_path / "fig3c.pdf").exists()
    _run(tmp_path, ["fig3c"], True, formats=("png",))
    assert not (tmp_path / "fig3c.pdf").exists() and (tmp_path / "fig3c.png").exists()


def test_corrupt_manifest_is_replaced(tmp_path, caplog):
    (tmp_path / "manifest.json").write_text("{not json")
    res = _run(tmp_path, ["fig3c"], True)
    assert json.loads(res.manifest.read_text())["scenes"].keys() == {"fig3c"}


def test_one_figure_registry_names_every_figure_the_same_everywhere():
    """reproduce (scenes), the report's headings and what a scene returns (the manifest, the files' metadata) take
    a figure's title from yieldphonon.figures.FIGURES: one registry, one title per figure (issue 19)."""
    import importlib

    from yieldphonon.figures import FIGURES, TITLES
    from yieldphonon.reports.report import SECTIONS
    from yieldphonon.scenes import SCENES

    assert list(FIGURES) == list(SCENES) == list(SECTIONS)
    for name, fig in FIGURES.items():
        assert SCENES[name] == (fig.module, fig.title) and SECTIONS[name][0] == fig.title == TITLES[name]
        assert callable(getattr(importlib.import_module(f"yieldphonon.scenes.{fig.module}"), name))
        assert all(e.startswith("(") and e.endswith(")") for e in fig.equations)
    src = importlib.import_module("yieldphonon.scenes.fig3")
    assert src.fig3c(quick=True).title == TITLES["fig3c"]
