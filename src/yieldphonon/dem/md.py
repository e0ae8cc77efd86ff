r"""Constant-rate shear in LAMMPS, the paper's protocol (End Matter "DEM simulation", eqmain:eom_dem).

One function, :func:`drive`, runs a *job* (a JSON-ready dict made by
:func:`make_job`) on every rank of MPI_COMM_WORLD: in-process on one rank
(the default), or under ``mpiexec`` through :mod:`yieldphonon.dem.worker`.

Protocol
--------
The box and the particles come from the model (:mod:`yieldphonon.dem.cell`,
setup in :mod:`yieldphonon.dem.lammps`): the affinely sheared perfect crystal
at ``gamma_start`` (exact below yield) plus seeded uniform displacements of
amplitude ``noise`` (1e-8 d), with the affine streaming velocity
``v_x = sense gamma_dot (y - <y>)`` so that the shear is steady from the first
step (from rest the boundary would launch a shear wave). ``fix nve/sphere``,
``fix enforce2d`` (2D only), ``fix deform 1 xy vel sense gamma_dot l_y
remap v flip no`` (plus ``xz vel sense gamma_dot yz`` if yz != 0), ``timestep``
dt (0.1). Sampled every ``sample_every`` steps (a strain of about 1e-6):
``sigma_xy = -pxy`` (with LAMMPS's negligible kinetic part) paired with the
*previous* step's tilt (:func:`~yieldphonon.dem.lammps.probe_tilt_pairing`),
the energy and the contacts from the gathered positions in that box
(:class:`~yieldphonon.dem.pairs.PairSystem`). The Tsuji restitution passed to
LAMMPS compensates the version factor measured on two particles.

Chunks, restarts and interruption
---------------------------------
Each sample interval is one ``run k`` (with LAMMPS's setup: ``fix deform``
starts from the current box), so a run is a sequence of identical chunks.
With a restart directory (claimed for the run by
:func:`yieldphonon.dem.restart.claim`), every ``restart_every`` seconds, on
interruption and at the end a restart *set* is written
(:class:`~yieldphonon.dem.restart.RestartWriter`): ``write_restart`` to
``restart-STEP.lmp``, the exact positions, velocities, spins and image flags
by atom ID to ``snapshot-STEP.npz`` (``write_restart``/``read_restart`` pass
positions through LAMMPS's fractional coordinates, which moves them in the
last bit; the snapshot is put back after writing and after reading, see
:func:`~yieldphonon.dem.lammps.restore`), the curve so far to
``curve-STEP.csv``, then ``state.json`` with the three files' hashes (all
atomic); the run's previous set is removed, nothing else. ``resume=True``
continues from a set only after :func:`~yieldphonon.dem.restart.verify` has
checked it as a whole, and after reading the LAMMPS restart its step, atom
count, positions and velocities are compared with the snapshot. A restart
that cannot be written (the directory vanished, a full disk) is reported in
``meta["restart_error"]`` and the run goes on without restarts: the curve is
not lost. Writing a restart does not change the run, and a resumed run
continues it bit for bit on the same number of ranks (to rounding on another
number). Decisions that depend on the clock, on a stop request or on whether a
restart can be written are taken by rank 0 and broadcast through a LAMMPS
``file`` variable (read by rank 0, broadcast to all), so every rank stops, and
writes, at the same chunk.
"""

from __future__ import annotations

import os
import time

import numpy as np

from yieldphonon._io import atomic_write, shown
from yieldphonon.dem.basis_cell import BasisCell
from yieldphonon.dem.boxes import build_cell
from yieldphonon.dem.contact import KN, restitution_for, version_factor
from yieldphonon.dem.job import JOB_VERSION, job_key, make_job, md_steps, model_from_spec, model_sense, model_spec, \
    physics
from yieldphonon.dem.lammps import box_commands, create_atoms, gather, granular_commands, new_instance, \
    probe_contact_law, quoted, restore, shear_lines, snapshot, velocity_lines
