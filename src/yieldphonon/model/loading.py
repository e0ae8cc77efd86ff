"""Loading paths F(gamma) = I + gamma G, affine in the strain gamma (lab frame).

``simple-shear`` (the paper's x -> x + gamma y, G = e_x e_y^T, det F = 1),
``pure-shear`` (x -> (1 + gamma) x, y -> (1 - gamma) y, G = diag(1, -1): the
*linear* pure shear, det F = 1 - gamma^2, so the volume shrinks by gamma^2 --
not the volume-preserving pure shear of the literature, diag(1 + gamma,
1/(1 + gamma)) or exp(gamma G), which is not affine in gamma), or any G from
Python. Every path is affine in gamma because the bond geometry
|R|^2 = a^2 |e|^2 (1 + lin gamma + quad gamma^2) depends on it; every
volume-dependent quantity takes the deformed volume V(0) |det F(gamma)|
(:meth:`yieldphonon.model.Model.volume`). The *sense*
says which way the crystal is loaded: ``positive`` follows gamma > 0,
``negative`` gamma < 0 (for simple shear: shearing along -x), so a yield
strain is a signed number. Entries of G are exact expressions.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from yieldphonon.errors import ParameterError
from yieldphonon.expressions import evaluate, parse
from yieldphonon.model.values import read_only as _read_only

__all__ = ["Loading", "parse_loading", "SENSES"]

SENSES = ("positive", "negative")


@dataclass(frozen=True)
class Loading:
    """F(gamma) = I + gamma G with a loading sense.

    Attributes
    ----------
    name : str
    G : tuple of tuple of Expr, shape (dim, dim)
    sense : int
        +1 (load towards gamma > 0) or -1.
    """

    name: str
    G_exact: tuple
    sense: int = 1

    @cached_property
    def G(self) -> np.ndarray:
        """G as floats, shape (dim, dim)."""
        return _read_only(np.array([[evaluate(x) for x in row] for row in self.G_exact]))

    @property
    def dim(self):
        return len(self.G_exact)

    @cached_property
    def key(self) -> tuple:
        """The identity: the name, the exact G (expression trees) and the sense."""
        return (self.name, tuple(tuple(x.node for x in r) for r in self.G_exact), self.sense)

    def F(self, gamma) -> np.ndarray:
        """The deformation gradient, shape (..., dim, dim) for ``gamma`` of shape (...)."""
        g = np.asarray(gamma, dtype=float)
        return np.eye(self.dim) + g[..., None, None] * self.G

    @property
    def sense_name(self) -> str:
        return "positive" if self.sense > 0 else "negative"

    @property
    def label(self) -> str:
        return f"{self.name} ({self.sense_name})"


def _eye(dim):
    return [["0"] * dim for _ in range(dim)]


@lru_cache(maxsize=16)
def _named(name, dim, sense) -> Loading:
    """The built-in loading ``name`` (one shared, immutable object per dimension and sense: every model of a map
    asks for it)."""
    G = _eye(dim)
    if name == "simple-shear":
        G[0][1] = "1"
    else:
        G[0][0], G[1][1] = "1", "-1"
    return Loading(name, tuple(tuple(parse(x) for x in r) for r in G), sense)


def parse_loading(spec, dim, sense="positive", name="loading") -> Loading:
    """A :class:`Loading` from ``"simple-shear"``, ``"pure-shear"``, a G matrix or a Loading.

    Parameters
    ----------
    spec : str or array_like or Loading
    dim : int
    sense : {"positive", "negative"} or +1/-1
    """
    if isinstance(sense, str):
        if sense not in SENSES:
            raise ParameterError("sense", f"must be positive or negative, got {sense!r}")
        s = 1 if sense == "positive" else -1
    elif sense in (1, -1):
        s = int(sense)
    else:
        raise ParameterError("sense", f"must be positive or negative, got {sense!r}")
    if isinstance(spec, Loading):
        if spec.dim != dim:
            raise ParameterError(name, f"loading is {spec.dim}D but the lattice is {dim}D")
        return Loading(spec.name, spec.G_exact, s)
    if spec is None or (isinstance(spec, str) and spec in ("simple-shear", "pure-shear")):
        return _named(spec or "simple-shear", dim, s)
    if isinstance(spec, str):
        raise ParameterError(name, f"must be simple-shear, pure-shear or a {dim} x {dim} matrix G, got {spec!r}")
    rows = [list(r) for r in spec]
    if len(rows) != dim or any(len(r) != dim for r in rows):
        raise ParameterError(name, f"G must be a {dim} x {dim} matrix")
    G = tuple(tuple(parse(x, (), name=name) for x in r) for r in rows)
    vals = np.array([[evaluate(x) for x in r] for r in G])
    if not np.any(vals):
        raise ParameterError(name, "G must not be zero")
    return Loading("affine", G, s)
