r"""Miller-Bravais orientations of hexagonal crystals: ``"x=[2-1-10],y=[0001]"``.

A four-index direction [uvtw] (u + v + t = 0) is the lattice vector

    (u - t) a_1 + (v - t) a_2 + w a_3,

with a_1 = a (1, 0, 0), a_2 = a (-1/2, sqrt3/2, 0), a_3 = c (0, 0, 1) (the
standard convention; [2-1-10] is a_1 times 3, along a close-packed row, and
[0001] is c). Two directions name two lab axes, as in the three-index form of
:mod:`yieldphonon.model.orientation` (the third axis completes a right-handed
frame); they must be perpendicular, which is checked exactly on the cell's
rational Gram matrix. The rows of Q are exact expressions (components of the
exact lattice vectors over their exact lengths). Other forms (a shear system,
a rotation matrix, the default) go to :func:`~yieldphonon.model.orientation.parse_orientation`.
"""

from __future__ import annotations

import re
from fractions import Fraction

from yieldphonon.errors import ParameterError
from yieldphonon.expressions import exact_surd, parse, surd_mul, surd_text
from yieldphonon.model.orientation import MAX_MILLER, Orientation, parse_orientation

__all__ = ["miller_bravais_vector", "parse_hex_orientation"]

_AXIS = r"([xyz])\s*=\s*\[([^\[\]]*)\]"
_TWO_AXES = re.compile(rf"^\s*{_AXIS}\s*,\s*{_AXIS}\s*$")
_COMPACT4 = re.compile(r"^\s*(-?[0-9])(-?[0-9])(-?[0-9])(-?[0-9])\s*$")
_COMPACT3 = re.compile(r"^\s*(-?[0-9])(-?[0-9])(-?[0-9])\s*$")
_SEPARATED4 = re.compile(r"^\s*(-?[0-9]+)(?:\s*,\s*|\s+)(-?[0-9]+)(?:\s*,\s*|\s+)(-?[0-9]+)(?:\s*,\s*|\s+)(-?[0-9]+)\s*$")


def _indices4(body, text, name):
    m = _COMPACT4.match(body) or _SEPARATED4.match(body)
    if not m:
        if _COMPACT3.match(body) or len(re.findall(r"-?[0-9]+", body)) == 3:
            raise ParameterError(name, f"a hexagonal crystal takes four-index Miller-Bravais directions [uvtw] "
                                       f"(e.g. [2-1-10], [0001]), got the three-index [{body}] in {text!r}")
        raise ParameterError(name, f"Miller-Bravais indices are four integers [uvtw] ('2-1-10', or '2,-1,-1,0'), "
                                   f"got [{body}] in {text!r}")
    u, v, t, w = (int(g) for g in m.groups())
    if u + v + t != 0:
        raise ParameterError(name, f"a Miller-Bravais direction [uvtw] has u + v + t = 0, got [{body}] "
                                   f"(u + v + t = {u + v + t}) in {text!r}")
    if any(abs(x) > MAX_MILLER for x in (u, v, t, w)) or not any((u, v, t, w)):
        raise ParameterError(name, f"Miller-Bravais indices must be integers, not all zero, of magnitude <= "
                                   f"{MAX_MILLER}, got [{body}]")
    return u, v, t, w


def miller_bravais_vector(uvtw) -> tuple[int, int, int]:
    """The cell coordinates (u - t, v - t, w) of the direction [uvtw] (u + v + t = 0 not checked here)."""
    u, v, t, w = uvtw
    return (u - t, v - t, w)


def _text4(v) -> str:
    if all(abs(x) <= 9 for x in v):
        return "[" + "".join(str(x) for x in v) + "]"
    return "[" + ",".join(str(x) for x in v) + "]"


def _dot(gram, a, b) -> Fraction:
    return Fraction(sum(a[i] * gram[i][j] * b[j] for i in range(3) for j in range(3)))