from yieldphonon.dem.result import CSV_COLUMNS, DROP_REL, read_curve
from yieldphonon.errors import ParameterError

__all__ = ["make_job", "drive", "job_key", "model_spec", "model_from_spec", "md_steps", "load_state", "physics",
           "model_sense", "JOB_VERSION"]

def load_state(restart_dir, job, model=None):
    """The verified restart set of ``restart_dir`` for ``job`` (:func:`yieldphonon.dem.restart.verify`), or None.

    Raises
    ------
    ParameterError
        ``resume``: the directory holds a different run, or a damaged, edited or inconsistent set.
    """
    from yieldphonon.dem.restart import STATE, verify

    if not os.path.lexists(os.path.join(restart_dir, STATE)):
        return None
    return verify(restart_dir, job, model=model)


class _Control:
    """Rank 0's decisions broadcast to all ranks through a LAMMPS ``file`` variable."""

    def __init__(self, lmp, nprocs, me, workdir):
        self.lmp, self.nprocs, self.me, self.workdir = lmp, nprocs, me, workdir
        self.count = 0

    def decide(self, *flags):
        if self.nprocs == 1:
            return tuple(bool(f) for f in flags)
        path = os.path.join(self.workdir, "control.txt")
        if self.me == 0:
            atomic_write(path, ",".join("1" if f else "0" for f in flags) + "\n")
        self.count += 1
        name = f"yp_ctl{self.count}"
        self.lmp.command(f"variable {name} file {quoted(path, 'np')}")
        text = str(self.lmp.extract_variable(name)).strip()
        self.lmp.command(f"variable {name} delete")
        return tuple(x == "1" for x in text.split(","))


def _read_restart(lmp, path, e_used, step, snap, cell, rdir):
    """``read_restart`` of a verified set, then its step, atoms, positions and velocities against the snapshot."""
    from yieldphonon.dem.restart import refused

    lammps_error = Exception  # the lammps module raises plain Exceptions (MPIAbortException is one) on an error
    try:
        lmp.commands_string(f"atom_modify map array sort 0 0.0\nread_restart {quoted(path)}\natom_modify sort 0 0.0\n"
                            "comm_modify vel yes\n" + granular_commands(KN, e_used))
    except lammps_error as exc:
        lines = [x for x in str(exc).splitlines() if x.strip()]
        msg = next((x for x in lines if "ERROR" in x), lines[0] if lines else type(exc).__name__)
        msg = msg.split(" (src/")[0].replace("ERROR: ", "")
        raise refused(rdir, f"LAMMPS cannot read {os.path.basename(path)}: {msg}") from None
    n = int(lmp.get_natoms())
    got = snapshot(lmp) if n == cell.particles else None
    at = int(lmp.extract_global("ntimestep"))
    problem = None
    if at != step:
        problem = f"it is at step {at}, state.json says {step}"
    elif got is None:
        problem = f"it has {n} atoms, the box {cell.particles}"
    else:
        # write/read_restart round positions through fractional coordinates (measured: 1 ulp of the box, 8.9e-16
        # in a 5 d box) and may wrap a particle on a face to the other side (its image flag changes with it): the
        # unwrapped positions x + image H are compared; velocities and spins come back exactly
        box = lmp.extract_box()
        lo, hi, xy, yz, xz = np.array(box[0]), np.array(box[1]), box[2], box[3], box[4]
        L = hi - lo
        Hl = np.array([[L[0], 0, 0], [xy, L[1], 0], [xz, yz, L[2]]])
        unwrapped = [a["x"] + a["image"].astype(float) @ Hl for a in (got, snap)]
        dx = float(np.abs(unwrapped[0] - unwrapped[1]).max())
        if not dx <= 1e-13 * float(np.abs(L).max()) * (1 + float(np.abs(snap["image"]).max())):
            problem = f"positions differ from the snapshot's by {dx:.3g} d"
        for k in ("v", "omega"):
            if problem is None and not np.array_equal(got[k], snap[k]):
                problem = f"{k} differs from the snapshot's"
    if problem is not None:
        raise refused(rdir, f"the LAMMPS restart does not match the snapshot: {problem}")


