"""Each notebook in notebooks/ executes at quick size (jupytext percent format, kernel python3)."""

from __future__ import annotations

from pathlib import Path

import pytest

jupytext = pytest.importorskip("jupytext")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")
pytest.importorskip("matplotlib")

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
NAMES = ["fig2.py", "fig3.py", "fig4.py", "fig5.py", "appendix_derivation.py"]


def _execute(path, out_dir, monkeypatch):
    monkeypatch.setenv("YIELDPHONON_QUICK", "1")
    monkeypatch.setenv("YIELDPHONON_OUT", str(out_dir))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = jupytext.read(path)
    client = nbclient.NotebookClient(nb, kernel_name="python3", timeout=300,
                                     resources={"metadata": {"path": str(out_dir)}})
    client.execute()
    return nb


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_notebook_executes(name, tmp_path, monkeypatch):
    nb = _execute(NOTEBOOKS / name, tmp_path, monkeypatch)
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors
    if name != "appendix_derivation.py":
        assert list(tmp_path.glob("*.png"))  # figures went to the override directory, not the repo


def test_notebooks_are_percent_format():
    for name in NAMES:
        text = (NOTEBOOKS / name).read_text()
        assert "# %%" in text and "YIELDPHONON_QUICK" in text
