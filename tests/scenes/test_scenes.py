"""The scenes of `yieldphonon reproduce` (issue 7): each quick scene runs, writes its PNG and data,
and its metrics are right; no SymPy is imported; the command line rejects bad input in one line."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

pytest.importorskip("matplotlib")

SCENE_NAMES = ["fig2a", "fig2b", "fig3a", "fig3b", "fig3c", "fig3d", "fig4", "fig5"]

_RUN = textwrap.dedent("""
    import json, sys
    from yieldphonon.scenes import run
    results, report = run(None, sys.argv[1], quick=True)
    out = {"report": str(report), "sympy_loaded": "sympy" in sys.modules,
           "scenes": {r.name: {"png": str(r.png), "data": str(r.data), "seconds": r.seconds, "metrics": r.metrics}
                      for r in results}}
    print(json.dumps(out))
""")


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    """All scenes at quick size, in a fresh interpreter (so that sys.modules tells the truth)."""
    out = tmp_path_factory.mktemp("reproduce")
    p = subprocess.run([sys.executable, "-c", _RUN, str(out)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_registry_lists_every_figure_panel():
    from yieldphonon.scenes import SCENES

    assert list(SCENES) == SCENE_NAMES


def test_no_sympy_in_the_scenes(quick_run):
    assert quick_run["sympy_loaded"] is False


@pytest.mark.parametrize("name", SCENE_NAMES)
def test_scene_writes_png_and_data(quick_run, name):
    from pathlib import Path

    s = quick_run["scenes"][name]
    png, data = Path(s["png"]), Path(s["data"])
    assert png.exists() and png.stat().st_size > 5000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert data.exists() and data.stat().st_size > 0 and data.parent == png.parent
    if data.suffix == ".npz":
        with np.load(data) as z:
            assert len(z.files) > 0
    else:
        assert data.read_text().splitlines()[0].startswith("gamma,")
    assert not list(png.parent.glob(".*.tmp"))  # atomic writes leave no temporaries


def test_fig2a_gamma_c_is_the_lattice_and_continuum_yield(quick_run):
    from yieldphonon.numeric import gamma_c_continuum, gamma_c_lattice

    m = quick_run["scenes"]["fig2a"]["metrics"]
    assert m["gamma_c_lattice"] == gamma_c_lattice(0.05, 6, 6).gamma_c
    assert m["gamma_c_continuum"] == gamma_c_continuum(0.05).gamma_c
    assert abs(m["inset_exponent"] - 1) < 0.02


def test_fig2b_dem_drop_at_the_lattice_gamma_c(quick_run):
    m = quick_run["scenes"]["fig2b"]["metrics"]
    assert m["engine"] == "aqs"
    assert abs(m["drop_minus_gamma_c"]) < 1e-6
    assert m["sigma_rel_error"] < 1e-6


def test_fig3b_theta_c(quick_run):
    from yieldphonon.numeric import gamma_c_continuum

    m = quick_run["scenes"]["fig3b"]["metrics"]
    assert m["theta_c"] == gamma_c_continuum(0.05).theta_c
    assert abs(m["theta_min_over_pi"] - m["theta_c_over_pi"]) < 2e-3


def test_fig3c_slopes_one_and_two(quick_run):
    m = quick_run["scenes"]["fig3c"]["metrics"]
    assert abs(m["slope_small_k_gamma0"] - 1) < 0.01
    assert abs(m["slope_small_k_near"] - 2) < 0.1


def test_fig3d_exponents_debye_and_half(quick_run):
    m = quick_run["scenes"]["fig3d"]["metrics"]
    assert m["N"] < 4000  # quick size
    assert abs(m["exponent_gamma0"] - 1) < 0.1
    assert abs(m["exponent_near"] - 0.5) < 0.15
    assert 0.7 < m["prefactor_ratio_near"] < 1.4
    assert m["negative_modes"] == 0


def test_fig4_exact_deviation_below_next_below_leading(quick_run):
    m = quick_run["scenes"]["fig4"]["metrics"]
    assert m["deviation_exact"] < m["deviation_next"] < m["deviation_leading"]
    assert m["deviation_exact"] < 1e-3
    assert m["k_max"] < 0.2


def test_fig5_wca_collapse(quick_run):
    from yieldphonon.numeric import gamma_c_continuum

    m = quick_run["scenes"]["fig5"]["metrics"]
    assert abs(m["spacing"] - (2 ** (1 / 6) - 0.1)) < 1e-12
    assert m["gamma_c"] == gamma_c_continuum(None, "wca").gamma_c
    assert m["deviation_exact"] < 1e-3


def test_report_compares_every_coefficient(quick_run):
    from pathlib import Path

    from yieldphonon.numeric._generated.series_hertz import SERIES

    text = Path(quick_run["report"]).read_text()
    rows = [line for line in text.splitlines() if line.startswith("| ") and " | `" in line]
    assert len(rows) == sum(len(v) for v in SERIES.values())
    assert sum(r.endswith("| equal |") for r in rows) == 11  # the paper prints 11 terms
    assert "differs" not in text
    for name in SCENE_NAMES:
        assert f"({name}.png)" in text
    for key in ("gamma_c, 6 x 6 lattice", "theta_c, continuum", "low-omega exponent", "Collapse", "drop strain"):
        assert key in text


def test_scene_in_process_returns_result(tmp_path):
    from yieldphonon.scenes import fig3c

    r = fig3c(tmp_path, quick=True)
    assert r.name == "fig3c" and r.png.exists() and r.data.exists() and r.seconds > 0


def test_report_paper_strings_evaluate_to_the_series():
    from yieldphonon.scenes.report import series_rows

    rows = series_rows()
    assert all(status in ("equal", "beyond the paper") for *_, status in rows)


# --------------------------------------------------------------------------- #
# command line
# --------------------------------------------------------------------------- #
def _reproduce_cmd():
    return [sys.executable, "-m", "yieldphonon", "reproduce"]


def _run(args, tmp_path):
    return subprocess.run(_reproduce_cmd() + args, capture_output=True, text=True, timeout=120, cwd=tmp_path)


def test_cli_unknown_scene_exit_2_one_line(tmp_path):
    p = _run(["fig9", "--out", str(tmp_path / "o")], tmp_path)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "SCENE" in lines[0] and "fig9" in lines[0] and "fig2a" in lines[0]


def test_cli_unwritable_out_exit_2_one_line(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    p = _run(["fig3c", "--out", str(blocker / "sub")], tmp_path)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "--out" in lines[0]


def test_cli_bad_engine_exit_2_one_line(tmp_path):
    p = _run(["--engine", "gromacs"], tmp_path)
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and "--engine" in p.stderr


def test_cli_one_scene_writes_report(tmp_path):
    p = _run(["fig3c", "--quick", "--out", str(tmp_path / "o")], tmp_path)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "o" / "report.md").exists() and (tmp_path / "o" / "fig3c.png").exists()
    assert "fig3c" in p.stderr  # progress on stderr
    assert p.stdout.strip().endswith("report.md")


@pytest.mark.lammps
@pytest.mark.slow
def test_fig2b_lammps_engine(tmp_path):
    pytest.importorskip("lammps")
    from yieldphonon.scenes import fig2b

    r = fig2b(tmp_path, quick=True, engine="lammps")
    assert r.metrics["engine"] == "lammps" and r.png.exists()
    assert abs(r.metrics["drop_minus_gamma_c"]) < 5e-4
