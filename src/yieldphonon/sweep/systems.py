r"""Shear systems of a 3D crystal: a plane normal n and a direction s in the plane, as an orientation.

Simple shear x -> x + gamma y shears along lab x = s on the planes with normal lab y = n
(z = s x n completes a right-handed frame). The map form of a sweep gives n and the
*shear angle* psi (degrees) in the plane, measured from a fixed in-plane reference:

    r0 = the unit projection of the crystal direction [1-10] on the plane,
    s(psi) = cos(psi) r0 + sin(psi) (n x r0).

[1-10] is never normal to a plane of the standard stereographic triangle [001]-[101]-[111]
(it has no z component, every normal there has n_z >= n_x >= n_y >= 0 and n_z > 0), so r0 is
defined and continuous over the whole triangle. Examples: n = [111], psi = 0 is s = [1-10]
(the README's orientation A); psi = 90 is s = [11-2] (B, positive sense) and psi = 270 its
negative sense; n = [001], psi = 45 is s = [100] (the cube axes, by cubic symmetry). The full
circle of psi holds both senses: shearing along -s is the negative sense along s.

The triangle is a fundamental domain of the cube group with inversion (48 operations) for the
normals, so a map over it and over the full circle of psi covers every shear system of a cubic
crystal once (up to the symmetry left inside the plane). :func:`triangle_normals` fills it
with a barycentric grid whose edges lie on the triangle's great circles.
"""

from __future__ import annotations

import math
import re

import numpy as np

from yieldphonon.errors import ParameterError

__all__ = ["CORNERS", "REFERENCE", "triangle_normals", "reference_direction", "shear_direction", "stereographic",
           "system_orientation", "parse_normal", "normal_label", "MAX_NORMALS"]

CORNERS = {"[001]": (0.0, 0.0, 1.0), "[101]": (1 / math.sqrt(2), 0.0, 1 / math.sqrt(2)),
           "[111]": (1 / math.sqrt(3), 1 / math.sqrt(3), 1 / math.sqrt(3))}
"""The corners of the standard stereographic triangle (unit vectors, crystal frame)."""
REFERENCE = (1.0, -1.0, 0.0)
"""The crystal direction whose projection on the plane is psi = 0."""
MAX_NORMALS = 100_000


def triangle_normals(n) -> np.ndarray:
    """About ``n`` unit normals filling the stereographic triangle [001]-[101]-[111], shape (N, 3), N >= n.

    A barycentric grid of level L (the smallest with (L + 1)(L + 2)/2 >= n points),
    i A + j B + k C (i + j + k = L) normalised, corners and edges included.

    Examples
    --------
    >>> triangle_normals(3).round(4).tolist()
    [[0.0, 0.0, 1.0], [0.7071, 0.0, 0.7071], [0.5774, 0.5774, 0.5774]]
    >>> len(triangle_normals(10))
    10
    """
    n = int(n)
    if not 1 <= n <= MAX_NORMALS:
        raise ParameterError("normal", f"the number of normals must be in [1, {MAX_NORMALS}], got {n}")
    A, B, C = (np.array(v) for v in CORNERS.values())
    if n == 1:
        return C[None, :].copy()
    L = 1
    while (L + 1) * (L + 2) // 2 < n:
        L += 1
    pts = []
    for i in range(L, -1, -1):  # from [001] towards the [101]-[111] edge
        for k in range(0, L - i + 1):
            j = L - i - k
            v = i * A + j * B + k * C
            pts.append(v / np.linalg.norm(v))
    return np.array(pts)


def reference_direction(n) -> np.ndarray:
    """r0: the unit projection of :data:`REFERENCE` on the plane of normal ``n`` (unit), shape (3,)."""
    n = np.asarray(n, dtype=float)
    r = np.asarray(REFERENCE, dtype=float)
    p = r - (r @ n) * n
    norm = np.linalg.norm(p)
    if norm < 1e-8:
        raise ParameterError("normal", f"the reference direction [1-10] is normal to the plane {normal_label(n)}: "
                                       "its shear angle is undefined (use a normal of the stereographic triangle)")
    return p / norm


def shear_direction(n, psi_deg) -> np.ndarray:
    """s(psi) = cos(psi) r0 + sin(psi) (n x r0) for a unit normal ``n``, psi in degrees, shape (3,)."""
    n = np.asarray(n, dtype=float)
    r0 = reference_direction(n)
    t = math.radians(float(psi_deg))
    return math.cos(t) * r0 + math.sin(t) * np.cross(n, r0)


def stereographic(n) -> np.ndarray:
    """Stereographic projection (from -z onto the equatorial plane) of unit normals, shape (..., 2)."""
    n = np.asarray(n, dtype=float)
    return n[..., :2] / (1.0 + n[..., 2:3])


_COMPACT = re.compile(r"^\[?\s*((?:-?\d){3})\s*\]?$")
_SEPARATED = re.compile(r"^\[?\s*(-?\d+)\s*[, ]\s*(-?\d+)\s*[, ]\s*(-?\d+)\s*\]?$")


def parse_normal(value, name="normal") -> np.ndarray:
    """A unit normal (crystal frame) from three numbers or Miller text (``"[111]"``, ``"1-10"``, ``"1,1,2"``)."""
    if isinstance(value, str):
        t = value.strip()
        m = _COMPACT.match(t)
        if m:
            vals = [int(x) for x in re.findall(r"-?\d", m.group(1))]
        else:
            m = _SEPARATED.match(t)
            if not m or len(t) > 40:
                raise ParameterError(name, f"a plane normal is three Miller indices such as '[111]' or '1,1,2', "
                                           f"got {value!r}")
            vals = [int(x) for x in m.groups()]
        v = np.array(vals, dtype=float)
    else:
        try:
            v = np.array(value, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ParameterError(name, f"a plane normal is three numbers, got {value!r}") from None
        if v.shape != (3,):
            raise ParameterError(name, f"a plane normal is three numbers (crystal frame), got {value!r}")
    if not np.all(np.isfinite(v)) or np.max(np.abs(v)) > 1e6:
        raise ParameterError(name, f"a plane normal must be finite and of modest size, got {value!r}")
    norm = np.linalg.norm(v)
    if not norm > 1e-12 * max(1.0, np.max(np.abs(v))):
        raise ParameterError(name, f"a plane normal must be nonzero, got {value!r}")
    return v / norm


def normal_label(n) -> str:
    """``"[0.5774 0.5774 0.5774]"``: a unit normal to 4 decimals."""
    return "[" + " ".join(f"{x:.4f}".replace("-0.0000", "0.0000") for x in np.asarray(n, dtype=float)) + "]"


def system_orientation(n, s) -> dict:
    """The orientation of the shear system (n, s) as the model takes it: ``{"normal": n, "direction": s}``.

    Crystal-frame floats (exact data: the model's identity is these numbers); lab x = s,
    y = n, z = s x n.
    """
    return {"normal": [float(x) for x in n], "direction": [float(x) for x in s]}
