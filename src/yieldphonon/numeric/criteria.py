"""The three stability criteria's results, typed (:mod:`~yieldphonon.numeric.stability` fills them).

Each criterion says where it fails on the loading path (``gamma``: signed strain; 0.0 unstable at rest;
None: not for |gamma| <= gamma_max) and how, in named fields; :meth:`Criterion.to_json` is its one
JSON form (``crystal --json``, the report's and the scenes' metrics), and ``detail`` that form without
``gamma``. Vectors are tuples of floats in the lab frame; strains are signed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Criterion", "LongWaveCriterion", "FiniteKCriterion", "BornCriterion"]


def _floats(v) -> tuple[float, ...] | None:
    return None if v is None else tuple(float(x) for x in v)


def _list(v):
    return None if v is None else list(v)


def nan_float(x) -> float:
    """A criterion's number for an output variable: NaN where it is None (the criterion holds on the path)."""
    return math.nan if x is None else float(x)


def nan_vector(v, dim) -> np.ndarray:
    """A criterion's vector (dim,) for an output variable: NaN where it is None."""
    return np.full(dim, math.nan) if v is None else np.asarray(v, dtype=float)


def tensor(e) -> tuple[tuple[float, ...], ...]:
    """A d x d array as a tuple of row tuples of floats (hashable, immutable)."""
    return tuple(tuple(float(x) for x in row) for row in e)


@dataclass(frozen=True, kw_only=True)
class Criterion:
    """One criterion on the path: ``name``, the signed strain ``gamma`` where it fails (None: it holds on the path)
    and ``unstable_at_rest`` (then ``gamma`` is 0.0)."""

    name: str
    gamma: float | None
    unstable_at_rest: bool = False

    def _json(self) -> dict[str, Any]:
        """The criterion's own fields, JSON-ready (each subclass lists its own)."""
        return {"unstable_at_rest": True} if self.unstable_at_rest else {}

    def to_json(self) -> dict[str, Any]:
        """JSON-ready: ``gamma`` and every field that says something (vectors as lists)."""
        return {"gamma": self.gamma, **self._json()}

    @property
    def detail(self) -> dict[str, Any]:
        """:meth:`to_json` without ``gamma`` (the report's per-criterion entry, as the files have it)."""
        out = self.to_json()
        del out["gamma"]
        return out


@dataclass(frozen=True, kw_only=True)
class LongWaveCriterion(Criterion):
    """Strong ellipticity (the continuum yield point, :func:`~yieldphonon.numeric.yielding.continuum_yield`).

    Attributes
    ----------
    kind : {"long-wave", "stiffness-jump"} or None
        A softening, or a bond's stiffness jumping as it crosses its cutoff (None: it does not fail).
    soft_direction, polarisation : tuple of float, shape (d,), or None
        u_c and the soft eigenvector of Lambda_2(u_c) (lab frame).
    theta_c : float or None
        The angle of u_c in 2D (radians, in [0, pi)); None in 3D.
    relative_error : float or None
        Bound on the relative error of ``gamma``.
    bond : tuple of int or None
        A stiffness jump's bond (coordinates n of the lattice vector).
    jump : float or None
        E just before minus just after the jump (units of lambda).
    note : str or None
        Why it does not fail on the path.
    """

    name: str = "long-wave"
    kind: str | None = None
    soft_direction: tuple[float, ...] | None = None
    theta_c: float | None = None
    polarisation: tuple[float, ...] | None = None
    relative_error: float | None = None
    bond: tuple[int, ...] | None = None
    jump: float | None = None
    note: str | None = None

    @classmethod
    def from_yield(cls, cy) -> LongWaveCriterion:
        """From a :class:`~yieldphonon.numeric.yielding.ContinuumYield`."""
        jump = cy.kind == "stiffness-jump"
        return cls(gamma=cy.gamma_c, kind=cy.kind, soft_direction=_floats(cy.u_c), theta_c=cy.theta_c,
                   polarisation=_floats(cy.polarisation), relative_error=cy.error,
                   bond=tuple(int(x) for x in cy.bond) if jump else None, jump=cy.jump if jump else None)

    def line(self, label: str) -> str:
        """The yield point in one line (``yieldphonon yield``): gamma_c, how E reaches 0, the error bound, u_c."""
        how = ("long-wave" if self.kind == "long-wave" else f"stiffness jump: the bond n = {list(self.bond or ())} "
               "crosses its cutoff and lambda_min(Lambda_2) jumps below 0")
        th = self.theta_c
        where = (f", theta_c = {th:.15g} rad = {th / math.pi:.12g} pi" if th is not None
                 else f", soft direction u_c = {[round(x, 9) for x in self.soft_direction or ()]}")
        return (f"continuum ({label}): gamma_c = {self.gamma:.15g} ({how}; relative error <= "
                f"{self.relative_error:.1g}){where}")

    def _json(self) -> dict[str, Any]:
        out = super()._json()
        if self.kind is not None:
            out.update(kind=self.kind, soft_direction=_list(self.soft_direction), theta_c=self.theta_c,
                       polarisation=_list(self.polarisation), relative_error=self.relative_error)
        if self.bond is not None:
            out.update(bond=list(self.bond), jump=self.jump)
        if self.note is not None:
            out["note"] = self.note
        return out


