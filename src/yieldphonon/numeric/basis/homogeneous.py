r"""The homogeneous criteria of a crystal with a basis on its relaxed path: long waves (relaxed and affine) and Born.

``long-wave`` (relaxed)
    Strong ellipticity of the relaxed acoustic tensor: E(gamma) = min over unit u of lambda_min(Lambda_2(u)) > 0,
    Lambda_2(u) = u_j u_l T_jl / M with T the Schur complement of the optical block
    (:func:`~yieldphonon.numeric.basis.dynmat.relaxed_tensor`; eqmain:lambda_0 on the relaxed crystal).
``long-wave-unrelaxed``
    The same with the sublattices clamped (T the affine tensor at s = 0,
    :func:`~yieldphonon.numeric.basis.dynmat.affine_tensor`), for contrast only: the affine crystal is not in
    equilibrium (its internal forces do not vanish), so this is not a stability criterion of a real state.
``born``
    Born's criterion for the stressed crystal with the relaxed elastic constants
    C_ijkl = A_ijkl - delta_ik sigma_jl (A = T_rel / V unsymmetrised, sigma the relaxed Cauchy stress): Wallace's B
    positive definite (:func:`~yieldphonon.numeric.elastic.born_matrix_from`, the Bravais code's own matrix).

How it works
------------
The tensors of every scan strain of the :class:`~yieldphonon.numeric.basis.track.PathTrack` are stacked and
searched in one batch by the Bravais machinery, fed the tensor instead of a model: in 2D exactly over the
circle (:func:`~yieldphonon.numeric.lambda2_2d.circle_min_lambda`), in 3D on the direction grid polished by
Newton's method (:func:`~yieldphonon.numeric.longwave.screen`; the bracket's stable end is checked again by the
full :func:`~yieldphonon.numeric.longwave.min_over_sphere` and the scan steps back if a valley was missed).
The first sign change is solved by :func:`~yieldphonon.numeric.roots.bracketed_root` (Illinois regula falsi
with bisection: no derivative of the relaxed tensor is needed) with the global search at every strain, to
about 4 eps relative. Every strain is signed. Units d = m = kappa = 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from yieldphonon.numeric.basis.dynmat import affine_tensor, relaxed_tensor
from yieldphonon.numeric.elastic import born_matrix_from, born_min_from
from yieldphonon.numeric.lambda2_2d import circle_minima
from yieldphonon.numeric.longwave import (
    SoftDirection,
    _grid_outer,
    min_over_sphere,
    screen,
)
from yieldphonon.numeric.roots import bracketed_root

__all__ = ["Root", "born_root", "born_value", "ellipticity_value", "long_wave_root", "relaxed_elastic"]

REST_RTOL = 1e-12
"""E(0) <= this times the largest eigenvalue at rest: unstable at rest."""


@dataclass(frozen=True)
class Root:
    """Where a criterion fails on the path.

    Attributes
    ----------
    gamma : float or None
        Signed strain (0.0: unstable at rest; None: holds on the relaxed path as far as it reaches).
    payload : object
        The criterion's mode there (a :class:`~yieldphonon.numeric.longwave.SoftDirection`, or a Born strain
        (d, d)), None where it holds.
    value_at_rest : float
        The criterion's value at gamma = 0.
    """

    gamma: float | None
    payload: object = None
    value_at_rest: float = math.nan


def _tensor(st, relaxed):
    return relaxed_tensor(st) if relaxed else affine_tensor(st)


def _search(T, warm=None) -> SoftDirection:
    """The global minimum of lambda_min(u u T) over directions (2D exactly over the circle; 3D grid + Newton)."""
    d = T.shape[0]
    if d == 2:
        phi, L = circle_minima(T[None])
        w, V = np.linalg.eigh(L[0])
        u = np.array([math.cos(0.5 * phi[0]), math.sin(0.5 * phi[0])])
        return SoftDirection(u=u, value=float(w[0]), polarisation=V[:, 0], eigenvalues=w, iterations=0)
    return min_over_sphere(T, extra=None if warm is None else np.asarray(warm, dtype=float)[None, :])


def ellipticity_value(st, relaxed=True, warm=None) -> SoftDirection:
    """min over u of lambda_min(Lambda_2(u)) at one state, Lambda_2 = u u T / M (relaxed or affine T)."""
    sd = _search(_tensor(st, relaxed), warm)
    M = float(np.sum(st.arrays.masses))
    return SoftDirection(u=sd.u, value=sd.value / M, polarisation=sd.polarisation, eigenvalues=sd.eigenvalues / M,
                         iterations=sd.iterations)


def long_wave_root(track, relaxed=True) -> Root:
    """The first strain on the path where strong ellipticity of the relaxed (or affine) acoustic tensor fails.

    Parameters
    ----------
    track : PathTrack
    relaxed : bool
        The relaxed tensor (the ``long-wave`` criterion) or the affine one (``long-wave-unrelaxed``).

    Returns
    -------
    Root
        ``payload``: the :class:`~yieldphonon.numeric.longwave.SoftDirection` at the root (u_c, its soft
        polarisation, Lambda_2's eigenvalues per unit mass).
    """
    model = track.model
    d = model.dim
    if relaxed:
        gs, states = track.gammas, track.states
    else:
        from yieldphonon.numeric.basis.track import scan_grid

        gs = model.sense * scan_grid(model)
        states = [track.affine(g) for g in gs]
    Ts = np.array([_tensor(st, relaxed) for st in states])
    rest = _search(Ts[0])
    scale = float(np.abs(_grid_outer(d, 90 if d == 3 else 36) @ Ts[0].reshape(d * d, d * d)).max())
    if not rest.value > REST_RTOL * scale:
        return Root(0.0, rest, rest.value)
    if d == 2:
        vals = np.array([_search(T).value for T in Ts])
    else:
        vals = np.empty(len(gs))
        vals[0] = rest.value
        vals[1:] = screen(Ts[1:])[0]
    neg = np.nonzero(vals <= 0)[0]
    if neg.size == 0:
        return Root(None, None, rest.value)
    i = int(neg[0])
    lo = _search(Ts[i - 1])
    while d == 3 and i > 1 and not lo.value > 0:  # the screen missed a valley that the full search sees
        i -= 1
        lo = _search(Ts[i - 1])
    if not lo.value > 0:
        return Root(0.0, rest, rest.value)
    hi = _search(Ts[i])
    state_of = track.state if relaxed else track.affine
    last = [hi.u]

    def f(g):
        sd = _search(_tensor(state_of(g), relaxed), last[0])
        last[0] = sd.u
        return sd.value, sd

    g, _, sd = bracketed_root(f, float(gs[i - 1]), float(gs[i]), (lo.value, lo), (hi.value, hi),
                              method="long-wave criterion of a crystal with a basis (regula falsi on min_u lambda_min)")
    sd = ellipticity_value(state_of(g), relaxed, last[0])
    return Root(float(g), sd, rest.value / float(np.sum(model.masses)))


def relaxed_elastic(st, volume) -> tuple[np.ndarray, np.ndarray]:
    """(C_ijkl (d, d, d, d), sigma_ij (d, d)) of the relaxed state: C = T_rel[j, l, i, k] / V - delta_ik sigma_jl.

    Units kappa d^(alpha+1-dim). For a 1-site basis these are :func:`~yieldphonon.numeric.elastic.elastic_constants`
    and :func:`~yieldphonon.numeric.elastic.stress`.
    """
    T = relaxed_tensor(st, symmetric=False)
    A = np.einsum("jlik->ijkl", T) / volume
    sig = st.stress(volume)
    d = st.dim
    return A - np.einsum("ik,jl->ijkl", np.eye(d), sig), sig


def born_value(model, st) -> tuple[float, np.ndarray]:
    """(Born's smallest eigenvalue, its eigen-strain (d, d)) at a relaxed state (Mandel notation, relaxed C)."""
    C, sig = relaxed_elastic(st, model.volume(st.gamma))
    return born_min_from(born_matrix_from(C, sig), model.dim)


def born_root(track) -> Root:
    """The first strain on the relaxed path where Born's criterion (relaxed C, with the stress terms) fails.

    ``payload``: the symmetric eigen-strain (d, d) (unit Frobenius norm in Mandel's weights) that loses its
    stiffness first.
    """
    model = track.model
    vals = np.array([born_value(model, st)[0] for st in track.states])
    w0, e0 = born_value(model, track.states[0])
    if not w0 > 0:
        return Root(0.0, e0, w0)
    neg = np.nonzero(vals <= 0)[0]
    if neg.size == 0:
        return Root(None, None, w0)
    i = int(neg[0])

    def f(g):
        w, e = born_value(model, track.state(g))
        return w, e

    g, _, e = bracketed_root(f, float(track.gammas[i - 1]), float(track.gammas[i]), (vals[i - 1], None),
                             (vals[i], None), method="Born criterion of a crystal with a basis")
    if e is None:
        e = born_value(model, track.state(g))[1]
    return Root(float(g), e, w0)
