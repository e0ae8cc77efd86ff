"""Bad input, everywhere: API and CLI.

h outside (0, 1), N < 1 or not an integer, Delta_gamma <= 0 where a distance to
yield is asked, NaN/inf, an unknown potential, an unwritable output path: a
ParameterError naming the parameter (API); on the CLI a one-line message
naming it, exit code 2, no traceback, and nothing (half-)written at the target.

Known gaps are ``xfail(strict=True)`` with the fix in ``reason``: they flip to
failures (XPASS strict) once fixed, so the marker is then removed.
"""

import contextlib
import io
import math
import os
import subprocess
import sys

import pytest

from yieldphonon.errors import ParameterError

NAN, INF = float("nan"), float("inf")


# --------------------------------------------------------------------------- #
# API
# --------------------------------------------------------------------------- #
def _api_cases():
    import yieldphonon.numeric as N
    from yieldphonon.numeric import dispersion as D
    from yieldphonon.numeric import precision as P
    from yieldphonon.numeric import vdos as V
    from yieldphonon.numeric import work_precision as W


    return [
        # h outside (0, 1) / non-finite
        ("h", lambda: N.omega2(0.1, 0.1, gamma=0.0, h=1.5), ()),
        ("h", lambda: N.eigenvectors(0.1, 0.1, gamma=0.0, h=NAN), ()),
        ("h", lambda: N.lattice_spectrum(3, 3, gamma=0.0, h=2.0), ()),
        ("h", lambda: N.gamma_c_lattice(0.0, 6), ()),
        ("h", lambda: N.gamma_c_continuum(1.0), ()),
        ("h", lambda: N.gamma_c_continuum(INF), ()),
        ("h", lambda: N.sigma_xy(0.0, h=1.0), ()),
        ("h", lambda: V.vdos(1.0, gamma=0.0, Nx=10), ()),
        ("h", lambda: D.dispersion_map(1.0, gamma=0.0), ()),
        ("h", lambda: D.angular(NAN, gamma=0.0), ()),
        ("h", lambda: D.collapse([1.0], [1e-6]), ()),
        ("h", lambda: D.coefficients(1.0), ()),
        ("h", lambda: D.exact_coefficients(0.0), ()),
        ("h", lambda: P.omega2_precise(0.1, 0.1, gamma=0.0, h=1.0), ()),
        ("h", lambda: P.omega2_checked(0.1, 0.1, gamma=0.0, h=-0.5), ()),
        ("h", lambda: P.gamma_c_precise(1.2), ()),
        ("h", lambda: W.work_precision(quick=True, h=0.0), ()),
        ("h", lambda: D.crossover_length(2.0, 1e-6),
         ()),
        # N < 1 / not an integer
        ("Nx", lambda: N.lattice_spectrum(0, 3, gamma=0.0, h=0.05), ()),
        ("Nx", lambda: N.lattice_spectrum(2.5, 3, gamma=0.0, h=0.05), ()),
        ("Nx", lambda: N.min_omega2(0, 3, 0.0, 0.05), ()),
        ("Nx", lambda: N.gamma_c_lattice(0.05, 0), ()),
        ("Nx", lambda: N.gamma_c_lattice(0.05, 2.5), ()),
        ("Ny", lambda: N.gamma_c_lattice(0.05, 6, -1), ()),
        ("Nx", lambda: N.inset_scaling(0.05, 0), ()),
        ("N", lambda: V.vdos(0.05, gamma=0.0, Nx=0), ()),
        ("N", lambda: V.vdos(0.05, gamma=0.0, Nx=2.5), ()),
        ("Nx", lambda: D.lattice_dispersion(0, h=0.05, gamma=0.0), ()),
        ("Nx", lambda: N.lattice_k(0, 3, 0.0, 0.05), ()),
        ("Nx", lambda: N.soft_mode_at_yield(0.05, 0), ()),
        ("n", lambda: D.dispersion_map(0.05, gamma=0.0, n=0), ()),
        # Delta_gamma <= 0 where a distance to yield is asked
        ("dgamma", lambda: D.collapse([0.05], [0.0]), ()),
        ("dgamma", lambda: P.omega2_precise(0.1, 0.1, dgamma=0.0, h=0.05), ()),
        ("dgamma", lambda: P.omega2_checked(0.1, 0.1, dgamma=-1e-3, h=0.05), ()),
        ("dgamma", lambda: D.crossover_length(0.05, 0.0),
         ()),
        ("dgamma", lambda: D.crossover_length(0.05, -1e-6),
         ()),
        ("dgamma", lambda: D.dgamma_error_estimate(0.05, 0.0),
         ()),
        ("dgamma", lambda: D.dgamma_error_estimate(0.05, -1e-6),
         ()),
        ("dgamma", lambda: N.inset_scaling(0.05, 6, dgamma=[0.0, 1e-6]),
         ()),
        # non-finite strain / k
        ("gamma", lambda: N.omega2(0.1, 0.1, gamma=INF, h=0.05), ()),
        ("gamma", lambda: N.sigma_xy(NAN, h=0.05), ()),
        ("dgamma", lambda: V.vdos(0.05, dgamma=NAN, Nx=10), ()),
        ("dgamma", lambda: D.along_theta_c(0.05, dgamma=INF), ()),
        ("kx", lambda: P.omega2_precise(NAN, 0.1, gamma=0.0, h=0.05), ()),
        ("kx", lambda: P.omega2_checked(INF, 0.1, gamma=0.0, h=0.05), ()),
        ("gamma", lambda: N.min_omega2(3, 3, NAN, 0.05),
         ()),
        ("k", lambda: D.along_theta_c(0.05, dgamma=1e-6, k=[NAN]),
         ()),
        ("gamma", lambda: N.reciprocal_vectors(NAN, 0.05),
         ()),
        # unknown potential
        ("potential", lambda: N.eigenvectors(0.1, 0.1, gamma=0.0, h=0.05, potential="xx"), ()),
        ("potential", lambda: N.gamma_c_continuum(0.05, "nope"), ()),
        ("potential", lambda: V.vdos(0.05, gamma=0.0, Nx=10, potential="zz"), ()),
        ("potential", lambda: P.omega2_precise(0.1, 0.1, gamma=0.0, h=0.05, potential="zz"), ()),
        ("potential", lambda: N.load("zz"), ()),
        # the precision path's own options
        ("rtol", lambda: P.omega2_checked(0.1, 0.1, gamma=0.0, h=0.05, rtol=0.0), ()),
        ("on_loss", lambda: P.omega2_checked(0.1, 0.1, gamma=0.0, h=0.05, on_loss="ignore"), ()),
        ("dps", lambda: P.omega2_precise(0.1, 0.1, gamma=0.0, h=0.05, dps=5), ()),
        ("gamma", lambda: P.omega2_precise(0.1, 0.1, gamma=0.0, dgamma=1e-6, h=0.05), ()),
    ]


