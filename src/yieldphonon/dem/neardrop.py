r"""The configurations around a LAMMPS run's stress drop and their overlap with the soft mode (``dem --dump-near-drop``).

:func:`dump_near_drop` replays a finished LAMMPS-engine run in-process from
its :class:`~yieldphonon.dem.deck.Protocol` (the engine's commands, the
engine's ``run`` chunks: on one rank the same trajectory bit for bit) up to
the sample after the first drop, and writes

``DIR/before.dump``, ``DIR/after.dump``
    LAMMPS text dumps (``ITEM: ATOMS id type radius x y z vx vy vz ix iy iz``,
    17 digits, the LAMMPS box with its tilt) at the last sample before the
    drop (:func:`~yieldphonon.dem.result.detect_drop`: before the fall began)
    and at the end of the fall (:func:`drop_end`: the first sample after
    which the stress falls by less than ``DROP_ONSET max|sigma|``, or the
    run's last sample).

How it works
------------
The non-affine displacement of the event is ``u_p = x_p' - x_p H^{-1} H'``
(row vectors; H, H' the boxes of the two samples' strains, the pairing of
:func:`~yieldphonon.dem.lammps.probe_tilt_pairing`), taken to its minimum
image in H' and without its mean (a rigid translation). The predicted soft
modes are the Hessian's at the yield strain of the same periodic crystal
(:func:`~yieldphonon.numeric.lattice.lattice_yield` of the box's S): for
every soft wave vector k (reduced coordinates x, ``k . R_p = 2 pi x . n_p``
with n_p the site's lattice coordinates) the lowest polarisation U of the
dynamical matrix at gamma_c (:func:`~yieldphonon.numeric.spectrum.eigenvectors`),
and the fields ``cos(k . R_p) U`` and ``sin(k . R_p) U``. The overlap is
``|Q^T u| / |u|`` for an orthonormal basis Q of their span (k and -k give
the same span; rank by SVD): 1 if the event moves the particles along the
soft modes only. A random field would give about ``sqrt(m / (n d - d))``
for m modes (``random_overlap``). The overlap is given for the whole drop
(before -> after) and for its first sample interval (``onset``), where the
instability is still linear.
"""

from __future__ import annotations

import os

import numpy as np

__all__ = ["drop_end", "dump_near_drop", "dump_text", "nonaffine_displacement", "replay", "soft_mode_overlap"]


def drop_end(sigma, i, sense=1) -> int:
    """Index of the sample where the fall that starts after sample ``i`` ends (the last sample if it never does)."""
    from yieldphonon.dem.result import DROP_ONSET

    s = sense * np.asarray(sigma, dtype=float)
    tol = DROP_ONSET * float(np.max(np.abs(s)))
    j = i + 1
    while j + 1 < s.size and s[j + 1] < s[j] - tol:
        j += 1
    return j


def replay(proto, steps) -> dict:
    """Run ``proto`` in-process (one rank) to the largest of ``steps``; the state at each of them.

    Returns
    -------
    dict
        ``{step: {"x", "v", "image" (n, 3), "box" (lo, hi, xy, yz, xz), "sigma_xy", "gamma"}}``.
    """
    from yieldphonon.dem.lammps import create_atoms, new_instance, snapshot

    wanted = sorted({int(s) for s in steps})
    out = {}
    lmp = new_instance()
    try:
        lmp.commands_string("\n".join(proto.setup + proto.region) + "\n")
        site = getattr(proto.cell, "site_index", None)  # a crystal with a basis: one atom type per site
        create_atoms(lmp, proto.positions, None if site is None else site + 1)
        lmp.commands_string("\n".join(proto.physics) + "\n")
        lmp.command("run 0")
        step = 0

        def keep(shift):
            snap = snapshot(lmp)
            xy = float(lmp.get_thermo("xy"))
            b = lmp.extract_box()
            out[step] = {"x": snap["x"], "v": snap["v"], "image": snap["image"],
                         "box": (list(b[0]), list(b[1]), b[2], b[3], b[4]),
                         "sigma_xy": -float(lmp.get_thermo("pxy")), "gamma": (xy - proto.xy0) / proto.ly - shift}

        if 0 in wanted:
            keep(0.0)
        while step < wanted[-1] and step < proto.total:
            k = min(proto.every, proto.total - step)
            lmp.command(f"run {k}")
            step += k
            if step in wanted:
                keep(proto.shift)
    finally:
        lmp.close()
    return out


def nonaffine_displacement(x0, x1, H0, H1) -> np.ndarray:
    """``x1 - x0 H0^{-1} H1`` at its minimum image in H1, without its mean; shape (n, dim) (rows: H's edges)."""
    u = x1 - np.linalg.solve(H0.T, x0.T).T @ H1
    f = np.linalg.solve(H1.T, u.T).T
    u = (f - np.round(f)) @ H1
    return u - u.mean(axis=0)


