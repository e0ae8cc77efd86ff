"""Import hygiene: the numeric layer (and its CLI commands) never import SymPy."""

import subprocess
import sys


def _run(code):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()


def test_numeric_does_not_import_sympy():
    out = _run(
        "import sys, yieldphonon, yieldphonon.numeric as N, yieldphonon.numeric.dem;"
        "N.omega2(0.1, 0.2, gamma=0.0, h=0.05); N.gamma_c_lattice(0.05, 6); N.gamma_c_continuum(0.05, precise=True);"
        "print('sympy' in sys.modules)"
    )
    assert out == "False"


def test_numeric_cli_commands_do_not_import_sympy():
    out = _run(
        "import sys, io, contextlib; from yieldphonon.cli import main;"
        "f = io.StringIO();\n"
        "with contextlib.redirect_stdout(f): rc = main(['yield', '--h', '0.05', '--N', '6', '--json'])\n"
        "print(rc, 'sympy' in sys.modules)"
    )
    assert out == "0 False"