@dataclass(frozen=True, kw_only=True)
class FiniteKCriterion(Criterion):
    """A phonon at an isolated wave vector away from k = 0 (:func:`~yieldphonon.numeric.finite_k.finite_k_yield`).

    Attributes
    ----------
    k, k_reduced : tuple of float, shape (d,), or None
        The soft wave vector (lab frame, 1/d) and its reduced coordinates (in (-1/2, 1/2]).
    k_over_bmin : float or None
        |k| / min |b_i|.
    lambda_min_over_k2 : float or None
        lambda_min(Lambda(k)) / |k|^2 there when unstable at rest (< 0).
    grid : int
        Zone grid points per reciprocal axis.
    keep_out : float or None
        The radius around k = 0 (in units of min |b_i|) left to the long-wave criterion, stated where it holds.
    not_after : float or None
        With ``path="first"``: the |gamma| up to which it was followed.
    """

    name: str = "finite-k"
    k: tuple[float, ...] | None = None
    k_reduced: tuple[float, ...] | None = None
    k_over_bmin: float | None = None
    lambda_min_over_k2: float | None = None
    grid: int = 0
    keep_out: float | None = None
    not_after: float | None = None

    @classmethod
    def from_result(cls, fk, keep_out: float, not_after: float | None = None) -> FiniteKCriterion:
        """From a :class:`~yieldphonon.numeric.finite_k.FiniteK` result."""
        found = fk.gamma is not None
        return cls(gamma=fk.gamma, unstable_at_rest=fk.gamma == 0.0, k=_floats(fk.k) if found else None,
                   k_reduced=_floats(fk.k_reduced) if found else None, k_over_bmin=fk.k_over_bmin if found else None,
                   lambda_min_over_k2=fk.lambda_min_over_k2 if fk.gamma == 0.0 else None, grid=int(fk.grid),
                   keep_out=None if found else keep_out, not_after=not_after)

    def _json(self) -> dict[str, Any]:
        if self.k is None:
            out: dict[str, Any] = {"grid": self.grid, "keep_out": self.keep_out}
        else:
            out = {"k": list(self.k), "k_reduced": _list(self.k_reduced), "k_over_bmin": self.k_over_bmin,
                   "grid": self.grid}
            if self.unstable_at_rest:
                out.update(unstable_at_rest=True, lambda_min_over_k2=self.lambda_min_over_k2)
        if self.not_after is not None:
            out["not_after"] = self.not_after
        return out


@dataclass(frozen=True, kw_only=True)
class BornCriterion(Criterion):
    """Born's criterion for the stressed crystal (:func:`~yieldphonon.numeric.stability.born_yield`).

    Attributes
    ----------
    strain_mode : tuple of tuple of float, shape (d, d), or None
        The homogeneous strain (a symmetric tensor, lab frame, unit Frobenius norm, as
        :func:`~yieldphonon.numeric.elastic.born_min_eigenvalue` returns it) that loses its stiffness first.
    min_eigenvalue : float or None
        Born's smallest eigenvalue at rest, when unstable there (< 0).
    """

    name: str = "born"
    strain_mode: tuple[tuple[float, ...], ...] | None = None
    min_eigenvalue: float | None = None

    def _json(self) -> dict[str, Any]:
        out = super()._json()
        if self.min_eigenvalue is not None:
            out["min_eigenvalue"] = self.min_eigenvalue
        if self.strain_mode is not None:
            out["strain_mode"] = [list(row) for row in self.strain_mode]
        return out

