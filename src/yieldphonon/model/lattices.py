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
from yieldphonon.expressions import Expr, evaluate, exact_surd, parse, surd_mul, surd_text
from yieldphonon.model.values import read_only as _read_only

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

    def __post_init__(self):
        """Refuse vectors that are not exact expressions (numbers go through :meth:`custom`), in one line."""
        v = self.vectors
        if not (isinstance(v, tuple) and len(v) in (2, 3)
                and all(isinstance(r, tuple) and len(r) == len(v) and all(isinstance(x, Expr) for x in r) for r in v)):
            raise ParameterError("lattice", "Lattice(...) takes exact expression vectors; build a lattice from "
                                            "numbers or text with Lattice.custom(vectors, name)")

    def __hash__(self) -> int:
        """The hash of the compared fields, computed once (exact Fractions hash slowly, and every bond-set cache
        looks the lattice up)."""
        h = self.__dict__.get("_hash")
        if h is None:
            h = hash((self.name, self.vectors, self.gram, self.cubic))
            object.__setattr__(self, "_hash", h)
        return h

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
        return _read_only(np.array([[evaluate(x) for x in row] for row in self.vectors]))

    @cached_property
    def gram_float(self) -> np.ndarray:
        """a_i . a_j, shape (dim, dim): exact fractions rounded once, else from the floats."""
        if self.gram is not None:
            return np.array([[float(x) for x in row] for row in self.gram])
        return self.primitive @ self.primitive.T

    @cached_property
    def _gram_int(self):
        """(integer Gram matrix D * gram, D) with D the common denominator (None for an inexact lattice)."""
        if self.gram is None:
            return None
        D = math.lcm(*[x.denominator for row in self.gram for x in row])
        return np.array([[int(x * D) for x in row] for row in self.gram], dtype=object), D

    def _exact_norm2(self, n):
        """|n_i a_i|^2 as (integers N, denominator D), N of shape (m,), for rows of ``n`` (m, dim): exact."""
        Gi, D = self._gram_int
        n = np.asarray(n, dtype=object)  # Python integers: no overflow, whatever the entries
        return np.einsum("mi,ij,mj->m", n, Gi, n), D

    def norm2(self, n) -> np.ndarray:
        """|n_i a_i|^2 of integer coordinates ``n`` (shape (..., dim)), exactly for rational Gram matrices.

        Returns floats; with an exact Gram matrix the value is the correctly
        rounded exact value (an integer over the common denominator, divided once).
        """
        n = np.asarray(n)
        if self.gram is None:
            return np.einsum("...i,ij,...j->...", n, self.gram_float, n)
        N, D = self._exact_norm2(n.reshape(-1, self.dim))
        return _ratio(N, D).reshape(n.shape[:-1])

    def norm_minus_one(self, n) -> np.ndarray:
        """|n_i a_i| - 1 without cancellation ((|e|^2 - 1) / (|e| + 1), exact |e|^2 where possible)."""
        n = np.asarray(n)
        if self.gram is None:
            e2 = self.norm2(n)
            return (e2 - 1.0) / (np.sqrt(e2) + 1.0)
        N, D = self._exact_norm2(n.reshape(-1, self.dim))
        return (_ratio(N - D, D) / (np.sqrt(_ratio(N, D)) + 1.0)).reshape(n.shape[:-1])

    def reciprocal(self) -> np.ndarray:
        """Reciprocal vectors b_i (rows) with b_i . a_j = 2 pi delta_ij."""
        return 2 * np.pi * np.linalg.inv(self.primitive).T

    @staticmethod
    def custom(vectors, name="custom") -> "Lattice":
        """A lattice from primitive vectors (rows; numbers of any numeric type or exact expression strings).

        The basis is first reduced (Lagrange-Gauss in 2D, LLL in 3D; exactly on
        the Gram matrix where it is rational, which includes entries such as
        ``"sqrt(3)/2"`` and ``1/sqrt(2)``), so that a skewed basis of a lattice
        gives the same crystal as a reduced one; the reduced vectors (same
        handedness) are the lattice's primitive vectors. They are then rescaled
        so that the shortest lattice vector (found exactly in the box that bounds
        it) has length 1: the model's spacing is the nearest-neighbour distance.

        Examples
        --------
        >>> Lattice.custom([[2, 0], [1, 2]]).primitive.tolist()
        [[1.0, 0.0], [0.5, 1.0]]
        >>> Lattice.custom([[4, 3], [5, 4]]).gram  # the square lattice, however skewed the basis
        ((Fraction(1, 1), Fraction(0, 1)), (Fraction(0, 1), Fraction(1, 1)))
        """
        if isinstance(vectors, np.ndarray):
            rows = [list(r) for r in vectors.tolist()] if vectors.ndim == 2 else None
        else:
            try:
                rows = [list(r) for r in vectors]
            except TypeError:
                rows = None
        if rows is None or len(rows) not in (2, 3) or any(len(r) != len(rows) for r in rows):
            raise ParameterError("lattice", f"primitive vectors must be a 2 x 2 or 3 x 3 array, got {vectors!r}"[:300])
        dim = len(rows)
        ex = [[parse(x, (), name="lattice") for x in r] for r in rows]
        A = np.array([[evaluate(x, name="lattice") for x in r] for r in ex])
        scale_in = float(np.max(np.abs(A)))
        if not (np.all(np.isfinite(A)) and 0 < scale_in < 1e100 and scale_in > 1e-100):
            raise ParameterError("lattice", "primitive vectors must be finite, nonzero and of moderate size")
        An = A / scale_in
        if abs(np.linalg.det(An)) <= 1e-12 * np.prod(np.linalg.norm(An, axis=1)):
            raise ParameterError("lattice", "primitive vectors must be linearly independent")
        surds = [[exact_surd(x) for x in r] for r in ex]
        g = _exact_gram(surds) if all(v is not None for r in surds for v in r) else None
        if g is not None:
            U = _reduce(g)
            g = _transform(g, U)
            s2 = _shortest2(g)
            gram = tuple(tuple(x / s2 for x in row) for row in g)
            vecs = tuple(tuple(_combine(U[i], [surds[k][j] for k in range(dim)], s2) for j in range(dim))
                         for i in range(dim))
            if any(v is None for r in vecs for v in r):  # sqrt(s2) not a small surd: exact, not canonical
                root = f"sqrt({s2.numerator}/{s2.denominator})"
                vecs = tuple(tuple(parse(f"({surd_text(_combine_surd(U[i], [surds[k][j] for k in range(dim)]))})/{root}")
                                   for j in range(dim)) for i in range(dim))
        else:
            gf = An @ An.T
            U = _reduce(gf.tolist())
            B = np.array(U, dtype=float) @ A
            s = math.sqrt(_shortest2((B / scale_in) @ (B / scale_in).T)) * scale_in
            gram = None
            vecs = tuple(tuple(parse(repr(float(v) / s)) for v in r) for r in B)
        return Lattice(name=name, vectors=vecs, gram=gram)


