"""The paper, once: its equation numbers and its printed coefficients (no SymPy, no floats typed in).

*Anomalous phonon dispersion near yielding in athermal crystals* (Nakai, Otsuki,
Saitoh, Katsuragi), ``/work/shared/paper/anomalous-phonon-dispersion-near-yielding.tex``.

Equation numbers
----------------
:data:`EQUATIONS` lists every numbered equation in the order of the LaTeX
source: the main text (1)-(9), then the End Matter after ``\\appendix``,
which revtex numbers (A1), (A2), ... Each ``equation`` is one number (a
``split`` inside it too), each row of an ``align`` one number (none here
carries ``\\nonumber``). Labelled equations are keyed by their label
(``eqmain:O4``), unlabelled ones by a name of this module (``dtheta2_Omega2``).
The list was counted from the source and is checked against it by
``tests/reports/test_paper.py`` whenever the .tex is present.

Printed coefficients
--------------------
:data:`PRINTED` holds the End Matter's coefficients as exact expressions in
the safe syntax of :mod:`yieldphonon.expressions` (``Gamma`` is the gamma
function), keyed like the series data (:mod:`yieldphonon.numeric.series`) by
quantity and power of h, with m = d = kappa = 1. They are parsed, never
executed: :func:`printed` gives the checked :class:`~yieldphonon.expressions.Expr`,
:func:`printed_value` its value to any number of digits (mpmath), and
``tests/reports/test_paper.py`` proves each equal to the derived series
exactly (SymPy).
"""

from __future__ import annotations

import re
from fractions import Fraction
from functools import lru_cache
from typing import Any

__all__ = ["EQUATIONS", "NUMBER", "eq", "eq_ref", "PRINTED", "PRINTED_EQUATION", "printed", "printed_value",
           "series_comparison", "TEX_NAME", "CAPTIONS"]

TEX_NAME = "anomalous-phonon-dispersion-near-yielding.tex"

EQUATIONS = (
    # main text
    ("1", "eqmain:positions", "reference bond vectors of the six neighbours"),
    ("2", "eqmain:stress", "shear stress (virial formula)"),
    ("3", "eqmain:eom_perturbation", "linearised equation of motion"),
    ("4", "eqmain:Kpq", "Hertz bond stiffness K_pq"),
    ("5", "eom_representative", "equation of motion of particle 0"),
    ("6", "eqmain:plane_wave", "plane wave"),
    ("7", "eqmain:eigenvalue_equation", "eigenvalue equation, Lambda(k)"),
    ("8", "eqmain:eigenvalue", "omega_+-^2"),
    ("9", "eqmain:eigenvector", "eigenvectors"),
    # End Matter (after \appendix)
    ("A1", "eqmain:eom_dem", "DEM equation of motion (Hertz + Tsuji damping)"),
    ("A2", "dem_stress", "DEM stress"),
    ("A3", "lambda_small_k", "Lambda ~ Lambda_2 k^2 - Lambda_4 k^4"),
    ("A4", "eqmain:expansion_k", "omega_-^2 = Omega_2 k^2 + Omega_4 k^4"),
    ("A5", "eqmain:Omega2", "Omega_2 = det Lambda_2 / tr Lambda_2"),
    ("A6", "eqmain:Omega4", "Omega_4"),
    ("A7", "eqmain:lambda_0", "det Lambda_2 = 0 at (theta_c, gamma_c)"),
    ("A8", "eqmain:lambda_theta_0", "d_theta det Lambda_2 = 0 at (theta_c, gamma_c)"),
    ("A9", "lambda2_ABC", "Lambda_2 = A + B cos 2theta + C sin 2theta"),
    ("A10", "A_ab", "A_ab"),
    ("A11", "B_ab", "B_ab"),
    ("A12", "C_ab", "C_ab"),
    ("A13", "det_lambda2_fourier", "det Lambda_2 in cos/sin of 2theta, 4theta"),
    ("A14", "dtheta_det_lambda2_fourier", "d_theta det Lambda_2"),
    ("A15", "eqmain:lambda_expansion", "det Lambda_2 as a quartic in chi = tan theta"),
    ("A16", "eqmain:lambda_theta_expansion", "d_theta det Lambda_2 as a quartic in chi"),
    ("A17", "eqmain:gammac_expansion", "gamma_c(h) series"),
    ("A18", "eqmain:thetac_expansion", "theta_c(h) series"),
    ("A19", "eqmain:lambda_expansion_yielding", "omega_-^2 near yield"),
    ("A20", "eqmain:O2g", "d_gamma Omega_2 at yield"),
    ("A21", "dtheta2_Omega2", "d_theta^2 Omega_2 at yield"),
    ("A22", "eqmain:O4", "Omega_4 at yield"),
    ("A23", "eqmain:scaled_omega", "scaled dispersion along theta_c"),
    ("A24", "eqmain:omega2_yielding", "omega_-^2 at gamma_c near theta_c"),
    ("A25", "ellipse_area", "area of C1^2 x^2 + C2^4 y^4 < C3^2"),
    ("A26", "S_omega", "S(omega)"),
    ("A27", "eqmain:analytical_vdos", "D(omega) ~ omega^{1/2}"),
)
"""(number, key, what): every numbered equation of the paper in source order."""

NUMBER = {key: num for num, key, _ in EQUATIONS}
"""Key (a LaTeX label, or this module's name of an unlabelled equation) -> printed number ("A23")."""


def eq(key) -> str:
    """The printed number of an equation, ``"A23"`` for ``"eqmain:scaled_omega"`` (or ``"scaled_omega"``)."""
    k = key if key in NUMBER else f"eqmain:{key}"
    try:
        return NUMBER[k]
    except KeyError:
        raise KeyError(f"no equation {key!r} in the paper (known: {', '.join(NUMBER)})") from None