def drive(job, monitor=None, stop_file=None, workdir=None):
    """Run ``job`` on every rank (module docstring); rank 0 returns the curve, the others None.

    Parameters
    ----------
    job : dict
        From :func:`make_job`.
    monitor : Monitor, optional
        Progress and SIGINT (rank 0).
    stop_file : str, optional
        Stop cleanly at the next chunk once this file exists (the MPI launcher's request).
    workdir : str, optional
        A directory all ranks see (the broadcast file of multi-rank runs).

    Returns
    -------
    dict or None
        ``curve`` (columns of :data:`~yieldphonon.dem.result.CSV_COLUMNS`),
        ``steps``, ``total_steps``, ``complete``, ``seconds``, ``ranks``, ``meta``.
    """
    t_start = time.perf_counter()
    model = model_from_spec(job["model"])
    cell = build_cell(model, job["basis"])
    dim, sense = cell.dim, model.sense
    rate, dt, g0 = job["rate"], job["dt"], job["gamma_start"]
    total = md_steps(g0, job["gamma_end"], rate, dt)
    every = job["sample_every"]
    box0 = cell.lammps_box(0.0)
    ly, xy0 = float(box0["ly"]), float(box0["xy"])
    probe = probe_contact_law(dim, e=job["restitution"])
    if abs(probe["F_over_delta32"] - 1.0) > 1e-8:
        raise RuntimeError(f"LAMMPS hertz model: F/delta^1.5 = {probe['F_over_delta32']!r}, expected 1")
    factor = version_factor(probe["eta_ratio"])
    e_used = restitution_for(job["restitution"], factor)
    rdir = job["restart_dir"]
    state = load_state(rdir, job, model) if (job["resume"] and rdir) else None
    if job["resume"] and rdir and state is None:
        raise ParameterError("resume", f"{shown(rdir)} holds no restart (no state.json): nothing to resume")
    meta = {"lammps_version": probe["version"], "probe": probe, "tsuji_factor": factor, "restitution_passed": e_used,
            "sample_every": every, "resumed_from_step": None if state is None else int(state["step"]),
            "job_key": job_key(job), "restart_error": None}
    files = None if state is None else {k: os.path.join(rdir, f["name"]) for k, f in state["files"].items()}
    if state is not None and state["complete"]:  # nothing left to run
        saved = read_curve(files["curve"])
        return {"curve": {k: saved[k].tolist() for k in CSV_COLUMNS}, "steps": int(state["step"]), "total_steps": total,
                "complete": True, "seconds": float(state["seconds"]), "ranks": int(state["ranks"]), "meta": meta}
    lmp = new_instance()
    nprocs, me = int(lmp.extract_setting("world_size")), int(lmp.extract_setting("world_rank"))
    control = _Control(lmp, nprocs, me, workdir or rdir or ".")
    curve = {k: [] for k in CSV_COLUMNS}
    seconds_before = 0.0
    writer = None
    if rdir is not None:
        from yieldphonon.dem.restart import RestartWriter

        writer = RestartWriter(rdir, job, previous=state)
    try:
        if state is None:
            types = cell.lammps_types() if isinstance(cell, BasisCell) else None  # a crystal with a basis
            lmp.commands_string(box_commands(cell.lammps_box(g0), dim, 1 if types is None else len(types)))
            create_atoms(lmp, cell.positions(g0, noise=job["noise"], seed=job["seed"]),
                         None if types is None else cell.site_index + 1)
            lmp.commands_string(granular_commands(KN, e_used, types))
            if job["affine_velocity"]:
                ybar = float(cell.positions(g0)[:, 1].mean())
                lmp.commands_string("\n".join(velocity_lines(sense * rate, ybar)) + "\n")
            step = 0
        else:
            step = int(state["step"])
            with np.load(files["snapshot"], allow_pickle=False) as z:
                snap = {k: z[k] for k in ("x", "v", "omega", "image")}
            _read_restart(lmp, files["restart"], e_used, step, snap, cell, rdir)
            restore(lmp, snap)
            saved = read_curve(files["curve"])
            curve = {k: saved[k].tolist() for k in CSV_COLUMNS}
            seconds_before = float(state["seconds"])
            if monitor is not None:
                monitor.resume(step)
        lmp.commands_string("\n".join(shear_lines(cell.dim, cell.lammps_box(g0), rate, dt, sense)) + "\n")

        def sample(shift):
            pxy, xy = float(lmp.get_thermo("pxy")), float(lmp.get_thermo("xy"))
            g = (xy - xy0) / ly - shift
            p = gather(lmp, "x", dim)
            if me == 0:
                ps = cell.pair_system(cell.box(g))
                curve["energy"].append(float(ps.energy(p)))
                curve["contacts"].append(int(ps.contacts(p)))
            else:
                curve["energy"].append(0.0)
                curve["contacts"].append(0)
            curve["gamma"].append(float(g))
            curve["sigma_xy"].append(-pxy)
            curve["step"].append(int(lmp.extract_global("ntimestep")))

        if state is None:
            lmp.command("run 0")
            sample(0.0)
        s = sense * np.asarray(curve["sigma_xy"])
        smax = float(np.max(np.abs(s)))
        hits = np.nonzero(np.diff(s) < -DROP_REL * np.maximum.accumulate(np.abs(s))[1:])[0] if s.size > 1 else []
        drop_at = float(curve["gamma"][int(hits[0])]) if len(hits) else None
        last_restart = time.perf_counter()
        interrupted = False
        finished = [False]

        def save(ok):
            """Write a restart set (collective; ``ok``: rank 0 found the directory writable, broadcast)."""
            if writer is None or not ok:
                return
            name = f"restart-{step}.lmp"
            snap = snapshot(lmp)
            lmp.command(f"write_restart {quoted(os.path.join(rdir, name + '.new'))}")
            restore(lmp, snap)
            if me == 0:
                writer.commit(step, total, snap, curve, nprocs, seconds_before + time.perf_counter() - t_start,
                              finished[0])

        while step < total:
            k = min(every, total - step)
            lmp.command(f"run {k}")
            step += k
            sample(sense * rate * dt)
            sn = sense * curve["sigma_xy"][-1]
            if drop_at is None and sn < sense * curve["sigma_xy"][-2] - DROP_REL * max(smax, abs(sn)):
                drop_at = curve["gamma"][-2]
            smax = max(smax, abs(sn))
            if monitor is not None:
                monitor.update(step, gamma=curve["gamma"][-1], sigma_xy=curve["sigma_xy"][-1])
            stop = (monitor is not None and monitor.stop) or bool(stop_file and os.path.exists(stop_file))
            due = writer is not None and time.perf_counter() - last_restart >= job["restart_every"]
            done = bool(step >= total or (job["stop_after_drop"] is not None and drop_at is not None
                                          and sense * (curve["gamma"][-1] - drop_at) >= job["stop_after_drop"]))
            stop, due = control.decide(stop, due)
            finished[0] = done
            if writer is not None and ((stop and not done) or due or done):
                (ok,) = control.decide(me == 0 and writer.ready())  # every rank writes, or none
                save(ok)
                last_restart = time.perf_counter()
            if done:
                break
            if stop:
                interrupted = True
                break
    finally:
        lmp.close()
    if me != 0:
        return None
    meta["restart_error"] = None if writer is None else writer.error
    return {"curve": curve, "steps": step, "total_steps": total, "complete": not interrupted,
            "seconds": seconds_before + time.perf_counter() - t_start, "ranks": nprocs, "meta": meta}
