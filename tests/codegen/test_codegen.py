"""Rung 2: generated kernels against their SymPy source at 30 digits; staleness; the user-kernel cache."""

import os
import shutil
import stat
import subprocess
import sys

import mpmath as mp
import numpy as np
import pytest
import sympy as sp

from yieldphonon.codegen import targets
from yieldphonon.codegen.kernels import generic_energy
from yieldphonon.model import Model, custom
from yieldphonon.model.kernels import pair_kernel, user_module_name
from yieldphonon.model.potentials import BUILTIN, get_potential
from yieldphonon.symbolic.symbols import UNITS, r


def _term_scale(e, x):
    """Sum of the magnitudes of the terms of ``e`` at gap ``x``: the scale of its rounding error."""
    terms = sp.Add.make_args(sp.expand(e))
    return float(sum(abs(sp.N(t.subs(r, x), 30)) for t in terms))


@pytest.mark.parametrize("name", ["hertz", "hooke", "wca", "powerlaw:5/2", "powerlaw:6", "lj:2.5", "lj:5"])
def test_pair_kernels_equal_their_sympy_source_at_30_digits(name, rng):
    """Float kernels to 1e-13 relative or a few ulps of their largest term; mpmath ones at 30 digits.

    Gap-form contacts (Hertz, Hooke, power law) are exact in relative terms down
    to xi = 1e-12; the rational potentials (WCA, LJ) are sums of terms that
    cancel near their cutoff, so there phi and dphi carry an absolute error of
    a few ulps of the largest term (relative eps * r_c / xi) -- the documented
    float limit; their mpmath kernels have the same absolute limit at the working
    precision (10^-30 here), which the precise path raises as the gap requires.
    """
    pot = get_potential(name)
    energy, cutoff, params = generic_energy(pot.kernel, BUILTIN.get(pot.kernel))
    pv = dict(zip(params, [sp.Rational(v.numerator, v.denominator) for _, v in pot.params]))
    rc = sp.nsimplify(cutoff.subs(UNITS).subs(pv))
    k = pair_kernel(pot)
    xis = np.concatenate([rng.uniform(1e-12, 0.3, 12), [1e-12, 1e-10, 1e-6, 0.0, -0.1]])
    got = np.array([k.pair(x) for x in xis])
    derivs = [energy, sp.diff(energy, r), sp.diff(energy, r, 2), sp.diff(energy, r, 3)]
    derivs = [e.subs(UNITS).subs(pv) for e in derivs]
    for i, x in enumerate(xis):
        rx = rc - sp.Float(x, 40)
        with mp.workdps(30):
            gm = k.pair_mp(mp.mpf(x))
        for j, e in enumerate(derivs):
            want = 0.0 if x <= 0 else float(sp.N(e.subs(r, rx), 30))
            scale = 0.0 if x <= 0 else _term_scale(e, rx)
            assert abs(got[i, j] - want) <= 1e-13 * abs(want) + 4e-16 * scale + 1e-300, (name, x, j)
            assert abs(float(gm[j]) - want) <= 1e-15 * abs(want) + 1e-28 * scale + 1e-300, (name, x, j, "mp")


@pytest.mark.parametrize("name", ["hertz", "hooke", "wca", "powerlaw:5/2", "powerlaw:6", "lj:2.5", "lj:5"])
def test_pair_stiffness_is_pairs_dphi_and_ddphi(name, rng):
    """``pair_stiffness`` (the stiffness blocks' kernel) gives pair's (dphi, ddphi): the same bits where its CSE is
    the same, within 4 ulps of the largest term otherwise, zero where xi <= 0, NaN for NaN, over the whole range."""
    k = pair_kernel(get_potential(name))
    xi = np.concatenate([rng.uniform(-0.2, 0.4, 400), 10.0 ** -np.arange(1, 300, 7), [0.0, -0.0, 5e-324, -1e300]])
    full, stiff = k.pair(xi), k.stiffness(xi)
    for a, b in zip(full[1:3], stiff):
        assert b.shape == xi.shape and b.dtype == np.float64
        np.testing.assert_allclose(b, a, rtol=8 * np.finfo(float).eps, atol=0)
        assert np.all(b[xi <= 0] == 0)
    nan = np.array([np.nan])
    for a, b in zip(k.pair(nan)[1:3], k.stiffness(nan)):
        np.testing.assert_array_equal(a, b)
    assert all(np.shape(x) == () for x in k.stiffness(0.05))