_CASES = None


def _cases():
    global _CASES
    if _CASES is None:
        _CASES = _api_cases()
    return _CASES


def _params():
    out = []
    for i, (name, fn, marks) in enumerate(_cases()):
        out.append(pytest.param(i, name, id=f"{i:02d}-{name}", marks=marks))
    return out


@pytest.mark.filterwarnings("error::RuntimeWarning")
@pytest.mark.parametrize("i,name", _params())
def test_api_bad_input_raises_parameter_error(i, name):
    fn = _cases()[i][1]
    with pytest.raises(ParameterError) as exc:
        fn()
    msg = str(exc.value)
    assert exc.value.name == name or msg.startswith(name + ":"), msg
    assert "\n" not in msg


# --------------------------------------------------------------------------- #
# CLI
# --------------------------------------------------------------------------- #
def _main(argv):
    from yieldphonon import cli

    return cli.main(argv)


def _cli(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = _main(list(argv))
        except SystemExit as e:  # argparse errors
            code = e.code
    return code, out.getvalue(), err.getvalue()


CLI_CASES = [
    # series
    (("series", "--order", "0"), "order"),
    (("series", "--order", "2.5"), "--order"),
    (("series", "--potential", "nope"), "potential"),
    # yield
    (("yield", "--h", "0"), "h"),
    (("yield", "--h", "1.5"), "h"),
    (("yield", "--h", "-inf"), "--h"),
    (("yield", "--h", "0.05", "--N", "-3"), "N"),
    (("yield", "--h", "0.05", "--Nx", "4", "--Ny", "x"), "--Ny"),
    (("yield", "--h", "0.05", "--potential", "nope"), "potential"),
    # codegen
    (("codegen", "--bogus"), "unrecognized"),
    # dem
    (("dem", "--h", "1.5"), "h"),
    (("dem", "--h", "nan"), "--h"),
    (("dem", "--N", "0"), "N"),
    (("dem", "--N", "2.5"), "--N"),
    (("dem", "--potential", "nope"), "potential"),
    # vdos
    (("vdos", "--h", "1", "--gamma", "0", "--N", "10"), "h"),
    (("vdos", "--h", "0.05", "--gamma", "nan", "--N", "10"), "--gamma"),
    (("vdos", "--h", "0.05", "--gamma", "0", "--N", "0"), "--N"),
    (("vdos", "--h", "0.05", "--gamma", "0", "--N", "1.5"), "--N"),
    (("vdos", "--h", "0.05", "--gamma", "0", "--N", "10", "--potential", "nope"), "potential"),
    (("vdos", "--h", "0.05", "--gamma", "0", "--N", "10", "--bins", "0"), "--bins"),
    # dispersion
    (("dispersion", "line", "--h", "1.2", "--dgamma", "1e-6"), "h"),
    (("dispersion", "line", "--h", "0.05", "--dgamma", "inf"), "--dgamma"),
    (("dispersion", "map", "--h", "0.05", "--gamma", "0", "--n", "0"), "n"),
    (("dispersion", "collapse", "--dgammas", "0"), "dgamma"),
    (("dispersion", "collapse", "--hs", "1.5"), "h"),
    (("dispersion", "angle", "--h", "0.05", "--gamma", "0", "--potential", "nope"), "potential"),
    # report
    (("report", "precision", "--h", "1.5"), "h"),
    (("report", "precision", "--h", "nan"), "--h"),
    (("report",), "required"),
]


@pytest.mark.parametrize("argv,word", CLI_CASES, ids=[" ".join(a) for a, _ in CLI_CASES])
def test_cli_bad_input_one_line_exit_2(argv, word):
    code, out, err = _cli(argv)
    assert code == 2, (code, out, err)
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and word in lines[0], err


def _blocked(tmp_path):
    """A path whose parent is a regular file: unwritable for any user (root included)."""
    f = tmp_path / "plainfile"
    f.write_text("x")
    return f


OUT_CASES = [
    ("vdos", lambda o: ("vdos", "--h", "0.05", "--gamma", "0", "--N", "10", "--out", o), "x.npz"),
    ("dispersion", lambda o: ("dispersion", "line", "--h", "0.05", "--dgamma", "1e-6", "--k", "0.1", "--out", o), "x.npz"),
    ("dem", lambda o: ("dem", "--h", "0.05", "--N", "3", "--gamma-end", "0.01", "--out", o), "x.csv"),
    ("report", lambda o: ("report", "precision", "--quick", "--out", o), "dir"),
]


@pytest.mark.parametrize("cmd,make,leaf", OUT_CASES, ids=[c[0] for c in OUT_CASES])
def test_cli_unwritable_out(cmd, make, leaf, tmp_path):
    target = os.path.join(str(_blocked(tmp_path)), leaf)
    code, out, err = _cli(make(target))
    assert code == 2 and "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "--out" in lines[0], err
    assert not os.path.exists(target)
    missing = os.path.join(str(tmp_path), "no", "such", "dir", leaf)
    if cmd != "report":  # report creates DIR (and its parents) when it can
        code, _, err = _cli(make(missing))
        assert code == 2 and "--out" in err and not os.path.exists(missing)


@pytest.mark.parametrize("argv", [
    ("vdos", "--h", "0.05", "--gamma", "0", "--N", "0"),
    ("dispersion", "collapse", "--dgammas", "0"),
    ("dem", "--h", "1.5"),
], ids=["vdos", "dispersion", "dem"])
def test_nothing_half_written_on_bad_input(argv, tmp_path):
    target = tmp_path / ("x.csv" if argv[0] == "dem" else "x.npz")
    code, _, err = _cli((*argv, "--out", str(target)))
    assert code == 2 and "Traceback" not in err
    assert os.listdir(tmp_path) == []  # neither the target nor a temporary


def test_report_out_dir_nothing_left_on_bad_input(tmp_path):
    out = tmp_path / "rep"
    code, _, err = _cli(("report", "precision", "--h", "2", "--out", str(out)))
    assert code == 2 and not out.exists()


def test_report_is_a_subcommand_of_main():
    from yieldphonon import cli

    e = io.StringIO()
    with contextlib.redirect_stderr(e):
        code = cli.main(["report", "precision", "--h", "2"])
    assert code == 2 and "--h" in e.getvalue()


def test_subprocess_no_traceback():
    """The real process: one line on stderr, exit 2 (a sample; the rest run in-process above)."""
    for argv in (("yield", "--h", "1.5"), ("vdos", "--h", "0.05", "--gamma", "0", "--N", "0")):
        r = subprocess.run([sys.executable, "-m", "yieldphonon", *argv], capture_output=True, text=True, check=False)
        assert r.returncode == 2 and "Traceback" not in r.stderr
        assert len(r.stderr.strip().splitlines()) == 1


def test_valid_edge_input_is_not_rejected():
    """The checks are not over-eager: extreme but valid input gives finite numbers."""
    import numpy as np

    import yieldphonon.numeric as N

    for h in (1e-5, 0.3):
        wm, wp = N.omega2(1e-8, 1e-8, gamma=0.0, h=h)
        assert np.isfinite([wm, wp]).all()
    assert math.isfinite(N.gamma_c_continuum(1e-5).gamma_c)
