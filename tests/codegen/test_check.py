"""The committed kernels are current, deterministic, and tampering is detected."""

import shutil
import subprocess
import sys

import pytest
import sympy as sp

from yieldphonon.codegen import targets
from yieldphonon.codegen.generator import read_header


def test_codegen_check_passes_on_the_committed_modules():
    r = subprocess.run([sys.executable, "-m", "yieldphonon", "codegen", "--check"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_check_detects_stale_and_hand_edited(tmp_path):
    shutil.copytree(targets.GENERATED, tmp_path / "gen")
    assert targets.check(tmp_path / "gen") == []
    p = tmp_path / "gen" / "hertz.py"
    p.write_text(p.read_text().replace("numpy.sqrt(3)", "numpy.sqrt(3.0000001)", 1))
    assert any("edited by hand" in x for x in targets.check(tmp_path / "gen"))
    text = p.read_text()
    src, _, _ = read_header(text)
    p.write_text(text.replace(src, "0" * 64))
    assert any("stale" in x for x in targets.check(tmp_path / "gen"))
    (tmp_path / "gen" / "wca.py").unlink()
    assert any("missing" in x for x in targets.check(tmp_path / "gen"))


def test_regeneration_is_deterministic():
    committed = (targets.GENERATED / "hertz.py").read_text()
    if f"# sympy {sp.__version__}\n" not in committed:
        pytest.skip("committed with another SymPy version; CSE output may differ")
    from yieldphonon.symbolic.potential import get_potential

    fresh = dict(targets.potential_modules(get_potential("hertz")))
    assert fresh["hertz.py"] == committed


def test_user_potential_generated_into_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("YIELDPHONON_CACHE", str(tmp_path))
    from yieldphonon.codegen.user import ensure_user_module
    from yieldphonon.numeric import omega2

    mod = ensure_user_module("powerlaw:2")
    files = list((tmp_path / "kernels").glob("powerlaw_2_*.py"))
    assert len(files) == 2
    w = omega2(0.3, 0.1, gamma=0.02, h=0.05, potential="powerlaw:2")
    assert w[1] > w[0] > 0
    # corrupt the cached file: it is regenerated, not trusted
    f = [x for x in files if not x.name.endswith("_mp.py")][0]
    f.write_text(f.read_text() + "\n# tampered\n")
    import sys as _sys

    for name in [n for n in _sys.modules if n.startswith("yieldphonon_user_kernels")]:
        del _sys.modules[name]
    mod2 = ensure_user_module("powerlaw:2")
    assert "# tampered" not in f.read_text()
    assert mod2.omega2(0.3, 0.1, 0.02, 0.05) == mod.omega2(0.3, 0.1, 0.02, 0.05)
