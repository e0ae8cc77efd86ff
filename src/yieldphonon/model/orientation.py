"""Orientation of the crystal in the lab frame: lab coordinates = Q @ crystal coordinates.

2D: an angle in degrees (the crystal rotated by it against the lab x axis).
3D: Miller directions of the crystal frame (cube axes for the cubic lattices)
that lie along lab axes, ``"x=[1-10],y=[111]"`` (any two of x, y, z;
right-handed, the third completes it). Entries of Q are exact expressions
(``1/sqrt(2)``), so the symbolic layer can use them exactly.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property

import numpy as np

from yieldphonon.errors import ParameterError
from yieldphonon.expressions import Expr, evaluate, parse, parse_number

__all__ = ["Orientation", "parse_orientation"]


@dataclass(frozen=True)
class Orientation:
    """A rotation from the crystal frame to the lab frame.

    Attributes
    ----------
    label : str
        As given (``"0"``, ``"30"`` degrees, ``"x=[1-10],y=[111]"``).
    matrix : tuple of tuple of Expr
        Q (rows: the lab axes in crystal coordinates), exact.
    angle : Fraction or None
        2D: the angle in degrees.
    miller : dict or None
        3D: {"x": (1, -1, 0), ...} as given and completed.
    """

    label: str
    matrix: tuple
    angle: Fraction | None = None
    miller: tuple | None = None

    @cached_property
    def Q(self) -> np.ndarray:
        """The rotation as floats, shape (dim, dim)."""
        return np.array([[evaluate(x) for x in row] for row in self.matrix])

    @property
    def dim(self) -> int:
        return len(self.matrix)

    @property
    def is_identity(self) -> bool:
        return bool(np.array_equal(self.Q, np.eye(self.dim)))


def _angle(deg: Fraction) -> Orientation:
    # exact cos/sin for multiples of 30 and 45 degrees come out of SymPy later; here strings
    t = f"pi*({deg.numerator})/({180 * deg.denominator})"
    c, s = f"cos({t})", f"sin({t})"
    if deg % 360 == 0:
        c, s = "1", "0"
    m = ((parse(c), parse(f"-{s}" if s != "0" else "0")), (parse(s), parse(c)))
    label = str(deg.numerator) if deg.denominator == 1 else f"{deg.numerator}/{deg.denominator}"
    return Orientation(label=label, matrix=m, angle=deg)


_MILLER = re.compile(r"^\s*([xyz])\s*=\s*\[([^\]]*)\]\s*$")


def _indices(text, name):
    body = text.strip()
    if "," in body or " " in body:
        parts = [p for p in re.split(r"[,\s]+", body) if p]
        try:
            vals = [int(p) for p in parts]
        except ValueError:
            raise ParameterError(name, f"Miller indices must be integers, got [{text}]") from None
    else:
        vals = [int(x) for x in re.findall(r"-?\d", body)]
        if "".join(re.findall(r"-?\d", body)) != body:
            raise ParameterError(name, f"Miller indices must be digits with optional minus signs, got [{text}]")
    if len(vals) != 3:
        raise ParameterError(name, f"a 3D direction needs three Miller indices, got [{text}]")
    if any(abs(v) > 1000 for v in vals) or not any(vals):
        raise ParameterError(name, f"Miller indices must be nonzero integers of modest size, got [{text}]")
    return tuple(vals)


def _miller(text, name) -> Orientation:
    # commas may also separate indices inside brackets: split on "],"
    parts = [p.strip() + ("]" if not p.strip().endswith("]") else "") for p in re.split(r"\]\s*,", text) if p.strip()]
    axes = {}
    for p in parts:
        m = _MILLER.match(p)
        if not m:
            raise ParameterError(name, f"3D orientation must look like 'x=[1-10],y=[111]', got {text!r}")
        if m.group(1) in axes:
            raise ParameterError(name, f"axis {m.group(1)} given twice in {text!r}")
        axes[m.group(1)] = _indices(m.group(2), name)
    if len(axes) != 2:
        raise ParameterError(name, f"give exactly two of x, y, z (the third completes a right-handed frame), got {text!r}")
    order = ["x", "y", "z"]
    given = [a for a in order if a in axes]
    a, b = (np.array(axes[g]) for g in given)
    if int(a @ b) != 0:
        raise ParameterError(name, f"the directions {given[0]}=[{' '.join(map(str, axes[given[0]]))}] and "
                                   f"{given[1]}=[{' '.join(map(str, axes[given[1]]))}] are not perpendicular")
    missing = [x for x in order if x not in axes][0]
    # right-handed: x = y cross z, y = z cross x, z = x cross y
    if missing == "z":
        axes["z"] = tuple(int(v) for v in np.cross(axes["x"], axes["y"]))
    elif missing == "x":
        axes["x"] = tuple(int(v) for v in np.cross(axes["y"], axes["z"]))
    else:
        axes["y"] = tuple(int(v) for v in np.cross(axes["z"], axes["x"]))
    rows = []
    for ax in order:
        v = axes[ax]
        g = math.gcd(*[abs(x) for x in v])
        v = tuple(x // g for x in v)
        axes[ax] = v
        n2 = sum(x * x for x in v)
        rows.append(tuple(parse(f"{x}/sqrt({n2})") if x else parse("0") for x in v))
    label = ",".join(f"{ax}=[{''.join(str(x) for x in axes[ax])}]" for ax in given)
    return Orientation(label=label, matrix=tuple(rows), miller=tuple((ax, axes[ax]) for ax in order))


def parse_orientation(spec, dim, name="orientation") -> Orientation:
    """An :class:`Orientation` from a spec: None (identity), degrees (2D) or Miller text (3D).

    Examples
    --------
    >>> parse_orientation("x=[1-10],y=[111]", 3).Q.round(4).tolist()[2]
    [-0.4082, -0.4082, 0.8165]
    >>> parse_orientation(30, 2).Q.round(4).tolist()
    [[0.866, -0.5], [0.5, 0.866]]
    """
    if isinstance(spec, Orientation):
        if spec.dim != dim:
            raise ParameterError(name, f"orientation is {spec.dim}D but the lattice is {dim}D")
        return spec
    if spec is None or (isinstance(spec, str) and spec.strip().lower() in ("", "default", "cube", "0")):
        eye = tuple(tuple(parse("1" if i == j else "0") for j in range(dim)) for i in range(dim))
        return Orientation(label="default", matrix=eye, angle=Fraction(0) if dim == 2 else None)
    if dim == 2:
        if isinstance(spec, str) and spec.strip().endswith(("deg", "°")):
            spec = spec.strip().rstrip("deg°").strip()
        if isinstance(spec, str) and "[" in spec:
            raise ParameterError(name, f"a 2D orientation is an angle in degrees (e.g. 30); Miller indices such as "
                                       f"{spec!r} are for 3D lattices (sc, bcc, fcc)")
        deg = parse_number(spec, name)
        if abs(deg) > 3600:
            raise ParameterError(name, f"2D orientation is an angle in degrees (|angle| <= 3600), got {spec!r}")
        return _angle(deg)
    if not isinstance(spec, str):
        raise ParameterError(name, f"3D orientation must be text like 'x=[1-10],y=[111]', got {spec!r}")
    return _miller(spec, name)
