r"""Athermal quasistatic (AQS) shear of the periodic crystal, 2D and 3D (Fig. 2b).

The embedded DEM engine: no LAMMPS, any potential of the model (Hertz,
Hooke, WCA, power laws, ``lj:RC``, user potentials), any lattice and
orientation, any affine loading. Each strain step maps the configuration
affinely into the box at the new strain (fractional coordinates fixed,
``H(gamma) = H(0) F(gamma)^T``) and minimises the pair energy
(:mod:`yieldphonon.dem.pairs`) with particle 0 held fixed (no translation
zero modes): ``scipy.optimize.minimize(method="trust-exact")`` with the
analytic Hessian for up to :data:`DENSE_MAX` degrees of freedom,
``"trust-ncg"`` with sparse Hessian-vector products beyond (faster there,
and as precise). Units
d = m = kappa = 1; ``sigma_xy = -P_xy``.

How the drop is found
---------------------
Below yield the affinely sheared perfect crystal is an exact stationary point
(every particle is an inversion centre) and a minimum: the seeded ``1e-8 d``
displacements relax away and the state stays *on the lattice branch*, where
the stress is :func:`yieldphonon.numeric.elastic.stress` (eqmain:stress). Past
the Hessian yield strain the same crystal is still stationary but a saddle,
and a minimiser started on it has no gradient to follow. So after every
minimisation the lowest eigenvalue of the Hessian is computed (dense
``scipy.linalg.eigh`` or, for large systems, ``scipy.sparse.linalg.eigsh`` in
shift-invert mode); if it is below ``-neg_tol`` times the Hessian's scale, the
state is pushed along that eigenvector (the sign of lower energy) by ``push``
and minimised again, until it is a true minimum. A step *leaves the branch*
when its relaxed state differs from the affinely mapped previous state by
more than ``branch_tol`` (modulo box vectors and a translation); the first
such step is bisected from the last stable state down to ``gamma_tol``.
``gamma_drop`` is the stable end of that bracket: the Hessian gamma_c of the
same crystal (:func:`yieldphonon.numeric.lattice.lattice_yield` with the
cell's S) up to ``gamma_tol`` and the eigenvalue threshold.

Crystals with a basis (:class:`~yieldphonon.dem.basis_cell.BasisCell`)
-----------------------------------------------------------------------
The run starts from the relaxed crystal at gamma_start; the lattice branch is
the relaxed path, on which the sublattices move by their internal shifts
s(gamma) at each step. So a step leaves the branch when the displacement of
some particle differs from its *sublattice's* mean by more than
``branch_tol`` (the primitive cell's periodicity breaks); after each
minimisation Newton steps on the gradient polish the state to its rounding
floor (:func:`relax`, ``polish``). ``gamma_drop`` is then the strain where the
lowest omega^2 of the relaxed crystal over the box's wave vectors reaches 0
(:func:`~yieldphonon.dem.basis_cell.supercell_yield`). A zone-centre optical
instability keeps that periodicity and is not marked as a departure here.
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np
import scipy.linalg
import scipy.sparse.linalg as spla
from scipy.optimize import minimize

from yieldphonon.dem.basis_cell import BasisCell
from yieldphonon.dem.periodic import wrap
from yieldphonon.dem.result import DemResult

__all__ = ["relax", "lowest_mode", "run_aqs", "DENSE_MAX"]

DENSE_MAX = 200
"""Degrees of freedom up to which dense Hessians (trust-exact, eigh) are used (the paper's 6 x 6: 70)."""


def lowest_mode(H, dense_max=DENSE_MAX):
    """Lowest eigenvalue and unit eigenvector of a symmetric (sparse or dense) Hessian.

    Dense (``H.shape[0] <= DENSE_MAX``): ``scipy.linalg.eigh`` restricted to the
    first eigenpair. Sparse: ``eigsh`` in shift-invert mode about
    ``-1e-3 max|diag H|`` (the eigenvalues nearest the shift; the lowest of
    four is returned), which finds the small and negative eigenvalues that
    matter here without a full diagonalisation.

    Returns
    -------
    (float, ndarray of shape (m,))
    """
    m = H.shape[0]
    if m <= max(dense_max, 8):
        Hd = H.toarray() if hasattr(H, "toarray") else np.asarray(H)
        w, v = scipy.linalg.eigh(Hd, subset_by_index=[0, 0])
        return float(w[0]), v[:, 0]
    scale = float(np.max(np.abs(H.diagonal())))
    w, v = spla.eigsh(H.tocsc(), k=min(4, m - 2), sigma=-1e-3 * scale, which="LM", tol=1e-12)
    k = int(np.argmin(w))
    return float(w[k]), v[:, k] / np.linalg.norm(v[:, k])


def relax(system, pos, *, gtol=1e-13, neg_tol=1e-12, push=1e-2, max_restarts=50, maxiter=5000, dense_max=DENSE_MAX,
          polish=False):
    """Minimise the pair energy in a fixed box, escaping saddles along the unstable mode.

    Parameters
    ----------
    system : PairSystem
        The box and the potential.
    pos : ndarray, shape (n, dim)
        Starting positions; particle 0 stays where it is.
    gtol : float
        Gradient-norm tolerance of the minimiser.
    neg_tol : float
        A relaxed state whose lowest Hessian eigenvalue is below
        ``-neg_tol * max|diag H|`` is a saddle: it is pushed by ``push``
        (Euclidean norm, units d) along the eigenvector and minimised again.
    push : float
    max_restarts : int
    maxiter : int
        Iterations per minimisation.
    dense_max : int
        Dense linear algebra up to this many degrees of freedom, sparse beyond.
    polish : bool
        After each minimisation, Newton steps on the gradient (H dx = -g, the exact Hessian) while they
        reduce its norm, at most 8. The trust-region minimiser judges its steps by energy differences, which
        float64 resolves only to about eps E: started far from the minimum (a crystal with a basis, whose
        internal shifts move by ds/dgamma dgamma per step) it stops with |g| ~ 1e-10 above gtol; the polish
        reaches the gradient's rounding floor. (Off for Bravais crystals, which start at a stationary point.)

    Returns
    -------
    pos : ndarray, shape (n, dim)
        Relaxed positions, wrapped into the box.
    info : dict
        ``iterations`` (summed), ``restarts`` (saddle escapes), ``lam_min``
        (lowest Hessian eigenvalue at the result, particle 0 fixed).
    """
    n, d = pos.shape
    p0 = np.array(pos[0], dtype=float)
    dense = (n - 1) * d <= dense_max
    last = {"x": None}

    def full(x):
        return np.vstack([p0, x.reshape(n - 1, d)])

    def eg(x):
        if last["x"] is None or not np.array_equal(x, last["x"]):
            e, g = system.energy_gradient(full(x))
            last.update(x=np.array(x), e=e, g=g[1:].ravel(), H=None)
        return last

    def fun(x):
        return eg(x)["e"]

    def jac(x):
        return eg(x)["g"]

    def hess_sparse(x):
        c = eg(x)
        if c["H"] is None:
            c["H"] = system.hessian(full(x))[d:, d:]
        return c["H"]

    def hess(x):
        return hess_sparse(x).toarray()

    def hessp(x, p):
        return hess_sparse(x) @ p

    x = pos[1:].ravel().astype(float)
    iters = restarts = 0
    while True:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if dense:
                res = minimize(fun, x, jac=jac, hess=hess, method="trust-exact",
                               options={"gtol": gtol, "maxiter": maxiter})
            else:
                res = minimize(fun, x, jac=jac, hessp=hessp, method="trust-ncg",
                               options={"gtol": gtol, "maxiter": maxiter})
        x = res.x
        iters += int(res.nit)
        if polish:
            x = _polish(x, jac, hess_sparse, gtol)
        Hs = hess_sparse(x)
        lam, v = lowest_mode(Hs, dense_max)
        scale = float(np.max(np.abs(Hs.diagonal()))) or 1.0
        if lam >= -neg_tol * scale or restarts >= max_restarts:
            break
        restarts += 1
        step = push * v
        x = x + step if fun(x + step) <= fun(x - step) else x - step
    return wrap(full(x), system.H), {"iterations": iters, "restarts": restarts, "lam_min": lam,
                                     "gradient_norm": float(np.linalg.norm(jac(x)))}


def _polish(x, jac, hess_sparse, gtol, max_steps=8):
    """Newton steps ``H dx = -g`` while they reduce |g| (and |g| > gtol); ``x`` if none does."""
    g = jac(x)
    gn = float(np.linalg.norm(g))
    for _ in range(max_steps):
        if gn <= gtol:
            break
        try:
            dx = spla.spsolve(hess_sparse(x).tocsc(), -g)
        except RuntimeError:  # singular
            break
        if not np.all(np.isfinite(dx)):
            break
        g_new = jac(x + dx)
        gn_new = float(np.linalg.norm(g_new))
        if not gn_new < gn:
            break
        x, g, gn = x + dx, g_new, gn_new
    return x


def _nonaffine(a, b, H, groups=None):
    """Largest displacement between two configurations, modulo box vectors and a common translation.

    ``groups`` (n,) int: a crystal with a basis, whose sublattices move by their internal shifts; the mean
    displacement of each group (sublattice) is removed instead of the overall one, so only a change that
    breaks the primitive cell's periodicity counts.
    """
    frac = np.linalg.solve(H.T, (a - b).T).T
    frac -= np.round(frac)
    dd = frac @ H
    if groups is None:
        dd -= dd.mean(axis=0)
    else:
        for g in np.unique(groups):
            dd[groups == g] -= dd[groups == g].mean(axis=0)
    return float(np.max(np.linalg.norm(dd, axis=1)))


def _map(pos, H_old, H_new):
    """Affine map keeping fractional coordinates."""
    return np.linalg.solve(H_old.T, pos.T).T @ H_new


def run_aqs(model, cell, gamma_start, gamma_end, *, dgamma=1e-3, gamma_tol=1e-10, noise=1e-8, branch_tol=1e-6,
            neg_tol=1e-12, seed=0, monitor=None, dense_max=DENSE_MAX) -> DemResult:
    """Quasistatic shear of ``cell`` from ``gamma_start`` to ``gamma_end`` (engine ``"aqs"``).

    Arguments are validated by :func:`yieldphonon.dem.run.run_dem`, the public
    entry point.

    Parameters
    ----------
    model : Model
    cell : Cell
    gamma_start, gamma_end : float
        Signed strains; the run goes from the first to the second.
    dgamma : float
        Plain strain step (positive; its sign follows the run).
    gamma_tol : float
        Width to which the first departure from the lattice branch is bisected.
    noise : float
        Amplitude (d) of the uniform random initial displacements.
    branch_tol : float
        Non-affine displacement (d) that marks a departure from the branch.
    neg_tol : float
        Relative eigenvalue threshold of a saddle (:func:`relax`).
    seed : int
    monitor : Monitor, optional
        Progress and interruption (:class:`yieldphonon.dem.progress.Monitor`).
    dense_max : int
        Passed to :func:`relax`.

    Returns
    -------
    DemResult
        ``step`` counts minimisations; ``meta`` has ``saddle_escapes``,
        ``lam_min_before_drop`` (lowest Hessian eigenvalue at gamma_drop, >= 0
        and -> 0 with gamma_tol) and ``interrupted``; a crystal with a basis
        (:class:`~yieldphonon.dem.basis_cell.BasisCell`) also ``shift_before_drop``,
        the internal shifts (n_sites x dim, units d) read from the particle
        positions at gamma_drop (:meth:`~yieldphonon.dem.basis_cell.BasisCell.read_shifts`; None without a drop).
    """
    t0 = time.perf_counter()
    direction = 1.0 if gamma_end > gamma_start else -1.0
    H = cell.box(gamma_start)
    system = cell.pair_system(H)
    polish = isinstance(cell, BasisCell)  # a crystal with a basis: the shifts move each step (see relax)
    pos, info = relax(system, cell.positions(gamma_start, noise=noise, seed=seed), neg_tol=neg_tol,
                      dense_max=dense_max, polish=polish)
    n_min, restarts = 1, info["restarts"]
    gam, sig, ene, con, stp = [], [], [], [], []

    def record(g, p, s):
        gam.append(float(g))
        sig.append(float(s.stress(p)[0, 1]))
        ene.append(s.energy(p))
        con.append(s.contacts(p))
        stp.append(n_min)

    def step_to(g_new, p, H_old):
        """Affine map of ``p`` from box ``H_old`` to the box at ``g_new``, then relax: (H, system, trial, relaxed, info)."""
        nonlocal n_min, restarts
        H_new = cell.box(g_new)
        s = cell.pair_system(H_new)
        trial = _map(p, H_old, H_new)
        relaxed, info = relax(s, trial, neg_tol=neg_tol, dense_max=dense_max, polish=polish)
        n_min += 1
        restarts += info["restarts"]
        return H_new, s, trial, relaxed, info

    record(gamma_start, pos, system)
    groups = cell.site_index if isinstance(cell, BasisCell) else None  # a BasisCell: per-sublattice shifts are on the branch
    on_branch = _nonaffine(pos, cell.positions(gamma_start), H, groups) < branch_tol
    gamma_drop = sigma_drop = lam_drop = math.nan
    shift_drop = None
    total = max(1, math.ceil(abs(gamma_end - gamma_start) / dgamma - 1e-9))
    k_done = 0
    interrupted = False
    g = gamma_start
    while direction * (gamma_end - g) > 1e-15:
        if monitor is not None and monitor.stop:
            interrupted = True
            break
        g_next = g + direction * dgamma
        if direction * (g_next - gamma_end) > 0:
            g_next = gamma_end
        H_next, sys_next, trial, new, info = step_to(g_next, pos, H)
        if on_branch and _nonaffine(new, trial, H_next, groups) > branch_tol:
            lo, pos_lo, H_lo, lam_lo = g, pos, H, math.nan
            hi, pos_hi, H_hi, sys_hi = g_next, new, H_next, sys_next
            while abs(hi - lo) > gamma_tol:
                mid = 0.5 * (lo + hi)
                H_mid, sys_mid, t_mid, r_mid, info = step_to(mid, pos_lo, H_lo)
                if _nonaffine(r_mid, t_mid, H_mid, groups) > branch_tol:
                    hi, pos_hi, H_hi, sys_hi = mid, r_mid, H_mid, sys_mid
                else:
                    lo, pos_lo, H_lo, lam_lo = mid, r_mid, H_mid, info["lam_min"]
                    record(lo, pos_lo, sys_mid)
            gamma_drop, lam_drop = lo, lam_lo
            sigma_drop = float(cell.pair_system(H_lo).stress(pos_lo)[0, 1])
            if isinstance(cell, BasisCell):
                shift_drop = cell.read_shifts(pos_lo, lo)[0].tolist()
            on_branch = False
            record(hi, pos_hi, sys_hi)
            g, pos, H = hi, pos_hi, H_hi
        else:
            record(g_next, new, sys_next)
            g, pos, H = g_next, new, H_next
        k_done = min(total, math.ceil(abs(g - gamma_start) / dgamma - 1e-9))
        if monitor is not None:
            monitor.update(k_done, gamma=g, sigma_xy=sig[-1])

    return DemResult(
        gamma=np.array(gam), sigma_xy=np.array(sig), energy=np.array(ene), contacts=np.array(con),
        step=np.array(stp), engine="aqs", gamma_drop=gamma_drop, sigma_before_drop=sigma_drop, steps=n_min,
        seconds=time.perf_counter() - t0, particles=cell.particles, ranks=1, cell=cell.describe(),
        model=model.describe(), complete=not interrupted, sense=int(model.sense),
        meta={"gamma_start": float(gamma_start), "gamma_end": float(gamma_end), "dgamma": float(dgamma),
              "gamma_tol": float(gamma_tol), "noise": float(noise), "branch_tol": float(branch_tol),
              "neg_tol": float(neg_tol), "seed": int(seed), "saddle_escapes": int(restarts),
              "lam_min_before_drop": float(lam_drop), "interrupted": interrupted,
              "minimiser": "trust-exact" if (cell.particles - 1) * cell.dim <= dense_max else "trust-ncg",
              **({"shift_before_drop": shift_drop} if isinstance(cell, BasisCell) else {})},
    )