def test_committed_kernels_are_current():
    res = subprocess.run([sys.executable, "-m", "yieldphonon", "codegen", "--check"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr


@pytest.fixture
def gen_copy(tmp_path):
    d = tmp_path / "gen"
    shutil.copytree(targets.GENERATED, d, ignore=shutil.ignore_patterns("__pycache__"))
    assert targets.check(d) == []
    return d


def test_check_detects_a_changed_constant(gen_copy, monkeypatch):
    """Any change that alters a generated module fails the check (here the degeneracy threshold)."""
    import yieldphonon.codegen.kernels as K

    orig = K._vec2

    def shifted(L, w):
        return [e.subs(sp.Float(1e-13), sp.Float(2e-13)) for e in orig(L, w)]

    monkeypatch.setattr(K, "_vec2", shifted)
    assert any("eig2x2" in p and "stale" in p for p in targets.check(gen_copy))


def test_check_detects_another_sympy_version(gen_copy, monkeypatch):
    monkeypatch.setattr(sp, "__version__", "9.9.9")
    assert any("stale" in p for p in targets.check(gen_copy))


def test_check_detects_edited_missing_and_extra(gen_copy):
    p = gen_copy / "pair_hertz.py"
    p.write_text(p.read_text().replace("(3/2)", "(3/2.000001)", 1))
    (gen_copy / "pair_wca.py").unlink()
    (gen_copy / "hertz.py").write_text("x = 1\n")
    probs = targets.check(gen_copy)
    assert any("pair_hertz.py: edited by hand" in x for x in probs)
    assert any("pair_wca.py: missing" in x for x in probs)
    assert any("hertz.py: not a generated target" in x for x in probs)


LJ = ("lj25", "4*kappa*((d/r)**12-(d/r)**6)", "5*d/2")


def _fresh(monkeypatch, cache):
    import yieldphonon.model.kernels as MK

    monkeypatch.setenv("YIELDPHONON_CACHE", str(cache))
    monkeypatch.setattr(MK, "_REGISTRY", {})
    for n in [n for n in sys.modules if n.startswith("yieldphonon_user_kernels")]:
        monkeypatch.delitem(sys.modules, n)


def test_user_kernels_compiled_once_then_loaded_without_sympy(tmp_path, monkeypatch):
    _fresh(monkeypatch, tmp_path)
    import yieldphonon

    pot = custom(*LJ, spacing="2**(1/6)*d - d/10")
    m = yieldphonon.Model("triangular", pot)
    files = sorted((tmp_path / "kernels").glob("yp_lj25_*.py"))
    assert len(files) == 2 and all(stat.S_IMODE(os.stat(f).st_mode) == 0o600 for f in files)
    code = ("import sys, yieldphonon as yp\n"
            f"pot = yp.custom({LJ[0]!r}, {LJ[1]!r}, {LJ[2]!r}, spacing='2**(1/6)*d - d/10')\n"
            "m = yp.Model('triangular', pot); print(yp.continuum_yield(m).gamma_c, 'sympy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ, "YIELDPHONON_CACHE": str(tmp_path)}).stdout.split()
    lj = yieldphonon.continuum_yield(Model("triangular", "lj:2.5")).gamma_c
    assert abs(float(out[0]) - lj) < 1e-14 and out[1] == "False"  # the shift does not change gamma_c
    assert abs(yieldphonon.continuum_yield(m).gamma_c - lj) < 1e-14


@pytest.mark.parametrize("attack", ["tamper", "foreign_writable", "garbage"])
def test_user_kernel_cache_is_not_trusted_blindly(tmp_path, monkeypatch, attack):
    _fresh(monkeypatch, tmp_path)
    import yieldphonon
    import yieldphonon.model.kernels as MK

    pot = custom(*LJ)
    yieldphonon.Model("triangular", pot, spacing=1.0)
    f = tmp_path / "kernels" / f"{user_module_name(pot)}.py"
    marker = tmp_path / "PWNED"
    if attack == "tamper":  # a valid-looking module that would run code on import
        f.write_text(f.read_text() + f"\nopen({str(marker)!r}, 'w').write('x')\n")
    elif attack == "foreign_writable":
        os.chmod(f, 0o666)
    else:
        f.write_text("garbage (((")
    _fresh(monkeypatch, tmp_path)
    assert MK._load_cached(pot) is None
    yieldphonon.Model("triangular", pot, spacing=1.0)  # recompiled, not imported
    assert not marker.exists()


def test_unwritable_cache_is_a_warning_and_memory(tmp_path, monkeypatch, caplog):
    f = tmp_path / "file"
    f.write_text("")
    _fresh(monkeypatch, f)  # YIELDPHONON_CACHE is a file
    import yieldphonon

    pot = custom("memonly", "kappa*(d - r)**3/3", "d", exponent=2)
    with caplog.at_level("WARNING", logger="yieldphonon"):
        m = yieldphonon.Model("triangular", pot, h=0.05)
    assert "not usable" in caplog.text
    assert yieldphonon.continuum_yield(m).gamma_c > 0


def test_one_model_class_that_compiles_a_user_potential_on_first_use(tmp_path, monkeypatch):
    """Issue 19, item 3: yieldphonon.Model is yieldphonon.model.Model (one class; with_ keeps it): a user potential's
    kernels are made the first time a model uses it, and an energy no kernel can be generated from is refused by
    name (abs() and sqrt(x**2) give DiracDelta; a literal beyond the float range gave ValueError; r/0 KeyError)."""
    _fresh(monkeypatch, tmp_path)
    import yieldphonon
    import yieldphonon.model as ym
    from yieldphonon.errors import ParameterError

    assert yieldphonon.Model is ym.Model
    m = ym.Model("triangular", custom("onecls", "2*kappa*(d - r)**(5/2)/5", "d", exponent="3/2"), h=0.05)
    assert type(m.with_(h=0.04)) is ym.Model and len(list((tmp_path / "kernels").glob("yp_onecls_*.py"))) == 2
    assert abs(yieldphonon.continuum_yield(m).gamma_c - yieldphonon.continuum_yield(
        ym.Model("triangular", "hertz", h=0.05)).gamma_c) < 1e-14
    for i, energy in enumerate(["kappa*(d - r)**2/2 + sqrt((d - r)*(d - r))", "kappa*(d - r)**2/2 + abs(d - r)",
                                "kappa*(d - r)**2/2 + (1e-300**19/20)", "kappa*(d - r)**2/2 + r/0"]):
        with pytest.raises(ParameterError) as exc:
            ym.Model("triangular", custom(f"rough{i}", energy, "d"), h=0.05)
        assert exc.value.name == "energy" and "\n" not in str(exc.value), str(exc.value)
