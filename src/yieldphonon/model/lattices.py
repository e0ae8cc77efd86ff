"""Bravais lattices: primitive vectors in units of the nearest-neighbour distance.

A :class:`Lattice` holds its primitive vectors a_i (rows) in its own Cartesian
frame (the cube axes for ``sc``, ``bcc``, ``fcc``), scaled so that the
shortest lattice vector has length 1; the model multiplies them by the
spacing. Entries are exact expressions (:mod:`yieldphonon.expressions`), so
the symbolic layer reads them exactly and the numeric layer as floats, from
one definition. The Gram matrix a_i . a_j is kept as exact fractions where
it is rational (all built-ins), so that |R| - 1 of a nearest-neighbour bond
is exactly 0 and a contact's overlap keeps full relative accuracy down to
h = 1e-12.

Built in: ``triangular`` (the paper's, a_1 = (1, 0), a_2 = (1/2, sqrt3/2)),
``square``, ``sc``, ``bcc``, ``fcc``.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from fractions import Fraction
from functools import cached_property

import numpy as np

from yieldphonon.errors import ParameterError
from yieldphonon.expressions import Expr, evaluate, exact_fraction, parse

__all__ = ["Lattice", "LATTICES", "get_lattice"]


@dataclass(frozen=True)
class Lattice:
    """A Bravais lattice with unit nearest-neighbour distance.

    Attributes
    ----------
    name : str
    vectors : tuple of tuple of Expr
        Primitive vectors a_i (rows), shape (dim, dim), crystal frame.
    gram : tuple of tuple of Fraction, or None
        a_i . a_j exactly where rational.
    cubic : bool
        Miller indices refer to cube axes (sc, bcc, fcc): the crystal frame.
    """

    name: str
    vectors: tuple
    gram: tuple | None = None
    cubic: bool = False
    description: str = field(default="", compare=False)

    @property
    def dim(self) -> int:
        return len(self.vectors)

    @cached_property
    def key(self) -> tuple:
        """The identity: the exact vectors (expression trees), the exact Gram matrix, the cubic flag and the name."""
        return (self.name, tuple(tuple(x.node for x in r) for r in self.vectors), self.gram, self.cubic)

    @cached_property
    def primitive(self) -> np.ndarray:
        """Primitive vectors as floats, shape (dim, dim), rows a_i."""
        return np.array([[evaluate(x) for x in row] for row in self.vectors])

    @cached_property
    def gram_float(self) -> np.ndarray:
        """a_i . a_j, shape (dim, dim): exact fractions rounded once, else from the floats."""
        if self.gram is not None:
            return np.array([[float(x) for x in row] for row in self.gram])
        return self.primitive @ self.primitive.T

    def _exact_norm2(self, n):
        """|n_i a_i|^2 as Fractions, one per row of ``n`` (shape (m, dim)), from the exact Gram matrix."""
        return [sum(int(row[i]) * int(row[j]) * self.gram[i][j] for i in range(self.dim) for j in range(self.dim))
                for row in n]

    def norm2(self, n) -> np.ndarray:
        """|n_i a_i|^2 of integer coordinates ``n`` (shape (..., dim)), exactly for rational Gram matrices.

        Returns floats; with an exact Gram matrix the value is the correctly
        rounded exact value (integer coordinates times rational entries).
        """
        n = np.asarray(n)
        if self.gram is None:
            return np.einsum("...i,ij,...j->...", n, self.gram_float, n)
        vals = self._exact_norm2(n.reshape(-1, self.dim))
        return np.array([float(v) for v in vals]).reshape(n.shape[:-1])

    def norm_minus_one(self, n) -> np.ndarray:
        """|n_i a_i| - 1 without cancellation ((|e|^2 - 1) / (|e| + 1), exact |e|^2 where possible)."""
        n = np.asarray(n)
        if self.gram is None:
            e2 = self.norm2(n)
            return (e2 - 1.0) / (np.sqrt(e2) + 1.0)
        vals = self._exact_norm2(n.reshape(-1, self.dim))
        return np.array([float(v - 1) / (math.sqrt(float(v)) + 1.0) for v in vals]).reshape(n.shape[:-1])

    def reciprocal(self) -> np.ndarray:
        """Reciprocal vectors b_i (rows) with b_i . a_j = 2 pi delta_ij."""
        return 2 * np.pi * np.linalg.inv(self.primitive).T

    @staticmethod
    def custom(vectors, name="custom") -> "Lattice":
        """A lattice from primitive vectors (rows; numbers or exact expression strings).

        The vectors are rescaled so that the shortest lattice vector has length 1
        (the model's spacing is the nearest-neighbour distance). Rational entries
        keep an exact Gram matrix.

        Examples
        --------
        >>> Lattice.custom([[2, 0], [1, 2]]).primitive.tolist()
        [[1.0, 0.0], [0.5, 1.0]]
        """
        rows = [list(r) for r in np.asarray(vectors, dtype=object)] if not isinstance(vectors, (list, tuple)) else [list(r) for r in vectors]
        dim = len(rows)
        if dim not in (2, 3) or any(len(r) != dim for r in rows):
            raise ParameterError("lattice", f"primitive vectors must be a 2 x 2 or 3 x 3 array, got {len(rows)} rows")
        ex = [[parse(x, (), name="lattice") for x in r] for r in rows]
        A = np.array([[evaluate(x) for x in r] for r in ex])
        vol = abs(np.linalg.det(A))
        if not np.all(np.isfinite(A)) or vol <= 1e-12 * np.prod(np.linalg.norm(A, axis=1)):
            raise ParameterError("lattice", "primitive vectors must be linearly independent")
        shortest = _shortest(A)
        fr = [[exact_fraction(x) for x in r] for r in ex]
        if all(v is not None for r in fr for v in r):
            g = [[sum(fr[i][k] * fr[j][k] for k in range(dim)) for j in range(dim)] for i in range(dim)]
            s2 = min(_norms2_exact(g, dim))
            gram = tuple(tuple(x / s2 for x in row) for row in g)
            scale = f"sqrt({s2.numerator}/{s2.denominator})"
            vecs = tuple(tuple(parse(f"({x.text})/{scale}") for x in r) for r in ex)
        else:
            gram = None
            vecs = tuple(tuple(parse(repr(float(v) / shortest)) for v in r) for r in A)
        return Lattice(name=name, vectors=vecs, gram=gram)


def _shortest(A):
    best = math.inf
    for n in itertools.product(range(-3, 4), repeat=A.shape[0]):
        if any(n):
            best = min(best, float(np.linalg.norm(np.array(n) @ A)))
    return best


def _norms2_exact(g, dim):
    out = []
    for n in itertools.product(range(-3, 4), repeat=dim):
        if any(n):
            out.append(sum(n[i] * n[j] * g[i][j] for i in range(dim) for j in range(dim)))
    return out


def _lat(name, rows, gram, cubic=False, description=""):
    vecs = tuple(tuple(parse(x) for x in r) for r in rows)
    g = tuple(tuple(Fraction(x) for x in r) for r in gram)
    return Lattice(name=name, vectors=vecs, gram=g, cubic=cubic, description=description)


LATTICES = {
    "triangular": _lat("triangular", [["1", "0"], ["1/2", "sqrt(3)/2"]], [["1", "1/2"], ["1/2", "1"]],
                       description="2D hexagonal (the paper's), 6 nearest neighbours"),
    "square": _lat("square", [["1", "0"], ["0", "1"]], [["1", "0"], ["0", "1"]],
                   description="2D square, 4 nearest neighbours"),
    "sc": _lat("sc", [["1", "0", "0"], ["0", "1", "0"], ["0", "0", "1"]], [["1", "0", "0"], ["0", "1", "0"], ["0", "0", "1"]],
               cubic=True, description="simple cubic, 6 nearest neighbours"),
    "bcc": _lat("bcc", [["-1/sqrt(3)", "1/sqrt(3)", "1/sqrt(3)"], ["1/sqrt(3)", "-1/sqrt(3)", "1/sqrt(3)"],
                        ["1/sqrt(3)", "1/sqrt(3)", "-1/sqrt(3)"]],
                [["1", "-1/3", "-1/3"], ["-1/3", "1", "-1/3"], ["-1/3", "-1/3", "1"]],
                cubic=True, description="body-centred cubic, 8 nearest neighbours (cube edge 2/sqrt3)"),
    "fcc": _lat("fcc", [["0", "1/sqrt(2)", "1/sqrt(2)"], ["1/sqrt(2)", "0", "1/sqrt(2)"], ["1/sqrt(2)", "1/sqrt(2)", "0"]],
                [["1", "1/2", "1/2"], ["1/2", "1", "1/2"], ["1/2", "1/2", "1"]],
                cubic=True, description="face-centred cubic, 12 nearest neighbours (cube edge sqrt2)"),
}


def get_lattice(spec) -> Lattice:
    """A :class:`Lattice` from a name (``triangular``, ``square``, ``sc``, ``bcc``, ``fcc``) or itself."""
    if isinstance(spec, Lattice):
        return spec
    if isinstance(spec, str) and spec in LATTICES:
        return LATTICES[spec]
    if isinstance(spec, str):
        raise ParameterError("lattice", f"unknown lattice {spec!r}; valid: {', '.join(LATTICES)}")
    return Lattice.custom(spec)