_LABEL_IN_PARENS = re.compile(r"\(eqmain:(\w+)\)")
_LABEL = re.compile(r"\beqmain:(\w+)")


def printed_refs(text: str) -> str:
    """``text`` with every LaTeX label of the paper as the reader sees it: ``(eqmain:gammac_expansion)`` becomes
    ``(A17)``, a bare ``eqmain:stress`` becomes ``Eq. (2)`` (a label the paper does not have is left as it is)."""
    def number(m, fmt):
        try:
            return fmt.format(eq("eqmain:" + m.group(1)))
        except KeyError:
            return m.group(0)

    text = _LABEL_IN_PARENS.sub(lambda m: number(m, "({})"), text)
    return _LABEL.sub(lambda m: number(m, "Eq. ({})"), text)


def eq_ref(*keys) -> str:
    """``"Eq. (A23)"`` or ``"Eqs. (A20), (A22)"`` (for legends and the report)."""
    nums = ", ".join(f"({eq(k)})" for k in keys)
    return f"Eq{'s' if len(keys) > 1 else ''}. {nums}"


# The End Matter's printed coefficients of c h^power (m = d = kappa = 1), as typeset.
PRINTED = {
    "gamma_c": {"1": "4/sqrt(3)", "2": "-2/sqrt(3)", "3": "-752*sqrt(3)/243",
                "4": "-(11128*sqrt(3) + 65536*sqrt(6))/2187"},
    "theta_c": {"0": "pi/2", "1": "16*sqrt(3)/(9*sqrt(2))", "2": "(128*sqrt(3) - 242*sqrt(6))/81"},
    "dgamma_Omega2": {"-3/2": "-sqrt(3/2)*243/4096"},
    "dtheta2_Omega2": {"1/2": "9/4"},
    "Omega4": {"5/2": "1"},
    "vdos_prefactor": {"-7/8": "sqrt(3)*Gamma(1/4)/(12*sqrt(2)*pi**(3/2)*Gamma(3/4))"},
}

PRINTED_EQUATION = {"gamma_c": "eqmain:gammac_expansion", "theta_c": "eqmain:thetac_expansion",
                    "dgamma_Omega2": "eqmain:O2g", "dtheta2_Omega2": "dtheta2_Omega2", "Omega4": "eqmain:O4",
                    "vdos_prefactor": "eqmain:analytical_vdos"}
"""Where each printed series stands (keys of :data:`EQUATIONS`)."""

CAPTIONS: dict[str, dict[str, Any]] = {
    "fig2": {"h": 0.05, "N": 6},
    "fig3": {"h": 0.05, "dgamma_map": (1e-4, 1e-8), "N_vdos": 4000},
    "fig4": {"collapse_powers": ("2", "11/4"), "crossover": 1},
    "fig5": {"spacing": "2**(1/6) - 1/10", "crossover": 1},
}
"""Numbers the figure captions state (the crossovers are the captions' "~ 1")."""


@lru_cache(maxsize=None)
def printed(name, power):
    """The printed coefficient of h^power in ``name`` as a checked expression (None if the paper prints none)."""
    from yieldphonon.expressions import parse

    text = PRINTED.get(name, {}).get(str(power))
    if text is None:
        return None
    return parse(text, name=f"printed {name} h^{power}", functions=("Gamma",))


def printed_value(name, power, dps=30):
    """The printed coefficient as an mpmath number to ``dps`` digits (None if not printed)."""
    import mpmath as mp

    e = printed(name, power)
    if e is None:
        return None
    from yieldphonon.expressions import evaluate_mp

    with mp.workdps(dps):
        return +evaluate_mp(e)


def _series_value(exact, dps):
    """The committed exact series coefficient (SymPy's print, ``gamma(`` = Gamma) to ``dps`` digits, parsed as data."""
    import mpmath as mp

    from yieldphonon.expressions import evaluate_mp, parse

    e = parse(str(exact).replace("gamma(", "Gamma("), name="series coefficient", functions=("Gamma",))
    with mp.workdps(dps):
        return +evaluate_mp(e)


def series_comparison(potential="hertz", dps=30):
    """Every committed series term against the paper, at ``dps`` digits.

    Returns
    -------
    list of dict
        ``name``, ``power`` (text, e.g. ``"-3/2"``), ``exact`` (the derived
        coefficient), ``value`` (float), ``printed`` (the paper's text or None),
        ``equation`` (its number), ``status`` (``"equal"`` to ``dps`` digits,
        ``"differs"`` or ``"beyond the paper"``) and ``difference`` (relative,
        at ``dps`` digits; None beyond the paper).
    """
    import mpmath as mp

    from yieldphonon.numeric import series

    table = series.table(potential)
    if table is None:
        return []
    rows = []
    for name, terms in table.items():
        for p, q, exact, value in terms:
            pw = str(Fraction(p, q))
            text = PRINTED.get(name, {}).get(pw) if potential == "hertz" else None
            row = {"name": name, "power": pw, "exact": exact, "value": float(value), "printed": text,
                   "equation": eq(PRINTED_EQUATION[name]) if name in PRINTED_EQUATION else None}
            if text is None:
                row.update(status="beyond the paper", difference=None)
            else:
                with mp.workdps(dps + 10):
                    a, b = _series_value(exact, dps + 10), printed_value(name, pw, dps + 10)
                    rel = abs(a - b) / max(abs(b), mp.mpf(1) if b == 0 else abs(b))
                    ok = rel < mp.mpf(10) ** (-dps)
                row.update(status="equal" if ok else "differs", difference=float(rel))
            rows.append(row)
    return rows
