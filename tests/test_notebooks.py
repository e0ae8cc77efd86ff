"""Each notebook executes at quick size exactly as docs/guide.md says:

    YIELDPHONON_QUICK=1 jupytext --to ipynb --execute notebooks/NAME.py -o OUT/NAME.ipynb

(the .ipynb goes to a temporary directory, never into the repository), without
errors, showing its figures inline. The notebooks are jupytext percent files with a
``parameters`` cell (papermill) that reads the quick-size override.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
NAMES = ["fig2", "fig3", "fig4", "fig5", "fcc", "appendix_derivation"]
FIGURES = {"fig2": 2, "fig3": 4, "fig4": 1, "fig5": 1, "fcc": 5, "appendix_derivation": 0}


def _jupytext():
    """The ``jupytext`` command (its console script, or the same program as ``python -m jupytext``)."""
    exe = shutil.which("jupytext")
    return [exe] if exe else [sys.executable, "-m", "jupytext"]


def test_notebooks_are_percent_files_with_a_parameters_cell():
    assert sorted(p.stem for p in NOTEBOOKS.glob("*.py")) == sorted(NAMES)
    for name in NAMES:
        text = (NOTEBOOKS / f"{name}.py").read_text()
        assert "format_name: percent" in text and '# %% tags=["parameters"]' in text
        params = text.split('# %% tags=["parameters"]')[1].split("# %%")[0]
        assert 'os.environ.get("YIELDPHONON_QUICK"' in params
        assert "$" in text.split("# %%")[1]  # LaTeX in the first markdown cell


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_notebook_executes(name, tmp_path):
    pytest.importorskip("jupytext")
    pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    out = tmp_path / f"{name}.ipynb"
    env = {**os.environ, "YIELDPHONON_QUICK": "1", "MPLBACKEND": "Agg"}
    p = subprocess.run([*_jupytext(), "--to", "ipynb", "--execute", str(NOTEBOOKS / f"{name}.py"), "-o", str(out)],
                       capture_output=True, text=True, timeout=600, env=env, cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-3000:]
    nb = json.loads(out.read_text())
    outputs = [o for c in nb["cells"] if c["cell_type"] == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    assert sum("image/png" in o.get("data", {}) for o in outputs) == FIGURES[name]
    assert not list(NOTEBOOKS.glob("*.ipynb"))  # nothing written next to the sources
