"""The first Brillouin zone of the deformed crystal, exactly, and its section by a plane.

The zone is {k : |k| <= |k - G| for every reciprocal lattice vector G}, the
intersection of the half-spaces k.G <= |G|^2 / 2; only the G of a small shell
can bound it. In 2D (or in a plane through k = 0 spanned by orthonormal e_1,
e_2 in 3D) the section is a convex polygon, computed with
:class:`scipy.spatial.HalfspaceIntersection` (exact up to rounding, not a
contour of a mask).
"""

from __future__ import annotations

import itertools

import numpy as np

__all__ = ["zone_polygon"]


def _shell(b, n=2):
    d = b.shape[0]
    pts = [np.array(m) @ b for m in itertools.product(range(-n, n + 1), repeat=d) if any(m)]
    return np.array(pts)


def zone_polygon(model, gamma=0.0, plane=None) -> np.ndarray:
    """Vertices of the zone (its section by ``plane``), shape (n, 2), counter-clockwise, in plane coordinates.

    Parameters
    ----------
    model : Model
    gamma : float
    plane : ndarray, shape (dim, 2), optional
        Orthonormal columns e_1, e_2 spanning the plane (3D); default the kx-ky plane.

    Returns
    -------
    ndarray, shape (n, 2)
        Units 1/d (2 pi included).
    """
    from scipy.spatial import HalfspaceIntersection

    b = model.reciprocal_vectors(gamma)
    G = _shell(b, 2 if model.dim == 2 else 1)
    E = np.eye(model.dim)[:, :2] if plane is None else np.asarray(plane, dtype=float)
    # k = E s: s.(E^T G) <= |G|^2 / 2  ->  A s + c <= 0 with A = (E^T G)^T, c = -|G|^2 / 2
    A = G @ E
    c = -0.5 * np.einsum("ij,ij->i", G, G)
    keep = np.linalg.norm(A, axis=1) > 1e-12 * np.max(np.linalg.norm(A, axis=1))
    hs = HalfspaceIntersection(np.column_stack([A[keep], c[keep]]), np.zeros(2))
    v = hs.intersections
    ang = np.arctan2(v[:, 1], v[:, 0])
    v = v[np.argsort(ang)]
    # merge duplicates (several half-planes through one vertex)
    out = [v[0]]
    for p in v[1:]:
        if np.linalg.norm(p - out[-1]) > 1e-12 * np.linalg.norm(b):
            out.append(p)
    if len(out) > 1 and np.linalg.norm(out[0] - out[-1]) <= 1e-12 * np.linalg.norm(b):
        out.pop()
    return np.array(out)
