"""reports/paper.py: the printed coefficients equal the derived series exactly; the equation numbers are the .tex's.

The .tex is read from ``../shared/paper`` next to the repository. Its numbered
equations are also committed as ``tests/data/paper_equations.json`` (extracted by
:func:`_numbered_equations`, with the source's sha256): where the source is present
the extract is re-derived and must match; where it is not (a clone elsewhere) the
table is checked against the committed extract, so the test never skips.
"""

from __future__ import annotations

import re
from fractions import Fraction
from pathlib import Path

import pytest

from yieldphonon.reports import paper

TEX = Path(__file__).resolve().parents[2].parent / "shared" / "paper" / paper.TEX_NAME
EXTRACT = Path(__file__).resolve().parents[1] / "data" / "paper_equations.json"


def test_printed_coefficients_equal_the_derived_series_exactly():
    """Every coefficient the End Matter prints, against the committed series, as exact SymPy numbers."""
    sp = pytest.importorskip("sympy")
    from yieldphonon.numeric import series
    from yieldphonon.symbolic.expr import coefficient, to_sympy

    table = series.table("hertz")
    compared = 0
    for name, terms in paper.PRINTED.items():
        by_power = {str(Fraction(p, q)): exact for p, q, exact, _ in table[name]}
        for power, text in terms.items():
            derived = coefficient(by_power[power])
            printed = to_sympy(paper.printed(name, power), {})
            assert sp.simplify(derived - printed) == 0, (name, power, derived, printed)
            compared += 1
    assert compared == 11  # 4 + 3 + 1 + 1 + 1 + 1 terms printed


def test_printed_coefficients_are_parsed_not_executed():
    from yieldphonon.expressions import Expr

    for name, terms in paper.PRINTED.items():
        for power in terms:
            e = paper.printed(name, power)
            assert isinstance(e, Expr) and not e.names  # pure numbers, no free names
    assert paper.printed("gamma_c", "5") is None


def test_series_comparison_rows():
    rows = paper.series_comparison()
    assert sum(r["status"] == "equal" for r in rows) == 11
    assert not [r for r in rows if r["status"] == "differs"]
    assert {r["equation"] for r in rows} == {"A17", "A18", "A20", "A21", "A22", "A27"}
    assert all(r["difference"] < 1e-30 for r in rows if r["status"] == "equal")


def test_eq_helpers():
    assert paper.eq("eqmain:scaled_omega") == "A23" == paper.eq("scaled_omega")
    assert paper.eq_ref("eqmain:stress") == "Eq. (2)"
    assert paper.eq_ref("eqmain:O2g", "eqmain:O4") == "Eqs. (A20), (A22)"
    with pytest.raises(KeyError):
        paper.eq("eqmain:nope")
    nums = [n for n, _, _ in paper.EQUATIONS]
    assert nums == [str(i) for i in range(1, 10)] + [f"A{i}" for i in range(1, 28)]


def _numbered_equations(tex):
    """(number, [labels]) of every numbered equation of the LaTeX source, in order (an independent count)."""
    tex = re.sub(r"(?<!\\)%.*", "", tex)
    app = tex.find("\\appendix")
    env = re.compile(r"\\begin\{(equation|align|gather|multline|eqnarray)(\*?)\}(.*?)\\end\{\1\2\}", re.S)
    main = appendix = 0
    out = []
    for m in env.finditer(tex):
        kind, star, body = m.groups()
        if star:
            continue
        if kind in ("equation", "multline"):
            rows = [body]
        else:  # split rows at \\ outside nested environments (split, cases, ...)
            rows, cur, depth, i = [], "", 0, 0
            while i < len(body):
                if body.startswith("\\begin{", i):
                    depth += 1
                elif body.startswith("\\end{", i):
                    depth -= 1
                if body.startswith("\\\\", i) and depth == 0:
                    rows.append(cur)
                    cur, i = "", i + 2
                    continue
                cur += body[i]
                i += 1
            rows.append(cur)
            rows = [r for r in rows if r.strip()]
        for r in rows:
            if "\\nonumber" in r or "\\notag" in r:
                continue
            if app >= 0 and m.start() > app:
                appendix += 1
                num = f"A{appendix}"
            else:
                main += 1
                num = str(main)
            out.append((num, re.findall(r"\\label\{([^}]*)\}", r)))
    return out


def _extract():
    import hashlib
    import json

    data = json.loads(EXTRACT.read_text())
    if TEX.exists():  # re-derive from the source: the committed extract must be what it gives
        text = TEX.read_text()
        assert data["sha256"] == hashlib.sha256(text.encode()).hexdigest(), "the paper's source changed"
        assert [[n, l] for n, l in _numbered_equations(text)] == data["equations"]
        assert sorted(set(re.findall(r"\\eqref\{(eqmain:[^}]*)\}", text))) == data["eqrefs"]
    return [(n, l) for n, l in data["equations"]], set(data["eqrefs"])


def test_equation_numbers_match_the_tex():
    found, refs = _extract()
    assert [n for n, _ in found] == [n for n, _, _ in paper.EQUATIONS]
    for (num, labels), (num2, key, _) in zip(found, paper.EQUATIONS):
        assert num == num2
        if labels:
            assert labels == [key], (num, labels, key)
        else:
            assert not key.startswith("eqmain:"), (num, key)
    assert refs <= set(paper.NUMBER)  # every label the text refers to is numbered


def test_user_facing_text_prints_the_papers_equation_numbers():
    """Labels are the source's names; a reader sees (A17), Eq. (2): the series table, every --help and help(yp)."""
    import subprocess
    import sys

    import yieldphonon as yp
    from yieldphonon.reports.paper import printed_refs

    assert printed_refs("gamma_c (eqmain:gammac_expansion); eqmain:stress; eqmain:nothing") == \
        "gamma_c (A17); Eq. (2); eqmain:nothing"
    assert "eqmain:" not in yp.__doc__
    for cmd in ([], ["yield"], ["vdos"], ["dispersion"], ["crystal"], ["series"], ["dem"], ["sweep"], ["reproduce"]):
        out = subprocess.run([sys.executable, "-m", "yieldphonon", *cmd, "--help"], capture_output=True, text=True,
                             check=True).stdout
        assert "eqmain:" not in out, cmd