def _cartesian(lattice, n):
    """The exact surd components of n_i a_i (crystal frame)."""
    A = [[exact_surd(x) for x in row] for row in lattice.vectors]
    out = []
    for j in range(3):
        acc: dict = {}
        for i in range(3):
            for m, c in A[i][j].items():
                acc[m] = acc.get(m, Fraction(0)) + n[i] * c
        out.append({m: c for m, c in acc.items() if c != 0})
    return out


def _cross(a, b):
    def sub(x, y):
        out = dict(x)
        for m, c in y.items():
            out[m] = out.get(m, Fraction(0)) - c
        return {m: c for m, c in out.items() if c != 0}

    return [sub(surd_mul(a[1], b[2]), surd_mul(a[2], b[1])), sub(surd_mul(a[2], b[0]), surd_mul(a[0], b[2])),
            sub(surd_mul(a[0], b[1]), surd_mul(a[1], b[0]))]


def parse_hex_orientation(spec, lattice, name="orientation") -> Orientation:
    """An :class:`Orientation` of a hexagonal cell from Miller-Bravais text, or any other form.

    Parameters
    ----------
    spec : str, mapping, array_like, Orientation or None
        ``"x=[2-1-10],y=[0001]"`` (two of x, y, z; four indices each), or a form
        :func:`parse_orientation` reads (shear system, rotation matrix, default).
    lattice : Lattice
        The hexagonal cell (a_1, a_2, a_3 as above; exact surd entries, rational Gram matrix).

    Examples
    --------
    >>> from yieldphonon.model.basis import BASIS_LATTICES
    >>> o = parse_hex_orientation("x=[2-1-10],y=[0001]", BASIS_LATTICES["hcp"].lattice)
    >>> o.Q.round(6).tolist()
    [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]
    """
    if not isinstance(spec, str) or "[" not in spec:
        return parse_orientation(spec, 3, name)
    if len(spec) > 2000:
        raise ParameterError(name, "orientation text longer than 2000 characters")
    m = _TWO_AXES.match(spec) if spec.isascii() else None
    if not m:
        return parse_orientation(spec, 3, name)  # its own message for malformed text
    a1, b1, a2, b2 = m.groups()
    if a1 == a2:
        raise ParameterError(name, f"axis {a1} given twice in {spec!r}")
    four = {a1: _indices4(b1, spec, name), a2: _indices4(b2, spec, name)}
    gram = lattice.gram
    if gram is None or lattice.dim != 3:
        raise ParameterError(name, "Miller-Bravais directions need the exact hexagonal cell")
    order = ["x", "y", "z"]
    given = [a for a in order if a in four]
    cell = {ax: miller_bravais_vector(four[ax]) for ax in given}
    if _dot(gram, cell[given[0]], cell[given[1]]) != 0:
        raise ParameterError(name, f"the directions {given[0]}={_text4(four[given[0]])} and "
                                   f"{given[1]}={_text4(four[given[1]])} are not perpendicular")
    vec = {ax: _cartesian(lattice, cell[ax]) for ax in given}
    norm2 = {ax: _dot(gram, cell[ax], cell[ax]) for ax in given}
    missing = [x for x in order if x not in four][0]
    nxt = {"z": ("x", "y"), "x": ("y", "z"), "y": ("z", "x")}[missing]
    vec[missing] = _cross(vec[nxt[0]], vec[nxt[1]])
    norm2[missing] = norm2[nxt[0]] * norm2[nxt[1]]  # perpendicular: |a x b|^2 = |a|^2 |b|^2
    rows = []
    for ax in order:
        n2 = norm2[ax]
        root = f"sqrt({n2.numerator}/{n2.denominator})"
        rows.append(tuple(parse(f"({surd_text(c)})/{root}") for c in vec[ax]))
    label = ",".join(f"{ax}={_text4(four[ax])}" for ax in given)
    return Orientation(label=label, matrix=tuple(rows))
