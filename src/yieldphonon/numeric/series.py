"""The exact h-series of the paper's yield point as data (no SymPy).

``numeric/_generated/series_<potential>.py`` is written by ``yieldphonon
codegen`` from :func:`yieldphonon.symbolic.yielding.yield_series`; each entry
is ``(p, q, exact coefficient, float)`` for a term c h^(p/q), m = d = kappa = 1,
for the paper's crystal loaded in the positive sense (the negative sense is
its mirror image: gamma_c -> -gamma_c, theta_c -> pi - theta_c, the
prefactors unchanged). The scaling powers of the collapse (eqmain:scaled_omega:
h^{11/4} and h^2 for Hertz) are derived from the leading powers here, not
typed in.
"""

from __future__ import annotations

import importlib
from fractions import Fraction
from functools import lru_cache
from typing import Any

from yieldphonon.errors import ParameterError

__all__ = ["SERIES3D_CASES", "table", "table3d", "evaluate", "leading", "collapse_powers", "for_model"]


@lru_cache(maxsize=None)
def table(potential="hertz") -> Any:  # dict[str, list[tuple[int, int, str, float]]] or None (Any: see evaluate)
    """``{name: [(p, q, exact, value), ...]}`` for a potential name, or None if no series data is committed."""
    if not isinstance(potential, str) or not potential.isidentifier():
        return None
    try:
        return importlib.import_module(f"yieldphonon.numeric._generated.series_{potential}").SERIES
    except ImportError:
        return None


SERIES3D_CASES = {"x=[1-10],y=[111] +": ("x=[1-10],y=[111]", "positive"),
                  "x=[11-2],y=[111] +": ("x=[11-2],y=[111]", "positive"),
                  "x=[11-2],y=[111] -": ("x=[11-2],y=[111]", "negative"),
                  "cube axes +": ("x=[100],y=[010]", "positive")}
"""The fcc cases of the committed 3D series: label -> (orientation, sense) (the README's table)."""


@lru_cache(maxsize=None)
def table3d() -> Any:  # dict[str, dict[str, list[tuple[int, int, str, float]]]] or None
    """``{case: {name: [(p, q, exact, value), ...]}}`` of the committed 3D series of fcc Hertz (order 1; the
    cases of :data:`SERIES3D_CASES`), or None if none is committed."""
    try:
        return importlib.import_module("yieldphonon.numeric._generated.series3d_fcc").SERIES3D
    except ImportError:
        return None


def for_model(model) -> dict[str, list[tuple[int, int, str, float]]] | None:
    """The series table of a model of the paper's family (:attr:`Model.is_paper_family`), else None."""
    if not model.is_paper_family:
        return None
    return table(model.potential.name)


def _rows(potential) -> dict[str, list[tuple[int, int, str, float]]]:
    """The committed table of ``potential``, or ParameterError naming it (there is none for it)."""
    rows = table(potential)
    if rows is None:
        raise ParameterError("potential", f"no committed h-series for {potential!r} (the paper's family: hertz; "
                                          "other power laws: yieldphonon series derives them)")
    return rows


def evaluate(name, h, potential="hertz", terms=None, sense=1) -> float:
    """The truncated series ``name`` at ``h`` (first ``terms`` terms; all by default), for the loading ``sense``."""
    import math

    rows = _rows(potential)[name]
    val = sum(c * h ** (p / q) for p, q, _, c in rows[: terms if terms is not None else len(rows)])
    if sense < 0 and name == "gamma_c":
        return -val
    if sense < 0 and name == "theta_c":
        return math.pi - val
    return val


def leading(name, potential="hertz") -> tuple[float, float]:
    """(coefficient, power) of the first term of ``name``."""
    p, q, _, c = _rows(potential)[name][0]
    return c, p / q


def collapse_powers(potential="hertz") -> tuple[Fraction, Fraction]:
    """(x power, y power) of the collapse x = k Delta_gamma^{-1/2} h^px, y = omega_- Delta_gamma^{-1} h^py.

    With -d_gamma Omega_2 ~ h^lg and Omega_4 ~ h^l4 (leading powers),
    omega_-^2 ~ A h^lg Dg k^2 + B h^l4 k^4 collapses for px = (l4 - lg)/2 and
    py = l4/2 - lg (Fraction objects; (2, 11/4) for Hertz).
    """
    rows = _rows(potential)
    lg = Fraction(rows["dgamma_Omega2"][0][0], rows["dgamma_Omega2"][0][1])
    l4 = Fraction(rows["Omega4"][0][0], rows["Omega4"][0][1])
    return (l4 - lg) / 2, l4 / 2 - lg
