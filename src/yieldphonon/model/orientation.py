"""Orientation of the crystal in the lab frame: lab coordinates = Q @ crystal coordinates.

Four ways to give it (:func:`parse_orientation`):

* 2D: an angle in degrees (the crystal rotated by it against the lab x axis), exact
  (``30``, ``"15/2"``, ``7.5``);
* 3D: Miller directions of the crystal frame (cube axes for the cubic lattices)
  that lie along lab axes, ``"x=[1-10],y=[111]"`` (any two of x, y, z;
  right-handed, the third completes it); indices beyond one digit take separators,
  ``"x=[1,10,1],y=[1,1,-11]"``. Entries of Q are exact (``1/sqrt(2)``), so the
  symbolic layer uses them exactly;
* a shear system ``{"normal": n, "direction": s}`` (crystal-frame vectors, any
  real numbers; text ``"n=[...],d=[...]"``): simple shear x -> x + gamma y then
  shears along lab x = s on the planes with normal lab y = n, so the rows of Q are
  s/|s|, n/|n| and (3D) s x n normalised; s must be perpendicular to n to 1e-12;
* a proper rotation matrix Q (rows: the lab axes in crystal coordinates; floats,
  orthonormal to 1e-12, det +1; text ``"Q=[[...],[...],[...]]"``).

Floats are exact data: the last two keep the binary value of every entry.
An orientation's identity (:attr:`Orientation.key`, equality, hash) is its
exact matrix, never its label; the label is a text that :func:`parse_orientation`
reads back to the same matrix, bit for bit.
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Mapping
from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property, lru_cache

import numpy as np

from yieldphonon.errors import ParameterError
from yieldphonon.expressions import Expr, evaluate, parse, parse_number
from yieldphonon.model.values import read_only as _read_only

__all__ = ["Orientation", "parse_orientation", "ORTHO_TOL"]

ORTHO_TOL = 1e-12
"""Tolerance of orthonormality (rotation matrices) and of s . n = 0 (shear systems), relative."""


@dataclass(frozen=True, eq=False)
class Orientation:
    """A rotation from the crystal frame to the lab frame.

    Attributes
    ----------
    label : str
        A text that :func:`parse_orientation` reads back to the same rotation
        (``"default"``, ``"30"`` degrees, ``"x=[1-10],y=[111]"``, ``"n=[...],d=[...]"``).
    matrix : tuple of tuple of Expr
        Q (rows: the lab axes in crystal coordinates), exact (binary floats as
        their exact rational values).
    angle : Fraction or None
        2D angle form: the angle in degrees, reduced to [0, 360).
    miller : tuple or None
        Miller form: (("x", (1, -1, 0)), ("y", ...), ("z", ...)), reduced and completed.
    """

    label: str
    matrix: tuple
    angle: Fraction | None = None
    miller: tuple | None = None

    @cached_property
    def Q(self) -> np.ndarray:
        """The rotation as floats, shape (dim, dim)."""
        return _read_only(np.array([[evaluate(x) for x in row] for row in self.matrix]))

    @cached_property
    def key(self) -> tuple:
        """The identity: the exact entries of Q (expression trees; binary floats as exact rationals)."""
        return tuple(tuple(x.node for x in row) for row in self.matrix)

    def __eq__(self, other):
        return isinstance(other, Orientation) and self.key == other.key

    def __hash__(self):
        return hash(self.key)

    @property
    def dim(self) -> int:
        return len(self.matrix)

    @property
    def is_identity(self) -> bool:
        return bool(np.array_equal(self.Q, np.eye(self.dim)))


def _num(q: Fraction) -> Expr:
    """An exact number as an expression leaf (text p/q; the node holds the exact value)."""
    return Expr(text=_frac_text(q), node=("num", q), names=frozenset())


def _identity(dim) -> Orientation:
    eye = tuple(tuple(_num(Fraction(int(i == j))) for j in range(dim)) for i in range(dim))
    return Orientation(label="default", matrix=eye, angle=Fraction(0) if dim == 2 else None)


def _frac_text(q: Fraction) -> str:
    return str(q.numerator) if q.denominator == 1 else f"{q.numerator}/{q.denominator}"


def _angle(deg: Fraction, label: str) -> Orientation:
    red = deg % 360  # one matrix per rotation: 30, 390 and -330 are the same crystal
    if red == 0:
        return _identity(2)
    # exact cos/sin for multiples of 30 and 45 degrees come out of SymPy later; here strings
    t = f"pi*({red.numerator})/({180 * red.denominator})"
    c, s = parse(f"cos({t})"), parse(f"sin({t})")
    m = ((c, parse(f"-sin({t})")), (s, c))
    return Orientation(label=label, matrix=m, angle=red)


# --------------------------------------------------------------------------- Miller form
_INT = r"-?[0-9]+"
_SEP = r"(?:\s*,\s*|\s+)"
_COMPACT = re.compile(r"^\s*(-?[0-9])(-?[0-9])(-?[0-9])\s*$")
_SEPARATED = re.compile(rf"^\s*({_INT}){_SEP}({_INT}){_SEP}({_INT})\s*$")
_AXIS = r"([xyz])\s*=\s*\[([^\[\]]*)\]"
_TWO_AXES = re.compile(rf"^\s*{_AXIS}\s*,\s*{_AXIS}\s*$")
MAX_MILLER = 1000


def _indices(body, text, name):
    m = _COMPACT.match(body) or _SEPARATED.match(body)
    if not m:
        raise ParameterError(name, f"Miller indices are three integers, one digit each with optional minus signs "
                                   f"('1-10') or separated by commas or spaces ('1,10,-1'), got [{body}] in {text!r}")
    vals = tuple(int(g) for g in m.groups())
    if any(abs(v) > MAX_MILLER for v in vals) or not any(vals):
        raise ParameterError(name, f"Miller indices must be integers, not all zero, of magnitude <= {MAX_MILLER}, "
                                   f"got [{body}]")
    return vals


def _miller_text(v) -> str:
    """``[1-10]`` for single digits, ``[1,10,-1]`` otherwise (a text that parses back to ``v``)."""
    if all(abs(x) <= 9 for x in v):
        return "[" + "".join(str(x) for x in v) + "]"
    return "[" + ",".join(str(x) for x in v) + "]"


def _miller(text, name) -> Orientation:
    m = _TWO_AXES.match(text) if text.isascii() else None
    if not m:
        if text.isascii() and len(re.findall(r"[xyz]\s*=", text)) not in (0, 2):
            raise ParameterError(name, f"give exactly two of x, y, z (the third completes a right-handed frame), "
                                       f"got {text!r}")
        raise ParameterError(name, f"3D orientation must look like 'x=[1-10],y=[111]' (ASCII; two axes; indices "
                                   f"beyond one digit separated: 'x=[1,10,1]'), got {text!r}")
    a1, b1, a2, b2 = m.groups()
    if a1 == a2:
        raise ParameterError(name, f"axis {a1} given twice in {text!r}")
    axes = {a1: _indices(b1, text, name), a2: _indices(b2, text, name)}
    order = ["x", "y", "z"]
    given = [a for a in order if a in axes]
    a, b = (np.array(axes[g]) for g in given)
    if int(a @ b) != 0:
        raise ParameterError(name, f"the directions {given[0]}={_miller_text(axes[given[0]])} and "
                                   f"{given[1]}={_miller_text(axes[given[1]])} are not perpendicular")
    missing = [x for x in order if x not in axes][0]
    # right-handed: x = y cross z, y = z cross x, z = x cross y
    nxt = {"z": ("x", "y"), "x": ("y", "z"), "y": ("z", "x")}[missing]
    axes[missing] = tuple(int(v) for v in np.cross(axes[nxt[0]], axes[nxt[1]]))
    rows = []
    for ax in order:
        v = axes[ax]
        g = math.gcd(*[abs(x) for x in v])
        v = tuple(x // g for x in v)
        axes[ax] = v
        n2 = sum(x * x for x in v)
        rows.append(tuple(parse(f"{x}/sqrt({n2})") if x else _num(Fraction(0)) for x in v))
    label = ",".join(f"{ax}={_miller_text(axes[ax])}" for ax in given)
    return Orientation(label=label, matrix=tuple(rows), miller=tuple((ax, axes[ax]) for ax in order))


# --------------------------------------------------------------------------- float forms
_FLOAT = r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
_FLOATS = rf"\[\s*({_FLOAT}(?:\s*,\s*{_FLOAT})*)\s*\]"
_SYSTEM_TEXT = re.compile(rf"^\s*n\s*=\s*{_FLOATS}\s*,\s*d\s*=\s*{_FLOATS}\s*$")
_MATRIX_TEXT = re.compile(rf"^\s*Q\s*=\s*\[\s*({_FLOATS}(?:\s*,\s*{_FLOATS})*)\s*\]\s*$")


def _floats(body) -> list:
    return [float(x) for x in body.split(",")]  # ASCII decimal literals only (checked by the grammar)


def _vector(value, dim, name, what) -> np.ndarray:
    """A real vector of ``dim`` finite floats (ints, floats, NumPy scalars; not bools or text)."""
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.dtype.kind not in "iuf" or arr.shape != (dim,):
        raise ParameterError(name, f"the {what} must be {dim} real numbers (crystal frame), got {value!r}")
    v = arr.astype(float)
    if not np.all(np.isfinite(v)) or not np.any(v):
        raise ParameterError(name, f"the {what} must be finite and nonzero, got {value!r}")
    return v


def _float_matrix(rows, label) -> Orientation:
    mat = tuple(tuple(_num(Fraction(float(x))) for x in row) for row in rows)
    return Orientation(label=label, matrix=mat)


def _vec_text(v) -> str:
    return "[" + ",".join(repr(float(x)) for x in v) + "]"


def _shear_system(normal, direction, dim, name) -> Orientation:
    n = _vector(normal, dim, name, "shear-plane normal")
    s = _vector(direction, dim, name, "shear direction")
    return _shear_system_floats(tuple(n.tolist()), tuple(s.tolist()), dim, name)


@lru_cache(maxsize=4096)
def _shear_system_floats(n, s, dim, name) -> Orientation:
    n, s = np.array(n), np.array(s)
    nn, ns = float(np.linalg.norm(n)), float(np.linalg.norm(s))
    yn = n / nn
    dot = float(s @ yn)
    if abs(dot) > ORTHO_TOL * ns:
        raise ParameterError(name, f"the shear direction {_vec_text(s)} is not perpendicular to the normal "
                                   f"{_vec_text(n)} (s.n/(|s||n|) = {dot / ns:.3g}; tolerance {ORTHO_TOL:g})")
    x = s - dot * yn  # in the plane (changes s by at most 1e-12 of its length)
    x = x / np.linalg.norm(x)
    if dim == 3:
        z = np.cross(x, yn)
        rows: tuple[np.ndarray, ...] = (x, yn, z / np.linalg.norm(z))
    else:
        if x[0] * yn[1] - x[1] * yn[0] < 0:
            raise ParameterError(name, f"in 2D the normal must be the direction turned by +90 degrees (a proper "
                                       f"rotation), got direction {_vec_text(s)}, normal {_vec_text(n)}")
        rows = (x, yn)
    return _float_matrix(rows, f"n={_vec_text(n)},d={_vec_text(s)}")


def _rotation(value, dim, name) -> Orientation:
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.dtype.kind not in "iuf" or arr.shape != (dim, dim):
        raise ParameterError(name, f"a rotation matrix Q is a {dim} x {dim} array of real numbers, got {value!r}")
    Q = arr.astype(float)
    if not np.all(np.isfinite(Q)):
        raise ParameterError(name, "a rotation matrix must be finite")
    err = float(np.max(np.abs(Q @ Q.T - np.eye(dim))))
    if err > ORTHO_TOL:
        raise ParameterError(name, f"Q must be orthonormal to {ORTHO_TOL:g} (max |Q Q^T - I| = {err:.3g})")
    if np.linalg.det(Q) < 0:
        raise ParameterError(name, "Q must be a proper rotation (det +1), got a reflection (det -1)")
    label = "Q=[" + ",".join(_vec_text(row) for row in Q) + "]"
    return _float_matrix(Q, label)


def _from_mapping(spec, dim, name) -> Orientation:
    if set(spec) != {"normal", "direction"}:
        raise ParameterError(name, f"a shear system is {{'normal': n, 'direction': s}}, got keys {sorted(map(str, spec))}")
    return _shear_system(spec["normal"], spec["direction"], dim, name)


def _float_text(text, dim, name):
    """The ``n=[...],d=[...]`` and ``Q=[[...],...]`` texts (None if ``text`` is neither)."""
    t = text.strip()
    if not t.startswith(("n", "Q")) or "=" not in t:
        return None
    m = _SYSTEM_TEXT.match(t) if t.isascii() else None
    if m:
        return _shear_system(_floats(m.group(1)), _floats(m.group(2)), dim, name)
    m = _MATRIX_TEXT.match(t) if t.isascii() else None
    if m:
        rows = [_floats(r) for r in re.findall(r"\[([^\[\]]*)\]", m.group(1))]
        if any(len(r) != dim for r in rows) or len(rows) != dim:
            raise ParameterError(name, f"Q must be {dim} rows of {dim} numbers, got {text!r}")
        return _rotation(rows, dim, name)
    form = "n=[n1,n2,n3],d=[s1,s2,s3]" if t.startswith("n") else "Q=[[...],[...],[...]]"
    raise ParameterError(name, f"orientation text must look like {form!r} (ASCII decimal numbers), got {text!r}")


# --------------------------------------------------------------------------- entry point
def parse_orientation(spec, dim, name="orientation") -> Orientation:
    """An :class:`Orientation` from a spec (see the module docstring for the forms).

    Parameters
    ----------
    spec : None, str, number, mapping, array_like or Orientation
        None (crystal axes = lab axes); 2D: degrees; 3D: Miller text; either: a
        shear system ``{"normal": n, "direction": s}`` or its text
        ``"n=[...],d=[...]"``; a rotation matrix or its text ``"Q=[[...],...]"``.
    dim : int
    name : str
        The parameter's public name in errors.

    Examples
    --------
    >>> parse_orientation("x=[1-10],y=[111]", 3).Q.round(4).tolist()[2]
    [-0.4082, -0.4082, 0.8165]
    >>> parse_orientation(30, 2).Q.round(4).tolist()
    [[0.866, -0.5], [0.5, 0.866]]
    >>> o = parse_orientation({"normal": [1, 1, 1], "direction": [1, -1, 0]}, 3)
    >>> o.label, parse_orientation(o.label, 3) == o
    ('n=[1.0,1.0,1.0],d=[1.0,-1.0,0.0]', True)
    """
    if isinstance(spec, Orientation):
        if spec.dim != dim:
            raise ParameterError(name, f"orientation is {spec.dim}D but the lattice is {dim}D")
        return spec
    if isinstance(spec, Mapping):
        return _from_mapping(spec, dim, name)
    if isinstance(spec, (str, numbers.Real, type(None))) and not isinstance(spec, (bool, np.bool_)):
        try:
            # typeshed gives numbers.Real the ABC's __hash__ = None; the concrete numbers here hash
            return _parse_hashable(spec, dim, name)  # type: ignore[arg-type]
        except TypeError:  # unhashable (cannot happen for these types); parse without the cache
            return _parse_hashable.__wrapped__(spec, dim, name)
    if isinstance(spec, (list, tuple, np.ndarray)):
        return _rotation(spec, dim, name)
    raise ParameterError(name, f"an orientation is an angle (2D), Miller text (3D), a shear system or a rotation "
                               f"matrix, got {type(spec).__name__}")


@lru_cache(maxsize=4096)
def _parse_hashable(spec, dim, name) -> Orientation:
    """The text and number forms (cached: an Orientation is a frozen value)."""
    if spec is None or (isinstance(spec, str) and spec.strip().lower() in ("", "default", "cube", "0")):
        return _identity(dim)
    if isinstance(spec, str) and len(spec) > 2000:
        raise ParameterError(name, "orientation text longer than 2000 characters")
    if isinstance(spec, str):
        found = _float_text(spec, dim, name)
        if found is not None:
            return found
    if dim == 2:
        if isinstance(spec, str) and spec.strip().endswith(("deg", "°")):
            spec = spec.strip().removesuffix("deg").removesuffix("°").strip()
        if isinstance(spec, str) and "[" in spec:
            raise ParameterError(name, f"a 2D orientation is an angle in degrees (e.g. 30); Miller indices such as "
                                       f"{spec!r} are for 3D lattices (sc, bcc, fcc)")
        if isinstance(spec, numbers.Real) and not isinstance(spec, (int, float, Fraction)):
            spec = float(spec)  # NumPy scalars
        deg = parse_number(spec, name)
        if abs(deg) > 3600:
            raise ParameterError(name, f"2D orientation is an angle in degrees (|angle| <= 3600), got {spec!r}")
        return _angle(deg, _frac_text(deg))
    if not isinstance(spec, str):
        raise ParameterError(name, f"3D orientation must be text like 'x=[1-10],y=[111]', a shear system or a "
                                   f"rotation matrix, got {spec!r}")
    return _miller(spec, name)
