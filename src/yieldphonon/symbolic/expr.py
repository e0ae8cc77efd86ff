"""Safe expressions (:mod:`yieldphonon.expressions`) to SymPy, node by node (no ``sympify`` of text).

The checked tree of a user's text is rebuilt from SymPy constructors:
numbers as exact :class:`sympy.Rational`, names as the package's symbols,
functions from a fixed table. Nothing a user or a file wrote is passed to
``sympify``, ``parse_expr`` or ``eval``.
"""

from __future__ import annotations

import sympy as sp

from yieldphonon.expressions import Expr, arith, fold, parse
from yieldphonon.symbolic import symbols as S

SYMBOLS = {"r": S.r, "d": S.d, "kappa": S.kappa, "h": S.h, "m": S.m, "gamma": S.gamma}
FUNCTIONS = {"sqrt": sp.sqrt, "exp": sp.exp, "log": sp.log, "sin": sp.sin, "cos": sp.cos, "tan": sp.tan,
             "sinh": sp.sinh, "cosh": sp.cosh, "tanh": sp.tanh, "atan": sp.atan, "Gamma": sp.gamma}


def _build(node, symbols):
    return fold(node, lambda q: sp.Rational(q.numerator, q.denominator), lambda c: sp.pi if c == "pi" else sp.E,
                lambda n: symbols[n], lambda f, x: FUNCTIONS[f](x), arith)


def to_sympy(expr, symbols=None) -> sp.Expr:
    """The SymPy expression of a checked :class:`~yieldphonon.expressions.Expr` (or text, checked first).

    Parameters
    ----------
    expr : Expr or str or number
    symbols : dict, optional
        Name -> SymPy symbol; default the package's (r, d, kappa, h, m, gamma).
    """
    table = SYMBOLS if symbols is None else symbols
    if not isinstance(expr, Expr):
        expr = parse(expr, tuple(table))
    return _build(expr.node, table)


def coefficient(text) -> sp.Expr:
    """An exact series coefficient written by :func:`sympy.sstr` (units kappa, d, m and Gamma allowed).

    SymPy prints the Gamma function as ``gamma(...)``; it is read as Gamma here
    (the strain symbol never appears in a coefficient).
    """
    e = parse(str(text).replace("gamma(", "Gamma("), ("kappa", "d", "m"), name="series coefficient",
              functions=("Gamma",))
    return _build(e.node, SYMBOLS)