def _exact_gram(surds):
    """a_i . a_j from exact surd entries, as Fractions, or None if some entry is irrational."""
    dim = len(surds)
    g = []
    for i in range(dim):
        row = []
        for j in range(dim):
            acc: dict = {}
            for k in range(dim):
                p = surd_mul(surds[i][k], surds[j][k])
                if p is None:
                    return None
                for m, c in p.items():
                    acc[m] = acc.get(m, Fraction(0)) + c
            acc = {m: c for m, c in acc.items() if c != 0}
            if any(m != 1 for m in acc):
                return None
            row.append(acc.get(1, Fraction(0)))
        g.append(row)
    return g


def _transform(g, U):
    """U g U^T (exact for Fractions)."""
    d = len(g)
    return [[sum(U[i][k] * g[k][l] * U[j][l] for k in range(d) for l in range(d)) for j in range(d)] for i in range(d)]


def _round(x):
    """Nearest integer, halves towards zero (a reduced basis, |mu| <= 1/2, is left as it is)."""
    f = math.floor(x)
    r = x - f
    if r > Fraction(1, 2) or (r == Fraction(1, 2) and x < 0):
        return f + 1
    return f


def _reduce(g):
    """A unimodular U (rows: new basis in the old, det +1) with U g U^T reduced: Lagrange-Gauss (2D), LLL (3D).

    ``g`` is the Gram matrix (Fractions: exact; floats otherwise). A reduced basis
    is left unchanged (U = I), so reducing twice changes nothing.
    """
    d = len(g)
    U = [[int(i == j) for j in range(d)] for i in range(d)]
    if d == 2:
        G = [row[:] for row in g]
        for _ in range(10000):
            if G[1][1] < G[0][0]:
                U = [U[1], U[0]]
                G = [[G[1][1], G[0][1]], [G[0][1], G[0][0]]]
            mu = _round(G[0][1] / G[0][0])
            if mu == 0:
                break
            U[1] = [U[1][k] - mu * U[0][k] for k in range(2)]
            G = _transform(g, U)
    else:  # LLL, delta = 3/4, on the Gram matrix
        delta = Fraction(3, 4) if isinstance(g[0][0], Fraction) else 0.75
        k, steps = 1, 0
        while k < d and steps < 10000:
            steps += 1
            G = _transform(g, U)
            for j in range(k - 1, -1, -1):
                mu, _ = _gso(G)
                q = _round(mu[k][j])
                if q:
                    U[k] = [U[k][c] - q * U[j][c] for c in range(d)]
                    G = _transform(g, U)
            mu, B = _gso(G)
            if B[k] >= (delta - mu[k][k - 1] ** 2) * B[k - 1]:
                k += 1
            else:
                U[k], U[k - 1] = U[k - 1], U[k]
                k = max(k - 1, 1)
    if round(_det(U)) < 0:  # keep the handedness of the basis
        U[-1] = [-x for x in U[-1]]
    return U