def soft_mode_overlap(model, cell, u) -> dict:
    """Overlap of the field ``u`` (n, dim) with the soft modes at gamma_c of the box's crystal (module docstring).

    Returns
    -------
    dict
        ``overlap``, ``modes`` (m), ``random_overlap``, ``gamma_c``, ``x_soft`` (reduced soft wave vectors),
        ``polarisations`` (one per soft k), ``kind``.
    """
    from yieldphonon.numeric.lattice import lattice_yield
    from yieldphonon.numeric.spectrum import eigenvectors

    ly = lattice_yield(model, cell.supercell)
    n_sites = cell.frac_sites @ cell.basis  # lattice coordinates (up to a common shift: a constant phase)
    fields, pols = [], []
    for k, x in zip(ly.k_soft, ly.x_soft):
        _, V = eigenvectors(model, np.asarray(k, dtype=float), ly.gamma_c)
        U = np.asarray(V)[:, 0]
        pols.append(U.tolist())
        phase = 2.0 * np.pi * (n_sites @ np.asarray(x, dtype=float))
        fields += [np.outer(np.cos(phase), U).ravel(), np.outer(np.sin(phase), U).ravel()]
    M = np.array(fields).T
    Q, sv, _ = np.linalg.svd(M, full_matrices=False)
    Q = Q[:, sv > 1e-9 * sv.max()]
    flat = np.asarray(u, dtype=float).ravel()
    norm = float(np.linalg.norm(flat))
    dof = flat.size - cell.dim
    return {"overlap": float(np.linalg.norm(Q.T @ flat)) / norm if norm > 0 else None, "modes": int(Q.shape[1]),
            "random_overlap": float(np.sqrt(Q.shape[1] / dof)), "gamma_c": float(ly.gamma_c),
            "x_soft": np.asarray(ly.x_soft).tolist(), "polarisations": pols, "kind": ly.kind}


def dump_text(step, state, dim) -> str:
    """A LAMMPS text dump (one frame) of a :func:`replay` state."""
    lo, hi, xy, yz, xz = state["box"]
    n = len(state["x"])
    xlo = lo[0] + min(0.0, xy, xz, xy + xz)
    xhi = hi[0] + max(0.0, xy, xz, xy + xz)
    ylo, yhi = lo[1] + min(0.0, yz), hi[1] + max(0.0, yz)
    lines = ["ITEM: TIMESTEP", str(int(step)), "ITEM: NUMBER OF ATOMS", str(n), "ITEM: BOX BOUNDS xy xz yz pp pp pp",
             f"{xlo:.17g} {xhi:.17g} {xy:.17g}", f"{ylo:.17g} {yhi:.17g} {xz:.17g}", f"{lo[2]:.17g} {hi[2]:.17g} {yz:.17g}",
             "ITEM: ATOMS id type radius x y z vx vy vz ix iy iz"]
    x, v, im = state["x"], state["v"], state["image"]
    lines += [f"{i + 1} 1 0.5 {x[i, 0]:.17g} {x[i, 1]:.17g} {x[i, 2]:.17g} {v[i, 0]:.17g} {v[i, 1]:.17g} "
              f"{v[i, 2]:.17g} {im[i, 0]} {im[i, 1]} {im[i, 2]}" for i in range(n)]
    return "\n".join(lines) + "\n"


def dump_near_drop(result, proto, directory) -> dict | None:
    """Replay ``proto`` (the job of ``result``), write the dumps around the first drop; the JSON summary (None: no drop).

    Returns
    -------
    dict or None
        ``directory``, ``before``, ``after`` (paths), ``step_before``, ``step_after``, ``gamma_before``,
        ``gamma_after``, ``sigma_before``, ``sigma_after`` (the run's), ``replay_sigma_error`` (max |replay -
        run| of sigma_xy at the replayed samples: 0 on one rank, rounding amplified by the event on several),
        ``nonaffine_rms``, ``max_nonaffine`` (units d), ``soft_mode`` (:func:`soft_mode_overlap` of the whole
        drop), ``onset`` (``step``, ``nonaffine_rms``, ``overlap``: the first sample interval of the fall).
    """
    from yieldphonon._io import atomic_write

    i = result.drop()
    if i is None or i + 1 >= result.gamma.size:
        return None
    j = drop_end(result.sigma_xy, i, result.sense)
    idx = (i, i + 1, j)
    steps = [int(result.step[k]) for k in idx]
    states = replay(proto, steps)
    cell, dim = proto.cell, proto.cell.dim
    err = max(abs(states[st]["sigma_xy"] - float(result.sigma_xy[k])) for st, k in zip(steps, idx))
    os.makedirs(directory, exist_ok=True)
    paths = [os.path.join(directory, f) for f in ("before.dump", "after.dump")]
    atomic_write(paths[0], dump_text(steps[0], states[steps[0]], dim))
    atomic_write(paths[1], dump_text(steps[2], states[steps[2]], dim))

    def field(a, b):
        a, b = states[a], states[b]
        return nonaffine_displacement(a["x"][:, :dim], b["x"][:, :dim], cell.box(a["gamma"]), cell.box(b["gamma"]))

    u, u1 = field(steps[0], steps[2]), field(steps[0], steps[1])
    mag = np.linalg.norm(u, axis=1)
    soft = soft_mode_overlap(cell.model, cell, u)
    onset = soft_mode_overlap(cell.model, cell, u1)["overlap"]
    return {"directory": os.fspath(directory), "before": paths[0], "after": paths[1], "step_before": steps[0],
            "step_after": steps[2], "gamma_before": float(result.gamma[i]), "gamma_after": float(result.gamma[j]),
            "sigma_before": float(result.sigma_xy[i]), "sigma_after": float(result.sigma_xy[j]),
            "replay_sigma_error": float(err), "nonaffine_rms": float(np.sqrt(np.mean(mag**2))),
            "max_nonaffine": float(mag.max()), "soft_mode": soft,
            "onset": {"step": steps[1], "nonaffine_rms": float(np.sqrt(np.mean(np.sum(u1**2, axis=1)))),
                      "overlap": onset}}
