"""The dispersion curves of Fig. 3(b) and 3(c) as results: :class:`Angular` and :class:`SoftLine`.

Both describe themselves (:class:`~yieldphonon.outputs.Described`: ``variables``, ``summary``, ``text``;
``to_dataset``, ``to_json``) and read by key as the dictionaries they replace (``a["omega_over_k"]``).
Units d = m = kappa = 1; k includes 2 pi; strains are signed.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from yieldphonon.numeric.strain import strain_axis
from yieldphonon.outputs import Described, Variable

__all__ = ["Angular", "SoftLine"]


class _ByKey(Mapping):
    """Read a result's fields by name too (``r["k"]``): the dictionaries these types replace."""

    def __getitem__(self, key: str) -> Any:
        if key not in self._keys():
            raise KeyError(key)
        return getattr(self, key)

    def __iter__(self) -> Iterator[str]:
        return iter(self._keys())

    def __len__(self) -> int:
        return len(self._keys())

    def _keys(self) -> tuple[str, ...]:
        return tuple(getattr(self, "__dataclass_fields__", {}))


@dataclass(frozen=True, eq=False)
class Angular(_ByKey, Described):
    """omega_- / k against the angle at several k and strains (Fig. 3b; :func:`~yieldphonon.numeric.dispersion.angular`).

    Attributes
    ----------
    angle : ndarray, shape (n,)
        2D: the polar angle theta of k (radians); 3D: the angle from u_c in the map plane.
    k : ndarray, shape (n_k,)
    omega_over_k : ndarray, shape (n_strain, n_k, n)
        Signed omega_- / k.
    theta_c : float or None
        2D: theta_c of the continuum yield point (None without one); 3D: 0 (u_c is angle 0).
    strains : list of Strain
    """

    angle: np.ndarray
    k: np.ndarray
    omega_over_k: np.ndarray
    theta_c: float | None
    strains: list = field(default_factory=list)

    def variables(self, dgammas=None) -> dict:
        """angle, k, omega_-/k (strain x k x angle) and the strain axis (``dgammas``: the Delta_gamma asked for)."""
        return {"angle": Variable(self.angle, ("angle",), "rad", "polar angle (2D) or angle from u_c (3D)"),
                "k": Variable(self.k, ("k",), "wavenumber", "wave number"),
                "omega_over_k": Variable(self.omega_over_k, ("strain", "k", "angle"), "velocity", "omega_-/k"),
                **strain_axis(self.strains, dgammas)}

    def summary(self) -> dict:
        return {"angle": self.angle.tolist(), "k": self.k.tolist(), "gamma": [s.gamma for s in self.strains],
                "omega_over_k": self.omega_over_k.tolist(), "theta_c": self.theta_c}

    def text(self) -> str:
        """Per strain and k: the minimum of omega_-/k and the angle where it lies."""
        i = np.argmin(self.omega_over_k, axis=-1)
        return "\n".join(f"gamma = {st.gamma:.12g}, k = {kv:g}: min omega_-/k = {self.omega_over_k[s, j, i[s, j]]:.6g} "
                         f"at angle {self.angle[i[s, j]]:.6f} rad" for s, st in enumerate(self.strains)
                         for j, kv in enumerate(self.k))


@dataclass(frozen=True, eq=False)
class SoftLine(_ByKey, Described):
    """omega_- against k along a direction, u_c by default (Fig. 3c; :func:`~yieldphonon.numeric.dispersion.along_soft_direction`).

    Attributes
    ----------
    k : ndarray, shape (n_k,)
    omega_minus : ndarray, shape (n_strain, n_k)
        Signed omega_-.
    direction : ndarray, shape (dim,)
        The unit direction (lab frame).
    strains : list of Strain
    """

    k: np.ndarray
    omega_minus: np.ndarray
    direction: np.ndarray
    strains: list = field(default_factory=list)

    def variables(self, dgammas=None) -> dict:
        """k, omega_- (strain x k), the direction along ``dim`` and the strain axis."""
        return {"k": Variable(self.k, ("k",), "wavenumber", "wave number along u_c"),
                "omega_minus": Variable(self.omega_minus, ("strain", "k"), "frequency", "signed omega_-"),
                "direction": Variable(self.direction, ("dim",), "1", "u_c"), **strain_axis(self.strains, dgammas)}

    def summary(self) -> dict:
        return {"k": self.k.tolist(), "gamma": [s.gamma for s in self.strains],
                "omega_minus": self.omega_minus.tolist(), "direction": self.direction.tolist()}

    def text(self, label="") -> str:
        """The direction, then a table: k and omega_- at each strain, to the digits the strain supports.

        A strain given as Delta_gamma from gamma_c carries gamma_c's error (``Strain.abs_error``); omega_-^2 =
        A Delta_gamma k^2 + B k^4 + ... moves by at most that fraction of Delta_gamma, so a column shows
        -log10(abs_error / Delta_gamma) significant digits (1 to 11; 11 where the strain is exact). The arrays
        (``variables``, ``--json``, ``--out``) keep every digit.
        """
        names = ["k"] + [f"gamma={s.gamma:.6g}" for s in self.strains]
        lines = [f"omega_- along u_c = {np.round(self.direction, 9).tolist()} ({label})",
                 "  ".join(f"{n:>17}" for n in names)]
        formats = [" .10e"] + [f" .{_digits(s) - 1}e" for s in self.strains]
        lines += ["  ".join(f"{format(x, f):>17}" for x, f in zip(row, formats))
                  for row in zip(self.k.tolist(), *self.omega_minus.tolist())]
        return "\n".join(lines)


def _digits(st) -> int:
    """The significant digits of omega_- at a resolved strain: -log10 of its relative uncertainty (1 to 11)."""
    dg = st.dgamma
    rel = st.abs_error / abs(dg) if dg else 0.0
    if not rel > 1e-11:
        return 11
    return int(min(11, max(1, np.floor(-np.log10(rel)))))