def _gso(G):
    """Gram-Schmidt coefficients mu[i][j] and squared lengths B[i] from a Gram matrix."""
    d = len(G)
    mu = [[0] * d for _ in range(d)]
    B = [0] * d
    for i in range(d):
        for j in range(i):
            mu[i][j] = (G[i][j] - sum(mu[j][k] * mu[i][k] * B[k] for k in range(j))) / B[j]
        B[i] = G[i][i] - sum(mu[i][k] ** 2 * B[k] for k in range(i))
    return mu, B


def _det(M):
    if len(M) == 2:
        return M[0][0] * M[1][1] - M[0][1] * M[1][0]
    return (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0])
            + M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]))


def _inverse_diag(G):
    """Diagonal of G^-1 (cofactors / det)."""
    d = len(G)
    det = _det(G)
    if d == 2:
        return [G[1][1] / det, G[0][0] / det]
    out = []
    for i in range(3):
        r = [x for x in range(3) if x != i]
        out.append((G[r[0]][r[0]] * G[r[1]][r[1]] - G[r[0]][r[1]] * G[r[1]][r[0]]) / det)
    return out


def _shortest2(g):
    """The squared length of the shortest nonzero lattice vector (exact for a Fraction Gram matrix).

    Any vector with |v|^2 <= L^2 = g_00 has |n_i| <= L sqrt((g^-1)_ii): the box is
    searched whole (small for a reduced basis).
    """
    d = len(g)
    G = [list(r) for r in (g.tolist() if isinstance(g, np.ndarray) else g)]
    L2 = min(G[i][i] for i in range(d))
    inv = _inverse_diag(G)
    box = [int(math.isqrt(int(math.floor(L2 * x))) + 1) if isinstance(x, Fraction)
           else int(math.floor(math.sqrt(float(L2) * float(x)) * (1 + 1e-9))) + 1 for x in inv]
    best = L2
    for n in itertools.product(*(range(-b, b + 1) for b in box)):
        if any(n):
            v = sum(n[i] * n[j] * G[i][j] for i in range(d) for j in range(d))
            if v < best:
                best = v
    return best


def _combine_surd(u, column):
    """sum_k u_k x_k of surds ``column`` (a surd)."""
    acc: dict = {}
    for c, x in zip(u, column):
        for m, v in x.items():
            acc[m] = acc.get(m, Fraction(0)) + c * v
    return {m: v for m, v in acc.items() if v != 0}


def _combine(u, column, s2):
    """The exact entry sum_k u_k x_k / sqrt(s2) of surds ``column``, as its canonical expression (None if sqrt(s2)
    is not a small surd)."""
    acc = _combine_surd(u, column)
    if s2 != 1:
        km = _squarefree_fraction(1 / s2)
        acc = surd_mul(acc, km) if km is not None else None
        if acc is None:
            return None
    return parse(surd_text({m: v for m, v in acc.items() if v != 0}))


def _squarefree_fraction(q):
    """sqrt(q) of a positive Fraction as a surd, or None."""
    from yieldphonon.expressions import exact_surd

    return exact_surd(parse(f"sqrt({q.numerator}/{q.denominator})"))


def _ratio(N, D):
    """float(N / D) correctly rounded for an object array of integers N and an integer D."""
    if D < 2**53 and all(abs(int(x)) < 2**53 for x in N):
        return np.asarray(N, dtype=float) / float(D)  # both exact in float64: one correctly rounded division
    return np.array([float(Fraction(int(x), D)) for x in N])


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
    if isinstance(spec, str) and spec in ("hcp", "square-ab", "triangular-ab"):
        raise ParameterError("lattice", f"{spec!r} has several particles per cell: use "
                                        f"yieldphonon.model.BasisModel({spec!r}, ...) (Model is for Bravais lattices)")
    if isinstance(spec, str):
        raise ParameterError("lattice", f"unknown lattice {spec!r}; valid: {', '.join(LATTICES)}")
    return Lattice.custom(spec)
